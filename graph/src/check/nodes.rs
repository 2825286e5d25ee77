//! Pass 1: each node read against the catalog: its op, its fields (settings), its ports.

use super::{Context, Node, settings};
use crate::catalog::custom::{self, is_custom};
use crate::catalog::subgraph::is_subgraph;
use crate::catalog::{self, NodeDef};
use crate::diag::{Diagnostic, codes};
use crate::format::{NODE_FIELDS, NodeDecl, UnreadableSetting};
use crate::ident::{closest, unknown_field};
use crate::json::escape_token;
use std::collections::HashMap;

pub(super) fn read(cx: &mut Context) {
    let before = cx.diags.0.len();
    let doc = cx.doc;
    // Fields whose value the document could not keep, by node (almost always none).
    let mut unreadable: HashMap<&str, Vec<&UnreadableSetting>> = HashMap::new();
    for u in &doc.unreadable.settings {
        unreadable.entry(u.node.as_str()).or_default().push(u);
    }
    for decl in &doc.nodes {
        let Some(def) = op(decl, &mut cx.diags.0) else {
            continue;
        };
        let odd = unreadable
            .get(decl.id.as_str())
            .map_or(&[][..], Vec::as_slice);
        fields(decl, def, odd, &mut cx.diags.0);
        let settings = settings::read(decl, def, odd, &mut cx.diags.0);
        // A subgraph node's ports are its file's; a custom function's, its own declaration's.
        let (def, subgraph) = if is_subgraph(def) {
            match super::subgraph::load(cx, decl) {
                Some(sg) => (sg.def, Some(sg)),
                None => continue,
            }
        } else if is_custom(def) {
            match custom::with_declared_ports(decl) {
                Ok(def) => (def, None),
                Err(errors) => {
                    cx.diags.0.extend(errors);
                    continue;
                }
            }
        } else {
            (def, None)
        };
        ports(decl, def, subgraph.as_deref(), &mut cx.diags.0);
        cx.nodes.push(Node {
            decl,
            def,
            settings,
            inputs: Vec::new(),
            subgraph,
        });
    }
    cx.unread = cx.diags.0[before..].iter().any(Diagnostic::is_error);
    cx.index = cx
        .nodes
        .iter()
        .enumerate()
        .map(|(i, n)| (n.decl.id.as_str(), i))
        .collect();
}

/// The node's definition, or the error of an unknown op.
fn op(decl: &NodeDecl, diags: &mut Vec<Diagnostic>) -> Option<&'static NodeDef> {
    if let Some(def) = catalog::lookup(&decl.op) {
        return Some(def);
    }
    let names: Vec<&str> = catalog::all().iter().map(|d| d.op).collect();
    let mut d = Diagnostic::error(codes::UNKNOWN_OP, format!("unknown op `{}`", decl.op))
        .at(format!("{}/op", decl.pointer()))
        .node(&decl.id);
    if let Some(best) = closest(&decl.op, &names) {
        d = d.note(format!("did you mean `{best}`?"));
    }
    diags.push(d);
    None
}

/// Fields that are none of the op's settings; one that names an input says where it goes.
fn fields(
    decl: &NodeDecl,
    def: &NodeDef,
    unreadable: &[&UnreadableSetting],
    diags: &mut Vec<Diagnostic>,
) {
    let mut allowed: Vec<&str> = NODE_FIELDS.to_vec();
    allowed.extend(def.settings.iter().map(|s| s.name));
    let inputs: Vec<&str> = def.inputs.iter().map(|p| p.name).collect();
    let what = format!("a `{}` node", def.op);
    let keys = decl.settings.iter().map(|(k, _)| k);
    for key in keys.chain(unreadable.iter().map(|u| &u.name)) {
        if allowed.contains(&key.as_str()) {
            continue;
        }
        let pointer = format!("{}/{}", decl.pointer(), escape_token(key));
        let mut d = unknown_field(&pointer, key, &allowed, &what).node(&decl.id);
        if let Some(port) = closest(key, &inputs) {
            d.notes.insert(
                0,
                format!(
                    "`{port}` is an input of `{}`: connect it under \"in\": {{ \"{port}\": ... }}",
                    def.op
                ),
            );
        }
        diags.push(d);
    }
}

/// Connections to ports the op (or the subgraph) does not have.
fn ports(
    decl: &NodeDecl,
    def: &NodeDef,
    subgraph: Option<&super::subgraph::Subgraph>,
    diags: &mut Vec<Diagnostic>,
) {
    let names: Vec<&str> = def.inputs.iter().map(|p| p.name).collect();
    let what = match subgraph {
        Some(sg) => format!("subgraph `{}`", sg.file.name),
        None => format!("`{}`", def.op),
    };
    for (port, _) in decl.inputs.iter().filter(|(p, _)| def.input(p).is_none()) {
        let mut d = Diagnostic::error(
            codes::UNKNOWN_INPUT,
            format!("{what} has no input `{port}`"),
        )
        .at(decl.input_pointer(port))
        .at_key()
        .node(&decl.id)
        .port(port);
        if let Some(best) = closest(port, &names) {
            d = d.note(format!("did you mean `{best}`?"));
        }
        if names.is_empty() {
            d = d.note(format!("{what} takes no inputs"));
        } else {
            d = d.note(format!("its inputs are: {}", names.join(", ")));
        }
        diags.push(d);
    }
}
