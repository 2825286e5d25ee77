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
    // One local per node at least (a `let`, or in a stage split into parts a private
    // variable): nothing was folded or shared away.
    let locals = shader.wgsl.matches("let ").count() + shader.wgsl.matches("var<private> ").count();
    assert!(locals >= nodes - 1, "{locals} locals");
    // A stage this long is split into parts of at most SPLIT_LOCALS locals each.
    let parts = shader.wgsl.matches("\nfn fs_part_").count();
    assert!(
        parts >= nodes / matgraph_codegen::wgsl::SPLIT_LOCALS,
        "{parts} parts"
    );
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

/// The same tree of products time * k: every term shares the factor `time`, so the factoring
/// pass (`ir::factor`) makes the 50,000-term sum one product of time and a folded constant, in
/// linear time and without recursion per term.
#[test]
fn a_tree_of_100k_products_factors_to_one_product() {
    let text = big_graph::tree_of(100_000, "multiply");
    let (built, diags) = matgraph_codegen::build(&text, &Options::default());
    assert!(!diags.has_errors(), "{:?}", diags.0.first());
    let (_, shader) = built.expect("a shader");
    let locals = shader.wgsl.matches("let ").count();
    assert!(locals < 10, "{locals} locals:\n{}", shader.wgsl);
    matgraph_codegen::validate(&shader.wgsl, false).expect("valid WGSL");
}

/// Auto precision's analysis and retyping are linear passes too: a 100k-node chain builds in
/// auto precision with f16 on the test thread's stack.
#[test]
fn auto_precision_builds_a_chain_of_100k_nodes() {
    let text = big_graph::chain(100_000);
    let options = Options {
        shader_f16: true,
        precision: matgraph_codegen::Precision::Auto,
        ..Default::default()
    };
    let (built, diags) = matgraph_codegen::build(&text, &options);
    assert!(!diags.has_errors(), "{:?}", diags.0.first());
    let (_, shader) = built.expect("a shader");
    let choice = &shader.auto_precision.as_ref().expect("auto").choice;
    assert!(choice.bound <= choice.tolerance);
}
