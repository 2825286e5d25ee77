//! Source strings (spec section 3): `node`, `node.port`, `@prop`, each with an optional swizzle,
//! and the swizzle grammar itself (`xyzw` / `rgba`, and Cg matrix elements `._m00` / `._11`).

use crate::types::Type;

/// A parsed source string, names not yet resolved.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SourceRef<'s> {
    /// Node id, or property name when `property` is true.
    pub name: &'s str,
    pub property: bool,
    /// The dotted parts after the name: `["rgba", "zyx"]` for `tex.rgba.zyx`.
    pub rest: Vec<&'s str>,
}

/// Splits a source string; validates only its shape.
pub fn parse_ref(s: &str) -> Result<SourceRef<'_>, String> {
    let (property, body) = match s.strip_prefix('@') {
        Some(b) => (true, b),
        None => (false, s),
    };
    let mut parts = body.split('.');
    let name = parts.next().unwrap_or_default();
    if !crate::ident::is_identifier(name) {
        return Err(if name.is_empty() {
            format!(
                "`{s}` names no {}",
                if property { "property" } else { "node" }
            )
        } else {
            format!("`{name}` is not an identifier")
        });
    }
    let rest: Vec<&str> = parts.collect();
    if rest.iter().any(|p| p.is_empty()) {
        return Err(format!("`{s}` has an empty part between dots"));
    }
    if rest.len() > 2 || (property && rest.len() > 1) {
        return Err(format!(
            "`{s}` has too many parts: expected name, then an optional port, then an optional swizzle"
        ));
    }
    Ok(SourceRef {
        name,
        property,
        rest,
    })
}

/// Component indices of a swizzle applied to a value of type `ty`: vector components, or
/// row-major element indices of a matrix.
pub fn parse_swizzle(mask: &str, ty: Type) -> Result<Vec<u8>, String> {
    match ty {
        Type::Matrix { rows, cols, .. } => parse_matrix_swizzle(mask, rows, cols),
        Type::Vector { width, .. } => {
            if mask.is_empty() || mask.len() > 4 {
                return Err(format!(
                    "a swizzle has 1 to 4 letters, `{mask}` has {}",
                    mask.len()
                ));
            }
            let set_of = |c: char| {
                "xyzw"
                    .find(c)
                    .map(|i| (0, i))
                    .or_else(|| "rgba".find(c).map(|i| (1, i)))
            };
            let mut set = None;
            let mut out = Vec::with_capacity(mask.len());
            for c in mask.chars() {
                let Some((s, i)) = set_of(c) else {
                    return Err(format!(
                        "`{c}` is not a component: swizzles use xyzw or rgba"
                    ));
                };
                if *set.get_or_insert(s) != s {
                    return Err(format!("`{mask}` mixes xyzw and rgba"));
                }
                if i >= width as usize {
                    return Err(format!(
                        "`{mask}` names component `{c}`, but {ty} has {width}"
                    ));
                }
                out.push(i as u8);
            }
            Ok(out)
        }
        _ => Err(format!("a {ty} has no components to swizzle")),
    }
}

/// `_m00_m11` (zero-based row, column) or `_11_22` (one-based), up to four elements.
fn parse_matrix_swizzle(mask: &str, rows: u8, cols: u8) -> Result<Vec<u8>, String> {
    let bad = || {
        format!(
            "`{mask}` is not a matrix swizzle: use _m00.._m33 (zero-based) or _11.._44 (one-based)"
        )
    };
    let Some(body) = mask.strip_prefix('_') else {
        return Err(bad());
    };
    let mut out = Vec::new();
    for part in body.split('_') {
        let (zero_based, digits) = match part.strip_prefix('m') {
            Some(d) => (true, d),
            None => (false, part),
        };
        let d: Vec<u8> = digits.bytes().map(|b| b.wrapping_sub(b'0')).collect();
        if d.len() != 2 || d.iter().any(|x| *x > 9) {
            return Err(bad());
        }
        let (r, c) = if zero_based {
            (d[0], d[1])
        } else {
            if d[0] == 0 || d[1] == 0 {
                return Err(bad());
            }
            (d[0] - 1, d[1] - 1)
        };
        if r >= rows || c >= cols {
            return Err(format!("`{part}` is outside a {rows}x{cols} matrix"));
        }
        out.push(r * cols + c);
    }
    if out.len() > 4 {
        return Err(format!("`{mask}` picks {} elements; at most 4", out.len()));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::types::Elem;

    #[test]
    fn refs() {
        let r = parse_ref("tex.rgba.zyx").unwrap();
        assert_eq!(
            (r.name, r.property, r.rest),
            ("tex", false, vec!["rgba", "zyx"])
        );
        let r = parse_ref("@_Color.a").unwrap();
        assert_eq!((r.name, r.property, r.rest), ("_Color", true, vec!["a"]));
        assert!(parse_ref("@").is_err());
        assert!(parse_ref("a..b").is_err());
        assert!(parse_ref("1abc").is_err());
        assert!(parse_ref("a.b.c.d").is_err());
    }

    #[test]
    fn vector_swizzles() {
        assert_eq!(parse_swizzle("zyx", Type::FLOAT4).unwrap(), vec![2, 1, 0]);
        assert_eq!(parse_swizzle("rgb", Type::FLOAT3).unwrap(), vec![0, 1, 2]);
        assert_eq!(parse_swizzle("xxxx", Type::FLOAT).unwrap(), vec![0; 4]);
        assert!(parse_swizzle("xg", Type::FLOAT4).is_err());
        assert!(parse_swizzle("w", Type::FLOAT3).is_err());
        assert!(parse_swizzle("xyzwx", Type::FLOAT4).is_err());
        assert!(parse_swizzle("q", Type::FLOAT4).is_err());
    }

    #[test]
    fn matrix_swizzles() {
        let m = Type::Matrix {
            elem: Elem::Float,
            rows: 4,
            cols: 4,
        };
        assert_eq!(parse_swizzle("_m00_m11_m22", m).unwrap(), vec![0, 5, 10]);
        assert_eq!(parse_swizzle("_11_44", m).unwrap(), vec![0, 15]);
        assert_eq!(parse_swizzle("_m23", m).unwrap(), vec![11]);
        let m3 = Type::Matrix {
            elem: Elem::Float,
            rows: 3,
            cols: 3,
        };
        assert!(parse_swizzle("_m33", m3).is_err());
        assert!(parse_swizzle("_00", m).is_err());
        assert!(parse_swizzle("m00", m).is_err());
        assert!(parse_swizzle("_m00_m01_m02_m03_m10", m).is_err());
    }
}
