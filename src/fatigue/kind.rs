//! The pluggable choice of fatigue model.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::params::parse_param_list;
use super::{
    FatigueError, FatigueModel, Ma2009Params, MuscleFatigueInput, MuscleFatigueState, NoFatigue,
    StudyParams, ThreeCompartmentParams,
};

/// Which fatigue model a run uses, with its parameters.
///
/// Serialised with a `model` tag: `{"model": "3cc-r", "rest_multiplier": 15.0, ...}`.
/// `Display`/`FromStr` use the bare names `study`, `ma2009`, `3cc-r`, `none`
/// (parsing gives the default parameters).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model")]
pub enum FatigueModelKind {
    /// The study's EMG-based model (E9-E12).
    #[serde(rename = "study")]
    Study(StudyParams),
    /// Ma et al. 2009.
    #[serde(rename = "ma2009")]
    Ma2009(Ma2009Params),
    /// Three compartments with rest recovery (3CC-r).
    #[serde(rename = "3cc-r")]
    ThreeCompartment(ThreeCompartmentParams),
    /// No fatigue: the control run.
    #[serde(rename = "none")]
    None,
}

impl Default for FatigueModelKind {
    fn default() -> Self {
        FatigueModelKind::Study(StudyParams::default())
    }
}

/// Which fatigue model, without its parameters: the one list of models
/// that menus, comparisons and the name parser go through.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FatigueModelId {
    /// The study's EMG-based model.
    Study,
    /// Ma et al. 2009.
    Ma2009,
    /// Three compartments with rest recovery.
    ThreeCompartment,
    /// No fatigue.
    None,
}

impl FatigueModelId {
    /// Every model, in the order menus list them.
    pub const ALL: [FatigueModelId; 4] = [
        FatigueModelId::Study,
        FatigueModelId::Ma2009,
        FatigueModelId::ThreeCompartment,
        FatigueModelId::None,
    ];

    /// The name on the command line, in files and in the set-up panel.
    pub fn name(self) -> &'static str {
        match self {
            FatigueModelId::Study => "study",
            FatigueModelId::Ma2009 => "ma2009",
            FatigueModelId::ThreeCompartment => "3cc-r",
            FatigueModelId::None => "none",
        }
    }

    /// The name for people: legends and headings.
    pub fn label(self) -> &'static str {
        match self {
            FatigueModelId::Study => "study (EMG-based)",
            FatigueModelId::Ma2009 => "Ma 2009",
            FatigueModelId::ThreeCompartment => "3CC-r",
            FatigueModelId::None => "none",
        }
    }

    /// A short label for narrow places (table columns).
    pub fn short_label(self) -> &'static str {
        match self {
            FatigueModelId::Study => "study",
            FatigueModelId::Ma2009 => "Ma",
            FatigueModelId::ThreeCompartment => "3CC-r",
            FatigueModelId::None => "none",
        }
    }

    /// Whether the model tires muscles (every one but `None`).
    pub fn fatigues(self) -> bool {
        self != FatigueModelId::None
    }

    /// The model with its default parameters.
    pub fn with_defaults(self) -> FatigueModelKind {
        match self {
            FatigueModelId::Study => FatigueModelKind::Study(StudyParams::default()),
            FatigueModelId::Ma2009 => FatigueModelKind::Ma2009(Ma2009Params::default()),
            FatigueModelId::ThreeCompartment => {
                FatigueModelKind::ThreeCompartment(ThreeCompartmentParams::default())
            }
            FatigueModelId::None => FatigueModelKind::None,
        }
    }
}

impl FatigueModelKind {
    /// Every model (see [`FatigueModelId::with_defaults`] for its default
    /// parameters).
    pub const ALL: [FatigueModelId; 4] = FatigueModelId::ALL;

    /// The names `FromStr` accepts.
    pub const NAMES: [&'static str; 4] = ["study", "ma2009", "3cc-r", "none"];

    /// Which model this is.
    pub fn id(&self) -> FatigueModelId {
        match self {
            FatigueModelKind::Study(_) => FatigueModelId::Study,
            FatigueModelKind::Ma2009(_) => FatigueModelId::Ma2009,
            FatigueModelKind::ThreeCompartment(_) => FatigueModelId::ThreeCompartment,
            FatigueModelKind::None => FatigueModelId::None,
        }
    }

    /// The model's name.
    pub fn name(&self) -> &'static str {
        self.id().name()
    }

    /// The model's name for people (see [`FatigueModelId::label`]).
    pub fn label(&self) -> &'static str {
        self.id().label()
    }

    /// The model as a trait object.
    pub fn build(&self) -> Box<dyn FatigueModel> {
        match self {
            FatigueModelKind::Study(p) => Box::new(p.clone()),
            FatigueModelKind::Ma2009(p) => Box::new(p.clone()),
            FatigueModelKind::ThreeCompartment(p) => Box::new(p.clone()),
            FatigueModelKind::None => Box::new(NoFatigue::default()),
        }
    }

    /// The elbow endurance-time factor c this model uses for E14.
    pub fn elbow_c(&self) -> f64 {
        match self {
            FatigueModelKind::Study(p) => p.elbow_c,
            FatigueModelKind::Ma2009(p) => p.elbow_c,
            FatigueModelKind::ThreeCompartment(p) => p.elbow_c,
            FatigueModelKind::None => NoFatigue::default().elbow_c,
        }
    }

    /// The control model matching this one: no fatigue, same c for E14.
    pub fn control_model(&self) -> NoFatigue {
        NoFatigue {
            elbow_c: self.elbow_c(),
        }
    }

    /// The keys [`set_param`](Self::set_param) accepts for this model.
    pub fn known_keys(&self) -> &'static str {
        match self {
            FatigueModelKind::Study(_) => StudyParams::KNOWN_KEYS,
            FatigueModelKind::Ma2009(_) => Ma2009Params::KNOWN_KEYS,
            FatigueModelKind::ThreeCompartment(_) => ThreeCompartmentParams::KNOWN_KEYS,
            FatigueModelKind::None => "(none)",
        }
    }

    /// Sets one parameter by its command-line key (see each params type).
    pub fn set_param(&mut self, key: &str, value: &str) -> Result<(), FatigueError> {
        match self {
            FatigueModelKind::Study(p) => p.set_param(key, value),
            FatigueModelKind::Ma2009(p) => p.set_param(key, value),
            FatigueModelKind::ThreeCompartment(p) => p.set_param(key, value),
            FatigueModelKind::None => Err(FatigueError::UnknownParam {
                model: "none",
                key: key.to_string(),
                known: "(none)",
            }),
        }
    }

    /// Applies a `KEY=VALUE,KEY=VALUE` list, stopping at the first bad item.
    pub fn apply_params(&mut self, text: &str) -> Result<(), FatigueError> {
        for (key, value) in parse_param_list(text)? {
            self.set_param(&key, &value)?;
        }
        Ok(())
    }

    /// Checks every parameter (useful after deserialising).
    pub fn validate(&self) -> Result<(), FatigueError> {
        match self {
            FatigueModelKind::Study(p) => p.validate(),
            FatigueModelKind::Ma2009(p) => p.validate(),
            FatigueModelKind::ThreeCompartment(p) => p.validate(),
            FatigueModelKind::None => Ok(()),
        }
    }
}

impl fmt::Display for FatigueModelKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for FatigueModelKind {
    type Err = FatigueError;

    /// Parses `study`, `ma2009`, `3cc-r` or `none` (case-insensitive) into
    /// the model with its default parameters.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let wanted = s.trim().to_ascii_lowercase();
        FatigueModelId::ALL
            .into_iter()
            .find(|id| id.name() == wanted)
            .map(FatigueModelId::with_defaults)
            .ok_or_else(|| FatigueError::UnknownModel(s.to_string()))
    }
}

/// The enum is itself a model, so callers can hold it without boxing.
impl FatigueModel for FatigueModelKind {
    fn name(&self) -> &'static str {
        FatigueModelKind::name(self)
    }

    fn initial_state(&self, m: &MuscleFatigueInput) -> MuscleFatigueState {
        match self {
            FatigueModelKind::Study(p) => p.initial_state(m),
            FatigueModelKind::Ma2009(p) => p.initial_state(m),
            FatigueModelKind::ThreeCompartment(p) => p.initial_state(m),
            FatigueModelKind::None => NoFatigue::default().initial_state(m),
        }
    }

    fn step(
        &self,
        m: &MuscleFatigueInput,
        state: &mut MuscleFatigueState,
        force_n: f64,
        dt_s: f64,
    ) {
        match self {
            FatigueModelKind::Study(p) => p.step(m, state, force_n, dt_s),
            FatigueModelKind::Ma2009(p) => p.step(m, state, force_n, dt_s),
            FatigueModelKind::ThreeCompartment(p) => p.step(m, state, force_n, dt_s),
            FatigueModelKind::None => NoFatigue::default().step(m, state, force_n, dt_s),
        }
    }

    fn resolved_input(&self, m: &MuscleFatigueInput) -> MuscleFatigueInput {
        match self {
            FatigueModelKind::Study(p) => p.resolved_input(m),
            FatigueModelKind::Ma2009(p) => p.resolved_input(m),
            FatigueModelKind::ThreeCompartment(p) => p.resolved_input(m),
            FatigueModelKind::None => NoFatigue::default().resolved_input(m),
        }
    }

    fn validate_muscle(&self, m: &MuscleFatigueInput) -> Result<(), FatigueError> {
        match self {
            FatigueModelKind::Study(p) => p.validate_muscle(m),
            FatigueModelKind::Ma2009(p) => p.validate_muscle(m),
            FatigueModelKind::ThreeCompartment(p) => p.validate_muscle(m),
            FatigueModelKind::None => NoFatigue::default().validate_muscle(m),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every model of the list parses from its name into itself with its
    /// default parameters, the names `NAMES` lists are the list's, and
    /// labels are distinct.
    #[test]
    fn the_list_of_models_names_parses_and_labels_each_once() {
        let names: Vec<&str> = FatigueModelKind::ALL.iter().map(|id| id.name()).collect();
        assert_eq!(names, FatigueModelKind::NAMES);
        for id in FatigueModelKind::ALL {
            let kind: FatigueModelKind = id.name().parse().expect("parses");
            assert_eq!(kind.id(), id);
            assert_eq!(kind, id.with_defaults());
            assert_eq!(kind.label(), id.label());
        }
        let mut labels: Vec<&str> = FatigueModelKind::ALL.iter().map(|id| id.label()).collect();
        labels.sort_unstable();
        labels.dedup();
        assert_eq!(labels.len(), FatigueModelKind::ALL.len());
        assert!("MA2009 ".parse::<FatigueModelKind>().is_ok());
        assert!("ma".parse::<FatigueModelKind>().is_err());
    }
}
