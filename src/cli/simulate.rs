//! `myofatigue simulate`: run a fatigue simulation and its control run.

use super::setup::SetupArgs;
use anyhow::{Context, Result};
use clap::Args as ClapArgs;
use indicatif::{ProgressBar, ProgressStyle};
use myofatigue::sim::{write_csv, write_json, RegionAnalysis, RunSummary, Simulation};
use std::io::IsTerminal;
use std::path::PathBuf;

/// Run a fatigue simulation with its control run and report the change per muscle.
#[derive(ClapArgs, Debug)]
pub struct Args {
    #[command(flatten)]
    pub setup: SetupArgs,
    /// Write the history, one row per step: CSV, or JSON when the name ends in .json.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print a JSON summary instead of a table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: Args) -> Result<()> {
    let config = args.setup.to_config()?;
    let mut sim = Simulation::new(config).context("setting up the simulation")?;
    let total = sim.total_steps();
    let bar = (total > 2000 && std::io::stderr().is_terminal()).then(|| {
        let bar = ProgressBar::new(total as u64);
        bar.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} steps {elapsed_precise} eta {eta}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar
    });
    while !sim.is_finished() {
        let n = sim.step_n(200)?;
        if let Some(b) = &bar {
            b.inc(n as u64);
        }
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    if let Some(out) = &args.out {
        if out.extension().is_some_and(|e| e == "json") {
            write_json(sim.history(), out)?;
        } else {
            write_csv(sim.history(), out)?;
        }
    }
    let summary = RunSummary::of(sim.history()).context("the simulation recorded no step")?;
    if args.json {
        let muscles: Vec<_> = summary
            .muscles
            .iter()
            .map(|m| {
                serde_json::json!({
                    "name": m.name,
                    "region": m.region,
                    "fatigued": {
                        "start_activity": m.start_activity,
                        "end_activity": m.end_activity,
                        "start_strength_fraction": m.start_strength_fraction,
                        "end_strength_fraction": m.end_strength_fraction,
                        "end_state_of_fatigue_percent": m.end_state_of_fatigue_percent,
                    },
                    "control": {
                        "start_activity": m.control_start_activity,
                        "end_activity": m.control_end_activity,
                        "start_strength_fraction": 1.0,
                        "end_strength_fraction": m.control_end_strength_fraction,
                    },
                })
            })
            .collect();
        let out = serde_json::json!({
            "model": sim.model().name,
            "protocol": sim.config().protocol.kind,
            "fatigue": sim.config().fatigue.name(),
            "duration_s": summary.duration_s,
            "steps": summary.steps,
            "dt_s": sim.dt_s(),
            "max_torque_n_m": sim.max_torque_at(sim.history().records.first().map(|r| r.q_rad[sim.model().coordinate_index(&sim.config().protocol.coordinate).unwrap_or(0)]).unwrap_or(0.0)),
            "muscles": muscles,
            "regions": RegionAnalysis::of(sim.history()),
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    let driven = sim
        .model()
        .coordinate_index(&sim.config().protocol.coordinate)
        .unwrap_or(0);
    let q0 = sim
        .history()
        .records
        .first()
        .map(|r| r.q_rad[driven])
        .unwrap_or(0.0);
    println!(
        "maximum external torque about {} at {:.1} deg: {:.2} N m",
        sim.config().protocol.coordinate,
        q0.to_degrees(),
        sim.max_torque_at(q0)
    );
    println!(
        "model {}, fatigue {}, {} steps of {} s over {:.2} s",
        sim.model().name,
        sim.config().fatigue.name(),
        summary.steps,
        sim.dt_s(),
        summary.duration_s
    );
    println!(
        "{:<22} {:<14} {:>9} {:>9} {:>9} {:>9} {:>8} {:>9}",
        "muscle", "region", "act0", "act_end", "Fcem_end", "ctl_act", "SoF %", "change"
    );
    for m in summary
        .muscles
        .iter()
        .filter(|m| m.start_activity > 0.005 || m.end_activity > 0.005)
    {
        println!(
            "{:<22} {:<14} {:>9.4} {:>9.4} {:>9.4} {:>9.4} {:>8.1} {:>+8.1}%",
            m.name,
            m.region,
            m.start_activity,
            m.end_activity,
            m.end_strength_fraction,
            m.control_end_activity,
            m.end_state_of_fatigue_percent,
            m.activity_change() * 100.0
        );
    }
    let silent = summary
        .muscles
        .iter()
        .filter(|m| m.start_activity <= 0.005 && m.end_activity <= 0.005)
        .count();
    println!("({silent} muscles with activity below 0.5 % not shown)");
    if let Some(analysis) = RegionAnalysis::of(sim.history()) {
        print_regions(&analysis);
    }
    Ok(())
}

/// The recruitment analysis as text: each region's summed force normalised
/// to the control run over the first and last tenth, the region ratios and
/// the watched muscle groups (shown for models with more than one region).
fn print_regions(a: &RegionAnalysis) {
    if a.regions.len() < 2 {
        return;
    }
    println!(
        "\nregion force, fatigued / control, mean over t <= {:.2} s -> t >= {:.2} s:",
        a.first_window_end_s, a.last_window_start_s
    );
    for r in &a.regions {
        println!(
            "  {:<24} {:>7.4} -> {:>7.4}   ({:.1} N -> {:.1} N fatigued)",
            r.region,
            r.first_window.normalised,
            r.last_window.normalised,
            r.first_window.fatigued,
            r.last_window.fatigued
        );
    }
    for q in &a.ratios {
        println!(
            "  {:<24} {:>7.4} -> {:>7.4}   (ratio fatigued / ratio control)",
            format!("{} / {}", q.numerator, q.denominator),
            q.first_window.normalised,
            q.last_window.normalised
        );
    }
    for g in &a.groups {
        println!(
            "  {:<24} peak activity {:.1} % fatigued, {:.1} % control: {}",
            g.group,
            g.peak_activity_fatigued * 100.0,
            g.peak_activity_control * 100.0,
            if g.active_fatigued || g.active_control {
                format!(
                    "active (> {:.0} %): {}",
                    a.active_threshold * 100.0,
                    g.active_muscles.join(", ")
                )
            } else {
                "inactive".to_string()
            }
        );
    }
}
