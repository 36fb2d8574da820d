//! The recipe of the built-in `trunk` (assets/models/trunk.toml): MyoTorso,
//! imported by the MJCF importer, with the shoulder girdle and arms of the
//! built-in arm, curated step by step (see [`STEPS`]): pelvis fixed, lumbar
//! rhythm re-parametrised by the thorax's total angles, thorax with head and
//! neck lumped, girdle and arms on both sides (the left mirrored), wrapping
//! surfaces replaced by via points at the upright pose, the transversus
//! abdominis as an intra-abdominal-pressure equivalent, the girdle muscles
//! of Seth et al. (2019), bone meshes, numbers rounded to 1e-9, written.

use super::source::{numbers_of, ordered, segment, stl_vertices, Elements};
use super::{empty_model, err, round_to, run_steps, unit, Build, RecipeError, Step, StepError};
use crate::import::mesh_placement::{
    import_myosuite_sources, segment_mesh_visuals, MYOARM, MYOTORSO, TRUNK_MESH_MAP,
};
use crate::model::path::resolve_path;
use crate::model::*;
use glam::{DMat3, DQuat, DVec3};
use std::f64::consts::PI;
use std::path::Path;

/// The steps, in order.
pub const STEPS: &[Step<TrunkState>] = &[
    Step {
        name: "import MyoTorso and MyoArm, read the arm model",
        run: import,
    },
    Step {
        name: "lumbar rhythm",
        run: rhythm,
    },
    Step {
        name: "mesh landmarks",
        run: landmarks,
    },
    Step {
        name: "coordinates",
        run: coordinates,
    },
    Step {
        name: "segments: pelvis, lumbar spine, abdomen, thorax",
        run: torso_segments,
    },
    Step {
        name: "segments: girdle and arms, left mirrored",
        run: girdle_segments,
    },
    Step {
        name: "nodes and default load",
        run: nodes,
    },
    Step {
        name: "MyoTorso muscles with via points",
        run: torso_muscles,
    },
    Step {
        name: "via points against the wrapped paths",
        run: wrap_errors,
    },
    Step {
        name: "transversus abdominis (IAP equivalent)",
        run: transversus,
    },
    Step {
        name: "girdle muscles",
        run: girdle_muscles,
    },
    Step {
        name: "mirror the muscles",
        run: mirror_muscles,
    },
    Step {
        name: "bone meshes",
        run: meshes,
    },
    Step {
        name: "default protocol",
        run: default_protocol,
    },
    Step {
        name: "round to 1e-9",
        run: round_numbers,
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
pub struct TrunkState {
    pub build: Build,
    /// MyoTorso as the importer reads it (with the mesh map's frame nodes).
    torso: Model,
    /// MyoTorso's kinematics for the tendon paths: the root frame is the
    /// sacrum frame (our world) and every coupling is lifted, so that a
    /// pose sets each hinge on its own (`Rhythm::q_of` follows the rhythm).
    kin: Model,
    /// MyoArm on MyoTorso's `chest_r` (the mesh map's second source).
    myoarm: Model,
    /// The built-in arm, whose girdle, arm segments and muscles the trunk takes.
    arm: Model,
    /// MyoTorso's elements by name (bodies, geoms, meshes, joints).
    el: Elements,
    /// MyoArm's elements by name (the girdle joints).
    arm_el: Elements,
    rhythm: Rhythm,
    marks: Landmarks,
    /// Right-side muscles, in file order (each written with its mirror).
    right: Vec<TrunkMuscle>,
    /// Worst via-point errors over the wrapped muscles.
    summary: WrapErrors,
    iap: Iap,
}

/// MyoTorso's lumbar rhythm: every coupled joint as a polynomial of its
/// driver, and the sums of the linear coefficients per driver (the driver
/// itself counts 1).
#[derive(Debug, Clone, Default)]
struct Rhythm {
    /// Source coordinates of flex_extension, lat_bending, axial_rotation.
    drivers: [usize; 3],
    /// (follower, driver, polynomial) in the source's coordinates.
    couplings: Vec<(usize, usize, Vec<f64>)>,
    sums: [f64; 3],
}

impl Rhythm {
    /// MyoTorso joint values for our total trunk angles (rad): flexion
    /// positive (MyoTorso's flex_extension is positive in extension), right
    /// lateral bending positive, axial rotation to the left positive.
    fn q_of(&self, n: usize, flexion: f64, lateral: f64, rotation: f64) -> Vec<f64> {
        let mut q = vec![0.0; n];
        q[self.drivers[0]] = -flexion / self.sums[0];
        q[self.drivers[1]] = lateral / self.sums[1];
        q[self.drivers[2]] = rotation / self.sums[2];
        for (f, d, c) in &self.couplings {
            let x = q[*d];
            q[*f] = c
                .iter()
                .enumerate()
                .map(|(k, ck)| ck * x.powi(k as i32))
                .sum();
        }
        q
    }
}

/// Points taken from the bone meshes and the frames (thorax frame unless
/// said otherwise).
#[derive(Debug, Clone, Default)]
struct Landmarks {
    /// MyoTorso's torso frame origin in our thorax frame is minus this.
    thorax_origin_in_torso: DVec3,
    /// Thoracic spinous tips by level (1..=12), on the midline.
    tips: Vec<(usize, DVec3)>,
    /// MoBL thorax origin (MyoTorso `chest_r`).
    chest_in_thorax: DVec3,
    /// Vertebral body centres of lumbar5..lumbar1, body frames.
    vertebra_centres: Vec<DVec3>,
    /// Ribcage mesh: top, bottom, half width, centre x.
    ribcage: (f64, f64, f64, f64),
    /// The T12 mesh's position.
    t12: DVec3,
    /// L3 spinous tip (lumbar3 frame).
    l3_tip: DVec3,
}

/// A right-side muscle element as the file states it, with what its
/// comment says.
#[derive(Debug, Clone, Default)]
struct TrunkMuscle {
    name: String,
    /// MyoTorso actuator (without side) or the source part's name.
    base: String,
    region: String,
    joint: String,
    f0: f64,
    desc: String,
    /// Our segment name and point.
    path: Vec<(String, DVec3)>,
    /// MyoTorso's own element (the comment names it).
    from_torso: bool,
    /// MyoTorso wraps of the tendon.
    wraps: Vec<String>,
    /// Via points kept: (wrap, "wrap" or "inside").
    vias: Vec<(String, &'static str)>,
    /// The source muscle whose wrapped path the errors are measured on.
    tendon_muscle: Option<usize>,
    errors: Option<WrapErrors>,
    ellipsoid_depth: Option<f64>,
}

/// Worst length and moment-arm differences (m) between a via-point path and
/// the wrapped path: at 12.5 deg flexion, over 5..25 deg flexion and over
/// WIDE_POSES; each (length, moment arm about a lumbar joint, moment arm
/// about trunk flexion along the rhythm).
#[derive(Debug, Clone, Copy, Default)]
struct WrapErrors {
    at: [f64; 3],
    range: [f64; 3],
    wide: [f64; 3],
}

/// The intra-abdominal-pressure geometry (see the header, change 10).
#[derive(Debug, Clone, Default)]
struct Iap {
    wall_x: f64,
    a: f64,
    b: Vec<f64>,
    area: Vec<f64>,
    h: f64,
    radius: f64,
    arms: Vec<f64>,
    f0: f64,
}

// ---------------------------------------------------------------- tables

/// (our joint name, MyoTorso child body, MyoTorso hinges FE, LB, AR).
const LEVELS: [(&str, &str, [&str; 3]); 5] = [
    (
        "L5_S1",
        "lumbar5",
        ["flex_extension", "lat_bending", "axial_rotation"],
    ),
    ("L4_L5", "lumbar4", ["L4_L5_FE", "L4_L5_LB", "L4_L5_AR"]),
    ("L3_L4", "lumbar3", ["L3_L4_FE", "L3_L4_LB", "L3_L4_AR"]),
    ("L2_L3", "lumbar2", ["L2_L3_FE", "L2_L3_LB", "L2_L3_AR"]),
    ("L1_L2", "lumbar1", ["L1_L2_FE", "L1_L2_LB", "L1_L2_AR"]),
];
const DRIVERS: [&str; 3] = [
    "trunk_flexion",
    "trunk_lateral_bending",
    "trunk_axial_rotation",
];
const KINDS: [&str; 3] = ["flexion", "lateral_bending", "axial_rotation"];
/// Our coordinate axes: MyoTorso's hinge axes with flexion-extension
/// reversed so that flexion is positive.
const FE_AXIS: DVec3 = DVec3::new(0.0, 0.0, -1.0);
const LB_AXIS: DVec3 = DVec3::new(1.0, 0.0, 0.0);
const AR_AXIS: DVec3 = DVec3::new(0.0, 1.0, 0.0);

/// Our thorax frame: MyoTorso's torso frame (origin 89 mm below L1, about
/// the L3 level) moved to the top of L1 (the T12/L1 level), so that scaling
/// the thorax stretches it from where it joins the lumbar spine.
const THORAX_JOINT_IN_L1: DVec3 = DVec3::new(0.0, 0.030, 0.0);

/// Points on MyoTorso's sacrum body within this distance of the midline and
/// behind x = SACRUM_X_M lie on the dorsal sacrum; the others on the pelvis.
const SACRUM_HALF_WIDTH_M: f64 = 0.03;
const SACRUM_X_M: f64 = -0.10;
const SACRUM_MASS_KG: f64 = 0.3;

/// MyoTorso's left-side slips (the mirror of the right is used instead).
const MIRROR_SLIPS: &[(&str, &str)] = &[
    (
        "LTpT_T12",
        "every left LTpT_T12 site lies on the right side (z > 0)",
    ),
    (
        "QL_mid_L2-12.1",
        "left sites listed insertion first (the same fibre, reversed)",
    ),
];
/// MyoTorso right-named elements that lie left of the midline.
const SIDE_SLIPS: &[(&str, &str)] = &[(
    "rect_abd",
    "MyoTorso's rect_abd_r lies left of the midline and rect_abd_l right of it; the names are swapped",
)];

/// (name prefix, region, description).
const FAMILIES: &[(&str, &str, &str)] = &[
    ("Ps_", "psoas", "psoas major"),
    ("rect_abd", "abdomen", "rectus abdominis"),
    (
        "IL_L",
        "lower_back",
        "iliocostalis lumborum pars lumborum (lumbar part of the erector spinae)",
    ),
    (
        "IL_R",
        "lower_back",
        "iliocostalis lumborum pars thoracis (thoracic part of the erector spinae, pelvis to rib)",
    ),
    (
        "LTpT_",
        "lower_back",
        "longissimus thoracis pars thoracis (thoracic part of the erector spinae)",
    ),
    (
        "LTpL_",
        "lower_back",
        "longissimus thoracis pars lumborum (lumbar part of the erector spinae)",
    ),
    ("QL_", "quadratus_lumborum", "quadratus lumborum"),
    ("MF_", "lower_back", "lumbar multifidus"),
    ("EO", "abdomen", "obliquus externus abdominis"),
    ("IO", "obliquus_internus", "obliquus internus abdominis"),
];

/// Sample poses (total trunk angles, degrees) for the via-point errors.
const STUDY_POSE_DEG: f64 = 12.5;
const WIDE_FLEXION_DEG: [f64; 4] = [0.0, 12.5, 25.0, 45.0];
const WIDE_SIDE_DEG: [(f64, f64); 5] = [
    (0.0, 0.0),
    (10.0, 0.0),
    (-10.0, 0.0),
    (0.0, 10.0),
    (0.0, -10.0),
];
/// Central-difference step for moment arms (rad).
const STEP_RAD: f64 = 1e-6;

/// Transversus abdominis regions (Urquhart et al. 2005).
const TRA_PARTS: [&str; 3] = ["upper", "middle", "lower"];
/// 10 kPa (75 mmHg): the higher pressurisation Stokes et al. (2010) analysed.
const IAP_P_MAX_PA: f64 = 10.0e3;
/// Via points 10 mm below and above each joint.
const IAP_VIA_HALF_GAP_M: f64 = 0.01;
/// Morris, Lucas & Bresler (1961), for comparison only.
const DIAPHRAGM_AREA_M2: f64 = 0.0465;

/// The rig's pad: over the T4 spinous process, 15 mm behind the tip.
const PAD_LEVEL: usize = 4;
const PAD_SOFT_TISSUE_M: f64 = 0.015;

/// de Leva (1996) Table 4, males: head and neck mass fraction, segment
/// length (vertex to cervicale) of the stature, radii of gyration
/// (sagittal, longitudinal, transverse).
const DE_LEVA_HEAD_MASS: f64 = 0.0694;
const DE_LEVA_HEAD_LEN_MM: f64 = 242.9;
const DE_LEVA_STATURE_MM: f64 = 1741.0;
const DE_LEVA_HEAD_R: [f64; 3] = [0.362, 0.312, 0.376];
const REFERENCE_MASS_KG: f64 = 75.0;
const REFERENCE_HEIGHT_M: f64 = 1.74;
/// Head COM: half-way up the vertex-cervicale line, 30 mm in front of and
/// 121 mm above the C7 tip (taken 25 mm above the T1 tip).
const HEAD_COM_FROM_T1_TIP_M: DVec3 = DVec3::new(0.030, 0.025 + 0.1215, 0.0);

/// Seth et al. (2019): maximum isometric force (N) and path points (body,
/// point in the MoBL body frame, m) of the muscles that hold the girdle.
const SETH: &[(&str, f64, SethPath)] = &[
    (
        "TrapeziusClavicle_S",
        201.6,
        [
            ("thorax", [-0.062265, 0.120309, 0.002446]),
            ("clavicle", [-0.030106, 0.0249, 0.090973]),
        ],
    ),
    (
        "TrapeziusScapula_S",
        1043.0,
        [
            ("thorax", [-0.07485, 0.045044, -0.003626]),
            ("scapula", [-0.05175, 0.00689, -0.024441]),
        ],
    ),
    (
        "TrapeziusScapula_M",
        470.4,
        [
            ("thorax", [-0.084489, -0.000371, -0.001767]),
            ("scapula", [-0.058246, -0.001957, -0.03632]),
        ],
    ),
    (
        "TrapeziusScapula_I",
        414.4,
        [
            ("thorax", [-0.10162, -0.134571, 0.00115]),
            ("scapula", [-0.07572, -0.00945, -0.073864]),
        ],
    ),
    (
        "Rhomboideus_S",
        200.2,
        [
            ("thorax", [-0.0733, 0.04018, -0.00204]),
            ("scapula", [-0.082669, -0.022911, -0.101734]),
        ],
    ),
    (
        "Rhomboideus_I",
        407.4,
        [
            ("thorax", [-0.09066, -0.00927, -0.00051]),
            ("scapula", [-0.106256, -0.106713, -0.092724]),
        ],
    ),
    (
        "LevatorScapulae",
        280.0,
        [
            ("thorax", [-0.03481, 0.121061, 0.031079]),
            ("scapula", [-0.07801, -0.00808, -0.102883]),
        ],
    ),
    (
        "SerratusAnterior_S",
        387.8,
        [
            ("scapula", [-0.04851, 0.009, -0.08464]),
            ("thorax", [-0.028461, -0.014528, 0.099347]),
        ],
    ),
    (
        "SerratusAnterior_M",
        508.0,
        [
            ("scapula", [-0.103118, -0.083084, -0.098597]),
            ("thorax", [0.016692, -0.076277, 0.114733]),
        ],
    ),
    (
        "SerratusAnterior_I",
        430.0,
        [
            ("scapula", [-0.11355, -0.112207, -0.085518]),
            ("thorax", [-0.000537, -0.170496, 0.148245]),
        ],
    ),
    (
        "PectoralisMinor",
        429.8,
        [
            ("thorax", [0.047729, -0.10401, 0.091178]),
            ("scapula", [0.010875, -0.035041, -0.022941]),
        ],
    ),
];
/// Seth's thorax wrapping ellipsoid (MoBL thorax frame): centre, X-Y-Z body
/// rotation (rad), semi-axes (m).
const SETH_ELLIPSOID: ([f64; 3], [f64; 3], [f64; 3]) = (
    [-0.021999879, -0.146700905, 0.069998363],
    [-0.17, -0.0383972, 0.212232],
    [0.0740668, 0.169952, 0.0704834],
);
/// Seth's scapular landmarks (MoBL scapula frame): trigonum spinae, angulus
/// inferior, angulus acromialis.
const SETH_TS: DVec3 = DVec3::new(-0.092186033, -0.002484038, -0.105886839);
const SETH_AI: DVec3 = DVec3::new(-0.115392863, -0.116437283, -0.091023778);
const SETH_AA: DVec3 = DVec3::new(-0.044806884, 0.003469836, 0.017242822);

/// The arms crossed on the chest (the rig's posture): glenohumeral angles
/// (deg) and the welded elbow's flexion.
const ARM_POSTURE_DEG: [(&str, f64); 3] = [
    ("shoulder_flexion", 30.0),
    ("shoulder_abduction", 0.0),
    ("shoulder_rotation", 45.0),
];
const ELBOW_FLEXION_DEG: f64 = 120.0;
/// MoBL's girdle hinges (our name, MyoArm joint), in MoBL's order.
const CLAVICLE_COORDS: [(&str, &str); 2] = [
    ("clavicle_protraction", "sternoclavicular_r2_r"),
    ("clavicle_elevation", "sternoclavicular_r3_r"),
];
const SCAPULA_COORDS: [(&str, &str); 3] = [
    ("scapula_internal_rotation", "acromioclavicular_r2_r"),
    ("scapula_upward_rotation", "acromioclavicular_r3_r"),
    ("scapula_posterior_tilt", "acromioclavicular_r1_r"),
];
/// Held by the scapulothoracic contact (Seth's joint has no tilt).
const LOCKED_BY_CONTACT: &str = "scapula_posterior_tilt";
/// MoBL's one-sided girdle ranges widened past the neutral posture (deg).
const RANGE_MARGIN_DEG: f64 = 10.0;
/// Trapezius scapular parts: the spinous levels of their two elements.
const TRAP_SCAPULAR_LEVELS: [(&str, [&str; 2]); 3] = [
    ("TrapeziusScapula_S", ["C7", "T1"]),
    ("TrapeziusScapula_M", ["T2", "T3"]),
    ("TrapeziusScapula_I", ["T6", "T10"]),
];
/// C7 spinous tip above the T1 tip (m).
const C7_ABOVE_T1_M: f64 = 0.025;
/// Seth's other girdle muscles: (Seth name, ours, description).
const SETH_OTHERS: [(&str, &str, &str); 7] = [
    ("Rhomboideus_S", "RHOM_min", "rhomboid minor"),
    ("Rhomboideus_I", "RHOM_maj", "rhomboid major"),
    ("LevatorScapulae", "LEV_SCAP", "levator scapulae"),
    (
        "SerratusAnterior_S",
        "SERR_ant_s",
        "serratus anterior, superior part",
    ),
    (
        "SerratusAnterior_M",
        "SERR_ant_m",
        "serratus anterior, middle part",
    ),
    (
        "SerratusAnterior_I",
        "SERR_ant_i",
        "serratus anterior, inferior part",
    ),
    ("PectoralisMinor", "PMIN", "pectoralis minor"),
];
/// The arm's segments, as the trunk's right-side segments, with comments.
const ARM_SEGMENTS: [(&str, &str); 6] = [
    ("clavicle", "clavicle (MyoArm), on the sternoclavicular joint: MoBL's two hinges (protraction about the vertical, elevation about the anterior axis; no rotation about the clavicle's long axis, as in MoBL and Seth et al.)"),
    ("scapula", "scapula (MyoArm), on the acromioclavicular joint: MoBL's three hinges (internal rotation, upward rotation, posterior tilt); visual from the glenoid to the inferior angle"),
    ("humerus", "humerus (MyoArm), on the glenohumeral joint: the arm model's flexion -> abduction -> internal rotation about MoBL's axes; the posture the rig imposes is its default"),
    ("ulna", "ulna (MyoArm) with the forearm's mass, welded to the humerus at the rig posture's elbow flexion"),
    ("radius", "radius (MyoArm), welded at forearm neutral"),
    ("hand", "hand (de Leva's male values, as in the arm model), welded with the wrist straight"),
];

const LICENSE: &str = "Derived from MyoTorso (MyoSuite, PyPI package myo-sim 0.2.3), Copyright 2024 Rohan Walia, Morgane Billot, Kevin Garzon-Aguirre, Swathika Subramanian, Huiyi Wang, Mohamed Irfan Refai, Guillaume Durandau, Vikash Kumar, Vittorio Caggiano, modified by the MuscleMimic team, and MyoArm (myo-sim 0.2.3), Copyright 2025 Vikash Kumar, Vittorio Caggiano. Licensed under the Apache License, Version 2.0 (the \"License\"); you may not use this file except in compliance with the License. You may obtain a copy of the License at http://www.apache.org/licenses/LICENSE-2.0 . Unless required by applicable law or agreed to in writing, software distributed under the License is distributed on an \"AS IS\" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied. See the License for the specific language governing permissions and limitations under the License. MyoTorso is derived from the constrained lumbar spine model (SimTK project 'lumbarspine'; Christophy et al. 2012, Biomech Model Mechanobiol 11:19-34) as described by Walia et al. (2025, IROS). Changes: converted to the myofatigue model format by the myofatigue recipe src/import/recipe/trunk.rs; pelvis fixed to ground; thorax rigid with head and neck lumped from de Leva (1996); lumbar rhythm re-parametrised by the total trunk angles; wrapping surfaces replaced by via points at the upright pose; left side mirrored from the right; lumped abdomen muscles (ercspn, intobl, extobl) omitted; transversus abdominis added as an intra-abdominal-pressure equivalent extensor; moving shoulder girdle and arms from MyoArm (through the arm model), latissimus origins moved onto the lumbar spine and iliac crest; trapezius, rhomboids, levator scapulae, serratus anterior and pectoralis minor from the thoracoscapular shoulder model of Seth, Dong, Matias and Delp (2019; Creative Commons Attribution 4.0), trapezius split into elements, every path a straight line.";

const SOURCES: &[&str] = &[
    "MyoTorso, MyoSuite myo-sim 0.2.3 (Apache-2.0): body frames, joint axes and ranges, lumbar rhythm (equality constraints), inertial parameters, tendon sites and wrapping surfaces, peak forces; Walia R, Garzon K, Billot M, et al. (2025) MyoBack: a musculoskeletal model of the human back with integrated exoskeleton. IROS 2025",
    "Christophy M, Faruk Senan NA, Lotz JC, O'Reilly OM (2012) A musculoskeletal model for the lumbar spine. Biomech Model Mechanobiol 11:19-34 (the model MyoTorso derives from)",
    "MyoArm, MyoSuite myo-sim 0.2.3 (Apache-2.0), through assets/models/arm.toml: clavicle, scapula, humerus, forearm and hand frames, masses, joints (MoBL sternoclavicular, acromioclavicular and glenohumeral axes and ranges), glenohumeral and latissimus muscle paths and peak forces (MoBL: Holzbaur, Murray, Delp 2005, Ann Biomed Eng 33:829-840)",
    "Seth A, Dong M, Matias R, Delp SL (2019) Muscle contributions to upper-extremity movement and work from a musculoskeletal model of the human shoulder. Front Neurorobot 13:90, doi:10.3389/fnbot.2019.00090 (thoracoscapular shoulder model, parameters from van der Helm and Klein Breteler; model file ThoracoscapularShoulderModel.osim as distributed with OpenSim (opensim-core, Apache-2.0), released by its authors on SimTK under CC BY 4.0): attachment points and maximum isometric forces of trapezius, rhomboids, levator scapulae, serratus anterior and pectoralis minor",
    "de Leva P (1996) Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters. J Biomech 29:1223-1230 (head, neck and arm masses, head centre of mass and radii of gyration)",
    "Daggfeldt K, Thorstensson A (1997) The role of intra-abdominal pressure in spinal unloading. J Biomech 30:1149-1155 (IAP extensor mechanism of transversus abdominis)",
    "Stokes IAF, Gardner-Morse MG, Henry SM (2010) Intra-abdominal pressure and abdominal wall muscular function: spinal unloading mechanism. Clin Biomech 25:859-866 (pressure levels 5 and 10 kPa)",
    "Urquhart DM, Barker PJ, Hodges PW, Story IH, Briggs CA (2005) Regional morphology of the transversus abdominis and obliquus internus and externus abdominis muscles. Clin Biomech 20:233-241 (upper, middle and lower regions of transversus abdominis)",
    "Morris JM, Lucas DB, Bresler B (1961) Role of the trunk in stability of the spine. J Bone Joint Surg Am 43:327-351 (diaphragm area, for comparison)",
];

/// Make the trunk's TOML text from the data folder `data` (holding `mjcf/`).
pub fn build(data: &Path) -> Result<String, RecipeError> {
    let mut state = TrunkState {
        build: Build::new(data, empty_model("trunk")),
        torso: empty_model("trunk"),
        kin: empty_model("trunk"),
        myoarm: empty_model("trunk"),
        arm: empty_model("trunk"),
        el: Elements::default(),
        arm_el: Elements::default(),
        rhythm: Rhythm::default(),
        marks: Landmarks::default(),
        right: Vec::new(),
        summary: WrapErrors::default(),
        iap: Iap::default(),
    };
    run_steps("trunk", STEPS, &mut state)?;
    state.build.into_text("trunk")
}

fn mirror_point(p: DVec3) -> DVec3 {
    DVec3::new(p.x, p.y, -p.z)
}

/// A point's coordinates in the turned left scapula frame (R^T M p, R =
/// Ry(180), M the mirror z -> -z).
fn flip(p: DVec3) -> DVec3 {
    DVec3::new(-p.x, p.y, p.z)
}

/// Rx(a) Ry(b) Rz(c): MuJoCo's default `euler` (intrinsic x, y, z).
fn euler_xyz(e: [f64; 3]) -> DMat3 {
    DMat3::from_rotation_x(e[0]) * DMat3::from_rotation_y(e[1]) * DMat3::from_rotation_z(e[2])
}

fn index(model: &Model, name: &str) -> Result<usize, StepError> {
    model
        .segment_index(name)
        .ok_or_else(|| err(format!("no segment '{name}'")))
}

fn coord(model: &Model, name: &str) -> Result<usize, StepError> {
    model
        .coordinate_index(name)
        .ok_or_else(|| err(format!("no coordinate '{name}'")))
}

// ---------------------------------------------------------------- steps

fn import(s: &mut TrunkState) -> Result<(), StepError> {
    let mjcf = s.build.data.join("mjcf");
    let sources = import_myosuite_sources(&mjcf, TRUNK_MESH_MAP)?;
    let (Some(torso), Some(myoarm)) = (sources.get(MYOTORSO), sources.get(MYOARM)) else {
        return Err(err("the MyoSuite import gave fewer than two models"));
    };
    s.torso = torso.clone();
    s.myoarm = myoarm.clone();
    let mut kin = torso.clone();
    for c in kin.coordinates.iter_mut() {
        c.coupling = None;
    }
    // The sacrum's own orientation maps MyoTorso's OpenSim axes (y up) into
    // MuJoCo's world (z up); our world is the sacrum frame.
    let root = segment(&kin, "sacrum")?;
    kin.segments[root].joint.position_in_parent_m = DVec3::ZERO;
    kin.segments[root].joint.orientation_in_parent = DQuat::IDENTITY;
    s.kin = kin;
    for f in [
        "torso/myotorso_chain.xml",
        "torso/myotorso_assets.xml",
        "torso/myotorso_tendon.xml",
        "torso/myotorso_muscle.xml",
    ] {
        s.el.read(&mjcf.join(f))?;
    }
    s.arm_el.read(&mjcf.join("arm/myoarm_r_chain.xml"))?;
    s.arm = load_builtin("arm")?;
    Ok(())
}

/// The rhythm from the importer's couplings (MyoTorso's joint equalities).
fn rhythm(s: &mut TrunkState) -> Result<(), StepError> {
    let m = &s.torso;
    let drivers = [
        coord(m, "flex_extension")?,
        coord(m, "lat_bending")?,
        coord(m, "axial_rotation")?,
    ];
    let mut r = Rhythm {
        drivers,
        couplings: Vec::new(),
        sums: [1.0; 3],
    };
    for (ci, c) in m.coordinates.iter().enumerate() {
        let Some(k) = &c.coupling else { continue };
        let ScalarFunction::Polynomial(p) = &k.function else {
            return Err(err(format!(
                "{}: only polynomial couplings are handled",
                c.name
            )));
        };
        if c.name.starts_with('L') {
            if p.iter().enumerate().any(|(i, x)| i != 1 && x.abs() > 0.0) {
                return Err(err(format!(
                    "{}: only linear rhythm polynomials are handled",
                    c.name
                )));
            }
            let d = drivers
                .iter()
                .position(|&d| d == k.driver)
                .ok_or_else(|| err(format!("{}: coupled to a joint outside the rhythm", c.name)))?;
            r.sums[d] += p.get(1).copied().unwrap_or(0.0);
        }
        r.couplings.push((ci, k.driver, p.clone()));
    }
    s.rhythm = r;
    Ok(())
}

fn vec3(v: &[f64]) -> Result<DVec3, StepError> {
    match v {
        [x, y, z] => Ok(DVec3::new(*x, *y, *z)),
        _ => Err(err(format!("{v:?}: 3 numbers expected"))),
    }
}

fn body_pos(el: &Elements, body: &str) -> Result<DVec3, StepError> {
    el.vec3("body", body, "pos", [0.0; 3])
}

/// The mesh file of MyoTorso geom `geom` and its vertices in the body frame.
fn mesh_points(s: &TrunkState, geom: &str) -> Result<(String, Vec<DVec3>), StepError> {
    let g = &s.el.get("geom", geom)?.elem;
    let mesh = g
        .attr("mesh")
        .ok_or_else(|| err(format!("geom '{geom}' has no mesh")))?;
    let file =
        s.el.get("mesh", mesh)?
            .elem
            .attr("file")
            .ok_or_else(|| err(format!("mesh '{mesh}' has no file")))?
            .to_string();
    let num = |a: &str, d: &[f64]| numbers_of(g, a, d).map_err(err);
    let pos = num("pos", &[0.0; 3])?;
    let quat = num("quat", &[])?;
    let euler = num("euler", &[])?;
    let rot = match (quat.as_slice(), euler.as_slice()) {
        ([w, x, y, z], _) => DMat3::from_quat(DQuat::from_xyzw(*x, *y, *z, *w).normalize()),
        (_, [a, b, c]) => euler_xyz([*a, *b, *c]),
        _ => DMat3::IDENTITY,
    };
    let pos = vec3(&pos)?;
    let pts = stl_vertices(&s.build.data.join("mjcf").join(&file))?
        .into_iter()
        .map(|p| pos + rot * p)
        .collect();
    let name = file.rsplit('/').next().unwrap_or(&file).to_string();
    Ok((name, pts))
}

/// The vertex with the smallest x (the tip of a spinous process), first
/// found on ties, put on the midline.
fn posterior_tip(pts: &[DVec3]) -> Result<DVec3, StepError> {
    let mut tip: Option<DVec3> = None;
    for p in pts {
        if tip.is_none_or(|t| p.x < t.x) {
            tip = Some(*p);
        }
    }
    let t = tip.ok_or_else(|| err("an empty mesh"))?;
    Ok(DVec3::new(t.x, t.y, 0.0))
}

/// MyoTorso's torso geoms: torso_geom_1.. (vertebrae T12..T1, ribcage).
const TORSO_GEOMS: usize = 13;

fn landmarks(s: &mut TrunkState) -> Result<(), StepError> {
    let origin = THORAX_JOINT_IN_L1 - body_pos(&s.el, "torso")?;
    let mut m = Landmarks {
        thorax_origin_in_torso: origin,
        ..Landmarks::default()
    };
    for k in 1..=TORSO_GEOMS {
        let geom = format!("torso_geom_{k}");
        let (file, pts) = mesh_points(s, &geom)?;
        if let Some(rest) = file.strip_prefix("thoracic") {
            let level: usize = rest
                .split('_')
                .next()
                .and_then(|l| l.parse().ok())
                .ok_or_else(|| err(format!("mesh '{file}': no thoracic level")))?;
            m.tips.push((level, posterior_tip(&pts)? - origin));
            if level == 12 {
                let g = &s.el.get("geom", &geom)?.elem;
                m.t12 = vec3(&numbers_of(g, "pos", &[0.0; 3]).map_err(err)?)? - origin;
            }
        }
        if file == "thorax.stl" {
            let pts: Vec<DVec3> = pts.iter().map(|p| *p - origin).collect();
            let fold = |f: fn(f64, f64) -> f64, init: f64, g: fn(&DVec3) -> f64| {
                pts.iter().map(g).fold(init, f)
            };
            let top = fold(f64::max, f64::NEG_INFINITY, |p| p.y);
            let bottom = fold(f64::min, f64::INFINITY, |p| p.y);
            let half = fold(f64::max, f64::NEG_INFINITY, |p| p.z.abs());
            let xmin = fold(f64::min, f64::INFINITY, |p| p.x);
            let xmax = fold(f64::max, f64::NEG_INFINITY, |p| p.x);
            m.ribcage = (top, bottom, half, 0.5 * (xmin + xmax));
        }
    }
    let chest = |b: &str| -> Result<DMat3, StepError> {
        let e = vec3(&s.el.numbers("body", b, "euler", &[0.0; 3])?)?;
        Ok(euler_xyz(e.to_array()))
    };
    let rot = chest("Arm_attachment")? * chest("chest_r")?;
    if !rot.abs_diff_eq(DMat3::IDENTITY, 1e-9) {
        return Err(err("chest_r is not parallel to the torso frame"));
    }
    let chest_in_torso = body_pos(&s.el, "Arm_attachment")? + body_pos(&s.el, "chest_r")?;
    m.chest_in_thorax = chest_in_torso - origin;
    for (_, body, _) in LEVELS {
        let (_, pts) = mesh_points(s, &format!("{body}_geom_1"))?;
        let xmax = pts.iter().map(|p| p.x).fold(f64::NEG_INFINITY, f64::max);
        let front: Vec<&DVec3> = pts.iter().filter(|p| p.x > xmax - 0.035).collect();
        let lo = front.iter().fold(DVec3::INFINITY, |a, p| a.min(**p));
        let hi = front.iter().fold(DVec3::NEG_INFINITY, |a, p| a.max(**p));
        m.vertebra_centres.push(0.5 * (lo + hi));
    }
    let (_, pts) = mesh_points(s, "lumbar3_geom_1")?;
    m.l3_tip = posterior_tip(&pts)?;
    if m.tips.len() != 12 {
        return Err(err(
            "MyoTorso's torso should hold the twelve thoracic vertebrae",
        ));
    }
    s.marks = m;
    Ok(())
}

impl Landmarks {
    fn tip(&self, level: usize) -> Result<DVec3, StepError> {
        self.tips
            .iter()
            .find(|(l, _)| *l == level)
            .map(|(_, p)| *p)
            .ok_or_else(|| err(format!("no T{level} spinous tip")))
    }

    fn c7(&self) -> Result<DVec3, StepError> {
        Ok(self.tip(1)? + DVec3::new(0.0, C7_ABOVE_T1_M, 0.0))
    }
}

/// Radians that the writer turns back into exactly `deg` degrees (the
/// nearest radians may come back one unit in the last place off).
fn rad_of(deg: f64) -> f64 {
    let r = deg.to_radians();
    [r, r.next_up(), r.next_down()]
        .into_iter()
        .find(|x| x.to_degrees() == deg)
        .unwrap_or(r)
}

fn deg(rad: f64) -> f64 {
    rad * (180.0 / PI)
}

#[allow(clippy::too_many_arguments)]
fn push_coordinate(
    b: &mut Build,
    name: &str,
    default_deg: f64,
    range_deg: (f64, f64),
    locked: bool,
    coupling: Option<(usize, Vec<f64>)>,
    comment: Vec<String>,
) {
    b.model.coordinates.push(Coordinate {
        name: name.into(),
        kind: CoordinateKind::Rotational,
        default_rad: rad_of(default_deg),
        range_rad: Some((rad_of(range_deg.0), rad_of(range_deg.1))),
        locked,
        coupling: coupling.map(|(d, c)| Coupling::polynomial(d, c)),
        segment: 0,
    });
    b.comment(format!("coordinates/{name}"), comment);
}

/// The unit axis and the range (deg, sorted) of MyoArm's girdle hinge `mobl`.
fn girdle_hinge(s: &TrunkState, mobl: &str) -> Result<(DVec3, (f64, f64)), StepError> {
    let axis = unit(s.arm_el.vec3("joint", mobl, "axis", [0.0, 0.0, 1.0])?);
    let r = s.arm_el.numbers("joint", mobl, "range", &[])?;
    if r.len() != 2 {
        return Err(err(format!("MyoArm joint '{mobl}' has no range")));
    }
    let (a, b) = (deg(r[0]), deg(r[1]));
    Ok((axis, (a.min(b), a.max(b))))
}

fn coordinates(s: &mut TrunkState) -> Result<(), StepError> {
    let src = &s.torso;
    let range = |h: &str| -> Result<(f64, f64), StepError> {
        src.coordinates[coord(src, h)?]
            .range_rad
            .ok_or_else(|| err(format!("MyoTorso joint '{h}' has no range")))
    };
    let coef = |h: &str| -> Result<f64, StepError> {
        let c = coord(src, h)?;
        Ok(s.rhythm
            .couplings
            .iter()
            .find(|(f, _, _)| *f == c)
            .and_then(|(_, _, p)| p.get(1).copied())
            .unwrap_or(1.0))
    };
    let sums = s.rhythm.sums;
    let mut rows = Vec::new();
    for (k, dname) in DRIVERS.iter().enumerate() {
        // The largest total angle keeping every level in its range.
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        for (_, _, hinges) in LEVELS {
            let (mut r0, mut r1) = range(hinges[k])?;
            let c = coef(hinges[k])? / sums[k];
            if k == 0 {
                (r0, r1) = (-r1, -r0);
            }
            lo = lo.max(r0 / c);
            hi = hi.min(r1 / c);
        }
        rows.push((
            dname.to_string(),
            (round_to(deg(lo), 2), round_to(deg(hi), 2)),
            true,
            None,
            vec![
                format!(
                    "range: the total {} of the thorax relative to the pelvis",
                    KINDS[k].replace('_', " ")
                ),
                "locked: on the massless trunk_drive frame, nothing to balance".to_string(),
            ],
        ));
    }
    for (lvl, _, hinges) in LEVELS {
        for (k, &h) in hinges.iter().enumerate() {
            let (mut r0, mut r1) = range(h)?;
            if k == 0 {
                (r0, r1) = (-r1, -r0);
            }
            let c = coef(h)?;
            rows.push((
                format!("{lvl}_{}", KINDS[k]),
                (round_to(deg(r0), 3), round_to(deg(r1), 3)),
                false,
                Some((k, vec![0.0, c / sums[k]])),
                vec![format!(
                    "range: MyoTorso {h}; coupling: {c:?} / {:.5}",
                    sums[k]
                )],
            ));
        }
    }
    let abs_r3 = coord(src, "Abs_r3")?;
    let abs_c = s
        .rhythm
        .couplings
        .iter()
        .find(|(f, _, _)| *f == abs_r3)
        .and_then(|(_, _, p)| p.get(1).copied())
        .ok_or_else(|| err("Abs_r3 is not coupled to flex_extension"))?;
    let abs_r = range("Abs_r3")?;
    rows.push((
        "abdomen_flexion".into(),
        (round_to(-deg(abs_r.1), 3), round_to(-deg(abs_r.0), 3)),
        true,
        Some((0, vec![0.0, abs_c / sums[0]])),
        vec![
            format!(
                "range: MyoTorso Abs_r3; coupling: {abs_c:?} / {:.4}",
                sums[0]
            ),
            "locked: carried by the abdominal wall, as MyoTorso's equality constraint does".into(),
        ],
    ));
    for (name, r, locked, coupling, comment) in rows {
        push_coordinate(&mut s.build, &name, 0.0, r, locked, coupling, comment);
    }
    // Girdle hinges and the glenohumeral joint, right then left.
    let arm = &s.arm;
    let hum = index(arm, "humerus")?;
    let mut girdle = Vec::new();
    for (name, mobl) in CLAVICLE_COORDS.iter().chain(SCAPULA_COORDS.iter()) {
        let (_, (lo, hi)) = girdle_hinge(s, mobl)?;
        let note = format!(
            "range: MyoArm {mobl}: {:?}..{:?} deg, widened by {RANGE_MARGIN_DEG:.0} deg past the neutral posture",
            round_to(lo, 3),
            round_to(hi, 3)
        );
        let mut c = vec![note];
        let locked = *name == LOCKED_BY_CONTACT;
        if locked {
            c.push("locked: held by the scapulothoracic contact (Seth et al.'s scapulothoracic joint has no tilt)".into());
        }
        girdle.push((
            name.to_string(),
            0.0,
            (
                round_to(lo.min(-RANGE_MARGIN_DEG), 3),
                round_to(hi.max(RANGE_MARGIN_DEG), 3),
            ),
            locked,
            c,
        ));
    }
    for &(c, _) in &arm.segments[hum].joint.axes {
        let ac = &arm.coordinates[c];
        let default = ARM_POSTURE_DEG
            .iter()
            .find(|(n, _)| *n == ac.name)
            .map(|(_, d)| *d)
            .ok_or_else(|| err(format!("no rig posture for '{}'", ac.name)))?;
        let (lo, hi) = ac
            .range_rad
            .ok_or_else(|| err(format!("the arm's '{}' has no range", ac.name)))?;
        girdle.push((
            ac.name.clone(),
            default,
            (round_to(deg(lo), 3), round_to(deg(hi), 3)),
            false,
            vec![
                "range: the arm model's; default: the rig posture (arms crossed on the chest)"
                    .into(),
            ],
        ));
    }
    for side in ["r", "l"] {
        for (name, default, r, locked, c) in &girdle {
            push_coordinate(
                &mut s.build,
                &format!("{name}_{side}"),
                *default,
                *r,
                *locked,
                None,
                c.clone(),
            );
        }
    }
    Ok(())
}

fn shape(shape: VisualShape, start: DVec3, end: Option<DVec3>, radius: f64) -> Option<Visual> {
    Some(Visual {
        start_m: Some(start),
        end_m: end,
        radius_m: Some(radius),
        ..Visual::shape(shape)
    })
}

/// A joint at `at` turning about our coordinates `coords` (names) with `axes`.
fn joint(
    m: &Model,
    kind: JointKind,
    at: DVec3,
    coords: &[String],
    axes: &[DVec3],
) -> Result<Joint, StepError> {
    let mut a = Vec::with_capacity(coords.len());
    for (c, axis) in coords.iter().zip(axes) {
        a.push((coord(m, c)?, *axis));
    }
    Ok(Joint {
        kind,
        position_in_parent_m: at,
        orientation_in_parent: DQuat::IDENTITY,
        axes: a,
    })
}

/// Mass, centre of mass and inertia of a source segment.
type MassProps = (f64, DVec3, DMat3);

fn mass_of(m: &Model, name: &str) -> Result<MassProps, StepError> {
    let s = &m.segments[index(m, name)?];
    Ok((s.mass_kg, s.com_m, s.inertia_kg_m2))
}

#[allow(clippy::too_many_arguments)]
fn push_segment(
    b: &mut Build,
    name: &str,
    parent: &str,
    joint: Joint,
    mass: MassProps,
    length: f64,
    group: Option<LengthGroup>,
    visual: Option<Visual>,
    comment: Vec<String>,
) -> Result<(), StepError> {
    let parent = match parent {
        "ground" => GROUND,
        p => index(&b.model, p)?,
    };
    b.model.segments.push(Segment {
        name: name.into(),
        parent: Some(parent),
        joint,
        mass_kg: mass.0,
        com_m: mass.1,
        inertia_kg_m2: mass.2,
        length_m: length,
        long_axis: Axis::Y,
        length_group: group,
        visual,
        more_visuals: Vec::new(),
    });
    b.comment(format!("segments/{name}"), comment);
    Ok(())
}

/// Mass, COM and inertia about the COM of rigid parts.
fn combine(parts: &[MassProps]) -> MassProps {
    let mass: f64 = parts.iter().map(|p| p.0).sum();
    let mut com = DVec3::ZERO;
    for k in 0..3 {
        com[k] = parts.iter().map(|p| p.0 * p.1[k]).sum::<f64>();
    }
    com *= 1.0 / mass;
    let mut inertia = DMat3::ZERO;
    for (m, c, i) in parts {
        let d = *c - com;
        let dd = d.dot(d);
        for r in 0..3 {
            for s in 0..3 {
                let v = i.col(s)[r] + m * (if r == s { dd } else { 0.0 } - d[r] * d[s]);
                inertia.col_mut(s)[r] += v;
            }
        }
    }
    (mass, com, inertia)
}

/// MyoTorso's torso with head and neck lumped (thorax frame), and the parts.
fn lumped_thorax(s: &TrunkState) -> Result<(MassProps, [MassProps; 2]), StepError> {
    let (m, c, i) = mass_of(&s.torso, "torso")?;
    let torso = (m, c - s.marks.thorax_origin_in_torso, i);
    let m_head = DE_LEVA_HEAD_MASS * REFERENCE_MASS_KG;
    let len = DE_LEVA_HEAD_LEN_MM / DE_LEVA_STATURE_MM * REFERENCE_HEIGHT_M;
    let r = DE_LEVA_HEAD_R;
    let ih = DMat3::from_diagonal(DVec3::new(
        m_head * (r[0] * len).powi(2),
        m_head * (r[1] * len).powi(2),
        m_head * (r[2] * len).powi(2),
    ));
    let head = (m_head, s.marks.tip(1)? + HEAD_COM_FROM_T1_TIP_M, ih);
    Ok((combine(&[torso, head]), [torso, head]))
}

fn names(v: &[&str]) -> Vec<String> {
    v.iter().map(|x| x.to_string()).collect()
}

fn torso_segments(s: &mut TrunkState) -> Result<(), StepError> {
    let zero = DVec3::ZERO;
    let fixed = |at: DVec3| Joint {
        kind: JointKind::Fixed,
        position_in_parent_m: at,
        orientation_in_parent: DQuat::IDENTITY,
        axes: Vec::new(),
    };
    let (sm, sc, si) = mass_of(&s.torso, "sacrum")?;
    push_segment(
        &mut s.build,
        "pelvis",
        "ground",
        fixed(zero),
        (sm - SACRUM_MASS_KG, sc, si),
        0.2,
        None,
        shape(VisualShape::Pelvis, DVec3::new(-0.04, -0.05, 0.0), None, 0.15),
        vec!["Pelvis = MyoTorso sacrum body (OpenSim pelvis frame), fixed to ground as in the rig. Visual: origin between the hip joints (estimated 40 mm behind and 50 mm below the frame origin), width 0.30 m (iliac-crest attachments at +-0.127 m).".into()],
    )?;
    let l5 = body_pos(&s.el, "lumbar5")?;
    let s1 = DVec3::new(l5.x - 0.005, l5.y - 0.022, 0.0);
    push_segment(
        &mut s.build,
        "sacrum",
        "pelvis",
        fixed(zero),
        (SACRUM_MASS_KG, s1, DMat3::from_diagonal(DVec3::splat(1e-4))),
        0.12,
        None,
        shape(VisualShape::Vertebra, s1, Some(s1 + DVec3::new(0.0, 0.03, 0.0)), 0.024),
        vec!["Sacrum, welded to the pelvis (nominal 0.3 kg taken from the pelvis; both fixed). Visual: the S1 body under L5.".into()],
    )?;
    let l45 = l5 + body_pos(&s.el, "lumbar4")?;
    let j = joint(
        &s.build.model,
        JointKind::Spherical,
        l45,
        &names(&DRIVERS),
        &[FE_AXIS, LB_AXIS, AR_AXIS],
    )?;
    push_segment(
        &mut s.build,
        "trunk_drive",
        "pelvis",
        j,
        (1e-6, zero, DMat3::ZERO),
        0.01,
        None,
        shape(VisualShape::Sphere, zero, None, 0.008),
        vec![
            "Massless frame carrying the three trunk drivers (locked), its centre at the rig's rotation centre: L4/L5".into(),
            "at the upright pose. Nothing is attached to it; the small sphere marks the rig axis.".into(),
            "trunk_drive: the rig axis.".into(),
        ],
    )?;
    let mut parent = "sacrum".to_string();
    for (k, (lvl, body, hinges)) in LEVELS.iter().enumerate() {
        let length = match LEVELS.get(k + 1) {
            Some((_, next, _)) => body_pos(&s.el, next)?.length(),
            None => THORAX_JOINT_IN_L1.y,
        };
        let vc = s.marks.vertebra_centres[k];
        let coords: Vec<String> = KINDS.iter().map(|kind| format!("{lvl}_{kind}")).collect();
        let j = joint(
            &s.build.model,
            JointKind::Spherical,
            body_pos(&s.el, body)?,
            &coords,
            &[FE_AXIS, LB_AXIS, AR_AXIS],
        )?;
        let mut cap = body.to_string();
        cap[..1].make_ascii_uppercase();
        let mass = mass_of(&s.torso, body)?;
        push_segment(
            &mut s.build,
            body,
            &parent,
            j,
            mass,
            length,
            None,
            shape(VisualShape::Vertebra, vc, Some(vc + DVec3::new(0.0, 0.03, 0.0)), 0.022),
            vec![format!(
                "{cap} on the {} joint (MyoTorso {}). Mass: MyoTorso's (the vertebra with its slice of the trunk).",
                lvl.replace('_', "/"),
                hinges.join(", ")
            )],
        )?;
        parent = body.to_string();
    }
    let j = joint(
        &s.build.model,
        JointKind::Revolute,
        body_pos(&s.el, "Abdomen")?,
        &names(&["abdomen_flexion"]),
        &[FE_AXIS],
    )?;
    let mass = mass_of(&s.torso, "Abdomen")?;
    push_segment(
        &mut s.build,
        "abdomen",
        "lumbar5",
        j,
        mass,
        0.1,
        None,
        shape(VisualShape::Sphere, zero, None, 0.004),
        vec!["Abdominal wall (MyoTorso `Abdomen`): attachments of EO1-4 and IO1-3 on the rectus sheath; a small sphere marks its frame.".into()],
    )?;
    let (mass, _) = lumped_thorax(s)?;
    let (top, bottom, half, cx) = s.marks.ribcage;
    let length = round_to(s.marks.chest_in_thorax.y - s.marks.t12.y, 6);
    push_segment(
        &mut s.build,
        "thorax",
        "lumbar1",
        fixed(THORAX_JOINT_IN_L1),
        mass,
        length,
        Some(LengthGroup::Thorax),
        shape(
            VisualShape::Thorax,
            DVec3::new(cx, top, 0.0),
            Some(DVec3::new(cx, bottom, 0.0)),
            half,
        ),
        vec!["Thorax (MyoTorso torso: T12-T1 and ribcage) with head and neck lumped (see header). length_m: from the MoBL thorax origin (MyoTorso chest_r, the arm model's thorax frame) to the T12 vertebra, as in the arm model, so a measured `thorax` length scales both alike. Visual: the ribcage mesh's extent.".into()],
    )?;
    Ok(())
}

/// An axis under the mirror z -> -z (an axial vector: -M a), so that a left
/// coordinate's positive sense mirrors the right one's.
fn mirror_axis(a: DVec3) -> DVec3 {
    DVec3::new(-a.x, -a.y, a.z)
}

/// The mirrored axis in the left scapula's turned frame (R^T (-M a)).
fn turned_axis(a: DVec3) -> DVec3 {
    DVec3::new(a.x, -a.y, -a.z)
}

/// M I M for the diagonal sign matrix M = diag(`m`).
fn signed_inertia(i: DMat3, m: [f64; 3]) -> DMat3 {
    let d = DMat3::from_diagonal(DVec3::from_array(m));
    d * i * d
}

/// Clavicle, scapula, humerus, ulna, radius and hand of the arm model on the
/// thorax, right side, then the left mirrored.
fn girdle_segments(s: &mut TrunkState) -> Result<(), StepError> {
    let arm = s.arm.clone();
    let chest = s.marks.chest_in_thorax;
    let mut right: Vec<Segment> = Vec::new();
    let hinge_axes = |list: &[(&str, &str)]| -> Result<Vec<DVec3>, StepError> {
        list.iter()
            .map(|(_, mobl)| girdle_hinge(s, mobl).map(|h| h.0))
            .collect()
    };
    let clav_axes = hinge_axes(&CLAVICLE_COORDS)?;
    let scap_axes = hinge_axes(&SCAPULA_COORDS)?;
    for (base, _) in ARM_SEGMENTS.iter() {
        let a = &arm.segments[index(&arm, base)?];
        let mut seg = a.clone();
        seg.name = format!("{base}_r");
        seg.length_group = None;
        seg.more_visuals = Vec::new();
        let pos = a.joint.position_in_parent_m;
        let coord_names = |list: &[(&str, &str)]| -> Vec<String> {
            list.iter().map(|(n, _)| format!("{n}_r")).collect()
        };
        seg.joint = match *base {
            "clavicle" => joint(
                &s.build.model,
                JointKind::Universal,
                chest + pos,
                &coord_names(&CLAVICLE_COORDS),
                &clav_axes,
            )?,
            "scapula" => joint(
                &s.build.model,
                JointKind::Spherical,
                pos,
                &coord_names(&SCAPULA_COORDS),
                &scap_axes,
            )?,
            "humerus" => {
                let names: Vec<String> = a
                    .joint
                    .axes
                    .iter()
                    .map(|(c, _)| format!("{}_r", arm.coordinates[*c].name))
                    .collect();
                let axes: Vec<DVec3> = a.joint.axes.iter().map(|(_, x)| *x).collect();
                joint(&s.build.model, JointKind::Spherical, pos, &names, &axes)?
            }
            "ulna" => {
                let axis = a
                    .joint
                    .axes
                    .first()
                    .map(|(_, x)| *x)
                    .ok_or_else(|| err("the arm's ulna has no elbow axis"))?;
                Joint {
                    kind: JointKind::Fixed,
                    position_in_parent_m: pos,
                    orientation_in_parent: DQuat::from_axis_angle(
                        unit(axis),
                        ELBOW_FLEXION_DEG.to_radians(),
                    ),
                    axes: Vec::new(),
                }
            }
            _ => Joint {
                kind: JointKind::Fixed,
                position_in_parent_m: pos,
                orientation_in_parent: DQuat::IDENTITY,
                axes: Vec::new(),
            },
        };
        right.push(seg);
    }
    for side in ["r", "l"] {
        for (k, r) in right.iter().enumerate() {
            let base = ARM_SEGMENTS[k].0;
            let mut seg = r.clone();
            seg.name = format!("{base}_{side}");
            let parent = if k == 0 {
                "thorax".to_string()
            } else {
                format!("{}_{side}", ARM_SEGMENTS[k - 1].0)
            };
            seg.parent = Some(index(&s.build.model, &parent)?);
            let mut comment = format!(
                "{} {}",
                if side == "r" { "Right" } else { "Left" },
                ARM_SEGMENTS[k].1
            );
            if side == "l" {
                comment.push_str(", mirrored.");
                let in_turned_parent = k > 0 && ARM_SEGMENTS[k - 1].0 == "scapula";
                let turned = base == "scapula";
                let j = &mut seg.joint;
                j.position_in_parent_m = if in_turned_parent {
                    flip(j.position_in_parent_m)
                } else {
                    mirror_point(j.position_in_parent_m)
                };
                let q = j.orientation_in_parent;
                if turned || in_turned_parent {
                    if q != DQuat::IDENTITY {
                        return Err(err(format!(
                            "{}: a turned parent and a weld rotation together are not handled",
                            seg.name
                        )));
                    }
                    // 180 deg about y (the left scapula frame is turned so
                    // that its plate points medially; its child turns back).
                    j.orientation_in_parent = DQuat::from_xyzw(0.0, 1.0, 0.0, 0.0);
                } else {
                    j.orientation_in_parent = DQuat::from_xyzw(-q.x, -q.y, q.z, q.w);
                }
                let point = if turned { flip } else { mirror_point };
                let axis = if turned { turned_axis } else { mirror_axis };
                for (c, a) in j.axes.iter_mut() {
                    *a = axis(*a);
                    let name = &s.build.model.coordinates[*c].name;
                    let left = format!("{}_l", &name[..name.len() - 2]);
                    *c = coord(&s.build.model, &left)?;
                }
                seg.com_m = point(seg.com_m);
                seg.inertia_kg_m2 = signed_inertia(
                    seg.inertia_kg_m2,
                    if turned {
                        [-1.0, 1.0, 1.0]
                    } else {
                        [1.0, 1.0, -1.0]
                    },
                );
                if let Some(v) = seg.visual.as_mut() {
                    v.start_m = v.start_m.map(point);
                    v.end_m = v.end_m.map(point);
                }
            } else {
                comment.push('.');
            }
            let name = seg.name.clone();
            s.build.model.segments.push(seg);
            s.build.comment(format!("segments/{name}"), vec![comment]);
        }
    }
    // Each coordinate's segment: the one whose joint turns it.
    let m = &mut s.build.model;
    let owners: Vec<(usize, usize)> = m
        .segments
        .iter()
        .enumerate()
        .flat_map(|(i, g)| g.joint.axes.iter().map(move |(c, _)| (*c, i)))
        .collect();
    for (c, i) in owners {
        m.coordinates[c].segment = i;
    }
    Ok(())
}

/// The rig's pad on the right scapula (scapula frame): the centroid of Seth's
/// landmarks TS, AI, AA, moved out along the triangle's posterior normal.
fn scapula_pad() -> DVec3 {
    let centroid = (SETH_TS + SETH_AI + SETH_AA) * (1.0 / 3.0);
    let mut normal = unit((SETH_AI - SETH_TS).cross(SETH_AA - SETH_TS));
    if normal.x > 0.0 {
        normal = -normal;
    }
    centroid + normal * PAD_SOFT_TISSUE_M
}

fn nodes(s: &mut TrunkState) -> Result<(), StepError> {
    let pad = s.marks.tip(PAD_LEVEL)? + DVec3::new(-PAD_SOFT_TISSUE_M, 0.0, 0.0);
    let pad_r = scapula_pad();
    let l45 = body_pos(&s.el, "lumbar5")? + body_pos(&s.el, "lumbar4")?;
    let mm = format!("{:.0}", PAD_SOFT_TISSUE_M * 1000.0);
    let rows = [
        ("force_pad", "thorax", pad, vec![
            format!("The rig's pad: on the back over the T{PAD_LEVEL} spinous process (the study: at the level of the scapulae;"),
            format!("T4-T6; the MyoArm scapula spans the T1 to T5 spinous tips here), {mm} mm behind the tip (skin and"),
            "subcutaneous tissue). Its height scales with the subject's thorax length.".into(),
        ]),
        ("scapula_pad_r", "scapula_r", pad_r, vec![
            "The rig's pad on the scapulae instead (a protocol's node \"scapula_pad_r+scapula_pad_l\" shares the force".into(),
            "equally): the middle of each scapula's posterior surface (the centroid of Seth et al.'s landmarks trigonum".into(),
            format!("spinae, angulus inferior and angulus acromialis), {mm} mm out along its posterior normal; left mirrored."),
        ]),
        ("scapula_pad_l", "scapula_l", flip(pad_r), vec![]),
        ("rig_centre", "pelvis", l45, vec![
            "The rig's rotation centre: L4/L5 at the upright pose (the trunk_drive joint centre).".into(),
        ]),
    ];
    for (name, seg, p, comment) in rows {
        let segment = index(&s.build.model, seg)?;
        s.build.model.nodes.push(Node {
            name: name.into(),
            segment,
            position_m: p,
        });
        if !comment.is_empty() {
            s.build.comment(format!("nodes/{name}"), comment);
        }
    }
    s.build.model.default_loads.push(NodeLoad {
        node: 0,
        force_n: DVec3::new(100.0, 0.0, 0.0),
        torque_n_m: DVec3::ZERO,
        frame: LoadFrame::Global,
    });
    s.build.comment(
        "default_loads/force_pad",
        vec![
            "Default load (for render colours without a protocol): 100 N forward at the pad."
                .into(),
        ],
    );
    Ok(())
}

/// Our segment and point for a point `p` in MyoTorso body `body`'s frame.
fn body_segment(s: &TrunkState, body: &str, p: DVec3) -> Result<(String, DVec3), StepError> {
    Ok(match body {
        "sacrum" if p.z.abs() <= SACRUM_HALF_WIDTH_M && p.x < SACRUM_X_M => ("sacrum".into(), p),
        "sacrum" => ("pelvis".into(), p),
        b if b.starts_with("lumbar") => (b.to_string(), p),
        "torso" => ("thorax".into(), p - s.marks.thorax_origin_in_torso),
        "Abdomen" => ("abdomen".into(), p),
        b => {
            return Err(err(format!(
                "MyoTorso body '{b}' is not mapped to a segment"
            )))
        }
    })
}

/// The inverse of [`body_segment`]: a point of our segment in its MyoTorso
/// body's frame (the body as a segment of [`TrunkState::kin`]).
fn segment_point_in_body(s: &TrunkState, seg: &str, p: DVec3) -> Result<(usize, DVec3), StepError> {
    let (body, q) = match seg {
        "pelvis" | "sacrum" => ("sacrum", p),
        "thorax" => ("torso", p + s.marks.thorax_origin_in_torso),
        "abdomen" => ("Abdomen", p),
        b => (b, p),
    };
    Ok((index(&s.kin, body)?, q))
}

fn family_of(name: &str) -> Result<(&'static str, &'static str), StepError> {
    FAMILIES
        .iter()
        .find(|(prefix, _, _)| name.starts_with(prefix))
        .map(|(_, r, d)| (*r, *d))
        .ok_or_else(|| err(format!("muscle '{name}' has no family")))
}

fn pose(s: &TrunkState, q: &[f64]) -> Result<Pose, StepError> {
    Ok(Pose::new(&s.kin, q)?)
}

/// The total trunk angles (deg) as MyoTorso joint values.
fn q_deg(s: &TrunkState, f: f64, lb: f64, ar: f64) -> Vec<f64> {
    s.rhythm.q_of(
        s.kin.coordinates.len(),
        f.to_radians(),
        lb.to_radians(),
        ar.to_radians(),
    )
}

/// Right-side elements from MyoTorso (actuators in file order), the
/// wraps active at the upright pose replaced by their tangent points.
fn torso_muscles(s: &mut TrunkState) -> Result<(), StepError> {
    let generals = ordered(
        &s.build.data.join("mjcf/torso/myotorso_muscle.xml"),
        "general",
    )?;
    let pose0 = pose(s, &q_deg(s, 0.0, 0.0, 0.0))?;
    let mut out = Vec::new();
    for g in &generals {
        let act = g.attr("name").unwrap_or("");
        let Some(base) = act.strip_suffix("_r") else {
            continue;
        };
        let num = |a: &str| numbers_of(g, a, &[]).map_err(err);
        let gain = num("gainprm")?;
        if num("biasprm")? != gain {
            return Err(err(format!(
                "{act}: gainprm and biasprm differ; review the F0 rule"
            )));
        }
        let f0 = gain
            .get(2)
            .copied()
            .ok_or_else(|| err(format!("{act}: gainprm has no F0")))?;
        let (region, desc) = family_of(act)?;
        let mi = s
            .kin
            .muscles
            .iter()
            .position(|m| m.name == act)
            .ok_or_else(|| err(format!("the importer has no muscle '{act}'")))?;
        let m = &s.kin.muscles[mi];
        let rp = resolve_path(&s.kin, &pose0, mi);
        let mut path = Vec::new();
        let mut vias = Vec::new();
        let mut k = 0;
        while k < rp.anchors.len() {
            let a = &rp.anchors[k];
            let body = s.kin.segments[a.segment].name.clone();
            if a.point.is_some() {
                path.push(body_segment(s, &body, a.local_m)?);
                k += 1;
                continue;
            }
            let wrap = k
                .checked_sub(1)
                .and_then(|i| rp.anchors[i].point)
                .and_then(|kp| m.wraps.iter().find(|w| w.after_point == kp))
                .and_then(|pw| s.kin.wraps.get(pw.wrap))
                .map(|w| w.name.clone())
                .ok_or_else(|| err(format!("{act}: a tangent point without its wrap")))?;
            let inside = rp
                .arcs
                .iter()
                .any(|(start, sol)| *start == k && sol.arc_m == 0.0);
            // An inside wrap touches at one point; a wrap over the surface
            // leaves two tangent points.
            let n = if inside { 1 } else { 2 };
            for b in &rp.anchors[k..k + n] {
                let body = s.kin.segments[b.segment].name.clone();
                let (seg, p) = body_segment(s, &body, b.local_m)?;
                vias.push((wrap.clone(), if inside { "inside" } else { "wrap" }));
                path.push((seg, p));
            }
            k += 2;
        }
        let mut wraps: Vec<String> = m
            .wraps
            .iter()
            .filter_map(|pw| s.kin.wraps.get(pw.wrap).map(|w| w.name.clone()))
            .collect();
        wraps.sort();
        wraps.dedup();
        let mut tendon_muscle = Some(mi);
        let mean_z: f64 = path.iter().map(|(_, p)| p.z).sum::<f64>() / path.len() as f64;
        if mean_z < -1e-3 {
            // A right-named element left of the midline (a naming slip in
            // the source): its mirror image is the right one, measured
            // against MyoTorso's partner on this side.
            if !SIDE_SLIPS.iter().any(|(b, _)| *b == base) {
                return Err(err(format!(
                    "{act} lies left of the midline: review SIDE_SLIPS"
                )));
            }
            path = path
                .into_iter()
                .map(|(g, p)| (g, mirror_point(p)))
                .collect();
            let left = format!("{base}_l");
            tendon_muscle = s.kin.muscles.iter().position(|m| m.name == left);
            if tendon_muscle.is_none() {
                return Err(err(format!("no MyoTorso muscle '{left}'")));
            }
        }
        out.push(TrunkMuscle {
            name: act.to_string(),
            base: base.to_string(),
            region: region.into(),
            joint: "trunk".into(),
            f0,
            desc: desc.into(),
            path,
            from_torso: true,
            wraps,
            vias,
            tendon_muscle,
            ..TrunkMuscle::default()
        });
    }
    s.right = out;
    Ok(())
}

fn max_into(a: &mut [f64; 3], b: [f64; 3]) {
    for (x, y) in a.iter_mut().zip(b) {
        *x = x.max(y);
    }
}

/// Length of one of our paths on MyoTorso's kinematics.
fn via_length(s: &TrunkState, path: &[(usize, DVec3)], q: &[f64]) -> Result<f64, StepError> {
    let p = pose(s, q)?;
    let pts: Vec<DVec3> = path.iter().map(|(g, x)| p.point_world(*g, *x)).collect();
    Ok(pts.windows(2).map(|w| w[0].distance(w[1])).sum())
}

fn wrapped_length(s: &TrunkState, muscle: usize, q: &[f64]) -> Result<f64, StepError> {
    Ok(resolve_path(&s.kin, &pose(s, q)?, muscle).length_m)
}

/// Worst length and moment-arm differences between each wrapped muscle's
/// via-point path and MyoTorso's wrapped path (see [`WrapErrors`]).
fn wrap_errors(s: &mut TrunkState) -> Result<(), StepError> {
    let joints: Vec<usize> = LEVELS
        .iter()
        .flat_map(|(_, _, h)| h.iter())
        .map(|h| coord(&s.kin, h))
        .collect::<Result<_, _>>()?;
    let mut poses: Vec<(usize, [f64; 3])> = vec![(0, [STUDY_POSE_DEG, 0.0, 0.0])];
    for f in 5..=25 {
        poses.push((1, [f as f64, 0.0, 0.0]));
    }
    for f in WIDE_FLEXION_DEG {
        for (lb, ar) in WIDE_SIDE_DEG {
            poses.push((2, [f, lb, ar]));
        }
    }
    let h = STEP_RAD;
    let mut all = Vec::with_capacity(s.right.len());
    for m in &s.right {
        let Some(tendon) = m.tendon_muscle.filter(|_| !m.wraps.is_empty()) else {
            all.push(None);
            continue;
        };
        let path = m
            .path
            .iter()
            .map(|(g, p)| segment_point_in_body(s, g, *p))
            .collect::<Result<Vec<_>, _>>()?;
        let lw = |q: &[f64]| wrapped_length(s, tendon, q);
        let lv = |q: &[f64]| via_length(s, &path, q);
        let mut e = WrapErrors::default();
        for (group, [f, lb, ar]) in &poses {
            let q = q_deg(s, *f, *lb, *ar);
            let dl = (lw(&q)? - lv(&q)?).abs();
            let mut dr: f64 = 0.0;
            for &j in &joints {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[j] += h;
                qm[j] -= h;
                let rw = -(lw(&qp)? - lw(&qm)?) / (2.0 * h);
                let rv = -(lv(&qp)? - lv(&qm)?) / (2.0 * h);
                dr = dr.max((rw - rv).abs());
            }
            let n = s.kin.coordinates.len();
            let along = |df: f64| {
                s.rhythm
                    .q_of(n, f.to_radians() + df, lb.to_radians(), ar.to_radians())
            };
            let rtw = -(lw(&along(h))? - lw(&along(-h))?) / (2.0 * h);
            let rtv = -(lv(&along(h))? - lv(&along(-h))?) / (2.0 * h);
            let row = [dl, dr, (rtw - rtv).abs()];
            let slot = match group {
                0 => &mut e.at,
                1 => &mut e.range,
                _ => &mut e.wide,
            };
            max_into(slot, row);
        }
        all.push(Some(e));
    }
    let mut summary = WrapErrors::default();
    for (m, e) in s.right.iter_mut().zip(all) {
        if let Some(e) = e {
            max_into(&mut summary.at, e.at);
            max_into(&mut summary.range, e.range);
            max_into(&mut summary.wide, e.wide);
            m.errors = Some(e);
        }
    }
    s.summary = summary;
    Ok(())
}

/// The transversus abdominis as the equivalent of its intra-abdominal
/// pressure (header, change 10): geometry at the upright pose, then one
/// line behind the lumbar joints for each of its three regions.
fn transversus(s: &mut TrunkState) -> Result<(), StepError> {
    let p0 = pose(s, &q_deg(s, 0.0, 0.0, 0.0))?;
    let bodies: Vec<usize> = std::iter::once("sacrum")
        .chain(LEVELS.iter().map(|(_, b, _)| *b))
        .map(|b| index(&s.kin, b))
        .collect::<Result<_, _>>()?;
    let org = |b: usize| p0.world_from_segment[b].translation;
    let centres: Vec<DVec3> = bodies[1..].iter().map(|&b| org(b)).collect();
    let top = org(bodies[5]) + THORAX_JOINT_IN_L1;
    let world = |seg: &str, p: DVec3| -> Result<DVec3, StepError> {
        let (b, q) = segment_point_in_body(s, seg, p)?;
        Ok(p0.point_world(b, q))
    };
    let (mut wall, mut crest, mut costal) = (Vec::new(), Vec::new(), Vec::new());
    for m in &s.right {
        for (seg, p) in &m.path {
            if seg == "abdomen" {
                wall.push(world(seg, *p)?);
            }
        }
    }
    for m in s
        .right
        .iter()
        .filter(|m| m.base.starts_with("EO") || m.base.starts_with("IO"))
    {
        for (seg, p) in &m.path {
            match seg.as_str() {
                "pelvis" => crest.push(world(seg, *p)?),
                "thorax" => costal.push(world(seg, *p)?),
                _ => {}
            }
        }
    }
    if wall.is_empty() || crest.is_empty() || costal.is_empty() {
        return Err(err("the obliques' attachments are missing"));
    }
    let wall_x = wall.iter().map(|w| w.x).sum::<f64>() / wall.len() as f64;
    let a = crest
        .iter()
        .map(|w| w.z.abs())
        .fold(f64::NEG_INFINITY, f64::max);
    let h = costal.iter().map(|w| w.y).fold(f64::INFINITY, f64::min)
        - crest.iter().map(|w| w.y).sum::<f64>() / crest.len() as f64;
    let b: Vec<f64> = centres.iter().map(|c| 0.5 * (wall_x - c.x)).collect();
    let area: Vec<f64> = b.iter().map(|bj| PI * a * bj).collect();
    let radius = (a * b.iter().sum::<f64>() / b.len() as f64).sqrt();
    let arms: Vec<f64> = (0..b.len())
        .map(|j| area[j] * b[j] / (2.0 * h * radius))
        .collect();
    let f0 = IAP_P_MAX_PA * h * radius;
    let mut path = Vec::new();
    for (j, c) in centres.iter().enumerate() {
        let next = centres.get(j + 1).copied().unwrap_or(top);
        let tang = unit(next - *c);
        let ant = DVec3::new(tang.y, -tang.x, 0.0);
        let base = *c - ant * arms[j];
        for (body, sign) in [(bodies[j], -1.0), (bodies[j + 1], 1.0)] {
            let w = base + tang * (sign * IAP_VIA_HALF_GAP_M);
            let local = p0.world_from_segment[body].inverse().transform_point3(w);
            let name = s.kin.segments[body].name.clone();
            let (mut seg, p) = body_segment(s, &name, local)?;
            if seg == "sacrum" {
                seg = "pelvis".into();
            }
            path.push((seg, p));
        }
    }
    for part in TRA_PARTS {
        s.right.push(TrunkMuscle {
            name: format!("TrA_{part}_r"),
            base: format!("TrA_{part}"),
            region: "transversus".into(),
            joint: "trunk".into(),
            f0: f0 / TRA_PARTS.len() as f64,
            desc: format!("transversus abdominis, {part} region, intra-abdominal-pressure equivalent extensor (see header, change 10): the line is its mechanical equivalent behind the lumbar joints, not its anatomy"),
            path: path.clone(),
            ..TrunkMuscle::default()
        });
    }
    s.iap = Iap {
        wall_x,
        a,
        b,
        area,
        h,
        radius,
        arms,
        f0,
    };
    Ok(())
}

/// A girdle point in the thorax frame at the neutral posture (every girdle
/// frame parallel to the thorax).
fn in_thorax(m: &Model, seg: &str, p: DVec3) -> Result<DVec3, StepError> {
    let mut off = p;
    let mut i = index(m, seg)?;
    while m.segments[i].name != "thorax" {
        off += m.segments[i].joint.position_in_parent_m;
        i = m.segments[i]
            .parent
            .ok_or_else(|| err(format!("segment '{seg}' does not hang from the thorax")))?;
    }
    Ok(off)
}

/// How deep (0 on the surface, 1 at the centre) the segment a-b passes
/// inside the ellipsoid; 0 if it stays outside.
fn ellipsoid_depth(a: DVec3, b: DVec3, centre: DVec3, rot: DMat3, radii: DVec3) -> f64 {
    let local = |p: DVec3| (rot.transpose() * (p - centre)) / radii;
    let (la, lb) = (local(a), local(b));
    let d = lb - la;
    let t = if d.dot(d) == 0.0 {
        0.0
    } else {
        (-la.dot(d) / d.dot(d)).clamp(0.0, 1.0)
    };
    (1.0 - (la + d * t).length()).max(0.0)
}

/// A muscle's point: our segment and the point in its frame.
type Attachment = (String, DVec3);

/// A Seth et al. path: (body, point) at origin and insertion.
type SethPath = [(&'static str, [f64; 3]); 2];

fn seth(name: &str) -> Result<(f64, SethPath), StepError> {
    SETH.iter()
        .find(|(n, _, _)| *n == name)
        .map(|(_, f, p)| (*f, *p))
        .ok_or_else(|| err(format!("no Seth et al. muscle '{name}'")))
}

/// The arm's glenohumeral muscles and latissimus (origins moved onto the
/// lumbar spine and iliac crest), the trapezius split into elements, and
/// Seth et al.'s other girdle muscles.
fn girdle_muscles(s: &mut TrunkState) -> Result<(), StepError> {
    let arm = &s.arm;
    let chest = s.marks.chest_in_thorax;
    let ours = |g: &str| -> Result<String, StepError> {
        match g {
            "thorax" => Ok("thorax".into()),
            "clavicle" | "scapula" | "humerus" => Ok(format!("{g}_r")),
            other => Err(err(format!("a girdle muscle on '{other}'"))),
        }
    };
    let to_trunk = |g: &str, p: DVec3| if g == "thorax" { chest + p } else { p };
    let arm_path = |m: &Muscle| -> Result<Vec<(String, DVec3)>, StepError> {
        m.path
            .iter()
            .map(|p| {
                let g = &arm.segments[p.segment].name;
                Ok((ours(g)?, to_trunk(g, p.position_m)))
            })
            .collect()
    };
    let description = |name: &str| {
        let key = name.split('_').next().unwrap_or(name);
        super::arm::DESCRIPTIONS
            .iter()
            .find(|(k, _)| *k == key)
            .map(|(_, d)| *d)
            .ok_or_else(|| err(format!("no description of '{key}'")))
    };
    let mut out = Vec::new();
    for m in arm
        .muscles
        .iter()
        .filter(|m| m.region == "shoulder" && !m.name.starts_with("LAT"))
    {
        out.push(TrunkMuscle {
            name: format!("{}_r", m.name),
            base: m.name.clone(),
            region: "shoulder".into(),
            joint: "shoulder".into(),
            f0: m.strength_n,
            desc: format!(
                "{} (arm model {}: MyoArm, wraps as via points)",
                description(&m.name)?,
                m.name
            ),
            path: arm_path(m)?,
            ..TrunkMuscle::default()
        });
    }
    let mut iliac: Option<(String, DVec3)> = None;
    for m in s.right.iter().filter(|m| m.base.starts_with("IL_L")) {
        if let Some((g, p)) = m.path.first().filter(|(g, _)| g == "pelvis") {
            if iliac.as_ref().is_none_or(|(_, b)| p.z.abs() > b.z.abs()) {
                iliac = Some((g.clone(), *p));
            }
        }
    }
    let iliac = iliac.ok_or_else(|| err("no iliocostalis lumborum origin on the pelvis"))?;
    let lats: [(&str, Option<Attachment>, &str); 3] = [
        ("LAT1", None, "origin: MoBL's (T7-T12 spinous processes)"),
        ("LAT2", Some(("lumbar3".into(), s.marks.l3_tip)), "origin moved from MoBL's thorax point to the L3 spinous tip (lumbar spinous processes through the thoracolumbar fascia)"),
        ("LAT3", Some(iliac), "origin moved from MoBL's thorax point to the posterior iliac crest (the most lateral iliocostalis lumborum origin)"),
    ];
    for (name, origin, note) in lats {
        let m = arm
            .muscles
            .iter()
            .find(|m| m.name == name)
            .ok_or_else(|| err(format!("the arm model has no muscle '{name}'")))?;
        let mut path = arm_path(m)?;
        if let (Some(o), Some(first)) = (origin, path.first_mut()) {
            *first = o;
        }
        out.push(TrunkMuscle {
            name: format!("{name}_r"),
            base: name.into(),
            region: "latissimus".into(),
            joint: "trunk".into(),
            f0: m.strength_n,
            desc: format!("{} (arm model {name}; {note})", description(name)?),
            path,
            ..TrunkMuscle::default()
        });
    }
    let seth_path = |name: &str| -> Result<(f64, Vec<(String, DVec3)>), StepError> {
        let (f0, pts) = seth(name)?;
        let path = pts
            .iter()
            .map(|(g, p)| Ok((ours(g)?, to_trunk(g, DVec3::from_array(*p)))))
            .collect::<Result<Vec<_>, StepError>>()?;
        Ok((f0, path))
    };
    let mut seth_muscles = Vec::new();
    let (f0, path) = seth_path("TrapeziusClavicle_S")?;
    let (top, bottom) = (path[0].1, s.marks.c7()?);
    for k in 0..6 {
        let f = (k as f64 + 0.5) / 6.0;
        seth_muscles.push(TrunkMuscle {
            name: format!("TRAP_clav{}_r", k + 1),
            base: "TrapeziusClavicle_S".into(),
            region: "upper_back".into(),
            joint: "trunk".into(),
            f0: f0 / 6.0,
            desc: format!("trapezius pars descendens, element {} of 6 (Seth et al. 2019 TrapeziusClavicle_S; origin {f:.3} of the way down the ligamentum nuchae from Seth's origin to the C7 spinous tip)", k + 1),
            path: vec![("thorax".into(), top + (bottom - top) * f), path[1].clone()],
            ..TrunkMuscle::default()
        });
    }
    let mut k = 0;
    for (part, levels) in TRAP_SCAPULAR_LEVELS {
        let (f0, path) = seth_path(part)?;
        for lv in levels {
            k += 1;
            let o = match lv {
                "C7" => s.marks.c7()?,
                t => s
                    .marks
                    .tip(t[1..].parse().map_err(|_| err(format!("level '{t}'")))?)?,
            };
            seth_muscles.push(TrunkMuscle {
                name: format!("TRAP_scap{k}_r"),
                base: part.into(),
                region: "upper_back".into(),
                joint: "trunk".into(),
                f0: f0 / levels.len() as f64,
                desc: format!("trapezius, scapular part, element {k} of 6 (Seth et al. 2019 {part}; origin the {lv} spinous tip)"),
                path: vec![("thorax".into(), o), path[1].clone()],
                ..TrunkMuscle::default()
            });
        }
    }
    for (seth_name, name, desc) in SETH_OTHERS {
        let (f0, mut path) = seth_path(seth_name)?;
        if path[0].0 != "thorax" {
            path.reverse();
        }
        seth_muscles.push(TrunkMuscle {
            name: format!("{name}_r"),
            base: seth_name.into(),
            region: "shoulder_girdle".into(),
            joint: "shoulder".into(),
            f0,
            desc: format!("{desc} (Seth et al. 2019 {seth_name})"),
            path,
            ..TrunkMuscle::default()
        });
    }
    // How deep each straight line passes inside Seth's thorax wrapping
    // ellipsoid (Seth wraps these muscles over it).
    let (c, e, r) = SETH_ELLIPSOID;
    let centre = chest + DVec3::from_array(c);
    let rot = euler_xyz(e);
    let radii = DVec3::from_array(r);
    for m in seth_muscles.iter_mut() {
        let world = m
            .path
            .iter()
            .map(|(g, p)| in_thorax(&s.build.model, g, *p))
            .collect::<Result<Vec<_>, _>>()?;
        let depth = world
            .windows(2)
            .map(|w| ellipsoid_depth(w[0], w[1], centre, rot, radii))
            .fold(0.0, f64::max);
        m.ellipsoid_depth = Some(depth);
    }
    s.right.extend(out);
    s.right.extend(seth_muscles);
    Ok(())
}

/// A point of a right-side segment as the left one's (the left scapula's
/// frame is turned, see [`flip`]).
fn mirror_segment_point(seg: &str, p: DVec3) -> (String, DVec3) {
    match seg.strip_suffix("_r") {
        Some(base) if base == "scapula" => (format!("{base}_l"), flip(p)),
        Some(base) => (format!("{base}_l"), mirror_point(p)),
        None => (seg.to_string(), mirror_point(p)),
    }
}

fn mirror_muscles(s: &mut TrunkState) -> Result<(), StepError> {
    let right = std::mem::take(&mut s.right);
    for m in &right {
        for left in [false, true] {
            let stem = &m.name[..m.name.len() - 2];
            let name = if left {
                format!("{stem}_l")
            } else {
                m.name.clone()
            };
            let mut path = Vec::with_capacity(m.path.len());
            for (g, p) in &m.path {
                let (g, p) = if left {
                    mirror_segment_point(g, *p)
                } else {
                    (g.clone(), *p)
                };
                path.push(PathPoint::fixed(index(&s.build.model, &g)?, p));
            }
            s.build.model.muscles.push(Muscle {
                name: name.clone(),
                side: if left { Side::Left } else { Side::Right },
                region: m.region.clone(),
                endurance_joint: Some(m.joint.clone()),
                strength_n: round_to(m.f0, 4),
                fatigue_rate_per_percent: None,
                min_activation: 0.0,
                path,
                wraps: Vec::new(),
            });
            let mut first = format!("{name}: {}", m.desc);
            if m.from_torso {
                first.push_str(&format!(
                    " (MyoTorso {}_{})",
                    m.base,
                    if left { 'l' } else { 'r' }
                ));
            }
            first.push('.');
            let mut c = vec![first];
            if let Some(d) = m.ellipsoid_depth.filter(|d| *d > 0.0) {
                c.push(format!(
                    "  straight line; passes {:.0} % deep into Seth's thorax wrapping ellipsoid",
                    100.0 * d
                ));
            }
            if !m.wraps.is_empty() {
                let kept: Vec<String> = m.vias.iter().map(|(w, k)| format!("{w} ({k})")).collect();
                let kept = if kept.is_empty() {
                    "none (inactive upright)".to_string()
                } else {
                    kept.join(", ")
                };
                c.push(format!(
                    "  MyoTorso wraps: {}; via points kept: {kept}",
                    m.wraps.join(", ")
                ));
                if let Some(e) = m.errors {
                    c.push(format!(
                        "  vs wrapped path: 12.5 deg: dL {:.3} mm, dr {:.3} mm; 5..25 deg: dL {:.3} mm, dr {:.3} mm; wide poses: dL {:.2} mm, dr {:.2} mm",
                        1000.0 * e.at[0], 1000.0 * e.at[1], 1000.0 * e.range[0], 1000.0 * e.range[1], 1000.0 * e.wide[0], 1000.0 * e.wide[1]
                    ));
                }
            }
            s.build.comment(format!("muscles/{name}"), c);
        }
    }
    s.right = right;
    Ok(())
}

/// Bone meshes placed by `import::mesh_placement` from MyoTorso and MyoArm.
fn meshes(s: &mut TrunkState) -> Result<(), StepError> {
    let placed = segment_mesh_visuals(&s.build.model, &[&s.torso, &s.myoarm], TRUNK_MESH_MAP)
        .map_err(|e| err(e.to_string()))?;
    for (name, visuals) in placed {
        let i = index(&s.build.model, &name)?;
        s.build.model.segments[i].more_visuals = visuals;
    }
    Ok(())
}

fn default_protocol(s: &mut TrunkState) -> Result<(), StepError> {
    s.build.model.default_protocol = Some(DefaultProtocol {
        coordinate: "trunk_flexion".into(),
        node: "force_pad".into(),
        resist: ResistSide::Extension,
        angle_deg: STUDY_POSE_DEG,
        load_percent: 50.0,
        supported: Vec::new(),
        duration_s: 120.0,
        trial: Some("trunk-isometric".into()),
    });
    s.build.comment(
        "default_protocol",
        names(&[
            "The protocol the commands run on this model when no protocol flags are given: the study's",
            "trunk isometric trial (`--trial trunk-isometric`: 50 % of the maximum extension torque at",
            "12.5 deg flexion, the pad over T4, 120 s), with the study's mean subject when no subject",
            "flag is given.",
        ]),
    );
    Ok(())
}

fn r9(v: f64) -> f64 {
    round_to(v, 9)
}

fn r9v(v: DVec3) -> DVec3 {
    DVec3::new(r9(v.x), r9(v.y), r9(v.z))
}

fn r9q(q: DQuat) -> DQuat {
    DQuat::from_xyzw(r9(q.x), r9(q.y), r9(q.z), r9(q.w))
}

/// A rotation by whole degrees about x, y or z alone, as the model file
/// reads `orientation_in_parent_deg` (a half turn about y has w = cos 90 deg,
/// which is 6.1e-17 in floating point, not 0): the rotation the left
/// scapula and humerus have always had in the built-in trunk. Min/max
/// recruitment's choice among equally good solutions moves with that last
/// bit (docs/validation.md's min/max row of the co-activation scan); other
/// rotations are kept.
fn as_read_from_degrees(q: DQuat) -> DQuat {
    let parts = [q.x, q.y, q.z];
    for k in 0..3 {
        if (0..3).any(|i| i != k && parts[i] != 0.0) {
            continue;
        }
        let deg = (2.0 * parts[k].atan2(q.w)).to_degrees();
        if (deg - deg.round()).abs() > 1e-6 {
            return q;
        }
        let mut angles = [0.0; 3];
        angles[k] = deg.round().to_radians();
        return DQuat::from_euler(glam::EulerRot::XYZ, angles[0], angles[1], angles[2]);
    }
    q
}

fn r9_visual(v: &mut Visual) {
    v.start_m = v.start_m.map(r9v);
    v.end_m = v.end_m.map(r9v);
    v.radius_m = v.radius_m.map(r9);
    v.mesh_position_m = r9v(v.mesh_position_m);
    v.mesh_rotation = r9q(v.mesh_rotation);
    v.mesh_scale = r9v(v.mesh_scale);
}

/// Every number as the file states it: rounded to 1e-9.
fn round_numbers(s: &mut TrunkState) -> Result<(), StepError> {
    let m = &mut s.build.model;
    for seg in m.segments.iter_mut().skip(1) {
        let j = &mut seg.joint;
        j.position_in_parent_m = r9v(j.position_in_parent_m);
        j.orientation_in_parent = as_read_from_degrees(r9q(j.orientation_in_parent));
        for (_, a) in j.axes.iter_mut() {
            *a = r9v(*a);
        }
        seg.mass_kg = r9(seg.mass_kg);
        seg.com_m = r9v(seg.com_m);
        let i = seg.inertia_kg_m2;
        let (xx, yy, zz) = (r9(i.x_axis.x), r9(i.y_axis.y), r9(i.z_axis.z));
        let (xy, xz, yz) = (r9(i.y_axis.x), r9(i.z_axis.x), r9(i.z_axis.y));
        seg.inertia_kg_m2 = DMat3::from_cols(
            DVec3::new(xx, xy, xz),
            DVec3::new(xy, yy, yz),
            DVec3::new(xz, yz, zz),
        );
        seg.length_m = r9(seg.length_m);
        if let Some(v) = seg.visual.as_mut() {
            r9_visual(v);
        }
        for v in seg.more_visuals.iter_mut() {
            r9_visual(v);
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

/// `[x, y, z]` rounded to 4 decimals, as the header lists points.
fn point4(p: DVec3) -> String {
    format!(
        "[{:?}, {:?}, {:?}]",
        round_to(p.x, 4),
        round_to(p.y, 4),
        round_to(p.z, 4)
    )
}

fn header(s: &mut TrunkState) -> Result<(), StepError> {
    let n = s.build.model.muscles.len();
    let (_, parts) = lumped_thorax(s)?;
    let sums = s.rhythm.sums;
    let e = s.summary;
    let iap = s.iap.clone();
    let mm = |v: f64, d: usize| format!("{:.*}", d, 1000.0 * v);
    let levels: Vec<String> = LEVELS
        .iter()
        .enumerate()
        .map(|(k, (lvl, _, _))| {
            format!(
                "       {lvl}: b = d = {:.4} m, A = {:.0} cm^2, r = {:.1} mm, max IAP moment {:.1} N m",
                iap.b[k],
                iap.area[k] * 1e4,
                iap.arms[k] * 1000.0,
                IAP_P_MAX_PA * iap.area[k] * iap.b[k]
            )
        })
        .collect();
    let fills: [(&str, String); 21] = [
        ("{sum_fe}", format!("{:.4}", sums[0])),
        ("{sum_lb}", format!("{:.4}", sums[1])),
        ("{sum_ar}", format!("{:.5}", sums[2])),
        ("{l5_share}", format!("{:.1}", 100.0 / sums[0])),
        (
            "{part_torso}",
            format!(
                "       torso: {:.3} kg at {} m (thorax frame)",
                parts[0].0,
                point4(parts[0].1)
            ),
        ),
        (
            "{part_head}",
            format!(
                "       head and neck: {:.3} kg at {} m (thorax frame)",
                parts[1].0,
                point4(parts[1].1)
            ),
        ),
        ("{at0}", mm(e.at[0], 3)),
        ("{at1}", mm(e.at[1], 3)),
        ("{at2}", mm(e.at[2], 3)),
        ("{range0}", mm(e.range[0], 3)),
        ("{range1}", mm(e.range[1], 3)),
        ("{range2}", mm(e.range[2], 3)),
        ("{wide0}", mm(e.wide[0], 2)),
        ("{wide1}", mm(e.wide[1], 2)),
        ("{wide2}", mm(e.wide[2], 2)),
        ("{iap_a}", format!("{:.4}", iap.a)),
        ("{iap_wall}", format!("{:.4}", iap.wall_x)),
        ("{iap_h}", format!("{:.4}", iap.h)),
        ("{iap_r}", format!("{:.4}", iap.radius)),
        ("{iap_f0}", format!("{:.1}", iap.f0)),
        ("{diaphragm}", format!("{:.0}", DIAPHRAGM_AREA_M2 * 1e4)),
    ];
    let mut lines = Vec::with_capacity(HEADER.len() + 4);
    for l in HEADER {
        if *l == "{iap_levels}" {
            lines.extend(levels.iter().cloned());
            continue;
        }
        let mut t = l.to_string();
        for (k, v) in &fills {
            t = t.replace(k, v);
        }
        lines.push(t);
    }
    // The slips of change 8, as checked by the muscle step.
    for (k, v) in MIRROR_SLIPS.iter().chain(SIDE_SLIPS.iter()) {
        let at = lines
            .iter()
            .position(|l| l.trim_start().starts_with(&format!("{k}:")))
            .ok_or_else(|| err(format!("the header does not list the slip '{k}'")))?;
        lines[at] = format!("       {k}: {v}");
    }
    s.build.header = lines;
    let upper: f64 = s
        .build
        .model
        .segments
        .iter()
        .filter(|g| !["ground", "pelvis", "sacrum", "trunk_drive"].contains(&g.name.as_str()))
        .map(|g| g.mass_kg)
        .sum();
    let m = &mut s.build.model;
    m.name = "trunk".into();
    m.description = format!("Trunk (MyoTorso): pelvis fixed, L5-L1 on 3-DOF joints driven by a lumbar rhythm from trunk_flexion, trunk_lateral_bending and trunk_axial_rotation; thorax with head and neck; moving shoulder girdle and arms crossed on the chest; {n} muscle elements.");
    m.sources = SOURCES.iter().map(|x| x.to_string()).collect();
    m.license = Some(LICENSE.into());
    m.reference = ReferenceInfo {
        height_m: REFERENCE_HEIGHT_M,
        mass_kg: REFERENCE_MASS_KG,
        other_fraction: scaling::default_reference().other_fraction,
        fat_fraction: scaling::fat_fraction_from_bmi(
            scaling::Sex::Male,
            REFERENCE_MASS_KG / (REFERENCE_HEIGHT_M * REFERENCE_HEIGHT_M),
        ),
    };
    s.build.comment(
        "reference",
        vec![
            "Reference body: the MyoSuite body MyoTorso and MyoArm share (the arm model's 1.74 m, 75 kg).".into(),
            format!(
                "Upper-body mass above L5/S1: {upper:.1} kg = {:.1} % of the body mass.",
                100.0 * upper / REFERENCE_MASS_KG
            ),
        ],
    );
    Ok(())
}

fn write(s: &mut TrunkState) -> Result<(), StepError> {
    s.build.write()
}

/// The file header; `{...}` are figures the recipe computes.
const HEADER: &[&str] = &[
    "Trunk model: pelvis and sacrum fixed to ground, lumbar vertebrae L5-L1 on 3-DOF joints, thorax",
    "(head and neck lumped), abdominal wall, a moving shoulder girdle (clavicles, scapulae) and arms on",
    "both sides, held by trapezius, rhomboids, levator scapulae, serratus anterior, pectoralis minor,",
    "latissimus dorsi and the glenohumeral muscles.",
    "GENERATED by `myofatigue model build-builtin --data ../shared/data --out assets/models` (recipe",
    "src/import/recipe/trunk.rs) from ../shared/data/mjcf (MyoTorso, MyoArm), assets/models/arm.toml and",
    "Seth et al. (2019); do not edit by hand.",
    "",
    "Licence and attribution (Apache License 2.0):",
    "  Derived from MyoTorso (MyoSuite, myo-sim 0.2.3, Apache License 2.0), Copyright 2024 R. Walia,",
    "  M. Billot, K. Garzon-Aguirre, S. Subramanian, H. Wang, M. I. Refai, G. Durandau, V. Kumar,",
    "  V. Caggiano, modified by the MuscleMimic team; shoulder girdle from MyoArm (myo-sim 0.2.3,",
    "  Apache License 2.0), Copyright 2025 Vikash Kumar, Vittorio Caggiano. MyoTorso is derived from the",
    "  constrained lumbar spine model (SimTK 'lumbarspine'; Christophy, Faruk Senan, Lotz, O'Reilly 2012,",
    "  Biomech Model Mechanobiol 11:19-34); Walia et al. 2025, MyoBack, IROS 2025.",
    "  Licensed under the Apache License, Version 2.0; you may not use this file except in compliance",
    "  with the License. You may obtain a copy at http://www.apache.org/licenses/LICENSE-2.0 . Unless",
    "  required by applicable law or agreed to in writing, software distributed under the License is",
    "  distributed on an \"AS IS\" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or",
    "  implied. See the License for the specific language governing permissions and limitations.",
    "  Girdle muscle attachments and forces from the thoracoscapular shoulder model of Seth A, Dong M,",
    "  Matias R, Delp SL (2019), Front Neurorobot 13:90, doi:10.3389/fnbot.2019.00090 (credits: Ajay Seth,",
    "  Meilin Dong, Ricardo Matias, Scott Delp; parameters from van der Helm and Klein Breteler), as",
    "  distributed with OpenSim (opensim-core, Apache License 2.0) and released by its authors under the",
    "  Creative Commons Attribution 4.0 licence (https://creativecommons.org/licenses/by/4.0/); changed as",
    "  described in change 11.",
    "",
    "Changes made to the source model (this file is a modified version of MyoTorso):",
    "  1. Format: converted to the myofatigue model format; angles in degrees, straight-line muscles.",
    "     World = MyoTorso's sacrum frame (OpenSim axes: x anterior, y up, z to the right); gravity -y.",
    "     Every segment frame is parallel to it at the upright pose (all angles 0).",
    "  2. Pelvis: MyoTorso's sacrum body (pelvis and sacrum) is fixed to ground, as the rig fixes pelvis",
    "     and legs; a welded `sacrum` segment carries the points on the dorsal sacrum (within",
    "     30 mm of the midline, behind x = -0.1 m); iliac, pubic and pelvic-brim points are on",
    "     `pelvis`. Both are fixed, so their masses have no effect.",
    "  3. Lumbar joints: lumbar5..lumbar1 keep MyoTorso's three hinges per level (flexion-extension about z,",
    "     lateral bending about x, axial rotation about y, intrinsic, at the body origin) as spherical joints;",
    "     the flexion axis is reversed so that flexion is positive. Lateral bending positive = to the right,",
    "     axial rotation positive = to the left (the right shoulder moves forward), MyoTorso's signs.",
    "  4. Kinematic rhythm: MyoTorso's equality constraints make every lumbar angle a multiple of the L5/S1",
    "     angle (FE 1 : 0.185 : 0.204 : 0.231 : 0.255 for L5/S1 : L4/L5 : L3/L4 : L2/L3 : L1/L2, sum {sum_fe};",
    "     LB 1 : 0.1811 : 0.2453 : 0.2501 : 0.188, sum {sum_lb}; AR 1 : 0.03778 : 0.03778 : 0.03111 : 0.02889,",
    "     sum {sum_ar}), so the thorax turns by the sum times the L5/S1 angle. Dividing each",
    "     coefficient by the sum makes the drivers trunk_flexion, trunk_lateral_bending and trunk_axial_rotation",
    "     the thorax's total angles relative to the pelvis (the angle a trunk rig measures). With MyoTorso's",
    "     rhythm L5/S1 takes {l5_share} % of the flexion, the other levels 10-14 % each. The drivers sit on",
    "     `trunk_drive`, a massless frame fixed to the pelvis at the",
    "     rig's rotation centre (L4/L5 at the upright pose): nothing acts on it, so they are `locked`, and a",
    "     protocol's torque about trunk_flexion is the torque about the rig axis. Every lumbar coordinate is",
    "     coupled to its driver and balanced by the muscles (couplings are drivers, not constraints).",
    "     MyoTorso's abdominal-wall body (`Abdomen`, turned by 0.6429 x the L5/S1 angle, slides locked) is",
    "     `abdomen`, coupled to trunk_flexion and locked: its joint moment is carried by the abdominal wall",
    "     (as MyoTorso's equality constraint does), not by the muscles inserting on it.",
    "     Coordinate ranges: MyoTorso's joint ranges; a driver's range is the largest total angle that keeps",
    "     every coupled level inside its own range.",
    "  5. Thorax: MyoTorso's `torso` (rigid from T12 up, welded to L1), its frame moved to the T12/L1 level",
    "     (top of L1) so that scaling stretches it from there. Head and neck are lumped into it with de Leva's",
    "     (1996) male mass fraction (6.94 %); the head's COM half-way up the vertex-cervicale line (30 mm in",
    "     front of, 146 mm above the T1 spinous tip); inertia: MyoTorso's torso, de Leva's head radii of",
    "     gyration, by the parallel-axis theorem. The arms are segments of their own (change 6).",
    "{part_torso}",
    "{part_head}",
    "  6. Shoulder girdle and arms (the recipe's girdle steps), right side; the left mirrored (z -> -z; the left",
    "     scapula frame turned 180 deg about y so that the drawn plate points medially, the humerus frame",
    "     turned back): segments, masses, inertias and visuals of the arm model (assets/models/arm.toml:",
    "     MyoArm, MoBL frames; its thorax is MyoTorso's chest_r). Clavicle on the sternoclavicular joint with",
    "     MoBL's two hinges (clavicle_protraction, clavicle_elevation; MoBL and Seth et al. have no rotation",
    "     about the clavicle's long axis); scapula on the acromioclavicular joint with MoBL's three hinges",
    "     (scapula_internal_rotation, scapula_upward_rotation, scapula_posterior_tilt), positive senses named",
    "     by the motion they give; ranges MoBL's, widened 10 deg past the neutral posture (MoBL's are one-sided",
    "     from it). Scapulothoracic constraint: scapula_posterior_tilt is locked, its moment held by the",
    "     contact with the ribcage (Seth et al.'s scapulothoracic joint, the scapula gliding on an ellipsoid,",
    "     has elevation, abduction, upward rotation and winging but no tilt); every other girdle coordinate",
    "     is balanced by the muscles. Humerus on the arm model's glenohumeral joint (shoulder_flexion ->",
    "     shoulder_abduction -> shoulder_rotation about MoBL's axes). Forearm (ulna, radius) and hand welded.",
    "     Posture (the rig's; the study does not give one): girdle at MoBL's neutral (every girdle angle 0),",
    "     arms crossed on the chest: shoulder flexion 30 deg, abduction 0, internal rotation 45, elbow 120 deg (welded).",
    "     The glenohumeral angles stay inside the poses over which the arm model chose its via points, so its",
    "     muscle paths keep the errors it lists. Gravity acts on every segment; the arms' weight hangs on the",
    "     girdle.",
    "  7. Muscle paths: MyoTorso tendon sites. Wrapping surfaces are replaced by via points: where a tendon",
    "     wraps at the upright pose, the wrap's tangent points (one point for an 'inside' wrap) become via",
    "     points fixed to the wrapping body, which keeps length and moment arms exact at that pose. Active",
    "     there: Chest_ellipsoid (LTpT_T1..T5) and back_cylinder_s (IL_R6, inside). The other wraps",
    "     (Cylinder_abdomen for rect_abd, back_cylinder_s/_l for IL_L1..L4, IL_R5, LTpT_R12, LTpL_L1) are",
    "     inactive upright and are left out. Errors against MyoTorso's wrapped paths (src/model/wrap.rs, MuJoCo 3.x",
    "     wrap code), worst over every muscle with a wrap, moment arms about all 15 lumbar coordinates:",
    "       at 12.5 deg flexion: length {at0} mm, moment arm {at1} mm, about trunk_flexion along the rhythm {at2} mm",
    "       over 5..25 deg flexion: length {range0} mm, moment arm {range1} mm, along the rhythm {range2} mm",
    "       over 0..45 deg flexion with +-10 deg lateral bending or axial rotation: length {wide0} mm,",
    "       moment arm {wide1} mm, along the rhythm {wide2} mm",
    "     Each muscle with a wrap lists its own figures. tests/import_mujoco_reference.rs compares the wrap",
    "     code's MyoTorso tendon lengths and moment arms with MuJoCo's own (scripts/mujoco_reference.py).",
    "  8. Left side: the mirror image of the right (z -> -z). MyoTorso's own left sites mirror the right ones",
    "     except:",
    "       LTpT_T12: every left LTpT_T12 site lies on the right side (z > 0)",
    "       QL_mid_L2-12.1: left sites listed insertion first (the same fibre, reversed)",
    "       rect_abd: MyoTorso's rect_abd_r lies left of the midline and rect_abd_l right of it; the names are swapped",
    "  9. Strength: F0 = MyoTorso peak force (gainprm[2]; equal on both sides). Omitted: MyoTorso's lumped",
    "     abdomen muscles (myotorso_abdomen_*: ercspn, intobl, extobl, single-line versions of the erector",
    "     spinae and obliques the detailed fascicles already model).",
    " 10. Added: transversus abdominis as an intra-abdominal-pressure (IAP) equivalent extensor, one element",
    "     per TrA region and side (upper, middle, lower: Urquhart, Barker, Hodges, Story, Briggs 2005, Clin",
    "     Biomech 20:233-241; F0 divided equally, one shared line). Mechanism: Daggfeldt & Thorstensson 1997,",
    "     J Biomech 30:1149-1155; Stokes, Gardner-Morse & Henry 2010, Clin Biomech 25:859-866. Transversus",
    "     hoop tension pressurises the abdomen (Laplace: P = tension per unit height / R); the pressure",
    "     pushes the thorax up through the centroid of the cavity's cross-section, d_j in front of each",
    "     lumbar joint: an extensor moment P A_j d_j. With each side carrying half the hoop, a side's force f",
    "     gives f A_j d_j / (2 h R), the moment of an element running r_j = A_j d_j / (2 h R) behind joint j",
    "     parallel to the spine (via points 10 mm below and above each joint), which is what the TrA_*",
    "     elements are. F0 = P_max h R (per side) is the tension that makes",
    "     P_max = 10 kPa (75 mmHg, the higher pressure Stokes et al. analysed), so both sides at",
    "     full activation give P_max A_j d_j. Geometry at the upright pose: cavity ellipse of lateral semi-axis",
    "     a = {iap_a} m (widest iliac-crest attachment of the obliques) and depth semi-axis b_j from the joint",
    "     centre to the rectus sheath (mean x of the obliques' attachments on `abdomen`, {iap_wall} m; centroid",
    "     d_j = b_j in front of the joint), R = sqrt(a mean b),",
    "     h = {iap_h} m (lateral wall from the obliques' mean iliac-crest to their lowest costal attachment).",
    "{iap_levels}",
    "       R = {iap_r} m, F0 = {iap_f0} N per side (for comparison: Morris, Lucas & Bresler 1961",
    "       took {diaphragm} cm^2 as the diaphragm area). Not modelled: the spinal unloading itself (no joint",
    "       forces are computed), IAP from the obliques, the pressure-volume behaviour of the cavity.",
    " 11. Added, the muscles that hold the girdle (Seth et al. 2019; their thorax, clavicle, scapula and",
    "     humerus frames are MoBL's: sternoclavicular, glenohumeral and elbow centres agree to 1e-6 m, and",
    "     Seth's C7 and T8 markers lie within 2 and 6 mm of MyoTorso's spinous tips, so the points are used",
    "     unchanged), straight lines (Seth wraps them over a thorax ellipsoid; how deep each line passes inside",
    "     it is listed at the muscle): trapezius pars descendens (Seth TrapeziusClavicle_S) as 6 elements with",
    "     origins spread evenly down the ligamentum nuchae from Seth's origin to the C7 spinous tip (25 mm above",
    "     the T1 tip), F0 / 6 each; the scapular trapezius (TrapeziusScapula_S, _M, _I) as 2 elements each from",
    "     the spinous tips of the levels each part spans (C7 and T1, T2 and T3, T6 and T10), F0 / 2, to Seth's",
    "     insertions; rhomboid minor and major (Rhomboideus_S, _I), levator scapulae, serratus anterior",
    "     (superior, middle, inferior) and pectoralis minor as in Seth. Glenohumeral muscles: the arm model's",
    "     (DELT, SUPSP, INFSP, SUBSC, TMIN, TMAJ, PECM, CORB; MyoArm's wraps as via points). Latissimus dorsi:",
    "     the arm model's LAT1-3 (MoBL keeps every origin on its thorax, the lowest at T12/L1) with the",
    "     lumbar part's origin moved to the L3 spinous tip (the thoracolumbar fascia) and the iliac part's to",
    "     the posterior iliac crest (the most lateral iliocostalis lumborum origin), so both span the lumbar",
    "     joints; MoBL's thoracic points, its via point at the inferior angle of the scapula and its humeral",
    "     path are kept. Muscles crossing the welded elbow are left out. The regions are listed below.",
    "",
    "Regions (the trunk study's Table 2.2, SCIENCE.md section 1): upper_back = trapezius only (TRAP_*);",
    "  lower_back = multifidus (MF) and the erector spinae, lumbar and thoracic parts (LTpL, IL_L, LTpT, IL_R);",
    "  abdomen = rectus abdominis and obliquus externus (EO); every other muscle has a region of its own:",
    "  obliquus_internus = IO; transversus = TrA_* (IAP equivalent); psoas = psoas major;",
    "  quadratus_lumborum = QL; latissimus = LAT*; shoulder_girdle = rhomboids, levator scapulae, serratus",
    "  anterior, pectoralis minor; shoulder = the glenohumeral muscles. How each region can contribute to",
    "  holding a posterior pad load at 5-25 deg flexion: lower_back extends every lumbar level (its IL_R and",
    "  sacral LTpT fascicles span all five joints from the pelvis to the ribs, 28-61 mm at 12.5 deg; the",
    "  lumbar parts the joints below each fascicle's vertebra, 22-60 mm); transversus extends every level",
    "  through IAP (55-78 mm); QL extends (3-32 mm) but acts mostly in lateral bending; psoas flexes the",
    "  lower levels; abdomen and obliquus_internus flex (the task's antagonists); latissimus's lumbar and",
    "  iliac parts extend the lumbar joints and pull the humerus down and back, which the glenohumeral",
    "  muscles and, through the scapula, the girdle muscles and the trapezius must hold: the trapezius's",
    "  path to the lumbar load. The trapezius and the girdle muscles also hold the arms' weight.",
    "  Endurance joints: trunk for the trunk regions and latissimus, shoulder for the girdle and",
    "  glenohumeral muscles.",
    "  Psoas, QL and obliquus internus use the trunk fatigue rate (their regions are in the study model's",
    "  trunk list).",
];
