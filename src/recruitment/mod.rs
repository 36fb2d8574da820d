//! Layer `recruitment`: muscle recruitment by optimisation (SCIENCE.md E5-E8).
//!
//! Given the moment-arm matrix `C` (coordinates x muscles), the generalized
//! forces `r` the muscles must supply and the muscles' current strengths `N`,
//! find forces `f` that
//!
//! ```text
//! minimise G(f)  subject to  C f = r,  f >= 0  (and optionally f <= N)
//! ```
//!
//! with `G = sum (f_i / N_i)^p` (any `p > 1`) or `G = max f_i / N_i`, and
//! report activities `a_i = f_i / N_i`. Minimum activations `a_min`
//! (`RecruitmentProblem::min_activities`, switched by
//! `RecruitmentOptions::min_activation`) replace `f >= 0` by `f >= a_min N`:
//! the reduction shifts the variables by these floors and the criterion is
//! evaluated at the shifted activities (`reduce.rs`). The layer is pure
//! linear algebra: it knows nothing of the model, fatigue or the simulation.
//!
//! Pipeline of one solve ([`Recruiter::solve`]):
//! 1. validate the input (typed errors naming the muscle or coordinate);
//! 2. reduce and scale (`reduce.rs`): drop muscles without moment arms and
//!    muscles forced slack by unloaded coordinates, report coordinates no
//!    muscle can balance; pose the problem in activities with unit-norm rows
//!    and load;
//! 3. polynomial criterion with a reused `Recruiter`: try the warm start, i.e.
//!    Newton's method on the dual from the previous step's active set,
//!    accepted only if it passes the KKT conditions (`refine.rs`);
//! 4. otherwise solve the conic programme with clarabel (`formulation.rs`):
//!    QP for `p = 2`, power cones for other `p`, LP for min/max (plus a QP
//!    tie-break stage, which a reused `Recruiter` first tries by Newton's
//!    method from the previous step's tie-break active set), reusing the
//!    solver between calls of the same shape;
//! 5. if the solver stops without a solution, recover in turn from its last
//!    iterate (refined and KKT-checked), from the quadratic criterion's
//!    solution, with other solver settings, or with the least-squares balance
//!    (feasible, not optimal); the path taken is `RecruitmentSolution::fallback`.
//!    Only when none balances the load, diagnose the coordinates that cannot
//!    be balanced with the least-squares phase-1 problem (`phase1.rs`);
//! 6. for the polynomial criterion, refine the interior-point optimum by
//!    Newton's method on its active set, checked by the KKT conditions
//!    (`refine.rs`): an interior-point solution is accurate only to ~1e-5 in
//!    the criterion's flat directions, the refined one to rounding;
//! 7. polish onto `C f = r` (`polish.rs`) and report the residual,
//!    iterations and timings.
//!
//! Where the time goes (2-coordinate 6-muscle arm, `benches/recruitment_core.rs`):
//! checking, reducing and updating the solver's numbers take well under a
//! microsecond; a clarabel interior-point solve takes 5-7 iterations of about
//! 5 us for the QP (p = 2) and about 11 iterations of 10-20 us with power
//! cones (p = 3), dominated by the KKT factorisation and, for power cones,
//! the non-symmetric cone line search; the warm-started Newton solve of a
//! simulation step takes about 1 us. Setting up a fresh clarabel solver adds
//! some 10-50 us, which reusing a `Recruiter` avoids.

mod columns;
mod error;
mod formulation;
mod options;
mod phase1;
mod polish;
mod problem;
mod recruiter;
mod reduce;
mod refine;

pub use error::RecruitmentError;
pub use options::{Criterion, RecruitmentOptions};
pub use problem::{Fallback, RecruitmentProblem, RecruitmentSolution, SolveStatus};
pub use recruiter::{solve, Recruiter};
