//! Typed errors of the recruitment layer.

use thiserror::Error;

/// Why a recruitment problem could not be solved.
///
/// Every variant names the offending input (muscle, coordinate or option) so
/// that a simulation step that fails can be traced back to the model.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RecruitmentError {
    /// An input slice does not have the length implied by the others.
    #[error("{what} has length {found}, expected {expected}")]
    DimensionMismatch {
        /// Which input (e.g. `moment_arms_m`).
        what: &'static str,
        /// The length implied by the number of coordinates and muscles.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// A muscle strength is zero, negative or not finite.
    #[error("muscle {muscle}: strength {value} N is not a positive finite number")]
    InvalidStrength {
        /// Name of the muscle.
        muscle: String,
        /// The strength given (N).
        value: f64,
    },
    /// A minimum activation is not a number in [0, 1).
    #[error("muscle {muscle}: minimum activation {value} is not a number at least 0 and below 1")]
    InvalidMinActivity {
        /// Name of the muscle.
        muscle: String,
        /// The minimum activation given.
        value: f64,
    },
    /// A moment arm or a required generalized force is NaN or infinite.
    #[error("{what} is not finite ({value})")]
    NonFinite {
        /// Which value, naming its muscle and/or coordinate.
        what: String,
        /// The value given.
        value: f64,
    },
    /// The polynomial criterion's exponent is not a finite number above 1.
    #[error("polynomial criterion exponent p = {p} must be a finite number greater than 1")]
    InvalidExponent {
        /// The exponent given.
        p: f64,
    },
    /// A solver option is out of its range.
    #[error("recruitment option {name} = {value} is invalid: {reason}")]
    InvalidOption {
        /// Name of the field of `RecruitmentOptions`.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What the option must satisfy.
        reason: &'static str,
    },
    /// No non-negative muscle forces (within the bounds, if on) can supply the
    /// generalized force required at a coordinate.
    #[error("coordinate {coordinate} cannot be balanced (required {required_n_m} N m): {detail}")]
    Unbalanceable {
        /// Name of the coordinate that cannot be balanced (when several
        /// conflict, the one with the largest unbalanced load; `detail` lists
        /// the others).
        coordinate: String,
        /// The generalized force required there (N m, or N for a translation).
        required_n_m: f64,
        /// Why, in words.
        detail: String,
    },
    /// The interior-point solver stopped without a solution for a problem that
    /// is not infeasible (iteration or time limit, numerical trouble).
    #[error("the recruitment solver failed: {status}")]
    SolverFailed {
        /// The solver's status and what was tried.
        status: String,
    },
    /// A solution was found but its equilibrium residual is above the
    /// accepted limit even after polishing.
    #[error(
        "recruitment solution violates equilibrium: relative residual {residual_rel:e} above {limit:e} (solver status {status})"
    )]
    Inaccurate {
        /// `||C f - r|| / ||r||` of the best solution found.
        residual_rel: f64,
        /// `RecruitmentOptions::max_residual_rel`.
        limit: f64,
        /// The interior-point solver's status.
        status: String,
    },
}
