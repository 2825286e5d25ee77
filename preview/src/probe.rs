//! Graph unit tests on the GPU: a material's colour, or any node's output, at one
//! [`Probe`] point, computed by the generated WGSL in a one-pixel render.
//!
//! How a probe renders:
//! - A variant of the material is compiled whose `surface_output` is replaced by the value under
//!   test, written unlit and unblended as the pixel: components 0-2 as rgb and 3 as alpha, zero
//!   padded; a value with more than four components (a matrix) takes one render per four. Its
//!   `vertex_output` is dropped, as the reference probe ignores it: the probe gives the point's
//!   position and normal directly. Every expression is then computed in the fragment stage.
//! - The camera sits at `position + normalize(view_dir)` looking at `position` (the probe's
//!   scene, [`Probe::scene`]) with a very narrow field of view ([`FOV_Y_DEGREES`]), the object
//!   transform is the identity and the light is directional towards `light_dir`, so view and
//!   light directions arrive as given, and barely change across the pixel.
//! - One triangle in the plane through `position` facing the camera covers the 1x1 target. Its
//!   corners project to the NDC points (-1, -1), (3, -1), (-1, 3), which lie on the rasteriser's
//!   sub-pixel grid, so the pixel centre (NDC 0, 0) has the exact barycentrics (1/2, 1/4, 1/4)
//!   and the interpolated position is `position` to f32 rounding. Every other attribute (normal,
//!   tangent, uv, colour) is the same at the three corners, so it arrives exactly and its
//!   derivatives are zero: textures sample mip level 0, as in the reference probe.
//! - The target is `Rgba32Float`: values above 1, below 0 and at full f32 precision survive.
//!
//! Textures take their declared defaults, cubes the generated sky (as [`reference::probe_values`]
//! does), so both evaluators see the same texels.
//!
//! [`reference::probe_values`]: matgraph_reference::probe_values

use crate::pipeline::{MaterialState, Pass};
use crate::{PreviewError, Renderer, Textures};
use matgraph_codegen::Options;
use matgraph_graph::Material;
use matgraph_graph::check::ProbeVariant;
use matgraph_reference::Probe;
use matgraph_reference::scene::{self, Scene, Vertex};
use matgraph_reference::unit::{self, Outcome};

/// The probe target's format.
pub use crate::pipeline::PROBE_FORMAT as FORMAT;

/// The probe camera's field of view: narrow, so that the one pixel spans 1.7e-4 radians and
/// quantities that follow the position (view direction, reflection vector) change by no more
/// than that across it; their texture lookups stay at mip level 0, as in the reference.
pub const FOV_Y_DEGREES: f64 = 0.01;

/// What a probe reads.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Target<'a> {
    /// The surface colour (rgb) and alpha, before blending and alpha clipping.
    Color,
    /// A node's output (`port` None: its default output).
    Node {
        node: &'a str,
        port: Option<&'a str>,
    },
}

/// The variant materials whose pixels hold the target's value, four components each, and the
/// number of components ([`Material::probe_variant`] makes each).
pub fn variants(material: &Material, target: Target) -> Result<(Vec<Material>, usize), String> {
    let what = match target {
        Target::Color => ProbeVariant::Surface,
        Target::Node { node, port } => {
            let value = material.output(node, port).ok_or_else(|| match port {
                Some(p) => format!(
                    "node `{node}` has no live output `{p}` (is it dead, or an output node?)"
                ),
                None => {
                    format!("node `{node}` has no live output (is it dead, or an output node?)")
                }
            })?;
            ProbeVariant::Value(value)
        }
    };
    let n = material.probe_width(what)?;
    let out = (0..n)
        .step_by(4)
        .map(|first| material.probe_variant(what, first))
        .collect::<Result<_, _>>()?;
    Ok((out, n))
}

/// The triangle that covers the probe's pixel in `scene`'s camera (see the module
/// documentation).
fn triangle(probe: &Probe, scene: &Scene) -> Result<[Vertex; 3], String> {
    let v = scene::sub(scene.eye, scene.target);
    let d = scene::dot(v, v).sqrt();
    if d.is_nan() || d <= 1e-9 {
        return Err("a probe's view_dir must not be the zero vector".into());
    }
    let view = scene.view();
    let right = [view[0][0], view[1][0], view[2][0]];
    let up = [view[0][1], view[1][1], view[2][1]];
    if scene::dot(right, right) < 0.5 {
        return Err(
            "a GPU probe's view_dir must not be straight up or down (+y or -y): the camera's \
             look-at needs a horizontal component"
                .into(),
        );
    }
    // At distance d, NDC (x, y) is view-space (x * d * tan(fov/2) * aspect, y * d * tan(fov/2)).
    let h = d * (scene.fov_y_degrees.to_radians() / 2.0).tan();
    let f = |x: f64| x as f32;
    let corner = |nx: f64, ny: f64| {
        let p: [f64; 3] =
            std::array::from_fn(|i| probe.position[i] + nx * h * right[i] + ny * h * up[i]);
        Vertex {
            position: p.map(f),
            normal: probe.normal.map(f),
            tangent: probe.tangent.map(f),
            uv0: probe.uv0.map(f),
            uv1: probe.uv1.map(f),
            color: probe.color.map(f),
        }
    };
    Ok([corner(-1.0, -1.0), corner(3.0, -1.0), corner(-1.0, 3.0)])
}

impl Renderer {
    /// The target's value at the probe point, computed by the generated WGSL in a one-pixel
    /// render (see the module documentation). `options` are the code generation settings (use
    /// `shader_f16: false` unless [`Renderer::shader_f16`]). The preview state (material, scene,
    /// mesh, target) is left as it was.
    pub fn probe(
        &mut self,
        material: &Material,
        options: &Options,
        probe: &Probe,
        target: Target,
    ) -> Result<Vec<f64>, PreviewError> {
        self.probe_with(material, options, probe, target, &Textures::with_sky())
    }

    /// [`Renderer::probe`] with texture data (e.g. the files the defaults name,
    /// [`Textures::load_defaults`]); give the reference the same ([`Textures::for_reference`]).
    pub fn probe_with(
        &mut self,
        material: &Material,
        options: &Options,
        probe: &Probe,
        target: Target,
        textures: &Textures,
    ) -> Result<Vec<f64>, PreviewError> {
        if options.shader_f16 && !self.shader_f16 {
            return Err(PreviewError::Usage(format!(
                "shader_f16 is set but the adapter `{}` has no shader-f16",
                self.adapter_info.name
            )));
        }
        let scene = Scene {
            fov_y_degrees: FOV_Y_DEGREES,
            ..probe.scene()
        };
        let tri = triangle(probe, &scene).map_err(PreviewError::Usage)?;
        self.probe_with_triangle(material, options, probe, target, textures, (&scene, &tri))
    }

    /// [`Renderer::probe_with`] drawing the given triangle in the given scene (a test moves it
    /// off the pixel).
    fn probe_with_triangle(
        &mut self,
        material: &Material,
        options: &Options,
        probe: &Probe,
        target: Target,
        textures: &Textures,
        (scene, tri): (&Scene, &[Vertex; 3]),
    ) -> Result<Vec<f64>, PreviewError> {
        let values = probe.values(material).map_err(PreviewError::Usage)?;
        let (variants, n) = variants(material, target).map_err(PreviewError::Usage)?;
        let mut out = Vec::with_capacity(n.div_ceil(4) * 4);
        for v in &variants {
            let state = self.probe_pipeline(material, v, options, textures)?;
            if let Some(buf) = &state.uniform {
                self.queue
                    .write_buffer(buf, 0, &state.layout.pack(v, &values));
            }
            out.extend(self.draw_probe(&state, scene, tri)?);
        }
        out.truncate(n);
        Ok(out)
    }

    /// The pipeline of one probe variant `v` of `material`; a shader that does not compile or
    /// that wgpu rejects is a GPU error naming the material.
    fn probe_pipeline(
        &mut self,
        material: &Material,
        v: &Material,
        options: &Options,
        textures: &Textures,
    ) -> Result<MaterialState, PreviewError> {
        let shader = matgraph_codegen::generate(v, options).map_err(|d| {
            let text: Vec<String> = d.iter().map(|x| x.message.clone()).collect();
            PreviewError::Gpu(format!(
                "the probe shader for `{}` did not compile: {}",
                material.name(),
                text.join("; ")
            ))
        })?;
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let state = self.build_material(v, &shader, textures, Pass::Probe);
        let error = pollster::block_on(scope.pop());
        let state = state?;
        if let Some(e) = error {
            return Err(PreviewError::Gpu(format!(
                "wgpu rejected the probe shader for `{}`: {e}",
                material.name()
            )));
        }
        Ok(state)
    }

    /// The target's value at each of many probe points of one material: the probe shaders are
    /// built once and drawn once per point (uniforms, scene and triangle rewritten), which is
    /// what a sweep over hundreds of points needs. Textures take their declared defaults.
    pub fn probe_points(
        &mut self,
        material: &Material,
        options: &Options,
        probes: &[Probe],
        target: Target,
    ) -> Result<Vec<Vec<f64>>, PreviewError> {
        if options.shader_f16 && !self.shader_f16 {
            return Err(PreviewError::Usage(format!(
                "shader_f16 is set but the adapter `{}` has no shader-f16",
                self.adapter_info.name
            )));
        }
        let textures = Textures::with_sky();
        let (variants, n) = variants(material, target).map_err(PreviewError::Usage)?;
        let mut out = vec![Vec::with_capacity(n.div_ceil(4) * 4); probes.len()];
        for v in &variants {
            let state = self.probe_pipeline(material, v, options, &textures)?;
            for (probe, values_out) in probes.iter().zip(&mut out) {
                let values = probe.values(material).map_err(PreviewError::Usage)?;
                let scene = Scene {
                    fov_y_degrees: FOV_Y_DEGREES,
                    ..probe.scene()
                };
                let tri = triangle(probe, &scene).map_err(PreviewError::Usage)?;
                if let Some(buf) = &state.uniform {
                    self.queue
                        .write_buffer(buf, 0, &state.layout.pack(v, &values));
                }
                values_out.extend(self.draw_probe(&state, &scene, &tri)?);
            }
        }
        for v in &mut out {
            v.truncate(n);
        }
        Ok(out)
    }

    /// The surface colour (rgb) and alpha at the probe point on the GPU.
    pub fn probe_color(
        &mut self,
        material: &Material,
        options: &Options,
        probe: &Probe,
    ) -> Result<[f64; 4], PreviewError> {
        let v = self.probe(material, options, probe, Target::Color)?;
        Ok([v[0], v[1], v[2], v[3]])
    }

    /// `node`'s output `port` (None: its default output) at the probe point on the GPU.
    pub fn probe_node(
        &mut self,
        material: &Material,
        options: &Options,
        node: &str,
        port: Option<&str>,
        probe: &Probe,
    ) -> Result<Vec<f64>, PreviewError> {
        self.probe(material, options, probe, Target::Node { node, port })
    }

    /// Runs the material's `"tests"` section on the GPU (the counterpart of
    /// `matgraph_reference::unit::run`). A test whose probe cannot render fails with the reason.
    pub fn run_tests(&mut self, material: &Material, options: &Options) -> Vec<Outcome> {
        self.run_tests_with(material, options, &Textures::with_sky())
    }

    /// [`Renderer::run_tests`] with texture data (see [`Renderer::probe_with`]).
    pub fn run_tests_with(
        &mut self,
        material: &Material,
        options: &Options,
        textures: &Textures,
    ) -> Vec<Outcome> {
        material
            .tests()
            .iter()
            .map(|t| {
                let p = unit::probe(t);
                let target = match &t.node {
                    None => Target::Color,
                    Some(node) => Target::Node {
                        node,
                        port: t.port.as_deref(),
                    },
                };
                let actual = self
                    .probe_with(material, options, &p, target, textures)
                    .map_err(|e| e.to_string());
                unit::judge(t, actual)
            })
            .collect()
    }

    /// Draws `tri` with the material into the one-pixel float target and reads that pixel.
    fn draw_probe(
        &self,
        state: &MaterialState,
        scene: &Scene,
        tri: &[Vertex; 3],
    ) -> Result<[f64; 4], PreviewError> {
        use wgpu::util::DeviceExt;
        let device = &self.device;
        let scene_group = self.probe_scene_group(scene);
        let bytes: Vec<u8> = tri.iter().flat_map(|v| v.to_bytes()).collect();
        let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("probe triangle"),
            contents: &bytes,
            usage: wgpu::BufferUsages::VERTEX,
        });
        let pixel = ProbePixel::new(device);
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("probe"),
        });
        {
            // Cleared to NaN: a pixel the triangle missed cannot pass for a value.
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("probe"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &pixel.view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: f64::NAN,
                            g: f64::NAN,
                            b: f64::NAN,
                            a: f64::NAN,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&state.pipeline);
            pass.set_bind_group(0, &scene_group, &[]);
            pass.set_bind_group(1, &state.bind_group, &[]);
            pass.set_vertex_buffer(0, vertices.slice(..));
            pass.draw(0..3, 0..1);
        }
        pixel.copy_out(&mut encoder);
        self.queue.submit([encoder.finish()]);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(PreviewError::Gpu(format!("wgpu rejected the probe: {e}")));
        }
        pixel.read(device)
    }

    /// The scene and object uniforms of `scene` (aspect 1) in a group of their own, so that a
    /// probe leaves the renderer's scene as it is.
    fn probe_scene_group(&self, scene: &Scene) -> wgpu::BindGroup {
        use wgpu::util::DeviceExt;
        let device = &self.device;
        let uniform = |label, contents: &[u8]| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage: wgpu::BufferUsages::UNIFORM,
            })
        };
        let scene_buf = uniform("probe scene", &scene.scene_uniform(1.0));
        let object_buf = uniform("probe object", &scene.object_uniform());
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("probe scene"),
            layout: &self.scene_layout,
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
        })
    }
}

/// The probe's one-pixel `Rgba32Float` target and the buffer it is read back through.
struct ProbePixel {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    readback: wgpu::Buffer,
}

impl ProbePixel {
    fn new(device: &wgpu::Device) -> ProbePixel {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("probe pixel"),
            size: wgpu::Extent3d {
                width: 1,
                height: 1,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = texture.create_view(&Default::default());
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("probe read-back"),
            size: wgpu::COPY_BYTES_PER_ROW_ALIGNMENT as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        ProbePixel {
            texture,
            view,
            readback,
        }
    }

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
                    bytes_per_row: Some(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT),
                    rows_per_image: Some(1),
                },
            },
            wgpu::Extent3d {
                width: 1,
                height: 1,
                depth_or_array_layers: 1,
            },
        );
    }

    /// Waits for the copy; the pixel's four channels.
    fn read(&self, device: &wgpu::Device) -> Result<[f64; 4], PreviewError> {
        let slice = self.readback.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| PreviewError::Gpu(format!("waiting for the probe failed: {e}")))?;
        match rx.recv() {
            Ok(Ok(())) => {}
            Ok(Err(e)) => {
                return Err(PreviewError::Gpu(format!(
                    "cannot read the probe back: {e}"
                )));
            }
            Err(_) => {
                return Err(PreviewError::Gpu(
                    "the probe read-back never finished".into(),
                ));
            }
        }
        let px = {
            let data = slice
                .get_mapped_range()
                .map_err(|e| PreviewError::Gpu(format!("cannot map the probe: {e}")))?;
            std::array::from_fn(|i| {
                f32::from_le_bytes([
                    data[4 * i],
                    data[4 * i + 1],
                    data[4 * i + 2],
                    data[4 * i + 3],
                ]) as f64
            })
        };
        self.readback.unmap();
        Ok(px)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn material(text: &str) -> Material {
        let (m, d) = matgraph_codegen::build(text, &Options::default());
        m.unwrap_or_else(|| panic!("{}", d.render_with("test", text, false)))
            .0
    }

    /// The probe target is cleared to NaN so that a pixel no triangle covers reads as NaN, and a
    /// NaN must fail the test, not pass it (`f64::max` would have dropped it).
    #[test]
    fn a_probe_triangle_that_misses_its_pixel_fails_the_test() {
        let Some(mut r) = crate::gpu_test::renderer() else {
            return;
        };
        let m = material(
            r#"{ "matgraph": 1, "nodes": { "out": { "op": "surface_output", "lighting": "unlit",
                 "in": { "albedo": [0.5, 0.5, 0.5] } } },
                 "tests": [ { "expect": [0.5, 0.5, 0.5, 1] } ] }"#,
        );
        let options = Options::default();
        let t = &m.tests()[0];
        let p = unit::probe(t);
        let scene = Scene {
            fov_y_degrees: FOV_Y_DEGREES,
            ..p.scene()
        };
        let tri = triangle(&p, &scene).unwrap();
        let textures = Textures::with_sky();
        let hit = r
            .probe_with_triangle(&m, &options, &p, Target::Color, &textures, (&scene, &tri))
            .unwrap();
        assert!(unit::judge(t, Ok(hit)).passed());
        // The same triangle, pushed far to one side: it covers no pixel centre.
        let off = (tri[1].position[0] - tri[0].position[0]) * 10.0;
        let missed = tri.map(|mut v| {
            v.position[0] += off;
            v.position[1] += off;
            v
        });
        let got = r
            .probe_with_triangle(
                &m,
                &options,
                &p,
                Target::Color,
                &textures,
                (&scene, &missed),
            )
            .unwrap();
        assert!(got.iter().all(|x| x.is_nan()), "{got:?}");
        let outcome = unit::judge(t, Ok(got));
        assert!(
            outcome
                .failure
                .as_deref()
                .is_some_and(|f| f.contains("not a number")),
            "{outcome:?}"
        );
    }
}
