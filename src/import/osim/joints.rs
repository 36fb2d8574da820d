//! OpenSim joints into segments and coordinates.
//!
//! Each joint's degrees of freedom become the segment's joint axes, in the
//! parent's joint frame: translations first (expressed in that frame, as
//! Simbody's function-based mobilizer does), then rotations about
//! successively rotated axes. A transform axis that follows a coordinate
//! through a function other than the identity (an OpenSim `SimmSpline` of
//! knee angle, say) gets its own coordinate, coupled to the driver by that
//! function in constraint mode; a constant axis becomes a locked coordinate.

use super::functions::{convert, function_child};
use super::{BodyInfo, Ctx};
use crate::import::frame::Frame;
use crate::import::xml::{child_numbers, err_at, Elem};
use crate::model::{
    Axis, Coordinate, CoordinateKind, Coupling, CouplingMode, Joint, JointKind, Model, ModelError,
    ScalarFunction, Segment,
};
use glam::{DMat3, DVec3};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap, HashSet};

enum Source {
    Direct(String),
    Function(String, ScalarFunction),
    Constant(f64),
}

struct Stage {
    kind: CoordinateKind,
    axis: DVec3,
    label: String,
    source: Source,
}

struct Declared<'e> {
    elem: &'e Elem,
    name: String,
    default: f64,
    range: Option<(f64, f64)>,
    locked: bool,
}

fn declared_coordinates<'e>(
    ctx: &mut Ctx,
    j: &'e Elem,
    jname: &str,
) -> Result<Vec<Declared<'e>>, ModelError> {
    let mut out: Vec<Declared> = Vec::new();
    let Some(list) = j.child("coordinates") else {
        return Ok(out);
    };
    for c in list.children_named("Coordinate") {
        let name = c.attr("name").unwrap_or("").to_string();
        let item = format!("coordinate '{name}' of joint '{jname}'");
        if name.is_empty() {
            return Err(err_at(ctx.files, c, item, "a coordinate needs a name"));
        }
        if out.iter().any(|d| d.name == name) {
            return Err(err_at(
                ctx.files,
                c,
                item,
                "the joint declares this coordinate twice",
            ));
        }
        let default = child_numbers(ctx.files, c, &item, "default_value", 1)?
            .map(|v| v[0])
            .unwrap_or(0.0);
        // OpenSim 4 (Coordinate::extendFinalizeFromProperties) checks the
        // range only for a clamped coordinate ("Maximum coordinate range less
        // than minimum"): an inverted range is an error when clamped, and
        // otherwise accepted, as OpenSim does, without limits (noted).
        let clamped = c.child_text("clamped") == Some("true");
        let range = match child_numbers(ctx.files, c, &item, "range", 2)? {
            Some(v) if v[0] > v[1] => {
                if clamped {
                    return Err(err_at(
                        ctx.files,
                        c.child("range").unwrap_or(c),
                        item,
                        format!(
                            "range {} {}: the minimum is above the maximum, which OpenSim refuses for a clamped coordinate",
                            v[0], v[1]
                        ),
                    ));
                }
                ctx.report.note(format!(
                    "{item}: range {} {} has its minimum above its maximum; OpenSim accepts it for a coordinate that is not clamped (it checks the range only when clamped), so the coordinate has no limits here either",
                    v[0], v[1]
                ));
                None
            }
            Some(v) => Some((v[0], v[1])).filter(|(lo, hi)| lo < hi),
            None => None,
        };
        let locked = c.child_text("locked") == Some("true");
        out.push(Declared {
            elem: c,
            name,
            default,
            range,
            locked,
        });
    }
    Ok(out)
}

fn stages_of(
    ctx: &mut Ctx,
    j: &Elem,
    jname: &str,
    coords: &[Declared],
) -> Result<Option<Vec<Stage>>, ModelError> {
    let c = |k: usize| coords.get(k).map(|d| d.name.clone());
    let need = |k: usize| -> Result<String, ModelError> {
        c(k).ok_or_else(|| {
            err_at(
                ctx.files,
                j,
                format!("joint '{jname}'"),
                format!("a {} needs {} coordinate(s)", j.tag, k + 1),
            )
        })
    };
    let rot = |axis: DVec3, name: String, label: &str| Stage {
        kind: CoordinateKind::Rotational,
        axis,
        label: label.into(),
        source: Source::Direct(name),
    };
    let trans = |axis: DVec3, name: String, label: &str| Stage {
        kind: CoordinateKind::Translational,
        axis,
        label: label.into(),
        source: Source::Direct(name),
    };
    let stages = match j.tag.as_str() {
        "WeldJoint" => vec![],
        "PinJoint" => vec![rot(DVec3::Z, need(0)?, "rz")],
        "SliderJoint" => vec![trans(DVec3::X, need(0)?, "tx")],
        "UniversalJoint" => vec![rot(DVec3::X, need(0)?, "rx"), rot(DVec3::Y, need(1)?, "ry")],
        "GimbalJoint" | "BallJoint" => vec![
            rot(DVec3::X, need(0)?, "rx"),
            rot(DVec3::Y, need(1)?, "ry"),
            rot(DVec3::Z, need(2)?, "rz"),
        ],
        "PlanarJoint" => vec![
            trans(DVec3::X, need(1)?, "tx"),
            trans(DVec3::Y, need(2)?, "ty"),
            rot(DVec3::Z, need(0)?, "rz"),
        ],
        "CustomJoint" => custom_joint_stages(ctx, j, jname)?,
        other => {
            ctx.report.unsupported(format!(
                "joint '{jname}': {other} (welded at its default pose)"
            ));
            return Ok(None);
        }
    };
    Ok(Some(stages))
}

/// The stages of a `CustomJoint`: its `SpatialTransform`'s axes,
/// translations first.
fn custom_joint_stages(ctx: &mut Ctx, j: &Elem, jname: &str) -> Result<Vec<Stage>, ModelError> {
    let st = j.child("SpatialTransform").ok_or_else(|| {
        err_at(
            ctx.files,
            j,
            format!("joint '{jname}'"),
            "CustomJoint without SpatialTransform",
        )
    })?;
    let mut by_name: HashMap<&str, &Elem> = HashMap::new();
    for t in st.children_named("TransformAxis") {
        by_name.insert(t.attr("name").unwrap_or(""), t);
    }
    let mut out = Vec::new();
    for label in [
        "translation1",
        "translation2",
        "translation3",
        "rotation1",
        "rotation2",
        "rotation3",
    ] {
        let Some(t) = by_name.get(label) else {
            continue;
        };
        if let Some(stage) = transform_axis_stage(ctx, t, jname, label)? {
            out.push(stage);
        }
    }
    Ok(out)
}

/// One `TransformAxis` as a stage, or `None` for an axis that moves nothing
/// (no coordinate, a zero constant) or is left out (reported).
fn transform_axis_stage(
    ctx: &mut Ctx,
    t: &Elem,
    jname: &str,
    label: &str,
) -> Result<Option<Stage>, ModelError> {
    let item = format!("joint '{jname}' {label}");
    let kind = if label.starts_with("rotation") {
        CoordinateKind::Rotational
    } else {
        CoordinateKind::Translational
    };
    let axis = child_numbers(ctx.files, t, &item, "axis", 3)?
        .map(|v| DVec3::new(v[0], v[1], v[2]))
        .unwrap_or(DVec3::Z);
    let names: Vec<String> = t
        .child_text("coordinates")
        .unwrap_or("")
        .split_whitespace()
        .map(str::to_string)
        .collect();
    // A zero axis that a coordinate turns has no direction (Simbody
    // normalises the axes of a CustomJoint's mobilizer): an error, not a
    // coordinate dropped. An axis no coordinate drives moves nothing and is
    // skipped.
    let Some(axis) = axis.try_normalize() else {
        if names.is_empty() {
            return Ok(None);
        }
        return Err(err_at(
            ctx.files,
            t.child("axis").unwrap_or(t),
            &item,
            format!(
                "axis has zero length, but coordinate(s) {} turn it",
                names.join(", ")
            ),
        ));
    };
    let f = axis_function(ctx, t, &item)?;
    let Some(source) = axis_source(ctx, &item, &names, f) else {
        return Ok(None);
    };
    Ok(Some(Stage {
        kind,
        axis,
        label: label.to_string(),
        source,
    }))
}

/// The axis's function of its coordinate, `None` for none or one we do not
/// read (reported; the axis then follows its coordinate one to one).
fn axis_function(
    ctx: &mut Ctx,
    t: &Elem,
    item: &str,
) -> Result<Option<ScalarFunction>, ModelError> {
    let Some(fe) = function_child(t) else {
        return Ok(None);
    };
    let mut notes = Vec::new();
    let f = convert(ctx.files, fe, item, &mut notes)?;
    ctx.notes.extend(notes);
    if f.is_none() {
        ctx.report.unsupported(format!(
            "{item}: function {} (the axis follows its coordinate one to one)",
            fe.tag
        ));
    }
    Ok(f)
}

/// What drives an axis turned by the coordinates `names` through `f`;
/// `None` when it moves nothing or is left out (reported).
fn axis_source(
    ctx: &mut Ctx,
    item: &str,
    names: &[String],
    f: Option<ScalarFunction>,
) -> Option<Source> {
    let source = match (names, f) {
        ([], Some(ScalarFunction::Polynomial(c))) if c.len() == 1 => {
            if c[0] == 0.0 {
                return None;
            }
            Source::Constant(c[0])
        }
        ([], _) => return None,
        ([name], None) => Source::Direct(name.clone()),
        ([name], Some(f)) if f.is_identity() => Source::Direct(name.clone()),
        ([_], Some(ScalarFunction::Polynomial(c))) if c.len() == 1 => {
            // A constant function of a coordinate: a fixed offset.
            if c[0] == 0.0 {
                return None;
            }
            Source::Constant(c[0])
        }
        ([name], Some(f)) => Source::Function(name.clone(), f),
        (many, _) => {
            ctx.report.unsupported(format!(
                "{item}: a function of {} coordinates ({}); axis left out",
                many.len(),
                many.join(", ")
            ));
            return None;
        }
    };
    Some(source)
}

/// A joint of the file with its resolved parent and child frames, waiting
/// to be placed.
struct Pending<'e> {
    elem: &'e Elem,
    name: String,
    parent: (String, Frame),
    child: (String, Frame),
}

/// The coordinates made so far, across joints.
#[derive(Default)]
struct CoordinateBook {
    /// (follower coordinate, driver name, function, joint name), resolved
    /// once every joint is placed.
    couplings: Vec<(usize, String, ScalarFunction, String)>,
    /// Declared coordinate name -> its index in the model.
    index: HashMap<String, usize>,
    /// Every coordinate name given, ours included.
    names: HashSet<String>,
    /// Declared coordinate name -> the joint declaring it.
    owner: HashMap<String, String>,
}

impl CoordinateBook {
    /// Records joint `p` as the owner of its `declared` coordinates.
    ///
    /// Coordinate names are one namespace in OpenSim models (the
    /// CoordinateSet, coupler constraints and muscles' moving path points
    /// name them): a name declared by two joints is an error naming both,
    /// not the second joint's coordinate becoming a follower of the first.
    fn claim(&mut self, ctx: &Ctx, p: &Pending, declared: &[Declared]) -> Result<(), ModelError> {
        for d in declared {
            if let Some(other) = self.owner.insert(d.name.clone(), p.name.clone()) {
                return Err(err_at(
                    ctx.files,
                    d.elem,
                    format!("coordinate '{}' of joint '{}'", d.name, p.name),
                    format!(
                        "joint '{other}' declares a coordinate of the same name; coordinate names must be unique"
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// Segments and coordinates from the joints, parents first.
pub fn build_tree(
    ctx: &mut Ctx,
    model: &mut Model,
    bodies: &[&Elem],
    joints: &[&Elem],
) -> Result<(), ModelError> {
    let pending = pending_joints(ctx, joints)?;
    let mut book = CoordinateBook::default();
    // Joints are placed parents first, the earliest in the file among those
    // whose parent is placed; joints wait by parent body name (one lookup
    // per joint, not a scan of the waiting ones per joint placed).
    let mut waiting: HashMap<&str, Vec<usize>> = HashMap::new();
    let mut ready = BinaryHeap::new();
    for (k, p) in pending.iter().enumerate() {
        if ctx.bodies.contains_key(&p.parent.0) {
            ready.push(Reverse(k));
        } else {
            waiting.entry(p.parent.0.as_str()).or_default().push(k);
        }
    }
    let mut placed = vec![false; pending.len()];
    while let Some(Reverse(k)) = ready.pop() {
        if std::mem::replace(&mut placed[k], true) {
            continue;
        }
        let p = &pending[k];
        if let Some(next) = waiting.remove(p.child.0.as_str()) {
            ready.extend(next.into_iter().map(Reverse));
        }
        place_joint(ctx, model, p, &mut book)?;
    }
    report_unplaced(ctx, &pending, &placed, bodies);
    resolve_couplings(ctx, model, book);
    Ok(())
}

/// The joints with their frames resolved, in file order; a second joint
/// onto the same child body (a closed loop) is reported and left out.
fn pending_joints<'e>(ctx: &mut Ctx, joints: &[&'e Elem]) -> Result<Vec<Pending<'e>>, ModelError> {
    let files = ctx.files;
    let mut pending = Vec::new();
    let mut child_of: HashMap<String, String> = HashMap::new();
    for &j in joints {
        let jname = j.attr("name").unwrap_or("").to_string();
        let item = format!("joint '{jname}'");
        let ps = j
            .child_text("socket_parent_frame")
            .ok_or_else(|| err_at(files, j, &item, "no socket_parent_frame"))?;
        let cs = j
            .child_text("socket_child_frame")
            .ok_or_else(|| err_at(files, j, &item, "no socket_child_frame"))?;
        let parent = ctx
            .frames
            .resolve(ps, Some(&jname))
            .ok_or_else(|| err_at(files, j, &item, format!("unknown parent frame '{ps}'")))?;
        let child = ctx
            .frames
            .resolve(cs, Some(&jname))
            .ok_or_else(|| err_at(files, j, &item, format!("unknown child frame '{cs}'")))?;
        if let Some(other) = child_of.get(&child.0) {
            ctx.report.unsupported(format!(
                "joint '{jname}': body '{}' already hangs from joint '{other}' (closed loops); joint left out",
                child.0
            ));
            continue;
        }
        child_of.insert(child.0.clone(), jname.clone());
        pending.push(Pending {
            elem: j,
            name: jname,
            parent,
            child,
        });
    }
    Ok(pending)
}

/// Adds the segment of joint `p` (its parent placed) with the coordinates
/// of its axes.
fn place_joint(
    ctx: &mut Ctx,
    model: &mut Model,
    p: &Pending,
    book: &mut CoordinateBook,
) -> Result<(), ModelError> {
    let parent_info = ctx.bodies[&p.parent.0].clone();
    let frame_in_parent = parent_info.seg_from_body.then(p.parent.1);
    let seg_index = model.segments.len();
    let declared = declared_coordinates(ctx, p.elem, &p.name)?;
    book.claim(ctx, p, &declared)?;
    let stages = stages_of(ctx, p.elem, &p.name, &declared)?.unwrap_or_default();
    let promote = promoted_stages(ctx, p, &declared, &stages);
    let mut axes = Vec::new();
    let (mut n_rot, mut n_trans) = (0, 0);
    for (si, s) in stages.into_iter().enumerate() {
        let source = match s.source {
            Source::Function(n, _) if promote.contains(&si) => Source::Direct(n),
            other => other,
        };
        let (kind, axis) = (s.kind, s.axis);
        let index = model.coordinates.len();
        let s = Stage { source, ..s };
        let coord = stage_coordinate(ctx, p, &declared, book, s, index, seg_index);
        if !book.names.insert(coord.name.clone()) {
            return Err(err_at(
                ctx.files,
                p.elem,
                format!("joint '{}'", p.name),
                format!("coordinate name '{}' used twice", coord.name),
            ));
        }
        match kind {
            CoordinateKind::Rotational => n_rot += 1,
            CoordinateKind::Translational => n_trans += 1,
        }
        model.coordinates.push(coord);
        axes.push((index, axis));
    }
    let kind = match (n_rot, n_trans) {
        (0, 0) => JointKind::Fixed,
        (1, 0) => JointKind::Revolute,
        (2, 0) => JointKind::Universal,
        (3, 0) => JointKind::Spherical,
        (0, 1) => JointKind::Prismatic,
        _ => JointKind::Custom,
    };
    model.segments.push(Segment {
        name: p.child.0.clone(),
        parent: Some(parent_info.segment),
        joint: Joint {
            kind,
            position_in_parent_m: frame_in_parent.pos,
            orientation_in_parent: frame_in_parent.rot,
            axes,
        },
        mass_kg: 1e-6,
        com_m: DVec3::ZERO,
        inertia_kg_m2: DMat3::from_diagonal(DVec3::splat(1e-9)),
        length_m: 0.01,
        long_axis: Axis::Y,
        length_group: None,
        visual: None,
        more_visuals: Vec::new(),
    });
    ctx.bodies.insert(
        p.child.0.clone(),
        BodyInfo {
            segment: seg_index,
            seg_from_body: p.child.1.inverse(),
        },
    );
    Ok(())
}

/// Stages whose function of a declared coordinate becomes that
/// coordinate's own axis: coordinates only reached through functions use
/// their first axis directly (our coordinates each turn one joint axis).
fn promoted_stages(
    ctx: &mut Ctx,
    p: &Pending,
    declared: &[Declared],
    stages: &[Stage],
) -> Vec<usize> {
    let direct: Vec<&str> = stages
        .iter()
        .filter_map(|s| match &s.source {
            Source::Direct(n) => Some(n.as_str()),
            _ => None,
        })
        .collect();
    let mut promote: Vec<usize> = Vec::new();
    for d in declared {
        if direct.contains(&d.name.as_str()) {
            continue;
        }
        if let Some(i) = stages
            .iter()
            .position(|s| matches!(&s.source, Source::Function(n, _) if *n == d.name))
        {
            promote.push(i);
            ctx.report.unsupported(format!(
                "joint '{}': coordinate '{}' moves {} only through a function; that axis follows it one to one",
                p.name, d.name, stages[i].label
            ));
        }
    }
    promote
}

/// The coordinate of stage `s` of joint `p`, at model index `index`, on
/// segment `seg_index`; a follower's coupling is booked for later.
fn stage_coordinate(
    ctx: &mut Ctx,
    p: &Pending,
    declared: &[Declared],
    book: &mut CoordinateBook,
    s: Stage,
    index: usize,
    seg_index: usize,
) -> Coordinate {
    let mut coord = Coordinate {
        name: String::new(),
        kind: s.kind,
        default_rad: 0.0,
        range_rad: None,
        locked: false,
        coupling: None,
        segment: seg_index,
    };
    match s.source {
        Source::Direct(name) => match book.index.entry(name.clone()) {
            std::collections::hash_map::Entry::Occupied(_) => {
                // Used on a second axis: a one-to-one follower.
                coord.name = format!("{}_{}", p.name, s.label);
                book.couplings.push((
                    index,
                    name,
                    ScalarFunction::Polynomial(vec![0.0, 1.0]),
                    p.name.clone(),
                ));
            }
            std::collections::hash_map::Entry::Vacant(slot) => {
                let d = declared.iter().find(|d| d.name == name);
                coord.name = name.clone();
                if let Some(d) = d {
                    coord.default_rad = d.default;
                    coord.range_rad = d.range;
                    coord.locked = d.locked;
                } else {
                    ctx.report.note(format!(
                        "joint '{}': axis {} names coordinate '{name}' not declared in the joint",
                        p.name, s.label
                    ));
                }
                slot.insert(index);
            }
        },
        Source::Function(name, f) => {
            coord.name = format!("{}_{}", p.name, s.label);
            book.couplings.push((index, name, f, p.name.clone()));
        }
        Source::Constant(v) => {
            coord.name = format!("{}_{}", p.name, s.label);
            coord.locked = true;
            coord.default_rad = v;
        }
    }
    coord
}

/// Reports the joints never placed and the bodies no joint reached.
fn report_unplaced(ctx: &mut Ctx, pending: &[Pending], placed: &[bool], bodies: &[&Elem]) {
    for p in pending
        .iter()
        .zip(placed)
        .filter(|(_, d)| !**d)
        .map(|(p, _)| p)
    {
        ctx.report.unsupported(format!(
            "joint '{}': its parent '{}' does not connect to ground; left out",
            p.name, p.parent.0
        ));
    }
    for b in bodies {
        let name = b.attr("name").unwrap_or("");
        if !ctx.bodies.contains_key(name) {
            ctx.report.unsupported(format!(
                "body '{name}': no joint connects it to ground; left out (with what is attached to it)"
            ));
        }
    }
}

/// Couples the booked followers to their drivers; a follower of an
/// unknown coordinate is locked at its default (reported).
fn resolve_couplings(ctx: &mut Ctx, model: &mut Model, book: CoordinateBook) {
    for (index, driver, f, joint) in book.couplings {
        let Some(&d) = book.index.get(&driver) else {
            ctx.report.unsupported(format!(
                "joint '{joint}': axis coordinate '{}' follows unknown coordinate '{driver}'; it stays at its default",
                model.coordinates[index].name
            ));
            model.coordinates[index].locked = true;
            continue;
        };
        model.coordinates[index].coupling = Some(Coupling {
            driver: d,
            function: f,
            mode: CouplingMode::Constraint,
        });
    }
}

/// `CoordinateCouplerConstraint`s into couplings; other constraints reported.
pub fn coupler_constraints(
    ctx: &mut Ctx,
    model: &mut Model,
    m: &Elem,
    mode: CouplingMode,
) -> Result<(), ModelError> {
    let Some(list) = m.child("ConstraintSet").and_then(|c| c.child("objects")) else {
        return Ok(());
    };
    for c in &list.children {
        let name = c.attr("name").unwrap_or("(unnamed)");
        let item = format!("constraint '{name}'");
        if c.tag != "CoordinateCouplerConstraint" {
            ctx.report
                .unsupported(format!("{item}: {} constraints", c.tag));
            continue;
        }
        let enforced = c
            .child_text("isEnforced")
            .map(|t| t == "true")
            .unwrap_or(true)
            && c.child_text("isDisabled") != Some("true");
        if !enforced {
            ctx.report.note(format!("{item} is not enforced; ignored"));
            continue;
        }
        let ind: Vec<&str> = c
            .child_text("independent_coordinate_names")
            .unwrap_or("")
            .split_whitespace()
            .collect();
        let dep = c
            .child_text("dependent_coordinate_name")
            .unwrap_or("")
            .trim();
        if ind.len() != 1 {
            ctx.report.unsupported(format!(
                "{item}: depends on {} independent coordinates (one is supported)",
                ind.len()
            ));
            continue;
        }
        let f = c
            .child("coupled_coordinates_function")
            .and_then(function_child)
            .ok_or_else(|| err_at(ctx.files, c, &item, "no coupled_coordinates_function"))?;
        let mut notes = Vec::new();
        let Some(f) = convert(ctx.files, f, &item, &mut notes)? else {
            ctx.report
                .unsupported(format!("{item}: function {}", f.tag));
            continue;
        };
        ctx.notes.extend(notes);
        let (Some(di), Some(ii)) = (model.coordinate_index(dep), model.coordinate_index(ind[0]))
        else {
            return Err(err_at(
                ctx.files,
                c,
                &item,
                format!("unknown coordinate '{dep}' or '{}'", ind[0]),
            ));
        };
        if di == ii {
            return Err(err_at(
                ctx.files,
                c,
                &item,
                format!("coordinate '{dep}' is coupled to itself"),
            ));
        }
        if model.coordinates[di].coupling.is_some()
            || model.coordinates[ii].coupling.is_some()
            || model
                .coordinates
                .iter()
                .any(|k| k.coupling.as_ref().is_some_and(|k| k.driver == di))
        {
            ctx.report.unsupported(format!(
                "{item}: chained couplings ('{dep}' or '{}' already coupled)",
                ind[0]
            ));
            continue;
        }
        model.coordinates[di].coupling = Some(Coupling {
            driver: ii,
            function: f,
            mode,
        });
    }
    Ok(())
}
