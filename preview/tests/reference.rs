//! GPU vs CPU reference: every example rendered by wgpu (lavapipe here) and by the f64 reference
//! evaluator must agree: mean absolute difference <= 1/255 and 99th percentile <= 4/255 over the
//! colour channels, silhouette pixels excepted. A failure writes the actual, expected and
//! difference PNGs under target/image-failures/.

use matgraph_codegen::{Options, Precision};
use matgraph_graph::eval::Emulation;
use matgraph_graph::reference::{self, Setup};
use matgraph_graph::scene::{MeshKind, Scene};
use matgraph_preview::{Renderer, Textures};
use std::path::{Path, PathBuf};

const SIZE: u32 = 96;

fn examples() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("examples/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    v.sort();
    v
}

/// Pixels next to a change of coverage in the reference image (where rasterisers may differ).
fn silhouette(covered: &[bool], w: usize, h: usize) -> Vec<bool> {
    let mut edge = vec![false; w * h];
    for y in 0..h {
        for x in 0..w {
            let c = covered[y * w + x];
            'n: for dy in -1i64..=1 {
                for dx in -1i64..=1 {
                    let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                    if nx >= 0
                        && ny >= 0
                        && (nx as usize) < w
                        && (ny as usize) < h
                        && covered[ny as usize * w + nx as usize] != c
                    {
                        edge[y * w + x] = true;
                        break 'n;
                    }
                }
            }
        }
    }
    edge
}

struct Comparison {
    mean: f64,
    p99: f64,
}

fn compare(gpu: &[u8], cpu: &[u8], covered: &[bool], w: usize, h: usize) -> (Comparison, Vec<u8>) {
    let edge = silhouette(covered, w, h);
    let mut diffs = Vec::new();
    let mut diff_img = vec![0u8; w * h * 4];
    for i in 0..w * h {
        let d = (0..3)
            .map(|k| (gpu[i * 4 + k] as i32 - cpu[i * 4 + k] as i32).unsigned_abs())
            .max()
            .unwrap_or(0);
        diff_img[i * 4..i * 4 + 4].copy_from_slice(&[
            (d * 16).min(255) as u8,
            if edge[i] { 64 } else { 0 },
            0,
            255,
        ]);
        if !edge[i] {
            for k in 0..3 {
                diffs.push((gpu[i * 4 + k] as f64 - cpu[i * 4 + k] as f64).abs() / 255.0);
            }
        }
    }
    diffs.sort_by(f64::total_cmp);
    let mean = diffs.iter().sum::<f64>() / diffs.len().max(1) as f64;
    let p99 = diffs
        .get(((diffs.len() as f64) * 0.99) as usize)
        .copied()
        .unwrap_or(0.0);
    (Comparison { mean, p99 }, diff_img)
}

fn save(path: &Path, w: u32, h: u32, rgba: &[u8]) {
    let img = image::RgbaImage::from_raw(w, h, rgba.to_vec()).expect("size");
    img.save(path).expect("write PNG");
}

#[test]
fn gpu_and_reference_agree_on_every_example() {
    let mut renderer = Renderer::new().unwrap_or_else(|e| panic!("{e}"));
    let options = Options {
        shader_f16: renderer.shader_f16(),
        precision: Precision::Declared,
    };
    let emulation = Emulation::of(options.precision, options.shader_f16);
    let out_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/image-failures");
    let mut failures = Vec::new();
    for path in examples() {
        let text = std::fs::read_to_string(&path).expect("example");
        let (built, diags) = matgraph_codegen::build(&text, &options);
        let (material, shader) =
            built.unwrap_or_else(|| panic!("{}", diags.render(&path.display().to_string(), &text)));
        // The example's default texture files, the same texels for both renderers.
        let mut textures = Textures::with_sky();
        let load = textures.load_defaults(&material, path.parent().expect("examples/"));
        assert!(load.is_empty(), "{}: {load:?}", path.display());
        let per_property = textures.for_reference(&material);
        for mesh in [MeshKind::Sphere, MeshKind::Cube, MeshKind::Plane] {
            let scene = Scene {
                model: Scene::model_for(mesh),
                ..Scene::default()
            };
            renderer.set_scene(&scene);
            renderer.set_mesh(mesh);
            renderer
                .set_material(&material, &shader, &textures)
                .expect("set_material");
            let gpu = renderer.render(SIZE, SIZE).expect("render").into_raw();
            let m = mesh.mesh();
            let setup = Setup {
                scene: &scene,
                mesh: &m,
                width: SIZE,
                height: SIZE,
                values: &[],
                textures: &per_property,
                emulation,
            };
            let image = reference::render(&material, &setup);
            let cpu = image.to_srgb8();
            let covered: Vec<bool> = image
                .pixels
                .iter()
                .map(|p| *p != scene.background)
                .collect();
            let (c, diff) = compare(&gpu, &cpu, &covered, SIZE as usize, SIZE as usize);
            let name = format!("{}-{mesh:?}", path.file_stem().unwrap().to_string_lossy());
            if c.mean > 1.0 / 255.0 || c.p99 > 4.0 / 255.0 {
                std::fs::create_dir_all(&out_dir).expect("failure dir");
                save(
                    &out_dir.join(format!("{name}-actual.png")),
                    SIZE,
                    SIZE,
                    &gpu,
                );
                save(
                    &out_dir.join(format!("{name}-expected.png")),
                    SIZE,
                    SIZE,
                    &cpu,
                );
                save(&out_dir.join(format!("{name}-diff.png")), SIZE, SIZE, &diff);
                failures.push(format!(
                    "{name}: mean {:.2}/255, p99 {:.2}/255",
                    c.mean * 255.0,
                    c.p99 * 255.0
                ));
            } else {
                eprintln!(
                    "{name}: mean {:.3}/255, p99 {:.2}/255",
                    c.mean * 255.0,
                    c.p99 * 255.0
                );
            }
        }
    }
    assert!(
        failures.is_empty(),
        "GPU and reference images differ (PNGs in {}):\n{}",
        out_dir.display(),
        failures.join("\n")
    );
}
