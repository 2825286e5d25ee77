//! Stability where methods fail (spec section 9), on the GPU: every point of every sweep
//! (`reference/tests/stability/sweeps.rs`) rendered as a probe and read back as floats
//! (`Rgba32Float`) passes `sweeps::check` (finite, the method's definition to the precision's
//! rounding, within the method's documented error of the exact value on its domain) and agrees
//! with the reference evaluator emulating the same precision where the method's value is pinned. Half sweeps compute in
//! f16 where the adapter has shader-f16 (else in f32, as generated code does there).
//!
//! Needs a GPU adapter (lavapipe: `apt-get install mesa-vulkan-drivers`); without one the test
//! says so on one line and passes, unless `MATGRAPH_REQUIRE_GPU=1`.

mod common;

#[path = "../../reference/tests/stability/sweeps.rs"]
mod sweeps;

use matgraph_codegen::Options;
use matgraph_graph::eval::Emulation;
use matgraph_graph::{Material, compile};
use matgraph_preview::probe;
use matgraph_reference as reference;
use sweeps::{Check, Sweep, Target, sweeps};

fn material(text: &str) -> Material {
    let (m, d) = compile(text);
    m.unwrap_or_else(|| panic!("{}", d.render("sweep.json", text)))
}

fn target(sweep: &Sweep) -> probe::Target<'static> {
    match sweep.target {
        Target::Node => probe::Target::Node {
            node: "t",
            port: None,
        },
        Target::Color => probe::Target::Color,
    }
}

#[test]
fn gpu_sweeps_are_finite_and_within_each_methods_error() {
    let Some(mut r) = common::renderer() else {
        return;
    };
    let f16_here = r.shader_f16();
    let mut failures = Vec::new();
    let mut points = 0;
    for sweep in sweeps() {
        let m = material(&sweep.document);
        let options = Options {
            shader_f16: sweep.f16 && f16_here,
            precision: sweep.precision,
            ..Default::default()
        };
        let emu = Emulation::of(options.precision, options.shader_f16);
        let probes: Vec<_> = sweep.points.iter().map(|p| p.probe.clone()).collect();
        let gpu = match r.probe_points(&m, &options, &probes, target(&sweep)) {
            Ok(v) => v,
            Err(e) => {
                failures.push(format!("{}: {e}", sweep.name));
                continue;
            }
        };
        let twin = match sweep.same_as.as_deref().map(material) {
            Some(t) => match r.probe_points(&t, &options, &probes, target(&sweep)) {
                Ok(v) => Some(v),
                Err(e) => {
                    failures.push(format!("{} (exact variant): {e}", sweep.name));
                    continue;
                }
            },
            None => None,
        };
        for (i, (p, v)) in sweep.points.iter().zip(&gpu).enumerate() {
            points += 1;
            let at = format!("{} at {}", sweep.name, p.label);
            // Half sweeps without shader-f16 compute in f32: the method's value in f16 holds
            // to f16's rounding still (f32 is closer to it than f16 is).
            if let Err(e) = sweeps::check(p, v) {
                failures.push(format!("{at}: the GPU gives {e}"));
                continue;
            }
            // The reference emulating the same precision, where the method's value is pinned
            // (elsewhere the point is ill-conditioned: only its range holds, on both).
            if let Check::Value(_) = p.check {
                let reference = match sweep.target {
                    Target::Node => reference::probe_node(&m, "t", None, &p.probe, emu),
                    Target::Color => reference::probe_color(&m, &p.probe, emu).map(|c| c.to_vec()),
                };
                match reference {
                    Ok(want) if sweeps::worst(v, &want) > 2.0 * p.tolerance => {
                        failures.push(format!(
                            "{at}: the GPU gives {v:?}, the reference {want:?} (tolerance {:e})",
                            2.0 * p.tolerance
                        ))
                    }
                    Ok(_) => {}
                    Err(e) => failures.push(format!("{at}: reference: {e}")),
                }
            }
            if let Some(twin) = &twin
                && sweeps::worst(v, &twin[i]) > p.tolerance
            {
                failures.push(format!(
                    "{at}: the GPU gives {v:?}, the exact variant {:?}",
                    twin[i]
                ));
            }
        }
    }
    eprintln!(
        "stability: {points} GPU points on `{}` (shader-f16: {f16_here})",
        r.adapter_description()
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(points > 1000, "only {points} points ran on the GPU");
}

/// The GPU checks can fail: per sweep family, the deliberately wrong method of
/// `sweeps::wrong` (an exponent off by one, a normalize without its guard, the strict mode
/// without its clamp, ...) compiled and probed fails `sweeps::check` at one point at least.
#[test]
fn gpu_checks_catch_a_wrong_method() {
    let Some(mut r) = common::renderer() else {
        return;
    };
    let f16_here = r.shader_f16();
    let mut families: Vec<(String, usize)> = Vec::new();
    for sweep in sweeps() {
        let family = sweep.name.split(' ').next().unwrap_or_default().to_owned();
        if families.iter().any(|(f, _)| *f == family) {
            continue;
        }
        let (doc, precision) = sweeps::wrong(&sweep);
        let options = Options {
            shader_f16: sweep.f16 && f16_here,
            precision,
            ..Default::default()
        };
        let probes: Vec<_> = sweep.points.iter().map(|p| p.probe.clone()).collect();
        let gpu = r
            .probe_points(&material(&doc), &options, &probes, target(&sweep))
            .unwrap_or_else(|e| panic!("{}: {e}", sweep.name));
        let caught = sweep
            .points
            .iter()
            .zip(&gpu)
            .filter(|(p, v)| sweeps::check(p, v).is_err())
            .count();
        families.push((format!("{family} ({})", sweep.name), caught));
    }
    assert!(families.len() >= 7, "{families:?}");
    let passed: Vec<_> = families.iter().filter(|(_, n)| *n == 0).collect();
    assert!(passed.is_empty(), "a wrong method passes: {passed:?}");
}
