//! `myofatigue emg onsets`: muscle onsets and offsets by the Teager-Kaiser
//! energy (SCIENCE.md section 4, step 11).
//!
//! Pre-processing before the operator: the channel mean is removed (an
//! offset adds a term proportional to it to the energy) and, unless
//! `--no-band`, the 20-450 Hz zero-phase band-pass of the filter module is
//! applied; the same chain runs on the MVC file of `--calibrate`.

use std::path::{Path, PathBuf};

use anyhow::Context;
use myofatigue::emg::filter::{self, BandPass, FilterParams};
use myofatigue::emg::io::Channel;
use myofatigue::emg::onsets::{
    calibrate_j, detect_onsets, dynamic_j, quietest_segment, Burst, CalibrationParams, OnsetParams,
    Threshold, TimeRange,
};
use serde::Serialize;

use super::ReadArgs;

/// Arguments of `myofatigue emg onsets`.
#[derive(clap::Args, Debug)]
#[command(group(clap::ArgGroup::new("multiplier").required(true).args(["j", "calibrate"])))]
pub struct Args {
    /// Recording (delimited text or C3D).
    pub file: PathBuf,
    /// EMG channel: 1-based number or label.
    #[arg(long, help_heading = "Input")]
    pub channel: String,
    #[command(flatten)]
    pub read: ReadArgs,
    /// Rest segment for the threshold: FROM,TO in seconds, or quietest:LEN for
    /// the quietest LEN seconds of the channel (recordings without a known rest).
    #[arg(long, value_parser = parse_baseline, help_heading = "Threshold")]
    pub baseline: BaselineArg,
    /// Threshold multiplier j (Th = mu0 + j sigma0 of the baseline energy).
    #[arg(long, help_heading = "Threshold")]
    pub j: Option<f64>,
    /// Calibrate j on this MVC recording (same channel), known to hold
    /// exactly two contractions: the smallest j giving two onsets.
    #[arg(long, help_heading = "Threshold")]
    pub calibrate: Option<PathBuf>,
    /// Baseline of the MVC recording (default: the same as --baseline).
    #[arg(long, value_parser = parse_baseline, requires = "calibrate", help_heading = "Threshold")]
    pub mvc_baseline: Option<BaselineArg>,
    /// Dynamic trial: use twice the given or calibrated j.
    #[arg(long, help_heading = "Threshold")]
    pub dynamic: bool,
    /// Closing element in ms: gaps shorter than this inside a burst are filled.
    #[arg(long, default_value_t = 50.0, help_heading = "Detection")]
    pub closing_ms: f64,
    /// Opening element in ms: bursts shorter than this are dropped (0: off).
    #[arg(long, default_value_t = 0.0, help_heading = "Detection")]
    pub min_burst_ms: f64,
    /// Band-pass edges in Hz, LOW,HIGH, applied before the operator.
    #[arg(long, default_value = "20,450", value_parser = parse_pair, help_heading = "Filter")]
    pub band: (f64, f64),
    /// No band-pass (the offset is still removed).
    #[arg(long, help_heading = "Filter")]
    pub no_band: bool,
    /// Fill missing EMG samples by linear interpolation instead of refusing the channel.
    #[arg(long, help_heading = "Input")]
    pub fill_missing: bool,
    /// Print JSON instead of text.
    #[arg(long, help_heading = "Output")]
    pub json: bool,
}

/// A baseline given on the command line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BaselineArg {
    /// A fixed interval.
    Range(TimeRange),
    /// The quietest stretch of this length [s].
    Quietest(f64),
}

fn parse_pair(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s
        .split_once(',')
        .ok_or_else(|| format!("'{s}' is not two numbers A,B"))?;
    let a = a.trim().parse::<f64>().map_err(|e| format!("'{a}': {e}"))?;
    let b = b.trim().parse::<f64>().map_err(|e| format!("'{b}': {e}"))?;
    Ok((a, b))
}

fn parse_baseline(s: &str) -> Result<BaselineArg, String> {
    if let Some(len) = s.strip_prefix("quietest:") {
        let len = len
            .trim()
            .parse::<f64>()
            .map_err(|e| format!("'{len}': {e}"))?;
        return Ok(BaselineArg::Quietest(len));
    }
    let (from_s, to_s) = parse_pair(s)?;
    Ok(BaselineArg::Range(TimeRange { from_s, to_s }))
}

#[derive(Serialize)]
struct Report {
    file: PathBuf,
    channel: String,
    rate_hz: f64,
    baseline: TimeRange,
    /// j calibrated on the MVC file, before any doubling.
    calibrated_j: Option<f64>,
    calibration_file: Option<PathBuf>,
    dynamic: bool,
    params: OnsetParams,
    band_pass_hz: Option<(f64, f64)>,
    threshold: Threshold,
    bursts: Vec<Burst>,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let params = OnsetParams {
        closing_s: args.closing_ms / 1000.0,
        min_burst_s: args.min_burst_ms / 1000.0,
    };
    let (label, rate_hz, x) = prepared(&args.file, &args)?;
    let baseline = resolve(args.baseline, &x, rate_hz, &label)?;
    let calibrated_j = match &args.calibrate {
        Some(mvc_path) => {
            let (mvc_label, mvc_rate, mvc) = prepared(mvc_path, &args)?;
            let mvc_base = resolve(
                args.mvc_baseline.unwrap_or(args.baseline),
                &mvc,
                mvc_rate,
                &mvc_label,
            )?;
            let c = calibrate_j(
                &mvc,
                mvc_rate,
                mvc_base,
                &params,
                &CalibrationParams::default(),
                &mvc_label,
            )
            .with_context(|| format!("calibrating j on {}", mvc_path.display()))?;
            Some(c.j)
        }
        None => None,
    };
    let base_j = calibrated_j.or(args.j).context("give --j or --calibrate")?;
    let j = if args.dynamic {
        dynamic_j(base_j)
    } else {
        base_j
    };
    let detection = detect_onsets(&x, rate_hz, baseline, j, &params, &label)
        .with_context(|| format!("detecting onsets in {}", args.file.display()))?;
    let report = Report {
        file: args.file.clone(),
        channel: label,
        rate_hz,
        baseline,
        calibrated_j,
        calibration_file: args.calibrate.clone(),
        dynamic: args.dynamic,
        params,
        band_pass_hz: (!args.no_band).then_some(args.band),
        threshold: detection.threshold,
        bursts: detection.bursts,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_text(&report);
    }
    Ok(())
}

/// Reads the channel of `path`, removes its offset and band-passes it.
fn prepared(path: &Path, args: &Args) -> anyhow::Result<(String, f64, Vec<f64>)> {
    let recording =
        super::read(path, &args.read).with_context(|| format!("reading {}", path.display()))?;
    let channel: &Channel = recording
        .find_channel(&args.channel)
        .with_context(|| format!("in {}", path.display()))?;
    let mut channel = channel.clone();
    if args.fill_missing {
        channel.fill_missing_linear()?;
    }
    let mut x = channel
        .complete_samples()
        .with_context(|| format!("in {}", path.display()))?
        .to_vec();
    filter::remove_offset(&mut x);
    if !args.no_band {
        let band = FilterParams {
            band_pass: Some(BandPass {
                low_hz: args.band.0,
                high_hz: args.band.1,
                ..BandPass::default()
            }),
            notch: None,
        };
        x = filter::apply(&x, channel.rate_hz, &band, &channel.label)
            .with_context(|| format!("band-passing {} of {}", channel.label, path.display()))?;
    }
    Ok((channel.label, channel.rate_hz, x))
}

fn resolve(b: BaselineArg, x: &[f64], rate_hz: f64, label: &str) -> anyhow::Result<TimeRange> {
    match b {
        BaselineArg::Range(r) => Ok(r),
        BaselineArg::Quietest(len) => Ok(quietest_segment(x, rate_hz, len, label)?),
    }
}

fn print_text(r: &Report) {
    println!(
        "{}: channel '{}' at {} Hz",
        r.file.display(),
        r.channel,
        r.rate_hz
    );
    if let (Some(cj), Some(f)) = (r.calibrated_j, &r.calibration_file) {
        println!("j calibrated on {}: {cj:.4}", f.display());
    }
    let t = &r.threshold;
    println!(
        "baseline {:.3}-{:.3} s: mu0 = {:.6e}, sigma0 = {:.6e}; j = {:.4}{}; threshold = {:.6e}",
        r.baseline.from_s,
        r.baseline.to_s,
        t.mu0,
        t.sigma0,
        t.j,
        if r.dynamic { " (dynamic: 2 j)" } else { "" },
        t.value
    );
    println!(
        "closing {} ms, opening {}",
        r.params.closing_s * 1000.0,
        if r.params.min_burst_s > 0.0 {
            format!("{} ms", r.params.min_burst_s * 1000.0)
        } else {
            "off".into()
        }
    );
    println!("{} burst(s)", r.bursts.len());
    println!(
        "{:>4} {:>10} {:>10} {:>10}",
        "#", "onset_s", "offset_s", "length_s"
    );
    for (i, b) in r.bursts.iter().enumerate() {
        println!(
            "{:>4} {:>10.4} {:>10.4} {:>10.4}",
            i + 1,
            b.onset_s,
            b.offset_s,
            b.offset_s - b.onset_s
        );
    }
}
