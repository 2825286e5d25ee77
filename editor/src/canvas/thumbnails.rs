//! Node thumbnails: each visible node's output on the preview sphere, as Shader Graph shows
//! them.
//!
//! A thumbnail is the last good material's probe variant for the node's output
//! (`Material::probe_variant`, what `matgraph test` renders on the GPU: the value's first four
//! components become the unlit, opaque colour, so a scalar shows red) drawn by a small preview
//! `Renderer` of its own on the window's device, whose target egui shows as a native texture.
//! Only nodes the canvas showed in the last frame are drawn, at most [`Thumbnails::per_frame`]
//! per frame (each builds a pipeline on the UI thread, tens of milliseconds on lavapipe). A
//! thumbnail drawn from an older material or older property values is stale: the viewer dims it
//! until it is redrawn.

use crate::panels::preview::Good;
use eframe::egui;
use eframe::egui_wgpu::RenderState;
use matgraph_codegen::{Options, Precision};
use matgraph_graph::check::ProbeVariant;
use matgraph_preview::Renderer;
use matgraph_preview::scene::Scene;
use std::collections::HashMap;
use std::hash::{Hash, Hasher};

/// Side of a thumbnail in pixels (and points).
pub const SIZE: u32 = 48;
/// How a stale thumbnail is dimmed (multiplied into its colour).
pub const STALE_TINT: egui::Color32 = egui::Color32::from_gray(90);

/// One node's thumbnail.
struct Thumb {
    renderer: Renderer,
    texture: Option<egui::TextureId>,
    /// The key ([`Thumbnails::key`]) it was drawn with.
    drawn: u64,
}

/// What the viewer shows for a node.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Shown {
    pub texture: egui::TextureId,
    /// Drawn from an older material or older values: dimmed until redrawn.
    pub stale: bool,
}

pub struct Thumbnails {
    gpu: Option<RenderState>,
    thumbs: HashMap<String, Thumb>,
    /// Nodes without a thumbnail at the current key (no live output, or the variant failed).
    none: HashMap<String, u64>,
    /// Nodes the canvas showed this frame, in drawing order.
    visible: Vec<String>,
    /// Where each node's thumbnail was laid out (graph space), last frame.
    rects: HashMap<String, egui::Rect>,
    /// The material revision and property values the thumbnails should show.
    key: u64,
    /// Thumbnails drawn per frame at most (tests set 0 to hold stale ones).
    pub per_frame: usize,
    /// Thumbnails drawn so far (tests).
    pub drawn: u64,
}

impl Thumbnails {
    pub fn new(gpu: Option<&RenderState>) -> Thumbnails {
        Thumbnails {
            gpu: gpu.cloned(),
            thumbs: HashMap::new(),
            none: HashMap::new(),
            visible: Vec::new(),
            rects: HashMap::new(),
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

    /// Whether node `id` can have a thumbnail (the canvas gives it a body for one).
    pub fn has_slot(&self, id: &str) -> bool {
        self.gpu.is_some() && self.none.get(id) != Some(&self.key)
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

    /// After the canvas is drawn: redraws up to `per_frame` of the visible thumbnails that are
    /// missing or stale, from `good` with the uniform `values`; asks for another frame while
    /// some are left.
    pub fn update(
        &mut self,
        ctx: &egui::Context,
        good: Option<&Good>,
        values: &[Option<Vec<f64>>],
        precision: Precision,
    ) {
        let visible = std::mem::take(&mut self.visible);
        self.rects.retain(|id, _| visible.contains(id));
        let (Some(good), Some(gpu)) = (good, self.gpu.clone()) else {
            return;
        };
        self.key = key(good.revision, values, precision);
        let mut left = self.per_frame;
        let mut waiting = false;
        for id in visible {
            let current = self.thumbs.get(&id).is_some_and(|t| t.drawn == self.key)
                || self.none.get(&id) == Some(&self.key);
            if current {
                continue;
            }
            if good.material.output(&id, None).is_none() {
                // An output node or a dead one: nothing to show, and nothing to build.
                self.forget(&gpu, &id);
                continue;
            }
            if left == 0 {
                waiting = true;
                break;
            }
            left -= 1;
            if self.draw(&gpu, &id, good, values, precision).is_err() {
                // A value that cannot be probed (a texture) or a variant the GPU refused: no
                // thumbnail until the material changes.
                self.forget(&gpu, &id);
            }
        }
        if waiting {
            ctx.request_repaint();
        }
    }

    /// Node `id` has no thumbnail at the current key.
    fn forget(&mut self, gpu: &RenderState, id: &str) {
        self.none.insert(id.to_owned(), self.key);
        if let Some(t) = self.thumbs.remove(id)
            && let Some(tex) = t.texture
        {
            gpu.renderer.write().free_texture(&tex);
        }
    }

    fn draw(
        &mut self,
        gpu: &RenderState,
        id: &str,
        good: &Good,
        values: &[Option<Vec<f64>>],
        precision: Precision,
    ) -> Result<(), String> {
        let material = &good.material;
        let value = material.output(id, None).ok_or("no live output")?;
        let variant = material.probe_variant(ProbeVariant::Value(value), 0)?;
        let thumb = self.thumbs.entry(id.to_owned()).or_insert_with(|| Thumb {
            renderer: Renderer::from_device(
                gpu.device.clone(),
                gpu.queue.clone(),
                gpu.adapter.get_info(),
            ),
            texture: None,
            drawn: 0,
        });
        let r = &mut thumb.renderer;
        let options = Options {
            shader_f16: r.shader_f16(),
            precision,
        };
        let shader = matgraph_codegen::generate(&variant, &options).map_err(|d| {
            d.iter()
                .map(|x| x.message.clone())
                .collect::<Vec<_>>()
                .join("; ")
        })?;
        r.set_material(&variant, &shader, &good.textures)
            .map_err(|e| e.to_string())?;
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

/// What a thumbnail shows: the material's revision, the property values and the precision.
fn key(revision: u64, values: &[Option<Vec<f64>>], precision: Precision) -> u64 {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    revision.hash(&mut h);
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
    format!("{precision:?}").hash(&mut h);
    // 0 is "never drawn".
    h.finish().max(1)
}
