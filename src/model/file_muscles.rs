//! Validation of the nodes, wraps, muscles and default loads of a model file.

use super::error::ModelError;
use super::file::{finite3, function_from, Ctx, Names, RawModel, RawMovingComponent};
use super::types::*;
use glam::{DQuat, DVec3, EulerRot};
use std::collections::{HashMap, HashSet};

pub(super) fn validate_nodes(
    raw: &RawModel,
    ctx: &Ctx,
    names: &Names,
) -> Result<Vec<Node>, ModelError> {
    let mut nodes = Vec::with_capacity(raw.nodes.len());
    let mut seen: HashSet<&str> = HashSet::new();
    for n in &raw.nodes {
        let span = n.span();
        let n = n.get_ref();
        let item = format!("node '{}'", n.name);
        if n.name.trim().is_empty() {
            return Err(ctx.err(&span, item, "empty name"));
        }
        if !seen.insert(n.name.as_str()) {
            return Err(ctx.err(&span, item, "duplicate node name"));
        }
        let segment = names.segment(&n.segment).ok_or_else(|| {
            ctx.err(
                &span,
                item.clone(),
                format!("unknown segment '{}'", n.segment),
            )
        })?;
        let position_m = finite3(n.position_m)
            .ok_or_else(|| ctx.err(&span, item.clone(), "position_m must be finite"))?;
        nodes.push(Node {
            name: n.name.clone(),
            segment,
            position_m,
        });
    }
    Ok(nodes)
}

pub(super) fn validate_wraps(
    raw: &RawModel,
    ctx: &Ctx,
    names: &Names,
) -> Result<Vec<WrapObject>, ModelError> {
    let mut wraps = Vec::with_capacity(raw.wraps.len());
    let mut seen: HashSet<&str> = HashSet::new();
    for w in &raw.wraps {
        let span = w.span();
        let w = w.get_ref();
        let item = format!("wrap '{}'", w.name);
        if w.name.trim().is_empty() {
            return Err(ctx.err(&span, item, "empty name"));
        }
        if !seen.insert(w.name.as_str()) {
            return Err(ctx.err(&span, item, "duplicate wrap name"));
        }
        let segment = names.segment(&w.segment).ok_or_else(|| {
            ctx.err(
                &span,
                item.clone(),
                format!("unknown segment '{}'", w.segment),
            )
        })?;
        let position_m = finite3(w.position_m)
            .ok_or_else(|| ctx.err(&span, item.clone(), "position_m must be finite"))?;
        if !(w.radius_m.is_finite() && w.radius_m > 0.0) {
            return Err(ctx.err(
                &span,
                item,
                format!("radius_m must be positive, got {}", w.radius_m),
            ));
        }
        let axis = match (w.axis, w.orientation_deg) {
            (Some(_), Some(_)) => {
                return Err(ctx.err(&span, item, "give axis or orientation_deg, not both"))
            }
            (Some(a), None) => {
                let a = finite3(a).filter(|a| a.length() > 1e-9).ok_or_else(|| {
                    ctx.err(&span, item.clone(), "axis must be finite and non-zero")
                })?;
                super::file::unit(a)
            }
            (None, Some(o)) => {
                let o = finite3(o).ok_or_else(|| {
                    ctx.err(&span, item.clone(), "orientation_deg must be finite")
                })?;
                DQuat::from_euler(
                    EulerRot::XYZ,
                    o.x.to_radians(),
                    o.y.to_radians(),
                    o.z.to_radians(),
                ) * DVec3::Z
            }
            (None, None) => DVec3::Z,
        };
        if let Some(l) = w.length_m {
            if !(l.is_finite() && l > 0.0) {
                return Err(ctx.err(&span, item, "length_m must be positive"));
            }
        }
        wraps.push(WrapObject {
            name: w.name.clone(),
            segment,
            shape: w.shape,
            position_m,
            axis,
            radius_m: w.radius_m,
            length_m: w.length_m,
        });
    }
    Ok(wraps)
}

fn moving_component(
    c: &Option<RawMovingComponent>,
    names: &Names,
) -> Result<Option<(usize, ScalarFunction)>, String> {
    let Some(c) = c else { return Ok(None) };
    let coord = names
        .coordinate(&c.coordinate)
        .ok_or_else(|| format!("unknown coordinate '{}'", c.coordinate))?;
    let f = function_from(&c.polynomial, &c.spline, &c.piecewise_linear)?;
    Ok(Some((coord, f)))
}

pub(super) fn validate_muscles(
    raw: &RawModel,
    ctx: &Ctx,
    names: &Names,
    coordinates: &[Coordinate],
    wraps: &[WrapObject],
) -> Result<Vec<Muscle>, ModelError> {
    let wrap_ids: HashMap<&str, usize> = wraps
        .iter()
        .enumerate()
        .map(|(i, w)| (w.name.as_str(), i))
        .collect();
    let mut muscles = Vec::with_capacity(raw.muscles.len());
    let mut seen: HashSet<&str> = HashSet::new();
    for m in &raw.muscles {
        let span = m.span();
        let m = m.get_ref();
        let item = format!("muscle '{}'", m.name);
        if m.name.trim().is_empty() {
            return Err(ctx.err(&span, item, "empty name"));
        }
        if !seen.insert(m.name.as_str()) {
            return Err(ctx.err(&span, item, "duplicate muscle name"));
        }
        if m.region.trim().is_empty() {
            return Err(ctx.err(&span, item, "empty region"));
        }
        let n_points = m.path.iter().filter(|p| p.wrap.is_none()).count();
        if n_points < 2 {
            return Err(ctx.err(
                &span,
                item,
                format!(
                    "a muscle needs at least two path points (origin and insertion), got {n_points}"
                ),
            ));
        }
        let strength_n = muscle_strength(m).map_err(|msg| ctx.err(&span, item.clone(), msg))?;
        if let Some(a) = m.fatigue_rate_per_percent {
            if !(a.is_finite() && a >= 0.0) {
                return Err(ctx.err(
                    &span,
                    item,
                    "fatigue_rate_per_percent must be a non-negative number",
                ));
            }
        }
        let min_activation = m.min_activation.unwrap_or(0.0);
        if !(min_activation.is_finite() && (0.0..1.0).contains(&min_activation)) {
            return Err(ctx.err(
                &span,
                item,
                format!("min_activation {min_activation} must be at least 0 and below 1"),
            ));
        }
        let mut path = Vec::with_capacity(n_points);
        let mut path_wraps: Vec<PathWrap> = Vec::new();
        for (k, p) in m.path.iter().enumerate() {
            let at =
                |msg: String| ctx.err(&span, item.clone(), format!("path entry {}: {msg}", k + 1));
            if let Some(wname) = &p.wrap {
                if p.segment.is_some()
                    || p.position_m.is_some()
                    || p.active.is_some()
                    || p.moving.is_some()
                {
                    return Err(at(
                        "a wrap entry takes only `wrap`, `side_segment` and `side_m`".into(),
                    ));
                }
                let wrap = *wrap_ids
                    .get(wname.as_str())
                    .ok_or_else(|| at(format!("unknown wrap '{wname}'")))?;
                if path.is_empty() || k + 1 == m.path.len() {
                    return Err(at(format!(
                        "wrap '{wname}' must lie between two path points"
                    )));
                }
                let after_point = path.len() - 1;
                if path_wraps.iter().any(|w| w.after_point == after_point) {
                    return Err(at(
                        "two wraps between the same path points (at most one per gap)".into(),
                    ));
                }
                let side = match (&p.side_segment, p.side_m) {
                    (None, None) => None,
                    (seg, Some(pos)) => {
                        let segment = match seg {
                            None => wraps[wrap].segment,
                            Some(s) => names
                                .segment(s)
                                .ok_or_else(|| at(format!("unknown segment '{s}'")))?,
                        };
                        let position_m =
                            finite3(pos).ok_or_else(|| at("side_m must be finite".into()))?;
                        Some(SidePoint {
                            segment,
                            position_m,
                        })
                    }
                    (Some(_), None) => return Err(at("side_segment needs side_m".into())),
                };
                path_wraps.push(PathWrap {
                    after_point,
                    wrap,
                    side,
                });
                continue;
            }
            if p.side_segment.is_some() || p.side_m.is_some() {
                return Err(at("side_segment and side_m belong to a wrap entry".into()));
            }
            let seg_name = p
                .segment
                .as_ref()
                .ok_or_else(|| at("a path point needs `segment` (or the entry `wrap`)".into()))?;
            let segment = names
                .segment(seg_name)
                .ok_or_else(|| at(format!("unknown segment '{seg_name}'")))?;
            let position_m = match p.position_m {
                Some(v) => finite3(v).ok_or_else(|| at("position_m must be finite".into()))?,
                None if p.moving.is_some() => DVec3::ZERO,
                None => return Err(at("a path point needs position_m".into())),
            };
            let active = match &p.active {
                None => None,
                Some(a) => {
                    let coordinate = names
                        .coordinate(&a.coordinate)
                        .ok_or_else(|| at(format!("unknown coordinate '{}'", a.coordinate)))?;
                    let kind = coordinates[coordinate].kind;
                    let (range, conv): ([f64; 2], fn(f64) -> f64) = match (kind, a.range_deg, a.range_m) {
                        (CoordinateKind::Rotational, Some(r), None) => (r, f64::to_radians),
                        (CoordinateKind::Translational, None, Some(r)) => (r, |v| v),
                        _ => {
                            return Err(at(
                                "active needs range_deg (rotational coordinate) or range_m (translational)".into(),
                            ))
                        }
                    };
                    if !(range[0].is_finite() && range[1].is_finite() && range[0] <= range[1]) {
                        return Err(at("active range must be finite, lower first".into()));
                    }
                    Some(ActiveRange {
                        coordinate,
                        min: conv(range[0]),
                        max: conv(range[1]),
                    })
                }
            };
            let moving = match &p.moving {
                None => None,
                Some(mv) => {
                    let comps = [
                        moving_component(&mv.x, names).map_err(|e| at(format!("moving.x: {e}")))?,
                        moving_component(&mv.y, names).map_err(|e| at(format!("moving.y: {e}")))?,
                        moving_component(&mv.z, names).map_err(|e| at(format!("moving.z: {e}")))?,
                    ];
                    if comps.iter().all(Option::is_none) {
                        return Err(at("moving needs at least one of x, y, z".into()));
                    }
                    Some(MovingPoint { components: comps })
                }
            };
            path.push(PathPoint {
                segment,
                position_m,
                active,
                moving,
            });
        }
        if path.windows(2).any(|w| {
            w[0].segment == w[1].segment
                && w[0].moving.is_none()
                && w[1].moving.is_none()
                && w[0].position_m.distance(w[1].position_m) < 1e-9
        }) {
            return Err(ctx.err(&span, item, "two consecutive path points coincide"));
        }
        muscles.push(Muscle {
            name: m.name.clone(),
            side: m.side,
            region: m.region.clone(),
            endurance_joint: m.endurance_joint.clone(),
            strength_n,
            fatigue_rate_per_percent: m.fatigue_rate_per_percent,
            min_activation,
            path,
            wraps: path_wraps,
        });
    }
    Ok(muscles)
}

pub(super) fn validate_loads(
    raw: &RawModel,
    ctx: &Ctx,
    nodes: &[Node],
) -> Result<Vec<NodeLoad>, ModelError> {
    let node_ids: HashMap<&str, usize> = nodes
        .iter()
        .enumerate()
        .map(|(i, n)| (n.name.as_str(), i))
        .collect();
    let mut default_loads = Vec::with_capacity(raw.default_loads.len());
    for l in &raw.default_loads {
        let span = l.span();
        let l = l.get_ref();
        let item = format!("default load at node '{}'", l.node);
        let node = *node_ids
            .get(l.node.as_str())
            .ok_or_else(|| ctx.err(&span, item.clone(), "unknown node"))?;
        let force_n = finite3(l.force_n)
            .ok_or_else(|| ctx.err(&span, item.clone(), "force_n must be finite"))?;
        let torque_n_m = finite3(l.torque_n_m)
            .ok_or_else(|| ctx.err(&span, item.clone(), "torque_n_m must be finite"))?;
        default_loads.push(NodeLoad {
            node,
            force_n,
            torque_n_m,
            frame: l.frame,
        });
    }
    Ok(default_loads)
}

fn muscle_strength(m: &super::file::RawMuscle) -> Result<f64, String> {
    let scale = m.strength_scale.unwrap_or(1.0);
    if !(scale.is_finite() && scale > 0.0) {
        return Err("strength_scale must be positive".into());
    }
    let f0 = match (m.f0_n, m.pcsa_cm2, m.specific_tension_n_cm2) {
        (Some(f0), None, None) => f0,
        (None, Some(pcsa), Some(sigma)) => {
            if !(pcsa.is_finite() && pcsa > 0.0 && sigma.is_finite() && sigma > 0.0) {
                return Err("pcsa_cm2 and specific_tension_n_cm2 must be positive".into());
            }
            pcsa * sigma
        }
        (None, None, None) => {
            return Err(
                "strength missing: give f0_n, or pcsa_cm2 with specific_tension_n_cm2".into(),
            )
        }
        (Some(_), _, _) => {
            return Err("give either f0_n or pcsa_cm2 with specific_tension_n_cm2, not both".into())
        }
        _ => return Err("pcsa_cm2 and specific_tension_n_cm2 must be given together".into()),
    };
    let f = f0 * scale;
    if !(f.is_finite() && f > 0.0) {
        return Err(format!("strength must be positive and finite, got {f}"));
    }
    Ok(f)
}
