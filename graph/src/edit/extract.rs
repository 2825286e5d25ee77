//! "Convert selection to subgraph": the selected nodes become a subgraph document, and one
//! `subgraph` node that uses it takes their place (spec section 10). The wires that cross the
//! selection become its ports: each value read from outside (a property, another node's output)
//! is a property of the subgraph, typed as the material computes it, and each output read from
//! outside is a subgraph output. The material then compiles to the same code as before (the
//! subgraph is inlined and hash-consed), which `graph/tests/edit_subgraph.rs` checks.

use super::doc::{Doc, Input};
use super::history::Session;
use super::{Command, EditError, refuse};
use crate::Material;
use crate::source::parse_ref;
use serde_json::{Map, Value, json};

/// What a conversion writes and does: the subgraph's text, and the commands that replace the
/// selection by a node using it.
#[derive(Clone, Debug, PartialEq)]
pub struct Extraction {
    /// The subgraph document, in the canonical text of a saved file.
    pub subgraph: String,
    /// The node that uses it (its JSON: `op`, `graph`, `in`, its position).
    pub node: Value,
    /// The nodes outside the selection that read it, with their new JSON.
    pub rewired: Vec<(String, Value)>,
    /// The selection, removed.
    pub removed: Vec<String>,
    /// The id the node gets (the document's first free `subgraph` id).
    pub id: String,
    /// Its place in the document's order: the first selected node's, so that the material
    /// lowers in the same order as before (the same WGSL).
    pub index: usize,
}

/// Works out the conversion of `selection` of `doc` into the subgraph file `graph` (the path the
/// node will name, relative to the material), with the crossing values typed by `material`
/// (`doc`, compiled). Refused when the selection is empty, holds an output node, or leaves a
/// node outside it both reading from it and feeding it (one node in its place would make a
/// cycle).
pub fn extract(
    doc: &Doc,
    material: &Material,
    selection: &[String],
    graph: &str,
) -> Result<Extraction, EditError> {
    if selection.is_empty() {
        return refuse("select the nodes to convert first");
    }
    let inside = |id: &str| selection.iter().any(|s| s == id);
    for id in selection {
        let Some(n) = doc.node(id) else {
            return refuse(format!("no node `{id}`"));
        };
        if n.def()
            .is_some_and(|d| d.output != crate::catalog::OutputKind::None)
        {
            return refuse(format!(
                "`{id}` is an output node: a subgraph has none (leave it out of the selection)"
            ));
        }
    }
    // An outside node between two selected ones: the subgraph would read what it feeds.
    for out in doc.nodes().filter(|n| !inside(n.id)) {
        let reads_selection = out.sources().iter().any(|s| inside(s));
        // `reaches(a, b)`: `a` feeds `b`.
        let feeds_selection = selection.iter().any(|s| doc.reaches(out.id, s));
        if reads_selection && feeds_selection {
            return refuse(format!(
                "node `{}` reads the selection and feeds it: in one node's place the selection would read itself (a cycle); add `{}` to the selection or leave out what it feeds",
                out.id, out.id
            ));
        }
    }
    let mut properties = Map::new();
    // Source string as written outside -> the subgraph property it became.
    let mut ports: Vec<(String, String)> = Vec::new();
    let mut inner_nodes = Map::new();
    let origin = corner(doc, selection);
    for id in selection {
        let n = doc.node(id).expect("checked above");
        let mut json = n.json.clone();
        let ins: Vec<(String, Input)> = n
            .inputs()
            .into_iter()
            .map(|(p, i)| (p.to_owned(), i))
            .collect();
        for (port, input) in ins {
            let source = match &input {
                Input::Property { name, swizzle } => {
                    // A property keeps its name and declaration; a swizzle stays inside.
                    if !properties.contains_key(name) {
                        let Some(decl) = doc.property(name) else {
                            return refuse(format!("no property `{name}`"));
                        };
                        properties.insert(name.clone(), decl.clone());
                        ports.push((format!("@{name}"), name.clone()));
                    }
                    let mut s = format!("@{name}");
                    if let Some(sw) = swizzle {
                        s.push('.');
                        s.push_str(sw);
                    }
                    Some(s)
                }
                Input::Wire(w) if !inside(&w.node) => {
                    let text = n
                        .fields()
                        .and_then(|f| f.get("in"))
                        .and_then(|i| i.get(&port))
                        .and_then(Value::as_str)
                        .unwrap_or_default()
                        .to_owned();
                    let name = match ports.iter().find(|(s, _)| *s == text) {
                        Some((_, name)) => name.clone(),
                        None => {
                            let ty = value_type(material, &text)?;
                            let name = fresh(&properties, &crate::ident::to_identifier(&text));
                            properties.insert(name.clone(), json!({ "type": ty.to_string() }));
                            ports.push((text.clone(), name.clone()));
                            name
                        }
                    };
                    Some(format!("@{name}"))
                }
                _ => None,
            };
            if let Some(s) = source {
                json["in"][&port] = Value::String(s);
            }
        }
        // Positions relative to the selection's corner.
        if let Some([x, y]) = n.position() {
            json["editor"] = json!({ "x": (x - origin[0]).round(), "y": (y - origin[1]).round() });
        }
        inner_nodes.insert(id.clone(), json);
    }
    // The outputs: every value of a selected node that an outside node reads.
    let mut outputs = Map::new();
    let sg_id = doc.fresh_id("subgraph");
    let mut rewired = Vec::new();
    for out in doc.nodes().filter(|n| !inside(n.id)) {
        let mut json = out.json.clone();
        let mut changed = false;
        for (port, input) in out.inputs() {
            let Input::Wire(w) = input else { continue };
            if !inside(&w.node) {
                continue;
            }
            let written = json["in"][port].as_str().unwrap_or_default().to_owned();
            let (value, rest) = split_output(doc, &written)?;
            let name = output_name(&value);
            outputs.insert(name.clone(), Value::String(value));
            let mut s = format!("{sg_id}.{name}");
            if let Some(r) = rest {
                s.push('.');
                s.push_str(&r);
            }
            json["in"][port] = Value::String(s);
            changed = true;
        }
        if changed {
            rewired.push((out.id.to_owned(), json));
        }
    }
    if outputs.is_empty() {
        return refuse("nothing outside the selection reads it: a subgraph needs an output");
    }
    let name = doc
        .name()
        .map_or("Subgraph".to_owned(), |n| format!("{n}: subgraph"));
    let subgraph = json!({
        "matgraph": 1,
        "name": name,
        "properties": Value::Object(properties),
        "nodes": Value::Object(inner_nodes),
        "subgraph": { "outputs": Value::Object(outputs) },
    });
    let subgraph = Doc::open(&subgraph.to_string())
        .map_err(|e| EditError(format!("internal error writing the subgraph: {e}")))?
        .to_text();
    let mut ins = Map::new();
    for (written, name) in &ports {
        ins.insert(name.clone(), Value::String(written.clone()));
    }
    let node = json!({
        "op": "subgraph",
        "graph": graph,
        "in": Value::Object(ins),
        "editor": { "x": origin[0].round(), "y": origin[1].round() },
    });
    Ok(Extraction {
        subgraph,
        node,
        rewired,
        removed: selection.to_vec(),
        index: doc
            .nodes()
            .position(|n| inside(n.id))
            .unwrap_or(doc.node_count()),
        id: sg_id,
    })
}

/// Replaces the selection by the node of `e`, in one undo step. The subgraph file must exist by
/// then (the caller writes [`Extraction::subgraph`] first).
pub fn apply(session: &mut Session, e: &Extraction) -> Result<String, EditError> {
    session.seal();
    session.begin_group();
    let result = (|| {
        let id = e.id.clone();
        session.apply(Command::InsertNode {
            id: id.clone(),
            json: e.node.clone(),
            index: e.index,
        })?;
        for (other, json) in &e.rewired {
            session.apply(Command::ReplaceNode {
                id: other.clone(),
                json: json.clone(),
            })?;
        }
        session.apply(Command::RemoveNodes {
            ids: e.removed.clone(),
        })?;
        Ok(id)
    })();
    session.end_group();
    session.seal();
    if result.is_err() {
        session.undo();
    }
    result
}

/// The top-left corner of the selection's positions (0, 0 without any).
fn corner(doc: &Doc, selection: &[String]) -> [f64; 2] {
    let ps: Vec<[f64; 2]> = selection
        .iter()
        .filter_map(|id| doc.node(id)?.position())
        .collect();
    if ps.is_empty() {
        return [0.0, 0.0];
    }
    [
        ps.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min),
        ps.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min),
    ]
}

/// The type of the value a source string names (`tint`, `tex.rgb`, `split.x`), as the material
/// computes it.
fn value_type(m: &Material, source: &str) -> Result<crate::Type, EditError> {
    let r = parse_ref(source).map_err(|e| EditError(format!("bad source `{source}`: {e}")))?;
    let port_of = |word: &str| m.output(r.name, Some(word)).is_some();
    let (port, swizzle) = match r.rest.as_slice() {
        [] => (None, None),
        [w] if port_of(w) => (Some(*w), None),
        [w] => (None, Some(*w)),
        [p, s, ..] => (Some(*p), Some(*s)),
    };
    let Some(ty) = m.output_type(r.name, port) else {
        return refuse(format!(
            "the type of `{source}` is not known: the material must compile before a conversion"
        ));
    };
    let ty = match swizzle {
        None => ty,
        Some(mask) => {
            let idx = crate::source::parse_swizzle(mask, ty)
                .map_err(|e| EditError(format!("`{source}`: {e}")))?;
            crate::Type::vector(ty.elem().unwrap_or(crate::Elem::Float), idx.len() as u8)
        }
    };
    if !ty.is_numeric_vector() && !matches!(ty, crate::Type::Matrix { .. }) {
        return refuse(format!(
            "`{source}` is a {ty}: only numeric values cross into a subgraph"
        ));
    }
    Ok(ty)
}

/// A subgraph output source and what an outside reader adds to it: `tint` -> (`tint`, None),
/// `tex.rgb` -> (`tex.rgb`... the output) with the swizzle kept outside.
fn split_output(doc: &Doc, written: &str) -> Result<(String, Option<String>), EditError> {
    let r = parse_ref(written).map_err(|e| EditError(format!("bad source `{written}`: {e}")))?;
    let is_port = |w: &str| {
        doc.node(r.name)
            .and_then(|n| n.def())
            .is_some_and(|d| d.output_port(w).is_some())
    };
    Ok(match r.rest.as_slice() {
        [] => (r.name.to_owned(), None),
        [w] if is_port(w) => (format!("{}.{w}", r.name), None),
        [w] => (r.name.to_owned(), Some((*w).to_owned())),
        [p, s, ..] => (format!("{}.{p}", r.name), Some((*s).to_owned())),
    })
}

/// The output's name: the node (`tint`), or node and port (`split_x`).
fn output_name(value: &str) -> String {
    value.replace('.', "_")
}

fn fresh(taken: &Map<String, Value>, base: &str) -> String {
    if !taken.contains_key(base) {
        return base.to_owned();
    }
    (2..)
        .map(|k| format!("{base}_{k}"))
        .find(|n| !taken.contains_key(n))
        .expect("a free name")
}
