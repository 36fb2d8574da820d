//! Shared recruitment fixtures and helpers for `tests/recruitment_*.rs` and
//! `benches/recruitment_core.rs` (included with `#[path]`).
#![allow(dead_code)]

use myofatigue::recruitment::{
    solve, Criterion, RecruitmentOptions, RecruitmentProblem, RecruitmentSolution,
};

/// Residual limit every test solution must meet (relative to ||r||).
pub const RESIDUAL_LIMIT: f64 = 1e-8;

/// Default options with `criterion`.
pub fn options(criterion: Criterion) -> RecruitmentOptions {
    RecruitmentOptions {
        criterion,
        ..RecruitmentOptions::default()
    }
}

/// Solves `case`, panicking on an error or a residual above `RESIDUAL_LIMIT`.
pub fn solved(case: &Case, options: &RecruitmentOptions) -> RecruitmentSolution {
    match solve(&case.problem(), options) {
        Ok(s) => {
            assert!(
                s.residual_rel < RESIDUAL_LIMIT,
                "residual {:e}",
                s.residual_rel
            );
            s
        }
        Err(e) => panic!("recruitment failed: {e}"),
    }
}

/// Asserts `|got - want| <= tol |want|`.
pub fn assert_rel(got: f64, want: f64, tol: f64, what: &str) {
    let rel = (got - want).abs() / want.abs().max(1e-300);
    assert!(
        rel <= tol,
        "{what}: got {got}, want {want}, relative error {rel:e} > {tol:e}"
    );
}

/// Closed form of `min sum (f_i/N_i)^p s.t. sum r_i f_i = M` for one
/// coordinate with positive moment arms. Lagrange: `p f_i^(p-1) / N_i^p =
/// lambda r_i`, so `f_i = N_i (r_i N_i)^(1/(p-1)) * c` with `c` fixed by the
/// constraint: `c = M / sum r_i N_i (r_i N_i)^(1/(p-1))`.
pub fn single_joint_optimum(arms: &[f64], strengths: &[f64], moment: f64, p: f64) -> Vec<f64> {
    let shape: Vec<f64> = arms
        .iter()
        .zip(strengths)
        .map(|(r, n)| n * (r * n).powf(1.0 / (p - 1.0)))
        .collect();
    let c = moment / arms.iter().zip(&shape).map(|(r, s)| r * s).sum::<f64>();
    shape.iter().map(|s| s * c).collect()
}

/// An owned recruitment problem.
#[derive(Debug, Clone)]
pub struct Case {
    pub coordinates: Vec<String>,
    pub muscles: Vec<String>,
    pub moment_arms_m: Vec<f64>,
    pub required_n_m: Vec<f64>,
    pub strengths_n: Vec<f64>,
    /// Minimum activations (empty for none).
    pub min_activities: Vec<f64>,
}

impl Case {
    /// A case from string names and numbers.
    pub fn new(
        coordinates: &[&str],
        muscles: &[&str],
        moment_arms_m: &[f64],
        required_n_m: &[f64],
        strengths_n: &[f64],
    ) -> Self {
        Self {
            coordinates: coordinates.iter().map(|s| s.to_string()).collect(),
            muscles: muscles.iter().map(|s| s.to_string()).collect(),
            moment_arms_m: moment_arms_m.to_vec(),
            required_n_m: required_n_m.to_vec(),
            strengths_n: strengths_n.to_vec(),
            min_activities: Vec::new(),
        }
    }

    /// The case with minimum activations `a_min` (one per muscle).
    pub fn with_min_activities(mut self, a_min: &[f64]) -> Self {
        self.min_activities = a_min.to_vec();
        self
    }

    /// The borrowed problem.
    pub fn problem(&self) -> RecruitmentProblem<'_> {
        RecruitmentProblem {
            coordinate_names: &self.coordinates,
            muscle_names: &self.muscles,
            moment_arms_m: &self.moment_arms_m,
            required_n_m: &self.required_n_m,
            strengths_n: &self.strengths_n,
            min_activities: &self.min_activities,
        }
    }
}

/// Muscle names of the OpenSim planar arm, in the file's order.
pub const ARM_MUSCLES: [&str; 6] = ["BIClong", "BRA", "TRIlong", "TRIlat", "DELTant", "DELTpost"];

/// `max_isometric_force` of each muscle in `arm2dof_Millard_minact0.osim` (N).
pub const ARM_STRENGTHS_N: [f64; 6] = [624.3, 987.3, 798.5, 624.3, 1142.6, 259.9];

/// Moment arms (m) of the six straight-line muscles of the OpenSim planar arm
/// (`../shared/data/opensim/arm2dof_Millard_minact0.osim`) at shoulder 0 deg,
/// elbow 90 deg; row 0 `shoulder_flex`, row 1 `elbow_flex`, columns in
/// `ARM_MUSCLES` order.
///
/// Obtained by hand from the file: the shoulder is a pin joint about z at
/// ground (0, 1, 0) with the humerus frame at the joint; the elbow a pin joint
/// about z at humerus (0, -0.3, 0) with the radius frame at the joint. Path
/// points (`<location>` in their parent frames) were mapped to ground at
/// q = (0, pi/2), and for each path segment that crosses a joint the moment
/// arm `r_j = -dL/dq_j` is the z-moment about the joint centre of a unit force
/// pulling the distal point toward the proximal one. `arm_moment_arms_from_path_points`
/// recomputes it (a test checks the two agree), and central differences of
/// the path length with step 1e-6 rad agree to 1e-10 m.
pub const ARM_MOMENT_ARMS_M: [f64; 12] = [
    // shoulder_flex
    2.036687840662304e-02,
    0.0,
    -3.067389722694711e-02,
    0.0,
    3.497315237840645e-02,
    -3.497315237840645e-02,
    // elbow_flex
    4.38581672105077e-2,
    3.141096683783737e-02,
    -2.137411499637289e-02,
    -1.925999759678578e-02,
    0.0,
    0.0,
];

/// Generalized force (N m) both joints must supply with 20 N down at the hand
/// (radius point (0, -0.25)) and gravity on the radius (1.2 kg, centre of mass
/// at (0, -0.125)); the humerus' centre of mass is below the shoulder:
/// `1.2 * 9.80665 * 0.125 + 20 * 0.25 = 6.4709975`.
pub const ARM_REQUIRED_N_M: f64 = 1.2 * 9.80665 * 0.125 + 20.0 * 0.25;

/// The planar arm problem at shoulder 0 deg, elbow 90 deg, 20 N at the hand.
pub fn arm_case() -> Case {
    Case::new(
        &["shoulder_flex", "elbow_flex"],
        &ARM_MUSCLES,
        &ARM_MOMENT_ARMS_M,
        &[ARM_REQUIRED_N_M, ARM_REQUIRED_N_M],
        &ARM_STRENGTHS_N,
    )
}

/// Body frame of an arm path point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ArmFrame {
    Ground,
    Humerus,
    Radius,
}

/// Path points of the arm's muscles (frame, x, y) as in the `.osim` file.
pub fn arm_path_points() -> Vec<Vec<(ArmFrame, f64, f64)>> {
    use ArmFrame::*;
    vec![
        vec![
            (Ground, 0.02, 1.02),
            (Humerus, 0.025, -0.25),
            (Radius, 0.018, -0.04),
        ],
        vec![(Humerus, 0.01, -0.15), (Radius, 0.012, -0.03)],
        vec![
            (Ground, -0.03, 0.97),
            (Humerus, -0.025, -0.25),
            (Radius, -0.02, 0.02),
        ],
        vec![(Humerus, -0.012, -0.1), (Radius, -0.02, 0.02)],
        vec![(Ground, 0.04, 1.03), (Humerus, 0.02, -0.1)],
        vec![(Ground, -0.04, 1.03), (Humerus, -0.02, -0.1)],
    ]
}

fn rotate(q: f64, x: f64, y: f64) -> (f64, f64) {
    let (s, c) = q.sin_cos();
    (c * x - s * y, s * x + c * y)
}

/// Ground position of an arm path point at shoulder angle `q1`, elbow `q2`.
pub fn arm_point_in_ground(frame: ArmFrame, x: f64, y: f64, q1: f64, q2: f64) -> (f64, f64) {
    match frame {
        ArmFrame::Ground => (x, y),
        ArmFrame::Humerus => {
            let (gx, gy) = rotate(q1, x, y);
            (gx, 1.0 + gy)
        }
        ArmFrame::Radius => {
            let (ex, ey) = rotate(q2, x, y);
            let (gx, gy) = rotate(q1, ex, ey - 0.3);
            (gx, 1.0 + gy)
        }
    }
}

/// Moment arms (row-major 2 x 6) of the arm's straight-line muscles from
/// their path points: for each segment crossing a joint, the z-moment about
/// the joint centre of a unit pull on the distal point toward the proximal one.
pub fn arm_moment_arms_from_path_points(q1: f64, q2: f64) -> Vec<f64> {
    let centres = [
        (0.0, 1.0),
        arm_point_in_ground(ArmFrame::Humerus, 0.0, -0.3, q1, q2),
    ];
    let is_distal = |joint: usize, frame: ArmFrame| match joint {
        0 => frame != ArmFrame::Ground,
        _ => frame == ArmFrame::Radius,
    };
    let paths = arm_path_points();
    let mut c = vec![0.0; 2 * paths.len()];
    for (i, path) in paths.iter().enumerate() {
        for (joint, centre) in centres.iter().enumerate() {
            let mut arm = 0.0;
            for pair in path.windows(2) {
                let (fa, xa, ya) = pair[0];
                let (fb, xb, yb) = pair[1];
                if is_distal(joint, fa) == is_distal(joint, fb) {
                    continue;
                }
                let a = arm_point_in_ground(fa, xa, ya, q1, q2);
                let b = arm_point_in_ground(fb, xb, yb, q1, q2);
                let (moving, fixed) = if is_distal(joint, fb) { (b, a) } else { (a, b) };
                let length = ((fixed.0 - moving.0).powi(2) + (fixed.1 - moving.1).powi(2)).sqrt();
                let e = ((fixed.0 - moving.0) / length, (fixed.1 - moving.1) / length);
                let d = (moving.0 - centre.0, moving.1 - centre.1);
                arm += d.0 * e.1 - d.1 * e.0;
            }
            c[joint * paths.len() + i] = arm;
        }
    }
    c
}

/// Total path length of arm muscle `i` at `(q1, q2)` (m).
pub fn arm_path_length(i: usize, q1: f64, q2: f64) -> f64 {
    let paths = arm_path_points();
    paths[i]
        .windows(2)
        .map(|pair| {
            let a = arm_point_in_ground(pair[0].0, pair[0].1, pair[0].2, q1, q2);
            let b = arm_point_in_ground(pair[1].0, pair[1].1, pair[1].2, q1, q2);
            ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt()
        })
        .sum()
}

/// A deterministic pseudo-random number in [0, 1) (64-bit LCG, Knuth's MMIX
/// constants); keeps the fixtures reproducible without a dependency.
pub struct Lcg(pub u64);

impl Lcg {
    pub fn next_f64(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A synthetic `n_coords x n_muscles` problem: each muscle spans one to three
/// coordinates with moment arms of either sign in 5..50 mm, strengths
/// 100..2000 N, and `r = C f0` for random activities of 0..0.3 so that it is
/// feasible.
pub fn synthetic_case(n_coords: usize, n_muscles: usize, seed: u64) -> Case {
    let mut rng = Lcg(seed);
    let mut c = vec![0.0; n_coords * n_muscles];
    for i in 0..n_muscles {
        let spans = 1 + (rng.next_f64() * 3.0) as usize;
        for _ in 0..spans {
            let j = ((rng.next_f64() * n_coords as f64) as usize).min(n_coords - 1);
            let sign = if rng.next_f64() < 0.5 { -1.0 } else { 1.0 };
            c[j * n_muscles + i] = sign * (0.005 + 0.045 * rng.next_f64());
        }
    }
    let strengths: Vec<f64> = (0..n_muscles)
        .map(|_| 100.0 + 1900.0 * rng.next_f64())
        .collect();
    let f0: Vec<f64> = strengths.iter().map(|n| n * 0.3 * rng.next_f64()).collect();
    let r: Vec<f64> = (0..n_coords)
        .map(|j| (0..n_muscles).map(|i| c[j * n_muscles + i] * f0[i]).sum())
        .collect();
    let coordinates: Vec<String> = (0..n_coords).map(|j| format!("q{j}")).collect();
    let muscles: Vec<String> = (0..n_muscles).map(|i| format!("m{i}")).collect();
    Case {
        coordinates,
        muscles,
        moment_arms_m: c,
        required_n_m: r,
        strengths_n: strengths,
        min_activities: Vec::new(),
    }
}
