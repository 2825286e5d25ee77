//! The README's walk-through ("Your first material in five minutes") runs as written: its
//! `first.json`, with the `"tests"` section it adds, checks clean and passes its tests, and the
//! result lines it shows are the ones `matgraph test` prints.

use std::process::{Command, Stdio};

fn readme() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).expect("README")
}

/// The fenced blocks of `lang` after `heading`, in order.
fn blocks<'a>(text: &'a str, heading: &str, lang: &str) -> Vec<&'a str> {
    let start = text.find(heading).expect("the heading is in the README");
    let section = &text[start..];
    let end = section[heading.len()..]
        .find("\n## ")
        .map_or(section.len(), |i| i + heading.len());
    let fence = format!("```{lang}\n");
    section[..end]
        .split(&fence)
        .skip(1)
        .filter_map(|b| b.split("```").next())
        .collect()
}

#[test]
fn the_first_material_walk_through_runs_as_written() {
    let text = readme();
    let heading = "## Your first material in five minutes";
    let json = blocks(&text, heading, "json");
    assert!(json.len() >= 2, "the file and its tests section");
    let first = json[0];
    let with_tests_tail = json
        .iter()
        .find(|b| b.contains("\"tests\""))
        .expect("a block that adds the tests");
    // The tests block repeats the file from `"nodes"` on.
    let cut = first.find("  \"nodes\": {").expect("the file has nodes");
    let tested = format!("{}{}", &first[..cut], with_tests_tail);

    let dir = tempfile::tempdir().unwrap();
    let run = |file: &str, contents: &str, args: &[&str]| {
        std::fs::write(dir.path().join(file), contents).unwrap();
        Command::new(env!("CARGO_BIN_EXE_matgraph"))
            .args(args)
            .current_dir(dir.path())
            .stdin(Stdio::null())
            .output()
            .unwrap()
    };
    let o = run("first.json", first, &["check", "first.json"]);
    assert_eq!(o.status.code(), Some(0), "{o:?}");
    assert!(o.stdout.is_empty() && o.stderr.is_empty(), "{o:?}");

    let o = run(
        "first.json",
        &tested,
        &["test", "first.json", "--reference"],
    );
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{out}{o:?}");
    // Every reference line the README shows for the passing run is printed as shown.
    let shown = blocks(&text, heading, "")
        .into_iter()
        .find(|b| b.contains("4 of 4 passed"))
        .expect("the passing run is shown");
    let expected: Vec<&str> = shown
        .lines()
        .filter(|l| l.contains(": ok    reference "))
        .collect();
    assert_eq!(expected.len(), 2, "{shown}");
    for line in expected {
        assert!(
            out.contains(line),
            "README shows {line:?}; matgraph printed:\n{out}"
        );
    }
    assert!(out.contains("2 of 2 passed"), "{out}");
}
