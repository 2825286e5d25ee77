//! `matgraph build DIR -o OUTDIR [--watch]`: every material of a folder, compiled in parallel
//! (`matgraph_codegen::build::compile_files`), and with `--watch` recompiled as files change.

use crate::{EXIT_IO, EXIT_MATERIAL, Format, print_stdout};
use matgraph_codegen::Options;
use matgraph_codegen::build::{self, FileResult};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::mpsc;
use std::time::Duration;

/// How long the watcher waits for more events before rebuilding (editors write in bursts).
const DEBOUNCE: Duration = Duration::from_millis(80);

pub struct BatchArgs<'a> {
    pub dir: &'a Path,
    pub out: Option<&'a str>,
    pub options: Options,
    pub format: Format,
    pub watch: bool,
}

fn eprint_flush(text: &str) {
    let mut err = std::io::stderr().lock();
    let _ = err.write_all(text.as_bytes());
    let _ = err.flush();
}

/// Prints one file's diagnostics: human to standard error, JSON (one array per file) to
/// standard output.
fn report(result: &FileResult, format: Format) {
    match format {
        Format::Human => {
            let text = result.render(std::io::stderr().is_terminal());
            if !text.is_empty() {
                eprint_flush(&text);
            }
        }
        Format::Json => {
            let mut items = match result
                .diagnostics
                .to_json(&result.source.display().to_string(), &result.text)
            {
                serde_json::Value::Array(items) => items,
                _ => Vec::new(),
            };
            if let Some(e) = &result.io_error {
                items.push(serde_json::json!({
                    "file": result.source.display().to_string(),
                    "code": "io",
                    "severity": "error",
                    "message": e,
                }));
            }
            print_stdout(&serde_json::to_string(&items).unwrap_or_default());
        }
    }
}

fn status_of(results: &[FileResult]) -> u8 {
    let mut status = 0;
    for r in results {
        if r.io_error.is_some() && r.diagnostics.has_errors() {
            status = status.max(EXIT_MATERIAL);
        } else if r.io_error.is_some() {
            status = status.max(EXIT_IO);
        } else if !r.ok() {
            status = status.max(EXIT_MATERIAL);
        }
    }
    status
}

fn build_all(dir: &Path, out: &Path, args: &BatchArgs) -> Result<Vec<FileResult>, String> {
    let files =
        build::materials_in(dir).map_err(|e| format!("cannot read `{}`: {e}", dir.display()))?;
    let results = build::compile_files(&files, out, &args.options);
    for r in &results {
        report(r, args.format);
    }
    let failed = results.iter().filter(|r| !r.ok()).count();
    eprint_flush(&format!(
        "matgraph: built {} of {} material{} from `{}` into `{}`\n",
        results.len() - failed,
        results.len(),
        if results.len() == 1 { "" } else { "s" },
        dir.display(),
        out.display()
    ));
    Ok(results)
}

pub fn run(args: BatchArgs) -> ExitCode {
    let Some(out) = args.out.filter(|o| *o != "-") else {
        return crate::io_error(
            "building a directory needs an output directory: matgraph build DIR -o OUTDIR",
        );
    };
    let out = PathBuf::from(out);
    if let Err(e) = std::fs::create_dir_all(&out) {
        return crate::io_error(&format!("cannot create `{}`: {e}", out.display()));
    }
    let same = match (args.dir.canonicalize(), out.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if same {
        return crate::io_error(
            "the output directory must not be the material directory (the layout reports are .json files too)",
        );
    }
    let results = match build_all(args.dir, &out, &args) {
        Ok(r) => r,
        Err(e) => return crate::io_error(&e),
    };
    if !args.watch {
        return ExitCode::from(status_of(&results));
    }
    watch(&args, &out)
}

type Events = mpsc::Receiver<notify::Result<notify::Event>>;

/// Watches `dir` (not its subfolders); the watcher stops when dropped.
fn watch_dir(dir: &Path) -> Result<(notify::RecommendedWatcher, Events), String> {
    use notify::{RecursiveMode, Watcher};
    let (tx, rx) = mpsc::channel();
    let mut watcher = notify::recommended_watcher(move |event| {
        let _ = tx.send(event);
    })
    .map_err(|e| format!("cannot watch files: {e}"))?;
    watcher
        .watch(dir, RecursiveMode::NonRecursive)
        .map_err(|e| format!("cannot watch `{}`: {e}", dir.display()))?;
    Ok((watcher, rx))
}

/// The next burst of events: the first, then all that follow within [`DEBOUNCE`] of each other
/// (editors write in bursts). None when the watcher has stopped.
fn next_burst(rx: &Events) -> Option<Vec<notify::Result<notify::Event>>> {
    let mut events = vec![rx.recv().ok()?];
    while let Ok(e) = rx.recv_timeout(DEBOUNCE) {
        events.push(e);
    }
    Some(events)
}

/// `matgraph build MAT.json [-o OUT] --watch`: `build` once, then again each time the file or a
/// subgraph file it reads is saved, until killed. Their folders are watched, not the files:
/// editors often save by writing a new file and renaming it over the old one.
pub fn watch_file(path: &Path, mut build: impl FnMut() -> ExitCode) -> ExitCode {
    let _ = build();
    if path.file_name().is_none() {
        return crate::io_error(&format!("`{}` names no file", path.display()));
    }
    let mut watched = Watched::new();
    let (watcher, rx) = match watch_dir(folder_of(path)) {
        Ok(w) => w,
        Err(e) => return crate::io_error(&e),
    };
    watched.watcher = Some(watcher);
    watched.dirs.push(absolute(folder_of(path)));
    watched.follow(&subgraphs_of(path));
    eprint_flush(&format!(
        "matgraph: watching `{}` for changes (Ctrl-C stops)\n",
        path.display()
    ));
    loop {
        let Some(events) = next_burst(&rx) else {
            return crate::io_error("the file watcher stopped");
        };
        let mine = std::iter::once(path.to_owned()).chain(subgraphs_of(path));
        let mine: Vec<PathBuf> = mine.map(|p| absolute(&p)).collect();
        let touched = events.iter().any(|e| match e {
            Ok(e) => {
                !matches!(e.kind, notify::EventKind::Access(_))
                    && e.paths.iter().any(|p| mine.contains(&absolute(p)))
            }
            Err(_) => false,
        });
        if !touched {
            continue;
        }
        if !path.is_file() {
            eprint_flush(&format!(
                "matgraph: `{}` was removed (its outputs stay)\n",
                path.display()
            ));
            continue;
        }
        let ok = build() == ExitCode::SUCCESS;
        watched.follow(&subgraphs_of(path));
        eprint_flush(&format!(
            "matgraph: {} `{}`\n",
            if ok { "rebuilt" } else { "failed to build" },
            path.display()
        ));
    }
}

/// The subgraph files the material at `path` names now.
fn subgraphs_of(path: &Path) -> Vec<PathBuf> {
    match std::fs::read_to_string(path) {
        Ok(text) => build::subgraphs_named(&text, path),
        Err(_) => Vec::new(),
    }
}

fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// `p` from the root, without `..` and `.` (the file need not exist: a removed one is compared
/// too).
fn absolute(p: &Path) -> PathBuf {
    let p = std::path::absolute(p).unwrap_or_else(|_| p.to_owned());
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            std::path::Component::ParentDir => {
                out.pop();
            }
            std::path::Component::CurDir => {}
            c => out.push(c),
        }
    }
    out
}

/// The folders a watch follows: the material's, then each subgraph's as it appears.
struct Watched {
    watcher: Option<notify::RecommendedWatcher>,
    dirs: Vec<PathBuf>,
}

impl Watched {
    fn new() -> Self {
        Watched {
            watcher: None,
            dirs: Vec::new(),
        }
    }

    /// Watches the folders of `files` too (each once).
    fn follow(&mut self, files: &[PathBuf]) {
        use notify::{RecursiveMode, Watcher};
        let Some(w) = self.watcher.as_mut() else {
            return;
        };
        for f in files {
            let dir = absolute(folder_of(f));
            if self.dirs.contains(&dir) || !dir.is_dir() {
                continue;
            }
            match w.watch(&dir, RecursiveMode::NonRecursive) {
                Ok(()) => self.dirs.push(dir),
                Err(e) => {
                    eprint_flush(&format!("warning: cannot watch `{}`: {e}\n", dir.display()))
                }
            }
        }
    }
}

/// Rebuilds each material that changes, until killed.
fn watch(args: &BatchArgs, out: &Path) -> ExitCode {
    let (watcher, rx) = match watch_dir(args.dir) {
        Ok(w) => w,
        Err(e) => return crate::io_error(&e),
    };
    let mut watched = Watched {
        watcher: Some(watcher),
        dirs: vec![absolute(args.dir)],
    };
    // Each material and the subgraph files it names: a change to one rebuilds its users.
    let users = |dir: &Path| -> Vec<(PathBuf, Vec<PathBuf>)> {
        build::materials_in(dir)
            .unwrap_or_default()
            .into_iter()
            .map(|m| {
                let subs = subgraphs_of(&m).iter().map(|p| absolute(p)).collect();
                (m, subs)
            })
            .collect()
    };
    let mut uses = users(args.dir);
    for (_, subs) in &uses {
        watched.follow(subs);
    }
    eprint_flush(&format!(
        "matgraph: watching `{}` for changes (Ctrl-C stops)\n",
        args.dir.display()
    ));
    loop {
        let Some(events) = next_burst(&rx) else {
            return crate::io_error("the file watcher stopped");
        };
        let mut changed: Vec<PathBuf> = Vec::new();
        for event in events {
            match event {
                Ok(event) => {
                    if matches!(event.kind, notify::EventKind::Access(_)) {
                        continue;
                    }
                    for p in event.paths {
                        let abs = absolute(&p);
                        // A subgraph's change is a change of each material that uses it.
                        for (m, subs) in &uses {
                            if subs.contains(&abs) && !changed.contains(m) {
                                changed.push(m.clone());
                            }
                        }
                        let here = abs.parent() == Some(absolute(args.dir).as_path());
                        if here && build::is_material_file(&p) {
                            // Named as the folder's listing names it, so that a material and
                            // its subgraph changing together build it once.
                            let known = uses.iter().map(|(m, _)| m).find(|m| absolute(m) == abs);
                            let m = known.cloned().unwrap_or(p);
                            if !changed.contains(&m) {
                                changed.push(m);
                            }
                        }
                    }
                }
                Err(e) => eprint_flush(&format!("warning: file watcher: {e}\n")),
            }
        }
        changed.sort();
        let (present, removed): (Vec<PathBuf>, Vec<PathBuf>) =
            changed.into_iter().partition(|p| p.is_file());
        for p in &removed {
            eprint_flush(&format!(
                "matgraph: `{}` was removed (its outputs stay)\n",
                p.display()
            ));
        }
        if present.is_empty() {
            continue;
        }
        let results = build::compile_files(&present, out, &args.options);
        uses = users(args.dir);
        for (_, subs) in &uses {
            watched.follow(subs);
        }
        for r in &results {
            report(r, args.format);
            eprint_flush(&format!(
                "matgraph: {} `{}`\n",
                if r.ok() { "rebuilt" } else { "failed to build" },
                r.source.display()
            ));
        }
    }
}
