//! `"method": "auto"`: the cheapest method whose error over the preview scene's shading points
//! and the declared property ranges stays within the tolerance (graph/src/check/catalog/auto.rs).

use matgraph_graph::compile;

fn auto_choice(text: &str) -> matgraph_graph::auto::AutoChoice {
    let (material, diags) = compile(text);
    let material = material.unwrap_or_else(|| panic!("does not compile: {diags:?}"));
    assert_eq!(material.auto_methods().len(), 1, "one auto node");
    material.auto_methods()[0].clone()
}

/// A pow of a clamped N.V whose exponent property ranges over `min..max`.
fn pow_material(min: f64, max: f64, tolerance: Option<f64>) -> String {
    pow_of(min, max, tolerance, "x")
}

/// A pow of `base` (`x`, the clamped N.V, or `d`, N.V itself, which can be negative).
fn pow_of(min: f64, max: f64, tolerance: Option<f64>, base: &str) -> String {
    let tolerance = tolerance
        .map(|t| format!(r#", "tolerance": {t}"#))
        .unwrap_or_default();
    format!(
        r#"{{
  "matgraph": 1,
  "properties": {{ "_N": {{ "type": "range", "min": {min}, "max": {max}, "default": {min} }} }},
  "nodes": {{
    "n": {{ "op": "normal", "space": "world" }},
    "v": {{ "op": "view_dir", "space": "world" }},
    "d": {{ "op": "dot", "in": {{ "a": "n", "b": "v" }} }},
    "x": {{ "op": "saturate", "in": {{ "in": "d" }} }},
    "p": {{ "op": "pow", "method": "auto"{tolerance}, "in": {{ "a": "{base}", "b": "@_N" }} }},
    "c": {{ "op": "combine", "in": {{ "x": "p", "y": "p", "z": "p" }} }},
    "out": {{ "op": "surface_output", "lighting": "unlit", "in": {{ "albedo": "c" }} }}
  }}
}}"#
    )
}

/// x^n for n in 1..1.01: Schlick's x / (n - n x + x) is x^n to within 1/255 (at n = 1 both are
/// x), and it is the cheaper one (a division against log2 + exp2 and pow's guard, which stays:
/// the base, N.V itself, can be negative; of a clamped base the exact pow needs no guard and is
/// the cheaper, `exact_of_a_clamped_base_has_no_guard`).
#[test]
fn auto_picks_the_cheap_method_where_it_is_accurate_enough() {
    let c = auto_choice(&pow_of(1.0, 1.01, None, "d"));
    assert_eq!(c.picked, "schlick", "{c:?}");
    assert!(c.error <= 1.0 / 255.0, "{c:?}");
    assert_eq!(c.tolerance, 1.0 / 255.0);
    let exact = c.candidates.iter().find(|k| k.method == "exact").unwrap();
    let schlick = c.candidates.iter().find(|k| k.method == "schlick").unwrap();
    assert!(schlick.cost < exact.cost, "{c:?}");
    assert_eq!(exact.error, 0.0);
    assert!(
        schlick.error > 0.0,
        "the approximation is measured, not assumed exact"
    );
}

/// Of a base >= 0 and an exponent > 0 the exact pow has no guard (the value facts show it cannot
/// fire): it costs the pow alone (log2, mul, exp2: 9), less than where the base may be negative.
#[test]
fn exact_of_a_clamped_base_has_no_guard() {
    let c = auto_choice(&pow_material(1.0, 1.01, None));
    let guarded = auto_choice(&pow_of(1.0, 1.01, None, "d"));
    let cost = |c: &matgraph_graph::auto::AutoChoice| {
        c.candidates
            .iter()
            .find(|k| k.method == "exact")
            .unwrap()
            .cost
    };
    assert_eq!(cost(&c), 9.0, "{c:?}");
    assert!(cost(&c) < cost(&guarded), "{c:?} {guarded:?}");
}

/// The seed's shininess range: Schlick's long tail is far over 1/255 there, so auto keeps the
/// exact pow.
#[test]
fn auto_keeps_exact_where_the_cheap_method_is_off() {
    let c = auto_choice(&pow_material(8.0, 128.0, None));
    assert_eq!(c.picked, "exact", "{c:?}");
    assert_eq!(c.error, 0.0);
    let schlick = c.candidates.iter().find(|k| k.method == "schlick").unwrap();
    assert!(schlick.error > 1.0 / 255.0, "{c:?}");
}

/// A looser tolerance lets the same node take the cheapest method.
#[test]
fn the_tolerance_setting_moves_the_choice() {
    let strict = auto_choice(&pow_material(8.0, 128.0, None));
    assert_eq!(strict.picked, "exact", "{strict:?}");
    let cheapest = strict
        .candidates
        .iter()
        // Of two as cheap, auto takes the more accurate.
        .min_by(|a, b| a.cost.total_cmp(&b.cost).then(a.error.total_cmp(&b.error)))
        .unwrap();
    assert_ne!(cheapest.method, "exact", "{strict:?}");
    let loose = auto_choice(&pow_material(
        8.0,
        128.0,
        Some((cheapest.error * 1.01).min(1.0)),
    ));
    assert_eq!(loose.picked, cheapest.method, "{loose:?}");
}

/// A lighting node with auto at the default shininess (32) keeps the exact pow.
#[test]
fn auto_on_a_lighting_node() {
    let c = auto_choice(
        r#"{
  "matgraph": 1,
  "nodes": {
    "s": { "op": "blinn_phong", "method": "auto" },
    "out": { "op": "surface_output", "lighting": "unlit", "in": { "albedo": "s" } }
  }
}"#,
    );
    assert_eq!(c.picked, "exact", "{c:?}");
}
