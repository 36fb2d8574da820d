//! The recorded history of a simulation: one [`StepRecord`] per step (or,
//! once a long run's records reach their memory budget, per every second,
//! fourth, ... step), with queries by muscle, region and time range.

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
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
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
    /// The kept records, in time order. The last is always the latest step.
    pub records: Vec<StepRecord>,
    /// Steps between kept records (1: every step). Doubles each time the
    /// records reach the budget (see [`History::set_budget_bytes`]).
    #[serde(default = "one")]
    pub record_every: u64,
    /// Steps recorded, kept or not (0 in histories saved before it was
    /// counted: then the number of records).
    #[serde(default)]
    pub steps: u64,
    /// Steps of each run that each recruitment fallback recovered, counted
    /// at every step (kept or not), in the order of [`Fallback::ALL`].
    #[serde(default)]
    pub fallback_steps: [Vec<u64>; 2],
    /// The memory budget of the records and where the thinning stands (not
    /// saved; see [`History::set_budget_bytes`]).
    #[serde(skip)]
    pub budget: RecordBudget,
}

/// How many records a [`History`] keeps, and the state of its thinning.
#[derive(Debug, Clone, Default)]
pub struct RecordBudget {
    /// The most records kept (0: not yet derived from `bytes`).
    max_records: usize,
    /// The budget `max_records` is derived from (bytes; 0: unbounded).
    bytes: usize,
    /// Whether the last record lies between the kept ones (to be replaced
    /// by the next step's).
    tail_between: bool,
    /// Records the run will push (0: unknown; see `History::expect_steps`).
    expected_steps: usize,
}

/// The most records reserved ahead for a run whose budget is unbounded.
const MAX_RESERVED_RECORDS: usize = 1 << 16;

fn one() -> u64 {
    1
}

/// Two histories are equal when what they recorded is: the memory budget
/// and the thinning state (not saved) do not count.
impl PartialEq for History {
    fn eq(&self, other: &Self) -> bool {
        self.muscle_names == other.muscle_names
            && self.muscle_regions == other.muscle_regions
            && self.f_max_n == other.f_max_n
            && self.regions == other.regions
            && self.coordinate_names == other.coordinate_names
            && self.moment_coordinate == other.moment_coordinate
            && self.records == other.records
            && self.record_every.max(1) == other.record_every.max(1)
            && self.steps_recorded() == other.steps_recorded()
            && self.fallback_steps == other.fallback_steps
    }
}

/// The memory the records of a history may take by default (bytes): an
/// 1800 s trunk trial (222 muscles, dt = 0.01 s, 14.5 kB a step) keeps
/// every 16th step, the study's 120 s trunk trials every step.
pub const DEFAULT_HISTORY_BUDGET_BYTES: usize = 224 << 20;

impl StepRecord {
    /// The memory this record takes, heap included (bytes).
    pub fn bytes(&self) -> usize {
        let run = |r: &RunRecord| {
            8 * (r.force_n.capacity()
                + r.activity.capacity()
                + r.f_cem_n.capacity()
                + r.state_of_fatigue_percent.capacity()
                + r.region_force_n.capacity()
                + r.region_moment_n_m.capacity())
        };
        std::mem::size_of::<StepRecord>()
            + 8 * self.q_rad.capacity()
            + run(&self.fatigued)
            + run(&self.control)
    }
}

impl History {
    /// Steps recorded, kept or not (the kept ones are `records.len()`).
    pub fn len(&self) -> usize {
        self.steps_recorded() as usize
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
    /// that never ran are left out; empty when none was needed). Counted at
    /// every step, also those whose records were not kept.
    pub fn fallback_counts(&self, run: RunKind) -> Vec<(Fallback, usize)> {
        let tally = &self.fallback_steps[run_slot(run)];
        Fallback::ALL
            .into_iter()
            .enumerate()
            .filter(|(_, f)| !f.is_none())
            .map(|(i, f)| {
                let kept = self
                    .records
                    .iter()
                    .filter(|r| run_of(r, run).fallback == f)
                    .count();
                let counted = tally.get(i).copied().unwrap_or(0) as usize;
                (f, kept.max(counted))
            })
            .filter(|(_, n)| *n > 0)
            .collect()
    }

    /// Bounds the memory the records take to about `bytes` (0: unbounded):
    /// when they reach it, every second kept record is dropped and from
    /// then on only every second step is kept, so that a run of any length
    /// keeps between half and all of the budget, evenly spaced in time,
    /// with its first and latest steps. Short runs keep every step.
    pub fn set_budget_bytes(&mut self, bytes: usize) {
        self.budget.bytes = bytes;
        self.budget.max_records = 0;
    }

    /// Tells the history how many steps its run will record, so that its
    /// first record reserves room for them all (as many as the budget
    /// keeps) instead of the record list growing by copies, each a
    /// reallocation of every record so far (0: unknown).
    pub fn expect_steps(&mut self, steps: usize) {
        self.budget.expected_steps = steps;
    }

    /// Steps recorded so far, kept or not.
    pub fn steps_recorded(&self) -> u64 {
        self.steps.max(self.records.len() as u64)
    }

    /// Appends the record of the next step (see `set_budget_bytes`).
    pub fn push(&mut self, record: StepRecord) {
        for (slot, run) in [&record.fatigued, &record.control].into_iter().enumerate() {
            if !run.fallback.is_none() {
                let tally = &mut self.fallback_steps[slot];
                tally.resize(Fallback::ALL.len(), 0);
                if let Some(i) = Fallback::ALL.iter().position(|f| *f == run.fallback) {
                    tally[i] += 1;
                }
            }
        }
        if self.budget.max_records == 0 && self.budget.bytes > 0 {
            self.budget.max_records = (self.budget.bytes / record.bytes().max(1)).max(4);
        }
        let index = self.steps_recorded();
        self.steps = index + 1;
        if self.budget.tail_between {
            self.records.pop();
        }
        if self.records.capacity() == 0 && self.budget.expected_steps > 0 {
            let keep = match self.budget.max_records {
                0 => MAX_RESERVED_RECORDS,
                // (thinning happens once one record more is kept)
                max => max + 1,
            };
            self.records
                .reserve_exact(self.budget.expected_steps.min(keep));
        }
        self.records.push(record);
        let every = self.record_every.max(1);
        self.budget.tail_between = !index.is_multiple_of(every);
        if self.budget.max_records > 0 && self.records.len() > self.budget.max_records {
            self.thin();
        }
    }

    /// Drops every second kept record (the latest stays) and doubles
    /// `record_every`.
    fn thin(&mut self) {
        let Some(latest) = self.records.pop() else {
            return;
        };
        // The records before the latest lie on the grid, at steps 0, e,
        // 2e, ...: the even positions are the new grid's.
        let mut position = 0;
        self.records.retain(|_| {
            let keep = position % 2 == 0;
            position += 1;
            keep
        });
        self.record_every = self.record_every.max(1) * 2;
        self.budget.tail_between = !(self.steps - 1).is_multiple_of(self.record_every);
        self.records.push(latest);
    }

    /// Forgets every record (a reset); the budget stays.
    pub fn clear_records(&mut self) {
        self.records.clear();
        self.record_every = 1;
        self.steps = 0;
        self.fallback_steps = Default::default();
        self.budget.tail_between = false;
        self.budget.max_records = 0;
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

fn run_slot(run: RunKind) -> usize {
    match run {
        RunKind::Fatigued => 0,
        RunKind::Control => 1,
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
