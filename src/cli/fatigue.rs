//! `myofatigue fatigue`: one muscle held at a constant target under a chosen
//! fatigue model, printed as a table (or CSV) with its endurance time.

use std::io::{BufWriter, Write};

use super::args::{heading, FatigueArg, JointArg};
use anyhow::{bail, Context, Result};
use myofatigue::fatigue::{
    drive_constant_target, ConstantTargetRun, ConstantTargetSample, FatigueModel, JointClass,
    MuscleFatigueInput,
};

/// Rows the table shows when neither `--csv` nor `--every` is given.
const TABLE_ROWS: usize = 20;

/// Options of `myofatigue fatigue`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Fatigue model.
    #[arg(
        long,
        alias = "model",
        value_enum,
        ignore_case = true,
        default_value = "study",
        help_heading = heading::FATIGUE
    )]
    pub fatigue: FatigueArg,
    /// Model parameters as KEY=VALUE,...
    ///
    /// E.g. `a=0.003182,R=0.04` (study), `k=1` (ma2009),
    /// `F=0.00912,R=0.00094,r=15` (3cc-r).
    #[arg(long, help_heading = heading::FATIGUE)]
    pub params: Option<String>,
    /// Joint class of the muscle (endurance-time model, 3CC-r rates).
    #[arg(long, value_enum, ignore_case = true, default_value = "elbow", help_heading = heading::MUSCLE)]
    pub joint: JointArg,
    /// Region tag of the muscle (picks the study's rate a).
    ///
    /// Default: `lower_back` for the trunk, `arm_flexor` otherwise.
    #[arg(long, help_heading = heading::MUSCLE)]
    pub region: Option<String>,
    /// Unfatigued strength F_max of the muscle (N).
    #[arg(long = "f-max", default_value_t = 1000.0, help_heading = heading::MUSCLE)]
    pub f_max_n: f64,
    /// Target force as a fraction of F_max.
    #[arg(long, default_value_t = 0.5, help_heading = heading::PROTOCOL)]
    pub target: f64,
    /// Length of the hold (s).
    #[arg(long = "duration", default_value_t = 120.0, help_heading = heading::PROTOCOL)]
    pub duration_s: f64,
    /// Time step (s).
    #[arg(long = "dt", default_value_t = 0.01, help_heading = heading::PROTOCOL)]
    pub dt_s: f64,
    /// Print CSV instead of a table (the endurance time goes to stderr).
    ///
    /// Every step, or every N-th with --every.
    #[arg(long, help_heading = heading::OUTPUT)]
    pub csv: bool,
    /// Print every N-th step [default: all for CSV, about 20 rows for the table].
    #[arg(long, help_heading = heading::OUTPUT)]
    pub every: Option<usize>,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    let mut kind = args.fatigue.kind();
    if let Some(text) = &args.params {
        kind.apply_params(text)
            .with_context(|| format!("--params {text}"))?;
    }
    if args.every == Some(0) {
        bail!("--every must be at least 1");
    }
    let JointArg(joint) = args.joint;
    let region = args.region.clone().unwrap_or_else(|| match joint {
        JointClass::Trunk => "lower_back".to_string(),
        _ => "arm_flexor".to_string(),
    });
    let muscle = MuscleFatigueInput::new("muscle", args.f_max_n, joint, region);
    let model = kind.build();
    let run = drive_constant_target(
        model.as_ref(),
        &muscle,
        args.target,
        args.duration_s,
        args.dt_s,
    )
    .with_context(|| format!("driving the {} model", kind.name()))?;

    let stdout = std::io::stdout();
    let mut out = BufWriter::new(stdout.lock());
    if args.csv {
        write_csv(&mut out, &run, args.every.unwrap_or(1)).context("writing CSV to stdout")?;
        out.flush().context("writing CSV to stdout")?;
        eprintln!("{}", endurance_line(&run, &args));
    } else {
        let steps = run.samples.len().saturating_sub(1);
        let every = args
            .every
            .unwrap_or_else(|| steps.div_ceil(TABLE_ROWS).max(1));
        write_table(&mut out, &run, every, model.as_ref(), &muscle, &args)
            .context("writing to stdout")?;
        writeln!(out, "{}", endurance_line(&run, &args)).context("writing to stdout")?;
        out.flush().context("writing to stdout")?;
    }
    Ok(())
}

/// Indices of the rows to print: every `every`-th sample and the last one.
fn row_indices(count: usize, every: usize) -> impl Iterator<Item = usize> {
    let last = count.saturating_sub(1);
    (0..count).filter(move |index| index % every == 0 || *index == last)
}

fn write_csv(out: &mut impl Write, run: &ConstantTargetRun, every: usize) -> std::io::Result<()> {
    writeln!(
        out,
        "t_s,force_n,f_cem_n,capacity_fraction,activity,sof_percent,ma,mr,mf"
    )?;
    let optional = |value: Option<f64>| value.map(|v| v.to_string()).unwrap_or_default();
    for index in row_indices(run.samples.len(), every) {
        let Some(s) = run.samples.get(index) else {
            continue;
        };
        writeln!(
            out,
            "{},{},{},{},{},{},{},{},{}",
            s.t_s,
            s.force_n,
            s.f_cem_n,
            s.capacity_fraction,
            s.activity,
            s.sof_percent,
            optional(s.ma),
            optional(s.mr),
            optional(s.mf)
        )?;
    }
    Ok(())
}

fn write_table(
    out: &mut impl Write,
    run: &ConstantTargetRun,
    every: usize,
    model: &dyn FatigueModel,
    muscle: &MuscleFatigueInput,
    args: &Args,
) -> std::io::Result<()> {
    writeln!(
        out,
        "model {}, joint {}, region {}, F_max {} N, target {} of F_max, dt {} s",
        model.name(),
        muscle.joint,
        muscle.region,
        muscle.f_max_n,
        args.target,
        args.dt_s
    )?;
    writeln!(
        out,
        "{:>10} {:>10} {:>10} {:>9} {:>9} {:>9} {:>8} {:>8} {:>8}",
        "t_s", "force_n", "f_cem_n", "capacity", "activity", "sof_%", "MA", "MR", "MF"
    )?;
    let optional = |value: Option<f64>| {
        value
            .map(|v| format!("{v:.4}"))
            .unwrap_or_else(|| "-".to_string())
    };
    for index in row_indices(run.samples.len(), every) {
        let Some(s): Option<&ConstantTargetSample> = run.samples.get(index) else {
            continue;
        };
        writeln!(
            out,
            "{:>10.2} {:>10.2} {:>10.2} {:>9.4} {:>9.4} {:>9.2} {:>8} {:>8} {:>8}",
            s.t_s,
            s.force_n,
            s.f_cem_n,
            s.capacity_fraction,
            s.activity,
            s.sof_percent,
            optional(s.ma),
            optional(s.mr),
            optional(s.mf)
        )?;
    }
    Ok(())
}

fn endurance_line(run: &ConstantTargetRun, args: &Args) -> String {
    match run.endurance_time_s {
        Some(t) => format!("endurance time: {t:.3} s"),
        None => {
            let end = run
                .samples
                .last()
                .map(|s| s.capacity_fraction)
                .unwrap_or(f64::NAN);
            format!(
                "endurance time: not reached within {} s (capacity at the end {end:.4} of F_max, target {})",
                args.duration_s, args.target
            )
        }
    }
}
