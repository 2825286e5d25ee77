//! The editor's UI frame without rasterisation: egui layout of the whole window (canvas and
//! panels) plus tessellation into meshes, for graphs of 200, 1000 and 5000 nodes with the whole
//! graph fitted in view (A), and at the first view's readable zoom. What the GPU then does with
//! the meshes is not measured (the issue asks for layout + tessellation). Each case runs twice in
//! the same run: as the canvas draws now (nodes out of view cost their room only; at an
//! unreadable zoom, titled boxes with pins and wires) and with `Canvas::full_detail`, every node
//! with its widgets at every zoom, as before issue 20 (the baseline).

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
    for n in [200usize, 1000, 5000] {
        for (view, fitted) in [("fitted", true), ("readable", false)] {
            for (how, full_detail) in [("now", false), ("full_detail", true)] {
                let session =
                    Session::from_text(&material(n), None).expect("the bench material parses");
                assert_eq!(session.doc().nodes().count(), n);
                let mut app = EditorApp::new(session, None);
                app.canvas.full_detail = full_detail;
                let ctx = egui::Context::default();
                // A few warm-up frames: fonts, node sizes measured, the first view (readable:
                // the output node at a readable zoom), then for "fitted" the whole graph (A).
                for _ in 0..3 {
                    let _ = ctx.run_ui(input(), |ui| app.show(ui));
                }
                if fitted {
                    app.canvas.frame_all();
                }
                for _ in 0..3 {
                    let _ = ctx.run_ui(input(), |ui| app.show(ui));
                }
                group.bench_function(format!("{view}_{n}_nodes_{how}"), |b| {
                    b.iter(|| {
                        let out = ctx.run_ui(input(), |ui| app.show(ui));
                        let meshes = ctx.tessellate(out.shapes, out.pixels_per_point);
                        black_box(meshes.len())
                    })
                });
            }
        }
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
