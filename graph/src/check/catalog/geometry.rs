//! Geometry and scene inputs, constants and properties.

use super::dsl::*;
use super::*;
use crate::diag::codes;
use crate::format::SourceDecl;
use crate::ir::{Input, Space};
use crate::types::{Elem, Type};

const SPACE: SettingDef = choice("space", Space::NAMES, "world");

fn space(ctx: &NodeCtx) -> Space {
    ctx.setting_str("space")
        .and_then(Space::parse)
        .unwrap_or(Space::World)
}

fn input_node(ctx: &mut NodeCtx, input: Input) -> Result<(), Failed> {
    let h = ctx.b.input(input);
    ctx.out(h)
}

pub const DEFS: &[&NodeDef] = &[
    &NodeDef {
        op: "uv",
        category: Category::Input,
        doc: "Texture coordinates of UV set `set` (0 or 1), float2.",
        inputs: &[],
        outputs: &[out(OutputType::Concrete(Type::FLOAT2))],
        settings: &[SettingDef {
            name: "set",
            kind: SettingKind::Number { min: 0.0, max: 1.0 },
            required: false,
            default: Some("0"),
        }],
        float_only: false,
        output: OutputKind::None,
        lower: |ctx| {
            let set = ctx.setting_number("set").unwrap_or(0.0);
            if set.fract() != 0.0 {
                return Err(ctx.setting_error("set", "`set` is 0 or 1"));
            }
            input_node(ctx, Input::Uv(set as u8))
        },
    },
    &NodeDef {
        op: "position",
        category: Category::Input,
        doc: "Surface position in `space` (object, world, view, tangent), float3.",
        inputs: &[],
        outputs: &[out(OutputType::Concrete(Type::FLOAT3))],
        settings: &[SPACE],
        float_only: false,
        output: OutputKind::None,
        lower: |ctx| input_node(ctx, Input::Position(space(ctx))),
    },
    &NodeDef {
        op: "normal",
        category: Category::Input,
        doc: "Interpolated unit surface normal in `space`, float3.",
        inputs: &[],
        outputs: &[out(OutputType::Concrete(Type::FLOAT3))],
        settings: &[SPACE],
        float_only: false,
        output: OutputKind::None,
        lower: |ctx| input_node(ctx, Input::Normal(space(ctx))),
    },
    &NodeDef {
        op: "tangent",
        category: Category::Input,
        doc: "Interpolated unit surface tangent in `space`, float3 (its handedness is the mesh's tangent.w).",
        inputs: &[],
        outputs: &[out(OutputType::Concrete(Type::FLOAT3))],
        settings: &[SPACE],
        float_only: false,
        output: OutputKind::None,
        lower: |ctx| input_node(ctx, Input::Tangent(space(ctx))),
    },
    &NodeDef {
        op: "view_dir",
        category: Category::Input,
        doc: "Unit vector from the surface towards the camera in `space`, float3.",
        inputs: &[],
        outputs: &[out(OutputType::Concrete(Type::FLOAT3))],
        settings: &[SPACE],
        float_only: false,
        output: OutputKind::None,
        lower: |ctx| input_node(ctx, Input::ViewDir(space(ctx))),
    },
    &NodeDef {
        op: "world_refl",
        category: Category::Input,
        doc: "Unity's worldRefl: the view ray reflected about the per-pixel normal, in world space. \
              `normal` is a tangent-space normal (a normal map), default (0, 0, 1): the surface normal.",
        inputs: &[input(
            "normal",
            concrete(Type::FLOAT3),
            PortDefault::Value(&[0.0, 0.0, 1.0]),
        )],
        outputs: &[out(OutputType::Concrete(Type::FLOAT3))],
        settings: &[],
        float_only: false,
        output: OutputKind::None,
        lower: |ctx| {
            let n = if ctx.is_connected("normal") {
                super::lighting::tangent_to_world(ctx.b, None, ctx.input("normal"))
            } else {
                ctx.b.input(Input::Normal(Space::World))
            };
            let v = ctx.b.input(Input::ViewDir(Space::World));
            let minus_v = ctx.b.unary(crate::ir::UnaryOp::Negate, v);
            let r = ctx.b.binary(crate::ir::BinaryOp::Reflect, minus_v, n);
            ctx.out(r)
        },
    },
    &NodeDef {
        op: "vertex_color",
        category: Category::Input,
        doc: "The mesh's vertex colour, float4.",
        inputs: &[],
        outputs: &[out(OutputType::Concrete(Type::FLOAT4))],
        settings: &[],
        float_only: false,
        output: OutputKind::None,
        lower: |ctx| input_node(ctx, Input::VertexColor),
    },
    &NodeDef {
        op: "time",
        category: Category::Input,
        doc: "Scene time in seconds, float.",
        inputs: &[],
        outputs: &[out(OutputType::Concrete(Type::FLOAT))],
        settings: &[],
        float_only: false,
        output: OutputKind::None,
        lower: |ctx| input_node(ctx, Input::Time),
    },
    &NodeDef {
        op: "light_dir",
        category: Category::Input,
        doc: "Unit vector from the surface towards the light (L), world space, float3.",
        inputs: &[],
        outputs: &[out(OutputType::Concrete(Type::FLOAT3))],
        settings: &[],
        float_only: false,
        output: OutputKind::None,
        lower: |ctx| input_node(ctx, Input::LightDir),
    },
    &NodeDef {
        op: "light_color",
        category: Category::Input,
        doc: "The light's colour and intensity I_in, float3.",
        inputs: &[],
        outputs: &[out(OutputType::Concrete(Type::FLOAT3))],
        settings: &[],
        float_only: false,
        output: OutputKind::None,
        lower: |ctx| input_node(ctx, Input::LightColor),
    },
    &NodeDef {
        op: "camera_pos",
        category: Category::Input,
        doc: "World-space camera position, float3.",
        inputs: &[],
        outputs: &[out(OutputType::Concrete(Type::FLOAT3))],
        settings: &[],
        float_only: false,
        output: OutputKind::None,
        lower: |ctx| input_node(ctx, Input::CameraPos),
    },
    &NodeDef {
        op: "constant",
        category: Category::Constant,
        doc: "A constant `value` (number, 2-4 numbers, or a boolean), of `type` when given; \
              otherwise float for numbers, floatN for arrays and bool for booleans.",
        inputs: &[],
        outputs: OUT_COMPUTED,
        settings: &[
            SettingDef {
                name: "value",
                kind: SettingKind::Literal,
                required: true,
                default: None,
            },
            SettingDef {
                name: "type",
                kind: SettingKind::Type,
                required: false,
                default: None,
            },
        ],
        float_only: false,
        output: OutputKind::None,
        lower: |ctx| {
            let Some(value) = ctx.setting_literal("value").cloned() else {
                return Err(Failed);
            };
            let (values, natural) = match &value {
                SourceDecl::Number(x) => (vec![*x], Type::FLOAT),
                SourceDecl::Array(v) => (v.clone(), Type::vector(Elem::Float, v.len() as u8)),
                SourceDecl::Bool(b) => (vec![f64::from(u8::from(*b))], Type::BOOL),
                SourceDecl::Ref(_) => return Err(Failed),
            };
            let ty = ctx.setting_type("type").unwrap_or(natural);
            let fits = match ty {
                Type::Vector {
                    elem: Elem::Bool, ..
                } => {
                    natural.elem() == Some(Elem::Bool)
                        && (values.len() == 1 || values.len() == ty.components())
                }
                Type::Vector { elem, .. } if elem.is_numeric() => {
                    natural.elem() != Some(Elem::Bool)
                        && (values.len() == 1 || values.len() == ty.components())
                }
                Type::Matrix { .. } => values.len() == 1,
                _ => false,
            };
            if !fits {
                return Err(ctx.error(
                    codes::BAD_LITERAL,
                    "/value",
                    format!("a {} literal does not fit type {ty}", natural),
                ));
            }
            if ty.elem() == Some(Elem::Int) && values.iter().any(|x| !crate::types::is_i32(*x)) {
                return Err(ctx.error(
                    codes::BAD_LITERAL,
                    "/value",
                    "an int constant must be a whole number within the range of i32",
                ));
            }
            if ty.elem() == Some(Elem::Half) && values.iter().any(|x| x.abs() > 65504.0) {
                return Err(ctx.error(
                    codes::BAD_NUMBER,
                    "/value",
                    "the value does not fit a half (|x| <= 65504)",
                ));
            }
            let h = ctx.b.lit(ty, &values);
            ctx.out(h)
        },
    },
    &NodeDef {
        op: "property",
        category: Category::Constant,
        doc: "The material property `name` (the same as the source `@name`).",
        inputs: &[],
        outputs: OUT_COMPUTED,
        settings: &[SettingDef {
            name: "name",
            kind: SettingKind::PropertyName,
            required: true,
            default: None,
        }],
        float_only: false,
        output: OutputKind::None,
        lower: |ctx| {
            let name = ctx.setting_str("name").unwrap_or_default().to_owned();
            let Some(i) = ctx.properties.iter().position(|p| p.name == name) else {
                return Err(ctx.error(
                    codes::UNKNOWN_PROPERTY,
                    "/name",
                    format!("no property `{name}` is declared"),
                ));
            };
            let h = ctx.property(i);
            ctx.out(h)
        },
    },
];
