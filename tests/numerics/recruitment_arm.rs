//! Cross-check against OpenSim static optimisation on the 6-muscle planar
//! arm (`../shared/data/opensim/arm2dof_Millard_minact0.osim`), with the
//! moment arms derived by hand (see `ARM_MOMENT_ARMS_M`).
// Index loops over parallel arrays (forces, expected values, names) read best here.
#![allow(clippy::needless_range_loop)]

use crate::fixtures;

use fixtures::*;
use myofatigue::recruitment::{Criterion, RecruitmentOptions};

/// The hard-coded arm moment arms equal the ones recomputed from the path
/// points (1e-15 m) and central differences of the path lengths, r = -dL/dq
/// with a 1e-6 rad step (1e-9 m).
#[test]
fn arm_moment_arms_agree_with_path_geometry() {
    let q = (0.0, std::f64::consts::FRAC_PI_2);
    let analytic = arm_moment_arms_from_path_points(q.0, q.1);
    for (a, b) in analytic.iter().zip(ARM_MOMENT_ARMS_M) {
        assert!((a - b).abs() < 1e-15, "{a} vs {b}");
    }
    let h = 1e-6;
    for i in 0..6 {
        let d_shoulder =
            -(arm_path_length(i, q.0 + h, q.1) - arm_path_length(i, q.0 - h, q.1)) / (2.0 * h);
        let d_elbow =
            -(arm_path_length(i, q.0, q.1 + h) - arm_path_length(i, q.0, q.1 - h)) / (2.0 * h);
        assert!(
            (d_shoulder - ARM_MOMENT_ARMS_M[i]).abs() < 1e-9,
            "shoulder {i}"
        );
        assert!(
            (d_elbow - ARM_MOMENT_ARMS_M[6 + i]).abs() < 1e-9,
            "elbow {i}"
        );
    }
}

/// The strengths and hand load used for the arm fixture are the ones in the
/// OpenSim file (skipped with a notice when the shared data is absent).
#[test]
fn arm_fixture_matches_the_opensim_file() {
    let path = std::path::Path::new("../shared/data/opensim/arm2dof_Millard_minact0.osim");
    let Ok(text) = std::fs::read_to_string(path) else {
        eprintln!("notice: {} not found, skipping", path.display());
        return;
    };
    let forces: Vec<f64> = text
        .split("<max_isometric_force>")
        .skip(1)
        .filter_map(|s| s.split('<').next()?.trim().parse().ok())
        .collect();
    assert_eq!(forces, ARM_STRENGTHS_N.to_vec());
    for (muscle, points) in ARM_MUSCLES.iter().zip(arm_path_points()) {
        for (k, (_, x, y)) in points.iter().enumerate() {
            let tag = format!("<PathPoint name=\"{muscle}-P{}\">", k + 1);
            let block = text.split(&tag).nth(1).expect("path point in file");
            let location = block
                .split("<location>")
                .nth(1)
                .and_then(|s| s.split('<').next())
                .expect("location");
            let xyz: Vec<f64> = location
                .split_whitespace()
                .filter_map(|v| v.parse().ok())
                .collect();
            assert!(
                (xyz[0] - x).abs() < 1e-15 && (xyz[1] - y).abs() < 1e-15,
                "{muscle} P{}",
                k + 1
            );
        }
    }
    assert!(text.contains("<value>-20</value>"), "20 N hand load");
}

/// OpenSim 6-muscle arm, shoulder 0 deg, elbow 90 deg, 20 N at the hand:
/// p = 2 reproduces OpenSim static optimisation (BIClong 78.256, BRA 96.744,
/// DELTant 139.455 N, extensors 0) within 0.1 %.
#[test]
fn arm_quadratic_matches_opensim_static_optimization() {
    let s = solved(&arm_case(), &options(Criterion::Polynomial { p: 2.0 }));
    let opensim = [78.256, 96.744, 0.0, 0.0, 139.455, 0.0];
    for (i, (&got, &want)) in s.forces_n.iter().zip(&opensim).enumerate() {
        if want == 0.0 {
            assert_eq!(got, 0.0, "{}", ARM_MUSCLES[i]);
        } else {
            assert_rel(got, want, 1e-3, ARM_MUSCLES[i]);
        }
    }
}

/// The same arm with p = 3 reproduces OpenSim (BIClong 74.604, BRA 101.844,
/// DELTant 141.581 N, extensors 0) within 0.1 %.
#[test]
fn arm_cubic_matches_opensim_static_optimization() {
    let s = solved(&arm_case(), &options(Criterion::Polynomial { p: 3.0 }));
    let opensim = [74.604, 101.844, 0.0, 0.0, 141.581, 0.0];
    for (i, (&got, &want)) in s.forces_n.iter().zip(&opensim).enumerate() {
        if want == 0.0 {
            assert_eq!(got, 0.0, "{}", ARM_MUSCLES[i]);
        } else {
            assert_rel(got, want, 1e-3, ARM_MUSCLES[i]);
        }
    }
}

/// Min/max on the arm. The shoulder row is balanced only by BIClong and
/// DELTant (the other shoulder muscles pull the wrong way), so the least
/// possible maximum activity puts both at s* = M / (r_BIC N_BIC + r_DELT
/// N_DELT) = 0.122847; the elbow remainder goes to BRA below s*. Among the
/// min/max optima the tie-break picks the least sum a^2: BRA alone takes
/// (M - r_BIC,elbow f_BIC) / r_BRA = 98.926 N and the triceps stay slack
/// (1e-6 relative). Without the tie-break only the maximum is checked.
#[test]
fn arm_min_max_loads_the_shoulder_pair_equally_and_breaks_ties_without_cocontraction() {
    let m = ARM_REQUIRED_N_M;
    let c = ARM_MOMENT_ARMS_M;
    let n = ARM_STRENGTHS_N;
    let s_star = m / (c[0] * n[0] + c[4] * n[4]);
    let f_bra = (m - c[6] * s_star * n[0]) / c[7];
    let s = solved(&arm_case(), &options(Criterion::MinMax));
    assert!(s.refined);
    assert_rel(s.activities[0], s_star, 1e-6, "BIClong activity");
    assert_rel(s.activities[4], s_star, 1e-6, "DELTant activity");
    assert_rel(s.forces_n[1], f_bra, 1e-6, "BRA force");
    for i in [2, 3, 5] {
        assert_eq!(s.forces_n[i], 0.0, "{}", ARM_MUSCLES[i]);
    }
    assert_rel(s.objective, s_star, 1e-6, "objective");

    let plain = RecruitmentOptions {
        criterion: Criterion::MinMax,
        minmax_tie_break: false,
        ..RecruitmentOptions::default()
    };
    let s = solved(&arm_case(), &plain);
    assert_rel(s.objective, s_star, 1e-6, "objective without tie-break");
}
