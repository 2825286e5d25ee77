//! The canonical writer: one text per document, so that saving is stable and diffs are small.
//!
//! Layout: the top-level fields one per line in a fixed order (`$schema`, `matgraph`, `name`,
//! `properties`, `nodes`, `tests`, `editor`, then any other field in document order); inside
//! `properties` and `nodes`, one entry per line, written compactly
//! (`{ "op": "add", "in": { "a": "x", "b": 1 } }`); in `tests`, one field of a test per line. A node's keys go `op`, its settings (in
//! document order), `in`, then `editor` on a continuation line of its own, so that moving a
//! node changes exactly that line. The top-level `editor` object (frames and notes) has one
//! field per line and each list entry on its own line. No column alignment: aligned columns make adding one long id
//! rewrite every line around it. Lines end in `\n`, the file too.

use super::Doc;
use serde_json::Value;
use std::fmt::Write;

const TOP_ORDER: &[&str] = &["$schema", "matgraph", "name"];
const TOP_AFTER: &[&str] = &["tests", "editor"];
const INDENT: &str = "  ";

impl Doc {
    /// The canonical text: what Save writes and what compiles.
    pub fn to_text(&self) -> String {
        write_doc(self)
    }
}

fn write_doc(doc: &Doc) -> String {
    let mut fields: Vec<String> = Vec::new();
    for key in TOP_ORDER {
        if let Some(v) = doc.top.get(*key) {
            fields.push(format!("{INDENT}{}: {}", key_text(key), write_value(v)));
        }
    }
    if !doc.properties.is_empty() || doc.top.contains_key("properties") {
        let entries = doc
            .properties
            .iter()
            .map(|(k, v)| format!("{}: {}", key_text(k), write_value(v)))
            .collect();
        fields.push(section("properties", entries, '{', '}'));
    }
    if !doc.nodes.is_empty() || doc.top.contains_key("nodes") {
        let entries = doc
            .nodes
            .iter()
            .map(|(k, v)| format!("{}: {}", key_text(k), write_node(v)))
            .collect();
        fields.push(section("nodes", entries, '{', '}'));
    }
    for key in TOP_AFTER {
        match doc.top.get(*key) {
            Some(Value::Array(items)) if *key == "tests" => {
                let entries = items.iter().map(write_test).collect();
                fields.push(section(key, entries, '[', ']'));
            }
            Some(Value::Object(m)) if *key == "editor" && !m.is_empty() => {
                fields.push(write_editor(m));
            }
            Some(v) => fields.push(format!("{INDENT}{}: {}", key_text(key), write_value(v))),
            None => {}
        }
    }
    for (k, v) in &doc.top {
        let known = TOP_ORDER.contains(&k.as_str())
            || TOP_AFTER.contains(&k.as_str())
            || matches!(k.as_str(), "properties" | "nodes");
        if !known {
            fields.push(format!("{INDENT}{}: {}", key_text(k), write_value(v)));
        }
    }
    let mut out = String::from("{\n");
    out.push_str(&fields.join(",\n"));
    if !fields.is_empty() {
        out.push('\n');
    }
    out.push_str("}\n");
    out
}

/// `"key": {` entry lines `}`, or `"key": {}` when empty.
fn section(key: &str, entries: Vec<String>, open: char, close: char) -> String {
    if entries.is_empty() {
        return format!("{INDENT}{}: {open}{close}", key_text(key));
    }
    let mut s = format!("{INDENT}{}: {open}\n", key_text(key));
    for (i, e) in entries.iter().enumerate() {
        s.push_str(INDENT);
        s.push_str(INDENT);
        s.push_str(e);
        if i + 1 < entries.len() {
            s.push(',');
        }
        s.push('\n');
    }
    s.push_str(INDENT);
    s.push(close);
    s
}

/// The top-level `"editor"` object (the editor's frames and notes): one field per line, and
/// each entry of a list on a line of its own, so that moving one frame changes one line.
fn write_editor(m: &serde_json::Map<String, Value>) -> String {
    let pad = INDENT.repeat(2);
    let fields: Vec<String> = m
        .iter()
        .map(|(k, v)| match v {
            Value::Array(items) if !items.is_empty() => {
                let inner = INDENT.repeat(3);
                let lines: Vec<String> = items
                    .iter()
                    .map(|x| format!("{inner}{}", write_value(x)))
                    .collect();
                format!("{pad}{}: [\n{}\n{pad}]", key_text(k), lines.join(",\n"))
            }
            _ => format!("{pad}{}: {}", key_text(k), write_value(v)),
        })
        .collect();
    format!("{INDENT}\"editor\": {{\n{}\n{INDENT}}}", fields.join(",\n"))
}

/// A test: one field per line. Tests are written by hand with long names and several input
/// vectors, which one line would make unreadable; a change to one expectation is one line.
fn write_test(v: &Value) -> String {
    let Value::Object(m) = v else {
        return write_value(v);
    };
    if m.is_empty() {
        return "{}".to_owned();
    }
    let pad = INDENT.repeat(3);
    let fields: Vec<String> = m
        .iter()
        .map(|(k, x)| format!("{pad}{}: {}", key_text(k), write_value(x)))
        .collect();
    format!(
        "{{
{}
{INDENT}{INDENT}}}",
        fields.join(
            ",
"
        )
    )
}

/// A node: `op` first, settings, `in`, and `editor` on its own continuation line.
fn write_node(v: &Value) -> String {
    let Value::Object(m) = v else {
        return write_value(v);
    };
    let rank = |k: &str| match k {
        "op" => 0,
        "in" => 2,
        "editor" => 3,
        _ => 1,
    };
    let mut keys: Vec<&String> = m.keys().collect();
    keys.sort_by_key(|k| rank(k)); // stable: settings keep their document order
    let body: Vec<String> = keys
        .iter()
        .filter(|k| k.as_str() != "editor")
        .map(|k| format!("{}: {}", key_text(k), write_value(&m[k.as_str()])))
        .collect();
    let mut s = String::from("{");
    if !body.is_empty() {
        s.push(' ');
        s.push_str(&body.join(", "));
    }
    match m.get("editor") {
        Some(e) => {
            if !body.is_empty() {
                s.push(',');
            }
            let _ = write!(
                s,
                "\n{INDENT}{INDENT}{INDENT}\"editor\": {} }}",
                write_value(e)
            );
        }
        None if body.is_empty() => s.push('}'),
        None => s.push_str(" }"),
    }
    s
}

/// Any JSON value on one line: `{ "a": 1, "b": [1, 2] }`, `[]`, `{}`. Numbers are written as
/// serde_json read them (an integer stays an integer, `1.0` stays `1.0`).
pub fn write_value(v: &Value) -> String {
    let mut s = String::new();
    write_into(&mut s, v);
    s
}

fn write_into(s: &mut String, v: &Value) {
    match v {
        Value::Object(m) if m.is_empty() => s.push_str("{}"),
        Value::Object(m) => {
            s.push_str("{ ");
            for (i, (k, x)) in m.iter().enumerate() {
                if i > 0 {
                    s.push_str(", ");
                }
                s.push_str(&key_text(k));
                s.push_str(": ");
                write_into(s, x);
            }
            s.push_str(" }");
        }
        Value::Array(items) => {
            s.push('[');
            for (i, x) in items.iter().enumerate() {
                if i > 0 {
                    s.push_str(", ");
                }
                write_into(s, x);
            }
            s.push(']');
        }
        other => s.push_str(&other.to_string()),
    }
}

fn key_text(k: &str) -> String {
    Value::String(k.to_owned()).to_string()
}
