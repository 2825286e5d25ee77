//! Opening: a document the compiler rejects still opens; text that is not a document says
//! where, never panics.

use matgraph_graph::edit::{Command, Doc, InPort, OutPort, Session};
use proptest::prelude::*;

const BROKEN: &str = r#"{
  "matgraph": 1,
  "nodes": {
    "u": { "op": "uv" },
    "w": { "op": "wobble", "amount": 3, "in": { "in": "u" },
      "editor": { "x": 5, "y": 6 } },
    "q": [1, 2],
    "out": { "op": "surface_output", "lightning": "lambert", "in": { "albedo": "w" } }
  },
  "future_field": { "keep": true }
}
"#;

#[test]
fn unknown_ops_become_placeholders_kept_verbatim() {
    let doc = Doc::open(BROKEN).expect("opens though the compiler rejects it");
    assert!(doc.compile().1.has_errors());
    let w = doc.node("w").unwrap();
    assert!(w.is_placeholder());
    assert_eq!(w.problem().as_deref(), Some("unknown op `wobble`"));
    assert_eq!(w.position(), Some([5.0, 6.0]));
    assert_eq!(
        doc.node("q").unwrap().problem().as_deref(),
        Some("node `q` must be an object")
    );
    // A known op with a bad field is a normal node; the compiler reports the field.
    assert!(doc.node("out").unwrap().problem().is_none());
    // Saved back unchanged.
    assert_eq!(doc.to_text(), BROKEN);
    // Editing elsewhere leaves the placeholders as they were.
    let mut s = Session::new(doc);
    s.apply(Command::MoveNodes {
        moves: vec![("u".into(), [1.0, 1.0])],
    })
    .unwrap();
    assert!(
        s.save_text()
            .contains(r#""w": { "op": "wobble", "amount": 3, "in": { "in": "u" },"#)
    );
    assert!(
        s.save_text()
            .contains(r#""future_field": { "keep": true }"#)
    );
    // They can be moved and deleted, not wired into.
    s.apply(Command::MoveNodes {
        moves: vec![("w".into(), [9.0, 9.0])],
    })
    .unwrap();
    let e = s
        .apply(Command::Connect {
            from: OutPort::node("u"),
            to: InPort::new("w", "in"),
        })
        .unwrap_err();
    assert_eq!(e.0, "unknown op `wobble`");
    s.apply(Command::RemoveNodes {
        ids: vec!["w".into(), "q".into()],
    })
    .unwrap();
    assert!(s.doc().node("out").unwrap().input("albedo").is_none());
}

#[test]
fn text_that_is_not_json_gives_its_line_and_column() {
    let e = Doc::open("{\n  \"matgraph\": 1,\n  \"nodes\": { \"a\": { \"op\": \"uv\" }, }\n}\n")
        .unwrap_err();
    // At the `}` after the trailing comma.
    assert_eq!((e.line, e.col), (3, 35), "{e}");
    assert!(e.message.starts_with("invalid JSON: "), "{e}");
    assert!(e.to_string().starts_with("3:35: invalid JSON"));
    let e = Doc::open("[1, 2]").unwrap_err();
    assert_eq!((e.line, e.col), (1, 1));
    let e = Doc::open("{ \"matgraph\": 1,\n  \"nodes\": [] }").unwrap_err();
    assert_eq!((e.line, e.col), (2, 12), "{e}");
    assert_eq!(e.message, "`nodes` must be an object keyed by name");
    let e = Doc::open("").unwrap_err();
    assert!(e.message.contains("EOF"), "{e}");
    // Columns count characters, as an editor shows them.
    let e = Doc::open("{ \"name\": \"ünï\" ]").unwrap_err();
    assert_eq!((e.line, e.col), (1, 17), "{e}");
}

#[test]
fn a_duplicate_key_opens_with_a_warning() {
    let doc = Doc::open("{ \"matgraph\": 1, \"name\": \"a\", \"name\": \"b\" }").unwrap();
    assert_eq!(doc.name(), Some("b"));
    assert_eq!(doc.warnings().len(), 1);
    assert!(doc.warnings()[0].contains("/name"), "{:?}", doc.warnings());
}

#[test]
fn a_new_material_holds_a_surface_output_and_compiles() {
    let doc = Doc::new_material();
    assert_eq!(doc.node("out").unwrap().op(), Some("surface_output"));
    assert!(!doc.compile().1.has_errors(), "{:?}", doc.compile().1);
    assert_eq!(Doc::open(&doc.to_text()).unwrap(), doc);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    /// Any text: an error or a document, and a document saves to text that opens again to
    /// the same document.
    #[test]
    fn opening_never_panics(text in "[ -~\n]{0,80}|\\{\"nodes\":\\{\"a\":[ -~]{0,40}\\}\\}") {
        if let Ok(doc) = Doc::open(&text) {
            let saved = doc.to_text();
            let again = Doc::open(&saved).expect("saved text opens");
            prop_assert_eq!(again.to_text(), saved);
        }
    }
}
