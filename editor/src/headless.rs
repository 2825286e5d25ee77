//! A windowless run of the editor's session, autosave and recovery, for tests of what happens
//! to a process (SIGKILL after an edit, the next start): `MATGRAPH_EDITOR_SCRIPT` holds a
//! script of one command a line, and `matgraph edit FILE` runs it instead of opening a window.
//! It drives the same `edit::Session` and [`recovery::Autosave`] as the window does, with the
//! same per-frame tick, so what it shows of autosave is what the window does.
//!
//! Commands: `set-property NAME JSON`, `add-node OP`, `undo`, `idle SECONDS` (frames of 10 ms,
//! the autosave ticking), `recovery` (prints `recovery: offered` or `recovery: none`),
//! `restore` (takes the recovery file's text), `save`, `print` (the document text), `dirty`.
//! Every command prints one line on standard output when done, so a test can wait for it.

use crate::panels::recovery::{self, Autosave};
use matgraph_graph::edit::{Command, Doc, Session};
use std::io::Write;
use std::path::Path;
use std::time::{Duration, Instant};

/// The environment variable that holds the script.
pub const SCRIPT_VAR: &str = "MATGRAPH_EDITOR_SCRIPT";

/// Runs `script` on `file` (or a new graph). Errors are one line for standard error.
pub fn run(file: Option<&Path>, script: &str, out: &mut dyn Write) -> Result<(), String> {
    let mut session = match file {
        Some(f) => {
            let text = std::fs::read_to_string(f)
                .map_err(|e| format!("cannot read {}: {e}", f.display()))?;
            Session::new(Doc::open(&text).map_err(|e| format!("{}: {e}", f.display()))?)
        }
        None => Session::new(Doc::new_material()),
    };
    let mut autosave = Autosave::new(file);
    let mut say = |line: String| {
        let _ = writeln!(out, "{line}");
        let _ = out.flush();
    };
    for line in script.lines().map(str::trim).filter(|l| !l.is_empty()) {
        let (cmd, rest) = line.split_once(' ').unwrap_or((line, ""));
        match cmd {
            "set-property" => {
                let (name, value) = rest
                    .split_once(' ')
                    .ok_or_else(|| format!("`{line}`: set-property NAME JSON"))?;
                let value = serde_json::from_str(value).map_err(|e| format!("`{line}`: {e}"))?;
                session
                    .apply(Command::SetPropertyDefault {
                        name: name.to_owned(),
                        value,
                    })
                    .map_err(|e| format!("`{line}`: {e}"))?;
                session.seal();
                say(format!("edited revision {}", session.revision()));
            }
            "add-node" => {
                let a = session
                    .apply(Command::AddNode {
                        op: rest.to_owned(),
                        at: None,
                    })
                    .map_err(|e| format!("`{line}`: {e}"))?;
                say(format!("added {}", a.created.join(" ")));
            }
            "undo" => say(format!("undo {}", session.undo())),
            "idle" => {
                let secs: f64 = rest
                    .parse()
                    .map_err(|_| format!("`{line}`: idle SECONDS"))?;
                let end = Instant::now() + Duration::from_secs_f64(secs);
                let mut announced = None;
                while Instant::now() < end {
                    let dirty = session.is_dirty();
                    autosave.tick(Instant::now(), session.revision(), dirty, || {
                        session.save_text()
                    });
                    if let Some(recovery::Written::Ok { revision, .. }) = &autosave.last
                        && announced != Some(*revision)
                    {
                        announced = Some(*revision);
                        say(format!("autosaved revision {revision}"));
                    }
                    std::thread::sleep(Duration::from_millis(10));
                }
                say("idle done".into());
            }
            "recovery" => match recovery::pending(file) {
                Some(p) => say(format!("recovery: offered {}", p.path.display())),
                None => say("recovery: none".into()),
            },
            "restore" => {
                let p = recovery::pending(file).ok_or("restore: no recovery file to restore")?;
                let doc = Doc::open(&p.text).map_err(|e| format!("restore: {e}"))?;
                session = Session::unsaved(doc);
                say("restored".into());
            }
            "save" => {
                let f = file.ok_or("save: an untitled graph has no file")?;
                matgraph_codegen::fs::write_atomic(f, session.save_text().as_bytes())
                    .map_err(|e| format!("save: {e}"))?;
                session.mark_saved();
                autosave.saved();
                say("saved".into());
            }
            "print" => say(session.save_text()),
            "dirty" => say(format!("dirty {}", session.is_dirty())),
            other => return Err(format!("unknown script command `{other}`")),
        }
    }
    Ok(())
}
