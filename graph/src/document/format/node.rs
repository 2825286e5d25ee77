//! A node as written: its id, `op`, `in` and settings, read by shape only. Which ops, ports and
//! settings exist is the catalog's, so the checker reads them (`check::nodes`).

use super::walker::{Walker, kind};
use super::{NodeDecl, SettingValue, SourceDecl, UnreadableSetting};
use crate::diag::{Diagnostic, codes};
use crate::ident::is_identifier;
use crate::json::escape_token;
use crate::limits;
use serde_json::Value;

/// The node fields that are not settings.
pub const NODE_FIELDS: &[&str] = &["op", "in", "editor"];

pub(super) fn parse_node(
    w: &mut Walker,
    id: &str,
    decl: &Value,
    unreadable: &mut Vec<UnreadableSetting>,
) -> Option<NodeDecl> {
    // Pointers are built only for a diagnostic: a clean node of a big graph allocates none (a
    // measurable share of `format::parse` on a 10k-node chain, docs/compile_time.md).
    let pointer = || format!("/nodes/{}", escape_token(id));
    if !is_identifier(id) {
        w.diags.push(
            Diagnostic::error(
                codes::BAD_IDENTIFIER,
                format!("node id `{id}` is not an identifier"),
            )
            .at(pointer())
            .at_key()
            .node(id)
            .note("node ids match [A-Za-z_][A-Za-z0-9_]* and have at most 64 characters"),
        );
    }
    let m = match decl {
        Value::Object(m) => m,
        _ => return w.object(decl, &pointer(), "a node").and(None),
    };
    let Some(opv) = m.get("op") else {
        w.diags.push(
            Diagnostic::error(codes::MISSING_FIELD, format!("node `{id}` has no `op`"))
                .at(pointer())
                .node(id),
        );
        return None;
    };
    let op = match plain_string(opv) {
        Some(op) => op,
        None => w.string(opv, &format!("{}/op", pointer()), "`op`")?,
    };
    let mut inputs = Vec::new();
    let ins = match m.get("in") {
        Some(Value::Object(ins)) => Some(ins),
        Some(v) => w.object(v, &format!("{}/in", pointer()), "`in`"),
        None => None,
    };
    for (port, src) in ins.into_iter().flatten() {
        let s = plain_source(src).or_else(|| {
            let pptr = format!("{}/in/{}", pointer(), escape_token(port));
            w.source(src, &pptr)
        });
        if let Some(s) = s {
            inputs.push((port.clone(), s));
        }
    }
    let mut settings = Vec::new();
    for (name, v) in m.iter().filter(|(k, _)| !NODE_FIELDS.contains(&k.as_str())) {
        let value = match plain_setting(v) {
            Some(value) => Ok(value),
            None => {
                let sptr = format!("{}/{}", pointer(), escape_token(name));
                setting_value(w, v, &sptr, name)
            }
        };
        match value {
            Ok(value) => settings.push((name.clone(), value)),
            Err(found) => unreadable.push(UnreadableSetting {
                node: id.to_owned(),
                name: name.clone(),
                found,
            }),
        }
    }
    Some(NodeDecl {
        id: id.to_owned(),
        op: op.to_owned(),
        inputs,
        settings,
        editor: m.get("editor").cloned(),
    })
}

/// A string within the length limit: what [`Walker::string`] accepts without a diagnostic.
fn plain_string(v: &Value) -> Option<&str> {
    match v {
        Value::String(s) if s.len() <= limits::STRING_LEN => Some(s),
        _ => None,
    }
}

/// A number within the magnitude limit: what [`Walker::number`] accepts without a diagnostic.
fn plain_number(v: &Value) -> Option<f64> {
    v.as_f64()
        .filter(|x| x.is_finite() && x.abs() <= limits::NUMBER_MAGNITUDE)
}

/// The common sources (a reference, a number, a boolean) that read without a diagnostic;
/// `None` sends the value to [`Walker::source`], which reads the rest and reports.
fn plain_source(v: &Value) -> Option<SourceDecl> {
    match v {
        Value::String(_) => plain_string(v).map(|s| SourceDecl::Ref(s.to_owned())),
        Value::Number(_) => plain_number(v).map(SourceDecl::Number),
        Value::Bool(b) => Some(SourceDecl::Bool(*b)),
        _ => None,
    }
}

/// The common settings (a string, a number, a boolean) that read without a diagnostic; `None`
/// sends the value to [`setting_value`].
fn plain_setting(v: &Value) -> Option<SettingValue> {
    match v {
        Value::String(_) => plain_string(v).map(|s| SettingValue::Str(s.to_owned())),
        Value::Number(_) => plain_number(v).map(SettingValue::Number),
        Value::Bool(b) => Some(SettingValue::Literal(SourceDecl::Bool(*b))),
        _ => None,
    }
}

/// A setting's value by its JSON shape; `Err(Some(kind))` for a value that has no setting's
/// shape, `Err(None)` for one reported here (beyond a limit).
fn setting_value(
    w: &mut Walker,
    v: &Value,
    pointer: &str,
    name: &str,
) -> Result<SettingValue, Option<&'static str>> {
    let what = format!("`{name}`");
    match v {
        Value::String(_) => w
            .string(v, pointer, &what)
            .map(|s| SettingValue::Str(s.to_owned()))
            .ok_or(None),
        Value::Number(_) => w
            .number(v, pointer, &what)
            .map(SettingValue::Number)
            .ok_or(None),
        Value::Bool(b) => Ok(SettingValue::Literal(SourceDecl::Bool(*b))),
        Value::Array(items) if items.iter().all(Value::is_number) => w
            .numbers(v, pointer, "a literal component")
            .map(|n| SettingValue::Literal(SourceDecl::Array(n)))
            .ok_or(None),
        Value::Object(m) if m.values().all(Value::is_string) => {
            let mut ports = Vec::with_capacity(m.len());
            for (k, s) in m {
                let at = format!("{pointer}/{}", escape_token(k));
                ports.push((
                    k.clone(),
                    w.string(s, &at, "a type name").ok_or(None)?.to_owned(),
                ));
            }
            Ok(SettingValue::Ports(ports))
        }
        other => Err(Some(kind(other))),
    }
}
