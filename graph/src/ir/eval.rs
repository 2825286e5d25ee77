//! The CPU reference evaluator: every IR op in f64, with optional emulation of the precision the
//! GPU computes in (f32 or f16 rounding after each operation). The strict mode's fixed
//! quantisation is not a rounding here: it is IR ([`Module::with_fixed_quantized`]), which the
//! evaluator runs like any other ops. Constant folding uses it too, so folded constants and
//! run-time values agree.
//!
//! Each op is implemented here independently of the WGSL writer (`matgraph-codegen`), from its
//! definition in `ir`: the two test each other. Guards are not ops: the builder lowers them into
//! the IR (`lower::Builder::pow`, ...), so neither backend writes them.

use crate::ir::{BinaryOp, Module, Op, Raw, TernaryOp, UnaryOp};
use crate::types::{Elem, Type};

/// Up to 16 components (a float4x4), row-major for matrices.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Value {
    n: u8,
    c: [f64; 16],
}

impl Value {
    pub fn from_slice(v: &[f64]) -> Value {
        let mut c = [0.0; 16];
        c[..v.len()].copy_from_slice(v);
        Value {
            n: v.len() as u8,
            c,
        }
    }

    pub fn splat(n: usize, x: f64) -> Value {
        let mut c = [0.0; 16];
        c[..n].fill(x);
        Value { n: n as u8, c }
    }

    pub fn as_slice(&self) -> &[f64] {
        &self.c[..self.n as usize]
    }

    pub fn len(&self) -> usize {
        self.n as usize
    }

    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    fn map(&self, f: impl Fn(f64) -> f64) -> Value {
        let mut out = *self;
        for x in &mut out.c[..self.n as usize] {
            *x = f(*x);
        }
        out
    }

    fn zip(&self, o: &Value, f: impl Fn(f64, f64) -> f64) -> Value {
        let mut out = *self;
        for i in 0..self.n as usize {
            out.c[i] = f(self.c[i], o.c[i]);
        }
        out
    }

    fn dot(&self, o: &Value) -> f64 {
        (0..self.n as usize).map(|i| self.c[i] * o.c[i]).sum()
    }
}

/// How one element kind is rounded after every operation.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Round {
    /// f64, no rounding: the exact reference.
    Exact,
    F32,
    F16,
}

/// The rounding of each float precision.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct Emulation {
    pub float: Round,
    pub half: Round,
    /// How `fixed` is stored (as half: f16 where the target has shader-f16, else f32).
    pub fixed: Round,
    /// The strict mode: `fixed` values are quantised to 1/256 in [-2, 2]. The quantisation is
    /// IR ([`Module::with_fixed_quantized`]): [`evaluate_quad`] evaluates a module's quantised
    /// form when this is set and the module is not quantised yet.
    pub quantize_fixed: bool,
}

/// The precision modes of spec section 7.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Default)]
pub enum Precision {
    /// float -> f32, half and fixed -> f16 where the target has shader-f16, else f32.
    #[default]
    Declared,
    /// Everything f32.
    AllFloat,
    /// As declared, but fixed is emulated: clamped to [-2, 2] and rounded to 1/256.
    Strict,
    /// f16 or f32 per value, chosen by an error bound within a tolerance
    /// (`ir::precision`). The program evaluated and emitted is the material's retyped form
    /// (`Material::with_auto_precision`), whose half values are f16 where the target has
    /// shader-f16: the emulation of that form is the declared one.
    Auto,
}

impl Precision {
    /// The modes' names, as documents and the command line spell them.
    pub const NAMES: &'static [&'static str] = crate::format::PRECISIONS;

    pub fn parse(s: &str) -> Option<Precision> {
        Some(match s {
            "declared" => Precision::Declared,
            "all-float" => Precision::AllFloat,
            "strict" => Precision::Strict,
            "auto" => Precision::Auto,
            _ => return None,
        })
    }

    pub fn name(self) -> &'static str {
        match self {
            Precision::Declared => "declared",
            Precision::AllFloat => "all-float",
            Precision::Strict => "strict",
            Precision::Auto => "auto",
        }
    }
}

impl Emulation {
    /// No rounding at all.
    pub const EXACT: Emulation = Emulation {
        float: Round::Exact,
        half: Round::Exact,
        fixed: Round::Exact,
        quantize_fixed: false,
    };

    /// What generated code computes in for this mode and target.
    pub fn of(precision: Precision, shader_f16: bool) -> Emulation {
        let half = if shader_f16 && precision != Precision::AllFloat {
            Round::F16
        } else {
            Round::F32
        };
        Emulation {
            float: Round::F32,
            half,
            fixed: half,
            quantize_fixed: precision == Precision::Strict,
        }
    }

    fn round_of(&self, elem: Elem) -> Round {
        match elem {
            Elem::Float => self.float,
            Elem::Half => self.half,
            Elem::Fixed => self.fixed,
            Elem::Int | Elem::Bool => Round::Exact,
        }
    }

    /// Rounds a value of type `ty` as the emulated hardware would store it.
    pub fn round(&self, ty: Type, v: Value) -> Value {
        match ty.elem().map(|e| self.round_of(e)) {
            None | Some(Round::Exact) => v,
            Some(Round::F32) => v.map(|x| x as f32 as f64),
            Some(Round::F16) => v.map(|x| half::f16::from_f64(x).to_f64()),
        }
    }
}

/// The smallest positive normal number of a precision: the floor of the rsqrt, log2 and
/// normalize guards. Half and fixed use f16's, float uses f32's, whatever the target stores.
pub fn tiny(elem: Option<Elem>) -> f64 {
    match elem {
        Some(Elem::Half | Elem::Fixed) => 6.103_515_625e-5,
        Some(Elem::Float | Elem::Int | Elem::Bool) | None => f32::MIN_POSITIVE as f64,
    }
}

/// Computes one pure op from its argument values. `ty` is the result type.
pub fn apply(op: &Op, ty: Type, args: &[Value], arg_types: &[Type]) -> Value {
    let arg_ty = |i: usize| arg_types[i];
    match op {
        Op::Literal(l) => Value::from_slice(&l.0),
        Op::Input(_) | Op::Property(_) | Op::Sample { .. } => Value::splat(ty.components(), 0.0),
        Op::Convert(_) => {
            let from = arg_ty(0).elem();
            args[0].map(|x| match (from, ty.elem()) {
                (_, Some(Elem::Bool)) => f64::from(u8::from(x != 0.0)),
                (Some(f), Some(Elem::Int)) if f.is_float() => {
                    x.trunc().clamp(i32::MIN as f64, i32::MAX as f64)
                }
                _ => x,
            })
        }
        Op::Splat(_) => Value::splat(ty.components(), args[0].c[0]),
        Op::Custom(f, _) => {
            let args: Vec<Vec<f64>> = args.iter().map(|a| a.as_slice().to_vec()).collect();
            Value::from_slice(&f.eval(&args))
        }
        // At one point a per-vertex term equals its per-fragment value.
        Op::Interpolated { .. } => args[0],
        Op::Swizzle(_, idx) => {
            let v: Vec<f64> = idx.iter().map(|&i| args[0].c[i as usize]).collect();
            Value::from_slice(&v)
        }
        Op::Compose(_) => {
            let v: Vec<f64> = args
                .iter()
                .flat_map(|a| a.as_slice().iter().copied())
                .collect();
            Value::from_slice(&v)
        }
        Op::Unary(u, _) => unary(*u, &args[0], arg_ty(0)),
        Op::Binary(b, _, _) => binary(*b, &args[0], &args[1], arg_ty(0), arg_ty(1), ty),
        Op::Ternary(t, _, _, _) => {
            let (a, b, c) = (&args[0], &args[1], &args[2]);
            match t {
                TernaryOp::Clamp => {
                    let lo = a.zip(b, f64::max);
                    lo.zip(c, f64::min)
                }
                TernaryOp::Lerp => {
                    let mut out = *a;
                    for i in 0..a.len() {
                        out.c[i] = a.c[i] * (1.0 - c.c[i]) + b.c[i] * c.c[i];
                    }
                    out
                }
                TernaryOp::Select => {
                    let mut out = *a;
                    for i in 0..a.len() {
                        let k = if c.len() == 1 { 0 } else { i };
                        if c.c[k] != 0.0 {
                            out.c[i] = b.c[i];
                        }
                    }
                    out
                }
            }
        }
    }
}

fn unary(u: UnaryOp, a: &Value, ty: Type) -> Value {
    match u {
        UnaryOp::Negate => a.map(|x| -x),
        UnaryOp::Abs => a.map(f64::abs),
        UnaryOp::Floor => a.map(f64::floor),
        UnaryOp::Round => a.map(f64::round_ties_even),
        UnaryOp::Fract => a.map(|x| x - x.floor()),
        UnaryOp::Sqrt => a.map(f64::sqrt),
        UnaryOp::Rsqrt => a.map(|x| 1.0 / x.sqrt()),
        UnaryOp::Sin => a.map(f64::sin),
        UnaryOp::Cos => a.map(f64::cos),
        UnaryOp::Exp2 => a.map(f64::exp2),
        UnaryOp::Log2 => a.map(f64::log2),
        UnaryOp::Saturate => a.map(|x| x.clamp(0.0, 1.0)),
        UnaryOp::Length => Value::from_slice(&[a.dot(a).sqrt()]),
        // Pointwise there are no neighbours; `evaluate_quad` computes the real derivatives.
        UnaryOp::Dpdx | UnaryOp::Dpdy | UnaryOp::Fwidth => a.map(|_| 0.0),
        UnaryOp::Transpose => {
            let Type::Matrix { rows, cols, .. } = ty else {
                return *a;
            };
            let (r, c) = (rows as usize, cols as usize);
            let mut out = *a;
            for i in 0..r {
                for j in 0..c {
                    out.c[j * r + i] = a.c[i * c + j];
                }
            }
            out
        }
    }
}

fn binary(op: BinaryOp, a: &Value, b: &Value, ta: Type, tb: Type, ty: Type) -> Value {
    let int = ta.elem() == Some(Elem::Int);
    match op {
        BinaryOp::Add => a.zip(b, |x, y| x + y),
        BinaryOp::Subtract => a.zip(b, |x, y| x - y),
        BinaryOp::Multiply => a.zip(b, |x, y| x * y),
        // WGSL's integer division truncates.
        BinaryOp::Divide if int => a.zip(b, |x, y| (x / y).trunc()),
        BinaryOp::Divide => a.zip(b, |x, y| x / y),
        BinaryOp::Min => a.zip(b, f64::min),
        BinaryOp::Max => a.zip(b, f64::max),
        BinaryOp::Pow => a.zip(b, f64::powf),
        BinaryOp::Step => a.zip(b, |edge, x| if x >= edge { 1.0 } else { 0.0 }),
        BinaryOp::Dot => Value::from_slice(&[a.dot(b)]),
        BinaryOp::Cross => {
            let (x, y) = (a.as_slice(), b.as_slice());
            Value::from_slice(&[
                x[1] * y[2] - x[2] * y[1],
                x[2] * y[0] - x[0] * y[2],
                x[0] * y[1] - x[1] * y[0],
            ])
        }
        BinaryOp::Distance => {
            let d = a.zip(b, |x, y| x - y);
            Value::from_slice(&[d.dot(&d).sqrt()])
        }
        BinaryOp::Less => a.zip(b, |x, y| f64::from(u8::from(x < y))),
        BinaryOp::LessEqual => a.zip(b, |x, y| f64::from(u8::from(x <= y))),
        BinaryOp::Greater => a.zip(b, |x, y| f64::from(u8::from(x > y))),
        BinaryOp::Equal => a.zip(b, |x, y| f64::from(u8::from(x == y))),
        BinaryOp::Reflect => {
            let k = 2.0 * b.dot(a);
            a.zip(b, |i, n| i - k * n)
        }
        BinaryOp::Mul => {
            // Cg semantics over row-major storage.
            let dims = |t: Type| match t {
                Type::Matrix { rows, cols, .. } => (rows as usize, cols as usize),
                Type::Vector { width, .. } => (0, width as usize),
                _ => (0, 0),
            };
            let ((ra, ca), (rb, cb)) = (dims(ta), dims(tb));
            let mut out = Value::splat(ty.components(), 0.0);
            match (ra, rb) {
                (0, _) => {
                    // row vector x matrix
                    for j in 0..cb {
                        out.c[j] = (0..ca).map(|k| a.c[k] * b.c[k * cb + j]).sum();
                    }
                }
                (_, 0) => {
                    for i in 0..ra {
                        out.c[i] = (0..ca).map(|k| a.c[i * ca + k] * b.c[k]).sum();
                    }
                }
                _ => {
                    for i in 0..ra {
                        for j in 0..cb {
                            out.c[i * cb + j] =
                                (0..ca).map(|k| a.c[i * ca + k] * b.c[k * cb + j]).sum();
                        }
                    }
                }
            }
            out
        }
    }
}

/// How a texture sample picks its mip level.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Lod {
    /// An explicit level (texture_sample_lod, or level 0 in the vertex stage).
    Level(f64),
    /// Implicit: from the screen-space derivatives of the coordinate (per pixel step in x, y;
    /// the first two or three components).
    Derivatives { dx: [f64; 3], dy: [f64; 3] },
}

/// What the evaluator reads from the mesh, scene and material at one point.
pub trait Env {
    /// A varying (interpolated) or scene value.
    fn input(&self, raw: Raw) -> Value;
    fn property(&self, index: u32) -> Value;
    /// Samples texture property `texture` at `coord` (float2 UV, or a float3 cube direction).
    fn sample(&self, texture: u32, coord: &Value, lod: Lod) -> Value;
    /// The interpolated value of the vertex-evaluated term `term` (an [`Op::Interpolated`]) at
    /// this point, where a renderer computed it at the vertices; `None` (the default, and in the
    /// vertex stage) evaluates the term here, which is what it means at one point.
    fn interpolated(&self, term: crate::ir::Handle) -> Option<Value> {
        let _ = term;
        None
    }
}

/// Evaluates every expression marked in `live` (all when None) at one point, in arena order.
/// Derivatives are 0 here: a point has no neighbours (see [`evaluate_quad`]).
pub fn evaluate(
    module: &Module,
    env: &dyn Env,
    emu: Emulation,
    live: Option<&[bool]>,
) -> Vec<Value> {
    evaluate_quad(module, [env; 4], emu, live, false)
        .into_iter()
        .map(|q| q[0])
        .collect()
}

/// Evaluates a 2x2 pixel quad in lockstep, as a GPU does: lanes 0, 1 are the top row (x, x+1),
/// lanes 2, 3 the bottom row. Derivatives and implicit texture levels come from the lanes'
/// differences (fine derivatives: per row for x, per column for y). `vertex_stage`: implicit
/// samples read level 0.
pub fn evaluate_quad(
    module: &Module,
    envs: [&dyn Env; 4],
    emu: Emulation,
    live: Option<&[bool]>,
    vertex_stage: bool,
) -> Vec<[Value; 4]> {
    if emu.quantize_fixed && !module.fixed_quantized {
        return evaluate_quantized(module, envs, emu, live, vertex_stage);
    }
    let empty = Value::splat(0, 0.0);
    let mut values: Vec<[Value; 4]> = Vec::with_capacity(module.exprs.len());
    let mut args: Vec<Value> = Vec::with_capacity(3);
    let mut types: Vec<Type> = Vec::with_capacity(3);
    for (i, e) in module.exprs.iter().enumerate() {
        if live.is_some_and(|l| !l[i]) {
            values.push([empty; 4]);
            continue;
        }
        let quad: [Value; 4] = match &e.op {
            Op::Input(input) => {
                std::array::from_fn(|l| emu.round(Type::FLOAT4, envs[l].input(*input)))
            }
            Op::Property(p) => std::array::from_fn(|l| {
                emu.round(e.ty, emu.round(Type::FLOAT4, envs[l].property(*p)))
            }),
            Op::Sample {
                texture,
                coord,
                lod,
            } => {
                let c = &values[coord.index()];
                std::array::from_fn(|l| {
                    let lod = match lod {
                        Some(h) => Lod::Level(values[h.index()][l].c[0]),
                        None if vertex_stage => Lod::Level(0.0),
                        None => Lod::Derivatives {
                            dx: first3(diff(&c[l | 1], &c[l & !1])),
                            dy: first3(diff(&c[l | 2], &c[l & !2])),
                        },
                    };
                    emu.round(Type::FLOAT4, envs[l].sample(*texture, &c[l], lod))
                })
            }
            Op::Interpolated { value, .. } => std::array::from_fn(|l| {
                let v = envs[l]
                    .interpolated(crate::ir::Handle(i as u32))
                    .unwrap_or(values[value.index()][l]);
                emu.round(e.ty, v)
            }),
            Op::Unary(u, a) if u.needs_derivatives() => {
                let v = &values[a.index()];
                std::array::from_fn(|l| {
                    let dx = diff(&v[l | 1], &v[l & !1]);
                    let dy = diff(&v[l | 2], &v[l & !2]);
                    let d = match u {
                        UnaryOp::Dpdx => dx,
                        UnaryOp::Dpdy => dy,
                        _ => dx.zip(&dy, |x, y| x.abs() + y.abs()),
                    };
                    emu.round(e.ty, d)
                })
            }
            op => std::array::from_fn(|l| {
                args.clear();
                types.clear();
                op.for_each_arg(|a| {
                    args.push(values[a.index()][l]);
                    types.push(module.ty(a));
                });
                emu.round(e.ty, apply(op, e.ty, &args, &types))
            }),
        };
        values.push(quad);
    }
    values
}

/// [`evaluate_quad`] of the strict mode on a module not yet quantised: evaluates its quantised
/// form and gives each expression of `module` its quantised value. A renderer that evaluates one
/// material many times quantises it once instead (`Material::with_fixed_quantized`).
fn evaluate_quantized(
    module: &Module,
    envs: [&dyn Env; 4],
    emu: Emulation,
    live: Option<&[bool]>,
    vertex_stage: bool,
) -> Vec<[Value; 4]> {
    let (q, map) = module.with_fixed_quantized();
    // Each expression of `q` belongs to the expression of `module` it was made for.
    let mut owner = vec![0u32; q.exprs.len()];
    let mut from = 0;
    for (i, h) in map.iter().enumerate() {
        owner[from..=h.index()].fill(i as u32);
        from = h.index() + 1;
    }
    let qlive: Option<Vec<bool>> = live.map(|l| owner.iter().map(|&o| l[o as usize]).collect());
    let wrapped = envs.map(|inner| Quantized {
        inner,
        owner: &owner,
    });
    let values = evaluate_quad(
        &q,
        [&wrapped[0], &wrapped[1], &wrapped[2], &wrapped[3]],
        emu,
        qlive.as_deref(),
        vertex_stage,
    );
    map.iter().map(|h| values[h.index()]).collect()
}

/// An environment seen from a quantised module: its vertex-evaluated terms are asked for by the
/// handle of the original module.
struct Quantized<'a> {
    inner: &'a dyn Env,
    owner: &'a [u32],
}

impl Env for Quantized<'_> {
    fn input(&self, raw: Raw) -> Value {
        self.inner.input(raw)
    }

    fn property(&self, index: u32) -> Value {
        self.inner.property(index)
    }

    fn sample(&self, texture: u32, coord: &Value, lod: Lod) -> Value {
        self.inner.sample(texture, coord, lod)
    }

    fn interpolated(&self, term: crate::ir::Handle) -> Option<Value> {
        self.inner
            .interpolated(crate::ir::Handle(self.owner[term.index()]))
    }
}

fn first3(v: Value) -> [f64; 3] {
    [v.c[0], v.c[1], v.c[2]]
}

fn diff(a: &Value, b: &Value) -> Value {
    a.zip(b, |x, y| x - y)
}
