//! 3CC-r and Ma 2009 against their closed-form solutions.

use myofatigue::fatigue::{
    drive_constant_target, Compartments, FatigueModel, JointClass, Ma2009Params,
    MuscleFatigueInput, RestRecoveryVariant, ThreeCompartmentParams,
};

fn muscle(joint: JointClass) -> MuscleFatigueInput {
    MuscleFatigueInput::new("biceps", 430.75, joint, "arm_flexor")
}

/// The 3CC-r defaults and the joint table are SCIENCE.md's literal values:
/// r = 15, LD = LR = 10 1/s, r applied while the muscle relaxes, and (F, R)
/// per joint (exact).
#[test]
fn three_compartment_defaults_and_joint_rates_are_the_published_ones() {
    let d = ThreeCompartmentParams::default();
    assert_eq!(
        (d.rest_multiplier, d.ld_per_s, d.lr_per_s),
        (15.0, 10.0, 10.0)
    );
    assert_eq!(d.rest_variant, RestRecoveryVariant::WhileRelaxing);
    assert_eq!((d.f_per_s, d.r_recovery_per_s), (None, None));
    let published = [
        (JointClass::Elbow, 0.00912, 0.00094),
        (JointClass::Shoulder, 0.01820, 0.00168),
        (JointClass::Trunk, 0.00755, 0.00075),
        (JointClass::Knee, 0.01500, 0.00149),
        (JointClass::Ankle, 0.00589, 0.00058),
        (JointClass::Grip, 0.00980, 0.00064),
        (JointClass::General, 0.00970, 0.00091),
    ];
    assert_eq!(published.len(), JointClass::ALL.len());
    for (joint, f, r) in published {
        let rates = joint.three_compartment_rates();
        assert_eq!((rates.f_per_s, rates.r_per_s), (f, r), "{joint}");
    }
}

/// Closed-form MF of 3CC-r while MA is held at TL (see the test below).
fn held_fatigued_fraction(f: f64, r: f64, tl: f64, t_s: f64) -> f64 {
    f * tl / r * (1.0 - (-r * t_s).exp())
}

/// Closed-form endurance time of 3CC-r: MF reaches 1 - TL.
fn held_endurance_time_s(f: f64, r: f64, tl: f64) -> f64 {
    -(1.0 - r * (1.0 - tl) / (f * tl)).ln() / r
}

/// While the controller keeps MA at TL, `dMF/dt = F TL - R MF` (R, not r R:
/// the controller's equilibrium `MA* = LD TL / (LD + F)` lies just below TL,
/// so the muscle is not relaxing), whose solution from MF(0) = 0 is
/// `MF = (F TL / R)(1 - exp(-R t))`. This holds as long as MR can feed the
/// controller, i.e. until MF approaches `1 - TL`. Checked at dt = 0.01 s for
/// several loads and two joints to within 2e-3 absolute, up to 95 % of the
/// endurance time (or 3000 s when the load can be held for ever).
#[test]
fn three_compartment_fatigued_fraction_follows_closed_form_while_activation_holds_target() {
    for joint in [JointClass::Elbow, JointClass::Shoulder] {
        let m = muscle(joint);
        let rates = joint.three_compartment_rates();
        let model = ThreeCompartmentParams::default();
        for tl in [0.05, 0.2, 0.3, 0.5, 0.7, 0.9] {
            let finite = tl > rates.r_per_s / (rates.f_per_s + rates.r_per_s);
            let horizon_s = if finite {
                0.95 * held_endurance_time_s(rates.f_per_s, rates.r_per_s, tl)
            } else {
                3000.0
            };
            let run = drive_constant_target(&model, &m, tl, horizon_s, 0.01).expect("valid run");
            let mut worst = 0.0_f64;
            for s in &run.samples {
                let mf = s.mf.expect("3CC-r has compartments");
                let expected = held_fatigued_fraction(rates.f_per_s, rates.r_per_s, tl, s.t_s);
                worst = worst.max((mf - expected).abs());
            }
            assert!(
                worst <= 2e-3,
                "{joint} TL {tl}: MF differs from the closed form by {worst}"
            );
        }
    }
}

/// The endurance time (capacity 1 - MF below TL) follows
/// `ET = -ln(1 - R (1 - TL) / (F TL)) / R`, finite only for
/// `TL > R / (F + R)` (0.093 for the elbow). Checked within 3 % for loads
/// from 15 % to 90 % at dt = 0.01 s, for the elbow and for shoulder rates
/// chosen with `for_joint` on an elbow muscle (the override must win).
#[test]
fn three_compartment_endurance_time_matches_closed_form_for_loads_above_threshold() {
    let cases = [
        (ThreeCompartmentParams::default(), JointClass::Elbow),
        (
            ThreeCompartmentParams::for_joint(JointClass::Shoulder),
            JointClass::Shoulder,
        ),
    ];
    for (model, rates_of) in cases {
        let m = muscle(JointClass::Elbow);
        let rates = rates_of.three_compartment_rates();
        for tl in [0.15, 0.2, 0.3, 0.5, 0.7, 0.9] {
            let expected = held_endurance_time_s(rates.f_per_s, rates.r_per_s, tl);
            let run =
                drive_constant_target(&model, &m, tl, 1.2 * expected, 0.01).expect("valid run");
            let got = run
                .endurance_time_s
                .expect("load above R/(F+R) must exhaust");
            let relative = (got - expected).abs() / expected;
            eprintln!(
                "{rates_of} rates, TL {tl}: ET {got:.2} s, closed form {expected:.2} s ({:.3} %)",
                100.0 * relative
            );
            assert!(
                relative <= 0.03,
                "{rates_of} TL {tl}: ET {got} s vs {expected} s"
            );
        }
    }
}

/// Below `TL = R / (F + R)` MF settles at `F TL / R < 1 - TL`, so the target
/// is held for ever: no endurance time over 20000 s (dt = 0.1 s, substepped),
/// and the capacity ends at `1 - F TL / R` within 2e-3.
#[test]
fn three_compartment_holds_loads_below_r_over_f_plus_r_indefinitely() {
    let m = muscle(JointClass::Elbow);
    let rates = JointClass::Elbow.three_compartment_rates();
    let tl = 0.08;
    assert!(tl < rates.r_per_s / (rates.f_per_s + rates.r_per_s));
    let run = drive_constant_target(&ThreeCompartmentParams::default(), &m, tl, 20000.0, 0.1)
        .expect("valid run");
    assert_eq!(run.endurance_time_s, None);
    let end = run.samples.last().expect("samples").capacity_fraction;
    let expected = 1.0 - rates.f_per_s * tl / rates.r_per_s;
    assert!(
        (end - expected).abs() <= 2e-3,
        "capacity {end} vs {expected}"
    );
}

/// Under an intermittent load with overload (TL up to 1.5) and steps from
/// 0.01 s to 7.3 s, every compartment stays in [0, 1], they sum to 1 within
/// 1e-12, and the capacity equals (1 - MF) F_max.
#[test]
fn three_compartment_compartments_stay_in_unit_interval_and_sum_to_one() {
    let m = muscle(JointClass::Grip);
    for variant in [
        RestRecoveryVariant::WhileRelaxing,
        RestRecoveryVariant::FullRestOnly,
    ] {
        let model = ThreeCompartmentParams {
            rest_variant: variant,
            ..ThreeCompartmentParams::default()
        };
        for dt_s in [0.01, 0.5, 7.3] {
            let mut state = model.initial_state(&m);
            let steps = (600.0 / dt_s) as usize;
            for k in 0..steps {
                let tl = [0.0, 0.3, 1.0, 1.5, 0.6, 0.0005][(k * 7 / 11) % 6];
                model.step(&m, &mut state, tl * m.f_max_n, dt_s);
                let c: Compartments = state.compartments.expect("3CC-r has compartments");
                for value in [c.ma, c.mr, c.mf] {
                    assert!((0.0..=1.0).contains(&value), "{variant} dt {dt_s}: {c:?}");
                }
                assert!(
                    (c.ma + c.mr + c.mf - 1.0).abs() <= 1e-12,
                    "{variant} dt {dt_s}: {c:?}"
                );
                assert!((state.f_cem_n - (1.0 - c.mf) * m.f_max_n).abs() <= 1e-9 * m.f_max_n);
            }
        }
    }
}

/// At full rest (TL = 0) the system is linear: `MA' = -(LR + F) MA` and
/// `MF' = F MA - r R MF`, so
/// `MF(t) = MF0 e^{-rRt} + F MA0 (e^{-rRt} - e^{-(LR+F)t}) / (LR + F - rR)`.
/// Both rest variants must follow it (r applies at full rest in both) to
/// within 1e-6 absolute after a 60 s hold at 50 %, at dt = 0.01 s.
#[test]
fn three_compartment_full_rest_recovers_at_r_times_r_in_both_variants() {
    let m = muscle(JointClass::Elbow);
    let rates = JointClass::Elbow.three_compartment_rates();
    for variant in [
        RestRecoveryVariant::WhileRelaxing,
        RestRecoveryVariant::FullRestOnly,
    ] {
        let model = ThreeCompartmentParams {
            rest_variant: variant,
            ..ThreeCompartmentParams::default()
        };
        let dt_s = 0.01;
        let mut state = model.initial_state(&m);
        for _ in 0..6000 {
            model.step(&m, &mut state, 0.5 * m.f_max_n, dt_s);
        }
        let start = state.compartments.expect("compartments");
        let decay_active = model.lr_per_s + rates.f_per_s;
        let decay_fatigued = model.rest_multiplier * rates.r_per_s;
        for k in 1..=30000 {
            model.step(&m, &mut state, 0.0, dt_s);
            let t = k as f64 * dt_s;
            let expected = start.mf * (-decay_fatigued * t).exp()
                + rates.f_per_s
                    * start.ma
                    * ((-decay_fatigued * t).exp() - (-decay_active * t).exp())
                    / (decay_active - decay_fatigued);
            let mf = state.compartments.expect("compartments").mf;
            assert!(
                (mf - expected).abs() <= 1e-6,
                "{variant} t {t}: MF {mf} vs {expected}"
            );
        }
        assert!(
            state.recovering,
            "{variant}: a muscle at full rest is recovering"
        );
    }
}

/// The variants differ when the load drops to a lower, non-zero level: while
/// MA relaxes from 50 % to 20 %, `while-relaxing` recovers at r R and
/// `full-rest-only` at R, so the former ends with less MF (by more than 1e-5)
/// and more capacity.
#[test]
fn three_compartment_rest_variants_differ_when_load_drops_to_partial_level() {
    let m = muscle(JointClass::Elbow);
    let end_mf = |variant| {
        let model = ThreeCompartmentParams {
            rest_variant: variant,
            ..ThreeCompartmentParams::default()
        };
        let mut state = model.initial_state(&m);
        for _ in 0..6000 {
            model.step(&m, &mut state, 0.5 * m.f_max_n, 0.01);
        }
        for _ in 0..3000 {
            model.step(&m, &mut state, 0.2 * m.f_max_n, 0.01);
        }
        state.compartments.expect("compartments").mf
    };
    let relaxing = end_mf(RestRecoveryVariant::WhileRelaxing);
    let full_rest = end_mf(RestRecoveryVariant::FullRestOnly);
    eprintln!("MF after the drop: while-relaxing {relaxing:.6}, full-rest-only {full_rest:.6}");
    assert!(
        full_rest - relaxing > 1e-5,
        "while-relaxing MF {relaxing}, full-rest-only MF {full_rest}"
    );
}

/// Ma 2009 with a constant load integrates `dF/dt = -k (F/F_max) F_load`
/// exactly: `F_cem(t) = F_max exp(-k (F_load/F_max) t)` with k converted from
/// 1/min to 1/s, within 1e-9 relative at every step (k = 1 and 2.5 per
/// minute, dt = 0.01 and 0.37 s).
#[test]
fn ma2009_capacity_decays_exponentially_under_constant_load() {
    let m = muscle(JointClass::Elbow);
    for k_per_min in [1.0, 2.5] {
        let model = Ma2009Params {
            k_per_min,
            ..Ma2009Params::default()
        };
        for dt_s in [0.01, 0.37] {
            let load_n = 0.3 * m.f_max_n;
            let mut state = model.initial_state(&m);
            let steps = (200.0 / dt_s) as usize;
            for n in 1..=steps {
                model.step(&m, &mut state, load_n, dt_s);
                let t = n as f64 * dt_s;
                let expected = m.f_max_n * (-(k_per_min / 60.0) * (load_n / m.f_max_n) * t).exp();
                let relative = (state.f_cem_n - expected).abs() / expected;
                assert!(
                    relative <= 1e-9,
                    "k {k_per_min} dt {dt_s} t {t}: {} vs {expected}",
                    state.f_cem_n
                );
            }
        }
    }
}

/// Held at `target * F_max`, Ma 2009 reaches capacity `target` at
/// `ET = 60 ln(1/target) / (k target)` s; the interpolated endurance time
/// agrees within 1e-5 relative.
#[test]
fn ma2009_endurance_time_is_log_of_inverse_target_over_k_target() {
    let m = muscle(JointClass::Elbow);
    let model = Ma2009Params::default();
    for target in [0.2_f64, 0.5, 0.8] {
        let expected = 60.0 * (1.0 / target).ln() / (model.k_per_min * target);
        let run =
            drive_constant_target(&model, &m, target, 1.1 * expected, 0.01).expect("valid run");
        let got = run.endurance_time_s.expect("must exhaust");
        assert!(
            (got - expected).abs() / expected <= 1e-5,
            "target {target}: {got} vs {expected}"
        );
    }
}

/// Below the activity threshold (0.05) Ma 2009 recovers by E12,
/// `F_cem = F_max + (F_cem0 - F_max) exp(-R t)`, within 1e-12 relative; just
/// above the threshold (Act 0.0501) it fatigues.
#[test]
fn ma2009_recovers_by_e12_below_activity_threshold() {
    let m = muscle(JointClass::Elbow);
    let model = Ma2009Params::default();
    let mut state = model.initial_state(&m);
    for _ in 0..6000 {
        model.step(&m, &mut state, 0.6 * m.f_max_n, 0.01);
    }
    let start = state.f_cem_n;
    assert!(start < 0.6 * m.f_max_n);
    for n in 1..=10000 {
        let light_n = 0.049 * state.f_cem_n;
        model.step(&m, &mut state, light_n, 0.01);
        let t = n as f64 * 0.01;
        let expected = m.f_max_n + (start - m.f_max_n) * (-model.recovery_rate_per_s * t).exp();
        assert!(
            (state.f_cem_n - expected).abs() / expected <= 1e-12,
            "t {t}: {} vs {expected}",
            state.f_cem_n
        );
        assert!(state.recovering);
    }
    let before = state.f_cem_n;
    let above_threshold_n = 1.002 * model.recovery_threshold * before;
    model.step(&m, &mut state, above_threshold_n, 0.01);
    assert!(
        state.f_cem_n < before,
        "activity above the threshold fatigues"
    );
    assert!(!state.recovering);
}
