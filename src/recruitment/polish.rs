//! Polishing of an interior-point solution onto the equilibrium `M u = b`.
//!
//! An interior-point method stops at a point that satisfies `M u = b` to about
//! its feasibility tolerance and leaves muscles that should be slack at small
//! positive activities. The polish (1) sets those muscles exactly to zero,
//! identified by complementarity (activity not above its bound dual), and
//! (2) applies the least-norm correction `delta = W M' (M W M')^+ (b - M u)`
//! with `W = diag(distance of u_k from its nearest bound)`, so muscles near a
//! bound barely move and none crosses it for corrections of the size an
//! interior-point method leaves. The correction is repeated a few times
//! (each pass is exact up to rounding). It changes the criterion value only
//! to the order of the original residual.
//!
//! `M W M'` is `n_coords x n_coords` and positive semidefinite (singular when
//! coordinates are redundant), so a small dense Cholesky factorisation that
//! skips zero pivots is written here rather than pulling in a dense
//! linear-algebra crate for a matrix of a few rows.

use super::columns::{mirror_lower, Columns};

/// Passes of the least-norm correction.
const PASSES: usize = 4;

/// Residual, relative to the load's norm, at which the passes stop.
const ROUNDING_FLOOR: f64 = 1e-15;

/// Residual, relative to the load's norm, below which a point that Newton's
/// method solved to its rounding floor is left as it is
/// (`Polisher::polish_converged`): its iteration stops at an equation norm
/// of 1e-15 or at the rounding floor of the equations' terms (on the trunk
/// 1e-13 to 1e-12 of the load), and a pass (a Gram matrix and its factor,
/// as costly as a Newton step; 12 % of a trunk isometric step) would only
/// trade those last digits: the forces it leaves differ by ~1e-11 relative,
/// four orders below the accepted residual (`max_residual_rel`, 1e-8).
const CONVERGED_FLOOR: f64 = 1e-12;

/// What the polish does with muscles whose activity is not above their
/// lower-bound dual before it corrects onto the equilibrium.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum SlackMuscles {
    /// Sets them to zero: complementarity says they are slack, and an
    /// interior-point method leaves them at small positive activities.
    Zero,
    /// Keeps them: the duals are not those of this point (a refined or a
    /// least-squares point), so only the projection runs.
    Keep,
}

/// Work buffers of the polish, reused between calls.
#[derive(Debug, Default, Clone)]
pub(super) struct Polisher {
    weights: Vec<f64>,
    /// Per muscle: its upper limit (the bound less its floor).
    limits: Vec<f64>,
    gram: Vec<f64>,
    residual: Vec<f64>,
    y: Vec<f64>,
}

/// Euclidean norm of `b - M u`, with `M` by columns (`b.len() x u.len()`).
pub(super) fn residual_norm(matrix: &Columns, load: &[f64], u: &[f64]) -> f64 {
    let mut residual = load.to_vec();
    subtract_product(matrix, u, &mut residual);
    residual.iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// `out -= M u`.
fn subtract_product(matrix: &Columns, u: &[f64], out: &mut [f64]) {
    for (k, &x) in u.iter().enumerate().take(matrix.n_cols()) {
        if x != 0.0 {
            matrix.add_scaled(k, -x, out);
        }
    }
}

/// Muscle `k`'s upper limit in the reduced units: the bound less its floor
/// (`floors` empty for none), at least 0.
fn limit(upper: f64, floors: &[f64], k: usize) -> f64 {
    (upper - floors.get(k).copied().unwrap_or(0.0)).max(0.0)
}

impl Polisher {
    /// `load - M u` into `self.residual`; returns its Euclidean norm.
    fn residual_of(&mut self, matrix: &Columns, load: &[f64], u: &[f64]) -> f64 {
        self.residual.clear();
        self.residual.extend_from_slice(load);
        subtract_product(matrix, u, &mut self.residual);
        self.residual.iter().map(|v| v * v).sum::<f64>().sqrt()
    }

    /// `polish` (slack muscles kept, no duals) for a point Newton's method
    /// converged: nothing is done when it balances the load to
    /// `CONVERGED_FLOOR` already, with every activity within its limits.
    pub fn polish_converged(
        &mut self,
        matrix: &Columns,
        load: &[f64],
        u: &mut [f64],
        upper: Option<f64>,
        floors: &[f64],
    ) {
        let bound = upper.unwrap_or(f64::INFINITY);
        let within = u.iter().enumerate().all(|(k, &x)| {
            // (a negative zero too would be made +0 by the polish)
            (x > 0.0 || x.to_bits() == 0) && x <= limit(bound, floors, k)
        });
        if within && matrix.n_cols() == u.len() && matrix.n_rows() == load.len() {
            let norm = self.residual_of(matrix, load, u);
            let load_norm = load.iter().map(|v| v * v).sum::<f64>().sqrt();
            if norm <= (CONVERGED_FLOOR * load_norm).max(1e-16) {
                return;
            }
        }
        self.polish(matrix, load, u, &[], upper, floors, SlackMuscles::Keep);
    }

    /// Polishes `u` in place: sets muscles whose activity is not above their
    /// lower-bound dual to zero (with `SlackMuscles::Zero`), then corrects onto
    /// `M u = load` within `0 <= u_k <= upper - floors_k` (`u` being the
    /// activities above the floors of the minimum activations; `floors`
    /// empty for none).
    #[allow(clippy::too_many_arguments)]
    pub fn polish(
        &mut self,
        matrix: &Columns,
        load: &[f64],
        u: &mut [f64],
        lower_duals: &[f64],
        upper: Option<f64>,
        floors: &[f64],
        slack: SlackMuscles,
    ) {
        let n_u = u.len();
        let m_e = load.len();
        if n_u == 0 || m_e == 0 || matrix.n_cols() != n_u || matrix.n_rows() != m_e {
            return;
        }
        let upper = upper.unwrap_or(f64::INFINITY);
        self.limits.clear();
        self.limits
            .extend((0..n_u).map(|k| limit(upper, floors, k)));
        for (k, value) in u.iter_mut().enumerate() {
            let dual = lower_duals.get(k).copied().unwrap_or(0.0);
            if *value <= 0.0 || (slack == SlackMuscles::Zero && *value <= dual) {
                *value = 0.0;
            }
            *value = value.min(self.limits[k]);
        }
        // A pass is exact up to rounding, so a residual at the rounding
        // level of the load ends the passes (an absolute bound alone is never
        // met by loads of hundreds of N m, and every pass builds a Gram matrix).
        let load_norm = load.iter().map(|v| v * v).sum::<f64>().sqrt();
        let floor = (ROUNDING_FLOOR * load_norm).max(1e-16);
        for _ in 0..PASSES {
            let norm = self.residual_of(matrix, load, u);
            if norm <= floor {
                break;
            }
            self.weights.clear();
            self.weights.extend(
                u.iter()
                    .zip(&self.limits)
                    .map(|(&x, &limit)| x.min(limit - x).max(0.0)),
            );
            self.gram.clear();
            self.gram.resize(m_e * m_e, 0.0);
            for (k, &weight) in self.weights.iter().enumerate() {
                if weight != 0.0 {
                    matrix.add_outer_lower(k, weight, &mut self.gram);
                }
            }
            mirror_lower(&mut self.gram, m_e);
            self.y.clear();
            self.y.extend_from_slice(&self.residual);
            solve_semidefinite(&mut self.gram, &mut self.y, m_e);
            for (k, value) in u.iter_mut().enumerate() {
                let weight = self.weights[k];
                if weight == 0.0 {
                    continue;
                }
                *value = (*value + weight * matrix.dot(k, &self.y)).clamp(0.0, self.limits[k]);
            }
        }
    }
}

/// Solves `K y = rhs` in place for symmetric positive semidefinite `K`
/// (row-major `n x n`, overwritten by its Cholesky factor). Pivots below
/// `1e-13` of the largest diagonal entry are treated as zero and their
/// components of `y` set to zero, which gives a solution when `rhs` lies in
/// the range of `K`.
pub(super) fn solve_semidefinite(k: &mut [f64], rhs: &mut [f64], n: usize) {
    factor_semidefinite(k, n);
    solve_factored(k, rhs, n);
}

/// The Cholesky factor of `solve_semidefinite`, in place (lower triangle;
/// a zero diagonal marks a dropped pivot).
pub(super) fn factor_semidefinite(k: &mut [f64], n: usize) {
    let max_diag = (0..n).map(|i| k[i * n + i]).fold(0.0_f64, f64::max);
    let tiny = 1e-13 * max_diag;
    for j in 0..n {
        let mut d = k[j * n + j];
        for p in 0..j {
            d -= k[j * n + p] * k[j * n + p];
        }
        if d <= tiny || max_diag == 0.0 {
            for i in j..n {
                k[i * n + j] = 0.0;
            }
            continue;
        }
        let l_jj = d.sqrt();
        k[j * n + j] = l_jj;
        for i in j + 1..n {
            let mut s = k[i * n + j];
            for p in 0..j {
                s -= k[i * n + p] * k[j * n + p];
            }
            k[i * n + j] = s / l_jj;
        }
    }
}

/// Solves with a factor from `factor_semidefinite`, in place.
pub(super) fn solve_factored(factor: &[f64], rhs: &mut [f64], n: usize) {
    let k = factor;
    // Forward substitution L z = rhs.
    for i in 0..n {
        let l_ii = k[i * n + i];
        if l_ii == 0.0 {
            rhs[i] = 0.0;
            continue;
        }
        let mut s = rhs[i];
        for p in 0..i {
            s -= k[i * n + p] * rhs[p];
        }
        rhs[i] = s / l_ii;
    }
    // Back substitution L' y = z.
    for i in (0..n).rev() {
        let l_ii = k[i * n + i];
        if l_ii == 0.0 {
            rhs[i] = 0.0;
            continue;
        }
        let mut s = rhs[i];
        for p in i + 1..n {
            s -= k[p * n + i] * rhs[p];
        }
        rhs[i] = s / l_ii;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A positive definite 3x3 system is solved to rounding (1e-12).
    #[test]
    fn semidefinite_solver_solves_a_definite_system() {
        let original = [4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0];
        let y_true = [1.0, -2.0, 0.5];
        let mut rhs: Vec<f64> = (0..3)
            .map(|i| (0..3).map(|j| original[i * 3 + j] * y_true[j]).sum())
            .collect();
        let mut k = original.to_vec();
        solve_semidefinite(&mut k, &mut rhs, 3);
        for (got, want) in rhs.iter().zip(y_true) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
    }

    /// A singular (rank 1) consistent system gets a solution that satisfies
    /// it to 1e-12 instead of NaN.
    #[test]
    fn semidefinite_solver_handles_a_singular_consistent_system() {
        // K = v v' with v = (1, 2); rhs = K (1, 0) = (1, 2).
        let original = [1.0, 2.0, 2.0, 4.0];
        let mut k = original.to_vec();
        let mut y = vec![1.0, 2.0];
        solve_semidefinite(&mut k, &mut y, 2);
        assert!(y.iter().all(|v| v.is_finite()));
        for i in 0..2 {
            let ky: f64 = (0..2).map(|j| original[i * 2 + j] * y[j]).sum();
            let want = [1.0, 2.0][i];
            assert!((ky - want).abs() < 1e-12, "row {i}: {ky} vs {want}");
        }
    }

    /// Polishing a perturbed feasible point restores `M u = b` to 1e-14 and
    /// sets the muscle whose activity is below its dual to zero.
    #[test]
    fn polish_restores_equilibrium_and_zeroes_slack_muscles() {
        // One row, three muscles; muscle 2 is slack (dual above activity).
        let matrix = [0.6, 0.8, 0.0];
        let load = [1.0];
        let mut u = vec![0.6 + 1e-8, 0.8 - 3e-9, 2e-9];
        let duals = [0.0, 0.0, 0.5];
        let matrix = Columns::from_dense(&matrix, 1, 3);
        let mut polisher = Polisher::default();
        polisher.polish(
            &matrix,
            &load,
            &mut u,
            &duals,
            None,
            &[],
            SlackMuscles::Zero,
        );
        assert_eq!(u[2], 0.0);
        assert!(residual_norm(&matrix, &load, &u) < 1e-14);
        assert!((u[0] - 0.6).abs() < 1e-7 && (u[1] - 0.8).abs() < 1e-7);
    }

    /// A converged point is left to the bit while it balances the load to
    /// `CONVERGED_FLOOR` within its limits; one further off, one with a
    /// negative activity or one above its bound is polished (to 1e-14).
    #[test]
    fn converged_points_are_left_unless_off_or_out_of_bounds() {
        let matrix = Columns::from_dense(&[0.6, 0.8], 1, 2);
        let load = [1.0];
        let mut polisher = Polisher::default();
        // Residual 0.6 * 1e-13 = 6e-14 of the unit load: left as it is.
        let mut u = vec![0.6 + 1e-13, 0.8];
        let kept = u.clone();
        polisher.polish_converged(&matrix, &load, &mut u, None, &[]);
        assert_eq!(u, kept);
        // Residual 6e-10: corrected.
        let mut u = vec![0.6 + 1e-9, 0.8];
        polisher.polish_converged(&matrix, &load, &mut u, None, &[]);
        assert!(residual_norm(&matrix, &load, &u) < 1e-14);
        // Balanced, but one activity below zero or above the bound.
        for (start, upper) in [
            ([1.0 / 0.6 + 0.8 / 0.6 * 1e-3, -1e-3], None),
            ([0.2, 1.1], Some(1.0)),
        ] {
            let mut u = start.to_vec();
            assert!(residual_norm(&matrix, &load, &u) < 1e-12);
            polisher.polish_converged(&matrix, &load, &mut u, upper, &[]);
            assert!(
                u.iter()
                    .all(|&x| x >= 0.0 && x <= upper.unwrap_or(f64::INFINITY)),
                "{u:?}"
            );
            assert!(residual_norm(&matrix, &load, &u) < 1e-14, "{u:?}");
        }
    }
}
