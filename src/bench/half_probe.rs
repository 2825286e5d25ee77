//! Whether an adapter really computes half in f16. A driver may accept `shader-f16` and compute
//! f16 in f32 (lavapipe does): then the GPU's image of an f16 row shows f32's error, and the
//! bench takes that row's error from the reference emulating f16 instead (`error_source`).
//!
//! The probe: (x + y - x) * 2048 of two half properties x = 1, y = 2^-11 (both exact in f16,
//! loaded at run time, so nothing folds). In f16, 1 + 2^-11 lies halfway between 1 and
//! 1 + 2^-10 and rounds to even, 1: the result is 0; computed in f32 it is 1. The arithmetic
//! is what is probed, not the conversion on load.

use matgraph_codegen::{Options, Precision};
use matgraph_preview::Renderer;
use matgraph_reference::Probe;

const PROBE: &str = r#"{ "matgraph": 1,
  "properties": {
    "_X": { "type": "half", "default": 1 },
    "_Y": { "type": "half", "default": 0.00048828125 } },
  "nodes": {
    "s": { "op": "add", "in": { "a": "@_X", "b": "@_Y" } },
    "d": { "op": "subtract", "in": { "a": "s", "b": "@_X" } },
    "k": { "op": "multiply", "in": { "a": "d", "b": 2048 } },
    "out": { "op": "surface_output", "lighting": "unlit", "in": { "albedo": "k" } } } }"#;

/// What the adapter computes half in.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Half {
    /// No shader-f16: half is f32 by the spec's rule, and f16 rows are not run.
    Absent,
    /// shader-f16, and f16 rounds as f16.
    F16,
    /// shader-f16 accepted, but the arithmetic is f32.
    ComputedInF32,
}

/// Probes `renderer`'s adapter (one one-pixel render).
pub fn probe(renderer: &mut Renderer) -> Result<Half, String> {
    if !renderer.shader_f16() {
        return Ok(Half::Absent);
    }
    let (material, diags) = matgraph_graph::compile(PROBE);
    let material = material.ok_or_else(|| format!("the half probe does not compile: {diags:?}"))?;
    let options = Options {
        shader_f16: true,
        precision: Precision::Declared,
        ..Default::default()
    };
    let c = renderer
        .probe_color(&material, &options, &Probe::default())
        .map_err(|e| format!("the half probe: {e}"))?;
    if c[0] == 0.0 {
        Ok(Half::F16)
    } else if c[0] == 1.0 {
        Ok(Half::ComputedInF32)
    } else {
        Err(format!(
            "the half probe read {}, neither f16's 0 nor f32's 1",
            c[0]
        ))
    }
}

#[cfg(test)]
mod tests {
    /// The probe material computes 1 in f32 and 0 with f16 rounding (on the reference).
    #[test]
    fn the_probe_tells_f16_from_f32() {
        use matgraph_graph::eval::{Emulation, Precision};
        let (m, _) = matgraph_graph::compile(super::PROBE);
        let m = m.expect("compiles");
        let p = matgraph_reference::Probe::default();
        let f32 =
            matgraph_reference::probe_color(&m, &p, Emulation::of(Precision::Declared, false));
        let f16 = matgraph_reference::probe_color(&m, &p, Emulation::of(Precision::Declared, true));
        assert_eq!(f32.unwrap()[0], 1.0);
        assert_eq!(f16.unwrap()[0], 0.0);
    }

    /// The adapter answers the probe with one of the two values (lavapipe: computed in f32).
    #[test]
    fn the_adapter_answers_the_probe() {
        let Some(mut r) = matgraph_preview::gpu_test::renderer() else {
            return;
        };
        let half = super::probe(&mut r).expect("a probe result");
        eprintln!("{}: {half:?}", r.adapter_description());
    }
}
