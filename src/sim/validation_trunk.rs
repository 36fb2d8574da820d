//! The study's trunk trials (SCIENCE.md sections 5 and 6) on the built-in
//! trunk model, with the published findings beside ours, and a scan of
//! recruitment criteria for abdominal co-activation. `myofatigue validate`
//! prints this after the elbow part and keeps it in `docs/validation.md`.

use super::config::{MaxTorque, SimConfig};
use super::error::SimError;
use super::history::History;
use super::loads::LoadGeometry;
use super::regions::RegionAnalysis;
use super::simulation::Simulation;
use super::summary::RunSummary;
use super::validation::Contraction;
use crate::dynamics::{inverse_dynamics, MotionState};
use crate::fatigue::{FatigueModelKind, StudyParams};
use crate::import::{resolve_model, resolve_source};
use crate::model::{Model, Sex, Subject};
use crate::protocol::{LoadDemand, Protocol, ProtocolKind};
use crate::recruitment::Criterion;
use glam::DVec3;

mod report;
pub use report::{
    run_trunk_report, trunk_markdown, TrunkValidation, COACTIVATION_SCAN_DT_S, DURATION_SCAN_S,
    STRENGTH_SCAN_FACTORS, STRENGTH_SCAN_LOAD_PERCENT,
};

/// Isometric loads of the study (percent of the maximum extension torque).
pub const TRUNK_ISOMETRIC_LOADS: [f64; 3] = [45.0, 50.0, 55.0];
/// Dynamic loads of the study.
pub const TRUNK_DYNAMIC_LOADS: [f64; 3] = [30.0, 35.0, 40.0];
/// Minimum peak control activity for a muscle to count as loaded in the
/// capacity-loss means.
const LOADED_ACTIVITY: f64 = 0.05;

/// The trunk study's mean subject (34 analysed: 177.8 cm, 75.1 kg; taken as
/// male) with its mean kinetic strength factor 1.22; segment lengths scale
/// by height (the study gives none).
pub fn trunk_study_subject() -> Subject {
    Subject {
        sex: Sex::Male,
        height_m: 1.778,
        mass_kg: 75.1,
        strength_factor: 1.22,
        ..Subject::default()
    }
}

/// A study trunk trial on the built-in trunk model (polynomial p = 3, study
/// fatigue model, computed maximum torque).
pub fn trunk_trial_config(
    contraction: Contraction,
    load_percent: f64,
    duration_s: f64,
    dt_s: f64,
) -> SimConfig {
    SimConfig {
        model: "trunk".into(),
        subject: trunk_study_subject(),
        protocol: match contraction {
            Contraction::Dynamic => Protocol::trunk_dynamic(load_percent, duration_s),
            Contraction::Isometric => Protocol::trunk_isometric(load_percent, duration_s),
        },
        fatigue: FatigueModelKind::default(),
        criterion: Criterion::default(),
        upper_bound: false,
        min_activation: true,
        dt_s,
        max_torque: MaxTorque::Computed,
    }
}

/// Whether a muscle of the trunk model is part of the erector spinae
/// (iliocostalis and longissimus; the multifidus is not).
pub fn is_erector_spinae(name: &str) -> bool {
    name.starts_with("IL_") || name.starts_with("LTpT_") || name.starts_with("LTpL_")
}

/// Our figures for one trunk trial.
#[derive(Debug, Clone, PartialEq)]
pub struct TrunkTrialResult {
    pub dynamic: bool,
    pub load_percent: f64,
    pub duration_s: f64,
    /// Maximum external extension torque at the start pose (N m).
    pub max_torque_n_m: f64,
    pub analysis: RegionAnalysis,
    /// Capacity loss of the loaded lower-back muscles (force-weighted mean).
    pub lower_back_capacity_loss: f64,
    /// Capacity loss of the loaded upper-back muscles.
    pub upper_back_capacity_loss: f64,
    /// Capacity loss of the loaded erector spinae: weighted mean and largest.
    pub erector_capacity_loss: f64,
    pub erector_capacity_loss_max: f64,
    /// Capacity loss of the erector spinae as one muscle: one minus the
    /// summed F_cem of all its elements over their summed F_max.
    pub erector_summed_capacity_loss: f64,
    /// Dynamic trials: the erector spinae's summed F_cem at the end of each
    /// unloaded (flexion) phase minus that at its start (N), per phase.
    pub unloaded_phase_fcem_change_n: Vec<f64>,
    /// Dynamic trials: erector spinae elements whose F_cem rose over at
    /// least one unloaded phase.
    pub erector_recovering: Vec<String>,
    /// Number of erector spinae elements in the model.
    pub erector_count: usize,
    /// Force-weighted mean activity (sum of f a over sum of f) of each
    /// region over the first tenth of the control run.
    pub region_start_activity: Vec<(String, f64)>,
    /// The muscle with the highest activity at the start of the control run
    /// and that activity.
    pub most_active_at_start: (String, f64),
    /// Dynamic trials: the moment the muscles must supply about L5/S1 in
    /// the unloaded phase (the pad's 1 N m plus the body's weight) at the
    /// two ends of the range (N m, extension positive).
    pub unloaded_l5s1_moment_n_m: (f64, f64),
    /// Dynamic trials: mean erector spinae activity over the last cycle over
    /// that over the first, minus 1.
    pub erector_activity_change: f64,
    /// The muscles outside the lower back whose mean force over the last
    /// tenth rises most above the control run's: (name, control N,
    /// fatigued N), largest rise first, at most [`TAKEOVER_MUSCLES`].
    pub takeover: Vec<(String, f64, f64)>,
}

/// How many muscles [`TrunkTrialResult::takeover`] lists.
pub const TAKEOVER_MUSCLES: usize = 6;

/// The muscles outside the lower back whose mean force over the records
/// from `from_s` on rises most above the control run's.
fn takeover(h: &History, from_s: f64) -> Vec<(String, f64, f64)> {
    let last: Vec<_> = h.records.iter().filter(|r| r.t_s >= from_s).collect();
    if last.is_empty() {
        return Vec::new();
    }
    let n = last.len() as f64;
    let mut rises: Vec<(String, f64, f64)> = (0..h.muscle_names.len())
        .filter(|&i| h.muscle_regions[i] != "lower_back")
        .map(|i| {
            let control = last.iter().map(|r| r.control.force_n[i]).sum::<f64>() / n;
            let fatigued = last.iter().map(|r| r.fatigued.force_n[i]).sum::<f64>() / n;
            (h.muscle_names[i].clone(), control, fatigued)
        })
        .filter(|(_, c, f)| f > c)
        .collect();
    // Largest rise first; rises equal to a micronewton (a left/right pair)
    // by name, so the order does not hang on rounding.
    let micro = |r: &(String, f64, f64)| ((r.2 - r.1) * 1e6).round();
    rises.sort_by(|a, b| micro(b).total_cmp(&micro(a)).then_with(|| a.0.cmp(&b.0)));
    rises.truncate(TAKEOVER_MUSCLES);
    rises
}

/// Erector spinae indices of a history.
fn erector_indices(h: &History) -> Vec<usize> {
    (0..h.muscle_names.len())
        .filter(|&i| is_erector_spinae(&h.muscle_names[i]))
        .collect()
}

/// Run one trunk trial and measure it.
pub fn run_trunk_trial(
    contraction: Contraction,
    load_percent: f64,
    duration_s: f64,
    dt_s: f64,
) -> Result<TrunkTrialResult, SimError> {
    run_trunk_config(trunk_trial_config(
        contraction,
        load_percent,
        duration_s,
        dt_s,
    ))
}

/// Run a trunk trial from a full configuration (any criterion or fatigue
/// model) and measure it.
pub fn run_trunk_config(config: SimConfig) -> Result<TrunkTrialResult, SimError> {
    let base = resolve_source(&config.model)?;
    run_trunk_config_on(config, &base)
}

/// The built-in trunk model with gravity off: the body's weight carried by
/// the rig (a gravity-compensated rig), so only the pad loads the back. Not
/// the study's set-up; the validation runs it to show how much of the
/// dynamic trials' capacity loss the body's weight causes. A model file
/// with `gravity_m_s2 = [0, 0, 0]` gives users the same.
pub fn weight_supported_trunk() -> Result<Model, SimError> {
    let mut model = resolve_model("trunk")?;
    model.gravity_m_s2 = DVec3::ZERO;
    Ok(model)
}

/// As [`run_trunk_config`] on an already loaded (unscaled) model; the
/// configuration's `model` names it in messages only.
pub fn run_trunk_config_on(config: SimConfig, base: &Model) -> Result<TrunkTrialResult, SimError> {
    let mut sim = Simulation::with_model(config, base)?;
    sim.run_to_end()?;
    measure_trunk(&sim)
}

/// The figures of a finished trunk trial.
pub fn measure_trunk(sim: &Simulation) -> Result<TrunkTrialResult, SimError> {
    let config = sim.config();
    let dynamic = config.protocol.is_dynamic();
    let duration_s = config.protocol.duration_s;
    let load_percent = match &config.protocol.kind {
        ProtocolKind::Isometric { load_percent, .. }
        | ProtocolKind::Dynamic { load_percent, .. } => *load_percent,
        _ => 0.0,
    };
    let h = sim.history();
    let analysis = RegionAnalysis::of(h).ok_or(SimError::NoStepRecorded)?;
    let summary = RunSummary::of(h).ok_or(SimError::NoStepRecorded)?;
    let loss = |region: &str| {
        summary
            .region_changes(region, LOADED_ACTIVITY)
            .map(|(_, l, _)| l)
            .unwrap_or(0.0)
    };
    let erector_capacity_loss = summary
        .changes_where(|m| is_erector_spinae(&m.name), LOADED_ACTIVITY)
        .map(|(_, l, _)| l)
        .unwrap_or(0.0);
    let erector_capacity_loss_max = summary
        .muscles
        .iter()
        .filter(|m| is_erector_spinae(&m.name))
        .map(|m| m.capacity_loss())
        .fold(0.0, f64::max);
    let (summed_f_max, summed_f_cem) = summary
        .muscles
        .iter()
        .filter(|m| is_erector_spinae(&m.name))
        .fold((0.0, 0.0), |(max, cem), m| {
            (max + m.f_max_n, cem + m.f_max_n * m.end_strength_fraction)
        });
    let erector_summed_capacity_loss = if summed_f_max > 0.0 {
        1.0 - summed_f_cem / summed_f_max
    } else {
        0.0
    };
    let es = erector_indices(h);
    let (mut phase_changes, mut recovering, mut activity_change) = (Vec::new(), Vec::new(), 0.0);
    if dynamic {
        // Unloaded phases: maximal runs of records whose load is the
        // protocol's absolute resistance (not a percentage of the maximum).
        let unloaded: Vec<bool> = h
            .records
            .iter()
            .map(|r| {
                matches!(
                    sim.config().protocol.sample(r.t_s).load,
                    LoadDemand::Torque(_)
                )
            })
            .collect();
        let mut k = 0;
        let mut rising = vec![false; h.muscle_names.len()];
        while k < unloaded.len() {
            if !unloaded[k] {
                k += 1;
                continue;
            }
            let start = k;
            while k < unloaded.len() && unloaded[k] {
                k += 1;
            }
            let end = k - 1;
            if end > start {
                let (a, b) = (&h.records[start].fatigued, &h.records[end].fatigued);
                phase_changes.push(es.iter().map(|&i| b.f_cem_n[i] - a.f_cem_n[i]).sum());
                for &i in &es {
                    if b.f_cem_n[i] > a.f_cem_n[i] {
                        rising[i] = true;
                    }
                }
            }
        }
        recovering = es
            .iter()
            .filter(|&&i| rising[i])
            .map(|&i| h.muscle_names[i].clone())
            .collect();
        if let Some(cycle) = sim.config().protocol.cycle_s() {
            let select = |i: usize| is_erector_spinae(&h.muscle_names[i]);
            activity_change =
                super::validation::mean_group_activity(h, select, duration_s - cycle, duration_s)
                    / super::validation::mean_group_activity(h, select, 0.0, cycle)
                    - 1.0;
        }
    }
    let first_end = analysis.first_window_end_s;
    let region_start_activity = h
        .regions
        .iter()
        .map(|region| {
            // Force-weighted: the activity at which the region's force is
            // produced (silent elements such as the trapezius do not dilute it).
            let (mut fa, mut f) = (0.0, 0.0);
            for r in h.records.iter().filter(|r| r.t_s <= first_end + 1e-9) {
                for i in (0..h.muscle_names.len()).filter(|&i| &h.muscle_regions[i] == region) {
                    fa += r.control.force_n[i] * r.control.activity[i];
                    f += r.control.force_n[i];
                }
            }
            (region.clone(), if f > 0.0 { fa / f } else { 0.0 })
        })
        .collect();
    let most_active_at_start = h
        .records
        .first()
        .and_then(|r| {
            r.control
                .activity
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.total_cmp(b.1))
                .map(|(i, &a)| (h.muscle_names[i].clone(), a))
        })
        .unwrap_or_default();
    let unloaded_l5s1_moment_n_m = if let ProtocolKind::Dynamic {
        from_deg, to_deg, ..
    } = &sim.config().protocol.kind
    {
        (
            unloaded_l5s1_moment(sim, *from_deg)?,
            unloaded_l5s1_moment(sim, *to_deg)?,
        )
    } else {
        (0.0, 0.0)
    };
    let q0 = h
        .records
        .first()
        .and_then(|r| {
            sim.model()
                .coordinate_index(&sim.config().protocol.coordinate)
                .and_then(|c| r.q_rad.get(c).copied())
        })
        .unwrap_or(0.0);
    Ok(TrunkTrialResult {
        dynamic,
        load_percent,
        duration_s,
        max_torque_n_m: sim.max_torque_at(q0),
        lower_back_capacity_loss: loss("lower_back"),
        upper_back_capacity_loss: loss("upper_back"),
        erector_capacity_loss,
        erector_capacity_loss_max,
        erector_summed_capacity_loss,
        unloaded_phase_fcem_change_n: phase_changes,
        erector_recovering: recovering,
        erector_count: es.len(),
        region_start_activity,
        most_active_at_start,
        unloaded_l5s1_moment_n_m,
        erector_activity_change: activity_change,
        takeover: takeover(h, analysis.last_window_start_s),
        analysis,
    })
}

/// The extension moment about L5/S1 the muscles supply at `angle_deg`
/// against the body's weight and the protocol's unloaded-phase resistance.
fn unloaded_l5s1_moment(sim: &Simulation, angle_deg: f64) -> Result<f64, SimError> {
    let model = sim.model();
    let p = &sim.config().protocol;
    let (Some(c), Some(l5s1)) = (
        model.coordinate_index(&p.coordinate),
        model.coordinate_index("L5_S1_flexion"),
    ) else {
        return Ok(0.0);
    };
    let resistance = match &p.kind {
        ProtocolKind::Dynamic {
            unloaded_torque_n_m,
            ..
        } => *unloaded_torque_n_m,
        _ => 0.0,
    };
    let mut q = model.default_coordinates();
    q[c] = angle_deg.to_radians();
    model.apply_couplings(&mut q, None, None);
    let pose = crate::model::Pose::new(model, &q)?;
    let geometry = LoadGeometry::new(model, &pose, c, sim.load_nodes(), p.resist)?;
    let load = geometry.load_for_torque(resistance);
    let (tau, _) = inverse_dynamics(model, &MotionState::at_rest(q), &load)?;
    // tau is what the muscles supply about the flexion axis; extension is negative.
    Ok(-tau[l5s1])
}

/// All trunk trials of the study: isometric at 45, 50, 55 % and dynamic at
/// 30, 35, 40 %, each for [`Protocol::TRUNK_TRIAL_DURATION_S`].
pub fn run_trunk_validation(dt_s: f64) -> Result<Vec<TrunkTrialResult>, SimError> {
    let mut out = Vec::new();
    for load in TRUNK_ISOMETRIC_LOADS {
        out.push(run_trunk_trial(
            Contraction::Isometric,
            load,
            Protocol::TRUNK_TRIAL_DURATION_S,
            dt_s,
        )?);
    }
    for load in TRUNK_DYNAMIC_LOADS {
        out.push(run_trunk_trial(
            Contraction::Dynamic,
            load,
            Protocol::TRUNK_TRIAL_DURATION_S,
            dt_s,
        )?);
    }
    Ok(out)
}

/// The erector spinae's capacity loss in a dynamic trial run without
/// recovery (R = 0), for the "partly restored by recovery" comparison.
pub fn dynamic_loss_without_recovery(
    load_percent: f64,
    duration_s: f64,
    dt_s: f64,
) -> Result<f64, SimError> {
    let mut c = trunk_trial_config(Contraction::Dynamic, load_percent, duration_s, dt_s);
    c.fatigue = FatigueModelKind::Study(StudyParams {
        recovery_rate_per_s: 0.0,
        ..StudyParams::default()
    });
    Ok(run_trunk_config(c)?.erector_capacity_loss)
}

/// One criterion of the abdominal co-activation scan.
#[derive(Debug, Clone, PartialEq)]
pub struct CoactivationResult {
    pub criterion: Criterion,
    pub upper_bound: bool,
    /// (group, peak activity fatigued, peak activity control) for rectus
    /// abdominis and the obliques.
    pub groups: Vec<(String, f64, f64)>,
    /// Whether any abdominal group exceeded 1 % in either run.
    pub coactivates: bool,
    /// Upper-back force normalised to control over the last tenth.
    pub upper_back_last: f64,
}

/// The recruitment criteria the co-activation scan tries.
pub fn coactivation_criteria() -> Vec<(Criterion, bool)> {
    let mut out = Vec::new();
    for upper_bound in [false, true] {
        for c in [
            Criterion::Polynomial { p: 2.0 },
            Criterion::Polynomial { p: 3.0 },
            Criterion::Polynomial { p: 5.0 },
            Criterion::MinMax,
        ] {
            out.push((c, upper_bound));
        }
    }
    out
}

/// Whether the isometric trial at `load_percent` makes the abdominal muscles
/// co-activate under each criterion of [`coactivation_criteria`].
pub fn run_coactivation_scan(
    load_percent: f64,
    duration_s: f64,
    dt_s: f64,
) -> Result<Vec<CoactivationResult>, SimError> {
    let mut out = Vec::new();
    for (criterion, upper_bound) in coactivation_criteria() {
        let mut c = trunk_trial_config(Contraction::Isometric, load_percent, duration_s, dt_s);
        c.criterion = criterion;
        c.upper_bound = upper_bound;
        let r = run_trunk_config(c)?;
        let groups: Vec<(String, f64, f64)> = r
            .analysis
            .abdominal_groups()
            .map(|g| {
                (
                    g.group.clone(),
                    g.peak_activity_fatigued,
                    g.peak_activity_control,
                )
            })
            .collect();
        let coactivates = r
            .analysis
            .abdominal_groups()
            .any(|g| g.active_fatigued || g.active_control);
        out.push(CoactivationResult {
            criterion,
            upper_bound,
            groups,
            coactivates,
            upper_back_last: r
                .analysis
                .region("upper_back")
                .map(|x| x.last_window.normalised)
                .unwrap_or(1.0),
        });
    }
    Ok(out)
}
