//! The colour and depth target a frame is drawn into, its read-back into an image, and the
//! preview meshes' vertex and index buffers.

use crate::{COLOR_FORMAT, DEPTH_FORMAT, DISPLAY_FORMAT, PreviewError, RgbaImage};
use matgraph_reference::scene::{Mesh, MeshKind};

/// The colour, depth and readback resources for one image size.
pub(crate) struct Target {
    pub(crate) width: u32,
    pub(crate) height: u32,
    pub(crate) color: wgpu::Texture,
    pub(crate) depth: wgpu::TextureView,
    pub(crate) color_view: wgpu::TextureView,
    /// The colour target's bytes as plain `Rgba8Unorm`: what egui samples (it expects
    /// gamma-encoded texels, and the target holds sRGB).
    pub(crate) display_view: wgpu::TextureView,
    pub(crate) readback: wgpu::Buffer,
    pub(crate) padded_row: u32,
}

/// One preview mesh on the GPU.
pub(crate) struct MeshBuffers {
    pub(crate) kind: MeshKind,
    pub(crate) vertices: wgpu::Buffer,
    pub(crate) indices: wgpu::Buffer,
    pub(crate) count: u32,
}

/// The last frame, copied to the read-back buffer, as an image (rows of padding dropped).
pub(crate) fn read_back(device: &wgpu::Device, target: &Target) -> Result<RgbaImage, PreviewError> {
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

/// A colour target (with its display view), depth buffer and read-back buffer of one size.
pub(crate) fn create_target(device: &wgpu::Device, width: u32, height: u32) -> Target {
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

pub(crate) fn upload_mesh(device: &wgpu::Device, kind: MeshKind) -> MeshBuffers {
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
