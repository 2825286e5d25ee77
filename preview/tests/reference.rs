//! GPU vs CPU reference: every example rendered by wgpu (lavapipe here) and by the f64 reference
//! evaluator, on every mesh, with real textures (a checker with a gradient and an alpha ramp, a
//! bumpy normal map, a data map) and property values that do not saturate, must agree per
//! colour channel over the compared pixels (covered by the mesh, minus a one-pixel band at the
//! silhouette and at the alpha-clip edge): mean, 99th percentile and maximum of the absolute
//! difference within [`BOUNDS`]. A failure writes the actual, expected and difference PNGs under
//! target/image-failures/.

mod common;

use matgraph_codegen::{Options, Precision};
use matgraph_graph::eval::Emulation;
use matgraph_graph::format::{self, SourceDecl};
use matgraph_graph::{Material, PropertyType};
use matgraph_preview::Textures;
use matgraph_reference::scene::{MeshKind, Scene};
use matgraph_reference::texture::{CubeData, TextureData};
use matgraph_reference::{self as reference, Image, Setup, Texture};
use std::path::{Path, PathBuf};

const SIZE: u32 = 96;

/// Bounds on the per-channel absolute difference, in 8-bit steps (1/255), over the compared
/// pixels. Measured worst over every example and mesh on lavapipe, exceptions excluded (table in
/// docs/preview.md): mean 1.00 (rim_light on the plane: a flat colour one step apart everywhere,
/// lavapipe's sRGB encoding), p99 3, max 7. Margins: a quarter step on the mean, one step on p99
/// and max; the max of 8 is what a wrong highlight or a wrong texel must exceed.
const BOUNDS: Bounds = Bounds {
    mean: 1.25,
    p99: 4.0,
    max: 8.0,
};

/// Examples that disagree for a known reason, each with its own measured bound (never a
/// loosened global one): (file stem, mesh or None for every mesh, bounds, cause).
const EXCEPTIONS: &[(&str, Option<MeshKind>, Bounds, &str)] = &[(
    "flat_shaded",
    Some(MeshKind::Sphere),
    // Measured: two pixels, 7 and 14 steps; everything else within 1.
    Bounds {
        mean: 0.25,
        p99: 1.0,
        max: 16.0,
    },
    "two pixel centres lie 8e-4 px from an interior triangle edge, closer than lavapipe's \
         1/256 px vertex snapping, so the GPU shades the neighbouring facet",
)];

#[derive(Copy, Clone, Debug)]
struct Bounds {
    mean: f64,
    p99: f64,
    max: f64,
}

/// Property values that keep the picture away from saturation (the examples' defaults are often
/// white, which makes e.g. `simple_surface` a white disc that compares nothing).
fn overrides(stem: &str) -> Vec<(&'static str, Vec<f64>)> {
    match stem {
        "simple_surface" => vec![
            ("_myColour", vec![0.8, 0.5, 0.3, 1.0]),
            ("_myEmission", vec![0.05, 0.1, 0.15, 1.0]),
        ],
        // Blue 1 saturates wherever the light reaches.
        "vertex_displacement" => vec![("_Color", vec![0.2, 0.5, 0.8, 1.0])],
        _ => vec![],
    }
}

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

// ---------------------------------------------------------------------------------------------
// Textures, generated: deterministic, 64 x 64, with a full mip chain.

const TEX: u32 = 64;

fn q(x: f64) -> u8 {
    (x.clamp(0.0, 1.0) * 255.0).round() as u8
}

fn generate(f: impl Fn(f64, f64) -> [f64; 4], srgb: bool) -> TextureData {
    let mut texels = Vec::with_capacity((TEX * TEX) as usize);
    for y in 0..TEX {
        for x in 0..TEX {
            let (u, v) = ((x as f64 + 0.5) / TEX as f64, (y as f64 + 0.5) / TEX as f64);
            texels.push(f(u, v).map(q));
        }
    }
    TextureData::new(TEX, TEX, texels, srgb)
}

/// Colour: a checker of 8-texel cells in two colours, brighter along u, with alpha ramping
/// between 0 and 1 twice along v (0.5 + 0.5 cos(4 pi v): every mesh shows both ends, and an alpha
/// clip at 0.3 discards bands of the surface).
fn albedo(srgb: bool) -> TextureData {
    generate(
        |u, v| {
            let cell = ((u * 8.0).floor() + (v * 8.0).floor()) as i64 % 2 == 0;
            let c = if cell {
                [0.85, 0.45, 0.25]
            } else {
                [0.2, 0.5, 0.75]
            };
            let g = 0.55 + 0.45 * u;
            let a = 0.5 + 0.5 * (4.0 * std::f64::consts::PI * v).cos();
            [c[0] * g, c[1] * g, c[2] * g, a]
        },
        srgb,
    )
}

/// A normal map of the height field h = sin(4 pi u) sin(6 pi v) / 40 (normals up to 25 degrees
/// off), encoded as n * 0.5 + 0.5
/// in rgb and x again in alpha (DXT5nm reads x from a); r and g differ (other frequencies).
fn normal_map() -> TextureData {
    use std::f64::consts::PI;
    generate(
        |u, v| {
            let (a, b) = (4.0 * PI, 6.0 * PI);
            let dhdu = a * (a * u).cos() * (b * v).sin() / 40.0;
            let dhdv = b * (a * u).sin() * (b * v).cos() / 40.0;
            let l = (dhdu * dhdu + dhdv * dhdv + 1.0).sqrt();
            let n = [-dhdu / l, -dhdv / l, 1.0 / l];
            let e = n.map(|c| c * 0.5 + 0.5);
            [e[0], e[1], e[2], e[0]]
        },
        false,
    )
}

/// Linear data (height in alpha, occlusion or detail in rgb): smooth waves around mid values.
fn data_map() -> TextureData {
    use std::f64::consts::PI;
    generate(
        |u, v| {
            [
                0.5 + 0.3 * (2.0 * PI * 2.0 * u).sin(),
                0.6 + 0.3 * (2.0 * PI * 2.0 * v).cos(),
                0.5 + 0.25 * (2.0 * PI * (u + v)).sin(),
                0.5 + 0.4 * (2.0 * PI * u).sin() * (2.0 * PI * v).sin(),
            ]
        },
        false,
    )
}

/// Properties whose texture feeds a `normal_unpack` (through a `texture_sample`).
fn normal_map_properties(text: &str) -> Vec<String> {
    let (doc, _) = format::parse(text);
    let Some(doc) = doc else { return vec![] };
    let node = |id: &str| doc.nodes.iter().find(|n| n.id == id);
    let input = |n: &format::NodeDecl, port: &str| {
        n.inputs.iter().find_map(|(p, s)| match s {
            SourceDecl::Ref(r) if p == port => Some(r.clone()),
            _ => None,
        })
    };
    let mut out = Vec::new();
    for n in doc.nodes.iter().filter(|n| n.op == "normal_unpack") {
        let Some(packed) = input(n, "packed") else {
            continue;
        };
        let id = packed.split('.').next().unwrap_or_default();
        if let Some(s) = node(id).filter(|s| s.op == "texture_sample")
            && let Some(t) = input(s, "texture")
            && let Some(name) = t.strip_prefix('@')
        {
            out.push(name.split('.').next().unwrap_or_default().to_owned());
        }
    }
    out
}

/// The same texture data for both renderers: per property (reference) and by name (GPU).
fn textures_for(material: &Material, text: &str) -> (Vec<Option<Texture>>, Textures) {
    let normals = normal_map_properties(text);
    let mut gpu = Textures::default();
    let cpu = material
        .properties()
        .iter()
        .map(|p| match p.ty {
            PropertyType::Texture2d => {
                let t = if normals.contains(&p.name) {
                    normal_map()
                } else if p.srgb {
                    albedo(true)
                } else {
                    data_map()
                };
                gpu.images.insert(p.name.clone(), t.clone());
                Some(Texture::Flat(t))
            }
            PropertyType::TextureCube => {
                let c = CubeData::sky(64);
                gpu.cubes.insert(p.name.clone(), c.clone());
                Some(Texture::Cube(c))
            }
            _ => None,
        })
        .collect();
    (cpu, gpu)
}

// ---------------------------------------------------------------------------------------------
// The comparison.

/// The pixels compared: covered by the mesh in the reference, minus every pixel whose 3x3
/// neighbourhood crosses a change of coverage (the silhouette, where rasterisers may differ by a
/// pixel) or of the alpha clip (where alpha is at the threshold and rounding decides).
fn compared(image: &Image) -> Vec<bool> {
    let (w, h) = (image.width as usize, image.height as usize);
    let mut out = vec![false; w * h];
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            if !image.covered[i] {
                continue;
            }
            let mut band = false;
            for ny in y.saturating_sub(1)..=(y + 1).min(h - 1) {
                for nx in x.saturating_sub(1)..=(x + 1).min(w - 1) {
                    let j = ny * w + nx;
                    band |=
                        image.covered[j] != image.covered[i] || image.drawn[j] != image.drawn[i];
                }
            }
            // A pixel at the image border: its outside neighbours are unknown.
            band |= x == 0 || y == 0 || x == w - 1 || y == h - 1;
            out[i] = !band;
        }
    }
    out
}

/// Per colour channel, in 8-bit steps, over the compared pixels.
#[derive(Clone, Debug)]
struct Stats {
    mean: [f64; 3],
    p99: [f64; 3],
    max: [f64; 3],
    pixels: usize,
}

impl Stats {
    fn worst(&self) -> (f64, f64, f64) {
        let m = |a: [f64; 3]| a.iter().cloned().fold(0.0, f64::max);
        (m(self.mean), m(self.p99), m(self.max))
    }

    /// The bounds this exceeds, described.
    fn violations(&self, b: &Bounds) -> Vec<String> {
        let (mean, p99, max) = self.worst();
        let mut v = Vec::new();
        if mean > b.mean {
            v.push(format!("mean {mean:.3} > {}", b.mean));
        }
        if p99 > b.p99 {
            v.push(format!("p99 {p99} > {}", b.p99));
        }
        if max > b.max {
            v.push(format!("max {max} > {}", b.max));
        }
        v
    }
}

fn compare(gpu: &[u8], cpu: &[u8], mask: &[bool]) -> Stats {
    let mut hist = [[0usize; 256]; 3];
    let mut n: usize = 0;
    for (i, _) in mask.iter().enumerate().filter(|(_, m)| **m) {
        n += 1;
        for (k, h) in hist.iter_mut().enumerate() {
            h[gpu[i * 4 + k].abs_diff(cpu[i * 4 + k]) as usize] += 1;
        }
    }
    let stat = |h: &[usize; 256]| {
        let sum: usize = h.iter().enumerate().map(|(d, c)| d * c).sum();
        let max = h.iter().rposition(|c| *c > 0).unwrap_or(0);
        // The smallest d with at least 99% of the values <= d.
        let need = (n * 99).div_ceil(100);
        let mut acc = 0;
        let p99 = h
            .iter()
            .position(|c| {
                acc += c;
                acc >= need
            })
            .unwrap_or(0);
        (sum as f64 / n.max(1) as f64, p99 as f64, max as f64)
    };
    let s = hist.map(|h| stat(&h));
    Stats {
        mean: s.map(|x| x.0),
        p99: s.map(|x| x.1),
        max: s.map(|x| x.2),
        pixels: n,
    }
}

fn diff_image(gpu: &[u8], cpu: &[u8], mask: &[bool]) -> Vec<u8> {
    let mut out = vec![0u8; mask.len() * 4];
    for (i, m) in mask.iter().enumerate() {
        let d = (0..3)
            .map(|k| gpu[i * 4 + k].abs_diff(cpu[i * 4 + k]) as u32)
            .max()
            .unwrap_or(0);
        out[i * 4..i * 4 + 4].copy_from_slice(&[
            (d * 16).min(255) as u8,
            if *m { 0 } else { 64 },
            0,
            255,
        ]);
    }
    out
}

fn save(path: &Path, w: u32, h: u32, rgba: &[u8]) {
    let img = image::RgbaImage::from_raw(w, h, rgba.to_vec()).expect("size");
    img.save(path).expect("write PNG");
}

/// Fraction of compared channel values at 0 or 255 in the reference (a saturated picture
/// compares nothing).
fn saturated(cpu: &[u8], mask: &[bool]) -> f64 {
    let (mut s, mut n) = (0, 0);
    for (i, _) in mask.iter().enumerate().filter(|(_, m)| **m) {
        for k in 0..3 {
            n += 1;
            s += usize::from(cpu[i * 4 + k] == 255 || cpu[i * 4 + k] == 0);
        }
    }
    s as f64 / n.max(1) as f64
}

/// One example on one mesh: the scene, property values and textures both renderers get.
struct Case {
    name: String,
    material: Material,
    /// What the shader computes: the material, or in auto precision its retyped form.
    computed: Material,
    scene: Scene,
    mesh: MeshKind,
    values: Vec<Option<Vec<f64>>>,
    textures: Vec<Option<Texture>>,
    gpu_textures: Textures,
}

fn cases(options: &Options) -> Vec<(matgraph_codegen::Shader, Vec<Case>)> {
    let mut out = Vec::new();
    for path in examples() {
        let text = std::fs::read_to_string(&path).expect("example");
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        let place = matgraph_graph::check::Place::file(&path);
        let (built, diags) = matgraph_codegen::build_at(&text, &place, options);
        let (material, shader) =
            built.unwrap_or_else(|| panic!("{}", diags.render(&path.display().to_string(), &text)));
        let mut values = vec![None; material.properties().len()];
        for (name, v) in overrides(&stem) {
            let i = material
                .properties()
                .iter()
                .position(|p| p.name == name)
                .unwrap_or_else(|| panic!("{stem} has no property {name}"));
            values[i] = Some(v);
        }
        let (textures, gpu_textures) = textures_for(&material, &text);
        let meshes = [MeshKind::Sphere, MeshKind::Cube, MeshKind::Plane].map(|mesh| Case {
            name: format!("{stem}-{mesh:?}"),
            material: material.clone(),
            computed: shader.computed(&material).clone(),
            scene: Scene {
                model: Scene::model_for(mesh),
                ..Scene::default()
            },
            mesh,
            values: values.clone(),
            textures: textures.clone(),
            gpu_textures: gpu_textures.clone(),
        });
        out.push((shader, meshes.into()));
    }
    out
}

fn render_reference(case: &Case, emulation: Emulation, size: u32) -> Image {
    let m = case.mesh.mesh();
    let setup = Setup {
        scene: &case.scene,
        mesh: &m,
        width: size,
        height: size,
        values: &case.values,
        textures: &case.textures,
        emulation,
    };
    reference::render(&case.computed, &setup)
}

fn bounds_for(name: &str, mesh: MeshKind) -> (Bounds, Option<&'static str>) {
    EXCEPTIONS
        .iter()
        .find(|(stem, m, _, _)| {
            name.strip_suffix(&format!("-{mesh:?}")) == Some(*stem)
                && (*m).is_none_or(|k| k == mesh)
        })
        .map(|(_, _, b, why)| (*b, Some(*why)))
        .unwrap_or((BOUNDS, None))
}

#[test]
fn gpu_and_reference_agree_on_every_example() {
    agree_on_every_example(Precision::Declared);
}

/// Auto precision, with f16 where the adapter has it: the reference emulates the retyped
/// program, whose outputs auto keeps within 1/255 of the f32 program's, inside the same bounds.
#[test]
fn gpu_and_reference_agree_on_every_example_in_auto_precision() {
    agree_on_every_example(Precision::Auto);
}

fn agree_on_every_example(precision: Precision) {
    let Some(mut renderer) = common::renderer() else {
        return;
    };
    let options = Options {
        shader_f16: renderer.shader_f16(),
        precision,
        ..Default::default()
    };
    let emulation = Emulation::of(options.precision, options.shader_f16);
    let out_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/image-failures");
    let mut failures = Vec::new();
    let mut worst = [0.0f64; 3];
    eprintln!("| example | mesh | pixels | mean | p99 | max | saturated |");
    for (case, shader) in cases(&options)
        .iter()
        .flat_map(|(s, cases)| cases.iter().map(move |c| (c, s)))
    {
        renderer.set_scene(&case.scene);
        renderer.set_mesh(case.mesh);
        renderer
            .set_material(&case.material, shader, &case.gpu_textures)
            .expect("set_material");
        renderer.set_properties(&case.values).expect("properties");
        let gpu = renderer.render(SIZE, SIZE).expect("render").into_raw();
        let image = render_reference(case, emulation, SIZE);
        let cpu = image.to_srgb8();
        let mask = compared(&image);
        let c = compare(&gpu, &cpu, &mask);
        let sat = saturated(&cpu, &mask);
        let (mean, p99, max) = c.worst();
        let (bounds, exception) = bounds_for(&case.name, case.mesh);
        if exception.is_none() {
            worst = [worst[0].max(mean), worst[1].max(p99), worst[2].max(max)];
        }
        eprintln!(
            "| {} | {:?} | {} | {mean:.3} | {p99} | {max} | {:.0}% |{}",
            case.name.rsplit_once('-').map_or("", |x| x.0),
            case.mesh,
            c.pixels,
            sat * 100.0,
            exception.map_or(String::new(), |e| format!(" exception: {e}"))
        );
        let mut problems = c.violations(&bounds);
        // The comparison must see the surface: enough pixels, and not a saturated picture.
        if c.pixels < 400 {
            problems.push(format!("only {} pixels compared", c.pixels));
        }
        if sat > 0.2 {
            problems.push(format!(
                "{:.0}% of the reference's channels are 0 or 255",
                sat * 100.0
            ));
        }
        if !problems.is_empty() {
            std::fs::create_dir_all(&out_dir).expect("failure dir");
            let name = &case.name;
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
            let diff = diff_image(&gpu, &cpu, &mask);
            save(&out_dir.join(format!("{name}-diff.png")), SIZE, SIZE, &diff);
            failures.push(format!(
                "{name}: {} (per channel r, g, b: mean {:.2?}, p99 {:?}, max {:?})",
                problems.join(", "),
                c.mean,
                c.p99,
                c.max
            ));
        }
    }
    eprintln!(
        "worst (exceptions excluded): mean {:.3}, p99 {}, max {}",
        worst[0], worst[1], worst[2]
    );
    assert!(
        failures.is_empty(),
        "GPU and reference images differ (PNGs in {}):\n{}",
        out_dir.display(),
        failures.join("\n")
    );
}

/// What issue 11 asks of cube reflections at every size (what the other materials achieve).
const CUBE_BOUNDS: Bounds = Bounds {
    mean: 1.0,
    p99: 2.0,
    max: 8.0,
};

/// Cube reflections at several sizes: the smaller the picture, the larger the reflection
/// vector's derivatives and the higher the mip level the GPU picks (the sharp horizon of the
/// generated sky shows a wrong level at once). The reference must pick the same level.
#[test]
fn cube_reflections_agree_at_every_size() {
    let Some(mut renderer) = common::renderer() else {
        return;
    };
    let options = Options {
        shader_f16: renderer.shader_f16(),
        precision: Precision::Declared,
        ..Default::default()
    };
    let emulation = Emulation::of(options.precision, options.shader_f16);
    let (mut failures, mut compared_cases) = (Vec::new(), 0);
    for (shader, cases) in cases(&options)
        .iter()
        .filter(|(_, c)| c[0].name.starts_with("cubemap_fresnel-"))
    {
        for case in cases {
            for size in [64, 128, 256] {
                renderer.set_scene(&case.scene);
                renderer.set_mesh(case.mesh);
                renderer
                    .set_material(&case.material, shader, &case.gpu_textures)
                    .expect("set_material");
                renderer.set_properties(&case.values).expect("properties");
                let gpu = renderer.render(size, size).expect("render").into_raw();
                let image = render_reference(case, emulation, size);
                let mask = compared(&image);
                let c = compare(&gpu, &image.to_srgb8(), &mask);
                let (mean, p99, max) = c.worst();
                eprintln!(
                    "{} at {size} px: {} pixels, mean {mean:.3}, p99 {p99}, max {max}",
                    case.name, c.pixels
                );
                compared_cases += 1;
                let problems = c.violations(&CUBE_BOUNDS);
                if !problems.is_empty() {
                    failures.push(format!(
                        "{} at {size} px: {}",
                        case.name,
                        problems.join(", ")
                    ));
                }
            }
        }
    }
    assert_eq!(
        compared_cases, 9,
        "cubemap_fresnel on three meshes at three sizes"
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

// ---------------------------------------------------------------------------------------------
// The comparison can fail (CPU only).

fn one_case(stem: &str, mesh: MeshKind) -> Case {
    let options = Options {
        shader_f16: false,
        precision: Precision::Declared,
        ..Default::default()
    };
    cases(&options)
        .into_iter()
        .flat_map(|(_, c)| c)
        .find(|c| c.name == format!("{stem}-{mesh:?}"))
        .expect("the example")
}

#[test]
fn the_max_bound_catches_a_small_wrong_highlight() {
    let case = one_case("phong_by_hand", MeshKind::Sphere);
    let emulation = Emulation::of(Precision::Declared, false);
    let image = render_reference(&case, emulation, SIZE);
    let cpu = image.to_srgb8();
    let mask = compared(&image);
    assert!(
        compare(&cpu, &cpu, &mask).violations(&BOUNDS).is_empty(),
        "an image must match itself"
    );
    // 34 pixels (a 6 x 6 block without two corners) in the middle of the sphere, 24 steps
    // brighter: a highlight drawn where there is none.
    let mut wrong = cpu.clone();
    let (cx, cy) = (SIZE as usize / 2 + 8, SIZE as usize / 2 + 8);
    let mut changed = 0;
    for y in cy..cy + 6 {
        for x in cx..cx + 6 {
            if (x, y) == (cx, cy) || (x, y) == (cx + 5, cy + 5) {
                continue;
            }
            let i = y * SIZE as usize + x;
            assert!(mask[i], "the block lies on the compared surface");
            for k in 0..3 {
                wrong[i * 4 + k] = wrong[i * 4 + k].saturating_add(24);
            }
            changed += 1;
        }
    }
    assert_eq!(changed, 34);
    let c = compare(&wrong, &cpu, &mask);
    let v = c.violations(&BOUNDS);
    assert!(
        v.iter().any(|v| v.starts_with("max")),
        "the max bound must catch 34 wrong pixels: {c:?}"
    );
    // The whole-frame statistics alone would not.
    assert!(
        v.iter().all(|v| v.starts_with("max")),
        "only the max bound should fire here: {v:?}"
    );
}

#[test]
fn the_comparison_catches_a_perturbed_formula() {
    // The specular exponent 20% off: what a wrong `pow` or a wrong property load would draw.
    let case = one_case("phong_by_hand", MeshKind::Sphere);
    let emulation = Emulation::of(Precision::Declared, false);
    let good = render_reference(&case, emulation, SIZE);
    let i = case
        .material
        .properties()
        .iter()
        .position(|p| p.name == "_Shininess")
        .expect("_Shininess");
    let mut bad = case;
    let s = bad.material.properties()[i].default[0];
    bad.values[i] = Some(vec![s * 1.2]);
    let wrong = render_reference(&bad, emulation, SIZE);
    let mask = compared(&good);
    let c = compare(&wrong.to_srgb8(), &good.to_srgb8(), &mask);
    assert!(
        !c.violations(&BOUNDS).is_empty(),
        "a 20% wrong exponent must fail the comparison: {c:?}"
    );
}

#[test]
fn textures_differ_in_their_channels_and_alpha_clip_discards() {
    let n = normal_map();
    let l0 = &n.levels[0];
    assert!(
        l0.iter().any(|t| t[0] != t[1]),
        "normal map r != g somewhere"
    );
    assert!(
        l0.iter().all(|t| t[2] > 200),
        "normal map z points out of the surface"
    );
    let a = albedo(true);
    let alphas: Vec<u8> = a.levels[0].iter().map(|t| t[3]).collect();
    assert!(alphas.iter().any(|a| *a < 64) && alphas.iter().any(|a| *a > 192));
    // alpha_clip (clip 0.3) discards part of the surface but not all of it.
    let case = one_case("alpha_clip", MeshKind::Sphere);
    let image = render_reference(&case, Emulation::of(Precision::Declared, false), SIZE);
    let covered = image.covered.iter().filter(|c| **c).count();
    let drawn = image.drawn.iter().filter(|c| **c).count();
    assert!(
        drawn < covered * 9 / 10 && drawn > covered / 10,
        "alpha_clip draws {drawn} of {covered} covered pixels"
    );
    assert_eq!(
        normal_map_properties(
            &std::fs::read_to_string(
                Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/normal_ag.json")
            )
            .expect("example")
        ),
        vec!["_BumpMap".to_owned()]
    );
}
