//! Validation of the nodes, wraps, muscles and default loads of a model file.

use super::context::{At, Ctx, Names};
use super::raw::{RawActive, RawModel, RawMoving, RawMovingComponent, RawMuscle, RawPathPoint};
use super::values::{finite3, function_from, unit};
use crate::model::error::ModelError;
use crate::model::types::*;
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
                unit(a)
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
    let paths = Paths {
        names,
        coordinates,
        wraps,
        wrap_ids: &wrap_ids,
    };
    let mut muscles = Vec::with_capacity(raw.muscles.len());
    let mut seen: HashSet<&str> = HashSet::new();
    for m in &raw.muscles {
        let at = ctx.at(m.span(), format!("muscle '{}'", m.get_ref().name));
        let m = m.get_ref();
        if m.name.trim().is_empty() {
            return Err(at.err("empty name"));
        }
        if !seen.insert(m.name.as_str()) {
            return Err(at.err("duplicate muscle name"));
        }
        let (strength_n, min_activation) = muscle_values(m, &at)?;
        let (path, path_wraps) = paths.of(m, &at)?;
        if path.windows(2).any(|w| {
            w[0].segment == w[1].segment
                && w[0].moving.is_none()
                && w[1].moving.is_none()
                && w[0].position_m.distance(w[1].position_m) < 1e-9
        }) {
            return Err(at.err("two consecutive path points coincide"));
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

/// A muscle's region, point count, strength, fatigue rate and minimum
/// activation checked; returns the strength (N) and the minimum activation.
fn muscle_values(m: &RawMuscle, at: &At) -> Result<(f64, f64), ModelError> {
    if m.region.trim().is_empty() {
        return Err(at.err("empty region"));
    }
    let n_points = m.path.iter().filter(|p| p.wrap.is_none()).count();
    if n_points < 2 {
        return Err(at.err(format!(
            "a muscle needs at least two path points (origin and insertion), got {n_points}"
        )));
    }
    let strength_n = muscle_strength(m).map_err(|msg| at.err(msg))?;
    if let Some(a) = m.fatigue_rate_per_percent {
        if !(a.is_finite() && a >= 0.0) {
            return Err(at.err("fatigue_rate_per_percent must be a non-negative number"));
        }
    }
    let min_activation = m.min_activation.unwrap_or(0.0);
    if !(min_activation.is_finite() && (0.0..1.0).contains(&min_activation)) {
        return Err(at.err(format!(
            "min_activation {min_activation} must be at least 0 and below 1"
        )));
    }
    Ok((strength_n, min_activation))
}

/// What reading a muscle path resolves names against.
struct Paths<'a> {
    names: &'a Names,
    coordinates: &'a [Coordinate],
    wraps: &'a [WrapObject],
    wrap_ids: &'a HashMap<&'a str, usize>,
}

impl Paths<'_> {
    /// The path points and the wraps between them, in file order.
    fn of(&self, m: &RawMuscle, at: &At) -> Result<(Vec<PathPoint>, Vec<PathWrap>), ModelError> {
        let mut path: Vec<PathPoint> = Vec::with_capacity(m.path.len());
        let mut path_wraps: Vec<PathWrap> = Vec::new();
        for (k, p) in m.path.iter().enumerate() {
            let entry = |msg: String| at.err(format!("path entry {}: {msg}", k + 1));
            match &p.wrap {
                Some(wname) => {
                    let last = k + 1 == m.path.len();
                    let w = self.wrap_entry(p, wname, path.len(), last, &path_wraps, &entry)?;
                    path_wraps.push(w);
                }
                None => path.push(self.point_entry(p, &entry)?),
            }
        }
        Ok((path, path_wraps))
    }

    /// A wrap entry after `points` path points; `last`: the path's last
    /// entry.
    fn wrap_entry(
        &self,
        p: &RawPathPoint,
        wname: &str,
        points: usize,
        last: bool,
        path_wraps: &[PathWrap],
        entry: &impl Fn(String) -> ModelError,
    ) -> Result<PathWrap, ModelError> {
        if p.segment.is_some() || p.position_m.is_some() || p.active.is_some() || p.moving.is_some()
        {
            return Err(entry(
                "a wrap entry takes only `wrap`, `side_segment` and `side_m`".into(),
            ));
        }
        let wrap = *self
            .wrap_ids
            .get(wname)
            .ok_or_else(|| entry(format!("unknown wrap '{wname}'")))?;
        if points == 0 || last {
            return Err(entry(format!(
                "wrap '{wname}' must lie between two path points"
            )));
        }
        let after_point = points - 1;
        if path_wraps.iter().any(|w| w.after_point == after_point) {
            return Err(entry(
                "two wraps between the same path points (at most one per gap)".into(),
            ));
        }
        let side = match (&p.side_segment, p.side_m) {
            (None, None) => None,
            (seg, Some(pos)) => {
                let segment = match seg {
                    None => self.wraps[wrap].segment,
                    Some(s) => self
                        .names
                        .segment(s)
                        .ok_or_else(|| entry(format!("unknown segment '{s}'")))?,
                };
                let position_m =
                    finite3(pos).ok_or_else(|| entry("side_m must be finite".into()))?;
                Some(SidePoint {
                    segment,
                    position_m,
                })
            }
            (Some(_), None) => return Err(entry("side_segment needs side_m".into())),
        };
        Ok(PathWrap {
            after_point,
            wrap,
            side,
        })
    }

    /// A path point: fixed, conditional (`active`) or moving.
    fn point_entry(
        &self,
        p: &RawPathPoint,
        entry: &impl Fn(String) -> ModelError,
    ) -> Result<PathPoint, ModelError> {
        if p.side_segment.is_some() || p.side_m.is_some() {
            return Err(entry(
                "side_segment and side_m belong to a wrap entry".into(),
            ));
        }
        let seg_name = p
            .segment
            .as_ref()
            .ok_or_else(|| entry("a path point needs `segment` (or the entry `wrap`)".into()))?;
        let segment = self
            .names
            .segment(seg_name)
            .ok_or_else(|| entry(format!("unknown segment '{seg_name}'")))?;
        let position_m = match p.position_m {
            Some(v) => finite3(v).ok_or_else(|| entry("position_m must be finite".into()))?,
            None if p.moving.is_some() => DVec3::ZERO,
            None => return Err(entry("a path point needs position_m".into())),
        };
        let active = match &p.active {
            None => None,
            Some(a) => Some(self.active_range(a, entry)?),
        };
        let moving = match &p.moving {
            None => None,
            Some(mv) => Some(self.moving_point(mv, entry)?),
        };
        Ok(PathPoint {
            segment,
            position_m,
            active,
            moving,
        })
    }

    /// The coordinate range (SI units) over which a conditional point is on
    /// the path.
    fn active_range(
        &self,
        a: &RawActive,
        entry: &impl Fn(String) -> ModelError,
    ) -> Result<ActiveRange, ModelError> {
        let coordinate = self
            .names
            .coordinate(&a.coordinate)
            .ok_or_else(|| entry(format!("unknown coordinate '{}'", a.coordinate)))?;
        let kind = self.coordinates[coordinate].kind;
        let (range, conv): ([f64; 2], fn(f64) -> f64) = match (kind, a.range_deg, a.range_m) {
            (CoordinateKind::Rotational, Some(r), None) => (r, f64::to_radians),
            (CoordinateKind::Translational, None, Some(r)) => (r, |v| v),
            _ => {
                return Err(entry(
                    "active needs range_deg (rotational coordinate) or range_m (translational)"
                        .into(),
                ))
            }
        };
        if !(range[0].is_finite() && range[1].is_finite() && range[0] <= range[1]) {
            return Err(entry("active range must be finite, lower first".into()));
        }
        Ok(ActiveRange {
            coordinate,
            min: conv(range[0]),
            max: conv(range[1]),
        })
    }

    /// The functions of coordinates that move a point, per axis.
    fn moving_point(
        &self,
        mv: &RawMoving,
        entry: &impl Fn(String) -> ModelError,
    ) -> Result<MovingPoint, ModelError> {
        let names = self.names;
        let comps = [
            moving_component(&mv.x, names).map_err(|e| entry(format!("moving.x: {e}")))?,
            moving_component(&mv.y, names).map_err(|e| entry(format!("moving.y: {e}")))?,
            moving_component(&mv.z, names).map_err(|e| entry(format!("moving.z: {e}")))?,
        ];
        if comps.iter().all(Option::is_none) {
            return Err(entry("moving needs at least one of x, y, z".into()));
        }
        Ok(MovingPoint { components: comps })
    }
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

fn muscle_strength(m: &RawMuscle) -> Result<f64, String> {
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
