//! The editor's subgraph actions (spec section 10): "Convert selection to subgraph" (Ctrl+Shift+G)
//! writes `lib/<node>.json` beside the material, which `matgraph build` accepts, and one node
//! using it replaces the selection, one undo step, with the same WGSL (its local names aside); the new
//! node shows the file's ports; Ctrl+E finds its file.

mod common;

use common::example;
use egui::{Key, Modifiers};
use matgraph_editor::Session;

/// WGSL with the generated local names and the header line left out (they name nodes).
fn shape(wgsl: &str) -> String {
    let mut out = String::new();
    for line in wgsl.lines().filter(|l| !l.starts_with("//")) {
        let mut l = line.to_owned();
        for prefix in ["n_", "in_", "_e"] {
            while let Some(at) = l.find(prefix) {
                let end = l[at..]
                    .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                    .map_or(l.len(), |e| at + e);
                l.replace_range(at..end, "#");
            }
        }
        out.push_str(&l);
        out.push('\n');
    }
    out
}

fn wgsl(text: &str, file: &std::path::Path) -> String {
    let place = matgraph_graph::check::Place::file(file);
    let (r, d) = matgraph_codegen::build_at(text, &place, &Default::default());
    r.unwrap_or_else(|| panic!("{}", d.render("m.json", text)))
        .1
        .wgsl
}

#[test]
fn a_selection_becomes_a_subgraph_file_and_one_node_with_the_same_code() {
    let dir = tempfile::tempdir().expect("a folder");
    let file = dir.path().join("rim.json");
    std::fs::copy(example("rim_light.json"), &file).expect("copied");
    let before = std::fs::read_to_string(&file).expect("text");
    let mut s = Session::open(&file).expect("opens");
    let selection: Vec<String> = [
        "n_view",
        "v_view",
        "n_dot_v",
        "edge",
        "edge01",
        "rim_shape",
        "rim",
    ]
    .map(String::from)
    .to_vec();
    let written = s.convert_to_subgraph(&selection).expect("converted");
    assert_eq!(written, dir.path().join("lib/n_view.json"));
    assert!(s.status.contains("converted 7 nodes"), "{}", s.status);
    // The file builds on its own, and the material builds to the same code.
    let sub = std::fs::read_to_string(&written).expect("the subgraph");
    let (m, d) = matgraph_graph::compile(&sub);
    assert!(m.is_some(), "{d:?}");
    let after = s.doc().to_text();
    assert_eq!(shape(&wgsl(&after, &file)), shape(&wgsl(&before, &file)));
    // The node shows the file's ports, and Ctrl+E finds the file.
    let node = s
        .doc()
        .nodes()
        .find(|n| n.op() == Some("subgraph"))
        .expect("the node")
        .id
        .to_owned();
    let def = s
        .doc()
        .node(&node)
        .and_then(|n| n.def())
        .expect("a definition");
    assert!(def.inputs.iter().any(|p| p.name == "_RimPower"));
    assert_eq!(s.subgraph_file(&node), Some(written.clone()));
    // One step undoes it.
    s.undo();
    assert_eq!(s.doc().to_text(), before);
    // A second conversion takes a free name.
    let again = s.convert_to_subgraph(&selection).expect("converted again");
    assert_eq!(again, dir.path().join("lib/n_view_2.json"));
}

#[test]
fn an_unsaved_material_or_an_output_is_refused_and_said() {
    let mut s = Session::new_graph();
    assert!(s.convert_to_subgraph(&["out".to_owned()]).is_err());
    assert!(s.status.contains("save the material first"), "{}", s.status);
    let dir = tempfile::tempdir().expect("a folder");
    let file = dir.path().join("m.json");
    std::fs::copy(example("rim_light.json"), &file).expect("copied");
    let mut s = Session::open(&file).expect("opens");
    let before = s.doc().to_text();
    assert!(s.convert_to_subgraph(&["out".to_owned()]).is_err());
    assert!(s.status.contains("output node"), "{}", s.status);
    assert_eq!(s.doc().to_text(), before);
    assert!(!dir.path().join("lib").exists());
}

/// The keys reach the session: Ctrl+A then Ctrl+Shift+G on a material whose output would be in
/// the selection is refused with the reason in the status bar.
#[test]
fn ctrl_shift_g_converts_the_selection() {
    let dir = tempfile::tempdir().expect("a folder");
    let file = dir.path().join("m.json");
    std::fs::copy(example("rim_light.json"), &file).expect("copied");
    let mut h = common::harness(Session::open(&file).expect("opens"));
    h.run_steps(2);
    h.key_press_modifiers(Modifiers::COMMAND, Key::A);
    h.run_steps(1);
    h.key_press_modifiers(Modifiers::COMMAND | Modifiers::SHIFT, Key::G);
    h.run_steps(2);
    let status = h.state().session.status.clone();
    assert!(status.contains("cannot convert to a subgraph"), "{status}");
    assert!(status.contains("output node"), "{status}");
}
