//! Turning a protocol's load demand into forces at its load nodes: each
//! node's force is normal to the segment (in the plane of the driven
//! coordinate's rotation), pointing so that the `resist` muscle group must
//! hold it. A protocol may name several nodes (a pad pressing on both
//! scapulae): they share the force equally.

use super::error::SimError;
use crate::model::{LoadFrame, Model, NodeLoad, Pose};
use crate::protocol::ResistDirection;
use glam::DVec3;

/// Where one share of the protocol load acts, at one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadPoint {
    pub node: usize,
    /// Unit force direction in world axes.
    pub direction: DVec3,
    /// External torque about the coordinate per newton at this node (m);
    /// its sign is that of the external moment (negative for
    /// flexion-resisted loads).
    pub lever_m: f64,
}

/// Geometry of the protocol load at one pose.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadGeometry {
    pub coordinate: usize,
    /// The load nodes, each taking an equal share of the force.
    pub points: Vec<LoadPoint>,
    /// External torque about the coordinate per newton of the whole force
    /// (m): the mean of the points' levers.
    pub lever_m: f64,
}

impl LoadGeometry {
    pub fn new(
        model: &Model,
        pose: &Pose,
        coordinate: usize,
        nodes: &[usize],
        resist: ResistDirection,
    ) -> Result<Self, SimError> {
        if nodes.is_empty() {
            return Err(SimError::NoLoadNode);
        }
        let axis = pose.coordinate_axis_world[coordinate];
        let origin = pose.coordinate_origin_world[coordinate];
        let mut points = Vec::with_capacity(nodes.len());
        for &node in nodes {
            let n = &model.nodes[node];
            let at = pose.point_world(n.segment, n.position_m);
            let radial = at - origin;
            let radial = radial - axis * axis.dot(radial);
            if radial.length() < 1e-6 {
                return Err(SimError::NodeOnAxis {
                    node: n.name.clone(),
                    coordinate: model.coordinates[coordinate].name.clone(),
                });
            }
            let tangent = axis.cross(radial).normalize();
            let direction = match resist {
                // The load pushes the coordinate down, flexors hold it.
                ResistDirection::Flexion => -tangent,
                ResistDirection::Extension => tangent,
            };
            let lever_m = radial.cross(direction).dot(axis);
            points.push(LoadPoint {
                node,
                direction,
                lever_m,
            });
        }
        let lever_m = points.iter().map(|p| p.lever_m).sum::<f64>() / points.len() as f64;
        Ok(LoadGeometry {
            coordinate,
            points,
            lever_m,
        })
    }

    /// The node loads whose external torque about the coordinate has
    /// magnitude `torque_n_m`.
    pub fn load_for_torque(&self, torque_n_m: f64) -> Vec<NodeLoad> {
        self.load_for_force(torque_n_m / self.lever_m.abs())
    }

    /// The node loads of a whole force `force_n`, shared equally.
    pub fn load_for_force(&self, force_n: f64) -> Vec<NodeLoad> {
        let share = force_n / self.points.len() as f64;
        self.points
            .iter()
            .map(|p| NodeLoad {
                node: p.node,
                force_n: p.direction * share,
                torque_n_m: DVec3::ZERO,
                frame: LoadFrame::Global,
            })
            .collect()
    }
}
