//! The document's primitive changes: a [`Change`] replaces one [`Slot`] (a node, a property, a
//! top-level field) and remembers what was there and where, so that its inverse is exact; the
//! [`Recorder`] is what a command changes the document through. The history (`history.rs`)
//! stacks the changes into undo steps; commands (`command.rs`) only make them.

use super::Doc;
use indexmap::IndexMap;
use serde_json::Value;

/// One slot of the document.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Slot {
    Node(String),
    Property(String),
    /// A top-level field other than the two sections (`name`, `tests`, `editor`, ...).
    Top(String),
}

/// A slot's value before and after, each with its index in its map (order is document order,
/// so it is restored too).
#[derive(Clone, Debug, PartialEq)]
pub struct Change {
    pub slot: Slot,
    pub before: Option<(usize, Value)>,
    pub after: Option<(usize, Value)>,
}

#[derive(Copy, Clone, PartialEq, Eq)]
pub(crate) enum Dir {
    Forward,
    Back,
}

/// What a command changes the document through: each change is applied at once (so a command
/// reads its own earlier changes) and recorded with what it replaced, so that a refused command
/// rolls back to the very same document.
pub(crate) struct Recorder<'d> {
    pub(crate) doc: &'d mut Doc,
    pub(crate) changes: Vec<Change>,
}

impl Recorder<'_> {
    pub(crate) fn map(&self, slot: &Slot) -> &IndexMap<String, Value> {
        match slot {
            Slot::Node(_) => &self.doc.nodes,
            Slot::Property(_) => &self.doc.properties,
            Slot::Top(_) => &self.doc.top,
        }
    }

    /// Sets a slot to `value` (`None` removes it), in place when it exists, else appended.
    pub(crate) fn set(&mut self, slot: Slot, value: Option<Value>) {
        let map = self.map(&slot);
        let key = slot_key(&slot);
        let before = map.get_full(key).map(|(i, _, v)| (i, v.clone()));
        let after = value.map(|v| (before.as_ref().map_or(map.len(), |b| b.0), v));
        self.record(Change {
            slot,
            before,
            after,
        });
    }

    /// Puts a slot's value at `index` (a reorder, or an insertion at a place).
    pub(crate) fn place(&mut self, slot: Slot, index: usize, value: Value) {
        let map = self.map(&slot);
        let key = slot_key(&slot);
        let before = map.get_full(key).map(|(i, _, v)| (i, v.clone()));
        let len = map.len() - usize::from(before.is_some());
        self.record(Change {
            slot,
            before,
            after: Some((index.min(len), value)),
        });
    }

    fn record(&mut self, c: Change) {
        if c.before == c.after {
            return;
        }
        apply_change(self.doc, &c, Dir::Forward);
        self.changes.push(c);
    }

    pub(crate) fn rollback(self) {
        for c in self.changes.iter().rev() {
            apply_change(self.doc, c, Dir::Back);
        }
    }
}

fn slot_key(slot: &Slot) -> &str {
    match slot {
        Slot::Node(k) | Slot::Property(k) | Slot::Top(k) => k,
    }
}

fn map_of<'d>(doc: &'d mut Doc, slot: &'d Slot) -> (&'d mut IndexMap<String, Value>, &'d str) {
    match slot {
        Slot::Node(k) => (&mut doc.nodes, k),
        Slot::Property(k) => (&mut doc.properties, k),
        Slot::Top(k) => (&mut doc.top, k),
    }
}

pub(crate) fn apply_change(doc: &mut Doc, c: &Change, dir: Dir) {
    let (remove, insert) = match dir {
        Dir::Forward => (&c.before, &c.after),
        Dir::Back => (&c.after, &c.before),
    };
    let (map, key) = map_of(doc, &c.slot);
    match (remove, insert) {
        // Same slot, same place: replace in place (the common case, O(1)).
        (Some((i, _)), Some((j, v))) if i == j => {
            if let Some(x) = map.get_mut(key) {
                *x = v.clone();
            }
        }
        _ => {
            if remove.is_some() {
                map.shift_remove(key);
            }
            if let Some((i, v)) = insert {
                let i = (*i).min(map.len());
                map.shift_insert(i, key.to_owned(), v.clone());
            }
        }
    }
}
