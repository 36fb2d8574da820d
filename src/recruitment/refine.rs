//! Optimality refinement for the polynomial criterion.
//!
//! An interior-point method's primal solution is accurate only to about the
//! square root of its duality-gap tolerance in the flat directions of the
//! criterion (about 1e-5 relative for `sum u^p` at a 1e-9 gap), while its
//! active set (which muscles are slack, which are at the upper bound) is
//! right long before that. Given the active set, the optimum solves the
//! smooth dual system
//!
//! ```text
//! u_k(y) = (g_k / p)^(1/(p-1)),  g = M' y   (free muscles)
//! sum_free M_k u_k(y) = b - sum_upper M_k u_max
//! ```
//!
//! in the few equilibrium multipliers `y`, which Newton's method solves to
//! rounding in a few steps (one for `p = 2`). The result is accepted only if
//! it passes the KKT conditions: every free muscle has `g_k > 0` and stays
//! below the bound, every slack muscle has `g_k <= 0`, every saturated one
//! `g_k >= p u_max^(p-1)`. Muscles that violate them move to the other set and
//! the system is solved again (a few rounds of an active-set method started
//! at the interior-point guess); if that does not settle, the caller keeps the
//! interior-point solution.
//!
//! With minimum activations the variables are the activities above the
//! floors `l` (`u = a - l`, see `reduce.rs`): a free muscle has `u_k =
//! (g_k/p)^(1/(p-1)) - l_k`, a slack one `u_k = 0` (activity at its floor,
//! `g_k <= p l_k^(p-1)`), a saturated one `u_k = u_max - l_k`. With `l = 0`
//! this is the system above.

use super::columns::{mirror_lower, Columns};
use super::polish::{factor_semidefinite, solve_factored, solve_semidefinite};

/// Newton steps per active set.
const NEWTON_STEPS: usize = 40;
/// Active-set corrections after the interior-point guess.
const ACTIVE_SET_ROUNDS: usize = 4;
/// Damped Newton steps of the dual ascent.
const DUAL_ASCENT_STEPS: usize = 2000;
/// Damped Newton steps of the dual ascent from the previous step's
/// multipliers (`warm_ascent`): from that close a start it settles in a few;
/// one that does not is left to the interior-point solver.
const WARM_ASCENT_STEPS: usize = 60;

/// A chord step (the last factor reused) that shrinks the equations' norm
/// by less than this factor is kept, but the next step takes a fresh
/// Jacobian: the old one has gone stale (on the trunk's dynamic trial a
/// factor kept for many steps contracted by only 0.35 per step, some twenty
/// evaluations where two Newton steps do).
const CHORD_CONTRACTION: f64 = 0.1;

/// A predicted start (see `newton`) is taken without comparing it with the
/// previous solution while its norm is at most this many times the last
/// warm start's starting norm.
const PREDICTION_ACCEPT: f64 = 10.0;

/// The equations' norm (the load has unit norm) at which Newton's method
/// stops: the least rounding tolerance (`rounding_tolerance` never asks for
/// less), so every point this close is accepted, and a step further only
/// trades rounding noise. (Iterating on towards 1e-15 cost the trunk's
/// isometric steps two to four evaluations, a tolerance and often a
/// Jacobian each, for digits below 1e-13 of the load.)
const SETTLED_NORM: f64 = 1e-13;

/// The rounding tolerance's share of the terms the equations sum (see
/// `rounding_tolerance`).
const TERMS_TOLERANCE: f64 = 1e-11;

/// Relative slack allowed in the KKT sign checks.
const KKT_TOLERANCE: f64 = 1e-9;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Set {
    Slack,
    Free,
    Saturated,
}

/// What the active-set loop does when the Newton system of its sets has no
/// solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum OnInconsistentSets {
    /// Frees the bounded muscles, then every muscle, and starts again: sets
    /// read from interior-point duals are often inconsistent near a bound.
    Release,
    /// Gives up: the sets came from a previous step or an ascent, and the
    /// caller has another way to solve.
    Fail,
}

/// Work buffers of the refinement, reused between calls.
#[derive(Debug, Default, Clone)]
pub(super) struct Refiner {
    sets: Vec<Set>,
    y: Vec<f64>,
    trial_y: Vec<f64>,
    g: Vec<f64>,
    target: Vec<f64>,
    equation: Vec<f64>,
    /// `g` and `equation` of the iterate before a chord step (see `newton`).
    last_g: Vec<f64>,
    last_equation: Vec<f64>,
    jacobian: Vec<f64>,
    /// Per equation: the magnitude of its terms (rounding tolerance).
    column: Vec<f64>,
    step: Vec<f64>,
    /// Per muscle: the floor `l_k` of its activity (0 without minimum
    /// activations); set by each public entry point.
    floors: Vec<f64>,
    /// `sets` and `y` hold a converged state usable by `warm_start`.
    warm: bool,
    /// The multipliers `warm_start` started from (the previous converged
    /// state), kept for `warm_ascent`; empty when there were none.
    warm_y: Vec<f64>,
    /// The Cholesky factor of the last Newton Jacobian (`m_e x m_e`), and
    /// whether a warm start may take chord steps with it (see `newton`).
    factor: Vec<f64>,
    chord: bool,
    /// The last rounding tolerance computed (see `newton`).
    tolerance_hint: Option<f64>,
    /// The converged multipliers of the warm start before the last one
    /// (empty when that was no warm start of this shape): with `y` they
    /// extrapolate the next step's multipliers (see `newton`).
    previous_y: Vec<f64>,
    /// The converged multipliers of the warm start before that one (empty
    /// alike): with `previous_y` and `y` a quadratic extrapolation.
    older_y: Vec<f64>,
    oldest_y: Vec<f64>,
    /// The first Newton iteration of this warm start starts from the
    /// extrapolated multipliers.
    predict: bool,
    /// The equations' norm the last warm start started from.
    start_norm: Option<f64>,
    /// The ascent's activities, kept while its active set is solved.
    ascended: Vec<f64>,
}

impl Refiner {
    /// Refines `u` (scaled activities, `M` by columns,
    /// `load.len() x u.len()`) to the exact optimum of `sum u^p` on the
    /// active set read from the interior-point duals. Returns `true` and
    /// overwrites `u` when the result satisfies the KKT conditions; leaves
    /// `u` unchanged otherwise.
    #[allow(clippy::too_many_arguments)]
    pub fn refine(
        &mut self,
        matrix: &Columns,
        load: &[f64],
        u: &mut [f64],
        lower_duals: &[f64],
        upper_duals: &[f64],
        upper: Option<f64>,
        floors: &[f64],
        p: f64,
    ) -> bool {
        let n_u = u.len();
        let m_e = load.len();
        if n_u == 0 || m_e == 0 || matrix.n_cols() != n_u || matrix.n_rows() != m_e {
            return false;
        }
        self.set_floors(floors, n_u);
        self.forget_prediction();
        // The buffers of the warm starts that follow, made here, where the
        // interior-point solve allocates anyway: a warm step allocates
        // nothing.
        self.warm_y.reserve(m_e);
        self.previous_y.reserve(m_e);
        self.older_y.reserve(m_e);
        self.oldest_y.reserve(m_e);
        self.last_g.reserve(n_u);
        self.last_equation.reserve(m_e);
        self.ascended.reserve(n_u);
        self.factor.reserve(m_e * m_e);
        let u_max = upper.unwrap_or(f64::INFINITY);
        self.sets.clear();
        let floors = &self.floors;
        self.sets.extend((0..n_u).map(|k| {
            let lower_dual = lower_duals.get(k).copied().unwrap_or(0.0);
            let upper_dual = upper_duals.get(k).copied().unwrap_or(0.0);
            if u[k] <= lower_dual {
                Set::Slack
            } else if upper.is_some() && u_max - floors[k] - u[k] <= upper_dual {
                Set::Saturated
            } else {
                Set::Free
            }
        }));

        self.initial_multipliers(matrix, u, m_e, p);
        self.iterate(matrix, load, u, u_max, p, OnInconsistentSets::Release)
    }

    /// Solves the problem from the sets and multipliers of the last
    /// successful refinement (the previous simulation step), without an
    /// interior-point solution: in a simulation the active set rarely changes
    /// between steps, so this usually takes two or three Newton steps. Same
    /// acceptance test as `refine`; returns `false` (and leaves `u`) if there
    /// is no usable previous state or it does not settle, and the caller then
    /// runs the interior-point solver. The caller must call `invalidate` when
    /// the problem's shape changes.
    pub fn warm_start(
        &mut self,
        matrix: &Columns,
        load: &[f64],
        u: &mut [f64],
        upper: Option<f64>,
        floors: &[f64],
        p: f64,
    ) -> bool {
        let n_u = u.len();
        let m_e = load.len();
        if !self.warm
            || self.sets.len() != n_u
            || self.y.len() != m_e
            || matrix.n_cols() != n_u
            || matrix.n_rows() != m_e
        {
            self.warm_y.clear();
            return false;
        }
        self.warm_y.clone_from(&self.y);
        self.set_floors(floors, n_u);
        self.chord = self.factor.len() == m_e * m_e;
        self.predict = self.previous_y.len() == m_e;
        let settled = self.iterate(
            matrix,
            load,
            u,
            upper.unwrap_or(f64::INFINITY),
            p,
            OnInconsistentSets::Fail,
        );
        self.chord = false;
        self.predict = false;
        if settled {
            std::mem::swap(&mut self.oldest_y, &mut self.older_y);
            std::mem::swap(&mut self.older_y, &mut self.previous_y);
            self.previous_y.clone_from(&self.warm_y);
        } else {
            self.forget_prediction();
        }
        settled
    }

    /// Solves the problem without an active set to start from, by damped
    /// Newton ascent on the concave dual
    ///
    /// ```text
    /// D(y) = b'y - sum_k psi(M_k' y),   psi(g) = max over 0 <= u <= u_max of (g u - u^p)
    /// ```
    ///
    /// whose gradient is the equilibrium residual `b - sum_k M_k u_k(y)` with
    /// `u_k = clamp((g_k/p)^(1/(p-1)), 0, u_max)`: every iterate satisfies
    /// the sign conditions of the KKT system by construction, and a line
    /// search on `D` makes the method converge from any start, where the
    /// active-set Newton iteration of `refine` can cycle or diverge (steps
    /// whose strengths span many orders of magnitude, exhausted muscles
    /// beside fresh ones). Starts from the multipliers the activities in `u`
    /// imply (all muscles taken as free); the active set it converges to is
    /// then solved exactly by `refine`'s iteration when that settles.
    /// Returns `true` and overwrites `u` on convergence to the rounding
    /// level of the dual.
    #[allow(clippy::needless_range_loop)] // u, g and sets side by side
    #[allow(clippy::too_many_arguments)]
    pub fn dual_ascent(
        &mut self,
        matrix: &Columns,
        load: &[f64],
        u: &mut [f64],
        upper: Option<f64>,
        floors: &[f64],
        p: f64,
    ) -> bool {
        let m_e = load.len();
        if !self.begin_ascent(matrix, m_e, u.len(), floors) {
            return false;
        }
        let u_max = upper.unwrap_or(f64::INFINITY);
        if u.iter().all(|v| *v <= 0.0) {
            u.fill(1.0);
        }
        self.initial_multipliers(matrix, u, m_e, p);
        self.ascend(matrix, load, u, u_max, p, DUAL_ASCENT_STEPS)
    }

    /// The dual ascent of `dual_ascent` started from the multipliers the
    /// last `warm_start` started from, when that failed: the active set
    /// changed more than its Newton iteration on fixed sets can follow (a
    /// dynamic trial's turning point, a muscle leaving the slack set beside
    /// a saturating one), but the previous step's multipliers are still close
    /// to the new optimum. At most `WARM_ASCENT_STEPS` damped Newton steps;
    /// `false` (and `u` to be overwritten) when there is no previous state or
    /// the ascent does not settle in them.
    pub fn warm_ascent(
        &mut self,
        matrix: &Columns,
        load: &[f64],
        u: &mut [f64],
        upper: Option<f64>,
        floors: &[f64],
        p: f64,
    ) -> bool {
        let m_e = load.len();
        if self.warm_y.len() != m_e || !self.begin_ascent(matrix, m_e, u.len(), floors) {
            return false;
        }
        self.y.clone_from(&self.warm_y);
        let u_max = upper.unwrap_or(f64::INFINITY);
        self.ascend(matrix, load, u, u_max, p, WARM_ASCENT_STEPS)
    }

    /// The common start of the ascents: no warm state until one settles, the
    /// shapes checked (`false` when they do not fit), the floors set and
    /// every muscle free.
    fn begin_ascent(&mut self, matrix: &Columns, m_e: usize, n_u: usize, floors: &[f64]) -> bool {
        self.warm = false;
        self.forget_prediction();
        if n_u == 0 || m_e == 0 || matrix.n_cols() != n_u || matrix.n_rows() != m_e {
            return false;
        }
        self.set_floors(floors, n_u);
        self.previous_y.reserve(m_e);
        self.older_y.reserve(m_e);
        self.oldest_y.reserve(m_e);
        self.last_g.reserve(n_u);
        self.last_equation.reserve(m_e);
        self.sets.clear();
        self.sets.resize(n_u, Set::Free);
        true
    }

    /// Damped Newton ascent on the dual from `self.y` (see `dual_ascent`),
    /// then the exact solution on the active set it converges to.
    #[allow(clippy::needless_range_loop)] // u, g and sets side by side
    fn ascend(
        &mut self,
        matrix: &Columns,
        load: &[f64],
        u: &mut [f64],
        u_max: f64,
        p: f64,
        max_steps: usize,
    ) -> bool {
        let n_u = u.len();
        let m_e = load.len();
        let (mut value, mut norm) = self.dual_value(matrix, load, u, u_max, p);
        let mut converged = false;
        for _ in 0..max_steps {
            let tolerance = self.ascent_tolerance(matrix, load, u, u_max, p);
            if norm <= tolerance {
                converged = true;
                break;
            }
            // Newton direction H^+ r, H = sum over the interior muscles of
            // M_k M_k' du/dg; steepest ascent where H has no curvature.
            self.jacobian.clear();
            self.jacobian.resize(m_e * m_e, 0.0);
            for k in 0..n_u {
                let g = self.g[k];
                let activity = u[k] + self.floors[k];
                if u[k] > 0.0 && activity < u_max && g > 0.0 {
                    matrix.add_outer_lower(k, activity / ((p - 1.0) * g), &mut self.jacobian);
                }
            }
            mirror_lower(&mut self.jacobian, m_e);
            self.step.clear();
            self.step.extend_from_slice(&self.equation);
            solve_semidefinite(&mut self.jacobian, &mut self.step, m_e);
            let mut slope: f64 = self
                .step
                .iter()
                .zip(&self.equation)
                .map(|(d, r)| d * r)
                .sum();
            if slope.is_nan() || slope <= 0.0 {
                self.step.clone_from(&self.equation);
                slope = norm * norm;
            }
            self.trial_y.clone_from(&self.y);
            let mut alpha = 1.0;
            let mut improved = false;
            for _ in 0..60 {
                for ((y, y0), d) in self.y.iter_mut().zip(&self.trial_y).zip(&self.step) {
                    *y = y0 + alpha * d;
                }
                let (trial_value, trial_norm) = self.dual_value(matrix, load, u, u_max, p);
                if trial_value >= value + 1e-4 * alpha * slope || trial_norm < 0.5 * norm {
                    value = trial_value;
                    norm = trial_norm;
                    improved = true;
                    break;
                }
                alpha *= 0.5;
            }
            if !improved {
                self.y.clone_from(&self.trial_y);
                let (_, stalled) = self.dual_value(matrix, load, u, u_max, p);
                converged = stalled <= self.ascent_tolerance(matrix, load, u, u_max, p);
                break;
            }
        }
        if !converged {
            return false;
        }
        // `ascent_tolerance` left the sets of the final `u` in `self.sets`:
        // the exact solution on that active set, when it settles.
        self.ascended.clear();
        self.ascended.extend_from_slice(u);
        if !self.iterate(matrix, load, u, u_max, p, OnInconsistentSets::Fail) {
            u.copy_from_slice(&self.ascended);
        }
        self.warm = true;
        true
    }

    /// The dual value `D(y)` at `self.y` (see `dual_ascent`), with
    /// `self.g`, `u` and the residual `self.equation = b - M u` set; returns
    /// it and the residual norm.
    #[allow(clippy::needless_range_loop)] // u and g side by side
    fn dual_value(
        &mut self,
        matrix: &Columns,
        load: &[f64],
        u: &mut [f64],
        u_max: f64,
        p: f64,
    ) -> (f64, f64) {
        let n_u = u.len();
        self.g.clear();
        self.g.extend((0..n_u).map(|k| matrix.dot(k, &self.y)));
        self.equation.clear();
        self.equation.extend_from_slice(load);
        let mut value: f64 = load.iter().zip(&self.y).map(|(b, y)| b * y).sum();
        for k in 0..n_u {
            let g = self.g[k];
            let floor = self.floors[k];
            let activity = free_activity(g, p).min(u_max).max(floor);
            let above = activity - floor;
            u[k] = above;
            if above > 0.0 {
                // psi(g) = max over the interval of g u - ((l + u)^p - l^p).
                let floor_term = if floor > 0.0 { floor.powf(p) } else { 0.0 };
                value -= g * above - (activity.powf(p) - floor_term);
                matrix.add_scaled(k, -above, &mut self.equation);
            }
        }
        let norm = self.equation.iter().map(|e| e * e).sum::<f64>().sqrt();
        (value, norm)
    }

    /// `rounding_tolerance` for the sets `u` implies.
    #[allow(clippy::needless_range_loop)] // u and sets side by side
    fn ascent_tolerance(
        &mut self,
        matrix: &Columns,
        load: &[f64],
        u: &[f64],
        u_max: f64,
        p: f64,
    ) -> f64 {
        let n_u = u.len();
        self.target.clear();
        self.target.extend_from_slice(load);
        for k in 0..n_u {
            let floor = self.floors[k];
            self.sets[k] = if u[k] <= 0.0 {
                Set::Slack
            } else if u[k] + floor >= u_max {
                matrix.add_scaled(k, floor - u_max, &mut self.target);
                Set::Saturated
            } else {
                if floor != 0.0 {
                    matrix.add_scaled(k, floor, &mut self.target);
                }
                Set::Free
            };
        }
        self.rounding_tolerance(matrix, n_u, p)
    }

    /// Forgets the state `warm_start` would start from.
    pub fn invalidate(&mut self) {
        self.warm = false;
        self.factor.clear();
        self.forget_prediction();
    }

    /// Forgets the last steps' multipliers and starting norm: the next warm
    /// start begins from the plain last solution.
    fn forget_prediction(&mut self) {
        self.previous_y.clear();
        self.older_y.clear();
        self.oldest_y.clear();
        self.start_norm = None;
    }

    /// Copies the floors (all 0 when `floors` is empty).
    fn set_floors(&mut self, floors: &[f64], n_u: usize) {
        self.floors.clear();
        if floors.len() == n_u {
            self.floors.extend_from_slice(floors);
        } else {
            self.floors.resize(n_u, 0.0);
        }
    }

    /// The active-set loop from the current sets and multipliers; on
    /// success writes `u` and keeps the state for `warm_start`.
    fn iterate(
        &mut self,
        matrix: &Columns,
        load: &[f64],
        u: &mut [f64],
        u_max: f64,
        p: f64,
        on_inconsistent: OnInconsistentSets,
    ) -> bool {
        let n_u = u.len();
        let m_e = load.len();
        self.warm = false;
        let mut releases = 0;
        for _ in 0..n_u + ACTIVE_SET_ROUNDS {
            if !self.newton(matrix, load, n_u, u_max, p) {
                // The sets from the interior-point duals are inconsistent
                // (typically several muscles within the solver's precision of
                // the bound, not all of which can be saturated). Start again
                // with the bounded muscles free, then with every muscle free;
                // the corrections below add the bounds back one at a time.
                let release_all = releases > 0 || !self.sets.contains(&Set::Saturated);
                if on_inconsistent == OnInconsistentSets::Fail
                    || releases >= 2
                    || (release_all && self.sets.iter().all(|s| *s == Set::Free))
                {
                    return false;
                }
                releases += if release_all { 2 } else { 1 };
                for set in &mut self.sets {
                    if release_all || *set == Set::Saturated {
                        *set = Set::Free;
                    }
                }
                self.initial_multipliers(matrix, u, m_e, p);
                continue;
            }
            self.complete_multiplier_products(matrix, n_u);
            if self.correct_sets(n_u, u_max, p) {
                for (k, value) in u.iter_mut().enumerate() {
                    let floor = self.floors[k];
                    *value = match self.sets[k] {
                        Set::Slack => 0.0,
                        Set::Free => (free_activity(self.g[k], p) - floor).max(0.0),
                        Set::Saturated => u_max - floor,
                    };
                }
                self.warm = true;
                return true;
            }
        }
        false
    }

    /// Least-squares fit of `M_F' y = p u_F^(p-1)` over the free muscles:
    /// the multipliers the interior-point activities imply.
    fn initial_multipliers(&mut self, matrix: &Columns, u: &[f64], m_e: usize, p: f64) {
        let n_u = u.len();
        self.jacobian.clear();
        self.jacobian.resize(m_e * m_e, 0.0);
        self.y.clear();
        self.y.resize(m_e, 0.0);
        for k in (0..n_u).filter(|&k| self.sets[k] == Set::Free) {
            let h = p * (u[k] + self.floors[k]).max(0.0).powf(p - 1.0);
            matrix.add_scaled(k, h, &mut self.y);
            matrix.add_outer_lower(k, 1.0, &mut self.jacobian);
        }
        mirror_lower(&mut self.jacobian, m_e);
        solve_semidefinite(&mut self.jacobian, &mut self.y, m_e);
    }

    /// Checks the KKT conditions at `self.g`; returns `true` if they hold,
    /// otherwise corrects the sets for the next round: free muscles with
    /// `g <= 0` and slack ones with `g > 0` switch all at once, while bounds
    /// are added or removed one muscle at a time (the worst), because
    /// saturating one muscle often relieves another.
    fn correct_sets(&mut self, n_u: usize, u_max: f64, p: f64) -> bool {
        let scale = self
            .g
            .iter()
            .fold(0.0_f64, |acc, g| acc.max(g.abs()))
            .max(f64::MIN_POSITIVE);
        let saturation_gradient = p * u_max.powf(p - 1.0);
        let mut holds = true;
        let mut worst_over: Option<(usize, f64)> = None;
        let mut worst_under: Option<(usize, f64)> = None;
        for k in 0..n_u {
            let g = self.g[k];
            let floor = self.floors[k];
            // The marginal at which a muscle leaves its floor: p l^(p-1).
            let release = if floor > 0.0 {
                p * floor.powf(p - 1.0)
            } else {
                0.0
            };
            match self.sets[k] {
                Set::Free if g <= release => {
                    self.sets[k] = Set::Slack;
                    holds = false;
                }
                Set::Free => {
                    let excess = free_activity(g, p) / u_max;
                    if excess > 1.0 && worst_over.is_none_or(|(_, e)| excess > e) {
                        worst_over = Some((k, excess));
                    }
                }
                Set::Slack if g > release + KKT_TOLERANCE * scale => {
                    self.sets[k] = Set::Free;
                    holds = false;
                }
                Set::Saturated if g < saturation_gradient - KKT_TOLERANCE * scale => {
                    let shortfall = saturation_gradient - g;
                    if worst_under.is_none_or(|(_, s)| shortfall > s) {
                        worst_under = Some((k, shortfall));
                    }
                }
                _ => {}
            }
        }
        if let Some((k, _)) = worst_over {
            self.sets[k] = Set::Saturated;
            holds = false;
        } else if let Some((k, _)) = worst_under {
            self.sets[k] = Set::Free;
            holds = false;
        }
        holds
    }

    /// Newton's method on the dual system for the current sets, from
    /// `self.y`; leaves `g = M' y` of the result's free muscles in `self.g`. Returns `false`
    /// if it does not converge.
    fn newton(&mut self, matrix: &Columns, load: &[f64], n_u: usize, u_max: f64, p: f64) -> bool {
        let m_e = load.len();
        self.target.clear();
        self.target.extend_from_slice(load);
        for k in 0..n_u {
            let floor = self.floors[k];
            match self.sets[k] {
                Set::Saturated => matrix.add_scaled(k, floor - u_max, &mut self.target),
                Set::Free if floor != 0.0 => matrix.add_scaled(k, floor, &mut self.target),
                _ => {}
            }
        }
        let first_round = self.predict;
        let mut norm = if self.predict {
            self.predict = false;
            self.predicted_start(matrix, n_u, p)
        } else {
            self.evaluate(matrix, n_u, p)
        };
        // The warm start's own starting norm (not a later active-set
        // round's), what the next prediction is judged against.
        if self.chord && (first_round || self.start_norm.is_none()) {
            self.start_norm = Some(norm);
        }
        // A warm start takes chord steps: the last Jacobian's factor, which
        // one step of a simulation hardly changes, instead of a new Jacobian
        // and factor (most of a step's cost on the trunk). A chord step that
        // does not shrink the norm hands over to a full Newton step from the
        // last iterate, one that shrinks it by less than CHORD_CONTRACTION
        // is kept but the next step takes a fresh Jacobian, and after a
        // full Newton step the next one tries that step's factor again.
        let warm = self.chord;
        let mut chord = warm && self.factor.len() == m_e * m_e;
        for _ in 0..NEWTON_STEPS {
            if norm <= SETTLED_NORM {
                return true;
            }
            // At the rounding floor of the equations' terms a Newton step
            // only trades rounding noise: one step that does not at least
            // halve the norm (or a failed full step) ends the iteration
            // there, instead of up to NEWTON_STEPS Jacobians with 40
            // backtracking evaluations each (on the trunk with a shoulder
            // girdle that was 90 % of a warm solve). The tolerance costs an
            // evaluation, so a chord step asks for it only when it did not
            // halve the norm (the only case its answer decides), and a full
            // step before the backtracking that it decides.
            let at_floor = !chord && self.at_rounding_floor(matrix, n_u, p, norm);
            if !chord {
                // Jacobian M_F diag(du/dg) M_F' (symmetric: the lower
                // triangle is summed from each free muscle's column, then
                // mirrored).
                self.jacobian.clear();
                self.jacobian.resize(m_e * m_e, 0.0);
                for k in (0..n_u).filter(|&k| self.sets[k] == Set::Free) {
                    let g = self.g[k];
                    if g == 0.0 {
                        continue;
                    }
                    let derivative = extended_activity(g, p) / ((p - 1.0) * g);
                    matrix.add_outer_lower(k, derivative, &mut self.jacobian);
                }
                mirror_lower(&mut self.jacobian, m_e);
                factor_semidefinite(&mut self.jacobian, m_e);
                std::mem::swap(&mut self.jacobian, &mut self.factor);
            }
            self.step.clear();
            self.step.extend_from_slice(&self.equation);
            solve_factored(&self.factor, &mut self.step, m_e);
            self.trial_y.clone_from(&self.y);
            if chord {
                for ((y, y0), s) in self.y.iter_mut().zip(&self.trial_y).zip(&self.step) {
                    *y = y0 - s;
                }
                // The last iterate's terms are kept for going back to it.
                std::mem::swap(&mut self.g, &mut self.last_g);
                std::mem::swap(&mut self.equation, &mut self.last_equation);
                let trial = self.evaluate(matrix, n_u, p);
                if trial <= 0.5 * norm {
                    chord = trial <= CHORD_CONTRACTION * norm;
                    norm = trial;
                    continue;
                }
                if trial < norm {
                    let at_floor = self.at_rounding_floor(matrix, n_u, p, norm);
                    norm = trial;
                    if at_floor {
                        return true;
                    }
                    chord = false;
                    continue;
                }
                // Back to the last iterate: converged there when it lies
                // within the rounding tolerance (a step from it only trades
                // rounding noise), otherwise on with Newton steps.
                self.y.clone_from(&self.trial_y);
                std::mem::swap(&mut self.g, &mut self.last_g);
                std::mem::swap(&mut self.equation, &mut self.last_equation);
                if self.at_rounding_floor(matrix, n_u, p, norm) {
                    return true;
                }
                chord = false;
                continue;
            }
            // Backtracking on the equation norm.
            let mut alpha = 1.0;
            let mut improved = false;
            let mut halved = false;
            for _ in 0..40 {
                for ((y, y0), s) in self.y.iter_mut().zip(&self.trial_y).zip(&self.step) {
                    *y = y0 - alpha * s;
                }
                let trial = self.evaluate(matrix, n_u, p);
                if trial < norm {
                    halved = trial <= 0.5 * norm;
                    norm = trial;
                    improved = true;
                    break;
                }
                if at_floor {
                    break;
                }
                alpha *= 0.5;
            }
            if !improved {
                self.y.clone_from(&self.trial_y);
                self.evaluate(matrix, n_u, p);
                return self.within_rounding(matrix, n_u, p, norm);
            }
            if at_floor && !halved {
                return true;
            }
            // A full step that halved the norm: the next may reuse its
            // factor. A damped one (far from the solution, the active set
            // just changed) keeps to Newton steps.
            chord = warm && alpha == 1.0 && halved;
        }
        self.within_rounding(matrix, n_u, p, norm)
    }

    /// `norm <= rounding_tolerance(..)`, without computing the tolerance
    /// when `norm` is below its lower bound `1e-11 ||target||` (the terms'
    /// sums include the target's entries): on the trunk the full tolerance,
    /// two passes over the columns, was a tenth of a step.
    fn within_rounding(&mut self, matrix: &Columns, n_u: usize, p: f64, norm: f64) -> bool {
        norm <= self.tolerance_lower_bound() || norm <= self.rounding_tolerance(matrix, n_u, p)
    }

    /// A lower bound of `rounding_tolerance` that costs one pass over the
    /// target.
    fn tolerance_lower_bound(&self) -> f64 {
        let target = self.target.iter().map(|t| t * t).sum::<f64>().sqrt();
        (TERMS_TOLERANCE * target).max(SETTLED_NORM)
    }

    /// Whether `norm` is within the rounding tolerance (`rounding_tolerance`
    /// at the current point); far above the last tolerance computed it is
    /// not computed (the iteration then takes one step more than needed at
    /// worst, and the final tests always compute it).
    fn at_rounding_floor(&mut self, matrix: &Columns, n_u: usize, p: f64, norm: f64) -> bool {
        if norm <= self.tolerance_lower_bound() {
            return true;
        }
        self.tolerance_hint.is_none_or(|t| norm <= 1e3 * t) && {
            let tolerance = self.rounding_tolerance(matrix, n_u, p);
            self.tolerance_hint = Some(tolerance);
            norm <= tolerance
        }
    }

    /// The first point of a warm start's Newton iteration, evaluated (its
    /// norm returned): the multipliers extrapolated from the last three
    /// steps' by the quadratic through them (`3 (y - previous_y) +
    /// older_y`; linearly, `2 y - previous_y`, from two), which on a smooth
    /// trajectory start far closer (on the trunk's dynamic trial the linear
    /// one 1e-5 against 2e-3; on its isometric trial the quadratic 2e-12
    /// where the linear one starts at 2e-8, a chord step instead of three
    /// and a tolerance), unless that is far worse than the last warm start's
    /// start (a turning point of the motion, a jump of the load): then
    /// whichever of it and the last solution is closer.
    fn predicted_start(&mut self, matrix: &Columns, n_u: usize, p: f64) -> f64 {
        self.trial_y.clone_from(&self.y);
        if self.oldest_y.len() == self.y.len() {
            for (((y, previous), older), oldest) in self
                .y
                .iter_mut()
                .zip(&self.previous_y)
                .zip(&self.older_y)
                .zip(&self.oldest_y)
            {
                *y = 4.0 * (*y + older) - 6.0 * previous - oldest;
            }
        } else if self.older_y.len() == self.y.len() {
            for ((y, previous), older) in self.y.iter_mut().zip(&self.previous_y).zip(&self.older_y)
            {
                *y = 3.0 * (*y - previous) + older;
            }
        } else {
            for (y, previous) in self.y.iter_mut().zip(&self.previous_y) {
                *y += *y - previous;
            }
        }
        let predicted = self.evaluate(matrix, n_u, p);
        if self
            .start_norm
            .is_some_and(|start| predicted <= PREDICTION_ACCEPT * start)
        {
            return predicted;
        }
        std::mem::swap(&mut self.y, &mut self.trial_y);
        let plain = self.evaluate(matrix, n_u, p);
        if plain <= predicted || predicted.is_nan() {
            return plain;
        }
        std::mem::swap(&mut self.y, &mut self.trial_y);
        self.evaluate(matrix, n_u, p)
    }

    /// The residual norm at which a stalled Newton iteration counts as
    /// converged: 1e-13, or 1e-11 of the terms the equations sum
    /// (`|M_ak u_k|` and the target), whichever is larger. For a large `p`
    /// the free activities `(g/p)^(1/(p-1))` of nearly slack muscles have
    /// steep derivatives, the Jacobian is ill-conditioned and the
    /// backtracking stalls at about 1e-12 of the terms; an absolute 1e-13
    /// alone rejected every warm start of the 222-muscle trunk at p = 5 (the
    /// interior-point fallback is accurate only to about 1e-8).
    fn rounding_tolerance(&mut self, matrix: &Columns, n_u: usize, p: f64) -> f64 {
        self.column.clear();
        self.column.extend(self.target.iter().map(|t| t.abs()));
        for k in (0..n_u).filter(|&k| self.sets[k] == Set::Free) {
            let u = extended_activity(self.g[k], p).abs();
            let (rows, values) = matrix.column(k);
            for (&a, v) in rows.iter().zip(values) {
                self.column[a] += (v * u).abs();
            }
        }
        let sum_squares: f64 = self.column.iter().map(|m| m * m).sum();
        let terms = (TERMS_TOLERANCE * sum_squares.sqrt()).max(SETTLED_NORM);
        // The rounding the multipliers carry into the free activities: g_k
        // = M_k' y is a sum whose terms can be many orders of magnitude
        // larger than the result (an exhausted muscle beside fresh ones
        // needs large multipliers that cancel on the fresh columns), so it is
        // known only to about m_e ulps of sum |M_ak y_a| (the standard bound
        // of a dot product), and each free activity to that times du/dg.
        self.column.clear();
        self.column.resize(self.target.len(), 0.0);
        let ulps = self.target.len() as f64 * f64::EPSILON;
        for k in (0..n_u).filter(|&k| self.sets[k] == Set::Free) {
            let g = self.g[k];
            if g == 0.0 {
                continue;
            }
            let (rows, values) = matrix.column(k);
            let magnitude: f64 = rows
                .iter()
                .zip(values)
                .map(|(&a, v)| (v * self.y[a]).abs())
                .sum();
            let slope = (extended_activity(g, p) / ((p - 1.0) * g)).abs();
            let error = ulps * magnitude * slope;
            for (&a, v) in rows.iter().zip(values) {
                self.column[a] += (v * error).abs();
            }
        }
        let carried = self.column.iter().map(|m| m * m).sum::<f64>().sqrt();
        terms.max(carried)
    }

    /// `g = M' y` of the muscles that are not free, which `evaluate` leaves
    /// out (the same products as for the free ones).
    fn complete_multiplier_products(&mut self, matrix: &Columns, n_u: usize) {
        for ((k, g), set) in self.g.iter_mut().enumerate().zip(&self.sets).take(n_u) {
            if *set != Set::Free {
                *g = matrix.dot(k, &self.y);
            }
        }
    }

    /// Sets `g = M' y` of the free muscles (0 for the others) and
    /// `equation = M_F u_F(y) - target`; returns its norm.
    fn evaluate(&mut self, matrix: &Columns, n_u: usize, p: f64) -> f64 {
        self.g.clear();
        self.equation.clear();
        self.equation.extend(self.target.iter().map(|t| -t));
        // One pass over the columns (each read once, while it is in cache).
        // Newton's method reads `g` of the free muscles only: the others'
        // (0 here) are computed once it has converged, for the KKT check
        // (`complete_multiplier_products`); on the trunk a third of the
        // columns are not free.
        for (k, set) in self.sets.iter().enumerate().take(n_u) {
            if *set == Set::Free {
                let g = matrix.dot_then_add(
                    k,
                    &self.y,
                    |g| extended_activity(g, p),
                    &mut self.equation,
                );
                self.g.push(g);
            } else {
                self.g.push(0.0);
            }
        }
        self.equation.iter().map(|e| e * e).sum::<f64>().sqrt()
    }
}

/// The odd extension `sign(g) |g/p|^(1/(p-1))` of the free activity, used
/// inside Newton's method: it keeps the dual system the gradient of a smooth
/// strictly convex function, so an iterate with some `g_k < 0` is not stuck
/// at a zero Jacobian; the KKT check then moves such muscles to the slack set.
fn extended_activity(g: f64, p: f64) -> f64 {
    g.signum() * root(g.abs() / p, p)
}

/// `x^(1/(p-1))` for `x >= 0`: the power the optimality condition of
/// `sum u^p` inverts. The study's p = 3 (a square root) and p = 2 are
/// computed directly: `powf` was a third of a warm-started solve's time.
fn root(x: f64, p: f64) -> f64 {
    if p == 3.0 {
        x.sqrt()
    } else if p == 2.0 {
        x
    } else {
        x.powf(1.0 / (p - 1.0))
    }
}

/// The optimal activity of a free muscle with marginal `g`: `(g/p)^(1/(p-1))`.
fn free_activity(g: f64, p: f64) -> f64 {
    if g <= 0.0 {
        0.0
    } else {
        root(g / p, p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// From a rough guess with wrong duals, the refinement finds the exact
    /// p = 3 optimum of one row with two muscles (closed form
    /// u_k = (m_k y / 3)^(1/2), m . u = b), to 2e-13 (Newton's method stops
    /// once the equation balances to `SETTLED_NORM`, 1e-13, which a column
    /// entry of 0.6 turns into at most 1.7e-13 of an activity), and a bound
    /// that forces saturation is handled by the active-set correction.
    #[test]
    fn refinement_reaches_the_closed_form_and_handles_saturation() {
        let matrix = [0.6, 0.8];
        let load = [1.0];
        // Closed form: u_k = sqrt(m_k y / 3) with 0.6 sqrt(0.6 c) + 0.8 sqrt(0.8 c) = 1.
        let root = 0.6 * 0.6f64.sqrt() + 0.8 * 0.8f64.sqrt();
        let c = 1.0 / (root * root);
        let want = [(0.6 * c).sqrt(), (0.8 * c).sqrt()];
        let mut u = vec![want[0] * 1.01, want[1] * 0.98];
        let matrix = Columns::from_dense(&matrix, 1, 2);
        let mut refiner = Refiner::default();
        assert!(refiner.refine(&matrix, &load, &mut u, &[0.0, 0.0], &[], None, &[], 3.0));
        for k in 0..2 {
            assert!((u[k] - want[k]).abs() < 2e-13, "{} vs {}", u[k], want[k]);
        }
        // With u <= 0.74 muscle 1 (unbounded optimum 0.758) saturates and
        // muscle 0 takes the rest: (1 - 0.8 * 0.74) / 0.6 = 0.68.
        let mut u = vec![0.7, 0.73];
        assert!(refiner.refine(
            &matrix,
            &load,
            &mut u,
            &[0.0, 0.0],
            &[0.0, 0.0],
            Some(0.74),
            &[],
            3.0
        ));
        assert!((u[1] - 0.74).abs() < 1e-15);
        assert!((u[0] - (1.0 - 0.8 * 0.74) / 0.6).abs() < 2e-13, "{}", u[0]);
    }

    /// The dual ascent finds the closed-form p = 3 optimum from no guess at
    /// all (every activity 0), to 1e-12; with one column 1e-5 times the
    /// other (an exhausted muscle beside a fresh one) and an antagonist it
    /// still reaches the optimum, the antagonist exactly slack.
    #[test]
    fn dual_ascent_converges_from_nothing_and_across_scales() {
        let matrix = Columns::from_dense(&[0.6, 0.8], 1, 2);
        let root = 0.6 * 0.6f64.sqrt() + 0.8 * 0.8f64.sqrt();
        let c = 1.0 / (root * root);
        let mut u = vec![0.0, 0.0];
        let mut refiner = Refiner::default();
        assert!(refiner.dual_ascent(&matrix, &[1.0], &mut u, None, &[], 3.0));
        assert!((u[0] - (0.6 * c).sqrt()).abs() < 1e-12, "{}", u[0]);
        assert!((u[1] - (0.8 * c).sqrt()).abs() < 1e-12, "{}", u[1]);
        // Columns 1e-5, 1 and -0.5 (the antagonist): u_k = sqrt(m_k y / 3)
        // for the two agonists, sum m_k u_k = 1 gives sqrt(y / 3) = 1 /
        // (1e-5^1.5 + 1).
        let matrix = Columns::from_dense(&[1e-5, 1.0, -0.5], 1, 3);
        let mut u = vec![0.0; 3];
        assert!(refiner.dual_ascent(&matrix, &[1.0], &mut u, None, &[], 3.0));
        let s = 1.0 / (1e-5f64.powf(1.5) + 1.0);
        assert!((u[0] - 1e-5f64.sqrt() * s).abs() < 1e-12, "{u:?}");
        assert!((u[1] - s).abs() < 1e-12, "{u:?}");
        assert_eq!(u[2], 0.0);
    }
}
