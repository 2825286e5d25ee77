//! The random well-typed document generator of `codegen/tests/random_graphs.rs`, shared with
//! `preview/tests/random_probes.rs` (included there with `#[path]`).
//!
//! It keeps its own model of the spec's type rules (section 2) and of each op's ports, and draws
//! every input from an earlier node, a property or a literal of a fitting type (swizzling where
//! a width has to change), so that most documents type-check.
#![allow(dead_code)]

use matgraph_graph::Material;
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
        let mut n = Map::new();
        n.insert("op".into(), json!(op));
        let mut ins = Map::new();
        let mut outs: Vec<(Option<&'static str>, Ty, bool)> = Vec::new();
        let space = |p: &mut Picker, n: &mut Map<String, Value>| {
            if p.chance(70) {
                let s = p.choose(&["object", "world", "view", "tangent"]);
                n.insert("space".into(), json!(s));
            }
        };
        // Optional concrete inputs: (port, width); connected with probability 60%.
        let concrete =
            |g: &Gen, p: &mut Picker, ins: &mut Map<String, Value>, ports: &[(&str, E, u8)]| {
                let mut frag = false;
                for &(port, e, w) in ports {
                    if p.chance(60) {
                        let s = g.source(p, Want::Num(e, w), false, true);
                        frag |= s.frag();
                        ins.insert(port.into(), Gen::write(p, &s, e));
                    }
                }
                frag
            };
        match op {
            "uv" => {
                if p.chance(60) {
                    n.insert("set".into(), json!(p.pick(2)));
                }
                outs.push((None, Ty::V(E::Float, 2), false));
            }
            "position" | "normal" | "tangent" | "view_dir" => {
                space(p, &mut n);
                outs.push((None, Ty::V(E::Float, 3), false));
            }
            "vertex_color" => outs.push((None, Ty::V(E::Float, 4), false)),
            "time" => outs.push((None, Ty::V(E::Float, 1), false)),
            "light_dir" | "light_color" | "camera_pos" => {
                outs.push((None, Ty::V(E::Float, 3), false))
            }
            "world_refl" => {
                let f = concrete(self, p, &mut ins, &[("normal", E::Float, 3)]);
                outs.push((None, Ty::V(E::Float, 3), f));
            }
            "ambient" => {
                let f = concrete(self, p, &mut ins, &[("k_ambient", E::Float, 3)]);
                outs.push((None, Ty::V(E::Float, 3), f));
            }
            "lambert" => {
                let f = concrete(
                    self,
                    p,
                    &mut ins,
                    &[
                        ("normal", E::Float, 3),
                        ("light_dir", E::Float, 3),
                        ("light_color", E::Float, 3),
                        ("albedo", E::Float, 3),
                    ],
                );
                outs.push((None, Ty::V(E::Float, 3), f));
            }
            "phong" | "blinn_phong" => {
                let f = concrete(
                    self,
                    p,
                    &mut ins,
                    &[
                        ("normal", E::Float, 3),
                        ("light_dir", E::Float, 3),
                        ("view_dir", E::Float, 3),
                        ("light_color", E::Float, 3),
                        ("shininess", E::Float, 1),
                        ("k_specular", E::Float, 3),
                    ],
                );
                if p.chance(70) {
                    n.insert("method".into(), json!(p.choose(&["exact", "schlick"])));
                }
                outs.push((None, Ty::V(E::Float, 3), f));
            }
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
            "texture_sample" | "texture_sample_lod" | "cube_sample" => {
                let want = if op == "cube_sample" {
                    Ty::Cube
                } else {
                    Ty::Tex
                };
                let i = self.pick_val(p, |v| v.ty == want)?;
                ins.insert("texture".into(), json!(self.vals[i].src));
                let mut frag = false;
                if op == "cube_sample" {
                    let s = self.source(p, Want::Num(E::Float, 3), false, true);
                    frag |= s.frag();
                    ins.insert("dir".into(), Gen::write(p, &s, E::Float));
                } else {
                    frag |= concrete(self, p, &mut ins, &[("uv", E::Float, 2)]);
                    if op == "texture_sample_lod" {
                        frag |= concrete(self, p, &mut ins, &[("lod", E::Float, 1)]);
                    }
                }
                outs.push((Some("rgba"), Ty::V(E::Float, 4), frag));
            }
            "normal_unpack" => {
                let s = self.source(p, Want::Num(E::Float, 4), false, true);
                let mut frag = s.frag();
                ins.insert("packed".into(), Gen::write(p, &s, E::Float));
                frag |= concrete(self, p, &mut ins, &[("scale", E::Float, 1)]);
                if p.chance(70) {
                    n.insert("encoding".into(), json!(p.choose(&["rgb", "ag", "rg"])));
                }
                outs.push((None, Ty::V(E::Float, 3), frag));
            }
            "tiling_offset" => {
                let f = concrete(
                    self,
                    p,
                    &mut ins,
                    &[
                        ("uv", E::Float, 2),
                        ("tiling", E::Float, 2),
                        ("offset", E::Float, 2),
                    ],
                );
                outs.push((None, Ty::V(E::Float, 2), f));
            }
            "fresnel" => {
                let mut frag = false;
                let mut ty = Ty::V(E::Float, 1);
                if p.chance(70) {
                    let s = self.source(p, Want::Generic, false, true);
                    frag |= s.frag();
                    let (e, w) = unify(&[&s], true, false);
                    ty = Ty::V(e, w);
                    ins.insert("f0".into(), Gen::write(p, &s, e));
                }
                frag |= concrete(
                    self,
                    p,
                    &mut ins,
                    &[("normal", E::Float, 3), ("view_dir", E::Float, 3)],
                );
                outs.push((None, ty, frag));
            }
            _ => {
                // Generic math: (ports, optional ports, float_only, scalar result, width 3).
                let (ports, optional, float_only, scalar, w3): (
                    &[&str],
                    &[&str],
                    bool,
                    bool,
                    bool,
                ) = match op {
                    "add" | "subtract" | "multiply" | "divide" | "min" | "max" => {
                        (&["a", "b"], &[], false, false, false)
                    }
                    "dot" | "distance" => (&["a", "b"], &[], true, true, false),
                    "pow" => (&["a", "b"], &[], true, false, false),
                    "step" => (&["edge", "in"], &[], true, false, false),
                    "reflect" => (&["i", "n"], &[], true, false, false),
                    "cross" => (&["a", "b"], &[], true, false, true),
                    "clamp" => (&["in", "min", "max"], &["min", "max"], false, false, false),
                    "lerp" => (&["a", "b", "t"], &[], true, false, false),
                    "smoothstep" => (&["edge0", "edge1", "in"], &[], true, false, false),
                    "length" => (&["in"], &[], true, true, false),
                    "negate" | "abs" | "one_minus" => (&["in"], &[], false, false, false),
                    _ => (&["in"], &[], true, false, false),
                };
                let derivative = matches!(op, "ddx" | "ddy" | "fwidth");
                let mut srcs: Vec<(&str, Src)> = Vec::new();
                for &port in ports {
                    if optional.contains(&port) && p.chance(35) {
                        continue;
                    }
                    let want = if w3 {
                        Want::Num(E::Float, 3)
                    } else {
                        Want::Generic
                    };
                    srcs.push((port, self.source(p, want, false, true)));
                }
                let refs: Vec<&Src> = srcs.iter().map(|(_, s)| s).collect();
                let (e, w) = unify(&refs, float_only, w3);
                let frag = derivative || refs.iter().any(|s| s.frag());
                for (port, s) in &srcs {
                    ins.insert((*port).into(), Gen::write(p, s, e));
                }
                if op == "pow" && p.chance(60) {
                    n.insert("method".into(), json!(p.choose(&["exact", "schlick"])));
                }
                outs.push((None, Ty::V(e, if scalar { 1 } else { w }), frag));
            }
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

    fn output_nodes(&mut self, p: &mut Picker, n_nodes: usize) {
        let mut ins = Map::new();
        let mut out = Map::new();
        out.insert("op".into(), json!("surface_output"));
        for (port, e, w) in [
            ("albedo", E::Float, 3),
            ("normal", E::Float, 3),
            ("emission", E::Float, 3),
            ("specular", E::Half, 1),
            ("gloss", E::Fixed, 1),
            ("specular_color", E::Float, 3),
            ("alpha", E::Fixed, 1),
        ] {
            if p.chance(65) {
                let literals = p.chance(40);
                let s = self.source(p, Want::Num(e, w), false, literals);
                ins.insert(port.into(), Gen::write(p, &s, e));
            }
        }
        if p.chance(80) {
            let l = p.choose(&["unlit", "lambert", "phong", "blinn_phong"]);
            out.insert("lighting".into(), json!(l));
        }
        if p.chance(50) {
            out.insert(
                "blend".into(),
                json!(p.choose(&["opaque", "alpha", "additive"])),
            );
        }
        if p.chance(30) {
            out.insert("alpha_clip".into(), num(p.choose(UNIT)));
        }
        if p.chance(30) {
            out.insert("method".into(), json!(p.choose(&["exact", "schlick"])));
        }
        out.insert("in".into(), Value::Object(ins));
        let vertex = p.chance(40);
        // Now and then a material with only a vertex output.
        if !vertex || !p.chance(10) {
            let id = self.fresh_id(p, n_nodes, "out");
            self.nodes.insert(id, Value::Object(out));
        }

        if vertex {
            let mut ins = Map::new();
            for port in ["position", "normal"] {
                if p.chance(70) {
                    let s = self.source(p, Want::Num(E::Float, 3), true, true);
                    ins.insert(port.into(), Gen::write(p, &s, E::Float));
                }
            }
            let id = self.fresh_id(p, n_nodes + 1, "vout");
            self.nodes
                .insert(id, json!({"op": "vertex_output", "in": Value::Object(ins)}));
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

/// Weighted op table.
const OPS: &[(&str, usize)] = &[
    ("uv", 3),
    ("position", 3),
    ("normal", 3),
    ("tangent", 2),
    ("view_dir", 3),
    ("world_refl", 1),
    ("vertex_color", 1),
    ("time", 2),
    ("light_dir", 2),
    ("light_color", 1),
    ("camera_pos", 1),
    ("ambient", 1),
    ("constant", 6),
    ("property", 3),
    ("add", 5),
    ("subtract", 2),
    ("multiply", 5),
    ("divide", 2),
    ("min", 1),
    ("max", 1),
    ("negate", 1),
    ("one_minus", 2),
    ("abs", 1),
    ("floor", 1),
    ("fract", 1),
    ("saturate", 2),
    ("pow", 3),
    ("lerp", 3),
    ("clamp", 2),
    ("step", 1),
    ("smoothstep", 2),
    ("dot", 3),
    ("cross", 1),
    ("distance", 1),
    ("reflect", 1),
    ("normalize", 3),
    ("length", 2),
    ("sqrt", 1),
    ("rsqrt", 1),
    ("log2", 1),
    ("exp2", 1),
    ("sin", 2),
    ("cos", 1),
    ("ddx", 1),
    ("ddy", 1),
    ("fwidth", 1),
    ("swizzle", 4),
    ("split", 3),
    ("combine", 3),
    ("append", 3),
    ("cast", 4),
    ("mul", 3),
    ("texture_sample", 4),
    ("texture_sample_lod", 1),
    ("cube_sample", 1),
    ("normal_unpack", 3),
    ("tiling_offset", 1),
    ("fresnel", 2),
    ("lambert", 2),
    ("phong", 2),
    ("blinn_phong", 2),
];

fn pick_op(p: &mut Picker) -> &'static str {
    let total: usize = OPS.iter().map(|(_, w)| w).sum();
    let mut k = p.pick(total);
    for (op, w) in OPS {
        if k < *w {
            return op;
        }
        k -= w;
    }
    unreachable!()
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
            } else if k == 0 && v.src == ".rgba" && p.chance(50) {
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
    let mut k = 0;
    let mut f = |x: &mut f64| {
        *x *= 1.0 + sign(k) * U16;
        k += 1;
    };
    let mut m = material.clone();
    for e in &mut m.module.exprs {
        if let matgraph_graph::ir::Op::Literal(matgraph_graph::ir::Literal(v)) = &mut e.op
            && e.ty.elem().is_some_and(matgraph_graph::Elem::is_float)
        {
            v.iter_mut().for_each(&mut f);
        }
    }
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
    for prop in &material.properties {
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
