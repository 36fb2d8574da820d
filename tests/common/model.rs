//! Lookups shared by the built-in model tests: coordinates, poses, muscle
//! elements and nodes by name, failing the test with the missing name.

use glam::DVec3;
use myofatigue::model::{Model, Pose};

/// Index of coordinate `name`.
pub fn coord(model: &Model, name: &str) -> usize {
    model
        .coordinate_index(name)
        .unwrap_or_else(|| panic!("coordinate {name} missing"))
}

/// The model's default pose with the named coordinates set (degrees) and
/// the couplings applied.
pub fn pose_deg(model: &Model, spec: &[(&str, f64)]) -> Vec<f64> {
    let spec: Vec<(String, f64)> = spec.iter().map(|(n, d)| (n.to_string(), *d)).collect();
    model.pose_from_degrees(&spec).expect("valid pose")
}

/// Indices of the muscle elements whose names start with `prefix`.
pub fn muscles_starting_with(model: &Model, prefix: &str) -> Vec<usize> {
    (0..model.muscles.len())
        .filter(|&i| model.muscles[i].name.starts_with(prefix))
        .collect()
}

/// World position of node `name` in `pose`.
pub fn node_world(model: &Model, pose: &Pose, name: &str) -> DVec3 {
    let n = &model.nodes[model
        .node_index(name)
        .unwrap_or_else(|| panic!("node {name} missing"))];
    pose.point_world(n.segment, n.position_m)
}
