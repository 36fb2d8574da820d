//! A pose: every segment's world placement and every coordinate's axis at
//! one set of coordinate values (forward kinematics). Paths and moment arms
//! ([`super::kinematics`], [`super::path`]) are built on it.

use super::error::ModelError;
use super::types::*;
use glam::{DAffine3, DQuat, DVec3};

/// World placement of every segment and every coordinate's axis at one set
/// of coordinate values.
#[derive(Debug, Clone, PartialEq)]
pub struct Pose {
    /// Coordinate values (radians or metres) the pose was built from,
    /// couplings applied.
    pub q: Vec<f64>,
    pub world_from_segment: Vec<DAffine3>,
    /// Unit axis of each coordinate (rotation axis or sliding direction), in
    /// world axes.
    pub coordinate_axis_world: Vec<DVec3>,
    /// Point each rotational coordinate turns about, in the world.
    pub coordinate_origin_world: Vec<DVec3>,
}

impl Pose {
    /// Forward kinematics. `q` holds every coordinate; coupled coordinates
    /// are recomputed from their drivers.
    pub fn new(model: &Model, q: &[f64]) -> Result<Pose, ModelError> {
        if q.len() != model.coordinates.len() {
            return Err(ModelError::CoordinateCount {
                model: model.name.clone(),
                expected: model.coordinates.len(),
                got: q.len(),
            });
        }
        let mut q = q.to_vec();
        model.apply_couplings(&mut q, None, None);
        let n = model.segments.len();
        let mut world_from_segment = vec![DAffine3::IDENTITY; n];
        let mut axis_world = vec![DVec3::Z; model.coordinates.len()];
        let mut origin_world = vec![DVec3::ZERO; model.coordinates.len()];
        for (i, seg) in model.segments.iter().enumerate() {
            let Some(p) = seg.parent else { continue };
            let parent = world_from_segment[p];
            let mut origin = parent.transform_point3(seg.joint.position_in_parent_m);
            let mut rot = DQuat::from_mat3(&parent.matrix3) * seg.joint.orientation_in_parent;
            for &(c, axis) in &seg.joint.axes {
                let world_axis = (rot * axis).normalize();
                axis_world[c] = world_axis;
                origin_world[c] = origin;
                match model.coordinates[c].kind {
                    CoordinateKind::Rotational => rot *= DQuat::from_axis_angle(axis, q[c]),
                    CoordinateKind::Translational => origin += world_axis * q[c],
                }
            }
            world_from_segment[i] = DAffine3::from_rotation_translation(rot.normalize(), origin);
        }
        Ok(Pose {
            q,
            world_from_segment,
            coordinate_axis_world: axis_world,
            coordinate_origin_world: origin_world,
        })
    }

    pub fn point_world(&self, segment: usize, point_in_segment_m: DVec3) -> DVec3 {
        self.world_from_segment[segment].transform_point3(point_in_segment_m)
    }
}
