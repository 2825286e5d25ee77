//! What the canvas shows of one document node: built from the document, the catalog and the
//! last check, never edited in place (an edit is a command; the view is then built again).

use matgraph_graph::catalog::{NodeDef, OutputType, PortDefault, PortType};
use matgraph_graph::edit::{Doc, InPort, Input};
use matgraph_graph::{Diagnostics, Material, Severity, Type};
use serde_json::Value;

/// Where a connected input's value comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum Remote {
    /// A node's output port (index into that node's outputs), with a swizzle if one is written.
    Node {
        node: String,
        port: usize,
        swizzle: Option<String>,
    },
    /// A material property (`@name`, with its swizzle).
    Property {
        name: String,
        swizzle: Option<String>,
    },
}

/// One input row.
#[derive(Clone, Debug)]
pub struct InputView {
    pub name: String,
    /// The port's declared type (`None`: generic or unknown).
    pub ty: Option<Type>,
    /// The type of the value arriving (the remote's output type, when known).
    pub arriving: Option<Type>,
    /// What is written at the port.
    pub input: Option<Input>,
    pub remote: Option<Remote>,
    pub default: Option<PortDefault>,
    /// Problems the check reported at this port.
    pub problems: Vec<(Severity, String)>,
}

/// One output row.
#[derive(Clone, Debug)]
pub struct OutputView {
    pub name: String,
    pub ty: Option<Type>,
}

/// A document node as the canvas shows it.
#[derive(Clone, Debug)]
pub struct NodeView {
    pub id: String,
    /// The op as written (`?` when it has none).
    pub op: String,
    /// `None`: a placeholder (unknown op), kept verbatim; `placeholder` says why.
    pub def: Option<&'static NodeDef>,
    pub placeholder: Option<String>,
    pub inputs: Vec<InputView>,
    pub outputs: Vec<OutputView>,
    /// Settings as written.
    pub settings: Vec<(String, Value)>,
    /// Problems the check reported on the node (not at one of its ports).
    pub problems: Vec<(Severity, String)>,
    /// Canvas position from the node's `"editor"` field.
    pub pos: Option<(f32, f32)>,
}

impl NodeView {
    pub fn errors(&self) -> usize {
        self.all_problems()
            .filter(|(s, _)| *s == Severity::Error)
            .count()
    }

    pub fn warnings(&self) -> usize {
        self.all_problems()
            .filter(|(s, _)| *s == Severity::Warning)
            .count()
    }

    pub fn all_problems(&self) -> impl Iterator<Item = &(Severity, String)> {
        self.problems
            .iter()
            .chain(self.inputs.iter().flat_map(|i| i.problems.iter()))
    }

    pub fn setting(&self, name: &str) -> Option<&Value> {
        self.settings
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v)
    }
}

/// Builds the view of every node, in document order.
pub fn build(doc: &Doc, material: Option<&Material>, diags: &Diagnostics) -> Vec<NodeView> {
    doc.nodes()
        .map(|n| node_view(doc, n.id, material, diags))
        .collect()
}

/// The type of `node`'s output `port` from the check, else from the catalog.
fn output_type(doc: &Doc, material: Option<&Material>, node: &str, port: usize) -> Option<Type> {
    let def = doc.node(node)?.def()?;
    let out = def.outputs.get(port)?;
    material
        .and_then(|m| m.output_type(node, Some(out.name)))
        .or(match out.ty {
            OutputType::Concrete(t) => Some(t),
            _ => None,
        })
}

fn node_view(doc: &Doc, id: &str, material: Option<&Material>, diags: &Diagnostics) -> NodeView {
    let Some(node) = doc.node(id) else {
        unreachable!("build passes ids of the document's nodes")
    };
    let def = node.def();
    let mut names: Vec<(String, Option<&'static matgraph_graph::catalog::InputDef>)> = def
        .map(|d| {
            d.inputs
                .iter()
                .map(|i| (i.name.to_owned(), Some(i)))
                .collect()
        })
        .unwrap_or_default();
    // Inputs written in the document that the catalog does not list (a placeholder's, or a
    // typo the check reports) still show, so that their wires are visible and removable.
    for (name, _) in node.inputs() {
        if !names.iter().any(|(n, _)| n == name) {
            names.push((name.to_owned(), None));
        }
    }
    let inputs = names
        .into_iter()
        .map(|(name, idef)| {
            let input = doc.input(&InPort::new(id, name.clone()));
            let remote = match &input {
                Some(Input::Wire(w)) => {
                    let port = match &w.port {
                        Some(p) => doc
                            .node(&w.node)
                            .and_then(|n| n.def())
                            .and_then(|d| d.outputs.iter().position(|o| o.name == p))
                            .unwrap_or(0),
                        None => 0,
                    };
                    Some(Remote::Node {
                        node: w.node.clone(),
                        port,
                        swizzle: w.swizzle.clone(),
                    })
                }
                Some(Input::Property { name, swizzle }) => Some(Remote::Property {
                    name: name.clone(),
                    swizzle: swizzle.clone(),
                }),
                _ => None,
            };
            let arriving = match &remote {
                Some(Remote::Node { node, port, .. }) => output_type(doc, material, node, *port),
                Some(Remote::Property { name, .. }) => material
                    .and_then(|m| m.properties().iter().find(|p| p.name == *name))
                    .map(|p| p.value_type()),
                None => None,
            };
            let ty = idef.and_then(|i| match i.ty {
                PortType::Concrete(t) => Some(t),
                _ => None,
            });
            let problems = diags
                .iter()
                .filter(|d| d.node.as_deref() == Some(id) && d.port.as_deref() == Some(&name))
                .map(|d| (d.severity, d.message.clone()))
                .collect();
            InputView {
                name,
                ty,
                arriving,
                input,
                remote,
                default: idef.map(|i| i.default),
                problems,
            }
        })
        .collect::<Vec<_>>();
    let outputs = match def {
        Some(d) => (0..d.outputs.len())
            .map(|i| OutputView {
                name: d.outputs[i].name.to_owned(),
                ty: output_type(doc, material, id, i),
            })
            .collect(),
        None => vec![OutputView {
            name: "out".to_owned(),
            ty: None,
        }],
    };
    let mut problems: Vec<(Severity, String)> = diags
        .iter()
        .filter(|d| {
            d.node.as_deref() == Some(id)
                && d.port
                    .as_ref()
                    .is_none_or(|p| !inputs.iter().any(|i| i.name == *p))
        })
        .map(|d| (d.severity, d.message.clone()))
        .collect();
    let placeholder = node.problem();
    if let Some(p) = &placeholder
        && !problems.iter().any(|(_, m)| m == p)
    {
        problems.insert(0, (Severity::Error, p.clone()));
    }
    let settings = node
        .fields()
        .map(|f| {
            f.iter()
                .filter(|(k, _)| !matches!(k.as_str(), "op" | "in" | "editor"))
                .map(|(k, v)| (k.clone(), v.clone()))
                .collect()
        })
        .unwrap_or_default();
    NodeView {
        id: id.to_owned(),
        op: node.op().unwrap_or("?").to_owned(),
        def,
        placeholder,
        inputs,
        outputs,
        settings,
        problems,
        pos: node.position().map(|[x, y]| (x as f32, y as f32)),
    }
}
