//! Arrange (L, Edit menu): the graph laid out from the sizes the canvas measured, one undo step.
//! Checked on the canvas's own record of node rectangles: after L no two nodes overlap, and
//! Ctrl+Z puts every node back. On the wgpu harness (thumbnails make nodes taller), every
//! example as saved opens with no two nodes overlapping; `MATGRAPH_ARRANGE_EXAMPLES=1` re-lays
//! the examples' `"editor"` positions from the sizes measured there and saves them.

mod common;

use common::*;
use egui::{Key, Modifiers, Rect};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use matgraph_editor::{EditorApp, Session};
use matgraph_graph::edit::Command;
use std::time::{Duration, Instant};

/// Every node's screen rectangle, as the last frame drew it.
fn node_rects(h: &Harness<'static, EditorApp>) -> Vec<(String, Rect)> {
    let app = h.state();
    app.session
        .doc()
        .nodes()
        .map(|n| {
            let r = app
                .canvas
                .screen_rect(n.id)
                .unwrap_or_else(|| panic!("`{}` is drawn", n.id));
            (n.id.to_owned(), r)
        })
        .collect()
}

/// The pairs of nodes whose rectangles overlap.
fn overlaps(rects: &[(String, Rect)]) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for (i, (a, ra)) in rects.iter().enumerate() {
        for (b, rb) in &rects[i + 1..] {
            if ra.intersects(*rb) {
                out.push((a.clone(), b.clone()));
            }
        }
    }
    out
}

/// Every wire's source node ends left of where its reader begins.
fn assert_wires_left_to_right(h: &Harness<'static, EditorApp>, rects: &[(String, Rect)]) {
    let at: std::collections::HashMap<&str, Rect> =
        rects.iter().map(|(id, r)| (id.as_str(), *r)).collect();
    for n in h.state().session.doc().nodes() {
        for src in n.sources() {
            assert!(
                at[src].right() < at[n.id].left(),
                "the wire {src} -> {} goes right to left",
                n.id
            );
        }
    }
}

#[test]
fn l_arranges_a_piled_up_graph_and_ctrl_z_restores_it() {
    // Every node of the example piled at one place: the worst layout there is.
    let mut session = Session::open(&example("bumped_specular.json")).expect("opens");
    let ids: Vec<String> = session.doc().nodes().map(|n| n.id.to_owned()).collect();
    let _ = session.apply(Command::MoveNodes {
        moves: ids.iter().map(|id| (id.clone(), [0.0, 0.0])).collect(),
    });
    let mut h = harness(session);
    let piled = text(&h);
    assert!(
        !overlaps(&node_rects(&h)).is_empty(),
        "the nodes start piled up"
    );

    h.key_press(Key::L);
    h.run_steps(3);
    let rects = node_rects(&h);
    assert_eq!(overlaps(&rects), Vec::<(String, String)>::new());
    assert_wires_left_to_right(&h, &rects);
    assert_eq!(h.state().session.edit.undo_label(), Some("arrange"));
    // The output is the rightmost node.
    let out = rects.iter().find(|(id, _)| id == "out").expect("out").1;
    assert!(
        rects
            .iter()
            .all(|(id, r)| id == "out" || r.right() < out.left())
    );
    // Arranged again, nothing moves: no second step.
    let arranged = text(&h);
    h.key_press(Key::L);
    h.run_steps(2);
    assert_eq!(text(&h), arranged);

    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(3);
    assert_eq!(text(&h), piled, "Ctrl+Z puts every node back");
    assert!(!overlaps(&node_rects(&h)).is_empty());
    h.key_press_modifiers(Modifiers::COMMAND, Key::Y);
    h.run_steps(3);
    assert_eq!(text(&h), arranged);
}

#[test]
fn arrange_is_in_the_edit_menu() {
    let mut session = Session::open(&example("phong_by_hand.json")).expect("opens");
    let ids: Vec<String> = session.doc().nodes().map(|n| n.id.to_owned()).collect();
    let _ = session.apply(Command::MoveNodes {
        moves: ids.iter().map(|id| (id.clone(), [0.0, 0.0])).collect(),
    });
    let mut h = harness(session);
    h.get_by_label("Edit").click();
    h.run_steps(2);
    h.get_by_label("Arrange  (L)").click();
    h.run_steps(3);
    assert_eq!(h.state().session.edit.undo_label(), Some("arrange"));
    assert_eq!(overlaps(&node_rects(&h)), Vec::<(String, String)>::new());
}

/// The editor on the wgpu harness (common's), so that nodes carry their thumbnails; stepped
/// until the preview is drawn (the thumbnails' slots are known by then).
fn thumbnail_harness(session: Session) -> Harness<'static, EditorApp> {
    let mut h = gpu_harness(session).expect("the caller checked for an adapter");
    let start = Instant::now();
    while h.state().panels.preview.image_rect.is_none() {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the preview never showed"
        );
        h.step();
        std::thread::sleep(Duration::from_millis(5));
    }
    h.run_steps(4);
    h
}

#[test]
fn every_example_opens_with_no_two_nodes_overlapping_thumbnails_included() {
    if !matgraph_preview::gpu_test::available() {
        return;
    }
    let bless = std::env::var_os("MATGRAPH_ARRANGE_EXAMPLES").is_some();
    let dir = example("");
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .expect("examples/")
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    names.sort();
    let mut failed = Vec::new();
    for path in names {
        let mut h = thumbnail_harness(Session::open(&path).expect("opens"));
        if bless {
            h.key_press(Key::L);
            h.run_steps(3);
            // Measured again where they went (a node's width can follow its neighbours'
            // wires): arranged once more, it is still.
            h.key_press(Key::L);
            h.run_steps(3);
            let app = h.state_mut();
            app.session.save_to(&path).expect("saved");
        }
        let rects = node_rects(&h);
        let o = overlaps(&rects);
        if !o.is_empty() {
            failed.push(format!("{}: {o:?}", path.display()));
        }
        assert_wires_left_to_right(&h, &rects);
    }
    assert!(
        failed.is_empty(),
        "overlapping nodes (MATGRAPH_ARRANGE_EXAMPLES=1 re-lays the examples): {failed:#?}"
    );
}
