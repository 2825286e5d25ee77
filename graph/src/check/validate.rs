//! The IR validator: what every `Material` holds, whatever made it. `check` asserts it in
//! debug builds, the probe variants and the fuzzers check it always (`Material::validate`,
//! `check::validate`). It reads the material's parts, so that the material may call it.

use crate::Roots;
use crate::format::PropertyDecl;
use crate::ir::{self, Handle};

/// Checks that every expression's arguments come before it (the arena is in topological
/// order), that its stored type is the one [`ir::infer`] gives, that it names a node and a
/// declared property, and that every root and node output is an expression of the arena.
pub(crate) fn validate_parts(
    module: &ir::Module,
    properties: &[PropertyDecl],
    roots: &Roots,
    outputs: &[Vec<(&'static str, Handle)>],
) -> Result<(), String> {
    let n = module.exprs.len();
    let mut args = Vec::with_capacity(3);
    for (i, e) in module.exprs.iter().enumerate() {
        let mut late = None;
        args.clear();
        e.op.for_each_arg(|a| {
            if a.index() >= i {
                late = Some(a);
            } else {
                args.push(module.ty(a));
            }
        });
        if let Some(a) = late {
            return Err(format!(
                "expression {i} reads {}, which is not before it",
                a.0
            ));
        }
        match ir::infer(&e.op, &args, Some(e.ty)) {
            Ok(t) if t == e.ty => {}
            Ok(t) => {
                return Err(format!(
                    "expression {i} is stored as {}, but its op gives {t}",
                    e.ty
                ));
            }
            Err(why) => return Err(format!("expression {i} does not type: {why}")),
        }
        if e.origin.node as usize >= module.nodes.len().max(1) {
            return Err(format!(
                "expression {i} comes from node {}, which does not exist",
                e.origin.node
            ));
        }
        if let ir::Op::Property(p) = e.op {
            let Some(decl) = properties.get(p as usize) else {
                return Err(format!(
                    "expression {i} reads property {p}, which is not declared"
                ));
            };
            // As declared, or as stored (f32 for half and fixed: auto precision reads a
            // property as it is stored).
            let declared = decl.value_type();
            let stored = match declared.elem() {
                Some(crate::Elem::Half | crate::Elem::Fixed) => {
                    declared.with_elem(crate::Elem::Float)
                }
                _ => declared,
            };
            if declared != e.ty && stored != e.ty {
                return Err(format!(
                    "expression {i} reads property `{}` as {}",
                    decl.name, e.ty
                ));
            }
        }
    }
    let in_arena = |h: &Handle| h.index() < n;
    let outputs = outputs.iter().flatten().map(|(_, h)| h);
    match roots.handles().iter().chain(outputs).find(|h| !in_arena(h)) {
        Some(h) => Err(format!(
            "a root or output is expression {}, beyond the arena",
            h.0
        )),
        None => Ok(()),
    }
}
