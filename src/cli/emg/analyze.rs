//! `myofatigue emg analyze`: the fatigue analysis of one EMG channel.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{bail, Context};
use myofatigue::emg::filter::{BandPass, Notch};
use myofatigue::emg::io::{Channel, Recording};
use myofatigue::emg::LinearFit;
use myofatigue::emg::MedianRule;
use myofatigue::emg::{analyze, Analysis, AnalysisInput, AnalysisParams};
use myofatigue::emg::{CycleAnalysis, FlexionDirection};
use myofatigue::emg::{EnvelopeRule, HoldRule, LoadedPart, Span, SteadyAngleRule, TorqueRule};
use myofatigue::emg::{SlopeTest, DEFAULT_ALPHA};

use super::ReadArgs;

/// How the analysed part is chosen (`--part`).
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum PartArg {
    /// Torque rule with --torque-channel, else the hold rule.
    Auto,
    /// The steady part of a hold, from the EMG envelope: the longest active
    /// stretch whose 2 s running-median RMS envelope stays within a factor
    /// 1.3 of its own median.
    Hold,
    /// The envelope threshold rule (the default before the hold rule): from
    /// the first to the last 0.5 s RMS window above half the envelope's
    /// 95th percentile, less 0.5 s at both ends.
    #[value(alias = "envelope")]
    Threshold,
    /// The torque rule (needs --torque-channel).
    Torque,
    /// The longest stretch of steady joint angle (needs --angle-channel; no cycles are split).
    SteadyAngle,
    /// The whole recording.
    Whole,
}

/// Median power frequency definition (`--median`).
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum MedianArg {
    /// Power spread evenly over each periodogram bin, the half-power crossing interpolated.
    #[value(alias = "half-bin")]
    Interpolated,
    /// The first bin whose cumulative power reaches half the total (textbook).
    #[value(alias = "textbook")]
    FirstBin,
}

impl From<MedianArg> for MedianRule {
    fn from(m: MedianArg) -> Self {
        match m {
            MedianArg::Interpolated => MedianRule::Interpolated,
            MedianArg::FirstBin => MedianRule::FirstBin,
        }
    }
}

/// Arguments of `myofatigue emg analyze`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Recording (delimited text or C3D).
    #[arg(help_heading = "Input")]
    pub file: PathBuf,
    /// EMG channel: 1-based number or label.
    #[arg(long, help_heading = "Input")]
    pub channel: String,
    #[command(flatten)]
    pub read: ReadArgs,
    /// Torque or force channel (1-based number or label) of the trial (and of the MVC files).
    #[arg(long, help_heading = "Input")]
    pub torque_channel: Option<String>,
    /// Joint-angle channel for dynamic trials: cycles by flexion and extension.
    #[arg(long, help_heading = "Input")]
    pub angle_channel: Option<String>,
    /// MVC recording(s) of the same muscle (same channel); RMS is then in percent MVC.
    #[arg(long, help_heading = "Input")]
    pub mvc: Vec<PathBuf>,
    /// Fill missing EMG samples by linear interpolation instead of refusing the channel.
    #[arg(long, help_heading = "Input")]
    pub fill_missing: bool,
    /// Rule for the analysed part (overridden by --from/--to).
    #[arg(long, value_enum, default_value_t = PartArg::Auto, help_heading = "Analysed part")]
    pub part: PartArg,
    /// Start of the analysed part in seconds (with --to; overrides --part).
    #[arg(long, requires = "to", help_heading = "Analysed part")]
    pub from: Option<f64>,
    /// End of the analysed part in seconds.
    #[arg(long, requires = "from", help_heading = "Analysed part")]
    pub to: Option<f64>,
    /// Same as --part whole.
    #[arg(long, hide = true, conflicts_with_all = ["from", "part"])]
    pub whole: bool,
    /// Same as --part steady-angle.
    #[arg(long, hide = true, requires = "angle_channel", conflicts_with_all = ["from", "whole", "part"])]
    pub steady_angle: bool,
    /// Hold rule: tolerance of the level, a factor above 1 around the stretch's median envelope.
    #[arg(long, default_value_t = HoldRule::default().band, help_heading = "Analysed part")]
    pub hold_band: f64,
    /// Hold rule: length of the running median over the envelope, seconds.
    #[arg(long, default_value_t = HoldRule::default().smooth_s, help_heading = "Analysed part")]
    pub hold_smooth: f64,
    /// The angle falls with flexion (default: it rises).
    #[arg(long, help_heading = "Analysed part")]
    pub flexion_decreasing: bool,
    /// Band-pass edges in Hz, LOW,HIGH.
    #[arg(long, default_value = "20,450", value_parser = parse_band, help_heading = "Filter")]
    pub band: (f64, f64),
    /// No band-pass at all.
    #[arg(long, conflicts_with = "band", help_heading = "Filter")]
    pub no_band: bool,
    /// Butterworth prototype order (the band-pass has twice as many poles; forward-backward doubles it again).
    #[arg(long, default_value_t = 4, help_heading = "Filter")]
    pub order: usize,
    /// Notch the power-line frequency (50 or 60 Hz) and its harmonics up to the band's upper edge.
    #[arg(long, help_heading = "Filter")]
    pub notch: Option<f64>,
    /// Quality factor of the notches.
    #[arg(long, default_value_t = 30.0, help_heading = "Filter")]
    pub notch_q: f64,
    /// Window length in seconds.
    #[arg(long, default_value_t = 0.1, help_heading = "Window")]
    pub window: f64,
    /// Window overlap as a fraction of the window length, in [0, 1).
    #[arg(long, default_value_t = 0.0, help_heading = "Window")]
    pub overlap: f64,
    /// Median power frequency definition.
    #[arg(long, value_enum, default_value_t = MedianArg::Interpolated, help_heading = "Spectrum")]
    pub median: MedianArg,
    /// Significance level: a Luttmann class needs BOTH slopes (RMS and MPF)
    /// with p below ALPHA, else "no significant trend"; 1 = signs only.
    #[arg(long, value_parser = parse_alpha, default_value_t = DEFAULT_ALPHA, help_heading = "Classification")]
    pub alpha: f64,
    /// Class by the signs of the slopes alone (the study's rule; same as --alpha 1).
    #[arg(long, conflicts_with = "alpha", help_heading = "Classification")]
    pub sign_only: bool,
    /// Print JSON instead of text.
    #[arg(long, help_heading = "Output")]
    pub json: bool,
    /// Write the window series to this CSV file.
    #[arg(long, help_heading = "Output")]
    pub csv: Option<PathBuf>,
}

/// Band edges LOW,HIGH in Hz.
pub fn parse_band(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s
        .split_once(',')
        .ok_or_else(|| format!("'{s}' is not LOW,HIGH"))?;
    let lo = a.trim().parse::<f64>().map_err(|e| format!("'{a}': {e}"))?;
    let hi = b.trim().parse::<f64>().map_err(|e| format!("'{b}': {e}"))?;
    Ok((lo, hi))
}

/// Library parameters from the command line.
pub fn params(args: &Args) -> AnalysisParams {
    let mut p = AnalysisParams::default();
    p.filter.band_pass = (!args.no_band).then_some(BandPass {
        low_hz: args.band.0,
        high_hz: args.band.1,
        order: args.order,
    });
    p.filter.notch = args.notch.map(|base_hz| Notch {
        base_hz,
        q: args.notch_q,
        max_hz: None,
    });
    p.windows.length_s = args.window;
    p.windows.overlap = args.overlap;
    p.windows.median = args.median.into();
    let hold = HoldRule {
        band: args.hold_band,
        smooth_s: args.hold_smooth,
        ..HoldRule::default()
    };
    let part = if args.whole {
        PartArg::Whole
    } else if args.steady_angle {
        PartArg::SteadyAngle
    } else {
        args.part
    };
    p.loaded_part = match (args.from, args.to, part) {
        (Some(from), Some(to), _) => LoadedPart::Range(Span {
            start_s: from,
            end_s: to,
        }),
        (_, _, PartArg::Auto) if hold == HoldRule::default() => LoadedPart::Auto,
        (_, _, PartArg::Auto | PartArg::Hold) if args.torque_channel.is_none() => {
            LoadedPart::Hold(hold)
        }
        (_, _, PartArg::Auto) => LoadedPart::Auto,
        (_, _, PartArg::Hold) => LoadedPart::Hold(hold),
        (_, _, PartArg::Threshold) => LoadedPart::Envelope(EnvelopeRule::default()),
        (_, _, PartArg::Torque) => LoadedPart::Torque(TorqueRule::default()),
        (_, _, PartArg::Whole) => LoadedPart::Whole,
        (_, _, PartArg::SteadyAngle) => LoadedPart::SteadyAngle(SteadyAngleRule::default()),
    };
    if matches!(p.loaded_part, LoadedPart::SteadyAngle(_)) {
        p.split_cycles = false;
    }
    if args.flexion_decreasing {
        p.cycles.flexion = FlexionDirection::AngleDecreases;
    }
    p.classify.slope_test = if args.sign_only || args.alpha >= 1.0 {
        SlopeTest::SignOnly
    } else {
        SlopeTest::TTest { alpha: args.alpha }
    };
    p.fill_missing = args.fill_missing;
    p
}

/// A significance level: a number in (0, 1]; 1 means signs only.
pub fn parse_alpha(text: &str) -> Result<f64, String> {
    let alpha: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("'{text}' is not a number"))?;
    if alpha > 0.0 && alpha <= 1.0 {
        Ok(alpha)
    } else {
        Err(format!(
            "{alpha} is not a significance level in (0, 1] (1: signs only)"
        ))
    }
}

fn channel<'a>(rec: &'a Recording, spec: &str, what: &str) -> anyhow::Result<&'a Channel> {
    rec.find_channel(spec)
        .with_context(|| format!("{what} channel in {}", rec.source.display()))
}

/// Reads the files named in `args` and runs the analysis.
pub fn run_analysis(args: &Args) -> anyhow::Result<Analysis> {
    let params = params(args);
    let rec = super::read(&args.file, &args.read)?;
    let emg = channel(&rec, &args.channel, "EMG")?;
    let torque = match &args.torque_channel {
        Some(t) => Some(channel(&rec, t, "torque")?),
        None => None,
    };
    let angle = match &args.angle_channel {
        Some(a) => Some(channel(&rec, a, "angle")?),
        None => None,
    };
    let mvc_recs = args
        .mvc
        .iter()
        .map(|p| super::read(p, &args.read))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let mvc_emg = mvc_recs
        .iter()
        .map(|r| channel(r, &args.channel, "MVC EMG"))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let mvc_torque = match &args.torque_channel {
        Some(t) => mvc_recs
            .iter()
            .map(|r| channel(r, t, "MVC torque"))
            .collect::<anyhow::Result<Vec<_>>>()?,
        None => Vec::new(),
    };
    let input = AnalysisInput {
        emg,
        torque,
        angle,
        mvc_emg: &mvc_emg,
        mvc_torque: &mvc_torque,
    };
    analyze(&input, &params).with_context(|| {
        format!(
            "analysing channel '{}' of {}",
            emg.label,
            args.file.display()
        )
    })
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    if args.order == 0 {
        bail!("--order must be at least 1");
    }
    let a = run_analysis(&args)?;
    if let Some(path) = &args.csv {
        super::write_atomically(path, series_csv(&a).as_bytes())?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&a)?);
    } else {
        print!("{}", summary(&a));
        if let Some(path) = &args.csv {
            println!("window series written to {}", path.display());
        }
    }
    Ok(())
}

fn fit_line(name: &str, unit: &str, f: &LinearFit) -> String {
    format!(
        "{name:<26} slope {:+.5} {unit} (SE {:.5}, p {:.2e}), intercept {:.4}, R^2 {:.3}, n {}\n",
        f.slope, f.slope_std_error, f.slope_p_value, f.intercept, f.r_squared, f.n
    )
}

fn stats(x: &[f64]) -> (f64, f64, f64) {
    let n = x.len().max(1) as f64;
    let mean = x.iter().sum::<f64>() / n;
    let min = x.iter().copied().fold(f64::INFINITY, f64::min);
    let max = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (mean, min, max)
}

/// The text report.
pub fn summary(a: &Analysis) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "channel '{}' at {} Hz; analysed {:.3}-{:.3} s ({:?} rule); {} windows of {} samples",
        a.channel,
        a.rate_hz,
        a.span.start_s,
        a.span.end_s,
        a.part_rule,
        a.series.len(),
        a.series.window_len
    );
    let _ = writeln!(
        s,
        "median frequency rule: {} (--median {})",
        a.series.median_rule.describe(),
        match a.series.median_rule {
            MedianRule::Interpolated => "interpolated",
            MedianRule::FirstBin => "first-bin",
        }
    );
    if let Some(r) = a.mvc_reference {
        let _ = writeln!(s, "MVC RMS reference {r:.4}");
    }
    if let Some(t) = &a.mvc_torque {
        let _ = writeln!(
            s,
            "MVC torque {:.4} (mean of {} plateaus)",
            t.torque,
            t.plateaus.len()
        );
    }
    let (m, lo, hi) = stats(&a.series.rms);
    let _ = writeln!(s, "RMS            mean {m:.4}, min {lo:.4}, max {hi:.4}");
    if let Some(n) = &a.normalised_rms_pct {
        let (m, lo, hi) = stats(n);
        let _ = writeln!(s, "RMS % MVC      mean {m:.2}, min {lo:.2}, max {hi:.2}");
    }
    let (m, lo, hi) = stats(&a.series.median_frequency_hz);
    let _ = writeln!(s, "MPF (median)   mean {m:.2} Hz, min {lo:.2}, max {hi:.2}");
    let (m, _, _) = stats(&a.series.mean_frequency_hz);
    let _ = writeln!(s, "mean frequency mean {m:.2} Hz");
    let rms_unit = if a.rms_fit_normalised { "%MVC/s" } else { "/s" };
    s.push_str(&fit_line("RMS vs time", rms_unit, &a.rms_fit));
    let _ = writeln!(
        s,
        "{:<26} {:+.5} %/s (relative to the fitted RMS at the start)",
        "RMS relative slope", a.rms_slope_relative_pct_per_s
    );
    s.push_str(&fit_line("MPF vs time", "Hz/s", &a.mpf_fit));
    s.push_str(&fit_line(
        "mean frequency vs time",
        "Hz/s",
        &a.mean_frequency_fit,
    ));
    let test = match a.classification.slope_test {
        Some(SlopeTest::TTest { alpha }) => {
            format!("a quadrant needs both slopes with p < alpha = {alpha}")
        }
        Some(SlopeTest::SignOnly) => "signs of the slopes only".to_string(),
        None => "trends given".to_string(),
    };
    let _ = writeln!(
        s,
        "Luttmann class: {} [{test}; RMS p {:.2e}, MPF p {:.2e}]",
        a.classification.class.describe(),
        a.rms_fit.slope_p_value,
        a.mpf_fit.slope_p_value
    );
    if let Some(c) = &a.cycles {
        s.push_str(&cycles_summary(c));
    }
    s
}

fn cycles_summary(c: &CycleAnalysis) -> String {
    let mut s = String::new();
    let n = c.cycles.len();
    let _ = writeln!(s, "cycles: {n}");
    if n == 0 {
        return s;
    }
    let mean =
        |f: &dyn Fn(&myofatigue::emg::Cycle) -> f64| c.cycles.iter().map(f).sum::<f64>() / n as f64;
    let _ = writeln!(
        s,
        "  flexion phases:   mean RMS {:.4}, mean MPF {:.2} Hz",
        mean(&|x| x.flexion.mean_rms),
        mean(&|x| x.flexion.mean_mpf_hz)
    );
    let _ = writeln!(
        s,
        "  extension phases: mean RMS {:.4}, mean MPF {:.2} Hz",
        mean(&|x| x.extension.mean_rms),
        mean(&|x| x.extension.mean_mpf_hz)
    );
    for (name, t) in [
        ("flexion", &c.flexion_trends),
        ("extension", &c.extension_trends),
    ] {
        if let Some(t) = t {
            s.push_str(&fit_line(
                &format!("  {name} RMS over cycles"),
                "/s",
                &t.rms,
            ));
            s.push_str(&fit_line(
                &format!("  {name} MPF over cycles"),
                "Hz/s",
                &t.mpf,
            ));
        }
    }
    s
}

/// The window series as CSV.
pub fn series_csv(a: &Analysis) -> String {
    let mut s = String::from("time_s,rms");
    if a.normalised_rms_pct.is_some() {
        s.push_str(",rms_pct_mvc");
    }
    s.push_str(",median_frequency_hz,mean_frequency_hz");
    if a.window_torque.is_some() {
        s.push_str(",torque,rms_per_torque");
    }
    s.push('\n');
    for i in 0..a.series.len() {
        let get = |v: &[f64]| v.get(i).copied().unwrap_or(f64::NAN);
        let _ = write!(s, "{},{}", get(&a.series.time_s), get(&a.series.rms));
        if let Some(n) = &a.normalised_rms_pct {
            let _ = write!(s, ",{}", get(n));
        }
        let _ = write!(
            s,
            ",{},{}",
            get(&a.series.median_frequency_hz),
            get(&a.series.mean_frequency_hz)
        );
        if let (Some(t), Some(f)) = (&a.window_torque, &a.force_normalised_rms) {
            let _ = write!(s, ",{},{}", get(t), get(f));
        }
        s.push('\n');
    }
    s
}
