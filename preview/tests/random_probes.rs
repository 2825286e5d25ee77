//! A sample of the random well-typed graphs of `codegen/tests/random_graphs.rs` (its generator,
//! included with `#[path]`) runs as GPU probes: the surface colour and alpha of the generated
//! WGSL in a one-pixel render (`Renderer::probe_points`), in every precision mode (declared,
//! all-float, strict; with shader-f16 where the adapter has it), against the exact (f64) value
//! of the graph at the same point, within the mode's bound (`generator::expected`: per live
//! expression its precision's unit, f32 2^-24, f16 2^-11, fixed's half step 1/512, four units for
//! the GPU's built-ins and 2^-11 absolute for sin and cos, which is what Vulkan allows; plus four
//! times what perturbing every leaf by the mode's unit changes in the reference).
//!
//! Skipped, counted per mode, and never more than the checked points: graphs that take
//! derivatives (zero at a reference point, real on the probe's triangle), graphs without a
//! surface output, points where a sin or cos argument lies beyond 1e4 (`huge_trig_argument`),
//! and the points the bound cannot describe (`generator::expected`: out of range, below a
//! precision's normal range, a fixed value the strict mode clamps, ill-conditioned).
//!
//! Needs a GPU adapter (lavapipe: `apt-get install mesa-vulkan-drivers`).

mod common;
#[path = "../../codegen/tests/generator/mod.rs"]
mod generator;

use generator::{document, oracle_probes, plan};
use matgraph_codegen::{Options, Precision};
use matgraph_graph::Material;
use matgraph_graph::eval::Emulation;
use matgraph_graph::ir::{Op, UnaryOp};
use matgraph_preview::{Renderer, probe};
use matgraph_reference::{Probe, probe_values};
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::TestRunner;
use std::collections::BTreeMap;

/// Graphs drawn per mode (each at two probe points; one pipeline per graph and mode).
const GRAPHS: usize = 48;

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

/// How the graphs fared in one mode.
#[derive(Default, Debug)]
struct Tally {
    checked: usize,
    varying: usize,
    skipped: BTreeMap<&'static str, usize>,
    failures: Vec<String>,
    /// The largest share of its bound a difference used.
    worst: f64,
}

/// The generated WGSL of `m` in `mode` on the GPU at every probe point against the exact value
/// within the mode's bound (`generator::expected`); `wrong`: the GPU renders the material with
/// every float constant off by that factor instead (the can-fail control).
fn check_mode(
    r: &mut Renderer,
    text: &str,
    m: &Material,
    mode: (Precision, bool),
    wrong: Option<f64>,
    tally: &mut Tally,
) {
    let Some(surface) = m.roots().surface else {
        *tally.skipped.entry("no surface output").or_default() += oracle_probes().len();
        return;
    };
    if uses_derivatives(m) {
        *tally.skipped.entry("derivatives").or_default() += oracle_probes().len();
        return;
    }
    let options = Options {
        shader_f16: mode.1,
        precision: mode.0,
        ..Default::default()
    };
    let outputs = [surface.color, surface.alpha];
    let mut points: Vec<(Probe, generator::Expected)> = Vec::new();
    for probe in oracle_probes() {
        if huge_trig_argument(m, &probe, Emulation::EXACT) {
            *tally
                .skipped
                .entry("sin or cos of a huge argument")
                .or_default() += 1;
            continue;
        }
        match generator::expected(m, &probe, &outputs, mode, true) {
            Ok(want) => points.push((probe, want)),
            Err(why) => *tally.skipped.entry(why).or_default() += 1,
        }
    }
    if points.is_empty() {
        return;
    }
    let (rendered, probes): (Material, Vec<Probe>) = match wrong {
        Some(k) => {
            let probes = points
                .iter()
                .map(|(p, _)| generator::scaled_constants(m, p, k).1)
                .collect();
            (generator::scaled_constants(m, &points[0].0, k).0, probes)
        }
        None => (m.clone(), points.iter().map(|(p, _)| p.clone()).collect()),
    };
    let gpu = r
        .probe_points(&rendered, &options, &probes, probe::Target::Color)
        .unwrap_or_else(|e| panic!("{e}\n{text}"));
    for ((probe, want), got) in points.iter().zip(&gpu) {
        tally.checked += 1;
        if m.module().literal(surface.color).is_none() {
            tally.varying += 1;
        }
        tally.worst = tally.worst.max(want.share(got));
        if let Some(miss) = want.first_miss(got) {
            tally
                .failures
                .push(format!("{miss}; probe {probe:?}\n{text}"));
        }
    }
}

fn mode_name((precision, f16): (Precision, bool)) -> String {
    format!("{precision:?}{}", if f16 { " f16" } else { "" })
}

/// The modes this adapter runs: the shader-f16 ones only where it has shader-f16.
fn modes(r: &Renderer) -> Vec<(Precision, bool)> {
    let f16 = r.shader_f16();
    generator::MODES
        .into_iter()
        .filter(|m| f16 || !m.1)
        .collect()
}

#[test]
fn random_graphs_on_the_gpu_agree_with_the_exact_value_in_every_mode() {
    let Some(mut r) = common::renderer() else {
        return;
    };
    let modes = modes(&r);
    let mut runner = TestRunner::deterministic();
    let strategy = plan();
    let mut tallies: BTreeMap<String, Tally> = BTreeMap::new();
    // GRAPHS graphs, and more (up to twice as many) while fewer than 40 points were checked in
    // a mode: the catalog's settings shape the deterministic stream, so a catalog change (a
    // new setting value) can leave a fixed number of graphs a few points short.
    let (mut drawn, mut rejected) = (0, 0);
    let fewest = |t: &BTreeMap<String, Tally>| {
        modes
            .iter()
            .map(|m| t.get(&mode_name(*m)).map_or(0, |t| t.checked))
            .min()
            .unwrap_or(0)
    };
    while drawn < GRAPHS || (fewest(&tallies) < 40 && drawn < 2 * GRAPHS) {
        drawn += 1;
        let text = document(&strategy.new_tree(&mut runner).unwrap().current());
        // Graphs the compiler rejects (the generator draws settings blindly: a textured term
        // with `"evaluate": "vertex"` is E0206) have no points to probe.
        let (Some(m), _) = matgraph_graph::compile(&text) else {
            rejected += 1;
            continue;
        };
        for &mode in &modes {
            let tally = tallies.entry(mode_name(mode)).or_default();
            check_mode(&mut r, &text, &m, mode, None, tally);
        }
    }
    for (mode, t) in &tallies {
        eprintln!(
            "{mode}: {} GPU probe points checked ({} with a colour that is no constant), \
             skipped {:?}; the largest difference used {:.1}% of its bound",
            t.checked,
            t.varying,
            t.skipped,
            t.worst * 100.0
        );
    }
    eprintln!("{rejected} of {drawn} graphs rejected");
    assert!(
        rejected * 3 <= drawn,
        "{rejected} of {drawn} graphs rejected: the generator has drifted from the catalog"
    );
    for (mode, t) in &tallies {
        assert!(
            t.failures.is_empty(),
            "{mode}: {} probes disagree with the exact value; the first:\n{}",
            t.failures.len(),
            t.failures[0]
        );
        // The strict modes skip the graphs whose fixed values leave [-2, 2].
        assert!(t.checked >= 40, "{mode}: only {} probes checked", t.checked);
        assert!(
            t.varying * 2 >= t.checked,
            "{mode}: too few non-constant colours: {}",
            t.varying
        );
        // Points the bound cannot describe; whole graphs (derivatives, no surface) and the
        // strict clamp (a change of value by design, not rounding) apart.
        let skips: usize = t
            .skipped
            .iter()
            .filter(|(why, _)| {
                !matches!(
                    **why,
                    "derivatives" | "no surface output" | "fixed outside [-2, 2]"
                )
            })
            .map(|(_, n)| n)
            .sum();
        assert!(
            skips <= t.checked,
            "{mode}: more points skipped than checked: {:?}",
            t.skipped
        );
    }
}

/// The comparison can fail: the GPU rendering the graphs with every float constant 5% off is
/// caught in every mode, against the exact value of the graphs as written.
#[test]
fn the_gpu_comparison_catches_a_perturbed_value_in_every_mode() {
    let Some(mut r) = common::renderer() else {
        return;
    };
    let mut runner = TestRunner::deterministic();
    let strategy = plan();
    let materials: Vec<(String, Material)> = (0..16)
        .filter_map(|_| {
            let text = document(&strategy.new_tree(&mut runner).unwrap().current());
            let (m, _) = matgraph_graph::compile(&text);
            m.map(|m| (text, m))
        })
        .collect();
    for mode in modes(&r) {
        let mut tally = Tally::default();
        for (text, m) in &materials {
            check_mode(&mut r, text, m, mode, Some(0.05), &mut tally);
        }
        assert!(
            tally.failures.len() * 4 >= tally.checked && tally.checked > 0,
            "{}: only {} of {} points with 5% wrong constants fail",
            mode_name(mode),
            tally.failures.len(),
            tally.checked
        );
    }
}
