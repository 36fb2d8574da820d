//! Couplings as drivers (every coordinate balanced) or constraints (loads
//! projected onto the driver, tau_ind = J^T tau), inverse dynamics with
//! translational and custom joints against the principle of virtual work,
//! and a fatigue simulation on the imported MyoTorso with its three rows.

use glam::DVec3;
use myofatigue::dynamics::{equilibrium, inverse_dynamics, MotionState};
use myofatigue::import::{resolve_with, ImportOptions, NodeSpec};
use myofatigue::model::{kinematics::total_moment_arms, parse_model, CouplingMode, Model, Pose};
use myofatigue::protocol::{Protocol, ProtocolKind, ResistDirection};
use myofatigue::sim::{MaxTorque, SimConfig, Simulation};

fn two_link(mode: &str) -> Model {
    let text = format!(
        r#"
format_version = 2
name = "coupled"
[[coordinates]]
name = "a"
[[coordinates]]
name = "b"
coupling = {{ driver = "a", polynomial = [0.05, 0.5, 0.3], mode = "{mode}" }}
[[segments]]
name = "s1"
parent = "ground"
joint = {{ type = "revolute", position_in_parent_m = [0.0, 1.0, 0.0], coordinates = ["a"] }}
mass_kg = 2.0
com_m = [0.02, -0.15, 0.0]
inertia_kg_m2 = [0.015, 0.0045, 0.015, 0.0, 0.0, 0.0]
length_m = 0.3
long_axis = "y"
[[segments]]
name = "s2"
parent = "s1"
joint = {{ type = "revolute", position_in_parent_m = [0.0, -0.3, 0.0], coordinates = ["b"] }}
mass_kg = 1.2
com_m = [0.0, -0.12, 0.0]
inertia_kg_m2 = [0.0065, 0.001, 0.0065, 0.0, 0.0, 0.0]
length_m = 0.25
long_axis = "y"
[[muscles]]
name = "m1"
region = "x"
f0_n = 500.0
path = [
  {{ segment = "ground", position_m = [0.03, 1.02, 0.0] }},
  {{ segment = "s2", position_m = [0.02, -0.05, 0.0] }},
]
"#
    );
    parse_model(&text, "coupled.toml").unwrap()
}

/// Potential energy of gravity at q (couplings applied).
fn potential(m: &Model, q: &[f64]) -> f64 {
    let p = Pose::new(m, q).unwrap();
    m.segments
        .iter()
        .enumerate()
        .skip(1)
        .map(|(i, s)| -s.mass_kg * m.gravity_m_s2.dot(p.point_world(i, s.com_m)))
        .sum()
}

/// Driver mode balances both coordinates with partial moment arms;
/// constraint mode has one row, tau_a + tau_b db/da, whose value is the
/// derivative of the potential energy through the coupling (virtual work,
/// central differences, 1e-7 N m) and whose moment arm is the total one.
#[test]
fn constraint_couplings_project_loads_and_driver_couplings_keep_rows() {
    let driver = two_link("driver");
    let constraint = two_link("constraint");
    assert_eq!(
        driver.coordinates[1].coupling.as_ref().unwrap().mode,
        CouplingMode::Driver
    );
    let q = vec![0.4, 0.0];
    let ed = equilibrium(&driver, &MotionState::at_rest(q.clone()), &[]).unwrap();
    let ec = equilibrium(&constraint, &MotionState::at_rest(q.clone()), &[]).unwrap();
    assert_eq!(*ed.coordinate_names, ["a", "b"]);
    assert_eq!(*ec.coordinate_names, ["a"]);
    let slope = 0.5 + 2.0 * 0.3 * 0.4;
    let tau = &ed.generalized_forces_n_m;
    assert!((ec.required_n_m[0] - (tau[0] + tau[1] * slope)).abs() < 1e-12);
    let h = 1e-6;
    let dv = |m: &Model| {
        let mut qp = q.clone();
        let mut qm = q.clone();
        qp[0] += h;
        qm[0] -= h;
        m.apply_couplings(&mut qp, None, None);
        m.apply_couplings(&mut qm, None, None);
        (potential(m, &qp) - potential(m, &qm)) / (2.0 * h)
    };
    assert!(
        (ec.required_n_m[0] - dv(&constraint)).abs() < 1e-7,
        "{} vs {}",
        ec.required_n_m[0],
        dv(&constraint)
    );
    let p = Pose::new(&constraint, &{
        let mut qq = q.clone();
        constraint.apply_couplings(&mut qq, None, None);
        qq
    })
    .unwrap();
    let total = total_moment_arms(&constraint, &p, 0);
    assert!((ec.moment_arms_m[0] - total[0].1).abs() < 1e-15);
    assert!(
        (ed.moment_arms_m[0] - total[0].1).abs() > 1e-4,
        "driver rows keep the partial moment arm"
    );
}

const SLIDERS: &str = r#"
format_version = 2
name = "sliders"
[[coordinates]]
name = "tx"
kind = "translational"
[[coordinates]]
name = "rz"
[[coordinates]]
name = "ty"
kind = "translational"
[[coordinates]]
name = "elbow"
[[segments]]
name = "cart"
parent = "ground"
joint = { type = "custom", position_in_parent_m = [0.1, 0.5, 0.0], coordinates = ["tx", "rz"], axes = [[0.6, 0.8, 0.0], [0.0, 0.0, 1.0]] }
mass_kg = 3.0
com_m = [0.05, -0.1, 0.0]
inertia_kg_m2 = [0.02, 0.01, 0.025, 0.001, 0.0, 0.0]
length_m = 0.3
long_axis = "y"
[[segments]]
name = "slider"
parent = "cart"
joint = { type = "prismatic", position_in_parent_m = [0.0, -0.3, 0.0], coordinates = ["ty"], axes = [[0.0, 1.0, 0.0]] }
mass_kg = 1.5
com_m = [0.02, -0.05, 0.0]
inertia_kg_m2 = [0.004, 0.002, 0.004, 0.0, 0.0, 0.0]
length_m = 0.1
long_axis = "y"
[[segments]]
name = "arm"
parent = "slider"
joint = { type = "revolute", position_in_parent_m = [0.0, -0.1, 0.0], coordinates = ["elbow"] }
mass_kg = 0.8
com_m = [0.1, -0.02, 0.0]
inertia_kg_m2 = [0.002, 0.003, 0.004, 0.0, 0.0, 0.0]
length_m = 0.2
long_axis = "x"
"#;

/// With translational and custom joints, the static generalized forces of
/// gravity equal the derivatives of the potential energy (virtual work) for
/// every coordinate, sliding or turning, within 1e-7; and a slider's force
/// includes m (g + q'') along its axis for a pure vertical acceleration.
#[test]
fn inverse_dynamics_with_sliders_obeys_virtual_work() {
    let m = parse_model(SLIDERS, "sliders.toml").unwrap();
    for q in [vec![0.02, 0.3, -0.04, 0.7], vec![-0.05, -0.6, 0.03, -1.2]] {
        let (tau, _) = inverse_dynamics(&m, &MotionState::at_rest(q.clone()), &[]).unwrap();
        for j in 0..4 {
            let h = 1e-6;
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[j] += h;
            qm[j] -= h;
            let dv = (potential(&m, &qp) - potential(&m, &qm)) / (2.0 * h);
            assert!(
                (tau[j] - dv).abs() < 1e-7,
                "coordinate {j}: {} vs {dv}",
                tau[j]
            );
        }
    }
    // Accelerating the vertical slider alone (rz = 0 keeps it vertical).
    let mut state = MotionState::at_rest(vec![0.0, 0.0, 0.0, 0.0]);
    state.qdd[2] = 2.0;
    let (tau, _) = inverse_dynamics(&m, &state, &[]).unwrap();
    let g = 9.80665;
    assert!(
        (tau[2] - (1.5 + 0.8) * (g + 2.0)).abs() < 1e-9,
        "{}",
        tau[2]
    );
}

/// A fatigue simulation on the imported MyoTorso (a node added on the
/// torso) balances its three independent coordinates, the coupled lumbar
/// levels folded in, and recruits the back muscles against an anterior load
/// (the psoas region gets the trunk fatigue rate through `a_other`).
#[test]
fn torso_simulation_balances_the_independent_coordinates() {
    if !std::path::Path::new("../shared/data/mjcf/torso").exists() {
        eprintln!("MyoTorso not found: skipping");
        return;
    }
    let options = ImportOptions {
        nodes: vec![NodeSpec {
            name: "thorax_load".into(),
            body: "torso".into(),
            position_m: DVec3::new(0.15, 0.3, 0.0),
        }],
        ..Default::default()
    };
    let m = resolve_with("../shared/data/mjcf/torso", &options)
        .unwrap()
        .model;
    assert_eq!(m.balanced_coordinates().len(), 3);
    let mut config = SimConfig::elbow_isometric(30.0, 0.3);
    config.protocol = Protocol {
        kind: ProtocolKind::Isometric {
            angle_deg: -12.5,
            load_percent: 30.0,
        },
        duration_s: 0.3,
        coordinate: "flex_extension".into(),
        node: "thorax_load".into(),
        resist: ResistDirection::Flexion,
        fixed_deg: vec![],
        supported: vec![],
    };
    config.dt_s = 0.1;
    config.max_torque = MaxTorque::Given { torque_n_m: 200.0 };
    // The psoas region is in neither of the study model's rate groups: give
    // it the trunk rate.
    config.fatigue.apply_params("a_other=0.00272").unwrap();
    let mut sim = Simulation::with_model(config, &m).unwrap();
    sim.run_to_end().unwrap();
    let h = sim.history();
    let last = h.records.last().unwrap();
    assert!(last.fatigued.residual_rel < 1e-6);
    let back: f64 = h
        .muscle_regions
        .iter()
        .zip(&last.fatigued.force_n)
        .filter(|(r, _)| r.as_str() == "lower_back" || r.as_str() == "upper_back")
        .map(|(_, f)| f)
        .sum();
    assert!(back > 100.0, "back muscles carry the load: {back} N");
}
