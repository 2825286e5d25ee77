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
    h.run_steps(12);
    // Every node whole on the canvas (framed after opening) and none over another.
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
/// docs/images/editor_organised.png with `MATGRAPH_SCREENSHOT=1`. The frames, the point and the
/// note are made with the commands the canvas issues for Ctrl+G, a double-click on a wire and N.
#[test]
fn the_editor_renders_a_framed_rerouted_graph_with_a_note() {
    use matgraph_graph::edit::{Command, InPort, OutPort};
    if let Err(why) = matgraph_preview::adapter_available() {
        matgraph_preview::gpu_test::skip(&why);
        return;
    }
    let mut session = Session::open(&common::example("bumped_specular.json")).expect("opens");
    let point = session
        .apply(Command::AddNode {
            op: "reroute".to_owned(),
            at: Some([900.0, 330.0]),
        })
        .expect("a reroute point")
        .created[0]
        .clone();
    for (from, to) in [
        (OutPort::node("n"), InPort::new(point.clone(), "in")),
        (OutPort::node(point.clone()), InPort::new("out", "normal")),
    ] {
        session
            .apply(Command::Connect { from, to })
            .expect("connects");
    }
    session
        .apply(Command::SetEditorData {
            value: Some(serde_json::json!({
                "frames": [
                    { "title": "Albedo", "color": [70, 110, 160], "x": 212, "y": -40, "w": 700, "h": 180 },
                    { "title": "Normal map", "color": [70, 140, 95], "x": 212, "y": 150, "w": 700, "h": 215 }
                ],
                "notes": [
                    { "text": "Gloss is the red channel of _GlossMap: brighter mortar, duller bricks.", "x": 212, "y": 560, "w": 330, "h": 80 }
                ]
            })),
        })
        .expect("frames and notes");
    let gpu = egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        Default::default(),
    );
    let app = EditorApp::new(session, Some(gpu.clone()));
    let mut h = egui_kittest::Harness::builder()
        .with_size([1920.0, 1080.0])
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(gpu))
        .build_ui_state(|ui, app: &mut EditorApp| app.show(ui), app);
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
    h.run_steps(12);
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
