//! An independent oracle for every catalog node and every value of its settings.
//!
//! The GPU-against-reference tests only show that the WGSL writer and the evaluator agree about
//! the lowered IR; a wrong formula in a node's `lower` passes them both. Here every expected value
//! is computed in the test, in f64, from the formulas of the spec (sections 5 and 7) and the seed
//! (Lambert, Phong, Blinn-Phong, Unity's SurfaceOutput and Lighting.cginc, normal maps), never by
//! calling catalog or evaluator code, at inputs chosen so that a wrong formula shows: gloss != 1,
//! off-peak angles (R.V and N.H strictly between 0 and 1, so the exponent matters), texels whose
//! channels differ, tangent handedness -1, bases and exponents away from 0 and 1.
//!
//! The formulas and the table of cases are in `oracle/cases.rs` (`preview/tests/oracle_gpu.rs`
//! runs the same cases as GPU probes). `every_node_and_setting_value_has_a_case` enumerates
//! `catalog::all()` and the values each setting declares, and fails naming any (node, setting
//! value) without a case, so a new node kind or setting value needs an oracle here.
//!
//! Limits of the probe (`reference::Probe`): the object transform is the identity, so object
//! space equals world space in the cases (`object_space_under_a_non_identity_transform` renders
//! a rotated, non-uniformly scaled, translated sphere instead); the view-space position and view direction of a probe are
//! always (0, 0, -1) and (0, 0, 1) (the camera sits one unit along `view_dir`). Derivatives are 0
//! at a probe point, so `ddx`, `ddy` and `fwidth` run on a 2x2 quad with an environment of the
//! test's own, and blending and alpha clipping on a reference render.

#[path = "oracle/cases.rs"]
mod cases;

use cases::{Case, cases};
use matgraph_graph::catalog::{self, NodeDef, SettingDef, SettingKind};
use serde_json::Value as Json;
use std::collections::BTreeSet;

#[test]
fn every_case_matches_its_independent_formula() {
    let mut failures = Vec::new();
    for c in cases() {
        match c.run() {
            Ok(v) => {
                let worst = if v.len() == c.expect.len() {
                    v.iter()
                        .zip(&c.expect)
                        .map(|(a, b)| (a - b).abs())
                        .fold(0.0, f64::max)
                } else {
                    f64::INFINITY
                };
                if worst.is_nan() || worst > c.tolerance {
                    failures.push(format!(
                        "{}: got {v:?}, expected {:?} (off by {worst:e})",
                        c.name, c.expect
                    ));
                }
            }
            Err(e) => failures.push(format!("{}: {e}", c.name)),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

// ---------------------------------------------------------------------------------------------
// Completeness: every node kind and every value of each of its settings has a case.

/// Node kinds whose semantics are not formulas of this crate, each with where it is checked
/// against the evaluator instead.
const ELSEWHERE: &[(&str, &str)] = &[
    (
        "subgraph",
        "inlined nodes of another file: graph/tests/subgraphs.rs (the same IR as in place)",
    ),
    (
        "custom_wgsl",
        "hand-written WGSL, interpreted by codegen's CPU evaluator: codegen/tests/custom_wgsl.rs and the example's tests on both evaluators",
    ),
];

/// The values of a setting that need a case each.
fn required_values(s: &SettingDef) -> Vec<String> {
    let mut v: Vec<String> = match s.kind {
        SettingKind::Choice(words) => words.iter().map(|w| w.to_string()).collect(),
        SettingKind::Number { min, max } if max - min <= 8.0 => {
            let (lo, hi) = (min.ceil() as i64, max.floor() as i64);
            (lo..=hi).map(|x| x.to_string()).collect()
        }
        SettingKind::Number { min, max } => vec![min.to_string(), max.to_string()],
        SettingKind::Type => {
            let mut v = Vec::new();
            for elem in ["float", "half", "fixed", "int", "bool"] {
                v.push(format!("{elem} scalar"));
                v.push(format!("{elem} vector"));
                if ["float", "half", "fixed"].contains(&elem) {
                    v.push(format!("{elem} matrix"));
                }
            }
            v
        }
        SettingKind::Literal => ["number", "array", "bool"].map(String::from).to_vec(),
        SettingKind::Text if s.name == "mask" => [
            "xyzw",
            "rgba",
            "length 1",
            "length 2",
            "length 3",
            "length 4",
            "matrix _mRC",
            "matrix _RC",
            "matrix, several",
        ]
        .map(String::from)
        .to_vec(),
        SettingKind::Text | SettingKind::PropertyName | SettingKind::Ports => {
            vec!["text".to_owned()]
        }
    };
    if !s.required && s.default.is_none() {
        v.push("absent".to_owned());
    }
    v
}

/// The classes of `required_values` that a document value (or its absence) falls into.
fn classes_of(s: &SettingDef, value: Option<&Json>) -> Vec<String> {
    let value = match (value, s.default) {
        (Some(v), _) => v.clone(),
        (None, Some(d)) => serde_json::from_str(d).unwrap_or_else(|_| Json::String(d.to_owned())),
        (None, None) => return vec!["absent".to_owned()],
    };
    match s.kind {
        SettingKind::Choice(_) => vec![value.as_str().unwrap_or_default().to_owned()],
        SettingKind::Number { .. } => vec![value.as_f64().map_or(String::new(), |x| x.to_string())],
        SettingKind::Type => {
            let name = value.as_str().unwrap_or_default();
            let elem = ["float", "half", "fixed", "int", "bool"]
                .into_iter()
                .find(|e| name.starts_with(e))
                .unwrap_or("?");
            let shape = match &name[elem.len().min(name.len())..] {
                "" => "scalar",
                r if r.contains('x') => "matrix",
                _ => "vector",
            };
            vec![format!("{elem} {shape}")]
        }
        SettingKind::Literal => vec![
            match value {
                Json::Number(_) => "number",
                Json::Array(_) => "array",
                Json::Bool(_) => "bool",
                _ => "?",
            }
            .to_owned(),
        ],
        SettingKind::Text if s.name == "mask" => {
            let m = value.as_str().unwrap_or_default();
            if m.starts_with('_') {
                let parts = m.matches('_').count();
                let mut v = vec![if m.starts_with("_m") {
                    "matrix _mRC".to_owned()
                } else {
                    "matrix _RC".to_owned()
                }];
                if parts > 1 {
                    v.push("matrix, several".to_owned());
                }
                v
            } else {
                let set = if m.chars().all(|c| "xyzw".contains(c)) {
                    "xyzw"
                } else {
                    "rgba"
                };
                vec![set.to_owned(), format!("length {}", m.len())]
            }
        }
        SettingKind::Text | SettingKind::PropertyName | SettingKind::Ports => {
            vec!["text".to_owned()]
        }
    }
}

/// (op, setting, value class) for every value of every setting of every node kind; settingless
/// nodes need one case, keyed ("op", "", "").
fn required() -> BTreeSet<(String, String, String)> {
    let mut set = BTreeSet::new();
    for def in catalog::all()
        .iter()
        .filter(|d| !ELSEWHERE.iter().any(|(op, _)| *op == d.op))
    {
        set.insert((def.op.to_owned(), String::new(), String::new()));
        for s in def.settings {
            for v in required_values(s) {
                set.insert((def.op.to_owned(), s.name.to_owned(), v));
            }
        }
    }
    set
}

fn covered_by(c: &Case) -> Vec<(String, String, String)> {
    let doc: Json = match serde_json::from_str(&c.document()) {
        Ok(d) => d,
        Err(e) => panic!("{}: the case's document is not JSON: {e}", c.name),
    };
    let node = &doc["nodes"][c.node_under_test()];
    let op = node["op"].as_str().unwrap_or_default();
    let Some(def): Option<&NodeDef> = catalog::lookup(op) else {
        return Vec::new();
    };
    let mut v = vec![(op.to_owned(), String::new(), String::new())];
    for s in def.settings {
        for class in classes_of(s, node.get(s.name)) {
            v.push((op.to_owned(), s.name.to_owned(), class));
        }
    }
    v
}

#[test]
fn every_node_and_setting_value_has_a_case() {
    let mut missing = required();
    for c in cases() {
        for k in covered_by(&c) {
            missing.remove(&k);
        }
    }
    let list: Vec<String> = missing
        .iter()
        .map(|(op, s, v)| {
            if s.is_empty() {
                format!("node `{op}`")
            } else {
                format!("`{op}` with {s} = {v}")
            }
        })
        .collect();
    assert!(list.is_empty(), "no oracle case for:\n{}", list.join("\n"));
}

#[test]
fn the_completeness_check_can_fail() {
    // Without the swizzle cases, the check names the swizzle's missing values.
    let mut missing = required();
    for c in cases().iter().filter(|c| !c.name.starts_with("swizzle")) {
        for k in covered_by(c) {
            missing.remove(&k);
        }
    }
    assert!(missing.contains(&("swizzle".into(), "mask".into(), "rgba".into())));
    assert!(missing.contains(&("swizzle".into(), String::new(), String::new())));
}

// ---------------------------------------------------------------------------------------------
// Object space under a non-identity object transform (the probe's is the identity).

type M3 = [[f64; 3]; 3];

fn m3_mul_v(m: &M3, v: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|r| (0..3).map(|k| m[r][k] * v[k]).sum())
}

fn m3_mul(a: &M3, b: &M3) -> M3 {
    std::array::from_fn(|r| std::array::from_fn(|c| (0..3).map(|k| a[r][k] * b[k][c]).sum()))
}

fn m3_transpose(m: &M3) -> M3 {
    std::array::from_fn(|r| std::array::from_fn(|c| m[c][r]))
}

/// The inverse by the adjugate.
fn m3_inverse(m: &M3) -> M3 {
    let c = |r: usize, k: usize| {
        let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
        let (k1, k2) = ((k + 1) % 3, (k + 2) % 3);
        m[r1][k1] * m[r2][k2] - m[r1][k2] * m[r2][k1]
    };
    let det: f64 = (0..3).map(|k| m[0][k] * c(0, k)).sum();
    std::array::from_fn(|r| std::array::from_fn(|k| c(k, r) / det))
}

fn unit(v: [f64; 3]) -> [f64; 3] {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    v.map(|x| x / l)
}

/// For every pixel of the sphere under a rotated, non-uniformly scaled and translated object
/// transform M (3x3 part A, translation t), the object- and world-space inputs keep their
/// relations: p_world = A p_obj + t, n_world = normalize(A^-T n_obj), t_world =
/// normalize(A t_obj), v_obj = normalize(A^-1 v_world).
#[test]
fn object_space_under_a_non_identity_transform() {
    use matgraph_graph::eval::Emulation;
    use matgraph_reference::scene::{Scene, sphere};
    use matgraph_reference::{Setup, render};
    let (cy, sy) = (0.5f64.cos(), 0.5f64.sin());
    let (cx, sx) = (0.3f64.cos(), 0.3f64.sin());
    let ry: M3 = [[cy, 0.0, sy], [0.0, 1.0, 0.0], [-sy, 0.0, cy]];
    let rx: M3 = [[1.0, 0.0, 0.0], [0.0, cx, -sx], [0.0, sx, cx]];
    let s: M3 = [[1.2, 0.0, 0.0], [0.0, 0.8, 0.0], [0.0, 0.0, 1.0]];
    let a = m3_mul(&m3_mul(&rx, &ry), &s);
    let t = [0.1, -0.05, 0.2];
    // Column-major, as the scene stores it.
    let mut model = [[0.0; 4]; 4];
    for (c, col) in model.iter_mut().enumerate().take(3) {
        *col = [a[0][c], a[1][c], a[2][c], 0.0];
    }
    model[3] = [t[0], t[1], t[2], 1.0];
    let scene = Scene {
        model,
        ..Scene::default()
    };
    let mesh = sphere(32, 16);
    let size = 16;
    let image = |op: &str, space: &str| {
        let text = format!(
            r#"{{ "matgraph": 1, "nodes": {{
                "p": {{ "op": "{op}", "space": "{space}" }},
                "e": {{ "op": "multiply", "in": {{ "a": "p", "b": 0.25 }} }},
                "c": {{ "op": "add", "in": {{ "a": "e", "b": 0.5 }} }},
                "out": {{ "op": "surface_output", "lighting": "unlit", "in": {{ "albedo": "c" }} }} }} }}"#
        );
        let (m, d) = matgraph_graph::compile(&text);
        let m = m.unwrap_or_else(|| panic!("{}", d.render("t.json", &text)));
        let img = render(
            &m,
            &Setup {
                scene: &scene,
                mesh: &mesh,
                width: size,
                height: size,
                values: &[],
                textures: &[],
                emulation: Emulation::EXACT,
            },
        );
        img.pixels
            .iter()
            .map(|p| (*p != scene.background).then(|| [0, 1, 2].map(|i| (p[i] - 0.5) / 0.25)))
            .collect::<Vec<_>>()
    };
    let inv = m3_inverse(&a);
    let inv_t = m3_transpose(&inv);
    type Relation = Box<dyn Fn([f64; 3], [f64; 3]) -> [f64; 3]>;
    let relations: [(&str, Relation); 4] = [
        (
            "position: world = A obj + t",
            Box::new(move |obj, _| {
                let p = m3_mul_v(&a, obj);
                [p[0] + t[0], p[1] + t[1], p[2] + t[2]]
            }),
        ),
        (
            "normal: world = normalize(A^-T obj)",
            Box::new(move |obj, _| unit(m3_mul_v(&inv_t, obj))),
        ),
        (
            "tangent: world = normalize(A obj)",
            Box::new(move |obj, _| unit(m3_mul_v(&a, obj))),
        ),
        (
            "view_dir: obj = normalize(A^-1 world)",
            Box::new(move |_, world| unit(m3_mul_v(&inv, world))),
        ),
    ];
    for ((what, relation), op) in relations
        .iter()
        .zip(["position", "normal", "tangent", "view_dir"])
    {
        let (obj, world) = (image(op, "object"), image(op, "world"));
        let mut covered = 0;
        for (o, w) in obj.iter().zip(&world) {
            let (Some(o), Some(w)) = (o, w) else { continue };
            covered += 1;
            // view_dir's relation gives the object-space vector from the world one.
            let (want, got) = if op == "view_dir" {
                (relation(*o, *w), *o)
            } else {
                (relation(*o, *w), *w)
            };
            let err = (0..3).map(|i| (want[i] - got[i]).abs()).fold(0.0, f64::max);
            assert!(err < 1e-9, "{what}: {got:?} vs {want:?} (obj {o:?})");
        }
        assert!(covered > 50, "{op}: only {covered} pixels on the sphere");
    }
}
