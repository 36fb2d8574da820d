//! Validation of the reference body, segments, joints and coordinates of a
//! model file.

use super::error::ModelError;
use super::file::{finite3, function_from, Ctx, RawModel, RawVisual};
use super::scaling;
use super::types::*;
use glam::{DMat3, DQuat, DVec3, EulerRot};
use std::collections::HashMap;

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

    // Parents and the tree: detect unknown parents and cycles, then order
    // segments so parents come first.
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

    let mut coord_segment: Vec<Option<usize>> = vec![None; raw.coordinates.len()];
    let mut segments: Vec<Segment> = Vec::with_capacity(n_seg + 1);
    segments.push(ground_segment());
    for &old in &order {
        let spanned = &raw.segments[old - 1];
        let span = spanned.span();
        let s = spanned.get_ref();
        let item = format!("segment '{}'", s.name);
        if !(s.mass_kg.is_finite() && s.mass_kg > 0.0) {
            return Err(ctx.err(
                &span,
                item,
                format!("mass_kg must be positive and finite, got {}", s.mass_kg),
            ));
        }
        if !(s.length_m.is_finite() && s.length_m > 0.0) {
            return Err(ctx.err(
                &span,
                item,
                format!("length_m must be positive and finite, got {}", s.length_m),
            ));
        }
        let com =
            finite3(s.com_m).ok_or_else(|| ctx.err(&span, item.clone(), "com_m must be finite"))?;
        let inertia =
            inertia_matrix(s.inertia_kg_m2).map_err(|m| ctx.err(&span, item.clone(), m))?;
        let j = &s.joint;
        let pos = finite3(j.position_in_parent_m).ok_or_else(|| {
            ctx.err(
                &span,
                item.clone(),
                "joint.position_in_parent_m must be finite",
            )
        })?;
        let orientation = match (j.orientation_in_parent_deg, j.orientation_in_parent_quat) {
            (Some(_), Some(_)) => {
                return Err(ctx.err(
                    &span,
                    item,
                    "give joint.orientation_in_parent_deg or joint.orientation_in_parent_quat, not both",
                ))
            }
            (None, Some(q)) => unit_quat(q).ok_or_else(|| {
                ctx.err(
                    &span,
                    item.clone(),
                    "joint.orientation_in_parent_quat must be a finite, non-zero quaternion",
                )
            })?,
            (deg, None) => {
                let ori = finite3(deg.unwrap_or([0.0; 3])).ok_or_else(|| {
                    ctx.err(
                        &span,
                        item.clone(),
                        "joint.orientation_in_parent_deg must be finite",
                    )
                })?;
                DQuat::from_euler(
                    EulerRot::XYZ,
                    ori.x.to_radians(),
                    ori.y.to_radians(),
                    ori.z.to_radians(),
                )
            }
        };
        let dof = match j.kind {
            JointKind::Custom => {
                if j.coordinates.is_empty() {
                    return Err(ctx.err(
                        &span,
                        item,
                        "a custom joint needs at least one coordinate",
                    ));
                }
                j.coordinates.len()
            }
            kind => kind.dof(),
        };
        if j.coordinates.len() != dof {
            return Err(ctx.err(
                &span,
                item,
                format!(
                    "a {:?} joint needs {dof} coordinate(s), {} given",
                    j.kind,
                    j.coordinates.len()
                )
                .to_lowercase(),
            ));
        }
        let default_axes = [DVec3::X, DVec3::Y, DVec3::Z];
        let axes_in: Vec<DVec3> = if j.axes.is_empty() {
            match (j.kind, dof) {
                (_, 0) => vec![],
                (JointKind::Prismatic, _) => vec![DVec3::X],
                (JointKind::Custom, _) => {
                    return Err(ctx.err(&span, item, "a custom joint needs its axes"))
                }
                (_, 1) => vec![DVec3::Z],
                _ => default_axes[..dof].to_vec(),
            }
        } else if j.axes.len() == dof {
            let mut v = Vec::with_capacity(dof);
            for a in &j.axes {
                let a = finite3(*a)
                    .ok_or_else(|| ctx.err(&span, item.clone(), "joint axes must be finite"))?;
                if a.length() < 1e-9 {
                    return Err(ctx.err(&span, item.clone(), "a joint axis has zero length"));
                }
                v.push(super::file::unit(a));
            }
            v
        } else {
            return Err(ctx.err(
                &span,
                item,
                format!(
                    "joint.axes has {} entries, the joint has {dof} DOF",
                    j.axes.len()
                ),
            ));
        };
        let mut axes = Vec::with_capacity(dof);
        for (name, axis) in j.coordinates.iter().zip(axes_in) {
            let ci = *coordinate_ids.get(name.as_str()).ok_or_else(|| {
                ctx.err(&span, item.clone(), format!("unknown coordinate '{name}'"))
            })?;
            if let Some(other) = coord_segment[ci] {
                return Err(ctx.err(
                    &span,
                    item.clone(),
                    format!(
                        "coordinate '{name}' is already used by segment '{}'",
                        segments[other].name
                    ),
                ));
            }
            let kind = raw.coordinates[ci].get_ref().kind;
            let expected = match j.kind {
                JointKind::Prismatic => Some(CoordinateKind::Translational),
                JointKind::Custom | JointKind::Fixed => None,
                _ => Some(CoordinateKind::Rotational),
            };
            if let Some(expected) = expected {
                if kind != expected {
                    return Err(ctx.err(
                        &span,
                        item.clone(),
                        format!(
                            "coordinate '{name}' is {kind:?}, a {:?} joint needs {expected:?} coordinates",
                            j.kind
                        )
                        .to_lowercase(),
                    ));
                }
            }
            coord_segment[ci] = Some(segments.len());
            axes.push((ci, axis));
        }
        let visual = match &s.visual {
            None => None,
            Some(v) => Some(visual_of(v, ctx, &span, &item, "visual")?),
        };
        let mut more_visuals = Vec::with_capacity(s.more_visuals.len());
        for (k, v) in s.more_visuals.iter().enumerate() {
            more_visuals.push(visual_of(
                v,
                ctx,
                &span,
                &item,
                &format!("more_visuals[{}]", k + 1),
            )?);
        }
        segments.push(Segment {
            name: s.name.clone(),
            parent: Some(new_index[parent_of[old]]),
            joint: Joint {
                kind: j.kind,
                position_in_parent_m: pos,
                orientation_in_parent: orientation,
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
    span: &std::ops::Range<usize>,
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

pub(super) fn validate_coordinates(
    raw: &RawModel,
    ctx: &Ctx,
    seg: &SegmentsOut,
) -> Result<Vec<Coordinate>, ModelError> {
    let ids: HashMap<&str, usize> = raw
        .coordinates
        .iter()
        .enumerate()
        .map(|(i, c)| (c.get_ref().name.as_str(), i))
        .collect();
    let mut coordinates = Vec::with_capacity(raw.coordinates.len());
    for (i, c) in raw.coordinates.iter().enumerate() {
        let span = c.span();
        let c = c.get_ref();
        let item = format!("coordinate '{}'", c.name);
        let segment = seg.coord_segment[i]
            .ok_or_else(|| ctx.err(&span, item.clone(), "not used by any joint"))?;
        let (default, range, unit) = match c.kind {
            CoordinateKind::Rotational => {
                if c.default_m.is_some() || c.range_m.is_some() {
                    return Err(ctx.err(
                        &span,
                        item,
                        "default_m and range_m are for translational coordinates; use default_deg and range_deg",
                    ));
                }
                (c.default_deg.unwrap_or(0.0), c.range_deg, "deg")
            }
            CoordinateKind::Translational => {
                if c.default_deg.is_some() || c.range_deg.is_some() {
                    return Err(ctx.err(
                        &span,
                        item,
                        "a translational coordinate takes default_m and range_m (metres)",
                    ));
                }
                (c.default_m.unwrap_or(0.0), c.range_m, "m")
            }
        };
        if !default.is_finite() {
            return Err(ctx.err(&span, item, format!("default_{unit} must be finite")));
        }
        let to_si = |v: f64| match c.kind {
            CoordinateKind::Rotational => v.to_radians(),
            CoordinateKind::Translational => v,
        };
        let range_rad = match range {
            None => None,
            Some([lo, hi]) => {
                if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                    return Err(ctx.err(
                        &span,
                        item,
                        format!("range_{unit} must be two finite values, lower first"),
                    ));
                }
                if default < lo || default > hi {
                    return Err(ctx.err(
                        &span,
                        item,
                        format!("default_{unit} {default} lies outside range_{unit} [{lo}, {hi}]"),
                    ));
                }
                Some((to_si(lo), to_si(hi)))
            }
        };
        let coupling = match &c.coupling {
            None => None,
            Some(k) => {
                let driver = *ids.get(k.driver.as_str()).ok_or_else(|| {
                    ctx.err(
                        &span,
                        item.clone(),
                        format!("unknown coupling driver '{}'", k.driver),
                    )
                })?;
                if driver == i {
                    return Err(ctx.err(&span, item, "a coordinate cannot drive itself"));
                }
                if raw.coordinates[driver].get_ref().coupling.is_some() {
                    return Err(ctx.err(
                        &span,
                        item,
                        format!("coupling driver '{}' is itself coupled", k.driver),
                    ));
                }
                let function = function_from(&k.polynomial, &k.spline, &k.piecewise_linear)
                    .map_err(|m| ctx.err(&span, item.clone(), format!("coupling: {m}")))?;
                Some(Coupling {
                    driver,
                    function,
                    mode: k.mode.unwrap_or(raw.coupling_mode),
                })
            }
        };
        coordinates.push(Coordinate {
            name: c.name.clone(),
            kind: c.kind,
            default_rad: to_si(default),
            range_rad,
            locked: c.locked,
            coupling,
            segment,
        });
    }
    Ok(coordinates)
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
