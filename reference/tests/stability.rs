//! Stability where methods fail (spec section 9), on the reference evaluator: every point of
//! every sweep (`stability/sweeps.rs`) evaluates finite, follows its method's definition to the
//! precision's rounding (relative where values are small), and stays within the method's
//! documented error of the exact value where the point is on the method's domain
//! (`sweeps::check`). `preview/tests/stability.rs` runs the same points on the GPU.
//!
//! `cargo test -p matgraph-reference --test stability -- --nocapture` prints the measured
//! worst error of each sweep (the figures in `docs/methods.md`).

#[path = "stability/sweeps.rs"]
mod sweeps;

use matgraph_graph::eval::{Emulation, Precision};
use matgraph_graph::{Material, compile};
use matgraph_reference::{self as reference, Probe};
use sweeps::{Check, Sweep, Target, sweeps};

fn material(text: &str) -> Material {
    let (m, d) = compile(text);
    m.unwrap_or_else(|| panic!("{}", d.render("sweep.json", text)))
}

/// The reference's value at one point, emulating `precision` (and the sweep's f16).
pub fn evaluate(m: &Material, sweep: &Sweep, precision: Precision, probe: &Probe) -> Vec<f64> {
    let emu = Emulation::of(precision, sweep.f16);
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
        let (mut measured, mut used) = (0.0f64, 0.0f64);
        for p in &sweep.points {
            points += 1;
            let v = evaluate(&m, &sweep, sweep.precision, &p.probe);
            let at = format!("{} at {}", sweep.name, p.label);
            if let Err(e) = sweeps::check(p, &v) {
                failures.push(format!("{at}: {e}"));
                continue;
            }
            if p.bound.is_some() {
                let scale = p.exact.iter().fold(1.0f64, |m, x| m.max(x.abs()));
                measured = measured.max(sweeps::worst(&v, &p.exact) / scale);
            }
            if let Check::Value(want) = &p.check {
                used = used.max(sweeps::worst(&v, want) / p.tolerance);
            }
            if let Some(twin) = &twin {
                let w = evaluate(twin, &sweep, sweep.precision, &p.probe);
                if sweeps::worst(&v, &w) > p.tolerance {
                    failures.push(format!("{at}: {v:?}, but the exact variant gives {w:?}"));
                }
            }
        }
        table.push(format!(
            "{:<90} {:>4} points, worst error where bounded {measured:.3e} (relative above 1), \
             {:.1}% of the rounding tolerance used",
            sweep.name,
            sweep.points.len(),
            used * 100.0
        ));
    }
    eprintln!("{}", table.join("\n"));
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(points > 1000, "only {points} points");
}

/// No tolerance is a bound that a wrong value passes for free: each is at most a fiftieth of
/// its value's range (1 for terms in [0, 1], else the value's magnitude).
#[test]
fn every_tolerance_is_small_against_its_value() {
    let mut wide = Vec::new();
    for sweep in sweeps() {
        for p in &sweep.points {
            let share = sweeps::tolerance_share(p);
            if share > 0.02 {
                wide.push(format!(
                    "{} at {}: {share:.3} of the range",
                    sweep.name, p.label
                ));
            }
        }
    }
    assert!(wide.is_empty(), "{}", wide.join("\n"));
}

/// The checks can fail: per sweep, a deliberately wrong method (`sweeps::wrong`: an exponent
/// off by one, a normalize without its guard, Schlick with a fourth power, an unpack without
/// x 2 - 1, another pow method, strict without its clamp) evaluated at the sweep's points fails
/// `sweeps::check` at one point at least.
#[test]
fn a_wrong_method_fails_every_sweep() {
    let mut passed = Vec::new();
    for sweep in sweeps() {
        let (doc, precision) = sweeps::wrong(&sweep);
        let m = material(&doc);
        let caught = sweep
            .points
            .iter()
            .filter(|p| sweeps::check(p, &evaluate(&m, &sweep, precision, &p.probe)).is_err())
            .count();
        if caught == 0 {
            passed.push(sweep.name.clone());
        }
    }
    assert!(
        passed.is_empty(),
        "a wrong method passes these sweeps:\n{}",
        passed.join("\n")
    );
}

/// And each kind of check fails: a value off by more than its tolerance, a value outside its
/// range, a vector neither zero nor along its direction, one beyond the documented bound, and a
/// NaN.
#[test]
fn each_check_can_fail() {
    let p = |check: Check, bound: Option<f64>| sweeps::Point {
        label: String::new(),
        probe: Probe::default(),
        check,
        exact: vec![0.5, 0.0],
        bound,
        tolerance: 1e-6,
    };
    let value = p(Check::Value(vec![0.5, 0.0]), None);
    assert!(sweeps::check(&value, &[0.5, 0.0]).is_ok());
    assert!(sweeps::check(&value, &[0.5, 1e-5]).is_err());
    assert!(sweeps::check(&value, &[f64::NAN, 0.0]).is_err());
    let within = p(Check::Within(vec![(0.0, 1.0), (0.0, 1.0)]), None);
    assert!(sweeps::check(&within, &[0.3, 1.0]).is_ok());
    assert!(sweeps::check(&within, &[0.3, 1.01]).is_err());
    let along = p(Check::ZeroOrAlong(vec![0.6, 0.8]), None);
    assert!(sweeps::check(&along, &[0.0, 0.0]).is_ok());
    assert!(sweeps::check(&along, &[0.3, 0.4]).is_ok());
    assert!(sweeps::check(&along, &[0.4, 0.3]).is_err());
    assert!(sweeps::check(&along, &[-0.3, -0.4]).is_err());
    assert!(sweeps::check(&along, &[0.9, 1.2]).is_err());
    let bounded = p(Check::Within(vec![(0.0, 1.0), (0.0, 1.0)]), Some(0.1));
    assert!(sweeps::check(&bounded, &[0.55, 0.05]).is_ok());
    assert!(sweeps::check(&bounded, &[0.7, 0.0]).is_err());
}

/// Schlick's pow is held to its own bound, not to exp2's: at n = 32 it exceeds exp2's.
#[test]
fn a_method_outside_its_bound_is_caught() {
    let sweep = sweeps()
        .into_iter()
        .find(|s| s.name == "pow schlick float")
        .expect("the Schlick sweep");
    let m = material(&sweep.document);
    let beyond = sweep.points.iter().any(|p| {
        let v = evaluate(&m, &sweep, sweep.precision, &p.probe);
        p.bound.is_some() && sweeps::worst(&v, &p.exact) > sweeps::pow_bound("exp2", 32.0)
    });
    assert!(
        beyond,
        "Schlick's pow should exceed exp2's bound at n = 32 somewhere"
    );
}
