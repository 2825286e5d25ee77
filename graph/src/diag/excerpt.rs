//! The source lines that a rendered diagnostic quotes, cut to a window around its span.
//!
//! Tools write minified JSON: a whole material on one line of 100 KB or more. Quoting that line
//! whole for each diagnostic made `check` print hundreds of megabytes, so a quoted line longer
//! than [`WIDTH`] characters shows [`WIDTH`] of them around the span, with `…` where it is cut.
//! Each diagnostic gets an [`Excerpt`]: a small file of its own holding only the lines its span
//! covers, cut, which codespan renders with the real file's line numbers and the span's real
//! line and column in the header. Short lines are quoted exactly as the file has them.

use codespan_reporting::files::{Error, Files, Location};
use std::ops::Range;

/// The most characters of one line a diagnostic quotes (without the ellipses).
pub const WIDTH: usize = 120;
/// Characters of context kept before a span's start (or after its end) in a cut line.
const CONTEXT: usize = 40;
/// Lines of a long multi-line span that codespan quotes after its first line and before its last
/// (its `start_context_lines` and `end_context_lines`, with one to spare): the lines between are
/// left empty here, so a span over a whole big document costs its line count, not its bytes.
const QUOTED_AFTER_START: usize = 4;
const QUOTED_BEFORE_END: usize = 2;
const ELLIPSIS: &str = "…";

/// The lines of one diagnostic's span, cut, as a file that codespan can render.
pub struct Excerpt<'t> {
    name: &'t str,
    /// The real file, for the columns of positions other than the span's start.
    text: &'t str,
    /// The quoted lines, each cut to its window.
    source: String,
    lines: Vec<Line>,
    /// The real line index of the first quoted line.
    first_line: usize,
    /// The span, in `source`.
    label: Range<usize>,
    /// The real 1-based line and column of the span's start.
    start: Location,
}

/// One quoted line: where it is in `source` and which part of the real line it shows.
struct Line {
    /// Byte range of the line in `source`, its line ending included.
    range: Range<usize>,
    /// Where the shown part starts in `source` (after a leading ellipsis) and in the real text.
    shown: usize,
    real_shown: usize,
    /// The real line's start in the real text.
    real_start: usize,
}

/// The start of every line of `text`: computed once per rendering, shared by its excerpts.
pub fn line_starts(text: &str) -> Vec<usize> {
    codespan_reporting::files::line_starts(text).collect()
}

/// The index of the line that holds byte `at`.
fn line_of(line_starts: &[usize], at: usize) -> usize {
    line_starts
        .binary_search(&at)
        .unwrap_or_else(|next| next - 1)
}

/// The byte `n` characters before `at`, not before `floor`.
fn back(text: &str, at: usize, n: usize, floor: usize) -> usize {
    text[floor..at]
        .char_indices()
        .rev()
        .take(n)
        .last()
        .map_or(at, |(i, _)| floor + i)
}

/// The byte `n` characters after `at`, not after `ceil`.
fn forward(text: &str, at: usize, n: usize, ceil: usize) -> usize {
    text[at..ceil]
        .char_indices()
        .nth(n)
        .map_or(ceil, |(i, _)| at + i)
}

impl<'t> Excerpt<'t> {
    /// The excerpt of `span` in `text`, whose start is at the real `start` (1-based line and
    /// column, from `json::line_cols`); `line_starts` are `text`'s.
    pub fn new(
        name: &'t str,
        text: &'t str,
        line_starts: &[usize],
        (s, e): (usize, usize),
        start: (usize, usize),
    ) -> Self {
        let (s, e) = (s.min(text.len()), e.clamp(s, text.len()));
        let (first, last) = (line_of(line_starts, s), line_of(line_starts, e));
        let mut out = Excerpt {
            name,
            text,
            source: String::new(),
            lines: Vec::new(),
            first_line: first,
            label: 0..0,
            start: Location {
                line_number: start.0,
                column_number: start.1,
            },
        };
        for i in first..=last {
            let real_start = line_starts[i];
            let with_ending = line_starts.get(i + 1).map_or(text.len(), |&n| n);
            let end = real_start
                + text[real_start..with_ending]
                    .trim_end_matches(['\n', '\r'])
                    .len();
            let quoted = i - first <= QUOTED_AFTER_START || last - i <= QUOTED_BEFORE_END;
            let (w0, w1) = if !quoted {
                (real_start, real_start)
            } else if i == first {
                window_from(text, real_start, end, s)
            } else if i == last {
                window_to(text, real_start, end, e)
            } else {
                (real_start, forward(text, real_start, WIDTH, end))
            };
            let line_start = out.source.len();
            if quoted && w0 > real_start {
                out.source.push_str(ELLIPSIS);
            }
            let shown = out.source.len();
            out.source.push_str(&text[w0..w1]);
            if quoted && w1 < end {
                out.source.push_str(ELLIPSIS);
            }
            if !quoted || w1 < end {
                out.source.push('\n');
            } else {
                out.source.push_str(&text[end..with_ending]);
            }
            out.lines.push(Line {
                range: line_start..out.source.len(),
                shown,
                real_shown: w0,
                real_start,
            });
            // The span's ends in `source`; an end past the window marks the ellipsis too.
            let to_source = |at: usize| {
                let past_window = at > w1 && w1 < end;
                shown + (at.clamp(w0, w1) - w0) + if past_window { ELLIPSIS.len() } else { 0 }
            };
            if i == first {
                out.label.start = to_source(s);
            }
            if i == last {
                out.label.end = to_source(e).max(out.label.start);
            }
        }
        out
    }

    /// The span in the excerpt's own bytes: the label codespan underlines.
    pub fn label(&self) -> Range<usize> {
        self.label.clone()
    }
}

/// The window of a line `start..end` that shows the byte `at` with [`CONTEXT`] characters before
/// it, [`WIDTH`] characters wide (the whole line when it is no wider).
fn window_from(text: &str, start: usize, end: usize, at: usize) -> (usize, usize) {
    let w0 = back(text, at, CONTEXT, start);
    let w1 = forward(text, w0, WIDTH, end);
    if w1 == end {
        // Near the line's end: use the room on the left.
        (back(text, end, WIDTH, start), end)
    } else {
        (w0, w1)
    }
}

/// The window of a line `start..end` that shows the characters before byte `at` and
/// [`CONTEXT`] after it, [`WIDTH`] characters wide (the whole line when it is no wider).
fn window_to(text: &str, start: usize, end: usize, at: usize) -> (usize, usize) {
    let w1 = forward(text, at, CONTEXT, end);
    let w0 = back(text, w1, WIDTH, start);
    if w0 == start {
        (start, forward(text, start, WIDTH, end))
    } else {
        (w0, w1)
    }
}

impl<'a> Files<'a> for Excerpt<'_> {
    type FileId = ();
    type Name = String;
    type Source = &'a str;

    fn name(&'a self, (): ()) -> Result<String, Error> {
        Ok(self.name.to_owned())
    }

    fn source(&'a self, (): ()) -> Result<&'a str, Error> {
        Ok(&self.source)
    }

    fn line_index(&'a self, (): (), byte_index: usize) -> Result<usize, Error> {
        let after = self.lines.partition_point(|l| l.range.end <= byte_index);
        Ok(after.min(self.lines.len().saturating_sub(1)))
    }

    fn line_number(&'a self, (): (), line_index: usize) -> Result<usize, Error> {
        Ok(self.first_line + line_index + 1)
    }

    /// The real column: counted in the real line, up to the real byte the excerpt's byte shows.
    fn column_number(
        &'a self,
        (): (),
        line_index: usize,
        byte_index: usize,
    ) -> Result<usize, Error> {
        let line = self.lines.get(line_index).ok_or(Error::LineTooLarge {
            given: line_index,
            max: self.lines.len().saturating_sub(1),
        })?;
        let real = line.real_shown + byte_index.saturating_sub(line.shown);
        let real = real.min(self.text.len());
        let real = (0..=real)
            .rev()
            .find(|&i| self.text.is_char_boundary(i))
            .unwrap_or(0);
        Ok(self.text[line.real_start..real.max(line.real_start)]
            .chars()
            .count()
            + 1)
    }

    /// The span's start is where every rendered header points: its real line and column are
    /// known already (counted once for all diagnostics), so a long line is not counted again.
    fn location(&'a self, id: (), byte_index: usize) -> Result<Location, Error> {
        if byte_index == self.label.start {
            return Ok(self.start);
        }
        let line_index = self.line_index(id, byte_index)?;
        Ok(Location {
            line_number: self.line_number(id, line_index)?,
            column_number: self.column_number(id, line_index, byte_index)?,
        })
    }

    fn line_range(&'a self, (): (), line_index: usize) -> Result<Range<usize>, Error> {
        self.lines
            .get(line_index)
            .map(|l| l.range.clone())
            .ok_or(Error::LineTooLarge {
                given: line_index,
                max: self.lines.len().saturating_sub(1),
            })
    }
}
