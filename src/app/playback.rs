//! Running the simulation from the UI: how many steps a frame takes.
//!
//! The UI thread steps the simulation itself, in bounded chunks: each frame
//! asks for the steps that keep simulated time in pace with wall-clock time
//! times the speed factor (or as many as possible), and stops when the
//! frame's stepping budget of wall-clock time is spent, so the window keeps
//! drawing at an interactive rate however slow a step is. One step of the
//! arm takes about 0.1 ms, so real time at dt = 0.01 s uses about 1 % of a
//! frame; a worker thread would add synchronisation for no visible gain.

use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use crate::sim::{SimError, Simulation};

/// Slowest and fastest speed factors the speed slider offers.
pub const SPEED_RANGE: (f64, f64) = (0.1, 200.0);

/// How fast a running simulation advances.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "mode", rename_all = "snake_case")]
pub enum Speed {
    /// Simulated seconds per wall-clock second.
    Factor { factor: f64 },
    /// As many steps as the frame budget allows.
    AsFastAsPossible,
}

impl Default for Speed {
    fn default() -> Self {
        Speed::Factor { factor: 10.0 }
    }
}

/// Stepping state of the workbench.
#[derive(Debug, Clone, PartialEq)]
pub struct Playback {
    /// Run/pause.
    pub running: bool,
    /// Speed of a running simulation.
    pub speed: Speed,
    /// Steps asked for by Step / Step x N and not yet taken.
    pub pending_steps: usize,
    /// Wall-clock time a frame may spend stepping.
    pub frame_budget: Duration,
    /// Simulated time owed to a running simulation (fraction of a step).
    owed_s: f64,
}

impl Default for Playback {
    fn default() -> Self {
        Self {
            running: false,
            speed: Speed::default(),
            pending_steps: 0,
            frame_budget: Duration::from_millis(20),
            owed_s: 0.0,
        }
    }
}

/// What one frame of stepping did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Advance {
    /// Steps taken.
    pub steps: usize,
    /// The frame budget ran out before every wanted step was taken.
    pub budget_exhausted: bool,
    /// The protocol's end was reached (running stops there).
    pub finished: bool,
}

impl Playback {
    /// Steps a running simulation wants after `wall_dt_s` seconds, at
    /// `dt_s` per step; the fraction of a step left over is kept for the
    /// next frame, so slow speeds still advance. `usize::MAX` as fast as
    /// possible.
    pub fn wanted_running_steps(&mut self, wall_dt_s: f64, dt_s: f64) -> usize {
        if !self.running {
            self.owed_s = 0.0;
            return 0;
        }
        match self.speed {
            Speed::AsFastAsPossible => usize::MAX,
            Speed::Factor { factor } => {
                // A frame after a long stall (window hidden) must not try to
                // catch up minutes: at most a quarter second of wall time.
                let wall = wall_dt_s.clamp(0.0, 0.25);
                self.owed_s += wall * factor.clamp(SPEED_RANGE.0, SPEED_RANGE.1);
                let steps = (self.owed_s / dt_s).floor();
                self.owed_s -= steps * dt_s;
                steps as usize
            }
        }
    }

    /// One frame: the pending single steps, then a running simulation's
    /// share, until `frame_budget` is spent.
    pub fn advance(&mut self, sim: &mut Simulation, wall_dt_s: f64) -> Result<Advance, SimError> {
        let running_steps = self.wanted_running_steps(wall_dt_s, sim.dt_s());
        let wanted = self.pending_steps.saturating_add(running_steps);
        let start = Instant::now();
        let mut out = Advance::default();
        while out.steps < wanted {
            if sim.is_finished() {
                out.finished = true;
                self.running = false;
                self.pending_steps = 0;
                break;
            }
            // Check the clock every few steps: Instant::now costs about as
            // much as a small fraction of a step.
            if out.steps % 8 == 0 && out.steps > 0 && start.elapsed() >= self.frame_budget {
                out.budget_exhausted = true;
                break;
            }
            sim.step()?;
            out.steps += 1;
            self.pending_steps = self.pending_steps.saturating_sub(1);
        }
        if sim.is_finished() {
            out.finished = true;
            self.running = false;
            self.pending_steps = 0;
        }
        if out.budget_exhausted && matches!(self.speed, Speed::Factor { .. }) {
            // Behind schedule: drop the debt rather than race to repay it.
            self.owed_s = 0.0;
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// At speed factor 2 and dt = 0.01 s, a 0.1 s frame asks for 20 steps;
    /// at factor 0.1 fractions accumulate (0.1 s of wall time owes 0.01 s,
    /// one step per 0.1 s frame, not zero forever).
    #[test]
    fn running_steps_follow_the_speed_factor() {
        let mut p = Playback {
            running: true,
            speed: Speed::Factor { factor: 2.0 },
            ..Playback::default()
        };
        assert_eq!(p.wanted_running_steps(0.1, 0.01), 20);
        p.speed = Speed::Factor { factor: 0.1 };
        let total: usize = (0..10).map(|_| p.wanted_running_steps(0.1, 0.01)).sum();
        assert!((9..=10).contains(&total), "{total}");
        p.running = false;
        assert_eq!(p.wanted_running_steps(0.1, 0.01), 0);
    }

    /// A stall of ten seconds is treated as a quarter second, so the UI does
    /// not freeze catching up.
    #[test]
    fn a_long_stall_does_not_ask_for_minutes_of_steps() {
        let mut p = Playback {
            running: true,
            speed: Speed::Factor { factor: 1.0 },
            ..Playback::default()
        };
        assert_eq!(p.wanted_running_steps(10.0, 0.01), 25);
    }
}
