//! matgraph's headless preview renderer (spec sections 6 and 8, `matgraph render`).
//!
//! A [`Renderer`] owns one wgpu device and keeps it for its whole life: changing the graph
//! ([`Renderer::set_material`]) rebuilds only the shader module, bind group layouts, pipeline and
//! bind groups; changing property values ([`Renderer::set_properties`]) only rewrites the material
//! uniform buffer; changing the scene ([`Renderer::set_scene`]) only rewrites the scene and object
//! uniforms. [`Renderer::render`] draws the shared preview scene (`matgraph_reference::scene`) into an
//! `Rgba8UnormSrgb` target and reads it back as an 8-bit sRGB image.
//!
//! Pipeline state, fixed for every material:
//! - colour target `Rgba8UnormSrgb` (the shader writes linear colour; the image holds sRGB),
//!   cleared to `Scene::background`;
//! - depth `Depth32Float`, compare `Less`, cleared to 1; no depth writes for alpha and additive
//!   blending;
//! - back-face culling, counter-clockwise front faces (the scene's meshes are CCW), no MSAA;
//! - one vertex buffer with all six attributes of `Vertex` (the shader declares a subset);
//! - blend from `Interface::blend`: opaque none, alpha `src-alpha, one-minus-src-alpha`,
//!   additive `one, one`.
//!
//! Files by job: this one the device and the [`Renderer`]; `textures` texture data, PNG files
//! and their upload; `pipeline` a material's shader module, pipeline and bind group; `target`
//! the frame's colour and depth target and its read-back; `timing` the frame clock of benches.
//!
//! Textures: a material's texture properties take their declared defaults (`white`, `black`,
//! `gray`, `bump` for 2D; `black`, `white` for cubes, as uniform cubes, `sky` as the generated
//! sky) unless [`Textures`] holds data for the property's name. A default that names image files
//! is loaded into [`Textures`] by [`Textures::load_defaults`]; without that it renders as white. With [`Textures::sky_cubes`] set, cube properties without
//! user data get the generated sky `CubeData::sky(64)` instead of their default (a black cube shows
//! nothing in a preview; `matgraph render` sets it). 2D textures use `Repeat` addressing, cubes
//! `ClampToEdge`; filtering is linear with linear mip blending over the CPU-built mip chain.

use crate::pipeline::{Gpu, MaterialState, Pass};
use crate::target::{MeshBuffers, Target, create_target, read_back, upload_mesh};
use matgraph_codegen::Shader;
use matgraph_graph::{Material, PropertyType};
use matgraph_reference::scene::{MeshKind, Scene};
use matgraph_reference::texture::CubeData;
use std::fmt;

pub mod gpu_test;
pub mod live;
mod pipeline;
pub mod probe;
mod target;
mod textures;
mod timing;

pub use image::RgbaImage;
pub use matgraph_reference::scene;
pub use matgraph_reference::texture;
pub use textures::{Textures, decode_png, encode_png, load_cube, load_png};
pub use timing::FrameClock;

/// The colour target format: the shader writes linear colour, the image holds sRGB.
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
/// The colour target seen as plain bytes, for showing it in egui (`live::Renderer::draw`).
pub const DISPLAY_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// The depth buffer format.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Side of the generated sky cubemap used for cube properties without user data.
pub const SKY_SIZE: u32 = 64;

/// How to get a GPU adapter where none is found.
pub const INSTALL_HINT: &str = "no GPU adapter found: install a Vulkan driver; for a CPU-only \
     machine, the Mesa software driver (lavapipe) works: `apt-get install mesa-vulkan-drivers` on \
     Debian/Ubuntu (`dnf install mesa-vulkan-drivers` on Fedora)";

/// Everything that can go wrong in the preview.
#[derive(Debug)]
pub enum PreviewError {
    /// No adapter: the message includes [`INSTALL_HINT`].
    NoAdapter(String),
    /// The adapter would not give a device.
    Device(String),
    /// A texture file could not be read or decoded, or its data does not fit its property.
    Texture(String),
    /// wgpu rejected something (a shader, a pipeline, a size); the message is wgpu's.
    Gpu(String),
    /// A call in the wrong order or with a bad argument (e.g. render before set_material).
    Usage(String),
}

impl fmt::Display for PreviewError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PreviewError::NoAdapter(m)
            | PreviewError::Device(m)
            | PreviewError::Texture(m)
            | PreviewError::Gpu(m)
            | PreviewError::Usage(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for PreviewError {}

/// The adapter the preview uses: the preferred one, else a fallback (software) adapter.
async fn find_adapter() -> Result<wgpu::Adapter, PreviewError> {
    // The primary backends (Vulkan, Metal, DX12) unless WGPU_BACKEND says otherwise: wgpu is
    // built with GL too (egui's test harness asks for it), but a GL adapter on a machine without
    // a Vulkan driver is not one the preview is tested on, and the skip tests expect none.
    let mut descriptor = wgpu::InstanceDescriptor::new_without_display_handle();
    descriptor.backends = wgpu::Backends::PRIMARY;
    let instance = wgpu::Instance::new(descriptor.with_env());
    let options = wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::from_env()
            .unwrap_or(wgpu::PowerPreference::HighPerformance),
        force_fallback_adapter: false,
        compatible_surface: None,
        apply_limit_buckets: false,
    };
    let adapter = match instance.request_adapter(&options).await {
        Ok(a) => a,
        Err(first) => {
            let fallback = wgpu::RequestAdapterOptions {
                force_fallback_adapter: true,
                ..options
            };
            instance
                .request_adapter(&fallback)
                .await
                .map_err(|_| PreviewError::NoAdapter(format!("{INSTALL_HINT} ({first})")))?
        }
    };
    Ok(adapter)
}

/// Whether the machine has a GPU adapter (its description), or the install hint: for a program
/// that must say so before it opens a window (`matgraph edit`).
pub fn adapter_available() -> Result<String, String> {
    match pollster::block_on(find_adapter()) {
        Ok(a) => {
            let i = a.get_info();
            Ok(format!("{} ({:?}, {:?})", i.name, i.backend, i.device_type))
        }
        Err(e) => Err(e.to_string()),
    }
}

/// A headless renderer for the preview scene: one device, reused across materials.
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    adapter_info: wgpu::AdapterInfo,
    shader_f16: bool,
    scene: Scene,
    scene_buffer: wgpu::Buffer,
    object_buffer: wgpu::Buffer,
    scene_layout: wgpu::BindGroupLayout,
    scene_group: wgpu::BindGroup,
    mesh: MeshBuffers,
    material: Option<MaterialState>,
    target: Option<Target>,
    pipelines_built: u64,
    sky: Option<CubeData>,
}

/// The uniform buffers' sizes, from the one scene ABI (`ir::SCENE_UNIFORM` / `OBJECT_UNIFORM`).
fn uniform_size(members: &[matgraph_graph::ir::UniformMember]) -> u64 {
    u64::from(matgraph_graph::ir::uniform_offsets(members).1)
}

impl Renderer {
    /// Opens a headless device (no surface). Requests `SHADER_F16` when the adapter has it.
    pub fn new() -> Result<Renderer, PreviewError> {
        pollster::block_on(Self::new_async())
    }

    async fn new_async() -> Result<Renderer, PreviewError> {
        let adapter = find_adapter().await?;
        let adapter_info = adapter.get_info();
        let mut required_features = wgpu::Features::empty();
        if adapter.features().contains(wgpu::Features::SHADER_F16) {
            required_features |= wgpu::Features::SHADER_F16;
        }
        // For `frame_times`; nothing else reads the clock.
        if adapter.features().contains(wgpu::Features::TIMESTAMP_QUERY) {
            required_features |= wgpu::Features::TIMESTAMP_QUERY;
        }
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("matgraph preview"),
                required_features,
                required_limits: adapter.limits(),
                ..Default::default()
            })
            .await
            .map_err(|e| {
                PreviewError::Device(format!(
                    "the adapter `{}` would not open a device: {e}",
                    adapter_info.name
                ))
            })?;
        Ok(Renderer::from_device(device, queue, adapter_info))
    }

    /// A renderer on a device someone else opened (the editor's: eframe's `wgpu_render_state`),
    /// so that its targets can be shown as egui textures without a copy between devices.
    /// `shader-f16` is used when the device was opened with it.
    pub fn from_device(
        device: wgpu::Device,
        queue: wgpu::Queue,
        adapter_info: wgpu::AdapterInfo,
    ) -> Renderer {
        let shader_f16 = device.features().contains(wgpu::Features::SHADER_F16);

        let uniform_entry = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let scene_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("scene"),
            entries: &[uniform_entry(0), uniform_entry(1)],
        });
        let uniform_buffer = |label, size| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let scene_buffer = uniform_buffer("scene", uniform_size(matgraph_graph::ir::SCENE_UNIFORM));
        let object_buffer =
            uniform_buffer("object", uniform_size(matgraph_graph::ir::OBJECT_UNIFORM));
        let scene_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("scene"),
            layout: &scene_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: scene_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: object_buffer.as_entire_binding(),
                },
            ],
        });
        let mesh = upload_mesh(&device, MeshKind::Sphere);
        let mut r = Renderer {
            device,
            queue,
            adapter_info,
            shader_f16,
            scene: Scene::default(),
            scene_buffer,
            object_buffer,
            scene_layout,
            scene_group,
            mesh,
            material: None,
            target: None,
            pipelines_built: 0,
            sky: None,
        };
        r.set_scene(&Scene::default());
        r
    }

    /// The device has `shader-f16`: compile materials with `Options { shader_f16: true, .. }`.
    pub fn shader_f16(&self) -> bool {
        self.shader_f16
    }

    /// The adapter's name, backend and type, for logs and reports.
    pub fn adapter_description(&self) -> String {
        let i = &self.adapter_info;
        format!("{} ({:?}, {:?})", i.name, i.backend, i.device_type)
    }

    /// How many render pipelines this renderer has built (one per `set_material`).
    pub fn pipelines_built(&self) -> u64 {
        self.pipelines_built
    }

    /// The scene last given to `set_scene`.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The mesh drawn.
    pub fn mesh(&self) -> MeshKind {
        self.mesh.kind
    }

    /// The material last given to `set_material`.
    pub fn material(&self) -> Option<&Material> {
        self.material.as_ref().map(|m| &m.material)
    }

    /// Uses a new material (the graph-change path): rebuilds the shader module, the material
    /// bind group layout, the pipeline and the bind group on the same device. Property values
    /// reset to the material's defaults.
    pub fn set_material(
        &mut self,
        material: &Material,
        shader: &Shader,
        textures: &Textures,
    ) -> Result<(), PreviewError> {
        if shader.interface.uses_f16 && !self.shader_f16 {
            return Err(PreviewError::Usage(format!(
                "the shader uses f16 but the adapter `{}` has no shader-f16: compile with \
                 Options {{ shader_f16: false, .. }} (see Renderer::shader_f16)",
                self.adapter_info.name
            )));
        }
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let built = self.build_material(material, shader, textures, Pass::Preview);
        let error = pollster::block_on(scope.pop());
        let state = built?;
        if let Some(e) = error {
            return Err(PreviewError::Gpu(format!(
                "wgpu rejected the material `{}`: {e}",
                material.name()
            )));
        }
        self.pipelines_built += 1;
        self.material = Some(state);
        Ok(())
    }

    fn build_material(
        &mut self,
        material: &Material,
        shader: &Shader,
        textures: &Textures,
        pass: Pass,
    ) -> Result<MaterialState, PreviewError> {
        let gpu = Gpu {
            device: &self.device,
            queue: &self.queue,
            scene_layout: &self.scene_layout,
        };
        pipeline::build_material(gpu, &mut self.sky, material, shader, textures, pass)
    }

    /// Sets property values (`values[i]` for property `i`, components row-major as in the
    /// document; `None`: the default). Only rewrites the material uniform buffer; textures and
    /// the pipeline stay. A value must have the property's number of components and be finite;
    /// texture properties take `None` (their images come with `set_material`).
    pub fn set_properties(&mut self, values: &[Option<Vec<f64>>]) -> Result<(), PreviewError> {
        let Some(m) = &mut self.material else {
            return Err(PreviewError::Usage(
                "set_properties before set_material".into(),
            ));
        };
        let props = &m.material.properties();
        if values.len() > props.len() {
            return Err(PreviewError::Usage(format!(
                "{} property values for a material with {} properties",
                values.len(),
                props.len()
            )));
        }
        for (p, v) in props.iter().zip(values) {
            let Some(v) = v else { continue };
            if matches!(p.ty, PropertyType::Texture2d | PropertyType::TextureCube) {
                return Err(PreviewError::Usage(format!(
                    "property `{}` is a texture: give its image to set_material",
                    p.name
                )));
            }
            if v.len() != p.default.len() {
                return Err(PreviewError::Usage(format!(
                    "property `{}` takes {} numbers, got {}",
                    p.name,
                    p.default.len(),
                    v.len()
                )));
            }
            if v.iter().any(|x| !x.is_finite()) {
                return Err(PreviewError::Usage(format!(
                    "property `{}`: values must be finite",
                    p.name
                )));
            }
        }
        m.values = values.to_vec();
        m.values.resize(m.material.properties().len(), None);
        if let Some(buf) = &m.uniform {
            let bytes = m.layout.pack(&m.material, &m.values);
            self.queue.write_buffer(buf, 0, &bytes);
        }
        Ok(())
    }

    /// Sets one property by name (see [`Renderer::set_properties`]).
    pub fn set_property(&mut self, name: &str, value: Vec<f64>) -> Result<(), PreviewError> {
        let Some(m) = &self.material else {
            return Err(PreviewError::Usage(
                "set_property before set_material".into(),
            ));
        };
        let Some(i) = m.material.properties().iter().position(|p| p.name == name) else {
            return Err(PreviewError::Usage(format!(
                "the material has no property `{name}`"
            )));
        };
        let mut values = m.values.clone();
        values[i] = Some(value);
        self.set_properties(&values)
    }

    /// The property values in use (`None`: the default).
    pub fn properties(&self) -> &[Option<Vec<f64>>] {
        self.material
            .as_ref()
            .map(|m| m.values.as_slice())
            .unwrap_or(&[])
    }

    /// Sets camera, light, ambient, time, model matrix and background: rewrites the scene and
    /// object uniforms only.
    pub fn set_scene(&mut self, scene: &Scene) {
        self.scene = scene.clone();
        let aspect = self
            .target
            .as_ref()
            .map(|t| t.width as f64 / t.height as f64)
            .unwrap_or(1.0);
        self.queue
            .write_buffer(&self.scene_buffer, 0, &scene.scene_uniform(aspect));
        self.queue
            .write_buffer(&self.object_buffer, 0, &scene.object_uniform());
    }

    /// Draws `kind` from now on.
    pub fn set_mesh(&mut self, kind: MeshKind) {
        if self.mesh.kind != kind {
            self.mesh = upload_mesh(&self.device, kind);
        }
    }

    /// Renders one frame and reads it back (8-bit sRGB RGBA).
    pub fn render(&mut self, width: u32, height: u32) -> Result<RgbaImage, PreviewError> {
        self.draw_frame(width, height, true)?;
        let Some(target) = &self.target else {
            unreachable!("draw_frame made the target");
        };
        read_back(&self.device, target)
    }

    /// Draws one frame into the colour target; with `read`, also copies it to the read-back
    /// buffer (the editor shows the target as a texture and reads nothing back).
    fn draw_frame(&mut self, width: u32, height: u32, read: bool) -> Result<(), PreviewError> {
        let max = self.device.limits().max_texture_dimension_2d;
        if width == 0 || height == 0 || width > max || height > max {
            return Err(PreviewError::Usage(format!(
                "image size {width}x{height} is outside 1..={max}"
            )));
        }
        if self.material.is_none() {
            return Err(PreviewError::Usage("render before set_material".into()));
        }
        if self
            .target
            .as_ref()
            .is_none_or(|t| (t.width, t.height) != (width, height))
        {
            self.target = Some(create_target(&self.device, width, height));
        }
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        self.queue.write_buffer(
            &self.scene_buffer,
            0,
            &self.scene.scene_uniform(width as f64 / height as f64),
        );
        let (Some(target), Some(m)) = (&self.target, &self.material) else {
            unreachable!("checked above");
        };
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("preview frame"),
            });
        self.encode_draw(&mut encoder, target, m, None);
        if read {
            encoder.copy_texture_to_buffer(
                wgpu::TexelCopyTextureInfo {
                    texture: &target.color,
                    mip_level: 0,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::TexelCopyBufferInfo {
                    buffer: &target.readback,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(target.padded_row),
                        rows_per_image: Some(height),
                    },
                },
                wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: 1,
                },
            );
        }
        self.queue.submit([encoder.finish()]);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(PreviewError::Gpu(format!("wgpu rejected the frame: {e}")));
        }
        Ok(())
    }

    /// Records the preview pass (clear, draw the mesh with the material) into `encoder`, with
    /// GPU timestamps at its start and end when `timestamps` is given.
    fn encode_draw(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &Target,
        m: &MaterialState,
        timestamps: Option<&wgpu::QuerySet>,
    ) {
        let bg = self.scene.background;
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("preview"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &target.color_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color {
                        r: bg[0],
                        g: bg[1],
                        b: bg[2],
                        a: bg[3],
                    }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &target.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: timestamps.map(|query_set| wgpu::RenderPassTimestampWrites {
                query_set,
                beginning_of_pass_write_index: Some(0),
                end_of_pass_write_index: Some(1),
            }),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&m.pipeline);
        pass.set_bind_group(0, &self.scene_group, &[]);
        pass.set_bind_group(1, &m.bind_group, &[]);
        pass.set_vertex_buffer(0, self.mesh.vertices.slice(..));
        pass.set_index_buffer(self.mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..self.mesh.count, 0, 0..1);
    }
}
