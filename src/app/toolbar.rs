//! The toolbar: the File menu (session, exports, screenshots), panel
//! toggles, stepping, speed, reset and the scrubber.

use std::path::PathBuf;

use egui::RichText;

use super::frame::{Action, FrameCtx, Panel, ScreenshotKind};
use super::playback::{Speed, SPEED_RANGE};

/// File names in the File menu.
#[derive(Debug, Clone, PartialEq)]
pub struct FilePaths {
    /// Session file for save and load.
    pub session: String,
    /// CSV export.
    pub csv: String,
    /// JSON export.
    pub json: String,
    /// Screenshot PNG.
    pub screenshot: String,
}

impl Default for FilePaths {
    fn default() -> Self {
        Self {
            session: "session.json".into(),
            csv: "history.csv".into(),
            json: "history.json".into(),
            screenshot: "workbench.png".into(),
        }
    }
}

/// The toolbar's state: the File menu's names and the N of "Step ×N".
#[derive(Debug, Clone, PartialEq)]
pub struct ToolbarPanel {
    /// File names typed in the File menu.
    pub files: FilePaths,
    /// Steps taken by "Step ×N".
    pub step_n: usize,
}

impl Default for ToolbarPanel {
    fn default() -> Self {
        Self {
            files: FilePaths::default(),
            step_n: 100,
        }
    }
}

fn path_of(text: &str) -> PathBuf {
    PathBuf::from(text.trim())
}

impl ToolbarPanel {
    fn file_menu(&mut self, ui: &mut egui::Ui, actions: &mut Vec<Action>) {
        let files = &mut self.files;
        ui.menu_button("File", |ui| {
            ui.set_min_width(320.0);
            ui.label("Session (set-up, view and history)");
            ui.text_edit_singleline(&mut files.session);
            ui.horizontal(|ui| {
                if ui.button("Save session").clicked() {
                    actions.push(Action::SaveSession(path_of(&files.session)));
                }
                if ui.button("Load session").clicked() {
                    actions.push(Action::LoadSession(path_of(&files.session)));
                }
            });
            ui.separator();
            ui.label("Results");
            ui.horizontal(|ui| {
                ui.text_edit_singleline(&mut files.csv);
                if ui.button("Export CSV").clicked() {
                    actions.push(Action::ExportHistory(path_of(&files.csv)));
                }
            });
            ui.horizontal(|ui| {
                ui.text_edit_singleline(&mut files.json);
                if ui.button("Export JSON").clicked() {
                    actions.push(Action::ExportHistory(path_of(&files.json)));
                }
            });
            ui.separator();
            ui.label("Screenshot (PNG)");
            ui.text_edit_singleline(&mut files.screenshot);
            ui.horizontal(|ui| {
                if ui.button("Whole window").clicked() {
                    let p = path_of(&files.screenshot);
                    actions.push(Action::Screenshot(ScreenshotKind::WholeUi, p));
                    ui.close();
                }
                if ui.button("3D view").clicked() {
                    let p = path_of(&files.screenshot);
                    actions.push(Action::Screenshot(ScreenshotKind::Viewport, p));
                    ui.close();
                }
            });
        });
    }

    fn buttons(&mut self, ctx: &FrameCtx<'_>, ui: &mut egui::Ui, actions: &mut Vec<Action>) {
        ui.label(RichText::new("myofatigue").strong().size(16.0));
        self.file_menu(ui, actions);
        let mut setup = ctx.view.show_setup;
        if ui.toggle_value(&mut setup, "Set-up").changed() {
            actions.push(Action::ShowSetup(setup));
        }
        let mut inspect = ctx.view.inspect_shown(ui.ctx().content_rect().width());
        if ui.toggle_value(&mut inspect, "Inspect").changed() {
            actions.push(Action::ShowInspect(inspect));
        }
        ui.separator();
        if ui
            .button("Step")
            .on_hover_text("one time step (→)")
            .clicked()
        {
            actions.push(Action::Step(1));
        }
        let n = self.step_n;
        if ui.button(format!("Step ×{n}")).clicked() {
            actions.push(Action::Step(n));
        }
        ui.add(egui::DragValue::new(&mut self.step_n).range(1..=100_000))
            .on_hover_text("steps taken by Step ×N");
        let running = ctx.playback.running;
        let label = if running { "Pause" } else { "Run" };
        if ui
            .button(label)
            .on_hover_text("run or pause (space)")
            .clicked()
        {
            actions.push(Action::SetRunning(!running));
        }
        let mut speed = ctx.playback.speed;
        let mut max = matches!(speed, Speed::AsFastAsPossible);
        if ui.available_width() < 420.0 {
            ui.spacing_mut().slider_width = 60.0;
        }
        if let Speed::Factor { factor } = &mut speed {
            ui.add(
                egui::Slider::new(factor, SPEED_RANGE.0..=SPEED_RANGE.1)
                    .logarithmic(true)
                    .suffix("×")
                    .max_decimals(1),
            )
            .on_hover_text("speed: simulated seconds per second of wall-clock time");
        }
        if ui
            .checkbox(&mut max, "max")
            .on_hover_text("as fast as possible")
            .changed()
        {
            speed = if max {
                Speed::AsFastAsPossible
            } else {
                Speed::default()
            };
        }
        if speed != ctx.playback.speed {
            actions.push(Action::SetSpeed(speed));
        }
        if ui
            .button("Reset")
            .on_hover_text("back to t = 0 (R)")
            .clicked()
        {
            actions.push(Action::Reset);
        }
    }
}

/// The scrubber: the shown instant, replay slider, "Live" and the count.
fn scrubber(ctx: &FrameCtx<'_>, ui: &mut egui::Ui, actions: &mut Vec<Action>) {
    let h = ctx.history;
    let t_last = h.last().map_or(0.0, |r| r.t_s);
    let duration = ctx.config.protocol.duration_s;
    let mut t = ctx.view.scrub_time_s.unwrap_or(t_last);
    ui.label(RichText::new(format!("t = {t:7.2} s of {duration:.1} s")).monospace());
    let width = (ui.available_width() - 200.0).max(80.0);
    ui.spacing_mut().slider_width = width;
    let slider = ui.add_enabled(
        t_last > 0.0,
        egui::Slider::new(&mut t, 0.0..=t_last.max(1e-9))
            .show_value(false)
            .text("replay"),
    );
    if slider.changed() {
        actions.push(Action::Scrub(Some(t)));
    }
    let live = ctx.view.scrub_time_s.is_none();
    if ui
        .selectable_label(live, "Live")
        .on_hover_text("follow the newest step")
        .clicked()
    {
        actions.push(Action::Scrub(None));
    }
    ui.weak(format!("{} steps", h.len()));
}

impl Panel for ToolbarPanel {
    fn ui(&mut self, ctx: &FrameCtx<'_>, ui: &mut egui::Ui) -> Vec<Action> {
        let mut actions = Vec::new();
        ui.horizontal_wrapped(|ui| self.buttons(ctx, ui, &mut actions));
        ui.horizontal(|ui| scrubber(ctx, ui, &mut actions));
        actions
    }
}
