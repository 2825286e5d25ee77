//! A sample of the random well-typed graphs of `codegen/tests/random_graphs.rs` (its generator,
//! included with `#[path]`) runs as GPU probes: the surface colour and alpha of the generated
//! WGSL in a one-pixel render (`Renderer::probe_color`), all-float, against the reference
//! evaluator emulating f32 at the same point.
//!
//! The bound per component is 2e-3 * max(1, |value|) (about four f16 units: Vulkan allows sin
//! and cos an absolute error of 2^-11 and other built-ins a few ulp, which lavapipe's
//! approximations use), plus 4x the change that f16-sized perturbations of every leaf (inputs,
//! property values, float literals) make in the reference. Points where those perturbations
//! move the colour by more than 1% are ill-conditioned and skipped, as are non-finite points,
//! points where a sin or cos argument lies beyond 1e4 (`huge_trig_argument`),
//! graphs that take derivatives (zero at a reference point, real on the probe's triangle) and
//! graphs without a surface output; skipped points are counted and may not outnumber the checked
//! ones.
//!
//! Needs a GPU adapter (lavapipe: `apt-get install mesa-vulkan-drivers`).

mod common;
#[path = "../../codegen/tests/generator/mod.rs"]
mod generator;

use generator::{document, oracle_probes, perturbed, plan};
use matgraph_codegen::{Options, Precision};
use matgraph_graph::Material;
use matgraph_graph::eval::Emulation;
use matgraph_graph::ir::{Op, UnaryOp};
use matgraph_preview::Renderer;
use matgraph_reference::{Probe, probe_color, probe_values};
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::TestRunner;
use std::collections::BTreeMap;

/// Graphs drawn (each at two probe points; one pipeline per point).
const GRAPHS: usize = 64;

fn uses_derivatives(m: &Material) -> bool {
    m.module().exprs.iter().any(|e| {
        matches!(
            e.op,
            Op::Unary(UnaryOp::Dpdx | UnaryOp::Dpdy | UnaryOp::Fwidth, _)
        )
    })
}

/// Vulkan bounds the error of sin and cos only for arguments in [-pi, pi]; far beyond (a guarded
/// rsqrt of 0 is 9.2e18) an implementation may return anything in [-1, 1] (lavapipe gives 1 for
/// cos(9.2e18), the reference 0.0118), and f16-sized perturbations of the leaves cannot show
/// it, as the argument absorbs them. Points with a sin or cos argument beyond 1e4 are skipped.
fn huge_trig_argument(m: &Material, probe: &Probe, emulation: Emulation) -> bool {
    let values = probe_values(m, probe, &[], emulation).expect("reference probe");
    m.module().exprs.iter().any(|e| match e.op {
        Op::Unary(UnaryOp::Sin | UnaryOp::Cos, arg) => {
            values[arg.index()].as_slice().iter().any(|x| x.abs() > 1e4)
        }
        _ => false,
    })
}

/// One probe point of one material: checked (the share of its bound the largest difference
/// used, and the failure if any), or skipped with a reason.
enum Point {
    Checked(f64, Option<String>),
    Skipped(&'static str),
}

/// The GPU (compiled with `options`) against the reference emulating `reference` at `probe`.
fn check_point(
    r: &mut Renderer,
    m: &Material,
    options: &Options,
    probe: &Probe,
    reference: Emulation,
) -> Point {
    let want = probe_color(m, probe, reference).expect("reference probe");
    if want.iter().any(|x| !x.is_finite() || x.abs() > 1e30) {
        return Point::Skipped("non-finite");
    }
    let signs: [&dyn Fn(usize) -> f64; 3] = [&|_| 1.0, &|_| -1.0, &|k| {
        if k % 2 == 0 { 1.0 } else { -1.0 }
    }];
    let mut delta = [0.0f64; 4];
    for s in signs {
        let (pm, pp) = perturbed(m, probe, s);
        let v = probe_color(&pm, &pp, reference).expect("reference probe");
        for c in 0..4 {
            delta[c] = delta[c].max((v[c] - want[c]).abs());
        }
    }
    let scale = |x: f64| x.abs().max(1.0);
    if (0..4).any(|c| delta[c].is_nan() || delta[c] > 0.01 * scale(want[c])) {
        return Point::Skipped("ill-conditioned");
    }
    if huge_trig_argument(m, probe, reference) {
        return Point::Skipped("sin or cos of a huge argument");
    }
    let got = r
        .probe_color(m, options, probe)
        .unwrap_or_else(|e| panic!("{e}"));
    let mut worst = 0.0f64;
    for c in 0..4 {
        let tol = 2e-3 * scale(want[c]) + 4.0 * delta[c];
        let d = (got[c] - want[c]).abs();
        worst = worst.max(d / tol);
        if d.is_nan() || d > tol {
            return Point::Checked(
                worst,
                Some(format!(
                    "component {c}: gpu {got:?}, reference {want:?} (bound {tol:e}); probe \
                     {probe:?}"
                )),
            );
        }
    }
    Point::Checked(worst, None)
}

#[test]
fn random_graphs_on_the_gpu_agree_with_the_reference() {
    let Some(mut r) = common::renderer() else {
        return;
    };
    let options = Options {
        shader_f16: false,
        precision: Precision::AllFloat,
        ..Default::default()
    };
    let emulation = Emulation::of(Precision::AllFloat, false);
    let mut runner = TestRunner::deterministic();
    let strategy = plan();
    let (mut checked, mut varying) = (0, 0);
    let mut skipped: BTreeMap<&str, usize> = BTreeMap::new();
    let mut failures = Vec::new();
    let mut worst = 0.0f64;
    let points = oracle_probes().len();
    // GRAPHS graphs, and more (up to twice as many) while fewer than GRAPHS points were checked:
    // the catalog's settings shape the deterministic stream, so a catalog change (a new setting
    // value) can leave a fixed number of graphs a few points short.
    let mut drawn = 0;
    // Graphs the compiler rejects (the generator draws settings blindly: a textured term with
    // `"evaluate": "vertex"` is E0206) have no points to probe: counted apart from the skips.
    let mut rejected = 0;
    while drawn < GRAPHS || (checked < GRAPHS && drawn < 2 * GRAPHS) {
        drawn += 1;
        let text = document(&strategy.new_tree(&mut runner).unwrap().current());
        let (built, _) = matgraph_codegen::build(&text, &options);
        let Some((m, _)) = built else {
            rejected += 1;
            continue;
        };
        let Some(surface) = m.roots().surface else {
            *skipped.entry("no surface output").or_default() += points;
            continue;
        };
        if uses_derivatives(&m) {
            *skipped.entry("derivatives").or_default() += points;
            continue;
        }
        for probe in oracle_probes() {
            match check_point(&mut r, &m, &options, &probe, emulation) {
                Point::Skipped(why) => *skipped.entry(why).or_default() += 1,
                Point::Checked(ratio, failure) => {
                    checked += 1;
                    // Not a folded constant: the colour depends on the point.
                    if m.module().literal(surface.color).is_none() {
                        varying += 1;
                    }
                    worst = worst.max(ratio);
                    if let Some(f) = failure {
                        failures.push(format!("{f}\n{text}"));
                    }
                }
            }
        }
    }
    let skips: usize = skipped.values().sum();
    eprintln!(
        "{checked} GPU probe points checked ({varying} with a colour that is no constant), \
         {skips} skipped {skipped:?}, {rejected} of {drawn} graphs rejected; the largest \
         difference used {:.3}% of its bound",
        worst * 100.0
    );
    assert!(
        rejected * 3 <= drawn,
        "{rejected} of {drawn} graphs rejected: the generator has drifted from the catalog"
    );
    assert!(
        failures.is_empty(),
        "{} probes disagree; the first:\n{}",
        failures.len(),
        failures[0]
    );
    assert!(checked >= GRAPHS, "only {checked} probes checked");
    assert!(
        varying * 2 >= checked,
        "too few non-constant colours: {varying}"
    );
    assert!(
        skips <= checked,
        "more points skipped than checked: {skipped:?}"
    );
}

/// The comparison can fail: strict mode clamps fixed values to [-2, 2], the all-float GPU does not.
#[test]
fn the_gpu_probe_comparison_catches_a_semantic_difference() {
    let Some(mut r) = common::renderer() else {
        return;
    };
    let options = Options {
        shader_f16: false,
        precision: Precision::AllFloat,
        ..Default::default()
    };
    let doc = r#"{"matgraph":1,"properties":{"k":{"type":"fixed","default":1.5}},"nodes":{
        "m":{"op":"multiply","in":{"a":"@k","b":3}},
        "out":{"op":"surface_output","lighting":"unlit","in":{"albedo":"m"}}}}"#;
    let (built, d) = matgraph_codegen::build(doc, &options);
    let m = built
        .unwrap_or_else(|| panic!("{}", d.render("test.json", doc)))
        .0;
    let probe = &oracle_probes()[0];
    let strict = Emulation::of(Precision::Strict, false);
    assert!(matches!(
        check_point(&mut r, &m, &options, probe, strict),
        Point::Checked(_, Some(_))
    ));
    let all_float = Emulation::of(Precision::AllFloat, false);
    assert!(matches!(
        check_point(&mut r, &m, &options, probe, all_float),
        Point::Checked(_, None)
    ));
}
