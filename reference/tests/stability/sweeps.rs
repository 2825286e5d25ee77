//! Sweeps into each method's failure region (spec section 9, `docs/methods.md`): the inputs
//! where a method breaks, each point with two values computed here in f64, never by catalog or
//! evaluator code: what the method computes by its documented definition (guards included) and
//! the exact value, with the method's documented error bound against the exact value where the
//! point is on the method's domain. Shared by `reference/tests/stability.rs` (the reference
//! evaluator, emulating each precision) and `preview/tests/stability.rs` (GPU probes read back
//! as floats).
#![allow(dead_code)]

use matgraph_graph::eval::Precision;
use matgraph_reference::Probe;

type V3 = [f64; 3];

fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn scale(a: V3, k: f64) -> V3 {
    a.map(|x| x * k)
}

fn f32r(x: f64) -> f64 {
    x as f32 as f64
}

fn unit(a: V3) -> V3 {
    scale(a, 1.0 / dot(a, a).sqrt())
}

/// The smallest normal f32 and f16: the floor of the normalize and rsqrt guards.
pub const TINY_F32: f64 = f32::MIN_POSITIVE as f64;
pub const TINY_F16: f64 = 6.103_515_625e-5;

/// Round to the nearest f16 (the inputs of half sweeps are chosen representable, so the
/// formulas see what the GPU sees).
pub fn f16(x: f64) -> f64 {
    half::f16::from_f64(x).to_f64()
}

/// x^n with pow's guard: a base <= 0 gives 0 for n > 0 and 1 otherwise (0^0 = 1).
pub fn pow_exact(x: f64, n: f64) -> f64 {
    if x > 0.0 {
        x.powf(n)
    } else if n > 0.0 {
        0.0
    } else {
        1.0
    }
}

/// Each pow method by its documented definition.
pub fn pow_method(method: &str, x: f64, n: f64) -> f64 {
    match method {
        // On its domain only: x clamped to [0, 1], n to n >= 0.
        "schlick" => {
            let (x, n) = (x.clamp(0.0, 1.0), n.max(0.0));
            let d = n * (1.0 - x) + x;
            if d == 0.0 { 1.0 } else { x / d }
        }
        "exp2" => (n * (x - 1.0)).min(0.0).exp(),
        _ => pow_exact(x, n),
    }
}

/// The documented error bound of a pow method against x^n on its domain (x in [0, 1], n >= 0):
/// Schlick 0.21 for n >= 1 (its lobe is wider: 0.204 as n grows), the exp2 form 0.37 / n for
/// n >= 1 (tending to 0.271 / n); below n = 1 both approach 1 (at bases near 0).
pub fn pow_bound(method: &str, n: f64) -> f64 {
    match method {
        "schlick" if n >= 1.0 => 0.21,
        "schlick" => 1.0,
        "exp2" if n >= 1.0 => 0.37 / n,
        "exp2" => 1.0,
        _ => 0.0,
    }
}

/// Normalize by method: both divide by sqrt(max(|v|^2, floor)) (the zero vector stays 0, a
/// vector below the floor comes out shorter than 1); `exact` takes the length in f32 whatever
/// the vector's precision, so its floor is f32's, `rsqrt` uses `tiny`, its precision's.
pub fn normalize_method(method: &str, v: V3, tiny: f64) -> V3 {
    let d = dot(v, v);
    scale(v, 1.0 / d.max(normalize_floor(method, tiny)).sqrt())
}

/// The floor of `normalize_method`.
pub fn normalize_floor(method: &str, tiny: f64) -> f64 {
    if method == "rsqrt" { tiny } else { TINY_F32 }
}

/// The dielectric Fresnel equations by Snell's law (unpolarised), N.V clamped to [0, 1].
pub fn fresnel_exact(f0: f64, c: f64) -> f64 {
    let c = c.clamp(0.0, 1.0);
    if f0 <= 0.0 {
        return 0.0;
    }
    if f0 >= 1.0 {
        return 1.0;
    }
    let eta = (1.0 + f0.sqrt()) / (1.0 - f0.sqrt());
    let st = (1.0 - c * c).sqrt() / eta;
    let ct = (1.0 - st * st).sqrt();
    let rs = (c - eta * ct) / (c + eta * ct);
    let rp = (eta * c - ct) / (eta * c + ct);
    0.5 * (rs * rs + rp * rp)
}

pub fn fresnel_schlick(f0: f64, c: f64) -> f64 {
    f0 + (1.0 - f0) * (1.0 - c.clamp(0.0, 1.0)).powi(5)
}

/// Schlick's Fresnel against the exact one, for dielectric F0 from 0.02 to 0.1 (water 0.02,
/// glass 0.04): 0.061 (at F0 0.02); above, up to 0.5 (F0 0.95). Below 0.02 none: the exact
/// reflectance falls to 0 as the index of refraction tends to 1, Schlick's keeps 1 at grazing.
pub fn fresnel_bound(f0: f64) -> Option<f64> {
    if f0 < 0.019 {
        None
    } else if f0 <= 0.1 {
        Some(0.061)
    } else {
        Some(0.5)
    }
}

/// One point of a sweep.
#[derive(Clone, Debug)]
pub struct Point {
    pub label: String,
    /// Property values (and, for surface sweeps, the shading point).
    pub probe: Probe,
    /// What the method computes here by its definition.
    pub method: Vec<f64>,
    /// The exact value.
    pub exact: Vec<f64>,
    /// The method's documented error against `exact` here; None off the method's domain (the
    /// point only has to stay finite and follow the method's definition).
    pub bound: Option<f64>,
    /// How far an evaluator may be from `method` here by rounding alone (the precision's
    /// rounding, amplified by the exponent where a rounded base is raised to it).
    pub tolerance: f64,
}

/// Rounding tolerance: relative `rel` of the value (at least of 1), amplified by `amp`.
pub fn rounding(f16_on: bool, value: f64, amp: f64) -> f64 {
    let rel = if f16_on { 4e-3 } else { 2e-5 };
    rel * value.abs().max(1.0) * (1.0 + amp)
}

/// Round to what the uniform holds: f32, or f16 for a half property.
fn stored(f16_on: bool, x: f64) -> f64 {
    if f16_on { f16(x) } else { x as f32 as f64 }
}

/// What a sweep reads: node `t`'s output, or the surface colour and alpha.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Target {
    Node,
    Color,
}

#[derive(Clone, Debug)]
pub struct Sweep {
    pub name: String,
    pub document: String,
    pub target: Target,
    pub precision: Precision,
    /// Half and fixed in f16 where the adapter has shader-f16.
    pub f16: bool,
    pub points: Vec<Point>,
    /// A document that must give the same values at every point (surface sweeps, which have no
    /// formula here).
    pub same_as: Option<String>,
}

fn document(props: &str, nodes: &str, target: Target) -> String {
    let sink = match target {
        Target::Node => {
            r#", "sink": { "op": "cast", "to": "float", "in": { "in": "t" } },
            "out": { "op": "surface_output", "lighting": "unlit", "in": { "alpha": "sink" } }"#
        }
        Target::Color => "",
    };
    format!(r#"{{ "matgraph": 1, "properties": {{ {props} }}, "nodes": {{ {nodes}{sink} }} }}"#)
}

fn probe_with(props: &[(&str, Vec<f64>)]) -> Probe {
    Probe {
        properties: props
            .iter()
            .map(|(n, v)| (n.to_string(), v.clone()))
            .collect(),
        ..Probe::default()
    }
}

fn point(
    label: String,
    probe: Probe,
    method: Vec<f64>,
    exact: Vec<f64>,
    bound: Option<f64>,
    tolerance: f64,
) -> Point {
    Point {
        label,
        probe,
        method,
        exact,
        bound,
        tolerance,
    }
}

/// pow over negative bases, 0^0, bases at and above 1, exponents from 0 to 10^4 (in half too).
fn pow_sweeps() -> Vec<Sweep> {
    let bases = [
        -1.0,
        -0.5,
        -1e-3,
        0.0,
        1e-3,
        0.1,
        0.5,
        0.75,
        0.9,
        0.99951171875,
        1.0,
        1.5,
    ];
    let exponents = [
        0.0, 1e-3, 0.5, 1.0, 4.0, 32.0, 128.0, 1000.0, 10000.0, -1.0, -4.0,
    ];
    let mut out = Vec::new();
    for method in ["exact", "schlick", "exp2"] {
        for (ty, f16_on) in [("float", false), ("half", true)] {
            let round = |x: f64| stored(f16_on, x);
            let mut points = Vec::new();
            for &x in &bases {
                for &n in &exponents {
                    let (x, n) = (round(x), round(n));
                    let on_domain = (0.0..=1.0).contains(&x) && n >= 0.0;
                    // Outside the domain a base above 1 and a negative exponent are out of
                    // every approximation's reach; the exact method must still be exact there
                    // (where the value fits the type).
                    let exact = pow_exact(x, n);
                    let bound = if on_domain || method == "exact" {
                        Some(pow_bound(method, n))
                    } else {
                        None
                    };
                    if method == "exact" && exact > if f16_on { 60000.0 } else { 1e30 } {
                        continue;
                    }
                    let value = pow_method(method, x, n);
                    // pow's exp2(n log2 x): the rounding of log2 x is amplified by |n log2 x|.
                    let amp = if x > 0.0 { (n * x.log2()).abs() } else { 0.0 };
                    points.push(point(
                        format!("pow({x}, {n})"),
                        probe_with(&[("_X", vec![x]), ("_N", vec![n])]),
                        vec![value],
                        vec![exact],
                        bound,
                        rounding(f16_on, value, amp),
                    ));
                }
            }
            out.push(Sweep {
                name: format!("pow {method} {ty}"),
                document: document(
                    &format!(
                        r#""_X": {{ "type": "{ty}", "default": 0.5 }}, "_N": {{ "type": "{ty}", "default": 2 }}"#
                    ),
                    &format!(
                        r#""t": {{ "op": "pow", "method": "{method}", "in": {{ "a": "@_X", "b": "@_N" }} }}"#
                    ),
                    Target::Node,
                ),
                target: Target::Node,
                precision: Precision::Declared,
                f16: f16_on,
                points,
                same_as: None,
            });
        }
    }
    out
}

const LIGHT_PROPS: &str = r#""_N": { "type": "float3", "default": [0, 0, 1] },
    "_L": { "type": "float3", "default": [0, 0, 1] },
    "_V": { "type": "float3", "default": [0, 0, 1] },
    "_S": { "type": "float", "default": 32 }"#;

/// Phong and Blinn-Phong (every method, both normalize methods) where R.V < 0, where L = -V
/// (H = 0) and next to it, at exponent 0 and up to 10^4, at grazing light and on back faces
/// (N.V < 0).
fn specular_sweeps() -> Vec<Sweep> {
    let n = [0.0, 0.0, 1.0];
    let l0 = unit([0.6, 0.0, 0.8]);
    let mut geometry: Vec<(String, V3, V3, V3)> = Vec::new();
    // R = reflect(-L, N) = (-0.6, 0, 0.8); V at angles to it: R.V from 1 down to -1.
    for deg in [0.0, 30.0, 89.9, 90.0, 120.0, 180.0f64] {
        let r = [-l0[0], 0.0, l0[2]];
        let a = deg.to_radians();
        // Rotate R about the y axis.
        let v = [
            r[0] * a.cos() + r[2] * a.sin(),
            0.0,
            -r[0] * a.sin() + r[2] * a.cos(),
        ];
        geometry.push((format!("R.V = cos {deg} deg"), n, l0, v));
    }
    geometry.push(("L = -V (H = 0)".into(), n, l0, scale(l0, -1.0)));
    geometry.push((
        "L = -V + 1e-4 (H tiny)".into(),
        n,
        l0,
        add(scale(l0, -1.0), [0.0, 1e-4, 0.0]),
    ));
    geometry.push((
        "L = -V + 1e-20 (H below the normalize floor)".into(),
        n,
        l0,
        add(scale(l0, -1.0), [0.0, 1e-20, 0.0]),
    ));
    geometry.push((
        "grazing light (N.L = 0)".into(),
        n,
        [1.0, 0.0, 0.0],
        unit([-0.3, 0.2, 0.9]),
    ));
    geometry.push(("back face (N.V < 0)".into(), n, l0, unit([-0.6, 0.1, -0.5])));
    geometry.push(("zero normal".into(), [0.0; 3], l0, unit([-0.5, 0.0, 0.8])));
    let shininess = [0.0, 1.0, 32.0, 1000.0, 10000.0];
    let mut out = Vec::new();
    let cases: &[(&str, &[&str])] = &[
        ("phong", &["exact", "schlick", "exp2", "blinn"]),
        ("blinn_phong", &["exact", "schlick", "exp2"]),
    ];
    for &(op, methods) in cases {
        for &method in methods {
            for normalize in ["exact", "rsqrt"] {
                if op == "phong" && method != "blinn" && normalize == "rsqrt" {
                    continue; // Phong's R.V normalises nothing.
                }
                let mut points = Vec::new();
                for (label, n, l, v) in &geometry {
                    let (n, l, v) = (&n.map(f32r), &l.map(f32r), &v.map(f32r));
                    for &s in &shininess {
                        let blinn_x = |norm: &str| {
                            let h = normalize_method(norm, add(*l, *v), TINY_F32);
                            dot(*n, h).max(0.0)
                        };
                        let phong_x = {
                            let r = add(scale(*l, -1.0), scale(*n, 2.0 * dot(*n, *l)));
                            dot(r, *v).max(0.0)
                        };
                        let (exact, value, bound) = match (op, method) {
                            ("phong", "blinn") => (
                                pow_exact(phong_x, s),
                                pow_exact(blinn_x(normalize), 4.0 * s),
                                // A different lobe: equal at the peak only; no bound.
                                None,
                            ),
                            ("phong", m) => (
                                pow_exact(phong_x, s),
                                pow_method(m, phong_x, s),
                                Some(pow_bound(m, s)),
                            ),
                            (_, m) => {
                                let x_exact = blinn_x("exact");
                                let x = blinn_x(normalize);
                                // rsqrt shortens H only below the f32 floor (|H| < 1.1e-19).
                                let b = if x == x_exact {
                                    Some(pow_bound(m, s))
                                } else {
                                    None
                                };
                                (pow_exact(x_exact, s), pow_method(m, x, s), b)
                            }
                        };
                        // The term is computed in f32 (dot, reflect, normalize): its rounding
                        // is amplified by the exponent.
                        let tol = rounding(false, value, 4.0 * s * 8.0);
                        points.push(point(
                            format!("{label}, n = {s}"),
                            probe_with(&[
                                ("_N", n.to_vec()),
                                ("_L", l.to_vec()),
                                ("_V", v.to_vec()),
                                ("_S", vec![s]),
                            ]),
                            vec![value; 3],
                            vec![exact; 3],
                            bound,
                            tol,
                        ));
                    }
                }
                out.push(Sweep {
                    name: format!("{op} method {method} normalize {normalize}"),
                    document: document(
                        LIGHT_PROPS,
                        &format!(
                            r#""t": {{ "op": "{op}", "method": "{method}", "normalize": "{normalize}",
                              "in": {{ "normal": "@_N", "light_dir": "@_L", "view_dir": "@_V",
                                      "light_color": [1, 1, 1], "shininess": "@_S" }} }}"#
                        ),
                        Target::Node,
                    ),
                    target: Target::Node,
                    precision: Precision::Declared,
                    f16: false,
                    points,
                    same_as: None,
                });
            }
        }
    }
    out
}

/// normalize (both methods, float and half) of the zero vector, of vectors below and at the
/// guard's floor, and of long ones.
fn normalize_sweeps() -> Vec<Sweep> {
    let mut out = Vec::new();
    for method in ["exact", "rsqrt"] {
        for (ty, f16_on) in [("float3", false), ("half3", true)] {
            let tiny = if f16_on { TINY_F16 } else { TINY_F32 };
            let lengths: &[f64] = if f16_on {
                &[
                    0.0, 1e-3, 7e-3, 8e-3, 1e-2, 0.5, 1.0, 100.0, 250.0, 300.0, 1000.0,
                ]
            } else {
                &[0.0, 1e-30, 1e-19, 1e-18, 1e-3, 1.0, 1e3, 1e18]
            };
            let dir = unit([0.36, -0.48, 0.8]);
            let mut points = Vec::new();
            for &len in lengths {
                let round = |x: f64| if f16_on { f16(x) } else { x as f32 as f64 };
                let v = scale(dir, len).map(round);
                let d = dot(v, v);
                let value = normalize_method(method, v, tiny);
                let exact = if d == 0.0 { [0.0; 3] } else { unit(v) };
                // Below the floor both methods give a vector shorter than 1 (exact's floor is
                // f32's, so no nonzero half vector is below it). In half, rsqrt's dot(v, v) overflows from |v| = 256 and
                // gives 0 (exact takes the length in f32). Documented, not bounded.
                let overflows = f16_on && d >= 65520.0;
                let value = if method == "rsqrt" && overflows {
                    [0.0; 3]
                } else {
                    value
                };
                let bound =
                    if d > normalize_floor(method, tiny) && !(method == "rsqrt" && overflows) {
                        Some(0.0)
                    } else {
                        None
                    };
                points.push(point(
                    format!("|v| = {len}"),
                    probe_with(&[("_V", v.to_vec())]),
                    value.to_vec(),
                    exact.to_vec(),
                    bound,
                    rounding(f16_on, 1.0, 2.0),
                ));
            }
            out.push(Sweep {
                name: format!("normalize {method} {ty}"),
                document: document(
                    &format!(r#""_V": {{ "type": "{ty}", "default": [0, 0, 1] }}"#),
                    &format!(
                        r#""t": {{ "op": "normalize", "method": "{method}", "in": {{ "in": "@_V" }} }}"#
                    ),
                    Target::Node,
                ),
                target: Target::Node,
                precision: Precision::Declared,
                f16: f16_on,
                points,
                same_as: None,
            });
        }
    }
    out
}

/// fresnel (both methods) at grazing view (N.V = 0), at normal incidence, on back faces
/// (N.V < 0), from F0 = 0 to F0 = 1.
fn fresnel_sweeps() -> Vec<Sweep> {
    let mut out = Vec::new();
    for method in ["schlick", "exact"] {
        for (ty, f16_on) in [("float", false), ("half", true)] {
            let mut points = Vec::new();
            for f0 in [0.0, 0.02, 0.04, 0.5, 0.98, 1.0] {
                for c in [-0.5, 0.0, 1e-4, 0.1, 0.5, 0.9, 1.0] {
                    let f0 = if f16_on { f16(f0) } else { f0 };
                    let exact = fresnel_exact(f0, c);
                    let value = if method == "exact" {
                        exact
                    } else {
                        fresnel_schlick(f0, c)
                    };
                    // In half the k = 1 / eta floor (the smallest normal half, 6.1e-5) is not
                    // small against N.V below 0.01: at F0 = 1 the value drops towards 1/2 there.
                    let half_floor = f16_on && f0 > 0.99 && c < 0.01;
                    let bound = if method == "exact" {
                        (!half_floor).then_some(0.0)
                    } else {
                        fresnel_bound(f0)
                    };
                    let value = if half_floor { Vec::new() } else { vec![value] };
                    // The view direction at angle acos(c) to N = +z.
                    let v = [(1.0 - c * c).sqrt(), 0.0, c];
                    points.push(point(
                        format!("F0 = {f0}, N.V = {c}"),
                        probe_with(&[("_F0", vec![f0]), ("_V", v.to_vec())]),
                        value,
                        vec![exact],
                        bound,
                        // Some twenty operations (exact), the view vector in f32.
                        rounding(f16_on, 1.0, 8.0),
                    ));
                }
            }
            out.push(Sweep {
                name: format!("fresnel {method} {ty}"),
                document: document(
                    &format!(
                        r#""_F0": {{ "type": "{ty}", "default": 0.04 }}, "_V": {{ "type": "float3", "default": [0, 0, 1] }}"#
                    ),
                    &format!(
                        r#""t": {{ "op": "fresnel", "method": "{method}", "in": {{ "f0": "@_F0", "normal": [0, 0, 1], "view_dir": "@_V" }} }}"#
                    ),
                    Target::Node,
                ),
                target: Target::Node,
                precision: Precision::Declared,
                f16: f16_on,
                points,
                same_as: None,
            });
        }
    }
    out
}

/// normal_unpack (both methods, every encoding) of the all-0.5 texel (the zero normal), of
/// texels with x^2 + y^2 > 1, and of a scale that pushes x^2 + y^2 past 1.
fn unpack_sweeps() -> Vec<Sweep> {
    let texels: &[[f64; 4]] = &[
        [0.5, 0.5, 0.5, 0.5],
        [1.0, 1.0, 0.5, 1.0],
        [1.0, 1.0, 1.0, 1.0],
        [0.0, 0.0, 0.0, 0.0],
        [0.9, 0.2, 0.6, 0.7],
        [0.5, 0.5, 1.0, 0.5],
    ];
    let mut out = Vec::new();
    for method in ["exact", "unnormalized"] {
        for encoding in ["rgb", "ag", "rg"] {
            let mut points = Vec::new();
            for t in texels {
                for k in [1.0, 2.5] {
                    let e = |c: f64| c * 2.0 - 1.0;
                    let raw = match encoding {
                        "rgb" => [e(t[0]) * k, e(t[1]) * k, e(t[2])],
                        _ => {
                            let (x, y) = if encoding == "ag" {
                                (e(t[3]) * k, e(t[1]) * k)
                            } else {
                                (e(t[0]) * k, e(t[1]) * k)
                            };
                            [x, y, (1.0 - x * x - y * y).clamp(0.0, 1.0).sqrt()]
                        }
                    };
                    let d = dot(raw, raw);
                    let exact = if d <= TINY_F32 { [0.0; 3] } else { unit(raw) };
                    let value = if method == "exact" { exact } else { raw };
                    points.push(point(
                        format!("texel {t:?} scale {k}"),
                        probe_with(&[("_Packed", t.to_vec()), ("_K", vec![k])]),
                        value.to_vec(),
                        exact.to_vec(),
                        // Unnormalized is off by |raw| - 1: documented, not bounded.
                        if method == "exact" { Some(0.0) } else { None },
                        // z = sqrt(1 - x^2 - y^2) at x^2 + y^2 = 1: sqrt of the f32 rounding.
                        if encoding == "rgb" { 1e-4 } else { 5e-4 },
                    ));
                }
            }
            out.push(Sweep {
                name: format!("normal_unpack {encoding} {method}"),
                document: document(
                    r#""_Packed": { "type": "float4", "default": [0.5, 0.5, 1, 0.5] }, "_K": { "type": "float", "default": 1 }"#,
                    &format!(
                        r#""t": {{ "op": "normal_unpack", "encoding": "{encoding}", "method": "{method}", "in": {{ "packed": "@_Packed", "scale": "@_K" }} }}"#
                    ),
                    Target::Node,
                ),
                target: Target::Node,
                precision: Precision::Declared,
                f16: false,
                points,
                same_as: None,
            });
        }
    }
    out
}

/// The seed's normal-mapped Blinn-Phong (`surface_output`, every method) with the zero normal
/// of the all-0.5 texel, texels with x^2 + y^2 > 1, grazing light and back faces. The colour is
/// only required to be finite and to agree between the evaluators; the unnormalized unpack must
/// give the same colour as the exact one here (surface_output normalises after the transform).
pub fn surface_sweeps() -> Vec<Sweep> {
    let mut geometry: Vec<(&str, Probe)> = Vec::new();
    let base = Probe {
        position: [0.2, -0.1, 0.4],
        normal: unit([0.1, 0.2, 0.95]),
        tangent: [1.0, 0.0, -0.1, 1.0],
        view_dir: unit([0.3, -0.2, 0.9]),
        light_dir: unit([-0.4, 0.3, 0.85]),
        light_color: [1.0, 0.9, 0.8],
        ambient: [0.1, 0.1, 0.1],
        ..Probe::default()
    };
    geometry.push(("front", base.clone()));
    geometry.push((
        "grazing light",
        Probe {
            light_dir: unit([1.0, 0.0, -0.1]),
            ..base.clone()
        },
    ));
    geometry.push((
        "back face",
        Probe {
            view_dir: unit([0.2, 0.1, -0.9]),
            ..base.clone()
        },
    ));
    geometry.push((
        "L = -V",
        Probe {
            light_dir: scale(base.view_dir, -1.0),
            ..base.clone()
        },
    ));
    let texels: &[[f64; 4]] = &[
        [0.5, 0.5, 0.5, 0.5],
        [1.0, 1.0, 0.5, 1.0],
        [0.55, 0.45, 0.95, 0.6],
    ];
    // (lighting, method, normalize, unpack method, encoding): every pow method per lighting
    // model, then the normalize and unpack methods on the seed's normal-mapped Blinn-Phong.
    let mut combos: Vec<(&str, &str, &str, &str, &str)> = Vec::new();
    for lighting in ["phong", "blinn_phong"] {
        for method in ["exact", "schlick", "exp2"] {
            combos.push((lighting, method, "exact", "exact", "rgb"));
        }
        combos.push((lighting, "exact", "rsqrt", "exact", "rgb"));
    }
    for encoding in ["rgb", "ag"] {
        combos.push(("blinn_phong", "exact", "exact", "unnormalized", encoding));
    }
    combos.push(("blinn_phong", "exact", "exact", "exact", "ag"));
    let mut out = Vec::new();
    for (lighting, method, normalize, unpack, encoding) in combos {
        let mut points = Vec::new();
        for (label, g) in &geometry {
            for t in texels {
                for spec in [0.0, 0.25] {
                    let mut probe = g.clone();
                    probe.properties =
                        vec![("_Packed".into(), t.to_vec()), ("_Spec".into(), vec![spec])];
                    points.push(point(
                        format!("{label}, texel {t:?}, specular {spec}"),
                        probe,
                        Vec::new(),
                        Vec::new(),
                        None,
                        rounding(true, 2.0, 32.0),
                    ));
                }
            }
        }
        let doc = |unpack: &str| {
            document(
                r#""_Packed": { "type": "float4", "default": [0.5, 0.5, 1, 0.5] },
                   "_Spec": { "type": "half", "default": 0.25 }"#,
                &format!(
                    r#""nm": {{ "op": "normal_unpack", "encoding": "{encoding}", "method": "{unpack}", "in": {{ "packed": "@_Packed" }} }},
                    "out": {{ "op": "surface_output", "lighting": "{lighting}", "method": "{method}", "normalize": "{normalize}",
                             "in": {{ "normal": "nm", "specular": "@_Spec", "albedo": [0.6, 0.5, 0.4], "specular_color": [1, 1, 1] }} }}"#
                ),
                Target::Color,
            )
        };
        out.push(Sweep {
            name: format!(
                "surface_output {lighting} method {method} normalize {normalize}, normal_unpack {encoding} {unpack}"
            ),
            document: doc(unpack),
            target: Target::Color,
            precision: Precision::Declared,
            f16: true,
            points,
            same_as: (unpack == "unnormalized").then(|| doc("exact")),
        });
    }
    out
}

/// Strict mode with fixed values above 2: HDR light colours through fixed properties and fixed
/// arithmetic that leaves [-2, 2]. Expected: the strict fixed of spec section 7 (clamped to
/// [-2, 2], steps of 1/256) at every fixed value, float arithmetic unclamped.
fn strict_sweeps() -> Vec<Sweep> {
    let fixed = |x: f64| (x.clamp(-2.0, 2.0) * 256.0).round() / 256.0;
    let mut points = Vec::new();
    for tint in [0.5, 1.9, 2.0, 2.5, 3.0, 100.0, -3.0] {
        for light in [1.0, 4.0, 16.0] {
            // t = (tint * tint, fixed) * (light, float): the fixed square clamps first.
            let sq = fixed(fixed(tint) * fixed(tint));
            let v = sq * light;
            points.push(point(
                format!("tint {tint}, light {light}"),
                probe_with(&[("_Tint", vec![tint]), ("_Light", vec![light])]),
                vec![v; 3],
                vec![v; 3],
                Some(0.0),
                1e-6,
            ));
        }
    }
    vec![Sweep {
        name: "strict fixed above 2 times an HDR light".into(),
        document: document(
            r#""_Tint": { "type": "fixed3", "default": [1, 1, 1] }, "_Light": { "type": "float3", "default": [1, 1, 1] }"#,
            r#""sq": { "op": "multiply", "in": { "a": "@_Tint", "b": "@_Tint" } },
               "wide": { "op": "cast", "to": "float3", "in": { "in": "sq" } },
               "t": { "op": "multiply", "in": { "a": "wide", "b": "@_Light" } }"#,
            Target::Node,
        ),
        target: Target::Node,
        precision: Precision::Strict,
        f16: true,
        points,
        same_as: None,
    }]
}

pub fn sweeps() -> Vec<Sweep> {
    [
        pow_sweeps(),
        specular_sweeps(),
        normalize_sweeps(),
        fresnel_sweeps(),
        unpack_sweeps(),
        surface_sweeps(),
        strict_sweeps(),
    ]
    .concat()
}

/// The largest component difference; a NaN or a length mismatch is infinitely far.
pub fn worst(a: &[f64], b: &[f64]) -> f64 {
    if a.len() != b.len() {
        return f64::INFINITY;
    }
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(
            0.0,
            |m, d| if d.is_nan() { f64::INFINITY } else { m.max(d) },
        )
}
