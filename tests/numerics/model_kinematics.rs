//! Kinematics: segment poses, muscle lengths, moment arms (analytic vs
//! central differences) and couplings.

use glam::DVec3;
use myofatigue::model::kinematics::moment_arm_numeric;
use myofatigue::model::{moment_arms, muscle_length, muscle_path_world, parse_model, Model, Pose};

fn fixture() -> Model {
    parse_model(include_str!("../fixtures/arm2dof.toml"), "arm2dof.toml").unwrap()
}

/// At elbow 90 deg the hand node sits 0.25 m anterior of the elbow, which
/// sits 0.3 m below the shoulder at (0, 1, 0) (exact to 1e-12 m).
#[test]
fn hand_lands_where_the_geometry_says() {
    let m = fixture();
    let pose = Pose::new(&m, &m.default_coordinates()).unwrap();
    let hand = &m.nodes[0];
    let p = pose.point_world(hand.segment, hand.position_m);
    assert!(p.distance(DVec3::new(0.25, 0.7, 0.0)) < 1e-12, "{p}");
}

/// Brachialis length is the distance between its two world points, by hand:
/// origin (0.01, 0.55), insertion at elbow (0, 0.7) + rotated (0.012, -0.03).
#[test]
fn muscle_length_is_the_polyline_length() {
    let m = fixture();
    let pose = Pose::new(&m, &m.default_coordinates()).unwrap();
    let bra = m.muscle_index("BRA").unwrap();
    let pts = muscle_path_world(&m, &pose, bra);
    let origin = DVec3::new(0.01, 1.0 - 0.15, 0.0);
    // +90 deg about z maps (x, y) to (-y, x).
    let insertion = DVec3::new(0.03, 0.7 + 0.012, 0.0);
    assert!(
        pts[0].distance(origin) < 1e-12 && pts[1].distance(insertion) < 1e-12,
        "{pts:?}"
    );
    let len = muscle_length(&m, &pose, bra);
    assert!((len - origin.distance(insertion)).abs() < 1e-12);
}

/// Analytic moment arms agree with central differences (h = 1e-6 rad) to
/// 1e-6 m for every muscle and coordinate at several poses.
#[test]
fn analytic_moment_arms_match_central_differences() {
    let m = fixture();
    for &(s, e) in &[(0.0, 90.0), (30.0, 20.0), (-45.0, 140.0), (120.0, 60.0)] {
        let q = m
            .pose_from_degrees(&[("shoulder_flex".into(), s), ("elbow_flex".into(), e)])
            .unwrap();
        let pose = Pose::new(&m, &q).unwrap();
        for i in 0..m.muscles.len() {
            let r = moment_arms(&m, &pose, i);
            for (j, rj) in r.iter().enumerate() {
                let num = moment_arm_numeric(&m, &q, i, j, 1e-6).unwrap();
                assert!(
                    (rj - num).abs() < 1e-6,
                    "muscle {} coord {j}: {rj} vs {num}",
                    m.muscles[i].name
                );
            }
        }
    }
}

/// Flexors have positive and extensors negative elbow moment arms; muscles
/// that do not cross a joint have zero moment arm about it.
#[test]
fn moment_arm_signs_follow_anatomy() {
    let m = fixture();
    let pose = Pose::new(&m, &m.default_coordinates()).unwrap();
    let arm = |name: &str| moment_arms(&m, &pose, m.muscle_index(name).unwrap());
    assert!(arm("BIClong")[1] > 0.01 && arm("BRA")[1] > 0.01);
    assert!(arm("TRIlong")[1] < -0.01 && arm("TRIlat")[1] < -0.01);
    assert_eq!(arm("BRA")[0], 0.0);
    assert_eq!(arm("DELTant")[1], 0.0);
    assert!(arm("DELTant")[0] > 0.0 && arm("DELTpost")[0] < 0.0);
}

/// A coupled coordinate follows its driver's polynomial (value, rate and
/// acceleration by the chain rule), and a wrong coordinate count is an error.
#[test]
fn couplings_follow_their_driver() {
    let text = r#"
format_version = 1
name = "chain"
[[coordinates]]
name = "a"
[[coordinates]]
name = "b"
coupling = { driver = "a", polynomial = [0.1, 0.5, 0.2] }
[[segments]]
name = "s1"
parent = "ground"
joint = { type = "revolute", coordinates = ["a"] }
mass_kg = 1.0
inertia_kg_m2 = [0.01, 0.01, 0.01, 0, 0, 0]
length_m = 0.3
long_axis = "y"
[[segments]]
name = "s2"
parent = "s1"
joint = { type = "revolute", position_in_parent_m = [0, -0.3, 0], coordinates = ["b"] }
mass_kg = 1.0
inertia_kg_m2 = [0.01, 0.01, 0.01, 0, 0, 0]
length_m = 0.3
long_axis = "y"
"#;
    let m = parse_model(text, "chain").unwrap();
    let x: f64 = 0.7;
    let mut q = vec![x, 0.0];
    let mut qd = vec![2.0, 0.0];
    let mut qdd = vec![-1.0, 0.0];
    m.apply_couplings(&mut q, Some(&mut qd), Some(&mut qdd));
    let (v, d1, d2) = (0.1 + 0.5 * x + 0.2 * x * x, 0.5 + 0.4 * x, 0.4);
    assert!((q[1] - v).abs() < 1e-15);
    assert!((qd[1] - d1 * 2.0).abs() < 1e-15);
    assert!((qdd[1] - (d2 * 4.0 - d1)).abs() < 1e-15);
    assert!(Pose::new(&m, &[0.0]).is_err());
}

/// A spherical joint's three rotations compose intrinsically: rotating 90 deg
/// about z then 90 deg about the new x equals the matrix product.
#[test]
fn spherical_joint_rotations_compose_intrinsically() {
    let text = r#"
format_version = 1
name = "ball"
[[coordinates]]
name = "rz"
[[coordinates]]
name = "rx"
[[coordinates]]
name = "ry"
[[segments]]
name = "b"
parent = "ground"
joint = { type = "spherical", coordinates = ["rz", "rx", "ry"], axes = [[0, 0, 1], [1, 0, 0], [0, 1, 0]] }
mass_kg = 1.0
inertia_kg_m2 = [0.01, 0.01, 0.01, 0, 0, 0]
length_m = 0.3
long_axis = "y"
"#;
    let m = parse_model(text, "ball").unwrap();
    let h = std::f64::consts::FRAC_PI_2;
    let pose = Pose::new(&m, &[h, h, 0.0]).unwrap();
    // Local y -> after Rz(90) Rx(90): Rx maps y to z, then Rz keeps z.
    let p = pose.point_world(1, DVec3::Y);
    assert!(p.distance(DVec3::Z) < 1e-12, "{p}");
    // The second axis in world is the first-rotated x = world y.
    assert!(pose.coordinate_axis_world[1].distance(DVec3::Y) < 1e-12);
}
