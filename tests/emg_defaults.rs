//! Defaults of the EMG pipeline that a user relies on without flags: the
//! hold rule for the analysed part, the Luttmann class with significance,
//! the median definition, a time column without a header and C3D scaling.

use std::path::{Path, PathBuf};

use myofatigue::emg::io::parse_c3d;
use myofatigue::emg::io::parse_text;
use myofatigue::emg::io::{read_recording, Channel, RateSource, ReadOptions};
use myofatigue::emg::synth::{synthesize, FatigueEffect, SynthParams};
use myofatigue::emg::EmgError;
use myofatigue::emg::{analyze, choose_part, preprocess, AnalysisInput, AnalysisParams, PartRule};
use myofatigue::emg::{by_envelope, by_hold, EnvelopeRule, HoldRule, LoadedPart, Span};
use myofatigue::emg::{window_series, MedianRule, SpectralAnalyzer, WindowParams};
use myofatigue::emg::{ClassifyParams, LuttmannClass, SlopeTest};

const DATA: &str = "../shared/data";

fn data(rel: &str) -> Option<PathBuf> {
    let root = Path::new(DATA);
    if !root.is_dir() {
        println!("notice: {DATA} is absent; skipping a test on real recordings");
        return None;
    }
    Some(root.join(rel))
}

/// xorshift64* with Box-Muller: standard normal numbers, reproducible.
struct Gauss(u64);
impl Gauss {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
        ((x >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn next(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

/// White noise whose standard deviation follows `amplitude(t)`.
fn modulated_noise(
    rate: f64,
    duration_s: f64,
    seed: u64,
    amplitude: impl Fn(f64) -> f64,
) -> Vec<f64> {
    let mut g = Gauss(seed);
    (0..(duration_s * rate) as usize)
        .map(|i| amplitude(i as f64 / rate) * g.next())
        .collect()
}

/// Piecewise-linear interpolation through `(t, value)` knots.
fn piecewise(knots: &[(f64, f64)], t: f64) -> f64 {
    for w in knots.windows(2) {
        let ((t0, v0), (t1, v1)) = (w[0], w[1]);
        if t >= t0 && t <= t1 {
            return v0 + (v1 - v0) * (t - t0) / (t1 - t0);
        }
    }
    knots.last().map_or(0.0, |k| k.1)
}

fn carl_2() -> Option<Channel> {
    let path = data("emg/Carl_2.txt")?;
    let rec = read_recording(
        &path,
        &ReadOptions {
            rate_hz: Some(1000.0),
            ..ReadOptions::default()
        },
    )
    .unwrap();
    Some(rec.channels[0].clone())
}

/// Carl_2 (biceps, 20 lb at 90 deg): the elbow settles into the hold by
/// about 17 s (goniometer) and the hold ends at about 65 s. The default
/// (no torque) now picks the steady part within 2 s of 17-65 s at both
/// ends, where the old threshold rule ran from the first activity (about
/// 6 s) to past the release (about 70 s).
#[test]
fn hold_rule_finds_the_steady_part_of_carl_2() {
    let Some(emg) = carl_2() else {
        return;
    };
    let params = AnalysisParams::default();
    assert_eq!(params.loaded_part, LoadedPart::Auto);
    let a = analyze(&AnalysisInput::emg(&emg), &params).unwrap();
    assert_eq!(a.part_rule, PartRule::Hold);
    println!(
        "Carl_2 default: {:.2}-{:.2} s, class {:?} (RMS p {:.2e}, MPF p {:.2e})",
        a.span.start_s,
        a.span.end_s,
        a.classification.class,
        a.rms_fit.slope_p_value,
        a.mpf_fit.slope_p_value
    );
    assert!((a.span.start_s - 17.0).abs() <= 2.0, "{:?}", a.span);
    assert!((a.span.end_s - 65.0).abs() <= 2.0, "{:?}", a.span);

    let filtered = preprocess(&emg, &params).unwrap();
    let old = by_envelope(&filtered, 1000.0, &EnvelopeRule::default(), "emg").unwrap();
    println!(
        "Carl_2 threshold rule: {:.2}-{:.2} s",
        old.start_s, old.end_s
    );
    assert!(old.start_s < 10.0 && old.end_s > 67.0, "{old:?}");
}

/// A synthetic hold: rest, a ramp up to a settling phase at 1.6 times the
/// hold's level (moving into position), the hold from 10.5 s to 40 s with
/// its RMS drifting up by 20 % (fatigue), a ramp down and rest. The hold
/// rule lands within 1 s of the hold at both ends; the threshold rule takes
/// the settling phase in.
#[test]
fn hold_rule_finds_a_synthetic_hold_between_ramps() {
    let rate = 1000.0;
    let knots = [
        (0.0, 0.05),
        (3.0, 0.05),
        (4.0, 1.6),
        (10.0, 1.6),
        (10.5, 1.0),
        (40.0, 1.2),
        (42.0, 0.05),
        (46.0, 0.05),
    ];
    let x = modulated_noise(rate, 46.0, 7, |t| piecewise(&knots, t));
    let span = by_hold(&x, rate, &HoldRule::default(), "synthetic").unwrap();
    println!(
        "synthetic hold 10.5-40: hold rule {:.2}-{:.2} s",
        span.start_s, span.end_s
    );
    assert!((span.start_s - 10.5).abs() <= 1.0, "{span:?}");
    assert!((span.end_s - 40.0).abs() <= 1.0, "{span:?}");
    let old = by_envelope(&x, rate, &EnvelopeRule::default(), "synthetic").unwrap();
    assert!(old.start_s < 6.0, "{old:?}");

    // Without the settling phase, the plain trapezoid: ramp 3-6 s, hold 6-30 s, ramp 30-33 s.
    let trapezoid = [
        (0.0, 0.05),
        (3.0, 0.05),
        (6.0, 1.0),
        (30.0, 1.0),
        (33.0, 0.05),
        (36.0, 0.05),
    ];
    let y = modulated_noise(rate, 36.0, 11, |t| piecewise(&trapezoid, t));
    let span = by_hold(&y, rate, &HoldRule::default(), "trapezoid").unwrap();
    println!(
        "trapezoid hold 6-30: hold rule {:.2}-{:.2} s",
        span.start_s, span.end_s
    );
    assert!((span.start_s - 6.0).abs() <= 1.0, "{span:?}");
    assert!((span.end_s - 30.0).abs() <= 1.0, "{span:?}");
}

/// Bad hold-rule parameters and signals are errors, not panics.
#[test]
fn hold_rule_refuses_bad_parameters_and_flat_signals() {
    let x = vec![0.0; 5000];
    assert!(by_hold(&x, 1000.0, &HoldRule::default(), "flat").is_err());
    let y = modulated_noise(1000.0, 5.0, 3, |_| 1.0);
    for rule in [
        HoldRule {
            band: 1.0,
            ..HoldRule::default()
        },
        HoldRule {
            window_s: 0.0,
            ..HoldRule::default()
        },
        HoldRule {
            step_s: f64::NAN,
            ..HoldRule::default()
        },
        HoldRule {
            active_fraction: 1.5,
            ..HoldRule::default()
        },
    ] {
        assert!(
            matches!(
                by_hold(&y, 1000.0, &rule, "noise"),
                Err(EmgError::InvalidParameter { .. })
            ),
            "{rule:?}"
        );
    }
    assert!(by_hold(&y[..100], 1000.0, &HoldRule::default(), "short").is_err());
    // A long recording is searched on at most HOLD_MAX_POINTS envelope points.
    let long = modulated_noise(1000.0, 1500.0, 5, |t| {
        if (100.0..1400.0).contains(&t) {
            1.0
        } else {
            0.05
        }
    });
    let span = by_hold(&long, 1000.0, &HoldRule::default(), "long").unwrap();
    assert!(
        (span.start_s - 100.0).abs() < 2.0 && (span.end_s - 1400.0).abs() < 2.0,
        "{span:?}"
    );
}

/// What the hold rule picks on the other recordings, for the record: on
/// FDI-1 (rest, one abduction from about 1.6 s to 7.5 s, rest) it must lie
/// inside the contraction and cover most of it; Carl_1 is dynamic
/// (flexion-extension cycles of about 2 s from the start to the end), where
/// the rule returns the longest stretch of steady mean activity, most of the
/// recording.
#[test]
fn hold_rule_on_fdi_1_and_carl_1() {
    let Some(fdi) = data("emg/FDI-1.txt") else {
        return;
    };
    let opts = ReadOptions {
        rate_hz: Some(1000.0),
        ..ReadOptions::default()
    };
    let params = AnalysisParams::default();
    for (file, inside, min_len) in [
        (fdi, (1.4, 7.7), 4.5),
        (data("emg/Carl_1.txt").unwrap(), (0.0, 24.9), 15.0),
    ] {
        let rec = read_recording(&file, &opts).unwrap();
        let emg = &rec.channels[0];
        let filtered = preprocess(emg, &params).unwrap();
        let (span, rule) = choose_part(&filtered, emg, None, None, &LoadedPart::Auto).unwrap();
        let old = by_envelope(&filtered, 1000.0, &EnvelopeRule::default(), "emg").unwrap();
        println!(
            "{}: hold rule {:.2}-{:.2} s ({rule:?}); threshold rule {:.2}-{:.2} s",
            file.display(),
            span.start_s,
            span.end_s,
            old.start_s,
            old.end_s
        );
        assert!(
            span.start_s >= inside.0 && span.end_s <= inside.1,
            "{span:?}"
        );
        assert!(span.end_s - span.start_s >= min_len, "{span:?}");
    }
}

/// A synthetic recording with clear fatigue (the generator's fatigue
/// effect: RMS up, MPF down) is classed fatigue under the default test;
/// pure white noise has no significant trend under the default test,
/// while the sign-only rule still forces it into a quadrant.
#[test]
fn luttmann_class_needs_both_slopes_significant() {
    let rate = 1000.0;
    let p = SynthParams {
        fatigue: Some(FatigueEffect::default()),
        ..SynthParams::default()
    };
    let tired = synthesize(&p, &vec![0.4; (60.0 * rate) as usize]).unwrap();
    let ch = Channel::new("synthetic", rate, tired.samples);
    let params = AnalysisParams {
        loaded_part: LoadedPart::Whole,
        ..AnalysisParams::default()
    };
    assert_eq!(params.classify.slope_test, SlopeTest::TTest { alpha: 0.05 });
    let a = analyze(&AnalysisInput::emg(&ch), &params).unwrap();
    assert!(a.rms_fit.slope > 0.0 && a.mpf_fit.slope < 0.0);
    assert_eq!(a.classification.class, LuttmannClass::Fatigue);

    let mut quadrant_by_sign = 0;
    for seed in 1..=4u64 {
        let noise = Channel::new("noise", rate, modulated_noise(rate, 60.0, seed, |_| 1.0));
        let a = analyze(&AnalysisInput::emg(&noise), &params).unwrap();
        println!(
            "noise seed {seed}: RMS p {:.3}, MPF p {:.3}, class {:?}",
            a.rms_fit.slope_p_value, a.mpf_fit.slope_p_value, a.classification.class
        );
        let both = a.rms_fit.slope_p_value < 0.05 && a.mpf_fit.slope_p_value < 0.05;
        assert!(
            !both,
            "seed {seed} gives two significant slopes by chance; pick another"
        );
        assert_eq!(a.classification.class, LuttmannClass::NoSignificantTrend);
        let signs = AnalysisParams {
            classify: ClassifyParams::sign_only(),
            ..params.clone()
        };
        let b = analyze(&AnalysisInput::emg(&noise), &signs).unwrap();
        if b.classification.class != LuttmannClass::NoSignificantTrend {
            quadrant_by_sign += 1;
        }
    }
    assert_eq!(quadrant_by_sign, 4);
}

/// Tones on bin centres (100-sample windows at 1000 Hz, df = 10 Hz): power 1
/// at 100 Hz and 3 at 300 Hz puts three quarters of the power at 300 Hz, so
/// the median is 300 Hz. The first-bin rule gives it exactly; the
/// interpolated rule spreads the 300 Hz bin over 295-305 Hz and crosses half
/// the power a third of the way in, at 300 - 5 + 10/3 Hz. A single tone on a
/// bin centre gives its frequency under both rules (to 1e-9 Hz).
#[test]
fn median_rules_on_analytic_spectra() {
    let (n, rate) = (100usize, 1000.0);
    let tone =
        |f: f64, amp: f64, i: usize| amp * (2.0 * std::f64::consts::PI * f * i as f64 / rate).sin();
    let two: Vec<f64> = (0..n)
        .map(|i| tone(100.0, 1.0, i) + tone(300.0, 3f64.sqrt(), i))
        .collect();
    let one: Vec<f64> = (0..n).map(|i| tone(170.0, 1.0, i)).collect();
    let mut first = SpectralAnalyzer::new(n, rate)
        .unwrap()
        .with_median(MedianRule::FirstBin);
    let mut interp = SpectralAnalyzer::new(n, rate).unwrap();
    assert_eq!(interp.median_rule(), MedianRule::Interpolated);
    let f = first.analyze(&two).unwrap().median_frequency_hz;
    let i = interp.analyze(&two).unwrap().median_frequency_hz;
    assert!((f - 300.0).abs() < 1e-9, "first bin {f}");
    assert!((i - (295.0 + 10.0 / 3.0)).abs() < 1e-9, "interpolated {i}");
    assert!((f - i - 5.0 / 3.0).abs() < 1e-9);
    for a in [&mut first, &mut interp] {
        let m = a.analyze(&one).unwrap().median_frequency_hz;
        assert!((m - 170.0).abs() < 1e-9, "{m}");
    }
    // White noise: the median of a flat spectrum is half of Nyquist (250 Hz);
    // both rules agree to within the 5 % the periodogram's scatter allows.
    let x = modulated_noise(rate, 60.0, 9, |_| 1.0);
    for rule in [MedianRule::Interpolated, MedianRule::FirstBin] {
        let s = window_series(
            &x,
            rate,
            0.0,
            &WindowParams {
                median: rule,
                ..WindowParams::default()
            },
        )
        .unwrap();
        assert_eq!(s.median_rule, rule);
        let m = s.median_frequency_hz.iter().sum::<f64>() / s.len() as f64;
        assert!((m - 250.0).abs() < 12.5, "{rule:?}: {m}");
    }
}

/// Carl_2, 17-65 s: the two median rules give MPF slopes of the same sign;
/// the numbers are printed for the record.
#[test]
fn median_rules_on_carl_2() {
    let Some(emg) = carl_2() else {
        return;
    };
    let mut slopes = Vec::new();
    for rule in [MedianRule::Interpolated, MedianRule::FirstBin] {
        let params = AnalysisParams {
            loaded_part: LoadedPart::Range(Span {
                start_s: 17.0,
                end_s: 65.0,
            }),
            windows: WindowParams {
                median: rule,
                ..WindowParams::default()
            },
            ..AnalysisParams::default()
        };
        let a = analyze(&AnalysisInput::emg(&emg), &params).unwrap();
        println!(
            "Carl_2 17-65 s, {rule:?}: MPF slope {:.5} Hz/s, mean MPF {:.2} Hz",
            a.mpf_fit.slope,
            a.series.median_frequency_hz.iter().sum::<f64>() / a.series.len() as f64
        );
        slopes.push(a.mpf_fit.slope);
    }
    assert!(slopes.iter().all(|s| *s < 0.0), "{slopes:?}");
    assert!(slopes[0] != slopes[1]);
}

/// A text file without a header whose first column is time in seconds: the
/// rate comes from it, it is not a channel, and the recording says so. A
/// sample counter (0, 1, 2, ...) is not taken for time, and a --rate that
/// contradicts the column is an error naming it.
#[test]
fn headerless_time_column_gives_the_rate() {
    let body: String = (0..50)
        .map(|i| format!("{:.4}\t{}\t{}\n", i as f64 / 2000.0, (i * 7) % 13, i % 3))
        .collect();
    let dir = std::env::temp_dir().join(format!("myofatigue-emg-defaults-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("timed.txt");
    std::fs::write(&path, &body).unwrap();
    let rec = read_recording(&path, &ReadOptions::default()).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(rec.channels.len(), 2);
    assert!((rec.channels[0].rate_hz - 2000.0).abs() < 1e-6);
    assert_eq!(rec.channels[0].samples[1], 7.0);
    assert_eq!(
        rec.rate_source,
        RateSource::TimeColumn {
            column: 1,
            detected: true
        }
    );
    assert!(rec.rate_source.describe().contains("recognised as time"));

    let wrong = ReadOptions {
        rate_hz: Some(1000.0),
        ..ReadOptions::default()
    };
    let err = parse_text(Path::new("timed.txt"), body.as_bytes(), &wrong).unwrap_err();
    assert!(err.to_string().contains("column 1"), "{err}");

    let counter: String = (0..50)
        .map(|i| format!("{i}\t{}\n", (i * 7) % 13))
        .collect();
    let err = parse_text(
        Path::new("counter.txt"),
        counter.as_bytes(),
        &ReadOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(err, EmgError::RateUnknown { .. }), "{err}");
    let given = parse_text(Path::new("counter.txt"), counter.as_bytes(), &wrong).unwrap();
    assert_eq!(
        (given.channels.len(), given.rate_source),
        (2, RateSource::Given)
    );

    // The labelled form still works and is not "detected".
    let labelled = format!("time\temg\tx\n{body}");
    let rec = parse_text(
        Path::new("l.txt"),
        labelled.as_bytes(),
        &ReadOptions::default(),
    )
    .unwrap();
    assert_eq!(
        rec.rate_source,
        RateSource::TimeColumn {
            column: 1,
            detected: false
        }
    );
}

fn le16(b: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([b[at], b[at + 1]])
}

/// The gait C3D (Intel, float format): every analog value equals
/// (raw - OFFSET[i]) * SCALE[i] * GEN_SCALE with the raw floats read from
/// the data section here and the parameters as the independent `c3dio`
/// reader reads them, to 1e-9; units are the file's strings.
#[test]
fn c3d_analog_values_follow_the_scaling_formula() {
    let Some(path) = data("c3d/gait_emg_2000hz.c3d") else {
        return;
    };
    let bytes = std::fs::read(&path).unwrap();
    let c3d = parse_c3d(&path, &bytes).unwrap();
    let other = c3dio::C3d::load_path(path.clone()).unwrap();
    let used = c3d.analog.len();
    assert_eq!(c3d.analog_scaling.len(), used);
    let offsets: Vec<f64> = match &other.analog.offset {
        c3dio::analog::AnalogOffset::Signed(o) => o.iter().map(|&v| f64::from(v)).collect(),
        c3dio::analog::AnalogOffset::Unsigned(o) => o.iter().map(|&v| f64::from(v)).collect(),
    };
    let gen = f64::from(other.analog.gen_scale);
    for (j, s) in c3d.analog_scaling.iter().enumerate() {
        assert_eq!(s.scale, f64::from(other.analog.scales[j]), "channel {j}");
        assert_eq!(s.offset, offsets[j], "channel {j}");
        assert_eq!(s.gen_scale, gen);
        assert_eq!(
            c3d.analog[j].unit.as_deref(),
            Some(other.analog.units[j].trim()),
            "channel {j}"
        );
    }
    // Data section: header word 9 (block), 26 points of 4 floats, then
    // 20 samples of 44 floats per frame.
    let data_start = (le16(&bytes, 16) as usize - 1) * 512;
    let per_frame = c3d.analog_per_frame;
    let frame_bytes = c3d.point_count * 16 + used * per_frame * 4;
    let mut worst = 0.0f64;
    for frame in [0usize, 1, 300, c3d.frames - 1] {
        for s in 0..per_frame {
            for (j, offset) in offsets.iter().enumerate().take(used) {
                let at =
                    data_start + frame * frame_bytes + c3d.point_count * 16 + (s * used + j) * 4;
                let raw = f64::from(f32::from_le_bytes([
                    bytes[at],
                    bytes[at + 1],
                    bytes[at + 2],
                    bytes[at + 3],
                ]));
                let expected = (raw - offset) * f64::from(other.analog.scales[j]) * gen;
                let got = c3d.analog[j].samples[frame * per_frame + s];
                worst = worst.max((got - expected).abs());
            }
        }
    }
    assert!(worst < 1e-9, "{worst}");
    let fp = c3d.analog.iter().position(|c| c.label == "FP1_Fx").unwrap();
    assert_eq!(c3d.analog[fp].unit.as_deref(), Some("V"));
}

/// Finds the record of parameter `name` in group `group` and renames it
/// (same length), so that the reader no longer finds it.
fn rename_parameter(bytes: &mut [u8], group: &str, name: &str, new: &str) {
    assert_eq!(name.len(), new.len());
    let param_start = (bytes[0] as usize - 1) * 512;
    let section = &bytes[param_start..param_start + bytes[param_start + 2] as usize * 512];
    let g = group.as_bytes();
    let gid = (0..section.len() - g.len() - 2)
        .find(|&i| {
            section[i] as usize == g.len()
                && (section[i + 1] as i8) < 0
                && &section[i + 2..i + 2 + g.len()] == g
        })
        .map(|i| (section[i + 1] as i8).unsigned_abs())
        .unwrap();
    let n = name.as_bytes();
    let at = (0..section.len() - n.len() - 2)
        .find(|&i| {
            (section[i] as i8).unsigned_abs() as usize == n.len()
                && section[i + 1] == gid
                && &section[i + 2..i + 2 + n.len()] == n
        })
        .unwrap();
    bytes[param_start + at + 2..param_start + at + 2 + n.len()].copy_from_slice(new.as_bytes());
}

/// Missing ANALOG:SCALE, ANALOG:OFFSET or ANALOG:GEN_SCALE in a file with
/// analog channels: an error naming the parameter (the format requires them;
/// no default is assumed).
#[test]
fn c3d_without_scaling_parameters_is_refused() {
    let Some(path) = data("c3d/gait_emg_2000hz.c3d") else {
        return;
    };
    let original = std::fs::read(&path).unwrap();
    for (name, new) in [
        ("SCALE", "SCALX"),
        ("OFFSET", "OFFSEX"),
        ("GEN_SCALE", "GEN_SCALX"),
    ] {
        let mut bytes = original.clone();
        rename_parameter(&mut bytes, "ANALOG", name, new);
        let err = parse_c3d(&path, &bytes).unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains(&format!("ANALOG:{name}")) && msg.contains("missing"),
            "{msg}"
        );
    }
    // The renaming helper leaves a readable file when it renames something unused.
    let mut bytes = original.clone();
    rename_parameter(&mut bytes, "ANALOG", "UNITS", "UNITZ");
    let c3d = parse_c3d(&path, &bytes).unwrap();
    assert!(c3d.analog.iter().all(|c| c.unit.is_none()));
}
