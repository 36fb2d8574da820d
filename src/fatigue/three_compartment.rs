//! Three-compartment model with rest-recovery multiplier (3CC-r): Xia &
//! Frey-Law 2008, Looft, Herkert & Frey-Law 2018.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::params::{
    check_non_negative, check_positive, check_unit_interval, parse_number, set_checked,
    SofReference,
};
use super::{
    accumulate_state_of_fatigue, usable_step, Compartments, FatigueError, FatigueModel, JointClass,
    MuscleFatigueInput, MuscleFatigueState, ThreeCompartmentRates,
};

const MODEL: &str = "3cc-r";

/// Substeps one call of `step` may take at most; a longer step is split into
/// this many equal parts (less accurate, still inside the simplex).
pub const MAX_SUBSTEPS: usize = 1_000_000;

/// When the rest-recovery multiplier r applies (R_eff = r R instead of R).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RestRecoveryVariant {
    /// Whenever the muscle relaxes, `MA >= TL` (Looft 2018 as SCIENCE.md states it).
    #[default]
    WhileRelaxing,
    /// Only at full rest, `TL <= full_rest_threshold` (some implementations).
    FullRestOnly,
}

impl fmt::Display for RestRecoveryVariant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            RestRecoveryVariant::WhileRelaxing => "while-relaxing",
            RestRecoveryVariant::FullRestOnly => "full-rest-only",
        })
    }
}

impl FromStr for RestRecoveryVariant {
    type Err = FatigueError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().replace('_', "-").as_str() {
            "while-relaxing" | "relaxing" => Ok(RestRecoveryVariant::WhileRelaxing),
            "full-rest-only" | "full-rest" | "full" => Ok(RestRecoveryVariant::FullRestOnly),
            _ => Err(FatigueError::UnknownRestVariant(s.to_string())),
        }
    }
}

/// Parameters of 3CC-r.
///
/// With target load `TL = force / F_max` the compartments follow
///
/// ```text
/// C = LD (TL - MA)  if MA < TL and MR > TL - MA
///     LD MR         if MA < TL and MR <= TL - MA
///     LR (TL - MA)  if MA >= TL
/// dMA/dt = C - F MA,  dMR/dt = -C + R_eff MF,  dMF/dt = F MA - R_eff MF
/// ```
///
/// and the capacity is `(1 - MF) F_max`. The branches of C are what limits it:
/// it never draws more than MR nor relaxes more than MA, so the exact flow
/// keeps every compartment in [0, 1]. A step is integrated with classical
/// Runge-Kutta (RK4) on substeps of at most [`max_substep_s`](Self::max_substep_s)
/// with TL held; RK4 keeps the sum exactly, and after each substep the
/// compartments are clamped back into the simplex to absorb rounding.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ThreeCompartmentParams {
    /// Fatigue rate F, 1/s; `None` takes the muscle's joint value.
    pub f_per_s: Option<f64>,
    /// Recovery rate R, 1/s; `None` takes the muscle's joint value.
    pub r_recovery_per_s: Option<f64>,
    /// Rest-recovery multiplier r (15 in Looft 2018).
    pub rest_multiplier: f64,
    /// Development gain LD of the controller, 1/s.
    pub ld_per_s: f64,
    /// Relaxation gain LR of the controller, 1/s.
    pub lr_per_s: f64,
    /// When r applies.
    pub rest_variant: RestRecoveryVariant,
    /// Target load at or below which the muscle counts as fully at rest
    /// ([`RestRecoveryVariant::FullRestOnly`]). 0.001 (0.1 % of F_max) lets
    /// the tiny forces an optimiser leaves on idle muscles count as rest.
    pub full_rest_threshold: f64,
    /// Longest substep of the integration, s. 0.01 s keeps `LD dt` at 0.1.
    pub max_substep_s: f64,
    /// Subject factor c of the elbow endurance-time model (for E14).
    pub elbow_c: f64,
    /// Which strength the state-of-fatigue activity is relative to.
    pub sof_reference: SofReference,
}

impl Default for ThreeCompartmentParams {
    fn default() -> Self {
        Self {
            f_per_s: None,
            r_recovery_per_s: None,
            rest_multiplier: 15.0,
            ld_per_s: 10.0,
            lr_per_s: 10.0,
            rest_variant: RestRecoveryVariant::WhileRelaxing,
            full_rest_threshold: 0.001,
            max_substep_s: 0.01,
            elbow_c: 0.95,
            sof_reference: SofReference::CurrentStrength,
        }
    }
}

impl ThreeCompartmentParams {
    /// The keys [`set_param`](Self::set_param) accepts.
    pub const KNOWN_KEYS: &'static str = "F, R, r, LD, LR, rest, rest_threshold, substep, c, sof";

    /// The defaults with F and R fixed to the values of `joint`.
    pub fn for_joint(joint: JointClass) -> Self {
        let rates = joint.three_compartment_rates();
        Self {
            f_per_s: Some(rates.f_per_s),
            r_recovery_per_s: Some(rates.r_per_s),
            ..Self::default()
        }
    }

    /// F and R for muscle `m`: the overrides where set, else its joint's.
    pub fn rates_for(&self, m: &MuscleFatigueInput) -> ThreeCompartmentRates {
        let joint = m.joint.three_compartment_rates();
        ThreeCompartmentRates {
            f_per_s: self.f_per_s.unwrap_or(joint.f_per_s),
            r_per_s: self.r_recovery_per_s.unwrap_or(joint.r_per_s),
        }
    }

    /// Sets one parameter by its command-line key: `F`, `R` (1/s), `r`,
    /// `LD`, `LR` (1/s), `rest` (`while-relaxing`|`full-rest-only`),
    /// `rest_threshold`, `substep` (s), `c`, `sof` (`current`|`max`). Keys are
    /// case-sensitive (`R` and `r` differ). The value is range-checked; a refused one changes nothing.
    pub fn set_param(&mut self, key: &str, value: &str) -> Result<(), FatigueError> {
        set_checked(self, |p| p.assign(key, value), Self::validate)
    }

    fn assign(&mut self, key: &str, value: &str) -> Result<(), FatigueError> {
        match key {
            "rest" => self.rest_variant = value.parse()?,
            "sof" => self.sof_reference = value.parse()?,
            "F" | "R" | "r" | "LD" | "LR" | "rest_threshold" | "substep" | "c" => {
                let number = parse_number(MODEL, key, value)?;
                match key {
                    "F" => self.f_per_s = Some(number),
                    "R" => self.r_recovery_per_s = Some(number),
                    "r" => self.rest_multiplier = number,
                    "LD" => self.ld_per_s = number,
                    "LR" => self.lr_per_s = number,
                    "rest_threshold" => self.full_rest_threshold = number,
                    "substep" => self.max_substep_s = number,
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

    /// Checks every value: F, R finite and `>= 0`; r, LD, LR, substep, c
    /// finite and `> 0`; the rest threshold in `[0, 1]`.
    pub fn validate(&self) -> Result<(), FatigueError> {
        if let Some(f) = self.f_per_s {
            check_non_negative(MODEL, "F", f)?;
        }
        if let Some(r) = self.r_recovery_per_s {
            check_non_negative(MODEL, "R", r)?;
        }
        check_positive(MODEL, "r", self.rest_multiplier)?;
        check_positive(MODEL, "LD", self.ld_per_s)?;
        check_positive(MODEL, "LR", self.lr_per_s)?;
        check_unit_interval(MODEL, "rest_threshold", self.full_rest_threshold)?;
        check_positive(MODEL, "substep", self.max_substep_s)?;
        check_positive(MODEL, "c", self.elbow_c)
    }
}

/// Everything the right-hand side needs, fixed over one step.
struct Flow {
    target_load: f64,
    f_per_s: f64,
    r_per_s: f64,
    rest_multiplier: f64,
    ld_per_s: f64,
    lr_per_s: f64,
    /// `Some(full_rest)` for FullRestOnly (decided once per step from TL);
    /// `None` for WhileRelaxing (decided from MA at each evaluation).
    full_rest: Option<bool>,
}

impl Flow {
    fn effective_recovery_per_s(&self, ma: f64) -> f64 {
        let rest = self.full_rest.unwrap_or(ma >= self.target_load);
        if rest {
            self.rest_multiplier * self.r_per_s
        } else {
            self.r_per_s
        }
    }

    fn derivative(&self, c: Compartments) -> Compartments {
        let tl = self.target_load;
        let drive = if c.ma < tl {
            if c.mr > tl - c.ma {
                self.ld_per_s * (tl - c.ma)
            } else {
                self.ld_per_s * c.mr
            }
        } else {
            self.lr_per_s * (tl - c.ma)
        };
        let r_eff = self.effective_recovery_per_s(c.ma);
        Compartments {
            ma: drive - self.f_per_s * c.ma,
            mr: -drive + r_eff * c.mf,
            mf: self.f_per_s * c.ma - r_eff * c.mf,
        }
    }

    fn rk4_step(&self, c: Compartments, h: f64) -> Compartments {
        let along = |base: Compartments, slope: Compartments, scale: f64| Compartments {
            ma: base.ma + scale * slope.ma,
            mr: base.mr + scale * slope.mr,
            mf: base.mf + scale * slope.mf,
        };
        let k1 = self.derivative(c);
        let k2 = self.derivative(along(c, k1, h / 2.0));
        let k3 = self.derivative(along(c, k2, h / 2.0));
        let k4 = self.derivative(along(c, k3, h));
        let combine = |a: f64, b: f64, c3: f64, d: f64| (a + 2.0 * b + 2.0 * c3 + d) / 6.0;
        let slope = Compartments {
            ma: combine(k1.ma, k2.ma, k3.ma, k4.ma),
            mr: combine(k1.mr, k2.mr, k3.mr, k4.mr),
            mf: combine(k1.mf, k2.mf, k3.mf, k4.mf),
        };
        into_simplex(along(c, slope, h))
    }
}

/// Clamps MA and MF into [0, 1] and gives MR the rest, taking any excess from
/// MA. Only rounding or a too-long substep ever moves a point here.
fn into_simplex(c: Compartments) -> Compartments {
    let ma = c.ma.clamp(0.0, 1.0);
    let mf = c.mf.clamp(0.0, 1.0);
    let mr = 1.0 - ma - mf;
    if mr < 0.0 {
        Compartments {
            ma: 1.0 - mf,
            mr: 0.0,
            mf,
        }
    } else {
        Compartments { ma, mr, mf }
    }
}

impl FatigueModel for ThreeCompartmentParams {
    fn name(&self) -> &'static str {
        MODEL
    }

    fn initial_state(&self, m: &MuscleFatigueInput) -> MuscleFatigueState {
        MuscleFatigueState {
            compartments: Some(Compartments::FRESH),
            ..MuscleFatigueState::fresh(m)
        }
    }

    /// A state without compartments (made by another model) starts from
    /// `MF = 1 - F_cem/F_max`, `MA = 0`.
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
        let mut c = state.compartments.unwrap_or_else(|| {
            let capacity = (state.f_cem_n / m.f_max_n).clamp(0.0, 1.0);
            Compartments {
                ma: 0.0,
                mr: capacity,
                mf: 1.0 - capacity,
            }
        });
        let raw_load = force_n / m.f_max_n;
        // A negative force is no load; NaN is kept so that it shows.
        let target_load = if raw_load < 0.0 { 0.0 } else { raw_load };
        let rates = self.rates_for(m);
        let flow = Flow {
            target_load,
            f_per_s: rates.f_per_s,
            r_per_s: rates.r_per_s,
            rest_multiplier: self.rest_multiplier,
            ld_per_s: self.ld_per_s,
            lr_per_s: self.lr_per_s,
            full_rest: match self.rest_variant {
                RestRecoveryVariant::WhileRelaxing => None,
                RestRecoveryVariant::FullRestOnly => Some(target_load <= self.full_rest_threshold),
            },
        };
        let substeps = ((dt_s / self.max_substep_s).ceil() as usize).clamp(1, MAX_SUBSTEPS);
        let h = dt_s / substeps as f64;
        for _ in 0..substeps {
            c = flow.rk4_step(c, h);
        }
        state.compartments = Some(c);
        state.f_cem_n = (1.0 - c.mf) * m.f_max_n;
        state.recovering = flow.full_rest.unwrap_or(c.ma >= target_load);
    }
}
