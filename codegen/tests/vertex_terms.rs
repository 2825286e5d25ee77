//! `"evaluate": "vertex"` (spec section 9): a lighting term computed in `vs_main` and
//! interpolated (Gouraud) against the default per-fragment evaluation (Phong shading). The WGSL
//! computes the term in the vertex stage (naga and tint accept it in every mode), the fragment
//! stage only reads its varying, the reference renders it by evaluating at the vertices and
//! interpolating, and on a coarse mesh it is cheaper and wrong inside a highlight. No GPU here:
//! `preview/tests/reference.rs` holds the GPU to the reference for the examples.

#[path = "common/tint.rs"]
mod tint;

use matgraph_codegen::{Options, Precision, Shader, build, generate_split_at};
use matgraph_graph::Material;
use matgraph_graph::eval::Emulation;
use matgraph_reference::scene::{self, Mesh, MeshKind, Scene};
use matgraph_reference::{Setup, render};
use std::path::Path;

fn example(stem: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../examples/{stem}.json"));
    std::fs::read_to_string(path).expect("example")
}

fn compile(text: &str, options: &Options) -> (Material, Shader) {
    let (built, diags) = build(text, options);
    built.unwrap_or_else(|| panic!("{}", diags.render("test", text)))
}

/// The body of entry point `name` in the generated WGSL.
fn entry<'a>(wgsl: &'a str, name: &str) -> &'a str {
    let start = wgsl
        .find(&format!("fn {name}("))
        .unwrap_or_else(|| panic!("no {name}"));
    let body = &wgsl[start..];
    &body[..body.find("\n}\n").expect("end of the function")]
}

#[test]
fn the_terms_are_computed_in_vs_main_and_read_in_fs_main() {
    let dir = tempfile::tempdir().expect("temp dir");
    for (stem, varyings) in [
        (
            "gouraud_phong",
            &["vt_i_diffuse_out", "vt_i_specular_out"][..],
        ),
        (
            "gouraud_surface",
            &["vt_out_diffuse", "vt_out_specular"][..],
        ),
    ] {
        let text = example(stem);
        let (m, shader) = compile(&text, &Options::default());
        let (vs, fs) = (
            entry(&shader.wgsl, "vs_main"),
            entry(&shader.wgsl, "fs_main"),
        );
        for v in varyings {
            // vs_main returns the Varyings struct, which has the term's member.
            assert!(
                shader.wgsl.contains(&format!(") {v}: ")),
                "{stem}: Varyings carries {v}"
            );
            assert!(fs.contains(&format!("v.{v}")), "{stem}: fs_main reads {v}");
        }
        // The specular power and the lighting vectors are per vertex only.
        assert!(vs.contains(" pow("), "{stem}: the pow is in vs_main");
        for per_vertex in [" pow(", "scene.light_pos", "dot("] {
            assert!(
                !fs.contains(per_vertex),
                "{stem}: fs_main computes {per_vertex}"
            );
        }
        // The layout report says which terms are per vertex, by node.
        let report = shader.layout_report(&m);
        let terms = report["vertex_terms"].as_array().expect("vertex_terms");
        let names: Vec<&str> = terms
            .iter()
            .map(|t| t["varying"].as_str().unwrap())
            .collect();
        let mut want = varyings.to_vec();
        want.sort();
        let mut got = names.clone();
        got.sort();
        assert_eq!(got, want, "{stem}: {report}");
        for t in terms {
            let loc = t["location"].as_u64().unwrap();
            let listed = report["varyings"]
                .as_array()
                .unwrap()
                .iter()
                .any(|v| v["location"].as_u64() == Some(loc) && v["name"] == t["varying"]);
            assert!(listed, "{stem}: {t} is among the varyings");
        }
        tint::tint(dir.path(), &shader.wgsl).unwrap_or_else(|e| panic!("{stem}: tint: {e}"));
        // Every precision mode, with and without f16, split into parts or not, validates.
        for precision in [Precision::Declared, Precision::AllFloat, Precision::Strict] {
            for shader_f16 in [false, true] {
                let options = Options {
                    shader_f16,
                    precision,
                    ..Default::default()
                };
                for split in [usize::MAX, 1] {
                    generate_split_at(&m, &options, split).unwrap_or_else(|d| {
                        panic!("{stem} {options:?} split {split}: {}", d.render("t", &text))
                    });
                }
            }
        }
        let split = generate_split_at(&m, &Options::default(), 1).expect("split");
        tint::tint(dir.path(), &split.wgsl).unwrap_or_else(|e| panic!("{stem} split: tint: {e}"));
    }
}

#[test]
fn fragment_is_the_default_and_changes_nothing() {
    let text = example("phong_by_hand");
    let said = text
        .replace(
            r#""op": "lambert","#,
            r#""op": "lambert", "evaluate": "fragment","#,
        )
        .replace(
            r#""op": "phong","#,
            r#""op": "phong", "evaluate": "fragment","#,
        );
    assert_ne!(said, text);
    let (_, a) = compile(&text, &Options::default());
    let (m, b) = compile(&said, &Options::default());
    assert_eq!(a.wgsl, b.wgsl);
    assert!(b.interface.vertex_terms.is_empty());
    assert_eq!(b.layout_report(&m)["vertex_terms"], serde_json::json!([]));
}

#[test]
fn a_constant_term_needs_no_varying() {
    // Everything given: the term folds to a constant, which interpolates to itself.
    let text = r#"{ "matgraph": 1, "nodes": {
        "d": { "op": "lambert", "evaluate": "vertex",
               "in": { "normal": [0, 0, 1], "light_dir": [0, 0.6, 0.8], "light_color": [1, 1, 1] } },
        "out": { "op": "surface_output", "lighting": "unlit", "in": { "albedo": "d" } } } }"#;
    let (_, shader) = compile(text, &Options::default());
    assert!(shader.interface.vertex_terms.is_empty());
    assert!(shader.wgsl.contains("(0.8f)"), "{}", shader.wgsl);
}

#[test]
fn terms_after_vertex_output_read_the_displaced_normal() {
    // vertex_output replaces the normal with +Y: the per-vertex Lambert term must see it (as the
    // fragment stage would), not the mesh's normal.
    let text = r#"{ "matgraph": 1, "nodes": {
        "vo": { "op": "vertex_output", "in": { "normal": [0, 1, 0] } },
        "d": { "op": "lambert", "evaluate": "vertex" },
        "out": { "op": "surface_output", "lighting": "unlit", "in": { "albedo": "d" } } } }"#;
    let (m, shader) = compile(text, &Options::default());
    let vs = entry(&shader.wgsl, "vs_main");
    assert!(
        vs.contains("(object_normal_matrix * vec4<f32>(vec3<f32>(0f, 1f, 0f), 0f))"),
        "{vs}"
    );
    assert!(!vs.contains("in.normal"), "{vs}");
    // The reference agrees: a flat colour, max(0, L.(0, 1, 0)) everywhere on the sphere.
    let scene = Scene::default();
    let mesh = MeshKind::Sphere.mesh();
    let image = reference_image(&m, &scene, &mesh, 32);
    let l = match scene.light {
        scene::Light::Directional { towards } => towards,
        _ => unreachable!(),
    };
    let w = scene::transform(&scene.normal_matrix(), [0.0, 1.0, 0.0, 0.0]);
    let n = scene::normalize([w[0], w[1], w[2]]);
    let expect = scene::dot(l, n).max(0.0);
    assert!(expect > 0.1, "the light reaches +Y");
    let mut seen = 0;
    for (p, covered) in image.pixels.iter().zip(&image.covered) {
        if *covered {
            // The varying holds f32: one f32 rounding.
            assert!((p[0] - expect).abs() < 1e-7, "{p:?} against {expect}");
            seen += 1;
        }
    }
    assert!(seen > 100);
}

fn reference_image(
    m: &Material,
    scene: &Scene,
    mesh: &Mesh,
    size: u32,
) -> matgraph_reference::Image {
    let values = vec![None; m.properties().len()];
    render(
        m,
        &Setup {
            scene,
            mesh,
            width: size,
            height: size,
            values: &values,
            textures: &[],
            emulation: Emulation::EXACT,
        },
    )
}

/// The fragment stage's naga expression count: what per-pixel work the module asks for.
fn fragment_expressions(shader: &Shader) -> usize {
    let fs = shader
        .module
        .entry_points
        .iter()
        .find(|e| e.name == "fs_main")
        .expect("fs_main");
    fs.function.expressions.len()
}

/// Gouraud Phong against Phong shading on a coarse sphere (12 x 6 quads): cheaper (the fragment
/// stage is a few additions) and wrong inside the highlight (the highlight peaks between
/// vertices, where interpolation cannot bring it back), close elsewhere. On the preview's finer
/// sphere the highlight error shrinks.
#[test]
fn per_vertex_is_cheaper_and_wrong_inside_a_highlight() {
    let fragment = example("phong_by_hand");
    let vertex = example("gouraud_phong");
    let specular_only =
        |t: &str| t.replace(r#""albedo": "phong_sum""#, r#""albedo": "i_specular""#);
    let options = Options::default();
    let (mf, sf) = compile(&fragment, &options);
    let (mv, sv) = compile(&vertex, &options);
    let (ms, _) = compile(&specular_only(&fragment), &options);
    assert!(
        fragment_expressions(&sv) * 2 < fragment_expressions(&sf),
        "per vertex, fs_main has {} expressions against {}",
        fragment_expressions(&sv),
        fragment_expressions(&sf)
    );

    let scene = Scene::default();
    let size = 96;
    let stats = |mesh: &Mesh| {
        let (f, v) = (
            reference_image(&mf, &scene, mesh, size),
            reference_image(&mv, &scene, mesh, size),
        );
        let spec = reference_image(&ms, &scene, mesh, size);
        // Inside the highlight: where Phong shading's specular term is strong.
        let (mut inside, mut outside) = (0.0f64, Vec::new());
        for i in 0..f.pixels.len() {
            if !(f.covered[i] && v.covered[i]) {
                continue;
            }
            let d = (0..3)
                .map(|k| (f.pixels[i][k] - v.pixels[i][k]).abs())
                .fold(0.0, f64::max);
            if spec.pixels[i][0] > 0.3 {
                inside = inside.max(d);
            } else if spec.pixels[i][0] < 0.01 {
                outside.push(d);
            }
        }
        let mean_outside = outside.iter().sum::<f64>() / outside.len() as f64;
        (inside, mean_outside, outside.len())
    };
    let (inside, mean_outside, n) = stats(&scene::sphere(12, 6));
    assert!(n > 1000, "only {n} pixels away from the highlight");
    assert!(
        inside > 0.25,
        "the coarse mesh's highlight differs by only {inside}"
    );
    assert!(
        mean_outside < 0.02,
        "away from the highlight, per vertex should be close: mean {mean_outside}"
    );
    let (fine_inside, _, _) = stats(&MeshKind::Sphere.mesh());
    assert!(
        fine_inside < inside / 2.0,
        "a finer mesh should shrink the highlight's error: {fine_inside} against {inside}"
    );
}

#[test]
fn a_probe_of_a_vertex_term_is_its_value_at_the_point() {
    // What `matgraph test` means for a vertex term: at one point, vertex evaluation equals
    // fragment evaluation of the same inputs.
    let (mf, _) = compile(&example("phong_by_hand"), &Options::default());
    let (mv, _) = compile(&example("gouraud_phong"), &Options::default());
    let probe = matgraph_reference::Probe {
        normal: [0.0, 0.0, 1.0],
        light_dir: [0.0, 0.6, 0.8],
        view_dir: [0.28, 0.0, 0.96],
        ..Default::default()
    };
    for node in ["i_diffuse", "i_specular"] {
        let f = matgraph_reference::probe_node(&mf, node, None, &probe, Emulation::EXACT);
        let v = matgraph_reference::probe_node(&mv, node, None, &probe, Emulation::EXACT);
        assert_eq!(f, v, "{node}");
    }
}

#[test]
fn six_terms_fit_and_a_nested_term_takes_no_varying() {
    // Six per-vertex Lambert terms read by the fragment stage: the most the interface holds.
    let lamberts: Vec<String> = (1..=6)
        .map(|k| {
            format!(
                r#""l{k}": {{ "op": "lambert", "evaluate": "vertex", "in": {{ "albedo": [0.{k}, 0.{k}, 0.{k}] }} }}"#
            )
        })
        .collect();
    let text = format!(
        r#"{{ "matgraph": 1, "nodes": {{ {},
        "s12": {{ "op": "add", "in": {{ "a": "l1", "b": "l2" }} }},
        "s34": {{ "op": "add", "in": {{ "a": "l3", "b": "l4" }} }},
        "s56": {{ "op": "add", "in": {{ "a": "l5", "b": "l6" }} }},
        "s14": {{ "op": "add", "in": {{ "a": "s12", "b": "s34" }} }},
        "s16": {{ "op": "add", "in": {{ "a": "s14", "b": "s56" }} }},
        "nested": {{ "op": "lambert", "evaluate": "vertex", "in": {{ "albedo": [0.9, 0.9, 0.9] }} }},
        "outer": {{ "op": "lambert", "evaluate": "vertex", "in": {{ "light_color": "nested" }} }},
        "sum": {{ "op": "add", "in": {{ "a": "s16", "b": "outer" }} }},
        "out": {{ "op": "surface_output", "lighting": "unlit", "in": {{ "albedo": "s16" }} }} }} }}"#,
        lamberts.join(",\n")
    );
    let (_, shader) = compile(&text, &Options::default());
    assert_eq!(shader.interface.vertex_terms.len(), 6);
    let with_outer = text.replace(r#""albedo": "s16" } }"#, r#""albedo": "sum" } }"#);
    let (m, diags) = matgraph_graph::compile(&with_outer);
    assert!(m.is_none(), "seven terms read by the fragment stage");
    assert!(diags.0.iter().any(|d| d.code == "E0206"), "{diags:?}");
    // The nested term lives inside `outer`'s vertex stage: with five others it fits.
    let five = with_outer.replace(r#""a": "s14", "b": "s56""#, r#""a": "s14", "b": "s14""#);
    let (_, shader) = compile(&five, &Options::default());
    let nodes: Vec<&str> = shader
        .interface
        .vertex_terms
        .iter()
        .map(|t| t.node.as_str())
        .collect();
    assert_eq!(nodes.len(), 5, "{nodes:?}");
    assert!(
        nodes.contains(&"outer") && !nodes.contains(&"nested"),
        "{nodes:?}"
    );
}
