//! Recruitment criteria and solver options.

use super::error::RecruitmentError;

/// The optimality criterion G(f) that distributes the required generalized
/// forces over the muscles (SCIENCE.md E6, E7).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "type", rename_all = "lowercase")]
pub enum Criterion {
    /// `G = sum_i (f_i / N_i)^p`, `p > 1`. `p = 2` is solved as a quadratic
    /// programme; any other `p` exactly with power cones.
    Polynomial {
        /// The exponent (the study used 3).
        p: f64,
    },
    /// `G = max_i (f_i / N_i)`, a linear programme. Only the largest activity
    /// is determined by the criterion; muscles below it take the interior-point
    /// solver's (analytic-centre) choice among the optimal solutions.
    MinMax,
}

impl Default for Criterion {
    /// The study's criterion: polynomial with `p = 3`.
    fn default() -> Self {
        Criterion::Polynomial { p: 3.0 }
    }
}

/// Options of the recruitment solver.
///
/// The interior-point tolerances apply to the problem as the solver sees it:
/// activities instead of forces, each equilibrium row divided by its norm and
/// the loads scaled to unit norm, so that they are relative numbers
/// independent of the model's units and load magnitude.
#[derive(Debug, Clone, PartialEq)]
pub struct RecruitmentOptions {
    /// The optimality criterion.
    pub criterion: Criterion,
    /// Enforce `f_i <= N_i` (activity at most 1). Off by default, as in the
    /// study: an activity above 1 is then reported as overload instead of
    /// making the step infeasible.
    pub upper_bound: bool,
    /// Min/max only: the min/max optimum is rarely unique (any muscle below
    /// the maximum activity can take more or less force, antagonists
    /// included). With the tie-break on, a second stage picks among the
    /// optima the one with the least `sum a_i^2` (a QP with every activity
    /// bounded by the min/max value times `1 + 1e-7`, the margin keeping a
    /// strict interior for the interior-point solver). Off, the first stage's
    /// solution is returned: the interior-point solver's analytic centre of the
    /// optimal face, which can include co-contraction of antagonists and
    /// depends on solver details.
    pub minmax_tie_break: bool,
    /// Keep every activity at or above the problem's minimum activation
    /// (`RecruitmentProblem::min_activities`, from the model's muscles). On by
    /// default, which changes nothing for a model without minimum
    /// activations; off, the minimums are ignored (force >= 0 only).
    pub min_activation: bool,
    /// Interior-point iteration limit (per stage).
    pub max_iterations: u32,
    /// Wall-clock limit of one interior-point solve (s).
    pub time_limit_s: f64,
    /// Relative and absolute duality-gap tolerance of the interior-point solver.
    pub tolerance_gap: f64,
    /// Primal and dual feasibility tolerance of the interior-point solver.
    pub tolerance_feasibility: f64,
    /// Polish the interior-point solution: muscles the solver leaves at the
    /// lower bound (by complementarity) are set exactly to zero force and the
    /// others are projected onto `C f = r` (a weighted least-norm correction,
    /// weights = distance of each activity from its bounds). This removes the
    /// ~1e-8 equilibrium error an interior-point method leaves.
    pub polish: bool,
    /// Polynomial criterion with a reused `Recruiter`: first try to solve the
    /// step from the previous step's active set and multipliers by Newton's
    /// method (no interior-point solve), accepting the result only if it
    /// passes the KKT conditions (see `refine.rs`); otherwise the
    /// interior-point path runs. Requires `polish`.
    pub warm_start: bool,
    /// Largest accepted relative equilibrium residual `||C f - r|| / ||r||`;
    /// a solution above it is returned as `RecruitmentError::Inaccurate`.
    pub max_residual_rel: f64,
    /// Moment arms with `|C_ji|` at or below this (m, or dimensionless for a
    /// translational coordinate) count as zero: the muscle does not span the
    /// coordinate.
    pub moment_arm_zero_m: f64,
    /// A coordinate whose `|r_j|` is at or below this fraction of the largest
    /// `|r_k|` counts as unloaded. All-zero `r` always gives zero forces.
    pub zero_load_rel: f64,
    /// When the problem is infeasible, a least-squares phase-1 problem finds
    /// the unbalanced part of each load; coordinates whose unbalanced part
    /// exceeds this fraction of `||r||` (row-normalised) are reported.
    pub unbalanced_tolerance_rel: f64,
}

impl Default for RecruitmentOptions {
    fn default() -> Self {
        Self {
            criterion: Criterion::default(),
            upper_bound: false,
            minmax_tie_break: true,
            min_activation: true,
            max_iterations: 100,
            time_limit_s: f64::INFINITY,
            tolerance_gap: 1e-8,
            tolerance_feasibility: 1e-8,
            polish: true,
            warm_start: true,
            max_residual_rel: 1e-8,
            moment_arm_zero_m: 1e-12,
            zero_load_rel: 1e-12,
            unbalanced_tolerance_rel: 1e-6,
        }
    }
}

impl RecruitmentOptions {
    /// Checks every field; returns the first invalid one.
    pub fn validate(&self) -> Result<(), RecruitmentError> {
        if let Criterion::Polynomial { p } = self.criterion {
            if !(p.is_finite() && p > 1.0) {
                return Err(RecruitmentError::InvalidExponent { p });
            }
        }
        if self.max_iterations == 0 {
            return Err(RecruitmentError::InvalidOption {
                name: "max_iterations",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        if self.time_limit_s.is_nan() || self.time_limit_s <= 0.0 {
            return Err(RecruitmentError::InvalidOption {
                name: "time_limit_s",
                value: self.time_limit_s,
                reason: "must be positive (infinity for no limit)",
            });
        }
        let positive_small = [
            ("tolerance_gap", self.tolerance_gap),
            ("tolerance_feasibility", self.tolerance_feasibility),
            ("max_residual_rel", self.max_residual_rel),
            ("unbalanced_tolerance_rel", self.unbalanced_tolerance_rel),
        ];
        for (name, value) in positive_small {
            if !(value.is_finite() && value > 0.0 && value < 1.0) {
                return Err(RecruitmentError::InvalidOption {
                    name,
                    value,
                    reason: "must be a number between 0 and 1 (exclusive)",
                });
            }
        }
        let non_negative = [
            ("moment_arm_zero_m", self.moment_arm_zero_m),
            ("zero_load_rel", self.zero_load_rel),
        ];
        for (name, value) in non_negative {
            if !(value.is_finite() && value >= 0.0) {
                return Err(RecruitmentError::InvalidOption {
                    name,
                    value,
                    reason: "must be a finite non-negative number",
                });
            }
        }
        if self.zero_load_rel >= 1.0 {
            return Err(RecruitmentError::InvalidOption {
                name: "zero_load_rel",
                value: self.zero_load_rel,
                reason: "must be below 1",
            });
        }
        Ok(())
    }
}
