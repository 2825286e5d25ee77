//! The node catalog: every node kind defined once, as data plus a small lowering function.
//!
//! A [`NodeDef`] names the op, its input ports (type and default), its output ports, its settings
//! and its documentation; `lower` turns one node into typed IR through [`NodeCtx`]. Type checking
//! (port unification and conversions), WGSL emission, constant folding, the reference evaluator
//! and the editor all read these definitions; none of them matches on node kinds.
//!
//! Adding a node kind: write its `NodeDef` in the module of its category and add it to that
//! module's `DEFS`; `tests::registry_is_complete` keeps the registry honest.

pub mod auto;
mod ctx;
pub mod custom;
mod geometry;
mod lighting;
mod math;
pub mod methods;
mod output;
mod reroute;
pub mod subgraph;
mod texture;
mod vector;

use crate::ir::Input;
use crate::types::Type;
pub use ctx::{Binding, NodeCtx};
use std::collections::HashMap;
use std::sync::OnceLock;

/// How an input port is typed (spec section 2).
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum PortType {
    /// A concrete type; sources convert to it by the section 2 rules.
    Concrete(Type),
    /// Generic `T`: a numeric scalar or vector. All `T` ports of a node unify to one width (the
    /// narrowest vector connected, wider ones truncate with a warning, as in HLSL and Shader
    /// Graph's Dynamic Vector) and the widest precision.
    Generic,
    /// Generic precision, fixed width 3 (cross, reflect of directions).
    Generic3,
    /// Anything but a resource, taken as it is (cast, swizzle, split, mul, append).
    Any,
}

/// The default of an unconnected input.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum PortDefault {
    /// Leaving it open is an error.
    Required,
    /// Left open, the node sees no value (the node's documentation says what that means).
    Optional,
    /// A constant, broadcast to the port's type.
    Value(&'static [f64]),
    /// A mesh or scene input.
    Input(Input),
}

#[derive(Copy, Clone, Debug)]
pub struct InputDef {
    pub name: &'static str,
    pub ty: PortType,
    pub default: PortDefault,
    /// The port takes a colour (linear RGB): an editor edits its literal with a colour picker.
    pub colour: bool,
}

impl InputDef {
    /// The same port, marked as taking a colour.
    pub const fn as_colour(self) -> InputDef {
        InputDef {
            colour: true,
            ..self
        }
    }
}

/// How an output port is typed.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum OutputType {
    Concrete(Type),
    /// The unified generic type.
    Generic,
    /// A scalar of the unified generic precision.
    GenericScalar,
    /// Decided by the node's lowering (cast, swizzle, constant, property, ...).
    Computed,
}

#[derive(Copy, Clone, Debug)]
pub struct OutputDef {
    pub name: &'static str,
    pub ty: OutputType,
}

#[derive(Copy, Clone, Debug)]
pub enum SettingKind {
    /// One of these words.
    Choice(&'static [&'static str]),
    /// A number within the bounds.
    Number { min: f64, max: f64 },
    /// A type name (`float3`).
    Type,
    /// A literal (number, array, bool).
    Literal,
    /// A string checked by the node itself (a swizzle mask).
    Text,
    /// The name of one of the material's properties: the node reads that property (`property`).
    /// Renaming the property renames it here; an editor offers the blackboard's names.
    PropertyName,
    /// An object of names to type names (a custom function's `inputs` and `outputs`).
    Ports,
}

#[derive(Copy, Clone, Debug)]
pub struct SettingDef {
    pub name: &'static str,
    pub kind: SettingKind,
    pub required: bool,
    /// Written out where the setting is optional.
    pub default: Option<&'static str>,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Category {
    Input,
    Constant,
    Math,
    Vector,
    Texture,
    Lighting,
    Output,
    /// Graph structure: a node that uses a subgraph.
    Graph,
    /// Organising the canvas (reroute points): no computation.
    Utility,
}

/// Where a node's outputs may be computed.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum OutputKind {
    /// An ordinary node.
    None,
    /// The fragment output (at most one per material).
    Surface,
    /// The vertex output (at most one per material).
    Vertex,
}

/// Lowering failed; the reason is already reported through the context.
#[derive(Debug)]
pub struct Failed;

pub type Lower = fn(&mut NodeCtx) -> Result<(), Failed>;

pub struct NodeDef {
    pub op: &'static str,
    pub category: Category,
    pub doc: &'static str,
    pub inputs: &'static [InputDef],
    pub outputs: &'static [OutputDef],
    pub settings: &'static [SettingDef],
    /// Int sources into the generic ports compute as float (transcendental functions).
    pub float_only: bool,
    pub output: OutputKind,
    pub lower: Lower,
}

impl NodeDef {
    pub fn input(&self, name: &str) -> Option<&InputDef> {
        self.inputs.iter().find(|p| p.name == name)
    }

    pub fn output_port(&self, name: &str) -> Option<&OutputDef> {
        self.outputs.iter().find(|p| p.name == name)
    }

    pub fn setting(&self, name: &str) -> Option<&SettingDef> {
        self.settings.iter().find(|s| s.name == name)
    }
}

impl std::fmt::Debug for NodeDef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NodeDef")
            .field("op", &self.op)
            .finish_non_exhaustive()
    }
}

/// Shorthands for writing definitions.
pub(crate) mod dsl {
    use super::*;

    pub const fn input(name: &'static str, ty: PortType, default: PortDefault) -> InputDef {
        InputDef {
            name,
            ty,
            default,
            colour: false,
        }
    }
    pub const fn t(name: &'static str) -> InputDef {
        input(name, PortType::Generic, PortDefault::Required)
    }
    pub const fn t_or(name: &'static str, value: &'static [f64]) -> InputDef {
        input(name, PortType::Generic, PortDefault::Value(value))
    }
    pub const fn out(ty: OutputType) -> OutputDef {
        OutputDef { name: "out", ty }
    }
    pub const OUT_T: &[OutputDef] = &[out(OutputType::Generic)];
    pub const OUT_SCALAR: &[OutputDef] = &[out(OutputType::GenericScalar)];
    pub const OUT_COMPUTED: &[OutputDef] = &[out(OutputType::Computed)];
    pub const fn concrete(ty: Type) -> PortType {
        PortType::Concrete(ty)
    }
    pub const fn choice(
        name: &'static str,
        choices: &'static [&'static str],
        default: &'static str,
    ) -> SettingDef {
        SettingDef {
            name,
            kind: SettingKind::Choice(choices),
            required: false,
            default: Some(default),
        }
    }
    pub const METHODS: &[&str] = super::methods::POW;
    /// The error budget of `"method": "auto"` (default 1/255).
    pub const TOLERANCE: SettingDef = SettingDef {
        name: "tolerance",
        kind: SettingKind::Number { min: 0.0, max: 1.0 },
        required: false,
        default: Some("0.00392156862745098"),
    };
    /// Where a lighting term is evaluated (spec section 9): per pixel, or per vertex and
    /// interpolated (Gouraud; `ir::Op::Interpolated`).
    pub const EVALUATE: SettingDef = choice("evaluate", &["fragment", "vertex"], "fragment");
}

/// Every node kind, in catalog order.
pub fn all() -> &'static [&'static NodeDef] {
    static ALL: OnceLock<Vec<&'static NodeDef>> = OnceLock::new();
    ALL.get_or_init(|| {
        [
            geometry::DEFS,
            math::DEFS,
            vector::DEFS,
            texture::DEFS,
            lighting::DEFS,
            output::DEFS,
            subgraph::DEFS,
            custom::DEFS,
            reroute::DEFS,
        ]
        .iter()
        .flat_map(|defs| defs.iter().copied())
        .collect()
    })
}

/// The names of the settings that choose a method (spec section 9): `method` (how the node's
/// own term is computed) and `normalize` (how a lighting node normalises internally).
pub const METHOD_SETTINGS: &[&str] = &["method", "normalize"];

/// A node's method settings with their choices, in declaration order: what a sweep over methods
/// (the bench, `"method": "auto"`) iterates. Empty for a node without methods.
pub fn method_settings(def: &NodeDef) -> Vec<(&'static str, &'static [&'static str])> {
    def.settings
        .iter()
        .filter(|s| METHOD_SETTINGS.contains(&s.name))
        .filter_map(|s| match s.kind {
            SettingKind::Choice(words) => Some((s.name, words)),
            _ => None,
        })
        .collect()
}

/// The node kind that computes the given output of the material (`surface_output`,
/// `vertex_output`): what a new material starts with, found by role rather than by name.
pub fn output_node(kind: OutputKind) -> Option<&'static NodeDef> {
    all().iter().copied().find(|d| d.output == kind)
}

/// The node kind that reads a material property, and its setting that names the property.
pub fn property_reader() -> Option<(&'static NodeDef, &'static SettingDef)> {
    all().iter().find_map(|d| {
        d.settings
            .iter()
            .find(|s| matches!(s.kind, SettingKind::PropertyName))
            .map(|s| (*d, s))
    })
}

/// The reroute point: the one node kind that passes its input on unchanged (`Utility`), which
/// the editor puts on a wire.
pub fn pass_through() -> &'static NodeDef {
    reroute::DEFS[0]
}

/// The definition of `op`.
pub fn lookup(op: &str) -> Option<&'static NodeDef> {
    static BY_NAME: OnceLock<HashMap<&'static str, &'static NodeDef>> = OnceLock::new();
    BY_NAME
        .get_or_init(|| all().iter().map(|d| (d.op, *d)).collect())
        .get(op)
        .copied()
}

/// Whether nodes of `def` declare their own ports (a subgraph's are its file's, a custom
/// function's its `inputs` and `outputs`): their `NodeDef` has none, `with_ports` makes them.
pub fn declares_ports(def: &NodeDef) -> bool {
    subgraph::is_subgraph(def) || custom::is_custom(def)
}

/// A definition like `base` (a node kind whose ports the document declares: `subgraph`,
/// `custom_wgsl`) with these inputs (name, type, required: otherwise optional) and outputs
/// (name, type; `None`: computed). Interned: each distinct list is leaked once, so a long editor
/// session that compiles the same node a thousand times holds one definition of it.
pub fn with_ports(
    base: &'static NodeDef,
    inputs: &[(String, Type, bool)],
    outputs: &[(String, Option<Type>)],
) -> &'static NodeDef {
    type Key = (
        &'static str,
        Vec<(String, Type, bool)>,
        Vec<(String, Option<Type>)>,
    );
    static DEFS: OnceLock<std::sync::Mutex<HashMap<Key, &'static NodeDef>>> = OnceLock::new();
    let key = (base.op, inputs.to_vec(), outputs.to_vec());
    let mut defs = DEFS
        .get_or_init(Default::default)
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    if let Some(def) = defs.get(&key) {
        return def;
    }
    let leak = |s: &str| -> &'static str { Box::leak(s.to_owned().into_boxed_str()) };
    let ins: Vec<InputDef> = inputs
        .iter()
        .map(|(name, ty, required)| InputDef {
            name: leak(name),
            ty: PortType::Concrete(*ty),
            default: if *required {
                PortDefault::Required
            } else {
                PortDefault::Optional
            },
            // A colour swatch only where the catalog says so; declared ports are plain values.
            colour: false,
        })
        .collect();
    let outs: Vec<OutputDef> = outputs
        .iter()
        .map(|(name, ty)| OutputDef {
            name: leak(name),
            ty: ty.map_or(OutputType::Computed, OutputType::Concrete),
        })
        .collect();
    let def: &'static NodeDef = Box::leak(Box::new(NodeDef {
        inputs: Box::leak(ins.into_boxed_slice()),
        outputs: Box::leak(outs.into_boxed_slice()),
        ..*base
    }));
    defs.insert(key, def);
    def
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The spec's minimum catalog (section 5), which the registry must cover.
    const SPEC_OPS: &[&str] = &[
        "uv",
        "position",
        "normal",
        "tangent",
        "view_dir",
        "world_refl",
        "vertex_color",
        "time",
        "light_dir",
        "light_color",
        "camera_pos",
        "constant",
        "property",
        "add",
        "subtract",
        "multiply",
        "divide",
        "negate",
        "one_minus",
        "abs",
        "min",
        "max",
        "clamp",
        "saturate",
        "lerp",
        "step",
        "smoothstep",
        "floor",
        "fract",
        "sqrt",
        "rsqrt",
        "sin",
        "cos",
        "exp2",
        "log2",
        "pow",
        "dot",
        "cross",
        "length",
        "distance",
        "normalize",
        "reflect",
        "fresnel",
        "cast",
        "mul",
        "swizzle",
        "split",
        "combine",
        "append",
        "texture_sample",
        "texture_sample_lod",
        "cube_sample",
        "normal_unpack",
        "tiling_offset",
        "ambient",
        "lambert",
        "phong",
        "blinn_phong",
        "surface_output",
        "vertex_output",
    ];

    /// The method choices a sweep reads: every node named in docs/methods.md has them (other
    /// choices, such as `auto`, may join), each default is its first choice (the pre-methods
    /// behaviour), and nothing else is a method setting.
    #[test]
    fn method_settings_are_listed_with_their_default_first() {
        let has = |op: &str, setting: &str, want: &[&str]| {
            let list = method_settings(lookup(op).expect(op));
            let Some((_, choices)) = list.iter().find(|(s, _)| *s == setting) else {
                panic!("`{op}` has no method setting `{setting}`");
            };
            for w in want {
                assert!(choices.contains(w), "`{op}` `{setting}` lacks `{w}`");
            }
        };
        for op in ["pow", "blinn_phong", "surface_output"] {
            has(op, "method", &["exact", "schlick", "exp2"]);
        }
        has("phong", "method", &["exact", "schlick", "exp2", "blinn"]);
        for op in ["phong", "blinn_phong", "surface_output"] {
            has(op, "normalize", &["exact", "rsqrt"]);
        }
        has("normalize", "method", &["exact", "rsqrt"]);
        has("fresnel", "method", &["schlick", "exact"]);
        has("normal_unpack", "method", &["exact", "unnormalized"]);
        assert!(method_settings(lookup("lambert").expect("lambert")).is_empty());
        for def in all() {
            for s in def
                .settings
                .iter()
                .filter(|s| METHOD_SETTINGS.contains(&s.name))
            {
                let SettingKind::Choice(words) = s.kind else {
                    panic!("`{}`'s `{}` is not a choice", def.op, s.name);
                };
                assert_eq!(s.default, words.first().copied(), "`{}`", def.op);
            }
        }
    }

    /// The roles the editor finds by: one node kind per output, one that reads a property.
    #[test]
    fn roles_are_found_in_the_catalog() {
        assert_eq!(
            output_node(OutputKind::Surface).map(|d| d.op),
            Some("surface_output")
        );
        assert_eq!(
            output_node(OutputKind::Vertex).map(|d| d.op),
            Some("vertex_output")
        );
        for kind in [OutputKind::Surface, OutputKind::Vertex] {
            assert_eq!(all().iter().filter(|d| d.output == kind).count(), 1);
        }
        let (def, setting) = property_reader().expect("a property reader");
        assert_eq!((def.op, setting.name), ("property", "name"));
        let readers = all()
            .iter()
            .flat_map(|d| d.settings)
            .filter(|s| matches!(s.kind, SettingKind::PropertyName))
            .count();
        assert_eq!(readers, 1, "one setting names a property");
    }

    #[test]
    fn registry_is_complete() {
        for op in SPEC_OPS {
            assert!(lookup(op).is_some(), "the catalog lacks `{op}`");
        }
        let mut seen = std::collections::HashSet::new();
        for def in all() {
            assert!(seen.insert(def.op), "`{}` is defined twice", def.op);
            assert!(!def.doc.is_empty(), "`{}` has no documentation", def.op);
            assert!(crate::format::is_identifier(def.op));
            for p in def.inputs {
                assert!(crate::format::is_identifier(p.name));
            }
        }
    }
}
