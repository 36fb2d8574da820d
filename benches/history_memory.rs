//! Memory a simulation's history takes, in bytes per simulated second, for
//! 1800 s isometric trials at dt = 0.01 s on the built-in arm (50 %) and
//! trunk (the study's 50 % trial held 15 times as long), with the default
//! history budget and without one (computed from the bytes of a record),
//! and the process's peak resident memory. Goal: an 1800 s trunk trial under
//! 300 MB resident.
//!
//! Run: `cargo bench --bench history_memory`

use myofatigue::sim::validation::Contraction;
use myofatigue::sim::validation_trunk::trunk_trial_config;
use myofatigue::sim::{SimConfig, Simulation, DEFAULT_HISTORY_BUDGET_BYTES};
use std::time::Instant;

const DURATION_S: f64 = 1800.0;
const GOAL_MB: f64 = 300.0;

/// The process's peak resident memory (MB), from /proc (Linux only).
fn peak_resident_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

fn measure(name: &str, config: SimConfig) {
    let start = Instant::now();
    let mut sim = Simulation::new(config).expect("set-up");
    sim.run_to_end().expect("the trial runs");
    let h = sim.history();
    let kept: usize = h.records.iter().map(|r| r.bytes()).sum();
    let per_record = kept as f64 / h.records.len().max(1) as f64;
    let unbounded = per_record * h.steps_recorded() as f64;
    println!(
        "{name}: {} steps in {:.1} s, {} records kept (every {} steps); history {:.1} MB = {:.0} bytes per simulated second (unbounded: {:.1} MB = {:.0} B/s; budget {} MB)",
        h.steps_recorded(),
        start.elapsed().as_secs_f64(),
        h.records.len(),
        h.record_every,
        kept as f64 / 1e6,
        kept as f64 / DURATION_S,
        unbounded / 1e6,
        unbounded / DURATION_S,
        DEFAULT_HISTORY_BUDGET_BYTES >> 20,
    );
    if let Some(mb) = peak_resident_mb() {
        println!(
            "  peak resident so far: {mb:.0} MB (goal for the trunk: under {GOAL_MB} MB: {:.2}x the goal)",
            mb / GOAL_MB
        );
    }
}

fn main() {
    // The trunk first, so that the peak resident figure is its own.
    measure(
        "trunk 50 % isometric, 1800 s",
        trunk_trial_config(Contraction::Isometric, 50.0, DURATION_S, 0.01),
    );
    measure(
        "arm 50 % isometric, 1800 s",
        SimConfig::elbow_isometric(50.0, DURATION_S),
    );
}
