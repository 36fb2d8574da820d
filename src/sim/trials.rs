//! The study's trials as named set-ups: model, subject, protocol, fatigue
//! model and recruitment exactly as `myofatigue validate` runs them, so a
//! student can open the trunk trial (in the workbench's set-up panel, or
//! with `--trial trunk-isometric`) without knowing its rig coordinate, pad
//! node or resisted direction.

use super::config::SimConfig;
use super::validation::{elbow_trial_config, Contraction, ElbowGroup};
use super::validation_trunk::trunk_trial_config;
use crate::protocol::Protocol;

/// A study trial the set-up panel offers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StudyTrial {
    /// Biceps group, 50 % isometric at 90 deg, for its endurance time.
    ElbowIsometric,
    /// Biceps group, 50 % dynamic 35-145 deg at 60 deg/s.
    ElbowDynamic,
    /// Trunk, 50 % isometric at 12.5 deg flexion, 120 s.
    TrunkIsometric,
    /// Trunk, 35 % dynamic 5-25 deg, resisted in extension, 120 s.
    TrunkDynamic,
}

impl StudyTrial {
    pub const ALL: [StudyTrial; 4] = [
        StudyTrial::ElbowIsometric,
        StudyTrial::ElbowDynamic,
        StudyTrial::TrunkIsometric,
        StudyTrial::TrunkDynamic,
    ];

    /// Name on the command line (`--trial NAME`).
    pub fn name(self) -> &'static str {
        match self {
            StudyTrial::ElbowIsometric => "elbow-isometric",
            StudyTrial::ElbowDynamic => "elbow-dynamic",
            StudyTrial::TrunkIsometric => "trunk-isometric",
            StudyTrial::TrunkDynamic => "trunk-dynamic",
        }
    }

    /// The trial of a command-line name.
    pub fn from_name(name: &str) -> Option<StudyTrial> {
        Self::ALL.into_iter().find(|t| t.name() == name.trim())
    }

    /// Every name, comma-separated (for messages).
    pub fn names() -> String {
        Self::ALL.map(StudyTrial::name).join(", ")
    }

    /// Label in the set-up panel.
    pub fn label(self) -> &'static str {
        match self {
            StudyTrial::ElbowIsometric => "elbow, isometric 50 % (biceps)",
            StudyTrial::ElbowDynamic => "elbow, dynamic 50 % (biceps)",
            StudyTrial::TrunkIsometric => "trunk, isometric 50 % at 12.5 deg",
            StudyTrial::TrunkDynamic => "trunk, dynamic 35 % 5-25 deg",
        }
    }

    /// The built-in model the trial runs on.
    pub fn model(self) -> &'static str {
        match self {
            StudyTrial::ElbowIsometric | StudyTrial::ElbowDynamic => "arm",
            StudyTrial::TrunkIsometric | StudyTrial::TrunkDynamic => "trunk",
        }
    }

    /// The trial's set-up (the study's mean subject of that group), at the
    /// given time step, for the trial's own duration.
    pub fn config(self, dt_s: f64) -> SimConfig {
        // The biceps group's published mean endurance time at 50 %.
        let elbow_s = 1.53 * 60.0;
        let trunk_s = Protocol::TRUNK_TRIAL_DURATION_S;
        match self {
            StudyTrial::ElbowIsometric => elbow_trial_config(
                ElbowGroup::Biceps,
                Contraction::Isometric,
                50.0,
                elbow_s,
                dt_s,
            ),
            StudyTrial::ElbowDynamic => elbow_trial_config(
                ElbowGroup::Biceps,
                Contraction::Dynamic,
                50.0,
                elbow_s,
                dt_s,
            ),
            StudyTrial::TrunkIsometric => trunk_trial_config(false, 50.0, trunk_s, dt_s),
            StudyTrial::TrunkDynamic => trunk_trial_config(true, 35.0, trunk_s, dt_s),
        }
    }

    /// The trial a set-up is, if it is one (compared at its own time step).
    pub fn of(config: &SimConfig) -> Option<StudyTrial> {
        Self::ALL
            .into_iter()
            .find(|t| t.config(config.dt_s) == *config)
    }

    /// The trial to switch to when the user picks a built-in model whose
    /// protocol does not fit the current one (`None` for other models).
    pub fn default_for_model(model: &str) -> Option<StudyTrial> {
        match model {
            "arm" => Some(StudyTrial::ElbowIsometric),
            "trunk" => Some(StudyTrial::TrunkIsometric),
            _ => None,
        }
    }
}
