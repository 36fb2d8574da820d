//! The Cohort tab: open a cohort's runs table (`DIR/cohort.parquet` or a
//! merge's output), see a trial family's distribution per load against the
//! published mean, and open any run as the current set-up to step it. The
//! runs' set-ups are rebuilt from the plan the table carries in its
//! metadata; all numbers come from the `cohort` layer.

use std::path::{Path, PathBuf};

use egui::Color32;
use egui_plot::{HLine, Plot, PlotPoints, Points};

use super::frame::{Action, FrameCtx, Panel};
use super::widgets::error_label;
use crate::cohort::report::{self, CohortReport, Measure, ReportRun};
use crate::cohort::{run_config, Cohort, RunCache};
use crate::sim::SimConfig;

/// A cohort table opened in the tab.
pub struct OpenCohort {
    pub file: PathBuf,
    pub runs: Vec<ReportRun>,
    pub report: CohortReport,
    /// The cohort rebuilt from the table's plan, or why it could not be
    /// (then runs can be looked at, not opened).
    pub cohort: Result<Cohort, String>,
}

/// State of the Cohort tab.
#[derive(Default)]
pub struct CohortPanel {
    /// The path typed in.
    pub path: String,
    pub open: Option<OpenCohort>,
    /// Index of the family shown.
    pub family: usize,
    /// Index into the family's measures.
    pub measure: usize,
    /// Why the last open or pick failed.
    pub error: Option<String>,
    cache: RunCache,
}

impl CohortPanel {
    /// Opens a cohort's runs table; on failure the previous one stays.
    pub fn open(&mut self, file: &Path) {
        match load(file) {
            Ok(open) => {
                self.measure = open.report.families.first().map_or(0, default_measure);
                self.open = Some(open);
                self.family = 0;
                self.error = None;
                self.cache = RunCache::default();
            }
            Err(e) => self.error = Some(e),
        }
    }

    /// The set-up of run `run` of the open cohort.
    pub fn config_of(&self, run: i64) -> Result<SimConfig, String> {
        let open = self.open.as_ref().ok_or("no cohort is open")?;
        let cohort = open.cohort.as_ref().map_err(|e| e.clone())?;
        let spec = usize::try_from(run)
            .ok()
            .and_then(|i| cohort.runs.get(i))
            .ok_or_else(|| format!("the plan has no run {run}"))?;
        run_config(
            &cohort.plan,
            spec,
            &cohort.subjects[spec.subject],
            &self.cache,
        )
        .map_err(|e| crate::error_chain(&e))
    }
}

/// The measure a family opens with: the one the study reported for it (as
/// in `cohort report --png`).
fn default_measure(f: &report::FamilyReport) -> usize {
    let m = crate::render::cohort_chart::panel_measure(f);
    f.measures.iter().position(|x| *x == m).unwrap_or(0)
}

fn load(file: &Path) -> Result<OpenCohort, String> {
    let chain = |e: crate::cohort::CohortError| crate::error_chain(&e);
    let runs = report::read_runs(file).map_err(chain)?;
    let built = report::build(&runs).map_err(chain)?;
    let cohort = report::read_metadata(file).map_err(chain).and_then(|meta| {
        let cohort = Cohort::parse(meta.plan_toml, file).map_err(chain)?;
        if cohort.plan_sha256 != meta.plan_sha256 {
            return Err(format!(
                "the plan's subjects table changed since the cohort ran (SHA-256 {} now, {} then): its runs cannot be reopened as they ran",
                cohort.plan_sha256, meta.plan_sha256
            ));
        }
        Ok(cohort)
    });
    Ok(OpenCohort {
        file: file.to_path_buf(),
        runs,
        report: built,
        cohort,
    })
}

impl Panel for CohortPanel {
    /// The Cohort tab; asks for a run's set-up to be applied when the user
    /// opens one.
    fn ui(&mut self, _ctx: &FrameCtx<'_>, ui: &mut egui::Ui) -> Vec<Action> {
        cohort_ui(self, ui)
            .map(|c| Action::ApplySetup(Box::new(c)))
            .into_iter()
            .collect()
    }
}

const DOT: Color32 = Color32::from_rgb(40, 110, 180);
const MEAN: Color32 = Color32::from_rgb(200, 60, 40);
const PUBLISHED: Color32 = Color32::from_rgb(30, 150, 80);

fn file_row(state: &mut CohortPanel, ui: &mut egui::Ui) {
    ui.horizontal(|ui| {
        ui.label("Cohort table:");
        ui.add(
            egui::TextEdit::singleline(&mut state.path)
                .hint_text("results/cohort.parquet")
                .desired_width(320.0),
        );
        if ui.button("Open").clicked() {
            let path = state.path.trim().to_string();
            state.open(Path::new(&path));
        }
    });
    if let Some(e) = &state.error {
        error_label(ui, e);
    }
}

/// The tab. Returns the set-up of a run the user opened.
fn cohort_ui(state: &mut CohortPanel, ui: &mut egui::Ui) -> Option<SimConfig> {
    file_row(state, ui);
    let open = state.open.as_ref()?;
    let families = &open.report.families;
    if families.is_empty() {
        ui.label("The table has no runs.");
        return None;
    }
    let mut family = state.family.min(families.len() - 1);
    let mut measure = state.measure;
    ui.horizontal_wrapped(|ui| {
        ui.label(format!(
            "{} runs of {} subjects.",
            open.report.runs, open.report.subjects
        ));
        egui::ComboBox::from_id_salt("cohort_family")
            .selected_text(&families[family].family)
            .show_ui(ui, |ui| {
                for (k, f) in families.iter().enumerate() {
                    ui.selectable_value(&mut family, k, &f.family);
                }
            });
        let measures = &families[family].measures;
        measure = measure.min(measures.len().saturating_sub(1));
        egui::ComboBox::from_id_salt("cohort_measure")
            .selected_text(measures.get(measure).map_or("", |m| m.label()))
            .show_ui(ui, |ui| {
                for (k, m) in measures.iter().enumerate() {
                    ui.selectable_value(&mut measure, k, m.label());
                }
            });
        if let Err(e) = &open.cohort {
            error_label(ui, e);
        }
    });
    if family != state.family {
        measure = default_measure(&families[family]);
    }
    state.family = family;
    state.measure = measure;
    let f = &families[family];
    let &m = f.measures.get(measure)?;
    // The plot on the left, the family's runs beside it to pick from.
    let avail = ui.available_size();
    let height = avail.y.max(90.0);
    let mut picked = None;
    ui.horizontal_top(|ui| {
        ui.allocate_ui(egui::vec2(avail.x * 0.55, height), |ui| {
            distribution_plot(ui, f, m, measure, height);
        });
        ui.separator();
        ui.vertical(|ui| {
            ui.set_max_height(height);
            picked = runs_table(ui, &open.runs, &f.family, m);
        });
    });
    match picked.map(|run| state.config_of(run)) {
        Some(Ok(config)) => Some(config),
        Some(Err(e)) => {
            state.error = Some(e);
            None
        }
        None => None,
    }
}

/// Each load a column of dots (one per subject), the mean +- SD beside it,
/// the published mean as a line where there is one.
fn distribution_plot(
    ui: &mut egui::Ui,
    f: &report::FamilyReport,
    m: Measure,
    k: usize,
    height: f32,
) {
    let published = report::published(&f.family, &f.group, m, f64::NAN);
    Plot::new("cohort_distribution")
        .height(height)
        // The measure is named in the box above the plot.
        .x_axis_label("load (%)")
        .allow_scroll(false)
        .show(ui, |plot| {
            for (c, load) in f.loads.iter().enumerate() {
                let x = if load.load_percent.is_nan() {
                    c as f64
                } else {
                    load.load_percent
                };
                let pts: Vec<[f64; 2]> = load.values[k]
                    .iter()
                    .enumerate()
                    .map(|(j, v)| [x + ((j as f64 * 0.618_034).fract() - 0.5) * 1.6, *v])
                    .collect();
                plot.points(
                    Points::new(format!("{} runs", f.family), PlotPoints::from(pts))
                        .color(DOT)
                        .radius(3.0),
                );
                let s = &load.summaries[k];
                if s.n > 0 {
                    let sd = if s.sd.is_finite() { s.sd } else { 0.0 };
                    plot.line(
                        egui_plot::Line::new(
                            "mean +- SD",
                            PlotPoints::from(vec![[x + 1.5, s.mean - sd], [x + 1.5, s.mean + sd]]),
                        )
                        .color(MEAN)
                        .width(2.0),
                    );
                    plot.points(
                        Points::new("mean +- SD", PlotPoints::from(vec![[x + 1.5, s.mean]]))
                            .color(MEAN)
                            .radius(4.0),
                    );
                }
            }
            if let Some(value) = report::published_mean(f, m) {
                plot.hline(HLine::new(format!("published: {published}"), value).color(PUBLISHED));
            }
        });
}

/// The family's runs, each with a button that opens it; returns the run
/// picked.
fn runs_table(ui: &mut egui::Ui, runs: &[ReportRun], family: &str, m: Measure) -> Option<i64> {
    let mut picked = None;
    egui::ScrollArea::vertical()
        .id_salt("cohort_runs")
        .show(ui, |ui| {
            egui::Grid::new("cohort_runs_grid")
                .striped(true)
                .num_columns(6)
                .show(ui, |ui| {
                    for h in ["", "run", "subject", "load %", "held (min)", m.label()] {
                        ui.strong(h);
                    }
                    ui.end_row();
                    for r in runs.iter().filter(|r| r.family == family) {
                        if ui
                            .small_button("Open")
                            .on_hover_text("make this run the current set-up and step it")
                            .clicked()
                        {
                            picked = Some(r.run);
                        }
                        ui.label(r.run.to_string());
                        ui.label(&r.subject);
                        ui.label(format!("{}", r.load_percent));
                        ui.label(format!("{:.2}", r.duration_s / 60.0));
                        ui.label(format!("{:.3}", m.of(r)));
                        ui.end_row();
                    }
                });
        });
    picked
}
