//! Saving: every example opens and saves to the same bytes; a move changes one line.

use matgraph_graph::edit::{Command, Doc, Session};
use std::path::PathBuf;

/// Every material under examples/: the gallery and the build-step crate's materials.
fn examples() -> Vec<(PathBuf, String)> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let mut out: Vec<(PathBuf, String)> = [root.clone(), root.join("build_step/materials")]
        .iter()
        .flat_map(|dir| std::fs::read_dir(dir).expect("examples/"))
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .map(|p| {
            let text = std::fs::read_to_string(&p).expect("read example");
            (p, text)
        })
        .collect();
    out.sort();
    assert!(out.len() >= 10, "the examples are there");
    out
}

#[test]
fn every_example_saves_to_the_same_bytes() {
    let mut failed = Vec::new();
    for (path, text) in examples() {
        let doc = Doc::open(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let saved = doc.to_text();
        if saved != text {
            if std::env::var_os("MATGRAPH_BLESS").is_some() {
                std::fs::write(&path, &saved).expect("rewrite example");
            }
            failed.push(path.display().to_string());
        }
    }
    assert!(
        failed.is_empty(),
        "not in the canonical form (MATGRAPH_BLESS=1 rewrites them): {failed:?}"
    );
}

#[test]
fn saving_twice_is_stable() {
    for (_, text) in examples() {
        let once = Doc::open(&text).unwrap().to_text();
        let twice = Doc::open(&once).unwrap().to_text();
        assert_eq!(once, twice);
    }
}

#[test]
fn moving_one_node_changes_only_its_editor_line() {
    for (path, text) in examples() {
        let doc = Doc::open(&text).unwrap();
        let before = doc.to_text();
        let last = doc.nodes().last().expect("a node");
        let id = last.id.to_owned();
        let had_position = last.position().is_some();
        let mut s = Session::new(doc);
        // Twice: the first move adds the field (or changes it), the second changes it.
        s.apply(Command::MoveNodes {
            moves: vec![(id.clone(), [10.0, 20.0])],
        })
        .unwrap();
        let moved_once = s.save_text();
        s.seal();
        s.apply(Command::MoveNodes {
            moves: vec![(id.clone(), [130.4, -7.6])],
        })
        .unwrap();
        let after = s.save_text();
        let diff: Vec<(&str, &str)> = moved_once
            .lines()
            .zip(after.lines())
            .filter(|(a, b)| a != b)
            .collect();
        assert_eq!(moved_once.lines().count(), after.lines().count());
        assert_eq!(diff.len(), 1, "{}: {diff:?}", path.display());
        assert!(
            diff[0]
                .1
                .trim_start()
                .starts_with(r#""editor": { "x": 130, "y": -8 } }"#),
            "{}: {diff:?}",
            path.display()
        );
        // The first move added exactly one line (the node's editor line) to the file, or
        // changed that line when the node had one.
        let added = usize::from(!had_position);
        assert_eq!(moved_once.lines().count(), before.lines().count() + added);
        // Undo both: the same bytes again.
        assert!(s.undo() && s.undo());
        assert_eq!(s.save_text(), before, "{}", path.display());
    }
}
