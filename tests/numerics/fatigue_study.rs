//! The study's model (E9-E12) against its formulas and the published outcome.

use myofatigue::fatigue::{
    drive_constant_target, max_endurance_time_s, FatigueModel, JointClass, MuscleFatigueInput,
    MuscleFatigueState, StudyParams,
};

fn biceps() -> MuscleFatigueInput {
    MuscleFatigueInput::new("biceps", 430.75, JointClass::Elbow, "arm_flexor")
}

fn erector() -> MuscleFatigueInput {
    MuscleFatigueInput::new("erector_spinae", 800.0, JointClass::Trunk, "lower_back")
}

/// One step from F_cem0 with activity Act gives E11 written out as in
/// SCIENCE.md: `L = 100 Act`, `m = a L`, `F_cem0 / (1 + (m/100) dt)`, and the
/// same via E10: `F_out / Act(t+dt)` with `Act(t+dt) = Act (1 + (m/100) dt)`.
/// Both within 1e-15 relative, for arm and trunk rates, several activities
/// (including overload) and steps.
#[test]
fn study_one_step_equals_e11() {
    let model = StudyParams::default();
    for (m, a) in [(biceps(), 0.003182), (erector(), 0.00272)] {
        for f_cem0_fraction in [1.0, 0.8] {
            for activity in [0.06, 0.3, 0.6, 1.2] {
                for dt_s in [0.01, 0.5] {
                    let f_cem0 = f_cem0_fraction * m.f_max_n;
                    let force_n = activity * f_cem0;
                    let mut state = MuscleFatigueState {
                        f_cem_n: f_cem0,
                        ..model.initial_state(&m)
                    };
                    model.step(&m, &mut state, force_n, dt_s);
                    let load_percent = 100.0 * (force_n / f_cem0);
                    let slope = a * load_percent;
                    let e11 = f_cem0 / (1.0 + slope / 100.0 * dt_s);
                    let next_activity = (force_n / f_cem0) * (1.0 + slope / 100.0 * dt_s);
                    let e10 = force_n / next_activity;
                    for expected in [e11, e10] {
                        let relative = (state.f_cem_n - expected).abs() / expected;
                        assert!(
                            relative <= 1e-15,
                            "{} Act {activity} dt {dt_s}: {} vs {expected}",
                            m.name,
                            state.f_cem_n
                        );
                    }
                    assert!(!state.recovering);
                }
            }
        }
    }
}

/// After a 60 s hold at 50 %, removing the load gives E12 exactly:
/// `F_cem(t) = F_max + (F_cem0 - F_max) exp(-R t)` with R = 0.04 1/s, checked
/// at 1, 10, 50, 100 and 200 s within 1e-12 relative. A force just below the
/// threshold (Act 0.049) recovers the same way.
#[test]
fn study_recovery_follows_e12_after_load_is_removed() {
    let m = biceps();
    let model = StudyParams::default();
    for rest_activity in [0.0, 0.049] {
        let mut state = model.initial_state(&m);
        for _ in 0..6000 {
            model.step(&m, &mut state, 0.5 * m.f_max_n, 0.01);
        }
        let start = state.f_cem_n;
        assert!(
            start < 0.95 * m.f_max_n,
            "the hold fatigued the muscle: {start}"
        );
        let checkpoints = [100, 1000, 5000, 10000, 20000];
        for n in 1..=20000 {
            let force_n = rest_activity * state.f_cem_n;
            model.step(&m, &mut state, force_n, 0.01);
            if checkpoints.contains(&n) {
                let t = n as f64 * 0.01;
                let expected = m.f_max_n + (start - m.f_max_n) * (-0.04 * t).exp();
                let relative = (state.f_cem_n - expected).abs() / expected;
                assert!(
                    relative <= 1e-12,
                    "Act {rest_activity}, t {t}: {} vs {expected}",
                    state.f_cem_n
                );
                assert!(state.recovering);
            }
        }
    }
}

/// Capacity after a hold at constant force for the given duration and step.
fn capacity_after_hold(m: &MuscleFatigueInput, target: f64, duration_s: f64, dt_s: f64) -> f64 {
    let run = drive_constant_target(&StudyParams::default(), m, target, duration_s, dt_s)
        .expect("valid run");
    run.samples.last().expect("samples").f_cem_n
}

/// Halving dt changes F_cem after a 92 s hold at constant force by less than
/// 0.5 % (SCIENCE.md's requirement), for 30 % and 60 % loads and for steps
/// from 0.01 s up to 2 s.
#[test]
fn study_halving_dt_changes_capacity_after_92_s_hold_by_less_than_half_percent() {
    for m in [biceps(), erector()] {
        for target in [0.3, 0.6] {
            for dt_s in [0.01, 0.1, 2.0] {
                let coarse = capacity_after_hold(&m, target, 92.0, dt_s);
                let fine = capacity_after_hold(&m, target, 92.0, dt_s / 2.0);
                let change = (coarse - fine).abs() / fine;
                eprintln!(
                    "{} {target}: dt {dt_s} -> {}: change {:.2e}",
                    m.name,
                    dt_s / 2.0,
                    change
                );
                assert!(
                    change < 0.005,
                    "{} target {target} dt {dt_s}: change {change}",
                    m.name
                );
            }
        }
    }
}

/// The limit of E11 is `dF_cem/dt = -a F_out`, i.e. `F_cem0 - a F_out t` at
/// constant force. The exact discrete solution with `c = a F_out dt` is
/// `F_n = F_0 - n c + sum_{k<n} c^2 / (F_k + c)` (from
/// `F_{k+1} = F_k^2 / (F_k + c) = F_k - c + c^2 / (F_k + c)`), so the model
/// lies above the line by `0 < gap <= n c^2 / F_n`, a first-order error.
/// Checked: the sum form within 1e-12 relative at every step, the gap bound,
/// and that halving dt halves the gap (ratio 0.5 within 0.01).
#[test]
fn study_capacity_falls_linearly_with_cumulative_force_in_the_small_step_limit() {
    let m = biceps();
    let model = StudyParams::default();
    let a = 0.003182;
    let f_out = 0.4 * m.f_max_n;
    let gap_at_end = |dt_s: f64| {
        let c = a * f_out * dt_s;
        let mut state = model.initial_state(&m);
        let mut sum = 0.0;
        let steps = (150.0 / dt_s).round() as usize;
        let mut gap = 0.0;
        for n in 1..=steps {
            sum += c * c / (state.f_cem_n + c);
            model.step(&m, &mut state, f_out, dt_s);
            let exact_discrete = m.f_max_n - n as f64 * c + sum;
            assert!(
                (state.f_cem_n - exact_discrete).abs() <= 1e-12 * m.f_max_n,
                "dt {dt_s} n {n}"
            );
            let line = m.f_max_n - a * f_out * (n as f64 * dt_s);
            gap = state.f_cem_n - line;
            assert!(
                gap > 0.0 && gap <= n as f64 * c * c / state.f_cem_n,
                "dt {dt_s} n {n}: gap {gap}"
            );
        }
        gap
    };
    let coarse = gap_at_end(0.1);
    let fine = gap_at_end(0.05);
    let ratio = fine / coarse;
    assert!(
        (ratio - 0.5).abs() <= 0.01,
        "gap ratio {ratio} (gaps {coarse}, {fine})"
    );
}

/// What a constant hold at L % of F_max for `duration_s` does to the study model.
struct HoldOutcome {
    capacity_loss: f64,
    activity_rise: f64,
    sof_percent: f64,
}

fn hold(m: &MuscleFatigueInput, load: f64, duration_s: f64) -> HoldOutcome {
    let run = drive_constant_target(&StudyParams::default(), m, load, duration_s, 0.01)
        .expect("valid run");
    let first = run.samples.first().expect("samples");
    let last = run.samples.last().expect("samples");
    assert!(
        run.endurance_time_s.is_none(),
        "the force stays constant over the hold"
    );
    HoldOutcome {
        capacity_loss: 1.0 - last.f_cem_n / first.f_cem_n,
        activity_rise: last.activity / first.activity - 1.0,
        sof_percent: last.sof_percent,
    }
}

/// The published outcome: holding L % of F_max for the elbow model's MET(L)
/// costs about 10-15 % of capacity and raises activity by about 10-15 %; the
/// 1/100 of E11 is what keeps it at that scale (without it the capacity
/// would be gone within seconds).
///
/// At constant force the loss is `a L MET(L) = a 17.98 c L^-1.21`, so it
/// grows toward low loads: the band holds from 50 % to 60 % (asserted), while
/// 30-45 % lose up to 23 %. Every load must follow that law within 0.5 %
/// (the discrete gap is far smaller), lose 9-25 % of capacity, and gain
/// activity `1/(1 - loss) - 1` within 1e-9.
#[test]
fn study_hold_for_elbow_endurance_time_loses_about_ten_to_fifteen_percent() {
    let m = biceps();
    let a = 0.003182;
    eprintln!("load  MET_s   capacity_loss_%  activity_rise_%  SoF_%");
    for percent in [30, 35, 40, 45, 50, 55, 60] {
        let load = f64::from(percent) / 100.0;
        let met_s = max_endurance_time_s(JointClass::Elbow, load, 0.95);
        let outcome = hold(&m, load, met_s);
        eprintln!(
            "{percent:>3} % {met_s:>7.1} {:>12.2} {:>16.2} {:>10.1}",
            100.0 * outcome.capacity_loss,
            100.0 * outcome.activity_rise,
            outcome.sof_percent
        );
        let law = a * 17.98 * 0.95 * load.powf(-1.21);
        assert!(
            (outcome.capacity_loss - law).abs() <= 0.005 * law,
            "{percent} %: loss {} vs {law}",
            outcome.capacity_loss
        );
        assert!(
            (0.09..=0.25).contains(&outcome.capacity_loss),
            "{percent} %: loss {}",
            outcome.capacity_loss
        );
        let rise_from_loss = 1.0 / (1.0 - outcome.capacity_loss) - 1.0;
        assert!((outcome.activity_rise - rise_from_loss).abs() <= 1e-9);
        if percent >= 50 {
            assert!(
                (0.10..=0.15).contains(&outcome.capacity_loss),
                "{percent} %: loss {}",
                outcome.capacity_loss
            );
            assert!(
                (0.10..=0.15).contains(&outcome.activity_rise),
                "{percent} %: rise {}",
                outcome.activity_rise
            );
        }
    }
}

/// The same hold for the study's measured mean biceps endurance times
/// (2.44, 1.86, 1.53, 1.28 min at 30-60 %): the loss is `a L T`, 14-15 %
/// at every load, inside the published 10-15 % band (asserted), and nearly
/// independent of the load (spread below 1 percentage point).
#[test]
fn study_hold_for_measured_biceps_endurance_times_loses_ten_to_fifteen_percent_at_every_load() {
    let m = biceps();
    let mut losses = Vec::new();
    eprintln!("load  T_s   capacity_loss_%  activity_rise_%  SoF_%");
    for (percent, minutes) in [(30, 2.44), (40, 1.86), (50, 1.53), (60, 1.28)] {
        let load = f64::from(percent) / 100.0;
        let duration_s = minutes * 60.0;
        let outcome = hold(&m, load, duration_s);
        eprintln!(
            "{percent:>3} % {duration_s:>6.1} {:>12.2} {:>16.2} {:>10.1}",
            100.0 * outcome.capacity_loss,
            100.0 * outcome.activity_rise,
            outcome.sof_percent
        );
        let expected = 0.003182 * load * duration_s;
        assert!((outcome.capacity_loss - expected).abs() <= 0.005 * expected);
        assert!(
            (0.10..=0.15).contains(&outcome.capacity_loss),
            "{percent} %: loss {}",
            outcome.capacity_loss
        );
        losses.push(outcome.capacity_loss);
    }
    let spread = losses.iter().cloned().fold(f64::MIN, f64::max)
        - losses.iter().cloned().fold(f64::MAX, f64::min);
    assert!(spread < 0.01, "loss spread {spread}");
}

/// The rate a comes, in order, from the run override, the muscle's own rate,
/// then its region (arm 0.003182, trunk 0.00272); a trunk muscle at 50 %
/// fatigues by the trunk rate (checked through one E11 step).
#[test]
fn study_rate_follows_override_then_muscle_then_region() {
    let model = StudyParams::default();
    let trunk = erector();
    assert_eq!(model.rate_for(&trunk), Some(0.00272));
    assert_eq!(model.rate_for(&biceps()), Some(0.003182));
    for region in ["upper_back", "lower_back", "abdomen", "transversus"] {
        let m = MuscleFatigueInput::new("m", 100.0, JointClass::Trunk, region);
        assert_eq!(model.rate_for(&m), Some(0.00272), "{region}");
    }
    let own = MuscleFatigueInput {
        rate_per_percent: Some(0.005),
        ..trunk.clone()
    };
    assert_eq!(model.rate_for(&own), Some(0.005));
    let run_wide = StudyParams {
        rate_override: Some(0.001),
        ..StudyParams::default()
    };
    assert_eq!(run_wide.rate_for(&own), Some(0.001));

    let mut state = model.initial_state(&trunk);
    model.step(&trunk, &mut state, 0.5 * trunk.f_max_n, 1.0);
    let expected = trunk.f_max_n / (1.0 + 0.00272 * 50.0 / 100.0);
    assert!((state.f_cem_n - expected).abs() <= 1e-12 * expected);
}

/// At constant force F_cem falls on the line `F_max (1 - a target t)`, so
/// the target is lost at `(1 - target) / (a target)`; the driver's
/// interpolated endurance time agrees within 1e-4 relative. After that the
/// force is limited to F_cem (activity 1).
#[test]
fn study_endurance_time_under_constant_target_is_linear_decay_time() {
    let m = biceps();
    for target in [0.3, 0.5, 0.8] {
        let expected = (1.0 - target) / (0.003182 * target);
        let run = drive_constant_target(&StudyParams::default(), &m, target, 1.2 * expected, 0.01)
            .expect("valid run");
        let got = run.endurance_time_s.expect("must exhaust");
        assert!(
            (got - expected).abs() <= 1e-4 * expected,
            "target {target}: {got} vs {expected}"
        );
        let last = run.samples.last().expect("samples");
        assert!((last.activity - 1.0).abs() <= 1e-12 && last.force_n < target * m.f_max_n);
    }
}

/// Alternating a constant force (35 % or 60 % of F_max for 2 s) with rest
/// (2 s, 4 s) settles to the fixed point of
/// [`StudyParams::cyclic_steady_deficit`]: after 150 cycles at dt = 0.01 s
/// the stepped deficit at the end of the rest and at the end of the loaded
/// phase agree with it within 0.5 % relative (E11's step differs from
/// `dF_cem/dt = -a F` by a relative O(a Act dt)). For the trunk rate at
/// 35 % and 2 s + 2 s the deficit is about 2.3 % — what recovery holds a
/// dynamic trial to when the muscle rests in every unloaded phase. Without
/// recovery there is no fixed point.
#[test]
fn study_alternating_load_and_rest_settles_to_the_cyclic_fixed_point() {
    let m = erector();
    let model = StudyParams::default();
    let dt_s = 0.01;
    for (activity, loaded_s, rest_s) in [(0.35, 2.0, 2.0), (0.6, 2.0, 4.0)] {
        let (rest_end, loaded_end) =
            model.cyclic_steady_deficit(0.00272, activity, loaded_s, rest_s);
        let mut state = model.initial_state(&m);
        let (loaded_steps, rest_steps) = (
            (loaded_s / dt_s).round() as usize,
            (rest_s / dt_s).round() as usize,
        );
        let (mut got_loaded, mut got_rest) = (0.0, 0.0);
        for _ in 0..150 {
            for _ in 0..loaded_steps {
                model.step(&m, &mut state, activity * m.f_max_n, dt_s);
            }
            got_loaded = 1.0 - state.f_cem_n / m.f_max_n;
            for _ in 0..rest_steps {
                model.step(&m, &mut state, 0.0, dt_s);
            }
            got_rest = 1.0 - state.f_cem_n / m.f_max_n;
        }
        for (got, expected) in [(got_rest, rest_end), (got_loaded, loaded_end)] {
            assert!(
                (got - expected).abs() <= 5e-3 * expected,
                "Act {activity}, {loaded_s} s + {rest_s} s: {got} vs {expected}"
            );
        }
        if activity == 0.35 {
            assert!((0.022..0.024).contains(&rest_end), "{rest_end}");
        }
    }
    let no_recovery = StudyParams {
        recovery_rate_per_s: 0.0,
        ..StudyParams::default()
    };
    assert!(no_recovery
        .cyclic_steady_deficit(0.00272, 0.35, 2.0, 2.0)
        .0
        .is_infinite());
}
