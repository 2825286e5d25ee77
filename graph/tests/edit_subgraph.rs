//! "Convert selection to subgraph" (spec section 10): the selected nodes become a subgraph file
//! that `matgraph build` accepts, one node using it takes their place in one undo step, and the
//! material computes what it computed before.

#[path = "common/ir_tree.rs"]
mod ir_tree;
use ir_tree::computes;

use matgraph_graph::Material;
use matgraph_graph::edit::{Doc, Session, extract};
use std::path::Path;

fn example(name: &str) -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../examples")
            .join(name),
    )
    .expect("the example")
}

fn ids(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| (*s).to_owned()).collect()
}

/// Converts `selection` of `text` in a folder of its own; the material before, the session
/// after, and the folder.
fn convert(text: &str, selection: &[&str]) -> (Material, Session, tempfile::TempDir) {
    let dir = tempfile::tempdir().expect("a folder");
    let mut doc = Doc::open(text).expect("opens");
    doc.set_folder(Some(dir.path().to_owned()));
    let (before, d) = doc.compile();
    let before = before.unwrap_or_else(|| panic!("{d:?}"));
    let e = extract::extract(&doc, &before, &ids(selection), "lib/part.json").expect("converts");
    std::fs::create_dir_all(dir.path().join("lib")).expect("lib/");
    std::fs::write(dir.path().join("lib/part.json"), &e.subgraph).expect("written");
    let mut s = Session::new(doc);
    extract::apply(&mut s, &e).expect("applied");
    (before, s, dir)
}

#[test]
fn the_rim_of_rim_light_becomes_a_subgraph_that_computes_the_same() {
    let text = example("rim_light.json");
    let selection = [
        "n_view",
        "v_view",
        "n_dot_v",
        "edge",
        "edge01",
        "rim_shape",
        "rim",
    ];
    let (before, s, dir) = convert(&text, &selection);
    let doc = s.doc();
    for id in selection {
        assert!(!doc.contains_node(id), "{id} is gone");
    }
    let node = doc
        .nodes()
        .find(|n| n.op() == Some("subgraph"))
        .expect("the subgraph node");
    // Its ports are the file's: the properties it reads, and the rim it computes.
    let def = node.def().expect("a definition");
    let inputs: Vec<&str> = def.inputs.iter().map(|p| p.name).collect();
    assert!(
        inputs.contains(&"_RimPower") && inputs.contains(&"_RimStart"),
        "{inputs:?}"
    );
    assert_eq!(def.outputs.len(), 1);
    // The subgraph file builds on its own.
    let sub = std::fs::read_to_string(dir.path().join("lib/part.json")).expect("the file");
    let (m, d) = matgraph_graph::compile(&sub);
    assert!(m.is_some(), "{d:?}\n{sub}");
    // The material computes what it did.
    let (after, d) = doc.compile();
    let after = after.unwrap_or_else(|| panic!("{d:?}\n{}", doc.to_text()));
    assert_eq!(computes(&after), computes(&before));
    // One step undoes it all.
    let mut s = s;
    assert!(s.undo());
    assert_eq!(
        s.doc().to_text(),
        Doc::open(&text).expect("opens").to_text()
    );
}

#[test]
fn crossing_wires_with_swizzles_and_textures_become_typed_ports() {
    // The albedo chain of the seed's material: a texture property and a swizzle cross in, a
    // value with a swizzle crosses out.
    let text = example("bumped_specular.json");
    let (before, s, _dir) = convert(&text, &["albedo", "tint"]);
    let (after, d) = s.doc().compile();
    let after = after.unwrap_or_else(|| panic!("{d:?}\n{}", s.doc().to_text()));
    assert_eq!(computes(&after), computes(&before));
}

#[test]
fn a_selection_that_would_read_itself_is_refused() {
    // a -> b -> c with b outside: one node for {a, c} would read b, which reads it.
    let text = r#"{ "matgraph": 1, "nodes": {
      "a": { "op": "add", "in": { "a": 0.1, "b": 0.2 } },
      "b": { "op": "multiply", "in": { "a": "a", "b": 2.0 } },
      "c": { "op": "add", "in": { "a": "b", "b": "a" } },
      "out": { "op": "surface_output", "lighting": "unlit", "in": { "alpha": "c" } } } }"#;
    let doc = Doc::open(text).expect("opens");
    let (m, _) = doc.compile();
    let m = m.expect("compiles");
    let e = extract::extract(&doc, &m, &ids(&["a", "c"]), "lib/x.json").unwrap_err();
    assert!(e.0.contains("cycle"), "{e}");
    let e = extract::extract(&doc, &m, &ids(&["out"]), "lib/x.json").unwrap_err();
    assert!(e.0.contains("output node"), "{e}");
}
