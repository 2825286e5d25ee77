//! Materials as a build step: compile a folder of materials from a build script.
//!
//! ```no_run
//! // build.rs
//! fn main() -> Result<(), matgraph_codegen::build::BuildError> {
//!     matgraph_codegen::build::compile_dir("materials")?;
//!     Ok(())
//! }
//! ```
//!
//! For every `*.json` directly in the folder (sorted, compiled in parallel; hidden files and
//! `*.layout.json` reports are not materials), [`compile_dir`]
//! writes into `$OUT_DIR`:
//! - `<stem>.wgsl`: the module, validated by naga;
//! - `<stem>.layout.json`: the layout report (`matgraph build --layout`);
//! - `<stem>.rs`: the typed uniform struct and bindings ([`crate::rust`]);
//!
//! and `matgraph_materials.rs`, which declares one module per material
//! (`pub mod brick { include!("brick.rs"); }`, module names in snake case) plus an `ALL` table,
//! so that the crate writes `include!(concat!(env!("OUT_DIR"), "/matgraph_materials.rs"));` and
//! uses `brick::WGSL`, `brick::MaterialUniforms`, `brick::t__MainTex`.
//!
//! It prints `cargo:rerun-if-changed` for the folder and each file, and `cargo:warning` for each
//! warning. On any error it returns a [`BuildError`] whose `Display` (and `Debug`, which is what
//! `unwrap` and `main` returning `Err` print) is the rustc-style diagnostics, naming the file.
//! Outputs are replaced atomically, only when their contents change, and a material that fails
//! leaves its old outputs alone.

use crate::{Options, build_at as compile_text};
use matgraph_graph::Diagnostics;
use std::fmt;
use std::path::{Path, PathBuf};

/// The index file written beside the outputs.
pub const INDEX: &str = "matgraph_materials.rs";

/// The files written for one material.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Outputs {
    pub wgsl: PathBuf,
    pub layout: PathBuf,
    pub rust: PathBuf,
}

/// One material's compilation.
#[derive(Clone, Debug)]
pub struct FileResult {
    pub source: PathBuf,
    /// The file stem: the outputs' base name.
    pub stem: String,
    /// The Rust module name in the index.
    pub module: String,
    /// The material text (empty when it could not be read).
    pub text: String,
    pub diagnostics: Diagnostics,
    /// Why the file could not be read or an output not written.
    pub io_error: Option<String>,
    /// The outputs, when the material compiled and they were written.
    pub outputs: Option<Outputs>,
    /// The subgraph files the material read (spec section 10): a change to one rebuilds it.
    pub subgraphs: Vec<PathBuf>,
}

impl FileResult {
    pub fn ok(&self) -> bool {
        self.outputs.is_some()
    }

    /// The diagnostics rustc-style (plain text, or with ANSI colours), naming the file, then the
    /// I/O error if any.
    pub fn render(&self, color: bool) -> String {
        let name = self.source.display().to_string();
        let mut s = self.diagnostics.render_with(&name, &self.text, color);
        if let Some(e) = &self.io_error {
            s.push_str(&format!("error: {e}\n"));
        }
        s
    }

    /// One line per warning: `file:line:column: warning[code]: message`.
    pub fn warning_lines(&self) -> Vec<String> {
        // All positions in one pass over the text (one scan per warning is quadratic).
        let warnings: Vec<_> = self.diagnostics.warnings().collect();
        let starts: Vec<usize> = warnings.iter().map(|d| d.span.map_or(0, |s| s.0)).collect();
        let positions = matgraph_graph::json::line_cols(&self.text, &starts);
        warnings
            .iter()
            .zip(positions)
            .map(|(d, at)| {
                let (line, col) = d.span.map_or((0, 0), |_| at);
                format!(
                    "{}:{line}:{col}: warning[{}]: {}",
                    self.source.display(),
                    d.code,
                    d.message.replace(['\n', '\r'], " ")
                )
            })
            .collect()
    }
}

/// What [`compile_dir_to`] did.
#[derive(Clone, Debug)]
pub struct Summary {
    pub files: Vec<FileResult>,
    /// The index of modules (`matgraph_materials.rs`).
    pub index: PathBuf,
    /// The folder and each material file: what a build script reruns on.
    pub rerun_if_changed: Vec<PathBuf>,
}

/// A failed build: every problem, rendered rustc-style.
pub struct BuildError {
    pub dir: PathBuf,
    /// The failing files' diagnostics (or I/O errors), rendered, each naming its file.
    pub problems: Vec<String>,
    /// How many materials failed, of how many.
    pub failed: usize,
    pub total: usize,
    /// The subgraph files the materials read or name: a build script reruns when one changes.
    pub subgraphs: Vec<PathBuf>,
}

impl fmt::Display for BuildError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for p in &self.problems {
            f.write_str(p)?;
            if !p.ends_with('\n') {
                f.write_str("\n")?;
            }
        }
        if self.total > 0 {
            write!(
                f,
                "error: matgraph could not compile {} of {} material{} in `{}`",
                self.failed,
                self.total,
                if self.total == 1 { "" } else { "s" },
                self.dir.display()
            )
        } else {
            write!(
                f,
                "error: matgraph could not build the materials in `{}`",
                self.dir.display()
            )
        }
    }
}

/// The same text as `Display`, so that `unwrap()`, `expect()` and `main` returning `Err` show
/// the diagnostics as they are.
impl fmt::Debug for BuildError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "\n{self}")
    }
}

impl std::error::Error for BuildError {}

impl BuildError {
    fn io(dir: &Path, message: String) -> BuildError {
        BuildError {
            dir: dir.to_owned(),
            problems: vec![format!("error: {message}\n")],
            failed: 0,
            total: 0,
            subgraphs: Vec::new(),
        }
    }
}

/// Compiles every `*.json` in `dir` into `$OUT_DIR` (see the module documentation) and prints
/// the `cargo:` lines a build script needs.
pub fn compile_dir(dir: impl AsRef<Path>) -> Result<Summary, BuildError> {
    compile_dir_with(dir, &Options::default())
}

/// [`compile_dir`] with code generation options.
pub fn compile_dir_with(dir: impl AsRef<Path>, options: &Options) -> Result<Summary, BuildError> {
    let dir = dir.as_ref();
    let Some(out_dir) = std::env::var_os("OUT_DIR") else {
        return Err(BuildError::io(
            dir,
            "OUT_DIR is not set: compile_dir runs in a build script (use compile_dir_to elsewhere)"
                .into(),
        ));
    };
    // Rerun on any change to the folder (a file added or removed) or to a material, even when
    // this build fails: fixing the file must trigger the next build.
    println!("cargo:rerun-if-changed={}", dir.display());
    if let Ok(files) = materials_in(dir) {
        for f in &files {
            println!("cargo:rerun-if-changed={}", f.display());
        }
    }
    let summary = compile_dir_to_with(dir, Path::new(&out_dir), options);
    let subgraphs = match &summary {
        Ok(s) => s
            .files
            .iter()
            .flat_map(|f| &f.subgraphs)
            .collect::<Vec<_>>(),
        Err(e) => e.subgraphs.iter().collect(),
    };
    let mut printed = Vec::new();
    for f in subgraphs {
        if !printed.contains(&f) {
            println!("cargo:rerun-if-changed={}", f.display());
            printed.push(f);
        }
    }
    let summary = summary?;
    for f in &summary.files {
        for line in f.warning_lines() {
            println!("cargo:warning={line}");
        }
    }
    Ok(summary)
}

/// Compiles every `*.json` in `dir` into `out_dir`; prints nothing.
pub fn compile_dir_to(
    dir: impl AsRef<Path>,
    out_dir: impl AsRef<Path>,
) -> Result<Summary, BuildError> {
    compile_dir_to_with(dir, out_dir, &Options::default())
}

/// [`compile_dir_to`] with code generation options.
pub fn compile_dir_to_with(
    dir: impl AsRef<Path>,
    out_dir: impl AsRef<Path>,
    options: &Options,
) -> Result<Summary, BuildError> {
    let (dir, out_dir) = (dir.as_ref(), out_dir.as_ref());
    let files = materials_in(dir)
        .map_err(|e| BuildError::io(dir, format!("cannot read `{}`: {e}", dir.display())))?;
    std::fs::create_dir_all(out_dir)
        .map_err(|e| BuildError::io(dir, format!("cannot create `{}`: {e}", out_dir.display())))?;
    let mut results = compile_files(&files, out_dir, options);
    let mut problems = Vec::new();
    // Two files whose module names clash (`a-b.json`, `a_b.json`), or a material named like the
    // index, cannot both be included.
    let index_stem = INDEX.trim_end_matches(".rs");
    for i in 0..results.len() {
        let clash = results[..i]
            .iter()
            .find(|r| r.module == results[i].module)
            .map(|r| r.source.display().to_string());
        if let Some(other) = clash {
            results[i].io_error = Some(format!(
                "`{}` and `{other}` both become the Rust module `{}`: rename one",
                results[i].source.display(),
                results[i].module
            ));
        } else if results[i].stem == index_stem {
            results[i].io_error = Some(format!(
                "`{}` is named like matgraph's index file `{INDEX}`: rename it",
                results[i].source.display()
            ));
        }
    }
    let mut failed = 0;
    for r in &results {
        if !r.ok() || r.io_error.is_some() {
            failed += 1;
            problems.push(r.render(false));
        }
    }
    if failed > 0 {
        return Err(BuildError {
            dir: dir.to_owned(),
            problems,
            failed,
            total: results.len(),
            subgraphs: results.iter().flat_map(|r| r.subgraphs.clone()).collect(),
        });
    }
    let index = out_dir.join(INDEX);
    write_if_changed(&index, index_source(dir, &results).as_bytes())
        .map_err(|e| BuildError::io(dir, format!("cannot write `{}`: {e}", index.display())))?;
    let mut rerun = vec![dir.to_owned()];
    rerun.extend(results.iter().map(|r| r.source.clone()));
    for f in results.iter().flat_map(|r| &r.subgraphs) {
        if !rerun.contains(f) {
            rerun.push(f.clone());
        }
    }
    Ok(Summary {
        files: results,
        index,
        rerun_if_changed: rerun,
    })
}

/// The material files directly in `dir` ([`is_material_file`]), sorted.
pub fn materials_in(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir)? {
        let path = entry?.path();
        if is_material_file(&path) && path.is_file() {
            files.push(path);
        }
    }
    files.sort();
    Ok(files)
}

/// A `*.json` file that is not a layout report (`*.layout.json`, an output of this module).
pub fn is_material_file(path: &Path) -> bool {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy())
        .unwrap_or_default();
    name.ends_with(".json") && !name.ends_with(".layout.json") && !name.starts_with('.')
}

/// Compiles `files` into `out_dir` in parallel (one thread per core); results in input order.
pub fn compile_files(files: &[PathBuf], out_dir: &Path, options: &Options) -> Vec<FileResult> {
    let workers = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(files.len())
        .max(1);
    let next = std::sync::atomic::AtomicUsize::new(0);
    let mut results: Vec<Option<FileResult>> = vec![None; files.len()];
    std::thread::scope(|s| {
        let handles: Vec<_> = (0..workers)
            .map(|_| {
                s.spawn(|| {
                    let mut done = Vec::new();
                    loop {
                        let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some(f) = files.get(i) else { break };
                        done.push((i, compile_file(f, out_dir, options)));
                    }
                    done
                })
            })
            .collect();
        for h in handles {
            for (i, r) in h.join().expect("a compile worker panicked") {
                results[i] = Some(r);
            }
        }
    });
    results
        .into_iter()
        .map(|r| r.expect("every file compiled"))
        .collect()
}

/// Compiles one material and, when it has no errors, writes its outputs into `out_dir`.
pub fn compile_file(source: &Path, out_dir: &Path, options: &Options) -> FileResult {
    let stem = source
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut result = FileResult {
        source: source.to_owned(),
        module: module_name(&stem),
        stem,
        text: String::new(),
        diagnostics: Diagnostics::default(),
        io_error: None,
        outputs: None,
        subgraphs: Vec::new(),
    };
    let bytes = match std::fs::read(source) {
        Ok(b) => b,
        Err(e) => {
            result.io_error = Some(format!("cannot read `{}`: {e}", source.display()));
            return result;
        }
    };
    result.text = match matgraph_graph::decode_text(bytes) {
        Ok(t) => t,
        Err(e) => {
            result.io_error = Some(format!(
                "`{}` is not UTF-8 text (invalid byte at offset {})",
                source.display(),
                e.utf8_error().valid_up_to()
            ));
            return result;
        }
    };
    let place = matgraph_graph::check::Place::file(source);
    let (built, diags) = compile_text(&result.text, &place, options);
    result.diagnostics = diags;
    let Some((material, shader)) = built else {
        result.subgraphs = subgraphs_named(&result.text, source);
        return result;
    };
    result.subgraphs = material.files().to_vec();
    // Texture defaults that name files: warn when one cannot be opened (the pixels are the
    // renderer's business; the layout report carries the paths).
    let base = source.parent().unwrap_or(Path::new(""));
    let mut missing = matgraph_graph::files::check_texture_files(material.properties(), base);
    missing.locate(material.spans());
    result.diagnostics.extend(missing);
    let outputs = Outputs {
        wgsl: out_dir.join(format!("{}.wgsl", result.stem)),
        layout: out_dir.join(format!("{}.layout.json", result.stem)),
        rust: out_dir.join(format!("{}.rs", result.stem)),
    };
    let report =
        serde_json::to_string_pretty(&shader.layout_report(&material)).unwrap_or_default() + "\n";
    let file_name = source
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let rust = crate::rust::uniforms(&material, &shader, &file_name);
    for (path, bytes) in [
        (&outputs.wgsl, shader.wgsl.as_bytes()),
        (&outputs.layout, report.as_bytes()),
        (&outputs.rust, rust.as_bytes()),
    ] {
        if let Err(e) = write_if_changed(path, bytes) {
            result.io_error = Some(format!("cannot write `{}`: {e}", path.display()));
            return result;
        }
    }
    result.outputs = Some(outputs);
    result
}

/// The subgraph files a material names, as far as they can be told from the files (its
/// `subgraph` nodes' `graph` paths, and theirs, as read now): a change in one of them must
/// rebuild it, even when it does not compile.
pub fn subgraphs_named(text: &str, source: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let mut todo = vec![(text.to_owned(), source.to_owned())];
    while let Some((text, file)) = todo.pop() {
        let Some(doc) = matgraph_graph::format::parse(&text).0 else {
            continue;
        };
        let dir = file.parent().unwrap_or(Path::new("")).to_owned();
        for n in doc.nodes.iter().filter(|n| n.op == "subgraph") {
            let Some(matgraph_graph::format::SettingValue::Str(g)) = n.setting("graph") else {
                continue;
            };
            let path = dir.join(g);
            if found.contains(&path) || found.len() > 256 {
                continue;
            }
            found.push(path.clone());
            if let Ok(text) = std::fs::read_to_string(&path) {
                todo.push((text, path));
            }
        }
    }
    found
}

/// Replaces `path` atomically unless it already holds `bytes` (so that unchanged outputs keep
/// their timestamps and do not trigger rebuilds).
pub fn write_if_changed(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    if std::fs::read(path).is_ok_and(|old| old == bytes) {
        return Ok(());
    }
    crate::fs::write_atomic(path, bytes)
}

const RUST_KEYWORDS: &[&str] = &[
    "as", "async", "await", "break", "const", "continue", "crate", "dyn", "else", "enum", "extern",
    "false", "fn", "for", "gen", "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut",
    "pub", "ref", "return", "self", "static", "struct", "super", "trait", "true", "type", "unsafe",
    "use", "where", "while", "abstract", "become", "box", "do", "final", "macro", "override",
    "priv", "try", "typeof", "unsized", "virtual", "yield",
];

/// The Rust module name for a file stem: snake case, `[a-z0-9_]`, never a keyword.
pub fn module_name(stem: &str) -> String {
    let mut s = String::new();
    let mut prev_lower = false;
    for c in stem.chars() {
        if c.is_ascii_uppercase() {
            if prev_lower {
                s.push('_');
            }
            s.push(c.to_ascii_lowercase());
            prev_lower = false;
        } else if c.is_ascii_alphanumeric() {
            s.push(c);
            prev_lower = c.is_ascii_lowercase() || c.is_ascii_digit();
        } else {
            s.push('_');
            prev_lower = false;
        }
    }
    if s.is_empty() || s == "_" || s.starts_with(|c: char| c.is_ascii_digit()) {
        s.insert_str(0, "m_");
    }
    if RUST_KEYWORDS.contains(&s.as_str()) {
        s.push('_');
    }
    s
}

fn index_source(dir: &Path, results: &[FileResult]) -> String {
    let mut out = format!(
        "// Generated by matgraph from the materials in {:?}. Do not edit.\n\n",
        dir.display().to_string()
    );
    for r in results {
        out.push_str(&format!(
            "/// The material {:?}.\n#[allow(dead_code)]\npub mod {} {{\n    include!({:?});\n}}\n",
            r.source
                .file_name()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default(),
            r.module,
            format!("{}.rs", r.stem)
        ));
    }
    out.push_str("\n/// Every material: (module name, file stem).\n#[allow(dead_code)]\npub const ALL: &[(&str, &str)] = &[\n");
    for r in results {
        out.push_str(&format!("    ({:?}, {:?}),\n", r.module, r.stem));
    }
    out.push_str("];\n\n/// A material's WGSL, by module name.\n#[allow(dead_code, clippy::match_single_binding)]\npub fn wgsl(module: &str) -> Option<&'static str> {\n    match module {\n");
    for r in results {
        out.push_str(&format!(
            "        {:?} => Some({}::WGSL),\n",
            r.module, r.module
        ));
    }
    out.push_str("        _ => None,\n    }\n}\n\n/// A material's default uniform bytes (`bytemuck::bytes_of(&MaterialUniforms::default())`),\n/// by module name.\n#[allow(dead_code, clippy::match_single_binding)]\npub fn default_uniform_bytes(module: &str) -> Option<Vec<u8>> {\n    match module {\n");
    for r in results {
        out.push_str(&format!(
            "        {:?} => Some(bytemuck::bytes_of(&{}::MaterialUniforms::default()).to_vec()),\n",
            r.module, r.module
        ));
    }
    out.push_str("        _ => None,\n    }\n}\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The dependencies that reach a user's build graph: the lines of the `[dependencies]` and
    /// `[build-dependencies]` tables (also per target) of a manifest. Dev-dependencies do not
    /// reach it, so they may name anything.
    fn build_graph_dependencies(manifest: &str) -> Vec<&str> {
        let mut deps = Vec::new();
        let mut inside = false;
        for line in manifest.lines().map(str::trim) {
            if line.starts_with('[') {
                // `dependencies`, `target.CFG.dependencies`, or `dependencies.NAME`: one
                // dependency per table.
                let table = line.trim_matches(|c| c == '[' || c == ']');
                let mut segments = table.split('.');
                let kind = segments.find(|s| s.ends_with("dependencies"));
                let counted = matches!(kind, Some("dependencies" | "build-dependencies"));
                let name = segments.next();
                inside = counted && name.is_none();
                if let (true, Some(name)) = (counted, name) {
                    deps.push(name);
                }
            } else if inside && !line.is_empty() && !line.starts_with('#') {
                deps.push(line);
            }
        }
        deps
    }

    /// A build-dependency must stay light: no GPU or windowing crates, and not the CPU reference
    /// renderer (`matgraph-reference`, which only tests use). matgraph-graph cannot pull it in
    /// either: the reference depends on graph, and cargo rejects a cycle of dependencies.
    #[test]
    fn codegen_pulls_in_no_gpu_or_ui_crates() {
        let deps = build_graph_dependencies(include_str!("../Cargo.toml"));
        assert!(
            deps.iter().any(|l| l.starts_with("matgraph-graph")),
            "the manifest's dependencies were not found: {deps:?}"
        );
        for name in [
            "wgpu",
            "egui",
            "winit",
            "eframe",
            "matgraph-reference",
            "matgraph-preview",
        ] {
            assert!(
                !deps.iter().any(|l| l.starts_with(name)),
                "codegen depends on {name}"
            );
        }
    }

    #[test]
    fn only_dependency_tables_count_as_the_build_graph() {
        let manifest = "[package]\nname = \"x\"\n\n[dependencies]\na = \"1\"\n# b = \"1\"\n\n\
                        [dev-dependencies]\nc.workspace = true\n\n\
                        [target.'cfg(unix)'.dependencies]\nd = \"1\"\n\n\
                        [build-dependencies]\ne = { path = \"e\" }\n\n[[bench]]\nname = \"f\"\n\n\
                        [dev-dependencies.g]\nversion = \"1\"\n\n[build-dependencies.h]\npath = \"h\"\n";
        assert_eq!(
            build_graph_dependencies(manifest),
            ["a = \"1\"", "d = \"1\"", "e = { path = \"e\" }", "h"]
        );
    }

    #[test]
    fn module_names_are_snake_case_identifiers() {
        assert_eq!(module_name("bumped_specular"), "bumped_specular");
        assert_eq!(module_name("BrickWall"), "brick_wall");
        assert_eq!(module_name("my-mat.v2"), "my_mat_v2");
        assert_eq!(module_name("2d"), "m_2d");
        assert_eq!(module_name("fn"), "fn_");
        assert_eq!(module_name("_"), "m__");
    }

    #[test]
    fn a_broken_material_names_its_file_and_keeps_old_outputs() {
        let dir = tempdir();
        let out = dir.join("out");
        std::fs::create_dir_all(&out).unwrap();
        std::fs::write(
            dir.join("good.json"),
            r#"{ "matgraph": 1, "nodes": { "out": { "op": "surface_output" } } }"#,
        )
        .unwrap();
        std::fs::write(
            dir.join("broken.json"),
            "{ \"matgraph\": 1,\n  \"nodes\": { \"out\": { \"op\": \"surface_output\", \"in\": { \"albedo\": \"nope\" } } } }\n",
        )
        .unwrap();
        std::fs::write(out.join("broken.wgsl"), "old").unwrap();
        let err = compile_dir_to(&dir, &out).unwrap_err();
        let text = err.to_string();
        assert!(text.contains("broken.json:2:"), "{text}");
        assert!(text.contains("error[E"), "{text}");
        assert!(text.contains("nope"), "{text}");
        assert!(
            text.contains("could not compile 1 of 2 materials"),
            "{text}"
        );
        assert_eq!(format!("{err:?}").trim(), text.trim());
        assert_eq!(
            std::fs::read_to_string(out.join("broken.wgsl")).unwrap(),
            "old"
        );
        // The good one was still written; the index is not (the build failed).
        assert!(out.join("good.wgsl").exists());
        assert!(!out.join(INDEX).exists());

        std::fs::remove_file(dir.join("broken.json")).unwrap();
        let summary = compile_dir_to(&dir, &out).unwrap();
        assert_eq!(summary.files.len(), 1);
        let index = std::fs::read_to_string(&summary.index).unwrap();
        assert!(
            index.contains("pub mod good {\n    include!(\"good.rs\");"),
            "{index}"
        );
        assert_eq!(summary.rerun_if_changed.len(), 2);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn clashing_module_names_are_errors() {
        let dir = tempdir();
        let m = r#"{ "matgraph": 1, "nodes": { "out": { "op": "surface_output" } } }"#;
        std::fs::write(dir.join("a-b.json"), m).unwrap();
        std::fs::write(dir.join("a_b.json"), m).unwrap();
        let err = compile_dir_to(&dir, dir.join("out"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("both become the Rust module `a_b`"), "{err}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_missing_folder_is_an_error() {
        let err = compile_dir_to("/nonexistent/matgraph", "/tmp")
            .unwrap_err()
            .to_string();
        assert!(err.contains("cannot read `/nonexistent/matgraph`"), "{err}");
    }

    fn tempdir() -> PathBuf {
        static N: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
        let d = std::env::temp_dir().join(format!(
            "matgraph-build-test-{}-{}",
            std::process::id(),
            N.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
        ));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }
}
