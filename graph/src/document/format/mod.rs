//! The serialized material document (spec section 1), kept separate from the internal graph.
//!
//! Parsing walks a `serde_json::Value` by hand rather than with `#[derive(Deserialize)]` so that
//! it can report every problem at once, each with its JSON pointer, instead of stopping at the
//! first. It checks syntax and shape only: the document is pure data, and what its ops, ports,
//! settings and sources mean is resolved by the checker against the catalog.
//!
//! One job per file: the document's types (`model`), typed reads of JSON values with their
//! pointers (`walker`), the document object (`top`), a property (`property`), a node (`node`),
//! the tests section (`tests_section`); this file is the entry point (text to value to document).

mod model;
mod node;
mod property;
mod tests_section;
mod top;
mod walker;

pub use crate::ident::{closest, is_identifier};
pub use model::*;
pub use node::NODE_FIELDS;
pub use property::{CUBE_DEFAULTS, PROPERTY_FIELDS, TEXTURE_DEFAULTS, property_type_named};
pub use tests_section::TEST_INPUTS;

use crate::diag::{Diagnostic, Diagnostics, codes};
use crate::json::{self, Spans};
use crate::limits;
use serde::de::{DeserializeSeed, Deserializer, MapAccess, SeqAccess, Visitor};
use serde_json::{Map, Number, Value};
use std::cell::Cell;
use std::sync::Arc;

/// Parses document text: JSON syntax, duplicate keys, then structure. Its diagnostics are
/// located; the document keeps the spans for the later stages' ([`Document::spans`]).
///
/// Returns the document when its structure could be read, even if some parts had errors (those
/// parts are left out and reported).
pub fn parse(text: &str) -> (Option<Document>, Diagnostics) {
    let mut diags = Diagnostics::default();
    if text.len() > limits::FILE_BYTES {
        diags.push(Diagnostic::error(
            codes::LIMIT,
            format!(
                "file is {} bytes; the limit is {} bytes",
                text.len(),
                limits::FILE_BYTES
            ),
        ));
        return (None, diags);
    }
    let repeated = Cell::new(false);
    let value: Value = match value_of(text, &repeated) {
        Ok(v) => v,
        Err(e) => {
            let mut offset = offset_of(text, e.line(), e.column());
            let message = e.to_string();
            let message = message
                .split(" at line ")
                .next()
                .unwrap_or(&message)
                .to_owned();
            if message.starts_with("number out of range") {
                // serde_json stops at the number's last digit; point at its start instead.
                let number =
                    |c: u8| c.is_ascii_digit() || matches!(c, b'-' | b'+' | b'.' | b'e' | b'E');
                let bytes = text.as_bytes();
                while offset > 0 && offset <= bytes.len() && number(bytes[offset - 1]) {
                    offset -= 1;
                }
            }
            // The span covers the character at the error, never part of one (fuzz finding).
            let end = text[offset..]
                .chars()
                .next()
                .map_or(offset, |c| offset + c.len_utf8());
            let d = if message.starts_with("recursion limit exceeded") {
                Diagnostic::error(
                    codes::LIMIT,
                    format!(
                        "arrays and objects nest too deep here; the limit is {} levels",
                        limits::NESTING_DEPTH
                    ),
                )
            } else {
                Diagnostic::error(codes::JSON_SYNTAX, format!("invalid JSON: {message}"))
            };
            diags.push(d.span((offset, end)));
            return (None, diags);
        }
    };
    // The scan finds where a key repeats; a document without one (the common case) skips it.
    let duplicates = if repeated.get() {
        json::scan(text, None)
    } else {
        Vec::new()
    };
    for dup in duplicates {
        diags.push(
            Diagnostic::error(
                codes::DUPLICATE_KEY,
                "duplicate key: the same key occurs twice in one object",
            )
            .at(dup.pointer)
            .span(dup.span)
            .note("matgraph does not let the last one win; remove or rename one"),
        );
    }
    let doc = top::parse_value(&value, &mut diags);
    name_nodes_and_ports(&mut diags);
    let spans = Arc::new(Spans::new(text));
    diags.locate(&spans);
    (doc.map(|d| Document { spans, ..d }), diags)
}

/// The text as a JSON value (what `serde_json::from_str` gives), noting in `repeated` whether
/// any object repeats a key (`serde_json` keeps the last silently; [`json::scan`] then says
/// where).
fn value_of(text: &str, repeated: &Cell<bool>) -> Result<Value, serde_json::Error> {
    let mut de = serde_json::Deserializer::from_str(text);
    let value = Checked(repeated).deserialize(&mut de)?;
    de.end()?;
    Ok(value)
}

/// Builds a [`Value`] as `serde_json`'s own visitor does, and notes a repeated key.
#[derive(Copy, Clone)]
struct Checked<'a>(&'a Cell<bool>);

impl<'de> DeserializeSeed<'de> for Checked<'_> {
    type Value = Value;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Checked<'_> {
    type Value = Value;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("any JSON value")
    }

    fn visit_bool<E>(self, b: bool) -> Result<Value, E> {
        Ok(Value::Bool(b))
    }

    fn visit_i64<E>(self, x: i64) -> Result<Value, E> {
        Ok(Value::Number(x.into()))
    }

    fn visit_u64<E>(self, x: u64) -> Result<Value, E> {
        Ok(Value::Number(x.into()))
    }

    fn visit_f64<E>(self, x: f64) -> Result<Value, E> {
        Ok(Number::from_f64(x).map_or(Value::Null, Value::Number))
    }

    fn visit_str<E>(self, s: &str) -> Result<Value, E> {
        Ok(Value::String(s.to_owned()))
    }

    fn visit_string<E>(self, s: String) -> Result<Value, E> {
        Ok(Value::String(s))
    }

    fn visit_unit<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Value, A::Error> {
        let mut items = Vec::new();
        while let Some(v) = seq.next_element_seed(self)? {
            items.push(v);
        }
        Ok(Value::Array(items))
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Value, A::Error> {
        let mut m = Map::new();
        while let Some(key) = map.next_key::<String>()? {
            let v = map.next_value_seed(self)?;
            if m.insert(key, v).is_some() {
                self.0.set(true);
            }
        }
        Ok(Value::Object(m))
    }
}

/// Every problem found inside a node names it, and the port when it is under `in`
/// (`/nodes/out/in/albedo`: node `out`, port `albedo`).
fn name_nodes_and_ports(diags: &mut Diagnostics) {
    let unescape = |t: &str| t.replace("~1", "/").replace("~0", "~");
    for d in &mut diags.0 {
        let Some(rest) = d.pointer.strip_prefix("/nodes/") else {
            continue;
        };
        let mut parts = rest.split('/');
        let id = parts.next().unwrap_or_default();
        if id.is_empty() {
            continue;
        }
        d.node.get_or_insert_with(|| unescape(id));
        if let (Some("in"), Some(port), None) = (parts.next(), parts.next(), d.port.as_ref()) {
            d.port = Some(unescape(port));
        }
    }
}

fn offset_of(text: &str, line: usize, column: usize) -> usize {
    let mut offset = 0;
    for (i, l) in text.split_inclusive('\n').enumerate() {
        if i + 1 == line {
            // serde_json counts columns in bytes: step back to the start of the character.
            let mut at = offset + column.saturating_sub(1).min(l.len());
            while !text.is_char_boundary(at) {
                at -= 1;
            }
            return at;
        }
        offset += l.len();
    }
    text.len()
}
