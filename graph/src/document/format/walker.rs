//! Typed reads of a `serde_json::Value`, each reporting a wrong shape at its JSON pointer.

use super::SourceDecl;
use crate::diag::{Code, Diagnostic, Diagnostics, codes};
use crate::ident::unknown_field;
use crate::json::escape_token;
use crate::limits;
use serde_json::{Map, Value};

pub(super) struct Walker<'d> {
    pub(super) diags: &'d mut Diagnostics,
}

impl Walker<'_> {
    pub(super) fn error(&mut self, code: Code, pointer: &str, message: impl Into<String>) {
        self.diags
            .push(Diagnostic::error(code, message).at(pointer));
    }

    pub(super) fn object<'v>(
        &mut self,
        v: &'v Value,
        pointer: &str,
        what: &str,
    ) -> Option<&'v Map<String, Value>> {
        match v {
            Value::Object(m) => Some(m),
            other => {
                self.error(
                    codes::WRONG_JSON_TYPE,
                    pointer,
                    format!("{what} must be an object, found {}", kind(other)),
                );
                None
            }
        }
    }

    pub(super) fn unknown_fields(
        &mut self,
        m: &Map<String, Value>,
        pointer: &str,
        allowed: &[&str],
        what: &str,
    ) {
        for key in m.keys() {
            if !allowed.contains(&key.as_str()) {
                self.diags.push(unknown_field(
                    &format!("{pointer}/{}", escape_token(key)),
                    key,
                    allowed,
                    what,
                ));
            }
        }
    }

    pub(super) fn number(&mut self, v: &Value, pointer: &str, what: &str) -> Option<f64> {
        match v.as_f64() {
            Some(x) if x.is_finite() && x.abs() <= limits::NUMBER_MAGNITUDE => Some(x),
            Some(x) => {
                self.error(
                    codes::BAD_NUMBER,
                    pointer,
                    format!(
                        "{what} {x} is out of range (|x| <= {:e})",
                        limits::NUMBER_MAGNITUDE
                    ),
                );
                None
            }
            None => {
                self.error(
                    codes::WRONG_JSON_TYPE,
                    pointer,
                    format!("{what} must be a number, found {}", kind(v)),
                );
                None
            }
        }
    }

    pub(super) fn string<'v>(
        &mut self,
        v: &'v Value,
        pointer: &str,
        what: &str,
    ) -> Option<&'v str> {
        match v {
            Value::String(s) if s.len() <= limits::STRING_LEN => Some(s),
            Value::String(s) => {
                self.error(
                    codes::LIMIT,
                    pointer,
                    format!(
                        "{what} is {} bytes long; the limit is {}",
                        s.len(),
                        limits::STRING_LEN
                    ),
                );
                None
            }
            other => {
                self.error(
                    codes::WRONG_JSON_TYPE,
                    pointer,
                    format!("{what} must be a string, found {}", kind(other)),
                );
                None
            }
        }
    }

    pub(super) fn numbers(&mut self, v: &Value, pointer: &str, what: &str) -> Option<Vec<f64>> {
        match v {
            Value::Number(_) => self.number(v, pointer, what).map(|x| vec![x]),
            Value::Array(items) => {
                let mut out = Vec::with_capacity(items.len());
                let mut ok = true;
                for (i, item) in items.iter().enumerate() {
                    match self.number(item, &format!("{pointer}/{i}"), what) {
                        Some(x) => out.push(x),
                        None => ok = false,
                    }
                }
                ok.then_some(out)
            }
            other => {
                self.error(
                    codes::WRONG_JSON_TYPE,
                    pointer,
                    format!(
                        "{what} must be a number or an array of numbers, found {}",
                        kind(other)
                    ),
                );
                None
            }
        }
    }

    pub(super) fn source(&mut self, v: &Value, pointer: &str) -> Option<SourceDecl> {
        match v {
            Value::String(_) => self
                .string(v, pointer, "a source")
                .map(|s| SourceDecl::Ref(s.to_owned())),
            Value::Number(_) => self.number(v, pointer, "a literal").map(SourceDecl::Number),
            Value::Bool(b) => Some(SourceDecl::Bool(*b)),
            Value::Array(items) => {
                if !(2..=4).contains(&items.len()) {
                    self.error(
                        codes::BAD_LITERAL,
                        pointer,
                        format!(
                            "an array literal has 2 to 4 numbers, this one has {}",
                            items.len()
                        ),
                    );
                    return None;
                }
                self.numbers(v, pointer, "a literal component")
                    .map(SourceDecl::Array)
            }
            other => {
                self.error(
                    codes::WRONG_JSON_TYPE,
                    pointer,
                    format!("a source is a string (`node`, `node.port`, `@property`) or a literal, found {}", kind(other)),
                );
                None
            }
        }
    }
}

pub(super) fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}
