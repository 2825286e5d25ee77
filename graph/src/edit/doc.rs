//! [`Doc`]: the editable document, its node views and port addresses, and opening text.

use crate::catalog::{self, NodeDef};
use crate::format::is_identifier;
use crate::source::parse_ref;
use indexmap::IndexMap;
use serde_json::{Map, Value};

/// An editable material document: the JSON of each section, in document order.
///
/// `properties` and `nodes` are keyed maps (their order is the file's order and is kept); every
/// other top-level field (`matgraph`, `name`, `tests`, `editor`, `$schema`, and any field the
/// compiler would reject) is kept in `top`, also verbatim.
#[derive(Clone, Debug)]
pub struct Doc {
    pub(crate) top: IndexMap<String, Value>,
    pub(crate) properties: IndexMap<String, Value>,
    pub(crate) nodes: IndexMap<String, Value>,
    /// What opening noticed that saving will change (not part of the document's value).
    pub(crate) warnings: Vec<String>,
    /// The folder of the document's file, which subgraph paths are relative to (not part of
    /// the document's value; `None`: the current directory).
    pub(crate) folder: Option<std::path::PathBuf>,
}

/// Two documents are equal when they hold the same JSON; how they were opened does not count.
impl PartialEq for Doc {
    fn eq(&self, other: &Doc) -> bool {
        self.top == other.top && self.properties == other.properties && self.nodes == other.nodes
    }
}

/// A file that could not be opened at all: not JSON, or not an object with object sections.
/// `line` and `col` are 1-based, counted as an editor shows them (columns in characters).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OpenError {
    pub message: String,
    pub line: usize,
    pub col: usize,
}

impl std::fmt::Display for OpenError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}: {}", self.line, self.col, self.message)
    }
}

impl std::error::Error for OpenError {}

/// An output to draw a wire from: `node`, `node.port`, with an optional swizzle
/// (`tex.rgb`, `split.r`).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct OutPort {
    pub node: String,
    /// `None`: the node's first (default) output.
    pub port: Option<String>,
    pub swizzle: Option<String>,
}

/// An input port of a node.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct InPort {
    pub node: String,
    pub port: String,
}

impl OutPort {
    pub fn node(node: impl Into<String>) -> Self {
        OutPort {
            node: node.into(),
            port: None,
            swizzle: None,
        }
    }

    pub fn port(node: impl Into<String>, port: impl Into<String>) -> Self {
        OutPort {
            node: node.into(),
            port: Some(port.into()),
            swizzle: None,
        }
    }

    pub fn with_swizzle(mut self, swizzle: impl Into<String>) -> Self {
        self.swizzle = Some(swizzle.into());
        self
    }

    /// The source string written in the document (`node.port.swizzle`). With no port, a
    /// swizzle is written as `node.rgb`, which the compiler reads as a port when the node has an
    /// output of that name (as `split`'s `r`); give the port to be explicit.
    pub fn source(&self) -> String {
        let mut s = self.node.clone();
        for part in [&self.port, &self.swizzle].into_iter().flatten() {
            s.push('.');
            s.push_str(part);
        }
        s
    }
}

impl InPort {
    pub fn new(node: impl Into<String>, port: impl Into<String>) -> Self {
        InPort {
            node: node.into(),
            port: port.into(),
        }
    }
}

/// What an input holds, read from the document.
#[derive(Clone, Debug, PartialEq)]
pub enum Input {
    /// A wire from a node's output.
    Wire(OutPort),
    /// A property (`@name`), with an optional swizzle.
    Property {
        name: String,
        swizzle: Option<String>,
    },
    /// A literal (number, array of numbers, boolean), edited inline.
    Literal(Value),
    /// Something the compiler will reject (a malformed source string, a string that is not an
    /// identifier, null, an object): shown as it is, kept verbatim.
    Invalid(Value),
}

/// A node of a [`Doc`], read against its catalog definition.
#[derive(Clone, Copy, Debug)]
pub struct NodeView<'d> {
    pub id: &'d str,
    pub json: &'d Value,
    /// The document's folder (a subgraph node's file is relative to it).
    pub folder: Option<&'d std::path::Path>,
}

impl<'d> NodeView<'d> {
    /// The node's fields, when it is an object.
    pub fn fields(&self) -> Option<&'d Map<String, Value>> {
        self.json.as_object()
    }

    pub fn op(&self) -> Option<&'d str> {
        self.fields()?.get("op")?.as_str()
    }

    /// The catalog definition: its ports, settings and docs. `None` for a placeholder. A node
    /// that declares its ports has them: a custom function its `inputs` and `outputs`, a
    /// subgraph node its file's (read again when the file changes); while they cannot be read,
    /// the catalog's bare definition.
    pub fn def(&self) -> Option<&'static NodeDef> {
        let def = catalog::lookup(self.op()?)?;
        if catalog::custom::is_custom(def) {
            return Some(catalog::custom::from_json(self.json).unwrap_or(def));
        }
        if catalog::subgraph::is_subgraph(def) {
            let graph = self.setting(catalog::subgraph::GRAPH)?.as_str();
            let path = graph.map(|g| self.folder.unwrap_or(std::path::Path::new("")).join(g));
            return Some(
                path.and_then(|p| crate::check::subgraph_ports(&p))
                    .unwrap_or(def),
            );
        }
        Some(def)
    }

    /// Why this node is a placeholder (kept verbatim, shown with this message), or `None` for
    /// a node whose op the catalog knows. Field-level problems of a known node (an unknown
    /// setting, a bad value) are the compiler's to report; the node stays editable.
    pub fn problem(&self) -> Option<String> {
        let Some(fields) = self.fields() else {
            return Some(format!("node `{}` must be an object", self.id));
        };
        match fields.get("op") {
            None => Some(format!("node `{}` has no `op`", self.id)),
            Some(Value::String(op)) if catalog::lookup(op).is_none() => {
                let names: Vec<&str> = catalog::all().iter().map(|d| d.op).collect();
                Some(match crate::format::closest(op, &names) {
                    Some(best) => format!("unknown op `{op}` (did you mean `{best}`?)"),
                    None => format!("unknown op `{op}`"),
                })
            }
            Some(Value::String(_)) => None,
            Some(_) => Some(format!("the `op` of node `{}` must be a string", self.id)),
        }
    }

    pub fn is_placeholder(&self) -> bool {
        self.def().is_none()
    }

    /// What is written at input `port`, if anything.
    pub fn input(&self, port: &str) -> Option<Input> {
        let v = self.fields()?.get("in")?.as_object()?.get(port)?;
        Some(read_input(v))
    }

    /// Every written input, in document order.
    pub fn inputs(&self) -> Vec<(&'d str, Input)> {
        let Some(m) = self
            .fields()
            .and_then(|f| f.get("in"))
            .and_then(Value::as_object)
        else {
            return Vec::new();
        };
        m.iter().map(|(k, v)| (k.as_str(), read_input(v))).collect()
    }

    /// The setting as written (`None`: not written, so the catalog default applies).
    pub fn setting(&self, name: &str) -> Option<&'d Value> {
        if matches!(name, "op" | "in" | "editor") {
            return None;
        }
        self.fields()?.get(name)
    }

    /// The node's canvas position from its `"editor"` field.
    pub fn position(&self) -> Option<[f64; 2]> {
        let e = self.fields()?.get("editor")?;
        Some([e.get("x")?.as_f64()?, e.get("y")?.as_f64()?])
    }

    /// The ids of the nodes this node reads (each once, in input order).
    pub fn sources(&self) -> Vec<&'d str> {
        let mut out: Vec<&str> = Vec::new();
        if let Some(m) = self
            .fields()
            .and_then(|f| f.get("in"))
            .and_then(Value::as_object)
        {
            for v in m.values() {
                if let Some(id) = wire_source(v)
                    && !out.contains(&id)
                {
                    out.push(id);
                }
            }
        }
        out
    }
}

/// The node id a source value reads, if it is a wire.
pub(crate) fn wire_source(v: &Value) -> Option<&str> {
    let s = v.as_str()?;
    let r = parse_ref(s).ok()?;
    (!r.property).then_some(r.name)
}

fn read_input(v: &Value) -> Input {
    match v {
        Value::Number(_) | Value::Bool(_) => Input::Literal(v.clone()),
        Value::Array(items) if items.iter().all(Value::is_number) => Input::Literal(v.clone()),
        Value::String(s) => match parse_ref(s) {
            Ok(r) if r.property => Input::Property {
                name: r.name.to_owned(),
                swizzle: r.rest.first().map(|s| (*s).to_owned()),
            },
            Ok(r) => Input::Wire(OutPort {
                node: r.name.to_owned(),
                port: match r.rest.len() {
                    2 => Some(r.rest[0].to_owned()),
                    _ => None,
                },
                swizzle: match r.rest.len() {
                    2 => Some(r.rest[1].to_owned()),
                    1 => Some(r.rest[0].to_owned()),
                    _ => None,
                },
            }),
            Err(_) => Input::Invalid(v.clone()),
        },
        _ => Input::Invalid(v.clone()),
    }
}

impl Doc {
    /// A new graph holding the catalog's surface output node (`surface_output`), what
    /// `matgraph edit` opens with no file.
    pub fn new_material() -> Doc {
        let mut top = IndexMap::new();
        top.insert("matgraph".to_owned(), Value::from(1));
        top.insert("nodes".to_owned(), Value::Null);
        let mut nodes = IndexMap::new();
        if let Some(output) = catalog::output_node(catalog::OutputKind::Surface) {
            nodes.insert(
                "out".to_owned(),
                serde_json::json!({ "op": output.op, "editor": { "x": 0, "y": 0 } }),
            );
        }
        Doc {
            top,
            properties: IndexMap::new(),
            nodes,
            warnings: Vec::new(),
            folder: None,
        }
    }

    /// Opens material text. Anything that is JSON with an object at the top (and objects for
    /// `properties` and `nodes`, when present) opens, however wrong it is for the compiler:
    /// nodes with unknown ops become placeholders ([`NodeView::problem`]) and are kept verbatim.
    /// Text that is not JSON gives its position, never a panic.
    pub fn open(text: &str) -> Result<Doc, OpenError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        if text.len() > crate::limits::FILE_BYTES {
            return Err(OpenError {
                message: format!(
                    "file is {} bytes; the limit is {} bytes",
                    text.len(),
                    crate::limits::FILE_BYTES
                ),
                line: 1,
                col: 1,
            });
        }
        let value: Value = serde_json::from_str(text).map_err(|e| {
            let message = e.to_string();
            let message = message
                .split(" at line ")
                .next()
                .unwrap_or(&message)
                .to_owned();
            let (line, col) = char_column(text, e.line(), e.column());
            OpenError {
                message: format!("invalid JSON: {message}"),
                line,
                col,
            }
        })?;
        let at = |pointer: &str, message: String| {
            let spans = crate::json::Spans::new(text);
            let (line, col) = spans
                .value(pointer)
                .map_or((1, 1), |s| crate::json::line_col(text, s.0));
            OpenError { message, line, col }
        };
        let Value::Object(map) = value else {
            return Err(at(
                "",
                "a material document is a JSON object ({ \"matgraph\": 1, ... })".to_owned(),
            ));
        };
        let mut warnings = Vec::new();
        for dup in crate::json::scan(text, None) {
            let (line, col) = crate::json::line_col(text, dup.span.0);
            warnings.push(format!(
                "{line}:{col}: duplicate key at {}: only the last one is kept",
                dup.pointer
            ));
        }
        let mut top = IndexMap::new();
        let mut properties = IndexMap::new();
        let mut nodes = IndexMap::new();
        for (k, v) in map {
            match (k.as_str(), v) {
                // The section's key stays in `top` as a marker that it was written (an empty
                // `"properties": {}` round-trips); its entries live in their own map.
                ("properties", Value::Object(m)) => {
                    properties = m.into_iter().collect();
                    top.insert(k, Value::Null);
                }
                ("nodes", Value::Object(m)) => {
                    nodes = m.into_iter().collect();
                    top.insert(k, Value::Null);
                }
                ("properties" | "nodes", _) => {
                    return Err(at(
                        &format!("/{k}"),
                        format!("`{k}` must be an object keyed by name"),
                    ));
                }
                (_, v) => {
                    top.insert(k, v);
                }
            }
        }
        Ok(Doc {
            top,
            properties,
            nodes,
            warnings,
            folder: None,
        })
    }

    /// What opening noticed that saving will change (a duplicate key keeps only its last value).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Parses and checks the document as `matgraph build` would (subgraph paths relative to
    /// its folder).
    pub fn compile(&self) -> (Option<crate::Material>, crate::Diagnostics) {
        let place = match &self.folder {
            Some(f) => crate::check::Place::in_folder(f),
            None => crate::check::Place::default(),
        };
        crate::compile_at(&self.to_text(), &place, &crate::Settings::default())
    }

    /// The folder subgraph paths are relative to (the document's file's).
    pub fn folder(&self) -> Option<&std::path::Path> {
        self.folder.as_deref()
    }

    /// Sets the folder subgraph paths are relative to (when the document is opened from, or
    /// saved to, a file). Not an edit: the document's value is unchanged.
    pub fn set_folder(&mut self, folder: Option<std::path::PathBuf>) {
        self.folder = folder;
    }

    pub fn name(&self) -> Option<&str> {
        self.top.get("name")?.as_str()
    }

    pub fn node(&self, id: &str) -> Option<NodeView<'_>> {
        self.nodes.get_key_value(id).map(|(id, json)| NodeView {
            id,
            json,
            folder: self.folder.as_deref(),
        })
    }

    /// Every node, in document order.
    pub fn nodes(&self) -> impl Iterator<Item = NodeView<'_>> {
        self.nodes.iter().map(|(id, json)| NodeView {
            id,
            json,
            folder: self.folder.as_deref(),
        })
    }

    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    pub fn contains_node(&self, id: &str) -> bool {
        self.nodes.contains_key(id)
    }

    /// A property's declaration as written (`{ "type": "range", ... }`).
    pub fn property(&self, name: &str) -> Option<&Value> {
        self.properties.get(name)
    }

    /// Every property name with its declaration, in blackboard order.
    pub fn properties(&self) -> impl Iterator<Item = (&str, &Value)> {
        self.properties.iter().map(|(k, v)| (k.as_str(), v))
    }

    /// Any other top-level field (`name`, `tests`, `editor`, ...).
    pub fn top_field(&self, key: &str) -> Option<&Value> {
        self.top
            .get(key)
            .filter(|_| !matches!(key, "properties" | "nodes"))
    }

    /// What input `to` holds. A one-part `node.x` is read by [`NodeView::input`] as a swizzle;
    /// here it is resolved to a port or a swizzle by the source
    /// node's catalog outputs.
    pub fn input(&self, to: &InPort) -> Option<Input> {
        let input = self.node(&to.node)?.input(&to.port)?;
        Some(match input {
            Input::Wire(mut w) if w.port.is_none() => {
                let is_port = self
                    .node(&w.node)
                    .and_then(|n| n.def())
                    .zip(w.swizzle.as_deref())
                    .is_some_and(|(d, s)| d.output_port(s).is_some());
                if is_port {
                    w.port = w.swizzle.take();
                }
                Input::Wire(w)
            }
            other => other,
        })
    }

    /// A fresh node id: `base_N` with the smallest N >= 1 that is free (`lambert_1`,
    /// `lambert_2`). A trailing `_N` of `base` is dropped first, so pasting `lambert_1` gives
    /// `lambert_2`, not `lambert_1_1`.
    pub fn fresh_id(&self, base: &str) -> String {
        self.fresh_id_avoiding(base, &|_| false)
    }

    pub(crate) fn fresh_id_avoiding(&self, base: &str, taken: &dyn Fn(&str) -> bool) -> String {
        let mut stem = match base.rsplit_once('_') {
            Some((s, n))
                if !s.is_empty() && !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()) =>
            {
                s
            }
            _ => base,
        };
        if !is_identifier(stem) {
            stem = "node";
        }
        // Leave room for `_N` within the identifier limit.
        let stem: String = stem
            .chars()
            .take(crate::limits::IDENTIFIER_LEN - 8)
            .collect();
        (1..)
            .map(|n| format!("{stem}_{n}"))
            .find(|id| !self.nodes.contains_key(id) && !taken(id))
            .unwrap_or_else(|| format!("{stem}_0"))
    }

    /// Whether `from` is reachable from `to` along wires, i.e. a wire `from -> to` would close
    /// a cycle (or `from == to`).
    pub fn reaches(&self, to: &str, from: &str) -> bool {
        // Walk upstream from `from`: if `to` feeds `from`, a wire from -> to closes a loop.
        let mut stack = vec![from];
        let mut seen = std::collections::HashSet::new();
        while let Some(id) = stack.pop() {
            if id == to {
                return true;
            }
            if !seen.insert(id) {
                continue;
            }
            if let Some(n) = self.node(id) {
                stack.extend(n.sources());
            }
        }
        false
    }
}

/// serde_json's (line, byte column) as (line, character column).
fn char_column(text: &str, line: usize, byte_col: usize) -> (usize, usize) {
    let Some(l) = text.split('\n').nth(line.saturating_sub(1)) else {
        return (line.max(1), byte_col.max(1));
    };
    let mut end = byte_col.min(l.len());
    while !l.is_char_boundary(end) {
        end -= 1;
    }
    (line.max(1), l[..end].chars().count().max(1))
}
