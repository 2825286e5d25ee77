//! Undo and redo: each command is recorded as primitive slot changes with their exact inverse.
//!
//! A [`Change`] replaces one slot of the document (a node, a property, a top-level field) and
//! remembers what was there and where, so undoing it restores the same JSON at the same place.
//! Recording changes rather than whole-document snapshots keeps a step's cost proportional to
//! what the command touched (a move of one node in a 500-node graph stores one node), and undo
//! cost likewise: no document copy, no re-parse.
//!
//! One stack. A [`Step`] is what one Ctrl+Z undoes. Two ways to make several commands one step:
//! - a group: [`Session::begin_group`] ... [`Session::end_group`] (a compound UI action, such as
//!   dropping a wire on empty space: add a node, then connect it);
//! - coalescing: consecutive commands with the same [`Command::coalesce_key`] (moves of the
//!   same nodes, value changes of the same literal, setting or property default) merge into the
//!   open step until [`Session::seal`] (the editor calls it when a drag or a slider drag ends),
//!   any other command, an undo or a redo closes it. A whole drag is then one step.

use super::change::{Change, Dir, Recorder, apply_change};
use super::command::{Applied, CoalesceKey, Command};
use super::{Doc, EditError};

/// What one undo undoes.
#[derive(Clone, Debug)]
pub struct Step {
    /// What the step did, for an Edit menu ("Undo move").
    pub label: &'static str,
    pub changes: Vec<Change>,
    key: Option<CoalesceKey>,
    /// Names the document state after this step, for dirty tracking; a fresh number whenever
    /// the step's content changes (a merge), so a save in the middle of a drag is seen dirty
    /// after the drag goes on.
    state: u64,
}

/// A document being edited: the document, its history, its revision and saved state.
#[derive(Clone, Debug)]
pub struct Session {
    doc: Doc,
    undo: Vec<Step>,
    redo: Vec<Step>,
    /// Open groups (nesting counts); while > 0, every change goes into the top step.
    group_depth: usize,
    /// Whether the top undo step may still take coalesced commands or group members.
    open: bool,
    next_state: u64,
    saved_state: u64,
    revision: u64,
}

impl Session {
    /// A session over an opened document, saved as it is (not dirty).
    pub fn new(doc: Doc) -> Session {
        Session {
            doc,
            undo: Vec::new(),
            redo: Vec::new(),
            group_depth: 0,
            open: false,
            next_state: 1,
            saved_state: 0,
            revision: 0,
        }
    }

    /// Sets the folder the document's subgraph paths are relative to (its file's, once opened or
    /// saved); not an edit.
    pub fn set_folder(&mut self, folder: Option<std::path::PathBuf>) {
        self.doc.set_folder(folder);
    }

    pub fn doc(&self) -> &Doc {
        &self.doc
    }

    /// Applies a command, records it for undo. A refused command changes nothing and records
    /// nothing.
    pub fn apply(&mut self, cmd: Command) -> Result<Applied, EditError> {
        let key = cmd.coalesce_key();
        let keyed = key.is_some();
        let label = cmd.label();
        let mut rec = Recorder {
            doc: &mut self.doc,
            changes: Vec::new(),
        };
        let applied = match cmd.run(&mut rec) {
            Ok(a) => a,
            Err(e) => {
                rec.rollback();
                return Err(e);
            }
        };
        let changes = rec.changes;
        if changes.is_empty() {
            return Ok(applied);
        }
        self.redo.clear();
        self.revision += 1;
        let state = self.fresh_state();
        let merge = self.open
            && match self.undo.last() {
                Some(top) => self.group_depth > 0 || (keyed && top.key == key),
                None => false,
            };
        if merge {
            let top = self.undo.last_mut().expect("checked above");
            merge_changes(&mut top.changes, changes);
            top.state = state;
        } else {
            self.undo.push(Step {
                label,
                changes,
                key: if self.group_depth > 0 { None } else { key },
                state,
            });
        }
        self.open = self.group_depth > 0 || keyed;
        Ok(applied)
    }

    /// Starts a group: the commands until the matching [`end_group`](Self::end_group) are one
    /// undo step. Groups nest; only the outermost one counts.
    pub fn begin_group(&mut self) {
        if self.group_depth == 0 {
            // The first command of the group opens a new step, never joins an older one.
            self.open = false;
        }
        self.group_depth += 1;
    }

    pub fn end_group(&mut self) {
        self.group_depth = self.group_depth.saturating_sub(1);
        if self.group_depth == 0 {
            self.open = false;
        }
    }

    /// Ends coalescing: the next command starts a new step even if it has the same key. The
    /// editor calls this when a drag or a slider drag ends.
    pub fn seal(&mut self) {
        if self.group_depth == 0 {
            self.open = false;
        }
    }

    /// Undoes the last step; false when there is nothing to undo.
    pub fn undo(&mut self) -> bool {
        self.end_all_groups();
        let Some(step) = self.undo.pop() else {
            return false;
        };
        for c in step.changes.iter().rev() {
            apply_change(&mut self.doc, c, Dir::Back);
        }
        self.redo.push(step);
        self.revision += 1;
        true
    }

    /// Redoes the last undone step; false when there is nothing to redo.
    pub fn redo(&mut self) -> bool {
        self.end_all_groups();
        let Some(step) = self.redo.pop() else {
            return false;
        };
        for c in &step.changes {
            apply_change(&mut self.doc, c, Dir::Forward);
        }
        self.undo.push(step);
        self.revision += 1;
        true
    }

    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }

    /// The label of the step Ctrl+Z would undo.
    pub fn undo_label(&self) -> Option<&'static str> {
        self.undo.last().map(|s| s.label)
    }

    pub fn redo_label(&self) -> Option<&'static str> {
        self.redo.last().map(|s| s.label)
    }

    /// Counts every change of the document (command, undo, redo): the editor rebuilds its view
    /// and schedules a recompile when it moves.
    pub fn revision(&self) -> u64 {
        self.revision
    }

    /// Whether the document differs from what was last saved (or opened): the title's marker.
    /// Undoing back to the saved state makes it clean again.
    pub fn is_dirty(&self) -> bool {
        self.state() != self.saved_state
    }

    /// Records that the current state was written to disk.
    pub fn mark_saved(&mut self) {
        self.saved_state = self.state();
        self.seal();
    }

    /// The text to save ([`Doc::to_text`]); call [`mark_saved`](Self::mark_saved) once it is
    /// written.
    pub fn save_text(&self) -> String {
        self.doc.to_text()
    }

    fn state(&self) -> u64 {
        self.undo.last().map_or(0, |s| s.state)
    }

    fn fresh_state(&mut self) -> u64 {
        let s = self.next_state;
        self.next_state += 1;
        s
    }

    fn end_all_groups(&mut self) {
        self.group_depth = 0;
        self.open = false;
    }
}

/// A change that replaces a slot where it stands: folding two of them never moves anything.
fn in_place(c: &Change) -> bool {
    matches!((&c.before, &c.after), (Some((i, _)), Some((j, _))) if i == j)
}

/// Appends `more` to a step, folding a change into the step's last change of the same slot when
/// that one ends where the new one starts (a drag stores the first and last position only).
fn merge_changes(changes: &mut Vec<Change>, more: Vec<Change>) {
    for c in more {
        if let Some(last) = changes.iter_mut().rev().find(|x| x.slot == c.slot)
            && in_place(last)
            && in_place(&c)
            && last.after == c.before
        {
            last.after = c.after;
            continue;
        }
        changes.push(c);
    }
}

impl Session {
    /// A session over a document that is not what its file holds (restored from the editor's
    /// recovery file): dirty until [`mark_saved`](Self::mark_saved), with an empty history.
    pub fn unsaved(doc: Doc) -> Session {
        let mut s = Session::new(doc);
        // No state ever has this number, so the session stays dirty until it is saved.
        s.saved_state = u64::MAX;
        s
    }
}
