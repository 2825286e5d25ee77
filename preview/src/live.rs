//! The editor's path into the renderer: pipelines built off the UI thread, and frames drawn into
//! a texture that egui shows instead of being read back.
//!
//! A graph edit compiles on a worker thread; building the shader module and pipeline there too
//! keeps the UI thread's frame time flat (shader compilation on lavapipe takes tens of
//! milliseconds). [`MaterialBuilder`] holds clones of the renderer's device, queue and scene
//! bind group layout (wgpu handles are reference-counted and `Send`), builds a
//! [`PreparedMaterial`] there, and the UI thread swaps it in with [`Renderer::install`]: the old
//! material stays on screen until then.

use crate::pipeline::{Gpu, MaterialState, Pass};
use crate::{PreviewError, Renderer, Textures};
use matgraph_codegen::Shader;
use matgraph_graph::Material;
use matgraph_reference::texture::CubeData;

/// Builds materials' pipelines for one [`Renderer`] on another thread.
#[derive(Clone)]
pub struct MaterialBuilder {
    device: wgpu::Device,
    queue: wgpu::Queue,
    scene_layout: wgpu::BindGroupLayout,
    shader_f16: bool,
    adapter_name: String,
    sky: Option<CubeData>,
}

/// A material's pipeline, bind group and uniform buffer, ready for [`Renderer::install`].
pub struct PreparedMaterial(MaterialState);

impl PreparedMaterial {
    pub fn material(&self) -> &Material {
        &self.0.material
    }
}

impl MaterialBuilder {
    /// The device has `shader-f16` (compile with `Options { shader_f16: true, .. }`).
    pub fn shader_f16(&self) -> bool {
        self.shader_f16
    }

    /// What [`Renderer::set_material`] builds, without touching the renderer.
    pub fn build(
        &mut self,
        material: &Material,
        shader: &Shader,
        textures: &Textures,
    ) -> Result<PreparedMaterial, PreviewError> {
        if shader.interface.uses_f16 && !self.shader_f16 {
            return Err(PreviewError::Usage(format!(
                "the shader uses f16 but the adapter `{}` has no shader-f16",
                self.adapter_name
            )));
        }
        let gpu = Gpu {
            device: &self.device,
            queue: &self.queue,
            scene_layout: &self.scene_layout,
        };
        // Error scopes are per thread: this one sees only this build's errors.
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let built = crate::pipeline::build_material(
            gpu,
            &mut self.sky,
            material,
            shader,
            textures,
            Pass::Preview,
        );
        let error = pollster::block_on(scope.pop());
        let state = built?;
        if let Some(e) = error {
            return Err(PreviewError::Gpu(format!(
                "wgpu rejected the material `{}`: {e}",
                material.name()
            )));
        }
        Ok(PreparedMaterial(state))
    }
}

impl Renderer {
    /// A builder of pipelines for this renderer, to move to a compile thread.
    pub fn material_builder(&self) -> MaterialBuilder {
        MaterialBuilder {
            device: self.device.clone(),
            queue: self.queue.clone(),
            scene_layout: self.scene_layout.clone(),
            shader_f16: self.shader_f16,
            adapter_name: self.adapter_info.name.clone(),
            sky: self.sky.clone(),
        }
    }

    /// Uses a material built by a [`MaterialBuilder`]; counts as one pipeline built. Property
    /// values reset to the material's defaults, as with `set_material`.
    pub fn install(&mut self, prepared: PreparedMaterial) {
        self.pipelines_built += 1;
        self.material = Some(prepared.0);
    }

    /// Draws one frame into the colour target without reading it back; show it through
    /// [`Renderer::display_view`].
    pub fn draw(&mut self, width: u32, height: u32) -> Result<(), PreviewError> {
        self.draw_frame(width, height, false)
    }

    /// The last frame's colour target as `Rgba8Unorm` (sRGB-encoded bytes), the form egui
    /// expects of a native texture. Replaced when the frame size changes.
    pub fn display_view(&self) -> Option<&wgpu::TextureView> {
        self.target.as_ref().map(|t| &t.display_view)
    }

    /// The device this renderer draws with.
    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }
}
