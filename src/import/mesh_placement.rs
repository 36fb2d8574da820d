//! Bone-mesh placements of a model derived from MuJoCo models (the built-in
//! arm and trunk, from MyoArm and MyoTorso): which imported segments' mesh
//! visuals each derived segment draws, and where they lie in its frame.
//!
//! Inputs (all plain data, so a recipe that regenerates the built-in models
//! can call [`segment_mesh_visuals`] directly):
//!
//! - the derived model (its segments and joints, at all coordinates 0);
//! - the imported source models (MJCF import), each imported with the nodes
//!   of [`frame_nodes`], which give the frame of every body the map names;
//! - the map, one [`SegmentMeshes`] per derived segment.
//!
//! Rules (those the built-in models' recipes apply):
//!
//! - A derived segment's axes are parallel to its frame body's (the
//!   built-in models weld MyoArm's girdle at angles 0 and keep MyoTorso's
//!   OpenSim axes, +Y up; a derived segment welded at an angle is the body at
//!   that angle).
//! - Its origin is the frame body's origin, except where the parent's frame
//!   body comes from the same source: then the origin is found through the
//!   parent, `d = R_b^T (d_parent + o_derived - o_source)`, with `o` the
//!   joint's position in the parent (derived model) and the frame body's
//!   origin in the parent's frame body (source, coordinates 0), `R_b` the
//!   derived joint's rotation at 0.
//! - A segment draws the mesh visuals of its imported segments (placed at
//!   the source's coordinates 0, i.e. fingers straight), or, with `mirror_of`,
//!   those of another derived segment mirrored through the sagittal plane
//!   (z -> -z) of the derived model at coordinates 0.
//! - Mesh files are named `meshes/<file name>`, resolved by the scene
//!   against the meshes shipped with the built-in models.

use super::NodeSpec;
use crate::model::{Model, Pose, Visual, VisualShape, GROUND};
use glam::{DAffine3, DMat3, DQuat, DVec3};
use std::path::PathBuf;

/// The mesh sources of one derived segment.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentMeshes {
    /// Segment of the derived model.
    pub segment: &'static str,
    /// Index into the sources.
    pub source: usize,
    /// The source body whose frame the segment's frame is parallel to.
    pub frame_body: &'static str,
    /// Source segments whose mesh visuals the segment draws, each with
    /// its descendants that no other entry of the same source lists.
    pub segments: &'static [&'static str],
    /// Draw this derived segment's meshes mirrored instead.
    pub mirror_of: Option<&'static str>,
}

/// What keeps the placements from being computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlacementError {
    #[error("derived model has no segment '{0}'")]
    NoSegment(String),
    #[error("source {source_index} has no segment '{name}'")]
    NoSourceSegment { source_index: usize, name: String },
    #[error(
        "source {source_index} has no frame nodes for body '{body}' (import it with frame_nodes)"
    )]
    NoFrame { source_index: usize, body: String },
    #[error("segment '{0}' mirrors a segment placed later or not at all")]
    MirrorOrder(String),
    #[error("pose: {0}")]
    Pose(String),
}

fn node_name(body: &str, k: usize) -> String {
    format!("__frame_{body}_{}", ["o", "x", "y", "z"][k])
}

/// Nodes to import source `source` with: the origin and unit axes of every
/// frame body the map names for it.
pub fn frame_nodes(map: &[SegmentMeshes], source: usize) -> Vec<NodeSpec> {
    let mut bodies: Vec<&str> = map
        .iter()
        .filter(|m| m.source == source && m.mirror_of.is_none())
        .map(|m| m.frame_body)
        .collect();
    bodies.dedup();
    bodies
        .into_iter()
        .flat_map(|b| {
            [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z]
                .into_iter()
                .enumerate()
                .map(move |(k, p)| NodeSpec {
                    name: node_name(b, k),
                    body: b.to_string(),
                    position_m: p,
                })
        })
        .collect()
}

/// World frame of a body at the source's coordinates 0, from its nodes.
fn body_world(
    src: &Model,
    pose: &Pose,
    body: &str,
    source_index: usize,
) -> Result<DAffine3, PlacementError> {
    let mut p = [DVec3::ZERO; 4];
    for (k, slot) in p.iter_mut().enumerate() {
        let n = src
            .node_index(&node_name(body, k))
            .and_then(|i| src.nodes.get(i))
            .ok_or_else(|| PlacementError::NoFrame {
                source_index,
                body: body.to_string(),
            })?;
        *slot = pose.point_world(n.segment, n.position_m);
    }
    let m = DMat3::from_cols(p[1] - p[0], p[2] - p[0], p[3] - p[0]);
    // Orthonormalise (the nodes are exact up to rounding).
    let rot = DQuat::from_mat3(&m).normalize();
    Ok(DAffine3::from_rotation_translation(rot, p[0]))
}

fn zero_pose(m: &Model) -> Result<Pose, PlacementError> {
    Pose::new(m, &vec![0.0; m.coordinates.len()]).map_err(|e| PlacementError::Pose(e.to_string()))
}

/// Placement of a visual in its segment frame as an affine map.
fn visual_affine(v: &Visual) -> DAffine3 {
    DAffine3::from_scale_rotation_translation(v.mesh_scale, v.mesh_rotation, v.mesh_position_m)
}

/// A visual from an affine map (rotation times a diagonal scale, with one
/// negative factor for a mirror).
fn visual_from(file: PathBuf, a: DAffine3) -> Visual {
    let m = a.matrix3;
    let mut scale = DVec3::new(m.x_axis.length(), m.y_axis.length(), m.z_axis.length());
    let mut r = DMat3::from_cols(m.x_axis / scale.x, m.y_axis / scale.y, m.z_axis / scale.z);
    if r.determinant() < 0.0 {
        r = DMat3::from_cols(r.x_axis, r.y_axis, -r.z_axis);
        scale.z = -scale.z;
    }
    Visual {
        mesh: Some(file),
        mesh_position_m: a.translation,
        mesh_rotation: DQuat::from_mat3(&r).normalize(),
        mesh_scale: scale,
        ..Visual::shape(VisualShape::Mesh)
    }
}

/// Source segments an entry draws: its listed segments and their
/// descendants, less the subtrees other entries of the same source list.
fn subtrees(
    src: &Model,
    entry: &SegmentMeshes,
    map: &[SegmentMeshes],
) -> Result<Vec<usize>, PlacementError> {
    let index = |name: &str| {
        src.segment_index(name)
            .ok_or_else(|| PlacementError::NoSourceSegment {
                source_index: entry.source,
                name: name.to_string(),
            })
    };
    let mine = entry
        .segments
        .iter()
        .map(|n| index(n))
        .collect::<Result<Vec<_>, _>>()?;
    let others = map
        .iter()
        .filter(|m| m.source == entry.source && m.mirror_of.is_none() && m.segment != entry.segment)
        .flat_map(|m| m.segments.iter())
        .filter_map(|n| src.segment_index(n))
        .collect::<Vec<_>>();
    // Segments are stored parents first: one pass assigns each to its root.
    let mut owner: Vec<Option<bool>> = vec![None; src.segments.len()];
    for (i, s) in src.segments.iter().enumerate() {
        owner[i] = if mine.contains(&i) {
            Some(true)
        } else if others.contains(&i) {
            Some(false)
        } else {
            s.parent.and_then(|p| owner.get(p).copied().flatten())
        };
    }
    Ok((0..owner.len())
        .filter(|&i| owner[i] == Some(true))
        .collect())
}

/// Mesh visuals of each mapped segment of `derived`, in its frame (see the
/// module documentation for the rules). `sources[i]` must have been
/// imported with [`frame_nodes`]`(map, i)`. Segments are returned in map
/// order with their visuals in source order.
pub fn segment_mesh_visuals(
    derived: &Model,
    sources: &[&Model],
    map: &[SegmentMeshes],
) -> Result<Vec<(String, Vec<Visual>)>, PlacementError> {
    let poses = sources
        .iter()
        .map(|m| zero_pose(m))
        .collect::<Result<Vec<_>, _>>()?;
    let dpose = zero_pose(derived)?;
    let seg_of = |name: &str| {
        derived
            .segment_index(name)
            .ok_or_else(|| PlacementError::NoSegment(name.to_string()))
    };
    // Derived segment frame in its frame body's frame (translation only).
    let mut offsets: Vec<(usize, DVec3)> = Vec::new();
    let mut out: Vec<(String, Vec<Visual>)> = Vec::new();
    for entry in map {
        let s = seg_of(entry.segment)?;
        if let Some(of) = entry.mirror_of {
            let r = seg_of(of)?;
            let visuals = out
                .iter()
                .find(|(n, _)| n == of)
                .map(|(_, v)| v.clone())
                .ok_or_else(|| PlacementError::MirrorOrder(entry.segment.to_string()))?;
            let mirror = DAffine3::from_scale(DVec3::new(1.0, 1.0, -1.0));
            let l_from_r =
                dpose.world_from_segment[s].inverse() * mirror * dpose.world_from_segment[r];
            let placed = visuals
                .into_iter()
                .filter_map(|v| {
                    let file = v.mesh.clone()?;
                    Some(visual_from(file, l_from_r * visual_affine(&v)))
                })
                .collect();
            out.push((entry.segment.to_string(), placed));
            continue;
        }
        let src = sources
            .get(entry.source)
            .ok_or_else(|| PlacementError::NoSourceSegment {
                source_index: entry.source,
                name: entry.segment.to_string(),
            })?;
        let pose = &poses[entry.source];
        let body_w = body_world(src, pose, entry.frame_body, entry.source)?;
        // The origin through the parent when it comes from the same source.
        let seg = &derived.segments[s];
        let parent_entry = seg
            .parent
            .filter(|&p| p != GROUND)
            .and_then(|p| {
                map.iter()
                    .find(|m| m.mirror_of.is_none() && seg_of(m.segment).ok() == Some(p))
            })
            .filter(|m| m.source == entry.source);
        let d = match parent_entry {
            Some(pe) => {
                let p = seg_of(pe.segment)?;
                let d_parent = offsets
                    .iter()
                    .find(|(i, _)| *i == p)
                    .map_or(DVec3::ZERO, |(_, d)| *d);
                let parent_w = body_world(src, pose, pe.frame_body, entry.source)?;
                let o_source = parent_w.inverse().transform_point3(body_w.translation);
                let r_b = seg.joint.orientation_in_parent;
                r_b.inverse() * (d_parent + seg.joint.position_in_parent_m - o_source)
            }
            None => DVec3::ZERO,
        };
        offsets.push((s, d));
        let seg_from_world = (body_w * DAffine3::from_translation(d)).inverse();
        let mut visuals = Vec::new();
        for i in subtrees(src, entry, map)? {
            let seg_from_src = seg_from_world * pose.world_from_segment[i];
            let s = &src.segments[i];
            for v in s.visual.iter().chain(&s.more_visuals) {
                let Some(file) = v.mesh.as_ref().and_then(|m| m.file_name()) else {
                    continue;
                };
                let file = PathBuf::from("meshes").join(file);
                visuals.push(visual_from(file, seg_from_src * visual_affine(v)));
            }
        }
        out.push((entry.segment.to_string(), visuals));
    }
    Ok(out)
}

/// Source indices of the maps below: 0 = MyoTorso, 1 = MyoArm hung from
/// MyoTorso's `chest_r` (`tests/fixtures/myoarm.mjcf.toml`).
pub const MYOTORSO: usize = 0;
/// See [`MYOTORSO`].
pub const MYOARM: usize = 1;

const fn seg(
    segment: &'static str,
    source: usize,
    frame_body: &'static str,
    segments: &'static [&'static str],
) -> SegmentMeshes {
    SegmentMeshes {
        segment,
        source,
        frame_body,
        segments,
        mirror_of: None,
    }
}

/// The built-in arm (`import::recipe::arm`): thorax = MyoTorso's
/// `chest_r` frame drawing the `torso` body's ribs and thoracic vertebrae;
/// MyoArm's bodies otherwise.
pub const ARM_MESH_MAP: &[SegmentMeshes] = &[
    seg("thorax", MYOTORSO, "chest_r", &["torso"]),
    seg("clavicle", MYOARM, "clavicle_r", &["clavicle_r"]),
    seg("scapula", MYOARM, "scapula_r", &["scapula_r"]),
    seg("humerus", MYOARM, "humerus_r", &["humerus_r"]),
    seg("ulna", MYOARM, "ulna_r", &["ulna_r"]),
    seg("radius", MYOARM, "radius_r", &["radius_r"]),
    seg("hand", MYOARM, "lunate_r", &["lunate_r"]),
];

const fn mirror(segment: &'static str, of: &'static str) -> SegmentMeshes {
    SegmentMeshes {
        segment,
        source: MYOARM,
        frame_body: "",
        segments: &[],
        mirror_of: Some(of),
    }
}

/// The built-in trunk (recipe `import::recipe::trunk`): MyoTorso's
/// sacrum, lumbar vertebrae and torso (ribs, thoracic vertebrae), MyoArm's
/// girdle and arm on the right, the left side mirrored. The pelvis has no mesh in MyoTorso and keeps
/// its procedural shape.
pub const TRUNK_MESH_MAP: &[SegmentMeshes] = &[
    seg("sacrum", MYOTORSO, "sacrum", &["sacrum"]),
    seg("lumbar5", MYOTORSO, "lumbar5", &["lumbar5"]),
    seg("lumbar4", MYOTORSO, "lumbar4", &["lumbar4"]),
    seg("lumbar3", MYOTORSO, "lumbar3", &["lumbar3"]),
    seg("lumbar2", MYOTORSO, "lumbar2", &["lumbar2"]),
    seg("lumbar1", MYOTORSO, "lumbar1", &["lumbar1"]),
    seg("thorax", MYOTORSO, "torso", &["torso"]),
    seg("clavicle_r", MYOARM, "clavicle_r", &["clavicle_r"]),
    seg("scapula_r", MYOARM, "scapula_r", &["scapula_r"]),
    seg("humerus_r", MYOARM, "humerus_r", &["humerus_r"]),
    seg("ulna_r", MYOARM, "ulna_r", &["ulna_r"]),
    seg("radius_r", MYOARM, "radius_r", &["radius_r"]),
    seg("hand_r", MYOARM, "lunate_r", &["lunate_r"]),
    mirror("clavicle_l", "clavicle_r"),
    mirror("scapula_l", "scapula_r"),
    mirror("humerus_l", "humerus_r"),
    mirror("ulna_l", "ulna_r"),
    mirror("radius_l", "radius_r"),
    mirror("hand_l", "hand_r"),
];

/// Imports the two sources of the maps above from a MyoSuite folder
/// (`../shared/data/mjcf`: `torso/`, `arm/`, `meshes/`), each with the
/// frame nodes of `map`: MyoTorso, and MyoArm hung from MyoTorso's
/// `chest_r` at `arm_attach_r` (as MyoSuite composes it).
pub fn import_myosuite_sources(
    mjcf_dir: &std::path::Path,
    map: &[SegmentMeshes],
) -> Result<Vec<Model>, crate::model::ModelError> {
    use super::{import_mjcf, ImportOptions};
    let options = |source| ImportOptions {
        nodes: frame_nodes(map, source),
        ..ImportOptions::default()
    };
    let torso = import_mjcf(&mjcf_dir.join("torso"), &options(MYOTORSO))?.model;
    let io = |e: std::io::Error| crate::model::ModelError::Io {
        path: mjcf_dir.to_path_buf(),
        source: e,
    };
    let dir = mjcf_dir.canonicalize().map_err(io)?;
    let d = dir.to_string_lossy().replace('\\', "/");
    let manifest = format!(
        "name = \"MyoArm\"\nfiles = [\"{d}/arm\"]\n\n[base]\nfile = \"{d}/torso/myotorso_chain.xml\"\nbody = \"chest_r\"\ndefaults = [\"{d}/torso/myotorso_assets.xml\"]\nattach_site = \"arm_attach_r\"\n"
    );
    let tmp = tempfile::tempdir().map_err(io)?;
    let path = tmp.path().join("myoarm.mjcf.toml");
    std::fs::write(&path, manifest).map_err(io)?;
    let arm = import_mjcf(&path, &options(MYOARM))?.model;
    Ok(vec![torso, arm])
}

/// Nine decimals: below a nanometre, and short lines.
fn round9(v: f64) -> f64 {
    let r = (v * 1e9).round() / 1e9;
    // No negative zero in the file.
    if r == 0.0 {
        0.0
    } else {
        r
    }
}

fn round9v(v: DVec3) -> DVec3 {
    DVec3::new(round9(v.x), round9(v.y), round9(v.z))
}

fn num(v: f64) -> String {
    format!("{:?}", round9(v))
}

fn vec3(v: DVec3) -> String {
    format!("[{}, {}, {}]", num(v.x), num(v.y), num(v.z))
}

/// A mesh visual with the numbers a model file keeps: nine decimals, no
/// rotation below 1e-9 rad and no scale within 1e-12 of one (the
/// placements carry rounding noise of that size). [`visual_toml`] writes
/// these; a recipe that writes through `model::write` stores them.
pub fn file_visual(v: &Visual) -> Visual {
    let q = v.mesh_rotation;
    Visual {
        mesh_position_m: round9v(v.mesh_position_m),
        mesh_rotation: if q.angle_between(DQuat::IDENTITY) > 1e-9 {
            DQuat::from_xyzw(round9(q.x), round9(q.y), round9(q.z), round9(q.w))
        } else {
            DQuat::IDENTITY
        },
        mesh_scale: if (v.mesh_scale - DVec3::ONE).abs().max_element() > 1e-12 {
            round9v(v.mesh_scale)
        } else {
            DVec3::ONE
        },
        ..v.clone()
    }
}

/// A mesh visual as an inline TOML table of the model-file format.
pub fn visual_toml(v: &Visual) -> String {
    let v = file_visual(v);
    let mut s = String::from("{ shape = \"mesh\"");
    if let Some(m) = &v.mesh {
        s += &format!(", mesh = \"{}\"", m.to_string_lossy().replace('\\', "/"));
    }
    s += &format!(", mesh_position_m = {}", vec3(v.mesh_position_m));
    let q = v.mesh_rotation;
    if q != DQuat::IDENTITY {
        s += &format!(
            ", mesh_quat = [{}, {}, {}, {}]",
            num(q.w),
            num(q.x),
            num(q.y),
            num(q.z)
        );
    }
    if v.mesh_scale != DVec3::ONE {
        s += &format!(", mesh_scale = {}", vec3(v.mesh_scale));
    }
    s + " }"
}

/// `toml` (a model file) with each placed segment's `more_visuals` set to
/// its mesh visuals, written after the segment's `visual` line (an existing
/// `more_visuals` block is replaced); nothing else changes.
pub fn with_mesh_visuals(
    toml: &str,
    placements: &[(String, Vec<Visual>)],
) -> Result<String, PlacementError> {
    let mut out = String::with_capacity(toml.len());
    let mut current: Option<&str> = None;
    let mut in_segment = false;
    let mut skipping = false;
    let mut done: Vec<&str> = Vec::new();
    for line in toml.lines() {
        let t = line.trim();
        if skipping {
            if t == "]" {
                skipping = false;
            }
            continue;
        }
        if t.starts_with("[[") || t.starts_with('[') && !t.starts_with("[[") {
            in_segment = t == "[[segments]]";
            current = None;
        }
        if in_segment {
            if let Some(rest) = t.strip_prefix("name = \"") {
                current = rest.strip_suffix('"');
            }
            if t.starts_with("more_visuals = [") {
                skipping = !t.ends_with(']');
                continue;
            }
        }
        out.push_str(line);
        out.push('\n');
        if in_segment && t.starts_with("visual = ") {
            if let Some((name, visuals)) = current
                .and_then(|c| placements.iter().find(|(n, _)| n == c))
                .filter(|(_, v)| !v.is_empty())
            {
                out.push_str("more_visuals = [\n");
                for v in visuals {
                    out.push_str(&format!("  {},\n", visual_toml(v)));
                }
                out.push_str("]\n");
                done.push(name);
            }
        }
    }
    if let Some((missing, _)) = placements
        .iter()
        .find(|(n, v)| !v.is_empty() && !done.contains(&n.as_str()))
    {
        return Err(PlacementError::NoSegment(missing.clone()));
    }
    Ok(out)
}
