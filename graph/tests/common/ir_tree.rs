//! What a material computes, as the expression trees of its roots: the arena's order and the
//! names aside, so that two materials that compute the same compare equal (a subgraph inlined
//! against its nodes written in place, a selection converted to a subgraph against before).

use matgraph_graph::{Handle, Material};
use std::collections::HashMap;

pub fn computes(m: &Material) -> Vec<String> {
    fn tree(m: &Material, h: Handle, memo: &mut HashMap<Handle, String>) -> String {
        if let Some(s) = memo.get(&h) {
            return s.clone();
        }
        let e = m.module().expr(h);
        let mut args = Vec::new();
        e.op.for_each_arg(|a| args.push(a));
        let inner: Vec<String> = args.into_iter().map(|a| tree(m, a, memo)).collect();
        // The arguments by their trees, not their places in the arena.
        let mut op = format!("{:?}", e.op);
        while let Some(at) = op.find("Handle(") {
            let end = op[at..].find(')').map_or(op.len(), |e| at + e + 1);
            op.replace_range(at..end, "#");
        }
        let s = format!("{op}{}[{}]", e.ty, inner.join(", "));
        memo.insert(h, s.clone());
        s
    }
    let mut memo = HashMap::new();
    m.roots()
        .handles()
        .into_iter()
        .map(|h| tree(m, h, &mut memo))
        .collect()
}
