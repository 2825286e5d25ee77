//! `matgraph bench --out DIR [--quick]`: speed against accuracy (spec section 9).
//!
//! For each lighting model (the examples that show it), each method the material's nodes offer
//! (read from the catalog: every `method` choice, and `evaluate` where a node has it), each
//! precision mode (with and without shader-f16 where the adapter has it) and each preview scene
//! (the sphere, and a plane under a grazing light), one row: the median frame time on one
//! renderer, the SPIR-V instruction counts per stage, raw and weighted (`spirv`), and the error
//! against the f64 reference with exact methods. The hand-written baselines of `benches/` get
//! rows of their own, and the ratios generated / hand-written are printed. Writes
//! `speed_accuracy.csv` and `speed_accuracy.png` (`chart`).

mod chart;
mod half_probe;
pub mod spirv;
pub mod spirv_opt;

use matgraph_codegen::{LightKind, Options, Precision, Shader};
use matgraph_graph::Material;
use matgraph_graph::catalog::{self, SettingKind};
use matgraph_graph::eval::Emulation;
use matgraph_preview::{Renderer, Textures};
use matgraph_reference::scene::{Light, MeshKind, Scene, normalize};
use matgraph_reference::texture::linear_to_srgb;
use std::path::Path;

/// One lighting model: the example that shows it and its hand-written baseline.
struct Model {
    lighting: &'static str,
    material: &'static str,
    text: &'static str,
    baseline: Option<&'static str>,
}

const MODELS: &[Model] = &[
    Model {
        lighting: "lambert",
        material: "simple_surface",
        text: include_str!("../../examples/simple_surface.json"),
        baseline: Some(include_str!("../../benches/lambert.wgsl")),
    },
    Model {
        lighting: "phong",
        material: "phong_by_hand",
        text: include_str!("../../examples/phong_by_hand.json"),
        baseline: Some(include_str!("../../benches/phong.wgsl")),
    },
    Model {
        lighting: "blinn_phong",
        material: "blinn_phong_by_hand",
        text: include_str!("../../examples/blinn_phong_by_hand.json"),
        baseline: None,
    },
    Model {
        lighting: "normal_mapped_blinn_phong",
        material: "bumped_specular",
        text: include_str!("../../examples/bumped_specular.json"),
        baseline: Some(include_str!("../../benches/normal_mapped_blinn_phong.wgsl")),
    },
];

/// The shader interface the baselines share (prepended to each).
const BASELINE_COMMON: &str = include_str!("../../benches/common.wgsl");

/// The texture files the examples above name, embedded so that the bench runs anywhere.
const TEXTURE_FILES: &[(&str, &[u8])] = &[
    (
        "textures/bricks_albedo.png",
        include_bytes!("../../examples/textures/bricks_albedo.png"),
    ),
    (
        "textures/bricks_normal_rgb.png",
        include_bytes!("../../examples/textures/bricks_normal_rgb.png"),
    ),
    (
        "textures/bricks_gloss.png",
        include_bytes!("../../examples/textures/bricks_gloss.png"),
    ),
];

/// The method value of the hand-written rows.
pub const HAND_WRITTEN: &str = "hand-written";

pub struct BenchArgs<'a> {
    pub out: &'a Path,
    pub quick: bool,
    /// Overrides the frame-time image side (tests use a tiny one).
    pub size: Option<u32>,
}

/// Sizes and counts of one run.
#[derive(Copy, Clone)]
struct Plan {
    /// Side of the timed frames.
    timing_size: u32,
    /// Timed frames per row (after `warmup`).
    frames: usize,
    warmup: usize,
    /// Side of the images compared with the reference.
    error_size: u32,
    /// Alternations of generated and hand-written shader for the frame-time ratio.
    rounds: usize,
}

/// A checked material and its shader.
type Compiled = (Material, Shader);

/// A copy of a shader (the module and its validation info are cloned, not parsed again).
fn shader_clone(s: &Shader) -> Result<Shader, String> {
    Ok(s.clone())
}

/// The light kind every scene has (`Any` if they differ).
fn scenes_light(scenes: &[(&str, MeshKind, Scene)]) -> LightKind {
    let kinds: Vec<LightKind> = scenes.iter().map(|(_, _, s)| s.light_kind()).collect();
    match kinds.first() {
        Some(k) if kinds.iter().all(|x| x == k) => *k,
        _ => LightKind::Any,
    }
}

/// The preview scenes: the sphere filling the frame under the default light, and the plane
/// filling the frame under a grazing light (L.N = 0.27).
fn scenes() -> Vec<(&'static str, MeshKind, Scene)> {
    let sphere = Scene {
        eye: [0.0, 0.0, 2.7],
        model: Scene::model_for(MeshKind::Sphere),
        ..Scene::default()
    };
    let plane = Scene {
        eye: [0.0, 0.0, 2.3],
        model: Scene::model_for(MeshKind::Plane),
        light: Light::Directional {
            towards: normalize(matgraph_graph::auto::GRAZING_LIGHT),
        },
        ..Scene::default()
    };
    vec![
        ("sphere", MeshKind::Sphere, sphere),
        ("plane-grazing", MeshKind::Plane, plane),
    ]
}

/// One CSV row.
#[derive(Clone, Debug)]
pub struct Row {
    pub material: String,
    pub lighting: String,
    pub method: String,
    pub evaluate: String,
    pub precision: String,
    pub f16: bool,
    pub scene: String,
    pub adapter: String,
    pub clock: String,
    pub frame_ms: Option<f64>,
    pub instructions_fs: u32,
    pub instructions_vs: u32,
    pub weighted_cost_fs: f64,
    pub weighted_cost_vs: f64,
    /// The fragment stage after `spirv-opt -O` (`spirv_opt`): every instruction, and ALU
    /// operations; `None` where spirv-opt is not installed.
    pub opt_instructions_fs: Option<u32>,
    pub opt_alu_fs: Option<u32>,
    pub error: Error,
    /// Where the error comes from: `gpu` (the GPU's image against the reference),
    /// `reference` (no adapter: the reference evaluator with the row's method and precision
    /// emulated) or `reference-f16` (an f16 row on an adapter that computes half in f32,
    /// `half_probe`: the GPU's image moved by the reference's f16 emulation less its f32).
    pub error_source: &'static str,
}

/// Error against the f64 reference with exact methods, in sRGB-encoded [0, 1] display values,
/// over the covered pixels less a one-pixel silhouette band.
#[derive(Copy, Clone, Debug, Default)]
pub struct Error {
    pub max_abs: f64,
    pub mean_abs: f64,
    pub psnr_db: f64,
    /// Share of the compared pixels with a channel off by more than 1/255.
    pub share_over_1_255: f64,
    pub pixels: usize,
}

/// A material variant: the document with one method (and evaluation stage) set on every node
/// that offers it.
struct Variant {
    method: String,
    evaluate: String,
    text: String,
}

/// The values a node setting offers, from the catalog, in catalog order, `auto` left out.
fn choices(op: &str, setting: &str) -> Vec<&'static str> {
    catalog::lookup(op)
        .and_then(|d| d.setting(setting))
        .map(|s| match s.kind {
            SettingKind::Choice(c) => c.iter().copied().filter(|c| *c != "auto").collect(),
            _ => vec![],
        })
        .unwrap_or_default()
}

/// Every variant of `text`: each value of `method` that some node offers (set on each node that
/// offers it, the others keep `exact`), times each value of `evaluate` likewise.
fn variants(text: &str) -> Result<Vec<Variant>, String> {
    let doc: serde_json::Value =
        serde_json::from_str(text).map_err(|e| format!("bad example: {e}"))?;
    let nodes = doc
        .get("nodes")
        .and_then(|n| n.as_object())
        .ok_or("an example without nodes")?;
    let offered = |setting: &str| {
        let mut all: Vec<&'static str> = Vec::new();
        for node in nodes.values() {
            if let Some(op) = node.get("op").and_then(|o| o.as_str()) {
                for c in choices(op, setting) {
                    if !all.contains(&c) {
                        all.push(c);
                    }
                }
            }
        }
        all
    };
    let mut methods = offered("method");
    if methods.is_empty() {
        methods.push("exact");
    }
    let mut stages = offered("evaluate");
    if stages.is_empty() {
        stages.push("fragment");
    }
    let mut out = Vec::new();
    for method in &methods {
        for stage in &stages {
            let mut doc = doc.clone();
            if let Some(nodes) = doc.get_mut("nodes").and_then(|n| n.as_object_mut()) {
                for node in nodes.values_mut() {
                    let op = node.get("op").and_then(|o| o.as_str()).unwrap_or("");
                    let set = |name: &str, value: &str| {
                        choices(op, name)
                            .contains(&value)
                            .then(|| serde_json::Value::from(value))
                    };
                    let (m, e) = (set("method", method), set("evaluate", stage));
                    if let Some(obj) = node.as_object_mut() {
                        if let Some(m) = m {
                            obj.insert("method".into(), m);
                        } else if obj.contains_key("method") {
                            obj.insert("method".into(), "exact".into());
                        }
                        if let Some(e) = e {
                            obj.insert("evaluate".into(), e);
                        }
                    }
                }
            }
            out.push(Variant {
                method: method.to_string(),
                evaluate: stage.to_string(),
                text: serde_json::to_string_pretty(&doc).map_err(|e| e.to_string())?,
            });
        }
    }
    Ok(out)
}

/// The precision modes: every mode, without and (where the target has it) with shader-f16.
fn precisions(f16: bool) -> Vec<(Precision, bool)> {
    let modes = [
        Precision::Declared,
        Precision::AllFloat,
        Precision::Strict,
        Precision::Auto,
    ];
    let mut out: Vec<(Precision, bool)> = modes.iter().map(|p| (*p, false)).collect();
    if f16 {
        out.extend(modes.iter().map(|p| (*p, true)));
    }
    out
}

fn precision_name(p: Precision) -> &'static str {
    p.name()
}

/// The examples' texture files, decoded.
fn textures(material: &Material) -> Result<Textures, String> {
    let mut t = Textures::with_sky();
    for p in material.properties() {
        if let Some(file) = p.texture_files.first() {
            let bytes = TEXTURE_FILES
                .iter()
                .find(|(name, _)| name == file)
                .map(|(_, b)| *b)
                .ok_or_else(|| format!("the bench has no embedded copy of `{file}`"))?;
            let data = matgraph_preview::decode_png(bytes, p.srgb)?;
            t.images.insert(p.name.clone(), data);
        }
    }
    Ok(t)
}

fn compile(text: &str, options: &Options) -> Result<(Material, Shader), String> {
    let (result, diags) = matgraph_codegen::build(text, options);
    result.ok_or_else(|| {
        diags
            .iter()
            .map(|d| d.message.clone())
            .collect::<Vec<_>>()
            .join("; ")
    })
}

/// The generated shader with its WGSL replaced by a hand-written one of the same interface.
fn baseline_shader(generated: &Shader, wgsl: &str) -> Result<Shader, String> {
    let wgsl = format!("{BASELINE_COMMON}\n{wgsl}");
    let (module, info) = matgraph_codegen::validate(&wgsl, false)
        .map_err(|(e, _)| format!("a hand-written baseline does not validate: {e}"))?;
    Ok(Shader {
        wgsl,
        module,
        info,
        layout: generated.layout.clone(),
        interface: generated.interface.clone(),
        auto_precision: None,
    })
}

/// The pixels compared: covered in the reference, less those whose 3x3 neighbourhood crosses the
/// silhouette (rasterisers may differ by a pixel there) or the image border.
/// The CPU reference's image of `material` on one mesh and scene, at `size` x `size`, with the
/// property defaults and the given precision emulation.
fn reference_image(
    material: &Material,
    textures: &[Option<matgraph_reference::Texture>],
    (mesh, scene): (MeshKind, &Scene),
    size: u32,
    emulation: Emulation,
) -> matgraph_reference::Image {
    let m = mesh.mesh();
    let setup = matgraph_reference::Setup {
        scene,
        mesh: &m,
        width: size,
        height: size,
        values: &[],
        textures,
        emulation,
    };
    matgraph_reference::render(material, &setup)
}

fn compared(image: &matgraph_reference::Image) -> Vec<bool> {
    let (w, h) = (image.width as usize, image.height as usize);
    let mut out = vec![false; w * h];
    for y in 1..h.saturating_sub(1) {
        for x in 1..w.saturating_sub(1) {
            let i = y * w + x;
            out[i] = image.covered[i]
                && (y - 1..=y + 1).all(|ny| (x - 1..=x + 1).all(|nx| image.covered[ny * w + nx]));
        }
    }
    out
}

/// The reference image as display values (sRGB-encoded, clamped), per pixel RGB.
fn display(image: &matgraph_reference::Image) -> Vec<[f64; 3]> {
    image
        .pixels
        .iter()
        .map(|p| std::array::from_fn(|c| linear_to_srgb(p[c].clamp(0.0, 1.0))))
        .collect()
}

fn error_of(reference: &[[f64; 3]], mask: &[bool], image: &[[f64; 3]]) -> Error {
    let (mut max, mut sum, mut sq, mut over, mut n) = (0f64, 0.0, 0.0, 0usize, 0usize);
    for ((r, g), m) in reference.iter().zip(image).zip(mask) {
        if !m {
            continue;
        }
        n += 1;
        let mut pixel_max = 0f64;
        for c in 0..3 {
            let d = (r[c] - g[c]).abs();
            pixel_max = pixel_max.max(d);
            sum += d;
            sq += d * d;
        }
        max = max.max(pixel_max);
        // A hair above 1/255 so that an exact 8-bit step is not counted.
        if pixel_max > 1.0 / 255.0 + 1e-9 {
            over += 1;
        }
    }
    let n_f = n.max(1) as f64;
    let mse = sq / (3.0 * n_f);
    Error {
        max_abs: max,
        mean_abs: sum / (3.0 * n_f),
        psnr_db: if mse > 0.0 {
            10.0 * (1.0 / mse).log10()
        } else {
            f64::INFINITY
        },
        share_over_1_255: over as f64 / n_f,
        pixels: n,
    }
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    Some(if v.len() % 2 == 1 {
        v[m]
    } else {
        (v[m - 1] + v[m]) / 2.0
    })
}

impl Plan {
    /// `--size` (tests), `--quick`, or the full run.
    fn of(args: &BenchArgs) -> Plan {
        match (args.quick, args.size) {
            (_, Some(s)) => Plan {
                timing_size: s,
                frames: 5,
                warmup: 1,
                error_size: 48,
                rounds: 1,
            },
            (true, None) => Plan {
                timing_size: 256,
                frames: 15,
                warmup: 2,
                error_size: 64,
                rounds: 3,
            },
            (false, None) => Plan {
                timing_size: 1024,
                frames: 60,
                warmup: 5,
                error_size: 256,
                rounds: 8,
            },
        }
    }
}

/// A scene the bench draws: its name, mesh and scene.
type BenchScene = (&'static str, MeshKind, Scene);

/// Per model and scene: the exact reference's display pixels and the mask of pixels compared.
type References = Vec<Vec<(Vec<[f64; 3]>, Vec<bool>)>>;

/// One material measured: a model, one variant of its methods (`None`: its hand-written
/// baseline), a precision mode and whether half values are f16.
struct Case<'m> {
    model: &'m Model,
    variant: Option<Variant>,
    precision: Precision,
    f16: bool,
}

/// Runs the bench. Returns the rows and the notes printed after the table.
pub fn run(args: &BenchArgs) -> Result<Vec<Row>, String> {
    let plan = Plan::of(args);
    std::fs::create_dir_all(args.out)
        .map_err(|e| format!("cannot create `{}`: {e}", args.out.display()))?;
    let mut renderer = open_renderer();
    let adapter = renderer
        .as_ref()
        .map(|r| r.adapter_description())
        .unwrap_or_else(|| "none".into());
    let f16 = renderer.as_ref().is_none_or(|r| r.shader_f16());
    // Where the adapter takes shader-f16 but computes in f32, the GPU's image of an f16 row
    // shows f32's error: those rows take their error from the reference emulating f16.
    let half = match renderer.as_mut() {
        Some(r) => half_probe::probe(r)?,
        None => half_probe::Half::Absent,
    };
    if half == half_probe::Half::ComputedInF32 {
        eprintln!(
            "note: `{adapter}` takes shader-f16 but computes half in f32 (the half probe): the f16 \
             rows' error comes from the reference emulating f16 (error_source reference-f16)"
        );
    }
    let scenes = scenes();
    let spirv_opt = spirv_opt::available();
    if !spirv_opt {
        eprintln!(
            "note: spirv-opt not found (apt-get install spirv-tools): the counts after spirv-opt -O are left empty"
        );
    }
    // Plan every case first, so that the progress bar knows its length.
    let cases = cases(f16)?;
    let progress = progress_bar((cases.len() * scenes.len()) as u64);
    let references = references(&scenes, &plan, &progress)?;
    let mut m = Measure {
        plan,
        // Every module is built for the light its scenes have (all of them directional), as
        // an engine that knows its sun builds it (`--light directional`).
        light: scenes_light(&scenes),
        scenes: &scenes,
        references: &references,
        adapter: &adapter,
        half,
        spirv_opt,
        progress: &progress,
        rows: Vec::new(),
        notes: Vec::new(),
        seen_code: Vec::new(),
        pairs: Vec::new(),
    };
    for case in &cases {
        m.case(renderer.as_mut(), case)?;
    }
    progress.finish_and_clear();
    let ratios = match renderer.as_mut() {
        Some(r) => interleaved_ratios(r, &m.pairs, &scenes, &plan)?,
        None => Vec::new(),
    };
    write_report(args, &m.rows, &m.notes, &ratios, &adapter)?;
    Ok(m.rows)
}

/// The preview renderer, or none (then the bench measures without frame times).
fn open_renderer() -> Option<Renderer> {
    match Renderer::new() {
        Ok(r) => Some(r),
        Err(e) => {
            eprintln!(
                "note: {e}\nnote: no GPU: the bench measures instruction counts and the error of \
                 each method on the reference evaluator (its precision emulated), without frame times"
            );
            None
        }
    }
}

/// Every model in every method variant and precision mode, and each model's hand-written
/// baseline.
fn cases(f16: bool) -> Result<Vec<Case<'static>>, String> {
    let mut cases = Vec::new();
    for model in MODELS {
        for v in variants(model.text)? {
            for (p, h) in precisions(f16) {
                cases.push(Case {
                    model,
                    variant: Some(Variant {
                        method: v.method.clone(),
                        evaluate: v.evaluate.clone(),
                        text: v.text.clone(),
                    }),
                    precision: p,
                    f16: h,
                });
            }
        }
        if model.baseline.is_some() {
            cases.push(Case {
                model,
                variant: None,
                precision: Precision::AllFloat,
                f16: false,
            });
        }
    }
    Ok(cases)
}

/// The reference with exact methods, once per model and scene.
fn references(
    scenes: &[BenchScene],
    plan: &Plan,
    progress: &indicatif::ProgressBar,
) -> Result<References, String> {
    let mut references = Vec::new();
    for model in MODELS {
        // Exact methods and per-pixel evaluation, whatever the example itself asks for.
        let exact = variants(model.text)?
            .into_iter()
            .find(|v| v.method == "exact" && v.evaluate == "fragment")
            .ok_or_else(|| format!("{}: no exact variant", model.material))?;
        let (material, _) = compile(&exact.text, &Options::default())
            .map_err(|e| format!("{}: {e}", model.material))?;
        let tex = textures(&material)?;
        let per_property = tex.for_reference(&material);
        let mut per_scene = Vec::new();
        for (_, mesh, scene) in scenes {
            progress.set_message(format!("reference {}", model.material));
            let image = reference_image(
                &material,
                &per_property,
                (*mesh, scene),
                plan.error_size,
                Emulation::EXACT,
            );
            per_scene.push((display(&image), compared(&image)));
        }
        references.push(per_scene);
    }
    Ok(references)
}

/// What one frame measurement found: the median frame time and its clock, the error against
/// the reference, and what drew the image compared (`gpu` or `reference`).
type Measured = (Option<f64>, String, Error, &'static str);

/// The run under way: what every case reads, and what the cases found so far.
struct Measure<'a> {
    plan: Plan,
    light: LightKind,
    scenes: &'a [BenchScene],
    references: &'a References,
    adapter: &'a str,
    /// How the adapter computes half (`half_probe`).
    half: half_probe::Half,
    spirv_opt: bool,
    progress: &'a indicatif::ProgressBar,
    rows: Vec<Row>,
    notes: Vec<String>,
    /// (model, precision, f16, WGSL) of every case measured, to leave out repeats.
    seen_code: Vec<(usize, Precision, bool, String)>,
    /// (model index, generated, hand-written) for the interleaved frame-time ratio.
    pairs: Vec<(usize, Compiled, Option<Compiled>)>,
}

impl Measure<'_> {
    /// Compiles one case, counts its instructions and measures it in every scene (one row
    /// each); a case that does not compile, or compiles to a row's code again, is a note.
    fn case(&mut self, mut renderer: Option<&mut Renderer>, case: &Case) -> Result<(), String> {
        let model_index = MODELS
            .iter()
            .position(|m| std::ptr::eq(m, case.model))
            .unwrap_or(0);
        let options = Options {
            shader_f16: case.f16,
            precision: case.precision,
            light: self.light,
        };
        let (text, method, evaluate) = match &case.variant {
            Some(v) => (v.text.as_str(), v.method.clone(), v.evaluate.clone()),
            None => (case.model.text, HAND_WRITTEN.to_owned(), "fragment".into()),
        };
        let mode = format!(
            "{}{}",
            precision_name(case.precision),
            if case.f16 { "+f16" } else { "" }
        );
        let compiled = compile(text, &options).and_then(|(material, shader)| {
            match (case.variant.is_none(), case.model.baseline) {
                (true, Some(wgsl)) => Ok((material.clone(), baseline_shader(&shader, wgsl)?)),
                _ => Ok((material, shader)),
            }
        });
        let (material, shader) = match compiled {
            Ok(x) => x,
            Err(e) => {
                self.notes.push(format!(
                    "{} method {method}, evaluate {evaluate}: skipped ({e})",
                    case.model.material
                ));
                self.progress.inc(self.scenes.len() as u64);
                return Ok(());
            }
        };
        // A method no node of this material uses compiles to the same code as another: one
        // row is enough (Lambert has no pow, whatever `method` says).
        let code = (model_index, case.precision, case.f16, shader.wgsl.clone());
        if self.seen_code.contains(&code) {
            self.notes.push(format!(
                "{} method {method}, evaluate {evaluate}, {mode}: the same code as a row above, left out",
                case.model.material,
            ));
            self.progress.inc(self.scenes.len() as u64);
            return Ok(());
        }
        self.seen_code.push(code);
        let (vs, fs) = spirv::stage_counts(&shader)?;
        let opt = self.optimised_counts(&shader, case, &method, &mode);
        let tex = textures(&material)?;
        if case.model.baseline.is_some() {
            let exact_float = case.precision == Precision::AllFloat
                && !case.f16
                && method == "exact"
                && evaluate == "fragment";
            self.remember_pair(model_index, case, exact_float, &material, &shader)?;
        }
        let mut gpu_ready = false;
        if let Some(r) = renderer.as_mut() {
            r.set_material(&material, &shader, &tex)
                .map_err(|e| format!("{}: {e}", case.model.material))?;
            gpu_ready = true;
        }
        for (k, (scene_name, mesh, scene)) in self.scenes.iter().enumerate() {
            self.progress.set_message(format!(
                "{} {method} {mode} {scene_name}",
                case.model.material
            ));
            let gpu = renderer.as_deref_mut().filter(|_| gpu_ready);
            // The program the reference emulates: auto precision's retyped material.
            let computed = shader.computed(&material);
            let (frame_ms, clock, error, source) =
                self.measure(gpu, case, computed, &tex, (*mesh, scene), model_index, k)?;
            self.rows.push(Row {
                material: case.model.material.into(),
                lighting: case.model.lighting.into(),
                method: method.clone(),
                evaluate: evaluate.clone(),
                precision: precision_name(case.precision).into(),
                f16: case.f16,
                scene: scene_name.to_string(),
                adapter: self.adapter.to_owned(),
                clock,
                frame_ms,
                instructions_fs: fs.instructions,
                instructions_vs: vs.instructions,
                weighted_cost_fs: fs.weighted,
                weighted_cost_vs: vs.weighted,
                opt_instructions_fs: opt.map(|c| c.total),
                opt_alu_fs: opt.map(|c| c.alu),
                error,
                error_source: source,
            });
            self.progress.inc(1);
        }
        Ok(())
    }

    /// The fragment counts after `spirv-opt -O`, when it is installed. Its validator refuses
    /// some of naga's f16 modules (a 16-bit storage capability without its extension): such a
    /// row has no count, and a note says why.
    fn optimised_counts(
        &mut self,
        shader: &Shader,
        case: &Case,
        method: &str,
        mode: &str,
    ) -> Option<spirv_opt::OptCounts> {
        if !self.spirv_opt {
            return None;
        }
        spirv_opt::fragment_counts(&shader.module, &shader.info)
            .map_err(|e| {
                self.notes.push(format!(
                    "{} method {method}, {mode}: no count after spirv-opt ({e})",
                    case.model.material,
                ))
            })
            .ok()
    }

    /// Keeps the generated exact all-float shader of a model with a baseline, and the
    /// baseline itself beside it, for the interleaved ratio.
    fn remember_pair(
        &mut self,
        model_index: usize,
        case: &Case,
        exact_float: bool,
        material: &Material,
        shader: &Shader,
    ) -> Result<(), String> {
        if exact_float {
            self.pairs
                .push((model_index, (material.clone(), shader_clone(shader)?), None));
        } else if case.variant.is_none()
            && let Some(p) = self.pairs.iter_mut().find(|p| p.0 == model_index)
        {
            p.2 = Some((material.clone(), shader_clone(shader)?));
        }
        Ok(())
    }

    /// One scene of one case: frame times and the GPU image's error where there is a GPU,
    /// else the error of the reference evaluator with the case's precision emulated.
    #[allow(clippy::too_many_arguments)]
    fn measure(
        &self,
        gpu: Option<&mut Renderer>,
        case: &Case,
        material: &Material,
        tex: &Textures,
        (mesh, scene): (MeshKind, &Scene),
        model_index: usize,
        scene_index: usize,
    ) -> Result<Measured, String> {
        let plan = &self.plan;
        let (reference, mask) = &self.references[model_index][scene_index];
        // The reference's display values of the program, with half rounded as f16 (`f16`) or
        // as f32.
        let emulated = |f16: bool| {
            display(&reference_image(
                material,
                &tex.for_reference(material),
                (mesh, scene),
                plan.error_size,
                Emulation::of(case.precision, f16),
            ))
        };
        // An f16 row on an adapter that computes half in f32: the GPU's image moved by what f16
        // changes on the reference (its f16 emulation less its f32 one), stored in 8 bits. It
        // keeps the GPU's own differences from the reference (filtering, 8-bit texels) that the
        // f32 rows beside it show, and adds half's.
        let with_f16 = |gpu: &[[f64; 3]]| -> Vec<[f64; 3]> {
            let (h, f) = (emulated(true), emulated(false));
            gpu.iter()
                .zip(h.iter().zip(&f))
                .map(|(g, (h, f))| {
                    std::array::from_fn(|c| {
                        ((g[c] + h[c] - f[c]).clamp(0.0, 1.0) * 255.0).round() / 255.0
                    })
                })
                .collect()
        };
        Ok(match gpu {
            Some(r) => {
                r.set_mesh(mesh);
                r.set_scene(scene);
                let (times, clock) = r
                    .frame_times(
                        plan.timing_size,
                        plan.timing_size,
                        plan.warmup + plan.frames,
                    )
                    .map_err(|e| e.to_string())?;
                let image = r
                    .render(plan.error_size, plan.error_size)
                    .map_err(|e| e.to_string())?;
                let pixels: Vec<[f64; 3]> = image
                    .pixels()
                    .map(|p| std::array::from_fn(|c| p.0[c] as f64 / 255.0))
                    .collect();
                let (error, source) = if case.f16 && self.half == half_probe::Half::ComputedInF32 {
                    (
                        error_of(reference, mask, &with_f16(&pixels)),
                        "reference-f16",
                    )
                } else {
                    (error_of(reference, mask, &pixels), "gpu")
                };
                (
                    median(times[plan.warmup..].to_vec()),
                    clock.name().to_owned(),
                    error,
                    source,
                )
            }
            None => (
                None,
                "none".to_owned(),
                error_of(reference, mask, &emulated(case.f16)),
                "reference",
            ),
        })
    }
}

/// Generated against hand-written frame time, measured in alternation so that the load of a
/// shared machine falls on both alike: (material, scene, generated ms, hand-written ms).
fn interleaved_ratios(
    r: &mut Renderer,
    pairs: &[(usize, Compiled, Option<Compiled>)],
    scenes: &[BenchScene],
    plan: &Plan,
) -> Result<Vec<(&'static str, &'static str, f64, f64)>, String> {
    let mut ratios = Vec::new();
    for (model_index, generated, hand) in pairs {
        let Some(hand) = hand else { continue };
        let model = &MODELS[*model_index];
        let tex = textures(&generated.0)?;
        for (scene_name, mesh, scene) in scenes {
            let (mut g, mut h) = (Vec::new(), Vec::new());
            for _ in 0..plan.rounds {
                for (which, (material, shader)) in [(&mut g, generated), (&mut h, hand)] {
                    r.set_material(material, shader, &tex)
                        .map_err(|e| e.to_string())?;
                    r.set_mesh(*mesh);
                    r.set_scene(scene);
                    let (times, _) = r
                        .frame_times(plan.timing_size, plan.timing_size, 1 + plan.frames / 3)
                        .map_err(|e| e.to_string())?;
                    which.extend_from_slice(&times[1..]);
                }
            }
            if let (Some(g), Some(h)) = (median(g), median(h)) {
                ratios.push((model.material, *scene_name, g, h));
            }
        }
    }
    Ok(ratios)
}

/// Writes the CSV and the chart (atomically) and prints the summary and the notes.
fn write_report(
    args: &BenchArgs,
    rows: &[Row],
    notes: &[String],
    ratios: &[(&str, &str, f64, f64)],
    adapter: &str,
) -> Result<(), String> {
    let csv = to_csv(rows);
    let csv_path = args.out.join("speed_accuracy.csv");
    matgraph_codegen::fs::write_atomic(&csv_path, csv.as_bytes())
        .map_err(|e| format!("cannot write `{}`: {e}", csv_path.display()))?;
    let png = chart::draw(rows, adapter)?;
    let png_path = args.out.join("speed_accuracy.png");
    matgraph_codegen::fs::write_atomic(&png_path, &png)
        .map_err(|e| format!("cannot write `{}`: {e}", png_path.display()))?;
    println!("{}", summary(rows, ratios));
    for n in notes {
        println!("note: {n}");
    }
    println!(
        "wrote {} ({} rows) and {}",
        csv_path.display(),
        rows.len(),
        png_path.display()
    );
    Ok(())
}

/// A progress bar on a terminal's standard error; hidden otherwise.
fn progress_bar(len: u64) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(len);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} {elapsed_precise} {msg}")
    {
        bar.set_style(style);
    }
    bar
}

/// CSV columns, in order.
pub const COLUMNS: &[&str] = &[
    "material",
    "lighting",
    "method",
    "evaluate",
    "precision",
    "f16",
    "scene",
    "adapter",
    "clock",
    "frame_ms",
    "instructions_fs",
    "instructions_vs",
    "weighted_cost_fs",
    "weighted_cost_vs",
    "opt_instructions_fs",
    "opt_alu_fs",
    "max_abs_err",
    "mean_abs_err",
    "psnr_db",
    "share_over_1_255",
    "pixels",
    "error_source",
    "on_front",
];

fn to_csv(rows: &[Row]) -> String {
    let mut out = COLUMNS.join(",");
    out.push('\n');
    let quote = |s: &str| {
        if s.contains([',', '"', '\n']) {
            format!("\"{}\"", s.replace('"', "\"\""))
        } else {
            s.to_owned()
        }
    };
    let front = chart::on_front(rows);
    for (r, on_front) in rows.iter().zip(front) {
        let fields = [
            quote(&r.material),
            quote(&r.lighting),
            quote(&r.method),
            quote(&r.evaluate),
            quote(&r.precision),
            r.f16.to_string(),
            quote(&r.scene),
            quote(&r.adapter),
            quote(&r.clock),
            r.frame_ms.map(|t| format!("{t:.4}")).unwrap_or_default(),
            r.instructions_fs.to_string(),
            r.instructions_vs.to_string(),
            format!("{:.0}", r.weighted_cost_fs),
            format!("{:.0}", r.weighted_cost_vs),
            r.opt_instructions_fs
                .map(|n| n.to_string())
                .unwrap_or_default(),
            r.opt_alu_fs.map(|n| n.to_string()).unwrap_or_default(),
            format!("{:.6}", r.error.max_abs),
            format!("{:.6}", r.error.mean_abs),
            if r.error.psnr_db.is_finite() {
                format!("{:.2}", r.error.psnr_db)
            } else {
                "inf".into()
            },
            format!("{:.6}", r.error.share_over_1_255),
            r.error.pixels.to_string(),
            r.error_source.to_owned(),
            on_front.to_string(),
        ];
        out.push_str(&fields.join(","));
        out.push('\n');
    }
    out
}

/// The generated / hand-written ratios (exact, all-float, no f16: what the baselines are), per
/// model and scene, and the cheapest accurate method per model.
fn summary(rows: &[Row], ratios: &[(&str, &str, f64, f64)]) -> String {
    let mut out = String::from(
        "generated / hand-written (exact methods, all-float; frame times measured in alternation):\n  material               scene          instr_fs  opt_fs  opt_alu_fs  weighted_fs  frame_ms (generated, hand-written)\n",
    );
    for hand in rows.iter().filter(|r| r.method == HAND_WRITTEN) {
        let Some(generated) = rows.iter().find(|r| {
            r.material == hand.material
                && r.scene == hand.scene
                && r.method == "exact"
                && r.evaluate == hand.evaluate
                && r.precision == "all-float"
                && !r.f16
        }) else {
            continue;
        };
        let ratio = |a: f64, b: f64| {
            if b > 0.0 {
                format!("{:.2}", a / b)
            } else {
                "-".into()
            }
        };
        let opt_ratio = |g: Option<u32>, h: Option<u32>| match (g, h) {
            (Some(g), Some(h)) => ratio(g as f64, h as f64),
            _ => "-".into(),
        };
        out.push_str(&format!(
            "  {:<22} {:<14} {:>8}  {:>6}  {:>10}  {:>11}  {:>8}\n",
            hand.material,
            hand.scene,
            ratio(
                generated.instructions_fs as f64,
                hand.instructions_fs as f64
            ),
            opt_ratio(generated.opt_instructions_fs, hand.opt_instructions_fs),
            opt_ratio(generated.opt_alu_fs, hand.opt_alu_fs),
            ratio(generated.weighted_cost_fs, hand.weighted_cost_fs),
            match ratios
                .iter()
                .find(|r| r.0 == hand.material && r.1 == hand.scene)
            {
                Some((_, _, g, h)) => format!("{} ({g:.3} ms, {h:.3} ms)", ratio(*g, *h)),
                None => "-".into(),
            }
        ));
    }
    out
}
