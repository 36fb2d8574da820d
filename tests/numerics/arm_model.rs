//! The built-in right-arm model (`assets/models/arm.toml`, converted from
//! MyoArm by the recipe `import::recipe::arm`): structure, sign conventions,
//! moment arms against published ranges, and scaling.

use crate::common;

use common::model::{coord, muscles_starting_with, node_world, pose_deg};
use myofatigue::model::kinematics::moment_arm_numeric;
use myofatigue::model::scaling::scale_model;
use myofatigue::model::{load_builtin, moment_arms, Model, Pose, Subject};

const COORDINATES: [&str; 7] = [
    "shoulder_flexion",
    "shoulder_abduction",
    "shoulder_rotation",
    "elbow_flexion",
    "forearm_pronation",
    "wrist_flexion",
    "wrist_deviation",
];

fn arm() -> Model {
    load_builtin("arm").expect("the built-in arm model loads")
}

/// Elements of one MoBL muscle: the name itself or the name followed by `_k`.
fn elements_of(model: &Model, base: &str) -> Vec<usize> {
    (0..model.muscles.len())
        .filter(|&i| {
            let n = &model.muscles[i].name;
            n == base
                || n.strip_prefix(base)
                    .is_some_and(|rest| rest.starts_with('_'))
        })
        .collect()
}

/// Moment arm (m) of every element whose name starts with `prefix` about `coordinate`.
fn arms_of(model: &Model, q: &[f64], prefix: &str, coordinate: &str) -> Vec<(String, f64)> {
    let pose = Pose::new(model, q).expect("pose");
    let c = coord(model, coordinate);
    elements_of(model, prefix)
        .into_iter()
        .map(|i| {
            (
                model.muscles[i].name.clone(),
                moment_arms(model, &pose, i)[c],
            )
        })
        .collect()
}

/// The model loads, has at least 40 muscle elements and exactly the seven
/// coordinates of the issue, with the documented defaults (shoulder 0, elbow
/// 90 deg, forearm neutral, wrist 0).
#[test]
fn arm_model_loads_with_forty_muscles_and_the_seven_coordinates() {
    let m = arm();
    assert!(m.muscles.len() >= 40, "{} muscle elements", m.muscles.len());
    let names: Vec<&str> = m.coordinates.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, COORDINATES);
    for c in &m.coordinates {
        let expected = if c.name == "elbow_flexion" { 90.0 } else { 0.0 };
        assert!(
            (c.default_rad.to_degrees() - expected).abs() < 1e-9,
            "{} default",
            c.name
        );
        assert!(
            !c.locked && c.coupling.is_none(),
            "{} is a free coordinate",
            c.name
        );
    }
    let thorax = &m.segments[m.segment_index("thorax").expect("thorax")];
    assert_eq!(thorax.parent, Some(0), "thorax hangs on ground");
    for s in ["thorax", "clavicle", "scapula"] {
        let seg = &m.segments[m.segment_index(s).expect(s)];
        assert!(seg.joint.axes.is_empty(), "{s} is welded");
    }
    assert!(m
        .license
        .as_deref()
        .unwrap_or("")
        .contains("Apache License, Version 2.0"));
    assert!(m.license.as_deref().unwrap_or("").contains("MyoArm"));
    assert!(m.sources.iter().any(|s| s.contains("Holzbaur")));
}

/// Every muscle the issue lists is present (by MoBL name pattern), broad
/// muscles have several elements, and region and endurance-joint tags follow
/// the documented mapping.
#[test]
fn required_muscles_are_present_with_their_region_tags() {
    let m = arm();
    let expect = |prefix: &str, min_count: usize, region: &str, joint: &str| {
        let found = elements_of(&m, prefix);
        assert!(
            found.len() >= min_count,
            "{prefix}: {} element(s), want >= {min_count}",
            found.len()
        );
        for i in found {
            let mu = &m.muscles[i];
            assert_eq!(mu.region, region, "{} region", mu.name);
            assert_eq!(
                mu.endurance_joint.as_deref(),
                Some(joint),
                "{} endurance joint",
                mu.name
            );
            assert!(mu.strength_n > 0.0);
        }
    };
    for (p, n) in [
        ("DELT1", 2),
        ("DELT2", 2),
        ("DELT3", 2),
        ("SUPSP", 1),
        ("INFSP", 3),
        ("SUBSC", 3),
        ("TMIN", 1),
        ("TMAJ", 1),
        ("LAT1", 1),
        ("LAT2", 1),
        ("LAT3", 1),
        ("PECM1", 2),
        ("PECM2", 1),
        ("PECM3", 1),
        ("CORB", 1),
    ] {
        expect(p, n, "shoulder", "shoulder");
    }
    for p in ["BIClong", "BICshort", "BRA", "BRD"] {
        expect(p, 1, "arm_flexor", "elbow");
    }
    for p in ["TRIlong", "TRIlat", "TRImed", "ANC"] {
        expect(p, 1, "arm_extensor", "elbow");
    }
    for p in ["PT", "SUP", "PQ"] {
        expect(p, 1, "forearm", "grip");
    }
    for p in ["FCR", "FCU", "PL"] {
        expect(p, 1, "wrist_flexor", "grip");
    }
    for p in ["ECRL", "ECRB", "ECU"] {
        expect(p, 1, "wrist_extensor", "grip");
    }
    assert!(
        muscles_starting_with(&m, "LAT").len() >= 3,
        "latissimus in several elements"
    );
    assert!(
        muscles_starting_with(&m, "PECM").len() >= 3,
        "pectoralis in several elements"
    );
}

/// Positive coordinates move the arm as documented (x anterior, y up, z
/// right): flexion swings the elbow forward, abduction laterally, internal
/// rotation turns the forearm medially, elbow flexion lifts the hand,
/// pronation turns the distal radius medially (thumb up -> palm down),
/// wrist flexion moves the hand palmwards (medially in neutral), ulnar
/// deviation moves it down (thumb up). Each step is 10 deg; the smallest
/// displacement checked is 5 mm.
#[test]
fn coordinate_signs_follow_the_anatomical_conventions() {
    let m = arm();
    let q0 = m.default_coordinates();
    let p0 = Pose::new(&m, &q0).expect("pose");
    let moved = |name: &str, node: &str| {
        let mut q = q0.clone();
        q[coord(&m, name)] += 10f64.to_radians();
        node_world(&m, &Pose::new(&m, &q).expect("pose"), node) - node_world(&m, &p0, node)
    };
    assert!(moved("shoulder_flexion", "elbow_centre").x > 0.005);
    assert!(moved("shoulder_abduction", "elbow_centre").z > 0.005);
    assert!(moved("shoulder_rotation", "hand_load").z < -0.005);
    assert!(moved("elbow_flexion", "hand_load").y > 0.005);
    assert!(
        moved("forearm_pronation", "wrist_centre").z < -0.0005,
        "radial styloid swings medially"
    );
    assert!(moved("wrist_flexion", "hand_centre").z < -0.005);
    assert!(moved("wrist_deviation", "hand_centre").y < -0.005);
    // At the default pose the forearm points forward and is horizontal.
    let fwd = node_world(&m, &p0, "wrist_centre") - node_world(&m, &p0, "elbow_centre");
    assert!(fwd.x > 0.2 && fwd.y.abs() < 0.05, "forearm {fwd:?}");
}

/// Elbow moment arms at the default pose (elbow 90 deg, shoulder neutral,
/// forearm neutral) lie in physiological ranges: biceps heads 3-5 cm,
/// brachialis 1.5-3.5 cm, brachioradialis 4-8 cm (flexors positive),
/// triceps heads -1.5 to -3 cm. For comparison, Murray, Delp and Buchanan
/// (1995, J Biomech 28:513-525) measured peak elbow-flexion moment arms of
/// roughly 3.5-5 cm for biceps, 1.8-2.6 cm for brachialis and 5-8 cm for
/// brachioradialis near 90-100 deg, and about 2 cm for triceps extension.
#[test]
fn elbow_muscle_moment_arms_are_physiological_at_the_default_pose() {
    let m = arm();
    let q = m.default_coordinates();
    let check = |prefix: &str, lo: f64, hi: f64| {
        let arms = arms_of(&m, &q, prefix, "elbow_flexion");
        assert!(!arms.is_empty(), "{prefix} present");
        for (name, r) in arms {
            assert!(
                (lo..=hi).contains(&r),
                "{name}: elbow moment arm {:.1} mm not in [{lo}, {hi}] m",
                r * 1000.0
            );
        }
    };
    check("BIClong", 0.03, 0.05);
    check("BICshort", 0.03, 0.05);
    check("BRA", 0.015, 0.035);
    check("BRD", 0.04, 0.08);
    check("TRIlong", -0.03, -0.015);
    check("TRIlat", -0.03, -0.015);
    check("TRImed", -0.03, -0.015);
    check("ANC", -0.03, -0.003);
}

/// Each middle-deltoid element abducts the shoulder with a moment arm of
/// 1-3.5 cm at 30 deg abduction (the source model, MoBL/MyoArm, gives about
/// 1.1 cm there; cadaver studies report roughly 1.5-3 cm).
#[test]
fn middle_deltoid_abducts_at_thirty_degrees_of_abduction() {
    let m = arm();
    let q = pose_deg(&m, &[("shoulder_abduction", 30.0)]);
    let arms = arms_of(&m, &q, "DELT2", "shoulder_abduction");
    assert!(arms.len() >= 2);
    for (name, r) in arms {
        assert!(
            (0.01..=0.035).contains(&r),
            "{name}: abduction moment arm {:.1} mm",
            r * 1000.0
        );
    }
}

/// Analytic moment arms equal central differences of the path length
/// (h = 1e-6 rad) within 1e-6 m for every muscle and coordinate at three
/// poses (default; a flexed, abducted, rotated arm with a pronated, flexed
/// hand; an extended arm with a supinated, deviated hand).
#[test]
fn analytic_moment_arms_match_central_differences_at_three_poses() {
    let m = arm();
    let poses = [
        m.default_coordinates(),
        pose_deg(
            &m,
            &[
                ("shoulder_flexion", 40.0),
                ("shoulder_abduction", 25.0),
                ("shoulder_rotation", 20.0),
                ("elbow_flexion", 60.0),
                ("forearm_pronation", 45.0),
                ("wrist_flexion", 20.0),
            ],
        ),
        pose_deg(
            &m,
            &[
                ("shoulder_flexion", -20.0),
                ("shoulder_rotation", -30.0),
                ("elbow_flexion", 15.0),
                ("forearm_pronation", -60.0),
                ("wrist_flexion", -25.0),
                ("wrist_deviation", 8.0),
            ],
        ),
    ];
    for q in &poses {
        let pose = Pose::new(&m, q).expect("pose");
        for i in 0..m.muscles.len() {
            let analytic = moment_arms(&m, &pose, i);
            for (j, a) in analytic.iter().enumerate() {
                let numeric = moment_arm_numeric(&m, q, i, j, 1e-6).expect("numeric");
                assert!(
                    (a - numeric).abs() < 1e-6,
                    "{} about {}: analytic {a} vs numeric {numeric}",
                    m.muscles[i].name,
                    m.coordinates[j].name
                );
            }
        }
    }
}

/// At the default pose and at elbow 30/120 deg, shoulder flexion 45 deg and
/// abduction 45 deg, every coordinate has muscles with moment arms above
/// +5 mm and below -5 mm, so muscles can balance it in both directions.
#[test]
fn every_coordinate_can_be_balanced_in_both_directions() {
    let m = arm();
    let poses = [
        ("default", m.default_coordinates()),
        ("elbow 30", pose_deg(&m, &[("elbow_flexion", 30.0)])),
        ("elbow 120", pose_deg(&m, &[("elbow_flexion", 120.0)])),
        (
            "shoulder flexion 45",
            pose_deg(&m, &[("shoulder_flexion", 45.0)]),
        ),
        (
            "shoulder abduction 45",
            pose_deg(&m, &[("shoulder_abduction", 45.0)]),
        ),
    ];
    for (label, q) in &poses {
        let pose = Pose::new(&m, q).expect("pose");
        let arms: Vec<Vec<f64>> = (0..m.muscles.len())
            .map(|i| moment_arms(&m, &pose, i))
            .collect();
        for (j, c) in m.coordinates.iter().enumerate() {
            let max = arms.iter().map(|r| r[j]).fold(f64::NEG_INFINITY, f64::max);
            let min = arms.iter().map(|r| r[j]).fold(f64::INFINITY, f64::min);
            assert!(
                max > 0.005,
                "{label}: no muscle with moment arm > +5 mm about {} (max {max})",
                c.name
            );
            assert!(
                min < -0.005,
                "{label}: no muscle with moment arm < -5 mm about {} (min {min})",
                c.name
            );
        }
    }
}

/// The load node lies 0.15 m from the elbow centre (within 1e-8 m; the file
/// stores coordinates to 1e-9 m) at the default pose, and the default load
/// is 50 N straight down at it.
#[test]
fn hand_load_lies_fifteen_centimetres_from_the_elbow_centre() {
    let m = arm();
    let pose = Pose::new(&m, &m.default_coordinates()).expect("pose");
    let d = node_world(&m, &pose, "hand_load").distance(node_world(&m, &pose, "elbow_centre"));
    assert!((d - 0.15).abs() < 1e-8, "distance {d}");
    let load_node = m.node_index("hand_load").expect("hand_load");
    let radius = m.segment_index("radius").expect("radius");
    assert_eq!(m.nodes[load_node].segment, radius);
    assert_eq!(m.default_loads.len(), 1);
    let l = &m.default_loads[0];
    assert_eq!(l.node, load_node);
    assert!((l.force_n - glam::DVec3::new(0.0, -50.0, 0.0)).length() < 1e-12);
}

/// Upper arm + forearm + hand weigh about 5 % of the reference body mass
/// (de Leva 1996, males: 2.71 + 1.62 + 0.61 = 4.94 %); accepted 4.5-5.5 %.
#[test]
fn arm_mass_is_about_five_percent_of_body_mass() {
    let m = arm();
    let mass: f64 = ["humerus", "ulna", "radius", "hand"]
        .iter()
        .map(|s| m.segments[m.segment_index(s).expect(s)].mass_kg)
        .sum();
    let fraction = mass / m.reference.mass_kg;
    assert!(
        (0.045..=0.055).contains(&fraction),
        "arm mass {mass} kg = {:.2} %",
        fraction * 100.0
    );
}

/// Scaling to a 1.90 m subject (same mass) lengthens the forearm: the elbow
/// to wrist distance grows, by at most the height ratio (the long axis
/// scales by it, the cross-section by less).
#[test]
fn taller_subject_has_a_longer_forearm() {
    let m = arm();
    let forearm = |model: &Model| {
        let pose = Pose::new(model, &model.default_coordinates()).expect("pose");
        node_world(model, &pose, "wrist_centre").distance(node_world(model, &pose, "elbow_centre"))
    };
    let subject = Subject {
        height_m: 1.90,
        ..Subject::default()
    };
    let tall = scale_model(&m, &subject).expect("scaled");
    let k = 1.90 / m.reference.height_m;
    let (l0, l1) = (forearm(&m), forearm(&tall));
    assert!(l1 > l0 * 1.05, "forearm {l0} -> {l1}");
    assert!(
        l1 <= l0 * k + 1e-9,
        "forearm {l0} -> {l1}, height ratio {k}"
    );
}
