//! Segment poses from coordinates, muscle paths in the world, muscle lengths
//! and moment arms r_j = -dL/dq_j (analytic, with a central-difference check).
//!
//! Wrapped paths are computed in [`super::path`]; this module places the
//! segments and exposes the per-muscle quantities.

use super::error::ModelError;
use super::path::{length_gradient, length_gradient_over, resolve_path, Chain};
use super::pose::Pose;
use super::types::*;
use glam::DVec3;

pub use super::path::{ResolvedPath, ARC_STEP_RAD};

/// The muscle's path at a pose: path points, wrap tangent points and arcs.
pub fn muscle_path(model: &Model, pose: &Pose, muscle: usize) -> ResolvedPath {
    resolve_path(model, pose, muscle)
}

/// World polyline of a muscle, origin first: its active path points and,
/// where it wraps, the tangent points with points along each arc (about one
/// every [`ARC_STEP_RAD`]), so drawing it follows the wrapping surfaces.
pub fn muscle_path_world(model: &Model, pose: &Pose, muscle: usize) -> Vec<DVec3> {
    resolve_path(model, pose, muscle).polyline(ARC_STEP_RAD)
}

/// Length of a muscle's path (m), wrapping included.
pub fn muscle_length(model: &Model, pose: &Pose, muscle: usize) -> f64 {
    resolve_path(model, pose, muscle).length_m
}

/// Analytic moment arms r_j = -dL/dq_j of one muscle about every coordinate
/// (partial derivatives: every other coordinate held, couplings ignored).
/// Units: m for rotational coordinates (N m per N), dimensionless for
/// translational ones (N per N).
pub fn moment_arms(model: &Model, pose: &Pose, muscle: usize) -> Vec<f64> {
    let path = resolve_path(model, pose, muscle);
    length_gradient(model, pose, &path)
        .into_iter()
        .map(|g| -g)
        .collect()
}

/// Moment arms about the independent coordinates ([`Model::independent_coordinates`]),
/// as total derivatives through the couplings: r_ind = sum_j r_j dq_j/dq_ind.
/// Returns (independent coordinate, moment arm) pairs in model order.
pub fn total_moment_arms(model: &Model, pose: &Pose, muscle: usize) -> Vec<(usize, f64)> {
    let partial = moment_arms(model, pose, muscle);
    model
        .independent_coordinates()
        .into_iter()
        .map(|i| {
            let r = model
                .coordinate_sensitivities(i, &pose.q)
                .into_iter()
                .map(|(j, w)| partial.get(j).copied().unwrap_or(0.0) * w)
                .sum();
            (i, r)
        })
        .collect()
}

/// Partial moment arm by central differences of the length with step `h`
/// (radians or metres): the other coordinates are held, couplings ignored.
pub fn moment_arm_numeric(
    model: &Model,
    q: &[f64],
    muscle: usize,
    coordinate: usize,
    h: f64,
) -> Result<f64, ModelError> {
    // Couplings would move the driven coordinates back; perturb a copy of the
    // model without them so the derivative is the partial one.
    let mut free = model.clone();
    for c in &mut free.coordinates {
        c.coupling = None;
    }
    let mut qp = q.to_vec();
    model.apply_couplings(&mut qp, None, None);
    let mut qm = qp.clone();
    let (Some(p), Some(m)) = (qp.get_mut(coordinate), qm.get_mut(coordinate)) else {
        return Err(ModelError::CoordinateCount {
            model: model.name.clone(),
            expected: model.coordinates.len(),
            got: coordinate + 1,
        });
    };
    *p += h;
    *m -= h;
    let lp = muscle_length(&free, &Pose::new(&free, &qp)?, muscle);
    let lm = muscle_length(&free, &Pose::new(&free, &qm)?, muscle);
    Ok(-(lp - lm) / (2.0 * h))
}

/// Total moment arm about an independent coordinate by central differences
/// with step `h`, the couplings moving the coordinates it drives.
pub fn total_moment_arm_numeric(
    model: &Model,
    q: &[f64],
    muscle: usize,
    independent: usize,
    h: f64,
) -> Result<f64, ModelError> {
    let mut qp = q.to_vec();
    let mut qm = q.to_vec();
    let (Some(p), Some(m)) = (qp.get_mut(independent), qm.get_mut(independent)) else {
        return Err(ModelError::CoordinateCount {
            model: model.name.clone(),
            expected: model.coordinates.len(),
            got: independent + 1,
        });
    };
    *p += h;
    *m -= h;
    let lp = muscle_length(model, &Pose::new(model, &qp)?, muscle);
    let lm = muscle_length(model, &Pose::new(model, &qm)?, muscle);
    Ok(-(lp - lm) / (2.0 * h))
}

/// Moment-arm matrix C (row-major, `rows.len()` x muscles): C\[j\]\[i\] is the
/// partial moment arm of muscle i about coordinate `rows[j]`.
pub fn moment_arm_matrix(model: &Model, pose: &Pose, rows: &[usize]) -> Vec<f64> {
    let n = model.muscles.len();
    let mut c = vec![0.0; rows.len() * n];
    for i in 0..n {
        let r = moment_arms(model, pose, i);
        for (j, &row) in rows.iter().enumerate() {
            c[j * n + i] = r.get(row).copied().unwrap_or(0.0);
        }
    }
    c
}

/// Moment-arm matrix of the equilibrium rows `rows`, each projected as
/// [`Model::row_projection`] says: C\[j\]\[i\] = sum_k w_jk r_ik. Equal to
/// [`moment_arm_matrix`] for models without constraint-mode couplings.
pub fn projected_moment_arm_matrix(model: &Model, pose: &Pose, rows: &[usize]) -> Vec<f64> {
    let arms: Vec<Vec<f64>> = (0..model.muscles.len())
        .map(|i| moment_arms(model, pose, i))
        .collect();
    project(&arms, &row_projections(model, pose, rows))
}

/// [`projected_moment_arm_matrix`] with each muscle's moment arms taken
/// from `kept` where none of the coordinates its path reads has moved since
/// they were computed (the same numbers, to the bit); `kept` belongs to
/// `model`.
pub fn projected_moment_arm_matrix_kept(
    model: &Model,
    pose: &Pose,
    rows: &[usize],
    kept: &mut MomentArmCache,
) -> Vec<f64> {
    if !kept.refresh(model, pose) {
        return projected_moment_arm_matrix(model, pose, rows);
    }
    project(&kept.all_arms(), &row_projections(model, pose, rows))
}

fn row_projections(model: &Model, pose: &Pose, rows: &[usize]) -> Vec<Vec<(usize, f64)>> {
    rows.iter()
        .map(|&row| model.row_projection(row, &pose.q))
        .collect()
}

/// The projected matrix (rows x muscles, row-major) from each muscle's
/// moment arms about every coordinate: `C[j][i] = sum_k w_jk r_ik`, written
/// row by row (a muscle at a time strode across the rows: on the trunk, a
/// twentieth of a moving step).
fn project<R: AsRef<[f64]>>(arms: &[R], projections: &[Vec<(usize, f64)>]) -> Vec<f64> {
    let n = arms.len();
    let mut c = vec![0.0; projections.len() * n];
    for (row, terms) in c.chunks_exact_mut(n.max(1)).zip(projections) {
        for (cell, r) in row.iter_mut().zip(arms) {
            let r = r.as_ref();
            *cell = terms
                .iter()
                .map(|&(k, w)| r.get(k).copied().unwrap_or(0.0) * w)
                .sum();
        }
    }
    c
}

/// Every muscle's moment arms at the last pose they were computed for,
/// with the coordinates each muscle's path reads: a simulation that moves
/// one joint (an elbow curl) computes again only the muscles that cross
/// it, and a search over loads at one pose (the maximum torque) computes
/// each once.
///
/// A muscle's path and moment arms read the pose only through the frames
/// of the segments its path points, wrapping surfaces and side points sit
/// on, the axes of the coordinates that carry those segments, and the
/// values of the coordinates its moving or conditional points follow; a
/// frame depends only on the coordinates of the segment and its ancestors.
/// Those coordinates' values (`Pose::q`, couplings applied) are the key,
/// compared bit for bit.
#[derive(Debug, Clone)]
pub struct MomentArmCache {
    /// The model's muscle and coordinate counts (a cache of another
    /// model's shape is never used).
    shape: (usize, usize),
    /// Per muscle: the coordinates its path reads.
    reads: Vec<Vec<usize>>,
    /// Per muscle: those coordinates' values (bits) and the moment arms
    /// about every coordinate there.
    kept: Vec<Option<(Vec<u64>, Vec<f64>)>>,
}

impl MomentArmCache {
    /// An empty cache for `model`.
    pub fn new(model: &Model) -> Self {
        let reads = model
            .muscles
            .iter()
            .map(|m| coordinates_read(model, m))
            .collect();
        Self {
            shape: (model.muscles.len(), model.coordinates.len()),
            reads,
            kept: vec![None; model.muscles.len()],
        }
    }

    /// The coordinates muscle `i`'s path reads (sorted).
    pub fn reads(&self, muscle: usize) -> &[usize] {
        self.reads.get(muscle).map_or(&[], Vec::as_slice)
    }

    /// Every muscle's moment arms at `pose`, each computed again only when
    /// a coordinate it reads has moved; `false` (nothing kept) when the
    /// cache is not `model`'s shape.
    fn refresh(&mut self, model: &Model, pose: &Pose) -> bool {
        if self.shape != (model.muscles.len(), model.coordinates.len()) {
            return false;
        }
        for (muscle, (reads, slot)) in self.reads.iter().zip(&mut self.kept).enumerate() {
            refresh_slot(model, pose, muscle, reads, slot);
        }
        true
    }

    /// Every muscle's kept moment arms (empty for one never computed).
    fn all_arms(&self) -> Vec<&[f64]> {
        self.kept
            .iter()
            .map(|slot| slot.as_ref().map_or(&[][..], |(_, arms)| arms.as_slice()))
            .collect()
    }
}

/// Muscle `muscle`'s kept moment arms (`slot`) computed again when a
/// coordinate it reads (`reads`) has moved since.
fn refresh_slot(
    model: &Model,
    pose: &Pose,
    muscle: usize,
    reads: &[usize],
    slot: &mut Option<(Vec<u64>, Vec<f64>)>,
) {
    let same = slot.as_ref().is_some_and(|(key, _)| {
        key.len() == reads.len()
            && reads
                .iter()
                .zip(key)
                .all(|(&j, &bits)| pose.q.get(j).map(|v| v.to_bits()) == Some(bits))
    });
    if !same {
        // Into the slot's own vectors (a moving trial computes every
        // muscle again every step).
        let (key, arms) = slot.get_or_insert_with(Default::default);
        key.clear();
        key.extend(
            reads
                .iter()
                .map(|&j| pose.q.get(j).copied().unwrap_or(f64::NAN).to_bits()),
        );
        let path = resolve_path(model, pose, muscle);
        length_gradient_over(model, pose, &path, reads.iter().copied(), arms);
        for r in arms.iter_mut() {
            *r = -*r;
        }
    }
}

/// The coordinates a muscle's path reads: those carrying a segment its path
/// points, wraps or side points sit on (the segment's own and its
/// ancestors'), and those its moving and conditional points follow.
fn coordinates_read(model: &Model, muscle: &Muscle) -> Vec<usize> {
    let mut chain = Chain::default();
    let mut followed = Vec::new();
    for p in &muscle.path {
        chain.add(model, p.segment);
        if let Some(moving) = &p.moving {
            followed.extend(moving.components.iter().flatten().map(|(c, _)| *c));
        }
        if let Some(range) = &p.active {
            followed.push(range.coordinate);
        }
    }
    for w in &muscle.wraps {
        if let Some(object) = model.wraps.get(w.wrap) {
            chain.add(model, object.segment);
        }
        if let Some(side) = &w.side {
            chain.add(model, side.segment);
        }
    }
    let mut reads: Vec<usize> = model
        .coordinates
        .iter()
        .enumerate()
        .filter(|(_, c)| chain.carries(c.segment))
        .map(|(j, _)| j)
        .chain(followed)
        .collect();
    reads.sort_unstable();
    reads.dedup();
    reads
}
