//! The inspection panel: the selected muscle's values at the shown instant
//! against the control run, and a searchable list of every muscle (click to
//! select, tick to plot).

use egui::{Color32, RichText};

use super::frame::{Action, FrameCtx, Panel};

/// The inspection panel's state: the list's filter and order.
#[derive(Debug, Clone, PartialEq)]
pub struct InspectPanel {
    /// Text the muscle list is filtered by (name or region).
    pub filter: String,
    /// List the most active muscles first.
    pub sort_by_activity: bool,
}

impl Default for InspectPanel {
    fn default() -> Self {
        Self {
            filter: String::new(),
            sort_by_activity: true,
        }
    }
}

fn selected_ui(ctx: &FrameCtx<'_>, ui: &mut egui::Ui, actions: &mut Vec<Action>) {
    let Some(i) = ctx.selected else {
        ui.weak("Click a muscle in the 3D view or in the list below.");
        return;
    };
    let h = ctx.history;
    let (Some(name), Some(region), Some(f_max)) = (
        h.muscle_names.get(i).cloned(),
        h.muscle_regions.get(i).cloned(),
        h.f_max_n.get(i).copied(),
    ) else {
        return;
    };
    let Some(rec) = ctx.shown else {
        return;
    };
    ui.horizontal(|ui| {
        ui.strong(RichText::new(&name).size(15.0));
        if ui
            .small_button("×")
            .on_hover_text("clear the selection")
            .clicked()
        {
            actions.push(Action::Select(None));
        }
    });
    ui.label(format!("region {region}, F_max {f_max:.0} N"));
    let (f, c) = (&rec.fatigued, &rec.control);
    let v = |x: &[f64]| x.get(i).copied().unwrap_or(f64::NAN);
    egui::Grid::new("selected_grid")
        .num_columns(3)
        .striped(true)
        .show(ui, |ui| {
            ui.label("");
            ui.strong("fatigued");
            ui.strong("control");
            ui.end_row();
            ui.label("force [N]");
            ui.monospace(format!("{:.1}", v(&f.force_n)));
            ui.monospace(format!("{:.1}", v(&c.force_n)));
            ui.end_row();
            ui.label("activity");
            ui.monospace(format!("{:.3}", v(&f.activity)));
            ui.monospace(format!("{:.3}", v(&c.activity)));
            ui.end_row();
            ui.label("F_cem/F_max");
            ui.monospace(format!("{:.4}", v(&f.f_cem_n) / f_max));
            ui.monospace(format!("{:.4}", v(&c.f_cem_n) / f_max));
            ui.end_row();
            ui.label("SoF [%]");
            ui.monospace(format!("{:.1}", v(&f.state_of_fatigue_percent)));
            ui.monospace(format!("{:.1}", v(&c.state_of_fatigue_percent)));
            ui.end_row();
        });
}

impl InspectPanel {
    fn list_ui(&mut self, ctx: &FrameCtx<'_>, ui: &mut egui::Ui, actions: &mut Vec<Action>) {
        ui.horizontal(|ui| {
            ui.label("Find");
            ui.add(
                egui::TextEdit::singleline(&mut self.filter)
                    .hint_text("name or region")
                    .desired_width(f32::INFINITY),
            );
        });
        ui.checkbox(&mut self.sort_by_activity, "most active first");
        let filter = self.filter.trim().to_lowercase();
        let mut rows: Vec<(usize, String, String, f64)> = {
            let h = ctx.history;
            let last = ctx.shown;
            h.muscle_names
                .iter()
                .zip(&h.muscle_regions)
                .enumerate()
                .filter(|(_, (n, r))| {
                    filter.is_empty()
                        || n.to_lowercase().contains(&filter)
                        || r.to_lowercase().contains(&filter)
                })
                .map(|(i, (n, r))| {
                    let act = last
                        .and_then(|rec| rec.fatigued.activity.get(i).copied())
                        .unwrap_or(0.0);
                    (i, n.clone(), r.clone(), act)
                })
                .collect()
        };
        if self.sort_by_activity {
            rows.sort_by(|a, b| b.3.total_cmp(&a.3));
        }
        ui.weak("tick: plot · value: activity (fatigued run)");
        egui::ScrollArea::vertical()
            .id_salt("muscle_list")
            .auto_shrink([false, false])
            .show(ui, |ui| {
                for (i, name, region, act) in rows {
                    ui.horizontal(|ui| {
                        let mut plotted = ctx.view.plotted_muscles.contains(&name);
                        if ui
                            .checkbox(&mut plotted, "")
                            .on_hover_text("plot this muscle")
                            .changed()
                        {
                            actions.push(Action::SetPlotted {
                                muscle: name.clone(),
                                plotted,
                            });
                        }
                        let selected = ctx.selected == Some(i);
                        let text = RichText::new(format!("{name}  ({region})"));
                        let text = if act > 0.05 {
                            text.color(Color32::from_rgb(20, 90, 160))
                        } else {
                            text
                        };
                        // The value first, from the right, so a long name is
                        // cut short (full name on hover) instead of running into it.
                        ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                            ui.monospace(format!("{act:.2}"));
                            let r = ui
                                .with_layout(
                                    egui::Layout::left_to_right(egui::Align::Center),
                                    |ui| {
                                        ui.add(egui::Button::selectable(selected, text).truncate())
                                    },
                                )
                                .inner
                                .on_hover_text(format!("{name}  ({region})"));
                            if r.clicked() {
                                actions.push(Action::Select(if selected { None } else { Some(i) }));
                            }
                        });
                    });
                }
            });
    }
}

/// The right-hand panel.
impl Panel for InspectPanel {
    fn ui(&mut self, ctx: &FrameCtx<'_>, ui: &mut egui::Ui) -> Vec<Action> {
        let mut actions = Vec::new();
        ui.heading("Inspect");
        selected_ui(ctx, ui, &mut actions);
        ui.separator();
        ui.strong("Muscles");
        self.list_ui(ctx, ui, &mut actions);
        actions
    }
}
