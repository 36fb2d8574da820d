//! The 3D viewport: the renderer draws the scene of the shown instant into
//! an offscreen texture that egui shows as an image (one per pane when the
//! fatigued and control runs are side by side). Mouse: left drag orbits,
//! right or middle drag (or shift + left) pans, the wheel zooms; hovering a
//! muscle shows its values, clicking selects it.

use egui::{Color32, Pos2, Rect, Sense, Stroke, Vec2};
use glam::Vec2 as GVec2;

use super::picking::{pick_muscle, PICK_RADIUS_PX};
use super::view::{ColorChoice, RunsShown};
use super::workbench::Workbench;
use crate::render::{legend, CameraPreset, OrbitCamera};
use crate::scene::{build_from_record, BuildOptions, Legend, Scene};
use crate::sim::RunKind;

/// A frame the host must render before painting the UI: `scene` from
/// `camera` into the pane texture `slot`, `size_px` pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct PaneRequest {
    /// Index into [`ViewportState::textures`].
    pub slot: usize,
    /// Texture size [px].
    pub size_px: [u32; 2],
    /// What to draw.
    pub scene: Scene,
    /// From where.
    pub camera: OrbitCamera,
}

/// What one pane showed last frame, for picking.
#[derive(Debug, Clone)]
struct PaneView {
    rect: Rect,
    scene_index: usize,
}

/// Key of the cached scenes: they are rebuilt only when it changes.
#[derive(Debug, Clone, PartialEq)]
struct SceneKey {
    generation: u64,
    history_len: usize,
    time_s: f64,
    color: ColorChoice,
    runs: RunsShown,
    highlighted: Option<usize>,
    show_load: bool,
}

/// Camera, textures and caches of the viewport.
pub struct ViewportState {
    /// The camera shared by the panes.
    pub camera: OrbitCamera,
    /// Fit the camera to the model on the next frame.
    pub(crate) needs_fit: bool,
    /// Preset used when fitting.
    pub(crate) preset: CameraPreset,
    /// Model the camera was fitted to.
    pub(crate) model_name: String,
    /// egui textures of the panes (registered by the host).
    pub textures: [egui::TextureId; 2],
    /// Muscle under the cursor.
    pub hovered: Option<usize>,
    panes: Vec<PaneView>,
    requests: Vec<PaneRequest>,
    cache: Option<(SceneKey, Vec<(RunKind, Scene)>)>,
}

impl ViewportState {
    /// A viewport with a saved camera, or one fitted to the model.
    pub fn new(camera: Option<OrbitCamera>) -> Self {
        Self {
            needs_fit: camera.is_none(),
            camera: camera.unwrap_or_default(),
            preset: CameraPreset::Side,
            model_name: String::new(),
            textures: [egui::TextureId::User(0), egui::TextureId::User(1)],
            hovered: None,
            panes: Vec::new(),
            requests: Vec::new(),
            cache: None,
        }
    }

    /// Fit the camera again (a new model).
    pub(crate) fn refit(&mut self, model_name: &str) {
        self.model_name = model_name.to_string();
        self.needs_fit = true;
        self.cache = None;
    }

    /// The frames the host must render for this UI frame.
    pub fn take_requests(&mut self) -> Vec<PaneRequest> {
        std::mem::take(&mut self.requests)
    }

    /// The scenes shown last frame (fatigued/control), for tests.
    pub fn scenes(&self) -> impl Iterator<Item = (RunKind, &Scene)> {
        self.cache
            .iter()
            .flat_map(|(_, s)| s.iter().map(|(r, sc)| (*r, sc)))
    }

    /// Screen rectangle (points) of the first pane last frame.
    pub fn pane_rect(&self) -> Option<Rect> {
        self.panes.first().map(|p| p.rect)
    }

    /// Screen position (points) where the muscle's path midpoint appears
    /// in the first pane, for tests that point at a muscle.
    pub fn muscle_screen_pos(&self, muscle: usize) -> Option<Pos2> {
        let pane = self.panes.first()?;
        let (_, scenes) = self.cache.as_ref()?;
        let scene = &scenes.get(pane.scene_index)?.1;
        let m = scene.muscles.get(muscle)?;
        let size = pane.rect.size();
        let vp = self.camera.view_proj(size.x / size.y.max(1.0));
        // Midpoint of the middle segment: on the drawn line.
        let k = m.points_world.len().checked_sub(2)? / 2;
        let p = 0.5 * (m.points_world[k] + m.points_world[k + 1]);
        let s = super::picking::project(&vp, p, GVec2::new(size.x, size.y))?;
        Some(pane.rect.min + Vec2::new(s.px.x, s.px.y))
    }
}

fn runs_of(runs: RunsShown) -> Vec<RunKind> {
    match runs {
        RunsShown::Fatigued => vec![RunKind::Fatigued],
        RunsShown::Control => vec![RunKind::Control],
        RunsShown::SideBySide => vec![RunKind::Fatigued, RunKind::Control],
    }
}

/// Width of the legend strip at the right of the viewport [points].
pub const LEGEND_STRIP_W: f32 = 112.0;

/// Share of a force arrow the camera fit keeps in view: the body fills the
/// view and the arrow's tail end may leave it.
const ARROW_FIT_SHARE: f32 = 0.4;

/// The box the camera is fitted to: bones and muscles, and the start of
/// each force arrow.
fn fit_bounds(scene: &Scene) -> crate::scene::Bounds {
    let mut body = scene.clone();
    body.arrows.clear();
    let mut b = body.compute_bounds();
    for a in &scene.arrows {
        b.include(a.origin);
        b.include(a.origin + a.vector_world * ARROW_FIT_SHARE);
    }
    b
}

/// Rebuilds the cached scenes if what they show changed.
fn update_scenes(wb: &mut Workbench) {
    let highlighted = wb.selected.or(wb.viewport.hovered);
    let key = SceneKey {
        generation: wb.generation,
        history_len: wb.history().len(),
        time_s: wb.shown_time_s().unwrap_or(-1.0),
        color: wb.view.color,
        runs: wb.view.runs,
        highlighted,
        show_load: wb.view.show_load,
    };
    if wb.viewport.cache.as_ref().is_some_and(|(k, _)| *k == key) {
        return;
    }
    let Some(record) = wb.shown_record() else {
        wb.viewport.cache = None;
        return;
    };
    let options = BuildOptions {
        highlighted_muscle: highlighted,
        legend: false,
        ..BuildOptions::default()
    };
    let load_nodes: &[usize] = if wb.view.show_load {
        wb.sim.load_nodes()
    } else {
        &[]
    };
    let mut scenes = Vec::new();
    let mut errors = Vec::new();
    for run in runs_of(wb.view.runs) {
        match build_from_record(
            wb.sim.model(),
            wb.history(),
            record,
            load_nodes,
            run,
            wb.view.color.mode(),
            &options,
        ) {
            Ok(scene) => scenes.push((run, scene)),
            Err(e) => errors.push(format!("cannot draw the model: {}", crate::error_chain(&e))),
        }
    }
    for e in errors {
        wb.error(e);
    }
    wb.viewport.cache = Some((key, scenes));
}

/// The viewport's toolbar: camera presets, colours and runs.
fn toolbar_ui(wb: &mut Workbench, ui: &mut egui::Ui) {
    ui.horizontal_wrapped(|ui| {
        ui.label("View:");
        for preset in CameraPreset::ALL {
            let name = match preset {
                CameraPreset::Front => "Front",
                CameraPreset::Side => "Side",
                CameraPreset::Back => "Back",
                CameraPreset::Top => "Top",
            };
            if ui
                .selectable_label(wb.viewport.preset == preset, name)
                .on_hover_text("camera preset; the wheel zooms, drag to orbit, right-drag to pan")
                .clicked()
            {
                wb.viewport.preset = preset;
                wb.viewport.needs_fit = true;
            }
        }
        ui.separator();
        ui.label("Colour:");
        ui.selectable_value(&mut wb.view.color, ColorChoice::Activity, "Activity");
        ui.selectable_value(&mut wb.view.color, ColorChoice::Strength, "F_cem/F_max");
        ui.separator();
        ui.selectable_value(&mut wb.view.runs, RunsShown::Fatigued, "Fatigued");
        ui.selectable_value(&mut wb.view.runs, RunsShown::Control, "Control");
        ui.selectable_value(&mut wb.view.runs, RunsShown::SideBySide, "Side by side");
        ui.separator();
        ui.checkbox(&mut wb.view.show_load, "Load");
    });
}

/// Draws the viewport into the rest of `ui`.
pub fn viewport_ui(wb: &mut Workbench, ui: &mut egui::Ui) {
    toolbar_ui(wb, ui);
    update_scenes(wb);
    let rect = ui.available_rect_before_wrap();
    let response = ui.allocate_rect(rect, Sense::click_and_drag());
    let ppp = ui.ctx().pixels_per_point();
    let scenes: Vec<(RunKind, Scene)> = wb
        .viewport
        .cache
        .as_ref()
        .map(|(_, s)| s.clone())
        .unwrap_or_default();
    ui.painter()
        .rect_filled(rect, 0.0, Color32::from_rgb(226, 230, 236));
    if scenes.is_empty() || rect.width() < 8.0 || rect.height() < 8.0 {
        ui.painter().text(
            rect.center(),
            egui::Align2::CENTER_CENTER,
            "nothing recorded yet: press Step or Run",
            egui::FontId::proportional(16.0),
            Color32::DARK_GRAY,
        );
        return;
    }
    let n = scenes.len();
    let gap = if n > 1 { 4.0 } else { 0.0 };
    // The legend gets a strip of its own where there is room, so it never
    // hides the model.
    let strip = if rect.width() > 2.5 * LEGEND_STRIP_W {
        LEGEND_STRIP_W
    } else {
        0.0
    };
    let pane_w = (rect.width() - strip - gap * (n as f32 - 1.0)) / n as f32;
    let pane_rects: Vec<Rect> = (0..n)
        .map(|k| {
            Rect::from_min_size(
                rect.min + Vec2::new(k as f32 * (pane_w + gap), 0.0),
                Vec2::new(pane_w, rect.height()),
            )
        })
        .collect();
    let aspect = pane_w / rect.height();
    if wb.viewport.needs_fit {
        let mut bounds = crate::scene::Bounds::EMPTY;
        for (_, s) in &scenes {
            let b = fit_bounds(s);
            bounds.include(b.min);
            bounds.include(b.max);
        }
        wb.viewport.camera =
            OrbitCamera::from_preset_in(wb.viewport.preset, &bounds, aspect, scenes[0].1.frame);
        wb.viewport.needs_fit = false;
        wb.viewport.model_name = wb.config.model.clone();
    }
    // The model's up and front (a restored session's camera has none).
    wb.viewport.camera.frame = scenes[0].1.frame;
    handle_camera_input(wb, ui, &response, rect);

    // Picking against the pane under the cursor.
    let mut hovered = None;
    if let Some(pos) = response.hover_pos() {
        for (k, pr) in pane_rects.iter().enumerate() {
            if pr.contains(pos) {
                let size = GVec2::new(pr.width(), pr.height());
                let vp = wb.viewport.camera.view_proj(aspect);
                let local = GVec2::new(pos.x - pr.min.x, pos.y - pr.min.y);
                hovered = pick_muscle(&scenes[k].1, &vp, size, local, PICK_RADIUS_PX)
                    .map(|p| (p.muscle, scenes[k].0));
            }
        }
    }
    wb.viewport.hovered = hovered.map(|(m, _)| m);
    if response.clicked() {
        wb.select_muscle(hovered.map(|(m, _)| m));
    }

    wb.viewport.panes.clear();
    wb.viewport.requests.clear();
    for (k, pr) in pane_rects.iter().enumerate() {
        let size_px = [
            (pr.width() * ppp).round().max(1.0) as u32,
            (pr.height() * ppp).round().max(1.0) as u32,
        ];
        wb.viewport.requests.push(PaneRequest {
            slot: k,
            size_px,
            scene: scenes[k].1.clone(),
            camera: wb.viewport.camera,
        });
        wb.viewport.panes.push(PaneView {
            rect: *pr,
            scene_index: k,
        });
        let texture = wb
            .viewport
            .textures
            .get(k)
            .copied()
            .unwrap_or(egui::TextureId::Managed(0));
        ui.painter().image(
            texture,
            *pr,
            Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0)),
            Color32::WHITE,
        );
        if n > 1 {
            let title = match scenes[k].0 {
                RunKind::Fatigued => "Fatigued run",
                RunKind::Control => "Control run (no fatigue)",
            };
            ui.painter().text(
                pr.left_top() + Vec2::new(8.0, 6.0),
                egui::Align2::LEFT_TOP,
                title,
                egui::FontId::proportional(14.0),
                Color32::from_rgb(40, 46, 56),
            );
        }
    }
    if let Some(t) = wb.shown_time_s() {
        ui.painter().text(
            rect.left_bottom() + Vec2::new(8.0, -6.0),
            egui::Align2::LEFT_BOTTOM,
            format!("t = {t:.2} s"),
            egui::FontId::monospace(13.0),
            Color32::from_rgb(40, 46, 56),
        );
    }
    legend_ui(ui, rect, &Legend::for_mode(wb.view.color.mode()));
    if let (Some((muscle, run)), Some(pos)) = (hovered, response.hover_pos()) {
        tooltip_ui(wb, ui, pos, muscle, run);
    }
}

fn handle_camera_input(wb: &mut Workbench, ui: &egui::Ui, response: &egui::Response, rect: Rect) {
    let cam = &mut wb.viewport.camera;
    let delta = response.drag_delta();
    let shift = ui.input(|i| i.modifiers.shift);
    let pan = response.dragged_by(egui::PointerButton::Secondary)
        || response.dragged_by(egui::PointerButton::Middle)
        || (shift && response.dragged_by(egui::PointerButton::Primary));
    if pan {
        let h = rect.height().max(1.0);
        let k = 2.0 * (0.5 * cam.fov_y_rad).tan() / h;
        cam.pan(-delta.x * k, delta.y * k);
    } else if response.dragged_by(egui::PointerButton::Primary) {
        cam.orbit(delta.x * 0.008, delta.y * 0.008);
    }
    if response.hovered() {
        let (scroll, zoom) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
        if scroll != 0.0 {
            cam.zoom((-scroll * 0.002).exp());
        }
        if zoom != 1.0 {
            cam.zoom(1.0 / zoom);
        }
    }
}

/// The colour bar of the current mode, top right of the viewport.
fn legend_ui(ui: &egui::Ui, viewport: Rect, legend: &Legend) {
    let bar = Vec2::new(16.0, (viewport.height() - 90.0).clamp(40.0, 150.0));
    let panel = Rect::from_min_size(
        Pos2::new(
            viewport.right() - LEGEND_STRIP_W + 8.0,
            viewport.top() + 10.0,
        ),
        Vec2::new(LEGEND_STRIP_W - 14.0, bar.y + 58.0),
    );
    if panel.left() < viewport.left() + 10.0 {
        return;
    }
    let painter = ui.painter();
    painter.rect(
        panel,
        4.0,
        Color32::from_white_alpha(215),
        Stroke::new(1.0, Color32::from_gray(150)),
        egui::StrokeKind::Inside,
    );
    let text = Color32::from_rgb(34, 40, 49);
    painter.text(
        panel.left_top() + Vec2::new(8.0, 6.0),
        egui::Align2::LEFT_TOP,
        &legend.title,
        egui::FontId::proportional(12.0),
        text,
    );
    let mut bar_top = panel.top() + 26.0;
    if let Some(c) = legend.overload_color {
        let sw = Rect::from_min_size(
            Pos2::new(panel.left() + 10.0, bar_top),
            Vec2::new(bar.x, 10.0),
        );
        painter.rect_filled(sw, 0.0, to_color32(c));
        painter.text(
            sw.right_center() + Vec2::new(6.0, 0.0),
            egui::Align2::LEFT_CENTER,
            format!("> {:.2}", legend.max),
            egui::FontId::proportional(11.0),
            text,
        );
        bar_top += 16.0;
    }
    let bar_rect = Rect::from_min_size(
        Pos2::new(panel.left() + 10.0, bar_top),
        Vec2::new(bar.x, panel.bottom() - 10.0 - bar_top),
    );
    let mut mesh = egui::Mesh::default();
    let steps = 32;
    for k in 0..=steps {
        let t = k as f32 / steps as f32;
        let y = bar_rect.bottom() - t * bar_rect.height();
        let c = to_color32(legend.colormap.sample(t));
        mesh.colored_vertex(Pos2::new(bar_rect.left(), y), c);
        mesh.colored_vertex(Pos2::new(bar_rect.right(), y), c);
        if k > 0 {
            let i = 2 * k as u32;
            mesh.add_triangle(i - 2, i - 1, i);
            mesh.add_triangle(i - 1, i + 1, i);
        }
    }
    painter.add(egui::Shape::mesh(mesh));
    painter.rect_stroke(
        bar_rect,
        0.0,
        Stroke::new(1.0, Color32::from_gray(120)),
        egui::StrokeKind::Outside,
    );
    let (ticks, decimals) = legend::ticks(legend.min, legend.max);
    for v in ticks {
        let t = (v - legend.min) / (legend.max - legend.min);
        let y = bar_rect.bottom() - t * bar_rect.height();
        painter.line_segment(
            [
                Pos2::new(bar_rect.right(), y),
                Pos2::new(bar_rect.right() + 4.0, y),
            ],
            Stroke::new(1.0, text),
        );
        painter.text(
            Pos2::new(bar_rect.right() + 7.0, y),
            egui::Align2::LEFT_CENTER,
            format!("{v:.decimals$}"),
            egui::FontId::proportional(11.0),
            text,
        );
    }
}

pub(crate) fn to_color32(c: [f32; 4]) -> Color32 {
    let b = |x: f32| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
    Color32::from_rgba_unmultiplied(b(c[0]), b(c[1]), b(c[2]), b(c[3]))
}

/// Name, region and values of the muscle under the cursor.
fn tooltip_ui(wb: &Workbench, ui: &egui::Ui, pos: Pos2, muscle: usize, run: RunKind) {
    let h = wb.history();
    let Some(rec) = wb.shown_record() else {
        return;
    };
    let r = match run {
        RunKind::Fatigued => &rec.fatigued,
        RunKind::Control => &rec.control,
    };
    let (Some(name), Some(region), Some(f), Some(a), Some(fc), Some(fm)) = (
        h.muscle_names.get(muscle),
        h.muscle_regions.get(muscle),
        r.force_n.get(muscle),
        r.activity.get(muscle),
        r.f_cem_n.get(muscle),
        h.f_max_n.get(muscle),
    ) else {
        return;
    };
    egui::Area::new(egui::Id::unique("muscle_tooltip"))
        .order(egui::Order::Tooltip)
        .fixed_pos(pos + Vec2::new(14.0, 14.0))
        .interactable(false)
        .show(ui.ctx(), |ui| {
            egui::Frame::popup(ui.style()).show(ui, |ui| {
                ui.strong(name);
                egui::Grid::new("tooltip_grid")
                    .num_columns(2)
                    .show(ui, |ui| {
                        ui.label("region");
                        ui.label(region);
                        ui.end_row();
                        ui.label("force");
                        ui.label(format!("{f:.1} N"));
                        ui.end_row();
                        ui.label("activity");
                        ui.label(format!("{a:.3}"));
                        ui.end_row();
                        ui.label("F_cem/F_max");
                        ui.label(format!("{:.3}", fc / fm));
                        ui.end_row();
                        ui.label("run");
                        ui.label(match run {
                            RunKind::Fatigued => "fatigued",
                            RunKind::Control => "control",
                        });
                        ui.end_row();
                    });
            });
        });
}
