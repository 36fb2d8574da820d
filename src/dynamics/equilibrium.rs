//! The equilibrium system C f = r of E5 over the balanced coordinates.
//!
//! Coordinates coupled in constraint mode (MJCF joint equalities, OpenSim
//! joint functions and coupler constraints) carry no row of their own: their
//! generalized forces and moment arms are projected onto their driver's row,
//! tau_ind = J^T tau with J = dq/dq_ind. Driver-mode couplings (a kinematic
//! rhythm) keep one row per coordinate, each balanced on its own.

use std::sync::Arc;

use super::inverse::{inverse_dynamics, MotionState};
use crate::model::{
    projected_moment_arm_matrix, projected_moment_arm_matrix_kept, Model, ModelError,
    MomentArmCache, NodeLoad, Pose,
};
use crate::recruitment::RecruitmentProblem;

/// Equilibrium of the muscles at one instant: row j says
/// sum_i C\[j\]\[i\] f_i = r_j for balanced coordinate `coordinates[j]`
/// (projected through constraint-mode couplings onto that coordinate).
#[derive(Debug, Clone, PartialEq)]
pub struct Equilibrium {
    /// Model coordinate index of each row.
    pub coordinates: Vec<usize>,
    /// Shared between the equilibria of one simulation (see [`RowNames`]):
    /// a step then copies no names.
    pub coordinate_names: Arc<[String]>,
    pub muscle_names: Arc<[String]>,
    /// Row-major rows x muscles moment arms (m).
    pub moment_arms_m: Vec<f64>,
    /// Generalized forces the muscles must supply (N m), one per row.
    pub required_n_m: Vec<f64>,
    /// Generalized forces of every coordinate, balanced or not (N m).
    pub generalized_forces_n_m: Vec<f64>,
    pub pose: Pose,
}

impl Equilibrium {
    /// The recruitment problem of this equilibrium (its rows, muscles,
    /// moment arms and required forces) for muscles of `strengths_n` with
    /// minimum activations `min_activities` (empty for none).
    pub fn problem<'a>(
        &'a self,
        strengths_n: &'a [f64],
        min_activities: &'a [f64],
    ) -> RecruitmentProblem<'a> {
        RecruitmentProblem {
            coordinate_names: &self.coordinate_names,
            muscle_names: &self.muscle_names,
            moment_arms_m: &self.moment_arms_m,
            required_n_m: &self.required_n_m,
            strengths_n,
            min_activities,
        }
    }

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

/// The names an equilibrium's rows and columns carry, made once per model
/// and set of rows and shared by every equilibrium built with them.
#[derive(Debug, Clone, PartialEq)]
pub struct RowNames {
    pub coordinates: Arc<[String]>,
    pub muscles: Arc<[String]>,
}

impl RowNames {
    /// The names of `model`'s coordinates `rows` and of its muscles.
    pub fn new(model: &Model, rows: &[usize]) -> RowNames {
        RowNames {
            coordinates: rows
                .iter()
                .filter_map(|&j| model.coordinates.get(j).map(|c| c.name.clone()))
                .collect(),
            muscles: model.muscles.iter().map(|m| m.name.clone()).collect(),
        }
    }
}

/// As [`equilibrium`] over chosen coordinates (e.g. without those a test rig
/// supports); each row is projected as [`Model::row_projection`] says.
pub fn equilibrium_over(
    model: &Model,
    state: &MotionState,
    loads: &[NodeLoad],
    rows: &[usize],
) -> Result<Equilibrium, ModelError> {
    build(model, state, loads, rows, &RowNames::new(model, rows), None)
}

/// [`equilibrium_over`] with the names made beforehand (`RowNames::new(model,
/// rows)`) and the moment arms of muscles whose coordinates have not moved
/// taken from `kept` (the same numbers): what a simulation calls every step.
pub fn equilibrium_kept(
    model: &Model,
    state: &MotionState,
    loads: &[NodeLoad],
    rows: &[usize],
    names: &RowNames,
    kept: &mut MomentArmCache,
) -> Result<Equilibrium, ModelError> {
    build(model, state, loads, rows, names, Some(kept))
}

fn build(
    model: &Model,
    state: &MotionState,
    loads: &[NodeLoad],
    rows: &[usize],
    names: &RowNames,
    kept: Option<&mut MomentArmCache>,
) -> Result<Equilibrium, ModelError> {
    let (tau, pose) = inverse_dynamics(model, state, loads)?;
    let rows = rows.to_vec();
    let moment_arms_m = match kept {
        Some(kept) => projected_moment_arm_matrix_kept(model, &pose, &rows, kept),
        None => projected_moment_arm_matrix(model, &pose, &rows),
    };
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
        coordinate_names: Arc::clone(&names.coordinates),
        muscle_names: Arc::clone(&names.muscles),
        required_n_m,
        coordinates: rows,
        moment_arms_m,
        generalized_forces_n_m: tau,
        pose,
    })
}
