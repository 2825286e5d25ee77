//! Preview speed: the frame time of each example (256 x 256, sphere), and the time from a changed
//! document to the first frame with its new pipeline (compile + `set_material` + render).
//!
//! Quick check without timing: `cargo test -p matgraph-preview --bench frame`.
//! Mesa's on-disk shader cache is disabled so that the graph-change numbers include the driver's
//! shader compile, as an edit of a new graph would.

use criterion::{BenchmarkId, Criterion, criterion_group};
use matgraph_codegen::Options;
use matgraph_preview::{Renderer, Textures};
use std::path::PathBuf;
use std::time::Duration;

const SIZE: u32 = 256;

fn examples() -> Vec<(String, String)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("examples/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    paths.sort();
    paths
        .into_iter()
        .map(|p| {
            let name = p.file_stem().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read_to_string(&p).expect("example text"))
        })
        .collect()
}

fn renderer() -> Renderer {
    Renderer::new().unwrap_or_else(|e| panic!("the preview benches need an adapter: {e}"))
}

fn frame(c: &mut Criterion) {
    let mut r = renderer();
    let options = Options {
        shader_f16: r.shader_f16(),
        ..Options::default()
    };
    let textures = Textures::with_sky();
    let mut group = c.benchmark_group("frame_256");
    for (name, text) in examples() {
        let (Some((m, s)), _) = matgraph_codegen::build(&text, &options) else {
            panic!("{name} does not compile");
        };
        r.set_material(&m, &s, &textures).expect("set_material");
        r.render(SIZE, SIZE).expect("first frame");
        group.bench_function(BenchmarkId::from_parameter(&name), |b| {
            b.iter(|| r.render(SIZE, SIZE).expect("frame"))
        });
    }
    group.finish();
}

fn graph_change(c: &mut Criterion) {
    let mut r = renderer();
    let options = Options {
        shader_f16: r.shader_f16(),
        ..Options::default()
    };
    let textures = Textures::with_sky();
    let mut group = c.benchmark_group("graph_change_to_first_frame");
    for (name, text) in examples() {
        group.bench_function(BenchmarkId::from_parameter(&name), |b| {
            b.iter(|| {
                let (Some((m, s)), _) = matgraph_codegen::build(&text, &options) else {
                    panic!("{name} does not compile");
                };
                r.set_material(&m, &s, &textures).expect("set_material");
                r.render(SIZE, SIZE).expect("frame")
            })
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    targets = frame, graph_change
}

fn main() {
    if std::env::var_os("MESA_SHADER_CACHE_DISABLE").is_none() {
        // SAFETY: at the start of main, before any other thread exists.
        unsafe { std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true") };
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
