//! The model format's version-2 additions: wraps on segments and in muscle
//! paths, translational coordinates and custom joints, coupling functions
//! and modes, conditional and moving path points; errors name file, line and
//! item; written files read back unchanged.

use myofatigue::model::{
    load_model_file, model_to_toml, parse_model, CoordinateKind, CouplingMode, JointKind, Model,
    ModelError, Pose, ScalarFunction, WrapShape, WriteOptions,
};
use std::path::Path;

fn fixture() -> String {
    std::fs::read_to_string("tests/fixtures/wrap_arm.toml").unwrap()
}

fn err_of(text: &str) -> ModelError {
    match parse_model(text, "wraps.toml") {
        Ok(_) => panic!("expected an error"),
        Err(e) => e,
    }
}

/// The wrap fixture loads its three wraps (axis from `axis` or from
/// `orientation_deg`) and the muscles' wrap entries with side points.
#[test]
fn wraps_load_with_their_axes_and_side_points() {
    let m = load_model_file(Path::new("tests/fixtures/wrap_arm.toml")).unwrap();
    assert_eq!(m.wraps.len(), 3);
    assert_eq!(m.wraps[0].shape, WrapShape::Cylinder);
    assert_eq!(m.wraps[1].shape, WrapShape::Sphere);
    let tilted = &m.wraps[2];
    let expected = glam::DQuat::from_euler(
        glam::EulerRot::XYZ,
        20f64.to_radians(),
        10f64.to_radians(),
        0.0,
    ) * glam::DVec3::Z;
    assert!((tilted.axis - expected).length() < 1e-15);
    let flexor = &m.muscles[m.muscle_index("flexor").unwrap()];
    assert_eq!(flexor.path.len(), 3);
    assert_eq!(flexor.wraps.len(), 1);
    assert_eq!(flexor.wraps[0].after_point, 0);
    let side = flexor.wraps[0].side.as_ref().unwrap();
    assert_eq!(side.segment, m.segment_index("upper").unwrap());
    let extensor = &m.muscles[m.muscle_index("extensor").unwrap()];
    // Side point defaults to the wrap's segment.
    assert_eq!(
        extensor.wraps[0].side.as_ref().unwrap().segment,
        m.wraps[0].segment
    );
}

/// Wrap mistakes are reported with file, line and item: an unknown wrap, a
/// wrap at the start of a path, two wraps in one gap, a bad radius, both
/// axis and orientation, a side segment without a side point.
#[test]
fn wrap_errors_name_file_line_and_item() {
    let text = fixture();
    let cases = [
        (text.replace("{ wrap = \"elbow_cylinder\", side_m = [-0.1", "{ wrap = \"knee\", side_m = [-0.1"), "unknown wrap 'knee'"),
        (
            text.replace(
                "path = [\n  { segment = \"upper\", position_m = [-0.03, -0.1, 0.01] },\n  { wrap = \"elbow_cylinder\", side_m = [-0.1, -0.3, 0.0] },",
                "path = [\n  { wrap = \"elbow_cylinder\", side_m = [-0.1, -0.3, 0.0] },\n  { segment = \"upper\", position_m = [-0.03, -0.1, 0.01] },",
            ),
            "must lie between two path points",
        ),
        (
            text.replace(
                "  { wrap = \"elbow_cylinder\", side_m = [-0.1, -0.3, 0.0] },\n",
                "  { wrap = \"elbow_cylinder\", side_m = [-0.1, -0.3, 0.0] },\n  { wrap = \"shoulder_sphere\" },\n",
            ),
            "two wraps between the same path points",
        ),
        (text.replace("radius_m = 0.03\n", "radius_m = -0.03\n"), "radius_m must be positive"),
        (text.replace("orientation_deg = [20.0, 10.0, 0.0]", "orientation_deg = [20.0, 10.0, 0.0]\naxis = [1.0, 0.0, 0.0]"), "not both"),
        (text.replace("{ wrap = \"tilted_cylinder\" }", "{ wrap = \"tilted_cylinder\", side_segment = \"lower\" }"), "side_segment needs side_m"),
    ];
    for (t, needle) in cases {
        let e = err_of(&t);
        let msg = e.to_string();
        assert!(msg.starts_with("wraps.toml:"), "{msg}");
        assert!(msg.contains(needle), "expected '{needle}' in {msg}");
        assert!(msg.contains("wrap '") || msg.contains("muscle '"), "{msg}");
        let ModelError::Invalid { line, .. } = e else {
            panic!("{msg}")
        };
        assert!(line > 1);
    }
}

const FEATURES: &str = r#"
format_version = 2
name = "features"
coupling_mode = "constraint"

[[coordinates]]
name = "knee"
range_deg = [-120.0, 10.0]
default_deg = -30.0

[[coordinates]]
name = "knee_tx"
kind = "translational"
range_m = [-0.01, 0.01]
coupling = { driver = "knee", spline = { x = [-2.0, -1.0, 0.0, 0.2], y = [-0.003, 0.004, -0.003, -0.004], ends = "fmm" } }

[[coordinates]]
name = "slide"
kind = "translational"
default_m = 0.01
range_m = [0.0, 0.05]

[[coordinates]]
name = "twist"
coupling = { driver = "knee", polynomial = [0.0, 0.1], mode = "driver" }

[[segments]]
name = "shank"
parent = "ground"
joint = { type = "custom", coordinates = ["knee_tx", "knee"], axes = [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]] }
mass_kg = 3.0
com_m = [0.0, -0.2, 0.0]
inertia_kg_m2 = [0.05, 0.005, 0.05, 0.0, 0.0, 0.0]
length_m = 0.4
long_axis = "y"

[[segments]]
name = "slider"
parent = "shank"
joint = { type = "prismatic", position_in_parent_m = [0.0, -0.4, 0.0], orientation_in_parent_quat = [1.0, 0.0, 0.0, 0.0], coordinates = ["slide"], axes = [[0.0, 1.0, 0.0]] }
mass_kg = 0.5
inertia_kg_m2 = [0.001, 0.001, 0.001, 0.0, 0.0, 0.0]
length_m = 0.1
long_axis = "y"

[[segments]]
name = "toe"
parent = "slider"
joint = { type = "revolute", coordinates = ["twist"] }
mass_kg = 0.1
inertia_kg_m2 = [0.0001, 0.0001, 0.0001, 0.0, 0.0, 0.0]
length_m = 0.05
long_axis = "x"
visual = { shape = "mesh", mesh = "toe.stl", mesh_position_m = [0.01, 0.0, 0.0], mesh_quat = [0.0, 0.0, 0.0, 1.0], mesh_scale = [2.0, 2.0, 2.0] }

[[muscles]]
name = "quad"
region = "other"
f0_n = 1000.0
path = [
  { segment = "ground", position_m = [0.05, 0.3, 0.0] },
  { segment = "ground", position_m = [0.06, 0.02, 0.0], active = { coordinate = "knee", range_deg = [-120.0, -60.0] } },
  { segment = "shank", moving = { x = { coordinate = "knee", polynomial = [0.04, 0.01] } }, position_m = [0.0, -0.05, 0.0] },
  { segment = "toe", position_m = [0.02, 0.0, 0.0] },
]
"#;

/// Translational coordinates, custom and prismatic joints, spline and
/// polynomial couplings with their modes, conditional and moving points
/// read as written.
#[test]
fn version_two_features_read_as_written() {
    let m = parse_model(FEATURES, "features.toml").unwrap();
    let tx = &m.coordinates[m.coordinate_index("knee_tx").unwrap()];
    assert_eq!(tx.kind, CoordinateKind::Translational);
    let k = tx.coupling.as_ref().unwrap();
    assert_eq!(k.mode, CouplingMode::Constraint);
    assert!(matches!(k.function, ScalarFunction::Spline(_)));
    let twist = &m.coordinates[m.coordinate_index("twist").unwrap()];
    assert_eq!(twist.coupling.as_ref().unwrap().mode, CouplingMode::Driver);
    let slide = &m.coordinates[m.coordinate_index("slide").unwrap()];
    assert_eq!(
        (slide.default_rad, slide.range_rad),
        (0.01, Some((0.0, 0.05)))
    );
    assert_eq!(m.segments[1].joint.kind, JointKind::Custom);
    assert_eq!(m.segments[2].joint.kind, JointKind::Prismatic);
    // Balanced rows: knee (with knee_tx folded in), slide, and twist (driver mode).
    assert_eq!(m.balanced_coordinates(), [0, 2, 3]);
    // The slider moves its segment along y.
    let mut q = m.default_coordinates();
    q[2] = 0.03;
    let p = Pose::new(&m, &q).unwrap();
    let base = p.world_from_segment[1].transform_point3(glam::DVec3::new(0.0, -0.4, 0.0));
    let shift = p.world_from_segment[2].translation - base;
    let along = p.world_from_segment[1].matrix3 * glam::DVec3::Y;
    assert!((shift - along * 0.03).length() < 1e-15);
    let quad = &m.muscles[0];
    assert!(quad.path[1].active.is_some() && quad.path[2].moving.is_some());
    let v = m.segments[3].visual.as_ref().unwrap();
    assert_eq!(v.mesh_scale, glam::DVec3::splat(2.0));
}

/// Mistakes in the new keys are named: degrees on a translational
/// coordinate, a prismatic joint on a rotational coordinate, two coupling
/// functions, a custom joint without axes.
#[test]
fn version_two_mistakes_are_named() {
    let cases = [
        (FEATURES.replace("default_m = 0.01", "default_deg = 1.0"), "translational coordinate takes default_m"),
        (FEATURES.replace("coordinates = [\"slide\"]", "coordinates = [\"twist\"]").replace("coordinates = [\"twist\"] }\nmass_kg = 0.1", "coordinates = [\"slide\"] }\nmass_kg = 0.1"), "prismatic joint needs translational"),
        (FEATURES.replace("polynomial = [0.0, 0.1], mode", "polynomial = [0.0, 0.1], piecewise_linear = { x = [0.0, 1.0], y = [0.0, 1.0] }, mode"), "only one of"),
        (FEATURES.replace(", axes = [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]] }", " }"), "custom joint needs its axes"),
    ];
    for (t, needle) in cases {
        let msg = err_of(&t).to_string();
        assert!(msg.contains(needle), "expected '{needle}' in {msg}");
        assert!(msg.starts_with("wraps.toml:"), "{msg}");
    }
}

fn same_geometry(a: &Model, b: &Model) {
    assert_eq!(a.muscles.len(), b.muscles.len());
    for deg in [-100.0, -45.0, 0.0] {
        let qa = a
            .pose_from_degrees(&[(a.coordinates[0].name.clone(), deg)])
            .unwrap();
        let qb = b
            .pose_from_degrees(&[(b.coordinates[0].name.clone(), deg)])
            .unwrap();
        let pa = Pose::new(a, &qa).unwrap();
        let pb = Pose::new(b, &qb).unwrap();
        for i in 0..a.muscles.len() {
            let la = myofatigue::model::muscle_length(a, &pa, i);
            let lb = myofatigue::model::muscle_length(b, &pb, i);
            assert!((la - lb).abs() < 1e-12, "{la} vs {lb}");
            let ra = myofatigue::model::moment_arms(a, &pa, i);
            let rb = myofatigue::model::moment_arms(b, &pb, i);
            for (x, y) in ra.iter().zip(&rb) {
                assert!((x - y).abs() < 1e-12);
            }
        }
    }
}

/// A model written by `model_to_toml` reads back with the same lengths and
/// moment arms (1e-12 m), for both the wrap arm and the feature model.
#[test]
fn written_models_read_back_with_the_same_geometry() {
    for (text, name) in [(fixture(), "wrap_arm"), (FEATURES.to_string(), "features")] {
        let m = parse_model(&text, name).unwrap();
        let out = model_to_toml(&m, &WriteOptions::default());
        let back = parse_model(&out, "written.toml").unwrap_or_else(|e| panic!("{e}\n{out}"));
        same_geometry(&m, &back);
        assert_eq!(back.wraps, m.wraps);
        assert_eq!(back.coordinates.len(), m.coordinates.len());
    }
}

/// Scaling to a subject whose segments all scale by k (height k times the
/// reference, mass k^3 times: S = k I) scales every wrapped muscle length
/// by exactly k, wraps and side points included (1e-12 relative), for the
/// muscles on the two segments (ground points do not scale).
#[test]
fn uniform_scaling_scales_wrapped_lengths_exactly() {
    use myofatigue::model::scaling::scale_model;
    use myofatigue::model::Subject;
    let m = load_model_file(Path::new("tests/fixtures/wrap_arm.toml")).unwrap();
    let k = 1.1;
    let subject = Subject {
        height_m: m.reference.height_m * k,
        mass_kg: m.reference.mass_kg * k * k * k,
        ..Subject::default()
    };
    let s = scale_model(&m, &subject).unwrap();
    for (sh, el) in [(0.0, 60.0), (30.0, 110.0)] {
        let q = m
            .pose_from_degrees(&[("shoulder".into(), sh), ("elbow".into(), el)])
            .unwrap();
        let (p, ps) = (Pose::new(&m, &q).unwrap(), Pose::new(&s, &q).unwrap());
        for i in 0..m.muscles.len() {
            if m.muscles[i].path.iter().any(|p| p.segment == 0) {
                continue;
            }
            let (l, ls) = (
                myofatigue::model::muscle_length(&m, &p, i),
                myofatigue::model::muscle_length(&s, &ps, i),
            );
            assert!(
                (ls / l - k).abs() < 1e-12,
                "{}: {ls} / {l}",
                m.muscles[i].name
            );
        }
    }
}
