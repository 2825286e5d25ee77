//! `"precision": "auto"`'s choice (`ir::precision`): f16 where the bound shows the outputs stay
//! within the tolerance, f32 where no bound can be shown; the document's settings.

use matgraph_graph::eval::Precision;
use matgraph_graph::precision::{Choice, ValueChoice};
use matgraph_graph::{Material, compile};

fn material(text: &str) -> Material {
    let (m, d) = compile(text);
    m.unwrap_or_else(|| panic!("{}", d.render("test.json", text)))
}

fn value<'c>(m: &Material, c: &'c Choice, node: &str) -> &'c ValueChoice {
    let h = m.output(node, None).expect("a live output");
    c.values
        .iter()
        .find(|v| v.value == h)
        .expect("a float value")
}

const TINTS: &str = r#"{ "matgraph": 1,
  "properties": {
    "_A": { "type": "color", "default": [0.5, 0.5, 0.5, 1] },
    "_B": { "type": "color", "default": [0.25, 0.5, 1, 1] },
    "_C": { "type": "color", "default": [1, 0.5, 0.25, 1] },
    "_K": { "type": "range", "min": 0, "max": 2, "default": 1 },
    "_F": { "type": "float", "default": 3 },
    "_N": { "type": "range", "min": 0, "max": 1, "default": 0.5 } },
  "nodes": {
    "ab": { "op": "multiply", "in": { "a": "@_A.rgb", "b": "@_B.rgb" } },
    "k": { "op": "multiply", "in": { "a": "@_C.rgb", "b": "@_K" } },
    "e": { "op": "multiply", "in": { "a": "@_N", "b": 400 } },
    "f": { "op": "multiply", "in": { "a": "@_A", "b": "@_F" } },
    "p": { "op": "pow", "in": { "a": "@_N", "b": "e" } },
    "out": { "op": "surface_output", "lighting": "unlit",
      "in": { "albedo": "ab", "emission": "k", "alpha": "p" } } } }"#;

/// `TINTS` with an output that no range bounds (a float property scales it).
fn unbounded() -> String {
    TINTS.replace(r#""alpha": "p""#, r#""alpha": "f.a""#)
}

#[test]
fn bounded_products_go_f16_and_unbounded_values_stay_f32() {
    let m = material(TINTS);
    let (_, c) = m.with_auto_precision(None);
    assert!(c.bound <= c.tolerance, "{c:?}");
    let ab = value(&m, &c, "ab");
    assert!(ab.half, "a product of two LDR colours: {ab:?}");
    // Three roundings: the two colours converted to f16 and their product.
    assert!(ab.bound > 0.0 && ab.bound < 2e-3, "{ab:?}");
    // The budget is spent on the cheaper error per weight; what is left over is said so.
    let k = value(&m, &c, "k");
    assert!(
        k.half || k.why_f32 == Some("over the error budget"),
        "{k:?}"
    );
    // x^(400 n) amplifies the exponent's rounding: it stays f32.
    let e = value(&m, &c, "e");
    assert!(!e.half, "{e:?}");
}

#[test]
fn an_unbounded_output_keeps_its_cone_f32() {
    let m = material(&unbounded());
    let (_, c) = m.with_auto_precision(None);
    let f = value(&m, &c, "f");
    assert!(!f.half, "a float property has no range: {f:?}");
    assert_eq!(f.why_f32, Some("unbounded range"));
    assert!(c.bound <= c.tolerance, "{c:?}");
}

#[test]
fn a_tighter_tolerance_takes_less_f16_and_a_zero_one_none() {
    let m = material(TINTS);
    let count = |c: &Choice| c.values.iter().filter(|v| v.half).count();
    let (_, loose) = m.with_auto_precision(Some(8.0 / 255.0));
    let (_, default) = m.with_auto_precision(None);
    let (_, none) = m.with_auto_precision(Some(1e-9));
    assert!(count(&loose) >= count(&default), "{loose:?}");
    assert_eq!(count(&none), 0, "{none:?}");
    assert!(none.bound <= 1e-9);
}

#[test]
fn the_retyped_material_validates_and_keeps_float_roots() {
    let m = material(TINTS);
    let (a, _) = m.with_auto_precision(None);
    assert_eq!(matgraph_graph::check::validate(&a), Ok(()));
    let s = a.roots().surface.expect("a surface");
    assert_eq!(a.module().ty(s.color), matgraph_graph::Type::FLOAT3);
    assert_eq!(a.module().ty(s.alpha), matgraph_graph::Type::FLOAT);
}

#[test]
fn the_document_names_its_precision_and_tolerance() {
    let text = TINTS.replacen(
        r#""matgraph": 1,"#,
        r#""matgraph": 1, "precision": "auto", "tolerance": 0.002,"#,
        1,
    );
    let m = material(&text);
    assert_eq!(m.precision(), Some(Precision::Auto));
    assert_eq!(m.tolerance(), 0.002);
    assert_eq!(m.effective_precision(Precision::Declared), Precision::Auto);
    assert_eq!(
        m.effective_precision(Precision::AllFloat),
        Precision::AllFloat
    );
    let (_, c) = m.with_auto_precision(None);
    assert_eq!(c.tolerance, 0.002);
}

#[test]
fn a_bad_precision_or_tolerance_is_located() {
    let text = TINTS.replacen(
        r#""matgraph": 1,"#,
        r#""matgraph": 1, "precision": "halfish", "tolerance": -1,"#,
        1,
    );
    let (m, d) = compile(&text);
    assert!(m.is_none());
    let pointers: Vec<&str> = d.iter().map(|d| d.pointer.as_str()).collect();
    assert!(pointers.contains(&"/precision"), "{d:?}");
    assert!(pointers.contains(&"/tolerance"), "{d:?}");
}
