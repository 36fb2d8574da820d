#!/usr/bin/env python3
"""SciPy's version of `emg analyze`'s filter and window pipeline, timed in-process.

Used by `cargo bench --bench emg`, which writes the signal it analyses and
compares its own time with this one from the same run:

    emg_scipy_baseline.py SIGNAL.f64 RATE_HZ RUNS OUT.f64

SIGNAL.f64 holds the samples as little-endian 64-bit floats. The pipeline:
the mean removed, a 4th-order Butterworth band-pass 20-450 Hz run forward
and backward (`sosfiltfilt`), non-overlapping 0.1 s windows with RMS and
the periodogram's median (interpolated within its bin, as the workbench
reads it) and mean power frequency, and the regressions of RMS and median
frequency over time. Prints one JSON line with the median time in ms of
RUNS runs; writes the last run's RMS, median and mean frequency per window
to OUT.f64 so the bench can check that both computed the same numbers.
"""

import json
import sys
import time

import numpy as np
from scipy import signal, stats


def pipeline(x, rate, sos, window_len):
    y = signal.sosfiltfilt(sos, x - x.mean())
    count = len(y) // window_len
    w = y[: count * window_len].reshape(count, window_len)
    rms = np.sqrt(np.mean(w * w, axis=1))
    f, p = signal.periodogram(w, fs=rate, window="boxcar", detrend="constant", axis=1)
    total = p.sum(axis=1)
    cumulative = np.cumsum(p, axis=1)
    half = total / 2.0
    k = np.argmax(cumulative >= half[:, None], axis=1)
    rows = np.arange(count)
    below = cumulative[rows, k] - p[rows, k]
    df = rate / window_len
    lo = np.maximum((k - 0.5) * df, 0.0)
    hi = np.minimum((k + 0.5) * df, rate / 2.0)
    median = lo + (half - below) / p[rows, k] * (hi - lo)
    mean = (p * f).sum(axis=1) / total
    t = (np.arange(count) * window_len + (window_len - 1) / 2.0) / rate
    stats.linregress(t, rms)
    stats.linregress(t, median)
    stats.linregress(t, mean)
    return rms, median, mean


def main():
    path, rate, runs, out = sys.argv[1], float(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
    x = np.fromfile(path, dtype="<f8")
    sos = signal.butter(4, [20.0, 450.0], btype="bandpass", fs=rate, output="sos")
    window_len = int(round(0.1 * rate))
    pipeline(x, rate, sos, window_len)
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        result = pipeline(x, rate, sos, window_len)
        times.append((time.perf_counter() - start) * 1e3)
    np.concatenate(result).astype("<f8").tofile(out)
    print(json.dumps({"median_ms": float(np.median(times)), "runs": runs,
                      "scipy": __import__("scipy").__version__}))


if __name__ == "__main__":
    main()
