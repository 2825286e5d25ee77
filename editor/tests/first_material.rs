//! The "done when": the seed's normal-mapped Blinn-Phong built from an empty graph with
//! the pointer and the keyboard only (the blackboard's add row, type menu, file fields and sRGB
//! box; the search popup; wires dragged pin to pin; the input rows' menus), watched on the
//! master preview while the shininess slider is dragged, saved with Ctrl+S, and the saved file
//! compiled the way `matgraph build` compiles it, with no diagnostics.
//!
//! README.md's "Build your first material" is this test in words: keep the two in step.
//!
//! It runs on the harness's wgpu device (lavapipe in CI; MATGRAPH_REQUIRE_GPU=1 makes a missing
//! adapter a failure instead of a skip).

mod common;

use common::*;
use egui::accesskit::Role;
use egui::{Key, Modifiers};
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
use matgraph_editor::{EditorApp, Session};

type H = Harness<'static, EditorApp>;

/// Clicks the widget labelled `label` inside the row of input `port` of node `id`.
fn click_in_row(h: &mut H, id: &str, port: &str, label: &str) {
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

fn click_label(h: &mut H, label: &str) {
    let r = h.get_by_label(label).rect();
    click_at(h, r.center(), Modifiers::NONE);
}

/// Clicks the entry `label` of the open drop-down menu (not a closed combo box showing it).
fn pick(h: &mut H, label: &str) {
    let r = h
        .query_all_by_label(label)
        .find(|n| n.accesskit_node().role() != Role::ComboBox)
        .unwrap_or_else(|| panic!("`{label}` is in the open menu"))
        .rect();
    click_at(h, r.center(), Modifiers::NONE);
}

/// Replaces the text of the focused field with `text` (Ctrl+A, typing) and presses Enter.
fn type_over(h: &mut H, text: &str) {
    h.key_press_modifiers(Modifiers::COMMAND, Key::A);
    h.step();
    h.event(egui::Event::Text(text.to_owned()));
    h.step();
    h.key_press(Key::Enter);
    h.run_steps(3);
}

/// The blackboard's add row: name, type menu, "add".
fn add_property(h: &mut H, name: &str, ty: &str) {
    let field = h.get_by(|n| n.placeholder() == Some("new property")).rect();
    click_at(h, field.center(), Modifiers::NONE);
    h.event(egui::Event::Text(name.to_owned()));
    h.run_steps(2);
    // The type menu is the combo box on the same row, right of the field.
    let combo = h
        .query_all_by_role(Role::ComboBox)
        .map(|n| n.rect())
        .find(|r| (r.center().y - field.center().y).abs() < 4.0 && r.left() > field.right())
        .expect("the add row's type menu");
    click_at(h, combo.center(), Modifiers::NONE);
    pick(h, ty);
    click_label(h, "add");
    assert!(
        h.state().session.doc().property(name).is_some(),
        "{name} was not added: {:?}",
        h.state().panels.blackboard.message
    );
}

/// The first widget matching `role` and `wanted` below the blackboard name `property` (its row).
fn below_property(h: &H, property: &str, role: Role, wanted: impl Fn(&str) -> bool) -> egui::Rect {
    let top = h
        .get_by_role_and_label(Role::Label, property)
        .rect()
        .center()
        .y;
    h.query_all_by_role(role)
        .filter(|n| {
            wanted(
                &n.value()
                    .or_else(|| n.accesskit_node().label())
                    .unwrap_or_default(),
            )
        })
        .map(|n| n.rect())
        .filter(|r| r.center().y > top)
        .min_by(|a, b| a.top().total_cmp(&b.top()))
        .unwrap_or_else(|| panic!("no {role:?} under {property}"))
}

/// Types `file` into the texture property's file field.
fn set_texture_file(h: &mut H, property: &str, file: &str) {
    let field = below_property(h, property, Role::TextInput, |v| v == "white");
    click_at(h, field.center(), Modifiers::NONE);
    type_over(h, file);
    let decl = h.state().session.doc().property(property).cloned();
    assert_eq!(
        decl.as_ref().and_then(|d| d.get("default")),
        Some(&serde_json::json!(file)),
        "{decl:?}"
    );
}

fn shininess(h: &H) -> f64 {
    h.state()
        .session
        .doc()
        .property("_Shininess")
        .and_then(|d| d.get("default"))
        .and_then(|v| v.as_f64())
        .expect("a number")
}

#[test]
fn the_normal_mapped_blinn_phong_from_an_empty_graph() {
    // The editor started at the root of a checkout (here a folder holding the example's two
    // textures where the checkout has them): texture paths of a graph not yet saved are
    // relative to the working directory, then to the saved file, saved in the same folder.
    // This test binary holds only this test, so changing the process's directory disturbs
    // nothing else.
    let dir = tempfile::tempdir().expect("a temporary directory");
    let textures = dir.path().join("examples/textures");
    std::fs::create_dir_all(&textures).expect("a folder");
    for f in ["bricks_albedo.png", "bricks_normal_rgb.png"] {
        std::fs::copy(example("textures").join(f), textures.join(f))
            .expect("the example's texture is copied");
    }
    std::env::set_current_dir(dir.path()).expect("cd");
    // An untitled graph's autosave goes to the per-user state folder, and one left there by
    // another run would be offered for restoring: keep this run's to itself.
    // SAFETY: no other thread of this process reads the environment yet.
    unsafe { std::env::set_var("MATGRAPH_RECOVERY_DIR", dir.path().join("recovery")) };

    let Some(mut h) = gpu_harness(Session::new_graph()) else {
        return;
    };
    settle(&mut h);

    // The properties, from the blackboard's add row.
    add_property(&mut h, "_MainTex", "texture2d");
    add_property(&mut h, "_BumpMap", "texture2d");
    add_property(&mut h, "_Shininess", "range");
    let names: Vec<String> = h
        .state()
        .session
        .doc()
        .properties()
        .map(|(n, _)| n.to_owned())
        .collect();
    assert_eq!(names, ["_MainTex", "_BumpMap", "_Shininess"]);
    // Their files, typed into the file fields; the normal map is data, not colour.
    set_texture_file(&mut h, "_MainTex", "examples/textures/bricks_albedo.png");
    set_texture_file(
        &mut h,
        "_BumpMap",
        "examples/textures/bricks_normal_rgb.png",
    );
    let srgb = below_property(&h, "_BumpMap", Role::CheckBox, |l| l == "sRGB");
    click_at(&mut h, srgb.center(), Modifiers::NONE);
    assert_eq!(
        h.state()
            .session
            .doc()
            .property("_BumpMap")
            .and_then(|d| d.get("srgb")),
        Some(&serde_json::json!(false))
    );

    // Nodes from the search popup (Space at the pointer, type, Enter). Each lands in free space
    // beside the nodes as drawn, thumbnails included: they are let appear first, so that where
    // a node lands does not depend on how fast the compile worker was (it did under load).
    let o = h.state().canvas.origin();
    for (at, op) in [
        (egui::vec2(20.0, 220.0), "texture_sample"),
        (egui::vec2(20.0, 480.0), "texture_sample"),
        (egui::vec2(330.0, 480.0), "normal_unpack"),
    ] {
        settle_thumbnails(&mut h);
        add_with_search(&mut h, o + at, op);
    }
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

    // The textures read their properties (the row's `@` menu), and so does the shininess.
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
    // Blinn-Phong is the surface output's default lighting: its setting menu shows it.
    let lighting = s
        .material
        .as_ref()
        .and_then(|m| m.roots().surface)
        .map(|r| r.lighting);
    assert_eq!(lighting, Some(matgraph_graph::Lighting::BlinnPhong));
    assert!(
        h.query_all_by_role(Role::ComboBox)
            .any(|n| n.value().as_deref() == Some("blinn_phong")),
        "the output's lighting menu shows blinn_phong"
    );

    // The preview: the whole material compiled, textures loaded, on the sphere.
    settle(&mut h);
    let p = &h.state().panels.preview;
    assert!(
        p.last_diagnostics.is_empty(),
        "{:?}",
        p.last_diagnostics
            .iter()
            .map(|d| d.message.clone())
            .collect::<Vec<_>>()
    );
    settle_thumbnails(&mut h);
    let before = preview_pixels(&mut h);
    let pipelines = h.state().panels.preview.pipelines_built();
    let thumbnail_pipelines = h.state().canvas.thumbnails.pipelines_built();
    let undo_before = h.state().session.edit.undo_label();

    // Drag the shininess slider from its middle (0.5) to about a quarter: a broader highlight.
    let rect = h.get_by_role_and_label(Role::Slider, "_Shininess").rect();
    let start = shininess(&h);
    drag_slider(
        &mut h,
        rect.center(),
        egui::pos2(rect.left() + rect.width() * 0.25, rect.center().y),
    );
    let dragged = shininess(&h);
    assert!(
        dragged > 0.05 && dragged < start - 0.1,
        "the slider did not move to about a quarter: {start} -> {dragged}"
    );
    settle(&mut h);
    settle_thumbnails(&mut h);
    let after = preview_pixels(&mut h);
    assert!(
        differing(&before, &after) > 50,
        "the highlight did not change on the preview"
    );
    assert_eq!(
        h.state().panels.preview.pipelines_built(),
        pipelines,
        "the drag built a pipeline"
    );
    assert_eq!(
        h.state().canvas.thumbnails.pipelines_built(),
        thumbnail_pipelines,
        "the drag built a thumbnail pipeline"
    );
    // One undo step for the whole drag: undo gives the value before it and the step before.
    assert_eq!(
        h.state().session.edit.undo_label(),
        Some("change property value")
    );
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(2);
    assert_eq!(shininess(&h), start, "one undo did not undo the whole drag");
    assert_eq!(h.state().session.edit.undo_label(), undo_before);
    h.key_press_modifiers(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z);
    h.run_steps(2);
    assert_eq!(shininess(&h), dragged);

    // Ctrl+S on a graph never saved asks for the path: type it, Enter.
    h.key_press_modifiers(Modifiers::COMMAND, Key::S);
    h.run_steps(2);
    assert!(
        h.state().session.prompt.is_some(),
        "typing: {}, status: {}",
        h.ctx.egui_wants_keyboard_input(),
        h.state().session.status
    );
    type_over(&mut h, "brick.json");
    assert!(!h.state().session.dirty(), "{}", h.state().session.status);
    let saved = dir.path().join("brick.json");

    // What `matgraph build brick.json` does with the file: parse, check, generate, validate
    // with naga, then look for the texture files next to it (the CLI's own library calls).
    let text = std::fs::read_to_string(&saved).expect("saved");
    let (built, mut diags) = matgraph_codegen::build(&text, &matgraph_codegen::Options::default());
    let (material, _) = built.unwrap_or_else(|| panic!("{diags:?}\n{text}"));
    let base = matgraph_graph::files::base_dir(&saved.to_string_lossy());
    diags.extend(matgraph_graph::files::check_texture_files(
        material.properties(),
        &base,
    ));
    assert!(diags.is_empty(), "{diags:?}\n{text}");
    // The file, byte for byte, is the one the CLI's end-to-end test builds with the real binary
    // (tests/first_material_cli.rs): bless a change with UPDATE_SNAPSHOTS=1 after reading it.
    let expected =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/first_material.json");
    if std::env::var_os("UPDATE_SNAPSHOTS").is_some() {
        std::fs::write(&expected, &text).expect("blessed");
    }
    let want = std::fs::read_to_string(&expected).unwrap_or_default();
    assert!(
        want == text,
        "the saved file is not editor/tests/first_material.json:\n{text}"
    );
    // Leave the folder before it is removed.
    std::env::set_current_dir(env!("CARGO_MANIFEST_DIR")).expect("cd back");
}
