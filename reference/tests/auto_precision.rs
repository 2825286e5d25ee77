//! `"precision": "auto"` against measurement: the reference evaluator emulates the chosen
//! program (f16 rounding after every half operation) and the same program in f32, and at every
//! point where the scene contract holds, every value's distance between the two stays within
//! the bound the compiler stated for it (and the outputs' within the tolerance): at the preview
//! scene's shading points, over the stability sweeps (`stability/sweeps.rs`) and per pixel of
//! the preview renders. A bound scaled down is caught, so the check can fail.
//!
//! `cargo test -p matgraph-reference --test auto_precision -- --nocapture` prints each
//! example's bound, the worst measured distance and the share of its weighed operations in f16.

#[path = "stability/sweeps.rs"]
mod sweeps;

use matgraph_graph::eval::{Emulation, Precision};
use matgraph_graph::format::PropertyType;
use matgraph_graph::precision::Choice;
use matgraph_graph::{Material, auto};
use matgraph_reference::scene::{MeshKind, Scene};
use matgraph_reference::{self as reference, Probe, Setup, unit};
use std::path::Path;

fn examples() -> Vec<(String, String)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let mut v: Vec<(String, String)> = std::fs::read_dir(dir)
        .expect("examples/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .map(|p| {
            let name = p.file_stem().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read_to_string(&p).expect("example"))
        })
        .collect();
    v.sort();
    v
}

/// The example's material, read from the examples' folder (its subgraph paths are relative to
/// it); `None`, said on standard error, for one the CPU cannot run here: a custom function is
/// interpreted by codegen, which this crate does not build (`codegen/tests/custom_wgsl.rs` and
/// the example's own tests, run by `matgraph test` on both evaluators, cover it; its value has
/// no error bound, so auto precision keeps it f32).
fn material(name: &str, text: &str) -> Option<Material> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let place = matgraph_graph::check::Place::in_folder(&dir);
    let (m, d) = matgraph_graph::compile_at(text, &place, &matgraph_graph::Settings::default());
    let m = m.unwrap_or_else(|| panic!("{}", d.render(name, text)));
    if let Some(why) = m.cpu_blocker(&m.roots().handles()) {
        eprintln!("auto_precision: `{name}` left out: {why}");
        return None;
    }
    Some(m)
}

/// What the program computes in f32 (the reference for the bound).
const F32: Emulation = Emulation {
    float: matgraph_graph::eval::Round::F32,
    half: matgraph_graph::eval::Round::F32,
    fixed: matgraph_graph::eval::Round::F32,
    quantize_fixed: false,
};

/// The auto program on a target with shader-f16: its half values rounded to f16.
fn half() -> Emulation {
    Emulation::of(Precision::Auto, true)
}

/// Whether a probe keeps the scene contract of `ir::precision::scene_facts` and the
/// material's declared ranges (the bound is promised only there).
fn in_contract(m: &Material, p: &Probe) -> bool {
    let unit = |v: &[f64]| v.iter().all(|x| (0.0..=1.0).contains(x));
    let len = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let scene = unit(&p.light_color)
        && unit(&p.ambient)
        && unit(&p.color)
        && unit(&p.uv0)
        && unit(&p.uv1)
        && len(&p.normal) <= 1.0 + 1e-12
        && len(&p.tangent[..3]) <= 1.0 + 1e-12
        && p.tangent[3].abs() <= 1.0;
    scene
        && p.properties.iter().all(|(name, v)| {
            match m
                .properties()
                .iter()
                .find(|d| &d.name == name)
                .map(|d| &d.ty)
            {
                Some(&PropertyType::Range { min, max }) => {
                    v.iter().all(|x| (min..=max).contains(x))
                }
                Some(PropertyType::Color { hdr: false }) => unit(v),
                _ => true,
            }
        })
}

/// Every value whose measured distance from the f32 program exceeds `scale` times its bound
/// at `probe`, or whose f32 value leaves its stated range.
fn violations(m: &Material, a: &Material, c: &Choice, p: &Probe, scale: f64) -> Vec<String> {
    let exact = reference::probe_values(m, p, &[], F32).expect("f32 values");
    let auto = reference::probe_values(a, p, &[], half()).expect("auto values");
    let mut out = Vec::new();
    for v in &c.values {
        let (x, y) = (exact[v.value.index()], auto[c.at[v.value.index()].index()]);
        let measured = x
            .as_slice()
            .iter()
            .zip(y.as_slice())
            .map(|(x, y)| (x - y).abs())
            .fold(0.0f64, f64::max);
        if measured.is_nan() || measured > v.bound * scale {
            out.push(format!(
                "value {} ({}): measured {measured:.3e} over the bound {:.3e} x {scale}",
                v.value.0,
                m.module().node_id(m.module().expr(v.value).origin),
                v.bound
            ));
        }
        let slack = |b: f64| 1e-6 * (1.0 + b.abs());
        if x.as_slice()
            .iter()
            .any(|x| *x < v.lo - slack(v.lo) || *x > v.hi + slack(v.hi))
        {
            out.push(format!(
                "value {}: {:?} outside its range [{}, {}]",
                v.value.0,
                x.as_slice(),
                v.lo,
                v.hi
            ));
        }
    }
    out
}

/// The largest distance of an output (colour, alpha) between the auto and the f32 program.
fn output_distance(m: &Material, a: &Material, p: &Probe) -> f64 {
    let x = reference::probe_color(m, p, F32).expect("f32 colour");
    let y = reference::probe_color(a, p, half()).expect("auto colour");
    x.iter()
        .zip(&y)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// The preview scene's shading points (those `"method": "auto"` measures on), with each
/// ranged property at its minimum, middle and maximum and LDR colours at 0, 0.5 and 1.
fn preview_points(m: &Material) -> Vec<Probe> {
    let mut out = Vec::new();
    for (k, p) in auto::shading_points().iter().enumerate() {
        let t = [0.0, 0.5, 1.0][k % 3];
        let properties = m
            .properties()
            .iter()
            .filter_map(|d| match d.ty {
                PropertyType::Range { min, max } => {
                    Some((d.name.clone(), vec![min + t * (max - min)]))
                }
                PropertyType::Color { hdr: false } => {
                    Some((d.name.clone(), vec![t, 1.0 - t, 0.5, 1.0]))
                }
                _ => None,
            })
            .collect();
        out.push(Probe {
            position: p.position,
            normal: p.normal,
            tangent: [p.tangent[0], p.tangent[1], p.tangent[2], 1.0],
            view_dir: p.view,
            light_dir: p.light,
            light_color: [1.0, 1.0, 1.0],
            ambient: [0.1, 0.1, 0.12],
            uv0: p.uv,
            uv1: p.uv,
            color: [p.uv[0], p.uv[1], 0.5, 1.0],
            time: 0.0,
            properties,
        });
    }
    out
}

#[test]
fn every_example_stays_within_its_bound_at_the_preview_scene_points() {
    let mut failures = Vec::new();
    let mut table = Vec::new();
    for (name, text) in examples() {
        let Some(m) = material(&name, &text) else {
            continue;
        };
        let (a, c) = m.with_auto_precision(None);
        if c.bound > c.tolerance {
            failures.push(format!(
                "{name}: bound {} over the tolerance {}",
                c.bound, c.tolerance
            ));
        }
        let mut worst = 0.0f64;
        for p in preview_points(&m) {
            assert!(
                in_contract(&m, &p),
                "{name}: a preview point outside the contract"
            );
            for v in violations(&m, &a, &c, &p, 1.0) {
                failures.push(format!("{name}: {v}"));
            }
            worst = worst.max(output_distance(&m, &a, &p));
        }
        let (h, total) = matgraph_graph::precision::half_share(
            a.module(),
            &a.roots()
                .surface
                .iter()
                .flat_map(|s| [s.color, s.alpha])
                .collect::<Vec<_>>(),
        );
        // The share a looser tolerance buys (for docs/performance.md).
        let (a4, _) = m.with_auto_precision(Some(4.0 / 255.0));
        let (h4, total4) = matgraph_graph::precision::half_share(
            a4.module(),
            &a4.roots()
                .surface
                .iter()
                .flat_map(|s| [s.color, s.alpha])
                .collect::<Vec<_>>(),
        );
        table.push(format!(
            "{name:<22} bound {:.2e} ({:.3}/255)  measured {worst:.2e}  f16 {:>3.0}% of the weighed operations, {} of {} values; at 4/255 {:>3.0}%",
            c.bound,
            c.bound * 255.0,
            100.0 * h / total.max(1e-30),
            c.values.iter().filter(|v| v.half).count(),
            c.values.len(),
            100.0 * h4 / total4.max(1e-30),
        ));
    }
    eprintln!("{}", table.join("\n"));
    failures.truncate(40);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn every_sweep_stays_within_its_bound_where_the_contract_holds() {
    let mut failures = Vec::new();
    let (mut checked, mut total) = (0, 0);
    for sweep in sweeps::sweeps() {
        let (m, d) = matgraph_graph::compile(&sweep.document);
        let m = m.unwrap_or_else(|| panic!("{}: {d:?}", sweep.name));
        let (a, c) = m.with_auto_precision(None);
        for p in &sweep.points {
            total += 1;
            if !in_contract(&m, &p.probe) {
                continue;
            }
            checked += 1;
            for v in violations(&m, &a, &c, &p.probe, 1.0) {
                failures.push(format!("{} at {}: {v}", sweep.name, p.label));
            }
            let d = output_distance(&m, &a, &p.probe);
            if d > c.tolerance {
                failures.push(format!("{} at {}: output moved {d}", sweep.name, p.label));
            }
        }
    }
    eprintln!("{checked} of {total} sweep points keep the scene contract and were checked");
    assert!(checked > 200, "only {checked} sweep points checked");
    failures.truncate(40);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Per pixel of the preview renders (sphere and plane, the default scene): an opaque
/// material's pixel is its colour, so it moves by at most the outputs' bound.
#[test]
fn every_opaque_example_stays_within_its_bound_per_pixel() {
    let mut failures = Vec::new();
    for (name, text) in examples() {
        let Some(m) = material(&name, &text) else {
            continue;
        };
        let opaque = m
            .roots()
            .surface
            .is_some_and(|s| s.blend == matgraph_graph::Blend::Opaque && s.alpha_clip.is_none());
        if !opaque {
            continue;
        }
        let (a, c) = m.with_auto_precision(None);
        for kind in [MeshKind::Sphere, MeshKind::Plane] {
            let mesh = kind.mesh();
            let scene = Scene {
                model: Scene::model_for(kind),
                ..Scene::default()
            };
            let setup = |emulation| Setup {
                scene: &scene,
                mesh: &mesh,
                width: 40,
                height: 40,
                values: &[],
                textures: &[],
                emulation,
            };
            let x = reference::render(&m, &setup(F32));
            let y = reference::render(&a, &setup(half()));
            let worst = x
                .pixels
                .iter()
                .zip(&y.pixels)
                .flat_map(|(p, q)| p.iter().zip(q).map(|(a, b)| (a - b).abs()))
                .fold(0.0f64, f64::max);
            if worst.is_nan() || worst > c.bound {
                failures.push(format!(
                    "{name} on {kind:?}: a pixel moved {worst:.3e}, the bound is {:.3e}",
                    c.bound
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The check is not free: the normal-mapped Blinn-Phong's bounds divided by 50 are exceeded
/// somewhere at the preview points (the bound is at most 50 times the worst case measured).
#[test]
fn a_bound_too_small_is_caught() {
    let text = include_str!("../../examples/bumped_specular.json");
    let m = material("bumped_specular", text).expect("the seed's material runs on the CPU");
    let (a, c) = m.with_auto_precision(None);
    let caught = preview_points(&m)
        .iter()
        .any(|p| !violations(&m, &a, &c, p, 1.0 / 50.0).is_empty());
    assert!(caught, "bounds 50 times smaller were never exceeded");
}

/// The seed's material runs a measurable share of its weighed operations in f16 (3% at the
/// default tolerance: its normal, light and half vectors are normalised, which no bound
/// survives near the zero vector, and its specular pow amplifies its base's error by the
/// exponent, so the f16 part is the shading's combination; docs/performance.md).
#[test]
fn the_normal_mapped_blinn_phong_runs_partly_in_f16() {
    let text = include_str!("../../examples/bumped_specular.json");
    let m = material("bumped_specular", text).expect("the seed's material runs on the CPU");
    let (a, c) = m.with_auto_precision(None);
    let roots: Vec<_> = a
        .roots()
        .surface
        .iter()
        .flat_map(|s| [s.color, s.alpha])
        .collect();
    let (h, total) = matgraph_graph::precision::half_share(a.module(), &roots);
    assert!(
        h / total >= 0.03,
        "only {:.1}% in f16 ({} of {} values)",
        100.0 * h / total,
        c.values.iter().filter(|v| v.half).count(),
        c.values.len()
    );
    assert!(c.bound <= c.tolerance);
}

/// Every example's graph unit tests pass on the reference in every precision mode, with and
/// without f16 (auto on its retyped form).
#[test]
fn every_examples_unit_tests_pass_in_every_precision_mode() {
    let mut failures = Vec::new();
    let (mut ran, mut seed_tests) = (0, 0);
    for (name, text) in examples() {
        let Some(m) = material(&name, &text) else {
            continue;
        };
        if m.tests().is_empty() {
            continue;
        }
        for precision in [
            Precision::Declared,
            Precision::AllFloat,
            Precision::Strict,
            Precision::Auto,
        ] {
            for f16 in [false, true] {
                // Auto precision may move an output by its bound: a test passes within its own
                // tolerance plus that bound (the tolerance auto kept).
                let (subject, slack) = match precision {
                    Precision::Auto => {
                        let (a, c) = m.with_auto_precision(None);
                        (a, if f16 { c.bound } else { 0.0 })
                    }
                    _ => (m.clone(), 0.0),
                };
                for o in unit::run(&subject, Emulation::of(precision, f16)) {
                    let o = o.with_slack(slack);
                    ran += 1;
                    if name == "bumped_specular" {
                        seed_tests += 1;
                    }
                    if let Some(f) = &o.failure {
                        failures.push(format!(
                            "{name} {} (f16 {f16}) `{}`: {f}",
                            precision.name(),
                            o.name
                        ));
                    }
                }
            }
        }
    }
    assert!(ran > 0);
    // The seed's material has tests of its own, run in all 8 modes.
    assert!(
        seed_tests >= 8 * 4,
        "{seed_tests} runs of bumped_specular's tests"
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
