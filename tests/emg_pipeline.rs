//! EMG pipeline: loaded-part rules, MVC, cycles and the whole chain, on
//! synthetic signals and real recordings.

use std::f64::consts::PI;
use std::path::Path;

use myofatigue::emg::filter::Notch;
use myofatigue::emg::io::{read_recording, Channel, ReadOptions, ShortColumns};
use myofatigue::emg::LuttmannClass;
use myofatigue::emg::{analyze, AnalysisInput, AnalysisParams, PartRule};
use myofatigue::emg::{analyze_cycles, find_phases, CycleParams, FlexionDirection, PhaseKind};
use myofatigue::emg::{
    by_envelope, by_steady_angle, by_torque, EnvelopeRule, LoadedPart, Span, SteadyAngleRule,
    TorqueRule,
};
use myofatigue::emg::{mvc_torque, rms_reference, MvcParams};
use myofatigue::emg::{window_series, WindowParams};

const DATA: &str = "../shared/data";

struct Rng(u64);
impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn gauss(&mut self) -> f64 {
        let u = self.uniform().max(1e-300);
        let v = self.uniform();
        (-2.0 * u.ln()).sqrt() * (2.0 * PI * v).cos()
    }
}

/// Torque rule on a synthetic 300 Hz trace (rest, a ramp from 2 to 3 s to
/// 100 with a 1 Hz ripple of +-2 until 20 s, then a linear fall): max 102,
/// threshold 81.6, first crossing 2.816 s, last peak above it at 20 s, so the
/// part is 3.316-19.5 s (to 2 ms after resampling to 1000 Hz).
#[test]
fn torque_rule_cuts_a_synthetic_torque_trace() {
    let rate = 300.0;
    let torque: Vec<f64> = (0..=(30.0 * rate) as usize)
        .map(|i| {
            let t = i as f64 / rate;
            if t < 2.0 {
                0.0
            } else if t < 3.0 {
                100.0 * (t - 2.0)
            } else if t <= 20.0 {
                100.0 + 2.0 * (2.0 * PI * t).sin()
            } else {
                (100.0 - 20.0 * (t - 20.0)).max(0.0)
            }
        })
        .collect();
    let ch = Channel::new("torque", rate, torque);
    let span = by_torque(&ch, 1000.0, &TorqueRule::default()).unwrap();
    assert!((span.start_s - 3.316).abs() < 0.002, "{span:?}");
    assert!((span.end_s - 19.5).abs() < 0.002, "{span:?}");
    let flat = Channel::new("torque", rate, vec![0.0; 100]);
    assert!(by_torque(&flat, 1000.0, &TorqueRule::default()).is_err());
}

/// Envelope rule: noise ten times louder from 5 to 15 s; the part starts
/// and ends within 0.15 s of 5 + 0.375 s and 15 - 0.375 s (the half-window
/// reach of a 0.5 s envelope at the 0.25 crossing fraction, plus the 0.5 s
/// margin, minus a quarter window).
#[test]
fn envelope_rule_finds_a_burst_without_torque() {
    let mut rng = Rng(3);
    let x: Vec<f64> = (0..20_000)
        .map(|i| {
            let t = i as f64 / 1000.0;
            rng.gauss() * if (5.0..15.0).contains(&t) { 10.0 } else { 1.0 }
        })
        .collect();
    let span = by_envelope(&x, 1000.0, &EnvelopeRule::default(), "emg").unwrap();
    assert!((span.start_s - 5.375).abs() < 0.15, "{span:?}");
    assert!((span.end_s - 14.625).abs() < 0.15, "{span:?}");
}

/// Steady-angle rule: an angle that rises 0-100 over 0-5 s, drifts to 104
/// until 25 s and falls at 20 per s. The band is 15 % of the range 104, i.e.
/// 15.6, so the longest stretch inside it runs from 88.4 on the way up
/// (4.42 s) to 88.4 on the way down (25.78 s); less the 0.5 s margins the
/// part is 4.92-25.28 s (within 0.1 s, the reach of the 1 Hz low-pass).
#[test]
fn steady_angle_rule_finds_the_hold() {
    let rate = 50.0;
    let angle: Vec<f64> = (0..(30.0 * rate) as usize)
        .map(|i| {
            let t = i as f64 / rate;
            if t < 5.0 {
                100.0 * t / 5.0
            } else if t < 25.0 {
                100.0 + 0.2 * (t - 5.0)
            } else {
                104.0 - 20.0 * (t - 25.0)
            }
        })
        .collect();
    let span = by_steady_angle(
        &Channel::new("angle", rate, angle),
        &SteadyAngleRule::default(),
    )
    .unwrap();
    assert!((span.start_s - 4.92).abs() < 0.1, "{span:?}");
    assert!((span.end_s - 25.28).abs() < 0.1, "{span:?}");
}

/// MVC reference: the median of the five highest RMS peaks over all trials;
/// MVC torque: the mean over the two best non-overlapping 5 s plateaus.
#[test]
fn mvc_reference_and_torque_follow_their_rules() {
    let a = [1.0, 5.0, 1.0, 9.0, 1.0, 3.0, 1.0];
    let b = [2.0, 7.0, 2.0, 8.0, 2.0, 4.0, 6.0];
    // Peaks: 5, 9, 3 and 7, 8, 6 (last window above its neighbour) -> top five 9 8 7 6 5.
    assert_eq!(rms_reference(&[&a, &b], 5).unwrap(), 7.0);
    assert!(rms_reference(&[&a], 5).is_err());
    let rate = 100.0;
    let trace: Vec<f64> = (0..3000)
        .map(|i| {
            let t = i as f64 / rate;
            if (2.0..7.0).contains(&t) {
                100.0
            } else if (12.0..17.0).contains(&t) {
                90.0
            } else {
                10.0
            }
        })
        .collect();
    let ch = Channel::new("torque", rate, trace);
    let m = mvc_torque(&[&ch], &MvcParams::default()).unwrap();
    assert!((m.torque - 95.0).abs() < 1e-9, "{m:?}");
    assert!(
        (m.plateaus[0].start_s - 2.0).abs() < 1e-9 && (m.plateaus[1].start_s - 12.0).abs() < 1e-9
    );
}

/// Cycles from a 0.5 Hz angle over 20 s (minima at even seconds): the
/// complete flexion-extension cycles start at 2, 4, ..., 16 s (8 cycles),
/// and EMG twice as strong in flexion shows a flexion/extension RMS ratio of 2 (within 5 %).
#[test]
fn cycles_split_by_the_angle_compare_phases() {
    let angle_rate = 50.0;
    let angle: Vec<f64> = (0..=(20.0 * angle_rate) as usize)
        .map(|i| -(2.0 * PI * 0.5 * i as f64 / angle_rate).cos() * 60.0 + 90.0)
        .collect();
    let angle = Channel::new("angle", angle_rate, angle);
    let phases = find_phases(&angle, &CycleParams::default()).unwrap();
    let mut rng = Rng(11);
    let emg: Vec<f64> = (0..20_000)
        .map(|i| {
            let t = i as f64 / 1000.0;
            let flexing = (2.0 * PI * 0.5 * t).sin() > 0.0;
            rng.gauss() * if flexing { 2.0 } else { 1.0 }
        })
        .collect();
    let series = window_series(&emg, 1000.0, 0.0, &WindowParams::default()).unwrap();
    let c = analyze_cycles(&series, &series.rms, &phases).unwrap();
    assert_eq!(c.cycles.len(), 8, "{phases:?}");
    assert!((c.cycles[0].flexion.phase.start_s - 2.0).abs() < 0.05);
    assert_eq!(c.cycles[0].flexion.phase.kind, PhaseKind::Flexion);
    let ratio = c
        .cycles
        .iter()
        .map(|x| x.flexion.mean_rms / x.extension.mean_rms)
        .sum::<f64>()
        / 8.0;
    assert!((ratio - 2.0).abs() < 0.1, "ratio {ratio}");
    assert!(c.flexion_trends.is_some());
    let reversed = CycleParams {
        flexion: FlexionDirection::AngleDecreases,
        ..CycleParams::default()
    };
    let p2 = find_phases(&angle, &reversed).unwrap();
    assert_eq!(p2[1].kind, PhaseKind::Extension);
}

/// The pipeline on a synthetic fatiguing contraction (noise band-shaped by
/// the filter, amplitude rising 0.5 %/s and a spectrum sliding down) finds
/// RMS up, MPF down and classifies it as fatigue (the relative RMS slope
/// is printed: the band-pass trims part of the sliding spectrum, so it is
/// below the 0.5 %/s of the raw amplitude).
#[test]
fn pipeline_classifies_a_synthetic_fatiguing_contraction() {
    let rate = 1000.0;
    let n = 60_000;
    let mut rng = Rng(5);
    // A first-order low-pass whose pole moves towards 1 slides the spectrum down.
    let mut y = 0.0;
    let x: Vec<f64> = (0..n)
        .map(|i| {
            let t = i as f64 / rate;
            let pole = 0.2 + 0.5 * t / 60.0;
            y = pole * y + rng.gauss();
            // sqrt(1 - pole^2) keeps the variance of the AR(1) process at 1.
            y * (1.0 + 0.005 * t) * (1.0 - pole * pole).sqrt()
        })
        .collect();
    let emg = Channel::new("synthetic", rate, x);
    let params = AnalysisParams {
        loaded_part: LoadedPart::Whole,
        ..AnalysisParams::default()
    };
    let a = analyze(&AnalysisInput::emg(&emg), &params).unwrap();
    assert_eq!(a.part_rule, PartRule::Whole);
    assert!(
        a.mpf_fit.slope < 0.0 && a.rms_fit.slope > 0.0,
        "{:?} {:?}",
        a.rms_fit,
        a.mpf_fit
    );
    assert_eq!(a.classification.class, LuttmannClass::Fatigue);
    println!(
        "synthetic: relative RMS slope {:.3} %/s",
        a.rms_slope_relative_pct_per_s
    );
}

fn carl(name: &str, short: ShortColumns) -> Option<myofatigue::emg::io::Recording> {
    if !Path::new(DATA).is_dir() {
        println!("notice: {DATA} is absent; skipping a test on real recordings");
        return None;
    }
    let options = ReadOptions {
        rate_hz: Some(1000.0),
        short_columns: short,
        ..ReadOptions::default()
    };
    Some(read_recording(&Path::new(DATA).join("emg").join(name), &options).unwrap())
}

/// Carl_2 (biceps holding 20 lb at 90 deg), sustained part 6-65 s with a
/// 60 Hz notch: the median power frequency falls (slope < 0 with p < 0.01),
/// the spectral sign of fatigue. The RMS trend over this range is printed:
/// its sign depends on the start, because the elbow settles into the hold
/// until about 17 s (see the next test).
#[test]
fn carl_2_sustained_hold_shows_falling_median_frequency() {
    let Some(rec) = carl("Carl_2.txt", ShortColumns::Keep) else {
        return;
    };
    let emg = rec.find_channel("1").unwrap();
    let mut params = AnalysisParams {
        loaded_part: LoadedPart::Range(Span {
            start_s: 6.0,
            end_s: 65.0,
        }),
        ..AnalysisParams::default()
    };
    params.filter.notch = Some(Notch {
        base_hz: 60.0,
        ..Notch::default()
    });
    let a = analyze(&AnalysisInput::emg(emg), &params).unwrap();
    println!(
        "Carl_2 6-65 s: {} windows; RMS slope {:+.4}/s (SE {:.4}, R^2 {:.3}); MPF slope {:+.4} Hz/s (SE {:.4}, R^2 {:.3}); class {:?}",
        a.series.len(), a.rms_fit.slope, a.rms_fit.slope_std_error, a.rms_fit.r_squared,
        a.mpf_fit.slope, a.mpf_fit.slope_std_error, a.mpf_fit.r_squared, a.classification.class
    );
    assert_eq!(a.series.len(), 590);
    assert!(a.mpf_fit.slope < 0.0 && a.mpf_fit.slope_p_value < 0.01);
}

/// Carl_2 with the goniometer read as its 50 Hz channel: the steady-angle
/// rule finds the hold after the elbow settles (start 16-19 s, end 64-67 s);
/// there RMS rises and MPF falls, both with p < 0.01: fatigue.
#[test]
fn carl_2_steady_hold_is_classified_as_fatigue() {
    let Some(rec) = carl("Carl_2.txt", ShortColumns::Stretch) else {
        return;
    };
    let emg = rec.find_channel("1").unwrap();
    let angle = rec.find_channel("2").unwrap();
    let mut params = AnalysisParams {
        loaded_part: LoadedPart::SteadyAngle(SteadyAngleRule::default()),
        split_cycles: false,
        ..AnalysisParams::default()
    };
    params.filter.notch = Some(Notch {
        base_hz: 60.0,
        ..Notch::default()
    });
    let input = AnalysisInput {
        angle: Some(angle),
        ..AnalysisInput::emg(emg)
    };
    let a = analyze(&input, &params).unwrap();
    println!(
        "Carl_2 steady hold {:.2}-{:.2} s: {} windows; RMS slope {:+.4}/s (SE {:.4}, p {:.2e}, relative {:+.3} %/s); MPF slope {:+.4} Hz/s (SE {:.4}, p {:.2e}); class {:?}",
        a.span.start_s, a.span.end_s, a.series.len(), a.rms_fit.slope, a.rms_fit.slope_std_error,
        a.rms_fit.slope_p_value, a.rms_slope_relative_pct_per_s, a.mpf_fit.slope,
        a.mpf_fit.slope_std_error, a.mpf_fit.slope_p_value, a.classification.class
    );
    assert!(
        (16.0..19.0).contains(&a.span.start_s) && (64.0..67.0).contains(&a.span.end_s),
        "{:?}",
        a.span
    );
    assert!(a.rms_fit.slope > 0.0 && a.rms_fit.slope_p_value < 0.01);
    assert!(a.mpf_fit.slope < 0.0 && a.mpf_fit.slope_p_value < 0.01);
    assert_eq!(a.classification.class, LuttmannClass::Fatigue);
    assert!(a.cycles.is_none());
}

/// Carl_1 (flexion-extension with 10 lb; goniometer falls with flexion):
/// at least 8 cycles are found in the 24.8 s, and the biceps is louder in
/// flexion (concentric) than in extension (eccentric) in every cycle.
#[test]
fn carl_1_cycles_show_higher_concentric_amplitude() {
    let Some(rec) = carl("Carl_1.txt", ShortColumns::Stretch) else {
        return;
    };
    let emg = rec.find_channel("1").unwrap();
    let angle = rec.find_channel("2").unwrap();
    let mut params = AnalysisParams {
        loaded_part: LoadedPart::Whole,
        ..AnalysisParams::default()
    };
    params.filter.notch = Some(Notch {
        base_hz: 60.0,
        ..Notch::default()
    });
    params.cycles.flexion = FlexionDirection::AngleDecreases;
    let input = AnalysisInput {
        angle: Some(angle),
        ..AnalysisInput::emg(emg)
    };
    let a = analyze(&input, &params).unwrap();
    let c = a.cycles.unwrap();
    let n = c.cycles.len() as f64;
    let flex = c.cycles.iter().map(|x| x.flexion.mean_rms).sum::<f64>() / n;
    let ext = c.cycles.iter().map(|x| x.extension.mean_rms).sum::<f64>() / n;
    println!(
        "Carl_1: {} cycles; mean RMS concentric (flexion) {flex:.1}, eccentric (extension) {ext:.1}, ratio {:.2}",
        c.cycles.len(),
        flex / ext
    );
    assert!(c.cycles.len() >= 8);
    assert!(c
        .cycles
        .iter()
        .all(|x| x.flexion.mean_rms > x.extension.mean_rms));
}
