//! Recruitment analysis by region (the trunk study's outcome measures):
//! each region's summed muscle force over time, normalised to the control
//! run; ratios between regions (upper back / lower back, abdomen / lower
//! back) in both runs and normalised; their values over the first and last
//! tenth of the exercise; and whether watched muscle groups (rectus
//! abdominis, the obliques) become active in either run.
//!
//! A window's normalised value is the ratio of the window's mean forces
//! (fatigued over control), not the mean of the per-step ratios: in a
//! dynamic trial the control force passes near zero in the unloaded phases,
//! where per-step ratios are noise.

use super::history::{ratio, History, RunRecord, StepRecord};
use serde::Serialize;

/// The watched groups that are abdominal muscles (the study's abdominal
/// co-activation: rectus abdominis and the obliques).
pub const ABDOMINAL_GROUPS: [&str; 3] =
    ["rectus_abdominis", "obliquus_externus", "obliquus_internus"];

/// What the analysis looks at. The defaults name the built-in trunk model's
/// regions and muscles.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionAnalysisSpec {
    /// Region ratios (numerator, denominator) to follow.
    pub ratios: Vec<(String, String)>,
    /// Muscle groups whose activation is reported: (group name, region,
    /// muscle-name prefixes). A muscle belongs to a group when it is in the
    /// region and its name starts with one of the prefixes.
    pub watched_groups: Vec<(String, String, Vec<String>)>,
    /// Activity above which a muscle counts as active (0.01 = 1 %).
    pub active_threshold: f64,
    /// Length of the start and end windows as a fraction of the run (0.1 = a tenth).
    pub window_fraction: f64,
}

impl Default for RegionAnalysisSpec {
    fn default() -> Self {
        let s = |x: &str| x.to_string();
        Self {
            ratios: vec![
                (s("upper_back"), s("lower_back")),
                (s("abdomen"), s("lower_back")),
            ],
            watched_groups: vec![
                (s("rectus_abdominis"), s("abdomen"), vec![s("rect_abd")]),
                (s("obliquus_externus"), s("abdomen"), vec![s("EO")]),
                (
                    s("obliquus_internus"),
                    s("obliquus_internus"),
                    vec![s("IO")],
                ),
                (s("trapezius"), s("upper_back"), vec![s("TRAP")]),
            ],
            active_threshold: 0.01,
            window_fraction: 0.1,
        }
    }
}

/// Mean values over one window of the run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WindowValues {
    /// Mean over the window, fatigued run.
    pub fatigued: f64,
    /// Mean over the window, control run.
    pub control: f64,
    /// `fatigued / control` (1 when both are zero).
    pub normalised: f64,
}

/// One region's summed muscle force.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RegionForces {
    pub region: String,
    /// Summed force per step (N), fatigued run.
    #[serde(skip_serializing)]
    pub fatigued_n: Vec<f64>,
    /// Summed force per step (N), control run.
    #[serde(skip_serializing)]
    pub control_n: Vec<f64>,
    /// Fatigued over control per step.
    #[serde(skip_serializing)]
    pub normalised: Vec<f64>,
    /// Mean forces (N) and their ratio over the first window.
    pub first_window: WindowValues,
    /// The same over the last window.
    pub last_window: WindowValues,
    /// Moment about the analysis's `moment_coordinate` that the region's
    /// muscles supply per step, sum of r_ij f_i (N m), fatigued run; empty
    /// without a moment coordinate.
    #[serde(skip_serializing)]
    pub fatigued_moment_n_m: Vec<f64>,
    /// The same, control run.
    #[serde(skip_serializing)]
    pub control_moment_n_m: Vec<f64>,
    /// Mean moments (N m) and their ratio over the first window.
    pub moment_first_window: Option<WindowValues>,
    /// The same over the last window.
    pub moment_last_window: Option<WindowValues>,
}

/// A ratio between two regions' summed forces.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RegionRatio {
    pub numerator: String,
    pub denominator: String,
    /// Ratio per step, fatigued run.
    #[serde(skip_serializing)]
    pub fatigued: Vec<f64>,
    /// Ratio per step, control run.
    #[serde(skip_serializing)]
    pub control: Vec<f64>,
    /// Fatigued ratio over control ratio per step.
    #[serde(skip_serializing)]
    pub normalised: Vec<f64>,
    /// Ratio of the window's mean forces in each run, and their quotient.
    pub first_window: WindowValues,
    pub last_window: WindowValues,
}

/// Activation of a watched muscle group.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GroupActivation {
    pub group: String,
    /// The group's muscles in the model.
    pub muscles: Vec<String>,
    /// Largest activity of any of them at any step, fatigued run.
    pub peak_activity_fatigued: f64,
    /// The same, control run.
    pub peak_activity_control: f64,
    /// Peak activity above the threshold in the fatigued run.
    pub active_fatigued: bool,
    /// Peak activity above the threshold in the control run.
    pub active_control: bool,
    /// The group's muscles whose activity exceeds the threshold at some
    /// step of either run.
    pub active_muscles: Vec<String>,
}

/// The recruitment analysis of one simulation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RegionAnalysis {
    /// Time of each step (s).
    #[serde(skip_serializing)]
    pub t_s: Vec<f64>,
    /// The first window: records with t <= `first_window_end_s`.
    pub first_window_end_s: f64,
    /// The last window: records with t >= `last_window_start_s`.
    pub last_window_start_s: f64,
    pub active_threshold: f64,
    /// The coordinate whose moment contributions by region the regions
    /// carry (`moment_*`): who holds the joint.
    pub moment_coordinate: Option<String>,
    /// Every region of the model, in the history's order.
    pub regions: Vec<RegionForces>,
    /// The spec's ratios whose regions the model has.
    pub ratios: Vec<RegionRatio>,
    /// The spec's watched groups that have muscles in the model.
    pub groups: Vec<GroupActivation>,
}

impl RegionAnalysis {
    /// The analysis with the default spec; `None` for an empty history.
    pub fn of(history: &History) -> Option<RegionAnalysis> {
        Self::with_spec(history, &RegionAnalysisSpec::default())
    }

    /// The analysis with a chosen spec; `None` for an empty history.
    pub fn with_spec(history: &History, spec: &RegionAnalysisSpec) -> Option<RegionAnalysis> {
        let first = history.records.first()?;
        let last = history.records.last()?;
        let span = last.t_s - first.t_s;
        let window = spec.window_fraction.clamp(0.0, 1.0) * span;
        let first_end = first.t_s + window;
        let last_start = last.t_s - window;
        // A window holds at least one record, so a one-step run still reports.
        let in_first = |r: &StepRecord| r.t_s <= first_end + 1e-9;
        let in_last = |r: &StepRecord| r.t_s >= last_start - 1e-9;
        let t_s: Vec<f64> = history.records.iter().map(|r| r.t_s).collect();

        // Per-step (fatigued, control) values of region `k` of a per-region
        // field of the run records (forces or moments).
        let series = |k: usize, field: fn(&RunRecord) -> &Vec<f64>| -> (Vec<f64>, Vec<f64>) {
            history
                .records
                .iter()
                .map(|r| {
                    (
                        field(&r.fatigued).get(k).copied().unwrap_or(0.0),
                        field(&r.control).get(k).copied().unwrap_or(0.0),
                    )
                })
                .unzip()
        };
        let window_mean = |values: &[f64], select: &dyn Fn(&StepRecord) -> bool| -> f64 {
            let (sum, n) = history
                .records
                .iter()
                .zip(values)
                .filter(|(r, _)| select(r))
                .fold((0.0, 0usize), |(s, n), (_, v)| (s + v, n + 1));
            if n > 0 {
                sum / n as f64
            } else {
                0.0
            }
        };
        let values = |fat: &[f64], ctl: &[f64], select: &dyn Fn(&StepRecord) -> bool| {
            let (f, c) = (window_mean(fat, select), window_mean(ctl, select));
            WindowValues {
                fatigued: f,
                control: c,
                normalised: ratio(f, c),
            }
        };

        let regions: Vec<RegionForces> = history
            .regions
            .iter()
            .enumerate()
            .map(|(k, name)| {
                let (fatigued_n, control_n) = series(k, |r| &r.region_force_n);
                let (fatigued_moment_n_m, control_moment_n_m) =
                    if history.moment_coordinate.is_some() {
                        series(k, |r| &r.region_moment_n_m)
                    } else {
                        (Vec::new(), Vec::new())
                    };
                let moment_window = |select: &dyn Fn(&StepRecord) -> bool| {
                    history
                        .moment_coordinate
                        .as_ref()
                        .map(|_| values(&fatigued_moment_n_m, &control_moment_n_m, select))
                };
                let normalised = fatigued_n
                    .iter()
                    .zip(&control_n)
                    .map(|(&f, &c)| ratio(f, c))
                    .collect();
                RegionForces {
                    region: name.clone(),
                    first_window: values(&fatigued_n, &control_n, &in_first),
                    last_window: values(&fatigued_n, &control_n, &in_last),
                    moment_first_window: moment_window(&in_first),
                    moment_last_window: moment_window(&in_last),
                    fatigued_moment_n_m,
                    control_moment_n_m,
                    fatigued_n,
                    control_n,
                    normalised,
                }
            })
            .collect();

        let find = |name: &str| regions.iter().find(|r| r.region == name);
        let ratios = spec
            .ratios
            .iter()
            .filter_map(|(num, den)| {
                let (a, b) = (find(num)?, find(den)?);
                let per_step = |x: &[f64], y: &[f64]| -> Vec<f64> {
                    x.iter().zip(y).map(|(&p, &q)| ratio(p, q)).collect()
                };
                let fatigued = per_step(&a.fatigued_n, &b.fatigued_n);
                let control = per_step(&a.control_n, &b.control_n);
                let normalised = per_step(&fatigued, &control);
                let window = |wa: &WindowValues, wb: &WindowValues| {
                    let f = ratio(wa.fatigued, wb.fatigued);
                    let c = ratio(wa.control, wb.control);
                    WindowValues {
                        fatigued: f,
                        control: c,
                        normalised: ratio(f, c),
                    }
                };
                Some(RegionRatio {
                    numerator: num.clone(),
                    denominator: den.clone(),
                    first_window: window(&a.first_window, &b.first_window),
                    last_window: window(&a.last_window, &b.last_window),
                    fatigued,
                    control,
                    normalised,
                })
            })
            .collect();

        let groups = spec
            .watched_groups
            .iter()
            .filter_map(|(group, region, prefixes)| {
                let idx: Vec<usize> = (0..history.muscle_names.len())
                    .filter(|&i| {
                        history.muscle_regions.get(i) == Some(region)
                            && prefixes
                                .iter()
                                .any(|p| history.muscle_names[i].starts_with(p.as_str()))
                    })
                    .collect();
                if idx.is_empty() {
                    return None;
                }
                let peak = |control: bool| {
                    history
                        .records
                        .iter()
                        .flat_map(|r| {
                            let run = if control { &r.control } else { &r.fatigued };
                            idx.iter().filter_map(|&i| run.activity.get(i).copied())
                        })
                        .fold(0.0, f64::max)
                };
                let (pf, pc) = (peak(false), peak(true));
                let active_muscles = idx
                    .iter()
                    .filter(|&&i| {
                        history.records.iter().any(|r| {
                            [&r.fatigued, &r.control].iter().any(|run| {
                                run.activity
                                    .get(i)
                                    .is_some_and(|&a| a > spec.active_threshold)
                            })
                        })
                    })
                    .map(|&i| history.muscle_names[i].clone())
                    .collect();
                Some(GroupActivation {
                    group: group.clone(),
                    muscles: idx
                        .iter()
                        .map(|&i| history.muscle_names[i].clone())
                        .collect(),
                    peak_activity_fatigued: pf,
                    peak_activity_control: pc,
                    active_fatigued: pf > spec.active_threshold,
                    active_control: pc > spec.active_threshold,
                    active_muscles,
                })
            })
            .collect();

        Some(RegionAnalysis {
            t_s,
            first_window_end_s: first_end,
            last_window_start_s: last_start,
            active_threshold: spec.active_threshold,
            moment_coordinate: history.moment_coordinate.clone(),
            regions,
            ratios,
            groups,
        })
    }

    pub fn region(&self, name: &str) -> Option<&RegionForces> {
        self.regions.iter().find(|r| r.region == name)
    }

    pub fn ratio(&self, numerator: &str, denominator: &str) -> Option<&RegionRatio> {
        self.ratios
            .iter()
            .find(|r| r.numerator == numerator && r.denominator == denominator)
    }

    /// The watched abdominal groups (rectus abdominis and the obliques),
    /// without the other watched groups such as the trapezius.
    pub fn abdominal_groups(&self) -> impl Iterator<Item = &GroupActivation> {
        self.groups
            .iter()
            .filter(|g| ABDOMINAL_GROUPS.contains(&g.group.as_str()))
    }

    pub fn group(&self, name: &str) -> Option<&GroupActivation> {
        self.groups.iter().find(|g| g.group == name)
    }
}
