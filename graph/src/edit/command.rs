//! The commands: every edit the editor offers, as a value that [`Session::apply`] runs.
//!
//! A command reads the document, refuses with the reason when it cannot apply (nothing
//! changed), and otherwise changes slots through the [`Recorder`], which is what makes it
//! undoable. Ports, settings and their kinds come from the node's catalog definition, never
//! from a list here.
//!
//! [`Session::apply`]: super::Session::apply

use super::change::{Recorder, Slot};
use super::doc::{InPort, Input, OutPort};
use super::fragment;
use super::{Doc, EditError, refuse};
use crate::catalog::{self, NodeDef, SettingKind};
use crate::format::is_identifier;
use crate::source::parse_ref;
use crate::types::Type;
use serde_json::{Map, Value, json};

/// One edit of the document.
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    /// A node of catalog op `op`, with its required settings at their defaults, under a fresh
    /// id (`lambert_2`), at `at` on the canvas.
    AddNode { op: String, at: Option<[f64; 2]> },
    /// Removes nodes and every wire into or out of them.
    RemoveNodes { ids: Vec<String> },
    /// A wire `from -> to`; a wire already at `to` (or a literal) is replaced. Refused when
    /// [`Doc::can_connect`] refuses it, with the same reason.
    Connect { from: OutPort, to: InPort },
    /// Empties input `to` (a wire, a property or a literal): the port's default applies.
    Disconnect { to: InPort },
    /// Sets a setting of a node (`None`: remove it, so the catalog default applies).
    SetSetting {
        node: String,
        name: String,
        value: Option<Value>,
    },
    /// A literal (number, bool, 2 to 4 numbers) on an input that holds no wire or property.
    SetLiteral { to: InPort, value: Value },
    /// Moves nodes to canvas positions (the `"editor"` field's `x` and `y`).
    MoveNodes { moves: Vec<(String, [f64; 2])> },
    /// Lays the whole graph out ([`arrange`](super::arrange)): inputs on the left, outputs
    /// on the right, no two nodes overlapping. `sizes`: each node's (width, height) as the
    /// caller measured it; a node without one gets [`estimate_size`](super::estimate_size).
    /// One step, never merged with a move.
    Arrange { sizes: Option<super::layout::Sizes> },
    /// Replaces a node's whole JSON (the raw editor of a placeholder). Same id.
    ReplaceNode { id: String, json: Value },
    /// A node with this JSON under a new id, placed at `index` in the document's order (where
    /// the nodes it stands for were, so that the material lowers in the same order: the
    /// conversion of a selection to a subgraph).
    InsertNode {
        id: String,
        json: Value,
        index: usize,
    },
    /// Declares a property; `decl` from [`property_template`] or written by hand. `index`: its
    /// place on the blackboard (`None`: last).
    AddProperty {
        name: String,
        decl: Value,
        index: Option<usize>,
    },
    /// Renames a property, rewriting every `@from` source, every `property` node naming it and
    /// the tests' property values.
    RenameProperty { from: String, to: String },
    /// Changes a property's type (`range`, `color`, `float3`, `texture2d`, ...); the default is
    /// kept when it fits the new type, else the new type's template default.
    RetypeProperty { name: String, ty: String },
    /// Removes a property and every input that reads it (tests that set it are left to say so).
    RemoveProperty { name: String },
    /// Moves a property to `index` on the blackboard.
    MoveProperty { name: String, index: usize },
    /// Sets a property's default.
    SetPropertyDefault { name: String, value: Value },
    /// Sets another field of a property (`min`, `max`, `hdr`, `srgb`, `display`); `None` removes
    /// it.
    SetPropertyField {
        name: String,
        field: String,
        value: Option<Value>,
    },
    /// Sets the material's name (`None`: remove it).
    SetName { name: Option<String> },
    /// A reroute point (the catalog's pass-through, [`catalog::pass_through`]) on the wire into
    /// `to`, at `at`: the wire's source (port and swizzle kept) goes into the point, the point
    /// into `to`. The point is put in the document just before `to`'s node, so that the
    /// checker's topological order, and so the generated code, stay as they were.
    Reroute { to: InPort, at: Option<[f64; 2]> },
    /// Replaces the document's top-level `"editor"` object (the canvas's frames and notes,
    /// which the compiler ignores; `None`: remove it).
    SetEditorData { value: Option<Value> },
    /// Adds the nodes of a fragment ([`parse_fragment`](super::parse_fragment)) under fresh ids, moved by
    /// `offset`.
    Paste { text: String, offset: [f64; 2] },
    /// Copies nodes next to themselves (copy and paste as one step).
    Duplicate { ids: Vec<String>, offset: [f64; 2] },
}

/// What a command did that the caller needs: the ids it created (to select them).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Applied {
    pub created: Vec<String>,
}

/// Commands with the same key merge into one undo step while the step is open (a drag): moves
/// of the same nodes, values of the same literal, number setting, property default or field.
/// The editor calls [`Session::seal`](super::Session::seal) when the drag ends.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum CoalesceKey {
    Move(Vec<String>),
    Literal(InPort),
    Setting(String, String),
    PropertyDefault(String),
    PropertyField(String, String),
}

impl Command {
    /// The key under which this command joins an open step of the same key (a drag).
    pub fn coalesce_key(&self) -> Option<CoalesceKey> {
        Some(match self {
            Command::MoveNodes { moves } => {
                CoalesceKey::Move(moves.iter().map(|(id, _)| id.clone()).collect())
            }
            Command::SetLiteral { to, .. } => CoalesceKey::Literal(to.clone()),
            // A number is dragged; a choice is a click, a step of its own.
            Command::SetSetting {
                node,
                name,
                value: Some(Value::Number(_)),
            } => CoalesceKey::Setting(node.clone(), name.clone()),
            Command::SetPropertyDefault { name, .. } => CoalesceKey::PropertyDefault(name.clone()),
            Command::SetPropertyField { name, field, .. } => {
                CoalesceKey::PropertyField(name.clone(), field.clone())
            }
            _ => return None,
        })
    }

    /// A short name for the Edit menu.
    pub fn label(&self) -> &'static str {
        match self {
            Command::AddNode { .. } => "add node",
            Command::RemoveNodes { .. } => "delete",
            Command::Connect { .. } => "connect",
            Command::Disconnect { .. } => "disconnect",
            Command::SetSetting { .. } => "change setting",
            Command::SetLiteral { .. } => "change value",
            Command::MoveNodes { .. } => "move",
            Command::Arrange { .. } => "arrange",
            Command::ReplaceNode { .. } => "edit node",
            Command::InsertNode { .. } => "add node",
            Command::AddProperty { .. } => "add property",
            Command::RenameProperty { .. } => "rename property",
            Command::RetypeProperty { .. } => "change property type",
            Command::RemoveProperty { .. } => "delete property",
            Command::MoveProperty { .. } => "reorder properties",
            Command::SetPropertyDefault { .. } => "change property value",
            Command::SetPropertyField { .. } => "change property",
            Command::SetName { .. } => "rename material",
            Command::SetEditorData { .. } => "edit frames and notes",
            Command::Reroute { .. } => "reroute",
            Command::Paste { .. } => "paste",
            Command::Duplicate { .. } => "duplicate",
        }
    }

    pub(crate) fn run(self, rec: &mut Recorder) -> Result<Applied, EditError> {
        let mut applied = Applied::default();
        match self {
            Command::AddNode { op, at } => {
                let Some(def) = catalog::lookup(&op) else {
                    return refuse(format!("unknown op `{op}`"));
                };
                let id = rec.doc.fresh_id(def.op);
                let node = new_node(rec.doc, def, at);
                rec.set(Slot::Node(id.clone()), Some(node));
                applied.created.push(id);
            }
            Command::RemoveNodes { ids } => remove_nodes(rec, &ids)?,
            Command::Connect { from, to } => {
                rec.doc.can_connect(&from, &to).map_err(EditError)?;
                set_input(rec, &to, Value::String(from.source()))?;
            }
            Command::Disconnect { to } => {
                let node = node_object(rec.doc, &to.node)?;
                let mut node = node.clone();
                let had = node
                    .get_mut("in")
                    .and_then(Value::as_object_mut)
                    .and_then(|m| m.shift_remove(&to.port));
                if had.is_none() {
                    return Ok(applied);
                }
                if node
                    .get("in")
                    .and_then(Value::as_object)
                    .is_some_and(Map::is_empty)
                {
                    node.shift_remove("in");
                }
                rec.set(Slot::Node(to.node), Some(Value::Object(node)));
            }
            Command::SetSetting { node, name, value } => set_setting(rec, &node, &name, value)?,
            Command::SetLiteral { to, value } => {
                check_literal(&value)?;
                match rec.doc.input(&to) {
                    Some(Input::Wire(w)) => {
                        return refuse(format!(
                            "input `{}` of `{}` is connected to `{}`: disconnect it first",
                            to.port,
                            to.node,
                            w.source()
                        ));
                    }
                    Some(Input::Property { name, .. }) => {
                        return refuse(format!(
                            "input `{}` of `{}` reads `@{name}`: disconnect it first",
                            to.port, to.node
                        ));
                    }
                    _ => {}
                }
                set_input(rec, &to, value)?;
            }
            Command::MoveNodes { moves } => {
                for (id, pos) in moves {
                    move_node(rec, &id, pos)?;
                }
            }
            Command::Arrange { sizes } => {
                for (id, pos) in super::layout::arrange(rec.doc, sizes.as_ref()) {
                    let here = rec.doc.node(&id).and_then(|n| n.position());
                    if here != Some(pos) {
                        move_node(rec, &id, pos)?;
                    }
                }
            }
            Command::ReplaceNode { id, json } => {
                if !rec.doc.contains_node(&id) {
                    return refuse(format!("no node `{id}`"));
                }
                rec.set(Slot::Node(id), Some(json));
            }
            Command::InsertNode { id, json, index } => {
                if rec.doc.contains_node(&id) {
                    return refuse(format!("a node `{id}` exists already"));
                }
                if !crate::ident::is_identifier(&id) {
                    return refuse(format!("`{id}` is not an identifier"));
                }
                rec.place(Slot::Node(id.clone()), index, json);
                applied.created.push(id);
            }
            Command::AddProperty { name, decl, index } => {
                check_new_property_name(rec.doc, &name)?;
                if !decl.is_object() {
                    return refuse("a property is declared by an object ({ \"type\": ... })");
                }
                let at = index.unwrap_or(rec.doc.properties.len());
                rec.place(Slot::Property(name), at, decl);
                mark_section(rec, "properties");
            }
            Command::RenameProperty { from, to } => rename_property(rec, &from, &to)?,
            Command::RetypeProperty { name, ty } => {
                let old = property(rec.doc, &name)?.clone();
                let Some(mut decl) = property_template(&ty) else {
                    return refuse(format!(
                        "unknown property type `{ty}`: expected float, half, fixed, int, range, float2..4, vector, color, float4x4, texture2d or texturecube"
                    ));
                };
                retype_keep(&old, &mut decl);
                rec.set(Slot::Property(name), Some(decl));
            }
            Command::RemoveProperty { name } => {
                property(rec.doc, &name)?;
                rewrite_sources(rec, |s| {
                    let r = parse_ref(s).ok()?;
                    (r.property && r.name == name).then_some(None)
                });
                rec.set(Slot::Property(name), None);
            }
            Command::MoveProperty { name, index } => {
                let decl = property(rec.doc, &name)?.clone();
                rec.place(Slot::Property(name), index, decl);
            }
            Command::SetPropertyDefault { name, value } => {
                let mut decl = property(rec.doc, &name)?.clone();
                if !(value.is_number() || value.is_string() || value.is_array()) {
                    return refuse(
                        "a property default is a number, an array of numbers or a texture name",
                    );
                }
                if let Some(m) = decl.as_object_mut() {
                    insert_ranked(m, "default", value, PROPERTY_ORDER);
                }
                rec.set(Slot::Property(name), Some(decl));
            }
            Command::SetPropertyField { name, field, value } => {
                if !PROPERTY_ORDER.contains(&field.as_str())
                    || matches!(field.as_str(), "type" | "default")
                {
                    return refuse(format!(
                        "`{field}` is not a property field that can be set here (min, max, hdr, srgb, display)"
                    ));
                }
                let mut decl = property(rec.doc, &name)?.clone();
                if let Some(m) = decl.as_object_mut() {
                    match value {
                        Some(v) => insert_ranked(m, &field, v, PROPERTY_ORDER),
                        None => {
                            m.shift_remove(&field);
                        }
                    }
                }
                rec.set(Slot::Property(name), Some(decl));
            }
            Command::SetName { name } => {
                rec.set(Slot::Top("name".to_owned()), name.map(Value::String));
            }
            Command::Reroute { to, at } => {
                let source = match rec.doc.input(&to) {
                    // The source as written (`albedo.rgb`), not re-spelt.
                    Some(Input::Wire(_)) => rec
                        .doc
                        .node(&to.node)
                        .and_then(|n| n.fields()?.get("in")?.get(&to.port).cloned()),
                    _ => None,
                };
                let Some(source) = source else {
                    return refuse(format!("no wire into {}.{} to reroute", to.node, to.port));
                };
                let def = catalog::pass_through();
                let id = rec.doc.fresh_id(def.op);
                let mut node = new_node(rec.doc, def, at);
                if let (Value::Object(m), Some(port)) = (&mut node, def.inputs.first()) {
                    let mut ins = Map::new();
                    ins.insert(port.name.to_owned(), source);
                    insert_ranked(m, "in", Value::Object(ins), &["op", "in", "editor"]);
                }
                let index = rec
                    .doc
                    .nodes
                    .get_index_of(&to.node)
                    .unwrap_or(rec.doc.nodes.len());
                rec.place(Slot::Node(id.clone()), index, node);
                set_input(rec, &to, Value::String(id.clone()))?;
                applied.created.push(id);
            }
            Command::SetEditorData { value } => {
                if value.as_ref().is_some_and(|v| !v.is_object()) {
                    return refuse("the top-level `editor` field is an object");
                }
                rec.set(Slot::Top("editor".to_owned()), value);
            }
            Command::Paste { text, offset } => {
                let frag = fragment::parse_fragment(&text).map_err(EditError)?;
                applied.created = fragment::paste(rec, &frag, offset);
            }
            Command::Duplicate { ids, offset } => {
                for id in &ids {
                    if !rec.doc.contains_node(id) {
                        return refuse(format!("no node `{id}`"));
                    }
                }
                let frag = fragment::Fragment::of(rec.doc, &ids);
                applied.created = fragment::paste(rec, &frag, offset);
            }
        }
        Ok(applied)
    }
}

/// A property's fields in canonical order (new fields go to their place; fields already
/// written keep theirs): the format's list.
const PROPERTY_ORDER: &[&str] = crate::format::PROPERTY_FIELDS;

/// A fresh property declaration of type `ty` with a default value, as the blackboard's "add"
/// offers it. `None` for an unknown type name.
pub fn property_template(ty: &str) -> Option<Value> {
    use crate::format::{CUBE_DEFAULTS, PropertyType, TEXTURE_DEFAULTS};
    Some(match crate::format::property_type_named(ty)? {
        PropertyType::Range { .. } => {
            json!({ "type": ty, "min": 0, "max": 1, "default": 0.5 })
        }
        PropertyType::Color { .. } => json!({ "type": ty, "default": [1, 1, 1, 1] }),
        PropertyType::Texture2d => json!({ "type": ty, "default": TEXTURE_DEFAULTS[0] }),
        PropertyType::TextureCube => json!({ "type": ty, "default": CUBE_DEFAULTS[0] }),
        PropertyType::Value(Type::Vector { width: 1, .. }) => json!({ "type": ty, "default": 0 }),
        PropertyType::Value(Type::Vector { width, .. }) => {
            json!({ "type": ty, "default": vec![0; width as usize] })
        }
        PropertyType::Value(Type::Matrix { rows, cols, .. }) => {
            // The identity.
            let id: Vec<i32> = (0..rows * cols)
                .map(|i| i32::from(i % (cols + 1) == 0))
                .collect();
            json!({ "type": ty, "default": id })
        }
        PropertyType::Value(Type::Texture2d | Type::TextureCube) => return None,
    })
}

/// Keeps what still fits after a retype: the label, the range bounds, a default of the same
/// shape (a number stays a number, three components stay three).
fn retype_keep(old: &Value, new: &mut Value) {
    let (Some(old), Some(new)) = (old.as_object(), new.as_object_mut()) else {
        return;
    };
    let shape = |v: Option<&Value>| match v {
        Some(Value::Number(_)) => Some(1),
        Some(Value::Array(a)) if a.iter().all(Value::is_number) => Some(a.len()),
        _ => None,
    };
    if let Some(d) = old.get("default")
        && shape(Some(d)).is_some()
        && shape(Some(d)) == shape(new.get("default"))
    {
        new.insert("default".to_owned(), d.clone());
    }
    if new.get("type").and_then(Value::as_str) == Some("range") {
        for k in ["min", "max"] {
            if let Some(v) = old.get(k) {
                new.insert(k.to_owned(), v.clone());
            }
        }
    }
    if let Some(d) = old.get("display") {
        insert_ranked(new, "display", d.clone(), PROPERTY_ORDER);
    }
}

fn new_node(doc: &Doc, def: &NodeDef, at: Option<[f64; 2]>) -> Value {
    let mut m = Map::new();
    m.insert("op".to_owned(), Value::String(def.op.to_owned()));
    for s in def.settings.iter().filter(|s| s.required) {
        m.insert(s.name.to_owned(), required_setting_default(doc, s));
    }
    if let Some(at) = at {
        m.insert("editor".to_owned(), position_value(None, at));
    }
    Value::Object(m)
}

/// A value for a required setting: its catalog default, else the simplest valid value (a
/// `property` node names the first property, so a new one is already useful).
fn required_setting_default(doc: &Doc, s: &catalog::SettingDef) -> Value {
    if let Some(d) = s.default {
        return serde_json::from_str(d).unwrap_or_else(|_| Value::String(d.to_owned()));
    }
    match s.kind {
        SettingKind::Choice(c) => Value::String(c.first().copied().unwrap_or_default().to_owned()),
        SettingKind::Number { min, max } => Value::from(0f64.clamp(min, max)),
        SettingKind::Type => Value::String("float".to_owned()),
        SettingKind::Literal => Value::from(0),
        SettingKind::PropertyName => {
            Value::String(doc.properties.keys().next().cloned().unwrap_or_default())
        }
        SettingKind::Text if s.name == "mask" => Value::String("x".to_owned()),
        SettingKind::Text => Value::String(String::new()),
        SettingKind::Ports => Value::Object(Map::new()),
    }
}

/// The `"editor"` field with `x` and `y` set, other layout keys kept. Whole numbers: canvas
/// positions need no sub-pixel precision and fractions would make every drag a noisy diff.
fn position_value(old: Option<&Value>, at: [f64; 2]) -> Value {
    let mut m = match old {
        Some(Value::Object(m)) => m.clone(),
        _ => Map::new(),
    };
    let whole = |x: f64| {
        if x.is_finite() {
            Value::from(x.round() as i64)
        } else {
            Value::from(0)
        }
    };
    m.insert("x".to_owned(), whole(at[0]));
    m.insert("y".to_owned(), whole(at[1]));
    Value::Object(m)
}

fn move_node(rec: &mut Recorder, id: &str, at: [f64; 2]) -> Result<(), EditError> {
    // A node that is not even an object has no place for a position: a selection that holds
    // one still moves the rest.
    if rec.doc.nodes.get(id).is_some_and(|n| !n.is_object()) {
        return Ok(());
    }
    let mut node = node_object(rec.doc, id)?.clone();
    let e = position_value(node.get("editor"), at);
    node.insert("editor".to_owned(), e); // keeps its place, or goes last (where it belongs)
    rec.set(Slot::Node(id.to_owned()), Some(Value::Object(node)));
    Ok(())
}

fn node_object<'d>(doc: &'d Doc, id: &str) -> Result<&'d Map<String, Value>, EditError> {
    match doc.nodes.get(id) {
        None => refuse(format!("no node `{id}`")),
        Some(Value::Object(m)) => Ok(m),
        Some(_) => refuse(format!("node `{id}` is not an object")),
    }
}

fn known_node<'d>(
    doc: &'d Doc,
    id: &str,
) -> Result<(&'d Map<String, Value>, &'static NodeDef), EditError> {
    let m = node_object(doc, id)?;
    match doc.node(id).and_then(|n| n.def()) {
        Some(def) => Ok((m, def)),
        None => refuse(
            doc.node(id)
                .and_then(|n| n.problem())
                .unwrap_or_else(|| format!("node `{id}` is a placeholder")),
        ),
    }
}

fn property<'d>(doc: &'d Doc, name: &str) -> Result<&'d Value, EditError> {
    doc.properties
        .get(name)
        .map_or_else(|| refuse(format!("no property `{name}` is declared")), Ok)
}

fn check_new_property_name(doc: &Doc, name: &str) -> Result<(), EditError> {
    if !is_identifier(name) {
        return refuse(format!(
            "`{name}` is not an identifier: letters, digits and `_`, not starting with a digit, at most 64 characters"
        ));
    }
    if doc.properties.contains_key(name) {
        return refuse(format!("a property `{name}` already exists"));
    }
    Ok(())
}

/// Writes `value` at input `to` of a known node, the new key in catalog port order.
fn set_input(rec: &mut Recorder, to: &InPort, value: Value) -> Result<(), EditError> {
    let (node, def) = known_node(rec.doc, &to.node)?;
    if def.input(&to.port).is_none() {
        return refuse(unknown_input(def, &to.port));
    }
    let mut node = node.clone();
    let mut ins = match node.get("in") {
        Some(Value::Object(m)) => m.clone(),
        _ => Map::new(),
    };
    let order: Vec<&str> = def.inputs.iter().map(|p| p.name).collect();
    insert_ranked(&mut ins, &to.port, value, &order);
    insert_ranked(&mut node, "in", Value::Object(ins), &["op", "in", "editor"]);
    rec.set(Slot::Node(to.node.clone()), Some(Value::Object(node)));
    Ok(())
}

pub(crate) fn unknown_input(def: &NodeDef, port: &str) -> String {
    let names: Vec<&str> = def.inputs.iter().map(|p| p.name).collect();
    if names.is_empty() {
        format!("a `{}` node has no inputs", def.op)
    } else {
        format!(
            "`{}` has no input `{port}`; its inputs are: {}",
            def.op,
            names.join(", ")
        )
    }
}

/// Sets `key` in `m`: in place when present, else before the first key that `order` ranks
/// after it (keys `order` does not name rank with the settings, in the middle).
fn insert_ranked(m: &mut Map<String, Value>, key: &str, value: Value, order: &[&str]) {
    if let Some(v) = m.get_mut(key) {
        *v = value;
        return;
    }
    let rank = |k: &str| order.iter().position(|o| *o == k);
    let mine = rank(key);
    let at = m.keys().position(|k| match (rank(k), mine) {
        (Some(r), Some(me)) => r > me,
        // An unranked key (a setting) among ranked ones: settings come after `op` and before
        // `in` and `editor`.
        (Some(r), None) => order.get(r).is_some_and(|k| matches!(*k, "in" | "editor")),
        _ => false,
    });
    let mut rest: Vec<(String, Value)> = match at {
        Some(i) => m.drain_tail(i),
        None => Vec::new(),
    };
    m.insert(key.to_owned(), value);
    for (k, v) in rest.drain(..) {
        m.insert(k, v);
    }
}

trait DrainTail {
    fn drain_tail(&mut self, from: usize) -> Vec<(String, Value)>;
}

impl DrainTail for Map<String, Value> {
    /// Removes and returns the entries from index `from` on (serde_json's map has no insert at
    /// an index; these maps are a handful of keys).
    fn drain_tail(&mut self, from: usize) -> Vec<(String, Value)> {
        let keys: Vec<String> = self.keys().skip(from).cloned().collect();
        keys.into_iter()
            .filter_map(|k| self.remove(&k).map(|v| (k, v)))
            .collect()
    }
}

fn check_literal(v: &Value) -> Result<(), EditError> {
    match v {
        Value::Number(_) | Value::Bool(_) => Ok(()),
        Value::Array(a) if (2..=4).contains(&a.len()) && a.iter().all(Value::is_number) => Ok(()),
        _ => refuse("a literal is a number, a boolean, or an array of 2 to 4 numbers"),
    }
}

fn set_setting(
    rec: &mut Recorder,
    id: &str,
    name: &str,
    value: Option<Value>,
) -> Result<(), EditError> {
    let (node, def) = known_node(rec.doc, id)?;
    let Some(s) = def.setting(name) else {
        let names: Vec<&str> = def.settings.iter().map(|s| s.name).collect();
        return refuse(if names.is_empty() {
            format!("a `{}` node has no settings", def.op)
        } else {
            format!(
                "`{}` has no setting `{name}`; its settings are: {}",
                def.op,
                names.join(", ")
            )
        });
    };
    let mut node = node.clone();
    match value {
        None if s.required => {
            return refuse(format!("`{name}` of a `{}` node is required", def.op));
        }
        None => {
            node.shift_remove(name);
        }
        Some(v) => {
            check_setting(def, s, &v)?;
            insert_ranked(&mut node, name, v, &["op", "in", "editor"]);
        }
    }
    rec.set(Slot::Node(id.to_owned()), Some(Value::Object(node)));
    Ok(())
}

/// The setting's kind, checked as the parser would (so a refused value says why at once,
/// rather than as a diagnostic after the next compile).
fn check_setting(def: &NodeDef, s: &catalog::SettingDef, v: &Value) -> Result<(), EditError> {
    let name = s.name;
    match s.kind {
        SettingKind::Choice(choices) => match v.as_str() {
            Some(c) if choices.contains(&c) => Ok(()),
            _ => refuse(format!(
                "`{name}` of `{}` is one of: {}",
                def.op,
                choices.join(", ")
            )),
        },
        SettingKind::Number { min, max } => match v.as_f64() {
            Some(x) if (min..=max).contains(&x) => Ok(()),
            _ => refuse(format!(
                "`{name}` of `{}` is a number in [{min}, {max}]",
                def.op
            )),
        },
        SettingKind::Type => match v.as_str().and_then(Type::parse) {
            Some(_) => Ok(()),
            None => refuse(format!(
                "`{name}` of `{}` is a type name (float3, half, ...)",
                def.op
            )),
        },
        SettingKind::Literal => check_literal(v),
        SettingKind::Text | SettingKind::PropertyName => match v {
            Value::String(_) => Ok(()),
            _ => refuse(format!("`{name}` of `{}` is a string", def.op)),
        },
        SettingKind::Ports => match v.as_object() {
            Some(m)
                if m.values()
                    .all(|t| t.as_str().and_then(Type::parse).is_some()) =>
            {
                Ok(())
            }
            _ => refuse(format!(
                "`{name}` of `{}` is an object of names to type names",
                def.op
            )),
        },
    }
}

/// Rewrites every source string of every node: `f` returns `Some(Some(new))` to replace it,
/// `Some(None)` to remove the input, `None` to keep it.
pub(crate) fn rewrite_sources(rec: &mut Recorder, f: impl Fn(&str) -> Option<Option<String>>) {
    let mut updates = Vec::new();
    for (id, node) in &rec.doc.nodes {
        let Some(ins) = node.get("in").and_then(Value::as_object) else {
            continue;
        };
        let mut changed = false;
        let mut new_ins = Map::new();
        for (port, v) in ins {
            match v.as_str().and_then(&f) {
                None => {
                    new_ins.insert(port.clone(), v.clone());
                }
                Some(Some(s)) => {
                    changed = true;
                    new_ins.insert(port.clone(), Value::String(s));
                }
                Some(None) => changed = true,
            }
        }
        if changed {
            let mut node = node.as_object().cloned().unwrap_or_default();
            if new_ins.is_empty() {
                node.shift_remove("in");
            } else {
                node.insert("in".to_owned(), Value::Object(new_ins));
            }
            updates.push((id.clone(), Value::Object(node)));
        }
    }
    for (id, node) in updates {
        rec.set(Slot::Node(id), Some(node));
    }
}

fn remove_nodes(rec: &mut Recorder, ids: &[String]) -> Result<(), EditError> {
    for id in ids {
        if !rec.doc.contains_node(id) {
            return refuse(format!("no node `{id}`"));
        }
    }
    let gone: std::collections::HashSet<&str> = ids.iter().map(String::as_str).collect();
    rewrite_sources(rec, |s| {
        let r = parse_ref(s).ok()?;
        (!r.property && gone.contains(r.name)).then_some(None)
    });
    for id in ids {
        rec.set(Slot::Node(id.clone()), None);
    }
    Ok(())
}

fn rename_property(rec: &mut Recorder, from: &str, to: &str) -> Result<(), EditError> {
    let decl = property(rec.doc, from)?.clone();
    if from == to {
        return Ok(());
    }
    check_new_property_name(rec.doc, to)?;
    let index = rec.doc.properties.get_index_of(from).unwrap_or(0);
    rec.set(Slot::Property(from.to_owned()), None);
    rec.place(Slot::Property(to.to_owned()), index, decl);
    // `@from` and `@from.rgb` become `@to` and `@to.rgb`.
    rewrite_sources(rec, |s| {
        let r = parse_ref(s).ok()?;
        if !(r.property && r.name == from) {
            return None;
        }
        let mut out = format!("@{to}");
        for part in &r.rest {
            out.push('.');
            out.push_str(part);
        }
        Some(Some(out))
    });
    // Nodes that name it in a setting (`property`): the catalog marks such a setting as a
    // `PropertyName`, read through each node's definition rather than its op name.
    let named: Vec<(String, Value)> = rec
        .doc
        .nodes()
        .filter_map(|n| {
            let setting = n.def()?.settings.iter().find(|s| {
                matches!(s.kind, SettingKind::PropertyName)
                    && n.setting(s.name).and_then(Value::as_str) == Some(from)
            })?;
            let mut json = n.json.clone();
            json[setting.name] = Value::String(to.to_owned());
            Some((n.id.to_owned(), json))
        })
        .collect();
    for (id, n) in named {
        rec.set(Slot::Node(id), Some(n));
    }
    // The tests set properties by name.
    if let Some(Value::Array(tests)) = rec.doc.top.get("tests") {
        let mut tests = tests.clone();
        let mut changed = false;
        for t in &mut tests {
            if let Some(Value::Object(props)) = t.get_mut("properties")
                && props.contains_key(from)
            {
                let renamed: Map<String, Value> = std::mem::take(props)
                    .into_iter()
                    .map(|(k, v)| (if k == from { to.to_owned() } else { k }, v))
                    .collect();
                *props = renamed;
                changed = true;
            }
        }
        if changed {
            rec.set(Slot::Top("tests".to_owned()), Some(Value::Array(tests)));
        }
    }
    Ok(())
}

/// The section's marker in `top`, so that a first property in a file without `properties`
/// is written (the writer writes non-empty sections anyway; the marker keeps an emptied one).
fn mark_section(rec: &mut Recorder, key: &str) {
    if !rec.doc.top.contains_key(key) {
        let at = rec
            .doc
            .top
            .get_index_of("nodes")
            .unwrap_or(rec.doc.top.len());
        rec.place(Slot::Top(key.to_owned()), at, Value::Null);
    }
}
