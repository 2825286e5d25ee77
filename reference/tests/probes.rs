//! Graph unit tests through probes: the seed's formulas at chosen inputs, on the reference
//! evaluator (f64), and how each precision mode moves the result.

use matgraph_graph::eval::{Emulation, Precision};
use matgraph_graph::{Material, compile};
use matgraph_reference::{Probe, probe_color, probe_node};

fn material(text: &str) -> Material {
    let (m, d) = compile(text);
    m.unwrap_or_else(|| panic!("{}", d.render("test.json", text)))
}

fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
}

fn normalize(v: [f64; 3]) -> [f64; 3] {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    v.map(|x| x / l)
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

const LIT: &str = r#"{ "matgraph": 1, "properties": { "_Color": { "type": "color", "default": [0.8, 0.4, 0.2, 1] },
    "_Spec": { "type": "half", "default": 0.25 } },
  "nodes": { "out": { "op": "surface_output", "lighting": "LIGHTING",
    "in": { "albedo": "@_Color.rgb", "specular": "@_Spec", "specular_color": [1, 1, 1] } } } }"#;

#[test]
fn lambert_matches_the_seed() {
    let m = material(&LIT.replace("LIGHTING", "lambert"));
    let l = normalize([0.3, 0.4, 1.0]);
    let probe = Probe {
        light_dir: l,
        light_color: [0.9, 0.8, 0.7],
        ambient: [0.1, 0.1, 0.1],
        ..Probe::default()
    };
    let c = probe_color(&m, &probe, Emulation::EXACT).unwrap();
    let k = [0.8, 0.4, 0.2];
    let want: Vec<f64> = (0..3)
        .map(|i| k[i] * probe.light_color[i] * l[2] + 0.1 * k[i])
        .collect();
    assert!(close(&c[..3], &want, 1e-12), "{c:?} vs {want:?}");
}

#[test]
fn blinn_phong_and_phong_match_the_seed() {
    let l = normalize([0.5, 0.2, 1.0]);
    let v = normalize([-0.3, 0.1, 1.0]);
    let probe = Probe {
        light_dir: l,
        view_dir: v,
        ..Probe::default()
    };
    let n = [0.0, 0.0, 1.0];
    let k = [0.8, 0.4, 0.2];
    let exponent = 0.25 * 128.0;
    let diff = dot(n, l).max(0.0);
    // Blinn-Phong: H = normalize(L + V).
    let h = normalize([l[0] + v[0], l[1] + v[1], l[2] + v[2]]);
    let spec = dot(n, h).max(0.0).powf(exponent);
    let m = material(&LIT.replace("LIGHTING", "blinn_phong"));
    let c = probe_color(&m, &probe, Emulation::EXACT).unwrap();
    let want: Vec<f64> = (0..3).map(|i| k[i] * diff + spec).collect();
    assert!(close(&c[..3], &want, 1e-12), "blinn {c:?} vs {want:?}");
    // Phong: R = reflect(-L, N).
    let r = [-l[0], -l[1], l[2]];
    let spec = dot(r, v).max(0.0).powf(exponent);
    let m = material(&LIT.replace("LIGHTING", "phong"));
    let c = probe_color(&m, &probe, Emulation::EXACT).unwrap();
    let want: Vec<f64> = (0..3).map(|i| k[i] * diff + spec).collect();
    assert!(close(&c[..3], &want, 1e-12), "phong {c:?} vs {want:?}");
}

#[test]
fn where_methods_fail_the_guards_hold() {
    // Blinn-Phong with L = -V: H would be 0/0; the guard gives no highlight, not NaN.
    let m = material(&LIT.replace("LIGHTING", "blinn_phong"));
    let probe = Probe {
        light_dir: [0.0, 0.6, 0.8],
        view_dir: [0.0, -0.6, -0.8],
        ..Probe::default()
    };
    let c = probe_color(&m, &probe, Emulation::EXACT).unwrap();
    // No highlight: the diffuse and ambient terms alone, k * (I_in * N.L + I_a), N.L = 0.8.
    let k = [0.8, 0.4, 0.2];
    let want: Vec<f64> = (0..3)
        .map(|i| k[i] * (probe.light_color[i] * 0.8 + probe.ambient[i]))
        .collect();
    assert!(close(&c[..3], &want, 1e-12), "L = -V: {c:?} vs {want:?}");
    assert_eq!(c[3], 1.0);
    // Phong with R.V < 0 (light behind the viewer's reflection): no highlight.
    let m = material(&LIT.replace("LIGHTING", "phong"));
    let probe = Probe {
        light_dir: normalize([1.0, 0.0, 1.0]),
        view_dir: normalize([1.0, 0.0, 1.0]),
        ..Probe::default()
    };
    let c = probe_color(&m, &probe, Emulation::EXACT).unwrap();
    let diff = normalize([1.0, 0.0, 1.0])[2];
    assert!(
        close(&c[..3], &[0.8 * diff, 0.4 * diff, 0.2 * diff], 1e-12),
        "{c:?}"
    );
    // Every precision mode stays finite at a high exponent.
    for p in [Precision::Declared, Precision::AllFloat, Precision::Strict] {
        for f16 in [false, true] {
            let m = material(
                &LIT.replace("LIGHTING", "blinn_phong")
                    .replace("0.25 }", "1 }"),
            );
            let c = probe_color(
                &m,
                &Probe {
                    light_dir: normalize([0.01, 0.0, 1.0]),
                    ..Probe::default()
                },
                Emulation::of(p, f16),
            )
            .unwrap();
            assert!(c.iter().all(|x| x.is_finite()), "{p:?} f16={f16}: {c:?}");
        }
    }
}

#[test]
fn node_outputs_and_normal_maps() {
    let text = r#"{ "matgraph": 1, "nodes": {
        "packed": { "op": "constant", "value": [1, 1, 0.5, 1] },
        "rgb": { "op": "normal_unpack", "in": { "packed": "packed" } },
        "ag": { "op": "normal_unpack", "encoding": "ag", "in": { "packed": "packed" } },
        "sum": { "op": "add", "in": { "a": "rgb", "b": "ag" } },
        "out": { "op": "surface_output", "lighting": "unlit", "in": { "albedo": "sum" } } } }"#;
    let m = material(text);
    // rgb: (1, 1, 0) normalised; ag: x = y = 1, x^2 + y^2 > 1, so z = 0, then normalised.
    let s = 1.0 / 2f64.sqrt();
    let rgb = probe_node(&m, "rgb", None, &Probe::default(), Emulation::EXACT).unwrap();
    assert!(close(&rgb, &[s, s, 0.0], 1e-12), "{rgb:?}");
    let ag = probe_node(&m, "ag", None, &Probe::default(), Emulation::EXACT).unwrap();
    assert!(close(&ag, &[s, s, 0.0], 1e-12), "{ag:?}");
    assert!(probe_node(&m, "nope", None, &Probe::default(), Emulation::EXACT).is_err());
}

#[test]
fn fixed_is_quantised_in_strict_mode() {
    let text = r#"{ "matgraph": 1, "properties": { "_A": { "type": "fixed", "default": 0.3 } }, "nodes": {
        "twice": { "op": "multiply", "in": { "a": "@_A", "b": 9 } },
        "out": { "op": "surface_output", "lighting": "unlit", "in": { "alpha": "twice" } } } }"#;
    let m = material(text);
    let exact = probe_node(&m, "twice", None, &Probe::default(), Emulation::EXACT).unwrap();
    assert!((exact[0] - 2.7).abs() < 1e-9);
    // Strict: 0.3 -> 77/256, and the literal 9 takes the port's precision, fixed, so it is
    // clamped to 2 like any fixed value: 77/256 * 2 = 154/256.
    let strict = probe_node(
        &m,
        "twice",
        None,
        &Probe::default(),
        Emulation::of(Precision::Strict, true),
    )
    .unwrap();
    assert_eq!(strict[0], 154.0 / 256.0);
    // As declared, fixed computes like half: no clamp.
    let declared = probe_node(
        &m,
        "twice",
        None,
        &Probe::default(),
        Emulation::of(Precision::Declared, true),
    )
    .unwrap();
    assert!((declared[0] - 2.7).abs() < 2e-3, "{declared:?}");
}

#[test]
fn the_tests_section_runs_on_the_reference() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/simple_surface.json"
    );
    let text = std::fs::read_to_string(path).unwrap();
    let m = material(&text);
    let outcomes = matgraph_reference::unit::run(&m, Emulation::EXACT);
    assert_eq!(outcomes.len(), 3);
    for o in &outcomes {
        assert!(
            o.passed(),
            "{}: {:?} (got {:?})",
            o.name,
            o.failure,
            o.actual
        );
    }
    // A wrong expectation (edited in the document) fails, with the size of the miss.
    let mut doc = matgraph_graph::format::parse(&text).0.expect("parses");
    doc.tests[0].expect[0] += 0.01;
    let wrong = matgraph_graph::check::check(&doc).0.expect("checks");
    let o = &matgraph_reference::unit::run(&wrong, Emulation::EXACT)[0];
    assert!(
        o.failure
            .as_deref()
            .is_some_and(|f| f.contains("off by 1.000e-2")),
        "{o:?}"
    );
}
