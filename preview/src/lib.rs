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
//! Textures: a material's texture properties take their declared defaults (`white`, `black`,
//! `gray`, `bump` for 2D; `black`, `white` for cubes, as uniform cubes, `sky` as the generated
//! sky) unless [`Textures`] holds data for the property's name. A default that names image files
//! is loaded into [`Textures`] by [`Textures::load_defaults`]; without that it renders as white. With [`Textures::sky_cubes`] set, cube properties without
//! user data get the generated sky `CubeData::sky(64)` instead of their default (a black cube shows
//! nothing in a preview; `matgraph render` sets it). 2D textures use `Repeat` addressing, cubes
//! `ClampToEdge`; filtering is linear with linear mip blending over the CPU-built mip chain.

use matgraph_codegen::Shader;
use matgraph_codegen::layout::Layout;
use matgraph_graph::diag::codes;
use matgraph_graph::{Blend, Diagnostic, Diagnostics, Material, PropertyType};
use matgraph_reference::scene::{Mesh, MeshKind, Scene, Vertex};
use matgraph_reference::texture::{CubeData, TextureData};
use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;

pub mod gpu_test;
pub mod live;
pub mod probe;

pub use image::RgbaImage;
pub use matgraph_reference::scene;
pub use matgraph_reference::texture;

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

/// User texture data for a material's texture properties, by property name.
#[derive(Clone, Debug, Default)]
pub struct Textures {
    /// Data for `texture2d` properties.
    pub images: BTreeMap<String, TextureData>,
    /// Data for `texturecube` properties.
    pub cubes: BTreeMap<String, CubeData>,
    /// Cube properties without user data use the generated sky (`CubeData::sky(SKY_SIZE)`)
    /// instead of their declared default.
    pub sky_cubes: bool,
}

impl Textures {
    /// No user data, cubes default to the sky (what `matgraph render` uses).
    pub fn with_sky() -> Textures {
        Textures {
            sky_cubes: true,
            ..Textures::default()
        }
    }

    /// Loads the image files that `material`'s texture defaults name (spec section 4), relative
    /// to `base` (the material file's directory), for each texture property that has no data
    /// here yet: data given before (`--texture`, `--cube`) overrides the default. 2D files are
    /// read as [`load_png`] reads them, cube faces as [`load_cube`], decoded by the property's
    /// `srgb` flag.
    ///
    /// Each property whose file cannot be read or decoded gives one error (E0301) located at its
    /// default (`/properties/NAME/default`) and naming the property and the path; the diagnostics
    /// have pointers, not spans (`Diagnostics::locate` with `material.spans`).
    pub fn load_defaults(&mut self, material: &Material, base: &Path) -> Diagnostics {
        use matgraph_graph::files;
        let mut diags = Diagnostics::default();
        for p in material.properties() {
            if p.texture_files.is_empty()
                || self.images.contains_key(&p.name)
                || self.cubes.contains_key(&p.name)
            {
                continue;
            }
            let paths: Vec<std::path::PathBuf> = p
                .texture_files
                .iter()
                .map(|f| files::resolve(base, f))
                .collect();
            let loaded = match p.ty {
                PropertyType::TextureCube => load_cube(&paths, p.srgb).map(|c| {
                    self.cubes.insert(p.name.clone(), c);
                }),
                _ => load_png(&paths[0], p.srgb).map(|t| {
                    self.images.insert(p.name.clone(), t);
                }),
            };
            if let Err(e) = loaded {
                diags.push(
                    Diagnostic::error(
                        codes::TEXTURE_LOAD,
                        format!("the default texture of `{}` cannot be loaded: {e}", p.name),
                    )
                    .at(format!("{}/default", p.pointer()))
                    .note("paths are relative to the material file; --texture or --cube overrides a default"),
                );
            }
        }
        diags
    }

    /// The same texel data for the CPU reference, per property of `material` (`None` where this
    /// holds nothing: the reference then takes `Texture::default_for`, which matches what
    /// [`Renderer::set_material`] uploads for a built-in default with [`Textures::sky_cubes`]).
    pub fn for_reference(&self, material: &Material) -> Vec<Option<matgraph_reference::Texture>> {
        use matgraph_reference::Texture;
        material
            .properties()
            .iter()
            .map(|p| {
                self.images
                    .get(&p.name)
                    .map(|t| Texture::Flat(t.clone()))
                    .or_else(|| self.cubes.get(&p.name).map(|c| Texture::Cube(c.clone())))
            })
            .collect()
    }

    /// Checks that every name given is a texture property of `material` of the right kind.
    pub fn check(&self, material: &Material) -> Result<(), PreviewError> {
        let find = |name: &str| material.properties().iter().find(|p| p.name == name);
        for name in self.images.keys() {
            match find(name).map(|p| &p.ty) {
                Some(PropertyType::Texture2d) => {}
                Some(PropertyType::TextureCube) => {
                    return Err(PreviewError::Texture(format!(
                        "property `{name}` is a texturecube: give it six faces (--cube {name}=px.png,nx.png,py.png,ny.png,pz.png,nz.png)"
                    )));
                }
                Some(_) => {
                    return Err(PreviewError::Texture(format!(
                        "property `{name}` is not a texture"
                    )));
                }
                None => return Err(unknown_property(material, name)),
            }
        }
        for name in self.cubes.keys() {
            match find(name).map(|p| &p.ty) {
                Some(PropertyType::TextureCube) => {}
                Some(PropertyType::Texture2d) => {
                    return Err(PreviewError::Texture(format!(
                        "property `{name}` is a texture2d, not a texturecube (use --texture {name}=FILE.png)"
                    )));
                }
                Some(_) => {
                    return Err(PreviewError::Texture(format!(
                        "property `{name}` is not a texture"
                    )));
                }
                None => return Err(unknown_property(material, name)),
            }
        }
        Ok(())
    }
}

fn unknown_property(material: &Material, name: &str) -> PreviewError {
    let textures: Vec<&str> = material
        .properties()
        .iter()
        .filter(|p| matches!(p.ty, PropertyType::Texture2d | PropertyType::TextureCube))
        .map(|p| p.name.as_str())
        .collect();
    let known = if textures.is_empty() {
        "it has no texture properties".to_owned()
    } else {
        format!("its texture properties: {}", textures.join(", "))
    };
    PreviewError::Texture(format!("the material has no property `{name}` ({known})"))
}

/// Reads a PNG file as a 2D texture (8-bit RGBA, mip chain built on the CPU). `srgb`: the
/// texels are sRGB-encoded colour (the property's `srgb` flag; false for normal maps and data).
///
/// Rows are stored bottom-up: texel row 0 is the image's bottom row, so that UV (0, 0) is the
/// bottom-left corner of the picture, as in Unity and OpenGL (the preview meshes' v points up),
/// and a normal map's green channel (+Y) points up the picture.
pub fn load_png(path: &Path, srgb: bool) -> Result<TextureData, PreviewError> {
    read_png(path, srgb, true)
}

fn read_png(path: &Path, srgb: bool, flip: bool) -> Result<TextureData, PreviewError> {
    let bytes = std::fs::read(path)
        .map_err(|e| PreviewError::Texture(format!("cannot read `{}`: {e}", path.display())))?;
    decode(&bytes, srgb, flip).map_err(|e| {
        PreviewError::Texture(format!("`{}` is not a readable PNG: {e}", path.display()))
    })
}

/// Decodes PNG bytes as a 2D texture (see [`load_png`]; rows bottom-up).
pub fn decode_png(bytes: &[u8], srgb: bool) -> Result<TextureData, String> {
    decode(bytes, srgb, true)
}

fn decode(bytes: &[u8], srgb: bool, flip: bool) -> Result<TextureData, String> {
    let img = image::load_from_memory_with_format(bytes, image::ImageFormat::Png)
        .map_err(|e| e.to_string())?
        .into_rgba8();
    let img = if flip {
        image::imageops::flip_vertical(&img)
    } else {
        img
    };
    let (w, h) = img.dimensions();
    if w == 0 || h == 0 {
        return Err("the image is empty".into());
    }
    let texels = img.pixels().map(|p| p.0).collect();
    Ok(TextureData::new(w, h, texels, srgb))
}

/// Reads a cubemap from six PNG files in WebGPU layer order: +X, -X, +Y, -Y, +Z, -Z. The faces
/// must be square and all the same size. Face images are stored top row first (the usual cubemap
/// face layout of Vulkan, Direct3D and OpenGL: no flip, unlike [`load_png`]).
pub fn load_cube<P: AsRef<Path>>(paths: &[P], srgb: bool) -> Result<CubeData, PreviewError> {
    if paths.len() != 6 {
        return Err(PreviewError::Texture(format!(
            "a cubemap needs six faces (+X, -X, +Y, -Y, +Z, -Z), got {}",
            paths.len()
        )));
    }
    let mut faces = Vec::with_capacity(6);
    for p in paths {
        faces.push(read_png(p.as_ref(), srgb, false)?);
    }
    let faces: [TextureData; 6] = faces
        .try_into()
        .map_err(|_| PreviewError::Texture("a cubemap needs six faces".into()))?;
    let cube = CubeData { faces };
    check_cube(&cube).map_err(|e| {
        let names: Vec<String> = paths
            .iter()
            .map(|p| p.as_ref().display().to_string())
            .collect();
        PreviewError::Texture(format!("cubemap {}: {e}", names.join(",")))
    })?;
    Ok(cube)
}

fn check_cube(cube: &CubeData) -> Result<(), String> {
    let (w, h) = (cube.faces[0].width, cube.faces[0].height);
    for (i, f) in cube.faces.iter().enumerate() {
        if f.width != f.height {
            return Err(format!(
                "face {} ({}) is {}x{}: cube faces must be square",
                i, FACE_NAMES[i], f.width, f.height
            ));
        }
        if (f.width, f.height) != (w, h) {
            return Err(format!(
                "face {} ({}) is {}x{} but face 0 (+X) is {w}x{h}: all faces must be the same size",
                i, FACE_NAMES[i], f.width, f.height
            ));
        }
        if f.levels.len() != cube.faces[0].levels.len() {
            return Err(format!(
                "face {} ({}) has a different mip count",
                i, FACE_NAMES[i]
            ));
        }
    }
    Ok(())
}

const FACE_NAMES: [&str; 6] = ["+X", "-X", "+Y", "-Y", "+Z", "-Z"];

/// Encodes an image as PNG bytes.
pub fn encode_png(img: &RgbaImage) -> Result<Vec<u8>, PreviewError> {
    let mut out = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut out), image::ImageFormat::Png)
        .map_err(|e| PreviewError::Usage(format!("cannot encode PNG: {e}")))?;
    Ok(out)
}

/// Which pipeline `build_material` makes: the preview's (sRGB colour, depth, back faces culled)
/// or a probe's (float colour, no depth, no culling, no blending).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum Pass {
    Preview,
    Probe,
}

/// The per-material GPU state that `set_material` rebuilds.
struct MaterialState {
    material: Material,
    layout: Layout,
    pipeline: wgpu::RenderPipeline,
    uniform: Option<wgpu::Buffer>,
    bind_group: wgpu::BindGroup,
    values: Vec<Option<Vec<f64>>>,
}

/// The colour, depth and readback resources for one image size.
struct Target {
    width: u32,
    height: u32,
    color: wgpu::Texture,
    depth: wgpu::TextureView,
    color_view: wgpu::TextureView,
    /// The colour target's bytes as plain `Rgba8Unorm`: what egui samples (it expects
    /// gamma-encoded texels, and the target holds sRGB).
    display_view: wgpu::TextureView,
    readback: wgpu::Buffer,
    padded_row: u32,
}

struct MeshBuffers {
    kind: MeshKind,
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    count: u32,
}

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
        build_material(gpu, &mut self.sky, material, shader, textures, pass)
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

    /// Draws `frames` frames of `width` x `height` (no read-back) and returns each one's time in
    /// milliseconds, for benchmarks (`matgraph bench`). Each frame is submitted alone and waited
    /// for, so that frames do not overlap. The time is the GPU's own (timestamps at the start and
    /// end of the pass) where the adapter has timestamp queries, else the wall time from submit
    /// to completion, which on a software adapter is the same work. Returns which clock it used.
    pub fn frame_times(
        &mut self,
        width: u32,
        height: u32,
        frames: usize,
    ) -> Result<(Vec<f64>, FrameClock), PreviewError> {
        let max = self.device.limits().max_texture_dimension_2d;
        if width == 0 || height == 0 || width > max || height > max {
            return Err(PreviewError::Usage(format!(
                "image size {width}x{height} is outside 1..={max}"
            )));
        }
        if self.material.is_none() {
            return Err(PreviewError::Usage(
                "frame_times before set_material".into(),
            ));
        }
        if self
            .target
            .as_ref()
            .is_none_or(|t| (t.width, t.height) != (width, height))
        {
            self.target = Some(create_target(&self.device, width, height));
        }
        self.queue.write_buffer(
            &self.scene_buffer,
            0,
            &self.scene.scene_uniform(width as f64 / height as f64),
        );
        let timestamps = self
            .device
            .features()
            .contains(wgpu::Features::TIMESTAMP_QUERY)
            .then(|| Timestamps::new(&self.device));
        let clock = if timestamps.is_some() {
            FrameClock::GpuTimestamps
        } else {
            FrameClock::WallTime
        };
        let period_ns = self.queue.get_timestamp_period() as f64;
        let (Some(target), Some(m)) = (&self.target, &self.material) else {
            unreachable!("checked above");
        };
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mut times = Vec::with_capacity(frames);
        for _ in 0..frames {
            let mut encoder = self
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("timed frame"),
                });
            self.encode_draw(&mut encoder, target, m, timestamps.as_ref().map(|t| &t.set));
            if let Some(t) = &timestamps {
                encoder.resolve_query_set(&t.set, 0..2, &t.resolve, 0);
                encoder.copy_buffer_to_buffer(&t.resolve, 0, &t.read, 0, 16);
            }
            let start = std::time::Instant::now();
            self.queue.submit([encoder.finish()]);
            self.device
                .poll(wgpu::PollType::wait_indefinitely())
                .map_err(|e| PreviewError::Gpu(format!("waiting for the frame failed: {e}")))?;
            let wall_ms = start.elapsed().as_secs_f64() * 1e3;
            times.push(match &timestamps {
                Some(t) => t.read_ms(&self.device, period_ns)?,
                None => wall_ms,
            });
        }
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(PreviewError::Gpu(format!("wgpu rejected the frame: {e}")));
        }
        Ok((times, clock))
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

/// Which clock [`Renderer::frame_times`] read.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum FrameClock {
    /// Timestamp queries at the start and end of the render pass.
    GpuTimestamps,
    /// Wall time from submit to the device being idle again.
    WallTime,
}

impl FrameClock {
    pub fn name(self) -> &'static str {
        match self {
            FrameClock::GpuTimestamps => "gpu-timestamps",
            FrameClock::WallTime => "wall-submit-to-idle",
        }
    }
}

/// Two timestamps per frame and the buffers to read them back through.
struct Timestamps {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    read: wgpu::Buffer,
}

impl Timestamps {
    fn new(device: &wgpu::Device) -> Timestamps {
        let set = device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("frame timestamps"),
            ty: wgpu::QueryType::Timestamp,
            count: 2,
        });
        let buffer = |label, usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: 16,
                usage,
                mapped_at_creation: false,
            })
        };
        Timestamps {
            set,
            resolve: buffer(
                "timestamp resolve",
                wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            ),
            read: buffer(
                "timestamp read",
                wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            ),
        }
    }

    /// The last frame's pass time in milliseconds (the frame has completed).
    fn read_ms(&self, device: &wgpu::Device, period_ns: f64) -> Result<f64, PreviewError> {
        let slice = self.read.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| PreviewError::Gpu(format!("waiting for the timestamps failed: {e}")))?;
        if !matches!(rx.recv(), Ok(Ok(()))) {
            return Err(PreviewError::Gpu("cannot read the timestamps back".into()));
        }
        let ticks = {
            let data = slice
                .get_mapped_range()
                .map_err(|e| PreviewError::Gpu(format!("cannot map the timestamps: {e}")))?;
            let word = |k: usize| {
                let mut b = [0u8; 8];
                b.copy_from_slice(&data[8 * k..8 * k + 8]);
                u64::from_le_bytes(b)
            };
            word(1).saturating_sub(word(0))
        };
        self.read.unmap();
        Ok(ticks as f64 * period_ns / 1e6)
    }
}

/// The device, queue and scene bind group layout a material's pipeline is built against: a
/// [`Renderer`]'s own, or clones of them on a compile thread (`live::MaterialBuilder`).
#[derive(Copy, Clone)]
struct Gpu<'a> {
    device: &'a wgpu::Device,
    queue: &'a wgpu::Queue,
    scene_layout: &'a wgpu::BindGroupLayout,
}

fn build_material(
    gpu: Gpu<'_>,
    sky: &mut Option<CubeData>,
    material: &Material,
    shader: &Shader,
    textures: &Textures,
    pass: Pass,
) -> Result<MaterialState, PreviewError> {
    let (device, queue) = (gpu.device, gpu.queue);
    let layout = &shader.layout;
    let interface = &shader.interface;
    // The validated module itself (what the text and every other target are written from):
    // wgpu takes naga IR, so the text is never parsed again.
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(material.name()),
        source: wgpu::ShaderSource::Naga(std::borrow::Cow::Owned(shader.module.clone())),
    });

    // Group 1: the material uniform (when the struct has members), then texture/sampler pairs.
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
    let material_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("material"),
        entries: &entries,
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("material"),
        bind_group_layouts: &[Some(gpu.scene_layout), Some(&material_layout)],
        immediate_size: 0,
    });

    let attributes: Vec<wgpu::VertexAttribute> = matgraph_graph::ir::VERTEX_ATTRIBUTES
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
        .collect();
    let blend = match interface.blend {
        Blend::Opaque => None,
        Blend::Alpha => Some(wgpu::BlendState::ALPHA_BLENDING),
        Blend::Additive => Some(wgpu::BlendState {
            color: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::One,
                dst_factor: wgpu::BlendFactor::One,
                operation: wgpu::BlendOperation::Add,
            },
            alpha: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::One,
                dst_factor: wgpu::BlendFactor::One,
                operation: wgpu::BlendOperation::Add,
            },
        }),
    };
    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(material.name()),
        layout: Some(&pipeline_layout),
        vertex: wgpu::VertexState {
            module: &module,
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
                depth_write_enabled: Some(interface.blend == Blend::Opaque),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            Pass::Probe => None,
        },
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: match pass {
                    Pass::Preview => COLOR_FORMAT,
                    Pass::Probe => probe::FORMAT,
                },
                blend: match pass {
                    Pass::Preview => blend,
                    Pass::Probe => None,
                },
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    });

    // Resources.
    let values = vec![None; material.properties().len()];
    let uniform = if layout.members.is_empty() {
        None
    } else {
        let bytes = layout.pack(material, &values);
        let buf = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("material uniforms"),
            size: bytes.len() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        queue.write_buffer(&buf, 0, &bytes);
        Some(buf)
    };
    let mut views = Vec::new();
    for t in &layout.textures {
        let p = &material.properties()[t.property];
        let view = if t.cube {
            let cube = match textures.cubes.get(&p.name) {
                Some(c) => c.clone(),
                None if textures.images.contains_key(&p.name) => {
                    return Err(PreviewError::Texture(format!(
                        "property `{}` is a texturecube: it needs six faces, not one image",
                        p.name
                    )));
                }
                None if textures.sky_cubes || p.texture_default.as_deref() == Some("sky") => {
                    sky.get_or_insert_with(|| CubeData::sky(SKY_SIZE)).clone()
                }
                None => {
                    let mut c = CubeData::uniform(p.texture_default.as_deref().unwrap_or("black"));
                    for f in &mut c.faces {
                        f.srgb = p.srgb;
                    }
                    c
                }
            };
            check_cube(&cube)
                .map_err(|e| PreviewError::Texture(format!("cubemap for `{}`: {e}", p.name)))?;
            upload_cube(device, queue, &p.name, &cube)
        } else {
            let tex = match textures.images.get(&p.name) {
                Some(t) => t.clone(),
                None if textures.cubes.contains_key(&p.name) => {
                    return Err(PreviewError::Texture(format!(
                        "property `{}` is a texture2d, not a texturecube",
                        p.name
                    )));
                }
                None => {
                    let mut t =
                        TextureData::default_named(p.texture_default.as_deref().unwrap_or("white"));
                    t.srgb = p.srgb;
                    t
                }
            };
            check_texture(&tex)
                .map_err(|e| PreviewError::Texture(format!("texture for `{}`: {e}", p.name)))?;
            upload_2d(device, queue, &p.name, &tex)
        };
        let address = if t.cube {
            wgpu::AddressMode::ClampToEdge
        } else {
            wgpu::AddressMode::Repeat
        };
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some(&p.name),
            address_mode_u: address,
            address_mode_v: address,
            address_mode_w: address,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        views.push((t.texture_binding, view, t.sampler_binding, sampler));
    }
    let mut group_entries = Vec::new();
    if let Some(u) = &uniform {
        group_entries.push(wgpu::BindGroupEntry {
            binding: 0,
            resource: u.as_entire_binding(),
        });
    }
    for (tb, view, sb, sampler) in &views {
        group_entries.push(wgpu::BindGroupEntry {
            binding: *tb,
            resource: wgpu::BindingResource::TextureView(view),
        });
        group_entries.push(wgpu::BindGroupEntry {
            binding: *sb,
            resource: wgpu::BindingResource::Sampler(sampler),
        });
    }
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("material"),
        layout: &material_layout,
        entries: &group_entries,
    });
    Ok(MaterialState {
        material: material.clone(),
        layout: layout.clone(),
        pipeline,
        uniform,
        bind_group,
        values,
    })
}

fn read_back(device: &wgpu::Device, target: &Target) -> Result<RgbaImage, PreviewError> {
    let slice = target.readback.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| PreviewError::Gpu(format!("waiting for the frame failed: {e}")))?;
    match rx.recv() {
        Ok(Ok(())) => {}
        Ok(Err(e)) => {
            return Err(PreviewError::Gpu(format!(
                "cannot read the frame back: {e}"
            )));
        }
        Err(_) => {
            return Err(PreviewError::Gpu(
                "the frame read-back never finished".into(),
            ));
        }
    }
    let (w, h) = (target.width, target.height);
    let mut pixels = Vec::with_capacity((w * h * 4) as usize);
    {
        let data = slice
            .get_mapped_range()
            .map_err(|e| PreviewError::Gpu(format!("cannot map the frame: {e}")))?;
        for row in data.chunks(target.padded_row as usize).take(h as usize) {
            pixels.extend_from_slice(&row[..(w * 4) as usize]);
        }
    }
    target.readback.unmap();
    RgbaImage::from_raw(w, h, pixels)
        .ok_or_else(|| PreviewError::Gpu("the frame has the wrong size".into()))
}

fn create_target(device: &wgpu::Device, width: u32, height: u32) -> Target {
    let size = wgpu::Extent3d {
        width,
        height,
        depth_or_array_layers: 1,
    };
    let color = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("preview colour"),
        size,
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: COLOR_FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::COPY_SRC
            | wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[DISPLAY_FORMAT],
    });
    let depth = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("preview depth"),
        size,
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: DEPTH_FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
        view_formats: &[],
    });
    let padded_row = (width * 4).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
        * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let readback = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("preview read-back"),
        size: padded_row as u64 * height as u64,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    Target {
        width,
        height,
        color_view: color.create_view(&Default::default()),
        display_view: color.create_view(&wgpu::TextureViewDescriptor {
            format: Some(DISPLAY_FORMAT),
            ..Default::default()
        }),
        color,
        depth: depth.create_view(&Default::default()),
        readback,
        padded_row,
    }
}

fn upload_mesh(device: &wgpu::Device, kind: MeshKind) -> MeshBuffers {
    use wgpu::util::DeviceExt;
    let mesh: Mesh = kind.mesh();
    let bytes: Vec<u8> = mesh.vertices.iter().flat_map(|v| v.to_bytes()).collect();
    let index_bytes: Vec<u8> = mesh.indices.iter().flat_map(|i| i.to_le_bytes()).collect();
    MeshBuffers {
        kind,
        vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("mesh vertices"),
            contents: &bytes,
            usage: wgpu::BufferUsages::VERTEX,
        }),
        indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("mesh indices"),
            contents: &index_bytes,
            usage: wgpu::BufferUsages::INDEX,
        }),
        count: mesh.indices.len() as u32,
    }
}

fn check_texture(t: &TextureData) -> Result<(), String> {
    if t.width == 0 || t.height == 0 || t.levels.is_empty() {
        return Err("the texture is empty".into());
    }
    for (i, level) in t.levels.iter().enumerate() {
        let (w, h) = t.level_size(i);
        if level.len() != (w * h) as usize {
            return Err(format!(
                "mip level {i} holds {} texels, expected {w}x{h}",
                level.len()
            ));
        }
    }
    Ok(())
}

fn texture_format(srgb: bool) -> wgpu::TextureFormat {
    if srgb {
        wgpu::TextureFormat::Rgba8UnormSrgb
    } else {
        wgpu::TextureFormat::Rgba8Unorm
    }
}

fn write_levels(queue: &wgpu::Queue, texture: &wgpu::Texture, data: &TextureData, layer: u32) {
    for (level, texels) in data.levels.iter().enumerate() {
        let (w, h) = data.level_size(level);
        let bytes: Vec<u8> = texels.iter().flatten().copied().collect();
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: level as u32,
                origin: wgpu::Origin3d {
                    x: 0,
                    y: 0,
                    z: layer,
                },
                aspect: wgpu::TextureAspect::All,
            },
            &bytes,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(w * 4),
                rows_per_image: Some(h),
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
    }
}

fn upload_2d(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    name: &str,
    data: &TextureData,
) -> wgpu::TextureView {
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(name),
        size: wgpu::Extent3d {
            width: data.width,
            height: data.height,
            depth_or_array_layers: 1,
        },
        mip_level_count: data.levels.len() as u32,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: texture_format(data.srgb),
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    write_levels(queue, &texture, data, 0);
    texture.create_view(&Default::default())
}

fn upload_cube(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    name: &str,
    cube: &CubeData,
) -> wgpu::TextureView {
    let f0 = &cube.faces[0];
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(name),
        size: wgpu::Extent3d {
            width: f0.width,
            height: f0.height,
            depth_or_array_layers: 6,
        },
        mip_level_count: f0.levels.len() as u32,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: texture_format(f0.srgb),
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    for (layer, face) in cube.faces.iter().enumerate() {
        write_levels(queue, &texture, face, layer as u32);
    }
    texture.create_view(&wgpu::TextureViewDescriptor {
        dimension: Some(wgpu::TextureViewDimension::Cube),
        ..Default::default()
    })
}
