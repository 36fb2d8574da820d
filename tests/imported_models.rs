//! Imported models stand up, draw without a solvable load, offer their
//! sites and markers as load nodes, and models declare default protocols:
//! MyoTorso and MyoArm (MuJoCo, Z-up) and the OpenSim arm (Y-up) upright
//! from every preset, their snapshots (thresholds in
//! `tests/common/snapshot.rs`), `render` of MyoArm with its warning, a
//! site as the load node of `simulate`, the trunk's default protocol and
//! the error for a model without one.

mod common;

use common::snapshot::assert_snapshot;
use common::{render, renderer};
use glam::{DVec3, Vec3};
use myofatigue::import::{import_osim_text, resolve_model, ImportOptions};
use myofatigue::model::{model_to_toml, parse_model, Model, ResistSide, WriteOptions};
use myofatigue::render::{CameraPreset, OrbitCamera, RenderStyle};
use myofatigue::scene::{build, BuildOptions, ColorMode, Scene};
use std::path::Path;
use std::process::Command;

const TORSO: &str = "../shared/data/mjcf/torso";
const MYOARM: &str = "tests/fixtures/myoarm.mjcf.toml";
const OSIM_ARM: &str = "../shared/data/opensim/arm2dof_Millard.osim";
const SIZE: (u32, u32) = (320, 240);

fn present(p: &str) -> bool {
    if Path::new(p).exists() {
        true
    } else {
        eprintln!("{p} not found: skipping");
        false
    }
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_myofatigue"))
}

/// The model at its default pose, every muscle at activity 0.
fn scene_of(model: &Model) -> Scene {
    let q = model.default_coordinates();
    let values = vec![0.0; model.muscles.len()];
    build(
        model,
        &q,
        &values,
        ColorMode::Activity,
        &BuildOptions::default(),
    )
    .expect("scene")
}

/// The scene from each preset against its snapshot.
fn assert_views(scene: &Scene, views: &[(CameraPreset, &str)]) {
    let mut r = renderer();
    for (preset, name) in views {
        let img = render(&mut r, scene, *preset, SIZE, &RenderStyle::default());
        assert_snapshot(name, &img);
    }
}

/// Extent of the scene's box along `dir` (its corners projected).
fn extent_along(scene: &Scene, dir: Vec3) -> f32 {
    let (mut lo, mut hi) = (f32::MAX, f32::MIN);
    for c in scene.bounds.corners() {
        lo = lo.min(c.dot(dir));
        hi = hi.max(c.dot(dir));
    }
    hi - lo
}

/// Upright from every preset: projected with each preset's camera, the
/// model's up is the image's up (a point above the centre along up lands
/// above it on screen), and the vertical span of the muscle paths on screen
/// is larger than their horizontal span from the front and the side (a
/// standing torso or a hanging arm is taller than wide; the lying MyoTorso
/// of the issue was wider).
fn assert_upright(model: &Model, scene: &Scene) {
    let up = scene.frame.up;
    for preset in CameraPreset::ALL {
        let cam = OrbitCamera::from_preset_in(preset, &scene.bounds, 4.0 / 3.0, scene.frame);
        let vp = cam.view_proj(4.0 / 3.0);
        let c = scene.bounds.center();
        let r = scene.bounds.radius();
        let above = vp.project_point3(c + up * 0.3 * r);
        let centre = vp.project_point3(c);
        if preset != CameraPreset::Top {
            assert!(
                above.y > centre.y + 0.01,
                "{}: {preset:?}: up is not up on screen ({above} vs {centre})",
                model.name
            );
        }
        if matches!(preset, CameraPreset::Front | CameraPreset::Side) {
            let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
            for m in &scene.muscles {
                for &p in &m.points_world {
                    let s = vp.project_point3(p);
                    lo = lo.min(s);
                    hi = hi.max(s);
                }
            }
            let (w, h) = ((hi.x - lo.x) * 4.0 / 3.0, hi.y - lo.y);
            assert!(
                h > w,
                "{}: {preset:?}: muscles span {w} wide and {h} high on screen",
                model.name
            );
        }
    }
}

/// MyoTorso: MuJoCo's Z-up world (gravity -Z) is the model's up, and its
/// front is the sacrum frame's x axis (OpenSim's anterior), world -Y; it
/// is tallest along up and stands upright from every preset; front and
/// side match their snapshots.
#[test]
fn myotorso_stands_upright_from_every_preset() {
    if !present(TORSO) {
        return;
    }
    let model = resolve_model(TORSO).expect("MyoTorso");
    assert!((model.up - DVec3::Z).length() < 1e-12, "up {}", model.up);
    assert!(
        (model.anterior - DVec3::NEG_Y).length() < 1e-6,
        "anterior {}",
        model.anterior
    );
    let scene = scene_of(&model);
    let height = extent_along(&scene, scene.frame.up);
    assert!(
        height > extent_along(&scene, scene.frame.anterior),
        "height {height}"
    );
    assert_upright(&model, &scene);
    assert_views(
        &scene,
        &[
            (CameraPreset::Front, "imported_myotorso_front"),
            (CameraPreset::Side, "imported_myotorso_side"),
        ],
    );
}

/// The MyoArm manifest hangs upright (Z-up, anterior -Y like MyoTorso's
/// thorax it hangs from) and matches its side snapshot.
#[test]
fn myoarm_manifest_stands_upright_from_every_preset() {
    if !present("../shared/data/mjcf/arm") {
        return;
    }
    let model = resolve_model(MYOARM).expect("MyoArm");
    assert!((model.up - DVec3::Z).length() < 1e-12);
    assert!((model.anterior - DVec3::NEG_Y).length() < 1e-6);
    let scene = scene_of(&model);
    assert!(
        extent_along(&scene, scene.frame.up) > extent_along(&scene, scene.frame.right()),
        "the hanging arm is longest along up"
    );
    assert_upright(&model, &scene);
    assert_views(&scene, &[(CameraPreset::Side, "imported_myoarm_side")]);
}

/// The OpenSim arm keeps OpenSim's Y-up (gravity -Y) and X anterior, stands
/// upright and matches its front snapshot.
#[test]
fn opensim_arm_stands_upright_from_every_preset() {
    if !present(OSIM_ARM) {
        return;
    }
    let model = resolve_model(OSIM_ARM).expect("arm2dof");
    assert_eq!(model.up, DVec3::Y);
    assert_eq!(model.anterior, DVec3::X);
    let scene = scene_of(&model);
    assert_upright(&model, &scene);
    assert_views(
        &scene,
        &[(CameraPreset::Front, "imported_opensim_arm_front")],
    );
}

/// `render` of the MyoArm manifest succeeds although its default loads
/// cannot be balanced: one warning names the coordinates and the
/// --supported list; with that list given, it renders without a warning.
#[test]
fn myoarm_render_succeeds_with_one_warning() {
    if !present("../shared/data/mjcf/arm") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("arm.png");
    let run = |extra: &[&str]| {
        let mut cmd = bin();
        cmd.args(["render", "--model", MYOARM, "--size", "160x120", "--out"])
            .arg(&out)
            .args(extra);
        cmd.output().expect("runs")
    };
    let o = run(&[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(out.is_file());
    let warnings: Vec<&str> = err.lines().filter(|l| l.starts_with("warning:")).collect();
    assert_eq!(warnings.len(), 1, "{err}");
    let w = warnings[0];
    assert!(
        w.contains("cmc_flexion") && w.contains("zero activity"),
        "{w}"
    );
    let list = w
        .split("--supported ")
        .nth(1)
        .and_then(|t| t.split_whitespace().next())
        .expect("a --supported list");
    let o = run(&["--supported", list]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(!err.contains("warning:"), "{err}");
}

/// Every named MuJoCo site is a node of its name on its body's segment:
/// `Radius_marker_r` sits on MyoArm's radius, and `simulate` loads it.
#[test]
fn a_myoarm_site_is_a_load_node_of_simulate() {
    if !present("../shared/data/mjcf/arm") {
        return;
    }
    let model = resolve_model(MYOARM).expect("MyoArm");
    let node = model
        .node_index("Radius_marker_r")
        .expect("site Radius_marker_r as a node");
    assert_eq!(
        model.segments[model.nodes[node].segment].name, "radius_r",
        "on the radius"
    );
    // The rig holds every coordinate but the elbow (MyoArm's fingers and
    // wrist carry the hand's weight otherwise).
    let supported: Vec<&str> = model
        .independent_coordinates()
        .into_iter()
        .map(|i| model.coordinates[i].name.as_str())
        .filter(|n| *n != "elbow_flexion_r")
        .collect();
    let o = bin()
        .args([
            "simulate",
            "--model",
            MYOARM,
            "--coordinate",
            "elbow_flexion_r",
            "--node",
            "Radius_marker_r",
            "--fatigue",
            "ma2009",
            "--duration",
            "0.2",
            "--supported",
        ])
        .arg(supported.join(","))
        .output()
        .expect("runs");
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(text.contains("model MyoArm"), "{text}");
}

/// OpenSim markers become nodes of their name at their location in their
/// parent frame.
#[test]
fn opensim_markers_are_load_nodes() {
    if !present(OSIM_ARM) {
        return;
    }
    let text = std::fs::read_to_string(OSIM_ARM).unwrap();
    let marker = "<MarkerSet><objects><Marker name=\"wrist_marker\">\
        <socket_parent_frame>/bodyset/radius</socket_parent_frame>\
        <location>0.01 -0.2 0.03</location></Marker></objects></MarkerSet>";
    let with = text.replacen("</Model>", &format!("{marker}</Model>"), 1);
    let imported =
        import_osim_text(&with, Path::new("marked.osim"), &ImportOptions::default()).unwrap();
    let m = &imported.model;
    let n = &m.nodes[m.node_index("wrist_marker").expect("marker node")];
    assert_eq!(m.segments[n.segment].name, "radius");
    assert!((n.position_m - DVec3::new(0.01, -0.2, 0.03)).length() < 1e-12);
}

/// `simulate --model trunk` without --trial runs the study's trunk trial
/// (the same output as `--trial trunk-isometric`), from the model file's
/// `[default_protocol]`.
#[test]
fn trunk_default_protocol_is_the_study_trial() {
    let model = resolve_model("trunk").unwrap();
    let p = model
        .default_protocol
        .as_ref()
        .expect("trunk default protocol");
    assert_eq!(p.trial.as_deref(), Some("trunk-isometric"));
    assert_eq!(
        (p.coordinate.as_str(), p.node.as_str(), p.resist),
        ("trunk_flexion", "force_pad", ResistSide::Extension)
    );
    let run = |args: &[&str]| {
        let o = bin()
            .args(["simulate", "--duration", "0.05"])
            .args(args)
            .output()
            .expect("runs");
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let default = run(&["--model", "trunk"]);
    let trial = run(&["--trial", "trunk-isometric"]);
    assert!(default.contains("trunk_flexion at 12.5 deg"), "{default}");
    assert_eq!(default, trial);
    // A protocol flag keeps the rest of the default protocol, not the trial.
    let loaded = run(&["--model", "trunk", "--load", "40"]);
    assert!(loaded.contains("trunk_flexion at 12.5 deg"), "{loaded}");
    assert_ne!(loaded, trial);
}

/// A model without a default protocol: `simulate` says which flags to give.
#[test]
fn a_model_without_default_protocol_names_the_flags() {
    if !present(OSIM_ARM) {
        return;
    }
    let o = bin()
        .args(["simulate", "--model", OSIM_ARM, "--duration", "0.1"])
        .output()
        .expect("runs");
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("no default protocol")
            && err.contains("--coordinate")
            && err.contains("--node"),
        "{err}"
    );
    // Naming only the coordinate leaves --node to give.
    let o = bin()
        .args([
            "simulate",
            "--model",
            OSIM_ARM,
            "--coordinate",
            "r_elbow_flex",
        ])
        .output()
        .expect("runs");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--node") && !err.contains("--coordinate NAME"),
        "{err}"
    );
}

/// A tiny model file with the given extra lines at the top and bottom.
fn tiny(top: &str, bottom: &str) -> String {
    format!(
        r#"format_version = 2
name = "tiny"
{top}
[[coordinates]]
name = "elbow"

[[segments]]
name = "forearm"
parent = "ground"
joint = {{ type = "revolute", coordinates = ["elbow"], axes = [[0.0, 0.0, 1.0]] }}
mass_kg = 1.0
inertia_kg_m2 = [0.01, 0.01, 0.01, 0.0, 0.0, 0.0]
length_m = 0.3
long_axis = "y"

[[nodes]]
name = "hand"
segment = "forearm"
position_m = [0.0, -0.3, 0.0]
{bottom}"#
    )
}

const PROTOCOL: &str = r#"
[default_protocol]
coordinate = "elbow"
node = "hand"
resist = "flexion"
angle_deg = 80.0
supported = []
duration_s = 30.0
"#;

/// `up`, `anterior` and `[default_protocol]` read, write and read back;
/// a bad field is an error naming the file, line and field.
#[test]
fn up_and_default_protocol_round_trip_and_bad_fields_are_named() {
    let text = tiny(
        "up = [0.0, 0.0, 2.0]\nanterior = [0.0, -1.0, 0.0]",
        PROTOCOL,
    );
    let m = parse_model(&text, "tiny.toml").unwrap();
    assert_eq!(m.up, DVec3::Z);
    assert_eq!(m.anterior, DVec3::NEG_Y);
    let p = m.default_protocol.clone().unwrap();
    assert_eq!(
        (p.angle_deg, p.load_percent, p.duration_s),
        (80.0, 50.0, 30.0)
    );
    let written = model_to_toml(&m, &WriteOptions::default());
    let back = parse_model(&written, "written.toml").unwrap();
    assert_eq!(back.up, m.up);
    assert_eq!(back.anterior, m.anterior);
    assert_eq!(back.default_protocol, m.default_protocol);
    // Defaults: +Y up, +X anterior, no protocol.
    let plain = parse_model(&tiny("", ""), "plain.toml").unwrap();
    assert_eq!((plain.up, plain.anterior), (DVec3::Y, DVec3::X));
    assert!(plain.default_protocol.is_none());
    for (top, bottom, field) in [
        (
            "",
            PROTOCOL.replace("\"elbow\"", "\"knee\""),
            "default_protocol.coordinate",
        ),
        (
            "",
            PROTOCOL.replace("\"hand\"", "\"foot\""),
            "default_protocol.node",
        ),
        (
            "",
            PROTOCOL.replace("30.0", "-1.0"),
            "default_protocol.duration_s",
        ),
        (
            "",
            PROTOCOL.replace("[]", "[\"elbow\"]"),
            "default_protocol.supported",
        ),
        ("up = [0.0, 0.0, 0.0]", String::new(), "up"),
        ("anterior = [0.0, 1.0, 0.0]", String::new(), "anterior"),
    ] {
        let text = tiny(top, &bottom);
        let e = parse_model(&text, "bad.toml").expect_err(field).to_string();
        assert!(e.contains("bad.toml:") && e.contains(field), "{field}: {e}");
    }
}

/// `model info` lists the coordinates no muscle spans at the pose, the
/// nodes (sites included) and the default protocol, or its absence.
#[test]
fn model_info_lists_unspanned_coordinates_nodes_and_default_protocol() {
    if !present("../shared/data/mjcf/arm") {
        return;
    }
    let info = |model: &str| {
        let o = bin().args(["model", "info", model]).output().expect("runs");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let arm = info(MYOARM);
    let line = arm
        .lines()
        .find(|l| l.starts_with("coordinates no muscle spans"))
        .unwrap_or_else(|| panic!("no unspanned line in\n{arm}"));
    // At zero elevation the plane of elevation moves no muscle path.
    assert!(line.contains("elv_angle_r"), "{line}");
    assert!(!line.contains("elbow_flexion_r"), "{line}");
    assert!(arm.contains("Radius_marker_r"));
    assert!(arm.contains("default protocol: none"));
    let trunk = info("trunk");
    assert!(
        trunk.contains("default protocol: trunk_flexion at 12.5 deg"),
        "{trunk}"
    );
}
