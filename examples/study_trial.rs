//! Run one of the study's trials and print the strength each muscle lost.
//!
//! ```text
//! cargo run --release --example study_trial                 # elbow-isometric
//! cargo run --release --example study_trial -- trunk-isometric
//! ```
//!
//! The trial names are those of `myofatigue validate` (elbow-isometric,
//! elbow-dynamic, trunk-isometric, trunk-dynamic).

use anyhow::{bail, Context, Result};
use myofatigue::sim::trials::StudyTrial;
use myofatigue::sim::{RunSummary, Simulation};

fn main() -> Result<()> {
    let name = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "elbow-isometric".into());
    let Some(trial) = StudyTrial::from_name(&name) else {
        bail!("unknown trial '{name}' (trials: {})", StudyTrial::names());
    };
    // The study's mean subject of the trial's group, at a 0.1 s step.
    let mut sim = Simulation::new(trial.config(0.1)).context("setting up the trial")?;
    for note in sim.notes() {
        eprintln!("note: {note}");
    }
    sim.run_to_end().context("running the trial")?;
    let summary = RunSummary::of(sim.history()).context("the trial recorded no step")?;

    println!(
        "{} ({:.1} s, {} steps)",
        trial.label(),
        summary.duration_s,
        summary.steps
    );
    println!(
        "{:<28} {:<20} {:>9} {:>10} {:>10}",
        "muscle", "region", "F_max (N)", "activity", "strength"
    );
    let mut muscles: Vec<_> = summary
        .muscles
        .iter()
        .filter(|m| m.start_activity > 0.01 || m.end_activity > 0.01)
        .collect();
    muscles.sort_by(|a, b| b.capacity_loss().total_cmp(&a.capacity_loss()));
    // The 25 that lost most; the rest lost less.
    let shown = muscles.len().min(25);
    for m in &muscles[..shown] {
        println!(
            "{:<28} {:<20} {:>9.0} {:>4.2}->{:<4.2} {:>9.1} %",
            m.name,
            m.region,
            m.f_max_n,
            m.start_activity,
            m.end_activity,
            -100.0 * m.capacity_loss()
        );
    }
    if muscles.len() > shown {
        println!("... and {} more active muscles", muscles.len() - shown);
    }
    Ok(())
}
