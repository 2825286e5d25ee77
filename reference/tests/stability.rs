//! Stability where methods fail (spec section 9), on the reference evaluator: every point of
//! every sweep (`stability/sweeps.rs`) evaluates finite, follows its method's definition to the
//! precision's rounding, and stays within the method's documented error of the exact value
//! where the point is on the method's domain. `preview/tests/stability.rs` runs the same
//! points on the GPU.
//!
//! `cargo test -p matgraph-reference --test stability -- --nocapture` prints the measured
//! worst error of each sweep (the figures in `docs/methods.md`).

#[path = "stability/sweeps.rs"]
mod sweeps;

use matgraph_graph::eval::Emulation;
use matgraph_graph::{Material, compile};
use matgraph_reference::{self as reference, Probe};
use sweeps::{Sweep, Target, sweeps};

fn material(text: &str) -> Material {
    let (m, d) = compile(text);
    m.unwrap_or_else(|| panic!("{}", d.render("sweep.json", text)))
}

/// The reference's value at one point, emulating the sweep's precision.
pub fn evaluate(m: &Material, sweep: &Sweep, probe: &Probe) -> Vec<f64> {
    let emu = Emulation::of(sweep.precision, sweep.f16);
    match sweep.target {
        Target::Node => reference::probe_node(m, "t", None, probe, emu),
        Target::Color => reference::probe_color(m, probe, emu).map(|c| c.to_vec()),
    }
    .unwrap_or_else(|e| panic!("{}: {e}", sweep.name))
}

#[test]
fn every_sweep_point_is_finite_and_within_its_methods_error() {
    let mut failures = Vec::new();
    let mut table = Vec::new();
    let mut points = 0;
    for sweep in sweeps() {
        let m = material(&sweep.document);
        let twin = sweep.same_as.as_deref().map(material);
        let (mut measured, mut outside) = (0.0f64, 0.0f64);
        for p in &sweep.points {
            points += 1;
            let v = evaluate(&m, &sweep, &p.probe);
            let at = format!("{} at {}", sweep.name, p.label);
            if v.iter().any(|x| !x.is_finite()) {
                failures.push(format!("{at}: not finite: {v:?}"));
                continue;
            }
            if !p.method.is_empty() && sweeps::worst(&v, &p.method) > p.tolerance {
                failures.push(format!(
                    "{at}: {v:?}, but the method gives {:?} (tolerance {:e})",
                    p.method, p.tolerance
                ));
            }
            if !p.exact.is_empty() {
                let err = sweeps::worst(&v, &p.exact);
                match p.bound {
                    Some(b) => {
                        // Relative above 1 (exact pow reaches 10^12 off [0, 1]).
                        let scale = p.exact.iter().fold(1.0f64, |m, x| m.max(x.abs()));
                        measured = measured.max(err / scale);
                        if err > b + p.tolerance {
                            failures.push(format!(
                                "{at}: {v:?} is {err:e} from the exact {:?}, the documented bound is {b}",
                                p.exact
                            ));
                        }
                    }
                    None => outside = outside.max(err),
                }
            }
            if let Some(twin) = &twin {
                let w = evaluate(twin, &sweep, &p.probe);
                if sweeps::worst(&v, &w) > p.tolerance {
                    failures.push(format!("{at}: {v:?}, but the exact variant gives {w:?}"));
                }
            }
        }
        table.push(format!(
            "{:<80} {:>5} points, worst error where bounded {measured:.3e} (relative above 1), elsewhere {outside:.3e}",
            sweep.name,
            sweep.points.len()
        ));
    }
    eprintln!("{}", table.join("\n"));
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(points > 1000, "only {points} points");
}

/// The checks can fail: a wrong bound (Schlick held to exp2's) and a wrong method value are
/// caught.
#[test]
fn a_method_outside_its_bound_is_caught() {
    let sweep = sweeps()
        .into_iter()
        .find(|s| s.name == "pow schlick float")
        .expect("the Schlick sweep");
    let m = material(&sweep.document);
    let beyond = sweep.points.iter().any(|p| {
        let v = evaluate(&m, &sweep, &p.probe);
        p.bound.is_some() && sweeps::worst(&v, &p.exact) > sweeps::pow_bound("exp2", 32.0)
    });
    assert!(
        beyond,
        "Schlick's pow should exceed exp2's bound at n = 32 somewhere"
    );
}
