//! Reading the model file format (TOML, documented in `assets/models/README.md`).
//!
//! Parsing is two-stage: serde reads the raw tables (with their byte spans so
//! every message can name a line), then validation (`file_segments`,
//! `file_muscles`) resolves names into indices and checks everything a solver
//! would otherwise trip over.

use super::error::ModelError;
use super::file_muscles::{validate_loads, validate_muscles, validate_nodes, validate_wraps};
use super::file_segments::{validate_coordinates, validate_reference, validate_segments};
use super::types::*;
use glam::DVec3;
use serde::Deserialize;
use std::path::{Path, PathBuf};
use toml::Spanned;

/// Highest format version this build reads. Version 2 added wraps,
/// translational coordinates, custom joints, coupling modes and functions,
/// conditional and moving path points and mesh placement; version 1 files
/// read unchanged.
pub const FORMAT_VERSION: u32 = 2;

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
    pub default_protocol: Option<Spanned<super::file_protocol::RawDefaultProtocol>>,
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

/// 1-based line of byte `offset` in `text` (clamped to its end); counts
/// bytes, so an offset inside a multi-byte character cannot panic.
pub(crate) fn line_at(text: &str, offset: usize) -> usize {
    let end = offset.min(text.len());
    text.as_bytes()[..end]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// Read and validate a model file.
pub fn load_model_file(path: &Path) -> Result<Model, ModelError> {
    let text = crate::input::read_text(path).map_err(|source| ModelError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut model = parse_model(&text, &path.display().to_string())?;
    model.source_path = Some(path.to_path_buf());
    Ok(model)
}

/// Parse and validate model text; `file` names the source in messages.
pub fn parse_model(text: &str, file: &str) -> Result<Model, ModelError> {
    let ctx = Ctx { text, file };
    let raw: RawModel = toml::from_str(text).map_err(|e| ModelError::Syntax {
        file: file.to_string(),
        line: e.span().map(|s| ctx.line(s.start)).unwrap_or(1),
        message: e.message().trim().to_string(),
    })?;
    validate(raw, &ctx)
}

pub(super) struct Ctx<'a> {
    pub text: &'a str,
    pub file: &'a str,
}

impl Ctx<'_> {
    pub fn line(&self, offset: usize) -> usize {
        line_at(self.text, offset)
    }
    pub fn err(
        &self,
        span: &std::ops::Range<usize>,
        item: String,
        message: impl Into<String>,
    ) -> ModelError {
        ModelError::Invalid {
            file: self.file.to_string(),
            line: self.line(span.start),
            item,
            message: message.into(),
        }
    }
}

pub(super) fn finite3(v: [f64; 3]) -> Option<DVec3> {
    v.iter()
        .all(|x| x.is_finite())
        .then(|| DVec3::from_array(v))
}

/// `v` scaled to unit length; a vector already of unit length (as written
/// by [`super::model_to_toml`]) is kept bit for bit so files round-trip.
pub(super) fn unit(v: DVec3) -> DVec3 {
    if (v.length() - 1.0).abs() < 1e-14 {
        v
    } else {
        v.normalize()
    }
}

/// A function from the mutually exclusive `polynomial`, `spline` and
/// `piecewise_linear` keys.
pub(super) fn function_from(
    polynomial: &Option<Vec<f64>>,
    spline: &Option<RawKnots>,
    piecewise: &Option<RawKnots>,
) -> Result<ScalarFunction, String> {
    match (polynomial, spline, piecewise) {
        (Some(c), None, None) => {
            let f = ScalarFunction::Polynomial(c.clone());
            if f.is_valid() {
                Ok(f)
            } else {
                Err("polynomial needs at least one finite coefficient".into())
            }
        }
        (None, Some(k), None) => {
            let ends = match k.ends.as_deref() {
                None | Some("natural") => SplineEnds::Natural,
                Some("fmm") => SplineEnds::Fmm,
                Some(other) => {
                    return Err(format!("unknown spline ends '{other}' (natural or fmm)"))
                }
            };
            CubicSpline::new(k.x.clone(), k.y.clone(), ends)
                .map(ScalarFunction::Spline)
                .map_err(|e| format!("spline: {e}"))
        }
        (None, None, Some(k)) => {
            if k.ends.is_some() {
                return Err("piecewise_linear takes no `ends`".into());
            }
            let f = ScalarFunction::PiecewiseLinear {
                x: k.x.clone(),
                y: k.y.clone(),
            };
            if f.is_valid() {
                Ok(f)
            } else {
                Err("piecewise_linear needs at least two finite knots, x increasing".into())
            }
        }
        (None, None, None) => Err("give one of polynomial, spline or piecewise_linear".into()),
        _ => Err("give only one of polynomial, spline or piecewise_linear".into()),
    }
}

fn validate(raw: RawModel, ctx: &Ctx) -> Result<Model, ModelError> {
    let version = *raw.format_version.get_ref();
    if version == 0 || version > FORMAT_VERSION {
        return Err(ctx.err(
            &raw.format_version.span(),
            "format_version".into(),
            format!("unsupported format version {version} (this build reads 1..={FORMAT_VERSION})"),
        ));
    }
    let gravity = finite3(*raw.gravity_m_s2.get_ref()).ok_or_else(|| {
        ctx.err(
            &raw.gravity_m_s2.span(),
            "gravity_m_s2".into(),
            "values must be finite",
        )
    })?;
    let reference = validate_reference(&raw, ctx)?;
    let seg = validate_segments(&raw, ctx)?;
    let coordinates = validate_coordinates(&raw, ctx, &seg)?;
    let names = Names::new(&seg.segments, &coordinates);
    let nodes = validate_nodes(&raw, ctx, &names)?;
    let wraps = validate_wraps(&raw, ctx, &names)?;
    let muscles = validate_muscles(&raw, ctx, &names, &coordinates, &wraps)?;
    let default_loads = validate_loads(&raw, ctx, &nodes)?;
    let (up, anterior) = super::file_protocol::validate_up(&raw, ctx)?;
    let default_protocol =
        super::file_protocol::validate_default_protocol(&raw, ctx, &coordinates, &nodes)?;
    Ok(Model {
        name: raw.name,
        description: raw.description,
        sources: raw.sources,
        license: raw.license,
        source_path: None,
        gravity_m_s2: gravity,
        up,
        anterior,
        reference,
        segments: seg.segments,
        coordinates,
        nodes,
        muscles,
        wraps,
        default_loads,
        default_protocol,
    })
}

/// Name lookups shared by the later validation stages.
pub(super) struct Names {
    pub segments: std::collections::HashMap<String, usize>,
    pub coordinates: std::collections::HashMap<String, usize>,
}

impl Names {
    fn new(segments: &[Segment], coordinates: &[Coordinate]) -> Self {
        Names {
            segments: segments
                .iter()
                .enumerate()
                .map(|(i, s)| (s.name.clone(), i))
                .collect(),
            coordinates: coordinates
                .iter()
                .enumerate()
                .map(|(i, c)| (c.name.clone(), i))
                .collect(),
        }
    }
    pub fn segment(&self, name: &str) -> Option<usize> {
        self.segments.get(name).copied()
    }
    pub fn coordinate(&self, name: &str) -> Option<usize> {
        self.coordinates.get(name).copied()
    }
}
