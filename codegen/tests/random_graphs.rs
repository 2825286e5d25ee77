//! Property test: random well-typed material documents build, their WGSL validates with naga in
//! every precision mode with and without shader-f16, and the output is byte-deterministic.
//!
//! The generator keeps its own model of the spec's type rules (section 2) and of each op's ports,
//! and draws every input from an earlier node, a property or a literal of a fitting type
//! (swizzling where a width has to change), so that most documents type-check and the test
//! exercises code generation rather than the checker. A document that the compiler rejects may
//! only be rejected with user-facing errors: never E0900 (internal error), never a panic.
//!
//! `PROPTEST_CASES=2000 cargo test -p matgraph-codegen --test random_graphs` runs a longer
//! search; `success_rate` prints how many generated documents build. To shrink a failing
//! document further than proptest does, save it to a file and run
//! `MATGRAPH_MINIMIZE=path cargo test -p matgraph-codegen --test random_graphs minimize -- --ignored --nocapture`.

use matgraph_codegen::{Options, Precision};
use matgraph_graph::eval::{Emulation, Value as Ev};
use matgraph_graph::ir::{Literal, Op};
use matgraph_graph::reference::Probe;
use matgraph_graph::{Elem, Handle, Material};
use proptest::prelude::*;
use proptest::sample::Index;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, TestRunner};
use serde_json::{Map, Value, json};
use std::collections::{BTreeMap, HashSet};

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
struct Plan {
    props: Vec<Vec<Index>>,
    nodes: Vec<Vec<Index>>,
    outputs: Vec<Index>,
    salt: u64,
}

fn plan() -> impl Strategy<Value = Plan> {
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
fn document(plan: &Plan) -> String {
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
// The property.

const ALL_OPTIONS: [Options; 6] = [
    Options {
        shader_f16: false,
        precision: Precision::Declared,
    },
    Options {
        shader_f16: true,
        precision: Precision::Declared,
    },
    Options {
        shader_f16: false,
        precision: Precision::AllFloat,
    },
    Options {
        shader_f16: true,
        precision: Precision::AllFloat,
    },
    Options {
        shader_f16: false,
        precision: Precision::Strict,
    },
    Options {
        shader_f16: true,
        precision: Precision::Strict,
    },
];

/// How a document fared.
#[derive(Debug, Default, Clone, PartialEq, Eq)]
struct Outcome {
    /// Modes (of six) in which it built.
    built: usize,
    /// Error codes of the rejections (user-facing ones only), per mode.
    rejected: Vec<&'static str>,
    /// Failures that match a known bug (see `KNOWN_BUGS`), per mode.
    known: Vec<&'static str>,
}

/// Bugs found by this test and not fixed yet: (text in the failure, the regression test that
/// reproduces it), e.g. `("Division by zero", "bug_int_division_by_constant_zero")`. The
/// property tolerates these so that it keeps guarding everything else; remove an entry when its
/// regression test passes. (All six found so far are fixed.)
const KNOWN_BUGS: &[(&str, &str)] = &[];

fn known_bug(err: &str) -> Option<&'static str> {
    KNOWN_BUGS
        .iter()
        .find(|(text, _)| err.contains(text))
        .map(|(_, test)| *test)
}

fn describe(diags: &matgraph_graph::Diagnostics) -> String {
    diags
        .0
        .iter()
        .filter(|d| d.is_error())
        .map(|d| format!("{} {}", d.code, d.message))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Checks one document in every mode. `Err` names the broken invariant first (`internal error`,
/// `naga`, `nondeterministic`, ...), then the details; failures of known bugs are counted in the
/// outcome instead where `tolerate_known`.
fn check_document(text: &str, tolerate_known: bool) -> Result<Outcome, String> {
    let mut outcome = Outcome::default();
    let (material, diags) = matgraph_graph::compile(text);
    if diags.0.iter().any(|d| d.code == "E0900") {
        return Err(format!("internal error in check:\n{}", describe(&diags)));
    }
    if material.is_none() && !diags.has_errors() {
        return Err("check returned no material and no error".into());
    }
    for opts in ALL_OPTIONS {
        match check_mode(text, material.as_ref(), opts) {
            Ok(None) => outcome.built += 1,
            Ok(Some(codes)) => outcome.rejected.extend(codes),
            Err(e) => match known_bug(&e) {
                Some(bug) if tolerate_known => outcome.known.push(bug),
                _ => return Err(e),
            },
        }
    }
    Ok(outcome)
}

/// One mode: `Ok(None)` built and checked, `Ok(Some(codes))` rejected with user-facing errors.
fn check_mode(
    text: &str,
    material: Option<&matgraph_graph::Material>,
    opts: Options,
) -> Result<Option<Vec<&'static str>>, String> {
    let mode = format!("{:?} f16={}", opts.precision, opts.shader_f16);
    let (built, diags) = matgraph_codegen::build(text, &opts);
    if diags.0.iter().any(|d| d.code == "E0900") {
        return Err(format!(
            "internal error in build ({mode}):\n{}",
            describe(&diags)
        ));
    }
    let Some((m, shader)) = built else {
        if !diags.has_errors() {
            return Err(format!("build ({mode}) failed without an error"));
        }
        let mut codes: Vec<&'static str> = diags
            .0
            .iter()
            .filter(|d| d.is_error())
            .map(|d| d.code)
            .collect();
        codes.dedup();
        return Ok(Some(codes));
    };
    if diags.has_errors() {
        return Err(format!("build ({mode}) succeeded with errors"));
    }
    if let Err((msg, line)) = matgraph_codegen::validate(&shader.wgsl, opts.shader_f16) {
        return Err(format!(
            "naga rejects the WGSL ({mode}): {msg}\nline: {line:?}\n{}",
            shader.wgsl
        ));
    }
    let uses_f16 = shader.wgsl.contains("enable f16;");
    if uses_f16 != shader.interface.uses_f16 {
        return Err(format!("uses_f16 disagrees with the WGSL ({mode})"));
    }
    if uses_f16 && (!opts.shader_f16 || opts.precision == Precision::AllFloat) {
        return Err(format!("f16 used where the target has none ({mode})"));
    }
    if !uses_f16 && let Err((msg, _)) = matgraph_codegen::validate(&shader.wgsl, false) {
        return Err(format!("WGSL without f16 needs shader-f16 ({mode}): {msg}"));
    }
    // Determinism: the same text again, and the checked material through `generate`.
    let (again, _) = matgraph_codegen::build(text, &opts);
    let Some((m2, shader2)) = again else {
        return Err(format!(
            "nondeterministic: the second build failed ({mode})"
        ));
    };
    if shader2.wgsl != shader.wgsl {
        return Err(format!(
            "nondeterministic WGSL ({mode}):\n{}\n----\n{}",
            shader.wgsl, shader2.wgsl
        ));
    }
    if shader.layout_report(&m) != shader2.layout_report(&m2) {
        return Err(format!("nondeterministic layout report ({mode})"));
    }
    if let Some(mat) = material {
        match matgraph_codegen::generate(mat, &opts) {
            Ok(s) if s.wgsl == shader.wgsl => {}
            Ok(_) => return Err(format!("nondeterministic: generate differs ({mode})")),
            Err(d) => return Err(format!("generate fails ({mode}):\n{}", describe(&d))),
        }
    }
    Ok(None)
}

/// `check_document`, with panics turned into failures.
fn check_catching(text: &str, tolerate_known: bool) -> Result<Outcome, String> {
    let text = text.to_owned();
    std::panic::catch_unwind(move || check_document(&text, tolerate_known)).unwrap_or_else(|e| {
        let msg = e
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| e.downcast_ref::<&str>().map(|s| (*s).to_owned()))
            .unwrap_or_default();
        Err(format!("panic: {msg}"))
    })
}

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(200)
}

proptest! {
    #![proptest_config(Config {
        cases: cases(),
        failure_persistence: None,
        ..Config::default()
    })]

    #[test]
    fn random_graphs_build_validate_and_are_deterministic(plan in plan()) {
        let text = document(&plan);
        if let Err(e) = check_document(&text, true) {
            prop_assert!(false, "{e}\n---- document ----\n{text}");
        }
    }
}

/// Error codes the generator may legitimately meet, with why: every other rejection is an
/// unknown error and fails `success_rate` (the generator's model of the type rules and the
/// compiler disagree, which is a bug in one of them).
const EXPECTED_REJECTIONS: &[(&str, &str)] = &[
    (
        "E0107",
        "`EXTREME` draws int literals beyond i32 (3e9), which are a user error",
    ),
    (
        "E0205",
        "`EXTREME` literals can fold to a constant beyond f32's range (1e30 * 1e20)",
    ),
];

/// Most generated documents must build, or the property tests the checker, not code generation;
/// none may break an invariant or hit a known bug, and every rejection must be an expected one.
#[test]
fn success_rate() {
    let n = cases().min(400);
    let mut runner = TestRunner::deterministic();
    let strategy = plan();
    let (mut built, mut total) = (0usize, 0usize);
    let mut codes: BTreeMap<&'static str, usize> = BTreeMap::new();
    let mut failures: Vec<String> = Vec::new();
    let mut known = 0;
    let mut unknown: Vec<String> = Vec::new();
    let (mut node_count, mut dead) = (0, 0);
    for _ in 0..n {
        let plan = strategy.new_tree(&mut runner).unwrap().current();
        let text = document(&plan);
        let doc: Value = serde_json::from_str(&text).unwrap();
        node_count += doc["nodes"].as_object().map_or(0, |m| {
            m.values()
                .filter(|n| !n["op"].as_str().unwrap_or_default().ends_with("_output"))
                .count()
        });
        let (_, diags) = matgraph_graph::compile(&text);
        dead += diags.0.iter().filter(|d| d.code == "W0001").count();
        total += 1;
        match check_catching(&text, true) {
            Ok(o) => {
                if o.built == ALL_OPTIONS.len() {
                    built += 1;
                }
                if std::env::var("MATGRAPH_SHOW_REJECTED").is_ok() && !o.rejected.is_empty() {
                    println!("rejected {:?}:\n{text}", o.rejected);
                }
                for c in o.rejected {
                    *codes.entry(c).or_default() += 1;
                    if !EXPECTED_REJECTIONS.iter().any(|(e, _)| *e == c) && unknown.len() < 3 {
                        unknown.push(format!("{c}:\n{text}"));
                    }
                }
                if !o.known.is_empty() {
                    known += 1;
                }
            }
            Err(e) => failures.push(format!("{e}\n---- document ----\n{text}")),
        }
    }
    println!(
        "{built}/{total} generated documents build in all 6 modes ({:.1}%), {known} hit a known \
         bug, {} break an invariant; mean {:.1} nodes, {:.0}% of them live; rejections \
         by code (per mode): {codes:?}",
        100.0 * built as f64 / total as f64,
        failures.len(),
        node_count as f64 / total as f64,
        100.0 - 100.0 * dead as f64 / node_count as f64
    );
    assert!(
        failures.is_empty(),
        "{} generated documents break an invariant; the first:\n{}",
        failures.len(),
        failures[0]
    );
    assert_eq!(known, 0, "documents hit a known bug (KNOWN_BUGS)");
    let unexpected: Vec<_> = codes
        .keys()
        .filter(|c| !EXPECTED_REJECTIONS.iter().any(|(e, _)| e == *c))
        .collect();
    assert!(
        unexpected.is_empty(),
        "rejections with codes the generator should never meet: {unexpected:?}; e.g.\n{}",
        unknown.join("\n----\n")
    );
    assert!(
        built * 10 >= total * 7,
        "only {built} of {total} generated documents build; rejections: {codes:?}"
    );
}

// ---------------------------------------------------------------------------------------------
// A semantic oracle: the same graph evaluated as declared (half and fixed in f16, what a target
// with shader-f16 computes) and all-float (everything f32) on the reference evaluator agrees
// within f16 error.
//
// The bound, per output component: each live half or fixed expression rounds once to f16 (unit
// roundoff u = 2^-11), so to first order the declared value is off by at most
// u * (rounding points + 1) * max(1, |value|, the largest half intermediate) for well-conditioned
// operations, plus what the graph's conditioning amplifies. The amplification is measured, not
// guessed: the all-float graph is evaluated again with every leaf (inputs, property values and
// float literals) perturbed by +u, -u and alternating +-u, and 4x the largest change is added.
// Points where f16-sized input perturbations move the output by more than 1% are ill-conditioned
// (a discontinuity such as step, floor or an int conversion right at its threshold, or
// catastrophic cancellation) and are skipped, counted by reason; so are points beyond f16's range
// (65504) or non-finite. The test bounds the skips and needs a minimum number of checked points.

const U16: f64 = 1.0 / 2048.0;

fn oracle_probes() -> Vec<Probe> {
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
fn perturbed(material: &Material, probe: &Probe, sign: &dyn Fn(usize) -> f64) -> (Material, Probe) {
    let mut k = 0;
    let mut f = |x: &mut f64| {
        *x *= 1.0 + sign(k) * U16;
        k += 1;
    };
    let mut m = material.clone();
    for e in &mut m.module.exprs {
        if let Op::Literal(Literal(v)) = &mut e.op
            && e.ty.elem().is_some_and(Elem::is_float)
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
        if prop.value_type().elem().is_some_and(Elem::is_float) {
            let mut v = prop.default.clone();
            v.iter_mut().for_each(&mut f);
            p.properties.push((prop.name.clone(), v));
        }
    }
    (m, p)
}

#[derive(Default, Debug)]
struct OracleTally {
    /// Points (graph x probe) compared.
    checked: usize,
    /// Of those, graphs without half or fixed values, which must agree exactly.
    exact: usize,
    skipped: BTreeMap<&'static str, usize>,
    failures: Vec<String>,
    /// The largest |declared - all-float| / bound seen (how much of the bound is used).
    worst_ratio: f64,
}

/// Checks one document at every probe; `declared` is what is compared with all-float (the
/// declared mode on a target with shader-f16, except in the test that the oracle can fail).
fn oracle(text: &str, declared: Emulation, tally: &mut OracleTally) {
    let (Some(material), _) = matgraph_graph::compile(text) else {
        return;
    };
    let roots = material.roots.handles();
    if roots.is_empty() {
        return;
    }
    let live = material.module.reachable(roots.iter().copied());
    let module = &material.module;
    let is_half = |i: usize| {
        module.exprs[i]
            .ty
            .elem()
            .is_some_and(|e| matches!(e, Elem::Half | Elem::Fixed))
    };
    let rounding_points = (0..module.exprs.len())
        .filter(|&i| live[i] && is_half(i))
        .count();
    let all_float = Emulation::of(Precision::AllFloat, false);
    for probe in oracle_probes() {
        let eval = |m: &Material, p: &Probe, e| {
            matgraph_graph::reference::probe_values(m, p, &[], e).expect("probe")
        };
        let f = eval(&material, &probe, all_float);
        let d = eval(&material, &probe, declared);
        let comps = |v: &[Ev], h: Handle| v[h.index()].as_slice().to_vec();
        if rounding_points == 0 {
            tally.checked += 1;
            tally.exact += 1;
            for &h in &roots {
                if comps(&f, h) != comps(&d, h) && !comps(&f, h).iter().any(|x| x.is_nan()) {
                    tally.failures.push(format!(
                        "no half values, yet declared {:?} != all-float {:?}\n{text}",
                        comps(&d, h),
                        comps(&f, h)
                    ));
                }
            }
            continue;
        }
        let half_values: Vec<f64> = (0..module.exprs.len())
            .filter(|&i| live[i] && is_half(i))
            .flat_map(|i| f[i].as_slice().to_vec())
            .collect();
        if half_values
            .iter()
            .any(|x| !x.is_finite() || x.abs() > 65504.0)
        {
            *tally.skipped.entry("beyond f16 range").or_default() += 1;
            continue;
        }
        let m_half = half_values.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        let perturbations: Vec<Vec<Ev>> = [&(|_| 1.0) as &dyn Fn(usize) -> f64, &|_| -1.0, &|k| {
            if k % 2 == 0 { 1.0 } else { -1.0 }
        }]
        .iter()
        .map(|s| {
            let (m, p) = perturbed(&material, &probe, *s);
            eval(&m, &p, all_float)
        })
        .collect();
        let mut skip = None;
        let mut worst: Option<String> = None;
        'roots: for &h in &roots {
            let (fv, dv) = (comps(&f, h), comps(&d, h));
            for c in 0..fv.len() {
                let (x, y) = (fv[c], dv[c]);
                if !x.is_finite() || !y.is_finite() {
                    skip = Some("non-finite");
                    break 'roots;
                }
                let delta = perturbations
                    .iter()
                    .map(|p| (p[h.index()].as_slice()[c] - x).abs())
                    .fold(0.0f64, f64::max);
                let scale = x.abs().max(1.0);
                if delta.is_nan() || delta > 0.01 * scale {
                    skip = Some("ill-conditioned");
                    break 'roots;
                }
                let tol = U16 * (rounding_points + 1) as f64 * scale.max(m_half) + 4.0 * delta;
                tally.worst_ratio = tally.worst_ratio.max((y - x).abs() / tol);
                if (y - x).abs() > tol && worst.is_none() {
                    worst = Some(format!(
                        "root {h:?}[{c}]: declared {y}, all-float {x}, |diff| {:e} > bound {tol:e} \
                         ({rounding_points} rounding points, largest half value {m_half}, \
                         perturbation change {delta:e}); probe {probe:?}",
                        (y - x).abs()
                    ));
                }
            }
        }
        match skip {
            Some(reason) => *tally.skipped.entry(reason).or_default() += 1,
            None => {
                tally.checked += 1;
                if let Some(w) = worst {
                    tally.failures.push(format!("{w}\n{text}"));
                }
            }
        }
    }
}

#[test]
fn declared_and_all_float_agree_within_f16_error() {
    let n = cases().min(300);
    let mut runner = TestRunner::deterministic();
    let strategy = plan();
    let mut tally = OracleTally::default();
    for _ in 0..n {
        let plan = strategy.new_tree(&mut runner).unwrap().current();
        oracle(
            &document(&plan),
            Emulation::of(Precision::Declared, true),
            &mut tally,
        );
    }
    let skipped: usize = tally.skipped.values().sum();
    println!(
        "oracle: {} points checked ({} exact, without half values), {skipped} skipped {:?}, {} \
         failures; the largest difference used {:.1}% of its bound",
        tally.checked,
        tally.exact,
        tally.skipped,
        tally.failures.len(),
        tally.worst_ratio * 100.0
    );
    assert!(
        tally.failures.is_empty(),
        "{} points disagree beyond f16 error; the first:\n{}",
        tally.failures.len(),
        tally.failures[0]
    );
    assert!(
        tally.checked - tally.exact >= n as usize / 2,
        "too few points with half values checked: {tally:?}"
    );
    assert!(
        skipped * 2 <= tally.checked,
        "too many points skipped: {:?} for {} checked",
        tally.skipped,
        tally.checked
    );
}

/// The oracle can fail: strict mode clamps fixed values to [-2, 2], which is no rounding error.
#[test]
fn the_oracle_catches_a_semantic_difference() {
    let doc = r#"{"matgraph":1,"properties":{"k":{"type":"fixed","default":1.5}},"nodes":{
        "m":{"op":"multiply","in":{"a":"@k","b":3}},
        "out":{"op":"surface_output","lighting":"unlit","in":{"albedo":"m"}}}}"#;
    let mut strict = OracleTally::default();
    oracle(doc, Emulation::of(Precision::Strict, true), &mut strict);
    assert_eq!(strict.checked, 2, "{strict:?}");
    assert_eq!(strict.failures.len(), 2, "{strict:?}");
    let mut declared = OracleTally::default();
    oracle(doc, Emulation::of(Precision::Declared, true), &mut declared);
    assert_eq!(declared.checked, 2, "{declared:?}");
    assert!(declared.failures.is_empty(), "{declared:?}");
}

// ---------------------------------------------------------------------------------------------
// Minimizing a failing document by hand.

/// What a failure is, without its details: the broken invariant (the first line, without the
/// mode) and naga's or the compiler's own explanation (the last `= ...` note, or the first
/// error line), so that minimizing keeps to one bug.
fn signature(err: &str) -> String {
    let first = err.lines().next().unwrap_or_default();
    let kind = first.split(['(', ':']).next().unwrap_or_default().trim();
    let detail = err
        .lines()
        .rfind(|l| l.trim_start().starts_with("= ") && !l.contains("is invalid"))
        .or_else(|| err.lines().nth(1))
        .unwrap_or_default()
        .trim();
    // Names and numbers vary between instances of one bug.
    let detail: String = detail
        .split(['`', '[', ']'])
        .step_by(2)
        .collect::<Vec<_>>()
        .join("_");
    format!("{kind}: {detail}")
}

/// The first failure of a document: an unknown bug if there is one, else a known one; and
/// whether known bugs were tolerated to find it.
fn first_failure(text: &str) -> Option<(String, bool)> {
    match check_catching(text, true) {
        Err(e) => Some((e, true)),
        Ok(_) => check_catching(text, false).err().map(|e| (e, false)),
    }
}

/// Greedy reduction of a failing document: drops nodes (and the inputs that read them), inputs,
/// settings and properties while the same invariant stays broken.
fn minimize(text: &str) -> String {
    let Some((e, tolerate)) = first_failure(text) else {
        return text.to_owned();
    };
    let sig = signature(&e);
    let fails = |v: &Value| {
        let t = serde_json::to_string_pretty(v).unwrap();
        matches!(check_catching(&t, tolerate), Err(e) if signature(&e) == sig)
    };
    let mut doc: Value = serde_json::from_str(text).unwrap();
    loop {
        let mut changed = false;
        let ids: Vec<String> = doc["nodes"].as_object().unwrap().keys().cloned().collect();
        for id in &ids {
            let mut cand = doc.clone();
            let nodes = cand["nodes"].as_object_mut().unwrap();
            if nodes.shift_remove(id).is_none() {
                continue;
            }
            for n in nodes.values_mut() {
                if let Some(ins) = n.get_mut("in").and_then(Value::as_object_mut) {
                    ins.retain(|_, s| {
                        !s.as_str()
                            .is_some_and(|s| s == id || s.starts_with(&format!("{id}.")))
                    });
                }
            }
            if fails(&cand) {
                doc = cand;
                changed = true;
            }
        }
        let ids: Vec<String> = doc["nodes"].as_object().unwrap().keys().cloned().collect();
        for id in &ids {
            let keys: Vec<String> = doc["nodes"][id]
                .as_object()
                .unwrap()
                .keys()
                .filter(|k| *k != "op")
                .cloned()
                .collect();
            for k in keys {
                if k == "in" {
                    let ports: Vec<String> = doc["nodes"][id]["in"]
                        .as_object()
                        .map(|m| m.keys().cloned().collect())
                        .unwrap_or_default();
                    for port in ports {
                        let mut cand = doc.clone();
                        cand["nodes"][id]["in"]
                            .as_object_mut()
                            .unwrap()
                            .shift_remove(&port);
                        if fails(&cand) {
                            doc = cand;
                            changed = true;
                            continue;
                        }
                        // Or read the source without its swizzle.
                        if let Some(s) = doc["nodes"][id]["in"][&port].as_str()
                            && let Some((base, _)) = s.rsplit_once('.')
                        {
                            let mut cand = doc.clone();
                            cand["nodes"][id]["in"][&port] = json!(base);
                            if fails(&cand) {
                                doc = cand;
                                changed = true;
                            }
                        }
                    }
                }
                let mut cand = doc.clone();
                cand["nodes"][id].as_object_mut().unwrap().shift_remove(&k);
                if fails(&cand) {
                    doc = cand;
                    changed = true;
                }
            }
        }
        for key in ["name", "editor", "properties"] {
            let mut cand = doc.clone();
            if cand.as_object_mut().unwrap().shift_remove(key).is_some() && fails(&cand) {
                doc = cand;
                changed = true;
            }
        }
        let props: Vec<String> = doc
            .get("properties")
            .and_then(Value::as_object)
            .map(|m| m.keys().cloned().collect())
            .unwrap_or_default();
        for prop in props {
            let mut cand = doc.clone();
            cand["properties"]
                .as_object_mut()
                .unwrap()
                .shift_remove(&prop);
            if fails(&cand) {
                doc = cand;
                changed = true;
            }
            for field in ["default", "srgb", "hdr"] {
                let mut cand = doc.clone();
                if let Some(m) = cand["properties"][&prop].as_object_mut()
                    && m.shift_remove(field).is_some()
                    && fails(&cand)
                {
                    doc = cand;
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
    serde_json::to_string(&doc).unwrap()
}

/// Runs many documents and writes one failing document per distinct failure to
/// `$MATGRAPH_HUNT` (a folder), minimized; `MATGRAPH_SEED` (0-255) picks another sequence.
#[test]
#[ignore = "a tool: MATGRAPH_HUNT=folder PROPTEST_CASES=n ... hunt -- --ignored --nocapture"]
fn hunt() {
    let Ok(dir) = std::env::var("MATGRAPH_HUNT") else {
        return;
    };
    std::fs::create_dir_all(&dir).unwrap();
    let seed: u8 = std::env::var("MATGRAPH_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    let rng = proptest::test_runner::TestRng::from_seed(
        proptest::test_runner::RngAlgorithm::ChaCha,
        &[seed; 32],
    );
    let mut runner = TestRunner::new_with_rng(Config::default(), rng);
    let strategy = plan();
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    for _ in 0..cases() {
        let plan = strategy.new_tree(&mut runner).unwrap().current();
        let text = document(&plan);
        if let Err(e) = check_catching(&text, true) {
            let sig = signature(&e);
            let count = seen.entry(sig.clone()).or_default();
            *count += 1;
            if *count == 1 {
                let small = minimize(&text);
                let k = seen.len();
                std::fs::write(format!("{dir}/bug{k}.json"), &small).unwrap();
                let err = first_failure(&small).unwrap_or_default().0;
                std::fs::write(format!("{dir}/bug{k}.txt"), format!("{sig}\n{err}")).unwrap();
                println!("bug{k}: {sig}\n{small}\n");
            }
        }
    }
    println!("{seen:#?}");
}

#[test]
#[ignore = "a tool: MATGRAPH_MINIMIZE=failing.json ... minimize -- --ignored --nocapture"]
fn minimize_document() {
    let Ok(path) = std::env::var("MATGRAPH_MINIMIZE") else {
        return;
    };
    let text = std::fs::read_to_string(path).unwrap();
    let small = minimize(&text);
    println!("{small}");
    println!("{:?}", first_failure(&small).map(|f| f.0));
}

// ---------------------------------------------------------------------------------------------
// Regressions: minimal documents for the bugs this test found (all fixed in e90a97c). Each must
// build, validate and be deterministic in all six modes, or, where the fix is a diagnostic, be
// rejected in all six modes with exactly that code.

fn assert_sound(doc: &str) {
    match check_catching(doc, false) {
        Err(e) => panic!("{e}"),
        Ok(o) => assert_eq!(
            o.built,
            ALL_OPTIONS.len(),
            "the document must build in every mode; rejected with {:?}",
            o.rejected
        ),
    }
}

fn assert_rejected(doc: &str, code: &str) {
    match check_catching(doc, false) {
        Err(e) => panic!("{e}"),
        Ok(o) => assert_eq!(
            o.rejected,
            vec![code; ALL_OPTIONS.len()],
            "the document must be rejected with {code} (only) in every mode; built in {}",
            o.built
        ),
    }
}

/// WGSL's dpdx/dpdy/fwidth take f32 only; a half input with shader-f16 emits `dpdx(<f16>)`.
#[test]
fn bug_derivative_of_half_with_shader_f16() {
    assert_sound(
        r#"{"matgraph":1,"properties":{"h":{"type":"half"}},"nodes":{
            "d":{"op":"ddx","in":{"in":"@h"}},
            "out":{"op":"surface_output","in":{"alpha":"d"}}}}"#,
    );
}

/// pow(10, 50) folds to 1e50 in f64, which is finite, but is `inff` as an f32 literal: now a
/// constant beyond f32's range is E0205.
#[test]
fn bug_constant_beyond_f32_range_emits_inff() {
    assert_rejected(
        r#"{"matgraph":1,"nodes":{
            "p":{"op":"pow","in":{"a":10,"b":50}},
            "out":{"op":"surface_output","in":{"albedo":"p"}}}}"#,
        "E0205",
    );
    // Just inside f32's range, the constant builds (and naga accepts its literal).
    assert_sound(
        r#"{"matgraph":1,"nodes":{
            "p":{"op":"pow","in":{"a":10,"b":38}},
            "out":{"op":"surface_output","in":{"albedo":"p"}}}}"#,
    );
}

/// Strict mode wraps fixed values in `mg_fixed_*`, built with clamp/round and a splat
/// constructor, which do not exist for matrices (and the helper's name is the scalar one's).
#[test]
fn bug_strict_fixed_matrix_helper() {
    assert_sound(
        r#"{"matgraph":1,"properties":{"m":{"type":"float4x4"}},"nodes":{
            "c":{"op":"cast","to":"fixed4x4","in":{"in":"@m"}},
            "out":{"op":"surface_output","in":{"alpha":"c._m00"}}}}"#,
    );
}

/// An int divided by a constant 0: naga rejects `x / 0i` (and vectors with a zero component).
#[test]
fn bug_int_division_by_constant_zero() {
    assert_sound(
        r#"{"matgraph":1,"properties":{"i":{"type":"int"}},"nodes":{
            "d":{"op":"divide","in":{"a":"@i","b":0}},
            "out":{"op":"surface_output","in":{"alpha":"d"}}}}"#,
    );
}

/// An int literal (or folded int constant) outside i32 is emitted as it is (`3000000000i`): now
/// E0107.
#[test]
fn bug_int_literal_beyond_i32() {
    assert_rejected(
        r#"{"matgraph":1,"properties":{"i":{"type":"int"}},"nodes":{
            "n":{"op":"add","in":{"a":3000000000,"b":"@i"}},
            "out":{"op":"surface_output","in":{"alpha":"n"}}}}"#,
        "E0107",
    );
    // i32::MAX itself builds.
    assert_sound(
        r#"{"matgraph":1,"properties":{"i":{"type":"int"}},"nodes":{
            "n":{"op":"add","in":{"a":2147483647,"b":"@i"}},
            "out":{"op":"surface_output","in":{"alpha":"n"}}}}"#,
    );
}

/// i32::MIN is in range but `-2147483648i` is negation of an out-of-range literal in WGSL.
#[test]
fn bug_int_min_literal() {
    assert_sound(
        r#"{"matgraph":1,"properties":{"i":{"type":"int"}},"nodes":{
            "n":{"op":"add","in":{"a":-2147483648,"b":"@i"}},
            "out":{"op":"surface_output","in":{"alpha":"n"}}}}"#,
    );
}
