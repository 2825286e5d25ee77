//! Copy and paste: a fragment is the JSON of some nodes, in the document's own format.
//!
//! Copy writes `{ "nodes": { ... } }` with the canonical writer, so the clipboard holds text a
//! person can paste into a text editor (or into a material file's `nodes`) and back. Paste
//! accepts that, a whole material document (its nodes), a bare `{ id: node, ... }` map, or bare
//! `"id": { ... },` entry lines as cut out of a file. Pasted nodes get fresh ids; wires between
//! pasted nodes follow the new ids; a wire from outside the fragment is kept when its source
//! exists in the document (pasting a copy of a node next to its original keeps its inputs), and
//! dropped otherwise, so a paste never adds a dangling reference.

use super::Doc;
use super::change::{Recorder, Slot};
use crate::source::parse_ref;
use indexmap::IndexMap;
use serde_json::Value;
use std::collections::HashMap;

/// Some nodes, by their ids in the document they were copied from.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Fragment {
    pub nodes: IndexMap<String, Value>,
}

impl Fragment {
    /// The nodes `ids` of `doc`, in document order (unknown ids are skipped).
    pub fn of(doc: &Doc, ids: &[String]) -> Fragment {
        let nodes = doc
            .nodes
            .iter()
            .filter(|(id, _)| ids.contains(id))
            .map(|(id, v)| (id.clone(), v.clone()))
            .collect();
        Fragment { nodes }
    }

    /// The clipboard text: `{ "nodes": { ... } }`, written like a material file's nodes.
    pub fn to_text(&self) -> String {
        let mut top = IndexMap::new();
        top.insert("nodes".to_owned(), Value::Null);
        let doc = Doc {
            top,
            properties: IndexMap::new(),
            nodes: self.nodes.clone(),
            warnings: Vec::new(),
            folder: None,
        };
        doc.to_text()
    }
}

impl Doc {
    /// The clipboard text of the nodes `ids` (Copy, Cut).
    pub fn copy_fragment(&self, ids: &[String]) -> String {
        Fragment::of(self, ids).to_text()
    }
}

/// Reads clipboard text as nodes; the error says why (with line:col when it is not JSON).
pub fn parse_fragment(text: &str) -> Result<Fragment, String> {
    let value: Value = match serde_json::from_str(text) {
        Ok(v) => v,
        Err(e) => {
            // Entry lines cut out of a file's `nodes`: `"a": { ... },` without braces around.
            let body = text.trim().trim_end_matches(',');
            match serde_json::from_str(&format!("{{{body}}}")) {
                Ok(v) => v,
                Err(_) => {
                    return Err(format!(
                        "the clipboard holds no nodes: invalid JSON at {}:{}",
                        e.line(),
                        e.column()
                    ));
                }
            }
        }
    };
    let Value::Object(mut m) = value else {
        return Err("the clipboard holds no nodes: expected a JSON object".to_owned());
    };
    let nodes = match m.remove("nodes") {
        Some(Value::Object(n)) => n,
        Some(_) => return Err("`nodes` in the clipboard is not an object".to_owned()),
        None if m.values().all(|v| v.get("op").is_some()) && !m.is_empty() => m,
        None => return Err("the clipboard holds no nodes".to_owned()),
    };
    Ok(Fragment {
        nodes: nodes.into_iter().collect(),
    })
}

/// Adds the fragment's nodes under fresh ids, positions moved by `offset`; returns the new ids
/// in fragment order.
pub(crate) fn paste(rec: &mut Recorder, frag: &Fragment, offset: [f64; 2]) -> Vec<String> {
    let mut new_ids: HashMap<&str, String> = HashMap::new();
    for id in frag.nodes.keys() {
        let fresh = rec
            .doc
            .fresh_id_avoiding(id, &|c| new_ids.values().any(|v| v == c));
        new_ids.insert(id, fresh);
    }
    let mut created = Vec::new();
    for (old, node) in &frag.nodes {
        let mut node = node.clone();
        if let Some(Value::Object(ins)) = node.get_mut("in") {
            let mut kept = serde_json::Map::new();
            for (port, v) in std::mem::take(ins) {
                if let Some(v) = remap(rec.doc, &new_ids, &v) {
                    kept.insert(port, v);
                }
            }
            *ins = kept;
        }
        if let Some(m) = node.as_object_mut()
            && m.get("in")
                .and_then(Value::as_object)
                .is_some_and(|i| i.is_empty())
        {
            m.shift_remove("in");
        }
        if let Some(Value::Object(e)) = node.get_mut("editor") {
            for (k, d) in [("x", offset[0]), ("y", offset[1])] {
                if let Some(x) = e.get(k).and_then(Value::as_f64) {
                    e.insert(k.to_owned(), Value::from((x + d).round() as i64));
                }
            }
        }
        let id = new_ids[old.as_str()].clone();
        rec.set(Slot::Node(id.clone()), Some(node));
        created.push(id);
    }
    created
}

/// A pasted input: a wire inside the fragment follows its node's new id; one from outside is
/// kept if its source exists; a literal is kept. `None`: drop it.
fn remap(doc: &Doc, new_ids: &HashMap<&str, String>, v: &Value) -> Option<Value> {
    let Some(s) = v.as_str() else {
        return Some(v.clone());
    };
    let Ok(r) = parse_ref(s) else {
        return Some(v.clone());
    };
    if r.property {
        return doc.properties.contains_key(r.name).then(|| v.clone());
    }
    match new_ids.get(r.name) {
        Some(new) => {
            let mut out = new.clone();
            for part in &r.rest {
                out.push('.');
                out.push_str(part);
            }
            Some(Value::String(out))
        }
        // Inside the fragment's own ids, a source that the doc also holds was checked first:
        // the fragment's meaning wins.
        None => doc.contains_node(r.name).then(|| v.clone()),
    }
}
