//! Node thumbnails: each visible node's output on the preview sphere, as Shader Graph shows
//! them.
//!
//! A thumbnail is the last good material's probe variant for the node's output
//! (`Material::probe_variant`, what `matgraph test` renders on the GPU: the value's first four
//! components become the unlit, opaque colour, so a scalar shows red) drawn by a small preview
//! `Renderer` of its own on the window's device, whose target egui shows as a native texture.
//!
//! Only nodes the canvas showed in the last frame are drawn, at most [`Thumbnails::per_frame`]
//! per frame. A new material needs a new pipeline per thumbnail: the variant, its WGSL and its
//! pipeline are built on a thread of their own (tens of milliseconds each on lavapipe, which the
//! UI thread must not wait for), through the node's renderer's `MaterialBuilder`, and installed
//! when they come back. A property value change only rewrites the uniforms and redraws. A
//! thumbnail drawn from an older material, older values or another precision is stale: the viewer
//! dims it until it is redrawn.

use crate::compile::Good;
use eframe::egui;
use eframe::egui_wgpu::RenderState;
use matgraph_codegen::{Options, Precision};
use matgraph_graph::Material;
use matgraph_graph::check::ProbeVariant;
use matgraph_graph::ir::Handle;
use matgraph_preview::live::{MaterialBuilder, PreparedMaterial};
use matgraph_preview::scene::Scene;
use matgraph_preview::{Renderer, Textures};
use std::collections::HashMap;
use std::hash::{Hash, Hasher};
use std::sync::{Arc, mpsc};
use std::time::Duration;

/// Side of a thumbnail in pixels (and points).
pub const SIZE: u32 = 48;
/// How a stale thumbnail is dimmed (multiplied into its colour).
pub const STALE_TINT: egui::Color32 = egui::Color32::from_gray(90);

/// One node's thumbnail.
struct Thumb {
    renderer: Renderer,
    texture: Option<egui::TextureId>,
    /// The structure key ([`structure_key`]) of the pipeline installed, 0 for none.
    built: u64,
    /// The key ([`key`]) it was drawn with, 0 for never.
    drawn: u64,
}

/// What the viewer shows for a node.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Shown {
    pub texture: egui::TextureId,
    /// Drawn from an older material or older values: dimmed until redrawn.
    pub stale: bool,
}

/// A pipeline to build on the worker: node `id`'s variant of `material` for `structure`.
struct Job {
    id: String,
    structure: u64,
    material: Arc<Material>,
    textures: Arc<Textures>,
    value: Handle,
    precision: Precision,
    builder: MaterialBuilder,
}

/// What the worker built (or why not).
struct Built {
    id: String,
    structure: u64,
    prepared: Result<PreparedMaterial, String>,
}

/// The last good material, shared with the worker's jobs.
struct Current {
    revision: u64,
    material: Arc<Material>,
    textures: Arc<Textures>,
}

pub struct Thumbnails {
    gpu: Option<RenderState>,
    thumbs: HashMap<String, Thumb>,
    /// Nodes without a thumbnail at the current structure (no live output, or the variant
    /// failed).
    none: HashMap<String, u64>,
    /// Nodes whose pipeline for this structure key is being built.
    pending: HashMap<String, u64>,
    jobs: Option<mpsc::Sender<Job>>,
    built: Option<mpsc::Receiver<Built>>,
    current: Option<Current>,
    /// Nodes the canvas showed this frame, in drawing order.
    visible: Vec<String>,
    /// Where each node's thumbnail was laid out (graph space), last frame.
    rects: HashMap<String, egui::Rect>,
    /// What the thumbnails should show: the material revision and precision (`structure`), and
    /// with them the property values (`key`).
    structure: u64,
    key: u64,
    /// Thumbnails started (built or redrawn) per frame at most (tests set 0 to hold stale ones).
    pub per_frame: usize,
    /// Thumbnails drawn so far (tests).
    pub drawn: u64,
}

impl Thumbnails {
    pub fn new(gpu: Option<&RenderState>) -> Thumbnails {
        let (jobs, built) = match gpu {
            Some(_) => {
                let (jobs, built) = start_worker();
                (Some(jobs), Some(built))
            }
            None => (None, None),
        };
        Thumbnails {
            gpu: gpu.cloned(),
            thumbs: HashMap::new(),
            none: HashMap::new(),
            pending: HashMap::new(),
            jobs,
            built,
            current: None,
            visible: Vec::new(),
            rects: HashMap::new(),
            structure: 0,
            key: 0,
            per_frame: 2,
            drawn: 0,
        }
    }

    /// The thumbnail of node `id`, if one was ever drawn.
    pub fn shown(&self, id: &str) -> Option<Shown> {
        let t = self.thumbs.get(id)?;
        Some(Shown {
            texture: t.texture?,
            stale: t.drawn != self.key,
        })
    }

    /// Whether node `id` can have a thumbnail (the canvas gives it room for one).
    pub fn has_slot(&self, id: &str) -> bool {
        self.gpu.is_some() && self.none.get(id) != Some(&self.structure)
    }

    /// The canvas showed node `id`'s thumbnail at `rect` (graph space) this frame.
    pub fn mark_visible(&mut self, id: &str, rect: egui::Rect) {
        self.visible.push(id.to_owned());
        self.rects.insert(id.to_owned(), rect);
    }

    /// Where node `id`'s thumbnail was laid out in the last frame (graph space); `None` when it
    /// was not on screen.
    pub fn rect(&self, id: &str) -> Option<egui::Rect> {
        self.rects.get(id).copied()
    }

    /// Pipelines the thumbnails' renderers have installed, all together (tests: a value change
    /// adds none).
    pub fn pipelines_built(&self) -> u64 {
        self.thumbs
            .values()
            .map(|t| t.renderer.pipelines_built())
            .sum()
    }

    /// A pipeline is being built for some thumbnail.
    pub fn building(&self) -> bool {
        !self.pending.is_empty()
    }

    /// After the canvas is drawn: installs the pipelines the worker built, then starts up to
    /// `per_frame` of the visible thumbnails that are missing or stale (a redraw when only the
    /// values changed, else a pipeline on the worker), from `good` with the uniform `values`.
    /// While `preview_compiling`, no pipeline is started: the master preview's compile goes
    /// first (on two cores, shader compiles beside it slow it and the UI thread down).
    pub fn update(
        &mut self,
        ctx: &egui::Context,
        good: Option<&Good>,
        values: &[Option<Vec<f64>>],
        precision: Precision,
        preview_compiling: bool,
    ) {
        let visible = std::mem::take(&mut self.visible);
        self.rects.retain(|id, _| visible.contains(id));
        let (Some(good), Some(gpu)) = (good, self.gpu.clone()) else {
            return;
        };
        if self.current.as_ref().map(|c| c.revision) != Some(good.revision) {
            self.current = Some(Current {
                revision: good.revision,
                material: Arc::new(good.material.clone()),
                textures: Arc::new(good.textures.clone()),
            });
        }
        self.structure = structure_key(good.revision, precision);
        self.key = key(self.structure, values);
        self.install_built(&gpu, values);
        let mut left = self.per_frame;
        for id in visible {
            let t = self.thumbs.get(&id);
            if t.is_some_and(|t| t.drawn == self.key)
                || self.none.get(&id) == Some(&self.structure)
                || self.pending.get(&id) == Some(&self.structure)
            {
                continue;
            }
            let Some(value) = good.material.output(&id, None) else {
                // An output node or a dead one: nothing to show, and nothing to build.
                self.forget(&gpu, &id);
                continue;
            };
            if left == 0 {
                break;
            }
            left -= 1;
            if t.is_some_and(|t| t.built == self.structure) {
                // Only the values changed: the pipeline stays.
                if self.redraw(&gpu, &id, values).is_err() {
                    self.forget(&gpu, &id);
                }
            } else if preview_compiling {
                left += 1;
            } else {
                self.request(&gpu, &id, value, precision);
            }
        }
        if self.building() || preview_compiling {
            ctx.request_repaint_after(Duration::from_millis(10));
        }
    }

    /// Sends node `id`'s pipeline to the worker, built for the node's own renderer.
    fn request(&mut self, gpu: &RenderState, id: &str, value: Handle, precision: Precision) {
        let (Some(jobs), Some(current)) = (&self.jobs, &self.current) else {
            return;
        };
        let thumb = self.thumbs.entry(id.to_owned()).or_insert_with(|| Thumb {
            renderer: Renderer::from_device(
                gpu.device.clone(),
                gpu.queue.clone(),
                gpu.adapter.get_info(),
            ),
            texture: None,
            built: 0,
            drawn: 0,
        });
        let job = Job {
            id: id.to_owned(),
            structure: self.structure,
            material: current.material.clone(),
            textures: current.textures.clone(),
            value,
            precision,
            builder: thumb.renderer.material_builder(),
        };
        if jobs.send(job).is_ok() {
            self.pending.insert(id.to_owned(), self.structure);
        }
    }

    /// Installs what the worker finished for the current structure (older ones are dropped)
    /// and draws it.
    fn install_built(&mut self, gpu: &RenderState, values: &[Option<Vec<f64>>]) {
        let finished: Vec<Built> = match &self.built {
            Some(rx) => rx.try_iter().collect(),
            None => return,
        };
        for b in finished {
            if self.pending.get(&b.id) == Some(&b.structure) {
                self.pending.remove(&b.id);
            }
            if b.structure != self.structure {
                continue;
            }
            let installed = match (b.prepared, self.thumbs.get_mut(&b.id)) {
                (Ok(prepared), Some(t)) => {
                    t.renderer.install(prepared);
                    t.built = b.structure;
                    true
                }
                _ => false,
            };
            // A value that cannot be probed (a texture) or a variant the GPU refused: no
            // thumbnail until the material changes.
            if !installed || self.redraw(gpu, &b.id, values).is_err() {
                self.forget(gpu, &b.id);
            }
        }
    }

    /// Draws node `id`'s installed pipeline with `values` (no new pipeline).
    fn redraw(
        &mut self,
        gpu: &RenderState,
        id: &str,
        values: &[Option<Vec<f64>>],
    ) -> Result<(), String> {
        let thumb = self.thumbs.get_mut(id).ok_or("no renderer")?;
        let r = &mut thumb.renderer;
        r.set_properties(values).map_err(|e| e.to_string())?;
        r.set_scene(&Scene::default());
        r.draw(SIZE, SIZE).map_err(|e| e.to_string())?;
        if thumb.texture.is_none()
            && let Some(view) = thumb.renderer.display_view()
        {
            thumb.texture = Some(gpu.renderer.write().register_native_texture(
                &gpu.device,
                view,
                wgpu::FilterMode::Linear,
            ));
        }
        thumb.drawn = self.key;
        self.drawn += 1;
        Ok(())
    }

    /// Node `id` has no thumbnail at the current structure.
    fn forget(&mut self, gpu: &RenderState, id: &str) {
        self.none.insert(id.to_owned(), self.structure);
        if let Some(t) = self.thumbs.remove(id)
            && let Some(tex) = t.texture
        {
            gpu.renderer.write().free_texture(&tex);
        }
    }

    /// Forgets the thumbnails of nodes no longer in the document.
    pub fn retain(&mut self, live: impl Fn(&str) -> bool) {
        self.rects.retain(|id, _| live(id));
        self.none.retain(|id, _| live(id));
        let gone: Vec<String> = self.thumbs.keys().filter(|k| !live(k)).cloned().collect();
        for id in gone {
            if let Some(t) = self.thumbs.remove(&id)
                && let (Some(tex), Some(gpu)) = (t.texture, &self.gpu)
            {
                gpu.renderer.write().free_texture(&tex);
            }
        }
    }
}

/// The thread that builds thumbnail pipelines: variant, WGSL, pipeline, in the order asked.
fn start_worker() -> (mpsc::Sender<Job>, mpsc::Receiver<Built>) {
    let (jobs, inbox) = mpsc::channel::<Job>();
    let (outbox, built) = mpsc::channel();
    let spawned = std::thread::Builder::new()
        .name("matgraph thumbnails".into())
        .spawn(move || {
            crate::compile::background();
            for mut job in inbox {
                let prepared = build(&mut job);
                let done = Built {
                    id: job.id,
                    structure: job.structure,
                    prepared,
                };
                if outbox.send(done).is_err() {
                    return;
                }
            }
        });
    // Without the thread no job is ever answered: the thumbnails stay empty, the editor works.
    let _ = spawned;
    (jobs, built)
}

fn build(job: &mut Job) -> Result<PreparedMaterial, String> {
    let variant = job
        .material
        .probe_variant(ProbeVariant::Value(job.value), 0)?;
    let options = Options {
        shader_f16: job.builder.shader_f16(),
        precision: job.precision,
        ..Default::default()
    };
    let shader = matgraph_codegen::generate(&variant, &options).map_err(|d| {
        d.iter()
            .map(|x| x.message.clone())
            .collect::<Vec<_>>()
            .join("; ")
    })?;
    job.builder
        .build(&variant, &shader, &job.textures)
        .map_err(|e| e.to_string())
}

/// Which pipelines the thumbnails need: the material's revision and the precision.
fn structure_key(revision: u64, precision: Precision) -> u64 {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    revision.hash(&mut h);
    format!("{precision:?}").hash(&mut h);
    // 0 is "none".
    h.finish().max(1)
}

/// What a thumbnail shows: the structure and the property values.
fn key(structure: u64, values: &[Option<Vec<f64>>]) -> u64 {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    structure.hash(&mut h);
    for v in values {
        match v {
            None => 0u8.hash(&mut h),
            Some(v) => {
                1u8.hash(&mut h);
                for x in v {
                    x.to_bits().hash(&mut h);
                }
            }
        }
    }
    h.finish().max(1)
}
