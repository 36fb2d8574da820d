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
//! of 10 minutes at 2 kHz (6000 windows). Baseline: SciPy's `sosfiltfilt`
//! and the windowed periodogram on the same signal, timed in-process by
//! `scripts/emg_scipy_baseline.py` in the same run when a Python with NumPy
//! and SciPy is found (`MYOFATIGUE_PYTHON`, else `python3`), which also
//! checks that both computed the same series; without one, the 64 ms
//! (62-66) SciPy took when the goal was set. The goal is five times faster;
//! the bench prints our median time, SciPy's and the ratio.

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
/// SciPy's filter and window pipeline on 10 minutes at 2 kHz, in-process,
/// when the goal was set (used when no SciPy is found to time it again).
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
    let result = analyze(&input, &params).expect("analyses");
    let windows = result.series.len();
    let (baseline_ms, source) = match scipy_analysis(&emg, &result.series) {
        Ok((ms, agreement)) => (ms, format!("SciPy in this run {ms:.1} ms ({agreement})")),
        Err(why) => (
            SCIPY_ANALYSIS_BASELINE_MS,
            format!("SciPy not timed here ({why}); its {SCIPY_ANALYSIS_BASELINE_MS} ms when the goal was set"),
        ),
    };
    println!(
        "emg analysis: 10 min @ 2 kHz ({} samples, {windows} windows) in {ours_ms:.1} ms \
         (median of 21); {source}; ratio {:.2}x (goal >= 5)",
        emg.samples.len(),
        baseline_ms / ours_ms
    );
}

/// SciPy's median time in ms on the same signal (21 runs, in-process) and
/// how far its series lie from ours, by `scripts/emg_scipy_baseline.py`.
fn scipy_analysis(
    emg: &Channel,
    ours: &myofatigue::emg::WindowSeries,
) -> Result<(f64, String), String> {
    let python = std::env::var("MYOFATIGUE_PYTHON").unwrap_or_else(|_| "python3".into());
    let dir = std::env::temp_dir().join(format!("myofatigue-emg-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let signal = dir.join("signal.f64");
    let series = dir.join("series.f64");
    let bytes: Vec<u8> = emg.samples.iter().flat_map(|x| x.to_le_bytes()).collect();
    std::fs::write(&signal, bytes).map_err(|e| e.to_string())?;
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/emg_scipy_baseline.py");
    let run = std::process::Command::new(&python)
        .arg(script)
        .arg(&signal)
        .arg(emg.rate_hz.to_string())
        .arg("21")
        .arg(&series)
        .output();
    let read_back = std::fs::read(&series);
    let _ = std::fs::remove_dir_all(&dir);
    let run = run.map_err(|e| format!("{python}: {e}"))?;
    if !run.status.success() {
        let stderr = String::from_utf8_lossy(&run.stderr);
        return Err(format!(
            "{python}: {}",
            stderr.lines().last().unwrap_or("failed")
        ));
    }
    let report: serde_json::Value =
        serde_json::from_slice(&run.stdout).map_err(|e| format!("its report: {e}"))?;
    let ms = report["median_ms"]
        .as_f64()
        .ok_or("its report has no median_ms")?;
    let theirs: Vec<f64> = read_back
        .map_err(|e| e.to_string())?
        .chunks_exact(8)
        .map(|b| f64::from_le_bytes(b.try_into().unwrap_or([0; 8])))
        .collect();
    let n = ours.len();
    if theirs.len() != 3 * n {
        return Err(format!("{} values back for {n} windows", theirs.len()));
    }
    let worst = |ours: &[f64], theirs: &[f64]| {
        ours.iter()
            .zip(theirs)
            .map(|(a, b)| (a - b).abs() / b.abs().max(f64::MIN_POSITIVE))
            .fold(0.0f64, f64::max)
    };
    let agreement = format!(
        "SciPy {}; largest relative difference: RMS {:.1e}, median frequency {:.1e}, mean frequency {:.1e}",
        report["scipy"].as_str().unwrap_or("?"),
        worst(&ours.rms, &theirs[..n]),
        worst(&ours.median_frequency_hz, &theirs[n..2 * n]),
        worst(&ours.mean_frequency_hz, &theirs[2 * n..]),
    );
    Ok((ms, agreement))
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
