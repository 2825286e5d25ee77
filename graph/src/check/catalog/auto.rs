//! `"method": "auto"`: the cheapest method whose error stays within a tolerance (spec section 9).
//!
//! A node with `"method": "auto"` lowers every concrete method its catalog entry offers (the
//! builder hash-conses them; those not picked are dead and never emitted), evaluates each at
//! the preview scene's shading points ([`shading_points`]) and over the ranges the material's
//! properties declare, and keeps the cheapest ([`cost`]) whose largest error against `exact` is
//! within the tolerance. `exact` always qualifies, so a choice always exists; ties go to the
//! catalog's order. Everything is deterministic (a fixed grid, a fixed order).
//!
//! Why here, in graph: the choice must be made while lowering (it changes the IR), checking and
//! the evaluator live here, and codegen (a build dependency of user crates) must not depend on
//! the reference renderer. The scene's points are a handful of constants mirrored from
//! `matgraph_reference::scene::Scene::default()` (a test there keeps them equal).
//!
//! The error measured is that of the method's own term (x^n), which bounds the lighting
//! output's error while I_in * k_specular <= 1; the cost is the method's IR operations (those it
//! adds beyond its operands) weighed by the bench's cost model (docs/performance.md).

use crate::format::{PropertyDecl, PropertyType};
use crate::ir::eval::{self, Emulation, Env, Lod, Value};
use crate::ir::{BinaryOp, Handle, Input, Module, Op, UnaryOp};
pub use crate::{AutoChoice, Candidate};

/// The default camera of the preview scene (`Scene::default().eye`).
pub const PREVIEW_EYE: [f64; 3] = [0.0, 0.0, 3.2];
/// Towards the default light (`Scene::default().light`), before normalisation.
pub const PREVIEW_LIGHT: [f64; 3] = [-0.5, 0.6, 0.8];
/// The bench's grazing light over the plane (L.N = 0.27), before normalisation.
pub const GRAZING_LIGHT: [f64; 3] = [-0.35, 0.92, 0.27];
/// The default tolerance: one 8-bit step.
pub const DEFAULT_TOLERANCE: f64 = 1.0 / 255.0;

/// One shading point: position (= object space, the model matrix is the identity), unit
/// normal, tangent, view and light directions, and UV.
#[derive(Copy, Clone, Debug)]
pub struct Point {
    pub position: [f64; 3],
    pub normal: [f64; 3],
    pub tangent: [f64; 3],
    pub view: [f64; 3],
    pub light: [f64; 3],
    pub uv: [f64; 2],
}

fn normalize(v: [f64; 3]) -> [f64; 3] {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    v.map(|x| x / l)
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// The centre of cell `i` of `n` equal cells across [-1, 1].
fn cell_centre(i: usize, n: usize) -> f64 {
    -1.0 + (2 * i + 1) as f64 / n as f64
}

/// The sphere's visible hemisphere under the default light, on a 24 x 24 grid of directions,
/// and the plane under the grazing light on a 12 x 12 grid.
pub fn shading_points() -> Vec<Point> {
    let mut out = Vec::new();
    let light = normalize(PREVIEW_LIGHT);
    let n = 24;
    for i in 0..n {
        for j in 0..n {
            let (x, y) = (cell_centre(i, n), cell_centre(j, n));
            let r2 = x * x + y * y;
            if r2 >= 1.0 {
                continue;
            }
            let p = [x, y, (1.0 - r2).sqrt()];
            let phi = (-p[2]).atan2(p[0]);
            out.push(Point {
                position: p,
                normal: p,
                tangent: [-phi.sin(), 0.0, -phi.cos()],
                view: normalize(sub(PREVIEW_EYE, p)),
                light,
                uv: [
                    phi.rem_euclid(std::f64::consts::TAU) / std::f64::consts::TAU,
                    0.5 + 0.5 * y,
                ],
            });
        }
    }
    let grazing = normalize(GRAZING_LIGHT);
    let m = 12;
    for i in 0..m {
        for j in 0..m {
            let (x, y) = (cell_centre(i, m), cell_centre(j, m));
            let p = [x, y, 0.0];
            out.push(Point {
                position: p,
                normal: [0.0, 0.0, 1.0],
                tangent: [1.0, 0.0, 0.0],
                view: normalize(sub(PREVIEW_EYE, p)),
                light: grazing,
                uv: [0.5 + 0.5 * x, 0.5 + 0.5 * y],
            });
        }
    }
    out
}

/// How many values each ranged property takes, from its minimum to its maximum.
const RANGE_STEPS: usize = 5;

/// A point and one step through the properties' declared ranges.
struct PointEnv<'a> {
    point: Point,
    properties: &'a [PropertyDecl],
    step: usize,
}

impl Env for PointEnv<'_> {
    fn input(&self, input: Input) -> Value {
        let p = &self.point;
        let bitangent = {
            let (n, t) = (p.normal, p.tangent);
            [
                n[1] * t[2] - n[2] * t[1],
                n[2] * t[0] - n[0] * t[2],
                n[0] * t[1] - n[1] * t[0],
            ]
        };
        let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let tangent_space = |v: [f64; 3]| [dot(v, p.tangent), dot(v, bitangent), dot(v, p.normal)];
        use crate::ir::Space;
        let v = match input {
            Input::Uv(_) => return Value::from_slice(&p.uv),
            Input::Position(_) => p.position,
            Input::Normal(Space::Tangent) => [0.0, 0.0, 1.0],
            Input::Normal(_) => p.normal,
            Input::Tangent(Space::Tangent) => [1.0, 0.0, 0.0],
            Input::Tangent(_) => p.tangent,
            Input::TangentSign | Input::Time => return Value::from_slice(&[1.0]),
            Input::ViewDir(Space::Tangent) => tangent_space(p.view),
            Input::ViewDir(_) => p.view,
            Input::VertexColor => {
                let c = p.position.map(|x| 0.5 + 0.5 * x);
                return Value::from_slice(&[c[0], c[1], c[2], 1.0]);
            }
            Input::LightDir => p.light,
            Input::LightColor => [1.0, 1.0, 1.0],
            Input::Ambient => [0.1, 0.1, 0.12],
            Input::CameraPos => PREVIEW_EYE,
        };
        Value::from_slice(&v)
    }

    fn property(&self, index: u32) -> Value {
        let Some(p) = self.properties.get(index as usize) else {
            return Value::from_slice(&[0.0]);
        };
        match p.ty {
            PropertyType::Range { min, max } => {
                let t = self.step as f64 / (RANGE_STEPS - 1) as f64;
                Value::from_slice(&[min + t * (max - min)])
            }
            _ => Value::from_slice(&p.default),
        }
    }

    /// Texel data is the reference's, not graph's: a sample reads a flat normal in the RGB
    /// encoding (0.5, 0.5, 1), which is mid-grey in its first two channels.
    fn sample(&self, _texture: u32, _coord: &Value, _lod: Lod) -> Value {
        Value::from_slice(&[0.5, 0.5, 1.0, 1.0])
    }
}

/// The weight of one IR operation per component (the bench's cost model, docs/performance.md;
/// the guarded pow and Schlick pow include their guards' compare and select).
fn weight(module: &Module, h: Handle) -> f64 {
    let e = module.expr(h);
    let n = e.ty.width().unwrap_or(1) as f64;
    match &e.op {
        Op::Literal(_) | Op::Input(_) | Op::Property(_) | Op::Swizzle(..) | Op::Compose(_) => 0.0,
        Op::Splat(_) | Op::Convert(_) => 0.0,
        Op::Binary(BinaryOp::Pow, ..) => n * 13.0,
        Op::Binary(BinaryOp::PowSchlick, ..) => n * 10.0,
        Op::Binary(BinaryOp::Divide, ..) => n * 5.0,
        Op::Unary(UnaryOp::Exp2 | UnaryOp::Log2 | UnaryOp::Rsqrt, _) => n * 4.0,
        Op::Unary(UnaryOp::Sqrt | UnaryOp::Sin | UnaryOp::Cos, _) => n * 5.0,
        Op::Unary(UnaryOp::Normalize, a) => {
            2.0 * module.expr(*a).ty.width().unwrap_or(1) as f64 + 4.0
        }
        _ => n,
    }
}

/// The weight of what `root` adds beyond `operands` (the expressions all candidates share).
pub fn cost(module: &Module, root: Handle, operands: &[Handle]) -> f64 {
    let shared = module.reachable(operands.to_vec());
    let mine = module.reachable(vec![root]);
    (0..module.exprs.len())
        .filter(|&i| mine[i] && !shared[i])
        .map(|i| weight(module, Handle(i as u32)))
        .sum()
}

/// The largest absolute difference between `candidate` and `exact` over every shading point and
/// property step, in f64.
pub fn error(
    module: &Module,
    properties: &[PropertyDecl],
    exact: Handle,
    candidate: Handle,
) -> f64 {
    if exact == candidate {
        return 0.0;
    }
    let live = module.reachable(vec![exact, candidate]);
    let steps = if properties
        .iter()
        .any(|p| matches!(p.ty, PropertyType::Range { .. }))
    {
        RANGE_STEPS
    } else {
        1
    };
    let mut worst = 0f64;
    for point in shading_points() {
        for step in 0..steps {
            let env = PointEnv {
                point,
                properties,
                step,
            };
            let values = eval::evaluate(module, &env, Emulation::EXACT, Some(&live));
            let (a, b) = (&values[exact.index()], &values[candidate.index()]);
            for k in 0..a.len().min(b.len()) {
                let d = (a.as_slice()[k] - b.as_slice()[k]).abs();
                // A non-finite candidate never qualifies.
                worst = if d.is_nan() {
                    f64::INFINITY
                } else {
                    worst.max(d)
                };
            }
        }
    }
    worst
}
