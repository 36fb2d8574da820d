//! The workbench without a window: egui runs on raw input of a given size,
//! the frame is painted with egui-wgpu into an offscreen texture on the
//! headless device (lavapipe/llvmpipe where there is no GPU) and read back.
//! `myofatigue snapshot` and the UI tests use it; tests feed pointer and key
//! events and find widgets by their accessibility labels.

use egui::{Event, Modifiers, PointerButton, Pos2, Rect, Vec2};
use image::RgbaImage;

use super::frame::ScreenshotKind;
use super::gpu::FramePainter;
use super::style::apply_style;
use super::workbench::Workbench;
use crate::render::{read_texture, GpuContext, RenderError};

/// Format of headless UI frames (gamma-encoded bytes, as PNG stores them).
pub const HEADLESS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// Seconds of simulated wall-clock time between headless frames.
const FRAME_DT_S: f64 = 1.0 / 30.0;

/// A widget found by its label.
#[derive(Debug, Clone, PartialEq)]
pub struct Widget {
    /// Its accessibility label (or value, for plain labels).
    pub label: String,
    /// Where it is [points].
    pub rect: Rect,
}

/// An egui context, a device and a painter for offscreen workbench frames.
pub struct HeadlessUi {
    /// The device.
    pub gpu: GpuContext,
    /// The egui context (kept between frames, as a window keeps it).
    pub ctx: egui::Context,
    painter: FramePainter,
    target: wgpu::Texture,
    size_px: [u32; 2],
    pixels_per_point: f32,
    time_s: f64,
    events: Vec<Event>,
    pointer: Option<Pos2>,
    widgets: Vec<Widget>,
    texts: Vec<String>,
}

impl HeadlessUi {
    /// A headless UI of `size_px` pixels at `pixels_per_point`.
    pub fn new(size_px: [u32; 2], pixels_per_point: f32) -> Result<Self, RenderError> {
        let gpu = GpuContext::headless()?;
        let max = gpu.device.limits().max_texture_dimension_2d;
        let [w, h] = size_px;
        if w == 0 || h == 0 || w > max || h > max {
            return Err(RenderError::Size {
                width: w,
                height: h,
                max,
            });
        }
        let samples = gpu.sample_count(super::gpu::PANE_FORMAT, 4);
        let painter = FramePainter::new(&gpu.device, HEADLESS_FORMAT, samples);
        let target = gpu.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("headless ui"),
            size: wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: HEADLESS_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let ctx = egui::Context::default();
        apply_style(&ctx);
        ctx.enable_accesskit();
        Ok(Self {
            gpu,
            ctx,
            painter,
            target,
            size_px,
            pixels_per_point: pixels_per_point.max(0.25),
            time_s: 0.0,
            events: Vec::new(),
            pointer: None,
            widgets: Vec::new(),
            texts: Vec::new(),
        })
    }

    /// Gives the workbench this painter's pane textures and adapter name.
    pub fn attach(&self, wb: &mut Workbench) {
        wb.viewport_mut().textures = self.painter.pane_texture_ids();
        wb.set_adapter_name(self.gpu.summary.name.clone());
    }

    /// Size of the frame in points.
    pub fn size_points(&self) -> Vec2 {
        Vec2::new(self.size_px[0] as f32, self.size_px[1] as f32) / self.pixels_per_point
    }

    /// Queues an input event for the next frame.
    pub fn push_event(&mut self, event: Event) {
        self.events.push(event);
    }

    /// Moves the pointer to `pos` [points].
    pub fn move_pointer(&mut self, pos: Pos2) {
        self.pointer = Some(pos);
        self.events.push(Event::PointerMoved(pos));
    }

    /// Moves to `pos`, presses and releases the primary button, and runs a
    /// frame after that so popups the click opens are drawn (four frames).
    pub fn click(&mut self, wb: &mut Workbench, pos: Pos2) -> Result<(), RenderError> {
        self.move_pointer(pos);
        self.run_frame(wb)?;
        for pressed in [true, false] {
            self.events.push(Event::PointerButton {
                pos,
                button: PointerButton::Primary,
                pressed,
                modifiers: Modifiers::NONE,
            });
            self.run_frame(wb)?;
        }
        self.run_frame(wb)
    }

    /// Drags with the primary button from `from` to `to` in `steps` moves,
    /// a frame each.
    pub fn drag(
        &mut self,
        wb: &mut Workbench,
        from: Pos2,
        to: Pos2,
        steps: usize,
    ) -> Result<(), RenderError> {
        self.move_pointer(from);
        self.run_frame(wb)?;
        let button = |pos, pressed| Event::PointerButton {
            pos,
            button: PointerButton::Primary,
            pressed,
            modifiers: Modifiers::NONE,
        };
        self.events.push(button(from, true));
        self.run_frame(wb)?;
        let steps = steps.max(1);
        for k in 1..=steps {
            self.move_pointer(from + (to - from) * (k as f32 / steps as f32));
            self.run_frame(wb)?;
        }
        self.events.push(button(to, false));
        self.run_frame(wb)
    }

    /// Presses and releases a key in one frame.
    pub fn key(&mut self, wb: &mut Workbench, key: egui::Key) -> Result<(), RenderError> {
        for pressed in [true, false] {
            self.events.push(Event::Key {
                key,
                physical_key: None,
                pressed,
                repeat: false,
                modifiers: Modifiers::NONE,
            });
        }
        self.run_frame(wb)
    }

    /// Clicks the first widget whose label is `label`.
    pub fn click_widget(&mut self, wb: &mut Workbench, label: &str) -> Result<bool, RenderError> {
        match self.find_widget(label) {
            Some(w) => {
                self.click(wb, w.rect.center())?;
                Ok(true)
            }
            None => Ok(false),
        }
    }

    /// Widgets of the last frame whose label equals `label`.
    pub fn find_widget(&self, label: &str) -> Option<Widget> {
        self.widgets.iter().find(|w| w.label == label).cloned()
    }

    /// Every widget of the last frame whose label equals `label`.
    pub fn find_widgets(&self, label: &str) -> Vec<Widget> {
        self.widgets
            .iter()
            .filter(|w| w.label == label)
            .cloned()
            .collect()
    }

    /// Every text painted in the last frame.
    pub fn texts(&self) -> &[String] {
        &self.texts
    }

    /// Whether some painted text of the last frame contains `needle`.
    pub fn shows_text(&self, needle: &str) -> bool {
        self.texts.iter().any(|t| t.contains(needle))
    }

    /// Runs one frame: UI, viewport panes, painting (not read back).
    pub fn run_frame(&mut self, wb: &mut Workbench) -> Result<(), RenderError> {
        let mut input = egui::RawInput {
            screen_rect: Some(Rect::from_min_size(Pos2::ZERO, self.size_points())),
            time: Some(self.time_s),
            predicted_dt: FRAME_DT_S as f32,
            focused: true,
            events: std::mem::take(&mut self.events),
            ..Default::default()
        };
        if let Some(vp) = input.viewports.get_mut(&egui::ViewportId::ROOT) {
            vp.native_pixels_per_point = Some(self.pixels_per_point);
        } else {
            input.viewports.insert(
                egui::ViewportId::ROOT,
                egui::ViewportInfo {
                    native_pixels_per_point: Some(self.pixels_per_point),
                    focused: Some(true),
                    ..Default::default()
                },
            );
        }
        self.time_s += FRAME_DT_S;
        let output = self.ctx.run_ui(input, |ui| wb.ui(ui));
        self.collect(&output);
        let requests = wb.viewport_mut().take_requests();
        self.painter
            .render_panes(&self.gpu.device, &self.gpu.queue, &requests)?;
        let view = self
            .target
            .create_view(&wgpu::TextureViewDescriptor::default());
        self.painter.paint(
            &self.gpu.device,
            &self.gpu.queue,
            &[&view],
            self.size_px,
            &self.ctx,
            &output,
        )?;
        if let Some(req) = wb.take_screenshot_request() {
            let result = match req.kind {
                ScreenshotKind::WholeUi => self.image(),
                // No pane drawn this frame: the texture is an old picture.
                ScreenshotKind::Viewport if requests.is_empty() => Err(RenderError::ViewportHidden),
                ScreenshotKind::Viewport => self.viewport_image(),
            }
            .and_then(|img| crate::render::write_png_atomic(&img, &req.path));
            match result {
                Ok(()) => wb.info(format!("wrote {}", req.path.display())),
                Err(e) => wb.error(format!("screenshot: {}", crate::error_chain(&e))),
            }
        }
        Ok(())
    }

    /// The last painted frame.
    pub fn image(&self) -> Result<RgbaImage, RenderError> {
        read_texture(&self.gpu.device, &self.gpu.queue, &self.target)
    }

    /// The last frame of the first viewport pane.
    pub fn viewport_image(&self) -> Result<RgbaImage, RenderError> {
        self.painter
            .pane_image(&self.gpu.device, &self.gpu.queue, 0)
    }

    /// Runs `frames` frames (layout settles over two or three) and reads
    /// the last one back.
    pub fn render(&mut self, wb: &mut Workbench, frames: usize) -> Result<RgbaImage, RenderError> {
        for _ in 0..frames.max(1) {
            self.run_frame(wb)?;
        }
        self.image()
    }

    fn collect(&mut self, output: &egui::FullOutput) {
        self.texts.clear();
        for cs in &output.shapes {
            collect_texts(&cs.shape, &mut self.texts);
        }
        self.widgets.clear();
        if let Some(update) = &output.platform_output.accesskit_update {
            for (_, node) in &update.nodes {
                let label = node.label().or_else(|| node.value());
                if let (Some(label), Some(b)) = (label, node.bounds()) {
                    self.widgets.push(Widget {
                        label: label.to_string(),
                        rect: Rect::from_min_max(
                            Pos2::new(b.x0 as f32, b.y0 as f32),
                            Pos2::new(b.x1 as f32, b.y1 as f32),
                        ),
                    });
                }
            }
        }
    }
}

fn collect_texts(shape: &egui::Shape, out: &mut Vec<String>) {
    match shape {
        egui::Shape::Text(t) => out.push(t.galley.text().to_string()),
        egui::Shape::Vec(v) => {
            for s in v {
                collect_texts(s, out);
            }
        }
        _ => {}
    }
}
