//! The words a document names things with: identifiers, and the nearest one to a typo.

use crate::diag::{Diagnostic, codes};
use crate::limits;

/// `[A-Za-z_][A-Za-z0-9_]*`, at most 64 characters.
pub fn is_identifier(s: &str) -> bool {
    let b = s.as_bytes();
    !b.is_empty()
        && b.len() <= limits::IDENTIFIER_LEN
        && (b[0].is_ascii_alphabetic() || b[0] == b'_')
        && b.iter().all(|c| c.is_ascii_alphanumeric() || *c == b'_')
}

/// An identifier made of `s`: each character that may not stand in one becomes `_`, one that
/// would start with a digit (or be empty) starts with `in_`, and it is cut to the length limit
/// (a crossing wire `tex.rgb` becomes the property `tex_rgb`).
pub fn to_identifier(s: &str) -> String {
    let s: String = s
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    let s = if s.is_empty() || s.starts_with(|c: char| c.is_ascii_digit()) {
        format!("in_{s}")
    } else {
        s
    };
    s.chars().take(crate::limits::IDENTIFIER_LEN).collect()
}

/// The allowed word nearest to a typo, if it is close enough to suggest.
pub fn closest<'a>(word: &str, candidates: &[&'a str]) -> Option<&'a str> {
    candidates
        .iter()
        .map(|c| (edit_distance(word, c), *c))
        .filter(|(d, c)| *d <= 2.max(c.len() / 3))
        .min()
        .map(|(_, c)| c)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1];
        for (j, cb) in b.iter().enumerate() {
            cur.push(
                (prev[j] + usize::from(ca != *cb))
                    .min(prev[j + 1] + 1)
                    .min(cur[j] + 1),
            );
        }
        prev = cur;
    }
    prev[b.len()]
}

/// `key` (at `pointer`) is not one of the `allowed` fields of `what`: the error, with the
/// nearest allowed field and the whole list.
pub fn unknown_field(pointer: &str, key: &str, allowed: &[&str], what: &str) -> Diagnostic {
    let mut d = Diagnostic::error(
        codes::UNKNOWN_FIELD,
        format!("unknown field `{key}` in {what}"),
    )
    .at(pointer)
    .at_key();
    if let Some(best) = closest(key, allowed) {
        d = d.note(format!("did you mean `{best}`?"));
    }
    d.note(format!("expected one of: {}", allowed.join(", ")))
}
