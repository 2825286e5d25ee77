//! Pin and wire colours by type family, and the type label shown beside a pin.
//!
//! One hue per element family (float / half / fixed / int / bool / texture) so that a precision
//! change is visible along a wire; the width is written out (`3`, `4x4`) rather than coded in
//! a second colour dimension.

use eframe::egui::Color32;
use matgraph_graph::{Elem, Type};

/// The colour of a value of type `ty`; grey for an unknown or generic type.
pub fn color(ty: Option<Type>) -> Color32 {
    let Some(ty) = ty else {
        return Color32::from_gray(150);
    };
    match ty {
        Type::Texture2d | Type::TextureCube => Color32::from_rgb(230, 120, 200),
        _ => match ty.elem() {
            Some(Elem::Float) => Color32::from_rgb(90, 170, 255),
            Some(Elem::Half) => Color32::from_rgb(120, 220, 150),
            Some(Elem::Fixed) => Color32::from_rgb(240, 200, 80),
            Some(Elem::Int) => Color32::from_rgb(170, 130, 255),
            Some(Elem::Bool) => Color32::from_rgb(240, 110, 90),
            None => Color32::from_gray(150),
        },
    }
}

/// The short label of a type beside a pin: its Cg name (`half3`, `float4x4`, `texture2d`), or
/// `T` for a generic port.
pub fn label(ty: Option<Type>) -> String {
    match ty {
        Some(t) => t.to_string(),
        None => "T".to_owned(),
    }
}
