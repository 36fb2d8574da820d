//! Windowed amplitude and spectral measures (SCIENCE.md 4, step 4).
//!
//! Per window: RMS = sqrt(mean(x^2)); median power frequency (the study's
//! MPF) = the frequency that splits the periodogram into two halves of equal
//! power; mean power frequency = the power-weighted mean frequency.
//!
//! Periodogram as SciPy's `periodogram` with its defaults: the window mean
//! subtracted (constant detrend), a rectangular window, an FFT as long as the
//! window, one-sided power with the bins strictly between DC and Nyquist
//! doubled. The scale of the spectrum cancels in both frequencies.
//!
//! Median definition ([`MedianRule`]), with bin k at k * df (df = rate / n):
//! - [`MedianRule::Interpolated`] (the default): bin k is taken to hold its
//!   power spread evenly over `[(k - 1/2) df, (k + 1/2) df]` (clipped to 0
//!   and Nyquist), and the median is where the cumulative power crosses half
//!   the total inside that interval. A sine on a bin centre yields its
//!   frequency exactly; between bins the error stays within df / 2.
//! - [`MedianRule::FirstBin`] (the textbook rule): the frequency k * df of
//!   the first bin at which the cumulative power reaches half the total. It
//!   moves in steps of df; on a spectrum whose half-power point falls inside
//!   a bin it lies up to df / 2 above or below the interpolated value.
//!
//! A window without power (all samples equal) has NaN frequencies.

use std::sync::Arc;

use rayon::prelude::*;
use realfft::num_complex::Complex;
use realfft::{RealFftPlanner, RealToComplex};
use serde::Serialize;

use crate::emg::EmgError;

/// How the median power frequency is read off the periodogram (module notes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub enum MedianRule {
    /// Power spread evenly over each bin, the crossing interpolated inside it.
    #[default]
    Interpolated,
    /// The first bin whose cumulative power reaches half the total (textbook).
    FirstBin,
}

impl MedianRule {
    /// Words for reports.
    pub fn describe(&self) -> &'static str {
        match self {
            Self::Interpolated => "interpolated (power spread over each bin)",
            Self::FirstBin => "first bin reaching half the power",
        }
    }
}

/// Window length, overlap and median definition.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WindowParams {
    /// Window length in seconds; the sample count is `round(length_s * rate)`.
    pub length_s: f64,
    /// Overlap as a fraction of the window length, in `[0, 1)`; the step is
    /// `round(length * (1 - overlap))` samples, at least 1.
    pub overlap: f64,
    /// Median power frequency definition.
    pub median: MedianRule,
}

impl Default for WindowParams {
    /// The study's windows: 0.1 s, non-overlapping; interpolated median.
    fn default() -> Self {
        Self {
            length_s: 0.1,
            overlap: 0.0,
            median: MedianRule::Interpolated,
        }
    }
}

impl WindowParams {
    /// (window length, step) in samples at `rate_hz`, validated.
    pub fn lengths(&self, rate_hz: f64) -> Result<(usize, usize), EmgError> {
        if !(self.overlap >= 0.0 && self.overlap < 1.0) {
            return Err(EmgError::InvalidParameter {
                name: "overlap".into(),
                message: format!(
                    "{} is outside [0, 1) (a fraction of the window)",
                    self.overlap
                ),
            });
        }
        let len = (self.length_s * rate_hz).round();
        if !(len.is_finite() && len >= 4.0) {
            return Err(EmgError::InvalidParameter {
                name: "window length".into(),
                message: format!(
                    "{} s at {rate_hz} Hz gives {len} samples; at least 4 are needed",
                    self.length_s
                ),
            });
        }
        let len = len as usize;
        let step = ((len as f64 * (1.0 - self.overlap)).round() as usize).max(1);
        Ok((len, step))
    }
}

/// Measures of one window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WindowMeasures {
    /// Root mean square (units of the signal).
    pub rms: f64,
    /// Median power frequency in Hz (the study's MPF).
    pub median_frequency_hz: f64,
    /// Mean power frequency in Hz.
    pub mean_frequency_hz: f64,
}

/// RMS and spectral frequencies of fixed-length windows, with the FFT
/// planned once and its buffers reused from window to window.
pub struct SpectralAnalyzer {
    len: usize,
    rate_hz: f64,
    fft: Arc<dyn RealToComplex<f64>>,
    input: Vec<f64>,
    spectrum: Vec<Complex<f64>>,
    scratch: Vec<Complex<f64>>,
    power: Vec<f64>,
    median: MedianRule,
}

impl SpectralAnalyzer {
    /// Plans the FFT for windows of `len` samples at `rate_hz`, with the
    /// interpolated median ([`SpectralAnalyzer::with_median`] changes it).
    pub fn new(len: usize, rate_hz: f64) -> Result<Self, EmgError> {
        if len < 4 {
            return Err(EmgError::InvalidParameter {
                name: "window length".into(),
                message: format!("{len} samples; at least 4 are needed"),
            });
        }
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(EmgError::InvalidParameter {
                name: "rate_hz".into(),
                message: format!("{rate_hz} is not a positive rate"),
            });
        }
        let fft = RealFftPlanner::<f64>::new().plan_fft_forward(len);
        let input = fft.make_input_vec();
        let spectrum = fft.make_output_vec();
        let scratch = fft.make_scratch_vec();
        let power = vec![0.0; spectrum.len()];
        Ok(Self {
            len,
            rate_hz,
            fft,
            input,
            spectrum,
            scratch,
            power,
            median: MedianRule::Interpolated,
        })
    }

    /// An analyzer on the same plan with buffers of its own (for another thread).
    pub fn fork(&self) -> Self {
        Self {
            len: self.len,
            rate_hz: self.rate_hz,
            fft: Arc::clone(&self.fft),
            input: self.fft.make_input_vec(),
            spectrum: self.fft.make_output_vec(),
            scratch: self.fft.make_scratch_vec(),
            power: vec![0.0; self.power.len()],
            median: self.median,
        }
    }

    /// The same analyzer with median definition `rule`.
    pub fn with_median(mut self, rule: MedianRule) -> Self {
        self.median = rule;
        self
    }

    /// The median definition in use.
    pub fn median_rule(&self) -> MedianRule {
        self.median
    }

    /// Window length in samples.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always false: a planned window holds at least 4 samples.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Measures one window of exactly `len` samples.
    pub fn analyze(&mut self, window: &[f64]) -> Result<WindowMeasures, EmgError> {
        if window.len() != self.len {
            return Err(EmgError::InvalidParameter {
                name: "window".into(),
                message: format!("{} samples given, {} planned", window.len(), self.len),
            });
        }
        let n = self.len as f64;
        let (sum, sum_sq) = window
            .iter()
            .fold((0.0, 0.0), |(s, q), &x| (s + x, q + x * x));
        let rms = (sum_sq / n).sqrt();
        let mean = sum / n;
        for (dst, &x) in self.input.iter_mut().zip(window) {
            *dst = x - mean;
        }
        self.fft
            .process_with_scratch(&mut self.input, &mut self.spectrum, &mut self.scratch)
            .map_err(|e| EmgError::InvalidParameter {
                name: "fft".into(),
                message: e.to_string(),
            })?;
        let bins = self.spectrum.len();
        let nyquist_bin = self.len.is_multiple_of(2).then_some(bins - 1);
        let mut total = 0.0;
        let mut weighted = 0.0;
        for (k, (p, c)) in self.power.iter_mut().zip(&self.spectrum).enumerate() {
            let mut v = c.norm_sqr();
            if k != 0 && Some(k) != nyquist_bin {
                v *= 2.0;
            }
            *p = v;
            total += v;
            weighted += v * k as f64;
        }
        let df = self.rate_hz / n;
        if total.is_nan() || total <= 0.0 {
            return Ok(WindowMeasures {
                rms,
                median_frequency_hz: f64::NAN,
                mean_frequency_hz: f64::NAN,
            });
        }
        let mean_frequency_hz = weighted / total * df;
        let nyquist_hz = self.rate_hz / 2.0;
        let half = total / 2.0;
        let mut below = 0.0;
        let mut median_frequency_hz = f64::NAN;
        for (k, &p) in self.power.iter().enumerate() {
            if below + p >= half && p > 0.0 {
                median_frequency_hz = match self.median {
                    MedianRule::Interpolated => {
                        let lo = ((k as f64 - 0.5) * df).max(0.0);
                        let hi = ((k as f64 + 0.5) * df).min(nyquist_hz);
                        lo + (half - below) / p * (hi - lo)
                    }
                    MedianRule::FirstBin => k as f64 * df,
                };
                break;
            }
            below += p;
        }
        Ok(WindowMeasures {
            rms,
            median_frequency_hz,
            mean_frequency_hz,
        })
    }
}

/// Window measures over a signal.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WindowSeries {
    /// Centre time of each window in seconds (of the original recording).
    pub time_s: Vec<f64>,
    /// RMS per window.
    pub rms: Vec<f64>,
    /// Median power frequency (MPF) per window, Hz.
    pub median_frequency_hz: Vec<f64>,
    /// Mean power frequency per window, Hz.
    pub mean_frequency_hz: Vec<f64>,
    /// Window length in samples.
    pub window_len: usize,
    /// Step between windows in samples.
    pub step: usize,
    /// How `median_frequency_hz` was read off each periodogram.
    pub median_rule: MedianRule,
}

impl WindowSeries {
    /// Number of windows.
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    /// True when no window fits.
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }
}

/// Measures every whole window of `samples` (sampled at `rate_hz`, first
/// sample at `t0_s`); a partial window at the end is dropped.
pub fn window_series(
    samples: &[f64],
    rate_hz: f64,
    t0_s: f64,
    params: &WindowParams,
) -> Result<WindowSeries, EmgError> {
    let (len, step) = params.lengths(rate_hz)?;
    if len > samples.len() {
        return Err(EmgError::InvalidParameter {
            name: "window length".into(),
            message: format!(
                "{len} samples ({} s) is longer than the signal ({} samples)",
                params.length_s,
                samples.len()
            ),
        });
    }
    let mut analyzer = SpectralAnalyzer::new(len, rate_hz)?.with_median(params.median);
    let count = (samples.len() - len) / step + 1;
    if count < 2 * PARALLEL_WINDOWS {
        return series_with(&mut analyzer, samples, rate_hz, t0_s, step);
    }
    // Long signals: runs of windows measured on rayon's threads, each run
    // with its own buffers on the one plan; every window is measured as
    // above, so the series is the same to the bit.
    let runs: Vec<usize> = (0..count).step_by(PARALLEL_WINDOWS).collect();
    let measured = runs
        .par_iter()
        .map(|&first| {
            let mut own = analyzer.fork();
            (first..(first + PARALLEL_WINDOWS).min(count))
                .map(|w| match samples.get(w * step..w * step + len) {
                    Some(window) => own.analyze(window),
                    None => Err(EmgError::InvalidParameter {
                        name: "window".into(),
                        message: format!("window {w} lies beyond the signal"),
                    }),
                })
                .collect::<Result<Vec<_>, _>>()
        })
        .collect::<Result<Vec<_>, _>>()?;
    let centre = (len as f64 - 1.0) / 2.0;
    let mut out = WindowSeries {
        time_s: (0..count)
            .map(|w| t0_s + ((w * step) as f64 + centre) / rate_hz)
            .collect(),
        rms: Vec::with_capacity(count),
        median_frequency_hz: Vec::with_capacity(count),
        mean_frequency_hz: Vec::with_capacity(count),
        window_len: len,
        step,
        median_rule: analyzer.median_rule(),
    };
    for m in measured.iter().flatten() {
        out.rms.push(m.rms);
        out.median_frequency_hz.push(m.median_frequency_hz);
        out.mean_frequency_hz.push(m.mean_frequency_hz);
    }
    Ok(out)
}

/// Windows measured on one thread at a time when a series is long enough
/// to share out (at least twice as many).
const PARALLEL_WINDOWS: usize = 512;

/// As [`window_series`], reusing a planned analyzer (its length sets the window).
pub fn series_with(
    analyzer: &mut SpectralAnalyzer,
    samples: &[f64],
    rate_hz: f64,
    t0_s: f64,
    step: usize,
) -> Result<WindowSeries, EmgError> {
    let len = analyzer.len();
    let count = if samples.len() >= len {
        (samples.len() - len) / step.max(1) + 1
    } else {
        0
    };
    let mut out = WindowSeries {
        time_s: Vec::with_capacity(count),
        rms: Vec::with_capacity(count),
        median_frequency_hz: Vec::with_capacity(count),
        mean_frequency_hz: Vec::with_capacity(count),
        window_len: len,
        step: step.max(1),
        median_rule: analyzer.median_rule(),
    };
    let centre = (len as f64 - 1.0) / 2.0;
    for w in 0..count {
        let start = w * out.step;
        let Some(window) = samples.get(start..start + len) else {
            break;
        };
        let m = analyzer.analyze(window)?;
        out.time_s.push(t0_s + (start as f64 + centre) / rate_hz);
        out.rms.push(m.rms);
        out.median_frequency_hz.push(m.median_frequency_hz);
        out.mean_frequency_hz.push(m.mean_frequency_hz);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A series long enough to be measured on several threads is the one
    /// measured window after window, to the bit (times included).
    #[test]
    fn emg_long_series_match_window_after_window() {
        let rate = 2000.0;
        let x: Vec<f64> = (0..400_000)
            .map(|i| {
                let t = i as f64 / rate;
                (2.0 * std::f64::consts::PI * 80.0 * t).sin() * (1.0 + t / 100.0)
                    + (i as f64 * 0.37).sin() * 0.3
            })
            .collect();
        for (overlap, t0) in [(0.0, 0.0), (0.5, 12.5)] {
            let params = WindowParams {
                overlap,
                ..WindowParams::default()
            };
            let (len, step) = params.lengths(rate).unwrap();
            let parallel = window_series(&x, rate, t0, &params).unwrap();
            let mut analyzer = SpectralAnalyzer::new(len, rate).unwrap();
            let serial = series_with(&mut analyzer, &x, rate, t0, step).unwrap();
            assert!(parallel.len() >= 2 * PARALLEL_WINDOWS);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&parallel.time_s), bits(&serial.time_s));
            assert_eq!(bits(&parallel.rms), bits(&serial.rms));
            assert_eq!(
                bits(&parallel.median_frequency_hz),
                bits(&serial.median_frequency_hz)
            );
            assert_eq!(
                bits(&parallel.mean_frequency_hz),
                bits(&serial.mean_frequency_hz)
            );
            assert_eq!(
                (parallel.window_len, parallel.step, parallel.median_rule),
                (serial.window_len, serial.step, serial.median_rule)
            );
        }
    }
}
