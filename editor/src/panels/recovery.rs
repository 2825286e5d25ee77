//! Never lose work: autosave of the unsaved document to a recovery file, and the offer to
//! restore it when the document is opened again.
//!
//! The recovery file of `shiny.json` is `shiny.json.recovery` beside it; an untitled graph's is
//! `untitled.json.recovery` in the per-user state folder ([`recovery_dir`]). It holds the
//! document text exactly as a save would write it, so it is also a material file a person can
//! open by hand. It is written atomically (`codegen::fs::write_atomic`) on a thread of its own
//! (an fsync can take tens of milliseconds on a busy disk, too long for a frame)
//! [`AUTOSAVE_DELAY`] after the first edit it does not hold yet, so a crash or a SIGKILL loses
//! at most that delay plus one write of work. Saving the document, or undoing back to the saved
//! state, removes it. Opening a document whose recovery file is newer than the file (and says
//! something else) offers to restore it ([`pending`]).

use crate::session::Session;
use eframe::egui;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, Instant, SystemTime};

/// How long after an edit the recovery file holds it (at most; plus one write).
pub const AUTOSAVE_DELAY: Duration = Duration::from_millis(500);

/// The folder of untitled graphs' recovery files: `MATGRAPH_RECOVERY_DIR`, else
/// `$XDG_STATE_HOME/matgraph`, else `~/.local/state/matgraph`, else the temporary folder.
pub fn recovery_dir() -> PathBuf {
    let env = |k: &str| {
        std::env::var_os(k)
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
    };
    if let Some(d) = env("MATGRAPH_RECOVERY_DIR") {
        return d;
    }
    if let Some(d) = env("XDG_STATE_HOME") {
        return d.join("matgraph");
    }
    if let Some(h) = env("HOME") {
        return h.join(".local/state/matgraph");
    }
    std::env::temp_dir().join("matgraph-recovery")
}

/// The recovery file of a document (`None`: an untitled one).
pub fn recovery_path(file: Option<&Path>) -> PathBuf {
    match file {
        Some(f) => {
            let mut name = f.file_name().map(|n| n.to_os_string()).unwrap_or_default();
            name.push(".recovery");
            f.with_file_name(name)
        }
        None => recovery_dir().join("untitled.json.recovery"),
    }
}

/// A recovery file worth offering.
#[derive(Clone, Debug, PartialEq)]
pub struct Pending {
    pub path: PathBuf,
    pub text: String,
    pub modified: Option<SystemTime>,
}

/// The recovery file of `file` when it is newer than the file and differs from it (for an
/// untitled graph: when there is one).
pub fn pending(file: Option<&Path>) -> Option<Pending> {
    let path = recovery_path(file);
    let meta = std::fs::metadata(&path).ok()?;
    let text = std::fs::read_to_string(&path).ok()?;
    if let Some(f) = file {
        if let (Ok(fm), Ok(rm)) = (
            std::fs::metadata(f).and_then(|m| m.modified()),
            meta.modified(),
        ) && rm < fm
        {
            return None;
        }
        if std::fs::read_to_string(f).is_ok_and(|t| t == text) {
            return None;
        }
    }
    Some(Pending {
        path,
        text,
        modified: meta.modified().ok(),
    })
}

/// Removes a recovery file (after a save, a discard, or a restore that was saved).
pub fn discard(file: Option<&Path>) {
    let _ = std::fs::remove_file(recovery_path(file));
}

/// What the autosaver reports back from its writer thread.
#[derive(Clone, Debug, PartialEq)]
pub enum Written {
    Ok { revision: u64, path: PathBuf },
    Failed { path: PathBuf, why: String },
}

/// Writes the recovery file of one document after its edits.
pub struct Autosave {
    file: Option<PathBuf>,
    /// The revision the recovery file holds (or is being written with).
    sent: Option<u64>,
    /// When the oldest edit the recovery file does not hold yet was seen.
    first_unsaved: Option<Instant>,
    /// A recovery file exists that a save or an undo back to clean must remove.
    exists: bool,
    jobs: Option<mpsc::Sender<(u64, PathBuf, String)>>,
    done: mpsc::Receiver<Written>,
    thread: Option<std::thread::JoinHandle<()>>,
    /// The last report (shown in the status bar on failure).
    pub last: Option<Written>,
}

impl Autosave {
    pub fn new(file: Option<&Path>) -> Autosave {
        let (tx, rx) = mpsc::channel::<(u64, PathBuf, String)>();
        let (done_tx, done) = mpsc::channel();
        let thread = std::thread::Builder::new()
            .name("matgraph autosave".into())
            .spawn(move || {
                while let Ok((revision, path, text)) = rx.recv() {
                    let result = path
                        .parent()
                        .map_or(Ok(()), std::fs::create_dir_all)
                        .and_then(|()| matgraph_codegen::fs::write_atomic(&path, text.as_bytes()));
                    let report = match result {
                        Ok(()) => Written::Ok { revision, path },
                        Err(e) => Written::Failed {
                            why: e.to_string(),
                            path,
                        },
                    };
                    if done_tx.send(report).is_err() {
                        return;
                    }
                }
            })
            .ok();
        Autosave {
            file: file.map(Path::to_path_buf),
            sent: None,
            first_unsaved: None,
            exists: false,
            jobs: Some(tx),
            done,
            thread,
            last: None,
        }
    }

    /// The document now lives in `file` (Save As, Open): its edits go to that file's recovery.
    pub fn set_file(&mut self, file: Option<&Path>) {
        self.file = file.map(Path::to_path_buf);
        self.sent = None;
        self.first_unsaved = None;
        self.exists = false;
    }

    pub fn path(&self) -> PathBuf {
        recovery_path(self.file.as_deref())
    }

    /// Called every frame: writes the document when it has unsaved edits the recovery file does
    /// not hold and the oldest is [`AUTOSAVE_DELAY`] old; removes the file once the document is
    /// clean (saved, or undone back to the saved state). `text` is called only to write.
    /// Returns how long until it wants to be called again (for `request_repaint_after`).
    pub fn tick(
        &mut self,
        now: Instant,
        revision: u64,
        dirty: bool,
        text: impl FnOnce() -> String,
    ) -> Option<Duration> {
        while let Ok(w) = self.done.try_recv() {
            if matches!(w, Written::Ok { .. }) {
                self.exists = true;
            }
            self.last = Some(w);
        }
        if !dirty {
            self.first_unsaved = None;
            self.sent = None;
            if self.exists {
                discard(self.file.as_deref());
                self.exists = false;
            }
            return None;
        }
        if self.sent == Some(revision) {
            self.first_unsaved = None;
            return None;
        }
        let first = *self.first_unsaved.get_or_insert(now);
        let age = now.duration_since(first);
        if age < AUTOSAVE_DELAY {
            return Some(AUTOSAVE_DELAY - age);
        }
        if let Some(tx) = &self.jobs
            && tx.send((revision, self.path(), text())).is_ok()
        {
            self.sent = Some(revision);
            self.first_unsaved = None;
        }
        None
    }

    /// Waits until the writer has written everything sent (tests, the headless runner).
    pub fn flush(&mut self, timeout: Duration) -> Option<Written> {
        let deadline = Instant::now() + timeout;
        while let Some(left) = deadline.checked_duration_since(Instant::now()) {
            match self.done.recv_timeout(left) {
                Ok(w) => {
                    if matches!(w, Written::Ok { .. }) {
                        self.exists = true;
                    }
                    let last = matches!(&w, Written::Ok { revision, .. } if Some(*revision) == self.sent)
                        || matches!(w, Written::Failed { .. });
                    self.last = Some(w.clone());
                    if last {
                        return Some(w);
                    }
                }
                Err(_) => return None,
            }
        }
        None
    }

    /// The document was saved to its file (or its edits were thrown away on purpose): the
    /// recovery file goes.
    pub fn saved(&mut self) {
        discard(self.file.as_deref());
        self.exists = false;
        self.sent = None;
        self.first_unsaved = None;
    }
}

impl Drop for Autosave {
    fn drop(&mut self) {
        self.jobs = None;
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_recovery_file_sits_beside_the_document() {
        assert_eq!(
            recovery_path(Some(Path::new("/m/shiny.json"))),
            PathBuf::from("/m/shiny.json.recovery")
        );
    }

    #[test]
    fn an_edit_is_written_after_the_delay_and_removed_once_clean() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("m.json");
        std::fs::write(&file, "{}").unwrap();
        let mut a = Autosave::new(Some(&file));
        let t0 = Instant::now();
        assert!(
            a.tick(t0, 1, true, || "edited".into()).is_some(),
            "too early"
        );
        assert!(!a.path().exists());
        a.tick(t0 + AUTOSAVE_DELAY, 1, true, || "edited".into());
        assert!(matches!(
            a.flush(Duration::from_secs(10)),
            Some(Written::Ok { revision: 1, .. })
        ));
        assert_eq!(std::fs::read_to_string(a.path()).unwrap(), "edited");
        // Newer than the file and different: offered.
        let p = pending(Some(&file)).expect("offered");
        assert_eq!(p.text, "edited");
        // Undone back to the saved state: removed.
        a.tick(t0 + AUTOSAVE_DELAY * 2, 2, false, || unreachable!());
        assert!(!a.path().exists());
        assert_eq!(pending(Some(&file)), None);
    }

    #[test]
    fn a_recovery_file_that_says_what_the_file_says_is_not_offered() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("m.json");
        std::fs::write(&file, "same").unwrap();
        std::fs::write(recovery_path(Some(&file)), "same").unwrap();
        assert_eq!(pending(Some(&file)), None);
    }
}

/// What the user chose in the recovery offer.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Choice {
    /// Restore the recovered text.
    Restore,
    /// Discard the recovery file.
    Discard,
}

/// The offer to restore a recovery file, shown over everything until answered.
pub fn show_offer(ctx: &egui::Context, offer: &Pending, document: &str) -> Option<Choice> {
    let mut choice = None;
    let age = offer
        .modified
        .and_then(|m| m.elapsed().ok())
        .map(|d| format!(" ({} s ago)", d.as_secs()))
        .unwrap_or_default();
    egui::Modal::new(egui::Id::new("recovery offer")).show(ctx, |ui| {
        ui.heading("Recover unsaved changes?");
        ui.label(format!(
            "{document} has unsaved changes from an editor that did not close{age}, kept in {}.",
            offer.path.display()
        ));
        ui.horizontal(|ui| {
            if ui.button("Restore").clicked() {
                choice = Some(Choice::Restore);
            }
            if ui.button("Discard").clicked() {
                choice = Some(Choice::Discard);
            }
        });
    });
    choice
}

/// The panel side of recovery: the autosaver of the open document and the offer shown when it
/// opens with a newer recovery file. `show` runs every frame.
pub struct Recovery {
    autosave: Autosave,
    /// The document (`Session::version().0`) and file the autosaver follows.
    following: Option<(u64, Option<PathBuf>)>,
    offer: Option<Pending>,
    /// Off by default: `launch::run` turns it on for the window (an egui_kittest harness of
    /// the app would otherwise write recovery files beside the examples its tests edit).
    pub enabled: bool,
}

impl Default for Recovery {
    fn default() -> Self {
        Recovery {
            autosave: Autosave::new(None),
            following: None,
            offer: None,
            enabled: false,
        }
    }
}

impl Recovery {
    pub fn show(&mut self, ui: &mut egui::Ui, session: &mut Session) {
        if !self.enabled {
            return;
        }
        let ctx = ui.ctx().clone();
        let (generation, revision) = session.version();
        let following = (generation, session.path.clone());
        if self.following.as_ref() != Some(&following) {
            // Another document, or the same saved under another name. A new document with a
            // recovery file is offered it first; a Save As is not (its file was just written).
            let same_doc = self
                .following
                .as_ref()
                .is_some_and(|(g, _)| *g == generation);
            self.autosave.set_file(session.path.as_deref());
            self.offer = if same_doc {
                None
            } else {
                pending(session.path.as_deref())
            };
            self.following = Some(following);
        }
        if let Some(offer) = &self.offer {
            let name = session
                .path
                .as_deref()
                .and_then(Path::file_name)
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_else(|| "The untitled graph".into());
            match show_offer(&ctx, offer, &name) {
                Some(Choice::Restore) => {
                    let restored = session.restore(&offer.text);
                    // The restored document is this one: no second offer.
                    self.following = Some((session.version().0, session.path.clone()));
                    match restored {
                        Ok(()) => {
                            session.status = format!("restored from {}", offer.path.display())
                        }
                        Err(e) => {
                            session.status = format!("cannot restore {}: {e}", offer.path.display())
                        }
                    }
                    self.offer = None;
                }
                Some(Choice::Discard) => {
                    discard(session.path.as_deref());
                    self.offer = None;
                }
                None => return,
            }
        }
        let (_, revision_now) = session.version();
        let _ = revision;
        if let Some(after) =
            self.autosave
                .tick(Instant::now(), revision_now, session.dirty(), || {
                    session.edit.save_text()
                })
        {
            ctx.request_repaint_after(after);
        }
        if let Some(Written::Failed { path, why }) = &self.autosave.last {
            session.status = format!("autosave to {} failed: {why}", path.display());
        }
    }
}

impl Session {
    /// Takes a recovered text as the document: unsaved (dirty) until saved, with an empty
    /// history.
    /// (A new session, so that every view rebuilds.)
    pub fn restore(&mut self, text: &str) -> Result<(), String> {
        let mut fresh = Session::from_text(text, self.path.clone())?;
        fresh.edit = matgraph_graph::edit::Session::unsaved(fresh.edit.doc().clone());
        *self = fresh;
        Ok(())
    }
}
