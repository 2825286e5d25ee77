//! The canvas at a zoom and pan that are not the identity (1.7, graph (0, 0) away from the
//! canvas's corner), driven by pointer and keys. The screen positions here are computed by the
//! test from graph positions and the view, not read from the canvas, so a mapping that drops the
//! zoom or the pan anywhere (the drawn view, the pointer's graph position, the pins) sends a
//! click or a drag to the wrong place, and the document shows it.

mod common;

use common::*;
use egui::{Key, Modifiers, Pos2, Vec2, vec2};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use matgraph_editor::canvas::FixedView;
use matgraph_editor::{EditorApp, Session};
use matgraph_graph::edit::{InPort, Input};

const VIEW: FixedView = FixedView {
    offset: Vec2::new(60.0, 45.0),
    zoom: 1.7,
};

type H = Harness<'static, EditorApp>;

/// Where graph point `g` is on screen at `VIEW`.
fn to_screen(h: &H, g: Pos2) -> Pos2 {
    h.state().canvas.viewport().min + VIEW.offset + g.to_vec2() * VIEW.zoom
}

/// Where screen point `s` is in the graph at `VIEW`.
fn to_graph(h: &H, s: Pos2) -> Pos2 {
    ((s - h.state().canvas.viewport().min - VIEW.offset) / VIEW.zoom).to_pos2()
}

/// The screen position of a pin, from its graph position.
fn pin_on_screen(h: &H, id: &str, input: bool, port: &str) -> Pos2 {
    let g = h
        .state()
        .canvas
        .pin_graph_pos(id, input, port)
        .unwrap_or_else(|| panic!("pin {id}.{port} is on the canvas"));
    to_screen(h, g)
}

/// A point in the header of node `id` (where a click selects it and a drag moves it).
fn header_on_screen(h: &H, id: &str) -> Pos2 {
    let r = h
        .state()
        .canvas
        .graph_rect(id)
        .unwrap_or_else(|| panic!("node `{id}` is on the canvas"));
    to_screen(h, r.left_top() + vec2(r.width() * 0.5, 5.0))
}

fn zoomed(name: &str) -> H {
    let session = Session::open(&example(name)).expect("the example opens");
    harness_at(session, VIEW)
}

fn position(h: &H, id: &str) -> Option<[f64; 2]> {
    h.state().session.doc().node(id).and_then(|n| n.position())
}

/// The canvas's accessors agree with the view, and each node is drawn where its document
/// position says.
#[test]
fn at_a_zoom_and_pan_nodes_are_drawn_where_the_document_puts_them() {
    let h = zoomed("gouraud_surface.json");
    let canvas = &h.state().canvas;
    assert_eq!(canvas.origin(), to_screen(&h, Pos2::ZERO));
    let mut margins = Vec::new();
    for n in h.state().session.doc().nodes() {
        let g = canvas.graph_rect(n.id).expect("drawn");
        let [x, y] = n.position().expect("the example places every node");
        // The node's frame is at its position (graph space), less the frame's margin.
        margins.push((n.id, Pos2::new(x as f32, y as f32) - g.left_top()));
        let s = canvas.screen_rect(n.id).expect("drawn");
        assert!((s.min - to_screen(&h, g.min)).length() < 0.01, "{}", n.id);
        assert!((s.width() - g.width() * VIEW.zoom).abs() < 0.01, "{}", n.id);
    }
    let margin = margins[0].1;
    assert!(margin.length() < 10.0, "{margins:?}");
    assert!(
        margins.iter().all(|(_, m)| (*m - margin).length() < 0.5),
        "{margins:?}"
    );
    let p = canvas.pin_pos("main", true, "uv").expect("a pin");
    assert!((p - pin_on_screen(&h, "main", true, "uv")).length() < 0.01);
    let g = Pos2::new(10.0, 20.0);
    assert!((canvas.to_graph(to_screen(&h, g)) - g).length() < 1e-3);
}

/// A node added with Space lands under the pointer; a refused wire says why while it is dragged
/// over the pin; an accepted one connects.
#[test]
fn at_a_zoom_and_pan_a_node_lands_under_the_pointer_and_a_dragged_wire_connects() {
    let mut h = harness_at(Session::new_graph(), VIEW);
    let origin = h.state().canvas.origin();
    // Under the surface output (at graph (0, 0)), inside the canvas however wide it is drawn.
    let at = origin + vec2(-10.0, 350.0);
    add_with_search(&mut h, at, "lambert");
    let lambert = "lambert_1";
    let g = to_graph(&h, at);
    assert_eq!(
        position(&h, lambert),
        Some([f64::from(g.x).round(), f64::from(g.y).round()]),
        "{}",
        text(&h)
    );
    add_with_search(&mut h, origin + vec2(-10.0, 620.0), "uv");
    let before = text(&h);

    // uv (float2) onto albedo (float3): refused, with the reason beside the pointer.
    let from = pin_on_screen(&h, "uv_1", false, "out");
    let to = pin_on_screen(&h, "out", true, "albedo");
    h.hover_at(from);
    h.step();
    h.drag_at(from);
    h.step();
    for t in [0.25f32, 0.5, 0.75, 1.0] {
        h.hover_at(from + (to - from) * t);
        h.step();
    }
    h.run_steps(1);
    assert!(
        h.query_by_label_contains("cannot connect").is_some(),
        "no reason shown over the pin"
    );
    h.event(egui::Event::PointerButton {
        pos: to,
        button: egui::PointerButton::Primary,
        pressed: false,
        modifiers: Modifiers::NONE,
    });
    h.run_steps(3);
    assert_eq!(text(&h), before);

    // lambert's output onto the emission: a wire in the document.
    let from = pin_on_screen(&h, lambert, false, "out");
    let to = pin_on_screen(&h, "out", true, "emission");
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
    assert_eq!(h.state().canvas.wire_count(), 1);
}

/// Shift-click on a header selects that node; Delete removes it and its wires.
#[test]
fn at_a_zoom_and_pan_a_click_selects_a_node_and_delete_removes_it() {
    let mut h = zoomed("gouraud_surface.json");
    let at = header_on_screen(&h, "gloss");
    click_at(&mut h, at, Modifiers::SHIFT);
    assert_eq!(h.state().canvas.selected(&h.ctx), ["gloss"]);
    h.key_press(Key::Delete);
    h.run_steps(2);
    let doc = h.state().session.doc();
    assert!(!doc.contains_node("gloss"), "{}", text(&h));
    assert_eq!(doc.input(&InPort::new("out", "gloss")), None);
    assert!(doc.contains_node("main") && doc.contains_node("uv"));
}

/// A shift-drag over the empty canvas boxes the nodes it touches, and only those.
#[test]
fn at_a_zoom_and_pan_a_box_selects_the_nodes_it_covers() {
    let mut h = zoomed("gouraud_surface.json");
    let opened = text(&h);
    let rect = |h: &H, id: &str| h.state().canvas.graph_rect(id).expect("drawn");
    let (uv, main, gloss) = (rect(&h, "uv"), rect(&h, "main"), rect(&h, "gloss"));
    // From the empty corner above-left of both, to just inside main's left edge and uv's top.
    let a = Pos2::new(uv.left().min(main.left()) - 20.0, main.top() - 20.0);
    let b = Pos2::new(main.left() + 10.0, uv.top() + 10.0);
    assert!(
        b.y < gloss.top() && b.x < rect(&h, "out").left(),
        "the box misses the others"
    );
    let (a, b) = (to_screen(&h, a), to_screen(&h, b));
    h.event(egui::Event::ModifiersChanged(Modifiers::SHIFT));
    h.hover_at(a);
    h.step();
    h.event(egui::Event::PointerButton {
        pos: a,
        button: egui::PointerButton::Primary,
        pressed: true,
        modifiers: Modifiers::SHIFT,
    });
    h.step();
    for t in [0.25f32, 0.5, 0.75, 1.0] {
        h.hover_at(a + (b - a) * t);
        h.step();
    }
    h.event(egui::Event::PointerButton {
        pos: b,
        button: egui::PointerButton::Primary,
        pressed: false,
        modifiers: Modifiers::SHIFT,
    });
    h.step();
    h.event(egui::Event::ModifiersChanged(Modifiers::NONE));
    h.run_steps(2);
    let mut selected = h.state().canvas.selected(&h.ctx);
    selected.sort();
    assert_eq!(selected, ["main", "uv"]);
    // No node moved: the document is as opened. Then Delete takes exactly those two.
    assert_eq!(text(&h), opened);
    h.key_press(Key::Delete);
    h.run_steps(2);
    let ids: Vec<String> = h
        .state()
        .session
        .doc()
        .nodes()
        .map(|n| n.id.to_owned())
        .collect();
    assert_eq!(ids, ["gloss", "out"]);
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(2);
    assert_eq!(text(&h), opened);
}

/// A header dragged 85 by 51 points at zoom 1.7 moves the node 50 by 30 in the document.
#[test]
fn at_a_zoom_and_pan_a_node_drag_moves_it_by_the_drag_over_the_zoom() {
    let mut h = zoomed("gouraud_surface.json");
    let [x, y] = position(&h, "main").expect("placed");
    let a = header_on_screen(&h, "main");
    drag(&mut h, a, a + vec2(85.0, 51.0));
    assert_eq!(position(&h, "main"), Some([x + 50.0, y + 30.0]));
    // The others stay.
    assert_eq!(position(&h, "uv"), Some([0.0, 101.0]));
}
