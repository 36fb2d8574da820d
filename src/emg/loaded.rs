//! The loaded part of a trial (SCIENCE.md 4, step 3).
//!
//! Torque rule (the study's): the torque is resampled to the EMG rate; with
//! `max` its largest value and `threshold = 0.8 max`, the part starts at the
//! first sample above the threshold plus 0.5 s and ends at the last torque
//! peak above the threshold (a sample not smaller than both neighbours; the
//! last sample counts when not smaller than the one before) minus 0.5 s.
//!
//! Envelope rule, for trials without torque: the EMG (after offset removal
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
    /// The torque rule when a torque channel is given, else the envelope rule.
    Auto,
    /// The whole recording.
    Whole,
    /// A fixed time range.
    Range(Span),
    /// The torque rule (needs a torque channel).
    Torque(TorqueRule),
    /// The envelope rule.
    Envelope(EnvelopeRule),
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
