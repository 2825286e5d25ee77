//! Frame timing for benchmarks (`matgraph bench`): each frame drawn alone and timed by the
//! GPU's own timestamps where the adapter has them, else by the wall clock.

use crate::target::create_target;
use crate::{PreviewError, Renderer};

impl Renderer {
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
