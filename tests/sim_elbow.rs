//! The study's elbow trials (SCIENCE.md sections 3, 5, 6) on the built-in arm.

use myofatigue::fatigue::FatigueModelKind;
use myofatigue::protocol::ResistDirection;
use myofatigue::sim::{History, Quantity, RunKind, SimConfig, Simulation};

use myofatigue::sim::validation::{run_trial, Contraction, ElbowGroup};

fn run(config: SimConfig) -> Simulation {
    let mut sim = Simulation::new(config).expect("simulation set-up");
    sim.run_to_end().expect("simulation runs");
    sim
}

fn trial(load: f64, minutes: f64, resist: ResistDirection, dt_s: f64) -> Simulation {
    let mut config = SimConfig::elbow_isometric(load, minutes * 60.0);
    config.protocol.resist = resist;
    config.dt_s = dt_s;
    run(config)
}

/// Every isometric trial of a group held for the study's mean endurance
/// time (study subject and strength factor): the loaded elbow flexors (or
/// extensors) lose 8-18 % of capacity, and the muscle the study measured
/// (biceps or triceps brachii) loses 8-18 % with its activity rising 8-20 %
/// (published: biceps about 10 % and 10-15 %, triceps 10-15 % and 5-10 %).
fn isometric_trials_lose_capacity_as_published(group: ElbowGroup) {
    for (load, minutes) in group.endurance_min() {
        let r = run_trial(group, Contraction::Isometric, load, minutes * 60.0, 0.02)
            .expect("trial runs");
        println!(
            "{} {load} %: {} activity +{:.1} %, capacity -{:.1} %; region activity +{:.1} %, capacity -{:.1} %; SoF {:.1} %",
            group.name(),
            group.name(),
            r.muscle_activity_change * 100.0,
            r.muscle_capacity_loss * 100.0,
            r.activity_change * 100.0,
            r.capacity_loss * 100.0,
            r.state_of_fatigue_percent
        );
        assert!(
            (0.08..=0.18).contains(&r.capacity_loss),
            "{load} %: region capacity loss {}",
            r.capacity_loss
        );
        assert!(
            (0.08..=0.18).contains(&r.muscle_capacity_loss),
            "{load} %: capacity loss {}",
            r.muscle_capacity_loss
        );
        assert!(
            (0.08..=0.20).contains(&r.muscle_activity_change),
            "{load} %: activity rise {}",
            r.muscle_activity_change
        );
    }
}

/// Biceps: see [`isometric_trials_lose_capacity_as_published`].
#[test]
fn isometric_biceps_trials_lose_capacity_as_published() {
    isometric_trials_lose_capacity_as_published(ElbowGroup::Biceps);
}

/// Triceps: see [`isometric_trials_lose_capacity_as_published`].
#[test]
fn isometric_triceps_trials_lose_capacity_as_published() {
    isometric_trials_lose_capacity_as_published(ElbowGroup::Triceps);
}

/// The control run keeps full strength through a fatiguing trial.
#[test]
fn control_run_stays_at_full_strength() {
    let sim = trial(60.0, 1.0, ResistDirection::Flexion, 0.05);
    let h = sim.history();
    assert!(h
        .last()
        .unwrap()
        .fatigued
        .f_cem_n
        .iter()
        .zip(&h.f_max_n)
        .any(|(f, m)| f < &(0.95 * m)));
    for rec in &h.records {
        assert_eq!(&rec.control.f_cem_n, &h.f_max_n);
    }
}

/// A dynamic trial (35-145 deg at 60 deg/s, loaded in the concentric phase)
/// changes the loaded muscles' activity much less than an isometric trial of
/// the same load and duration: less than half the isometric rise, for both groups.
#[test]
fn dynamic_trials_change_activity_much_less_than_isometric_ones() {
    for group in [ElbowGroup::Biceps, ElbowGroup::Triceps] {
        let iso = run_trial(group, Contraction::Isometric, 50.0, 92.0, 0.02).unwrap();
        let dynamic = run_trial(group, Contraction::Dynamic, 50.0, 92.0, 0.02).unwrap();
        println!(
            "{} 50 %: dynamic activity change {:+.1} %, isometric {:+.1} %",
            group.name(),
            dynamic.activity_change * 100.0,
            iso.activity_change * 100.0
        );
        assert!(
            dynamic.activity_change.abs() < 0.5 * iso.activity_change,
            "{group:?}: {dynamic:?} vs {iso:?}"
        );
    }
}

/// Largest relative change of a muscle's end F_cem between the 92 s / 50 %
/// biceps trial at dt = 0.02 s and at 0.01 s under `fatigue`.
fn end_strength_change_on_halving_dt(fatigue: &FatigueModelKind) -> f64 {
    let at = |dt_s: f64| {
        let mut config = SimConfig::elbow_isometric(50.0, 1.53 * 60.0);
        config.fatigue = fatigue.clone();
        config.dt_s = dt_s;
        run(config)
    };
    let (coarse, fine) = (at(0.02), at(0.01));
    let (a, b) = (
        coarse.history().last().unwrap(),
        fine.history().last().unwrap(),
    );
    assert!((a.t_s - b.t_s).abs() < 1e-9);
    let mut worst: f64 = 0.0;
    for i in 0..a.fatigued.f_cem_n.len() {
        let rel = (a.fatigued.f_cem_n[i] - b.fatigued.f_cem_n[i]).abs() / b.fatigued.f_cem_n[i];
        worst = worst.max(rel);
    }
    worst
}

/// Halving the time step changes the end F_cem of every muscle by less
/// than 0.5 % (SCIENCE.md section 3; 50 % biceps trial, 92 s, dt 0.02 vs
/// 0.01 s), under each fatigue model: the study's, Ma 2009 and 3CC-r.
#[test]
fn halving_the_time_step_changes_end_strength_by_less_than_half_a_percent() {
    for fatigue in [
        FatigueModelKind::default(),
        FatigueModelKind::Ma2009(Default::default()),
        FatigueModelKind::ThreeCompartment(Default::default()),
    ] {
        let worst = end_strength_change_on_halving_dt(&fatigue);
        println!(
            "{}: largest relative end F_cem change when halving dt: {:.4} %",
            fatigue.name(),
            worst * 100.0
        );
        assert!(worst < 0.005, "{}: {worst}", fatigue.name());
    }
}

/// After the load is removed (alternating 50 % / 0 % of a triceps trial,
/// where the unloaded extensors fall silent), a muscle recovers
/// exactly by E12: F_cem(t) = F_max + (F_cem(t0) - F_max) exp(-R (t - t0)),
/// within 1e-9 relative.
#[test]
fn recovery_follows_e12_after_the_load_is_removed() {
    let mut config = SimConfig::elbow_isometric(50.0, 40.0);
    config.protocol.kind = myofatigue::protocol::ProtocolKind::Alternating {
        angle_deg: 90.0,
        loads_percent: vec![50.0, 0.0],
        phase_s: 20.0,
    };
    config.protocol.resist = ResistDirection::Extension;
    let sim = run(config);
    let h: &History = sim.history();
    // The muscle that tired most among those whose activity falls below the
    // recovery threshold once the load is off (the forearm's own weight
    // keeps some flexors above it).
    let k0 = h.records.iter().position(|r| r.t_s >= 20.5).unwrap();
    let i = (0..h.muscle_names.len())
        .filter(|&i| {
            h.range(20.5, 39.9)
                .iter()
                .all(|r| r.fatigued.activity[i] < 0.05)
        })
        .min_by(|&a, &b| {
            let frac = |i: usize| h.records[k0].fatigued.f_cem_n[i] / h.f_max_n[i];
            frac(a).total_cmp(&frac(b))
        })
        .unwrap();
    let name = &h.muscle_names[i];
    let series = h
        .muscle_series(name, RunKind::Fatigued, Quantity::FCem)
        .unwrap();
    let (t0, f0) = series[k0];
    let f_max = h.f_max_n[i];
    println!(
        "recovering muscle {name}: F_cem/F_max {:.4} at t = {t0} s",
        f0 / f_max
    );
    assert!(f0 < f_max * 0.99, "muscle {name} must have fatigued first");
    for &(t, f) in series[k0..].iter().filter(|(t, _)| *t <= 40.0 - 0.05) {
        let expected = f_max + (f0 - f_max) * (-0.04 * (t - t0)).exp();
        assert!(
            (f - expected).abs() < 1e-9 * f_max,
            "t={t}: {f} vs {expected}"
        );
    }
}

/// With fatigue `none` the fatigued run equals the control run at every step.
#[test]
fn no_fatigue_run_equals_the_control_run() {
    let mut config = SimConfig::elbow_isometric(50.0, 5.0);
    config.fatigue = FatigueModelKind::None;
    let sim = run(config);
    for rec in &sim.history().records {
        assert_eq!(rec.fatigued.f_cem_n, rec.control.f_cem_n);
        for (a, b) in rec.fatigued.force_n.iter().zip(&rec.control.force_n) {
            assert!((a - b).abs() < 1e-6 * a.abs().max(1.0));
        }
    }
}

/// E8 in the simulation: at every step the recruitment's strengths are the
/// muscles' current F_cem, so activity = force / F_cem(t) of the same
/// record (1e-12 relative) in the fatigued run, while the control run
/// divides by F_max; 30 s into a 50 % trial the biceps' F_cem is well below
/// F_max, so the two differ.
#[test]
fn activity_is_force_over_the_current_strength() {
    let sim = trial(50.0, 0.5, ResistDirection::Flexion, 0.01);
    let h = sim.history();
    let bic = h.muscle_index("BIClong").expect("BIClong");
    for r in h.records.iter().step_by(500) {
        for (run, kind) in [(&r.fatigued, "fatigued"), (&r.control, "control")] {
            for i in 0..h.muscle_names.len() {
                let expected = run.force_n[i] / run.f_cem_n[i];
                assert!(
                    (run.activity[i] - expected).abs() <= 1e-12 * expected.abs().max(1e-12),
                    "{kind} {} at {} s: {} vs {expected}",
                    h.muscle_names[i],
                    r.t_s,
                    run.activity[i]
                );
            }
            if kind == "control" {
                assert_eq!(run.f_cem_n[bic], h.f_max_n[bic]);
            }
        }
    }
    let last = h.records.last().expect("records");
    assert!(last.fatigued.f_cem_n[bic] < 0.97 * h.f_max_n[bic]);
}

/// The kinetic strength factor from a measured MVC force: with the factor
/// `calibrate_strength_factor` returns for the study's mean biceps and
/// triceps MVC forces (430.75 N, 301.85 N), the model's maximum force at
/// the load node is that force within 1e-5 relative; the maximum force is
/// the maximum torque over the lever (0.15 m scaled with the forearm), and
/// grows with the factor. With the study's own factors our arm is stronger
/// than its subjects (the study fitted them on another model), which the
/// validation report states.
#[test]
fn strength_factor_calibrates_to_a_measured_mvc_force() {
    use myofatigue::sim::validation::{elbow_trial_config, Contraction, ElbowGroup};
    use myofatigue::sim::{calibrate_strength_factor, mvc_force_n};
    for group in [ElbowGroup::Biceps, ElbowGroup::Triceps] {
        let config = elbow_trial_config(group, Contraction::Isometric, 50.0, 1.0, 0.01);
        let (target, _) = group.published_mvc_force_n();
        let k = calibrate_strength_factor(&config, target).unwrap();
        let mut calibrated = config.clone();
        calibrated.subject.strength_factor = k;
        let force = mvc_force_n(&calibrated).unwrap();
        println!(
            "{}: factor {:.3} -> MVC {force:.2} N (study factor {} -> {:.1} N)",
            group.name(),
            k,
            group.strength_factor(),
            mvc_force_n(&config).unwrap()
        );
        assert!(
            (force - target).abs() < 1e-5 * target,
            "{force} vs {target}"
        );
        let mut stronger = calibrated.clone();
        stronger.subject.strength_factor = 1.5 * k;
        assert!(mvc_force_n(&stronger).unwrap() > 1.4 * target);
        let sim = Simulation::new(calibrated).unwrap();
        let q = 90f64.to_radians();
        let lever = sim.max_torque_at(q) / sim.max_force_at(q).unwrap();
        assert!((0.13..0.17).contains(&lever), "lever {lever} m");
    }
    let config = elbow_trial_config(ElbowGroup::Biceps, Contraction::Isometric, 50.0, 1.0, 0.01);
    assert!(calibrate_strength_factor(&config, -1.0).is_err());
}

/// The control run (no fatigue) counts its state of fatigue (E14) with the
/// configured model's subject factor c: the elbow's MET is proportional to
/// c, so with c = 0.8 instead of the default 0.95 the control state of
/// fatigue of every muscle on the elbow's endurance curve (the elbow
/// flexors here) is 0.95 / 0.8 times as large, and every other muscle's is
/// unchanged (1e-9 relative; the control run's activities do not depend on
/// c). It used to keep the default c.
#[test]
fn the_control_run_counts_its_state_of_fatigue_with_the_configured_c() {
    let end_sof = |c: Option<&str>| {
        let mut config = SimConfig::elbow_isometric(50.0, 5.0);
        config.dt_s = 0.05;
        if let Some(c) = c {
            config.fatigue.apply_params(&format!("c={c}")).expect("c");
        }
        let sim = run(config);
        let h = sim.history();
        let last = h.last().expect("records");
        h.muscle_names
            .iter()
            .cloned()
            .zip(last.control.state_of_fatigue_percent.iter().copied())
            .collect::<Vec<(String, f64)>>()
    };
    let default = end_sof(None);
    let smaller = end_sof(Some("0.8"));
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1e-12);
    let mut scaled = Vec::new();
    for ((name, d), (_, s)) in default.iter().zip(&smaller) {
        if close(*s, d * 0.95 / 0.8) && *d > 0.0 {
            scaled.push(name.as_str());
        } else {
            assert!(
                close(*s, *d),
                "{name}: {s} vs {d} (neither scaled nor unchanged)"
            );
        }
    }
    for flexor in ["BIClong", "BICshort", "BRA"] {
        assert!(scaled.contains(&flexor), "{flexor} not scaled: {scaled:?}");
    }
}

/// Where every run of `sim` stands after `run_to_end`: it reached
/// `duration_s`, no strength fell below the floor, and the recruitment
/// found the criterion's optimum at every step (no least-squares balance).
fn assert_completes(sim: &Simulation, duration_s: f64, what: &str) {
    let h = sim.history();
    let last = h.records.last().expect("records");
    assert!(
        sim.is_finished() && last.t_s >= duration_s - 1.5 * sim.config().dt_s,
        "{what}: stopped at {} s of {duration_s} s",
        last.t_s
    );
    let floor = myofatigue::fatigue::MIN_STRENGTH_FRACTION;
    for (i, f_max) in h.f_max_n.iter().enumerate() {
        let f = last.fatigued.f_cem_n[i];
        assert!(
            f >= floor * f_max * (1.0 - 1e-12),
            "{what}: {} at {f} N of {f_max} N",
            h.muscle_names[i]
        );
    }
    for kind in [RunKind::Fatigued, RunKind::Control] {
        let counts = h.fallback_counts(kind);
        assert!(
            counts
                .iter()
                .all(|(path, _)| *path != myofatigue::recruitment::Fallback::LeastSquares),
            "{what}: {counts:?}"
        );
    }
}

/// The default set-up (50 % at 90 deg, the study's fatigue model) and a 20 %
/// load run to 1800 s, far past exhaustion (at 50 % the mean endurance time is
/// about 79 s): the elbow flexors fall to the strength floor around 610 s,
/// the other muscles take the load (activities in the hundreds reported as
/// overload), and the recruitment stays optimal. Both used to stop, at
/// 614.6 s and 1425.8 s, with the interior-point solver's
/// InsufficientProgress.
#[test]
fn the_default_set_up_and_a_light_load_run_to_1800_s() {
    for load in [50.0, 20.0] {
        let sim = run(SimConfig::elbow_isometric(load, 1800.0));
        assert_completes(&sim, 1800.0, &format!("{load} %"));
        if load == 50.0 {
            // The flexors really are exhausted: the biceps holds the floor.
            let h = sim.history();
            let i = h.muscle_names.iter().position(|n| n == "BIClong").unwrap();
            let last = h.records.last().unwrap();
            let floor = myofatigue::fatigue::MIN_STRENGTH_FRACTION * h.f_max_n[i];
            assert!(
                (last.fatigued.f_cem_n[i] - floor).abs() <= 1e-9 * floor,
                "{} vs floor {floor}",
                last.fatigued.f_cem_n[i]
            );
        }
    }
}

/// Twice the mean endurance time (E13, elbow c = 0.95) of a relative load,
/// seconds.
fn past_exhaustion_s(load_percent: f64) -> f64 {
    2.0 * myofatigue::fatigue::max_endurance_time_s(
        myofatigue::fatigue::JointClass::Elbow,
        load_percent / 100.0,
        0.95,
    )
}

/// Loads 10-90 % under every criterion (p = 2, 3, 5 and min/max) on the arm,
/// each run to twice its mean endurance time (24 min at 10 %, 42 s at 90 %)
/// in 5000 steps (1 s steps at 10 %): every run completes with the criterion's optimum at every
/// step.
#[test]
fn a_sweep_of_loads_and_criteria_runs_past_exhaustion_on_the_arm() {
    use myofatigue::recruitment::Criterion;
    for load in [10.0, 30.0, 50.0, 70.0, 90.0] {
        for criterion in [
            Criterion::Polynomial { p: 2.0 },
            Criterion::Polynomial { p: 3.0 },
            Criterion::Polynomial { p: 5.0 },
            Criterion::MinMax,
        ] {
            let duration = past_exhaustion_s(load);
            let mut config = SimConfig::elbow_isometric(load, duration);
            config.criterion = criterion;
            config.dt_s = (duration / 5000.0).min(1.0);
            let sim = run(config);
            assert_completes(&sim, duration, &format!("{load} % {criterion:?}"));
        }
    }
}
