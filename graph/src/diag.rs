//! Diagnostics: data first (code, severity, node, port, JSON pointer, span), rendered in one place
//! (rustc-style through codespan-reporting, or JSON for tools).

mod excerpt;
#[cfg(test)]
mod tests;

use crate::json::{self, Span, Spans};
use codespan_reporting::diagnostic::{Diagnostic as CsDiagnostic, Label, Severity as CsSeverity};
use codespan_reporting::files::SimpleFile;
use codespan_reporting::term::{self, termcolor::Buffer};
use excerpt::Excerpt;
use serde_json::json;
use std::collections::HashMap;
use std::ops::Range;
use std::sync::Arc;

pub use excerpt::WIDTH as QUOTED_WIDTH;

/// How many diagnostics of one code the rustc-style rendering shows; the others of that code
/// are counted in one line at the end (the JSON form lists every one). A minified file with
/// 2,000 dead nodes would otherwise print 2,000 warnings that say the same thing.
pub const SHOWN_PER_CODE: usize = 10;

#[derive(Copy, Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Severity {
    Warning,
    Error,
}

/// Declares [`Code`] and its table from one list: variant, code string, name (the constant in
/// [`codes`]) and meaning (one sentence, for the catalogue `docs/diagnostics.md`).
macro_rules! diagnostic_codes {
    ($($variant:ident = $code:literal, $name:ident, $meaning:literal;)*) => {
        /// The stable diagnostic codes. `E` codes are errors, `W` codes warnings.
        #[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
        pub enum Code {
            $(#[doc = $meaning] $variant,)*
        }

        impl Code {
            /// Every code, in catalogue order.
            pub const ALL: &'static [Code] = &[$(Code::$variant,)*];

            /// The code as printed: `"W0002"`.
            pub const fn as_str(self) -> &'static str {
                match self {
                    $(Code::$variant => $code,)*
                }
            }

            /// The name of its constant in [`codes`]: `"NARROWING"`.
            pub const fn name(self) -> &'static str {
                match self {
                    $(Code::$variant => stringify!($name),)*
                }
            }

            /// What it means, in one sentence.
            pub const fn meaning(self) -> &'static str {
                match self {
                    $(Code::$variant => $meaning,)*
                }
            }
        }

        /// The codes under their constant names (`codes::NARROWING`).
        pub mod codes {
            use super::Code;
            $(pub const $name: Code = Code::$variant;)*
        }
    };
}

diagnostic_codes! {
    JsonSyntax = "E0001", JSON_SYNTAX,
        "The file is not JSON (syntax, a number beyond f64, NaN).";
    DuplicateKey = "E0002", DUPLICATE_KEY,
        "A key occurs twice in one object; the last one never silently wins.";
    UnknownField = "E0003", UNKNOWN_FIELD,
        "A field the format does not define (typos must not pass silently).";
    MissingField = "E0004", MISSING_FIELD,
        "A required field is missing: `matgraph`, `nodes`, a node's `op`, a required setting, a range's `min`/`max`.";
    WrongJsonType = "E0005", WRONG_JSON_TYPE,
        "A value has the wrong JSON type.";
    Version = "E0006", VERSION,
        "An unsupported format version (this is version 1).";
    BadIdentifier = "E0007", BAD_IDENTIFIER,
        "A node id or property name is not an identifier (`[A-Za-z_][A-Za-z0-9_]*`, at most 64 characters).";
    UnknownOp = "E0008", UNKNOWN_OP,
        "An op the catalog does not have.";
    BadNumber = "E0009", BAD_NUMBER,
        "A number outside the limits: a magnitude above 1e30 anywhere, or above 65504 for a half.";
    BadProperty = "E0010", BAD_PROPERTY,
        "A bad property declaration: type, range bounds, default value or length, texture default, colour above 1 without `hdr`, a field that does not apply.";
    Limit = "E0011", LIMIT,
        "An input limit exceeded: file size, node count, string length, nesting depth (docs/limits.md).";
    UnknownNode = "E0101", UNKNOWN_NODE,
        "A source that names no node or output, or is malformed.";
    UnknownProperty = "E0102", UNKNOWN_PROPERTY,
        "A source or `property` node naming an undeclared property.";
    BadSwizzle = "E0103", BAD_SWIZZLE,
        "A bad swizzle: mixed sets, a missing component, too long, outside the matrix.";
    UnknownInput = "E0104", UNKNOWN_INPUT,
        "An input port the node does not have.";
    MissingInput = "E0105", MISSING_INPUT,
        "A required input left unconnected (it has no default).";
    BadSetting = "E0106", BAD_SETTING,
        "A setting value outside its choices or range.";
    BadLiteral = "E0107", BAD_LITERAL,
        "A bad literal: the wrong length, not a number, a fraction for an int.";
    TypeMismatch = "E0201", TYPE_MISMATCH,
        "A type mismatch where a source meets a port (section 2's conversion rules).";
    Cycle = "E0202", CYCLE,
        "A cycle; the message names every node on it.";
    Outputs = "E0203", OUTPUTS,
        "No output node, or more than one of a kind.";
    Stage = "E0204", STAGE,
        "A node feeding `vertex_output` needs the fragment stage (derivatives).";
    NotFinite = "E0205", NOT_FINITE,
        "A constant computes to a value that is not finite.";
    VertexTerm = "E0206", VERTEX_TERM,
        "A term with `\"evaluate\": \"vertex\"` cannot move to the vertex stage: it reads a texture sample (a normal map included) or a derivative (named in the message), or the interface has no varying location left for it.";
    SubgraphPath = "E0401", SUBGRAPH_PATH,
        "A `subgraph` node's `graph` path is absolute; it must be relative to the using file.";
    SubgraphFile = "E0402", SUBGRAPH_FILE,
        "A `subgraph` node's file is missing, unreadable, or has errors (reported in that file).";
    NotSubgraph = "E0403", NOT_SUBGRAPH,
        "A `subgraph` node names a file that is not a subgraph (no top-level `subgraph` object).";
    SubgraphCycle = "E0404", SUBGRAPH_CYCLE,
        "Subgraph files that use each other in a cycle; the message names the chain of files.";
    CustomWgsl = "E0501", CUSTOM_WGSL,
        "A `custom_wgsl` function that naga does not accept (located at its line and column inside the `body` or `code` string), or that leaves its function (a binding, an entry point, `discard`).";
    Internal = "E0900", INTERNAL,
        "An internal compiler error: a matgraph bug, never the material's fault (no example here).";
    DeadNode = "W0001", DEAD_NODE,
        "A dead node: it reaches no output and generates no code.";
    Narrowing = "W0002", NARROWING,
        "A constant narrowed into a half or fixed port that cannot hold it (|x| > 65504 for half, outside [-2, 2] for fixed). Other narrowing is silent, as in Cg, and listed in the layout report.";
    Truncation = "W0003", TRUNCATION,
        "Truncation: a wider vector into a narrower port (HLSL rule).";
    UnusedProperty = "W0004", UNUSED_PROPERTY,
        "An unused property: it is left out of the shader.";
    // Image files named by texture defaults (graph/src/document/files.rs): an error where the pixels are
    // needed (render, test), a warning where they are not (build, check).
    TextureLoad = "E0301", TEXTURE_LOAD,
        "A texture default's image file cannot be read or decoded where the pixels are needed (`render`, `render --reference`, `test`); located at the property's default.";
    TextureFile = "W0301", TEXTURE_FILE,
        "A texture default names an image file that cannot be opened (`build`, `check`): the shader still builds, the layout report carries the path, `render` and `test` fail.";
}

impl Code {
    /// Every code, in catalogue order.
    pub fn all() -> &'static [Code] {
        Code::ALL
    }

    /// Its severity: every code has one, by its letter.
    pub const fn severity(self) -> Severity {
        match self.as_str().as_bytes()[0] {
            b'W' => Severity::Warning,
            _ => Severity::Error,
        }
    }

    /// The code whose string is `s` (`"W0002"`).
    pub fn parse(s: &str) -> Option<Code> {
        Code::ALL.iter().copied().find(|c| c.as_str() == s)
    }
}

impl std::fmt::Display for Code {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Codes order as their strings do (`E0900` before `W0001`, `E0301` before `E0900`).
impl Ord for Code {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.as_str().cmp(other.as_str())
    }
}

impl PartialOrd for Code {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl PartialEq<str> for Code {
    fn eq(&self, other: &str) -> bool {
        self.as_str() == other
    }
}

impl PartialEq<&str> for Code {
    fn eq(&self, other: &&str) -> bool {
        self.as_str() == *other
    }
}

impl PartialEq<Code> for &str {
    fn eq(&self, other: &Code) -> bool {
        *self == other.as_str()
    }
}

impl serde::Serialize for Code {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    pub code: Code,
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
    /// The file the pointer and span are in, when it is not the file being compiled: a
    /// subgraph's (spec section 10). `None`: the material's own file.
    pub file: Option<Arc<OtherFile>>,
}

/// A file other than the one being compiled, that a diagnostic is located in: its name as the
/// user wrote it (relative to the using file, joined along the chain of uses) and its text.
#[derive(Debug)]
pub struct OtherFile {
    pub name: String,
    pub spans: Arc<Spans>,
}

impl PartialEq for OtherFile {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name && self.spans.text() == other.spans.text()
    }
}

impl Diagnostic {
    pub fn error(code: Code, message: impl Into<String>) -> Self {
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
            file: None,
        }
    }

    pub fn warning(code: Code, message: impl Into<String>) -> Self {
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

    /// Located in `file` (a subgraph's), its span found there from the pointer.
    pub fn in_file(mut self, file: &Arc<OtherFile>) -> Self {
        if self.span.is_none() {
            let index = file.spans.index();
            self.span = if self.at_key {
                index.key(&self.pointer)
            } else {
                index.value(&self.pointer)
            };
        }
        self.file = Some(file.clone());
        self
    }

    /// The name and text of the file it is located in: its own, or the compiled one's.
    fn source<'a>(&'a self, file_name: &'a str, text: &'a str) -> (&'a str, &'a str) {
        match &self.file {
            Some(f) => (&f.name, f.spans.text()),
            None => (file_name, text),
        }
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

    /// Fills in the spans of diagnostics that have a pointer but no span yet, from the spans of
    /// the document they are about (`Document::spans`, `Material::spans`): the text is not
    /// parsed again, and its index is built once, the first time one is needed.
    pub fn locate(&mut self, spans: &Spans) {
        if self.0.iter().all(|d| d.span.is_some()) {
            return;
        }
        let index = spans.index();
        for d in &mut self.0 {
            // One in another file was located there (`Diagnostic::in_file`).
            if d.span.is_none() && d.file.is_none() {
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

    /// Renders rustc-style; `color` adds ANSI colours for terminals. Each diagnostic quotes the
    /// lines of its span, a long line cut to [`QUOTED_WIDTH`] characters around the span; after
    /// [`SHOWN_PER_CODE`] diagnostics of one code the rest of that code are counted, one line
    /// per code at the end.
    pub fn render_with(&self, file_name: &str, text: &str, color: bool) -> String {
        let mut seen: HashMap<Code, usize> = HashMap::new();
        let mut shown = Vec::new();
        let mut hidden: Vec<(Code, Severity, usize)> = Vec::new();
        for d in &self.0 {
            let n = seen.entry(d.code).or_default();
            *n += 1;
            if *n <= SHOWN_PER_CODE {
                shown.push(d);
            } else if let Some(h) = hidden.iter_mut().find(|h| h.0 == d.code) {
                h.2 += 1;
            } else {
                hidden.push((d.code, d.severity, 1));
            }
        }
        // Every quoted span's line and column in one pass over the text, and its line starts
        // once: per diagnostic, either would scan a 100 KB line again.
        let starts: Vec<usize> = shown.iter().map(|d| d.span.map_or(0, |s| s.0)).collect();
        let positions = json::line_cols(text, &starts);
        let line_starts = if shown.iter().any(|d| d.span.is_some() && d.file.is_none()) {
            excerpt::line_starts(text)
        } else {
            Vec::new()
        };
        let config = term::Config::default();
        let mut buffer = if color {
            Buffer::ansi()
        } else {
            Buffer::no_color()
        };
        for (d, at) in shown.into_iter().zip(positions) {
            let _ = match d.span {
                // Another file (a subgraph's): small, its lines found for this one diagnostic.
                Some(span) if d.file.is_some() => {
                    let (name, other) = d.source(file_name, text);
                    let at = json::line_cols(other, &[span.0])[0];
                    let starts = excerpt::line_starts(other);
                    let file = Excerpt::new(name, other, &starts, span, at);
                    let label = file.label();
                    term::emit_to_write_style(
                        &mut buffer,
                        &config,
                        &file,
                        &to_codespan(d, Some(label)),
                    )
                }
                Some(span) => {
                    let file = Excerpt::new(file_name, text, &line_starts, span, at);
                    let label = file.label();
                    term::emit_to_write_style(
                        &mut buffer,
                        &config,
                        &file,
                        &to_codespan(d, Some(label)),
                    )
                }
                None => {
                    let file = SimpleFile::new(d.source(file_name, text).0, "");
                    term::emit_to_write_style(&mut buffer, &config, &file, &to_codespan(d, None))
                }
            };
        }
        let none = SimpleFile::new(file_name, "");
        for (code, severity, n) in hidden {
            let summary = CsDiagnostic::new(cs_severity(severity))
                .with_code(code.as_str())
                .with_message(format!(
                    "... and {} more {}",
                    grouped(n),
                    more_of(code, severity, n)
                ))
                .with_notes(vec![format!(
                    "`--format json` lists all {}",
                    grouped(n + SHOWN_PER_CODE)
                )]);
            let _ = term::emit_to_write_style(&mut buffer, &config, &none, &summary);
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
                .map(|(d, at)| {
                    let (name, other) = d.source(file_name, text);
                    let at = match (d.span, &d.file) {
                        (None, _) => (0, 0),
                        (Some(span), Some(_)) => json::line_cols(other, &[span.0])[0],
                        (Some(_), None) => at,
                    };
                    diagnostic_json(d, name, at)
                })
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

/// What `n` more diagnostics of `code` are, for the summary line.
fn more_of(code: Code, severity: Severity, n: usize) -> String {
    let one = n == 1;
    match code {
        Code::DeadNode if one => "node does not reach an output".to_owned(),
        Code::DeadNode => "nodes do not reach an output".to_owned(),
        Code::UnusedProperty if one => "property is unused".to_owned(),
        Code::UnusedProperty => "properties are unused".to_owned(),
        _ => {
            let kind = match severity {
                Severity::Error => "error",
                Severity::Warning => "warning",
            };
            format!("{code} {kind}{}", if one { "" } else { "s" })
        }
    }
}

/// `n` with its thousands grouped: `1,870`.
fn grouped(n: usize) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

fn cs_severity(severity: Severity) -> CsSeverity {
    match severity {
        Severity::Error => CsSeverity::Error,
        Severity::Warning => CsSeverity::Warning,
    }
}

/// `d` for codespan, underlining `label` (its span in the quoted excerpt) when it has one.
fn to_codespan(d: &Diagnostic, label: Option<Range<usize>>) -> CsDiagnostic<()> {
    let severity = cs_severity(d.severity);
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
        .with_code(d.code.as_str())
        .with_message(&d.message);
    if let Some(range) = label {
        out = out.with_labels(vec![Label::primary((), range).with_message(label_text)]);
    } else if !label_text.is_empty() {
        out = out.with_notes(vec![format!("at {label_text}")]);
    }
    out.with_notes(d.notes.clone())
}
