//! The cohort's runs: every subject x trial x load, numbered in a fixed
//! order (subject by subject, each subject's trials in the plan's order,
//! each trial's loads in its order), and how one run is set up, simulated
//! (fatigued and control) and measured.

use super::error::CohortError;
use super::plan::{CohortPlan, ContractionName, Duration, GroupName, TrialSpec};
use super::subjects::CohortSubject;
use crate::import::{resolve_source, ModelSource};
use crate::model::Model;
use crate::protocol::{MeasuredBoundary, Protocol, ProtocolKind};
use crate::sim::validation::{elbow_trial_config, measure_elbow, Contraction};
use crate::sim::validation_trunk::{measure_trunk, trunk_trial_config};
use crate::sim::{
    calibrate_strength_factor, MaxTorque, MaxTorqueTables, RegionAnalysis, RunSummary, SimConfig,
    SimError, Simulation,
};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// Reals in the run files: a finite value as a JSON number, the others
/// (an infinite ratio of a region whose control force is zero, NaN) as the
/// strings `"inf"`, `"-inf"`, `"NaN"`, which JSON numbers cannot hold.
mod json_f64 {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_finite() {
            s.serialize_f64(*v)
        } else if v.is_nan() {
            s.serialize_str("NaN")
        } else if *v > 0.0 {
            s.serialize_str("inf")
        } else {
            s.serialize_str("-inf")
        }
    }

    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Real {
        Number(f64),
        Text(String),
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        match Real::deserialize(d)? {
            Real::Number(v) => Ok(v),
            Real::Text(t) => match t.as_str() {
                "NaN" => Ok(f64::NAN),
                "inf" => Ok(f64::INFINITY),
                "-inf" => Ok(f64::NEG_INFINITY),
                other => Err(serde::de::Error::custom(format!(
                    "{other:?} is not a number"
                ))),
            },
        }
    }
}

/// One trial of one subject at one load.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSpec {
    /// Position in the cohort's order (0-based).
    pub index: usize,
    /// Index into the subjects.
    pub subject: usize,
    /// Index into the plan's trials.
    pub trial: usize,
    /// The run's trial name, e.g. `elbow-isometric-biceps-30`.
    pub name: String,
    /// The trial family (the name without the load), e.g.
    /// `elbow-isometric-biceps`: what the report groups across loads.
    pub family: String,
    pub load_percent: f64,
}

fn load_text(load: f64) -> String {
    if load.fract() == 0.0 {
        format!("{load:.0}")
    } else {
        format!("{load}")
    }
}

fn contraction_text(c: ContractionName) -> &'static str {
    match c {
        ContractionName::Isometric => "isometric",
        ContractionName::Dynamic => "dynamic",
        ContractionName::Alternating => "alternating",
    }
}

/// The trial family and loads of a plan entry.
fn family_and_loads(trial: &TrialSpec) -> (String, Vec<f64>) {
    match trial {
        TrialSpec::Elbow {
            contraction,
            group,
            loads,
            ..
        } => (
            format!("elbow-{}-{}", contraction_text(*contraction), group.name()),
            loads.clone(),
        ),
        TrialSpec::Trunk {
            contraction, loads, ..
        } => (
            format!("trunk-{}", contraction_text(*contraction)),
            loads.clone(),
        ),
        TrialSpec::Protocol { name, .. } => (name.clone(), vec![f64::NAN]),
    }
}

/// Every run of the plan for `subjects` subjects, in the cohort's order.
pub fn all_runs(plan: &CohortPlan, subjects: usize) -> Vec<RunSpec> {
    let mut runs = Vec::new();
    for subject in 0..subjects {
        for (trial, spec) in plan.trials.iter().enumerate() {
            let (family, loads) = family_and_loads(spec);
            for load in loads {
                let name = if load.is_nan() {
                    family.clone()
                } else {
                    format!("{family}-{}", load_text(load))
                };
                runs.push(RunSpec {
                    index: runs.len(),
                    subject,
                    trial,
                    name,
                    family: family.clone(),
                    load_percent: load,
                });
            }
        }
    }
    runs
}

/// A partition of the runs: the `k`-th (1-based) of `n`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub k: usize,
    pub n: usize,
}

impl Shard {
    /// The whole cohort.
    pub const ALL: Shard = Shard { k: 1, n: 1 };

    /// Parses `K/N` with 1 <= K <= N.
    pub fn parse(text: &str) -> Result<Shard, CohortError> {
        let bad = |why: &str| CohortError::Shard {
            text: text.to_string(),
            why: why.to_string(),
        };
        let (k, n) = text
            .split_once('/')
            .ok_or_else(|| bad("write it as K/N, e.g. 3/10"))?;
        let k: usize = k
            .trim()
            .parse()
            .map_err(|_| bad("K is not a whole number"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| bad("N is not a whole number"))?;
        if n == 0 || k == 0 || k > n {
            return Err(bad("K must be between 1 and N"));
        }
        Ok(Shard { k, n })
    }

    /// Whether run `index` belongs to this shard: runs are dealt round
    /// robin, so each shard gets every subject's share of long and short
    /// trials.
    pub fn holds(&self, index: usize) -> bool {
        index % self.n == self.k - 1
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

/// The loaded models and calibrated strength factors shared by the runs
/// of one process (each computed once, deterministically, so shards that
/// compute them separately find the same values).
#[derive(Default)]
pub struct RunCache {
    models: Mutex<HashMap<ModelSource, Arc<Model>>>,
    factors: Mutex<HashMap<(usize, GroupName), f64>>,
    /// The runs of one subject and trial at different loads share one.
    tables: MaxTorqueTables,
}

impl RunCache {
    fn model(&self, source: &ModelSource) -> Result<Arc<Model>, SimError> {
        if let Some(m) = self.models.lock().ok().and_then(|m| m.get(source).cloned()) {
            return Ok(m);
        }
        let model = Arc::new(resolve_source(source)?);
        if let Ok(mut models) = self.models.lock() {
            models.insert(source.clone(), model.clone());
        }
        Ok(model)
    }

    /// The strength factor that gives `subject` its MVC force for `group`,
    /// calibrated at the study's isometric pose (90 deg).
    fn factor(
        &self,
        subject_index: usize,
        subject: &CohortSubject,
        group: GroupName,
        force_n: f64,
        dt_s: f64,
    ) -> Result<f64, SimError> {
        let key = (subject_index, group);
        if let Some(f) = self.factors.lock().ok().and_then(|f| f.get(&key).copied()) {
            return Ok(f);
        }
        let mut config = elbow_trial_config(group.group(), Contraction::Isometric, 50.0, 1.0, dt_s);
        config.subject = subject.subject.clone();
        let factor = calibrate_strength_factor(&config, force_n)?;
        if let Ok(mut factors) = self.factors.lock() {
            factors.insert(key, factor);
        }
        Ok(factor)
    }
}

/// The run-level figures of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunMeasures {
    /// The loaded region's muscles (peak control activity >= 5 %, weighted
    /// by peak force): activity rise (isometric: start to end; dynamic:
    /// first to last cycle), capacity loss, end state of fatigue (%).
    #[serde(with = "json_f64")]
    pub activity_change: f64,
    #[serde(with = "json_f64")]
    pub capacity_loss: f64,
    #[serde(with = "json_f64")]
    pub state_of_fatigue_percent: f64,
    /// The measured muscle: elbow trials the biceps or triceps heads, trunk
    /// trials the erector spinae (capacity loss; activity change for
    /// dynamic trials, first to last cycle).
    pub muscle_activity_change: Option<f64>,
    pub muscle_capacity_loss: Option<f64>,
}

/// One region's summed force, first and last window, both runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RegionRow {
    /// A region's name, or `numerator/denominator` for a ratio of two.
    pub region: String,
    /// `region` or `ratio`.
    pub kind: String,
    #[serde(with = "json_f64")]
    pub first_fatigued: f64,
    #[serde(with = "json_f64")]
    pub first_control: f64,
    #[serde(with = "json_f64")]
    pub first_normalised: f64,
    #[serde(with = "json_f64")]
    pub last_fatigued: f64,
    #[serde(with = "json_f64")]
    pub last_control: f64,
    #[serde(with = "json_f64")]
    pub last_normalised: f64,
}

/// One muscle's change over a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MuscleRow {
    pub muscle: String,
    pub region: String,
    #[serde(with = "json_f64")]
    pub f_max_n: f64,
    #[serde(with = "json_f64")]
    pub start_activity: f64,
    #[serde(with = "json_f64")]
    pub end_activity: f64,
    #[serde(with = "json_f64")]
    pub start_strength_fraction: f64,
    #[serde(with = "json_f64")]
    pub end_strength_fraction: f64,
    /// 1 - end / start strength fraction.
    #[serde(with = "json_f64")]
    pub strength_loss: f64,
    #[serde(with = "json_f64")]
    pub end_state_of_fatigue_percent: f64,
    #[serde(with = "json_f64")]
    pub control_end_activity: f64,
    #[serde(with = "json_f64")]
    pub control_peak_activity: f64,
}

/// Everything kept of one finished run (written as `runs/run-NNNNNN.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    pub run: usize,
    pub subject: String,
    pub trial: String,
    pub family: String,
    pub model: String,
    pub contraction: String,
    /// The elbow group, or empty.
    pub group: String,
    /// The load (%); `None` for protocol trials.
    pub load_percent: Option<f64>,
    /// How long the run was held (s): the endurance time for endurance
    /// trials.
    #[serde(with = "json_f64")]
    pub duration_s: f64,
    pub sex: String,
    #[serde(with = "json_f64")]
    pub height_m: f64,
    #[serde(with = "json_f64")]
    pub mass_kg: f64,
    #[serde(with = "json_f64")]
    pub strength_factor: f64,
    /// The MVC force the strength factor was calibrated to (N).
    pub mvc_force_n: Option<f64>,
    pub steps: usize,
    pub measures: RunMeasures,
    pub regions: Vec<RegionRow>,
    pub muscles: Vec<MuscleRow>,
}

fn sim_err(run: &RunSpec, subject: &CohortSubject, e: SimError) -> CohortError {
    CohortError::Run {
        run: run.index,
        subject: subject.id.clone(),
        trial: run.name.clone(),
        source: Box::new(e),
    }
}

/// What a run is set up from before it runs.
struct Setup {
    config: SimConfig,
    group: Option<GroupName>,
    contraction: Option<ContractionName>,
    mvc_force_n: Option<f64>,
    region: String,
}

fn contraction_of(c: ContractionName) -> Contraction {
    match c {
        ContractionName::Dynamic => Contraction::Dynamic,
        ContractionName::Isometric | ContractionName::Alternating => Contraction::Isometric,
    }
}

/// The set-up of `run`: its trial's, then the subject's.
fn setup(
    plan: &CohortPlan,
    run: &RunSpec,
    subject: &CohortSubject,
    cache: &RunCache,
) -> Result<Setup, CohortError> {
    let mut s = trial_setup(plan, run, subject)?;
    personalise(&mut s, plan, run, subject, cache)?;
    Ok(s)
}

fn missing(run: &RunSpec, subject: &CohortSubject, why: String) -> CohortError {
    CohortError::RunSetup {
        run: run.index,
        subject: subject.id.clone(),
        trial: run.name.clone(),
        why,
    }
}

/// The trial's set-up at the run's load, for the subject's duration.
fn trial_setup(
    plan: &CohortPlan,
    run: &RunSpec,
    subject: &CohortSubject,
) -> Result<Setup, CohortError> {
    let missing = |why: String| missing(run, subject, why);
    Ok(match &plan.trials[run.trial] {
        TrialSpec::Elbow {
            contraction,
            group,
            duration,
            ..
        } => {
            let duration_s = match duration {
                Duration::Seconds(s) => *s,
                Duration::Named(_) => {
                    subject.endurance(*group, run.load_percent).ok_or_else(|| {
                        missing(format!(
                            "no endurance time for {} at {} %",
                            group.name(),
                            run.load_percent
                        ))
                    })? * 60.0
                }
            };
            let mut config = elbow_trial_config(
                group.group(),
                contraction_of(*contraction),
                run.load_percent,
                duration_s,
                plan.dt_s,
            );
            if *contraction == ContractionName::Alternating {
                let resist = config.protocol.resist;
                config.protocol = Protocol::elbow_alternating(duration_s);
                config.protocol.resist = resist;
            }
            Setup {
                config,
                group: Some(*group),
                contraction: Some(*contraction),
                mvc_force_n: subject.mvc_force_n.get(group).copied(),
                region: group.group().region().to_string(),
            }
        }
        TrialSpec::Trunk {
            contraction,
            duration_s,
            ..
        } => Setup {
            config: trunk_trial_config(
                contraction_of(*contraction),
                run.load_percent,
                *duration_s,
                plan.dt_s,
            ),
            group: None,
            contraction: Some(*contraction),
            mvc_force_n: None,
            region: "lower_back".to_string(),
        },
        TrialSpec::Protocol {
            model,
            protocol,
            region,
            ..
        } => Setup {
            config: SimConfig {
                model: ModelSource::from(model.as_str()),
                subject: subject.subject.clone(),
                protocol: (**protocol).clone(),
                fatigue: Default::default(),
                criterion: Default::default(),
                upper_bound: false,
                min_activation: true,
                dt_s: plan.dt_s,
                max_torque: MaxTorque::Computed,
            },
            group: None,
            contraction: None,
            mvc_force_n: None,
            region: region.clone(),
        },
    })
}

/// The subject in the set-up: anthropometry, the plan's fatigue model,
/// criterion and time step, the strength factor (calibrated to the
/// subject's MVC force where there is one), a boundary file.
fn personalise(
    s: &mut Setup,
    plan: &CohortPlan,
    run: &RunSpec,
    subject: &CohortSubject,
    cache: &RunCache,
) -> Result<(), CohortError> {
    let missing = |why: String| missing(run, subject, why);
    s.config.subject = subject.subject.clone();
    s.config.fatigue = plan.fatigue.clone();
    s.config.criterion = plan.criterion;
    s.config.dt_s = plan.dt_s;
    match (s.group, s.mvc_force_n) {
        (Some(group), Some(force)) => {
            s.config.subject.strength_factor = cache
                .factor(run.subject, subject, group, force, plan.dt_s)
                .map_err(|e| sim_err(run, subject, e))?;
        }
        _ if !subject.has_strength_factor => {
            return Err(missing(
                "the subject has neither a strength factor nor an MVC force for this trial".into(),
            ))
        }
        _ => {}
    }
    if let Some(file) = subject.boundary.get(&run.name) {
        let m = MeasuredBoundary::read(file)
            .map_err(|e| missing(format!("{}: {e}", file.display())))?;
        s.config.protocol.duration_s = m.duration_s();
        s.config.protocol.kind = ProtocolKind::Measured(m);
    }
    Ok(())
}

/// The set-up `run` simulates (its strength factor calibrated when the
/// subject has an MVC force for the trial's group): what the workbench
/// opens when a run of a cohort is picked.
pub fn run_config(
    plan: &CohortPlan,
    run: &RunSpec,
    subject: &CohortSubject,
    cache: &RunCache,
) -> Result<SimConfig, CohortError> {
    setup(plan, run, subject, cache).map(|s| s.config)
}

/// Sets up, runs and measures `run` (fatigued and control); also returns
/// the simulation for callers that keep its history.
pub fn run_one(
    plan: &CohortPlan,
    run: &RunSpec,
    subject: &CohortSubject,
    cache: &RunCache,
) -> Result<(RunResult, Simulation), CohortError> {
    let s = setup(plan, run, subject, cache)?;
    let err = |e| sim_err(run, subject, e);
    let base = cache.model(&s.config.model).map_err(err)?;
    let mut sim =
        Simulation::with_model_and_tables(s.config.clone(), &base, &cache.tables).map_err(err)?;
    sim.run_to_end().map_err(err)?;
    let measures = measures_of(&sim, &s).map_err(err)?;
    let h = sim.history();
    let summary = RunSummary::of(h)
        .ok_or(SimError::NoStepRecorded)
        .map_err(err)?;
    let analysis = RegionAnalysis::of(h)
        .ok_or(SimError::NoStepRecorded)
        .map_err(err)?;
    let mut regions: Vec<RegionRow> = analysis
        .regions
        .iter()
        .map(|r| RegionRow {
            region: r.region.clone(),
            kind: "region".into(),
            first_fatigued: r.first_window.fatigued,
            first_control: r.first_window.control,
            first_normalised: r.first_window.normalised,
            last_fatigued: r.last_window.fatigued,
            last_control: r.last_window.control,
            last_normalised: r.last_window.normalised,
        })
        .collect();
    regions.extend(analysis.ratios.iter().map(|r| RegionRow {
        region: format!("{}/{}", r.numerator, r.denominator),
        kind: "ratio".into(),
        first_fatigued: r.first_window.fatigued,
        first_control: r.first_window.control,
        first_normalised: r.first_window.normalised,
        last_fatigued: r.last_window.fatigued,
        last_control: r.last_window.control,
        last_normalised: r.last_window.normalised,
    }));
    let muscles = summary
        .muscles
        .iter()
        .map(|m| MuscleRow {
            muscle: m.name.clone(),
            region: m.region.clone(),
            f_max_n: m.f_max_n,
            start_activity: m.start_activity,
            end_activity: m.end_activity,
            start_strength_fraction: m.start_strength_fraction,
            end_strength_fraction: m.end_strength_fraction,
            strength_loss: m.capacity_loss(),
            end_state_of_fatigue_percent: m.end_state_of_fatigue_percent,
            control_end_activity: m.control_end_activity,
            control_peak_activity: m.control_peak_activity,
        })
        .collect();
    let config = sim.config();
    let result = RunResult {
        run: run.index,
        subject: subject.id.clone(),
        trial: run.name.clone(),
        family: run.family.clone(),
        model: config.model.to_string(),
        contraction: s
            .contraction
            .map(contraction_text)
            .unwrap_or("protocol")
            .to_string(),
        group: s.group.map(|g| g.name().to_string()).unwrap_or_default(),
        load_percent: (!run.load_percent.is_nan()).then_some(run.load_percent),
        duration_s: config.protocol.duration_s,
        sex: config.subject.sex.name().into(),
        height_m: config.subject.height_m,
        mass_kg: config.subject.mass_kg,
        strength_factor: config.subject.strength_factor,
        mvc_force_n: s.mvc_force_n,
        steps: sim.total_steps(),
        measures,
        regions,
        muscles,
    };
    Ok((result, sim))
}

/// The run-level figures: the elbow study's for elbow trials, the trunk
/// study's for trunk trials, the named region's otherwise.
fn measures_of(sim: &Simulation, s: &Setup) -> Result<RunMeasures, SimError> {
    if let (Some(group), Some(contraction)) = (s.group, s.contraction) {
        let r = measure_elbow(sim, group.group(), contraction_of(contraction), 0.0)?;
        return Ok(RunMeasures {
            activity_change: r.activity_change,
            capacity_loss: r.capacity_loss,
            state_of_fatigue_percent: r.state_of_fatigue_percent,
            muscle_activity_change: Some(r.muscle_activity_change),
            muscle_capacity_loss: Some(r.muscle_capacity_loss),
        });
    }
    let summary = RunSummary::of(sim.history()).ok_or(SimError::NoStepRecorded)?;
    let (activity_change, capacity_loss, sof) = summary
        .region_changes(&s.region, 0.05)
        .ok_or_else(|| SimError::NoRegionCarriesLoad {
            region: s.region.clone(),
        })?;
    if s.contraction.is_some() {
        let t = measure_trunk(sim)?;
        return Ok(RunMeasures {
            activity_change,
            capacity_loss,
            state_of_fatigue_percent: sof,
            muscle_activity_change: t.dynamic.then_some(t.erector_activity_change),
            muscle_capacity_loss: Some(t.erector_capacity_loss),
        });
    }
    Ok(RunMeasures {
        activity_change,
        capacity_loss,
        state_of_fatigue_percent: sof,
        muscle_activity_change: None,
        muscle_capacity_loss: None,
    })
}
