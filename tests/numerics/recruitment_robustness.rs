//! Recruitment on synthetic and random problems: equilibrium residual, KKT
//! optimality, reuse of the solver between steps, and no panics.
// Index loops over parallel arrays (forces, expected values, names) read best here.
#![allow(clippy::needless_range_loop)]

use crate::fixtures;

use fixtures::*;
use myofatigue::recruitment::{
    solve, Criterion, Recruiter, RecruitmentError, RecruitmentOptions, RecruitmentSolution,
};

/// The equilibrium residual is below 1e-8 relative on synthetic 5 x 40
/// problems for every criterion, with and without the upper bound, and the
/// forces are non-negative; without polishing the interior-point residual is
/// larger (showing what the polish buys) and the forces agree to 1e-3 of the
/// largest force (the interior-point optimum is inexact in flat directions).
#[test]
fn residual_is_below_limit_on_synthetic_problems() {
    for seed in 1..=5 {
        let case = synthetic_case(5, 40, seed);
        for criterion in [
            Criterion::Polynomial { p: 2.0 },
            Criterion::Polynomial { p: 3.0 },
            Criterion::MinMax,
        ] {
            for upper_bound in [false, true] {
                let opts = RecruitmentOptions {
                    criterion,
                    upper_bound,
                    ..RecruitmentOptions::default()
                };
                let s = solved(&case, &opts);
                assert!(s.forces_n.iter().all(|&f| f >= 0.0));
                if upper_bound {
                    assert!(s.activities.iter().all(|&a| a <= 1.0));
                }
            }
        }
        let raw = RecruitmentOptions {
            polish: false,
            max_residual_rel: 0.5,
            ..RecruitmentOptions::default()
        };
        let polished = solved(&case, &RecruitmentOptions::default());
        let unpolished = solve(&case.problem(), &raw).expect("unpolished solve");
        let scale = polished.forces_n.iter().fold(0.0f64, |a, f| a.max(*f));
        for (a, b) in polished.forces_n.iter().zip(&unpolished.forces_n) {
            assert!((a - b).abs() <= 1e-3 * scale, "{a} vs {b}");
        }
        assert!(unpolished.residual_rel >= polished.residual_rel);
    }
}

/// Solves `A x = b` (n x n, row-major) by Gaussian elimination with partial
/// pivoting, for the test's own KKT check.
fn gauss_solve(mut a: Vec<f64>, mut b: Vec<f64>) -> Vec<f64> {
    let n = b.len();
    for col in 0..n {
        let pivot = (col..n)
            .max_by(|&i, &j| a[i * n + col].abs().total_cmp(&a[j * n + col].abs()))
            .unwrap();
        for k in 0..n {
            a.swap(col * n + k, pivot * n + k);
        }
        b.swap(col, pivot);
        for row in col + 1..n {
            let factor = a[row * n + col] / a[col * n + col];
            for k in col..n {
                a[row * n + k] -= factor * a[col * n + k];
            }
            b[row] -= factor * b[col];
        }
    }
    for row in (0..n).rev() {
        let s: f64 = (row + 1..n).map(|k| a[row * n + k] * b[k]).sum();
        b[row] = (b[row] - s) / a[row * n + row];
    }
    b
}

/// Polynomial solutions of synthetic 5 x 40 problems are optimal: with the
/// multipliers y fitted by least squares on the loaded muscles, the
/// stationarity condition p f_i^(p-1) / N_i^p = (C' y)_i holds to 1e-7
/// relative for every loaded muscle and (C' y)_i <= 1e-7 (relative) for every
/// slack one (KKT conditions of E5/E6 in force units, checked independently
/// of the solver's internals).
#[test]
fn polynomial_solutions_satisfy_the_kkt_conditions() {
    for seed in 1..=5 {
        let case = synthetic_case(5, 40, seed);
        let (n_c, n_m) = (5, 40);
        for p in [1.5, 2.0, 3.0, 4.0] {
            let s = solved(&case, &options(Criterion::Polynomial { p }));
            let c = &case.moment_arms_m;
            let gradient: Vec<f64> = (0..n_m)
                .map(|i| p * s.forces_n[i].powf(p - 1.0) / case.strengths_n[i].powf(p))
                .collect();
            let loaded: Vec<usize> = (0..n_m).filter(|&i| s.forces_n[i] > 0.0).collect();
            let mut normal = vec![0.0; n_c * n_c];
            let mut rhs = vec![0.0; n_c];
            for &i in &loaded {
                for a in 0..n_c {
                    rhs[a] += c[a * n_m + i] * gradient[i];
                    for b in 0..n_c {
                        normal[a * n_c + b] += c[a * n_m + i] * c[b * n_m + i];
                    }
                }
            }
            let y = gauss_solve(normal, rhs);
            let ct_y = |i: usize| (0..n_c).map(|a| c[a * n_m + i] * y[a]).sum::<f64>();
            let scale = gradient.iter().fold(0.0f64, |acc, g| acc.max(*g));
            for i in 0..n_m {
                if s.forces_n[i] > 0.0 {
                    assert!(
                        (ct_y(i) - gradient[i]).abs() <= 1e-7 * scale,
                        "seed {seed} p {p} muscle {i}: stationarity"
                    );
                } else {
                    assert!(
                        ct_y(i) <= 1e-7 * scale,
                        "seed {seed} p {p} muscle {i}: slack muscle would help"
                    );
                }
            }
            assert!(s.refined, "seed {seed} p {p}: refinement not accepted");
        }
    }
}

/// A reused `Recruiter` (new strengths and loads every step, as under fatigue)
/// builds its solver once, solves every step after the first by the
/// warm-started fast path, and returns the same forces as fresh solves (1e-12).
#[test]
fn a_reused_recruiter_matches_fresh_solves() {
    let mut recruiter = Recruiter::new(RecruitmentOptions::default()).expect("options");
    let mut case = arm_case();
    let mut solution = RecruitmentSolution::default();
    for step in 0..20 {
        let fatigue = 1.0 - 0.01 * step as f64;
        case.strengths_n = ARM_STRENGTHS_N
            .iter()
            .enumerate()
            .map(|(i, n)| n * (fatigue - 0.002 * i as f64))
            .collect();
        case.required_n_m = vec![
            ARM_REQUIRED_N_M * (1.0 + 0.05 * step as f64),
            ARM_REQUIRED_N_M,
        ];
        recruiter
            .solve_into(&case.problem(), &mut solution)
            .expect("step");
        assert_eq!(solution.reused_structure, step > 0);
        assert_eq!(solution.warm_started, step > 0, "step {step}");
        let fresh = solved(&case, &RecruitmentOptions::default());
        for (a, b) in solution.forces_n.iter().zip(&fresh.forces_n) {
            assert!(
                (a - b).abs() <= 1e-12 * b.abs().max(1.0),
                "step {step}: {a} vs {b}"
            );
        }
    }
    assert_eq!(recruiter.builds(), 1);
}

/// The warm-started fast path follows loads that switch muscles on and off
/// (the arm's shoulder and elbow loads sweep through zero to the opposite
/// sign, so flexors hand over to extensors), with and without the upper
/// bound (loads up to 33 N m saturate muscles): every step equals a fresh
/// solve to 1e-9 of the largest force, and most steps take the fast path.
#[test]
fn warm_start_follows_changing_active_sets() {
    for (upper_bound, peak) in [(false, 10.0), (true, 33.0)] {
        for p in [2.0, 3.0, 1.7] {
            let opts = RecruitmentOptions {
                criterion: Criterion::Polynomial { p },
                upper_bound,
                ..RecruitmentOptions::default()
            };
            let mut recruiter = Recruiter::new(opts.clone()).expect("options");
            let mut case = arm_case();
            let mut solution = RecruitmentSolution::default();
            let (mut warm, mut solved_steps, mut saturated_steps) = (0, 0, 0);
            let steps = 81;
            for step in 0..steps {
                let phase = step as f64 / (steps - 1) as f64 * std::f64::consts::TAU;
                case.required_n_m = vec![peak * phase.cos(), 0.6 * peak * (phase + 0.5).sin()];
                match recruiter.solve_into(&case.problem(), &mut solution) {
                    Ok(()) => {}
                    Err(RecruitmentError::Unbalanceable { .. }) => {
                        assert!(solve(&case.problem(), &opts).is_err(), "step {step}");
                        continue;
                    }
                    Err(e) => panic!("step {step}: {e}"),
                }
                warm += usize::from(solution.warm_started);
                solved_steps += 1;
                if solution.activities.iter().any(|&a| (a - 1.0).abs() < 1e-12) {
                    saturated_steps += 1;
                }
                let fresh = solved(&case, &opts);
                let scale = fresh.forces_n.iter().fold(1.0f64, |a, f| a.max(*f));
                for (i, (a, b)) in solution.forces_n.iter().zip(&fresh.forces_n).enumerate() {
                    assert!(
                        (a - b).abs() <= 1e-9 * scale,
                        "bound {upper_bound} p {p} step {step} muscle {i}: {a} vs {b}"
                    );
                }
            }
            eprintln!("bound {upper_bound} p {p}: {warm} warm of {solved_steps} solved steps, {saturated_steps} with a saturated muscle");
            assert_eq!(saturated_steps > 0, upper_bound);
            assert!(
                solved_steps > steps / 2,
                "bound {upper_bound} p {p}: {solved_steps} solved"
            );
            assert!(
                warm * 3 > solved_steps * 2,
                "bound {upper_bound} p {p}: only {warm} warm of {solved_steps}"
            );
        }
    }
}

/// A change of shape (a muscle losing its moment arms) rebuilds the solver
/// and still gives the right answer.
#[test]
fn a_recruiter_rebuilds_when_the_shape_changes() {
    let mut recruiter = Recruiter::new(RecruitmentOptions::default()).expect("options");
    let mut case = Case::new(
        &["elbow"],
        &["a", "b", "c"],
        &[0.03, 0.05, 0.02],
        &[10.0],
        &[600.0, 900.0, 400.0],
    );
    recruiter.solve(&case.problem()).expect("first");
    case.moment_arms_m[2] = 0.0;
    let s = recruiter.solve(&case.problem()).expect("second");
    assert_eq!(recruiter.builds(), 2);
    assert_eq!(s.forces_n[2], 0.0);
    let want = single_joint_optimum(&[0.03, 0.05], &[600.0, 900.0], 10.0, 3.0);
    assert_rel(s.forces_n[0], want[0], 1e-6, "a");
}

/// 600 random problems (1-6 coordinates, 1-30 muscles, feasible loads and
/// random loads that are often unbalanceable, zero loads, every criterion,
/// bound on and off) never panic: each either meets the 1e-8 residual limit
/// with non-negative forces (within the bound when on) or returns a typed
/// `Unbalanceable`/`SolverFailed` error; at least 95 % of the feasible-load
/// cases are refined to the exact optimum.
#[test]
fn random_problems_never_panic_and_always_report() {
    let mut rng = Lcg(99);
    let (mut feasible, mut refined) = (0, 0);
    for seed in 0..600u64 {
        let n_c = 1 + (rng.next_f64() * 6.0) as usize;
        let n_m = 1 + (rng.next_f64() * 30.0) as usize;
        let mut case = synthetic_case(n_c, n_m, seed + 1);
        let random_load = seed % 3 == 0;
        if random_load {
            for r in &mut case.required_n_m {
                *r = (rng.next_f64() - 0.5) * 100.0;
            }
        }
        if seed % 7 == 0 {
            case.required_n_m[0] = 0.0;
        }
        let criterion = match seed % 4 {
            0 => Criterion::Polynomial { p: 2.0 },
            1 => Criterion::Polynomial { p: 3.0 },
            2 => Criterion::Polynomial {
                p: 1.3 + rng.next_f64() * 4.0,
            },
            _ => Criterion::MinMax,
        };
        let upper_bound = seed % 5 == 0;
        let opts = RecruitmentOptions {
            criterion,
            upper_bound,
            ..RecruitmentOptions::default()
        };
        match solve(&case.problem(), &opts) {
            Ok(s) => {
                assert!(
                    s.residual_rel < RESIDUAL_LIMIT,
                    "seed {seed}: residual {:e}",
                    s.residual_rel
                );
                assert!(s.forces_n.iter().all(|&f| f >= 0.0), "seed {seed}");
                if upper_bound {
                    assert!(
                        s.activities.iter().all(|&a| a <= 1.0 + 1e-12),
                        "seed {seed}"
                    );
                }
                if !random_load && !upper_bound && s.iterations > 0 {
                    feasible += 1;
                    refined += usize::from(s.refined);
                }
            }
            Err(RecruitmentError::Unbalanceable { coordinate, .. }) => {
                assert!(
                    case.coordinates.contains(&coordinate),
                    "seed {seed}: {coordinate}"
                );
            }
            Err(RecruitmentError::SolverFailed { .. }) => {}
            Err(e) => panic!("seed {seed}: unexpected error {e}"),
        }
    }
    assert!(
        refined * 100 >= feasible * 95,
        "refined {refined} of {feasible}"
    );
}
