//! The material uniform struct laid out by WGSL's uniform address space rules (spec section
//! 4); the report of it is `report.rs`.

use crate::names;
use crate::scalar::wgsl_type;
use matgraph_graph::{Elem, Material, PropertyType, Type};

/// One member of the material uniform struct.
#[derive(Clone, Debug, PartialEq)]
pub struct Member {
    /// Index into `Material::properties`.
    pub property: usize,
    pub name: String,
    /// The type stored: f32 or i32 elements (half and fixed are stored as f32).
    pub ty: Type,
    pub offset: u32,
    pub size: u32,
    pub align: u32,
}

/// A texture and its sampler.
#[derive(Clone, Debug, PartialEq)]
pub struct TextureBinding {
    pub property: usize,
    pub texture: String,
    pub sampler: String,
    pub texture_binding: u32,
    pub sampler_binding: u32,
    pub cube: bool,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Layout {
    pub members: Vec<Member>,
    /// Struct size, a multiple of 16.
    pub size: u32,
    pub textures: Vec<TextureBinding>,
}

/// The type a property is stored as in the uniform buffer.
pub fn stored_type(p: &matgraph_graph::PropertyDecl) -> Type {
    let t = p.value_type();
    match t.elem() {
        Some(Elem::Half | Elem::Fixed) => t.with_elem(Elem::Float),
        Some(Elem::Float | Elem::Int | Elem::Bool) | None => t,
    }
}

/// Size and alignment by WGSL's uniform rules.
fn size_align(t: Type) -> (u32, u32) {
    match t {
        Type::Vector { width: 1, .. } => (4, 4),
        Type::Vector { width: 2, .. } => (8, 8),
        Type::Vector { width: 3, .. } => (12, 16),
        Type::Vector { .. } => (16, 16),
        // float4x4 is the only matrix property type: four vec4 columns.
        Type::Matrix { .. } => (64, 16),
        Type::Texture2d | Type::TextureCube => (0, 1),
    }
}

impl Member {
    /// The stored type's WGSL spelling (the report's `wgsl`).
    pub fn wgsl(&self) -> String {
        wgsl_type(self.ty, false)
    }
}

/// Lays out the properties that `used` marks, in declaration order; textures get bindings
/// 1, 2, ... (texture then sampler), binding 0 being the uniform struct.
pub fn compute(m: &Material, used: &[bool]) -> Layout {
    let mut layout = Layout::default();
    let mut offset = 0u32;
    let mut binding = 1u32;
    for (i, p) in m.properties().iter().enumerate() {
        if !used[i] {
            continue;
        }
        match p.ty {
            PropertyType::Texture2d | PropertyType::TextureCube => {
                layout.textures.push(TextureBinding {
                    property: i,
                    texture: names::texture(p),
                    sampler: names::sampler(p),
                    texture_binding: binding,
                    sampler_binding: binding + 1,
                    cube: p.ty == PropertyType::TextureCube,
                });
                binding += 2;
            }
            _ => {
                let ty = stored_type(p);
                let (size, align) = size_align(ty);
                offset = offset.div_ceil(align) * align;
                layout.members.push(Member {
                    property: i,
                    name: names::member(p),
                    ty,
                    offset,
                    size,
                    align,
                });
                offset += size;
            }
        }
    }
    layout.size = offset.div_ceil(16) * 16;
    layout
}

/// The property type as the document spells it (`range`, `color`, `float3`, ...).
pub(crate) fn type_name(p: &matgraph_graph::PropertyDecl) -> String {
    match &p.ty {
        PropertyType::Value(t) => t.to_string(),
        PropertyType::Range { .. } => "range".into(),
        PropertyType::Color { .. } => "color".into(),
        PropertyType::Texture2d => "texture2d".into(),
        PropertyType::TextureCube => "texturecube".into(),
    }
}

impl Layout {
    /// The uniform buffer bytes for the given property values (`values[i]` for property `i`,
    /// components row-major as in the document; `None` takes the property's default).
    ///
    /// Matrices are written row-major, which WGSL reads as columns: generated code accounts for
    /// that (see `wgsl.rs`, `mul`), so engines upload the document's numbers as they are.
    pub fn pack(&self, m: &Material, values: &[Option<Vec<f64>>]) -> Vec<u8> {
        let mut bytes = vec![0u8; self.size.max(16) as usize];
        for mem in &self.members {
            let p = &m.properties()[mem.property];
            let v = values
                .get(mem.property)
                .cloned()
                .flatten()
                .unwrap_or_else(|| p.default.clone());
            let int = p.value_type().elem() == Some(Elem::Int);
            for (k, x) in v.iter().enumerate().take((mem.size / 4) as usize) {
                let word = if int {
                    (*x as i32).to_le_bytes()
                } else {
                    (*x as f32).to_le_bytes()
                };
                let at = mem.offset as usize + 4 * k;
                bytes[at..at + 4].copy_from_slice(&word);
            }
        }
        bytes
    }
}
