//! Issue 20, the canvas for real graphs, driven by pointer and key events: new nodes in free
//! space, a file without positions opened arranged and readable (and saved as it was seen),
//! nodes out of view or at an unreadable zoom drawn without widgets, reroute points, frames,
//! sticky notes and the keyboard. The frames, reroutes and notes change no generated code.

mod common;

use common::*;
use egui::{Key, Modifiers, Pos2, Rect, vec2};
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
use matgraph_editor::canvas::{FixedView, READABLE_ZOOM};
use matgraph_editor::{EditorApp, Session};

type H = Harness<'static, EditorApp>;

/// Every node's rectangle in graph space, as the last frame drew it.
fn graph_rects(h: &H) -> Vec<(String, Rect)> {
    let app = h.state();
    app.session
        .doc()
        .nodes()
        .map(|n| {
            let r = app
                .canvas
                .graph_rect(n.id)
                .unwrap_or_else(|| panic!("`{}` is drawn", n.id));
            (n.id.to_owned(), r)
        })
        .collect()
}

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

/// The node ids of `h` that `before` did not have.
fn new_ids(h: &H, before: &[(String, Rect)]) -> Vec<String> {
    h.state()
        .session
        .doc()
        .nodes()
        .map(|n| n.id.to_owned())
        .filter(|id| !before.iter().any(|(b, _)| b == id))
        .collect()
}

fn wgsl(text: &str) -> String {
    let (built, diags) = matgraph_codegen::build(text, &matgraph_codegen::Options::default());
    built
        .unwrap_or_else(|| panic!("the material builds: {diags:?}"))
        .1
        .wgsl
}

/// Two clicks, as a hand makes them: the harness feeds one button event per frame and steps its
/// clock by a quarter of a second, more than egui's 0.3 s between the clicks of a double click,
/// so these frames are given their times (10 ms apart).
fn double_click(h: &mut H, pos: Pos2) {
    h.hover_at(pos);
    h.step();
    for _ in 0..2 {
        for pressed in [true, false] {
            h.event(egui::Event::PointerButton {
                pos,
                button: egui::PointerButton::Primary,
                pressed,
                modifiers: Modifiers::NONE,
            });
        }
    }
    let t = h.ctx.input(|i| i.time);
    for k in 1..=6 {
        h.input_mut().time = Some(t + 0.01 * f64::from(k));
        h.step();
    }
    h.input_mut().time = None;
    h.run_steps(2);
}

/// The output node is inside the canvas on screen.
fn output_in_view(h: &H) -> bool {
    let c = &h.state().canvas;
    c.screen_rect("out")
        .is_some_and(|r| c.viewport().contains_rect(r))
}

#[test]
fn a_file_without_positions_opens_arranged_readable_and_o_finds_the_output() {
    let session = Session::from_text(&generated_material(10), None).expect("opens");
    assert!(session.doc().nodes().all(|n| n.position().is_none()));
    let mut h = harness_free(session, [1280.0, 800.0]);
    assert_eq!(overlaps(&graph_rects(&h)), Vec::<(String, String)>::new());
    let zoom = h.state().canvas.zoom();
    assert!(zoom >= READABLE_ZOOM - 1e-3, "first view at zoom {zoom}");
    assert!(
        output_in_view(&h),
        "the output node is in the first view: {:?} in {:?}",
        h.state().canvas.screen_rect("out"),
        h.state().canvas.viewport()
    );
    // A: the whole graph, too small to read; O: the output again, readable.
    h.key_press(Key::A);
    h.run_steps(3);
    assert!(h.state().canvas.zoom() < READABLE_ZOOM);
    h.key_press(Key::O);
    h.run_steps(3);
    assert!((h.state().canvas.zoom() - READABLE_ZOOM).abs() < 1e-3);
    assert!(output_in_view(&h));
}

#[test]
fn unplaced_nodes_go_beside_the_placed_never_on_them() {
    let text = generated_material(40).replace(
        r#""out": { "op": "surface_output", "lighting": "lambert", "in": { "albedo": "tint" } }"#,
        r#""out": { "op": "surface_output", "lighting": "lambert", "in": { "albedo": "tint" }, "editor": { "x": 300, "y": 200 } }"#,
    );
    let h = harness_free(
        Session::from_text(&text, None).expect("opens"),
        [1600.0, 1000.0],
    );
    let rects = graph_rects(&h);
    assert_eq!(overlaps(&rects), Vec::<(String, String)>::new());
    let out = h.state().canvas.graph_rect("out").expect("drawn");
    assert!(
        out.contains(Pos2::new(305.0, 205.0)),
        "the placed node stays: {out:?}"
    );
    for (id, r) in rects.iter().filter(|(id, _)| id != "out") {
        assert!(
            r.top() > out.bottom(),
            "{id} at {r:?} is not under the placed node"
        );
    }
}

/// The issue's done-when: a generated 300-node material without positions opens arranged and
/// readable, is framed, rerouted and annotated with the mouse and keys, saved (with the
/// positions seen), and builds to the same WGSL as before.
#[test]
fn a_300_node_material_is_organised_and_builds_to_the_same_wgsl() {
    let dir = tempfile::tempdir().expect("a temp dir");
    let path = dir.path().join("big.json");
    let original = generated_material(300);
    std::fs::write(&path, &original).expect("written");
    let before = wgsl(&original);
    let session = Session::open(&path).expect("opens");
    assert!(
        session.doc().node_count() >= 290,
        "{}",
        session.doc().node_count()
    );
    let mut h = harness_free(session, [1920.0, 1080.0]);
    assert_eq!(overlaps(&graph_rects(&h)), Vec::<(String, String)>::new());
    assert!(h.state().canvas.zoom() >= READABLE_ZOOM - 1e-3);
    assert!(output_in_view(&h));
    let seen: Vec<(String, Pos2)> = graph_rects(&h)
        .into_iter()
        .map(|(id, _)| {
            let at = h.state().canvas.position(&id).expect("shown");
            (id, at)
        })
        .collect();

    // A frame around the output and the node feeding it (shift-click both, Ctrl+G, a title).
    for id in ["out", "tint"] {
        let r = h.state().canvas.screen_rect(id).expect("in view");
        click_at(
            &mut h,
            r.left_top() + vec2(r.width() * 0.5, 8.0),
            Modifiers::SHIFT,
        );
    }
    h.key_press_modifiers(Modifiers::COMMAND, Key::G);
    h.run_steps(2);
    h.event(egui::Event::Text("Surface".to_owned()));
    h.key_press(Key::Enter);
    h.run_steps(3);
    let frames = h.state().canvas.annotations().frames.clone();
    assert_eq!(frames.len(), 1);
    assert_eq!(frames[0].title, "Surface");
    // A reroute on the wire into the output.
    let a = pin(&h, "tint", false, "out");
    let b = pin(&h, "out", true, "albedo");
    double_click(&mut h, a + (b - a) * 0.5);
    let reroute = h
        .state()
        .session
        .doc()
        .nodes()
        .find(|n| n.op() == Some("reroute"))
        .map(|n| n.id.to_owned())
        .expect("a reroute point on the wire");
    // A note at an empty place left of the view's centre.
    let c = h.state().canvas.viewport().center();
    h.hover_at(c);
    h.step();
    h.key_press(Key::N);
    h.run_steps(2);
    h.event(egui::Event::Text(
        "albedo: the sum of every chain".to_owned(),
    ));
    h.key_press(Key::Escape);
    h.run_steps(1);
    // Escape drops what was typed (and the empty note); typed again and the field left.
    assert!(
        h.state()
            .canvas
            .annotations()
            .notes
            .iter()
            .all(|n| !n.text.is_empty())
    );
    h.key_press(Key::N);
    h.run_steps(2);
    h.event(egui::Event::Text(
        "albedo: the sum of every chain".to_owned(),
    ));
    h.run_steps(1);
    click_at(&mut h, c + vec2(0.0, 300.0), Modifiers::NONE);
    h.run_steps(2);
    assert_eq!(
        h.state().canvas.annotations().notes.len(),
        1,
        "{}",
        text(&h)
    );

    h.key_press_modifiers(Modifiers::COMMAND, Key::S);
    h.run_steps(2);
    let saved = std::fs::read_to_string(&path).expect("saved");
    assert_eq!(
        wgsl(&saved),
        before,
        "the organised file builds to the same WGSL"
    );
    let reopened = matgraph_graph::edit::Doc::open(&saved).expect("reopens");
    assert_eq!(
        reopened.to_text(),
        saved,
        "open and save give the same bytes"
    );
    // Every node has a position, the one it was seen at (the reroute where it was put).
    for (id, p) in &seen {
        let at = reopened.node(id).and_then(|n| n.position());
        assert_eq!(at, Some([f64::from(p.x), f64::from(p.y)]), "{id}");
    }
    assert!(reopened.node(&reroute).and_then(|n| n.position()).is_some());
    let top = reopened.top_field("editor").expect("an editor object");
    assert_eq!(top["frames"][0]["title"], "Surface");
    assert_eq!(top["notes"][0]["text"], "albedo: the sum of every chain");
}

#[test]
fn a_node_added_over_another_lands_beside_it() {
    let mut h = open("bumped_specular.json");
    let before = graph_rects(&h);
    let viewport = h.state().canvas.viewport();
    let (_, target) = before
        .iter()
        .find(|(id, _)| {
            h.state()
                .canvas
                .screen_rect(id)
                .is_some_and(|r| viewport.contains_rect(r))
        })
        .cloned()
        .expect("a node in view");
    let screen = target.center() + h.state().canvas.origin().to_vec2();
    add_with_search(&mut h, screen, "lambert");
    let rects = graph_rects(&h);
    assert_eq!(overlaps(&rects), Vec::<(String, String)>::new());
    let added = new_ids(&h, &before);
    assert_eq!(added.len(), 1);
    let r = h.state().canvas.graph_rect(&added[0]).expect("drawn");
    assert!(
        r.distance_to_pos(target.center()) < 400.0,
        "{r:?} is far from {target:?}"
    );
}

#[test]
fn a_property_read_with_at_lands_left_of_its_input_in_free_space() {
    // The view panned so that the output node is clear of the preview panel.
    let session = Session::open(&example("bumped_specular.json")).expect("opens");
    let mut h = harness_at(
        session,
        FixedView {
            offset: vec2(-500.0, 40.0),
            zoom: 1.0,
        },
    );
    let before = graph_rects(&h);
    // The first input of the output node that nothing feeds.
    let port = {
        let doc = h.state().session.doc();
        let out = doc.node("out").expect("the output node");
        let def = out.def().expect("known");
        def.inputs
            .iter()
            .find(|i| out.input(i.name).is_none())
            .map(|i| i.name.to_owned())
            .expect("an open input")
    };
    let row = h
        .state()
        .canvas
        .row_rect("out", true, &port)
        .expect("drawn");
    let origin = h.state().canvas.origin();
    let hits: Vec<Rect> = h.query_all_by_label("@").map(|n| n.rect()).collect();
    let at = hits
        .iter()
        .map(|r| r.translate(origin.to_vec2()))
        .chain(hits.iter().copied())
        .find(|r| row.expand(2.0).contains(r.center()))
        .expect("the row's @ button");
    click_at(&mut h, at.center(), Modifiers::NONE);
    let first = h
        .query_all_by_label("@_Shininess")
        .find(|n| n.accesskit_node().role() == egui::accesskit::Role::Button)
        .map(|n| n.rect())
        .expect("a property in the menu");
    click_at(&mut h, first.center(), Modifiers::NONE);
    let added = new_ids(&h, &before);
    assert_eq!(added.len(), 1, "{}", text(&h));
    assert_eq!(overlaps(&graph_rects(&h)), Vec::<(String, String)>::new());
    let r = h.state().canvas.graph_rect(&added[0]).expect("drawn");
    let out = h.state().canvas.graph_rect("out").expect("drawn");
    assert!(r.right() < out.left(), "{r:?} is not left of {out:?}");
}

#[test]
fn ctrl_d_puts_the_copy_in_free_space() {
    let mut h = open("bumped_specular.json");
    let before = graph_rects(&h);
    let id = "normal_unpack";
    let id = before
        .iter()
        .map(|(i, _)| i.clone())
        .find(|i| h.state().session.doc().node(i).and_then(|n| n.op()) == Some(id))
        .expect("a normal_unpack");
    let at = header_of(&h, &id);
    click_at(&mut h, at, Modifiers::SHIFT);
    h.key_press_modifiers(Modifiers::COMMAND, Key::D);
    h.run_steps(3);
    assert_eq!(new_ids(&h, &before).len(), 1);
    assert_eq!(overlaps(&graph_rects(&h)), Vec::<(String, String)>::new());
}

#[test]
fn a_double_clicked_wire_gets_a_reroute_point_that_changes_no_code() {
    let mut h = open("bumped_specular.json");
    let original = text(&h);
    let before = wgsl(&original);
    // A wire whose middle is over no node.
    let (to, port, mid) = {
        let app = h.state();
        let doc = app.session.doc();
        let rects = graph_rects(&h);
        doc.nodes()
            .flat_map(|n| {
                n.inputs()
                    .into_iter()
                    .map(move |(p, i)| (n.id.to_owned(), p.to_owned(), i))
            })
            .find_map(|(node, port, input)| {
                let matgraph_graph::edit::Input::Wire(w) = input else {
                    return None;
                };
                let from_port = match &w.port {
                    Some(p) => p.clone(),
                    None => doc.node(&w.node)?.def()?.outputs.first()?.name.to_owned(),
                };
                let a = app.canvas.pin_graph_pos(&w.node, false, &from_port)?;
                let b = app.canvas.pin_graph_pos(&node, true, &port)?;
                let mid = a + (b - a) * 0.5;
                (!rects.iter().any(|(_, r)| r.expand(4.0).contains(mid)))
                    .then_some((node, port, mid))
            })
            .expect("a wire over empty canvas")
    };
    let screen = mid + h.state().canvas.origin().to_vec2();
    double_click(&mut h, screen);
    let doc = h.state().session.doc().clone();
    let point = doc
        .nodes()
        .find(|n| n.op() == Some("reroute"))
        .unwrap_or_else(|| panic!("a reroute point at {mid:?}: {}", h.state().session.status));
    match doc.node(&to).and_then(|n| n.input(&port)) {
        Some(matgraph_graph::edit::Input::Wire(w)) => assert_eq!(w.node, point.id),
        other => panic!("{to}.{port} reads {other:?}"),
    }
    assert_eq!(wgsl(&text(&h)), before, "a reroute point adds no code");
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(3);
    assert_eq!(text(&h), original, "one undo step");
}

#[test]
fn a_free_reroute_point_dropped_on_a_wire_takes_it() {
    let mut h = open("bumped_specular.json");
    let original = text(&h);
    let before = wgsl(&original);
    // The wire tint -> out.albedo, its middle.
    let a = h
        .state()
        .canvas
        .pin_graph_pos("tint", false, "out")
        .expect("drawn");
    let b = h
        .state()
        .canvas
        .pin_graph_pos("out", true, "albedo")
        .expect("drawn");
    let mid = a + (b - a) * 0.5;
    let origin = h.state().canvas.origin().to_vec2();
    // A reroute from the search popup, below the graph, then dragged by its header onto it.
    add_with_search(&mut h, Pos2::new(700.0, 900.0), "reroute");
    let point = h
        .state()
        .session
        .doc()
        .nodes()
        .find(|n| n.op() == Some("reroute"))
        .map(|n| n.id.to_owned())
        .expect("a reroute");
    h.run_steps(3);
    let r = h.state().canvas.screen_rect(&point).expect("drawn");
    let grip = r.left_top() + vec2(r.width() * 0.5, 4.0);
    let target = mid + origin - (r.center() - grip);
    drag(&mut h, grip, target);
    let doc = h.state().session.doc().clone();
    match doc.node("out").and_then(|n| n.input("albedo")) {
        Some(matgraph_graph::edit::Input::Wire(w)) => {
            assert_eq!(
                doc.node(&w.node).and_then(|n| n.op()),
                Some("reroute"),
                "{}",
                text(&h)
            )
        }
        other => panic!("out.albedo reads {other:?}: {}", h.state().session.status),
    }
    assert_eq!(
        doc.nodes().filter(|n| n.op() == Some("reroute")).count(),
        1,
        "the free point is the one on the wire"
    );
    assert_eq!(wgsl(&text(&h)), before);
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(3);
    let free = text(&h);
    assert!(
        free.contains(&format!("\"{point}\": {{ \"op\": \"reroute\"")),
        "{free}"
    );
}

#[test]
fn a_frame_moves_its_nodes_in_one_step_and_notes_are_kept() {
    let mut h = open("bumped_specular.json");
    let original = text(&h);
    let rects = graph_rects(&h);
    let viewport = h.state().canvas.viewport();
    let picked: Vec<String> = rects
        .iter()
        .filter(|(id, _)| {
            h.state()
                .canvas
                .screen_rect(id)
                .is_some_and(|r| viewport.contains_rect(r))
        })
        .take(2)
        .map(|(id, _)| id.clone())
        .collect();
    assert_eq!(picked.len(), 2);
    for id in &picked {
        let at = header_of(&h, id);
        click_at(&mut h, at, Modifiers::SHIFT);
    }
    h.key_press_modifiers(Modifiers::COMMAND, Key::G);
    h.run_steps(2);
    h.event(egui::Event::Text("Normals".to_owned()));
    h.key_press(Key::Enter);
    h.run_steps(3);
    let frame = h.state().canvas.annotations().frames[0].clone();
    assert_eq!(frame.title, "Normals");
    for id in &picked {
        let r = h.state().canvas.graph_rect(id).expect("drawn");
        assert!(frame.holds(r), "{id} is in the frame");
    }
    let framed = text(&h);
    // Drag the title bar (screen = graph + origin at zoom 1).
    let origin = h.state().canvas.origin().to_vec2();
    let grip = frame.title_bar().center() + origin + vec2(40.0, 0.0);
    drag(&mut h, grip, grip + vec2(120.0, 80.0));
    let moved = h.state().canvas.annotations().frames[0].rect;
    assert_eq!(moved.min, frame.rect.min + vec2(120.0, 80.0));
    let doc = matgraph_graph::edit::Doc::open(&original).expect("opens");
    for id in &picked {
        let [x, y] = doc.node(id).and_then(|n| n.position()).expect("placed");
        let now = h.state().session.doc().node(id).and_then(|n| n.position());
        assert_eq!(
            now,
            Some([x + 120.0, y + 80.0]),
            "{id} moved with its frame"
        );
    }
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(3);
    assert_eq!(text(&h), framed, "the frame and its nodes back in one step");
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(3);
    assert_eq!(
        text(&h),
        original,
        "making and naming the frame is one step"
    );
    assert_eq!(wgsl(&framed), wgsl(&original));
}

#[test]
fn ctrl_a_and_the_arrows_move_everything_in_one_step_and_f1_lists_the_keys() {
    let mut h = open("bumped_specular.json");
    let original = text(&h);
    let original_doc = h.state().session.doc().clone();
    let before = graph_rects(&h);
    h.key_press_modifiers(Modifiers::COMMAND, Key::A);
    h.run_steps(2);
    assert_eq!(h.state().canvas.selected(&h.ctx).len(), before.len());
    for _ in 0..3 {
        h.key_press(Key::ArrowRight);
        h.run_steps(1);
    }
    h.key_press(Key::ArrowDown);
    h.run_steps(3);
    for n in h.state().session.doc().nodes() {
        let was = original_doc
            .node(n.id)
            .and_then(|m| m.position())
            .expect("placed");
        assert_eq!(
            n.position(),
            Some([was[0] + 30.0, was[1] + 10.0]),
            "{}",
            n.id
        );
    }
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(3);
    assert_eq!(text(&h), original, "the nudges are one undo step");
    // Delete with everything selected leaves an empty graph.
    h.key_press(Key::Delete);
    h.run_steps(3);
    assert_eq!(h.state().session.doc().node_count(), 0);
    h.key_press(Key::F1);
    h.run_steps(2);
    for keys in [
        "Ctrl+A",
        "Ctrl+G",
        "double-click a wire",
        "arrows (Shift: x5)",
    ] {
        assert!(
            h.query_all_by_label(keys).next().is_some(),
            "F1 lists {keys}"
        );
    }
}

#[test]
fn nodes_out_of_view_or_too_small_to_read_are_drawn_without_widgets() {
    let session = Session::from_text(&generated_material(300), None).expect("opens");
    let mut h = harness(session);
    let [full, summary, hidden] = h.state().canvas.drawn();
    assert!(
        hidden > 200 && full > 0 && summary == 0,
        "{full} {summary} {hidden}"
    );
    let sizes: Vec<_> = graph_rects(&h).into_iter().map(|(_, r)| r.size()).collect();
    // Far out: every node a titled box, none with widgets, each the same size as before.
    h.state_mut().canvas.fixed_view = Some(FixedView {
        offset: vec2(40.0, 40.0),
        zoom: 0.1,
    });
    h.run_steps(3);
    let [full, summary, hidden] = h.state().canvas.drawn();
    assert_eq!(full, 0, "{summary} {hidden}");
    assert!(summary > 0);
    let now: Vec<_> = graph_rects(&h).into_iter().map(|(_, r)| r.size()).collect();
    assert_eq!(now, sizes, "nodes keep their size without widgets");
    // Back near: the nodes in view have their widgets again.
    h.state_mut().canvas.fixed_view = Some(FixedView::UNSCALED);
    h.run_steps(3);
    assert!(h.state().canvas.drawn()[0] > 0);
}

#[test]
fn frames_resize_and_delete_and_notes_move_and_edit_with_the_pointer() {
    let mut h = open("bumped_specular.json");
    let original = text(&h);
    let at = header_of(&h, "uv");
    click_at(&mut h, at, Modifiers::SHIFT);
    h.key_press_modifiers(Modifiers::COMMAND, Key::G);
    h.run_steps(2);
    h.event(egui::Event::Text("Inputs".to_owned()));
    h.key_press(Key::Enter);
    h.run_steps(3);
    let origin = h.state().canvas.origin().to_vec2();
    let frame = h.state().canvas.annotations().frames[0].clone();
    // The corner resizes it.
    let corner = frame.rect.max - vec2(6.0, 6.0) + origin;
    drag(&mut h, corner, corner + vec2(60.0, 40.0));
    let resized = h.state().canvas.annotations().frames[0].rect;
    assert_eq!(resized.min, frame.rect.min);
    assert_eq!(resized.max, frame.rect.max + vec2(60.0, 40.0));
    // Right click on the title: delete the frame (its nodes stay); undo brings it back.
    let bar = frame.title_bar().center() + origin + vec2(30.0, 0.0);
    h.hover_at(bar);
    h.step();
    for pressed in [true, false] {
        h.event(egui::Event::PointerButton {
            pos: bar,
            button: egui::PointerButton::Secondary,
            pressed,
            modifiers: Modifiers::NONE,
        });
    }
    h.run_steps(3);
    let delete = h.get_by_label("Delete frame (keeps its nodes)").rect();
    click_at(&mut h, delete.center(), Modifiers::NONE);
    assert!(h.state().canvas.annotations().frames.is_empty());
    assert!(h.state().session.doc().node("uv").is_some());
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(3);
    assert_eq!(h.state().canvas.annotations().frames[0].rect, resized);

    // A note in empty canvas: N, text, a click elsewhere; dragged; edited by a double-click.
    let empty = h.state().canvas.viewport().left_bottom() + vec2(80.0, -220.0);
    h.hover_at(empty);
    h.step();
    h.key_press(Key::N);
    h.run_steps(2);
    h.event(egui::Event::Text("hello".to_owned()));
    h.run_steps(1);
    click_at(&mut h, empty + vec2(400.0, 150.0), Modifiers::NONE);
    let note = h.state().canvas.annotations().notes[0].clone();
    assert_eq!(note.text, "hello");
    let grip = note.rect.center() + origin;
    drag(&mut h, grip, grip + vec2(50.0, 30.0));
    let moved = h.state().canvas.annotations().notes[0].rect;
    assert_eq!(moved.min, note.rect.min + vec2(50.0, 30.0));
    double_click(&mut h, moved.center() + origin);
    h.key_press(Key::End);
    h.event(egui::Event::Text(", world".to_owned()));
    h.run_steps(1);
    click_at(&mut h, empty + vec2(400.0, 150.0), Modifiers::NONE);
    assert_eq!(h.state().canvas.annotations().notes[0].text, "hello, world");
    // All of it is `"editor"` data: the material is the same.
    assert_eq!(wgsl(&text(&h)), wgsl(&original));
    let reopened = matgraph_graph::edit::Doc::open(&text(&h)).expect("reopens");
    assert_eq!(reopened.to_text(), text(&h));
}
