//! The oracle's cases (`reference/tests/oracle/cases.rs`: expected values computed in the test from
//! the spec's and the seed's formulas, never by the catalog or the evaluator) as GPU probes, so
//! the generated WGSL is held to the formulas directly and not only to the reference evaluator.
//!
//! The cases a one-pixel probe cannot express are left to the reference side: custom texel data
//! (the GPU probe binds the declared default textures), emulated precision (the GPU computes
//! half as f32 here), 2x2 quads (derivatives) and full renders (blending, alpha clip).
//!
//! Needs a GPU adapter (lavapipe: `apt-get install mesa-vulkan-drivers`).

mod common;

#[path = "../../reference/tests/oracle/cases.rs"]
mod cases;

use cases::{Target, cases};
use matgraph_codegen::Options;
use matgraph_graph::compile;
use matgraph_graph::eval::Emulation;
use matgraph_preview::probe;

#[test]
fn gpu_probes_match_the_independent_formulas() {
    let Some(mut r) = common::renderer() else {
        return;
    };
    let options = Options::default();
    let (mut ran, mut failures) = (0, Vec::new());
    for c in cases() {
        let target = match c.target {
            Target::Node(port) => probe::Target::Node { node: "t", port },
            Target::Matrix => probe::Target::Node {
                node: "t",
                port: None,
            },
            Target::Surface => probe::Target::Color,
            _ => continue,
        };
        if !c.textures.is_empty() || c.emulation != Emulation::EXACT {
            continue;
        }
        let text = c.document();
        let (m, d) = compile(&text);
        let Some(m) = m else {
            failures.push(format!("{}: {}", c.name, d.render("case.json", &text)));
            continue;
        };
        ran += 1;
        match r.probe(&m, &options, &c.probe, target) {
            // f32 on the GPU: a relative tolerance, transcendental functions included.
            Ok(v) => {
                let bad = v.len() != c.expect.len()
                    || v.iter()
                        .zip(&c.expect)
                        .any(|(a, b)| (a - b).abs() > 2e-5 * b.abs().max(1.0));
                if bad {
                    failures.push(format!("{}: gpu {v:?}, expected {:?}", c.name, c.expect));
                }
            }
            Err(e) => failures.push(format!("{}: {e}", c.name)),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // Most of the table runs here: not a test that silently checks nothing.
    assert!(ran >= 100, "only {ran} cases ran on the GPU");
}
