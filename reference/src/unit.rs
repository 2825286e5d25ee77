//! Graph unit tests: the `"tests"` section of a material run on the reference evaluator.
//!
//! A test sets probe inputs (see [`format::TEST_INPUTS`]) and property values, and expects the
//! surface colour and alpha (rgba) or a node's output within a tolerance. The GPU side (a one-pixel
//! render of the same probe) lives in `matgraph-preview`.

use crate::{self as reference, Probe};
use matgraph_graph::Material;
use matgraph_graph::eval::Emulation;
use matgraph_graph::format::{self, TestDecl};

/// A test's result on one evaluator.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    pub name: String,
    pub pointer: String,
    /// The value computed, when it could be.
    pub actual: Option<Vec<f64>>,
    pub expected: Vec<f64>,
    pub tolerance: f64,
    /// Why the test failed; None when it passed.
    pub failure: Option<String>,
}

impl Outcome {
    pub fn passed(&self) -> bool {
        self.failure.is_none()
    }

    /// This outcome judged with `slack` added to the test's tolerance: what auto precision's
    /// bound lets an output move (a test written for the exact value passes within it).
    pub fn with_slack(mut self, slack: f64) -> Outcome {
        let within = self.actual.as_ref().is_some_and(|a| {
            a.len() == self.expected.len()
                && a.iter()
                    .zip(&self.expected)
                    .all(|(x, y)| (x - y).abs() <= self.tolerance + slack)
        });
        if within {
            self.failure = None;
        }
        self
    }
}

/// The probe a test describes.
pub fn probe(test: &TestDecl) -> Probe {
    let mut p = Probe {
        properties: test.properties.clone(),
        ..Probe::default()
    };
    for (name, v) in &test.inputs {
        let v3 = || [v[0], v[1], v[2]];
        match name.as_str() {
            "position" => p.position = v3(),
            "normal" => p.normal = v3(),
            "tangent" => p.tangent = [v[0], v[1], v[2], v[3]],
            "view_dir" => p.view_dir = v3(),
            "light_dir" => p.light_dir = v3(),
            "light_color" => p.light_color = v3(),
            "ambient" => p.ambient = v3(),
            "uv" => p.uv0 = [v[0], v[1]],
            "uv1" => p.uv1 = [v[0], v[1]],
            "color" => p.color = [v[0], v[1], v[2], v[3]],
            "time" => p.time = v[0],
            _ => debug_assert!(
                format::TEST_INPUTS.iter().all(|(n, _)| n != name),
                "unhandled test input {name}"
            ),
        }
    }
    p
}

/// Compares a computed value with a test's expectation.
pub fn judge(test: &TestDecl, actual: Result<Vec<f64>, String>) -> Outcome {
    let failure = match &actual {
        Err(e) => Some(e.clone()),
        Ok(v) if v.len() != test.expect.len() => Some(format!(
            "the value has {} components, `expect` has {}",
            v.len(),
            test.expect.len()
        )),
        Ok(v) => {
            // "not within tolerance" rather than "above it": a NaN compares false either way,
            // and must fail.
            let diffs: Vec<f64> = v
                .iter()
                .zip(&test.expect)
                .map(|(a, b)| (a - b).abs())
                .collect();
            let within = |d: f64| d.partial_cmp(&test.tolerance).is_some_and(|o| o.is_le());
            let off = diffs.iter().position(|d| !within(*d));
            off.map(|k| {
                if diffs[k].is_nan() {
                    format!(
                        "component {k} is {} (expected {}): not a number",
                        v[k], test.expect[k]
                    )
                } else {
                    let worst = diffs.iter().copied().fold(0.0, f64::max);
                    format!(
                        "off by {worst:.3e}, more than the tolerance {:.1e}",
                        test.tolerance
                    )
                }
            })
        }
    };
    Outcome {
        name: test.name.clone(),
        pointer: test.pointer.clone(),
        actual: actual.ok(),
        expected: test.expect.clone(),
        tolerance: test.tolerance,
        failure,
    }
}

/// Runs every test of `material` on the reference evaluator with `emulation`.
pub fn run(material: &Material, emulation: Emulation) -> Vec<Outcome> {
    run_with(material, emulation, &[])
}

/// [`run`] with texture data per property (`None`: the property's built-in default).
pub fn run_with(
    material: &Material,
    emulation: Emulation,
    textures: &[Option<reference::Texture>],
) -> Vec<Outcome> {
    material
        .tests()
        .iter()
        .map(|t| {
            let p = probe(t);
            // What the test reads: a node's output, or the surface.
            let roots = match &t.node {
                Some(node) => material
                    .output(node, t.port.as_deref())
                    .into_iter()
                    .collect(),
                None => material.roots().handles(),
            };
            if let Some(why) = material.cpu_blocker(&roots) {
                return judge(t, Err(why));
            }
            let actual = match &t.node {
                None => reference::probe_color_with(material, &p, textures, emulation)
                    .map(|c| c.to_vec()),
                Some(node) => reference::probe_node_with(
                    material,
                    node,
                    t.port.as_deref(),
                    &p,
                    textures,
                    emulation,
                ),
            };
            judge(t, actual)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn test_decl(expect: Vec<f64>, tolerance: f64) -> TestDecl {
        TestDecl {
            name: "t".into(),
            pointer: "/tests/0".into(),
            inputs: vec![],
            properties: vec![],
            node: None,
            port: None,
            expect,
            tolerance,
        }
    }

    #[test]
    fn a_nan_component_fails_wherever_it_is() {
        let t = test_decl(vec![0.5, 0.5, 0.5], 1e-3);
        for k in 0..3 {
            let mut v = vec![0.5; 3];
            v[k] = f64::NAN;
            let o = judge(&t, Ok(v));
            let f = o.failure.expect("NaN passed");
            assert!(f.contains(&format!("component {k} is NaN")), "{f}");
        }
        let o = judge(&t, Ok(vec![f64::NAN; 3]));
        assert!(!o.passed());
    }

    #[test]
    fn tolerance_is_inclusive_and_infinities_fail() {
        let t = test_decl(vec![0.5], 0.25);
        assert!(judge(&t, Ok(vec![0.75])).passed());
        assert!(judge(&t, Ok(vec![0.25])).passed());
        assert!(!judge(&t, Ok(vec![0.7500001])).passed());
        assert!(!judge(&t, Ok(vec![f64::INFINITY])).passed());
        let inf = test_decl(vec![f64::INFINITY], 0.25);
        // inf - inf is NaN: even an infinite expectation is not met by an infinite value.
        assert!(!judge(&inf, Ok(vec![f64::INFINITY])).passed());
    }

    #[test]
    fn the_message_names_the_worst_error() {
        let t = test_decl(vec![0.5, 0.5], 1e-3);
        let f = judge(&t, Ok(vec![0.6, 0.5])).failure.unwrap();
        assert!(f.contains("off by 1.000e-1"), "{f}");
    }
}
