//! Protocols as time functions, and measured boundary conditions.

use myofatigue::protocol::{LoadDemand, LoadedPhase, MeasuredBoundary, Protocol, ProtocolKind};
use std::path::Path;

fn percent(p: &Protocol, t: f64) -> f64 {
    match p.sample(t).load {
        LoadDemand::PercentOfMax(x) => x,
        other => panic!("{other:?}"),
    }
}

/// The alternating protocol holds 60, 30, 50, 40 % for 20 s each and repeats.
#[test]
fn alternating_protocol_cycles_through_its_loads() {
    let p = Protocol::elbow_alternating(200.0);
    for (t, want) in [
        (0.0, 60.0),
        (19.9, 60.0),
        (20.0, 30.0),
        (45.0, 50.0),
        (79.0, 40.0),
        (80.0, 60.0),
        (101.0, 30.0),
    ] {
        assert_eq!(percent(&p, t), want, "t = {t}");
    }
    assert_eq!(p.sample(10.0).driven[0].q_rad, 90f64.to_radians());
}

/// The dynamic protocol moves between 35 and 145 deg at 60 deg/s: a
/// triangle wave with the velocity's sign following the direction, and
/// the load only in the chosen phase.
#[test]
fn dynamic_protocol_is_a_constant_speed_triangle_wave() {
    let p = Protocol::elbow_dynamic(40.0, 20.0);
    let half = 110.0 / 60.0;
    let at = |t: f64| p.sample(t).driven[0].clone();
    assert!((at(0.0).q_rad - 35f64.to_radians()).abs() < 1e-12);
    assert!((at(half / 2.0).q_rad - 90f64.to_radians()).abs() < 1e-9);
    assert!((at(half * 1.5).q_rad - 90f64.to_radians()).abs() < 1e-9);
    assert!((at(1.0).qd_rad_s - 60f64.to_radians()).abs() < 1e-12);
    assert!((at(half + 0.5).qd_rad_s + 60f64.to_radians()).abs() < 1e-12);
    assert_eq!(percent(&p, 0.5), 40.0);
    assert_eq!(p.sample(half + 0.5).load, LoadDemand::Torque(0.0));
    let mut both = p.clone();
    if let ProtocolKind::Dynamic { loaded_phase, .. } = &mut both.kind {
        *loaded_phase = LoadedPhase::Both;
    }
    assert_eq!(percent(&both, half + 0.5), 40.0);
}

/// Bad parameters are refused with the parameter named.
#[test]
fn bad_protocol_parameters_are_refused() {
    let mut p = Protocol::elbow_isometric(250.0, 10.0);
    assert!(p.validate().unwrap_err().to_string().contains("load"));
    p = Protocol::elbow_isometric(50.0, -1.0);
    assert!(p.validate().unwrap_err().to_string().contains("duration"));
    p = Protocol::elbow_dynamic(30.0, 10.0);
    if let ProtocolKind::Dynamic { velocity_deg_s, .. } = &mut p.kind {
        *velocity_deg_s = 0.0;
    }
    assert!(p.validate().unwrap_err().to_string().contains("velocity"));
}

/// A measured file (100 Hz, a 1 Hz angle with 30 Hz noise, force ramp) is
/// low-pass filtered at 10 Hz (the 30 Hz part falls below 5 % of its
/// amplitude, the 1 Hz part keeps 98 %) and interpolated linearly.
#[test]
fn measured_boundary_conditions_are_filtered_and_interpolated() {
    let mut text = String::from("time_s,elbow_flexion_deg,force_n\n");
    for i in 0..=1000 {
        let t = i as f64 / 100.0;
        let angle = 90.0
            + 20.0 * (2.0 * std::f64::consts::PI * t).sin()
            + 5.0 * (2.0 * std::f64::consts::PI * 30.0 * t).sin();
        text.push_str(&format!("{t},{angle},{}\n", 10.0 * t));
    }
    let m = MeasuredBoundary::parse(&text, Path::new("bc.csv")).unwrap();
    assert_eq!(m.coordinates, vec!["elbow_flexion"]);
    assert!((m.duration_s() - 10.0).abs() < 1e-12);
    // Residual against the clean 1 Hz signal, away from the edges.
    let mut worst: f64 = 0.0;
    for i in 200..800 {
        let t = i as f64 / 100.0;
        let clean = 90.0 + 20.0 * (2.0 * std::f64::consts::PI * t).sin();
        worst = worst.max((m.angles_rad[0][i].to_degrees() - clean).abs());
    }
    assert!(worst < 0.05 * 5.0 + 0.02 * 20.0, "{worst}");
    let s = m.at(2.505);
    assert!((s.force_n - 25.05).abs() < 0.05, "{}", s.force_n);
    let (a, b) = (m.angles_rad[0][250], m.angles_rad[0][251]);
    assert!((s.angles[0].1 - 0.5 * (a + b)).abs() < 1e-12);
}

/// The cut-off is 10 Hz itself: a 10 Hz force sine sampled at 1000 Hz
/// comes out of the zero-phase (forward-backward) second-order Butterworth
/// at half its amplitude (-3 dB each way), within 1 %, away from the edges;
/// 5 Hz keeps more, 20 Hz less.
#[test]
fn measured_boundary_low_pass_halves_a_ten_hertz_sine() {
    let amplitude_after = |f_hz: f64| {
        let mut text = String::from("time_s,elbow_flexion_deg,force_n\n");
        for i in 0..=4000 {
            let t = i as f64 / 1000.0;
            let force = 50.0 + 10.0 * (2.0 * std::f64::consts::PI * f_hz * t).sin();
            text.push_str(&format!("{t},90,{force}\n"));
        }
        let m = MeasuredBoundary::parse(&text, Path::new("sine.csv")).unwrap();
        m.force_n[1000..3000]
            .iter()
            .map(|f| (f - 50.0).abs())
            .fold(0.0, f64::max)
            / 10.0
    };
    let at_cutoff = amplitude_after(10.0);
    assert!((at_cutoff - 0.5).abs() < 0.005, "10 Hz gain {at_cutoff}");
    assert!(amplitude_after(5.0) > 0.9);
    assert!(amplitude_after(20.0) < 0.1);
}

/// Broken files give errors naming the file and the line.
#[test]
fn broken_measured_files_name_file_and_line() {
    let cases = [
        ("", "bc.csv:1"),
        ("t,elbow_deg,force_n\n0,1,2\n", "header"),
        ("time_s,elbow,force_n\n0,1,2\n1,1,2\n", "_deg"),
        ("time_s,elbow_deg,force_n\n0,1,2\n0,1,2\n", "bc.csv:3"),
        (
            "time_s,elbow_deg,force_n\n0,1,2\n1,x,2\n",
            "bc.csv:3: column 'elbow_deg'",
        ),
        (
            "time_s,elbow_deg,force_n\n0,1,2\n1,1\n",
            "expected 3 values",
        ),
        ("time_s,elbow_deg,force_n\n0,1,2\n", "two samples"),
    ];
    for (text, needle) in cases {
        let e = MeasuredBoundary::parse(text, Path::new("bc.csv"))
            .unwrap_err()
            .to_string();
        assert!(e.contains(needle), "{text:?}: {e}");
    }
    let e = MeasuredBoundary::read(Path::new("no/such/bc.csv"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("no/such/bc.csv"));
}

/// A protocol's `node` may name several nodes joined by `+` (they share
/// the load): the names are split and trimmed; an empty name or one named
/// twice is refused, naming the parameter.
#[test]
fn several_load_nodes_are_joined_by_plus_and_each_named_once() {
    let with = |node: &str| Protocol {
        node: node.into(),
        ..Protocol::trunk_isometric(50.0, 10.0)
    };
    let p = with("scapula_pad_r + scapula_pad_l");
    p.validate().expect("two nodes");
    assert_eq!(
        p.load_node_names().collect::<Vec<_>>(),
        ["scapula_pad_r", "scapula_pad_l"]
    );
    for bad in ["a+", "+a", "a++b", "a+a"] {
        let e = with(bad).validate().expect_err(bad).to_string();
        assert!(e.contains("node") && e.contains(bad), "{bad}: {e}");
    }
}
