//! EMG processing: filters, windows, regression, Luttmann classes and the
//! fatigue-rate fit, on analytic signals with known answers.

use std::f64::consts::PI;

use myofatigue::emg::filter::{
    self, design_band_pass, filtfilt, magnitude, BandPass, FilterParams, Notch,
};
use myofatigue::emg::io::Channel;
use myofatigue::emg::EmgError;
use myofatigue::emg::{classify, classify_trends, ClassifyParams, LuttmannClass, SlopeTest, Trend};
use myofatigue::emg::{fit_rate, RatePoint};
use myofatigue::emg::{linear_regression, p_value};
use myofatigue::emg::{window_series, SpectralAnalyzer, WindowParams};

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

fn sine(freq_hz: f64, amp: f64, rate_hz: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| amp * (2.0 * PI * freq_hz * i as f64 / rate_hz).sin())
        .collect()
}

/// RMS of a sine over whole periods is A / sqrt(2) (to 1e-12 relative).
#[test]
fn rms_of_a_sine_is_amplitude_over_root_two() {
    let mut a = SpectralAnalyzer::new(100, 1000.0).unwrap();
    let m = a.analyze(&sine(50.0, 3.0, 1000.0, 100)).unwrap();
    assert!((m.rms - 3.0 / 2f64.sqrt()).abs() < 1e-12 * 3.0, "{}", m.rms);
}

/// A sine on a bin centre has median and mean power frequency equal to its
/// frequency (1e-9 Hz); between bins the median stays within half a bin
/// (df / 2 = 5 Hz for 0.1 s windows at 1000 Hz), as the interpolation rule
/// promises.
#[test]
fn median_frequency_of_a_sine_equals_its_frequency() {
    let mut a = SpectralAnalyzer::new(100, 1000.0).unwrap();
    for f in [30.0, 100.0, 250.0] {
        let m = a.analyze(&sine(f, 1.0, 1000.0, 100)).unwrap();
        assert!(
            (m.median_frequency_hz - f).abs() < 1e-9,
            "{f}: {}",
            m.median_frequency_hz
        );
        assert!(
            (m.mean_frequency_hz - f).abs() < 1e-9,
            "{f}: {}",
            m.mean_frequency_hz
        );
    }
    for f in [33.0, 104.0, 145.5, 287.0] {
        let m = a.analyze(&sine(f, 1.0, 1000.0, 100)).unwrap();
        assert!(
            (m.median_frequency_hz - f).abs() <= 5.0,
            "{f}: {}",
            m.median_frequency_hz
        );
    }
    // An odd window length (111 samples at 1111 Hz, df = 10.009 Hz).
    let mut b = SpectralAnalyzer::new(111, 1111.0).unwrap();
    let f = 20.0 * 1111.0 / 111.0;
    let m = b.analyze(&sine(f, 1.0, 1111.0, 111)).unwrap();
    assert!((m.median_frequency_hz - f).abs() < 1e-9);
}

/// White noise has a flat spectrum from 0 to Nyquist, so its median power
/// frequency is rate / 4: 250 Hz at 1000 Hz, within 2 % as the mean over
/// 600 windows (band-pass off). Its mean power frequency is rate / 4 too.
#[test]
fn white_noise_median_frequency_is_a_quarter_of_the_rate() {
    let mut rng = Rng(7);
    let x: Vec<f64> = (0..60_000).map(|_| rng.gauss()).collect();
    let s = window_series(&x, 1000.0, 0.0, &WindowParams::default()).unwrap();
    assert_eq!(s.len(), 600);
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let mpf = mean(&s.median_frequency_hz);
    let mnf = mean(&s.mean_frequency_hz);
    assert!((mpf - 250.0).abs() < 5.0, "median {mpf}");
    assert!((mnf - 250.0).abs() < 5.0, "mean {mnf}");
}

/// The Butterworth band-pass (single pass) is -3 dB at both cut-offs
/// (|H| = 1/sqrt(2) to 1e-6); forward-backward filtering squares it, so a
/// sine at a cut-off comes out at half its amplitude (-6 dB, within 1 %),
/// and a 100 Hz sine passes (within 0.5 %).
#[test]
fn butterworth_cutoffs_are_minus_six_db_after_filtfilt() {
    let rate = 1000.0;
    for order in [2, 4, 6] {
        let band = BandPass {
            low_hz: 20.0,
            high_hz: 450.0,
            order,
        };
        let sos = design_band_pass(&band, rate).unwrap();
        assert_eq!(sos.len(), order);
        for f in [20.0, 450.0] {
            let m = magnitude(&sos, f, rate);
            assert!(
                (m - 0.5f64.sqrt()).abs() < 1e-6,
                "order {order}, {f} Hz: {m}"
            );
        }
        for (f, expect, tol) in [(20.0, 0.5, 0.01), (450.0, 0.5, 0.01), (100.0, 1.0, 0.005)] {
            let x = sine(f, 1.0, rate, 20_000);
            let y = filtfilt(&x, &sos, "sine").unwrap();
            let mid = &y[5000..15000];
            let amp =
                (mid.iter().map(|v| v * v).sum::<f64>() / mid.len() as f64).sqrt() * 2f64.sqrt();
            assert!(
                (amp - expect).abs() < tol,
                "order {order}, {f} Hz: amplitude {amp}"
            );
        }
    }
}

/// Zero phase: a pulse symmetric about sample 2000 stays symmetric about it
/// after forward-backward band-pass filtering (to 1e-9 of its peak).
#[test]
fn filtfilt_keeps_a_symmetric_pulse_symmetric() {
    let c = 2000usize;
    let x: Vec<f64> = (0..4001)
        .map(|i| {
            let t = (i as f64 - c as f64) / 1000.0;
            (-(t / 0.01).powi(2)).exp() * (2.0 * PI * 80.0 * t).cos()
        })
        .collect();
    let y = filter::apply(&x, 1000.0, &FilterParams::default(), "pulse").unwrap();
    let peak = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let worst = (1..1500)
        .map(|k| (y[c + k] - y[c - k]).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9 * peak, "asymmetry {worst} of peak {peak}");
    let argmax = y
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .unwrap()
        .0;
    assert_eq!(argmax, c);
}

/// A band at or above Nyquist is refused with a clear error, as are
/// inverted bands and orders out of range.
#[test]
fn a_band_at_or_above_nyquist_is_refused() {
    let at = |lo, hi, rate| {
        design_band_pass(
            &BandPass {
                low_hz: lo,
                high_hz: hi,
                order: 4,
            },
            rate,
        )
    };
    let err = at(20.0, 450.0, 800.0).unwrap_err();
    assert!(matches!(err, EmgError::BandAboveNyquist { .. }));
    assert!(err.to_string().contains("Nyquist 400"), "{err}");
    assert!(at(20.0, 500.0, 1000.0).is_err());
    assert!(at(20.0, 499.0, 1000.0).is_ok());
    assert!(at(450.0, 20.0, 1000.0).is_err());
    assert!(at(0.0, 100.0, 1000.0).is_err());
    assert!(design_band_pass(
        &BandPass {
            low_hz: 20.0,
            high_hz: 450.0,
            order: 0
        },
        1000.0
    )
    .is_err());
    assert!(design_band_pass(
        &BandPass {
            low_hz: 20.0,
            high_hz: 450.0,
            order: 11
        },
        1000.0
    )
    .is_err());
    for order in 1..=10 {
        for (lo, hi) in [(1.0, 2.0), (20.0, 450.0), (400.0, 499.9), (0.01, 499.0)] {
            let sos = at(lo, hi, 1000.0).map(|_| ()).and_then(|_| {
                design_band_pass(
                    &BandPass {
                        low_hz: lo,
                        high_hz: hi,
                        order,
                    },
                    1000.0,
                )
            });
            assert!(sos.is_ok(), "order {order}, {lo}-{hi}");
        }
    }
}

/// The 60 Hz notch with harmonics removes 60 and 180 Hz sines (below -40 dB
/// after filtfilt) and passes 100 Hz at the squared single-pass magnitude of
/// the notch chain (within 0.5 %), which is above 0.97.
#[test]
fn power_line_notches_remove_the_mains_and_its_harmonics() {
    let params = FilterParams {
        band_pass: None,
        notch: Some(Notch {
            base_hz: 60.0,
            q: 30.0,
            max_hz: Some(450.0),
        }),
    };
    let amp_after = |f: f64| {
        let y = filter::apply(&sine(f, 1.0, 1000.0, 20_000), 1000.0, &params, "s").unwrap();
        let mid = &y[5000..15000];
        (mid.iter().map(|v| v * v).sum::<f64>() / mid.len() as f64).sqrt() * 2f64.sqrt()
    };
    assert!(amp_after(60.0) < 0.01);
    assert!(amp_after(180.0) < 0.01);
    let sections = filter::design(&params, 1000.0).unwrap();
    assert_eq!(sections.len(), 7);
    let expected = magnitude(&sections, 100.0, 1000.0).powi(2);
    assert!(expected > 0.97, "{expected}");
    assert!((amp_after(100.0) - expected).abs() < 0.005 * expected);
}

/// Offset removal leaves a zero mean.
#[test]
fn offset_removal_leaves_zero_mean() {
    let mut x: Vec<f64> = sine(10.0, 1.0, 1000.0, 1234)
        .iter()
        .map(|v| v + 5.0)
        .collect();
    filter::remove_offset(&mut x);
    assert!((x.iter().sum::<f64>() / x.len() as f64).abs() < 1e-12);
}

/// Regression against a hand computation: x = 1..5, y = 2,4,5,4,5 gives
/// slope 0.6, intercept 2.2, R^2 0.6 and slope SE sqrt(2.4 / 3 / 10).
#[test]
fn regression_matches_a_hand_computed_example() {
    let f = linear_regression(
        &[1.0, 2.0, 3.0, 4.0, 5.0],
        &[2.0, 4.0, 5.0, 4.0, 5.0],
        "hand",
    )
    .unwrap();
    assert!((f.slope - 0.6).abs() < 1e-12);
    assert!((f.intercept - 2.2).abs() < 1e-12);
    assert!((f.r_squared - 0.6).abs() < 1e-12);
    assert!((f.slope_std_error - 0.08f64.sqrt()).abs() < 1e-12);
    assert_eq!(f.n, 5);
    assert!(linear_regression(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0], "flat x").is_err());
    assert!(linear_regression(&[1.0, 2.0], &[1.0, 2.0], "two").is_err());
}

/// The slope p-value follows Student's t: t = 3.182446 with 3 degrees of
/// freedom is the tabulated two-sided 5 % point (to 1e-5).
#[test]
fn slope_p_value_matches_the_t_table() {
    assert!((p_value(3.182446, 1.0, 3.0) - 0.05).abs() < 1e-5);
    assert!((p_value(-2.228139, 1.0, 10.0) - 0.05).abs() < 1e-5);
}

/// The fit through the origin recovers a known a exactly from exact pairs
/// (the study's 0.003182) and matches a hand example: L = 1,2,3, m = 1,2,2
/// gives a = 11/14 and uncentred R^2 = 1 - (70/196)/9.
#[test]
fn fit_rate_through_the_origin_recovers_a_known_a() {
    let pts: Vec<RatePoint> = [30.0, 40.0, 50.0, 60.0]
        .iter()
        .map(|&l| RatePoint {
            load_pct: l,
            slope_pct_per_s: 0.003182 * l,
        })
        .collect();
    let f = fit_rate(&pts).unwrap();
    assert!((f.a - 0.003182).abs() < 1e-15);
    assert!((f.r_squared - 1.0).abs() < 1e-12);
    let hand: Vec<RatePoint> = [(1.0, 1.0), (2.0, 2.0), (3.0, 2.0)]
        .iter()
        .map(|&(l, m)| RatePoint {
            load_pct: l,
            slope_pct_per_s: m,
        })
        .collect();
    let f = fit_rate(&hand).unwrap();
    assert!((f.a - 11.0 / 14.0).abs() < 1e-12);
    assert!((f.r_squared - (1.0 - (70.0 / 196.0) / 9.0)).abs() < 1e-12);
    assert!(fit_rate(&hand[..1]).is_err());
}

/// Luttmann quadrants: RMS up & MPF down = fatigue, both up = force
/// increase, RMS down & MPF up = recovery, both down = force decrease; a
/// flat trend leaves no significant trend, and under the default t-test
/// (alpha 0.05) an insignificant slope is flat while sign-only still counts it.
#[test]
fn luttmann_classes_follow_the_slope_signs() {
    use LuttmannClass::*;
    assert_eq!(classify_trends(Trend::Up, Trend::Down).class, Fatigue);
    assert_eq!(classify_trends(Trend::Up, Trend::Up).class, ForceIncrease);
    assert_eq!(classify_trends(Trend::Down, Trend::Up).class, Recovery);
    assert_eq!(
        classify_trends(Trend::Down, Trend::Down).class,
        ForceDecrease
    );
    assert_eq!(
        classify_trends(Trend::Flat, Trend::Down).class,
        NoSignificantTrend
    );
    let x = [0.0, 1.0, 2.0, 3.0, 4.0];
    let rms = linear_regression(&x, &[1.0, 1.1, 1.2, 1.3, 1.4], "rms").unwrap();
    let noisy_down = linear_regression(&x, &[50.0, 52.0, 47.0, 51.0, 49.0], "mpf").unwrap();
    assert!(noisy_down.slope < 0.0 && noisy_down.slope_p_value > 0.05);
    let sign = classify(&rms, &noisy_down, &ClassifyParams::sign_only());
    assert_eq!(sign.class, Fatigue);
    assert_eq!(sign.slope_test, Some(SlopeTest::SignOnly));
    let tested = classify(
        &rms,
        &noisy_down,
        &ClassifyParams {
            slope_test: SlopeTest::TTest { alpha: 0.05 },
        },
    );
    assert_eq!(tested.mpf_trend, Trend::Flat);
    assert_eq!(tested.class, NoSignificantTrend);
    let default = classify(&rms, &noisy_down, &ClassifyParams::default());
    assert_eq!(default, tested);
}

/// Overlap sets the step: 0.1 s windows with overlap 0.5 on 1 s at 1000 Hz
/// give (1000 - 100) / 50 + 1 = 19 windows centred 0.05 s apart. Absurd
/// window lengths and overlaps are errors, not allocation failures.
#[test]
fn window_overlap_sets_the_step_and_absurd_windows_are_errors() {
    let x = vec![0.5; 1000];
    let half = WindowParams {
        length_s: 0.1,
        overlap: 0.5,
        ..WindowParams::default()
    };
    let s = window_series(&x, 1000.0, 0.0, &half).unwrap();
    assert_eq!((s.len(), s.step), (19, 50));
    assert!((s.time_s[1] - s.time_s[0] - 0.05).abs() < 1e-12);
    assert!((s.time_s[0] - 0.0495).abs() < 1e-12);
    let long = WindowParams {
        length_s: 1e9,
        overlap: 0.0,
        ..WindowParams::default()
    };
    assert!(window_series(&x, 1000.0, 0.0, &long).is_err());
    let tiny = WindowParams {
        length_s: 0.001,
        overlap: 0.0,
        ..WindowParams::default()
    };
    assert!(window_series(&x, 1000.0, 0.0, &tiny).is_err());
    let overlap = WindowParams {
        length_s: 0.1,
        overlap: 1.0,
        ..WindowParams::default()
    };
    assert!(window_series(&x, 1000.0, 0.0, &overlap).is_err());
    let ch = Channel::new("torque", 100.0, vec![1.0; 1000]);
    assert!(myofatigue::emg::io::resample_to_rate(&ch, 1e12).is_err());
}

/// Normalised RMS (SCIENCE.md section 4, step 6): RMS over the MVC
/// reference in percent, and RMS over the force of the same window. A sine
/// of amplitude A has RMS A/sqrt(2); with the reference 4 A/sqrt(2) it is
/// 25 % MVC, and over a force of 50 N it is A/sqrt(2)/50 (1e-12 relative);
/// a window without positive force has no ratio (NaN).
#[test]
fn normalised_and_force_normalised_rms_follow_their_definitions() {
    use myofatigue::emg::{force_normalise, normalise};
    let a = 0.8;
    let rate = 1000.0;
    let x: Vec<f64> = (0..1000)
        .map(|i| a * (2.0 * std::f64::consts::PI * 50.0 * i as f64 / rate).sin())
        .collect();
    let rms = (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
    let exact = a / 2f64.sqrt();
    assert!((rms - exact).abs() < 1e-12 * exact);
    let pct = normalise(&[rms], 4.0 * exact);
    assert!((pct[0] - 25.0).abs() < 1e-12 * 25.0, "{}", pct[0]);
    let per_force = force_normalise(&[rms, rms], &[50.0, 0.0]);
    assert!((per_force[0] - exact / 50.0).abs() < 1e-12 * exact / 50.0);
    assert!(per_force[1].is_nan());
}
