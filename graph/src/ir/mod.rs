//! The typed expression IR that every node kind lowers to.
//!
//! A material becomes a DAG of pure expressions in an arena (`Vec<Expr>`, indexed by [`Handle`]);
//! an expression's arguments always come before it, so the arena is in topological order and no
//! pass needs recursion. The op set is small and closed: WGSL emission and the reference
//! evaluator each match over it once, and never over node kinds.
//!
//! Types follow Cg: a `floatRxC` matrix is R rows by C columns, stored row-major; scalars are
//! one-component vectors.
//!
//! Beside it: [`lower`] builds it (hash-consing, constant folding), [`eval`] evaluates it in f64.

pub mod eval;
pub mod lower;

use crate::types::{Elem, Type};

#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Handle(pub u32);

/// The most vertex-evaluated terms ([`Op::Interpolated`]) a material may have: each takes one
/// varying location, the interface guarantees 15 (wgpu's downlevel
/// `max_inter_stage_shader_variables`; 16 by default), and the raw per-vertex data can take 9
/// (positions, normals and tangents in two spaces, two UV sets, the colour).
pub const MAX_VERTEX_TERMS: usize = 6;

impl Handle {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// Coordinate space of a geometry input (spec section 5).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum Space {
    Object,
    World,
    View,
    Tangent,
}

impl Space {
    pub const NAMES: &'static [&'static str] = &["object", "world", "view", "tangent"];

    pub fn parse(s: &str) -> Option<Space> {
        Some(match s {
            "object" => Space::Object,
            "world" => Space::World,
            "view" => Space::View,
            "tangent" => Space::Tangent,
            _ => return None,
        })
    }
}

/// Values supplied by the mesh, the interpolators or the scene.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum Input {
    /// UV set 0 or 1 (float2).
    Uv(u8),
    /// float3.
    Position(Space),
    /// Unit float3.
    Normal(Space),
    /// Unit float3 (the tangent's direction; handedness is `TangentSign`).
    Tangent(Space),
    /// Tangent handedness, +1 or -1 (float).
    TangentSign,
    /// Unit float3 from the surface towards the camera.
    ViewDir(Space),
    /// float4.
    VertexColor,
    /// Seconds (float).
    Time,
    /// Unit float3 in world space towards the light.
    LightDir,
    /// I_in (float3).
    LightColor,
    /// I_a (float3).
    Ambient,
    /// World-space camera position (float3).
    CameraPos,
}

impl Input {
    pub fn ty(self) -> Type {
        match self {
            Input::Uv(_) => Type::FLOAT2,
            Input::VertexColor => Type::FLOAT4,
            Input::Time | Input::TangentSign => Type::FLOAT,
            _ => Type::FLOAT3,
        }
    }
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum UnaryOp {
    Negate,
    Abs,
    Floor,
    Fract,
    /// Guarded: sqrt(max(x, 0)).
    Sqrt,
    /// Guarded: inverseSqrt(max(x, smallest normal of the type)).
    Rsqrt,
    Sin,
    Cos,
    Exp2,
    /// Guarded: log2(max(x, smallest normal of the type)).
    Log2,
    Saturate,
    /// Guarded: the zero vector stays zero instead of becoming NaN.
    Normalize,
    /// Vector -> scalar.
    Length,
    /// Derivatives: fragment stage only.
    Dpdx,
    Dpdy,
    Fwidth,
    /// Matrix transpose.
    Transpose,
}

impl UnaryOp {
    pub fn needs_derivatives(self) -> bool {
        matches!(self, UnaryOp::Dpdx | UnaryOp::Dpdy | UnaryOp::Fwidth)
    }
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum BinaryOp {
    Add,
    Subtract,
    /// Component-wise.
    Multiply,
    Divide,
    Min,
    Max,
    /// Guarded pow: a base <= 0 gives 0 for exponents > 0 and 1 otherwise (never NaN).
    Pow,
    /// Schlick's approximation of x^n for x in [0, 1]: x / (n (1 - x) + x), with x clamped to
    /// [0, 1] and n to n >= 0; 1 where the denominator is 0.
    PowSchlick,
    /// step(edge, x): 1 where x >= edge.
    Step,
    /// -> scalar.
    Dot,
    /// 3-vectors.
    Cross,
    /// -> scalar.
    Distance,
    /// reflect(i, n) = i - 2 dot(n, i) n.
    Reflect,
    /// Cg `mul`: matrix x vector, vector x matrix, matrix x matrix.
    Mul,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum TernaryOp {
    Clamp,
    /// lerp(a, b, t) = a + (b - a) t.
    Lerp,
    /// smoothstep(edge0, edge1, x).
    Smoothstep,
}

/// A constant: its components in row-major order, as f64.
#[derive(Clone, Debug, PartialEq)]
pub struct Literal(pub Vec<f64>);

impl Eq for Literal {}

impl std::hash::Hash for Literal {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        for c in &self.0 {
            // Normalise -0.0 so that equal constants share one expression.
            (if *c == 0.0 { 0.0f64 } else { *c }).to_bits().hash(state);
        }
    }
}

#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Op {
    Literal(Literal),
    Input(Input),
    /// Index into the material's property list.
    Property(u32),
    /// Element kind change (precision, int -> float) of the same shape; the target is `Expr::ty`.
    Convert(Handle),
    /// Scalar broadcast to the width of `Expr::ty`.
    Splat(Handle),
    /// Picks components by index: vector components, or row-major matrix elements.
    Swizzle(Handle, Vec<u8>),
    /// Builds a vector from scalars and vectors, in order.
    Compose(Vec<Handle>),
    Unary(UnaryOp, Handle),
    Binary(BinaryOp, Handle, Handle),
    Ternary(TernaryOp, Handle, Handle, Handle),
    /// Samples a texture property at `coord` (float2, or a float3 direction for cubes);
    /// `lod` None means implicit derivatives in the fragment stage and level 0 in the vertex stage.
    Sample {
        texture: u32,
        coord: Handle,
        lod: Option<Handle>,
    },
    /// A term evaluated per vertex and interpolated (`"evaluate": "vertex"`): `value` is computed
    /// in the vertex stage, at the triangle's vertices, and the fragment stage reads it
    /// interpolated perspective-correctly (a varying named `vt_{node}_{term}`). At one point it
    /// equals `value`: the evaluator's identity, which is what a probe means by it. Only float
    /// scalars and vectors interpolate.
    Interpolated {
        value: Handle,
        term: &'static str,
    },
}

impl Op {
    /// Arguments in order.
    pub fn args(&self) -> Vec<Handle> {
        match self {
            Op::Literal(_) | Op::Input(_) | Op::Property(_) => vec![],
            Op::Convert(a) | Op::Splat(a) | Op::Swizzle(a, _) | Op::Unary(_, a) => vec![*a],
            Op::Interpolated { value, .. } => vec![*value],
            Op::Compose(args) => args.clone(),
            Op::Binary(_, a, b) => vec![*a, *b],
            Op::Ternary(_, a, b, c) => vec![*a, *b, *c],
            Op::Sample { coord, lod, .. } => std::iter::once(*coord).chain(*lod).collect(),
        }
    }

    /// Calls `f` on each argument without allocating (the hot path of every pass).
    pub fn for_each_arg(&self, mut f: impl FnMut(Handle)) {
        match self {
            Op::Literal(_) | Op::Input(_) | Op::Property(_) => {}
            Op::Convert(a) | Op::Splat(a) | Op::Swizzle(a, _) | Op::Unary(_, a) => f(*a),
            Op::Interpolated { value, .. } => f(*value),
            Op::Compose(args) => args.iter().copied().for_each(f),
            Op::Binary(_, a, b) => {
                f(*a);
                f(*b)
            }
            Op::Ternary(_, a, b, c) => {
                f(*a);
                f(*b);
                f(*c)
            }
            Op::Sample { coord, lod, .. } => {
                f(*coord);
                if let Some(l) = lod {
                    f(*l)
                }
            }
        }
    }

    /// Whether a value of this op can be computed at compile time from constant arguments.
    pub fn is_foldable(&self) -> bool {
        match self {
            Op::Literal(_) | Op::Input(_) | Op::Property(_) | Op::Sample { .. } => false,
            Op::Unary(op, _) => !op.needs_derivatives(),
            _ => true,
        }
    }
}

/// Where an expression came from: the node (index into [`Module::nodes`]) and its output port.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct Origin {
    pub node: u32,
    /// `Some(port)` when the expression is that node's output, `None` for an intermediate value.
    pub port: Option<&'static str>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    pub op: Op,
    pub ty: Type,
    pub origin: Origin,
}

/// The arena of expressions plus the node ids they trace back to.
#[derive(Clone, Debug, Default)]
pub struct Module {
    pub exprs: Vec<Expr>,
    /// Node ids, by the index used in [`Origin::node`].
    pub nodes: Vec<String>,
}

impl Module {
    pub fn expr(&self, h: Handle) -> &Expr {
        &self.exprs[h.index()]
    }

    pub fn ty(&self, h: Handle) -> Type {
        self.exprs[h.index()].ty
    }

    pub fn literal(&self, h: Handle) -> Option<&[f64]> {
        match &self.exprs[h.index()].op {
            Op::Literal(Literal(v)) => Some(v),
            _ => None,
        }
    }

    pub fn node_id(&self, origin: Origin) -> &str {
        &self.nodes[origin.node as usize]
    }

    /// Marks every expression reachable from `roots` (one reverse sweep, no recursion).
    pub fn reachable(&self, roots: impl IntoIterator<Item = Handle>) -> Vec<bool> {
        let mut live = vec![false; self.exprs.len()];
        for r in roots {
            live[r.index()] = true;
        }
        for i in (0..self.exprs.len()).rev() {
            if live[i] {
                self.exprs[i].op.for_each_arg(|a| live[a.index()] = true);
            }
        }
        live
    }

    /// [`Module::reachable`] for the fragment stage: the sweep stops at each
    /// [`Op::Interpolated`], whose value the vertex stage computes (the term itself is marked,
    /// its arguments only when something else in the fragment stage reads them).
    pub fn reachable_per_fragment(&self, roots: impl IntoIterator<Item = Handle>) -> Vec<bool> {
        let mut live = vec![false; self.exprs.len()];
        for r in roots {
            live[r.index()] = true;
        }
        for i in (0..self.exprs.len()).rev() {
            if live[i] && !matches!(self.exprs[i].op, Op::Interpolated { .. }) {
                self.exprs[i].op.for_each_arg(|a| live[a.index()] = true);
            }
        }
        live
    }

    /// The vertex-evaluated terms among `live` expressions, in arena order.
    pub fn vertex_terms(&self, live: &[bool]) -> Vec<Handle> {
        (0..self.exprs.len())
            .filter(|&i| live[i] && matches!(self.exprs[i].op, Op::Interpolated { .. }))
            .map(|i| Handle(i as u32))
            .collect()
    }

    /// Every vertex-evaluated term becomes its per-fragment value (an identity conversion), for
    /// code that evaluates one point, where the two agree (the GPU probes).
    pub fn evaluate_terms_per_fragment(&mut self) {
        for e in &mut self.exprs {
            if let Op::Interpolated { value, .. } = e.op {
                e.op = Op::Convert(value);
            }
        }
    }
}

/// The result type of an op over argument types, or why the combination is ill-typed.
///
/// Node lowering inserts every conversion explicitly, so a failure here is a compiler bug, not a
/// user error; the builder reports it as an internal error naming the node.
pub fn infer(op: &Op, args: &[Type], hint: Option<Type>) -> Result<Type, String> {
    let same = |a: Type, b: Type| {
        if a == b {
            Ok(a)
        } else {
            Err(format!("operands differ: {a} and {b}"))
        }
    };
    let float_vec = |t: Type| -> Result<Type, String> {
        match t {
            Type::Vector { elem, .. } if elem.is_float() => Ok(t),
            _ => Err(format!("expected a float scalar or vector, found {t}")),
        }
    };
    let numeric = |t: Type| -> Result<Type, String> {
        if t.is_numeric_vector() {
            Ok(t)
        } else {
            Err(format!("expected a numeric vector, found {t}"))
        }
    };
    match op {
        Op::Literal(Literal(v)) => {
            let ty = hint.ok_or("literal without type")?;
            if ty.components() != v.len() {
                return Err(format!("literal has {} components for {ty}", v.len()));
            }
            Ok(ty)
        }
        Op::Input(input) => Ok(input.ty()),
        Op::Property(_) => hint.ok_or_else(|| "property without type".into()),
        Op::Convert(_) => {
            let to = hint.ok_or("convert without target")?;
            let from = args[0];
            if from.with_elem(to.elem().unwrap_or(Elem::Float)) == to {
                Ok(to)
            } else {
                Err(format!("cannot convert {from} to {to}"))
            }
        }
        Op::Splat(_) => {
            let to = hint.ok_or("splat without target")?;
            if args[0].is_scalar() && to.is_vector_or_scalar() && to.elem() == args[0].elem() {
                Ok(to)
            } else {
                Err(format!("cannot splat {} to {to}", args[0]))
            }
        }
        Op::Swizzle(_, idx) => {
            let n = args[0].components();
            if idx.is_empty() || idx.len() > 4 || idx.iter().any(|&i| i as usize >= n) {
                return Err(format!("bad swizzle of {}", args[0]));
            }
            Ok(Type::vector(
                args[0].elem().ok_or("swizzle of a resource")?,
                idx.len() as u8,
            ))
        }
        Op::Compose(_) => {
            let elem = args.first().and_then(|t| t.elem()).ok_or("empty compose")?;
            let mut width = 0;
            for t in args {
                if !t.is_vector_or_scalar() || t.elem() != Some(elem) {
                    return Err(format!("compose of mixed types ({t})"));
                }
                width += t.components();
            }
            if !(2..=4).contains(&width) {
                return Err(format!("compose of {width} components"));
            }
            Ok(Type::vector(elem, width as u8))
        }
        Op::Unary(u, _) => {
            let t = args[0];
            match u {
                UnaryOp::Negate | UnaryOp::Abs => numeric(t),
                UnaryOp::Length => float_vec(t).map(|t| t.with_width(1)),
                UnaryOp::Transpose => match t {
                    Type::Matrix { elem, rows, cols } => Ok(Type::Matrix {
                        elem,
                        rows: cols,
                        cols: rows,
                    }),
                    _ => Err(format!("transpose of {t}")),
                },
                _ => float_vec(t),
            }
        }
        Op::Binary(b, _, _) => {
            let (x, y) = (args[0], args[1]);
            match b {
                BinaryOp::Add
                | BinaryOp::Subtract
                | BinaryOp::Multiply
                | BinaryOp::Divide
                | BinaryOp::Min
                | BinaryOp::Max => {
                    numeric(x)?;
                    same(x, y)
                }
                BinaryOp::Dot | BinaryOp::Distance => {
                    float_vec(x)?;
                    same(x, y).map(|t| t.with_width(1))
                }
                BinaryOp::Cross => {
                    if x.width() != Some(3) {
                        return Err(format!("cross of {x}"));
                    }
                    float_vec(x)?;
                    same(x, y)
                }
                BinaryOp::Pow | BinaryOp::PowSchlick | BinaryOp::Step | BinaryOp::Reflect => {
                    float_vec(x)?;
                    same(x, y)
                }
                BinaryOp::Mul => match (x, y) {
                    (Type::Matrix { elem, rows, cols }, Type::Vector { elem: e2, width })
                        if elem == e2 && width == cols =>
                    {
                        Ok(Type::vector(elem, rows))
                    }
                    (
                        Type::Vector { elem, width },
                        Type::Matrix {
                            elem: e2,
                            rows,
                            cols,
                        },
                    ) if elem == e2 && width == rows => Ok(Type::vector(elem, cols)),
                    (
                        Type::Matrix {
                            elem,
                            rows,
                            cols: k,
                        },
                        Type::Matrix {
                            elem: e2,
                            rows: k2,
                            cols,
                        },
                    ) if elem == e2 && k == k2 => Ok(Type::Matrix { elem, rows, cols }),
                    _ => Err(format!("mul of {x} and {y}")),
                },
            }
        }
        Op::Ternary(_, _, _, _) => {
            float_vec(args[0]).or_else(|_| numeric(args[0]))?;
            same(args[0], args[1])?;
            same(args[0], args[2])
        }
        Op::Sample { .. } => Ok(Type::FLOAT4),
        Op::Interpolated { .. } => match args[0] {
            t @ Type::Vector { elem, .. } if elem.is_float() => Ok(t),
            t => Err(format!(
                "only float scalars and vectors interpolate, not {t}"
            )),
        },
    }
}
