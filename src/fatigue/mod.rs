//! Layer `fatigue`: how a muscle's strength changes with the force it gives.
//!
//! A [`FatigueModel`] owns no state; per-muscle state is plain data
//! ([`MuscleFatigueState`]) that the caller keeps and hands back at every step.
//! The models (SCIENCE.md section 3):
//!
//! - [`StudyParams`]: the study's EMG-based model, E9-E12. With
//!   `Act = force / F_cem` the capacity follows
//!   `F_cem(t+dt) = F_cem(t) / (1 + (a * 100 Act / 100) dt)`, i.e. in the limit
//!   `dF_cem/dt = -a F_out`; below an activity of 0.05 it recovers instead (E12).
//! - [`Ma2009Params`]: `dF_cem/dt = -k (F_cem/F_max) F_load`, integrated exactly
//!   over a step with the load held; the same E12 recovery below the threshold.
//! - [`ThreeCompartmentParams`]: Xia & Frey-Law's three compartments with
//!   Looft's rest-recovery multiplier r (3CC-r); capacity `(1 - MF) F_max`.
//! - [`NoFatigue`]: the control run, `F_cem` stays `F_max`.
//!
//! Choices this layer makes (also listed in the README):
//!
//! - **Activity for the state of fatigue (E14).** Every model accumulates
//!   `SoF += 100 dt / MET(Act)` with the activity of E8, `Act = force / N`
//!   where `N` is the muscle's current strength `F_cem(t)` (what the study
//!   did). [`SofReference::MaxStrength`] uses `force / F_max` instead, the
//!   relative load of the endurance-time literature.
//! - **Explicit in time.** A step uses the force and activity at time t and
//!   gives the state at t + dt (E10, E11 assume the force constant over dt).
//! - **Recovery threshold.** The study and Ma 2009 recover (E12) instead of
//!   fatiguing when `Act(t) < 0.05`; the comparison is strict.
//! - **3CC-r rest multiplier.** `r R` applies while the muscle relaxes
//!   (`MA >= TL`) by default; [`RestRecoveryVariant::FullRestOnly`] applies it
//!   only at full rest (`TL <= 0.001`).
//! - A step with `dt_s` not finite and positive leaves the state unchanged (the trait has
//!   no error channel; callers such as [`drive_constant_target`] check `dt_s`).

mod drive;
mod endurance;
mod error;
mod joint;
mod kind;
mod ma2009;
mod none;
mod params;
mod recovery;
mod study;
mod three_compartment;

pub use drive::{drive_constant_target, ConstantTargetRun, ConstantTargetSample, MAX_DRIVE_STEPS};
pub use endurance::{max_endurance_time_s, state_of_fatigue_increment_percent};
pub use error::FatigueError;
pub use joint::{EndurancePowerModel, JointClass, ThreeCompartmentRates};
pub use kind::{FatigueModelId, FatigueModelKind};
pub use ma2009::Ma2009Params;
pub use none::NoFatigue;
pub use params::{parse_param_list, SofReference};
pub use recovery::recover_toward_max_n;

/// The least strength a muscle keeps, as a fraction of its F_max: a floor
/// against the collapse of E11 past exhaustion, not a physiological
/// parameter. With activity unbounded, a muscle that must keep holding load
/// after every alternative has tired loses strength as F_cem^2 / (F_cem +
/// a f dt), which once F_cem < a f dt falls to zero, and underflows, within
/// a few steps; a zero strength cannot be recruited, and the next step has
/// no solution. At this floor (1 % of F_max) the muscle is exhausted for
/// every purpose (its activity, tens to hundreds, is reported as overload)
/// and the run goes on; at 0.1 % the strengths of exhausted and fresh
/// muscles differed by up to 1e5 and the recruitment of the trunk past
/// exhaustion failed at some steps. The study's trials end at exhaustion
/// with 10-15 % of strength lost, far above it; only runs held well past
/// exhaustion reach it.
pub const MIN_STRENGTH_FRACTION: f64 = 1e-2;

/// Holds `state`'s strength at or above [`MIN_STRENGTH_FRACTION`] of F_max.
pub fn keep_minimum_strength(m: &MuscleFatigueInput, state: &mut MuscleFatigueState) {
    let floor = MIN_STRENGTH_FRACTION * m.f_max_n;
    if state.f_cem_n.is_nan() || state.f_cem_n < floor {
        state.f_cem_n = floor;
    }
}
pub use study::StudyParams;
pub use three_compartment::{RestRecoveryVariant, ThreeCompartmentParams};

use serde::{Deserialize, Serialize};

/// What a fatigue model needs to know about one muscle, as plain values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MuscleFatigueInput {
    /// Muscle name, used in error messages.
    pub name: String,
    /// Unfatigued strength F_max (the model's F0 after scaling), N.
    pub f_max_n: f64,
    /// Joint class: endurance-time model and 3CC-r rates.
    pub joint: JointClass,
    /// This muscle's own fatigue rate a of the study model (E9), percent per
    /// second per percent of load; `None` takes it from the region table.
    pub rate_per_percent: Option<f64>,
    /// Region tag of the model file (`arm_flexor`, `lower_back`, ...).
    pub region: String,
}

impl MuscleFatigueInput {
    /// A muscle with no rate override.
    pub fn new(
        name: impl Into<String>,
        f_max_n: f64,
        joint: JointClass,
        region: impl Into<String>,
    ) -> Self {
        Self {
            name: name.into(),
            f_max_n,
            joint,
            rate_per_percent: None,
            region: region.into(),
        }
    }

    /// Checks what every model relies on: a positive, finite `f_max_n` and, if
    /// given, a finite non-negative rate override.
    pub fn validate(&self) -> Result<(), FatigueError> {
        if !(self.f_max_n.is_finite() && self.f_max_n > 0.0) {
            return Err(FatigueError::BadMaxForce {
                muscle: self.name.clone(),
                f_max_n: self.f_max_n,
            });
        }
        if let Some(rate) = self.rate_per_percent {
            if !(rate.is_finite() && rate >= 0.0) {
                return Err(FatigueError::BadMuscleRate {
                    muscle: self.name.clone(),
                    rate_per_percent: rate,
                });
            }
        }
        Ok(())
    }
}

/// The three compartments of the 3CC-r model, fractions of the motor-unit
/// pool that sum to 1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Compartments {
    /// Active fraction MA.
    pub ma: f64,
    /// Resting (available, not active) fraction MR.
    pub mr: f64,
    /// Fatigued fraction MF.
    pub mf: f64,
}

impl Compartments {
    /// A fresh muscle: everything resting.
    pub const FRESH: Compartments = Compartments {
        ma: 0.0,
        mr: 1.0,
        mf: 0.0,
    };
}

/// The fatigue state of one muscle, plain data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MuscleFatigueState {
    /// Current capacity F_cem, N: the strength N the recruitment divides by.
    pub f_cem_n: f64,
    /// State of fatigue (E14), percent; may exceed 100.
    pub state_of_fatigue_percent: f64,
    /// 3CC-r compartments; `None` for the other models.
    pub compartments: Option<Compartments>,
    /// The activity `force / F_cem(t)` of the last step (0 before any step).
    pub last_activity: f64,
    /// Whether the last step recovered (E12 or 3CC-r full rest) rather than
    /// fatigued.
    pub recovering: bool,
    /// The last maximum endurance time (E13) computed for this muscle, with what it
    /// was computed for: a step at the same activity (a control run holding
    /// a pose, 300 muscles a step on the trunk) reads it instead of a power.
    /// A cache, not state: not serialised, and equal to any other.
    #[serde(skip)]
    pub endurance: EnduranceMemo,
}

/// The maximum endurance time (E13) last computed for a muscle, with the
/// joint class, activity and subject factor it was computed for (see
/// [`MuscleFatigueState::endurance`]); empty (matching nothing) by default.
#[derive(Debug, Clone, Copy)]
pub struct EnduranceMemo {
    joint: JointClass,
    activity: f64,
    elbow_c: f64,
    time_s: f64,
}

impl Default for EnduranceMemo {
    fn default() -> Self {
        // A NaN activity equals no activity: the first step computes.
        Self {
            joint: JointClass::General,
            activity: f64::NAN,
            elbow_c: f64::NAN,
            time_s: f64::NAN,
        }
    }
}

impl PartialEq for EnduranceMemo {
    /// A cache: two states are equal whatever their memos hold.
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl EnduranceMemo {
    /// `max_endurance_time_s(joint, activity, elbow_c)`, computed only when
    /// one of them differs (as bits) from the last call's.
    pub fn endurance_time_s(&mut self, joint: JointClass, activity: f64, elbow_c: f64) -> f64 {
        let same = self.joint == joint
            && self.activity.to_bits() == activity.to_bits()
            && self.elbow_c.to_bits() == elbow_c.to_bits();
        if !same {
            *self = Self {
                joint,
                activity,
                elbow_c,
                time_s: max_endurance_time_s(joint, activity, elbow_c),
            };
        }
        self.time_s
    }
}

impl MuscleFatigueState {
    /// A fresh muscle without compartments: `F_cem = F_max`, no fatigue.
    pub fn fresh(m: &MuscleFatigueInput) -> Self {
        Self {
            f_cem_n: m.f_max_n,
            state_of_fatigue_percent: 0.0,
            compartments: None,
            last_activity: 0.0,
            recovering: false,
            endurance: EnduranceMemo::default(),
        }
    }

    /// Capacity as a fraction of the muscle's F_max.
    pub fn capacity_fraction(&self, m: &MuscleFatigueInput) -> f64 {
        self.f_cem_n / m.f_max_n
    }
}

/// A fatigue model: how one muscle's state changes over one step.
pub trait FatigueModel: Send + Sync + std::fmt::Debug {
    /// Short name (`study`, `ma2009`, `3cc-r`, `none`).
    fn name(&self) -> &'static str;

    /// The state of a fresh muscle.
    fn initial_state(&self, m: &MuscleFatigueInput) -> MuscleFatigueState;

    /// Advances `state` from t to t + `dt_s`, given the muscle force `force_n`
    /// the recruitment gave at time t with strength `N = state.f_cem_n`.
    fn step(&self, m: &MuscleFatigueInput, state: &mut MuscleFatigueState, force_n: f64, dt_s: f64);

    /// `m` as this model reads it at every step, resolved once before a run
    /// steps it: `m` itself by default; a model whose per-muscle parameters
    /// come from tables fills them in (the study model its rate a, found
    /// by the muscle's region), so that `step` looks nothing up. `step`
    /// gives the same result for `m` and for what this returns.
    fn resolved_input(&self, m: &MuscleFatigueInput) -> MuscleFatigueInput {
        m.clone()
    }

    /// Checks, before a run, that this model can handle the muscle (for
    /// example that the study's table has a rate for its region). `step`
    /// never fails; call this once per muscle first.
    fn validate_muscle(&self, m: &MuscleFatigueInput) -> Result<(), FatigueError> {
        m.validate()
    }
}

/// The activity of E8, `force / strength`. A strength of zero (which no model
/// reaches in finite time) gives +inf for a positive force and 0 otherwise.
pub(crate) fn activity_of(force_n: f64, strength_n: f64) -> f64 {
    if strength_n > 0.0 {
        force_n / strength_n
    } else if force_n > 0.0 {
        f64::INFINITY
    } else {
        0.0
    }
}

/// Adds the E14 increment of one step to `state`, with the activity chosen by
/// `reference`, and records the step's activity `force / F_cem(t)`.
pub(crate) fn accumulate_state_of_fatigue(
    m: &MuscleFatigueInput,
    state: &mut MuscleFatigueState,
    force_n: f64,
    dt_s: f64,
    elbow_c: f64,
    reference: SofReference,
) {
    let activity = activity_of(force_n, state.f_cem_n);
    let sof_activity = match reference {
        SofReference::CurrentStrength => activity,
        SofReference::MaxStrength => activity_of(force_n, m.f_max_n),
    };
    // `state_of_fatigue_increment_percent`, its endurance time kept.
    let endurance = &mut state.endurance;
    state.state_of_fatigue_percent += endurance::increment_percent(sof_activity, dt_s, || {
        endurance.endurance_time_s(m.joint, sof_activity, elbow_c)
    });
    state.last_activity = activity;
}

/// Whether a step length can be used: finite and positive. The models leave
/// the state unchanged otherwise.
pub(crate) fn usable_step(dt_s: f64) -> bool {
    dt_s.is_finite() && dt_s > 0.0
}
