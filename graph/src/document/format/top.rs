//! The document object: its version, name, properties, nodes and tests.

use super::node::parse_node;
use super::property::parse_property;
use super::tests_section::parse_tests;
use super::walker::Walker;
use super::{Document, NodeDecl, PRECISIONS, PropertyDecl, SubgraphDecl, Unreadable};
use crate::diag::{Diagnostics, codes};
use crate::limits;
use serde_json::Value;
use std::sync::Arc;

// `$schema`: lets an editor find the JSON Schema (`matgraph schema`); the compiler ignores it.
const TOP_FIELDS: &[&str] = &[
    "matgraph",
    "name",
    "properties",
    "nodes",
    "tests",
    "editor",
    "subgraph",
    "$schema",
    "precision",
    "tolerance",
];

pub(super) fn parse_value(value: &Value, diags: &mut Diagnostics) -> Option<Document> {
    let mut w = Walker { diags };
    let top = w.object(value, "", "a material document")?;
    w.unknown_fields(top, "", TOP_FIELDS, "the document");
    version(&mut w, top.get("matgraph"));
    let name = top
        .get("name")
        .and_then(|v| w.string(v, "/name", "`name`"))
        .map(str::to_owned);
    let mut unreadable = Unreadable::default();
    let properties = properties(&mut w, top.get("properties"), &mut unreadable);
    let nodes = nodes(&mut w, top.get("nodes"), &mut unreadable)?;
    Some(Document {
        name,
        properties,
        nodes,
        tests: top
            .get("tests")
            .map(|v| parse_tests(&mut w, v))
            .unwrap_or_default(),
        editor: top.get("editor").cloned(),
        subgraph: top.get("subgraph").and_then(|v| subgraph(&mut w, v)),
        precision: top.get("precision").and_then(|v| precision(&mut w, v)),
        tolerance: top.get("tolerance").and_then(|v| tolerance(&mut w, v)),
        unreadable,
        spans: Arc::default(),
    })
}

/// `"precision"`: one of [`PRECISIONS`].
fn precision(w: &mut Walker, v: &Value) -> Option<String> {
    let s = w.string(v, "/precision", "`precision`")?;
    if PRECISIONS.contains(&s) {
        return Some(s.to_owned());
    }
    let mut d = crate::diag::Diagnostic::error(
        codes::BAD_SETTING,
        format!(
            "unknown precision `{s}`: expected one of {}",
            PRECISIONS.join(", ")
        ),
    )
    .at("/precision");
    if let Some(near) = crate::ident::closest(s, PRECISIONS) {
        d = d.note(format!("did you mean `{near}`?"));
    }
    w.diags.push(d);
    None
}

/// `"tolerance"`: a positive number, at most 1 (colours are in [0, 1]).
fn tolerance(w: &mut Walker, v: &Value) -> Option<f64> {
    let x = w.number(v, "/tolerance", "`tolerance`")?;
    if x > 0.0 && x <= 1.0 {
        return Some(x);
    }
    w.error(
        codes::BAD_SETTING,
        "/tolerance",
        format!("`tolerance` {x} must be in (0, 1]: the error auto precision may add to an output"),
    );
    None
}

fn version(w: &mut Walker, v: Option<&Value>) {
    match v {
        None => w.error(
            codes::MISSING_FIELD,
            "",
            "missing field `matgraph`: the format version, 1",
        ),
        Some(v) if v.as_u64() == Some(1) || v.as_f64() == Some(1.0) => {}
        Some(Value::String(s)) => w.error(
            codes::VERSION,
            "/matgraph",
            format!(
                "the format version is the integer 1, not the string {s:?}: write `\"matgraph\": 1`"
            ),
        ),
        Some(v) => w.error(
            codes::VERSION,
            "/matgraph",
            format!("unsupported format version {v}: this matgraph reads version 1"),
        ),
    }
}

fn properties(w: &mut Walker, v: Option<&Value>, unreadable: &mut Unreadable) -> Vec<PropertyDecl> {
    let mut properties = Vec::new();
    if let Some(v) = v
        && let Some(m) = w.object(v, "/properties", "`properties`")
    {
        for (pname, decl) in m {
            match parse_property(w, pname, decl) {
                Some(p) => properties.push(p),
                None => {
                    unreadable.properties.insert(pname.clone());
                }
            }
        }
    }
    properties
}

/// The nodes; None (no document) beyond the node limit.
fn nodes(w: &mut Walker, v: Option<&Value>, unreadable: &mut Unreadable) -> Option<Vec<NodeDecl>> {
    let mut nodes = Vec::new();
    let Some(v) = v else {
        w.error(codes::MISSING_FIELD, "", "missing field `nodes`");
        unreadable.all_nodes = true;
        return Some(nodes);
    };
    let object = w.object(v, "/nodes", "`nodes`");
    unreadable.all_nodes = object.is_none();
    let Some(m) = object else {
        return Some(nodes);
    };
    if m.len() > limits::NODES {
        w.error(
            codes::LIMIT,
            "/nodes",
            format!("{} nodes; the limit is {}", m.len(), limits::NODES),
        );
        return None;
    }
    for (id, decl) in m {
        match parse_node(w, id, decl, &mut unreadable.settings) {
            Some(n) => nodes.push(n),
            None => {
                unreadable.nodes.insert(id.clone());
            }
        }
    }
    Some(nodes)
}

/// `"subgraph": { "outputs": { "name": "source", ... } }`: each output an identifier naming a
/// source string of the subgraph.
fn subgraph(w: &mut Walker, v: &Value) -> Option<SubgraphDecl> {
    let top = w.object(v, "/subgraph", "`subgraph`")?;
    w.unknown_fields(top, "/subgraph", &["outputs"], "`subgraph`");
    let Some(outputs) = top.get("outputs") else {
        w.error(
            codes::MISSING_FIELD,
            "/subgraph",
            "missing field `outputs`: the subgraph's output ports, each naming a source",
        );
        return None;
    };
    let m = w.object(outputs, "/subgraph/outputs", "`subgraph.outputs`")?;
    let mut decl = SubgraphDecl::default();
    for (name, source) in m {
        let pointer = SubgraphDecl::output_pointer(name);
        if !crate::ident::is_identifier(name) {
            w.error(
                codes::BAD_IDENTIFIER,
                &pointer,
                format!("subgraph output `{name}` is not an identifier ([A-Za-z_][A-Za-z0-9_]*, at most 64 characters)"),
            );
            continue;
        }
        if let Some(s) = w.string(source, &pointer, &format!("output `{name}`")) {
            decl.outputs.push((name.clone(), s.to_owned()));
        }
    }
    if decl.outputs.is_empty() && m.is_empty() {
        w.error(
            codes::MISSING_FIELD,
            "/subgraph/outputs",
            "a subgraph needs at least one output",
        );
    }
    Some(decl)
}
