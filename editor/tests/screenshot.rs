//! The README's screenshot: the editor on the seed's normal-mapped Blinn-Phong, rendered through
//! egui's wgpu renderer (lavapipe on a machine without a GPU), with the master preview and the
//! node thumbnails drawn on the same device. Written to docs/images/editor.png only with
//! `MATGRAPH_SCREENSHOT=1`; otherwise the test checks that the frame renders and is not blank.

mod common;

use matgraph_editor::{EditorApp, Session};
use std::time::{Duration, Instant};

#[test]
fn the_editor_renders_the_normal_mapped_blinn_phong() {
    if let Err(why) = matgraph_preview::adapter_available() {
        matgraph_preview::gpu_test::skip(&why);
        return;
    }
    let session = Session::open(&common::example("bumped_specular.json")).expect("opens");
    let gpu = egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        Default::default(),
    );
    let app = EditorApp::new(session, Some(gpu.clone()));
    // 1920x1080: the canvas frames the example at a zoom where every label renders whole.
    let mut h = egui_kittest::Harness::builder()
        .with_size([1920.0, 1080.0])
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(gpu))
        .build_ui_state(|ui, app: &mut EditorApp| app.show(ui), app);
    // Until the preview is drawn and the thumbnails on screen are (a few frames after the
    // compile, two thumbnails per frame).
    let start = Instant::now();
    while h.state().panels.preview.image_rect.is_none()
        || h.state()
            .canvas
            .thumbnails
            .shown("albedo")
            .is_none_or(|s| s.stale)
    {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the preview never showed"
        );
        h.step();
        std::thread::sleep(Duration::from_millis(10));
    }
    // The whole graph (A): the first view keeps text readable (zoom 0.8), which at this size
    // shows the output and what feeds it; the README's picture shows every node.
    h.key_press(egui::Key::A);
    h.run_steps(4);
    common::settle_thumbnails(&mut h);
    h.run_steps(4);
    // Every node whole on the canvas and none over another.
    let canvas = &h.state().canvas;
    let rects: Vec<(String, egui::Rect)> = h
        .state()
        .session
        .doc()
        .nodes()
        .map(|n| (n.id.to_owned(), canvas.screen_rect(n.id).expect("drawn")))
        .collect();
    for (i, (a, ra)) in rects.iter().enumerate() {
        assert!(canvas.viewport().contains_rect(*ra), "`{a}` is cut off");
        for (b, rb) in &rects[i + 1..] {
            assert!(!ra.intersects(*rb), "`{a}` overlaps `{b}`");
        }
    }
    let image = h.render().expect("the frame renders");
    let first = image.get_pixel(0, 0);
    assert!(
        image.pixels().any(|p| p != first),
        "the rendered frame is one colour"
    );
    if std::env::var_os("MATGRAPH_SCREENSHOT").is_some() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/images/editor.png");
        image.save(path).expect("the screenshot is written");
    }
}

/// The README's screenshot of an organised graph: the seed's material with two frames, a reroute
/// point on the normal's wire and a sticky note, at 1920x1080, written to
/// docs/images/editor_organised.png with `MATGRAPH_SCREENSHOT=1`. They are made with the commands
/// the canvas issues for a double-click on a wire, Ctrl+G (around the drawn nodes) and N.
#[test]
fn the_editor_renders_a_framed_rerouted_graph_with_a_note() {
    use matgraph_graph::edit::{Command, InPort};
    if let Err(why) = matgraph_preview::adapter_available() {
        matgraph_preview::gpu_test::skip(&why);
        return;
    }
    let mut session = Session::open(&common::example("bumped_specular.json")).expect("opens");
    // Room between the albedo and the normal-map rows for two frames.
    session
        .apply(Command::MoveNodes {
            moves: vec![
                ("packed".to_owned(), [236.0, 330.0]),
                ("n".to_owned(), [606.0, 310.0]),
                ("gloss".to_owned(), [606.0, 600.0]),
                ("out".to_owned(), [1160.0, 150.0]),
            ],
        })
        .expect("moves");
    session
        .apply(Command::Reroute {
            to: InPort::new("out", "normal"),
            at: Some([1030.0, 470.0]),
        })
        .expect("a reroute point");
    let gpu = egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        Default::default(),
    );
    let app = EditorApp::new(session, Some(gpu.clone()));
    let mut h = egui_kittest::Harness::builder()
        .with_size([1920.0, 1080.0])
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(gpu))
        .build_ui_state(|ui, app: &mut EditorApp| app.show(ui), app);
    h.key_press(egui::Key::A);
    h.run_steps(6);
    let around = |h: &egui_kittest::Harness<'static, EditorApp>, ids: &[&str]| {
        let bb = ids
            .iter()
            .filter_map(|id| h.state().canvas.graph_rect(id))
            .fold(egui::Rect::NOTHING, |a, r| a.union(r));
        matgraph_editor::canvas::annotations::frame_around(bb)
    };
    let (albedo, normal) = (
        around(&h, &["albedo", "tint"]),
        around(&h, &["packed", "n"]),
    );
    let gloss = h.state().canvas.graph_rect("gloss").expect("drawn");
    let frame = |title: &str, colour: [u8; 3], r: egui::Rect| {
        serde_json::json!({ "title": title, "color": colour, "x": r.min.x.round(), "y": r.min.y.round(),
            "w": r.width().round(), "h": r.height().round() })
    };
    let data = serde_json::json!({
        "frames": [frame("Albedo", [70, 110, 160], albedo), frame("Normal map", [70, 140, 95], normal)],
        "notes": [{ "text": "Gloss is the red channel of _GlossMap: brighter mortar, duller bricks.",
            "x": (gloss.left() - 380.0).round(), "y": gloss.top().round(), "w": 330, "h": 80 }]
    });
    let _ = h
        .state_mut()
        .session
        .apply(Command::SetEditorData { value: Some(data) });
    let start = Instant::now();
    while h.state().panels.preview.image_rect.is_none()
        || h.state()
            .canvas
            .thumbnails
            .shown("albedo")
            .is_none_or(|s| s.stale)
    {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the preview never showed"
        );
        h.step();
        std::thread::sleep(Duration::from_millis(10));
    }
    h.key_press(egui::Key::A);
    h.run_steps(4);
    common::settle_thumbnails(&mut h);
    h.run_steps(4);
    assert_eq!(h.state().canvas.annotations().frames.len(), 2);
    let image = h.render().expect("the frame renders");
    if std::env::var_os("MATGRAPH_SCREENSHOT").is_some() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../docs/images/editor_organised.png"
        );
        image.save(path).expect("the screenshot is written");
    }
}
