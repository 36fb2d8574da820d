use glam::{DMat3, DQuat, DVec3};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

pub use super::function::{CubicSpline, ScalarFunction, SplineEnds, SplineError};

/// Index of the implicit `ground` segment: always 0, fixed in the world.
pub const GROUND: usize = 0;

/// A musculoskeletal model: an immutable description. Segment 0 is the
/// implicit `ground`; every other segment's parent has a smaller index, so a
/// forward pass over `segments` visits parents before children.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    pub name: String,
    pub description: String,
    /// Literature and data sources the model's numbers come from.
    pub sources: Vec<String>,
    /// Licence and attribution text that must travel with the model.
    pub license: Option<String>,
    /// File the model was read from, if any (for messages and relative paths).
    pub source_path: Option<PathBuf>,
    pub gravity_m_s2: DVec3,
    /// Which way is up in the model's world, a unit vector: against gravity
    /// for imported models, `up` in our files (default +Y). Cameras, grid and
    /// lights use it.
    pub up: DVec3,
    /// Which way the subject faces (anterior), a unit vector at right angles
    /// to `up` (default +X): the front camera looks at it.
    pub anterior: DVec3,
    pub reference: ReferenceInfo,
    pub segments: Vec<Segment>,
    pub coordinates: Vec<Coordinate>,
    pub nodes: Vec<Node>,
    pub muscles: Vec<Muscle>,
    /// Wrapping surfaces the muscles' paths refer to.
    pub wraps: Vec<WrapObject>,
    /// Loads used when no protocol is given (e.g. for the `render` colours).
    pub default_loads: Vec<NodeLoad>,
    /// The protocol the commands run on this model when no protocol flags
    /// say otherwise (`[default_protocol]` in our files).
    pub default_protocol: Option<DefaultProtocol>,
}

/// Which muscles hold a default protocol's load.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ResistSide {
    /// The flexors (a weight in the hand).
    Flexion,
    /// The extensors (pushing against a pad).
    Extension,
}

impl ResistSide {
    /// Lower-case name, as in the file and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ResistSide::Flexion => "flexion",
            ResistSide::Extension => "extension",
        }
    }
}

/// A model's own isometric protocol: what `simulate`, `render` and
/// `snapshot` use for the protocol flags not given.
#[derive(Debug, Clone, PartialEq)]
pub struct DefaultProtocol {
    /// Driven coordinate.
    pub coordinate: String,
    /// Load node; several joined by `+` share the load.
    pub node: String,
    /// Which muscles hold the load.
    pub resist: ResistSide,
    /// Held angle of the driven coordinate (degrees).
    pub angle_deg: f64,
    /// Load in percent of the maximum torque at the angle.
    pub load_percent: f64,
    /// Coordinates the rig supports.
    pub supported: Vec<String>,
    /// Duration (s).
    pub duration_s: f64,
    /// The study trial this protocol is (`--trial` name), if it is one:
    /// with no subject or protocol flag given, the commands run that trial
    /// (its subject included).
    pub trial: Option<String>,
}

/// The reference body the model's geometry and strengths describe.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReferenceInfo {
    pub height_m: f64,
    pub mass_kg: f64,
    /// Fraction of body mass that is neither muscle nor fat (R_other in E2).
    pub other_fraction: f64,
    /// Fat fraction of the reference body (R_fat in E2); from E4 when absent in the file.
    pub fat_fraction: f64,
}

/// Axis of a segment frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    X,
    Y,
    Z,
}

impl Axis {
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }
}

/// The subject measurement that drives a segment's length scale factor k_L.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LengthGroup {
    UpperArm,
    Forearm,
    Hand,
    Thorax,
    Thigh,
    Shank,
}

/// Kind of joint between a segment and its parent.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JointKind {
    Fixed,
    Revolute,
    Universal,
    Spherical,
    /// One translational DOF along its axis.
    Prismatic,
    /// Any sequence of rotations and translations (imported models: a MuJoCo
    /// body with several joints, an OpenSim CustomJoint).
    Custom,
}

impl JointKind {
    /// Number of degrees of freedom the kind implies. `Custom` joints have
    /// any number (at least one) and report 1 here; [`Joint::dof`] gives the
    /// joint's own count.
    pub fn dof(self) -> usize {
        match self {
            JointKind::Fixed => 0,
            JointKind::Revolute | JointKind::Prismatic | JointKind::Custom => 1,
            JointKind::Universal => 2,
            JointKind::Spherical => 3,
        }
    }
}

/// A joint: the child frame sits at `position_in_parent_m`, turned by the
/// fixed `orientation_in_parent`, then moved by each of `axes` in order: a
/// rotational coordinate turns the frame about the axis, a translational one
/// shifts it along the axis (each axis expressed in the frame left by the
/// steps before it).
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub kind: JointKind,
    pub position_in_parent_m: DVec3,
    pub orientation_in_parent: DQuat,
    /// (coordinate index, unit axis) per DOF, in order.
    pub axes: Vec<(usize, DVec3)>,
}

impl Joint {
    /// Degrees of freedom of this joint.
    pub fn dof(&self) -> usize {
        self.axes.len()
    }
}

/// Shape used to draw a segment's bone.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VisualShape {
    LongBone,
    Thorax,
    Pelvis,
    Vertebra,
    Scapula,
    Clavicle,
    Hand,
    Sphere,
    Mesh,
}

/// How to draw a segment; points are in the segment frame (metres).
#[derive(Debug, Clone, PartialEq)]
pub struct Visual {
    pub shape: VisualShape,
    pub start_m: Option<DVec3>,
    pub end_m: Option<DVec3>,
    pub radius_m: Option<f64>,
    /// For `mesh`: a mesh file, relative to the model file (imported models
    /// hold absolute paths).
    pub mesh: Option<PathBuf>,
    /// Placement of the mesh in the segment frame: a mesh vertex v is drawn
    /// at `mesh_position_m + mesh_rotation * (mesh_scale * v)`.
    pub mesh_position_m: DVec3,
    pub mesh_rotation: DQuat,
    pub mesh_scale: DVec3,
}

impl Visual {
    /// A procedural shape without mesh placement.
    pub fn shape(shape: VisualShape) -> Self {
        Visual {
            shape,
            start_m: None,
            end_m: None,
            radius_m: None,
            mesh: None,
            mesh_position_m: DVec3::ZERO,
            mesh_rotation: DQuat::IDENTITY,
            mesh_scale: DVec3::ONE,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    pub name: String,
    /// `None` only for ground.
    pub parent: Option<usize>,
    pub joint: Joint,
    pub mass_kg: f64,
    /// Centre of mass in the segment frame.
    pub com_m: DVec3,
    /// Inertia about the centre of mass, segment axes.
    pub inertia_kg_m2: DMat3,
    /// Reference length along `long_axis`, used for scaling.
    pub length_m: f64,
    pub long_axis: Axis,
    pub length_group: Option<LengthGroup>,
    pub visual: Option<Visual>,
    /// Further render geometry beyond `visual` (e.g. the thirteen vertebra
    /// and rib meshes of MyoTorso's torso body).
    pub more_visuals: Vec<Visual>,
}

/// How the muscles carry a coupled coordinate's load.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CouplingMode {
    /// A kinematic rhythm the motion follows (the trunk's lumbar rhythm):
    /// every coupled coordinate is still balanced by the muscles on its own,
    /// with partial moment arms.
    #[default]
    Driver,
    /// A constraint that carries load (MuJoCo joint equalities, OpenSim
    /// coupler constraints and joint functions): the coupled coordinate's
    /// generalized force is projected onto its driver, tau_driver +=
    /// tau_j dq_j/dq_driver, and the muscles balance the driver only.
    Constraint,
}

/// A coupling q = f(q_driver) making the coordinate a kinematic function of
/// another (e.g. a lumbar rhythm, a MuJoCo polynomial joint equality, an
/// OpenSim spline in a CustomJoint). Values in radians or metres.
#[derive(Debug, Clone, PartialEq)]
pub struct Coupling {
    pub driver: usize,
    pub function: ScalarFunction,
    pub mode: CouplingMode,
}

impl Coupling {
    /// A polynomial q = sum_k c_k * q_driver^k in driver mode.
    pub fn polynomial(driver: usize, coefficients: Vec<f64>) -> Self {
        Coupling {
            driver,
            function: ScalarFunction::Polynomial(coefficients),
            mode: CouplingMode::Driver,
        }
    }

    /// Value, first and second derivative with respect to the driver.
    pub fn eval(&self, x: f64) -> (f64, f64, f64) {
        self.function.eval(x)
    }
}

/// Whether a coordinate turns (radians) or slides (metres).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CoordinateKind {
    #[default]
    Rotational,
    Translational,
}

/// Slack when comparing a value with a coordinate's range (rad or m): a
/// range written in degrees and read back in radians differs by rounding.
pub const RANGE_SLACK: f64 = 1e-9;

#[derive(Debug, Clone, PartialEq)]
pub struct Coordinate {
    pub name: String,
    pub kind: CoordinateKind,
    /// Default value: radians, or metres for translational coordinates (the
    /// `_rad` names are kept for the common rotational case).
    pub default_rad: f64,
    pub range_rad: Option<(f64, f64)>,
    /// A locked coordinate is held by the joint: it stays at its value and its
    /// generalized force is a joint reaction, not balanced by muscles.
    pub locked: bool,
    pub coupling: Option<Coupling>,
    /// Segment whose joint this coordinate turns.
    pub segment: usize,
}

impl Coordinate {
    /// Whether muscles must balance this coordinate's generalized force.
    pub fn is_balanced(&self) -> bool {
        !self.locked
    }

    /// Value `v` (radians, or metres when translational) in the unit users
    /// type: degrees, or metres.
    pub fn display_value(&self, v: f64) -> f64 {
        match self.kind {
            CoordinateKind::Rotational => v.to_degrees(),
            CoordinateKind::Translational => v,
        }
    }

    fn unit(&self) -> &'static str {
        match self.kind {
            CoordinateKind::Rotational => "deg",
            CoordinateKind::Translational => "m",
        }
    }

    /// A note when `lo..=hi` (radians, or metres) leaves the coordinate's
    /// range. Values outside the range are used as given, as OpenSim's
    /// inverse dynamics and static optimisation use a motion beyond an
    /// unclamped coordinate's range (no limit force is added); the muscle
    /// paths and moment arms there are the model's geometry carried past the
    /// poses it was built for, so the user is told.
    pub fn range_note(&self, lo: f64, hi: f64) -> Option<String> {
        let (a, b) = self.range_rad?;
        if lo >= a - RANGE_SLACK && hi <= b + RANGE_SLACK {
            return None;
        }
        let u = self.unit();
        let (lo_u, hi_u) = (self.display_value(lo), self.display_value(hi));
        let reach = if (hi - lo).abs() < f64::EPSILON {
            format!("{lo_u:.4} {u}")
        } else {
            format!("{lo_u:.4} to {hi_u:.4} {u}")
        };
        Some(format!(
            "coordinate '{}' goes to {reach}, outside its range {:.4} to {:.4} {u}: used as given (as OpenSim's inverse dynamics does), with the muscle paths carried past the poses the model describes",
            self.name,
            self.display_value(a),
            self.display_value(b)
        ))
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    pub name: String,
    pub segment: usize,
    pub position_m: DVec3,
}

/// Side of the body a muscle element belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    Right,
    Left,
    #[default]
    Midline,
}

/// A coordinate interval during which a conditional path point is part of
/// the path (OpenSim `ConditionalPathPoint`), bounds in radians or metres.
#[derive(Debug, Clone, PartialEq)]
pub struct ActiveRange {
    pub coordinate: usize,
    pub min: f64,
    pub max: f64,
}

/// Components of a path point that move with a coordinate (OpenSim
/// `MovingPathPoint`): where given, component k of the point is
/// `function(q_coordinate)` instead of `position_m[k]`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MovingPoint {
    pub components: [Option<(usize, ScalarFunction)>; 3],
}

#[derive(Debug, Clone, PartialEq)]
pub struct PathPoint {
    pub segment: usize,
    pub position_m: DVec3,
    /// Only part of the path while a coordinate lies in a range.
    pub active: Option<ActiveRange>,
    /// Moves with coordinates in its segment's frame.
    pub moving: Option<MovingPoint>,
}

impl PathPoint {
    /// A point fixed in its segment.
    pub fn fixed(segment: usize, position_m: DVec3) -> Self {
        PathPoint {
            segment,
            position_m,
            active: None,
            moving: None,
        }
    }
}

/// Shape of a wrapping surface.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WrapShape {
    Sphere,
    /// An infinite cylinder about `axis` (MuJoCo's semantics); `length_m`
    /// is only drawn.
    Cylinder,
}

/// A surface muscles wrap over (MuJoCo wrapping geom, OpenSim WrapSphere /
/// WrapCylinder), fixed to a segment.
#[derive(Debug, Clone, PartialEq)]
pub struct WrapObject {
    pub name: String,
    pub segment: usize,
    pub shape: WrapShape,
    /// Centre in the segment frame.
    pub position_m: DVec3,
    /// Unit cylinder axis in the segment frame (spheres ignore it).
    pub axis: DVec3,
    pub radius_m: f64,
    /// Length of a cylinder, for drawing only.
    pub length_m: Option<f64>,
}

/// A point choosing the side a muscle passes a wrap on (MuJoCo `sidesite`).
#[derive(Debug, Clone, PartialEq)]
pub struct SidePoint {
    pub segment: usize,
    pub position_m: DVec3,
}

/// A wrap between path points `after_point` and `after_point + 1` (the
/// nearest active points around that gap when conditional points drop out).
#[derive(Debug, Clone, PartialEq)]
pub struct PathWrap {
    pub after_point: usize,
    /// Index into `Model::wraps`.
    pub wrap: usize,
    pub side: Option<SidePoint>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Muscle {
    pub name: String,
    pub side: Side,
    /// Region tag for recruitment analysis (e.g. `arm_flexor`, `lower_back`).
    pub region: String,
    /// Joint whose endurance-time model applies (e.g. `elbow`, `trunk`).
    pub endurance_joint: Option<String>,
    /// Isometric strength at optimal length, F0 [N], after any scaling.
    pub strength_n: f64,
    /// Per-muscle override of the study fatigue rate a [% per s per % load].
    pub fatigue_rate_per_percent: Option<f64>,
    /// Lowest activation the muscle keeps, in [0, 1) (OpenSim's
    /// `minimum_activation`, a MuJoCo muscle's `ctrlrange` lower end); 0 for
    /// none. The recruitment keeps its activity `f / F_cem` at or above it
    /// (`RecruitmentOptions::min_activation`).
    pub min_activation: f64,
    /// Origin first, insertion last.
    pub path: Vec<PathPoint>,
    /// Wrapping surfaces between path points, sorted by `after_point`, at
    /// most one per gap.
    pub wraps: Vec<PathWrap>,
}

/// Frame in which a node load's vectors are given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LoadFrame {
    #[default]
    Global,
    Local,
}

/// An external force (and torque) applied at a node.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeLoad {
    pub node: usize,
    pub force_n: DVec3,
    pub torque_n_m: DVec3,
    pub frame: LoadFrame,
}

impl Model {
    /// Each muscle's minimum activation, in muscle order.
    pub fn min_activations(&self) -> Vec<f64> {
        self.muscles.iter().map(|m| m.min_activation).collect()
    }

    /// Whether any muscle has a minimum activation above 0.
    pub fn has_min_activations(&self) -> bool {
        self.muscles.iter().any(|m| m.min_activation > 0.0)
    }

    pub fn segment_index(&self, name: &str) -> Option<usize> {
        self.segments.iter().position(|s| s.name == name)
    }
    pub fn coordinate_index(&self, name: &str) -> Option<usize> {
        self.coordinates.iter().position(|c| c.name == name)
    }
    pub fn node_index(&self, name: &str) -> Option<usize> {
        self.nodes.iter().position(|n| n.name == name)
    }
    pub fn muscle_index(&self, name: &str) -> Option<usize> {
        self.muscles.iter().position(|m| m.name == name)
    }

    /// Coordinate values (radians) at their defaults, couplings applied.
    pub fn default_coordinates(&self) -> Vec<f64> {
        let mut q: Vec<f64> = self.coordinates.iter().map(|c| c.default_rad).collect();
        self.apply_couplings(&mut q, None, None);
        q
    }

    /// Overwrite coupled coordinates (and their rates, when given) from their drivers.
    pub fn apply_couplings(&self, q: &mut [f64], qd: Option<&mut [f64]>, qdd: Option<&mut [f64]>) {
        let mut qd = qd;
        let mut qdd = qdd;
        for (i, c) in self.coordinates.iter().enumerate() {
            let Some(coupling) = &c.coupling else {
                continue;
            };
            let (Some(&x), true) = (q.get(coupling.driver), i < q.len()) else {
                continue;
            };
            let (v, d1, d2) = coupling.eval(x);
            q[i] = v;
            if let Some(qd) = qd.as_deref_mut() {
                let xd = qd.get(coupling.driver).copied().unwrap_or(0.0);
                if let Some(qdd) = qdd.as_deref_mut() {
                    let xdd = qdd.get(coupling.driver).copied().unwrap_or(0.0);
                    if let Some(slot) = qdd.get_mut(i) {
                        *slot = d2 * xd * xd + d1 * xdd;
                    }
                }
                if let Some(slot) = qd.get_mut(i) {
                    *slot = d1 * xd;
                }
            }
        }
    }

    /// Indices of the coordinates muscles must balance: every unlocked
    /// coordinate except those coupled in [`CouplingMode::Constraint`] mode,
    /// whose load their driver's row carries (see [`Model::row_projection`]).
    pub fn balanced_coordinates(&self) -> Vec<usize> {
        (0..self.coordinates.len())
            .filter(|&i| {
                let c = &self.coordinates[i];
                c.is_balanced()
                    && !matches!(&c.coupling, Some(k) if k.mode == CouplingMode::Constraint)
            })
            .collect()
    }

    /// Coordinates that are neither locked nor coupled: the model's degrees
    /// of freedom.
    pub fn independent_coordinates(&self) -> Vec<usize> {
        (0..self.coordinates.len())
            .filter(|&i| !self.coordinates[i].locked && self.coordinates[i].coupling.is_none())
            .collect()
    }

    /// How the generalized forces and moment arms of the coordinates combine
    /// into the equilibrium row of coordinate `row` at coordinates `q`:
    /// (coordinate, weight) pairs, the row itself with weight 1 and every
    /// unlocked coordinate coupled to it in constraint mode with weight
    /// dq_j/dq_row (tau_row = J^T tau).
    pub fn row_projection(&self, row: usize, q: &[f64]) -> Vec<(usize, f64)> {
        let mut out = vec![(row, 1.0)];
        let x = q.get(row).copied().unwrap_or(0.0);
        for (j, c) in self.coordinates.iter().enumerate() {
            if let Some(k) = &c.coupling {
                if k.driver == row && k.mode == CouplingMode::Constraint && !c.locked {
                    out.push((j, k.eval(x).1));
                }
            }
        }
        out
    }

    /// Derivatives dq_j/dq_ind of every coordinate j with respect to the
    /// independent coordinate `ind` at `q` (1 for itself, the coupling slope
    /// for coordinates it drives, in any mode; 0 otherwise).
    pub fn coordinate_sensitivities(&self, ind: usize, q: &[f64]) -> Vec<(usize, f64)> {
        let mut out = vec![(ind, 1.0)];
        let x = q.get(ind).copied().unwrap_or(0.0);
        for (j, c) in self.coordinates.iter().enumerate() {
            if let Some(k) = &c.coupling {
                if k.driver == ind && !c.locked {
                    out.push((j, k.eval(x).1));
                }
            }
        }
        out
    }

    /// Distinct region tags, in first-appearance order.
    pub fn regions(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for m in &self.muscles {
            if !out.contains(&m.region) {
                out.push(m.region.clone());
            }
        }
        out
    }

    /// Turn `(NAME, DEG)` pairs into a full coordinate vector (radians),
    /// starting from the defaults. Translational coordinates take their value
    /// in metres. Naming a coupled coordinate is an error (its driver sets it).
    /// Notes for the coordinates of pose `q` (radians, or metres) that lie
    /// outside their ranges ([`Coordinate::range_note`]).
    pub fn range_notes(&self, q: &[f64]) -> Vec<String> {
        self.coordinates
            .iter()
            .zip(q)
            .filter_map(|(c, v)| c.range_note(*v, *v))
            .collect()
    }

    /// Notes for `extents` (`(coordinate, lowest, highest)` in the model's
    /// units, radians or metres, as
    /// [`crate::protocol::Protocol::coordinate_extents`] gives them) that
    /// leave a coordinate's range; names the model lacks are left to the
    /// caller's own check.
    pub fn extent_notes(&self, extents: &[(String, f64, f64)]) -> Vec<String> {
        extents
            .iter()
            .filter_map(|(name, lo, hi)| {
                self.coordinates[self.coordinate_index(name)?].range_note(*lo, *hi)
            })
            .collect()
    }

    pub fn pose_from_degrees(&self, spec: &[(String, f64)]) -> Result<Vec<f64>, super::ModelError> {
        let mut q: Vec<f64> = self.coordinates.iter().map(|c| c.default_rad).collect();
        for (name, deg) in spec {
            let i = self
                .coordinate_index(name)
                .ok_or_else(|| super::ModelError::UnknownName {
                    kind: "coordinate",
                    name: name.clone(),
                    model: self.name.clone(),
                })?;
            if let Some(k) = &self.coordinates[i].coupling {
                return Err(super::ModelError::CoupledCoordinate {
                    coordinate: name.clone(),
                    driver: self
                        .coordinates
                        .get(k.driver)
                        .map_or_else(String::new, |d| d.name.clone()),
                    model: self.name.clone(),
                });
            }
            let limit = crate::protocol::MAX_ABS_ANGLE_DEG;
            if !deg.is_finite() {
                return Err(super::ModelError::PoseValue {
                    coordinate: name.clone(),
                    model: self.name.clone(),
                    message: format!("{deg} is not a finite value"),
                });
            }
            if self.coordinates[i].kind == CoordinateKind::Rotational && deg.abs() > limit {
                return Err(super::ModelError::PoseValue {
                    coordinate: name.clone(),
                    model: self.name.clone(),
                    message: format!(
                        "{deg} deg is more than a full turn (angles must lie within +-{limit} deg)"
                    ),
                });
            }
            q[i] = match self.coordinates[i].kind {
                CoordinateKind::Rotational => deg.to_radians(),
                CoordinateKind::Translational => *deg,
            };
        }
        self.apply_couplings(&mut q, None, None);
        Ok(q)
    }
}
