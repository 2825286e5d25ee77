//! Value facts: what is known of an IR value wherever the shader runs, from the declared
//! property ranges, the scene contract (spec section 6) and each op's semantics. The builder
//! keeps one [`Facts`] per expression (a side table, as naga keeps its type table) and reads it
//! to leave out guards that cannot fire (`max(x, 0)` of a value already >= 0, pow's guard when
//! the base is >= 0 and the exponent > 0, a comparison whose operands' ranges decide it) and to
//! skip normalising a vector that is already unit (the scene's directional light).
//!
//! The bounds hold for every component and are computed in f64 at the interval ends. Decisions
//! taken on them must survive the shader's rounding: a sign (`lo >= 0`) is robust, since IEEE
//! arithmetic is monotonic and the ends that produce it are exact (`max(x, 0)`, `saturate`, a
//! texel, a product or sum of non-negatives); a comparison of magnitudes is decided only with a
//! margin ([`MARGIN`]) far above f16's rounding.

use crate::ir::{BinaryOp, Op, TernaryOp, UnaryOp};
use crate::types::Type;

/// What is known of one value.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Facts {
    /// Every component is at least this.
    pub lo: f64,
    /// Every component is at most this.
    pub hi: f64,
    /// A vector of length 1 (within rounding): the scene's promise for a directional light.
    pub unit: bool,
    /// A vector of length at most 1 (within rounding): a normalised vector, which may be zero.
    pub short: bool,
}

/// Relative margin for a comparison decided by ranges (f16 rounds at 2^-11).
pub const MARGIN: f64 = 1.0 / 256.0;

impl Facts {
    pub const UNKNOWN: Facts = Facts {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
        unit: false,
        short: false,
    };

    pub fn range(lo: f64, hi: f64) -> Facts {
        Facts {
            lo,
            hi,
            ..Facts::UNKNOWN
        }
    }

    /// A unit vector (components in [-1, 1]).
    pub const UNIT: Facts = Facts {
        lo: -1.0,
        hi: 1.0,
        unit: true,
        short: true,
    };

    /// A vector of length at most 1.
    pub const SHORT: Facts = Facts {
        lo: -1.0,
        hi: 1.0,
        unit: false,
        short: true,
    };

    pub fn non_negative(&self) -> bool {
        self.lo >= 0.0
    }

    /// Greater than zero.
    pub fn positive(&self) -> bool {
        self.lo > 0.0
    }

    /// Within [lo, hi] (inclusive).
    pub fn within(&self, lo: f64, hi: f64) -> bool {
        self.lo >= lo && self.hi <= hi
    }

    fn hull(a: Facts, b: Facts) -> Facts {
        Facts::range(a.lo.min(b.lo), a.hi.max(b.hi))
    }

    fn of_values(v: &[f64]) -> Facts {
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if lo > hi {
            Facts::UNKNOWN
        } else {
            Facts::range(lo, hi)
        }
    }
}

/// The product of two intervals (0 * inf counts as 0: an unbounded factor times an exact zero).
fn mul(a: Facts, b: Facts) -> Facts {
    let p = |x: f64, y: f64| if x == 0.0 || y == 0.0 { 0.0 } else { x * y };
    let c = [p(a.lo, b.lo), p(a.lo, b.hi), p(a.hi, b.lo), p(a.hi, b.hi)];
    Facts::of_values(&c)
}

/// Applies a monotonic non-decreasing function to an interval.
fn rising(a: Facts, f: impl Fn(f64) -> f64) -> Facts {
    Facts::range(f(a.lo), f(a.hi))
}

/// The facts of `op` of type `ty` from its arguments' facts, in argument order (the property
/// and raw reads are the builder's: they need the document and the scene).
pub fn of(op: &Op, args: &[Facts], arg_types: &[Type]) -> Facts {
    let a = || args[0];
    let b = || args[1];
    let width = arg_types.first().map_or(1, |t| t.components()) as f64;
    let unknown = Facts::UNKNOWN;
    match op {
        Op::Literal(l) => Facts::of_values(&l.0),
        // Hand-written code: nothing is known of its result.
        Op::Input(_) | Op::Property(_) | Op::Custom(..) => unknown,
        // Texels of the PNG textures (unorm, sRGB-decoded or not) are in [0, 1].
        Op::Sample { .. } => Facts::range(0.0, 1.0),
        // A precision change keeps a vector's length (within rounding); a splat does not.
        Op::Convert(_) => a(),
        Op::Splat(_) => Facts::range(a().lo, a().hi),
        Op::Swizzle(..) => Facts::range(a().lo, a().hi),
        Op::Compose(_) => args.iter().copied().reduce(Facts::hull).unwrap_or(unknown),
        // A convex combination of vertex values stays within their bounds.
        Op::Interpolated { .. } => Facts::range(a().lo, a().hi),
        Op::Unary(u, _) => unary(*u, a()),
        Op::Binary(o, _, _) => binary(*o, a(), b(), width),
        Op::Ternary(t, _, _, _) => match t {
            // min(max(x, lo), hi).
            TernaryOp::Clamp => {
                let m = binary(BinaryOp::Max, a(), b(), width);
                binary(BinaryOp::Min, m, args[2], width)
            }
            TernaryOp::Lerp if args[2].within(0.0, 1.0) => Facts::hull(a(), b()),
            TernaryOp::Lerp => unknown,
            TernaryOp::Select => Facts::hull(a(), b()),
        },
    }
}

fn unary(op: UnaryOp, a: Facts) -> Facts {
    match op {
        UnaryOp::Negate => Facts {
            lo: -a.hi,
            hi: -a.lo,
            ..a
        },
        UnaryOp::Abs => {
            let m = a.lo.abs().max(a.hi.abs());
            let lo = if a.lo >= 0.0 {
                a.lo
            } else if a.hi <= 0.0 {
                -a.hi
            } else {
                0.0
            };
            Facts { lo, hi: m, ..a }
        }
        UnaryOp::Floor => rising(a, f64::floor),
        UnaryOp::Round => rising(a, f64::round),
        UnaryOp::Fract => Facts::range(0.0, 1.0),
        UnaryOp::Sqrt => rising(a, |x| x.max(0.0).sqrt()),
        UnaryOp::Rsqrt if a.lo > 0.0 => Facts::range(1.0 / a.hi.sqrt(), 1.0 / a.lo.sqrt()),
        UnaryOp::Rsqrt => Facts::range(0.0, f64::INFINITY),
        UnaryOp::Sin | UnaryOp::Cos => Facts::range(-1.0, 1.0),
        UnaryOp::Exp2 => rising(a, f64::exp2),
        UnaryOp::Log2 if a.lo > 0.0 => rising(a, f64::log2),
        UnaryOp::Log2 => Facts::UNKNOWN,
        UnaryOp::Saturate => rising(a, |x| x.clamp(0.0, 1.0)),
        UnaryOp::Length if a.unit => Facts::range(1.0, 1.0),
        UnaryOp::Length if a.short => Facts::range(0.0, 1.0),
        UnaryOp::Length => Facts::range(0.0, f64::INFINITY),
        UnaryOp::Dpdx | UnaryOp::Dpdy | UnaryOp::Fwidth | UnaryOp::Transpose => Facts::UNKNOWN,
    }
}

fn binary(op: BinaryOp, a: Facts, b: Facts, width: f64) -> Facts {
    match op {
        BinaryOp::Add => Facts::range(a.lo + b.lo, a.hi + b.hi),
        BinaryOp::Subtract => Facts::range(a.lo - b.hi, a.hi - b.lo),
        BinaryOp::Multiply => mul(a, b),
        BinaryOp::Divide if b.lo > 0.0 || b.hi < 0.0 => {
            let inv = Facts::range(1.0 / b.hi, 1.0 / b.lo);
            mul(a, inv)
        }
        BinaryOp::Divide => Facts::UNKNOWN,
        BinaryOp::Min => Facts::range(a.lo.min(b.lo), a.hi.min(b.hi)),
        BinaryOp::Max => Facts::range(a.lo.max(b.lo), a.hi.max(b.hi)),
        // The guarded pow of a base in [0, 1] with an exponent >= 0 is in [0, 1]; of any base
        // >= 0 it is >= 0 (the guard gives 0 or 1).
        BinaryOp::Pow if a.within(0.0, 1.0) && b.non_negative() => Facts::range(0.0, 1.0),
        BinaryOp::Pow if a.non_negative() => Facts::range(0.0, f64::INFINITY),
        BinaryOp::Pow => Facts::UNKNOWN,
        BinaryOp::Step => Facts::range(0.0, 1.0),
        // The dot of two vectors of length at most 1 is in [-1, 1]; otherwise the sum of the
        // operands' `width` component products.
        BinaryOp::Dot if a.short && b.short => Facts::range(-1.0, 1.0),
        BinaryOp::Dot => {
            let p = mul(a, b);
            Facts::range(p.lo * width, p.hi * width)
        }
        BinaryOp::Distance => Facts::range(0.0, f64::INFINITY),
        // reflect(i, n) of unit vectors is unit.
        BinaryOp::Reflect if a.unit && b.unit => Facts::UNIT,
        BinaryOp::Cross | BinaryOp::Reflect | BinaryOp::Mul => Facts::UNKNOWN,
        BinaryOp::Less | BinaryOp::LessEqual | BinaryOp::Greater | BinaryOp::Equal => {
            Facts::range(0.0, 1.0)
        }
    }
}

/// A comparison that the operands' ranges decide: `Some(true)` or `Some(false)` for every
/// component, `None` when it can go either way. Magnitudes are compared with [`MARGIN`]; the
/// sign of a non-negative value against zero is exact.
pub fn decide(op: BinaryOp, a: Facts, b: Facts) -> Option<bool> {
    let gap = |x: f64, y: f64| MARGIN * x.abs().max(y.abs()).max(1e-30);
    // a > b for sure, a <= b for sure.
    let above = |a: Facts, b: Facts| a.lo > b.hi + gap(a.lo, b.hi);
    let not_above = |a: Facts, b: Facts| a.hi < b.lo - gap(a.hi, b.lo);
    match op {
        BinaryOp::Greater if above(a, b) => Some(true),
        BinaryOp::Greater if not_above(a, b) => Some(false),
        BinaryOp::Less if above(b, a) => Some(true),
        BinaryOp::Less if not_above(b, a) => Some(false),
        BinaryOp::LessEqual if not_above(a, b) => Some(true),
        BinaryOp::LessEqual if above(a, b) => Some(false),
        BinaryOp::Equal if above(a, b) || above(b, a) => Some(false),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clamped_dot_of_short_vectors_is_in_0_1() {
        let d = binary(BinaryOp::Dot, Facts::SHORT, Facts::UNIT, 3.0);
        let m = binary(BinaryOp::Max, d, Facts::range(0.0, 0.0), 1.0);
        assert_eq!((m.lo, m.hi), (0.0, 1.0));
    }

    #[test]
    fn ranges_decide_comparisons_only_with_a_margin() {
        let e = Facts::range(0.03 * 128.0, 128.0);
        let zero = Facts::range(0.0, 0.0);
        assert_eq!(decide(BinaryOp::LessEqual, e, zero), Some(false));
        assert_eq!(decide(BinaryOp::Greater, e, zero), Some(true));
        // A value that may be exactly zero is not decided against zero.
        let x = Facts::range(0.0, 1.0);
        assert_eq!(decide(BinaryOp::Greater, x, zero), None);
        // Nor one that is above by less than rounding could hide.
        let close = Facts::range(1.0 + 1e-6, 2.0);
        assert_eq!(
            decide(BinaryOp::Greater, close, Facts::range(1.0, 1.0)),
            None
        );
    }

    #[test]
    fn products_of_non_negatives_are_non_negative() {
        let p = mul(Facts::range(0.0, f64::INFINITY), Facts::range(0.0, 1.0));
        assert!(p.non_negative());
        let s = binary(BinaryOp::Add, p, Facts::range(0.0, 3.0), 1.0);
        assert!(s.non_negative());
    }
}
