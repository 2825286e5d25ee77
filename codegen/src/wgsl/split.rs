//! Long stages split into functions.
//!
//! naga's WGSL front end types a function's expressions with a typifier that, for each new
//! expression, walks the function's arena from its start (`Typifier::grow` skips the resolved
//! prefix one item at a time), so parsing one function of n expressions costs O(n^2): a
//! 100k-node material took seconds in the parser alone. A stage with more than
//! [`SPLIT_LOCALS`] locals is therefore written as parts, `fn fs_part_0(v: Varyings)`, ...,
//! each holding at most that many locals, called in order by the entry point. A local that a
//! later part (or the entry point's tail) reads becomes a module-scope `var<private>` assigned
//! where its `let` was; every other local stays a `let` of its part. Each part's arena is then
//! bounded, and parsing is linear in the material. Materials of ordinary size (every example)
//! are not split and read as before.

use super::Line;
use std::collections::HashMap;
use std::fmt::Write;

/// The most locals a stage function holds before the stage is split.
pub const SPLIT_LOCALS: usize = 256;

/// A stage's code: private variables and part functions (module scope), the entry point's
/// body before its tail, and the tail with shared locals renamed.
pub(super) struct StageCode {
    pub privates: String,
    pub functions: String,
    pub entry: String,
    pub tail: String,
}

/// Writes `lines` as the entry point's `let`s or, past `split_at` lines, as part functions
/// named `{prefix}_part_{k}` taking `param` (passed as `arg`).
pub(super) fn stage_body(
    lines: &[Line],
    tail: &str,
    prefix: &str,
    param: &str,
    arg: &str,
    split_at: usize,
) -> StageCode {
    let split_at = split_at.max(1);
    if lines.len() <= split_at {
        let mut entry = String::new();
        for l in lines {
            let _ = writeln!(entry, "    let {} = {};", l.name, l.expr);
        }
        return StageCode {
            privates: String::new(),
            functions: String::new(),
            entry,
            tail: tail.to_owned(),
        };
    }
    // A local read outside its part (local j is in part j / split_at) is shared.
    let index: HashMap<&str, usize> = lines
        .iter()
        .enumerate()
        .map(|(i, l)| (l.name.as_str(), i))
        .collect();
    let mut shared = vec![false; lines.len()];
    for (i, l) in lines.iter().enumerate() {
        for word in identifiers(&l.expr) {
            if let Some(&j) = index.get(word)
                && j / split_at != i / split_at
            {
                shared[j] = true;
            }
        }
    }
    for word in identifiers(tail) {
        if let Some(&j) = index.get(word) {
            shared[j] = true;
        }
    }

    // Both stages may compute the same local: a private variable takes its stage's prefix
    // (`fs_n_tint_out`), so the two never clash at module scope.
    let renamed: HashMap<&str, String> = lines
        .iter()
        .zip(&shared)
        .filter(|(_, s)| **s)
        .map(|(l, _)| (l.name.as_str(), format!("{prefix}_{}", l.name)))
        .collect();
    let rename = |text: &str| rename_identifiers(text, &renamed);
    let mut privates = String::from("\n");
    let mut functions = String::new();
    let mut entry = String::new();
    for (k, chunk) in lines.chunks(split_at).enumerate() {
        let name = format!("{prefix}_part_{k}");
        let _ = writeln!(functions, "\nfn {name}({param}) {{");
        for (i, l) in chunk.iter().enumerate() {
            let expr = rename(&l.expr);
            if shared[k * split_at + i] {
                let name = &renamed[l.name.as_str()];
                let _ = writeln!(privates, "var<private> {name}: {};", l.ty);
                let _ = writeln!(functions, "    {name} = {expr};");
            } else {
                let _ = writeln!(functions, "    let {} = {expr};", l.name);
            }
        }
        functions.push_str("}\n");
        let _ = writeln!(entry, "    {name}({arg});");
    }
    StageCode {
        privates,
        functions,
        entry,
        tail: rename(tail),
    }
}

/// `text` with each identifier found in `names` replaced by its new name.
fn rename_identifiers(text: &str, names: &HashMap<&str, String>) -> String {
    let mut out = String::with_capacity(text.len());
    let mut last = 0;
    for word in identifiers(text) {
        // `identifiers` yields subslices of `text`: their offsets locate them.
        let start = word.as_ptr() as usize - text.as_ptr() as usize;
        if let Some(new) = names.get(word) {
            out.push_str(&text[last..start]);
            out.push_str(new);
            last = start + word.len();
        }
    }
    out.push_str(&text[last..]);
    out
}

/// The identifiers in a WGSL expression (member names after `.` included; callers look them up
/// among the locals, whose `n_` / `in_` prefixes no member or built-in has).
fn identifiers(text: &str) -> impl Iterator<Item = &str> {
    let b = text.as_bytes();
    let mut i = 0;
    std::iter::from_fn(move || {
        while i < b.len() {
            let c = b[i];
            if c.is_ascii_alphabetic() || c == b'_' {
                let start = i;
                while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                    i += 1;
                }
                return Some(&text[start..i]);
            }
            if c.is_ascii_digit() {
                // A number, suffix included (`0.5f`, `1e-3h`): not an identifier.
                while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'.') {
                    i += 1;
                }
                continue;
            }
            i += 1;
        }
        None
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(name: &str, expr: &str) -> Line {
        Line {
            name: name.into(),
            ty: "f32".into(),
            expr: expr.into(),
        }
    }

    #[test]
    fn identifiers_skip_numbers_and_punctuation() {
        let ids: Vec<&str> = identifiers("mg_pow(n_a_out, 0.5f) + v.uv0.x * 1e-3f").collect();
        assert_eq!(ids, ["mg_pow", "n_a_out", "v", "uv0", "x"]);
    }

    #[test]
    fn short_stages_are_lets_of_the_entry_point() {
        let lines = [line("n_a", "scene.time.x"), line("n_b", "n_a * 2.0f")];
        let c = stage_body(&lines, "    return n_b;\n", "fs", "v: Varyings", "v", 2);
        assert_eq!(
            c.entry,
            "    let n_a = scene.time.x;\n    let n_b = n_a * 2.0f;\n"
        );
        assert!(c.privates.is_empty() && c.functions.is_empty());
    }

    #[test]
    fn only_locals_read_across_parts_are_private() {
        let lines = [
            line("n_a", "scene.time.x"),
            line("n_b", "n_a * 2.0f"),
            line("n_c", "n_b + n_a"),
            line("n_d", "sin(n_c)"),
        ];
        let c = stage_body(&lines, "    return n_d;\n", "fs", "v: Varyings", "v", 2);
        // n_a and n_b are read by part 1, n_d by the tail; n_c stays a let of part 1.
        assert_eq!(
            c.privates,
            "\nvar<private> fs_n_a: f32;\nvar<private> fs_n_b: f32;\nvar<private> fs_n_d: f32;\n"
        );
        assert_eq!(
            c.functions,
            "\nfn fs_part_0(v: Varyings) {\n    fs_n_a = scene.time.x;\n    fs_n_b = fs_n_a * 2.0f;\n}\n\
             \nfn fs_part_1(v: Varyings) {\n    let n_c = fs_n_b + fs_n_a;\n    fs_n_d = sin(n_c);\n}\n"
        );
        assert_eq!(c.entry, "    fs_part_0(v);\n    fs_part_1(v);\n");
        assert_eq!(c.tail, "    return fs_n_d;\n");
    }
}
