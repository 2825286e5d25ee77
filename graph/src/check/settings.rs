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
        (SettingKind::Text, SettingValue::Str(_)) => Ok(v.clone()),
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
        | SettingValue::Type(_) => Err(not_a_literal()),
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
        SettingKind::Choice(_) | SettingKind::Text | SettingKind::Type => "a string",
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
    }
}
