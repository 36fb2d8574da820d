//! Subject scaling (E1-E4).

use myofatigue::model::scaling::{
    fat_fraction_from_bmi, muscle_fraction_ratio, scale_model, segment_scales,
};
use myofatigue::model::{parse_model, Model, Sex, Subject, SubjectLengths};

fn fixture() -> Model {
    parse_model(include_str!("../fixtures/arm2dof.toml"), "arm2dof.toml").unwrap()
}

/// E3 and E4 evaluated by hand at BMI 25: women -0.08 + 0.5075 - 0.0975 =
/// 0.33, men -0.09 + 0.3725 - 0.05625 = 0.22625 (1e-12).
#[test]
fn fat_fraction_formulas_match_hand_values() {
    assert!((fat_fraction_from_bmi(Sex::Female, 25.0) - 0.33).abs() < 1e-12);
    assert!((fat_fraction_from_bmi(Sex::Male, 25.0) - 0.22625).abs() < 1e-12);
    assert_eq!(fat_fraction_from_bmi(Sex::Male, 3.0), 0.0);
}

/// The default subject is the reference body: scaling changes nothing (1e-12).
#[test]
fn reference_subject_scales_to_itself() {
    let m = fixture();
    let s = scale_model(&m, &Subject::default()).unwrap();
    for (a, b) in m.muscles.iter().zip(&s.muscles) {
        assert!((a.strength_n - b.strength_n).abs() < 1e-9 * a.strength_n);
    }
    assert!(
        (s.segments[2].joint.position_in_parent_m - m.segments[2].joint.position_in_parent_m)
            .length()
            < 1e-12
    );
}

/// Measured segment lengths set k_L per segment; S = diag(sqrt(km/kL), kL,
/// sqrt(km/kL)) moves the elbow and the forearm's points (E1, 1e-12).
#[test]
fn measured_lengths_scale_segments_by_e1() {
    let m = fixture();
    let subject = Subject {
        height_m: 1.814,
        mass_kg: 80.1,
        lengths: SubjectLengths {
            upper_arm_m: Some(0.339),
            forearm_m: Some(0.267),
            ..Default::default()
        },
        ..Subject::default()
    };
    let s = scale_model(&m, &subject).unwrap();
    let km = 80.1 / 75.0;
    let kl_upper = 0.339 / 0.3;
    let kl_fore = 0.267 / 0.25;
    let elbow = s.segments[2].joint.position_in_parent_m;
    assert!((elbow.y - (-0.3 * kl_upper)).abs() < 1e-12, "{elbow}");
    assert!((s.segments[1].length_m - 0.339).abs() < 1e-12);
    assert!((s.segments[2].length_m - 0.267).abs() < 1e-12);
    let hand = s.nodes[0].position_m;
    assert!((hand.y - (-0.25 * kl_fore)).abs() < 1e-12);
    let bra_origin = s.muscles[1].path[0].position_m;
    assert!((bra_origin.x - 0.01 * (km / kl_upper).sqrt()).abs() < 1e-12);
    assert!((s.segments[2].mass_kg - 1.2 * km).abs() < 1e-12);
    let scales = segment_scales(&m, &subject);
    assert!((scales[2].k_length - kl_fore).abs() < 1e-12);
}

/// Strength follows E2: F = F0 (k_m R1)/(k_L R0) x strength factor, with
/// k_m/k_L averaged over the muscle's segments; a subject of the reference
/// body composition, double mass, same height and strength factor 2.34.
#[test]
fn strength_follows_e2_with_the_strength_factor() {
    let m = fixture();
    let subject = Subject {
        mass_kg: 150.0,
        strength_factor: 2.34,
        fat_fraction: Some(m.reference.fat_fraction),
        ..Subject::default()
    };
    let s = scale_model(&m, &subject).unwrap();
    assert!((muscle_fraction_ratio(&m, &subject) - 1.0).abs() < 1e-12);
    // BRA lies on humerus and radius, both k_m = 2, k_L = 1.
    let expected = 987.3 * 2.0 * 2.34;
    assert!((s.muscles[1].strength_n - expected).abs() < 1e-9 * expected);
    // A fatter subject of the same size has weaker muscles: R1 < R0.
    let fat = Subject {
        fat_fraction: Some(0.35),
        ..Subject::default()
    };
    let r0 = 1.0 - m.reference.fat_fraction - m.reference.other_fraction;
    let r1 = 1.0 - 0.35 - m.reference.other_fraction;
    let sf = scale_model(&m, &fat).unwrap();
    assert!((sf.muscles[1].strength_n - 987.3 * r1 / r0).abs() < 1e-9 * 987.3);
}

/// E2 with both ratios away from 1: a subject 1.1 times the reference's
/// height and 1.21 times its mass has k_L = 1.1 and k_m = 1.21 on every
/// segment, so with the reference's fat fraction F = F0 x 1.21 / 1.1 =
/// 1.1 F0; without a measured fat fraction R_fat comes from E4 (men) at the
/// subject's BMI, F = F0 (k_m / k_L)(1 - R_fat(BMI) - R_other) / R_muscle0
/// (1e-9 relative).
#[test]
fn strength_follows_e2_for_a_taller_heavier_subject_and_bmi_fat() {
    let m = fixture();
    let r = &m.reference;
    let (height, mass) = (1.1 * r.height_m, 1.21 * r.mass_kg);
    let given = Subject {
        height_m: height,
        mass_kg: mass,
        fat_fraction: Some(r.fat_fraction),
        ..Subject::default()
    };
    let s = scale_model(&m, &given).unwrap();
    let expected = 987.3 * 1.21 / 1.1;
    assert!(
        (s.muscles[1].strength_n - expected).abs() < 1e-9 * expected,
        "{} vs {expected}",
        s.muscles[1].strength_n
    );
    let from_bmi = Subject {
        fat_fraction: None,
        ..given
    };
    let bmi = mass / (height * height);
    let r_fat = -0.09 + 0.0149 * bmi - 0.00009 * bmi * bmi;
    let expected = 987.3 * 1.21 / 1.1 * (1.0 - r_fat - r.other_fraction)
        / (1.0 - r.fat_fraction - r.other_fraction);
    let s = scale_model(&m, &from_bmi).unwrap();
    assert!(
        (s.muscles[1].strength_n - expected).abs() < 1e-9 * expected,
        "{} vs {expected}",
        s.muscles[1].strength_n
    );
}

/// A taller subject (height only) gets proportionally longer segments.
#[test]
fn taller_subject_has_longer_segments() {
    let m = fixture();
    let s = scale_model(
        &m,
        &Subject {
            height_m: 1.95,
            ..Subject::default()
        },
    )
    .unwrap();
    let k = 1.95 / 1.77;
    assert!((s.segments[2].length_m - 0.25 * k).abs() < 1e-12);
}

/// Implausible subjects are refused with the field named.
#[test]
fn implausible_subjects_are_refused() {
    let m = fixture();
    for (subject, field) in [
        (
            Subject {
                height_m: -1.0,
                ..Subject::default()
            },
            "height_m",
        ),
        (
            Subject {
                mass_kg: f64::NAN,
                ..Subject::default()
            },
            "mass_kg",
        ),
        (
            Subject {
                strength_factor: 0.0,
                ..Subject::default()
            },
            "strength_factor",
        ),
        (
            Subject {
                lengths: SubjectLengths {
                    forearm_m: Some(5.0),
                    ..Default::default()
                },
                ..Subject::default()
            },
            "forearm_m",
        ),
    ] {
        let e = scale_model(&m, &subject).unwrap_err().to_string();
        assert!(e.contains(field), "{e}");
    }
}

/// Scaled inertia stays a physical tensor and scales as m L^2 for uniform scaling.
#[test]
fn inertia_scales_as_mass_times_length_squared_for_uniform_scaling() {
    let m = fixture();
    // Height x1.1 and mass x1.1^3 gives k_L = 1.1, sqrt(km/kL) = 1.1: uniform.
    let k: f64 = 1.1;
    let s = scale_model(
        &m,
        &Subject {
            height_m: 1.77 * k,
            mass_kg: 75.0 * k.powi(3),
            ..Subject::default()
        },
    )
    .unwrap();
    let ratio = s.segments[1].inertia_kg_m2.x_axis.x / m.segments[1].inertia_kg_m2.x_axis.x;
    assert!((ratio - k.powi(5)).abs() < 1e-9, "{ratio}");
}
