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

/// Replays `module` into the builder that `new_builder` makes, with its root-reachable sums of
/// products factored. Returns the builder and the handle map old -> new, or `None` when no sum
/// has a factor to pull out (the common case, which then costs one scan, not a replay).
pub fn factor_sums(
    module: &Module,
    roots: &[Handle],
    new_builder: impl FnOnce() -> Builder,
) -> Option<(Builder, Vec<Handle>)> {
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
    // A partial sum or product that a bigger sum takes apart is no candidate of its own: only
    // the top of each sum is (so a chain of n additions is walked once, not n times).
    let mut inner = vec![false; module.exprs.len()];
    for (i, e) in module.exprs.iter().enumerate() {
        if live[i] && cx.is_float_sum(Handle(i as u32)) {
            let top = Handle(i as u32);
            e.op.for_each_arg(|a| {
                let sum = matches!(module.expr(a).op, Op::Binary(BinaryOp::Add, ..));
                if sum && cx.inner(a, top) {
                    inner[a.index()] = true;
                }
            });
        }
    }
    // Each sum worth factoring, with its terms, found once: the replay takes them from here.
    let mut sums: crate::ir::FastMap<usize, Vec<Vec<Handle>>> = (0..module.exprs.len())
        .filter(|&i| live[i] && !inner[i] && cx.is_float_sum(Handle(i as u32)))
        .map(|i| (i, cx.terms(Handle(i as u32))))
        .filter(|(_, terms)| worth_factoring(terms))
        .collect();
    if sums.is_empty() {
        return None;
    }
    let mut b = new_builder();
    b.module.nodes = module.nodes.clone();
    let b = &mut b;
    let mut map: Vec<Handle> = Vec::with_capacity(module.exprs.len());
    for (i, e) in module.exprs.iter().enumerate() {
        let factored = sums.remove(&i);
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
                let sum = build_sum(b, terms, 0);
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
    Some((std::mem::take(b), map))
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

/// The factor in most terms (in two at least, and never a whole term: `a + a b` stays); ties
/// go to the first factor met. Linear in the factors.
fn common_factor(terms: &[Vec<Handle>]) -> Option<Handle> {
    let mut count: crate::ir::FastMap<Handle, (usize, usize)> = Default::default();
    let mut order = 0;
    for t in terms.iter().filter(|t| t.len() > 1) {
        let mut seen: crate::ir::FastSet<Handle> = Default::default();
        // Once per term.
        for &f in t.iter().filter(|f| seen.insert(**f)) {
            let e = count.entry(f).or_insert((0, order));
            e.0 += 1;
            order += 1;
        }
    }
    count
        .into_iter()
        .filter(|(_, (n, _))| *n >= 2)
        .min_by_key(|(_, (n, first))| (std::cmp::Reverse(*n), *first))
        .map(|(f, _)| f)
}

fn worth_factoring(terms: &[Vec<Handle>]) -> bool {
    terms.len() >= 2 && common_factor(terms).is_some()
}

/// How deep factors are pulled out of factors (`a (b (c x + c y) + b z)`), and how many from
/// one sum: beyond that the rest is summed as it is, so no material can make this recurse
/// without bound or take quadratic time (each pull scans the terms).
const MAX_DEPTH: usize = 8;

/// The sum of `terms` (each a product of its factors), with common factors pulled out: the
/// factor in most terms first, then again in what is left.
fn build_sum(b: &mut Builder, terms: Vec<Vec<Handle>>, depth: usize) -> Handle {
    let mut parts = Vec::new();
    let mut rest = terms;
    while depth < MAX_DEPTH
        && parts.len() < MAX_DEPTH
        && let Some(f) = common_factor(&rest)
    {
        let (with, without): (Vec<_>, Vec<_>) = rest
            .into_iter()
            .partition(|t| t.len() > 1 && t.contains(&f));
        let reduced: Vec<Vec<Handle>> = with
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
        let inner = build_sum(b, reduced, depth + 1);
        parts.push(b.binary(BinaryOp::Multiply, f, inner));
        rest = without;
    }
    parts.extend(rest.into_iter().map(|t| product(b, &t)));
    parts
        .into_iter()
        .reduce(|x, y| b.binary(BinaryOp::Add, x, y))
        .expect("a sum has terms")
}

fn product(b: &mut Builder, factors: &[Handle]) -> Handle {
    factors
        .iter()
        .copied()
        .reduce(|x, y| b.binary(BinaryOp::Multiply, x, y))
        .expect("a term has factors")
}
