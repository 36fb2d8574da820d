//! EMG speed: RMS and median/mean power frequency of 0.1 s windows over 60 s
//! of one channel at 1111 Hz (600 windows of 111 samples), the FFT planned
//! once per channel.
//!
//! Baseline: SciPy's vectorised `periodogram` over the same 600 windows
//! takes about 2.2 ms; the goal is at least twice as fast. After criterion's
//! report the bench prints our median time and the ratio 2.2 ms / ours.
//!
//! Text reading: a generated 10-minute recording at 2 kHz, a time column
//! and 8 EMG channels (1.2 million rows, tab-separated, 6 decimals), parsed
//! from memory; the bench prints its size, MB/s (goal 200 MB/s), the ratio
//! to the 0.25 s the reader took before it read plain lines in one pass,
//! and the same figures for the cell-by-cell reading on this machine.
//!
//! Analysis: `analyze` (the pipeline of `emg analyze`: offset, band-pass
//! 20-450 Hz order 4 forward-backward, 0.1 s windows with RMS, median and
//! mean power frequency, regressions, class) on the whole of one channel
//! of 10 minutes at 2 kHz (6000 windows). Baseline: SciPy's
//! `sosfiltfilt` and the windowed periodogram on the same signal take
//! 62-66 ms in-process; the goal is five times faster. The bench prints our
//! median time and the ratio 64 ms / ours.

use std::f64::consts::PI;
use std::hint::black_box;
use std::time::Instant;

use criterion::Criterion;
use myofatigue::emg::io::{parse_text, parse_text_cell_by_cell, Channel, ReadOptions};
use myofatigue::emg::{
    analyze, series_with, window_series, AnalysisInput, AnalysisParams, LoadedPart,
    SpectralAnalyzer, WindowParams,
};

const RATE_HZ: f64 = 1111.0;
const SCIPY_BASELINE_MS: f64 = 2.2;
/// The text reader's time on the bench's recording before plain lines were
/// read in one pass.
const TEXT_BASELINE_S: f64 = 0.25;
/// SciPy's filter and window pipeline on 10 minutes at 2 kHz, in-process.
const SCIPY_ANALYSIS_BASELINE_MS: f64 = 64.0;

fn signal() -> Vec<f64> {
    // Deterministic broadband test signal: a few sines plus xorshift noise.
    let mut s: u64 = 0x2545_f491_4f6c_dd1d;
    (0..(60.0 * RATE_HZ) as usize)
        .map(|i| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let noise = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            let t = i as f64 / RATE_HZ;
            (2.0 * PI * 80.0 * t).sin() + 0.5 * (2.0 * PI * 140.0 * t).sin() + noise
        })
        .collect()
}

/// A 10-minute, 2 kHz text recording: time and 8 channels per row.
fn text_recording() -> Vec<u8> {
    use std::fmt::Write;
    let rate = 2000.0;
    let mut s: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut out = String::from("time\tEMG1\tEMG2\tEMG3\tEMG4\tEMG5\tEMG6\tEMG7\tEMG8\n");
    for i in 0..(600.0 * rate) as usize {
        let _ = write!(out, "{:.4}", i as f64 / rate);
        for _ in 0..8 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let v = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            let _ = write!(out, "\t{v:.6}");
        }
        out.push('\n');
    }
    out.into_bytes()
}

fn text_reading(c: &mut Criterion) {
    let bytes = text_recording();
    let path = std::path::Path::new("bench.txt");
    let options = ReadOptions::default();
    let mut group = c.benchmark_group("emg text");
    group.sample_size(10);
    group.throughput(criterion::Throughput::Bytes(bytes.len() as u64));
    group.bench_function("parse 10 min @ 2 kHz, 8 channels", |b| {
        b.iter(|| parse_text(path, black_box(&bytes), &options).expect("parses"))
    });
    group.finish();
    let median_s = |read: &dyn Fn() -> usize| {
        let mut times: Vec<f64> = (0..5)
            .map(|_| {
                let t = Instant::now();
                black_box(read());
                t.elapsed().as_secs_f64()
            })
            .collect();
        times.sort_by(f64::total_cmp);
        times[times.len() / 2]
    };
    let mb = bytes.len() as f64 / 1e6;
    let cell_by_cell = median_s(&|| {
        parse_text_cell_by_cell(path, black_box(&bytes), &options)
            .expect("parses")
            .channels
            .len()
    });
    let median = median_s(&|| {
        parse_text(path, black_box(&bytes), &options)
            .expect("parses")
            .channels
            .len()
    });
    println!(
        "emg text (cell by cell): {mb:.1} MB in {cell_by_cell:.3} s (median of 5): {:.0} MB/s",
        mb / cell_by_cell
    );
    println!(
        "emg text: {mb:.1} MB in {median:.3} s (median of 5): {:.0} MB/s (goal >= 200); \
         baseline {TEXT_BASELINE_S} s ({:.0} MB/s): ratio {:.2}x; {:.2}x the cell-by-cell reading",
        mb / median,
        mb / TEXT_BASELINE_S,
        TEXT_BASELINE_S / median,
        cell_by_cell / median
    );
}

/// One channel of 10 minutes at 2 kHz: sines and noise whose amplitude
/// drifts, so that the slopes are not zero.
fn long_channel() -> Channel {
    let rate = 2000.0;
    let mut s: u64 = 0x2545_f491_4f6c_dd1d;
    let samples = (0..(600.0 * rate) as usize)
        .map(|i| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let noise = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            let t = i as f64 / rate;
            (1.0 + t / 600.0)
                * ((2.0 * PI * 80.0 * t).sin() + 0.5 * (2.0 * PI * 140.0 * t).sin() + noise)
        })
        .collect();
    Channel::new("EMG", rate, samples)
}

fn analysis(c: &mut Criterion) {
    let emg = long_channel();
    let params = AnalysisParams {
        loaded_part: LoadedPart::Whole,
        ..AnalysisParams::default()
    };
    let input = AnalysisInput::emg(&emg);
    let mut group = c.benchmark_group("emg analysis");
    group.sample_size(10);
    group.bench_function("analyze 10 min @ 2 kHz, whole recording", |b| {
        b.iter(|| analyze(black_box(&input), &params).expect("analyses"))
    });
    group.finish();
    let mut times: Vec<f64> = (0..21)
        .map(|_| {
            let t = Instant::now();
            black_box(analyze(black_box(&input), &params).expect("analyses"));
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    let ours_ms = times[times.len() / 2];
    let windows = analyze(&input, &params).expect("analyses").series.len();
    println!(
        "emg analysis: 10 min @ 2 kHz ({} samples, {windows} windows) in {ours_ms:.1} ms \
         (median of 21); SciPy baseline {SCIPY_ANALYSIS_BASELINE_MS} ms; ratio {:.2}x (goal >= 5)",
        emg.samples.len(),
        SCIPY_ANALYSIS_BASELINE_MS / ours_ms
    );
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    text_reading(&mut c);
    analysis(&mut c);
    let x = signal();
    let params = WindowParams::default();
    let (len, step) = params.lengths(RATE_HZ).expect("valid windows");

    c.bench_function("emg rms+mpf 60 s @ 1111 Hz, planned analyzer", |b| {
        let mut analyzer = SpectralAnalyzer::new(len, RATE_HZ).expect("plan");
        b.iter(|| series_with(&mut analyzer, black_box(&x), RATE_HZ, 0.0, step).expect("series"))
    });
    c.bench_function("emg rms+mpf 60 s @ 1111 Hz, planning included", |b| {
        b.iter(|| window_series(black_box(&x), RATE_HZ, 0.0, &params).expect("series"))
    });
    c.final_summary();

    // Our own figure for the report: median of 200 runs, planning included
    // (one plan per channel, as a user's call does).
    let mut times: Vec<f64> = (0..200)
        .map(|_| {
            let t = Instant::now();
            black_box(window_series(black_box(&x), RATE_HZ, 0.0, &params).expect("series"));
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    let ours_ms = times[times.len() / 2];
    let windows = (x.len() - len) / step + 1;
    println!(
        "emg RMS+MPF: {windows} windows of {len} samples in {ours_ms:.3} ms (median of 200); \
         SciPy baseline {SCIPY_BASELINE_MS} ms; ratio {:.2}x (goal >= 2)",
        SCIPY_BASELINE_MS / ours_ms
    );
}
