//! The CPU evaluator of custom functions (spec section 10): an interpreter of the naga IR of a
//! [`Compiled`] custom function, in f64, for straight-line code, built-in math, vectors,
//! `let`/`var`, `if`, `switch`, loops (bounded: a loop that runs past [`STEPS`] gives NaN, never
//! a value) and calls of its helpers. What it does not interpret (matrices, arrays, structs,
//! a built-in it lacks) is found before it runs: the node then has no CPU evaluation, and
//! `matgraph test` and `render --reference` say so instead of giving a value.

use crate::custom::Compiled;
use matgraph_graph::ir::custom::CpuEval;
use naga::{
    BinaryOperator as B, Expression as E, Function, Handle, Literal, MathFunction as M,
    RelationalFunction as R, ScalarKind, Statement, TypeInner, UnaryOperator as U,
};
use std::sync::Arc;

/// The most statements and loop iterations one call may run.
pub const STEPS: usize = 100_000;

/// An interpreter of `c`, or why there is none.
pub fn interpreter(c: &Compiled) -> Result<Arc<dyn CpuEval>, String> {
    // The types its values have (the Cg aliases declare matrix types that a function need not
    // use): arguments, results, locals, constants and built values.
    let mut used = Vec::new();
    for (_, k) in c.module.constants.iter() {
        used.push(k.ty);
    }
    for (_, f) in c.module.functions.iter() {
        used.extend(f.arguments.iter().map(|a| a.ty));
        used.extend(f.result.iter().map(|r| r.ty));
        used.extend(f.local_variables.iter().map(|(_, l)| l.ty));
        for (_, e) in f.expressions.iter() {
            if let E::Compose { ty, .. } | E::ZeroValue(ty) = e {
                used.push(*ty);
            }
        }
    }
    for ty in used {
        match &c.module.types[ty].inner {
            TypeInner::Scalar(_) | TypeInner::Vector { .. } => {}
            other => return Err(format!("its WGSL uses {}", type_word(other))),
        }
    }
    for (_, f) in c.module.functions.iter() {
        for (_, e) in f.expressions.iter() {
            if let E::Math { fun, .. } = e
                && !supported(*fun)
            {
                return Err(format!(
                    "its WGSL calls `{fun:?}`, which the CPU evaluator lacks"
                ));
            }
            if let E::Derivative { .. } = e {
                return Err("its WGSL takes a derivative".to_owned());
            }
        }
    }
    Ok(Arc::new(Interpreter {
        module: c.module.clone(),
        wrapper: c.wrapper,
    }))
}

fn type_word(t: &TypeInner) -> &'static str {
    match t {
        TypeInner::Matrix { .. } => "a matrix",
        TypeInner::Array { .. } => "an array",
        TypeInner::Struct { .. } => "a struct",
        _ => "a type the CPU evaluator lacks",
    }
}

fn supported(f: M) -> bool {
    matches!(
        f,
        M::Abs
            | M::Min
            | M::Max
            | M::Clamp
            | M::Saturate
            | M::Cos
            | M::Sin
            | M::Tan
            | M::Acos
            | M::Asin
            | M::Atan
            | M::Atan2
            | M::Sqrt
            | M::InverseSqrt
            | M::Pow
            | M::Exp
            | M::Exp2
            | M::Log
            | M::Log2
            | M::Floor
            | M::Ceil
            | M::Round
            | M::Fract
            | M::Trunc
            | M::Sign
            | M::Dot
            | M::Cross
            | M::Length
            | M::Distance
            | M::Normalize
            | M::Mix
            | M::Step
            | M::SmoothStep
            | M::Reflect
            | M::Fma
            | M::Radians
            | M::Degrees
    )
}

#[derive(Debug)]
struct Interpreter {
    module: naga::Module,
    wrapper: Handle<Function>,
}

impl CpuEval for Interpreter {
    fn call(&self, args: &[Vec<f64>]) -> Option<Vec<f64>> {
        let mut steps = 0;
        self.run(self.wrapper, args, &mut steps, 0)
    }
}

fn components(t: &TypeInner) -> usize {
    match t {
        TypeInner::Vector { size, .. } => *size as usize,
        _ => 1,
    }
}

/// A value while interpreting: components, or a pointer to a local (and a component of it).
#[derive(Clone, Debug)]
enum V {
    Data(Vec<f64>),
    Ptr(Handle<naga::LocalVariable>, Option<usize>),
}

enum Flow {
    Next,
    Break,
    Continue,
    Return(Option<Vec<f64>>),
}

struct Frame<'f> {
    f: &'f Function,
    args: &'f [Vec<f64>],
    exprs: Vec<Option<V>>,
    locals: Vec<Vec<f64>>,
}

impl Interpreter {
    fn run(
        &self,
        func: Handle<Function>,
        args: &[Vec<f64>],
        steps: &mut usize,
        depth: usize,
    ) -> Option<Vec<f64>> {
        if depth > 32 {
            return None;
        }
        let f = &self.module.functions[func];
        let mut frame = Frame {
            f,
            args,
            exprs: vec![None; f.expressions.len()],
            locals: f
                .local_variables
                .iter()
                .map(|(_, l)| vec![0.0; components(&self.module.types[l.ty].inner)])
                .collect(),
        };
        for (h, l) in f.local_variables.iter() {
            if let Some(init) = l.init {
                let v = self.data(&mut frame, init, steps, depth)?;
                frame.locals[h.index()] = v;
            }
        }
        match self.block(&mut frame, &f.body, steps, depth)? {
            Flow::Return(v) => v,
            _ => None,
        }
    }

    fn block(
        &self,
        fr: &mut Frame,
        b: &naga::Block,
        steps: &mut usize,
        depth: usize,
    ) -> Option<Flow> {
        for s in b.iter() {
            *steps += 1;
            if *steps > STEPS {
                return None;
            }
            let flow = match s {
                Statement::Emit(range) => {
                    for h in range.clone() {
                        let v = self.expr(fr, h, steps, depth)?;
                        fr.exprs[h.index()] = Some(v);
                    }
                    Flow::Next
                }
                Statement::Block(b) => self.block(fr, b, steps, depth)?,
                Statement::If {
                    condition,
                    accept,
                    reject,
                } => {
                    let c = self.data(fr, *condition, steps, depth)?[0] != 0.0;
                    self.block(fr, if c { accept } else { reject }, steps, depth)?
                }
                Statement::Switch { selector, cases } => {
                    let x = self.data(fr, *selector, steps, depth)?[0];
                    let mut flow = Flow::Next;
                    let mut falling = false;
                    for c in cases {
                        let hit = falling
                            || match c.value {
                                naga::SwitchValue::I32(v) => x == f64::from(v),
                                naga::SwitchValue::U32(v) => x == f64::from(v),
                                naga::SwitchValue::Default => false,
                            };
                        if hit {
                            flow = self.block(fr, &c.body, steps, depth)?;
                            falling = c.fall_through;
                            if !falling {
                                break;
                            }
                        }
                    }
                    if !cases.iter().any(|c| match c.value {
                        naga::SwitchValue::I32(v) => x == f64::from(v),
                        naga::SwitchValue::U32(v) => x == f64::from(v),
                        naga::SwitchValue::Default => false,
                    }) && let Some(d) =
                        cases.iter().find(|c| c.value == naga::SwitchValue::Default)
                    {
                        flow = self.block(fr, &d.body, steps, depth)?;
                    }
                    match flow {
                        Flow::Break => Flow::Next,
                        other => other,
                    }
                }
                Statement::Loop {
                    body,
                    continuing,
                    break_if,
                } => loop {
                    *steps += 1;
                    if *steps > STEPS {
                        return None;
                    }
                    match self.block(fr, body, steps, depth)? {
                        Flow::Break => break Flow::Next,
                        Flow::Return(v) => break Flow::Return(v),
                        Flow::Next | Flow::Continue => {}
                    }
                    self.block(fr, continuing, steps, depth)?;
                    if let Some(c) = break_if
                        && self.data(fr, *c, steps, depth)?[0] != 0.0
                    {
                        break Flow::Next;
                    }
                },
                Statement::Break => Flow::Break,
                Statement::Continue => Flow::Continue,
                Statement::Return { value } => Flow::Return(match value {
                    Some(v) => Some(self.data(fr, *v, steps, depth)?),
                    None => None,
                }),
                Statement::Store { pointer, value } => {
                    let v = self.data(fr, *value, steps, depth)?;
                    match self.expr(fr, *pointer, steps, depth)? {
                        V::Ptr(l, None) => fr.locals[l.index()] = v,
                        V::Ptr(l, Some(i)) => *fr.locals[l.index()].get_mut(i)? = v[0],
                        V::Data(_) => return None,
                    }
                    Flow::Next
                }
                Statement::Call {
                    function,
                    arguments,
                    result,
                } => {
                    let args: Option<Vec<Vec<f64>>> = arguments
                        .iter()
                        .map(|a| self.data(fr, *a, steps, depth))
                        .collect();
                    let out = self.run(*function, &args?, steps, depth + 1);
                    if let Some(r) = result {
                        fr.exprs[r.index()] = Some(V::Data(out?));
                    }
                    Flow::Next
                }
                _ => return None,
            };
            match flow {
                Flow::Next => {}
                other => return Some(other),
            }
        }
        Some(Flow::Next)
    }

    /// The components of expression `h` (a pointer is loaded).
    fn data(
        &self,
        fr: &mut Frame,
        h: Handle<E>,
        steps: &mut usize,
        depth: usize,
    ) -> Option<Vec<f64>> {
        match self.value(fr, h, steps, depth)? {
            V::Data(v) => Some(v),
            V::Ptr(l, None) => Some(fr.locals[l.index()].clone()),
            V::Ptr(l, Some(i)) => Some(vec![*fr.locals[l.index()].get(i)?]),
        }
    }

    /// Expression `h`: emitted ones as evaluated then, the others now.
    fn value(&self, fr: &mut Frame, h: Handle<E>, steps: &mut usize, depth: usize) -> Option<V> {
        if let Some(v) = &fr.exprs[h.index()] {
            return Some(v.clone());
        }
        self.expr(fr, h, steps, depth)
    }

    fn expr(&self, fr: &mut Frame, h: Handle<E>, steps: &mut usize, depth: usize) -> Option<V> {
        let e = &fr.f.expressions[h];
        let mut d = |x: Handle<E>| self.data(fr, x, steps, depth);
        let v = match e {
            E::Literal(l) => vec![literal(l)],
            E::Constant(c) => {
                let k = &self.module.constants[*c];
                return self.global(k.init);
            }
            E::ZeroValue(t) => vec![0.0; components(&self.module.types[*t].inner)],
            E::Compose { components, .. } => {
                let mut out = Vec::new();
                for c in components {
                    out.extend(d(*c)?);
                }
                out
            }
            E::Splat { size, value } => vec![d(*value)?[0]; *size as usize],
            E::Swizzle {
                size,
                vector,
                pattern,
            } => {
                let v = d(*vector)?;
                pattern[..*size as usize]
                    .iter()
                    .map(|c| v.get(*c as usize).copied())
                    .collect::<Option<Vec<f64>>>()?
            }
            E::FunctionArgument(i) => fr.args.get(*i as usize)?.clone(),
            E::LocalVariable(l) => return Some(V::Ptr(*l, None)),
            E::Load { pointer } => d(*pointer)?,
            E::AccessIndex { base, index } => {
                return match self.value(fr, *base, steps, depth)? {
                    V::Ptr(l, None) => Some(V::Ptr(l, Some(*index as usize))),
                    V::Data(v) => Some(V::Data(vec![*v.get(*index as usize)?])),
                    V::Ptr(..) => None,
                };
            }
            E::Access { base, index } => {
                let i = d(*index)?[0];
                // A negative or NaN index reads nothing.
                if i.is_nan() || i < 0.0 {
                    return None;
                }
                let i = i as usize;
                return match self.value(fr, *base, steps, depth)? {
                    V::Ptr(l, None) => Some(V::Ptr(l, Some(i))),
                    V::Data(v) => Some(V::Data(vec![*v.get(i)?])),
                    V::Ptr(..) => None,
                };
            }
            E::Unary { op, expr } => {
                let a = d(*expr)?;
                let kind = self.kind(fr.f, *expr);
                a.into_iter()
                    .map(|x| match op {
                        U::Negate => -x,
                        U::LogicalNot => f64::from(u8::from(x == 0.0)),
                        U::BitwiseNot if kind == Some(ScalarKind::Bool) => {
                            f64::from(u8::from(x == 0.0))
                        }
                        U::BitwiseNot => f64::from(!(x as i32)),
                    })
                    .collect()
            }
            E::Binary { op, left, right } => {
                let a = d(*left)?;
                let b = d(*right)?;
                let int = self.kind(fr.f, *left) == Some(ScalarKind::Sint)
                    || self.kind(fr.f, *left) == Some(ScalarKind::Uint);
                binary(*op, &a, &b, int)?
            }
            E::Select {
                condition,
                accept,
                reject,
            } => {
                let c = d(*condition)?;
                let a = d(*accept)?;
                let r = d(*reject)?;
                (0..a.len())
                    .map(|i| {
                        let k = if c.len() == 1 { c[0] } else { c[i] };
                        if k != 0.0 { a[i] } else { r[i] }
                    })
                    .collect()
            }
            E::Relational { fun, argument } => {
                let a = d(*argument)?;
                vec![f64::from(u8::from(match fun {
                    R::All => a.iter().all(|&x| x != 0.0),
                    R::Any => a.iter().any(|&x| x != 0.0),
                    R::IsNan => a[0].is_nan(),
                    R::IsInf => a[0].is_infinite(),
                }))]
            }
            E::Math {
                fun,
                arg,
                arg1,
                arg2,
                ..
            } => {
                let a = d(*arg)?;
                let b = match arg1 {
                    Some(x) => Some(d(*x)?),
                    None => None,
                };
                let c = match arg2 {
                    Some(x) => Some(d(*x)?),
                    None => None,
                };
                math(*fun, &a, b.as_deref(), c.as_deref())?
            }
            E::As {
                expr,
                kind,
                convert,
            } => {
                let a = d(*expr)?;
                if convert.is_none() {
                    return None; // a bitcast
                }
                a.into_iter()
                    .map(|x| match kind {
                        ScalarKind::Sint => x.trunc().clamp(i32::MIN as f64, i32::MAX as f64),
                        ScalarKind::Uint => x.trunc().clamp(0.0, u32::MAX as f64),
                        ScalarKind::Bool => f64::from(u8::from(x != 0.0)),
                        _ => x,
                    })
                    .collect()
            }
            // Set by its `Call`.
            E::CallResult(_) => return fr.exprs[h.index()].clone(),
            _ => return None,
        };
        Some(V::Data(v))
    }

    /// A module-scope constant's value.
    fn global(&self, h: Handle<E>) -> Option<V> {
        let e = &self.module.global_expressions[h];
        let v = match e {
            E::Literal(l) => vec![literal(l)],
            E::Constant(c) => return self.global(self.module.constants[*c].init),
            E::ZeroValue(t) => vec![0.0; components(&self.module.types[*t].inner)],
            E::Compose { components, .. } => {
                let mut out = Vec::new();
                for c in components {
                    match self.global(*c)? {
                        V::Data(v) => out.extend(v),
                        V::Ptr(..) => return None,
                    }
                }
                out
            }
            E::Splat { size, value } => match self.global(*value)? {
                V::Data(v) => vec![v[0]; *size as usize],
                V::Ptr(..) => return None,
            },
            _ => return None,
        };
        Some(V::Data(v))
    }

    fn kind(&self, f: &Function, h: Handle<E>) -> Option<ScalarKind> {
        // The kinds that matter (integer division, bitwise not) come from literals, arguments
        // and conversions; anything else is taken as float.
        match &f.expressions[h] {
            E::Literal(Literal::I32(_) | Literal::AbstractInt(_)) => Some(ScalarKind::Sint),
            E::Literal(Literal::U32(_)) => Some(ScalarKind::Uint),
            E::Literal(Literal::Bool(_)) => Some(ScalarKind::Bool),
            E::As { kind, .. } => Some(*kind),
            E::FunctionArgument(i) => {
                let ty = f.arguments.get(*i as usize)?.ty;
                self.module.types[ty].inner.scalar_kind()
            }
            E::Load { pointer } => self.kind(f, *pointer),
            E::LocalVariable(l) => {
                let ty = f.local_variables[*l].ty;
                self.module.types[ty].inner.scalar_kind()
            }
            _ => None,
        }
    }
}

fn literal(l: &Literal) -> f64 {
    match *l {
        Literal::F64(x) => x,
        Literal::F32(x) => f64::from(x),
        Literal::F16(x) => f64::from(x),
        Literal::U32(x) => f64::from(x),
        Literal::I32(x) => f64::from(x),
        Literal::U64(x) => x as f64,
        Literal::I64(x) => x as f64,
        Literal::U16(x) => f64::from(x),
        Literal::I16(x) => f64::from(x),
        Literal::Bool(b) => f64::from(u8::from(b)),
        Literal::AbstractInt(x) => x as f64,
        Literal::AbstractFloat(x) => x,
    }
}

/// Pairs the components of `a` and `b` (a scalar side broadcast).
fn zip(a: &[f64], b: &[f64], f: impl Fn(f64, f64) -> f64) -> Vec<f64> {
    let n = a.len().max(b.len());
    (0..n)
        .map(|i| {
            let x = if a.len() == 1 { a[0] } else { a[i] };
            let y = if b.len() == 1 { b[0] } else { b[i] };
            f(x, y)
        })
        .collect()
}

fn binary(op: B, a: &[f64], b: &[f64], int: bool) -> Option<Vec<f64>> {
    let bool_of = |c: bool| f64::from(u8::from(c));
    Some(match op {
        B::Add => zip(a, b, |x, y| x + y),
        B::Subtract => zip(a, b, |x, y| x - y),
        B::Multiply => zip(a, b, |x, y| x * y),
        B::Divide if int => zip(a, b, |x, y| if y == 0.0 { x } else { (x / y).trunc() }),
        B::Divide => zip(a, b, |x, y| x / y),
        B::Modulo if int => zip(a, b, |x, y| if y == 0.0 { 0.0 } else { x % y }),
        // WGSL's float % truncates (as C's fmod does).
        B::Modulo => zip(a, b, |x, y| x - y * (x / y).trunc()),
        B::Equal => zip(a, b, |x, y| bool_of(x == y)),
        B::NotEqual => zip(a, b, |x, y| bool_of(x != y)),
        B::Less => zip(a, b, |x, y| bool_of(x < y)),
        B::LessEqual => zip(a, b, |x, y| bool_of(x <= y)),
        B::Greater => zip(a, b, |x, y| bool_of(x > y)),
        B::GreaterEqual => zip(a, b, |x, y| bool_of(x >= y)),
        B::LogicalAnd => zip(a, b, |x, y| bool_of(x != 0.0 && y != 0.0)),
        B::LogicalOr => zip(a, b, |x, y| bool_of(x != 0.0 || y != 0.0)),
        // On booleans (the only bitwise ops a shading function needs).
        B::And => zip(a, b, |x, y| f64::from((x as i64 & y as i64) as i32)),
        B::InclusiveOr => zip(a, b, |x, y| f64::from((x as i64 | y as i64) as i32)),
        B::ExclusiveOr => zip(a, b, |x, y| f64::from((x as i64 ^ y as i64) as i32)),
        B::ShiftLeft | B::ShiftRight => return None,
    })
}

fn math(f: M, a: &[f64], b: Option<&[f64]>, c: Option<&[f64]>) -> Option<Vec<f64>> {
    let one = |g: fn(f64) -> f64| a.iter().map(|&x| g(x)).collect::<Vec<f64>>();
    let dot = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>();
    Some(match f {
        M::Abs => one(f64::abs),
        M::Min => zip(a, b?, f64::min),
        M::Max => zip(a, b?, f64::max),
        M::Clamp => {
            let lo = zip(a, b?, f64::max);
            zip(&lo, c?, f64::min)
        }
        M::Saturate => one(|x| x.clamp(0.0, 1.0)),
        M::Cos => one(f64::cos),
        M::Sin => one(f64::sin),
        M::Tan => one(f64::tan),
        M::Acos => one(f64::acos),
        M::Asin => one(f64::asin),
        M::Atan => one(f64::atan),
        M::Atan2 => zip(a, b?, f64::atan2),
        M::Sqrt => one(f64::sqrt),
        M::InverseSqrt => one(|x| 1.0 / x.sqrt()),
        M::Pow => zip(a, b?, f64::powf),
        M::Exp => one(f64::exp),
        M::Exp2 => one(f64::exp2),
        M::Log => one(f64::ln),
        M::Log2 => one(f64::log2),
        M::Floor => one(f64::floor),
        M::Ceil => one(f64::ceil),
        M::Round => one(f64::round_ties_even),
        M::Fract => one(|x| x - x.floor()),
        M::Trunc => one(f64::trunc),
        M::Sign => one(|x| {
            if x > 0.0 {
                1.0
            } else if x < 0.0 {
                -1.0
            } else {
                0.0
            }
        }),
        M::Dot => vec![dot(a, b?)],
        M::Cross => {
            let b = b?;
            if a.len() != 3 || b.len() != 3 {
                return None;
            }
            vec![
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ]
        }
        M::Length => vec![dot(a, a).sqrt()],
        M::Distance => {
            let d = zip(a, b?, |x, y| x - y);
            vec![dot(&d, &d).sqrt()]
        }
        M::Normalize => {
            let l = dot(a, a).sqrt();
            a.iter().map(|x| x / l).collect()
        }
        M::Mix => {
            let t = c?;
            let d = zip(b?, a, |y, x| y - x);
            let td = zip(&d, t, |p, q| p * q);
            zip(a, &td, |x, y| x + y)
        }
        M::Step => zip(a, b?, |edge, x| f64::from(u8::from(x >= edge))),
        M::SmoothStep => {
            let (e1, x) = (b?, c?);
            let n = a.len().max(e1.len()).max(x.len());
            (0..n)
                .map(|i| {
                    let pick = |v: &[f64]| if v.len() == 1 { v[0] } else { v[i] };
                    let (lo, hi, x) = (pick(a), pick(e1), pick(x));
                    let t = ((x - lo) / (hi - lo)).clamp(0.0, 1.0);
                    t * t * (3.0 - 2.0 * t)
                })
                .collect()
        }
        M::Reflect => {
            let n = b?;
            let k = 2.0 * dot(n, a);
            zip(a, n, |i, n| i - k * n)
        }
        M::Fma => {
            let p = zip(a, b?, |x, y| x * y);
            zip(&p, c?, |x, y| x + y)
        }
        M::Radians => one(f64::to_radians),
        M::Degrees => one(f64::to_degrees),
        _ => return None,
    })
}
