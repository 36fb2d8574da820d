//! Diagnosis of an infeasible step: which coordinates cannot be balanced.
//!
//! When the row-wise checks of `reduce.rs` pass but the solver finds no
//! solution, the conflict involves several coordinates at once. The phase-1
//! problem `min ||s||^2  s.t.  M u + s = b_hat,  u >= 0 (, u <= u_max)`
//! projects the (scaled) load onto the set of loads the muscles can supply.
//! The projection is unique, so its residual `s` is a well-defined
//! "unbalanced load" per coordinate (in the row-normalised metric); the
//! coordinates where it exceeds the tolerance are reported, the largest first.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSolver, IPSolver, NonnegativeConeT, SupportedConeT, ZeroConeT};

use super::error::RecruitmentError;
use super::formulation::{assemble, equilibrium_entries, settings};
use super::options::RecruitmentOptions;
use super::problem::RecruitmentProblem;
use super::reduce::Reduction;

/// Returns `Unbalanceable` for the coordinates the phase-1 problem cannot
/// balance, or `SolverFailed` (with `solver_status`) if it balances all.
pub(super) fn diagnose(
    problem: &RecruitmentProblem,
    reduction: &Reduction,
    options: &RecruitmentOptions,
    solver_status: &str,
) -> RecruitmentError {
    match unbalanced_loads(reduction, options) {
        Err(e) => RecruitmentError::SolverFailed {
            status: format!("{solver_status}; the infeasibility diagnosis failed too: {e}"),
        },
        Ok(slack) => {
            let mut offending: Vec<(usize, f64)> = slack
                .iter()
                .enumerate()
                .filter(|(_, s)| s.abs() > options.unbalanced_tolerance_rel)
                .map(|(row, &s)| (row, s))
                .collect();
            offending.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
            let to_original = |row: usize, s: f64| {
                let scale = reduction.row_scale.get(row).copied().unwrap_or(1.0);
                s * reduction.load_scale / scale
            };
            let name = |row: usize| {
                reduction
                    .active_rows
                    .get(row)
                    .and_then(|&j| problem.coordinate_names.get(j))
                    .cloned()
                    .unwrap_or_default()
            };
            let Some(&(worst, worst_slack)) = offending.first() else {
                return RecruitmentError::SolverFailed {
                    status: format!(
                        "{solver_status}, although a least-squares check finds every coordinate balanceable"
                    ),
                };
            };
            let required = reduction
                .active_rows
                .get(worst)
                .and_then(|&j| problem.required_n_m.get(j))
                .copied()
                .unwrap_or(f64::NAN);
            let others: Vec<String> = offending
                .iter()
                .skip(1)
                .map(|&(row, s)| format!("{} ({:.6} N m)", name(row), to_original(row, s)))
                .collect();
            let mut detail = format!(
                "the muscles cannot supply it together with the loads at the other coordinates: \
                 the nearest balanceable load (least squares) leaves {:.6} N m unbalanced here",
                to_original(worst, worst_slack)
            );
            if !others.is_empty() {
                detail.push_str(&format!("; also unbalanced: {}", others.join(", ")));
            }
            if let Some(&j) = reduction.active_rows.get(worst) {
                detail.push_str(&reduction.floor_note(j));
            }
            RecruitmentError::Unbalanceable {
                coordinate: name(worst),
                required_n_m: required,
                detail,
            }
        }
    }
}

/// Solves the phase-1 least-squares problem; returns `s` per active row
/// (scaled units, the load has unit norm).
fn unbalanced_loads(
    reduction: &Reduction,
    options: &RecruitmentOptions,
) -> Result<Vec<f64>, String> {
    least_squares_balance(reduction, options).map(|(_, slack)| slack)
}

/// The phase-1 problem's activities `u` (scaled, one per free muscle) and
/// unbalanced loads `s` (per active row).
pub(super) fn least_squares_balance(
    reduction: &Reduction,
    options: &RecruitmentOptions,
) -> Result<(Vec<f64>, Vec<f64>), String> {
    let n_u = reduction.free_cols.len();
    let m_e = reduction.active_rows.len();
    let n_x = n_u + m_e;
    let mut columns: Vec<Vec<(usize, f64, Option<usize>)>> = (0..n_u)
        .map(|k| equilibrium_entries(reduction, k))
        .collect();
    for row in 0..m_e {
        columns.push(vec![(row, 1.0, None)]);
    }
    let mut b = reduction.load.clone();
    for (k, column) in columns.iter_mut().enumerate().take(n_u) {
        column.push((m_e + k, -1.0, None));
    }
    b.resize(m_e + n_u, 0.0);
    let mut n_rows = m_e + n_u;
    if options.upper_bound {
        for (k, column) in columns.iter_mut().enumerate().take(n_u) {
            column.push((n_rows + k, 1.0, None));
        }
        n_rows += n_u;
        // The activity bound less each muscle's floor (u is the activity
        // above the minimum, see `reduce.rs`).
        let bound = 1.0 / reduction.load_scale;
        b.extend(
            (0..n_u).map(|k| (bound - reduction.lower.get(k).copied().unwrap_or(0.0)).max(0.0)),
        );
    }
    let a = assemble(n_rows, &columns).matrix;
    let p = CscMatrix::new(
        n_x,
        n_x,
        (0..=n_x).map(|c| c.saturating_sub(n_u)).collect(),
        (n_u..n_x).collect(),
        vec![2.0; m_e],
    );
    let q = vec![0.0; n_x];
    let cones: [SupportedConeT<f64>; 2] = [ZeroConeT(m_e), NonnegativeConeT(n_rows - m_e)];
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings(options))
        .map_err(|e| format!("could not set up: {e}"))?;
    solver.solve();
    let status = solver.solution.status;
    use clarabel::solver::SolverStatus;
    if !matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
        return Err(format!("status {status:?}"));
    }
    let x = &solver.solution.x;
    let u = x.get(..n_u).map(<[f64]>::to_vec).unwrap_or_default();
    let slack = x.get(n_u..n_x).map(<[f64]>::to_vec).unwrap_or_default();
    Ok((u, slack))
}
