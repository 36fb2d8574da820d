//! Import and preparation times of the published models, and a recruitment
//! solve on MyoTorso's 216 muscles:
//! - `import MyoTorso`: reading and resolving the six fragments (defaults,
//!   bodies, 216 tendons with wraps, equalities, regions, licence text);
//! - `prepare MyoTorso`: one equilibrium at a flexed pose with a load (pose,
//!   inverse dynamics, 216 wrapped paths, moment arms projected onto the 3
//!   independent coordinates);
//! - `recruit MyoTorso`: a `Recruiter` reused with new strengths each call
//!   (p = 3), as the simulation steps;
//! - MyoArm (manifest) and the OpenSim arm imports for comparison;
//! - `large`: one-shot loads of synthetic models that show loading is linear
//!   in element count: MyoTorso's fragments with 250 000 extra sites on the
//!   sacrum (about 13 MB), and the OpenSim arm's humerus followed by a chain
//!   of 10 000 bodies on pin joints. Printed against the loading times before
//!   the importers indexed by name and counted lines in one pass (about 6 min
//!   and 3.6 s on the development machine).
//!
//! Prints milliseconds per call and the ratio to the budget of one second
//! ("well under a second") and to MuJoCo 3.2.4 compiling the same torso
//! fragments (MjModel.from_xml_path, 58 ms measured on the development
//! machine, meshes included).
//!
//! Run: `cargo bench --bench import` (needs ../shared/data).

use std::hint::black_box;
use std::time::Instant;

use criterion::{criterion_group, criterion_main, Criterion as Bench};
use glam::DVec3;
use myofatigue::dynamics::{equilibrium, MotionState};
use myofatigue::import::{
    import_mjcf, import_osim_text, resolve, resolve_with, ImportOptions, NodeSpec,
};
use myofatigue::model::{LoadFrame, NodeLoad};
use myofatigue::recruitment::{
    Criterion, Recruiter, RecruitmentOptions, RecruitmentProblem, RecruitmentSolution,
};

const TORSO: &str = "../shared/data/mjcf/torso";
/// Budget for importing and preparing a model (s).
const BUDGET_S: f64 = 1.0;
/// MuJoCo 3.2.4 compiling the torso fragments (s), measured on the
/// development machine with scripts/mujoco_reference.py's wrapper.
const MUJOCO_COMPILE_S: f64 = 0.058;

/// Sites added to MyoTorso's sacrum in the large MJCF load.
const LARGE_SITES: usize = 250_000;
/// Bodies in the large OpenSim chain.
const LARGE_BODIES: usize = 10_000;
/// Goal for loading the 250 000-site MJCF (s).
const LARGE_MJCF_GOAL_S: f64 = 5.0;
/// Loading the 250 000-site MJCF before the fix (s): about 6 minutes.
const LARGE_MJCF_BEFORE_S: f64 = 360.0;
/// Loading the 10 000-body OpenSim chain before the fix (s).
const LARGE_OSIM_BEFORE_S: f64 = 3.6;

fn time<F: FnMut()>(n: usize, mut f: F) -> f64 {
    let start = Instant::now();
    for _ in 0..n {
        f();
    }
    start.elapsed().as_secs_f64() / n as f64
}

fn import(c: &mut Bench) {
    if !std::path::Path::new(TORSO).is_dir() {
        eprintln!("{TORSO} not found: nothing to benchmark");
        return;
    }
    let options = ImportOptions {
        nodes: vec![NodeSpec {
            name: "thorax_load".into(),
            body: "torso".into(),
            position_m: DVec3::new(0.15, 0.3, 0.0),
        }],
        ..Default::default()
    };
    c.bench_function("import MyoTorso (folder of fragments)", |b| {
        b.iter(|| black_box(resolve_with(TORSO, &options).is_ok()))
    });
    let model = match resolve_with(TORSO, &options) {
        Ok(i) => i.model,
        Err(e) => panic!("{e}"),
    };
    let q = match model.pose_from_degrees(&[("flex_extension".into(), -20.0)]) {
        Ok(q) => q,
        Err(e) => panic!("{e}"),
    };
    let load = NodeLoad {
        node: model.node_index("thorax_load").unwrap_or(0),
        force_n: DVec3::new(-60.0, 0.0, 0.0),
        torque_n_m: DVec3::ZERO,
        frame: LoadFrame::Global,
    };
    let state = MotionState::at_rest(q);
    c.bench_function("prepare MyoTorso equilibrium (216 wrapped paths)", |b| {
        b.iter(|| black_box(equilibrium(&model, &state, std::slice::from_ref(&load)).is_ok()))
    });
    let eq = match equilibrium(&model, &state, std::slice::from_ref(&load)) {
        Ok(e) => e,
        Err(e) => panic!("{e}"),
    };
    let base: Vec<f64> = model.muscles.iter().map(|m| m.strength_n).collect();
    let mut strengths = base.clone();
    let mut recruiter = match Recruiter::new(RecruitmentOptions {
        criterion: Criterion::Polynomial { p: 3.0 },
        ..Default::default()
    }) {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    };
    let mut solution = RecruitmentSolution::default();
    let mut step = 0usize;
    let mut solve_once = |strengths: &mut Vec<f64>, step: usize| -> (f64, u32) {
        let f = 1.0 - 1e-4 * (step % 1000) as f64;
        for (s, b) in strengths.iter_mut().zip(&base) {
            *s = b * f;
        }
        let problem = RecruitmentProblem {
            coordinate_names: &eq.coordinate_names,
            muscle_names: &eq.muscle_names,
            moment_arms_m: &eq.moment_arms_m,
            required_n_m: &eq.required_n_m,
            strengths_n: strengths,
            min_activities: &[],
        };
        if let Err(e) = recruiter.solve_into(&problem, &mut solution) {
            panic!("{e}");
        }
        (solution.objective, solution.iterations)
    };
    c.bench_function("recruit MyoTorso 3x216 p=3 (reused)", |b| {
        b.iter(|| {
            step += 1;
            black_box(solve_once(&mut strengths, step))
        })
    });

    // Own timing loops for the printed figures.
    let t_import = time(20, || {
        black_box(resolve_with(TORSO, &options).is_ok());
    });
    let t_prepare = time(200, || {
        black_box(equilibrium(&model, &state, std::slice::from_ref(&load)).is_ok());
    });
    let mut k = 0;
    let mut last = (0.0, 0);
    let t_recruit = time(500, || {
        k += 1;
        last = solve_once(&mut strengths, k);
    });
    let t_arm = time(20, || {
        black_box(
            import_mjcf(
                std::path::Path::new("tests/fixtures/myoarm.mjcf.toml"),
                &ImportOptions::default(),
            )
            .is_ok(),
        );
    });
    let t_osim = time(200, || {
        black_box(resolve("../shared/data/opensim/arm2dof_Millard.osim").is_ok());
    });
    println!("\nimport and preparation (ratio = reference time / our time):");
    println!(
        "  import MyoTorso (216 muscles, 18 joints)  {:8.2} ms -> {:6.0}x under the 1 s budget, {:5.1}x MuJoCo 3.2.4 compile (58 ms)",
        t_import * 1e3,
        BUDGET_S / t_import,
        MUJOCO_COMPILE_S / t_import
    );
    println!(
        "  import + prepare one equilibrium          {:8.2} ms -> {:6.0}x under the 1 s budget",
        (t_import + t_prepare) * 1e3,
        BUDGET_S / (t_import + t_prepare)
    );
    println!(
        "  prepare equilibrium (pose, ID, 216 paths) {:8.3} ms",
        t_prepare * 1e3
    );
    println!(
        "  recruit 3 x 216, p = 3, reused            {:8.3} ms ({} iterations last call)",
        t_recruit * 1e3,
        solution.iterations
    );
    println!(
        "  import MyoArm manifest (63 muscles)       {:8.2} ms",
        t_arm * 1e3
    );
    println!(
        "  import OpenSim arm2dof (6 muscles)        {:8.3} ms",
        t_osim * 1e3
    );
}

/// MyoTorso's fragments in `dir`, the chain with `n` extra sites on the sacrum.
fn write_large_mjcf(dir: &std::path::Path, n: usize) -> std::io::Result<()> {
    for entry in std::fs::read_dir(TORSO)? {
        let path = entry?.path();
        let Some(name) = path.file_name() else {
            continue;
        };
        let mut text = std::fs::read_to_string(&path)?;
        if name == "myotorso_chain.xml" {
            let anchor = "<body name=\"sacrum\"";
            let at = text.find(anchor).unwrap_or(0);
            let end = at + text[at..].find('>').map_or(0, |k| k + 1);
            let mut sites = String::with_capacity(n * 56);
            for k in 0..n {
                let x = (k % 1000) as f64 * 1e-4;
                sites.push_str(&format!(
                    "\n      <site name=\"bench_site_{k}\" pos=\"{x} 0.01 -0.02\"/>"
                ));
            }
            text.insert_str(end, &sites);
        }
        std::fs::write(dir.join(name), text)?;
    }
    Ok(())
}

/// The OpenSim arm with a chain of `n` bodies on pin joints after the humerus.
fn large_osim(n: usize) -> String {
    let text =
        std::fs::read_to_string("../shared/data/opensim/arm2dof_Millard.osim").unwrap_or_default();
    let mut bodies = String::new();
    let mut joints = String::new();
    for k in 0..n {
        let parent = if k == 0 {
            "/bodyset/humerus".to_string()
        } else {
            format!("/bodyset/chain{}", k - 1)
        };
        bodies.push_str(&format!(
            "<Body name=\"chain{k}\"><mass>0.1</mass><mass_center>0 -0.01 0</mass_center><inertia>1e-5 1e-5 1e-5 0 0 0</inertia></Body>\n"
        ));
        joints.push_str(&format!(
            "<PinJoint name=\"chain_joint{k}\"><socket_parent_frame>p{k}</socket_parent_frame><socket_child_frame>c{k}</socket_child_frame>\
<coordinates><Coordinate name=\"chain_q{k}\"><range>-1 1</range></Coordinate></coordinates>\
<frames><PhysicalOffsetFrame name=\"p{k}\"><socket_parent>{parent}</socket_parent><translation>0 -0.02 0</translation></PhysicalOffsetFrame>\
<PhysicalOffsetFrame name=\"c{k}\"><socket_parent>/bodyset/chain{k}</socket_parent></PhysicalOffsetFrame></frames></PinJoint>\n"
        ));
    }
    // Joints first: they come after the bodies in the file.
    let mut text = text;
    for (set, items) in [("<JointSet", joints), ("<BodySet", bodies)] {
        let at = text.find(set).unwrap_or(0);
        let at = at
            + text[at..]
                .find("<objects>")
                .map_or(0, |k| k + "<objects>".len());
        text.insert_str(at, &items);
    }
    text
}

/// One-shot loads of the large synthetic models.
fn large(_c: &mut Bench) {
    if !std::path::Path::new(TORSO).is_dir() {
        return;
    }
    let dir = match tempfile::tempdir() {
        Ok(d) => d,
        Err(e) => panic!("{e}"),
    };
    if let Err(e) = write_large_mjcf(dir.path(), LARGE_SITES) {
        panic!("{e}");
    }
    let bytes: u64 = std::fs::read_dir(dir.path())
        .into_iter()
        .flatten()
        .filter_map(|e| e.ok()?.metadata().ok())
        .map(|m| m.len())
        .sum();
    let start = Instant::now();
    let loaded = import_mjcf(dir.path(), &ImportOptions::default());
    let t_mjcf = start.elapsed().as_secs_f64();
    if let Err(e) = loaded {
        panic!("{e}");
    }
    let osim = large_osim(LARGE_BODIES);
    let name = dir.path().join("chain.osim");
    let start = Instant::now();
    let loaded = import_osim_text(&osim, &name, &ImportOptions::default());
    let t_osim = start.elapsed().as_secs_f64();
    match loaded {
        Ok(i) => assert_eq!(i.model.segments.len(), LARGE_BODIES + 3),
        Err(e) => panic!("{e}"),
    }
    println!("\nlarge models, one load each (ratio = time before the fix / our time):");
    println!(
        "  MyoTorso + {LARGE_SITES} sites ({:.1} MB)       {:8.3} s -> {:6.0}x the 360 s (6 min) before, goal {LARGE_MJCF_GOAL_S} s: {}",
        bytes as f64 / 1e6,
        t_mjcf,
        LARGE_MJCF_BEFORE_S / t_mjcf,
        if t_mjcf < LARGE_MJCF_GOAL_S { "met" } else { "MISSED" }
    );
    println!(
        "  OpenSim chain of {LARGE_BODIES} bodies ({:.1} MB)  {:8.3} s -> {:6.0}x the 3.6 s before",
        osim.len() as f64 / 1e6,
        t_osim,
        LARGE_OSIM_BEFORE_S / t_osim
    );
}

criterion_group! {
    name = benches;
    config = Bench::default()
        .warm_up_time(std::time::Duration::from_secs(1))
        .measurement_time(std::time::Duration::from_secs(2));
    targets = import, large
}
criterion_main!(benches);
