//! Wrapping over spheres and cylinders: lengths against closed forms, side
//! selection, inside wraps, drawn arcs on the surface, and analytic moment
//! arms against central differences of the wrapped length.

use glam::{DMat3, DVec3};
use myofatigue::model::{
    kinematics::{moment_arm_numeric, muscle_path, total_moment_arm_numeric, total_moment_arms},
    load_model_file, moment_arms, muscle_length, muscle_path_world,
    wrap::{wrap, WrapGeometry},
    Pose, WrapShape,
};
use std::f64::consts::PI;
use std::path::Path;

fn sphere(r: f64) -> WrapGeometry {
    WrapGeometry {
        shape: WrapShape::Sphere,
        centre: DVec3::ZERO,
        rotation: DMat3::IDENTITY,
        radius_m: r,
    }
}

fn cylinder(r: f64) -> WrapGeometry {
    WrapGeometry {
        shape: WrapShape::Cylinder,
        ..sphere(r)
    }
}

/// Total length of a wrapped stretch.
fn wrapped_length(x0: DVec3, x1: DVec3, g: &WrapGeometry, side: Option<DVec3>) -> Option<f64> {
    wrap(x0, x1, g, side).map(|s| x0.distance(s.tangent_in) + s.arc_m + s.tangent_out.distance(x1))
}

/// Planar wrap length about a circle: tangents from points at distances
/// d0, d1 whose directions from the centre are `gamma` apart, going round
/// the side of angle `gamma`.
fn planar(d0: f64, d1: f64, gamma: f64, r: f64) -> f64 {
    (d0 * d0 - r * r).sqrt()
        + (d1 * d1 - r * r).sqrt()
        + r * (gamma - (r / d0).acos() - (r / d1).acos())
}

/// A path that would cut a sphere wraps over it: tangent lengths plus the
/// great-circle arc, the short way without a side point and with one on that
/// side, the long way with the side point opposite (within 1e-12 m).
#[test]
fn sphere_wrap_length_is_tangents_plus_great_circle_arc() {
    let r = 0.05;
    let (l, e) = (0.2, 0.01);
    let x0 = DVec3::new(-l, -e, 0.0);
    let x1 = DVec3::new(l, -e, 0.0);
    let d = (l * l + e * e).sqrt();
    let gamma = PI - 2.0 * (e / l).atan();
    let short = planar(d, d, gamma, r);
    let long = planar(d, d, 2.0 * PI - gamma, r);
    let g = sphere(r);
    assert!((wrapped_length(x0, x1, &g, None).unwrap() - short).abs() < 1e-12);
    let below = Some(DVec3::new(0.0, -1.0, 0.0));
    let above = Some(DVec3::new(0.0, 1.0, 0.0));
    assert!((wrapped_length(x0, x1, &g, below).unwrap() - short).abs() < 1e-12);
    assert!((wrapped_length(x0, x1, &g, above).unwrap() - long).abs() < 1e-12);
    // The tangent points lie on the sphere.
    let s = wrap(x0, x1, &g, above).unwrap();
    assert!(
        (s.tangent_in.length() - r).abs() < 1e-15 && (s.tangent_out.length() - r).abs() < 1e-15
    );
}

/// Over a cylinder the wrapped path is the straight line of the unrolled
/// surface: sqrt(planar^2 + dz^2), the arc a helix (within 1e-12 m).
#[test]
fn cylinder_wrap_is_a_helix_on_the_unrolled_surface() {
    let r = 0.03;
    let (l, e) = (0.15, 0.004);
    let x0 = DVec3::new(-l, -e, -0.02);
    let x1 = DVec3::new(l, -e, 0.05);
    let d = (l * l + e * e).sqrt();
    let gamma = PI - 2.0 * (e / l).atan();
    let p = planar(d, d, gamma, r);
    let expected = (p * p + 0.07f64 * 0.07).sqrt();
    let got = wrapped_length(x0, x1, &cylinder(r), None).unwrap();
    assert!((got - expected).abs() < 1e-12, "{got} vs {expected}");
    // Tangent points sit on the mantle, at heights in proportion to the
    // unrolled distance.
    let s = wrap(x0, x1, &cylinder(r), None).unwrap();
    assert!((s.tangent_in.truncate().length() - r).abs() < 1e-15);
    let t0 = (d * d - r * r).sqrt();
    assert!((s.tangent_in.z - (-0.02 + 0.07 * t0 / p)).abs() < 1e-12);
}

/// A straight path clear of the surface does not wrap; a side point on the
/// far side makes it wrap the long way round that side (MuJoCo's rule),
/// tangents plus arc within 1e-12 m.
#[test]
fn clear_paths_stay_straight_unless_the_side_point_is_opposite() {
    let r = 0.02;
    let x0 = DVec3::new(-0.1, 0.03, 0.0);
    let x1 = DVec3::new(0.1, 0.03, 0.0);
    assert!(wrap(x0, x1, &sphere(r), None).is_none());
    assert!(wrap(x0, x1, &sphere(r), Some(DVec3::new(0.0, 0.5, 0.0))).is_none());
    let len = wrapped_length(x0, x1, &cylinder(r), Some(DVec3::new(0.0, -0.5, 0.0))).unwrap();
    let d = (0.1f64 * 0.1 + 0.03 * 0.03).sqrt();
    let long = planar(d, d, 2.0 * PI - 2.0 * (0.1f64 / 0.03).atan(), r);
    assert!((len - long).abs() < 1e-12, "{len} vs {long}");
}

/// A side point inside the surface makes an inside wrap: the path touches
/// the circle at the point of equal angles (by symmetry (0, r)), length
/// 2 sqrt(a^2 + (h - r)^2) within 1e-6 m (MuJoCo's Newton tolerance).
#[test]
fn inside_wrap_touches_the_circle_at_equal_angles() {
    let (r, a, h) = (0.02, 0.08, 0.05);
    let x0 = DVec3::new(-a, h, 0.0);
    let x1 = DVec3::new(a, h, 0.0);
    let s = wrap(x0, x1, &cylinder(r), Some(DVec3::new(0.0, 0.005, 0.0))).unwrap();
    assert_eq!(s.arc_m, 0.0);
    assert!(
        (s.tangent_in - DVec3::new(0.0, r, 0.0)).length() < 1e-6,
        "{}",
        s.tangent_in
    );
    let len = x0.distance(s.tangent_in) + s.tangent_in.distance(x1);
    assert!((len - 2.0 * (a * a + (h - r) * (h - r)).sqrt()).abs() < 1e-6);
    // A straight path through the circle does not wrap from inside.
    assert!(wrap(
        DVec3::new(-a, 0.0, 0.0),
        DVec3::new(a, 0.001, 0.0),
        &cylinder(r),
        Some(DVec3::ZERO)
    )
    .is_none());
}

fn arm() -> myofatigue::model::Model {
    load_model_file(Path::new("tests/fixtures/wrap_arm.toml")).expect("wrap arm")
}

/// On wrapped paths the analytic moment arms (tangent points held on their
/// surface) agree with central differences of the wrapped length (step
/// 1e-6 rad) within 1e-6 m, at poses where every wrap is engaged.
#[test]
fn wrapped_moment_arms_agree_with_central_differences() {
    let m = arm();
    let mut engaged = 0;
    for (s, e) in [
        (0.0, 60.0),
        (30.0, 90.0),
        (-20.0, 120.0),
        (60.0, 30.0),
        (10.0, 140.0),
    ] {
        let q = m
            .pose_from_degrees(&[("shoulder".into(), s), ("elbow".into(), e)])
            .unwrap();
        let p = Pose::new(&m, &q).unwrap();
        for i in 0..m.muscles.len() {
            engaged += muscle_path(&m, &p, i).arcs.len();
            let r = moment_arms(&m, &p, i);
            for (j, rj) in r.iter().enumerate() {
                let fd = moment_arm_numeric(&m, &q, i, j, 1e-6).unwrap();
                assert!(
                    (rj - fd).abs() < 1e-6,
                    "{} coord {j} at ({s}, {e}): {rj} vs {fd}",
                    m.muscles[i].name
                );
            }
            for (j, rj) in total_moment_arms(&m, &p, i) {
                let fd = total_moment_arm_numeric(&m, &q, i, j, 1e-6).unwrap();
                assert!((rj - fd).abs() < 1e-6);
            }
        }
    }
    assert!(engaged >= 12, "only {engaged} arcs engaged over the poses");
}

/// The drawn path follows the surfaces: its arc points lie on them, it
/// starts and ends at the path's origin and insertion, and its polyline
/// length falls short of the wrapped length by only the chord error of
/// 5 degree steps (under 0.1 %).
#[test]
fn drawn_paths_include_points_along_the_arcs() {
    let m = arm();
    let q = m
        .pose_from_degrees(&[("shoulder".into(), 30.0), ("elbow".into(), 110.0)])
        .unwrap();
    let p = Pose::new(&m, &q).unwrap();
    let i = m.muscle_index("extensor").unwrap();
    let path = muscle_path(&m, &p, i);
    assert_eq!(path.arcs.len(), 1);
    let pts = muscle_path_world(&m, &p, i);
    assert!(pts.len() > path.anchors.len() + 3, "{} points", pts.len());
    let w = &m.wraps[m.muscles[i].wraps[0].wrap];
    let frame = p.world_from_segment[w.segment];
    let centre = frame.transform_point3(w.position_m);
    let axis = frame.matrix3 * w.axis;
    for x in &pts[2..pts.len() - 2] {
        let v = *x - centre;
        let radial = (v - axis * axis.dot(v)).length();
        assert!((radial - w.radius_m).abs() < 1e-12, "{radial}");
    }
    assert_eq!(pts[0], path.anchors[0].world);
    let poly: f64 = pts.windows(2).map(|s| s[0].distance(s[1])).sum();
    let len = muscle_length(&m, &p, i);
    assert!(
        poly <= len + 1e-12 && (len - poly) / len < 1e-3,
        "{poly} vs {len}"
    );
}
