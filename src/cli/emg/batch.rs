//! `myofatigue emg batch`: every recording of a study's table through the
//! fatigue analysis, several at once; slopes per recording and statistics
//! per load ([`myofatigue::emg::batch`]).

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{bail, Context};
use myofatigue::emg::batch::{
    analyze_table, class_name, group_statistics, read_table, slopes_csv, Analysed, BatchOptions,
    MeasureStatistics, RowError,
};
use myofatigue::emg::filter::{BandPass, Notch};
use myofatigue::emg::{EnvelopeRule, LoadedPart, SlopeTest, DEFAULT_ALPHA};

use super::analyze::{parse_alpha, parse_band, MedianArg};
use super::ReadArgs;

/// How the analysed part of a recording without `from`/`to` in the table is chosen.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum BatchPart {
    /// The hold rule (the steady part of a hold, from the EMG envelope).
    #[value(alias = "auto")]
    Hold,
    /// The envelope threshold rule.
    Threshold,
    /// The whole recording.
    Whole,
}

/// Arguments of `myofatigue emg batch`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Table of the recordings: CSV with the columns subject, trial, load,
    /// file, channel, and optionally rate (Hz), from and to (the analysed
    /// part in s); files are relative to the table's folder.
    #[arg(help_heading = "Input")]
    pub table: PathBuf,
    #[command(flatten)]
    pub read: ReadArgs,
    /// Fill missing EMG samples by linear interpolation instead of refusing the channel.
    #[arg(long, help_heading = "Input")]
    pub fill_missing: bool,
    /// Rule for the analysed part of rows without from/to.
    #[arg(long, value_enum, default_value_t = BatchPart::Hold, help_heading = "Analysed part")]
    pub part: BatchPart,
    /// Band-pass edges in Hz, LOW,HIGH.
    #[arg(long, default_value = "20,450", value_parser = parse_band, help_heading = "Filter")]
    pub band: (f64, f64),
    /// No band-pass at all.
    #[arg(long, conflicts_with = "band", help_heading = "Filter")]
    pub no_band: bool,
    /// Butterworth prototype order.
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
    /// Significance level of the slopes for the Luttmann class; 1 = signs only.
    #[arg(long, value_parser = parse_alpha, default_value_t = DEFAULT_ALPHA, help_heading = "Classification")]
    pub alpha: f64,
    /// Class by the signs of the slopes alone (the study's rule; same as --alpha 1).
    #[arg(long, conflicts_with = "alpha", help_heading = "Classification")]
    pub sign_only: bool,
    /// Family-wise significance level of Tukey's HSD across loads, in (0, 1).
    #[arg(long, default_value_t = 0.05, help_heading = "Statistics")]
    pub tukey_alpha: f64,
    /// Recordings analysed at once [default: one per core].
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..), help_heading = "Output")]
    pub jobs: Option<u16>,
    /// Write the slopes of every recording to this CSV file (one line per
    /// table line; a failed line carries its error).
    #[arg(long, help_heading = "Output")]
    pub out: Option<PathBuf>,
}

/// Library options from the command line.
pub fn options(args: &Args) -> BatchOptions {
    let mut options = BatchOptions {
        read: args.read.options(),
        ..BatchOptions::default()
    };
    let p = &mut options.params;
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
    p.loaded_part = match args.part {
        BatchPart::Hold => LoadedPart::Auto,
        BatchPart::Threshold => LoadedPart::Envelope(EnvelopeRule::default()),
        BatchPart::Whole => LoadedPart::Whole,
    };
    p.classify.slope_test = if args.sign_only || args.alpha >= 1.0 {
        SlopeTest::SignOnly
    } else {
        SlopeTest::TTest { alpha: args.alpha }
    };
    p.fill_missing = args.fill_missing;
    options
}

/// Runs the subcommand: failures are listed on stderr as they are found
/// in table order, the others reported, and the command fails at the end
/// when any recording failed.
pub fn run(args: Args) -> anyhow::Result<()> {
    if args.order == 0 {
        bail!("--order must be at least 1");
    }
    if !(args.tukey_alpha > 0.0 && args.tukey_alpha < 1.0) {
        bail!(
            "--tukey-alpha {} is not a significance level in (0, 1)",
            args.tukey_alpha
        );
    }
    let table = read_table(&args.table).context("reading the batch table")?;
    if !table.ignored_columns.is_empty() {
        eprintln!(
            "note: {}: columns ignored: {}",
            args.table.display(),
            table.ignored_columns.join(", ")
        );
    }
    let options = options(&args);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.jobs.map_or(0, usize::from))
        .build()
        .context("starting the analysis threads")?;
    let outcomes = pool.install(|| analyze_table(table, &options));
    if let Some(path) = &args.out {
        let csv = slopes_csv(&outcomes).context("writing the slopes as CSV")?;
        super::write_atomically(path, &csv)?;
    }
    let failures: Vec<&RowError> = outcomes.iter().filter_map(|o| o.as_ref().err()).collect();
    for f in &failures {
        eprintln!("error: {f}");
    }
    let analysed: Vec<&Analysed> = outcomes.iter().filter_map(|o| o.as_ref().ok()).collect();
    print!(
        "{}",
        report(
            &analysed,
            failures.len(),
            args.out.is_none(),
            args.tukey_alpha
        )
    );
    if let Some(path) = &args.out {
        println!("slopes written to {}", path.display());
    }
    if !failures.is_empty() {
        bail!(
            "{} of {} recordings failed (listed above); the others were analysed",
            failures.len(),
            outcomes.len()
        );
    }
    Ok(())
}

/// The text report: a count, the slopes of each recording (when
/// `per_recording`), then each measure by load.
pub fn report(analysed: &[&Analysed], failed: usize, per_recording: bool, alpha: f64) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{} recordings analysed, {failed} failed", analysed.len());
    if per_recording && !analysed.is_empty() {
        let _ = writeln!(
            s,
            "{:>5}  {:<10} {:<8} {:<8} {:<10} {:>12} {:>8} {:>12} {:>8} {:>12}  class",
            "line",
            "subject",
            "trial",
            "load",
            "channel",
            "RMS /s",
            "R^2",
            "RMS %/s",
            "R^2 MPF",
            "MPF Hz/s"
        );
        for a in analysed {
            let (id, sl) = (&a.row.id, &a.slopes);
            let _ = writeln!(
                s,
                "{:>5}  {:<10} {:<8} {:<8} {:<10} {:>+12.5} {:>8.3} {:>+12.5} {:>8.3} {:>+12.5}  {}",
                id.line,
                myofatigue::emg::io::escape_str(&id.subject),
                myofatigue::emg::io::escape_str(&id.trial),
                myofatigue::emg::io::escape_str(&id.load),
                myofatigue::emg::io::escape_str(&sl.channel),
                sl.rms.slope,
                sl.rms.r_squared,
                sl.rms_relative_pct_per_s,
                sl.mpf.r_squared,
                sl.mpf.slope,
                class_name(sl.class)
            );
        }
    }
    if analysed.is_empty() {
        return s;
    }
    for m in group_statistics(analysed, alpha) {
        s.push_str(&measure_report(&m));
    }
    s
}

fn measure_report(m: &MeasureStatistics) -> String {
    let mut s = String::new();
    let (name, unit) = (m.measure.name(), m.measure.unit());
    let _ = writeln!(s, "{name} ({unit}) by load:");
    for g in &m.summaries {
        let sd = if g.sd.is_nan() {
            "SD needs two".to_string()
        } else {
            format!("SD {:.5}", g.sd)
        };
        let _ = writeln!(
            s,
            "  load {:<10} n {:<3} mean {:+.5} ({sd})",
            myofatigue::emg::io::escape_str(&g.label),
            g.n,
            g.mean
        );
    }
    match &m.anova {
        Ok(a) => {
            let _ = writeln!(
                s,
                "  one-way ANOVA: F({}, {}) = {:.4}, p {:.4}",
                a.df_between, a.df_within, a.f, a.p_value
            );
        }
        Err(e) => {
            let _ = writeln!(s, "  one-way ANOVA: not computed ({e})");
        }
    }
    match &m.tukey {
        Ok(t) => {
            let _ = writeln!(
                s,
                "  Tukey HSD (family-wise alpha {}, q critical {:.4}, df {}):",
                t.alpha, t.q_critical, t.df_within
            );
            for c in &t.comparisons {
                let _ = writeln!(
                    s,
                    "    {} vs {}: difference {:+.5}, CI [{:+.5}, {:+.5}], p {:.4}{}",
                    myofatigue::emg::io::escape_str(&c.label_b),
                    myofatigue::emg::io::escape_str(&c.label_a),
                    c.mean_difference,
                    c.ci_low,
                    c.ci_high,
                    c.p_value,
                    if c.significant { " (significant)" } else { "" }
                );
            }
        }
        Err(e) if m.anova.is_ok() => {
            let _ = writeln!(s, "  Tukey HSD: not computed ({e})");
        }
        Err(_) => {}
    }
    s
}
