//! The rustc-style rendering: short lines quoted whole, exactly as codespan quotes the file;
//! long lines cut to a window around the span with the real line and column; many diagnostics
//! of one code summarised after the first [`SHOWN_PER_CODE`].

use super::*;

fn warn_at(span: Span) -> Diagnostic {
    Diagnostic::warning(Code::DeadNode, "node `x` does not reach an output")
        .node("x")
        .at("/nodes/x")
        .span(span)
}

fn render_one(d: Diagnostic, text: &str) -> String {
    Diagnostics(vec![d]).render("f.json", text)
}

/// What codespan prints for `d` quoting the whole file: the rendering before lines were cut.
fn whole_file(d: &Diagnostic, text: &str) -> String {
    let file = SimpleFile::new("f.json", text);
    let mut buffer = Buffer::no_color();
    let label = d.span.map(|(s, e)| s..e.max(s));
    term::emit_to_write_style(
        &mut buffer,
        &term::Config::default(),
        &file,
        &to_codespan(d, label),
    )
    .expect("render");
    String::from_utf8_lossy(buffer.as_slice()).into_owned()
}

/// The quoted source lines of a rendering: `12 │ text`.
fn quoted(rendered: &str) -> Vec<&str> {
    rendered
        .lines()
        .filter_map(|l| {
            let (gutter, rest) = l.split_once(" │ ")?;
            gutter.trim().parse::<usize>().ok().map(|_| rest)
        })
        .collect()
}

#[test]
fn short_lines_render_as_the_whole_file_does() {
    let text = "{\n  \"nodes\": {\n    \"x\": { \"op\": \"constant\",\n           \"value\": 0.5 },\n    \"a\": 1, \"b\": \"ä\"\n  },\r\n  \"c\": [1,\n2,\n3,\n4,\n5,\n6,\n7,\n8,\n9]\n}";
    let find = |needle: &str| {
        let s = text.find(needle).expect(needle);
        (s, s + needle.len())
    };
    let spans = [
        find("\"x\""),
        find("{ \"op\": \"constant\",\n           \"value\": 0.5 }"),
        find("\"ä\""),
        find("[1,\n2,\n3,\n4,\n5,\n6,\n7,\n8,\n9]"),
        (text.len(), text.len()),
        (0, text.len()),
        (3, 3),
    ];
    for span in spans {
        let d = warn_at(span);
        assert_eq!(
            render_one(d.clone(), text),
            whole_file(&d, text),
            "{span:?}"
        );
    }
}

/// A line of `n` distinct-looking characters: `0123456789` repeated, with a marker every ten.
fn long_line(n: usize) -> String {
    (0..n).map(|i| char::from(b'0' + (i % 10) as u8)).collect()
}

#[test]
fn a_long_line_is_cut_around_the_span_with_the_real_column() {
    let mut text = long_line(10_000);
    text.replace_range(5000..5005, "SPAN!");
    let out = render_one(warn_at((5000, 5005)), &text);
    assert!(out.contains("f.json:1:5001"), "{out}");
    let lines = quoted(&out);
    assert_eq!(lines.len(), 1, "{out}");
    let line = lines[0];
    assert!(line.starts_with('…') && line.ends_with('…'), "{line}");
    assert!(line.contains("SPAN!"), "{line}");
    assert_eq!(line.chars().count(), QUOTED_WIDTH + 2, "{line}");
    // Context before the span, and the carets under it.
    let before = line.find("SPAN!").expect("span shown");
    assert_eq!(line[..before].chars().count(), 1 + 40, "{line}");
    let carets = out.lines().find(|l| l.contains('^')).expect("carets");
    assert_eq!(carets.matches('^').count(), 5, "{carets}");
    assert!(out.len() < 1000, "{} bytes:\n{out}", out.len());
}

#[test]
fn a_span_near_either_end_of_a_long_line_is_cut_on_one_side() {
    let text = long_line(5_000);
    let start = render_one(warn_at((2, 4)), &text);
    let line = quoted(&start)[0];
    assert!(!line.starts_with('…') && line.ends_with('…'), "{line}");
    assert_eq!(line.chars().count(), QUOTED_WIDTH + 1, "{line}");
    assert!(start.contains("f.json:1:3"), "{start}");
    let end = render_one(warn_at((4_990, 5_000)), &text);
    let line = quoted(&end)[0];
    assert!(line.starts_with('…') && !line.ends_with('…'), "{line}");
    assert_eq!(line.chars().count(), QUOTED_WIDTH + 1, "{line}");
    assert!(line.ends_with(&text[4_980..]), "{line}");
    assert!(end.contains("f.json:1:4991"), "{end}");
}

#[test]
fn a_span_longer_than_the_window_is_underlined_to_the_cut() {
    let text = long_line(3_000);
    let out = render_one(warn_at((100, 2_900)), &text);
    let line = quoted(&out)[0];
    assert!(line.starts_with('…') && line.ends_with('…'), "{line}");
    let carets = out.lines().find(|l| l.contains('^')).expect("carets");
    // From the span's start (40 characters of context in) through the closing ellipsis.
    assert_eq!(
        carets.matches('^').count(),
        QUOTED_WIDTH - 40 + 1,
        "{carets}"
    );
}

#[test]
fn cuts_fall_between_characters_and_columns_count_characters() {
    // Three-byte characters everywhere: a cut inside one would panic.
    let text: String = "日本語".repeat(2_000);
    let s = 3 * 3_001; // the 3,002nd character
    let out = render_one(warn_at((s, s + 6)), &text);
    assert!(out.contains("f.json:1:3002"), "{out}");
    let line = quoted(&out)[0];
    assert_eq!(line.chars().count(), QUOTED_WIDTH + 2, "{line}");
}

#[test]
fn a_multi_line_span_over_long_lines_cuts_each_line() {
    let a = long_line(1_000);
    let text = format!("{a}\n{a}\n{a}");
    // From the middle of the first line to the middle of the third.
    let out = render_one(warn_at((500, 2 * 1_001 + 500)), &text);
    assert!(out.contains("f.json:1:501"), "{out}");
    let lines = quoted(&out);
    assert_eq!(lines.len(), 3, "{out}");
    for line in lines {
        assert!(line.chars().count() <= QUOTED_WIDTH + 6, "{line}");
    }
    assert!(out.len() < 2_000, "{} bytes:\n{out}", out.len());
}

#[test]
fn the_whole_of_a_one_megabyte_line_quotes_one_window() {
    let text = long_line(1 << 20);
    let out = render_one(warn_at((0, text.len())), &text);
    assert_eq!(quoted(&out).len(), 1, "{out}");
    assert!(out.len() < 1_000, "{} bytes", out.len());
    // A long span over a whole big document of short lines quotes a few of them.
    let many: String = (0..100_000).map(|i| format!("{i}\n")).collect();
    let out = render_one(warn_at((0, many.len() - 1)), &many);
    assert!(quoted(&out).len() <= 8, "{out}");
}

fn dead(n: usize) -> (String, Diagnostics) {
    let mut text = String::new();
    let mut diags = Diagnostics::default();
    for i in 0..n {
        let id = format!("n{i}");
        let at = text.len();
        text.push_str(&format!("\"{id}\":{{\"op\":\"time\"}},"));
        diags.push(
            Diagnostic::warning(
                Code::DeadNode,
                format!("node `{id}` does not reach an output; it generates no code"),
            )
            .node(&id)
            .span((at, at + id.len() + 2)),
        );
    }
    (text, diags)
}

#[test]
fn many_of_one_code_are_summarised_after_the_first_few() {
    let (text, mut diags) = dead(1_880);
    diags.push(warn_at((0, 4)).node("y"));
    diags.push(Diagnostic::error(Code::UnknownOp, "unknown op").span((5, 6)));
    for i in 0..12 {
        diags.push(Diagnostic::warning(Code::Truncation, format!("t{i}")).span((i, i + 1)));
    }
    let out = diags.render("f.json", &text);
    assert_eq!(
        out.matches("does not reach an output; it generates no code")
            .count(),
        SHOWN_PER_CODE,
        "{out}"
    );
    // 1,880 + 1 dead nodes, 10 shown.
    assert!(
        out.contains("warning[W0001]: ... and 1,871 more nodes do not reach an output"),
        "{out}"
    );
    assert!(
        out.contains("warning[W0003]: ... and 2 more W0003 warnings"),
        "{out}"
    );
    assert!(out.contains("error[E0008]: unknown op"), "{out}");
    assert!(!out.contains("more E0008"), "{out}");
    assert!(out.contains("`--format json` lists all 1,881"), "{out}");
    // The summaries come last, W0001 first (its first diagnostic came first).
    let w1 = out.find("... and 1,871").expect("summary");
    assert!(out.find("... and 2 more").expect("summary") > w1);
    assert!(out.contains("warning[W0003]: t9"), "{out}");
    assert!(!out.contains("warning[W0003]: t10"), "{out}");
    assert!(out.len() < 10_000, "{} bytes", out.len());
    // The JSON form lists every one.
    let json = diags.to_json("f.json", &text);
    assert_eq!(json.as_array().map(Vec::len), Some(1_880 + 1 + 1 + 12));
}

#[test]
fn thousands_are_grouped() {
    let got: Vec<String> = [0, 7, 999, 1_000, 1_870, 12_345, 1_234_567]
        .into_iter()
        .map(grouped)
        .collect();
    assert_eq!(
        got,
        ["0", "7", "999", "1,000", "1,870", "12,345", "1,234,567"]
    );
    assert_eq!(
        more_of(Code::DeadNode, Severity::Warning, 1),
        "node does not reach an output"
    );
    assert_eq!(more_of(Code::UnknownOp, Severity::Error, 3), "E0008 errors");
}
