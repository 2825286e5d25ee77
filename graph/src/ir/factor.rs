//! Sums of products factored, once the whole material is built: `a b + a c` becomes `a (b + c)`
//! where the products and partial sums are used by nothing else, so the rewrite computes
//! nothing twice and saves a multiply per term that shares the factor (the Lambert and Phong
//! nodes' I_in * k_d * N.L + I_in * k_s * spec is I_in (k_d N.L + k_s spec), as one writes it
//! by hand). It is exact in real arithmetic; in f32 the sum's rounding differs by an ulp or
//! two. Only float values: a `fixed` product is quantised where it is computed (the strict
//! mode), and regrouping would move the quantisation; half keeps its precision's rounding.
//!
//! The pass replays the module through a [`Builder`] (so hash-consing, folding and the value
//! facts apply to what it writes) and returns, per expression of the old module, the one that
//! holds its value in the new.

use crate::ir::lower::Builder;
use crate::ir::{BinaryOp, Handle, Module, Op, Origin};
use crate::types::Elem;

/// Replays `module` into `b` with its root-reachable sums of products factored. Returns the
/// handle map old -> new.
pub fn factor_sums(module: &Module, roots: &[Handle], b: &mut Builder) -> Vec<Handle> {
    let live = module.reachable(roots.iter().copied());
    // Uses by live expressions (a root counts as a use too, so a root is never folded away).
    let mut uses = vec![0u32; module.exprs.len()];
    for (i, e) in module.exprs.iter().enumerate() {
        if live[i] {
            e.op.for_each_arg(|a| uses[a.index()] += 1);
        }
    }
    for r in roots {
        uses[r.index()] += 1;
    }
    let cx = Sums {
        module,
        uses: &uses,
    };
    let mut map: Vec<Handle> = Vec::with_capacity(module.exprs.len());
    for (i, e) in module.exprs.iter().enumerate() {
        let h = Handle(i as u32);
        let factored = (live[i] && cx.is_float_sum(h))
            .then(|| cx.terms(h))
            .filter(|terms| worth_factoring(terms));
        let new = match factored {
            Some(terms) => {
                // What the rewrite writes is the node's intermediates; the sum keeps the name.
                b.set_origin(Origin {
                    port: None,
                    ..e.origin
                });
                let terms: Vec<Vec<Handle>> = terms
                    .iter()
                    .map(|t| t.iter().map(|f| map[f.index()]).collect())
                    .collect();
                let sum = build_sum(b, terms);
                b.name_like(sum, e.origin);
                sum
            }
            None => {
                b.set_origin(e.origin);
                let mut op = e.op.clone();
                op.map_args(|a| map[a.index()]);
                b.add(op, Some(e.ty))
            }
        };
        map.push(new);
    }
    map
}

struct Sums<'m> {
    module: &'m Module,
    uses: &'m [u32],
}

impl Sums<'_> {
    fn is_float_sum(&self, h: Handle) -> bool {
        let e = self.module.expr(h);
        matches!(e.op, Op::Binary(BinaryOp::Add, ..)) && e.ty.elem() == Some(Elem::Float)
    }

    /// Whether `h` can be taken apart into its parts: used once, of the sum's type.
    fn inner(&self, h: Handle, like: Handle) -> bool {
        self.uses[h.index()] == 1 && self.module.ty(h) == self.module.ty(like)
    }

    /// The terms of the sum `h`, through partial sums used only by it; each term as its
    /// factors, through products used only by it.
    fn terms(&self, h: Handle) -> Vec<Vec<Handle>> {
        let mut terms = Vec::new();
        let mut stack = vec![h];
        while let Some(t) = stack.pop() {
            match self.module.expr(t).op {
                Op::Binary(BinaryOp::Add, x, y) if t == h || self.inner(t, h) => {
                    // Popped in order: x's terms first.
                    stack.push(y);
                    stack.push(x);
                }
                _ => terms.push(self.factors(t, h)),
            }
        }
        terms
    }

    fn factors(&self, t: Handle, like: Handle) -> Vec<Handle> {
        let mut factors = Vec::new();
        let mut stack = vec![t];
        while let Some(f) = stack.pop() {
            match self.module.expr(f).op {
                Op::Binary(BinaryOp::Multiply, x, y) if self.inner(f, like) => {
                    stack.push(y);
                    stack.push(x);
                }
                _ => factors.push(f),
            }
        }
        factors
    }
}

/// The factor in most terms (in two at least, and never a whole term: `a + a b` stays), and
/// the terms it is in; ties go to the first factor met.
fn common_factor(terms: &[Vec<Handle>]) -> Option<Handle> {
    let mut best: Option<(Handle, usize)> = None;
    for t in terms {
        for &f in t {
            let n = terms
                .iter()
                .filter(|u| u.len() > 1 && u.contains(&f))
                .count();
            if n >= 2 && best.is_none_or(|(_, m)| n > m) {
                best = Some((f, n));
            }
        }
    }
    best.map(|(f, _)| f)
}

fn worth_factoring(terms: &[Vec<Handle>]) -> bool {
    terms.len() >= 2 && common_factor(terms).is_some()
}

/// The sum of `terms` (each a product of its factors), with common factors pulled out.
fn build_sum(b: &mut Builder, terms: Vec<Vec<Handle>>) -> Handle {
    let Some(f) = common_factor(&terms) else {
        let products: Vec<Handle> = terms.into_iter().map(|t| product(b, &t)).collect();
        return products
            .into_iter()
            .reduce(|x, y| b.binary(BinaryOp::Add, x, y))
            .expect("a sum has terms");
    };
    let (with, without): (Vec<_>, Vec<_>) = terms
        .into_iter()
        .partition(|t| t.len() > 1 && t.contains(&f));
    let rest: Vec<Vec<Handle>> = with
        .into_iter()
        .map(|mut t| {
            let at = t
                .iter()
                .position(|x| *x == f)
                .expect("the factor is in the term");
            t.remove(at);
            t
        })
        .collect();
    let inner = build_sum(b, rest);
    let factored = b.binary(BinaryOp::Multiply, f, inner);
    if without.is_empty() {
        factored
    } else {
        let others = build_sum(b, without);
        b.binary(BinaryOp::Add, factored, others)
    }
}

fn product(b: &mut Builder, factors: &[Handle]) -> Handle {
    factors
        .iter()
        .copied()
        .reduce(|x, y| b.binary(BinaryOp::Multiply, x, y))
        .expect("a term has factors")
}
