//! Building typed IR: the [`Builder`] (hash-consing, constant folding, type inference). What a
//! node's `lower` function sees around it is the catalog's `NodeCtx`: the builder knows no
//! documents and no node kinds.

use crate::eval;
use crate::ir::{BinaryOp, Expr, Handle, Input, Literal, Module, Op, Origin, TernaryOp, UnaryOp};
use crate::types::{Elem, Type};
use std::collections::HashMap;

/// Appends expressions to a [`Module`], sharing equal ones (common subexpressions) and folding
/// those whose arguments are all constant.
#[derive(Default)]
pub struct Builder {
    pub module: Module,
    dedup: HashMap<(Op, Type), Handle>,
    origin: Option<Origin>,
    /// Internal typing failures (compiler bugs) and non-finite folds, for the current node.
    pub problems: Vec<Problem>,
    /// The implicit float -> half / fixed conversions at ports, in lowering order.
    pub narrowings: Vec<crate::Narrowing>,
    /// The choices of `"method": "auto"` nodes, in lowering order.
    pub auto_methods: Vec<crate::AutoChoice>,
}

#[derive(Debug, Clone)]
pub enum Problem {
    Internal(String),
    NotFinite(String),
}

impl Builder {
    /// The node that new expressions are attributed to (0 before any).
    pub fn current_node(&self) -> u32 {
        self.origin.map(|o| o.node).unwrap_or(0)
    }

    /// Sets the node that new expressions are attributed to.
    pub fn begin_node(&mut self, node: u32) {
        self.origin = Some(Origin { node, port: None });
    }

    pub fn add(&mut self, op: Op, hint: Option<Type>) -> Handle {
        let mut arg_types = Vec::with_capacity(3);
        op.for_each_arg(|a| arg_types.push(self.module.ty(a)));
        let ty = match crate::ir::infer(&op, &arg_types, hint) {
            Ok(t) => t,
            Err(e) => {
                self.problems.push(Problem::Internal(e));
                // Keep going with a placeholder of a plausible type so later nodes still check.
                let ty = hint.unwrap_or(Type::FLOAT);
                return self.add(
                    Op::Literal(Literal(vec![0.0; ty.components().max(1)])),
                    Some(ty),
                );
            }
        };
        if let Some(same) = self.identity(&op, ty) {
            return same;
        }
        let op = self.fold(op, ty);
        let key = (op, ty);
        if let Some(h) = self.dedup.get(&key) {
            return *h;
        }
        let h = Handle(self.module.exprs.len() as u32);
        let origin = self.origin.unwrap_or(Origin {
            node: 0,
            port: None,
        });
        self.module.exprs.push(Expr {
            op: key.0.clone(),
            ty,
            origin,
        });
        self.dedup.insert(key, h);
        h
    }

    /// Algebraic identities: x + 0, 0 + x, x - 0, x * 1, 1 * x and x / 1 are x.
    fn identity(&self, op: &Op, ty: Type) -> Option<Handle> {
        let is = |h: Handle, k: f64| {
            self.module
                .literal(h)
                .is_some_and(|v| v.iter().all(|c| *c == k))
        };
        let keep = |h: Handle| (self.module.ty(h) == ty).then_some(h);
        match *op {
            Op::Binary(BinaryOp::Add, a, b) if is(b, 0.0) => keep(a),
            Op::Binary(BinaryOp::Add, a, b) if is(a, 0.0) => keep(b),
            Op::Binary(BinaryOp::Subtract, a, b) if is(b, 0.0) => keep(a),
            Op::Binary(BinaryOp::Multiply, a, b) if is(b, 1.0) => keep(a),
            Op::Binary(BinaryOp::Multiply, a, b) if is(a, 1.0) => keep(b),
            Op::Binary(BinaryOp::Divide, a, b) if is(b, 1.0) => keep(a),
            _ => None,
        }
    }

    fn fold(&mut self, op: Op, ty: Type) -> Op {
        if !op.is_foldable() {
            return op;
        }
        let mut args = Vec::with_capacity(3);
        let mut types = Vec::with_capacity(3);
        let mut all_const = true;
        op.for_each_arg(|a| match self.module.literal(a) {
            Some(v) => {
                args.push(eval::Value::from_slice(v));
                types.push(self.module.ty(a));
            }
            None => all_const = false,
        });
        if !all_const {
            return op;
        }
        let v = eval::apply(&op, ty, &args, &types);
        let v = v.as_slice().to_vec();
        // The constant must fit the type it is emitted as (f32 at least; half is checked
        // where f16 is emitted).
        let int = ty.elem() == Some(Elem::Int);
        let fits = |c: &f64| {
            c.is_finite()
                && if int {
                    (i32::MIN as f64..=i32::MAX as f64).contains(c)
                } else {
                    c.abs() <= f32::MAX as f64
                }
        };
        if v.iter().all(fits) {
            Op::Literal(Literal(v))
        } else {
            let what = match op {
                Op::Binary(BinaryOp::Divide, ..) => "a division by zero",
                Op::Binary(BinaryOp::Pow, ..) | Op::Unary(UnaryOp::Exp2, _) => {
                    "a power that overflows"
                }
                _ if int => "an integer beyond the range of i32",
                _ if int => "an integer beyond the range of i32",
                _ => "a value beyond the range of f32",
            };
            self.problems.push(Problem::NotFinite(what.to_owned()));
            op
        }
    }

    /// Marks `h` as the named output of the current node (for generated names).
    pub fn name_output(&mut self, h: Handle, port: &'static str) {
        let e = &mut self.module.exprs[h.index()];
        if let Some(o) = self.origin
            && e.origin.node == o.node
            && e.origin.port.is_none()
        {
            e.origin.port = Some(port);
        }
    }

    pub fn lit(&mut self, ty: Type, values: &[f64]) -> Handle {
        let n = ty.components();
        let v = if values.len() == 1 {
            vec![values[0]; n]
        } else {
            values.to_vec()
        };
        self.add(Op::Literal(Literal(v)), Some(ty))
    }

    pub fn input(&mut self, input: Input) -> Handle {
        self.add(Op::Input(input), None)
    }

    pub fn unary(&mut self, op: UnaryOp, a: Handle) -> Handle {
        self.add(Op::Unary(op, a), None)
    }

    pub fn binary(&mut self, op: BinaryOp, a: Handle, b: Handle) -> Handle {
        self.add(Op::Binary(op, a, b), None)
    }

    pub fn ternary(&mut self, op: TernaryOp, a: Handle, b: Handle, c: Handle) -> Handle {
        self.add(Op::Ternary(op, a, b, c), None)
    }

    pub fn swizzle(&mut self, a: Handle, idx: &[u8]) -> Handle {
        let t = self.module.ty(a);
        if t.is_vector_or_scalar()
            && idx.len() == t.components()
            && idx.iter().enumerate().all(|(i, &c)| i == c as usize)
        {
            return a;
        }
        self.add(Op::Swizzle(a, idx.to_vec()), None)
    }

    pub fn compose(&mut self, parts: &[Handle]) -> Handle {
        self.add(Op::Compose(parts.to_vec()), None)
    }

    pub fn ty(&self, h: Handle) -> Type {
        self.module.ty(h)
    }

    /// Changes the element kind, keeping the shape.
    pub fn convert(&mut self, a: Handle, elem: Elem) -> Handle {
        let t = self.ty(a);
        if t.elem() == Some(elem) {
            return a;
        }
        self.add(Op::Convert(a), Some(t.with_elem(elem)))
    }

    /// The one place where implicit conversions happen (spec section 2): precision, int -> float,
    /// scalar broadcast and truncation. The caller has already classified and reported them.
    pub fn coerce(&mut self, a: Handle, to: Type) -> Handle {
        let from = self.ty(a);
        if from == to {
            return a;
        }
        let Some(elem) = to.elem() else { return a };
        let a = self.convert(a, elem);
        match (from, to) {
            (Type::Vector { width: fw, .. }, Type::Vector { width: tw, .. }) if fw != tw => {
                if fw == 1 {
                    self.add(Op::Splat(a), Some(to))
                } else {
                    let idx: Vec<u8> = (0..tw).collect();
                    self.swizzle(a, &idx)
                }
            }
            _ => a,
        }
    }

    /// `x` as a constant of `h`'s type.
    pub fn splat_const(&mut self, like: Handle, x: f64) -> Handle {
        let t = self.ty(like);
        self.lit(t, &[x])
    }

    pub fn component(&mut self, a: Handle, i: u8) -> Handle {
        self.swizzle(a, &[i])
    }

    /// Guarded normalize (the zero vector stays zero).
    pub fn normalize(&mut self, a: Handle) -> Handle {
        self.unary(UnaryOp::Normalize, a)
    }

    pub fn dot(&mut self, a: Handle, b: Handle) -> Handle {
        self.binary(BinaryOp::Dot, a, b)
    }

    pub fn add2(&mut self, a: Handle, b: Handle) -> Handle {
        self.binary(BinaryOp::Add, a, b)
    }

    pub fn sub(&mut self, a: Handle, b: Handle) -> Handle {
        self.binary(BinaryOp::Subtract, a, b)
    }

    /// Component-wise product; a scalar operand is broadcast first.
    pub fn mul(&mut self, a: Handle, b: Handle) -> Handle {
        let (ta, tb) = (self.ty(a), self.ty(b));
        let elem = ta
            .elem()
            .unwrap_or(Elem::Float)
            .widest(tb.elem().unwrap_or(Elem::Float));
        let width = ta.width().unwrap_or(1).max(tb.width().unwrap_or(1));
        let target = Type::vector(elem, width);
        let a = self.coerce(a, target);
        let b = self.coerce(b, target);
        self.binary(BinaryOp::Multiply, a, b)
    }

    /// `a` evaluated per vertex and interpolated ([`Op::Interpolated`]); `term` names it in the
    /// interface. A constant stays a constant (it interpolates to itself).
    pub fn interpolated(&mut self, a: Handle, term: &'static str) -> Handle {
        self.add(Op::Interpolated { value: a, term }, None)
    }

    pub fn max0(&mut self, a: Handle) -> Handle {
        let zero = self.splat_const(a, 0.0);
        self.binary(BinaryOp::Max, a, zero)
    }
}
