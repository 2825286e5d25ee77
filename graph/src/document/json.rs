//! A position index over JSON text.
//!
//! serde_json parses the document but keeps no positions and lets a duplicate key silently win.
//! This scanner walks the same text once more, without recursion (so any nesting depth is safe),
//! to find duplicate keys and to map JSON pointers (`/nodes/tint/in/a`) to byte spans for
//! diagnostics. It runs only on text that serde_json already accepted. [`crate::format::parse`]
//! scans once for duplicate keys and keeps a [`Spans`] in the document (and the material): the
//! span index is built from it at most once, and only when a diagnostic needs locating (on a
//! 6 MB document the index costs ten times the plain scan), never by parsing the text again.

use std::borrow::Cow;
use std::collections::{HashMap, HashSet};
use std::sync::OnceLock;

/// Byte range `start..end` into the source text.
pub type Span = (usize, usize);

/// A key that occurs twice in one object.
#[derive(Debug, Clone, PartialEq)]
pub struct DuplicateKey {
    /// Pointer of the object member (`/nodes/tint`).
    pub pointer: String,
    /// Span of the second occurrence of the key.
    pub span: Span,
}

/// Pointer -> spans of every value and member key in a document.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SpanIndex {
    values: HashMap<String, Span>,
    keys: HashMap<String, Span>,
}

impl SpanIndex {
    /// The span of the value at `pointer`, or of its nearest ancestor that exists.
    pub fn value(&self, pointer: &str) -> Option<Span> {
        let mut p = pointer;
        loop {
            if let Some(s) = self.values.get(p) {
                return Some(*s);
            }
            p = &p[..p.rfind('/')?];
        }
    }

    /// The span of the key of the member at `pointer`, falling back to the value's span.
    pub fn key(&self, pointer: &str) -> Option<Span> {
        self.keys
            .get(pointer)
            .copied()
            .or_else(|| self.value(pointer))
    }
}

/// The text of a document serde_json accepted, and its [`SpanIndex`], built on first use.
#[derive(Debug, Default)]
pub struct Spans {
    text: String,
    index: OnceLock<SpanIndex>,
}

impl Spans {
    /// `text` must be JSON that serde_json accepted (the index is built lazily).
    pub fn new(text: &str) -> Self {
        Spans {
            text: text.to_owned(),
            index: OnceLock::new(),
        }
    }

    /// The text the spans are into.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The index: scanned on the first call, kept for the later ones.
    pub fn index(&self) -> &SpanIndex {
        self.index.get_or_init(|| {
            let mut index = SpanIndex::default();
            scan(&self.text, Some(&mut index));
            index
        })
    }

    /// [`SpanIndex::value`].
    pub fn value(&self, pointer: &str) -> Option<Span> {
        self.index().value(pointer)
    }

    /// [`SpanIndex::key`].
    pub fn key(&self, pointer: &str) -> Option<Span> {
        self.index().key(pointer)
    }
}

impl PartialEq for Spans {
    fn eq(&self, other: &Self) -> bool {
        self.text == other.text
    }
}

/// Escapes one reference token of a JSON pointer (RFC 6901).
pub fn escape_token(token: &str) -> String {
    if token.contains(['~', '/']) {
        token.replace('~', "~0").replace('/', "~1")
    } else {
        token.to_owned()
    }
}

/// One open object or array: the reference token that leads to it from its parent, and the
/// token of the member or element being read now. Tokens borrow the text and pointers are
/// joined from them only when needed (a duplicate, or the span index), so a clean scan
/// allocates little and deep nesting stays linear.
struct Frame<'t> {
    token: Token<'t>,
    object: bool,
    keys: KeySet<'t>,
    /// Object: the current member's key (None while waiting for a key). Array: next index.
    key: Option<Cow<'t, str>>,
    next: usize,
    start: usize,
}

#[derive(Clone)]
enum Token<'t> {
    Root,
    Key(Cow<'t, str>),
    Index(usize),
}

impl Token<'_> {
    fn push_to(&self, p: &mut String) {
        match self {
            Token::Root => {}
            Token::Key(k) => p.push_str(&escape_token(k)),
            Token::Index(i) => p.push_str(&i.to_string()),
        }
    }
}

/// An object's keys so far: a short list searched in order (most objects have a few keys),
/// a hash set once it grows (the `nodes` object of a big graph).
#[derive(Default)]
struct KeySet<'t> {
    few: Vec<Cow<'t, str>>,
    many: HashSet<Cow<'t, str>>,
}

impl<'t> KeySet<'t> {
    /// Adds `key`; false when it was there already.
    fn insert(&mut self, key: Cow<'t, str>) -> bool {
        if !self.many.is_empty() {
            return self.many.insert(key);
        }
        if self.few.contains(&key) {
            return false;
        }
        self.few.push(key);
        if self.few.len() > 16 {
            self.many = self.few.drain(..).collect();
        }
        true
    }
}

fn pointer_of(stack: &[Frame], last: Option<&Token>) -> String {
    let mut p = String::new();
    for f in stack.iter().skip(1) {
        p.push('/');
        f.token.push_to(&mut p);
    }
    if let Some(t) = last {
        p.push('/');
        t.push_to(&mut p);
    }
    p
}

/// The token of the value about to start inside the innermost frame.
fn child_token<'t>(stack: &mut [Frame<'t>]) -> Token<'t> {
    match stack.last_mut() {
        Some(f) if f.object => Token::Key(f.key.clone().unwrap_or_default()),
        Some(f) => {
            f.next += 1;
            Token::Index(f.next - 1)
        }
        None => Token::Root,
    }
}

/// After a value ends: an object waits for its next key.
fn value_done(stack: &mut [Frame]) {
    if let Some(f) = stack.last_mut()
        && f.object
    {
        f.key = None;
    }
}

/// Scans `text` (valid JSON) and returns its duplicate keys; with `index`, records every span.
pub fn scan(text: &str, mut index: Option<&mut SpanIndex>) -> Vec<DuplicateKey> {
    let bytes = text.as_bytes();
    let mut duplicates = Vec::new();
    let mut stack: Vec<Frame> = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        match c {
            b' ' | b'\t' | b'\n' | b'\r' | b',' | b':' => i += 1,
            b'{' | b'[' => {
                let token = child_token(&mut stack);
                stack.push(Frame {
                    token,
                    object: c == b'{',
                    keys: KeySet::default(),
                    key: None,
                    next: 0,
                    start: i,
                });
                i += 1;
            }
            b'}' | b']' => {
                i += 1;
                if let Some(index) = index.as_deref_mut() {
                    let p = pointer_of(&stack, None);
                    if let Some(f) = stack.last() {
                        index.values.insert(p, (f.start, i));
                    }
                }
                stack.pop();
                value_done(&mut stack);
            }
            b'"' => {
                let start = i;
                i = string_end(bytes, i);
                let expecting_key = matches!(stack.last(), Some(f) if f.object && f.key.is_none());
                if expecting_key {
                    let raw = &text[start..i];
                    let key: Cow<str> = if raw.contains('\\') {
                        Cow::Owned(serde_json::from_str::<String>(raw).unwrap_or_default())
                    } else {
                        Cow::Borrowed(&raw[1..raw.len() - 1])
                    };
                    let duplicate = stack
                        .last_mut()
                        .is_some_and(|f| !f.keys.insert(key.clone()));
                    if duplicate || index.is_some() {
                        let member = pointer_of(&stack, Some(&Token::Key(key.clone())));
                        if duplicate {
                            duplicates.push(DuplicateKey {
                                pointer: member.clone(),
                                span: (start, i),
                            });
                        }
                        if let Some(index) = index.as_deref_mut() {
                            index.keys.insert(member, (start, i));
                        }
                    }
                    if let Some(f) = stack.last_mut() {
                        f.key = Some(key);
                    }
                } else {
                    scalar_done(&mut stack, &mut index, (start, i));
                }
            }
            _ => {
                let start = i;
                while i < bytes.len()
                    && !matches!(bytes[i], b',' | b'}' | b']' | b' ' | b'\t' | b'\n' | b'\r')
                {
                    i += 1;
                }
                scalar_done(&mut stack, &mut index, (start, i));
            }
        }
    }
    duplicates
}

fn scalar_done(stack: &mut [Frame], index: &mut Option<&mut SpanIndex>, span: Span) {
    let token = child_token(stack);
    if let Some(index) = index.as_deref_mut() {
        let p = if stack.is_empty() {
            String::new()
        } else {
            pointer_of(stack, Some(&token))
        };
        index.values.insert(p, span);
    }
    value_done(stack);
}

fn string_end(bytes: &[u8], mut i: usize) -> usize {
    i += 1;
    while i < bytes.len() {
        match bytes[i] {
            b'\\' => i += 2,
            b'"' => return i + 1,
            _ => i += 1,
        }
    }
    bytes.len()
}

/// Converts a byte offset to a one-based line and column (in characters).
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |p| p + 1);
    let col = text[line_start..offset].chars().count() + 1;
    (line, col)
}

/// [`line_col`] of many offsets in one pass over the text, so that the diagnostics of a big
/// file cost linear time, not one scan from the start per diagnostic.
pub fn line_cols(text: &str, offsets: &[usize]) -> Vec<(usize, usize)> {
    let mut order: Vec<usize> = (0..offsets.len()).collect();
    order.sort_by_key(|&i| offsets[i]);
    let mut out = vec![(1, 1); offsets.len()];
    let (mut line, mut col) = (1, 1);
    let mut chars = text.char_indices().peekable();
    for i in order {
        while let Some(&(at, c)) = chars.peek() {
            if at >= offsets[i] {
                break;
            }
            if c == '\n' {
                line += 1;
                col = 1;
            } else {
                col += 1;
            }
            chars.next();
        }
        out[i] = (line, col);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_duplicates_and_spans() {
        let text = r#"{"a": {"b": [1, {"c": true}], "b": 2}, "x~/": "s"}"#;
        let mut index = SpanIndex::default();
        let dups = scan(text, Some(&mut index));
        assert_eq!(dups.len(), 1);
        assert_eq!(dups[0].pointer, "/a/b");
        let span = |p: &str| {
            let (s, e) = index.value(p).unwrap();
            &text[s..e]
        };
        assert_eq!(span("/a/b/0"), "1");
        assert_eq!(span("/a/b/1/c"), "true");
        assert_eq!(span("/x~0~1"), "\"s\"");
        assert_eq!(span(""), text);
        // A missing member falls back to its parent.
        assert_eq!(span("/a/zzz"), r#"{"b": [1, {"c": true}], "b": 2}"#);
    }

    #[test]
    fn spans_index_once_when_first_asked() {
        let text = r#"{"a": [1, {"b": "x"}]}"#;
        let spans = Spans::new(text);
        assert!(spans.index.get().is_none(), "built before it was needed");
        assert_eq!(spans.value("/a/1/b"), Some((16, 19)));
        let first: *const SpanIndex = spans.index();
        assert_eq!(spans.key("/a"), Some((1, 4)));
        assert!(std::ptr::eq(first, spans.index()), "built twice");
    }

    #[test]
    fn deep_nesting_does_not_recurse() {
        let depth = 100_000;
        let text = format!("{}{}", "[".repeat(depth), "]".repeat(depth));
        assert!(scan(&text, None).is_empty());
    }

    #[test]
    fn line_and_column_are_one_based() {
        assert_eq!(line_col("ab\ncd", 4), (2, 2));
        assert_eq!(line_col("ab", 0), (1, 1));
    }

    #[test]
    fn line_cols_agree_with_line_col() {
        let text = "{\n  \"ä\": [1,\n 2]\u{2028}, \"b\": 3}\n";
        let offsets: Vec<usize> = (0..=text.len())
            .rev()
            .filter(|i| text.is_char_boundary(*i))
            .collect();
        let expected: Vec<_> = offsets.iter().map(|o| line_col(text, *o)).collect();
        assert_eq!(line_cols(text, &offsets), expected);
    }
}
