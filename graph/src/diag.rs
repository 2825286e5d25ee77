//! Diagnostics: data first (code, severity, node, port, JSON pointer, span), rendered in one place
//! (rustc-style through codespan-reporting, or JSON for tools).

use crate::json::{self, Span, SpanIndex};
use codespan_reporting::diagnostic::{Diagnostic as CsDiagnostic, Label, Severity as CsSeverity};
use codespan_reporting::files::SimpleFile;
use codespan_reporting::term::{self, termcolor::Buffer};
use serde_json::json;

#[derive(Copy, Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Severity {
    Warning,
    Error,
}

/// The stable diagnostic codes. Each has a one-line meaning in `docs/diagnostics.md`.
pub mod codes {
    pub const JSON_SYNTAX: &str = "E0001";
    pub const DUPLICATE_KEY: &str = "E0002";
    pub const UNKNOWN_FIELD: &str = "E0003";
    pub const MISSING_FIELD: &str = "E0004";
    pub const WRONG_JSON_TYPE: &str = "E0005";
    pub const VERSION: &str = "E0006";
    pub const BAD_IDENTIFIER: &str = "E0007";
    pub const UNKNOWN_OP: &str = "E0008";
    pub const BAD_NUMBER: &str = "E0009";
    pub const BAD_PROPERTY: &str = "E0010";
    pub const LIMIT: &str = "E0011";
    pub const UNKNOWN_NODE: &str = "E0101";
    pub const UNKNOWN_PROPERTY: &str = "E0102";
    pub const BAD_SWIZZLE: &str = "E0103";
    pub const UNKNOWN_INPUT: &str = "E0104";
    pub const MISSING_INPUT: &str = "E0105";
    pub const BAD_SETTING: &str = "E0106";
    pub const BAD_LITERAL: &str = "E0107";
    pub const TYPE_MISMATCH: &str = "E0201";
    pub const CYCLE: &str = "E0202";
    pub const OUTPUTS: &str = "E0203";
    pub const STAGE: &str = "E0204";
    pub const NOT_FINITE: &str = "E0205";
    pub const INTERNAL: &str = "E0900";
    pub const DEAD_NODE: &str = "W0001";
    pub const NARROWING: &str = "W0002";
    pub const TRUNCATION: &str = "W0003";
    pub const UNUSED_PROPERTY: &str = "W0004";
    // Image files named by texture defaults (graph/src/files.rs): an error where the pixels are
    // needed (render, test), a warning where they are not (build, check).
    pub const TEXTURE_LOAD: &str = "E0301";
    pub const TEXTURE_FILE: &str = "W0301";
}

#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    pub code: &'static str,
    pub severity: Severity,
    pub message: String,
    pub node: Option<String>,
    pub port: Option<String>,
    /// JSON pointer into the document (`/nodes/tint/in/a`); empty for the whole document.
    pub pointer: String,
    /// Byte span in the source; filled from the pointer by [`Diagnostics::locate`].
    pub span: Option<Span>,
    /// Point at the member's key rather than its value (unknown fields, duplicates).
    pub at_key: bool,
    pub notes: Vec<String>,
}

impl Diagnostic {
    pub fn error(code: &'static str, message: impl Into<String>) -> Self {
        Diagnostic {
            code,
            severity: Severity::Error,
            message: message.into(),
            node: None,
            port: None,
            pointer: String::new(),
            span: None,
            at_key: false,
            notes: Vec::new(),
        }
    }

    pub fn warning(code: &'static str, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error(code, message)
        }
    }

    pub fn at(mut self, pointer: impl Into<String>) -> Self {
        self.pointer = pointer.into();
        self
    }

    pub fn at_key(mut self) -> Self {
        self.at_key = true;
        self
    }

    pub fn node(mut self, node: &str) -> Self {
        self.node = Some(node.to_owned());
        self
    }

    pub fn port(mut self, port: &str) -> Self {
        self.port = Some(port.to_owned());
        self
    }

    pub fn span(mut self, span: Span) -> Self {
        self.span = Some(span);
        self
    }

    pub fn note(mut self, note: impl Into<String>) -> Self {
        self.notes.push(note.into());
        self
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

/// The diagnostics of one stage or one run, in the order found.
#[derive(Clone, Debug, Default)]
pub struct Diagnostics(pub Vec<Diagnostic>);

impl Diagnostics {
    pub fn push(&mut self, d: Diagnostic) {
        self.0.push(d);
    }

    pub fn extend(&mut self, other: Diagnostics) {
        self.0.extend(other.0);
    }

    pub fn has_errors(&self) -> bool {
        self.0.iter().any(Diagnostic::is_error)
    }

    pub fn errors(&self) -> impl Iterator<Item = &Diagnostic> {
        self.0.iter().filter(|d| d.is_error())
    }

    pub fn warnings(&self) -> impl Iterator<Item = &Diagnostic> {
        self.0.iter().filter(|d| !d.is_error())
    }

    pub fn iter(&self) -> impl Iterator<Item = &Diagnostic> {
        self.0.iter()
    }

    pub fn len(&self) -> usize {
        self.0.len()
    }

    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Fills in the spans of diagnostics that have a pointer but no span yet.
    pub fn locate(&mut self, text: &str) {
        if self.0.iter().all(|d| d.span.is_some()) {
            return;
        }
        let mut index = SpanIndex::default();
        if serde_json::from_str::<serde::de::IgnoredAny>(text).is_ok() {
            json::scan(text, Some(&mut index));
        }
        for d in &mut self.0 {
            if d.span.is_none() {
                d.span = if d.at_key {
                    index.key(&d.pointer)
                } else {
                    index.value(&d.pointer)
                };
            }
        }
    }

    /// Renders rustc-style, with the source line, as plain text.
    pub fn render(&self, file_name: &str, text: &str) -> String {
        self.render_with(file_name, text, false)
    }

    /// Renders rustc-style; `color` adds ANSI colours for terminals.
    pub fn render_with(&self, file_name: &str, text: &str, color: bool) -> String {
        let file = SimpleFile::new(file_name, text);
        let config = term::Config::default();
        let mut buffer = if color {
            Buffer::ansi()
        } else {
            Buffer::no_color()
        };
        for d in &self.0 {
            let _ = term::emit_to_write_style(&mut buffer, &config, &file, &to_codespan(d));
        }
        String::from_utf8_lossy(buffer.as_slice()).into_owned()
    }

    /// Machine-readable form: one object per diagnostic.
    pub fn to_json(&self, file_name: &str, text: &str) -> serde_json::Value {
        // All positions in one pass: one scan per diagnostic is quadratic on big files.
        let starts: Vec<usize> = self.0.iter().map(|d| d.span.map_or(0, |s| s.0)).collect();
        let positions = json::line_cols(text, &starts);
        serde_json::Value::Array(
            self.0
                .iter()
                .zip(positions)
                .map(|(d, at)| diagnostic_json(d, file_name, d.span.map_or((0, 0), |_| at)))
                .collect(),
        )
    }
}

fn diagnostic_json(
    d: &Diagnostic,
    file_name: &str,
    (line, column): (usize, usize),
) -> serde_json::Value {
    json!({
        "file": file_name,
        "code": d.code,
        "severity": match d.severity { Severity::Error => "error", Severity::Warning => "warning" },
        "message": d.message,
        "node": d.node,
        "port": d.port,
        "pointer": d.pointer,
        "line": line,
        "column": column,
        "span": d.span.map(|(s, e)| [s, e]),
        "notes": d.notes,
    })
}

fn to_codespan(d: &Diagnostic) -> CsDiagnostic<()> {
    let severity = match d.severity {
        Severity::Error => CsSeverity::Error,
        Severity::Warning => CsSeverity::Warning,
    };
    let mut where_ = Vec::new();
    if let Some(node) = &d.node {
        where_.push(format!("node `{node}`"));
    }
    if let Some(port) = &d.port {
        where_.push(format!("port `{port}`"));
    }
    let mut label_text = where_.join(", ");
    if !d.pointer.is_empty() {
        if !label_text.is_empty() {
            label_text.push_str(" at ");
        }
        label_text.push_str(&d.pointer);
    }
    let mut out = CsDiagnostic::new(severity)
        .with_code(d.code)
        .with_message(&d.message);
    if let Some((s, e)) = d.span {
        out = out.with_labels(vec![
            Label::primary((), s..e.max(s)).with_message(label_text),
        ]);
    } else if !label_text.is_empty() {
        out = out.with_notes(vec![format!("at {label_text}")]);
    }
    out.with_notes(d.notes.clone())
}
