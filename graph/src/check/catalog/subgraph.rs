//! `subgraph`: a node that uses another document's graph (spec section 10). Its ports are not
//! fixed: they are the subgraph file's properties (inputs) and `subgraph.outputs` (outputs).
//! [`SUBGRAPH`] is what the catalog lists; checking a node reads its file and uses
//! [`with_ports`], one definition per distinct port list, made once for the process's life.

use super::{Category, NodeDef, OutputKind, SettingDef, SettingKind};
use crate::diag::codes;
use crate::types::Type;

pub const OP: &str = "subgraph";

/// The setting that names the subgraph's file, relative to the using file.
pub const GRAPH: &str = "graph";

pub static SUBGRAPH: NodeDef = NodeDef {
    op: OP,
    category: Category::Graph,
    doc: "Uses the subgraph document `graph` (a path relative to this file): its properties are \
          this node's inputs (open ones take the property's default), its `subgraph.outputs` \
          this node's outputs. It compiles inline, as if its nodes were written here.",
    inputs: &[],
    outputs: &[],
    settings: &[SettingDef {
        name: GRAPH,
        kind: SettingKind::Text,
        required: true,
        default: None,
    }],
    float_only: false,
    output: OutputKind::None,
    // Checking inlines a subgraph node (check/subgraph.rs); its lowering is never called.
    lower: |ctx| {
        Err(ctx.error(
            codes::INTERNAL,
            "",
            "internal compiler error: a subgraph node reached the catalog's lowering",
        ))
    },
};

pub(super) const DEFS: &[&NodeDef] = &[&SUBGRAPH];

/// Whether `def` is a subgraph node's: the catalog's, or one with its file's ports.
pub fn is_subgraph(def: &NodeDef) -> bool {
    def.op == OP
}

/// The definition of a subgraph node whose file has these inputs (name and type; every one
/// optional: an open input takes the property's default) and outputs (typed by the subgraph).
pub fn with_ports(inputs: &[(String, Type)], outputs: &[String]) -> &'static NodeDef {
    let inputs: Vec<(String, Type, bool)> =
        inputs.iter().map(|(n, t)| (n.clone(), *t, false)).collect();
    let outputs: Vec<(String, Option<Type>)> = outputs.iter().map(|n| (n.clone(), None)).collect();
    super::with_ports(&SUBGRAPH, &inputs, &outputs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_definition_per_port_list() {
        let ins = [("albedo".to_owned(), Type::FLOAT3)];
        let outs = ["lit".to_owned()];
        let a = with_ports(&ins, &outs);
        let b = with_ports(&ins, &outs);
        assert!(std::ptr::eq(a, b));
        assert!(is_subgraph(a));
        assert_eq!(a.inputs[0].name, "albedo");
        assert_eq!(a.outputs[0].name, "lit");
        let c = with_ports(&ins, &["mask".to_owned()]);
        assert!(!std::ptr::eq(a, c));
    }
}
