//! The editing model's commands, without any UI: what each does to the document, that a
//! refused one changes nothing, and that undo returns the very same text.

use matgraph_graph::edit::{
    Command, Doc, InPort, Input, OutPort, Session, ports_accepting, property_template,
};
use serde_json::json;

const EXAMPLE: &str = include_str!("../../examples/phong_by_hand.json");

fn session() -> Session {
    Session::new(Doc::open(EXAMPLE).expect("the example opens"))
}

fn errors(doc: &Doc) -> Vec<String> {
    let (_, diags) = doc.compile();
    diags
        .0
        .iter()
        .filter(|d| d.severity == matgraph_graph::Severity::Error)
        .map(|d| d.message.clone())
        .collect()
}

/// Applies `cmd`, then checks that undo gives back the same text and redo the edited one.
fn apply_undoable(s: &mut Session, cmd: Command) -> matgraph_graph::edit::Applied {
    let before = s.save_text();
    let applied = s
        .apply(cmd.clone())
        .unwrap_or_else(|e| panic!("{cmd:?}: {e}"));
    let after = s.save_text();
    assert!(s.undo());
    assert_eq!(s.save_text(), before, "undo of {cmd:?}");
    assert!(s.redo());
    assert_eq!(s.save_text(), after, "redo of {cmd:?}");
    s.seal();
    applied
}

fn add(s: &mut Session, op: &str) -> String {
    let a = apply_undoable(
        s,
        Command::AddNode {
            op: op.into(),
            at: Some([100.0, 50.0]),
        },
    );
    a.created[0].clone()
}

#[test]
fn add_node_takes_a_fresh_id_and_the_required_settings() {
    let mut s = session();
    assert_eq!(add(&mut s, "lambert"), "lambert_1");
    assert_eq!(add(&mut s, "lambert"), "lambert_2");
    let cast = add(&mut s, "cast");
    let n = s.doc().node(&cast).unwrap();
    assert_eq!(n.setting("to"), Some(&json!("float")));
    assert_eq!(n.position(), Some([100.0, 50.0]));
    assert!(!n.is_placeholder());
    // A `property` node names the first property, so it is useful at once.
    let p = add(&mut s, "property");
    assert_eq!(
        s.doc().node(&p).unwrap().setting("name"),
        Some(&json!("_AmbientColor"))
    );
    let err = s
        .apply(Command::AddNode {
            op: "lambret".into(),
            at: None,
        })
        .unwrap_err();
    assert_eq!(err.0, "unknown op `lambret`");
}

#[test]
fn removing_nodes_removes_their_wires_both_ways() {
    let mut s = session();
    apply_undoable(
        &mut s,
        Command::RemoveNodes {
            ids: vec!["ambient_plus_diffuse".into()],
        },
    );
    let doc = s.doc();
    assert!(!doc.contains_node("ambient_plus_diffuse"));
    // Its consumer lost the wire from it, and nothing else.
    let sum = doc.node("phong_sum").unwrap();
    assert!(sum.input("a").is_none());
    assert!(matches!(sum.input("b"), Some(Input::Wire(_))));
    // Its sources are still there.
    assert!(doc.contains_node("i_ambient") && doc.contains_node("i_diffuse"));
}

#[test]
fn connecting_into_a_taken_input_replaces_the_wire() {
    let mut s = session();
    let to = InPort::new("phong_sum", "b");
    apply_undoable(
        &mut s,
        Command::Connect {
            from: OutPort::node("i_diffuse"),
            to: to.clone(),
        },
    );
    assert_eq!(s.doc().wire_at(&to), Some(OutPort::node("i_diffuse")));
    assert!(errors(s.doc()).is_empty());
    // A new input goes in catalog port order, and a swizzle is written after the port.
    let l = add(&mut s, "lambert");
    apply_undoable(
        &mut s,
        Command::Connect {
            from: OutPort::node("i_specular").with_swizzle("rgb"),
            to: InPort::new(&l, "albedo"),
        },
    );
    assert_eq!(
        s.doc().node(&l).unwrap().input("albedo"),
        Some(Input::Wire(OutPort::node("i_specular").with_swizzle("rgb")))
    );
}

/// The refusal says what the compiler would say, and changes nothing.
#[test]
fn a_refused_connection_says_why_in_the_compilers_words() {
    let mut s = session();
    // A float2 into a float3 port of a live node (`lambert`'s `albedo`).
    let uv = add(&mut s, "uv");
    let before = s.save_text();
    let rev = s.revision();
    let undo_label = s.undo_label();
    let from = OutPort::node(&uv);
    let to = InPort::new("i_diffuse", "albedo");
    let why = s.doc().can_connect(&from, &to).unwrap_err();
    let err = s
        .apply(Command::Connect {
            from: from.clone(),
            to: to.clone(),
        })
        .unwrap_err();
    assert_eq!(err.0, why);
    assert_eq!(s.save_text(), before);
    assert_eq!(s.revision(), rev);
    assert_eq!(s.undo_label(), undo_label);
    // The same words as a compile of the document with that wire written by hand.
    let mut forced = Doc::open(&before).unwrap();
    let mut node = forced.node("i_diffuse").unwrap().json.clone();
    node["in"]["albedo"] = json!(uv);
    let mut fs = Session::new(forced);
    fs.apply(Command::ReplaceNode {
        id: "i_diffuse".into(),
        json: node,
    })
    .unwrap();
    forced = fs.doc().clone();
    assert!(
        errors(&forced).contains(&why),
        "{why} in {:?}",
        errors(&forced)
    );

    // A cycle, in the checker's words.
    let why = s
        .doc()
        .can_connect(
            &OutPort::node("phong_sum"),
            &InPort::new("ambient_plus_diffuse", "a"),
        )
        .unwrap_err();
    assert_eq!(
        why,
        "the graph has a cycle through `ambient_plus_diffuse`, `phong_sum`"
    );
    // Ports and nodes that do not exist.
    assert_eq!(
        s.doc()
            .can_connect(&OutPort::node("nope"), &InPort::new("phong_sum", "a"))
            .unwrap_err(),
        "no node `nope`"
    );
    assert_eq!(
        s.doc()
            .can_connect(&OutPort::node("i_ambient"), &InPort::new("phong_sum", "c"))
            .unwrap_err(),
        "`add` has no input `c`; its inputs are: a, b"
    );
    // A texture into a number port of a dead node: refused by the static pass.
    let t = add(&mut s, "texture_sample");
    let l = add(&mut s, "lambert");
    let why = s
        .doc()
        .can_connect(
            &OutPort::node(&t).with_swizzle("rg"),
            &InPort::new(&l, "albedo"),
        )
        .unwrap_err();
    assert!(why.contains("takes float3"), "{why}");
}

#[test]
fn an_accepted_wire_reports_its_conversion() {
    let s = session();
    let check = s
        .doc()
        .can_connect(&OutPort::node("i_ambient"), &InPort::new("out", "albedo"))
        .unwrap();
    assert_eq!(check.carries, Some(matgraph_graph::Type::FLOAT3));
    assert_eq!(
        check.conversion,
        Some(matgraph_graph::types::Conversion::Identity)
    );
}

#[test]
fn disconnect_and_literals() {
    let mut s = session();
    let to = InPort::new("phong_sum", "b");
    apply_undoable(&mut s, Command::Disconnect { to: to.clone() });
    assert!(s.doc().input(&to).is_none());
    apply_undoable(
        &mut s,
        Command::SetLiteral {
            to: to.clone(),
            value: json!([0.1, 0.2, 0.3]),
        },
    );
    assert_eq!(
        s.doc().input(&to),
        Some(Input::Literal(json!([0.1, 0.2, 0.3])))
    );
    // Not on a wired input, and only literal shapes.
    let err = s
        .apply(Command::SetLiteral {
            to: InPort::new("phong_sum", "a"),
            value: json!(1),
        })
        .unwrap_err();
    assert!(err.0.contains("disconnect it first"), "{err}");
    assert!(
        s.apply(Command::SetLiteral {
            to,
            value: json!("x")
        })
        .is_err()
    );
}

#[test]
fn settings_are_checked_against_the_catalog() {
    let mut s = session();
    apply_undoable(
        &mut s,
        Command::SetSetting {
            node: "out".into(),
            name: "lighting".into(),
            value: Some(json!("lambert")),
        },
    );
    assert_eq!(
        s.doc().node("out").unwrap().setting("lighting"),
        Some(&json!("lambert"))
    );
    let err = s
        .apply(Command::SetSetting {
            node: "out".into(),
            name: "lighting".into(),
            value: Some(json!("toon")),
        })
        .unwrap_err();
    assert!(
        err.0
            .starts_with("`lighting` of `surface_output` is one of: "),
        "{err}"
    );
    assert!(
        s.apply(Command::SetSetting {
            node: "out".into(),
            name: "lightning".into(),
            value: Some(json!("lambert")),
        })
        .is_err()
    );
    // A new setting goes before `in`.
    apply_undoable(
        &mut s,
        Command::SetSetting {
            node: "i_specular".into(),
            name: "method".into(),
            value: Some(json!("schlick")),
        },
    );
    assert!(
        s.save_text()
            .contains(r#""i_specular": { "op": "phong", "method": "schlick", "in": {"#)
    );
}

#[test]
fn a_drag_is_one_undo_step() {
    let mut s = session();
    let before = s.save_text();
    for i in 0..50 {
        s.apply(Command::MoveNodes {
            moves: vec![
                ("out".into(), [i as f64, 2.0 * i as f64]),
                ("phong_sum".into(), [0.0, i as f64]),
            ],
        })
        .unwrap();
    }
    s.seal();
    let dragged = s.save_text();
    assert_eq!(s.doc().node("out").unwrap().position(), Some([49.0, 98.0]));
    // A second drag of the same nodes is its own step.
    s.apply(Command::MoveNodes {
        moves: vec![("out".into(), [5.0, 5.0]), ("phong_sum".into(), [6.0, 6.0])],
    })
    .unwrap();
    assert!(s.undo());
    assert_eq!(s.save_text(), dragged);
    assert!(s.undo());
    assert_eq!(s.save_text(), before);
    assert!(!s.can_undo());
    assert!(!s.is_dirty());
}

#[test]
fn a_slider_drag_is_one_undo_step_and_other_commands_break_it() {
    let mut s = session();
    let before = s.save_text();
    for i in 1..=30 {
        s.apply(Command::SetPropertyDefault {
            name: "_Shininess".into(),
            value: json!(i),
        })
        .unwrap();
    }
    let slid = s.save_text();
    // Another command ends the step even without a seal.
    s.apply(Command::Disconnect {
        to: InPort::new("phong_sum", "b"),
    })
    .unwrap();
    s.apply(Command::SetPropertyDefault {
        name: "_Shininess".into(),
        value: json!(7),
    })
    .unwrap();
    assert!(s.undo() && s.undo());
    assert_eq!(s.save_text(), slid);
    assert!(s.undo());
    assert_eq!(s.save_text(), before);
}

#[test]
fn a_group_is_one_undo_step() {
    let mut s = session();
    let before = s.save_text();
    s.begin_group();
    let id = s
        .apply(Command::AddNode {
            op: "lambert".into(),
            at: Some([1.0, 2.0]),
        })
        .unwrap()
        .created[0]
        .clone();
    s.apply(Command::Connect {
        from: OutPort::node("i_specular"),
        to: InPort::new(&id, "albedo"),
    })
    .unwrap();
    s.end_group();
    assert!(s.undo());
    assert_eq!(s.save_text(), before);
    assert!(s.redo());
    assert!(s.doc().wire_at(&InPort::new(&id, "albedo")).is_some());
}

#[test]
fn renaming_a_property_rewrites_every_reference() {
    let text = r#"{
  "matgraph": 1,
  "properties": {
    "_A": { "type": "color", "default": [1, 0, 0, 1] },
    "_B": { "type": "float", "default": 2 }
  },
  "nodes": {
    "p": { "op": "property", "name": "_A" },
    "m": { "op": "multiply", "in": { "a": "@_A.rgb", "b": "@_B" } },
    "s": { "op": "add", "in": { "a": "m", "b": "p.rgb" } },
    "out": { "op": "surface_output", "in": { "albedo": "s" } }
  },
  "tests": [
    {
      "name": "t",
      "properties": { "_A": [0, 1, 0, 1], "_B": 1 },
      "expect": [0, 2, 0, 1]
    }
  ]
}
"#;
    let mut s = Session::new(Doc::open(text).unwrap());
    let (m0, d0) = s.doc().compile();
    assert!(!d0.has_errors(), "{d0:?}");
    apply_undoable(
        &mut s,
        Command::RenameProperty {
            from: "_A".into(),
            to: "_Tint".into(),
        },
    );
    let saved = s.save_text();
    assert!(!saved.contains("_A"), "{saved}");
    assert!(saved.contains(r#""a": "@_Tint.rgb""#));
    assert!(saved.contains(r#""name": "_Tint""#));
    assert!(saved.contains(r#""properties": { "_Tint": [0, 1, 0, 1], "_B": 1 }"#));
    // Same place on the blackboard.
    assert_eq!(s.doc().properties().next().unwrap().0, "_Tint");
    // The same material, but for the name.
    let (m1, d1) = s.doc().compile();
    assert!(!d1.has_errors(), "{d1:?}");
    assert_eq!(
        format!("{:?}", m0.unwrap().module()),
        format!("{:?}", m1.unwrap().module())
    );
    // Refusals.
    for (to, why) in [("_B", "already exists"), ("9x", "not an identifier")] {
        let e = s
            .apply(Command::RenameProperty {
                from: "_Tint".into(),
                to: to.into(),
            })
            .unwrap_err();
        assert!(e.0.contains(why), "{e}");
    }
}

#[test]
fn property_add_retype_reorder_remove() {
    let mut s = session();
    apply_undoable(
        &mut s,
        Command::AddProperty {
            name: "_Gloss".into(),
            decl: property_template("range").unwrap(),
            index: Some(0),
        },
    );
    assert_eq!(s.doc().properties().next().unwrap().0, "_Gloss");
    apply_undoable(
        &mut s,
        Command::SetPropertyField {
            name: "_Gloss".into(),
            field: "display".into(),
            value: Some(json!("Gloss")),
        },
    );
    apply_undoable(
        &mut s,
        Command::RetypeProperty {
            name: "_Gloss".into(),
            ty: "float".into(),
        },
    );
    assert_eq!(
        s.doc().property("_Gloss"),
        Some(&json!({ "type": "float", "default": 0.5, "display": "Gloss" }))
    );
    apply_undoable(
        &mut s,
        Command::MoveProperty {
            name: "_Gloss".into(),
            index: 4,
        },
    );
    let names: Vec<&str> = s.doc().properties().map(|(n, _)| n).collect();
    assert_eq!(names[4], "_Gloss");
    // Removing a property removes the inputs that read it.
    apply_undoable(
        &mut s,
        Command::RemoveProperty {
            name: "_Shininess".into(),
        },
    );
    assert!(
        s.doc()
            .node("i_specular")
            .unwrap()
            .input("shininess")
            .is_none()
    );
    assert!(!s.save_text().contains("@_Shininess"));
    for ty in [
        "float",
        "half3",
        "fixed4",
        "int",
        "color",
        "vector",
        "float4x4",
        "texture2d",
        "texturecube",
    ] {
        assert!(property_template(ty).is_some(), "{ty}");
    }
    assert!(property_template("bool").is_none());
}

#[test]
fn copy_and_paste_give_fresh_ids_and_remap_wires() {
    let mut s = session();
    let ids = vec!["ambient_plus_diffuse".to_owned(), "phong_sum".to_owned()];
    let clip = s.doc().copy_fragment(&ids);
    assert!(clip.starts_with("{\n  \"nodes\": {\n"), "{clip}");
    let created = apply_undoable(
        &mut s,
        Command::Paste {
            text: clip.clone(),
            offset: [20.0, 20.0],
        },
    )
    .created;
    assert_eq!(created, ["ambient_plus_diffuse_1", "phong_sum_1"]);
    let doc = s.doc();
    // The internal wire follows the new id; external wires are kept (their sources exist).
    assert_eq!(
        doc.wire_at(&InPort::new("phong_sum_1", "a")),
        Some(OutPort::node("ambient_plus_diffuse_1"))
    );
    assert_eq!(
        doc.wire_at(&InPort::new("phong_sum_1", "b")),
        Some(OutPort::node("i_specular"))
    );
    // Pasted into another document, a wire whose source is missing is dropped.
    let mut other = Session::new(Doc::new_material());
    other
        .apply(Command::Paste {
            text: clip.clone(),
            offset: [0.0, 0.0],
        })
        .unwrap();
    let n = other.doc().node("phong_sum_1").unwrap();
    assert!(n.input("b").is_none());
    assert!(matches!(n.input("a"), Some(Input::Wire(_))));
    // The entries as cut out of a file paste too; text that holds no nodes does not.
    let entries =
        "\"x\": { \"op\": \"uv\" },\n\"y\": { \"op\": \"sin\", \"in\": { \"in\": \"x.x\" } },";
    let c = other
        .apply(Command::Paste {
            text: entries.into(),
            offset: [0.0, 0.0],
        })
        .unwrap()
        .created;
    assert_eq!(c, ["x_1", "y_1"]);
    assert_eq!(
        other.doc().node("y_1").unwrap().input("in"),
        Some(Input::Wire(OutPort::node("x_1").with_swizzle("x")))
    );
    let e = other
        .apply(Command::Paste {
            text: "hello".into(),
            offset: [0.0, 0.0],
        })
        .unwrap_err();
    assert!(e.0.contains("invalid JSON at 1:"), "{e}");
}

#[test]
fn duplicate_is_copy_and_paste_in_one_step() {
    let mut s = session();
    let before = s.save_text();
    let c = s
        .apply(Command::Duplicate {
            ids: vec!["i_diffuse".into()],
            offset: [30.0, 30.0],
        })
        .unwrap()
        .created;
    assert_eq!(c, ["i_diffuse_1"]);
    // The same node, moved by the offset.
    let without_editor = |id: &str| {
        let mut json = s.doc().node(id).unwrap().json.clone();
        json.as_object_mut().unwrap().shift_remove("editor");
        json
    };
    assert_eq!(without_editor("i_diffuse_1"), without_editor("i_diffuse"));
    let [x, y] = s.doc().node("i_diffuse").unwrap().position().unwrap();
    assert_eq!(
        s.doc().node("i_diffuse_1").unwrap().position(),
        Some([x + 30.0, y + 30.0])
    );
    assert!(s.undo());
    assert_eq!(s.save_text(), before);
}

#[test]
fn dirty_tracking_follows_the_saved_state() {
    let mut s = session();
    assert!(!s.is_dirty());
    s.apply(Command::SetName {
        name: Some("renamed".into()),
    })
    .unwrap();
    assert!(s.is_dirty());
    s.mark_saved();
    assert!(!s.is_dirty());
    assert!(s.undo());
    assert!(s.is_dirty());
    assert!(s.redo());
    assert!(!s.is_dirty());
    // A save seals the open step: the next slider change is a step of its own, so undoing it
    // returns to the saved state.
    s.apply(Command::SetPropertyDefault {
        name: "_Shininess".into(),
        value: json!(3),
    })
    .unwrap();
    s.mark_saved();
    s.apply(Command::SetPropertyDefault {
        name: "_Shininess".into(),
        value: json!(4),
    })
    .unwrap();
    assert!(s.is_dirty());
    assert!(s.undo());
    assert!(!s.is_dirty());
    let r = s.revision();
    assert!(s.redo());
    assert!(s.revision() > r);
}

#[test]
fn a_dropped_wire_offers_the_ports_that_take_it() {
    use matgraph_graph::Type;
    let names = |ty| -> Vec<String> {
        ports_accepting(ty)
            .iter()
            .map(|(d, p)| format!("{}.{}", d.op, p.name))
            .collect()
    };
    let float2 = names(Type::FLOAT2);
    assert!(float2.contains(&"sin.in".to_owned()), "{float2:?}");
    assert!(
        float2.contains(&"texture_sample.uv".to_owned()),
        "{float2:?}"
    );
    assert!(!float2.contains(&"lambert.albedo".to_owned()), "{float2:?}");
    let tex = names(Type::Texture2d);
    assert!(
        tex.contains(&"texture_sample.texture".to_owned()),
        "{tex:?}"
    );
    assert!(!tex.contains(&"sin.in".to_owned()), "{tex:?}");
}

/// The canvas's frames and notes live in the top-level `"editor"` object: set, undone to the
/// same bytes, written after the tests, ignored by the compiler, and never a non-object.
#[test]
fn editor_data_is_one_undoable_top_level_object() {
    let mut s = session();
    let (_, before) = s.doc().compile();
    let data = json!({
        "frames": [{ "title": "Lighting", "color": [70, 110, 160], "x": -20, "y": -40, "w": 600, "h": 400 }],
        "notes": [{ "text": "Shininess is in\nthe blackboard", "x": 0, "y": 500, "w": 220, "h": 90 }]
    });
    apply_undoable(
        &mut s,
        Command::SetEditorData {
            value: Some(data.clone()),
        },
    );
    assert_eq!(s.doc().top_field("editor"), Some(&data));
    let text = s.save_text();
    // Last, one field per line, each frame and note on a line of its own.
    let tail = format!(
        "  \"editor\": {{\n    \"frames\": [\n      {}\n    ],\n    \"notes\": [\n      {}\n    ]\n  }}\n}}\n",
        matgraph_graph::edit::write_value(&data["frames"][0]),
        matgraph_graph::edit::write_value(&data["notes"][0])
    );
    assert!(text.ends_with(&tail), "{text}");
    let reopened = Doc::open(&text).expect("reopens");
    assert_eq!(reopened.to_text(), text);
    let (_, after) = reopened.compile();
    assert_eq!(after.0.len(), before.0.len(), "{after:?}");
    let refused = s.apply(Command::SetEditorData {
        value: Some(json!([1, 2])),
    });
    assert!(refused.is_err());
    assert_eq!(s.save_text(), text);
}

/// A reroute point on a wire: the source (as written) goes into the point, the point into the
/// input, the point sits just before its reader in the document (the checker's order, so the
/// generated code, is unchanged: `editor/tests/organise.rs` compares the WGSL), one undo step,
/// and a reroute needs a wire.
#[test]
fn reroute_puts_a_point_on_the_wire_before_its_reader() {
    let mut s = session();
    let (reader, port, source) = s
        .doc()
        .nodes()
        .find_map(|n| {
            n.inputs().into_iter().find_map(|(p, i)| match i {
                Input::Wire(_) => Some((
                    n.id.to_owned(),
                    p.to_owned(),
                    n.fields()?.get("in")?.get(p)?.clone(),
                )),
                _ => None,
            })
        })
        .expect("a wire");
    let (_, before) = s.doc().compile();
    let applied = apply_undoable(
        &mut s,
        Command::Reroute {
            to: InPort::new(reader.clone(), port.clone()),
            at: Some([10.0, 20.0]),
        },
    );
    let point = applied.created[0].clone();
    let doc = s.doc();
    let ids: Vec<&str> = doc.nodes().map(|n| n.id).collect();
    let at = ids.iter().position(|id| *id == point).expect("added");
    assert_eq!(ids[at + 1], reader, "the point is just before its reader");
    let p = doc.node(&point).expect("added");
    assert_eq!(p.op(), Some("reroute"));
    assert_eq!(p.fields().and_then(|f| f["in"].get("in")), Some(&source));
    assert_eq!(p.position(), Some([10.0, 20.0]));
    match doc.node(&reader).and_then(|n| n.input(&port)) {
        Some(Input::Wire(w)) => assert_eq!(w.node, point),
        other => panic!("{other:?}"),
    }
    let (material, after) = doc.compile();
    assert!(material.is_some(), "{after:?}");
    assert_eq!(after.0.len(), before.0.len(), "{after:?}");
    let open = s
        .doc()
        .nodes()
        .find_map(|n| {
            let def = n.def()?;
            def.inputs
                .iter()
                .find(|i| n.input(i.name).is_none())
                .map(|i| InPort::new(n.id, i.name))
        })
        .expect("an open input");
    assert!(s.apply(Command::Reroute { to: open, at: None }).is_err());
}
