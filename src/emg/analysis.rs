//! The EMG pipeline of SCIENCE.md 4, steps 1-10, end to end.
//!
//! Order of work on the EMG channel: (1) the mean is subtracted over the
//! whole recording; (2) band-pass and notches run over the whole recording
//! (so the cut edges of the loaded part carry no filter transients); (3) the
//! loaded part is chosen ([`LoadedPart`]); (4) windows over it give RMS,
//! median and mean power frequency; (5, 6) with MVC trials, the RMS is
//! normalised to percent MVC, and with torque divided by the window's mean
//! torque; (7) regressions against time; (8) with an angle channel, cycles;
//! (9) Luttmann class; (10) the relative RMS slope for fitting `a`.
//!
//! MVC trials go through steps 1, 2 and 4 with the same parameters.

use serde::Serialize;

use crate::emg::classify::{classify, Classification, ClassifyParams};
use crate::emg::cycles::{analyze_cycles, find_phases, CycleAnalysis, CycleParams};
use crate::emg::filter::{self, FilterParams};
use crate::emg::fit_rate::relative_slope_pct_per_s;
use crate::emg::io::{resample_to_rate, Channel};
use crate::emg::loaded::{
    by_envelope, by_hold, by_steady_angle, by_torque, HoldRule, LoadedPart, Span, TorqueRule,
};
use crate::emg::mvc::{self, MvcParams, MvcTorque};
use crate::emg::regression::{linear_regression, LinearFit};
use crate::emg::windows::{window_series, WindowParams, WindowSeries};
use crate::emg::EmgError;

/// Every choice of the pipeline. `Default` is the study's.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AnalysisParams {
    /// Step 2: band-pass 20-450 Hz, order 4, no notch.
    pub filter: FilterParams,
    /// Step 3: torque rule with torque, else the hold rule.
    pub loaded_part: LoadedPart,
    /// Step 4: 0.1 s windows, no overlap.
    pub windows: WindowParams,
    /// Step 5: median of 5 RMS peaks; two 5 s torque plateaus.
    pub mvc: MvcParams,
    /// Step 8: cycle detection.
    pub cycles: CycleParams,
    /// Split cycles when an angle channel is given (off when the angle only
    /// serves the steady-angle rule of an isometric hold).
    pub split_cycles: bool,
    /// Step 9: both slopes significant at alpha = 0.05 (sign only on request).
    pub classify: ClassifyParams,
    /// Fill missing EMG samples by linear interpolation instead of refusing them.
    pub fill_missing: bool,
}

impl Default for AnalysisParams {
    fn default() -> Self {
        Self {
            filter: FilterParams::default(),
            loaded_part: LoadedPart::Auto,
            windows: WindowParams::default(),
            mvc: MvcParams::default(),
            cycles: CycleParams::default(),
            split_cycles: true,
            classify: ClassifyParams::default(),
            fill_missing: false,
        }
    }
}

/// The signals of one trial.
#[derive(Debug, Clone, Copy)]
pub struct AnalysisInput<'a> {
    /// Raw EMG.
    pub emg: &'a Channel,
    /// Torque or force of the same trial, any rate.
    pub torque: Option<&'a Channel>,
    /// Joint angle of the same trial, any rate (dynamic trials).
    pub angle: Option<&'a Channel>,
    /// Raw EMG of the MVC trials (same muscle).
    pub mvc_emg: &'a [&'a Channel],
    /// Torque of the MVC trials.
    pub mvc_torque: &'a [&'a Channel],
}

impl<'a> AnalysisInput<'a> {
    /// EMG only.
    pub fn emg(emg: &'a Channel) -> Self {
        Self {
            emg,
            torque: None,
            angle: None,
            mvc_emg: &[],
            mvc_torque: &[],
        }
    }
}

/// Which rule chose the analysed part.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum PartRule {
    /// The whole recording.
    Whole,
    /// A given time range.
    Range,
    /// The torque rule.
    Torque,
    /// The envelope threshold rule.
    Envelope,
    /// The hold rule (the steady part of a hold, from the EMG envelope).
    Hold,
    /// The steady-angle rule.
    SteadyAngle,
}

/// Everything the pipeline computes for one trial.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Analysis {
    /// EMG channel label.
    pub channel: String,
    /// EMG rate in Hz.
    pub rate_hz: f64,
    /// Analysed part.
    pub span: Span,
    /// How it was chosen.
    pub part_rule: PartRule,
    /// Window measures (RMS in the units of the recording).
    pub series: WindowSeries,
    /// MVC RMS reference, when MVC trials were given.
    pub mvc_reference: Option<f64>,
    /// MVC torque and its plateaus, when MVC torque was given.
    pub mvc_torque: Option<MvcTorque>,
    /// RMS in percent MVC per window.
    pub normalised_rms_pct: Option<Vec<f64>>,
    /// Mean torque per window.
    pub window_torque: Option<Vec<f64>>,
    /// RMS divided by the window's mean torque (NaN where it is not positive).
    pub force_normalised_rms: Option<Vec<f64>>,
    /// Regression of the RMS against time: of the normalised RMS (% MVC per
    /// s) when MVC trials were given, else of the raw RMS (units per s).
    pub rms_fit: LinearFit,
    /// Whether `rms_fit` is of the normalised RMS.
    pub rms_fit_normalised: bool,
    /// RMS slope relative to the fitted RMS at the start, % per s (m of E9).
    pub rms_slope_relative_pct_per_s: f64,
    /// Regression of the median power frequency against time, Hz per s.
    pub mpf_fit: LinearFit,
    /// Regression of the mean power frequency against time, Hz per s.
    pub mean_frequency_fit: LinearFit,
    /// Luttmann class from `rms_fit` and `mpf_fit`.
    pub classification: Classification,
    /// Cycles, when an angle channel was given.
    pub cycles: Option<CycleAnalysis>,
}

/// Steps 1 and 2 on one channel: offset removal and filtering.
pub fn preprocess(channel: &Channel, params: &AnalysisParams) -> Result<Vec<f64>, EmgError> {
    // One copy of the signal: the filtered one (a filled copy first only
    // when samples are missing and are to be filled).
    let filled;
    let samples = if params.fill_missing && channel.missing > 0 {
        let mut ch = channel.clone();
        ch.fill_missing_linear()?;
        filled = ch.samples;
        filled.as_slice()
    } else {
        channel.complete_samples()?
    };
    filter::apply_centred(samples, channel.rate_hz, &params.filter, &channel.label)
}

/// The analysed part under `params.loaded_part`.
pub fn choose_part(
    filtered: &[f64],
    emg: &Channel,
    torque: Option<&Channel>,
    angle: Option<&Channel>,
    part: &LoadedPart,
) -> Result<(Span, PartRule), EmgError> {
    let whole = Span {
        start_s: 0.0,
        end_s: filtered.len() as f64 / emg.rate_hz,
    };
    match (part, torque) {
        (LoadedPart::Whole, _) => Ok((whole, PartRule::Whole)),
        (LoadedPart::Range(r), _) => {
            if !(r.start_s >= 0.0 && r.end_s > r.start_s && r.start_s < whole.end_s) {
                return Err(EmgError::InvalidParameter {
                    name: "time range".into(),
                    message: format!(
                        "{} to {} s is not a range within the recording (0 to {:.3} s)",
                        r.start_s, r.end_s, whole.end_s
                    ),
                });
            }
            Ok((
                Span {
                    start_s: r.start_s,
                    end_s: r.end_s.min(whole.end_s),
                },
                PartRule::Range,
            ))
        }
        (LoadedPart::Torque(rule), Some(t)) => {
            Ok((by_torque(t, emg.rate_hz, rule)?, PartRule::Torque))
        }
        (LoadedPart::Torque(_), None) => Err(EmgError::InvalidParameter {
            name: "loaded part".into(),
            message: "the torque rule needs a torque channel".into(),
        }),
        (LoadedPart::Auto, Some(t)) => Ok((
            by_torque(t, emg.rate_hz, &TorqueRule::default())?,
            PartRule::Torque,
        )),
        (LoadedPart::Envelope(rule), _) => Ok((
            by_envelope(filtered, emg.rate_hz, rule, &emg.label)?,
            PartRule::Envelope,
        )),
        (LoadedPart::SteadyAngle(rule), _) => match angle {
            Some(a) => Ok((by_steady_angle(a, rule)?, PartRule::SteadyAngle)),
            None => Err(EmgError::InvalidParameter {
                name: "loaded part".into(),
                message: "the steady-angle rule needs an angle channel".into(),
            }),
        },
        (LoadedPart::Hold(rule), _) => Ok((
            by_hold(filtered, emg.rate_hz, rule, &emg.label)?,
            PartRule::Hold,
        )),
        (LoadedPart::Auto, None) => Ok((
            by_hold(filtered, emg.rate_hz, &HoldRule::default(), &emg.label)?,
            PartRule::Hold,
        )),
    }
}

/// Runs steps 1-10 on one trial.
pub fn analyze(input: &AnalysisInput, params: &AnalysisParams) -> Result<Analysis, EmgError> {
    let emg = input.emg;
    let rate = emg.rate_hz;
    let filtered = preprocess(emg, params)?;
    let (span, part_rule) = choose_part(
        &filtered,
        emg,
        input.torque,
        input.angle,
        &params.loaded_part,
    )?;
    let first = ((span.start_s * rate).ceil().max(0.0) as usize).min(filtered.len());
    let last = ((span.end_s * rate).floor().max(0.0) as usize).min(filtered.len());
    let part = filtered.get(first..last.max(first)).unwrap_or_default();
    let series = window_series(part, rate, first as f64 / rate, &params.windows)?;
    if series.len() < 3 {
        return Err(EmgError::TooFewPoints {
            what: format!(
                "windows in the analysed part {:.3}-{:.3} s of {}",
                span.start_s, span.end_s, emg.label
            ),
            needed: 3,
            got: series.len(),
        });
    }

    let mvc_reference = if input.mvc_emg.is_empty() {
        None
    } else {
        let mut all = Vec::new();
        for m in input.mvc_emg {
            let x = preprocess(m, params)?;
            all.push(window_series(&x, m.rate_hz, 0.0, &params.windows)?.rms);
        }
        let refs: Vec<&[f64]> = all.iter().map(Vec::as_slice).collect();
        Some(mvc::rms_reference(&refs, params.mvc.peaks)?)
    };
    let mvc_torque = if input.mvc_torque.is_empty() {
        None
    } else {
        Some(mvc::mvc_torque(input.mvc_torque, &params.mvc)?)
    };
    let normalised_rms_pct = mvc_reference.map(|r| mvc::normalise(&series.rms, r));

    let window_torque = match input.torque {
        Some(t) => Some(window_means(&resample_to_rate(t, rate)?, first, &series)?),
        None => None,
    };
    let force_normalised_rms = window_torque
        .as_ref()
        .map(|f| mvc::force_normalise(&series.rms, f));

    let (rms_values, rms_fit_normalised) = match &normalised_rms_pct {
        Some(n) => (n.as_slice(), true),
        None => (series.rms.as_slice(), false),
    };
    let rms_fit = linear_regression(&series.time_s, rms_values, &format!("RMS of {}", emg.label))?;
    let mpf_fit = linear_regression(
        &series.time_s,
        &series.median_frequency_hz,
        &format!("median power frequency of {}", emg.label),
    )?;
    let mean_frequency_fit = linear_regression(
        &series.time_s,
        &series.mean_frequency_hz,
        &format!("mean power frequency of {}", emg.label),
    )?;
    let t0 = series.time_s.first().copied().unwrap_or(span.start_s);
    let rms_slope_relative_pct_per_s = relative_slope_pct_per_s(&rms_fit, t0).unwrap_or(f64::NAN);
    let classification = classify(&rms_fit, &mpf_fit, &params.classify);

    let cycles = match input.angle.filter(|_| params.split_cycles) {
        Some(angle) => {
            let phases = find_phases(angle, &params.cycles)?;
            Some(analyze_cycles(&series, rms_values, &phases)?)
        }
        None => None,
    };

    Ok(Analysis {
        channel: emg.label.clone(),
        rate_hz: rate,
        span,
        part_rule,
        series,
        mvc_reference,
        mvc_torque,
        normalised_rms_pct,
        window_torque,
        force_normalised_rms,
        rms_fit,
        rms_fit_normalised,
        rms_slope_relative_pct_per_s,
        mpf_fit,
        mean_frequency_fit,
        classification,
        cycles,
    })
}

/// Mean of `signal` (at the EMG rate) over each window of `series`, whose
/// first window starts at sample `offset`.
fn window_means(
    signal: &Channel,
    offset: usize,
    series: &WindowSeries,
) -> Result<Vec<f64>, EmgError> {
    let x = signal.complete_samples()?;
    (0..series.len())
        .map(|w| {
            let s = offset + w * series.step;
            x.get(s..s + series.window_len)
                .map(|win| win.iter().sum::<f64>() / win.len() as f64)
                .ok_or_else(|| EmgError::Signal {
                    channel: signal.label.clone(),
                    message: format!(
                        "ends at {:.3} s, before the EMG window at {:.3} s",
                        signal.last_time_s(),
                        series.time_s.get(w).copied().unwrap_or(0.0)
                    ),
                })
        })
        .collect()
}
