//! One frame of the workbench: the toolbar (stepping, speed, scrubber,
//! File menu), the set-up panel on the left, the inspection panel on the
//! right, the plots / comparison / EMG tabs below and the 3D viewport in
//! the middle; keyboard shortcuts (space run/pause, right arrow step, R
//! reset) when no text field has the keyboard.

use std::path::PathBuf;

use egui::{Color32, Key, RichText};

use super::compare::compare_ui;
use super::emg_view::emg_ui;
use super::inspect_panel::inspect_ui;
use super::playback::{Speed, SPEED_RANGE};
use super::plots::plots_ui;
use super::setup_panel::setup_ui;
use super::view::Tab;
use super::viewport::viewport_ui;
use super::workbench::{CloseRequest, NoticeKind, ScreenshotKind, Workbench};
use crate::fatigue::{FatigueModelKind, StudyParams};

fn shortcuts(wb: &mut Workbench, ctx: &egui::Context) {
    if ctx.egui_wants_keyboard_input() {
        return;
    }
    let (space, right, reset) = ctx.input_mut(|i| {
        (
            i.consume_key(egui::Modifiers::NONE, Key::Space),
            i.consume_key(egui::Modifiers::NONE, Key::ArrowRight),
            i.consume_key(egui::Modifiers::NONE, Key::R),
        )
    });
    if space {
        let run = !wb.is_running();
        wb.set_running(run);
    }
    if right {
        wb.playback.pending_steps += 1;
        wb.view.scrub_time_s = None;
    }
    if reset {
        wb.reset();
    }
}

fn file_menu(wb: &mut Workbench, ui: &mut egui::Ui) {
    ui.menu_button("File", |ui| {
        ui.set_min_width(320.0);
        ui.label("Session (set-up, view and history)");
        ui.text_edit_singleline(&mut wb.files.session);
        ui.horizontal(|ui| {
            if ui.button("Save session").clicked() {
                let p = PathBuf::from(wb.files.session.trim());
                let _ = wb.save_session(&p);
            }
            if ui.button("Load session").clicked() {
                let p = PathBuf::from(wb.files.session.trim());
                let _ = wb.load_session(&p);
            }
        });
        ui.separator();
        ui.label("Results");
        ui.horizontal(|ui| {
            ui.text_edit_singleline(&mut wb.files.csv);
            if ui.button("Export CSV").clicked() {
                let p = PathBuf::from(wb.files.csv.trim());
                let _ = wb.export_history(&p);
            }
        });
        ui.horizontal(|ui| {
            ui.text_edit_singleline(&mut wb.files.json);
            if ui.button("Export JSON").clicked() {
                let p = PathBuf::from(wb.files.json.trim());
                let _ = wb.export_history(&p);
            }
        });
        ui.separator();
        ui.label("Screenshot (PNG)");
        ui.text_edit_singleline(&mut wb.files.screenshot);
        ui.horizontal(|ui| {
            if ui.button("Whole window").clicked() {
                let p = PathBuf::from(wb.files.screenshot.trim());
                wb.request_screenshot(ScreenshotKind::WholeUi, p);
                ui.close();
            }
            if ui.button("3D view").clicked() {
                let p = PathBuf::from(wb.files.screenshot.trim());
                wb.request_screenshot(ScreenshotKind::Viewport, p);
                ui.close();
            }
        });
    });
}

/// Width [points] from which the inspection panel shows by default.
pub const INSPECT_AUTO_WIDTH: f32 = 1200.0;

fn toolbar_ui(wb: &mut Workbench, ui: &mut egui::Ui, inspect_shown: bool) {
    ui.horizontal_wrapped(|ui| {
        ui.label(RichText::new("myofatigue").strong().size(16.0));
        file_menu(wb, ui);
        ui.toggle_value(&mut wb.view.show_setup, "Set-up");
        let mut inspect = inspect_shown;
        if ui.toggle_value(&mut inspect, "Inspect").changed() {
            wb.view.show_inspect = Some(inspect);
        }
        ui.separator();
        if ui
            .button("Step")
            .on_hover_text("one time step (→)")
            .clicked()
        {
            wb.playback.pending_steps += 1;
            wb.view.scrub_time_s = None;
        }
        let n = wb.playback.step_n;
        if ui.button(format!("Step ×{n}")).clicked() {
            wb.playback.pending_steps += n;
            wb.view.scrub_time_s = None;
        }
        ui.add(egui::DragValue::new(&mut wb.playback.step_n).range(1..=100_000))
            .on_hover_text("steps taken by Step ×N");
        let running = wb.is_running();
        let label = if running { "Pause" } else { "Run" };
        if ui
            .button(label)
            .on_hover_text("run or pause (space)")
            .clicked()
        {
            wb.set_running(!running);
        }
        let mut max = matches!(wb.playback.speed, Speed::AsFastAsPossible);
        if ui.available_width() < 420.0 {
            ui.spacing_mut().slider_width = 60.0;
        }
        if let Speed::Factor { factor } = &mut wb.playback.speed {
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
            wb.playback.speed = if max {
                Speed::AsFastAsPossible
            } else {
                Speed::default()
            };
        }
        if ui
            .button("Reset")
            .on_hover_text("back to t = 0 (R)")
            .clicked()
        {
            wb.reset();
        }
    });
    ui.horizontal(|ui| {
        let h = wb.history();
        let t_last = h.last().map_or(0.0, |r| r.t_s);
        let duration = wb.config.protocol.duration_s;
        let mut t = wb.view.scrub_time_s.unwrap_or(t_last);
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
            wb.view.scrub_time_s = Some(t);
            wb.playback.running = false;
        }
        let live = wb.view.scrub_time_s.is_none();
        if ui
            .selectable_label(live, "Live")
            .on_hover_text("follow the newest step")
            .clicked()
        {
            wb.view.scrub_time_s = None;
        }
        let steps = wb.history().len();
        ui.weak(format!("{steps} steps"));
    });
}

fn status_ui(wb: &mut Workbench, ui: &mut egui::Ui) {
    ui.horizontal(|ui| {
        if let Some(n) = wb.notice.clone() {
            let color = match n.kind {
                NoticeKind::Info => Color32::from_rgb(30, 100, 40),
                NoticeKind::Error => Color32::from_rgb(190, 30, 30),
            };
            let prefix = match n.kind {
                NoticeKind::Info => "",
                NoticeKind::Error => "Error: ",
            };
            ui.colored_label(color, format!("{prefix}{}", n.text));
            if ui.small_button("×").clicked() {
                wb.notice = None;
            }
        } else if wb.replay.is_some() {
            ui.label("restoring the session: re-simulating the saved steps…");
        } else {
            ui.weak(format!(
                "model {}, {} fatigue, dt = {} s",
                wb.sim.model().name,
                wb.config.fatigue.name(),
                wb.config.dt_s
            ));
        }
        ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
            if !wb.adapter.is_empty() {
                ui.weak(&wb.adapter);
            }
        });
    });
}

fn lower_ui(wb: &mut Workbench, ui: &mut egui::Ui) {
    ui.horizontal(|ui| {
        ui.selectable_value(&mut wb.view.tab, Tab::Plots, "Plots");
        ui.selectable_value(&mut wb.view.tab, Tab::Compare, "Compare fatigue models");
        ui.selectable_value(&mut wb.view.tab, Tab::Emg, "EMG");
    });
    ui.separator();
    match wb.view.tab {
        Tab::Plots => plots_ui(wb, ui),
        Tab::Compare => {
            let selected = wb
                .selected
                .and_then(|i| wb.history().muscle_names.get(i).cloned());
            let config = wb.config.clone();
            compare_ui(&mut wb.compare, &config, selected.as_deref(), ui);
        }
        Tab::Emg => {
            if let Some(a) = emg_ui(&mut wb.emg, ui) {
                let mut config = wb.config.clone();
                match &mut config.fatigue {
                    FatigueModelKind::Study(p) => p.rate_override = Some(a),
                    other => {
                        *other = FatigueModelKind::Study(StudyParams {
                            rate_override: Some(a),
                            ..StudyParams::default()
                        })
                    }
                }
                match wb.apply_config(config) {
                    Ok(()) => wb.info(format!(
                        "the study model now uses a = {a:.6} for every muscle (reset)"
                    )),
                    Err(e) => wb.error(format!("cannot apply a = {a}: {}", crate::error_chain(&e))),
                }
            }
        }
    }
}

impl Workbench {
    /// Draws one frame of the workbench into `ui` (the whole window) and
    /// steps the simulation by this frame's share.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        shortcuts(self, &ctx);
        self.advance_frame();
        if self.playback.running || self.playback.pending_steps > 0 || self.compare.is_working() {
            ctx.request_repaint();
        }
        let size = ctx.content_rect().size();
        let inspect_shown = self
            .view
            .show_inspect
            .unwrap_or(size.x >= INSPECT_AUTO_WIDTH);
        egui::Panel::top("toolbar").show(ui, |ui| {
            ui.add_space(2.0);
            toolbar_ui(self, ui, inspect_shown);
            ui.add_space(2.0);
        });
        egui::Panel::bottom("status").show(ui, |ui| status_ui(self, ui));
        if self.view.show_setup {
            egui::Panel::left("setup")
                .default_size((size.x * 0.2).clamp(240.0, 330.0))
                .show(ui, |ui| {
                    egui::ScrollArea::vertical()
                        .id_salt("setup_scroll")
                        .show(ui, |ui| setup_ui(self, ui));
                });
        }
        if inspect_shown {
            egui::Panel::right("inspect")
                .default_size((size.x * 0.17).clamp(200.0, 300.0))
                .show(ui, |ui| inspect_ui(self, ui));
        }
        egui::Panel::bottom("lower")
            .resizable(true)
            .default_size((size.y * 0.4).clamp(140.0, 520.0))
            .show(ui, |ui| lower_ui(self, ui));
        egui::CentralPanel::default().show(ui, |ui| viewport_ui(self, ui));
        if self.close == CloseRequest::Asking {
            close_dialog(self, &ctx);
        }
    }
}

/// Asked when the window is closed with unsaved work: save the session
/// and quit, quit without saving, or stay (also Escape or a click outside).
fn close_dialog(wb: &mut Workbench, ctx: &egui::Context) {
    let steps = wb.history().len().saturating_sub(1);
    let response = egui::Modal::new(egui::Id::unique("close_dialog")).show(ctx, |ui| {
        ui.heading("Quit the workbench?");
        ui.label(format!(
            "The simulation ({steps} steps, t = {:.2} s) is not saved.",
            wb.history().last().map_or(0.0, |r| r.t_s)
        ));
        ui.horizontal(|ui| {
            ui.label("session file");
            ui.text_edit_singleline(&mut wb.files.session);
        });
        ui.horizontal(|ui| {
            if ui.button("Save and quit").clicked() {
                let path = PathBuf::from(wb.files.session.trim());
                if wb.save_session(&path).is_ok() {
                    wb.close = CloseRequest::Confirmed;
                }
            }
            if ui.button("Quit without saving").clicked() {
                wb.close = CloseRequest::Confirmed;
            }
            if ui.button("Cancel").clicked() {
                wb.close = CloseRequest::None;
            }
        });
        if let Some(n) = wb.notice().filter(|n| n.kind == NoticeKind::Error) {
            ui.colored_label(egui::Color32::from_rgb(190, 30, 30), &n.text);
        }
    });
    if response.should_close() && wb.close == CloseRequest::Asking {
        wb.close = CloseRequest::None;
    }
}
