//! The recruitment problem (input) and its solution (output).

use super::error::RecruitmentError;

/// One recruitment problem: `minimise G(f)` subject to `C f = r`, `f >= 0`
/// (SCIENCE.md E5). Borrowed slices, so the simulation can build it every
/// step without copying.
#[derive(Debug, Clone, Copy)]
pub struct RecruitmentProblem<'a> {
    /// Names of the generalized coordinates: the rows of `C`.
    pub coordinate_names: &'a [String],
    /// Names of the muscles: the columns of `C`.
    pub muscle_names: &'a [String],
    /// `C`, row-major `n_coords x n_muscles`: `C[j * n_muscles + i]` is the
    /// moment arm of muscle `i` about coordinate `j` (m for a rotation, or
    /// dimensionless for a translation).
    pub moment_arms_m: &'a [f64],
    /// `r`, length `n_coords`: the generalized force the muscles must supply
    /// at each coordinate (N m, or N for a translation).
    pub required_n_m: &'a [f64],
    /// `N_i`, length `n_muscles`: the muscles' current strengths (N), positive.
    pub strengths_n: &'a [f64],
    /// Minimum activations `a_min_i` in [0, 1), length `n_muscles`, or empty
    /// for none: with `RecruitmentOptions::min_activation` on, every activity
    /// is kept at or above its minimum, `f_i >= a_min_i N_i` (E8's activity
    /// `f / N` is the activation times the current strength). The bound
    /// follows the current strength: a fatigued muscle's floor force falls
    /// with its strength, so the bound never asks for more than the muscle can
    /// give and its activity stays at least `a_min_i`.
    pub min_activities: &'a [f64],
}

impl RecruitmentProblem<'_> {
    /// Number of generalized coordinates (rows of `C`).
    pub fn n_coordinates(&self) -> usize {
        self.coordinate_names.len()
    }

    /// Number of muscles (columns of `C`).
    pub fn n_muscles(&self) -> usize {
        self.muscle_names.len()
    }

    /// Checks the dimensions, finiteness and strengths, naming the offending
    /// muscle or coordinate.
    pub fn validate(&self) -> Result<(), RecruitmentError> {
        self.validate_except_moment_arms()?;
        self.validate_moment_arms()
    }

    /// `validate` without the finiteness of `C` (the recruiter checks `C`
    /// only when it differs from the last problem's, which passed).
    pub(super) fn validate_except_moment_arms(&self) -> Result<(), RecruitmentError> {
        let n_c = self.n_coordinates();
        let n_m = self.n_muscles();
        let checks = [
            ("moment_arms_m", n_c * n_m, self.moment_arms_m.len()),
            ("required_n_m", n_c, self.required_n_m.len()),
            ("strengths_n", n_m, self.strengths_n.len()),
        ];
        if !self.min_activities.is_empty() && self.min_activities.len() != n_m {
            return Err(RecruitmentError::DimensionMismatch {
                what: "min_activities",
                expected: n_m,
                found: self.min_activities.len(),
            });
        }
        if let Some((muscle, value)) = first_failing(self.muscle_names, self.min_activities, |v| {
            (0.0..1.0).contains(&v)
        }) {
            return Err(RecruitmentError::InvalidMinActivity { muscle, value });
        }
        for (what, expected, found) in checks {
            if expected != found {
                return Err(RecruitmentError::DimensionMismatch {
                    what,
                    expected,
                    found,
                });
            }
        }
        if let Some((muscle, value)) = first_failing(self.muscle_names, self.strengths_n, |v| {
            v > 0.0 && v < f64::INFINITY
        }) {
            return Err(RecruitmentError::InvalidStrength { muscle, value });
        }
        if let Some((coordinate, value)) =
            first_failing(self.coordinate_names, self.required_n_m, |v| {
                v.abs() < f64::INFINITY
            })
        {
            return Err(RecruitmentError::NonFinite {
                what: format!("required generalized force at coordinate {coordinate}"),
                value,
            });
        }
        Ok(())
    }

    /// Every moment arm is finite (the dimensions checked already).
    pub(super) fn validate_moment_arms(&self) -> Result<(), RecruitmentError> {
        let n_m = self.n_muscles();
        if n_m > 0 {
            for (coordinate, row) in self
                .coordinate_names
                .iter()
                .zip(self.moment_arms_m.chunks_exact(n_m))
            {
                for (muscle, &value) in self.muscle_names.iter().zip(row) {
                    if !value.is_finite() {
                        return Err(RecruitmentError::NonFinite {
                            what: format!(
                                "moment arm of muscle {muscle} about coordinate {coordinate}"
                            ),
                            value,
                        });
                    }
                }
            }
        }
        Ok(())
    }
}

/// How a solution was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SolveStatus {
    /// The interior-point solver converged to its tolerances.
    #[default]
    Solved,
    /// The interior-point solver converged only to its reduced tolerances
    /// (still within `max_residual_rel` after polishing).
    AlmostSolved,
    /// All required generalized forces are zero: every force is zero and no
    /// solver ran.
    NoLoad,
}

impl std::fmt::Display for SolveStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let text = match self {
            SolveStatus::Solved => "solved",
            SolveStatus::AlmostSolved => "almost solved (reduced accuracy)",
            SolveStatus::NoLoad => "no load",
        };
        f.write_str(text)
    }
}

/// What recovered a step after the interior-point solver stopped without a
/// solution (iteration limit, insufficient progress) on a problem that is
/// feasible; tried in this order.
#[derive(
    Debug,
    Clone,
    Copy,
    Default,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    serde::Serialize,
    serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum Fallback {
    /// None was needed.
    #[default]
    None,
    /// The solver's last iterate gave the active set, and the dual Newton
    /// refinement solved it to a KKT-checked optimum (polynomial criteria).
    StalledIterate,
    /// Damped Newton ascent on the criterion's dual from the stalled
    /// iterate, which converges from any start (polynomial criteria; see
    /// `Refiner::dual_ascent`).
    DualAscent,
    /// The quadratic criterion's solution (p = 2, a QP) gave the active set
    /// for the refinement of the criterion's own optimum, KKT-checked.
    FromQuadratic,
    /// A fresh solver with clarabel's equilibration, more iterations and a
    /// larger regularisation solved it.
    OtherSettings,
    /// Only the least-squares balance succeeded: the forces balance every
    /// coordinate but are not the criterion's optimum.
    LeastSquares,
}

impl Fallback {
    /// Whether no fallback was needed (serde's skip test).
    pub fn is_none(&self) -> bool {
        *self == Fallback::None
    }

    /// Every path, in the order they are tried.
    pub const ALL: [Fallback; 6] = [
        Fallback::None,
        Fallback::StalledIterate,
        Fallback::DualAscent,
        Fallback::FromQuadratic,
        Fallback::OtherSettings,
        Fallback::LeastSquares,
    ];

    /// A short name for summaries.
    pub fn label(self) -> &'static str {
        match self {
            Fallback::None => "none",
            Fallback::StalledIterate => "stalled iterate refined",
            Fallback::DualAscent => "dual ascent",
            Fallback::FromQuadratic => "from the quadratic solution",
            Fallback::OtherSettings => "other solver settings",
            Fallback::LeastSquares => "least-squares balance (not optimal)",
        }
    }
}

/// The muscle forces of one recruitment problem, with diagnostics.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RecruitmentSolution {
    /// `f_i` (N), one per muscle, in the problem's muscle order.
    pub forces_n: Vec<f64>,
    /// `a_i = f_i / N_i` (E8); above 1 means overload when the upper bound is off.
    pub activities: Vec<f64>,
    /// `||C f - r||_2 / max(||r||_2, f64::MIN_POSITIVE)`.
    pub residual_rel: f64,
    /// `||C f - r||_2` (N m).
    pub residual_abs_n_m: f64,
    /// How the solution was obtained.
    pub status: SolveStatus,
    /// Interior-point iterations (0 when no interior-point solver ran).
    pub iterations: u32,
    /// Criterion value `G(f)` at the returned forces: `sum a_i^p` or `max a_i`.
    pub objective: f64,
    /// Time spent checking the input, reducing the problem and building or
    /// updating the solver's data (s).
    pub setup_time_s: f64,
    /// Time solving (s): the interior-point solver (all stages), or the
    /// warm-started Newton solve when that was used.
    pub solve_time_s: f64,
    /// Time spent polishing and computing the residual (s).
    pub polish_time_s: f64,
    /// True when the polynomial optimum was refined by Newton's method on the
    /// solver's active set and passed the KKT check (`refine.rs`); false for
    /// min/max, with polishing off, or when the check failed (the
    /// interior-point solution, projected onto `C f = r`, is returned then).
    pub refined: bool,
    /// True when the step was solved from the previous step's active set
    /// without the interior-point solver (`RecruitmentOptions::warm_start`).
    pub warm_started: bool,
    /// Min/max only: true when the tie-break stage (least squares among the
    /// min/max optima) was solved from the previous step's active set
    /// instead of a second interior-point solve.
    pub tie_break_warm_started: bool,
    /// True when the solver's structure from an earlier call was reused (only
    /// the numbers were updated).
    pub reused_structure: bool,
    /// How the step was recovered when the interior-point solver stopped
    /// short ([`Fallback::None`] when it did not).
    pub fallback: Fallback,
}

/// The first value (paired with its name) of which `holds` is false (as it
/// is of NaN wherever it compares), or `None`. The values are checked whole
/// first, folded in blocks without an early exit so that it vectorises (a
/// trunk problem has 300 muscles and is posed every step); only values
/// that fail are walked for the one to name.
fn first_failing(
    names: &[String],
    values: &[f64],
    holds: impl Fn(f64) -> bool + Copy,
) -> Option<(String, f64)> {
    let all_hold = values
        .chunks(64)
        .all(|block| block.iter().fold(true, |ok, &v| ok & holds(v)));
    if all_hold {
        return None;
    }
    names
        .iter()
        .zip(values)
        .find(|&(_, &v)| !holds(v))
        .map(|(name, &v)| (name.clone(), v))
}
