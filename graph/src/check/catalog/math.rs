//! Math on generic scalars and vectors (`T`, like Shader Graph's Dynamic Vector).

use super::dsl::*;
use super::*;
use crate::diag::codes;
use crate::ir::{BinaryOp, TernaryOp, UnaryOp};
use crate::types::Type;

macro_rules! unary {
    ($op:literal, $doc:literal, $ir:expr, $float_only:expr) => {
        &NodeDef {
            op: $op,
            category: Category::Math,
            doc: $doc,
            inputs: &[t("in")],
            outputs: OUT_T,
            settings: &[],
            float_only: $float_only,
            output: OutputKind::None,
            lower: |ctx| {
                let h = ctx.b.unary($ir, ctx.input("in"));
                ctx.out(h)
            },
        }
    };
}

macro_rules! binary {
    ($op:literal, $doc:literal, $ir:expr, $a:literal, $b:literal, $outs:expr, $float_only:expr) => {
        &NodeDef {
            op: $op,
            category: Category::Math,
            doc: $doc,
            inputs: &[t($a), t($b)],
            outputs: $outs,
            settings: &[],
            float_only: $float_only,
            output: OutputKind::None,
            lower: |ctx| {
                let h = ctx.b.binary($ir, ctx.input($a), ctx.input($b));
                ctx.out(h)
            },
        }
    };
}

pub const DEFS: &[&NodeDef] = &[
    binary!(
        "add",
        "a + b, component-wise.",
        BinaryOp::Add,
        "a",
        "b",
        OUT_T,
        false
    ),
    binary!(
        "subtract",
        "a - b, component-wise.",
        BinaryOp::Subtract,
        "a",
        "b",
        OUT_T,
        false
    ),
    binary!(
        "multiply",
        "a * b, component-wise (use `mul` for matrix products).",
        BinaryOp::Multiply,
        "a",
        "b",
        OUT_T,
        false
    ),
    binary!(
        "divide",
        "a / b, component-wise.",
        BinaryOp::Divide,
        "a",
        "b",
        OUT_T,
        false
    ),
    binary!(
        "min",
        "The smaller of a and b, per component.",
        BinaryOp::Min,
        "a",
        "b",
        OUT_T,
        false
    ),
    binary!(
        "max",
        "The larger of a and b, per component.",
        BinaryOp::Max,
        "a",
        "b",
        OUT_T,
        false
    ),
    binary!(
        "dot",
        "Dot product a . b, a scalar.",
        BinaryOp::Dot,
        "a",
        "b",
        OUT_SCALAR,
        true
    ),
    binary!(
        "distance",
        "Distance between points a and b, a scalar.",
        BinaryOp::Distance,
        "a",
        "b",
        OUT_SCALAR,
        true
    ),
    unary!("negate", "-in.", UnaryOp::Negate, false),
    unary!("abs", "|in|, per component.", UnaryOp::Abs, false),
    unary!("floor", "Largest whole number <= in.", UnaryOp::Floor, true),
    unary!("fract", "in - floor(in).", UnaryOp::Fract, true),
    unary!(
        "sqrt",
        "Square root; guarded: negative inputs give 0.",
        UnaryOp::Sqrt,
        true
    ),
    unary!(
        "rsqrt",
        "1 / sqrt(in); guarded: inputs below the smallest normal number are raised to it.",
        UnaryOp::Rsqrt,
        true
    ),
    unary!("sin", "Sine (radians).", UnaryOp::Sin, true),
    unary!("cos", "Cosine (radians).", UnaryOp::Cos, true),
    unary!("exp2", "2^in.", UnaryOp::Exp2, true),
    unary!(
        "log2",
        "Base-2 logarithm; guarded: inputs below the smallest normal number are raised to it.",
        UnaryOp::Log2,
        true
    ),
    unary!("saturate", "clamp(in, 0, 1).", UnaryOp::Saturate, true),
    &NodeDef {
        op: "normalize",
        category: Category::Math,
        doc: "in / length(in); guarded: the zero vector stays zero. `method`: `exact` (a helper: \
              v * inverseSqrt(dot(v, v)), 0 where dot(v, v) is below the smallest normal number) \
              or `rsqrt` (v * inverseSqrt(max(dot(v, v), smallest normal)) inline: no select; a \
              vector shorter than the square root of the smallest normal comes out shorter than 1).",
        inputs: &[t("in")],
        outputs: OUT_T,
        settings: &[choice("method", super::methods::NORMALIZE, "exact")],
        float_only: true,
        output: OutputKind::None,
        lower: |ctx| {
            let method = ctx.setting_str("method").map(str::to_owned);
            let h = super::methods::normalize(ctx.b, method.as_deref(), ctx.input("in"));
            ctx.out(h)
        },
    },
    unary!(
        "ddx",
        "Screen-space derivative along x (fragment stage only).",
        UnaryOp::Dpdx,
        true
    ),
    unary!(
        "ddy",
        "Screen-space derivative along y (fragment stage only).",
        UnaryOp::Dpdy,
        true
    ),
    unary!(
        "fwidth",
        "|ddx| + |ddy| (fragment stage only).",
        UnaryOp::Fwidth,
        true
    ),
    &NodeDef {
        op: "length",
        category: Category::Math,
        doc: "Length of a vector, a scalar.",
        inputs: &[t("in")],
        outputs: OUT_SCALAR,
        settings: &[],
        float_only: true,
        output: OutputKind::None,
        lower: |ctx| {
            let h = ctx.b.unary(UnaryOp::Length, ctx.input("in"));
            ctx.out(h)
        },
    },
    &NodeDef {
        op: "one_minus",
        category: Category::Math,
        doc: "1 - in.",
        inputs: &[t("in")],
        outputs: OUT_T,
        settings: &[],
        float_only: false,
        output: OutputKind::None,
        lower: |ctx| {
            let x = ctx.input("in");
            let one = ctx.b.splat_const(x, 1.0);
            let h = ctx.b.sub(one, x);
            ctx.out(h)
        },
    },
    &NodeDef {
        op: "pow",
        category: Category::Math,
        doc: "a^b. `method`: `exact` (WGSL pow, guarded: a base <= 0 gives 0, or 1 when b <= 0), \
              `schlick` (a / (b (1 - a) + a), with a clamped to 0..1 and b to b >= 0) or `exp2` (the spherical-Gaussian form \
              exp2(min(b (a - 1) log2(e), 0)), for a in 0..1 and b >= 0; error about 0.27 / b), or `auto`: \
              the cheapest of these whose error over the preview scene stays within `tolerance`.",
        inputs: &[t("a"), t("b")],
        outputs: OUT_T,
        settings: &[choice("method", METHODS, "exact"), TOLERANCE],
        float_only: true,
        output: OutputKind::None,
        lower: |ctx| {
            let (a, b) = (ctx.input("a"), ctx.input("b"));
            let choice = super::methods::MethodChoice::of(ctx);
            let h = super::methods::pow_chosen(ctx.b, &choice, a, b);
            ctx.out(h)
        },
    },
    &NodeDef {
        op: "step",
        category: Category::Math,
        doc: "1 where in >= edge, else 0.",
        inputs: &[t("edge"), t("in")],
        outputs: OUT_T,
        settings: &[],
        float_only: true,
        output: OutputKind::None,
        lower: |ctx| {
            let h = ctx
                .b
                .binary(BinaryOp::Step, ctx.input("edge"), ctx.input("in"));
            ctx.out(h)
        },
    },
    &NodeDef {
        op: "clamp",
        category: Category::Math,
        doc: "in limited to min..max (defaults 0 and 1).",
        inputs: &[t("in"), t_or("min", &[0.0]), t_or("max", &[1.0])],
        outputs: OUT_T,
        settings: &[],
        float_only: false,
        output: OutputKind::None,
        lower: |ctx| {
            let h = ctx.b.ternary(
                TernaryOp::Clamp,
                ctx.input("in"),
                ctx.input("min"),
                ctx.input("max"),
            );
            ctx.out(h)
        },
    },
    &NodeDef {
        op: "lerp",
        category: Category::Math,
        doc: "a + (b - a) t.",
        inputs: &[t("a"), t("b"), t("t")],
        outputs: OUT_T,
        settings: &[],
        float_only: true,
        output: OutputKind::None,
        lower: |ctx| {
            let h = ctx.b.ternary(
                TernaryOp::Lerp,
                ctx.input("a"),
                ctx.input("b"),
                ctx.input("t"),
            );
            ctx.out(h)
        },
    },
    &NodeDef {
        op: "smoothstep",
        category: Category::Math,
        doc: "Hermite step of in between edge0 and edge1 (0 below edge0, 1 above edge1).",
        inputs: &[t("edge0"), t("edge1"), t("in")],
        outputs: OUT_T,
        settings: &[],
        float_only: true,
        output: OutputKind::None,
        lower: |ctx| {
            let h = ctx.b.ternary(
                TernaryOp::Smoothstep,
                ctx.input("edge0"),
                ctx.input("edge1"),
                ctx.input("in"),
            );
            ctx.out(h)
        },
    },
    &NodeDef {
        op: "cross",
        category: Category::Math,
        doc: "Cross product of two 3-vectors.",
        inputs: &[
            input("a", PortType::Generic3, PortDefault::Required),
            input("b", PortType::Generic3, PortDefault::Required),
        ],
        outputs: OUT_T,
        settings: &[],
        float_only: true,
        output: OutputKind::None,
        lower: |ctx| {
            let h = ctx
                .b
                .binary(BinaryOp::Cross, ctx.input("a"), ctx.input("b"));
            ctx.out(h)
        },
    },
    &NodeDef {
        op: "reflect",
        category: Category::Math,
        doc: "Reflection of the incident vector i about the normal n: i - 2 dot(n, i) n.",
        inputs: &[t("i"), t("n")],
        outputs: OUT_T,
        settings: &[],
        float_only: true,
        output: OutputKind::None,
        lower: |ctx| {
            let h = ctx
                .b
                .binary(BinaryOp::Reflect, ctx.input("i"), ctx.input("n"));
            ctx.out(h)
        },
    },
    &NodeDef {
        op: "fresnel",
        category: Category::Math,
        doc: "Fresnel reflectance at N.V (clamped to 0..1) from the normal-incidence reflectance F0. \
              `method`: `schlick` (F0 + (1 - F0)(1 - N.V)^5) or `exact` (the dielectric Fresnel \
              equations, unpolarised, at the index of refraction (1 + sqrt F0) / (1 - sqrt F0)). \
              `normal` and `view_dir` are world-space unit vectors (defaults: the surface normal \
              and view direction).",
        inputs: &[
            input("f0", PortType::Generic, PortDefault::Value(&[0.04])),
            input(
                "normal",
                concrete(Type::FLOAT3),
                PortDefault::Input(crate::ir::Input::Normal(crate::ir::Space::World)),
            ),
            input(
                "view_dir",
                concrete(Type::FLOAT3),
                PortDefault::Input(crate::ir::Input::ViewDir(crate::ir::Space::World)),
            ),
        ],
        outputs: OUT_T,
        settings: &[choice("method", super::methods::FRESNEL, "schlick")],
        float_only: true,
        output: OutputKind::None,
        lower: |ctx| {
            let f0 = ctx.input("f0");
            let ndv = ctx.b.dot(ctx.input("normal"), ctx.input("view_dir"));
            let ndv = ctx.b.unary(UnaryOp::Saturate, ndv);
            if ctx.setting_str("method") == Some("exact") {
                let h = super::methods::fresnel_exact(ctx.b, f0, ndv);
                return ctx.out(h);
            }
            let one = ctx.b.splat_const(ndv, 1.0);
            let x = ctx.b.sub(one, ndv);
            let x2 = ctx.b.mul(x, x);
            let x4 = ctx.b.mul(x2, x2);
            let x5 = ctx.b.mul(x4, x);
            let f0_ty = ctx.b.ty(f0);
            let x5 = ctx.b.coerce(x5, f0_ty);
            let one_t = ctx.b.splat_const(f0, 1.0);
            let rest = ctx.b.sub(one_t, f0);
            let term = ctx.b.binary(BinaryOp::Multiply, rest, x5);
            let h = ctx.b.add2(f0, term);
            ctx.out(h)
        },
    },
    &NodeDef {
        op: "cast",
        category: Category::Math,
        doc: "Explicit conversion to type `to`: precision and int/bool/float changes, scalar broadcast \
              and truncation, with no warning.",
        inputs: &[input("in", PortType::Any, PortDefault::Required)],
        outputs: OUT_COMPUTED,
        settings: &[SettingDef {
            name: "to",
            kind: SettingKind::Type,
            required: true,
            default: None,
        }],
        float_only: false,
        output: OutputKind::None,
        lower: |ctx| {
            let Some(to) = ctx.setting_type("to") else {
                return Err(Failed);
            };
            let x = ctx.input("in");
            let from = ctx.b.ty(x);
            let h = match (from, to) {
                (Type::Vector { width: fw, .. }, Type::Vector { elem, width: tw })
                    if fw == 1 || fw >= tw =>
                {
                    let x = ctx
                        .b
                        .add(crate::ir::Op::Convert(x), Some(from.with_elem(elem)));
                    ctx.b.coerce(x, to)
                }
                (
                    Type::Matrix { rows, cols, .. },
                    Type::Matrix {
                        rows: r2,
                        cols: c2,
                        elem,
                    },
                ) if rows == r2 && cols == c2 => ctx.b.convert(x, elem),
                _ => {
                    return Err(ctx.error(
                        codes::TYPE_MISMATCH,
                        "/to",
                        format!("cannot cast {from} to {to}"),
                    ));
                }
            };
            ctx.out(h)
        },
    },
    &NodeDef {
        op: "mul",
        category: Category::Math,
        doc: "Cg's mul: matrix x vector (column vector), vector x matrix (row vector) or matrix x matrix.",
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
            let elem = ta
                .elem()
                .unwrap_or(crate::types::Elem::Float)
                .widest(tb.elem().unwrap_or(crate::types::Elem::Float));
            let fits = match (ta, tb) {
                (Type::Matrix { cols, .. }, Type::Vector { width, .. }) => cols == width,
                (Type::Vector { width, .. }, Type::Matrix { rows, .. }) => width == rows,
                (Type::Matrix { cols, .. }, Type::Matrix { rows, .. }) => cols == rows,
                _ => false,
            };
            if !fits || !elem.is_float() {
                return Err(ctx.error(codes::TYPE_MISMATCH, "/in", format!("mul takes a matrix and a vector or two matrices of matching size, found {ta} and {tb}")));
            }
            let a = ctx.b.convert(a, elem);
            let b = ctx.b.convert(b, elem);
            let h = ctx.b.binary(BinaryOp::Mul, a, b);
            ctx.out(h)
        },
    },
];
