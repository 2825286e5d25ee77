//! The material's outputs: Unity's SurfaceOutput with its lighting models, and the vertex output.

use super::dsl::*;
use super::lighting::{blinn_term, clamped_dot, phong_term, tangent_to_world};
use super::*;
use crate::ir::{Input, Space};
use crate::types::{Elem, Type};
use crate::{Blend, Lighting, SurfaceRoots};

const HALF: Type = Type::scalar(Elem::Half);
const FIXED: Type = Type::scalar(Elem::Fixed);

pub const DEFS: &[&NodeDef] = &[
    &NodeDef {
        op: "surface_output",
        category: Category::Output,
        doc: "Unity's SurfaceOutput. `lighting`: unlit (albedo + emission), lambert, phong or blinn_phong \
              (c = albedo * I_in * max(0, N.L) + I_in * specular_color * spec + I_a * albedo + emission, \
              spec = max(0, N.H or R.V)^(specular * 128) * gloss). `normal` is tangent space. \
              `method`: how the specular power is computed (`exact`, `schlick`, `exp2`, as `pow`); \
              `normalize`: how the mapped normal and H are normalised (`exact` or `rsqrt`). \
              `blend`: opaque, alpha or additive; `alpha_clip` discards pixels whose alpha is below it.",
        inputs: &[
            input(
                "albedo",
                concrete(Type::FLOAT3),
                PortDefault::Value(&[0.5, 0.5, 0.5]),
            )
            .as_colour(),
            input(
                "normal",
                concrete(Type::FLOAT3),
                PortDefault::Value(&[0.0, 0.0, 1.0]),
            ),
            input(
                "emission",
                concrete(Type::FLOAT3),
                PortDefault::Value(&[0.0, 0.0, 0.0]),
            )
            .as_colour(),
            input("specular", concrete(HALF), PortDefault::Value(&[0.078125])),
            input("gloss", concrete(FIXED), PortDefault::Value(&[1.0])),
            input(
                "specular_color",
                concrete(Type::FLOAT3),
                PortDefault::Value(&[0.5, 0.5, 0.5]),
            )
            .as_colour(),
            input("alpha", concrete(FIXED), PortDefault::Value(&[1.0])),
        ],
        outputs: &[],
        settings: &[
            choice("lighting", &Lighting::NAMES, Lighting::BlinnPhong.name()),
            choice("blend", &Blend::NAMES, Blend::Opaque.name()),
            SettingDef {
                name: "alpha_clip",
                kind: SettingKind::Number { min: 0.0, max: 1.0 },
                required: false,
                default: None,
            },
            choice("method", METHODS, "exact"),
            choice("normalize", super::methods::NORMALIZE, "exact"),
            EVALUATE,
            TOLERANCE,
        ],
        float_only: false,
        output: OutputKind::Surface,
        lower: |ctx| {
            // The settings were checked against these words, and an absent one reads as its
            // default, so both parse; the defaults stand in only to need no panic.
            let lighting = ctx
                .setting_str("lighting")
                .and_then(Lighting::parse)
                .unwrap_or(Lighting::BlinnPhong);
            let blend = ctx
                .setting_str("blend")
                .and_then(Blend::parse)
                .unwrap_or(Blend::Opaque);
            let method = super::methods::MethodChoice::of(ctx);
            let normalize = ctx.setting_str("normalize").map(str::to_owned);
            let alpha_clip = ctx.setting_number("alpha_clip");
            let normal_mapped = ctx.is_connected("normal");
            // Per vertex: the diffuse and specular factors (Gouraud); albedo, gloss, colours,
            // emission and alpha stay per pixel, so they may be textured.
            let per_vertex = super::lighting::per_vertex(ctx);
            let [
                albedo,
                normal_ts,
                emission,
                specular,
                gloss,
                spec_color,
                alpha,
            ] = [
                "albedo",
                "normal",
                "emission",
                "specular",
                "gloss",
                "specular_color",
                "alpha",
            ]
            .map(|p| ctx.input(p));
            let b = &mut *ctx.b;
            let color = if lighting == Lighting::Unlit {
                b.add2(albedo, emission)
            } else {
                let n = if normal_mapped {
                    tangent_to_world(b, normalize.as_deref(), normal_ts)
                } else {
                    b.input(Input::Normal(Space::World))
                };
                let l = b.input(Input::LightDir);
                let i_in = b.input(Input::LightColor);
                let i_a = b.input(Input::Ambient);
                let mut diff = clamped_dot(b, n, l);
                if per_vertex {
                    diff = b.interpolated(diff, "diffuse");
                }
                // albedo * I_in * diff + I_a * albedo, factored: albedo * (I_in * diff + I_a).
                let incoming = b.mul(i_in, diff);
                let incoming = b.add2(incoming, i_a);
                let mut c = b.mul(albedo, incoming);
                // The specular lobe's base: R.V (Phong) or N.H (Blinn-Phong); none for Lambert.
                let lobe = match lighting {
                    Lighting::Unlit | Lighting::Lambert => None,
                    Lighting::Phong => {
                        let v = b.input(Input::ViewDir(Space::World));
                        Some(phong_term(b, n, l, v))
                    }
                    Lighting::BlinnPhong => {
                        let v = b.input(Input::ViewDir(Space::World));
                        Some(blinn_term(b, normalize.as_deref(), n, l, v))
                    }
                };
                if let Some(x) = lobe {
                    let specular = b.convert(specular, Elem::Float);
                    let k128 = b.lit(Type::FLOAT, &[128.0]);
                    let exponent = b.mul(specular, k128);
                    let mut spec = super::methods::pow_chosen(b, &method, x, exponent);
                    if per_vertex {
                        spec = b.interpolated(spec, "specular");
                    }
                    let gloss = b.convert(gloss, Elem::Float);
                    let spec = b.mul(spec, gloss);
                    let highlight = b.mul(i_in, spec_color);
                    let highlight = b.mul(highlight, spec);
                    c = b.add2(c, highlight);
                }
                b.add2(c, emission)
            };
            let alpha = b.convert(alpha, Elem::Float);
            ctx.roots.surface = Some(SurfaceRoots {
                color,
                alpha,
                lighting,
                blend,
                alpha_clip,
            });
            Ok(())
        },
    },
    &NodeDef {
        op: "vertex_output",
        category: Category::Output,
        doc: "Vertex displacement: the object-space `position` (default: the vertex position) and \
              `normal` (default: the vertex normal) that the rest of the pipeline sees.",
        inputs: &[
            input(
                "position",
                concrete(Type::FLOAT3),
                PortDefault::Input(Input::Position(Space::Object)),
            ),
            input(
                "normal",
                concrete(Type::FLOAT3),
                PortDefault::Input(Input::Normal(Space::Object)),
            ),
        ],
        outputs: &[],
        settings: &[],
        float_only: false,
        output: OutputKind::Vertex,
        lower: |ctx| {
            if ctx.is_connected("position") {
                ctx.roots.vertex_position = Some(ctx.input("position"));
            }
            if ctx.is_connected("normal") {
                ctx.roots.vertex_normal = Some(ctx.input("normal"));
            }
            Ok(())
        },
    },
];
