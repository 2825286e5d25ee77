//! The workspace's import structure, checked on the source.
//!
//! 1. Inside `matgraph-graph`, each module may use only modules listed before it in [`LAYERS`]
//!    (there were four circles: format <-> catalog, catalog <-> lower, lower -> format,
//!    format -> catalog -> source -> format). The document knows no node kinds (it is pure
//!    data), the IR and its builder know no documents and no node kinds, the catalog builds IR
//!    from checked nodes, and the checker reads all of them. A change that needs an upward
//!    import is a change of design: move the item down instead (as `NodeCtx` moved from
//!    `ir/lower.rs` into the catalog).
//! 2. In graph/, codegen/, preview/ and editor/, no two files import each other, directly or
//!    round a longer loop ([`no_file_level_import_circle`]): the layers above are whole folders,
//!    this is every file, through `crate::`, `super::`, `self::` and child-module paths.

use std::collections::HashMap;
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
    // A custom function as the IR carries it (its CPU evaluation is given by a backend).
    ("custom", &["ir/custom.rs"]),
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

// ---------------------------------------------------------------------------------------------
// File-level import circles in graph/, codegen/, preview/ and editor/.
//
// Every `crate::`, `super::` and `self::` path and every bare path through a child module is
// resolved to the file that defines what it names (through `pub use` re-exports, glob ones
// included), giving one edge from the file that writes the path to that file. A folder's root
// file (`lib.rs`, `mod.rs`, or `a.rs` beside `a/`) declares, re-exports and assembles its own
// children: its paths into its own subtree are containment, not imports, and are no edges (its
// children may use what it defines). Every other edge counts, so a circle between siblings, or
// between a file and anything outside its folder, fails. Test code (`#[cfg(test)]` items) is
// not read.

/// One source file: its path under `src/`, its module path and its text with comments, string
/// and character literals and `#[cfg(test)]` items blanked out (lines kept, for line numbers).
struct SourceFile {
    rel: String,
    module: Vec<String>,
    code: String,
}

/// A path written in a file: its segments (`*` for a glob) and its line, and the inline module
/// (`mod dsl { .. }`) it sits in, relative to the file's module.
struct PathUse {
    segs: Vec<String>,
    line: usize,
    inline: Vec<String>,
    /// Written in a `pub use` (a re-export the file offers).
    reexport: bool,
}

/// Replaces comments and the insides of string and character literals with spaces, keeping
/// newlines, so that paths are read from code only.
fn blank_comments_and_strings(text: &str) -> String {
    let c: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let keep_newline = |ch: char| if ch == '\n' { '\n' } else { ' ' };
    let mut i = 0;
    while i < c.len() {
        let ident_before = i > 0 && (c[i - 1].is_alphanumeric() || c[i - 1] == '_');
        if c[i] == '/' && c.get(i + 1) == Some(&'/') {
            while i < c.len() && c[i] != '\n' {
                out.push(' ');
                i += 1;
            }
        } else if c[i] == '/' && c.get(i + 1) == Some(&'*') {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    out.push_str("  ");
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    out.push_str("  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    out.push(keep_newline(c[i]));
                    i += 1;
                }
            }
        } else if !ident_before && (c[i] == 'r' || (c[i] == 'b' && c.get(i + 1) == Some(&'r'))) && {
            let mut j = i + if c[i] == 'b' { 2 } else { 1 };
            while c.get(j) == Some(&'#') {
                j += 1;
            }
            c.get(j) == Some(&'"')
        } {
            // A raw string: r"..", r#".."#, br"..".
            let mut j = i + if c[i] == 'b' { 2 } else { 1 };
            let mut hashes = 0;
            while c[j] == '#' {
                hashes += 1;
                j += 1;
            }
            out.extend(std::iter::repeat_n(' ', j + 1 - i));
            i = j + 1;
            while i < c.len() {
                if c[i] == '"' && (1..=hashes).all(|k| c.get(i + k) == Some(&'#')) {
                    out.extend(std::iter::repeat_n(' ', hashes + 1));
                    i += hashes + 1;
                    break;
                }
                out.push(keep_newline(c[i]));
                i += 1;
            }
        } else if c[i] == '"' {
            out.push(' ');
            i += 1;
            while i < c.len() && c[i] != '"' {
                if c[i] == '\\' {
                    out.push(' ');
                    i += 1;
                }
                if i < c.len() {
                    out.push(keep_newline(c[i]));
                    i += 1;
                }
            }
            out.push(' ');
            i += 1;
        } else if c[i] == '\'' && (c.get(i + 1) == Some(&'\\') || c.get(i + 2) == Some(&'\'')) {
            // A character literal ('x', '\n', '\u{7f}'); otherwise `'` starts a lifetime.
            out.push(' ');
            i += 1;
            while i < c.len() && c[i] != '\'' {
                if c[i] == '\\' {
                    out.push(' ');
                    i += 1;
                }
                out.push(' ');
                i += 1;
            }
            out.push(' ');
            i += 1;
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

/// Blanks every `#[cfg(test)]` item (to its `;` or its closing brace).
fn blank_test_items(code: &str) -> String {
    let mut c: Vec<char> = code.chars().collect();
    let marker: Vec<char> = "#[cfg(test)]".chars().collect();
    let mut i = 0;
    while i + marker.len() <= c.len() {
        if c[i..i + marker.len()] != marker[..] {
            i += 1;
            continue;
        }
        let mut j = i;
        let mut depth = 0usize;
        while j < c.len() {
            match c[j] {
                ';' if depth == 0 => break,
                '{' => depth += 1,
                '}' => {
                    depth = depth.saturating_sub(1);
                    if depth == 0 {
                        break;
                    }
                }
                _ => {}
            }
            j += 1;
        }
        let end = (j + 1).min(c.len());
        for ch in &mut c[i..end] {
            if *ch != '\n' {
                *ch = ' ';
            }
        }
        i = j + 1;
    }
    c.into_iter().collect()
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Ident(String),
    PathSep,
    Open,
    Close,
    Comma,
    Star,
    Semi,
    Other,
}

fn tokens(code: &str) -> Vec<(Tok, usize)> {
    let c: Vec<char> = code.chars().collect();
    let mut out = Vec::new();
    let (mut i, mut line) = (0, 1);
    while i < c.len() {
        let ch = c[i];
        if ch == '\n' {
            line += 1;
            i += 1;
        } else if ch.is_whitespace() {
            i += 1;
        } else if ch.is_alphanumeric() || ch == '_' {
            let start = i;
            while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                i += 1;
            }
            out.push((Tok::Ident(c[start..i].iter().collect()), line));
        } else if ch == ':' && c.get(i + 1) == Some(&':') {
            out.push((Tok::PathSep, line));
            i += 2;
        } else {
            out.push((
                match ch {
                    '{' => Tok::Open,
                    '}' => Tok::Close,
                    ',' => Tok::Comma,
                    '*' => Tok::Star,
                    ';' => Tok::Semi,
                    _ => Tok::Other,
                },
                line,
            ));
            i += 1;
        }
    }
    out
}

/// Parses the path tree starting at `toks[*at]` (an identifier followed by `::`): its leaves.
/// A group's `self` is the group's prefix; `x as y` keeps `x`.
fn path_tree(
    toks: &[(Tok, usize)],
    at: &mut usize,
    prefix: Vec<String>,
    out: &mut Vec<Vec<String>>,
) {
    let mut segs = prefix;
    loop {
        match toks.get(*at).map(|t| &t.0) {
            Some(Tok::Ident(s)) => {
                if s != "self" || segs.is_empty() {
                    segs.push(s.clone());
                }
                *at += 1;
            }
            Some(Tok::Star) => {
                segs.push("*".to_owned());
                *at += 1;
                out.push(segs);
                return;
            }
            Some(Tok::Open) => {
                *at += 1;
                loop {
                    match toks.get(*at).map(|t| &t.0) {
                        Some(Tok::Close) => {
                            *at += 1;
                            return;
                        }
                        Some(Tok::Comma) => *at += 1,
                        None => return,
                        _ => path_tree(toks, at, segs.clone(), out),
                    }
                }
            }
            _ => {
                out.push(segs);
                return;
            }
        }
        if toks.get(*at).map(|t| &t.0) == Some(&Tok::PathSep) {
            *at += 1;
        } else {
            // `x as y`: the path is `x`.
            out.push(segs);
            return;
        }
    }
}

/// Every path of `code` that starts with an identifier followed by `::`, and every `use`'s paths,
/// with the inline module they are written in.
fn path_uses(code: &str) -> (Vec<PathUse>, Vec<Vec<String>>) {
    let toks = tokens(code);
    let mut uses = Vec::new();
    let mut inline_mods = Vec::new();
    let mut stack: Vec<(String, usize)> = Vec::new();
    let mut depth = 0usize;
    let mut at = 0;
    while at < toks.len() {
        let (tok, line) = &toks[at];
        let prev = at.checked_sub(1).map(|p| &toks[p].0);
        let ident = |k: usize, w: &str| matches!(toks.get(k), Some((Tok::Ident(s), _)) if s == w);
        match tok {
            Tok::Ident(m) if m == "mod" => {
                if let (Some((Tok::Ident(name), _)), Some((Tok::Open, _))) =
                    (toks.get(at + 1), toks.get(at + 2))
                {
                    stack.push((name.clone(), depth));
                    depth += 1;
                    inline_mods.push(stack.iter().map(|(n, _)| n.clone()).collect());
                    at += 3;
                    continue;
                }
                at += 1;
            }
            Tok::Ident(_)
                if prev != Some(&Tok::PathSep)
                    && (ident(at, "use")
                        || toks.get(at + 1).map(|t| &t.0) == Some(&Tok::PathSep)) =>
            {
                let is_use = ident(at, "use");
                let reexport = is_use
                    && at
                        .checked_sub(1)
                        .is_some_and(|p| ident(p, "pub") || toks[p].0 == Tok::Other);
                if is_use {
                    at += 1;
                }
                let mut leaves = Vec::new();
                path_tree(&toks, &mut at, Vec::new(), &mut leaves);
                for segs in leaves {
                    uses.push(PathUse {
                        segs,
                        line: *line,
                        inline: stack.iter().map(|(n, _)| n.clone()).collect(),
                        reexport,
                    });
                }
            }
            Tok::Open => {
                depth += 1;
                at += 1;
            }
            Tok::Close => {
                depth = depth.saturating_sub(1);
                if stack.last().is_some_and(|(_, d)| *d == depth) {
                    stack.pop();
                }
                at += 1;
            }
            _ => at += 1,
        }
    }
    (uses, inline_mods)
}

/// The module path of a file under `src/`.
fn module_path(rel: &str) -> Vec<String> {
    let stem = rel.strip_suffix(".rs").unwrap_or(rel);
    let mut parts: Vec<String> = stem.split('/').map(str::to_owned).collect();
    if matches!(
        parts.last().map(String::as_str),
        Some("lib" | "main" | "mod")
    ) {
        parts.pop();
    }
    parts
}

/// A crate's files, their import edges and the circles among them.
struct FileGraph {
    files: Vec<SourceFile>,
    /// `(from, to, line)`: file `from` names something of file `to` on `line`.
    edges: Vec<(usize, usize, usize)>,
}

impl FileGraph {
    /// Reads `(path under src/, text)` pairs.
    fn new(sources: &[(String, String)]) -> FileGraph {
        let files: Vec<SourceFile> = sources
            .iter()
            .map(|(rel, text)| SourceFile {
                rel: rel.clone(),
                module: module_path(rel),
                code: blank_test_items(&blank_comments_and_strings(text)),
            })
            .collect();
        let parsed: Vec<(Vec<PathUse>, Vec<Vec<String>>)> =
            files.iter().map(|f| path_uses(&f.code)).collect();
        // Every module path (files and their inline modules) and the file that holds it.
        let mut modules: HashMap<Vec<String>, usize> = HashMap::new();
        for (i, f) in files.iter().enumerate() {
            modules.insert(f.module.clone(), i);
            for inline in &parsed[i].1 {
                modules.insert([f.module.clone(), inline.clone()].concat(), i);
            }
        }
        let cx = Resolver {
            files: &files,
            parsed: &parsed,
            modules: &modules,
        };
        let mut edges = Vec::new();
        for (i, f) in files.iter().enumerate() {
            for u in &parsed[i].0 {
                let here = [f.module.clone(), u.inline.clone()].concat();
                let Some(to) = cx.resolve(&here, &u.segs, 0) else {
                    continue;
                };
                let root_of_own_subtree =
                    files[to].module.starts_with(&f.module) && is_folder_root(&f.rel, &files);
                if to != i && !root_of_own_subtree {
                    edges.push((i, to, u.line));
                }
            }
        }
        FileGraph { files, edges }
    }

    /// The circles: each strongly connected set of two or more files, with its edges.
    fn circles(&self) -> Vec<Vec<String>> {
        let n = self.files.len();
        let mut adjacent = vec![Vec::new(); n];
        for &(a, b, _) in &self.edges {
            adjacent[a].push(b);
        }
        // Tarjan's algorithm, iteratively.
        let (mut index, mut low) = (vec![usize::MAX; n], vec![0; n]);
        let (mut on_stack, mut stack, mut next) = (vec![false; n], Vec::new(), 0);
        let mut components = Vec::new();
        for root in 0..n {
            if index[root] != usize::MAX {
                continue;
            }
            let mut work = vec![(root, 0usize)];
            while let Some(&mut (v, ref mut k)) = work.last_mut() {
                if *k == 0 {
                    index[v] = next;
                    low[v] = next;
                    next += 1;
                    stack.push(v);
                    on_stack[v] = true;
                }
                if let Some(&w) = adjacent[v].get(*k) {
                    *k += 1;
                    if index[w] == usize::MAX {
                        work.push((w, 0));
                    } else if on_stack[w] {
                        low[v] = low[v].min(index[w]);
                    }
                    continue;
                }
                work.pop();
                if let Some(&(parent, _)) = work.last() {
                    low[parent] = low[parent].min(low[v]);
                }
                if low[v] == index[v] {
                    let mut component = Vec::new();
                    while let Some(w) = stack.pop() {
                        on_stack[w] = false;
                        component.push(w);
                        if w == v {
                            break;
                        }
                    }
                    if component.len() > 1 {
                        components.push(component);
                    }
                }
            }
        }
        components
            .into_iter()
            .map(|c| {
                let mut lines: Vec<String> = self
                    .edges
                    .iter()
                    .filter(|(a, b, _)| c.contains(a) && c.contains(b))
                    .map(|&(a, b, line)| {
                        format!(
                            "src/{}:{line} -> src/{}",
                            self.files[a].rel, self.files[b].rel
                        )
                    })
                    .collect();
                lines.sort();
                lines.dedup();
                lines
            })
            .collect()
    }
}

/// `lib.rs`, a `mod.rs`, or `a.rs` with an `a/` folder beside it.
fn is_folder_root(rel: &str, files: &[SourceFile]) -> bool {
    if rel == "lib.rs" || rel == "main.rs" || rel.ends_with("/mod.rs") {
        return true;
    }
    let folder = format!("{}/", rel.trim_end_matches(".rs"));
    files.iter().any(|f| f.rel.starts_with(&folder))
}

struct Resolver<'a> {
    files: &'a [SourceFile],
    parsed: &'a [(Vec<PathUse>, Vec<Vec<String>>)],
    modules: &'a HashMap<Vec<String>, usize>,
}

impl Resolver<'_> {
    /// The file that defines what `segs`, written in module `here`, names; `None` for paths
    /// outside the crate (`std::`, other crates, local enum variants).
    fn resolve(&self, here: &[String], segs: &[String], hops: usize) -> Option<usize> {
        let first = segs.first()?;
        let (mut base, rest): (Vec<String>, &[String]) = match first.as_str() {
            "crate" => (Vec::new(), &segs[1..]),
            "self" => (here.to_vec(), &segs[1..]),
            "super" => {
                let mut base = here.to_vec();
                let mut k = 0;
                while segs.get(k).map(String::as_str) == Some("super") {
                    base.pop();
                    k += 1;
                }
                (base, &segs[k..])
            }
            child => {
                let mut own = here.to_vec();
                own.push(child.to_owned());
                if !self.modules.contains_key(&own) {
                    return None;
                }
                (here.to_vec(), segs)
            }
        };
        let mut k = 0;
        while let Some(seg) = rest.get(k) {
            let mut deeper = base.clone();
            deeper.push(seg.clone());
            if !self.modules.contains_key(&deeper) {
                break;
            }
            base = deeper;
            k += 1;
        }
        let file = *self.modules.get(&base)?;
        match rest.get(k) {
            Some(name) if name != "*" && hops < 8 => {
                Some(self.reexported(file, name, hops).unwrap_or(file))
            }
            _ => Some(file),
        }
    }

    /// Where `name`, offered by `file` through a `pub use`, is defined.
    fn reexported(&self, file: usize, name: &str, hops: usize) -> Option<usize> {
        let module = &self.files[file].module;
        let uses = self.parsed[file].0.iter().filter(|u| u.reexport);
        let explicit = uses
            .clone()
            .find(|u| u.segs.last().map(String::as_str) == Some(name));
        if let Some(u) = explicit {
            let here = [module.clone(), u.inline.clone()].concat();
            return self.resolve(&here, &u.segs, hops + 1);
        }
        for u in uses.filter(|u| u.segs.last().map(String::as_str) == Some("*")) {
            let here = [module.clone(), u.inline.clone()].concat();
            let target = self.resolve(&here, &u.segs[..u.segs.len() - 1], hops + 1)?;
            if defines(&self.files[target].code, name) {
                return Some(target);
            }
        }
        None
    }
}

/// Whether `code` defines an item called `name`.
fn defines(code: &str, name: &str) -> bool {
    let toks = tokens(code);
    toks.windows(2).any(|w| {
        matches!(&w[0].0, Tok::Ident(k) if ["struct", "enum", "fn", "const", "static", "type", "trait", "union", "mod"].contains(&k.as_str()))
            && w[1].0 == Tok::Ident(name.to_owned())
    })
}

fn crate_sources(dir: &Path) -> Vec<(String, String)> {
    let mut paths = Vec::new();
    rust_files(dir, &mut paths);
    paths.sort();
    paths
        .into_iter()
        .map(|p| {
            let rel = p
                .strip_prefix(dir)
                .expect("under src/")
                .to_string_lossy()
                .replace('\\', "/");
            let text = std::fs::read_to_string(&p).expect("read source");
            (rel, text)
        })
        .collect()
}

#[test]
fn no_file_level_import_circle() {
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the workspace");
    let mut found = Vec::new();
    for krate in ["graph", "codegen", "preview", "editor"] {
        let graph = FileGraph::new(&crate_sources(&workspace.join(krate).join("src")));
        assert!(
            graph.edges.len() >= graph.files.len(),
            "{krate}: only {} edges among {} files: is the scan reading the sources?",
            graph.edges.len(),
            graph.files.len()
        );
        for circle in graph.circles() {
            found.push(format!("{krate}:\n  {}", circle.join("\n  ")));
        }
    }
    assert!(
        found.is_empty(),
        "file-level import circles (move the shared item into a file both may use):\n{}",
        found.join("\n")
    );
}

/// The checker on a made-up crate: a circle through `super::` and a re-export is found, a
/// folder root using its children is not one, and paths in comments, strings and test modules
/// are not read.
#[test]
fn the_file_check_finds_a_made_up_circle() {
    let src = |files: &[(&str, &str)]| -> Vec<(String, String)> {
        files
            .iter()
            .map(|(p, t)| (p.to_string(), t.to_string()))
            .collect()
    };
    let crate_with_circle = src(&[
        (
            "lib.rs",
            "pub mod a;\npub mod shapes;\npub use shapes::Circle;\n",
        ),
        ("a.rs", "use crate::Circle;\npub struct Radius;\n"),
        ("shapes/mod.rs", "mod round;\npub use round::Circle;\n"),
        (
            "shapes/round.rs",
            "pub struct Circle;\nfn r() -> super::super::a::Radius { todo!() }\n",
        ),
    ]);
    let circles = FileGraph::new(&crate_with_circle).circles();
    assert_eq!(
        circles,
        [[
            "src/a.rs:1 -> src/shapes/round.rs",
            "src/shapes/round.rs:2 -> src/a.rs"
        ]]
    );

    let no_circle = src(&[
        (
            "lib.rs",
            "pub mod a;\npub mod b;\npub struct Shared;\nfn f() { a::A; b::B; }\n",
        ),
        (
            "a.rs",
            "use crate::Shared;\n// crate::b::B\nconst S: &str = \"crate::b::B\";\npub struct A;\n#[cfg(test)]\nmod tests { use crate::b::B; }\n",
        ),
        ("b.rs", "use super::{Shared, a::A};\npub struct B;\n"),
    ]);
    let graph = FileGraph::new(&no_circle);
    assert!(graph.circles().is_empty(), "{:?}", graph.circles());
    let named =
        |e: &(usize, usize, usize)| (graph.files[e.0].rel.as_str(), graph.files[e.1].rel.as_str());
    let mut edges: Vec<_> = graph.edges.iter().map(named).collect();
    edges.sort();
    edges.dedup();
    assert_eq!(
        edges,
        [("a.rs", "lib.rs"), ("b.rs", "a.rs"), ("b.rs", "lib.rs")]
    );
}
