//! Endurance-time models (E13), state of fatigue (E14) and the control model.

use myofatigue::fatigue::{
    drive_constant_target, max_endurance_time_s, state_of_fatigue_increment_percent, EnduranceMemo,
    FatigueModel, FatigueModelKind, JointClass, MuscleFatigueInput, MuscleFatigueState, NoFatigue,
    SofReference, StudyParams,
};

/// The power models as SCIENCE.md writes them (coefficient in s, exponent).
const PUBLISHED: [(JointClass, f64, f64); 7] = [
    (JointClass::Elbow, 17.98 * 0.95, 2.21),
    (JointClass::Trunk, 22.69, 2.27),
    (JointClass::Shoulder, 14.86, 1.83),
    (JointClass::Knee, 19.38, 1.88),
    (JointClass::Ankle, 34.71, 2.06),
    (JointClass::Grip, 33.55, 1.61),
    (JointClass::General, 21.92, 1.98),
];

/// Elbow at 50 % load: MET = 17.98 * 0.95 * 0.5^-2.21 s (about 79.0 s),
/// within 1e-12 relative.
#[test]
fn elbow_endurance_time_at_half_load_matches_power_model() {
    let expected = 17.98 * 0.95 * 0.5_f64.powf(-2.21);
    let got = max_endurance_time_s(JointClass::Elbow, 0.5, 0.95);
    assert!(
        (got - expected).abs() <= 1e-12 * expected,
        "{got} vs {expected}"
    );
    assert!((79.0..79.1).contains(&got), "{got}");
}

/// Every joint's MET equals its published power model at loads 0.1-1.3
/// (overload included), within 1e-12 relative.
#[test]
fn every_joint_endurance_time_matches_its_published_power_model() {
    for (joint, coefficient_s, exponent) in PUBLISHED {
        for load in [0.1_f64, 0.3, 0.5, 0.8, 1.0, 1.3] {
            let expected = coefficient_s * load.powf(-exponent);
            let got = max_endurance_time_s(joint, load, 0.95);
            assert!(
                (got - expected).abs() <= 1e-12 * expected,
                "{joint} {load}: {got} vs {expected}"
            );
        }
    }
}

/// A relaxed or pushed-back muscle never tires: MET is +inf for loads <= 0,
/// and its state-of-fatigue increment is 0.
#[test]
fn endurance_time_is_infinite_for_zero_or_negative_load() {
    for joint in JointClass::ALL {
        for load in [0.0, -0.2] {
            assert_eq!(
                max_endurance_time_s(joint, load, 0.95),
                f64::INFINITY,
                "{joint} {load}"
            );
            assert_eq!(
                state_of_fatigue_increment_percent(joint, load, 0.1, 0.95),
                0.0
            );
        }
    }
}

/// The subject factor c scales the elbow model only: doubling it doubles the
/// elbow MET (within 1e-12) and leaves every other joint unchanged.
#[test]
fn elbow_factor_c_scales_only_the_elbow_model() {
    for joint in JointClass::ALL {
        let base = max_endurance_time_s(joint, 0.4, 0.95);
        let scaled = max_endurance_time_s(joint, 0.4, 1.9);
        let ratio = scaled / base;
        let expected = if joint == JointClass::Elbow { 2.0 } else { 1.0 };
        assert!((ratio - expected).abs() <= 1e-12, "{joint}: ratio {ratio}");
    }
}

/// At a constant activity E14 sums `100 dt / MET(Act)`, so after T seconds
/// SoF = 100 T / MET(Act); with the control model (F_cem = F_max, constant
/// activity) this holds within 1e-9 relative for every joint, and SoF is
/// 100 % at T = MET.
#[test]
fn state_of_fatigue_integrates_dt_over_met_for_constant_activity() {
    for joint in JointClass::ALL {
        let m = MuscleFatigueInput::new("m", 250.0, joint, "general");
        for activity in [0.2, 0.45, 0.9] {
            let met_s = max_endurance_time_s(joint, activity, 0.95);
            for duration_s in [100.0, met_s] {
                let run =
                    drive_constant_target(&NoFatigue::default(), &m, activity, duration_s, 0.01)
                        .expect("valid run");
                let last = run.samples.last().expect("samples");
                let expected = 100.0 * last.t_s / met_s;
                assert!(
                    (last.sof_percent - expected).abs() <= 1e-9 * expected,
                    "{joint} {activity} {duration_s}: {} vs {expected}",
                    last.sof_percent
                );
            }
            let at_met = drive_constant_target(&NoFatigue::default(), &m, activity, met_s, 0.001)
                .expect("valid run");
            let last = at_met.samples.last().expect("samples");
            // The last step may overrun MET by < dt; allow that share.
            assert!(
                (last.sof_percent - 100.0).abs() <= 100.0 * 0.001 / met_s + 1e-9,
                "{joint} {activity}: {}",
                last.sof_percent
            );
        }
    }
}

/// The control model keeps F_cem at F_max under any load, overload included
/// (exact equality), never reaches an endurance time for targets <= 1, and
/// reports 0 for a target above 1 (it cannot be held at all).
#[test]
fn none_model_keeps_capacity_at_f_max() {
    let m = MuscleFatigueInput::new("biceps", 430.75, JointClass::Elbow, "arm_flexor");
    let model = FatigueModelKind::None;
    let mut state = model.initial_state(&m);
    for force_fraction in [0.0, 0.5, 0.9, 1.5, 0.02] {
        for _ in 0..1000 {
            model.step(&m, &mut state, force_fraction * m.f_max_n, 0.1);
            assert_eq!(state.f_cem_n, m.f_max_n);
        }
    }
    assert!(
        state.state_of_fatigue_percent > 0.0,
        "SoF still accumulates in the control run"
    );
    let run = drive_constant_target(&model, &m, 1.0, 600.0, 0.1).expect("valid run");
    assert_eq!(run.endurance_time_s, None);
    let overload = drive_constant_target(&model, &m, 1.2, 10.0, 0.1).expect("valid run");
    assert_eq!(overload.endurance_time_s, Some(0.0));
}

/// With the study model the activity rises as F_cem falls, so SoF relative to
/// the current strength (the study's choice) exceeds 100 T / MET(target),
/// which is exactly (1e-9) what SoF relative to F_max gives at constant force.
#[test]
fn state_of_fatigue_reference_choice_changes_activity_used() {
    let m = MuscleFatigueInput::new("biceps", 430.75, JointClass::Elbow, "arm_flexor");
    let sof_at_end = |reference| {
        let model = StudyParams {
            sof_reference: reference,
            ..StudyParams::default()
        };
        let run = drive_constant_target(&model, &m, 0.5, 60.0, 0.01).expect("valid run");
        run.samples.last().expect("samples").sof_percent
    };
    let constant_load = 100.0 * 60.0 / max_endurance_time_s(JointClass::Elbow, 0.5, 0.95);
    let max_reference = sof_at_end(SofReference::MaxStrength);
    let current_reference = sof_at_end(SofReference::CurrentStrength);
    assert!(
        (max_reference - constant_load).abs() <= 1e-9 * constant_load,
        "{max_reference} vs {constant_load}"
    );
    assert!(
        current_reference > 1.01 * max_reference,
        "{current_reference} vs {max_reference}"
    );
}

/// The control model that a kind offers carries the kind's c, so fatigued
/// and control runs accumulate SoF with the same endurance model.
#[test]
fn control_model_carries_the_kinds_elbow_factor() {
    let mut kind: FatigueModelKind = "study".parse().expect("known model");
    kind.apply_params("c=1.2").expect("valid params");
    assert_eq!(kind.control_model(), NoFatigue { elbow_c: 1.2 });
    let m = MuscleFatigueInput::new("biceps", 100.0, JointClass::Elbow, "arm_flexor");
    let control = kind.control_model();
    let mut state = control.initial_state(&m);
    control.step(&m, &mut state, 50.0, 1.0);
    let expected = 100.0 / max_endurance_time_s(JointClass::Elbow, 0.5, 1.2);
    assert!((state.state_of_fatigue_percent - expected).abs() <= 1e-12 * expected);
}

/// The endurance time a muscle's state keeps is the power model's, to the
/// bit, whatever changes between two calls (activity, joint class, subject
/// factor, a NaN, back again); a state stepped with the control model at a
/// held force accumulates E14 exactly as the plain increments add up, and
/// the memo is no part of a state's equality.
#[test]
fn kept_endurance_times_are_the_power_models() {
    let mut memo = EnduranceMemo::default();
    let calls = [
        (JointClass::Trunk, 0.3, 0.95),
        (JointClass::Trunk, 0.3, 0.95),
        (JointClass::Trunk, 0.31, 0.95),
        (JointClass::Elbow, 0.31, 0.95),
        (JointClass::Elbow, 0.31, 1.1),
        (JointClass::Elbow, f64::NAN, 1.1),
        (JointClass::Elbow, 0.31, 1.1),
        (JointClass::Trunk, 0.3, 0.95),
    ];
    for (joint, activity, c) in calls {
        let kept = memo.endurance_time_s(joint, activity, c);
        let want = max_endurance_time_s(joint, activity, c);
        assert_eq!(kept.to_bits(), want.to_bits(), "{joint:?} {activity} {c}");
    }
    let m = MuscleFatigueInput::new("erector", 800.0, JointClass::Trunk, "lower_back");
    let control = NoFatigue::default();
    let mut state = control.initial_state(&m);
    let mut sum = 0.0;
    for _ in 0..50 {
        control.step(&m, &mut state, 240.0, 0.01);
        sum += state_of_fatigue_increment_percent(JointClass::Trunk, 0.3, 0.01, control.elbow_c);
    }
    assert_eq!(state.state_of_fatigue_percent.to_bits(), sum.to_bits());
    let fresh = MuscleFatigueState {
        state_of_fatigue_percent: sum,
        last_activity: 0.3,
        ..control.initial_state(&m)
    };
    assert_eq!(state, fresh);
}
