//! A property declaration: its type, then its default by kind (texture or numeric), with the
//! fields that only some kinds take (`min`/`max`, `hdr`, `srgb`).

use super::walker::Walker;
use super::{PropertyDecl, PropertyType};
use crate::diag::{Diagnostic, codes};
use crate::ident::is_identifier;
use crate::json::escape_token;
use crate::types::{Elem, Type};
use serde_json::{Map, Value};

/// A property declaration's fields, in the order a canonical document writes them.
pub const PROPERTY_FIELDS: &[&str] = &["type", "min", "max", "hdr", "default", "srgb", "display"];
/// The built-in `texture2d` defaults (any other default is a PNG path).
pub const TEXTURE_DEFAULTS: &[&str] = &["white", "black", "gray", "bump"];
/// The built-in `texturecube` defaults (any other default is six PNG paths).
pub const CUBE_DEFAULTS: &[&str] = &["black", "white", "sky"];

/// A texture default names a file when it ends in `.png` (any case).
fn is_png_path(s: &str) -> bool {
    s.len() > 4
        && s.get(s.len() - 4..)
            .is_some_and(|e| e.eq_ignore_ascii_case(".png"))
}

/// Where the parts of one property declaration are.
struct At<'m> {
    m: &'m Map<String, Value>,
    /// `/properties/<name>`.
    pointer: String,
    /// `/properties/<name>/default`.
    default: String,
}

pub(super) fn parse_property(w: &mut Walker, name: &str, decl: &Value) -> Option<PropertyDecl> {
    let pointer = format!("/properties/{}", escape_token(name));
    if !is_identifier(name) {
        w.diags.push(
            Diagnostic::error(
                codes::BAD_IDENTIFIER,
                format!("property name `{name}` is not an identifier"),
            )
            .at(&pointer)
            .at_key()
            .note("names match [A-Za-z_][A-Za-z0-9_]* and have at most 64 characters"),
        );
    }
    let m = w.object(decl, &pointer, "a property")?;
    w.unknown_fields(m, &pointer, PROPERTY_FIELDS, "a property");
    let Some(tv) = m.get("type") else {
        w.error(
            codes::MISSING_FIELD,
            &pointer,
            format!("property `{name}` has no `type`"),
        );
        return None;
    };
    let tname = w.string(tv, &format!("{pointer}/type"), "`type`")?;
    let ty = property_type(w, &pointer, tname)?;
    misplaced_fields(w, m, &pointer, tname, &ty);
    let display = m
        .get("display")
        .and_then(|v| w.string(v, &format!("{pointer}/display"), "`display`"))
        .map(str::to_owned);
    let mut prop = PropertyDecl {
        name: name.to_owned(),
        ty: ty.clone(),
        default: Vec::new(),
        texture_default: None,
        texture_files: Vec::new(),
        srgb: true,
        display,
    };
    let at = At {
        m,
        default: format!("{pointer}/default"),
        pointer,
    };
    match &ty {
        PropertyType::Texture2d | PropertyType::TextureCube => texture(w, &at, &mut prop)?,
        _ => numeric(w, &at, tname, &mut prop)?,
    }
    Some(prop)
}

fn property_type(w: &mut Walker, pointer: &str, tname: &str) -> Option<PropertyType> {
    let ty = property_type_named(tname);
    if ty.is_none() {
        w.error(
            codes::BAD_PROPERTY,
            &format!("{pointer}/type"),
            format!("unknown property type `{tname}`: expected float, half, fixed, int, range, float2..4, vector, color, float4x4, texture2d or texturecube"),
        );
    }
    ty
}

/// The property type a `type` field names, aliases included (`sampler2D`, `samplerCUBE`);
/// `range` and `color` without their `min`/`max`/`hdr` fields (their defaults). `None`: not a
/// property type.
pub fn property_type_named(tname: &str) -> Option<PropertyType> {
    Some(match tname {
        "range" => PropertyType::Range { min: 0.0, max: 1.0 },
        "color" => PropertyType::Color { hdr: false },
        "vector" => PropertyType::Value(Type::FLOAT4),
        "texture2d" | "sampler2D" => PropertyType::Texture2d,
        "texturecube" | "samplerCUBE" => PropertyType::TextureCube,
        other => match Type::parse(other)? {
            t @ Type::Vector { elem, .. } if elem != Elem::Bool => PropertyType::Value(t),
            t @ Type::Matrix {
                rows: 4,
                cols: 4,
                elem: Elem::Float,
            } => PropertyType::Value(t),
            _ => return None,
        },
    })
}

/// `min`, `max`, `hdr` and `srgb` given to a kind of property that does not take them.
fn misplaced_fields(
    w: &mut Walker,
    m: &Map<String, Value>,
    pointer: &str,
    tname: &str,
    ty: &PropertyType,
) {
    let range = matches!(ty, PropertyType::Range { .. });
    let texture = matches!(ty, PropertyType::Texture2d | PropertyType::TextureCube);
    let for_fields: &[(&str, bool)] = &[
        ("min", range),
        ("max", range),
        ("hdr", matches!(ty, PropertyType::Color { .. })),
        ("srgb", texture),
    ];
    for (field, ok) in for_fields {
        if !ok && m.contains_key(*field) {
            w.diags.push(
                Diagnostic::error(
                    codes::BAD_PROPERTY,
                    format!("`{field}` does not apply to a `{tname}` property"),
                )
                .at(format!("{pointer}/{field}"))
                .at_key(),
            );
        }
    }
}

/// A texture's default (a built-in name or PNG paths) and `srgb`.
fn texture(w: &mut Walker, at: &At, prop: &mut PropertyDecl) -> Option<()> {
    let cube = prop.ty == PropertyType::TextureCube;
    let allowed = if cube {
        CUBE_DEFAULTS
    } else {
        TEXTURE_DEFAULTS
    };
    let mut files = Vec::new();
    let d = match at.m.get("default") {
        None => Some("white".to_owned()),
        Some(Value::Array(items)) if cube => {
            files = cube_faces(w, items, &at.default)?;
            None
        }
        Some(v) => match w.string(v, &at.default, "a texture default") {
            Some(s) if allowed.contains(&s) => Some(s.to_owned()),
            Some(s) if !cube && is_png_path(s) => {
                files.push(s.to_owned());
                None
            }
            Some(s) => {
                let files = if cube {
                    "six PNG paths (+X, -X, +Y, -Y, +Z, -Z)"
                } else {
                    "a PNG path (ending in .png)"
                };
                w.error(
                    codes::BAD_PROPERTY,
                    &at.default,
                    format!(
                        "unknown texture default `{s}`: expected one of {}, or {files}",
                        allowed.join(", ")
                    ),
                );
                return None;
            }
            None => return None,
        },
    };
    prop.srgb = d.as_deref() != Some("bump");
    if let Some(v) = at.m.get("srgb") {
        match v.as_bool() {
            Some(b) => prop.srgb = b,
            None => w.error(
                codes::WRONG_JSON_TYPE,
                &format!("{}/srgb", at.pointer),
                "`srgb` must be true or false",
            ),
        }
    }
    prop.texture_default = d;
    prop.texture_files = files;
    Some(())
}

/// A texturecube's six face paths.
fn cube_faces(w: &mut Walker, items: &[Value], dptr: &str) -> Option<Vec<String>> {
    if items.len() != 6 {
        w.error(
            codes::BAD_PROPERTY,
            dptr,
            format!(
                "a texturecube default has six PNG paths (+X, -X, +Y, -Y, +Z, -Z), found {}",
                items.len()
            ),
        );
        return None;
    }
    let mut files = Vec::with_capacity(6);
    for (i, v) in items.iter().enumerate() {
        let ip = format!("{dptr}/{i}");
        match w.string(v, &ip, "a cube face path") {
            Some(s) if is_png_path(s) => files.push(s.to_owned()),
            Some(s) => {
                w.error(
                    codes::BAD_PROPERTY,
                    &ip,
                    format!("cube face `{s}` is not a PNG path (ending in .png)"),
                );
                return None;
            }
            None => return None,
        }
    }
    Some(files)
}

/// A numeric property's default, with a range's bounds and a colour's `hdr`.
fn numeric(w: &mut Walker, at: &At, tname: &str, prop: &mut PropertyDecl) -> Option<()> {
    let default = numeric_default(w, at, tname, prop)?;
    if prop.value_type().elem() == Some(Elem::Int)
        && default.iter().any(|x| !crate::types::is_i32(*x))
    {
        w.error(
            codes::BAD_PROPERTY,
            &at.default,
            "an int property's default must be a whole number within the range of i32",
        );
    }
    match prop.ty {
        PropertyType::Range { .. } => prop.ty = range(w, at, default[0])?,
        PropertyType::Color { .. } => prop.ty = color(w, at, &default),
        _ => {}
    }
    prop.default = default;
    Some(())
}

/// The default as written (one number broadcasts to a vector), or the type's zero (a colour's
/// white, a matrix's identity).
fn numeric_default(w: &mut Walker, at: &At, tname: &str, prop: &PropertyDecl) -> Option<Vec<f64>> {
    let vt = prop.value_type();
    let n = vt.components();
    let Some(v) = at.m.get("default") else {
        let mut d = vec![0.0; n];
        if matches!(prop.ty, PropertyType::Color { .. }) {
            d = vec![1.0; 4];
        }
        if let Type::Matrix { rows, cols, .. } = vt {
            for i in 0..rows.min(cols) as usize {
                d[i * cols as usize + i] = 1.0;
            }
        }
        return Some(d);
    };
    let values = w.numbers(v, &at.default, "a property default")?;
    if values.len() == 1 && n > 1 && !matches!(vt, Type::Matrix { .. }) {
        Some(vec![values[0]; n])
    } else if values.len() != n {
        w.error(
            codes::BAD_PROPERTY,
            &at.default,
            format!(
                "a `{tname}` default has {n} numbers, found {}",
                values.len()
            ),
        );
        None
    } else {
        Some(values)
    }
}

/// A `range` property's `min` and `max`, which must hold its default.
fn range(w: &mut Walker, at: &At, default: f64) -> Option<PropertyType> {
    let pointer = &at.pointer;
    let min =
        at.m.get("min")
            .and_then(|v| w.number(v, &format!("{pointer}/min"), "`min`"));
    let max =
        at.m.get("max")
            .and_then(|v| w.number(v, &format!("{pointer}/max"), "`max`"));
    let (Some(min), Some(max)) = (min, max) else {
        if !at.m.contains_key("min") || !at.m.contains_key("max") {
            w.error(
                codes::MISSING_FIELD,
                pointer,
                "a `range` property needs `min` and `max`",
            );
        }
        return None;
    };
    if min >= max {
        w.error(
            codes::BAD_PROPERTY,
            &format!("{pointer}/min"),
            format!("range min {min} must be below max {max}"),
        );
        return None;
    }
    if !(min..=max).contains(&default) {
        w.error(
            codes::BAD_PROPERTY,
            &at.default,
            format!("default {default} is outside the range {min}..{max}"),
        );
    }
    Some(PropertyType::Range { min, max })
}

/// A `color` property's `hdr`, and its default's components within what it allows.
fn color(w: &mut Walker, at: &At, default: &[f64]) -> PropertyType {
    let hdr = match at.m.get("hdr") {
        None => false,
        Some(v) => v.as_bool().unwrap_or_else(|| {
            w.error(
                codes::WRONG_JSON_TYPE,
                &format!("{}/hdr", at.pointer),
                "`hdr` must be true or false",
            );
            false
        }),
    };
    if default.iter().any(|c| *c < 0.0) || (!hdr && default.iter().any(|c| *c > 1.0)) {
        w.error(
            codes::BAD_PROPERTY,
            &at.default,
            if hdr {
                "colour components must not be negative"
            } else {
                "colour components are 0..1 unless the property sets \"hdr\": true"
            },
        );
    }
    PropertyType::Color { hdr }
}
