//! The UI frame while a recompile runs, against the idle frame (issue 12: within 1.5x).
//!
//! The editor on a wgpu harness (the window's device is lavapipe here) with the seed's
//! Blinn-Phong material; "idle" frames are `Harness::step` with nothing changing, "compiling"
//! frames are steps while the compile worker checks, generates and builds the pipeline of an
//! edit (the method of the specular node flipped, which changes the WGSL). The edit itself is
//! applied outside the timed frames; the first frame after it (the edit's own frame: the canvas
//! rebuilt from the document and the text handed to the worker, as after any edit) is counted
//! apart from the frames that only run while the worker compiles. Prints medians and p90s and
//! their ratios; run with
//! `cargo bench -p matgraph-editor --bench recompile_frame`.

use egui_kittest::Harness;
use matgraph_editor::{EditorApp, Session};
use matgraph_graph::edit::Command;
use serde_json::json;
use std::path::Path;
use std::time::{Duration, Instant};

const SAMPLES: usize = 300;

fn median_p90(mut v: Vec<Duration>) -> (Duration, Duration) {
    if v.is_empty() {
        return (Duration::ZERO, Duration::ZERO);
    }
    v.sort();
    (v[v.len() / 2], v[v.len() * 9 / 10])
}

fn main() {
    if !matgraph_preview::gpu_test::available() {
        eprintln!("recompile_frame: no GPU adapter, nothing measured");
        return;
    }
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/blinn_phong_by_hand.json");
    let session = Session::open(&file).expect("the example opens");
    let gpu = egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        Default::default(),
    );
    let app = EditorApp::new(session, Some(gpu.clone()));
    let mut h = Harness::builder()
        .with_size([1600.0, 1000.0])
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(gpu))
        .build_ui_state(|ui, app: &mut EditorApp| app.show(ui), app);
    let start = Instant::now();
    while h.state().panels.preview.pipelines_built() == 0 || h.state().panels.preview.compiling() {
        h.step();
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no first compile"
        );
    }
    h.run_steps(20);

    let mut idle = Vec::new();
    while idle.len() < SAMPLES {
        let t = Instant::now();
        h.step();
        idle.push(t.elapsed());
    }

    let mut busy = Vec::new();
    let mut edit_frames = Vec::new();
    let mut compile_times = Vec::new();
    let mut exact = false;
    // A compile that finishes within the edit's own frame adds no compiling frame: bounded.
    while busy.len() < SAMPLES && compile_times.len() < 1000 {
        exact = !exact;
        let method = if exact { "exact" } else { "schlick" };
        h.state_mut()
            .session
            .apply(Command::SetSetting {
                node: "i_specular".into(),
                name: "method".into(),
                value: Some(json!(method)),
            })
            .expect("the setting exists");
        let built = h.state().panels.preview.pipelines_built();
        // Frames until the new pipeline is installed.
        let began = Instant::now();
        let mut first = true;
        loop {
            let t = Instant::now();
            h.step();
            let took = t.elapsed();
            let p = &h.state().panels.preview;
            if p.pipelines_built() > built {
                break;
            }
            if std::mem::take(&mut first) {
                edit_frames.push(took);
            } else {
                busy.push(took);
            }
            assert!(
                began.elapsed() < Duration::from_secs(60),
                "the compile never finished"
            );
        }
        compile_times.push(began.elapsed());
    }
    let (im, ip) = median_p90(idle);
    let (bm, bp) = median_p90(busy.clone());
    let (em, ep) = median_p90(edit_frames.clone());
    let (cm, _) = median_p90(compile_times.clone());
    println!(
        "frame idle: median {:.2} ms, p90 {:.2} ms ({SAMPLES} frames)",
        im.as_secs_f64() * 1e3,
        ip.as_secs_f64() * 1e3
    );
    println!(
        "frame while compiling: median {:.2} ms, p90 {:.2} ms ({} frames over {} recompiles, median recompile {:.0} ms)",
        bm.as_secs_f64() * 1e3,
        bp.as_secs_f64() * 1e3,
        busy.len(),
        compile_times.len(),
        cm.as_secs_f64() * 1e3
    );
    println!(
        "the edit's own frame: median {:.2} ms, p90 {:.2} ms ({} edits), {:.2}x idle",
        em.as_secs_f64() * 1e3,
        ep.as_secs_f64() * 1e3,
        edit_frames.len(),
        em.as_secs_f64() / im.as_secs_f64()
    );
    println!(
        "ratio compiling / idle: median {:.2}x, p90 {:.2}x (target: within 1.5x)",
        bm.as_secs_f64() / im.as_secs_f64(),
        bp.as_secs_f64() / ip.as_secs_f64()
    );
}
