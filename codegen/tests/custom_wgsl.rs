//! `custom_wgsl` (spec section 10): the function is validated by naga on its own and compiles
//! in every precision mode, its errors are located inside the document's string (escapes
//! counted), it cannot leave its function, and the CPU evaluator interprets it or says it cannot.

#[path = "common/tint.rs"]
mod tint;

use matgraph_codegen::{Options, Precision, build};
use matgraph_graph::ir::Op;
use matgraph_graph::ir::custom::FnRef;
use matgraph_graph::{Diagnostic, Material};

/// A material whose alpha is a custom function `f` of the literal 0.5 (`x`) and the half
/// property `_K` (`k`, default 3).
fn material(body_field: &str, inputs: &str, output: &str) -> String {
    format!(
        r#"{{
  "matgraph": 1,
  "properties": {{ "_K": {{ "type": "half", "default": 3 }} }},
  "nodes": {{
    "f": {{ "op": "custom_wgsl", "inputs": {inputs}, "outputs": {{ "out": "{output}" }},
           {body_field}, "in": {{ "x": 0.5, "k": "@_K" }} }},
    "out": {{ "op": "surface_output", "lighting": "unlit", "in": {{ "alpha": "f" }} }}
  }}
}}"#
    )
}

const INPUTS: &str = r#"{ "x": "float", "k": "half" }"#;

fn body(text: &str) -> String {
    format!(
        "\"body\": {}",
        serde_json::to_string(text).expect("a JSON string")
    )
}

fn built(text: &str, options: &Options) -> (Material, matgraph_codegen::Shader) {
    let (r, d) = build(text, options);
    r.unwrap_or_else(|| panic!("{}", d.render("t.json", text)))
}

fn error(text: &str, options: &Options) -> Diagnostic {
    let (r, d) = build(text, options);
    assert!(r.is_none(), "it built");
    d.errors()
        .find(|e| e.code == "E0501")
        .cloned()
        .unwrap_or_else(|| panic!("no E0501: {}", d.render("t.json", text)))
}

fn function(m: &Material) -> FnRef {
    m.module()
        .exprs
        .iter()
        .find_map(|e| match &e.op {
            Op::Custom(f, _) => Some(f.clone()),
            _ => None,
        })
        .expect("a call")
}

/// The line and column (1-based) of a byte offset.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    matgraph_graph::json::line_col(text, offset)
}

const MODES: [Options; 5] = [
    Options {
        shader_f16: false,
        precision: Precision::Declared,
        light: matgraph_codegen::LightKind::Any,
    },
    Options {
        shader_f16: false,
        precision: Precision::AllFloat,
        light: matgraph_codegen::LightKind::Any,
    },
    Options {
        shader_f16: false,
        precision: Precision::Strict,
        light: matgraph_codegen::LightKind::Any,
    },
    Options {
        shader_f16: true,
        precision: Precision::Declared,
        light: matgraph_codegen::LightKind::Any,
    },
    Options {
        shader_f16: true,
        precision: Precision::Strict,
        light: matgraph_codegen::LightKind::Any,
    },
];

#[test]
fn a_half_input_compiles_in_every_precision_mode_and_tint_accepts_it() {
    let dir = tempfile::tempdir().expect("a folder");
    // `half` is f16 or f32 as the mode makes it; explicit conversions work in all.
    let text = material(
        &body("let kk: half = k * half(2.0);\nreturn x * f32(kk);"),
        INPUTS,
        "float",
    );
    for options in &MODES {
        let (_, shader) = built(&text, options);
        assert!(shader.wgsl.contains("fn custom_f("), "{}", shader.wgsl);
        // The call's value is named after the node.
        assert!(shader.wgsl.contains("let n_f_out = "), "{}", shader.wgsl);
        if let Err(e) = tint::tint(dir.path(), &shader.wgsl) {
            panic!("{options:?}: tint rejects it: {e}\n{}", shader.wgsl);
        }
    }
}

#[test]
fn code_with_helpers_constants_and_a_loop_runs_on_both_evaluators_alike() {
    let code = "const GAIN = 0.5;\nfn twice(v: f32) -> f32 {\n  var acc = 0.0;\n  for (var i = 0; i < 2; i++) { acc += v; }\n  return acc;\n}\nfn shade(x: float, k: half) -> float {\n  if (x > 0.25) { return twice(x) * GAIN + f32(k); }\n  return 0.0;\n}";
    let text = material(
        &format!(
            "\"code\": {}, \"entry\": \"shade\"",
            serde_json::to_string(code).expect("json")
        ),
        INPUTS,
        "float",
    );
    let (m, shader) = built(&text, &Options::default());
    assert!(shader.wgsl.contains("fn twice("), "{}", shader.wgsl);
    let f = function(&m);
    assert_eq!(f.cpu_blocker(), None);
    // 0.5 * 2 * 0.5 + 3
    assert_eq!(f.eval(&[vec![0.5], vec![3.0]]), [3.5]);
    assert_eq!(f.eval(&[vec![0.1], vec![3.0]]), [0.0]);
}

#[test]
fn an_error_is_located_at_its_line_and_column_inside_the_string() {
    // The error is on the body's second line, after an escaped quote on the first.
    let text = material(
        &body("let s = 1.0; // say \"hi\"\nreturn x * nope;"),
        INPUTS,
        "float",
    );
    let e = error(&text, &Options::default());
    assert_eq!(e.pointer, "/nodes/f/body");
    assert!(e.message.contains("nope"), "{}", e.message);
    let (start, end) = e.span.expect("a span");
    assert_eq!(&text[start..end], "nope");
    let (line, _) = line_col(&text, start);
    assert_eq!(line, 6);
}

#[test]
fn a_type_error_in_f16_mode_says_what_the_function_is_there() {
    // Fine where half is f32, wrong where it is f16: the body must convert.
    let text = material(&body("return x * k;"), INPUTS, "float");
    built(&text, &Options::default());
    let e = error(&text, &MODES[3]);
    assert_eq!(e.pointer, "/nodes/f/body");
    assert!(
        e.notes
            .iter()
            .any(|n| n.contains("fn(x: f32, k: f16) -> f32")),
        "{:?}",
        e.notes
    );
}

#[test]
fn a_body_cannot_leave_its_function() {
    for escape in [
        // A binding.
        "return x; }\n@group(1) @binding(7) var<uniform> stolen: vec4<f32>;\nfn g() -> f32 { return 1.0;",
        // An entry point.
        "return x; }\n@fragment fn fs_evil() -> @location(0) vec4<f32> { return vec4(1.0); }\nfn g() -> f32 { return 1.0;",
        // `discard`.
        "if (x > 0.0) { discard; }\nreturn x;",
    ] {
        let text = material(&body(escape), INPUTS, "float");
        let e = error(&text, &Options::default());
        assert_eq!(e.pointer, "/nodes/f/body", "{escape}");
    }
}

#[test]
fn what_the_cpu_cannot_run_is_said_not_guessed() {
    // A matrix: valid WGSL, outside the interpreter's subset.
    let text = material(
        &body("let m = mat2x2<f32>(1.0, 0.0, 0.0, 1.0);\nreturn (m * vec2(x, 0.0)).x;"),
        INPUTS,
        "float",
    );
    let (m, _) = built(&text, &Options::default());
    let why = m
        .cpu_blocker(&m.roots().handles())
        .expect("the CPU cannot run it");
    assert!(why.contains("node `f`") && why.contains("matrix"), "{why}");
    // Without code generation, nothing has compiled it for the CPU: said too.
    let (m, _) = matgraph_graph::compile(&text);
    let m = m.expect("checks");
    assert!(m.cpu_blocker(&m.roots().handles()).is_some());
}

#[test]
fn declarations_are_checked_at_the_node() {
    let two = r#"{ "matgraph": 1, "nodes": {
      "f": { "op": "custom_wgsl", "inputs": { "x": "float" }, "outputs": { "a": "float", "b": "float" },
             "body": "return x;", "in": { "x": 0.5 } },
      "out": { "op": "surface_output", "in": { "alpha": "f.a" } } } }"#;
    let (_, d) = build(two, &Options::default());
    assert!(
        d.errors().any(|e| e.pointer == "/nodes/f/outputs"),
        "{}",
        d.render("t.json", two)
    );
    let bad_type = r#"{ "matgraph": 1, "nodes": {
      "f": { "op": "custom_wgsl", "inputs": { "x": "flaot" }, "outputs": { "out": "float" },
             "body": "return x;", "in": { "x": 0.5 } },
      "out": { "op": "surface_output", "in": { "alpha": "f" } } } }"#;
    let (_, d) = build(bad_type, &Options::default());
    assert!(
        d.errors().any(|e| e.pointer == "/nodes/f/inputs/x"),
        "{}",
        d.render("t.json", bad_type)
    );
    let neither = r#"{ "matgraph": 1, "nodes": {
      "f": { "op": "custom_wgsl", "inputs": { "x": "float" }, "outputs": { "out": "float" },
             "in": { "x": 0.5 } },
      "out": { "op": "surface_output", "in": { "alpha": "f" } } } }"#;
    let (_, d) = build(neither, &Options::default());
    assert!(
        d.errors().any(|e| e.code == "E0004"),
        "{}",
        d.render("t.json", neither)
    );
}
