//! The module dependency direction inside `matgraph-graph`, checked on the source: each module
//! may use only modules listed before it in [`LAYERS`], so no import circle can form among the
//! document, the catalog, lowering and checking (there were four: format <-> catalog, catalog
//! <-> lower, lower -> format, format -> catalog -> source -> format).
//!
//! The document knows no node kinds (it is pure data), the IR and its builder know no documents
//! and no node kinds, the catalog builds IR from checked nodes, and the checker reads all of
//! them. A change that needs an upward import is a change of design: move the item down
//! instead (as `NodeCtx` moved from `ir/lower.rs` into the catalog).

use std::path::{Path, PathBuf};

/// Modules from the bottom up, with the files (or folders) under `src/` that are them.
const LAYERS: &[(&str, &[&str])] = &[
    ("types", &["types.rs"]),
    ("limits", &["document/limits.rs"]),
    ("json", &["document/json.rs"]),
    ("diag", &["diag.rs", "diag/"]),
    ("ident", &["document/ident.rs"]),
    ("source", &["document/source.rs"]),
    ("format", &["document/format/"]),
    ("files", &["document/files.rs"]),
    ("ir", &["ir/mod.rs"]),
    // What is known of IR values (ranges, unit length): the builder's side table.
    ("facts", &["ir/facts.rs"]),
    // The crate root's plain data about the IR (`Roots`, `SurfaceRoots`, `Lighting`, `Blend`,
    // `Narrowing`): handles and types only.
    ("roots", &[]),
    ("eval", &["ir/eval.rs"]),
    ("lower", &["ir/lower.rs"]),
    // A pass over a finished module, replayed through the builder.
    ("factor", &["ir/factor.rs"]),
    // `"precision": "auto"`: a bound over a finished module and its retyped form.
    ("precision", &["ir/precision.rs"]),
    ("catalog", &["check/catalog/"]),
    ("check", &["check/"]),
    // The editing model reads the document, the catalog and the checker; nothing reads it.
    ("edit", &["edit/"]),
];

/// What a `crate::NAME` path names, for the names at the crate root.
fn module_of(name: &str) -> Option<&'static str> {
    Some(match name {
        "Roots" | "SurfaceRoots" | "Lighting" | "Blend" | "Narrowing" | "AutoChoice"
        | "Candidate" | "LightKind" | "Settings" => "roots",
        "Document" | "PropertyDecl" | "PropertyType" => "format",
        "Handle" => "ir",
        "Elem" | "Type" => "types",
        "Code" | "Diagnostic" | "Diagnostics" | "Severity" => "diag",
        "Material" => "check",
        "document" => return None, // the folder module: its children are named directly
        other => LAYERS.iter().find(|(m, _)| *m == other)?.0,
    })
}

fn rank(module: &str) -> usize {
    LAYERS
        .iter()
        .position(|(m, _)| *m == module)
        .unwrap_or_else(|| panic!("`{module}` is not in LAYERS"))
}

/// The module a source file belongs to (the longest matching entry).
fn owner(rel: &str) -> Option<&'static str> {
    LAYERS
        .iter()
        .flat_map(|(m, paths)| paths.iter().map(move |p| (*m, *p)))
        .filter(|(_, p)| {
            if p.ends_with('/') {
                rel.starts_with(p)
            } else {
                rel == *p
            }
        })
        .max_by_key(|(_, p)| p.len())
        .map(|(m, _)| m)
}

/// Every `crate::NAME` and `crate::{A, B::c}` that a line of code (not a comment) uses.
fn uses(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let code = line.trim_start();
        if code.starts_with("//") {
            continue;
        }
        let mut rest = code;
        while let Some(at) = rest.find("crate::") {
            rest = &rest[at + "crate::".len()..];
            let names: Vec<&str> = if let Some(group) = rest.strip_prefix('{') {
                let end = group.find('}').unwrap_or(group.len());
                group[..end].split(',').collect()
            } else {
                vec![rest]
            };
            for name in names {
                let name: String = name
                    .trim()
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if !name.is_empty() {
                    out.push((n + 1, name));
                }
            }
        }
    }
    out
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("read src/") {
        let path = entry.expect("entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn modules_depend_only_downwards() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut wrong = Vec::new();
    let mut seen = 0;
    for file in &files {
        let rel = file
            .strip_prefix(&src)
            .expect("under src/")
            .to_string_lossy()
            .replace('\\', "/");
        if rel == "lib.rs" || rel == "document/mod.rs" {
            continue; // the crate root and the folder module re-export; they are the top
        }
        let from = owner(&rel).unwrap_or_else(|| panic!("src/{rel} is in no layer of LAYERS"));
        let text = std::fs::read_to_string(file).expect("read source");
        for (line, name) in uses(&text) {
            let Some(to) = module_of(&name) else { continue };
            seen += 1;
            if to != from && rank(to) > rank(from) {
                wrong.push(format!(
                    "src/{rel}:{line}: `{from}` uses `{to}` (crate::{name})"
                ));
            }
        }
    }
    assert!(
        seen > 50,
        "the scan found only {seen} uses: is it reading the sources?"
    );
    assert!(
        wrong.is_empty(),
        "upward uses (a module may use only those before it in LAYERS):\n{}",
        wrong.join("\n")
    );
}

/// The scan itself: it must see single paths, groups and ignore comments, or the test above
/// could pass by reading nothing.
#[test]
fn the_scan_reads_paths_groups_and_skips_comments() {
    let text = "use crate::catalog::{self, NodeDef};\n// crate::check\nuse crate::{Blend, lower::Builder};\nlet x = crate::types::is_i32(1);";
    let got: Vec<String> = uses(text).into_iter().map(|(_, n)| n).collect();
    assert_eq!(got, ["catalog", "Blend", "lower", "types"]);
    assert_eq!(owner("check/catalog/math.rs"), Some("catalog"));
    assert_eq!(owner("check/lower.rs"), Some("check"));
    assert_eq!(owner("document/format/node.rs"), Some("format"));
}
