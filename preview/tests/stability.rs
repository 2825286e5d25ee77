//! Stability where methods fail (spec section 9), on the GPU: every point of every sweep
//! (`reference/tests/stability/sweeps.rs`) rendered as a probe and read back as floats
//! (`Rgba32Float`) is finite (no NaN, no Inf), agrees with the reference evaluator emulating the
//! same precision, follows its method's definition and stays within the method's documented
//! error of the exact value where the point is on the method's domain. Half sweeps compute in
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
use sweeps::{Target, sweeps};

fn material(text: &str) -> Material {
    let (m, d) = compile(text);
    m.unwrap_or_else(|| panic!("{}", d.render("sweep.json", text)))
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
        let target = match sweep.target {
            Target::Node => probe::Target::Node {
                node: "t",
                port: None,
            },
            Target::Color => probe::Target::Color,
        };
        let probes: Vec<_> = sweep.points.iter().map(|p| p.probe.clone()).collect();
        let gpu = match r.probe_points(&m, &options, &probes, target) {
            Ok(v) => v,
            Err(e) => {
                failures.push(format!("{}: {e}", sweep.name));
                continue;
            }
        };
        let twin = match sweep.same_as.as_deref().map(material) {
            Some(t) => match r.probe_points(&t, &options, &probes, target) {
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
            if v.iter().any(|x| !x.is_finite()) {
                failures.push(format!("{at}: the GPU gives {v:?}"));
                continue;
            }
            let reference = match sweep.target {
                Target::Node => reference::probe_node(&m, "t", None, &p.probe, emu),
                Target::Color => reference::probe_color(&m, &p.probe, emu).map(|c| c.to_vec()),
            };
            match reference {
                Ok(want) if sweeps::worst(v, &want) > p.tolerance => failures.push(format!(
                    "{at}: the GPU gives {v:?}, the reference {want:?} (tolerance {:e})",
                    p.tolerance
                )),
                Ok(_) => {}
                Err(e) => failures.push(format!("{at}: reference: {e}")),
            }
            if !p.method.is_empty() && sweeps::worst(v, &p.method) > p.tolerance {
                failures.push(format!(
                    "{at}: the GPU gives {v:?}, the method {:?}",
                    p.method
                ));
            }
            if let (Some(b), false) = (p.bound, p.exact.is_empty()) {
                let err = sweeps::worst(v, &p.exact);
                if err > b + p.tolerance {
                    failures.push(format!(
                        "{at}: the GPU gives {v:?}, {err:e} from the exact {:?} (bound {b})",
                        p.exact
                    ));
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
