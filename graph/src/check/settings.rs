//! A node's settings read by their definitions: a choice among words, a number within bounds,
//! a type name, a literal, or text the node checks itself.

use crate::catalog::{NodeDef, SettingDef, SettingKind};
use crate::diag::{Code, Diagnostic, codes};
use crate::format::{NodeDecl, SettingValue, SourceDecl, UnreadableSetting};
use crate::ident::closest;
use crate::types::Type;

/// The node's settings that hold a valid value, in `def.settings` order; the others reported.
pub(super) fn read(
    decl: &NodeDecl,
    def: &NodeDef,
    unreadable: &[&UnreadableSetting],
    diags: &mut Vec<Diagnostic>,
) -> Vec<(&'static str, SettingValue)> {
    let mut out = Vec::new();
    for s in def.settings {
        let at = |bad: Bad| {
            let d = Diagnostic::error(bad.code, bad.message)
                .at(format!("{}/{}", decl.pointer(), s.name))
                .node(&decl.id);
            bad.notes.into_iter().fold(d, Diagnostic::note)
        };
        if let Some(v) = decl.setting(s.name) {
            match value(s, v) {
                Ok(v) => out.push((s.name, v)),
                Err(bad) => diags.push(at(bad)),
            }
        } else if let Some(u) = unreadable.iter().find(|u| u.name == s.name) {
            // Reported already when `found` is None.
            if let Some(found) = u.found {
                diags.push(at(wrong_shape(s, found)));
            }
        } else if s.required {
            diags.push(
                Diagnostic::error(
                    codes::MISSING_FIELD,
                    format!(
                        "`{}` node `{}` needs the setting `{}`",
                        def.op, decl.id, s.name
                    ),
                )
                .at(decl.pointer())
                .node(&decl.id),
            );
        }
    }
    out
}

/// A setting's error, before it is placed at the setting.
struct Bad {
    code: Code,
    message: String,
    notes: Vec<String>,
}

fn bad(code: Code, message: String) -> Bad {
    Bad {
        code,
        message,
        notes: Vec::new(),
    }
}

/// The checked value of setting `s` written as `v`.
fn value(s: &SettingDef, v: &SettingValue) -> Result<SettingValue, Bad> {
    let name = s.name;
    match (&s.kind, v) {
        (SettingKind::Choice(choices), SettingValue::Str(c)) => {
            if choices.contains(&c.as_str()) {
                return Ok(v.clone());
            }
            let mut e = bad(codes::BAD_SETTING, format!("`{c}` is not a valid `{name}`"));
            e.notes
                .push(format!("expected one of: {}", choices.join(", ")));
            e.notes
                .extend(closest(c, choices).map(|best| format!("did you mean `{best}`?")));
            Err(e)
        }
        (SettingKind::Number { min, max }, SettingValue::Number(x)) => {
            if (*min..=*max).contains(x) {
                Ok(v.clone())
            } else {
                Err(bad(
                    codes::BAD_SETTING,
                    format!("`{name}` is {x}; it must be within {min}..{max}"),
                ))
            }
        }
        (SettingKind::Text | SettingKind::PropertyName, SettingValue::Str(_)) => Ok(v.clone()),
        // Names and types are the node's to check (it knows what they declare).
        (SettingKind::Ports, SettingValue::Ports(_)) => Ok(v.clone()),
        (SettingKind::Type, SettingValue::Type(_)) => Ok(v.clone()),
        (SettingKind::Type, SettingValue::Str(t)) => match Type::parse(t) {
            Some(ty) => Ok(SettingValue::Type(ty)),
            None => {
                let mut e = bad(codes::BAD_SETTING, format!("`{t}` is not a type"));
                e.notes.push(
                    "types are Cg names: float, half3, fixed4, int2, bool, float4x4, ..."
                        .to_owned(),
                );
                Err(e)
            }
        },
        // An object is a custom function's port list, and nothing else.
        (_, SettingValue::Ports(_)) => Err(wrong_shape(s, shape(v))),
        (SettingKind::Literal, _) => literal(v),
        (_, v) => Err(wrong_shape(s, shape(v))),
    }
}

/// A literal setting: a number, an array of 2-4 numbers or a boolean.
fn literal(v: &SettingValue) -> Result<SettingValue, Bad> {
    match v {
        SettingValue::Number(x) => Ok(SettingValue::Literal(SourceDecl::Number(*x))),
        SettingValue::Literal(SourceDecl::Array(items)) if !(2..=4).contains(&items.len()) => {
            Err(bad(
                codes::BAD_LITERAL,
                format!(
                    "an array literal has 2 to 4 numbers, this one has {}",
                    items.len()
                ),
            ))
        }
        SettingValue::Literal(SourceDecl::Ref(_))
        | SettingValue::Str(_)
        | SettingValue::Type(_)
        | SettingValue::Ports(_) => Err(not_a_literal()),
        SettingValue::Literal(_) => Ok(v.clone()),
    }
}

fn not_a_literal() -> Bad {
    bad(
        codes::BAD_LITERAL,
        "`value` is a literal: a number, an array of 2-4 numbers or a boolean".to_owned(),
    )
}

/// The error of a value of the wrong JSON type (`found`) for setting `s`.
fn wrong_shape(s: &SettingDef, found: &'static str) -> Bad {
    let name = s.name;
    let expected = match s.kind {
        SettingKind::Number { .. } => "a number",
        SettingKind::Literal if found == "an array" => return not_a_literal(),
        SettingKind::Literal => {
            return bad(
                codes::WRONG_JSON_TYPE,
                format!(
                    "a source is a string (`node`, `node.port`, `@property`) or a literal, found {found}"
                ),
            );
        }
        SettingKind::Choice(_)
        | SettingKind::Text
        | SettingKind::PropertyName
        | SettingKind::Type => "a string",
        SettingKind::Ports => "an object of names to type names (`{\"x\": \"float3\"}`)",
    };
    bad(
        codes::WRONG_JSON_TYPE,
        format!("`{name}` must be {expected}, found {found}"),
    )
}

/// What a setting value is, in the words of a JSON type error.
fn shape(v: &SettingValue) -> &'static str {
    match v {
        SettingValue::Str(_) | SettingValue::Literal(SourceDecl::Ref(_)) => "a string",
        SettingValue::Number(_) | SettingValue::Literal(SourceDecl::Number(_)) => "a number",
        SettingValue::Literal(SourceDecl::Bool(_)) => "a boolean",
        SettingValue::Literal(SourceDecl::Array(_)) => "an array",
        SettingValue::Type(_) => "a type",
        SettingValue::Ports(_) => "an object",
    }
}

#[cfg(test)]
mod tests {
    use crate::diag::codes;

    /// The errors of a material whose `out` node gets `field` (as JSON) beside its albedo.
    fn errors(nodes: &str) -> Vec<(crate::Code, String, String, Option<String>)> {
        let text = format!(r#"{{"matgraph": 1, "nodes": {{{nodes}}}}}"#);
        let (m, d) = crate::compile(&text);
        assert!(m.is_none(), "{text} compiled");
        d.errors()
            .map(|e| (e.code, e.pointer.clone(), e.message.clone(), e.node.clone()))
            .collect()
    }

    #[test]
    fn settings_of_the_wrong_json_type_are_explained_by_their_kind() {
        let out = |setting: &str| {
            format!(
                r#""out": {{"op": "surface_output", "in": {{"albedo": [1, 0, 0]}}, {setting}}}"#
            )
        };
        for (setting, says) in [
            (
                r#""lighting": null"#,
                "`lighting` must be a string, found null",
            ),
            (
                r#""lighting": {}"#,
                "`lighting` must be a string, found an object",
            ),
            (
                r#""lighting": 3"#,
                "`lighting` must be a string, found a number",
            ),
            (
                r#""lighting": [1, 2]"#,
                "`lighting` must be a string, found an array",
            ),
            (
                r#""alpha_clip": "half""#,
                "`alpha_clip` must be a number, found a string",
            ),
        ] {
            let e = errors(&out(setting));
            assert_eq!(e.len(), 1, "{setting}: {e:?}");
            assert_eq!(e[0].0, codes::WRONG_JSON_TYPE, "{setting}");
            assert!(e[0].1.starts_with("/nodes/out/"), "{e:?}");
            assert!(e[0].2.contains(says), "{setting}: {e:?}");
            assert_eq!(e[0].3.as_deref(), Some("out"));
        }
    }

    #[test]
    fn literal_and_type_settings_are_read_by_the_checker() {
        let out = r#""out": {"op": "surface_output", "in": {"albedo": "c"}}"#;
        let five = errors(&format!(
            r#""c": {{"op": "constant", "value": [1, 2, 3, 4, 5]}}, {out}"#
        ));
        assert_eq!(five[0].0, codes::BAD_LITERAL, "{five:?}");
        assert!(five[0].2.contains("2 to 4 numbers"), "{five:?}");
        let text = errors(&format!(
            r#""c": {{"op": "constant", "value": "red"}}, {out}"#
        ));
        assert_eq!(text[0].0, codes::BAD_LITERAL, "{text:?}");
        let odd = errors(&format!(
            r#""c": {{"op": "constant", "value": {{}}}}, {out}"#
        ));
        assert_eq!(odd[0].0, codes::WRONG_JSON_TYPE, "{odd:?}");
        let cast = errors(&format!(
            r#""n": {{"op": "normal"}}, "c": {{"op": "cast", "to": "float9", "in": {{"in": "n"}}}}, {out}"#
        ));
        assert_eq!(cast[0].0, codes::BAD_SETTING, "{cast:?}");
        assert!(cast[0].2.contains("`float9` is not a type"), "{cast:?}");
        // A valid type setting reaches lowering as a type.
        let text = r#"{"matgraph": 1, "nodes": {"n": {"op": "normal"},
            "c": {"op": "cast", "to": "half3", "in": {"in": "n"}},
            "out": {"op": "surface_output", "in": {"albedo": "c"}}}}"#;
        let (m, d) = crate::compile(text);
        let m = m.unwrap_or_else(|| panic!("{d:?}"));
        assert_eq!(
            m.output_type("c", None).map(|t| t.to_string()).as_deref(),
            Some("half3")
        );
    }

    #[test]
    fn an_unknown_field_with_an_odd_value_is_still_an_unknown_field() {
        let e = errors(
            r#""out": {"op": "surface_output", "in": {"albedo": [1, 0, 0]}, "lightning": {}}"#,
        );
        assert_eq!(e.len(), 1, "{e:?}");
        assert_eq!(e[0].0, codes::UNKNOWN_FIELD, "{e:?}");
        assert_eq!(e[0].1, "/nodes/out/lightning");
    }
}
