//! Per-vertex terms (`"evaluate": "vertex"`) on the GPU against the CPU reference, which
//! evaluates them at the vertices and interpolates: the GPU agrees with the reference's Gouraud
//! image within the bounds of every material (`reference.rs`), and that agreement means something,
//! because the per-fragment image is measurably further away on the same pixels.

mod common;

use matgraph_codegen::Shader;
use matgraph_graph::Material;
use matgraph_graph::eval::Emulation;
use matgraph_preview::Textures;
use matgraph_reference::scene::{self, MeshKind, Scene};
use matgraph_reference::{Image, Setup};
use std::path::Path;

const SIZE: u32 = 96;

fn example(stem: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../examples/{stem}.json"));
    std::fs::read_to_string(path).expect("example")
}

fn reference(m: &Material, scene: &Scene, mesh: MeshKind, emulation: Emulation) -> Image {
    let values = vec![None; m.properties().len()];
    let mesh = mesh.mesh();
    matgraph_reference::render(
        m,
        &Setup {
            scene,
            mesh: &mesh,
            width: SIZE,
            height: SIZE,
            values: &values,
            textures: &[],
            emulation,
        },
    )
}

/// Covered pixels whose four neighbours are covered too (no silhouette band).
fn interior(image: &Image) -> Vec<bool> {
    let (w, h) = (image.width as usize, image.height as usize);
    (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            x > 0
                && y > 0
                && x + 1 < w
                && y + 1 < h
                && [i, i - 1, i + 1, i - w, i + w]
                    .iter()
                    .all(|&j| image.covered[j])
        })
        .collect()
}

/// (99th percentile, max) of the per-channel difference in 8-bit steps over `mask`.
fn differ(a: &[u8], b: &[u8], mask: &[bool]) -> (u8, u8) {
    let mut d: Vec<u8> = Vec::new();
    for (i, m) in mask.iter().enumerate() {
        if *m {
            d.extend((0..3).map(|k| a[i * 4 + k].abs_diff(b[i * 4 + k])));
        }
    }
    d.sort_unstable();
    let p99 = d[(d.len() * 99 / 100).min(d.len() - 1)];
    (p99, *d.last().expect("pixels"))
}

fn compile(r: &matgraph_preview::Renderer, text: &str) -> (Material, Shader) {
    common::compile(r, text)
}

#[test]
fn gpu_gouraud_matches_the_reference_gouraud_not_phong_shading() {
    let Some(mut renderer) = common::renderer() else {
        return;
    };
    let emulation = Emulation::of(Default::default(), renderer.shader_f16());
    let (mv, sv) = compile(&renderer, &example("gouraud_phong"));
    let (mf, _) = compile(&renderer, &example("phong_by_hand"));
    let mut furthest = 0;
    for mesh in [MeshKind::Sphere, MeshKind::Cube, MeshKind::Plane] {
        let scene = Scene {
            model: Scene::model_for(mesh),
            ..Scene::default()
        };
        renderer.set_scene(&scene);
        renderer.set_mesh(mesh);
        renderer
            .set_material(&mv, &sv, &Textures::default())
            .expect("set_material");
        let gpu = renderer.render(SIZE, SIZE).expect("render").into_raw();
        let gouraud = reference(&mv, &scene, mesh, emulation);
        let phong = reference(&mf, &scene, mesh, emulation);
        let mask = interior(&gouraud);
        let (p99, max) = differ(&gpu, &gouraud.to_srgb8(), &mask);
        let (_, max_phong) = differ(&gpu, &phong.to_srgb8(), &mask);
        eprintln!(
            "{mesh:?}: GPU vs reference Gouraud p99 {p99}, max {max}; vs Phong shading max {max_phong}"
        );
        assert!(
            p99 <= 4 && max <= 8,
            "{mesh:?}: GPU and reference Gouraud differ: p99 {p99}, max {max}"
        );
        furthest = furthest.max(max_phong);
    }
    assert!(
        furthest > 16,
        "per vertex should be visibly different from per pixel on some mesh: max {furthest}"
    );
}

#[test]
fn gpu_terms_read_the_displaced_normal() {
    let Some(mut renderer) = common::renderer() else {
        return;
    };
    let text = r#"{ "matgraph": 1, "nodes": {
        "vo": { "op": "vertex_output", "in": { "normal": [0, 1, 0] } },
        "d": { "op": "lambert", "evaluate": "vertex" },
        "out": { "op": "surface_output", "lighting": "unlit", "in": { "albedo": "d" } } } }"#;
    let (m, s) = compile(&renderer, text);
    let scene = Scene::default();
    renderer.set_scene(&scene);
    renderer.set_mesh(MeshKind::Sphere);
    renderer
        .set_material(&m, &s, &Textures::default())
        .expect("set_material");
    let gpu = renderer.render(SIZE, SIZE).expect("render");
    let l = match scene.light {
        scene::Light::Directional { towards } => towards,
        _ => unreachable!(),
    };
    let w = scene::transform(&scene.normal_matrix(), [0.0, 1.0, 0.0, 0.0]);
    let expect = scene::dot(l, scene::normalize([w[0], w[1], w[2]])).max(0.0);
    let want = common::srgb8(expect);
    let image = reference(&m, &scene, MeshKind::Sphere, Emulation::EXACT);
    let mask = interior(&image);
    let mut seen = 0;
    for (i, m) in mask.iter().enumerate() {
        if *m {
            let p = gpu.as_raw()[i * 4];
            assert!(p.abs_diff(want) <= 1, "pixel {i}: {p} against {want}");
            seen += 1;
        }
    }
    assert!(seen > 1000, "{seen} pixels");
}
