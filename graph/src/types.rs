//! The Cg-style value types of section 2 of the spec: packed scalars, vectors and matrices over
//! float / half / fixed / int / bool, and the two texture resources.

use std::fmt;

/// The element kind of a scalar, vector or matrix.
///
/// The three float precisions are ordered: `Fixed < Half < Float` is the widening lattice.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Elem {
    Bool,
    Int,
    Fixed,
    Half,
    Float,
}

impl Elem {
    pub fn is_float(self) -> bool {
        matches!(self, Elem::Fixed | Elem::Half | Elem::Float)
    }

    pub fn is_numeric(self) -> bool {
        self != Elem::Bool
    }

    pub fn name(self) -> &'static str {
        match self {
            Elem::Bool => "bool",
            Elem::Int => "int",
            Elem::Fixed => "fixed",
            Elem::Half => "half",
            Elem::Float => "float",
        }
    }

    /// The wider of two numeric element kinds; int meets a float precision as that precision.
    pub fn widest(self, other: Elem) -> Elem {
        match (self, other) {
            (Elem::Int, e) | (e, Elem::Int) if e.is_float() => e,
            (a, b) => a.max(b),
        }
    }
}

/// A value type. Vectors have 2..=4 components; a scalar is `Vector { width: 1 }` so that
/// broadcasting and swizzling treat scalars and vectors alike.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum Type {
    Vector {
        elem: Elem,
        width: u8,
    },
    /// `rows` x `cols`, as Cg's `float3x4` names them.
    Matrix {
        elem: Elem,
        rows: u8,
        cols: u8,
    },
    Texture2d,
    TextureCube,
}

impl Type {
    pub const FLOAT: Type = Type::scalar(Elem::Float);
    pub const FLOAT2: Type = Type::vector(Elem::Float, 2);
    pub const FLOAT3: Type = Type::vector(Elem::Float, 3);
    pub const FLOAT4: Type = Type::vector(Elem::Float, 4);
    pub const HALF: Type = Type::scalar(Elem::Half);
    pub const FIXED: Type = Type::scalar(Elem::Fixed);
    pub const INT: Type = Type::scalar(Elem::Int);
    pub const BOOL: Type = Type::scalar(Elem::Bool);

    pub const fn scalar(elem: Elem) -> Type {
        Type::Vector { elem, width: 1 }
    }

    pub const fn vector(elem: Elem, width: u8) -> Type {
        Type::Vector { elem, width }
    }

    pub fn elem(self) -> Option<Elem> {
        match self {
            Type::Vector { elem, .. } | Type::Matrix { elem, .. } => Some(elem),
            _ => None,
        }
    }

    /// Number of components of a scalar or vector (matrices: rows * cols).
    pub fn components(self) -> usize {
        match self {
            Type::Vector { width, .. } => width as usize,
            Type::Matrix { rows, cols, .. } => rows as usize * cols as usize,
            _ => 0,
        }
    }

    pub fn width(self) -> Option<u8> {
        match self {
            Type::Vector { width, .. } => Some(width),
            _ => None,
        }
    }

    pub fn is_scalar(self) -> bool {
        matches!(self, Type::Vector { width: 1, .. })
    }

    pub fn is_vector_or_scalar(self) -> bool {
        matches!(self, Type::Vector { .. })
    }

    pub fn is_numeric_vector(self) -> bool {
        matches!(self, Type::Vector { elem, .. } if elem.is_numeric())
    }

    pub fn is_resource(self) -> bool {
        matches!(self, Type::Texture2d | Type::TextureCube)
    }

    pub fn with_elem(self, elem: Elem) -> Type {
        match self {
            Type::Vector { width, .. } => Type::Vector { elem, width },
            Type::Matrix { rows, cols, .. } => Type::Matrix { elem, rows, cols },
            t => t,
        }
    }

    pub fn with_width(self, width: u8) -> Type {
        match self {
            Type::Vector { elem, .. } => Type::Vector { elem, width },
            t => t,
        }
    }

    /// Parses a Cg type name (`float3`, `half4x4`, `sampler2D`, ...).
    pub fn parse(name: &str) -> Option<Type> {
        match name {
            "texture2d" | "sampler2D" => return Some(Type::Texture2d),
            "texturecube" | "samplerCUBE" => return Some(Type::TextureCube),
            _ => {}
        }
        let (elem, rest) = [
            ("float", Elem::Float),
            ("half", Elem::Half),
            ("fixed", Elem::Fixed),
            ("int", Elem::Int),
            ("bool", Elem::Bool),
        ]
        .iter()
        .find_map(|(prefix, elem)| name.strip_prefix(prefix).map(|rest| (*elem, rest)))?;
        let digit = |s: &str| match s {
            "2" => Some(2u8),
            "3" => Some(3),
            "4" => Some(4),
            _ => None,
        };
        match rest.as_bytes() {
            [] => Some(Type::scalar(elem)),
            [_] => digit(rest).map(|w| Type::vector(elem, w)),
            [_, b'x', _] if elem.is_float() => Some(Type::Matrix {
                elem,
                rows: digit(&rest[..1])?,
                cols: digit(&rest[2..])?,
            }),
            _ => None,
        }
    }
}

impl fmt::Display for Type {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Type::Vector { elem, width: 1 } => write!(f, "{}", elem.name()),
            Type::Vector { elem, width } => write!(f, "{}{width}", elem.name()),
            Type::Matrix { elem, rows, cols } => write!(f, "{}{rows}x{cols}", elem.name()),
            Type::Texture2d => f.write_str("texture2d"),
            Type::TextureCube => f.write_str("texturecube"),
        }
    }
}

/// Whether `x` is a whole number that an i32 holds.
pub fn is_i32(x: f64) -> bool {
    x.fract() == 0.0 && (i32::MIN as f64..=i32::MAX as f64).contains(&x)
}

/// What happens when a value of one type meets a port of another (spec section 2).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Conversion {
    /// Same type: nothing to do.
    Identity,
    /// Implicit and silent: widening precision, int -> float, scalar broadcast.
    Implicit,
    /// Implicit and silent, as in Cg: float into half or fixed (recorded for the layout report;
    /// only a constant the narrower type cannot hold warns).
    Narrowing,
    /// Implicit, with a warning: a wider vector into a narrower port keeps the first components.
    Truncation,
    /// Both narrowing and truncation (warns for the truncation).
    NarrowingTruncation,
    /// Not allowed.
    Error,
}

/// Classifies the conversion of `from` into a port of type `to`.
pub fn conversion(from: Type, to: Type) -> Conversion {
    if from == to {
        return Conversion::Identity;
    }
    match (from, to) {
        (
            Type::Vector {
                elem: fe,
                width: fw,
            },
            Type::Vector {
                elem: te,
                width: tw,
            },
        ) => {
            let elem_ok =
                fe == te || (fe == Elem::Int && te.is_float()) || (fe.is_float() && te.is_float());
            if !elem_ok {
                return Conversion::Error;
            }
            let narrowing = fe.is_float() && te.is_float() && fe > te;
            let truncation = match (fw, tw) {
                (a, b) if a == b => false,
                (1, _) => false,
                (a, b) if a > b => true,
                _ => return Conversion::Error,
            };
            match (narrowing, truncation) {
                (false, false) => Conversion::Implicit,
                (true, false) => Conversion::Narrowing,
                (false, true) => Conversion::Truncation,
                (true, true) => Conversion::NarrowingTruncation,
            }
        }
        (
            Type::Matrix {
                elem: fe,
                rows: fr,
                cols: fc,
            },
            Type::Matrix {
                elem: te,
                rows: tr,
                cols: tc,
            },
        ) if fr == tr && fc == tc && fe.is_float() && te.is_float() => {
            if fe > te {
                Conversion::Narrowing
            } else {
                Conversion::Implicit
            }
        }
        _ => Conversion::Error,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_cg_names() {
        assert_eq!(Type::parse("float3"), Some(Type::FLOAT3));
        assert_eq!(Type::parse("half"), Some(Type::HALF));
        assert_eq!(
            Type::parse("fixed3x4"),
            Some(Type::Matrix {
                elem: Elem::Fixed,
                rows: 3,
                cols: 4
            })
        );
        assert_eq!(Type::parse("sampler2D"), Some(Type::Texture2d));
        assert_eq!(Type::parse("float5"), None);
        assert_eq!(Type::parse("int2x2"), None);
        for name in [
            "float",
            "half2",
            "fixed4",
            "int3",
            "bool2",
            "float4x4",
            "texturecube",
        ] {
            assert_eq!(Type::parse(name).unwrap().to_string(), name);
        }
    }

    #[test]
    fn conversion_rules_follow_section_2() {
        use Conversion::*;
        let half3 = Type::vector(Elem::Half, 3);
        let fixed3 = Type::vector(Elem::Fixed, 3);
        assert_eq!(conversion(fixed3, half3), Implicit);
        assert_eq!(conversion(half3, Type::FLOAT3), Implicit);
        assert_eq!(conversion(Type::FLOAT3, half3), Narrowing);
        assert_eq!(conversion(Type::INT, Type::FLOAT), Implicit);
        assert_eq!(conversion(Type::FLOAT, Type::FLOAT4), Implicit);
        assert_eq!(conversion(Type::FLOAT4, Type::FLOAT3), Truncation);
        assert_eq!(conversion(Type::FLOAT4, fixed3), NarrowingTruncation);
        assert_eq!(conversion(Type::FLOAT2, Type::FLOAT3), Error);
        assert_eq!(conversion(Type::Texture2d, Type::FLOAT4), Error);
        assert_eq!(conversion(Type::FLOAT, Type::INT), Error);
        assert_eq!(conversion(Type::BOOL, Type::FLOAT), Error);
    }
}
