//! `matgraph schema`: a draft-07 JSON Schema generated from the node catalog. Every example
//! validates against it; typical mistakes do not; it lists every op with its settings and
//! input ports; the command prints exactly the library's schema.

use matgraph_graph::catalog;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::process::Command;

fn schema() -> Value {
    matgraph_codegen::schema::schema()
}

fn validator() -> jsonschema::Validator {
    jsonschema::draft7::new(&schema()).expect("the schema compiles")
}

fn materials() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for dir in ["examples", "examples/lib", "examples/build_step/materials"] {
        files.extend(matgraph_codegen::build::materials_in(&root.join(dir)).unwrap());
    }
    assert!(files.len() >= 12, "{files:?}");
    files
}

fn errors(v: &jsonschema::Validator, doc: &Value) -> Vec<String> {
    v.iter_errors(doc)
        .map(|e| format!("{} at {}", e, e.instance_path()))
        .collect()
}

#[test]
fn the_schema_is_valid_draft_07() {
    assert!(jsonschema::draft7::meta::is_valid(&schema()));
}

#[test]
fn every_example_validates() {
    let v = validator();
    for path in materials() {
        let doc: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let errs = errors(&v, &doc);
        assert!(errs.is_empty(), "{}: {errs:#?}", path.display());
    }
}

#[test]
fn a_schema_reference_in_the_document_is_valid_and_compiles() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/bumped_specular.json");
    let mut doc: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    doc["$schema"] = json!("./matgraph.schema.json");
    assert!(validator().is_valid(&doc));
    let text = serde_json::to_string_pretty(&doc).unwrap();
    let (m, d) = matgraph_graph::compile(&text);
    assert!(m.is_some(), "{}", d.render("doc.json", &text));
}

#[test]
fn mistakes_the_compiler_rejects_are_schema_errors() {
    let v = validator();
    let base = json!({
        "matgraph": 1,
        "properties": { "_C": { "type": "color", "default": [1, 1, 1, 1] } },
        "nodes": { "out": { "op": "surface_output", "lighting": "lambert", "in": { "albedo": "@_C.rgb" } } }
    });
    assert!(v.is_valid(&base), "{:#?}", errors(&v, &base));
    let broken: Vec<(&str, Value)> = vec![
        ("no version", json!({ "nodes": {} })),
        ("version 2", json!({ "matgraph": 2, "nodes": {} })),
        (
            "unknown top field",
            json!({ "matgraph": 1, "nodes": {}, "propertys": {} }),
        ),
        (
            "unknown op",
            json!({ "matgraph": 1, "nodes": { "x": { "op": "multiplx" } } }),
        ),
        (
            "unknown input",
            json!({ "matgraph": 1, "nodes": { "x": { "op": "multiply", "in": { "c": 1 } } } }),
        ),
        (
            "unknown setting",
            json!({ "matgraph": 1, "nodes": { "out": { "op": "surface_output", "lightning": "lambert" } } }),
        ),
        (
            "bad choice",
            json!({ "matgraph": 1, "nodes": { "out": { "op": "surface_output", "lighting": "toon" } } }),
        ),
        (
            "setting out of range",
            json!({ "matgraph": 1, "nodes": { "u": { "op": "uv", "set": 2 } } }),
        ),
        (
            "missing required setting",
            json!({ "matgraph": 1, "nodes": { "c": { "op": "cast" } } }),
        ),
        (
            "bad type name",
            json!({ "matgraph": 1, "nodes": { "c": { "op": "cast", "to": "float5" } } }),
        ),
        (
            "bad node id",
            json!({ "matgraph": 1, "nodes": { "1x": { "op": "time" } } }),
        ),
        (
            "a source that is an object",
            json!({ "matgraph": 1, "nodes": { "x": { "op": "negate", "in": { "in": { "op": "time" } } } } }),
        ),
        (
            "a literal of 5 numbers",
            json!({ "matgraph": 1, "nodes": { "x": { "op": "negate", "in": { "in": [1, 2, 3, 4, 5] } } } }),
        ),
        (
            "unknown property type",
            json!({ "matgraph": 1, "properties": { "_P": { "type": "float5" } }, "nodes": {} }),
        ),
        (
            "float3 default of 2 numbers",
            json!({ "matgraph": 1, "properties": { "_P": { "type": "float3", "default": [1, 2] } }, "nodes": {} }),
        ),
        (
            "range without max",
            json!({ "matgraph": 1, "properties": { "_P": { "type": "range", "min": 0 } }, "nodes": {} }),
        ),
        (
            "min on a float",
            json!({ "matgraph": 1, "properties": { "_P": { "type": "float", "min": 0 } }, "nodes": {} }),
        ),
        (
            "bad texture default",
            json!({ "matgraph": 1, "properties": { "_T": { "type": "texture2d", "default": "red" } }, "nodes": {} }),
        ),
        (
            "matrix default of 4",
            json!({ "matgraph": 1, "properties": { "_M": { "type": "float4x4", "default": [1, 0, 0, 1] } }, "nodes": {} }),
        ),
        (
            "test without expect",
            json!({ "matgraph": 1, "nodes": {}, "tests": [ { "name": "t" } ] }),
        ),
        (
            "unknown test input",
            json!({ "matgraph": 1, "nodes": {}, "tests": [ { "inputs": { "lightdir": [0, 0, 1] }, "expect": 1 } ] }),
        ),
        (
            "test input of the wrong width",
            json!({ "matgraph": 1, "nodes": {}, "tests": [ { "inputs": { "uv": [0, 0, 1] }, "expect": 1 } ] }),
        ),
        (
            "negative tolerance",
            json!({ "matgraph": 1, "nodes": {}, "tests": [ { "expect": 1, "tolerance": -1 } ] }),
        ),
    ];
    for (what, doc) in broken {
        assert!(!v.is_valid(&doc), "{what}: the schema accepts {doc}");
        // The compiler rejects each of them too: the schema is no stricter than matgraph.
        let text = doc.to_string();
        let (_, d) = matgraph_graph::compile(&text);
        assert!(d.has_errors(), "{what}: the compiler accepts {doc}");
    }
}

#[test]
fn every_op_is_listed_with_its_settings_and_ports() {
    let s = schema();
    let ops: Vec<&str> = s["definitions"]["node"]["properties"]["op"]["enum"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| o.as_str().unwrap())
        .collect();
    let catalog_ops: Vec<&str> = catalog::all().iter().map(|d| d.op).collect();
    assert_eq!(ops, catalog_ops);
    for def in catalog::all() {
        let d = &s["definitions"][format!("op_{}", def.op)];
        let ports = d["properties"]["in"]["properties"].as_object().unwrap();
        let names: Vec<&str> = ports.keys().map(String::as_str).collect();
        let want: Vec<&str> = def.inputs.iter().map(|p| p.name).collect();
        assert_eq!(names, want, "{}", def.op);
        for st in def.settings {
            assert!(
                d["properties"][st.name].is_object(),
                "{}.{}",
                def.op,
                st.name
            );
            let required = d["required"].as_array().unwrap().contains(&json!(st.name));
            assert_eq!(required, st.required, "{}.{}", def.op, st.name);
        }
        assert!(d["description"].as_str().unwrap().starts_with(def.doc));
    }
}

#[test]
fn the_command_prints_the_schema() {
    let o = Command::new(env!("CARGO_BIN_EXE_matgraph"))
        .arg("schema")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    let printed: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(printed, schema());
}
