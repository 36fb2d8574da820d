//! EMG speed: RMS and median/mean power frequency of 0.1 s windows over 60 s
//! of one channel at 1111 Hz (600 windows of 111 samples), the FFT planned
//! once per channel.
//!
//! Baseline: SciPy's vectorised `periodogram` over the same 600 windows
//! takes about 2.2 ms; the goal is at least twice as fast. After criterion's
//! report the bench prints our median time and the ratio 2.2 ms / ours.
//!
//! Text reading: a generated 10-minute recording at 2 kHz, a time column
//! and 8 EMG channels (1.2 million rows, tab-separated, 6 decimals, about
//! 90 MB), parsed from memory; the bench prints MB/s (goal 200 MB/s).

use std::f64::consts::PI;
use std::hint::black_box;
use std::time::Instant;

use criterion::Criterion;
use myofatigue::emg::io::parse_text;
use myofatigue::emg::io::ReadOptions;
use myofatigue::emg::{series_with, window_series, SpectralAnalyzer, WindowParams};

const RATE_HZ: f64 = 1111.0;
const SCIPY_BASELINE_MS: f64 = 2.2;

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
    let mut times: Vec<f64> = (0..5)
        .map(|_| {
            let t = Instant::now();
            black_box(parse_text(path, black_box(&bytes), &options).expect("parses"));
            t.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    let median = times[times.len() / 2];
    println!(
        "emg text: {:.1} MB in {:.3} s (median of 5): {:.0} MB/s (goal >= 200)",
        bytes.len() as f64 / 1e6,
        median,
        bytes.len() as f64 / 1e6 / median
    );
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    text_reading(&mut c);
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
