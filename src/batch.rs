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

/// `matgraph build MAT.json [-o OUT] --watch`: `build` once, then again each time the file is
/// saved, until killed. Its directory is watched, not the file: editors often save by writing a
/// new file and renaming it over the old one.
pub fn watch_file(path: &Path, mut build: impl FnMut() -> ExitCode) -> ExitCode {
    let _ = build();
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let Some(name) = path.file_name().map(|n| n.to_owned()) else {
        return crate::io_error(&format!("`{}` names no file", path.display()));
    };
    let (_watcher, rx) = match watch_dir(dir) {
        Ok(w) => w,
        Err(e) => return crate::io_error(&e),
    };
    eprint_flush(&format!(
        "matgraph: watching `{}` for changes (Ctrl-C stops)\n",
        path.display()
    ));
    loop {
        let Some(events) = next_burst(&rx) else {
            return crate::io_error("the file watcher stopped");
        };
        let touched = events.iter().any(|e| match e {
            Ok(e) => {
                !matches!(e.kind, notify::EventKind::Access(_))
                    && e.paths
                        .iter()
                        .any(|p| p.file_name() == Some(name.as_os_str()))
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
        eprint_flush(&format!(
            "matgraph: {} `{}`\n",
            if ok { "rebuilt" } else { "failed to build" },
            path.display()
        ));
    }
}

/// Rebuilds each material that changes, until killed.
fn watch(args: &BatchArgs, out: &Path) -> ExitCode {
    let (_watcher, rx) = match watch_dir(args.dir) {
        Ok(w) => w,
        Err(e) => return crate::io_error(&e),
    };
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
                        if build::is_material_file(&p) && !changed.contains(&p) {
                            changed.push(p);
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
