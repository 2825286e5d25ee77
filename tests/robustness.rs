//! Robust against any input (issue 4): every input gets an answer, a diagnostic or a valid
//! shader, never a crash, a stack overflow, a hang or a broken file.
//!
//! - Limits: each documented limit (docs/limits.md) gives its code and location.
//! - Depth: a 100k-node serial chain and 5000-deep nesting answer on a normal test thread.
//! - Names: identifiers that are WGSL keywords, reserved words or matgraph's own generated names,
//!   and strings made to break out of comments or expressions, give a diagnostic or a shader
//!   that both naga and tint accept.
//! - Files: concurrent writers of one output never leave a torn file or temporary files, and a
//!   failed build leaves the old output byte-identical.
//! - Fuzz findings: each input the fuzzers found (docs/fuzzing.md), minimised.

use matgraph_codegen::{Options, Precision};
use matgraph_graph::diag::codes;
use matgraph_graph::json::line_col;
use matgraph_graph::{Diagnostic, Diagnostics, limits};
use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

#[path = "../codegen/tests/common/tint.rs"]
mod tint;

const OPTION_SETS: [Options; 2] = [
    Options {
        shader_f16: false,
        precision: Precision::Declared,
        light: matgraph_codegen::LightKind::Any,
    },
    Options {
        shader_f16: true,
        precision: Precision::Strict,
        light: matgraph_codegen::LightKind::Any,
    },
];

/// Builds `text` and checks that the answer is sound: a shader that validates and no errors, or
/// errors and no shader; never an internal error; every diagnostic renders both ways.
fn answer(text: &str, options: &Options) -> (Option<String>, Diagnostics) {
    let (built, diags) = matgraph_codegen::build(text, options);
    for d in diags.iter() {
        assert_ne!(
            d.code,
            codes::INTERNAL,
            "internal compiler error: {}",
            d.message
        );
    }
    let _ = diags.render("robustness.json", text);
    let _ = diags.to_json("robustness.json", text);
    match built {
        Some((_, shader)) => {
            assert!(!diags.has_errors(), "{:?}", diags.errors().next());
            matgraph_codegen::validate(&shader.wgsl, options.shader_f16)
                .unwrap_or_else(|(m, _)| panic!("returned WGSL does not validate: {m}"));
            (Some(shader.wgsl), diags)
        }
        None => {
            assert!(diags.has_errors(), "no shader and no error");
            (None, diags)
        }
    }
}

/// The first error, which must have `code`.
fn first_error(diags: &Diagnostics, code: matgraph_graph::Code) -> &Diagnostic {
    let d = diags
        .errors()
        .next()
        .unwrap_or_else(|| panic!("expected {code}, got no error"));
    assert_eq!(d.code, code, "{}: {}", d.code, d.message);
    d
}

fn line_col_of(text: &str, d: &Diagnostic) -> (usize, usize) {
    let (s, _) = d
        .span
        .unwrap_or_else(|| panic!("{} has no span: {}", d.code, d.message));
    line_col(text, s)
}

fn errors_of(text: &str) -> Diagnostics {
    let (shader, diags) = answer(text, &Options::default());
    assert!(shader.is_none(), "expected errors, got a shader");
    diags
}

// ---------------------------------------------------------------------------------------------
// Limits (docs/limits.md): one test per entry.

#[test]
fn limit_file_size() {
    // One byte over: a valid document padded with spaces.
    let doc = r#"{"matgraph": 1, "nodes": {"out": {"op": "surface_output"}}}"#;
    let mut text = String::with_capacity(limits::FILE_BYTES + 1);
    text.push_str(doc);
    text.extend(std::iter::repeat_n(' ', limits::FILE_BYTES + 1 - doc.len()));
    let diags = errors_of(&text);
    let d = first_error(&diags, codes::LIMIT);
    assert!(
        d.message.contains("the limit is 67108864 bytes"),
        "{}",
        d.message
    );
    assert_eq!(d.pointer, "", "the whole file");
    assert_eq!(diags.len(), 1, "nothing else is read");
    // At the limit, the file is read.
    text.truncate(limits::FILE_BYTES);
    let (shader, _) = answer(&text, &Options::default());
    assert!(shader.is_some());
}

/// `n` nodes: a `time`, a surface output, and `n - 2` dead `time` nodes.
fn many_nodes(n: usize) -> String {
    let mut s = String::with_capacity(n * 24);
    s.push_str("{\"matgraph\": 1,\n\"nodes\": {\n\"out\": {\"op\": \"surface_output\"}");
    for i in 1..n {
        let _ = write!(s, ",\"d{i}\":{{\"op\":\"time\"}}");
    }
    s.push_str("\n}}\n");
    s
}

#[test]
fn limit_node_count() {
    let text = many_nodes(limits::NODES + 1);
    let diags = errors_of(&text);
    let d = first_error(&diags, codes::LIMIT);
    assert_eq!(d.pointer, "/nodes");
    assert!(
        d.message.contains("1000001 nodes; the limit is 1000000"),
        "{}",
        d.message
    );
    assert_eq!(line_col_of(&text, d), (2, 10));
}

#[test]
fn limit_string_length() {
    let long = "x".repeat(limits::STRING_LEN + 1);
    let text = format!(
        "{{\"matgraph\": 1,\n \"nodes\": {{\"out\": {{\"op\": \"surface_output\",\n  \"in\": {{\"albedo\": \"{long}\"}}}}}}}}"
    );
    let d = first_error(&errors_of(&text), codes::LIMIT).clone();
    assert_eq!(d.pointer, "/nodes/out/in/albedo");
    assert!(
        d.message.contains("4097 bytes long; the limit is 4096"),
        "{}",
        d.message
    );
    assert_eq!(line_col_of(&text, &d), (3, 20));
    // The limit counts bytes: 1366 three-byte characters are 4098 bytes.
    let name = "€".repeat(1366);
    let text = format!(
        "{{\"matgraph\": 1, \"name\": \"{name}\", \"nodes\": {{\"out\": {{\"op\": \"surface_output\"}}}}}}"
    );
    let d = first_error(&errors_of(&text), codes::LIMIT).clone();
    assert_eq!(d.pointer, "/name");
    assert_eq!(line_col_of(&text, &d), (1, 25));
    // At the limit, accepted.
    let name = "x".repeat(limits::STRING_LEN);
    let text = format!(
        "{{\"matgraph\": 1, \"name\": \"{name}\", \"nodes\": {{\"out\": {{\"op\": \"surface_output\"}}}}}}"
    );
    assert!(answer(&text, &Options::default()).0.is_some());
}

#[test]
fn limit_identifier_length() {
    let id = "n".repeat(limits::IDENTIFIER_LEN + 1);
    let text = format!(
        "{{\"matgraph\": 1, \"nodes\": {{\n  \"{id}\": {{\"op\": \"time\"}},\n  \"out\": {{\"op\": \"surface_output\", \"in\": {{\"albedo\": \"{id}\"}}}}}}}}"
    );
    let d = first_error(&errors_of(&text), codes::BAD_IDENTIFIER).clone();
    assert_eq!(d.pointer, format!("/nodes/{id}"));
    assert_eq!(line_col_of(&text, &d), (2, 3), "at the key");
    let prop = format!("_{}", "P".repeat(limits::IDENTIFIER_LEN));
    let text = format!(
        "{{\"matgraph\": 1, \"properties\": {{\n  \"{prop}\": {{\"type\": \"float\"}}}},\n \"nodes\": {{\"out\": {{\"op\": \"surface_output\"}}}}}}"
    );
    let d = first_error(&errors_of(&text), codes::BAD_IDENTIFIER).clone();
    assert_eq!(d.pointer, format!("/properties/{prop}"));
    assert_eq!(line_col_of(&text, &d), (2, 3));
    // 64 characters are fine, and reach WGSL as they are.
    let id = "n".repeat(limits::IDENTIFIER_LEN);
    let text = format!(
        "{{\"matgraph\": 1, \"nodes\": {{\"t\": {{\"op\": \"time\"}}, \"{id}\": {{\"op\": \"sin\", \"in\": {{\"in\": \"t\"}}}},\n  \"out\": {{\"op\": \"surface_output\", \"in\": {{\"albedo\": \"{id}\"}}}}}}}}"
    );
    let wgsl = answer(&text, &Options::default()).0.expect("a shader");
    assert!(wgsl.contains(&format!("let n_{id}_out = ")), "{wgsl}");
}

#[test]
fn limit_number_magnitude() {
    for (literal, at) in [
        ("1e31", "/nodes/out/in/gloss"),
        ("-1.0000001e30", "/nodes/out/in/gloss"),
        ("[0, 2e30, 0]", "/nodes/out/in/gloss/1"),
    ] {
        let text = format!(
            "{{\"matgraph\": 1, \"nodes\": {{\n  \"out\": {{\"op\": \"surface_output\", \"in\": {{\"gloss\": {literal}}}}}}}}}"
        );
        let d = first_error(&errors_of(&text), codes::BAD_NUMBER).clone();
        assert_eq!(d.pointer, at, "{literal}");
        assert!(d.message.contains("out of range"), "{}", d.message);
        assert_eq!(line_col_of(&text, &d).0, 2);
    }
    // Property defaults and settings too.
    let text = r#"{"matgraph": 1, "properties": {"_X": {"type": "float", "default": 1e300}},
  "nodes": {"out": {"op": "surface_output"}}}"#;
    let d = first_error(&errors_of(text), codes::BAD_NUMBER).clone();
    assert_eq!(d.pointer, "/properties/_X/default");
    // A number beyond f64 is not JSON that serde_json reads (E0001), located.
    let text = "{\"matgraph\": 1, \"nodes\": {\"out\": {\"op\": \"surface_output\", \"in\": {\"gloss\": 1e400}}}}";
    let d = first_error(&errors_of(text), codes::JSON_SYNTAX).clone();
    assert_eq!(line_col_of(text, &d).0, 1);
    // At the limit, accepted.
    let text = r#"{"matgraph": 1, "properties": {"_X": {"type": "float", "default": 1e30}},
  "nodes": {"out": {"op": "surface_output", "in": {"gloss": "@_X"}}}}"#;
    assert!(answer(text, &Options::default()).0.is_some());
}

/// `depth` levels of arrays (the document is one more), closed or not.
fn nested(prefix: &str, open: &str, close: &str, depth: usize, suffix: &str) -> String {
    let mut s = String::from(prefix);
    s.push_str(&open.repeat(depth));
    s.push('0');
    s.push_str(&close.repeat(depth));
    s.push_str(suffix);
    s
}

#[test]
fn limit_nesting_depth() {
    let doc = |depth: usize| {
        nested(
            "{\"matgraph\": 1, \"nodes\": {\"out\": {\"op\": \"surface_output\"}},\n\"editor\": {\"deep\": ",
            "[",
            "]",
            depth,
            "}}",
        )
    };
    // The document is level 1, `editor` level 2, its arrays level 3 onwards.
    let ok = doc(limits::NESTING_DEPTH - 2);
    let (shader, diags) = answer(&ok, &Options::default());
    assert!(shader.is_some(), "{}", diags.render("deep.json", &ok));
    let text = doc(limits::NESTING_DEPTH - 1);
    let d = first_error(&errors_of(&text), codes::LIMIT).clone();
    assert!(d.message.contains("nest too deep"), "{}", d.message);
    assert!(
        d.message.contains("the limit is 127 levels"),
        "{}",
        d.message
    );
    assert_eq!(
        line_col_of(&text, &d),
        (2, 20 + limits::NESTING_DEPTH - 2),
        "at the bracket one level too deep"
    );
}

// ---------------------------------------------------------------------------------------------
// No recursion on document nesting or graph depth: big inputs answer on a normal test thread.

/// A serial chain of `n` nodes from `first` (time, or a constant that folds away).
fn chain(n: usize, first: &str) -> String {
    let mut s = String::with_capacity(n * 64);
    let _ = write!(s, "{{\"matgraph\": 1, \"nodes\": {{\n\"n0\": {first}");
    for i in 1..n {
        let p = i - 1;
        let _ = match i % 3 {
            0 => write!(
                s,
                ",\n\"n{i}\": {{\"op\": \"add\", \"in\": {{\"a\": \"n{p}\", \"b\": 0.5}}}}"
            ),
            1 => write!(
                s,
                ",\n\"n{i}\": {{\"op\": \"multiply\", \"in\": {{\"a\": \"n{p}\", \"b\": 0.999}}}}"
            ),
            _ => write!(
                s,
                ",\n\"n{i}\": {{\"op\": \"sin\", \"in\": {{\"in\": \"n{p}\"}}}}"
            ),
        };
    }
    let _ = write!(
        s,
        ",\n\"out\": {{\"op\": \"surface_output\", \"lighting\": \"unlit\", \"in\": {{\"albedo\": \"n{}\"}}}}\n}}}}\n",
        n - 1
    );
    s
}

#[test]
fn serial_chain_of_100k_nodes_builds() {
    let text = chain(100_000, "{\"op\": \"time\"}");
    let wgsl = answer(&text, &Options::default()).0.expect("a shader");
    assert!(wgsl.contains("let n_n99999_out = "));
}

#[test]
fn serial_chain_of_100k_constant_nodes_folds() {
    let text = chain(100_000, "{\"op\": \"constant\", \"value\": 0.25}");
    let wgsl = answer(&text, &Options::default()).0.expect("a shader");
    assert!(!wgsl.contains("n_n99999"), "folded to a literal");
}

#[test]
fn serial_chain_of_100k_dead_nodes_warns() {
    let text = chain(100_000, "{\"op\": \"time\"}").replace(
        "\"in\": {\"albedo\": \"n99999\"}",
        "\"in\": {\"albedo\": 0.5}",
    );
    let (shader, diags) = answer(&text, &Options::default());
    assert!(shader.is_some());
    assert_eq!(
        diags
            .warnings()
            .filter(|d| d.code == codes::DEAD_NODE)
            .count(),
        100_000
    );
    // Finding: `to_json` (`check --format json`) scanned the text from the start for each
    // diagnostic's line and column, 81 s here; one pass takes well under a second.
    let started = std::time::Instant::now();
    let json = diags.to_json("dead.json", &text);
    assert!(
        started.elapsed() < std::time::Duration::from_secs(20),
        "to_json took {:?}: quadratic again?",
        started.elapsed()
    );
    for (i, d) in diags.iter().enumerate().step_by(997) {
        let (line, column) = line_col_of(&text, d);
        assert_eq!(
            (json[i]["line"].as_u64(), json[i]["column"].as_u64()),
            (Some(line as u64), Some(column as u64))
        );
    }
}

#[test]
fn cycle_of_100k_nodes_is_reported() {
    let text = chain(100_000, "{\"op\": \"sin\", \"in\": {\"in\": \"n99999\"}}");
    let diags = errors_of(&text);
    assert!(diags.errors().any(|d| d.code == codes::CYCLE));
}

#[test]
fn deep_nesting_answers_everywhere() {
    for depth in [5_000, 100_000] {
        let cases = [
            // In `tests`, `editor` (top level and in a node), inside `nodes`, a literal, at the
            // top, and unclosed (a truncated file).
            nested(
                "{\"matgraph\": 1, \"nodes\": {}, \"tests\": ",
                "[",
                "]",
                depth,
                "}",
            ),
            nested(
                "{\"matgraph\": 1, \"nodes\": {}, \"editor\": ",
                "{\"a\": ",
                "}",
                depth,
                "}",
            ),
            nested(
                "{\"matgraph\": 1, \"nodes\": {\"t\": {\"op\": \"time\", \"editor\": ",
                "[",
                "]",
                depth,
                "}}}",
            ),
            nested("{\"matgraph\": 1, \"nodes\": ", "{\"n\": ", "}", depth, "}"),
            nested(
                "{\"matgraph\": 1, \"nodes\": {\"c\": {\"op\": \"constant\", \"value\": ",
                "[",
                "]",
                depth,
                "}}}",
            ),
            nested("", "[", "]", depth, ""),
            "[".repeat(depth),
            format!(
                "{{\"matgraph\": 1, \"nodes\": {}",
                "{\"a\": [".repeat(depth)
            ),
        ];
        for text in &cases {
            let diags = errors_of(text);
            let d = first_error(&diags, codes::LIMIT);
            assert!(d.message.contains("nest too deep"), "{}", d.message);
            line_col_of(text, d);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Names from the document never reach WGSL unchecked.

/// WGSL keywords and reserved words, the names of the module's own declarations and locals, and
/// names of the shape matgraph generates.
const HOSTILE: &[&str] = &[
    "fn",
    "let",
    "var",
    "const",
    "struct",
    "texture",
    "sampler",
    "vec3",
    "vec4",
    "mat4x4",
    "f32",
    "f16",
    "i32",
    "bool",
    "true",
    "false",
    "array",
    "ptr",
    "return",
    "if",
    "else",
    "loop",
    "for",
    "while",
    "switch",
    "discard",
    "enable",
    "requires",
    "override",
    "alias",
    "bitcast",
    "self",
    "this",
    "static",
    "main",
    "vs_main",
    "fs_main",
    "scene",
    "object",
    "material",
    "in",
    "out",
    "v",
    "world",
    "obj_pos",
    "clip",
    "Scene",
    "Object",
    "MaterialUniforms",
    "VertexIn",
    "Varyings",
    "_",
    "__x",
    "__",
    "_0",
    "_1",
    "n_a",
    "n_a_out",
    "n_n_a_out",
    "a_out",
    "n_a_0",
    "in_uv0",
    "in_position",
    "mg_pow_f32",
    "mg_light_dir",
    "mg_normalize_f32x3",
    "t__MainTex",
    "s__MainTex",
    "t_x",
    "s_x",
    "p_x",
    "p___x",
    "x",
    "_MainTex",
    "_Color",
];

fn run_tint(wgsl: &str, what: &str) {
    let dir = tempfile::tempdir().expect("temp dir");
    if let Err(e) = tint::tint(dir.path(), wgsl) {
        panic!("tint rejects the WGSL for {what}:\n{e}\n{wgsl}");
    }
}

/// Builds with both option sets; every shader must pass naga (in `answer`) and tint. `Err`
/// holds the rendered diagnostics when it did not build.
fn accepted_everywhere(text: &str, what: &str) -> Result<(), String> {
    for options in &OPTION_SETS {
        match answer(text, options) {
            (Some(wgsl), _) => run_tint(&wgsl, what),
            (None, diags) => return Err(diags.render("hostile.json", text)),
        }
    }
    Ok(())
}

/// A material that uses `id` as a node id (with intermediate locals, a named output and a
/// texture sample) and as the name of a property of every kind.
fn hostile_material(id: &str) -> String {
    let p = id;
    serde_json::json!({
        "matgraph": 1,
        "name": format!("uses {id}"),
        "properties": {
            format!("{p}"): {"type": "color", "default": [1, 0.5, 0.25, 1]},
            format!("{p}_f"): {"type": "half", "default": 0.5},
            format!("{p}_t"): {"type": "texture2d"},
            format!("{p}_c"): {"type": "texturecube"},
            format!("{p}_m"): {"type": "float4x4"},
        },
        "nodes": {
            "t": {"op": "time"},
            id: {"op": "normal_unpack", "encoding": "ag",
                 "in": {"packed": format!("s_{p}"), "scale": format!("@{p}_f")}},
            format!("s_{p}"): {"op": "texture_sample", "in": {"texture": format!("@{p}_t")}},
            format!("{p}_split"): {"op": "split", "in": {"in": format!("@{p}")}},
            format!("{p}_cube"): {"op": "cube_sample", "in": {"texture": format!("@{p}_c"), "dir": id}},
            format!("{p}_mul"): {"op": "mul", "in": {"a": format!("@{p}_m"), "b": format!("{p}_cube")}},
            format!("n_{p}"): {"op": "multiply", "in": {"a": format!("{p}_split.x"), "b": "t"}},
            format!("{p}_out"): {"op": "add", "in": {"a": format!("{p}_mul.xyz"), "b": format!("n_{p}")}},
            "final_output": {"op": "surface_output", "lighting": "blinn_phong",
                    "in": {"albedo": format!("{p}_out"), "normal": id}},
        }
    })
    .to_string()
}

#[test]
fn hostile_identifiers_give_valid_shaders() {
    for id in HOSTILE {
        let text = hostile_material(id);
        if let Err(e) = accepted_everywhere(&text, id) {
            panic!("`{id}` is an identifier: it builds\n{e}");
        }
    }
}

#[test]
fn all_hostile_identifiers_in_one_material() {
    // Every hostile name at once, as node ids and as property names, so that any two generated
    // names that could collide meet.
    let mut props = serde_json::Map::new();
    let mut nodes = serde_json::Map::new();
    nodes.insert("t".into(), serde_json::json!({"op": "time"}));
    let mut prev = "t".to_owned();
    for id in HOSTILE {
        props.insert(
            (*id).to_owned(),
            serde_json::json!({"type": "float", "default": 0.5}),
        );
        props.insert(
            format!("{id}_tex"),
            serde_json::json!({"type": "texture2d"}),
        );
        let sample = format!("{id}_sample");
        nodes.insert(
            sample.clone(),
            serde_json::json!({"op": "texture_sample", "in": {"texture": format!("@{id}_tex")}}),
        );
        nodes.insert(
            (*id).to_owned(),
            serde_json::json!({"op": "lerp", "in": {"a": prev, "b": format!("{sample}.x"), "t": format!("@{id}")}}),
        );
        prev = (*id).to_owned();
    }
    nodes.insert(
        "final_output".into(),
        serde_json::json!({"op": "surface_output", "lighting": "phong", "in": {"albedo": prev}}),
    );
    let text = serde_json::json!({"matgraph": 1, "properties": props, "nodes": nodes}).to_string();
    if let Err(e) = accepted_everywhere(&text, "every hostile name") {
        panic!("{e}");
    }
}

/// Text made to end a comment or an expression and start WGSL of its own.
const BREAKOUTS: &[&str] = &[
    "*/ fn evil() {}",
    "/* unclosed",
    "line\nfn evil() {}",
    "line\rfn evil() {}",
    "line\u{2028}fn evil() {}",
    "line\u{2029}fn evil() {}",
    "line\u{85}fn evil() {}",
    "line\u{b}fn evil() {}",
    "line\u{c}fn evil() {}",
    "nul\u{0}byte",
    "}; fn evil() { ",
    "x; }",
    "\"quoted\"",
    "\\",
    "// again",
    "\u{feff}bom",
    "\u{202e}rtl",
];

#[test]
fn breakout_strings_in_the_name_stay_in_the_comment() {
    for s in BREAKOUTS {
        let text = serde_json::json!({
            "matgraph": 1,
            "name": s,
            "properties": {"_C": {"type": "color", "display": s}},
            "nodes": {
                "c": {"op": "constant", "value": [1, 0, 0], "editor": {"x": 0, "y": 0, "note": s}},
                "out": {"op": "surface_output", "in": {"albedo": "c"}}
            },
            "editor": {"comment": s, "list": [s, {"s": s}]}
        })
        .to_string();
        if let Err(e) = accepted_everywhere(&text, s) {
            panic!("{s:?} as a name builds\n{e}");
        }
        let (wgsl, _) = answer(&text, &Options::default());
        let wgsl = wgsl.unwrap_or_default();
        // The name stays on the header comment's line: no line break of any kind gets through.
        let header = wgsl.lines().next().unwrap_or_default();
        assert!(header.starts_with("// Generated by matgraph"), "{header}");
        assert!(
            wgsl.lines().skip(1).all(|l| !l.contains("evil")),
            "{s:?} escaped the comment:\n{wgsl}"
        );
        assert!(
            !wgsl.contains([
                '\r', '\u{b}', '\u{c}', '\u{85}', '\u{2028}', '\u{2029}', '\0'
            ]),
            "{s:?}: a line break or NUL reached the WGSL"
        );
    }
}

#[test]
fn breakout_strings_in_sources_ids_and_settings_are_diagnostics() {
    let mut sources: Vec<String> = BREAKOUTS.iter().map(|s| (*s).to_owned()).collect();
    for s in BREAKOUTS {
        sources.push(format!("t{s}"));
        sources.push(format!("t.{s}"));
        sources.push(format!("@_C{s}"));
        sources.push(format!("@_C.{s}"));
    }
    for s in &sources {
        let wrap = |nodes: serde_json::Value| {
            serde_json::json!({
                "matgraph": 1,
                "properties": {"_C": {"type": "color"}},
                "nodes": nodes
            })
            .to_string()
        };
        let texts = [
            // As a source.
            wrap(serde_json::json!({
                "t": {"op": "time"},
                "out": {"op": "surface_output", "in": {"albedo": s}}
            })),
            // As a node id and as a property name.
            wrap(serde_json::json!({
                s.as_str(): {"op": "time"},
                "out": {"op": "surface_output", "in": {"albedo": s}}
            })),
            serde_json::json!({
                "matgraph": 1,
                "properties": {s.as_str(): {"type": "float"}},
                "nodes": {"out": {"op": "surface_output", "in": {"gloss": format!("@{s}")}}}
            })
            .to_string(),
            // As a port, an op, a setting, a swizzle mask, a property node's name, a type.
            wrap(serde_json::json!({
                "t": {"op": "time"},
                "out": {"op": "surface_output", "in": {s.as_str(): "t"}}
            })),
            wrap(serde_json::json!({
                "t": {"op": s},
                "out": {"op": "surface_output", "in": {"albedo": "t"}}
            })),
            wrap(serde_json::json!({
                "out": {"op": "surface_output", "lighting": s}
            })),
            wrap(serde_json::json!({
                "t": {"op": "time"},
                "w": {"op": "swizzle", "mask": s, "in": {"in": "t"}},
                "out": {"op": "surface_output", "in": {"albedo": "w"}}
            })),
            wrap(serde_json::json!({
                "p": {"op": "property", "name": s},
                "out": {"op": "surface_output", "in": {"albedo": "p"}}
            })),
            wrap(serde_json::json!({
                "c": {"op": "cast", "to": s, "in": {"in": 1}},
                "out": {"op": "surface_output", "in": {"albedo": "c"}}
            })),
        ];
        for text in &texts {
            for options in &OPTION_SETS {
                let (wgsl, diags) = answer(text, options);
                assert!(
                    wgsl.is_none(),
                    "{s:?} must not compile:\n{text}\n{}",
                    wgsl.unwrap_or_default()
                );
                assert!(diags.errors().all(|d| d.span.is_some()), "located");
            }
        }
    }
}

// A material's names can no longer be changed after checking: `Material`'s fields are private
// (it is the proof that `check` ran), so every name codegen sees is one the document's parser
// accepted as an identifier (`bad_node_id`, `bad_property_name` in the bad-input suite).
// Codegen still refuses a name that is not one (E0900), as defence in depth.

// ---------------------------------------------------------------------------------------------
// Files: atomic replacement.

const RED: &str = r#"{"matgraph": 1, "name": "red", "nodes": {
  "out": {"op": "surface_output", "in": {"albedo": [1, 0, 0]}}}}"#;
const LIT: &str = r#"{"matgraph": 1, "name": "lit", "properties": {"_T": {"type": "texture2d"}},
  "nodes": {"s": {"op": "texture_sample", "in": {"texture": "@_T"}},
  "out": {"op": "surface_output", "lighting": "blinn_phong", "in": {"albedo": "s.rgb"}}}}"#;

fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("list dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// Reads `path` until `stop`, checking every read is one of `allowed` in full. Returns reads.
fn watch(path: &Path, allowed: &[Vec<u8>], stop: &std::sync::atomic::AtomicBool) -> usize {
    let mut reads = 0;
    while !stop.load(std::sync::atomic::Ordering::Relaxed) {
        match std::fs::read(path) {
            Ok(bytes) => {
                assert!(
                    allowed.contains(&bytes),
                    "torn or mixed file: {} bytes, starts {:?}",
                    bytes.len(),
                    String::from_utf8_lossy(&bytes[..bytes.len().min(80)])
                );
                reads += 1;
            }
            Err(e) => panic!("the output vanished while being replaced: {e}"),
        }
    }
    reads
}

#[test]
fn concurrent_library_writes_never_tear() {
    use std::sync::atomic::{AtomicBool, Ordering};
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("out.wgsl");
    // Large enough that a torn write would be seen: 1 MiB of a and 1.5 MiB of b.
    let a = vec![b'a'; 1 << 20];
    let b = vec![b'b'; 3 << 19];
    std::fs::write(&path, &a).unwrap();
    let stop = AtomicBool::new(false);
    let allowed = [a.clone(), b.clone()];
    std::thread::scope(|s| {
        let reader = s.spawn(|| watch(&path, &allowed, &stop));
        let writers: Vec<_> = [&a, &b]
            .into_iter()
            .map(|bytes| {
                let path = &path;
                s.spawn(move || {
                    for _ in 0..100 {
                        matgraph_codegen::fs::write_atomic(path, bytes).expect("write");
                    }
                })
            })
            .collect();
        for w in writers {
            w.join().unwrap();
        }
        stop.store(true, Ordering::Relaxed);
        assert!(reader.join().unwrap() > 0);
    });
    assert_eq!(listing(dir.path()), ["out.wgsl"], "no temporary files left");
}

#[test]
fn concurrent_builds_never_tear() {
    use std::sync::atomic::{AtomicBool, Ordering};
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("red.json"), RED).unwrap();
    std::fs::write(dir.path().join("lit.json"), LIT).unwrap();
    let build_to = |material: &str, out: &str| {
        let status = Command::new(env!("CARGO_BIN_EXE_matgraph"))
            .args(["build", material, "-o", out, "--layout", "layout.json"])
            .current_dir(dir.path())
            .status()
            .expect("run matgraph");
        assert!(status.success());
    };
    // The two complete outputs.
    build_to("red.json", "red.wgsl");
    let red = std::fs::read(dir.path().join("red.wgsl")).unwrap();
    let red_layout = std::fs::read(dir.path().join("layout.json")).unwrap();
    build_to("lit.json", "lit.wgsl");
    let lit = std::fs::read(dir.path().join("lit.wgsl")).unwrap();
    let lit_layout = std::fs::read(dir.path().join("layout.json")).unwrap();
    assert_ne!(red, lit);
    build_to("red.json", "out.wgsl");
    let before = listing(dir.path());
    let stop = AtomicBool::new(false);
    let (out, layout) = (dir.path().join("out.wgsl"), dir.path().join("layout.json"));
    let (outs, layouts) = ([red, lit], [red_layout, lit_layout]);
    std::thread::scope(|s| {
        let readers = [
            s.spawn(|| watch(&out, &outs, &stop)),
            s.spawn(|| watch(&layout, &layouts, &stop)),
        ];
        let builders: Vec<_> = ["red.json", "lit.json"]
            .into_iter()
            .map(|m| {
                let build_to = &build_to;
                s.spawn(move || {
                    for _ in 0..15 {
                        build_to(m, "out.wgsl");
                    }
                })
            })
            .collect();
        for b in builders {
            b.join().unwrap();
        }
        stop.store(true, Ordering::Relaxed);
        for r in readers {
            assert!(r.join().unwrap() > 0);
        }
    });
    assert_eq!(listing(dir.path()), before, "no temporary files left");
}

#[test]
fn failed_builds_leave_the_old_output() {
    let dir = tempfile::tempdir().expect("temp dir");
    let old: &[u8] = b"// the previous shader\n";
    let old_layout: &[u8] = b"{\"previous\": true}\n";
    let broken = [
        ("syntax.json", "{\"matgraph\": 1, \"nodes\": {".to_owned()),
        ("type.json", RED.replace("[1, 0, 0]", "[1, 0]")),
        ("deep.json", nested("", "[", "]", 5000, "")),
        ("not_utf8.json", String::new()),
    ];
    for (name, text) in &broken {
        std::fs::write(dir.path().join(name), text).unwrap();
    }
    std::fs::write(dir.path().join("not_utf8.json"), b"{\"name\": \"\xff\"}").unwrap();
    std::fs::write(dir.path().join("red.json"), RED).unwrap();
    std::fs::write(dir.path().join("out.wgsl"), old).unwrap();
    std::fs::write(dir.path().join("layout.json"), old_layout).unwrap();
    let before = listing(dir.path());
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_matgraph"))
            .args(args)
            .current_dir(dir.path())
            .output()
            .expect("run matgraph")
    };
    for (name, _) in &broken {
        let out = run(&["build", name, "-o", "out.wgsl", "--layout", "layout.json"]);
        assert!(!out.status.success(), "{name} must fail");
        assert_eq!(
            std::fs::read(dir.path().join("out.wgsl")).unwrap(),
            old,
            "{name}"
        );
        assert_eq!(
            std::fs::read(dir.path().join("layout.json")).unwrap(),
            old_layout,
            "{name}"
        );
    }
    // A good build whose layout cannot be written leaves the shader alone too.
    let out = run(&[
        "build",
        "red.json",
        "-o",
        "out.wgsl",
        "--layout",
        "missing/layout.json",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(std::fs::read(dir.path().join("out.wgsl")).unwrap(), old);
    assert_eq!(listing(dir.path()), before, "no temporary files left");
}

#[test]
fn a_failed_write_leaves_no_temporary_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    // Renaming a file over a non-empty directory fails after the temporary file was written.
    let target = dir.path().join("out.wgsl");
    std::fs::create_dir(&target).unwrap();
    std::fs::write(target.join("keep"), "x").unwrap();
    assert!(matgraph_codegen::fs::write_atomic(&target, b"new").is_err());
    assert_eq!(listing(dir.path()), ["out.wgsl"]);
    assert_eq!(listing(&target), ["keep"]);
    // A path that names no file, and a missing directory.
    assert!(matgraph_codegen::fs::write_atomic(Path::new("/"), b"x").is_err());
    assert!(matgraph_codegen::fs::write_atomic(&dir.path().join("no/such.wgsl"), b"x").is_err());
    assert_eq!(listing(dir.path()), ["out.wgsl"]);
}

// ---------------------------------------------------------------------------------------------
// Fuzz findings (docs/fuzzing.md), each minimised.

/// compile_bytes, finding 1: a JSON syntax error right after a multi-byte character got the
/// span `offset..offset + 1`, which ends inside the character; rendering it sliced the text
/// there and panicked.
#[test]
fn fuzz_json_error_at_a_multibyte_character() {
    for text in [
        "{\"matgraph\": 1, \"nodes\": \u{7cb}}",
        "{\"op\": €",
        "[1, 😀]",
        "\u{7cb}",
        "{\"a\": 1}\u{2028}",
    ] {
        let diags = errors_of(text);
        let d = first_error(&diags, codes::JSON_SYNTAX);
        let (s, e) = d.span.expect("located");
        assert!(text.is_char_boundary(s) && text.is_char_boundary(e));
        assert!(e > s, "covers the character");
    }
}
