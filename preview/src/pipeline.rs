//! A material's GPU state: the shader module (naga IR, never text), the material bind group
//! layout, the render pipeline and the bind group with its uniform buffer and textures.
//!
//! Pipeline state, fixed for every material: one vertex buffer with all the attributes of
//! `ir::VERTEX_ATTRIBUTES` (the shader declares a subset); counter-clockwise front faces; no
//! MSAA. The preview pass culls back faces, tests depth (`Less`, no writes for alpha and
//! additive blending) and blends by `Interface::blend`; a probe pass does none of those.

use crate::textures::{self, BoundTexture, Textures};
use crate::{COLOR_FORMAT, DEPTH_FORMAT, PreviewError};
use matgraph_codegen::layout::Layout;
use matgraph_codegen::{Interface, Shader};
use matgraph_graph::{Blend, Material};
use matgraph_reference::scene::Vertex;
use matgraph_reference::texture::CubeData;

/// A probe pass's colour target (`probe::FORMAT`): f32 per channel, so that the value read
/// back is the shader's own, not an 8-bit rounding of it.
pub const PROBE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;

/// Which pipeline `build_material` makes: the preview's (sRGB colour, depth, back faces culled)
/// or a probe's (float colour, no depth, no culling, no blending).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(crate) enum Pass {
    Preview,
    Probe,
}

/// The per-material GPU state that `set_material` rebuilds.
pub(crate) struct MaterialState {
    pub(crate) material: Material,
    pub(crate) layout: Layout,
    pub(crate) pipeline: wgpu::RenderPipeline,
    pub(crate) uniform: Option<wgpu::Buffer>,
    pub(crate) bind_group: wgpu::BindGroup,
    pub(crate) values: Vec<Option<Vec<f64>>>,
}

/// The device, queue and scene bind group layout a material's pipeline is built against: a
/// [`crate::Renderer`]'s own, or clones of them on a compile thread (`live::MaterialBuilder`).
#[derive(Copy, Clone)]
pub(crate) struct Gpu<'a> {
    pub(crate) device: &'a wgpu::Device,
    pub(crate) queue: &'a wgpu::Queue,
    pub(crate) scene_layout: &'a wgpu::BindGroupLayout,
}

/// Everything `material` needs on the GPU, with its property values at their defaults.
pub(crate) fn build_material(
    gpu: Gpu<'_>,
    sky: &mut Option<CubeData>,
    material: &Material,
    shader: &Shader,
    textures: &Textures,
    pass: Pass,
) -> Result<MaterialState, PreviewError> {
    let (device, queue) = (gpu.device, gpu.queue);
    let layout = &shader.layout;
    // The validated module itself (what the text and every other target are written from):
    // wgpu takes naga IR, so the text is never parsed again.
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(material.name()),
        source: wgpu::ShaderSource::Naga(std::borrow::Cow::Owned(shader.module.clone())),
    });
    let material_layout = material_group_layout(device, layout, &shader.interface);
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("material"),
        bind_group_layouts: &[Some(gpu.scene_layout), Some(&material_layout)],
        immediate_size: 0,
    });
    let pipeline = render_pipeline(
        device,
        &module,
        &pipeline_layout,
        material.name(),
        shader.interface.blend,
        pass,
    );
    let values = vec![None; material.properties().len()];
    let uniform = material_uniform(device, queue, material, layout, &values);
    let bound = textures::upload_material_textures(device, queue, sky, material, layout, textures)?;
    let bind_group = material_group(device, &material_layout, uniform.as_ref(), &bound);
    Ok(MaterialState {
        material: material.clone(),
        layout: layout.clone(),
        pipeline,
        uniform,
        bind_group,
        values,
    })
}

/// Group 1: the material uniform (when the struct has members), then texture/sampler pairs,
/// visible to the vertex stage only where the vertex stage samples them.
fn material_group_layout(
    device: &wgpu::Device,
    layout: &Layout,
    interface: &Interface,
) -> wgpu::BindGroupLayout {
    let mut entries = Vec::new();
    if !layout.members.is_empty() {
        entries.push(wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        });
    }
    for t in &layout.textures {
        let visibility = if interface.vertex_textures.contains(&t.property) {
            wgpu::ShaderStages::VERTEX_FRAGMENT
        } else {
            wgpu::ShaderStages::FRAGMENT
        };
        entries.push(wgpu::BindGroupLayoutEntry {
            binding: t.texture_binding,
            visibility,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: true },
                view_dimension: if t.cube {
                    wgpu::TextureViewDimension::Cube
                } else {
                    wgpu::TextureViewDimension::D2
                },
                multisampled: false,
            },
            count: None,
        });
        entries.push(wgpu::BindGroupLayoutEntry {
            binding: t.sampler_binding,
            visibility,
            ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
            count: None,
        });
    }
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("material"),
        entries: &entries,
    })
}

/// The vertex buffer's attributes: `ir::VERTEX_ATTRIBUTES` in order (location = index), at
/// the offsets of the scene's `Vertex`.
fn vertex_attributes() -> Vec<wgpu::VertexAttribute> {
    matgraph_graph::ir::VERTEX_ATTRIBUTES
        .iter()
        .map(|a| match a.width {
            2 => wgpu::VertexFormat::Float32x2,
            3 => wgpu::VertexFormat::Float32x3,
            _ => wgpu::VertexFormat::Float32x4,
        })
        .zip(Vertex::OFFSETS)
        .enumerate()
        .map(|(location, (format, offset))| wgpu::VertexAttribute {
            format,
            offset,
            shader_location: location as u32,
        })
        .collect()
}

/// Opaque: none; alpha: `src-alpha, one-minus-src-alpha`; additive: `one, one`.
fn blend_state(blend: Blend) -> Option<wgpu::BlendState> {
    let add_one_one = wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::One,
        dst_factor: wgpu::BlendFactor::One,
        operation: wgpu::BlendOperation::Add,
    };
    match blend {
        Blend::Opaque => None,
        Blend::Alpha => Some(wgpu::BlendState::ALPHA_BLENDING),
        Blend::Additive => Some(wgpu::BlendState {
            color: add_one_one,
            alpha: add_one_one,
        }),
    }
}

fn render_pipeline(
    device: &wgpu::Device,
    module: &wgpu::ShaderModule,
    layout: &wgpu::PipelineLayout,
    name: &str,
    blend: Blend,
    pass: Pass,
) -> wgpu::RenderPipeline {
    let attributes = vertex_attributes();
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(name),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: Vertex::STRIDE,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &attributes,
            })],
        },
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            strip_index_format: None,
            front_face: wgpu::FrontFace::Ccw,
            cull_mode: match pass {
                Pass::Preview => Some(wgpu::Face::Back),
                Pass::Probe => None,
            },
            unclipped_depth: false,
            polygon_mode: wgpu::PolygonMode::Fill,
            conservative: false,
        },
        depth_stencil: match pass {
            Pass::Preview => Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(blend == Blend::Opaque),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            Pass::Probe => None,
        },
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: match pass {
                    Pass::Preview => COLOR_FORMAT,
                    Pass::Probe => PROBE_FORMAT,
                },
                blend: match pass {
                    Pass::Preview => blend_state(blend),
                    Pass::Probe => None,
                },
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// The material uniform buffer holding `values` (none when the struct has no members).
fn material_uniform(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    material: &Material,
    layout: &Layout,
    values: &[Option<Vec<f64>>],
) -> Option<wgpu::Buffer> {
    if layout.members.is_empty() {
        return None;
    }
    let bytes = layout.pack(material, values);
    let buf = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("material uniforms"),
        size: bytes.len() as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    queue.write_buffer(&buf, 0, &bytes);
    Some(buf)
}

fn material_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    uniform: Option<&wgpu::Buffer>,
    textures: &[BoundTexture],
) -> wgpu::BindGroup {
    let mut entries = Vec::new();
    if let Some(u) = uniform {
        entries.push(wgpu::BindGroupEntry {
            binding: 0,
            resource: u.as_entire_binding(),
        });
    }
    for t in textures {
        entries.push(wgpu::BindGroupEntry {
            binding: t.texture_binding,
            resource: wgpu::BindingResource::TextureView(&t.view),
        });
        entries.push(wgpu::BindGroupEntry {
            binding: t.sampler_binding,
            resource: wgpu::BindingResource::Sampler(&t.sampler),
        });
    }
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("material"),
        layout,
        entries: &entries,
    })
}
