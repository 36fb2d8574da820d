//! The loaded part of a trial (SCIENCE.md 4, step 3).
//!
//! Torque rule (the study's): the torque is resampled to the EMG rate; with
//! `max` its largest value and `threshold = 0.8 max`, the part starts at the
//! first sample above the threshold plus 0.5 s and ends at the last torque
//! peak above the threshold (a sample not smaller than both neighbours; the
//! last sample counts when not smaller than the one before) minus 0.5 s.
//!
//! Hold rule (the default for trials without torque), which finds the
//! steady part of an isometric hold from the EMG alone, leaving out the
//! settling into position and the release:
//! 1. envelope: RMS of the filtered EMG over `window_s` windows every
//!    `step_s` (the step is lengthened for long recordings so that at most
//!    [`HOLD_MAX_POINTS`] envelope points are searched), each at its
//!    window's centre;
//! 2. smoothing: a running median over `smooth_s` (robust to single bursts
//!    and artefacts, and it keeps a step in level a step);
//! 3. activity: the smoothed envelope above `active_fraction` times its
//!    95th percentile (rest is never part of a hold);
//! 4. the hold: the longest stretch of active points in which every
//!    smoothed value lies within a factor `band` of the stretch's own median
//!    (`median / band <= value <= median * band`; lower median for an even
//!    count; the earliest stretch among equally long ones), from its first
//!    point's time plus `margin_s` to its last point's time minus
//!    `margin_s`.
//!
//! A level the muscle holds for long is kept together, with its slow drift
//! (fatigue raises the RMS) within the band; a transition whose level is
//! off by more than the band from the hold's (moving into position,
//! adjusting, lowering the load) ends the stretch. The band is a tolerance
//! of the level: an RMS that drifts by more than `band^2` from start to end
//! is cut to its longest part within the band (raise `band` for such
//! trials, or give the range). Dynamic trials (cycles) have no hold: the
//! rule then returns the longest stretch of steady mean activity, which is
//! what a smoothing longer than a cycle sees.
//!
//! Envelope threshold rule (before the hold rule, the default for trials
//! without torque): the EMG (after offset removal
//! and band-pass) is turned into an RMS envelope over `window_s` windows
//! advancing by a tenth of that; with `threshold = fraction * (95th
//! percentile of the envelope)` (a percentile so that a few artefacts do not
//! set the level), the part runs from the centre of the first window above
//! the threshold plus `margin_s` to the centre of the last one above it
//! minus `margin_s`.
//!
//! Steady-angle rule, for isometric holds recorded with a goniometer but no
//! torque: the angle is low-passed (zero-phase Butterworth, `lowpass_hz`,
//! order 2) and the longest stretch in which it stays inside a band of
//! `band_fraction` times its range over the whole trial is taken, less
//! `margin_s` at both ends. It keeps out the settling of the joint into the
//! hold position, where amplitude changes with joint angle, not fatigue.

use serde::Serialize;

use std::collections::VecDeque;

use crate::emg::filter::{design_low_pass, filtfilt};
use crate::emg::io::{resample_to_rate, Channel};
use crate::emg::EmgError;

/// A time span in seconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Span {
    /// Start in seconds.
    pub start_s: f64,
    /// End in seconds.
    pub end_s: f64,
}

/// Parameters of the torque rule.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TorqueRule {
    /// Threshold as a fraction of the trial's maximum torque.
    pub threshold_fraction: f64,
    /// Time cut after the first crossing and before the last peak, seconds.
    pub margin_s: f64,
}

impl Default for TorqueRule {
    /// The study's: 80 % and 0.5 s.
    fn default() -> Self {
        Self {
            threshold_fraction: 0.8,
            margin_s: 0.5,
        }
    }
}

/// Parameters of the envelope rule.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EnvelopeRule {
    /// RMS envelope window in seconds.
    pub window_s: f64,
    /// Threshold as a fraction of the envelope's 95th percentile.
    pub fraction: f64,
    /// Time cut at both ends, seconds.
    pub margin_s: f64,
}

impl Default for EnvelopeRule {
    fn default() -> Self {
        Self {
            window_s: 0.5,
            fraction: 0.5,
            margin_s: 0.5,
        }
    }
}

/// Most envelope points the hold rule searches (the search costs about
/// `n^2 log n` for `n` points).
pub const HOLD_MAX_POINTS: usize = 4000;

/// Parameters of the hold rule (module notes).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HoldRule {
    /// RMS envelope window, seconds.
    pub window_s: f64,
    /// Step between envelope windows, seconds.
    pub step_s: f64,
    /// Length of the running median over the envelope, seconds.
    pub smooth_s: f64,
    /// Tolerance of the level: a factor (> 1) around the stretch's median.
    pub band: f64,
    /// Activity threshold as a fraction of the smoothed envelope's 95th percentile.
    pub active_fraction: f64,
    /// Time cut at both ends, seconds.
    pub margin_s: f64,
}

impl Default for HoldRule {
    /// 0.5 s windows every 0.25 s, a 2 s running median, a band of a factor
    /// 1.3 (about -23 % to +30 % around the median), activity above half the
    /// 95th percentile, no margin (the band already leaves the transitions out).
    fn default() -> Self {
        Self {
            window_s: 0.5,
            step_s: 0.25,
            smooth_s: 2.0,
            band: 1.3,
            active_fraction: 0.5,
            margin_s: 0.0,
        }
    }
}

/// Parameters of the steady-angle rule.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SteadyAngleRule {
    /// Low-pass cut-off applied to the angle, Hz.
    pub lowpass_hz: f64,
    /// Width of the band, as a fraction of the filtered angle's range.
    pub band_fraction: f64,
    /// Time cut at both ends, seconds.
    pub margin_s: f64,
}

impl Default for SteadyAngleRule {
    fn default() -> Self {
        Self {
            lowpass_hz: 1.0,
            band_fraction: 0.15,
            margin_s: 0.5,
        }
    }
}

/// How the analysed part of a trial is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum LoadedPart {
    /// The torque rule when a torque channel is given, else the hold rule.
    Auto,
    /// The whole recording.
    Whole,
    /// A fixed time range.
    Range(Span),
    /// The torque rule (needs a torque channel).
    Torque(TorqueRule),
    /// The envelope threshold rule (the default before the hold rule).
    Envelope(EnvelopeRule),
    /// The hold rule: the steady part of a hold, from the EMG envelope.
    Hold(HoldRule),
    /// The steady-angle rule (needs an angle channel).
    SteadyAngle(SteadyAngleRule),
}

fn empty(what: &str, detail: String) -> EmgError {
    EmgError::Signal {
        channel: what.into(),
        message: detail,
    }
}

/// The torque rule on a torque channel, at the EMG rate `emg_rate_hz`.
pub fn by_torque(torque: &Channel, emg_rate_hz: f64, rule: &TorqueRule) -> Result<Span, EmgError> {
    let t = resample_to_rate(torque, emg_rate_hz)?;
    let x = t.complete_samples()?;
    let max = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if max.is_nan() || max <= 0.0 {
        return Err(empty(
            &torque.label,
            "the torque never rises above zero".into(),
        ));
    }
    let threshold = rule.threshold_fraction * max;
    let first = x.iter().position(|&v| v > threshold);
    let last_peak = (0..x.len()).rev().find(|&i| {
        let v = x.get(i).copied().unwrap_or(f64::NAN);
        let prev_ok = i == 0 || x.get(i - 1).is_some_and(|&p| v >= p);
        let next_ok = x.get(i + 1).is_none_or(|&q| v >= q);
        v > threshold && prev_ok && next_ok
    });
    let (Some(first), Some(last)) = (first, last_peak) else {
        return Err(empty(&torque.label, "no torque above the threshold".into()));
    };
    let span = Span {
        start_s: first as f64 / emg_rate_hz + rule.margin_s,
        end_s: last as f64 / emg_rate_hz - rule.margin_s,
    };
    check(span, &torque.label, "torque rule")
}

/// The envelope rule on a filtered EMG signal.
pub fn by_envelope(
    samples: &[f64],
    rate_hz: f64,
    rule: &EnvelopeRule,
    label: &str,
) -> Result<Span, EmgError> {
    let len = (rule.window_s * rate_hz).round();
    if len.is_nan() || len < 1.0 {
        return Err(EmgError::InvalidParameter {
            name: "envelope window".into(),
            message: format!("{} s is shorter than one sample", rule.window_s),
        });
    }
    let len = len as usize;
    let step = (len / 10).max(1);
    if samples.len() < len {
        return Err(empty(
            label,
            "the signal is shorter than one envelope window".into(),
        ));
    }
    let envelope: Vec<(f64, f64)> = (0..=(samples.len() - len) / step)
        .filter_map(|w| {
            let s = w * step;
            let win = samples.get(s..s + len)?;
            let rms = (win.iter().map(|v| v * v).sum::<f64>() / len as f64).sqrt();
            Some(((s as f64 + (len as f64 - 1.0) / 2.0) / rate_hz, rms))
        })
        .collect();
    let mut sorted: Vec<f64> = envelope.iter().map(|e| e.1).collect();
    sorted.sort_by(f64::total_cmp);
    let p95 = sorted
        .get(((sorted.len() as f64 - 1.0) * 0.95).round() as usize)
        .copied()
        .unwrap_or(0.0);
    if p95.is_nan() || p95 <= 0.0 {
        return Err(empty(label, "the EMG envelope is flat".into()));
    }
    let threshold = rule.fraction * p95;
    let first = envelope.iter().find(|e| e.1 > threshold);
    let last = envelope.iter().rev().find(|e| e.1 > threshold);
    let (Some(first), Some(last)) = (first, last) else {
        return Err(empty(label, "no envelope above the threshold".into()));
    };
    check(
        Span {
            start_s: first.0 + rule.margin_s,
            end_s: last.0 - rule.margin_s,
        },
        label,
        "envelope rule",
    )
}

/// Envelope points (centre time, RMS) of `samples` over windows of `len`
/// samples every `step` samples.
fn rms_envelope(samples: &[f64], rate_hz: f64, len: usize, step: usize) -> Vec<(f64, f64)> {
    let mut sq = Vec::with_capacity(samples.len() + 1);
    sq.push(0.0);
    let mut acc = 0.0;
    for v in samples {
        acc += v * v;
        sq.push(acc);
    }
    if samples.len() < len {
        return Vec::new();
    }
    (0..=(samples.len() - len) / step)
        .map(|w| {
            let s = w * step;
            let energy =
                sq.get(s + len).copied().unwrap_or(0.0) - sq.get(s).copied().unwrap_or(0.0);
            let rms = (energy.max(0.0) / len as f64).sqrt();
            ((s as f64 + (len as f64 - 1.0) / 2.0) / rate_hz, rms)
        })
        .collect()
}

/// Running median of `x` over `2 h + 1` points (fewer at the ends).
fn running_median(x: &[f64], h: usize) -> Vec<f64> {
    let mut buf = Vec::with_capacity(2 * h + 1);
    (0..x.len())
        .map(|i| {
            buf.clear();
            buf.extend_from_slice(
                x.get(i.saturating_sub(h)..(i + h + 1).min(x.len()))
                    .unwrap_or_default(),
            );
            buf.sort_by(f64::total_cmp);
            buf.get(buf.len() / 2).copied().unwrap_or(f64::NAN)
        })
        .collect()
}

/// Fenwick tree of counts over ranks, for running order statistics.
/// Hand-written: a dozen lines, where an order-statistics crate would add a
/// dependency for one loop.
struct RankCounts {
    tree: Vec<u32>,
}

impl RankCounts {
    fn new(n: usize) -> Self {
        Self {
            tree: vec![0; n + 1],
        }
    }

    fn clear(&mut self) {
        self.tree.iter_mut().for_each(|c| *c = 0);
    }

    fn insert(&mut self, rank: usize) {
        let mut i = rank + 1;
        while let Some(c) = self.tree.get_mut(i) {
            *c += 1;
            i += i & i.wrapping_neg();
        }
    }

    /// The rank of the `k`-th smallest (1-based) value inserted.
    fn kth(&self, mut k: u32) -> usize {
        let n = self.tree.len() - 1;
        let mut pos = 0usize;
        let mut bit = n.next_power_of_two();
        while bit > 0 {
            let next = pos + bit;
            if let Some(&c) = self.tree.get(next).filter(|_| next <= n) {
                if c < k {
                    pos = next;
                    k -= c;
                }
            }
            bit >>= 1;
        }
        pos
    }
}

/// Longest stretch `[a, b]` of `x` inside one run of `active` points in
/// which every value lies within a factor `band` of the stretch's median;
/// `None` when no point is active.
fn longest_in_band(x: &[f64], active: &[bool], band: f64) -> Option<(usize, usize)> {
    let n = x.len();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| x[i].total_cmp(&x[j]).then(i.cmp(&j)));
    let mut rank = vec![0usize; n];
    for (r, &i) in order.iter().enumerate() {
        rank[i] = r;
    }
    let mut counts = RankCounts::new(n);
    let mut best: Option<(usize, usize)> = None;
    let mut a = 0usize;
    while a < n {
        if !active[a] {
            a += 1;
            continue;
        }
        let run_end = (a..n).take_while(|&i| active[i]).last().unwrap_or(a);
        for start in a..=run_end {
            if best.is_some_and(|(s, e)| run_end - start <= e - s) {
                break;
            }
            counts.clear();
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for end in start..=run_end {
                let v = x[end];
                counts.insert(rank[end]);
                lo = lo.min(v);
                hi = hi.max(v);
                let k = (end - start) as u32 / 2 + 1;
                let median = x[order[counts.kth(k)]];
                let inside = lo * band >= median && hi <= median * band;
                if inside && best.is_none_or(|(s, e)| end - start > e - s) {
                    best = Some((start, end));
                }
            }
        }
        a = run_end + 1;
    }
    best
}

/// The hold rule on a filtered EMG signal (module notes).
pub fn by_hold(
    samples: &[f64],
    rate_hz: f64,
    rule: &HoldRule,
    label: &str,
) -> Result<Span, EmgError> {
    let bad = |name: &str, message: String| EmgError::InvalidParameter {
        name: name.into(),
        message,
    };
    let len = (rule.window_s * rate_hz).round();
    if !(len.is_finite() && len >= 1.0) {
        return Err(bad(
            "hold window",
            format!("{} s is shorter than one sample", rule.window_s),
        ));
    }
    if !(rule.step_s.is_finite() && rule.step_s > 0.0) {
        return Err(bad(
            "hold step",
            format!("{} s is not a positive step", rule.step_s),
        ));
    }
    if !(rule.smooth_s.is_finite() && rule.smooth_s >= 0.0) {
        return Err(bad(
            "hold smoothing",
            format!("{} s is not a length", rule.smooth_s),
        ));
    }
    if !(rule.band.is_finite() && rule.band > 1.0) {
        return Err(bad(
            "hold band",
            format!("{} is not a factor above 1", rule.band),
        ));
    }
    if !(rule.active_fraction.is_finite() && (0.0..1.0).contains(&rule.active_fraction)) {
        return Err(bad(
            "hold activity fraction",
            format!("{} is outside [0, 1)", rule.active_fraction),
        ));
    }
    let len = len as usize;
    if samples.len() < len {
        return Err(empty(
            label,
            "the signal is shorter than one envelope window".into(),
        ));
    }
    let mut step = ((rule.step_s * rate_hz).round() as usize).max(1);
    let room = samples.len() - len;
    if room / step + 1 > HOLD_MAX_POINTS {
        step = room.div_ceil(HOLD_MAX_POINTS - 1).max(1);
    }
    let envelope = rms_envelope(samples, rate_hz, len, step);
    let step_s = step as f64 / rate_hz;
    let half = (rule.smooth_s / 2.0 / step_s).round() as usize;
    let raw: Vec<f64> = envelope.iter().map(|e| e.1).collect();
    let smooth = running_median(&raw, half);
    let mut sorted = smooth.clone();
    sorted.sort_by(f64::total_cmp);
    let p95 = sorted
        .get(((sorted.len() as f64 - 1.0) * 0.95).round() as usize)
        .copied()
        .unwrap_or(0.0);
    if !(p95.is_finite() && p95 > 0.0) {
        return Err(empty(label, "the EMG envelope is flat".into()));
    }
    let threshold = rule.active_fraction * p95;
    let active: Vec<bool> = smooth.iter().map(|&v| v > threshold).collect();
    let Some((a, b)) = longest_in_band(&smooth, &active, rule.band) else {
        return Err(empty(
            label,
            "no envelope above the activity threshold".into(),
        ));
    };
    let time = |i: usize| envelope.get(i).map_or(0.0, |e| e.0);
    check(
        Span {
            start_s: time(a) + rule.margin_s,
            end_s: time(b) - rule.margin_s,
        },
        label,
        "hold rule",
    )
}

/// The steady-angle rule on an angle channel.
pub fn by_steady_angle(angle: &Channel, rule: &SteadyAngleRule) -> Result<Span, EmgError> {
    let raw = angle.complete_samples()?;
    let x = filtfilt(
        raw,
        &design_low_pass(rule.lowpass_hz, 2, angle.rate_hz)?,
        &angle.label,
    )?;
    if !x.iter().all(|v| v.is_finite()) {
        return Err(empty(
            &angle.label,
            "the low-passed angle overflows (values near the largest number); check the channel's units".into(),
        ));
    }
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let band = rule.band_fraction * (hi - lo);
    if band.is_nan() || band <= 0.0 {
        return Err(empty(
            &angle.label,
            "the angle does not move; no band can be set".into(),
        ));
    }
    // Longest window with max - min <= band: two pointers with monotonic
    // queues of the indices of the running maximum and minimum.
    let (mut maxq, mut minq) = (VecDeque::new(), VecDeque::new());
    let (mut left, mut best) = (0usize, (0usize, 0usize));
    let at = |i: usize| x.get(i).copied().unwrap_or(f64::NAN);
    for right in 0..x.len() {
        let v = at(right);
        while maxq.back().is_some_and(|&j| at(j) <= v) {
            maxq.pop_back();
        }
        maxq.push_back(right);
        while minq.back().is_some_and(|&j| at(j) >= v) {
            minq.pop_back();
        }
        minq.push_back(right);
        while let (Some(&mx), Some(&mn)) = (maxq.front(), minq.front()) {
            if at(mx) - at(mn) <= band {
                break;
            }
            left += 1;
            if mx < left {
                maxq.pop_front();
            }
            if mn < left {
                minq.pop_front();
            }
        }
        if right - left > best.1 - best.0 {
            best = (left, right);
        }
    }
    check(
        Span {
            start_s: best.0 as f64 / angle.rate_hz + rule.margin_s,
            end_s: best.1 as f64 / angle.rate_hz - rule.margin_s,
        },
        &angle.label,
        "steady-angle rule",
    )
}

fn check(span: Span, label: &str, rule: &str) -> Result<Span, EmgError> {
    if span.end_s > span.start_s {
        Ok(span)
    } else {
        Err(empty(
            label,
            format!(
                "the {rule} leaves no loaded part (start {:.3} s, end {:.3} s)",
                span.start_s, span.end_s
            ),
        ))
    }
}
