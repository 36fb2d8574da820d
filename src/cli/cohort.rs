//! `myofatigue cohort`: a study's population, subject by subject, on all
//! cores, sharded over a cluster's job array, merged and reported.

use anyhow::{bail, Context, Result};
use clap::Subcommand;
use myofatigue::cohort::{self, Cohort, RunEvent, RunOptions, Shard};
use std::path::PathBuf;
use std::sync::Mutex;

/// Arguments of `myofatigue cohort`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    command: CohortCommand,
}

#[derive(Subcommand, Debug)]
enum CohortCommand {
    /// Run every subject x trial of a plan (fatigued and control), in parallel, writing each run as it finishes.
    Run(RunArgs),
    /// Join shard folders into one set of tables, the same bytes as an unsharded run's.
    Merge(MergeArgs),
    /// Per trial and load: mean +- SD across subjects beside the published figures, ANOVA and Tukey across loads.
    Report(ReportArgs),
    /// List a plan's subjects and runs without running them.
    Plan(PlanArgs),
}

#[derive(clap::Args, Debug)]
struct RunArgs {
    /// The cohort plan (TOML; see assets/cohorts/README.md).
    plan: PathBuf,
    /// Results folder (created; see the layout in assets/cohorts/README.md).
    #[arg(long)]
    out: PathBuf,
    /// Run only the K-th of N partitions of the runs (1 <= K <= N), e.g. a job array's task.
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// Worker threads [default: one per core].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    threads: Option<u64>,
    /// Continue a folder that holds finished runs of the same plan and shard.
    #[arg(long)]
    resume: bool,
}

#[derive(clap::Args, Debug)]
struct MergeArgs {
    /// Shard results folders (each written by `cohort run --shard`).
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// The runs table to write (FILE.muscles.parquet and FILE.regions.parquet beside it).
    #[arg(long)]
    out: PathBuf,
}

#[derive(clap::Args, Debug)]
struct ReportArgs {
    /// A cohort's runs table (DIR/cohort.parquet or a merge's --out).
    file: PathBuf,
    /// Also write the report (Markdown) to this file.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Draw the distributions per load into this PNG.
    #[arg(long)]
    png: Option<PathBuf>,
}

#[derive(clap::Args, Debug)]
struct PlanArgs {
    /// The cohort plan.
    plan: PathBuf,
}

/// Runs the `cohort` subcommand.
pub fn run(args: Args) -> Result<()> {
    match args.command {
        CohortCommand::Run(a) => run_plan(a),
        CohortCommand::Merge(a) => merge(a),
        CohortCommand::Report(a) => report(a),
        CohortCommand::Plan(a) => plan(a),
    }
}

fn run_plan(args: RunArgs) -> Result<()> {
    let cohort = Cohort::load(&args.plan).context("reading the cohort plan")?;
    let shard = match &args.shard {
        Some(text) => Shard::parse(text)?,
        None => Shard::ALL,
    };
    let options = RunOptions {
        shard,
        threads: args.threads.map(|t| t as usize),
        resume: args.resume,
    };
    let todo = cohort.shard_runs(shard).len();
    let bar = super::progress::bar(todo as u64, "runs");
    let failures = Mutex::new(Vec::new());
    let on_event = |event: RunEvent<'_>| {
        match event {
            RunEvent::Done(r) => {
                if let Some(b) = &bar {
                    b.set_message(format!("{} {}", r.subject, r.trial));
                }
            }
            RunEvent::Failed(e) => {
                let line = myofatigue::error_chain(e);
                match &bar {
                    Some(b) => b.println(format!("error: {line}")),
                    None => eprintln!("error: {line}"),
                }
                if let Ok(mut f) = failures.lock() {
                    f.push(line);
                }
            }
        }
        if let Some(b) = &bar {
            b.inc(1);
        }
    };
    if let Some(b) = &bar {
        b.set_message("starting");
    }
    let started = std::time::Instant::now();
    let outcome = cohort
        .run(&args.out, &options, &on_event)
        .with_context(|| format!("running cohort {}", cohort.plan.name))?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    eprintln!(
        "cohort {} shard {shard}: {} runs, {} found finished, {} run now in {:.1} s, {} failed",
        cohort.plan.name,
        outcome.shard_runs,
        outcome.resumed,
        outcome.finished,
        started.elapsed().as_secs_f64(),
        outcome.failed.len()
    );
    if !outcome.failed.is_empty() {
        bail!(
            "{} of the shard's runs failed (the others are kept in {}; fix the plan and add --resume)",
            outcome.failed.len(),
            args.out.display()
        );
    }
    for t in &outcome.tables {
        println!("{}", t.display());
    }
    Ok(())
}

fn merge(args: MergeArgs) -> Result<()> {
    myofatigue::atomic::check_writable(&args.out)
        .with_context(|| format!("--out {}", args.out.display()))?;
    let files = cohort::merge(&args.dirs, &args.out).context("merging cohort shards")?;
    for f in files {
        println!("{}", f.display());
    }
    Ok(())
}

fn report(args: ReportArgs) -> Result<()> {
    for out in args.out.iter().chain(&args.png) {
        myofatigue::atomic::check_writable(out).with_context(|| format!("{}", out.display()))?;
    }
    let runs = cohort::report::read_runs(&args.file)
        .with_context(|| format!("reading {}", args.file.display()))?;
    let report = cohort::report::build(&runs)?;
    let text = format!(
        "## Cohort {}\n\n{}",
        args.file.display(),
        cohort::report::markdown(&report)
    );
    print!("{text}");
    if let Some(out) = &args.out {
        myofatigue::atomic::write_bytes_atomically(out, text.as_bytes())
            .with_context(|| format!("writing {}", out.display()))?;
    }
    if let Some(png) = &args.png {
        let img = myofatigue::render::cohort_chart::cohort_chart(&report);
        myofatigue::render::write_png_atomic(&img, png)
            .with_context(|| format!("writing {}", png.display()))?;
    }
    Ok(())
}

fn plan(args: PlanArgs) -> Result<()> {
    let cohort = Cohort::load(&args.plan).context("reading the cohort plan")?;
    println!(
        "cohort {}: {} subjects, {} runs (each fatigued + control), dt = {} s",
        cohort.plan.name,
        cohort.subjects.len(),
        cohort.runs.len(),
        cohort.plan.dt_s
    );
    println!("subject  sex     height_m  mass_kg  strength  MVC (N)");
    for s in &cohort.subjects {
        let mvc: Vec<String> = s
            .mvc_force_n
            .iter()
            .map(|(g, f)| format!("{} {f:.1}", g.name()))
            .collect();
        println!(
            "{:<8} {:<7} {:<9.3} {:<8.1} {:<9} {}",
            s.id,
            s.subject.sex.name(),
            s.subject.height_m,
            s.subject.mass_kg,
            if s.has_strength_factor {
                format!("{:.3}", s.subject.strength_factor)
            } else {
                "from MVC".into()
            },
            mvc.join(", ")
        );
    }
    let total_s: f64 = cohort
        .runs
        .iter()
        .map(|r| cohort.simulated_seconds(r))
        .sum();
    println!(
        "simulated time: {:.0} s ({:.1} h) in {} runs",
        total_s,
        total_s / 3600.0,
        cohort.runs.len()
    );
    Ok(())
}
