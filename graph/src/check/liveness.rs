//! Passes 4 and 5: the output nodes (one of each kind at most), then what reaches them (a reverse
//! search, no recursion). Dead nodes warn and are not lowered.

use super::Context;
use crate::catalog::OutputKind;
use crate::diag::{Diagnostic, codes};
use petgraph::graph::NodeIndex;

pub(super) fn outputs(cx: &mut Context) {
    if super::subgraph::outputs(cx) {
        return;
    }
    for kind in [OutputKind::Surface, OutputKind::Vertex] {
        let of_kind: Vec<usize> = (0..cx.nodes.len())
            .filter(|&i| cx.nodes[i].def.output == kind)
            .collect();
        for &extra in of_kind.iter().skip(1) {
            let d = cx.nodes[extra].decl;
            cx.diags.push(
                Diagnostic::error(
                    codes::OUTPUTS,
                    format!(
                        "a second `{}` node (the first is `{}`)",
                        d.op, cx.nodes[of_kind[0]].decl.id
                    ),
                )
                .at(d.pointer())
                .node(&d.id),
            );
        }
        cx.outputs.extend(of_kind.first());
    }
    // A node that could not be read may have been the output.
    let unread = &cx.doc.unreadable;
    let outputs_unknown =
        unread.all_nodes || !unread.nodes.is_empty() || cx.nodes.len() < cx.doc.nodes.len();
    if cx.outputs.is_empty() && !outputs_unknown {
        cx.diags.push(
            Diagnostic::error(codes::OUTPUTS, "the material has no output node")
                .at("/nodes")
                .note("add a `surface_output` node (and optionally a `vertex_output`)"),
        );
    }
}

pub(super) fn mark(cx: &mut Context) {
    cx.live = vec![false; cx.nodes.len()];
    let mut stack: Vec<NodeIndex> = cx.outputs.iter().map(|&i| NodeIndex::new(i)).collect();
    while let Some(ix) = stack.pop() {
        if std::mem::replace(&mut cx.live[ix.index()], true) {
            continue;
        }
        stack.extend(
            cx.graph
                .neighbors_directed(ix, petgraph::Direction::Incoming),
        );
    }
    // With nodes unread, "dead" would be a guess.
    if cx.unread {
        return;
    }
    for (i, n) in cx.nodes.iter().enumerate() {
        if !cx.live[i] && n.def.output == OutputKind::None {
            cx.diags.push(
                Diagnostic::warning(
                    codes::DEAD_NODE,
                    format!(
                        "node `{}` does not reach an output; it generates no code",
                        n.decl.id
                    ),
                )
                .at(n.decl.pointer())
                .at_key()
                .node(&n.decl.id),
            );
        }
    }
}
