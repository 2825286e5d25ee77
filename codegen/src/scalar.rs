//! Element types on the GPU: the scalar each graph element is computed in (the f16 rule) and
//! the WGSL spelling of a type, for every emitter and report.

use crate::Options;
use matgraph_graph::eval::Precision;
use matgraph_graph::{Elem, Type};

/// The scalar a value is computed in.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Scalar {
    F32,
    F16,
    I32,
    Bool,
}

/// The f16 rule: half and fixed are f16 where the target has `shader-f16` and the precision
/// keeps them (not all-float), f32 otherwise.
pub fn scalar(elem: Elem, use_f16: bool) -> Scalar {
    match elem {
        Elem::Float => Scalar::F32,
        Elem::Half | Elem::Fixed if use_f16 => Scalar::F16,
        Elem::Half | Elem::Fixed => Scalar::F32,
        Elem::Int => Scalar::I32,
        Elem::Bool => Scalar::Bool,
    }
}

/// Whether the options make half and fixed values f16.
pub fn uses_f16(options: &Options) -> bool {
    options.shader_f16 && options.precision != Precision::AllFloat
}

/// The WGSL spelling of a type (the layout report's and the Rust source's `wgsl` fields).
pub fn wgsl_type(t: Type, use_f16: bool) -> String {
    let s = |e: Elem| match scalar(e, use_f16) {
        Scalar::F32 => "f32",
        Scalar::F16 => "f16",
        Scalar::I32 => "i32",
        Scalar::Bool => "bool",
    };
    match t {
        Type::Vector { elem, width: 1 } => s(elem).to_owned(),
        Type::Vector { elem, width } => format!("vec{width}<{}>", s(elem)),
        Type::Matrix { elem, rows, cols } => format!("mat{rows}x{cols}<{}>", s(elem)),
        Type::Texture2d => "texture_2d<f32>".into(),
        Type::TextureCube => "texture_cube<f32>".into(),
    }
}
