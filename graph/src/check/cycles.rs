//! Pass 3: cycles. Every strongly connected component with more than one node, or a node that
//! reads itself, is named in full; its nodes are not lowered.

use super::Context;
use crate::diag::{Diagnostic, codes};

pub(super) fn report(cx: &mut Context) {
    cx.on_cycle = vec![false; cx.nodes.len()];
    let graph = &cx.graph;
    for scc in petgraph::algo::kosaraju_scc(graph) {
        let self_loop = scc.len() == 1 && graph.contains_edge(scc[0], scc[0]);
        if scc.len() < 2 && !self_loop {
            continue;
        }
        let mut members: Vec<usize> = scc.iter().map(|ix| graph[*ix]).collect();
        members.sort_unstable();
        let names: Vec<String> = members
            .iter()
            .map(|&m| format!("`{}`", cx.nodes[m].decl.id))
            .collect();
        let first = cx.nodes[members[0]].decl;
        cx.diags.push(
            Diagnostic::error(
                codes::CYCLE,
                format!("the graph has a cycle through {}", names.join(", ")),
            )
            .at(first.pointer())
            .node(&first.id)
            .note("a material is a DAG: break the cycle by removing one of these connections"),
        );
        for m in members {
            cx.on_cycle[m] = true;
        }
    }
}
