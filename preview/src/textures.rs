//! Texture data: PNG files in and out, the [`Textures`] a material is given by name, and their
//! upload to the GPU with the samplers the preview uses (2D `Repeat`, cubes `ClampToEdge`,
//! linear filtering over the CPU-built mip chain).

use crate::{PreviewError, RgbaImage, SKY_SIZE};
use matgraph_codegen::layout::Layout;
use matgraph_graph::diag::codes;
use matgraph_graph::{Diagnostic, Diagnostics, Material, PropertyDecl, PropertyType};
use matgraph_reference::texture::{CubeData, TextureData};
use std::collections::BTreeMap;
use std::path::Path;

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
    /// [`crate::Renderer::set_material`] uploads for a built-in default with [`Textures::sky_cubes`]).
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

/// A texture property's view and sampler, with their bindings in the material group.
pub(crate) struct BoundTexture {
    pub(crate) texture_binding: u32,
    pub(crate) view: wgpu::TextureView,
    pub(crate) sampler_binding: u32,
    pub(crate) sampler: wgpu::Sampler,
}

/// Uploads the texture of every texture binding in `layout`: the property's data in `textures`,
/// else its declared default (the generated sky, made once into `sky`, for cubes when
/// `textures.sky_cubes` is set or the default is `sky`).
pub(crate) fn upload_material_textures(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    sky: &mut Option<CubeData>,
    material: &Material,
    layout: &Layout,
    textures: &Textures,
) -> Result<Vec<BoundTexture>, PreviewError> {
    let mut bound = Vec::with_capacity(layout.textures.len());
    for t in &layout.textures {
        let p = &material.properties()[t.property];
        let view = if t.cube {
            let cube = cube_for(p, textures, sky)?;
            check_cube(&cube)
                .map_err(|e| PreviewError::Texture(format!("cubemap for `{}`: {e}", p.name)))?;
            upload_cube(device, queue, &p.name, &cube)
        } else {
            let tex = image_for(p, textures)?;
            check_texture(&tex)
                .map_err(|e| PreviewError::Texture(format!("texture for `{}`: {e}", p.name)))?;
            upload_2d(device, queue, &p.name, &tex)
        };
        bound.push(BoundTexture {
            texture_binding: t.texture_binding,
            view,
            sampler_binding: t.sampler_binding,
            sampler: sampler(device, &p.name, t.cube),
        });
    }
    Ok(bound)
}

/// The six faces a cube property samples.
fn cube_for(
    p: &PropertyDecl,
    textures: &Textures,
    sky: &mut Option<CubeData>,
) -> Result<CubeData, PreviewError> {
    Ok(match textures.cubes.get(&p.name) {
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
    })
}

/// The image a 2D texture property samples.
fn image_for(p: &PropertyDecl, textures: &Textures) -> Result<TextureData, PreviewError> {
    Ok(match textures.images.get(&p.name) {
        Some(t) => t.clone(),
        None if textures.cubes.contains_key(&p.name) => {
            return Err(PreviewError::Texture(format!(
                "property `{}` is a texture2d, not a texturecube",
                p.name
            )));
        }
        None => {
            let mut t = TextureData::default_named(p.texture_default.as_deref().unwrap_or("white"));
            t.srgb = p.srgb;
            t
        }
    })
}

/// 2D textures repeat, cubes clamp; filtering is linear, mips blended linearly.
fn sampler(device: &wgpu::Device, name: &str, cube: bool) -> wgpu::Sampler {
    let address = if cube {
        wgpu::AddressMode::ClampToEdge
    } else {
        wgpu::AddressMode::Repeat
    };
    device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some(name),
        address_mode_u: address,
        address_mode_v: address,
        address_mode_w: address,
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        mipmap_filter: wgpu::MipmapFilterMode::Linear,
        ..Default::default()
    })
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
