//! Organising the canvas: the reroute point.

use super::dsl::*;
use super::*;

pub const DEFS: &[&NodeDef] = &[&NodeDef {
    op: "reroute",
    category: Category::Utility,
    doc: "A point a wire passes through, to route it around other nodes: its output is its \
          input, of the input's type (no conversion). It costs nothing: it adds no IR, so the \
          generated code is the same as with the wire drawn straight. Takes any value (not a \
          texture: textures are read from properties).",
    inputs: &[input("in", PortType::Any, PortDefault::Required)],
    outputs: OUT_COMPUTED,
    settings: &[],
    float_only: false,
    output: OutputKind::None,
    lower: |ctx| {
        let x = ctx.input("in");
        ctx.out(x)
    },
}];
