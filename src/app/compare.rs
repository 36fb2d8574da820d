//! Fatigue models compared on the same task: the current set-up run once
//! per model (study, Ma 2009, 3CC-r), stepped a chunk per frame beside the
//! main simulation, shown as strength curves of one muscle and a table of
//! per-muscle strength loss and state of fatigue at the end.

use std::time::{Duration, Instant};

use egui_plot::{Legend, Line, PlotPoints};

use super::frame::{Action, FrameCtx, Panel};
use super::widgets::{axis, error_label, series_color, thin, time_plot, MAX_PLOT_POINTS};
use crate::fatigue::FatigueModelKind;
use crate::sim::{Quantity, RunKind, RunSummary, SimConfig, SimError, Simulation};

/// Muscles with a peak control activity below this are left out of the
/// table (they carry no load, so no model tires them).
pub const TABLE_MIN_ACTIVITY: f64 = 0.02;

/// One model's run.
pub struct CompareRun {
    /// The model.
    pub kind: FatigueModelKind,
    /// Its simulation of the shared set-up.
    pub sim: Simulation,
}

/// The comparison tab and its runs, in progress or done.
#[derive(Default)]
pub struct ComparePanel {
    /// One run per model; empty before the first comparison.
    pub runs: Vec<CompareRun>,
    /// Muscle whose strength the plot shows.
    pub muscle: Option<String>,
    /// Why the last comparison stopped, if it failed.
    pub error: Option<String>,
    /// Steps each run stops at (`None`: the protocol's end).
    pub step_limit: Option<usize>,
}

/// The models compared: every model that tires muscles, the set-up's own
/// parameters for its model, the defaults for the others.
pub fn models_to_compare(base: &FatigueModelKind) -> Vec<FatigueModelKind> {
    FatigueModelKind::ALL
        .into_iter()
        .filter(|id| id.fatigues())
        .map(|id| {
            if id == base.id() {
                base.clone()
            } else {
                id.with_defaults()
            }
        })
        .collect()
}

impl ComparePanel {
    /// Starts a comparison of every model on `base` (only the fatigue model
    /// differs between the runs).
    pub fn start(&mut self, base: &SimConfig) -> Result<(), SimError> {
        let mut runs = Vec::new();
        for kind in models_to_compare(&base.fatigue) {
            let config = SimConfig {
                fatigue: kind.clone(),
                ..base.clone()
            };
            runs.push(CompareRun {
                kind,
                sim: Simulation::new(config)?,
            });
        }
        self.runs = runs;
        self.error = None;
        self.step_limit = None;
        Ok(())
    }

    /// Whether a run reached the protocol's end or the step limit.
    fn run_done(&self, run: &CompareRun) -> bool {
        run.sim.is_finished()
            || self
                .step_limit
                .is_some_and(|n| run.sim.history().len() >= n)
    }

    /// Whether every run reached the protocol's end (or the step limit).
    pub fn is_done(&self) -> bool {
        self.runs.iter().all(|r| self.run_done(r))
    }

    /// Whether a comparison is under way: runs exist, are not all done,
    /// and none failed (a failed one waits for the next comparison).
    pub fn is_working(&self) -> bool {
        !self.runs.is_empty() && self.error.is_none() && !self.is_done()
    }

    /// Fraction of all steps taken, 0..1.
    pub fn progress(&self) -> f64 {
        let (done, total) = self.runs.iter().fold((0, 0), |(d, t), r| {
            let total = self
                .step_limit
                .map_or(r.sim.total_steps(), |n| n.min(r.sim.total_steps()));
            (d + r.sim.history().len().min(total), t + total)
        });
        if total == 0 {
            1.0
        } else {
            done as f64 / total as f64
        }
    }

    /// Steps the unfinished runs in turn for at most `budget`.
    pub fn advance(&mut self, budget: Duration) {
        if self.runs.is_empty() || self.is_done() || self.error.is_some() {
            return;
        }
        let start = Instant::now();
        while start.elapsed() < budget && !self.is_done() {
            let limit = self.step_limit.unwrap_or(usize::MAX);
            for run in &mut self.runs {
                let n = limit.saturating_sub(run.sim.history().len()).min(16);
                if let Err(e) = run.sim.step_n(n) {
                    self.error = Some(format!("{}: {e}", run.kind.name()));
                    return;
                }
            }
        }
    }

    /// Runs every model to the end now (headless use and tests).
    pub fn run_to_end(&mut self) -> Result<(), SimError> {
        self.run_steps(usize::MAX)
    }

    /// Runs every model up to `steps` recorded steps now and stops there
    /// (frames do not step it further).
    pub fn run_steps(&mut self, steps: usize) -> Result<(), SimError> {
        self.step_limit = (steps != usize::MAX).then_some(steps);
        for run in &mut self.runs {
            let n = steps.saturating_sub(run.sim.history().len());
            run.sim.step_n(n)?;
        }
        Ok(())
    }
}

impl Panel for ComparePanel {
    fn ui(&mut self, ctx: &FrameCtx<'_>, ui: &mut egui::Ui) -> Vec<Action> {
        compare_ui(self, ctx.config, ctx.selected_name(), ui);
        Vec::new()
    }
}

/// The comparison tab. `base` is the current set-up, `selected` the
/// selected muscle's name.
fn compare_ui(
    state: &mut ComparePanel,
    base: &SimConfig,
    selected: Option<&str>,
    ui: &mut egui::Ui,
) {
    ui.horizontal(|ui| {
        let labels: Vec<&str> = models_to_compare(&base.fatigue)
            .iter()
            .map(FatigueModelKind::label)
            .collect();
        if ui
            .button("Compare the fatigue models on this set-up")
            .on_hover_text(format!(
                "runs the current set-up once per fatigue model ({}), to the protocol's end",
                labels.join(", ")
            ))
            .clicked()
        {
            if let Err(e) = state.start(base) {
                state.error = Some(crate::error_chain(&e));
            }
        }
        if state.is_working() {
            ui.add(
                egui::ProgressBar::new(state.progress() as f32)
                    .desired_width(160.0)
                    .show_percentage(),
            );
            ui.ctx().request_repaint();
        }
    });
    if let Some(e) = &state.error {
        error_label(ui, e);
    }
    let Some(first) = state.runs.first() else {
        ui.label(
            "Runs the same task with each fatigue model and compares per-muscle strength loss.",
        );
        return;
    };
    let names = first.sim.history().muscle_names.clone();
    let summaries: Vec<Option<RunSummary>> = state
        .runs
        .iter()
        .map(|r| RunSummary::of(r.sim.history()))
        .collect();
    if state.muscle.as_ref().is_none_or(|m| !names.contains(m)) {
        state.muscle = selected.map(str::to_string).or_else(|| {
            summaries.first().and_then(|s| s.as_ref()).and_then(|s| {
                s.muscles
                    .iter()
                    .max_by(|a, b| a.control_peak_activity.total_cmp(&b.control_peak_activity))
                    .map(|m| m.name.clone())
            })
        });
    }
    let muscle = state.muscle.clone().unwrap_or_default();
    ui.columns(2, |cols| {
        cols[0].horizontal(|ui| {
            ui.strong("Strength (F_cem / F_max) of");
            egui::ComboBox::from_id_salt("compare_muscle")
                .selected_text(&muscle)
                .show_ui(ui, |ui| {
                    for n in &names {
                        ui.selectable_value(&mut state.muscle, Some(n.clone()), n);
                    }
                });
        });
        let h = (cols[0].available_height() - 4.0).max(80.0);
        time_plot("compare_plot", axis::STRENGTH)
            .height(h)
            .legend(Legend::default().position(egui_plot::Corner::LeftBottom))
            .include_y(1.0)
            .show(&mut cols[0], |p| {
                for (k, run) in state.runs.iter().enumerate() {
                    if let Some(s) = run.sim.history().muscle_series(
                        &muscle,
                        RunKind::Fatigued,
                        Quantity::StrengthFraction,
                    ) {
                        p.line(
                            Line::new(run.kind.label(), PlotPoints::new(thin(&s, MAX_PLOT_POINTS)))
                                .color(series_color(k))
                                .width(2.0),
                        );
                    }
                }
            });
        comparison_table(&mut cols[1], state, &summaries);
    });
}

fn comparison_table(ui: &mut egui::Ui, state: &ComparePanel, summaries: &[Option<RunSummary>]) {
    let Some(Some(reference)) = summaries.first() else {
        return;
    };
    let t_end = reference.duration_s;
    ui.strong(format!(
        "At t = {t_end:.1} s{}: loss of F_cem [%], state of fatigue [%]",
        if state.is_done() { "" } else { " (running)" }
    ));
    let mut rows: Vec<&str> = reference
        .muscles
        .iter()
        .filter(|m| m.control_peak_activity >= TABLE_MIN_ACTIVITY)
        .map(|m| m.name.as_str())
        .collect();
    rows.sort_by(|a, b| {
        let act = |n: &str| reference.muscle(n).map_or(0.0, |m| m.control_peak_activity);
        act(b).total_cmp(&act(a))
    });
    egui::ScrollArea::vertical()
        .id_salt("compare_table")
        .show(ui, |ui| {
            egui::Grid::new("compare_grid")
                .striped(true)
                .num_columns(1 + 2 * state.runs.len())
                .show(ui, |ui| {
                    ui.strong("muscle");
                    for run in &state.runs {
                        ui.strong(format!("{} loss", run.kind.id().short_label()));
                        ui.strong("SoF");
                    }
                    ui.end_row();
                    for name in rows {
                        ui.label(name);
                        for s in summaries {
                            match s.as_ref().and_then(|s| s.muscle(name)) {
                                Some(m) => {
                                    ui.monospace(format!("{:6.2}", 100.0 * m.capacity_loss()));
                                    ui.monospace(format!("{:6.1}", m.end_state_of_fatigue_percent));
                                }
                                None => {
                                    ui.label("–");
                                    ui.label("–");
                                }
                            }
                        }
                        ui.end_row();
                    }
                });
        });
}
