//! `"precision": "auto"` (spec section 7): per IR value, f16 or f32, chosen so that every
//! output stays within a tolerance of the same program in f32, by an error bound the compiler
//! can show rather than a measurement.
//!
//! The bound is propagated forward over the IR ([`bounds`]): each value's range comes from the
//! value facts ([`facts`], refined by the preview scene's contract and the LDR colour
//! properties, [`refine`]); each op turns its arguments' error bounds into its own from its
//! semantics over those ranges (a product's error is |a| Eb + |b| Ea + Ea Eb, a square root's
//! at most sqrt(E), a comparison whose operands may move flips and is unbounded, ...), and a
//! value stored in f16 adds its rounding: relative 2^-11 per operation (a dot of n components
//! n of them), 2^-25 absolute below f16's smallest normal number (6.1e-5), and no bound at
//! all when the value may reach 65504. A value computed in f32 from exact arguments is exactly
//! the f32 program's: its error is 0, so the bound measures only what half adds.
//!
//! The choice ([`choose`]) is greedy from the outputs backwards: each value's first-order
//! sensitivity of the outputs ([`gains`]) prices its f16 rounding, values are taken in reverse
//! arena order (a value is tried once some user of it is half, or it is an output) while the
//! priced error stays within a budget, and the sound forward bound of the retyped program
//! ([`retype`]) decides: over the tolerance, the budget halves and the choice is made again.
//!
//! What stays f32 whatever the bound: the scene's and the mesh's values (inputs, positions,
//! UVs), everything a texture coordinate or level is computed from (a texel is then exact at
//! its f32 coordinate), the vertex stage and per-vertex terms (varyings are f32), values
//! without a bounded range, and declared properties keep their declared type (a half property
//! is loaded as f16 wherever the target has it).

use crate::format::{PropertyDecl, PropertyType};
use crate::ir::facts::{self, Facts};
use crate::ir::{BinaryOp, Expr, FastMap, Handle, Module, Op, Raw, TernaryOp, UnaryOp};
use crate::types::{Elem, Type};

/// f16's unit roundoff: round-to-nearest is within 2^-11 of the value, relatively.
pub const HALF_ROUNDOFF: f64 = 1.0 / 2048.0;
/// f32's unit roundoff.
pub const FLOAT_ROUNDOFF: f64 = 1.0 / 16_777_216.0;
/// The largest finite f16.
pub const HALF_MAX: f64 = 65504.0;
/// The smallest normal f16 (below it, f16 is subnormal: an absolute step of 2^-24).
pub const HALF_MIN_NORMAL: f64 = 6.103_515_625e-5;
/// Half of f16's subnormal step: the absolute rounding error below [`HALF_MIN_NORMAL`].
const HALF_SUBNORMAL_ERROR: f64 = 1.0 / 33_554_432.0;

/// The preview scene's contract for the bound (what the editor and the bench give a shader):
/// light colour and ambient are LDR colours in [0, 1] (the editor's colour pickers), vertex
/// colours and UVs are in [0, 1], interpolated normals and tangents are at most unit length.
/// Positions, the camera, the light's position, the view matrix and time are unbounded here.
pub fn scene_facts(raw: Raw) -> Facts {
    match raw {
        Raw::LightColor | Raw::Ambient | Raw::Color | Raw::Uv0 | Raw::Uv1 => Facts::range(0.0, 1.0),
        Raw::WorldNormal | Raw::ObjNormal | Raw::ObjTangent => Facts::SHORT,
        // xyz at most unit, w the handedness (+-1).
        Raw::WorldTangent => Facts::range(-1.0, 1.0),
        _ => Facts::UNKNOWN,
    }
}

/// What a property declaration promises of its value: a `range` its bounds, an LDR colour
/// [0, 1].
pub fn property_facts(p: &PropertyDecl) -> Facts {
    match p.ty {
        PropertyType::Range { min, max } => Facts::range(min, max),
        PropertyType::Color { hdr: false } => Facts::range(0.0, 1.0),
        _ => Facts::UNKNOWN,
    }
}

/// The ranges of `module`'s values under the preview scene's contract: each op's facts
/// recomputed from refined leaves, intersected with what the builder knew (`known`, which may
/// be shorter than the module: the rest is unknown). Both hold, so their intersection does.
pub fn refine(module: &Module, known: &[Facts], properties: &[PropertyDecl]) -> Vec<Facts> {
    let mut out: Vec<Facts> = Vec::with_capacity(module.exprs.len());
    let mut args = Vec::with_capacity(3);
    let mut types = Vec::with_capacity(3);
    for (i, e) in module.exprs.iter().enumerate() {
        let mine = match &e.op {
            Op::Input(raw) => scene_facts(*raw),
            Op::Property(p) => properties
                .get(*p as usize)
                .map_or(Facts::UNKNOWN, property_facts),
            op => {
                args.clear();
                types.clear();
                op.for_each_arg(|a| {
                    args.push(out[a.index()]);
                    types.push(module.ty(a));
                });
                facts::of(op, &args, &types)
            }
        };
        let builder = known.get(i).copied().unwrap_or(Facts::UNKNOWN);
        let (lo, hi) = (mine.lo.max(builder.lo), mine.hi.min(builder.hi));
        out.push(if lo <= hi {
            Facts {
                lo,
                hi,
                unit: mine.unit || builder.unit,
                short: mine.short || builder.short,
            }
        } else {
            builder
        });
    }
    out
}

fn magnitude(f: &Facts) -> f64 {
    f.lo.abs().max(f.hi.abs())
}

/// The smallest magnitude of a range, 0 when it contains 0.
fn least_magnitude(f: &Facts) -> f64 {
    if f.lo > 0.0 {
        f.lo
    } else if f.hi < 0.0 {
        -f.hi
    } else {
        0.0
    }
}

/// Whether values of `ty` are floats of any precision (what auto may choose for).
fn is_float(ty: Type) -> bool {
    ty.elem().is_some_and(Elem::is_float)
}

/// One argument as the bound sees it: its range in the f32 program and its error bound.
#[derive(Copy, Clone, Debug)]
struct Arg {
    f: Facts,
    e: f64,
    ty: Type,
}

impl Arg {
    fn m(&self) -> f64 {
        magnitude(&self.f)
    }
}

/// The error of `op`'s exact result from its arguments' errors, before its own rounding.
/// Exact arguments give an exact result; an op that may jump (a comparison, floor, a step, a
/// conversion to int) under a moved argument has no bound.
fn propagate(op: &Op, ty: Type, args: &[Arg]) -> f64 {
    if args.iter().all(|a| a.e == 0.0) {
        return 0.0;
    }
    let inf = f64::INFINITY;
    let a = args[0];
    let n = a.ty.components() as f64;
    match op {
        Op::Literal(_) | Op::Input(_) | Op::Property(_) => 0.0,
        // A texel at a moved coordinate may be any texel; hand-written code has no bound.
        Op::Sample { .. } | Op::Custom(..) => inf,
        Op::Convert(_) if is_float(ty) => a.e,
        Op::Convert(_) => inf,
        Op::Splat(_) | Op::Swizzle(..) | Op::Interpolated { .. } => a.e,
        Op::Compose(_) => args.iter().map(|a| a.e).fold(0.0, f64::max),
        Op::Unary(u, _) => unary(*u, a, n),
        Op::Binary(b, _, _) => binary(*b, a, args[1], n),
        Op::Ternary(t, _, _, _) => {
            let (b, c) = (args[1], args[2]);
            match t {
                TernaryOp::Clamp => a.e.max(b.e).max(c.e),
                // a (1 - t) + b t.
                TernaryOp::Lerp => {
                    let one_minus_t = (1.0 - c.f.lo).abs().max((1.0 - c.f.hi).abs()) + c.e;
                    let t = c.m() + c.e;
                    times(a.e, one_minus_t) + times(b.e, t) + times(c.e, a.m() + a.e + b.m() + b.e)
                }
                // A condition that may flip picks the other branch.
                TernaryOp::Select if c.e > 0.0 => inf,
                TernaryOp::Select => a.e.max(b.e),
            }
        }
    }
}

fn unary(u: UnaryOp, a: Arg, n: f64) -> f64 {
    let inf = f64::INFINITY;
    let e = a.e;
    match u {
        UnaryOp::Negate | UnaryOp::Abs | UnaryOp::Saturate | UnaryOp::Transpose => e,
        UnaryOp::Floor | UnaryOp::Round | UnaryOp::Fract => inf,
        // |sqrt(x) - sqrt(y)| <= sqrt(|x - y|) for x, y >= 0 (the builder's guard keeps the
        // argument there); away from 0 the derivative bound is tighter.
        UnaryOp::Sqrt => {
            let lo = a.f.lo - e;
            let lipschitz = if lo > 0.0 { e / (2.0 * lo.sqrt()) } else { inf };
            e.sqrt().min(lipschitz)
        }
        UnaryOp::Rsqrt => {
            let lo = a.f.lo - e;
            if lo > 0.0 {
                0.5 * e / (lo * lo.sqrt())
            } else {
                inf
            }
        }
        UnaryOp::Sin | UnaryOp::Cos => e,
        UnaryOp::Exp2 => times(std::f64::consts::LN_2 * (a.f.hi + e).exp2(), e),
        UnaryOp::Log2 => {
            let lo = a.f.lo - e;
            if lo > 0.0 {
                e / (lo * std::f64::consts::LN_2)
            } else {
                inf
            }
        }
        UnaryOp::Length => n.sqrt() * e,
        UnaryOp::Dpdx | UnaryOp::Dpdy => 2.0 * e,
        UnaryOp::Fwidth => 4.0 * e,
    }
}

/// The sum of |a_i| over a vector's components: at most sqrt(n) for one of length <= 1.
fn abs_sum(a: Arg, n: f64) -> f64 {
    if a.f.short && a.e == 0.0 {
        n.sqrt()
    } else {
        n * (a.m() + a.e)
    }
}

/// x y, where an exact zero times an unbounded magnitude is 0 (an unmoved argument moves
/// nothing, however large its partner).
fn times(x: f64, y: f64) -> f64 {
    if x == 0.0 || y == 0.0 { 0.0 } else { x * y }
}

fn binary(op: BinaryOp, a: Arg, b: Arg, n: f64) -> f64 {
    let inf = f64::INFINITY;
    let product = |a: Arg, b: Arg| times(a.m(), b.e) + times(b.m(), a.e) + times(a.e, b.e);
    match op {
        BinaryOp::Add | BinaryOp::Subtract => a.e + b.e,
        BinaryOp::Multiply => product(a, b),
        BinaryOp::Divide => {
            let least = least_magnitude(&b.f);
            let m = least - b.e;
            if m <= 0.0 {
                return inf;
            }
            let quotient = a.m() / least;
            (a.e + times(quotient, b.e)) / m
        }
        BinaryOp::Min | BinaryOp::Max => a.e.max(b.e),
        BinaryOp::Pow => pow(a, b),
        BinaryOp::Dot => {
            let (sa, sb) = (abs_sum(a, n), abs_sum(b, n));
            times(sa, b.e) + times(sb, a.e) + n * times(a.e, b.e)
        }
        BinaryOp::Distance => n.sqrt() * (a.e + b.e),
        BinaryOp::Cross => 2.0 * product(a, b),
        // i - 2 (n . i) n.
        BinaryOp::Reflect => {
            let (i, nn) = (a, b);
            let d = abs_sum(i, n) * (nn.m() + nn.e);
            let de = times(abs_sum(i, n), nn.e) + times(abs_sum(nn, n), i.e) + n * times(i.e, nn.e);
            i.e + 2.0 * (times(d, nn.e) + times(nn.m() + nn.e, de))
        }
        BinaryOp::Mul => {
            let inner = match (a.ty, b.ty) {
                (Type::Matrix { cols, .. }, _) => cols,
                (_, Type::Matrix { rows, .. }) => rows,
                _ => 4,
            } as f64;
            inner * product(a, b)
        }
        BinaryOp::Step
        | BinaryOp::Less
        | BinaryOp::LessEqual
        | BinaryOp::Greater
        | BinaryOp::Equal => {
            let widen = |x: Arg| Facts::range(x.f.lo - x.e, x.f.hi + x.e);
            let decided = facts::decide(
                if op == BinaryOp::Step {
                    BinaryOp::LessEqual
                } else {
                    op
                },
                widen(a),
                widen(b),
            );
            if decided.is_some() { 0.0 } else { inf }
        }
    }
}

/// x^p over a base x >= 0: the base's part by the derivative p x^(p-1) (p >= 1) or by
/// Hoelder's |x^p - y^p| <= |x - y|^p (p in [0, 1]); the exponent's by |ln x| x^p, at most
/// 1/(e p) for x <= 1.
fn pow(x: Arg, p: Arg) -> f64 {
    let inf = f64::INFINITY;
    let x_hi = x.f.hi + x.e;
    let (p_lo, p_hi) = (p.f.lo - p.e, p.f.hi + p.e);
    if x.f.lo < 0.0 || p_lo < 0.0 || !x_hi.is_finite() || !p_hi.is_finite() {
        return inf;
    }
    let mut base = 0.0f64;
    if x.e > 0.0 {
        if p_lo < 1.0 {
            base = base.max(x.e.powf(p_lo.max(0.0)).max(x.e.powf(p_hi.min(1.0))));
        }
        if p_hi >= 1.0 {
            let top = x_hi.max(1.0).powf(p_hi - 1.0);
            base = base.max(p_hi * top * x.e);
        }
    }
    let exponent = if p.e > 0.0 {
        if p_lo <= 0.0 {
            return inf;
        }
        let above_one = if x_hi > 1.0 {
            x_hi.ln() * x_hi.powf(p_hi)
        } else {
            0.0
        };
        (1.0 / (std::f64::consts::E * p_lo) + above_one) * p.e
    } else {
        0.0
    };
    base + exponent
}

/// How many roundings an op of `args` makes in its precision, and the magnitude they are
/// relative to: a dot of n components n (its products and sums), a matrix product its inner
/// dimension, a lerp three, the built-in functions two (a GPU's f16 `exp2`, `log2`, `sqrt`,
/// `sin` are within a couple of ulps, not correctly rounded).
fn roundings(op: &Op, out: &Facts, args: &[Arg]) -> (f64, f64) {
    let m = magnitude(out);
    match op {
        Op::Binary(BinaryOp::Dot, ..) => {
            let n = args[0].ty.components() as f64;
            (n, abs_sum(args[0], n) * (args[1].m() + args[1].e))
        }
        Op::Binary(BinaryOp::Mul, ..) => {
            let inner = match args[0].ty {
                Type::Matrix { cols, .. } => cols as f64,
                _ => args[0].ty.components() as f64,
            };
            (
                inner,
                inner * (args[0].m() + args[0].e) * (args[1].m() + args[1].e),
            )
        }
        Op::Binary(BinaryOp::Reflect | BinaryOp::Cross | BinaryOp::Distance, ..)
        | Op::Unary(UnaryOp::Length, _) => {
            let n = args[0].ty.components() as f64;
            (n + 2.0, m.max(args[0].m() + args[0].e))
        }
        Op::Ternary(TernaryOp::Lerp, ..) => (3.0, m.max(args[0].m()).max(args[1].m())),
        Op::Unary(
            UnaryOp::Sqrt
            | UnaryOp::Rsqrt
            | UnaryOp::Exp2
            | UnaryOp::Log2
            | UnaryOp::Sin
            | UnaryOp::Cos,
            _,
        )
        | Op::Binary(BinaryOp::Pow | BinaryOp::Divide, ..) => (2.0, m),
        // Moves, swizzles, comparisons, min / max and selects round nothing new; a conversion
        // to f16 rounds once.
        Op::Swizzle(..)
        | Op::Splat(_)
        | Op::Compose(_)
        | Op::Interpolated { .. }
        | Op::Binary(
            BinaryOp::Min
            | BinaryOp::Max
            | BinaryOp::Less
            | BinaryOp::LessEqual
            | BinaryOp::Greater
            | BinaryOp::Equal
            | BinaryOp::Step,
            ..,
        )
        | Op::Ternary(TernaryOp::Select | TernaryOp::Clamp, ..)
        | Op::Unary(
            UnaryOp::Negate
            | UnaryOp::Abs
            | UnaryOp::Saturate
            | UnaryOp::Floor
            | UnaryOp::Transpose,
            _,
        ) => (0.0, m),
        _ => (1.0, m),
    }
}

/// Whether an op's result in f16 differs from its f32 result even for f16-exact arguments
/// (ops that round; a move, a min, a comparison keep their argument's f16 value exactly).
fn rounds_in_half(op: &Op, args: &[Arg]) -> bool {
    matches!(
        op,
        Op::Literal(_) | Op::Input(_) | Op::Property(_) | Op::Sample { .. }
    ) || roundings(op, &Facts::UNKNOWN, args).0 > 0.0
}

/// The error of a value of magnitude at most `m`, of type `ty`, whose exact result has error
/// `prop`: f16 adds `k` roundings (infinite where it may overflow); f32 adds two roundings
/// where its arguments moved (the f32 program rounds the unmoved value, this the moved one).
fn with_rounding(ty: Type, prop: f64, k: f64, m: f64) -> f64 {
    let m = m + prop;
    match ty.elem() {
        Some(Elem::Half | Elem::Fixed) => {
            if m.is_nan() || m >= HALF_MAX {
                return f64::INFINITY;
            }
            // The f32 program's value is itself rounded (by f32's roundoff).
            let k = k.max(1.0);
            prop + k * (HALF_ROUNDOFF * m + HALF_SUBNORMAL_ERROR) + FLOAT_ROUNDOFF * m
        }
        _ if prop > 0.0 => prop + 2.0 * k.max(1.0) * FLOAT_ROUNDOFF * m,
        _ => 0.0,
    }
}

/// Per expression of `module` (whose precisions are chosen: half means f16), the bound on its
/// distance from the f32 program's value, given each value's range in the f32 program.
pub fn bounds(module: &Module, ranges: &[Facts]) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::with_capacity(module.exprs.len());
    let mut args = Vec::with_capacity(3);
    for (i, e) in module.exprs.iter().enumerate() {
        args.clear();
        e.op.for_each_arg(|a| {
            args.push(Arg {
                f: ranges[a.index()],
                e: out[a.index()],
                ty: module.ty(a),
            })
        });
        let prop = propagate(&e.op, e.ty, &args);
        let prop = if prop.is_nan() { f64::INFINITY } else { prop };
        let (k, m) = roundings(&e.op, &ranges[i], &args);
        let half = matches!(e.ty.elem(), Some(Elem::Half | Elem::Fixed));
        // A value that only moves (a swizzle of an f16 value) is as exact as its argument; a
        // conversion to f16 rounds once.
        let k = if half && !rounds_in_half(&e.op, &args) {
            0.0
        } else {
            k
        };
        let bound = if half && k == 0.0 {
            prop
        } else {
            with_rounding(e.ty, prop, k, m)
        };
        out.push(if bound.is_nan() { f64::INFINITY } else { bound });
    }
    out
}

/// Per expression, the first-order Lipschitz constant of its value in each argument (in
/// argument order) over the ranges: an error eps at the argument moves the value by at most
/// that times eps (infinite through an op that may jump, or a square root near 0).
pub fn lipschitz(module: &Module, ranges: &[Facts]) -> Vec<Vec<f64>> {
    let mut out = Vec::with_capacity(module.exprs.len());
    let mut args: Vec<Arg> = Vec::with_capacity(4);
    for e in &module.exprs {
        args.clear();
        e.op.for_each_arg(|a| {
            args.push(Arg {
                f: ranges[a.index()],
                e: 0.0,
                ty: module.ty(a),
            })
        });
        let ls = (0..args.len())
            .map(|k| {
                let eps = 1e-9 * magnitude(&args[k].f).clamp(1.0, 1e6);
                let mut moved = args.clone();
                moved[k].e = eps;
                let l = propagate(&e.op, e.ty, &moved) / eps;
                if l.is_nan() { f64::INFINITY } else { l }
            })
            .collect();
        out.push(ls);
    }
    out
}

/// Per expression, the first-order gain of the outputs' error from an error at it: an error
/// eps at the value moves the roots by at most gain * eps (summed over paths, largest over
/// the roots; infinite through an op that may jump).
pub fn gains(module: &Module, lipschitz: &[Vec<f64>], roots: &[Handle]) -> Vec<f64> {
    let mut g = vec![0.0f64; module.exprs.len()];
    for r in roots {
        g[r.index()] = 1.0;
    }
    for i in (0..module.exprs.len()).rev() {
        if g[i] == 0.0 {
            continue;
        }
        let mut k = 0;
        module.exprs[i].op.for_each_arg(|a| {
            let l = lipschitz[i][k];
            k += 1;
            g[a.index()] += if l.is_finite() {
                g[i] * l
            } else {
                f64::INFINITY
            };
        });
    }
    g
}

/// One value's choice, for the layout report and `build --explain`.
#[derive(Clone, Debug, PartialEq)]
pub struct ValueChoice {
    /// The expression in the material's (unretyped) module.
    pub value: Handle,
    pub half: bool,
    /// Its range in the f32 program (under the preview scene's contract).
    pub lo: f64,
    pub hi: f64,
    /// The bound on its distance from the f32 program's value in the chosen program.
    pub bound: f64,
    /// Why it stays f32, when it does.
    pub why_f32: Option<&'static str>,
}

/// The choice of `"precision": "auto"` for a module.
#[derive(Clone, Debug, PartialEq)]
pub struct Choice {
    pub tolerance: f64,
    /// Per expression of the module: computed in f16.
    pub half: Vec<bool>,
    /// The float values that reach a root, in arena order.
    pub values: Vec<ValueChoice>,
    /// The largest bound over the roots.
    pub bound: f64,
    /// Per expression of the module, the expression of the retyped module that stands for it
    /// (filled by `Material::with_auto_precision`; empty from [`choose`]).
    pub at: Vec<Handle>,
}

/// Which values must stay f32 whatever their bound, and why: the cones of texture coordinates
/// and levels, of the vertex stage's roots and of per-vertex terms.
fn forced_f32(module: &Module, vertex_roots: &[Handle]) -> Vec<Option<&'static str>> {
    let n = module.exprs.len();
    let mut why: Vec<Option<&'static str>> = vec![None; n];
    let mark = |why: &mut Vec<Option<&'static str>>, roots: Vec<Handle>, reason: &'static str| {
        for (i, live) in module.reachable(roots).into_iter().enumerate() {
            if live && why[i].is_none() {
                why[i] = Some(reason);
            }
        }
    };
    mark(&mut why, vertex_roots.to_vec(), "vertex stage");
    let mut coords = Vec::new();
    let mut terms = Vec::new();
    let mut custom = Vec::new();
    for (i, e) in module.exprs.iter().enumerate() {
        match &e.op {
            Op::Sample { coord, lod, .. } => {
                coords.push(*coord);
                coords.extend(*lod);
            }
            // Hand-written code has no error bound: what it reads stays exact (f32), and its
            // result keeps its declared type.
            Op::Custom(_, args) => {
                custom.extend(args.iter().copied());
                custom.push(Handle(i as u32));
            }
            Op::Interpolated { value, .. } => {
                terms.push(*value);
                terms.push(Handle(i as u32));
            }
            _ => {}
        }
    }
    mark(&mut why, coords, "texture coordinate");
    mark(&mut why, terms, "per-vertex term");
    mark(&mut why, custom, "custom WGSL (no error bound)");
    for (i, e) in module.exprs.iter().enumerate() {
        if why[i].is_none() {
            why[i] = match e.op {
                Op::Input(_) => Some("scene input"),
                Op::Sample { .. } => Some("texture sample"),
                Op::Property(_) => Some("property (loaded as f32)"),
                _ if !is_float(e.ty) => Some("not a float"),
                _ => None,
            };
        }
    }
    why
}

/// The weight of one op per component in the bench's cost model (docs/performance.md), for
/// ordering the candidates (an op that costs more gains more from f16).
fn weight(module: &Module, e: &Expr) -> f64 {
    let n = e.ty.components() as f64;
    match &e.op {
        Op::Literal(_) | Op::Input(_) | Op::Property(_) | Op::Swizzle(..) | Op::Compose(_) => 0.0,
        Op::Splat(_) | Op::Convert(_) => 0.0,
        Op::Binary(BinaryOp::Pow, ..) => n * 9.0,
        Op::Binary(BinaryOp::Divide, ..) => n * 5.0,
        Op::Binary(BinaryOp::Dot, a, _) => module.ty(*a).components() as f64,
        Op::Unary(UnaryOp::Exp2 | UnaryOp::Log2 | UnaryOp::Rsqrt, _) => n * 4.0,
        Op::Unary(UnaryOp::Sqrt | UnaryOp::Sin | UnaryOp::Cos, _) => n * 5.0,
        _ => n,
    }
}

/// Chooses f16 or f32 for each value of `module` so that every root of `roots` (the fragment
/// stage's colour and alpha) stays within `tolerance` of the f32 program by the forward bound;
/// `vertex_roots` and their cones stay f32. `known`: the builder's facts.
pub fn choose(
    module: &Module,
    known: &[Facts],
    properties: &[PropertyDecl],
    roots: &[Handle],
    vertex_roots: &[Handle],
    tolerance: f64,
) -> Choice {
    let ranges = refine(module, known, properties);
    let forced = forced_f32(module, vertex_roots);
    let lip = lipschitz(module, &ranges);
    let gain = gains(module, &lip, roots);
    let n = module.exprs.len();
    let live = module.reachable(roots.to_vec());
    let rounding = |m: f64| HALF_ROUNDOFF * m + HALF_SUBNORMAL_ERROR;
    // The first-order price of a value's own f16 rounding, through its gain: a literal's is
    // exact (most are f16 numbers), an op's its roundings (none for a move).
    let own: Vec<f64> = (0..n)
        .map(|i| {
            let e = &module.exprs[i];
            let m = magnitude(&ranges[i]);
            let allowed = forced[i].is_none() || matches!(e.op, Op::Literal(_));
            if !allowed || !live[i] || m.is_nan() || m >= HALF_MAX / 2.0 || !gain[i].is_finite() {
                return f64::INFINITY;
            }
            let err = match &e.op {
                Op::Literal(l) => {
                    l.0.iter()
                        .map(|c| (c - half::f16::from_f64(*c).to_f64()).abs())
                        .fold(0.0, f64::max)
                }
                op => {
                    let mut args = Vec::with_capacity(3);
                    op.for_each_arg(|a| {
                        args.push(Arg {
                            f: ranges[a.index()],
                            e: 0.0,
                            ty: module.ty(a),
                        })
                    });
                    let (k, m) = roundings(op, &ranges[i], &args);
                    k * rounding(m)
                }
            };
            times(gain[i], err)
        })
        .collect();
    let mut budget = tolerance;
    let mut best: Option<(Vec<bool>, Vec<f64>)> = None;
    // What converting each argument of a value to f16 costs, through the value's gain.
    let conversion = |i: usize, k: usize, a: Handle| -> f64 {
        let literal = matches!(module.exprs[a.index()].op, Op::Literal(_));
        if !is_float(module.ty(a)) || literal {
            return 0.0;
        }
        times(gain[i], lip[i][k]) * rounding(magnitude(&ranges[a.index()]))
    };
    let conversions = |i: usize| -> f64 {
        let (mut sum, mut k) = (0.0, 0);
        module.exprs[i].op.for_each_arg(|a| {
            sum += conversion(i, k, a);
            k += 1;
        });
        sum
    };
    // The operations worth f16, cheapest error per weight first (ties in arena order).
    let mut order: Vec<usize> = (0..n)
        .filter(|&i| own[i].is_finite() && weight(module, &module.exprs[i]) > 0.0)
        .collect();
    let ratio = |i: usize| (own[i] + conversions(i)) / weight(module, &module.exprs[i]);
    order.sort_by(|&a, &b| ratio(a).total_cmp(&ratio(b)).then(a.cmp(&b)));
    for _ in 0..16 {
        let mut half = vec![false; n];
        // What the conversions of a value to f16 for its half users cost, charged when the
        // users were taken (a value taken later in f16 needs them no more).
        let mut charged = vec![0.0f64; n];
        let mut users_half = vec![false; n];
        let mut spent = 0.0;
        let take = |i: usize,
                    half: &mut Vec<bool>,
                    charged: &mut Vec<f64>,
                    users_half: &mut Vec<bool>,
                    spent: &mut f64,
                    limit: f64| {
            let delta = own[i] + conversions(i) - charged[i];
            if half[i] || delta.is_nan() || *spent + delta > limit {
                return;
            }
            half[i] = true;
            *spent += delta;
            let mut k = 0;
            module.exprs[i].op.for_each_arg(|a| {
                charged[a.index()] += conversion(i, k, a);
                users_half[a.index()] = true;
                k += 1;
            });
        };
        for &i in &order {
            take(
                i,
                &mut half,
                &mut charged,
                &mut users_half,
                &mut spent,
                budget,
            );
        }
        // Moves and constants follow their half users where that costs nothing more than the
        // conversions they save.
        for i in (0..n).rev() {
            if users_half[i] && own[i].is_finite() && weight(module, &module.exprs[i]) == 0.0 {
                take(
                    i,
                    &mut half,
                    &mut charged,
                    &mut users_half,
                    &mut spent,
                    budget,
                );
            }
        }
        let (retyped, map) = retype(module, &half);
        let retyped_ranges = retyped_ranges(&retyped, &map, &ranges);
        let b = bounds(&retyped, &retyped_ranges);
        let worst = roots
            .iter()
            .map(|r| b[map[r.index()].index()])
            .fold(0.0, f64::max);
        if worst <= tolerance {
            let per_value = (0..n).map(|i| b[map[i].index()]).collect();
            best = Some((half, per_value));
            break;
        }
        budget *= 0.75;
    }
    let (half, per_value) = best.unwrap_or_else(|| {
        let half = vec![false; n];
        let (retyped, map) = retype(module, &half);
        let b = bounds(&retyped, &retyped_ranges(&retyped, &map, &ranges));
        let per_value = (0..n).map(|i| b[map[i].index()]).collect();
        (half, per_value)
    });
    let values: Vec<ValueChoice> = (0..n)
        .filter(|&i| live[i] && is_float(module.exprs[i].ty))
        .filter(|&i| !matches!(module.exprs[i].op, Op::Literal(_)))
        .map(|i| ValueChoice {
            value: Handle(i as u32),
            half: half[i],
            lo: ranges[i].lo,
            hi: ranges[i].hi,
            bound: per_value[i],
            why_f32: if half[i] {
                None
            } else {
                Some(forced[i].unwrap_or(if !magnitude(&ranges[i]).is_finite() {
                    "unbounded range"
                } else if !gain[i].is_finite() {
                    "no bound through its users"
                } else {
                    "over the error budget"
                }))
            },
        })
        .collect();
    let bound = roots
        .iter()
        .map(|r| per_value[r.index()])
        .fold(0.0, f64::max);
    Choice {
        tolerance,
        half,
        values,
        bound,
        at: Vec::new(),
    }
}

/// The ranges of a retyped module's expressions: each that of the value it stands for (a
/// conversion inserted for a value has the value's range).
fn retyped_ranges(retyped: &Module, map: &[Handle], ranges: &[Facts]) -> Vec<Facts> {
    let mut out = vec![Facts::UNKNOWN; retyped.exprs.len()];
    let mut from = 0usize;
    for (i, h) in map.iter().enumerate() {
        for slot in out.iter_mut().take(h.index() + 1).skip(from) {
            *slot = ranges[i];
        }
        from = from.max(h.index() + 1);
    }
    // A conversion of an argument stands for the argument, not for its user.
    // A constant written anew in another precision has its own values' range.
    for (i, e) in retyped.exprs.iter().enumerate() {
        match e.op {
            Op::Convert(a) if is_float(e.ty) && is_float(retyped.ty(a)) => out[i] = out[a.index()],
            Op::Literal(_) => out[i] = facts::of(&e.op, &[], &[]),
            _ => {}
        }
    }
    out
}

/// `module` with each float value in f16 (half) where `half` says so and in f32 elsewhere,
/// conversions inserted where an argument's precision differs from its user's; properties,
/// inputs and samples keep their types (their users convert). Comparisons compare in f32 (a
/// half operand widens exactly), texture coordinates and per-vertex terms are f32. Returns the
/// module and, per expression of `module`, the expression that stands for it.
pub fn retype(module: &Module, half: &[bool]) -> (Module, Vec<Handle>) {
    let mut out = Module {
        exprs: Vec::with_capacity(module.exprs.len() + module.exprs.len() / 4),
        nodes: module.nodes.clone(),
        fixed_quantized: module.fixed_quantized,
    };
    let mut map: Vec<Handle> = Vec::with_capacity(module.exprs.len());
    let mut converted: FastMap<(Handle, Elem), Handle> = FastMap::default();
    let convert = |out: &mut Module,
                   converted: &mut FastMap<(Handle, Elem), Handle>,
                   h: Handle,
                   elem: Elem|
     -> Handle {
        let ty = out.ty(h);
        if !is_float(ty) || ty.elem() == Some(elem) {
            return h;
        }
        *converted.entry((h, elem)).or_insert_with(|| {
            let origin = crate::ir::Origin {
                port: None,
                ..out.expr(h).origin
            };
            // A constant is written in the new precision, not converted at run time.
            let op = match &out.expr(h).op {
                Op::Literal(l) => Op::Literal(l.clone()),
                _ => Op::Convert(h),
            };
            out.exprs.push(Expr {
                op,
                ty: ty.with_elem(elem),
                origin,
            });
            Handle(out.exprs.len() as u32 - 1)
        })
    };
    for (i, e) in module.exprs.iter().enumerate() {
        let want = if half[i] { Elem::Half } else { Elem::Float };
        let mut op = e.op.clone();
        op.map_args(|a| map[a.index()]);
        let ty = match &e.op {
            Op::Input(_) | Op::Sample { .. } => e.ty,
            // Hand-written code stays exact: its half and fixed ports become float.
            Op::Custom(..) if is_float(e.ty) => e.ty.with_elem(Elem::Float),
            Op::Custom(..) => e.ty,
            // A property is stored as f32 whatever its declared precision; its half users
            // convert it.
            Op::Property(_) | Op::Interpolated { .. } if is_float(e.ty) => {
                e.ty.with_elem(Elem::Float)
            }
            _ if is_float(e.ty) => e.ty.with_elem(want),
            _ => e.ty,
        };
        let h = match &mut op {
            // A precision change is the argument in the chosen precision; an int or bool
            // converted to a float stays a conversion.
            Op::Convert(a) if is_float(ty) && is_float(out.ty(*a)) => {
                let c = convert(&mut out, &mut converted, *a, ty.elem().unwrap_or(want));
                map.push(c);
                continue;
            }
            Op::Convert(_) => op,
            Op::Binary(b, x, y) if b.is_comparison() => {
                *x = convert(&mut out, &mut converted, *x, Elem::Float);
                *y = convert(&mut out, &mut converted, *y, Elem::Float);
                op
            }
            Op::Ternary(TernaryOp::Select, x, y, _) => {
                *x = convert(&mut out, &mut converted, *x, want);
                *y = convert(&mut out, &mut converted, *y, want);
                op
            }
            Op::Sample { coord, lod, .. } => {
                *coord = convert(&mut out, &mut converted, *coord, Elem::Float);
                if let Some(l) = lod {
                    *l = convert(&mut out, &mut converted, *l, Elem::Float);
                }
                op
            }
            Op::Input(_) | Op::Property(_) | Op::Literal(_) => op,
            Op::Custom(f, args) => {
                if let Some(wide) = f.widened() {
                    *f = crate::ir::custom::FnRef(std::sync::Arc::new(wide));
                }
                for (a, (_, t)) in args.iter_mut().zip(&f.params) {
                    *a = convert(
                        &mut out,
                        &mut converted,
                        *a,
                        t.elem().unwrap_or(Elem::Float),
                    );
                }
                op
            }
            _ => {
                let elem = ty.elem().filter(|e| e.is_float()).unwrap_or(want);
                let mut args = Vec::with_capacity(3);
                op.for_each_arg(|a| args.push(a));
                let conv: Vec<Handle> = args
                    .into_iter()
                    .map(|a| convert(&mut out, &mut converted, a, elem))
                    .collect();
                let mut k = 0;
                op.map_args(|_| {
                    k += 1;
                    conv[k - 1]
                });
                op
            }
        };
        out.exprs.push(Expr {
            op: h,
            ty,
            origin: e.origin,
        });
        map.push(Handle(out.exprs.len() as u32 - 1));
    }
    (out, map)
}

/// The share of `module`'s weighed operations (the cost model's weights, an f16 operation at
/// half weight) that runs in f16, of those reachable from `roots`; with the total weight.
pub fn half_share(module: &Module, roots: &[Handle]) -> (f64, f64) {
    let live = module.reachable(roots.to_vec());
    let (mut half, mut total) = (0.0, 0.0);
    for (i, e) in module.exprs.iter().enumerate() {
        if !live[i] {
            continue;
        }
        let w = weight(module, e);
        if matches!(e.ty.elem(), Some(Elem::Half | Elem::Fixed)) {
            half += w / 2.0;
            total += w / 2.0;
        } else {
            total += w;
        }
    }
    (half, total)
}
