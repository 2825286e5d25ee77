//! Random edit sequences through the editing model: every command kind, seals, groups, undos and
//! redos in between, applied to an example. Whatever the sequence:
//! - a refused command leaves the text as it was;
//! - undoing everything gives back the saved text byte for byte (and the session is clean);
//! - redoing everything gives back the text of the last state, byte for byte, and each redo
//!   step the text its undo left;
//! - every state saves, reopens as the same document and saves again to the same bytes.
//!
//! The sequence is raw numbers that `action` reads against the document as it is at that point
//! (which node, which port, which property), so shrinking keeps a failing case meaningful.

use matgraph_graph::catalog::{self, SettingKind};
use matgraph_graph::edit::{Command, Doc, InPort, Input, OutPort, Session, property_template};
use proptest::prelude::*;
use serde_json::{Value, json};

const EXAMPLES: &[(&str, &str)] = &[
    (
        "phong_by_hand",
        include_str!("../../examples/phong_by_hand.json"),
    ),
    (
        "bumped_specular",
        include_str!("../../examples/bumped_specular.json"),
    ),
    ("rim_light", include_str!("../../examples/rim_light.json")),
];

/// One step of a sequence: which kind of action, and three numbers that pick its operands.
#[derive(Clone, Copy, Debug)]
struct Choice {
    kind: u8,
    a: u32,
    b: u32,
    c: u32,
}

/// What a step does to the session.
#[derive(Debug)]
enum Action {
    Apply(Command),
    Seal,
    BeginGroup,
    EndGroup,
    Undo,
    Redo,
}

const KINDS: u8 = 25;

fn pick<T: Clone>(items: &[T], n: u32) -> Option<T> {
    (!items.is_empty()).then(|| items[n as usize % items.len()].clone())
}

fn node_ids(doc: &Doc) -> Vec<String> {
    doc.nodes().map(|n| n.id.to_owned()).collect()
}

fn property_names(doc: &Doc) -> Vec<String> {
    doc.properties().map(|(n, _)| n.to_owned()).collect()
}

/// Input ports of a known node, by its catalog definition.
fn inputs_of(doc: &Doc, id: &str) -> Vec<InPort> {
    doc.node(id)
        .and_then(|n| n.def())
        .map(|d| d.inputs.iter().map(|p| InPort::new(id, p.name)).collect())
        .unwrap_or_default()
}

/// A number that is not always a whole one (fractions must survive save and reopen).
fn number(n: u32) -> Value {
    json!(f64::from(n % 41) * 0.125 - 2.0)
}

fn literal(n: u32) -> Value {
    match n % 4 {
        0 => number(n / 4),
        1 => json!(n.is_multiple_of(2)),
        2 => json!([number(n / 3), number(n / 5)]),
        _ => json!([number(n / 3), number(n / 5), number(n / 7)]),
    }
}

/// Some ids of the document (one to three), or a made-up one now and then.
fn some_ids(doc: &Doc, a: u32, b: u32) -> Vec<String> {
    let ids = node_ids(doc);
    if ids.is_empty() || a.is_multiple_of(13) {
        return vec!["no_such_node".into()];
    }
    let count = 1 + (b % 3) as usize;
    let mut out: Vec<String> = Vec::new();
    for k in 0..count {
        let id = ids[(a as usize + k * (b as usize % 5 + 1)) % ids.len()].clone();
        if !out.contains(&id) {
            out.push(id);
        }
    }
    out
}

/// A wire the document accepts, when some output of `from` fits some input of `to`; tried from
/// a rotating start so that different ports come up.
fn wire(doc: &Doc, from: &str, to: &str, start: u32) -> Option<(OutPort, InPort)> {
    let outputs: Vec<&str> = doc
        .node(from)?
        .def()?
        .outputs
        .iter()
        .map(|o| o.name)
        .collect();
    let inputs = inputs_of(doc, to);
    let pairs: Vec<(OutPort, InPort)> = outputs
        .iter()
        .flat_map(|o| {
            inputs
                .iter()
                .map(move |i| (OutPort::port(from, *o), i.clone()))
        })
        .collect();
    (0..pairs.len())
        .map(|k| &pairs[(start as usize + k) % pairs.len()])
        .find(|(o, i)| doc.can_connect(o, i).is_ok())
        .cloned()
}

fn setting_value(kind: SettingKind, n: u32) -> Value {
    match kind {
        SettingKind::Choice(words) => json!(words[n as usize % words.len()]),
        SettingKind::Number { min, max } => {
            let t = f64::from(n % 9) / 8.0;
            let hi = if max.is_finite() {
                max
            } else {
                min.max(0.0) + 64.0
            };
            let lo = if min.is_finite() { min } else { hi - 64.0 };
            json!(lo + (hi - lo) * t)
        }
        SettingKind::Type => json!(["float", "half3", "fixed4", "float2", "int"][n as usize % 5]),
        SettingKind::Literal => literal(n),
        SettingKind::Text | SettingKind::PropertyName => {
            json!(["x", "rgb", "zyx", "", "_Shininess"][n as usize % 5])
        }
        SettingKind::Ports => [
            json!({}),
            json!({"x": "float3"}),
            json!({"k": "half", "v": "float2"}),
        ][n as usize % 3]
            .clone(),
    }
}

const PROPERTY_TYPES: &[&str] = &[
    "float",
    "half",
    "fixed",
    "int",
    "range",
    "float2",
    "float3",
    "color",
    "vector",
    "float4x4",
    "texture2d",
    "texturecube",
    "bogus",
];

/// The action that step `ch` stands for on the document as it is now.
fn action(doc: &Doc, ch: Choice) -> Action {
    let Choice { kind, a, b, c } = ch;
    let ids = node_ids(doc);
    let props = property_names(doc);
    let new_name = |n: u32| format!("p{}", n % 4);
    let at = |n: u32| [f64::from(n % 900) * 0.75 - 100.0, f64::from(n % 613) * 1.5];
    let cmd = match kind {
        0 => {
            let ops: Vec<&str> = catalog::all().iter().map(|d| d.op).collect();
            Command::AddNode {
                op: pick(&ops, a).unwrap_or("lambert").to_owned(),
                at: (!b.is_multiple_of(4)).then(|| at(c)),
            }
        }
        1 => Command::RemoveNodes {
            ids: some_ids(doc, a, b),
        },
        2 | 3 => {
            let (Some(from), Some(to)) = (pick(&ids, a), pick(&ids, b)) else {
                return Action::Seal;
            };
            match wire(doc, &from, &to, c) {
                // Now and then with a swizzle, which may or may not fit.
                Some((o, i)) if c.is_multiple_of(5) => Command::Connect {
                    from: o.with_swizzle(["x", "xy", "rgb", "w"][(c / 5) as usize % 4]),
                    to: i,
                },
                Some((o, i)) => Command::Connect { from: o, to: i },
                None => Command::Connect {
                    from: OutPort::node(from),
                    to: pick(&inputs_of(doc, &to), c).unwrap_or(InPort::new(to, "a")),
                },
            }
        }
        4 => {
            let Some(id) = pick(&ids, a) else {
                return Action::Seal;
            };
            let port = pick(&inputs_of(doc, &id), b).unwrap_or(InPort::new(id, "nothing"));
            Command::Disconnect { to: port }
        }
        5 => {
            let Some(id) = pick(&ids, a) else {
                return Action::Seal;
            };
            let settings = doc
                .node(&id)
                .and_then(|n| n.def())
                .map(|d| d.settings)
                .unwrap_or_default();
            match pick(settings, b) {
                Some(s) => Command::SetSetting {
                    node: id,
                    name: s.name.to_owned(),
                    value: (!c.is_multiple_of(6)).then(|| setting_value(s.kind, c)),
                },
                None => Command::SetSetting {
                    node: id,
                    name: "method".into(),
                    value: Some(json!("exact")),
                },
            }
        }
        6 => {
            let Some(id) = pick(&ids, a) else {
                return Action::Seal;
            };
            // A literal where the input holds none (a connected input refuses it).
            let ports = inputs_of(doc, &id);
            let free: Vec<InPort> = ports
                .iter()
                .filter(|p| !matches!(doc.input(p), Some(Input::Wire(_) | Input::Property { .. })))
                .cloned()
                .collect();
            let to = pick(&free, b)
                .or_else(|| pick(&ports, b))
                .unwrap_or(InPort::new(id, "a"));
            Command::SetLiteral {
                to,
                value: literal(c),
            }
        }
        7 | 8 => Command::MoveNodes {
            moves: some_ids(doc, a, b)
                .into_iter()
                .enumerate()
                .map(|(k, id)| (id, at(c.wrapping_add(k as u32 * 97))))
                .collect(),
        },
        9 => Command::Arrange { sizes: None },
        10 => {
            let Some(id) = pick(&ids, a) else {
                return Action::Seal;
            };
            let mut json = doc.node(&id).map(|n| n.json.clone()).unwrap_or(json!({}));
            match b % 3 {
                // A node the catalog does not know: kept verbatim as a placeholder.
                0 => json = json!({ "op": "no_such_op", "in": { "a": 1 } }),
                1 => {
                    if let Some(m) = json.as_object_mut() {
                        m.insert("label".into(), json!(format!("note {c}")));
                    }
                }
                _ => json = json!(c),
            }
            Command::ReplaceNode { id, json }
        }
        11 => {
            let ty = PROPERTY_TYPES[b as usize % PROPERTY_TYPES.len()];
            Command::AddProperty {
                name: if a.is_multiple_of(7) {
                    "1bad".into()
                } else {
                    new_name(a)
                },
                decl: property_template(ty).unwrap_or(json!(ty)),
                index: (!c.is_multiple_of(3)).then_some(c as usize % (props.len() + 2)),
            }
        }
        12 => Command::RenameProperty {
            from: pick(&props, a).unwrap_or_else(|| new_name(a)),
            to: if b.is_multiple_of(4) {
                pick(&props, b).unwrap_or_else(|| new_name(b))
            } else {
                new_name(b)
            },
        },
        13 => Command::RetypeProperty {
            name: pick(&props, a).unwrap_or_else(|| new_name(a)),
            ty: PROPERTY_TYPES[b as usize % PROPERTY_TYPES.len()].to_owned(),
        },
        14 => Command::RemoveProperty {
            name: pick(&props, a).unwrap_or_else(|| new_name(a)),
        },
        15 => Command::MoveProperty {
            name: pick(&props, a).unwrap_or_else(|| new_name(a)),
            index: b as usize % (props.len() + 2),
        },
        16 => Command::SetPropertyDefault {
            name: pick(&props, a).unwrap_or_else(|| new_name(a)),
            value: match b % 4 {
                0 => number(c),
                1 => json!([number(c), number(c / 2), number(c / 3), 1]),
                2 => json!("white"),
                _ => json!(true),
            },
        },
        17 => Command::SetPropertyField {
            name: pick(&props, a).unwrap_or_else(|| new_name(a)),
            field: ["min", "max", "hdr", "srgb", "display", "type"][b as usize % 6].to_owned(),
            value: match c % 4 {
                0 => None,
                1 => Some(number(c)),
                2 => Some(json!(c.is_multiple_of(2))),
                _ => Some(json!(format!("Label {c}"))),
            },
        },
        // Now and then the editor's frames and notes, or a reroute point on a wire.
        18 if b.is_multiple_of(4) => Command::SetEditorData {
            value: (!a.is_multiple_of(3)).then(|| {
                serde_json::json!({ "frames": [{ "title": format!("f{c}"), "x": 0, "y": 0, "w": 100, "h": 80 }] })
            }),
        },
        18 if b % 4 == 1 => {
            let Some(to) = pick(&ids, a) else {
                return Action::Seal;
            };
            let wired: Vec<InPort> = inputs_of(doc, &to)
                .into_iter()
                .filter(|p| matches!(doc.input(p), Some(matgraph_graph::edit::Input::Wire(_))))
                .collect();
            match pick(&wired, c).or_else(|| pick(&inputs_of(doc, &to), c)) {
                Some(to) => Command::Reroute {
                    to,
                    at: Some(at(c)),
                },
                None => return Action::Seal,
            }
        }
        18 => Command::SetName {
            name: (!a.is_multiple_of(3)).then(|| format!("material {b}")),
        },
        19 => Command::Paste {
            text: if a.is_multiple_of(5) {
                "{ not json".to_owned()
            } else {
                doc.copy_fragment(&some_ids(doc, b, c))
            },
            offset: [f64::from(c % 50) + 0.5, -f64::from(b % 30)],
        },
        20 => Command::Duplicate {
            ids: some_ids(doc, a, b),
            offset: [40.0, f64::from(c % 7) * 10.0],
        },
        21 => return Action::Seal,
        22 if a.is_multiple_of(2) => return Action::BeginGroup,
        22 => return Action::EndGroup,
        23 => return Action::Undo,
        _ => return Action::Redo,
    };
    Action::Apply(cmd)
}

fn choices() -> impl Strategy<Value = Vec<Choice>> {
    prop::collection::vec(
        (0..KINDS, any::<u32>(), any::<u32>(), any::<u32>()).prop_map(|(kind, a, b, c)| Choice {
            kind,
            a,
            b,
            c,
        }),
        1..28,
    )
}

/// The session's document saves, reopens as the same document (nothing the writer drops) and
/// saves again to the same bytes.
fn reopens_to_the_same_bytes(s: &Session) -> Result<(), TestCaseError> {
    let text = s.save_text();
    let doc = Doc::open(&text).map_err(|e| TestCaseError::fail(format!("reopen: {e}\n{text}")))?;
    prop_assert!(
        &doc == s.doc(),
        "reopened, not the same document:\n{}",
        text
    );
    prop_assert_eq!(doc.to_text(), text);
    Ok(())
}

fn run(example: usize, steps: &[Choice]) -> Result<(), TestCaseError> {
    let (name, file) = EXAMPLES[example];
    let doc = Doc::open(file).map_err(|e| TestCaseError::fail(format!("{name}: {e}")))?;
    let saved = doc.to_text();
    prop_assert_eq!(&saved, file, "{} is not in the canonical form", name);
    let mut s = Session::new(doc);
    let mut depth = 0usize;
    for &ch in steps {
        let before = s.save_text();
        match action(s.doc(), ch) {
            Action::Apply(cmd) => {
                let shown = format!("{cmd:?}");
                if let Err(e) = s.apply(cmd) {
                    prop_assert_eq!(
                        s.save_text(),
                        before,
                        "the refused {} ({}) changed the document",
                        shown,
                        e
                    );
                }
            }
            Action::Seal => s.seal(),
            Action::BeginGroup => {
                s.begin_group();
                depth += 1;
            }
            Action::EndGroup => {
                s.end_group();
                depth = depth.saturating_sub(1);
            }
            Action::Undo => {
                // Undo and redo close every open group.
                s.undo();
                depth = 0;
            }
            Action::Redo => {
                s.redo();
                depth = 0;
            }
        }
    }
    for _ in 0..depth {
        s.end_group();
    }
    let end = s.save_text();
    let redo_pending = s.can_redo();
    while s.redo() {}
    let top = s.save_text();
    if !redo_pending {
        prop_assert_eq!(&top, &end, "redo with nothing undone changed the document");
    }

    // Undo everything, step by step: back to the saved bytes, and clean.
    let mut undone = vec![top.clone()];
    while s.undo() {
        undone.push(s.save_text());
    }
    prop_assert_eq!(
        undone.last(),
        Some(&saved),
        "undo all is not the saved text"
    );
    prop_assert!(!s.is_dirty(), "undone to the saved state, still dirty");

    // Redo everything: each step gives the text its undo came from.
    let mut redone = vec![s.save_text()];
    reopens_to_the_same_bytes(&s)?;
    while s.redo() {
        redone.push(s.save_text());
        reopens_to_the_same_bytes(&s)?;
    }
    undone.reverse();
    prop_assert_eq!(redone.len(), undone.len(), "redo steps against undo steps");
    for (k, (r, u)) in redone.iter().zip(&undone).enumerate() {
        prop_assert_eq!(
            r,
            u,
            "state {} of {}: redo and undo disagree",
            k,
            undone.len() - 1
        );
    }
    prop_assert_eq!(&s.save_text(), &top);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn random_edits_undo_redo_and_save_byte_exactly(
        example in 0..EXAMPLES.len(),
        steps in choices(),
    ) {
        run(example, &steps)?;
    }
}

/// The action reader covers every kind, and most generated commands apply (a sequence of only
/// refusals would prove nothing): over a fixed spread of choices on each example, every command
/// kind applies at least once.
#[test]
fn the_sequences_reach_every_command_kind() {
    let mut applied: Vec<&'static str> = Vec::new();
    for (_, file) in EXAMPLES {
        let mut s = Session::new(Doc::open(file).expect("the example opens"));
        for k in 0..400u32 {
            let ch = Choice {
                kind: (k % u32::from(KINDS)) as u8,
                a: k.wrapping_mul(2_654_435_761),
                b: k.wrapping_mul(40_503).wrapping_add(7),
                c: k.wrapping_mul(97).wrapping_add(k / 25),
            };
            if let Action::Apply(cmd) = action(s.doc(), ch) {
                let label = cmd.label();
                if s.apply(cmd).is_ok() && !applied.contains(&label) {
                    applied.push(label);
                }
            }
        }
    }
    applied.sort_unstable();
    let mut all: Vec<&str> = vec![
        "add node",
        "delete",
        "connect",
        "disconnect",
        "change setting",
        "change value",
        "move",
        "arrange",
        "edit node",
        "add property",
        "rename property",
        "change property type",
        "delete property",
        "reorder properties",
        "change property value",
        "change property",
        "rename material",
        "paste",
        "duplicate",
        "edit frames and notes",
        "reroute",
    ];
    all.sort_unstable();
    assert_eq!(applied, all);
}
