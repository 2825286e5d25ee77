//! The canvas driven like a user drives it, in an egui_kittest harness: pointer and key events
//! only (the canvas view is fixed and unscaled, so that positions are predictable).

mod common;

use common::*;
use egui::{Key, Modifiers, Pos2};
use egui_kittest::kittest::Queryable;
use matgraph_editor::Session;
use matgraph_graph::edit::{InPort, Input};

fn ops(h: &egui_kittest::Harness<'static, matgraph_editor::EditorApp>) -> Vec<String> {
    h.state()
        .session
        .doc()
        .nodes()
        .filter_map(|n| n.op().map(str::to_owned))
        .collect()
}

#[test]
fn an_example_opens_with_every_node_on_the_canvas() {
    let h = open("bumped_specular.json");
    let s = &h.state().session;
    assert!(s.material.is_some(), "{:?}", s.diagnostics);
    for n in s.doc().nodes() {
        assert!(
            h.state().canvas.screen_rect(n.id).is_some(),
            "{} not drawn",
            n.id
        );
    }
    // Titles are the ops, on the nodes in view (one out of view is drawn without widgets:
    // `culling.rs`).
    let viewport = h.state().canvas.viewport();
    let mut in_view = 0;
    for n in s.doc().nodes() {
        let r = h.state().canvas.screen_rect(n.id).expect("drawn");
        if viewport.contains_rect(r) {
            in_view += 1;
            let op = n.op().expect("an op");
            assert!(
                h.query_all_by_label(op).next().is_some(),
                "{op} has no title"
            );
        }
    }
    assert!(in_view >= 3, "{in_view} nodes in view");
}

#[test]
fn lambert_from_the_search_popup_connects_and_undo_restores_the_document() {
    let mut h = harness(Session::new_graph());
    let empty = text(&h);
    add_with_search(&mut h, Pos2::new(500.0, 500.0), "lambert");
    assert_eq!(ops(&h), ["surface_output", "lambert"], "{}", text(&h));
    let added = text(&h);
    let lambert = h
        .state()
        .session
        .doc()
        .nodes()
        .find(|n| n.op() == Some("lambert"))
        .map(|n| n.id.to_owned())
        .expect("a lambert node");
    // Its position is where the popup opened.
    let pos = h
        .state()
        .session
        .doc()
        .node(&lambert)
        .and_then(|n| n.position());
    let at = h.state().canvas.to_graph(Pos2::new(500.0, 500.0));
    assert_eq!(
        pos,
        Some([f64::from(at.x).round(), f64::from(at.y).round()])
    );

    // Connect lambert's output to the surface's emission with a drag.
    let from = pin(&h, &lambert, false, "out");
    let to = pin(&h, "out", true, "emission");
    drag(&mut h, from, to);
    let input = h
        .state()
        .session
        .doc()
        .input(&InPort::new("out", "emission"));
    assert!(
        matches!(&input, Some(Input::Wire(w)) if w.node == lambert),
        "emission holds {input:?}; status: {}",
        h.state().session.status
    );
    // The wire is on the canvas, rebuilt from the document.
    assert_eq!(h.state().canvas.wire_count(), 1);

    // Ctrl+Z undoes the wire, then the node: the documents of each step come back exactly.
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(2);
    assert_eq!(text(&h), added);
    assert_eq!(h.state().canvas.wire_count(), 0);
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(2);
    assert_eq!(text(&h), empty);
    // And Ctrl+Y redoes.
    h.key_press_modifiers(Modifiers::COMMAND, Key::Y);
    h.run_steps(2);
    assert_eq!(text(&h), added);
}

#[test]
fn a_refused_connection_leaves_the_document_unchanged_and_says_why() {
    let mut h = harness(Session::new_graph());
    add_with_search(&mut h, Pos2::new(450.0, 600.0), "uv");
    assert_eq!(ops(&h), ["surface_output", "uv"]);
    let before = text(&h);
    // uv is float2; albedo is float3, and a float2 does not widen to a float3.
    let from = pin(&h, "uv_1", false, "out");
    let to = pin(&h, "out", true, "albedo");
    drag(&mut h, from, to);
    assert_eq!(text(&h), before);
    assert_eq!(h.state().canvas.wire_count(), 0);
    let status = &h.state().session.status;
    assert!(status.contains("not connected"), "status: {status}");
    assert!(status.contains("float2"), "status: {status}");
}

#[test]
fn paste_of_a_copied_fragment_adds_the_same_nodes_with_fresh_ids() {
    let mut h = open("bumped_specular.json");
    let before: Vec<String> = h
        .state()
        .session
        .doc()
        .nodes()
        .map(|n| n.id.to_owned())
        .collect();
    // Select two nodes (shift-click), copy them.
    let a = header_of(&h, "tint");
    click_at(&mut h, a, Modifiers::SHIFT);
    let b = header_of(&h, "albedo");
    click_at(&mut h, b, Modifiers::SHIFT);
    let mut selected = h.state().canvas.selected(&h.ctx);
    selected.sort();
    assert_eq!(selected, ["albedo", "tint"]);
    h.event(egui::Event::Copy);
    h.run_steps(1);
    let copied = h
        .output()
        .platform_output
        .commands
        .iter()
        .find_map(|c| match c {
            egui::OutputCommand::CopyText(t) => Some(t.clone()),
            _ => None,
        })
        .expect("Copy put text on the clipboard");
    assert!(copied.contains("\"tint\""), "{copied}");
    h.hover_at(Pos2::new(900.0, 700.0));
    h.event(egui::Event::Paste(copied));
    h.run_steps(3);
    let doc = h.state().session.doc();
    let after: Vec<String> = doc.nodes().map(|n| n.id.to_owned()).collect();
    assert_eq!(after.len(), before.len() + 2, "{after:?}");
    let new: Vec<&String> = after.iter().filter(|id| !before.contains(id)).collect();
    let new_ops: Vec<&str> = new.iter().filter_map(|id| doc.node(id)?.op()).collect();
    assert_eq!(new_ops.len(), 2);
    assert!(new_ops.contains(&"multiply") && new_ops.contains(&"texture_sample"));
    // The pasted tint reads the pasted albedo, not the original.
    let tint2 = new
        .iter()
        .find(|id| doc.node(id).and_then(|n| n.op()) == Some("multiply"))
        .expect("a pasted multiply");
    let albedo2 = new
        .iter()
        .find(|id| doc.node(id).and_then(|n| n.op()) == Some("texture_sample"))
        .expect("a pasted texture_sample");
    let a_input = doc.input(&InPort::new(tint2.as_str(), "a"));
    assert!(
        matches!(&a_input, Some(Input::Wire(w)) if w.node == **albedo2),
        "{a_input:?}"
    );
}

#[test]
fn save_and_reopen_gives_the_same_document() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let path = dir.path().join("saved.json");
    let mut h = open("bumped_specular.json");
    // An edit, so that the save is not trivially the file that was read.
    add_with_search(&mut h, Pos2::new(300.0, 700.0), "lambert");
    assert!(h.state().session.dirty());
    assert!(h.state().session.title().starts_with('*'));
    h.state_mut().session.path = Some(path.clone());
    h.key_press_modifiers(Modifiers::COMMAND, Key::S);
    h.run_steps(2);
    assert!(!h.state().session.dirty(), "{}", h.state().session.status);
    assert!(!h.state().session.title().starts_with('*'));
    let saved = text(&h);
    let reopened = Session::open(&path).expect("the saved file opens");
    assert_eq!(reopened.doc().to_text(), saved);
    assert_eq!(std::fs::read_to_string(&path).expect("read back"), saved);
}

#[test]
fn a_node_drag_is_one_move_command_and_changes_one_line() {
    let mut h = open("bumped_specular.json");
    // The first move writes the node's "editor" field (the example has none).
    let a = header_of(&h, "n");
    drag(&mut h, a, a + egui::vec2(50.0, 60.0));
    let before = text(&h);
    let old = h.state().session.doc().node("n").and_then(|n| n.position());
    assert!(old.is_some(), "the drag gave the node a position");
    let a = header_of(&h, "n");
    drag(&mut h, a, a + egui::vec2(-30.0, 20.0));
    let new = h.state().session.doc().node("n").and_then(|n| n.position());
    assert_ne!(old, new, "the drag moved the node in the document");
    // Only the node's "editor" line changed.
    let after = text(&h);
    assert_eq!(before.lines().count(), after.lines().count());
    let changed: Vec<(&str, &str)> = before
        .lines()
        .zip(after.lines())
        .filter(|(x, y)| x != y)
        .collect();
    assert_eq!(changed.len(), 1, "{changed:?}");
    assert!(changed[0].1.contains("\"editor\""), "{changed:?}");
    // The drag is one undo step.
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(2);
    assert_eq!(text(&h), before);
}
