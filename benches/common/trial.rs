//! The whole-trial timing the simulation benches share: a study trial run
//! from set-up to its end, the set-up alone, and the time per step.

use myofatigue::sim::{SimConfig, Simulation};
use std::hint::black_box;
use std::time::Instant;

pub struct TrialTiming {
    /// Median over the runs of the whole run, set-up (model, scaling,
    /// maximum-torque search) included (s).
    pub whole_s: f64,
    /// One set-up alone (s).
    pub setup_s: f64,
    pub steps: usize,
}

impl TrialTiming {
    /// The whole run less its set-up, per step (s).
    pub fn per_step_s(&self) -> f64 {
        (self.whole_s - self.setup_s) / self.steps as f64
    }
}

/// Times `runs` whole runs of `config` and one set-up.
pub fn time_trial(config: &SimConfig, runs: usize) -> TrialTiming {
    let mut times: Vec<f64> = (0..runs)
        .map(|_| {
            let t = Instant::now();
            let mut sim = Simulation::new(config.clone()).expect("set-up");
            sim.run_to_end().expect("run");
            black_box(sim.history().len());
            t.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    let t = Instant::now();
    let sim = Simulation::new(config.clone()).expect("set-up");
    let setup_s = t.elapsed().as_secs_f64();
    TrialTiming {
        whole_s: times[runs / 2],
        setup_s,
        steps: sim.total_steps(),
    }
}
