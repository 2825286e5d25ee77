//! Undo in a 500-node graph (issue 12: under 5 ms). Each case times one `Session::undo` of a
//! step already applied (the session is cloned outside the timing), for the steps an editor
//! makes most and the ones that touch the most slots:
//! - a drag of one node (one coalesced step of 60 moves),
//! - a delete of 100 nodes (their slots and every wire into them),
//! - a rename of a property that all 500 nodes read (every node rewritten),
//! - a paste of 100 nodes.
//!
//! `cargo bench -p matgraph-graph --bench edit_undo`
//!
//! Medians on the shared 2-core development machine (heavily loaded, 2026-12-16): drag 1.4 µs,
//! delete 100 nodes 0.70 ms, rename 0.79 ms, paste 100 nodes 26 µs; all far under 5 ms. The
//! costly cases are the ones that reinsert nodes in the middle of the ordered map or rewrite
//! every node; a drag stores only one node's first and last JSON.

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use matgraph_graph::edit::{Command, Doc, Session};
use std::fmt::Write;
use std::hint::black_box;

/// A chain of 500 `add` nodes, each reading the previous one and the property `_P`, positioned
/// on a grid, ending in a `surface_output`.
fn graph(n: usize) -> Doc {
    let mut nodes = String::new();
    let _ = writeln!(
        nodes,
        r#"    "n0": {{ "op": "uv", "editor": {{ "x": 0, "y": 0 }} }},"#
    );
    for i in 1..n - 1 {
        let _ = writeln!(
            nodes,
            r#"    "n{i}": {{ "op": "add", "in": {{ "a": "n{}", "b": "@_P.xy" }}, "editor": {{ "x": {}, "y": {} }} }},"#,
            i - 1,
            (i % 25) * 200,
            (i / 25) * 120
        );
    }
    let _ = writeln!(
        nodes,
        r#"    "out": {{ "op": "surface_output", "in": {{ "albedo": "n{}.xyx" }} }}"#,
        n - 2
    );
    let text = format!(
        "{{\n  \"matgraph\": 1,\n  \"properties\": {{ \"_P\": {{ \"type\": \"float2\", \"default\": [0.1, 0.2] }} }},\n  \"nodes\": {{\n{nodes}  }}\n}}\n"
    );
    let doc = Doc::open(&text).expect("the bench graph opens");
    assert_eq!(doc.node_count(), n);
    doc
}

fn with_step(doc: &Doc, step: impl Fn(&mut Session)) -> Session {
    let mut s = Session::new(doc.clone());
    step(&mut s);
    assert!(s.can_undo());
    s
}

fn bench(c: &mut Criterion) {
    let doc = graph(500);
    let ids: Vec<String> = (200..300).map(|i| format!("n{i}")).collect();
    let cases: Vec<(&str, Session)> = vec![
        (
            "drag one node",
            with_step(&doc, |s| {
                for i in 0..60 {
                    s.apply(Command::MoveNodes {
                        moves: vec![("n250".into(), [i as f64, i as f64])],
                    })
                    .unwrap();
                }
            }),
        ),
        (
            "delete 100 nodes",
            with_step(&doc, |s| {
                s.apply(Command::RemoveNodes { ids: ids.clone() }).unwrap();
            }),
        ),
        (
            "rename a property read by 500 nodes",
            with_step(&doc, |s| {
                s.apply(Command::RenameProperty {
                    from: "_P".into(),
                    to: "_Q".into(),
                })
                .unwrap();
            }),
        ),
        (
            "paste 100 nodes",
            with_step(&doc, |s| {
                let clip = doc.copy_fragment(&ids);
                s.apply(Command::Paste {
                    text: clip,
                    offset: [10.0, 10.0],
                })
                .unwrap();
            }),
        ),
    ];
    let mut g = c.benchmark_group("undo in a 500-node graph");
    for (name, session) in &cases {
        g.bench_function(*name, |b| {
            b.iter_batched(
                || session.clone(),
                |mut s| {
                    black_box(s.undo());
                    s
                },
                BatchSize::LargeInput,
            )
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    // Short: each undo is microseconds; the point is the order of magnitude against 5 ms.
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_millis(500))
        .measurement_time(std::time::Duration::from_secs(2))
        .sample_size(30);
    targets = bench
}
criterion_main!(benches);
