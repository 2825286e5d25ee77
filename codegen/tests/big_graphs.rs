//! Very large materials compile and validate on the default test thread's stack (2 MiB): no
//! pass may recurse per node.

#[path = "common/big_graph.rs"]
mod big_graph;

use matgraph_codegen::Options;

fn assert_builds(text: &str, nodes: usize) {
    assert_eq!(big_graph::node_count(text), nodes);
    let (built, diags) = matgraph_codegen::build(text, &Options::default());
    assert!(!diags.has_errors(), "{:?}", diags.0.first());
    let (_, shader) = built.expect("a shader");
    // One `let` per node at least: nothing was folded or shared away.
    assert!(shader.wgsl.matches("let ").count() >= nodes - 1);
    matgraph_codegen::validate(&shader.wgsl, false).expect("valid WGSL");
}

#[test]
fn serial_chain_of_100k_nodes() {
    assert_builds(&big_graph::chain(100_000), 100_000);
}

#[test]
fn balanced_tree_of_100k_nodes() {
    assert_builds(&big_graph::tree(100_000), 100_000);
}
