//! Inverse dynamics against hand calculations and an analytic pendulum.

use glam::DVec3;
use myofatigue::dynamics::{equilibrium, inverse_dynamics, MotionState};
use myofatigue::model::{parse_model, LoadFrame, Model, NodeLoad};

fn fixture() -> Model {
    parse_model(
        include_str!("../fixtures/arm2dof.toml"),
        "tests/fixtures/arm2dof.toml",
    )
    .expect("fixture loads")
}

fn hand_load(model: &Model, force: DVec3) -> NodeLoad {
    NodeLoad {
        node: model.node_index("hand").expect("hand node"),
        force_n: force,
        torque_n_m: DVec3::ZERO,
        frame: LoadFrame::Global,
    }
}

/// With the shoulder at 0 deg and the elbow at 90 deg the forearm is
/// horizontal: both joints carry 20 N x 0.25 m plus the forearm weight
/// 1.2 kg x g x 0.125 m = 6.4710 N m (the number OpenSim's inverse dynamics
/// gives for the fixture), within 1e-9 relative.
#[test]
fn static_fixture_needs_6_471_newton_metres_at_both_joints() {
    let model = fixture();
    let q = model
        .pose_from_degrees(&[("shoulder_flex".into(), 0.0), ("elbow_flex".into(), 90.0)])
        .unwrap();
    let load = hand_load(&model, DVec3::new(0.0, -20.0, 0.0));
    let (tau, _) = inverse_dynamics(&model, &MotionState::at_rest(q), &[load]).unwrap();
    let expected: f64 = 20.0 * 0.25 + 1.2 * 9.80665 * 0.125;
    assert!((expected - 6.4710).abs() < 5e-5);
    for t in &tau {
        assert!(
            (t - expected).abs() < 1e-9 * expected,
            "tau {tau:?}, expected {expected}"
        );
    }
}

/// A static pose with the whole arm hanging needs no moment; raising the
/// arm horizontally needs the full lever moment of both segments and the
/// load (hand calculation, 1e-9 relative).
#[test]
fn static_moments_match_lever_arms_in_two_poses() {
    let model = fixture();
    let g = 9.80665;
    let hang = model
        .pose_from_degrees(&[("shoulder_flex".into(), 0.0), ("elbow_flex".into(), 0.0)])
        .unwrap();
    let (tau, _) = inverse_dynamics(&model, &MotionState::at_rest(hang), &[]).unwrap();
    assert!(tau.iter().all(|t| t.abs() < 1e-12), "{tau:?}");
    let raised = model
        .pose_from_degrees(&[("shoulder_flex".into(), 90.0), ("elbow_flex".into(), 0.0)])
        .unwrap();
    let load = hand_load(&model, DVec3::new(0.0, -10.0, 0.0));
    let (tau, _) = inverse_dynamics(&model, &MotionState::at_rest(raised), &[load]).unwrap();
    let elbow = 1.2 * g * 0.125 + 10.0 * 0.25;
    let shoulder = 2.0 * g * 0.15 + 1.2 * g * (0.3 + 0.125) + 10.0 * 0.55;
    assert!((tau[1] - elbow).abs() < 1e-9 * elbow, "{tau:?}");
    assert!((tau[0] - shoulder).abs() < 1e-9 * shoulder, "{tau:?}");
}

/// A single rigid pendulum (the humerus alone, elbow locked straight by
/// removing the forearm's motion) swinging with q, q', q'': the analytic
/// torque is (I_com + m c^2) q'' + m g c sin q, within 1e-9 relative.
#[test]
fn moving_pendulum_matches_the_analytic_torque() {
    let text = r#"
format_version = 1
name = "pendulum"
[[coordinates]]
name = "swing"
[[segments]]
name = "rod"
parent = "ground"
joint = { type = "revolute", coordinates = ["swing"], axes = [[0, 0, 1]] }
mass_kg = 3.0
com_m = [0.0, -0.4, 0.0]
inertia_kg_m2 = [0.05, 0.01, 0.05, 0, 0, 0]
length_m = 0.8
long_axis = "y"
"#;
    let model = parse_model(text, "pendulum").unwrap();
    let (m, c, i_com, g) = (3.0, 0.4, 0.05, 9.80665);
    for &(q, qd, qdd) in &[(0.3, 1.5, -2.0), (-1.1, -0.7, 4.0), (2.0, 3.0, 0.5)] {
        let state = MotionState {
            q: vec![q],
            qd: vec![qd],
            qdd: vec![qdd],
        };
        let (tau, _) = inverse_dynamics(&model, &state, &[]).unwrap();
        let expected: f64 = (i_com + m * c * c) * qdd + m * g * c * f64::sin(q);
        assert!(
            (tau[0] - expected).abs() < 1e-9 * expected.abs().max(1.0),
            "q={q}: {} vs {expected}",
            tau[0]
        );
    }
}

/// Double pendulum (the fixture without muscles' influence) against the
/// Lagrangian closed form of a planar two-link arm with distributed inertia
/// (1e-9 relative), so velocity-product terms are checked too.
#[test]
fn moving_two_link_arm_matches_the_lagrangian_equations() {
    let model = fixture();
    let g = 9.80665;
    let (m1, c1, i1, l1) = (2.0, 0.15, 0.015, 0.3);
    let (m2, c2, i2) = (1.2, 0.125, 0.0065);
    for &(q1, q2, qd1, qd2, qdd1, qdd2) in &[
        (0.2f64, 0.9f64, 1.0f64, -2.0f64, 0.5f64, 3.0f64),
        (-0.4, 1.7, -1.5, 0.8, -2.0, 1.0),
    ] {
        let state = MotionState {
            q: vec![q1, q2],
            qd: vec![qd1, qd2],
            qdd: vec![qdd1, qdd2],
        };
        let (tau, _) = inverse_dynamics(&model, &state, &[]).unwrap();
        // Angles measured from hanging down, counter-clockwise about z.
        let h = m2 * l1 * c2;
        let m11 = i1 + m1 * c1 * c1 + i2 + m2 * (l1 * l1 + c2 * c2 + 2.0 * l1 * c2 * q2.cos());
        let m12 = i2 + m2 * (c2 * c2 + l1 * c2 * q2.cos());
        let m22 = i2 + m2 * c2 * c2;
        let cor1 = -h * q2.sin() * (2.0 * qd1 * qd2 + qd2 * qd2);
        let cor2 = h * q2.sin() * qd1 * qd1;
        let g1 = (m1 * c1 + m2 * l1) * g * q1.sin() + m2 * c2 * g * (q1 + q2).sin();
        let g2 = m2 * c2 * g * (q1 + q2).sin();
        let t1 = m11 * qdd1 + m12 * qdd2 + cor1 + g1;
        let t2 = m12 * qdd1 + m22 * qdd2 + cor2 + g2;
        assert!(
            (tau[0] - t1).abs() < 1e-9 * t1.abs().max(1.0),
            "{} vs {t1}",
            tau[0]
        );
        assert!(
            (tau[1] - t2).abs() < 1e-9 * t2.abs().max(1.0),
            "{} vs {t2}",
            tau[1]
        );
    }
}

/// The equilibrium system has one row per balanced coordinate, one column
/// per muscle, and its right-hand side is the inverse-dynamics result.
#[test]
fn equilibrium_rows_are_balanced_coordinates_with_inverse_dynamics_rhs() {
    let model = fixture();
    let q = model.default_coordinates();
    let load = hand_load(&model, DVec3::new(0.0, -20.0, 0.0));
    let eq = equilibrium(&model, &MotionState::at_rest(q), &[load]).unwrap();
    assert_eq!(*eq.coordinate_names, ["shoulder_flex", "elbow_flex"]);
    assert_eq!(eq.moment_arms_m.len(), 2 * 6);
    assert_eq!(eq.required_n_m, eq.generalized_forces_n_m);
}

/// A load given in the forearm's local axes equals the same load rotated
/// into world axes.
#[test]
fn local_and_global_loads_agree() {
    let model = fixture();
    let q = model.default_coordinates();
    let node = model.node_index("hand").unwrap();
    // At elbow 90 deg the radius frame is turned +90 deg about z: local +x is world +y.
    let local = NodeLoad {
        node,
        force_n: DVec3::new(-15.0, 0.0, 0.0),
        torque_n_m: DVec3::new(0.0, 0.0, 1.0),
        frame: LoadFrame::Local,
    };
    let global = NodeLoad {
        node,
        force_n: DVec3::new(0.0, -15.0, 0.0),
        torque_n_m: DVec3::new(0.0, 0.0, 1.0),
        frame: LoadFrame::Global,
    };
    let (a, _) = inverse_dynamics(&model, &MotionState::at_rest(q.clone()), &[local]).unwrap();
    let (b, _) = inverse_dynamics(&model, &MotionState::at_rest(q), &[global]).unwrap();
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() < 1e-12);
    }
}
