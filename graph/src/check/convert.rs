//! Converting a node's inputs to its ports by the section 2 rules: literals take the port's
//! precision, values convert implicitly (narrowing silently, recorded for the layout report;
//! truncating with a warning) or not at all (an error).

use crate::Narrowing;
use crate::catalog::{InputDef, NodeDef, PortType};
use crate::diag::{Diagnostic, codes};
use crate::format::{NodeDecl, SourceDecl};
use crate::ir::Handle;
use crate::lower::Builder;
use crate::types::{Conversion, Elem, Type, conversion};

/// An input before conversion to its port (what `lower` found for it).
pub(super) enum Resolved {
    Value(Handle),
    /// Literal components; they take the port's precision.
    Literal(Vec<f64>),
    Bool(bool),
}

/// Where a conversion happens: a node's port, for diagnostics.
struct At<'a> {
    decl: &'a NodeDecl,
    port: &'static str,
}

impl At<'_> {
    fn place(&self, d: Diagnostic) -> Diagnostic {
        d.at(self.decl.input_pointer(self.port))
            .node(&self.decl.id)
            .port(self.port)
    }

    fn error(&self, code: crate::Code, message: String) -> Diagnostic {
        self.place(Diagnostic::error(code, message))
    }
}

/// Every input converted to its port (generic ports to `generic`); None when one failed
/// (each failure reported: all ports are tried).
pub(super) fn inputs(
    b: &mut Builder,
    decl: &NodeDecl,
    def: &NodeDef,
    resolved: Vec<Option<Resolved>>,
    generic: Option<Type>,
    diags: &mut Vec<Diagnostic>,
) -> Option<Vec<Option<Handle>>> {
    let mut failed = false;
    let mut inputs = Vec::with_capacity(def.inputs.len());
    for (port, r) in def.inputs.iter().zip(resolved) {
        let Some(r) = r else {
            inputs.push(None);
            continue;
        };
        let target = match port.ty {
            PortType::Concrete(t) => Some(t),
            PortType::Generic | PortType::Generic3 => generic,
            PortType::Any => None,
        };
        let at = At {
            decl,
            port: port.name,
        };
        let h = one(b, &at, port, r, target, diags);
        failed |= h.is_none();
        inputs.push(h);
    }
    (!failed).then_some(inputs)
}

/// One input into its port (`target` None: taken as it is).
fn one(
    b: &mut Builder,
    at: &At,
    port: &InputDef,
    r: Resolved,
    target: Option<Type>,
    diags: &mut Vec<Diagnostic>,
) -> Option<Handle> {
    let name = port.name;
    let mismatch = |diags: &mut Vec<Diagnostic>, message: String| {
        diags.push(at.error(codes::TYPE_MISMATCH, message));
        None
    };
    match (r, target) {
        (Resolved::Bool(v), Some(t)) if t.elem() == Some(Elem::Bool) => {
            Some(b.lit(t, &[f64::from(u8::from(v))]))
        }
        (Resolved::Bool(v), None) => Some(b.lit(Type::BOOL, &[f64::from(u8::from(v))])),
        (Resolved::Bool(_), Some(t)) => {
            mismatch(diags, format!("`{name}` takes {t}, not a boolean"))
        }
        (Resolved::Literal(v), None) => Some(b.lit(Type::vector(Elem::Float, v.len() as u8), &v)),
        (Resolved::Literal(v), Some(t)) => literal(b, at, &v, t, diags),
        (Resolved::Value(h), None) if b.ty(h).is_resource() => {
            let ty = b.ty(h);
            mismatch(diags, format!("`{name}` takes a value, not a {ty}"))
        }
        (Resolved::Value(h), None) => Some(h),
        (Resolved::Value(h), Some(t)) => {
            let what = describe_source(at.decl, name);
            to_port(b, h, t, at, &what, diags)
        }
    }
}

/// A literal into a port of type `t`: it takes the port's precision, and must fit it.
fn literal(
    b: &mut Builder,
    at: &At,
    v: &[f64],
    t: Type,
    diags: &mut Vec<Diagnostic>,
) -> Option<Handle> {
    let port = at.port;
    let mut fail = |code, message: String| {
        diags.push(at.error(code, message));
        None
    };
    if t.is_resource() {
        return fail(
            codes::TYPE_MISMATCH,
            format!("`{port}` takes a {t} property, not a literal"),
        );
    }
    let Some(elem) = t.elem().filter(|e| e.is_numeric()) else {
        return fail(
            codes::TYPE_MISMATCH,
            format!("`{port}` takes {t}, not a number"),
        );
    };
    if elem == Elem::Int && v.iter().any(|x| !crate::types::is_i32(*x)) {
        return fail(
            codes::BAD_LITERAL,
            format!(
                "`{port}` takes {t}: the literal must be a whole number within the range of i32"
            ),
        );
    }
    if elem == Elem::Half && v.iter().any(|x| x.abs() > 65504.0) {
        return fail(
            codes::BAD_NUMBER,
            format!("the literal does not fit the half port `{port}` (|x| <= 65504)"),
        );
    }
    if let Some(why) = (elem == Elem::Fixed)
        .then(|| unrepresentable(Some(v), t))
        .flatten()
    {
        diags.push(at.place(Diagnostic::warning(
            codes::NARROWING,
            format!(
                "the literal at the fixed port `{port}` of `{}`: {why}",
                at.decl.id
            ),
        )));
    }
    let natural = Type::vector(Elem::Float, v.len() as u8);
    let lit = b.lit(natural.with_elem(elem), v);
    to_port(b, lit, t, at, "a literal", diags)
}

fn describe_source(decl: &NodeDecl, port: &str) -> String {
    match decl.inputs.iter().find(|(p, _)| p == port) {
        Some((_, SourceDecl::Ref(s))) => format!("`{s}`"),
        _ => "the default".to_owned(),
    }
}

/// Applies the section 2 conversion of `h` into a port of type `to`, with its diagnostic.
fn to_port(
    b: &mut Builder,
    h: Handle,
    to: Type,
    at: &At,
    what: &str,
    diags: &mut Vec<Diagnostic>,
) -> Option<Handle> {
    let (node, port) = (at.decl.id.as_str(), at.port);
    let from = b.ty(h);
    let conv = conversion(from, to);
    if matches!(
        conv,
        Conversion::Narrowing | Conversion::NarrowingTruncation
    ) {
        // Silent, as in Cg (spec section 2), but recorded for the layout report; only a
        // constant that the narrower type cannot hold is worth a warning.
        b.narrowings.push(Narrowing {
            node: node.to_owned(),
            port: port.to_owned(),
            from,
            to,
        });
        if let Some(why) = unrepresentable(b.module.literal(h), to) {
            diags.push(at.place(Diagnostic::warning(
                codes::NARROWING,
                format!("{what} ({from}) narrows to {to} at input `{port}` of `{node}`: {why}"),
            )));
        }
    }
    match conv {
        Conversion::Identity | Conversion::Implicit | Conversion::Narrowing => {}
        Conversion::Truncation | Conversion::NarrowingTruncation => {
            diags.push(at.place(Diagnostic::warning(
                codes::TRUNCATION,
                format!("{what} ({from}) is truncated to {to} at input `{port}` of `{node}`"),
            )))
        }
        Conversion::Error => {
            let hint = match (from, to) {
                (Type::Vector { width: fw, .. }, Type::Vector { width: tw, .. })
                    if fw < tw && fw > 1 =>
                {
                    " (a narrower vector never widens implicitly: use `append` or `combine`)"
                }
                _ if from.is_resource() || to.is_resource() => {
                    " (textures go only into texture ports)"
                }
                _ => "",
            };
            diags.push(at.error(
                codes::TYPE_MISMATCH,
                format!("{what} is {from}, but input `{port}` of `{node}` takes {to}{hint}"),
            ));
            return None;
        }
    }
    Some(b.coerce(h, to))
}

/// Why a constant's components cannot be held by the narrower `to` (half: |x| <= 65504; fixed:
/// the range [-2, 2]); None for a value that is not a constant, or one that fits.
fn unrepresentable(constant: Option<&[f64]>, to: Type) -> Option<String> {
    let v = constant?;
    let worst = v.iter().copied().fold(0.0, |m: f64, x| m.max(x.abs()));
    let shown = || {
        v.iter()
            .copied()
            .find(|x| x.abs() == worst)
            .unwrap_or(worst)
    };
    match to.elem()? {
        Elem::Half if worst > 65504.0 => Some(format!(
            "the constant {} is beyond half's largest finite value 65504",
            shown()
        )),
        Elem::Fixed if worst > 2.0 => Some(format!(
            "the constant {} is outside fixed's range [-2, 2]",
            shown()
        )),
        _ => None,
    }
}
