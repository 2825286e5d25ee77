//! Generated identifiers. Every name is built from validated parts (identifiers that matched
//! `[A-Za-z_][A-Za-z0-9_]*`) behind a fixed prefix, so no document text reaches WGSL unchecked
//! and no name can be a WGSL keyword or reserved word, or start with `__`.

use matgraph_graph::diag::{Diagnostic, Diagnostics, codes};
use matgraph_graph::format::is_identifier;
use matgraph_graph::{Material, PropertyDecl};

/// Refuses a material holding a node id or property name that is not an identifier. `check`
/// never makes one, but `Material`'s fields are public: this keeps the guarantee above for
/// materials built or changed by other code too.
pub fn check(m: &Material) -> Result<(), Diagnostics> {
    let nodes = m.module().nodes.iter().map(|n| ("node id", n));
    let props = m.properties().iter().map(|p| ("property name", &p.name));
    match nodes.chain(props).find(|(_, name)| !is_identifier(name)) {
        None => Ok(()),
        Some((what, name)) => {
            let mut d = Diagnostics::default();
            d.push(
                Diagnostic::error(
                    codes::INTERNAL,
                    format!("internal compiler error: the {what} {name:?} is not an identifier"),
                )
                .note("this material was not made by `check`; names must match [A-Za-z_][A-Za-z0-9_]*"),
            );
            Err(d)
        }
    }
}

/// The material uniform member of a property: the property name itself when it starts with a
/// single `_` and a letter or digit (Unity's `_Color`; WGSL keywords never start with `_`),
/// otherwise `p_` + name.
pub fn member(p: &PropertyDecl) -> String {
    let b = p.name.as_bytes();
    if b.len() >= 2 && b[0] == b'_' && b[1] != b'_' {
        p.name.clone()
    } else {
        format!("p_{}", p.name)
    }
}

pub fn texture(p: &PropertyDecl) -> String {
    format!("t_{}", p.name)
}

pub fn sampler(p: &PropertyDecl) -> String {
    format!("s_{}", p.name)
}

/// A local for the value of `node`'s output `port` (`n_tint_out`), or an intermediate value of
/// it (`n_tint_1`).
pub fn local(node: &str, port: Option<&str>, k: usize) -> String {
    match port {
        Some(p) => format!("n_{node}_{p}"),
        None => format!("n_{node}_{k}"),
    }
}

/// The varying of a vertex-evaluated term: `vt_{node}_{term}` (`vt_spec_out`,
/// `vt_surface_specular`). Terms are fixed words with distinct endings, so two never meet.
pub fn vertex_term(node: &str, term: &str) -> String {
    format!("vt_{node}_{term}")
}
