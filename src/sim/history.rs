//! The recorded history of a simulation: one [`StepRecord`] per step, with
//! queries by muscle, region and time range.

use crate::recruitment::Fallback;
use serde::{Deserialize, Serialize};

/// Values of one run (fatigued or control) at one step, per muscle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    pub force_n: Vec<f64>,
    pub activity: Vec<f64>,
    /// Strength at the start of the step (the N the recruitment used).
    pub f_cem_n: Vec<f64>,
    pub state_of_fatigue_percent: Vec<f64>,
    /// Summed muscle force per region (order of [`History::regions`]).
    pub region_force_n: Vec<f64>,
    /// Moment about [`History::moment_coordinate`] that each region's
    /// muscles supply, sum of r_ij f_i (N m, order of [`History::regions`];
    /// empty when the history has no such coordinate).
    #[serde(default)]
    pub region_moment_n_m: Vec<f64>,
    pub residual_rel: f64,
    pub iterations: u32,
    /// How the recruitment recovered when its interior-point solver stopped
    /// short (absent when it did not).
    #[serde(default, skip_serializing_if = "Fallback::is_none")]
    pub fallback: Fallback,
}

/// Everything recorded at one instant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepRecord {
    pub t_s: f64,
    /// Every coordinate (radians).
    pub q_rad: Vec<f64>,
    /// The whole external force (summed over the load nodes), world axes (N).
    pub external_force_n: [f64; 3],
    /// External torque about the driven coordinate (N m, signed).
    pub external_torque_n_m: f64,
    /// Load as a percentage of the maximum torque at the pose.
    pub load_percent: f64,
    pub fatigued: RunRecord,
    pub control: RunRecord,
}

/// Which run of the pair.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RunKind {
    Fatigued,
    Control,
}

/// A per-muscle recorded quantity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    Force,
    Activity,
    FCem,
    /// F_cem / F_max.
    StrengthFraction,
    StateOfFatigue,
}

/// The history of a simulation.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct History {
    pub muscle_names: Vec<String>,
    pub muscle_regions: Vec<String>,
    /// Unfatigued strength of each muscle after scaling (N).
    pub f_max_n: Vec<f64>,
    pub regions: Vec<String>,
    pub coordinate_names: Vec<String>,
    /// The coordinate whose moment contributions by region the records hold
    /// (`region_moment_n_m`): who holds the joint.
    #[serde(default)]
    pub moment_coordinate: Option<String>,
    pub records: Vec<StepRecord>,
}

impl History {
    pub fn len(&self) -> usize {
        self.records.len()
    }
    pub fn is_empty(&self) -> bool {
        self.records.is_empty()
    }
    pub fn last(&self) -> Option<&StepRecord> {
        self.records.last()
    }
    pub fn muscle_index(&self, name: &str) -> Option<usize> {
        self.muscle_names.iter().position(|n| n == name)
    }
    pub fn region_index(&self, name: &str) -> Option<usize> {
        self.regions.iter().position(|n| n == name)
    }

    /// How many steps of `run` each recruitment fallback recovered (paths
    /// that never ran are left out; empty when none was needed).
    pub fn fallback_counts(&self, run: RunKind) -> Vec<(Fallback, usize)> {
        Fallback::ALL
            .into_iter()
            .filter(|f| !f.is_none())
            .map(|f| {
                let n = self
                    .records
                    .iter()
                    .filter(|r| run_of(r, run).fallback == f)
                    .count();
                (f, n)
            })
            .filter(|(_, n)| *n > 0)
            .collect()
    }

    /// Records with `from_s <= t <= to_s`.
    pub fn range(&self, from_s: f64, to_s: f64) -> &[StepRecord] {
        let start = self.records.partition_point(|r| r.t_s < from_s - 1e-9);
        let end = self.records.partition_point(|r| r.t_s <= to_s + 1e-9);
        &self.records[start..end.max(start)]
    }

    /// The record nearest to `t_s` (for scrubbing).
    pub fn at_time(&self, t_s: f64) -> Option<&StepRecord> {
        let i = self.records.partition_point(|r| r.t_s < t_s);
        match (
            i.checked_sub(1).and_then(|k| self.records.get(k)),
            self.records.get(i),
        ) {
            (Some(a), Some(b)) => Some(if (t_s - a.t_s).abs() <= (b.t_s - t_s).abs() {
                a
            } else {
                b
            }),
            (Some(a), None) => Some(a),
            (None, b) => b,
        }
    }

    fn value(&self, r: &RunRecord, muscle: usize, q: Quantity) -> f64 {
        match q {
            Quantity::Force => r.force_n[muscle],
            Quantity::Activity => r.activity[muscle],
            Quantity::FCem => r.f_cem_n[muscle],
            Quantity::StrengthFraction => r.f_cem_n[muscle] / self.f_max_n[muscle],
            Quantity::StateOfFatigue => r.state_of_fatigue_percent[muscle],
        }
    }

    /// (t, value) of one muscle's quantity; `None` for an unknown muscle.
    pub fn muscle_series(
        &self,
        muscle: &str,
        run: RunKind,
        quantity: Quantity,
    ) -> Option<Vec<(f64, f64)>> {
        let i = self.muscle_index(muscle)?;
        Some(
            self.records
                .iter()
                .map(|rec| (rec.t_s, self.value(run_of(rec, run), i, quantity)))
                .collect(),
        )
    }

    /// (t, moment about [`History::moment_coordinate`]) supplied by one
    /// region's muscles; `None` for an unknown region or when the records
    /// hold no moments.
    pub fn region_moment_series(&self, region: &str, run: RunKind) -> Option<Vec<(f64, f64)>> {
        let k = self.region_index(region)?;
        self.moment_coordinate.as_ref()?;
        self.records
            .iter()
            .map(|rec| Some((rec.t_s, *run_of(rec, run).region_moment_n_m.get(k)?)))
            .collect()
    }

    /// (t, summed force) of one region; `None` for an unknown region.
    pub fn region_series(&self, region: &str, run: RunKind) -> Option<Vec<(f64, f64)>> {
        let k = self.region_index(region)?;
        Some(
            self.records
                .iter()
                .map(|rec| (rec.t_s, run_of(rec, run).region_force_n[k]))
                .collect(),
        )
    }

    /// Region force of the fatigued run over that of the control run, per
    /// step (1 where the control force is zero and so is the fatigued one).
    pub fn region_normalised_series(&self, region: &str) -> Option<Vec<(f64, f64)>> {
        let k = self.region_index(region)?;
        Some(
            self.records
                .iter()
                .map(|rec| {
                    (
                        rec.t_s,
                        ratio(
                            rec.fatigued.region_force_n[k],
                            rec.control.region_force_n[k],
                        ),
                    )
                })
                .collect(),
        )
    }
}

pub(crate) fn run_of(rec: &StepRecord, run: RunKind) -> &RunRecord {
    match run {
        RunKind::Fatigued => &rec.fatigued,
        RunKind::Control => &rec.control,
    }
}

/// a / b with 0/0 = 1 (both runs silent) and x/0 = +inf.
pub(crate) fn ratio(a: f64, b: f64) -> f64 {
    if b.abs() > 1e-9 {
        a / b
    } else if a.abs() <= 1e-9 {
        1.0
    } else {
        f64::INFINITY
    }
}
