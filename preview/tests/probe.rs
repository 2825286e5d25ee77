//! Graph unit tests on the GPU (one-pixel renders, `Renderer::probe`), against the reference
//! evaluator: every live node output of every example at several probe points, the examples'
//! `"tests"` sections, values the colour target must keep (above 1, negative, matrices, ints),
//! and the library API used the way a user tests a graph.
//!
//! Needs a GPU adapter (lavapipe: `apt-get install mesa-vulkan-drivers`); without one these fail
//! with that hint, never skip.

mod common;

use matgraph_codegen::Options;
use matgraph_graph::Material;
use matgraph_graph::eval::Emulation;
use matgraph_graph::ir::{Op, UnaryOp};
use matgraph_preview::Textures;
use matgraph_preview::probe::Target;
use matgraph_reference::scene::normalize;
use matgraph_reference::unit;
use matgraph_reference::{Probe, probe_color, probe_color_with, probe_node, probe_node_with};
use std::path::{Path, PathBuf};

fn examples() -> Vec<PathBuf> {
    let mut dirs = vec![Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples")];
    dirs.push(Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/build_step/materials"));
    let mut v = Vec::new();
    for dir in dirs {
        for e in std::fs::read_dir(dir).expect("examples/") {
            let p = e.expect("entry").path();
            if p.extension().is_some_and(|x| x == "json") {
                v.push(p);
            }
        }
    }
    v.sort();
    v
}

/// The material of `text`, read from `path` (its subgraph paths are relative to it).
fn material_at(path: &Path, text: &str) -> Material {
    let place = matgraph_graph::check::Place::file(path);
    let (m, d) = matgraph_codegen::build_at(text, &place, &Options::default());
    m.unwrap_or_else(|| panic!("{}", d.render(&path.display().to_string(), text)))
        .0
}

fn material(text: &str) -> Material {
    let (m, d) = matgraph_codegen::build(text, &Options::default());
    m.unwrap_or_else(|| panic!("{}", d.render("test.json", text)))
        .0
}

fn probes() -> Vec<Probe> {
    vec![
        Probe::default(),
        Probe {
            position: [0.1, -0.2, 0.3],
            normal: normalize([0.2, 0.3, 1.0]),
            tangent: [0.0, 1.0, 0.0, -1.0],
            view_dir: normalize([-0.3, 0.2, 1.0]),
            light_dir: normalize([0.4, 0.5, 1.0]),
            light_color: [0.9, 0.8, 1.2],
            ambient: [0.1, 0.05, 0.2],
            uv0: [0.3, 0.7],
            uv1: [0.8, 0.1],
            color: [0.2, 0.4, 0.6, 0.8],
            time: 1.25,
            properties: Vec::new(),
        },
        Probe {
            normal: [1.0, 0.0, 0.0],
            tangent: [0.0, 0.0, -1.0, 1.0],
            view_dir: normalize([1.0, 0.5, 0.2]),
            light_dir: normalize([-1.0, 0.0, 0.0]), // from behind
            uv0: [1.6, -0.4],
            ..Probe::default()
        },
    ]
}

fn uses_derivatives(m: &Material) -> bool {
    m.module().exprs.iter().any(|e| {
        matches!(
            e.op,
            Op::Unary(UnaryOp::Dpdx | UnaryOp::Dpdy | UnaryOp::Fwidth, _)
        )
    })
}

fn close(gpu: &[f64], reference: &[f64], tol: f64) -> bool {
    gpu.len() == reference.len()
        && gpu
            .iter()
            .zip(reference)
            .all(|(g, r)| (g - r).abs() <= tol * r.abs().max(1.0))
}

/// Every live output of every node of every example (materials using derivatives excepted: at a
/// point the reference takes them as 0, while the probe's triangle has a real slope), at three
/// probe points: the one-pixel GPU render equals the f64 reference to f32 accuracy, and to
/// 8-bit texel accuracy where textures are sampled. With the examples' image files (filtered
/// between texels, unlike the 1x1 built-in defaults) the tolerance is 2/255: lavapipe filters
/// 8-bit textures in 8-bit fixed point (the result is a multiple of 1/255, the weights of 1/256),
/// and `normal_unpack` doubles that.
#[test]
fn every_node_of_every_example_agrees_with_the_reference() {
    let Some(mut r) = common::renderer() else {
        return;
    };
    let mut failures = Vec::new();
    let mut checked = 0;
    for path in examples() {
        let text = std::fs::read_to_string(&path).unwrap();
        let m = material_at(&path, &text);
        if uses_derivatives(&m) {
            continue;
        }
        let samples = m
            .module()
            .exprs
            .iter()
            .any(|e| matches!(e.op, Op::Sample { .. }));
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        // The example's default texture files, the same texels for both evaluators.
        let mut textures = Textures::with_sky();
        let load = textures.load_defaults(&m, path.parent().unwrap());
        assert!(load.is_empty(), "{name}: {load:?}");
        let tol = match (
            samples,
            textures.images.is_empty() && textures.cubes.is_empty(),
        ) {
            (false, _) => 2e-5,
            (true, true) => 2e-3,
            (true, false) => 2.0 / 255.0,
        };
        let per_property = textures.for_reference(&m);
        let mut targets: Vec<(String, Option<&str>)> = vec![];
        for (i, outs) in m.outputs().iter().enumerate() {
            for (port, _) in outs {
                targets.push((m.module().nodes[i].clone(), Some(*port)));
            }
        }
        for probe in probes() {
            let want = probe_color_with(&m, &probe, &per_property, Emulation::EXACT).unwrap();
            let got = r
                .probe_with(&m, &Options::default(), &probe, Target::Color, &textures)
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            checked += 1;
            if !close(&got, &want, tol) {
                failures.push(format!("{name} colour: gpu {got:?} reference {want:?}"));
            }
            for (node, port) in &targets {
                let want =
                    probe_node_with(&m, node, *port, &probe, &per_property, Emulation::EXACT)
                        .unwrap();
                let target = Target::Node { node, port: *port };
                let got = r
                    .probe_with(&m, &Options::default(), &probe, target, &textures)
                    .unwrap_or_else(|e| panic!("{name} {node}: {e}"));
                checked += 1;
                if !close(&got, &want, tol) {
                    failures.push(format!(
                        "{name} {node}.{}: gpu {got:?} reference {want:?}",
                        port.unwrap_or("")
                    ));
                }
            }
        }
    }
    assert!(checked > 200, "only {checked} probes");
    assert!(
        failures.is_empty(),
        "{} of {checked} probes differ:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// The examples' `"tests"` sections pass on the GPU as on the reference.
#[test]
fn tests_sections_pass_on_the_gpu() {
    let Some(mut r) = common::renderer() else {
        return;
    };
    let mut ran = 0;
    for path in examples() {
        let text = std::fs::read_to_string(&path).unwrap();
        let m = material_at(&path, &text);
        for (o, side) in unit::run(&m, Emulation::EXACT)
            .into_iter()
            .map(|o| (o, "reference"))
            .chain(
                r.run_tests(&m, &Options::default())
                    .into_iter()
                    .map(|o| (o, "gpu")),
            )
        {
            ran += 1;
            assert!(
                o.passed(),
                "{} `{}` on the {side}: {:?} (got {:?}, expected {:?})",
                path.display(),
                o.name,
                o.failure,
                o.actual,
                o.expected
            );
        }
    }
    assert!(ran >= 10, "{ran}");
}

const VALUES: &str = r#"{ "matgraph": 1,
  "properties": {
    "_M": { "type": "float4x4", "default": [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16] },
    "_Hot": { "type": "color", "hdr": true, "default": [4, 2.5, 0.5, 1] },
    "_N": { "type": "int3", "default": [3, -2, 7] },
    "_V": { "type": "float2", "default": [-0.75, 1e-3] } },
  "nodes": {
    "m": { "op": "property", "name": "_M" },
    "neg": { "op": "negate", "in": { "in": "@_Hot" } },
    "n": { "op": "cast", "to": "float3", "in": { "in": "@_N" } },
    "big": { "op": "exp2", "in": { "in": 20 } },
    "t": { "op": "mul", "in": { "a": "m", "b": [1, 0, 0, 1] } },
    "sum": { "op": "add", "in": { "a": "t", "b": "neg" } },
    "v": { "op": "append", "in": { "a": "@_V", "b": "big" } },
    "out": { "op": "surface_output", "lighting": "unlit",
             "in": { "albedo": "sum.xyz", "emission": "n", "alpha": "v.x" } } } }"#;

/// Values an 8-bit target would lose: above 1, negative, tiny, large, a whole matrix, ints.
#[test]
fn the_float_target_keeps_every_value() {
    let Some(mut r) = common::renderer() else {
        return;
    };
    let m = material(VALUES);
    let o = Options::default();
    let p = Probe::default();
    let m16 = r.probe_node(&m, &o, "m", None, &p).unwrap();
    assert_eq!(m16, (1..=16).map(f64::from).collect::<Vec<_>>());
    assert_eq!(
        r.probe_node(&m, &o, "neg", None, &p).unwrap(),
        [-4.0, -2.5, -0.5, -1.0]
    );
    assert_eq!(
        r.probe_node(&m, &o, "n", None, &p).unwrap(),
        [3.0, -2.0, 7.0]
    );
    assert_eq!(r.probe_node(&m, &o, "big", None, &p).unwrap(), [1048576.0]);
    let v = r.probe_node(&m, &o, "v", None, &p).unwrap();
    assert_eq!(v, [-0.75, 1e-3f32 as f64, 1048576.0]);
    // Cg mul(M, v) with M row-major: rows . (1, 0, 0, 1).
    assert_eq!(
        r.probe_node(&m, &o, "t", None, &p).unwrap(),
        [5.0, 13.0, 21.0, 29.0]
    );
    // Alpha is written unclamped too (the colour before blending).
    let c = r.probe_color(&m, &o, &p).unwrap();
    assert_eq!(c, [1.0 + 3.0, 10.5 - 2.0, 20.5 + 7.0, -0.75]);
    let want = probe_color(&m, &p, Emulation::EXACT).unwrap();
    assert_eq!(c, want);
}

#[test]
fn bad_targets_and_probes_are_errors() {
    let Some(mut r) = common::renderer() else {
        return;
    };
    let m = material(VALUES);
    let o = Options::default();
    let e = r
        .probe_node(&m, &o, "nope", None, &Probe::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("node `nope` has no live output"), "{e}");
    let e = r
        .probe_node(&m, &o, "m", Some("rgb"), &Probe::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("no live output `rgb`"), "{e}");
    let up = Probe {
        view_dir: [0.0, 1.0, 0.0],
        ..Probe::default()
    };
    let e = r.probe_color(&m, &o, &up).unwrap_err().to_string();
    assert!(e.contains("straight up or down"), "{e}");
    let unknown = Probe {
        properties: vec![("_Nope".into(), vec![1.0])],
        ..Probe::default()
    };
    let e = r.probe_color(&m, &o, &unknown).unwrap_err().to_string();
    assert!(e.contains("no property `_Nope`"), "{e}");
}

/// The library API as a user writes graph unit tests: build a graph, set inputs, assert on a
/// node's output and on the final colour, on both evaluators.
#[test]
fn example_asserting_on_a_graph() {
    let text = r#"{ "matgraph": 1,
      "properties": { "_Color": { "type": "color", "default": [0.8, 0.4, 0.2, 1] },
                      "_Shininess": { "type": "half", "default": 0.25 } },
      "nodes": {
        "n": { "op": "normal", "space": "world" },
        "l": { "op": "light_dir" },
        "ndotl": { "op": "dot", "in": { "a": "n", "b": "l" } },
        "out": { "op": "surface_output", "lighting": "blinn_phong",
                 "in": { "albedo": "@_Color.rgb", "specular": "@_Shininess", "gloss": 1,
                         "specular_color": [1, 1, 1], "alpha": "ndotl" } } } }"#;
    let m = material(text);
    let Some(mut gpu) = common::renderer() else {
        return;
    };
    let options = Options::default();

    // Light at 60 degrees from the normal: N.L = 0.5 on both evaluators.
    let probe = Probe {
        light_dir: [0.0, 0.8660254037844386, 0.5],
        view_dir: [0.0, 0.0, 1.0],
        light_color: [1.0, 1.0, 1.0],
        ..Probe::default()
    };
    let cpu = probe_node(&m, "ndotl", None, &probe, Emulation::EXACT).unwrap();
    assert!((cpu[0] - 0.5).abs() < 1e-12);
    let g = gpu.probe_node(&m, &options, "ndotl", None, &probe).unwrap();
    assert!((g[0] - 0.5).abs() < 1e-6, "{g:?}");

    // The final colour: albedo * N.L + (N.H)^(0.25 * 128), H halfway between L and V; alpha is
    // N.L here.
    let h = normalize([0.0, 0.8660254037844386, 1.5]);
    let spec = h[2].powf(32.0);
    let want = [0.8 * 0.5 + spec, 0.4 * 0.5 + spec, 0.2 * 0.5 + spec, 0.5];
    let cpu = probe_color(&m, &probe, Emulation::EXACT).unwrap();
    let g = gpu.probe_color(&m, &options, &probe).unwrap();
    for k in 0..4 {
        assert!((cpu[k] - want[k]).abs() < 1e-9, "{cpu:?} vs {want:?}");
        assert!((g[k] - want[k]).abs() < 1e-5, "{g:?} vs {want:?}");
    }
}
