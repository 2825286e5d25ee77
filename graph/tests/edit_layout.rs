//! Arrange: the layered auto-layout as one undoable command. On every example: no two node
//! rectangles overlap, every wire goes left to right, the same input gives the same positions,
//! and undo restores the document byte for byte.

use matgraph_graph::edit::{Command, Doc, Session, Sizes, arrange, estimate_size};
use std::path::PathBuf;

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

/// Each node's rectangle (x0, y0, x1, y1) from its position and its size.
fn rects(doc: &Doc, sizes: &Sizes) -> Vec<(String, [f64; 4])> {
    doc.nodes()
        .map(|n| {
            let [x, y] = n
                .position()
                .unwrap_or_else(|| panic!("{} has a position", n.id));
            let [w, h] = sizes[n.id];
            (n.id.to_owned(), [x, y, x + w, y + h])
        })
        .collect()
}

fn assert_no_overlap(name: &str, doc: &Doc, sizes: &Sizes) {
    let r = rects(doc, sizes);
    for (i, (a, ra)) in r.iter().enumerate() {
        for (b, rb) in &r[i + 1..] {
            let apart = ra[2] <= rb[0] || rb[2] <= ra[0] || ra[3] <= rb[1] || rb[3] <= ra[1];
            assert!(apart, "{name}: `{a}` {ra:?} overlaps `{b}` {rb:?}");
        }
    }
}

fn assert_wires_left_to_right(name: &str, doc: &Doc, sizes: &Sizes) {
    let r: std::collections::HashMap<String, [f64; 4]> = rects(doc, sizes).into_iter().collect();
    for n in doc.nodes() {
        for src in n.sources() {
            let (Some(a), Some(b)) = (r.get(src), r.get(n.id)) else {
                continue;
            };
            assert!(
                a[2] < b[0],
                "{name}: the wire {src} -> {} goes right to left ({a:?} -> {b:?})",
                n.id
            );
        }
    }
}

fn estimated(doc: &Doc) -> Sizes {
    doc.nodes()
        .map(|n| (n.id.to_owned(), estimate_size(&n)))
        .collect()
}

#[test]
fn every_example_arranges_without_overlap_left_to_right_and_undoes() {
    for (path, text) in examples() {
        let name = path.file_name().unwrap_or_default().to_string_lossy();
        let doc = Doc::open(&text).expect("opens");
        let mut s = Session::new(doc.clone());
        s.apply(Command::Arrange { sizes: None }).expect("arranges");
        let sizes = estimated(s.doc());
        assert_no_overlap(&name, s.doc(), &sizes);
        assert_wires_left_to_right(&name, s.doc(), &sizes);
        // Only positions changed: the document compiles as before.
        assert_eq!(
            s.doc().compile().1.errors().count(),
            doc.compile().1.errors().count(),
            "{name}"
        );
        // Deterministic: the same again from the same document.
        assert_eq!(arrange(&doc, None), arrange(&doc, None), "{name}");
        // Arranged twice is arranged: the second one changes nothing, so it is no step.
        let steps = s.undo_label();
        s.apply(Command::Arrange { sizes: None }).expect("arranges");
        assert_eq!(s.undo_label(), steps);
        // One step, undone to the same bytes.
        if doc.nodes().count() > 1 {
            assert_eq!(s.undo_label(), Some("arrange"), "{name}");
        }
        s.undo();
        assert_eq!(s.doc().to_text(), text, "{name}: undo restores the file");
        assert!(!s.can_undo() || s.undo_label() != Some("arrange"));
        s.redo();
        assert_no_overlap(&name, s.doc(), &sizes);
    }
}

#[test]
fn measured_sizes_are_respected() {
    let (_, text) = examples()
        .into_iter()
        .find(|(p, _)| p.ends_with("bumped_specular.json"))
        .expect("the example");
    let doc = Doc::open(&text).expect("opens");
    // Odd sizes: one very wide node, one very tall one, the rest small.
    let mut sizes: Sizes = doc
        .nodes()
        .map(|n| (n.id.to_owned(), [120.0, 60.0]))
        .collect();
    sizes.insert("albedo".to_owned(), [600.0, 90.0]);
    sizes.insert("packed".to_owned(), [150.0, 500.0]);
    let mut s = Session::new(doc);
    s.apply(Command::Arrange {
        sizes: Some(sizes.clone()),
    })
    .expect("arranges");
    assert_no_overlap("bumped_specular (measured)", s.doc(), &sizes);
    assert_wires_left_to_right("bumped_specular (measured)", s.doc(), &sizes);
    // A node the map does not name is estimated, and still clear of the others.
    let mut partial = sizes.clone();
    partial.remove("n");
    let mut s2 = Session::new(s.doc().clone());
    s2.apply(Command::Arrange {
        sizes: Some(partial),
    })
    .expect("arranges");
    let mut mixed = sizes;
    let n = s2.doc().node("n").expect("n");
    mixed.insert("n".to_owned(), estimate_size(&n));
    assert_no_overlap("bumped_specular (partial sizes)", s2.doc(), &mixed);
}

#[test]
fn inputs_go_left_outputs_right_and_port_order_is_kept() {
    // Declared in an order that crosses: `b` feeds the surface's first input, `a` its second.
    let text = r#"{
  "matgraph": 1,
  "nodes": {
    "a": { "op": "normal_unpack", "in": { "packed": "uv_a" } },
    "uv_a": { "op": "uv" },
    "b": { "op": "multiply", "in": { "a": "uv_b", "b": 2 } },
    "uv_b": { "op": "uv" },
    "out": { "op": "surface_output", "in": { "albedo": "b", "normal": "a" } }
  }
}
"#;
    let doc = Doc::open(text).expect("opens");
    let at: std::collections::HashMap<String, [f64; 2]> = arrange(&doc, None).into_iter().collect();
    // Columns by the longest path to the output.
    assert!(at["uv_a"][0] < at["a"][0] && at["a"][0] < at["out"][0]);
    assert_eq!(at["uv_a"][0], at["uv_b"][0]);
    // Rows follow the surface's port order, so no wires cross.
    assert!(at["b"][1] < at["a"][1], "{at:?}");
    assert!(at["uv_b"][1] < at["uv_a"][1], "{at:?}");
}

#[test]
fn a_cycle_and_placeholders_still_lay_out() {
    let text = r#"{
  "matgraph": 1,
  "nodes": {
    "x": { "op": "add", "in": { "a": "y", "b": 1 } },
    "y": { "op": "multiply", "in": { "a": "x", "b": 2 } },
    "bad": { "op": "no_such_op", "in": { "a": "x" } },
    "weird": 7,
    "out": { "op": "surface_output", "in": { "emission": "y" } }
  }
}
"#;
    let doc = Doc::open(text).expect("opens");
    let mut s = Session::new(doc);
    s.apply(Command::Arrange { sizes: None }).expect("arranges");
    let sizes: Sizes = s
        .doc()
        .nodes()
        .filter(|n| n.json.is_object())
        .map(|n| (n.id.to_owned(), estimate_size(&n)))
        .collect();
    let doc = s.doc();
    let r: Vec<(String, [f64; 2])> = doc
        .nodes()
        .filter(|n| n.json.is_object())
        .map(|n| (n.id.to_owned(), n.position().expect("placed")))
        .collect();
    assert_eq!(r.len(), 4);
    for (i, (a, pa)) in r.iter().enumerate() {
        for (b, pb) in &r[i + 1..] {
            let (sa, sb) = (sizes[a], sizes[b]);
            let apart = pa[0] + sa[0] <= pb[0]
                || pb[0] + sb[0] <= pa[0]
                || pa[1] + sa[1] <= pb[1]
                || pb[1] + sb[1] <= pa[1];
            assert!(apart, "`{a}` and `{b}` overlap");
        }
    }
    // The node that is not an object is left as it was written.
    assert!(s.doc().to_text().contains("\"weird\": 7"));
}
