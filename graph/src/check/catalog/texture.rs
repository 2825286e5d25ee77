//! Textures: sampling, normal maps, UV transforms.

use super::dsl::*;
use super::*;
use crate::ir::{Handle, Input, Op, UnaryOp};
use crate::types::Type;

/// The property index behind a texture input (texture ports only take texture properties).
fn texture_of(ctx: &NodeCtx) -> Result<u32, Failed> {
    match ctx.b.module.expr(ctx.input("texture")).op {
        Op::Property(i) => Ok(i),
        _ => Err(Failed),
    }
}

fn sample(ctx: &mut NodeCtx, coord: Handle, lod: Option<Handle>) -> Result<(), Failed> {
    let texture = texture_of(ctx)?;
    let h = ctx.b.add(
        Op::Sample {
            texture,
            coord,
            lod,
        },
        None,
    );
    ctx.set_output("rgba", h);
    Ok(())
}

const RGBA: &[OutputDef] = &[OutputDef {
    name: "rgba",
    ty: OutputType::Concrete(Type::FLOAT4),
}];
const UV0: PortDefault = PortDefault::Input(Input::Uv(0));

pub const DEFS: &[&NodeDef] = &[
    &NodeDef {
        op: "texture_sample",
        category: Category::Texture,
        doc: "Samples a 2D texture at `uv` (default UV set 0), float4. In the vertex stage it samples mip level 0.",
        inputs: &[
            input("texture", concrete(Type::Texture2d), PortDefault::Required),
            input("uv", concrete(Type::FLOAT2), UV0),
        ],
        outputs: RGBA,
        settings: &[],
        float_only: false,
        output: OutputKind::None,
        lower: |ctx| sample(ctx, ctx.input("uv"), None),
    },
    &NodeDef {
        op: "texture_sample_lod",
        category: Category::Texture,
        doc: "Samples a 2D texture at `uv` at mip level `lod` (default 0), float4; works in both stages.",
        inputs: &[
            input("texture", concrete(Type::Texture2d), PortDefault::Required),
            input("uv", concrete(Type::FLOAT2), UV0),
            input("lod", concrete(Type::FLOAT), PortDefault::Value(&[0.0])),
        ],
        outputs: RGBA,
        settings: &[],
        float_only: false,
        output: OutputKind::None,
        lower: |ctx| sample(ctx, ctx.input("uv"), Some(ctx.input("lod"))),
    },
    &NodeDef {
        op: "cube_sample",
        category: Category::Texture,
        doc: "Samples a cubemap in direction `dir` (world space, e.g. from world_refl), float4.",
        inputs: &[
            input(
                "texture",
                concrete(Type::TextureCube),
                PortDefault::Required,
            ),
            input("dir", concrete(Type::FLOAT3), PortDefault::Required),
        ],
        outputs: RGBA,
        settings: &[],
        float_only: false,
        output: OutputKind::None,
        lower: |ctx| sample(ctx, ctx.input("dir"), None),
    },
    &NodeDef {
        op: "normal_unpack",
        category: Category::Texture,
        doc: "A unit tangent-space normal from a normal-map texel. `encoding`: `rgb` (xyz = rgb * 2 - 1), \
              `ag` (Unity's DXT5nm: xy = ag * 2 - 1) or `rg` (BC5: xy = rg * 2 - 1); for ag and rg, \
              z = sqrt(saturate(1 - x^2 - y^2)). `scale` multiplies x and y before normalizing. \
              `method`: `exact` (normalised: unit length whatever the texel) or `unnormalized` (no \
              final normalize: off by the texel's quantisation, and longer than 1 where x^2 + y^2 > 1 \
              or `scale` != 1; free where the normal feeds `surface_output`, which normalises after \
              the tangent-to-world transform).",
        inputs: &[
            input("packed", concrete(Type::FLOAT4), PortDefault::Required),
            input("scale", concrete(Type::FLOAT), PortDefault::Value(&[1.0])),
        ],
        outputs: &[out(OutputType::Concrete(Type::FLOAT3))],
        settings: &[
            choice("encoding", &["rgb", "ag", "rg"], "rgb"),
            choice("method", super::methods::NORMAL_UNPACK, "exact"),
        ],
        float_only: false,
        output: OutputKind::None,
        lower: |ctx| {
            let packed = ctx.input("packed");
            let scale = ctx.input("scale");
            let encoding = ctx.setting_str("encoding").unwrap_or("rgb").to_owned();
            let renormalize = ctx.setting_str("method") != Some("unnormalized");
            let b = &mut *ctx.b;
            let two = b.lit(Type::FLOAT2, &[2.0]);
            let one = b.lit(Type::FLOAT2, &[1.0]);
            let (xy, z) = match encoding.as_str() {
                "ag" | "rg" => {
                    let idx: &[u8] = if encoding == "ag" { &[3, 1] } else { &[0, 1] };
                    let raw = b.swizzle(packed, idx);
                    let xy = b.binary(crate::ir::BinaryOp::Multiply, raw, two);
                    let xy = b.sub(xy, one);
                    let xy = b.mul(xy, scale);
                    let r2 = b.dot(xy, xy);
                    let one_s = b.lit(Type::FLOAT, &[1.0]);
                    let rest = b.sub(one_s, r2);
                    let rest = b.unary(UnaryOp::Saturate, rest);
                    (xy, b.unary(UnaryOp::Sqrt, rest))
                }
                _ => {
                    let rgb = b.swizzle(packed, &[0, 1, 2]);
                    let two3 = b.lit(Type::FLOAT3, &[2.0]);
                    let one3 = b.lit(Type::FLOAT3, &[1.0]);
                    let n = b.binary(crate::ir::BinaryOp::Multiply, rgb, two3);
                    let n = b.sub(n, one3);
                    let xy = b.swizzle(n, &[0, 1]);
                    let xy = b.mul(xy, scale);
                    (xy, b.component(n, 2))
                }
            };
            let n = b.compose(&[xy, z]);
            let n = if renormalize { b.normalize(n) } else { n };
            ctx.out(n)
        },
    },
    &NodeDef {
        op: "tiling_offset",
        category: Category::Texture,
        doc: "uv * tiling + offset (defaults: UV set 0, tiling (1, 1), offset (0, 0)).",
        inputs: &[
            input("uv", concrete(Type::FLOAT2), UV0),
            input(
                "tiling",
                concrete(Type::FLOAT2),
                PortDefault::Value(&[1.0, 1.0]),
            ),
            input(
                "offset",
                concrete(Type::FLOAT2),
                PortDefault::Value(&[0.0, 0.0]),
            ),
        ],
        outputs: &[out(OutputType::Concrete(Type::FLOAT2))],
        settings: &[],
        float_only: false,
        output: OutputKind::None,
        lower: |ctx| {
            let scaled = ctx.b.binary(
                crate::ir::BinaryOp::Multiply,
                ctx.input("uv"),
                ctx.input("tiling"),
            );
            let h = ctx.b.add2(scaled, ctx.input("offset"));
            ctx.out(h)
        },
    },
];
