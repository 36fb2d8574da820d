//! Onset detection by the Teager-Kaiser energy (SCIENCE.md section 4,
//! step 11): the operator, the morphology, the threshold, the calibration
//! of j, and real recordings.

use myofatigue::emg::filter::{self, FilterParams};
use myofatigue::emg::io::{read_recording, ReadOptions};
use myofatigue::emg::onsets::{
    bursts, calibrate_j, closing, detect_onsets, dynamic_j, opening, quietest_segment,
    teager_kaiser, threshold, CalibrationParams, OnsetParams, TimeRange,
};
use myofatigue::emg::synth::{
    dynamic_trial, mvc_recording, DynamicTrial, MvcRecording, NoiseLevel, SynthParams,
};
use myofatigue::emg::EmgError;
use std::path::Path;

/// psi(n) = x(n)^2 - x(n+1) x(n-1) worked by hand on 1, 2, 3, 2, 1, 0, -1:
/// 4-3, 9-4, 4-3, 1-0, 0+1 = 1, 5, 1, 1, 1, and the two ends copy their
/// neighbours (exact).
#[test]
fn teager_kaiser_energy_of_a_short_sequence_matches_the_hand_computation() {
    let psi = teager_kaiser(&[1.0, 2.0, 3.0, 2.0, 1.0, 0.0, -1.0], "hand").unwrap();
    assert_eq!(psi, vec![1.0, 1.0, 5.0, 1.0, 1.0, 1.0, 1.0]);
}

/// For x(n) = A sin(w n + p) the operator is constant: psi = A^2 sin^2(w)
/// (analytic identity; tolerance 1e-9 relative).
#[test]
fn teager_kaiser_energy_of_a_sine_is_amplitude_squared_times_sine_squared_of_frequency() {
    let (a, w) = (3.0, 0.3);
    let x: Vec<f64> = (0..200).map(|n| a * (w * n as f64 + 0.7).sin()).collect();
    let psi = teager_kaiser(&x, "sine").unwrap();
    let exact = a * a * w.sin().powi(2);
    assert!(
        psi.iter().all(|p| (p - exact).abs() < 1e-9 * exact),
        "{}",
        psi[5]
    );
}

/// Fewer than three samples, or a NaN, are typed errors naming the channel.
#[test]
fn teager_kaiser_refuses_short_or_missing_signals_by_channel() {
    let e = teager_kaiser(&[1.0, 2.0], "FDI").unwrap_err();
    assert!(matches!(e, EmgError::Signal { ref channel, .. } if channel == "FDI"));
    let e = teager_kaiser(&[1.0, f64::NAN, 2.0], "FDI").unwrap_err();
    assert!(e.to_string().contains("sample 1"), "{e}");
}

fn bits(s: &str) -> Vec<bool> {
    s.chars().map(|c| c == '1').collect()
}

/// A closing with a 5-sample element fills a gap of 4 zeros and keeps a
/// gap of 5; leading and trailing zeros stay.
#[test]
fn closing_fills_a_gap_shorter_than_the_element_and_keeps_a_longer_one() {
    let x = bits("0011000011000001100");
    let want = bits("0011111111000001100");
    assert_eq!(closing(&x, 5), want);
}

/// Reference: fill every interior run of zeros shorter than `len`.
fn fill_short_gaps(x: &[bool], len: usize) -> Vec<bool> {
    let mut out = x.to_vec();
    let ones: Vec<usize> = (0..x.len()).filter(|&i| x[i]).collect();
    for pair in ones.windows(2) {
        let gap = pair[1] - pair[0] - 1;
        if gap > 0 && gap < len {
            out[pair[0] + 1..pair[1]].iter_mut().for_each(|v| *v = true);
        }
    }
    out
}

/// Reference: delete every run of ones shorter than `len`.
fn drop_short_runs(x: &[bool], len: usize) -> Vec<bool> {
    let mut out = x.to_vec();
    let mut i = 0;
    while i < x.len() {
        if x[i] {
            let start = i;
            while i < x.len() && x[i] {
                i += 1;
            }
            if i - start < len {
                out[start..i].iter_mut().for_each(|v| *v = false);
            }
        } else {
            i += 1;
        }
    }
    out
}

/// Dilation-then-erosion equals "fill interior gaps shorter than the
/// element", and erosion-then-dilation equals "drop bursts shorter than the
/// element", on 300 pseudo-random sequences for element lengths 1 to 9 (odd
/// and even; exact).
#[test]
fn closing_and_opening_match_their_run_length_definitions() {
    let mut state: u64 = 12345;
    for trial in 0..300 {
        let x: Vec<bool> = (0..60)
            .map(|_| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                !(state >> 33).is_multiple_of(3)
            })
            .collect();
        let len = 1 + trial % 9;
        assert_eq!(
            closing(&x, len),
            fill_short_gaps(&x, len),
            "closing {len} {x:?}"
        );
        assert_eq!(
            opening(&x, len),
            drop_short_runs(&x, len),
            "opening {len} {x:?}"
        );
    }
}

/// Bursts are the runs of ones: first and last index of each.
#[test]
fn bursts_report_first_and_last_active_samples() {
    let b = bursts(&bits("0110001111"), 10.0);
    assert_eq!(b.len(), 2);
    assert_eq!((b[0].onset_index, b[0].offset_index), (1, 2));
    assert_eq!((b[1].onset_index, b[1].offset_index), (6, 9));
    assert!((b[1].onset_s - 0.6).abs() < 1e-12);
}

/// mu0 and sigma0 come from the baseline samples only: baseline psi
/// 1, 3, 1, 3 gives mu0 = 2, sigma0 = 1 (population SD), Th = 2 + 4 * 1.
#[test]
fn threshold_uses_the_mean_and_sd_of_the_baseline_energy() {
    let psi = [1.0, 3.0, 1.0, 3.0, 100.0, 100.0];
    let th = threshold(
        &psi,
        1.0,
        TimeRange {
            from_s: 0.0,
            to_s: 4.0,
        },
        4.0,
        "c",
    )
    .unwrap();
    assert_eq!((th.mu0, th.sigma0, th.value), (2.0, 1.0, 6.0));
    let e = threshold(
        &psi,
        1.0,
        TimeRange {
            from_s: 5.5,
            to_s: 9.0,
        },
        4.0,
        "c",
    )
    .unwrap_err();
    assert!(matches!(e, EmgError::Signal { .. }), "{e}");
}

/// A small 50 Hz sine at 1 kHz, ten times larger from 1.0 s to 2.0 s.
fn constructed_burst() -> Vec<f64> {
    (0..3000)
        .map(|n| {
            let a = if (1000..2000).contains(&n) { 10.0 } else { 1.0 };
            // Deterministic jitter so that the baseline SD is not zero.
            a * (2.0 * std::f64::consts::PI * 50.0 * n as f64 / 1000.0).sin()
                + 0.01 * ((n * 7919 % 13) as f64 - 6.0)
        })
        .collect()
}

/// A constructed signal (small 50 Hz sine at rest, a 10-fold one from 1.0 s
/// to 2.0 s, 1 kHz): one burst from 1.000 s to 1.999 s (+-1 sample), since
/// the energy of the sine is constant and the closing bridges nothing.
#[test]
fn detection_finds_the_onset_and_offset_of_a_constructed_burst() {
    let rate = 1000.0;
    let x = constructed_burst();
    let d = detect_onsets(
        &x,
        rate,
        TimeRange {
            from_s: 0.0,
            to_s: 0.9,
        },
        10.0,
        &OnsetParams::default(),
        "c",
    )
    .unwrap();
    assert_eq!(d.bursts.len(), 1, "{:?}", d.bursts);
    assert!(
        (d.bursts[0].onset_s - 1.0).abs() <= 0.0011,
        "{:?}",
        d.bursts
    );
    assert!(
        (d.bursts[0].offset_s - 1.999).abs() <= 0.0011,
        "{:?}",
        d.bursts
    );
}

/// Calibration on the synthetic two-contraction MVC recording (seeds 1-6,
/// raw and band-passed 20-450 Hz by the filter module): exactly two onsets,
/// each within 100 ms of the true one, and the j found is the smallest:
/// 0.1 % lower it no longer gives two onsets with a quiet baseline.
#[test]
fn calibration_on_an_mvc_recording_finds_two_onsets_near_the_true_ones() {
    let rate = 1000.0;
    let baseline = TimeRange {
        from_s: 0.0,
        to_s: 2.0,
    };
    for seed in 1..=6 {
        let m = mvc_recording(
            &SynthParams {
                seed,
                ..SynthParams::default()
            },
            &MvcRecording::default(),
        )
        .unwrap();
        let filtered =
            filter::apply(&m.samples, rate, &FilterParams::default(), "synthetic").unwrap();
        for x in [&m.samples, &filtered] {
            let c = calibrate_j(
                x,
                rate,
                baseline,
                &OnsetParams::default(),
                &CalibrationParams::default(),
                "synthetic",
            )
            .unwrap();
            let on = c.detection.onsets_s();
            println!(
                "seed {seed}: j = {:.3}, onsets {on:?} (true {:?})",
                c.j, m.onsets_s
            );
            assert_eq!(on.len(), 2);
            for (got, truth) in on.iter().zip(&m.onsets_s) {
                assert!(
                    (got - truth).abs() < 0.1,
                    "seed {seed}: {on:?} vs {:?}",
                    m.onsets_s
                );
            }
            let lower = detect_onsets(x, rate, baseline, c.j * 0.999, &OnsetParams::default(), "s")
                .unwrap();
            let quiet = lower.bursts.iter().all(|b| b.onset_s >= baseline.to_s);
            assert!(
                lower.bursts.len() != 2 || !quiet,
                "seed {seed}: j is not the smallest"
            );
        }
    }
}

/// A recording with a single contraction and a deterministic rest (whose
/// energy spread is tiny but not zero) has no j giving two onsets: a typed
/// calibration error naming the channel. (Pure noise would not do: as j
/// rises, its spikes pass through every count, two included.)
#[test]
fn calibration_without_two_contractions_is_a_typed_error() {
    let x = constructed_burst();
    let e = calibrate_j(
        &x,
        1000.0,
        TimeRange {
            from_s: 0.0,
            to_s: 0.9,
        },
        &OnsetParams::default(),
        &CalibrationParams::default(),
        "biceps",
    )
    .unwrap_err();
    assert!(
        matches!(e, EmgError::OnsetCalibration { ref channel, expected: 2, .. } if channel == "biceps"),
        "{e}"
    );
}

/// Calibrated j doubled for a dynamic trial of the same electrode (same
/// noise floor): one onset per loaded phase, each within 100 ms of the true
/// EMG onset (10 cycles, seed 3), with a 150 ms closing for both the
/// calibration and the detection.
#[test]
fn doubled_calibrated_j_detects_each_burst_of_a_dynamic_trial() {
    let rate = 1000.0;
    // Longer than the 125 ms inter-spike interval of the first units at
    // 8 Hz, so that a 40 % burst does not break up while it builds up.
    let onset_params = OnsetParams {
        closing_s: 0.15,
        ..OnsetParams::default()
    };
    let params = SynthParams {
        seed: 3,
        ..SynthParams::default()
    };
    let m = mvc_recording(&params, &MvcRecording::default()).unwrap();
    let base = TimeRange {
        from_s: 0.0,
        to_s: 2.0,
    };
    let c = calibrate_j(
        &m.samples,
        rate,
        base,
        &onset_params,
        &CalibrationParams::default(),
        "s",
    )
    .unwrap();
    assert_eq!(dynamic_j(c.j), 2.0 * c.j);
    let dyn_params = SynthParams {
        seed: 4,
        noise: NoiseLevel::Rms(m.noise_rms),
        ..params
    };
    let d = dynamic_trial(&dyn_params, &DynamicTrial::default()).unwrap();
    let det = detect_onsets(
        &d.emg.samples,
        rate,
        TimeRange {
            from_s: 0.0,
            to_s: 1.2,
        },
        dynamic_j(c.j),
        &onset_params,
        "s",
    )
    .unwrap();
    let on = det.onsets_s();
    println!(
        "dynamic: j = {:.3}, onsets {on:?}, true {:?}",
        dynamic_j(c.j),
        d.emg.onsets_s
    );
    assert_eq!(on.len(), d.emg.onsets_s.len(), "{on:?}");
    for (got, truth) in on.iter().zip(&d.emg.onsets_s) {
        assert!((got - truth).abs() < 0.1, "{on:?}");
    }
}

/// The quietest stretch of a signal that is loud except in 2.0-2.5 s lies
/// inside that stretch.
#[test]
fn quietest_segment_finds_the_rest_period() {
    let x: Vec<f64> = (0..5000)
        .map(|n| if (2000..2500).contains(&n) { 0.1 } else { 1.0 } * if n % 2 == 0 { 1.0 } else { -1.0 })
        .collect();
    let q = quietest_segment(&x, 1000.0, 0.3, "c").unwrap();
    assert!(q.from_s >= 2.0 && q.to_s <= 2.5, "{q:?}");
}

fn data(path: &str) -> Option<&Path> {
    let p = Path::new(path);
    if Path::new("../shared/data").is_dir() {
        Some(p)
    } else {
        println!("../shared/data is absent: skipping {path}");
        None
    }
}

/// FDI-1.txt (first dorsal interosseous, 1000 Hz: rest, then one moderate
/// contraction), band-passed 20-450 Hz, first second as baseline.
/// (a) Calibrated for one contraction, j gives one burst that starts after
/// the baseline and lasts over 3 s. (b) Its onset agrees within 50 ms with
/// an independent amplitude detector (first 25 ms moving RMS after the
/// baseline above the baseline's mean + 3 SD of that RMS). (c) A fixed j = 20 with a 30 ms
/// opening also finds exactly one burst, its onset within 20 ms of (a).
#[test]
fn fdi_recording_holds_exactly_one_burst_after_the_rest() {
    let Some(path) = data("../shared/data/emg/FDI-1.txt") else {
        return;
    };
    let rate = 1000.0;
    let r = read_recording(
        path,
        &ReadOptions {
            rate_hz: Some(rate),
            ..ReadOptions::default()
        },
    )
    .unwrap();
    let ch = r.find_channel("1").unwrap();
    let x = filter::apply(&ch.samples, rate, &FilterParams::default(), &ch.label).unwrap();
    let base = TimeRange {
        from_s: 0.0,
        to_s: 1.0,
    };
    let one = CalibrationParams {
        expected_onsets: 1,
        ..CalibrationParams::default()
    };
    let c = calibrate_j(&x, rate, base, &OnsetParams::default(), &one, &ch.label).unwrap();
    let b = c.detection.bursts[0];
    println!(
        "FDI-1: j = {:.2}, onset {:.3} s, offset {:.3} s",
        c.j, b.onset_s, b.offset_s
    );
    assert!(b.onset_s > 1.0 && b.offset_s - b.onset_s > 3.0, "{b:?}");

    let win = 25;
    let moving: Vec<f64> = x
        .windows(win)
        .map(|w| (w.iter().map(|v| v * v).sum::<f64>() / win as f64).sqrt())
        .collect();
    let rest = &moving[..1000 - win];
    let m = rest.iter().sum::<f64>() / rest.len() as f64;
    let sd = (rest.iter().map(|v| (v - m).powi(2)).sum::<f64>() / rest.len() as f64).sqrt();
    let after_rest = 1000 - win + 1;
    let first = after_rest
        + moving[after_rest..]
            .iter()
            .position(|v| *v > m + 3.0 * sd)
            .unwrap();
    // The window ending at its last sample marks the amplitude onset.
    let amplitude_onset_s = (first + win - 1) as f64 / rate;
    println!("FDI-1: amplitude-threshold onset {amplitude_onset_s:.3} s");
    assert!((amplitude_onset_s - b.onset_s).abs() < 0.05);

    let fixed = detect_onsets(
        &x,
        rate,
        base,
        20.0,
        &OnsetParams {
            min_burst_s: 0.03,
            ..OnsetParams::default()
        },
        &ch.label,
    )
    .unwrap();
    println!("FDI-1: j = 20 with 30 ms opening: {:?}", fixed.bursts);
    assert_eq!(fixed.bursts.len(), 1);
    assert!((fixed.bursts[0].onset_s - b.onset_s).abs() < 0.02);
}

/// The gait C3D (16 labelled EMG channels at 2000 Hz, about 6.4 s, no rest
/// period): band-passed, baseline = each channel's quietest 0.2 s, j = 20,
/// 30 ms opening. Every labelled channel yields onsets (3 to 30 in a
/// trial of about seven strides), and the right medial gastrocnemius, which
/// fires once per stride, has a median interval between onsets within the
/// stride times of walking (0.7-1.4 s).
#[test]
fn gait_c3d_channels_yield_onsets_per_stride() {
    let Some(path) = data("../shared/data/c3d/gait_emg_2000hz.c3d") else {
        return;
    };
    let r = read_recording(path, &ReadOptions::default()).unwrap();
    let labelled: Vec<_> = r
        .channels
        .iter()
        .filter(|c| c.label.starts_with("EMG_") && !c.label.starts_with("EMG_B"))
        .collect();
    assert_eq!(labelled.len(), 16);
    let params = OnsetParams {
        min_burst_s: 0.03,
        ..OnsetParams::default()
    };
    for ch in labelled {
        let x =
            filter::apply(&ch.samples, ch.rate_hz, &FilterParams::default(), &ch.label).unwrap();
        let base = quietest_segment(&x, ch.rate_hz, 0.2, &ch.label).unwrap();
        let d = detect_onsets(&x, ch.rate_hz, base, 20.0, &params, &ch.label).unwrap();
        let on = d.onsets_s();
        println!("{}: {} onsets {:?}", ch.label, on.len(), on);
        assert!((3..=30).contains(&on.len()), "{}: {}", ch.label, on.len());
        if ch.label == "EMG_R_Gastrocnemius medial" {
            let mut gaps: Vec<f64> = on.windows(2).map(|w| w[1] - w[0]).collect();
            gaps.sort_by(f64::total_cmp);
            let median = gaps[gaps.len() / 2];
            assert!((0.7..1.4).contains(&median), "{median}");
        }
    }
}

mod recruitment {
    use myofatigue::emg::synth::{dynamic_trial, DynamicTrial, SynthParams};
    use myofatigue::emg::{
        motion_onsets, recruitment_pattern, MotionDirection, MotionOnsetParams, MuscleOnsets,
        PatternParams,
    };

    /// Ten cycles with motion onsets every 2 s and known delays: muscle A
    /// (back) at -0.10 - 0.01 c s, B (back) at +0.05 s, C (abdomen) at
    /// +0.30 s, plus an extra A burst 0.9 s after each motion onset that
    /// must be ignored. Checks, per cycle, the delays (1e-12), the spread =
    /// sample SD of the three onsets, the active counts in the 500 ms
    /// window (back 2, abdomen 0, since C fires 300 ms after the motion),
    /// and per fifth (2 cycles each) the mean delay of A,
    /// -0.10 - 0.01 (2 g + 0.5).
    #[test]
    fn recruitment_measures_match_a_constructed_case_with_known_delays() {
        let motion: Vec<f64> = (0..10).map(|c| 1.0 + 2.0 * c as f64).collect();
        let a: Vec<f64> = motion
            .iter()
            .enumerate()
            .flat_map(|(c, m)| [m - 0.10 - 0.01 * c as f64, m + 0.9])
            .collect();
        let muscles = vec![
            MuscleOnsets {
                muscle: "A".into(),
                region: "back".into(),
                onsets_s: a,
            },
            MuscleOnsets {
                muscle: "B".into(),
                region: "back".into(),
                onsets_s: motion.iter().map(|m| m + 0.05).collect(),
            },
            MuscleOnsets {
                muscle: "C".into(),
                region: "abdomen".into(),
                onsets_s: motion.iter().map(|m| m + 0.30).collect(),
            },
        ];
        let p = recruitment_pattern(&muscles, &motion, &PatternParams::default()).unwrap();
        assert_eq!(p.regions, vec!["back".to_string(), "abdomen".to_string()]);
        for (c, cy) in p.cycles.iter().enumerate() {
            let da = -0.10 - 0.01 * c as f64;
            let want = [da, 0.05, 0.30];
            for (got, w) in cy.delays_s.iter().zip(want) {
                assert!(
                    (got.unwrap() - w).abs() < 1e-12,
                    "cycle {c}: {:?}",
                    cy.delays_s
                );
            }
            let mean = want.iter().sum::<f64>() / 3.0;
            let sd = (want.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / 2.0).sqrt();
            assert!((cy.spread_s.unwrap() - sd).abs() < 1e-12);
            assert_eq!(cy.active_per_region[0].active, 2);
            assert_eq!(cy.active_per_region[1].active, 0);
        }
        assert_eq!(p.fifths.len(), 5);
        for (g, f) in p.fifths.iter().enumerate() {
            assert_eq!((f.first_cycle, f.cycles), (2 * g, 2));
            let want = -0.10 - 0.01 * (2.0 * g as f64 + 0.5);
            assert!((f.mean_delays_s[0].unwrap() - want).abs() < 1e-12, "{f:?}");
            assert_eq!(f.mean_active_per_region[0], ("back".to_string(), 2.0));
        }
        // A wider window (0.5 s after) now counts C as active.
        let wide = PatternParams {
            window_before_s: 0.25,
            window_after_s: 0.5,
        };
        let p = recruitment_pattern(&muscles, &motion, &wide).unwrap();
        assert_eq!(p.cycles[3].active_per_region[1].active, 1);
    }

    /// A muscle silent in a cycle has no delay there and does not enter the
    /// spread; with one muscle left the spread is undefined.
    #[test]
    fn a_missing_onset_leaves_the_cycle_without_delay_or_spread() {
        let motion = [1.0, 3.0, 5.0];
        let muscles = vec![
            MuscleOnsets {
                muscle: "A".into(),
                region: "r".into(),
                onsets_s: vec![0.9, 2.9, 4.9],
            },
            MuscleOnsets {
                muscle: "B".into(),
                region: "r".into(),
                onsets_s: vec![1.1, 5.2],
            },
        ];
        let p = recruitment_pattern(&muscles, &motion, &PatternParams::default()).unwrap();
        assert_eq!(p.cycles[1].delays_s[1], None);
        assert_eq!(p.cycles[1].spread_s, None);
        assert_eq!(p.cycles[1].active_per_region[0].active, 1);
        // Fewer than five cycles: some fifths are empty.
        assert_eq!(p.fifths.iter().filter(|f| f.cycles == 0).count(), 2);
    }

    /// Motion onsets from the synthetic dynamic trial's angle channel match
    /// the true flexion starts within 30 ms (the 50 ms smoothing moves the
    /// 10 deg/s crossing of a 60 deg/s step by about 17 ms); with the
    /// direction reversed, onsets follow the reversal at 145 deg instead.
    #[test]
    fn motion_onsets_from_the_angle_match_the_true_cycle_starts() {
        let rate = 1000.0;
        let d = dynamic_trial(&SynthParams::default(), &DynamicTrial::default()).unwrap();
        let on = motion_onsets(&d.angle_deg, rate, &MotionOnsetParams::default()).unwrap();
        assert_eq!(on.len(), d.motion_onsets_s.len(), "{on:?}");
        for (got, truth) in on.iter().zip(&d.motion_onsets_s) {
            assert!((got - truth).abs() < 0.03, "{on:?}");
        }
        let down = MotionOnsetParams {
            direction: MotionDirection::Decreasing,
            ..Default::default()
        };
        let on = motion_onsets(&d.angle_deg, rate, &down).unwrap();
        let half_s = 110.0 / 60.0;
        assert_eq!(on.len(), d.motion_onsets_s.len());
        for (got, truth) in on.iter().zip(&d.motion_onsets_s) {
            assert!((got - truth - half_s).abs() < 0.03, "{on:?}");
        }
    }

    /// Unordered motion onsets are a typed error, not a silent result.
    #[test]
    fn unordered_motion_onsets_are_rejected() {
        let m = vec![MuscleOnsets {
            muscle: "A".into(),
            region: "r".into(),
            onsets_s: vec![],
        }];
        assert!(recruitment_pattern(&m, &[2.0, 1.0], &PatternParams::default()).is_err());
    }
}

mod cli {
    use myofatigue::emg::synth::{
        dynamic_trial, mvc_recording, DynamicTrial, MvcRecording, NoiseLevel, SynthParams,
    };
    use std::path::PathBuf;
    use std::process::Command;

    fn scratch_dir(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("myofatigue-onsets-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn write_column(path: &PathBuf, x: &[f64]) {
        let text: String = x.iter().map(|v| format!("{v}\n")).collect();
        std::fs::write(path, text).unwrap();
    }

    /// `emg onsets TRIAL --calibrate MVC --dynamic --json` on synthetic
    /// one-column text files (1000 Hz): the JSON reports the calibrated j,
    /// uses twice it, and lists one burst per cycle within 100 ms of the
    /// true EMG onsets.
    #[test]
    fn onsets_command_calibrates_on_an_mvc_file_and_reports_json() {
        let dir = scratch_dir("cli");
        let params = SynthParams {
            seed: 3,
            ..SynthParams::default()
        };
        let m = mvc_recording(&params, &MvcRecording::default()).unwrap();
        let trial = DynamicTrial {
            cycles: 4,
            ..DynamicTrial::default()
        };
        let d = dynamic_trial(
            &SynthParams {
                seed: 5,
                noise: NoiseLevel::Rms(m.noise_rms),
                ..params
            },
            &trial,
        )
        .unwrap();
        let (mvc_path, trial_path) = (dir.join("mvc.txt"), dir.join("trial.txt"));
        write_column(&mvc_path, &m.samples);
        write_column(&trial_path, &d.emg.samples);
        let out = Command::new(env!("CARGO_BIN_EXE_myofatigue"))
            .args(["emg", "onsets"])
            .arg(&trial_path)
            .args([
                "--channel",
                "1",
                "--rate",
                "1000",
                "--baseline",
                "0,1.2",
                "--mvc-baseline",
                "0,2",
            ])
            .arg("--calibrate")
            .arg(&mvc_path)
            .args(["--dynamic", "--closing-ms", "150", "--json"])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let cj = v["calibrated_j"].as_f64().unwrap();
        assert!((v["threshold"]["j"].as_f64().unwrap() - 2.0 * cj).abs() < 1e-12);
        let onsets: Vec<f64> = v["bursts"]
            .as_array()
            .unwrap()
            .iter()
            .map(|b| b["onset_s"].as_f64().unwrap())
            .collect();
        println!(
            "CLI: calibrated j {cj:.3}, onsets {onsets:?}, true {:?}",
            d.emg.onsets_s
        );
        assert_eq!(onsets.len(), trial.cycles);
        for (got, truth) in onsets.iter().zip(&d.emg.onsets_s) {
            assert!((got - truth).abs() < 0.1, "{onsets:?}");
        }
        std::fs::remove_dir_all(&dir).ok();
    }

    /// Without --j or --calibrate the command fails with a usage error.
    #[test]
    fn onsets_command_needs_a_multiplier() {
        let out = Command::new(env!("CARGO_BIN_EXE_myofatigue"))
            .args([
                "emg",
                "onsets",
                "x.txt",
                "--channel",
                "1",
                "--baseline",
                "0,1",
            ])
            .output()
            .unwrap();
        assert!(!out.status.success());
        assert!(String::from_utf8_lossy(&out.stderr).contains("--j"));
    }
}
