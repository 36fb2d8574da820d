//! Rendering into an offscreen texture and reading it back as an image or a
//! PNG file.

use std::path::Path;

use image::RgbaImage;

use super::camera::OrbitCamera;
use super::gpu::{AdapterSummary, GpuContext};
use super::renderer::Renderer;
use super::{RenderError, RenderStyle};
use crate::scene::Scene;

/// Colour format of offscreen frames (8-bit sRGB, as PNG stores it).
pub const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// Multisampling asked for; the adapter may allow less.
pub const REQUESTED_SAMPLES: u32 = 4;

/// A device plus a renderer for offscreen frames; keep one around to render
/// many frames without setting up the device each time.
pub struct OffscreenRenderer {
    /// Adapter, device and queue.
    pub gpu: GpuContext,
    /// The renderer, for [`OFFSCREEN_FORMAT`].
    pub renderer: Renderer,
    /// Target of [`OffscreenRenderer::render_frame`], kept between frames.
    frame: Option<((u32, u32), wgpu::TextureView)>,
}

impl OffscreenRenderer {
    /// Opens a headless device (see [`GpuContext::headless`]) and builds
    /// the pipelines.
    pub fn new() -> Result<Self, RenderError> {
        Self::with_context(GpuContext::headless()?)
    }

    /// Builds the pipelines on an existing device.
    pub fn with_context(gpu: GpuContext) -> Result<Self, RenderError> {
        let samples = gpu.sample_count(OFFSCREEN_FORMAT, REQUESTED_SAMPLES);
        log::info!("offscreen rendering with {samples}x multisampling");
        let scope = gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let renderer = Renderer::new(&gpu.device, OFFSCREEN_FORMAT, samples);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(RenderError::Gpu(e.to_string()));
        }
        Ok(Self {
            gpu,
            renderer,
            frame: None,
        })
    }

    /// What adapter renders.
    pub fn adapter(&self) -> &AdapterSummary {
        &self.gpu.summary
    }

    /// Renders one frame of `width` x `height` pixels and reads it back.
    pub fn render_image(
        &mut self,
        scene: &Scene,
        camera: &OrbitCamera,
        width: u32,
        height: u32,
        style: &RenderStyle,
    ) -> Result<RgbaImage, RenderError> {
        let max = self.gpu.device.limits().max_texture_dimension_2d;
        if width == 0 || height == 0 || width > max || height > max {
            return Err(RenderError::Size { width, height, max });
        }
        let device = &self.gpu.device;
        let queue = &self.gpu.queue;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let extent = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("offscreen frame"),
            size: extent,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: OFFSCREEN_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("offscreen"),
        });
        self.renderer.draw(
            device,
            queue,
            &mut encoder,
            &view,
            (width, height),
            scene,
            camera,
            style,
        )?;
        queue.submit([encoder.finish()]);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(RenderError::Gpu(e.to_string()));
        }
        read_texture(device, queue, &texture)
    }

    /// Renders one frame into a texture kept for the next call and waits
    /// until the GPU has finished it, without reading it back: the cost of
    /// a frame as a window would pay it (for benchmarks).
    pub fn render_frame(
        &mut self,
        scene: &Scene,
        camera: &OrbitCamera,
        width: u32,
        height: u32,
        style: &RenderStyle,
    ) -> Result<(), RenderError> {
        let max = self.gpu.device.limits().max_texture_dimension_2d;
        if width == 0 || height == 0 || width > max || height > max {
            return Err(RenderError::Size { width, height, max });
        }
        let device = &self.gpu.device;
        if self
            .frame
            .as_ref()
            .is_none_or(|(size, _)| *size != (width, height))
        {
            let texture = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("offscreen frame"),
                size: wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: OFFSCREEN_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            });
            let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
            self.frame = Some(((width, height), view));
        }
        let Some((_, view)) = &self.frame else {
            return Err(RenderError::Gpu("frame texture missing".into()));
        };
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("frame"),
        });
        self.renderer.draw(
            device,
            &self.gpu.queue,
            &mut encoder,
            view,
            (width, height),
            scene,
            camera,
            style,
        )?;
        self.gpu.queue.submit([encoder.finish()]);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(RenderError::Gpu(e.to_string()));
        }
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| RenderError::Gpu(e.to_string()))?;
        Ok(())
    }

    /// Renders one frame and writes it as a PNG (atomically).
    pub fn render_png(
        &mut self,
        scene: &Scene,
        camera: &OrbitCamera,
        width: u32,
        height: u32,
        style: &RenderStyle,
        path: &Path,
    ) -> Result<(), RenderError> {
        let img = self.render_image(scene, camera, width, height, style)?;
        write_png_atomic(&img, path)
    }
}

/// Renders `scene` once on a fresh headless device and writes a PNG.
/// Returns the adapter used. For many frames keep an [`OffscreenRenderer`].
pub fn render_to_png(
    scene: &Scene,
    camera: &OrbitCamera,
    width: u32,
    height: u32,
    path: &Path,
) -> Result<AdapterSummary, RenderError> {
    let mut r = OffscreenRenderer::new()?;
    r.render_png(scene, camera, width, height, &RenderStyle::default(), path)?;
    Ok(r.gpu.summary.clone())
}

/// Writes an image as PNG through a temporary file in the same folder and
/// a rename, so readers never see a half-written file.
pub fn write_png_atomic(img: &RgbaImage, path: &Path) -> Result<(), RenderError> {
    // Encoded in memory first: the PNG encoder needs a seekable writer.
    let mut png = std::io::Cursor::new(Vec::new());
    img.write_to(&mut png, image::ImageFormat::Png)
        .map_err(|source| RenderError::Png {
            path: path.to_path_buf(),
            source,
        })?;
    crate::atomic::write_bytes_atomically(path, png.get_ref()).map_err(|source| RenderError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Reads a 2D colour texture back as an RGBA image: 8-bit RGBA or BGRA
/// (sRGB or not; the bytes are taken as stored), with `COPY_SRC` usage.
/// Waits for the GPU.
pub fn read_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
) -> Result<RgbaImage, RenderError> {
    use wgpu::TextureFormat as F;
    let swap_red_blue = match texture.format() {
        F::Rgba8Unorm | F::Rgba8UnormSrgb => false,
        F::Bgra8Unorm | F::Bgra8UnormSrgb => true,
        other => {
            return Err(RenderError::Readback(format!(
                "cannot read back textures of format {other:?}"
            )))
        }
    };
    let (width, height) = (texture.width(), texture.height());
    let extent = wgpu::Extent3d {
        width,
        height,
        depth_or_array_layers: 1,
    };
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    // Rows in a buffer copy must start at multiples of 256 bytes.
    let unpadded = 4 * width;
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let padded = unpadded.div_ceil(align) * align;
    let readback = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: u64::from(padded) * u64::from(height),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("readback"),
    });
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &readback,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded),
                rows_per_image: Some(height),
            },
        },
        extent,
    );
    queue.submit([encoder.finish()]);
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(RenderError::Gpu(e.to_string()));
    }
    let slice = readback.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        // The receiver outlives the poll below; a send error cannot matter.
        let _ = tx.send(r);
    });
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    rx.recv()
        .map_err(|e| RenderError::Readback(e.to_string()))?
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    let mut pixels = Vec::with_capacity(unpadded as usize * height as usize);
    {
        let data = slice
            .get_mapped_range()
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        for row in data.chunks_exact(padded as usize) {
            pixels.extend_from_slice(&row[..unpadded as usize]);
        }
    }
    readback.unmap();
    if swap_red_blue {
        for px in pixels.chunks_exact_mut(4) {
            px.swap(0, 2);
        }
    }
    RgbaImage::from_raw(width, height, pixels)
        .ok_or_else(|| RenderError::Readback("frame size mismatch".into()))
}
