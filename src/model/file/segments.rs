//! Validation of the reference body, segments, joints and visuals of a model
//! file.

use super::context::{At, Ctx};
use super::raw::{RawJoint, RawModel, RawSegment, RawVisual};
use super::values::{finite3, unit};
use crate::model::error::ModelError;
use crate::model::scaling;
use crate::model::types::*;
use glam::{DMat3, DQuat, DVec3, EulerRot};
use std::collections::HashMap;
use std::ops::Range;

pub(super) struct SegmentsOut {
    pub segments: Vec<Segment>,
    /// Segment (new index) whose joint uses each coordinate (file order).
    pub coord_segment: Vec<Option<usize>>,
}

pub(super) fn validate_reference(raw: &RawModel, ctx: &Ctx) -> Result<ReferenceInfo, ModelError> {
    let Some(r) = &raw.reference else {
        return Ok(scaling::default_reference());
    };
    let span = r.span();
    let r = r.get_ref();
    let item = || "reference".to_string();
    if !(r.height_m.is_finite() && r.height_m > 0.0) {
        return Err(ctx.err(&span, item(), "height_m must be a positive number"));
    }
    if !(r.mass_kg.is_finite() && r.mass_kg > 0.0) {
        return Err(ctx.err(&span, item(), "mass_kg must be a positive number"));
    }
    let default = scaling::default_reference();
    let other = r.other_fraction.unwrap_or(default.other_fraction);
    let fat = r.fat_fraction.unwrap_or_else(|| {
        scaling::fat_fraction_from_bmi(scaling::Sex::Male, r.mass_kg / (r.height_m * r.height_m))
    });
    if !(other.is_finite()
        && fat.is_finite()
        && (0.0..1.0).contains(&other)
        && (0.0..1.0).contains(&fat))
        || other + fat >= 1.0
    {
        return Err(ctx.err(
            &span,
            item(),
            "fat_fraction and other_fraction must lie in [0, 1) and sum below 1",
        ));
    }
    Ok(ReferenceInfo {
        height_m: r.height_m,
        mass_kg: r.mass_kg,
        other_fraction: other,
        fat_fraction: fat,
    })
}

fn unit_quat(q: [f64; 4]) -> Option<DQuat> {
    if q.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let [w, x, y, z] = q;
    let quat = DQuat::from_xyzw(x, y, z, w);
    let n = quat.length();
    (n > 1e-9).then(|| quat / n)
}

pub(super) fn validate_segments(raw: &RawModel, ctx: &Ctx) -> Result<SegmentsOut, ModelError> {
    let segment_ids = segment_ids(raw, ctx)?;
    let coordinate_ids = coordinate_ids(raw, ctx)?;
    let tree = Tree::of(raw, ctx, &segment_ids)?;
    let mut coord_segment: Vec<Option<usize>> = vec![None; raw.coordinates.len()];
    let mut segments: Vec<Segment> = Vec::with_capacity(tree.order.len() + 1);
    segments.push(ground_segment());
    for &old in &tree.order {
        let spanned = &raw.segments[old - 1];
        let at = ctx.at(
            spanned.span(),
            format!("segment '{}'", spanned.get_ref().name),
        );
        let s = spanned.get_ref();
        let (com, inertia) = body_of(s, &at)?;
        let j = &s.joint;
        let (position_in_parent_m, orientation_in_parent) = joint_frame(j, &at)?;
        let axes_in = joint_axes(j, &at)?;
        let mut bind = Binding {
            raw,
            coordinate_ids: &coordinate_ids,
            coord_segment: &mut coord_segment,
            segments: &segments,
        };
        let axes = bind.coordinates(j, axes_in, &at)?;
        let (visual, more_visuals) = visuals_of(s, &at)?;
        segments.push(Segment {
            name: s.name.clone(),
            parent: Some(tree.new_index[tree.parent_of[old]]),
            joint: Joint {
                kind: j.kind,
                position_in_parent_m,
                orientation_in_parent,
                axes,
            },
            mass_kg: s.mass_kg,
            com_m: com,
            inertia_kg_m2: inertia,
            length_m: s.length_m,
            long_axis: s.long_axis,
            length_group: s.length_group,
            visual,
            more_visuals,
        });
    }
    Ok(SegmentsOut {
        segments,
        coord_segment,
    })
}

/// Index of each segment name (file order, ground 0); names must be
/// non-empty, unique and not `ground`.
fn segment_ids<'r>(raw: &'r RawModel, ctx: &Ctx) -> Result<HashMap<&'r str, usize>, ModelError> {
    let mut segment_ids: HashMap<&str, usize> = HashMap::new();
    segment_ids.insert("ground", GROUND);
    for (i, s) in raw.segments.iter().enumerate() {
        let name = s.get_ref().name.as_str();
        if name.trim().is_empty() {
            return Err(ctx.err(&s.span(), format!("segment #{}", i + 1), "empty name"));
        }
        if segment_ids.insert(name, i + 1).is_some() {
            let what = if name == "ground" {
                "'ground' is reserved for the world frame"
            } else {
                "duplicate segment name"
            };
            return Err(ctx.err(&s.span(), format!("segment '{name}'"), what));
        }
    }
    Ok(segment_ids)
}

/// Index of each coordinate name (file order); names must be non-empty and
/// unique.
fn coordinate_ids<'r>(raw: &'r RawModel, ctx: &Ctx) -> Result<HashMap<&'r str, usize>, ModelError> {
    let mut coordinate_ids: HashMap<&str, usize> = HashMap::new();
    for (i, c) in raw.coordinates.iter().enumerate() {
        let name = c.get_ref().name.as_str();
        if name.trim().is_empty() {
            return Err(ctx.err(&c.span(), format!("coordinate #{}", i + 1), "empty name"));
        }
        if coordinate_ids.insert(name, i).is_some() {
            return Err(ctx.err(
                &c.span(),
                format!("coordinate '{name}'"),
                "duplicate coordinate name",
            ));
        }
    }
    Ok(coordinate_ids)
}

/// The segment tree in file indices (ground 0, segment k at k + 1).
struct Tree {
    parent_of: Vec<usize>,
    /// File indices, parents before children.
    order: Vec<usize>,
    /// Index in `order`'s numbering (ground 0) of each file index.
    new_index: Vec<usize>,
}

impl Tree {
    /// Parents and the tree: detect unknown parents and cycles, then order
    /// segments so parents come first.
    fn of(
        raw: &RawModel,
        ctx: &Ctx,
        segment_ids: &HashMap<&str, usize>,
    ) -> Result<Tree, ModelError> {
        let n_seg = raw.segments.len();
        let mut parent_of = vec![GROUND; n_seg + 1];
        for (i, s) in raw.segments.iter().enumerate() {
            let seg = s.get_ref();
            let item = format!("segment '{}'", seg.name);
            let p = *segment_ids.get(seg.parent.as_str()).ok_or_else(|| {
                ctx.err(
                    &s.span(),
                    item.clone(),
                    format!("unknown parent segment '{}'", seg.parent),
                )
            })?;
            if p == i + 1 {
                return Err(ctx.err(&s.span(), item, "a segment cannot be its own parent"));
            }
            parent_of[i + 1] = p;
        }
        for (i, s) in raw.segments.iter().enumerate() {
            let mut cur = i + 1;
            for _ in 0..=n_seg {
                if cur == GROUND {
                    break;
                }
                cur = parent_of[cur];
            }
            if cur != GROUND {
                return Err(ctx.err(
                    &s.span(),
                    format!("segment '{}'", s.get_ref().name),
                    "joints form a cycle: the parent chain never reaches ground",
                ));
            }
        }
        let depth = |mut i: usize| {
            let mut d = 0;
            while i != GROUND {
                i = parent_of[i];
                d += 1;
            }
            d
        };
        let mut order: Vec<usize> = (1..=n_seg).collect();
        order.sort_by_key(|&i| depth(i)); // stable: file order within a depth
        let mut new_index = vec![GROUND; n_seg + 1];
        for (k, &old) in order.iter().enumerate() {
            new_index[old] = k + 1;
        }
        Ok(Tree {
            parent_of,
            order,
            new_index,
        })
    }
}

/// Mass, length, centre of mass and inertia of a segment.
fn body_of(s: &RawSegment, at: &At) -> Result<(DVec3, DMat3), ModelError> {
    if !(s.mass_kg.is_finite() && s.mass_kg > 0.0) {
        return Err(at.err(format!(
            "mass_kg must be positive and finite, got {}",
            s.mass_kg
        )));
    }
    if !(s.length_m.is_finite() && s.length_m > 0.0) {
        return Err(at.err(format!(
            "length_m must be positive and finite, got {}",
            s.length_m
        )));
    }
    let com = finite3(s.com_m).ok_or_else(|| at.err("com_m must be finite"))?;
    let inertia = inertia_matrix(s.inertia_kg_m2).map_err(|m| at.err(m))?;
    Ok((com, inertia))
}

/// The joint frame's position and rotation in the parent frame.
fn joint_frame(j: &RawJoint, at: &At) -> Result<(DVec3, DQuat), ModelError> {
    let pos = finite3(j.position_in_parent_m)
        .ok_or_else(|| at.err("joint.position_in_parent_m must be finite"))?;
    let orientation = match (j.orientation_in_parent_deg, j.orientation_in_parent_quat) {
        (Some(_), Some(_)) => return Err(at.err(
            "give joint.orientation_in_parent_deg or joint.orientation_in_parent_quat, not both",
        )),
        (None, Some(q)) => unit_quat(q).ok_or_else(|| {
            at.err("joint.orientation_in_parent_quat must be a finite, non-zero quaternion")
        })?,
        (deg, None) => {
            let ori = finite3(deg.unwrap_or([0.0; 3]))
                .ok_or_else(|| at.err("joint.orientation_in_parent_deg must be finite"))?;
            DQuat::from_euler(
                EulerRot::XYZ,
                ori.x.to_radians(),
                ori.y.to_radians(),
                ori.z.to_radians(),
            )
        }
    };
    Ok((pos, orientation))
}

/// The joint's unit axes, one per coordinate it names (defaults by joint
/// type where the file gives none).
fn joint_axes(j: &RawJoint, at: &At) -> Result<Vec<DVec3>, ModelError> {
    let dof = match j.kind {
        JointKind::Custom => {
            if j.coordinates.is_empty() {
                return Err(at.err("a custom joint needs at least one coordinate"));
            }
            j.coordinates.len()
        }
        kind => kind.dof(),
    };
    if j.coordinates.len() != dof {
        return Err(at.err(
            format!(
                "a {:?} joint needs {dof} coordinate(s), {} given",
                j.kind,
                j.coordinates.len()
            )
            .to_lowercase(),
        ));
    }
    let default_axes = [DVec3::X, DVec3::Y, DVec3::Z];
    if j.axes.is_empty() {
        return match (j.kind, dof) {
            (_, 0) => Ok(vec![]),
            (JointKind::Prismatic, _) => Ok(vec![DVec3::X]),
            (JointKind::Custom, _) => Err(at.err("a custom joint needs its axes")),
            (_, 1) => Ok(vec![DVec3::Z]),
            _ => Ok(default_axes[..dof].to_vec()),
        };
    }
    if j.axes.len() != dof {
        return Err(at.err(format!(
            "joint.axes has {} entries, the joint has {dof} DOF",
            j.axes.len()
        )));
    }
    let mut v = Vec::with_capacity(dof);
    for a in &j.axes {
        let a = finite3(*a).ok_or_else(|| at.err("joint axes must be finite"))?;
        if a.length() < 1e-9 {
            return Err(at.err("a joint axis has zero length"));
        }
        v.push(unit(a));
    }
    Ok(v)
}

/// What tying a joint's coordinates to its segment reads and records.
struct Binding<'a, 'r> {
    raw: &'r RawModel,
    coordinate_ids: &'a HashMap<&'r str, usize>,
    /// Segment (new index) whose joint uses each coordinate, so far.
    coord_segment: &'a mut Vec<Option<usize>>,
    /// The segments validated so far; the one being validated comes next.
    segments: &'a [Segment],
}

impl Binding<'_, '_> {
    /// Each coordinate the joint names, with its axis: known, used by no
    /// other joint, and of the kind the joint moves along.
    fn coordinates(
        &mut self,
        j: &RawJoint,
        axes_in: Vec<DVec3>,
        at: &At,
    ) -> Result<Vec<(usize, DVec3)>, ModelError> {
        let mut axes = Vec::with_capacity(axes_in.len());
        for (name, axis) in j.coordinates.iter().zip(axes_in) {
            let ci = *self
                .coordinate_ids
                .get(name.as_str())
                .ok_or_else(|| at.err(format!("unknown coordinate '{name}'")))?;
            if let Some(other) = self.coord_segment[ci] {
                return Err(at.err(format!(
                    "coordinate '{name}' is already used by segment '{}'",
                    self.segments[other].name
                )));
            }
            let kind = self.raw.coordinates[ci].get_ref().kind;
            let expected = match j.kind {
                JointKind::Prismatic => Some(CoordinateKind::Translational),
                JointKind::Custom | JointKind::Fixed => None,
                _ => Some(CoordinateKind::Rotational),
            };
            if let Some(expected) = expected {
                if kind != expected {
                    return Err(at.err(
                        format!(
                            "coordinate '{name}' is {kind:?}, a {:?} joint needs {expected:?} coordinates",
                            j.kind
                        )
                        .to_lowercase(),
                    ));
                }
            }
            self.coord_segment[ci] = Some(self.segments.len());
            axes.push((ci, axis));
        }
        Ok(axes)
    }
}

/// A segment's `visual` and `more_visuals`.
fn visuals_of(s: &RawSegment, at: &At) -> Result<(Option<Visual>, Vec<Visual>), ModelError> {
    let visual = match &s.visual {
        None => None,
        Some(v) => Some(visual_of(v, at.ctx, &at.span, &at.item, "visual")?),
    };
    let mut more_visuals = Vec::with_capacity(s.more_visuals.len());
    for (k, v) in s.more_visuals.iter().enumerate() {
        more_visuals.push(visual_of(
            v,
            at.ctx,
            &at.span,
            &at.item,
            &format!("more_visuals[{}]", k + 1),
        )?);
    }
    Ok((visual, more_visuals))
}

/// The implicit world segment.
pub(crate) fn ground_segment() -> Segment {
    Segment {
        name: "ground".into(),
        parent: None,
        joint: Joint {
            kind: JointKind::Fixed,
            position_in_parent_m: DVec3::ZERO,
            orientation_in_parent: DQuat::IDENTITY,
            axes: vec![],
        },
        mass_kg: 0.0,
        com_m: DVec3::ZERO,
        inertia_kg_m2: DMat3::ZERO,
        length_m: 0.0,
        long_axis: Axis::Y,
        length_group: None,
        visual: None,
        more_visuals: Vec::new(),
    }
}

fn visual_of(
    v: &RawVisual,
    ctx: &Ctx,
    span: &Range<usize>,
    item: &str,
    what: &str,
) -> Result<Visual, ModelError> {
    let opt = |p: Option<[f64; 3]>, key: &str| -> Result<Option<DVec3>, ModelError> {
        match p {
            None => Ok(None),
            Some(p) => finite3(p).map(Some).ok_or_else(|| {
                ctx.err(
                    span,
                    item.to_string(),
                    format!("{what}.{key} must be finite"),
                )
            }),
        }
    };
    if let Some(r) = v.radius_m {
        if !(r.is_finite() && r > 0.0) {
            return Err(ctx.err(
                span,
                item.to_string(),
                format!("{what}.radius_m must be positive"),
            ));
        }
    }
    if v.shape == VisualShape::Mesh && v.mesh.is_none() {
        return Err(ctx.err(
            span,
            item.to_string(),
            format!("{what}: visual shape 'mesh' needs a mesh file"),
        ));
    }
    let mesh_rotation = match v.mesh_quat {
        None => DQuat::IDENTITY,
        Some(q) => unit_quat(q).ok_or_else(|| {
            ctx.err(
                span,
                item.to_string(),
                format!("{what}.mesh_quat must be a finite, non-zero quaternion"),
            )
        })?,
    };
    let mesh_scale = opt(v.mesh_scale, "mesh_scale")?.unwrap_or(DVec3::ONE);
    if mesh_scale.abs().min_element() == 0.0 {
        return Err(ctx.err(
            span,
            item.to_string(),
            format!("{what}.mesh_scale must be non-zero (a negative factor mirrors)"),
        ));
    }
    Ok(Visual {
        shape: v.shape,
        start_m: opt(v.start_m, "start_m")?,
        end_m: opt(v.end_m, "end_m")?,
        radius_m: v.radius_m,
        mesh: v.mesh.clone(),
        mesh_position_m: opt(v.mesh_position_m, "mesh_position_m")?.unwrap_or(DVec3::ZERO),
        mesh_rotation,
        mesh_scale,
    })
}

fn inertia_matrix(v: [f64; 6]) -> Result<DMat3, String> {
    if v.iter().any(|x| !x.is_finite()) {
        return Err("inertia_kg_m2 must be finite".into());
    }
    let [xx, yy, zz, xy, xz, yz] = v;
    if xx < 0.0 || yy < 0.0 || zz < 0.0 {
        return Err("inertia_kg_m2: principal moments must not be negative".into());
    }
    // Triangle inequality of a physical inertia tensor (diagonal part).
    let tol = 1e-12 + 1e-9 * (xx + yy + zz);
    if xx > yy + zz + tol || yy > xx + zz + tol || zz > xx + yy + tol {
        return Err(
            "inertia_kg_m2 violates the triangle inequality (not a physical inertia)".into(),
        );
    }
    Ok(DMat3::from_cols(
        DVec3::new(xx, xy, xz),
        DVec3::new(xy, yy, yz),
        DVec3::new(xz, yz, zz),
    ))
}
