//! Building and taking apart vectors.

use super::dsl::*;
use super::*;
use crate::diag::codes;
use crate::types::{Elem, Type};

const XYZW: [&str; 4] = ["x", "y", "z", "w"];

pub const DEFS: &[&NodeDef] = &[
    &NodeDef {
        op: "swizzle",
        category: Category::Vector,
        doc: "Reorders or picks components by `mask` (1-4 of xyzw or rgba; matrices: _m00.._m33 or _11.._44).",
        inputs: &[input("in", PortType::Any, PortDefault::Required)],
        outputs: OUT_COMPUTED,
        settings: &[SettingDef {
            name: "mask",
            kind: SettingKind::Text,
            required: true,
            default: None,
        }],
        float_only: false,
        output: OutputKind::None,
        lower: |ctx| {
            let x = ctx.input("in");
            let ty = ctx.b.ty(x);
            let mask = ctx.setting_str("mask").unwrap_or_default().to_owned();
            match crate::source::parse_swizzle(&mask, ty) {
                Ok(idx) => {
                    let h = ctx.b.swizzle(x, &idx);
                    ctx.out(h)
                }
                Err(e) => Err(ctx.error(codes::BAD_SWIZZLE, "/mask", e)),
            }
        },
    },
    &NodeDef {
        op: "split",
        category: Category::Vector,
        doc: "The components of a vector as scalars x, y, z, w (as many as it has).",
        inputs: &[input("in", PortType::Any, PortDefault::Required)],
        outputs: &[
            OutputDef {
                name: "x",
                ty: OutputType::Computed,
            },
            OutputDef {
                name: "y",
                ty: OutputType::Computed,
            },
            OutputDef {
                name: "z",
                ty: OutputType::Computed,
            },
            OutputDef {
                name: "w",
                ty: OutputType::Computed,
            },
        ],
        settings: &[],
        float_only: false,
        output: OutputKind::None,
        lower: |ctx| {
            let x = ctx.input("in");
            let ty = ctx.b.ty(x);
            let Some(width) = ty.width() else {
                return Err(ctx.error(
                    codes::TYPE_MISMATCH,
                    "/in/in",
                    format!("split takes a scalar or vector, found {ty}"),
                ));
            };
            for (i, name) in XYZW.iter().enumerate().take(width as usize) {
                let c = ctx.b.component(x, i as u8);
                ctx.set_output(name, c);
            }
            Ok(())
        },
    },
    &NodeDef {
        op: "combine",
        category: Category::Vector,
        doc: "A float2, float3 or float4 from scalars x, y, z, w; its width is set by the highest input \
              connected, and open inputs below it are 0.",
        inputs: &[
            input("x", concrete(Type::FLOAT), PortDefault::Optional),
            input("y", concrete(Type::FLOAT), PortDefault::Optional),
            input("z", concrete(Type::FLOAT), PortDefault::Optional),
            input("w", concrete(Type::FLOAT), PortDefault::Optional),
        ],
        outputs: OUT_COMPUTED,
        settings: &[],
        float_only: false,
        output: OutputKind::None,
        lower: |ctx| {
            let parts: Vec<_> = XYZW.iter().map(|n| ctx.input_opt(n)).collect();
            let width = parts
                .iter()
                .rposition(Option::is_some)
                .map_or(0, |i| i + 1)
                .max(2);
            let zero = ctx.b.lit(Type::FLOAT, &[0.0]);
            let comps: Vec<_> = parts[..width].iter().map(|p| p.unwrap_or(zero)).collect();
            let h = ctx.b.compose(&comps);
            ctx.out(h)
        },
    },
    &NodeDef {
        op: "append",
        category: Category::Vector,
        doc: "The components of a followed by those of b (at most 4 in all), in the wider precision.",
        inputs: &[
            input("a", PortType::Any, PortDefault::Required),
            input("b", PortType::Any, PortDefault::Required),
        ],
        outputs: OUT_COMPUTED,
        settings: &[],
        float_only: false,
        output: OutputKind::None,
        lower: |ctx| {
            let (a, b) = (ctx.input("a"), ctx.input("b"));
            let (ta, tb) = (ctx.b.ty(a), ctx.b.ty(b));
            if !ta.is_numeric_vector()
                || !tb.is_numeric_vector()
                || ta.components() + tb.components() > 4
            {
                return Err(ctx.error(codes::TYPE_MISMATCH, "/in", format!("append needs two vectors of at most 4 components in all, found {ta} and {tb}")));
            }
            let elem = ta
                .elem()
                .unwrap_or(Elem::Float)
                .widest(tb.elem().unwrap_or(Elem::Float));
            let a = ctx.b.convert(a, elem);
            let b = ctx.b.convert(b, elem);
            let h = ctx.b.compose(&[a, b]);
            ctx.out(h)
        },
    },
];
