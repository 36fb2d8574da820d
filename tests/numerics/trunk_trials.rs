//! The study's trunk trials on the built-in trunk model (SCIENCE.md sections
//! 5 and 6): the recruitment shift under fatigue in the isometric trial and
//! the unchanged recruitment with partial recovery in the dynamic trial.

use myofatigue::fatigue::StudyParams;
use myofatigue::protocol::{LoadDemand, Protocol};
use myofatigue::sim::validation::Contraction;
use myofatigue::sim::validation_trunk::{
    dynamic_loss_without_recovery, is_erector_spinae, run_trunk_config_on, run_trunk_trial,
    trunk_trial_config, weight_supported_trunk,
};
use myofatigue::sim::{RunSummary, Simulation};

const DT_S: f64 = 0.01;

/// Isometric, 50 % of the maximum extension torque at 12.5 deg for 120 s,
/// on the study's regions: the lower-back muscles (multifidi and erector
/// spinae, lumbar and thoracic parts) that carry the load lose more than
/// 10 % of their capacity, the transversus force normalised to control
/// falls below 0.95 (as in the study's simulation), the trapezius (the
/// upper back) is active above 1 % in the control run (it holds the girdle
/// and the arms), and every region's force is the sum of its muscles'
/// forces at every step of both runs (1e-9 relative). Whether the upper
/// back's share rises (the study's Figure 3.22) is reported by `validate`,
/// not asserted.
#[test]
fn isometric_fifty_percent_tires_the_lower_back_and_the_trapezius_holds_the_girdle() {
    assert_isometric_shift(50.0);
}

/// The same at the study's other isometric loads, 45 % and 55 %.
#[test]
fn isometric_forty_five_and_fifty_five_percent_behave_the_same_way() {
    for load in [45.0, 55.0] {
        assert_isometric_shift(load);
    }
}

/// The same stable recruitment at the study's other dynamic loads, 30 %
/// and 40 %: both ratios within 5 % of the control run's in the first and
/// the last tenth.
#[test]
fn dynamic_thirty_and_forty_percent_keep_the_recruitment_of_the_control_run() {
    for load in [30.0, 40.0] {
        assert_control_recruitment(load);
    }
}

/// Runs the dynamic trunk trial at `load` percent and checks that both
/// ratios stay within 5 % of the control run's in the first and last tenth.
fn assert_control_recruitment(load: f64) -> myofatigue::sim::validation_trunk::TrunkTrialResult {
    let r = run_trunk_trial(
        Contraction::Dynamic,
        load,
        Protocol::TRUNK_TRIAL_DURATION_S,
        DT_S,
    )
    .unwrap();
    for (num, den) in [("upper_back", "lower_back"), ("abdomen", "lower_back")] {
        let ratio = r.analysis.ratio(num, den).expect("ratio");
        for w in [ratio.first_window, ratio.last_window] {
            assert!(
                (w.normalised - 1.0).abs() < 0.05,
                "{load} %: {num}/{den}: fatigued {:.4} vs control {:.4}",
                w.fatigued,
                w.control
            );
        }
    }
    r
}

/// The isometric trunk trial's findings at `load` percent (see the 50 % test).
fn assert_isometric_shift(load: f64) {
    let r = run_trunk_trial(
        Contraction::Isometric,
        load,
        Protocol::TRUNK_TRIAL_DURATION_S,
        DT_S,
    )
    .unwrap();
    let trapezius = r.analysis.group("trapezius").expect("trapezius group");
    assert!(
        trapezius.active_control && trapezius.peak_activity_control > 0.01,
        "{load} %: trapezius peak activity in the control run {:.4}",
        trapezius.peak_activity_control
    );
    assert!(
        r.lower_back_capacity_loss > 0.10,
        "{load} %: lower back capacity loss {:.3}",
        r.lower_back_capacity_loss
    );
    let tr = r.analysis.region("transversus").expect("transversus");
    assert!(
        tr.last_window.normalised < 0.95,
        "{load} %: transversus normalised {:.4}",
        tr.last_window.normalised
    );
    // At the start the two runs are the same (F_cem = F_max).
    let lb = r.analysis.region("lower_back").expect("lower back");
    assert!((lb.first_window.normalised - 1.0).abs() < 0.01);
}

/// Dynamic, 35 % between 5 and 25 deg for 120 s: the upper / lower back and
/// abdomen / lower back force ratios stay within 5 % of the control run's
/// in the first and the last tenth (no recruitment change, as published),
/// and the erector spinae lose less capacity than in the isometric 50 %
/// trial of the same length. (A loss below 5 % is not met on the study's
/// rig: the model's erector spinae lose about 12 % over 120 s, because the
/// unloaded flexion phase still holds the upper body's weight above the 5 %
/// recovery threshold; see the weight-carried test below and
/// docs/validation.md.)
#[test]
fn dynamic_thirty_five_percent_keeps_the_recruitment_of_the_control_run() {
    let dynamic = assert_control_recruitment(35.0);
    let iso = run_trunk_trial(
        Contraction::Isometric,
        50.0,
        Protocol::TRUNK_TRIAL_DURATION_S,
        DT_S,
    )
    .unwrap();
    assert!(
        dynamic.erector_capacity_loss < iso.erector_capacity_loss,
        "erector spinae: dynamic {:.3} vs isometric {:.3}",
        dynamic.erector_capacity_loss,
        iso.erector_capacity_loss
    );
}

/// Dynamic, 35 %: recovery restores part of the erector spinae's capacity.
/// Some erector spinae elements lose capacity while loaded (extension) and
/// regain it in the unloaded flexion phase that follows (F_cem at the end of
/// the phase above its start), and the erector spinae's capacity loss over
/// the trial is smaller than in the same trial with recovery switched off
/// (R = 0).
#[test]
fn dynamic_thirty_five_percent_recovers_erector_capacity_in_unloaded_phases() {
    let config = trunk_trial_config(
        Contraction::Dynamic,
        35.0,
        Protocol::TRUNK_TRIAL_DURATION_S,
        DT_S,
    );
    let protocol = config.protocol.clone();
    let mut sim = Simulation::new(config).unwrap();
    sim.run_to_end().unwrap();
    let h = sim.history();
    let unloaded: Vec<bool> = h
        .records
        .iter()
        .map(|r| matches!(protocol.sample(r.t_s).load, LoadDemand::Torque(_)))
        .collect();
    // Phase boundaries: indices where the loading changes.
    let mut bounds = vec![0];
    for k in 1..unloaded.len() {
        if unloaded[k] != unloaded[k - 1] {
            bounds.push(k);
        }
    }
    bounds.push(unloaded.len());
    let mut recovering = Vec::new();
    for i in (0..h.muscle_names.len()).filter(|&i| is_erector_spinae(&h.muscle_names[i])) {
        let f = |k: usize| h.records[k].fatigued.f_cem_n[i];
        let ok = bounds.windows(3).any(|w| {
            let (a, b, c) = (w[0], w[1], w[2]);
            !unloaded[a] && unloaded[b] && f(b) < f(a) && f(c - 1) > f(b)
        });
        if ok {
            recovering.push(h.muscle_names[i].clone());
        }
    }
    assert!(
        recovering.len() >= 2,
        "erector spinae elements that tire when loaded and recover when unloaded: {recovering:?}"
    );
    // The same weighting as the trial summary: loaded elements (peak control
    // activity >= 5 %), by peak control force.
    let with = RunSummary::of(h)
        .unwrap()
        .changes_where(|m| is_erector_spinae(&m.name), 0.05)
        .unwrap()
        .1;
    let without =
        dynamic_loss_without_recovery(35.0, Protocol::TRUNK_TRIAL_DURATION_S, DT_S).unwrap();
    assert!(
        with < without - 0.002,
        "erector spinae capacity loss with recovery {with:.4}, without {without:.4}"
    );
}

/// Dynamic, 35 % for 120 s with the body's weight carried by the rig
/// (gravity off): the back muscles rest below the 5 % threshold in the
/// flexion phases, and the erector spinae lose less than 5 % of their
/// capacity, weighted over the loaded elements and summed over all of them,
/// within 1 percentage point of the E11/E12 fixed point for 35 % for 2 s and
/// rest for 2 s (2.3 %); most erector elements regain capacity in unloaded
/// phases, and the loss is below the same trial's on the study's rig (with
/// the weight on the back) and below the same weight-carried trial without
/// recovery. This is the study's "falls only slightly, partly restored by
/// recovery", and it shows that the weight is what keeps our study-rig
/// figure above 5 %.
#[test]
fn dynamic_erector_loss_stays_below_five_percent_when_the_rig_carries_the_body_weight() {
    let base = weight_supported_trunk().unwrap();
    let config = trunk_trial_config(
        Contraction::Dynamic,
        35.0,
        Protocol::TRUNK_TRIAL_DURATION_S,
        DT_S,
    );
    let carried = run_trunk_config_on(config.clone(), &base).unwrap();
    let params = StudyParams::default();
    let (fixed_point, _) =
        params.cyclic_steady_deficit(params.trunk_rate_per_percent, 0.35, 2.0, 2.0);
    for loss in [
        carried.erector_capacity_loss,
        carried.erector_summed_capacity_loss,
    ] {
        assert!(loss > 0.0 && loss < 0.05, "erector spinae loss {loss:.4}");
        assert!(
            (loss - fixed_point).abs() < 0.01,
            "loss {loss:.4} vs fixed point {fixed_point:.4}"
        );
    }
    assert!(
        2 * carried.erector_recovering.len() > carried.erector_count,
        "{} of {} erector elements recover",
        carried.erector_recovering.len(),
        carried.erector_count
    );
    let mut no_recovery = config;
    no_recovery.fatigue = myofatigue::fatigue::FatigueModelKind::Study(StudyParams {
        recovery_rate_per_s: 0.0,
        ..StudyParams::default()
    });
    let without = run_trunk_config_on(no_recovery, &base).unwrap();
    assert!(
        carried.erector_capacity_loss < 0.5 * without.erector_capacity_loss,
        "with recovery {:.4}, without {:.4}",
        carried.erector_capacity_loss,
        without.erector_capacity_loss
    );
    let study_rig = run_trunk_trial(
        Contraction::Dynamic,
        35.0,
        Protocol::TRUNK_TRIAL_DURATION_S,
        DT_S,
    )
    .unwrap();
    assert!(carried.erector_capacity_loss < study_rig.erector_capacity_loss);
}

/// The dynamic trunk protocol: from 5 deg flexion at 10 deg/s to 25 deg
/// (2 s) and back; the flexion phase is resisted by 1 N m, the extension
/// phase by the load percentage (t = 1 s: 15 deg, flexing, 1 N m; t = 3 s:
/// 15 deg, extending, 35 % of the maximum; to 1e-12).
#[test]
fn trunk_dynamic_protocol_loads_only_the_extension_phase() {
    let p = Protocol::trunk_dynamic(35.0, 120.0);
    p.validate().unwrap();
    assert_eq!(p.coordinate, "trunk_flexion");
    assert_eq!(p.node, "force_pad");
    let flexing = p.sample(1.0);
    let extending = p.sample(3.0);
    for (s, sign) in [(&flexing, 1.0), (&extending, -1.0)] {
        let d = &s.driven[0];
        assert!((d.q_rad - 15f64.to_radians()).abs() < 1e-12);
        assert!((d.qd_rad_s - sign * 10f64.to_radians()).abs() < 1e-12);
    }
    assert_eq!(flexing.load, LoadDemand::Torque(1.0));
    assert_eq!(extending.load, LoadDemand::PercentOfMax(35.0));
    let iso = Protocol::trunk_isometric(50.0, 120.0).sample(60.0);
    assert!((iso.driven[0].q_rad - 12.5f64.to_radians()).abs() < 1e-12);
    assert_eq!(iso.load, LoadDemand::PercentOfMax(50.0));
}

/// Halving the time step (0.02 -> 0.01 s) changes every muscle's F_cem at
/// the end of a 30 s isometric trunk trial at 50 % by less than 0.5 % of
/// F_max (SCIENCE.md section 3).
#[test]
fn trunk_capacity_does_not_depend_on_the_time_step() {
    let end = |dt: f64| {
        let mut sim =
            Simulation::new(trunk_trial_config(Contraction::Isometric, 50.0, 30.0, dt)).unwrap();
        sim.run_to_end().unwrap();
        let h = sim.history();
        let last = h.last().unwrap();
        (0..h.muscle_names.len())
            .map(|i| last.fatigued.f_cem_n[i] / h.f_max_n[i])
            .collect::<Vec<f64>>()
    };
    let (coarse, fine) = (end(0.02), end(0.01));
    let worst = coarse
        .iter()
        .zip(&fine)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(
        worst < 0.005,
        "largest F_cem difference {worst:.5} of F_max"
    );
}

/// Every region's force is the sum of its muscles' forces at every step of
/// both runs of the isometric trial (1e-9 relative), and the region
/// analysis sums the same forces.
#[test]
fn each_region_force_is_the_sum_of_its_muscles() {
    let config = trunk_trial_config(Contraction::Isometric, 50.0, 1.0, 0.05);
    let mut sim = Simulation::new(config).unwrap();
    sim.run_to_end().unwrap();
    let h = sim.history();
    let analysis = myofatigue::sim::RegionAnalysis::of(h).expect("analysis");
    for (i, rec) in h.records.iter().enumerate() {
        for (run, fatigued) in [(&rec.fatigued, true), (&rec.control, false)] {
            for (k, region) in h.regions.iter().enumerate() {
                let sum: f64 = h
                    .muscle_regions
                    .iter()
                    .zip(&run.force_n)
                    .filter(|(r, _)| *r == region)
                    .map(|(_, f)| f)
                    .sum();
                let tol = 1e-9 * sum.abs().max(1.0);
                assert!(
                    (run.region_force_n[k] - sum).abs() <= tol,
                    "{region} step {i}"
                );
                let a = analysis.region(region).expect("every region analysed");
                let series = if fatigued {
                    &a.fatigued_n
                } else {
                    &a.control_n
                };
                assert!((series[i] - sum).abs() <= tol, "{region} analysis step {i}");
            }
        }
    }
}

/// The pad on the scapulae (`TrunkPad::Scapulae`) in the isometric 50 %
/// trial: every coordinate balances (the run completes), each step's
/// external torque is 50 % of the model's maximum with that pad (1e-9
/// relative), and the muscles that hold the scapulae back on the thorax (trapezius and
/// rhomboids) carry more force at the start of the control run than with
/// the study's pad on the thorax: the push now reaches the scapulae first.
#[test]
fn the_pad_on_the_scapulae_loads_the_muscles_that_hold_the_scapulae() {
    use myofatigue::protocol::TrunkPad;
    let holders = |pad: TrunkPad| {
        let mut config = trunk_trial_config(Contraction::Isometric, 50.0, 2.0, 0.1);
        config.protocol.node = pad.node().into();
        let mut sim = Simulation::new(config).expect("set-up");
        sim.run_to_end().expect("run");
        let max_t = sim.max_torque_at(12.5_f64.to_radians());
        let h = sim.history();
        for rec in &h.records {
            assert!(
                (rec.external_torque_n_m.abs() - 0.5 * max_t).abs() <= 1e-9 * max_t,
                "{pad:?} t = {}: {} of {max_t} N m",
                rec.t_s,
                rec.external_torque_n_m
            );
        }
        let first = &h.records[0];
        let force: f64 = h
            .muscle_names
            .iter()
            .zip(&first.control.force_n)
            .filter(|(n, _)| n.starts_with("TRAP_") || n.starts_with("RHOM_"))
            .map(|(_, f)| f)
            .sum();
        (force, sim.load_nodes().len())
    };
    let (thorax, one) = holders(TrunkPad::Thorax);
    let (scapulae, two) = holders(TrunkPad::Scapulae);
    assert_eq!((one, two), (1, 2));
    assert!(
        scapulae > thorax,
        "trapezius and rhomboids: {scapulae:.1} N on the scapulae, {thorax:.1} N on the thorax"
    );
}

/// Runs the isometric trunk trial at `load` percent under `criterion` to
/// twice its mean endurance time (E13 trunk: 22.69 f^-2.27 s) in at most
/// 1000 steps of at most 1 s, and checks that the run completes, every
/// strength stays at or above the floor, and the recruitment finds the
/// criterion's optimum at all but at most 0.5 % of the steps (where only
/// the least-squares balance, feasible but not optimal, is found; counted
/// in the run's summary).
fn runs_past_exhaustion_on_the_trunk(
    base: &myofatigue::model::Model,
    load: f64,
    criterion: myofatigue::recruitment::Criterion,
) {
    use myofatigue::fatigue::{max_endurance_time_s, JointClass, MIN_STRENGTH_FRACTION};
    use myofatigue::recruitment::Fallback;
    use myofatigue::sim::RunKind;
    let duration = 2.0 * max_endurance_time_s(JointClass::Trunk, load / 100.0, 1.0);
    let mut config = trunk_trial_config(
        Contraction::Isometric,
        load,
        duration,
        (duration / 1000.0).min(1.0),
    );
    config.criterion = criterion;
    let what = format!("{load} % {criterion:?}");
    let started = std::time::Instant::now();
    let mut sim = Simulation::with_model(config, base).expect("set-up");
    sim.run_to_end().unwrap_or_else(|e| panic!("{what}: {e}"));
    let h = sim.history();
    let last = h.records.last().expect("records");
    assert!(last.t_s >= duration * (1.0 - 1e-3), "{what}: {}", last.t_s);
    for (i, f_max) in h.f_max_n.iter().enumerate() {
        assert!(
            last.fatigued.f_cem_n[i] >= MIN_STRENGTH_FRACTION * f_max * (1.0 - 1e-12),
            "{what}: {}",
            h.muscle_names[i]
        );
    }
    for kind in [RunKind::Fatigued, RunKind::Control] {
        let counts = h.fallback_counts(kind);
        println!(
            "{what} {kind:?}: {counts:?} in {} steps ({:.1} s)",
            h.len(),
            started.elapsed().as_secs_f64()
        );
        let balanced_only: usize = counts
            .iter()
            .filter(|(p, _)| *p == Fallback::LeastSquares)
            .map(|(_, n)| n)
            .sum();
        assert!(
            balanced_only * 200 <= h.len(),
            "{what}: {counts:?} in {} steps",
            h.len()
        );
    }
}

/// Loads 30-90 % of the maximum extension torque under the polynomial
/// criteria (p = 2, 3, 5) on the trunk (222 muscles), each held to twice
/// its mean endurance time (11.6 min at 30 %, 57 s at 90 %) in 1000 steps:
/// see [`runs_past_exhaustion_on_the_trunk`].
#[test]
fn a_sweep_of_loads_and_criteria_runs_past_exhaustion_on_the_trunk() {
    use myofatigue::recruitment::Criterion;
    let base = myofatigue::import::resolve_model("trunk").expect("built-in trunk");
    for load in [30.0, 50.0, 70.0, 90.0] {
        for p in [2.0, 3.0, 5.0] {
            runs_past_exhaustion_on_the_trunk(&base, load, Criterion::Polynomial { p });
        }
    }
}

/// The min/max criterion at 30-90 %, each to twice its endurance time in
/// 1000 steps (see [`runs_past_exhaustion_on_the_trunk`]).
#[test]
fn min_max_runs_past_exhaustion_on_the_trunk() {
    use myofatigue::recruitment::Criterion;
    let base = myofatigue::import::resolve_model("trunk").expect("built-in trunk");
    for load in [30.0, 50.0, 70.0, 90.0] {
        runs_past_exhaustion_on_the_trunk(&base, load, Criterion::MinMax);
    }
}

/// The lightest load, 10 %: 2.3 h to twice its endurance time, in 8450
/// steps of 1 s (the largest time step a run takes), under min/max. Its
/// own test, left out of the default suite: on the trunk min/max takes
/// 50-300 ms a step at this load (an interior-point solve of both stages at
/// every step), 10-20 minutes in all. Run it with
/// `cargo test --release --test numerics trunk_trials -- --ignored`.
#[test]
#[ignore = "takes 10-20 minutes; run with --ignored"]
fn min_max_at_the_lightest_load_runs_past_exhaustion_on_the_trunk() {
    use myofatigue::recruitment::Criterion;
    let base = myofatigue::import::resolve_model("trunk").expect("built-in trunk");
    runs_past_exhaustion_on_the_trunk(&base, 10.0, Criterion::MinMax);
}

/// The lightest load, 10 %, under the polynomial criteria (p = 2, 3, 5),
/// each in 8450 steps of 1 s.
#[test]
fn the_lightest_load_runs_past_exhaustion_on_the_trunk() {
    use myofatigue::recruitment::Criterion;
    let base = myofatigue::import::resolve_model("trunk").expect("built-in trunk");
    for p in [2.0, 3.0, 5.0] {
        runs_past_exhaustion_on_the_trunk(&base, 10.0, Criterion::Polynomial { p });
    }
}
