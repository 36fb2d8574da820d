//! OpenSim forces: muscles (their paths and `max_isometric_force`), wrap
//! objects, and `PrescribedForce` as a node and default load.
//!
//! Wrapping: `WrapSphere` and `WrapCylinder` use MuJoCo's geometry (see
//! `model::wrap`). Differences from OpenSim, documented in the format
//! README: the cylinder is infinite (OpenSim's ends at `length`), a
//! `quadrant` becomes a side point far out on that side (OpenSim forbids
//! the other side outright; the side point only chooses the way round), and
//! each `PathWrap` acts on the one gap between path points where it touches
//! the straight path at the default pose (OpenSim tests every gap at every
//! pose).

use super::functions::{convert, function_child};
use super::{BodyInfo, Ctx};
use crate::import::common::wrap_index;
use crate::import::frame::{body_xyz, Frame};
use crate::import::xml::{child_numbers, err_at, vec3_of, Elem};
use crate::model::path::wrap_geometry;
use crate::model::wrap::wrap;
use crate::model::{
    ActiveRange, LoadFrame, Model, ModelError, MovingPoint, Muscle, Node, NodeLoad, PathPoint,
    PathWrap, Pose, Side, SidePoint, WrapObject, WrapShape,
};
use glam::DVec3;

/// Wrap objects of a body (or ground).
pub fn wrap_objects(
    ctx: &mut Ctx,
    model: &mut Model,
    b: &Elem,
    info: &BodyInfo,
    bname: &str,
) -> Result<(), ModelError> {
    let Some(list) = b.child("WrapObjectSet").and_then(|w| w.child("objects")) else {
        return Ok(());
    };
    for w in &list.children {
        let name = w.attr("name").unwrap_or("").to_string();
        let item = format!("wrap object '{name}' of body '{bname}'");
        let shape = match w.tag.as_str() {
            "WrapSphere" => WrapShape::Sphere,
            "WrapCylinder" => WrapShape::Cylinder,
            other => {
                ctx.report
                    .unsupported(format!("{item}: {other} (paths pass it straight)"));
                continue;
            }
        };
        if w.child_text("active") == Some("false") {
            ctx.report.note(format!("{item} is inactive; ignored"));
            continue;
        }
        let radius = child_numbers(ctx.files, w, &item, "radius", 1)?
            .map(|v| v[0])
            .unwrap_or(0.0);
        if radius.is_nan() || radius <= 0.0 {
            return Err(err_at(ctx.files, w, &item, "radius must be positive"));
        }
        let t = child_numbers(ctx.files, w, &item, "translation", 3)?
            .map(|v| vec3_of(&v))
            .unwrap_or_default();
        let r = child_numbers(ctx.files, w, &item, "xyz_body_rotation", 3)?
            .map(|v| vec3_of(&v))
            .unwrap_or_default();
        let frame = info.seg_from_body.then(Frame::new(body_xyz(r), t));
        let length = child_numbers(ctx.files, w, &item, "length", 1)?
            .map(|v| v[0])
            .filter(|l| *l > 0.0);
        if shape == WrapShape::Cylinder {
            ctx.report.note(format!(
                "{item}: treated as an infinite cylinder (OpenSim's ends at its length)"
            ));
        }
        if model.wraps.iter().any(|x| x.name == name) {
            ctx.report.unsupported(format!(
                "{item}: a wrap object of this name exists on another body; this one is left out"
            ));
            continue;
        }
        wrap_index(
            model,
            WrapObject {
                name: name.clone(),
                segment: info.segment,
                shape,
                position_m: frame.pos,
                axis: frame.rot * DVec3::Z,
                radius_m: radius,
                length_m: if shape == WrapShape::Cylinder {
                    length
                } else {
                    None
                },
            },
        );
        // Quadrant: a side point far out along the chosen local axis.
        let quadrant = w
            .child_text("quadrant")
            .unwrap_or("all")
            .trim()
            .to_ascii_lowercase();
        let dir = match quadrant.as_str() {
            "+x" | "x" => Some(DVec3::X),
            "-x" => Some(-DVec3::X),
            "+y" | "y" => Some(DVec3::Y),
            "-y" => Some(-DVec3::Y),
            "+z" | "z" => Some(DVec3::Z),
            "-z" => Some(-DVec3::Z),
            _ => None,
        };
        if let Some(d) = dir {
            ctx.sides.insert(
                name.clone(),
                SidePoint {
                    segment: info.segment,
                    position_m: frame.apply(d * (10.0 * radius)),
                },
            );
            ctx.report.note(format!(
                "{item}: quadrant '{quadrant}' became a side point (the path goes round on that side; OpenSim also forbids the other side)"
            ));
        }
    }
    Ok(())
}

/// (muscle index, wrap object name, OpenSim point range, 1-based).
type WrapRequest = (usize, String, Option<(usize, i64)>);

fn is_muscle(tag: &str) -> bool {
    tag.ends_with("Muscle") || tag.contains("Muscle_")
}

/// Read the ForceSet: muscles and prescribed forces.
pub fn read_forces(ctx: &mut Ctx, model: &mut Model, m: &Elem) -> Result<(), ModelError> {
    let Some(list) = m.child("ForceSet").and_then(|f| f.child("objects")) else {
        return Ok(());
    };
    let mut wrap_requests: Vec<WrapRequest> = Vec::new();
    for f in &list.children {
        let name = f.attr("name").unwrap_or("(unnamed)").to_string();
        if f.tag == "PrescribedForce" {
            prescribed_force(ctx, model, f, &name)?;
            continue;
        }
        if !is_muscle(&f.tag) {
            ctx.report
                .unsupported(format!("force '{name}': {} (not a muscle)", f.tag));
            continue;
        }
        let item = format!("muscle '{name}'");
        if f.child_text("appliesForce") == Some("false") {
            ctx.report.note(format!(
                "{item} does not apply force (appliesForce false); left out"
            ));
            continue;
        }
        let f0 = child_numbers(ctx.files, f, &item, "max_isometric_force", 1)?
            .map(|v| v[0])
            .ok_or_else(|| err_at(ctx.files, f, &item, "no max_isometric_force"))?;
        if f0.is_nan() || f0 <= 0.0 {
            return Err(err_at(
                ctx.files,
                f,
                &item,
                format!("max_isometric_force {f0} is not positive"),
            ));
        }
        let min_activation = minimum_activation(ctx, f, &item)?;
        let Some(gp) = f.child("GeometryPath") else {
            ctx.report
                .unsupported(format!("{item}: path is not a GeometryPath; left out"));
            continue;
        };
        let mut path = Vec::new();
        if let Some(points) = gp.child("PathPointSet").and_then(|p| p.child("objects")) {
            for p in &points.children {
                if let Some(pp) = path_point(ctx, model, p, &item)? {
                    path.push(pp);
                }
            }
        }
        let index = model.muscles.len();
        if let Some(wraps) = gp.child("PathWrapSet").and_then(|p| p.child("objects")) {
            for w in wraps.children_named("PathWrap") {
                let wname = w.child_text("wrap_object").unwrap_or("").to_string();
                let range = child_numbers(ctx.files, w, &item, "range", 2)?
                    .map(|v| (v[0] as usize, v[1] as i64));
                if let Some(method) = w.child_text("method").filter(|m| *m != "hybrid") {
                    ctx.report.note(format!(
                        "{item}: wrap method '{method}' computed with MuJoCo's geometry"
                    ));
                }
                wrap_requests.push((index, wname, range));
            }
        }
        model.muscles.push(Muscle {
            name,
            side: Side::Midline,
            region: String::new(),
            endurance_joint: None,
            strength_n: f0,
            fatigue_rate_per_percent: None,
            min_activation,
            path,
            wraps: Vec::new(),
        });
    }
    assign_wraps(ctx, model, wrap_requests)
}

/// The muscle classes whose OpenSim 4 constructor sets `minimum_activation`
/// to 0.01 and `min_control` to it (a property left at its default is not
/// written to the file).
fn has_default_minimum_activation(tag: &str) -> bool {
    matches!(
        tag,
        "Millard2012EquilibriumMuscle" | "Thelen2003Muscle" | "Millard2012AccelerationMuscle"
    )
}

/// A muscle's minimum activation: the larger of `minimum_activation` (the
/// activation floor of the muscle's activation dynamics: a child of the
/// muscle in OpenSim 4, of its `MuscleFirstOrderActivationDynamicModel` in
/// OpenSim 3) and `min_control` (the lower bound OpenSim's static
/// optimisation gives the muscle's activation), each at its class default
/// when absent (0.01 for Millard and Thelen muscles, else 0; a negative
/// `min_control`, the actuator default minus infinity, counts as 0). Must be
/// below 1.
fn minimum_activation(ctx: &mut Ctx, f: &Elem, item: &str) -> Result<f64, ModelError> {
    let default = if has_default_minimum_activation(&f.tag) {
        0.01
    } else {
        0.0
    };
    let nested = f
        .child("MuscleFirstOrderActivationDynamicModel")
        .or_else(|| {
            f.child("activation_model")
                .and_then(|a| a.child("MuscleFirstOrderActivationDynamicModel"))
        });
    let floor = match child_numbers(ctx.files, f, item, "minimum_activation", 1)? {
        Some(v) => v[0],
        None => match nested {
            Some(model) => child_numbers(ctx.files, model, item, "minimum_activation", 1)?
                .map_or(default, |v| v[0]),
            None => default,
        },
    };
    let control = child_numbers(ctx.files, f, item, "min_control", 1)?.map_or(default, |v| v[0]);
    let value = floor.max(control.max(0.0));
    if !(value.is_finite() && (0.0..1.0).contains(&value)) {
        return Err(err_at(
            ctx.files,
            f,
            item,
            format!(
                "minimum activation {value} (minimum_activation {floor}, min_control {control}) must be at least 0 and below 1"
            ),
        ));
    }
    if floor != control.max(0.0) {
        ctx.report.note(format!(
            "{item}: minimum_activation {floor} and min_control {control} differ; the recruitment keeps the activation at or above {value}"
        ));
    }
    Ok(value)
}

fn path_point(
    ctx: &mut Ctx,
    model: &Model,
    p: &Elem,
    item: &str,
) -> Result<Option<PathPoint>, ModelError> {
    let pname = p.attr("name").unwrap_or("?");
    let pitem = format!("{item} point '{pname}'");
    let frame_path = p.child_text("socket_parent_frame").unwrap_or("");
    let Some((segment, frame)) = ctx.place(frame_path, None) else {
        ctx.report.unsupported(format!(
            "{pitem}: frame '{frame_path}' is not part of the model; point left out"
        ));
        return Ok(None);
    };
    let location = child_numbers(ctx.files, p, &pitem, "location", 3)?
        .map(|v| vec3_of(&v))
        .unwrap_or_default();
    let mut point = PathPoint::fixed(segment, frame.apply(location));
    match p.tag.as_str() {
        "PathPoint" => {}
        "ConditionalPathPoint" => {
            let coord = p.child_text("socket_coordinate").unwrap_or("");
            let cname = coord.rsplit('/').next().unwrap_or("");
            let range = child_numbers(ctx.files, p, &pitem, "range", 2)?;
            match (model.coordinate_index(cname), range) {
                (Some(c), Some(r)) => {
                    point.active = Some(ActiveRange {
                        coordinate: c,
                        min: r[0],
                        max: r[1],
                    })
                }
                _ => {
                    ctx.report.unsupported(format!("{pitem}: condition on unknown coordinate '{coord}'; the point is always active"));
                }
            }
        }
        "MovingPathPoint" => {
            // Components in the parent frame; our point lives in the segment
            // frame, which must only translate from it for per-axis functions.
            let rotated = frame.rot.angle_between(glam::DQuat::IDENTITY) > 1e-12;
            let mut comps: [Option<(usize, crate::model::ScalarFunction)>; 3] = Default::default();
            for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                let Some(loc) = p.child(&format!("{axis}_location")) else {
                    continue;
                };
                let Some(fe) = function_child(loc) else {
                    continue;
                };
                let coord = p
                    .child_text(&format!("socket_{axis}_coordinate"))
                    .unwrap_or("");
                let cname = coord.rsplit('/').next().unwrap_or("");
                let Some(c) = model.coordinate_index(cname) else {
                    ctx.report.unsupported(format!("{pitem}: {axis} follows unknown coordinate '{coord}'; fixed at its location"));
                    continue;
                };
                let mut notes = Vec::new();
                let Some(f) = convert(ctx.files, fe, &pitem, &mut notes)? else {
                    ctx.report
                        .unsupported(format!("{pitem}: function {}", fe.tag));
                    continue;
                };
                ctx.notes.extend(notes);
                // Segment coordinate = frame offset + function value.
                let offset = frame.pos[k];
                let shifted = match f {
                    crate::model::ScalarFunction::Polynomial(mut c) => {
                        if let Some(c0) = c.first_mut() {
                            *c0 += offset;
                        }
                        crate::model::ScalarFunction::Polynomial(c)
                    }
                    other if offset == 0.0 => other,
                    other => {
                        ctx.report.unsupported(format!(
                            "{pitem}: moving point on an offset frame with a spline; the frame offset is dropped"
                        ));
                        other
                    }
                };
                comps[k] = Some((c, shifted));
            }
            if rotated {
                ctx.report.unsupported(format!("{pitem}: moving point in a rotated frame; components taken along the segment axes"));
            }
            if comps.iter().any(Option::is_some) {
                point.moving = Some(MovingPoint { components: comps });
            }
        }
        other => {
            ctx.report
                .unsupported(format!("{pitem}: {other}; treated as a fixed point"));
        }
    }
    Ok(Some(point))
}

/// Put each PathWrap on the gap where it touches the straight path at the
/// default pose (else the gap passing nearest its centre).
fn assign_wraps(
    ctx: &mut Ctx,
    model: &mut Model,
    requests: Vec<WrapRequest>,
) -> Result<(), ModelError> {
    if requests.is_empty() {
        return Ok(());
    }
    let q = model.default_coordinates();
    let pose = Pose::new(model, &q)?;
    for (mi, wname, range) in requests {
        let Some(wi) = model.wraps.iter().position(|w| w.name == wname) else {
            ctx.report.unsupported(format!(
                "muscle '{}': wrap object '{wname}' unknown or unsupported; the path goes straight",
                model.muscles[mi].name
            ));
            continue;
        };
        let m = &model.muscles[mi];
        let n = m.path.len();
        if n < 2 {
            continue;
        }
        let (lo, hi) = match range {
            Some((a, b)) if a >= 1 && b >= 1 => ((a - 1).min(n - 2), ((b as usize) - 1).min(n - 1)),
            Some((a, _)) if a >= 1 => ((a - 1).min(n - 2), n - 1),
            _ => (0, n - 1),
        };
        let g = wrap_geometry(&pose, &model.wraps[wi]);
        let side = ctx.sides.get(&wname).cloned();
        let side_w = side
            .as_ref()
            .map(|s| pose.point_world(s.segment, s.position_m));
        let world: Vec<DVec3> = m
            .path
            .iter()
            .map(|p| pose.point_world(p.segment, p.position_m))
            .collect();
        let mut best: Option<(usize, f64)> = None;
        for k in lo..hi.max(lo + 1).min(n - 1) {
            let (a, b) = (world[k], world[k + 1]);
            let touching = wrap(a, b, &g, side_w).is_some();
            let d = b - a;
            let t = ((g.centre - a).dot(d) / d.length_squared().max(1e-18)).clamp(0.0, 1.0);
            let dist = (a + d * t).distance(g.centre);
            let score = if touching { -1.0 } else { dist };
            if best.is_none_or(|(_, s)| score < s) {
                best = Some((k, score));
            }
        }
        let Some((k, _)) = best else { continue };
        let muscle = &mut model.muscles[mi];
        if muscle.wraps.iter().any(|w| w.after_point == k) {
            ctx.report.unsupported(format!(
                "muscle '{}': a second wrap ('{wname}') on the same stretch of path; left out",
                muscle.name
            ));
            continue;
        }
        muscle.wraps.push(PathWrap {
            after_point: k,
            wrap: wi,
            side,
        });
        muscle.wraps.sort_by_key(|w| w.after_point);
    }
    Ok(())
}

fn constant_triplet(
    ctx: &Ctx,
    f: &Elem,
    set: &str,
    item: &str,
) -> Result<Option<Option<DVec3>>, ModelError> {
    let Some(list) = f
        .children_named("FunctionSet")
        .find(|s| s.attr("name") == Some(set))
        .and_then(|s| s.child("objects"))
    else {
        return Ok(Some(None));
    };
    if list.children.is_empty() {
        return Ok(Some(None));
    }
    let mut v = [0.0; 3];
    for (k, fe) in list.children.iter().enumerate().take(3) {
        if fe.tag != "Constant" {
            return Ok(None);
        }
        let mut notes = Vec::new();
        match convert(ctx.files, fe, item, &mut notes)? {
            Some(crate::model::ScalarFunction::Polynomial(c)) => {
                v[k] = c.first().copied().unwrap_or(0.0)
            }
            _ => return Ok(None),
        }
    }
    Ok(Some(Some(DVec3::from_array(v))))
}

fn prescribed_force(
    ctx: &mut Ctx,
    model: &mut Model,
    f: &Elem,
    name: &str,
) -> Result<(), ModelError> {
    let item = format!("prescribed force '{name}'");
    let frame_path = f.child_text("socket_frame").unwrap_or("");
    let Some((segment, frame)) = ctx.place(frame_path, None) else {
        ctx.report.unsupported(format!(
            "{item}: frame '{frame_path}' is not part of the model"
        ));
        return Ok(());
    };
    let (Some(force), Some(point), Some(torque)) = (
        constant_triplet(ctx, f, "forceFunctions", &item)?,
        constant_triplet(ctx, f, "pointFunctions", &item)?,
        constant_triplet(ctx, f, "torqueFunctions", &item)?,
    ) else {
        ctx.report.unsupported(format!(
            "{item}: functions of time (only constant prescribed forces become default loads)"
        ));
        return Ok(());
    };
    let point_global = f.child_text("pointIsGlobal") == Some("true");
    let force_global = f.child_text("forceIsGlobal") != Some("false");
    let p_body = point.unwrap_or_default();
    let position_m = if point_global {
        let q = model.default_coordinates();
        let pose = Pose::new(model, &q)?;
        pose.world_from_segment[segment]
            .inverse()
            .transform_point3(p_body)
    } else {
        frame.apply(p_body)
    };
    let (frame_kind, force_n, torque_n_m) = if force_global {
        (
            LoadFrame::Global,
            force.unwrap_or_default(),
            torque.unwrap_or_default(),
        )
    } else {
        // Body-frame vectors into the segment frame.
        (
            LoadFrame::Local,
            frame.rot * force.unwrap_or_default(),
            frame.rot * torque.unwrap_or_default(),
        )
    };
    model.nodes.push(Node {
        name: name.to_string(),
        segment,
        position_m,
    });
    model.default_loads.push(NodeLoad {
        node: model.nodes.len() - 1,
        force_n,
        torque_n_m,
        frame: frame_kind,
    });
    ctx.report.note(format!(
        "{item}: node '{name}' on segment '{}' with a default load of {:?} N",
        model.segments[segment].name,
        force_n.to_array()
    ));
    Ok(())
}
