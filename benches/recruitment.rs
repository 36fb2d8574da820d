//! Time per recruitment solve on real model files: the OpenSim 6-muscle arm
//! fixture (`tests/fixtures/arm2dof.toml`, shoulder 0 deg, elbow 90 deg,
//! 20 N at the hand) and the built-in 40-muscle arm (default pose, its
//! default 50 N hand load; elbow protocols' rig-supported shoulder), for
//! p = 2, p = 3 and min/max.
//!
//! Two ways per case: `fresh` sets everything up per call (`solve`), as a
//! one-off static optimisation does; `stepping` reuses one `Recruiter` with
//! strengths that change a little every call, as the simulation does.
//! Prints microseconds per solve and the ratio to OpenSim's static
//! optimisation (about 4 ms per frame on this machine) and a SciPy SLSQP
//! solve (1-2 ms; 1.5 ms used).
//!
//! Run: `cargo bench --bench recruitment`

use criterion::{criterion_group, criterion_main, Criterion as Bench};
use glam::DVec3;
use myofatigue::dynamics::{equilibrium_over, Equilibrium, MotionState};
use myofatigue::model::{load_builtin, parse_model, LoadFrame, Model, NodeLoad};
use myofatigue::recruitment::{
    solve, Criterion, Recruiter, RecruitmentOptions, RecruitmentProblem,
};
use std::hint::black_box;
use std::time::Instant;

const OPENSIM_SO_S: f64 = 4e-3;
const SLSQP_S: f64 = 1.5e-3;

struct Case {
    name: String,
    eq: Equilibrium,
    strengths: Vec<f64>,
}

fn case(name: &str, model: &Model, node: &str, force: DVec3, rows: &[usize]) -> Case {
    let node = model.node_index(node).expect("load node");
    let load = NodeLoad {
        node,
        force_n: force,
        torque_n_m: DVec3::ZERO,
        frame: LoadFrame::Global,
    };
    let eq = equilibrium_over(
        model,
        &MotionState::at_rest(model.default_coordinates()),
        &[load],
        rows,
    )
    .expect("equilibrium");
    Case {
        name: name.into(),
        eq,
        strengths: model.muscles.iter().map(|m| m.strength_n).collect(),
    }
}

fn cases() -> Vec<Case> {
    let fixture = parse_model(
        include_str!("../tests/fixtures/arm2dof.toml"),
        "arm2dof.toml",
    )
    .expect("fixture");
    let arm = load_builtin("arm").expect("arm");
    let shoulder: Vec<usize> = [
        "shoulder_flexion",
        "shoulder_abduction",
        "shoulder_rotation",
    ]
    .iter()
    .filter_map(|n| arm.coordinate_index(n))
    .collect();
    let arm_rows: Vec<usize> = arm
        .balanced_coordinates()
        .into_iter()
        .filter(|i| !shoulder.contains(i))
        .collect();
    vec![
        case(
            "fixture 2x6",
            &fixture,
            "hand",
            DVec3::new(0.0, -20.0, 0.0),
            &fixture.balanced_coordinates(),
        ),
        case(
            "arm 7x40",
            &arm,
            "hand_load",
            DVec3::new(0.0, -50.0, 0.0),
            &arm.balanced_coordinates(),
        ),
        case(
            "arm 4x40 (shoulder supported)",
            &arm,
            "hand_load",
            DVec3::new(0.0, -50.0, 0.0),
            &arm_rows,
        ),
    ]
}

fn problem<'a>(c: &'a Case, strengths: &'a [f64]) -> RecruitmentProblem<'a> {
    RecruitmentProblem {
        coordinate_names: &c.eq.coordinate_names,
        muscle_names: &c.eq.muscle_names,
        moment_arms_m: &c.eq.moment_arms_m,
        required_n_m: &c.eq.required_n_m,
        strengths_n: strengths,
        min_activities: &[],
    }
}

/// Seconds per solve, measured over `n` calls (median of 5 rounds).
fn seconds_per_solve(mut f: impl FnMut(usize), n: usize) -> f64 {
    let mut rounds: Vec<f64> = (0..5)
        .map(|r| {
            let t = Instant::now();
            for k in 0..n {
                f(r * n + k);
            }
            t.elapsed().as_secs_f64() / n as f64
        })
        .collect();
    rounds.sort_by(f64::total_cmp);
    rounds[2]
}

fn bench(c: &mut Bench) {
    let criteria = [
        ("p=2", Criterion::Polynomial { p: 2.0 }),
        ("p=3", Criterion::Polynomial { p: 3.0 }),
        ("min/max", Criterion::MinMax),
    ];
    let mut summary = Vec::new();
    for case in cases() {
        for (label, criterion) in criteria {
            let options = RecruitmentOptions {
                criterion,
                ..RecruitmentOptions::default()
            };
            let fresh = seconds_per_solve(
                |_| drop(black_box(solve(&problem(&case, &case.strengths), &options))),
                200,
            );
            let mut recruiter = Recruiter::new(options.clone()).expect("recruiter");
            let mut strengths = case.strengths.clone();
            let stepping = seconds_per_solve(
                |k| {
                    // Strengths fall a little per step, as under fatigue.
                    let f = 1.0 - 1e-5 * (k % 5000) as f64;
                    for (s, s0) in strengths.iter_mut().zip(&case.strengths) {
                        *s = s0 * f;
                    }
                    drop(black_box(recruiter.solve(&problem(&case, &strengths))));
                },
                2000,
            );
            summary.push((format!("{} {label}", case.name), fresh, stepping));
            let name = format!("{} {label} stepping", case.name);
            let mut recruiter = Recruiter::new(options).expect("recruiter");
            c.bench_function(&name, |b| {
                b.iter(|| black_box(recruiter.solve(&problem(&case, &case.strengths))))
            });
        }
    }
    println!("\nrecruitment: microseconds per solve and speed-up over OpenSim static optimisation (4 ms) / SciPy SLSQP (1.5 ms)");
    println!(
        "{:<42} {:>10} {:>16} {:>10} {:>16}",
        "case", "fresh us", "x OpenSim/SLSQP", "step us", "x OpenSim/SLSQP"
    );
    for (name, fresh, step) in summary {
        println!(
            "{name:<42} {:>10.1} {:>7.0} / {:<7.0} {:>10.1} {:>7.0} / {:<7.0}",
            fresh * 1e6,
            OPENSIM_SO_S / fresh,
            SLSQP_S / fresh,
            step * 1e6,
            OPENSIM_SO_S / step,
            SLSQP_S / step
        );
    }
    println!("goal of a later issue: under 20 us per fixture solve");
}

criterion_group! {
    name = benches;
    config = Bench::default().sample_size(20).measurement_time(std::time::Duration::from_secs(2)).warm_up_time(std::time::Duration::from_millis(300));
    targets = bench
}
criterion_main!(benches);
