//! The editor in an egui_kittest harness: the whole window, with the canvas's transform forced
//! to the identity so that a click lands where a widget's rectangle says.

#![allow(dead_code)]

use egui_kittest::Harness;
use matgraph_editor::{EditorApp, Session};
use std::path::{Path, PathBuf};

pub fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(name)
}

pub fn harness(session: Session) -> Harness<'static, EditorApp> {
    let mut app = EditorApp::new(session, None);
    app.canvas.identity_transform = true;
    let mut h = Harness::builder()
        .with_size([1600.0, 1000.0])
        .build_ui_state(|ui, app: &mut EditorApp| app.show(ui), app);
    h.run_steps(3);
    h
}

pub fn open(name: &str) -> Harness<'static, EditorApp> {
    harness(Session::open(&example(name)).expect("the example opens"))
}

/// Drags the pointer from `a` to `b` with the primary button, in steps, then releases it.
pub fn drag(h: &mut Harness<'static, EditorApp>, a: egui::Pos2, b: egui::Pos2) {
    h.hover_at(a);
    h.step();
    h.drag_at(a);
    h.step();
    for t in [0.25f32, 0.5, 0.75, 1.0] {
        h.hover_at(a + (b - a) * t);
        h.step();
    }
    // Released where it is, the pointer still over the pin (kittest's `drop_at` also takes the
    // pointer away, and a pin under no pointer is not hovered).
    h.event(egui::Event::PointerButton {
        pos: b,
        button: egui::PointerButton::Primary,
        pressed: false,
        modifiers: egui::Modifiers::NONE,
    });
    h.step();
    h.run_steps(2);
}

/// A click at `pos` with `modifiers` held.
pub fn click_at(h: &mut Harness<'static, EditorApp>, pos: egui::Pos2, modifiers: egui::Modifiers) {
    h.hover_at(pos);
    h.step();
    h.event(egui::Event::ModifiersChanged(modifiers));
    for pressed in [true, false] {
        h.event(egui::Event::PointerButton {
            pos,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers,
        });
    }
    h.event(egui::Event::ModifiersChanged(egui::Modifiers::NONE));
    h.run_steps(2);
}

/// A point inside the header of document node `id` (where a click selects it).
pub fn header_of(h: &Harness<'static, EditorApp>, id: &str) -> egui::Pos2 {
    let r = h
        .state()
        .canvas
        .screen_rect(id)
        .unwrap_or_else(|| panic!("node `{id}` is on the canvas"));
    r.left_top() + egui::vec2(r.width() * 0.5, 8.0)
}

pub fn pin(h: &Harness<'static, EditorApp>, id: &str, input: bool, port: &str) -> egui::Pos2 {
    h.state()
        .canvas
        .pin_pos(id, input, port)
        .unwrap_or_else(|| panic!("pin {id}.{port} is on the canvas"))
}

/// The canonical text of the open document.
pub fn text(h: &Harness<'static, EditorApp>) -> String {
    h.state().session.doc().to_text()
}

/// Opens the search popup at `at` with Space, types `query` and takes the first result.
pub fn add_with_search(h: &mut Harness<'static, EditorApp>, at: egui::Pos2, query: &str) {
    h.hover_at(at);
    h.step();
    h.key_press(egui::Key::Space);
    h.run_steps(2);
    h.event(egui::Event::Text(query.to_owned()));
    h.run_steps(2);
    h.key_press(egui::Key::Enter);
    h.run_steps(3);
}
