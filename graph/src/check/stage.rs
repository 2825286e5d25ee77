//! Pass 7: what the lowered IR must satisfy as a whole: the stage rule (what feeds
//! `vertex_output` runs per vertex and must not need the fragment stage's derivatives), and
//! which properties a live expression reads (only those reach the shader).

use super::Context;
use crate::diag::{Diagnostic, codes};
use crate::ir::Op;
use std::collections::HashSet;

pub(super) fn vertex_rule(cx: &mut Context) {
    let roots = &cx.roots;
    let vertex_roots = roots.vertex_position.iter().chain(&roots.vertex_normal);
    let in_vertex = cx.b.module.reachable(vertex_roots.copied());
    let mut reported = HashSet::new();
    for (i, e) in cx.b.module.exprs.iter().enumerate() {
        if in_vertex[i]
            && let Op::Unary(u, _) = e.op
            && u.needs_derivatives()
            && reported.insert(e.origin.node)
        {
            let n = cx.nodes[e.origin.node as usize].decl;
            cx.diags.push(
                Diagnostic::error(
                    codes::STAGE,
                    format!(
                        "node `{}` needs screen-space derivatives, which only the fragment stage has, but it feeds `vertex_output`",
                        n.id
                    ),
                )
                .at(n.pointer())
                .node(&n.id),
            );
        }
    }
}

/// A property is used when a live expression reads it (a `@name` source, a `property` node, or
/// a texture sample); reads that lowering dropped (specular under unlit, say) do not count.
pub(super) fn used_properties(cx: &mut Context) {
    let module = &cx.b.module;
    let live = module.reachable(cx.roots.handles());
    for (i, e) in module.exprs.iter().enumerate() {
        match e.op {
            Op::Property(p) if live[i] => cx.used_properties[p as usize] = true,
            Op::Sample { texture, .. } if live[i] => cx.used_properties[texture as usize] = true,
            _ => {}
        }
    }
    // With errors, lowering stopped early: "unused" would be a guess, so say nothing.
    if cx.diags.has_errors() {
        return;
    }
    for (i, p) in cx.doc.properties.iter().enumerate() {
        if !cx.used_properties[i] {
            cx.diags.push(
                Diagnostic::warning(
                    codes::UNUSED_PROPERTY,
                    format!(
                        "property `{}` is not used; it is left out of the shader",
                        p.name
                    ),
                )
                .at(p.pointer())
                .at_key(),
            );
        }
    }
}
