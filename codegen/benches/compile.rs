//! Compile-time benchmarks: for each example material and for generated graphs of 1k, 10k and
//! 100k nodes (serial chains and balanced binary trees), (a) parse -> check -> optimise -> WGSL
//! emission and (b) naga validation of the result; plus a per-stage breakdown of the largest
//! graphs.
//!
//! `cargo bench -p matgraph-codegen --bench compile` (a few minutes, most of it naga's WGSL front
//! end on the 100k-node graphs; see docs/compile_time.md for whole-process figures).

#[path = "../tests/common/big_graph.rs"]
mod big_graph;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use matgraph_codegen::Options;
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

/// parse -> check -> optimise -> emit; returns the WGSL.
fn codegen(text: &str, opts: &Options) -> String {
    let (material, diags) = matgraph_graph::compile(text);
    let Some(m) = material else {
        panic!("the material does not compile: {:?}", diags.0.first());
    };
    match matgraph_codegen::wgsl::Writer::new(&m, opts).write() {
        Ok(e) => e.wgsl,
        Err(e) => panic!("emission failed: {}", e.message),
    }
}

fn validate(wgsl: &str) {
    if let Err((msg, _)) = matgraph_codegen::validate(wgsl, false) {
        panic!("invalid WGSL: {msg}");
    }
}

fn examples() -> Vec<(String, String)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let mut found: Vec<(String, String)> = std::fs::read_dir(&dir)
        .map(|entries| {
            entries
                .filter_map(Result::ok)
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|x| x == "json"))
                .filter_map(|p| {
                    let name = p.file_stem()?.to_string_lossy().into_owned();
                    Some((name, std::fs::read_to_string(&p).ok()?))
                })
                .collect()
        })
        .unwrap_or_default();
    found.sort();
    found
}

fn bench_examples(c: &mut Criterion) {
    let opts = Options::default();
    let mut g = c.benchmark_group("examples");
    g.warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1));
    for (name, text) in examples() {
        let (material, _) = matgraph_graph::compile(&text);
        if material.is_none() {
            eprintln!("skipping example {name}: it does not compile");
            continue;
        }
        let wgsl = codegen(&text, &opts);
        g.bench_with_input(BenchmarkId::new("codegen", &name), &text, |b, t| {
            b.iter(|| codegen(black_box(t), &opts))
        });
        g.bench_with_input(BenchmarkId::new("validate", &name), &wgsl, |b, w| {
            b.iter(|| validate(black_box(w)))
        });
    }
    g.finish();
}

const SIZES: [usize; 3] = [1_000, 10_000, 100_000];

fn bench_generated(c: &mut Criterion) {
    let opts = Options::default();
    for (shape, make) in [
        ("chain", big_graph::chain as fn(usize) -> String),
        ("tree", big_graph::tree),
    ] {
        let mut g = c.benchmark_group(shape);
        g.sample_size(10)
            .warm_up_time(Duration::from_millis(500))
            .measurement_time(Duration::from_secs(3));
        for n in SIZES {
            let text = make(n);
            let wgsl = codegen(&text, &opts);
            g.throughput(Throughput::Elements(n as u64));
            g.bench_with_input(BenchmarkId::new("codegen", n), &text, |b, t| {
                b.iter(|| codegen(black_box(t), &opts))
            });
            g.bench_with_input(BenchmarkId::new("validate", n), &wgsl, |b, w| {
                b.iter(|| validate(black_box(w)))
            });
        }
        g.finish();
    }
}

/// Where the time of a 100k-node build goes: each stage alone. naga's WGSL front end is the
/// rest of `validate` (it is not benchmarked alone: at 100k nodes it takes seconds per run).
fn bench_stages(c: &mut Criterion) {
    let opts = Options::default();
    let mut g = c.benchmark_group("stages_100k");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    for (shape, text) in [
        ("chain", big_graph::chain(100_000)),
        ("tree", big_graph::tree(100_000)),
    ] {
        let (doc, _) = matgraph_graph::format::parse(&text);
        let doc = doc.expect("a document");
        let (material, _) = matgraph_graph::check::check(&doc);
        let material = material.expect("a material");
        let wgsl = codegen(&text, &opts);
        let module = naga::front::wgsl::parse_str(&wgsl).expect("WGSL parses");
        g.bench_function(BenchmarkId::new("json_parse", shape), |b| {
            b.iter(|| serde_json::from_str::<serde_json::Value>(black_box(&text)).unwrap())
        });
        g.bench_function(BenchmarkId::new("format_parse", shape), |b| {
            b.iter(|| matgraph_graph::format::parse(black_box(&text)))
        });
        g.bench_function(BenchmarkId::new("check", shape), |b| {
            b.iter(|| matgraph_graph::check::check(black_box(&doc)))
        });
        g.bench_function(BenchmarkId::new("write", shape), |b| {
            b.iter(|| {
                matgraph_codegen::wgsl::Writer::new(black_box(&material), &opts)
                    .write()
                    .ok()
                    .unwrap()
            })
        });
        g.bench_function(BenchmarkId::new("naga_validate", shape), |b| {
            b.iter(|| {
                naga::valid::Validator::new(
                    naga::valid::ValidationFlags::all(),
                    naga::valid::Capabilities::default(),
                )
                .validate(black_box(&module))
                .unwrap()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench_examples, bench_generated, bench_stages);
criterion_main!(benches);
