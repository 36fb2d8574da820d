//! The workbench in a window: winit for the window and events, egui-winit
//! for egui's input (high-DPI scale included), wgpu for the surface, and the
//! same [`FramePainter`] as the headless path. Resizing reconfigures the
//! surface; the viewport textures follow the panel size in physical pixels.
//!
//! A smoke-test mode steps the simulation, writes a screenshot of its own
//! window (the frame painted a second time into an offscreen texture and
//! read back) and exits, so CI can run the real window under Xvfb.

use std::path::PathBuf;
use std::sync::Arc;

use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::{Window, WindowId};

use super::frame::{Action, ScreenshotKind, ScreenshotRequest};
use super::gpu::FramePainter;
use super::style::apply_style;
use super::workbench::Workbench;
use crate::render::{read_texture, write_png_atomic, GpuContext, RenderError};
use crate::sim::{SimConfig, SimError};

/// Why the window could not run.
#[derive(Debug, thiserror::Error)]
pub enum WindowError {
    /// Neither `DISPLAY` nor `WAYLAND_DISPLAY` is set.
    #[error("no display: neither DISPLAY nor WAYLAND_DISPLAY is set")]
    NoDisplay,
    /// The windowing system refused.
    #[error("cannot open a window: {0}")]
    Window(String),
    /// No graphics device for the window.
    #[error(transparent)]
    Gpu(#[from] RenderError),
    /// The set-up does not build a simulation.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The window's surface was lost and could not be made again.
    #[error("the window's drawing surface was lost: {0}")]
    Surface(String),
    /// The smoke test did not complete.
    #[error("smoke test: {0}")]
    SmokeTest(String),
}

/// Steps, then a screenshot of the window, then exit.
#[derive(Debug, Clone, PartialEq)]
pub struct SmokeTest {
    /// Steps to take before the screenshot.
    pub steps: usize,
    /// PNG of the window.
    pub out: PathBuf,
}

/// Options of [`run`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct WindowOptions {
    /// Run the smoke test instead of waiting for the user.
    pub smoke_test: Option<SmokeTest>,
}

/// Smallest spread (standard deviation) of luma, 0..255, a smoke-test
/// screenshot must have: a blank or single-colour frame has about 0, the
/// workbench with text, plots and the model about 50.
pub const SMOKE_MIN_LUMA_SPREAD: f64 = 15.0;

/// Refuses a frame that is blank (one colour, or nearly).
fn check_not_blank(img: image::RgbaImage) -> Result<image::RgbaImage, RenderError> {
    let luma: Vec<f64> = img
        .pixels()
        .map(|p| {
            0.2126 * f64::from(p.0[0]) + 0.7152 * f64::from(p.0[1]) + 0.0722 * f64::from(p.0[2])
        })
        .collect();
    let n = luma.len().max(1) as f64;
    let mean = luma.iter().sum::<f64>() / n;
    let spread = (luma.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / n).sqrt();
    if spread < SMOKE_MIN_LUMA_SPREAD {
        return Err(RenderError::Readback(format!(
            "the window's frame is blank (luma spread {spread:.1} < {SMOKE_MIN_LUMA_SPREAD})"
        )));
    }
    eprintln!("myofatigue: smoke test frame luma mean {mean:.0}, spread {spread:.1}");
    Ok(img)
}

/// Whether a display server is named in the environment.
pub fn display_available() -> bool {
    ["DISPLAY", "WAYLAND_DISPLAY"]
        .iter()
        .any(|v| std::env::var_os(v).is_some_and(|s| !s.is_empty()))
}

struct Running {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    surface_config: wgpu::SurfaceConfiguration,
    gpu: GpuContext,
    painter: FramePainter,
    egui: egui_winit::State,
}

struct App {
    wb: Workbench,
    options: WindowOptions,
    running: Option<Running>,
    error: Option<WindowError>,
    frames: u64,
    smoke_done: bool,
    /// When egui asked to be repainted (animations, tooltips), if later.
    repaint_at: Option<std::time::Instant>,
}

fn surface_format(caps: &wgpu::SurfaceCapabilities) -> Option<wgpu::TextureFormat> {
    // egui-wgpu prefers gamma-space targets; take one if offered.
    caps.formats
        .iter()
        .copied()
        .find(|f| {
            matches!(
                f,
                wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Rgba8Unorm
            )
        })
        .or_else(|| caps.formats.first().copied())
}

impl App {
    fn start(&mut self, event_loop: &ActiveEventLoop) -> Result<Running, WindowError> {
        let attributes = Window::default_attributes()
            .with_title("myofatigue workbench")
            .with_inner_size(winit::dpi::LogicalSize::new(1600.0, 1000.0))
            .with_min_inner_size(winit::dpi::LogicalSize::new(640.0, 400.0));
        let window = Arc::new(
            event_loop
                .create_window(attributes)
                .map_err(|e| WindowError::Window(e.to_string()))?,
        );
        let desc = wgpu::InstanceDescriptor::new_with_display_handle(Box::new(
            event_loop.owned_display_handle(),
        ))
        .with_env();
        let instance = wgpu::Instance::new(desc);
        let surface = instance.create_surface(Arc::clone(&window)).map_err(|e| {
            WindowError::Window(format!("no drawing surface: {}", crate::error_chain(&e)))
        })?;
        let adapter =
            pollster::block_on(
                instance.request_adapter(&wgpu::RequestAdapterOptions {
                    power_preference: wgpu::PowerPreference::from_env()
                        .unwrap_or(wgpu::PowerPreference::HighPerformance),
                    force_fallback_adapter: false,
                    compatible_surface: Some(&surface),
                    apply_limit_buckets: false,
                }),
            )
            .map_err(|e| {
                WindowError::Gpu(RenderError::NoAdapter {
                    backends: "all".into(),
                    tried: e.to_string(),
                })
            })?;
        let gpu = pollster::block_on(GpuContext::from_adapter(instance, adapter))?;
        let caps = surface.get_capabilities(&gpu.adapter);
        let format = surface_format(&caps)
            .ok_or_else(|| WindowError::Window("the surface offers no format".into()))?;
        let size = window.inner_size();
        let mut surface_config = surface
            .get_default_config(&gpu.adapter, size.width.max(1), size.height.max(1))
            .ok_or_else(|| WindowError::Window("the surface does not fit the adapter".into()))?;
        surface_config.format = format;
        surface_config.present_mode = wgpu::PresentMode::AutoVsync;
        surface_config.view_formats = vec![];
        surface.configure(&gpu.device, &surface_config);
        let samples = gpu.sample_count(super::gpu::PANE_FORMAT, 4);
        let painter = FramePainter::new(&gpu.device, format, samples);
        self.wb.viewport_mut().textures = painter.pane_texture_ids();
        self.wb.set_adapter_name(gpu.summary.name.clone());
        eprintln!("myofatigue: graphics adapter {}", gpu.summary);
        let ctx = egui::Context::default();
        apply_style(&ctx);
        let max_side = gpu.device.limits().max_texture_dimension_2d as usize;
        let egui = egui_winit::State::new(
            ctx,
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(max_side),
        );
        if let Some(smoke) = &self.options.smoke_test {
            self.wb.apply(Action::Step(smoke.steps));
        }
        window.request_redraw();
        Ok(Running {
            window,
            surface,
            surface_config,
            gpu,
            painter,
            egui,
        })
    }

    fn redraw(&mut self, event_loop: &ActiveEventLoop) -> Result<(), WindowError> {
        let Some(r) = &mut self.running else {
            return Ok(());
        };
        let input = r.egui.take_egui_input(&r.window);
        let ctx = r.egui.egui_ctx().clone();
        let wb = &mut self.wb;
        let output = ctx.run_ui(input, |ui| wb.ui(ui));
        r.egui
            .handle_platform_output(&r.window, output.platform_output.clone());
        let requests = self.wb.viewport_mut().take_requests();
        // A failed 3D view is reported and the rest of the window goes on,
        // so the session can still be saved.
        if let Err(e) = r
            .painter
            .render_panes(&r.gpu.device, &r.gpu.queue, &requests)
        {
            self.wb
                .error(format!("3D view: {}", crate::error_chain(&e)));
        }
        self.frames += 1;
        // The smoke test's screenshot: once the steps are done and the
        // layout has settled for a few frames.
        let smoke_shot = match &self.options.smoke_test {
            Some(s) if !self.smoke_done && self.wb.pending_steps() == 0 && self.frames > 4 => {
                Some(ScreenshotRequest {
                    kind: ScreenshotKind::WholeUi,
                    path: s.out.clone(),
                })
            }
            _ => None,
        };
        let shot = smoke_shot
            .clone()
            .or_else(|| self.wb.take_screenshot_request());
        let size_px = [r.surface_config.width, r.surface_config.height];
        let capture = shot
            .as_ref()
            .filter(|s| s.kind == ScreenshotKind::WholeUi)
            .map(|_| {
                r.gpu.device.create_texture(&wgpu::TextureDescriptor {
                    label: Some("window capture"),
                    size: wgpu::Extent3d {
                        width: size_px[0],
                        height: size_px[1],
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: r.surface_config.format,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
                    view_formats: &[],
                })
            });
        let frame = match r.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => Some(t),
            wgpu::CurrentSurfaceTexture::Outdated => {
                r.surface.configure(&r.gpu.device, &r.surface_config);
                None
            }
            // A lost surface cannot be configured again: make a new one.
            wgpu::CurrentSurfaceTexture::Lost => {
                r.surface = r
                    .gpu
                    .instance
                    .create_surface(Arc::clone(&r.window))
                    .map_err(|e| WindowError::Surface(e.to_string()))?;
                r.surface.configure(&r.gpu.device, &r.surface_config);
                None
            }
            _ => None,
        };
        let frame_view = frame.as_ref().map(|f| {
            f.texture
                .create_view(&wgpu::TextureViewDescriptor::default())
        });
        let capture_view = capture
            .as_ref()
            .map(|t| t.create_view(&wgpu::TextureViewDescriptor::default()));
        let targets: Vec<&wgpu::TextureView> =
            frame_view.iter().chain(capture_view.iter()).collect();
        r.painter.paint(
            &r.gpu.device,
            &r.gpu.queue,
            &targets,
            size_px,
            &ctx,
            &output,
        )?;
        if let Some(f) = frame {
            r.window.pre_present_notify();
            r.gpu.queue.present(f);
        }
        if let Some(req) = shot {
            let img = match (&capture, req.kind) {
                (Some(t), _) => read_texture(&r.gpu.device, &r.gpu.queue, t),
                // No pane drawn this frame: the texture is an old picture.
                (None, _) if requests.is_empty() => Err(RenderError::ViewportHidden),
                (None, _) => r.painter.pane_image(&r.gpu.device, &r.gpu.queue, 0),
            };
            let img = match (img, smoke_shot.is_some()) {
                (Ok(img), true) => check_not_blank(img),
                (other, _) => other,
            };
            let result = img.and_then(|img| write_png_atomic(&img, &req.path));
            match (&result, smoke_shot.is_some()) {
                (Ok(()), true) => {
                    eprintln!(
                        "myofatigue: smoke test wrote {} ({}x{}) at t = {:.2} s",
                        req.path.display(),
                        size_px[0],
                        size_px[1],
                        self.wb.shown_time_s().unwrap_or(0.0)
                    );
                    self.smoke_done = true;
                    event_loop.exit();
                }
                (Err(e), true) => {
                    self.smoke_done = true;
                    return Err(WindowError::SmokeTest(format!(
                        "{}: {e}",
                        req.path.display()
                    )));
                }
                (Ok(()), false) => self.wb.info(format!("wrote {}", req.path.display())),
                (Err(e), false) => self
                    .wb
                    .error(format!("screenshot: {}", crate::error_chain(&e))),
            }
        }
        let delay = output
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .map(|v| v.repaint_delay);
        self.repaint_at = None;
        match delay {
            _ if self.options.smoke_test.is_some() => r.window.request_redraw(),
            Some(d) if d.is_zero() => r.window.request_redraw(),
            // egui says "never" with a delay of years; anything within a
            // minute is an animation or a tooltip worth waking up for.
            Some(d) if d < std::time::Duration::from_secs(60) => {
                self.repaint_at = Some(std::time::Instant::now() + d);
            }
            _ => {}
        }
        Ok(())
    }

    /// Ends the window on an error it cannot go on from, first saving the
    /// session (when there is one to lose) to a recovery file it names.
    fn fail(&mut self, event_loop: &ActiveEventLoop, e: WindowError) {
        if self.running.is_some() && self.wb.history().len() > 1 {
            let path = std::env::temp_dir()
                .join(format!("myofatigue-recovery-{}.json", std::process::id()));
            match self.wb.session().save(&path) {
                Ok(()) => eprintln!(
                    "myofatigue: the session was saved to {} (File > Load session opens it)",
                    path.display()
                ),
                Err(err) => eprintln!(
                    "myofatigue: the session could not be saved: {}",
                    crate::error_chain(&err)
                ),
            }
        }
        self.error = Some(e);
        event_loop.exit();
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.running.is_some() {
            return;
        }
        match self.start(event_loop) {
            Ok(r) => self.running = Some(r),
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(r) = &mut self.running else {
            return;
        };
        let response = r.egui.on_window_event(&r.window, &event);
        match event {
            // With unsaved work the workbench asks first (see `request_close`).
            WindowEvent::CloseRequested => {
                if self.wb.request_close() {
                    event_loop.exit();
                } else {
                    r.window.request_redraw();
                }
            }
            WindowEvent::Resized(size) => {
                let max = r.gpu.device.limits().max_texture_dimension_2d;
                r.surface_config.width = size.width.clamp(1, max);
                r.surface_config.height = size.height.clamp(1, max);
                r.surface.configure(&r.gpu.device, &r.surface_config);
                r.window.request_redraw();
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.redraw(event_loop) {
                    self.fail(event_loop, e);
                } else if self.wb.close_confirmed() {
                    event_loop.exit();
                }
                return;
            }
            _ => {}
        }
        if response.repaint {
            r.window.request_redraw();
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        match self.repaint_at {
            Some(t) if t <= std::time::Instant::now() => {
                self.repaint_at = None;
                if let Some(r) = &self.running {
                    r.window.request_redraw();
                }
                event_loop.set_control_flow(ControlFlow::Wait);
            }
            Some(t) => event_loop.set_control_flow(ControlFlow::WaitUntil(t)),
            None => event_loop.set_control_flow(ControlFlow::Wait),
        }
    }
}

/// Opens the workbench window with `config` and runs until it is closed.
pub fn run(config: SimConfig, options: WindowOptions) -> Result<(), WindowError> {
    if !display_available() {
        return Err(WindowError::NoDisplay);
    }
    run_workbench(Workbench::new(config)?, options)
}

/// Opens the window on a workbench already set up (a restored session:
/// [`Workbench::from_session`]) and runs until it is closed.
pub fn run_workbench(wb: Workbench, options: WindowOptions) -> Result<(), WindowError> {
    if !display_available() {
        return Err(WindowError::NoDisplay);
    }
    let event_loop = EventLoop::new().map_err(|e| WindowError::Window(e.to_string()))?;
    let mut app = App {
        wb,
        options,
        running: None,
        error: None,
        frames: 0,
        smoke_done: false,
        repaint_at: None,
    };
    event_loop
        .run_app(&mut app)
        .map_err(|e| WindowError::Window(e.to_string()))?;
    if let Some(e) = app.error {
        return Err(e);
    }
    if app.options.smoke_test.is_some() && !app.smoke_done {
        return Err(WindowError::SmokeTest(
            "the window closed before the screenshot".into(),
        ));
    }
    Ok(())
}
