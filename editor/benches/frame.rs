//! The editor's UI frame without rasterisation: egui layout of the whole window (canvas and
//! panels) plus tessellation into meshes, for graphs of 20, 200 and 1000 nodes. What the GPU
//! then does with the meshes is not measured (the issue asks for layout + tessellation).

use criterion::{Criterion, criterion_group, criterion_main};
use eframe::egui;
use matgraph_editor::{EditorApp, Session};
use std::hint::black_box;

/// A material of `n` nodes: chains of `multiply` feeding `add`s that reach the output, laid
/// out on a grid so that a large graph is mostly off screen (as it is in use).
fn material(n: usize) -> String {
    let mut nodes = vec![r#""uv": { "op": "uv", "editor": { "x": 0, "y": 0 } }"#.to_owned()];
    let mut prev = "uv".to_owned();
    for i in 1..n.saturating_sub(1) {
        let id = format!("n{i}");
        let (x, y) = ((i % 30) * 260, (i / 30) * 160);
        nodes.push(format!(
            r#""{id}": {{ "op": "multiply", "in": {{ "a": "{prev}", "b": 0.5 }}, "editor": {{ "x": {x}, "y": {y} }} }}"#
        ));
        prev = id;
    }
    nodes.push(format!(
        r#""out": {{ "op": "surface_output", "lighting": "lambert", "in": {{ "albedo": "{prev}.xyx" }}, "editor": {{ "x": 8000, "y": 0 }} }}"#
    ));
    format!(
        "{{\n  \"matgraph\": 1,\n  \"nodes\": {{\n    {}\n  }}\n}}\n",
        nodes.join(",\n    ")
    )
}

fn input() -> egui::RawInput {
    egui::RawInput {
        screen_rect: Some(egui::Rect::from_min_size(
            egui::Pos2::ZERO,
            egui::vec2(1600.0, 1000.0),
        )),
        ..Default::default()
    }
}

fn frame(c: &mut Criterion) {
    let mut group = c.benchmark_group("ui_frame");
    group.sample_size(20);
    for n in [20usize, 200, 1000] {
        let session = Session::from_text(&material(n), None).expect("the bench material parses");
        assert_eq!(session.doc().nodes().count(), n);
        let mut app = EditorApp::new(session, None);
        let ctx = egui::Context::default();
        // A few warm-up frames: fonts, node sizes measured, the first fit of the view.
        for _ in 0..3 {
            let _ = ctx.run_ui(input(), |ui| app.show(ui));
        }
        group.bench_function(format!("{n}_nodes"), |b| {
            b.iter(|| {
                let out = ctx.run_ui(input(), |ui| app.show(ui));
                let meshes = ctx.tessellate(out.shapes, out.pixels_per_point);
                black_box(meshes.len())
            })
        });
    }
    group.finish();
}

/// Undo in a 500-node graph as the user sees it (issue 12: under 5 ms): `Session::undo` (the
/// document step and the recheck that follows it) and the next UI frame, which rebuilds the
/// canvas from the document. Each sample first makes the step (one node moved) untimed.
fn undo(c: &mut Criterion) {
    use matgraph_graph::edit::Command;
    let mut group = c.benchmark_group("undo_500_nodes");
    group.sample_size(20);
    let session = Session::from_text(&material(500), None).expect("the bench material parses");
    let mut app = EditorApp::new(session, None);
    let ctx = egui::Context::default();
    for _ in 0..3 {
        let _ = ctx.run_ui(input(), |ui| app.show(ui));
    }
    group.bench_function("frame_alone", |b| {
        b.iter(|| {
            let out = ctx.run_ui(input(), |ui| app.show(ui));
            black_box(ctx.tessellate(out.shapes, out.pixels_per_point).len())
        })
    });
    group.bench_function("undo_alone", |b| {
        b.iter_custom(|iters| {
            let mut total = std::time::Duration::ZERO;
            for i in 0..iters {
                let _ = app.session.apply(Command::MoveNodes {
                    moves: vec![("n250".to_owned(), [i as f64, 40.0])],
                });
                let t = std::time::Instant::now();
                app.session.undo();
                total += t.elapsed();
            }
            total
        })
    });
    group.bench_function("undo_and_frame", |b| {
        b.iter_custom(|iters| {
            let mut total = std::time::Duration::ZERO;
            for i in 0..iters {
                let _ = app.session.apply(Command::MoveNodes {
                    moves: vec![("n250".to_owned(), [i as f64, 40.0])],
                });
                let _ = ctx.run_ui(input(), |ui| app.show(ui));
                let t = std::time::Instant::now();
                app.session.undo();
                let out = ctx.run_ui(input(), |ui| app.show(ui));
                black_box(ctx.tessellate(out.shapes, out.pixels_per_point).len());
                total += t.elapsed();
            }
            total
        })
    });
    group.finish();
}

criterion_group!(benches, frame, undo);
criterion_main!(benches);
