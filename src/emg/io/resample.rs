//! Resampling onto another rate or a common time base.
//!
//! Linear interpolation between neighbouring samples, with sample `i` at
//! `t = i / rate`. Linear rather than band-limited (sinc) interpolation
//! because the signals resampled here (torque, force, joint angle) are slow
//! compared with both rates, and because it never overshoots; EMG itself is
//! analysed at its own rate. Times outside a channel's span are not
//! extrapolated: the result stops at the last time both ends cover.

use crate::emg::io::Channel;
use crate::emg::EmgError;

/// Most samples a resampled channel may hold (2^30), so that an absurd
/// rate is an error rather than an allocation failure.
pub const MAX_SAMPLES: usize = 1 << 30;

/// Value of `channel` at time `t_s` by linear interpolation; `None` outside
/// `[0, last sample time]`. A missing neighbour gives NaN.
pub fn sample_at(channel: &Channel, t_s: f64) -> Option<f64> {
    let mut pos = t_s * channel.rate_hz;
    // Rounding of `k / rate` must not push a sample time past the last sample.
    if (pos - pos.round()).abs() < 1e-9 * pos.abs().max(1.0) {
        pos = pos.round();
    }
    if pos.is_nan() || pos < 0.0 {
        return None;
    }
    let i = pos.floor() as usize;
    let frac = pos - i as f64;
    let a = *channel.samples.get(i)?;
    if frac == 0.0 {
        return Some(a);
    }
    let b = *channel.samples.get(i + 1)?;
    Some(a + (b - a) * frac)
}

/// Samples `channel` at `count` times `t0_s + k / rate_hz`. Fails when a time
/// falls outside the channel.
pub fn resample_linear(
    channel: &Channel,
    rate_hz: f64,
    t0_s: f64,
    count: usize,
) -> Result<Vec<f64>, EmgError> {
    check_rate(channel, rate_hz)?;
    if count > MAX_SAMPLES {
        return Err(EmgError::InvalidParameter {
            name: "rate_hz".into(),
            message: format!(
                "resampling to {rate_hz} Hz would need {count} samples (limit {MAX_SAMPLES})"
            ),
        });
    }
    (0..count)
        .map(|k| {
            let t = t0_s + k as f64 / rate_hz;
            sample_at(channel, t).ok_or_else(|| EmgError::Signal {
                channel: channel.label.clone(),
                message: format!(
                    "time {t:.4} s lies outside the channel (0 to {:.4} s)",
                    channel.last_time_s()
                ),
            })
        })
        .collect()
}

/// The most a resampling may multiply a channel's samples by.
const MAX_UPSAMPLING: usize = 1000;
/// A resampled channel may always have this many samples.
const MIN_RESAMPLE_LIMIT: usize = 1 << 16;

/// The channel resampled to `rate_hz` over its own span: samples at
/// `k / rate_hz` for every `k` with `k / rate_hz <= last sample time`.
pub fn resample_to_rate(channel: &Channel, rate_hz: f64) -> Result<Channel, EmgError> {
    check_rate(channel, rate_hz)?;
    if channel.samples.is_empty() {
        return Ok(Channel {
            rate_hz,
            ..channel.clone()
        });
    }
    // A small tolerance keeps the last sample when the spans agree exactly.
    let count = ((channel.last_time_s() * rate_hz + 1e-9).floor() as usize).saturating_add(1);
    // Upsampling is interpolation: beyond MAX_UPSAMPLING times the samples
    // there are (a time column with a wild step makes a rate of 1e-6 Hz)
    // it only fills memory.
    let limit = channel
        .samples
        .len()
        .saturating_mul(MAX_UPSAMPLING)
        .max(MIN_RESAMPLE_LIMIT);
    if count > limit {
        return Err(EmgError::Signal {
            channel: channel.label.clone(),
            message: format!(
                "resampling its {} samples at {} Hz to {rate_hz} Hz would make {count} samples, more than {MAX_UPSAMPLING} times as many",
                channel.samples.len(),
                channel.rate_hz
            ),
        });
    }
    let samples = resample_linear(channel, rate_hz, 0.0, count)?;
    let mut out = Channel::new(channel.label.clone(), rate_hz, samples);
    out.unit = channel.unit.clone();
    Ok(out)
}

/// Several channels on one time base at `rate_hz`, from `t = 0` to the end
/// of the shortest channel.
pub fn align(channels: &[&Channel], rate_hz: f64) -> Result<Vec<Channel>, EmgError> {
    let end = channels
        .iter()
        .map(|c| c.last_time_s())
        .fold(f64::INFINITY, f64::min);
    if !end.is_finite() {
        return Ok(Vec::new());
    }
    let count = ((end * rate_hz + 1e-9).floor() as usize).saturating_add(1);
    channels
        .iter()
        .map(|c| {
            let samples = resample_linear(c, rate_hz, 0.0, count)?;
            let mut out = Channel::new(c.label.clone(), rate_hz, samples);
            out.unit = c.unit.clone();
            Ok(out)
        })
        .collect()
}

fn check_rate(channel: &Channel, rate_hz: f64) -> Result<(), EmgError> {
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(EmgError::InvalidParameter {
            name: "rate_hz".into(),
            message: format!("{rate_hz} is not a positive rate"),
        });
    }
    if !(channel.rate_hz.is_finite() && channel.rate_hz > 0.0) {
        return Err(EmgError::Signal {
            channel: channel.label.clone(),
            message: format!("its rate {} Hz is not positive", channel.rate_hz),
        });
    }
    Ok(())
}
