//! The built-in trunk model (`assets/models/trunk.toml`, made from
//! MyoTorso by the recipe `import::recipe::trunk`): structure, regions, the
//! lumbar rhythm, sign conventions, mirror symmetry, moment arms and the
//! muscles' ability to balance every coordinate.

use crate::common;

use common::model::{coord, muscles_starting_with, node_world, pose_deg};
use glam::DVec3;
use myofatigue::dynamics::{equilibrium, MotionState};
use myofatigue::model::kinematics::moment_arm_numeric;
use myofatigue::model::scaling::scale_model;
use myofatigue::model::{
    load_builtin, moment_arms, LoadFrame, Model, NodeLoad, Pose, Subject, SubjectLengths,
};
use myofatigue::recruitment::{
    solve, Criterion, Recruiter, RecruitmentOptions, RecruitmentProblem, RecruitmentSolution,
};

const DRIVERS: [&str; 3] = [
    "trunk_flexion",
    "trunk_lateral_bending",
    "trunk_axial_rotation",
];
const LEVELS: [&str; 5] = ["L5_S1", "L4_L5", "L3_L4", "L2_L3", "L1_L2"];
const KINDS: [&str; 3] = ["flexion", "lateral_bending", "axial_rotation"];

fn trunk() -> Model {
    load_builtin("trunk").expect("the built-in trunk model loads")
}

/// The model loads with at least 100 muscle elements, the pelvis fixed to
/// ground, L5-L1 on 3-DOF joints whose 15 coordinates are coupled to the
/// three (locked) trunk drivers and balanced by the muscles, and the
/// MyoTorso licence and attribution.
#[test]
fn trunk_model_loads_with_at_least_one_hundred_muscles() {
    let m = trunk();
    assert!(m.muscles.len() >= 100, "{} muscles", m.muscles.len());
    let pelvis = &m.segments[m.segment_index("pelvis").expect("pelvis")];
    assert_eq!(pelvis.parent, Some(0), "pelvis on ground");
    assert!(pelvis.joint.axes.is_empty(), "pelvis fixed");
    for s in ["sacrum", "thorax"] {
        let seg = &m.segments[m.segment_index(s).expect(s)];
        assert!(seg.joint.axes.is_empty(), "{s} is welded");
    }
    // The moving girdle: clavicle (2 DOF), scapula (3 DOF, the tilt held by
    // the scapulothoracic contact) and humerus (3 DOF) on each side, the
    // forearm and hand welded; every other girdle coordinate balanced.
    for side in ["r", "l"] {
        for (seg, dof) in [
            ("clavicle", 2),
            ("scapula", 3),
            ("humerus", 3),
            ("ulna", 0),
            ("radius", 0),
            ("hand", 0),
        ] {
            let name = format!("{seg}_{side}");
            let s = &m.segments[m.segment_index(&name).expect("girdle segment")];
            assert_eq!(s.joint.axes.len(), dof, "{name}: {dof} DOF");
            for &(c, _) in &s.joint.axes {
                let c = &m.coordinates[c];
                let contact = c.name.starts_with("scapula_posterior_tilt");
                assert_eq!(
                    c.locked, contact,
                    "{} locked only if held by the contact",
                    c.name
                );
                assert!(c.coupling.is_none(), "{} is independent", c.name);
            }
        }
    }
    for d in DRIVERS {
        let c = &m.coordinates[coord(&m, d)];
        assert!(c.locked && c.coupling.is_none(), "{d} is a locked driver");
    }
    for (level, body) in LEVELS
        .iter()
        .zip(["lumbar5", "lumbar4", "lumbar3", "lumbar2", "lumbar1"])
    {
        let seg = m.segment_index(body).expect(body);
        assert_eq!(m.segments[seg].joint.axes.len(), 3, "{body}: 3 DOF");
        for (kind, driver) in KINDS.iter().zip(DRIVERS) {
            let c = &m.coordinates[coord(&m, &format!("{level}_{kind}"))];
            assert!(c.is_balanced(), "{} is balanced", c.name);
            assert_eq!(c.segment, seg);
            let k = c.coupling.as_ref().expect("coupled");
            assert_eq!(m.coordinates[k.driver].name, driver);
        }
    }
    let license = m.license.as_deref().unwrap_or("");
    assert!(license.contains("Apache License, Version 2.0") && license.contains("MyoTorso"));
    assert!(m.sources.iter().any(|s| s.contains("Christophy")));
    assert!(m.sources.iter().any(|s| s.contains("Daggfeldt")));
    assert!(m.sources.iter().any(|s| s.contains("Seth A, Dong M")));
    assert!(license.contains("Creative Commons Attribution 4.0"));
}

/// The rhythm distributes each driver over the five levels with
/// coefficients summing to 1 (MyoTorso's ratios over their sum: FE
/// 1 : 0.185 : 0.204 : 0.231 : 0.255), so the thorax turns relative to the
/// pelvis by exactly the driver's angle (1e-12 rad) in pure flexion or
/// lateral bending.
#[test]
fn lumbar_rhythm_turns_the_thorax_by_the_driver_angle() {
    let m = trunk();
    for (kind, driver) in KINDS.iter().zip(DRIVERS) {
        let sum: f64 = LEVELS
            .iter()
            .map(|l| {
                let c = &m.coordinates[coord(&m, &format!("{l}_{kind}"))];
                linear_coefficient(c.coupling.as_ref().expect("coupled"))
            })
            .sum();
        assert!(
            (sum - 1.0).abs() < 1e-8,
            "{driver}: coefficients sum to {sum}"
        );
    }
    let fe = &m.coordinates[coord(&m, "L5_S1_flexion")];
    let l4 = &m.coordinates[coord(&m, "L4_L5_flexion")];
    let ratio = linear_coefficient(l4.coupling.as_ref().unwrap())
        / linear_coefficient(fe.coupling.as_ref().unwrap());
    assert!(
        (ratio - 0.185).abs() < 1e-6,
        "MyoTorso's L4/L5 ratio: {ratio}"
    );
    let thorax = m.segment_index("thorax").unwrap();
    for (driver, axis) in [
        ("trunk_flexion", DVec3::NEG_Z),
        ("trunk_lateral_bending", DVec3::X),
    ] {
        let q = pose_deg(&m, &[(driver, 20.0)]);
        let pose = Pose::new(&m, &q).unwrap();
        let rot = glam::DQuat::from_mat3(&pose.world_from_segment[thorax].matrix3);
        let (ax, angle) = rot.to_axis_angle();
        assert!(
            (angle - 20f64.to_radians()).abs() < 1e-12 && ax.dot(axis) > 1.0 - 1e-12,
            "{driver}: thorax turned {} deg about {ax:?}",
            angle.to_degrees()
        );
    }
}

/// Positive drivers move the trunk as documented (x anterior, y up, z
/// right): flexion moves the pad forward (it sits behind the spine, so it
/// also rises a little), right lateral bending
/// moves it to the right, axial rotation to the left moves the right
/// shoulder girdle forward. Each step is 10 deg; the smallest displacement
/// checked is 5 mm.
#[test]
fn driver_signs_follow_the_documented_conventions() {
    let m = trunk();
    let q0 = m.default_coordinates();
    let p0 = Pose::new(&m, &q0).unwrap();
    let moved = |driver: &str, node: &str| {
        let q = pose_deg(&m, &[(driver, 10.0)]);
        node_world(&m, &Pose::new(&m, &q).unwrap(), node) - node_world(&m, &p0, node)
    };
    let pad = moved("trunk_flexion", "force_pad");
    assert!(pad.x > 0.03, "flexion moves the pad {pad:?}");
    assert!(moved("trunk_lateral_bending", "force_pad").z > 0.03);
    let clav = m.segment_index("scapula_r").unwrap();
    let q = pose_deg(&m, &[("trunk_axial_rotation", 10.0)]);
    let p1 = Pose::new(&m, &q).unwrap();
    let dx = p1.world_from_segment[clav].translation - p0.world_from_segment[clav].translation;
    assert!(
        dx.x > 0.005,
        "left rotation moves the right shoulder forward: {dx:?}"
    );
}

/// The groups the issue lists are present with their region tags (lumbar
/// multifidi from every lumbar level to sacrum and ilium, erector spinae
/// lumbar and thoracic parts, quadratus lumborum, psoas, rectus abdominis,
/// obliques with several elements, transversus, trapezius descendens,
/// transversa and ascendens), each on both sides, every one with the trunk
/// endurance model.
#[test]
fn required_groups_are_present_with_their_regions() {
    let m = trunk();
    let expect = |prefix: &str, min_per_side: usize, region: &str| {
        for side in ["_r", "_l"] {
            let found: Vec<usize> = muscles_starting_with(&m, prefix)
                .into_iter()
                .filter(|&i| m.muscles[i].name.ends_with(side))
                .collect();
            assert!(
                found.len() >= min_per_side,
                "{prefix}*{side}: {} element(s), want >= {min_per_side}",
                found.len()
            );
            for i in found {
                let mu = &m.muscles[i];
                assert_eq!(mu.region, region, "{} region", mu.name);
                assert_eq!(mu.endurance_joint.as_deref(), Some("trunk"), "{}", mu.name);
                assert!(mu.strength_n > 0.0);
            }
        }
    };
    expect("MF_", 20, "lower_back");
    expect("LTpL_", 5, "lower_back");
    expect("IL_L", 4, "lower_back");
    // The trunk study's regions (its Table 2.2): the erector spinae's
    // thoracic parts belong to the lower back, the upper back is trapezius
    // only, and obliquus internus has a region of its own.
    expect("LTpT_", 12, "lower_back");
    expect("IL_R", 8, "lower_back");
    expect("TRAP_clav", 6, "upper_back");
    expect("TRAP_scap", 6, "upper_back");
    expect("LAT", 3, "latissimus");
    // The muscles holding the girdle (Seth et al. 2019) and the glenohumeral
    // muscles, with the shoulder's endurance model.
    for (prefix, region) in [
        ("RHOM_", "shoulder_girdle"),
        ("LEV_SCAP", "shoulder_girdle"),
        ("SERR_ant", "shoulder_girdle"),
        ("PMIN", "shoulder_girdle"),
        ("DELT", "shoulder"),
        ("SUBSC", "shoulder"),
    ] {
        let found = muscles_starting_with(&m, prefix);
        assert!(found.len() >= 2, "{prefix}: both sides");
        for i in found {
            let mu = &m.muscles[i];
            assert_eq!(mu.region, region, "{} region", mu.name);
            assert_eq!(
                mu.endurance_joint.as_deref(),
                Some("shoulder"),
                "{}",
                mu.name
            );
        }
    }
    expect("QL_", 6, "quadratus_lumborum");
    expect("Ps_", 5, "psoas");
    expect("rect_abd", 1, "abdomen");
    expect("EO", 3, "abdomen");
    expect("IO", 3, "obliquus_internus");
    expect("TrA_", 1, "transversus");
    // A multifidus fascicle inserts on each lumbar vertebra and starts on the
    // sacrum or the ilium (pelvis).
    let seg = |name: &str| m.segment_index(name).unwrap();
    for body in ["lumbar1", "lumbar2", "lumbar3", "lumbar4", "lumbar5"] {
        let ok = muscles_starting_with(&m, "MF_").into_iter().any(|i| {
            let p = &m.muscles[i].path;
            p.first()
                .is_some_and(|a| a.segment == seg("sacrum") || a.segment == seg("pelvis"))
                && p.last().is_some_and(|b| b.segment == seg(body))
        });
        assert!(
            ok,
            "a multifidus fascicle from the sacrum or ilium to {body}"
        );
    }
}

/// Right and left elements mirror each other: at symmetric poses (upright,
/// 12.5 and 25 deg flexion) their flexion moment arms are equal and their
/// lateral-bending and axial-rotation moment arms opposite; at 10 deg right
/// bending a right element's arms equal its left partner's at 10 deg left
/// bending with the same sign changes. Tolerance 1e-9 m (the file stores
/// points to 1e-9 m, mirrored exactly).
#[test]
fn left_and_right_moment_arms_mirror_each_other() {
    let m = trunk();
    // Mirroring z -> -z keeps flexion and reverses lateral bending and axial rotation.
    // Girdle coordinates come in pairs whose axes mirror as axial vectors
    // (-M a), so a right coordinate's moment arm equals its left partner's.
    let mirror_sign = |name: &str| {
        if name.ends_with("_flexion") || name.ends_with("_r") {
            1.0
        } else {
            -1.0
        }
    };
    let partner = |k: usize| -> usize {
        let name = &m.coordinates[k].name;
        match name.strip_suffix("_r") {
            Some(base) => coord(&m, &format!("{base}_l")),
            None => match name.strip_suffix("_l") {
                Some(base) => coord(&m, &format!("{base}_r")),
                None => k,
            },
        }
    };
    let poses: Vec<(Vec<f64>, Vec<f64>)> = vec![
        (m.default_coordinates(), m.default_coordinates()),
        (
            pose_deg(&m, &[("trunk_flexion", 12.5)]),
            pose_deg(&m, &[("trunk_flexion", 12.5)]),
        ),
        (
            pose_deg(&m, &[("trunk_flexion", 25.0)]),
            pose_deg(&m, &[("trunk_flexion", 25.0)]),
        ),
        (
            pose_deg(
                &m,
                &[("trunk_flexion", 12.5), ("trunk_lateral_bending", 10.0)],
            ),
            pose_deg(
                &m,
                &[("trunk_flexion", 12.5), ("trunk_lateral_bending", -10.0)],
            ),
        ),
    ];
    let mut pairs = 0;
    for (qr, ql) in &poses {
        let (pr, pl) = (Pose::new(&m, qr).unwrap(), Pose::new(&m, ql).unwrap());
        for (i, mu) in m.muscles.iter().enumerate() {
            let Some(base) = mu.name.strip_suffix("_r") else {
                continue;
            };
            let j = m.muscle_index(&format!("{base}_l")).expect("left partner");
            let (ar, al) = (moment_arms(&m, &pr, i), moment_arms(&m, &pl, j));
            for (k, c) in m.coordinates.iter().enumerate() {
                if c.locked {
                    continue;
                }
                let want = mirror_sign(&c.name) * ar[k];
                let kl = partner(k);
                assert!(
                    (al[kl] - want).abs() < 1e-9,
                    "{} vs {base}_l about {}: {} vs {}",
                    mu.name,
                    c.name,
                    ar[k],
                    al[kl]
                );
            }
            pairs += 1;
        }
    }
    assert!(pairs >= 4 * 50, "{pairs} pairs checked");
}

/// Analytic moment arms equal central differences of the path length
/// (h = 1e-6 rad) within 1e-6 m for every muscle and coordinate at three
/// poses (upright; 12.5 deg flexion; 25 deg flexion with 10 deg right
/// bending and 10 deg left rotation).
#[test]
fn analytic_moment_arms_match_central_differences() {
    let m = trunk();
    let poses = [
        m.default_coordinates(),
        pose_deg(&m, &[("trunk_flexion", 12.5)]),
        pose_deg(
            &m,
            &[
                ("trunk_flexion", 25.0),
                ("trunk_lateral_bending", 10.0),
                ("trunk_axial_rotation", 10.0),
            ],
        ),
    ];
    for q in &poses {
        let pose = Pose::new(&m, q).unwrap();
        for i in 0..m.muscles.len() {
            let analytic = moment_arms(&m, &pose, i);
            for (j, a) in analytic.iter().enumerate() {
                let numeric = moment_arm_numeric(&m, q, i, j, 1e-6).unwrap();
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

/// Every balanced coordinate can be balanced in both directions: adding
/// +-5 N m to its required moment (gravity and a 100 N pad load) at
/// upright, 12.5 and 25 deg flexion still has a recruitment solution (p = 3
/// and min/max) with relative residual below 1e-8.
#[test]
fn every_coordinate_balances_in_both_directions() {
    let m = trunk();
    let pad = m.node_index("force_pad").unwrap();
    let load = NodeLoad {
        node: pad,
        force_n: DVec3::new(100.0, 0.0, 0.0),
        torque_n_m: DVec3::ZERO,
        frame: LoadFrame::Global,
    };
    let strengths: Vec<f64> = m.muscles.iter().map(|mu| mu.strength_n).collect();
    for deg in [0.0, 12.5, 25.0] {
        let q = pose_deg(&m, &[("trunk_flexion", deg)]);
        let eq = equilibrium(&m, &MotionState::at_rest(q), std::slice::from_ref(&load)).unwrap();
        assert_eq!(
            eq.coordinates.len(),
            29,
            "the 15 lumbar and 14 girdle coordinates are rows"
        );
        for row in 0..eq.coordinates.len() {
            for sign in [1.0, -1.0] {
                let mut required = eq.required_n_m.clone();
                required[row] += 5.0 * sign;
                let problem = RecruitmentProblem {
                    required_n_m: &required,
                    ..eq.problem(&strengths, &[])
                };
                for criterion in [Criterion::Polynomial { p: 3.0 }, Criterion::MinMax] {
                    let options = RecruitmentOptions {
                        criterion,
                        ..RecruitmentOptions::default()
                    };
                    let sol = solve(&problem, &options).unwrap_or_else(|e| {
                        panic!("{deg} deg, {} {sign:+}: {e}", eq.coordinate_names[row])
                    });
                    assert!(
                        sol.residual_rel < 1e-8,
                        "{deg} deg, {} {sign:+}: residual {}",
                        eq.coordinate_names[row],
                        sol.residual_rel
                    );
                }
            }
        }
    }
}

/// A reused `Recruiter` on the trunk (29 rows, 300 muscles) takes the
/// warm-started path at p = 2 and 3 (all but two steps) and p = 5 (all but
/// three: with the girdle's muscles the active set changes at more steps;
/// 9 of 12 measured, 10 of 12 on the 222-muscle trunk without it), and for
/// min/max its tie-break stage (at least 2 of the 12), while the pad load grows and the muscles weaken step by step (as
/// in a fatigue trial), and every polynomial step equals a fresh solve to
/// 1e-8 of the largest force (min/max: the largest activity to the
/// tie-break's margin). (At p = 5 Newton's method stalls near 1e-12 of the
/// equations' terms; an absolute stopping bound once sent every such step
/// to the interior-point solver.)
#[test]
fn warm_starts_follow_a_fatiguing_trunk_at_high_exponents() {
    let m = trunk();
    let pad = m.node_index("force_pad").unwrap();
    let q = pose_deg(&m, &[("trunk_flexion", 12.5)]);
    let criteria = [
        Criterion::Polynomial { p: 2.0 },
        Criterion::Polynomial { p: 3.0 },
        Criterion::Polynomial { p: 5.0 },
        Criterion::MinMax,
    ];
    for criterion in criteria {
        let p = match criterion {
            Criterion::Polynomial { p } => p,
            Criterion::MinMax => f64::INFINITY,
        };
        let options = RecruitmentOptions {
            criterion,
            ..RecruitmentOptions::default()
        };
        let mut recruiter = Recruiter::new(options.clone()).expect("options");
        let mut solution = RecruitmentSolution::default();
        let steps = 12;
        let mut warm = 0;
        for step in 0..steps {
            let load = NodeLoad {
                node: pad,
                force_n: DVec3::new(150.0 + 5.0 * step as f64, 0.0, 0.0),
                torque_n_m: DVec3::ZERO,
                frame: LoadFrame::Global,
            };
            let eq = equilibrium(&m, &MotionState::at_rest(q.clone()), &[load]).unwrap();
            let strengths: Vec<f64> = m
                .muscles
                .iter()
                .enumerate()
                .map(|(i, mu)| mu.strength_n * (1.0 - 0.004 * step as f64 * (1 + i % 3) as f64))
                .collect();
            let problem = eq.problem(&strengths, &[]);
            recruiter
                .solve_into(&problem, &mut solution)
                .unwrap_or_else(|e| panic!("p {p} step {step}: {e}"));
            warm += usize::from(if p.is_finite() {
                solution.warm_started
            } else {
                solution.tie_break_warm_started
            });
            let fresh = solve(&problem, &options).expect("fresh solve");
            if p.is_finite() {
                let scale = fresh.forces_n.iter().fold(1.0f64, |a, f| a.max(*f));
                for (i, (a, b)) in solution.forces_n.iter().zip(&fresh.forces_n).enumerate() {
                    assert!(
                        (a - b).abs() <= 1e-8 * scale,
                        "p {p} step {step} {}: {a} vs {b}",
                        eq.muscle_names[i]
                    );
                }
            } else {
                // Min/max: the tie-break (least squares among the optima,
                // within a margin of the maximum) is accepted at the first
                // margin whose polish succeeds: 1e-7 warm, up to 1e-3 fresh
                // on this model, two different problems. What both must agree
                // on is the criterion, the largest activity, to that margin.
                let max = |u: &[f64]| u.iter().copied().fold(0.0, f64::max);
                let (a, b) = (max(&solution.activities), max(&fresh.activities));
                assert!(
                    (a - b).abs() <= 1e-3 * b,
                    "min/max step {step}: max activity {a} vs {b}"
                );
            }
            assert!(solution.residual_rel < 1e-8, "p {p} step {step}");
        }
        // Min/max: the set of muscles at the maximum changes more often
        // when every muscle weakens at its own rate.
        let needed = match criterion {
            Criterion::Polynomial { p } if p > 3.0 => steps - 3,
            Criterion::Polynomial { .. } => steps - 2,
            // The min/max tie-break's Newton start fails at most steps of
            // this model (2 of 12 measured; 7 of 12 on the 222-muscle trunk
            // without the girdle) and the interior-point tie-break takes
            // over; its warm path must still be taken.
            Criterion::MinMax => 2,
        };
        eprintln!("p {p}: {warm} of {steps} steps warm-started");
        assert!(
            warm >= needed,
            "p {p}: only {warm} of {steps} steps warm-started"
        );
    }
}

/// The back extensors extend: at 12.5 deg flexion every erector spinae,
/// multifidus and transversus element has a negative (extension) moment arm
/// about every lumbar flexion coordinate it has one about, and about
/// trunk_flexion along the rhythm (sum over levels of coefficient times
/// moment arm) below -5 mm if it spans a lumbar joint; rectus abdominis
/// flexes (above +40 mm along the rhythm).
#[test]
fn extensors_have_extension_moment_arms_about_trunk_flexion() {
    let m = trunk();
    let q = pose_deg(&m, &[("trunk_flexion", 12.5)]);
    let pose = Pose::new(&m, &q).unwrap();
    let levels: Vec<(usize, f64)> = LEVELS
        .iter()
        .map(|l| {
            let c = coord(&m, &format!("{l}_flexion"));
            (
                c,
                linear_coefficient(m.coordinates[c].coupling.as_ref().unwrap()),
            )
        })
        .collect();
    let mut checked = 0;
    for prefix in ["IL_", "LTpT_", "LTpL_", "MF_", "TrA_"] {
        for i in muscles_starting_with(&m, prefix) {
            let r = moment_arms(&m, &pose, i);
            let spans = levels.iter().any(|&(c, _)| r[c].abs() > 1e-9);
            if !spans {
                continue; // e.g. LTpT_T1: from L1 to the thorax, which are welded
            }
            for &(c, _) in &levels {
                assert!(
                    r[c] <= 1e-9,
                    "{} flexes {}: {:.1} mm",
                    m.muscles[i].name,
                    m.coordinates[c].name,
                    r[c] * 1000.0
                );
            }
            let along: f64 = levels.iter().map(|&(c, k)| k * r[c]).sum();
            assert!(
                along
                    < -0.005
                        * levels
                            .iter()
                            .filter(|&&(c, _)| r[c].abs() > 1e-9)
                            .map(|&(_, k)| k)
                            .sum::<f64>(),
                "{}: {:.1} mm along the rhythm",
                m.muscles[i].name,
                along * 1000.0
            );
            checked += 1;
        }
    }
    assert!(checked > 100, "{checked} extensor elements");
    for i in muscles_starting_with(&m, "rect_abd") {
        let r = moment_arms(&m, &pose, i);
        let along: f64 = levels.iter().map(|&(c, k)| k * r[c]).sum();
        assert!(along > 0.04, "{}: {along}", m.muscles[i].name);
    }
}

/// The rig's nodes: `rig_centre` is the centre of the trunk_flexion axis
/// (L4/L5 at upright) on the pelvis; `force_pad` is on the thorax, behind
/// the spine (posterior of L4/L5 by 0.08-0.15 m) and 0.25-0.35 m above the
/// rig centre, at the level of the scapulae (between the acromioclavicular
/// joint and the scapula's inferior angle).
#[test]
fn force_pad_sits_on_the_back_at_scapula_level_above_the_rig_centre() {
    let m = trunk();
    let pose = Pose::new(&m, &m.default_coordinates()).unwrap();
    let rig = node_world(&m, &pose, "rig_centre");
    let axis_origin = pose.coordinate_origin_world[coord(&m, "trunk_flexion")];
    assert!(rig.distance(axis_origin) < 1e-12);
    let l45 = pose.coordinate_origin_world[coord(&m, "L4_L5_flexion")];
    assert!(rig.distance(l45) < 1e-12, "rig centre at L4/L5");
    let pad_node = &m.nodes[m.node_index("force_pad").unwrap()];
    assert_eq!(pad_node.segment, m.segment_index("thorax").unwrap());
    let pad = node_world(&m, &pose, "force_pad");
    let d = pad - rig;
    assert!((0.08..=0.15).contains(&-d.x), "pad behind the spine: {d:?}");
    assert!(
        (0.25..=0.35).contains(&d.y),
        "pad height above L4/L5: {d:?}"
    );
    let scap = m.segment_index("scapula_r").unwrap();
    let sc = pose.world_from_segment[scap].translation;
    assert!(pad.y < sc.y, "pad below the acromion level");
    let inferior = m.segments[scap]
        .visual
        .as_ref()
        .and_then(|v| v.end_m)
        .unwrap();
    assert!(
        pad.y > pose.point_world(scap, inferior).y,
        "pad above the inferior angle"
    );
}

/// The upper body above L5/S1 (lumbar vertebrae with their trunk slices,
/// thorax with head, neck and arms, shoulder girdle) weighs 50-60 % of the
/// body mass, the usual share (de Leva 1996: head and trunk above the hips
/// and both arms about 60 %, less the pelvic part of the lower trunk).
#[test]
fn upper_body_mass_is_about_half_the_body_mass() {
    let m = trunk();
    let upper: f64 = [
        "lumbar5", "lumbar4", "lumbar3", "lumbar2", "lumbar1", "abdomen", "thorax",
    ]
    .iter()
    .map(|s| m.segments[m.segment_index(s).unwrap()].mass_kg)
    .chain(
        ["clavicle", "scapula", "humerus", "ulna", "radius", "hand"]
            .iter()
            .flat_map(|s| {
                ["r", "l"].map(|side| {
                    m.segments[m.segment_index(&format!("{s}_{side}")).unwrap()].mass_kg
                })
            }),
    )
    .sum();
    let f = upper / m.reference.mass_kg;
    assert!(
        (0.50..=0.60).contains(&f),
        "{upper} kg = {:.1} %",
        f * 100.0
    );
}

/// A subject with a 10 % longer thorax (same height and mass) has the pad
/// higher above the rig centre: the pad height is subject-specific.
#[test]
fn longer_thorax_raises_the_force_pad() {
    let m = trunk();
    let thorax = &m.segments[m.segment_index("thorax").unwrap()];
    let height = |model: &Model| {
        let pose = Pose::new(model, &model.default_coordinates()).unwrap();
        (node_world(model, &pose, "force_pad") - node_world(model, &pose, "rig_centre")).y
    };
    let subject = Subject {
        height_m: m.reference.height_m,
        mass_kg: m.reference.mass_kg,
        lengths: SubjectLengths {
            thorax_m: Some(thorax.length_m * 1.1),
            ..Default::default()
        },
        ..Subject::default()
    };
    let long = scale_model(&m, &subject).unwrap();
    let (h0, h1) = (height(&m), height(&long));
    assert!(h1 > h0 + 0.01, "pad height {h0} -> {h1}");
}

/// The linear coefficient of a rhythm coupling (the trunk's couplings are
/// polynomials through the origin).
fn linear_coefficient(c: &myofatigue::model::Coupling) -> f64 {
    match &c.function {
        myofatigue::model::ScalarFunction::Polynomial(k) => k.get(1).copied().unwrap_or(0.0),
        other => panic!("rhythm coupling is not a polynomial: {other:?}"),
    }
}

/// The rig's pad on the scapulae (`TrunkPad::Scapulae`): two nodes, one on
/// each scapula, mirror images of each other (1e-9 m), each on the
/// posterior surface (behind the scapular landmarks' plane, so more
/// posterior than the scapula's origin) and at the scapula's height: within
/// 8 cm of the thorax pad over T4 (the scapula spans the T1 to T5 spinous
/// tips here; the centroid of its landmarks lies 6 cm above T4). At 12.5 deg flexion, a load of 80 N m split over
/// them has equal shares with the same direction, and the moment of the two
/// forces about the trunk_flexion axis, summed here from positions and
/// forces, is the requested 80 N m of extension-resisted load (1e-9 N m).
#[test]
fn the_pad_on_the_scapulae_is_two_mirrored_nodes_sharing_the_load() {
    use myofatigue::protocol::{Protocol, ResistDirection, TrunkPad};
    use myofatigue::sim::LoadGeometry;
    let m = trunk();
    let protocol = Protocol {
        node: TrunkPad::Scapulae.node().into(),
        ..Protocol::trunk_isometric(50.0, 10.0)
    };
    protocol.validate().expect("a valid protocol");
    let names: Vec<&str> = protocol.load_node_names().collect();
    assert_eq!(names, ["scapula_pad_r", "scapula_pad_l"]);
    let q = pose_deg(&m, &[]);
    let pose = Pose::new(&m, &q).expect("pose");
    let right = node_world(&m, &pose, "scapula_pad_r");
    let left = node_world(&m, &pose, "scapula_pad_l");
    assert!(
        (right - DVec3::new(left.x, left.y, -left.z)).length() < 1e-9,
        "{right} vs {left}"
    );
    let thorax_pad = node_world(&m, &pose, "force_pad");
    assert!(right.z > 0.03, "the right pad lies on the right: {right}");
    assert!(
        (right.y - thorax_pad.y).abs() < 0.08,
        "{right} vs the thorax pad {thorax_pad}"
    );
    let scapula = m.segment_index("scapula_r").expect("scapula_r");
    let origin = pose.point_world(scapula, DVec3::ZERO);
    assert!(right.x < origin.x, "posterior: {right} vs {origin}");

    let q = pose_deg(&m, &[("trunk_flexion", 12.5)]);
    let pose = Pose::new(&m, &q).expect("pose");
    let c = coord(&m, "trunk_flexion");
    let nodes: Vec<usize> = names
        .iter()
        .map(|n| m.node_index(n).expect("node"))
        .collect();
    let geometry =
        LoadGeometry::new(&m, &pose, c, &nodes, ResistDirection::Extension).expect("geometry");
    let loads = geometry.load_for_torque(80.0);
    assert_eq!(loads.len(), 2);
    assert!((loads[0].force_n - loads[1].force_n).length() < 1e-9);
    let axis = pose.coordinate_axis_world[c];
    let centre = pose.coordinate_origin_world[c];
    let moment: f64 = loads
        .iter()
        .map(|l| {
            let n = &m.nodes[l.node];
            (pose.point_world(n.segment, n.position_m) - centre)
                .cross(l.force_n)
                .dot(axis)
        })
        .sum();
    assert!(
        (moment.abs() - 80.0).abs() < 1e-9,
        "moment {moment} N m about trunk_flexion"
    );
    assert!(
        (moment - geometry.lever_m * loads.iter().map(|l| l.force_n.length()).sum::<f64>()).abs()
            < 1e-9
    );
}
