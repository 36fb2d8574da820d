//! The equilibrium system C f = r of E5 over the balanced coordinates.
//!
//! Coordinates coupled in constraint mode (MJCF joint equalities, OpenSim
//! joint functions and coupler constraints) carry no row of their own: their
//! generalized forces and moment arms are projected onto their driver's row,
//! tau_ind = J^T tau with J = dq/dq_ind. Driver-mode couplings (a kinematic
//! rhythm) keep one row per coordinate, each balanced on its own.

use super::inverse::{inverse_dynamics, MotionState};
use crate::model::{projected_moment_arm_matrix, Model, ModelError, NodeLoad, Pose};

/// Equilibrium of the muscles at one instant: row j says
/// sum_i C[j][i] f_i = r_j for balanced coordinate `coordinates[j]`
/// (projected through constraint-mode couplings onto that coordinate).
#[derive(Debug, Clone, PartialEq)]
pub struct Equilibrium {
    /// Model coordinate index of each row.
    pub coordinates: Vec<usize>,
    pub coordinate_names: Vec<String>,
    pub muscle_names: Vec<String>,
    /// Row-major rows x muscles moment arms (m).
    pub moment_arms_m: Vec<f64>,
    /// Generalized forces the muscles must supply (N m), one per row.
    pub required_n_m: Vec<f64>,
    /// Generalized forces of every coordinate, balanced or not (N m).
    pub generalized_forces_n_m: Vec<f64>,
    pub pose: Pose,
}

impl Equilibrium {
    /// Names of the rows whose required generalized force no muscle can
    /// supply on its own: every moment arm there is zero or of the other
    /// sign (muscles only pull). A coordinate no muscle spans (a finger
    /// without muscles) is one whenever a load or weight acts on it. Tiny
    /// requirements (below 1e-9 of the largest) and moment arms (below
    /// 1e-9 m) count as zero.
    pub fn rows_no_muscle_can_hold(&self) -> Vec<String> {
        let n_m = self.muscle_names.len();
        let scale = self.required_n_m.iter().fold(0.0f64, |a, r| a.max(r.abs()));
        let mut out = Vec::new();
        for (i, &r) in self.required_n_m.iter().enumerate() {
            if r.abs() <= 1e-9 * scale || r == 0.0 {
                continue;
            }
            let row = self
                .moment_arms_m
                .get(i * n_m..(i + 1) * n_m)
                .unwrap_or(&[]);
            if !row
                .iter()
                .any(|&a| a.abs() > 1e-9 && a.signum() == r.signum())
            {
                out.push(self.coordinate_names[i].clone());
            }
        }
        out
    }
}

/// Inverse dynamics plus moment arms: the system the recruitment solves,
/// over the model's balanced coordinates.
pub fn equilibrium(
    model: &Model,
    state: &MotionState,
    loads: &[NodeLoad],
) -> Result<Equilibrium, ModelError> {
    equilibrium_over(model, state, loads, &model.balanced_coordinates())
}

/// As [`equilibrium`] over chosen coordinates (e.g. without those a test rig
/// supports); each row is projected as [`Model::row_projection`] says.
pub fn equilibrium_over(
    model: &Model,
    state: &MotionState,
    loads: &[NodeLoad],
    rows: &[usize],
) -> Result<Equilibrium, ModelError> {
    let (tau, pose) = inverse_dynamics(model, state, loads)?;
    let rows = rows.to_vec();
    let moment_arms_m = projected_moment_arm_matrix(model, &pose, &rows);
    let required_n_m = rows
        .iter()
        .map(|&j| {
            model
                .row_projection(j, &pose.q)
                .into_iter()
                .map(|(k, w)| tau.get(k).copied().unwrap_or(0.0) * w)
                .sum()
        })
        .collect();
    Ok(Equilibrium {
        coordinate_names: rows
            .iter()
            .map(|&j| model.coordinates[j].name.clone())
            .collect(),
        muscle_names: model.muscles.iter().map(|m| m.name.clone()).collect(),
        required_n_m,
        coordinates: rows,
        moment_arms_m,
        generalized_forces_n_m: tau,
        pose,
    })
}
