//! The recipe of the built-in `arm` (assets/models/arm.toml): MyoArm hung
//! from MyoTorso's thorax frame, imported by the MJCF importer, then
//! curated step by step (see [`STEPS`]): shoulder girdle welded at its
//! neutral posture, glenohumeral joint re-parametrised as flexion /
//! abduction / rotation, hand bones merged, de Leva (1996) hand, wrapping
//! surfaces replaced by via points at the default pose, broad muscles split
//! into elements, strengths and regions, numbers rounded to 1e-9, written.

use super::source::{offset_to, range, segment, Elements};
use super::{empty_model, err, round_to, run_steps, unit, Build, RecipeError, Step, StepError};
use crate::import::mesh_placement::{
    file_visual, import_myosuite_sources, segment_mesh_visuals, ARM_MESH_MAP,
};
use crate::import::{import_mjcf_manifest_text, ImportOptions};
use crate::model::path::resolve_path;
use crate::model::*;
use glam::{DMat3, DQuat, DVec3};
use std::f64::consts::PI;
use std::path::Path;

/// The steps, in order.
pub const STEPS: &[Step<ArmState>] = &[
    Step {
        name: "import MyoArm on MyoTorso's thorax",
        run: import,
    },
    Step {
        name: "coordinate axes",
        run: axes,
    },
    Step {
        name: "coordinates",
        run: coordinates,
    },
    Step {
        name: "segments: weld girdle, merge hand",
        run: segments,
    },
    Step {
        name: "reference body",
        run: reference,
    },
    Step {
        name: "nodes and default load",
        run: nodes,
    },
    Step {
        name: "default protocol",
        run: default_protocol,
    },
    Step {
        name: "muscle paths with MyoArm's wraps",
        run: wrapped_paths,
    },
    Step {
        name: "wraps to via points",
        run: via_points,
    },
    Step {
        name: "split broad muscles",
        run: splits,
    },
    Step {
        name: "strengths and regions",
        run: strengths_and_regions,
    },
    Step {
        name: "round to 1e-9",
        run: round_numbers,
    },
    Step {
        name: "bone-mesh visuals",
        run: mesh_visuals,
    },
    Step {
        name: "header and comments",
        run: header,
    },
    Step {
        name: "write",
        run: write,
    },
];

/// The recipe's state.
pub struct ArmState {
    pub build: Build,
    /// MyoArm on MyoTorso's `chest_r`, as the importer reads it.
    src: Model,
    /// MJCF elements by name (sites, joints, bodies, tendons, actuators).
    el: Elements,
    axes: Axes,
    /// The arm with MyoArm's paths and wrapping surfaces (the reference
    /// the via points are judged against).
    wrapped: Model,
    info: Vec<MuscleInfo>,
}

#[derive(Debug, Clone, Default)]
struct Axes {
    shoulder: [DVec3; 3],
    elbow: DVec3,
    pro: DVec3,
    wrist: [DVec3; 2],
    dev_sign: f64,
    flex_sign: f64,
}

/// What the comment above a muscle says.
#[derive(Debug, Clone, Default)]
struct MuscleInfo {
    source: String,
    actuator: String,
    wraps: Vec<String>,
    active: Vec<String>,
    kept: Vec<String>,
    n_via: usize,
    err_all: f64,
    err_chosen: f64,
    dropped: Vec<String>,
    note: Option<String>,
    fan: Option<f64>,
    f0: f64,
    /// Path in the arm: (segment, point, wrap name for tangent points).
    full: Vec<(usize, DVec3, Option<String>)>,
    elements: Vec<(String, Vec<(usize, DVec3)>)>,
}

// ---------------------------------------------------------------- tables

/// Our segments, proximal to distal (index + 1 in the model, after ground).
const SEGMENTS: [&str; 7] = [
    "thorax", "clavicle", "scapula", "humerus", "ulna", "radius", "hand",
];
/// MyoArm body -> our segment; bodies below one not listed take their
/// parent's segment (every carpal, metacarpal and phalanx: the hand).
const SEGMENT_OF: &[(&str, &str)] = &[
    ("chest_r", "thorax"),
    ("clavicle_r", "clavicle"),
    ("clavphant_r", "scapula"),
    ("scapula_r", "scapula"),
    ("scapphant_r", "humerus"),
    ("humphant_r", "humerus"),
    ("humphant1_r", "humerus"),
    ("humerus_r", "humerus"),
    ("ulna_r", "ulna"),
    ("radius_r", "radius"),
    ("lunate_r", "hand"),
];
/// The MyoArm body whose frame is our segment's frame.
const SEGMENT_ROOT: [&str; 7] = [
    "chest_r",
    "clavicle_r",
    "scapula_r",
    "humerus_r",
    "ulna_r",
    "radius_r",
    "lunate_r",
];

const COORDS: [&str; 7] = [
    "shoulder_flexion",
    "shoulder_abduction",
    "shoulder_rotation",
    "elbow_flexion",
    "forearm_pronation",
    "wrist_flexion",
    "wrist_deviation",
];
/// Segment each coordinate moves (index into SEGMENTS).
const COORD_SEGMENT: [usize; 7] = [3, 3, 3, 4, 5, 6, 6];

/// MyoArm tendon (without `_tendon`), region, endurance joint.
const MUSCLES: &[(&str, &str, &str)] = &[
    ("DELT1", "shoulder", "shoulder"),
    ("DELT2", "shoulder", "shoulder"),
    ("DELT3", "shoulder", "shoulder"),
    ("SUPSP", "shoulder", "shoulder"),
    ("INFSP", "shoulder", "shoulder"),
    ("SUBSC", "shoulder", "shoulder"),
    ("TMIN", "shoulder", "shoulder"),
    ("TMAJ", "shoulder", "shoulder"),
    ("PECM1", "shoulder", "shoulder"),
    ("PECM2", "shoulder", "shoulder"),
    ("PECM3", "shoulder", "shoulder"),
    ("LAT1", "shoulder", "shoulder"),
    ("LAT2", "shoulder", "shoulder"),
    ("LAT3", "shoulder", "shoulder"),
    ("CORB", "shoulder", "shoulder"),
    ("BIClong", "arm_flexor", "elbow"),
    ("BICshort", "arm_flexor", "elbow"),
    ("BRA", "arm_flexor", "elbow"),
    ("BRD", "arm_flexor", "elbow"),
    ("TRIlong", "arm_extensor", "elbow"),
    ("TRIlat", "arm_extensor", "elbow"),
    ("TRImed", "arm_extensor", "elbow"),
    ("ANC", "arm_extensor", "elbow"),
    ("SUP", "forearm", "grip"),
    ("PT", "forearm", "grip"),
    ("PQ", "forearm", "grip"),
    ("FCR", "wrist_flexor", "grip"),
    ("FCU", "wrist_flexor", "grip"),
    ("PL", "wrist_flexor", "grip"),
    ("ECRL", "wrist_extensor", "grip"),
    ("ECRB", "wrist_extensor", "grip"),
    ("ECU", "wrist_extensor", "grip"),
];

/// What each MyoArm muscle is (the trunk recipe names the arm's muscles too).
pub(super) const DESCRIPTIONS: &[(&str, &str)] = &[
    ("DELT1", "deltoid, anterior (clavicular) part"),
    ("DELT2", "deltoid, middle (acromial) part"),
    ("DELT3", "deltoid, posterior (spinal) part"),
    ("SUPSP", "supraspinatus"),
    ("INFSP", "infraspinatus"),
    ("SUBSC", "subscapularis"),
    ("TMIN", "teres minor"),
    ("TMAJ", "teres major"),
    ("PECM1", "pectoralis major, clavicular part"),
    ("PECM2", "pectoralis major, sternal (thoracic) part"),
    ("PECM3", "pectoralis major, costal (thoracic) part"),
    ("LAT1", "latissimus dorsi, thoracic part"),
    ("LAT2", "latissimus dorsi, lumbar part"),
    ("LAT3", "latissimus dorsi, iliac part"),
    ("CORB", "coracobrachialis"),
    ("BIClong", "biceps brachii, long head"),
    ("BICshort", "biceps brachii, short head"),
    ("BRA", "brachialis"),
    ("BRD", "brachioradialis"),
    ("TRIlong", "triceps brachii, long head"),
    ("TRIlat", "triceps brachii, lateral head"),
    ("TRImed", "triceps brachii, medial head"),
    ("ANC", "anconeus"),
    ("SUP", "supinator"),
    ("PT", "pronator teres"),
    ("PQ", "pronator quadratus"),
    ("FCR", "flexor carpi radialis"),
    ("FCU", "flexor carpi ulnaris"),
    ("PL", "palmaris longus"),
    ("ECRL", "extensor carpi radialis longus"),
    ("ECRB", "extensor carpi radialis brevis"),
    ("ECU", "extensor carpi ulnaris"),
];

/// Broad muscles split into elements: (muscle, n, upper neighbour origin
/// site, lower neighbour origin site). The origin band runs U -> O -> D
/// through the MyoArm origins of the neighbouring parts; a missing
/// neighbour is mirrored (U = 2 O - D). Elements sit at the centres of n
/// equal parts of the band from half-way-to-U to half-way-to-D: n = 2 gives
/// O + (U-O)/4 and O + (D-O)/4, n = 3 gives O + (U-O)/3, O and O + (D-O)/3.
const SPLITS: &[(&str, usize, Option<&str>, Option<&str>)] = &[
    ("DELT1", 2, None, Some("DELT2_DELT2-P4_r")),
    (
        "DELT2",
        2,
        Some("DELT1_DELT1-P4_r"),
        Some("DELT3_DELT3-P1_r"),
    ),
    ("DELT3", 2, Some("DELT2_DELT2-P4_r"), None),
    ("PECM1", 2, Some("DELT1_DELT1-P4_r"), None),
    ("INFSP", 3, Some("SUPSP_SUPSP-P3_r"), Some("TMIN_TMIN-P3_r")),
    ("SUBSC", 3, Some("SUPSP_SUPSP-P3_r"), Some("TMAJ_TMAJ-P4_r")),
];

/// Sites left out of a path, with the reason (stated again in the TOML).
const DROP_SITES: &[(&str, &str)] = &[(
    "TRIlong_TRIlong-P1b_r",
    "MyoArm's TRIlong-P1b sits on the humerus 3 mm from the scapular origin, so the shoulder line of action hangs on a 3 mm segment: +31 mm flexion moment arm at the neutral pose, -33 mm at 45 deg flexion. MoBL's path has no such point; without it TRIlong extends (-35 mm) and adducts (-26 mm) the shoulder, smoothly over the range.",
)];

/// Poses over which a muscle's via-point choice is judged against MyoArm's
/// wrapped path: the default pose, then one coordinate set to each value
/// (degrees), the others at the default.
const SAMPLE_VALUES: &[(usize, &[f64])] = &[
    (3, &[30.0, 60.0, 120.0]),
    (0, &[-30.0, 45.0, 90.0]),
    (1, &[30.0, 60.0]),
    (2, &[-45.0, 45.0]),
    (4, &[-60.0, 60.0]),
    (5, &[-30.0, 30.0]),
    (6, &[-15.0, 8.0]),
];
/// Keep the exact-at-default via points unless leaving some out lowers the
/// worst moment-arm error over the sample poses by more than this (m).
const VIA_CHOICE_MARGIN_M: f64 = 0.003;
/// Split elements may turn the whole muscle's line of action by at most
/// this much (moment arm, m) at any sample pose; the fan is narrowed until
/// they do.
const FAN_TOLERANCE_M: f64 = 0.002;
const FAN_FACTORS: [f64; 5] = [1.0, 0.5, 0.25, 0.125, 0.0];

/// de Leva (1996) J Biomech 29:1223-1230, Table 4, males (stature 1741
/// mm): segment lengths between joint centres (mm) and mass fractions.
const DE_LEVA_STATURE_MM: f64 = 1741.0;
const DE_LEVA_UPPER_ARM_MM: f64 = 281.7;
const DE_LEVA_FOREARM_MM: f64 = 268.9;
const DE_LEVA_HAND_MASS: f64 = 0.0061;
const DE_LEVA_HAND_COM: f64 = 0.7900;
const DE_LEVA_HAND_R_SAG: f64 = 0.628;
const DE_LEVA_HAND_R_TRANS: f64 = 0.513;
const DE_LEVA_HAND_R_LONG: f64 = 0.401;
const REFERENCE_MASS_KG: f64 = 75.0;
/// Thorax origin to MyoTorso's T12 vertebra (m).
const THORAX_LENGTH_M: f64 = 0.251;
/// The load point of the study: this far distal of the elbow centre along
/// the elbow -> wrist line (m).
const LOAD_DISTANCE_M: f64 = 0.15;

const LICENSE: &str = "Derived from MyoArm (MyoSuite, PyPI package myo-sim 0.2.3), Copyright 2025 Vikash Kumar, Vittorio Caggiano, and MyoTorso (myo-sim 0.2.3), Copyright 2024 Rohan Walia, Morgane Billot, Kevin Garzon-Aguirre, Swathika Subramanian, Huiyi Wang, Mohamed Irfan Refai, Guillaume Durandau, Vikash Kumar, Vittorio Caggiano; modified by the MuscleMimic team. Licensed under the Apache License, Version 2.0 (the \"License\"); you may not use this file except in compliance with the License. You may obtain a copy of the License at http://www.apache.org/licenses/LICENSE-2.0 . Unless required by applicable law or agreed to in writing, software distributed under the License is distributed on an \"AS IS\" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied. See the License for the specific language governing permissions and limitations under the License. MyoArm is derived from the MoBL upper-extremity OpenSim model (Holzbaur, Murray and Delp 2005, Ann Biomed Eng 33:829-840). Changes: converted to the myofatigue model format by the myofatigue recipe src/import/recipe/arm.rs; shoulder girdle welded at its neutral posture; glenohumeral joint re-parametrised as flexion/abduction/rotation; hand bones merged; wrapping surfaces replaced by via points at the default pose; broad muscles split into elements; finger muscles and ligaments omitted; hand mass from de Leva (1996).";

const SOURCES: &[&str] = &[
    "MyoArm, MyoSuite myo-sim 0.2.3 (Apache-2.0): body frames, joint axes and ranges, inertial parameters, tendon sites and wrapping surfaces, peak forces",
    "MyoTorso, MyoSuite myo-sim 0.2.3 (Apache-2.0): thorax sites, wrapping spheres and mass",
    "Holzbaur KRS, Murray WM, Delp SL (2005) A model of the upper extremity for simulating musculoskeletal surgery and analyzing neuromuscular control. Ann Biomed Eng 33:829-840",
    "de Leva P (1996) Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters. J Biomech 29:1223-1230 (hand mass, centre of mass and radii of gyration; reference stature from segment length ratios)",
];

/// MyoArm as MyoSuite composes it: the right-arm fragments hang from
/// MyoTorso's thorax frame `chest_r` at the site `arm_attach_r`.
const MANIFEST: &str = r#"name = "MyoArm"
files = ["mjcf/arm"]

[base]
file = "mjcf/torso/myotorso_chain.xml"
body = "chest_r"
defaults = ["mjcf/torso/myotorso_assets.xml"]
attach_site = "arm_attach_r"
"#;

/// Make the arm's TOML text from the data folder `data` (holding `mjcf/`).
pub fn build(data: &Path) -> Result<String, RecipeError> {
    let mut state = ArmState {
        build: Build::new(data, empty_model("arm")),
        src: empty_model("arm"),
        el: Elements::default(),
        axes: Axes::default(),
        wrapped: empty_model("arm"),
        info: Vec::new(),
    };
    run_steps("arm", STEPS, &mut state)?;
    state.build.into_text("arm")
}

// ---------------------------------------------------------------- steps

fn import(s: &mut ArmState) -> Result<(), StepError> {
    let data = &s.build.data;
    let imported = import_mjcf_manifest_text(
        MANIFEST,
        &data.join("myoarm.mjcf.toml"),
        data,
        &ImportOptions::default(),
    )?;
    s.src = imported.model;
    for f in [
        "mjcf/arm/myoarm_r_chain.xml",
        "mjcf/arm/myoarm_r_tendon.xml",
        "mjcf/arm/myoarm_r_muscle.xml",
        "mjcf/torso/myotorso_chain.xml",
    ] {
        s.el.read(&data.join(f))?;
    }
    Ok(())
}

/// A source body's frame origin in MyoArm body `root`'s frame.
fn body_offset(s: &ArmState, body: &str, root: &str) -> Result<DVec3, StepError> {
    offset_to(&s.src, segment(&s.src, body)?, segment(&s.src, root)?)
}

fn joint_axis(s: &ArmState, joint: &str) -> Result<DVec3, StepError> {
    s.el.vec3("joint", joint, "axis", [0.0, 0.0, 1.0])
}

/// Our joint axes, with signs chosen so positive = flexion / abduction /
/// internal rotation / elbow flexion / pronation / wrist flexion / ulnar
/// deviation; checked against the geometry (frames parallel to the thorax
/// at zero: x anterior, y up, z right).
fn axes(s: &mut ArmState) -> Result<(), StepError> {
    let a_y = unit(joint_axis(s, "shoulder_rot_r")?);
    let a_e = unit(joint_axis(s, "shoulder_elv_r")?);
    let a_f = unit(a_y.cross(a_e));
    let elbow = joint_axis(s, "elbow_flexion_r")?;
    let pro = joint_axis(s, "pro_sup_r")?;
    let dev = joint_axis(s, "deviation_r")?;
    let flex = joint_axis(s, "flexion_r")?;
    let down = DVec3::new(0.0, -1.0, 0.0);
    let checks = [
        (
            a_f.cross(down).x > 0.9,
            "flexion must swing the hanging arm forward (+x)",
        ),
        (
            a_e.cross(down).z > 0.9,
            "abduction must swing the hanging arm laterally (+z)",
        ),
        (
            a_y.cross(DVec3::X).z < -0.9,
            "internal rotation turns the forearm medially (-z)",
        ),
        (
            elbow.cross(down).x > 0.9,
            "elbow flexion swings the hanging forearm forward",
        ),
    ];
    for (ok, what) in checks {
        if !ok {
            return Err(err(format!("MyoArm's axes changed: {what}")));
        }
    }
    let radius_tip = s.el.vec3("body", "lunate_r", "pos", [0.0; 3])?;
    if pro.cross(radius_tip).z >= 0.0 {
        return Err(err(
            "pronation must swing the (anterior) distal radius medially",
        ));
    }
    let mcp3 = body_offset(s, "3proxph_r", "lunate_r")?;
    let radial =
        body_offset(s, "trapezium_r", "lunate_r")? - body_offset(s, "hamate_r", "lunate_r")?;
    let palmar = DVec3::new(0.0, 0.0, -1.0);
    let dev_sign = if dev.cross(mcp3).dot(radial) > 0.0 {
        -1.0
    } else {
        1.0
    };
    let flex_sign = if flex.cross(mcp3).dot(palmar) > 0.0 {
        1.0
    } else {
        -1.0
    };
    if dev_sign != -1.0 || flex_sign != 1.0 {
        return Err(err("MyoArm wrist signs changed: review the ranges"));
    }
    s.axes = Axes {
        shoulder: [a_f, a_e, a_y],
        elbow,
        pro,
        wrist: [dev * dev_sign, flex * flex_sign],
        dev_sign,
        flex_sign,
    };
    Ok(())
}

fn deg(v: f64) -> f64 {
    round_to(v * (180.0 / PI), 1)
}

fn coordinates(s: &mut ArmState) -> Result<(), StepError> {
    let elv = range(&s.src, "shoulder_elv_r")?;
    let plane = range(&s.src, "elv_angle_r")?;
    let rot = range(&s.src, "shoulder_rot_r")?;
    let elbow = range(&s.src, "elbow_flexion_r")?;
    let pro = range(&s.src, "pro_sup_r")?;
    let dev = range(&s.src, "deviation_r")?;
    let flex = range(&s.src, "flexion_r")?;
    let sorted = |r: (f64, f64), sign: f64| {
        let (a, b) = (r.0 * sign, r.1 * sign);
        if a <= b {
            (a, b)
        } else {
            (b, a)
        }
    };
    let dev_r = sorted(dev, s.axes.dev_sign);
    let flex_r = sorted(flex, s.axes.flex_sign);
    let rows: [(f64, [f64; 2], String); 7] = [
        (0.0, [-90.0, deg(elv.1)], format!(
            "MoBL elevation limit {:?} deg in the flexion plane; extension capped at 90 deg (MoBL's elevation plane reaches {:?} deg, which would allow elevation behind the body up to the same limit)",
            deg(elv.1), deg(plane.0))),
        (0.0, [90.0 - deg(plane.1), deg(elv.1)], format!(
            "MoBL elevation 0..{:?} deg in the frontal plane; negative = horizontal adduction up to {:.1} deg (MoBL plane of elevation limit {:?} deg minus 90)",
            deg(elv.1), deg(plane.1) - 90.0, deg(plane.1))),
        (0.0, [deg(rot.0), deg(rot.1)], "MoBL shoulder_rot, same axis and sign (internal positive)".into()),
        (90.0, [deg(elbow.0), deg(elbow.1)], "MoBL elbow_flexion".into()),
        (0.0, [deg(pro.0), deg(pro.1)], "MoBL pro_sup; 0 = neutral (thumb up at elbow 90 deg)".into()),
        (0.0, [deg(flex_r.0), deg(flex_r.1)], "MyoArm flexion_r".into()),
        (0.0, [deg(dev_r.0), deg(dev_r.1)], format!(
            "MyoArm deviation_r with the sign flipped (MyoArm's positive is radial deviation): {:?} deg radial to {:?} deg ulnar",
            -deg(dev_r.0), deg(dev_r.1))),
    ];
    for (k, (default, r, why)) in rows.into_iter().enumerate() {
        s.build.model.coordinates.push(Coordinate {
            name: COORDS[k].into(),
            kind: CoordinateKind::Rotational,
            default_rad: default.to_radians(),
            range_rad: Some((r[0].to_radians(), r[1].to_radians())),
            locked: false,
            coupling: None,
            segment: COORD_SEGMENT[k] + 1,
        });
        s.build
            .comment(format!("coordinates/{}", COORDS[k]), vec![why]);
    }
    Ok(())
}

/// Mass, centre of mass and inertia of a source body.
fn mass_of(s: &ArmState, body: &str) -> Result<(f64, DVec3, DMat3), StepError> {
    let b = &s.src.segments[segment(&s.src, body)?];
    Ok((b.mass_kg, b.com_m, b.inertia_kg_m2))
}

fn pos_of(s: &ArmState, body: &str) -> Result<DVec3, StepError> {
    Ok(s.src.segments[segment(&s.src, body)?]
        .joint
        .position_in_parent_m)
}

fn site(s: &ArmState, name: &str) -> Result<DVec3, StepError> {
    s.el.vec3("site", name, "pos", [0.0; 3])
}

/// Lengths the segments and the reference body use.
struct Lengths {
    elbow_c: DVec3,
    radius_o: DVec3,
    wrist_in_ulna: DVec3,
    humerus: f64,
    forearm: f64,
    mcp3: DVec3,
    hand: f64,
}

fn lengths(s: &ArmState) -> Result<Lengths, StepError> {
    let elbow_c = pos_of(s, "ulna_r")?;
    let radius_o = pos_of(s, "radius_r")?;
    let wrist_in_ulna = radius_o + pos_of(s, "lunate_r")?;
    let mcp3 = body_offset(s, "3proxph_r", "lunate_r")?;
    Ok(Lengths {
        elbow_c,
        radius_o,
        wrist_in_ulna,
        humerus: elbow_c.length(),
        forearm: wrist_in_ulna.length(),
        mcp3,
        hand: mcp3.length(),
    })
}

fn visual(shape: VisualShape, start: DVec3, end: DVec3, radius: f64) -> Option<Visual> {
    Some(Visual {
        start_m: Some(start),
        end_m: Some(end),
        radius_m: Some(radius),
        ..Visual::shape(shape)
    })
}

fn diag(d: DVec3) -> DMat3 {
    DMat3::from_diagonal(d)
}

/// The thorax: MyoTorso's `torso` body (mass and inertia about its centre
/// of mass), its centre of mass relative to the thorax frame (MyoTorso's
/// `Arm_attachment`).
fn thorax_mass(s: &ArmState) -> Result<(f64, DVec3, DMat3), StepError> {
    let torso = s.el.get("body", "torso")?;
    let inertial = torso
        .elem
        .child("inertial")
        .ok_or_else(|| err("MyoTorso body 'torso' has no inertial"))?;
    let num = |a: &str, d: &[f64]| super::source::numbers_of(inertial, a, d).map_err(err);
    let mass = num("mass", &[])?;
    let pos = num("pos", &[0.0; 3])?;
    let d = num("diaginertia", &[])?;
    if mass.len() != 1 || pos.len() != 3 || d.len() != 3 {
        return Err(err(
            "MyoTorso body 'torso': inertial needs mass, pos and diaginertia",
        ));
    }
    let attach = torso
        .elem
        .children_named("body")
        .find(|b| b.attr("name") == Some("Arm_attachment"))
        .ok_or_else(|| err("MyoTorso body 'torso' has no child body 'Arm_attachment'"))?;
    let apos = super::source::numbers_of(attach, "pos", &[0.0; 3]).map_err(err)?;
    let com = DVec3::new(pos[0] - apos[0], pos[1] - apos[1], pos[2] - apos[2]);
    Ok((mass[0], com, diag(DVec3::new(d[0], d[1], d[2]))))
}

#[allow(clippy::too_many_arguments)]
fn push_segment(
    s: &mut ArmState,
    name: &str,
    joint: Joint,
    mass: (f64, DVec3, DMat3),
    length: f64,
    axis: Axis,
    group: Option<LengthGroup>,
    vis: Option<Visual>,
    comment: &str,
) {
    let m = &mut s.build.model;
    let parent = m.segments.len() - 1;
    m.segments.push(Segment {
        name: name.into(),
        parent: Some(parent),
        joint,
        mass_kg: mass.0,
        com_m: mass.1,
        inertia_kg_m2: mass.2,
        length_m: length,
        long_axis: axis,
        length_group: group,
        visual: vis,
        more_visuals: Vec::new(),
    });
    s.build
        .comment(format!("segments/{name}"), vec![comment.into()]);
}

fn joint(kind: JointKind, at: DVec3, axes: Vec<(usize, DVec3)>) -> Joint {
    Joint {
        kind,
        position_in_parent_m: at,
        orientation_in_parent: DQuat::IDENTITY,
        axes,
    }
}

fn hand_mass(l: &Lengths) -> (f64, DVec3, DMat3) {
    let m = DE_LEVA_HAND_MASS * REFERENCE_MASS_KG;
    let i = |r: f64| m * (r * l.hand).powi(2);
    (
        m,
        l.mcp3 * DE_LEVA_HAND_COM,
        diag(DVec3::new(
            i(DE_LEVA_HAND_R_SAG),
            i(DE_LEVA_HAND_R_LONG),
            i(DE_LEVA_HAND_R_TRANS),
        )),
    )
}

/// Clavicle and scapula welded at MoBL's neutral posture; humerus on a
/// spherical joint; ulna, radius; the hand = lunate with every carpal,
/// metacarpal and phalanx merged.
fn segments(s: &mut ArmState) -> Result<(), StepError> {
    let l = lengths(s)?;
    let th = thorax_mass(s)?;
    let a = s.axes.clone();
    let zero = DVec3::ZERO;
    push_segment(
        s,
        "thorax",
        joint(JointKind::Fixed, zero, vec![]),
        th,
        THORAX_LENGTH_M,
        Axis::Y,
        Some(LengthGroup::Thorax),
        visual(VisualShape::Thorax, DVec3::new(-0.03, 0.0, 0.0), DVec3::new(-0.03, -THORAX_LENGTH_M, 0.0), 0.14),
        "Thorax = MoBL thorax frame (MyoTorso chest_r), welded to the ground. Mass and inertia: MyoTorso 'torso' body (includes the upper trunk; it carries no load here). length_m: thorax origin to the T12 vertebra of MyoTorso.",
    );
    let cl = body_offset(s, "clavicle_r", "chest_r")?;
    let ac = pos_of(s, "clavphant_r")?;
    let m = mass_of(s, "clavicle_r")?;
    push_segment(
        s,
        "clavicle",
        joint(JointKind::Fixed, cl, vec![]),
        m,
        ac.length(),
        Axis::Z,
        None,
        visual(VisualShape::Clavicle, zero, ac, 0.008),
        "Clavicle, welded at the sternoclavicular joint (MoBL neutral posture).",
    );
    let gh = pos_of(s, "scapphant_r")?;
    let inf_angle = site(s, "TMAJ_TMAJ-P4_r")?;
    let m = mass_of(s, "scapula_r")?;
    push_segment(
        s,
        "scapula",
        joint(JointKind::Fixed, ac, vec![]),
        m,
        inf_angle.y.abs(),
        Axis::Y,
        None,
        visual(VisualShape::Scapula, gh, inf_angle, 0.04),
        "Scapula, welded at the acromioclavicular joint; visual from the glenoid to the inferior angle (TMAJ origin).",
    );
    let m = mass_of(s, "humerus_r")?;
    push_segment(
        s,
        "humerus",
        joint(
            JointKind::Spherical,
            gh,
            vec![(0, a.shoulder[0]), (1, a.shoulder[1]), (2, a.shoulder[2])],
        ),
        m,
        l.humerus,
        Axis::Y,
        Some(LengthGroup::UpperArm),
        visual(VisualShape::LongBone, zero, l.elbow_c, 0.012),
        "Humerus on the glenohumeral joint (humeral head centre); frame origin at the head centre.",
    );
    let m = mass_of(s, "ulna_r")?;
    let ulna_tip = site(s, "Ulna_marker_r")?;
    push_segment(
        s,
        "ulna",
        joint(JointKind::Revolute, l.elbow_c, vec![(3, a.elbow)]),
        m,
        l.forearm,
        Axis::Y,
        Some(LengthGroup::Forearm),
        visual(VisualShape::LongBone, zero, ulna_tip, 0.009),
        "Ulna on the elbow (humero-ulnar) axis. length_m: elbow centre -> wrist centre (forearm length), the same for ulna and radius so a measured forearm scales both alike.",
    );
    let m = mass_of(s, "radius_r")?;
    let wrist = pos_of(s, "lunate_r")?;
    push_segment(
        s,
        "radius",
        joint(JointKind::Revolute, l.radius_o, vec![(4, a.pro)]),
        m,
        l.forearm,
        Axis::Y,
        Some(LengthGroup::Forearm),
        visual(VisualShape::LongBone, zero, wrist, 0.01),
        "Radius on MoBL's pronation-supination axis (through the radial head).",
    );
    push_segment(
        s,
        "hand",
        joint(JointKind::Universal, wrist, vec![(6, a.wrist[0]), (5, a.wrist[1])]),
        hand_mass(&l),
        l.hand,
        Axis::Y,
        Some(LengthGroup::Hand),
        visual(VisualShape::Hand, zero, l.mcp3, 0.042),
        "Hand (lunate + carpals, metacarpals, fingers merged). MyoArm order: deviation, then flexion. Mass 0.61 %, COM at 79.0 % of wrist -> MCP3, radii of gyration 62.8/40.1/51.3 % (de Leva 1996, male).",
    );
    Ok(())
}

fn reference(s: &mut ArmState) -> Result<(), StepError> {
    let l = lengths(s)?;
    let stature = round_to(
        (l.humerus + l.forearm) / (DE_LEVA_UPPER_ARM_MM + DE_LEVA_FOREARM_MM) * DE_LEVA_STATURE_MM,
        2,
    );
    let mass = REFERENCE_MASS_KG;
    let hum = mass_of(s, "humerus_r")?.0;
    let fore = mass_of(s, "ulna_r")?.0 + mass_of(s, "radius_r")?.0;
    let m = &mut s.build.model;
    m.reference = ReferenceInfo {
        height_m: stature,
        mass_kg: mass,
        other_fraction: scaling::default_reference().other_fraction,
        fat_fraction: scaling::fat_fraction_from_bmi(Sex::Male, mass / (stature * stature)),
    };
    s.build.comment(
        "reference",
        vec![
            "Reference body: MoBL describes a 50th-percentile adult male. Stature: the height for which de Leva's".into(),
            format!(
                "(1996) male ratios reproduce this model's humerus + forearm length ({:.4} + {:.4} m);",
                l.humerus, l.forearm
            ),
            format!(
                "mass 75 kg: MyoArm's humerus ({hum:.3} kg) and forearm ({fore:.3} kg) are {:.2} % and {:.2} % of it",
                100.0 * hum / mass,
                100.0 * fore / mass
            ),
            "(de Leva: 2.71 % and 1.62 %).".into(),
        ],
    );
    Ok(())
}

fn nodes(s: &mut ArmState) -> Result<(), StepError> {
    let l = lengths(s)?;
    let load = unit(l.wrist_in_ulna) * LOAD_DISTANCE_M - l.radius_o;
    let hand_com = hand_mass(&l).1;
    let m = &mut s.build.model;
    for (name, seg, p) in [
        ("hand_load", 6, load),
        ("elbow_centre", 5, DVec3::ZERO),
        ("shoulder_centre", 4, DVec3::ZERO),
        ("wrist_centre", 7, DVec3::ZERO),
        ("hand_centre", 7, hand_com),
    ] {
        m.nodes.push(Node {
            name: name.into(),
            segment: seg,
            position_m: p,
        });
    }
    m.default_loads.push(NodeLoad {
        node: 0,
        force_n: DVec3::new(0.0, -50.0, 0.0),
        torque_n_m: DVec3::ZERO,
        frame: LoadFrame::Global,
    });
    s.build.comment(
        "nodes/hand_load",
        vec!["Load point of the study: on the radius, 0.15 m distal of the elbow centre along the elbow -> wrist line.".into()],
    );
    Ok(())
}

/// The study's elbow trial at 50 % of the maximum torque.
const DEFAULT_LOAD_PERCENT: f64 = 50.0;
/// The biceps group's mean endurance time at that load (1.53 min), in whole
/// seconds.
const DEFAULT_DURATION_S: f64 = 92.0;

/// The protocol the commands run on the arm when no protocol flags are
/// given: the study's elbow trial, as `Protocol::elbow_isometric` makes it.
fn default_protocol(s: &mut ArmState) -> Result<(), StepError> {
    let p = crate::protocol::Protocol::elbow_isometric(DEFAULT_LOAD_PERCENT, DEFAULT_DURATION_S);
    let (angle_deg, load_percent) = match p.kind {
        crate::protocol::ProtocolKind::Isometric {
            angle_deg,
            load_percent,
        } => (angle_deg, load_percent),
        _ => return Err(err("the elbow trial is not isometric")),
    };
    s.build.model.default_protocol = Some(DefaultProtocol {
        coordinate: p.coordinate,
        node: p.node,
        resist: match p.resist {
            crate::protocol::ResistDirection::Flexion => ResistSide::Flexion,
            crate::protocol::ResistDirection::Extension => ResistSide::Extension,
        },
        angle_deg,
        load_percent,
        supported: p.supported,
        duration_s: p.duration_s,
        trial: None,
    });
    s.build.comment(
        "default_protocol",
        vec![
            "The protocol the commands run on this model when no protocol flags are given: the study's".into(),
            "elbow trial (Protocol::elbow_isometric, 50 % of the maximum torque at 90 deg, the shoulder".into(),
            "supported by the rig, for the biceps group's mean endurance time of 1.53 min).".into(),
        ],
    );
    Ok(())
}

/// Our segment (model index) of a source body and the body's origin in it.
fn map_body(s: &ArmState, body: usize) -> Result<(usize, DVec3), StepError> {
    let mut b = body;
    let target = loop {
        let name = s.src.segments[b].name.as_str();
        if let Some((_, t)) = SEGMENT_OF.iter().find(|(n, _)| *n == name) {
            break *t;
        }
        b = s.src.segments[b].parent.ok_or_else(|| {
            err(format!(
                "body '{}' is not mapped to a segment",
                s.src.segments[body].name
            ))
        })?;
    };
    let k = SEGMENTS.iter().position(|n| *n == target).unwrap_or(0);
    let root = segment(&s.src, SEGMENT_ROOT[k])?;
    Ok((k + 1, offset_to(&s.src, body, root)?))
}

fn map_point(s: &ArmState, body: usize, p: DVec3) -> Result<(usize, DVec3), StepError> {
    let (seg, off) = map_body(s, body)?;
    Ok((seg, off + p))
}

/// The `site` children of a tendon, in order.
fn tendon_sites(s: &ArmState, tendon: &str) -> Result<Vec<String>, StepError> {
    Ok(s.el
        .get("spatial", tendon)?
        .elem
        .children_named("site")
        .filter_map(|e| e.attr("site").map(str::to_string))
        .collect())
}

/// Our arm carrying MyoArm's paths and wrapping surfaces (sites in
/// DROP_SITES left out): the reference for the via points.
fn wrapped_paths(s: &mut ArmState) -> Result<(), StepError> {
    let mut w = s.build.model.clone();
    for (name, _, _) in MUSCLES {
        let tendon = format!("{name}_tendon");
        let src = s
            .src
            .muscles
            .iter()
            .find(|m| m.name == *name)
            .ok_or_else(|| err(format!("MyoArm has no muscle '{name}'")))?
            .clone();
        let sites = tendon_sites(s, &tendon)?;
        if sites.len() != src.path.len() {
            return Err(err(format!(
                "muscle '{name}': {} path points imported from {} sites of tendon '{tendon}'",
                src.path.len(),
                sites.len()
            )));
        }
        let dropped: Vec<usize> = (0..sites.len())
            .filter(|&k| DROP_SITES.iter().any(|(d, _)| *d == sites[k]))
            .collect();
        let mut path = Vec::new();
        for (k, p) in src.path.iter().enumerate() {
            if !dropped.contains(&k) {
                let (seg, q) = map_point(s, p.segment, p.position_m)?;
                path.push(PathPoint::fixed(seg, q));
            }
        }
        let mut wraps = Vec::new();
        for pw in &src.wraps {
            let obj = &s.src.wraps[pw.wrap];
            let (seg, pos) = map_point(s, obj.segment, obj.position_m)?;
            let index = match w.wraps.iter().position(|x| x.name == obj.name) {
                Some(i) => i,
                None => {
                    w.wraps.push(WrapObject {
                        segment: seg,
                        position_m: pos,
                        ..obj.clone()
                    });
                    w.wraps.len() - 1
                }
            };
            let side = match &pw.side {
                None => None,
                Some(sp) => {
                    let (seg, q) = map_point(s, sp.segment, sp.position_m)?;
                    Some(SidePoint {
                        segment: seg,
                        position_m: q,
                    })
                }
            };
            let shift = dropped.iter().filter(|&&d| d <= pw.after_point).count();
            wraps.push(PathWrap {
                after_point: pw.after_point - shift,
                wrap: index,
                side,
            });
        }
        let geoms =
            s.el.get("spatial", &tendon)?
                .elem
                .children_named("geom")
                .filter_map(|e| e.attr("geom").map(str::to_string))
                .collect::<std::collections::BTreeSet<_>>();
        s.info.push(MuscleInfo {
            source: name.to_string(),
            actuator: src.name.clone(),
            wraps: geoms.into_iter().collect(),
            dropped: dropped.iter().map(|&k| sites[k].clone()).collect(),
            f0: src.strength_n,
            ..MuscleInfo::default()
        });
        w.muscles.push(Muscle {
            name: name.to_string(),
            side: Side::Right,
            region: String::new(),
            endurance_joint: None,
            strength_n: src.strength_n,
            fatigue_rate_per_percent: None,
            min_activation: 0.0,
            path,
            wraps,
        });
    }
    s.wrapped = w;
    Ok(())
}

/// Coordinates at the default pose (elbow 90 deg) with `set` applied.
fn pose_q(set: Option<(usize, f64)>) -> Vec<f64> {
    let mut q = vec![0.0; COORDS.len()];
    q[3] = PI / 2.0;
    if let Some((c, v)) = set {
        q[c] = v.to_radians();
    }
    q
}

fn sample_poses() -> Vec<Vec<f64>> {
    let mut out = vec![pose_q(None)];
    for (c, vals) in SAMPLE_VALUES {
        for v in *vals {
            out.push(pose_q(Some((*c, *v))));
        }
    }
    out
}

/// Coordinates a path from segment `first` to `last` crosses.
fn crossed(first: usize, last: usize) -> Vec<usize> {
    let (lo, hi) = (first - 1, last - 1);
    (0..COORDS.len())
        .filter(|&c| lo < COORD_SEGMENT[c] && COORD_SEGMENT[c] <= hi)
        .collect()
}

/// Moment arms of muscle `m` of `model` about `coords` at every sample pose.
fn arms(model: &Model, m: usize, coords: &[usize]) -> Result<Vec<f64>, StepError> {
    let mut out = Vec::new();
    for q in sample_poses() {
        let pose = Pose::new(model, &q)?;
        let r = moment_arms(model, &pose, m);
        out.extend(coords.iter().map(|&c| r[c]));
    }
    Ok(out)
}

/// Moment arms of a straight-line path (segment, point) in the arm.
fn path_arms(
    s: &ArmState,
    path: &[(usize, DVec3)],
    coords: &[usize],
) -> Result<Vec<f64>, StepError> {
    let mut probe = s.build.model.clone();
    probe.muscles = vec![Muscle {
        name: "probe".into(),
        side: Side::Right,
        region: String::new(),
        endurance_joint: None,
        strength_n: 1.0,
        fatigue_rate_per_percent: None,
        min_activation: 0.0,
        path: path.iter().map(|(g, p)| PathPoint::fixed(*g, *p)).collect(),
        wraps: Vec::new(),
    }];
    arms(&probe, 0, coords)
}

fn worst(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Where a tendon wraps at the default pose, the wrap's tangent points
/// become via points fixed to the wrapping body; a wrap's via points are
/// left out where that lowers the worst moment-arm error against the
/// wrapped path over the sample poses by more than VIA_CHOICE_MARGIN_M.
fn via_points(s: &mut ArmState) -> Result<(), StepError> {
    let pose = Pose::new(&s.wrapped, &pose_q(None))?;
    for k in 0..s.wrapped.muscles.len() {
        let m = &s.wrapped.muscles[k];
        let resolved = resolve_path(&s.wrapped, &pose, k);
        let mut full = Vec::new();
        let mut last_point = 0;
        for (i, a) in resolved.anchors.iter().enumerate() {
            match a.point {
                Some(p) => {
                    last_point = p;
                    full.push((a.segment, a.local_m, None));
                }
                // An inside wrap touches the surface at one point: its
                // second tangent anchor repeats the first (to round-off).
                None if resolved.arcs.iter().any(|(start, sol)| {
                    *start + 1 == i && sol.tangent_in.distance(sol.tangent_out) < 1e-9
                }) => {}
                None => {
                    let next = resolved.anchors[i..]
                        .iter()
                        .find_map(|x| x.point)
                        .unwrap_or(m.path.len());
                    let name = m
                        .wraps
                        .iter()
                        .find(|w| w.after_point >= last_point && w.after_point < next)
                        .and_then(|w| s.wrapped.wraps.get(w.wrap))
                        .map(|w| w.name.clone())
                        .ok_or_else(|| {
                            err(format!(
                                "muscle '{}': a tangent point without its wrap",
                                m.name
                            ))
                        })?;
                    full.push((a.segment, a.local_m, Some(name)));
                }
            }
        }
        if let (Some(f), Some(l)) = (full.first(), full.last()) {
            if f.0 > l.0 {
                full.reverse();
            }
        }
        let active: Vec<String> = full
            .iter()
            .filter_map(|x| x.2.clone())
            .collect::<std::collections::BTreeSet<_>>()
            .into_iter()
            .collect();
        let coords = match (full.first(), full.last()) {
            (Some(f), Some(l)) => crossed(f.0, l.0),
            _ => Vec::new(),
        };
        let keep_path = |keep: &[String]| -> Vec<(usize, DVec3)> {
            full.iter()
                .filter(|x| x.2.as_ref().is_none_or(|g| keep.contains(g)))
                .map(|x| (x.0, x.1))
                .collect()
        };
        let (kept, e_all, e_chosen) = if active.is_empty() || coords.is_empty() {
            (active.clone(), 0.0, 0.0)
        } else {
            let reference = arms(&s.wrapped, k, &coords)?;
            let mut scored: Vec<(f64, i64, Vec<String>)> = Vec::new();
            let mut subsets: Vec<Vec<String>> = vec![Vec::new()];
            for g in &active {
                let more: Vec<Vec<String>> = subsets
                    .iter()
                    .map(|x| {
                        let mut y = x.clone();
                        y.push(g.clone());
                        y
                    })
                    .collect();
                subsets.extend(more);
            }
            for sub in subsets {
                let e = worst(&path_arms(s, &keep_path(&sub), &coords)?, &reference);
                scored.push((e, -(sub.len() as i64), sub));
            }
            let e_all = scored
                .iter()
                .find(|x| x.2.len() == active.len())
                .map_or(0.0, |x| x.0);
            scored.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
            let (e_best, _, best) = scored[0].clone();
            if e_best < e_all - VIA_CHOICE_MARGIN_M {
                (best, e_all, e_best)
            } else {
                (active.clone(), e_all, e_all)
            }
        };
        let info = &mut s.info[k];
        info.n_via = full
            .iter()
            .filter(|x| x.2.as_ref().is_some_and(|g| kept.contains(g)))
            .count();
        info.elements = vec![(info.source.clone(), keep_path(&kept))];
        info.active = active;
        info.kept = kept;
        info.err_all = e_all;
        info.err_chosen = e_chosen;
        info.full = full;
    }
    Ok(())
}

/// Origin of our segment `seg` (model index 1..=4) in the thorax frame at
/// zero angles: the girdle is one rigid body with parallel frames.
fn girdle_offset(s: &ArmState, seg: usize) -> Result<DVec3, StepError> {
    match seg {
        1..=3 => body_offset(s, SEGMENT_ROOT[seg - 1], "chest_r"),
        4 => Ok(girdle_offset(s, 3)? + pos_of(s, "scapphant_r")?),
        _ => Err(err(format!(
            "segment {} is not on the shoulder girdle",
            SEGMENTS[seg - 1]
        ))),
    }
}

/// Element path with its origin moved to `origin`: the girdle-side points
/// (thorax, clavicle, scapula) move by the origin offset scaled by their
/// path distance from the first point past the shoulder, so the elements
/// fan out from the common insertion.
fn fan_split(
    s: &ArmState,
    path: &[(usize, DVec3)],
    origin: DVec3,
    factor: f64,
) -> Result<Vec<(usize, DVec3)>, StepError> {
    let d = origin - path[0].1;
    let k = path
        .iter()
        .position(|(g, _)| *g >= 4)
        .filter(|&k| k > 0)
        .ok_or_else(|| err("split muscle has no girdle-side origin"))?;
    let mut pts = Vec::with_capacity(k + 1);
    for (g, p) in &path[..=k] {
        pts.push(girdle_offset(s, *g)? + *p);
    }
    let mut dist = vec![0.0; k + 1];
    for i in (0..k).rev() {
        dist[i] = dist[i + 1] + (pts[i + 1] - pts[i]).length();
    }
    Ok(path
        .iter()
        .enumerate()
        .map(|(i, (g, p))| {
            if i < k {
                let f = if i == 0 {
                    1.0
                } else {
                    factor * dist[i] / dist[0]
                };
                (*g, *p + d * f)
            } else {
                (*g, *p)
            }
        })
        .collect())
}

fn split_origins(
    o: DVec3,
    u: Option<DVec3>,
    d: Option<DVec3>,
    n: usize,
) -> Result<Vec<DVec3>, StepError> {
    let (u, d) = match (u, d) {
        (Some(u), Some(d)) => (u, d),
        (None, Some(d)) => (o * 2.0 - d, d),
        (Some(u), None) => (u, o * 2.0 - u),
        (None, None) => return Err(err("a split needs at least one neighbouring origin")),
    };
    match n {
        2 => Ok(vec![o + (u - o) * 0.25, o + (d - o) * 0.25]),
        3 => Ok(vec![
            o + (u - o) * (1.0 / 3.0),
            o,
            o + (d - o) * (1.0 / 3.0),
        ]),
        _ => Err(err("only splits into 2 or 3 elements are defined")),
    }
}

/// Broad muscles split into elements along the band of the neighbouring
/// parts' origins, girdle-side via points fanned (SPLITS, FAN_FACTORS).
fn splits(s: &mut ArmState) -> Result<(), StepError> {
    let mut made = Vec::with_capacity(s.info.len());
    for info in &s.info {
        let Some(&(_, n, usite, dsite)) = SPLITS.iter().find(|x| x.0 == info.source) else {
            made.push(None);
            continue;
        };
        let name = &info.source;
        let path = &info.elements[0].1;
        let (oseg, o) = path[0];
        let origin_in = |site_name: Option<&str>| -> Result<Option<DVec3>, StepError> {
            let Some(site_name) = site_name else {
                return Ok(None);
            };
            let body = segment(&s.src, &s.el.get("site", site_name)?.body)?;
            let (seg, q) = map_point(s, body, site(s, site_name)?)?;
            Ok(Some(q + (girdle_offset(s, seg)? - girdle_offset(s, oseg)?)))
        };
        let origins = split_origins(o, origin_in(usite)?, origin_in(dsite)?, n)?;
        let coords = crossed(path[0].0, path[path.len() - 1].0);
        let reference = path_arms(s, path, &coords)?;
        let mut fan = 0.0;
        'factors: for f in FAN_FACTORS {
            for o in &origins {
                let e = worst(
                    &path_arms(s, &fan_split(s, path, *o, f)?, &coords)?,
                    &reference,
                );
                if e > FAN_TOLERANCE_M {
                    continue 'factors;
                }
            }
            fan = f;
            break;
        }
        let mut elements = Vec::new();
        for (i, o) in origins.iter().enumerate() {
            elements.push((format!("{name}_{}", i + 1), fan_split(s, path, *o, fan)?));
        }
        made.push(Some((fan, elements)));
    }
    for (info, m) in s.info.iter_mut().zip(made) {
        if let Some((fan, elements)) = m {
            info.fan = Some(fan);
            info.elements = elements;
        }
    }
    Ok(())
}

/// F0 = MyoArm's peak force; a `general` actuator whose gain vector is a
/// verbatim copy of another's (a slip in the source: MyoArm keeps gain ==
/// bias for every other muscle) takes its own biasprm[2]. Regions and
/// endurance joints from MUSCLES.
fn strengths_and_regions(s: &mut ArmState) -> Result<(), StepError> {
    let generals: Vec<(String, Vec<f64>, Vec<f64>)> =
        s.el.all("general")
            .map(|e| {
                let num = |a: &str| super::source::numbers_of(e, a, &[]).map_err(err);
                Ok((
                    e.attr("name").unwrap_or("").to_string(),
                    num("gainprm")?,
                    num("biasprm")?,
                ))
            })
            .collect::<Result<_, StepError>>()?;
    for (k, (name, region, joint)) in MUSCLES.iter().enumerate() {
        let info = &mut s.info[k];
        if let Some((_, gain, bias)) = generals.iter().find(|g| g.0 == info.actuator) {
            if gain != bias {
                if let Some(twin) = generals
                    .iter()
                    .find(|g| g.0 != info.actuator && g.1 == *gain)
                {
                    info.f0 = bias
                        .get(2)
                        .copied()
                        .ok_or_else(|| err(format!("muscle '{name}': biasprm has no F0")))?;
                    info.note = Some(format!("gainprm copies {}'s; F0 from biasprm[2]", twin.0));
                }
            }
        }
        let n = info.elements.len() as f64;
        for (ename, path) in &info.elements {
            s.build.model.muscles.push(Muscle {
                name: ename.clone(),
                side: Side::Right,
                region: region.to_string(),
                endurance_joint: Some(joint.to_string()),
                strength_n: round_to(info.f0 / n, 3),
                fatigue_rate_per_percent: None,
                min_activation: 0.0,
                path: path.iter().map(|(g, p)| PathPoint::fixed(*g, *p)).collect(),
                wraps: Vec::new(),
            });
        }
    }
    Ok(())
}

fn r9(v: f64) -> f64 {
    round_to(v, 9)
}

fn r9v(v: DVec3) -> DVec3 {
    DVec3::new(r9(v.x), r9(v.y), r9(v.z))
}

/// Every number as the file states it: rounded to 1e-9.
fn round_numbers(s: &mut ArmState) -> Result<(), StepError> {
    let m = &mut s.build.model;
    for seg in m.segments.iter_mut().skip(1) {
        seg.joint.position_in_parent_m = r9v(seg.joint.position_in_parent_m);
        for (_, a) in seg.joint.axes.iter_mut() {
            *a = r9v(*a);
        }
        seg.mass_kg = r9(seg.mass_kg);
        seg.com_m = r9v(seg.com_m);
        let i = seg.inertia_kg_m2;
        let (xx, yy, zz, xy, xz, yz) = (
            r9(i.x_axis.x),
            r9(i.y_axis.y),
            r9(i.z_axis.z),
            r9(i.y_axis.x),
            r9(i.z_axis.x),
            r9(i.z_axis.y),
        );
        seg.inertia_kg_m2 = DMat3::from_cols(
            DVec3::new(xx, xy, xz),
            DVec3::new(xy, yy, yz),
            DVec3::new(xz, yz, zz),
        );
        seg.length_m = r9(seg.length_m);
        if let Some(v) = seg.visual.as_mut() {
            v.start_m = v.start_m.map(r9v);
            v.end_m = v.end_m.map(r9v);
            v.radius_m = v.radius_m.map(r9);
        }
    }
    for n in m.nodes.iter_mut() {
        n.position_m = r9v(n.position_m);
    }
    for mu in m.muscles.iter_mut() {
        mu.strength_n = r9(mu.strength_n);
        for p in mu.path.iter_mut() {
            p.position_m = r9v(p.position_m);
        }
    }
    Ok(())
}

/// The MyoSuite bone meshes each segment draws, placed by
/// `import::mesh_placement` on the model as the file holds it (written and
/// read back, so the placements see the file's rounded numbers), with the
/// numbers the file keeps.
fn mesh_visuals(s: &mut ArmState) -> Result<(), StepError> {
    let text = model_to_toml(&s.build.model, &WriteOptions::default());
    let filed = parse_model(&text, "arm.toml")?;
    let sources = import_myosuite_sources(&s.build.data.join("mjcf"), ARM_MESH_MAP)?;
    let refs: Vec<&Model> = sources.iter().collect();
    let placements =
        segment_mesh_visuals(&filed, &refs, ARM_MESH_MAP).map_err(|e| err(e.to_string()))?;
    for (name, visuals) in placements {
        let k = s
            .build
            .model
            .segment_index(&name)
            .ok_or_else(|| err(format!("no segment '{name}' for its meshes")))?;
        s.build.model.segments[k].more_visuals = visuals.iter().map(file_visual).collect();
    }
    Ok(())
}

fn header(s: &mut ArmState) -> Result<(), StepError> {
    let n = s.build.model.muscles.len();
    let m = &mut s.build.model;
    m.name = "arm".into();
    m.description = format!(
        "Right arm (MoBL/MyoArm): 7 DOF (glenohumeral 3, elbow, pronation, wrist 2), {n} muscle elements, shoulder girdle fixed to the thorax."
    );
    m.sources = SOURCES.iter().map(|x| x.to_string()).collect();
    m.license = Some(LICENSE.into());
    s.build.header = HEADER
        .iter()
        .map(|l| {
            l.replace("{margin}", &format!("{:.0}", 1000.0 * VIA_CHOICE_MARGIN_M))
                .replace("{fan}", &format!("{:.0}", 1000.0 * FAN_TOLERANCE_M))
        })
        .collect();
    let infos = s.info.clone();
    for info in &infos {
        let desc = DESCRIPTIONS
            .iter()
            .find(|d| d.0 == info.source)
            .map_or("", |d| d.1);
        for (ename, _) in &info.elements {
            let mut c = vec![format!("{ename}: {desc} (MyoArm {}).", info.actuator)];
            if !info.wraps.is_empty() {
                let mut line = format!("  MyoArm wraps: {}", info.wraps.join(", "));
                if info.active.is_empty() {
                    line.push_str("; none active at the default pose, no via points");
                } else {
                    line.push_str(&format!(
                        "; active at the default pose: {}",
                        info.active.join(", ")
                    ));
                    let kept = if info.kept.is_empty() {
                        "none".to_string()
                    } else {
                        info.kept.join(", ")
                    };
                    line.push_str(&format!(
                        "; via points kept: {kept} ({} point(s))",
                        info.n_via
                    ));
                }
                c.push(line);
                if !info.active.is_empty() {
                    let mut line = format!(
                        "  worst moment-arm error vs MyoArm over the sample poses: {:.1} mm",
                        1000.0 * info.err_chosen
                    );
                    if info.kept != info.active {
                        line.push_str(&format!(
                            " (all via points: {:.1} mm)",
                            1000.0 * info.err_all
                        ));
                    }
                    c.push(line);
                }
            }
            for d in &info.dropped {
                let why = DROP_SITES.iter().find(|x| x.0 == d).map_or("", |x| x.1);
                c.push(format!("  site {d} left out: {why}"));
            }
            if let (Some(fan), Some(split)) = (info.fan, SPLITS.iter().find(|x| x.0 == info.source))
            {
                c.push(format!(
                    "  element {} of {}: origin spread along the neighbouring parts' origins, girdle-side via points fanned by {fan:?} of it (see header)",
                    ename.chars().last().unwrap_or('?'),
                    split.1
                ));
            }
            if let Some(note) = &info.note {
                c.push(format!("  {note}"));
            }
            s.build.comment(format!("muscles/{ename}"), c);
        }
    }
    Ok(())
}

fn write(s: &mut ArmState) -> Result<(), StepError> {
    s.build.write()
}

/// The file header; `{margin}` and `{fan}` are the choice margins in mm.
const HEADER: &[&str] = &[
    "Right upper-extremity model: thorax, shoulder girdle, humerus, ulna, radius, hand.",
    "GENERATED by `myofatigue model build-builtin --data ../shared/data --out assets/models` (recipe src/import/recipe/arm.rs) from ../shared/data/mjcf (MyoArm, MyoTorso); do not edit by hand.",
    "",
    "Licence and attribution (Apache License 2.0):",
    "  Derived from MyoArm (MyoSuite, myo-sim 0.2.3, Apache License 2.0), Copyright 2025 Vikash Kumar,",
    "  Vittorio Caggiano; thorax data from MyoTorso (myo-sim 0.2.3, Apache License 2.0), Copyright 2024",
    "  R. Walia, M. Billot, K. Garzon-Aguirre, S. Subramanian, H. Wang, M. I. Refai, G. Durandau, V. Kumar,",
    "  V. Caggiano, modified by the MuscleMimic team. MyoArm is derived from the MoBL upper-extremity",
    "  OpenSim model (Holzbaur, Murray, Delp 2005, Ann Biomed Eng 33:829-840) and the MyoHand model.",
    "  Licensed under the Apache License, Version 2.0; you may not use this file except in compliance",
    "  with the License. You may obtain a copy at http://www.apache.org/licenses/LICENSE-2.0 . Unless",
    "  required by applicable law or agreed to in writing, software distributed under the License is",
    "  distributed on an \"AS IS\" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or",
    "  implied. See the License for the specific language governing permissions and limitations.",
    "",
    "Changes made to the source model (this file is a modified version of MyoArm):",
    "  1. Format: converted to the myofatigue model format; angles in degrees, straight-line muscles.",
    "  2. Shoulder girdle: clavicle and scapula are welded to the thorax at MoBL's neutral posture (every",
    "     sternoclavicular and acromioclavicular angle 0, their value at zero humeral elevation). The",
    "     scapulohumeral rhythm (MoBL couples the girdle to shoulder_elv) is NOT modelled.",
    "  3. Glenohumeral joint: MoBL's plane-of-elevation / elevation / axial-rotation chain is replaced by a",
    "     spherical joint with intrinsic rotations flexion -> abduction -> internal rotation about MoBL's",
    "     axes (rotation axis = MoBL shoulder_rot axis, abduction axis = MoBL shoulder_elv axis, flexion",
    "     axis = their cross product). Abduction alone equals MoBL elevation in plane 0, flexion alone",
    "     equals MoBL elevation in plane 90 deg. The sequence is singular at abduction +-90 deg.",
    "  4. Hand: the lunate and every carpal, metacarpal and phalanx are merged (fingers at 0). Hand mass,",
    "     centre of mass and inertia are de Leva's (1996) male values (MyoArm's hand masses are nominal).",
    "  5. Muscle paths: MyoArm tendon sites. Wrapping surfaces are replaced by via points: where a tendon",
    "     wraps at the default pose (elbow 90 deg, everything else 0), the wrap's tangent points (one point",
    "     for MyoArm's 'inside' torus-like wraps) become via points fixed to the wrapping body. This keeps",
    "     lengths and moment arms exact at the default pose; away from it, wraps that engage or release",
    "     are not followed. Where leaving a wrap's via points out lowers the worst moment-arm error",
    "     against MyoArm's wrapped path over a set of sample poses (elbow 30-120 deg, shoulder flexion",
    "     -30..90, abduction 30/60, rotation +-45, pronation +-60, wrist +-30 / -15..8 deg) by more than",
    "     {margin} mm, they are left out (SUBSC, BIClong at the shoulder, ANC). Each muscle's comment",
    "     lists its wraps, the via points kept and that worst error.",
    "  6. Broad muscles split into elements (DELT1-3, PECM1: 2 each; INFSP, SUBSC: 3 each): the origin is",
    "     spread along the band through the neighbouring parts' MyoArm origins (see the recipe's SPLITS),",
    "     F0 divided equally. The girdle-side via points follow the origin shift, scaled by their path",
    "     distance from the shoulder and by a fan factor (1, 1/2, 1/4, 1/8 or 0), the widest that keeps",
    "     every element's moment arms within {fan} mm of the whole muscle's at the sample poses.",
    "  6b. TRIlong: MyoArm site TRIlong-P1b is left out (reason at the muscle).",
    "  7. Omitted: finger and thumb muscles, intrinsic hand muscles, glenohumeral ligaments.",
    "  The wrapping geometry used for the via points follows MuJoCo 3.x (MyoArm names MuJoCo 3.2.4):",
    "  src/model/wrap.rs, which tests/import_mujoco_reference.rs compares with MuJoCo's own tendon",
    "  lengths and moment arms.",
    "  8. Strength: F0 = MyoArm peak force (general actuators: gainprm[2]; muscle actuators: force).",
    "     SUPSP's gainprm is a verbatim copy of SUP's (a slip in the source); its biasprm[2] is used.",
    "",
    "Frames: world = MoBL thorax frame: x anterior, y up, z to the right; gravity -y. Every segment",
    "frame is parallel to the thorax when all angles are 0 (upper arm hanging, elbow extended, forearm",
    "neutral: thumb forward). Segment origins are the joint centres of MyoArm.",
    "Wrist deviation in MyoArm spans 10 deg ulnar to 25 deg radial (its joint range about +z with the",
    "thumb at +x); we keep that range with ulnar deviation positive.",
];
