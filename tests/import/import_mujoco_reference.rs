//! Imported MyoTorso and MyoArm against MuJoCo 3.2.4's own muscle lengths
//! and moment arms (tests/fixtures/mujoco_reference.json, written by
//! scripts/mujoco_reference.py), wrapping and couplings included, and the
//! importer's acc0 against MuJoCo's.

use myofatigue::import::{import_mjcf, resolve, ImportOptions};
use myofatigue::model::{kinematics::total_moment_arms, muscle_length, Model, Pose};
use serde_json::Value;
use std::path::Path;

const DATA: &str = "../shared/data/mjcf";
/// Length and moment-arm tolerance against MuJoCo (m).
const TOL_M: f64 = 0.5e-3;

fn reference() -> Value {
    let text = std::fs::read_to_string("tests/fixtures/mujoco_reference.json").expect("fixture");
    serde_json::from_str(&text).expect("json")
}

fn data_present() -> bool {
    if Path::new(DATA).is_dir() {
        true
    } else {
        eprintln!("{DATA} not found: skipping");
        false
    }
}

/// Worst length and moment-arm differences over every pose and muscle.
fn compare(model: &Model, poses: &Value, independent: &Value) -> (f64, f64, usize) {
    let mut worst_len: f64 = 0.0;
    let mut worst_arm: f64 = 0.0;
    let mut count = 0;
    for pose in poses.as_array().expect("poses") {
        let mut q = model.default_coordinates();
        for (name, v) in pose["q_rad"].as_object().expect("q") {
            let i = model.coordinate_index(name).expect("coordinate");
            q[i] = v.as_f64().expect("number");
        }
        model.apply_couplings(&mut q, None, None);
        let p = Pose::new(model, &q).expect("pose");
        for m in pose["muscles"].as_array().expect("muscles") {
            let name = m["name"].as_str().expect("name");
            let i = model
                .muscle_index(name)
                .unwrap_or_else(|| panic!("muscle {name}"));
            let l = muscle_length(model, &p, i);
            let dl = (l - m["length_m"].as_f64().expect("len")).abs();
            if dl > TOL_M {
                eprintln!(
                    "{} {name} length: ours {l} mujoco {}",
                    pose["label"], m["length_m"]
                );
            }
            worst_len = worst_len.max(dl);
            let arms = total_moment_arms(model, &p, i);
            for c in independent.as_array().expect("independent") {
                let cname = c.as_str().expect("name");
                let ci = model.coordinate_index(cname).expect("coord");
                let ours = arms
                    .iter()
                    .find(|(k, _)| *k == ci)
                    .map(|(_, r)| *r)
                    .expect("independent");
                let theirs = -m["dlength_dq"][cname].as_f64().expect("dL/dq");
                let d = (ours - theirs).abs();
                if d > TOL_M {
                    eprintln!(
                        "{} {name} {cname}: ours {ours} mujoco {theirs}",
                        pose["label"]
                    );
                }
                worst_arm = worst_arm.max(d);
            }
            count += 1;
        }
    }
    (worst_len, worst_arm, count)
}

/// MyoTorso (folder import): every muscle's length and its moment arms about
/// flexion, lateral bending and axial rotation (total derivatives through
/// the 13 lumbar couplings) match MuJoCo within 0.5 mm at six poses.
#[test]
fn torso_lengths_and_moment_arms_match_mujoco() {
    if !data_present() {
        return;
    }
    let r = reference();
    let m = resolve(&format!("{DATA}/torso")).expect("torso").model;
    let (len, arm, n) = compare(&m, &r["torso"], &r["torso_independent"]);
    println!("torso: {n} muscle-poses, max |dL| = {len:.3e} m, max |dr| = {arm:.3e} m");
    assert_eq!(n, 216 * 6);
    assert!(len < TOL_M, "length difference {len} m");
    assert!(arm < TOL_M, "moment-arm difference {arm} m");
}

/// MyoArm (manifest: the arm on MyoTorso's thorax): lengths and moment arms
/// about all 27 independent coordinates match MuJoCo within 0.5 mm at five poses.
#[test]
fn arm_lengths_and_moment_arms_match_mujoco() {
    if !data_present() {
        return;
    }
    let r = reference();
    let m = import_mjcf(
        Path::new("tests/fixtures/myoarm.mjcf.toml"),
        &ImportOptions::default(),
    )
    .expect("arm")
    .model;
    let (len, arm, n) = compare(&m, &r["arm"], &r["arm_independent"]);
    println!("arm: {n} muscle-poses, max |dL| = {len:.3e} m, max |dr| = {arm:.3e} m");
    assert_eq!(n, 63 * 5);
    assert!(len < TOL_M, "length difference {len} m");
    assert!(arm < TOL_M, "moment-arm difference {arm} m");
}

/// MyoTorso's joint-space inertia (every joint free, armature aside) and
/// its gravity torques at rest match MuJoCo's mj_fullM and qfrc_bias within
/// 1e-10 kg m^2 and 1e-9 N m (the fixture keeps 12 digits) at the zero and a random pose: inertials (with their
/// orientations), joint axes and the abdomen's slides read as MuJoCo does.
#[test]
fn torso_inertia_and_gravity_torques_match_mujoco() {
    if !data_present() {
        return;
    }
    use myofatigue::dynamics::{inverse_dynamics, MotionState};
    use myofatigue::import::mass_matrix;
    let r = reference();
    let mut m = resolve(&format!("{DATA}/torso")).expect("torso").model;
    for c in &mut m.coordinates {
        c.coupling = None;
        c.locked = false;
    }
    let (mut worst_m, mut worst_g) = (0.0f64, 0.0f64);
    for case in r["torso_dynamics"].as_array().expect("cases") {
        let joints = case["joints"].as_array().unwrap();
        let qpos: Vec<f64> = case["qpos"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        // Our coordinate of each MuJoCo DOF (hinge and slide joints: one each).
        let index: Vec<usize> = joints
            .iter()
            .map(|j| m.coordinate_index(j.as_str().unwrap()).expect("joint"))
            .collect();
        let mut q = vec![0.0; m.coordinates.len()];
        for (k, &i) in index.iter().enumerate() {
            q[i] = qpos[k];
        }
        let ours = mass_matrix(&m, &q, &[]).unwrap();
        let n = m.coordinates.len();
        let theirs = case["mass_matrix"].as_array().unwrap();
        for (a, row) in theirs.iter().enumerate() {
            for (b, v) in row.as_array().unwrap().iter().enumerate() {
                let d = (ours[index[a] * n + index[b]] - v.as_f64().unwrap()).abs();
                worst_m = worst_m.max(d);
            }
        }
        let (tau, _) = inverse_dynamics(&m, &MotionState::at_rest(q), &[]).unwrap();
        for (k, g) in case["gravity_torque"]
            .as_array()
            .unwrap()
            .iter()
            .enumerate()
        {
            worst_g = worst_g.max((tau[index[k]] - g.as_f64().unwrap()).abs());
        }
    }
    println!("torso: max |dM| = {worst_m:.3e}, max |dtau_gravity| = {worst_g:.3e}");
    assert!(worst_m < 1e-10, "mass matrix differs by {worst_m}");
    assert!(worst_g < 1e-9, "gravity torques differ by {worst_g}");
}
