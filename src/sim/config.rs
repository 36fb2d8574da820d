use crate::fatigue::FatigueModelKind;
use crate::model::Subject;
use crate::protocol::Protocol;
use crate::recruitment::{Criterion, RecruitmentOptions};
use serde::{Deserialize, Serialize};

/// Where the maximum torque that load percentages refer to comes from.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "source", rename_all = "lowercase")]
pub enum MaxTorque {
    /// The largest external torque the unfatigued model can hold at the pose
    /// with every activity <= 1 (min/max recruitment, found by bisection).
    #[default]
    Computed,
    /// A measured maximum voluntary torque (N m), the same at every pose.
    Given { torque_n_m: f64 },
}

/// Everything a simulation run is made of, as plain data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimConfig {
    /// Built-in model name or model file path.
    pub model: String,
    pub subject: Subject,
    pub protocol: Protocol,
    pub fatigue: FatigueModelKind,
    /// Recruitment criterion (the study: polynomial, p = 3).
    pub criterion: Criterion,
    /// Enforce f <= N (off in the study: overload is reported instead).
    pub upper_bound: bool,
    /// Keep every muscle's activity at or above the model's minimum
    /// activation (`Muscle::min_activation`; changes nothing for a model
    /// without). On by default, and for set-ups saved before it existed.
    #[serde(default = "min_activation_default")]
    pub min_activation: bool,
    pub dt_s: f64,
    pub max_torque: MaxTorque,
}

/// `SimConfig::min_activation` when a saved set-up does not say.
fn min_activation_default() -> bool {
    true
}

impl SimConfig {
    /// Solver options for this run's criterion.
    pub fn recruitment_options(&self) -> RecruitmentOptions {
        RecruitmentOptions {
            criterion: self.criterion,
            upper_bound: self.upper_bound,
            min_activation: self.min_activation,
            ..RecruitmentOptions::default()
        }
    }

    /// The study's elbow isometric trial on the built-in arm.
    pub fn elbow_isometric(load_percent: f64, duration_s: f64) -> SimConfig {
        SimConfig {
            model: "arm".into(),
            subject: Subject::default(),
            protocol: Protocol::elbow_isometric(load_percent, duration_s),
            fatigue: FatigueModelKind::default(),
            criterion: Criterion::default(),
            upper_bound: false,
            min_activation: true,
            dt_s: 0.01,
            max_torque: MaxTorque::Computed,
        }
    }
}
