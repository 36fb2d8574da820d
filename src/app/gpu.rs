//! Painting a workbench frame with wgpu, shared by the window and the
//! headless path: the scene renderer draws each viewport pane into its own
//! texture (registered with egui-wgpu as a user texture), then egui-wgpu
//! paints the tessellated UI into the target view.

use image::RgbaImage;

use super::viewport::PaneRequest;
use crate::render::{read_texture, OrbitCamera, RenderError, RenderStyle, Renderer};
use crate::scene::Scene;

/// Format of the pane textures: egui-wgpu samples user textures as
/// gamma-encoded bytes, and the scene renderer encodes sRGB in its shader
/// for non-sRGB targets, so the bytes match what a PNG would store.
pub const PANE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// Number of pane textures (fatigued and control side by side).
pub const PANE_SLOTS: usize = 2;

struct PaneTarget {
    texture: wgpu::Texture,
    id: egui::TextureId,
    /// What was drawn last, to skip identical frames.
    last: Option<(Scene, OrbitCamera)>,
}

/// The renderers and pane textures of one device and target format.
pub struct FramePainter {
    egui: egui_wgpu::Renderer,
    scene: Renderer,
    panes: Vec<PaneTarget>,
    style: RenderStyle,
}

fn pane_texture(device: &wgpu::Device, [w, h]: [u32; 2]) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some("viewport pane"),
        size: wgpu::Extent3d {
            width: w.max(1),
            height: h.max(1),
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: PANE_FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    })
}

fn view_of(t: &wgpu::Texture) -> wgpu::TextureView {
    t.create_view(&wgpu::TextureViewDescriptor::default())
}

impl FramePainter {
    /// Renderers for UI frames in `target_format`; the viewport is drawn
    /// with `scene_samples` multisampling (see `GpuContext::sample_count`).
    pub fn new(
        device: &wgpu::Device,
        target_format: wgpu::TextureFormat,
        scene_samples: u32,
    ) -> Self {
        let mut egui =
            egui_wgpu::Renderer::new(device, target_format, egui_wgpu::RendererOptions::default());
        let scene = Renderer::new(device, PANE_FORMAT, scene_samples);
        let panes = (0..PANE_SLOTS)
            .map(|_| {
                let texture = pane_texture(device, [1, 1]);
                let id = egui.register_native_texture(
                    device,
                    &view_of(&texture),
                    wgpu::FilterMode::Linear,
                );
                PaneTarget {
                    texture,
                    id,
                    last: None,
                }
            })
            .collect();
        let style = RenderStyle {
            show_legend: false,
            ..RenderStyle::default()
        };
        Self {
            egui,
            scene,
            panes,
            style,
        }
    }

    /// The egui texture ids of the panes, for the workbench.
    pub fn pane_texture_ids(&self) -> [egui::TextureId; PANE_SLOTS] {
        [self.panes[0].id, self.panes[1].id]
    }

    /// Draws the viewport panes the UI asked for (skipping a pane whose
    /// scene, camera and size did not change).
    pub fn render_panes(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        requests: &[PaneRequest],
    ) -> Result<(), RenderError> {
        for req in requests {
            let Some(pane) = self.panes.get_mut(req.slot) else {
                continue;
            };
            // A pane wider than the device's largest texture (a window
            // across several monitors) is drawn at that size and shown
            // stretched, rather than not at all.
            let [w, h] = fit_texture_size(req.size_px, device.limits().max_texture_dimension_2d);
            if pane.texture.width() != w || pane.texture.height() != h {
                pane.texture = pane_texture(device, [w, h]);
                self.egui.update_egui_texture_from_wgpu_texture(
                    device,
                    &view_of(&pane.texture),
                    wgpu::FilterMode::Linear,
                    pane.id,
                );
                pane.last = None;
            }
            if pane
                .last
                .as_ref()
                .is_some_and(|(s, c)| *s == req.scene && *c == req.camera)
            {
                continue;
            }
            let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("viewport pane"),
            });
            self.scene.draw(
                device,
                queue,
                &mut encoder,
                &view_of(&pane.texture),
                (w, h),
                &req.scene,
                &req.camera,
                &self.style,
            )?;
            // One submit per pane: the renderer reuses its per-frame
            // buffers, so two panes in one submission would share them.
            queue.submit([encoder.finish()]);
            if let Some(e) = pollster::block_on(scope.pop()) {
                return Err(RenderError::Gpu(e.to_string()));
            }
            pane.last = Some((req.scene.clone(), req.camera));
        }
        Ok(())
    }

    /// The last image of a pane, read back.
    pub fn pane_image(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        slot: usize,
    ) -> Result<RgbaImage, RenderError> {
        let pane = self
            .panes
            .get(slot)
            .ok_or_else(|| RenderError::Readback(format!("no viewport pane {slot}")))?;
        read_texture(device, queue, &pane.texture)
    }

    /// Paints a finished egui frame into each of `targets` (`size_px`,
    /// this painter's format), clearing them first; then applies the
    /// frame's texture frees. Each output must be painted exactly once.
    pub fn paint(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        targets: &[&wgpu::TextureView],
        size_px: [u32; 2],
        ctx: &egui::Context,
        output: &egui::FullOutput,
    ) -> Result<(), RenderError> {
        let ppp = output.pixels_per_point;
        for (id, deltas) in &output.textures_delta.set {
            for delta in deltas {
                self.egui.update_texture(device, queue, *id, delta);
            }
        }
        let jobs = ctx.tessellate(output.shapes.clone(), ppp);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: size_px,
            pixels_per_point: ppp,
        };
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("egui"),
        });
        let extra = self
            .egui
            .update_buffers(device, queue, &mut encoder, &jobs, &screen);
        for target in targets {
            let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("egui"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: target,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: 0.95,
                            g: 0.95,
                            b: 0.95,
                            a: 1.0,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            let mut pass = pass.forget_lifetime();
            self.egui.render(&mut pass, &jobs, &screen);
        }
        queue.submit(extra.into_iter().chain([encoder.finish()]));
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(RenderError::Gpu(e.to_string()));
        }
        for id in &output.textures_delta.free {
            self.egui.free_texture(id);
        }
        Ok(())
    }
}

/// `size` scaled down, keeping its aspect, so that neither side exceeds
/// `max` (and neither is 0).
pub fn fit_texture_size(size: [u32; 2], max: u32) -> [u32; 2] {
    let [w, h] = size.map(|v| v.max(1));
    let max = max.max(1);
    let largest = w.max(h);
    if largest <= max {
        return [w, h];
    }
    let scale = f64::from(max) / f64::from(largest);
    [w, h].map(|v| ((f64::from(v) * scale).floor() as u32).clamp(1, max))
}

#[cfg(test)]
mod tests {
    use super::fit_texture_size;

    /// Sizes within the limit stay; larger ones shrink to it keeping their
    /// aspect; a zero side becomes 1.
    #[test]
    fn texture_sizes_fit_the_device_limit() {
        assert_eq!(fit_texture_size([1600, 1000], 8192), [1600, 1000]);
        assert_eq!(fit_texture_size([16384, 4096], 8192), [8192, 2048]);
        assert_eq!(fit_texture_size([3000, 9000], 4500), [1500, 4500]);
        assert_eq!(fit_texture_size([0, 10], 8192), [1, 10]);
        assert_eq!(fit_texture_size([100_000, 1], 8192), [8192, 1]);
    }
}
