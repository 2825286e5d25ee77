//! Building typed IR: the [`Builder`] (hash-consing, constant folding, type inference). What a
//! node's `lower` function sees around it is the catalog's `NodeCtx`: the builder knows no
//! documents and no node kinds.

use crate::LightKind;
use crate::eval;
use crate::format::{PropertyDecl, PropertyType};
use crate::ir::facts::{self, Facts};
use crate::ir::{
    BinaryOp, Expr, FastMap, Handle, Input, Literal, Module, Op, Origin, Raw, Space, TernaryOp,
    UnaryOp,
};
use crate::types::{Elem, Type};

/// Appends expressions to a [`Module`], sharing equal ones (common subexpressions), folding
/// those whose arguments are all constant, and leaving out guards that the values' facts
/// ([`facts`]) show cannot fire.
#[derive(Default)]
pub struct Builder {
    pub module: Module,
    dedup: FastMap<(Op, Type), Handle>,
    /// Per expression, what is known of its value.
    facts: Vec<Facts>,
    /// Per property, what its declaration promises (a `range` is within its bounds).
    property_facts: Vec<Facts>,
    /// The light kind the module is built for.
    light: LightKind,
    /// A normalised vector -> the vector it normalised, for callers whose result does not
    /// depend on their argument's length (they use the unnormalised one).
    normalized_from: FastMap<Handle, Handle>,
    /// Each geometric input's lowered value, built on first use.
    inputs: FastMap<Input, Handle>,
    origin: Option<Origin>,
    /// Internal typing failures (compiler bugs) and non-finite folds, for the current node.
    pub problems: Vec<Problem>,
    /// The implicit float -> half / fixed conversions at ports, in lowering order.
    pub narrowings: Vec<crate::Narrowing>,
    /// The choices of `"method": "auto"` nodes, in lowering order.
    pub auto_methods: Vec<crate::AutoChoice>,
    /// While a subgraph is inlined: its file, where its nodes' later diagnostics (a custom
    /// function's WGSL errors, found by code generation) are located.
    pub file: Option<std::sync::Arc<crate::diag::OtherFile>>,
}

#[derive(Debug, Clone)]
pub enum Problem {
    Internal(String),
    NotFinite(String),
}

impl Builder {
    /// A builder for a document's properties and a scene with `light`.
    pub fn new(light: LightKind, properties: &[PropertyDecl]) -> Builder {
        let property_facts = properties
            .iter()
            .map(|p| match p.ty {
                PropertyType::Range { min, max } => Facts::range(min, max),
                _ => Facts::UNKNOWN,
            })
            .collect();
        Builder {
            light,
            property_facts,
            ..Builder::default()
        }
    }

    /// What is known of `h`'s value.
    pub fn facts(&self, h: Handle) -> Facts {
        self.facts[h.index()]
    }

    /// Every expression's facts, in arena order (the material keeps them for
    /// `"precision": "auto"`).
    pub fn take_facts(&mut self) -> Vec<Facts> {
        std::mem::take(&mut self.facts)
    }

    /// The node that new expressions are attributed to (0 before any).
    pub fn current_node(&self) -> u32 {
        self.origin.map(|o| o.node).unwrap_or(0)
    }

    /// Sets the node that new expressions are attributed to.
    pub fn begin_node(&mut self, node: u32) {
        self.origin = Some(Origin {
            node,
            port: None,
            input: None,
        });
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
        // Commutative ops with their arguments in one order, so that a . b and b . a (the
        // Lambert node's L.N and Phong's N.L) are one expression: by handle, constants last
        // (`max(x, 0.0)` reads as written).
        let key = |h: Handle| (self.module.literal(h).is_some(), h);
        let op = match op {
            Op::Binary(o, a, b) if o.is_commutative() && key(b) < key(a) => Op::Binary(o, b, a),
            op => op,
        };
        if let Some(same) = self.identity(&op, ty) {
            return same;
        }
        if let Some(v) = self.decided(&op) {
            return self.lit(ty, &[if v { 1.0 } else { 0.0 }]);
        }
        let op = self.fold(op, ty);
        let key = (op, ty);
        if let Some(h) = self.dedup.get(&key) {
            return *h;
        }
        let fact = match &key.0 {
            Op::Property(i) => self
                .property_facts
                .get(*i as usize)
                .copied()
                .unwrap_or(Facts::UNKNOWN),
            op => {
                let mut args = Vec::with_capacity(3);
                op.for_each_arg(|a| args.push(self.facts[a.index()]));
                facts::of(op, &args, &arg_types)
            }
        };
        self.facts.push(fact);
        let h = Handle(self.module.exprs.len() as u32);
        let origin = self.origin.unwrap_or(Origin {
            node: 0,
            port: None,
            input: None,
        });
        self.module.exprs.push(Expr {
            op: key.0.clone(),
            ty,
            origin,
        });
        self.dedup.insert(key, h);
        h
    }

    /// A comparison that the operands' facts decide (every component the same way).
    fn decided(&self, op: &Op) -> Option<bool> {
        match *op {
            Op::Binary(c, a, b) if c.is_comparison() => {
                facts::decide(c, self.facts[a.index()], self.facts[b.index()])
            }
            _ => None,
        }
    }

    /// Algebraic identities: x + 0, 0 + x, x - 0, x * 1, 1 * x and x / 1 are x; a max, min or
    /// saturate that the facts show changes nothing is its argument (`max(x, 0)` of x >= 0);
    /// a swizzle of a swizzle is one swizzle.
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
            Op::Binary(BinaryOp::Max, a, b) if self.at_least(a, b) => keep(a),
            Op::Binary(BinaryOp::Max, a, b) if self.at_least(b, a) => keep(b),
            Op::Binary(BinaryOp::Min, a, b) if self.at_least(b, a) => keep(a),
            Op::Binary(BinaryOp::Min, a, b) if self.at_least(a, b) => keep(b),
            Op::Unary(UnaryOp::Saturate, a) if self.facts[a.index()].within(0.0, 1.0) => keep(a),
            // A select whose condition is known picks its branch (so a guard against a constant
            // that cannot occur costs nothing).
            Op::Ternary(TernaryOp::Select, reject, accept, cond) => {
                let v = self.module.literal(cond);
                if reject == accept || v.is_some_and(|v| v.iter().all(|c| *c != 0.0)) {
                    keep(accept)
                } else if v.is_some_and(|v| v.iter().all(|c| *c == 0.0)) {
                    keep(reject)
                } else {
                    None
                }
            }
            _ => None,
        }
    }

    /// `a >= b` wherever the shader runs: exactly for a non-negative `a` against a zero
    /// constant, else with the facts' margin.
    fn at_least(&self, a: Handle, b: Handle) -> bool {
        let (fa, fb) = (self.facts[a.index()], self.facts[b.index()]);
        let zero = self
            .module
            .literal(b)
            .is_some_and(|v| v.iter().all(|c| *c == 0.0));
        (zero && fa.non_negative()) || facts::decide(BinaryOp::Greater, fa, fb) == Some(true)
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
                _ => "a value beyond the range of f32",
            };
            self.problems.push(Problem::NotFinite(what.to_owned()));
            op
        }
    }

    /// Sets the origin of new expressions as it is (a replay of another module keeps names).
    pub fn set_origin(&mut self, origin: Origin) {
        self.origin = Some(origin);
    }

    /// Gives `h` the port name of `origin` where `h` is an unnamed intermediate of that node.
    pub fn name_like(&mut self, h: Handle, origin: Origin) {
        let e = &mut self.module.exprs[h.index()];
        if e.origin.node == origin.node && e.origin.input == origin.input && e.origin.port.is_none()
        {
            e.origin.port = origin.port;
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

    /// A value the IR reads as given (a varying or a scene value).
    pub fn raw(&mut self, raw: Raw) -> Handle {
        self.add(Op::Input(raw), None)
    }

    /// The value of a geometric input, lowered on first use over [`Raw`] values: this is the one
    /// definition of spaces, the view and light directions and the TBN basis that both backends
    /// read. Its expressions are attributed to the input (generated code calls them
    /// `in_normal_world`), within the node that first asked.
    pub fn input(&mut self, input: Input) -> Handle {
        if let Some(h) = self.inputs.get(&input) {
            return *h;
        }
        let outer = self.origin;
        let node = outer.map_or(0, |o| o.node);
        self.origin = Some(Origin {
            node,
            port: None,
            input: Some(input),
        });
        let h = self.lower_input(input);
        let e = &mut self.module.exprs[h.index()];
        if e.origin.input == Some(input) && e.origin.port.is_none() {
            e.origin.port = Some("value");
        }
        self.origin = outer;
        self.inputs.insert(input, h);
        h
    }

    fn lower_input(&mut self, input: Input) -> Handle {
        match input {
            Input::Uv(0) => self.raw(Raw::Uv0),
            Input::Uv(_) => self.raw(Raw::Uv1),
            Input::VertexColor => self.raw(Raw::Color),
            Input::Time => self.raw(Raw::Time),
            Input::LightColor => self.raw(Raw::LightColor),
            Input::Ambient => self.raw(Raw::Ambient),
            Input::CameraPos => self.raw(Raw::CameraPos),
            Input::Position(Space::Object) => self.raw(Raw::ObjPos),
            Input::Position(Space::World) => self.raw(Raw::WorldPos),
            Input::Normal(Space::World) => {
                let r = self.raw(Raw::WorldNormal);
                self.normalize(r)
            }
            Input::Normal(Space::Object) => {
                let r = self.raw(Raw::ObjNormal);
                self.normalize(r)
            }
            Input::Tangent(Space::World) => {
                let r = self.raw(Raw::WorldTangent);
                let r = self.swizzle(r, &[0, 1, 2]);
                self.normalize(r)
            }
            Input::Tangent(Space::Object) => {
                let r = self.raw(Raw::ObjTangent);
                self.normalize(r)
            }
            Input::TangentSign => {
                let r = self.raw(Raw::WorldTangent);
                self.component(r, 3)
            }
            Input::Normal(Space::Tangent) => self.lit(Type::FLOAT3, &[0.0, 0.0, 1.0]),
            Input::Tangent(Space::Tangent) => self.lit(Type::FLOAT3, &[1.0, 0.0, 0.0]),
            Input::ViewDir(Space::World) => {
                let eye = self.raw(Raw::CameraPos);
                let p = self.raw(Raw::WorldPos);
                let d = self.sub(eye, p);
                self.normalize(d)
            }
            Input::ViewDir(Space::Object) => {
                // The transposed normal matrix is the inverse model matrix for directions.
                let v = self.input(Input::ViewDir(Space::World));
                let m = self.raw(Raw::NormalMatrix);
                let d = self.binary(BinaryOp::Mul, m, v);
                self.normalize(d)
            }
            Input::Position(Space::View) => {
                let p = self.raw(Raw::WorldPos);
                self.view_space(p, 1.0)
            }
            Input::Normal(Space::View)
            | Input::Tangent(Space::View)
            | Input::ViewDir(Space::View) => {
                let world = match input {
                    Input::Normal(_) => Input::Normal(Space::World),
                    Input::Tangent(_) => Input::Tangent(Space::World),
                    _ => Input::ViewDir(Space::World),
                };
                let d = self.input(world);
                let d = self.view_space(d, 0.0);
                self.normalize(d)
            }
            Input::Position(Space::Tangent) => {
                let p = self.raw(Raw::WorldPos);
                self.tangent_space(p)
            }
            Input::ViewDir(Space::Tangent) => {
                let v = self.input(Input::ViewDir(Space::World));
                let v = self.tangent_space(v);
                self.normalize(v)
            }
            Input::LightDir => {
                // w == 0: xyz is the direction towards the light; w == 1: the light's position.
                let l = self.raw(Raw::LightPos);
                let xyz = self.swizzle(l, &[0, 1, 2]);
                let p = self.raw(Raw::WorldPos);
                match self.light {
                    // The engine normalised it once, on the CPU (spec section 6).
                    LightKind::Directional => {
                        self.facts[xyz.index()] = Facts::UNIT;
                        xyz
                    }
                    LightKind::Point => {
                        let to_point = self.sub(xyz, p);
                        self.normalize(to_point)
                    }
                    LightKind::Any => {
                        let w = self.component(l, 3);
                        let to_point = self.sub(xyz, p);
                        let zero = self.lit(Type::FLOAT, &[0.0]);
                        let directional = self.binary(BinaryOp::Equal, w, zero);
                        let l = self.select(to_point, xyz, directional);
                        self.normalize(l)
                    }
                }
            }
        }
    }

    /// A world point (`w` 1) or direction (`w` 0) in view space.
    fn view_space(&mut self, v: Handle, w: f64) -> Handle {
        let w = self.lit(Type::FLOAT, &[w]);
        let v4 = self.compose(&[v, w]);
        let view = self.raw(Raw::View);
        let r = self.binary(BinaryOp::Mul, v4, view);
        self.swizzle(r, &[0, 1, 2])
    }

    /// A world vector in the tangent basis: (T.d, B.d, N.d), B = cross(N, T) * handedness.
    fn tangent_space(&mut self, d: Handle) -> Handle {
        let t = self.input(Input::Tangent(Space::World));
        let n = self.input(Input::Normal(Space::World));
        let bt = self.bitangent();
        let parts = [self.dot(t, d), self.dot(bt, d), self.dot(n, d)];
        self.compose(&parts)
    }

    /// The world bitangent B = cross(N, T) * handedness (not renormalised: N and T are unit and
    /// orthogonal on the meshes).
    pub fn bitangent(&mut self) -> Handle {
        let t = self.input(Input::Tangent(Space::World));
        let n = self.input(Input::Normal(Space::World));
        let sign = self.input(Input::TangentSign);
        let c = self.binary(BinaryOp::Cross, n, t);
        self.mul(c, sign)
    }

    /// Element-wise ops, with the guards that make every op total (documented with each op in
    /// `ir`): sqrt of a negative is 0, rsqrt and log2 floor their argument at the smallest
    /// normal number of its type. Both backends then compute the plain op. A guard the
    /// argument's facts make unnecessary is left out (`max(x, 0)` is x for x >= 0).
    pub fn unary(&mut self, op: UnaryOp, a: Handle) -> Handle {
        let floor = match op {
            UnaryOp::Sqrt => Some(0.0),
            UnaryOp::Rsqrt | UnaryOp::Log2 => Some(eval::tiny(self.ty(a).elem())),
            _ => None,
        };
        let a = match floor {
            Some(k) if self.facts(a).lo < k => {
                let k = self.splat_const(a, k);
                self.binary(BinaryOp::Max, a, k)
            }
            _ => a,
        };
        self.add(Op::Unary(op, a), None)
    }

    /// Binary ops, with the guards: [`Builder::pow`], and an integer division by zero gives the
    /// dividend (as WGSL defines it at run time; a constant zero divisor is a WGSL error).
    pub fn binary(&mut self, op: BinaryOp, a: Handle, b: Handle) -> Handle {
        match op {
            BinaryOp::Pow => self.pow(a, b),
            BinaryOp::Divide if self.ty(b).elem() == Some(Elem::Int) => {
                let zero = self.splat_const(b, 0.0);
                let one = self.splat_const(b, 1.0);
                let is_zero = self.add(Op::Binary(BinaryOp::Equal, b, zero), None);
                let b = self.select(b, one, is_zero);
                self.add(Op::Binary(op, a, b), None)
            }
            _ => self.add(Op::Binary(op, a, b), None),
        }
    }

    pub fn ternary(&mut self, op: TernaryOp, a: Handle, b: Handle, c: Handle) -> Handle {
        self.add(Op::Ternary(op, a, b, c), None)
    }

    /// `accept` where `cond` holds, else `reject`.
    pub fn select(&mut self, reject: Handle, accept: Handle, cond: Handle) -> Handle {
        self.ternary(TernaryOp::Select, reject, accept, cond)
    }

    /// Guarded pow: a base <= 0 gives 0 for exponents > 0 and 1 otherwise (WGSL's pow is
    /// undefined there), never NaN. Without a guard where the facts allow: a base > 0, or a
    /// base >= 0 with an exponent > 0 (pow(0, e > 0) = 0 is defined).
    pub fn pow(&mut self, x: Handle, e: Handle) -> Handle {
        let (fx, fe) = (self.facts(x), self.facts(e));
        if fx.positive() || fx.non_negative() && fe.positive() {
            return self.add(Op::Binary(BinaryOp::Pow, x, e), None);
        }
        let zero = self.splat_const(x, 0.0);
        let one = self.splat_const(x, 1.0);
        let positive = self.binary(BinaryOp::Greater, x, zero);
        // A constant base is made positive where the guard discards it, so that folding never
        // computes an undefined pow.
        let base = if self.module.literal(x).is_some() {
            self.select(one, x, positive)
        } else {
            x
        };
        let p = self.add(Op::Binary(BinaryOp::Pow, base, e), None);
        let no_growth = self.binary(BinaryOp::LessEqual, e, zero);
        let at_zero = self.select(zero, one, no_growth);
        self.select(at_zero, p, positive)
    }

    /// Schlick's approximation of x^n: x / (n (1 - x) + x) on its domain, x clamped to [0, 1]
    /// and n to n >= 0 (outside, the denominator has a pole at x = n / (n - 1) where the value
    /// runs to infinity). The denominator is n (1 - x) + x, not n - n x + x: in half at
    /// n = 10^4, n x near n loses the 1 - x it is there for. A zero denominator (x = n = 0)
    /// gives 1, the limit at n = 0 and pow's 0^0.
    pub fn pow_schlick(&mut self, x: Handle, n: Handle) -> Handle {
        let x = self.unary(UnaryOp::Saturate, x);
        let n = self.max0(n);
        let one = self.splat_const(x, 1.0);
        let zero = self.splat_const(x, 0.0);
        let rest = self.sub(one, x);
        let d = self.mul(n, rest);
        let d = self.add2(d, x);
        // On the domain d = n + x (1 - n) lies between n and 1: with n > 0 it cannot be zero.
        if self.facts(n).positive() {
            return self.binary(BinaryOp::Divide, x, d);
        }
        let is_zero = self.binary(BinaryOp::Equal, d, zero);
        // A constant denominator is made nonzero where the guard discards the quotient, so
        // that folding never divides by zero (as for the constant base of [`Builder::pow`]).
        let d = if self.module.literal(d).is_some() {
            self.select(d, one, is_zero)
        } else {
            d
        };
        let q = self.binary(BinaryOp::Divide, x, d);
        self.select(q, one, is_zero)
    }

    /// Hermite smoothstep(edge0, edge1, x); equal edges are a step at edge0 (the width is raised
    /// to the smallest normal number instead of dividing by zero).
    pub fn smoothstep(&mut self, e0: Handle, e1: Handle, x: Handle) -> Handle {
        let width = self.sub(e1, e0);
        let tiny = self.splat_const(e0, eval::tiny(self.ty(e0).elem()));
        let equal = self.binary(BinaryOp::Equal, e1, e0);
        let width = self.select(width, tiny, equal);
        let from = self.sub(x, e0);
        let t = self.binary(BinaryOp::Divide, from, width);
        let t = self.unary(UnaryOp::Saturate, t);
        let two = self.splat_const(t, 2.0);
        let three = self.splat_const(t, 3.0);
        let two_t = self.mul(two, t);
        let k = self.sub(three, two_t);
        let tt = self.mul(t, t);
        self.mul(tt, k)
    }

    pub fn swizzle(&mut self, a: Handle, idx: &[u8]) -> Handle {
        let t = self.module.ty(a);
        if t.is_vector_or_scalar()
            && idx.len() == t.components()
            && idx.iter().enumerate().all(|(i, &c)| i == c as usize)
        {
            return a;
        }
        // A swizzle of a vector swizzle picks from the original.
        if let Op::Swizzle(inner, first) = &self.module.expr(a).op
            && t.is_vector_or_scalar()
        {
            let (inner, picked) = (
                *inner,
                idx.iter().map(|&i| first[i as usize]).collect::<Vec<_>>(),
            );
            return self.swizzle(inner, &picked);
        }
        self.add(Op::Swizzle(a, idx.to_vec()), None)
    }

    /// A vector of `parts` in order; parts that are, in order, the components of one vector
    /// (`compose(v.xy, v.z)`) are that vector, or one swizzle of it.
    pub fn compose(&mut self, parts: &[Handle]) -> Handle {
        if let Some((source, idx)) = self.one_source(parts) {
            return self.swizzle(source, &idx);
        }
        self.add(Op::Compose(parts.to_vec()), None)
    }

    /// The vector that all of `parts` are swizzles of (or are), with the components picked.
    fn one_source(&self, parts: &[Handle]) -> Option<(Handle, Vec<u8>)> {
        let mut source = None;
        let mut idx = Vec::new();
        for &p in parts {
            let (s, picked): (Handle, Vec<u8>) = match &self.module.expr(p).op {
                Op::Swizzle(s, i) => (*s, i.clone()),
                _ if self.ty(p).width().is_some_and(|w| w > 1) => {
                    (p, (0..self.ty(p).components() as u8).collect())
                }
                _ => return None,
            };
            let st = self.ty(s);
            // WGSL swizzles vectors only.
            let vector = st.is_vector_or_scalar() && st.width().is_some_and(|w| w > 1);
            if !vector || st.elem() != self.ty(p).elem() {
                return None;
            }
            if *source.get_or_insert(s) != s {
                return None;
            }
            idx.extend(picked);
        }
        (idx.len() <= 4).then(|| source.map(|s| (s, idx))).flatten()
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

    /// Guarded normalize: v * inverseSqrt(max(v . v, tiny)), tiny the smallest normal f32. The
    /// floor is the whole guard: the zero vector stays zero (0 * rsqrt(tiny)), never NaN, and
    /// a vector shorter than sqrt(tiny) (1e-19) comes out shorter than 1. A half or fixed
    /// vector's length is taken in f32: f16's v . v overflows from |v| = 256, and the inverse
    /// square root of infinity would turn a long vector into zero (and every nonzero half
    /// vector is far above the f32 floor). A vector the facts know to be unit is itself.
    pub fn normalize(&mut self, v: Handle) -> Handle {
        if self.facts(v).unit {
            return v;
        }
        let elem = self.ty(v).elem();
        let narrow = matches!(elem, Some(Elem::Half | Elem::Fixed));
        let w = if narrow {
            self.convert(v, Elem::Float)
        } else {
            v
        };
        let d = self.dot(w, w);
        let r = self.unary(UnaryOp::Rsqrt, d);
        let unit = self.mul(w, r);
        let n = match elem {
            Some(e) if narrow => self.convert(unit, e),
            _ => unit,
        };
        self.facts[n.index()] = Facts::SHORT;
        self.normalized_from.entry(n).or_insert(v);
        n
    }

    /// The vector that `h` normalised, where `h` is a [`Builder::normalize`] result; else `h`.
    /// For a caller whose result does not depend on its argument's length (a direction it
    /// normalises again), so that it normalises once.
    pub fn before_normalize(&self, h: Handle) -> Handle {
        self.normalized_from.get(&h).copied().unwrap_or(h)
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
