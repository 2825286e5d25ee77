//! Pass 2: every source string resolved once: to an edge between nodes (with its output port
//! and swizzle), a property read, or a literal. Lowering reads the result, never the string.
//!
//! Every source is checked here, dead nodes' included; what depends on values (a port's value,
//! a swizzle's fit) is checked when the node is lowered.

use super::Context;
use crate::catalog::NodeDef;
use crate::diag::{Code, Diagnostic, codes};
use crate::format::SourceDecl;
use crate::ident::closest;
use crate::source::parse_ref;
use petgraph::graph::{DiGraph, NodeIndex};

/// What a port is connected to.
pub(super) enum Source<'d> {
    /// Nothing: the port's default applies.
    Open,
    /// Literal components; they take the port's precision.
    Literal(Vec<f64>),
    Bool(bool),
    Property {
        index: usize,
        swizzle: Option<&'d str>,
        /// The source as written, for messages.
        text: &'d str,
    },
    /// An output of another node: an edge of the graph.
    Node {
        node: usize,
        /// Its output port, or why the source names none (reported when the node is lowered,
        /// if it is live and its source lowered).
        port: Result<usize, (Code, String)>,
        swizzle: Option<&'d str>,
        text: &'d str,
    },
    /// Reported here, or names what the document could not read (reported there).
    Broken,
}

pub(super) fn resolve(cx: &mut Context) {
    let n = cx.nodes.len();
    cx.graph = DiGraph::with_capacity(n, n);
    for i in 0..n {
        cx.graph.add_node(i);
    }
    for i in 0..n {
        let (decl, def) = (cx.nodes[i].decl, cx.nodes[i].def);
        let mut inputs: Vec<Source> = def.inputs.iter().map(|_| Source::Open).collect();
        for (port, src) in &decl.inputs {
            // A port the op lacks was reported by `nodes`.
            let Some(slot) = def.inputs.iter().position(|p| p.name == port) else {
                continue;
            };
            inputs[slot] = match src {
                SourceDecl::Number(x) => Source::Literal(vec![*x]),
                SourceDecl::Array(v) => Source::Literal(v.clone()),
                SourceDecl::Bool(b) => Source::Bool(*b),
                SourceDecl::Ref(s) => reference(cx, i, port, s),
            };
        }
        cx.nodes[i].inputs = inputs;
    }
}

/// A source string at node `i`'s `port`.
fn reference<'d>(cx: &mut Context<'d>, i: usize, port: &str, s: &'d str) -> Source<'d> {
    let decl = cx.nodes[i].decl;
    // Pointers are built only for diagnostics: most inputs never need one.
    let err = |code, msg: String| {
        Diagnostic::error(code, msg)
            .at(decl.input_pointer(port))
            .node(&decl.id)
            .port(port)
    };
    resolve_ref(cx, Some(i), s, err)
}

/// A subgraph's outputs (`"subgraph": {"outputs": ...}`), resolved like inputs; the nodes they
/// name are the subgraph's roots.
pub(super) fn subgraph_outputs(cx: &mut Context) {
    let Some(sub) = &cx.doc.subgraph else {
        return;
    };
    let mut outputs = Vec::with_capacity(sub.outputs.len());
    for (name, s) in &sub.outputs {
        let err = |code, msg: String| {
            Diagnostic::error(code, msg).at(crate::format::SubgraphDecl::output_pointer(name))
        };
        outputs.push(resolve_ref(cx, None, s, err));
    }
    cx.subgraph_outputs = outputs;
}

/// The values of a subgraph's outputs, once its nodes are lowered (`None`: failed, reported).
pub(super) fn subgraph_values(cx: &mut Context) {
    let Some(sub) = &cx.doc.subgraph else {
        return;
    };
    let mut values = Vec::with_capacity(sub.outputs.len());
    let sources = std::mem::take(&mut cx.subgraph_outputs);
    for ((name, _), src) in sub.outputs.iter().zip(&sources) {
        let err = |code, msg: String| {
            Diagnostic::error(code, msg).at(crate::format::SubgraphDecl::output_pointer(name))
        };
        let (value, swizzle, text) = match src {
            Source::Property {
                index,
                swizzle,
                text,
            } => (Some(cx.property(*index)), *swizzle, *text),
            Source::Node {
                node,
                port,
                swizzle,
                text,
            } => {
                let value = match port {
                    Ok(p) => cx.values[*node].as_ref().and_then(|outs| outs[*p]),
                    Err((code, msg)) => {
                        cx.diags.push(err(*code, msg.clone()));
                        None
                    }
                };
                (value, *swizzle, *text)
            }
            _ => (None, None, ""),
        };
        let value = match (value, swizzle) {
            (Some(v), Some(mask)) => match crate::source::parse_swizzle(mask, cx.b.ty(v)) {
                Ok(idx) => Some(cx.b.swizzle(v, &idx)),
                Err(e) => {
                    cx.diags.push(err(
                        codes::BAD_SWIZZLE,
                        format!("bad swizzle in `{text}`: {e}"),
                    ));
                    None
                }
            },
            (v, _) => v,
        };
        values.push(value);
    }
    cx.subgraph_outputs = sources;
    cx.subgraph_values = values;
}

/// A source string `s` read by node `user` (`None`: a subgraph output); `err` places an error.
fn resolve_ref<'d>(
    cx: &mut Context<'d>,
    user: Option<usize>,
    s: &'d str,
    err: impl Fn(Code, String) -> Diagnostic,
) -> Source<'d> {
    let doc = cx.doc;
    let r = match parse_ref(s) {
        Ok(r) => r,
        Err(e) => {
            cx.diags
                .push(err(codes::UNKNOWN_NODE, format!("bad source `{s}`: {e}")));
            return Source::Broken;
        }
    };
    if r.property {
        if doc.unreadable.properties.contains(r.name) {
            return Source::Broken;
        }
        if let Some(&index) = cx.props.get(r.name) {
            let swizzle = r.rest.first().copied();
            return Source::Property {
                index,
                swizzle,
                text: s,
            };
        }
        let names: Vec<&str> = doc.properties.iter().map(|p| p.name.as_str()).collect();
        let mut d = err(
            codes::UNKNOWN_PROPERTY,
            format!("no property `{}` is declared", r.name),
        );
        if let Some(best) = closest(r.name, &names) {
            d = d.note(format!("did you mean `@{best}`?"));
        }
        cx.diags.push(d);
        return Source::Broken;
    }
    if let Some(&j) = cx.index.get(r.name) {
        if let Some(i) = user {
            cx.graph.add_edge(NodeIndex::new(j), NodeIndex::new(i), ());
        }
        let (port, swizzle) = output_port(cx.nodes[j].def, r.name, &r.rest);
        return Source::Node {
            node: j,
            port,
            swizzle,
            text: s,
        };
    }
    // Declared but unreadable (or of an unknown op): reported there.
    let declared =
        doc.nodes.iter().any(|d| d.id == r.name) || doc.unreadable.nodes.contains(r.name);
    if !declared {
        let names: Vec<&str> = cx.nodes.iter().map(|n| n.decl.id.as_str()).collect();
        let mut d = err(
            codes::UNKNOWN_NODE,
            format!(
                "no node `{}` in this {}",
                r.name,
                if doc.subgraph.is_some() {
                    "subgraph"
                } else {
                    "material"
                }
            ),
        );
        if let Some(best) = closest(r.name, &names) {
            d = d.note(format!("did you mean `{best}`?"));
        }
        cx.diags.push(d);
    }
    Source::Broken
}

/// The output port and swizzle that the parts after a node's name (`rest`) select: one word is
/// a port when the node has an output of that name, else a swizzle of its first output.
#[allow(clippy::type_complexity)]
fn output_port<'d>(
    def: &NodeDef,
    name: &str,
    rest: &[&'d str],
) -> (Result<usize, (Code, String)>, Option<&'d str>) {
    if def.outputs.is_empty() {
        let why = format!("`{name}` is a `{}` node, which has no outputs", def.op);
        return (Err((codes::UNKNOWN_NODE, why)), None);
    }
    let position = |word: &str| def.outputs.iter().position(|o| o.name == word);
    match rest {
        [] => (Ok(0), None),
        [word] => match position(word) {
            Some(p) => (Ok(p), None),
            None => (Ok(0), Some(*word)),
        },
        [port, swizzle, ..] => match position(port) {
            Some(p) => (Ok(p), Some(*swizzle)),
            None => {
                let names: Vec<&str> = def.outputs.iter().map(|o| o.name).collect();
                let why = format!(
                    "`{name}` has no output `{port}`; its outputs are: {}",
                    names.join(", ")
                );
                (Err((codes::UNKNOWN_NODE, why)), None)
            }
        },
    }
}
