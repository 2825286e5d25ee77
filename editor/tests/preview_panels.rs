//! The master preview inside the editor, on the window's own wgpu device (lavapipe in CI): an
//! edit changes its pixels, undo restores them, a property slider changes them without a new
//! pipeline, and the blackboard's slider drag is one undo step.

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use matgraph_editor::{EditorApp, Session};
use matgraph_graph::edit::{Command, InPort, OutPort};
use std::path::Path;
use std::time::{Duration, Instant};

fn example(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(name)
}

/// The editor on a wgpu harness, or `None` (with the reason on standard error) when this
/// machine has no adapter and MATGRAPH_REQUIRE_GPU is not set.
fn gpu_harness(name: &str) -> Option<Harness<'static, EditorApp>> {
    // Says so in one line (or fails under MATGRAPH_REQUIRE_GPU) when there is none.
    if !matgraph_preview::gpu_test::available() {
        return None;
    }
    let session = Session::open(&example(name)).expect("the example opens");
    // One render state for the harness and the app: the preview draws on the device that
    // egui renders with, as in the window.
    let gpu = egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        Default::default(),
    );
    let mut app = EditorApp::new(session, Some(gpu.clone()));
    app.canvas.fixed_view = Some(matgraph_editor::canvas::FixedView::UNSCALED);
    let mut h = Harness::builder()
        .with_size([1600.0, 1000.0])
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(gpu))
        .build_ui_state(|ui, app: &mut EditorApp| app.show(ui), app);
    settle(&mut h);
    Some(h)
}

/// Steps until the preview has no compile in flight and has drawn the result.
fn settle(h: &mut Harness<'static, EditorApp>) {
    let start = Instant::now();
    loop {
        h.step();
        let p = &h.state().panels.preview;
        if !p.compiling() && p.pipelines_built() > 0 && p.image_rect.is_some() {
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the compile never finished"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    h.run_steps(2);
}

/// The preview's pixels as they are on screen.
fn preview_pixels(h: &mut Harness<'static, EditorApp>) -> Vec<u8> {
    let rect = h
        .state()
        .panels
        .preview
        .image_rect
        .expect("the preview is shown");
    let image = h.render().expect("the harness renders");
    let ppp = h.ctx.pixels_per_point();
    let (x0, y0) = ((rect.min.x * ppp) as u32, (rect.min.y * ppp) as u32);
    let (x1, y1) = ((rect.max.x * ppp) as u32, (rect.max.y * ppp) as u32);
    let mut out = Vec::new();
    for y in y0..y1.min(image.height()) {
        for x in x0..x1.min(image.width()) {
            out.extend_from_slice(&image.get_pixel(x, y).0);
        }
    }
    assert!(!out.is_empty());
    out
}

fn differing(a: &[u8], b: &[u8]) -> usize {
    a.chunks(4).zip(b.chunks(4)).filter(|(p, q)| p != q).count()
}

#[test]
fn an_edit_changes_the_preview_and_undo_restores_it() {
    let Some(mut h) = gpu_harness("blinn_phong_by_hand.json") else {
        return;
    };
    let before = preview_pixels(&mut h);
    let pipelines = h.state().panels.preview.pipelines_built();
    // Albedo from the diffuse term alone: no ambient, no specular.
    h.state_mut()
        .session
        .apply(Command::Connect {
            from: OutPort::node("i_diffuse"),
            to: InPort::new("out", "albedo"),
        })
        .expect("the connection is allowed");
    settle(&mut h);
    assert_eq!(h.state().panels.preview.pipelines_built(), pipelines + 1);
    let edited = preview_pixels(&mut h);
    assert!(
        differing(&before, &edited) > 100,
        "the preview did not change after the edit"
    );
    h.state_mut().session.undo();
    settle(&mut h);
    let undone = preview_pixels(&mut h);
    assert_eq!(
        differing(&before, &undone),
        0,
        "undo did not restore the preview"
    );
}

#[test]
fn a_property_slider_changes_the_pixels_with_no_new_pipeline_in_one_undo_step() {
    let Some(mut h) = gpu_harness("blinn_phong_by_hand.json") else {
        return;
    };
    let before = preview_pixels(&mut h);
    let pipelines = h.state().panels.preview.pipelines_built();
    let undo_steps_before = h.state().session.edit.can_undo();
    assert!(!undo_steps_before);
    // Drag the shininess slider from its middle to its left end, in several frames.
    let rect = h
        .get_by_role_and_label(egui::accesskit::Role::Slider, "_Shininess")
        .rect();
    let (a, b) = (
        rect.center(),
        egui::pos2(rect.left() + 2.0, rect.center().y),
    );
    h.hover_at(a);
    h.step();
    h.drag_at(a);
    h.step();
    for t in [0.25f32, 0.5, 0.75, 1.0] {
        h.hover_at(a + (b - a) * t);
        h.step();
    }
    h.drop_at(b);
    h.run_steps(3);
    let value = h
        .state()
        .session
        .doc()
        .property("_Shininess")
        .and_then(|d| d.get("default"))
        .and_then(|v| v.as_f64())
        .expect("a number");
    assert!(value < 64.0, "the slider did not move: {value}");
    settle(&mut h);
    let after = preview_pixels(&mut h);
    assert!(
        differing(&before, &after) > 50,
        "the highlight did not change"
    );
    assert_eq!(
        h.state().panels.preview.pipelines_built(),
        pipelines,
        "a value change built a pipeline"
    );
    // The whole drag is one step: one undo gives the default back.
    assert_eq!(
        h.state().session.edit.undo_label(),
        Some("change property value")
    );
    h.state_mut().session.undo();
    assert!(
        !h.state().session.edit.can_undo(),
        "the drag took more than one undo step"
    );
    settle(&mut h);
    assert_eq!(differing(&before, &preview_pixels(&mut h)), 0);
    assert_eq!(h.state().panels.preview.pipelines_built(), pipelines);
}

#[test]
fn a_graph_with_errors_keeps_the_last_good_preview() {
    let Some(mut h) = gpu_harness("blinn_phong_by_hand.json") else {
        return;
    };
    let before = preview_pixels(&mut h);
    let pipelines = h.state().panels.preview.pipelines_built();
    // An unknown op: the node stays as a placeholder and the checker rejects the document.
    h.state_mut()
        .session
        .apply(Command::ReplaceNode {
            id: "i_specular".into(),
            json: serde_json::json!({ "op": "no_such_op" }),
        })
        .expect("a placeholder is allowed");
    h.run_steps(3);
    settle(&mut h);
    assert!(h.state().session.diagnostics.has_errors());
    assert_eq!(h.state().panels.preview.pipelines_built(), pipelines);
    assert_eq!(differing(&before, &preview_pixels(&mut h)), 0);
    assert!(
        h.state()
            .panels
            .preview
            .status
            .contains("last good preview"),
        "{}",
        h.state().panels.preview.status
    );
}

/// The UI frame while a recompile runs against the idle frame (issue 12: within 1.5x). A
/// measurement, not a check: `cargo test -p matgraph-editor --test preview_panels -- --ignored
/// --nocapture frame_time` (the optimised run is `cargo bench --bench recompile_frame`).
#[test]
#[ignore]
fn frame_time_while_recompiling() {
    let Some(mut h) = gpu_harness("blinn_phong_by_hand.json") else {
        return;
    };
    const SAMPLES: usize = 200;
    let median = |mut v: Vec<Duration>| {
        v.sort();
        (v[v.len() / 2], v[v.len() * 9 / 10])
    };
    let mut idle = Vec::new();
    while idle.len() < SAMPLES {
        let t = Instant::now();
        h.step();
        idle.push(t.elapsed());
    }
    let (mut busy, mut compiles, mut exact) = (Vec::new(), Vec::new(), false);
    while busy.len() < SAMPLES {
        exact = !exact;
        h.state_mut()
            .session
            .apply(Command::SetSetting {
                node: "i_specular".into(),
                name: "method".into(),
                value: Some(serde_json::json!(if exact { "exact" } else { "schlick" })),
            })
            .expect("the setting exists");
        let built = h.state().panels.preview.pipelines_built();
        let began = Instant::now();
        loop {
            let t = Instant::now();
            h.step();
            let took = t.elapsed();
            if h.state().panels.preview.pipelines_built() > built {
                break;
            }
            busy.push(took);
            assert!(began.elapsed() < Duration::from_secs(60));
        }
        compiles.push(began.elapsed());
    }
    let ((im, ip), (bm, bp), (cm, _)) =
        (median(idle), median(busy.clone()), median(compiles.clone()));
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    println!("frame idle: median {:.2} ms, p90 {:.2} ms", ms(im), ms(ip));
    println!(
        "frame while compiling: median {:.2} ms, p90 {:.2} ms ({} frames, {} recompiles, median recompile {:.0} ms)",
        ms(bm),
        ms(bp),
        busy.len(),
        compiles.len(),
        ms(cm)
    );
    println!(
        "ratio: median {:.2}x, p90 {:.2}x",
        ms(bm) / ms(im),
        ms(bp) / ms(ip)
    );
}
