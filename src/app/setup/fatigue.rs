//! The fatigue-model and recruitment sections of the set-up panel.

use egui::{DragValue, Ui};

use crate::app::widgets::row;
use crate::fatigue::{FatigueModelKind, RestRecoveryVariant, SofReference};
use crate::recruitment::Criterion;
use crate::sim::SimConfig;

/// The fatigue model and its parameters.
pub(crate) fn fatigue_ui(ui: &mut Ui, kind: &mut FatigueModelKind) {
    egui::ComboBox::from_id_salt("fatigue_model")
        .selected_text(kind.name())
        .show_ui(ui, |ui| {
            for id in FatigueModelKind::ALL {
                let current = kind.id() == id;
                if ui.selectable_label(current, id.name()).clicked() && !current {
                    *kind = id.with_defaults();
                }
            }
        });
    egui::Grid::new("fatigue_grid")
        .num_columns(2)
        .show(ui, |ui| match kind {
            FatigueModelKind::Study(p) => {
                row(ui, "a (arm)", |ui| {
                    ui.add(
                        DragValue::new(&mut p.arm_rate_per_percent)
                            .range(0.0..=0.1)
                            .speed(0.00002)
                            .max_decimals(6),
                    );
                });
                row(ui, "a (trunk)", |ui| {
                    ui.add(
                        DragValue::new(&mut p.trunk_rate_per_percent)
                            .range(0.0..=0.1)
                            .speed(0.00002)
                            .max_decimals(6),
                    );
                });
                row(ui, "a (fitted)", |ui| {
                    let mut on = p.rate_override.is_some();
                    if ui
                        .checkbox(&mut on, "")
                        .on_hover_text("one rate for every muscle, e.g. fitted from EMG")
                        .changed()
                    {
                        p.rate_override =
                            on.then_some(p.rate_override.unwrap_or(p.arm_rate_per_percent));
                    }
                    if let Some(a) = &mut p.rate_override {
                        ui.add(
                            DragValue::new(a)
                                .range(0.0..=0.1)
                                .speed(0.00002)
                                .max_decimals(6),
                        );
                    }
                });
                recovery_rows(ui, &mut p.recovery_rate_per_s, &mut p.recovery_threshold);
                sof_row(ui, &mut p.sof_reference);
            }
            FatigueModelKind::Ma2009(p) => {
                row(ui, "k", |ui| {
                    ui.add(
                        DragValue::new(&mut p.k_per_min)
                            .range(0.0..=20.0)
                            .speed(0.01)
                            .suffix(" 1/min"),
                    );
                });
                recovery_rows(ui, &mut p.recovery_rate_per_s, &mut p.recovery_threshold);
                sof_row(ui, &mut p.sof_reference);
            }
            FatigueModelKind::ThreeCompartment(p) => {
                row(ui, "F", |ui| optional_rate(ui, &mut p.f_per_s, 0.00912));
                row(ui, "R", |ui| {
                    optional_rate(ui, &mut p.r_recovery_per_s, 0.00094)
                });
                row(ui, "r", |ui| {
                    ui.add(
                        DragValue::new(&mut p.rest_multiplier)
                            .range(1.0..=100.0)
                            .speed(0.1),
                    );
                });
                row(ui, "LD, LR", |ui| {
                    ui.add(
                        DragValue::new(&mut p.ld_per_s)
                            .range(0.1..=100.0)
                            .speed(0.1),
                    );
                    ui.add(
                        DragValue::new(&mut p.lr_per_s)
                            .range(0.1..=100.0)
                            .speed(0.1),
                    );
                });
                row(ui, "r applies", |ui| {
                    ui.selectable_value(
                        &mut p.rest_variant,
                        RestRecoveryVariant::WhileRelaxing,
                        "relaxing",
                    );
                    ui.selectable_value(
                        &mut p.rest_variant,
                        RestRecoveryVariant::FullRestOnly,
                        "full rest",
                    );
                });
                sof_row(ui, &mut p.sof_reference);
            }
            FatigueModelKind::None => {
                ui.weak("no fatigue: the run equals the control run");
                ui.end_row();
            }
        });
}

fn optional_rate(ui: &mut Ui, value: &mut Option<f64>, default: f64) {
    let mut on = value.is_some();
    if ui
        .checkbox(&mut on, "")
        .on_hover_text("off: the muscle's joint value")
        .changed()
    {
        *value = on.then_some(value.unwrap_or(default));
    }
    match value {
        Some(v) => {
            ui.add(
                DragValue::new(v)
                    .range(0.0..=1.0)
                    .speed(0.00001)
                    .max_decimals(6)
                    .suffix(" 1/s"),
            );
        }
        None => {
            ui.weak("joint value");
        }
    }
}

fn sof_row(ui: &mut Ui, sof: &mut SofReference) {
    row(ui, "SoF relative to", |ui| {
        ui.selectable_value(sof, SofReference::CurrentStrength, "F_cem");
        ui.selectable_value(sof, SofReference::MaxStrength, "F_max");
    });
}

/// Criterion, upper bound and time step.
pub(crate) fn recruitment_ui(ui: &mut Ui, config: &mut SimConfig) {
    egui::Grid::new("recruitment_grid")
        .num_columns(2)
        .show(ui, |ui| {
            row(ui, "criterion", |ui| {
                let poly = matches!(config.criterion, Criterion::Polynomial { .. });
                if ui.selectable_label(poly, "polynomial").clicked() && !poly {
                    config.criterion = Criterion::Polynomial { p: 3.0 };
                }
                if ui.selectable_label(!poly, "min/max").clicked() {
                    config.criterion = Criterion::MinMax;
                }
            });
            if let Criterion::Polynomial { p } = &mut config.criterion {
                row(ui, "p", |ui| {
                    ui.add(DragValue::new(p).range(1.1..=10.0).speed(0.05));
                });
            }
            row(ui, "upper bound f ≤ N", |ui| {
                ui.checkbox(&mut config.upper_bound, "");
            });
            row(ui, "minimum activation", |ui| {
                ui.checkbox(&mut config.min_activation, "").on_hover_text(
                    "keep each muscle at or above the model's minimum activation \
                     (OpenSim's minimum_activation; none in the built-in models)",
                );
            });
            // Further recruitment switches of `SimConfig` go here, one row
            // each.
            row(ui, "time step", |ui| {
                ui.add(
                    DragValue::new(&mut config.dt_s)
                        .range(0.001..=1.0)
                        .speed(0.001)
                        .max_decimals(3)
                        .suffix(" s"),
                );
            });
        });
}

/// The recovery rate R and the activity below which it applies (E12),
/// shared by the study model and Ma 2009.
fn recovery_rows(ui: &mut Ui, rate_per_s: &mut f64, threshold: &mut f64) {
    row(ui, "recovery R", |ui| {
        ui.add(
            DragValue::new(rate_per_s)
                .range(0.0..=1.0)
                .speed(0.001)
                .suffix(" 1/s"),
        );
    });
    row(ui, "recovery below", |ui| {
        ui.add(DragValue::new(threshold).range(0.0..=1.0).speed(0.001));
    });
}
