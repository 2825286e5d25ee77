//! Compile-time benchmarks: for each example material and for generated graphs of 1k, 10k and
//! 100k nodes (serial chains and balanced binary trees), (a) parse -> check -> optimise -> WGSL
//! emission and (b) validation as `generate` does it (the naga module built from the IR, then
//! validated); plus a per-stage breakdown of the 10k and 100k graphs, with the old path's stage
//! (naga's WGSL front end parsing our text) beside it for the ratio.
//!
//! `cargo bench -p matgraph-codegen --bench compile` (a few minutes, most of it the old path's
//! WGSL front end on the 100k-node graphs; see docs/compile_time.md for whole-process figures).

#[path = "../tests/common/big_graph.rs"]
mod big_graph;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use matgraph_codegen::Options;
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

const SPLIT: usize = matgraph_codegen::naga_module::SPLIT_LOCALS;

/// parse -> check -> optimise -> emit; returns the WGSL.
fn codegen(text: &str, opts: &Options) -> String {
    let (material, diags) = matgraph_graph::compile(text);
    let Some(m) = material else {
        panic!("the material does not compile: {:?}", diags.0.first());
    };
    match matgraph_codegen::generate(&m, opts) {
        Ok(s) => s.wgsl,
        Err(e) => panic!("generation failed: {:?}", e.0.first()),
    }
}

/// What `generate` validates: the module built from the IR.
fn validate(m: &matgraph_graph::Material, opts: &Options) {
    let plan = matgraph_codegen::plan::plan(m, opts);
    let module = matgraph_codegen::naga_module::build(m, opts, &plan, SPLIT).expect("emission");
    if let Err(e) = matgraph_codegen::validate_module(&module, false) {
        panic!("invalid module: {e:?}");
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
        let material = material.expect("checked above");
        g.bench_with_input(BenchmarkId::new("codegen", &name), &text, |b, t| {
            b.iter(|| codegen(black_box(t), &opts))
        });
        g.bench_with_input(BenchmarkId::new("validate", &name), &material, |b, m| {
            b.iter(|| validate(black_box(m), &opts))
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
            let (material, _) = matgraph_graph::compile(&text);
            let material = material.expect("a material");
            g.throughput(Throughput::Elements(n as u64));
            g.bench_with_input(BenchmarkId::new("codegen", n), &text, |b, t| {
                b.iter(|| codegen(black_box(t), &opts))
            });
            g.bench_with_input(BenchmarkId::new("validate", n), &material, |b, m| {
                b.iter(|| validate(black_box(m), &opts))
            });
        }
        g.finish();
    }
}

/// Where the time of a build goes: each stage alone, for the 10k and 100k chains and trees.
/// `naga_build` + `naga_validate` is what `generate` does now; `old_wgsl_parse` +
/// `old_validate` is what it did (naga's WGSL front end on our text, then validation of its
/// module), measured in the same run for the ratio.
fn bench_stages(c: &mut Criterion) {
    let opts = Options::default();
    let mut g = c.benchmark_group("stages");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    for n in [10_000, 100_000] {
        for (shape, text) in [("chain", big_graph::chain(n)), ("tree", big_graph::tree(n))] {
            let id = |stage: &str| BenchmarkId::new(stage, format!("{shape}_{n}"));
            let (doc, _) = matgraph_graph::format::parse(&text);
            let doc = doc.expect("a document");
            let (material, _) = matgraph_graph::check::check(&doc);
            let material = material.expect("a material");
            let plan = matgraph_codegen::plan::plan(&material, &opts);
            let module = matgraph_codegen::naga_module::build(&material, &opts, &plan, SPLIT)
                .expect("emission");
            let info = matgraph_codegen::validate_module(&module, false).expect("valid");
            let wgsl_text = matgraph_codegen::wgsl::write(&material, &plan.layout, &module, &info)
                .expect("written");
            let parsed = naga::front::wgsl::parse_str(&wgsl_text).expect("WGSL parses");
            g.bench_function(id("format_parse"), |b| {
                b.iter(|| matgraph_graph::format::parse(black_box(&text)))
            });
            g.bench_function(id("check"), |b| {
                b.iter(|| matgraph_graph::check::check(black_box(&doc)))
            });
            g.bench_function(id("plan"), |b| {
                b.iter(|| matgraph_codegen::plan::plan(black_box(&material), &opts))
            });
            g.bench_function(id("write"), |b| {
                b.iter(|| {
                    matgraph_codegen::wgsl::write(
                        black_box(&material),
                        &plan.layout,
                        &module,
                        &info,
                    )
                    .unwrap()
                })
            });
            g.bench_function(id("naga_build"), |b| {
                b.iter(|| {
                    matgraph_codegen::naga_module::build(black_box(&material), &opts, &plan, SPLIT)
                        .unwrap()
                })
            });
            g.bench_function(id("naga_validate"), |b| {
                b.iter(|| matgraph_codegen::validate_module(black_box(&module), false).unwrap())
            });
            g.bench_function(id("old_wgsl_parse"), |b| {
                b.iter(|| naga::front::wgsl::parse_str(black_box(&wgsl_text)).unwrap())
            });
            g.bench_function(id("old_validate"), |b| {
                b.iter(|| matgraph_codegen::validate_module(black_box(&parsed), false).unwrap())
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench_examples, bench_generated, bench_stages);
criterion_main!(benches);
