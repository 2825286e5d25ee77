//! Subgraphs (spec section 10): a material that uses one compiles to what its nodes written in
//! place compile to; every cross-file mistake is a located error in the file that names it.

#[path = "common/ir_tree.rs"]
mod ir_tree;
use ir_tree::computes as ops;

use matgraph_graph::check::Place;
use matgraph_graph::{Diagnostic, Diagnostics, Material, Settings};
use std::path::Path;

/// A folder of files: `(relative path, text)`.
fn folder(files: &[(&str, &str)]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("a temporary folder");
    for (name, text) in files {
        let path = dir.path().join(name);
        std::fs::create_dir_all(path.parent().expect("a parent")).expect("folders");
        std::fs::write(path, text).expect("a file");
    }
    dir
}

fn compile(dir: &Path, name: &str) -> (Option<Material>, Diagnostics) {
    let path = dir.join(name);
    let text = std::fs::read_to_string(&path).expect("the material");
    matgraph_graph::compile_at(&text, &Place::file(&path), &Settings::default())
}

fn compiled(dir: &Path, name: &str) -> Material {
    let (m, d) = compile(dir, name);
    m.unwrap_or_else(|| panic!("{name}: {d:?}"))
}

fn error(d: &Diagnostics, code: &str) -> Diagnostic {
    d.errors()
        .find(|x| x.code == code)
        .cloned()
        .unwrap_or_else(|| panic!("no {code} in {d:?}"))
}

const HALF_LAMBERT: &str = r#"{
  "matgraph": 1,
  "properties": {
    "albedo": { "type": "float3", "default": [0.5, 0.5, 0.5] },
    "wrap": { "type": "range", "min": 0, "max": 1, "default": 0.5 }
  },
  "nodes": {
    "n": { "op": "normal" },
    "l": { "op": "light_dir" },
    "n_dot_l": { "op": "dot", "in": { "a": "n", "b": "l" } },
    "shifted": { "op": "add", "in": { "a": "n_dot_l", "b": "@wrap" } },
    "span": { "op": "add", "in": { "a": 1.0, "b": "@wrap" } },
    "diffuse": { "op": "divide", "in": { "a": "shifted", "b": "span" } },
    "lit": { "op": "multiply", "in": { "a": "@albedo", "b": "diffuse" } }
  },
  "subgraph": { "outputs": { "lit": "lit", "diffuse": "diffuse.x" } }
}"#;

const USES_IT: &str = r#"{
  "matgraph": 1,
  "properties": { "_Color": { "type": "color", "default": [1, 0.5, 0.25, 1] } },
  "nodes": {
    "wrap": { "op": "subgraph", "graph": "lib/half_lambert.json",
              "in": { "albedo": "@_Color.rgb", "wrap": 0.25 } },
    "out": { "op": "surface_output", "lighting": "unlit", "in": { "albedo": "wrap.lit" } }
  }
}"#;

/// The same nodes written in place.
const IN_PLACE: &str = r#"{
  "matgraph": 1,
  "properties": { "_Color": { "type": "color", "default": [1, 0.5, 0.25, 1] } },
  "nodes": {
    "n": { "op": "normal" },
    "l": { "op": "light_dir" },
    "n_dot_l": { "op": "dot", "in": { "a": "n", "b": "l" } },
    "shifted": { "op": "add", "in": { "a": "n_dot_l", "b": 0.25 } },
    "span": { "op": "add", "in": { "a": 1.0, "b": 0.25 } },
    "diffuse": { "op": "divide", "in": { "a": "shifted", "b": "span" } },
    "lit": { "op": "multiply", "in": { "a": "@_Color.rgb", "b": "diffuse" } },
    "out": { "op": "surface_output", "lighting": "unlit", "in": { "albedo": "lit" } }
  }
}"#;

#[test]
fn a_subgraph_compiles_as_if_written_in_place() {
    let dir = folder(&[
        ("lib/half_lambert.json", HALF_LAMBERT),
        ("mat.json", USES_IT),
        ("in_place.json", IN_PLACE),
    ]);
    let used = compiled(dir.path(), "mat.json");
    let written = compiled(dir.path(), "in_place.json");
    assert_eq!(ops(&used), ops(&written));
    // Names trace to the using node and the inner node.
    let nodes = &used.module().nodes;
    assert!(nodes.iter().any(|n| n == "wrap__n_dot_l"), "{nodes:?}");
    assert!(used.output("wrap__lit", None).is_some());
    assert_eq!(used.files(), [dir.path().join("lib/half_lambert.json")]);
}

#[test]
fn a_subgraph_used_twice_with_the_same_inputs_costs_nothing_more() {
    let twice = r#"{
      "matgraph": 1,
      "properties": { "_Color": { "type": "color", "default": [1, 0.5, 0.25, 1] } },
      "nodes": {
        "a": { "op": "subgraph", "graph": "lib/half_lambert.json", "in": { "albedo": "@_Color.rgb", "wrap": 0.25 } },
        "b": { "op": "subgraph", "graph": "lib/half_lambert.json", "in": { "albedo": "@_Color.rgb", "wrap": 0.25 } },
        "sum": { "op": "add", "in": { "a": "a.lit", "b": "b.lit" } },
        "out": { "op": "surface_output", "lighting": "unlit", "in": { "albedo": "sum" } }
      }
    }"#;
    let once = r#"{
      "matgraph": 1,
      "properties": { "_Color": { "type": "color", "default": [1, 0.5, 0.25, 1] } },
      "nodes": {
        "a": { "op": "subgraph", "graph": "lib/half_lambert.json", "in": { "albedo": "@_Color.rgb", "wrap": 0.25 } },
        "sum": { "op": "add", "in": { "a": "a.lit", "b": "a.lit" } },
        "out": { "op": "surface_output", "lighting": "unlit", "in": { "albedo": "sum" } }
      }
    }"#;
    let dir = folder(&[
        ("lib/half_lambert.json", HALF_LAMBERT),
        ("twice.json", twice),
        ("once.json", once),
    ]);
    let (twice, once) = (
        compiled(dir.path(), "twice.json"),
        compiled(dir.path(), "once.json"),
    );
    assert_eq!(ops(&twice), ops(&once));
    // The file is read once.
    assert_eq!(twice.files().len(), 1);
}

#[test]
fn open_inputs_take_the_property_defaults_and_outputs_keep_their_swizzles() {
    let mat = r#"{
      "matgraph": 1,
      "nodes": {
        "wrap": { "op": "subgraph", "graph": "lib/half_lambert.json" },
        "out": { "op": "surface_output", "lighting": "unlit", "in": { "albedo": "wrap.lit", "alpha": "wrap.diffuse" } }
      }
    }"#;
    let in_place = r#"{
      "matgraph": 1,
      "nodes": {
        "n": { "op": "normal" },
        "l": { "op": "light_dir" },
        "n_dot_l": { "op": "dot", "in": { "a": "n", "b": "l" } },
        "shifted": { "op": "add", "in": { "a": "n_dot_l", "b": 0.5 } },
        "span": { "op": "add", "in": { "a": 1.0, "b": 0.5 } },
        "diffuse": { "op": "divide", "in": { "a": "shifted", "b": "span" } },
        "lit": { "op": "multiply", "in": { "a": [0.5, 0.5, 0.5], "b": "diffuse" } },
        "out": { "op": "surface_output", "lighting": "unlit", "in": { "albedo": "lit", "alpha": "diffuse.x" } }
      }
    }"#;
    let dir = folder(&[
        ("lib/half_lambert.json", HALF_LAMBERT),
        ("mat.json", mat),
        ("in_place.json", in_place),
    ]);
    assert_eq!(
        ops(&compiled(dir.path(), "mat.json")),
        ops(&compiled(dir.path(), "in_place.json"))
    );
}

#[test]
fn subgraphs_nest_and_paths_are_relative_to_the_using_file() {
    let inner = r#"{ "matgraph": 1,
      "properties": { "k": { "type": "float", "default": 2 } },
      "nodes": { "twice": { "op": "multiply", "in": { "a": "@k", "b": 2.0 } } },
      "subgraph": { "outputs": { "out": "twice" } } }"#;
    let outer = r#"{ "matgraph": 1,
      "properties": { "k": { "type": "float", "default": 1 } },
      "nodes": { "q": { "op": "subgraph", "graph": "deeper/inner.json", "in": { "k": "@k" } },
                 "plus": { "op": "add", "in": { "a": "q.out", "b": 1.0 } } },
      "subgraph": { "outputs": { "out": "plus" } } }"#;
    let mat = r#"{ "matgraph": 1,
      "properties": { "_K": { "type": "range", "min": 0, "max": 1, "default": 0.5 } },
      "nodes": { "o": { "op": "subgraph", "graph": "lib/outer.json", "in": { "k": "@_K" } },
                 "out": { "op": "surface_output", "lighting": "unlit", "in": { "albedo": "o.out" } } } }"#;
    let dir = folder(&[
        ("lib/deeper/inner.json", inner),
        ("lib/outer.json", outer),
        ("mat.json", mat),
    ]);
    let m = compiled(dir.path(), "mat.json");
    assert!(m.module().nodes.iter().any(|n| n == "o__q__twice"));
    assert_eq!(m.files().len(), 2);
    // A subgraph checks on its own too: its outputs are values a test can read.
    let outer = compiled(&dir.path().join("lib"), "outer.json");
    assert_eq!(outer.subgraph_outputs()[0].0, "out");
}

#[test]
fn a_missing_file_an_absolute_path_and_a_material_are_located_at_graph() {
    let mat = |graph: &str| {
        format!(
            r#"{{ "matgraph": 1, "nodes": {{
              "s": {{ "op": "subgraph", "graph": {graph:?} }},
              "out": {{ "op": "surface_output", "in": {{ "albedo": "s.lit" }} }} }} }}"#
        )
    };
    let dir = folder(&[
        ("missing.json", &mat("lib/nope.json")),
        ("absolute.json", &mat("/etc/lib.json")),
        ("material.json", &mat("other.json")),
        ("other.json", IN_PLACE),
    ]);
    let (m, d) = compile(dir.path(), "missing.json");
    assert!(m.is_none());
    let e = error(&d, "E0402");
    assert_eq!(e.pointer, "/nodes/s/graph");
    assert!(e.span.is_some() && e.file.is_none());
    assert!(e.message.contains("nope.json"), "{}", e.message);
    let (_, d) = compile(dir.path(), "absolute.json");
    assert_eq!(error(&d, "E0401").pointer, "/nodes/s/graph");
    let (_, d) = compile(dir.path(), "material.json");
    let e = error(&d, "E0403");
    assert_eq!(e.pointer, "/nodes/s/graph");
    assert!(e.message.contains("not a subgraph"), "{}", e.message);
}

#[test]
fn an_unknown_port_and_a_type_mismatch_are_located_at_the_using_node() {
    let mat = r#"{ "matgraph": 1, "nodes": {
      "wrap": { "op": "subgraph", "graph": "lib/half_lambert.json", "in": { "albdo": [1, 0, 0], "wrap": true } },
      "out": { "op": "surface_output", "in": { "albedo": "wrap.lit" } } } }"#;
    let dir = folder(&[("lib/half_lambert.json", HALF_LAMBERT), ("mat.json", mat)]);
    let (m, d) = compile(dir.path(), "mat.json");
    assert!(m.is_none());
    let unknown = error(&d, "E0104");
    assert_eq!(unknown.pointer, "/nodes/wrap/in/albdo");
    assert!(
        unknown.message.contains("half_lambert.json"),
        "{}",
        unknown.message
    );
    assert!(
        unknown
            .notes
            .iter()
            .any(|n| n.contains("did you mean `albedo`")),
        "{:?}",
        unknown.notes
    );
    let mismatch = d
        .errors()
        .find(|x| x.pointer == "/nodes/wrap/in/wrap")
        .unwrap_or_else(|| panic!("{d:?}"));
    assert!(mismatch.file.is_none());
}

#[test]
fn a_cycle_of_files_is_named_in_full() {
    let a = r#"{ "matgraph": 1, "nodes": { "b": { "op": "subgraph", "graph": "b.json" } },
                 "subgraph": { "outputs": { "out": "b.out" } } }"#;
    let b = r#"{ "matgraph": 1, "nodes": { "a": { "op": "subgraph", "graph": "a.json" } },
                 "subgraph": { "outputs": { "out": "a.out" } } }"#;
    let mat = r#"{ "matgraph": 1, "nodes": {
      "a": { "op": "subgraph", "graph": "lib/a.json" },
      "out": { "op": "surface_output", "in": { "albedo": "a.out" } } } }"#;
    let dir = folder(&[("lib/a.json", a), ("lib/b.json", b), ("mat.json", mat)]);
    let (m, d) = compile(dir.path(), "mat.json");
    assert!(m.is_none());
    let e = error(&d, "E0404");
    // Located in the file that closes the cycle, at its node.
    assert_eq!(e.pointer, "/nodes/a/graph");
    let file = e.file.as_ref().expect("in b.json");
    assert!(file.name.ends_with("b.json"), "{}", file.name);
    assert!(
        e.message.contains("a.json -> ") && e.message.contains("b.json -> "),
        "{}",
        e.message
    );
    // A subgraph that uses itself.
    let me = r#"{ "matgraph": 1, "nodes": { "me": { "op": "subgraph", "graph": "me.json" } },
                  "subgraph": { "outputs": { "out": "me.out" } } }"#;
    let dir = folder(&[("me.json", me)]);
    let (_, d) = compile(dir.path(), "me.json");
    assert!(error(&d, "E0404").message.contains("me.json -> "));
}

#[test]
fn an_error_inside_a_subgraph_is_located_in_its_file_and_names_the_use() {
    let broken = r#"{
  "matgraph": 1,
  "properties": { "x": { "type": "float", "default": 1 } },
  "nodes": {
    "twice": { "op": "mulitply", "in": { "a": "@x", "b": 2.0 } }
  },
  "subgraph": { "outputs": { "out": "twice" } }
}"#;
    let mat = r#"{ "matgraph": 1, "nodes": {
      "use_it": { "op": "subgraph", "graph": "lib/broken.json" },
      "out": { "op": "surface_output", "in": { "albedo": "use_it.out" } } } }"#;
    let dir = folder(&[("lib/broken.json", broken), ("mat.json", mat)]);
    let (m, d) = compile(dir.path(), "mat.json");
    assert!(m.is_none());
    let e = error(&d, "E0008");
    assert_eq!(e.pointer, "/nodes/twice/op");
    let file = e.file.as_ref().expect("located in the subgraph");
    assert!(file.name.ends_with("broken.json"));
    assert!(
        e.notes.iter().any(|n| n.contains("used by node `use_it`")),
        "{:?}",
        e.notes
    );
    // Rendered at the subgraph's line and column.
    let text = std::fs::read_to_string(dir.path().join("mat.json")).expect("text");
    let shown = d.render("mat.json", &text);
    assert!(shown.contains("broken.json:5:"), "{shown}");
    let json = d.to_json("mat.json", &text);
    let item = json
        .as_array()
        .and_then(|a| a.iter().find(|x| x["code"] == "E0008"))
        .expect("E0008 in JSON");
    assert!(
        item["file"]
            .as_str()
            .is_some_and(|f| f.ends_with("broken.json"))
    );
    assert_eq!(item["line"], 5);
}

#[test]
fn a_subgraph_cannot_hold_an_output_node() {
    let bad = r#"{ "matgraph": 1, "nodes": {
        "c": { "op": "constant", "value": 1 },
        "out": { "op": "surface_output" } },
      "subgraph": { "outputs": { "out": "c" } } }"#;
    let dir = folder(&[("bad.json", bad)]);
    let (m, d) = compile(dir.path(), "bad.json");
    assert!(m.is_none());
    assert_eq!(error(&d, "E0203").pointer, "/nodes/out");
}
