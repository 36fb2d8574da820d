//! Offset removal and zero-phase filtering (SCIENCE.md 4, steps 1-2).
//!
//! Design: Butterworth filters come from `sci-rs` (a port of SciPy's
//! `butter`: analog prototype, frequency pre-warping, bilinear transform,
//! second-order sections), so `order` means what it means in SciPy: the
//! order of the low-pass prototype. A band-pass of order N has 2N poles
//! (N sections). Notches follow SciPy's `iirnotch` (second order, quality
//! factor Q), written here because no crate at hand designs them.
//!
//! Zero phase: every filter runs forward and backward (`sosfiltfilt`),
//! which cancels the phase and squares the magnitude: the -3 dB cut-offs of
//! the design are -6 dB cut-offs of the result, and the effective order
//! doubles. Edges are padded as SciPy does by default: an odd extension
//! (point reflection about the end sample) of `3 * (2 * sections + 1)`
//! samples, with the section states started at their steady state for the
//! first padded sample, so the ends do not ring.

use sci_rs::signal::filter::design::{
    butter_dyn, DigitalFilter, FilterBandType, FilterOutputType, Sos,
};
use sci_rs::signal::filter::sosfilt_zi_dyn;
use serde::Serialize;

use crate::emg::sections::{run_pass, Section};
use crate::emg::EmgError;

/// Highest Butterworth order accepted (higher orders gain little for EMG and
/// lose numerical accuracy).
pub const MAX_ORDER: usize = 10;
/// Lowest band edge or cut-off, as a fraction of Nyquist, a filter is
/// designed for (sci-rs refuses a normalised frequency that rounds to 0).
pub const MIN_FRACTION_OF_NYQUIST: f64 = 1e-6;
/// Most notch sections (fundamental and harmonics) one chain may hold:
/// 60 Hz up to 450 Hz is 7; a fundamental typed in the wrong unit would
/// otherwise build millions.
pub const MAX_NOTCH_HARMONICS: usize = 100;

/// Band-pass design.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BandPass {
    /// Lower -3 dB edge of the design (single pass) in Hz.
    pub low_hz: f64,
    /// Upper -3 dB edge of the design (single pass) in Hz.
    pub high_hz: f64,
    /// Order of the Butterworth prototype (SciPy's `N`); 1..=10.
    pub order: usize,
}

impl Default for BandPass {
    /// The study's band, 20-450 Hz, order 4 (8 poles, 16 after filtfilt).
    fn default() -> Self {
        Self {
            low_hz: 20.0,
            high_hz: 450.0,
            order: 4,
        }
    }
}

/// Notch filters at a power-line frequency and its harmonics.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Notch {
    /// Fundamental in Hz (50 or 60).
    pub base_hz: f64,
    /// Quality factor: centre frequency over -3 dB bandwidth (SciPy's `Q`).
    pub q: f64,
    /// Highest frequency to notch; `None` = up to the band-pass upper edge
    /// (or just below Nyquist without a band-pass). Harmonics at or above
    /// Nyquist are skipped.
    pub max_hz: Option<f64>,
}

impl Default for Notch {
    fn default() -> Self {
        Self {
            base_hz: 60.0,
            q: 30.0,
            max_hz: None,
        }
    }
}

/// Filtering of one channel: step 2 of the pipeline.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FilterParams {
    /// Band-pass; `None` = no band-pass.
    pub band_pass: Option<BandPass>,
    /// Power-line notches; `None` = none.
    pub notch: Option<Notch>,
}

impl Default for FilterParams {
    /// The study's choice: 20-450 Hz band-pass, order 4, no notch.
    fn default() -> Self {
        Self {
            band_pass: Some(BandPass::default()),
            notch: None,
        }
    }
}

/// Subtracts the mean (step 1). NaN samples make the mean NaN, so callers
/// pass complete signals.
pub fn remove_offset(samples: &mut [f64]) {
    if samples.is_empty() {
        return;
    }
    let mean = samples.iter().sum::<f64>() / samples.len() as f64;
    for x in samples.iter_mut() {
        *x -= mean;
    }
}

/// Second-order sections of a Butterworth band-pass; refuses a band that
/// is empty, starts at or below 0 Hz or reaches Nyquist.
pub fn design_band_pass(band: &BandPass, rate_hz: f64) -> Result<Vec<Sos<f64>>, EmgError> {
    check_order(band.order)?;
    let nyquist_hz = rate_hz / 2.0;
    let refuse = |message: &str| EmgError::BandAboveNyquist {
        low_hz: band.low_hz,
        high_hz: band.high_hz,
        rate_hz,
        nyquist_hz,
        message: message.into(),
    };
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(refuse("the sampling rate must be positive"));
    }
    if !(band.low_hz.is_finite() && band.high_hz.is_finite()) || band.low_hz <= 0.0 {
        return Err(refuse("the lower edge must be above 0 Hz"));
    }
    if band.low_hz < MIN_FRACTION_OF_NYQUIST * nyquist_hz {
        return Err(refuse(
            "the lower edge must be at least a millionth of Nyquist: the filter cannot be designed so close to 0 Hz",
        ));
    }
    if band.low_hz >= band.high_hz {
        return Err(refuse("the lower edge must be below the upper edge"));
    }
    if band.high_hz >= nyquist_hz {
        return Err(refuse(
            "the upper edge must lie below Nyquist (half the sampling rate); lower it or record at a higher rate",
        ));
    }
    butterworth(
        band.order,
        vec![band.low_hz, band.high_hz],
        FilterBandType::Bandpass,
        rate_hz,
    )
}

/// Second-order sections of a Butterworth low-pass at `cutoff_hz`.
pub fn design_low_pass(
    cutoff_hz: f64,
    order: usize,
    rate_hz: f64,
) -> Result<Vec<Sos<f64>>, EmgError> {
    check_order(order)?;
    if !(rate_hz.is_finite()
        && cutoff_hz.is_finite()
        && cutoff_hz >= MIN_FRACTION_OF_NYQUIST * rate_hz / 2.0
        && cutoff_hz < rate_hz / 2.0)
    {
        return Err(EmgError::BandAboveNyquist {
            low_hz: 0.0,
            high_hz: cutoff_hz,
            rate_hz,
            nyquist_hz: rate_hz / 2.0,
            message: "a low-pass cut-off must lie between a millionth of Nyquist and Nyquist, at a finite sampling rate".into(),
        });
    }
    butterworth(order, vec![cutoff_hz], FilterBandType::Lowpass, rate_hz)
}

fn butterworth(
    order: usize,
    wn: Vec<f64>,
    kind: FilterBandType,
    rate_hz: f64,
) -> Result<Vec<Sos<f64>>, EmgError> {
    // Inputs are validated above: sci-rs asserts on the ones refused there.
    match butter_dyn(
        order,
        wn,
        Some(kind),
        Some(false),
        Some(FilterOutputType::Sos),
        Some(rate_hz),
    ) {
        DigitalFilter::Sos(s) => Ok(s.sos),
        _ => Err(EmgError::InvalidParameter {
            name: "filter".into(),
            message: "the filter design returned no second-order sections".into(),
        }),
    }
}

fn check_order(order: usize) -> Result<(), EmgError> {
    if (1..=MAX_ORDER).contains(&order) {
        Ok(())
    } else {
        Err(EmgError::InvalidParameter {
            name: "order".into(),
            message: format!("Butterworth order {order} is outside 1..={MAX_ORDER}"),
        })
    }
}

/// One notch section (SciPy `iirnotch`): zeros on the unit circle at
/// `f0_hz`, poles just inside, -3 dB bandwidth `f0_hz / q`.
pub fn design_notch_section(f0_hz: f64, q: f64, rate_hz: f64) -> Result<Sos<f64>, EmgError> {
    if !(q.is_finite() && q > 0.0) {
        return Err(EmgError::InvalidParameter {
            name: "notch q".into(),
            message: format!("{q} is not a positive quality factor"),
        });
    }
    if !(f0_hz > 0.0 && f0_hz < rate_hz / 2.0) {
        return Err(EmgError::BandAboveNyquist {
            low_hz: f0_hz,
            high_hz: f0_hz,
            rate_hz,
            nyquist_hz: rate_hz / 2.0,
            message: "a notch frequency must lie between 0 Hz and Nyquist".into(),
        });
    }
    let w0 = 2.0 * std::f64::consts::PI * f0_hz / rate_hz;
    let bw = w0 / q;
    let gain = 1.0 / (1.0 + (bw / 2.0).tan());
    let c = w0.cos();
    Ok(Sos::new(
        [gain, -2.0 * gain * c, gain],
        [1.0, -2.0 * gain * c, 2.0 * gain - 1.0],
    ))
}

/// Notch sections at `base_hz, 2 base_hz, ...` up to `max_hz` (inclusive) and below Nyquist.
pub fn design_notches(
    notch: &Notch,
    upper_hz: f64,
    rate_hz: f64,
) -> Result<Vec<Sos<f64>>, EmgError> {
    if !(notch.base_hz.is_finite() && notch.base_hz > 0.0) {
        return Err(EmgError::InvalidParameter {
            name: "notch".into(),
            message: format!("{} Hz is not a positive frequency", notch.base_hz),
        });
    }
    let nyquist = rate_hz / 2.0;
    let limit = notch.max_hz.unwrap_or(upper_hz).min(nyquist);
    if notch.base_hz >= nyquist {
        return Err(EmgError::BandAboveNyquist {
            low_hz: notch.base_hz,
            high_hz: notch.base_hz,
            rate_hz,
            nyquist_hz: nyquist,
            message: "the notch frequency must lie below Nyquist".into(),
        });
    }
    let harmonics = (limit / notch.base_hz).floor();
    if harmonics > MAX_NOTCH_HARMONICS as f64 {
        return Err(EmgError::InvalidParameter {
            name: "notch".into(),
            message: format!(
                "{} Hz up to {limit} Hz is {harmonics:.0} harmonics, more than {MAX_NOTCH_HARMONICS}: give the power-line frequency (50 or 60 Hz) or a lower upper limit",
                notch.base_hz
            ),
        });
    }
    let mut sections = Vec::new();
    let mut k = 1.0;
    while k * notch.base_hz <= limit && k * notch.base_hz < nyquist {
        sections.push(design_notch_section(k * notch.base_hz, notch.q, rate_hz)?);
        k += 1.0;
    }
    Ok(sections)
}

/// All sections of a filter chain at `rate_hz`.
pub fn design(params: &FilterParams, rate_hz: f64) -> Result<Vec<Sos<f64>>, EmgError> {
    let mut sections = match &params.band_pass {
        Some(b) => design_band_pass(b, rate_hz)?,
        None => Vec::new(),
    };
    if let Some(n) = &params.notch {
        let upper = params
            .band_pass
            .as_ref()
            .map_or(rate_hz / 2.0, |b| b.high_hz);
        sections.extend(design_notches(n, upper, rate_hz)?);
    }
    Ok(sections)
}

/// Samples forward-backward filtering needs beyond its edge padding.
pub fn min_len_for(sections: &[Sos<f64>]) -> usize {
    3 * (2 * sections.len() + 1) + 1
}

/// Forward-backward filtering through `sections` (SciPy `sosfiltfilt`).
/// `channel` names the signal in errors.
pub fn filtfilt(
    samples: &[f64],
    sections: &[Sos<f64>],
    channel: &str,
) -> Result<Vec<f64>, EmgError> {
    filtfilt_centred(samples, 0.0, sections, channel)
}

/// [`filtfilt`] of `samples[i] - mean` (steps 1 and 2 at once, without a
/// copy of the centred signal: the same values, so the same bits as
/// [`remove_offset`] then [`filtfilt`]; a mean of 0 leaves every sample as
/// it is).
pub fn filtfilt_centred(
    samples: &[f64],
    mean: f64,
    sections: &[Sos<f64>],
    channel: &str,
) -> Result<Vec<f64>, EmgError> {
    if sections.is_empty() {
        return Ok(samples.iter().map(|x| x - mean).collect());
    }
    let needed = min_len_for(sections);
    if samples.len() < needed {
        return Err(EmgError::Signal {
            channel: channel.to_string(),
            message: format!(
                "{} samples are too few to filter forward-backward ({needed} needed for the edge padding)",
                samples.len()
            ),
        });
    }
    sosfiltfilt(samples, mean, sections).ok_or_else(|| EmgError::Signal {
        channel: channel.to_string(),
        message: "missing or non-finite samples cannot be filtered".into(),
    })
}

/// Forward-backward filtering through `sections` as SciPy's `sosfiltfilt`
/// (and `sci-rs`'s `sosfiltfilt_dyn`) does it: odd extension of
/// `3 * ntaps` samples at both ends, section states started at their step
/// response's steady state ([`sosfilt_zi_dyn`]) scaled by the first sample
/// of each pass, the same operations in the same order, so the same bits
/// (to rounding, 1e-12 of the largest output, past the cuts of a signal
/// long enough to be filtered in segments: [`crate::emg::sections`]).
///
/// Written here rather than called from `sci-rs` for speed: its version
/// copies the signal six times (through `nalgebra` matrices) and keeps the
/// section states in memory; this one filters one buffer in place, with
/// the loops of [`crate::emg::sections`]. The signal filtered is
/// `samples[i] - mean`; `samples` holds more than `3 * ntaps` samples
/// (checked by the caller). `None` when a centred sample is not finite
/// (found while the signal is copied).
fn sosfiltfilt(samples: &[f64], mean: f64, sections: &[Sos<f64>]) -> Option<Vec<f64>> {
    let (Some(&first), Some(&last)) = (samples.first(), samples.last()) else {
        return Some(Vec::new());
    };
    let (first, last) = (first - mean, last - mean);
    let at = |i: usize, or: f64| samples.get(i).map_or(or, |x| x - mean);
    let bzeros = sections.iter().filter(|s| s.b[2] == 0.0).count();
    let azeros = sections.iter().filter(|s| s.a[2] == 0.0).count();
    let ntaps = 2 * sections.len() + 1 - bzeros.min(azeros);
    let edge = (3 * ntaps).min(samples.len() - 1);
    let len = samples.len();
    let mut ext = Vec::with_capacity(len + 2 * edge);
    ext.extend((0..edge).map(|i| 2.0 * first - at(edge - i, first)));
    let mut finite = true;
    ext.extend(samples.iter().map(|x| {
        let v = x - mean;
        finite &= v.is_finite();
        v
    }));
    if !finite {
        return None;
    }
    ext.extend((0..edge).map(|k| 2.0 * last - at(len - 2 - k, last)));

    let mut steady = sections.to_vec();
    sosfilt_zi_dyn::<_, _, Sos<f64>>(steady.iter_mut());
    let start = |scale: f64| -> Vec<Section> {
        steady
            .iter()
            .map(|s| Section {
                b: s.b,
                a1: s.a[1],
                a2: s.a[2],
                z0: s.zi0 * scale,
                z1: s.zi1 * scale,
            })
            .collect()
    };
    let forward = start(ext.first().copied().unwrap_or(0.0));
    run_pass(&forward, &mut ext, false);
    let backward = start(ext.last().copied().unwrap_or(0.0));
    // The backward pass's first `edge` outputs (the right padding) are
    // dropped, and so is everything below `edge`: filter down to `edge`.
    run_pass(&backward, ext.get_mut(edge..).unwrap_or_default(), true);
    ext.copy_within(edge..edge + len, 0);
    ext.truncate(len);
    Some(ext)
}

/// Steps 1 and 2 on one signal: its mean subtracted (as [`remove_offset`]
/// does), then filtered (as [`apply`] does), in one copy of the signal.
pub fn apply_centred(
    samples: &[f64],
    rate_hz: f64,
    params: &FilterParams,
    channel: &str,
) -> Result<Vec<f64>, EmgError> {
    let sections = design(params, rate_hz)?;
    let mean = if samples.is_empty() {
        0.0
    } else {
        samples.iter().sum::<f64>() / samples.len() as f64
    };
    filtfilt_centred(samples, mean, &sections, channel)
}

/// Step 2 on one signal.
pub fn apply(
    samples: &[f64],
    rate_hz: f64,
    params: &FilterParams,
    channel: &str,
) -> Result<Vec<f64>, EmgError> {
    let sections = design(params, rate_hz)?;
    filtfilt(samples, &sections, channel)
}

/// Magnitude of one pass through `sections` at `f_hz` (|H(e^{jw})|).
pub fn magnitude(sections: &[Sos<f64>], f_hz: f64, rate_hz: f64) -> f64 {
    let w = 2.0 * std::f64::consts::PI * f_hz / rate_hz;
    let (c1, s1, c2, s2) = (w.cos(), w.sin(), (2.0 * w).cos(), (2.0 * w).sin());
    sections
        .iter()
        .map(|s| {
            let eval = |k: &[f64; 3]| {
                let re = k[0] + k[1] * c1 + k[2] * c2;
                let im = -(k[1] * s1 + k[2] * s2);
                (re * re + im * im).sqrt()
            };
            eval(&s.b) / eval(&s.a)
        })
        .product()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Our forward-backward filtering gives `sci-rs`'s `sosfiltfilt_dyn`
    /// (so SciPy's) to the bit: band-passes of every order (chains of 1 to
    /// 10 sections, in registers, in lanes and not), with notches, and a
    /// low-pass, on noise with an offset and on signals just long enough
    /// for the edge padding; within 1e-12 of the largest output on signals
    /// long enough to be cut in segments (filtered on two threads, each
    /// after a warm-up from rest); and the mean subtracted on the way gives
    /// what `remove_offset` then `filtfilt` give.
    #[test]
    fn emg_filtfilt_matches_sci_rs_to_the_bit() {
        // Long signals are cut in segments filtered in parallel: on a pool of two.
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        pool.install(filtfilt_matches_sci_rs);
    }

    fn filtfilt_matches_sci_rs() {
        let mut s: u64 = 0x2545_f491_4f6c_dd1d;
        let mut noise = |n: usize| -> Vec<f64> {
            (0..n)
                .map(|i| {
                    s ^= s << 13;
                    s ^= s >> 7;
                    s ^= s << 17;
                    (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5 + 3.0 + (i as f64 * 0.01).sin()
                })
                .collect()
        };
        let rate = 2000.0;
        let mut chains = Vec::new();
        for order in 1..=MAX_ORDER {
            let band = BandPass {
                low_hz: 20.0,
                high_hz: 450.0,
                order,
            };
            chains.push(design_band_pass(&band, rate).unwrap());
        }
        let with_notches = FilterParams {
            band_pass: Some(BandPass::default()),
            notch: Some(Notch::default()),
        };
        chains.push(design(&with_notches, rate).unwrap());
        chains.push(design_low_pass(6.0, 2, rate).unwrap());
        chains.push(vec![design_notch_section(50.0, 30.0, rate).unwrap()]);
        let x = noise(3000);
        let mut centred = x.clone();
        remove_offset(&mut centred);
        let sections = &chains[3];
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        let fused = filtfilt_centred(&x, mean, sections, "test").unwrap();
        let apart = filtfilt(&centred, sections, "test").unwrap();
        assert_eq!(
            fused.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            apart.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        );
        for sections in &chains {
            let segmented = 3 * crate::emg::sections::SEGMENT_LEN + 123;
            for len in [
                min_len_for(sections),
                min_len_for(sections) + 7,
                5000,
                segmented,
            ] {
                let x = noise(len);
                let ours = filtfilt(&x, sections, "test").unwrap();
                let theirs = sci_rs::signal::filter::sosfiltfilt_dyn(x.iter(), sections);
                assert_eq!(ours.len(), theirs.len());
                if len == segmented {
                    // After each cut the warm-up's state differs from the
                    // single pass's by rounding, which the recursion keeps
                    // at its own rounding level (measured: at most 1.8e-13
                    // of the largest output, on the 6 Hz low-pass).
                    let scale = theirs.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                    let worst = ours
                        .iter()
                        .zip(&theirs)
                        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                    assert!(
                        worst <= 1e-12 * scale,
                        "{} sections, {len} samples: {worst:e} of {scale:e}",
                        sections.len()
                    );
                    continue;
                }
                for (i, (a, b)) in ours.iter().zip(&theirs).enumerate() {
                    assert_eq!(
                        a.to_bits(),
                        b.to_bits(),
                        "{} sections, {len} samples, sample {i}",
                        sections.len()
                    );
                }
            }
        }
    }

    /// A long signal filters to the same bits on one thread and on two:
    /// segments are cut by length, not by the threads at hand.
    #[test]
    fn emg_filtfilt_same_bits_on_any_number_of_threads() {
        let rate = 2000.0;
        let x: Vec<f64> = (0..5 * crate::emg::sections::SEGMENT_LEN + 17)
            .map(|i| {
                let t = i as f64 / rate;
                (2.0 * std::f64::consts::PI * 80.0 * t).sin() + (i as f64 * 0.37).sin() * 0.3
            })
            .collect();
        let sections = design(&FilterParams::default(), rate).unwrap();
        let on = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let y = pool.install(|| filtfilt(&x, &sections, "test").unwrap());
            y.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        };
        let one = on(1);
        assert_eq!(one, on(2));
        assert_eq!(one, on(3));
    }
}
