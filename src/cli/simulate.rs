//! `myofatigue simulate`: run a fatigue simulation and its control run.

use super::setup::SetupArgs;
use anyhow::{bail, Context, Result};
use clap::Args as ClapArgs;
use myofatigue::app::{Session, ViewSettings};
use myofatigue::protocol::ProtocolKind;
use myofatigue::sim::{
    ExportPlan, Layout, RegionAnalysis, RunKind, RunSummary, SimError, Simulation,
};
use std::path::PathBuf;

/// Run a fatigue simulation with its control run and report the change per muscle.
#[derive(ClapArgs, Debug)]
pub struct Args {
    #[command(flatten)]
    pub setup: SetupArgs,
    /// Write the history; the extension picks the format: .csv, .parquet,
    /// .json or .sto (OpenSim Storage). The long layout writes FILE (one
    /// row per step x run x muscle) with FILE.regions.EXT and FILE.steps.EXT
    /// beside it for .csv and .parquet (JSON: one object with the three
    /// tables), each with the run's metadata; .sto writes
    /// FILE_StaticOptimization_force.sto, FILE_StaticOptimization_activation.sto
    /// and FILE_F_cem.sto, and the same with FILE_control_ for the control
    /// run.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Layout of --out: long (tidy tables with metadata) or wide (one row
    /// per step, a column per muscle and quantity, as CSV; or the whole
    /// history as JSON).
    #[arg(long, default_value = "long", value_parser = parse_layout)]
    pub layout: Layout,
    /// Print a JSON summary instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Memory the history may take (MiB, 0: unbounded). A run whose records
    /// reach it keeps every second step from then on (then every fourth,
    /// ...), evenly spaced and with its last step, so that the history and
    /// --out hold between half and all of it; the summary still counts
    /// every step.
    #[arg(long, default_value_t = 224)]
    pub history_mb: usize,
    /// Re-run the set-up saved in this session file (the set-up flags are
    /// then left out): the workbench's Save or --save-session writes one.
    #[arg(
        long,
        help_heading = super::args::heading::MODEL,
        conflicts_with = super::setup::SETUP_GROUP
    )]
    pub session: Option<PathBuf>,
    /// Save the run as a session (set-up, history) that `gui --session`
    /// and `snapshot --session` open.
    #[arg(long, help_heading = super::args::heading::OUTPUT)]
    pub save_session: Option<PathBuf>,
}

fn parse_layout(s: &str) -> Result<Layout, String> {
    s.parse()
}

pub fn run(args: Args) -> Result<()> {
    // Format, layout and every file of the export are checked before the run.
    let plan = match &args.out {
        Some(out) => {
            // The path itself first: a folder or device is refused as such,
            // whatever its name.
            myofatigue::atomic::check_writable(out)
                .with_context(|| format!("--out {}", out.display()))?;
            let plan = ExportPlan::new(out, args.layout)
                .with_context(|| format!("--out {}", out.display()))?;
            for file in &plan.files {
                myofatigue::atomic::check_writable(file)
                    .with_context(|| format!("--out {}", file.display()))?;
            }
            Some(plan)
        }
        None => None,
    };
    if let Some(path) = &args.save_session {
        myofatigue::atomic::check_writable(path)
            .with_context(|| format!("--save-session {}", path.display()))?;
        let same = |f: &PathBuf| {
            same_file::is_same_file(f, path).unwrap_or(false) || f.as_path() == path.as_path()
        };
        if let Some(f) = plan.iter().flat_map(|p| &p.files).find(|f| same(f)) {
            bail!(
                "--save-session {} is also a file of --out ({}): one would overwrite the other",
                path.display(),
                f.display()
            );
        }
    }
    // A re-run keeps the session's view, so that --save-session over it
    // loses nothing the workbench showed.
    let (mut sim, view) = match &args.session {
        Some(path) => {
            // The saved history is not needed: the run is made again.
            let (session, sim) = Session::load(path)?;
            (sim, session.view)
        }
        None => {
            let config = args.setup.to_config()?;
            let sim = Simulation::new(config).context("setting up the simulation")?;
            (sim, ViewSettings::default())
        }
    };
    for note in sim.notes() {
        eprintln!("note: {note}");
    }
    sim.set_history_budget_bytes(args.history_mb.saturating_mul(1 << 20));
    let total = sim.total_steps();
    let bar = (total > super::progress::MIN_STEPS)
        .then(|| super::progress::bar(total as u64, "steps"))
        .flatten();
    // A step that cannot be solved cuts the run short: the steps before it
    // are kept, written and summarised, and the error says where and why.
    let mut cut_short: Option<SimError> = None;
    while !sim.is_finished() {
        match sim.step_n(200) {
            Ok(n) => {
                if let Some(b) = &bar {
                    b.inc(n as u64);
                }
            }
            Err(e) => {
                cut_short = Some(e);
                break;
            }
        }
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let result = report(&args, plan.as_ref(), &sim, &view, cut_short.as_ref());
    match cut_short {
        None => result,
        Some(e) => {
            let kept = sim.history().last().map_or(0.0, |r| r.t_s);
            let written = plan
                .as_ref()
                .filter(|_| !sim.history().is_empty() && result.is_ok())
                .map(|p| {
                    let files: Vec<String> =
                        p.files.iter().map(|f| f.display().to_string()).collect();
                    format!(
                        "; the history to t = {kept:.3} s is in {}",
                        files.join(", ")
                    )
                })
                .unwrap_or_default();
            result?;
            Err(anyhow::Error::new(e).context(format!(
                "the run was cut short at t = {:.3} s of {:.3} s{written}",
                sim.time_s(),
                sim.config().protocol.duration_s
            )))
        }
    }
}

/// Writes `--out` (as `plan` says) and prints the summary of what `sim`
/// recorded.
fn report(
    args: &Args,
    plan: Option<&ExportPlan>,
    sim: &Simulation,
    view: &ViewSettings,
    cut_short: Option<&SimError>,
) -> Result<()> {
    if sim.history().is_empty() {
        return Ok(());
    }
    if let Some(path) = &args.save_session {
        Session::new(sim.config().clone(), view.clone(), sim.history().clone())
            .save(path)
            .with_context(|| format!("--save-session {}", path.display()))?;
    }
    if let Some(plan) = plan {
        let files = plan.write(sim)?;
        if files.len() > 1 {
            let names: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
            eprintln!("history written to {}", names.join(", "));
        }
    }
    if let ProtocolKind::Measured(m) = &sim.config().protocol.kind {
        if m.is_unloaded() {
            eprintln!(
                "note: {} gives no external force (no force_n column, or zero throughout): the run is an unloaded movement",
                m.source.display()
            );
        }
    }
    let fallbacks = |run: RunKind| {
        sim.history()
            .fallback_counts(run)
            .into_iter()
            .map(|(f, n)| (f.label(), n))
            .collect::<Vec<_>>()
    };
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
            "recruitment_fallbacks": {
                "fatigued": fallbacks(RunKind::Fatigued),
                "control": fallbacks(RunKind::Control),
            },
            "cut_short": cut_short.map(|e| serde_json::json!({
                "at_s": sim.time_s(),
                "reason": e.to_string(),
            })),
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
        "model {}, fatigue {}, {} steps of {} s over {:.2} s{}",
        sim.model().name,
        sim.config().fatigue.name(),
        summary.steps,
        sim.dt_s(),
        summary.duration_s,
        if cut_short.is_some() {
            format!(
                " (cut short: the protocol runs {:.2} s)",
                sim.config().protocol.duration_s
            )
        } else {
            String::new()
        }
    );
    for (run, name) in [
        (RunKind::Fatigued, "fatigued"),
        (RunKind::Control, "control"),
    ] {
        let counts = fallbacks(run);
        if !counts.is_empty() {
            let list: Vec<String> = counts.iter().map(|(f, n)| format!("{n} {f}")).collect();
            println!(
                "recruitment fallbacks, {name} run (steps where the interior-point solver stopped short): {}",
                list.join(", ")
            );
        }
    }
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
