//! The model file as serde reads it: raw tables with their byte spans, before
//! any name is resolved or any number checked (that is the validation's job,
//! in the sibling modules).

use crate::model::types::*;
use serde::Deserialize;
use std::path::PathBuf;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawModel {
    pub format_version: Spanned<u32>,
    pub name: String,
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    pub sources: Vec<String>,
    #[serde(default)]
    pub license: Option<String>,
    #[serde(default = "default_gravity")]
    pub gravity_m_s2: Spanned<[f64; 3]>,
    /// Default mode of the couplings that do not name one.
    #[serde(default)]
    pub coupling_mode: CouplingMode,
    #[serde(default)]
    pub reference: Option<Spanned<RawReference>>,
    #[serde(default)]
    pub coordinates: Vec<Spanned<RawCoordinate>>,
    #[serde(default)]
    pub segments: Vec<Spanned<RawSegment>>,
    #[serde(default)]
    pub nodes: Vec<Spanned<RawNode>>,
    #[serde(default)]
    pub wraps: Vec<Spanned<RawWrap>>,
    #[serde(default)]
    pub muscles: Vec<Spanned<RawMuscle>>,
    #[serde(default)]
    pub default_loads: Vec<Spanned<RawLoad>>,
    /// Up in the model's world (default +Y).
    #[serde(default)]
    pub up: Option<Spanned<[f64; 3]>>,
    /// The direction the subject faces (default +X).
    #[serde(default)]
    pub anterior: Option<Spanned<[f64; 3]>>,
    #[serde(default)]
    pub default_protocol: Option<Spanned<RawDefaultProtocol>>,
}

fn default_gravity() -> Spanned<[f64; 3]> {
    Spanned::new(0..0, [0.0, -9.80665, 0.0])
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawReference {
    pub height_m: f64,
    pub mass_kg: f64,
    #[serde(default)]
    pub other_fraction: Option<f64>,
    #[serde(default)]
    pub fat_fraction: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawCoordinate {
    pub name: String,
    #[serde(default)]
    pub kind: CoordinateKind,
    #[serde(default)]
    pub default_deg: Option<f64>,
    #[serde(default)]
    pub range_deg: Option<[f64; 2]>,
    /// Translational coordinates: default and range in metres.
    #[serde(default)]
    pub default_m: Option<f64>,
    #[serde(default)]
    pub range_m: Option<[f64; 2]>,
    #[serde(default)]
    pub locked: bool,
    #[serde(default)]
    pub coupling: Option<RawCoupling>,
}

/// Knots of a spline or piecewise-linear function.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawKnots {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// Spline end conditions: `natural` (default) or `fmm` (OpenSim SimmSpline).
    #[serde(default)]
    pub ends: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawCoupling {
    pub driver: String,
    /// Coefficients c0, c1, ... of q = sum c_k q_driver^k (radians or metres).
    #[serde(default)]
    pub polynomial: Option<Vec<f64>>,
    #[serde(default)]
    pub spline: Option<RawKnots>,
    #[serde(default)]
    pub piecewise_linear: Option<RawKnots>,
    #[serde(default)]
    pub mode: Option<CouplingMode>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSegment {
    pub name: String,
    pub parent: String,
    pub joint: RawJoint,
    pub mass_kg: f64,
    #[serde(default)]
    pub com_m: [f64; 3],
    /// Ixx, Iyy, Izz, Ixy, Ixz, Iyz about the centre of mass.
    pub inertia_kg_m2: [f64; 6],
    pub length_m: f64,
    pub long_axis: Axis,
    #[serde(default)]
    pub length_group: Option<LengthGroup>,
    #[serde(default)]
    pub visual: Option<RawVisual>,
    #[serde(default)]
    pub more_visuals: Vec<RawVisual>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawJoint {
    #[serde(rename = "type")]
    pub kind: JointKind,
    #[serde(default)]
    pub position_in_parent_m: [f64; 3],
    /// Fixed X-Y-Z rotation (degrees) from the parent frame to the joint frame.
    #[serde(default)]
    pub orientation_in_parent_deg: Option<[f64; 3]>,
    /// The same rotation as a unit quaternion [w, x, y, z].
    #[serde(default)]
    pub orientation_in_parent_quat: Option<[f64; 4]>,
    #[serde(default)]
    pub coordinates: Vec<String>,
    #[serde(default)]
    pub axes: Vec<[f64; 3]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawVisual {
    pub shape: VisualShape,
    #[serde(default)]
    pub start_m: Option<[f64; 3]>,
    #[serde(default)]
    pub end_m: Option<[f64; 3]>,
    #[serde(default)]
    pub radius_m: Option<f64>,
    #[serde(default)]
    pub mesh: Option<PathBuf>,
    #[serde(default)]
    pub mesh_position_m: Option<[f64; 3]>,
    /// Mesh rotation as a unit quaternion [w, x, y, z].
    #[serde(default)]
    pub mesh_quat: Option<[f64; 4]>,
    #[serde(default)]
    pub mesh_scale: Option<[f64; 3]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawNode {
    pub name: String,
    pub segment: String,
    pub position_m: [f64; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawWrap {
    pub name: String,
    pub segment: String,
    pub shape: WrapShape,
    #[serde(default)]
    pub position_m: [f64; 3],
    /// Cylinder axis in the segment frame.
    #[serde(default)]
    pub axis: Option<[f64; 3]>,
    /// Alternative to `axis`: X-Y-Z rotation (degrees) of the wrap frame;
    /// the cylinder axis is its z axis.
    #[serde(default)]
    pub orientation_deg: Option<[f64; 3]>,
    pub radius_m: f64,
    #[serde(default)]
    pub length_m: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawMuscle {
    pub name: String,
    #[serde(default)]
    pub side: Side,
    pub region: String,
    #[serde(default)]
    pub endurance_joint: Option<String>,
    #[serde(default)]
    pub f0_n: Option<f64>,
    #[serde(default)]
    pub pcsa_cm2: Option<f64>,
    #[serde(default)]
    pub specific_tension_n_cm2: Option<f64>,
    #[serde(default)]
    pub strength_scale: Option<f64>,
    #[serde(default)]
    pub fatigue_rate_per_percent: Option<f64>,
    #[serde(default)]
    pub min_activation: Option<f64>,
    pub path: Vec<RawPathPoint>,
}

/// One entry of a muscle path: a point (`segment`, `position_m`) or a wrap
/// (`wrap`, optional side point `side_m` on `side_segment`).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawPathPoint {
    #[serde(default)]
    pub segment: Option<String>,
    #[serde(default)]
    pub position_m: Option<[f64; 3]>,
    #[serde(default)]
    pub active: Option<RawActive>,
    #[serde(default)]
    pub moving: Option<RawMoving>,
    #[serde(default)]
    pub wrap: Option<String>,
    #[serde(default)]
    pub side_segment: Option<String>,
    #[serde(default)]
    pub side_m: Option<[f64; 3]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawActive {
    pub coordinate: String,
    #[serde(default)]
    pub range_deg: Option<[f64; 2]>,
    #[serde(default)]
    pub range_m: Option<[f64; 2]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawMoving {
    #[serde(default)]
    pub x: Option<RawMovingComponent>,
    #[serde(default)]
    pub y: Option<RawMovingComponent>,
    #[serde(default)]
    pub z: Option<RawMovingComponent>,
}

/// Repeats `RawCoupling`'s function keys rather than sharing a flattened
/// struct: serde cannot combine `flatten` with `deny_unknown_fields`, and
/// a misspelt key must stay an error naming its line.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawMovingComponent {
    pub coordinate: String,
    #[serde(default)]
    pub polynomial: Option<Vec<f64>>,
    #[serde(default)]
    pub spline: Option<RawKnots>,
    #[serde(default)]
    pub piecewise_linear: Option<RawKnots>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawLoad {
    pub node: String,
    #[serde(default)]
    pub force_n: [f64; 3],
    #[serde(default)]
    pub torque_n_m: [f64; 3],
    #[serde(default)]
    pub frame: LoadFrame,
}

/// `[default_protocol]` as written in the file.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawDefaultProtocol {
    pub coordinate: String,
    pub node: String,
    pub resist: ResistSide,
    pub angle_deg: f64,
    #[serde(default = "default_load_percent")]
    pub load_percent: f64,
    #[serde(default)]
    pub supported: Vec<String>,
    pub duration_s: f64,
    #[serde(default)]
    pub trial: Option<String>,
}

/// Load of a default protocol that names none (percent): the study's.
fn default_load_percent() -> f64 {
    50.0
}
