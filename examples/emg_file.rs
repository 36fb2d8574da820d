//! Analyse one EMG channel of a recording: the steady part of the hold,
//! RMS and median-frequency slopes, and the fatigue class.
//!
//! ```text
//! cargo run --release --example emg_file -- ../shared/data/emg/Carl_2.txt
//! cargo run --release --example emg_file -- recording.txt 2 1000   # channel 2, 1000 Hz
//! ```
//!
//! Text files without a time column need the sampling rate (third
//! argument, Hz; 1000 when left out); C3D files carry theirs.

use anyhow::{Context, Result};
use myofatigue::emg::io::{read_recording, ReadOptions};
use myofatigue::emg::{analyze, AnalysisInput, AnalysisParams};
use std::path::PathBuf;

fn main() -> Result<()> {
    let mut args = std::env::args().skip(1);
    let path = PathBuf::from(
        args.next()
            .unwrap_or_else(|| "../shared/data/emg/Carl_2.txt".into()),
    );
    let channel: usize = match args.next() {
        Some(c) => c.parse().context("the channel is a 1-based number")?,
        None => 1,
    };
    let rate_hz: f64 = match args.next() {
        Some(r) => r.parse().context("the rate is a number of Hz")?,
        None => 1000.0,
    };
    let options = ReadOptions {
        rate_hz: Some(rate_hz),
        ..ReadOptions::default()
    };
    let recording = read_recording(&path, &options)?;
    let emg = recording.channel_by_index(channel.saturating_sub(1))?;
    // The study's pipeline: band-pass 20-450 Hz, 0.1 s windows, the hold
    // found from the EMG envelope, both slopes tested at alpha = 0.05.
    let a = analyze(&AnalysisInput::emg(emg), &AnalysisParams::default())
        .with_context(|| format!("analysing {}", path.display()))?;

    println!(
        "{} channel '{}' at {} Hz",
        path.display(),
        a.channel,
        a.rate_hz
    );
    println!(
        "analysed {:.2}-{:.2} s ({:?} rule), {} windows",
        a.span.start_s,
        a.span.end_s,
        a.part_rule,
        a.series.rms.len()
    );
    println!(
        "RMS slope {:+.4} per s ({:+.3} %/s), p = {:.3}",
        a.rms_fit.slope, a.rms_slope_relative_pct_per_s, a.rms_fit.slope_p_value
    );
    println!(
        "median frequency slope {:+.4} Hz/s, p = {:.3} (median rule: {})",
        a.mpf_fit.slope,
        a.mpf_fit.slope_p_value,
        a.series.median_rule.describe()
    );
    println!("class: {}", a.classification.class.describe());
    Ok(())
}
