//! The set-up panel: model, subject, protocol, fatigue model, recruitment
//! and time step. It edits its own draft [`SimConfig`] and asks for a
//! changed draft to be applied (a new simulation, reset) as soon as no value
//! is being dragged; when that fails it shows why.

mod fatigue;

use egui::{DragValue, Ui};

use self::fatigue::{fatigue_ui, recruitment_ui};
use super::frame::{Action, FrameCtx, Panel};
use super::widgets::{error_label, row};
use crate::model::{builtin_names, Sex};
use crate::protocol::{LoadedPhase, MeasuredBoundary, ProtocolKind, ResistDirection, TrunkPad};
use crate::sim::trials::StudyTrial;
use crate::sim::{calibrate_strength_factor, MaxTorque, SimConfig};

/// Text fields of the set-up panel that are not part of the config.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SetupFields {
    /// Model file path typed by the user.
    pub model_file: String,
    /// Boundary-condition file path typed by the user.
    pub bc_file: String,
    /// Driven coordinate being typed (applied when the field loses focus).
    pub coordinate: Option<String>,
    /// Load node being typed.
    pub node: Option<String>,
    /// Rig-supported coordinates being typed, comma-separated.
    pub supported: Option<String>,
    /// A measured maximum force at the load node [N] to fit the strength
    /// factor to.
    pub mvc_force_n: f64,
}

/// A text field bound to `value` through `buffer`: the typed text is
/// applied when the field loses focus (Enter or a click elsewhere), so a
/// half-typed name does not rebuild the simulation at every key.
fn committed_text(ui: &mut Ui, buffer: &mut Option<String>, value: &mut String, hint: &str) {
    let text = buffer.get_or_insert_with(|| value.clone());
    let r = ui.add(
        egui::TextEdit::singleline(text)
            .hint_text(hint)
            .clip_text(true)
            .desired_width(130.0),
    );
    if r.lost_focus() {
        if let Some(t) = buffer.take() {
            *value = t.trim().to_string();
        }
    } else if !r.has_focus() {
        *buffer = None;
    }
}

/// An optional length: checkbox "measured" and the value in metres.
fn optional_length(ui: &mut Ui, value: &mut Option<f64>, default_m: f64) {
    let mut on = value.is_some();
    ui.horizontal(|ui| {
        if ui.checkbox(&mut on, "").changed() {
            *value = on.then_some(value.unwrap_or(default_m));
        }
        match value {
            Some(v) => {
                ui.add(
                    DragValue::new(v)
                        .range(0.05..=1.5)
                        .speed(0.002)
                        .suffix(" m"),
                );
            }
            None => {
                ui.weak("from height");
            }
        }
    });
}

fn model_ui(ui: &mut Ui, config: &mut SimConfig, fields: &mut SetupFields) {
    let current_trial = StudyTrial::of(config);
    ui.horizontal(|ui| {
        ui.label("study trial");
        egui::ComboBox::from_id_salt("study_trial")
            .selected_text(current_trial.map_or("custom", StudyTrial::label))
            .show_ui(ui, |ui| {
                for trial in StudyTrial::ALL {
                    if ui
                        .selectable_label(current_trial == Some(trial), trial.label())
                        .on_hover_text(format!(
                            "the study's mean subject and protocol on the built-in {} model",
                            trial.model()
                        ))
                        .clicked()
                    {
                        *config = trial.config(config.dt_s);
                    }
                }
            });
    });
    let builtins = builtin_names();
    let is_builtin = builtins.contains(&config.model.as_str());
    let model_before = config.model.clone();
    egui::ComboBox::from_id_salt("model_choice")
        .selected_text(if is_builtin {
            config.model.clone()
        } else {
            "model file".to_string()
        })
        .show_ui(ui, |ui| {
            for name in &builtins {
                ui.selectable_value(&mut config.model, (*name).to_string(), *name);
            }
            ui.add_enabled(
                false,
                egui::Button::selectable(!is_builtin, "model file (type a path below)"),
            );
        });
    if config.model != model_before {
        // Another built-in model: its own study protocol (the rig's
        // coordinate, pad node and direction), keeping subject, fatigue
        // model, recruitment and time step.
        if let Some(trial) = StudyTrial::default_for_model(&config.model) {
            config.protocol = trial.config(config.dt_s).protocol;
        }
    }
    ui.horizontal(|ui| {
        ui.add(
            egui::TextEdit::singleline(&mut fields.model_file)
                .hint_text("path/to/model.toml")
                .desired_width((ui.available_width() - 80.0).max(60.0)),
        );
        if ui.button("Use file").clicked() && !fields.model_file.trim().is_empty() {
            config.model = fields.model_file.trim().to_string();
        }
    });
}

/// Fits the strength factor of `config` to a measured maximum force at its
/// load node (its subject, rig and angle as shown); the reason when it cannot.
fn fit_strength_factor(config: &mut SimConfig, force_n: f64) -> Result<(), String> {
    let k = calibrate_strength_factor(config, force_n).map_err(|e| crate::error_chain(&e))?;
    if !STRENGTH_FACTOR_RANGE.contains(&k) {
        return Err(format!(
            "{force_n} N needs a strength factor of {k:.3}, outside {:.1}-{:.1}",
            STRENGTH_FACTOR_RANGE.start(),
            STRENGTH_FACTOR_RANGE.end()
        ));
    }
    config.subject.strength_factor = k;
    Ok(())
}

/// Strength factors the set-up panel offers.
const STRENGTH_FACTOR_RANGE: std::ops::RangeInclusive<f64> = 0.1..=5.0;

fn subject_ui(ui: &mut Ui, config: &mut SimConfig, fields: &mut SetupFields) -> Option<String> {
    let mut fit_clicked = false;
    if fields.mvc_force_n <= 0.0 {
        fields.mvc_force_n = 400.0;
    }
    let s = &mut config.subject;
    egui::Grid::new("subject_grid")
        .num_columns(2)
        .show(ui, |ui| {
            row(ui, "sex", |ui| {
                ui.selectable_value(&mut s.sex, Sex::Male, "male");
                ui.selectable_value(&mut s.sex, Sex::Female, "female");
            });
            row(ui, "height", |ui| {
                ui.add(
                    DragValue::new(&mut s.height_m)
                        .range(1.2..=2.3)
                        .speed(0.005)
                        .suffix(" m"),
                );
            });
            row(ui, "mass", |ui| {
                ui.add(
                    DragValue::new(&mut s.mass_kg)
                        .range(35.0..=200.0)
                        .speed(0.2)
                        .suffix(" kg"),
                );
            });
            row(ui, "strength factor", |ui| {
                ui.add(
                    DragValue::new(&mut s.strength_factor)
                        .range(STRENGTH_FACTOR_RANGE)
                        .speed(0.01),
                );
            });
            row(ui, "from MVC force", |ui| {
                ui.add(
                    DragValue::new(&mut fields.mvc_force_n)
                        .range(1.0..=20000.0)
                        .speed(1.0)
                        .suffix(" N"),
                )
                .on_hover_text("the subject's measured maximum force at the load node");
                fit_clicked = ui
                    .button("Fit")
                    .on_hover_text(
                        "set the strength factor so the model's maximum force there is this",
                    )
                    .clicked();
            });
            row(ui, "upper arm", |ui| {
                optional_length(ui, &mut s.lengths.upper_arm_m, 0.34)
            });
            row(ui, "forearm", |ui| {
                optional_length(ui, &mut s.lengths.forearm_m, 0.27)
            });
            row(ui, "thorax", |ui| {
                optional_length(ui, &mut s.lengths.thorax_m, 0.65)
            });
            row(ui, "thigh", |ui| {
                optional_length(ui, &mut s.lengths.thigh_m, 0.42)
            });
            row(ui, "shank", |ui| {
                optional_length(ui, &mut s.lengths.shank_m, 0.43)
            });
        });
    ui.weak(format!(
        "BMI {:.1}, fat fraction {:.3}",
        s.bmi(),
        s.fat_fraction()
    ));
    if !fit_clicked {
        return None;
    }
    fit_strength_factor(config, fields.mvc_force_n)
        .err()
        .map(|e| format!("MVC force: {e}"))
}

fn protocol_kind_name(kind: &ProtocolKind) -> &'static str {
    match kind {
        ProtocolKind::Isometric { .. } => "isometric",
        ProtocolKind::Alternating { .. } => "alternating",
        ProtocolKind::Dynamic { .. } => "dynamic",
        ProtocolKind::Measured(_) => "measured",
    }
}

fn protocol_ui(ui: &mut Ui, config: &mut SimConfig, fields: &mut SetupFields) -> Option<String> {
    let mut error = None;
    let p = &mut config.protocol;
    let current = protocol_kind_name(&p.kind);
    egui::ComboBox::from_id_salt("protocol_kind")
        .selected_text(current)
        .show_ui(ui, |ui| {
            let angle = match &p.kind {
                ProtocolKind::Isometric { angle_deg, .. }
                | ProtocolKind::Alternating { angle_deg, .. } => *angle_deg,
                _ => 90.0,
            };
            if ui
                .selectable_label(current == "isometric", "isometric")
                .clicked()
            {
                p.kind = ProtocolKind::Isometric {
                    angle_deg: angle,
                    load_percent: 50.0,
                };
            }
            if ui
                .selectable_label(current == "alternating", "alternating")
                .clicked()
            {
                p.kind = ProtocolKind::Alternating {
                    angle_deg: angle,
                    loads_percent: vec![60.0, 30.0, 50.0, 40.0],
                    phase_s: 20.0,
                };
            }
            if ui
                .selectable_label(current == "dynamic", "dynamic")
                .clicked()
            {
                p.kind = ProtocolKind::Dynamic {
                    from_deg: 35.0,
                    to_deg: 145.0,
                    velocity_deg_s: 60.0,
                    load_percent: 40.0,
                    loaded_phase: LoadedPhase::Flexion,
                    unloaded_torque_n_m: 0.0,
                };
            }
            ui.add_enabled(
                false,
                egui::Button::selectable(current == "measured", "measured (load a file below)"),
            );
        });
    egui::Grid::new("protocol_grid")
        .num_columns(2)
        .show(ui, |ui| {
            match &mut p.kind {
                ProtocolKind::Isometric {
                    angle_deg,
                    load_percent,
                } => {
                    row(ui, "angle", |ui| {
                        ui.add(DragValue::new(angle_deg).range(0.0..=160.0).suffix(" °"));
                    });
                    row(ui, "load", |ui| {
                        ui.add(
                            DragValue::new(load_percent)
                                .range(0.0..=100.0)
                                .speed(0.5)
                                .suffix(" %"),
                        );
                    });
                }
                ProtocolKind::Alternating {
                    angle_deg,
                    loads_percent,
                    phase_s,
                } => {
                    row(ui, "angle", |ui| {
                        ui.add(DragValue::new(angle_deg).range(0.0..=160.0).suffix(" °"));
                    });
                    row(ui, "loads", |ui| {
                        ui.horizontal_wrapped(|ui| {
                            for l in loads_percent.iter_mut() {
                                ui.add(DragValue::new(l).range(0.0..=100.0).suffix("%"));
                            }
                        });
                    });
                    row(ui, "phase", |ui| {
                        ui.add(DragValue::new(phase_s).range(1.0..=600.0).suffix(" s"));
                    });
                }
                ProtocolKind::Dynamic {
                    from_deg,
                    to_deg,
                    velocity_deg_s,
                    load_percent,
                    loaded_phase,
                    unloaded_torque_n_m,
                } => {
                    row(ui, "range", |ui| {
                        ui.add(DragValue::new(from_deg).range(0.0..=160.0).suffix(" °"));
                        ui.add(DragValue::new(to_deg).range(0.0..=160.0).suffix(" °"));
                    });
                    row(ui, "velocity", |ui| {
                        ui.add(
                            DragValue::new(velocity_deg_s)
                                .range(1.0..=500.0)
                                .suffix(" °/s"),
                        );
                    });
                    row(ui, "load", |ui| {
                        ui.add(
                            DragValue::new(load_percent)
                                .range(0.0..=100.0)
                                .speed(0.5)
                                .suffix(" %"),
                        );
                    });
                    row(ui, "loaded in", |ui| {
                        egui::ComboBox::from_id_salt("loaded_phase")
                            .selected_text(format!("{loaded_phase:?}").to_lowercase())
                            .show_ui(ui, |ui| {
                                ui.selectable_value(loaded_phase, LoadedPhase::Both, "both");
                                ui.selectable_value(loaded_phase, LoadedPhase::Flexion, "flexion");
                                ui.selectable_value(
                                    loaded_phase,
                                    LoadedPhase::Extension,
                                    "extension",
                                );
                            });
                    });
                    row(ui, "unloaded torque", |ui| {
                        ui.add(
                            DragValue::new(unloaded_torque_n_m)
                                .range(0.0..=50.0)
                                .speed(0.1)
                                .suffix(" N m"),
                        );
                    });
                }
                ProtocolKind::Measured(m) => {
                    row(ui, "file", |ui| {
                        ui.label(m.source.display().to_string());
                    });
                }
            }
            row(ui, "coordinate", |ui| {
                committed_text(
                    ui,
                    &mut fields.coordinate,
                    &mut p.coordinate,
                    "driven coordinate",
                );
            });
            // The trunk rig's pad (its nodes are the built-in trunk's): on the
            // thorax as in the study, or shared by both scapulae.
            if let Some(mut pad) = TrunkPad::of_node(&p.node) {
                row(ui, "pad on", |ui| {
                    egui::ComboBox::from_id_salt("trunk_pad")
                        .selected_text(pad.name())
                        .show_ui(ui, |ui| {
                            for choice in TrunkPad::ALL {
                                ui.selectable_value(&mut pad, choice, choice.name());
                            }
                        });
                });
                if pad.node() != p.node {
                    p.node = pad.node().to_string();
                    fields.node = None;
                }
            }
            row(ui, "load node", |ui| {
                committed_text(
                    ui,
                    &mut fields.node,
                    &mut p.node,
                    "node the force acts at (several: a+b)",
                );
            });
            row(ui, "rig supports", |ui| {
                let mut joined = p.supported.join(",");
                committed_text(
                    ui,
                    &mut fields.supported,
                    &mut joined,
                    "coordinates, comma-separated",
                );
                let list: Vec<String> = joined
                    .split(',')
                    .map(str::trim)
                    .filter(|s| !s.is_empty())
                    .map(String::from)
                    .collect();
                if list != p.supported {
                    p.supported = list;
                }
            });
            row(ui, "duration", |ui| {
                ui.add(
                    DragValue::new(&mut p.duration_s)
                        .range(0.1..=3600.0)
                        .speed(0.5)
                        .suffix(" s"),
                );
            });
            row(ui, "held by", |ui| {
                ui.selectable_value(&mut p.resist, ResistDirection::Flexion, "flexors");
                ui.selectable_value(&mut p.resist, ResistDirection::Extension, "extensors");
            });
            row(ui, "max torque", |ui| {
                let mut given = matches!(config.max_torque, MaxTorque::Given { .. });
                if ui.checkbox(&mut given, "measured").changed() {
                    config.max_torque = if given {
                        MaxTorque::Given { torque_n_m: 60.0 }
                    } else {
                        MaxTorque::Computed
                    };
                }
                if let MaxTorque::Given { torque_n_m } = &mut config.max_torque {
                    ui.add(
                        DragValue::new(torque_n_m)
                            .range(1.0..=1000.0)
                            .suffix(" N m"),
                    );
                }
            });
        });
    ui.horizontal(|ui| {
        ui.add(
            egui::TextEdit::singleline(&mut fields.bc_file)
                .hint_text("boundary conditions .csv")
                .desired_width((ui.available_width() - 80.0).max(60.0)),
        );
        if ui
            .button("Load BC")
            .on_hover_text("measured angles and force (time_s, <coordinate>_deg..., force_n)")
            .clicked()
        {
            match MeasuredBoundary::read(std::path::Path::new(fields.bc_file.trim())) {
                Ok(m) => {
                    config.protocol.duration_s = m.duration_s();
                    config.protocol.kind = ProtocolKind::Measured(m);
                }
                Err(e) => error = Some(crate::error_chain(&e)),
            }
        }
    });
    error
}

/// The set-up panel's state: the set-up being edited and its text fields.
#[derive(Debug, Clone, PartialEq)]
pub struct SetupPanel {
    /// The set-up being edited; differs from the running one until it is
    /// applied.
    pub draft: SimConfig,
    /// Text fields that are not part of the set-up.
    pub fields: SetupFields,
    /// Why the draft could not be applied, if it could not.
    pub error: Option<String>,
    /// The draft that failed, so it is not retried every frame.
    pub failed: Option<SimConfig>,
}

impl SetupPanel {
    /// A panel editing `config`.
    pub fn new(config: SimConfig) -> Self {
        Self {
            draft: config,
            fields: SetupFields::default(),
            error: None,
            failed: None,
        }
    }

    /// The running set-up is now `config`: edit it from here on.
    pub fn applied(&mut self, config: &SimConfig) {
        self.draft = config.clone();
        self.error = None;
        self.failed = None;
    }

    /// Applying `draft` failed for `reason`.
    pub fn refused(&mut self, draft: SimConfig, reason: String) {
        self.error = Some(reason);
        self.failed = Some(draft);
    }

    /// The draft to apply, if it differs from the running set-up and has
    /// not failed already.
    fn draft_to_apply(&mut self, running: &SimConfig) -> Option<SimConfig> {
        if self.draft == *running {
            self.error = None;
            self.failed = None;
            return None;
        }
        (self.failed.as_ref() != Some(&self.draft)).then(|| self.draft.clone())
    }
}

impl Panel for SetupPanel {
    fn ui(&mut self, ctx: &FrameCtx<'_>, ui: &mut Ui) -> Vec<Action> {
        let mut actions = Vec::new();
        ui.heading("Set-up");
        if let Some(e) = &self.error {
            error_label(ui, format!("Not applied: {e}"));
            if ui.button("Revert to the running set-up").clicked() {
                self.draft = ctx.config.clone();
                self.error = None;
            }
        }
        let (draft, fields) = (&mut self.draft, &mut self.fields);
        let mut file_error = None;
        let mut subject_error = None;
        egui::CollapsingHeader::new("Model")
            .default_open(true)
            .show(ui, |ui| {
                model_ui(ui, draft, fields);
            });
        egui::CollapsingHeader::new("Subject")
            .default_open(true)
            .show(ui, |ui| {
                subject_error = subject_ui(ui, draft, fields);
            });
        egui::CollapsingHeader::new("Protocol")
            .default_open(true)
            .show(ui, |ui| {
                file_error = protocol_ui(ui, draft, fields);
            });
        egui::CollapsingHeader::new("Fatigue model")
            .default_open(true)
            .show(ui, |ui| {
                fatigue_ui(ui, &mut draft.fatigue);
            });
        egui::CollapsingHeader::new("Recruitment")
            .default_open(false)
            .show(ui, |ui| {
                recruitment_ui(ui, draft);
            });
        if let Some(e) = subject_error.or(file_error) {
            actions.push(Action::Error(e));
        }
        // While a value is dragged, rebuild live only if rebuilding is quick;
        // otherwise once the drag ends.
        let dragging = ui.ctx().egui_is_using_pointer();
        if !dragging || ctx.last_rebuild_s < LIVE_REBUILD_S {
            if let Some(config) = self.draft_to_apply(ctx.config) {
                actions.push(Action::ApplySetup(Box::new(config)));
            }
        }
        actions
    }
}

/// Longest rebuild [s] for which the set-up is applied while dragging.
pub const LIVE_REBUILD_S: f64 = 0.04;
