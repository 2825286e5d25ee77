//! matgraph as a build step: `build.rs` compiles `materials/*.json` (see it), and this crate
//! draws a material with plain wgpu, headless, from what the build generated:
//!
//! - `tinted::WGSL`: the shader module;
//! - `tinted::MaterialUniforms`: the typed uniform struct (`bytemuck::bytes_of` is the buffer);
//! - `tinted::TEXTURES`, `tinted::t__MainTex`, ...: the bindings of group 1;
//! - `tinted::VERTEX_ATTRIBUTES`: which vertex attributes the shader reads.
//!
//! The engine side (the scene and object uniforms of group 0, the vertex format) is the shader
//! interface of matgraph's spec, section 6, written out here by hand as an engine would.

use wgpu::util::DeviceExt;

// One module per material: `tinted`, `pulse`.
include!(concat!(env!("OUT_DIR"), "/matgraph_materials.rs"));

/// Group 0, binding 0: the scene (208 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct SceneUniforms {
    pub view_proj: [[f32; 4]; 4],
    pub view: [[f32; 4]; 4],
    pub camera_pos: [f32; 4],
    /// w = 0: xyz is the direction towards a directional light; w = 1: a point light.
    pub light_pos: [f32; 4],
    /// rgb: I_in.
    pub light_color: [f32; 4],
    /// rgb: I_a.
    pub ambient: [f32; 4],
    /// x: seconds.
    pub time: [f32; 4],
}

const IDENTITY: [[f32; 4]; 4] = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];

impl Default for SceneUniforms {
    /// Identity camera (clip space = world space), a white directional light shining along -z
    /// (towards +z), no ambient light, time 0.
    fn default() -> Self {
        SceneUniforms {
            view_proj: IDENTITY,
            view: IDENTITY,
            camera_pos: [0.0, 0.0, 1.0, 1.0],
            light_pos: [0.0, 0.0, 1.0, 0.0],
            light_color: [1.0, 1.0, 1.0, 1.0],
            ambient: [0.0, 0.0, 0.0, 1.0],
            time: [0.0; 4],
        }
    }
}

/// Group 0, binding 1: the object (128 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ObjectUniforms {
    pub model: [[f32; 4]; 4],
    pub normal_matrix: [[f32; 4]; 4],
}

/// Every attribute of the shader interface (locations 0-5); a shader declares a subset.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub tangent: [f32; 4],
    pub uv0: [f32; 2],
    pub uv1: [f32; 2],
    pub color: [f32; 4],
}

/// What the draw needs of a generated material module.
pub struct MaterialDesc<'a> {
    pub wgsl: &'a str,
    /// `bytemuck::bytes_of(&uniforms)`; ignored when the shader binds no uniform buffer.
    pub uniforms: &'a [u8],
    pub has_uniforms: bool,
    /// (texture binding, sampler binding, cube) of each texture; each gets a white texel.
    pub textures: Vec<(u32, u32, bool)>,
    pub attributes: &'a [u32],
}

impl<'a> MaterialDesc<'a> {
    /// The `tinted` material with these uniforms.
    pub fn tinted(uniforms: &'a tinted::MaterialUniforms) -> Self {
        MaterialDesc {
            wgsl: tinted::WGSL,
            uniforms: bytemuck::bytes_of(uniforms),
            has_uniforms: tinted::HAS_UNIFORMS,
            textures: tinted::TEXTURES
                .iter()
                .map(|t| (t.texture_binding, t.sampler_binding, t.cube))
                .collect(),
            attributes: tinted::VERTEX_ATTRIBUTES,
        }
    }

    /// The `pulse` material with these uniforms.
    pub fn pulse(uniforms: &'a pulse::MaterialUniforms) -> Self {
        MaterialDesc {
            wgsl: pulse::WGSL,
            uniforms: bytemuck::bytes_of(uniforms),
            has_uniforms: pulse::HAS_UNIFORMS,
            textures: pulse::TEXTURES
                .iter()
                .map(|t| (t.texture_binding, t.sampler_binding, t.cube))
                .collect(),
            attributes: pulse::VERTEX_ATTRIBUTES,
        }
    }
}

/// An 8-bit RGBA image (linear, `Rgba8Unorm`), rows from the top.
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<[u8; 4]>,
}

impl Image {
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        self.pixels[(y * self.width + x) as usize]
    }
}

const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// Draws a quad covering the whole `size` x `size` target with the material and reads it back.
pub fn draw(material: &MaterialDesc, scene: &SceneUniforms, size: u32) -> Result<Image, String> {
    pollster::block_on(draw_async(material, scene, size))
}

async fn draw_async(
    material: &MaterialDesc<'_>,
    scene: &SceneUniforms,
    size: u32,
) -> Result<Image, String> {
    let (device, queue) = open_device().await?;
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("material"),
        source: wgpu::ShaderSource::Wgsl(material.wgsl.into()),
    });
    let (scene_layout, scene_group, _scene_buffers) = scene_group(&device, scene);
    let (material_layout, material_group, _material_buffer) =
        material_group(&device, &queue, material);
    let (vertices, count) = quad(&device);
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("material"),
        bind_group_layouts: &[Some(&scene_layout), Some(&material_layout)],
        immediate_size: 0,
    });
    let pipeline = pipeline(&device, &module, &pipeline_layout, material);
    let target = Target::new(&device, size);
    let mut encoder = device.create_command_encoder(&Default::default());
    {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("draw"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &target.view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &scene_group, &[]);
        pass.set_bind_group(1, &material_group, &[]);
        pass.set_vertex_buffer(0, vertices.slice(..));
        pass.draw(0..count, 0..1);
    }
    target.copy_out(&mut encoder);
    queue.submit([encoder.finish()]);
    if let Some(e) = scope.pop().await {
        return Err(format!("wgpu rejected the draw: {e}"));
    }
    target.read(&device)
}

/// A device on the preferred adapter, else on a fallback (software) one.
async fn open_device() -> Result<(wgpu::Device, wgpu::Queue), String> {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let mut options = wgpu::RequestAdapterOptions::default();
    let adapter = match instance.request_adapter(&options).await {
        Ok(a) => a,
        Err(_) => {
            options.force_fallback_adapter = true;
            instance.request_adapter(&options).await.map_err(|e| {
                format!(
                    "no GPU adapter ({e}): install a Vulkan driver; on a CPU-only Debian/Ubuntu \
                     machine `apt-get install mesa-vulkan-drivers` (lavapipe)"
                )
            })?
        }
    };
    adapter
        .request_device(&wgpu::DeviceDescriptor::default())
        .await
        .map_err(|e| format!("no device: {e}"))
}

/// A uniform buffer binding seen by both stages.
fn uniform_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

fn uniform_buffer(device: &wgpu::Device, label: &str, contents: &[u8]) -> wgpu::Buffer {
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents,
        usage: wgpu::BufferUsages::UNIFORM,
    })
}

/// Group 0: the scene and object uniforms (an identity model matrix), with their buffers.
fn scene_group(
    device: &wgpu::Device,
    scene: &SceneUniforms,
) -> (wgpu::BindGroupLayout, wgpu::BindGroup, [wgpu::Buffer; 2]) {
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("scene"),
        entries: &[uniform_entry(0), uniform_entry(1)],
    });
    let scene_buf = uniform_buffer(device, "scene", bytemuck::bytes_of(scene));
    let object = ObjectUniforms {
        model: IDENTITY,
        normal_matrix: IDENTITY,
    };
    let object_buf = uniform_buffer(device, "object", bytemuck::bytes_of(&object));
    let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("scene"),
        layout: &layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: scene_buf.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: object_buf.as_entire_binding(),
            },
        ],
    });
    (layout, group, [scene_buf, object_buf])
}

/// Group 1: the material uniform struct, then each texture (a white texel) and sampler, with
/// the uniform buffer.
fn material_group(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    material: &MaterialDesc,
) -> (wgpu::BindGroupLayout, wgpu::BindGroup, wgpu::Buffer) {
    let both = wgpu::ShaderStages::VERTEX_FRAGMENT;
    let mut entries = Vec::new();
    if material.has_uniforms {
        entries.push(uniform_entry(0));
    }
    for &(tb, sb, cube) in &material.textures {
        entries.push(wgpu::BindGroupLayoutEntry {
            binding: tb,
            visibility: both,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: true },
                view_dimension: view_dimension(cube),
                multisampled: false,
            },
            count: None,
        });
        entries.push(wgpu::BindGroupLayoutEntry {
            binding: sb,
            visibility: both,
            ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
            count: None,
        });
    }
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("material"),
        entries: &entries,
    });
    let material_buf = uniform_buffer(device, "material", material.uniforms);
    let views: Vec<wgpu::TextureView> = material
        .textures
        .iter()
        .map(|&(_, _, cube)| white_texture(device, queue, cube))
        .collect();
    let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        ..Default::default()
    });
    let mut group_entries = Vec::new();
    if material.has_uniforms {
        group_entries.push(wgpu::BindGroupEntry {
            binding: 0,
            resource: material_buf.as_entire_binding(),
        });
    }
    for (&(tb, sb, _), view) in material.textures.iter().zip(&views) {
        group_entries.push(wgpu::BindGroupEntry {
            binding: tb,
            resource: wgpu::BindingResource::TextureView(view),
        });
        group_entries.push(wgpu::BindGroupEntry {
            binding: sb,
            resource: wgpu::BindingResource::Sampler(&sampler),
        });
    }
    let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("material"),
        layout: &layout,
        entries: &group_entries,
    });
    (layout, group, material_buf)
}

fn view_dimension(cube: bool) -> wgpu::TextureViewDimension {
    if cube {
        wgpu::TextureViewDimension::Cube
    } else {
        wgpu::TextureViewDimension::D2
    }
}

/// A one-texel white texture (six layers for a cube), viewed as the binding expects.
fn white_texture(device: &wgpu::Device, queue: &wgpu::Queue, cube: bool) -> wgpu::TextureView {
    let layers = if cube { 6 } else { 1 };
    let texture = device.create_texture_with_data(
        queue,
        &wgpu::TextureDescriptor {
            label: Some("white"),
            size: wgpu::Extent3d {
                width: 1,
                height: 1,
                depth_or_array_layers: layers,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8UnormSrgb,
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        &vec![255u8; 4 * layers as usize],
    );
    texture.create_view(&wgpu::TextureViewDescriptor {
        dimension: Some(view_dimension(cube)),
        ..Default::default()
    })
}

/// Two triangles covering clip space, every attribute filled; and their vertex count.
fn quad(device: &wgpu::Device) -> (wgpu::Buffer, u32) {
    let corner = |x: f32, y: f32| Vertex {
        position: [x, y, 0.5],
        normal: [0.0, 0.0, 1.0],
        tangent: [1.0, 0.0, 0.0, 1.0],
        uv0: [(x + 1.0) / 2.0, (y + 1.0) / 2.0],
        uv1: [(x + 1.0) / 2.0, (y + 1.0) / 2.0],
        color: [1.0; 4],
    };
    let quad = [
        corner(-1.0, -1.0),
        corner(1.0, -1.0),
        corner(1.0, 1.0),
        corner(-1.0, -1.0),
        corner(1.0, 1.0),
        corner(-1.0, 1.0),
    ];
    let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("quad"),
        contents: bytemuck::cast_slice(&quad),
        usage: wgpu::BufferUsages::VERTEX,
    });
    (buffer, quad.len() as u32)
}

fn pipeline(
    device: &wgpu::Device,
    module: &wgpu::ShaderModule,
    layout: &wgpu::PipelineLayout,
    material: &MaterialDesc,
) -> wgpu::RenderPipeline {
    // The vertex buffer holds all six attributes; the layout lists those the shader reads.
    const FORMATS: [(wgpu::VertexFormat, u64); 6] = [
        (wgpu::VertexFormat::Float32x3, 0),
        (wgpu::VertexFormat::Float32x3, 12),
        (wgpu::VertexFormat::Float32x4, 24),
        (wgpu::VertexFormat::Float32x2, 40),
        (wgpu::VertexFormat::Float32x2, 48),
        (wgpu::VertexFormat::Float32x4, 56),
    ];
    let attributes: Vec<wgpu::VertexAttribute> = material
        .attributes
        .iter()
        .map(|&loc| wgpu::VertexAttribute {
            format: FORMATS[loc as usize].0,
            offset: FORMATS[loc as usize].1,
            shader_location: loc,
        })
        .collect();
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("material"),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<Vertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &attributes,
            })],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: None,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &[Some(FORMAT.into())],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// The square colour target and the buffer it is read back through.
struct Target {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    readback: wgpu::Buffer,
    size: u32,
    /// Bytes per read-back row (padded to wgpu's alignment).
    row: u32,
}

impl Target {
    fn new(device: &wgpu::Device, size: u32) -> Target {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("target"),
            size: wgpu::Extent3d {
                width: size,
                height: size,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let row = (size * 4).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
            * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: (row * size) as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let view = texture.create_view(&Default::default());
        Target {
            texture,
            view,
            readback,
            size,
            row,
        }
    }

    /// Records the copy of the drawn target into the read-back buffer.
    fn copy_out(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.row),
                    rows_per_image: Some(self.size),
                },
            },
            wgpu::Extent3d {
                width: self.size,
                height: self.size,
                depth_or_array_layers: 1,
            },
        );
    }

    /// Waits for the copy and returns the image (padding dropped).
    fn read(&self, device: &wgpu::Device) -> Result<Image, String> {
        let slice = self.readback.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| format!("waiting for the GPU: {e}"))?;
        rx.recv()
            .map_err(|_| "the read-back never finished".to_owned())?
            .map_err(|e| format!("cannot read back: {e}"))?;
        let data = slice
            .get_mapped_range()
            .map_err(|e| format!("cannot map: {e}"))?;
        let size = self.size;
        let pixels = data
            .chunks(self.row as usize)
            .take(size as usize)
            .flat_map(|r| {
                r[..(size * 4) as usize]
                    .chunks(4)
                    .map(|p| [p[0], p[1], p[2], p[3]])
            })
            .collect();
        Ok(Image {
            width: size,
            height: size,
            pixels,
        })
    }
}
