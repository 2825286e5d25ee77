//! The document's types: what a material file says, as written.

use crate::json::{Spans, escape_token};
use crate::types::Type;
use serde_json::Value;
use std::sync::Arc;

/// A parsed document: syntax, structure and identifiers are checked; what the node kinds make of
/// it (ops, settings, ports, sources) is the checker's business. The editor edits the JSON itself
/// (`edit::Doc`) and compiles through this.
#[derive(Clone, Debug, PartialEq)]
pub struct Document {
    pub name: Option<String>,
    pub properties: Vec<PropertyDecl>,
    pub nodes: Vec<NodeDecl>,
    /// The optional graph unit tests (`"tests"`).
    pub tests: Vec<TestDecl>,
    /// The document's precision mode (`"precision"`, one of [`PRECISIONS`]), when it names one.
    pub precision: Option<String>,
    /// `"tolerance"`: the error that `"precision": "auto"` may add to an output.
    pub tolerance: Option<f64>,
    /// Editor layout, ignored by the compiler.
    pub editor: Option<Value>,
    /// A subgraph document's outputs (spec section 10): present instead of an output node.
    pub subgraph: Option<SubgraphDecl>,
    /// Ids of nodes and names of properties that are declared but could not be read (already
    /// reported): references to them are not reported again.
    pub unreadable: Unreadable,
    /// Where each value and key is in the text, which every stage's diagnostics are located
    /// from ([`Diagnostics::locate`](crate::Diagnostics::locate)); indexed once, when first needed.
    pub spans: Arc<Spans>,
}

/// A subgraph's `"subgraph"` object: its output ports, each a source in the subgraph (`"wrap.out"`,
/// `"m.x"`, `"@albedo"`), in document order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SubgraphDecl {
    pub outputs: Vec<(String, String)>,
}

impl SubgraphDecl {
    pub fn output_pointer(name: &str) -> String {
        format!("/subgraph/outputs/{}", escape_token(name))
    }
}

/// The precision modes a document or a build may ask for (spec section 7); the evaluator's
/// `Precision` is these.
pub const PRECISIONS: &[&str] = &["declared", "all-float", "strict", "auto"];

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Unreadable {
    pub nodes: std::collections::HashSet<String>,
    pub properties: std::collections::HashSet<String>,
    /// `nodes` itself was missing or not an object.
    pub all_nodes: bool,
    /// Node fields whose value is no setting value at all (null, an object, an array of more
    /// than numbers), or whose value was reported already (a number beyond the limits): the
    /// checker, which knows what the op expects there, explains them or stays quiet.
    pub settings: Vec<UnreadableSetting>,
}

/// A node field that the document could not keep as a [`SettingValue`].
#[derive(Clone, Debug, PartialEq)]
pub struct UnreadableSetting {
    pub node: String,
    pub name: String,
    /// What the JSON value is (`"null"`, `"an object"`, `"an array"`); `None` when the value
    /// was reported here already.
    pub found: Option<&'static str>,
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

impl PropertyType {
    /// A texture (2D or cube): bound as a texture and sampler, not a uniform member.
    pub fn is_texture(&self) -> bool {
        matches!(self, PropertyType::Texture2d | PropertyType::TextureCube)
    }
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

/// What an input port is connected to, as written.
#[derive(Clone, Debug, PartialEq)]
pub enum SourceDecl {
    /// `"node"`, `"node.port"`, `"@prop"`, with an optional swizzle; parsed by `source`.
    Ref(String),
    Number(f64),
    Array(Vec<f64>),
    Bool(bool),
}

/// A node's setting as written: a string, a number or a literal (a boolean or an array of
/// numbers). The checker reads it by its [`SettingDef`](crate::catalog::SettingDef): a type
/// setting's string becomes `Type`, a number at a literal setting a `Literal`.
#[derive(Clone, Debug, PartialEq)]
pub enum SettingValue {
    Str(String),
    Number(f64),
    Literal(SourceDecl),
    Type(Type),
    /// An object whose values are strings, in document order (`"inputs": {"x": "float3"}`).
    Ports(Vec<(String, String)>),
}

#[derive(Clone, Debug, PartialEq)]
pub struct NodeDecl {
    pub id: String,
    pub op: String,
    /// Every field under `in`, in document order (ports the op lacks included: the checker
    /// reports them).
    pub inputs: Vec<(String, SourceDecl)>,
    /// Every field beside `op`, `in` and `editor`, in document order (the checker reports the
    /// ones the op does not have).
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
