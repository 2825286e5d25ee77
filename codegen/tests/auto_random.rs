//! Auto precision on random well-typed graphs (the generator of `random_graphs.rs`): whatever
//! the graph, the retyped material passes the IR validator, its module validates with naga with
//! and without shader-f16 (never E0900), and at a probe point that keeps the scene contract
//! every value's distance from the f32 program, measured on the emulating reference, stays
//! within the bound stated for it.
//!
//! `PROPTEST_CASES=1000 cargo test -p matgraph-codegen --test auto_random` searches longer.

mod generator;

use generator::{document, oracle_probes, plan};
use matgraph_codegen::{Options, Precision};
use matgraph_graph::eval::{Emulation, Round};
use proptest::prelude::*;
use proptest::test_runner::Config;

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100)
}

const F32: Emulation = Emulation {
    float: Round::F32,
    half: Round::F32,
    fixed: Round::F32,
    quantize_fixed: false,
};

fn check(text: &str) -> Result<(), String> {
    let (m, _) = matgraph_graph::compile(text);
    let Some(m) = m else { return Ok(()) };
    let (a, c) = m.with_auto_precision(None);
    matgraph_graph::check::validate(&a).map_err(|e| format!("invalid retyped IR: {e}"))?;
    if c.bound > c.tolerance {
        return Err(format!("bound {} over the tolerance", c.bound));
    }
    for shader_f16 in [false, true] {
        let options = Options {
            shader_f16,
            precision: Precision::Auto,
            ..Default::default()
        };
        if let Err(d) = matgraph_codegen::generate(&m, &options) {
            let internal = d
                .iter()
                .any(|d| d.code == matgraph_graph::diag::codes::INTERNAL);
            if internal {
                return Err(format!("f16 {shader_f16}: {d:?}"));
            }
        }
    }
    // The first oracle probe keeps the scene contract (LDR light and colours, UVs in [0, 1]);
    // the properties take their defaults, which their declarations hold.
    let probe = &oracle_probes()[0];
    let (Ok(x), Ok(y)) = (
        matgraph_reference::probe_values(&m, probe, &[], F32),
        matgraph_reference::probe_values(&a, probe, &[], Emulation::of(Precision::Auto, true)),
    ) else {
        return Ok(());
    };
    for v in &c.values {
        let (p, q) = (x[v.value.index()], y[c.at[v.value.index()].index()]);
        let measured = p
            .as_slice()
            .iter()
            .zip(q.as_slice())
            .map(|(p, q)| (p - q).abs())
            .fold(0.0f64, f64::max);
        // A value the f32 program computes as infinite or NaN has no distance to measure.
        let finite = p.as_slice().iter().all(|x| x.is_finite());
        if finite && (measured.is_nan() || measured > v.bound) {
            return Err(format!(
                "value {} measured {measured:e} over its bound {:e}",
                v.value.0, v.bound
            ));
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(Config {
        cases: cases(),
        failure_persistence: None,
        ..Config::default()
    })]

    #[test]
    fn auto_precision_holds_its_bound_on_random_graphs(plan in plan()) {
        let text = document(&plan);
        if let Err(e) = check(&text) {
            prop_assert!(false, "{e}\n---- document ----\n{text}");
        }
    }
}
