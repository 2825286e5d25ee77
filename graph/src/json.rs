//! A position index over JSON text.
//!
//! serde_json parses the document but keeps no positions and lets a duplicate key silently win.
//! This scanner walks the same text once more, without recursion (so any nesting depth is safe),
//! to find duplicate keys and to map JSON pointers (`/nodes/tint/in/a`) to byte spans for
//! diagnostics. It runs only on text that serde_json already accepted.

use std::collections::{HashMap, HashSet};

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
#[derive(Debug, Default)]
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

/// Escapes one reference token of a JSON pointer (RFC 6901).
pub fn escape_token(token: &str) -> String {
    if token.contains(['~', '/']) {
        token.replace('~', "~0").replace('/', "~1")
    } else {
        token.to_owned()
    }
}

enum Frame {
    Object {
        keys: HashSet<String>,
        key: Option<String>,
    },
    Array {
        next: usize,
    },
}

/// Scans `text` (valid JSON) and returns its duplicate keys; with `index`, records every span.
pub fn scan(text: &str, mut index: Option<&mut SpanIndex>) -> Vec<DuplicateKey> {
    let bytes = text.as_bytes();
    let mut duplicates = Vec::new();
    let mut stack: Vec<(Frame, String, usize)> = Vec::new(); // frame, its pointer, start
    let mut i = 0;
    // The pointer of the value about to start.
    let mut pending: String = String::new();
    while i < bytes.len() {
        let c = bytes[i];
        match c {
            b' ' | b'\t' | b'\n' | b'\r' | b',' => i += 1,
            b':' => i += 1,
            b'{' | b'[' => {
                let frame = if c == b'{' {
                    Frame::Object {
                        keys: HashSet::new(),
                        key: None,
                    }
                } else {
                    Frame::Array { next: 0 }
                };
                stack.push((frame, std::mem::take(&mut pending), i));
                i += 1;
                pending = next_array_pointer(&mut stack);
            }
            b'}' | b']' => {
                i += 1;
                if let Some((_, pointer, start)) = stack.pop() {
                    if let Some(index) = index.as_deref_mut() {
                        index.values.insert(pointer, (start, i));
                    }
                }
                pending = next_array_pointer(&mut stack);
            }
            b'"' => {
                let start = i;
                i = string_end(bytes, i);
                let in_object_expecting_key =
                    matches!(stack.last(), Some((Frame::Object { key: None, .. }, _, _)));
                if in_object_expecting_key {
                    let raw = &text[start..i];
                    let key = if raw.contains('\\') {
                        serde_json::from_str::<String>(raw).unwrap_or_default()
                    } else {
                        raw[1..raw.len() - 1].to_owned()
                    };
                    if let Some((Frame::Object { keys, key: slot }, pointer, _)) = stack.last_mut()
                    {
                        let member = format!("{pointer}/{}", escape_token(&key));
                        if !keys.insert(key.clone()) {
                            duplicates.push(DuplicateKey {
                                pointer: member.clone(),
                                span: (start, i),
                            });
                        }
                        if let Some(index) = index.as_deref_mut() {
                            index.keys.insert(member.clone(), (start, i));
                        }
                        *slot = Some(key);
                        pending = member;
                    }
                } else {
                    finish_scalar(&mut stack, &mut index, &mut pending, (start, i));
                }
            }
            _ => {
                let start = i;
                while i < bytes.len()
                    && !matches!(bytes[i], b',' | b'}' | b']' | b' ' | b'\t' | b'\n' | b'\r')
                {
                    i += 1;
                }
                finish_scalar(&mut stack, &mut index, &mut pending, (start, i));
            }
        }
    }
    duplicates
}

fn finish_scalar(
    stack: &mut [(Frame, String, usize)],
    index: &mut Option<&mut SpanIndex>,
    pending: &mut String,
    span: Span,
) {
    if let Some(index) = index.as_deref_mut() {
        index.values.insert(std::mem::take(pending), span);
    }
    *pending = next_array_pointer(stack);
}

/// After a value ends: an object waits for its next key, an array names its next element.
fn next_array_pointer(stack: &mut [(Frame, String, usize)]) -> String {
    match stack.last_mut() {
        Some((Frame::Array { next }, pointer, _)) => {
            let p = format!("{pointer}/{next}");
            *next += 1;
            p
        }
        Some((Frame::Object { key, .. }, _, _)) => {
            *key = None;
            String::new()
        }
        None => String::new(),
    }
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
}
