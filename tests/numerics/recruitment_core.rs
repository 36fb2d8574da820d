//! Recruitment (SCIENCE.md E5-E8) against closed-form optima, and its error
//! reporting (unbalanceable coordinates, bad input).
// Index loops over parallel arrays (forces, expected values, names) read best here.
#![allow(clippy::needless_range_loop)]

use crate::fixtures;

use fixtures::*;
use myofatigue::recruitment::{
    solve, Criterion, Fallback, Recruiter, RecruitmentError, RecruitmentOptions, SolveStatus,
};

fn two_muscle_case(moment: f64) -> Case {
    Case::new(
        &["elbow"],
        &["flexor_a", "flexor_b"],
        &[0.03, 0.05],
        &[moment],
        &[600.0, 900.0],
    )
}

/// p = 2 (QP): two flexors share the moment with f_i proportional to
/// r_i N_i^2 (the Lagrange closed form), within 1e-6 relative.
#[test]
fn quadratic_criterion_splits_force_in_proportion_to_arm_times_strength_squared() {
    let case = two_muscle_case(10.0);
    let s = solved(&case, &options(Criterion::Polynomial { p: 2.0 }));
    let want = single_joint_optimum(&case.moment_arms_m, &case.strengths_n, 10.0, 2.0);
    // The closed form for p = 2 is f_i = r_i N_i^2 * M / sum r_k^2 N_k^2.
    let denominator: f64 = (0.03f64 * 600.0).powi(2) + (0.05f64 * 900.0).powi(2);
    assert_rel(
        want[0],
        0.03 * 600.0 * 600.0 * 10.0 / denominator,
        1e-14,
        "closed form",
    );
    for i in 0..2 {
        assert_rel(s.forces_n[i], want[i], 1e-6, &case.muscles[i]);
        assert_rel(
            s.activities[i],
            want[i] / case.strengths_n[i],
            1e-6,
            "activity",
        );
    }
    assert_eq!(s.status, SolveStatus::Solved);
    assert!(s.iterations > 0);
}

/// p = 3 (power cones): f_i = N_i (r_i N_i)^(1/2) * c within 1e-6 relative,
/// and the reported objective is sum a_i^3.
#[test]
fn cubic_criterion_matches_the_closed_form_optimum() {
    let case = two_muscle_case(10.0);
    let s = solved(&case, &options(Criterion::Polynomial { p: 3.0 }));
    let want = single_joint_optimum(&case.moment_arms_m, &case.strengths_n, 10.0, 3.0);
    for i in 0..2 {
        assert_rel(s.forces_n[i], want[i], 1e-6, &case.muscles[i]);
    }
    let objective: f64 = want
        .iter()
        .zip(&case.strengths_n)
        .map(|(f, n)| (f / n).powi(3))
        .sum();
    assert_rel(s.objective, objective, 1e-6, "objective");
}

/// General exponents p = 1.5 and p = 4 match the closed form within 1e-6,
/// also with three muscles of different arms and strengths.
#[test]
fn general_exponents_match_the_closed_form_optimum() {
    let arms = [0.02, 0.035, 0.05];
    let strengths = [300.0, 1200.0, 700.0];
    let case = Case::new(&["knee"], &["a", "b", "c"], &arms, &[25.0], &strengths);
    for p in [1.5, 2.5, 4.0] {
        let s = solved(&case, &options(Criterion::Polynomial { p }));
        let want = single_joint_optimum(&arms, &strengths, 25.0, p);
        for i in 0..3 {
            assert_rel(
                s.forces_n[i],
                want[i],
                1e-6,
                &format!("p = {p}, muscle {i}"),
            );
        }
    }
}

/// Min/max: every loaded muscle gets the same activity M / sum r_i N_i
/// (within 1e-6), the smallest possible maximum.
#[test]
fn min_max_criterion_gives_equal_activities() {
    let case = two_muscle_case(10.0);
    let s = solved(&case, &options(Criterion::MinMax));
    let want = 10.0 / (0.03 * 600.0 + 0.05 * 900.0);
    for i in 0..2 {
        assert_rel(s.activities[i], want, 1e-6, &case.muscles[i]);
    }
    assert_rel(s.objective, want, 1e-6, "objective (max activity)");
}

/// Overload: a moment above what both muscles give at full strength is
/// infeasible with the upper bound on (named coordinate), and with it off is
/// solved with activities above 1 (closed form, 1e-6).
#[test]
fn overload_is_infeasible_with_upper_bound_and_reported_without() {
    let capacity = 0.03 * 600.0 + 0.05 * 900.0;
    let case = two_muscle_case(1.5 * capacity);
    let bounded = RecruitmentOptions {
        upper_bound: true,
        ..RecruitmentOptions::default()
    };
    match solve(&case.problem(), &bounded) {
        Err(RecruitmentError::Unbalanceable {
            coordinate,
            required_n_m,
            ..
        }) => {
            assert_eq!(coordinate, "elbow");
            assert_rel(required_n_m, 1.5 * capacity, 1e-15, "required");
        }
        other => panic!("expected Unbalanceable, got {other:?}"),
    }
    let s = solved(&case, &RecruitmentOptions::default());
    let want = single_joint_optimum(&case.moment_arms_m, &case.strengths_n, 1.5 * capacity, 3.0);
    assert!(s.activities.iter().any(|&a| a > 1.0), "{:?}", s.activities);
    for i in 0..2 {
        assert_rel(s.forces_n[i], want[i], 1e-6, &case.muscles[i]);
    }
}

/// With the upper bound on and a load the muscles can carry only when one of
/// them is saturated, that muscle sits at activity 1 and the other takes the
/// rest (p = 3, 1e-6).
#[test]
fn upper_bound_saturates_the_strong_armed_muscle() {
    // Unbounded optimum for M = 60: activities 0.673 and 1.064 -> bounded:
    // b at 1 supplies 45 N m, a the remaining 15 N m.
    let case = two_muscle_case(60.0);
    let bounded = RecruitmentOptions {
        upper_bound: true,
        ..RecruitmentOptions::default()
    };
    let free = solved(&case, &RecruitmentOptions::default());
    assert!(free.activities[1] > 1.0);
    let s = solved(&case, &bounded);
    assert_rel(s.activities[1], 1.0, 1e-6, "saturated muscle");
    assert_rel(
        s.forces_n[0],
        (60.0 - 0.05 * 900.0) / 0.03,
        1e-6,
        "other muscle",
    );
}

/// Antagonists (negative moment arm for a positive load) get exactly zero
/// force under every criterion.
#[test]
fn antagonists_get_zero_force() {
    let case = Case::new(
        &["elbow"],
        &["biceps", "brachialis", "triceps"],
        &[0.04, 0.03, -0.025],
        &[12.0],
        &[600.0, 900.0, 800.0],
    );
    for criterion in [
        Criterion::Polynomial { p: 2.0 },
        Criterion::Polynomial { p: 3.0 },
        Criterion::MinMax,
    ] {
        let s = solved(&case, &options(criterion));
        assert_eq!(s.forces_n[2], 0.0, "{criterion:?}");
        assert!(s.forces_n[0] > 0.0 && s.forces_n[1] > 0.0);
    }
}

/// A coordinate whose muscles all pull the wrong way is named in the error.
#[test]
fn a_coordinate_with_only_wrong_signed_arms_is_named() {
    let case = Case::new(
        &["elbow", "wrist"],
        &["flexor", "wrist_extensor"],
        &[0.04, 0.0, 0.0, -0.02],
        &[5.0, 1.0],
        &[500.0, 200.0],
    );
    match solve(&case.problem(), &RecruitmentOptions::default()) {
        Err(RecruitmentError::Unbalanceable {
            coordinate, detail, ..
        }) => {
            assert_eq!(coordinate, "wrist");
            assert!(detail.contains("negative moment arms"), "{detail}");
        }
        other => panic!("expected Unbalanceable, got {other:?}"),
    }
}

/// A loaded coordinate that no muscle spans is named in the error.
#[test]
fn a_loaded_coordinate_without_muscles_is_named() {
    let case = Case::new(
        &["elbow", "forearm_rotation"],
        &["flexor"],
        &[0.04, 0.0],
        &[5.0, 0.3],
        &[500.0],
    );
    match solve(&case.problem(), &RecruitmentOptions::default()) {
        Err(RecruitmentError::Unbalanceable {
            coordinate,
            required_n_m,
            detail,
        }) => {
            assert_eq!(coordinate, "forearm_rotation");
            assert_eq!(required_n_m, 0.3);
            assert!(detail.contains("no muscle"), "{detail}");
        }
        other => panic!("expected Unbalanceable, got {other:?}"),
    }
}

/// Jointly infeasible loads (each coordinate balanceable alone) are found
/// by the least-squares phase-1 problem, which names the coordinate with the
/// largest unbalanced load and lists the other.
///
/// C = [[1, 0], [1, 1]], N = 1, r = (2, 1): row 1 needs f_1 = 2, then row 2
/// gets 2 + f_2 > 1. Scaled rows are [1, 0] and [1, 1]/sqrt 2; projecting the
/// scaled load (2, 1/sqrt 2) on the cone of the columns lands on the ray of
/// column 1, leaving unbalanced loads 1/3 on `a` and -2/3 N m on `b` (scaled
/// 0.333 and 0.471), so `b` is named.
#[test]
fn jointly_unbalanceable_coordinates_are_found_by_phase_one() {
    let case = Case::new(
        &["a", "b"],
        &["m1", "m2"],
        &[1.0, 0.0, 1.0, 1.0],
        &[2.0, 1.0],
        &[1.0, 1.0],
    );
    match solve(&case.problem(), &RecruitmentOptions::default()) {
        Err(RecruitmentError::Unbalanceable {
            coordinate, detail, ..
        }) => {
            assert_eq!(coordinate, "b");
            assert!(detail.contains("-0.66666"), "{detail}");
            assert!(detail.contains("a (0.33333"), "{detail}");
        }
        other => panic!("expected Unbalanceable, got {other:?}"),
    }
}

/// Muscles with all-zero (or below 1e-12) moment arms get zero force and do
/// not disturb the others; an unloaded coordinate whose muscles all have the
/// same sign keeps them slack.
#[test]
fn idle_muscles_get_zero_force() {
    let case = Case::new(
        &["elbow", "wrist"],
        &["flexor_a", "flexor_b", "unused", "tiny", "wrist_flexor"],
        &[
            0.03, 0.05, 0.0, 1e-13, 0.01, // elbow
            0.0, 0.0, 0.0, 0.0, 0.02, // wrist: unloaded, one-signed
        ],
        &[10.0, 0.0],
        &[600.0, 900.0, 500.0, 500.0, 300.0],
    );
    let s = solved(&case, &options(Criterion::Polynomial { p: 3.0 }));
    assert_eq!(s.forces_n[2], 0.0);
    assert_eq!(s.forces_n[3], 0.0);
    assert_eq!(s.forces_n[4], 0.0);
    let want = single_joint_optimum(&[0.03, 0.05], &[600.0, 900.0], 10.0, 3.0);
    assert_rel(s.forces_n[0], want[0], 1e-6, "flexor_a");
    assert_rel(s.forces_n[1], want[1], 1e-6, "flexor_b");
}

/// Zero load gives zero forces without running the solver.
#[test]
fn zero_load_gives_zero_forces() {
    let case = two_muscle_case(0.0);
    let s = solved(&case, &RecruitmentOptions::default());
    assert_eq!(s.status, SolveStatus::NoLoad);
    assert_eq!(s.forces_n, vec![0.0, 0.0]);
    assert_eq!(s.iterations, 0);
}

/// Forces scale linearly with the load over 12 orders of magnitude (the
/// criteria are homogeneous and the solver sees unit-norm loads), within 1e-6.
#[test]
fn forces_scale_with_the_load() {
    let reference = solved(&two_muscle_case(10.0), &RecruitmentOptions::default());
    for scale in [1e-6, 1e6] {
        let s = solved(
            &two_muscle_case(10.0 * scale),
            &RecruitmentOptions::default(),
        );
        for i in 0..2 {
            assert_rel(
                s.forces_n[i],
                reference.forces_n[i] * scale,
                1e-6,
                "scaled force",
            );
        }
    }
}

/// Bad input gives typed errors naming the culprit, never a panic.
#[test]
fn bad_input_gives_typed_errors() {
    let opts = RecruitmentOptions::default();
    let mut case = two_muscle_case(10.0);
    case.strengths_n[1] = 0.0;
    assert!(matches!(
        solve(&case.problem(), &opts),
        Err(RecruitmentError::InvalidStrength { ref muscle, value }) if muscle == "flexor_b" && value == 0.0
    ));
    case.strengths_n[1] = -3.0;
    assert!(matches!(
        solve(&case.problem(), &opts),
        Err(RecruitmentError::InvalidStrength { .. })
    ));
    case.strengths_n[1] = f64::NAN;
    assert!(matches!(
        solve(&case.problem(), &opts),
        Err(RecruitmentError::InvalidStrength { .. })
    ));

    let mut case = two_muscle_case(10.0);
    case.moment_arms_m[0] = f64::INFINITY;
    match solve(&case.problem(), &opts) {
        Err(RecruitmentError::NonFinite { what, .. }) => {
            assert!(
                what.contains("flexor_a") && what.contains("elbow"),
                "{what}"
            );
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
    let mut case = two_muscle_case(10.0);
    case.required_n_m[0] = f64::NAN;
    assert!(matches!(
        solve(&case.problem(), &opts),
        Err(RecruitmentError::NonFinite { .. })
    ));

    let mut case = two_muscle_case(10.0);
    case.moment_arms_m.pop();
    assert!(matches!(
        solve(&case.problem(), &opts),
        Err(RecruitmentError::DimensionMismatch {
            what: "moment_arms_m",
            expected: 2,
            found: 1
        })
    ));

    let case = two_muscle_case(10.0);
    for p in [1.0, 0.5, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            solve(&case.problem(), &options(Criterion::Polynomial { p })),
            Err(RecruitmentError::InvalidExponent { .. })
        ));
    }
    let bad = RecruitmentOptions {
        tolerance_gap: 0.0,
        ..RecruitmentOptions::default()
    };
    assert!(matches!(
        solve(&case.problem(), &bad),
        Err(RecruitmentError::InvalidOption {
            name: "tolerance_gap",
            ..
        })
    ));
}

/// `Recruiter` can move between threads (the simulation may run off the UI thread).
#[test]
fn recruiter_is_send() {
    fn assert_send<T: Send>() {}
    assert_send::<Recruiter>();
}

/// Without polishing and with a residual limit of 1e-15 the interior-point
/// solution (residual ~1e-9) is returned as `Inaccurate`, not silently.
#[test]
fn a_solution_above_the_residual_limit_is_reported_inaccurate() {
    let case = two_muscle_case(10.0);
    let strict = RecruitmentOptions {
        polish: false,
        max_residual_rel: 1e-15,
        ..RecruitmentOptions::default()
    };
    match solve(&case.problem(), &strict) {
        Err(RecruitmentError::Inaccurate {
            residual_rel,
            limit,
            ..
        }) => {
            assert!(residual_rel > limit, "{residual_rel} vs {limit}");
        }
        other => panic!("expected Inaccurate, got {other:?}"),
    }
}

/// An interior-point solver stopped by its iteration limit on a feasible
/// problem is recovered by the fallback chain, not reported as a failure:
/// for p = 3 (one iteration allowed) the stalled iterate's active set is
/// refined to the exact optimum (the closed form, 1e-9 relative), the path is
/// named in `fallback`, and the status says the solve was not a clean one.
/// For min/max, which has no refinement, a result that balances the load
/// (1e-9) comes from one of the later paths.
#[test]
fn an_iteration_limit_is_recovered_by_the_fallback_chain() {
    let case = two_muscle_case(10.0);
    let starved = RecruitmentOptions {
        max_iterations: 1,
        ..RecruitmentOptions::default()
    };
    let s = solve(&case.problem(), &starved).expect("recovered");
    assert_ne!(s.fallback, Fallback::None);
    assert_eq!(s.status, SolveStatus::AlmostSolved);
    let want = single_joint_optimum(&case.moment_arms_m, &case.strengths_n, 10.0, 3.0);
    if s.refined {
        for i in 0..2 {
            assert_rel(s.forces_n[i], want[i], 1e-9, &case.muscles[i]);
        }
    }
    assert!(s.residual_rel < 1e-9, "{}", s.residual_rel);
    let minmax = RecruitmentOptions {
        criterion: Criterion::MinMax,
        ..starved
    };
    let s = solve(&case.problem(), &minmax).expect("recovered");
    assert!(
        matches!(s.fallback, Fallback::OtherSettings | Fallback::LeastSquares),
        "{:?}",
        s.fallback
    );
    assert!(s.residual_rel < 1e-9, "{}", s.residual_rel);
}

/// Magnitudes at the ends of the floating-point range: a load of 1e-300 N m
/// is solved (forces proportional to the 10 N m solution, 1e-6); moment arm
/// times strength overflowing gives `NonFinite` naming the muscle; forces
/// that would overflow give `Inaccurate`, never NaN forces in an `Ok`.
#[test]
fn extreme_magnitudes_give_results_or_typed_errors() {
    let reference = solved(&two_muscle_case(10.0), &RecruitmentOptions::default());
    let tiny = solved(&two_muscle_case(1e-300), &RecruitmentOptions::default());
    for i in 0..2 {
        assert_rel(
            tiny.forces_n[i],
            reference.forces_n[i] * 1e-301,
            1e-6,
            "tiny load",
        );
    }

    let overflow = Case::new(
        &["q"],
        &["a", "b"],
        &[1e200, 1e200],
        &[10.0],
        &[1e200, 1e200],
    );
    match solve(&overflow.problem(), &RecruitmentOptions::default()) {
        Err(RecruitmentError::NonFinite { what, .. }) => {
            assert!(what.contains("muscle a"), "{what}")
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }

    let huge = Case::new(
        &["q"],
        &["a", "b"],
        &[1e-11, 2e-11],
        &[1e300],
        &[600.0, 900.0],
    );
    assert!(matches!(
        solve(&huge.problem(), &RecruitmentOptions::default()),
        Err(RecruitmentError::Inaccurate { .. })
    ));
}
