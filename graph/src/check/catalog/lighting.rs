//! The seed's lighting models (ambient, Lambert, Phong, Blinn-Phong) and the shared shading
//! helpers that `surface_output` and `world_refl` use too.

use super::dsl::*;
use super::methods;
use super::*;
use crate::ir::{Handle, Input, Space};
use crate::lower::Builder;
use crate::types::{Elem, Type};

/// A tangent-space vector to world space through the TBN basis (B = cross(N, T) * tangent.w),
/// normalised by `normalize` (a [`methods::NORMALIZE`] choice). The result does not depend on
/// the length of `n_ts` (T x + B y + N z is linear in it), so a normalised `n_ts` (normal
/// unpack's) is read before its normalisation: one normalisation instead of two.
pub(crate) fn tangent_to_world(b: &mut Builder, normalize: Option<&str>, n_ts: Handle) -> Handle {
    let n_ts = b.before_normalize(n_ts);
    let n_ts = b.convert(n_ts, Elem::Float);
    let t = b.input(Input::Tangent(Space::World));
    let n = b.input(Input::Normal(Space::World));
    let bt = b.bitangent();
    let (x, y, z) = (
        b.component(n_ts, 0),
        b.component(n_ts, 1),
        b.component(n_ts, 2),
    );
    let tx = b.mul(t, x);
    let by = b.mul(bt, y);
    let nz = b.mul(n, z);
    let sum = b.add2(tx, by);
    let sum = b.add2(sum, nz);
    methods::normalize(b, normalize, sum)
}

/// max(0, a . b): every dot is clamped at 0 before pow (spec section 5).
pub(crate) fn clamped_dot(b: &mut Builder, x: Handle, y: Handle) -> Handle {
    let d = b.dot(x, y);
    b.max0(d)
}

/// Blinn-Phong's max(0, N.H), H = normalize(L + V) by `normalize`; both normalize methods make
/// H = 0 (and so the term 0) when L = -V.
pub(crate) fn blinn_term(
    b: &mut Builder,
    normalize: Option<&str>,
    n: Handle,
    l: Handle,
    v: Handle,
) -> Handle {
    let h = b.add2(l, v);
    let h = methods::normalize(b, normalize, h);
    clamped_dot(b, n, h)
}

/// Phong's max(0, R.V), R = reflect(-L, N) = 2 (N.L) N - L: written out, it shares N.L with
/// the diffuse term (one dot instead of a negate and a reflect's own dot).
pub(crate) fn phong_term(b: &mut Builder, n: Handle, l: Handle, v: Handle) -> Handle {
    let n_dot_l = b.dot(n, l);
    let two = b.lit(Type::FLOAT, &[2.0]);
    let twice = b.mul(n_dot_l, two);
    let along_n = b.mul(n, twice);
    let r = b.sub(along_n, l);
    clamped_dot(b, r, v)
}

/// Whether the node asks for `"evaluate": "vertex"`: its term is computed per vertex and
/// interpolated (the check's stage rule keeps textures and derivatives out of it).
pub(crate) fn per_vertex(ctx: &NodeCtx) -> bool {
    ctx.setting_str("evaluate") == Some("vertex")
}

/// The node's output, per vertex where it asks for that.
fn lighting_out(ctx: &mut NodeCtx, h: Handle) -> Result<(), Failed> {
    let h = if per_vertex(ctx) {
        ctx.b.interpolated(h, "out")
    } else {
        h
    };
    ctx.out(h)
}

const NORMAL: InputDef = input(
    "normal",
    concrete(Type::FLOAT3),
    PortDefault::Input(Input::Normal(Space::World)),
);
const LIGHT_DIR: InputDef = input(
    "light_dir",
    concrete(Type::FLOAT3),
    PortDefault::Input(Input::LightDir),
);
const VIEW_DIR: InputDef = input(
    "view_dir",
    concrete(Type::FLOAT3),
    PortDefault::Input(Input::ViewDir(Space::World)),
);
const LIGHT_COLOR: InputDef = input(
    "light_color",
    concrete(Type::FLOAT3),
    PortDefault::Input(Input::LightColor),
)
.as_colour();
const SHININESS: InputDef = input(
    "shininess",
    concrete(Type::FLOAT),
    PortDefault::Value(&[32.0]),
);
const K_SPECULAR: InputDef = input(
    "k_specular",
    concrete(Type::FLOAT3),
    PortDefault::Value(&[1.0, 1.0, 1.0]),
);
const FLOAT3_OUT: &[OutputDef] = &[out(OutputType::Concrete(Type::FLOAT3))];

/// Which specular term a lighting node computes.
#[derive(Copy, Clone, PartialEq)]
enum Lobe {
    Phong,
    Blinn,
}

/// The specular highlight I_in * k_specular * term^n. Phong's `blinn` method computes
/// Blinn-Phong's N.H with exponent 4n instead (the half-angle lobe is about four times wider).
fn specular(ctx: &mut NodeCtx, lobe: Lobe) -> Result<(), Failed> {
    let (n, l, v) = (
        ctx.input("normal"),
        ctx.input("light_dir"),
        ctx.input("view_dir"),
    );
    let choice = methods::MethodChoice::of(ctx);
    let normalize = ctx.setting_str("normalize").map(str::to_owned);
    let (i_in, k, shininess) = (
        ctx.input("light_color"),
        ctx.input("k_specular"),
        ctx.input("shininess"),
    );
    let b = &mut *ctx.b;
    let s = match (lobe, choice.method.as_deref()) {
        (Lobe::Phong, Some("blinn")) => {
            let x = blinn_term(b, normalize.as_deref(), n, l, v);
            let four = b.lit(Type::FLOAT, &[4.0]);
            let exponent = b.mul(shininess, four);
            methods::pow(b, None, x, exponent)
        }
        (Lobe::Phong, _) => {
            let x = phong_term(b, n, l, v);
            methods::pow_chosen(b, &choice, x, shininess)
        }
        (Lobe::Blinn, _) => {
            let x = blinn_term(b, normalize.as_deref(), n, l, v);
            methods::pow_chosen(b, &choice, x, shininess)
        }
    };
    let ik = b.mul(i_in, k);
    let h = b.mul(ik, s);
    lighting_out(ctx, h)
}

pub const DEFS: &[&NodeDef] = &[
    &NodeDef {
        op: "ambient",
        category: Category::Lighting,
        doc: "Ambient light I_a * k_ambient (k_ambient defaults to 1, so the node alone is I_a).",
        inputs: &[input(
            "k_ambient",
            concrete(Type::FLOAT3),
            PortDefault::Value(&[1.0, 1.0, 1.0]),
        )],
        outputs: FLOAT3_OUT,
        settings: &[],
        float_only: false,
        output: OutputKind::None,
        lower: |ctx| {
            let ia = ctx.b.input(Input::Ambient);
            let h = ctx.b.mul(ia, ctx.input("k_ambient"));
            ctx.out(h)
        },
    },
    &NodeDef {
        op: "lambert",
        category: Category::Lighting,
        doc: "Diffuse light I_in * k_diffuse * max(0, L.N); `albedo` is k_diffuse (default 1).",
        inputs: &[
            NORMAL,
            LIGHT_DIR,
            LIGHT_COLOR,
            input(
                "albedo",
                concrete(Type::FLOAT3),
                PortDefault::Value(&[1.0, 1.0, 1.0]),
            )
            .as_colour(),
        ],
        outputs: FLOAT3_OUT,
        settings: &[EVALUATE],
        float_only: false,
        output: OutputKind::None,
        lower: |ctx| {
            let (n, l) = (ctx.input("normal"), ctx.input("light_dir"));
            let (i_in, k) = (ctx.input("light_color"), ctx.input("albedo"));
            let b = &mut *ctx.b;
            let diff = clamped_dot(b, l, n);
            let ik = b.mul(i_in, k);
            let h = b.mul(ik, diff);
            lighting_out(ctx, h)
        },
    },
    &NodeDef {
        op: "phong",
        category: Category::Lighting,
        doc: "Phong specular I_in * k_specular * max(0, R.V)^n, R = reflect(-L, N); n is `shininess` \
              (default 32). `method`: how x^n is computed (`exact`, `schlick`, `exp2`, as `pow`), or \
              `blinn`: Blinn-Phong's max(0, N.H)^(4n) as a stand-in (`normalize` chooses how H is \
              normalised).",
        inputs: &[
            NORMAL,
            LIGHT_DIR,
            VIEW_DIR,
            LIGHT_COLOR,
            SHININESS,
            K_SPECULAR,
        ],
        outputs: FLOAT3_OUT,
        settings: &[
            choice("method", methods::PHONG, "exact"),
            choice("normalize", methods::NORMALIZE, "exact"),
            EVALUATE,
            TOLERANCE,
        ],
        float_only: false,
        output: OutputKind::None,
        lower: |ctx| specular(ctx, Lobe::Phong),
    },
    &NodeDef {
        op: "blinn_phong",
        category: Category::Lighting,
        doc: "Blinn-Phong specular I_in * k_specular * max(0, N.H)^n, H = normalize(L + V) (0 when \
              L = -V). `method`: how x^n is computed (`exact`, `schlick`, `exp2`, as `pow`); \
              `normalize`: how H is normalised (`exact` or `rsqrt`, as the `normalize` node).",
        inputs: &[
            NORMAL,
            LIGHT_DIR,
            VIEW_DIR,
            LIGHT_COLOR,
            SHININESS,
            K_SPECULAR,
        ],
        outputs: FLOAT3_OUT,
        settings: &[
            choice("method", METHODS, "exact"),
            choice("normalize", methods::NORMALIZE, "exact"),
            EVALUATE,
            TOLERANCE,
        ],
        float_only: false,
        output: OutputKind::None,
        lower: |ctx| specular(ctx, Lobe::Blinn),
    },
];
