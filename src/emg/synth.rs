//! Synthetic surface EMG for tests and demos.
//!
//! A motor-unit pool in the spirit of Fuglevand, Winter & Patla (1993):
//! recruitment thresholds spread exponentially (many small units recruited
//! first, few large ones late: the size principle), rate coding from a
//! minimum to a peak discharge rate as excitation rises above each unit's
//! threshold, Gaussian jitter of the inter-spike intervals, and a
//! triphasic motor-unit action potential (MUAP, the second derivative of a
//! Gaussian, i.e. the Hermite-Rodriguez function of order 2) whose
//! amplitude and duration grow with unit size. White Gaussian noise is
//! added at a chosen signal-to-noise ratio.
//!
//! Fatigue is optional: conduction velocity falls linearly over the
//! recording, which stretches every MUAP (the spectrum compresses and the
//! median/mean power frequency falls), and the excitation is raised
//! progressively to stand for the extra units and higher rates a fatigued
//! muscle needs for the same force (RMS rises): the Luttmann "fatigue"
//! pattern.
//!
//! The output is deterministic for a seed: the generator is ChaCha8
//! (`rand_chacha`, whose output stream is fixed by its algorithm) and the
//! draws happen in a fixed order.

use crate::emg::EmgError;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// The motor-unit pool of one muscle.
#[derive(Debug, Clone, PartialEq)]
pub struct MotorUnitPool {
    /// Number of motor units.
    pub unit_count: usize,
    /// Ratio of the largest to the smallest recruitment threshold.
    pub recruitment_range: f64,
    /// Excitation (0..1) at which the last, largest unit is recruited;
    /// above it force grows by rate coding only.
    pub last_recruitment_excitation: f64,
    /// Discharge rate of a unit at its recruitment threshold [Hz].
    pub min_rate_hz: f64,
    /// Discharge rate of every unit at full excitation [Hz].
    pub max_rate_hz: f64,
    /// Coefficient of variation of the inter-spike intervals (jitter).
    pub isi_cv: f64,
    /// Peak amplitude of the smallest unit's MUAP (arbitrary units).
    pub amplitude_smallest: f64,
    /// Ratio of the largest to the smallest MUAP amplitude.
    pub amplitude_range: f64,
    /// Gaussian width parameter of the smallest unit's MUAP [s].
    pub width_smallest_s: f64,
    /// Gaussian width parameter of the largest unit's MUAP [s].
    pub width_largest_s: f64,
}

impl Default for MotorUnitPool {
    /// 120 units, thresholds over a 30-fold range with the last unit
    /// recruited at 70 % excitation, 8-35 Hz, 15 % jitter, 20-fold MUAP
    /// amplitude range and widths 1.8-2.6 ms (median power frequency near
    /// 90 Hz, typical of surface EMG of the limbs).
    fn default() -> Self {
        Self {
            unit_count: 120,
            recruitment_range: 30.0,
            last_recruitment_excitation: 0.7,
            min_rate_hz: 8.0,
            max_rate_hz: 35.0,
            isi_cv: 0.15,
            amplitude_smallest: 1.0,
            amplitude_range: 20.0,
            width_smallest_s: 1.8e-3,
            width_largest_s: 2.6e-3,
        }
    }
}

/// How fatigue changes the signal over the recording.
#[derive(Debug, Clone, PartialEq)]
pub struct FatigueEffect {
    /// Conduction velocity at the end of the recording as a fraction of its
    /// initial value (MUAP durations scale with its inverse).
    pub final_conduction_velocity: f64,
    /// Relative rise of the excitation by the end of the recording (0.5:
    /// 50 % more excitation for the same force).
    pub final_excitation_gain: f64,
}

impl Default for FatigueEffect {
    /// Conduction velocity falls to 70 % and excitation rises by 50 %,
    /// within what sustained isometric contractions show.
    fn default() -> Self {
        Self {
            final_conduction_velocity: 0.7,
            final_excitation_gain: 0.5,
        }
    }
}

/// Parameters of the generator.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthParams {
    /// Sampling rate [Hz].
    pub rate_hz: f64,
    /// Seed of the random generator.
    pub seed: u64,
    /// The motor-unit pool.
    pub pool: MotorUnitPool,
    /// Level of the additive white Gaussian noise.
    pub noise: NoiseLevel,
    /// Optional fatigue over the recording.
    pub fatigue: Option<FatigueEffect>,
}

impl Default for SynthParams {
    /// 1000 Hz, seed 1, the default pool, 30 dB SNR, no fatigue.
    fn default() -> Self {
        Self {
            rate_hz: 1000.0,
            seed: 1,
            pool: MotorUnitPool::default(),
            noise: NoiseLevel::SnrDb(30.0),
            fatigue: None,
        }
    }
}

/// Level of the additive white Gaussian noise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NoiseLevel {
    /// Signal-to-noise ratio [dB]: RMS of the noise-free signal over the
    /// samples where any unit can fire, to the RMS of the noise.
    /// `f64::INFINITY` adds no noise.
    SnrDb(f64),
    /// Absolute noise RMS (units of the signal), e.g. to give several
    /// recordings of one electrode the same noise floor.
    Rms(f64),
}

/// One trapezoidal contraction of an excitation profile.
#[derive(Debug, Clone, PartialEq)]
pub struct Contraction {
    /// Time the excitation starts to rise [s].
    pub start_s: f64,
    /// Time from the start of the rise to the end of the fall [s].
    pub duration_s: f64,
    /// Plateau excitation (0..1).
    pub level: f64,
    /// Duration of the rise and of the fall [s].
    pub ramp_s: f64,
}

/// A synthetic recording.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthEmg {
    /// Sampling rate [Hz].
    pub rate_hz: f64,
    /// EMG samples.
    pub samples: Vec<f64>,
    /// Excitation at each sample before any fatigue gain (0..1).
    pub excitation: Vec<f64>,
    /// True onsets [s]: where the (fatigue-scaled) excitation rises above
    /// the smallest recruitment threshold, i.e. the first unit fires.
    pub onsets_s: Vec<f64>,
    /// True offsets [s]: where it falls below that threshold again.
    pub offsets_s: Vec<f64>,
    /// RMS of the added noise (the requested level, not a measurement).
    pub noise_rms: f64,
}

/// Parameters of a two-contraction MVC recording: rest, contraction, rest,
/// contraction, rest.
#[derive(Debug, Clone, PartialEq)]
pub struct MvcRecording {
    /// Rest before the first contraction [s].
    pub rest_before_s: f64,
    /// Duration of each contraction including its ramps [s].
    pub contraction_s: f64,
    /// Rest between the contractions [s].
    pub rest_between_s: f64,
    /// Rest after the second contraction [s].
    pub rest_after_s: f64,
    /// Plateau excitation.
    pub level: f64,
    /// Rise and fall time of each contraction [s].
    pub ramp_s: f64,
}

impl Default for MvcRecording {
    /// 3 s rest, two 5 s maximal contractions 4 s apart, 3 s rest; each
    /// effort rises to its maximum in 150 ms.
    fn default() -> Self {
        Self {
            rest_before_s: 3.0,
            contraction_s: 5.0,
            rest_between_s: 4.0,
            rest_after_s: 3.0,
            level: 1.0,
            ramp_s: 0.15,
        }
    }
}

/// Which half of each flexion-extension cycle carries the load.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoadedPhase {
    /// The flexion (angle rising) half, e.g. a biceps lifting a weight.
    Flexion,
    /// The extension (angle falling) half, e.g. the back extensors in the
    /// trunk protocol.
    Extension,
}

/// Parameters of a dynamic trial: a pause at the extended angle, then
/// flexion to the flexed angle and extension back at constant angular
/// velocity, repeated.
#[derive(Debug, Clone, PartialEq)]
pub struct DynamicTrial {
    /// Number of flexion-extension cycles.
    pub cycles: usize,
    /// Extended (start) angle [deg].
    pub angle_min_deg: f64,
    /// Flexed angle [deg].
    pub angle_max_deg: f64,
    /// Angular speed during motion [deg/s].
    pub angular_velocity_deg_s: f64,
    /// Pause at the extended angle before each cycle [s].
    pub pause_s: f64,
    /// Rest after the last cycle [s].
    pub rest_after_s: f64,
    /// Half of the cycle that carries the load.
    pub loaded_phase: LoadedPhase,
    /// Excitation during the loaded half.
    pub loaded_level: f64,
    /// Excitation outside the loaded half (0: silent).
    pub unloaded_level: f64,
    /// Time by which the EMG burst precedes the start of the loaded half [s].
    pub emg_lead_s: f64,
    /// Rise and fall time of each burst [s].
    pub ramp_s: f64,
}

impl Default for DynamicTrial {
    /// The elbow protocol: 35-145 deg at 60 deg/s, 10 cycles with 1.5 s
    /// pauses, biceps loaded in flexion at 40 %, burst 50 ms before motion.
    fn default() -> Self {
        Self {
            cycles: 10,
            angle_min_deg: 35.0,
            angle_max_deg: 145.0,
            angular_velocity_deg_s: 60.0,
            pause_s: 1.5,
            rest_after_s: 1.5,
            loaded_phase: LoadedPhase::Flexion,
            loaded_level: 0.4,
            unloaded_level: 0.0,
            emg_lead_s: 0.05,
            ramp_s: 0.05,
        }
    }
}

/// A synthetic dynamic trial.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthDynamic {
    /// The EMG channel with its true burst onsets.
    pub emg: SynthEmg,
    /// Joint angle at each EMG sample [deg].
    pub angle_deg: Vec<f64>,
    /// True motion onsets (start of each flexion) [s].
    pub motion_onsets_s: Vec<f64>,
}

/// Excitation (per sample at `rate_hz`) of a sequence of trapezoidal
/// contractions over `duration_s`; overlapping contractions take the larger.
pub fn excitation_profile(
    duration_s: f64,
    rate_hz: f64,
    contractions: &[Contraction],
) -> Result<Vec<f64>, EmgError> {
    positive("rate_hz", rate_hz)?;
    positive("duration_s", duration_s)?;
    for c in contractions {
        non_negative("contraction start_s", c.start_s)?;
        positive("contraction duration_s", c.duration_s)?;
        non_negative("contraction level", c.level)?;
        non_negative("contraction ramp_s", c.ramp_s)?;
        if 2.0 * c.ramp_s > c.duration_s {
            return Err(invalid(
                "contraction ramp_s",
                format!(
                    "two ramps of {} s exceed the duration {} s",
                    c.ramp_s, c.duration_s
                ),
            ));
        }
    }
    let samples = (duration_s * rate_hz).round();
    if samples > crate::emg::io::MAX_SAMPLES as f64 {
        return Err(invalid(
            "duration_s",
            format!(
                "{duration_s} s at {rate_hz} Hz is {samples:.0} samples, more than {}",
                crate::emg::io::MAX_SAMPLES
            ),
        ));
    }
    let n = samples as usize;
    Ok((0..n)
        .map(|i| {
            let t = i as f64 / rate_hz;
            contractions
                .iter()
                .map(|c| trapezoid(t - c.start_s, c))
                .fold(0.0, f64::max)
        })
        .collect())
}

/// EMG driven by `excitation` (one value per sample, 0..1; values above 1
/// saturate).
pub fn synthesize(params: &SynthParams, excitation: &[f64]) -> Result<SynthEmg, EmgError> {
    let pool = &params.pool;
    validate(params)?;
    if let Some(i) = excitation.iter().position(|e| !e.is_finite() || *e < 0.0) {
        return Err(invalid(
            "excitation",
            format!(
                "sample {i} is {}, expected a finite value >= 0",
                excitation[i]
            ),
        ));
    }
    let rate_hz = params.rate_hz;
    let n = excitation.len();
    let duration_s = n as f64 / rate_hz;
    let progress = |t: f64| {
        if duration_s > 0.0 {
            t / duration_s
        } else {
            0.0
        }
    };
    let (cv_final, gain_final) = match &params.fatigue {
        Some(f) => (f.final_conduction_velocity, f.final_excitation_gain),
        None => (1.0, 0.0),
    };
    let drive: Vec<f64> = excitation
        .iter()
        .enumerate()
        .map(|(i, e)| e * (1.0 + gain_final * progress(i as f64 / rate_hz)))
        .collect();
    let width_scale = |t: f64| 1.0 / (1.0 - (1.0 - cv_final) * progress(t));

    let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
    let mut clean = vec![0.0; n];
    let units = pool.unit_count;
    let smallest_threshold = threshold(pool, 0);
    for u in 0..units {
        let size = size_fraction(pool, u);
        let thr = threshold(pool, u);
        let amplitude = pool.amplitude_smallest * pool.amplitude_range.powf(size);
        let width_s = pool.width_smallest_s + (pool.width_largest_s - pool.width_smallest_s) * size;
        let mut next_spike_s: Option<f64> = None;
        for (i, &d) in drive.iter().enumerate() {
            let t = i as f64 / rate_hz;
            if d < thr {
                next_spike_s = None;
                continue;
            }
            // A unit fires its first spike when it is recruited.
            let mut spike = next_spike_s.unwrap_or(t);
            while spike < t + 1.0 / rate_hz {
                add_muap(
                    &mut clean,
                    rate_hz,
                    spike,
                    amplitude,
                    width_s * width_scale(spike),
                );
                let rate = discharge_rate(pool, d, thr);
                let jitter: f64 = rng.sample(StandardNormal);
                // Clamped so that a large jitter draw cannot reverse time.
                let isi = (1.0 + pool.isi_cv * jitter).max(0.2) / rate;
                spike += isi;
            }
            next_spike_s = Some(spike);
        }
    }

    let active: Vec<f64> = clean
        .iter()
        .zip(&drive)
        .filter(|(_, d)| **d >= smallest_threshold)
        .map(|(x, _)| *x)
        .collect();
    let reference_rms = if active.is_empty() {
        pool.amplitude_smallest
    } else {
        (active.iter().map(|x| x * x).sum::<f64>() / active.len() as f64).sqrt()
    };
    let noise_rms = match params.noise {
        NoiseLevel::SnrDb(db) if db.is_infinite() => 0.0,
        NoiseLevel::SnrDb(db) => reference_rms / 10f64.powf(db / 20.0),
        NoiseLevel::Rms(rms) => rms,
    };
    let samples = clean
        .into_iter()
        .map(|x| {
            let z: f64 = rng.sample(StandardNormal);
            x + noise_rms * z
        })
        .collect();
    let (onsets_s, offsets_s) = crossings(&drive, smallest_threshold, rate_hz);
    Ok(SynthEmg {
        rate_hz,
        samples,
        excitation: excitation.to_vec(),
        onsets_s,
        offsets_s,
        noise_rms,
    })
}

/// A two-contraction MVC recording (rest, contraction, rest, contraction,
/// rest), e.g. for calibrating the onset threshold multiplier.
pub fn mvc_recording(params: &SynthParams, mvc: &MvcRecording) -> Result<SynthEmg, EmgError> {
    non_negative("rest_before_s", mvc.rest_before_s)?;
    non_negative("rest_between_s", mvc.rest_between_s)?;
    non_negative("rest_after_s", mvc.rest_after_s)?;
    let first = mvc.rest_before_s;
    let second = first + mvc.contraction_s + mvc.rest_between_s;
    let duration_s = second + mvc.contraction_s + mvc.rest_after_s;
    let contractions = [first, second].map(|start_s| Contraction {
        start_s,
        duration_s: mvc.contraction_s,
        level: mvc.level,
        ramp_s: mvc.ramp_s,
    });
    let excitation = excitation_profile(duration_s, params.rate_hz, &contractions)?;
    synthesize(params, &excitation)
}

/// A dynamic trial: the angle channel and an EMG channel that bursts in the
/// loaded half of each cycle.
pub fn dynamic_trial(params: &SynthParams, trial: &DynamicTrial) -> Result<SynthDynamic, EmgError> {
    positive("rate_hz", params.rate_hz)?;
    positive("angular_velocity_deg_s", trial.angular_velocity_deg_s)?;
    non_negative("pause_s", trial.pause_s)?;
    non_negative("rest_after_s", trial.rest_after_s)?;
    non_negative("emg_lead_s", trial.emg_lead_s)?;
    non_negative("loaded_level", trial.loaded_level)?;
    non_negative("unloaded_level", trial.unloaded_level)?;
    if trial.cycles == 0 {
        return Err(invalid("cycles", "at least one cycle is needed".into()));
    }
    let range_deg = trial.angle_max_deg - trial.angle_min_deg;
    positive("angle_max_deg - angle_min_deg", range_deg)?;
    let half_s = range_deg / trial.angular_velocity_deg_s;
    if trial.emg_lead_s > trial.pause_s {
        return Err(invalid(
            "emg_lead_s",
            format!(
                "the lead {} s exceeds the pause {} s",
                trial.emg_lead_s, trial.pause_s
            ),
        ));
    }
    let period_s = trial.pause_s + 2.0 * half_s;
    let duration_s = trial.cycles as f64 * period_s + trial.rest_after_s;
    let motion_onsets_s: Vec<f64> = (0..trial.cycles)
        .map(|c| c as f64 * period_s + trial.pause_s)
        .collect();
    let burst_starts = motion_onsets_s.iter().map(|m| match trial.loaded_phase {
        LoadedPhase::Flexion => m - trial.emg_lead_s,
        LoadedPhase::Extension => m + half_s - trial.emg_lead_s,
    });
    let burst_s = half_s + trial.emg_lead_s;
    let mut contractions: Vec<Contraction> = burst_starts
        .map(|start_s| Contraction {
            start_s,
            duration_s: burst_s,
            level: trial.loaded_level,
            ramp_s: trial.ramp_s.min(burst_s / 2.0),
        })
        .collect();
    if trial.unloaded_level > 0.0 {
        contractions.push(Contraction {
            start_s: 0.0,
            duration_s,
            level: trial.unloaded_level,
            ramp_s: 0.0,
        });
    }
    let excitation = excitation_profile(duration_s, params.rate_hz, &contractions)?;
    let emg = synthesize(params, &excitation)?;
    let angle_deg = (0..excitation.len())
        .map(|i| {
            let t = i as f64 / params.rate_hz;
            let in_cycle = t - (t / period_s).floor() * period_s - trial.pause_s;
            let cycle = (t / period_s).floor() as usize;
            if cycle >= trial.cycles || in_cycle <= 0.0 {
                trial.angle_min_deg
            } else if in_cycle < half_s {
                trial.angle_min_deg + trial.angular_velocity_deg_s * in_cycle
            } else {
                trial.angle_max_deg - trial.angular_velocity_deg_s * (in_cycle - half_s).min(half_s)
            }
        })
        .collect();
    Ok(SynthDynamic {
        emg,
        angle_deg,
        motion_onsets_s,
    })
}

/// Recruitment threshold of unit `u` (0 = smallest): exponential in the
/// unit index, from `last / range` to `last`.
fn threshold(pool: &MotorUnitPool, u: usize) -> f64 {
    pool.last_recruitment_excitation * pool.recruitment_range.powf(size_fraction(pool, u) - 1.0)
}

/// Position of unit `u` in the pool, 0 (smallest) to 1 (largest); a
/// single unit counts as the smallest.
fn size_fraction(pool: &MotorUnitPool, u: usize) -> f64 {
    if pool.unit_count > 1 {
        u as f64 / (pool.unit_count - 1) as f64
    } else {
        0.0
    }
}

/// Linear rate coding from `min_rate_hz` at threshold to `max_rate_hz` at
/// full excitation.
fn discharge_rate(pool: &MotorUnitPool, drive: f64, thr: f64) -> f64 {
    let span = (1.0 - thr).max(1e-9);
    let fraction = ((drive.min(1.0) - thr) / span).clamp(0.0, 1.0);
    pool.min_rate_hz + (pool.max_rate_hz - pool.min_rate_hz) * fraction
}

/// Adds `A (1 - u^2) exp(-u^2 / 2)`, `u = (t - at_s) / width_s`, over
/// `|u| <= 5` (beyond, the shape is below 4e-5 of its peak).
fn add_muap(out: &mut [f64], rate_hz: f64, at_s: f64, amplitude: f64, width_s: f64) {
    let first = ((at_s - 5.0 * width_s) * rate_hz).ceil().max(0.0) as usize;
    let last = ((at_s + 5.0 * width_s) * rate_hz).floor();
    if last < 0.0 {
        return;
    }
    let last = (last as usize).min(out.len().saturating_sub(1));
    for (i, value) in out.iter_mut().enumerate().take(last + 1).skip(first) {
        let u = (i as f64 / rate_hz - at_s) / width_s;
        let u2 = u * u;
        *value += amplitude * (1.0 - u2) * (-0.5 * u2).exp();
    }
}

fn trapezoid(t: f64, c: &Contraction) -> f64 {
    if t < 0.0 || t > c.duration_s {
        return 0.0;
    }
    let from_end = c.duration_s - t;
    if c.ramp_s <= 0.0 {
        return c.level;
    }
    c.level * (t / c.ramp_s).min(from_end / c.ramp_s).min(1.0)
}

/// Upward and downward crossings of `level`, in seconds.
fn crossings(drive: &[f64], level: f64, rate_hz: f64) -> (Vec<f64>, Vec<f64>) {
    let mut onsets = Vec::new();
    let mut offsets = Vec::new();
    let mut above = false;
    for (i, d) in drive.iter().enumerate() {
        let now = *d >= level;
        if now && !above {
            onsets.push(i as f64 / rate_hz);
        } else if !now && above {
            offsets.push(i as f64 / rate_hz);
        }
        above = now;
    }
    (onsets, offsets)
}

fn validate(params: &SynthParams) -> Result<(), EmgError> {
    let pool = &params.pool;
    positive("rate_hz", params.rate_hz)?;
    if pool.unit_count == 0 {
        return Err(invalid(
            "unit_count",
            "the pool needs at least one unit".into(),
        ));
    }
    let unit_interval = |v: f64| v > 0.0 && v <= 1.0;
    check(
        "recruitment_range",
        pool.recruitment_range,
        |v| v >= 1.0,
        ">= 1",
    )?;
    let last = pool.last_recruitment_excitation;
    check(
        "last_recruitment_excitation",
        last,
        unit_interval,
        "in (0, 1]",
    )?;
    positive("min_rate_hz", pool.min_rate_hz)?;
    let min_rate = pool.min_rate_hz;
    check(
        "max_rate_hz",
        pool.max_rate_hz,
        |v| v >= min_rate,
        ">= min_rate_hz",
    )?;
    // A unit firing faster than the signal is sampled cannot be drawn, and
    // spike times would stop advancing.
    let rate_hz = params.rate_hz;
    check(
        "max_rate_hz",
        pool.max_rate_hz,
        |v| v <= rate_hz,
        "<= the sampling rate",
    )?;
    non_negative("isi_cv", pool.isi_cv)?;
    positive("amplitude_smallest", pool.amplitude_smallest)?;
    check(
        "amplitude_range",
        pool.amplitude_range,
        |v| v >= 1.0,
        ">= 1",
    )?;
    positive("width_smallest_s", pool.width_smallest_s)?;
    positive("width_largest_s", pool.width_largest_s)?;
    match params.noise {
        NoiseLevel::SnrDb(db) if db.is_nan() || db == f64::NEG_INFINITY => {
            return Err(invalid(
                "noise (SNR)",
                format!("must be a number of dB, got {db}"),
            ));
        }
        NoiseLevel::Rms(rms) => non_negative("noise (RMS)", rms)?,
        NoiseLevel::SnrDb(_) => {}
    }
    if let Some(f) = &params.fatigue {
        let cv = f.final_conduction_velocity;
        check("final_conduction_velocity", cv, unit_interval, "in (0, 1]")?;
        non_negative("final_excitation_gain", f.final_excitation_gain)?;
    }
    Ok(())
}

fn invalid(name: &str, message: String) -> EmgError {
    EmgError::InvalidParameter {
        name: name.to_string(),
        message,
    }
}

fn check(name: &str, value: f64, ok: impl Fn(f64) -> bool, expected: &str) -> Result<(), EmgError> {
    if value.is_finite() && ok(value) {
        Ok(())
    } else {
        Err(invalid(
            name,
            format!("must be finite and {expected}, got {value}"),
        ))
    }
}

fn positive(name: &str, value: f64) -> Result<(), EmgError> {
    check(name, value, |v| v > 0.0, "> 0")
}

fn non_negative(name: &str, value: f64) -> Result<(), EmgError> {
    check(name, value, |v| v >= 0.0, ">= 0")
}
