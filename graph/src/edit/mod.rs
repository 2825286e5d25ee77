//! The editing model: a material document that a visual editor changes by commands, with undo.
//!
//! The document is the truth. The editor's canvas is a view rebuilt from [`Doc`] after each
//! command, never the other way round, so there is exactly one place where the material lives and
//! one code path (this module) that changes it. That is why this module has no UI in it and is
//! tested without one: every edit the editor offers is a [`Command`] here first.
//!
//! # Why the document is JSON, not [`crate::format::Document`]
//! [`Doc`] keeps each node and property as the JSON value it was read as (in key order) rather
//! than as a parsed [`crate::format::NodeDecl`]. Parsed declarations drop what the compiler does
//! not need (how a number was written, `$schema`, a node that names an unknown op, a field with a
//! typo) and an editor must not drop anything: a file opened and saved without changes has the
//! same bytes, and a node the compiler rejects is kept verbatim as a placeholder that carries its
//! error. Reading goes through [`NodeView`], which interprets a node against its catalog
//! [`crate::catalog::NodeDef`] (the catalog stays the only list of nodes, ports and settings).
//! Compiling is [`Doc::to_text`] then [`crate::compile`], the same path as `matgraph build`.
//!
//! # Invariants
//! - Every change to a [`Doc`] goes through [`Session::apply`], [`Session::undo`] or
//!   [`Session::redo`]; each command is recorded as primitive slot changes ([`change`], stacked by [`history`]) whose
//!   inverse is exact, so undo returns the very same JSON (and the same saved bytes).
//! - A refused command leaves the document unchanged: commands validate first, then change.
//! - [`Doc::to_text`] is canonical: one text per document value, `\n` line endings, stable key
//!   order, one line per property, node and test, a node's `"editor"` field on a line of its own
//!   (moving a node changes that line only).
//! - Node positions live only in each node's `"editor"` field (`{"x": .., "y": ..}`, spec
//!   section 1), written as whole numbers so that a drag does not leave float noise in diffs.

pub mod change;
mod command;
mod connect;
mod doc;
pub mod extract;
mod fragment;
pub mod history;
mod layout;
mod write;

pub use command::{Applied, CoalesceKey, Command, property_template};
pub use connect::{WireCheck, ports_accepting};
pub use doc::{Doc, InPort, Input, NodeView, OpenError, OutPort};
pub use fragment::{Fragment, parse_fragment};
pub use history::Session;
pub use layout::{GAP_X, GAP_Y, Sizes, arrange, estimate_size};
pub use write::write_value;

/// Why a command was refused. The document is unchanged.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EditError(pub String);

impl std::fmt::Display for EditError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for EditError {}

impl From<String> for EditError {
    fn from(s: String) -> Self {
        EditError(s)
    }
}

pub(crate) fn refuse<T>(msg: impl Into<String>) -> Result<T, EditError> {
    Err(EditError(msg.into()))
}
