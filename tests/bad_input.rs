//! Bad input from files and parameters ends in an error that names what is
//! wrong, never a panic, an endless loop or an allocation the machine
//! cannot make: protocols (measured boundaries from a session, huge angle
//! ranges and step counts), EMG processing parameters (onset elements,
//! filter edges, notches, calibration tolerance, motion onsets, synthetic
//! signals), C3D parameter dimensions and XML model files.

use std::path::{Path, PathBuf};

use myofatigue::emg::filter::{design_band_pass, design_notches, BandPass, Notch};
use myofatigue::emg::io::{read_recording, Channel, ReadOptions};
use myofatigue::emg::onsets::{
    calibrate_j, detect_onsets, CalibrationParams, OnsetParams, TimeRange,
};
use myofatigue::emg::synth::{
    excitation_profile, mvc_recording, synthesize, Contraction, MvcRecording, SynthParams,
};
use myofatigue::emg::EmgError;
use myofatigue::emg::{by_steady_angle, SteadyAngleRule};
use myofatigue::emg::{motion_onsets, MotionOnsetParams};
use myofatigue::import::{import_mjcf_text, import_osim_text, ImportOptions};
use myofatigue::model::ModelError;
use myofatigue::protocol::{MeasuredBoundary, Protocol, ProtocolKind};
use myofatigue::sim::{SimConfig, Simulation};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("myofatigue-bad-input-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// A measured boundary that did not come from a file (a saved session) and
/// whose series do not match its times is refused by `Protocol::validate`
/// and by the simulation's set-up, naming the series, instead of indexing
/// past the end when the first step samples it.
#[test]
fn measured_boundary_with_short_series_is_refused() {
    let good = MeasuredBoundary {
        source: PathBuf::from("bc.csv"),
        coordinates: vec!["elbow_flexion".into()],
        times_s: vec![0.0, 1.0],
        angles_rad: vec![vec![1.5, 1.5]],
        force_n: vec![10.0, 10.0],
        translations_in_radians: false,
    };
    let cases = [
        (
            MeasuredBoundary {
                angles_rad: vec![vec![1.5]],
                ..good.clone()
            },
            "elbow_flexion",
        ),
        (
            MeasuredBoundary {
                force_n: vec![10.0],
                ..good.clone()
            },
            "force_n",
        ),
        (
            MeasuredBoundary {
                angles_rad: vec![],
                ..good.clone()
            },
            "angle series",
        ),
        (
            MeasuredBoundary {
                times_s: vec![1.0, 0.0],
                ..good.clone()
            },
            "increase",
        ),
    ];
    for (bc, needle) in cases {
        let mut protocol = Protocol::elbow_isometric(50.0, 1.0);
        protocol.kind = ProtocolKind::Measured(bc);
        let e = protocol.validate().unwrap_err().to_string();
        assert!(e.contains(needle), "{needle}: {e}");
        let config = SimConfig {
            protocol,
            ..SimConfig::elbow_isometric(50.0, 1.0)
        };
        let Err(e) = Simulation::new(config) else {
            panic!("{needle}: accepted")
        };
        let e = e.to_string();
        assert!(e.contains(needle), "{needle}: {e}");
    }
    let mut protocol = Protocol::elbow_isometric(50.0, 1.0);
    protocol.kind = ProtocolKind::Measured(good);
    protocol.validate().unwrap();
}

/// A boundary-condition file whose samples span less time than gives a
/// finite sampling rate is refused with its name, before the filter design.
#[test]
fn measured_boundary_file_with_a_vanishing_time_span_is_refused() {
    let text = "time_s,elbow_flexion_deg,force_n\n0,90,10\n1e-309,90,10\n";
    let e = MeasuredBoundary::parse(text, Path::new("tiny.csv"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("tiny.csv") && e.contains("sampling rate"), "{e}");
}

/// A dynamic range or an angle beyond a full turn is refused (a huge range
/// would have built a maximum-torque table of ~1e299 poses), and so is a
/// run of more steps than a history may hold (`MAX_STEPS`).
#[test]
fn huge_angles_and_step_counts_are_refused() {
    for (from, to) in [(0.0, 1e300), (-1e308, 1e308), (0.0, 361.0)] {
        let p = Protocol::elbow_dynamic(50.0, 10.0);
        let p = Protocol {
            kind: match p.kind {
                ProtocolKind::Dynamic {
                    velocity_deg_s,
                    load_percent,
                    loaded_phase,
                    unloaded_torque_n_m,
                    ..
                } => ProtocolKind::Dynamic {
                    from_deg: from,
                    to_deg: to,
                    velocity_deg_s,
                    load_percent,
                    loaded_phase,
                    unloaded_torque_n_m,
                },
                other => other,
            },
            ..p
        };
        let e = p.validate().unwrap_err().to_string();
        assert!(e.contains("range") && e.contains("360"), "{e}");
    }
    let e = Protocol::elbow_isometric(50.0, 10.0);
    let e = Protocol {
        kind: ProtocolKind::Isometric {
            angle_deg: 1e9,
            load_percent: 50.0,
        },
        ..e
    }
    .validate()
    .unwrap_err()
    .to_string();
    assert!(e.contains("angle"), "{e}");

    for duration_s in [1e18, 1e300] {
        let config = SimConfig::elbow_isometric(50.0, duration_s);
        let Err(e) = Simulation::new(config) else {
            panic!("{duration_s} s: accepted")
        };
        let e = e.to_string();
        assert!(e.contains("steps"), "{e}");
    }
    // The limit itself is a long trial, not a short one.
    let long = SimConfig {
        dt_s: 1.0,
        ..SimConfig::elbow_isometric(50.0, 36_000.0)
    };
    assert_eq!(Simulation::new(long).unwrap().total_steps(), 36_001);
}

/// Onset closing and opening elements longer than the recording are
/// refused by name (1e16 s used to wrap the padding length and panic).
#[test]
fn onset_elements_longer_than_the_signal_are_refused() {
    let x: Vec<f64> = (0..2000).map(|i| (i as f64 * 0.3).sin()).collect();
    let baseline = TimeRange {
        from_s: 0.0,
        to_s: 0.5,
    };
    for (params, name) in [
        (
            OnsetParams {
                closing_s: 1e16,
                ..OnsetParams::default()
            },
            "closing_s",
        ),
        (
            OnsetParams {
                min_burst_s: 3.0,
                ..OnsetParams::default()
            },
            "min_burst_s",
        ),
    ] {
        let e = detect_onsets(&x, 1000.0, baseline, 3.0, &params, "ch").unwrap_err();
        assert!(
            matches!(&e, EmgError::InvalidParameter { name: n, .. } if n == name),
            "{e}"
        );
        let e = calibrate_j(
            &x,
            1000.0,
            baseline,
            &params,
            &CalibrationParams::default(),
            "ch",
        )
        .unwrap_err();
        assert!(e.to_string().contains(name), "{e}");
    }
}

/// The calibration's bisection ends even with a tolerance below the float
/// spacing (it used to loop for ever once `mid` stopped moving) and still
/// finds the two contractions of a synthetic MVC recording.
#[test]
fn onset_calibration_ends_with_a_tolerance_below_float_spacing() {
    let params = SynthParams {
        seed: 3,
        ..SynthParams::default()
    };
    let m = mvc_recording(&params, &MvcRecording::default()).unwrap();
    let c = calibrate_j(
        &m.samples,
        m.rate_hz,
        TimeRange {
            from_s: 0.0,
            to_s: 2.0,
        },
        &OnsetParams::default(),
        &CalibrationParams {
            tolerance: 1e-300,
            ..CalibrationParams::default()
        },
        "synthetic",
    )
    .unwrap();
    assert_eq!(c.detection.onsets_s().len(), 2);
}

/// Band edges and low-pass cut-offs that round to 0 Hz in the filter design
/// (sci-rs asserts on them) are refused with the band, as is a notch whose
/// harmonics would number in the billions.
#[test]
fn filter_edges_near_zero_and_endless_notches_are_refused() {
    let e = design_band_pass(
        &BandPass {
            low_hz: 5e-324,
            high_hz: 450.0,
            order: 4,
        },
        1000.0,
    )
    .unwrap_err();
    assert!(matches!(e, EmgError::BandAboveNyquist { .. }), "{e}");
    let e = myofatigue::emg::filter::design_low_pass(1e-300, 2, 1000.0).unwrap_err();
    assert!(matches!(e, EmgError::BandAboveNyquist { .. }), "{e}");
    let e = myofatigue::emg::filter::design_low_pass(1.0, 2, f64::INFINITY).unwrap_err();
    assert!(matches!(e, EmgError::BandAboveNyquist { .. }), "{e}");
    let e = design_notches(
        &Notch {
            base_hz: 1e-9,
            ..Notch::default()
        },
        450.0,
        1000.0,
    )
    .unwrap_err();
    assert!(e.to_string().contains("harmonics"), "{e}");
    // The power-line case still builds its seven sections.
    assert_eq!(
        design_notches(&Notch::default(), 450.0, 1000.0)
            .unwrap()
            .len(),
        7
    );
}

/// An angle channel whose low-passed values overflow is refused by the
/// steady-angle rule, naming the channel.
#[test]
fn steady_angle_rule_refuses_an_overflowing_angle() {
    let samples: Vec<f64> = (0..3000)
        .map(|i| if i % 2 == 0 { 1.7e308 } else { -1.7e308 })
        .collect();
    let angle = Channel::new("elbow angle", 1000.0, samples);
    let e = by_steady_angle(&angle, &SteadyAngleRule::default()).unwrap_err();
    assert!(e.to_string().contains("elbow angle"), "{e}");
}

/// Motion onsets with rest and smoothing lengths far beyond the recording
/// give the same answer as lengths equal to it (the index arithmetic used
/// to overflow: a panic in debug builds, wrapped arithmetic in release).
#[test]
fn motion_onsets_with_huge_lengths_match_whole_signal_lengths() {
    let angle: Vec<f64> = (0..4000)
        .map(|i| 60.0 * (i as f64 / 1000.0 * std::f64::consts::PI).sin())
        .collect();
    let huge = MotionOnsetParams {
        min_rest_s: 1e300,
        smoothing_s: 1e300,
        ..MotionOnsetParams::default()
    };
    let whole = MotionOnsetParams {
        min_rest_s: 4.001,
        smoothing_s: 8.0,
        ..MotionOnsetParams::default()
    };
    assert_eq!(
        motion_onsets(&angle, 1000.0, &huge).unwrap(),
        motion_onsets(&angle, 1000.0, &whole).unwrap()
    );
}

/// Synthetic signals: a profile of more samples than a recording may hold
/// and motor units firing faster than the sampling rate are refused.
#[test]
fn synthetic_signals_refuse_endless_sizes() {
    let c = Contraction {
        start_s: 0.0,
        duration_s: 1.0,
        level: 0.5,
        ramp_s: 0.1,
    };
    let e = excitation_profile(1e300, 1000.0, &[c]).unwrap_err();
    assert!(e.to_string().contains("samples"), "{e}");
    let mut params = SynthParams::default();
    params.pool.max_rate_hz = 10.0 * params.rate_hz;
    let e = synthesize(&params, &[0.5; 100]).unwrap_err();
    assert!(e.to_string().contains("max_rate_hz"), "{e}");
}

/// A C3D parameter whose dimensions multiply past the address space is an
/// error naming the file (the product used to overflow: a panic in debug
/// builds; release builds wrapped it and failed later by luck).
#[test]
fn c3d_parameter_dimensions_that_overflow_are_an_error() {
    let src = Path::new("../shared/data/c3d/gait_emg_2000hz.c3d");
    if !src.exists() {
        eprintln!("../shared/data is absent; skipping");
        return;
    }
    let mut bytes = std::fs::read(src).unwrap();
    // The parameter section starts at the block the header's first byte
    // names; records follow its 4-byte header: name length, id, name,
    // offset to the next record (i16), then for a parameter (id > 0)
    // type, number of dimensions and the dimensions.
    let start = (bytes[0] as usize - 1) * 512;
    let mut at = start + 4;
    let body = loop {
        let name_len = (bytes[at] as i8).unsigned_abs() as usize;
        let id = bytes[at + 1] as i8;
        let offset_at = at + 2 + name_len;
        let next = i16::from_le_bytes([bytes[offset_at], bytes[offset_at + 1]]);
        if id > 0 {
            break offset_at + 2;
        }
        assert!(next > 0, "no parameter record found");
        at = offset_at + next as usize;
    };
    bytes[body] = 4;
    bytes[body + 1] = 9;
    for d in 0..9 {
        bytes[body + 2 + d] = 255;
    }
    let path = scratch("overflowing-dims.c3d");
    std::fs::write(&path, &bytes).unwrap();
    let e = read_recording(&path, &ReadOptions::default()).unwrap_err();
    assert!(
        matches!(&e, EmgError::C3dFormat { path: p, .. } if p == &path),
        "{e}"
    );
}

/// XML model files nested deeper than `MAX_XML_DEPTH` are refused with
/// file and line before the importers walk them (a hostile file could
/// otherwise exhaust the stack), and an OpenSim coupler that couples a
/// coordinate to itself is an error naming it.
#[test]
fn deeply_nested_xml_and_self_couplings_are_refused() {
    let depth = 300;
    let mut text = String::from("<mujoco model=\"deep\">\n<worldbody>\n");
    for k in 0..depth {
        text.push_str(&format!("<body name=\"b{k}\">\n"));
    }
    for _ in 0..depth {
        text.push_str("</body>\n");
    }
    text.push_str("</worldbody>\n</mujoco>\n");
    let Err(e) = import_mjcf_text(&text, Path::new("deep.xml"), &ImportOptions::default()) else {
        panic!("deep.xml accepted")
    };
    match &e {
        ModelError::Syntax {
            file,
            line,
            message,
        } => {
            assert_eq!(file, "deep.xml");
            assert!(message.contains("nested"), "{message}");
            assert!(*line > 250, "line {line}");
        }
        other => panic!("{other}"),
    }

    let osim = std::fs::read_to_string("tests/fixtures/osim_features.osim").unwrap();
    let selfish = osim.replace(
        "<independent_coordinate_names>ankle_angle</independent_coordinate_names>",
        "<independent_coordinate_names>mtp_angle</independent_coordinate_names>",
    );
    assert_ne!(selfish, osim);
    let Err(e) = import_osim_text(
        &selfish,
        Path::new("selfish.osim"),
        &ImportOptions::default(),
    ) else {
        panic!("selfish.osim accepted")
    };
    let e = e.to_string();
    assert!(e.contains("mtp_angle") && e.contains("itself"), "{e}");
}

fn myofatigue(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_myofatigue"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A fresh folder of its own for one test.
fn folder(name: &str) -> PathBuf {
    let dir = scratch(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Temporary files left in `dir` (`.NAME.XXXXXX.tmp`).
fn temporaries(dir: &Path) -> Vec<PathBuf> {
    myofatigue::atomic::leftover_temporaries(dir).unwrap()
}

/// Outputs replace only writable regular files that are not inputs:
/// `--out` at a folder, at /dev/null (a device) or at a read-only file is
/// refused, naming the path and why, and leaves it as it was; an output that
/// is the command's own input (`emg analyze rec.txt --csv rec.txt`, here
/// through a second spelling of the path) is refused and the recording kept.
#[test]
fn outputs_never_replace_devices_folders_read_only_files_or_inputs() {
    let dir = folder("outputs");
    let short = ["simulate", "--duration", "0.05", "--out"];
    let run = |out: &Path| {
        let mut args = short.to_vec();
        let out = out.to_str().unwrap().to_string();
        args.push(&out);
        myofatigue(&args)
    };
    let o = run(&dir);
    assert!(
        !o.status.success() && stderr(&o).contains("is a folder"),
        "{}",
        stderr(&o)
    );
    #[cfg(unix)]
    {
        let o = run(Path::new("/dev/null"));
        assert!(
            !o.status.success() && stderr(&o).contains("not a regular file"),
            "{}",
            stderr(&o)
        );
        assert!(std::fs::metadata("/dev/null")
            .unwrap()
            .file_type()
            .is_char_device_like());
    }
    let locked = dir.join("locked.csv");
    std::fs::write(&locked, "keep").unwrap();
    let mut p = std::fs::metadata(&locked).unwrap().permissions();
    p.set_readonly(true);
    std::fs::set_permissions(&locked, p).unwrap();
    let o = run(&locked);
    assert!(
        !o.status.success() && stderr(&o).contains("read-only"),
        "{}",
        stderr(&o)
    );
    assert_eq!(std::fs::read_to_string(&locked).unwrap(), "keep");

    let rec = dir.join("rec.txt");
    let text: String = (0..2000)
        .map(|i| format!("{}\n", ((i as f64) * 0.7).sin()))
        .collect();
    std::fs::write(&rec, &text).unwrap();
    let again = dir.join(".").join("rec.txt");
    let o = myofatigue(&[
        "emg",
        "analyze",
        rec.to_str().unwrap(),
        "--channel",
        "1",
        "--rate",
        "1000",
        "--whole",
        "--csv",
        again.to_str().unwrap(),
    ]);
    assert!(
        !o.status.success() && stderr(&o).contains("same file as the input"),
        "{}",
        stderr(&o)
    );
    assert_eq!(std::fs::read_to_string(&rec).unwrap(), text);
    assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
}

#[cfg(unix)]
trait CharDevice {
    fn is_char_device_like(&self) -> bool;
}
#[cfg(unix)]
impl CharDevice for std::fs::FileType {
    fn is_char_device_like(&self) -> bool {
        use std::os::unix::fs::FileTypeExt;
        self.is_char_device()
    }
}

/// Inputs are regular files of bounded size: a model, recording or
/// boundary file at /dev/zero (endless) is refused before reading, naming
/// it; a recording above `--max-input-mb` is refused with the limit and how
/// to raise it.
#[test]
fn endless_and_oversized_inputs_are_refused_before_reading() {
    #[cfg(unix)]
    for args in [
        &["simulate", "--model", "/dev/zero"][..],
        &["emg", "info", "/dev/zero"][..],
        &["simulate", "--protocol", "measured", "--bc", "/dev/zero"][..],
    ] {
        let o = myofatigue(args);
        let e = stderr(&o);
        assert!(
            !o.status.success() && e.contains("/dev/zero") && e.contains("character device"),
            "{args:?}: {e}"
        );
    }
    let dir = folder("inputs");
    let big = dir.join("big.txt");
    std::fs::write(&big, "0.5\n".repeat(300_000)).unwrap();
    let o = myofatigue(&["--max-input-mb", "1", "emg", "info", big.to_str().unwrap()]);
    let e = stderr(&o);
    assert!(
        !o.status.success() && e.contains("above the 1 MiB limit") && e.contains("--max-input-mb"),
        "{e}"
    );
}

/// Interrupted while writing its output (SIGINT or SIGTERM), `simulate`
/// removes its temporary file, keeps the old target whole and exits with
/// 130.
#[cfg(unix)]
#[test]
fn an_interrupted_write_leaves_the_old_file_and_no_temporary() {
    for signal in [libc_signal::INT, libc_signal::TERM] {
        let dir = folder(&format!("signal-{signal}"));
        let out = dir.join("run.csv");
        std::fs::write(&out, "old").unwrap();
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_myofatigue"))
            .args([
                "simulate",
                "--duration",
                "1500",
                "--fatigue",
                "none",
                "--out",
            ])
            .arg(&out)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .expect("spawn");
        let start = std::time::Instant::now();
        while temporaries(&dir).is_empty() && start.elapsed().as_secs() < 120 {
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        assert!(!temporaries(&dir).is_empty(), "the write never started");
        std::process::Command::new("kill")
            .args([&format!("-{signal}"), &child.id().to_string()])
            .status()
            .expect("kill");
        let status = child.wait().expect("wait");
        assert_eq!(status.code(), Some(130), "{signal}: {status:?}");
        assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
        assert_eq!(std::fs::read_to_string(&out).unwrap(), "old");
    }
}

#[cfg(unix)]
mod libc_signal {
    pub const INT: &str = "INT";
    pub const TERM: &str = "TERM";
}

/// Negative numbers are flag values: `--rate -1` reaches the rate's own
/// check (it used to be "unexpected argument").
#[test]
fn negative_numbers_are_flag_values() {
    let dir = folder("negative");
    let rec = dir.join("rec.txt");
    std::fs::write(&rec, "0.1\n0.2\n0.3\n").unwrap();
    let o = myofatigue(&["emg", "info", rec.to_str().unwrap(), "--rate", "-1"]);
    let e = stderr(&o);
    assert!(
        !o.status.success() && e.contains("-1 is not a positive sampling rate"),
        "{e}"
    );
}

/// A run whose recruitment truly cannot be solved any more (90 % with the
/// activity bound on: the tired flexors cannot supply the moment) stops
/// with the steps before it kept: `--out` holds them, the summary says "cut
/// short", the error names the time and the failed step's reason once (not
/// repeated), and the exit status is 1.
#[test]
fn a_run_that_cannot_go_on_keeps_and_writes_its_history() {
    let dir = folder("cut-short");
    let out = dir.join("run.csv");
    // With activity bounded by 1 the tiring flexors can no longer hold 90 %
    // after about 34 s: that step has no solution at all.
    let o = myofatigue(&[
        "simulate",
        "--upper-bound",
        "--load",
        "90",
        "--duration",
        "200",
        "--out",
        out.to_str().unwrap(),
    ]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.contains("the run was cut short at t = "), "{e}");
    assert!(e.contains(&format!("is in {}", out.display())), "{e}");
    assert_eq!(e.matches("cannot be balanced").count(), 1, "{e}");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("(cut short: the protocol runs 200.00 s)"),
        "{stdout}"
    );
    let rows = std::fs::read_to_string(&out).unwrap().lines().count();
    assert!(rows > 3_000, "{rows} rows");
}

/// An output that cannot be written is said before the work starts:
/// `validate --out missing/dir/x.md` fails at once (it used to run every
/// trial first), naming the folder.
#[test]
fn an_unwritable_output_is_refused_before_the_work() {
    let dir = folder("unwritable");
    let out = dir.join("missing").join("x.md");
    let o = myofatigue(&["validate", "--out", out.to_str().unwrap()]);
    let e = stderr(&o);
    assert!(
        !o.status.success()
            && e.contains("cannot create a file in the folder")
            && e.contains("does not exist"),
        "{e}"
    );
    // The report is printed when the trials are done: nothing was printed.
    assert!(o.stdout.is_empty(), "it ran the trials first");
}

/// An unknown `WGPU_BACKEND` is named in the error with the names wgpu
/// knows (it used to print the empty set `Backends(0x0)`).
#[test]
fn an_unknown_graphics_backend_is_named() {
    let dir = folder("backend");
    let out = dir.join("frame.png");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_myofatigue"))
        .args(["render", "--size", "64x64", "--out"])
        .arg(&out)
        .env("WGPU_BACKEND", "nonsense")
        .output()
        .expect("the binary runs");
    let e = stderr(&o);
    assert!(
        !o.status.success() && e.contains("WGPU_BACKEND='nonsense' names no graphics backend"),
        "{e}"
    );
    assert!(!e.contains("Backends(0x0)"), "{e}");
    assert!(!out.exists());
}

/// The fatigue-rate fit and the regressions refuse what they cannot fit
/// instead of panicking or printing `inf`/`NaN`: loads of 1e308 whose sums
/// overflow (this panicked inside statrs), a negative load, slopes of 1e200;
/// on the command line the same pairs exit with an error (not 101), and
/// `--alpha NaN` is refused by the flag's parser.
#[test]
fn rate_fits_refuse_overflowing_negative_and_nan_values() {
    use myofatigue::emg::linear_regression;
    use myofatigue::emg::{fit_rate, RatePoint};
    let pair = |load_pct, slope_pct_per_s| RatePoint {
        load_pct,
        slope_pct_per_s,
    };
    let e = fit_rate(&[pair(50.0, 1e308), pair(30.0, -1e308)])
        .expect_err("overflow")
        .to_string();
    assert!(e.contains("too large"), "{e}");
    let e = fit_rate(&[pair(-50.0, 0.1), pair(30.0, 0.05)])
        .expect_err("negative load")
        .to_string();
    assert!(e.contains("-50 % is negative"), "{e}");
    let e = linear_regression(&[0.0, 1.0, 2.0], &[1e200, -1e200, 1e200], "slopes")
        .expect_err("overflow")
        .to_string();
    assert!(e.contains("too large"), "{e}");
    let e = linear_regression(&[0.0, 0.0495, 0.1], &[1.0, f64::NAN, 2.0], "MPF")
        .expect_err("NaN")
        .to_string();
    assert!(
        e.contains("x = 0.0495, y = NaN") && !e.contains("Some("),
        "{e}"
    );

    let o = myofatigue(&[
        "emg",
        "fit-rate",
        "--pair",
        "50,1e308",
        "--pair",
        "30,-1e308",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("too large"), "{}", stderr(&o));
    let o = myofatigue(&[
        "emg",
        "analyze",
        "x.txt",
        "--channel",
        "1",
        "--alpha",
        "NaN",
    ]);
    assert!(
        !o.status.success() && stderr(&o).contains("significance level"),
        "{}",
        stderr(&o)
    );
}

/// A time column that goes wrong is reported at the line where it does
/// (it always cited line 1): a step backwards on line 5, an uneven step on
/// line 4, a missing time on line 3 (a header on line 1).
#[test]
fn time_column_errors_cite_the_line_where_the_column_goes_wrong() {
    let dir = folder("time-column");
    for (name, body, line) in [
        (
            "back.txt",
            "time,emg\n0.000,1\n0.001,2\n0.002,3\n0.0015,4\n0.003,5\n",
            5,
        ),
        (
            "uneven.txt",
            "time,emg\n0.000,1\n0.001,2\n0.0035,3\n0.0045,4\n0.0055,5\n",
            4,
        ),
        (
            "missing.txt",
            "time,emg\n0.000,1\n,2\n0.002,3\n0.003,4\n",
            3,
        ),
    ] {
        let path = dir.join(name);
        std::fs::write(&path, body).unwrap();
        let e = read_recording(&path, &ReadOptions::default())
            .expect_err(name)
            .to_string();
        assert!(
            e.contains(&format!("{}, line {line}:", path.display())),
            "{name}: {e}"
        );
    }
}

/// A supported coordinate the model lacks is an error naming it and the
/// model's coordinates (`--supported NOPE` used to be ignored, and the
/// shoulder then took the load: 87.11 instead of 94.93 N m).
#[test]
fn a_supported_coordinate_the_model_lacks_is_refused() {
    let o = myofatigue(&["simulate", "--supported", "NOPE", "--duration", "1"]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(
        e.contains("'NOPE'") && e.contains("does not have") && e.contains("elbow_flexion"),
        "{e}"
    );
}

/// A boundary-condition file sets the run's length: without --duration the
/// whole file runs (a file longer than 92 s used to be cut to 92 s without
/// notice), and a --duration longer than the file is refused naming both
/// (it used to run the file's 3 s as if asked for them).
#[test]
fn a_boundary_condition_file_sets_the_length_of_the_run() {
    let dir = folder("bc-length");
    let bc = dir.join("bc.csv");
    let mut text = String::from("time_s,elbow_flexion_deg,force_n\n");
    for i in 0..=1200 {
        let t = i as f64 / 10.0;
        text.push_str(&format!("{t},90,50\n"));
    }
    std::fs::write(&bc, text).unwrap();
    let csv = dir.join("run.csv");
    let bc_arg = bc.to_str().unwrap();
    let o = myofatigue(&[
        "simulate",
        "--protocol",
        "measured",
        "--bc",
        bc_arg,
        "--dt",
        "0.5",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let last = std::fs::read_to_string(&csv).unwrap();
    let t_end: f64 = last
        .lines()
        .last()
        .and_then(|l| l.split(',').next())
        .and_then(|t| t.parse().ok())
        .unwrap();
    assert!((t_end - 120.0).abs() < 1e-9, "ran to {t_end} s");
    let o = myofatigue(&[
        "simulate",
        "--protocol",
        "measured",
        "--bc",
        bc_arg,
        "--duration",
        "500",
    ]);
    let e = stderr(&o);
    assert!(!o.status.success(), "{e}");
    assert!(
        e.contains("--duration 500 s is longer") && e.contains("bc.csv") && e.contains("120"),
        "{e}"
    );
}

/// Protocol angles beyond a coordinate's range are used as given (as
/// OpenSim's inverse dynamics uses such a motion) and said: the study's
/// dynamic elbow protocol (35-145 deg) passes the arm's elbow range
/// (0-130 deg, MoBL), and an isometric hold at 90 deg is inside it.
#[test]
fn angles_beyond_a_coordinate_range_are_noted() {
    use myofatigue::sim::trials::StudyTrial;
    let sim = Simulation::new(StudyTrial::ElbowDynamic.config(0.1)).unwrap();
    let notes = sim.notes();
    assert_eq!(notes.len(), 1, "{notes:?}");
    let n = &notes[0];
    assert!(
        n.contains("'elbow_flexion'")
            && n.contains("35.0000 to 145.0000 deg")
            && n.contains("0.0000 to 130.0000 deg"),
        "{n}"
    );
    let sim = Simulation::new(StudyTrial::ElbowIsometric.config(0.1)).unwrap();
    assert!(sim.notes().is_empty(), "{:?}", sim.notes());

    let mut config = StudyTrial::ElbowIsometric.config(0.1);
    config.protocol = Protocol::elbow_isometric(20.0, 1.0);
    if let ProtocolKind::Isometric { angle_deg, .. } = &mut config.protocol.kind {
        *angle_deg = 300.0;
    }
    let sim = Simulation::new(config).unwrap();
    assert!(
        sim.notes().len() == 1 && sim.notes()[0].contains("goes to 300.0000 deg"),
        "{:?}",
        sim.notes()
    );
    // The command line says it on stderr and runs.
    let o = myofatigue(&[
        "simulate",
        "--angle",
        "300",
        "--duration",
        "0.2",
        "--dt",
        "0.1",
    ]);
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    assert!(
        e.contains("note: coordinate 'elbow_flexion' goes to 300.0000 deg"),
        "{e}"
    );
}

/// A pose beyond a full turn is refused naming the coordinate (it used to
/// be drawn as given); one beyond the range but within a turn is drawn and
/// noted.
#[test]
fn a_pose_beyond_a_full_turn_is_refused_and_beyond_the_range_noted() {
    let model = myofatigue::model::load_builtin("arm").unwrap();
    let e = model
        .pose_from_degrees(&[("elbow_flexion".into(), 500.0)])
        .unwrap_err();
    assert!(matches!(e, ModelError::PoseValue { .. }), "{e:?}");
    let text = e.to_string();
    assert!(
        text.contains("'elbow_flexion'") && text.contains("500"),
        "{text}"
    );
    let q = model
        .pose_from_degrees(&[("elbow_flexion".into(), 140.0)])
        .unwrap();
    let notes = model.range_notes(&q);
    assert!(
        notes.len() == 1 && notes[0].contains("'elbow_flexion' goes to 140.0000 deg"),
        "{notes:?}"
    );
    let q = model
        .pose_from_degrees(&[("elbow_flexion".into(), 90.0)])
        .unwrap();
    assert!(model.range_notes(&q).is_empty());
}
