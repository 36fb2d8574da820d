//! The cohort plan: a TOML file naming the subjects (a table or draws from
//! published means +- SD), the trials each subject performs, the fatigue
//! model, criterion and time step, and which outputs to keep. Every field is
//! documented in `assets/cohorts/README.md`; unknown fields are refused so a
//! misspelt key is an error rather than a silent default.

use super::error::CohortError;
use crate::fatigue::FatigueModelKind;
use crate::model::Sex;
use crate::recruitment::Criterion;
use crate::sim::validation::ElbowGroup;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A whole plan as written in its file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CohortPlan {
    /// Name of the cohort (written into every result file).
    pub name: String,
    /// What the cohort is (free text).
    #[serde(default)]
    pub description: String,
    /// Seed of the subject draws: the same seed, the same subjects.
    #[serde(default)]
    pub seed: u64,
    /// Time step of every run (s).
    pub dt_s: f64,
    /// Fatigue model of the fatigued runs (the control runs use the same
    /// model without fatigue); the study's model when left out.
    #[serde(default)]
    pub fatigue: FatigueModelKind,
    /// Recruitment criterion; the study's polynomial p = 3 when left out.
    #[serde(default)]
    pub criterion: Criterion,
    /// What each run keeps.
    #[serde(default)]
    pub outputs: Outputs,
    pub subjects: SubjectSource,
    pub trials: Vec<TrialSpec>,
}

/// What each run writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Outputs {
    /// The per-run and per-muscle summaries only.
    #[default]
    Summary,
    /// The summaries and each run's full history (`histories/` as Parquet
    /// long tables, the same as `simulate --export run.parquet`).
    Histories,
}

/// Where the subjects come from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "lowercase")]
pub enum SubjectSource {
    /// A CSV table, one row per subject (path relative to the plan file).
    Table(PathBuf),
    /// Subjects drawn from published means and standard deviations.
    Draw(Box<DrawSpec>),
}

/// A normal distribution truncated to `[min, max]` (both default to mean
/// -+ 2 SD). Drawn by inverting the normal CDF on the truncated interval,
/// so every draw costs one uniform number and needs no rejection loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Normal {
    pub mean: f64,
    pub sd: f64,
    pub min: Option<f64>,
    pub max: Option<f64>,
}

/// Standard deviations either side of the mean that bound a draw when the
/// plan gives no `min`/`max`: 2 SD keeps 95 % of the distribution and no
/// anthropometric value of the studies' ranges below zero.
pub const DEFAULT_TRUNCATION_SD: f64 = 2.0;

impl Normal {
    /// The bounds a draw falls in.
    pub fn bounds(&self) -> (f64, f64) {
        (
            self.min
                .unwrap_or(self.mean - DEFAULT_TRUNCATION_SD * self.sd),
            self.max
                .unwrap_or(self.mean + DEFAULT_TRUNCATION_SD * self.sd),
        )
    }

    /// Checks a positive quantity's distribution: finite, sd >= 0, bounds
    /// ordered, around the mean, and above zero.
    pub fn check_positive(&self, field: &str) -> Result<(), CohortError> {
        let (lo, hi) = self.bounds();
        let bad = |why: String| CohortError::Plan {
            field: field.to_string(),
            why,
        };
        if !(self.mean.is_finite() && self.sd.is_finite() && self.sd >= 0.0) {
            return Err(bad(format!(
                "mean {} and sd {} must be finite, sd >= 0",
                self.mean, self.sd
            )));
        }
        if !(lo.is_finite() && hi.is_finite() && lo <= self.mean && self.mean <= hi) {
            return Err(bad(format!(
                "bounds [{lo}, {hi}] must be finite and contain the mean {}",
                self.mean
            )));
        }
        if lo <= 0.0 {
            return Err(bad(format!(
                "the lower bound {lo} (mean - {DEFAULT_TRUNCATION_SD} SD unless `min` is given) is not positive; give `min`"
            )));
        }
        Ok(())
    }
}

/// The published means +- SD subjects are drawn from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DrawSpec {
    /// How many subjects.
    pub count: usize,
    pub sex: Sex,
    pub height_m: Normal,
    pub mass_kg: Normal,
    /// Segment lengths (m); a length left out scales with height.
    pub upper_arm_m: Option<Normal>,
    pub forearm_m: Option<Normal>,
    pub thorax_m: Option<Normal>,
    /// Kinetic strength factor; with `mvc_force_n` the factor is instead
    /// calibrated per subject and group to the drawn MVC force.
    pub strength_factor: Option<Normal>,
    /// MVC force at the load node per elbow group (N): each subject's
    /// strength factor for a group's trials is the one with which the
    /// model's maximum force equals the drawn force
    /// (`sim::calibrate_strength_factor`).
    #[serde(default)]
    pub mvc_force_n: Vec<GroupNormal>,
    /// Endurance times per elbow group and load (min), drawn per subject
    /// for the trials held for their endurance time.
    #[serde(default)]
    pub endurance_min: Vec<EnduranceNormal>,
}

/// A distribution for one elbow group (the fields of [`Normal`] beside
/// `group`; written out rather than flattened, since serde cannot refuse
/// unknown fields of a flattened struct).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroupNormal {
    pub group: GroupName,
    pub mean: f64,
    pub sd: f64,
    pub min: Option<f64>,
    pub max: Option<f64>,
}

impl GroupNormal {
    pub fn value(&self) -> Normal {
        Normal {
            mean: self.mean,
            sd: self.sd,
            min: self.min,
            max: self.max,
        }
    }
}

/// An endurance time distribution for one elbow group and load (min).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnduranceNormal {
    pub group: GroupName,
    pub load_percent: f64,
    pub mean: f64,
    pub sd: f64,
    pub min: Option<f64>,
    pub max: Option<f64>,
}

impl EnduranceNormal {
    pub fn value(&self) -> Normal {
        Normal {
            mean: self.mean,
            sd: self.sd,
            min: self.min,
            max: self.max,
        }
    }
}

/// An elbow group as the plan names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GroupName {
    Biceps,
    Triceps,
}

impl GroupName {
    pub const ALL: [GroupName; 2] = [GroupName::Biceps, GroupName::Triceps];

    pub fn group(self) -> ElbowGroup {
        match self {
            GroupName::Biceps => ElbowGroup::Biceps,
            GroupName::Triceps => ElbowGroup::Triceps,
        }
    }
    pub fn name(self) -> &'static str {
        self.group().name()
    }
}

/// How a trial moves the joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ContractionName {
    Isometric,
    Dynamic,
    /// The elbow study's alternating loads (60, 30, 50, 40 %, 20 s each).
    Alternating,
}

/// How long a trial runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Duration {
    /// A fixed duration (s).
    Seconds(f64),
    /// `"endurance"`: each subject's endurance time for the group and load
    /// (from the table's `endurance_<group>_<load>_min` columns or drawn).
    Named(DurationName),
}

/// The one named duration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DurationName {
    Endurance,
}

/// One entry of `[[trials]]`: a study trial family over a list of loads,
/// or a protocol given in full.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum TrialSpec {
    /// The elbow study's trials on the built-in arm.
    Elbow {
        contraction: ContractionName,
        group: GroupName,
        /// Loads (percent of the maximum torque); alternating trials take
        /// their loads from the protocol and need exactly one entry here
        /// naming the duration's endurance load.
        loads: Vec<f64>,
        duration: Duration,
    },
    /// The trunk study's trials on the built-in trunk.
    Trunk {
        contraction: ContractionName,
        loads: Vec<f64>,
        duration_s: f64,
    },
    /// Any protocol on any model, written as in a saved set-up.
    Protocol {
        name: String,
        /// Built-in model name or model file (relative to the plan).
        model: String,
        protocol: Box<crate::protocol::Protocol>,
        /// The region whose loaded muscles the run-level figures describe.
        region: String,
    },
}

impl CohortPlan {
    /// Reads and checks a plan; the error names the file and, for syntax
    /// and type errors, the line.
    pub fn read(path: &Path) -> Result<CohortPlan, CohortError> {
        let text = crate::input::read_text(path).map_err(|source| CohortError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parses and checks a plan's text (`path` for messages and for the
    /// paths the plan names, which are relative to its folder).
    pub fn parse(text: &str, path: &Path) -> Result<CohortPlan, CohortError> {
        let mut plan: CohortPlan = toml::from_str(text).map_err(|e| CohortError::PlanSyntax {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let folder = path.parent().unwrap_or(Path::new(""));
        if let SubjectSource::Table(table) = &mut plan.subjects {
            if table.is_relative() {
                *table = folder.join(&*table);
            }
        }
        for trial in &mut plan.trials {
            if let TrialSpec::Protocol { model, .. } = trial {
                let source = crate::import::ModelSource::from(model.as_str());
                if let crate::import::ModelSource::File(file) = source {
                    if file.is_relative() {
                        *model = folder.join(file).to_string_lossy().into_owned();
                    }
                }
            }
        }
        plan.check().map_err(|e| e.in_file(path))?;
        Ok(plan)
    }

    /// Checks what serde cannot: positive time step and durations, loads
    /// in range, distributions above zero, endurance times for every
    /// endurance trial when subjects are drawn.
    pub fn check(&self) -> Result<(), CohortError> {
        let bad = |field: &str, why: String| CohortError::Plan {
            field: field.to_string(),
            why,
        };
        if !(self.dt_s.is_finite() && self.dt_s > 0.0) {
            return Err(bad(
                "dt_s",
                format!("{} is not a positive time step", self.dt_s),
            ));
        }
        if self.trials.is_empty() {
            return Err(bad("trials", "the plan has no trials".into()));
        }
        for (k, trial) in self.trials.iter().enumerate() {
            let field = format!("trials[{k}]");
            let loads = match trial {
                TrialSpec::Elbow {
                    loads,
                    contraction,
                    duration,
                    ..
                } => {
                    if let Duration::Seconds(s) = duration {
                        if !(s.is_finite() && *s > 0.0) {
                            return Err(bad(&field, format!("duration {s} s is not positive")));
                        }
                    }
                    if *contraction == ContractionName::Alternating && loads.len() != 1 {
                        return Err(bad(&field, "an alternating trial takes one entry in `loads` (the load whose endurance time it runs for, or any when the duration is in seconds)".into()));
                    }
                    loads.as_slice()
                }
                TrialSpec::Trunk {
                    loads,
                    contraction,
                    duration_s,
                } => {
                    if *contraction == ContractionName::Alternating {
                        return Err(bad(
                            &field,
                            "the trunk study has no alternating trial".into(),
                        ));
                    }
                    if !(duration_s.is_finite() && *duration_s > 0.0) {
                        return Err(bad(
                            &field,
                            format!("duration_s {duration_s} is not positive"),
                        ));
                    }
                    loads.as_slice()
                }
                TrialSpec::Protocol { protocol, name, .. } => {
                    if name.trim().is_empty() || name.contains(['/', '\\']) {
                        return Err(bad(
                            &field,
                            format!("name {name:?} must be a non-empty word without slashes"),
                        ));
                    }
                    protocol
                        .validate()
                        .map_err(|e| bad(&field, e.to_string()))?;
                    &[][..]
                }
            };
            if !matches!(trial, TrialSpec::Protocol { .. }) && loads.is_empty() {
                return Err(bad(&field, "`loads` is empty".into()));
            }
            if let Some(l) = loads
                .iter()
                .find(|l| !(l.is_finite() && **l >= 0.0 && **l <= 100.0))
            {
                return Err(bad(&field, format!("load {l} % is outside 0-100 %")));
            }
        }
        if let SubjectSource::Draw(d) = &self.subjects {
            d.check(&self.trials)?;
        }
        Ok(())
    }
}

impl DrawSpec {
    fn check(&self, trials: &[TrialSpec]) -> Result<(), CohortError> {
        if self.count == 0 {
            return Err(CohortError::Plan {
                field: "subjects.draw.count".into(),
                why: "no subjects to draw".into(),
            });
        }
        self.height_m.check_positive("subjects.draw.height_m")?;
        self.mass_kg.check_positive("subjects.draw.mass_kg")?;
        for (name, n) in [
            ("upper_arm_m", &self.upper_arm_m),
            ("forearm_m", &self.forearm_m),
            ("thorax_m", &self.thorax_m),
            ("strength_factor", &self.strength_factor),
        ] {
            if let Some(n) = n {
                n.check_positive(&format!("subjects.draw.{name}"))?;
            }
        }
        for (k, g) in self.mvc_force_n.iter().enumerate() {
            g.value()
                .check_positive(&format!("subjects.draw.mvc_force_n[{k}]"))?;
        }
        for (k, e) in self.endurance_min.iter().enumerate() {
            e.value()
                .check_positive(&format!("subjects.draw.endurance_min[{k}]"))?;
        }
        for (k, trial) in trials.iter().enumerate() {
            if let TrialSpec::Elbow {
                group,
                loads,
                duration: Duration::Named(DurationName::Endurance),
                ..
            } = trial
            {
                for load in loads {
                    if self.endurance(*group, *load).is_none() {
                        return Err(CohortError::Plan {
                            field: format!("trials[{k}]"),
                            why: format!(
                                "runs for the endurance time of {} at {load} %, which subjects.draw.endurance_min does not give",
                                group.name()
                            ),
                        });
                    }
                }
            }
        }
        Ok(())
    }

    /// The endurance time distribution of a group and load.
    pub fn endurance(&self, group: GroupName, load_percent: f64) -> Option<Normal> {
        self.endurance_min
            .iter()
            .find(|e| e.group == group && (e.load_percent - load_percent).abs() < 1e-9)
            .map(EnduranceNormal::value)
    }
}
