//! Large generated materials for the benchmark and the stack-depth tests.
//!
//! Every node computes something distinct from a non-constant input (`time`), so neither
//! constant folding nor common-subexpression sharing shrinks the graph: an N-node document
//! lowers to about N IR expressions and N WGSL `let`s.

use std::fmt::Write;

/// A serial chain of `n` nodes: `time`, then each node applies one of add(prev, 0.5),
/// multiply(prev, 0.999), sin(prev), lerp(prev, time, 0.25) to the previous one, in turn.
pub fn chain(n: usize) -> String {
    assert!(n >= 1);
    let mut s = String::with_capacity(n * 64);
    s.push_str("{\"matgraph\": 1, \"name\": \"chain\", \"nodes\": {\n");
    s.push_str("\"n0\": {\"op\": \"time\"}");
    for i in 1..n {
        let p = i - 1;
        let _ = match i % 4 {
            1 => write!(
                s,
                ",\n\"n{i}\": {{\"op\": \"add\", \"in\": {{\"a\": \"n{p}\", \"b\": 0.5}}}}"
            ),
            2 => write!(
                s,
                ",\n\"n{i}\": {{\"op\": \"multiply\", \"in\": {{\"a\": \"n{p}\", \"b\": 0.999}}}}"
            ),
            3 => write!(
                s,
                ",\n\"n{i}\": {{\"op\": \"sin\", \"in\": {{\"in\": \"n{p}\"}}}}"
            ),
            _ => write!(
                s,
                ",\n\"n{i}\": {{\"op\": \"lerp\", \"in\": {{\"a\": \"n{p}\", \"b\": \"n0\", \"t\": 0.25}}}}"
            ),
        };
    }
    let _ = write!(
        s,
        ",\n\"out\": {{\"op\": \"surface_output\", \"lighting\": \"unlit\", \"in\": {{\"albedo\": \"n{}\"}}}}\n}}}}\n",
        n - 1
    );
    s
}

/// A balanced binary tree of about `n` nodes: `time`, n/2 distinct leaves add(time, k), and
/// the add nodes that sum them pairwise, level by level.
pub fn tree(n: usize) -> String {
    tree_of(n, "add")
}

/// [`tree`] with leaves `leaf`(time, k): with `multiply` every leaf shares the factor `time`, and
/// the sum folds to one product (`ir::factor`).
pub fn tree_of(n: usize, leaf: &str) -> String {
    assert!(n >= 4);
    let leaves = n / 2;
    let mut s = String::with_capacity(n * 64);
    s.push_str("{\"matgraph\": 1, \"name\": \"tree\", \"nodes\": {\n");
    s.push_str("\"t\": {\"op\": \"time\"}");
    let mut level: Vec<String> = Vec::with_capacity(leaves);
    for i in 0..leaves {
        let k = 1.5 + i as f64 * 0.25;
        let _ = write!(
            s,
            ",\n\"l{i}\": {{\"op\": \"{leaf}\", \"in\": {{\"a\": \"t\", \"b\": {k}}}}}"
        );
        level.push(format!("l{i}"));
    }
    let mut next_id = 0;
    while level.len() > 1 {
        let mut up = Vec::with_capacity(level.len() / 2 + 1);
        for pair in level.chunks(2) {
            match pair {
                [a, b] => {
                    let id = format!("a{next_id}");
                    next_id += 1;
                    let _ = write!(
                        s,
                        ",\n\"{id}\": {{\"op\": \"add\", \"in\": {{\"a\": \"{a}\", \"b\": \"{b}\"}}}}"
                    );
                    up.push(id);
                }
                [a] => up.push(a.clone()),
                _ => unreachable!(),
            }
        }
        level = up;
    }
    let _ = write!(
        s,
        ",\n\"out\": {{\"op\": \"surface_output\", \"lighting\": \"unlit\", \"in\": {{\"albedo\": \"{}\"}}}}\n}}}}\n",
        level[0]
    );
    s
}

/// The number of nodes (outputs excluded) of a generated document.
#[allow(dead_code)]
pub fn node_count(text: &str) -> usize {
    text.matches("\"op\"").count() - 1
}
