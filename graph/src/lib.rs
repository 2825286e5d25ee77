//! The matgraph material model: the JSON format, the node catalog, Cg-style types, resolution
//! and type checking, optimisation, and the f64 evaluator over the IR (constant folding uses it;
//! the reference renderer, the preview scene and texel data are `matgraph-reference`).
//!
//! Pipeline: text -[`format::parse`]-> [`format::Document`] -[`check::check`]-> [`Material`]
//! (typed, folded, deduplicated IR) -> `matgraph-codegen` (WGSL). Each stage returns its value
//! together with its diagnostics, so callers can show every problem at once.
//!
//! Architecture invariant: this crate depends on neither naga nor wgpu nor egui, nor on
//! `matgraph-reference` (which depends on it).

// Folders follow the data: the document as written, its checking (with the node catalog), the
// IR (with its builder and evaluator). The modules keep their paths at the crate root.
// The catalog's folder is check/catalog/ (the checking reads it), its module `crate::catalog`.
#[path = "check/catalog/mod.rs"]
pub mod catalog;
pub mod check;
pub mod diag;
pub mod document;
pub mod edit;
pub mod ir;
pub mod types;

pub use catalog::auto;
pub use document::{files, format, ident, json, limits, source};
pub use ir::{eval, lower, precision};

pub use check::Material;
pub use diag::{Code, Diagnostic, Diagnostics, Severity};
pub use format::{Document, PropertyDecl, PropertyType};
pub use ir::Handle;
pub use types::{Elem, Type};

/// surface_output's lighting model.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Lighting {
    Unlit,
    Lambert,
    Phong,
    BlinnPhong,
}

impl Lighting {
    /// Every model, in the order `surface_output`'s `lighting` setting lists them.
    pub const ALL: [Lighting; 4] = [
        Lighting::Unlit,
        Lighting::Lambert,
        Lighting::Phong,
        Lighting::BlinnPhong,
    ];
    /// The setting's words, in the order of [`Lighting::ALL`].
    pub const NAMES: [&'static str; 4] = [
        Lighting::Unlit.name(),
        Lighting::Lambert.name(),
        Lighting::Phong.name(),
        Lighting::BlinnPhong.name(),
    ];

    pub const fn name(self) -> &'static str {
        match self {
            Lighting::Unlit => "unlit",
            Lighting::Lambert => "lambert",
            Lighting::Phong => "phong",
            Lighting::BlinnPhong => "blinn_phong",
        }
    }

    pub fn parse(word: &str) -> Option<Lighting> {
        Lighting::ALL.into_iter().find(|l| l.name() == word)
    }
}

/// The kind of light a module is built for (spec section 6, `--light`): `Any` reads the kind
/// from `light_pos.w` at run time; `Directional` promises w = 0 and a unit `light_pos.xyz`
/// (normalised once, on the CPU), so the light direction costs nothing per pixel; `Point`
/// promises w = 1.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Default, Hash)]
pub enum LightKind {
    #[default]
    Any,
    Directional,
    Point,
}

impl LightKind {
    pub const NAMES: &'static [&'static str] = &["any", "directional", "point"];

    pub fn name(self) -> &'static str {
        match self {
            LightKind::Any => "any",
            LightKind::Directional => "directional",
            LightKind::Point => "point",
        }
    }

    pub fn parse(s: &str) -> Option<LightKind> {
        Some(match s {
            "any" => LightKind::Any,
            "directional" => LightKind::Directional,
            "point" => LightKind::Point,
            _ => return None,
        })
    }

    /// The kind of a scene's light as the shader reads it (`light_pos.w`: 0 directional, 1 point).
    pub fn of_light_w(w: f64) -> LightKind {
        if w == 0.0 {
            LightKind::Directional
        } else {
            LightKind::Point
        }
    }
}

/// What a material is compiled for beside its document: the scene's promises that let the
/// compiler leave out code (spec section 6).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Default, Hash)]
pub struct Settings {
    pub light: LightKind,
}

/// surface_output's blend mode (a pipeline setting; the layout report carries it to engines).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Default)]
pub enum Blend {
    #[default]
    Opaque,
    Alpha,
    Additive,
}

impl Blend {
    /// Every mode, in the order `surface_output`'s `blend` setting lists them.
    pub const ALL: [Blend; 3] = [Blend::Opaque, Blend::Alpha, Blend::Additive];
    /// The setting's words, in the order of [`Blend::ALL`].
    pub const NAMES: [&'static str; 3] = [
        Blend::Opaque.name(),
        Blend::Alpha.name(),
        Blend::Additive.name(),
    ];

    pub const fn name(self) -> &'static str {
        match self {
            Blend::Opaque => "opaque",
            Blend::Alpha => "alpha",
            Blend::Additive => "additive",
        }
    }

    pub fn parse(word: &str) -> Option<Blend> {
        Blend::ALL.into_iter().find(|b| b.name() == word)
    }
}

/// The fragment stage's results.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct SurfaceRoots {
    /// Lit colour, float3.
    pub color: Handle,
    /// float.
    pub alpha: Handle,
    pub lighting: Lighting,
    pub blend: Blend,
    /// Discard fragments whose alpha is below this.
    pub alpha_clip: Option<f64>,
}

impl SurfaceRoots {
    /// The alpha clip threshold as the fragment shader compares it: in f32.
    pub fn clip_threshold(&self) -> Option<f32> {
        self.alpha_clip.map(|clip| clip as f32)
    }

    /// Whether the alpha clip discards a fragment of this alpha (`alpha < clip`, in f32).
    pub fn clips(&self, alpha: f64) -> bool {
        self.clip_threshold()
            .is_some_and(|clip| (alpha as f32) < clip)
    }
}

/// What a material without a surface output draws: opaque mid grey (its `fs_main` returns
/// this, and the reference renders it).
pub const NO_SURFACE_COLOR: [f64; 4] = [0.5, 0.5, 0.5, 1.0];

/// What the output nodes computed: the roots of the IR.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Roots {
    pub surface: Option<SurfaceRoots>,
    /// Object-space displaced position (float3).
    pub vertex_position: Option<Handle>,
    /// Object-space replaced normal (float3).
    pub vertex_normal: Option<Handle>,
}

impl Roots {
    /// Every root: the fragment colour and alpha, then the vertex outputs.
    pub fn handles(&self) -> Vec<Handle> {
        let mut v = Vec::new();
        if let Some(s) = &self.surface {
            v.push(s.color);
            v.push(s.alpha);
        }
        v.extend(self.vertex_position);
        v.extend(self.vertex_normal);
        v
    }
}

/// A material file's bytes as text: UTF-8, with a leading byte-order mark dropped (some editors
/// write one; JSON has no place for it). Positions in diagnostics then count from the first
/// character after the mark, as an editor shows them.
pub fn decode_text(bytes: Vec<u8>) -> Result<String, std::string::FromUtf8Error> {
    String::from_utf8(bytes).map(strip_bom)
}

/// `text` without a leading byte-order mark.
pub fn strip_bom(text: String) -> String {
    match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_owned(),
        None => text,
    }
}

/// Where a value narrows implicitly (spec section 2).
#[derive(Clone, Debug, PartialEq)]
pub struct Narrowing {
    pub node: String,
    pub port: String,
    pub from: Type,
    pub to: Type,
}

/// What `"method": "auto"` decided for one node (the choice itself is made in
/// `catalog::auto`; the record sits here, beside [`Narrowing`], because the builder keeps it).
/// One candidate of an `auto` node, as the layout report and `build --explain` show it.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    pub method: &'static str,
    /// The method's operations weighed by the cost model.
    pub cost: f64,
    /// The largest absolute error against `exact` over the shading points and property ranges.
    pub error: f64,
}

/// The choice made for one `auto` node.
#[derive(Clone, Debug, PartialEq)]
pub struct AutoChoice {
    /// The node's index (`Module::nodes`).
    pub node: u32,
    pub tolerance: f64,
    pub picked: &'static str,
    /// The picked method's measured error.
    pub error: f64,
    pub candidates: Vec<Candidate>,
}

/// Parses and checks material text for any light. Diagnostics carry spans into `text`.
pub fn compile(text: &str) -> (Option<Material>, Diagnostics) {
    compile_with(text, &Settings::default())
}

/// [`compile`] for the scene that `settings` describe. Subgraph paths are relative to the
/// current directory: [`compile_at`] names the material's file.
pub fn compile_with(text: &str, settings: &Settings) -> (Option<Material>, Diagnostics) {
    compile_at(text, &check::Place::default(), settings)
}

/// [`compile_with`] for text read from `place` (`check::Place::file(path)`): its subgraph
/// paths are relative to that file's folder.
pub fn compile_at(
    text: &str,
    place: &check::Place,
    settings: &Settings,
) -> (Option<Material>, Diagnostics) {
    let (doc, mut diags) = format::parse(text);
    let material = match doc {
        Some(doc) if !diags.has_errors() => {
            let (m, mut d) = check::check_at(&doc, settings, place);
            d.locate(&doc.spans);
            diags.extend(d);
            m
        }
        Some(doc) => {
            // Structure errors: still check what can be checked, to report everything at once,
            // but produce no material.
            // Dead-node and unused-property warnings would be guesses when nodes were dropped.
            let (_, mut d) = check::check_at(&doc, settings, place);
            d.0.retain(|x| {
                x.code != diag::codes::DEAD_NODE && x.code != diag::codes::UNUSED_PROPERTY
            });
            d.locate(&doc.spans);
            diags.extend(d);
            None
        }
        None => None,
    };
    (material, diags)
}
