//! Ma et al. 2009: capacity falls in proportion to capacity times load.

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

const MODEL: &str = "ma2009";

/// Parameters of Ma et al. 2009, `dF_cem/dt = -k (F_cem / F_max) F_load`,
/// with the study's recovery (E12) while the activity is below a threshold.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Ma2009Params {
    /// Fatigue constant k, 1/min (the published default is 1).
    pub k_per_min: f64,
    /// Recovery rate R of E12, 1/s.
    pub recovery_rate_per_s: f64,
    /// Activity `F_load / F_cem` below which the muscle recovers instead.
    pub recovery_threshold: f64,
    /// Subject factor c of the elbow endurance-time model (for E14).
    pub elbow_c: f64,
    /// Which strength the state-of-fatigue activity is relative to.
    pub sof_reference: SofReference,
}

impl Default for Ma2009Params {
    fn default() -> Self {
        Self {
            k_per_min: 1.0,
            recovery_rate_per_s: 0.04,
            recovery_threshold: 0.05,
            elbow_c: 0.95,
            sof_reference: SofReference::CurrentStrength,
        }
    }
}

impl Ma2009Params {
    /// The keys [`set_param`](Self::set_param) accepts.
    pub const KNOWN_KEYS: &'static str = "k, R, threshold, c, sof";

    /// Sets one parameter by its command-line key: `k` (1/min), `R` (1/s),
    /// `threshold`, `c`, `sof` (`current`|`max`). The value is range-checked; a refused one changes nothing.
    pub fn set_param(&mut self, key: &str, value: &str) -> Result<(), FatigueError> {
        set_checked(self, |p| p.assign(key, value), Self::validate)
    }

    fn assign(&mut self, key: &str, value: &str) -> Result<(), FatigueError> {
        match key {
            "sof" => self.sof_reference = value.parse()?,
            "k" => self.k_per_min = parse_number(MODEL, key, value)?,
            "R" => self.recovery_rate_per_s = parse_number(MODEL, key, value)?,
            "threshold" => self.recovery_threshold = parse_number(MODEL, key, value)?,
            "c" => self.elbow_c = parse_number(MODEL, key, value)?,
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

    /// Checks every value: rates finite and `>= 0`, threshold in `[0, 1]`, `c > 0`.
    pub fn validate(&self) -> Result<(), FatigueError> {
        check_non_negative(MODEL, "k", self.k_per_min)?;
        check_non_negative(MODEL, "R", self.recovery_rate_per_s)?;
        check_unit_interval(MODEL, "threshold", self.recovery_threshold)?;
        check_positive(MODEL, "c", self.elbow_c)
    }
}

impl FatigueModel for Ma2009Params {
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
        if state.last_activity < self.recovery_threshold {
            state.f_cem_n =
                recover_toward_max_n(state.f_cem_n, m.f_max_n, self.recovery_rate_per_s, dt_s);
            state.recovering = true;
        } else {
            // With F_load held over the step the ODE is linear in F_cem, so
            // the exponential is its exact solution.
            let k_per_s = self.k_per_min / 60.0;
            state.f_cem_n *= (-k_per_s * (force_n / m.f_max_n) * dt_s).exp();
            state.recovering = false;
        }
    }
}
