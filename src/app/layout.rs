//! One frame of the workbench: the toolbar, the set-up panel on the left,
//! the inspection panel on the right, the plots / comparison / EMG tabs
//! below and the 3D viewport in the middle; the status line, the dialog
//! asked on closing with unsaved work, and keyboard shortcuts (space
//! run/pause, right arrow step, R reset) when no text field has the
//! keyboard. Every panel draws from the same [`FrameCtx`]; the actions they
//! return are applied after the last one is drawn.

use egui::{Color32, Key};

use super::frame::{Action, CloseRequest, FrameCtx, NoticeKind, Panel};
use super::view::Tab;
use super::widgets::{error_label, ERROR_COLOR};
use super::workbench::Workbench;

fn shortcuts(ctx: &FrameCtx<'_>, egui_ctx: &egui::Context) -> Vec<Action> {
    if egui_ctx.egui_wants_keyboard_input() {
        return Vec::new();
    }
    let (space, right, reset) = egui_ctx.input_mut(|i| {
        (
            i.consume_key(egui::Modifiers::NONE, Key::Space),
            i.consume_key(egui::Modifiers::NONE, Key::ArrowRight),
            i.consume_key(egui::Modifiers::NONE, Key::R),
        )
    });
    let mut actions = Vec::new();
    if space {
        actions.push(Action::SetRunning(!ctx.playback.running));
    }
    if right {
        actions.push(Action::Step(1));
    }
    if reset {
        actions.push(Action::Reset);
    }
    actions
}

/// The status line: the newest message, else what is running.
fn status_ui(ctx: &FrameCtx<'_>, ui: &mut egui::Ui) -> Vec<Action> {
    let mut actions = Vec::new();
    ui.horizontal(|ui| {
        if let Some(n) = ctx.notice {
            let (color, prefix) = match n.kind {
                NoticeKind::Info => (Color32::from_rgb(30, 100, 40), ""),
                NoticeKind::Error => (ERROR_COLOR, "Error: "),
            };
            ui.colored_label(color, format!("{prefix}{}", n.text));
            if ui.small_button("×").clicked() {
                actions.push(Action::DismissNotice);
            }
        } else if ctx.restoring {
            ui.label("restoring the session: re-simulating the saved steps…");
        } else {
            ui.weak(format!(
                "model {}, {} fatigue, dt = {} s",
                ctx.model.name,
                ctx.config.fatigue.name(),
                ctx.config.dt_s
            ));
        }
        ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
            if !ctx.adapter.is_empty() {
                ui.weak(ctx.adapter);
            }
        });
    });
    actions
}

/// The lower panel's tab bar.
fn tabs_ui(ctx: &FrameCtx<'_>, ui: &mut egui::Ui) -> Vec<Action> {
    let mut tab = ctx.view.tab;
    ui.horizontal(|ui| {
        ui.selectable_value(&mut tab, Tab::Plots, "Plots");
        ui.selectable_value(&mut tab, Tab::Compare, "Compare fatigue models");
        ui.selectable_value(&mut tab, Tab::Emg, "EMG");
        ui.selectable_value(&mut tab, Tab::Cohort, "Cohort");
    });
    ui.separator();
    if tab == ctx.view.tab {
        Vec::new()
    } else {
        vec![Action::SetTab(tab)]
    }
}

impl Workbench {
    /// Draws one frame of the workbench into `ui` (the whole window), steps
    /// the simulation by this frame's share and applies what the panels
    /// asked for.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let egui_ctx = ui.ctx().clone();
        let early = shortcuts(&self.core.frame(), &egui_ctx);
        for action in early {
            self.apply(action);
        }
        self.advance_frame();
        if self.is_busy() {
            egui_ctx.request_repaint();
        }
        let actions = self.panels_ui(ui);
        for action in actions {
            self.apply(action);
        }
    }

    /// Draws every panel from one frame context and collects their actions.
    fn panels_ui(&mut self, ui: &mut egui::Ui) -> Vec<Action> {
        let size = ui.ctx().content_rect().size();
        let ctx = self.core.frame();
        let mut actions = Vec::new();
        let toolbar = &mut self.toolbar;
        egui::Panel::top("toolbar").show(ui, |ui| {
            ui.add_space(2.0);
            actions.extend(toolbar.ui(&ctx, ui));
            ui.add_space(2.0);
        });
        egui::Panel::bottom("status").show(ui, |ui| actions.extend(status_ui(&ctx, ui)));
        if ctx.view.show_setup {
            let setup = &mut self.setup;
            egui::Panel::left("setup")
                .default_size((size.x * 0.2).clamp(240.0, 330.0))
                .show(ui, |ui| {
                    egui::ScrollArea::vertical()
                        .id_salt("setup_scroll")
                        .show(ui, |ui| actions.extend(setup.ui(&ctx, ui)));
                });
        }
        if ctx.view.inspect_shown(size.x) {
            let inspect = &mut self.inspect;
            egui::Panel::right("inspect")
                .default_size((size.x * 0.17).clamp(200.0, 300.0))
                .show(ui, |ui| actions.extend(inspect.ui(&ctx, ui)));
        }
        let lower: &mut dyn Panel = match ctx.view.tab {
            Tab::Plots => &mut self.plots,
            Tab::Compare => &mut self.compare,
            Tab::Emg => &mut self.emg,
            Tab::Cohort => &mut self.cohort,
        };
        egui::Panel::bottom("lower")
            .resizable(true)
            .default_size((size.y * 0.4).clamp(140.0, 520.0))
            .show(ui, |ui| {
                actions.extend(tabs_ui(&ctx, ui));
                actions.extend(lower.ui(&ctx, ui));
            });
        let viewport = &mut self.viewport;
        egui::CentralPanel::default().show(ui, |ui| actions.extend(viewport.ui(&ctx, ui)));
        if self.close_request() == CloseRequest::Asking {
            actions.extend(close_dialog(
                &ctx,
                &mut self.toolbar.files.session,
                ui.ctx(),
            ));
        }
        actions
    }
}

/// Asked when the window is closed with unsaved work: save the session
/// and quit, quit without saving, or stay (also Escape or a click outside).
fn close_dialog(
    ctx: &FrameCtx<'_>,
    session_path: &mut String,
    egui_ctx: &egui::Context,
) -> Vec<Action> {
    let mut actions = Vec::new();
    let steps = ctx.history.len().saturating_sub(1);
    let response = egui::Modal::new(egui::Id::unique("close_dialog")).show(egui_ctx, |ui| {
        ui.heading("Quit the workbench?");
        ui.label(format!(
            "The simulation ({steps} steps, t = {:.2} s) is not saved.",
            ctx.history.last().map_or(0.0, |r| r.t_s)
        ));
        ui.horizontal(|ui| {
            ui.label("session file");
            ui.text_edit_singleline(session_path);
        });
        ui.horizontal(|ui| {
            if ui.button("Save and quit").clicked() {
                actions.push(Action::SaveAndQuit(session_path.trim().into()));
            }
            if ui.button("Quit without saving").clicked() {
                actions.push(Action::SetClose(CloseRequest::Confirmed));
            }
            if ui.button("Cancel").clicked() {
                actions.push(Action::SetClose(CloseRequest::None));
            }
        });
        if let Some(n) = ctx.notice.filter(|n| n.kind == NoticeKind::Error) {
            error_label(ui, &n.text);
        }
    });
    if response.should_close() && actions.is_empty() {
        actions.push(Action::SetClose(CloseRequest::None));
    }
    actions
}
