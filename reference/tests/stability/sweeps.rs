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

/// How much a pow method amplifies the relative rounding of its exponential's argument: |y|
/// for the y of exp2(y) (exact: n log2 x, exp2: n (x - 1) log2 e); Schlick has none.
pub fn pow_amp(method: &str, x: f64, n: f64) -> f64 {
    match method {
        "schlick" => 0.0,
        "exp2" => ((n * (x - 1.0)).min(0.0) * std::f64::consts::LOG2_E).abs(),
        _ if x > 0.0 => (n * x.log2()).abs(),
        _ => 0.0,
    }
}

/// The exact pow's further rounding in f32 near x = 1: Vulkan bounds log2 on [0.5, 2] by an
/// absolute 2^-21 only (lavapipe is 2^-25 off at 1 - 2^-11), which exp2(n log2 x) turns into a
/// relative ln 2 |n| 2^-21 of the value. f16's own unit covers it in half.
pub fn log2_near_one(f16_on: bool, method: &str, x: f64, n: f64, value: f64) -> f64 {
    if !f16_on && matches!(method, "exact" | "blinn") && (0.5..=2.0).contains(&x) {
        value.abs() * std::f64::consts::LN_2 * n.abs() * 2f64.powi(-21)
    } else {
        0.0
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

/// What a point's value must be, besides finite.
#[derive(Clone, Debug)]
pub enum Check {
    /// The method's value by its definition (guards included), within the point's tolerance.
    Value(Vec<f64>),
    /// Each component within its [lo, hi], widened by the tolerance: where the method's value
    /// is not pinned here (an ill-conditioned term, a guard whose output may change within its
    /// documented range), only the value's own range is.
    Within(Vec<(f64, f64)>),
    /// A normalize guard below its floor: zero, or a vector along this unit direction no
    /// longer than 1 (what `exact` and `rsqrt` document there).
    ZeroOrAlong(Vec<f64>),
}

/// One point of a sweep.
#[derive(Clone, Debug)]
pub struct Point {
    pub label: String,
    /// Property values (and, for surface sweeps, the shading point).
    pub probe: Probe,
    pub check: Check,
    /// The exact value.
    pub exact: Vec<f64>,
    /// The method's documented error against `exact` here; None off the method's domain.
    pub bound: Option<f64>,
    /// How far an evaluator may be from the method's value by the precision's rounding alone,
    /// relative where values are small (see [`rounding`]); never above a fiftieth of the
    /// value's range (`every_tolerance_is_small_against_its_value`).
    pub tolerance: f64,
}

/// Unit roundoffs: f32 2^-24, f16 2^-11.
pub const U32: f64 = 1.0 / 16_777_216.0;
pub const U16: f64 = 1.0 / 2048.0;

/// The smallest normal number of the precision: below it rounding is absolute (and a GPU may
/// flush to zero), so every tolerance keeps it as a floor.
pub fn floor_of(f16_on: bool) -> f64 {
    if f16_on { TINY_F16 } else { TINY_F32 }
}

/// Rounding tolerance of a value computed by a method: relative to the value, a few roundings
/// (f32 16 u, half 4 u) and, where the method raises to a power, `amp` = |n log2 x| times the
/// rounding of log2 x (exp2(n log2 x) is off by ln 2 |n log2 x| times log2's relative error:
/// 4 u in f32, 2 u in half), plus the precision's smallest normal number.
pub fn rounding(f16_on: bool, value: f64, amp: f64) -> f64 {
    let (base, per_amp) = if f16_on {
        (4.0 * U16, 2.0 * U16)
    } else {
        (16.0 * U32, 4.0 * U32)
    };
    value.abs() * (base + per_amp * amp) + floor_of(f16_on)
}

/// How far `f(x)` moves when its argument (a dot product of rounded unit vectors, in [0, 1])
/// is off by `dx`: the input's rounding propagated through the method.
pub fn propagated(f: impl Fn(f64) -> f64, x: f64, dx: f64) -> f64 {
    let fx = f(x);
    [x - dx, x + dx]
        .map(|y| (f(y.clamp(0.0, 1.0)) - fx).abs())
        .into_iter()
        .fold(0.0, f64::max)
}

fn length(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// The checks of one point on a value: finite, the point's `check`, and within the documented
/// bound of the exact value. Both evaluators (the reference and the GPU) use this, and the
/// can-fail controls run deliberately wrong methods through it.
pub fn check(p: &Point, v: &[f64]) -> Result<(), String> {
    if v.iter().any(|x| !x.is_finite()) {
        return Err(format!("not finite: {v:?}"));
    }
    let tol = p.tolerance;
    match &p.check {
        Check::Value(want) => {
            let err = worst(v, want);
            if err > tol {
                return Err(format!(
                    "{v:?}, but the method gives {want:?}: {err:e} off (tolerance {tol:e})"
                ));
            }
        }
        Check::Within(ranges) => {
            let outside = v.len() != ranges.len()
                || v.iter()
                    .zip(ranges)
                    .any(|(x, (lo, hi))| *x < lo - tol || *x > hi + tol);
            if outside {
                return Err(format!("{v:?} leaves the value's range {ranges:?}"));
            }
        }
        Check::ZeroOrAlong(dir) => {
            let along: f64 = v.iter().zip(dir).map(|(a, b)| a * b).sum();
            let off = v
                .iter()
                .zip(dir)
                .map(|(a, b)| (a - along * b).abs())
                .fold(0.0, f64::max);
            if v.len() != dir.len() || along < -tol || off > tol || length(v) > 1.0 + tol {
                return Err(format!(
                    "{v:?} is neither zero nor along {dir:?} with length <= 1"
                ));
            }
        }
    }
    if let Some(b) = p.bound {
        let err = worst(v, &p.exact);
        if err > b + tol {
            return Err(format!(
                "{v:?} is {err:e} from the exact {:?}, the documented bound is {b}",
                p.exact
            ));
        }
    }
    Ok(())
}

/// The largest `tolerance` / range over a sweep's points: how much of each value's own range
/// the sweep allows (`every_tolerance_is_small_against_its_value` keeps it below 1/50). The
/// range of a value is 1 for terms in [0, 1] (every method's value on its domain), else the
/// value's magnitude (pow off its domain).
pub fn tolerance_share(p: &Point) -> f64 {
    let values: Vec<f64> = match &p.check {
        Check::Value(v) => v.clone(),
        _ => p.exact.clone(),
    };
    let range = values
        .iter()
        .chain(&p.exact)
        .fold(1.0f64, |m, x| m.max(x.abs()));
    p.tolerance / range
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
    check: Check,
    exact: Vec<f64>,
    bound: Option<f64>,
    tolerance: f64,
) -> Point {
    Point {
        label,
        probe,
        check,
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
                    let amp = pow_amp(method, x, n);
                    points.push(point(
                        format!("pow({x}, {n})"),
                        probe_with(&[("_X", vec![x]), ("_N", vec![n])]),
                        Check::Value(vec![value]),
                        vec![exact],
                        bound,
                        rounding(f16_on, value, amp) + log2_near_one(f16_on, method, x, n, value),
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
                    // The term's argument is a dot product of unit vectors computed in f32 (a
                    // dozen roundings: 16 u); H's direction amplifies the rounding of L and V by
                    // 2 / |L + V|. L + V exactly zero stays zero (normalize(-L) is -normalize(L)).
                    let sum = length(&add(*l, *v));
                    let dx_blinn = if sum == 0.0 {
                        0.0
                    } else {
                        16.0 * U32 * (1.0 + 2.0 / sum)
                    };
                    let below_floor = sum > 0.0 && sum * sum <= TINY_F32;
                    for &s in &shininess {
                        let blinn_x = |norm: &str| {
                            let h = normalize_method(norm, add(*l, *v), TINY_F32);
                            dot(*n, h).max(0.0)
                        };
                        let phong_x = {
                            let r = add(scale(*l, -1.0), scale(*n, 2.0 * dot(*n, *l)));
                            dot(r, *v).max(0.0)
                        };
                        let term = |x: f64| match (op, method) {
                            ("phong", "blinn") => pow_exact(x, 4.0 * s),
                            (_, m) => pow_method(m, x, s),
                        };
                        // The term's argument here, how far rounding may move it, the exact
                        // value and the documented bound.
                        let (x, dx, exact, bound) = match (op, method) {
                            // A different lobe: equal at the peak only; no bound.
                            ("phong", "blinn") => {
                                (blinn_x(normalize), dx_blinn, pow_exact(phong_x, s), None)
                            }
                            ("phong", m) => (
                                phong_x,
                                16.0 * U32,
                                pow_exact(phong_x, s),
                                Some(pow_bound(m, s)),
                            ),
                            (_, m) => (
                                blinn_x(normalize),
                                dx_blinn,
                                pow_exact(blinn_x("exact"), s),
                                Some(pow_bound(m, s)),
                            ),
                        };
                        let value = term(x);
                        let amp = match method {
                            "blinn" => pow_amp("exact", x, 4.0 * s),
                            m => pow_amp(m, x, s),
                        };
                        let exponent = if method == "blinn" { 4.0 * s } else { s };
                        let tol = rounding(false, value, amp)
                            + log2_near_one(false, method, x, exponent, value)
                            + propagated(term, x, dx);
                        // Where rounding alone could move the term by a fiftieth of its range
                        // (H from an L + V of 1e-4), or where exact's guard takes over below
                        // the floor (its output may change within [0, 1]), only the range holds.
                        let guarded = below_floor
                            && normalize == "exact"
                            && (op == "blinn_phong" || method == "blinn");
                        let (check, bound, tol) = if tol > 0.02 || guarded {
                            (Check::Within(vec![(0.0, 1.0); 3]), None, floor_of(false))
                        } else {
                            (Check::Value(vec![value; 3]), bound, tol)
                        };
                        points.push(point(
                            format!("{label}, n = {s}"),
                            probe_with(&[
                                ("_N", n.to_vec()),
                                ("_L", l.to_vec()),
                                ("_V", v.to_vec()),
                                ("_S", vec![s]),
                            ]),
                            check,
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
                // Below the floor both methods leave the unit circle: exact's guard gives zero
                // or a vector along v no longer than 1 (not pinned further), rsqrt v /
                // sqrt(floor). In half, rsqrt's dot(v, v) overflows from |v| = 256 and gives
                // 0 (exact takes the length in f32). Documented, not bounded.
                let overflows = f16_on && d >= 65520.0;
                let check = if method == "rsqrt" && overflows {
                    Check::Value(vec![0.0; 3])
                } else if method == "exact" && d > 0.0 && d <= normalize_floor(method, tiny) {
                    Check::ZeroOrAlong(unit(v).to_vec())
                } else {
                    Check::Value(value.to_vec())
                };
                let bound =
                    if d > normalize_floor(method, tiny) && !(method == "rsqrt" && overflows) {
                        Some(0.0)
                    } else {
                        None
                    };
                // A unit vector's components to a few roundings: dot, rsqrt, multiply.
                let tol = if f16_on { 2.0 * U16 } else { 16.0 * U32 };
                points.push(point(
                    format!("|v| = {len}"),
                    probe_with(&[("_V", v.to_vec())]),
                    check,
                    exact.to_vec(),
                    bound,
                    tol,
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
                    let check = if half_floor {
                        Check::Within(vec![(0.0, 1.0)])
                    } else {
                        Check::Value(vec![value])
                    };
                    // The view vector at angle acos(c) to N = +z.
                    let v = [(1.0 - c * c).sqrt(), 0.0, c];
                    // Some twenty roundings (exact: 8 u of f16, 64 u of f32), relative to the
                    // value and to the reflectances it is the mean square of (d(r^2) = 2 r dr),
                    // plus the precision's floor.
                    let k = if f16_on { 8.0 * U16 } else { 64.0 * U32 };
                    let tol = k * (value.abs() + 3.0 * value.abs().sqrt()) + floor_of(f16_on);
                    points.push(point(
                        format!("F0 = {f0}, N.V = {c}"),
                        probe_with(&[("_F0", vec![f0]), ("_V", v.to_vec())]),
                        check,
                        vec![exact],
                        bound,
                        tol,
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
                    // A few roundings of each component (relative to the vector's length), and
                    // for two channels z = sqrt(1 - x^2 - y^2), whose argument's rounding (4 u)
                    // the square root amplifies near 0: sqrt(4 u) = 4.9e-4 at x^2 + y^2 = 1.
                    let z_err = if encoding == "rgb" {
                        0.0
                    } else {
                        let z = |s: f64| s.max(0.0).sqrt();
                        let s = 1.0 - raw[0] * raw[0] - raw[1] * raw[1];
                        (z(s + 4.0 * U32) - z(s)).max(z(s) - z(s - 4.0 * U32))
                    };
                    let len = length(&raw).max(1.0);
                    let tol = 16.0 * U32 * len + z_err;
                    points.push(point(
                        format!("texel {t:?} scale {k}"),
                        probe_with(&[("_Packed", t.to_vec()), ("_K", vec![k])]),
                        Check::Value(value.to_vec()),
                        exact.to_vec(),
                        // Unnormalized is off by |raw| - 1: documented, not bounded.
                        if method == "exact" { Some(0.0) } else { None },
                        tol,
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

fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// A texel to a tangent-space normal, unnormalised: rgb * 2 - 1, or for `ag` x from alpha and
/// y from green, z = sqrt(saturate(1 - x^2 - y^2)).
fn unpack_raw(t: &[f64; 4], encoding: &str) -> V3 {
    let e = |c: f64| c * 2.0 - 1.0;
    match encoding {
        "ag" => {
            let (x, y) = (e(t[3]), e(t[1]));
            [x, y, (1.0 - x * x - y * y).clamp(0.0, 1.0).sqrt()]
        }
        _ => [e(t[0]), e(t[1]), e(t[2])],
    }
}

/// The surface inputs of the surface sweeps' documents.
const ALBEDO: V3 = [0.6, 0.5, 0.4];

/// Unity's Lighting.cginc with a normal map, in f64 (the seed's formulas; the oracle's
/// `shade`): N = normalize(T x + B y + N z), B = cross(N, T) w, the zero vector where that is
/// zero; c = albedo I max(0, N.L) + I specular_color x^(specular 128) gloss + I_a albedo, x =
/// max(0, R.V) or max(0, N.H), the power by `pow` (a pow method's definition). Gloss and the
/// specular colour are 1. Returns the colour without and with the specular term, and x.
fn shade(
    lighting: &str,
    pow: &dyn Fn(f64, f64) -> f64,
    p: &Probe,
    n_ts: V3,
    spec: f64,
) -> (V3, V3, f64) {
    let (n0, t) = (
        unit(p.normal),
        unit([p.tangent[0], p.tangent[1], p.tangent[2]]),
    );
    let b = scale(cross(n0, t), p.tangent[3]);
    let m = add(
        add(scale(t, n_ts[0]), scale(b, n_ts[1])),
        scale(n0, n_ts[2]),
    );
    let n = if dot(m, m) <= TINY_F32 {
        [0.0; 3]
    } else {
        unit(m)
    };
    let (l, v) = (unit(p.light_dir), unit(p.view_dir));
    let x = if lighting == "phong" {
        let r = add(scale(l, -1.0), scale(n, 2.0 * dot(n, l)));
        dot(r, v).max(0.0)
    } else {
        let h = add(l, v);
        if dot(h, h) <= TINY_F32 {
            0.0
        } else {
            dot(n, unit(h)).max(0.0)
        }
    };
    let diffuse = dot(n, l).max(0.0);
    let base: V3 =
        std::array::from_fn(|i| ALBEDO[i] * p.light_color[i] * diffuse + p.ambient[i] * ALBEDO[i]);
    let s = pow(x, spec * 128.0);
    (base, add(base, scale(p.light_color, s)), x)
}

/// The seed's normal-mapped Blinn-Phong and Phong (`surface_output`, every method) with the
/// zero normal of the all-0.5 texel, texels with x^2 + y^2 > 1, grazing light, back faces and
/// L = -V, against the shading formulas in f64 (`shade`): the method's value within rounding
/// and the exact value within the method's documented bound; where L = -V makes Blinn-Phong's
/// H ill-conditioned (the GPU's L + V is rounding), the colour within its range. The
/// unnormalized unpack must give the same colour as the exact one (surface_output normalises
/// after the transform).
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
                    let n_ts = unpack_raw(t, encoding);
                    let by = |m: &'static str| move |x: f64, n: f64| pow_method(m, x, n);
                    let (_, exact, _) = shade(lighting, &by("exact"), &probe, n_ts, spec);
                    let (base, value, x) = shade(lighting, &by(method), &probe, n_ts, spec);
                    let n = spec * 128.0;
                    // f32 shading (about 40 roundings of values up to 2: 64 u), the power's
                    // own rounding and that of its argument (16 u) through the power.
                    let term = |x: f64| pow_method(method, x, n);
                    let tol = 64.0 * U32 * 2.0
                        + rounding(false, term(x), pow_amp(method, x, n))
                        + log2_near_one(false, method, x, n, term(x))
                        + propagated(term, x, 16.0 * U32);
                    let sum = length(&add(unit(probe.light_dir), unit(probe.view_dir)));
                    let mut c = value.to_vec();
                    c.push(1.0);
                    let mut e = exact.to_vec();
                    e.push(1.0);
                    let (check, bound) = if lighting == "blinn_phong" && sum < 1e-3 {
                        let mut range: Vec<(f64, f64)> = (0..3)
                            .map(|i| (base[i], base[i] + probe.light_color[i]))
                            .collect();
                        range.push((1.0, 1.0));
                        (Check::Within(range), None)
                    } else {
                        (Check::Value(c), Some(pow_bound(method, n)))
                    };
                    points.push(point(
                        format!("{label}, texel {t:?}, specular {spec}"),
                        probe,
                        check,
                        e,
                        bound,
                        tol,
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

/// The strict mode's fixed (spec section 7): clamped to [-2, 2], in steps of 1/256.
pub fn fixed(x: f64) -> f64 {
    (x.clamp(-2.0, 2.0) * 256.0).round() / 256.0
}

/// Strict mode with fixed values above 2: HDR light colours through fixed properties and fixed
/// arithmetic that leaves [-2, 2], and a fixed matrix. Expected: the strict fixed of spec
/// section 7 (clamped to [-2, 2], steps of 1/256) at every fixed value and matrix element,
/// float arithmetic unclamped.
fn strict_sweeps() -> Vec<Sweep> {
    let mut points = Vec::new();
    for tint in [0.5, 1.9, 2.0, 2.5, 3.0, 100.0, -3.0] {
        for light in [1.0, 4.0, 16.0] {
            // t = (tint * tint, fixed) * (light, float): the fixed square clamps first.
            let sq = fixed(fixed(tint) * fixed(tint));
            let v = sq * light;
            points.push(point(
                format!("tint {tint}, light {light}"),
                probe_with(&[("_Tint", vec![tint]), ("_Light", vec![light])]),
                Check::Value(vec![v; 3]),
                vec![v; 3],
                Some(0.0),
                // Exact in f32: steps of 1/256 times small integers.
                v.abs() * U32 + floor_of(false),
            ));
        }
    }
    // A fixed matrix is fixed element by element (spec section 7): each entry of a float4x4
    // cast to fixed4x4 is clamped and rounded, and the product with a float vector is float.
    let mut matrix_points = Vec::new();
    let rows: [[f64; 4]; 3] = [
        [0.3, -2.5, 1.7, 0.01],
        [3.0, 0.126, -1.37, 2.0],
        [100.0, -100.0, 0.5, -0.1],
    ];
    for shift in 0..3 {
        // Four rows, each a rotation of the three above.
        let m: Vec<f64> = (0..4).flat_map(|r| rows[(r + shift) % 3]).collect();
        for w in [
            [1.0, 0.0, 0.0, 0.0],
            [0.5, -4.0, 1.0, 2.0],
            [16.0, 3.0, -8.0, 0.25],
        ] {
            let v: Vec<f64> = (0..4)
                .map(|r| (0..4).map(|k| fixed(m[4 * r + k]) * w[k]).sum())
                .collect();
            let tol = v.iter().fold(0.0f64, |a, x| a.max(x.abs())) * 4.0 * U32 + floor_of(false);
            matrix_points.push(point(
                format!("M rows shifted by {shift}, v {w:?}"),
                probe_with(&[("_M", m.clone()), ("_W", w.to_vec())]),
                Check::Value(v.clone()),
                v,
                Some(0.0),
                tol,
            ));
        }
    }
    let matrix = Sweep {
        name: "strict fixed4x4 entries outside [-2, 2] and off 1/256 times a float vector".into(),
        document: document(
            r#""_M": { "type": "float4x4", "default": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1] },
               "_W": { "type": "float4", "default": [1, 1, 1, 1] }"#,
            r#""q": { "op": "cast", "to": "fixed4x4", "in": { "in": "@_M" } },
               "wide": { "op": "cast", "to": "float4x4", "in": { "in": "q" } },
               "t": { "op": "mul", "in": { "a": "wide", "b": "@_W" } }"#,
            Target::Node,
        ),
        target: Target::Node,
        precision: Precision::Strict,
        f16: true,
        points: matrix_points,
        same_as: None,
    };
    vec![
        matrix,
        Sweep {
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
        },
    ]
}

/// A deliberately wrong version of a sweep's method, which `check` must fail somewhere (the
/// can-fail controls): pow with its exponent off by one, the specular lobe with its shininess
/// off by one, a normalize without its guard, Schlick's Fresnel with a fourth power, a
/// normal_unpack that skips the x 2 - 1, a surface with another pow method, and the strict
/// mode without its clamp. The document and the precision to run it in.
pub fn wrong(sweep: &Sweep) -> (String, Precision) {
    let name = sweep.name.as_str();
    let doc = &sweep.document;
    let add_one = |port: &str, prop: &str| {
        doc.replace(
            &format!(r#""{port}": "@{prop}""#),
            &format!(r#""{port}": "plus1""#),
        )
        .replace(
            r#""t": {"#,
            &format!(r#""plus1": {{ "op": "add", "in": {{ "a": "@{prop}", "b": 1 }} }}, "t": {{"#),
        )
    };
    let replace_t = |nodes: &str| {
        let start = doc.find(r#""t": {"#).expect("a node t");
        let end = doc[start..].find(r#", "sink""#).expect("a sink") + start;
        format!("{}{nodes}{}", &doc[..start], &doc[end..])
    };
    let wrong = if name.starts_with("pow ") {
        add_one("b", "_N")
    } else if name.starts_with("phong") || name.starts_with("blinn_phong") {
        add_one("shininess", "_S")
    } else if name.starts_with("normalize") {
        replace_t(
            r#""len": { "op": "length", "in": { "in": "@_V" } },
               "t": { "op": "divide", "in": { "a": "@_V", "b": "len.xxx" } }"#,
        )
    } else if name.starts_with("fresnel") {
        replace_t(
            r#""c": { "op": "dot", "in": { "a": [0, 0, 1], "b": "@_V" } },
               "cc": { "op": "clamp", "in": { "in": "c", "min": 0, "max": 1 } },
               "om": { "op": "one_minus", "in": { "in": "cc" } },
               "p4": { "op": "pow", "in": { "a": "om", "b": 4 } },
               "k": { "op": "one_minus", "in": { "in": "@_F0" } },
               "m": { "op": "multiply", "in": { "a": "k", "b": "p4" } },
               "t": { "op": "add", "in": { "a": "@_F0", "b": "m" } }"#,
        )
    } else if name.starts_with("normal_unpack") {
        replace_t(r#""t": { "op": "normalize", "in": { "in": "@_Packed.xyz" } }"#)
    } else if name.starts_with("surface_output") {
        let method = ["exact", "schlick", "exp2"]
            .into_iter()
            .find(|m| {
                doc.contains(&format!(r#""lighting": "phong", "method": "{m}""#))
                    || doc.contains(&format!(r#""lighting": "blinn_phong", "method": "{m}""#))
            })
            .expect("a surface method");
        let other = if method == "exp2" { "exact" } else { "exp2" };
        doc.replace(
            &format!(r#", "method": "{method}", "normalize""#),
            &format!(r#", "method": "{other}", "normalize""#),
        )
    } else {
        // The strict mode without its clamp: fixed as declared (f16 rounding only).
        return (doc.clone(), Precision::Declared);
    };
    assert_ne!(&wrong, doc, "{name}: the wrong method changed nothing");
    (wrong, sweep.precision)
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
