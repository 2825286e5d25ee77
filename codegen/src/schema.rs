//! The JSON Schema of the material format (`matgraph schema`), generated from the node catalog
//! so that it cannot drift from it: every op, with its settings (choices, number ranges, type
//! names, literals) and its input port names, typed and documented.
//!
//! The schema is JSON Schema draft-07 (what editors such as VS Code read best). It checks the
//! document's structure, as the parser does: ops, settings, port names, property types and their
//! defaults' shape, the tests section. Whatever needs the graph (sources resolving, types
//! meeting, cycles) is the compiler's job: `matgraph check`. A document the compiler accepts is
//! always valid against the schema (tested against every example).

use matgraph_graph::catalog::{self, NodeDef, OutputType, PortDefault, PortType, SettingKind};
use matgraph_graph::format::TEST_INPUTS;
use matgraph_graph::ir::Input;
use matgraph_graph::{Elem, Type};
use serde_json::{Map, Value, json};

/// The format version the schema describes.
pub const FORMAT_VERSION: u64 = 1;

const IDENTIFIER: &str = "^[A-Za-z_][A-Za-z0-9_]{0,63}$";

/// Every Cg type name the format accepts (`Type::parse`), in a stable order.
pub fn type_names() -> Vec<String> {
    let mut names = Vec::new();
    for elem in ["float", "half", "fixed", "int", "bool"] {
        for suffix in ["", "2", "3", "4"] {
            names.push(format!("{elem}{suffix}"));
        }
        for r in 2..=4 {
            for c in 2..=4 {
                names.push(format!("{elem}{r}x{c}"));
            }
        }
    }
    names.extend(["texture2d", "sampler2D", "texturecube", "samplerCUBE"].map(String::from));
    names.retain(|n| Type::parse(n).is_some());
    names
}

/// A property's storage family, for the shape of its default.
enum PropKind {
    /// Scalars and vectors: a number (broadcast) or `n` numbers.
    Numbers(usize),
    Matrix,
    Color,
    Range,
    Texture2d,
    TextureCube,
}

/// Every property type name, with its kind (the parser's rules: non-bool scalars and vectors,
/// `float4x4`, and the named types).
fn property_types() -> Vec<(String, PropKind)> {
    let mut out: Vec<(String, PropKind)> = Vec::new();
    for name in type_names() {
        match Type::parse(&name) {
            Some(t @ Type::Vector { elem, .. }) if elem != Elem::Bool => {
                out.push((name, PropKind::Numbers(t.components())))
            }
            Some(Type::Matrix {
                rows: 4,
                cols: 4,
                elem: Elem::Float,
            }) => out.push((name, PropKind::Matrix)),
            _ => {}
        }
    }
    out.push(("vector".into(), PropKind::Numbers(4)));
    out.push(("range".into(), PropKind::Range));
    out.push(("color".into(), PropKind::Color));
    for n in ["texture2d", "sampler2D"] {
        out.push((n.into(), PropKind::Texture2d));
    }
    for n in ["texturecube", "samplerCUBE"] {
        out.push((n.into(), PropKind::TextureCube));
    }
    out
}

fn numbers(n: usize) -> Value {
    json!({ "type": "array", "items": { "type": "number" }, "minItems": n, "maxItems": n })
}

fn number_or_numbers(n: usize) -> Value {
    json!({ "anyOf": [ { "type": "number" }, numbers(n) ] })
}

fn port_type(ty: &PortType) -> String {
    match ty {
        PortType::Concrete(t) => t.to_string(),
        PortType::Generic => "T (any numeric scalar or vector; the node's T ports unify)".into(),
        PortType::Generic3 => "a 3-vector of any float precision".into(),
        PortType::Any => "any value (not a texture)".into(),
    }
}

fn input_name(i: Input) -> String {
    use matgraph_graph::ir::Space;
    let space = |s: Space| match s {
        Space::Object => "object",
        Space::World => "world",
        Space::View => "view",
        Space::Tangent => "tangent",
    };
    match i {
        Input::Uv(s) => format!("UV set {s}"),
        Input::Position(s) => format!("the {} position", space(s)),
        Input::Normal(s) => format!("the interpolated {} normal", space(s)),
        Input::Tangent(s) => format!("the {} tangent", space(s)),
        Input::TangentSign => "the tangent's handedness".into(),
        Input::ViewDir(s) => format!("the {} view direction", space(s)),
        Input::VertexColor => "the vertex colour".into(),
        Input::Time => "the time".into(),
        Input::LightDir => "the direction towards the light".into(),
        Input::LightColor => "the light colour".into(),
        Input::Ambient => "the ambient colour".into(),
        Input::CameraPos => "the camera position".into(),
    }
}

fn port_default(d: &PortDefault) -> String {
    match d {
        PortDefault::Required => "required (an open input is an error on a live node)".into(),
        PortDefault::Optional => "optional".into(),
        PortDefault::Value(v) => {
            let parts: Vec<String> = v.iter().map(|x| format!("{x}")).collect();
            if parts.len() == 1 {
                format!("default {}", parts[0])
            } else {
                format!("default ({})", parts.join(", "))
            }
        }
        PortDefault::Input(i) => format!("default: {}", input_name(*i)),
    }
}

fn output_type(t: &OutputType) -> String {
    match t {
        OutputType::Concrete(t) => t.to_string(),
        OutputType::Generic => "T".into(),
        OutputType::GenericScalar => "a scalar of T's precision".into(),
        OutputType::Computed => "set by the node".into(),
    }
}

fn setting_schema(kind: &SettingKind, default: Option<&str>, type_enum: &Value) -> Value {
    let mut s = match kind {
        SettingKind::Choice(choices) => json!({ "type": "string", "enum": choices }),
        SettingKind::Number { min, max } => {
            json!({ "type": "number", "minimum": min, "maximum": max })
        }
        SettingKind::Type => json!({ "type": "string", "enum": type_enum }),
        SettingKind::Literal => json!({
            "anyOf": [
                { "type": "number" },
                { "type": "boolean" },
                { "type": "array", "items": { "type": "number" }, "minItems": 2, "maxItems": 4 }
            ]
        }),
        SettingKind::Text | SettingKind::PropertyName => json!({ "type": "string" }),
        SettingKind::Ports => json!({
            "type": "object",
            "description": "port name -> Cg type",
            "propertyNames": { "pattern": IDENTIFIER },
            "additionalProperties": { "type": "string", "enum": type_enum },
        }),
    };
    if let Some(d) = default {
        s["description"] = json!(format!("default: {d}"));
    }
    s
}

fn op_schema(def: &NodeDef, type_enum: &Value) -> Value {
    let mut inputs = Map::new();
    for p in def.inputs {
        inputs.insert(
            p.name.to_owned(),
            json!({
                "$ref": "#/definitions/source",
                "description": format!("{}; {}", port_type(&p.ty), port_default(&p.default)),
            }),
        );
    }
    let mut props = Map::new();
    props.insert("op".into(), json!({ "const": def.op }));
    // A subgraph node's ports are its file's properties, a custom function's its `inputs`:
    // any identifier.
    let ports = if catalog::declares_ports(def) {
        json!({
            "type": "object",
            "description": "the node's declared inputs (a subgraph's properties, a custom function's `inputs`): port -> source",
            "properties": {},
            "propertyNames": { "pattern": IDENTIFIER },
            "additionalProperties": { "$ref": "#/definitions/source" },
        })
    } else {
        json!({
            "type": "object",
            "description": format!("`{}` inputs: port -> source", def.op),
            "properties": inputs,
            "additionalProperties": false,
        })
    };
    props.insert("in".into(), ports);
    props.insert(
        "editor".into(),
        json!({ "$ref": "#/definitions/editor_position" }),
    );
    let mut required = vec!["op"];
    for s in def.settings {
        props.insert(
            s.name.to_owned(),
            setting_schema(&s.kind, s.default, type_enum),
        );
        if s.required {
            required.push(s.name);
        }
    }
    let outputs: Vec<String> = def
        .outputs
        .iter()
        .map(|o| format!("{} ({})", o.name, output_type(&o.ty)))
        .collect();
    let mut doc = def.doc.to_owned();
    if !outputs.is_empty() {
        doc.push_str(&format!(" Outputs: {}.", outputs.join(", ")));
    }
    json!({
        "type": "object",
        "description": doc,
        "properties": props,
        "required": required,
        "additionalProperties": false,
    })
}

fn property_schema() -> Value {
    let kinds = property_types();
    let names: Vec<&str> = kinds.iter().map(|(n, _)| n.as_str()).collect();
    let mut cases = Vec::new();
    let when = |types: Vec<&str>, then: Value| {
        json!({
            "if": { "properties": { "type": { "enum": types } }, "required": ["type"] },
            "then": then,
        })
    };
    let only = |allowed: &[&str]| -> Value {
        // Fields that apply to other types only are errors.
        let all = ["min", "max", "hdr", "srgb"];
        let mut props = Map::new();
        for f in all {
            if !allowed.contains(&f) {
                props.insert(f.into(), json!(false));
            }
        }
        Value::Object(props)
    };
    for n in [1usize, 2, 3, 4] {
        let types: Vec<&str> = kinds
            .iter()
            .filter(|(_, k)| matches!(k, PropKind::Numbers(m) if *m == n))
            .map(|(t, _)| t.as_str())
            .collect();
        let mut props = only(&[]);
        props["default"] = number_or_numbers(n);
        cases.push(when(types, json!({ "properties": props })));
    }
    let mut m = only(&[]);
    m["default"] = numbers(16);
    m["default"]["description"] = json!("16 numbers, row-major");
    cases.push(when(vec!["float4x4"], json!({ "properties": m })));
    let mut r = only(&["min", "max"]);
    r["default"] = number_or_numbers(1);
    cases.push(when(
        vec!["range"],
        json!({ "properties": r, "required": ["min", "max"] }),
    ));
    let mut c = only(&["hdr"]);
    c["default"] = number_or_numbers(4);
    c["default"]["description"] = json!("linear [r, g, b, a], 0..1 unless \"hdr\": true");
    cases.push(when(vec!["color"], json!({ "properties": c })));
    let mut t = only(&["srgb"]);
    let png = json!({ "type": "string", "pattern": "^.+\\.[pP][nN][gG]$", "description": "a PNG file, relative to the material file" });
    t["default"] = json!({ "anyOf": [
        { "enum": matgraph_graph::format::TEXTURE_DEFAULTS },
        png,
    ] });
    cases.push(when(
        vec!["texture2d", "sampler2D"],
        json!({ "properties": t }),
    ));
    let mut tc = only(&["srgb"]);
    tc["default"] = json!({ "anyOf": [
        { "enum": matgraph_graph::format::CUBE_DEFAULTS },
        { "type": "array", "items": png, "minItems": 6, "maxItems": 6, "description": "six faces: +X, -X, +Y, -Y, +Z, -Z" },
    ] });
    cases.push(when(
        vec!["texturecube", "samplerCUBE"],
        json!({ "properties": tc }),
    ));
    json!({
        "type": "object",
        "description": "A material input (spec section 4): scalars and vectors go into the uniform struct, textures get a texture and a sampler binding.",
        "properties": {
            "type": { "type": "string", "enum": names },
            "default": { "description": "a number, an array of numbers, or a texture name" },
            "min": { "type": "number", "description": "range: the slider's minimum" },
            "max": { "type": "number", "description": "range: the slider's maximum" },
            "hdr": { "type": "boolean", "description": "color: allow components above 1" },
            "srgb": { "type": "boolean", "description": "texture: the texels are sRGB colour (true by default, false for \"bump\")" },
            "display": { "type": "string", "description": "label in the editor's inspector" },
        },
        "required": ["type"],
        "additionalProperties": false,
        "allOf": cases,
    })
}

fn tests_schema() -> Value {
    let mut inputs = Map::new();
    for (name, n) in TEST_INPUTS {
        inputs.insert(
            (*name).to_owned(),
            if *n == 1 {
                number_or_numbers(1)
            } else {
                numbers(*n)
            },
        );
    }
    json!({
        "type": "array",
        "description": "Graph unit tests: probe inputs and property values -> the expected surface colour (rgba) or a node's output, within a tolerance (`matgraph test`).",
        "items": {
            "type": "object",
            "properties": {
                "name": { "type": "string" },
                "inputs": {
                    "type": "object",
                    "description": "probe inputs (world space; unset ones take the probe's defaults)",
                    "properties": inputs,
                    "additionalProperties": false,
                },
                "properties": {
                    "type": "object",
                    "description": "property values by name (others take their defaults)",
                    "additionalProperties": { "$ref": "#/definitions/numbers" },
                },
                "node": { "type": "string", "pattern": IDENTIFIER, "description": "the node whose output is checked; absent: the surface colour and alpha" },
                "port": { "type": "string", "description": "the node's output port (default: its first)" },
                "expect": { "$ref": "#/definitions/numbers" },
                "tolerance": { "type": "number", "minimum": 0, "description": "largest allowed absolute error per component (default 1e-4)" },
            },
            "required": ["expect"],
            "additionalProperties": false,
        }
    })
}

/// The JSON Schema (draft-07) of a material document.
pub fn schema() -> Value {
    let type_enum = json!(type_names());
    let ops: Vec<&str> = catalog::all().iter().map(|d| d.op).collect();
    let docs: Vec<&str> = catalog::all().iter().map(|d| d.doc).collect();
    let mut definitions = Map::new();
    definitions.insert(
        "source".into(),
        json!({
            "description": "A source: \"node\", \"node.port\", \"@property\", each with an optional swizzle (\"albedo.rgb\", \"@_Color.a\", \"m._m00_m11\"), or a literal (a number, 2-4 numbers, or true/false)",
            "anyOf": [
                { "type": "string", "pattern": "^@?[A-Za-z_][A-Za-z0-9_]*(\\.[A-Za-z0-9_]+)*$" },
                { "type": "number" },
                { "type": "boolean" },
                { "type": "array", "items": { "type": "number" }, "minItems": 2, "maxItems": 4 }
            ]
        }),
    );
    definitions.insert(
        "numbers".into(),
        json!({ "anyOf": [ { "type": "number" }, { "type": "array", "items": { "type": "number" } } ] }),
    );
    definitions.insert(
        "editor_position".into(),
        json!({ "type": "object", "description": "layout for the visual editor; the compiler ignores it" }),
    );
    definitions.insert("property".into(), property_schema());
    let mut cases = Vec::new();
    for def in catalog::all() {
        let name = format!("op_{}", def.op);
        definitions.insert(name.clone(), op_schema(def, &type_enum));
        cases.push(json!({
            "if": { "properties": { "op": { "const": def.op } }, "required": ["op"] },
            "then": { "$ref": format!("#/definitions/{name}") },
        }));
    }
    definitions.insert(
        "node".into(),
        json!({
            "type": "object",
            "description": "A node: { \"op\": ..., \"in\": { port: source }, ...settings }",
            "properties": {
                "op": { "type": "string", "enum": ops, "enumDescriptions": docs },
            },
            "required": ["op"],
            "allOf": cases,
        }),
    );
    definitions.insert("tests".into(), tests_schema());
    json!({
        "$schema": "http://json-schema.org/draft-07/schema#",
        "title": "matgraph material",
        "description": "A matgraph material graph, format version 1: properties (inputs), nodes (a DAG ending in surface_output and/or vertex_output) and optional graph unit tests.",
        "type": "object",
        "properties": {
            "$schema": { "type": "string", "description": "where editors find this schema; the compiler ignores it" },
            "matgraph": { "const": FORMAT_VERSION, "description": "the format version" },
            "name": { "type": "string" },
            "properties": {
                "type": "object",
                "propertyNames": { "pattern": IDENTIFIER },
                "additionalProperties": { "$ref": "#/definitions/property" },
            },
            "nodes": {
                "type": "object",
                "propertyNames": { "pattern": IDENTIFIER },
                "additionalProperties": { "$ref": "#/definitions/node" },
            },
            "tests": { "$ref": "#/definitions/tests" },
            "editor": { "type": "object", "description": "editor state; the compiler ignores it" },
            "subgraph": {
                "type": "object",
                "description": "makes this document a subgraph (no output node): its properties are its inputs, these its outputs",
                "properties": {
                    "outputs": {
                        "type": "object",
                        "description": "output port -> source in this subgraph",
                        "propertyNames": { "pattern": IDENTIFIER },
                        "additionalProperties": { "type": "string" },
                        "minProperties": 1,
                    },
                },
                "required": ["outputs"],
                "additionalProperties": false,
            },
            "precision": {
                "enum": matgraph_graph::format::PRECISIONS,
                "description": "the precision mode a build in the declared mode (the default) uses; auto chooses f16 or f32 per value by an error bound within `tolerance`",
            },
            "tolerance": {
                "type": "number",
                "exclusiveMinimum": 0,
                "maximum": 1,
                "description": "what auto precision may add to an output's error (default 1/255)",
            },
        },
        "required": ["matgraph", "nodes"],
        "additionalProperties": false,
        "definitions": definitions,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_op_settings_and_ports_are_listed() {
        let s = schema();
        let ops = s["definitions"]["node"]["properties"]["op"]["enum"]
            .as_array()
            .unwrap();
        assert_eq!(ops.len(), catalog::all().len());
        for def in catalog::all() {
            let d = &s["definitions"][format!("op_{}", def.op)];
            assert!(d.is_object(), "{}", def.op);
            for p in def.inputs {
                assert!(d["properties"]["in"]["properties"][p.name].is_object());
            }
            for st in def.settings {
                assert!(d["properties"][st.name].is_object());
            }
        }
    }

    #[test]
    fn every_type_name_parses_and_property_types_are_accepted() {
        for n in type_names() {
            assert!(Type::parse(&n).is_some(), "{n}");
        }
        for (name, kind) in property_types() {
            let extra = match kind {
                PropKind::Range => r#", "min": 0, "max": 1"#,
                _ => "",
            };
            let text = format!(
                r#"{{ "matgraph": 1, "properties": {{ "p": {{ "type": "{name}"{extra} }} }}, "nodes": {{ "out": {{ "op": "surface_output" }} }} }}"#
            );
            let (m, d) = matgraph_graph::compile(&text);
            assert!(m.is_some(), "{name}: {}", d.render("t", &text));
        }
    }
}
