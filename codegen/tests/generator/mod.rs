//! The random well-typed document generator of `codegen/tests/random_graphs.rs`, shared with
//! `preview/tests/random_probes.rs` (included there with `#[path]`).
//!
//! It keeps its own model of the spec's type rules (section 2), reads each op's ports, outputs
//! and settings from `catalog::all()` (a new node kind or setting is generated without a change
//! here; the few ops whose definition does not say enough have a rule in `SPECIAL`, and
//! `model_gaps` lists what the model misses), and draws every input from an earlier node, a
//! property or a literal of a fitting type (swizzling where a width has to change), so that most
//! documents type-check.
#![allow(dead_code)]

use matgraph_graph::catalog::{
    self, NodeDef, OutputKind, OutputType, PortDefault, PortType, SettingKind,
};
use matgraph_graph::eval::{Emulation, Precision};
use matgraph_graph::{Elem, Handle, Material, Type};
use matgraph_reference::Probe;
use proptest::prelude::*;
use proptest::sample::Index;
use serde_json::{Map, Value, json};
use std::collections::HashSet;

// ---------------------------------------------------------------------------------------------
// The generator's model of types (spec section 2).

#[derive(Copy, Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum E {
    Bool,
    Int,
    Fixed,
    Half,
    Float,
}

impl E {
    const ALL: [E; 5] = [E::Bool, E::Int, E::Fixed, E::Half, E::Float];
    const FLOATS: [E; 3] = [E::Fixed, E::Half, E::Float];

    fn name(self) -> &'static str {
        match self {
            E::Bool => "bool",
            E::Int => "int",
            E::Fixed => "fixed",
            E::Half => "half",
            E::Float => "float",
        }
    }

    fn is_float(self) -> bool {
        matches!(self, E::Fixed | E::Half | E::Float)
    }

    /// The wider precision; int meets a float precision as that precision.
    fn widest(self, other: E) -> E {
        match (self, other) {
            (E::Int, e) | (e, E::Int) if e.is_float() => e,
            (a, b) => a.max(b),
        }
    }
}

#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum Ty {
    /// Scalar (width 1) or vector.
    V(E, u8),
    /// rows x cols.
    M(E, u8, u8),
    Tex,
    Cube,
}

impl Ty {
    fn name(self) -> String {
        match self {
            Ty::V(e, 1) => e.name().to_owned(),
            Ty::V(e, w) => format!("{}{w}", e.name()),
            Ty::M(e, r, c) => format!("{}{r}x{c}", e.name()),
            Ty::Tex => "texture2d".into(),
            Ty::Cube => "texturecube".into(),
        }
    }

    fn elem(self) -> Option<E> {
        match self {
            Ty::V(e, _) | Ty::M(e, _, _) => Some(e),
            _ => None,
        }
    }

    fn is_value(self) -> bool {
        !matches!(self, Ty::Tex | Ty::Cube)
    }

    /// Numeric scalar, vector or matrix (what a swizzle can turn into a numeric vector).
    fn numeric(self) -> bool {
        self.elem().is_some_and(|e| e != E::Bool)
    }
}

// ---------------------------------------------------------------------------------------------
// Random choices: proptest `Index`es, consumed in order (shrinking moves them towards 0).

struct Picker<'a> {
    idx: &'a [Index],
    pos: usize,
    salt: u64,
}

impl Picker<'_> {
    fn pick(&mut self, n: usize) -> usize {
        assert!(n > 0);
        let i = match self.idx.get(self.pos) {
            Some(ix) => ix.index(n),
            None => {
                // Out of recorded choices: a fixed hash keeps the document deterministic.
                let mut z = self
                    .salt
                    .wrapping_add(self.pos as u64)
                    .wrapping_mul(0x9E37_79B9_7F4A_7C15);
                z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
                z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
                ((z ^ (z >> 31)) % n as u64) as usize
            }
        };
        self.pos += 1;
        i
    }

    fn chance(&mut self, percent: usize) -> bool {
        self.pick(100) < percent
    }

    fn choose<T: Copy>(&mut self, items: &[T]) -> T {
        items[self.pick(items.len())]
    }

    fn range(&mut self, lo: u8, hi: u8) -> u8 {
        lo + self.pick((hi - lo + 1) as usize) as u8
    }
}

/// Numbers that literals and defaults use: small, mostly exact in f16, some whole.
const NUMBERS: &[f64] = &[
    0.0, 1.0, -1.0, 0.5, 2.0, -0.25, 3.75, 0.125, 10.0, -3.0, 0.001, 1.5, 100.0, 0.3,
];
const WHOLE: &[f64] = &[0.0, 1.0, -1.0, 2.0, 3.0, -7.0, 16.0];
/// Rarely: the edges of i32, f32 and f16.
const EXTREME: &[f64] = &[
    2147483647.0,
    -2147483648.0,
    3.0e9,
    1.0e20,
    -1.0e30,
    65504.0,
    70000.0,
    1.0e-30,
    5.0e-8,
];
const UNIT: &[f64] = &[0.0, 1.0, 0.5, 0.25, 0.75, 0.1];

fn number(p: &mut Picker, elem: E) -> Value {
    let x = if p.chance(2) {
        let x = p.choose(EXTREME);
        if elem == E::Int { x.trunc() } else { x }
    } else if elem == E::Int {
        p.choose(WHOLE)
    } else {
        p.choose(NUMBERS)
    };
    num(x)
}

fn num(x: f64) -> Value {
    if x.fract() == 0.0 && x.abs() < 1e9 {
        json!(x as i64)
    } else {
        json!(x)
    }
}

/// A literal of `width` components (a number for 1, an array otherwise).
fn literal(p: &mut Picker, elem: E, width: u8) -> Value {
    if width == 1 {
        number(p, elem)
    } else {
        Value::Array((0..width).map(|_| number(p, elem)).collect())
    }
}

// ---------------------------------------------------------------------------------------------
// The document generator.

/// A value that later inputs may read.
#[derive(Clone, Debug)]
struct Val {
    /// The source string without a swizzle (`n3`, `n3.rgba`, `s.x`, `@_Color`).
    src: String,
    ty: Ty,
    /// Needs the fragment stage (derivatives): never feeds `vertex_output`.
    frag: bool,
    /// Some input reads it already.
    read: std::cell::Cell<bool>,
}

/// An input chosen for a port, before literals get their values.
enum Src {
    Val(String, Ty, bool),
    /// A literal of this many components.
    Lit(u8),
}

impl Src {
    fn width(&self) -> u8 {
        match self {
            Src::Val(_, Ty::V(_, w), _) => *w,
            Src::Val(..) => 1,
            Src::Lit(w) => *w,
        }
    }

    fn frag(&self) -> bool {
        matches!(self, Src::Val(_, _, true))
    }
}

#[derive(Copy, Clone, PartialEq, Eq)]
enum Want {
    /// A concrete numeric port of this precision and width.
    Num(E, u8),
    /// A generic `T` port: any numeric scalar or vector.
    Generic,
    /// Exactly this width, any numeric element (append).
    Exact(u8),
}

const PROPERTY_NAMES: &[&str] = &[
    "_Color", "_MainTex", "_Gloss", "_", "_0", "__x", "let", "fn", "material", "scene", "in",
    "f32", "vec4", "x", "Tint", "_BumpMap", "p_Color", "t_x", "s_x",
];
const NODE_NAMES: &[&str] = &[
    "in",
    "out",
    "fn",
    "let",
    "_",
    "_a",
    "__b",
    "x",
    "vs_main",
    "fs_main",
    "scene",
    "material",
    "mg_pow_f32",
    "a_0",
    "a",
    "a_out",
    "uv",
    "n",
    "N",
    "var",
    "object",
    "obj_pos",
    "world",
];

struct Gen {
    vals: Vec<Val>,
    /// Property name and type.
    props: Vec<(String, Ty)>,
    nodes: Map<String, Value>,
    taken_ids: HashSet<String>,
}

/// Per-node random choices and the shape of the document.
#[derive(Clone, Debug)]
pub struct Plan {
    props: Vec<Vec<Index>>,
    nodes: Vec<Vec<Index>>,
    outputs: Vec<Index>,
    salt: u64,
}

pub fn plan() -> impl Strategy<Value = Plan> {
    let choices = || prop::collection::vec(any::<Index>(), 40);
    (
        prop::collection::vec(choices(), 0..7),
        prop::collection::vec(choices(), 1..41),
        prop::collection::vec(any::<Index>(), 64),
        any::<u64>(),
    )
        .prop_map(|(props, nodes, outputs, salt)| Plan {
            props,
            nodes,
            outputs,
            salt,
        })
}

impl Gen {
    fn fresh_id(&mut self, p: &mut Picker, i: usize, prefix: &str) -> String {
        let mut id = if p.chance(12) {
            p.choose(NODE_NAMES).to_owned()
        } else if p.chance(2) {
            // The longest identifier allowed.
            let mut long = format!("{prefix}{i}_");
            while long.len() < 64 {
                long.push('x');
            }
            long
        } else {
            format!("{prefix}{i}")
        };
        while !self.taken_ids.insert(id.clone()) {
            id = format!("{prefix}{i}_{}", self.taken_ids.len());
        }
        id
    }

    /// A value candidate index, biased towards recent nodes so that most nodes stay live.
    fn pick_val(&self, p: &mut Picker, ok: impl Fn(&Val) -> bool) -> Option<usize> {
        let c: Vec<usize> = (0..self.vals.len())
            .filter(|&i| ok(&self.vals[i]))
            .collect();
        if c.is_empty() {
            return None;
        }
        // Mostly a value nothing reads yet (newest first), so that most nodes stay live.
        let unread: Vec<usize> = c
            .iter()
            .copied()
            .filter(|&i| !self.vals[i].read.get())
            .collect();
        let i = if !unread.is_empty() && p.chance(65) {
            unread[unread.len() - 1 - p.pick(unread.len().min(3))]
        } else if p.chance(50) {
            c[c.len() - 1 - p.pick(c.len().min(5))]
        } else {
            c[p.pick(c.len())]
        };
        self.vals[i].read.set(true);
        Some(i)
    }

    /// Chooses an input for a port (a literal only where `literals`).
    fn source(&self, p: &mut Picker, want: Want, vertex: bool, literals: bool) -> Src {
        if literals && p.chance(15) {
            let w = match want {
                Want::Num(_, w) => {
                    if w > 1 && p.chance(80) {
                        w
                    } else if p.chance(50) {
                        1
                    } else {
                        p.range(w.max(2), 4)
                    }
                }
                Want::Generic => p.range(1, 4),
                Want::Exact(w) => w,
            };
            return Src::Lit(w);
        }
        let Some(i) = self.pick_val(p, |v| v.ty.numeric() && !(vertex && v.frag)) else {
            return Src::Lit(match want {
                Want::Num(_, w) | Want::Exact(w) => w,
                Want::Generic => 1,
            });
        };
        let v = &self.vals[i];
        let fits = match (want, v.ty) {
            (Want::Num(_, w), Ty::V(_, bw)) => bw == w || bw == 1 || bw > w,
            (Want::Generic, Ty::V(..)) => true,
            (Want::Exact(w), Ty::V(_, bw)) => bw == w,
            _ => false,
        };
        if fits && !p.chance(25) {
            return Src::Val(v.src.clone(), v.ty, v.frag);
        }
        let len = match want {
            Want::Num(_, w) => {
                if p.chance(85) {
                    w
                } else {
                    p.choose(&[1, w, 4])
                }
            }
            Want::Generic => p.range(1, 4),
            Want::Exact(w) => w,
        };
        let (src, ty) = swizzled(p, v, len);
        Src::Val(src, ty, v.frag)
    }

    /// Writes a chosen input: literals get values of `elem` (whole numbers for int).
    fn write(p: &mut Picker, src: &Src, elem: E) -> Value {
        match src {
            Src::Val(s, _, _) => Value::String(s.clone()),
            Src::Lit(w) => literal(p, elem, *w),
        }
    }

    fn add_out(&mut self, src: String, ty: Ty, frag: bool) {
        self.vals.push(Val {
            src,
            ty,
            frag,
            read: Default::default(),
        });
    }

    fn property(&mut self, p: &mut Picker, i: usize) -> (String, Value) {
        let mut name = if p.chance(30) {
            p.choose(PROPERTY_NAMES).to_owned()
        } else {
            format!("_P{i}")
        };
        while self.props.iter().any(|(n, _)| *n == name) {
            name = format!("p{i}_{}", self.props.len());
        }
        let kinds = [
            "float",
            "half",
            "fixed",
            "int",
            "range",
            "float2",
            "float3",
            "float4",
            "half3",
            "fixed2",
            "int3",
            "vector",
            "color",
            "float4x4",
            "texture2d",
            "texture2d",
            "texturecube",
        ];
        let kind = p.choose(&kinds);
        let mut decl = Map::new();
        decl.insert("type".into(), json!(kind));
        let ty = match kind {
            "texture2d" => {
                let d = p.choose(&["white", "black", "gray", "bump"]);
                if p.chance(70) {
                    decl.insert("default".into(), json!(d));
                }
                if p.chance(30) {
                    decl.insert("srgb".into(), json!(p.chance(50)));
                }
                Ty::Tex
            }
            "texturecube" => {
                if p.chance(60) {
                    decl.insert("default".into(), json!(p.choose(&["black", "white"])));
                }
                Ty::Cube
            }
            "range" => {
                let lo = p.choose(&[0.0, -1.0, 0.03, 1.0]);
                let hi = lo + p.choose(&[0.5, 1.0, 10.0]);
                decl.insert("min".into(), num(lo));
                decl.insert("max".into(), num(hi));
                decl.insert("default".into(), num(lo + (hi - lo) * p.choose(UNIT)));
                Ty::V(E::Float, 1)
            }
            "color" => {
                let hdr = p.chance(30);
                if hdr {
                    decl.insert("hdr".into(), json!(true));
                }
                let d: Vec<Value> = (0..4)
                    .map(|_| num(p.choose(UNIT) * if hdr { 4.0 } else { 1.0 }))
                    .collect();
                decl.insert("default".into(), Value::Array(d));
                Ty::V(E::Float, 4)
            }
            "float4x4" => {
                if p.chance(60) {
                    let d: Vec<Value> = (0..16).map(|_| number(p, E::Float)).collect();
                    decl.insert("default".into(), Value::Array(d));
                }
                Ty::M(E::Float, 4, 4)
            }
            "vector" => {
                decl.insert("default".into(), literal(p, E::Float, 4));
                Ty::V(E::Float, 4)
            }
            other => {
                let ty = match other {
                    "float" => Ty::V(E::Float, 1),
                    "half" => Ty::V(E::Half, 1),
                    "fixed" => Ty::V(E::Fixed, 1),
                    "int" => Ty::V(E::Int, 1),
                    "float2" => Ty::V(E::Float, 2),
                    "float3" => Ty::V(E::Float, 3),
                    "float4" => Ty::V(E::Float, 4),
                    "half3" => Ty::V(E::Half, 3),
                    "fixed2" => Ty::V(E::Fixed, 2),
                    _ => Ty::V(E::Int, 3),
                };
                if p.chance(80) {
                    let Ty::V(e, w) = ty else { unreachable!() };
                    let w = if p.chance(20) { 1 } else { w };
                    decl.insert("default".into(), literal(p, e, w));
                }
                ty
            }
        };
        self.props.push((name.clone(), ty));
        self.add_out(format!("@{name}"), ty, false);
        (name, Value::Object(decl))
    }

    /// One random node; `None` when its op found nothing to read (the caller retries).
    fn node(&mut self, p: &mut Picker, op: &str) -> Option<(Map<String, Value>, Vec<Val>)> {
        let def = catalog::lookup(op)?;
        let mut n = Map::new();
        n.insert("op".into(), json!(op));
        let mut ins = Map::new();
        let mut outs: Vec<(Option<&'static str>, Ty, bool)> = Vec::new();
        if SPECIAL.iter().any(|(s, _)| *s == op) {
            self.special(p, op, &mut n, &mut ins, &mut outs)?;
        } else {
            self.derived(p, def, &mut n, &mut ins, &mut outs)?;
        }
        if !ins.is_empty() || p.chance(10) {
            n.insert("in".into(), Value::Object(ins));
        }
        if p.chance(5) {
            n.insert("editor".into(), json!({"x": 10, "y": -20.5}));
        }
        let id_placeholder = String::new();
        let vals = outs
            .into_iter()
            .map(|(port, ty, frag)| Val {
                src: port.map_or(id_placeholder.clone(), |p| format!(".{p}")),
                ty,
                frag,
                read: Default::default(),
            })
            .collect();
        Some((n, vals))
    }

    /// A node made from its catalog definition alone: every concrete port gets a source of its
    /// type (a required one always, an optional one 60% of the time), the generic ports unify
    /// as the checker does (`unify`), and the outputs take their declared or unified types.
    fn derived(
        &mut self,
        p: &mut Picker,
        def: &NodeDef,
        n: &mut Map<String, Value>,
        ins: &mut Map<String, Value>,
        outs: &mut Vec<(Option<&'static str>, Ty, bool)>,
    ) -> Option<()> {
        settings(p, def, n, 70);
        let mut frag = FRAGMENT_ONLY.contains(&def.op);
        let w3 = def.inputs.iter().any(|i| i.ty == PortType::Generic3);
        let mut generic: Vec<(&str, Src)> = Vec::new();
        for port in def.inputs {
            let required = port.default == PortDefault::Required;
            match port.ty {
                PortType::Concrete(t) => match ty_of(t) {
                    want @ (Ty::Tex | Ty::Cube) => {
                        let i = self.pick_val(p, |v| v.ty == want)?;
                        frag |= self.vals[i].frag;
                        ins.insert(port.name.into(), json!(self.vals[i].src));
                    }
                    Ty::V(e, w) if e != E::Bool => {
                        if required || p.chance(60) {
                            let s = self.source(p, Want::Num(e, w), false, true);
                            frag |= s.frag();
                            ins.insert(port.name.into(), Gen::write(p, &s, e));
                        }
                    }
                    _ => return None,
                },
                PortType::Generic | PortType::Generic3 => {
                    if required || p.chance(65) {
                        let want = if w3 {
                            Want::Num(E::Float, 3)
                        } else {
                            Want::Generic
                        };
                        generic.push((port.name, self.source(p, want, false, true)));
                    }
                }
                PortType::Any => return None,
            }
        }
        let refs: Vec<&Src> = generic.iter().map(|(_, s)| s).collect();
        let (e, w) = unify(&refs, def.float_only, w3);
        frag |= refs.iter().any(|s| s.frag());
        for (port, s) in &generic {
            ins.insert((*port).into(), Gen::write(p, s, e));
        }
        for o in def.outputs {
            let ty = match o.ty {
                OutputType::Concrete(t) => ty_of(t),
                OutputType::Generic => Ty::V(e, w),
                OutputType::GenericScalar => Ty::V(e, 1),
                OutputType::Computed => return None,
            };
            let port = if o.name == "out" { None } else { Some(o.name) };
            outs.push((port, ty, frag));
        }
        Some(())
    }

    /// The ops whose catalog definition does not say enough (`SPECIAL`).
    fn special(
        &mut self,
        p: &mut Picker,
        op: &str,
        n: &mut Map<String, Value>,
        ins: &mut Map<String, Value>,
        outs: &mut Vec<(Option<&'static str>, Ty, bool)>,
    ) -> Option<()> {
        match op {
            "constant" => {
                let ty = if p.chance(35) {
                    None
                } else if p.chance(15) {
                    Some(Ty::M(p.choose(&E::FLOATS), p.range(2, 4), p.range(2, 4)))
                } else {
                    Some(Ty::V(p.choose(&E::ALL), p.range(1, 4)))
                };
                let (value, out) = match ty {
                    None => match p.pick(3) {
                        0 => (number(p, E::Float), Ty::V(E::Float, 1)),
                        1 => (json!(p.chance(50)), Ty::V(E::Bool, 1)),
                        _ => {
                            let w = p.range(2, 4);
                            (literal(p, E::Float, w), Ty::V(E::Float, w))
                        }
                    },
                    Some(t @ Ty::V(E::Bool, _)) => (json!(p.chance(50)), t),
                    Some(t @ Ty::V(e, w)) => {
                        let lw = if w > 1 && p.chance(60) { w } else { 1 };
                        (literal(p, e, lw), t)
                    }
                    Some(t) => (number(p, E::Float), t),
                };
                n.insert("value".into(), value);
                if let Some(t) = ty {
                    n.insert("type".into(), json!(t.name()));
                }
                outs.push((None, out, false));
            }
            "property" => {
                if self.props.is_empty() {
                    return None;
                }
                let (name, ty) = self.props[p.pick(self.props.len())].clone();
                n.insert("name".into(), json!(name));
                outs.push((None, ty, false));
            }
            "cast" => {
                let i = self.pick_val(p, |v| v.ty.is_value())?;
                let v = self.vals[i].clone();
                let (src, from) = if p.chance(20) && v.ty.elem() != Some(E::Bool) {
                    let len = p.range(1, 4);
                    swizzled(p, &v, len)
                } else {
                    (v.src.clone(), v.ty)
                };
                let to = match from {
                    Ty::V(_, fw) => {
                        let tw = if fw == 1 {
                            p.range(1, 4)
                        } else {
                            p.range(1, fw)
                        };
                        Ty::V(p.choose(&E::ALL), tw)
                    }
                    Ty::M(_, r, c) => Ty::M(p.choose(&E::FLOATS), r, c),
                    _ => return None,
                };
                ins.insert("in".into(), json!(src));
                n.insert("to".into(), json!(to.name()));
                outs.push((None, to, v.frag));
            }
            "swizzle" => {
                let i = self.pick_val(p, |v| v.ty.is_value())?;
                let v = self.vals[i].clone();
                let len = p.range(1, 4);
                let m = mask(p, v.ty, len);
                ins.insert("in".into(), json!(v.src));
                n.insert("mask".into(), json!(m));
                outs.push((None, Ty::V(v.ty.elem()?, len), v.frag));
            }
            "reroute" => {
                let i = self.pick_val(p, |v| v.ty.is_value())?;
                let v = self.vals[i].clone();
                ins.insert("in".into(), json!(v.src));
                outs.push((None, v.ty, v.frag));
            }
            "split" => {
                let i = self.pick_val(p, |v| v.ty.is_value())?;
                let v = self.vals[i].clone();
                let (src, ty) = match v.ty {
                    Ty::V(..) if !p.chance(20) => (v.src.clone(), v.ty),
                    _ => {
                        let len = p.range(1, 4);
                        swizzled(p, &v, len)
                    }
                };
                let Ty::V(e, w) = ty else { return None };
                ins.insert("in".into(), json!(src));
                for port in ["x", "y", "z", "w"].into_iter().take(w as usize) {
                    outs.push((Some(port), Ty::V(e, 1), v.frag));
                }
            }
            "combine" => {
                let mut frag = false;
                let mut highest = 0;
                for (k, port) in ["x", "y", "z", "w"].into_iter().enumerate() {
                    if p.chance(60) {
                        let s = self.source(p, Want::Num(E::Float, 1), false, true);
                        frag |= s.frag();
                        ins.insert(port.into(), Gen::write(p, &s, E::Float));
                        highest = k + 1;
                    }
                }
                outs.push((None, Ty::V(E::Float, highest.max(2) as u8), frag));
            }
            // A small function of a float-like value of any width: in every precision mode it
            // must compile (its parameter converts explicitly).
            "custom_wgsl" => {
                let w = p.range(1, 4);
                let x = self.source(p, Want::Exact(w), false, true);
                let frag = x.frag();
                let ty = Ty::V(E::Float, w).name();
                ins.insert("x".into(), Gen::write(p, &x, E::Float));
                n.insert("inputs".into(), json!({ "x": ty }));
                n.insert("outputs".into(), json!({ "out": ty }));
                let body = match p.pick(3) {
                    0 => "return x * 0.5 + 0.25;".to_owned(),
                    1 => "var y = x;\nif (any(y > x * 0.0 + 0.5)) { y = y * 0.5; }\nreturn y;"
                        .to_owned(),
                    _ => "return saturate(abs(x));".to_owned(),
                };
                n.insert("body".into(), json!(body));
                outs.push((None, Ty::V(E::Float, w), frag));
            }
            // A subgraph needs a file beside the material: graph/tests/subgraphs.rs has them.
            "subgraph" => return None,
            "append" => {
                let wa = p.range(1, 3);
                let wb = p.range(1, 4 - wa);
                let a = self.source(p, Want::Exact(wa), false, true);
                let b = self.source(p, Want::Exact(wb), false, true);
                let elem_of = |s: &Src| match s {
                    Src::Val(_, t, _) => t.elem().unwrap_or(E::Float),
                    Src::Lit(_) => E::Float,
                };
                let e = elem_of(&a).widest(elem_of(&b));
                let frag = a.frag() || b.frag();
                ins.insert("a".into(), Gen::write(p, &a, E::Float));
                ins.insert("b".into(), Gen::write(p, &b, E::Float));
                outs.push((None, Ty::V(e, wa + wb), frag));
            }
            "mul" => {
                let i = self.pick_val(p, |v| matches!(v.ty, Ty::M(..)))?;
                let m = self.vals[i].clone();
                let Ty::M(me, r, c) = m.ty else {
                    unreachable!()
                };
                let vec_elem = |s: &Src| match s {
                    Src::Val(_, t, _) => t.elem().unwrap_or(E::Float),
                    Src::Lit(_) => E::Float,
                };
                let form = p.pick(3);
                let other = if form == 2 {
                    self.pick_val(p, |v| matches!(v.ty, Ty::M(_, r2, _) if r2 == c))
                } else {
                    None
                };
                match (form, other) {
                    (2, Some(j)) => {
                        let b = self.vals[j].clone();
                        let Ty::M(be, _, bc) = b.ty else {
                            unreachable!()
                        };
                        ins.insert("a".into(), json!(m.src));
                        ins.insert("b".into(), json!(b.src));
                        outs.push((None, Ty::M(me.widest(be), r, bc), m.frag || b.frag));
                    }
                    (1, _) => {
                        let v = self.source(p, Want::Exact(r), false, true);
                        let e = vec_elem(&v).widest(me);
                        ins.insert("a".into(), Gen::write(p, &v, E::Float));
                        ins.insert("b".into(), json!(m.src));
                        outs.push((None, Ty::V(e, c), m.frag || v.frag()));
                    }
                    _ => {
                        let v = self.source(p, Want::Exact(c), false, true);
                        let e = vec_elem(&v).widest(me);
                        ins.insert("a".into(), json!(m.src));
                        ins.insert("b".into(), Gen::write(p, &v, E::Float));
                        outs.push((None, Ty::V(e, r), m.frag || v.frag()));
                    }
                }
            }
            _ => return None,
        }
        Some(())
    }

    /// Sums the values nothing reads yet with `add` nodes, so that most nodes reach the output.
    fn sink(&mut self, p: &mut Picker) {
        let mut pending: Vec<(String, E, u8, bool)> = self
            .vals
            .iter()
            .filter(|v| !v.read.get() && !v.src.starts_with('@'))
            .filter_map(|v| match v.ty {
                Ty::V(e, w) if e != E::Bool => Some((v.src.clone(), e, w, v.frag)),
                _ => None,
            })
            .collect();
        for v in &self.vals {
            if pending.iter().any(|(s, ..)| *s == v.src) {
                v.read.set(true);
            }
        }
        let mut k = 0;
        while pending.len() > 1 {
            let (a, ea, wa, fa) = pending.remove(0);
            let (b, eb, wb, fb) = pending.remove(0);
            let id = self.fresh_id(p, k, "sink");
            k += 1;
            let w = match (wa, wb) {
                (1, w) | (w, 1) => w,
                (x, y) => x.min(y),
            };
            self.nodes
                .insert(id.clone(), json!({"op": "add", "in": {"a": a, "b": b}}));
            pending.push((id, ea.widest(eb), w, fa || fb));
        }
        if let Some((src, e, w, frag)) = pending.pop() {
            self.add_out(src, Ty::V(e, w), frag);
        }
    }

    /// The output nodes, from the catalog's definitions of the `Surface` and `Vertex` outputs.
    fn output_nodes(&mut self, p: &mut Picker, n_nodes: usize) {
        let surface = output_def(OutputKind::Surface);
        let mut ins = Map::new();
        let mut out = Map::new();
        out.insert("op".into(), json!(surface.op));
        for port in surface.inputs {
            let Some(Ty::V(e, w)) = concrete(port.ty) else {
                continue;
            };
            if p.chance(65) {
                let literals = p.chance(40);
                let s = self.source(p, Want::Num(e, w), false, literals);
                ins.insert(port.name.into(), Gen::write(p, &s, e));
            }
        }
        settings(p, surface, &mut out, 50);
        out.insert("in".into(), Value::Object(ins));
        let vertex = p.chance(40);
        // Now and then a material with only a vertex output.
        if !vertex || !p.chance(10) {
            let id = self.fresh_id(p, n_nodes, "out");
            self.nodes.insert(id, Value::Object(out));
        }

        if vertex {
            let def = output_def(OutputKind::Vertex);
            let mut ins = Map::new();
            for port in def.inputs {
                let Some(Ty::V(e, w)) = concrete(port.ty) else {
                    continue;
                };
                if p.chance(70) {
                    let s = self.source(p, Want::Num(e, w), true, true);
                    ins.insert(port.name.into(), Gen::write(p, &s, e));
                }
            }
            let id = self.fresh_id(p, n_nodes + 1, "vout");
            self.nodes
                .insert(id, json!({"op": def.op, "in": Value::Object(ins)}));
        }
    }
}

/// The generic type of a node from its chosen `T` inputs: the narrowest vector width connected,
/// the widest precision of the values (literals take it), int as float for float-only ops.
fn unify(srcs: &[&Src], float_only: bool, width3: bool) -> (E, u8) {
    let mut width: Option<u8> = None;
    let mut elem: Option<E> = None;
    for s in srcs {
        let w = s.width();
        if w > 1 {
            width = Some(width.map_or(w, |cur| cur.min(w)));
        }
        if let Src::Val(_, t, _) = s {
            let e = t.elem().unwrap_or(E::Float);
            elem = Some(elem.map_or(e, |cur| cur.widest(e)));
        }
    }
    let mut e = elem.unwrap_or(E::Float);
    if float_only && e == E::Int {
        e = E::Float;
    }
    (e, if width3 { 3 } else { width.unwrap_or(1) })
}

/// A random swizzle mask of `len` components over a vector or matrix.
fn mask(p: &mut Picker, ty: Ty, len: u8) -> String {
    match ty {
        Ty::M(_, r, c) => {
            let zero_based = p.chance(50);
            (0..len)
                .map(|_| {
                    let (i, j) = (p.pick(r as usize), p.pick(c as usize));
                    if zero_based {
                        format!("_m{i}{j}")
                    } else {
                        format!("_{}{}", i + 1, j + 1)
                    }
                })
                .collect()
        }
        Ty::V(_, w) => {
            let set: &[char] = if p.chance(50) {
                &['x', 'y', 'z', 'w']
            } else {
                &['r', 'g', 'b', 'a']
            };
            (0..len).map(|_| set[p.pick(w as usize)]).collect()
        }
        _ => unreachable!("no swizzle of a resource"),
    }
}

/// `v` with a swizzle of `len` components appended to its source.
fn swizzled(p: &mut Picker, v: &Val, len: u8) -> (String, Ty) {
    let m = mask(p, v.ty, len);
    (format!("{}.{m}", v.src), Ty::V(v.ty.elem().unwrap(), len))
}

// ---------------------------------------------------------------------------------------------
// The generator's model of the catalog: read from `catalog::all()`, with a few exceptions.

/// Ops whose definition does not say enough to generate them (an `Any` port or a `Computed`
/// output), each with a hand-written rule in `Gen::special` and the reason.
pub const SPECIAL: &[(&str, &str)] = &[
    (
        "constant",
        "its type comes from the `value` and `type` settings",
    ),
    ("property", "its type is the named property's"),
    (
        "cast",
        "the `to` setting is a type that must fit the input's shape",
    ),
    ("swizzle", "the `mask` setting must fit the input's width"),
    ("split", "one output per component of the input"),
    ("combine", "the width is the highest component connected"),
    ("append", "the widths of `a` and `b` add up to at most 4"),
    ("mul", "matrix and vector shapes must agree"),
    (
        "custom_wgsl",
        "its ports are declared by its `inputs` and `outputs` settings",
    ),
    ("subgraph", "its ports are its file's (none is generated)"),
    ("reroute", "its output is its input, of any value type"),
];

/// Ops that need the fragment stage (screen-space derivatives): their values never feed the
/// vertex output. `fragment_only_ops_are_the_ones_the_vertex_stage_rejects` checks the list
/// against the compiler, op by op.
pub const FRAGMENT_ONLY: &[&str] = &["ddx", "ddy", "fwidth"];

/// Number settings that take whole numbers only (the catalog gives their bounds, not that).
const WHOLE_NUMBER_SETTINGS: &[(&str, &str)] = &[("uv", "set")];

/// Ops the random documents never draw (weight 0), with why: they still have a rule, for the
/// documents made op by op (`vertex_stage_document`).
pub const NOT_DRAWN: &[(&str, &str)] = &[
    (
        "reroute",
        "the identity on its input: drawing it would change every random graph (the statistical \
         checks were tuned on these); the oracle, every_node and the editor's same-WGSL tests cover it",
    ),
    (
        "custom_wgsl",
        "hand-written code: the evaluators of these tests (the graph crate's, without codegen's \
         interpreter) cannot run it, and drawing it would change every random graph; \
         codegen/tests/custom_wgsl.rs and the example's tests cover it",
    ),
];

/// How often an op is drawn, where not 1 (a new catalog op gets weight 1 automatically).
const WEIGHTS: &[(&str, usize)] = &[
    ("reroute", 0),
    ("custom_wgsl", 0),
    ("uv", 3),
    ("position", 3),
    ("normal", 3),
    ("tangent", 2),
    ("view_dir", 3),
    ("time", 2),
    ("light_dir", 2),
    ("constant", 6),
    ("property", 3),
    ("add", 5),
    ("subtract", 2),
    ("multiply", 5),
    ("divide", 2),
    ("one_minus", 2),
    ("saturate", 2),
    ("pow", 3),
    ("lerp", 3),
    ("clamp", 2),
    ("smoothstep", 2),
    ("dot", 3),
    ("normalize", 3),
    ("length", 2),
    ("sin", 2),
    ("swizzle", 4),
    ("split", 3),
    ("combine", 3),
    ("append", 3),
    ("cast", 4),
    ("mul", 3),
    ("texture_sample", 4),
    ("normal_unpack", 3),
    ("fresnel", 2),
    ("lambert", 2),
    ("phong", 2),
    ("blinn_phong", 2),
];

fn elem_of(e: Elem) -> E {
    match e {
        Elem::Bool => E::Bool,
        Elem::Int => E::Int,
        Elem::Fixed => E::Fixed,
        Elem::Half => E::Half,
        Elem::Float => E::Float,
    }
}

fn ty_of(t: Type) -> Ty {
    match t {
        Type::Vector { elem, width } => Ty::V(elem_of(elem), width),
        Type::Matrix { elem, rows, cols } => Ty::M(elem_of(elem), rows, cols),
        Type::Texture2d => Ty::Tex,
        Type::TextureCube => Ty::Cube,
    }
}

/// The generator's type of a concrete port.
fn concrete(t: PortType) -> Option<Ty> {
    match t {
        PortType::Concrete(t) => Some(ty_of(t)),
        _ => None,
    }
}

/// Writes the settings of `def`: a required one always, an optional one `percent`% of the time,
/// a choice drawn from its words and a number from its bounds.
fn settings(p: &mut Picker, def: &NodeDef, n: &mut Map<String, Value>, percent: usize) {
    for s in def.settings {
        if !s.required && !p.chance(percent) {
            continue;
        }
        let value = match s.kind {
            SettingKind::Choice(words) => json!(p.choose(words)),
            SettingKind::Number { min, max } => {
                if WHOLE_NUMBER_SETTINGS.contains(&(def.op, s.name)) {
                    let (lo, hi) = (min.ceil(), max.floor());
                    num(lo + p.pick((hi - lo) as usize + 1) as f64)
                } else {
                    num(min + (max - min) * p.choose(UNIT))
                }
            }
            // Not derivable (`derivable` says so): such ops are in `SPECIAL`.
            SettingKind::Type
            | SettingKind::Literal
            | SettingKind::Text
            | SettingKind::PropertyName
            | SettingKind::Ports => continue,
        };
        n.insert(s.name.into(), value);
    }
}

fn output_def(kind: OutputKind) -> &'static NodeDef {
    catalog::all()
        .iter()
        .find(|d| d.output == kind)
        .expect("the catalog has a surface and a vertex output")
}

/// Why `Gen::derived` cannot generate `def` from its definition, if it cannot.
fn not_derivable(def: &NodeDef) -> Option<String> {
    for port in def.inputs {
        let ok = match port.ty {
            PortType::Concrete(t) => match ty_of(t) {
                Ty::V(e, _) => e != E::Bool,
                Ty::Tex | Ty::Cube => def.output == OutputKind::None,
                Ty::M(..) => false,
            },
            PortType::Generic | PortType::Generic3 => def.output == OutputKind::None,
            PortType::Any => false,
        };
        if !ok {
            return Some(format!("input `{}` is {:?}", port.name, port.ty));
        }
    }
    for o in def.outputs {
        let ok = match o.ty {
            OutputType::Concrete(t) => matches!(ty_of(t), Ty::V(e, _) if e != E::Bool),
            OutputType::Generic | OutputType::GenericScalar => true,
            OutputType::Computed => false,
        };
        if !ok {
            return Some(format!("output `{}` is {:?}", o.name, o.ty));
        }
    }
    for s in def.settings {
        if !matches!(s.kind, SettingKind::Choice(_) | SettingKind::Number { .. }) {
            return Some(format!("setting `{}` is {:?}", s.name, s.kind));
        }
    }
    None
}

/// What the generator's model misses of the catalog: an op it neither derives nor has a rule
/// for, and exceptions that name no op of the catalog or are no longer needed. Empty when the
/// model is complete.
pub fn model_gaps() -> Vec<String> {
    let mut gaps = Vec::new();
    for def in catalog::all().iter().filter(|d| generated(d)) {
        let special = SPECIAL.iter().any(|(op, _)| *op == def.op);
        match (not_derivable(def), special) {
            (Some(why), false) => gaps.push(format!(
                "`{}`: {why}; derive it in `Gen::derived` or give it a rule in `SPECIAL`",
                def.op
            )),
            (None, true) => gaps.push(format!(
                "`{}` is in `SPECIAL` but derivable from its definition",
                def.op
            )),
            (Some(_), true) if def.output != OutputKind::None => {
                gaps.push(format!("`{}` is an output node in `SPECIAL`", def.op))
            }
            _ => {}
        }
    }
    let known = |op: &str| catalog::lookup(op).is_some();
    let names = SPECIAL
        .iter()
        .map(|(op, _)| *op)
        .chain(FRAGMENT_ONLY.iter().copied())
        .chain(WHOLE_NUMBER_SETTINGS.iter().map(|(op, _)| *op))
        .chain(WEIGHTS.iter().map(|(op, _)| *op));
    for op in names {
        if !known(op) {
            gaps.push(format!(
                "`{op}` is listed in the generator but not in the catalog"
            ));
        }
    }
    for (op, setting) in WHOLE_NUMBER_SETTINGS {
        if !catalog::lookup(op).is_some_and(|d| {
            d.setting(setting)
                .is_some_and(|s| matches!(s.kind, SettingKind::Number { .. }))
        }) {
            gaps.push(format!("`{op}` has no number setting `{setting}`"));
        }
    }
    for kind in [OutputKind::Surface, OutputKind::Vertex] {
        if !catalog::all().iter().any(|d| d.output == kind) {
            gaps.push(format!("the catalog has no {kind:?} output"));
        }
    }
    gaps
}

/// Whether the generator makes nodes of `def`: not a subgraph node (`Category::Graph`), whose
/// ports come from a file of its own; graph/tests/subgraphs.rs tests those.
pub fn generated(def: &NodeDef) -> bool {
    def.category != catalog::Category::Graph
}

/// The ops the generator draws (every catalog op but the outputs and the subgraph node), with
/// their weights.
fn ops() -> &'static [(&'static str, usize)] {
    static OPS: std::sync::OnceLock<Vec<(&'static str, usize)>> = std::sync::OnceLock::new();
    OPS.get_or_init(|| {
        catalog::all()
            .iter()
            .filter(|d| d.output == OutputKind::None && generated(d))
            .map(|d| {
                let w = WEIGHTS
                    .iter()
                    .find(|(op, _)| *op == d.op)
                    .map_or(1, |e| e.1);
                (d.op, w)
            })
            .collect()
    })
}

fn pick_op(p: &mut Picker) -> &'static str {
    let ops = ops();
    let total: usize = ops.iter().map(|(_, w)| w).sum();
    let mut k = p.pick(total);
    for (op, w) in ops {
        if k < *w {
            return op;
        }
        k -= w;
    }
    unreachable!()
}

/// A document where one node of `op` (made as the generator makes it, from fixed choices)
/// feeds the vertex output, with a value of each type around for it to read; `None` when the
/// generator could not make the node.
pub fn vertex_stage_document(op: &str, salt: u64) -> Option<String> {
    let mut g = Gen {
        vals: Vec::new(),
        props: Vec::new(),
        nodes: Map::new(),
        taken_ids: HashSet::new(),
    };
    let mut props = Map::new();
    for (name, ty, decl) in [
        ("_T", Ty::Tex, json!({"type": "texture2d"})),
        ("_C", Ty::Cube, json!({"type": "texturecube"})),
        ("_M", Ty::M(E::Float, 4, 4), json!({"type": "float4x4"})),
        ("_V", Ty::V(E::Float, 4), json!({"type": "float4"})),
    ] {
        g.props.push((name.to_owned(), ty));
        g.add_out(format!("@{name}"), ty, false);
        props.insert(name.into(), decl);
    }
    let mut p = Picker {
        idx: &[],
        pos: 0,
        salt,
    };
    let (node, outs) = g.node(&mut p, op)?;
    let first = outs.first()?;
    let src = format!("n{}", first.src);
    let src = match first.ty {
        Ty::V(e, 2) if e != E::Bool => format!("{src}.xyx"),
        Ty::V(e, _) if e != E::Bool => src,
        _ => return None,
    };
    let vdef = output_def(OutputKind::Vertex);
    let mut vins = Map::new();
    vins.insert(vdef.inputs.first()?.name.into(), json!(src));
    let doc = json!({
        "matgraph": 1,
        "properties": props,
        "nodes": {
            "n": node,
            "vout": {"op": vdef.op, "in": vins},
        },
    });
    Some(doc.to_string())
}

/// The JSON text of the document a plan describes.
pub fn document(plan: &Plan) -> String {
    let mut g = Gen {
        vals: Vec::new(),
        props: Vec::new(),
        nodes: Map::new(),
        taken_ids: HashSet::new(),
    };
    let mut props = Map::new();
    for (i, choices) in plan.props.iter().enumerate() {
        let mut p = Picker {
            idx: choices,
            pos: 0,
            salt: plan.salt ^ ((i as u64) << 32),
        };
        let (name, decl) = g.property(&mut p, i);
        props.insert(name, decl);
    }
    for (i, choices) in plan.nodes.iter().enumerate() {
        let mut p = Picker {
            idx: choices,
            pos: 0,
            salt: plan.salt.wrapping_add(i as u64 * 7919),
        };
        let id = g.fresh_id(&mut p, i, "n");
        let mut made = None;
        for _ in 0..4 {
            let op = pick_op(&mut p);
            if let Some(m) = g.node(&mut p, op) {
                made = Some(m);
                break;
            }
        }
        let (node, outs) = made.unwrap_or_else(|| {
            let mut n = Map::new();
            n.insert("op".into(), json!("time"));
            let v = Val {
                src: String::new(),
                ty: Ty::V(E::Float, 1),
                frag: false,
                read: Default::default(),
            };
            (n, vec![v])
        });
        for (k, mut v) in outs.into_iter().enumerate() {
            // `id` for the default output (sometimes `id.out`), `id.port` for named outputs.
            v.src = if v.src.is_empty() {
                if p.chance(10) {
                    format!("{id}.out")
                } else {
                    id.clone()
                }
            } else if k == 0 && p.chance(50) {
                id.clone()
            } else {
                format!("{id}{}", v.src)
            };
            g.vals.push(v);
        }
        g.nodes.insert(id, Value::Object(node));
    }
    let mut p = Picker {
        idx: &plan.outputs,
        pos: 0,
        salt: plan.salt.rotate_left(17),
    };
    if p.chance(70) {
        g.sink(&mut p);
    }
    g.output_nodes(&mut p, plan.nodes.len());

    let mut doc = Map::new();
    doc.insert("matgraph".into(), json!(1));
    let name = match p.pick(4) {
        0 => "random \"graph\" */ // \u{2028} \n end".to_owned(),
        _ => format!("random {}", plan.salt % 1000),
    };
    doc.insert("name".into(), json!(name));
    if !props.is_empty() || p.chance(50) {
        doc.insert("properties".into(), Value::Object(props));
    }
    doc.insert("nodes".into(), Value::Object(g.nodes));
    if p.chance(5) {
        doc.insert("editor".into(), json!({"zoom": 1.5}));
    }
    serde_json::to_string_pretty(&Value::Object(doc)).unwrap()
}

// ---------------------------------------------------------------------------------------------
// Shared by the oracles (declared against all-float here, GPU against the reference in preview).

/// The unit roundoff of f16 (2^-11).
pub const U16: f64 = 1.0 / 2048.0;

/// Probe points with every input away from special values.
pub fn oracle_probes() -> Vec<Probe> {
    let n = |v: [f64; 3]| {
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        v.map(|x| x / l)
    };
    vec![
        Probe {
            normal: n([0.2, 0.3, 0.93]),
            tangent: [0.98, -0.06, -0.19, 1.0],
            view_dir: n([0.1, -0.2, 0.97]),
            light_dir: n([-0.5, 0.6, 0.8]),
            light_color: [0.9, 0.8, 0.7],
            ambient: [0.1, 0.1, 0.12],
            uv0: [0.3, 0.7],
            uv1: [0.6, 0.2],
            color: [0.8, 0.6, 0.4, 0.9],
            time: 1.25,
            position: [0.1, 0.2, 0.7],
            ..Probe::default()
        },
        Probe {
            normal: n([-0.6, 0.1, 0.5]),
            tangent: [0.0, 1.0, 0.0, -1.0],
            view_dir: n([0.3, 0.3, 0.9]),
            light_dir: n([0.7, -0.2, 0.4]),
            light_color: [1.5, 1.2, 1.0],
            ambient: [0.05, 0.07, 0.1],
            uv0: [1.7, -0.4],
            uv1: [0.05, 0.95],
            color: [0.2, 0.9, 0.5, 0.4],
            time: 7.5,
            position: [-0.4, 0.5, 0.3],
            ..Probe::default()
        },
    ]
}

/// The material and probe with every leaf scaled by 1 + sign(k) * u (k counts the leaves).
pub fn perturbed(
    material: &Material,
    probe: &Probe,
    sign: &dyn Fn(usize) -> f64,
) -> (Material, Probe) {
    perturbed_by(material, probe, sign, U16)
}

/// The material and probe with every leaf scaled by 1 + sign(k) * `eps`.
pub fn perturbed_by(
    material: &Material,
    probe: &Probe,
    sign: &dyn Fn(usize) -> f64,
    eps: f64,
) -> (Material, Probe) {
    let mut k = 0;
    let mut f = |x: &mut f64| {
        *x *= 1.0 + sign(k) * eps;
        k += 1;
    };
    let m = material.with_constants(|ty, v| {
        if ty.elem().is_some_and(matgraph_graph::Elem::is_float) {
            v.iter_mut().for_each(&mut f);
        }
    });
    let mut p = probe.clone();
    for v in [
        &mut p.position[..],
        &mut p.normal[..],
        &mut p.tangent[..3],
        &mut p.view_dir[..],
        &mut p.light_dir[..],
        &mut p.light_color[..],
        &mut p.ambient[..],
        &mut p.uv0[..],
        &mut p.uv1[..],
        &mut p.color[..],
        std::slice::from_mut(&mut p.time),
    ] {
        v.iter_mut().for_each(&mut f);
    }
    for prop in material.properties() {
        if prop
            .value_type()
            .elem()
            .is_some_and(matgraph_graph::Elem::is_float)
        {
            let mut v = prop.default.clone();
            v.iter_mut().for_each(&mut f);
            p.properties.push((prop.name.clone(), v));
        }
    }
    (m, p)
}

// ---------------------------------------------------------------------------------------------
// What a value computed in a precision mode may be off by, against the exact (f64) value.
//
// Per mode each live expression rounds in its precision: f32 (unit roundoff 2^-24) for float,
// and for half and fixed as declared with shader-f16 f16 (2^-11), without it f32; all-float
// makes everything f32; strict rounds fixed to steps of 1/256 (half a step, 1/512, absolute:
// fixed values are within [-2, 2]). To first order the output is off by at most the sum of
// those units times the largest magnitude among the rounded values (and the output's), for
// well-conditioned operations, plus what the graph's conditioning amplifies: measured, not
// guessed, as the change of the exact output when every leaf (inputs, property values, float
// literals) is perturbed by the mode's largest unit (+, -, alternating), four times over. On
// the GPU every built-in may be a few ulps off (4 units per operation) and Vulkan bounds sin
// and cos by 2^-11 absolute only. Points the first-order bound cannot describe are skipped with
// a reason: a non-finite or out-of-range value, a value below its precision's normal range
// (f16 2^-14, f32 2^-126) or under fixed's step, a fixed value outside [-2, 2] (the strict
// clamp is a semantic change, not rounding), or an output that the leaf perturbations move by
// more than 1% (a discontinuity at its threshold, catastrophic cancellation).

/// The precision modes (precision, shader-f16); all-float ignores shader-f16.
pub const MODES: [(Precision, bool); 5] = [
    (Precision::Declared, false),
    (Precision::Declared, true),
    (Precision::AllFloat, false),
    (Precision::Strict, false),
    (Precision::Strict, true),
];

/// The unit roundoff of f32 (2^-24).
pub const U32: f64 = 1.0 / 16_777_216.0;
/// Half a step of the strict mode's fixed (steps of 1/256).
pub const FIXED_HALF_STEP: f64 = 1.0 / 512.0;
const F32_MIN_NORMAL: f64 = f32::MIN_POSITIVE as f64;
const F16_NORMAL: f64 = 6.103515625e-5;

/// How one element kind rounds in a mode.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Rounding {
    Exact,
    F32,
    F16,
    Fixed,
}

pub fn rounding_of(elem: Elem, precision: Precision, f16: bool) -> Rounding {
    let half = if f16 && precision != Precision::AllFloat {
        Rounding::F16
    } else {
        Rounding::F32
    };
    match elem {
        Elem::Int | Elem::Bool => Rounding::Exact,
        Elem::Float => Rounding::F32,
        Elem::Half => half,
        Elem::Fixed if precision == Precision::Strict => Rounding::Fixed,
        Elem::Fixed => half,
    }
}

/// The exact value of each compared component and how far a value of the mode may be from it.
#[derive(Clone, Debug)]
pub struct Expected {
    pub exact: Vec<f64>,
    pub tolerance: Vec<f64>,
}

impl Expected {
    /// The first component of `got` beyond its tolerance (a NaN is beyond every tolerance).
    pub fn first_miss(&self, got: &[f64]) -> Option<String> {
        if got.len() != self.exact.len() {
            return Some(format!(
                "{} components, expected {}",
                got.len(),
                self.exact.len()
            ));
        }
        (0..got.len()).find_map(|c| {
            let d = (got[c] - self.exact[c]).abs();
            (d.is_nan() || d > self.tolerance[c]).then(|| {
                format!(
                    "component {c}: {} against the exact {}, {d:e} off (bound {:e})",
                    got[c], self.exact[c], self.tolerance[c]
                )
            })
        })
    }

    /// The largest share of its tolerance that `got` uses.
    pub fn share(&self, got: &[f64]) -> f64 {
        (0..got.len().min(self.exact.len()))
            .map(|c| (got[c] - self.exact[c]).abs() / self.tolerance[c])
            .fold(0.0, f64::max)
    }
}

/// The values of `outputs` (the components of these expressions, concatenated) at `probe`.
fn components(values: &[matgraph_graph::eval::Value], outputs: &[Handle]) -> Vec<f64> {
    outputs
        .iter()
        .flat_map(|h| values[h.index()].as_slice().to_vec())
        .collect()
}

/// The exact value of `outputs` at `probe` and the bound of the mode (`gpu`: the GPU's
/// built-ins are a few ulps off and its sin and cos 2^-11), or why the point is skipped.
pub fn expected(
    material: &Material,
    probe: &Probe,
    outputs: &[Handle],
    (precision, f16): (Precision, bool),
    gpu: bool,
) -> Result<Expected, &'static str> {
    let eval = |m: &Material, p: &Probe| {
        matgraph_reference::probe_values(m, p, &[], Emulation::EXACT).expect("probe")
    };
    let values = eval(material, probe);
    let module = material.module();
    let live = module.reachable(outputs.iter().copied());
    let exact = components(&values, outputs);
    if exact.iter().any(|x| !x.is_finite()) {
        return Err("non-finite");
    }
    // A guard's floor (rsqrt of the smallest normal f32 is 9.2e18) makes such values: how the
    // floor's argument rounds is no leaf's relative perturbation.
    if exact.iter().any(|x| x.abs() > 1e15) {
        return Err("beyond 1e15 (a guard's floor)");
    }
    let ops = if gpu { 4.0 } else { 1.0 };
    let (mut units, mut largest, mut leaf) = (0.0f64, 0.0f64, 0.0f64);
    for (i, e) in module.exprs.iter().enumerate() {
        let Some(elem) = e.ty.elem() else { continue };
        if !live[i] {
            continue;
        }
        let v = values[i].as_slice();
        let magnitude = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let unit = match rounding_of(elem, precision, f16) {
            Rounding::Exact => continue,
            Rounding::F32 => {
                if v.iter().any(|x| *x != 0.0 && x.abs() < F32_MIN_NORMAL) {
                    return Err("below f32 normal range");
                }
                if !magnitude.is_finite() || magnitude > 1e30 {
                    return Err("beyond f32 range");
                }
                ops * U32
            }
            Rounding::F16 => {
                // Below 2^-14 f16 rounds absolutely and can cross a discontinuity at 0 (0^n),
                // which relative leaf perturbations never reach.
                if v.iter().any(|x| *x != 0.0 && x.abs() < F16_NORMAL) {
                    return Err("below f16 normal range");
                }
                if !magnitude.is_finite() || magnitude > 65504.0 {
                    return Err("beyond f16 range");
                }
                ops * U16
            }
            Rounding::Fixed => {
                if magnitude > 2.0 {
                    return Err("fixed outside [-2, 2]");
                }
                if v.iter().any(|x| *x != 0.0 && x.abs() < 1.0 / 256.0) {
                    return Err("below fixed's step");
                }
                FIXED_HALF_STEP
            }
        };
        let trig = matches!(
            e.op,
            matgraph_graph::ir::Op::Unary(
                matgraph_graph::ir::UnaryOp::Sin | matgraph_graph::ir::UnaryOp::Cos,
                _
            )
        );
        let unit = if gpu && trig {
            unit.max(1.0 / 2048.0)
        } else {
            unit
        };
        units += unit;
        largest = largest.max(magnitude);
        leaf = leaf.max(unit);
    }
    let signs: [&dyn Fn(usize) -> f64; 3] = [&|_| 1.0, &|_| -1.0, &|k| {
        if k % 2 == 0 { 1.0 } else { -1.0 }
    }];
    let mut delta = vec![0.0f64; exact.len()];
    for s in signs {
        let (pm, pp) = perturbed_by(material, probe, s, leaf);
        let v = components(&eval(&pm, &pp), outputs);
        for c in 0..exact.len() {
            delta[c] = delta[c].max((v[c] - exact[c]).abs());
        }
    }
    let mut tolerance = Vec::with_capacity(exact.len());
    for c in 0..exact.len() {
        let scale = exact[c].abs().max(1.0);
        if delta[c].is_nan() || delta[c] > 0.01 * scale {
            return Err("ill-conditioned");
        }
        // The output's own rounding counts once more.
        tolerance.push((units + leaf) * scale.max(largest) + 4.0 * delta[c]);
    }
    Ok(Expected { exact, tolerance })
}

/// The material with every float literal and property default scaled by `1 + k` (a wrong
/// value for the can-fail controls), the probe's property values following.
pub fn scaled_constants(material: &Material, probe: &Probe, k: f64) -> (Material, Probe) {
    let m = material.with_constants(|ty, v| {
        if ty.elem().is_some_and(Elem::is_float) {
            v.iter_mut().for_each(|x| *x *= 1.0 + k);
        }
    });
    let mut p = probe.clone();
    for prop in material.properties() {
        if prop.value_type().elem().is_some_and(Elem::is_float) {
            p.properties.push((
                prop.name.clone(),
                prop.default.iter().map(|x| x * (1.0 + k)).collect(),
            ));
        }
    }
    (m, p)
}
