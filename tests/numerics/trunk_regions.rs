//! The region recruitment analysis (`RegionAnalysis`) on a hand-made
//! history whose window means and ratios follow in closed form, and on a
//! short trunk simulation.

use myofatigue::protocol::Protocol;
use myofatigue::sim::validation::Contraction;
use myofatigue::sim::validation_trunk::trunk_trial_config;
use myofatigue::sim::{History, RegionAnalysis, RunRecord, Simulation, StepRecord};

/// Three muscles, one per region; 11 steps at t = 0..10 s. Control: lower
/// back 100 N, upper back 50 N, abdomen 0. Fatigued: lower back 100 - 2t,
/// upper back 50 + 3t; the abdominal muscle EO1_r reaches 2 % activity at
/// t = 9 s in the fatigued run only.
fn history() -> History {
    let record = |t: f64| {
        let run = |lb: f64, ub: f64, eo_activity: f64| RunRecord {
            force_n: vec![lb, ub, eo_activity * 100.0],
            activity: vec![lb / 200.0, ub / 100.0, eo_activity],
            f_cem_n: vec![200.0, 100.0, 100.0],
            state_of_fatigue_percent: vec![0.0; 3],
            region_force_n: vec![lb, ub, eo_activity * 100.0],
            region_moment_n_m: Vec::new(),
            residual_rel: 0.0,
            iterations: 0,
            fallback: Default::default(),
        };
        StepRecord {
            t_s: t,
            q_rad: vec![0.0],
            external_force_n: [0.0; 3],
            external_torque_n_m: 0.0,
            load_percent: 50.0,
            fatigued: run(
                100.0 - 2.0 * t,
                50.0 + 3.0 * t,
                if t == 9.0 { 0.02 } else { 0.0 },
            ),
            control: run(100.0, 50.0, 0.0),
        }
    };
    History {
        muscle_names: vec!["MF_a".into(), "LTpT_a".into(), "EO1_r".into()],
        muscle_regions: vec!["lower_back".into(), "upper_back".into(), "abdomen".into()],
        f_max_n: vec![200.0, 100.0, 100.0],
        regions: vec!["lower_back".into(), "upper_back".into(), "abdomen".into()],
        coordinate_names: vec!["trunk_flexion".into()],
        moment_coordinate: None,
        records: (0..=10).map(|k| record(k as f64)).collect(),
        ..History::default()
    }
}

/// Windows are the first and last tenth (t <= 1 s, t >= 9 s: two records
/// each). Upper back: fatigued means 51.5 and 78.5 N against 50 N, so the
/// normalised values are 1.03 and 1.57; lower back 99 and 81 N against 100,
/// 0.99 and 0.81; the per-step series hold fatigued / control (1e-12).
#[test]
fn region_windows_average_the_first_and_last_tenth() {
    let a = RegionAnalysis::of(&history()).unwrap();
    assert!((a.first_window_end_s - 1.0).abs() < 1e-12);
    assert!((a.last_window_start_s - 9.0).abs() < 1e-12);
    let ub = a.region("upper_back").unwrap();
    assert!((ub.first_window.fatigued - 51.5).abs() < 1e-12);
    assert!((ub.first_window.control - 50.0).abs() < 1e-12);
    assert!((ub.first_window.normalised - 1.03).abs() < 1e-12);
    assert!((ub.last_window.normalised - 1.57).abs() < 1e-12);
    let lb = a.region("lower_back").unwrap();
    assert!((lb.first_window.normalised - 0.99).abs() < 1e-12);
    assert!((lb.last_window.normalised - 0.81).abs() < 1e-12);
    assert_eq!(ub.normalised.len(), 11);
    assert!((ub.normalised[4] - 62.0 / 50.0).abs() < 1e-12);
}

/// The upper / lower back ratio: first tenth 51.5 / 99 in the fatigued run
/// and 0.5 in the control run, normalised (51.5 / 99) / 0.5; last tenth
/// (78.5 / 81) / 0.5. The abdomen / lower back ratio is 0 in both runs in
/// the first tenth, normalised 1 (0 / 0 counts as unchanged); in the last
/// tenth the fatigued run's abdomen averages 1 N (2 N at t = 9 s), ratio
/// 1 / 81, against 0 in the control run: normalised infinite.
#[test]
fn region_ratios_compare_the_runs() {
    let a = RegionAnalysis::of(&history()).unwrap();
    let r = a.ratio("upper_back", "lower_back").unwrap();
    assert!((r.first_window.fatigued - 51.5 / 99.0).abs() < 1e-12);
    assert!((r.first_window.control - 0.5).abs() < 1e-12);
    assert!((r.first_window.normalised - 51.5 / 99.0 / 0.5).abs() < 1e-12);
    assert!((r.last_window.normalised - 78.5 / 81.0 / 0.5).abs() < 1e-12);
    assert!((r.normalised[0] - 1.0).abs() < 1e-12);
    let b = a.ratio("abdomen", "lower_back").unwrap();
    assert_eq!(b.first_window.fatigued, 0.0);
    assert_eq!(b.first_window.normalised, 1.0);
    assert!((b.last_window.fatigued - 1.0 / 81.0).abs() < 1e-12);
    assert!(b.last_window.normalised.is_infinite());
}

/// A watched group is active when any of its muscles exceeds 1 % activity
/// in a run: EO1_r (2 % at t = 9 s, fatigued run only) makes the external
/// obliques active in the fatigued run and not in the control run; groups
/// without muscles in the model (rectus abdominis here) are left out, and
/// an empty history gives no analysis.
#[test]
fn watched_groups_report_activation_above_one_percent() {
    let a = RegionAnalysis::of(&history()).unwrap();
    let eo = a.group("obliquus_externus").unwrap();
    assert!(eo.active_fatigued && !eo.active_control);
    assert!((eo.peak_activity_fatigued - 0.02).abs() < 1e-12);
    assert_eq!(eo.active_muscles, vec!["EO1_r".to_string()]);
    assert!(a.group("rectus_abdominis").is_none());
    assert!(RegionAnalysis::of(&History::default()).is_none());
}

/// On the trunk model every region of the model is analysed, both runs are
/// identical at the first step (normalised 1 within 1e-12), and the JSON
/// form carries the window values but not the per-step series.
#[test]
fn trunk_simulation_analysis_covers_every_region() {
    let config = trunk_trial_config(Contraction::Isometric, 50.0, 1.0, 0.05);
    assert_eq!(config.protocol, Protocol::trunk_isometric(50.0, 1.0));
    let mut sim = Simulation::new(config).unwrap();
    sim.run_to_end().unwrap();
    let a = RegionAnalysis::of(sim.history()).unwrap();
    for region in [
        "upper_back",
        "lower_back",
        "abdomen",
        "transversus",
        "psoas",
        "quadratus_lumborum",
    ] {
        let r = a
            .region(region)
            .unwrap_or_else(|| panic!("{region} analysed"));
        assert!((r.normalised[0] - 1.0).abs() < 1e-12, "{region}");
    }
    let json = serde_json::to_value(&a).unwrap();
    assert!(json["regions"][0]["first_window"]["normalised"].is_number());
    assert!(json["regions"][0].get("fatigued_n").is_none());
}
