//! The serialized material document (spec section 1), kept separate from the internal graph.
//!
//! Parsing walks a `serde_json::Value` by hand rather than with `#[derive(Deserialize)]` so that
//! it can report every problem at once, each with its JSON pointer, instead of stopping at the
//! first.

use crate::catalog::{self, SettingKind};
use crate::diag::{Code, Diagnostic, Diagnostics, codes};
use crate::json::{self, Spans, escape_token};
use crate::limits;
use crate::types::Type;
use serde_json::{Map, Value};
use std::sync::Arc;

/// A parsed document: structure and identifiers are checked, sources are not yet resolved.
#[derive(Clone, Debug, PartialEq)]
pub struct Document {
    pub name: Option<String>,
    pub properties: Vec<PropertyDecl>,
    pub nodes: Vec<NodeDecl>,
    /// The optional graph unit tests (`"tests"`).
    pub tests: Vec<TestDecl>,
    /// Editor layout, ignored by the compiler.
    pub editor: Option<Value>,
    /// Ids of nodes and names of properties that are declared but could not be read (already
    /// reported): references to them are not reported again.
    pub unreadable: Unreadable,
    /// Where each value and key is in the text, which every stage's diagnostics are located
    /// from ([`Diagnostics::locate`]); indexed once, when first needed.
    pub spans: Arc<Spans>,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Unreadable {
    pub nodes: std::collections::HashSet<String>,
    pub properties: std::collections::HashSet<String>,
    /// `nodes` itself was missing or not an object.
    pub all_nodes: bool,
}

#[derive(Clone, Debug, PartialEq)]
pub enum PropertyType {
    /// float, half, fixed, int, float2..4, vector (float4), float4x4: stored as `ty`.
    Value(Type),
    Range {
        min: f64,
        max: f64,
    },
    Color {
        hdr: bool,
    },
    Texture2d,
    TextureCube,
}

#[derive(Clone, Debug, PartialEq)]
pub struct PropertyDecl {
    pub name: String,
    pub ty: PropertyType,
    /// Numeric default (components, row-major for matrices); empty for textures.
    pub default: Vec<f64>,
    /// Texture default when it is a built-in name: white, black, gray or bump (texture2d);
    /// black, white or sky (texturecube). `None` for numeric properties and for file defaults.
    pub texture_default: Option<String>,
    /// Texture default given as image files, as written in the document (relative to the
    /// material file): one PNG for a texture2d, six (+X -X +Y -Y +Z -Z) for a texturecube.
    /// Empty for built-in defaults. Loading them is the renderer's business (`build` and
    /// `check` only warn when one cannot be opened, `files::check_texture_files`).
    pub texture_files: Vec<String>,
    pub srgb: bool,
    /// Label for the editor's inspector.
    pub display: Option<String>,
}

impl PropertyDecl {
    /// The graph type a source `@name` has.
    pub fn value_type(&self) -> Type {
        match &self.ty {
            PropertyType::Value(t) => *t,
            PropertyType::Range { .. } => Type::FLOAT,
            PropertyType::Color { .. } => Type::FLOAT4,
            PropertyType::Texture2d => Type::Texture2d,
            PropertyType::TextureCube => Type::TextureCube,
        }
    }

    pub fn pointer(&self) -> String {
        format!("/properties/{}", escape_token(&self.name))
    }

    /// The texture default as written: the built-in name, the PNG path, or the six cube face
    /// paths joined by commas. `None` for numeric properties.
    pub fn texture_default_text(&self) -> Option<String> {
        if !self.texture_files.is_empty() {
            Some(self.texture_files.join(","))
        } else {
            self.texture_default.clone()
        }
    }
}

/// One graph unit test: inputs at a point -> the expected value of the surface colour (rgba) or of
/// a node's output, within a tolerance.
#[derive(Clone, Debug, PartialEq)]
pub struct TestDecl {
    pub name: String,
    /// JSON pointer of the test, for reports.
    pub pointer: String,
    /// Probe inputs by name (`normal`, `light_dir`, `view_dir`, `light_color`, `ambient`,
    /// `position`, `tangent`, `uv`, `uv1`, `color`, `time`).
    pub inputs: Vec<(String, Vec<f64>)>,
    pub properties: Vec<(String, Vec<f64>)>,
    /// The node whose output is checked; None: the surface colour and alpha.
    pub node: Option<String>,
    pub port: Option<String>,
    pub expect: Vec<f64>,
    pub tolerance: f64,
}

/// Probe inputs a test may set, with their component counts.
pub const TEST_INPUTS: &[(&str, usize)] = &[
    ("position", 3),
    ("normal", 3),
    ("tangent", 4),
    ("view_dir", 3),
    ("light_dir", 3),
    ("light_color", 3),
    ("ambient", 3),
    ("uv", 2),
    ("uv1", 2),
    ("color", 4),
    ("time", 1),
];

const TEST_FIELDS: &[&str] = &[
    "name",
    "inputs",
    "properties",
    "node",
    "port",
    "expect",
    "tolerance",
];

fn parse_tests(w: &mut Walker, v: &Value) -> Vec<TestDecl> {
    let Value::Array(items) = v else {
        w.error(
            codes::WRONG_JSON_TYPE,
            "/tests",
            "`tests` is an array of test objects",
        );
        return Vec::new();
    };
    let mut out = Vec::new();
    for (i, t) in items.iter().enumerate() {
        let pointer = format!("/tests/{i}");
        let Some(m) = w.object(t, &pointer, "a test") else {
            continue;
        };
        w.unknown_fields(m, &pointer, TEST_FIELDS, "a test");
        let name = m
            .get("name")
            .and_then(|v| w.string(v, &format!("{pointer}/name"), "`name`"))
            .map_or_else(|| format!("test {i}"), str::to_owned);
        let mut named = |field: &str,
                         allowed: Option<&[(&str, usize)]>|
         -> Vec<(String, Vec<f64>)> {
            let mut vals = Vec::new();
            let Some(v) = m.get(field) else { return vals };
            let fptr = format!("{pointer}/{field}");
            let Some(obj) = w.object(v, &fptr, &format!("`{field}`")) else {
                return vals;
            };
            for (k, x) in obj {
                let kptr = format!("{fptr}/{}", escape_token(k));
                if let Some(allowed) = allowed {
                    match allowed.iter().find(|(n, _)| n == k) {
                        None => {
                            let names: Vec<&str> = allowed.iter().map(|(n, _)| *n).collect();
                            w.diags.push(
                                Diagnostic::error(
                                    codes::UNKNOWN_FIELD,
                                    format!("unknown test input `{k}`"),
                                )
                                .at(&kptr)
                                .at_key()
                                .note(format!("test inputs are: {}", names.join(", "))),
                            );
                            continue;
                        }
                        Some((_, n)) => {
                            if let Some(values) = w.numbers(x, &kptr, "a test input") {
                                if values.len() != *n {
                                    w.error(
                                        codes::WRONG_JSON_TYPE,
                                        &kptr,
                                        format!("`{k}` takes {n} numbers, found {}", values.len()),
                                    );
                                } else {
                                    vals.push((k.clone(), values));
                                }
                            }
                            continue;
                        }
                    }
                }
                if let Some(values) = w.numbers(x, &kptr, "a property value") {
                    vals.push((k.clone(), values));
                }
            }
            vals
        };
        let inputs = named("inputs", Some(TEST_INPUTS));
        let properties = named("properties", None);
        let node = m
            .get("node")
            .and_then(|v| w.string(v, &format!("{pointer}/node"), "`node`"))
            .map(str::to_owned);
        let port = m
            .get("port")
            .and_then(|v| w.string(v, &format!("{pointer}/port"), "`port`"))
            .map(str::to_owned);
        let Some(expect) = (match m.get("expect") {
            Some(v) => w.numbers(v, &format!("{pointer}/expect"), "`expect`"),
            None => {
                w.error(
                    codes::MISSING_FIELD,
                    &pointer,
                    "a test needs `expect`: the expected value",
                );
                None
            }
        }) else {
            continue;
        };
        let tolerance = match m.get("tolerance") {
            None => 1e-4,
            Some(v) => match w.number(v, &format!("{pointer}/tolerance"), "`tolerance`") {
                Some(t) if t >= 0.0 => t,
                Some(_) => {
                    w.error(
                        codes::BAD_NUMBER,
                        &format!("{pointer}/tolerance"),
                        "a tolerance is not negative",
                    );
                    continue;
                }
                None => continue,
            },
        };
        out.push(TestDecl {
            name,
            pointer,
            inputs,
            properties,
            node,
            port,
            expect,
            tolerance,
        });
    }
    out
}

/// What an input port is connected to, as written.
#[derive(Clone, Debug, PartialEq)]
pub enum SourceDecl {
    /// `"node"`, `"node.port"`, `"@prop"`, with an optional swizzle; parsed by `source`.
    Ref(String),
    Number(f64),
    Array(Vec<f64>),
    Bool(bool),
}

#[derive(Clone, Debug, PartialEq)]
pub enum SettingValue {
    Str(String),
    Number(f64),
    Literal(SourceDecl),
    Type(Type),
}

#[derive(Clone, Debug, PartialEq)]
pub struct NodeDecl {
    pub id: String,
    pub op: String,
    pub inputs: Vec<(String, SourceDecl)>,
    pub settings: Vec<(String, SettingValue)>,
    pub editor: Option<Value>,
}

impl NodeDecl {
    pub fn pointer(&self) -> String {
        format!("/nodes/{}", escape_token(&self.id))
    }

    pub fn input_pointer(&self, port: &str) -> String {
        format!("{}/in/{}", self.pointer(), escape_token(port))
    }

    pub fn setting(&self, name: &str) -> Option<&SettingValue> {
        self.settings
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v)
    }
}

/// `[A-Za-z_][A-Za-z0-9_]*`, at most 64 characters.
pub fn is_identifier(s: &str) -> bool {
    let b = s.as_bytes();
    !b.is_empty()
        && b.len() <= limits::IDENTIFIER_LEN
        && (b[0].is_ascii_alphabetic() || b[0] == b'_')
        && b.iter().all(|c| c.is_ascii_alphanumeric() || *c == b'_')
}

/// Parses document text: JSON syntax, duplicate keys, then structure. Its diagnostics are
/// located; the document keeps the spans for the later stages' ([`Document::spans`]).
///
/// Returns the document when its structure could be read, even if some parts had errors (those
/// parts are left out and reported).
pub fn parse(text: &str) -> (Option<Document>, Diagnostics) {
    let mut diags = Diagnostics::default();
    if text.len() > limits::FILE_BYTES {
        diags.push(Diagnostic::error(
            codes::LIMIT,
            format!(
                "file is {} bytes; the limit is {} bytes",
                text.len(),
                limits::FILE_BYTES
            ),
        ));
        return (None, diags);
    }
    let value: Value = match serde_json::from_str(text) {
        Ok(v) => v,
        Err(e) => {
            let mut offset = offset_of(text, e.line(), e.column());
            let message = e.to_string();
            let message = message
                .split(" at line ")
                .next()
                .unwrap_or(&message)
                .to_owned();
            if message.starts_with("number out of range") {
                // serde_json stops at the number's last digit; point at its start instead.
                let number =
                    |c: u8| c.is_ascii_digit() || matches!(c, b'-' | b'+' | b'.' | b'e' | b'E');
                let bytes = text.as_bytes();
                while offset > 0 && offset <= bytes.len() && number(bytes[offset - 1]) {
                    offset -= 1;
                }
            }
            // The span covers the character at the error, never part of one (fuzz finding).
            let end = text[offset..]
                .chars()
                .next()
                .map_or(offset, |c| offset + c.len_utf8());
            let d = if message.starts_with("recursion limit exceeded") {
                Diagnostic::error(
                    codes::LIMIT,
                    format!(
                        "arrays and objects nest too deep here; the limit is {} levels",
                        limits::NESTING_DEPTH
                    ),
                )
            } else {
                Diagnostic::error(codes::JSON_SYNTAX, format!("invalid JSON: {message}"))
            };
            diags.push(d.span((offset, end)));
            return (None, diags);
        }
    };
    for dup in json::scan(text, None) {
        diags.push(
            Diagnostic::error(
                codes::DUPLICATE_KEY,
                "duplicate key: the same key occurs twice in one object",
            )
            .at(dup.pointer)
            .span(dup.span)
            .note("matgraph does not let the last one win; remove or rename one"),
        );
    }
    let doc = parse_value(&value, &mut diags);
    name_nodes_and_ports(&mut diags);
    let spans = Arc::new(Spans::new(text));
    diags.locate(&spans);
    (doc.map(|d| Document { spans, ..d }), diags)
}

/// Every problem found inside a node names it, and the port when it is under `in`
/// (`/nodes/out/in/albedo`: node `out`, port `albedo`).
fn name_nodes_and_ports(diags: &mut Diagnostics) {
    let unescape = |t: &str| t.replace("~1", "/").replace("~0", "~");
    for d in &mut diags.0 {
        let Some(rest) = d.pointer.strip_prefix("/nodes/") else {
            continue;
        };
        let mut parts = rest.split('/');
        let id = parts.next().unwrap_or_default();
        if id.is_empty() {
            continue;
        }
        d.node.get_or_insert_with(|| unescape(id));
        if let (Some("in"), Some(port), None) = (parts.next(), parts.next(), d.port.as_ref()) {
            d.port = Some(unescape(port));
        }
    }
}

fn offset_of(text: &str, line: usize, column: usize) -> usize {
    let mut offset = 0;
    for (i, l) in text.split_inclusive('\n').enumerate() {
        if i + 1 == line {
            // serde_json counts columns in bytes: step back to the start of the character.
            let mut at = offset + column.saturating_sub(1).min(l.len());
            while !text.is_char_boundary(at) {
                at -= 1;
            }
            return at;
        }
        offset += l.len();
    }
    text.len()
}

struct Walker<'d> {
    diags: &'d mut Diagnostics,
}

impl Walker<'_> {
    fn error(&mut self, code: Code, pointer: &str, message: impl Into<String>) {
        self.diags
            .push(Diagnostic::error(code, message).at(pointer));
    }

    fn object<'v>(
        &mut self,
        v: &'v Value,
        pointer: &str,
        what: &str,
    ) -> Option<&'v Map<String, Value>> {
        match v {
            Value::Object(m) => Some(m),
            other => {
                self.error(
                    codes::WRONG_JSON_TYPE,
                    pointer,
                    format!("{what} must be an object, found {}", kind(other)),
                );
                None
            }
        }
    }

    fn unknown_fields(
        &mut self,
        m: &Map<String, Value>,
        pointer: &str,
        allowed: &[&str],
        what: &str,
    ) {
        for key in m.keys() {
            if !allowed.contains(&key.as_str()) {
                let mut d = Diagnostic::error(
                    codes::UNKNOWN_FIELD,
                    format!("unknown field `{key}` in {what}"),
                )
                .at(format!("{pointer}/{}", escape_token(key)))
                .at_key();
                if let Some(best) = closest(key, allowed) {
                    d = d.note(format!("did you mean `{best}`?"));
                }
                d = d.note(format!("expected one of: {}", allowed.join(", ")));
                self.diags.push(d);
            }
        }
    }

    fn number(&mut self, v: &Value, pointer: &str, what: &str) -> Option<f64> {
        match v.as_f64() {
            Some(x) if x.is_finite() && x.abs() <= limits::NUMBER_MAGNITUDE => Some(x),
            Some(x) => {
                self.error(
                    codes::BAD_NUMBER,
                    pointer,
                    format!(
                        "{what} {x} is out of range (|x| <= {:e})",
                        limits::NUMBER_MAGNITUDE
                    ),
                );
                None
            }
            None => {
                self.error(
                    codes::WRONG_JSON_TYPE,
                    pointer,
                    format!("{what} must be a number, found {}", kind(v)),
                );
                None
            }
        }
    }

    fn string<'v>(&mut self, v: &'v Value, pointer: &str, what: &str) -> Option<&'v str> {
        match v {
            Value::String(s) if s.len() <= limits::STRING_LEN => Some(s),
            Value::String(s) => {
                self.error(
                    codes::LIMIT,
                    pointer,
                    format!(
                        "{what} is {} bytes long; the limit is {}",
                        s.len(),
                        limits::STRING_LEN
                    ),
                );
                None
            }
            other => {
                self.error(
                    codes::WRONG_JSON_TYPE,
                    pointer,
                    format!("{what} must be a string, found {}", kind(other)),
                );
                None
            }
        }
    }

    fn numbers(&mut self, v: &Value, pointer: &str, what: &str) -> Option<Vec<f64>> {
        match v {
            Value::Number(_) => self.number(v, pointer, what).map(|x| vec![x]),
            Value::Array(items) => {
                let mut out = Vec::with_capacity(items.len());
                let mut ok = true;
                for (i, item) in items.iter().enumerate() {
                    match self.number(item, &format!("{pointer}/{i}"), what) {
                        Some(x) => out.push(x),
                        None => ok = false,
                    }
                }
                ok.then_some(out)
            }
            other => {
                self.error(
                    codes::WRONG_JSON_TYPE,
                    pointer,
                    format!(
                        "{what} must be a number or an array of numbers, found {}",
                        kind(other)
                    ),
                );
                None
            }
        }
    }

    fn source(&mut self, v: &Value, pointer: &str) -> Option<SourceDecl> {
        match v {
            Value::String(_) => self
                .string(v, pointer, "a source")
                .map(|s| SourceDecl::Ref(s.to_owned())),
            Value::Number(_) => self.number(v, pointer, "a literal").map(SourceDecl::Number),
            Value::Bool(b) => Some(SourceDecl::Bool(*b)),
            Value::Array(items) => {
                if !(2..=4).contains(&items.len()) {
                    self.error(
                        codes::BAD_LITERAL,
                        pointer,
                        format!(
                            "an array literal has 2 to 4 numbers, this one has {}",
                            items.len()
                        ),
                    );
                    return None;
                }
                self.numbers(v, pointer, "a literal component")
                    .map(SourceDecl::Array)
            }
            other => {
                self.error(
                    codes::WRONG_JSON_TYPE,
                    pointer,
                    format!("a source is a string (`node`, `node.port`, `@property`) or a literal, found {}", kind(other)),
                );
                None
            }
        }
    }
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// The allowed word nearest to a typo, if it is close enough to suggest.
pub fn closest<'a>(word: &str, candidates: &[&'a str]) -> Option<&'a str> {
    candidates
        .iter()
        .map(|c| (edit_distance(word, c), *c))
        .filter(|(d, c)| *d <= 2.max(c.len() / 3))
        .min()
        .map(|(_, c)| c)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1];
        for (j, cb) in b.iter().enumerate() {
            cur.push(
                (prev[j] + usize::from(ca != *cb))
                    .min(prev[j + 1] + 1)
                    .min(cur[j] + 1),
            );
        }
        prev = cur;
    }
    prev[b.len()]
}

// `$schema`: lets an editor find the JSON Schema (`matgraph schema`); the compiler ignores it.
const TOP_FIELDS: &[&str] = &[
    "matgraph",
    "name",
    "properties",
    "nodes",
    "tests",
    "editor",
    "$schema",
];
const PROPERTY_FIELDS: &[&str] = &["type", "default", "min", "max", "hdr", "srgb", "display"];
/// The built-in `texture2d` defaults (any other default is a PNG path).
pub const TEXTURE_DEFAULTS: &[&str] = &["white", "black", "gray", "bump"];
/// The built-in `texturecube` defaults (any other default is six PNG paths).
pub const CUBE_DEFAULTS: &[&str] = &["black", "white", "sky"];

/// A texture default names a file when it ends in `.png` (any case).
fn is_png_path(s: &str) -> bool {
    s.len() > 4
        && s.get(s.len() - 4..)
            .is_some_and(|e| e.eq_ignore_ascii_case(".png"))
}

fn parse_value(value: &Value, diags: &mut Diagnostics) -> Option<Document> {
    let mut w = Walker { diags };
    let top = w.object(value, "", "a material document")?;
    w.unknown_fields(top, "", TOP_FIELDS, "the document");
    match top.get("matgraph") {
        None => w.error(
            codes::MISSING_FIELD,
            "",
            "missing field `matgraph`: the format version, 1",
        ),
        Some(v) if v.as_u64() == Some(1) || v.as_f64() == Some(1.0) => {}
        Some(Value::String(s)) => w.error(
            codes::VERSION,
            "/matgraph",
            format!(
                "the format version is the integer 1, not the string {s:?}: write `\"matgraph\": 1`"
            ),
        ),
        Some(v) => w.error(
            codes::VERSION,
            "/matgraph",
            format!("unsupported format version {v}: this matgraph reads version 1"),
        ),
    }
    let name = top
        .get("name")
        .and_then(|v| w.string(v, "/name", "`name`"))
        .map(str::to_owned);

    let mut unreadable = Unreadable::default();
    let mut properties = Vec::new();
    if let Some(v) = top.get("properties")
        && let Some(m) = w.object(v, "/properties", "`properties`")
    {
        for (pname, decl) in m {
            match parse_property(&mut w, pname, decl) {
                Some(p) => properties.push(p),
                None => {
                    unreadable.properties.insert(pname.clone());
                }
            }
        }
    }

    let mut nodes = Vec::new();
    match top.get("nodes") {
        None => {
            w.error(codes::MISSING_FIELD, "", "missing field `nodes`");
            unreadable.all_nodes = true;
        }
        Some(v) => {
            let object = w.object(v, "/nodes", "`nodes`");
            unreadable.all_nodes = object.is_none();
            if let Some(m) = object {
                if m.len() > limits::NODES {
                    w.error(
                        codes::LIMIT,
                        "/nodes",
                        format!("{} nodes; the limit is {}", m.len(), limits::NODES),
                    );
                    return None;
                }
                for (id, decl) in m {
                    match parse_node(&mut w, id, decl) {
                        Some(n) => nodes.push(n),
                        None => {
                            unreadable.nodes.insert(id.clone());
                        }
                    }
                }
            }
        }
    }
    Some(Document {
        name,
        properties,
        nodes,
        tests: top
            .get("tests")
            .map(|v| parse_tests(&mut w, v))
            .unwrap_or_default(),
        editor: top.get("editor").cloned(),
        unreadable,
        spans: Arc::default(),
    })
}

fn parse_property(w: &mut Walker, name: &str, decl: &Value) -> Option<PropertyDecl> {
    let pointer = format!("/properties/{}", escape_token(name));
    if !is_identifier(name) {
        w.diags.push(
            Diagnostic::error(
                codes::BAD_IDENTIFIER,
                format!("property name `{name}` is not an identifier"),
            )
            .at(&pointer)
            .at_key()
            .note("names match [A-Za-z_][A-Za-z0-9_]* and have at most 64 characters"),
        );
    }
    let m = w.object(decl, &pointer, "a property")?;
    w.unknown_fields(m, &pointer, PROPERTY_FIELDS, "a property");
    let Some(tv) = m.get("type") else {
        w.error(
            codes::MISSING_FIELD,
            &pointer,
            format!("property `{name}` has no `type`"),
        );
        return None;
    };
    let tname = w.string(tv, &format!("{pointer}/type"), "`type`")?;
    let ty = match tname {
        "range" => PropertyType::Range { min: 0.0, max: 1.0 },
        "color" => PropertyType::Color { hdr: false },
        "vector" => PropertyType::Value(Type::FLOAT4),
        "texture2d" | "sampler2D" => PropertyType::Texture2d,
        "texturecube" | "samplerCUBE" => PropertyType::TextureCube,
        other => match Type::parse(other) {
            Some(t @ Type::Vector { elem, .. }) if elem != crate::types::Elem::Bool => {
                PropertyType::Value(t)
            }
            Some(
                t @ Type::Matrix {
                    rows: 4,
                    cols: 4,
                    elem: crate::types::Elem::Float,
                },
            ) => PropertyType::Value(t),
            _ => {
                w.error(
                    codes::BAD_PROPERTY,
                    &format!("{pointer}/type"),
                    format!("unknown property type `{other}`: expected float, half, fixed, int, range, float2..4, vector, color, float4x4, texture2d or texturecube"),
                );
                return None;
            }
        },
    };
    let for_fields: &[(&str, bool)] = &[
        ("min", matches!(ty, PropertyType::Range { .. })),
        ("max", matches!(ty, PropertyType::Range { .. })),
        ("hdr", matches!(ty, PropertyType::Color { .. })),
        (
            "srgb",
            matches!(ty, PropertyType::Texture2d | PropertyType::TextureCube),
        ),
    ];
    for (field, ok) in for_fields {
        if !ok && m.contains_key(*field) {
            w.diags.push(
                Diagnostic::error(
                    codes::BAD_PROPERTY,
                    format!("`{field}` does not apply to a `{tname}` property"),
                )
                .at(format!("{pointer}/{field}"))
                .at_key(),
            );
        }
    }
    let display = m
        .get("display")
        .and_then(|v| w.string(v, &format!("{pointer}/display"), "`display`"))
        .map(str::to_owned);
    let mut prop = PropertyDecl {
        name: name.to_owned(),
        ty: ty.clone(),
        default: Vec::new(),
        texture_default: None,
        texture_files: Vec::new(),
        srgb: true,
        display,
    };
    let dptr = format!("{pointer}/default");
    match &ty {
        PropertyType::Texture2d | PropertyType::TextureCube => {
            let allowed = if ty == PropertyType::Texture2d {
                TEXTURE_DEFAULTS
            } else {
                CUBE_DEFAULTS
            };
            let cube = ty == PropertyType::TextureCube;
            let bad_default = |w: &mut Walker, s: &str| {
                let files = if cube {
                    "six PNG paths (+X, -X, +Y, -Y, +Z, -Z)"
                } else {
                    "a PNG path (ending in .png)"
                };
                w.error(
                    codes::BAD_PROPERTY,
                    &dptr,
                    format!(
                        "unknown texture default `{s}`: expected one of {}, or {files}",
                        allowed.join(", ")
                    ),
                );
            };
            let mut files = Vec::new();
            let d = match m.get("default") {
                None => Some("white".to_owned()),
                Some(Value::Array(items)) if cube => {
                    if items.len() != 6 {
                        w.error(
                            codes::BAD_PROPERTY,
                            &dptr,
                            format!(
                                "a texturecube default has six PNG paths (+X, -X, +Y, -Y, +Z, -Z), found {}",
                                items.len()
                            ),
                        );
                        return None;
                    }
                    for (i, v) in items.iter().enumerate() {
                        let ip = format!("{dptr}/{i}");
                        match w.string(v, &ip, "a cube face path") {
                            Some(s) if is_png_path(s) => files.push(s.to_owned()),
                            Some(s) => {
                                w.error(
                                    codes::BAD_PROPERTY,
                                    &ip,
                                    format!("cube face `{s}` is not a PNG path (ending in .png)"),
                                );
                                return None;
                            }
                            None => return None,
                        }
                    }
                    None
                }
                Some(v) => match w.string(v, &dptr, "a texture default") {
                    Some(s) if allowed.contains(&s) => Some(s.to_owned()),
                    Some(s) if !cube && is_png_path(s) => {
                        files.push(s.to_owned());
                        None
                    }
                    Some(s) => {
                        bad_default(w, s);
                        return None;
                    }
                    None => return None,
                },
            };
            prop.srgb = d.as_deref() != Some("bump");
            if let Some(v) = m.get("srgb") {
                match v.as_bool() {
                    Some(b) => prop.srgb = b,
                    None => w.error(
                        codes::WRONG_JSON_TYPE,
                        &format!("{pointer}/srgb"),
                        "`srgb` must be true or false",
                    ),
                }
            }
            prop.texture_default = d;
            prop.texture_files = files;
        }
        _ => {
            let vt = prop.value_type();
            let n = vt.components();
            let default = match m.get("default") {
                None => {
                    let mut d = vec![0.0; n];
                    if matches!(ty, PropertyType::Color { .. }) {
                        d = vec![1.0; 4];
                    }
                    if let Type::Matrix { rows, cols, .. } = vt {
                        for i in 0..rows.min(cols) as usize {
                            d[i * cols as usize + i] = 1.0;
                        }
                    }
                    d
                }
                Some(v) => {
                    let values = w.numbers(v, &dptr, "a property default")?;
                    if values.len() == 1 && n > 1 && !matches!(vt, Type::Matrix { .. }) {
                        vec![values[0]; n]
                    } else if values.len() != n {
                        w.error(
                            codes::BAD_PROPERTY,
                            &dptr,
                            format!(
                                "a `{tname}` default has {n} numbers, found {}",
                                values.len()
                            ),
                        );
                        return None;
                    } else {
                        values
                    }
                }
            };
            if vt.elem() == Some(crate::types::Elem::Int)
                && default.iter().any(|x| !crate::types::is_i32(*x))
            {
                w.error(
                    codes::BAD_PROPERTY,
                    &dptr,
                    "an int property's default must be a whole number within the range of i32",
                );
            }
            if let PropertyType::Range { .. } = ty {
                let min = m
                    .get("min")
                    .and_then(|v| w.number(v, &format!("{pointer}/min"), "`min`"));
                let max = m
                    .get("max")
                    .and_then(|v| w.number(v, &format!("{pointer}/max"), "`max`"));
                let (Some(min), Some(max)) = (min, max) else {
                    if !m.contains_key("min") || !m.contains_key("max") {
                        w.error(
                            codes::MISSING_FIELD,
                            &pointer,
                            "a `range` property needs `min` and `max`",
                        );
                    }
                    return None;
                };
                if min >= max {
                    w.error(
                        codes::BAD_PROPERTY,
                        &format!("{pointer}/min"),
                        format!("range min {min} must be below max {max}"),
                    );
                    return None;
                }
                if !(min..=max).contains(&default[0]) {
                    w.error(
                        codes::BAD_PROPERTY,
                        &dptr,
                        format!("default {} is outside the range {min}..{max}", default[0]),
                    );
                }
                prop.ty = PropertyType::Range { min, max };
            }
            if let PropertyType::Color { .. } = ty {
                let hdr = match m.get("hdr") {
                    None => false,
                    Some(v) => v.as_bool().unwrap_or_else(|| {
                        w.error(
                            codes::WRONG_JSON_TYPE,
                            &format!("{pointer}/hdr"),
                            "`hdr` must be true or false",
                        );
                        false
                    }),
                };
                if default.iter().any(|c| *c < 0.0) || (!hdr && default.iter().any(|c| *c > 1.0)) {
                    w.error(
                        codes::BAD_PROPERTY,
                        &dptr,
                        if hdr {
                            "colour components must not be negative"
                        } else {
                            "colour components are 0..1 unless the property sets \"hdr\": true"
                        },
                    );
                }
                prop.ty = PropertyType::Color { hdr };
            }
            prop.default = default;
        }
    }
    Some(prop)
}

fn parse_node(w: &mut Walker, id: &str, decl: &Value) -> Option<NodeDecl> {
    let pointer = format!("/nodes/{}", escape_token(id));
    if !is_identifier(id) {
        w.diags.push(
            Diagnostic::error(
                codes::BAD_IDENTIFIER,
                format!("node id `{id}` is not an identifier"),
            )
            .at(&pointer)
            .at_key()
            .node(id)
            .note("node ids match [A-Za-z_][A-Za-z0-9_]* and have at most 64 characters"),
        );
    }
    let m = w.object(decl, &pointer, "a node")?;
    let Some(opv) = m.get("op") else {
        w.diags.push(
            Diagnostic::error(codes::MISSING_FIELD, format!("node `{id}` has no `op`"))
                .at(&pointer)
                .node(id),
        );
        return None;
    };
    let op = w.string(opv, &format!("{pointer}/op"), "`op`")?;
    let Some(def) = catalog::lookup(op) else {
        let names: Vec<&str> = catalog::all().iter().map(|d| d.op).collect();
        let mut d = Diagnostic::error(codes::UNKNOWN_OP, format!("unknown op `{op}`"))
            .at(format!("{pointer}/op"))
            .node(id);
        if let Some(best) = closest(op, &names) {
            d = d.note(format!("did you mean `{best}`?"));
        }
        w.diags.push(d);
        return None;
    };
    let mut allowed: Vec<&str> = vec!["op", "in", "editor"];
    allowed.extend(def.settings.iter().map(|s| s.name));
    let before = w.diags.len();
    w.unknown_fields(m, &pointer, &allowed, &format!("a `{op}` node"));
    // Name the node, and point out an input written as a setting (`"alpha": 1` beside `in`).
    let inputs: Vec<&str> = def.inputs.iter().map(|p| p.name).collect();
    for d in &mut w.diags.0[before..] {
        d.node = Some(id.to_owned());
        let key = d.pointer.rsplit('/').next().unwrap_or_default().to_owned();
        if let Some(port) = closest(&key, &inputs) {
            d.notes.insert(
                0,
                format!(
                    "`{port}` is an input of `{op}`: connect it under \"in\": {{ \"{port}\": ... }}"
                ),
            );
        }
    }

    let mut inputs = Vec::new();
    if let Some(v) = m.get("in")
        && let Some(ins) = w.object(v, &format!("{pointer}/in"), "`in`")
    {
        for (port, src) in ins {
            let pptr = format!("{pointer}/in/{}", escape_token(port));
            if def.input(port).is_none() {
                let names: Vec<&str> = def.inputs.iter().map(|p| p.name).collect();
                let mut d = Diagnostic::error(
                    codes::UNKNOWN_INPUT,
                    format!("`{op}` has no input `{port}`"),
                )
                .at(&pptr)
                .at_key()
                .node(id)
                .port(port);
                if let Some(best) = closest(port, &names) {
                    d = d.note(format!("did you mean `{best}`?"));
                }
                if names.is_empty() {
                    d = d.note(format!("`{op}` takes no inputs"));
                } else {
                    d = d.note(format!("its inputs are: {}", names.join(", ")));
                }
                w.diags.push(d);
                continue;
            }
            if let Some(s) = w.source(src, &pptr) {
                inputs.push((port.clone(), s));
            }
        }
    }

    let mut settings = Vec::new();
    for s in def.settings {
        let sptr = format!("{pointer}/{}", s.name);
        let Some(v) = m.get(s.name) else {
            if s.required {
                w.diags.push(
                    Diagnostic::error(
                        codes::MISSING_FIELD,
                        format!("`{op}` node `{id}` needs the setting `{}`", s.name),
                    )
                    .at(&pointer)
                    .node(id),
                );
            }
            continue;
        };
        let value = match &s.kind {
            SettingKind::Choice(choices) => match w.string(v, &sptr, &format!("`{}`", s.name)) {
                Some(c) if choices.contains(&c) => Some(SettingValue::Str(c.to_owned())),
                Some(c) => {
                    let mut d = Diagnostic::error(
                        codes::BAD_SETTING,
                        format!("`{c}` is not a valid `{}`", s.name),
                    )
                    .at(&sptr)
                    .node(id)
                    .note(format!("expected one of: {}", choices.join(", ")));
                    if let Some(best) = closest(c, choices) {
                        d = d.note(format!("did you mean `{best}`?"));
                    }
                    w.diags.push(d);
                    None
                }
                None => None,
            },
            SettingKind::Number { min, max } => {
                match w.number(v, &sptr, &format!("`{}`", s.name)) {
                    Some(x) if (*min..=*max).contains(&x) => Some(SettingValue::Number(x)),
                    Some(x) => {
                        w.diags.push(
                            Diagnostic::error(
                                codes::BAD_SETTING,
                                format!("`{}` is {x}; it must be within {min}..{max}", s.name),
                            )
                            .at(&sptr)
                            .node(id),
                        );
                        None
                    }
                    None => None,
                }
            }
            SettingKind::Text => w
                .string(v, &sptr, &format!("`{}`", s.name))
                .map(|t| SettingValue::Str(t.to_owned())),
            SettingKind::Type => match w.string(v, &sptr, &format!("`{}`", s.name)) {
                Some(t) => match Type::parse(t) {
                    Some(ty) => Some(SettingValue::Type(ty)),
                    None => {
                        w.diags.push(
                            Diagnostic::error(codes::BAD_SETTING, format!("`{t}` is not a type"))
                                .at(&sptr)
                                .node(id)
                                .note("types are Cg names: float, half3, fixed4, int2, bool, float4x4, ..."),
                        );
                        None
                    }
                },
                None => None,
            },
            SettingKind::Literal => w.source(v, &sptr).and_then(|src| match src {
                SourceDecl::Ref(_) => {
                    w.diags.push(
                        Diagnostic::error(
                            codes::BAD_LITERAL,
                            "`value` is a literal: a number, an array of 2-4 numbers or a boolean",
                        )
                        .at(&sptr)
                        .node(id),
                    );
                    None
                }
                lit => Some(SettingValue::Literal(lit)),
            }),
        };
        if let Some(value) = value {
            settings.push((s.name.to_owned(), value));
        }
    }
    Some(NodeDecl {
        id: id.to_owned(),
        op: op.to_owned(),
        inputs,
        settings,
        editor: m.get("editor").cloned(),
    })
}
