//! The interface plan: what a material's module declares (vertex attributes, varyings, the
//! material uniform and texture bindings, the vertex-evaluated terms) and which expressions each
//! stage computes, worked out once from the IR as typed data before anything is emitted.
//!
//! The emitters read this plan and the IR and nothing else: they never look a declaration up by
//! name or decide one themselves, so the module that is validated and every text written from
//! it declare the same interface by construction.

use crate::Options;
use crate::layout::{self, Layout};
use crate::scalar::{Scalar, scalar, uses_f16};
use matgraph_graph::ir::{Handle, Op, Raw, VERTEX_ATTRIBUTES};
use matgraph_graph::{Blend, Elem, Material, Type};
use std::collections::BTreeSet;

/// A mesh attribute: an entry of `ir::VERTEX_ATTRIBUTES`, its location the index there.
#[derive(Copy, Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Attribute {
    pub location: u32,
}

/// The location of the attribute `name`; evaluated in constants, so a name missing from
/// `ir::VERTEX_ATTRIBUTES` fails the build.
const fn attribute(name: &str) -> Attribute {
    let mut i = 0;
    while i < VERTEX_ATTRIBUTES.len() {
        if str_eq(VERTEX_ATTRIBUTES[i].name, name) {
            return Attribute { location: i as u32 };
        }
        i += 1;
    }
    panic!("no such vertex attribute")
}

const fn str_eq(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

impl Attribute {
    pub const POSITION: Attribute = attribute("position");
    pub const NORMAL: Attribute = attribute("normal");
    pub const TANGENT: Attribute = attribute("tangent");
    pub const UV0: Attribute = attribute("uv0");
    pub const UV1: Attribute = attribute("uv1");
    pub const COLOR: Attribute = attribute("color");

    pub fn name(self) -> &'static str {
        VERTEX_ATTRIBUTES[self.location as usize].name
    }

    /// Attributes are f32 vectors.
    pub fn ty(self) -> Type {
        Type::vector(
            Elem::Float,
            VERTEX_ATTRIBUTES[self.location as usize].width as u8,
        )
    }

    /// The attribute the vertex stage computes a raw value from; `None` for the scene's
    /// uniforms, which every stage reads directly.
    pub fn of(r: Raw) -> Option<Attribute> {
        match r {
            Raw::WorldPos | Raw::ObjPos => Some(Attribute::POSITION),
            Raw::WorldNormal | Raw::ObjNormal => Some(Attribute::NORMAL),
            Raw::WorldTangent | Raw::ObjTangent => Some(Attribute::TANGENT),
            Raw::Uv0 => Some(Attribute::UV0),
            Raw::Uv1 => Some(Attribute::UV1),
            Raw::Color => Some(Attribute::COLOR),
            Raw::Time
            | Raw::LightPos
            | Raw::LightColor
            | Raw::Ambient
            | Raw::CameraPos
            | Raw::View
            | Raw::NormalMatrix => None,
        }
    }
}

/// What a varying carries from `vs_main` to `fs_main`.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Carries {
    /// A raw mesh value (one of `Raw::VARYINGS`), as `vs_main`'s pass-through computes it.
    Raw(Raw),
    /// A vertex-evaluated term: the `Op::Interpolated` expression.
    Term(Handle),
}

/// One varying (`@location(location)` of the `Varyings` struct).
#[derive(Clone, Debug, PartialEq)]
pub struct Varying {
    pub location: u32,
    pub name: String,
    /// An f32 scalar or vector: varyings are f32 whatever the precision.
    pub ty: Type,
    pub carries: Carries,
}

/// One vertex-evaluated term: computed in `vs_main`, interpolated, read by `fs_main`.
#[derive(Clone, Debug, PartialEq)]
pub struct VertexTerm {
    pub location: u32,
    /// `vt_{node}_{term}`.
    pub varying: String,
    /// The node that asked for it.
    pub node: String,
    /// Which of the node's terms: `out` (a lighting node's output), `diffuse` or `specular`
    /// (`surface_output`'s lighting factors).
    pub term: &'static str,
    /// The varying's type (f32).
    pub ty: Type,
    /// The `Op::Interpolated` expression.
    pub expr: Handle,
}

/// What the generated module binds and reads, for the layout report and renderers.
#[derive(Clone, Debug, PartialEq)]
pub struct Interface {
    /// The vertex attributes declared, by location.
    pub attributes: Vec<Attribute>,
    /// The varyings, by location: the raw mesh values the fragment stage reads (in
    /// `Raw::VARYINGS` order), then the vertex-evaluated terms.
    pub varyings: Vec<Varying>,
    /// Texture properties sampled in the vertex stage too.
    pub vertex_textures: Vec<usize>,
    pub blend: Blend,
    pub alpha_clip: Option<f64>,
    pub uses_f16: bool,
    /// The terms evaluated per vertex (`"evaluate": "vertex"`), each a varying written in
    /// `vs_main` (also listed in `varyings`, after the mesh data).
    pub vertex_terms: Vec<VertexTerm>,
}

/// Which IR expressions each stage computes.
#[derive(Clone, Debug)]
pub struct Stages {
    /// What the surface roots reach per fragment (stopping at vertex-evaluated terms).
    pub fragment: Vec<bool>,
    /// What `vertex_output`'s roots reach.
    pub vertex: Vec<bool>,
    /// What the vertex-evaluated terms' values reach, computed in `vs_main` from the displaced
    /// position and normal.
    pub terms: Vec<bool>,
}

/// The plan of one material's module (for one set of options).
#[derive(Clone, Debug)]
pub struct Plan {
    pub interface: Interface,
    pub layout: Layout,
    pub stages: Stages,
    /// Half and fixed values are f16 (see [`scalar`]).
    pub use_f16: bool,
    /// The custom functions, each compiled once (`generate` fills this; the module imports
    /// them from here, compiling one only when it is missing).
    pub customs: Vec<(
        std::sync::Arc<matgraph_graph::ir::custom::CustomFn>,
        crate::custom::Compiled,
    )>,
}

/// The attribute that `vs_main`'s pass-through (spec section 6) reads for the raw value `r`:
/// positions come from the displaced position (no attribute), normals from `normal_source`
/// (the mesh's normal, or none where `vertex_output` replaces it), the rest from their own
/// attributes. The vertex-evaluated terms read the mesh the same way.
fn pass_through_attribute(r: Raw, normal_source: Option<Attribute>) -> Option<Attribute> {
    match r {
        Raw::WorldPos | Raw::ObjPos => None,
        Raw::WorldNormal | Raw::ObjNormal => normal_source,
        Raw::WorldTangent
        | Raw::ObjTangent
        | Raw::Uv0
        | Raw::Uv1
        | Raw::Color
        | Raw::Time
        | Raw::LightPos
        | Raw::LightColor
        | Raw::Ambient
        | Raw::CameraPos
        | Raw::View
        | Raw::NormalMatrix => Attribute::of(r),
    }
}

/// Plans the module of `m`: the stages' live expressions, then what they read.
pub fn plan(m: &Material, options: &Options) -> Plan {
    let ir = m.module();
    let roots = m.roots();
    let surface = roots.surface;
    let fragment = ir.reachable_per_fragment(surface.iter().flat_map(|s| [s.color, s.alpha]));
    let vertex = ir.reachable(
        roots
            .vertex_position
            .iter()
            .chain(&roots.vertex_normal)
            .copied(),
    );
    let term_exprs = ir.vertex_terms(&fragment);
    let terms = ir.reachable(term_exprs.iter().filter_map(|h| match ir.expr(*h).op {
        Op::Interpolated { value, .. } => Some(value),
        _ => None,
    }));
    let use_f16 = uses_f16(options);

    let live = |i: usize| fragment[i] || vertex[i] || terms[i];
    let mut used = vec![false; m.properties().len()];
    let mut vertex_textures = BTreeSet::new();
    let mut varying_raws = BTreeSet::new();
    let mut attributes = BTreeSet::from([Attribute::POSITION]);
    let mut f16 = false;
    // The displaced normal that vertex-evaluated terms read: vertex_output's, or the mesh's.
    let normal_source = match roots.vertex_normal {
        Some(_) => None,
        None => Some(Attribute::NORMAL),
    };
    for (i, e) in ir.exprs.iter().enumerate() {
        if !live(i) {
            continue;
        }
        f16 |=
            e.ty.elem()
                .is_some_and(|elem| scalar(elem, use_f16) == Scalar::F16);
        match e.op {
            Op::Property(p) => used[p as usize] = true,
            Op::Sample { texture, .. } => {
                used[texture as usize] = true;
                if vertex[i] || terms[i] {
                    vertex_textures.insert(texture as usize);
                }
            }
            Op::Input(r) => {
                if fragment[i] && Attribute::of(r).is_some() {
                    varying_raws.insert(r);
                }
                if vertex[i] {
                    attributes.extend(Attribute::of(r));
                }
                if terms[i] {
                    attributes.extend(pass_through_attribute(r, normal_source));
                }
            }
            _ => {}
        }
    }
    for r in &varying_raws {
        attributes.extend(pass_through_attribute(*r, normal_source));
    }

    let mut varyings: Vec<Varying> = varying_raws
        .iter()
        .enumerate()
        .map(|(loc, r)| Varying {
            location: loc as u32,
            name: r.name().to_owned(),
            ty: r.ty().with_elem(Elem::Float),
            carries: Carries::Raw(*r),
        })
        .collect();
    let mut vertex_terms: Vec<VertexTerm> = Vec::new();
    for h in term_exprs {
        let e = ir.expr(h);
        let Op::Interpolated { term, .. } = e.op else {
            continue;
        };
        let node = ir.node_id(e.origin);
        let mut varying = crate::names::vertex_term(node, term);
        while vertex_terms.iter().any(|t| t.varying == varying) {
            varying.push('_');
        }
        let location = varyings.len() as u32;
        let ty = e.ty.with_elem(Elem::Float);
        varyings.push(Varying {
            location,
            name: varying.clone(),
            ty,
            carries: Carries::Term(h),
        });
        vertex_terms.push(VertexTerm {
            location,
            varying,
            node: node.to_owned(),
            term,
            ty,
            expr: h,
        });
    }

    Plan {
        interface: Interface {
            attributes: attributes.into_iter().collect(),
            varyings,
            vertex_textures: vertex_textures.into_iter().collect(),
            blend: surface.map(|s| s.blend).unwrap_or_default(),
            alpha_clip: surface.and_then(|s| s.alpha_clip),
            uses_f16: f16,
            vertex_terms,
        },
        layout: layout::compute(m, &used),
        stages: Stages {
            fragment,
            vertex,
            terms,
        },
        use_f16,
        customs: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_varyings_are_the_raw_values_with_an_attribute() {
        for r in Raw::VARYINGS {
            assert!(Attribute::of(r).is_some(), "{r:?}");
        }
        let attributes: BTreeSet<Attribute> = Raw::VARYINGS
            .iter()
            .filter_map(|r| Attribute::of(*r))
            .collect();
        assert_eq!(attributes.len(), VERTEX_ATTRIBUTES.len());
    }
}
