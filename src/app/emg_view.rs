//! The EMG view: open a recording (text or C3D), pick a channel, see the
//! raw signal and the windowed RMS and median power frequency with their
//! regression lines, slopes and Luttmann class; collect (load, RMS slope)
//! pairs from several trials, fit the fatigue rate a (E9) and hand it to the
//! simulation. All processing is the `emg` layer's.

use std::path::Path;

use egui::Color32;
use egui_plot::{Line, PlotPoints, Points};

use super::frame::{Action, FrameCtx, Panel};
use super::widgets::{axis, error_label, time_plot};
use crate::emg::filter::Notch;
use crate::emg::io::{read_recording, ReadOptions, Recording};
use crate::emg::LinearFit;
use crate::emg::{analyze, Analysis, AnalysisInput, AnalysisParams};
use crate::emg::{fit_rate, RateFit, RatePoint};
use crate::emg::{LoadedPart, Span};

/// Most points of the raw-signal plot (as min/max pairs per column).
pub const RAW_PLOT_COLUMNS: usize = 1200;

/// Which part of the recording is analysed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PartChoice {
    /// The pipeline's rule (torque, else envelope).
    Auto,
    /// The whole recording.
    Whole,
    /// From..to seconds.
    Range { from_s: f64, to_s: f64 },
}

/// Choices of the analysis the view offers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EmgChoices {
    /// EMG channel index.
    pub channel: usize,
    /// Torque channel index, if any.
    pub torque: Option<usize>,
    /// Analysed part.
    pub part: PartChoice,
    /// Power-line notch fundamental (Hz), if any.
    pub notch_hz: Option<f64>,
}

impl Default for EmgChoices {
    fn default() -> Self {
        Self {
            channel: 0,
            torque: None,
            part: PartChoice::Auto,
            notch_hz: None,
        }
    }
}

/// One trial of the rate fit.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialRow {
    /// Where it came from.
    pub label: String,
    /// Load [% of maximum].
    pub load_pct: f64,
    /// Relative RMS slope [% per s].
    pub slope_pct_per_s: f64,
}

/// The EMG view and its state.
#[derive(Debug)]
pub struct EmgPanel {
    /// Path typed by the user.
    pub path: String,
    /// Sampling rate for text files without a time column [Hz].
    pub rate_hz: f64,
    /// The open recording.
    pub recording: Option<Recording>,
    /// Analysis choices.
    pub choices: EmgChoices,
    /// The analysis of the current choices (or why it failed), and the
    /// choices it was made with.
    pub analysis: Option<(EmgChoices, Result<Analysis, String>)>,
    /// Load of the current trial for adding it to the fit [%].
    pub trial_load_pct: f64,
    /// Trials of the rate fit.
    pub trials: Vec<TrialRow>,
    /// The fit of the trials.
    pub fit: Option<Result<RateFit, String>>,
    /// Why opening failed.
    pub error: Option<String>,
}

impl Default for EmgPanel {
    fn default() -> Self {
        Self {
            path: String::new(),
            rate_hz: 1000.0,
            recording: None,
            choices: EmgChoices::default(),
            analysis: None,
            trial_load_pct: 40.0,
            trials: Vec::new(),
            fit: None,
            error: None,
        }
    }
}

impl EmgPanel {
    /// Opens a recording; on failure the open one stays.
    pub fn open(&mut self, path: &Path) {
        let options = ReadOptions {
            rate_hz: (self.rate_hz > 0.0).then_some(self.rate_hz),
            ..ReadOptions::default()
        };
        match read_recording(path, &options) {
            Ok(rec) => {
                self.recording = Some(rec);
                self.choices = EmgChoices::default();
                self.analysis = None;
                self.error = None;
            }
            Err(e) => self.error = Some(crate::error_chain(&e)),
        }
    }

    /// Runs the analysis if the choices changed.
    pub fn update_analysis(&mut self) {
        let Some(rec) = &self.recording else {
            return;
        };
        if self
            .analysis
            .as_ref()
            .is_some_and(|(c, _)| *c == self.choices)
        {
            return;
        }
        let c = self.choices;
        let result = (|| {
            let emg = rec
                .channel_by_index(c.channel)
                .map_err(|e| crate::error_chain(&e))?;
            let torque = match c.torque {
                Some(i) => Some(
                    rec.channel_by_index(i)
                        .map_err(|e| crate::error_chain(&e))?,
                ),
                None => None,
            };
            let mut params = AnalysisParams {
                fill_missing: true,
                ..AnalysisParams::default()
            };
            params.filter.notch = c.notch_hz.map(|base_hz| Notch {
                base_hz,
                ..Notch::default()
            });
            params.loaded_part = match c.part {
                PartChoice::Auto => LoadedPart::Auto,
                PartChoice::Whole => LoadedPart::Whole,
                PartChoice::Range { from_s, to_s } => LoadedPart::Range(Span {
                    start_s: from_s,
                    end_s: to_s,
                }),
            };
            let input = AnalysisInput {
                torque,
                ..AnalysisInput::emg(emg)
            };
            analyze(&input, &params).map_err(|e| crate::error_chain(&e))
        })();
        self.analysis = Some((c, result));
    }

    /// The current analysis, if it succeeded.
    pub fn current(&self) -> Option<&Analysis> {
        self.analysis.as_ref().and_then(|(_, r)| r.as_ref().ok())
    }

    /// Adds the current trial at `trial_load_pct` to the fit.
    pub fn add_current_trial(&mut self) {
        let Some(a) = self.current() else {
            return;
        };
        let row = TrialRow {
            label: format!(
                "{} {}",
                self.recording
                    .as_ref()
                    .and_then(|r| r.source.file_name())
                    .map_or(String::new(), |n| n.to_string_lossy().into_owned()),
                a.channel
            ),
            load_pct: self.trial_load_pct,
            slope_pct_per_s: a.rms_slope_relative_pct_per_s,
        };
        self.trials.push(row);
        self.fit = None;
    }

    /// Fits a through the origin from the trials.
    pub fn fit(&mut self) {
        let points: Vec<RatePoint> = self
            .trials
            .iter()
            .map(|t| RatePoint {
                load_pct: t.load_pct,
                slope_pct_per_s: t.slope_pct_per_s,
            })
            .collect();
        self.fit = Some(fit_rate(&points).map_err(|e| crate::error_chain(&e)));
    }
}

/// Min and max of each of `columns` runs of samples: the raw signal as a
/// band that keeps every spike at any zoom a plot of that width shows.
pub fn envelope(samples: &[f64], rate_hz: f64, columns: usize) -> Vec<[f64; 2]> {
    let per = samples.len().div_ceil(columns.max(1)).max(1);
    let mut out = Vec::with_capacity(2 * columns);
    for (k, chunk) in samples.chunks(per).enumerate() {
        let finite = chunk.iter().copied().filter(|x| x.is_finite());
        let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
        if lo <= hi {
            let t = (k * per) as f64 / rate_hz;
            out.push([t, lo]);
            out.push([t, hi]);
        }
    }
    out
}

fn fit_line(fit: &LinearFit, t: &[f64]) -> Vec<[f64; 2]> {
    match (t.first(), t.last()) {
        (Some(&a), Some(&b)) => vec![
            [a, fit.intercept + fit.slope * a],
            [b, fit.intercept + fit.slope * b],
        ],
        _ => vec![],
    }
}

fn file_row(state: &mut EmgPanel, ui: &mut egui::Ui) {
    ui.horizontal(|ui| {
        ui.label("Recording:");
        ui.add(
            egui::TextEdit::singleline(&mut state.path)
                .hint_text("trial.txt or trial.c3d")
                .desired_width(260.0),
        );
        ui.label("rate");
        ui.add(
            egui::DragValue::new(&mut state.rate_hz)
                .range(1.0..=100_000.0)
                .suffix(" Hz"),
        )
        .on_hover_text("sampling rate of text files without a time column");
        if ui.button("Open").clicked() {
            let path = state.path.trim().to_string();
            state.open(Path::new(&path));
        }
    });
    if let Some(e) = &state.error {
        error_label(ui, e);
    }
}

fn choices_row(state: &mut EmgPanel, rec: &Recording, ui: &mut egui::Ui) {
    let label = |i: usize| {
        rec.channels
            .get(i)
            .map_or("?".to_string(), |c| format!("{} {}", i + 1, c.label))
    };
    let c = &mut state.choices;
    ui.horizontal_wrapped(|ui| {
        ui.label("EMG");
        egui::ComboBox::from_id_salt("emg_channel")
            .selected_text(label(c.channel))
            .show_ui(ui, |ui| {
                for i in 0..rec.channels.len() {
                    ui.selectable_value(&mut c.channel, i, label(i));
                }
            });
        ui.label("torque");
        egui::ComboBox::from_id_salt("emg_torque")
            .selected_text(c.torque.map_or("none".to_string(), label))
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut c.torque, None, "none");
                for i in 0..rec.channels.len() {
                    ui.selectable_value(&mut c.torque, Some(i), label(i));
                }
            });
        ui.label("notch");
        ui.selectable_value(&mut c.notch_hz, None, "off");
        ui.selectable_value(&mut c.notch_hz, Some(50.0), "50 Hz");
        ui.selectable_value(&mut c.notch_hz, Some(60.0), "60 Hz");
        ui.label("part");
        let duration = rec
            .channels
            .get(c.channel)
            .map_or(1.0, |ch| ch.duration_s());
        ui.selectable_value(&mut c.part, PartChoice::Auto, "auto");
        ui.selectable_value(&mut c.part, PartChoice::Whole, "whole");
        let is_range = matches!(c.part, PartChoice::Range { .. });
        if ui.selectable_label(is_range, "range").clicked() && !is_range {
            c.part = PartChoice::Range {
                from_s: 0.0,
                to_s: duration,
            };
        }
        if let PartChoice::Range { from_s, to_s } = &mut c.part {
            ui.add(
                egui::DragValue::new(from_s)
                    .range(0.0..=duration)
                    .speed(0.1)
                    .suffix(" s"),
            );
            ui.add(
                egui::DragValue::new(to_s)
                    .range(0.0..=duration)
                    .speed(0.1)
                    .suffix(" s"),
            );
        }
    });
}

fn signal_plots(
    rec: &Recording,
    choices: &EmgChoices,
    a: Option<&Analysis>,
    ui: &mut egui::Ui,
    h: f32,
) {
    let Some(ch) = rec.channels.get(choices.channel) else {
        return;
    };
    ui.columns(3, |cols| {
        cols[0].strong(format!("Raw {}", ch.label));
        let raw_title = ch.unit.as_ref().map_or_else(
            || axis::SIGNAL.to_string(),
            |u| format!("{} [{u}]", axis::SIGNAL),
        );
        time_plot("emg_raw", &raw_title)
            .height(h)
            .show(&mut cols[0], |p| {
                p.line(
                    Line::new(
                        "raw",
                        PlotPoints::new(envelope(&ch.samples, ch.rate_hz, RAW_PLOT_COLUMNS)),
                    )
                    .color(Color32::from_rgb(90, 100, 120))
                    .width(1.0),
                );
                if let Some(a) = a {
                    p.vline(
                        egui_plot::VLine::new("start", a.span.start_s)
                            .color(Color32::from_rgb(200, 80, 40)),
                    );
                    p.vline(
                        egui_plot::VLine::new("end", a.span.end_s)
                            .color(Color32::from_rgb(200, 80, 40)),
                    );
                }
            });
        let Some(a) = a else {
            return;
        };
        let t = &a.series.time_s;
        let rms_values = a.normalised_rms_pct.as_ref().unwrap_or(&a.series.rms);
        cols[1].strong("RMS amplitude per window");
        let rms_title = if a.rms_fit_normalised {
            axis::AMPLITUDE_MVC
        } else {
            axis::AMPLITUDE
        };
        time_plot("emg_rms", rms_title)
            .height(h)
            .show(&mut cols[1], |p| {
                let pts: Vec<[f64; 2]> = t.iter().zip(rms_values).map(|(&x, &y)| [x, y]).collect();
                p.points(
                    Points::new("RMS", PlotPoints::new(pts))
                        .radius(1.5)
                        .color(Color32::from_rgb(31, 119, 180)),
                );
                p.line(
                    Line::new("regression", PlotPoints::new(fit_line(&a.rms_fit, t)))
                        .color(Color32::from_rgb(214, 39, 40))
                        .width(2.0),
                );
            });
        cols[2].strong("Median power frequency");
        time_plot("emg_mpf", axis::FREQUENCY)
            .height(h)
            .show(&mut cols[2], |p| {
                let pts: Vec<[f64; 2]> = t
                    .iter()
                    .zip(&a.series.median_frequency_hz)
                    .map(|(&x, &y)| [x, y])
                    .collect();
                p.points(
                    Points::new("MPF", PlotPoints::new(pts))
                        .radius(1.5)
                        .color(Color32::from_rgb(44, 160, 44)),
                );
                p.line(
                    Line::new("regression", PlotPoints::new(fit_line(&a.mpf_fit, t)))
                        .color(Color32::from_rgb(214, 39, 40))
                        .width(2.0),
                );
            });
    });
}

fn fit_section(state: &mut EmgPanel, ui: &mut egui::Ui) -> Option<f64> {
    let mut apply = None;
    ui.horizontal(|ui| {
        ui.strong("Fatigue rate a from trials:");
        ui.label("this trial at");
        ui.add(
            egui::DragValue::new(&mut state.trial_load_pct)
                .range(0.0..=100.0)
                .suffix(" %"),
        );
        if ui
            .add_enabled(state.current().is_some(), egui::Button::new("Add trial"))
            .clicked()
        {
            state.add_current_trial();
        }
        if ui
            .button("Add row")
            .on_hover_text("a trial typed in: load and RMS slope")
            .clicked()
        {
            state.trials.push(TrialRow {
                label: "typed".into(),
                load_pct: 40.0,
                slope_pct_per_s: 0.13,
            });
            state.fit = None;
        }
        if ui
            .add_enabled(state.trials.len() >= 2, egui::Button::new("Fit a"))
            .clicked()
        {
            state.fit();
        }
    });
    let mut remove = None;
    egui::Grid::new("trials_grid")
        .striped(true)
        .num_columns(4)
        .show(ui, |ui| {
            ui.strong("trial");
            ui.strong("load %");
            ui.strong("RMS slope %/s");
            ui.end_row();
            for (k, t) in state.trials.iter_mut().enumerate() {
                ui.label(&t.label);
                let a = ui
                    .add(egui::DragValue::new(&mut t.load_pct).range(0.0..=100.0))
                    .changed();
                let b = ui
                    .add(
                        egui::DragValue::new(&mut t.slope_pct_per_s)
                            .speed(0.001)
                            .max_decimals(4),
                    )
                    .changed();
                if ui.small_button("×").clicked() {
                    remove = Some(k);
                }
                if a || b {
                    state.fit = None;
                }
                ui.end_row();
            }
        });
    if let Some(k) = remove {
        state.trials.remove(k);
        state.fit = None;
    }
    match &state.fit {
        Some(Ok(f)) => {
            ui.horizontal(|ui| {
                ui.label(format!(
                    "a = {:.6} ± {:.6} (%/s per % load), R² = {:.3}, n = {}",
                    f.a, f.a_std_error, f.r_squared, f.n
                ));
                if ui.button("Use a in the simulation").clicked() {
                    apply = Some(f.a);
                }
            });
        }
        Some(Err(e)) => {
            error_label(ui, e);
        }
        None => {}
    }
    apply
}

impl Panel for EmgPanel {
    /// The EMG tab; asks for a fitted rate a to be used when the user
    /// applies it.
    fn ui(&mut self, _ctx: &FrameCtx<'_>, ui: &mut egui::Ui) -> Vec<Action> {
        emg_ui(self, ui)
            .map(Action::UseFittedRate)
            .into_iter()
            .collect()
    }
}

/// The EMG tab. Returns a fitted rate a when the user applies it.
fn emg_ui(state: &mut EmgPanel, ui: &mut egui::Ui) -> Option<f64> {
    file_row(state, ui);
    let Some(rec) = state.recording.take() else {
        ui.label(
            "Open a recording: delimited text (give the rate if there is no time column) or C3D.",
        );
        return fit_section(state, ui);
    };
    choices_row(state, &rec, ui);
    state.recording = Some(rec);
    state.update_analysis();
    let analysis = state.analysis.as_ref().map(|(_, r)| r.clone());
    match &analysis {
        Some(Ok(a)) => {
            ui.label(format!(
                "Analysed {:.2}–{:.2} s ({} rule), {} windows; red lines: regressions",
                a.span.start_s,
                a.span.end_s,
                format!("{:?}", a.part_rule).to_lowercase(),
                a.series.len()
            ));
            ui.label(format!(
                "RMS slope {:+.4}/s ({:+.4} %/s relative, R² {:.2}), MPF slope {:+.4} Hz/s (R² {:.2})",
                a.rms_fit.slope,
                a.rms_slope_relative_pct_per_s,
                a.rms_fit.r_squared,
                a.mpf_fit.slope,
                a.mpf_fit.r_squared,
            ));
            ui.strong(format!(
                "Luttmann class: {}",
                a.classification.class.describe()
            ));
        }
        Some(Err(e)) => {
            error_label(ui, e);
        }
        None => {}
    }
    // The plots take what the fit section's header leaves, so the panel
    // does not grow; opening the fit section shrinks them.
    let row_h = ui.text_style_height(&egui::TextStyle::Body) + ui.spacing().item_spacing.y;
    let fit_id = ui.make_persistent_id("emg_fit");
    let fit_open = egui::collapsing_header::CollapsingState::load(ui.ctx(), fit_id)
        .is_some_and(|s| s.is_open());
    let reserved = if fit_open {
        7.0 * row_h + row_h * state.trials.len() as f32
    } else {
        2.0 * row_h
    };
    let h = (ui.available_height() - row_h - reserved - 8.0).max(70.0);
    if let Some(rec) = &state.recording {
        signal_plots(
            rec,
            &state.choices,
            analysis.as_ref().and_then(|r| r.as_ref().ok()),
            ui,
            h,
        );
    }
    let mut applied = None;
    egui::collapsing_header::CollapsingState::load_with_default_open(ui.ctx(), fit_id, false)
        .show_header(ui, |ui| {
            ui.strong("Fit the fatigue rate a from several trials");
        })
        .body(|ui| applied = fit_section(state, ui));
    applied
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The envelope keeps each column's minimum and maximum, so a single
    /// spike survives thinning a million samples to a thousand columns.
    #[test]
    fn envelope_keeps_spikes() {
        let mut x = vec![0.0; 1_000_000];
        x[123_457] = 5.0;
        x[777_777] = -3.0;
        let e = envelope(&x, 1000.0, 1000);
        assert!(e.len() <= 2000);
        let hi = e.iter().map(|p| p[1]).fold(f64::MIN, f64::max);
        let lo = e.iter().map(|p| p[1]).fold(f64::MAX, f64::min);
        assert_eq!((hi, lo), (5.0, -3.0));
    }
}
