//! The master preview: the material live on sphere, cube or plane, drawn by
//! `matgraph_preview::Renderer` on the window's own wgpu device and shown as an egui texture.
//!
//! What changes what (the point of the panel):
//! - a graph change (any change of the document but a numeric property's default) sends the
//!   text to the compile worker ([`crate::compile`]); its pipeline is installed when it comes
//!   back, and until then (or while the graph has errors) the last good material stays on screen;
//! - a property value (a blackboard slider) only rewrites the uniform buffer: no compile, no new
//!   pipeline ([`Preview::pipelines_built`] counts them, and the tests hold it still);
//! - camera, light, ambient, time and mesh only rewrite the scene uniforms.
//!
//! The "reference" toggle shows the CPU f64 render of the same frame beside the GPU one, and
//! their difference, rendered on a thread of its own (it takes a while on big images).

use crate::compile::{CompileWorker, Compiled, Good, IDLE_DELAY, Job};
use crate::session::Session;
use eframe::egui;
use eframe::egui_wgpu::RenderState;
use matgraph_codegen::Precision;
use matgraph_graph::edit::Doc;
use matgraph_graph::eval::Emulation;
use matgraph_graph::{Diagnostics, PropertyType};
use matgraph_preview::Renderer;
use matgraph_preview::scene::{Light, MeshKind, Scene, normalize};
use serde_json::Value;
use std::collections::BTreeMap;
use std::hash::{Hash, Hasher};
use std::path::PathBuf;
use std::sync::{Arc, Mutex, mpsc};
use std::time::Duration;

/// Side of the reference, GPU and difference images in reference mode (the CPU render is slow).
pub const REFERENCE_SIZE: u32 = 128;
/// The difference image multiplies |gpu - reference| by this, so that 1/255 is visible.
pub const DIFF_GAIN: f64 = 16.0;

/// The renderer on eframe's device and the egui texture showing its target.
struct Gpu {
    renderer: Renderer,
    egui: std::sync::Arc<egui::mutex::RwLock<eframe::egui_wgpu::Renderer>>,
    texture: Option<(egui::TextureId, u32)>,
}

/// A reference render under way or shown.
struct Reference {
    key: u64,
    pending: Option<(u64, mpsc::Receiver<Vec<u8>>)>,
    gpu: Option<egui::TextureHandle>,
    cpu: Option<egui::TextureHandle>,
    diff: Option<egui::TextureHandle>,
    /// Largest channel difference (of 255) over the image, and pixels off by more than 2/255.
    stats: Option<(u8, usize)>,
    gpu_pixels: Vec<u8>,
}

/// The camera orbit around the object.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Orbit {
    pub yaw: f64,
    pub pitch: f64,
    pub distance: f64,
}

pub struct Preview {
    gpu: Option<Gpu>,
    worker: CompileWorker,
    wake: Arc<Mutex<Option<egui::Context>>>,
    /// Numbers the compile jobs (a result is current when it carries the last one).
    tickets: u64,
    last_job: Option<Job>,
    pointer_was_down: bool,
    pub mesh: MeshKind,
    pub orbit: Orbit,
    /// Light direction as azimuth and elevation (degrees), and colour.
    pub light: [f64; 2],
    pub light_color: [f32; 3],
    pub ambient: [f32; 3],
    pub time: f64,
    pub animate: bool,
    pub precision: Precision,
    pub reference: bool,
    /// The document version (`Session::version`) last looked at, and the structure key last
    /// sent to the worker.
    seen_revision: Option<(u64, u64)>,
    structure: Option<u64>,
    /// Numeric property values of the document, by name.
    doc_values: BTreeMap<String, Vec<f64>>,
    /// What the renderer's uniform buffer holds (per material property).
    values: Vec<Option<Vec<f64>>>,
    pub last_good: Option<Good>,
    /// Diagnostics of the last compile (codegen and texture problems the check cannot see).
    pub last_diagnostics: Diagnostics,
    pub last_compile_time: Option<Duration>,
    /// Why the preview shows an older material, or nothing.
    pub status: String,
    needs_draw: bool,
    reference_state: Reference,
    /// Frames drawn (for tests and the frame benchmark).
    pub frames_drawn: u64,
    /// Where the image was laid out in the last frame (tests read its pixels there).
    pub image_rect: Option<egui::Rect>,
}

impl Preview {
    /// A preview on eframe's device (`gpu`), or a panel that says why there is none.
    pub fn new(gpu: Option<&RenderState>) -> Preview {
        Preview::with_delay(gpu, IDLE_DELAY)
    }

    /// [`Preview::new`] with another idle delay before a compile (benchmarks use zero).
    pub fn with_delay(gpu: Option<&RenderState>, delay: Duration) -> Preview {
        let gpu = gpu.map(|rs| Gpu {
            renderer: Renderer::from_device(
                rs.device.clone(),
                rs.queue.clone(),
                rs.adapter.get_info(),
            ),
            egui: rs.renderer.clone(),
            texture: None,
        });
        let builder = gpu.as_ref().map(|g| g.renderer.material_builder());
        // The worker wakes the UI when a result is in; the context is known from the first frame.
        let wake: Arc<Mutex<Option<egui::Context>>> = Arc::default();
        let waker = wake.clone();
        let worker = CompileWorker::start(
            builder,
            delay,
            Box::new(move || {
                if let Some(ctx) = waker.lock().ok().and_then(|c| c.clone()) {
                    ctx.request_repaint();
                }
            }),
        );
        Preview {
            gpu,
            worker,
            wake,
            tickets: 0,
            last_job: None,
            pointer_was_down: false,
            mesh: MeshKind::Sphere,
            orbit: Orbit {
                yaw: 0.0,
                pitch: 0.0,
                distance: 3.2,
            },
            light: [-32.0, 32.5],
            light_color: [1.0, 1.0, 1.0],
            ambient: [0.1, 0.1, 0.12],
            time: 0.0,
            animate: false,
            precision: Precision::Declared,
            reference: false,
            seen_revision: None,
            structure: None,
            doc_values: BTreeMap::new(),
            values: Vec::new(),
            last_good: None,
            last_diagnostics: Diagnostics::default(),
            last_compile_time: None,
            status: String::new(),
            needs_draw: true,
            reference_state: Reference {
                key: 0,
                pending: None,
                gpu: None,
                cpu: None,
                diff: None,
                stats: None,
                gpu_pixels: Vec::new(),
            },
            frames_drawn: 0,
            image_rect: None,
        }
    }

    /// Render pipelines created so far (one per installed material; value changes add none).
    pub fn pipelines_built(&self) -> u64 {
        self.gpu
            .as_ref()
            .map_or(0, |g| g.renderer.pipelines_built())
    }

    /// The property values the preview's uniform buffer holds (per property of the last good
    /// material; `None`: the default). The thumbnails draw with the same.
    pub fn uniform_values(&self) -> &[Option<Vec<f64>>] {
        &self.values
    }

    /// A compile of the newest graph is under way.
    pub fn compiling(&self) -> bool {
        self.worker.busy()
    }

    /// The renderer (tests read its frames back).
    pub fn renderer_mut(&mut self) -> Option<&mut Renderer> {
        self.gpu.as_mut().map(|g| &mut g.renderer)
    }

    /// Follows the document: a graph change goes to the compile worker, a value change to the
    /// uniform buffer. Called by [`Preview::show`] once per frame.
    pub fn sync(&mut self, session: &Session, pointer_down: bool) {
        // A drag ended with a compile still waiting for its idle delay: start it now.
        if self.pointer_was_down
            && !pointer_down
            && self.worker.busy()
            && let Some(job) = &self.last_job
        {
            self.worker.request(Job {
                urgent: true,
                ..job.clone()
            });
        }
        self.pointer_was_down = pointer_down;
        let version = session.version();
        if self.seen_revision != Some(version) {
            self.seen_revision = Some(version);
            let doc = session.doc();
            let text = doc.to_text();
            self.doc_values = numeric_values(doc);
            let key = structure_key(&text, self.precision);
            if self.structure != Some(key) {
                self.structure = Some(key);
                let base = session
                    .path
                    .as_deref()
                    .map(|p| matgraph_graph::files::base_dir(&p.to_string_lossy()))
                    .unwrap_or_else(|| PathBuf::from("."));
                self.tickets += 1;
                // Edits while the pointer is held (a drag) wait for the idle delay; a click,
                // a key or the first compile start at once.
                let job = Job {
                    revision: self.tickets,
                    text,
                    base,
                    precision: self.precision,
                    urgent: self.last_good.is_none() || !pointer_down,
                };
                self.worker.request(job.clone());
                self.last_job = Some(job);
            }
            self.apply_values();
        }
        if let Some(c) = self.worker.poll() {
            self.take(c);
        }
    }

    /// Waits for the compile under way (tests, headless runs).
    pub fn wait_compiled(&mut self, timeout: Duration) -> bool {
        if !self.worker.busy() {
            return true;
        }
        match self.worker.wait(timeout) {
            Some(c) => {
                self.take(c);
                true
            }
            None => false,
        }
    }

    fn take(&mut self, c: Compiled) {
        self.last_compile_time = Some(c.took);
        self.last_diagnostics = c.diagnostics;
        let Some(out) = c.output else {
            self.status = if self.last_good.is_some() {
                "the graph has errors: showing the last good preview".into()
            } else {
                "the graph has errors".into()
            };
            return;
        };
        match (out.prepared, &mut self.gpu) {
            (Some(Ok(prepared)), Some(gpu)) => {
                gpu.renderer.install(prepared);
                self.values.clear();
                self.status.clear();
            }
            (Some(Err(e)), _) => self.status = format!("the GPU refused the material: {e}"),
            _ => {}
        }
        self.last_good = Some(Good {
            revision: c.revision,
            material: out.material,
            shader: out.shader,
            textures: out.textures,
        });
        self.apply_values();
        self.needs_draw = true;
    }

    /// Writes the document's property values into the uniform buffer when they changed.
    fn apply_values(&mut self) {
        let (Some(good), Some(gpu)) = (&self.last_good, &mut self.gpu) else {
            return;
        };
        let values: Vec<Option<Vec<f64>>> = good
            .material
            .properties()
            .iter()
            .map(|p| match p.ty {
                PropertyType::Texture2d | PropertyType::TextureCube => None,
                _ => self
                    .doc_values
                    .get(&p.name)
                    .filter(|v| v.len() == p.default.len() && v.iter().all(|x| x.is_finite()))
                    .cloned(),
            })
            .collect();
        if values != self.values && gpu.renderer.material().is_some() {
            match gpu.renderer.set_properties(&values) {
                Ok(()) => self.values = values,
                Err(e) => self.status = e.to_string(),
            }
            self.needs_draw = true;
        }
    }

    /// The scene the controls describe.
    pub fn scene(&self) -> Scene {
        let o = self.orbit;
        let (sy, cy) = o.yaw.sin_cos();
        let (sp, cp) = o.pitch.sin_cos();
        let (az, el) = (self.light[0].to_radians(), self.light[1].to_radians());
        let rgb = |c: [f32; 3]| [c[0] as f64, c[1] as f64, c[2] as f64];
        Scene {
            eye: [o.distance * cp * sy, o.distance * sp, o.distance * cp * cy],
            light: Light::Directional {
                towards: normalize([el.cos() * az.sin(), el.sin(), el.cos() * az.cos()]),
            },
            light_color: rgb(self.light_color),
            ambient: rgb(self.ambient),
            time: self.time,
            model: Scene::model_for(self.mesh),
            ..Scene::default()
        }
    }

    /// The panel: the image (drag to orbit, scroll to zoom) and its controls.
    pub fn show(&mut self, ui: &mut egui::Ui, session: &mut Session, _gpu: Option<&RenderState>) {
        if let Ok(mut c) = self.wake.lock()
            && c.is_none()
        {
            *c = Some(ui.ctx().clone());
        }
        let down = ui.input(|i| i.pointer.any_down());
        self.sync(session, down);
        self.show_image(ui);
    }

    fn show_image(&mut self, ui: &mut egui::Ui) {
        let before = (self.scene(), self.mesh, self.precision, self.reference);
        self.controls(ui);
        if self.animate {
            self.time = ui.input(|i| i.time);
            ui.ctx().request_repaint();
        }
        let side = ui.available_width().clamp(64.0, 512.0);
        let ppp = ui.ctx().pixels_per_point();
        let px = if self.reference {
            REFERENCE_SIZE
        } else {
            ((side * ppp) as u32).clamp(64, 1024)
        };
        let (scene, mesh, precision, reference) = before;
        if self.precision != precision {
            // The precision is part of the structure key: the next sync recompiles.
            self.seen_revision = None;
        }
        if self.scene() != scene || self.mesh != mesh || self.reference != reference {
            self.needs_draw = true;
        }
        let scene = self.scene();
        let Some(gpu) = &mut self.gpu else {
            ui.label("no GPU: the preview is off (the rest of the editor works)");
            return;
        };
        if gpu.renderer.material().is_none() {
            ui.label(if self.status.is_empty() {
                "compiling…"
            } else {
                self.status.as_str()
            });
            return;
        }
        let mut drew = false;
        if self.needs_draw || gpu.texture.is_none_or(|(_, s)| s != px) {
            gpu.renderer.set_mesh(self.mesh);
            gpu.renderer.set_scene(&scene);
            let drawn = if self.reference {
                gpu.renderer
                    .render(px, px)
                    .map(|img| self.reference_state.gpu_pixels = img.into_raw())
            } else {
                gpu.renderer.draw(px, px)
            };
            if let Err(e) = drawn {
                self.status = e.to_string();
            }
            self.frames_drawn += 1;
            self.needs_draw = false;
            drew = true;
            if let Some(view) = gpu.renderer.display_view() {
                let device = gpu.renderer.device();
                let mut egui = gpu.egui.write();
                match gpu.texture {
                    Some((_, s)) if s == px => {}
                    Some((id, _)) => {
                        // A new size is a new target texture: point the egui texture at it.
                        egui.update_egui_texture_from_wgpu_texture(
                            device,
                            view,
                            wgpu::FilterMode::Linear,
                            id,
                        );
                        gpu.texture = Some((id, px));
                    }
                    None => {
                        let id =
                            egui.register_native_texture(device, view, wgpu::FilterMode::Linear);
                        gpu.texture = Some((id, px));
                    }
                }
            }
        }
        if drew && self.reference {
            self.start_reference();
        }
        if !self.status.is_empty() {
            ui.colored_label(ui.visuals().warn_fg_color, &self.status);
        }
        let Some(gpu) = &self.gpu else { return };
        let Some((id, _)) = gpu.texture else { return };
        let shown = if self.reference { side / 2.0 } else { side };
        let response = ui.add(
            egui::Image::new((id, egui::vec2(shown, shown)))
                .sense(egui::Sense::drag())
                .alt_text("master preview"),
        );
        self.image_rect = Some(response.rect);
        if response.dragged() {
            let d = response.drag_delta();
            self.orbit.yaw -= d.x as f64 * 0.01;
            self.orbit.pitch = (self.orbit.pitch + d.y as f64 * 0.01).clamp(-1.5, 1.5);
            self.needs_draw = true;
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y) as f64;
            if scroll != 0.0 {
                self.orbit.distance =
                    (self.orbit.distance * (-scroll * 0.002).exp()).clamp(1.5, 12.0);
                self.needs_draw = true;
            }
        }
        if self.reference {
            self.show_reference(ui, shown);
        }
    }

    fn controls(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            egui::ComboBox::from_id_salt("preview mesh")
                .selected_text(mesh_name(self.mesh))
                .show_ui(ui, |ui| {
                    for m in [MeshKind::Sphere, MeshKind::Cube, MeshKind::Plane] {
                        ui.selectable_value(&mut self.mesh, m, mesh_name(m));
                    }
                });
            egui::ComboBox::from_id_salt("preview precision")
                .selected_text(precision_name(self.precision))
                .show_ui(ui, |ui| {
                    for p in [
                        Precision::Declared,
                        Precision::AllFloat,
                        Precision::Strict,
                        Precision::Auto,
                    ] {
                        ui.selectable_value(&mut self.precision, p, precision_name(p));
                    }
                })
                .response
                .on_hover_text("declared: half and fixed as the device runs them; all-float: everything f32; strict: fixed emulated as low-precision hardware has it; auto: f16 or f32 per value, by an error bound within the document's tolerance");
            ui.checkbox(&mut self.reference, "reference")
                .on_hover_text("the CPU f64 render beside the GPU one, with their difference");
        });
        egui::CollapsingHeader::new("light and time")
            .default_open(false)
            .show(ui, |ui| {
                ui.add(egui::Slider::new(&mut self.light[0], -180.0..=180.0).text("light azimuth"));
                ui.add(egui::Slider::new(&mut self.light[1], -89.0..=89.0).text("light elevation"));
                ui.horizontal(|ui| {
                    ui.color_edit_button_rgb(&mut self.light_color);
                    ui.label("light colour");
                    ui.color_edit_button_rgb(&mut self.ambient);
                    ui.label("ambient");
                });
                ui.horizontal(|ui| {
                    ui.checkbox(&mut self.animate, "animate");
                    ui.add_enabled(
                        !self.animate,
                        egui::Slider::new(&mut self.time, 0.0..=60.0).text("time (s)"),
                    );
                });
            });
    }

    /// Starts the CPU reference of the frame just drawn, unless it is the one shown.
    fn start_reference(&mut self) {
        let Some(good) = &self.last_good else { return };
        let scene = self.scene();
        let mut h = std::collections::hash_map::DefaultHasher::new();
        good.revision.hash(&mut h);
        format!(
            "{scene:?}{:?}{:?}{:?}",
            self.mesh, self.values, self.precision
        )
        .hash(&mut h);
        let key = h.finish();
        if self.reference_state.key == key {
            return;
        }
        self.reference_state.key = key;
        let material = good.material.clone();
        let textures = good.textures.for_reference(&material);
        let values = self.values.clone();
        let mesh = self.mesh.mesh();
        let f16 = self.gpu.as_ref().is_some_and(|g| g.renderer.shader_f16());
        let precision = material.effective_precision(self.precision);
        let emulation = Emulation::of(precision, f16);
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            crate::compile::background();
            // Auto precision's shader computes the retyped material: so does its reference.
            let material = match precision {
                Precision::Auto => material.with_auto_precision(None).0,
                _ => material,
            };
            let image = matgraph_reference::render(
                &material,
                &matgraph_reference::Setup {
                    scene: &scene,
                    mesh: &mesh,
                    width: REFERENCE_SIZE,
                    height: REFERENCE_SIZE,
                    values: &values,
                    textures: &textures,
                    emulation,
                },
            );
            let _ = tx.send(image.to_srgb8());
        });
        self.reference_state.pending = Some((key, rx));
    }

    fn show_reference(&mut self, ui: &mut egui::Ui, side: f32) {
        let r = &mut self.reference_state;
        if let Some((key, rx)) = &r.pending {
            match rx.try_recv() {
                Ok(cpu) if *key == r.key && cpu.len() == r.gpu_pixels.len() => {
                    let n = REFERENCE_SIZE as usize;
                    let mut diff = vec![0u8; cpu.len()];
                    let (mut max, mut off) = (0u8, 0usize);
                    for (i, (c, g)) in cpu.chunks(4).zip(r.gpu_pixels.chunks(4)).enumerate() {
                        let mut worst = 0u8;
                        for k in 0..3 {
                            let d = c[k].abs_diff(g[k]);
                            worst = worst.max(d);
                            diff[i * 4 + k] = (d as f64 * DIFF_GAIN).min(255.0) as u8;
                        }
                        diff[i * 4 + 3] = 255;
                        max = max.max(worst);
                        off += usize::from(worst > 2);
                    }
                    let image = |px: &[u8]| egui::ColorImage::from_rgba_unmultiplied([n, n], px);
                    let opts = egui::TextureOptions::LINEAR;
                    r.cpu = Some(ui.ctx().load_texture("reference cpu", image(&cpu), opts));
                    r.diff = Some(ui.ctx().load_texture("reference diff", image(&diff), opts));
                    r.stats = Some((max, off));
                    r.pending = None;
                }
                Ok(_) => r.pending = None,
                Err(mpsc::TryRecvError::Empty) => {
                    ui.ctx().request_repaint_after(Duration::from_millis(50))
                }
                Err(mpsc::TryRecvError::Disconnected) => r.pending = None,
            }
        }
        ui.horizontal(|ui| {
            if let Some(t) = &r.cpu {
                ui.add(
                    egui::Image::new((t.id(), egui::vec2(side, side))).alt_text("reference render"),
                );
            }
            if let Some(t) = &r.diff {
                ui.add(
                    egui::Image::new((t.id(), egui::vec2(side, side))).alt_text("difference image"),
                );
            }
        });
        match (r.stats, &r.pending) {
            (_, Some(_)) => {
                ui.label("reference: rendering on the CPU…");
            }
            (Some((max, off)), None) => {
                ui.label(format!(
                    "reference (CPU, f64): largest difference {max}/255, {off} pixels over 2/255 (difference x{DIFF_GAIN})"
                ));
            }
            _ => {}
        }
        let _ = &r.gpu;
    }
}

fn mesh_name(m: MeshKind) -> &'static str {
    match m {
        MeshKind::Sphere => "sphere",
        MeshKind::Cube => "cube",
        MeshKind::Plane => "plane",
    }
}

fn precision_name(p: Precision) -> &'static str {
    p.name()
}

/// The document's numeric property defaults by name (components row-major, nested arrays
/// flattened), what the uniform buffer holds.
pub fn numeric_values(doc: &Doc) -> BTreeMap<String, Vec<f64>> {
    let mut out = BTreeMap::new();
    for (name, decl) in doc.properties() {
        let mut v = Vec::new();
        if let Some(d) = decl.get("default")
            && flatten(d, &mut v)
        {
            out.insert(name.to_owned(), v);
        }
    }
    out
}

fn flatten(v: &Value, out: &mut Vec<f64>) -> bool {
    match v {
        Value::Number(n) => match n.as_f64() {
            Some(x) => {
                out.push(x);
                true
            }
            None => false,
        },
        Value::Array(items) => items.iter().all(|i| flatten(i, out)),
        _ => false,
    }
}

/// A hash of everything that changes the shader: the document text without numeric property
/// defaults (those live in the uniform buffer), and the precision mode.
pub fn structure_key(text: &str, precision: Precision) -> u64 {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    precision_name(precision).hash(&mut h);
    match serde_json::from_str::<Value>(text) {
        Ok(mut v) => {
            if let Some(props) = v.get_mut("properties").and_then(Value::as_object_mut) {
                for decl in props.values_mut() {
                    // Texture defaults choose images, which are part of the pipeline's
                    // bind group: only numeric defaults live in the uniform buffer.
                    let texture = decl
                        .get("type")
                        .and_then(Value::as_str)
                        .and_then(matgraph_graph::format::property_type_named)
                        .is_some_and(|t| t.is_texture());
                    if let (false, Some(d)) = (texture, decl.as_object_mut()) {
                        d.remove("default");
                    }
                }
            }
            v.to_string().hash(&mut h);
        }
        Err(_) => text.hash(&mut h),
    }
    h.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn material(ty: &str, default: &str) -> String {
        format!(
            r#"{{ "matgraph": 1, "properties": {{ "p": {{ "type": "{ty}", "default": {default} }} }},
                 "nodes": {{ "out": {{ "op": "surface_output" }} }} }}"#
        )
    }

    /// A numeric default lives in the uniform buffer (no compile); a texture default picks the
    /// image the pipeline binds, under every spelling of the texture types.
    #[test]
    fn texture_defaults_are_structure_and_numbers_are_not() {
        let key =
            |ty: &str, default: &str| structure_key(&material(ty, default), Precision::Declared);
        assert_eq!(key("float", "0.25"), key("float", "0.75"));
        assert_eq!(key("color", "[1, 0, 0, 1]"), key("color", "[0, 1, 0, 1]"));
        for (ty, a, b) in [
            ("texture2d", "\"white\"", "\"black\""),
            ("sampler2D", "\"white\"", "\"black\""),
            ("texturecube", "\"black\"", "\"sky\""),
            ("samplerCUBE", "\"black\"", "\"sky\""),
        ] {
            assert_ne!(
                key(ty, a),
                key(ty, b),
                "`{ty}`: a new default image needs a compile"
            );
        }
    }
}
