//! Pass 7: what the lowered IR must satisfy as a whole: the stage rule (what feeds
//! `vertex_output` runs per vertex and must not need the fragment stage's derivatives; a term
//! evaluated per vertex, `"evaluate": "vertex"`, reads no texture or derivative and fits the
//! varying locations), and which properties a live expression reads (only those reach the shader).

use super::Context;
use crate::diag::{Diagnostic, codes};
use crate::format::NodeDecl;
use crate::ir::{Handle, Op};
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
            let (n, id) = cx.decl_at(e.origin.node);
            let d = Diagnostic::error(
                codes::STAGE,
                format!(
                    "node `{id}` needs screen-space derivatives, which only the fragment stage has, but it feeds `vertex_output`"
                ),
            )
            .at(n.pointer())
            .node(&n.id);
            cx.diags.push(d);
        }
    }
}

/// The stage rule for `"evaluate": "vertex"` (spec section 9): a vertex-evaluated term is
/// computed at the triangle's vertices, so it may not read a texture sample (a normal map is one:
/// interpolating it per vertex would erase its detail, and a derivative-picked level has no
/// meaning there) or a derivative (the vertex stage has none). Each offending term is reported at
/// its node's `evaluate` setting, naming the upstream node that reads the texture or derivative.
/// Each term also takes a varying location: at most [`crate::ir::MAX_VERTEX_TERMS`].
pub(super) fn vertex_terms(cx: &mut Context) {
    let (module, roots) = (&cx.b.module, &cx.roots);
    let mut diags = Vec::new();
    let decl_at = |node: u32| cx.decl_at(node);
    let live = module.reachable(roots.handles());
    let terms = module.vertex_terms(&live);
    if terms.is_empty() {
        return;
    }
    // One forward pass: the first (earliest) texture sample or derivative each expression reads.
    let mut fragment_only: Vec<Option<Handle>> = vec![None; module.exprs.len()];
    for (i, e) in module.exprs.iter().enumerate() {
        fragment_only[i] = match e.op {
            Op::Sample { .. } => Some(Handle(i as u32)),
            Op::Unary(u, _) if u.needs_derivatives() => Some(Handle(i as u32)),
            ref op => {
                let mut first: Option<Handle> = None;
                op.for_each_arg(|a| {
                    if let Some(f) = fragment_only[a.index()] {
                        first = Some(first.map_or(f, |g| g.min(f)));
                    }
                });
                first
            }
        };
    }
    let mut reported = std::collections::HashSet::new();
    let evaluate_at = |n: &NodeDecl| format!("{}/evaluate", n.pointer());
    for &t in &terms {
        let e = module.expr(t);
        let Op::Interpolated { value, .. } = e.op else {
            continue;
        };
        let Some(f) = fragment_only[value.index()] else {
            continue;
        };
        if !reported.insert(e.origin.node) {
            continue;
        }
        let (n, id) = decl_at(e.origin.node);
        let (upstream, upstream_id) = decl_at(module.expr(f).origin.node);
        let what = match module.expr(f).op {
            Op::Sample { .. } => "reads a texture sample",
            _ => "needs screen-space derivatives",
        };
        let via = if upstream_id == id {
            "in the node itself".to_owned()
        } else {
            format!("from node `{upstream_id}` (`{}`)", upstream.op)
        };
        diags.push(
            Diagnostic::error(
                codes::VERTEX_TERM,
                format!(
                    "node `{id}` is evaluated per vertex, but its term {what} {via}, a per-pixel value"
                ),
            )
            .at(evaluate_at(n))
            .node(&n.id)
            .note("a texture, a normal map or a derivative varies inside a triangle: evaluate this node per fragment, or keep the textured input out of the per-vertex term"),
        );
    }
    // Only the terms the fragment stage reads take varyings (one nested in another term, or read
    // by `vertex_output` alone, is part of the vertex stage's work).
    let fragment_roots = roots.surface.iter().flat_map(|s| [s.color, s.alpha]);
    let terms = module.vertex_terms(&module.reachable_per_fragment(fragment_roots));
    if terms.len() > crate::ir::MAX_VERTEX_TERMS {
        let extra = module.expr(terms[crate::ir::MAX_VERTEX_TERMS]);
        let (n, extra_id) = decl_at(extra.origin.node);
        let mut ids: Vec<&str> = Vec::new();
        for t in &terms {
            let id = decl_at(module.expr(*t).origin.node).1;
            if !ids.contains(&id) {
                ids.push(id);
            }
        }
        let ids: Vec<String> = ids.iter().map(|id| format!("`{id}`")).collect();
        diags.push(
            Diagnostic::error(
                codes::VERTEX_TERM,
                format!(
                    "{} terms are evaluated per vertex, but there are varying locations for {}: node `{}` is one too many",
                    terms.len(),
                    crate::ir::MAX_VERTEX_TERMS,
                    extra_id
                ),
            )
            .at(evaluate_at(n))
            .node(&n.id)
            .note(format!("the nodes evaluated per vertex: {}", ids.join(", ")))
            .note("each term takes a varying location: 15 are guaranteed and the mesh data can take 9; evaluate some of these nodes per fragment"),
        );
    }
    cx.diags.0.extend(diags);
}

/// A property is used when a live expression reads it (a `@name` source, a `property` node, or
/// a texture sample); reads that lowering dropped (specular under unlit, say) do not count.
pub(super) fn used_properties(cx: &mut Context) {
    let module = &cx.b.module;
    // A subgraph checked on its own reads its properties for its outputs.
    let outputs = cx.subgraph_values.iter().flatten().copied();
    let live = module.reachable(cx.roots.handles().into_iter().chain(outputs));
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
