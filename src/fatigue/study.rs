//! The study's EMG-based fatigue model (E9-E12).

use serde::{Deserialize, Serialize};

use super::params::{
    check_non_negative, check_positive, check_unit_interval, parse_number, set_checked,
    SofReference,
};
use super::recovery::recover_toward_max_n;
use super::{
    accumulate_state_of_fatigue, usable_step, FatigueError, FatigueModel, MuscleFatigueInput,
    MuscleFatigueState,
};

const MODEL: &str = "study";

/// Parameters of the study's model.
///
/// The fatigue rate a of a muscle is, in this order of precedence: the run's
/// [`rate_override`](Self::rate_override); the muscle's own
/// [`rate_per_percent`](MuscleFatigueInput::rate_per_percent); the rate of its
/// region in the table below (arm or trunk); [`other_rate_per_percent`](Self::other_rate_per_percent).
/// A muscle none of these covers is refused by
/// [`FatigueModel::validate_muscle`]; `step` on such a muscle uses the arm
/// rate, so validate first.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StudyParams {
    /// Rate a of the arm regions (E9), percent per second per percent of
    /// load: the biceps fit of the study.
    pub arm_rate_per_percent: f64,
    /// Rate a of the trunk regions (E9): the study's back fit.
    pub trunk_rate_per_percent: f64,
    /// Region tags that use the arm rate.
    pub arm_regions: Vec<String>,
    /// Region tags that use the trunk rate.
    pub trunk_regions: Vec<String>,
    /// Rate for regions in neither list; `None` makes such a muscle an error.
    pub other_rate_per_percent: Option<f64>,
    /// Recovery rate R of E12, 1/s.
    pub recovery_rate_per_s: f64,
    /// Activity below which the muscle recovers (E12) instead of fatiguing.
    pub recovery_threshold: f64,
    /// Subject scaling factor c of the elbow endurance-time model (E13).
    pub elbow_c: f64,
    /// A rate a for every muscle of the run (for example one fitted from the
    /// user's own EMG), overriding muscle and region rates.
    pub rate_override: Option<f64>,
    /// Which strength the state-of-fatigue activity is relative to.
    pub sof_reference: SofReference,
}

impl Default for StudyParams {
    fn default() -> Self {
        Self {
            arm_rate_per_percent: 0.003182,
            trunk_rate_per_percent: 0.00272,
            arm_regions: [
                "arm_flexor",
                "arm_extensor",
                "shoulder",
                "forearm",
                "wrist_flexor",
                "wrist_extensor",
            ]
            .map(String::from)
            .to_vec(),
            // Psoas, quadratus lumborum, obliquus internus, latissimus dorsi
            // and the muscles holding the shoulder girdle (rhomboids, levator
            // scapulae, serratus anterior, pectoralis minor) have regions of
            // their own in the built-in trunk model; they are trunk muscles
            // and share the back fit (the study fitted a_trunk on the back
            // and trapezius recordings).
            trunk_regions: [
                "upper_back",
                "lower_back",
                "abdomen",
                "transversus",
                "psoas",
                "quadratus_lumborum",
                "obliquus_internus",
                "latissimus",
                "shoulder_girdle",
            ]
            .map(String::from)
            .to_vec(),
            other_rate_per_percent: None,
            recovery_rate_per_s: 0.04,
            recovery_threshold: 0.05,
            elbow_c: 0.95,
            rate_override: None,
            sof_reference: SofReference::CurrentStrength,
        }
    }
}

impl StudyParams {
    /// The keys [`set_param`](Self::set_param) accepts.
    pub const KNOWN_KEYS: &'static str = "a, a_arm, a_trunk, a_other, R, threshold, c, sof";

    /// Sets one parameter by its command-line key: `a` (run-wide rate),
    /// `a_arm`, `a_trunk`, `a_other`, `R`, `threshold`, `c`, `sof`
    /// (`current`|`max`). The value is range-checked; a refused one changes nothing.
    pub fn set_param(&mut self, key: &str, value: &str) -> Result<(), FatigueError> {
        set_checked(self, |p| p.assign(key, value), Self::validate)
    }

    fn assign(&mut self, key: &str, value: &str) -> Result<(), FatigueError> {
        match key {
            "sof" => self.sof_reference = value.parse()?,
            "a" | "a_arm" | "a_trunk" | "a_other" | "R" | "threshold" | "c" => {
                let number = parse_number(MODEL, key, value)?;
                match key {
                    "a" => self.rate_override = Some(number),
                    "a_arm" => self.arm_rate_per_percent = number,
                    "a_trunk" => self.trunk_rate_per_percent = number,
                    "a_other" => self.other_rate_per_percent = Some(number),
                    "R" => self.recovery_rate_per_s = number,
                    "threshold" => self.recovery_threshold = number,
                    _ => self.elbow_c = number,
                }
            }
            _ => {
                return Err(FatigueError::UnknownParam {
                    model: MODEL,
                    key: key.to_string(),
                    known: Self::KNOWN_KEYS,
                })
            }
        }
        Ok(())
    }

    /// Checks every value: rates finite and `>= 0`, threshold in `[0, 1]`,
    /// `c > 0`.
    pub fn validate(&self) -> Result<(), FatigueError> {
        check_non_negative(MODEL, "a_arm", self.arm_rate_per_percent)?;
        check_non_negative(MODEL, "a_trunk", self.trunk_rate_per_percent)?;
        if let Some(rate) = self.other_rate_per_percent {
            check_non_negative(MODEL, "a_other", rate)?;
        }
        if let Some(rate) = self.rate_override {
            check_non_negative(MODEL, "a", rate)?;
        }
        check_non_negative(MODEL, "R", self.recovery_rate_per_s)?;
        check_unit_interval(MODEL, "threshold", self.recovery_threshold)?;
        check_positive(MODEL, "c", self.elbow_c)
    }

    /// The capacity deficit `1 - F_cem / F_max` a muscle settles to under
    /// repeated cycles of `loaded_s` seconds at a constant force
    /// `activity * F_max` followed by `rest_s` seconds below the recovery
    /// threshold, with fatigue rate `rate_per_percent` (E9).
    ///
    /// In the small-step limit E11 is `dF_cem/dt = -a F`, so a loaded phase
    /// adds `a activity loaded_s` to the deficit, and a rest (E12)
    /// multiplies it by `exp(-R rest_s)`. The fixed point of the cycle is
    /// `d = a activity loaded_s e / (1 - e)` with `e = exp(-R rest_s)` at the
    /// end of the rest; returned as (end of rest, end of loaded phase). It
    /// bounds what recovery can give back in a dynamic trial whose muscles
    /// rest in every unloaded phase. Without recovery (`R rest_s = 0`)
    /// there is no fixed point and both are infinite.
    pub fn cyclic_steady_deficit(
        &self,
        rate_per_percent: f64,
        activity: f64,
        loaded_s: f64,
        rest_s: f64,
    ) -> (f64, f64) {
        let added = rate_per_percent * activity * loaded_s;
        let kept = (-self.recovery_rate_per_s * rest_s).exp();
        if kept >= 1.0 {
            return (f64::INFINITY, f64::INFINITY);
        }
        let after_rest = added * kept / (1.0 - kept);
        (after_rest, after_rest + added)
    }

    /// The rate a this model uses for muscle `m`, or `None` when neither an
    /// override nor the region table covers it.
    pub fn rate_for(&self, m: &MuscleFatigueInput) -> Option<f64> {
        if let Some(rate) = self.rate_override.or(m.rate_per_percent) {
            return Some(rate);
        }
        if self.arm_regions.contains(&m.region) {
            Some(self.arm_rate_per_percent)
        } else if self.trunk_regions.contains(&m.region) {
            Some(self.trunk_rate_per_percent)
        } else {
            self.other_rate_per_percent
        }
    }
}

impl FatigueModel for StudyParams {
    fn name(&self) -> &'static str {
        MODEL
    }

    fn initial_state(&self, m: &MuscleFatigueInput) -> MuscleFatigueState {
        MuscleFatigueState::fresh(m)
    }

    fn step(
        &self,
        m: &MuscleFatigueInput,
        state: &mut MuscleFatigueState,
        force_n: f64,
        dt_s: f64,
    ) {
        if !usable_step(dt_s) {
            return;
        }
        accumulate_state_of_fatigue(m, state, force_n, dt_s, self.elbow_c, self.sof_reference);
        let activity = state.last_activity;
        if activity < self.recovery_threshold {
            state.f_cem_n =
                recover_toward_max_n(state.f_cem_n, m.f_max_n, self.recovery_rate_per_s, dt_s);
            state.recovering = true;
        } else {
            let rate = self.rate_for(m).unwrap_or(self.arm_rate_per_percent);
            // Written as in E9-E11 (L in percent, m in percent per second) so
            // one step reproduces the published formulas to the last bit.
            let load_percent = 100.0 * activity;
            let slope_percent_per_s = rate * load_percent;
            state.f_cem_n /= 1.0 + slope_percent_per_s / 100.0 * dt_s;
            state.recovering = false;
        }
    }

    fn resolved_input(&self, m: &MuscleFatigueInput) -> MuscleFatigueInput {
        // `rate_for` takes an override first, so it finds this rate again
        // without comparing region names (300 muscles a step on the trunk).
        MuscleFatigueInput {
            rate_per_percent: self.rate_for(m),
            ..m.clone()
        }
    }

    fn validate_muscle(&self, m: &MuscleFatigueInput) -> Result<(), FatigueError> {
        m.validate()?;
        match self.rate_for(m) {
            Some(_) => Ok(()),
            None => Err(FatigueError::UnknownRegion {
                muscle: m.name.clone(),
                region: m.region.clone(),
                arm: self.arm_regions.join(", "),
                trunk: self.trunk_regions.join(", "),
            }),
        }
    }
}
