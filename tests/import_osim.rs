//! OpenSim import: the 6-muscle arm and its static optimisation against
//! OpenSim's, custom joints with splines, coupler constraints, conditional
//! and moving path points, wrap objects, the report of unsupported forces,
//! and errors with file and line for broken or truncated files.

use glam::DVec3;
use myofatigue::dynamics::{equilibrium, MotionState};
use myofatigue::import::{import_osim, import_osim_text, ImportOptions};
use myofatigue::model::{
    kinematics::{moment_arm_numeric, muscle_path, total_moment_arm_numeric, total_moment_arms},
    moment_arms, muscle_length, CouplingMode, CubicSpline, LoadFrame, ModelError, NodeLoad, Pose,
    ScalarFunction, SplineEnds,
};
use myofatigue::recruitment::{solve, Criterion, RecruitmentOptions, RecruitmentProblem};
use std::path::Path;

const DIR: &str = "../shared/data/opensim";
const FEATURES: &str = "tests/fixtures/osim_features.osim";

fn present(p: &str) -> bool {
    if Path::new(p).exists() {
        true
    } else {
        eprintln!("{p} not found: skipping");
        false
    }
}

/// The arm imports with its 2 pin joints (ranges in radians), 6 muscles
/// with OpenSim's max isometric forces, gravity and the prescribed hand
/// force as a node with a default load; Millard and Thelen variants agree.
#[test]
fn arm2dof_imports_bodies_joints_muscles_and_the_hand_load() {
    if !present(DIR) {
        return;
    }
    for file in [
        "arm2dof_Millard.osim",
        "arm2dof_Thelen.osim",
        "arm2dof_Millard_minact0.osim",
    ] {
        let imp = import_osim(&Path::new(DIR).join(file), &ImportOptions::default()).unwrap();
        let m = &imp.model;
        assert_eq!(m.segments.len(), 3, "{file}");
        assert_eq!(m.coordinates.len(), 2);
        let s = &m.coordinates[m.coordinate_index("shoulder_flex").unwrap()];
        assert_eq!(s.range_rad, Some((-1.5, 3.0)));
        let f0: Vec<f64> = m.muscles.iter().map(|mu| mu.strength_n).collect();
        assert_eq!(f0, [624.3, 987.3, 798.5, 624.3, 1142.6, 259.9]);
        assert_eq!(m.gravity_m_s2, DVec3::new(0.0, -9.80665, 0.0));
        let node = m.node_index("hand_load").expect("hand node");
        assert_eq!(m.nodes[node].position_m, DVec3::new(0.0, -0.25, 0.0));
        assert_eq!(m.default_loads[0].force_n, DVec3::new(0.0, -20.0, 0.0));
        assert_eq!(m.default_loads[0].frame, LoadFrame::Global);
        assert_eq!(m.segments[2].mass_kg, 1.2);
    }
}

/// Static optimisation of the arm at shoulder 0 deg, elbow 90 deg with
/// 20 N down at the hand, the minimum activations left out (none given to
/// the problem), matches OpenSim's on the `_minact0` file within 0.1 %
/// (with them: `tests/recruitment_min_activation.rs`): p = 2 gives
/// BIClong 78.256, BRA 96.744, DELTant 139.455 N; p = 3 gives 74.604,
/// 101.844, 141.581 N; the other muscles stay at 0.
#[test]
fn arm2dof_static_optimisation_matches_opensim() {
    if !present(DIR) {
        return;
    }
    let m = import_osim(
        &Path::new(DIR).join("arm2dof_Millard.osim"),
        &ImportOptions::default(),
    )
    .unwrap()
    .model;
    let q = m
        .pose_from_degrees(&[("shoulder_flex".into(), 0.0), ("elbow_flex".into(), 90.0)])
        .unwrap();
    let load = NodeLoad {
        node: m.node_index("hand_load").unwrap(),
        force_n: DVec3::new(0.0, -20.0, 0.0),
        torque_n_m: DVec3::ZERO,
        frame: LoadFrame::Global,
    };
    let eq = equilibrium(&m, &MotionState::at_rest(q), &[load]).unwrap();
    let strengths: Vec<f64> = m.muscles.iter().map(|mu| mu.strength_n).collect();
    let problem = RecruitmentProblem {
        coordinate_names: &eq.coordinate_names,
        muscle_names: &eq.muscle_names,
        moment_arms_m: &eq.moment_arms_m,
        required_n_m: &eq.required_n_m,
        strengths_n: &strengths,
        min_activities: &[],
    };
    for (p, expected) in [
        (2.0, [78.256, 96.744, 139.455]),
        (3.0, [74.604, 101.844, 141.581]),
    ] {
        let options = RecruitmentOptions {
            criterion: Criterion::Polynomial { p },
            ..Default::default()
        };
        let sol = solve(&problem, &options).unwrap();
        let f = |n: &str| sol.forces_n[m.muscle_index(n).unwrap()];
        for (name, want) in ["BIClong", "BRA", "DELTant"].iter().zip(expected) {
            let got = f(name);
            assert!(
                ((got - want) / want).abs() < 1e-3,
                "p={p} {name}: {got} vs {want}"
            );
        }
        for name in ["TRIlong", "TRIlat", "DELTpost"] {
            assert!(f(name).abs() < 1e-3, "p={p} {name}: {}", f(name));
        }
    }
}

/// OpenSim's SimmSpline (Forsythe-Malcolm-Moler end conditions) reproduces
/// a cubic exactly through any knots, and the natural spline reproduces a
/// straight line, both to 1e-12.
#[test]
fn splines_reproduce_the_polynomials_their_end_conditions_admit() {
    let x = vec![-2.0, -1.3, -0.4, 0.0, 0.7, 1.5];
    let cubic = |t: f64| 0.3 * t * t * t - 0.5 * t * t + 0.2 * t - 0.1;
    let s = CubicSpline::new(
        x.clone(),
        x.iter().map(|&t| cubic(t)).collect(),
        SplineEnds::Fmm,
    )
    .unwrap();
    for k in 0..=70 {
        let t = -2.0 + 3.5 * k as f64 / 70.0;
        assert!((s.eval(t).0 - cubic(t)).abs() < 1e-12, "{t}");
        assert!((s.eval(t).1 - (0.9 * t * t - t + 0.2)).abs() < 1e-10, "{t}");
    }
    let line = |t: f64| 2.0 * t - 1.0;
    let n = CubicSpline::new(
        x.clone(),
        x.iter().map(|&t| line(t)).collect(),
        SplineEnds::Natural,
    )
    .unwrap();
    for k in 0..=70 {
        let t = -2.5 + 4.5 * k as f64 / 70.0;
        assert!((n.eval(t).0 - line(t)).abs() < 1e-12, "{t}");
    }
    // Natural ends: zero curvature at the end knots.
    let n2 = CubicSpline::new(
        x.clone(),
        x.iter().map(|&t| cubic(t)).collect(),
        SplineEnds::Natural,
    )
    .unwrap();
    assert!(n2.eval(-2.0).2.abs() < 1e-12 && n2.eval(1.5 - 1e-12).2.abs() < 1e-9);
}

/// A CustomJoint with spline translations becomes a knee whose translation
/// coordinates follow the knee angle in constraint mode, the coupler
/// constraint couples the toes to the ankle, and the features the importer
/// does not carry over are reported by name.
#[test]
fn custom_joints_couplers_and_unsupported_forces_are_read_and_reported() {
    let imp = import_osim(Path::new(FEATURES), &ImportOptions::default()).unwrap();
    let m = &imp.model;
    let knee = m.coordinate_index("knee_angle").unwrap();
    let tx = &m.coordinates[m.coordinate_index("knee_translation1").unwrap()];
    let k = tx.coupling.as_ref().unwrap();
    assert_eq!((k.driver, k.mode), (knee, CouplingMode::Constraint));
    assert!(matches!(&k.function, ScalarFunction::Spline(s) if s.ends == SplineEnds::Fmm));
    // The spline goes through its knots; the multiplier scales the natural spline.
    assert!((k.eval(-1.5).0 - 0.00179).abs() < 1e-15);
    let ty = m.coordinates[m.coordinate_index("knee_translation2").unwrap()]
        .coupling
        .as_ref()
        .unwrap();
    assert!((ty.eval(-1.0).0 - (-0.405 * 1.01)).abs() < 1e-15);
    let mtp = &m.coordinates[m.coordinate_index("mtp_angle").unwrap()];
    let c = mtp.coupling.as_ref().unwrap();
    assert_eq!(c.function, ScalarFunction::Polynomial(vec![0.1, 0.5]));
    assert_eq!(
        m.independent_coordinates()
            .iter()
            .map(|&i| m.coordinates[i].name.as_str())
            .collect::<Vec<_>>(),
        ["hip_flexion", "knee_angle", "ankle_angle"]
    );
    // Shank origin at the spline's translation.
    let mut q = m.default_coordinates();
    q[knee] = -1.0;
    let pose = Pose::new(m, &q).unwrap();
    let shank = m.segment_index("shank").unwrap();
    let origin = pose.world_from_segment[shank].translation;
    assert!(
        (origin - DVec3::new(0.00411, 1.0 - 0.405 * 1.01, 0.0)).length() < 1e-12,
        "{origin}"
    );
    let u = imp.report.unsupported.join("\n");
    for needle in [
        "WrapEllipsoid",
        "PointConstraint",
        "PathActuator",
        "CoordinateLimitForce",
    ] {
        assert!(u.contains(needle), "{needle} not reported in:\n{u}");
    }
}

/// The conditional path point joins the path only inside its knee range,
/// and the analytic moment arms (partial and total) of the moving-point
/// path over the knee cylinder and of the soleus over the heel sphere agree
/// with central differences (step 1e-6) within 1e-6 m.
#[test]
fn conditional_and_moving_points_and_wraps_have_consistent_moment_arms() {
    let m = import_osim(Path::new(FEATURES), &ImportOptions::default())
        .unwrap()
        .model;
    let vasti = m.muscle_index("vasti").unwrap();
    let knee = m.coordinate_index("knee_angle").unwrap();
    let n_points = |k: f64| {
        let mut q = m.default_coordinates();
        q[knee] = k;
        let p = Pose::new(&m, &q).unwrap();
        muscle_path(&m, &p, vasti)
            .anchors
            .iter()
            .filter(|a| a.point.is_some())
            .count()
    };
    assert_eq!(n_points(-0.3), 2);
    assert_eq!(n_points(-1.6), 3);
    let ankle = m.coordinate_index("ankle_angle").unwrap();
    let mut wrapped = 0;
    for (k, a) in [(-0.2, 0.3), (-0.6, -0.4), (-1.0, 0.0), (-1.6, 0.2)] {
        let mut q = m.default_coordinates();
        q[knee] = k;
        q[ankle] = a;
        m.apply_couplings(&mut q, None, None);
        let p = Pose::new(&m, &q).unwrap();
        for i in 0..m.muscles.len() {
            if !muscle_path(&m, &p, i).arcs.is_empty() {
                wrapped += 1;
            }
            let partial = moment_arms(&m, &p, i);
            for (j, r) in partial.iter().enumerate() {
                let fd = moment_arm_numeric(&m, &q, i, j, 1e-6).unwrap();
                assert!(
                    (r - fd).abs() < 1e-6,
                    "muscle {i} coord {j} at {k}: {r} vs {fd}"
                );
            }
            for (j, r) in total_moment_arms(&m, &p, i) {
                let fd = total_moment_arm_numeric(&m, &q, i, j, 1e-6).unwrap();
                assert!(
                    (r - fd).abs() < 1e-6,
                    "muscle {i} about {j} at {k}: {r} vs {fd}"
                );
            }
        }
        assert!(muscle_length(&m, &p, vasti) > 0.1);
    }
    assert!(
        wrapped >= 2,
        "the knee cylinder should wrap the vasti in flexion ({wrapped})"
    );
}

fn line_of(e: &ModelError) -> usize {
    match e {
        ModelError::Syntax { line, .. } | ModelError::Invalid { line, .. } => *line,
        _ => 0,
    }
}

/// Broken values and truncated files give errors naming file and line;
/// OpenSim 3 documents are refused with a clear message.
#[test]
fn broken_osim_files_give_errors_with_file_and_line() {
    let text = std::fs::read_to_string(FEATURES).unwrap();
    let bad = text.replace(
        "<max_isometric_force>2500</max_isometric_force>",
        "<max_isometric_force>lots</max_isometric_force>",
    );
    let e = import_osim_text(&bad, Path::new("bad.osim"), &ImportOptions::default()).unwrap_err();
    let want = bad.lines().position(|l| l.contains(">lots<")).unwrap() + 1;
    assert!(e.to_string().starts_with("bad.osim:"), "{e}");
    assert!(e.to_string().contains("muscle 'hamstrings'"), "{e}");
    assert!(
        line_of(&e).abs_diff(want) <= 1,
        "{e} (expected line {want})"
    );
    let old = text.replace("Version=\"40600\"", "Version=\"30000\"");
    let e = import_osim_text(&old, Path::new("old.osim"), &ImportOptions::default()).unwrap_err();
    assert!(e.to_string().contains("OpenSim 4"), "{e}");
    let e = import_osim_text(
        &text[..text.len() / 3],
        Path::new("cut.osim"),
        &ImportOptions::default(),
    )
    .unwrap_err();
    assert!(
        e.to_string().starts_with("cut.osim:") && line_of(&e) > 1,
        "{e}"
    );
}

/// Every truncation of the OpenSim arm (at 211 cut points) and of the
/// feature model gives an error or a model, never a panic.
#[test]
fn truncated_osim_files_never_panic() {
    let mut texts = vec![std::fs::read_to_string(FEATURES).unwrap()];
    let arm = Path::new(DIR).join("arm2dof_Millard.osim");
    if present(arm.to_str().unwrap()) {
        texts.push(std::fs::read_to_string(arm).unwrap());
    }
    for text in &texts {
        let step = (text.len() / 211).max(1);
        for k in 0..211 {
            let mut cut = (k * step).min(text.len());
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            let _ = import_osim_text(
                &text[..cut],
                Path::new("cut.osim"),
                &ImportOptions::default(),
            );
        }
    }
}

/// Writes `text` as `bad.osim` in a fresh temporary folder and imports it.
fn import_written(text: &str) -> Result<myofatigue::import::Imported, ModelError> {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.osim");
    std::fs::write(&path, text).unwrap();
    import_osim(&path, &ImportOptions::default())
}

/// The error names the file, the line holding `needle` (within one line:
/// the element or its first child), and every piece of `wanted`.
fn assert_error_at(text: &str, needle: &str, e: &ModelError, wanted: &[&str]) {
    let msg = e.to_string();
    let line = text.lines().position(|l| l.contains(needle)).unwrap() + 1;
    assert!(
        line_of(e).abs_diff(line) <= 1,
        "{msg} (expected line {line})"
    );
    assert!(msg.contains("bad.osim:"), "{msg}");
    for w in wanted {
        assert!(msg.contains(w), "{msg} lacks {w}");
    }
}

/// Importing `text` fails with an error at the line holding `needle` that
/// names every piece of `wanted`.
fn assert_refused(text: &str, needle: &str, wanted: &[&str]) {
    assert_error_at(text, needle, &import_written(text).unwrap_err(), wanted);
}

fn arm_text() -> Option<String> {
    let arm = Path::new(DIR).join("arm2dof_Millard.osim");
    present(arm.to_str().unwrap()).then(|| std::fs::read_to_string(arm).unwrap())
}

/// Two joints declaring the same coordinate name is an error naming both
/// (it used to make the elbow a follower of the shoulder).
#[test]
fn a_coordinate_name_declared_by_two_joints_is_an_error_naming_both() {
    let Some(text) = arm_text() else { return };
    let bad = text.replacen(
        "<Coordinate name=\"elbow_flex\">",
        "<Coordinate name=\"shoulder_flex\">",
        1,
    );
    let e = import_written(&bad).unwrap_err();
    let needle = "<Coordinate name=\"shoulder_flex\">";
    let second = bad.match_indices(needle).nth(1).unwrap().0;
    let line = bad[..second].lines().count();
    assert!(
        line_of(&e).abs_diff(line) <= 1,
        "{e} (expected line {line})"
    );
    let msg = e.to_string();
    for w in [
        "bad.osim:",
        "coordinate 'shoulder_flex'",
        "joint 'elbow'",
        "joint 'shoulder'",
    ] {
        assert!(msg.contains(w), "{msg} lacks {w}");
    }
}

/// Body masses as OpenSim takes them: missing (OpenSim's default is NaN:
/// "unspecified or negative mass") and negative are errors naming the body;
/// zero, which OpenSim accepts, loads with a note.
#[test]
fn missing_and_negative_body_masses_are_errors_and_zero_is_noted() {
    let Some(text) = arm_text() else { return };
    let negative = text.replacen("<mass>1.2</mass>", "<mass>-1.2</mass>", 1);
    assert_refused(
        &negative,
        "<mass>-1.2</mass>",
        &["body 'radius'", "negative"],
    );
    let missing = text.replacen("<mass>1.2</mass>", "", 1);
    assert_refused(
        &missing,
        "<Body name=\"radius\">",
        &["body 'radius'", "no <mass>"],
    );
    let zero = text.replacen("<mass>1.2</mass>", "<mass>0</mass>", 1);
    let imp = import_written(&zero).unwrap();
    let notes = imp.report.notes.join("\n");
    assert!(
        notes.contains("body 'radius' has mass 0, which OpenSim accepts"),
        "{notes}"
    );
}

/// A zero transform axis that a coordinate turns is an error naming the
/// joint and axis (it used to remove the coordinate silently).
#[test]
fn a_zero_rotation_axis_is_an_error() {
    let text = std::fs::read_to_string(FEATURES).unwrap();
    let bad = text.replacen("<axis>0 0 1</axis>", "<axis>0 0 0</axis>", 1);
    assert_refused(
        &bad,
        "<axis>0 0 0</axis>",
        &["joint 'hip' rotation1", "hip_flexion"],
    );
}

/// An inverted coordinate range: OpenSim checks it only for a clamped
/// coordinate, so unclamped it loads without limits and a note, clamped it
/// is an error naming the coordinate.
#[test]
fn inverted_coordinate_ranges_follow_opensim() {
    let text = std::fs::read_to_string(FEATURES).unwrap();
    let inverted = text.replacen("<range>-0.5 2</range>", "<range>2 -0.5</range>", 1);
    let imp = import_written(&inverted).unwrap();
    let m = &imp.model;
    assert_eq!(
        m.coordinates[m.coordinate_index("hip_flexion").unwrap()].range_rad,
        None
    );
    let notes = imp.report.notes.join("\n");
    assert!(
        notes.contains("coordinate 'hip_flexion' of joint 'hip': range 2 -0.5"),
        "{notes}"
    );
    let clamped = inverted.replacen(
        "<range>2 -0.5</range>",
        "<range>2 -0.5</range><clamped>true</clamped>",
        1,
    );
    assert_refused(
        &clamped,
        "<range>2 -0.5</range>",
        &["coordinate 'hip_flexion'", "clamped"],
    );
}
