//! Conic formulations of the scaled recruitment problem for clarabel.
//!
//! Clarabel solves `min 1/2 x'Px + q'x  s.t.  Ax + s = b,  s in K`. With the
//! reduced problem `M u = b_hat` (activities `u`, see `reduce.rs`):
//!
//! - polynomial, p = 2 (QP): `x = u`, `P = 2 I`; rows: `M u = b_hat` (zero
//!   cone), `-u <= 0`, optionally `u <= u_max` (non-negative cone).
//! - polynomial, general p: `x = (u, t)`, minimise `sum t`; per muscle the
//!   slack `(t_k, 1, u_k)` lies in clarabel's power cone
//!   `{(x, y, z): x^a y^(1-a) >= |z|}` with `a = 1/p`, i.e. `t_k >= |u_k|^p`
//!   (the cone's first two entries carry the exponents, the third is the
//!   bounded one: `powcone.rs::is_primal_feasible`). `u >= 0` is a separate
//!   non-negative row because the cone bounds `|u_k|`.
//! - min/max (LP): `x = (u, s)`, minimise `s`; rows `-u <= 0`, `u - s <= 0`,
//!   optionally `s <= u_max` (which bounds every `u`).
//!
//! With minimum activations the variables are the activities above the
//! floor, `u = a - l` (`Reduction::lower`, see `reduce.rs`), and the
//! criterion is evaluated at `l + u`: the QP's linear term is `q = 2 l`
//! (`(l + u)^2 = u^2 + 2 l u + const`), the power cone's third entry is
//! `l_k + u_k`, min/max's rows are `l_k + u_k - s <= 0`, and an upper bound
//! on the activity is `u_k <= u_max - l_k`. With `l = 0` these are the rows
//! above.
//!
//! Only `M` and `b_hat` (and `u_max`) change between simulation steps of one
//! model: `P`, `q`, the cones and every other entry of `A` are constants of
//! the shape, which is why the problem is posed in activities. A `Formulation`
//! keeps its solver and overwrites those numbers in place (`update`), which
//! clarabel allows when presolve is off.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, PowerConeT, SolverStatus,
    SupportedConeT, ZeroConeT,
};

use super::error::RecruitmentError;
use super::options::{Criterion, RecruitmentOptions};
use super::reduce::Reduction;

/// The conic programme family for a criterion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Kind {
    /// `p = 2`: quadratic objective.
    Quadratic,
    /// General `p`: power cones.
    Power {
        /// The exponent.
        p: f64,
    },
    /// Min/max activity: linear programme.
    MinMax,
}

impl Kind {
    /// The formulation used for `criterion`.
    pub fn of(criterion: Criterion) -> Self {
        match criterion {
            Criterion::Polynomial { p } => {
                if p == 2.0 {
                    Kind::Quadratic
                } else {
                    Kind::Power { p }
                }
            }
            Criterion::MinMax => Kind::MinMax,
        }
    }
}

/// One entry of a column under construction: row, value, and for entries of
/// `M` the index into the dense reduced matrix they come from.
type Entry = (usize, f64, Option<usize>);

/// A sparse matrix in CSC form together with the positions of `M`'s entries
/// in its value array.
pub(super) struct Assembled {
    /// The matrix.
    pub matrix: CscMatrix<f64>,
    /// `(dense index into Reduction::matrix, index into matrix.nzval)`.
    pub positions: Vec<(usize, usize)>,
}

/// Builds a CSC matrix from columns whose entries are already in increasing
/// row order.
pub(super) fn assemble(n_rows: usize, columns: &[Vec<Entry>]) -> Assembled {
    let nnz = columns.iter().map(Vec::len).sum();
    let mut colptr = Vec::with_capacity(columns.len() + 1);
    let mut rowval = Vec::with_capacity(nnz);
    let mut nzval = Vec::with_capacity(nnz);
    let mut positions = Vec::new();
    colptr.push(0);
    for column in columns {
        for &(row, value, source) in column {
            if let Some(dense) = source {
                positions.push((dense, nzval.len()));
            }
            rowval.push(row);
            nzval.push(value);
        }
        colptr.push(rowval.len());
    }
    Assembled {
        matrix: CscMatrix::new(n_rows, columns.len(), colptr, rowval, nzval),
        positions,
    }
}

/// The equilibrium entries of column `k` of the reduced matrix.
pub(super) fn equilibrium_entries(reduction: &Reduction, k: usize) -> Vec<Entry> {
    let n_u = reduction.free_cols.len();
    (0..reduction.active_rows.len())
        .filter_map(|row| {
            let dense = row * n_u + k;
            let is_nonzero = reduction.pattern.get(dense).copied().unwrap_or(false);
            let value = reduction.matrix.get(dense).copied().unwrap_or(0.0);
            is_nonzero.then_some((row, value, Some(dense)))
        })
        .collect()
}

/// Clarabel settings from the recruitment options.
pub(super) fn settings(options: &RecruitmentOptions) -> DefaultSettings<f64> {
    DefaultSettings {
        max_iter: options.max_iterations,
        time_limit: options.time_limit_s,
        verbose: false,
        tol_gap_abs: options.tolerance_gap,
        tol_gap_rel: options.tolerance_gap,
        tol_feas: options.tolerance_feasibility,
        // Data updates are refused once presolve has changed the problem.
        presolve_enable: false,
        // The rows are already scaled to unit norm and the variables are
        // activities; clarabel's own equilibration would be computed once
        // from the first step's numbers and reused for later steps, making
        // results depend on the history of the solver object.
        equilibrate_enable: false,
        ..DefaultSettings::default()
    }
}

/// Settings of the fallback solve after the configured ones stalled:
/// clarabel's own equilibration on (the numbers of one step, solved once, so
/// history does not enter), ten times the iterations, and a larger static
/// regularisation of the KKT system. Rows and loads stay scaled as always.
pub(super) fn fallback_settings(options: &RecruitmentOptions) -> DefaultSettings<f64> {
    let base = settings(options);
    DefaultSettings {
        max_iter: base.max_iter.saturating_mul(10),
        equilibrate_enable: true,
        static_regularization_constant: 1e-7,
        ..base
    }
}

/// Writes the numbers that depend on the upper bound and the floors
/// `reduction.lower`: the upper-bound rows (`u_max - l_k`), the floor rows
/// (`+-l_k`) and, for the QP, `q = 2 l`.
fn write_floors(
    reduction: &Reduction,
    kind: Kind,
    upper: Option<f64>,
    upper_rows: &[(usize, Option<usize>)],
    floor_rows: &[(usize, usize, f64)],
    b: &mut [f64],
    q: &mut [f64],
) {
    let floor = |k: usize| reduction.lower.get(k).copied().unwrap_or(0.0);
    for &(row, k) in upper_rows {
        if let (Some(value), Some(upper)) = (b.get_mut(row), upper) {
            *value = upper - k.map_or(0.0, floor);
        }
    }
    for &(row, k, sign) in floor_rows {
        if let Some(value) = b.get_mut(row) {
            *value = sign * floor(k);
        }
    }
    if kind == Kind::Quadratic {
        for (k, value) in q.iter_mut().enumerate().take(reduction.free_cols.len()) {
            *value = 2.0 * floor(k);
        }
    }
}

/// A clarabel solver set up for one problem shape, with the buffers to
/// overwrite its numbers.
pub(super) struct Formulation {
    kind: Kind,
    upper_bound: bool,
    free_cols: Vec<usize>,
    active_rows: Vec<usize>,
    /// The reduced matrix's sparsity by rows (`Reduction::structure`).
    structure_start: Vec<usize>,
    structure_cols: Vec<usize>,
    solver: DefaultSolver<f64>,
    a_nzval: Vec<f64>,
    positions: Vec<(usize, usize)>,
    b: Vec<f64>,
    /// Positions in `b` that hold the activity upper bound, with the free
    /// muscle whose floor they subtract (none for min/max's `s <= u_max`).
    upper_rows: Vec<(usize, Option<usize>)>,
    /// Positions in `b` that hold a free muscle's floor `l_k`, with its sign.
    floor_rows: Vec<(usize, usize, f64)>,
    /// The linear term of the objective (`2 l` for the QP).
    q: Vec<f64>,
    n_u: usize,
    m_e: usize,
}

impl Formulation {
    /// Sets up the solver for the reduced problem in `reduction`, with the
    /// scaled activity bound `upper` if given.
    pub fn build(
        reduction: &Reduction,
        kind: Kind,
        upper: Option<f64>,
        options: &RecruitmentOptions,
    ) -> Result<Self, RecruitmentError> {
        Self::build_with(reduction, kind, upper, settings(options))
    }

    /// `build` with the given clarabel settings (the fallback's).
    pub fn build_with(
        reduction: &Reduction,
        kind: Kind,
        upper: Option<f64>,
        settings: DefaultSettings<f64>,
    ) -> Result<Self, RecruitmentError> {
        let n_u = reduction.free_cols.len();
        let m_e = reduction.active_rows.len();
        let upper_bound = upper.is_some();

        let mut cones: Vec<SupportedConeT<f64>> = vec![ZeroConeT(m_e)];
        let mut b: Vec<f64> = reduction.load.clone();
        let mut upper_rows = Vec::new();
        let mut floor_rows = Vec::new();
        let n_x = match kind {
            Kind::Quadratic => n_u,
            Kind::Power { .. } => 2 * n_u,
            Kind::MinMax => n_u + 1,
        };
        let mut columns: Vec<Vec<Entry>> = (0..n_u)
            .map(|k| equilibrium_entries(reduction, k))
            .collect();
        columns.resize(n_x, Vec::new());

        // u >= 0
        let lower_start = m_e;
        for (k, column) in columns.iter_mut().enumerate().take(n_u) {
            column.push((lower_start + k, -1.0, None));
        }
        b.resize(lower_start + n_u, 0.0);
        let mut n_nonneg = n_u;

        let mut next_row = lower_start + n_u;
        let mut q = vec![0.0; n_x];
        let mut p_matrix = CscMatrix::zeros((n_x, n_x));
        match kind {
            Kind::Quadratic | Kind::Power { .. } => {
                if upper_bound {
                    for (k, column) in columns.iter_mut().enumerate().take(n_u) {
                        column.push((next_row + k, 1.0, None));
                        upper_rows.push((next_row + k, Some(k)));
                    }
                    next_row += n_u;
                    n_nonneg += n_u;
                    b.resize(next_row, 0.0);
                }
                cones.push(NonnegativeConeT(n_nonneg));
                if let Kind::Power { p } = kind {
                    for k in 0..n_u {
                        let base = next_row + 3 * k;
                        // (t_k, 1, u_k): row base holds t_k, base + 1 the
                        // constant 1 (no entry in A), base + 2 holds u_k.
                        columns[n_u + k].push((base, -1.0, None));
                        columns[k].push((base + 2, -1.0, None));
                        b.extend([0.0, 1.0, 0.0]);
                        floor_rows.push((base + 2, k, 1.0));
                        cones.push(PowerConeT(1.0 / p));
                        q[n_u + k] = 1.0;
                    }
                    next_row += 3 * n_u;
                } else {
                    p_matrix = CscMatrix::new(
                        n_x,
                        n_x,
                        (0..=n_x).collect(),
                        (0..n_x).collect(),
                        vec![2.0; n_x],
                    );
                }
            }
            Kind::MinMax => {
                for k in 0..n_u {
                    columns[k].push((next_row + k, 1.0, None));
                    columns[n_u].push((next_row + k, -1.0, None));
                    floor_rows.push((next_row + k, k, -1.0));
                }
                next_row += n_u;
                n_nonneg += n_u;
                if upper_bound {
                    columns[n_u].push((next_row, 1.0, None));
                    upper_rows.push((next_row, None));
                    next_row += 1;
                    n_nonneg += 1;
                }
                b.resize(next_row, 0.0);
                cones.push(NonnegativeConeT(n_nonneg));
                q[n_u] = 1.0;
            }
        }

        let assembled = assemble(next_row, &columns);
        let a_nzval = assembled.matrix.nzval.clone();
        let mut formulation_b = b;
        write_floors(
            reduction,
            kind,
            upper,
            &upper_rows,
            &floor_rows,
            &mut formulation_b,
            &mut q,
        );
        let solver = DefaultSolver::new(
            &p_matrix,
            &q,
            &assembled.matrix,
            &formulation_b,
            &cones,
            settings,
        )
        .map_err(|e| RecruitmentError::SolverFailed {
            status: format!("could not set up the solver: {e}"),
        })?;
        Ok(Self {
            kind,
            upper_bound,
            free_cols: reduction.free_cols.clone(),
            active_rows: reduction.active_rows.clone(),
            structure_start: reduction.structure().0.to_vec(),
            structure_cols: reduction.structure().1.to_vec(),
            solver,
            a_nzval,
            positions: assembled.positions,
            b: formulation_b,
            upper_rows,
            floor_rows,
            q,
            n_u,
            m_e,
        })
    }

    /// True when this solver has the shape of `reduction` under `kind`.
    pub fn matches(&self, reduction: &Reduction, kind: Kind, upper_bound: bool) -> bool {
        self.kind == kind
            && self.upper_bound == upper_bound
            && self.free_cols == reduction.free_cols
            && self.active_rows == reduction.active_rows
            && (
                self.structure_start.as_slice(),
                self.structure_cols.as_slice(),
            ) == reduction.structure()
    }

    /// Overwrites `M`, `b_hat` and the upper bound with `reduction`'s numbers
    /// and `upper` (which must be given iff the solver was built with one).
    pub fn update(
        &mut self,
        reduction: &Reduction,
        upper: Option<f64>,
    ) -> Result<(), RecruitmentError> {
        for &(dense, nz) in &self.positions {
            if let (Some(target), Some(&value)) =
                (self.a_nzval.get_mut(nz), reduction.matrix.get(dense))
            {
                *target = value;
            }
        }
        for (target, &value) in self.b.iter_mut().zip(&reduction.load) {
            *target = value;
        }
        write_floors(
            reduction,
            self.kind,
            upper,
            &self.upper_rows,
            &self.floor_rows,
            &mut self.b,
            &mut self.q,
        );
        let failed = |e: clarabel::solver::DataUpdateError| RecruitmentError::SolverFailed {
            status: format!("could not update the solver data: {e}"),
        };
        self.solver.update_A(&self.a_nzval).map_err(failed)?;
        self.solver.update_b(&self.b).map_err(failed)?;
        if self.kind == Kind::Quadratic {
            self.solver.update_q(&self.q).map_err(failed)?;
        }
        Ok(())
    }

    /// Clarabel's objective value of the last solve (for min/max: the
    /// largest scaled activity).
    #[allow(dead_code)]
    pub fn objective(&self) -> f64 {
        self.solver.solution.obj_val
    }

    /// Changes the interior-point tolerances (gap, feasibility) of later solves.
    pub fn set_tolerances(&mut self, gap: f64, feasibility: f64) -> Result<(), RecruitmentError> {
        let mut settings = self.solver.settings().clone();
        settings.tol_gap_abs = gap;
        settings.tol_gap_rel = gap;
        settings.tol_feas = feasibility;
        self.solver
            .update_settings(settings)
            .map_err(|e| RecruitmentError::SolverFailed {
                status: format!("could not change the solver tolerances: {e}"),
            })
    }

    /// Runs the interior-point solver.
    pub fn solve(&mut self) -> SolverStatus {
        self.solver.solve();
        self.solver.solution.status
    }

    /// Interior-point iterations of the last solve.
    pub fn iterations(&self) -> u32 {
        self.solver.solution.iterations
    }

    /// Scaled activities of the last solve (one per free muscle).
    pub fn activities(&self) -> &[f64] {
        self.solver.solution.x.get(..self.n_u).unwrap_or(&[])
    }

    /// Dual variables of `u <= u_max` of the last solve (one per free muscle;
    /// empty without the upper bound or for min/max, whose bound is on `s`).
    pub fn upper_bound_duals(&self) -> &[f64] {
        if !self.upper_bound || self.kind == Kind::MinMax {
            return &[];
        }
        let start = self.m_e + self.n_u;
        self.solver
            .solution
            .z
            .get(start..start + self.n_u)
            .unwrap_or(&[])
    }

    /// Dual variables of `u >= 0` of the last solve (one per free muscle).
    pub fn lower_bound_duals(&self) -> &[f64] {
        self.solver
            .solution
            .z
            .get(self.m_e..self.m_e + self.n_u)
            .unwrap_or(&[])
    }
}
