//! `myofatigue emg fit-rate`: the fatigue rate a of E9 from (load, slope) pairs.

use std::path::PathBuf;

use anyhow::{bail, Context};
use myofatigue::emg::{analyze, AnalysisInput, AnalysisParams};
use myofatigue::emg::{fit_rate, RatePoint};
use serde::Serialize;

use super::ReadArgs;

/// Arguments of `myofatigue emg fit-rate`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A pair LOAD,SLOPE: load in percent, relative RMS slope in percent per second.
    #[arg(long = "pair", value_parser = parse_pair, help_heading = "Input")]
    pub pairs: Vec<(f64, f64)>,
    /// A trial FILE,LOAD: the file is analysed (default parameters) and its
    /// relative RMS slope paired with the load in percent.
    #[arg(long = "trials", value_parser = parse_trial, help_heading = "Input")]
    pub trials: Vec<(PathBuf, f64)>,
    /// EMG channel of the trial files (1-based number or label).
    #[arg(long, default_value = "1", help_heading = "Input")]
    pub channel: String,
    #[command(flatten)]
    pub read: ReadArgs,
    /// Print JSON.
    #[arg(long, help_heading = "Output")]
    pub json: bool,
}

fn parse_pair(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s
        .split_once(',')
        .ok_or_else(|| format!("'{s}' is not LOAD,SLOPE"))?;
    Ok((
        a.trim().parse().map_err(|e| format!("load '{a}': {e}"))?,
        b.trim().parse().map_err(|e| format!("slope '{b}': {e}"))?,
    ))
}

fn parse_trial(s: &str) -> Result<(PathBuf, f64), String> {
    let (a, b) = s
        .rsplit_once(',')
        .ok_or_else(|| format!("'{s}' is not FILE,LOAD"))?;
    Ok((
        PathBuf::from(a),
        b.trim().parse().map_err(|e| format!("load '{b}': {e}"))?,
    ))
}

#[derive(Serialize)]
struct Report {
    points: Vec<RatePoint>,
    fit: myofatigue::emg::RateFit,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mut points: Vec<RatePoint> = args
        .pairs
        .iter()
        .map(|&(load_pct, slope_pct_per_s)| RatePoint {
            load_pct,
            slope_pct_per_s,
        })
        .collect();
    for (file, load) in &args.trials {
        let rec = super::read(file, &args.read)?;
        let emg = rec
            .find_channel(&args.channel)
            .with_context(|| format!("EMG channel in {}", file.display()))?;
        let a = analyze(&AnalysisInput::emg(emg), &AnalysisParams::default())
            .with_context(|| format!("analysing {}", file.display()))?;
        if !a.rms_slope_relative_pct_per_s.is_finite() {
            bail!("{}: the relative RMS slope is undefined", file.display());
        }
        points.push(RatePoint {
            load_pct: *load,
            slope_pct_per_s: a.rms_slope_relative_pct_per_s,
        });
    }
    if points.is_empty() {
        bail!("give pairs with --pair LOAD,SLOPE or trials with --trials FILE,LOAD");
    }
    let fit = fit_rate(&points).context("fitting the fatigue rate")?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&Report { points, fit })?);
        return Ok(());
    }
    for p in &points {
        println!(
            "load {:>7.2} %   slope {:+.6} %/s",
            p.load_pct, p.slope_pct_per_s
        );
    }
    println!(
        "a = {:.6} (SE {:.6}, p {:.2e}), R^2 through the origin {:.4} (centred {:.4}), n {}",
        fit.a, fit.a_std_error, fit.a_p_value, fit.r_squared, fit.r_squared_centred, fit.n
    );
    Ok(())
}
