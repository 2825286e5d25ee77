//! The oracle's cases: the spec's and the seed's formulas written out in f64, and a table of
//! (document, probe, expected value) for every node kind and setting value. Shared by
//! `reference/tests/oracle.rs` (the reference evaluator, and the completeness check) and
//! `preview/tests/oracle_gpu.rs` (the same cases as GPU probes).
#![allow(dead_code)]

use matgraph_graph::eval::{self, Emulation, Env, Lod, Precision, Value};
use matgraph_graph::ir::Raw;
use matgraph_graph::{Material, compile};
use matgraph_reference::scene::{self, Scene};
use matgraph_reference::texture::{CubeData, TextureData};
use matgraph_reference::{self as reference, Probe, Texture};

type V3 = [f64; 3];

// ---------------------------------------------------------------------------------------------
// The seed's and the spec's formulas, written out (f64).

fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn scale(a: V3, k: f64) -> V3 {
    a.map(|x| x * k)
}

/// Component-wise product.
fn cmul(a: V3, b: V3) -> V3 {
    [a[0] * b[0], a[1] * b[1], a[2] * b[2]]
}

fn length(a: V3) -> f64 {
    dot(a, a).sqrt()
}

fn normalize(a: V3) -> V3 {
    scale(a, 1.0 / length(a))
}

fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// HLSL / WGSL reflect: i - 2 (n . i) n.
fn reflect(i: V3, n: V3) -> V3 {
    sub(i, scale(n, 2.0 * dot(n, i)))
}

/// Lambert's cosine: max(0, N.L).
fn lambert(n: V3, l: V3) -> f64 {
    dot(n, l).max(0.0)
}

/// Phong's max(0, R.V) with R the reflection of the incoming light -L about N.
fn phong(n: V3, l: V3, v: V3) -> f64 {
    dot(reflect(scale(l, -1.0), n), v).max(0.0)
}

/// Blinn-Phong's max(0, N.H), H the half vector of L and V.
fn blinn_phong(n: V3, l: V3, v: V3) -> f64 {
    dot(n, normalize(add(l, v))).max(0.0)
}

/// Schlick's approximation of x^n: x / (n - n x + x).
fn pow_schlick(x: f64, n: f64) -> f64 {
    x / (n - n * x + x)
}

/// The spherical-Gaussian form of x^n: e^(n (x - 1)), never above 1.
fn pow_exp2(x: f64, n: f64) -> f64 {
    (n * (x - 1.0)).min(0.0).exp()
}

/// x^n by a specular `method`.
fn pow_by(method: &str, x: f64, n: f64) -> f64 {
    match method {
        "schlick" => pow_schlick(x, n),
        "exp2" => pow_exp2(x, n),
        _ => x.powf(n),
    }
}

/// The dielectric Fresnel equations (unpolarised: the mean of s and p reflectance) at cos(theta)
/// `c`, for the index of refraction whose normal-incidence reflectance is `f0`:
/// eta = (1 + sqrt F0) / (1 - sqrt F0), Snell's law for the transmitted angle.
fn fresnel_exact(f0: f64, n: V3, v: V3) -> f64 {
    let eta = (1.0 + f0.sqrt()) / (1.0 - f0.sqrt());
    let ci = dot(n, v).clamp(0.0, 1.0);
    let st = (1.0 - ci * ci).sqrt() / eta;
    let ct = (1.0 - st * st).sqrt();
    let rs = (ci - eta * ct) / (ci + eta * ct);
    let rp = (eta * ci - ct) / (eta * ci + ct);
    0.5 * (rs * rs + rp * rp)
}

/// Schlick's Fresnel: F0 + (1 - F0)(1 - N.V)^5, N.V clamped to 0..1.
fn fresnel(f0: f64, n: V3, v: V3) -> f64 {
    f0 + (1.0 - f0) * (1.0 - dot(n, v).clamp(0.0, 1.0)).powi(5)
}

/// A tangent-space vector to world space: normalize(T x + B y + N z), B = cross(N, T) * w
/// (Unity's binormal, with the tangent's handedness w).
fn tangent_to_world(v: V3, n: V3, t: V3, w: f64) -> V3 {
    let (n, t) = (normalize(n), normalize(t));
    let b = scale(cross(n, t), w);
    normalize(add(add(scale(t, v[0]), scale(b, v[1])), scale(n, v[2])))
}

/// A world-space vector in tangent space: (T.d, B.d, N.d).
fn world_to_tangent(d: V3, n: V3, t: V3, w: f64) -> V3 {
    let (n, t) = (normalize(n), normalize(t));
    let b = scale(cross(n, t), w);
    [dot(t, d), dot(b, d), dot(n, d)]
}

/// A normal-map texel to a unit tangent-space normal. rgb: xyz = rgb * 2 - 1; ag (DXT5nm) and
/// rg (BC5): xy from two channels, z = sqrt(saturate(1 - x^2 - y^2)); `k` scales x and y.
fn unpack(texel: [f64; 4], encoding: &str, k: f64) -> V3 {
    let e = |c: f64| c * 2.0 - 1.0;
    let two = |x: f64, y: f64| {
        let (x, y) = (x * k, y * k);
        [x, y, (1.0 - x * x - y * y).clamp(0.0, 1.0).sqrt()]
    };
    normalize(match encoding {
        "ag" => two(e(texel[3]), e(texel[1])),
        "rg" => two(e(texel[0]), e(texel[1])),
        _ => [e(texel[0]) * k, e(texel[1]) * k, e(texel[2])],
    })
}

/// The rows of the camera's rotation (gluLookAt, y up): right, up, back (-forward).
fn view_rows(eye: V3, target: V3) -> [V3; 3] {
    let f = normalize(sub(target, eye));
    let s = normalize(cross(f, [0.0, 1.0, 0.0]));
    let u = cross(s, f);
    [s, u, scale(f, -1.0)]
}

fn rotate(rows: [V3; 3], d: V3) -> V3 {
    [dot(rows[0], d), dot(rows[1], d), dot(rows[2], d)]
}

/// The sRGB transfer function, decoding.
fn srgb_decode(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// One surface's inputs, as Unity's SurfaceOutput holds them.
struct Surface {
    albedo: V3,
    emission: V3,
    specular: f64,
    gloss: f64,
    specular_color: V3,
    /// The world-space normal (after the normal map).
    n: V3,
}

/// Unity's Lighting.cginc: c = albedo * I_in * max(0, N.L) + I_in * specular_color * spec,
/// spec = max(0, N.H or R.V)^(specular * 128) * gloss; plus I_a * albedo and emission. Unlit is
/// albedo + emission.
fn shade(lighting: &str, method: &str, s: &Surface, p: &Probe) -> V3 {
    if lighting == "unlit" {
        return add(s.albedo, s.emission);
    }
    let (l, v) = (normalize(p.light_dir), normalize(p.view_dir));
    let mut c = scale(cmul(s.albedo, p.light_color), lambert(s.n, l));
    if lighting != "lambert" {
        let x = if lighting == "phong" {
            phong(s.n, l, v)
        } else {
            blinn_phong(s.n, l, v)
        };
        assert!(
            x > 0.05 && x < 0.99,
            "{lighting}: the term {x} is not off-peak"
        );
        let spec = pow_by(method, x, s.specular * 128.0) * s.gloss;
        c = add(c, scale(cmul(p.light_color, s.specular_color), spec));
    }
    add(add(c, cmul(p.ambient, s.albedo)), s.emission)
}

/// fixed in the strict mode: clamped to [-2, 2], in steps of 1/256.
fn fixed(x: f64) -> f64 {
    (x.clamp(-2.0, 2.0) * 256.0).round() / 256.0
}

/// Round to the nearest half (f16), ties to even (normal and subnormal range).
fn f16(x: f64) -> f64 {
    if x == 0.0 {
        return 0.0;
    }
    let ulp = 2f64.powf(x.abs().log2().floor().max(-14.0) - 10.0);
    (x / ulp).round_ties_even() * ulp
}

// ---------------------------------------------------------------------------------------------
// Inputs: the properties every case can read and the probe point.

const A: [f64; 4] = [0.3, -0.7, 1.9, 0.55];
const B: [f64; 4] = [1.7, 0.4, -2.3, 0.8];
/// Between 0 and 1: bases of pow, lerp factors.
const C: [f64; 4] = [0.25, 0.6, 0.1, 0.9];
/// Positive: sqrt, rsqrt, log2.
const P: [f64; 4] = [0.3, 0.7, 1.9, 5.5];
/// Exponents.
const E: [f64; 4] = [2.5, 0.5, 7.0, 1.3];
/// A row-major float4x4, with entries that f16 cannot hold (0.1, 3.3, -0.35, 0.7).
const M: [f64; 16] = [
    1.0, 2.0, 0.1, -1.0, //
    0.0, 3.3, -2.0, 0.25, //
    4.0, -0.35, 1.5, 2.0, //
    -3.0, 1.0, 0.7, 0.5,
];
/// Entries outside fixed's [-2, 2] (3, 2.5) and off its 1/256 grid (0.3, 0.1, -1.37, 0.126),
/// each rounding to the same step from its f32 and its f16 value.
const M2: [f64; 16] = [
    0.5, -1.0, 2.0, 0.0, //
    1.5, 0.3, -0.75, 3.0, //
    -2.0, 1.0, 0.1, 1.0, //
    0.0, 2.5, -1.37, 0.126,
];
/// A normal-map texel with four different channels.
const PACKED: [f64; 4] = [0.62, 0.35, 0.91, 0.78];
/// A tangent-space normal (not unit: the TBN transform normalizes).
const N_TS: V3 = [-0.15, 0.2, 0.9];

fn props() -> String {
    let list = |v: &[f64]| {
        v.iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    };
    format!(
        r#""_A": {{ "type": "float4", "default": [{}] }},
        "_B": {{ "type": "float4", "default": [{}] }},
        "_C": {{ "type": "float4", "default": [{}] }},
        "_P": {{ "type": "float4", "default": [{}] }},
        "_E": {{ "type": "float4", "default": [{}] }},
        "_M": {{ "type": "float4x4", "default": [{}] }},
        "_M2": {{ "type": "float4x4", "default": [{}] }},
        "_Packed": {{ "type": "float4", "default": [{}] }},
        "_Nts": {{ "type": "float3", "default": [{}] }},
        "_T": {{ "type": "texture2d", "default": "white", "srgb": false }},
        "_Ts": {{ "type": "texture2d", "default": "white" }},
        "_Cube": {{ "type": "texturecube", "default": "black" }}"#,
        list(&A),
        list(&B),
        list(&C),
        list(&P),
        list(&E),
        list(&M),
        list(&M2),
        list(&PACKED),
        list(&N_TS),
    )
}

fn xyz(v: [f64; 4]) -> V3 {
    [v[0], v[1], v[2]]
}

/// A probe point away from every special case: the normal, tangent, light and view directions
/// are off-axis, the tangent is left-handed, colours differ per channel.
fn base() -> Probe {
    let n = normalize([0.2, 0.3, 0.93]);
    let t = normalize(cross([0.0, 1.0, 0.0], n));
    Probe {
        position: [0.4, -0.3, 0.7],
        normal: n,
        tangent: [t[0], t[1], t[2], -1.0],
        view_dir: normalize([0.3, -0.5, 0.8]),
        light_dir: normalize([0.5, 0.4, 0.75]),
        light_color: [0.9, 0.75, 0.6],
        ambient: [0.15, 0.2, 0.25],
        uv0: [0.6, 0.3],
        uv1: [0.15, 0.85],
        color: [0.9, 0.4, 0.2, 0.7],
        time: 1.75,
        properties: Vec::new(),
    }
}

/// 2x2 texels, every channel of every texel different (bytes; not sRGB unless asked).
const TEXELS: [[u8; 4]; 4] = [
    [200, 40, 120, 16],
    [12, 220, 60, 100],
    [80, 160, 240, 232],
    [148, 4, 36, 180],
];

fn texels_f64() -> [[f64; 4]; 4] {
    TEXELS.map(|t| t.map(|b| b as f64 / 255.0))
}

/// Bilinear filtering of a 2x2 texture at (u, v) inside the texel centres (0.25 .. 0.75).
fn bilinear(t: [[f64; 4]; 4], u: f64, v: f64) -> [f64; 4] {
    let (fx, fy) = (u * 2.0 - 0.5, v * 2.0 - 0.5);
    assert!((0.0..=1.0).contains(&fx) && (0.0..=1.0).contains(&fy));
    std::array::from_fn(|k| {
        (1.0 - fx) * (1.0 - fy) * t[0][k]
            + fx * (1.0 - fy) * t[1][k]
            + (1.0 - fx) * fy * t[2][k]
            + fx * fy * t[3][k]
    })
}

// ---------------------------------------------------------------------------------------------
// Cases.

/// What a case evaluates.
#[derive(Clone, Debug)]
pub enum Target {
    /// Output `port` (None: the default) of node `t`, at the probe point.
    Node(Option<&'static str>),
    /// Node `t`'s matrix output (kept live through a matrix swizzle).
    Matrix,
    /// The surface colour and alpha of node `out`.
    Surface,
    /// `vertex_output`'s object-space position / normal.
    VertexPosition,
    VertexNormal,
    /// Node `t` on a 2x2 quad whose lanes have these uv0 (top row first); the value of `lane`.
    Quad {
        uvs: [[f64; 2]; 4],
        lane: usize,
    },
    /// The centre pixel of a 4x4 reference render of the default scene's sphere: rgba after
    /// alpha clipping and blending over the background.
    Render,
    /// The same pixel with the camera at `eye` (looking at the sphere's centre), for node `t`,
    /// which the case's own `out` reads: what a probe cannot show (per-vertex terms inside a
    /// triangle, view space away from the probe's own camera).
    RenderOf {
        eye: V3,
    },
}

#[derive(Clone, Debug)]
pub struct Case {
    pub name: String,
    /// JSON members of `nodes`: the node under test is `t` (for Surface and Render targets,
    /// `out`). Other targets get a sink that keeps `t` live.
    pub nodes: String,
    pub target: Target,
    pub probe: Probe,
    pub textures: Vec<(&'static str, Texture)>,
    pub emulation: Emulation,
    pub expect: Vec<f64>,
    pub tolerance: f64,
}

fn case(name: &str, nodes: &str, expect: &[f64]) -> Case {
    Case {
        name: name.to_owned(),
        nodes: nodes.to_owned(),
        target: Target::Node(None),
        probe: base(),
        textures: Vec::new(),
        emulation: Emulation::EXACT,
        expect: expect.to_vec(),
        tolerance: 1e-12,
    }
}

impl Case {
    fn port(mut self, port: &'static str) -> Case {
        self.target = Target::Node(Some(port));
        self
    }
    fn target(mut self, target: Target) -> Case {
        self.target = target;
        self
    }
    fn probe(mut self, probe: Probe) -> Case {
        self.probe = probe;
        self
    }
    fn texture(mut self, property: &'static str, t: Texture) -> Case {
        self.textures.push((property, t));
        self
    }
    fn strict(mut self) -> Case {
        self.emulation = Emulation::of(Precision::Strict, true);
        self
    }
    fn tolerance(mut self, tolerance: f64) -> Case {
        self.tolerance = tolerance;
        self
    }

    /// The node whose settings this case covers.
    pub fn node_under_test(&self) -> &'static str {
        match self.target {
            Target::Surface | Target::Render | Target::VertexPosition | Target::VertexNormal => {
                "out"
            }
            _ => "t",
        }
    }

    pub fn document(&self) -> String {
        let source = match &self.target {
            Target::Node(Some(p)) => format!("t.{p}"),
            _ => "t".to_owned(),
        };
        let sink = match &self.target {
            Target::Node(_) | Target::Quad { .. } => format!(
                r#", "sink": {{ "op": "cast", "to": "float", "in": {{ "in": "{source}" }} }},
                "out": {{ "op": "surface_output", "lighting": "unlit", "in": {{ "alpha": "sink" }} }}"#
            ),
            Target::Matrix => {
                r#", "sink": { "op": "swizzle", "mask": "_m00", "in": { "in": "t" } },
                "out": { "op": "surface_output", "lighting": "unlit", "in": { "alpha": "sink" } }"#
                    .to_owned()
            }
            _ => String::new(),
        };
        format!(
            r#"{{ "matgraph": 1, "properties": {{ {} }}, "nodes": {{ {}{sink} }} }}"#,
            props(),
            self.nodes
        )
    }

    pub fn run(&self) -> Result<Vec<f64>, String> {
        let text = self.document();
        let (m, d) = compile(&text);
        let m = m.ok_or_else(|| d.render("case.json", &text))?;
        let mut textures: Vec<Option<Texture>> = vec![None; m.properties().len()];
        for (name, t) in &self.textures {
            let i = m
                .properties()
                .iter()
                .position(|p| p.name == *name)
                .ok_or_else(|| format!("no texture property {name}"))?;
            textures[i] = Some(t.clone());
        }
        let values = || reference::probe_values(&m, &self.probe, &textures, self.emulation);
        let value_of = |h: matgraph_graph::Handle| -> Result<Vec<f64>, String> {
            Ok(values()?[h.index()].as_slice().to_vec())
        };
        match &self.target {
            Target::Node(port) => {
                let h = m.output("t", *port).ok_or("t has no live output")?;
                value_of(h)
            }
            Target::Matrix => value_of(m.output("t", None).ok_or("t has no live output")?),
            Target::Surface => {
                let s = m.roots().surface.ok_or("no surface")?;
                let v = values()?;
                let mut c = v[s.color.index()].as_slice().to_vec();
                c.push(v[s.alpha.index()].as_slice()[0]);
                Ok(c)
            }
            Target::VertexPosition => value_of(m.roots().vertex_position.ok_or("no position")?),
            Target::VertexNormal => value_of(m.roots().vertex_normal.ok_or("no normal")?),
            Target::Quad { uvs, lane } => {
                let envs = uvs.map(|uv| QuadEnv { uv, material: &m });
                let h = m.output("t", None).ok_or("t has no live output")?;
                let q = eval::evaluate_quad(
                    m.module(),
                    [&envs[0], &envs[1], &envs[2], &envs[3]],
                    self.emulation,
                    None,
                    false,
                );
                Ok(q[h.index()][*lane].as_slice().to_vec())
            }
            Target::Render | Target::RenderOf { .. } => {
                let scene = match self.target {
                    Target::RenderOf { eye } => Scene {
                        eye,
                        ..Scene::default()
                    },
                    _ => Scene::default(),
                };
                let mesh = scene::sphere(32, 16);
                let values = self.probe.values(&m)?;
                let image = reference::render(
                    &m,
                    &reference::Setup {
                        scene: &scene,
                        mesh: &mesh,
                        width: 4,
                        height: 4,
                        values: &values,
                        textures: &textures,
                        emulation: self.emulation,
                    },
                );
                Ok(image.pixels[4 + 1].to_vec())
            }
        }
    }
}

/// A quad lane for the derivative nodes: uv0 varies per lane, properties are their defaults.
struct QuadEnv<'a> {
    uv: [f64; 2],
    material: &'a Material,
}

impl Env for QuadEnv<'_> {
    fn input(&self, raw: Raw) -> Value {
        match raw {
            Raw::Uv0 | Raw::Uv1 => Value::from_slice(&self.uv),
            _ => Value::from_slice(&[0.0; 4]),
        }
    }
    fn property(&self, index: u32) -> Value {
        Value::from_slice(&self.material.properties()[index as usize].default)
    }
    /// Reports the UV derivatives an implicit sample picks its level from (du/dx, dv/dx, du/dy,
    /// dv/dy); an explicit level as (level, 0, 0, 0).
    fn sample(&self, _: u32, _: &Value, lod: Lod) -> Value {
        match lod {
            Lod::Derivatives { dx, dy } => Value::from_slice(&[dx[0], dx[1], dy[0], dy[1]]),
            Lod::Level(l) => Value::from_slice(&[l, 0.0, 0.0, 0.0]),
        }
    }
}

fn v4(f: impl Fn(usize) -> f64) -> Vec<f64> {
    (0..4).map(f).collect()
}

fn unary(op: &str, input: &str, f: impl Fn(usize) -> f64) -> Case {
    case(
        op,
        &format!(r#""t": {{ "op": "{op}", "in": {{ "in": "{input}" }} }}"#),
        &v4(f),
    )
}

fn binary(op: &str, f: impl Fn(usize) -> f64) -> Case {
    case(
        op,
        &format!(r#""t": {{ "op": "{op}", "in": {{ "a": "@_A", "b": "@_B" }} }}"#),
        &v4(f),
    )
}

fn math_cases() -> Vec<Case> {
    let a3 = xyz(A);
    let b3 = xyz(B);
    vec![
        binary("add", |i| A[i] + B[i]),
        binary("subtract", |i| A[i] - B[i]),
        binary("multiply", |i| A[i] * B[i]),
        binary("divide", |i| A[i] / B[i]),
        binary("min", |i| A[i].min(B[i])),
        binary("max", |i| A[i].max(B[i])),
        case(
            "dot",
            r#""t": { "op": "dot", "in": { "a": "@_A", "b": "@_B" } }"#,
            &[A[0] * B[0] + A[1] * B[1] + A[2] * B[2] + A[3] * B[3]],
        ),
        case(
            "distance",
            r#""t": { "op": "distance", "in": { "a": "@_A", "b": "@_B" } }"#,
            &[(0..4).map(|i| (A[i] - B[i]).powi(2)).sum::<f64>().sqrt()],
        ),
        unary("negate", "@_A", |i| -A[i]),
        unary("abs", "@_A", |i| A[i].abs()),
        unary("floor", "@_A", |i| A[i].floor()),
        // fract(-0.7) = 0.3: x - floor(x), not the fractional part towards zero.
        unary("fract", "@_A", |i| A[i] - A[i].floor()),
        unary("sqrt", "@_P", |i| P[i].sqrt()),
        // The documented guard: negative inputs give 0.
        unary(
            "sqrt",
            "@_A",
            |i| if A[i] < 0.0 { 0.0 } else { A[i].sqrt() },
        ),
        unary("rsqrt", "@_P", |i| 1.0 / P[i].sqrt()),
        unary("sin", "@_A", |i| A[i].sin()),
        unary("cos", "@_A", |i| A[i].cos()),
        unary("exp2", "@_A", |i| 2f64.powf(A[i])),
        unary("log2", "@_P", |i| P[i].ln() / 2f64.ln()),
        unary("saturate", "@_A", |i| A[i].clamp(0.0, 1.0)),
        unary("one_minus", "@_A", |i| 1.0 - A[i]),
        unary("normalize", "@_A", |i| {
            A[i] / (A.iter().map(|x| x * x).sum::<f64>()).sqrt()
        }),
        case(
            "length",
            r#""t": { "op": "length", "in": { "in": "@_A" } }"#,
            &[A.iter().map(|x| x * x).sum::<f64>().sqrt()],
        ),
        case(
            "pow exact",
            r#""t": { "op": "pow", "method": "exact", "in": { "a": "@_C", "b": "@_E" } }"#,
            &v4(|i| C[i].powf(E[i])),
        ),
        case(
            "pow default method",
            r#""t": { "op": "pow", "in": { "a": "@_P", "b": "@_E" } }"#,
            &v4(|i| P[i].powf(E[i])),
        ),
        case(
            "pow schlick",
            r#""t": { "op": "pow", "method": "schlick", "in": { "a": "@_C", "b": "@_E" } }"#,
            &v4(|i| C[i] / (E[i] - E[i] * C[i] + C[i])),
        ),
        // `auto` with tolerance 0 must keep exact; with tolerance 1 every method qualifies (all
        // stay in 0..1 for a base in 0..1) and the cheapest, exp2, wins.
        case(
            "pow auto, tolerance 0",
            r#""t": { "op": "pow", "method": "auto", "tolerance": 0, "in": { "a": "@_C", "b": "@_E" } }"#,
            &v4(|i| C[i].powf(E[i])),
        ),
        case(
            "pow auto, tolerance 1",
            r#""t": { "op": "pow", "method": "auto", "tolerance": 1, "in": { "a": "@_C", "b": "@_E" } }"#,
            &v4(|i| (E[i] * (C[i] - 1.0)).exp()),
        ),
        // Between the two: at C^E (no ranges declared: the defaults) Schlick is at most 0.086
        // off (at 0.25^2.5), exp2 0.122, so at 0.1 Schlick, cheaper than exact, is taken.
        case(
            "pow auto, tolerance 0.1",
            r#""t": { "op": "pow", "method": "auto", "tolerance": 0.1, "in": { "a": "@_C", "b": "@_E" } }"#,
            &v4(|i| pow_schlick(C[i], E[i])),
        ),
        case(
            "pow exp2",
            r#""t": { "op": "pow", "method": "exp2", "in": { "a": "@_C", "b": "@_E" } }"#,
            &v4(|i| (E[i] * (C[i] - 1.0)).exp()),
        ),
        case(
            "normalize rsqrt",
            r#""t": { "op": "normalize", "method": "rsqrt", "in": { "in": "@_A" } }"#,
            &v4(|i| A[i] / (A.iter().map(|x| x * x).sum::<f64>()).sqrt()),
        ),
        // Below the floor (|v|^2 < the smallest normal f32) the methods part: rsqrt divides by
        // sqrt(floor) = 2^63 and gives a short vector where exact's guard takes over.
        case(
            "normalize rsqrt below the floor",
            r#""t": { "op": "normalize", "method": "rsqrt", "in": { "in": [1e-20, 2e-20, -2e-20] } }"#,
            &[1e-20, 2e-20, -2e-20].map(|x| x * 2f64.powi(63)),
        )
        .tolerance(1e-9),
        case(
            "normalize exact",
            r#""t": { "op": "normalize", "method": "exact", "in": { "in": "@_B" } }"#,
            &v4(|i| B[i] / (B.iter().map(|x| x * x).sum::<f64>()).sqrt()),
        ),
        case(
            "step",
            r#""t": { "op": "step", "in": { "edge": "@_A", "in": "@_C" } }"#,
            &v4(|i| if C[i] >= A[i] { 1.0 } else { 0.0 }),
        ),
        case(
            "clamp",
            r#""t": { "op": "clamp", "in": { "in": "@_A", "min": [-0.5, -0.5, 0.2, 0.6], "max": [0.2, 1, 1.5, 2] } }"#,
            &[0.2, -0.5, 1.5, 0.6],
        ),
        case(
            "clamp defaults",
            r#""t": { "op": "clamp", "in": { "in": "@_A" } }"#,
            &v4(|i| A[i].clamp(0.0, 1.0)),
        ),
        case(
            "lerp",
            r#""t": { "op": "lerp", "in": { "a": "@_A", "b": "@_B", "t": "@_C" } }"#,
            &v4(|i| A[i] * (1.0 - C[i]) + B[i] * C[i]),
        ),
        case(
            "smoothstep",
            r#""t": { "op": "smoothstep", "in": { "edge0": -1, "edge1": 1.5, "in": "@_A" } }"#,
            &v4(|i| {
                let x = ((A[i] + 1.0) / 2.5).clamp(0.0, 1.0);
                x * x * (3.0 - 2.0 * x)
            }),
        ),
        case(
            "cross",
            r#""t": { "op": "cross", "in": { "a": "@_A.xyz", "b": "@_B.xyz" } }"#,
            &cross(a3, b3),
        ),
        case(
            "reflect",
            r#""t": { "op": "reflect", "in": { "i": "@_A.xyz", "n": "@_B.xyz" } }"#,
            &reflect(a3, b3),
        ),
        {
            let p = base();
            let ndv = dot(p.normal, p.view_dir);
            assert!(ndv > 0.1 && ndv < 0.95);
            case(
                "fresnel, defaults: F0 0.04, the surface normal and view direction",
                r#""t": { "op": "fresnel" }"#,
                &[fresnel(0.04, p.normal, p.view_dir)],
            )
        },
        {
            // A float3 F0 and given vectors; the view_dir literal is not unit length: fresnel
            // takes N.V as given.
            let n = normalize(b3);
            let v = [0.5, 0.1, -0.4];
            assert!(dot(n, v) > 0.0 && dot(n, v) < 1.0);
            case(
                "fresnel, float3 F0 and given vectors",
                r#""n": { "op": "normalize", "in": { "in": "@_B.xyz" } },
                "t": { "op": "fresnel", "in": { "f0": "@_C.xyz", "normal": "n", "view_dir": [0.5, 0.1, -0.4] } }"#,
                &[0, 1, 2].map(|i| fresnel(C[i], n, v)),
            )
        },
        {
            let p = base();
            case(
                "fresnel exact, default F0 0.04",
                r#""t": { "op": "fresnel", "method": "exact" }"#,
                &[fresnel_exact(0.04, p.normal, p.view_dir)],
            )
            .tolerance(1e-9)
        },
        {
            let n = normalize(b3);
            let v = [0.5, 0.1, -0.4];
            case(
                "fresnel exact, float3 F0 and given vectors",
                r#""n": { "op": "normalize", "in": { "in": "@_B.xyz" } },
                "t": { "op": "fresnel", "method": "exact", "in": { "f0": "@_C.xyz", "normal": "n", "view_dir": [0.5, 0.1, -0.4] } }"#,
                &[0, 1, 2].map(|i| fresnel_exact(C[i], n, v)),
            )
            .tolerance(1e-9)
        },
        {
            let p = base();
            case(
                "fresnel schlick named",
                r#""t": { "op": "fresnel", "method": "schlick", "in": { "f0": 0.2 } }"#,
                &[fresnel(0.2, p.normal, p.view_dir)],
            )
        },
        case(
            "mul matrix x vector (column vector)",
            r#""t": { "op": "mul", "in": { "a": "@_M", "b": "@_A" } }"#,
            &v4(|i| (0..4).map(|j| M[i * 4 + j] * A[j]).sum()),
        ),
        case(
            "mul vector x matrix (row vector)",
            r#""t": { "op": "mul", "in": { "a": "@_A", "b": "@_M" } }"#,
            &v4(|j| (0..4).map(|i| A[i] * M[i * 4 + j]).sum()),
        ),
        case(
            "mul matrix x matrix",
            r#""t": { "op": "mul", "in": { "a": "@_M", "b": "@_M2" } }"#,
            &(0..16)
                .map(|k| {
                    let (i, j) = (k / 4, k % 4);
                    (0..4).map(|r| M[i * 4 + r] * M2[r * 4 + j]).sum()
                })
                .collect::<Vec<_>>(),
        )
        .target(Target::Matrix),
    ]
}

/// Cases for `constant.type` and `cast.to`: each element type as scalar, vector and matrix.
fn conversion_cases() -> Vec<Case> {
    let cast = |to: &str, input: &str, expect: &[f64]| {
        case(
            &format!("cast to {to}"),
            &format!(r#""t": {{ "op": "cast", "to": "{to}", "in": {{ "in": "{input}" }} }}"#),
            expect,
        )
    };
    let constant = |name: &str, value: &str, ty: Option<&str>, expect: &[f64]| {
        let ty = ty.map_or(String::new(), |t| format!(r#", "type": "{t}""#));
        case(
            &format!("constant {name}"),
            &format!(r#""t": {{ "op": "constant", "value": {value}{ty} }}"#),
            expect,
        )
    };
    let trunc = |x: f64| x.trunc();
    vec![
        cast("float", "@_A", &[A[0]]),
        cast("float3", "@_A", &A[..3]),
        // A scalar broadcasts.
        cast("float4", "@_A.y", &[A[1]; 4]),
        cast("int", "@_A.z", &[trunc(A[2])]),
        // Float to int truncates towards zero: -0.7 -> 0, 1.9 -> 1.
        cast("int4", "@_A", &A.map(trunc)),
        cast("bool", "@_A.x", &[1.0]),
        cast("bool4", "@_P.xxyy", &[1.0; 4]),
        {
            let mut c = cast("bool2", "z", &[0.0, 1.0]);
            c.nodes = r#""z": { "op": "combine", "in": { "y": "@_A.y" } },
                "t": { "op": "cast", "to": "bool2", "in": { "in": "z" } }"#
                .to_owned();
            c
        },
        // In the strict mode, half rounds to f16 and fixed to 1/256 steps within [-2, 2] (spec
        // section 7), element by element in a matrix; every input here is off both grids.
        cast("half", "@_A.x", &[f16(A[0] as f32 as f64)]).strict(),
        cast("half4", "@_A", &A.map(|x| f16(x as f32 as f64))).strict(),
        cast("fixed", "@_A.x", &[fixed(A[0])]).strict(),
        cast("fixed4", "@_B", &B.map(fixed)).strict(),
        cast("float4x4", "@_M", &M).target(Target::Matrix),
        cast("half4x4", "@_M", &M.map(|x| f16(x as f32 as f64)))
            .target(Target::Matrix)
            .strict(),
        cast("fixed4x4", "@_M2", &M2.map(fixed))
            .target(Target::Matrix)
            .strict(),
        constant("number", "0.35", None, &[0.35]),
        constant("array", "[0.1, -0.2, 0.3]", None, &[0.1, -0.2, 0.3]),
        constant("bool", "true", None, &[1.0]),
        constant("of type float", "2.5", Some("float"), &[2.5]),
        constant(
            "of type float3 (broadcast)",
            "2.5",
            Some("float3"),
            &[2.5; 3],
        ),
        constant("of type half", "0.1", Some("half"), &[f16(0.1)]).strict(),
        constant(
            "of type half2",
            "[0.1, 0.3]",
            Some("half2"),
            &[f16(0.1), f16(0.3)],
        )
        .strict(),
        constant("of type fixed", "0.3", Some("fixed"), &[fixed(0.3)]).strict(),
        constant(
            "of type fixed4",
            "[0.3, -1.7, 2.5, 0.01]",
            Some("fixed4"),
            &[fixed(0.3), fixed(-1.7), 2.0, fixed(0.01)],
        )
        .strict(),
        constant("of type int", "-7", Some("int"), &[-7.0]),
        constant(
            "of type int3",
            "[1, -2, 3]",
            Some("int3"),
            &[1.0, -2.0, 3.0],
        ),
        constant("of type bool", "false", Some("bool"), &[0.0]),
        constant("of type bool3", "true", Some("bool3"), &[1.0; 3]),
        constant("of type float3x3", "1.5", Some("float3x3"), &[1.5; 9]).target(Target::Matrix),
        constant("of type half2x2", "0.1", Some("half2x2"), &[f16(0.1); 4])
            .target(Target::Matrix)
            .strict(),
        constant(
            "of type fixed2x2",
            "0.3",
            Some("fixed2x2"),
            &[fixed(0.3); 4],
        )
        .target(Target::Matrix)
        .strict(),
        constant(
            "of type fixed2x2, clamped",
            "2.5",
            Some("fixed2x2"),
            &[2.0; 4],
        )
        .target(Target::Matrix)
        .strict(),
        case("property", r#""t": { "op": "property", "name": "_B" }"#, &B),
    ]
}

fn vector_cases() -> Vec<Case> {
    let swizzle = |mask: &str, input: &str, expect: &[f64]| {
        case(
            &format!("swizzle {mask}"),
            &format!(
                r#""t": {{ "op": "swizzle", "mask": "{mask}", "in": {{ "in": "{input}" }} }}"#
            ),
            expect,
        )
    };
    vec![
        swizzle("z", "@_A", &[A[2]]),
        swizzle("wx", "@_A", &[A[3], A[0]]),
        swizzle("yzx", "@_A", &[A[1], A[2], A[0]]),
        swizzle("wzyx", "@_A", &[A[3], A[2], A[1], A[0]]),
        swizzle("a", "@_B", &[B[3]]),
        swizzle("gr", "@_B", &[B[1], B[0]]),
        swizzle("bbg", "@_B", &[B[2], B[2], B[1]]),
        swizzle("argb", "@_B", &[B[3], B[0], B[1], B[2]]),
        // Matrices: zero-based _mRC and one-based _RC, row then column.
        swizzle("_m01", "@_M", &[M[1]]),
        swizzle("_m30_m12_m03", "@_M", &[M[12], M[6], M[3]]),
        swizzle("_21", "@_M", &[M[4]]),
        swizzle("_44_11_23_32", "@_M", &[M[15], M[0], M[6], M[9]]),
        // A reroute point passes its input on unchanged, of its type.
        case(
            "reroute",
            r#""t": { "op": "reroute", "in": { "in": "@_B" } }"#,
            &B,
        ),
        case(
            "split.y",
            r#""t": { "op": "split", "in": { "in": "@_A" } }"#,
            &[A[1]],
        )
        .port("y"),
        case(
            "split.w",
            r#""t": { "op": "split", "in": { "in": "@_B" } }"#,
            &[B[3]],
        )
        .port("w"),
        // The highest connected input sets the width; open ones below it are 0.
        case(
            "combine x, z",
            r#""t": { "op": "combine", "in": { "x": "@_A.y", "z": "@_B.w" } }"#,
            &[A[1], 0.0, B[3]],
        ),
        case(
            "combine y, w",
            r#""t": { "op": "combine", "in": { "y": "@_A.z", "w": "@_C.x" } }"#,
            &[0.0, A[2], 0.0, C[0]],
        ),
        case(
            "append",
            r#""t": { "op": "append", "in": { "a": "@_A.zx", "b": "@_B.w" } }"#,
            &[A[2], A[0], B[3]],
        ),
    ]
}

fn geometry_cases() -> Vec<Case> {
    let p = base();
    let (n, t, w) = (p.normal, xyz(p.tangent), p.tangent[3]);
    let v = normalize(p.view_dir);
    let eye = add(p.position, v);
    let view = view_rows(eye, p.position);
    let input = |op: &str, settings: &str, expect: &[f64]| {
        case(
            &format!("{op} {settings}"),
            &format!(r#""t": {{ "op": "{op}"{settings} }}"#),
            expect,
        )
    };
    let spaced =
        |op: &str, space: &str, expect: V3| input(op, &format!(r#", "space": "{space}""#), &expect);
    let pos = p.position;
    // At a probe the camera sits one unit along view_dir: view-space position and view
    // direction are (0, 0, -1) and (0, 0, 1) whatever the point. On a render from a camera off
    // every axis they vary per pixel: node `t` minus the view rotation (gluLookAt's rows, as
    // constants) of the world-space vector, plus 1/2, is 1/2 where `t` is right.
    let render_eye = [1.5, 1.0, 2.5];
    let in_view = |op: &str, world: &str| {
        let rows = view_rows(render_eye, [0.0; 3]);
        let row = |i: usize| format!("[{}, {}, {}]", rows[i][0], rows[i][1], rows[i][2]);
        case(
            &format!("{op} view on a render, camera off the axes"),
            &format!(
                r#""t": {{ "op": "{op}", "space": "view" }},
                "pw": {{ "op": "position", "space": "world" }},
                "eye": {{ "op": "camera_pos" }},
                {world},
                "rx": {{ "op": "dot", "in": {{ "a": {}, "b": "d" }} }},
                "ry": {{ "op": "dot", "in": {{ "a": {}, "b": "d" }} }},
                "rz": {{ "op": "dot", "in": {{ "a": {}, "b": "d" }} }},
                "r": {{ "op": "combine", "in": {{ "x": "rx", "y": "ry", "z": "rz" }} }},
                "e": {{ "op": "subtract", "in": {{ "a": "t", "b": "r" }} }},
                "c": {{ "op": "add", "in": {{ "a": "e", "b": 0.5 }} }},
                "out": {{ "op": "surface_output", "lighting": "unlit", "in": {{ "albedo": "c" }} }}"#,
                row(0),
                row(1),
                row(2)
            ),
            &[0.5, 0.5, 0.5, 1.0],
        )
        .target(Target::RenderOf { eye: render_eye })
        .tolerance(1e-9)
    };
    let view_pos = rotate(view, sub(pos, eye));
    vec![
        input("uv", "", &p.uv0),
        input("uv", r#", "set": 0"#, &p.uv0),
        input("uv", r#", "set": 1"#, &p.uv1),
        // The probe's object transform is the identity: object space is world space.
        spaced("position", "object", pos),
        spaced("position", "world", pos),
        input("position", "", &pos),
        spaced("position", "view", view_pos),
        in_view(
            "position",
            r#""d": { "op": "subtract", "in": { "a": "pw", "b": "eye" } }"#,
        ),
        spaced("position", "tangent", world_to_tangent(pos, n, t, w)),
        spaced("normal", "object", n),
        spaced("normal", "world", n),
        spaced("normal", "view", rotate(view, n)),
        spaced("normal", "tangent", [0.0, 0.0, 1.0]),
        spaced("tangent", "object", t),
        spaced("tangent", "world", t),
        spaced("tangent", "view", rotate(view, t)),
        spaced("tangent", "tangent", [1.0, 0.0, 0.0]),
        spaced("view_dir", "object", v),
        spaced("view_dir", "world", v),
        spaced("view_dir", "view", rotate(view, v)),
        in_view(
            "view_dir",
            r#""towards": { "op": "subtract", "in": { "a": "eye", "b": "pw" } },
            "d": { "op": "normalize", "in": { "in": "towards" } }"#,
        ),
        spaced(
            "view_dir",
            "tangent",
            normalize(world_to_tangent(v, n, t, w)),
        ),
        input("world_refl", "", &reflect(scale(v, -1.0), n)),
        case(
            "world_refl of a normal map (handedness -1)",
            r#""t": { "op": "world_refl", "in": { "normal": "@_Nts" } }"#,
            &reflect(scale(v, -1.0), tangent_to_world(N_TS, n, t, w)),
        ),
        input("vertex_color", "", &p.color),
        input("time", "", &[p.time]),
        input("light_dir", "", &normalize(p.light_dir)),
        input("light_color", "", &p.light_color),
        input("camera_pos", "", &eye),
    ]
}

fn texture_cases() -> Vec<Case> {
    let p = base();
    let flat = |srgb: bool| Texture::Flat(TextureData::new(2, 2, TEXELS.to_vec(), srgb));
    let t = texels_f64();
    let (u, v) = (p.uv0[0], p.uv0[1]);
    let srgb_texels = t.map(|c| {
        [
            srgb_decode(c[0]),
            srgb_decode(c[1]),
            srgb_decode(c[2]),
            c[3],
        ]
    });
    // Level 1 of the 2x2 texture: the mean of the four texels, stored as bytes (the texel sums
    // are multiples of 4, so the mean is exact).
    let level1: [f64; 4] = std::array::from_fn(|k| {
        let sum: u32 = TEXELS.iter().map(|t| t[k] as u32).sum();
        assert_eq!(sum % 4, 0);
        (sum / 4) as f64 / 255.0
    });
    let tiled = [0.25 * 1.5 + 0.1, 0.35 * -0.5 + 0.9];
    // A cubemap with 2x2 faces, each texel of each face its own colour.
    let face_texel = |face: usize, i: usize| -> [u8; 4] {
        [
            (face * 40 + i * 8) as u8,
            (250 - face * 30 - i * 5) as u8,
            (i * 60 + 7) as u8,
            255,
        ]
    };
    let cube = CubeData {
        faces: std::array::from_fn(|f| {
            TextureData::new(2, 2, (0..4).map(|i| face_texel(f, i)).collect(), false)
        }),
    };
    let texel = |f: usize, i: usize| face_texel(f, i).map(|b| b as f64 / 255.0).to_vec();
    let packed_props = |encoding: &str| format!(r#", "encoding": "{encoding}""#);
    let unpack_case = |encoding: Option<&str>, k: Option<f64>| {
        let setting = encoding.map_or(String::new(), packed_props);
        let scale = k.map_or(String::new(), |k| format!(r#", "scale": {k}"#));
        case(
            &format!("normal_unpack {encoding:?} scale {k:?}"),
            &format!(
                r#""t": {{ "op": "normal_unpack"{setting}, "in": {{ "packed": "@_Packed"{scale} }} }}"#
            ),
            &unpack(PACKED, encoding.unwrap_or("rgb"), k.unwrap_or(1.0)),
        )
    };
    vec![
        case(
            "texture_sample, bilinear between four distinct texels at uv0",
            r#""t": { "op": "texture_sample", "in": { "texture": "@_T" } }"#,
            &bilinear(t, u, v),
        )
        .port("rgba")
        .texture("_T", flat(false)),
        case(
            "texture_sample of an sRGB texture: decoded, then filtered",
            r#""t": { "op": "texture_sample", "in": { "texture": "@_Ts", "uv": [0.4, 0.7] } }"#,
            &bilinear(srgb_texels, 0.4, 0.7),
        )
        .port("rgba")
        .texture("_Ts", flat(true)),
        case(
            "texture_sample_lod at level 0.5: half level 0, half level 1",
            r#""t": { "op": "texture_sample_lod", "in": { "texture": "@_T", "uv": "uv1", "lod": 0.5 } },
            "uv1": { "op": "uv", "set": 1 }"#,
            &{
                let l0 = bilinear(t, 0.3, 0.7);
                v4(|k| 0.5 * l0[k] + 0.5 * level1[k])
            },
        )
        .probe(Probe {
            uv1: [0.3, 0.7],
            ..base()
        })
        .port("rgba")
        .texture("_T", flat(false)),
        case(
            "texture_sample_lod, default level 0",
            r#""t": { "op": "texture_sample_lod", "in": { "texture": "@_T" } }"#,
            &bilinear(t, u, v),
        )
        .port("rgba")
        .texture("_T", flat(false)),
        // -Z face: s = -x / |z|, t = -y / |z| (the Vulkan / WebGPU face table), so (0.5, -0.5, -1)
        // is the centre of texel (0, 1); +X face: s = -z / x, t = -y / x.
        case(
            "cube_sample -Z",
            r#""t": { "op": "cube_sample", "in": { "texture": "@_Cube", "dir": [0.5, -0.5, -1] } }"#,
            &texel(5, 2),
        )
        .port("rgba")
        .texture("_Cube", Texture::Cube(cube.clone())),
        case(
            "cube_sample +X",
            r#""t": { "op": "cube_sample", "in": { "texture": "@_Cube", "dir": [2, 1, -1] } }"#,
            &texel(0, 1),
        )
        .port("rgba")
        .texture("_Cube", Texture::Cube(cube)),
        unpack_case(None, None),
        unpack_case(Some("rgb"), Some(0.8)),
        unpack_case(Some("ag"), None),
        unpack_case(Some("ag"), Some(1.3)),
        unpack_case(Some("rg"), None),
        unpack_case(Some("rg"), Some(0.6)),
        {
            // Without the final normalize: rgb * 2 - 1 as it is (|n| = 0.83 here).
            let e = PACKED.map(|c| c * 2.0 - 1.0);
            case(
                "normal_unpack rgb unnormalized",
                r#""t": { "op": "normal_unpack", "method": "unnormalized", "in": { "packed": "@_Packed", "scale": 0.8 } }"#,
                &[e[0] * 0.8, e[1] * 0.8, e[2]],
            )
        },
        {
            // ag with x^2 + y^2 > 1 after the scale: z = 0 and the vector is longer than 1.
            let (x, y) = ((PACKED[3] * 2.0 - 1.0) * 2.5, (PACKED[1] * 2.0 - 1.0) * 2.5);
            assert!(x * x + y * y > 1.0);
            case(
                "normal_unpack ag unnormalized, x^2 + y^2 > 1",
                r#""t": { "op": "normal_unpack", "encoding": "ag", "method": "unnormalized", "in": { "packed": "@_Packed", "scale": 2.5 } }"#,
                &[x, y, 0.0],
            )
        },
        {
            let (x, y) = ((PACKED[0] * 2.0 - 1.0) * 0.6, (PACKED[1] * 2.0 - 1.0) * 0.6);
            case(
                "normal_unpack rg exact named",
                r#""t": { "op": "normal_unpack", "encoding": "rg", "method": "exact", "in": { "packed": "@_Packed", "scale": 0.6 } }"#,
                &[x, y, (1.0 - x * x - y * y).sqrt()],
            )
        },
        case(
            "tiling_offset",
            r#""t": { "op": "tiling_offset", "in": { "tiling": [1.5, -0.5], "offset": [0.1, 0.9] } }"#,
            &tiled,
        )
        .probe(Probe {
            uv0: [0.25, 0.35],
            ..base()
        }),
        case(
            "tiling_offset of uv set 1, default tiling and offset",
            r#""u": { "op": "uv", "set": 1 }, "t": { "op": "tiling_offset", "in": { "uv": "u" } }"#,
            &p.uv1,
        ),
        case(
            "texture_sample at tiling_offset uv (repeat addressing)",
            r#""to": { "op": "tiling_offset", "in": { "tiling": [2, 3], "offset": [0.05, -0.2] } },
            "t": { "op": "texture_sample", "in": { "texture": "@_T", "uv": "to" } }"#,
            // (0.6 * 2 + 0.05, 0.3 * 3 - 0.2) = (1.25, 0.7): repeat takes 0.25.
            &bilinear(t, 0.25, 0.7),
        )
        .port("rgba")
        .texture("_T", flat(false))
        .tolerance(1e-9),
    ]
}

fn lighting_cases() -> Vec<Case> {
    let p = base();
    let (n, l, v) = (p.normal, normalize(p.light_dir), normalize(p.view_dir));
    let ks = [0.8, 0.5, 0.3];
    let spec = |op: &str, method: Option<&str>, term: f64, shininess: f64| {
        assert!(term > 0.05 && term < 0.99, "{op}: {term} is not off-peak");
        let m = method.map_or(String::new(), |m| format!(r#", "method": "{m}""#));
        let s = pow_by(method.unwrap_or("exact"), term, shininess);
        case(
            &format!("{op} {method:?}"),
            &format!(
                r#""t": {{ "op": "{op}"{m}, "in": {{ "shininess": {shininess}, "k_specular": [0.8, 0.5, 0.3] }} }}"#
            ),
            &scale(cmul(p.light_color, ks), s),
        )
    };
    // `, "method": "blinn"` as a name's `, method blinn`.
    let label = |settings: &str| settings.replace(['"', ':'], "");
    let unit_lv = r#""k_specular": "k.xxx", "normal": [0, 0, 1], "light_dir": [0, 0, 1],
        "view_dir": [0, 0, 1], "light_color": [1, 1, 1], "shininess": 17.5"#;
    let per_vertex = |op: &str, settings: &str, inputs: &str| {
        case(
            &format!("{op}{} evaluated per vertex, inside a triangle", label(settings)),
            &format!(
                r#""p": {{ "op": "position", "space": "object" }},
                "len": {{ "op": "length", "in": {{ "in": "p" }} }},
                "k": {{ "op": "multiply", "in": {{ "a": "len", "b": 0.5 }} }},
                "t": {{ "op": "{op}", "evaluate": "vertex"{settings}, "in": {{ {inputs} }} }},
                "out": {{ "op": "surface_output", "lighting": "unlit", "in": {{ "albedo": "t" }} }}"#
            ),
            &[0.5, 0.5, 0.5, 1.0],
        )
        .target(Target::RenderOf {
            eye: Scene::default().eye,
        })
        .tolerance(1e-6)
    };
    // L + V = (1e-20, 0, 0), below the floor: rsqrt's H is (1e-20 * 2^63, 0, 0), neither unit
    // nor the zero vector of exact's guard; at an exponent of 1 (Phong's `blinn` takes 4n)
    // the term is N.H itself.
    let below_floor = |op: &str, method: &str, shininess: f64| {
        let nh = dot(n, [1e-20 * 2f64.powi(63), 0.0, 0.0]);
        assert!(nh > 0.01, "N.H = {nh}");
        case(
            &format!("{op}{} normalize rsqrt, H below the floor", label(method)),
            &format!(
                r#""t": {{ "op": "{op}"{method}, "normalize": "rsqrt", "in": {{ "light_dir": [0, 0, 1],
                  "view_dir": [1e-20, 0, -1], "light_color": [1, 1, 1], "shininess": {shininess} }} }}"#
            ),
            &[nh; 3],
        )
        .tolerance(1e-9)
    };
    // `auto` at tolerance 0 keeps exact, at 1 takes the cheapest method, exp2.
    let spec_auto = |op: &str, tolerance: u8, term: f64, shininess: f64| {
        let picks = if tolerance == 0 { "exact" } else { "exp2" };
        let s = pow_by(picks, term, shininess);
        case(
            &format!("{op} auto, tolerance {tolerance}"),
            &format!(
                r#""t": {{ "op": "{op}", "method": "auto", "tolerance": {tolerance}, "in": {{ "shininess": {shininess}, "k_specular": [0.8, 0.5, 0.3] }} }}"#
            ),
            &scale(cmul(p.light_color, ks), s),
        )
    };
    vec![
        case(
            "ambient",
            r#""t": { "op": "ambient", "in": { "k_ambient": [0.5, 0.8, 0.25] } }"#,
            &cmul(p.ambient, [0.5, 0.8, 0.25]),
        ),
        case(
            "ambient alone is I_a",
            r#""t": { "op": "ambient" }"#,
            &p.ambient,
        ),
        case(
            "lambert",
            r#""t": { "op": "lambert", "in": { "albedo": "@_C.xyz" } }"#,
            &scale(cmul(p.light_color, xyz(C)), lambert(n, l)),
        ),
        case(
            "lambert of given vectors",
            r#""nn": { "op": "normalize", "in": { "in": [0.6, -0.2, 0.7] } },
            "t": { "op": "lambert", "in": { "normal": "nn", "light_dir": [0, 0.6, 0.8], "light_color": [2, 1, 0.5] } }"#,
            &scale(
                [2.0, 1.0, 0.5],
                lambert(normalize([0.6, -0.2, 0.7]), [0.0, 0.6, 0.8]),
            ),
        ),
        spec_auto("phong", 0, phong(n, l, v), 17.5),
        spec_auto("phong", 1, phong(n, l, v), 17.5),
        spec_auto("blinn_phong", 0, blinn_phong(n, l, v), 17.5),
        spec_auto("blinn_phong", 1, blinn_phong(n, l, v), 17.5),
        // Between the two: at n = 17.5 exp2 is 0.27 / n = 0.015 off (docs/methods.md), Schlick
        // 0.2, so 0.005 keeps exact where any tolerance read as "some" would take exp2.
        {
            let s = phong(n, l, v).powf(17.5);
            case(
                "phong auto, tolerance 0.005",
                r#""t": { "op": "phong", "method": "auto", "tolerance": 0.005, "in": { "shininess": 17.5, "k_specular": [0.8, 0.5, 0.3] } }"#,
                &scale(cmul(p.light_color, ks), s),
            )
        },
        spec("phong", None, phong(n, l, v), 17.5),
        spec("phong", Some("exact"), phong(n, l, v), 6.0),
        spec("phong", Some("schlick"), phong(n, l, v), 17.5),
        spec("blinn_phong", None, blinn_phong(n, l, v), 17.5),
        spec("blinn_phong", Some("exact"), blinn_phong(n, l, v), 90.0),
        spec("blinn_phong", Some("schlick"), blinn_phong(n, l, v), 17.5),
        spec("phong", Some("exp2"), phong(n, l, v), 17.5),
        spec("blinn_phong", Some("exp2"), blinn_phong(n, l, v), 17.5),
        {
            // Phong's `blinn` stand-in: N.H with four times the exponent.
            let x = blinn_phong(n, l, v);
            case(
                "phong blinn: N.H^(4n)",
                r#""t": { "op": "phong", "method": "blinn", "normalize": "rsqrt", "in": { "shininess": 6, "k_specular": [0.8, 0.5, 0.3] } }"#,
                &scale(cmul(p.light_color, ks), x.powf(24.0)),
            )
        },
        case(
            "phong blinn, normalize exact",
            r#""t": { "op": "phong", "method": "blinn", "normalize": "exact", "in": { "shininess": 3 } }"#,
            &scale(p.light_color, blinn_phong(n, l, v).powf(12.0)),
        ),
        case(
            "blinn_phong normalize rsqrt",
            r#""t": { "op": "blinn_phong", "normalize": "rsqrt", "in": { "shininess": 17.5 } }"#,
            &scale(p.light_color, blinn_phong(n, l, v).powf(17.5)),
        ),
        below_floor("blinn_phong", "", 1.0),
        below_floor("phong", r#", "method": "blinn""#, 0.25),
        // Per vertex (Gouraud) on a render, where the methods part: k = |p| / 2 of the
        // object-space position is 1/2 at every vertex of the unit sphere, so the per-vertex
        // term interpolates to 1/2 everywhere; per fragment |p| < 1 inside each flat triangle
        // (the pixel sees 0.4977). Unit N, L and V make the light term 1.
        per_vertex(
            "lambert",
            "",
            r#""albedo": "k.xxx", "normal": [0, 0, 1], "light_dir": [0, 0, 1], "light_color": [1, 1, 1]"#,
        ),
        per_vertex("phong", "", unit_lv),
        per_vertex("blinn_phong", r#", "method": "schlick""#, unit_lv),
        case(
            "lambert evaluated per fragment (the default), said",
            r#""t": { "op": "lambert", "evaluate": "fragment", "in": { "albedo": "@_C.xyz" } }"#,
            &scale(cmul(p.light_color, xyz(C)), lambert(n, l)),
        ),
        case(
            "blinn_phong of a given normal, defaults (n = 32, k_specular = 1)",
            r#""t": { "op": "blinn_phong", "in": { "normal": "nm" } },
            "nm": { "op": "normalize", "in": { "in": [0.1, 0.2, 0.9] } }"#,
            &scale(
                p.light_color,
                blinn_phong(normalize([0.1, 0.2, 0.9]), l, v).powf(32.0),
            ),
        ),
        case(
            "phong with given light and view, default n = 32",
            r#""t": { "op": "phong", "in": { "light_dir": [0, 0.6, 0.8], "view_dir": [0.6, 0, 0.8], "light_color": [1, 2, 3] } }"#,
            &scale(
                [1.0, 2.0, 3.0],
                phong(n, [0.0, 0.6, 0.8], [0.6, 0.0, 0.8]).powf(32.0),
            ),
        ),
    ]
}

fn output_cases() -> Vec<Case> {
    let p = base();
    let (n, t, w) = (p.normal, xyz(p.tangent), p.tangent[3]);
    let surface = |n: V3| Surface {
        albedo: [0.8, 0.45, 0.2],
        emission: [0.05, 0.1, 0.02],
        specular: 0.3,
        gloss: 0.6,
        specular_color: [0.9, 0.7, 1.0],
        n,
    };
    let lit = |lighting: &str, method: Option<&str>, mapped: bool| {
        let s = surface(if mapped {
            tangent_to_world(N_TS, n, t, w)
        } else {
            n
        });
        let setting = method.map_or(String::new(), |m| format!(r#", "method": "{m}""#));
        let normal = if mapped { r#", "normal": "@_Nts""# } else { "" };
        let mut c = shade(lighting, method.unwrap_or("exact"), &s, &p).to_vec();
        c.push(0.45);
        case(
            &format!("surface_output {lighting} {method:?} normal mapped: {mapped}"),
            &format!(
                r#""out": {{ "op": "surface_output", "lighting": "{lighting}"{setting},
                  "in": {{ "albedo": [0.8, 0.45, 0.2], "emission": [0.05, 0.1, 0.02], "specular": 0.3,
                          "gloss": 0.6, "specular_color": [0.9, 0.7, 1], "alpha": 0.45{normal} }} }}"#
            ),
            &c,
        )
        .target(Target::Surface)
    };
    // `auto` at tolerance 0 keeps exact, at 1 takes the cheapest method, exp2; at 0.003 exact
    // again: at n = 0.3 * 128 = 38.4 exp2 is 0.27 / n = 0.007 off (docs/methods.md).
    let lit_auto = |tolerance: f64| {
        let picks = if tolerance < 0.007 { "exact" } else { "exp2" };
        let s = surface(n);
        let mut c = shade("blinn_phong", picks, &s, &p).to_vec();
        c.push(0.45);
        case(
            &format!("surface_output blinn_phong auto, tolerance {tolerance}"),
            &format!(
                r#""out": {{ "op": "surface_output", "lighting": "blinn_phong", "method": "auto", "tolerance": {tolerance},
                  "in": {{ "albedo": [0.8, 0.45, 0.2], "emission": [0.05, 0.1, 0.02], "specular": 0.3,
                          "gloss": 0.6, "specular_color": [0.9, 0.7, 1], "alpha": 0.45 }} }}"#
            ),
            &c,
        )
        .target(Target::Surface)
    };
    // Blending: an unlit colour over the background on a render.
    let bg = Scene::default().background;
    let blended = |blend: Option<&str>, clip: Option<f64>, alpha: f64, expect: [f64; 4]| {
        let b = blend.map_or(String::new(), |b| format!(r#", "blend": "{b}""#));
        let c = clip.map_or(String::new(), |c| format!(r#", "alpha_clip": {c}"#));
        case(
            &format!("surface_output blend {blend:?} alpha_clip {clip:?} alpha {alpha}"),
            &format!(
                r#""out": {{ "op": "surface_output", "lighting": "unlit"{b}{c},
                  "in": {{ "albedo": [0.7, 0.35, 0.15], "alpha": {alpha} }} }}"#
            ),
            &expect,
        )
        .target(Target::Render)
    };
    let src = [0.7, 0.35, 0.15];
    let over = |a: f64| {
        let c: [f64; 3] = std::array::from_fn(|i| src[i] * a + bg[i] * (1.0 - a));
        [c[0], c[1], c[2], a + bg[3] * (1.0 - a)]
    };
    let plus = |a: f64| {
        let c: [f64; 3] = std::array::from_fn(|i| (src[i] + bg[i]).min(1.0));
        [c[0], c[1], c[2], (a + bg[3]).min(1.0)]
    };
    let opaque = |a: f64| [src[0], src[1], src[2], a];
    let displaced = add(p.position, scale(n, 0.25 * p.time.sin()));
    vec![
        lit_auto(0.0),
        lit_auto(1.0),
        lit_auto(0.003),
        lit("unlit", None, false),
        // The default lighting is Blinn-Phong.
        {
            let mut c = lit("blinn_phong", None, false);
            c.nodes = c.nodes.replace(r#", "lighting": "blinn_phong""#, "");
            assert!(!c.nodes.contains("lighting"));
            c.name = "surface_output default lighting".to_owned();
            c
        },
        lit("lambert", None, false),
        lit("lambert", None, true),
        lit("phong", None, false),
        lit("phong", Some("exact"), true),
        lit("phong", Some("schlick"), true),
        lit("blinn_phong", None, false),
        lit("blinn_phong", Some("exact"), true),
        lit("blinn_phong", Some("schlick"), false),
        lit("blinn_phong", Some("schlick"), true),
        lit("phong", Some("exp2"), true),
        lit("blinn_phong", Some("exp2"), true),
        {
            // `normalize: rsqrt` for the mapped normal and H: the same values.
            let mut c = lit("blinn_phong", None, true);
            c.nodes = c.nodes.replace(
                r#""lighting": "blinn_phong""#,
                r#""lighting": "blinn_phong", "normalize": "rsqrt""#,
            );
            assert!(c.nodes.contains("rsqrt"));
            c.name = "surface_output normalize rsqrt".to_owned();
            c
        },
        // Per vertex (Gouraud): at one point the term equals its per-fragment value, so the
        // formula is the same; the images (`codegen/tests/vertex_terms.rs`) show the difference.
        {
            let mut c = lit("phong", None, false);
            c.nodes = c.nodes.replace(
                r#""lighting": "phong""#,
                r#""lighting": "phong", "evaluate": "vertex""#,
            );
            c.name = "surface_output phong evaluated per vertex, at one point".to_owned();
            c
        },
        {
            let mut c = lit("blinn_phong", Some("schlick"), false);
            c.nodes = c.nodes.replace(
                r#""lighting": "blinn_phong""#,
                r#""lighting": "blinn_phong", "evaluate": "fragment""#,
            );
            c.name = "surface_output evaluated per fragment (the default), said".to_owned();
            c
        },
        {
            // Defaults: albedo 0.5, specular 0.078125 (n = 10), gloss 1, specular colour 0.5.
            let s = Surface {
                albedo: [0.5; 3],
                emission: [0.0; 3],
                specular: 0.078125,
                gloss: 1.0,
                specular_color: [0.5; 3],
                n,
            };
            let mut c = shade("blinn_phong", "exact", &s, &p).to_vec();
            c.push(1.0);
            case(
                "surface_output defaults",
                r#""out": { "op": "surface_output" }"#,
                &c,
            )
            .target(Target::Surface)
        },
        blended(None, None, 0.4, opaque(0.4)),
        blended(Some("opaque"), None, 1.0, opaque(1.0)),
        blended(Some("alpha"), None, 0.4, over(0.4)),
        blended(Some("additive"), None, 0.4, plus(0.4)),
        // alpha_clip discards alpha below the threshold: the background stays.
        blended(Some("alpha"), Some(0.5), 0.4, bg),
        blended(Some("alpha"), Some(0.3), 0.4, over(0.4)),
        blended(Some("opaque"), Some(0.0), 0.0, opaque(0.0)),
        blended(Some("opaque"), Some(1.0), 0.99, bg),
        blended(Some("opaque"), Some(1.0), 1.0, opaque(1.0)),
        case(
            "vertex_output position",
            r#""d": { "op": "multiply", "in": { "a": "nrm", "b": "k" } },
            "nrm": { "op": "normal", "space": "object" },
            "s": { "op": "sin", "in": { "in": "tm" } }, "tm": { "op": "time" },
            "k": { "op": "multiply", "in": { "a": "s", "b": 0.25 } },
            "p": { "op": "add", "in": { "a": "pos", "b": "d" } },
            "pos": { "op": "position", "space": "object" },
            "out": { "op": "vertex_output", "in": { "position": "p" } },
            "surf": { "op": "surface_output", "lighting": "unlit" }"#,
            &displaced,
        )
        .target(Target::VertexPosition),
        case(
            "vertex_output normal",
            r#""out": { "op": "vertex_output", "in": { "normal": "@_Nts" } },
            "surf": { "op": "surface_output", "lighting": "unlit" }"#,
            &N_TS,
        )
        .target(Target::VertexNormal),
    ]
}

/// ddx, ddy and fwidth on a quad: fine derivatives, x within a row, y within a column.
fn derivative_cases() -> Vec<Case> {
    let uvs = [[0.1, 0.2], [0.35, 0.15], [0.05, 0.6], [0.5, 0.7]];
    // f(uv) = uv * uv, so the derivatives differ per row and column.
    let f = |l: usize| [uvs[l][0] * uvs[l][0], uvs[l][1] * uvs[l][1]];
    let d = |a: usize, b: usize| [f(b)[0] - f(a)[0], f(b)[1] - f(a)[1]];
    let quad = |op: &str, lane: usize, expect: [f64; 2]| {
        case(
            &format!("{op} lane {lane}"),
            &format!(
                r#""sq": {{ "op": "multiply", "in": {{ "a": "u", "b": "u" }} }}, "u": {{ "op": "uv" }},
                "t": {{ "op": "{op}", "in": {{ "in": "sq" }} }}"#
            ),
            &expect,
        )
        .target(Target::Quad { uvs, lane })
    };
    let abs_sum = |x: [f64; 2], y: [f64; 2]| [x[0].abs() + y[0].abs(), x[1].abs() + y[1].abs()];
    let sampled = |lane: usize, dx: [f64; 2], dy: [f64; 2]| {
        case(
            &format!("texture_sample's implicit level: the derivatives of its uv, lane {lane}"),
            r#""sq": { "op": "multiply", "in": { "a": "u", "b": "u" } }, "u": { "op": "uv" },
            "t": { "op": "texture_sample", "in": { "texture": "@_T", "uv": "sq" } }"#,
            &[dx[0], dx[1], dy[0], dy[1]],
        )
        .target(Target::Quad { uvs, lane })
    };
    vec![
        sampled(0, d(0, 1), d(0, 2)),
        sampled(3, d(2, 3), d(1, 3)),
        quad("ddx", 0, d(0, 1)),
        quad("ddx", 3, d(2, 3)),
        quad("ddy", 1, d(1, 3)),
        quad("ddy", 2, d(0, 2)),
        quad("fwidth", 0, abs_sum(d(0, 1), d(0, 2))),
        quad("fwidth", 3, abs_sum(d(2, 3), d(1, 3))),
    ]
}

pub fn cases() -> Vec<Case> {
    [
        math_cases(),
        conversion_cases(),
        vector_cases(),
        geometry_cases(),
        texture_cases(),
        lighting_cases(),
        output_cases(),
        derivative_cases(),
    ]
    .concat()
}
