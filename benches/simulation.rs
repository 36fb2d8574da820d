//! Time per simulation step (fatigued and control run) on the built-in arm,
//! and for the whole study trial: 92 s isometric at 50 % and dt = 0.01 s
//! (9201 steps). Goal: the whole trial in under 1 s on this machine.
//!
//! Run: `cargo bench --bench simulation`

#[path = "common/trial.rs"]
mod trial;

use criterion::{criterion_group, criterion_main, Criterion};
use myofatigue::sim::{SimConfig, Simulation};
use std::hint::black_box;

const GOAL_S: f64 = 1.0;

fn bench(c: &mut Criterion) {
    let config = SimConfig::elbow_isometric(50.0, 92.0);
    // Whole trial, set-up (model, scaling, maximum-torque search) included.
    let timing = trial::time_trial(&config, 5);
    let (whole, setup, steps, per_step) = (
        timing.whole_s,
        timing.setup_s,
        timing.steps,
        timing.per_step_s(),
    );
    c.bench_function("arm step (fatigued + control)", |b| {
        let mut sim = Simulation::new(SimConfig::elbow_isometric(50.0, 1e4)).expect("set-up");
        b.iter(|| black_box(sim.step().map(|r| r.t_s).ok()))
    });
    println!("\nsimulation, built-in arm, 50 % isometric, 92 s at dt = 0.01 s ({steps} steps)");
    println!(
        "whole trial (median of 5): {:.3} s  (goal {GOAL_S} s: {:.2}x the goal)",
        whole,
        whole / GOAL_S
    );
    println!(
        "of which set-up: {:.3} s; per step (fatigued + control): {:.1} us",
        setup,
        per_step * 1e6
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(3)).warm_up_time(std::time::Duration::from_millis(500));
    targets = bench
}
criterion_main!(benches);
