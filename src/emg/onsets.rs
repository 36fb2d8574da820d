//! Muscle onsets by the Teager-Kaiser energy operator (SCIENCE.md section
//! 4, step 11).
//!
//! 1. `psi(n) = x(n)^2 - x(n+1) x(n-1)` for `0 < n < N-1`; the two end
//!    samples copy their neighbour so that `psi` stays aligned with `x`.
//! 2. Threshold `Th = mu0 + j * sigma0`, with `mu0` and `sigma0` the mean
//!    and (population) standard deviation of `psi` over a rest segment.
//! 3. `binary(n) = psi(n) > Th`.
//! 4. Morphological closing (dilation, then erosion) with a flat element of
//!    `closing_s` (default 50 ms): it fills every gap shorter than the
//!    element, because the energy of a contraction dips below the
//!    threshold between discharges and would otherwise split one burst
//!    into many.
//! 5. Optional opening (erosion, then dilation) with `min_burst_s`: it
//!    deletes bursts shorter than the element. It is off by default
//!    (`min_burst_s = 0`), as in the published method: the calibration of
//!    `j` on an MVC recording already lifts the threshold above the
//!    isolated noise spikes of the rest segments, and an opening would also
//!    shift the onset of every burst that starts with a short spike. Users
//!    of an uncalibrated `j` on noisy channels can switch it on.
//! 6. Each burst's first sample is an onset, its last sample an offset.
//!
//! The functions work on raw samples: callers choose the pre-processing
//! (the recommended one is the 20-450 Hz band-pass of [`crate::emg::filter`]).
//!
//! Calibration: on an MVC recording known to hold exactly two
//! contractions, `j` is the smallest value that yields exactly two onsets;
//! dynamic trials use twice that value ([`dynamic_j`]). One condition is
//! added to the published rule: the baseline segment must come out
//! inactive. Without it the smallest such `j` is often a degenerate one
//! (below it noise crosses the threshold so often that the closing fuses
//! the whole recording into one or two bursts that start in the rest).

use crate::emg::EmgError;
use serde::Serialize;

/// Factor applied to the MVC-calibrated `j` for dynamic trials.
pub const DYNAMIC_J_FACTOR: f64 = 2.0;

/// A time interval in seconds from the first sample of a signal.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TimeRange {
    /// Start \[s\].
    pub from_s: f64,
    /// End \[s\] (exclusive).
    pub to_s: f64,
}

/// Post-processing of the thresholded energy.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OnsetParams {
    /// Length of the closing element \[s\]: gaps shorter than this inside a
    /// burst are filled. 0 disables the closing.
    pub closing_s: f64,
    /// Length of the opening element \[s\]: bursts shorter than this are
    /// removed after the closing. 0 (default) disables the opening.
    pub min_burst_s: f64,
}

impl Default for OnsetParams {
    /// 50 ms closing, no opening (see the module notes).
    fn default() -> Self {
        Self {
            closing_s: 0.05,
            min_burst_s: 0.0,
        }
    }
}

/// The threshold used on the energy.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Threshold {
    /// Mean of `psi` over the baseline.
    pub mu0: f64,
    /// Standard deviation of `psi` over the baseline.
    pub sigma0: f64,
    /// Multiplier `j`.
    pub j: f64,
    /// `mu0 + j * sigma0`.
    pub value: f64,
}

/// One burst of activity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Burst {
    /// Index of the first active sample.
    pub onset_index: usize,
    /// Index of the last active sample.
    pub offset_index: usize,
    /// Onset time \[s\].
    pub onset_s: f64,
    /// Offset time \[s\].
    pub offset_s: f64,
}

/// Result of onset detection on one channel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OnsetDetection {
    /// Threshold applied.
    pub threshold: Threshold,
    /// Bursts in time order.
    pub bursts: Vec<Burst>,
}

impl OnsetDetection {
    /// Onset times \[s\].
    pub fn onsets_s(&self) -> Vec<f64> {
        self.bursts.iter().map(|b| b.onset_s).collect()
    }

    /// Offset times \[s\].
    pub fn offsets_s(&self) -> Vec<f64> {
        self.bursts.iter().map(|b| b.offset_s).collect()
    }
}

/// How the calibration searches for `j`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CalibrationParams {
    /// Number of contractions the recording is known to hold.
    pub expected_onsets: usize,
    /// Smallest `j` tried.
    pub j_min: f64,
    /// Largest `j` tried; `None` = the `j` that lifts the threshold to the
    /// largest energy of the recording (no burst can exist above it).
    pub j_max: Option<f64>,
    /// Points of the upward scan, spaced evenly in `ln(1 + j)` so that both
    /// small and very large multipliers are resolved.
    pub scan_points: usize,
    /// Bisection stops when the bracket is narrower than
    /// `tolerance * max(1, j)`.
    pub tolerance: f64,
}

impl Default for CalibrationParams {
    /// Two contractions, j from 0 to the data's ceiling, 400 scan points,
    /// relative tolerance 1e-4.
    fn default() -> Self {
        Self {
            expected_onsets: 2,
            j_min: 0.0,
            j_max: None,
            scan_points: 400,
            tolerance: 1e-4,
        }
    }
}

/// Result of the calibration.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Calibration {
    /// The smallest `j` found that yields the expected number of onsets.
    pub j: f64,
    /// Detection on the calibration recording at that `j`.
    pub detection: OnsetDetection,
    /// Number of thresholds tried.
    pub evaluations: usize,
}

/// Teager-Kaiser energy of `x`, same length; needs three samples.
pub fn teager_kaiser(x: &[f64], channel: &str) -> Result<Vec<f64>, EmgError> {
    if x.len() < 3 {
        return Err(EmgError::Signal {
            channel: channel.to_string(),
            message: format!(
                "Teager-Kaiser energy needs at least 3 samples, got {}",
                x.len()
            ),
        });
    }
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(EmgError::Signal {
            channel: channel.to_string(),
            message: format!("sample {i} is not finite; fill or cut missing samples first"),
        });
    }
    let mut psi = Vec::with_capacity(x.len());
    psi.push(0.0);
    psi.extend(x.windows(3).map(|w| w[1] * w[1] - w[2] * w[0]));
    psi.push(0.0);
    let n = psi.len();
    psi[0] = psi[1];
    psi[n - 1] = psi[n - 2];
    Ok(psi)
}

/// Mean and standard deviation of `psi` over `baseline`, and the
/// threshold for multiplier `j`.
pub fn threshold(
    psi: &[f64],
    rate_hz: f64,
    baseline: TimeRange,
    j: f64,
    channel: &str,
) -> Result<Threshold, EmgError> {
    if !j.is_finite() {
        return Err(invalid("j", format!("must be finite, got {j}")));
    }
    let segment = baseline_segment(psi, rate_hz, baseline, channel)?;
    let n = segment.len() as f64;
    let mu0 = segment.iter().sum::<f64>() / n;
    let sigma0 = (segment.iter().map(|v| (v - mu0).powi(2)).sum::<f64>() / n).sqrt();
    Ok(Threshold {
        mu0,
        sigma0,
        j,
        value: mu0 + j * sigma0,
    })
}

/// Onsets and offsets of `x` (sampled at `rate_hz`) with multiplier `j`.
pub fn detect_onsets(
    x: &[f64],
    rate_hz: f64,
    baseline: TimeRange,
    j: f64,
    params: &OnsetParams,
    channel: &str,
) -> Result<OnsetDetection, EmgError> {
    let psi = teager_kaiser(x, channel)?;
    let th = threshold(&psi, rate_hz, baseline, j, channel)?;
    let (closing, opening) = element_lengths(params, rate_hz, psi.len())?;
    let active = clean_binary(&psi, th.value, closing, opening);
    Ok(OnsetDetection {
        threshold: th,
        bursts: bursts(&active, rate_hz),
    })
}

/// Calibrates `j` on a recording holding `params.expected_onsets`
/// contractions: the smallest `j` that yields exactly that many onsets
/// while leaving the baseline (rest) segment inactive.
///
/// Search: the burst count is not monotone in `j` (a higher threshold can
/// split a burst), so `j` is scanned upward on `scan_points` values spaced
/// evenly in `ln(1 + j)` between `j_min` and `j_max`; at the first value
/// that gives the expected count, the bracket to the previous scan value is
/// bisected down to `tolerance`. A count that is right only inside a gap
/// of the scan narrower than its spacing can be missed; the scan then goes
/// on to a later value. No value gives the count: [`EmgError::OnsetCalibration`].
pub fn calibrate_j(
    mvc: &[f64],
    rate_hz: f64,
    baseline: TimeRange,
    onset: &OnsetParams,
    params: &CalibrationParams,
    channel: &str,
) -> Result<Calibration, EmgError> {
    if params.scan_points < 2 {
        return Err(invalid(
            "scan_points",
            format!("need at least 2, got {}", params.scan_points),
        ));
    }
    if !(params.tolerance > 0.0 && params.tolerance.is_finite()) {
        return Err(invalid(
            "tolerance",
            format!("must be > 0, got {}", params.tolerance),
        ));
    }
    if !(params.j_min >= 0.0 && params.j_min.is_finite()) {
        return Err(invalid(
            "j_min",
            format!("must be a finite value >= 0, got {}", params.j_min),
        ));
    }
    let psi = teager_kaiser(mvc, channel)?;
    let base = threshold(&psi, rate_hz, baseline, 0.0, channel)?;
    if base.sigma0 <= 0.0 {
        return Err(EmgError::Signal {
            channel: channel.to_string(),
            message: "the baseline energy has zero spread, so j cannot be calibrated".into(),
        });
    }
    let (closing, opening) = element_lengths(onset, rate_hz, psi.len())?;
    let psi_max = psi.iter().cloned().fold(f64::MIN, f64::max);
    let j_max = params
        .j_max
        .unwrap_or(((psi_max - base.mu0) / base.sigma0).max(params.j_min));
    if !(j_max >= params.j_min && j_max.is_finite()) {
        return Err(invalid(
            "j_max",
            format!("must be finite and >= j_min {}, got {j_max}", params.j_min),
        ));
    }
    let mut evaluations = 0;
    let (b_from, b_to) = baseline_bounds(psi.len(), rate_hz, baseline);
    // A threshold under which the rest segment itself is active has not
    // separated rest from contraction, whatever the burst count (at small
    // j the closing merges noise into a few recording-long bursts).
    let mut count = |j: f64| {
        evaluations += 1;
        let active = clean_binary(&psi, base.mu0 + j * base.sigma0, closing, opening);
        if active[b_from..b_to].iter().any(|a| *a) {
            None
        } else {
            Some(count_bursts(&active))
        }
    };
    let (l0, l1) = ((1.0 + params.j_min).ln(), (1.0 + j_max).ln());
    let mut counts_seen: Vec<Option<usize>> = Vec::new();
    let mut previous: Option<f64> = None;
    let mut found = None;
    for k in 0..params.scan_points {
        let j = (l0 + (l1 - l0) * k as f64 / (params.scan_points - 1) as f64).exp() - 1.0;
        let c = count(j);
        if counts_seen.last() != Some(&c) {
            counts_seen.push(c);
        }
        if c == Some(params.expected_onsets) {
            found = Some((previous, j));
            break;
        }
        previous = Some(j);
    }
    let Some((below, mut high)) = found else {
        return Err(EmgError::OnsetCalibration {
            channel: channel.to_string(),
            expected: params.expected_onsets,
            j_min: params.j_min,
            j_max,
            detail: format!(
                "burst counts met with rising j (\"rest\": the baseline was active): {}",
                counts_seen
                    .iter()
                    .map(|c| c.map_or("rest".to_string(), |c| c.to_string()))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        });
    };
    if let Some(mut low) = below {
        // The iteration cap ends the search once a tolerance below the
        // float spacing stops `mid` from moving (200 halvings reach it).
        let mut halvings = 0;
        while high - low > params.tolerance * high.max(1.0) && halvings < 200 {
            halvings += 1;
            let mid = 0.5 * (low + high);
            if count(mid) == Some(params.expected_onsets) {
                high = mid;
            } else {
                low = mid;
            }
        }
    }
    let th = Threshold {
        j: high,
        value: base.mu0 + high * base.sigma0,
        ..base
    };
    let active = clean_binary(&psi, th.value, closing, opening);
    Ok(Calibration {
        j: high,
        detection: OnsetDetection {
            threshold: th,
            bursts: bursts(&active, rate_hz),
        },
        evaluations,
    })
}

/// The quietest `length_s` stretch of `x` (lowest mean power, searched
/// sample by sample), as a baseline for recordings without a known rest
/// period, e.g. gait. Callers should remove the offset first.
pub fn quietest_segment(
    x: &[f64],
    rate_hz: f64,
    length_s: f64,
    channel: &str,
) -> Result<TimeRange, EmgError> {
    check_rate(rate_hz)?;
    let len = (length_s * rate_hz).round();
    if !(len >= 2.0 && len.is_finite()) {
        return Err(invalid(
            "baseline length",
            format!("{length_s} s at {rate_hz} Hz is fewer than 2 samples"),
        ));
    }
    let len = len as usize;
    if x.len() < len {
        return Err(EmgError::Signal {
            channel: channel.to_string(),
            message: format!("{} samples are fewer than the baseline's {len}", x.len()),
        });
    }
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(EmgError::Signal {
            channel: channel.to_string(),
            message: format!("sample {i} is not finite; fill or cut missing samples first"),
        });
    }
    let mut energy = vec![0.0; x.len() + 1];
    for (i, v) in x.iter().enumerate() {
        energy[i + 1] = energy[i] + v * v;
    }
    let best = (0..=x.len() - len)
        .map(|start| (start, energy[start + len] - energy[start]))
        .fold(
            (0, f64::INFINITY),
            |acc, w| if w.1 < acc.1 { w } else { acc },
        );
    Ok(TimeRange {
        from_s: best.0 as f64 / rate_hz,
        to_s: (best.0 + len) as f64 / rate_hz,
    })
}

/// The multiplier for dynamic trials: [`DYNAMIC_J_FACTOR`] times the
/// MVC-calibrated one.
pub fn dynamic_j(calibrated_j: f64) -> f64 {
    DYNAMIC_J_FACTOR * calibrated_j
}

/// Binary dilation with a flat element of `len` samples (origin at
/// `(len - 1) / 2`); outside the signal counts as 0.
pub fn dilate(x: &[bool], len: usize) -> Vec<bool> {
    if len <= 1 {
        return x.to_vec();
    }
    let c = (len - 1) / 2;
    let ones = prefix_ones(x);
    // D[n] = OR of x over [n - (len - 1 - c), n + c].
    (0..x.len())
        .map(|n| window_ones(&ones, n as isize - (len - 1 - c) as isize, n + c) > 0)
        .collect()
}

/// Binary erosion with the same element as [`dilate`], so that
/// `erode(dilate(x))` is a closing; outside the signal counts as 1, which
/// leaves bursts that touch an end of the signal as they are.
pub fn erode(x: &[bool], len: usize) -> Vec<bool> {
    if len <= 1 {
        return x.to_vec();
    }
    let c = (len - 1) / 2;
    let zeros: Vec<bool> = x.iter().map(|v| !v).collect();
    let zeros_prefix = prefix_ones(&zeros);
    // E[n] = AND of x over [n - c, n + len - 1 - c].
    (0..x.len())
        .map(|n| window_ones(&zeros_prefix, n as isize - c as isize, n + len - 1 - c) == 0)
        .collect()
}

/// Closing (dilation, then erosion): fills every run of zeros shorter than
/// `len` samples that lies between two ones; nothing else changes.
pub fn closing(x: &[bool], len: usize) -> Vec<bool> {
    if len <= 1 {
        return x.to_vec();
    }
    // Padding by `len` zeros makes the result that of the zero-extended
    // signal, so leading and trailing rest is never filled.
    let padded = pad(x, len);
    let closed = erode(&dilate(&padded, len), len);
    closed[len..len + x.len()].to_vec()
}

/// Opening (erosion, then dilation): removes every run of ones shorter
/// than `len` samples; nothing else changes.
pub fn opening(x: &[bool], len: usize) -> Vec<bool> {
    if len <= 1 {
        return x.to_vec();
    }
    let padded = pad(x, len);
    let opened = dilate(&erode(&padded, len), len);
    opened[len..len + x.len()].to_vec()
}

/// Runs of ones as bursts.
pub fn bursts(active: &[bool], rate_hz: f64) -> Vec<Burst> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, &a) in active.iter().enumerate() {
        match (a, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                out.push(burst(s, i - 1, rate_hz));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push(burst(s, active.len() - 1, rate_hz));
    }
    out
}

fn burst(onset_index: usize, offset_index: usize, rate_hz: f64) -> Burst {
    Burst {
        onset_index,
        offset_index,
        onset_s: onset_index as f64 / rate_hz,
        offset_s: offset_index as f64 / rate_hz,
    }
}

fn count_bursts(active: &[bool]) -> usize {
    let starts = active.windows(2).filter(|w| !w[0] && w[1]).count();
    starts + usize::from(active.first() == Some(&true))
}

fn clean_binary(psi: &[f64], th: f64, closing_len: usize, opening_len: usize) -> Vec<bool> {
    let raw: Vec<bool> = psi.iter().map(|&p| p > th).collect();
    let closed = closing(&raw, closing_len);
    opening(&closed, opening_len)
}

/// Structuring-element lengths in samples; each must be finite, >= 0 and
/// no longer than the signal of `len` samples.
fn element_lengths(
    params: &OnsetParams,
    rate_hz: f64,
    len: usize,
) -> Result<(usize, usize), EmgError> {
    check_rate(rate_hz)?;
    let duration_s = len as f64 / rate_hz;
    for (name, v) in [
        ("closing_s", params.closing_s),
        ("min_burst_s", params.min_burst_s),
    ] {
        if !(v >= 0.0 && v.is_finite()) {
            return Err(invalid(
                name,
                format!("must be a finite value >= 0, got {v}"),
            ));
        }
        if v * rate_hz > len as f64 {
            return Err(invalid(
                name,
                format!("{v} s is longer than the {duration_s:.3} s signal"),
            ));
        }
    }
    Ok((
        (params.closing_s * rate_hz).round() as usize,
        (params.min_burst_s * rate_hz).round() as usize,
    ))
}

fn baseline_segment<'a>(
    psi: &'a [f64],
    rate_hz: f64,
    baseline: TimeRange,
    channel: &str,
) -> Result<&'a [f64], EmgError> {
    check_rate(rate_hz)?;
    let duration_s = psi.len() as f64 / rate_hz;
    if !(baseline.from_s >= 0.0 && baseline.to_s > baseline.from_s && baseline.to_s.is_finite()) {
        return Err(invalid(
            "baseline",
            format!(
                "{}-{} s is not an interval from 0 s on",
                baseline.from_s, baseline.to_s
            ),
        ));
    }
    let (from, to) = baseline_bounds(psi.len(), rate_hz, baseline);
    match psi.get(from..to) {
        Some(s) if s.len() >= 2 => Ok(s),
        _ => Err(EmgError::Signal {
            channel: channel.to_string(),
            message: format!(
                "baseline {}-{} s holds fewer than 2 samples of a {duration_s:.3} s signal",
                baseline.from_s, baseline.to_s
            ),
        }),
    }
}

/// Sample range `[from, to)` of a validated baseline, clipped to `len`.
fn baseline_bounds(len: usize, rate_hz: f64, baseline: TimeRange) -> (usize, usize) {
    let from = ((baseline.from_s * rate_hz).round() as usize).min(len);
    let to = ((baseline.to_s * rate_hz).round() as usize).clamp(from, len);
    (from, to)
}

fn check_rate(rate_hz: f64) -> Result<(), EmgError> {
    if rate_hz > 0.0 && rate_hz.is_finite() {
        Ok(())
    } else {
        Err(invalid(
            "rate_hz",
            format!("must be a finite value > 0, got {rate_hz}"),
        ))
    }
}

fn invalid(name: &str, message: String) -> EmgError {
    EmgError::InvalidParameter {
        name: name.to_string(),
        message,
    }
}

fn pad(x: &[bool], len: usize) -> Vec<bool> {
    let mut p = vec![false; x.len() + 2 * len];
    p[len..len + x.len()].copy_from_slice(x);
    p
}

/// `ones[i]` = number of ones in `x[..i]`.
fn prefix_ones(x: &[bool]) -> Vec<usize> {
    let mut ones = Vec::with_capacity(x.len() + 1);
    ones.push(0);
    let mut acc = 0;
    for &v in x {
        acc += usize::from(v);
        ones.push(acc);
    }
    ones
}

/// Ones counted by `prefix` in `x[from..=to]`, clipped to the signal.
fn window_ones(prefix: &[usize], from: isize, to: usize) -> usize {
    let n = prefix.len() - 1;
    let lo = from.max(0) as usize;
    let hi = (to + 1).min(n);
    if lo >= hi {
        0
    } else {
        prefix[hi] - prefix[lo]
    }
}
