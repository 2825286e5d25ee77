//! A structure-aware document generator: an `arbitrary`-derived model of a material that is
//! turned into JSON text with the catalog's help, so that most documents get past the parser
//! and many type-check, and the fuzzer spends its time in the checker and code generation.
//!
//! Ops are picked from `matgraph_graph::catalog::all()`, ports and settings from their
//! definitions, sources from earlier nodes (with their output ports and swizzles), properties
//! and literals. Identifiers come mostly from a pool of hostile names (WGSL keywords, reserved
//! words, names of matgraph's own generated identifiers), and now and then from raw strings.
//! A small share of documents is damaged after serialisation (truncated, a duplicated key, a
//! stray character) to reach the error paths from a nearly valid document.

use arbitrary::{Arbitrary, Unstructured};
use matgraph_graph::catalog::{self, NodeDef, OutputKind, PortDefault, PortType, SettingKind};
use matgraph_graph::types::Type;
use serde_json::{Map, Value, json};

/// Identifiers that must not confuse code generation.
pub const HOSTILE_NAMES: &[&str] = &[
    "fn",
    "let",
    "var",
    "const",
    "struct",
    "texture",
    "sampler",
    "vec3",
    "vec4",
    "f32",
    "f16",
    "mat4x4",
    "main",
    "vs_main",
    "fs_main",
    "scene",
    "object",
    "material",
    "in",
    "out",
    "v",
    "world",
    "obj_pos",
    "clip",
    "Varyings",
    "VertexIn",
    "Scene",
    "Object",
    "MaterialUniforms",
    "_",
    "__x",
    "__",
    "_0",
    "n_a",
    "n_a_out",
    "n_n0_out",
    "n_n0_0",
    "in_uv0",
    "in_position",
    "mg_pow_f32",
    "mg_light_dir",
    "t__MainTex",
    "s__MainTex",
    "p_x",
    "x",
    "xyz",
    "rgba",
    "true",
    "false",
    "override",
    "discard",
    "enable",
    "return",
    "if",
    "loop",
    "self",
    "array",
    "bitcast",
    "_Color",
    "_MainTex",
    "_Cube",
    "a",
    "a_b",
    "A",
    "Z9",
];

const TYPE_NAMES: &[&str] = &[
    "float", "half", "fixed", "int", "bool", "float2", "float3", "float4", "half2", "half3",
    "half4", "fixed2", "fixed3", "fixed4", "int2", "int3", "int4", "bool2", "bool3", "bool4",
    "float2x2", "float3x3", "float4x4", "half3x3", "fixed2x2", "half4x4", "float3x4", "float5",
];

const PROPERTY_TYPES: &[&str] = &[
    "float",
    "half",
    "fixed",
    "int",
    "range",
    "float2",
    "float3",
    "float4",
    "half2",
    "half3",
    "half4",
    "fixed3",
    "fixed4",
    "int2",
    "int4",
    "vector",
    "color",
    "float4x4",
    "texture2d",
    "sampler2D",
    "texturecube",
    "samplerCUBE",
    "bool",
];

const TEXTURE_DEFAULTS: &[&str] = &["white", "black", "gray", "bump", "red"];

/// Numbers where things go wrong: zero, signs, f16 and f32 limits, the 1e30 limit, subnormals.
const SPECIAL_NUMBERS: &[f64] = &[
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.5,
    2.0,
    -2.0,
    128.0,
    255.0,
    65504.0,
    65505.0,
    -65504.0,
    1.0e-8,
    1.0e-40,
    3.4e38,
    1.0e30,
    -1.0e30,
    1.0e31,
    16777217.0,
    2147483648.0,
    0.1,
    1.0 / 3.0,
];

const SWIZZLE_LETTERS: &[u8] = b"xyzwrgba";

#[derive(Debug, Clone)]
pub enum Ident {
    /// `n{k}`: plain, distinct.
    Plain(u16),
    /// From [`HOSTILE_NAMES`].
    Hostile(u8),
    /// Anything.
    Raw(String),
}

#[derive(Arbitrary, Debug, Clone)]
pub enum Num {
    /// `k / 4`.
    Small(i8),
    Special(u8),
    Any(f64),
}

#[derive(Arbitrary, Debug, Clone)]
pub enum Swizzle {
    /// Letters from `xyzwrgba` (mixed sets are a diagnostic).
    Mask(Vec<u8>),
    /// `._mRC` (zero-based) or `._RC` (one-based), joined.
    Matrix {
        cells: Vec<(u8, u8)>,
        one_based: bool,
    },
}

#[derive(Debug, Clone)]
pub enum Source {
    /// An earlier node (`back` counts backwards from the previous one), optionally a named
    /// output, optionally swizzled.
    Node {
        back: u8,
        port: Option<u8>,
        swizzle: Option<Swizzle>,
    },
    Property {
        index: u8,
        swizzle: Option<Swizzle>,
    },
    Number(Num),
    Array(Vec<Num>),
    Bool(bool),
    Raw(String),
}

/// Mostly plain ids, often hostile ones, now and then anything.
impl<'a> Arbitrary<'a> for Ident {
    fn arbitrary(u: &mut Unstructured<'a>) -> arbitrary::Result<Self> {
        Ok(match u.int_in_range(0..=15u8)? {
            0..=9 => Ident::Plain(u.arbitrary()?),
            10..=14 => Ident::Hostile(u.arbitrary()?),
            _ => Ident::Raw(u.arbitrary()?),
        })
    }
}

/// Mostly earlier nodes, then properties and literals, now and then any string.
impl<'a> Arbitrary<'a> for Source {
    fn arbitrary(u: &mut Unstructured<'a>) -> arbitrary::Result<Self> {
        Ok(match u.int_in_range(0..=31u8)? {
            0..=17 => Source::Node {
                back: u.arbitrary()?,
                port: u.arbitrary()?,
                swizzle: u.arbitrary()?,
            },
            18..=23 => Source::Property {
                index: u.arbitrary()?,
                swizzle: u.arbitrary()?,
            },
            24..=27 => Source::Number(u.arbitrary()?),
            28..=29 => Source::Array(u.arbitrary()?),
            30 => Source::Bool(u.arbitrary()?),
            _ => Source::Raw(u.arbitrary()?),
        })
    }
}

#[derive(Arbitrary, Debug, Clone)]
pub enum SettingValue {
    /// A value that fits the setting's kind.
    Fitting(u8),
    Number(Num),
    Text(String),
    Literal(Source),
}

#[derive(Arbitrary, Debug, Clone)]
pub struct Node {
    pub id: Ident,
    pub op: u8,
    /// One per input port, in order; ports past the end take the previous node.
    pub inputs: Vec<Source>,
    /// Bit j set: leave optional port j open.
    pub open: u8,
    pub settings: Vec<(u8, SettingValue)>,
    /// Now and then: an unknown field, or a required setting left out.
    pub oddity: u8,
    pub editor: Option<(i16, i16)>,
}

#[derive(Arbitrary, Debug, Clone)]
pub enum Default {
    Omit,
    Fitting(Num),
    Numbers(Vec<Num>),
}

#[derive(Arbitrary, Debug, Clone)]
pub struct Property {
    pub name: Ident,
    pub ty: u8,
    pub default: Default,
    pub min: Num,
    pub max: Num,
    pub flag: Option<bool>,
    pub texture_default: u8,
}

/// A graph unit test: probe inputs and property values, the surface colour or a node's output,
/// an expectation.
#[derive(Arbitrary, Debug, Clone)]
pub struct TestCase {
    pub inputs: Vec<(u8, Num)>,
    pub properties: Vec<(u8, Num)>,
    /// An earlier node (counted back from the last), or the surface colour.
    pub node: Option<(u8, Option<u8>)>,
    pub expect: Vec<Num>,
    pub tolerance: Option<Num>,
}

#[derive(Arbitrary, Debug, Clone)]
pub enum Damage {
    Truncate(u16),
    DuplicateKey(u16),
    Insert(u16, char),
}

#[derive(Arbitrary, Debug, Clone)]
pub struct Document {
    pub version: u8,
    pub name: Option<String>,
    pub properties: Vec<Property>,
    pub nodes: Vec<Node>,
    /// The `surface_output` added at the end (its op is forced); left out when `no_surface` is
    /// 255.
    pub surface: Node,
    pub no_surface: u8,
    /// A `vertex_output` added at the end.
    pub vertex: Option<Node>,
    pub tests: Vec<TestCase>,
    /// 0..=239: no damage.
    pub damage_roll: u8,
    pub damage: Damage,
}

fn ident(i: &Ident) -> String {
    match i {
        Ident::Plain(k) => format!("n{k}"),
        Ident::Hostile(k) => HOSTILE_NAMES[*k as usize % HOSTILE_NAMES.len()].to_owned(),
        Ident::Raw(s) => s.clone(),
    }
}

fn number(n: &Num) -> f64 {
    match n {
        Num::Small(k) => f64::from(*k) / 4.0,
        Num::Special(k) => SPECIAL_NUMBERS[*k as usize % SPECIAL_NUMBERS.len()],
        Num::Any(x) => *x,
    }
}

/// JSON cannot hold NaN or infinities; those become 0.
fn number_value(n: &Num) -> Value {
    serde_json::Number::from_f64(number(n))
        .map(Value::Number)
        .unwrap_or_else(|| json!(0))
}

fn swizzle_text(s: &Swizzle) -> String {
    match s {
        Swizzle::Mask(letters) => {
            let mut t = String::from(".");
            for l in letters.iter().take(5) {
                t.push(SWIZZLE_LETTERS[*l as usize % SWIZZLE_LETTERS.len()] as char);
            }
            if t.len() == 1 {
                t.push('x');
            }
            t
        }
        Swizzle::Matrix { cells, one_based } => {
            let mut t = String::from(".");
            for (r, c) in cells.iter().take(5) {
                if *one_based {
                    t.push_str(&format!("_{}{}", r % 5, c % 5));
                } else {
                    t.push_str(&format!("_m{}{}", r % 5, c % 5));
                }
            }
            if t.len() == 1 {
                t.push_str("_m00");
            }
            t
        }
    }
}

/// What the document has built so far, for sources to refer to.
struct Scope<'a> {
    /// (id, def) of each node written.
    nodes: Vec<(String, &'static NodeDef)>,
    properties: &'a [(String, &'static str)],
}

impl Scope<'_> {
    fn source(&self, s: &Source) -> Value {
        match s {
            Source::Node {
                back,
                port,
                swizzle,
            } => {
                let Some(k) = self.nodes.len().checked_sub(1 + *back as usize % 8) else {
                    return match self.nodes.last() {
                        Some((id, _)) => json!(id),
                        None => json!(0.5),
                    };
                };
                let (id, def) = &self.nodes[k.min(self.nodes.len() - 1)];
                let mut t = id.clone();
                if let Some(p) = port
                    && !def.outputs.is_empty()
                {
                    t.push('.');
                    t.push_str(def.outputs[*p as usize % def.outputs.len()].name);
                }
                if let Some(sw) = swizzle {
                    t.push_str(&swizzle_text(sw));
                }
                json!(t)
            }
            Source::Property { index, swizzle } => {
                if self.properties.is_empty() {
                    return json!(1.0);
                }
                let (name, _) = &self.properties[*index as usize % self.properties.len()];
                let mut t = format!("@{name}");
                if let Some(sw) = swizzle {
                    t.push_str(&swizzle_text(sw));
                }
                json!(t)
            }
            Source::Number(n) => number_value(n),
            Source::Array(items) => Value::Array(items.iter().take(5).map(number_value).collect()),
            Source::Bool(b) => json!(b),
            Source::Raw(r) => json!(r),
        }
    }

    /// A texture property of the kind `ty`, if one is declared.
    fn texture(&self, cube: bool) -> Option<Value> {
        self.properties
            .iter()
            .find(|(_, t)| {
                if cube {
                    matches!(*t, "texturecube" | "samplerCUBE")
                } else {
                    matches!(*t, "texture2d" | "sampler2D")
                }
            })
            .map(|(n, _)| json!(format!("@{n}")))
    }

    fn setting(&self, def: &NodeDef, which: u8, v: &SettingValue) -> Option<(String, Value)> {
        if def.settings.is_empty() {
            return None;
        }
        let s = &def.settings[which as usize % def.settings.len()];
        let value = match v {
            SettingValue::Fitting(k) => match &s.kind {
                SettingKind::Choice(choices) => json!(choices[*k as usize % choices.len()]),
                SettingKind::Number { min, max } => match k % 3 {
                    0 => json!(min),
                    1 => json!(max),
                    _ => json!(min + (max - min) * f64::from(*k) / 255.0),
                },
                SettingKind::Type => json!(TYPE_NAMES[*k as usize % TYPE_NAMES.len()]),
                SettingKind::Literal => {
                    let n = Num::Small(*k as i8);
                    match k % 4 {
                        0 => number_value(&n),
                        1 => json!([number(&n), 0.5]),
                        2 => json!([number(&n), 0.5, 1.0, 0.25]),
                        _ => json!(k % 2 == 0),
                    }
                }
                // A custom function's ports: one input, one output of a type from the list.
                SettingKind::Ports => {
                    json!({ "x": TYPE_NAMES[*k as usize % TYPE_NAMES.len()] })
                }
                SettingKind::PropertyName => {
                    if self.properties.is_empty() {
                        json!("_Missing")
                    } else {
                        json!(self.properties[*k as usize % self.properties.len()].0)
                    }
                }
                SettingKind::Text => {
                    let len = 1 + *k as usize % 4;
                    let set: &[u8] = if k & 0x80 == 0 { b"xyzw" } else { b"rgba" };
                    let mask: String = (0..len)
                        .map(|j| set[(*k as usize / 4 + j) % 4] as char)
                        .collect();
                    json!(mask)
                }
            },
            SettingValue::Number(n) => number_value(n),
            SettingValue::Text(t) => json!(t),
            SettingValue::Literal(src) => self.source(src),
        };
        Some((s.name.to_owned(), value))
    }

    fn node(&self, n: &Node, def: &'static NodeDef) -> Value {
        let mut m = Map::new();
        m.insert("op".into(), json!(def.op));
        let mut ins = Map::new();
        for (j, port) in def.inputs.iter().enumerate() {
            let optional = !matches!(port.default, PortDefault::Required);
            if optional && j < 8 && n.open & (1 << j) != 0 {
                continue;
            }
            let value = match port.ty {
                PortType::Concrete(Type::Texture2d) => self.texture(false),
                PortType::Concrete(Type::TextureCube) => self.texture(true),
                _ => None,
            };
            let value = value.unwrap_or_else(|| match n.inputs.get(j) {
                Some(src) => self.source(src),
                None => self.source(&Source::Node {
                    back: 0,
                    port: None,
                    swizzle: None,
                }),
            });
            ins.insert(port.name.to_owned(), value);
        }
        if !ins.is_empty() {
            m.insert("in".into(), Value::Object(ins));
        }
        for (which, v) in n.settings.iter().take(6) {
            if let Some((k, v)) = self.setting(def, *which, v) {
                m.insert(k, v);
            }
        }
        // Required settings that were not drawn get a fitting value.
        for (i, s) in def.settings.iter().enumerate() {
            if s.required
                && !m.contains_key(s.name)
                && n.oddity != 1
                && let Some((k, v)) = self.setting(def, i as u8, &SettingValue::Fitting(n.op))
            {
                m.insert(k, v);
            }
        }
        match n.oddity {
            2 => {
                m.insert("colour".into(), json!(1));
            }
            3 => {
                m.insert("in".into(), json!([1, 2]));
            }
            4 => {
                m.insert("op".into(), json!("multiplyy"));
            }
            _ => {}
        }
        if let Some((x, y)) = n.editor {
            m.insert("editor".into(), json!({"x": x, "y": y}));
        }
        Value::Object(m)
    }
}

fn property(p: &Property) -> (String, &'static str, Value) {
    let name = ident(&p.name);
    let ty = PROPERTY_TYPES[p.ty as usize % PROPERTY_TYPES.len()];
    let mut m = Map::new();
    m.insert("type".into(), json!(ty));
    let texture = matches!(
        ty,
        "texture2d" | "sampler2D" | "texturecube" | "samplerCUBE"
    );
    if texture {
        if !matches!(p.default, Default::Omit) {
            m.insert(
                "default".into(),
                json!(TEXTURE_DEFAULTS[p.texture_default as usize % TEXTURE_DEFAULTS.len()]),
            );
        }
        if let Some(b) = p.flag {
            m.insert("srgb".into(), json!(b));
        }
    } else {
        let count = match ty {
            "float2" | "half2" | "int2" => 2,
            "float3" | "half3" | "fixed3" => 3,
            "float4" | "half4" | "fixed4" | "int4" | "vector" | "color" => 4,
            "float4x4" => 16,
            _ => 1,
        };
        match &p.default {
            Default::Omit => {}
            Default::Fitting(n) => {
                let x = number(n);
                let x = if ty == "color" { x.abs().min(1.0) } else { x };
                let x = if ty.starts_with("int") { x.trunc() } else { x };
                let v = serde_json::Number::from_f64(x).map_or(json!(0), Value::Number);
                if count == 1 {
                    m.insert("default".into(), v);
                } else {
                    m.insert("default".into(), Value::Array(vec![v; count]));
                }
            }
            Default::Numbers(items) => {
                m.insert(
                    "default".into(),
                    Value::Array(items.iter().take(17).map(number_value).collect()),
                );
            }
        }
        if ty == "range" {
            m.insert("min".into(), number_value(&p.min));
            m.insert("max".into(), number_value(&p.max));
        }
        if ty == "color"
            && let Some(b) = p.flag
        {
            m.insert("hdr".into(), json!(b));
        }
    }
    (name, ty, Value::Object(m))
}

impl Document {
    /// The document as JSON text (pretty-printed, so damage and spans land on varied lines).
    pub fn to_text(&self) -> String {
        let defs = catalog::all();
        let plain: Vec<&'static NodeDef> = defs
            .iter()
            .copied()
            .filter(|d| d.output == OutputKind::None)
            .collect();
        let mut top = Map::new();
        top.insert(
            "matgraph".into(),
            json!(if self.version < 255 { 1 } else { 2 }),
        );
        if let Some(name) = &self.name {
            top.insert("name".into(), json!(name));
        }
        let mut props = Map::new();
        let mut declared: Vec<(String, &'static str)> = Vec::new();
        for p in self.properties.iter().take(8) {
            let (name, ty, v) = property(p);
            declared.push((name.clone(), ty));
            props.insert(name, v);
        }
        if !props.is_empty() {
            top.insert("properties".into(), Value::Object(props));
        }
        let mut scope = Scope {
            nodes: Vec::new(),
            properties: &declared,
        };
        let mut nodes = Map::new();
        for n in self.nodes.iter().take(48) {
            // Mostly ordinary nodes; an output node now and then (two are a diagnostic).
            let def = if n.op >= 250 {
                defs[n.op as usize % defs.len()]
            } else {
                plain[n.op as usize % plain.len()]
            };
            let id = ident(&n.id);
            let v = scope.node(n, def);
            nodes.insert(id.clone(), v);
            scope.nodes.push((id, def));
        }
        let surface = (self.no_surface < 255).then_some(&self.surface);
        for (n, op, id) in [
            (surface, "surface_output", "out"),
            (self.vertex.as_ref(), "vertex_output", "vout"),
        ] {
            if let (Some(n), Some(def)) = (n, catalog::lookup(op)) {
                let v = scope.node(n, def);
                nodes.insert(id.to_owned(), v);
            }
        }
        top.insert("nodes".into(), Value::Object(nodes));
        if !self.tests.is_empty() {
            let tests = self
                .tests
                .iter()
                .take(3)
                .map(|t| test_case(t, &scope))
                .collect();
            top.insert("tests".into(), Value::Array(tests));
        }
        let text = serde_json::to_string_pretty(&Value::Object(top)).unwrap_or_default();
        if self.damage_roll < 240 {
            return text;
        }
        damage(text, &self.damage)
    }
}

fn test_case(t: &TestCase, scope: &Scope) -> Value {
    let inputs = matgraph_graph::format::TEST_INPUTS;
    let mut m = Map::new();
    let mut ins = Map::new();
    for (k, x) in t.inputs.iter().take(4) {
        let (name, n) = inputs[*k as usize % inputs.len()];
        let x = number_value(x);
        ins.insert(
            name.to_owned(),
            if n == 1 { x } else { Value::Array(vec![x; n]) },
        );
    }
    if !ins.is_empty() {
        m.insert("inputs".into(), Value::Object(ins));
    }
    let mut props = Map::new();
    for (k, x) in t.properties.iter().take(4) {
        if let Some((name, _)) = scope
            .properties
            .get(*k as usize % scope.properties.len().max(1))
        {
            props.insert(name.clone(), number_value(x));
        }
    }
    if !props.is_empty() {
        m.insert("properties".into(), Value::Object(props));
    }
    if let Some((back, port)) = t.node
        && let Some(k) = scope.nodes.len().checked_sub(1 + back as usize % 8)
    {
        let (id, def) = &scope.nodes[k];
        m.insert("node".into(), json!(id));
        if let (Some(p), false) = (port, def.outputs.is_empty()) {
            m.insert(
                "port".into(),
                json!(def.outputs[p as usize % def.outputs.len()].name),
            );
        }
    }
    let expect: Vec<Value> = t.expect.iter().take(4).map(number_value).collect();
    m.insert(
        "expect".into(),
        if expect.len() == 1 {
            expect[0].clone()
        } else {
            Value::Array(expect)
        },
    );
    if let Some(tol) = &t.tolerance {
        m.insert("tolerance".into(), number_value(tol));
    }
    Value::Object(m)
}

fn damage(mut text: String, d: &Damage) -> String {
    let at = |k: u16, text: &str| {
        let mut i = k as usize % (text.len() + 1);
        while !text.is_char_boundary(i) {
            i -= 1;
        }
        i
    };
    match d {
        Damage::Truncate(k) => {
            let i = at(*k, &text);
            text.truncate(i);
        }
        Damage::DuplicateKey(k) => {
            // Repeat the member that starts on the line at `k` (a key occurs twice).
            let i = at(*k, &text);
            let start = text[..i].rfind('\n').map_or(0, |s| s + 1);
            let end = text[i..].find('\n').map_or(text.len(), |e| i + e);
            let line = text[start..end].trim_end_matches(',').to_owned();
            let scalar = !line.ends_with('{') && !line.ends_with('[');
            if line.trim_start().starts_with('"') && line.contains(':') && scalar {
                text.insert_str(start, &format!("{line},\n"));
            }
        }
        Damage::Insert(k, c) => {
            let i = at(*k, &text);
            text.insert(i, *c);
        }
    }
    text
}
