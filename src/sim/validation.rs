//! The study's elbow trials (SCIENCE.md section 6) run on the built-in arm,
//! with the published figures beside ours. `myofatigue validate` prints this
//! and keeps it in `docs/validation.md`.

use super::config::SimConfig;
use super::error::SimError;
use super::history::History;
use super::simulation::Simulation;
use super::summary::RunSummary;
use crate::model::{Sex, Subject, SubjectLengths};
use crate::protocol::{LoadedPhase, Protocol, ProtocolKind, ResistDirection};

/// Which muscle group a trial loads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ElbowGroup {
    Biceps,
    Triceps,
}

impl ElbowGroup {
    pub fn region(self) -> &'static str {
        match self {
            ElbowGroup::Biceps => "arm_flexor",
            ElbowGroup::Triceps => "arm_extensor",
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            ElbowGroup::Biceps => "biceps",
            ElbowGroup::Triceps => "triceps",
        }
    }
    fn resist(self) -> ResistDirection {
        match self {
            ElbowGroup::Biceps => ResistDirection::Flexion,
            ElbowGroup::Triceps => ResistDirection::Extension,
        }
    }
    /// Name prefix of the measured muscle's heads in the built-in arm.
    pub fn muscle_prefix(self) -> &'static str {
        match self {
            ElbowGroup::Biceps => "BIC",
            ElbowGroup::Triceps => "TRI",
        }
    }
    /// The study's mean kinetic strength factor of this group's subjects.
    pub fn strength_factor(self) -> f64 {
        match self {
            ElbowGroup::Biceps => 2.34,
            ElbowGroup::Triceps => 1.53,
        }
    }
    /// Published mean endurance times (min) at 30, 40, 50, 60 %.
    pub fn endurance_min(self) -> [(f64, f64); 4] {
        match self {
            ElbowGroup::Biceps => [(30.0, 2.44), (40.0, 1.86), (50.0, 1.53), (60.0, 1.28)],
            ElbowGroup::Triceps => [(30.0, 3.27), (40.0, 1.55), (50.0, 1.21), (60.0, 1.10)],
        }
    }
    /// Published standard deviations of the endurance times (min), in the
    /// order of [`ElbowGroup::endurance_min`].
    pub fn endurance_sd_min(self) -> [f64; 4] {
        match self {
            ElbowGroup::Biceps => [1.56, 1.22, 0.90, 0.91],
            ElbowGroup::Triceps => [1.84, 0.59, 0.43, 0.38],
        }
    }
    /// Published mean state of fatigue at the end of the isometric trials (%).
    pub fn published_sof_percent(self) -> f64 {
        match self {
            ElbowGroup::Biceps => 100.7,
            ElbowGroup::Triceps => 89.3,
        }
    }
    /// Published MVC force at the wrist of the group's subjects (N): mean
    /// and standard deviation.
    pub fn published_mvc_force_n(self) -> (f64, f64) {
        match self {
            ElbowGroup::Biceps => (430.75, 102.32),
            ElbowGroup::Triceps => (301.85, 80.95),
        }
    }
    /// Published ranges of activity rise and capacity loss (fractions).
    pub fn published_ranges(self) -> ((f64, f64), (f64, f64)) {
        match self {
            ElbowGroup::Biceps => ((0.10, 0.15), (0.10, 0.10)),
            ElbowGroup::Triceps => ((0.05, 0.10), (0.10, 0.15)),
        }
    }
}

/// The study's mean subject (20 men: 181.4 cm, 80.1 kg, upper arm 33.9 cm,
/// forearm 26.7 cm, thorax 64.8 cm) with a group's strength factor.
pub fn study_subject(strength_factor: f64) -> Subject {
    Subject {
        sex: Sex::Male,
        height_m: 1.814,
        mass_kg: 80.1,
        lengths: SubjectLengths {
            upper_arm_m: Some(0.339),
            forearm_m: Some(0.267),
            thorax_m: Some(0.648),
            ..Default::default()
        },
        strength_factor,
        fat_fraction: None,
    }
}

/// How a trial moves the joint (the elbow, or the trunk in
/// `validation_trunk`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Contraction {
    /// Held at one angle.
    Isometric,
    /// Flexed and extended through the study's range.
    Dynamic,
}

impl Contraction {
    /// Both, isometric first (the report's order).
    pub const ALL: [Contraction; 2] = [Contraction::Isometric, Contraction::Dynamic];
}

/// A study elbow trial on the built-in arm.
pub fn elbow_trial_config(
    group: ElbowGroup,
    contraction: Contraction,
    load_percent: f64,
    duration_s: f64,
    dt_s: f64,
) -> SimConfig {
    let mut c = SimConfig::elbow_isometric(load_percent, duration_s);
    if contraction == Contraction::Dynamic {
        c.protocol = Protocol::elbow_dynamic(load_percent, duration_s);
        if let ProtocolKind::Dynamic { loaded_phase, .. } = &mut c.protocol.kind {
            // Each group is loaded in its concentric phase.
            *loaded_phase = match group {
                ElbowGroup::Biceps => LoadedPhase::Flexion,
                ElbowGroup::Triceps => LoadedPhase::Extension,
            };
        }
    }
    c.protocol.resist = group.resist();
    c.subject = study_subject(group.strength_factor());
    c.dt_s = dt_s;
    c
}

/// Our figures for one trial.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialResult {
    pub group: ElbowGroup,
    pub dynamic: bool,
    pub load_percent: f64,
    pub duration_s: f64,
    /// Rise of the loaded muscles' activity (isometric: start to end;
    /// dynamic: mean over the first cycle to mean over the last).
    pub activity_change: f64,
    /// Capacity loss of the loaded muscles over the trial.
    pub capacity_loss: f64,
    /// The same two figures for the muscle the study measured (biceps or
    /// triceps brachii: the heads named by [`ElbowGroup::muscle_prefix`]).
    pub muscle_activity_change: f64,
    pub muscle_capacity_loss: f64,
    /// Mean state of fatigue of the loaded muscles at the end (%).
    pub state_of_fatigue_percent: f64,
}

/// Activity of a group of muscles over a time range: their summed force
/// over their summed current strength.
pub fn mean_group_activity(
    history: &History,
    select: impl Fn(usize) -> bool,
    from_s: f64,
    to_s: f64,
) -> f64 {
    let idx: Vec<usize> = (0..history.muscle_names.len())
        .filter(|&i| select(i))
        .collect();
    let (mut num, mut den) = (0.0, 0.0);
    for r in history.range(from_s, to_s) {
        for &i in &idx {
            num += r.fatigued.force_n[i];
            den += r.fatigued.f_cem_n[i];
        }
    }
    if den > 0.0 {
        num / den
    } else {
        0.0
    }
}

/// Run one trial and measure it.
pub fn run_trial(
    group: ElbowGroup,
    contraction: Contraction,
    load_percent: f64,
    duration_s: f64,
    dt_s: f64,
) -> Result<TrialResult, SimError> {
    let mut sim = Simulation::new(elbow_trial_config(
        group,
        contraction,
        load_percent,
        duration_s,
        dt_s,
    ))?;
    sim.run_to_end()?;
    measure_elbow(&sim, group, contraction, load_percent)
}

/// The figures of a finished elbow trial of `group` (the loaded region's
/// muscles and the measured muscle's heads); `load_percent` is reported
/// as given.
pub fn measure_elbow(
    sim: &Simulation,
    group: ElbowGroup,
    contraction: Contraction,
    load_percent: f64,
) -> Result<TrialResult, SimError> {
    let dynamic = contraction == Contraction::Dynamic;
    let duration_s = sim.config().protocol.duration_s;
    let summary = RunSummary::of(sim.history()).ok_or(SimError::NoStepRecorded)?;
    let region = group.region();
    let prefix = group.muscle_prefix();
    let h = sim.history();
    let (iso_act, loss, sof) =
        summary
            .region_changes(region, 0.05)
            .ok_or_else(|| SimError::NoRegionCarriesLoad {
                region: region.to_string(),
            })?;
    let (muscle_iso_act, muscle_loss, _) = summary
        .changes_where(|m| m.region == region && m.name.starts_with(prefix), 0.05)
        .ok_or_else(|| SimError::NoMuscleCarriesLoad {
            prefix: prefix.to_string(),
        })?;
    let in_region = |i: usize| h.muscle_regions[i] == region;
    let in_muscle = |i: usize| in_region(i) && h.muscle_names[i].starts_with(prefix);
    let (activity_change, muscle_activity_change) = if dynamic {
        let cycle = sim.config().protocol.cycle_s().unwrap_or(duration_s);
        let change = |select: &dyn Fn(usize) -> bool| {
            mean_group_activity(h, select, duration_s - cycle, duration_s)
                / mean_group_activity(h, select, 0.0, cycle)
                - 1.0
        };
        (change(&in_region), change(&in_muscle))
    } else {
        (iso_act, muscle_iso_act)
    };
    Ok(TrialResult {
        group,
        dynamic,
        load_percent,
        duration_s,
        activity_change,
        capacity_loss: loss,
        muscle_activity_change,
        muscle_capacity_loss: muscle_loss,
        state_of_fatigue_percent: sof,
    })
}

/// The model's maximum force against the study's MVC force, per group.
#[derive(Debug, Clone, PartialEq)]
pub struct MvcComparison {
    pub group: ElbowGroup,
    /// Maximum force at the load node at 90 deg with the study's factor (N).
    pub force_n: f64,
    /// The strength factor that gives the published mean MVC force.
    pub calibrated_factor: f64,
}

/// The model's MVC at the study's strength factors, and the factors that
/// would match the published MVC forces ([`super::calibrate_strength_factor`]).
pub fn run_elbow_mvc() -> Result<Vec<MvcComparison>, SimError> {
    [ElbowGroup::Biceps, ElbowGroup::Triceps]
        .into_iter()
        .map(|group| {
            let config = elbow_trial_config(group, Contraction::Isometric, 50.0, 1.0, 0.01);
            Ok(MvcComparison {
                group,
                force_n: super::mvc_force_n(&config)?,
                calibrated_factor: super::calibrate_strength_factor(
                    &config,
                    group.published_mvc_force_n().0,
                )?,
            })
        })
        .collect()
}

/// All elbow trials: isometric at each load for its published mean
/// endurance time, and dynamic at the same loads and durations.
pub fn run_elbow_validation(dt_s: f64) -> Result<Vec<TrialResult>, SimError> {
    let mut out = Vec::new();
    for group in [ElbowGroup::Biceps, ElbowGroup::Triceps] {
        for contraction in Contraction::ALL {
            for (load, minutes) in group.endurance_min() {
                out.push(run_trial(group, contraction, load, minutes * 60.0, dt_s)?);
            }
        }
    }
    Ok(out)
}

/// The report as Markdown.
pub fn elbow_markdown(results: &[TrialResult], mvc: &[MvcComparison], dt_s: f64) -> String {
    let mut s = String::new();
    s.push_str("## Elbow study\n\n");
    s.push_str(&format!(
        "Built-in arm scaled to the study's mean subject (1.814 m, 80.1 kg, upper arm 0.339 m, forearm 0.267 m) with the groups' strength factors (biceps 2.34, triceps 1.53); elbow at 90 deg, force at `hand_load` 0.15 m distal of the elbow, normal to the forearm; load in percent of the model's maximum torque at the pose; polynomial recruitment p = 3; study fatigue model (a = 0.003182, R = 0.04 1/s, elbow MET with c = 0.95); dt = {dt_s} s. Figures are for the muscle the study measured (biceps or triceps brachii, its heads in the model) and, in brackets, for all loaded elbow flexors or extensors (peak activity >= 5 % in the control run), weighted by their peak force.\n\n"
    ));
    for group in [ElbowGroup::Biceps, ElbowGroup::Triceps] {
        let ((a_lo, a_hi), (c_lo, c_hi)) = group.published_ranges();
        let range = |lo: f64, hi: f64| {
            if (hi - lo).abs() < 1e-12 {
                format!("about {:.0} %", lo * 100.0)
            } else {
                format!("{:.0}-{:.0} %", lo * 100.0, hi * 100.0)
            }
        };
        s.push_str(&format!(
            "### {} (isometric, held for the published mean endurance time)\n\n",
            group.name()
        ));
        s.push_str(&format!("| load | held for (published endurance time) | activity rise: {m} (elbow {g}s) | published | capacity loss: {m} (elbow {g}s) | published | state of fatigue: ours |\n|---|---|---|---|---|---|---|\n", m = group.name(), g = if group == ElbowGroup::Biceps { "flexor" } else { "extensor" }));
        let iso: Vec<&TrialResult> = results
            .iter()
            .filter(|r| r.group == group && !r.dynamic)
            .collect();
        for r in &iso {
            s.push_str(&format!(
                "| {:.0} % | {:.2} min | +{:.1} % (+{:.1} %) | {} | -{:.1} % (-{:.1} %) | {} | {:.1} % |\n",
                r.load_percent,
                r.duration_s / 60.0,
                r.muscle_activity_change * 100.0,
                r.activity_change * 100.0,
                range(a_lo, a_hi),
                r.muscle_capacity_loss * 100.0,
                r.capacity_loss * 100.0,
                range(c_lo, c_hi),
                r.state_of_fatigue_percent
            ));
        }
        let mean_sof =
            iso.iter().map(|r| r.state_of_fatigue_percent).sum::<f64>() / iso.len().max(1) as f64;
        s.push_str(&format!(
            "\nMean state of fatigue: ours {:.1} %, published {:.1} %.\n\n",
            mean_sof,
            group.published_sof_percent()
        ));
        if let Some(m) = mvc.iter().find(|m| m.group == group) {
            let (mean, sd) = group.published_mvc_force_n();
            s.push_str(&format!(
                "Maximum force at `hand_load` (the model's MVC at 90 deg) with the study's factor {}: ours {:.0} N, published MVC force {mean} +- {sd} N. On this model the factor {:.2} gives the published mean (`sim::calibrate_strength_factor`). Loads are percentages of the model's own maximum, so activities and fatigue follow the percentage; the forces in newtons are {:.1} times the subjects'.\n\n",
                group.strength_factor(),
                m.force_n,
                m.calibrated_factor,
                m.force_n / mean
            ));
        }
        s.push_str(&format!(
            "### {} (dynamic, 35-145 deg at 60 deg/s, same loads and durations)\n\n",
            group.name()
        ));
        s.push_str(&format!("| load | duration | activity change, first to last cycle: {} (region) | published |\n|---|---|---|---|\n", group.name()));
        for r in results.iter().filter(|r| r.group == group && r.dynamic) {
            s.push_str(&format!(
                "| {:.0} % | {:.2} min | {:+.1} % ({:+.1} %) | no significant change |\n",
                r.load_percent,
                r.duration_s / 60.0,
                r.muscle_activity_change * 100.0,
                r.activity_change * 100.0
            ));
        }
        s.push_str(&differences(group, results));
        s.push('\n');
    }
    s
}

/// One sentence per difference between our figures and the published ones.
fn differences(group: ElbowGroup, results: &[TrialResult]) -> String {
    let iso: Vec<&TrialResult> = results
        .iter()
        .filter(|r| r.group == group && !r.dynamic)
        .collect();
    let dynamic: Vec<&TrialResult> = results
        .iter()
        .filter(|r| r.group == group && r.dynamic)
        .collect();
    if iso.is_empty() {
        return String::new();
    }
    let range = |v: &dyn Fn(&TrialResult) -> f64, rs: &[&TrialResult]| {
        let lo = rs.iter().map(|r| v(r)).fold(f64::INFINITY, f64::min) * 100.0;
        let hi = rs.iter().map(|r| v(r)).fold(f64::NEG_INFINITY, f64::max) * 100.0;
        (lo, hi)
    };
    let ((a_lo, a_hi), (c_lo, c_hi)) = group.published_ranges();
    let (act_lo, act_hi) = range(&|r| r.muscle_activity_change, &iso);
    let (cap_lo, cap_hi) = range(&|r| r.muscle_capacity_loss, &iso);
    let mean_sof = iso.iter().map(|r| r.state_of_fatigue_percent).sum::<f64>() / iso.len() as f64;
    let (sof_lo, sof_hi) = range(&|r| r.state_of_fatigue_percent / 100.0, &iso);
    let mut s = format!("\n**Differences ({}).**\n\n", group.name());
    let compare = |ours_lo: f64, ours_hi: f64, pub_lo: f64, pub_hi: f64| {
        if ours_lo > pub_hi * 100.0 + 0.5 {
            "above"
        } else if ours_hi < pub_lo * 100.0 - 0.5 {
            "below"
        } else {
            "within or overlapping"
        }
    };
    s.push_str(&format!(
        "- Activity rise: ours {act_lo:.1}-{act_hi:.1} %, {} the published {:.0}-{:.0} %. With the force held constant, E10/E11 make a muscle's activity rise as 1/(1 - capacity loss), so a rise below the capacity loss, as published, needs load to move to less tired synergists; in our arm the {} heads tire together with their synergists and little load moves.\n",
        compare(act_lo, act_hi, a_lo, a_hi),
        a_lo * 100.0,
        a_hi * 100.0,
        group.name()
    ));
    s.push_str(&format!(
        "- Capacity loss: ours {cap_lo:.1}-{cap_hi:.1} %, {} the published {}. The loss is close to a x activity x time (E11); at x % of the maximum torque our loaded muscles work at about x % or more (the maximum is set by min/max recruitment, the trial by p = 3, which does not equalise activities){}.\n",
        compare(cap_lo, cap_hi, c_lo, c_hi),
        if (c_hi - c_lo).abs() < 1e-12 { format!("about {:.0} %", c_lo * 100.0) } else { format!("{:.0}-{:.0} %", c_lo * 100.0, c_hi * 100.0) },
        match group {
            ElbowGroup::Triceps => "; the published 30 % endurance time (3.27 min) is twice the 40 % one, which gives the largest loss at 30 %",
            ElbowGroup::Biceps => "; since the published endurance times fall with load about as fast as the activity rises, the loss is nearly the same at every load, as published",
        }
    ));
    s.push_str(&format!(
        "- State of fatigue: our mean {mean_sof:.1} % against the published {:.1} %, ranging from {:.0} % to {:.0} % over the loads: E14 sums dt/MET(activity) over the published endurance time, and our activities at the higher loads exceed the load percentage, so MET is shorter and the sum larger there.\n",
        group.published_sof_percent(),
        sof_lo,
        sof_hi
    ));
    if !dynamic.is_empty() {
        let (d_lo, d_hi) = range(&|r| r.muscle_activity_change, &dynamic);
        s.push_str(&format!(
            "- Dynamic trials: our activity changes by {d_lo:+.1} to {d_hi:+.1} % from the first to the last cycle, against no significant change published; the unloaded return phase lets the muscles recover (E12) about as fast as the loaded phase tires them, so the change stays small, as published.\n"
        ));
    }
    s
}
