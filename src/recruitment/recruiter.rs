//! The reusable recruitment solver.

use std::time::Instant;

use clarabel::solver::SolverStatus;

use super::error::RecruitmentError;
use super::formulation::{fallback_settings, Formulation, Kind};
use super::options::{Criterion, RecruitmentOptions};
use super::phase1;
use super::polish::{residual_norm, Polisher, SlackMuscles};
use super::problem::{Fallback, RecruitmentProblem, RecruitmentSolution, SolveStatus};
use super::reduce::{Arms, Outcome, Reduction};
use super::refine::Refiner;

/// Scaled residual above which the polish is retried without zeroing the
/// muscles judged slack (their removal left the rows unspannable).
const POLISH_RETRY_RESIDUAL: f64 = 1e-13;

/// Relative margins above the min/max value given to the tie-break stage,
/// tried in turn: the thinner the band, the closer the result's maximum
/// activity to the min/max optimum, but the harder for the refinement to read
/// the active set from the interior-point solution (on random test problems
/// about 7 % fail at 1e-7 and well under 1 % at 1e-5).
const TIE_BREAK_MARGINS: [f64; 3] = [1e-7, 1e-5, 1e-3];

/// Interior-point tolerance of the retry when the polynomial refinement
/// could not read the active set from the first solve.
const RETRY_TOLERANCE: f64 = 1e-11;

/// What a point handed to `polish_and_accept` is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Optimality {
    /// A KKT-checked optimum of the criterion (the dual ascent).
    Refined,
    /// Only a feasible point (the least-squares balance).
    FeasibleOnly,
}

/// A recruitment solver that keeps its set-up between calls.
///
/// The simulation calls it every step with new loads `r` and strengths `N`
/// (and usually new moment arms). While the shape (which muscles are free,
/// which coordinates are equilibrium rows, the sparsity of `C`) and the
/// options stay the same, the clarabel solver, its sparse matrices and the
/// work buffers are reused and only the numbers are overwritten; a change of
/// shape rebuilds them (see `builds`). The result does not depend on the
/// history of the object: a reused and a fresh solver give the same forces
/// (clarabel's own equilibration is off, see `formulation.rs`).
pub struct Recruiter {
    options: RecruitmentOptions,
    kind: Kind,
    reduction: Reduction,
    /// The solver of the criterion.
    primary: Option<Formulation>,
    /// The min/max tie-break QP.
    tie_break: Option<Formulation>,
    /// The quadratic programme of the fallback chain (polynomial p != 2).
    fallback_qp: Option<Formulation>,
    polisher: Polisher,
    refiner: Refiner,
    u: Vec<f64>,
    u_interior: Vec<f64>,
    /// Min/max: the first stage's activities, kept while the tie-break runs.
    u_first_stage: Vec<f64>,
    duals: Vec<f64>,
    upper_duals: Vec<f64>,
    /// `write_solution`'s per-row sums (the moment and its terms'
    /// magnitudes).
    row_sums: Vec<[f64; 2]>,
    builds: u64,
}

/// Which of the recruiter's solvers a stage uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Slot {
    /// The criterion's own programme.
    Primary,
    /// The min/max tie-break QP.
    TieBreak,
    /// The fallback chain's QP.
    FallbackQuadratic,
}

/// What one interior-point stage returned.
struct Stage {
    status: SolverStatus,
    iterations: u32,
    reused: bool,
}

impl Recruiter {
    /// A solver for `options` (validated here).
    pub fn new(options: RecruitmentOptions) -> Result<Self, RecruitmentError> {
        options.validate()?;
        Ok(Self {
            kind: Kind::of(options.criterion),
            options,
            reduction: Reduction::default(),
            primary: None,
            tie_break: None,
            fallback_qp: None,
            polisher: Polisher::default(),
            refiner: Refiner::default(),
            u: Vec::new(),
            u_interior: Vec::new(),
            u_first_stage: Vec::new(),
            duals: Vec::new(),
            upper_duals: Vec::new(),
            row_sums: Vec::new(),
            builds: 0,
        })
    }

    /// Forgets what the last solves leave for the next (the warm start's
    /// multipliers and their extrapolation, the last Jacobian, the rounding
    /// tolerance's hint): the next solve starts as a new recruiter's does,
    /// so a simulation started over repeats its numbers exactly (a warm
    /// start converges only to the rounding tolerance, so its result
    /// depends, in the last digits, on where it starts). The
    /// interior-point solvers' set-ups are kept: they carry no results.
    pub fn forget_previous_solves(&mut self) {
        self.refiner = Refiner::default();
        self.polisher = Polisher::default();
    }

    /// The options this solver was made with.
    pub fn options(&self) -> &RecruitmentOptions {
        &self.options
    }

    /// How many times an interior-point solver has been set up from scratch
    /// (the min/max tie-break stage counts separately).
    pub fn builds(&self) -> u64 {
        self.builds
    }

    /// Solves `problem`, returning a new solution.
    pub fn solve(
        &mut self,
        problem: &RecruitmentProblem,
    ) -> Result<RecruitmentSolution, RecruitmentError> {
        let mut solution = RecruitmentSolution::default();
        self.solve_into(problem, &mut solution)?;
        Ok(solution)
    }

    /// Solves `problem` into `solution`, reusing its vectors (no allocation
    /// on this side once the shapes are known).
    pub fn solve_into(
        &mut self,
        problem: &RecruitmentProblem,
        solution: &mut RecruitmentSolution,
    ) -> Result<(), RecruitmentError> {
        self.solve_posed(problem, solution, Arms::Unknown)
    }

    /// `solve_into` for a problem whose moment arms are, value for value,
    /// those of the last problem this recruiter solved without an error
    /// (the caller holds them unchanged between the calls: a simulation
    /// holding its pose), which are then not compared again. Moment arms
    /// that did change give a wrong solution: where that is not known, use
    /// `solve_into`.
    pub(crate) fn solve_into_same_moment_arms(
        &mut self,
        problem: &RecruitmentProblem,
        solution: &mut RecruitmentSolution,
    ) -> Result<(), RecruitmentError> {
        self.solve_posed(problem, solution, Arms::Unchanged)
    }

    fn solve_posed(
        &mut self,
        problem: &RecruitmentProblem,
        solution: &mut RecruitmentSolution,
        arms: Arms,
    ) -> Result<(), RecruitmentError> {
        let start = Instant::now();
        // The moment arms are checked by the reduction, and only when they
        // differ from the last problem's (a held pose poses the same `C`).
        problem.validate_except_moment_arms()?;
        let n_m = problem.n_muscles();
        solution.forces_n.clear();
        solution.forces_n.resize(n_m, 0.0);
        solution.activities.clear();
        solution.activities.resize(n_m, 0.0);
        solution.iterations = 0;
        solution.reused_structure = false;
        solution.refined = false;
        solution.warm_started = false;
        solution.tie_break_warm_started = false;
        solution.fallback = Fallback::None;
        solution.setup_time_s = 0.0;
        solution.solve_time_s = 0.0;
        solution.polish_time_s = 0.0;

        if self.reduction.reduce(problem, &self.options, arms)? == Outcome::NoLoad {
            // Nothing is left once every muscle pulls with its floor force
            // (zero without minimum activations): the floors are optimal,
            // the criterion growing with every activity.
            solution.status = SolveStatus::NoLoad;
            self.u.clear();
            self.write_solution(problem, solution);
            solution.setup_time_s = start.elapsed().as_secs_f64();
            return Ok(());
        }
        let bound = self
            .options
            .upper_bound
            .then(|| 1.0 / self.reduction.load_scale);
        let same_shape = self
            .primary
            .as_ref()
            .is_some_and(|f| f.matches(&self.reduction, self.kind, bound.is_some()));
        if !same_shape {
            self.refiner.invalidate();
        }
        solution.setup_time_s = start.elapsed().as_secs_f64();

        let warm_start = Instant::now();
        let warm = same_shape && self.try_warm_start(bound);
        solution.solve_time_s = warm_start.elapsed().as_secs_f64();
        if warm {
            solution.status = SolveStatus::Solved;
            solution.warm_started = true;
            solution.refined = true;
            solution.reused_structure = true;
            let finish = Instant::now();
            self.write_solution(problem, solution);
            solution.polish_time_s = finish.elapsed().as_secs_f64();
            if solution.residual_rel <= self.options.max_residual_rel
                && solution.forces_n.iter().all(|f| f.is_finite())
            {
                return Ok(());
            }
            solution.warm_started = false;
            solution.refined = false;
            self.refiner.invalidate();
        }

        let stage = self.run_stage(Slot::Primary, self.kind, bound, solution)?;
        solution.reused_structure = stage.reused;
        solution.status = match stage.status {
            SolverStatus::Solved => SolveStatus::Solved,
            SolverStatus::AlmostSolved => SolveStatus::AlmostSolved,
            other => {
                let stopped = format!(
                    "interior-point status {other:?} after {} iterations",
                    stage.iterations
                );
                let recovery = Instant::now();
                let recovered = self.recover(problem, bound, solution)?;
                solution.polish_time_s += recovery.elapsed().as_secs_f64();
                if recovered {
                    return Ok(());
                }
                self.refiner.invalidate();
                self.reduction.fill_dense();
                return Err(phase1::diagnose(
                    problem,
                    &self.reduction,
                    &self.options,
                    &format!("{stopped}; no fallback balanced the load"),
                ));
            }
        };
        let mut polish_start = Instant::now();
        solution.refined = self.polish_activities(self.kind, bound);
        if !solution.refined && self.kind != Kind::MinMax && self.options.polish {
            solution.polish_time_s += polish_start.elapsed().as_secs_f64();
            if self.retry_tightly(bound, solution)? {
                solution.refined = self.polish_activities(self.kind, bound);
            } else {
                // The retry's solution is unusable: go back to the first.
                self.run_stage(Slot::Primary, self.kind, bound, solution)?;
                self.polish_activities(self.kind, bound);
            }
            polish_start = Instant::now();
        }

        if self.kind == Kind::MinMax && self.options.minmax_tie_break && self.options.polish {
            let s_max = self
                .u
                .iter()
                .zip(&self.reduction.lower)
                .map(|(u, l)| u + l)
                .fold(0.0, f64::max);
            self.u_first_stage.clone_from(&self.u);
            solution.refined = false;
            solution.polish_time_s += polish_start.elapsed().as_secs_f64();
            if same_shape && self.try_warm_tie_break(s_max, bound) {
                solution.refined = true;
                solution.tie_break_warm_started = true;
            }
            for margin in TIE_BREAK_MARGINS {
                if solution.tie_break_warm_started {
                    break;
                }
                let mut limit = s_max * (1.0 + margin);
                if let Some(b) = bound {
                    limit = limit.min(b.max(s_max));
                }
                let stage =
                    self.run_stage(Slot::TieBreak, Kind::Quadratic, Some(limit), solution)?;
                let polish_start = Instant::now();
                solution.reused_structure &= stage.reused;
                let accepted = matches!(
                    stage.status,
                    SolverStatus::Solved | SolverStatus::AlmostSolved
                ) && self.polish_activities(Kind::Quadratic, Some(limit));
                solution.polish_time_s += polish_start.elapsed().as_secs_f64();
                if accepted {
                    solution.refined = true;
                    break;
                }
            }
            if !solution.refined {
                self.u.clone_from(&self.u_first_stage);
            }
        } else {
            solution.polish_time_s += polish_start.elapsed().as_secs_f64();
        }
        let finish = Instant::now();
        self.write_solution(problem, solution);
        solution.polish_time_s += finish.elapsed().as_secs_f64();

        // A NaN residual (from overflowing forces) is an error too.
        let accurate = solution.residual_rel <= self.options.max_residual_rel;
        if !accurate || !solution.forces_n.iter().all(|f| f.is_finite()) {
            return Err(RecruitmentError::Inaccurate {
                residual_rel: solution.residual_rel,
                limit: self.options.max_residual_rel,
                status: solution.status.to_string(),
            });
        }
        Ok(())
    }

    /// The warm-start fast path (polynomial criterion only): Newton's method
    /// from the previous step's active set, then the feasibility polish.
    fn try_warm_start(&mut self, bound: Option<f64>) -> bool {
        let p = match self.kind {
            Kind::Quadratic => 2.0,
            Kind::Power { p } => p,
            Kind::MinMax => return false,
        };
        self.warm_solve(bound, p)
    }

    /// The min/max tie-break (least `sum u^2` with every activity at most
    /// the first stage's maximum, plus the first margin) by Newton's method
    /// from the previous step's active set, as `try_warm_start` does for the
    /// polynomial criteria: in a simulation the set of muscles at the
    /// maximum rarely changes between steps. The refiner's state is the
    /// previous tie-break's (the min/max stage does not use the refiner).
    /// Leaves `self.u` for the caller to overwrite when it fails.
    fn try_warm_tie_break(&mut self, s_max: f64, bound: Option<f64>) -> bool {
        let mut limit = s_max * (1.0 + TIE_BREAK_MARGINS[0]);
        if let Some(b) = bound {
            limit = limit.min(b.max(s_max));
        }
        if !self.warm_solve(Some(limit), 2.0) {
            return false;
        }
        // The interior-point tie-break stays the fallback: a warm result
        // must balance the load as well as the polished one would.
        let reduction = &self.reduction;
        let load_norm = reduction.load.iter().map(|b| b * b).sum::<f64>().sqrt();
        let residual = residual_norm(&reduction.columns, &reduction.load, &self.u);
        let balanced = residual <= 1e-10 * load_norm.max(f64::MIN_POSITIVE);
        if !balanced {
            self.refiner.invalidate();
        }
        balanced
    }

    /// Newton's method on the dual of `sum u^p` (bounded by `bound`) from
    /// the refiner's last active set into `self.u` (when the active set
    /// moved too far for it, a short damped ascent from the last
    /// multipliers), then the feasibility polish; false (and `self.u` to be
    /// overwritten) when neither settles or warm starts are off.
    fn warm_solve(&mut self, bound: Option<f64>, p: f64) -> bool {
        if !(self.options.warm_start && self.options.polish) {
            return false;
        }
        let reduction = &self.reduction;
        self.u.clear();
        self.u.resize(reduction.free_cols.len(), 0.0);
        let settled = self.refiner.warm_start(
            &reduction.columns,
            &reduction.load,
            &mut self.u,
            bound,
            &reduction.lower,
            p,
        ) || self.refiner.warm_ascent(
            &reduction.columns,
            &reduction.load,
            &mut self.u,
            bound,
            &reduction.lower,
            p,
        );
        if !settled {
            return false;
        }
        self.polisher.polish_converged(
            &reduction.columns,
            &reduction.load,
            &mut self.u,
            bound,
            &reduction.lower,
        );
        true
    }

    /// Solves the primary stage again with `RETRY_TOLERANCE`, then restores
    /// the configured tolerances; returns whether the retry solved.
    fn retry_tightly(
        &mut self,
        bound: Option<f64>,
        solution: &mut RecruitmentSolution,
    ) -> Result<bool, RecruitmentError> {
        let tight = RETRY_TOLERANCE.min(self.options.tolerance_gap);
        if let Some(f) = self.primary.as_mut() {
            f.set_tolerances(tight, tight.min(self.options.tolerance_feasibility))?;
        }
        let stage = self.run_stage(Slot::Primary, self.kind, bound, solution);
        if let Some(f) = self.primary.as_mut() {
            f.set_tolerances(
                self.options.tolerance_gap,
                self.options.tolerance_feasibility,
            )?;
        }
        Ok(matches!(
            stage?.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        ))
    }

    /// Builds or updates the stage's solver, solves, and copies the scaled
    /// activities and bound duals into the work buffers; adds its set-up and
    /// solve times and iterations to `solution`.
    fn run_stage(
        &mut self,
        slot: Slot,
        kind: Kind,
        upper: Option<f64>,
        solution: &mut RecruitmentSolution,
    ) -> Result<Stage, RecruitmentError> {
        let start = Instant::now();
        self.reduction.fill_dense();
        let slot = match slot {
            Slot::Primary => &mut self.primary,
            Slot::TieBreak => &mut self.tie_break,
            Slot::FallbackQuadratic => &mut self.fallback_qp,
        };
        let reused = slot
            .as_ref()
            .is_some_and(|f| f.matches(&self.reduction, kind, upper.is_some()));
        let formulation = match (slot, reused) {
            (Some(formulation), true) => {
                formulation.update(&self.reduction, upper)?;
                formulation
            }
            (slot, _) => {
                self.builds += 1;
                slot.insert(Formulation::build(
                    &self.reduction,
                    kind,
                    upper,
                    &self.options,
                )?)
            }
        };
        let set_up = Instant::now();
        let status = formulation.solve();
        copy_interior(
            formulation,
            &mut self.u_interior,
            &mut self.duals,
            &mut self.upper_duals,
        );
        let iterations = formulation.iterations();
        let solved = Instant::now();
        solution.setup_time_s += (set_up - start).as_secs_f64();
        solution.solve_time_s += (solved - set_up).as_secs_f64();
        solution.iterations += iterations;
        Ok(Stage {
            status,
            iterations,
            reused,
        })
    }

    /// The fallback chain after the primary stage stopped without a
    /// solution (see [`Fallback`]); on success `solution` holds the forces
    /// (residual checked) and the path taken.
    fn recover(
        &mut self,
        problem: &RecruitmentProblem,
        bound: Option<f64>,
        solution: &mut RecruitmentSolution,
    ) -> Result<bool, RecruitmentError> {
        let p = match self.kind {
            Kind::Quadratic => Some(2.0),
            Kind::Power { p } => Some(p),
            Kind::MinMax => None,
        };
        let refines = self.options.polish && p.is_some();
        // 1. The stalled iterate's active set, refined and KKT-checked.
        if refines && self.polish_activities(self.kind, bound) {
            solution.refined = true;
            if self.accept(problem, solution, Fallback::StalledIterate) {
                return Ok(true);
            }
        }
        // 2. Newton ascent on the dual from the stalled iterate: global, so
        //    it does not need the active set the iterate failed to give.
        if let (true, Some(p)) = (refines, p) {
            let reduction = &self.reduction;
            self.u.clear();
            self.u.extend(self.u_interior.iter().map(|v| v.max(0.0)));
            if self.refiner.dual_ascent(
                &reduction.columns,
                &reduction.load,
                &mut self.u,
                bound,
                &reduction.lower,
                p,
            ) && self.polish_and_accept(
                problem,
                solution,
                bound,
                Optimality::Refined,
                Fallback::DualAscent,
            ) {
                return Ok(true);
            }
        }
        // 3. The quadratic programme's active set, refined for p.
        if refines && self.kind != Kind::Quadratic {
            let stage =
                self.run_stage(Slot::FallbackQuadratic, Kind::Quadratic, bound, solution)?;
            if matches!(
                stage.status,
                SolverStatus::Solved | SolverStatus::AlmostSolved
            ) && self.polish_activities(self.kind, bound)
            {
                solution.refined = true;
                if self.accept(problem, solution, Fallback::FromQuadratic) {
                    return Ok(true);
                }
            }
        }
        // 4. A fresh solver with other settings.
        let mut formulation = Formulation::build_with(
            &self.reduction,
            self.kind,
            bound,
            fallback_settings(&self.options),
        )?;
        let status = formulation.solve();
        solution.iterations += formulation.iterations();
        if matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
            copy_interior(
                &formulation,
                &mut self.u_interior,
                &mut self.duals,
                &mut self.upper_duals,
            );
            solution.refined = self.polish_activities(self.kind, bound);
            if self.accept(problem, solution, Fallback::OtherSettings) {
                return Ok(true);
            }
        }
        // 5. The least-squares balance: feasible, not optimal.
        if let Ok((u, slack)) = phase1::least_squares_balance(&self.reduction, &self.options) {
            if slack
                .iter()
                .all(|s| s.abs() <= self.options.unbalanced_tolerance_rel)
            {
                self.u.clear();
                self.u.extend(u.iter().map(|v| v.max(0.0)));
                if self.polish_and_accept(
                    problem,
                    solution,
                    bound,
                    Optimality::FeasibleOnly,
                    Fallback::LeastSquares,
                ) {
                    return Ok(true);
                }
            }
        }
        Ok(false)
    }

    /// Projects `self.u` onto the equilibrium (the feasibility polish, no
    /// muscle zeroed), then `accept`s it as `path`; `optimality` says
    /// whether `self.u` is a KKT-checked optimum.
    fn polish_and_accept(
        &mut self,
        problem: &RecruitmentProblem,
        solution: &mut RecruitmentSolution,
        bound: Option<f64>,
        optimality: Optimality,
        path: Fallback,
    ) -> bool {
        self.polisher.polish(
            &self.reduction.columns,
            &self.reduction.load,
            &mut self.u,
            &[],
            bound,
            &self.reduction.lower,
            SlackMuscles::Keep,
        );
        solution.refined = optimality == Optimality::Refined;
        self.accept(problem, solution, path)
    }

    /// Writes `self.u` into `solution` and keeps it if it balances the load
    /// to `max_residual_rel` with finite forces.
    fn accept(
        &mut self,
        problem: &RecruitmentProblem,
        solution: &mut RecruitmentSolution,
        path: Fallback,
    ) -> bool {
        self.write_solution(problem, solution);
        let ok = solution.residual_rel <= self.options.max_residual_rel
            && solution.forces_n.iter().all(|f| f.is_finite());
        if ok {
            solution.fallback = path;
            solution.status = SolveStatus::AlmostSolved;
            if !solution.refined {
                self.refiner.invalidate();
            }
        }
        ok
    }

    /// Fills `self.u` (scaled activities) from the interior-point solution
    /// of a stage of `kind` with activity bound `upper`; returns whether the
    /// polynomial refinement succeeded.
    fn polish_activities(&mut self, kind: Kind, upper: Option<f64>) -> bool {
        let reduction = &self.reduction;
        self.u.clear();
        self.u.extend(self.u_interior.iter().map(|v| v.max(0.0)));
        if !self.options.polish {
            return false;
        }
        let p = match kind {
            Kind::Quadratic => Some(2.0),
            Kind::Power { p } => Some(p),
            Kind::MinMax => None,
        };
        let refined = p.is_some_and(|p| {
            self.refiner.refine(
                &reduction.columns,
                &reduction.load,
                &mut self.u,
                &self.duals,
                &self.upper_duals,
                upper,
                &reduction.lower,
                p,
            ) || {
                // The duals did not give the active set (muscles within the
                // solver's precision of a bound; which ones depends on the
                // last digits of the interior-point solution): the dual
                // ascent from the interior point needs no active set, and
                // leaves the state the next step's warm start starts from.
                let ascended = self.refiner.dual_ascent(
                    &reduction.columns,
                    &reduction.load,
                    &mut self.u,
                    upper,
                    &reduction.lower,
                    p,
                );
                if !ascended {
                    self.u.clear();
                    self.u.extend(self.u_interior.iter().map(|v| v.max(0.0)));
                }
                ascended
            }
        });
        // After a successful refinement the slack muscles are already exactly
        // zero and the free ones must not be re-classified from the duals.
        // For min/max the bound is on the auxiliary variable, so only the
        // zero bound is enforced here.
        let activity_bound = if kind == Kind::MinMax { None } else { upper };
        self.polisher.polish(
            &reduction.columns,
            &reduction.load,
            &mut self.u,
            &self.duals,
            activity_bound,
            &reduction.lower,
            if refined {
                SlackMuscles::Keep
            } else {
                SlackMuscles::Zero
            },
        );
        let first_residual = residual_norm(&reduction.columns, &reduction.load, &self.u);
        if !refined && first_residual > POLISH_RETRY_RESIDUAL {
            let zeroed = self.u.clone();
            self.u.clear();
            self.u.extend(self.u_interior.iter().map(|v| v.max(0.0)));
            self.polisher.polish(
                &reduction.columns,
                &reduction.load,
                &mut self.u,
                &self.duals,
                activity_bound,
                &reduction.lower,
                SlackMuscles::Keep,
            );
            if residual_norm(&reduction.columns, &reduction.load, &self.u) > first_residual {
                self.u = zeroed;
            }
        }
        refined
    }

    /// Unscales `self.u` into forces and activities and computes the
    /// residual and criterion value in the problem's own units.
    fn write_solution(&mut self, problem: &RecruitmentProblem, solution: &mut RecruitmentSolution) {
        let reduction = &self.reduction;
        // Muscles the reduction dropped stay at their floor (0 without
        // minimum activations); the free ones add their part above it.
        for (i, (a, f)) in solution
            .activities
            .iter_mut()
            .zip(solution.forces_n.iter_mut())
            .enumerate()
        {
            let floor = reduction.min_activity.get(i).copied().unwrap_or(0.0);
            *a = floor;
            *f = floor * problem.strengths_n.get(i).copied().unwrap_or(0.0);
        }
        for (&i, &u) in reduction.free_cols.iter().zip(&self.u) {
            let floor = reduction.min_activity.get(i).copied().unwrap_or(0.0);
            let activity = u * reduction.load_scale + floor;
            if let (Some(a), Some(f), Some(&strength)) = (
                solution.activities.get_mut(i),
                solution.forces_n.get_mut(i),
                problem.strengths_n.get(i),
            ) {
                *a = activity;
                *f = activity * strength;
            }
        }
        let n_m = problem.n_muscles();
        let mut residual_sq = 0.0;
        let mut load_sq = 0.0;
        let mut terms_sq = 0.0;
        let c = problem.moment_arms_m;
        let forces = &solution.forces_n;
        // Each row's moment and the sum of its terms' magnitudes, over its
        // moment arms other than exactly zero in increasing muscle order:
        // the dense row's sums term for term while the forces are finite (a
        // zero arm or force adds a zero, so the muscles without force, a
        // third of the trunk's, are skipped), and a non-finite force is an
        // error whatever the residual. A muscle spans few coordinates.
        self.row_sums.clear();
        self.row_sums.resize(problem.required_n_m.len(), [0.0; 2]);
        let sums = &mut self.row_sums[..];
        if c.len() == problem.required_n_m.len() * n_m {
            for (i, &f) in forces.iter().enumerate() {
                if f == 0.0 {
                    continue;
                }
                for &(j, arm) in reduction.muscle_entries(i) {
                    let term = c[arm] * f;
                    let [supplied, magnitude] = &mut sums[j];
                    *supplied += term;
                    *magnitude += term.abs();
                }
            }
        }
        for (&required, &[supplied, magnitude]) in problem.required_n_m.iter().zip(&self.row_sums) {
            residual_sq += (supplied - required).powi(2);
            load_sq += required * required;
            terms_sq += magnitude * magnitude;
        }
        solution.residual_abs_n_m = residual_sq.sqrt();
        // Relative to the larger of the load and the muscle moments summed:
        // where minimum activations make antagonists pull against each
        // other under a load near zero (an arm hanging straight), the
        // moments cancel to round-off, which is no error.
        let scale = load_sq.max(terms_sq).sqrt();
        solution.residual_rel = solution.residual_abs_n_m / scale.max(f64::MIN_POSITIVE);
        solution.objective = match self.options.criterion {
            Criterion::Polynomial { p } => solution
                .activities
                .iter()
                .map(|&a| {
                    if p == 2.0 {
                        a * a
                    } else if p == 3.0 {
                        a * a * a
                    } else {
                        a.powf(p)
                    }
                })
                .sum(),
            Criterion::MinMax => solution.activities.iter().copied().fold(0.0, f64::max),
        };
    }
}

/// Copies a solved formulation's activities and bound duals into the
/// recruiter's work buffers.
fn copy_interior(
    formulation: &Formulation,
    u_interior: &mut Vec<f64>,
    duals: &mut Vec<f64>,
    upper_duals: &mut Vec<f64>,
) {
    u_interior.clear();
    u_interior.extend_from_slice(formulation.activities());
    duals.clear();
    duals.extend_from_slice(formulation.lower_bound_duals());
    upper_duals.clear();
    upper_duals.extend_from_slice(formulation.upper_bound_duals());
}

/// Solves one recruitment problem (a fresh `Recruiter`; use a `Recruiter`
/// directly to reuse the set-up across simulation steps).
pub fn solve(
    problem: &RecruitmentProblem,
    options: &RecruitmentOptions,
) -> Result<RecruitmentSolution, RecruitmentError> {
    Recruiter::new(options.clone())?.solve(problem)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three coordinates, six muscles: an agonist pair and an antagonist
    /// on each row, one muscle spanning two rows, an arm below the zero
    /// threshold (no entry of the reduced problem, but a term of the
    /// residual) and an exact zero.
    const ARMS: [f64; 18] = [
        0.04, 0.03, -0.02, 0.0, 1e-13, 0.01, //
        0.0, 0.02, 0.0, 0.05, -0.03, 0.0, //
        0.01, 1e-13, 0.03, -0.02, 0.0, 0.04,
    ];
    const LOADS: [f64; 3] = [12.0, 6.0, -3.0];

    fn names(prefix: &str, n: usize) -> Vec<String> {
        (0..n).map(|i| format!("{prefix}{i}")).collect()
    }

    fn problem<'a>(
        coordinates: &'a [String],
        muscles: &'a [String],
        strengths: &'a [f64],
    ) -> RecruitmentProblem<'a> {
        RecruitmentProblem {
            coordinate_names: coordinates,
            muscle_names: muscles,
            moment_arms_m: &ARMS,
            required_n_m: &LOADS,
            strengths_n: strengths,
            min_activities: &[],
        }
    }

    /// A held pose solved as a simulation does, the moment arms passed as
    /// known unchanged after the first solve, gives the same numbers to the
    /// bit as solves that compare them, step after step while the
    /// strengths fall; and the residual is the dense rows' sums term for
    /// term (muscles without force skipped, the arm below the threshold
    /// counted).
    #[test]
    fn unchanged_moment_arms_solve_as_compared_ones() {
        let (coordinates, muscles) = (names("q", 3), names("m", 6));
        let options = RecruitmentOptions::default();
        let mut compared = Recruiter::new(options.clone()).expect("options");
        let mut known = Recruiter::new(options).expect("options");
        let mut strengths = [900.0, 700.0, 500.0, 800.0, 600.0, 400.0];
        let (mut a, mut b) = (
            RecruitmentSolution::default(),
            RecruitmentSolution::default(),
        );
        for step in 0..30 {
            let p = problem(&coordinates, &muscles, &strengths);
            compared.solve_into(&p, &mut a).expect("solves");
            if step == 0 {
                known.solve_into(&p, &mut b).expect("solves");
            } else {
                known
                    .solve_into_same_moment_arms(&p, &mut b)
                    .expect("solves");
            }
            let bits = |s: &RecruitmentSolution| {
                let mut v: Vec<u64> = s.forces_n.iter().map(|f| f.to_bits()).collect();
                v.extend(s.activities.iter().map(|x| x.to_bits()));
                v.extend([s.residual_rel.to_bits(), s.objective.to_bits()]);
                v
            };
            assert_eq!(bits(&a), bits(&b), "step {step}");
            assert!(a.warm_started || step == 0, "step {step}: the warm path");
            // The residual by dense rows, every term in muscle order.
            let mut residual_sq = 0.0;
            for (j, &required) in LOADS.iter().enumerate() {
                let supplied: f64 = (0..6)
                    .filter(|&i| ARMS[j * 6 + i] != 0.0)
                    .map(|i| ARMS[j * 6 + i] * a.forces_n[i])
                    .fold(0.0, |sum, term| sum + term);
                residual_sq += (supplied - required).powi(2);
            }
            assert_eq!(a.residual_abs_n_m, residual_sq.sqrt(), "step {step}");
            for s in &mut strengths {
                *s *= 0.99;
            }
        }
        assert!(
            a.forces_n.contains(&0.0) && a.forces_n[1] > 0.0,
            "an antagonist without force, the muscle with the tiny arm pulling: {:?}",
            a.forces_n
        );
    }
}
