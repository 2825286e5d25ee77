//! Methods: the cheaper ways to compute the same term that a node offers as a choice (spec
//! section 9). Each one lowers to ordinary IR ops, so the WGSL writer and the CPU reference
//! evaluate the same arithmetic, and the reference shows each method's own error. Cost and
//! error of every method are in `docs/methods.md`.
//!
//! The choices are plain `Choice` settings; [`super::method_settings`] lists them for a node, so
//! a tool that sweeps methods (the bench, `"method": "auto"`) reads them from the catalog.

use crate::ir::{BinaryOp, Handle, UnaryOp};
use crate::lower::Builder;

/// A node's `method` and `tolerance` settings, read once by its `lower`.
pub(crate) struct MethodChoice<'a> {
    pub method: Option<String>,
    pub tolerance: f64,
    pub properties: &'a [crate::format::PropertyDecl],
}

impl<'a> MethodChoice<'a> {
    pub fn of(ctx: &super::NodeCtx<'a>) -> MethodChoice<'a> {
        MethodChoice {
            method: ctx.setting_str("method").map(str::to_owned),
            tolerance: ctx
                .setting_number("tolerance")
                .unwrap_or(super::auto::DEFAULT_TOLERANCE),
            properties: ctx.properties,
        }
    }
}

/// x^n by the node's method; `auto` picks the cheapest concrete pow method within the
/// tolerance ([`super::auto`]) and records the choice in the builder. The candidates not picked
/// are dead expressions, never emitted.
pub(crate) fn pow_chosen(b: &mut Builder, choice: &MethodChoice, x: Handle, n: Handle) -> Handle {
    let method = choice.method.as_deref();
    if method != Some("auto") {
        return pow(b, method, x, n);
    }
    let exact = pow(b, Some(PowMethod::Exact.name()), x, n);
    let mut candidates = Vec::new();
    let mut handles = Vec::new();
    for m in PowMethod::ALL {
        let h = pow(b, Some(m.name()), x, n);
        candidates.push(crate::Candidate {
            method: m.name(),
            cost: super::auto::cost(&b.module, h, &[x, n]),
            error: super::auto::error(&b.module, choice.properties, exact, h),
        });
        handles.push(h);
    }
    // The cheapest within the tolerance; exact (error 0) always qualifies; of two as cheap the
    // more accurate, then the catalog's order.
    let mut best = 0;
    for (i, c) in candidates.iter().enumerate() {
        let current = &candidates[best];
        let better = c.cost < current.cost || c.cost == current.cost && c.error < current.error;
        if c.error <= choice.tolerance && (current.error > choice.tolerance || better) {
            best = i;
        }
    }
    let node = b.current_node();
    b.auto_methods.push(crate::AutoChoice {
        node,
        tolerance: choice.tolerance,
        picked: candidates[best].method,
        error: candidates[best].error,
        candidates,
    });
    handles[best]
}

/// `method` of `pow`, `blinn_phong` and `surface_output`: x^n as WGSL `pow` (guarded), Schlick's
/// rational x / (n - n x + x), or the spherical-Gaussian form exp2(n (x - 1) log2(e)).
/// `auto`: the cheapest of the others whose error stays within `tolerance` ([`super::auto`]).
pub const POW: &[&str] = &[
    PowMethod::Exact.name(),
    PowMethod::Schlick.name(),
    PowMethod::Exp2.name(),
    "auto",
];

/// The concrete ways to compute x^n (the words of [`POW`] but `auto`).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum PowMethod {
    Exact,
    Schlick,
    Exp2,
}

impl PowMethod {
    /// In the order of [`POW`], which is the order `auto` prefers among equals.
    pub const ALL: [PowMethod; 3] = [PowMethod::Exact, PowMethod::Schlick, PowMethod::Exp2];

    pub const fn name(self) -> &'static str {
        match self {
            PowMethod::Exact => "exact",
            PowMethod::Schlick => "schlick",
            PowMethod::Exp2 => "exp2",
        }
    }

    /// The method a setting names; no setting (or a word checked away before lowering) is
    /// `exact`, the setting's default.
    fn of(word: Option<&str>) -> PowMethod {
        PowMethod::ALL
            .into_iter()
            .find(|m| Some(m.name()) == word)
            .unwrap_or(PowMethod::Exact)
    }
}

/// `method` of `phong`: the pow methods, and `blinn`: Blinn-Phong's N.H with exponent 4n as a
/// stand-in for Phong's R.V with exponent n.
pub const PHONG: &[&str] = &["exact", "schlick", "exp2", "blinn", "auto"];

/// `method` of `normalize`, `normalize` of the lighting nodes: the guarded `normalize` helper,
/// or `v * inverseSqrt(max(dot(v, v), tiny))` written inline.
pub const NORMALIZE: &[&str] = &[NormalizeMethod::Exact.name(), NormalizeMethod::Rsqrt.name()];

/// The ways to normalise (the words of [`NORMALIZE`]).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum NormalizeMethod {
    Exact,
    Rsqrt,
}

impl NormalizeMethod {
    pub const ALL: [NormalizeMethod; 2] = [NormalizeMethod::Exact, NormalizeMethod::Rsqrt];

    pub const fn name(self) -> &'static str {
        match self {
            NormalizeMethod::Exact => "exact",
            NormalizeMethod::Rsqrt => "rsqrt",
        }
    }

    /// The method a setting names; no setting is `exact`, the setting's default.
    fn of(word: Option<&str>) -> NormalizeMethod {
        NormalizeMethod::ALL
            .into_iter()
            .find(|m| Some(m.name()) == word)
            .unwrap_or(NormalizeMethod::Exact)
    }
}

/// `method` of `fresnel`: Schlick's approximation (the default) or the dielectric Fresnel
/// equations, unpolarised, with the index of refraction that gives F0 at normal incidence.
pub const FRESNEL: &[&str] = &["schlick", "exact"];

/// `method` of `normal_unpack`: the unit normal (z rebuilt from x and y for two-channel
/// encodings, then normalised), or the unpacked vector without the final normalisation.
pub const NORMAL_UNPACK: &[&str] = &["exact", "unnormalized"];

/// log2(e): x^n ~ e^(n (x - 1)) = 2^(n (x - 1) log2(e)).
const LOG2_E: f64 = std::f64::consts::LOG2_E;

/// x^n by `method` (a word of [`PowMethod`]; none is `exact`).
pub(crate) fn pow(b: &mut Builder, method: Option<&str>, x: Handle, n: Handle) -> Handle {
    match PowMethod::of(method) {
        PowMethod::Exact => b.binary(BinaryOp::Pow, x, n),
        PowMethod::Schlick => b.pow_schlick(x, n),
        PowMethod::Exp2 => pow_exp2(b, x, n),
    }
}

/// The spherical-Gaussian form exp2(min(n (x - 1) log2(e), 0)). ln x ~ x - 1 near the peak, so
/// it tends to x^n as n grows (max error about 0.27 / n on [0, 1]). The `min` keeps it in
/// [0, 1], as x^n is on its domain (x in [0, 1], n >= 0): outside, a negative exponent or a base
/// above 1 would otherwise overflow (half overflows at 2^16).
fn pow_exp2(b: &mut Builder, x: Handle, n: Handle) -> Handle {
    let one = b.splat_const(x, 1.0);
    let t = b.sub(x, one);
    let t = b.binary(BinaryOp::Multiply, n, t);
    let k = b.splat_const(x, LOG2_E);
    let t = b.binary(BinaryOp::Multiply, t, k);
    let zero = b.splat_const(x, 0.0);
    let t = b.binary(BinaryOp::Min, t, zero);
    b.unary(UnaryOp::Exp2, t)
}

/// v / |v| by `method` (one of [`NORMALIZE`]). `rsqrt` is v * rsqrt(v . v), whose IR guard
/// (rsqrt of at least the smallest normal number) keeps the zero vector zero without a select;
/// below that floor the result is shorter than 1 instead of 0.
pub(crate) fn normalize(b: &mut Builder, method: Option<&str>, v: Handle) -> Handle {
    match NormalizeMethod::of(method) {
        NormalizeMethod::Exact => b.normalize(v),
        NormalizeMethod::Rsqrt => {
            let d = b.dot(v, v);
            let r = b.unary(UnaryOp::Rsqrt, d);
            b.mul(v, r)
        }
    }
}

/// The dielectric Fresnel reflectance for cos(theta) = `c` (in [0, 1], a scalar) and normal
/// incidence reflectance `f0` (any float scalar or vector; per component):
/// F = 1/2 ((g - c) / (g + c))^2 (1 + ((c (g + c) - 1) / (c (g - c) + 1))^2),
/// g = sqrt(eta^2 + c^2 - 1), eta = (1 + sqrt(F0)) / (1 - sqrt(F0)).
///
/// Written with k = 1 / eta = (1 - sqrt(F0)) / (1 + sqrt(F0)) in [0, 1] and g' = g k =
/// sqrt(1 - k^2 + (c k)^2): every intermediate stays within [-1, 2], so it neither overflows in half
/// (eta^2 would from F0 = 0.985) nor divides by zero at F0 = 1. Guards: k is kept at or above
/// the smallest normal number, so c (g' - c k) + k > 0 (at F0 = 1, F = 1 at every angle), and
/// g' + c k, 0 only at F0 = 0 with c = 0 (no interface: F = 0), is raised to it; g' is kept
/// at or above c k. In half, the floor of k (6.1e-5) is not small against N.V below 0.01: there
/// F0 = 1 gives down to 1/2 instead of 1 (a dielectric has F0 below 0.2).
pub(crate) fn fresnel_exact(b: &mut Builder, f0: Handle, c: Handle) -> Handle {
    let ty = b.ty(f0);
    let c = b.coerce(c, ty);
    let one = b.splat_const(f0, 1.0);
    let half = b.splat_const(f0, 0.5);
    let tiny = b.splat_const(f0, crate::eval::tiny(ty.elem()));
    let s = b.unary(UnaryOp::Sqrt, f0);
    let s = b.binary(BinaryOp::Min, s, one);
    let num = b.sub(one, s);
    let den = b.add2(one, s);
    let k = b.binary(BinaryOp::Divide, num, den);
    let k = b.binary(BinaryOp::Max, k, tiny);
    let ck = b.binary(BinaryOp::Multiply, c, k);
    let k2 = b.binary(BinaryOp::Multiply, k, k);
    let ck2 = b.binary(BinaryOp::Multiply, ck, ck);
    let g2 = b.sub(one, k2);
    let g2 = b.add2(g2, ck2);
    let g = b.unary(UnaryOp::Sqrt, g2);
    // g' >= c k exactly; in half (c k)^2 underflows where k^2 does not, and g' - c k < 0 would
    // turn F0 = 0 at grazing into 1.
    let g = b.binary(BinaryOp::Max, g, ck);
    let gm = b.sub(g, ck);
    let gp = b.add2(g, ck);
    let gp_safe = b.binary(BinaryOp::Max, gp, tiny);
    let a = b.binary(BinaryOp::Divide, gm, gp_safe);
    let bn = b.binary(BinaryOp::Multiply, c, gp);
    let bn = b.sub(bn, k);
    let bd = b.binary(BinaryOp::Multiply, c, gm);
    let bd = b.add2(bd, k);
    let bq = b.binary(BinaryOp::Divide, bn, bd);
    let a2 = b.binary(BinaryOp::Multiply, a, a);
    let bq2 = b.binary(BinaryOp::Multiply, bq, bq);
    let rest = b.add2(one, bq2);
    let f = b.binary(BinaryOp::Multiply, a2, rest);
    b.binary(BinaryOp::Multiply, f, half)
}
