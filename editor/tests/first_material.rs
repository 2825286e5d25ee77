//! The "done when": the seed's normal-mapped Blinn-Phong built from an empty graph with
//! the pointer (search popup, wires dragged pin to pin, the input rows' menus), saved, and the
//! saved file compiled the way `matgraph build` compiles it, with no diagnostics.

mod common;

use common::*;
use egui::{Key, Modifiers};
use egui_kittest::kittest::Queryable;
use matgraph_editor::Session;
use matgraph_graph::edit::{Command, property_template};

/// Clicks the widget labelled `label` inside the row of input `port` of node `id`.
fn click_in_row(
    h: &mut egui_kittest::Harness<'static, matgraph_editor::EditorApp>,
    id: &str,
    port: &str,
    label: &str,
) {
    let row = h
        .state()
        .canvas
        .row_rect(id, true, port)
        .expect("the row is drawn");
    let origin = h.state().canvas.origin();
    let hits: Vec<egui::Rect> = h.query_all_by_label(label).map(|n| n.rect()).collect();
    // Accesskit rectangles of widgets on the canvas are in graph space; the rows are on screen.
    let target = hits
        .iter()
        .map(|r| r.translate(origin.to_vec2()))
        .chain(hits.iter().copied())
        .find(|r| row.expand(2.0).contains(r.center()))
        .unwrap_or_else(|| panic!("`{label}` in row {id}.{port} ({row:?}); candidates {hits:?}"));
    click_at(h, target.center(), Modifiers::NONE);
}

fn click_label(h: &mut egui_kittest::Harness<'static, matgraph_editor::EditorApp>, label: &str) {
    let r = h.get_by_label(label).rect();
    click_at(h, r.center(), Modifiers::NONE);
}

#[test]
fn the_normal_mapped_blinn_phong_from_an_empty_graph() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let saved = dir.path().join("bumped.json");
    let mut session = Session::new_graph();
    // The properties, as the blackboard declares them (its commands).
    for (name, ty) in [
        ("_MainTex", "texture2d"),
        ("_BumpMap", "texture2d"),
        ("_Shininess", "range"),
    ] {
        let decl = property_template(ty).expect("a template");
        session
            .apply(Command::AddProperty {
                name: name.to_owned(),
                decl,
                index: None,
            })
            .expect("the property is added");
    }
    let mut h = harness(session);

    // Nodes from the search popup.
    let o = h.state().canvas.origin();
    add_with_search(&mut h, o + egui::vec2(20.0, 220.0), "texture_sample");
    add_with_search(&mut h, o + egui::vec2(20.0, 480.0), "texture_sample");
    add_with_search(&mut h, o + egui::vec2(330.0, 480.0), "normal_unpack");
    let ids: Vec<String> = h
        .state()
        .session
        .doc()
        .nodes()
        .map(|n| n.id.to_owned())
        .collect();
    assert_eq!(
        ids,
        [
            "out",
            "texture_sample_1",
            "texture_sample_2",
            "normal_unpack_1"
        ]
    );

    // The textures read their properties (the row's `@` menu).
    click_in_row(&mut h, "texture_sample_1", "texture", "@");
    click_label(&mut h, "@_MainTex");
    click_in_row(&mut h, "texture_sample_2", "texture", "@");
    click_label(&mut h, "@_BumpMap");
    click_in_row(&mut h, "out", "specular", "@");
    click_label(&mut h, "@_Shininess");

    // Wires.
    let (a, b) = (
        pin(&h, "texture_sample_2", false, "rgba"),
        pin(&h, "normal_unpack_1", true, "packed"),
    );
    drag(&mut h, a, b);
    let (a, b) = (
        pin(&h, "normal_unpack_1", false, "out"),
        pin(&h, "out", true, "normal"),
    );
    drag(&mut h, a, b);
    let (a, b) = (
        pin(&h, "texture_sample_1", false, "rgba"),
        pin(&h, "out", true, "albedo"),
    );
    drag(&mut h, a, b);
    // float4 into float3 truncates (a warning): pick the components explicitly.
    click_in_row(&mut h, "out", "albedo", "✂");
    click_label(&mut h, ".rgb");

    let s = &h.state().session;
    let problems: Vec<String> = s.diagnostics.iter().map(|d| d.message.clone()).collect();
    assert!(problems.is_empty(), "{problems:?}\n{}", s.doc().to_text());

    // Save As, typing the path.
    h.key_press_modifiers(Modifiers::COMMAND | Modifiers::SHIFT, Key::S);
    h.run_steps(2);
    assert!(
        h.state().session.prompt.is_some(),
        "typing: {}, status: {}",
        h.ctx.egui_wants_keyboard_input(),
        h.state().session.status
    );
    h.state_mut()
        .session
        .prompt
        .as_mut()
        .expect("the prompt")
        .text = saved.display().to_string();
    h.key_press(Key::Enter);
    h.run_steps(3);
    assert!(!h.state().session.dirty(), "{}", h.state().session.status);

    // What `matgraph build` does with the file: parse, check, generate, validate with naga.
    let text = std::fs::read_to_string(&saved).expect("saved");
    let (built, diags) = matgraph_codegen::build(&text, &matgraph_codegen::Options::default());
    assert!(built.is_some() && diags.is_empty(), "{:?}\n{text}", diags);
    // Kept for a look or a `matgraph build` by hand.
    if let Some(out) = std::env::var_os("MATGRAPH_FIRST_MATERIAL_OUT") {
        std::fs::write(out, &text).expect("copied");
    }
}
