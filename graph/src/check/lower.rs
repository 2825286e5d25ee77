//! Pass 6: each live node lowered in topological order: its inputs looked up from what
//! `sources` resolved, its generic ports unified, every input converted to its port
//! ([`convert`](super::convert)), and its definition's `lower` called.

use super::convert::{self, Resolved};
use super::sources::Source;
use super::{Context, Node};
use crate::catalog::{InputDef, NodeCtx, NodeDef, PortDefault, PortType};
use crate::diag::{Diagnostic, codes};
use crate::format::{Document, NodeDecl};
use crate::ir::Handle;
use crate::lower::{Builder, Problem};
use crate::source::parse_swizzle;
use crate::types::{Elem, Type};

/// What lowering one node reads of the others.
struct View<'a, 'd> {
    doc: &'d Document,
    nodes: &'a [Node<'d>],
    /// Per node, its output values once lowered.
    values: &'a [Option<Vec<Option<Handle>>>],
    /// In a subgraph being inlined: the values its properties are bound to.
    bindings: Option<&'a [crate::catalog::Binding]>,
}

pub(super) fn all(cx: &mut Context) {
    let order: Vec<usize> = match petgraph::algo::toposort(&cx.graph, None) {
        Ok(o) => o.into_iter().map(|ix| cx.graph[ix]).collect(),
        Err(_) => Vec::new(), // cycles were reported
    };
    cx.begin_module_nodes();
    cx.values = vec![None; cx.nodes.len()];
    for i in order {
        if !cx.live[i] || cx.on_cycle[i] {
            continue;
        }
        cx.b.begin_node((cx.node_base + i) as u32);
        cx.values[i] = node(cx, i);
        problems(cx, cx.nodes[i].decl);
    }
}

/// The builder's problems while lowering `decl`: compiler bugs and non-finite constants.
fn problems(cx: &mut Context, decl: &NodeDecl) {
    for p in std::mem::take(&mut cx.b.problems) {
        let d = match p {
            Problem::Internal(e) => Diagnostic::error(
                codes::INTERNAL,
                format!("internal compiler error while lowering `{}`: {e}", decl.id),
            )
            .note("this is a matgraph bug; please report it with this material"),
            Problem::NotFinite(e) => Diagnostic::error(
                codes::NOT_FINITE,
                format!(
                    "node `{}` computes a constant that is not finite: {e}",
                    decl.id
                ),
            ),
        };
        cx.diags.push(d.at(decl.pointer()).node(&decl.id));
    }
}

/// Lowers node `i`: its output values, or None when it failed (reported).
fn node(cx: &mut Context, i: usize) -> Option<Vec<Option<Handle>>> {
    let node = &cx.nodes[i];
    let (decl, def) = (node.decl, node.def);
    let view = View {
        doc: cx.doc,
        nodes: &cx.nodes,
        values: &cx.values,
        bindings: cx.bindings.as_deref(),
    };
    let diags = &mut cx.diags.0;
    let mut failed = false;
    let mut resolved = Vec::with_capacity(def.inputs.len());
    // A subgraph's port given a plain property of its own type is bound to the property, read
    // where the subgraph first reads it (as its nodes written in place would read it).
    let lazy: Vec<Option<crate::catalog::Binding>> = if node.subgraph.is_some() {
        def.inputs
            .iter()
            .zip(&node.inputs)
            .map(|(port, src)| lazy_property(src, port, &view, &cx.b))
            .collect()
    } else {
        Vec::new()
    };
    for (k, (port, src)) in def.inputs.iter().zip(&node.inputs).enumerate() {
        if lazy.get(k).is_some_and(Option::is_some) {
            resolved.push(None);
            continue;
        }
        match input(src, port, decl, &view, &mut cx.b, diags) {
            Ok(r) => resolved.push(r),
            Err(()) => {
                failed = true;
                resolved.push(None);
            }
        }
    }
    let generic = generic(&mut resolved, def, decl, failed, &cx.b, diags).ok()?;
    let inputs = convert::inputs(&mut cx.b, decl, def, resolved, generic, diags);
    let inputs = if failed { None } else { inputs }?;
    if node.subgraph.is_some() {
        return super::subgraph::inline(cx, i, inputs, lazy);
    }
    let mut ctx = NodeCtx {
        def,
        decl,
        settings: &node.settings,
        b: &mut cx.b,
        inputs,
        generic,
        outputs: vec![None; def.outputs.len()],
        diags,
        properties: &cx.doc.properties,
        bindings: cx.bindings.as_deref(),
        roots: &mut cx.roots,
    };
    let ok = (def.lower)(&mut ctx).is_ok();
    ok.then_some(ctx.outputs)
}

/// The binding of a subgraph's `port` when its source is a plain property (`@name`, no
/// swizzle) of exactly the port's type: nothing to convert, so nothing to read yet.
fn lazy_property(
    src: &Source,
    port: &InputDef,
    view: &View,
    b: &Builder,
) -> Option<crate::catalog::Binding> {
    use crate::catalog::Binding;
    let Source::Property {
        index,
        swizzle: None,
        ..
    } = src
    else {
        return None;
    };
    let binding = match view.bindings {
        Some(bound) => bound[*index],
        None => Binding::Read(*index as u32, view.doc.properties[*index].value_type()),
    };
    let ty = match binding {
        Binding::Value(h) => b.ty(h),
        Binding::Read(_, ty) => ty,
    };
    (port.ty == PortType::Concrete(ty)).then_some(binding)
}

/// The value at `port` before conversion: `Ok(None)` for an open optional port, `Err` when it
/// failed (reported, here or before).
fn input(
    src: &Source,
    port: &InputDef,
    decl: &NodeDecl,
    view: &View,
    b: &mut Builder,
    diags: &mut Vec<Diagnostic>,
) -> Result<Option<Resolved>, ()> {
    let err = |code, msg: String| {
        Diagnostic::error(code, msg)
            .at(decl.input_pointer(port.name))
            .node(&decl.id)
            .port(port.name)
    };
    let (value, swizzle, text) = match src {
        Source::Literal(v) => return Ok(Some(Resolved::Literal(v.clone()))),
        Source::Bool(v) => return Ok(Some(Resolved::Bool(*v))),
        Source::Broken => return Err(()),
        Source::Open => return open(port, decl, b, diags),
        Source::Property {
            index,
            swizzle,
            text,
        } => (
            super::read_property(view.doc, view.bindings, b, *index),
            *swizzle,
            *text,
        ),
        Source::Node {
            node,
            port: output,
            swizzle,
            text,
        } => {
            // The source node failed (reported).
            let outs = view.values[*node].as_ref().ok_or(())?;
            let p = match output {
                Ok(p) => *p,
                Err((code, msg)) => {
                    diags.push(err(*code, msg.clone()));
                    return Err(());
                }
            };
            let Some(h) = outs[p] else {
                let (from, def) = (view.nodes[*node].decl, view.nodes[*node].def);
                diags.push(err(
                    codes::TYPE_MISMATCH,
                    format!(
                        "`{}` has no value at output `{}`",
                        from.id, def.outputs[p].name
                    ),
                ));
                return Err(());
            };
            (h, *swizzle, *text)
        }
    };
    let Some(mask) = swizzle else {
        return Ok(Some(Resolved::Value(value)));
    };
    match parse_swizzle(mask, b.ty(value)) {
        Ok(idx) => Ok(Some(Resolved::Value(b.swizzle(value, &idx)))),
        Err(e) => {
            diags.push(err(
                codes::BAD_SWIZZLE,
                format!("bad swizzle in `{text}`: {e}"),
            ));
            Err(())
        }
    }
}

/// An unconnected port: its default.
fn open(
    port: &InputDef,
    decl: &NodeDecl,
    b: &mut Builder,
    diags: &mut Vec<Diagnostic>,
) -> Result<Option<Resolved>, ()> {
    match port.default {
        PortDefault::Required => {
            diags.push(
                Diagnostic::error(
                    codes::MISSING_INPUT,
                    format!(
                        "input `{}` of `{}` node `{}` is not connected and has no default",
                        port.name, decl.op, decl.id
                    ),
                )
                .at(decl.pointer())
                .node(&decl.id)
                .port(port.name),
            );
            Err(())
        }
        PortDefault::Optional => Ok(None),
        PortDefault::Value(v) => Ok(Some(Resolved::Literal(v.to_vec()))),
        PortDefault::Input(input) => Ok(Some(Resolved::Value(b.input(input)))),
    }
}

/// The type the generic ports unify to: the narrowest connected vector width (`Generic3`: 3)
/// and the widest precision. `Ok(None)` when the node has no generic ports or an input failed
/// (its type is unknown: the generic ports are then left out, the concrete ones still
/// checked); `Err` after reporting a port that takes no numeric vector.
fn generic(
    resolved: &mut [Option<Resolved>],
    def: &NodeDef,
    decl: &NodeDecl,
    failed: bool,
    b: &Builder,
    diags: &mut Vec<Diagnostic>,
) -> Result<Option<Type>, ()> {
    let generic_ports: Vec<usize> = (0..def.inputs.len())
        .filter(|&i| matches!(def.inputs[i].ty, PortType::Generic | PortType::Generic3))
        .collect();
    if failed {
        for &i in &generic_ports {
            resolved[i] = None;
        }
    }
    if generic_ports.is_empty() || failed {
        return Ok(None);
    }
    let mut width: Option<u8> = None;
    let mut elem: Option<Elem> = None;
    for &i in &generic_ports {
        let name = def.inputs[i].name;
        let not = |what: String| {
            Diagnostic::error(codes::TYPE_MISMATCH, format!("input `{name}` takes {what}"))
                .at(decl.input_pointer(name))
                .node(&decl.id)
                .port(name)
        };
        let (w, e) = match &resolved[i] {
            Some(Resolved::Value(h)) => {
                let t = b.ty(*h);
                if !t.is_numeric_vector() {
                    diags.push(not(format!("a numeric scalar or vector, found {t}")));
                    return Err(());
                }
                (t.width().unwrap_or(1), t.elem())
            }
            Some(Resolved::Literal(v)) => (v.len() as u8, None),
            Some(Resolved::Bool(_)) => {
                diags.push(not("a number, not a boolean".to_owned()));
                return Err(());
            }
            None => continue,
        };
        if w > 1 {
            width = Some(width.map_or(w, |cur| cur.min(w)));
        }
        if let Some(e) = e {
            elem = Some(elem.map_or(e, |cur| cur.widest(e)));
        }
    }
    let mut elem = elem.unwrap_or(Elem::Float);
    if def.float_only && elem == Elem::Int {
        elem = Elem::Float;
    }
    let three = generic_ports
        .iter()
        .any(|&i| def.inputs[i].ty == PortType::Generic3);
    let width = if three { 3 } else { width.unwrap_or(1) };
    Ok(Some(Type::vector(elem, width)))
}
