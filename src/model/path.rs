//! A muscle's path at one pose: the active path points (conditional points
//! dropped, moving points placed), the wrap tangent points between them, the
//! length, and the analytic length gradient.

use super::pose::Pose;
use super::types::*;
use super::wrap::{frame_with_z, wrap, WrapGeometry, WrapSolution};
use glam::{DMat3, DVec3};

/// Angle between drawn points along a wrap arc (radians): 5 degrees.
pub const ARC_STEP_RAD: f64 = std::f64::consts::PI / 36.0;

/// A point the path passes through: a path point or a wrap tangent point,
/// fixed to `segment` at `local_m`.
#[derive(Debug, Clone, PartialEq)]
pub struct Anchor {
    pub segment: usize,
    pub local_m: DVec3,
    pub world: DVec3,
    /// Index into the muscle's `path` for path points; `None` for tangent points.
    pub point: Option<usize>,
}

/// A muscle's path at one pose.
#[derive(Debug, Clone, PartialEq)]
pub struct ResolvedPath {
    /// Index of the muscle in the model.
    pub muscle: usize,
    pub anchors: Vec<Anchor>,
    /// Wraps in contact: (index k of the anchor where the arc starts, the
    /// arc runs to anchor k + 1, the solution).
    pub arcs: Vec<(usize, WrapSolution)>,
    pub length_m: f64,
}

impl ResolvedPath {
    /// World polyline with points along the arcs about every `step_rad`.
    pub fn polyline(&self, step_rad: f64) -> Vec<DVec3> {
        let mut out = Vec::with_capacity(self.anchors.len() + 8 * self.arcs.len());
        for (k, a) in self.anchors.iter().enumerate() {
            out.push(a.world);
            if let Some((_, sol)) = self.arcs.iter().find(|(start, _)| *start == k) {
                out.extend(sol.arc_points(step_rad));
            }
        }
        out
    }

    fn is_arc(&self, k: usize) -> bool {
        self.arcs.iter().any(|(start, _)| *start == k)
    }
}

/// Where a path point lies in its segment frame at coordinates `q`.
pub fn point_local(point: &PathPoint, q: &[f64]) -> DVec3 {
    let mut p = point.position_m;
    if let Some(moving) = &point.moving {
        for (k, comp) in moving.components.iter().enumerate() {
            if let Some((c, f)) = comp {
                p[k] = f.eval(q.get(*c).copied().unwrap_or(0.0)).0;
            }
        }
    }
    p
}

fn is_active(point: &PathPoint, q: &[f64]) -> bool {
    match &point.active {
        None => true,
        Some(r) => q
            .get(r.coordinate)
            .is_some_and(|&v| v >= r.min && v <= r.max),
    }
}

/// The wrap geometry of a wrap object at a pose.
pub fn wrap_geometry(pose: &Pose, w: &WrapObject) -> WrapGeometry {
    let frame = pose.world_from_segment[w.segment];
    let rotation: DMat3 = match w.shape {
        WrapShape::Sphere => frame.matrix3,
        WrapShape::Cylinder => frame.matrix3 * frame_with_z(w.axis),
    };
    WrapGeometry {
        shape: w.shape,
        centre: frame.transform_point3(w.position_m),
        rotation,
        radius_m: w.radius_m,
    }
}

/// Resolve a muscle's path at a pose.
pub fn resolve_path(model: &Model, pose: &Pose, muscle: usize) -> ResolvedPath {
    let Some(m) = model.muscles.get(muscle) else {
        return ResolvedPath {
            muscle,
            anchors: Vec::new(),
            arcs: Vec::new(),
            length_m: 0.0,
        };
    };
    let q = &pose.q;
    let active: Vec<usize> = (0..m.path.len())
        .filter(|&k| is_active(&m.path[k], q))
        .collect();
    let mut anchors: Vec<Anchor> = Vec::with_capacity(active.len() + 2 * m.wraps.len());
    let mut arcs = Vec::new();
    let mut length_m = 0.0;
    let anchor_of = |k: usize| {
        let p = &m.path[k];
        let local_m = point_local(p, q);
        Anchor {
            segment: p.segment,
            local_m,
            world: pose.point_world(p.segment, local_m),
            point: Some(k),
        }
    };
    for (n, &k) in active.iter().enumerate() {
        let here = anchor_of(k);
        if let (Some(prev), Some(&kp)) =
            (anchors.last(), n.checked_sub(1).and_then(|i| active.get(i)))
        {
            let x0: DVec3 = prev.world;
            let x1 = here.world;
            let gap_wrap = m
                .wraps
                .iter()
                .find(|w| w.after_point >= kp && w.after_point < k);
            let solved = gap_wrap.and_then(|pw| {
                let w = model.wraps.get(pw.wrap)?;
                let g = wrap_geometry(pose, w);
                let side = pw
                    .side
                    .as_ref()
                    .map(|s| pose.point_world(s.segment, s.position_m));
                wrap(x0, x1, &g, side).map(|sol| (w.segment, sol))
            });
            match solved {
                Some((seg, sol)) => {
                    let inv = pose.world_from_segment[seg].inverse();
                    length_m +=
                        x0.distance(sol.tangent_in) + sol.arc_m + sol.tangent_out.distance(x1);
                    anchors.push(Anchor {
                        segment: seg,
                        local_m: inv.transform_point3(sol.tangent_in),
                        world: sol.tangent_in,
                        point: None,
                    });
                    arcs.push((anchors.len() - 1, sol));
                    anchors.push(Anchor {
                        segment: seg,
                        local_m: inv.transform_point3(sol.tangent_out),
                        world: sol.tangent_out,
                        point: None,
                    });
                }
                None => length_m += x0.distance(x1),
            }
        }
        anchors.push(here);
    }
    ResolvedPath {
        muscle,
        anchors,
        arcs,
        length_m,
    }
}

/// Velocity of an anchor per unit rate of coordinate `j` (world), from the
/// segment motion and, for moving path points, the point's own motion.
/// `carried`: coordinate `j`'s segment is the anchor's or one of its
/// ancestors (see [`Chain`]).
fn anchor_velocity(
    model: &Model,
    pose: &Pose,
    muscle: &Muscle,
    a: &Anchor,
    j: usize,
    carried: bool,
) -> DVec3 {
    let mut v = if carried {
        carried_velocity(model, pose, j, a.world)
    } else {
        DVec3::ZERO
    };
    if let Some(moving) = a
        .point
        .and_then(|k| muscle.path.get(k))
        .and_then(|p| p.moving.as_ref())
    {
        let rot = pose.world_from_segment[a.segment].matrix3;
        for (k, comp) in moving.components.iter().enumerate() {
            if let Some((c, f)) = comp {
                if *c == j {
                    let slope = f.eval(pose.q.get(j).copied().unwrap_or(0.0)).1;
                    let mut e = DVec3::ZERO;
                    e[k] = slope;
                    v += rot * e;
                }
            }
        }
    }
    v
}

/// The velocity (per unit speed of coordinate `j`) of the point at `world`
/// on a segment `j` carries: `axis x (point - origin)` for a rotation, the
/// axis for a translation (added to zero, as `anchor_velocity` sums).
#[inline]
fn carried_velocity(model: &Model, pose: &Pose, j: usize, world: DVec3) -> DVec3 {
    let axis = pose.coordinate_axis_world[j];
    DVec3::ZERO
        + match model.coordinates[j].kind {
            CoordinateKind::Rotational => axis.cross(world - pose.coordinate_origin_world[j]),
            CoordinateKind::Translational => axis,
        }
}

fn is_moving(muscle: &Muscle, a: &Anchor) -> bool {
    a.point
        .and_then(|k| muscle.path.get(k))
        .is_some_and(|p| p.moving.is_some())
}

/// The anchor is a moving path point with a component driven by `j`.
fn point_follows(muscle: &Muscle, a: &Anchor, j: usize) -> bool {
    a.point
        .and_then(|k| muscle.path.get(k))
        .and_then(|p| p.moving.as_ref())
        .is_some_and(|mv| mv.components.iter().flatten().any(|(c, _)| *c == j))
}

/// The segments from one segment up to the root, as a mask over the model's
/// segments: a coordinate carries an anchor when its segment is in the
/// anchor's chain. Marked once per anchor instead of walking the chain once
/// per coordinate (that walk was most of a moment-arm evaluation).
#[derive(Default)]
pub(super) struct Chain(Vec<bool>);

impl Chain {
    /// The chain of `segment` alone.
    pub(super) fn mark(&mut self, model: &Model, segment: usize) {
        self.0.clear();
        self.add(model, segment);
    }

    /// `segment`'s chain added to the segments marked already.
    pub(super) fn add(&mut self, model: &Model, segment: usize) {
        self.0.resize(model.segments.len(), false);
        let mut cur = Some(segment);
        while let Some(s) = cur {
            match self.0.get_mut(s) {
                // Marked already (its ancestors too), or a cycle: stop there.
                Some(seen) if !*seen => *seen = true,
                _ => break,
            }
            cur = model.segments.get(s).and_then(|seg| seg.parent);
        }
    }

    pub(super) fn carries(&self, segment: usize) -> bool {
        self.0.get(segment).copied().unwrap_or(false)
    }
}

/// dL/dq_j for every coordinate (partial derivatives) of a resolved path.
/// The tangent points are held on their wrap's segment: the wrapped path is
/// a shortest path, so sliding them along the surface does not change its
/// length to first order.
pub fn length_gradient(model: &Model, pose: &Pose, path: &ResolvedPath) -> Vec<f64> {
    let mut out = Vec::new();
    length_gradient_over(model, pose, path, 0..model.coordinates.len(), &mut out);
    out
}

/// [`length_gradient`] into `out` with only the derivatives by
/// `coordinates` computed (the others 0): given the coordinates the
/// muscle's path reads (`MomentArmCache::reads`), the same numbers, since
/// no other coordinate moves an anchor; on the trunk a muscle reads a
/// fraction of the model's.
pub(super) fn length_gradient_over(
    model: &Model,
    pose: &Pose,
    path: &ResolvedPath,
    coordinates: impl Iterator<Item = usize> + Clone,
    out: &mut Vec<f64>,
) {
    out.clear();
    out.resize(model.coordinates.len(), 0.0);
    let Some(m) = model.muscles.get(path.muscle) else {
        return;
    };
    let (mut chain_a, mut chain_b) = (Chain::default(), Chain::default());
    // The segments whose chains `chain_a` and `chain_b` hold: a stretch's
    // far end is the next one's near end, whose chain is then kept.
    let (mut held_a, mut held_b) = (None, None);
    for k in 0..path.anchors.len().saturating_sub(1) {
        if path.is_arc(k) {
            continue;
        }
        let (a, b) = (&path.anchors[k], &path.anchors[k + 1]);
        let d = b.world - a.world;
        let len = d.length();
        if len < 1e-12 {
            continue;
        }
        // (Whether the ends are moving points is asked once per stretch, not
        // once per coordinate: only a moving point can follow one.)
        let (a_moving, b_moving) = (is_moving(m, a), is_moving(m, b));
        let rigid = a.segment == b.segment && !a_moving && !b_moving;
        if rigid {
            continue;
        }
        let u = d / len;
        if held_a != Some(a.segment) {
            if held_b == Some(a.segment) {
                std::mem::swap(&mut chain_a, &mut chain_b);
                std::mem::swap(&mut held_a, &mut held_b);
            } else {
                chain_a.mark(model, a.segment);
                held_a = Some(a.segment);
            }
        }
        if held_b != Some(b.segment) {
            chain_b.mark(model, b.segment);
            held_b = Some(b.segment);
        }
        if !a_moving && !b_moving {
            // Fixed points (most stretches): an end moves with coordinate
            // `j` exactly when `j` carries it, and the stretch changes
            // length when `j` carries one end but not the other (the loop
            // below, without its questions about moving points).
            for j in coordinates.clone() {
                let (Some(out_j), Some(coordinate)) = (out.get_mut(j), model.coordinates.get(j))
                else {
                    continue;
                };
                let (ca, cb) = (
                    chain_a.carries(coordinate.segment),
                    chain_b.carries(coordinate.segment),
                );
                if ca == cb {
                    continue;
                }
                let va = if ca {
                    carried_velocity(model, pose, j, a.world)
                } else {
                    DVec3::ZERO
                };
                let vb = if cb {
                    carried_velocity(model, pose, j, b.world)
                } else {
                    DVec3::ZERO
                };
                *out_j += u.dot(vb - va);
            }
            continue;
        }
        for j in coordinates.clone() {
            let (Some(out_j), Some(coordinate)) = (out.get_mut(j), model.coordinates.get(j)) else {
                continue;
            };
            let segment = coordinate.segment;
            let (ca, cb) = (chain_a.carries(segment), chain_b.carries(segment));
            let ma = ca || (a_moving && point_follows(m, a, j));
            let mb = cb || (b_moving && point_follows(m, b, j));
            // Both ends carried rigidly by the same DOF: the stretch keeps
            // its length (skipped so the moment arm is exactly zero).
            if ma == mb && (!ma || (!a_moving && !b_moving)) {
                continue;
            }
            // An end that is not a moving point moves only when carried.
            let va = if !ma {
                DVec3::ZERO
            } else if a_moving {
                anchor_velocity(model, pose, m, a, j, ca)
            } else {
                carried_velocity(model, pose, j, a.world)
            };
            let vb = if !mb {
                DVec3::ZERO
            } else if b_moving {
                anchor_velocity(model, pose, m, b, j, cb)
            } else {
                carried_velocity(model, pose, j, b.world)
            };
            *out_j += u.dot(vb - va);
        }
    }
}
