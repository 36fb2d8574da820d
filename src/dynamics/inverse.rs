//! Recursive Newton-Euler inverse dynamics on the segment tree.

use crate::model::{CoordinateKind, LoadFrame, Model, ModelError, NodeLoad, Pose};
use glam::{DMat3, DVec3};

/// Coordinates with their first and second time derivatives (rad, rad/s,
/// rad/s^2), one entry per model coordinate.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionState {
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
}

impl MotionState {
    /// At rest at `q`.
    pub fn at_rest(q: Vec<f64>) -> Self {
        let n = q.len();
        MotionState {
            q,
            qd: vec![0.0; n],
            qdd: vec![0.0; n],
        }
    }
}

/// Generalized forces tau (N m per coordinate) that the muscles and joint
/// reactions must supply so the model follows the motion under gravity and
/// the external loads: tau_j = axis_j . n_j, with n_j the moment transmitted
/// across the joint of coordinate j.
pub fn inverse_dynamics(
    model: &Model,
    state: &MotionState,
    loads: &[NodeLoad],
) -> Result<(Vec<f64>, Pose), ModelError> {
    let nc = model.coordinates.len();
    for v in [&state.qd, &state.qdd] {
        if v.len() != nc {
            return Err(ModelError::CoordinateCount {
                model: model.name.clone(),
                expected: nc,
                got: v.len(),
            });
        }
    }
    let mut q = state.q.clone();
    let mut qd = state.qd.clone();
    let mut qdd = state.qdd.clone();
    model.apply_couplings(&mut q, Some(&mut qd), Some(&mut qdd));
    let pose = Pose::new(model, &q)?;
    let n = model.segments.len();

    // Forward pass: angular velocity/acceleration and origin acceleration in
    // world axes, stepping through each joint's axes in order (a rotation
    // turns about the current origin, a translation moves it). Gravity
    // enters as an upward acceleration of the base.
    let mut omega = vec![DVec3::ZERO; n];
    let mut alpha = vec![DVec3::ZERO; n];
    let mut acc_origin = vec![DVec3::ZERO; n];
    acc_origin[0] = -model.gravity_m_s2;
    let origin = |i: usize| pose.world_from_segment[i].translation;
    for (i, seg) in model.segments.iter().enumerate() {
        let Some(p) = seg.parent else { continue };
        let start = pose.world_from_segment[p].transform_point3(seg.joint.position_in_parent_m);
        let d = start - origin(p);
        let mut acc = acc_origin[p] + alpha[p].cross(d) + omega[p].cross(omega[p].cross(d));
        let mut w = omega[p];
        let mut a = alpha[p];
        for &(c, _) in &seg.joint.axes {
            let axis = pose.coordinate_axis_world[c];
            match model.coordinates[c].kind {
                CoordinateKind::Rotational => {
                    a += axis * qdd[c] + w.cross(axis * qd[c]);
                    w += axis * qd[c];
                }
                CoordinateKind::Translational => {
                    let shift = axis * q[c];
                    acc += a.cross(shift)
                        + w.cross(w.cross(shift))
                        + 2.0 * w.cross(axis * qd[c])
                        + axis * qdd[c];
                }
            }
        }
        omega[i] = w;
        alpha[i] = a;
        acc_origin[i] = acc;
    }

    // External loads on each segment: force at a world point, plus torque.
    let mut ext_force = vec![DVec3::ZERO; n];
    let mut ext_moment_about_origin = vec![DVec3::ZERO; n];
    for load in loads {
        let node = model
            .nodes
            .get(load.node)
            .ok_or_else(|| ModelError::UnknownName {
                kind: "node",
                name: format!("#{}", load.node),
                model: model.name.clone(),
            })?;
        let s = node.segment;
        let rot = pose.world_from_segment[s].matrix3;
        let (f, t) = match load.frame {
            LoadFrame::Global => (load.force_n, load.torque_n_m),
            LoadFrame::Local => (rot * load.force_n, rot * load.torque_n_m),
        };
        let at = pose.point_world(s, node.position_m);
        ext_force[s] += f;
        ext_moment_about_origin[s] += (at - origin(s)).cross(f) + t;
    }

    // Backward pass: force and moment (about the segment origin = joint
    // centre) the parent exerts on each subtree.
    let mut force = vec![DVec3::ZERO; n];
    let mut moment = vec![DVec3::ZERO; n];
    for i in (1..n).rev() {
        let seg = &model.segments[i];
        let rot: DMat3 = pose.world_from_segment[i].matrix3;
        let c = rot * seg.com_m;
        let a_com = acc_origin[i] + alpha[i].cross(c) + omega[i].cross(omega[i].cross(c));
        let inertia_world = rot * seg.inertia_kg_m2 * rot.transpose();
        let f_inertial = a_com * seg.mass_kg;
        let n_inertial = inertia_world * alpha[i] + omega[i].cross(inertia_world * omega[i]);
        force[i] += f_inertial - ext_force[i];
        moment[i] += n_inertial + c.cross(f_inertial) - ext_moment_about_origin[i];
        if let Some(p) = seg.parent {
            if p != 0 {
                let d = origin(i) - origin(p);
                let (fi, mi) = (force[i], moment[i]);
                force[p] += fi;
                moment[p] += mi + d.cross(fi);
            }
        }
    }
    // Generalized force of each DOF: the transmitted moment about the DOF's
    // own origin along a rotation axis, the transmitted force along a
    // sliding axis.
    let mut tau = vec![0.0; nc];
    for (i, seg) in model.segments.iter().enumerate().skip(1) {
        for &(c, _) in &seg.joint.axes {
            let axis = pose.coordinate_axis_world[c];
            tau[c] = match model.coordinates[c].kind {
                CoordinateKind::Rotational => {
                    let lever = origin(i) - pose.coordinate_origin_world[c];
                    axis.dot(moment[i] + lever.cross(force[i]))
                }
                CoordinateKind::Translational => axis.dot(force[i]),
            };
        }
    }
    Ok((tau, pose))
}
