//! Recruitment on real model files, through the model, inverse-dynamics and
//! recruitment layers together.

use glam::DVec3;
use myofatigue::dynamics::{equilibrium, MotionState};
use myofatigue::model::{load_builtin, parse_model, LoadFrame, Model, NodeLoad};
use myofatigue::recruitment::{
    solve, Criterion, RecruitmentOptions, RecruitmentProblem, RecruitmentSolution,
};

fn solve_with(
    model: &Model,
    q: Vec<f64>,
    loads: &[NodeLoad],
    extra: Option<(usize, f64)>,
    criterion: Criterion,
) -> RecruitmentSolution {
    let eq = equilibrium(model, &MotionState::at_rest(q), loads).expect("equilibrium");
    let mut required = eq.required_n_m.clone();
    if let Some((row, torque)) = extra {
        required[row] += torque;
    }
    let strengths: Vec<f64> = model.muscles.iter().map(|m| m.strength_n).collect();
    let problem = RecruitmentProblem {
        coordinate_names: &eq.coordinate_names,
        muscle_names: &eq.muscle_names,
        moment_arms_m: &eq.moment_arms_m,
        required_n_m: &required,
        strengths_n: &strengths,
        min_activities: &[],
    };
    solve(
        &problem,
        &RecruitmentOptions {
            criterion,
            ..Default::default()
        },
    )
    .expect("solves")
}

/// The transcribed OpenSim arm (tests/fixtures/arm2dof.toml) at shoulder 0,
/// elbow 90 deg with 20 N down at the hand reproduces OpenSim 4.6's static
/// optimisation within 0.1 %: p = 2 BIClong 78.256, BRA 96.744, DELTant
/// 139.455 N; p = 3 74.604, 101.844, 141.581 N; the other muscles 0.
#[test]
fn fixture_file_reproduces_opensim_static_optimisation() {
    let model = parse_model(include_str!("fixtures/arm2dof.toml"), "arm2dof.toml").unwrap();
    let hand = model.node_index("hand").unwrap();
    let load = NodeLoad {
        node: hand,
        force_n: DVec3::new(0.0, -20.0, 0.0),
        torque_n_m: DVec3::ZERO,
        frame: LoadFrame::Global,
    };
    for (p, expected) in [
        (2.0, [78.256, 96.744, 139.455]),
        (3.0, [74.604, 101.844, 141.581]),
    ] {
        let sol = solve_with(
            &model,
            model.default_coordinates(),
            std::slice::from_ref(&load),
            None,
            Criterion::Polynomial { p },
        );
        for (name, want) in ["BIClong", "BRA", "DELTant"].iter().zip(expected) {
            let got = sol.forces_n[model.muscle_index(name).unwrap()];
            assert!(
                (got - want).abs() <= 1e-3 * want,
                "p={p} {name}: {got} vs {want}"
            );
        }
        for name in ["TRIlong", "TRIlat", "DELTpost"] {
            assert!(sol.forces_n[model.muscle_index(name).unwrap()].abs() < 1e-6);
        }
        assert!(sol.residual_rel < 1e-8);
    }
}

/// Every coordinate of the built-in arm can be balanced in both directions:
/// adding +-3 N m to its required moment (on top of gravity and the hand
/// load) at several poses still has a solution with residual below 1e-8
/// relative, for p = 3 and min/max.
#[test]
fn every_arm_coordinate_can_be_balanced_in_both_directions() {
    let model = load_builtin("arm").unwrap();
    let poses: [&[(&str, f64)]; 4] = [
        &[],
        &[("elbow_flexion", 30.0)],
        &[("elbow_flexion", 120.0), ("shoulder_flexion", 45.0)],
        &[("shoulder_abduction", 45.0), ("forearm_pronation", 40.0)],
    ];
    let hand = model.node_index("hand_load").unwrap();
    let load = NodeLoad {
        node: hand,
        force_n: DVec3::new(0.0, -20.0, 0.0),
        torque_n_m: DVec3::ZERO,
        frame: LoadFrame::Global,
    };
    let rows = model.balanced_coordinates();
    for pose in poses {
        let spec: Vec<(String, f64)> = pose.iter().map(|(n, d)| (n.to_string(), *d)).collect();
        let q = model.pose_from_degrees(&spec).unwrap();
        for (row, &c) in rows.iter().enumerate() {
            for sign in [1.0, -1.0] {
                for criterion in [Criterion::Polynomial { p: 3.0 }, Criterion::MinMax] {
                    let sol = solve_with(
                        &model,
                        q.clone(),
                        std::slice::from_ref(&load),
                        Some((row, 3.0 * sign)),
                        criterion,
                    );
                    assert!(
                        sol.residual_rel < 1e-8,
                        "{} {sign}: residual {}",
                        model.coordinates[c].name,
                        sol.residual_rel
                    );
                }
            }
        }
    }
}

/// The default `solve` of the arm (its default 50 N hand load) loads the
/// elbow flexors, not the extensors.
#[test]
fn arm_default_load_is_held_by_the_elbow_flexors() {
    let model = load_builtin("arm").unwrap();
    let sol = solve_with(
        &model,
        model.default_coordinates(),
        &model.default_loads,
        None,
        Criterion::Polynomial { p: 3.0 },
    );
    let force = |prefix: &str| -> f64 {
        model
            .muscles
            .iter()
            .zip(&sol.forces_n)
            .filter(|(m, _)| m.name.starts_with(prefix))
            .map(|(_, f)| f)
            .sum()
    };
    assert!(force("BIC") > 20.0 && force("BRA") > 20.0);
    assert!(force("TRI") < 1e-6);
}
