//! MuJoCo MJCF import: MyoTorso (a folder of fragments) and MyoArm (a
//! manifest), their couplings, symmetry, meshes and regions, the report of
//! what is not supported, acc0 against MuJoCo, and errors with file and line
//! for broken or truncated files (never a panic).

use myofatigue::dynamics::{equilibrium, MotionState};
use myofatigue::import::{import_mjcf, import_mjcf_text, resolve, ImportOptions};
use myofatigue::model::{
    kinematics::total_moment_arms, muscle_length, CouplingMode, JointKind, ModelError, Pose,
    ScalarFunction, VisualShape, WrapShape,
};
use std::path::Path;

const TORSO: &str = "../shared/data/mjcf/torso";
const ARM: &str = "../shared/data/mjcf/arm";
const MANIFEST: &str = "tests/fixtures/myoarm.mjcf.toml";

fn present(p: &str) -> bool {
    if Path::new(p).exists() {
        true
    } else {
        eprintln!("{p} not found: skipping");
        false
    }
}

/// MyoTorso imports with 216 muscles (210 + 6 lumped), 18 joints, the 13
/// polynomial equalities as constraint couplings with their coefficients and
/// the 2 single-joint equalities as locks (15 in all).
#[test]
fn torso_imports_216_muscles_and_18_joints_with_15_couplings() {
    if !present(TORSO) {
        return;
    }
    let imp = resolve(TORSO).expect("torso");
    let m = &imp.model;
    assert_eq!(m.muscles.len(), 216);
    assert_eq!(m.coordinates.len(), 18);
    let coupled: Vec<_> = m
        .coordinates
        .iter()
        .filter(|c| c.coupling.is_some())
        .collect();
    let locked: Vec<_> = m.coordinates.iter().filter(|c| c.locked).collect();
    assert_eq!(coupled.len(), 13);
    assert_eq!(locked.len(), 2);
    assert_eq!(coupled.len() + locked.len(), 15);
    let fe = m.coordinate_index("flex_extension").unwrap();
    let l45 = &m.coordinates[m.coordinate_index("L4_L5_FE").unwrap()];
    let k = l45.coupling.as_ref().unwrap();
    assert_eq!(k.driver, fe);
    assert_eq!(k.mode, CouplingMode::Constraint);
    assert_eq!(k.function, ScalarFunction::Polynomial(vec![0.0, 0.185]));
    assert_eq!(
        m.independent_coordinates()
            .iter()
            .map(|&i| m.coordinates[i].name.as_str())
            .collect::<Vec<_>>(),
        ["flex_extension", "lat_bending", "axial_rotation"]
    );
    // The couplings are honoured: at 30 deg of flexion each lumbar level
    // carries its share.
    let q = m
        .pose_from_degrees(&[("flex_extension".into(), -30.0)])
        .unwrap();
    let l12 = m.coordinate_index("L1_L2_FE").unwrap();
    assert!((q[l12] - 0.255 * (-30f64).to_radians()).abs() < 1e-15);
    // Abdomen slides (locked) and the ball-free 3-hinge lumbar joints.
    let abdomen = &m.segments[m.segment_index("Abdomen").unwrap()];
    assert_eq!(abdomen.joint.kind, JointKind::Custom);
    assert_eq!(
        m.segments[m.segment_index("lumbar4").unwrap()].joint.kind,
        JointKind::Spherical
    );
    // The missing head include is reported, not dropped.
    assert!(imp
        .report
        .unsupported
        .iter()
        .any(|u| u.contains("myohead_rigid_chain.xml")));
    assert_eq!(m.wraps.len(), 6);
    assert!(m
        .wraps
        .iter()
        .any(|w| w.name == "back_cylinder_s" && w.shape == WrapShape::Cylinder));
}

/// Left/right pairs of the torso have mirror-equal moment arms: flexion
/// equal, lateral bending and axial rotation opposite, within 2 um, at the
/// neutral pose and at 30 deg flexion. Two pairs are asymmetric in the
/// source itself and are checked as such: LTpT_T12's left origin sits at
/// z = +0.02793 (the right side's value) and IL_R10's left origin differs by
/// 1 um in z.
#[test]
fn torso_left_right_pairs_have_mirror_equal_moment_arms() {
    if !present(TORSO) {
        return;
    }
    const TOL_M: f64 = 2e-6;
    let m = resolve(TORSO).unwrap().model;
    let mut pairs = 0;
    for deg in [0.0, -30.0] {
        let q = m
            .pose_from_degrees(&[("flex_extension".into(), deg)])
            .unwrap();
        let p = Pose::new(&m, &q).unwrap();
        for (i, mu) in m.muscles.iter().enumerate() {
            let Some(base) = mu.name.strip_suffix("_r") else {
                continue;
            };
            let j = m.muscle_index(&format!("{base}_l")).expect("left twin");
            let a = total_moment_arms(&m, &p, i);
            let b = total_moment_arms(&m, &p, j);
            let d = (a[0].1 - b[0].1)
                .abs()
                .max((a[1].1 + b[1].1).abs())
                .max((a[2].1 + b[2].1).abs());
            if base == "LTpT_T12" {
                assert!(d > 0.05, "LTpT_T12 is asymmetric in the source: {d}");
                continue;
            }
            assert!(d < TOL_M, "{base}: mirror difference {d} m at {deg} deg");
            if deg == 0.0 {
                pairs += 1;
            }
        }
    }
    assert_eq!(pairs, 107);
}

/// The arm folder on its own imports 58 muscles and reports the 5 whose
/// thoracic sites live in MyoTorso; the manifest that hangs the arm from
/// MyoTorso's thorax gives all 63, with the 11 shoulder-girdle couplings.
#[test]
fn arm_folder_reports_missing_thorax_sites_and_manifest_gives_63_muscles() {
    if !present(ARM) {
        return;
    }
    let folder = resolve(ARM).expect("arm folder");
    assert_eq!(folder.model.muscles.len(), 58);
    for name in ["PECM2", "PECM3", "LAT1", "LAT2", "LAT3"] {
        assert!(
            folder
                .report
                .unsupported
                .iter()
                .any(|u| u.contains(&format!("muscle '{name}'"))),
            "{name} not reported"
        );
    }
    let arm = import_mjcf(Path::new(MANIFEST), &ImportOptions::default()).expect("manifest");
    let m = &arm.model;
    assert_eq!(m.name, "MyoArm");
    assert_eq!(m.muscles.len(), 63);
    assert_eq!(m.coordinates.len(), 38);
    assert_eq!(
        m.coordinates
            .iter()
            .filter(|c| c.coupling.is_some())
            .count(),
        11
    );
    assert_eq!(m.independent_coordinates().len(), 27);
    // Peak forces: gainprm[2] for general muscles, `force` for muscle actuators.
    let f = |n: &str| m.muscles[m.muscle_index(n).unwrap()].strength_n;
    assert_eq!(f("BIClong"), 421.718);
    assert_eq!(f("ECRL"), 337.3);
    assert_eq!(f("SUPSP"), 339.132);
    assert!(arm
        .report
        .notes
        .iter()
        .any(|n| n.contains("'SUPSP'") && n.contains("biasprm")));
    assert_eq!(
        m.muscles[m.muscle_index("BIClong").unwrap()].region,
        "arm_flexor"
    );
    assert_eq!(
        m.muscles[m.muscle_index("TRIlong").unwrap()].region,
        "arm_extensor"
    );
    assert_eq!(
        m.muscles[m.muscle_index("LAT1").unwrap()].region,
        "shoulder"
    );
    assert_eq!(m.muscles[m.muscle_index("SUP").unwrap()].region, "forearm");
}

/// Meshes become render geometry: each bone segment's visual is a `mesh`
/// with an existing STL file, placed as its geom (13 meshes on the torso).
#[test]
fn meshes_are_kept_as_render_geometry() {
    if !present(TORSO) {
        return;
    }
    let m = resolve(TORSO).unwrap().model;
    let torso = &m.segments[m.segment_index("torso").unwrap()];
    let v = torso.visual.as_ref().expect("visual");
    assert_eq!(v.shape, VisualShape::Mesh);
    assert_eq!(torso.more_visuals.len(), 12);
    for v in std::iter::once(v).chain(&torso.more_visuals) {
        let mesh = v.mesh.as_ref().unwrap();
        assert!(mesh.is_file(), "{}", mesh.display());
        assert_eq!(mesh.extension().unwrap(), "stl");
    }
    assert!(
        v.mesh_position_m.y > 0.1,
        "thoracic12 sits 0.119 m up the torso"
    );
}

/// MyoTorso's regions follow the default name patterns; every muscle is
/// matched (no `other`).
#[test]
fn torso_regions_follow_the_default_patterns() {
    if !present(TORSO) {
        return;
    }
    let m = resolve(TORSO).unwrap().model;
    let region = |n: &str| m.muscles[m.muscle_index(n).unwrap()].region.clone();
    assert_eq!(region("MF_m1s_r"), "lower_back");
    assert_eq!(region("IL_L1_l"), "lower_back");
    assert_eq!(region("LTpL_L3_r"), "lower_back");
    assert_eq!(region("QL_post_I.1-L3_r"), "lower_back");
    assert_eq!(region("LTpT_T7_r"), "lower_back");
    assert_eq!(region("IL_R10_r"), "lower_back");
    assert_eq!(region("rect_abd_r"), "abdomen");
    assert_eq!(region("EO3_l"), "abdomen");
    assert_eq!(region("IO1_r"), "obliquus_internus");
    assert_eq!(region("Ps_L1_VB_r"), "psoas");
    assert!(m.muscles.iter().all(|mu| mu.region != "other"));
    assert_eq!(
        m.muscles[m.muscle_index("IL_L1_l").unwrap()]
            .endurance_joint
            .as_deref(),
        Some("trunk")
    );
}

/// The torso's equilibrium has one row per independent coordinate: the 13
/// coupled lumbar levels carry their load into the drivers (constraint
/// mode), and the rows' moment arms are the total derivatives.
#[test]
fn torso_equilibrium_projects_the_coupled_levels_onto_three_rows() {
    if !present(TORSO) {
        return;
    }
    let m = resolve(TORSO).unwrap().model;
    let q = m
        .pose_from_degrees(&[("flex_extension".into(), -20.0)])
        .unwrap();
    let eq = equilibrium(&m, &MotionState::at_rest(q.clone()), &[]).unwrap();
    assert_eq!(
        *eq.coordinate_names,
        ["flex_extension", "lat_bending", "axial_rotation"]
    );
    let p = Pose::new(&m, &q).unwrap();
    let n = m.muscles.len();
    for i in 0..n {
        let r = total_moment_arms(&m, &p, i);
        for (row, (_, ri)) in r.iter().enumerate() {
            assert!((eq.moment_arms_m[row * n + i] - ri).abs() < 1e-12);
        }
    }
    // Gravity on the flexed trunk pulls it further into flexion: the
    // muscles must supply an extending moment (positive flex_extension).
    assert!(eq.required_n_m[0] > 5.0, "{}", eq.required_n_m[0]);
}

/// acc0 (and so F0 = scale / acc0 for muscles without a force) matches
/// MuJoCo's within 1e-9 relative on a two-link model with armature and a
/// wrapped tendon.
#[test]
fn acc0_matches_mujoco() {
    let text = std::fs::read_to_string("tests/fixtures/mujoco_reference.json").unwrap();
    let r: serde_json::Value = serde_json::from_str(&text).unwrap();
    let imp = import_mjcf(
        Path::new("tests/fixtures/mjcf_acc0.xml"),
        &ImportOptions::default(),
    )
    .expect("acc0 model");
    for (name, scale) in [("flexor", 150.0), ("biarticular", 250.0)] {
        let acc0 = r["acc0"][name].as_f64().unwrap();
        let f = imp.model.muscles[imp.model.muscle_index(name).unwrap()].strength_n;
        let expected = scale / acc0;
        assert!(
            ((f - expected) / expected).abs() < 1e-9,
            "{name}: {f} vs {expected}"
        );
    }
}

const SMALL: &str = r#"<mujoco model="small">
  <compiler angle="degree"/>
  <worldbody>
    <body name="a" pos="0 0 1">
      <joint name="j" axis="0 1 0" range="-90 90"/>
      <inertial pos="0 0 -0.1" mass="1" diaginertia="0.01 0.01 0.01"/>
      <site name="s1" pos="0.02 0 -0.1"/>
      <geom name="g" type="sphere" size="0.02"/>
      <body name="b" pos="0 0 -0.3" euler="0 90 0">
        <joint name="k" axis="0 1 0"/>
        <inertial pos="0 0 -0.1" mass="1" diaginertia="0.01 0.01 0.01"/>
        <site name="s2" pos="0.02 0 -0.05"/>
      </body>
    </body>
    <site name="s0" pos="0.03 0 1.05"/>
  </worldbody>
  <tendon>
    <spatial name="t"><site site="s0"/><site site="s1"/><site site="s2"/></spatial>
    <fixed name="f"><joint joint="j" coef="1"/></fixed>
  </tendon>
  <actuator>
    <muscle name="m" tendon="t" force="100"/>
    <motor name="drive" joint="j"/>
    <muscle name="mf" tendon="f" force="50"/>
  </actuator>
  <equality>
    <connect body1="a" body2="b" anchor="0 0 0"/>
  </equality>
  <sensor><jointpos joint="j"/></sensor>
</mujoco>"#;

/// What the import cannot carry over is reported by name: motors, fixed
/// tendons, connect equalities, sensors.
#[test]
fn unsupported_elements_are_reported_by_name() {
    let imp = import_mjcf_text(SMALL, Path::new("small.xml"), &ImportOptions::default()).unwrap();
    assert_eq!(imp.model.muscles.len(), 1);
    let u = imp.report.unsupported.join("\n");
    assert!(u.contains("actuator 'drive'"), "{u}");
    assert!(u.contains("fixed tendon 'f'"), "{u}");
    assert!(u.contains("connect"), "{u}");
    assert!(u.contains("<sensor>"), "{u}");
    // Degrees were read as degrees (complete file, compiler angle="degree").
    let j = &imp.model.coordinates[imp.model.coordinate_index("j").unwrap()];
    assert!((j.range_rad.unwrap().1 - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    let p = Pose::new(&imp.model, &imp.model.default_coordinates()).unwrap();
    assert!(muscle_length(&imp.model, &p, 0) > 0.1);
}

fn line_of(e: &ModelError) -> usize {
    match e {
        ModelError::Syntax { line, .. } | ModelError::Invalid { line, .. } => *line,
        _ => 0,
    }
}

/// A broken attribute, an unknown site, a truncated file: errors name the
/// file and the line.
#[test]
fn broken_files_give_errors_with_file_and_line() {
    let bad_number = SMALL.replace("pos=\"0.02 0 -0.05\"", "pos=\"0.02 x -0.05\"");
    let e =
        import_mjcf_text(&bad_number, Path::new("bad.xml"), &ImportOptions::default()).unwrap_err();
    let msg = e.to_string();
    assert!(msg.starts_with("bad.xml:"), "{msg}");
    let expected = bad_number
        .lines()
        .position(|l| l.contains("0.02 x"))
        .unwrap()
        + 1;
    assert_eq!(line_of(&e), expected, "{msg}");
    let bad_class = SMALL.replace("<body name=\"b\"", "<body childclass=\"nope\" name=\"b\"");
    let e =
        import_mjcf_text(&bad_class, Path::new("bad.xml"), &ImportOptions::default()).unwrap_err();
    assert!(e.to_string().contains("unknown class 'nope'"), "{e}");
    let truncated = &SMALL[..SMALL.len() / 2];
    let e =
        import_mjcf_text(truncated, Path::new("cut.xml"), &ImportOptions::default()).unwrap_err();
    assert!(e.to_string().starts_with("cut.xml:"), "{e}");
    assert!(line_of(&e) > 1, "{e}");
}

/// Every truncation of a MyoTorso fragment (at 97 cut points) and of the
/// small model (every 13 bytes) gives an error or a model, never a panic.
#[test]
fn truncated_fragments_never_panic() {
    for cut in (0..SMALL.len()).step_by(13) {
        let _ = import_mjcf_text(
            &SMALL[..cut],
            Path::new("cut.xml"),
            &ImportOptions::default(),
        );
    }
    let path = format!("{TORSO}/myotorso_tendon.xml");
    if !present(&path) {
        return;
    }
    let text = std::fs::read_to_string(&path).unwrap();
    let dir = std::env::temp_dir().join(format!("mf_trunc_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for f in std::fs::read_dir(TORSO).unwrap() {
        let f = f.unwrap().path();
        if f.extension().is_some_and(|e| e == "xml") {
            std::fs::copy(&f, dir.join(f.file_name().unwrap())).unwrap();
        }
    }
    let step = text.len() / 97;
    let mut errors = 0;
    for k in 0..97 {
        let mut cut = k * step;
        while !text.is_char_boundary(cut) {
            cut -= 1;
        }
        std::fs::write(dir.join("myotorso_tendon.xml"), &text[..cut]).unwrap();
        match resolve(dir.to_str().unwrap()) {
            Ok(_) => {}
            Err(e) => {
                let msg = e.to_string();
                assert!(msg.contains("myotorso_tendon.xml:"), "{msg}");
                errors += 1;
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(errors > 90, "{errors} of 97 truncations failed to parse");
}

/// MJCF Euler sequences: lower-case axes rotate with the frame, upper-case
/// stay fixed, so extrinsic XYZ equals intrinsic zyx with the angles
/// reversed (1e-15), and intrinsic xyz is the product Rx Ry Rz.
#[test]
fn euler_sequences_follow_mujoco_conventions() {
    use glam::{DQuat, DVec3};
    use myofatigue::import::frame::euler_seq;
    let (a, b, c) = (0.3, -0.7, 1.1);
    let ext = euler_seq([a, b, c], "XYZ").unwrap();
    let int = euler_seq([c, b, a], "zyx").unwrap();
    assert!(ext.dot(int).abs() > 1.0 - 1e-15);
    let xyz = euler_seq([a, b, c], "xyz").unwrap();
    let product = DQuat::from_axis_angle(DVec3::X, a)
        * DQuat::from_axis_angle(DVec3::Y, b)
        * DQuat::from_axis_angle(DVec3::Z, c);
    assert!(xyz.dot(product).abs() > 1.0 - 1e-15);
    assert!(euler_seq([a, b, c], "xyw").is_none());
}

/// A ball joint becomes three rotations about the body's x, y and z axes
/// (a spherical joint, coordinates NAME_x/_y/_z), noted in the report; a
/// rotation about x carries a point as the axis-angle rotation does.
#[test]
fn ball_joints_become_three_rotations() {
    let text = r#"<mujoco><compiler angle="radian"/><worldbody>
      <body name="b" pos="0 0 1"><joint name="ball" type="ball"/>
        <inertial pos="0 0 -0.1" mass="1" diaginertia="0.01 0.01 0.01"/>
        <site name="tip" pos="0 0 -0.5"/></body>
      <site name="top" pos="0 0 2"/></worldbody>
      <tendon><spatial name="t"><site site="top"/><site site="tip"/></spatial></tendon>
      <actuator><muscle name="m" tendon="t" force="10"/></actuator></mujoco>"#;
    let imp = import_mjcf_text(text, Path::new("ball.xml"), &ImportOptions::default()).unwrap();
    let m = &imp.model;
    let names: Vec<&str> = m.coordinates.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["ball_x", "ball_y", "ball_z"]);
    assert_eq!(m.segments[1].joint.kind, JointKind::Spherical);
    assert!(imp
        .report
        .notes
        .iter()
        .any(|n| n.contains("ball joint 'ball'")));
    let q = vec![std::f64::consts::FRAC_PI_2, 0.0, 0.0];
    let p = Pose::new(m, &q).unwrap();
    let tip = p.point_world(1, m.muscles[0].path[1].position_m);
    assert!(
        (tip - glam::DVec3::new(0.0, 0.5, 1.0)).length() < 1e-12,
        "{tip}"
    );
    assert!((muscle_length(m, &p, 0) - (0.25f64 + 1.0).sqrt()).abs() < 1e-12);
}

/// Writes `text` as `name` in a fresh temporary folder and imports it; the
/// folder lives as long as the returned guard.
fn import_written(
    text: &str,
    name: &str,
) -> (
    tempfile::TempDir,
    Result<myofatigue::import::Imported, ModelError>,
) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, text).unwrap();
    let result = import_mjcf(&path, &ImportOptions::default());
    (dir, result)
}

/// The error names the file, the line of the element holding `needle`, and
/// every piece of `wanted`.
fn assert_error_at(text: &str, needle: &str, e: &ModelError, wanted: &[&str]) {
    let msg = e.to_string();
    let line = text.lines().position(|l| l.contains(needle)).unwrap() + 1;
    assert_eq!(line_of(e), line, "{msg}");
    assert!(msg.contains("bad.xml:"), "{msg}");
    for w in wanted {
        assert!(msg.contains(w), "{msg} lacks {w}");
    }
}

/// Importing `text` as `bad.xml` fails with an error at the line holding
/// `needle` that names every piece of `wanted`.
fn assert_refused(text: &str, needle: &str, wanted: &[&str]) {
    let (_dir, r) = import_written(text, "bad.xml");
    assert_error_at(text, needle, &r.unwrap_err(), wanted);
}

/// A body with 20 000 sites loads with every one of them: a tendon through
/// all of them becomes a muscle whose path has one point per site, each at
/// its site's position (loading is linear in element count; its time is in
/// `cargo bench --bench import`).
#[test]
fn twenty_thousand_sites_load_and_every_site_is_kept() {
    const N: usize = 20_000;
    let mut sites = String::new();
    let mut path = String::new();
    for k in 0..N {
        sites.push_str(&format!(
            "      <site name=\"many{k}\" pos=\"{} 0.001 -0.1\"/>\n",
            k as f64 * 1e-5
        ));
        path.push_str(&format!("<site site=\"many{k}\"/>"));
    }
    let text = SMALL
        .replace(
            "      <site name=\"s1\"",
            &format!("{sites}      <site name=\"s1\""),
        )
        .replace(
            "<fixed name=\"f\">",
            &format!("<spatial name=\"all\">{path}</spatial>\n    <fixed name=\"f\">"),
        )
        .replace(
            "<motor name=\"drive\"",
            "<muscle name=\"through_all\" tendon=\"all\" force=\"10\"/>\n    <motor name=\"drive\"",
        );
    let (_dir, imported) = import_written(&text, "many.xml");
    let m = imported.unwrap().model;
    let k = m.muscle_index("through_all").unwrap();
    let p = &m.muscles[k].path;
    assert_eq!(p.len(), N);
    let seg = m.segment_index("a").unwrap();
    for (k, point) in p.iter().enumerate() {
        assert_eq!(point.segment, seg);
        assert!(
            (point.position_m.x - k as f64 * 1e-5).abs() < 1e-12,
            "site {k}"
        );
    }
    // The other muscle still finds its sites among the many.
    assert_eq!(m.muscles[m.muscle_index("m").unwrap()].path.len(), 3);
}

/// Masses as MuJoCo's compiler takes them: max(mass, boundmass), so a
/// negative mass counts as 0 (noted); a moving body with no mass on itself
/// or on a body welded to it is an error, as in MuJoCo; a massless moving
/// body whose welded child has mass, and a massless body without joints,
/// load with a note; a negative boundmass leaves a negative mass, an error.
#[test]
fn masses_follow_mujoco() {
    let b_mass = "<inertial pos=\"0 0 -0.1\" mass=\"1\" diaginertia=\"0.01 0.01 0.01\"/>\n        <site name=\"s2\"";
    // Moving body 'b' with mass 0 or -2: refused.
    for m in ["0", "-2"] {
        let text = SMALL.replacen(
            b_mass,
            &b_mass.replace("mass=\"1\"", &format!("mass=\"{m}\"")),
            1,
        );
        let (_dir, r) = import_written(&text, "bad.xml");
        let e = r.unwrap_err();
        let needle = format!("mass=\"{m}\"");
        assert_error_at(&text, &needle, &e, &["body 'b'", "mjMINVAL"]);
    }
    // The same body with a welded child carrying mass: accepted, noted.
    let text = SMALL.replacen(
        b_mass,
        &b_mass.replace("mass=\"1\"", "mass=\"-2\"").replace(
            "<site name=\"s2\"",
            "<body name=\"welded\"><inertial pos=\"0 0 0\" mass=\"0.5\" diaginertia=\"0.001 0.001 0.001\"/></body>\n        <site name=\"s2\"",
        ),
        1,
    );
    let (_dir, r) = import_written(&text, "ok.xml");
    let imp = r.unwrap();
    let notes = imp.report.notes.join("\n");
    assert!(notes.contains("body 'b': mass -2 taken as 0"), "{notes}");
    assert!(notes.contains("body 'welded' welded to it"), "{notes}");
    let welded = imp.model.segment_index("welded").unwrap();
    assert_eq!(imp.model.segments[welded].mass_kg, 0.5);
    // A massless body without joints is a frame of its parent.
    let text = SMALL.replacen(
        "<site name=\"s1\"",
        "<body name=\"frame\"><inertial pos=\"0 0 0\" mass=\"0\" diaginertia=\"0 0 0\"/></body>\n      <site name=\"s1\"",
        1,
    );
    let (_dir, r) = import_written(&text, "ok.xml");
    let notes = r.unwrap().report.notes.join("\n");
    assert!(
        notes.contains("body 'frame': mass 0 and no joints"),
        "{notes}"
    );
    // A negative boundmass leaves the mass negative: refused.
    let text = SMALL
        .replacen(
            "<compiler angle=\"degree\"/>",
            "<compiler angle=\"degree\" boundmass=\"-5\"/>",
            1,
        )
        .replacen(b_mass, &b_mass.replace("mass=\"1\"", "mass=\"-2\""), 1);
    assert_refused(&text, "mass=\"-2\"", &["body 'b'", "negative"]);
}

/// `force="nan"`, a NaN or infinite entry of `gainprm` (on the actuator or
/// in a class default) are errors naming the actuator, file and line.
#[test]
fn non_finite_actuator_values_are_errors_naming_the_actuator() {
    let text = SMALL.replace(
        "<muscle name=\"m\" tendon=\"t\" force=\"100\"/>",
        "<muscle name=\"m\" tendon=\"t\" force=\"nan\"/>",
    );
    assert_refused(&text, "force=\"nan\"", &["actuator 'm'", "force=\"nan\""]);
    for bad in ["nan", "inf"] {
        let text = SMALL.replace(
            "<muscle name=\"m\" tendon=\"t\" force=\"100\"/>",
            &format!("<general name=\"m\" tendon=\"t\" gaintype=\"muscle\" gainprm=\"0.75 1.05 {bad} 200\"/>"),
        );
        assert_refused(&text, "gainprm=", &["actuator 'm'", "gainprm"]);
    }
    let text = SMALL
        .replace(
            "<worldbody>",
            "<default><default class=\"strong\"><general gainprm=\"0.75 1.05 NaN\"/></default></default>\n  <worldbody>",
        )
        .replace(
            "<muscle name=\"m\" tendon=\"t\" force=\"100\"/>",
            "<general name=\"m\" class=\"strong\" tendon=\"t\" gaintype=\"muscle\"/>",
        );
    assert_refused(
        &text,
        "class=\"strong\" tendon",
        &["actuator 'm'", "class 'strong'"],
    );
}

/// Fixed-size attributes need exactly their count of numbers, as in MuJoCo
/// ("attribute 'pos' has too much data"): a site `pos` with 5 numbers, a
/// joint `axis` with 2 are errors at their line.
#[test]
fn attributes_with_the_wrong_count_of_numbers_are_errors() {
    let text = SMALL.replace("pos=\"0.02 0 -0.05\"", "pos=\"0.02 0 -0.05 1 2\"");
    assert_refused(
        &text,
        "0.02 0 -0.05 1 2",
        &["site 's2'", "exactly 3", "has 5"],
    );
    let text = SMALL.replace(
        "<joint name=\"k\" axis=\"0 1 0\"/>",
        "<joint name=\"k\" axis=\"0 1\"/>",
    );
    assert_refused(&text, "axis=\"0 1\"", &["joint 'k'", "exactly 3"]);
}

/// A limited joint whose range is inverted or empty is an error, as in
/// MuJoCo ("range[0] should be smaller than range[1]").
#[test]
fn inverted_joint_ranges_are_errors() {
    let text = SMALL.replace("range=\"-90 90\"", "range=\"90 -90\"");
    assert_refused(&text, "range=\"90 -90\"", &["joint 'j'", "lower limit"]);
}
