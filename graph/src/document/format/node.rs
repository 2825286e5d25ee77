//! A node as written: its id, `op`, `in` and settings, read by shape only. Which ops, ports and
//! settings exist is the catalog's, so the checker reads them (`check::nodes`).

use super::walker::{Walker, kind};
use super::{NodeDecl, SettingValue, SourceDecl, UnreadableSetting};
use crate::diag::{Diagnostic, codes};
use crate::ident::is_identifier;
use crate::json::escape_token;
use serde_json::Value;

/// The node fields that are not settings.
pub const NODE_FIELDS: &[&str] = &["op", "in", "editor"];

pub(super) fn parse_node(
    w: &mut Walker,
    id: &str,
    decl: &Value,
    unreadable: &mut Vec<UnreadableSetting>,
) -> Option<NodeDecl> {
    let pointer = format!("/nodes/{}", escape_token(id));
    if !is_identifier(id) {
        w.diags.push(
            Diagnostic::error(
                codes::BAD_IDENTIFIER,
                format!("node id `{id}` is not an identifier"),
            )
            .at(&pointer)
            .at_key()
            .node(id)
            .note("node ids match [A-Za-z_][A-Za-z0-9_]* and have at most 64 characters"),
        );
    }
    let m = w.object(decl, &pointer, "a node")?;
    let Some(opv) = m.get("op") else {
        w.diags.push(
            Diagnostic::error(codes::MISSING_FIELD, format!("node `{id}` has no `op`"))
                .at(&pointer)
                .node(id),
        );
        return None;
    };
    let op = w.string(opv, &format!("{pointer}/op"), "`op`")?;
    let mut inputs = Vec::new();
    if let Some(v) = m.get("in")
        && let Some(ins) = w.object(v, &format!("{pointer}/in"), "`in`")
    {
        for (port, src) in ins {
            let pptr = format!("{pointer}/in/{}", escape_token(port));
            if let Some(s) = w.source(src, &pptr) {
                inputs.push((port.clone(), s));
            }
        }
    }
    let mut settings = Vec::new();
    for (name, v) in m.iter().filter(|(k, _)| !NODE_FIELDS.contains(&k.as_str())) {
        let sptr = format!("{pointer}/{}", escape_token(name));
        match setting_value(w, v, &sptr, name) {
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
        other => Err(Some(kind(other))),
    }
}
