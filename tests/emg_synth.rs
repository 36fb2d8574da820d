//! The synthetic EMG generator: determinism, size principle, fatigue
//! signature, MVC and dynamic trials.

use myofatigue::emg::linear_regression;
use myofatigue::emg::synth::{
    dynamic_trial, excitation_profile, mvc_recording, synthesize, Contraction, DynamicTrial,
    FatigueEffect, LoadedPhase, MvcRecording, NoiseLevel, SynthParams,
};
use myofatigue::emg::EmgError;
use myofatigue::emg::{classify, ClassifyParams, LuttmannClass};
use myofatigue::emg::{window_series, WindowParams};

fn constant_excitation(level: f64, duration_s: f64, rate_hz: f64) -> Vec<f64> {
    vec![level; (duration_s * rate_hz) as usize]
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

/// The same seed gives bit-identical samples; another seed gives a
/// different signal (they differ in more than 90 % of the samples).
#[test]
fn generator_is_deterministic_for_a_seed_and_differs_across_seeds() {
    let e = constant_excitation(0.3, 2.0, 1000.0);
    let p = SynthParams::default();
    let a = synthesize(&p, &e).unwrap();
    let b = synthesize(&p, &e).unwrap();
    assert_eq!(a.samples, b.samples);
    let c = synthesize(&SynthParams { seed: 2, ..p }, &e).unwrap();
    let differing = a
        .samples
        .iter()
        .zip(&c.samples)
        .filter(|(x, y)| x != y)
        .count();
    assert!(differing > a.samples.len() * 9 / 10, "{differing}");
}

/// Rate coding and recruitment: the RMS grows monotonically with excitation
/// (10, 30, 60, 100 %), and 100 % gives at least 3 times the RMS of 10 %.
#[test]
fn rms_grows_with_excitation() {
    let p = SynthParams {
        noise: NoiseLevel::SnrDb(f64::INFINITY),
        ..SynthParams::default()
    };
    let levels = [0.1, 0.3, 0.6, 1.0];
    let r: Vec<f64> = levels
        .iter()
        .map(|&l| {
            rms(&synthesize(&p, &constant_excitation(l, 3.0, 1000.0))
                .unwrap()
                .samples)
        })
        .collect();
    assert!(r.windows(2).all(|w| w[1] > w[0]), "{r:?}");
    assert!(r[3] > 3.0 * r[0], "{r:?}");
}

/// The noise is white Gaussian at the requested SNR relative to the
/// noise-free signal over the active part (between the true onset and
/// offset): with 20 dB its RMS is 1/10 of the clean active RMS (within 3 %;
/// the noise draws follow the spike draws, so the noise-free run with the
/// same seed has the same spikes), and the rest before the first discharge is pure noise.
#[test]
fn noise_is_added_at_the_requested_snr() {
    let rate = 1000.0;
    let e = excitation_profile(
        6.0,
        rate,
        &[Contraction {
            start_s: 2.0,
            duration_s: 2.0,
            level: 0.5,
            ramp_s: 0.2,
        }],
    )
    .unwrap();
    let noisy = synthesize(
        &SynthParams {
            noise: NoiseLevel::SnrDb(20.0),
            ..SynthParams::default()
        },
        &e,
    )
    .unwrap();
    let clean = synthesize(
        &SynthParams {
            noise: NoiseLevel::SnrDb(f64::INFINITY),
            ..SynthParams::default()
        },
        &e,
    )
    .unwrap();
    let noise: Vec<f64> = noisy
        .samples
        .iter()
        .zip(&clean.samples)
        .map(|(a, b)| a - b)
        .collect();
    let (on, off) = (
        (clean.onsets_s[0] * rate) as usize,
        (clean.offsets_s[0] * rate) as usize,
    );
    let ratio = rms(&noise) / rms(&clean.samples[on..off]);
    assert!((ratio - 0.1).abs() < 0.003, "{ratio}");
    // A MUAP spans 5 widths (< 15 ms) on each side of its discharge.
    assert!(clean.samples[..on - 15].iter().all(|x| *x == 0.0));
}

/// The median power frequency of an unfatigued contraction lies in the
/// surface-EMG range (50-150 Hz).
#[test]
fn median_frequency_lies_in_the_surface_emg_range() {
    let e = constant_excitation(0.5, 4.0, 1000.0);
    let s = synthesize(&SynthParams::default(), &e).unwrap();
    let w = window_series(
        &s.samples,
        1000.0,
        0.0,
        &WindowParams {
            length_s: 0.5,
            overlap: 0.0,
            ..WindowParams::default()
        },
    )
    .unwrap();
    let mpf = w.median_frequency_hz.iter().sum::<f64>() / w.len() as f64;
    println!("unfatigued MPF at 50 % excitation: {mpf:.1} Hz");
    assert!((50.0..150.0).contains(&mpf), "{mpf}");
}

/// The fatigue option gives the Luttmann fatigue signature on a 60 s
/// constant-excitation contraction: MPF (1 s windows) falls, RMS rises,
/// both regression slopes significant (p < 0.001), and EMG-A's classifier
/// says "fatigue". The MPF of the last 5 s is 20-40 % below the first 5 s
/// (conduction velocity falls to 70 %, so the spectrum compresses by ~30 %).
#[test]
fn fatigue_run_has_falling_mpf_and_rising_rms_and_is_classified_as_fatigue() {
    let rate = 1000.0;
    let p = SynthParams {
        fatigue: Some(FatigueEffect::default()),
        ..SynthParams::default()
    };
    let s = synthesize(&p, &constant_excitation(0.4, 60.0, rate)).unwrap();
    let w = window_series(
        &s.samples,
        rate,
        0.0,
        &WindowParams {
            length_s: 1.0,
            overlap: 0.0,
            ..WindowParams::default()
        },
    )
    .unwrap();
    let rms_fit = linear_regression(&w.time_s, &w.rms, "RMS").unwrap();
    let mpf_fit = linear_regression(&w.time_s, &w.median_frequency_hz, "MPF").unwrap();
    assert!(
        rms_fit.slope > 0.0 && rms_fit.slope_p_value < 1e-3,
        "{rms_fit:?}"
    );
    assert!(
        mpf_fit.slope < 0.0 && mpf_fit.slope_p_value < 1e-3,
        "{mpf_fit:?}"
    );
    let head = w.median_frequency_hz[..5].iter().sum::<f64>() / 5.0;
    let tail = w.median_frequency_hz[w.len() - 5..].iter().sum::<f64>() / 5.0;
    let drop = 1.0 - tail / head;
    println!(
        "fatigue run: MPF {head:.1} -> {tail:.1} Hz ({:.1} %), slope {:.3} Hz/s; RMS slope {:.4}/s",
        100.0 * drop,
        mpf_fit.slope,
        rms_fit.slope
    );
    assert!((0.2..0.4).contains(&drop), "MPF {head} -> {tail}");
    let c = classify(&rms_fit, &mpf_fit, &ClassifyParams::default());
    assert_eq!(c.class, LuttmannClass::Fatigue);
}

/// Without the fatigue option the same contraction shows no MPF trend
/// worth the name: |slope| below 0.1 Hz/s (the fatigued run falls by about
/// 0.5 Hz/s).
#[test]
fn unfatigued_run_keeps_its_median_frequency() {
    let rate = 1000.0;
    let s = synthesize(
        &SynthParams::default(),
        &constant_excitation(0.4, 60.0, rate),
    )
    .unwrap();
    let w = window_series(
        &s.samples,
        rate,
        0.0,
        &WindowParams {
            length_s: 1.0,
            overlap: 0.0,
            ..WindowParams::default()
        },
    )
    .unwrap();
    let mpf_fit = linear_regression(&w.time_s, &w.median_frequency_hz, "MPF").unwrap();
    assert!(mpf_fit.slope.abs() < 0.1, "{mpf_fit:?}");
}

/// The MVC recording holds two contractions at the requested times: true
/// onsets at 3 s and 12 s plus the time the ramp needs to pass the first
/// threshold (< 20 ms), and the recording lasts 3 + 5 + 4 + 5 + 3 = 20 s.
#[test]
fn mvc_recording_has_two_contractions_at_the_given_times() {
    let p = SynthParams::default();
    let m = mvc_recording(&p, &MvcRecording::default()).unwrap();
    assert_eq!(m.samples.len(), 20_000);
    assert_eq!(m.onsets_s.len(), 2);
    assert_eq!(m.offsets_s.len(), 2);
    assert!(
        m.onsets_s[0] >= 3.0 && m.onsets_s[0] < 3.02,
        "{:?}",
        m.onsets_s
    );
    assert!(
        m.onsets_s[1] >= 12.0 && m.onsets_s[1] < 12.02,
        "{:?}",
        m.onsets_s
    );
    assert!(
        m.offsets_s[0] > 7.98 && m.offsets_s[0] <= 8.0,
        "{:?}",
        m.offsets_s
    );
}

/// The dynamic trial's angle runs between 35 and 145 deg at 60 deg/s; each
/// EMG burst starts 50 ms before its flexion and the burst's plateau lies
/// inside the flexion half; the EMG is silent in extension (RMS there is
/// below 1/5 of the flexion RMS).
#[test]
fn dynamic_trial_bursts_in_the_loaded_phase() {
    let rate = 1000.0;
    let trial = DynamicTrial::default();
    let d = dynamic_trial(&SynthParams::default(), &trial).unwrap();
    assert_eq!(d.angle_deg.len(), d.emg.samples.len());
    let max = d.angle_deg.iter().cloned().fold(f64::MIN, f64::max);
    let min = d.angle_deg.iter().cloned().fold(f64::MAX, f64::min);
    assert!(
        (max - 145.0).abs() < 0.1 && (min - 35.0).abs() < 1e-9,
        "{min} {max}"
    );
    let half_s = 110.0 / 60.0;
    let mid = ((d.motion_onsets_s[0] + half_s / 2.0) * rate) as usize;
    let slope = (d.angle_deg[mid + 10] - d.angle_deg[mid - 10]) / (20.0 / rate);
    assert!((slope - 60.0).abs() < 1e-6, "{slope}");
    assert_eq!(d.motion_onsets_s.len(), trial.cycles);
    assert_eq!(d.emg.onsets_s.len(), trial.cycles);
    for (m, o) in d.motion_onsets_s.iter().zip(&d.emg.onsets_s) {
        assert!((m - o - 0.05).abs() < 0.01, "motion {m} emg {o}");
    }
    let at = |t: f64| (t * rate) as usize;
    let m0 = d.motion_onsets_s[0];
    let flexion = rms(&d.emg.samples[at(m0 + 0.2)..at(m0 + half_s - 0.2)]);
    let extension = rms(&d.emg.samples[at(m0 + half_s + 0.2)..at(m0 + 2.0 * half_s - 0.2)]);
    assert!(extension < flexion / 5.0, "{flexion} {extension}");
}

/// With the load in extension the bursts follow the reversal instead.
#[test]
fn dynamic_trial_can_load_the_extension_phase() {
    let trial = DynamicTrial {
        loaded_phase: LoadedPhase::Extension,
        cycles: 3,
        ..DynamicTrial::default()
    };
    let d = dynamic_trial(&SynthParams::default(), &trial).unwrap();
    let half_s = 110.0 / 60.0;
    for (m, o) in d.motion_onsets_s.iter().zip(&d.emg.onsets_s) {
        assert!((m + half_s - 0.05 - o).abs() < 0.01, "motion {m} emg {o}");
    }
}

/// Bad parameters are typed errors naming the parameter, not panics.
#[test]
fn invalid_parameters_are_reported_by_name() {
    let mut p = SynthParams::default();
    p.pool.max_rate_hz = 5.0;
    let err = synthesize(&p, &[0.5; 10]).unwrap_err();
    assert!(matches!(err, EmgError::InvalidParameter { ref name, .. } if name == "max_rate_hz"));
    let err = synthesize(&SynthParams::default(), &[0.5, f64::NAN]).unwrap_err();
    assert!(err.to_string().contains("sample 1"), "{err}");
}
