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

pub mod custom;
pub mod eval;
pub mod factor;
pub mod facts;
pub mod lower;
pub mod precision;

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

/// The geometric inputs that nodes ask for (spec section 5). They are not IR ops: the builder
/// lowers each into IR over [`Raw`] values ([`lower::Builder::input`]), so spaces, the view and
/// light directions and the TBN basis are defined once, there.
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
            Input::Position(_)
            | Input::Normal(_)
            | Input::Tangent(_)
            | Input::ViewDir(_)
            | Input::LightDir
            | Input::LightColor
            | Input::Ambient
            | Input::CameraPos => Type::FLOAT3,
        }
    }

    /// A name for generated code (`normal_world`, `light_dir`).
    pub fn name(self) -> String {
        let space = |s: Space| Space::NAMES[s as usize];
        match self {
            Input::Uv(s) => format!("uv{s}"),
            Input::Position(s) => format!("position_{}", space(s)),
            Input::Normal(s) => format!("normal_{}", space(s)),
            Input::Tangent(s) => format!("tangent_{}", space(s)),
            Input::ViewDir(s) => format!("view_dir_{}", space(s)),
            Input::TangentSign => "tangent_sign".into(),
            Input::VertexColor => "vertex_color".into(),
            Input::Time => "time".into(),
            Input::LightDir => "light_dir".into(),
            Input::LightColor => "light_color".into(),
            Input::Ambient => "ambient".into(),
            Input::CameraPos => "camera_pos".into(),
        }
    }
}

/// What the IR reads as given: the per-vertex data the varyings carry and the scene values. Both
/// backends supply exactly these (the WGSL writer as varyings and uniform members, the reference
/// from its rasteriser and scene); everything a node derives from them is IR.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Raw {
    /// float3.
    WorldPos,
    /// float3, as interpolated (not unit).
    WorldNormal,
    /// float4: xyz the world tangent as interpolated, w the handedness.
    WorldTangent,
    /// float3.
    ObjPos,
    /// float3, as interpolated.
    ObjNormal,
    /// float3, as interpolated.
    ObjTangent,
    /// float2.
    Uv0,
    /// float2.
    Uv1,
    /// float4.
    Color,
    /// Seconds (float).
    Time,
    /// float4: w = 0, xyz the direction towards a directional light; w = 1, a point light's
    /// position.
    LightPos,
    /// float3.
    LightColor,
    /// float3.
    Ambient,
    /// float3.
    CameraPos,
    /// float4x4, the world-to-view transform as a Cg matrix that row vectors multiply:
    /// `mul(float4(p, 1), View)` is the view-space point (so its row-major elements are the
    /// view matrix's columns).
    View,
    /// float3x3: `mul(NormalMatrix, d)` takes a world direction to object space (the transposed
    /// normal matrix, which is the inverse model matrix for directions; its row-major elements are
    /// the normal matrix's columns).
    NormalMatrix,
}

impl Raw {
    /// The per-vertex values, in varying order (`Varyings` locations follow this order among
    /// those a material reads).
    pub const VARYINGS: [Raw; 9] = [
        Raw::WorldPos,
        Raw::WorldNormal,
        Raw::WorldTangent,
        Raw::ObjPos,
        Raw::ObjNormal,
        Raw::ObjTangent,
        Raw::Uv0,
        Raw::Uv1,
        Raw::Color,
    ];

    pub fn ty(self) -> Type {
        match self {
            Raw::Uv0 | Raw::Uv1 => Type::FLOAT2,
            Raw::WorldTangent | Raw::Color | Raw::LightPos => Type::FLOAT4,
            Raw::Time => Type::FLOAT,
            Raw::View => Type::Matrix {
                elem: Elem::Float,
                rows: 4,
                cols: 4,
            },
            Raw::NormalMatrix => Type::Matrix {
                elem: Elem::Float,
                rows: 3,
                cols: 3,
            },
            Raw::WorldPos
            | Raw::WorldNormal
            | Raw::ObjPos
            | Raw::ObjNormal
            | Raw::ObjTangent
            | Raw::LightColor
            | Raw::Ambient
            | Raw::CameraPos => Type::FLOAT3,
        }
    }

    /// Whether this is per-vertex data (a varying in the fragment stage).
    pub fn is_varying(self) -> bool {
        Raw::VARYINGS.contains(&self)
    }

    /// The varying's name in generated code and the renderers' interface (`world_pos`).
    pub fn name(self) -> &'static str {
        match self {
            Raw::WorldPos => "world_pos",
            Raw::WorldNormal => "world_normal",
            Raw::WorldTangent => "world_tangent",
            Raw::ObjPos => "obj_pos",
            Raw::ObjNormal => "obj_normal",
            Raw::ObjTangent => "obj_tangent",
            Raw::Uv0 => "uv0",
            Raw::Uv1 => "uv1",
            Raw::Color => "color",
            Raw::Time => "time",
            Raw::LightPos => "light_pos",
            Raw::LightColor => "light_color",
            Raw::Ambient => "ambient",
            Raw::CameraPos => "camera_pos",
            Raw::View => "view",
            Raw::NormalMatrix => "normal_matrix",
        }
    }
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum UnaryOp {
    Negate,
    Abs,
    Floor,
    Fract,
    /// To the nearest integer, halfway cases to even (WGSL's `round`).
    Round,
    /// Defined for x >= 0 (the builder guards it: sqrt(max(x, 0))).
    Sqrt,
    /// Defined for x > 0 (the builder floors x at the smallest normal number of its type).
    Rsqrt,
    Sin,
    Cos,
    Exp2,
    /// Defined for x > 0 (the builder floors x at the smallest normal number of its type).
    Log2,
    Saturate,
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
    /// Defined for a nonzero divisor (the builder guards integer division; a float division by
    /// zero is the document's, reported when folded).
    Divide,
    Min,
    Max,
    /// x^e, defined for x > 0 (the builder guards it: see [`lower::Builder::pow`]).
    Pow,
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
    /// Comparisons, component-wise: -> bool of the operands' width.
    Less,
    LessEqual,
    Greater,
    Equal,
}

impl BinaryOp {
    /// a op b = b op a (for the component-wise ops on operands of one type, which the builder
    /// makes them).
    pub fn is_commutative(self) -> bool {
        matches!(
            self,
            BinaryOp::Add
                | BinaryOp::Multiply
                | BinaryOp::Min
                | BinaryOp::Max
                | BinaryOp::Dot
                | BinaryOp::Equal
        )
    }

    pub fn is_comparison(self) -> bool {
        matches!(
            self,
            BinaryOp::Less | BinaryOp::LessEqual | BinaryOp::Greater | BinaryOp::Equal
        )
    }
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum TernaryOp {
    Clamp,
    /// lerp(a, b, t) = a + (b - a) t.
    Lerp,
    /// WGSL's select(reject, accept, cond): `accept` where the bool `cond` is true, component
    /// by component (a scalar `cond` picks the whole value).
    Select,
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
    Input(Raw),
    /// Index into the material's property list.
    Property(u32),
    /// Element kind change (precision, int -> float) of the same shape; the target is `Expr::ty`.
    Convert(Handle),
    /// Scalar broadcast to the width of `Expr::ty`.
    Splat(Handle),
    /// Picks components by index: vector components, or row-major matrix elements.
    Swizzle(Handle, Vec<u8>),
    /// Builds a vector from scalars and vectors, in order, or a matrix from its rows (the
    /// strict mode's fixed matrices).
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
    /// A call of a `custom_wgsl` node's function (spec section 10) with its converted inputs;
    /// the result is the function's one output.
    Custom(custom::FnRef, Vec<Handle>),
}

impl Op {
    /// Arguments in order.
    pub fn args(&self) -> Vec<Handle> {
        match self {
            Op::Literal(_) | Op::Input(_) | Op::Property(_) => vec![],
            Op::Convert(a) | Op::Splat(a) | Op::Swizzle(a, _) | Op::Unary(_, a) => vec![*a],
            Op::Interpolated { value, .. } => vec![*value],
            Op::Compose(args) | Op::Custom(_, args) => args.clone(),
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
            Op::Compose(args) | Op::Custom(_, args) => args.iter().copied().for_each(f),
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

    /// Replaces each argument by `f` of it.
    pub fn map_args(&mut self, mut f: impl FnMut(Handle) -> Handle) {
        match self {
            Op::Literal(_) | Op::Input(_) | Op::Property(_) => {}
            Op::Convert(a) | Op::Splat(a) | Op::Swizzle(a, _) | Op::Unary(_, a) => *a = f(*a),
            Op::Interpolated { value, .. } => *value = f(*value),
            Op::Compose(args) | Op::Custom(_, args) => args.iter_mut().for_each(|a| *a = f(*a)),
            Op::Binary(_, a, b) => {
                *a = f(*a);
                *b = f(*b)
            }
            Op::Ternary(_, a, b, c) => {
                *a = f(*a);
                *b = f(*b);
                *c = f(*c)
            }
            Op::Sample { coord, lod, .. } => {
                *coord = f(*coord);
                if let Some(l) = lod {
                    *l = f(*l)
                }
            }
        }
    }

    /// Whether a value of this op can be computed at compile time from constant arguments.
    pub fn is_foldable(&self) -> bool {
        match self {
            // A custom function is the backend's to compile: the checker cannot run it.
            Op::Literal(_)
            | Op::Input(_)
            | Op::Property(_)
            | Op::Sample { .. }
            | Op::Custom(..) => false,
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
    /// Set when the expression is part of a geometric input's lowering (first asked for by
    /// `node`): generated code names it after the input (`in_normal_world`). `port` is then
    /// `Some` for the input's value itself.
    pub input: Option<Input>,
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
    /// Set by [`Module::with_fixed_quantized`]: every `fixed` value is followed by its
    /// quantisation, so the strict mode needs nothing more of a backend.
    pub fixed_quantized: bool,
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

    /// The strict precision mode's `fixed` (spec section 7), lowered into the IR: every fixed
    /// value (constants included) is followed by round(clamp(x, -2, 2) * 256) / 256, which
    /// takes its place for its users, so the evaluator and the WGSL writer compute the
    /// quantisation as ordinary ops and neither defines it. A fixed matrix is fixed element by
    /// element: each row is taken out (a swizzle), quantised as a vector, and the rows composed
    /// back into the matrix (WGSL has no clamp or round of a matrix). The last expression of
    /// each chain keeps the value's origin (its port's name); the others are intermediates.
    /// Returns the new module and, per expression of this one, the expression that stands for
    /// its value there (its quantised value).
    pub fn with_fixed_quantized(&self) -> (Module, Vec<Handle>) {
        let mut out = Module {
            exprs: Vec::with_capacity(self.exprs.len()),
            nodes: self.nodes.clone(),
            fixed_quantized: true,
        };
        let mut map: Vec<Handle> = Vec::with_capacity(self.exprs.len());
        fn push(out: &mut Module, op: Op, ty: Type, origin: Origin) -> Handle {
            out.exprs.push(Expr { op, ty, origin });
            Handle(out.exprs.len() as u32 - 1)
        }
        // round(clamp(x, -2, 2) * 256) / 256 of a scalar or vector `x`, the last expression
        // with `origin`.
        fn quantise(
            out: &mut Module,
            x: Handle,
            ty: Type,
            inner: Origin,
            origin: Origin,
        ) -> Handle {
            let k = |out: &mut Module, v: f64| {
                let c = vec![v; ty.components()];
                push(out, Op::Literal(Literal(c)), ty, inner)
            };
            let (lo, hi, steps) = (k(out, -2.0), k(out, 2.0), k(out, 256.0));
            let c = push(out, Op::Ternary(TernaryOp::Clamp, x, lo, hi), ty, inner);
            let s = push(out, Op::Binary(BinaryOp::Multiply, c, steps), ty, inner);
            let r = push(out, Op::Unary(UnaryOp::Round, s), ty, inner);
            push(out, Op::Binary(BinaryOp::Divide, r, steps), ty, origin)
        }
        for e in &self.exprs {
            let mut op = e.op.clone();
            op.map_args(|a| map[a.index()]);
            let ty = e.ty;
            if self.fixed_quantized || ty.elem() != Some(Elem::Fixed) {
                map.push(push(&mut out, op, ty, e.origin));
                continue;
            }
            let inner = Origin {
                port: None,
                ..e.origin
            };
            match ty {
                Type::Matrix { elem, rows, cols } => {
                    let m = push(&mut out, op, ty, inner);
                    let row_ty = Type::vector(elem, cols);
                    let rows: Vec<Handle> = (0..rows)
                        .map(|r| {
                            let idx = (0..cols).map(|c| r * cols + c).collect();
                            let row = push(&mut out, Op::Swizzle(m, idx), row_ty, inner);
                            quantise(&mut out, row, row_ty, inner, inner)
                        })
                        .collect();
                    map.push(push(&mut out, Op::Compose(rows), ty, e.origin));
                }
                _ => {
                    let x = push(&mut out, op, ty, inner);
                    map.push(quantise(&mut out, x, ty, inner, e.origin));
                }
            }
        }
        (out, map)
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
        Op::Custom(f, _) => {
            let want: Vec<Type> = f.params.iter().map(|(_, t)| *t).collect();
            if args != want.as_slice() {
                return Err(format!("custom function `{}` called with {args:?}", f.node));
            }
            Ok(f.output.1)
        }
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
            // A matrix from its rows (the strict mode's fixed matrices, `with_fixed_quantized`).
            if let Some(m @ Type::Matrix { elem, rows, cols }) = hint {
                let row = Type::vector(elem, cols);
                return if args.len() == rows as usize && args.iter().all(|&t| t == row) {
                    Ok(m)
                } else {
                    Err(format!(
                        "compose of {m} from other than {rows} rows of {row}"
                    ))
                };
            }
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
                BinaryOp::Less | BinaryOp::LessEqual | BinaryOp::Greater | BinaryOp::Equal => {
                    numeric(x)?;
                    same(x, y).map(|t| t.with_elem(Elem::Bool))
                }
                BinaryOp::Pow | BinaryOp::Step | BinaryOp::Reflect => {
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
        Op::Ternary(TernaryOp::Select, _, _, _) => {
            let (t, cond) = (same(args[0], args[1])?, args[2]);
            let width_ok = cond.width() == Some(1) || cond.width() == t.width();
            if cond.elem() == Some(Elem::Bool) && cond.is_vector_or_scalar() && width_ok {
                Ok(t)
            } else {
                Err(format!("select of {t} by {cond}"))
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

/// A fast, non-cryptographic hasher (the multiply-rotate scheme of rustc's FxHash) for the
/// compiler's own maps: the builder's hash-consing table and the writer's name tables are
/// probed once or more per expression, where std's SipHash (resistant to crafted keys, which
/// these maps never see from users' text) was a visible share of a big compile.
#[derive(Default, Clone, Copy)]
pub struct FastHasher(u64);

impl std::hash::Hasher for FastHasher {
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut word = [0u8; 8];
            word[..chunk.len()].copy_from_slice(chunk);
            self.write_u64(u64::from_le_bytes(word));
        }
    }

    fn write_u8(&mut self, i: u8) {
        self.write_u64(i as u64)
    }

    fn write_u32(&mut self, i: u32) {
        self.write_u64(i as u64)
    }

    fn write_usize(&mut self, i: usize) {
        self.write_u64(i as u64)
    }

    fn write_u64(&mut self, i: u64) {
        self.0 = (self.0.rotate_left(5) ^ i).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }

    fn finish(&self) -> u64 {
        self.0
    }
}

/// A `HashMap` with [`FastHasher`].
pub type FastMap<K, V> = std::collections::HashMap<K, V, std::hash::BuildHasherDefault<FastHasher>>;
/// A `HashSet` with [`FastHasher`].
pub type FastSet<K> = std::collections::HashSet<K, std::hash::BuildHasherDefault<FastHasher>>;

/// One vertex attribute of the preview meshes (spec section 6): its name in generated code and
/// its width in f32 components. The array index is the shader location; the WGSL writer
/// declares these, the renderer's vertex layout and the mesh bytes follow them.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct VertexAttribute {
    pub name: &'static str,
    pub width: u32,
}

/// The vertex attributes, by location.
pub const VERTEX_ATTRIBUTES: [VertexAttribute; 6] = [
    VertexAttribute {
        name: "position",
        width: 3,
    },
    VertexAttribute {
        name: "normal",
        width: 3,
    },
    VertexAttribute {
        name: "tangent",
        width: 4,
    },
    VertexAttribute {
        name: "uv0",
        width: 2,
    },
    VertexAttribute {
        name: "uv1",
        width: 2,
    },
    VertexAttribute {
        name: "color",
        width: 4,
    },
];

/// One member of a uniform struct every material shares (spec section 6).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct UniformMember {
    pub name: &'static str,
    /// A `mat4x4<f32>` (64 bytes) when true, else a `vec4<f32>` (16 bytes).
    pub matrix: bool,
    /// What it holds, for the generated declaration (empty: the name says it).
    pub doc: &'static str,
}

const fn member(name: &'static str, matrix: bool, doc: &'static str) -> UniformMember {
    UniformMember { name, matrix, doc }
}

/// The `Scene` uniform struct (group 0, binding 0), in order and without padding: the one
/// definition that the WGSL declaration, the naga module and the renderers' bytes follow.
pub const SCENE_UNIFORM: &[UniformMember] = &[
    member("view_proj", true, ""),
    member("view", true, ""),
    member("camera_pos", false, ""),
    member(
        "light_pos",
        false,
        "w == 0: xyz is the direction towards a directional light; w == 1: a point light's position.",
    ),
    member("light_color", false, "rgb: I_in."),
    member("ambient", false, "rgb: I_a."),
    member("time", false, "x: seconds."),
];

/// The `Object` uniform struct (group 0, binding 1).
pub const OBJECT_UNIFORM: &[UniformMember] = &[
    member("model", true, ""),
    member(
        "normal_matrix",
        true,
        "inverse transpose of model's upper 3x3, in a mat4x4 for alignment.",
    ),
];

/// Byte offsets of a uniform struct's members, and its size (matrices and vec4s need no padding).
pub fn uniform_offsets(members: &[UniformMember]) -> (Vec<u32>, u32) {
    let mut offsets = Vec::with_capacity(members.len());
    let mut at = 0;
    for m in members {
        offsets.push(at);
        at += if m.matrix { 64 } else { 16 };
    }
    (offsets, at)
}

#[cfg(test)]
mod tests {
    use super::Raw;

    /// The WGSL writer keeps the varyings a material reads in a `BTreeSet<Raw>` (the enum's
    /// order), the naga module and the reference follow `Raw::VARYINGS`: the two orders are one.
    #[test]
    fn varying_order_is_the_enum_order() {
        assert!(Raw::VARYINGS.windows(2).all(|w| w[0] < w[1]));
    }
}
