//! Time per simulation step (fatigued and control run) on the built-in trunk
//! model (300 muscle elements with the shoulder girdle and arms, 29 balanced
//! coordinates), and for the
//! whole study trial: 120 s isometric at 50 % and dt = 0.01 s (12001 steps).
//! Goal: the whole trial in under 10 s on this machine. Also the per-step
//! time of the other recruitment criteria (p = 2, p = 5, min/max), which
//! shows where the time goes: the polynomial criteria take the
//! warm-started dual Newton path (p = 5 since its stopping test is relative
//! to the equations' terms: before, about 57 ms per step), min/max an
//! interior-point LP every step and its tie-break the warm path (before,
//! a second interior-point solve: about 10.5 ms per step). The refinement
//! and polish walk the reduced matrix by columns without its zeros (a muscle
//! spans about 6 of the 29 rows): the trial went from 16.9 s to 6.9 s with
//! that (`simulate --trial trunk-isometric`, same output byte for byte).
//!
//! Issue "Cohorts" asks a trunk step (fatigued + control) of 60 us or less;
//! the bench prints the isometric and dynamic per-step figures and their
//! ratio to the baselines below.
//!
//! Run: `cargo bench --bench trunk`

#[path = "common/trial.rs"]
mod trial;

/// The allocator the `myofatigue` binary runs with (see `src/main.rs`), so
/// the figures are the command's.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

use criterion::{criterion_group, criterion_main, Criterion};
use myofatigue::recruitment::Criterion as Recruitment;
use myofatigue::sim::validation::Contraction;
use myofatigue::sim::validation_trunk::trunk_trial_config;
use myofatigue::sim::{SimConfig, Simulation};
use std::hint::black_box;
use std::time::Instant;

const GOAL_S: f64 = 10.0;
/// Goal per step, fatigued + control (issue "Cohorts").
const STEP_GOAL_US: f64 = 60.0;
/// Per step before the warm path took chord steps, kept its reduction's
/// structure between poses and fell back to a damped dual ascent instead
/// of the interior-point solver (release build on this 2-core machine,
/// `simulate --trial trunk-isometric|trunk-dynamic`, (t(120 s) - t(1 s)) /
/// 11 900 steps): the baseline the ratios below are taken to. This
/// machine's speed drifts by up to 2x over a day: compare against the
/// baseline binary rerun in the same hour (back to back, the change made
/// the isometric step 1.37x and the dynamic step 1.6-1.7x faster).
const BASELINE_ISOMETRIC_US: f64 = 156.0;
const BASELINE_DYNAMIC_US: f64 = 750.0;
/// A protocol long enough never to end while measured (1e6 steps of 0.01 s,
/// half the most a run may hold).
const LONG_S: f64 = 1e4;
/// Steps a measured simulation takes before its clock runs: the first is a
/// cold interior-point solve, the next three fill the warm start's
/// extrapolation.
const WARM_STEPS: usize = 4;

fn config(criterion: Recruitment, duration_s: f64) -> SimConfig {
    let mut c = trunk_trial_config(Contraction::Isometric, 50.0, duration_s, 0.01);
    c.criterion = criterion;
    c
}

/// Median time of `n` steps after `warm` warm-up steps (s per step).
fn per_step(criterion: Recruitment, warm: usize, n: usize) -> f64 {
    let mut sim = Simulation::new(config(criterion, LONG_S)).expect("set-up");
    sim.step_n(warm).expect("warm-up");
    let mut times: Vec<f64> = (0..n)
        .map(|_| {
            let t = Instant::now();
            black_box(sim.step().map(|r| r.t_s).ok());
            t.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[n / 2]
}

fn bench(c: &mut Criterion) {
    let p3 = Recruitment::Polynomial { p: 3.0 };
    let isometric = trial::time_trial(
        &trunk_trial_config(Contraction::Isometric, 50.0, 120.0, 0.01),
        3,
    );
    let dynamic = trial::time_trial(
        &trunk_trial_config(Contraction::Dynamic, 50.0, 120.0, 0.01),
        3,
    );
    let (step, whole, setup, steps) = (
        isometric.per_step_s(),
        isometric.whole_s,
        isometric.setup_s,
        isometric.steps,
    );
    let (dynamic_step, dynamic_whole, dynamic_setup) =
        (dynamic.per_step_s(), dynamic.whole_s, dynamic.setup_s);
    // The study trial's steps over and over (started again at its end):
    // a hold far beyond the trial's 120 s would measure muscles more
    // exhausted than the study's, and a history beyond its budget. Each
    // sample gets a new simulation, whose first step (the interior-point
    // solve the warm starts then follow) is taken before the clock runs.
    c.bench_function("trunk step (fatigued + control), p = 3", |b| {
        let mut sim = Simulation::new(config(p3, 120.0)).expect("set-up");
        sim.step_n(WARM_STEPS).expect("warm-up");
        b.iter(|| {
            if sim.is_finished() {
                sim.reset();
            }
            black_box(sim.step().map(|r| r.t_s).ok())
        })
    });
    println!("\nsimulation, built-in trunk, 50 % isometric at 12.5 deg, 120 s at dt = 0.01 s ({steps} steps)");
    println!(
        "whole trial (median of 3): {:.3} s  (goal {GOAL_S} s: {:.2}x the goal)",
        whole,
        whole / GOAL_S
    );
    println!(
        "of which set-up (scaling, maximum-torque search): {setup:.3} s; per step: {:.1} us  ({:.2}x faster than the baseline {BASELINE_ISOMETRIC_US} us; goal {STEP_GOAL_US} us: {:.2}x the goal)",
        step * 1e6,
        BASELINE_ISOMETRIC_US / (step * 1e6),
        step * 1e6 / STEP_GOAL_US
    );
    println!(
        "dynamic trial at 50 %, 120 s: {dynamic_whole:.3} s (set-up {dynamic_setup:.3} s); per step: {:.1} us  ({:.2}x faster than the baseline {BASELINE_DYNAMIC_US} us)",
        dynamic_step * 1e6,
        BASELINE_DYNAMIC_US / (dynamic_step * 1e6)
    );
    println!("per step by criterion (median, fatigued + control):");
    for (label, criterion, n) in [
        ("p = 2", Recruitment::Polynomial { p: 2.0 }, 200),
        ("p = 3", p3, 200),
        ("p = 5", Recruitment::Polynomial { p: 5.0 }, 100),
        ("min/max", Recruitment::MinMax, 40),
    ] {
        let s = per_step(criterion, WARM_STEPS, n);
        println!(
            "  {label:<8} {:>9.1} us  ({:.1}x p = 3)",
            s * 1e6,
            s / per_step(p3, WARM_STEPS, 50)
        );
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(3)).warm_up_time(std::time::Duration::from_millis(500));
    targets = bench
}
criterion_main!(benches);
