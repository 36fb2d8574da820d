//! The 3D viewport: the renderer draws the scene of the shown instant into
//! an offscreen texture that egui shows as an image (one per pane when the
//! fatigued and control runs are side by side). Mouse: left drag orbits,
//! right or middle drag (or shift + left) pans, the wheel zooms; hovering a
//! muscle shows its values, clicking selects it.

use egui::{Color32, Pos2, Rect, Sense, Vec2};
use glam::Vec2 as GVec2;

use super::frame::{Action, FrameCtx, Panel};
use super::picking::{pick_muscle, PICK_RADIUS_PX};
use super::view::{ColorChoice, RunsShown};
use super::widgets::{colour_legend, LEGEND_STRIP_W};
use crate::render::{CameraPreset, OrbitCamera};
use crate::scene::{build_from_record, BuildOptions, Legend, Scene};
use crate::sim::RunKind;

/// A frame the host must render before painting the UI: `scene` from
/// `camera` into the pane texture `slot`, `size_px` pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct PaneRequest {
    /// Index into [`ViewportPanel::textures`].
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

/// The 3D viewport: camera, textures and caches.
pub struct ViewportPanel {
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

impl ViewportPanel {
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

    /// Turns the camera to a preset and fits the model on the next frame.
    pub fn set_preset(&mut self, preset: CameraPreset) {
        self.preset = preset;
        self.needs_fit = true;
    }

    /// The model the camera was last fitted to.
    pub(crate) fn fitted_model(&self) -> &str {
        &self.model_name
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

/// What the viewport's scenes are built with: the highlighted muscle and no
/// legend in the picture (egui draws it beside the panes).
fn scene_options(highlighted: Option<usize>) -> BuildOptions {
    BuildOptions {
        highlighted_muscle: highlighted,
        legend: false,
        ..BuildOptions::default()
    }
}

/// A camera of `preset` that shows every scene whole, force arrows
/// included (the load is part of what the picture explains).
fn fit_camera<'a>(
    preset: CameraPreset,
    scenes: impl IntoIterator<Item = &'a Scene>,
    aspect: f32,
) -> OrbitCamera {
    let mut bounds = crate::scene::Bounds::EMPTY;
    let mut frame = None;
    for s in scenes {
        let b = s.compute_bounds();
        bounds.include(b.min);
        bounds.include(b.max);
        frame.get_or_insert(s.frame);
    }
    // The model's up and front orient the presets.
    OrbitCamera::from_preset_in(preset, &bounds, aspect, frame.unwrap_or_default())
}

impl ViewportPanel {
    /// Rebuilds the cached scenes if what they show changed.
    fn update_scenes(&mut self, ctx: &FrameCtx<'_>, actions: &mut Vec<Action>) {
        let highlighted = ctx.selected.or(self.hovered);
        let key = SceneKey {
            generation: ctx.generation,
            history_len: ctx.history.len(),
            time_s: ctx.shown_time_s().unwrap_or(-1.0),
            color: ctx.view.color,
            runs: ctx.view.runs,
            highlighted,
            show_load: ctx.view.show_load,
        };
        if self.cache.as_ref().is_some_and(|(k, _)| *k == key) {
            return;
        }
        let Some(record) = ctx.shown else {
            self.cache = None;
            return;
        };
        let options = scene_options(highlighted);
        let load_nodes: &[usize] = if ctx.view.show_load {
            ctx.load_nodes
        } else {
            &[]
        };
        let mut scenes = Vec::new();
        for run in runs_of(ctx.view.runs) {
            match build_from_record(
                ctx.model,
                ctx.history,
                record,
                load_nodes,
                run,
                ctx.view.color.mode(),
                &options,
            ) {
                Ok(scene) => scenes.push((run, scene)),
                Err(e) => actions.push(Action::Error(format!(
                    "cannot draw the model: {}",
                    crate::error_chain(&e)
                ))),
            }
        }
        self.cache = Some((key, scenes));
    }

    /// The viewport's toolbar: camera presets, colours and runs.
    fn toolbar_ui(&mut self, ctx: &FrameCtx<'_>, ui: &mut egui::Ui, actions: &mut Vec<Action>) {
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
                    .selectable_label(self.preset == preset, name)
                    .on_hover_text(
                        "camera preset; the wheel zooms, drag to orbit, right-drag to pan",
                    )
                    .clicked()
                {
                    self.set_preset(preset);
                }
            }
            ui.separator();
            ui.label("Colour:");
            let mut color = ctx.view.color;
            ui.selectable_value(&mut color, ColorChoice::Activity, "Activity");
            ui.selectable_value(&mut color, ColorChoice::Strength, "F_cem/F_max");
            if color != ctx.view.color {
                actions.push(Action::SetColor(color));
            }
            ui.separator();
            let mut runs = ctx.view.runs;
            ui.selectable_value(&mut runs, RunsShown::Fatigued, "Fatigued");
            ui.selectable_value(&mut runs, RunsShown::Control, "Control");
            ui.selectable_value(&mut runs, RunsShown::SideBySide, "Side by side");
            if runs != ctx.view.runs {
                actions.push(Action::SetRuns(runs));
            }
            ui.separator();
            let mut show_load = ctx.view.show_load;
            if ui.checkbox(&mut show_load, "Load").changed() {
                actions.push(Action::SetShowLoad(show_load));
            }
        });
    }
}

impl Panel for ViewportPanel {
    /// Draws the viewport into the rest of `ui`.
    fn ui(&mut self, ctx: &FrameCtx<'_>, ui: &mut egui::Ui) -> Vec<Action> {
        let mut actions = Vec::new();
        self.toolbar_ui(ctx, ui, &mut actions);
        self.update_scenes(ctx, &mut actions);
        let rect = ui.available_rect_before_wrap();
        let response = ui.allocate_rect(rect, Sense::click_and_drag());
        let ppp = ui.ctx().pixels_per_point();
        let scenes: Vec<(RunKind, Scene)> = self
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
            return actions;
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
        if self.needs_fit {
            self.camera = fit_camera(self.preset, scenes.iter().map(|(_, s)| s), aspect);
            self.needs_fit = false;
            self.model_name = ctx.config.model.clone();
        }
        // The model's up and front (a restored session's camera has none).
        self.camera.frame = scenes[0].1.frame;
        handle_camera_input(&mut self.camera, ui, &response, rect);

        // Picking against the pane under the cursor.
        let mut hovered = None;
        if let Some(pos) = response.hover_pos() {
            for (k, pr) in pane_rects.iter().enumerate() {
                if pr.contains(pos) {
                    let size = GVec2::new(pr.width(), pr.height());
                    let vp = self.camera.view_proj(aspect);
                    let local = GVec2::new(pos.x - pr.min.x, pos.y - pr.min.y);
                    hovered = pick_muscle(&scenes[k].1, &vp, size, local, PICK_RADIUS_PX)
                        .map(|p| (p.muscle, scenes[k].0));
                }
            }
        }
        self.hovered = hovered.map(|(m, _)| m);
        if response.clicked() {
            actions.push(Action::Select(hovered.map(|(m, _)| m)));
        }

        self.panes.clear();
        self.requests.clear();
        for (k, pr) in pane_rects.iter().enumerate() {
            let size_px = [
                (pr.width() * ppp).round().max(1.0) as u32,
                (pr.height() * ppp).round().max(1.0) as u32,
            ];
            self.requests.push(PaneRequest {
                slot: k,
                size_px,
                scene: scenes[k].1.clone(),
                camera: self.camera,
            });
            self.panes.push(PaneView {
                rect: *pr,
                scene_index: k,
            });
            let texture = self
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
        if let Some(t) = ctx.shown_time_s() {
            ui.painter().text(
                rect.left_bottom() + Vec2::new(8.0, -6.0),
                egui::Align2::LEFT_BOTTOM,
                format!("t = {t:.2} s"),
                egui::FontId::monospace(13.0),
                Color32::from_rgb(40, 46, 56),
            );
        }
        colour_legend(ui, rect, &Legend::for_mode(ctx.view.color.mode()));
        if let (Some((muscle, run)), Some(pos)) = (hovered, response.hover_pos()) {
            tooltip_ui(ctx, ui, pos, muscle, run);
        }
        actions
    }
}

fn handle_camera_input(
    cam: &mut OrbitCamera,
    ui: &egui::Ui,
    response: &egui::Response,
    rect: Rect,
) {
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

/// Name, region and values of the muscle under the cursor.
fn tooltip_ui(ctx: &FrameCtx<'_>, ui: &egui::Ui, pos: Pos2, muscle: usize, run: RunKind) {
    let h = ctx.history;
    let Some(rec) = ctx.shown else {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::picking::project;
    use crate::scene::ColorMode;
    use crate::sim::trials::StudyTrial;
    use crate::sim::{SimConfig, Simulation};

    /// The load arrow (hand load of the elbow trial, pad load of the trunk
    /// trial) lies whole inside a pane fitted by each camera preset, in
    /// panes wide and narrow.
    #[test]
    fn the_load_arrow_fits_in_the_viewport_for_every_preset() {
        for config in [
            SimConfig::elbow_isometric(50.0, 20.0),
            StudyTrial::TrunkIsometric.config(0.01),
        ] {
            let mut sim = Simulation::new(config).expect("set-up");
            sim.step().expect("step");
            let h = sim.history();
            let record = h.last().expect("record");
            let scene = build_from_record(
                sim.model(),
                h,
                record,
                sim.load_nodes(),
                RunKind::Fatigued,
                ColorMode::Activity,
                &scene_options(None),
            )
            .expect("scene");
            assert!(
                !scene.arrows.is_empty(),
                "{}: no load arrow",
                sim.model().name
            );
            for aspect in [0.7_f32, 1.5, 2.4] {
                let size = GVec2::new(400.0 * aspect, 400.0);
                for preset in CameraPreset::ALL {
                    let camera = fit_camera(preset, [&scene], aspect);
                    let vp = camera.view_proj(aspect);
                    for a in &scene.arrows {
                        for end in [a.origin, a.origin + a.vector_world] {
                            let p = project(&vp, end, size).expect("in front of the camera");
                            assert!(
                                (0.0..=size.x).contains(&p.px.x)
                                    && (0.0..=size.y).contains(&p.px.y),
                                "{} {preset:?} aspect {aspect}: arrow end at {:?} outside {size:?}",
                                sim.model().name,
                                p.px
                            );
                        }
                    }
                }
            }
        }
    }
}
