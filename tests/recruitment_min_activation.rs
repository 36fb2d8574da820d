//! Minimum activations as lower bounds of the recruitment: OpenSim's static
//! optimisation on `../shared/data/opensim/arm2dof_Millard.osim` (minimum
//! activation 0.01), closed forms, every criterion, the model file field, the
//! switch, the infeasibility diagnosis and a fatigue run past exhaustion.
// Index loops over parallel arrays (forces, floors, names) read best here.
#![allow(clippy::needless_range_loop)]

#[path = "recruitment_fixtures/mod.rs"]
mod fixtures;

use fixtures::*;
use myofatigue::dynamics::{equilibrium, MotionState};
use myofatigue::import::resolve_model;
use myofatigue::model::{model_to_toml, parse_model, Model, WriteOptions};
use myofatigue::recruitment::{
    solve, Criterion, Recruiter, RecruitmentError, RecruitmentOptions, RecruitmentProblem,
    RecruitmentSolution,
};
use myofatigue::sim::{SimConfig, Simulation};

const MILLARD: &str = "../shared/data/opensim/arm2dof_Millard.osim";
const MINACT0: &str = "../shared/data/opensim/arm2dof_Millard_minact0.osim";
const THELEN: &str = "../shared/data/opensim/arm2dof_Thelen.osim";

/// The OpenSim model at `path`, or `None` (with a notice) when the shared
/// data is absent.
fn opensim(path: &str) -> Option<Model> {
    if !std::path::Path::new(path).exists() {
        eprintln!("notice: {path} not found, skipping");
        return None;
    }
    Some(resolve_model(path).expect("import"))
}

/// The recruitment of `model`'s default loads (the file's 20 N at the hand)
/// at shoulder 0 deg, elbow 90 deg.
fn arm_solution(model: &Model, options: &RecruitmentOptions) -> RecruitmentSolution {
    let q = model
        .pose_from_degrees(&[("shoulder_flex".into(), 0.0), ("elbow_flex".into(), 90.0)])
        .expect("pose");
    let eq = equilibrium(model, &MotionState::at_rest(q), &model.default_loads).expect("eq");
    let strengths: Vec<f64> = model.muscles.iter().map(|m| m.strength_n).collect();
    let floors = model.min_activations();
    let problem = RecruitmentProblem {
        coordinate_names: &eq.coordinate_names,
        muscle_names: &eq.muscle_names,
        moment_arms_m: &eq.moment_arms_m,
        required_n_m: &eq.required_n_m,
        strengths_n: &strengths,
        min_activities: &floors,
    };
    let s = solve(&problem, options).expect("recruitment");
    assert!(
        s.residual_rel < RESIDUAL_LIMIT,
        "residual {:e}",
        s.residual_rel
    );
    s
}

/// OpenSim 4.6 static optimisation of `arm2dof_Millard.osim` at shoulder 0,
/// elbow 90 deg with the file's 20 N hand force (AnalyzeTool on a constant
/// motion, the model's force set, activation exponent 2, muscle physiology
/// off; on gives the same here, every fibre being at its optimal length at
/// this pose), converged (`optimizer_convergence_criterion` 1e-10): BIClong,
/// BRA, TRIlong, TRIlat, DELTant, DELTpost in N. The antagonists sit exactly
/// at 0.01 of their strength.
const OPENSIM_P2: [f64; 6] = [81.8928, 100.9278, 7.985, 6.243, 146.9391, 2.599];
/// The same with activation exponent 3.
const OPENSIM_P3: [f64; 6] = [78.0885, 106.2397, 7.985, 6.243, 149.1546, 2.599];
/// The antagonist forces quoted for OpenSim (TRIlong, TRIlat, DELTpost):
/// static optimisation at its default convergence criterion 1e-4, where the
/// interior-point optimiser stops with the bounded activations still inside
/// the bound (8.010, 6.308, 2.675 N; at 1e-6: 7.985, 6.244, 2.600 N).
const OPENSIM_QUOTED: [f64; 3] = [8.0, 6.3, 2.7];

/// The imported minimum activation of every muscle is OpenSim's 0.01:
/// Millard's `minimum_activation` (absent, its default) with `min_control`
/// 0.01; Thelen's `min_control` 0.01; the `_minact0` file's 0.
#[test]
fn opensim_minimum_activations_are_imported() {
    for (path, want) in [(MILLARD, 0.01), (THELEN, 0.01), (MINACT0, 0.0)] {
        let Some(model) = opensim(path) else { return };
        assert_eq!(model.muscles.len(), 6);
        for m in &model.muscles {
            assert_eq!(m.min_activation, want, "{path}: {}", m.name);
        }
    }
}

/// The OpenSim arm with minimum activation 0.01 reproduces OpenSim's static
/// optimisation: the antagonists at 7.985, 6.243, 2.599 N and the agonists
/// within 0.1 % of OpenSim's converged optimum, for p = 2 and p = 3. The
/// quoted 8.0, 6.3, 2.7 N (OpenSim's default convergence criterion) are met
/// within 1 % for TRIlong and TRIlat; DELTpost's 2.7 N is 3.7 % above its
/// exact floor 0.01 x 259.9 N, the interior-point optimiser's stopping
/// distance from the bound, so it is checked against the floor it converges
/// to instead (see `OPENSIM_QUOTED`).
#[test]
fn opensim_arm_antagonists_match_static_optimisation() {
    let Some(model) = opensim(MILLARD) else {
        return;
    };
    for (p, want) in [(2.0, OPENSIM_P2), (3.0, OPENSIM_P3)] {
        let s = arm_solution(&model, &options(Criterion::Polynomial { p }));
        for i in 0..6 {
            assert_rel(s.forces_n[i], want[i], 1e-3, ARM_MUSCLES[i]);
        }
        for (k, i) in [2, 3, 5].into_iter().enumerate() {
            assert_rel(s.activities[i], 0.01, 1e-12, ARM_MUSCLES[i]);
            let tolerance = if k < 2 { 1e-2 } else { 4e-2 };
            assert_rel(s.forces_n[i], OPENSIM_QUOTED[k], tolerance, ARM_MUSCLES[i]);
        }
    }
}

/// The `_minact0` file's results are unchanged (BIClong 78.256, BRA 96.744,
/// DELTant 139.455 N, extensors exactly 0), and switching the minimum
/// activation off on the 0.01 file gives the same forces to rounding.
#[test]
fn minact0_unchanged_and_switching_off_gives_the_old_result() {
    let (Some(minact0), Some(millard)) = (opensim(MINACT0), opensim(MILLARD)) else {
        return;
    };
    let opensim = [78.256, 96.744, 0.0, 0.0, 139.455, 0.0];
    let on = options(Criterion::Polynomial { p: 2.0 });
    let off = RecruitmentOptions {
        min_activation: false,
        ..on.clone()
    };
    let zero = arm_solution(&minact0, &on);
    for i in 0..6 {
        if opensim[i] == 0.0 {
            assert_eq!(zero.forces_n[i], 0.0, "{}", ARM_MUSCLES[i]);
        } else {
            assert_rel(zero.forces_n[i], opensim[i], 1e-3, ARM_MUSCLES[i]);
        }
    }
    let switched_off = arm_solution(&millard, &off);
    for i in 0..6 {
        assert!(
            (switched_off.forces_n[i] - zero.forces_n[i]).abs() <= 1e-9 * zero.forces_n[i].max(1.0),
            "{}: {} vs {}",
            ARM_MUSCLES[i],
            switched_off.forces_n[i],
            zero.forces_n[i]
        );
    }
    // Off, or floors all 0, is the solver without floors.
    let plain = solved(&arm_case(), &on);
    let zeros = solved(&arm_case().with_min_activities(&[0.0; 6]), &on);
    assert_eq!(plain.forces_n, zeros.forces_n);
    let ignored = solved(&arm_case().with_min_activities(&[0.2; 6]), &off);
    assert_eq!(plain.forces_n, ignored.forces_n);
}

/// One coordinate, two agonists and an antagonist held at its floor: the
/// agonists take the closed-form optimum for the moment plus the
/// antagonist's floor torque, for p = 2, 3 and 1.5, with and without a warm
/// start; a floor above an agonist's optimum holds it there.
#[test]
fn single_joint_floors_match_the_closed_form() {
    let arms = [0.04, 0.02, -0.03];
    let strengths = [800.0, 500.0, 600.0];
    let moment = 10.0;
    for p in [2.0, 3.0, 1.5] {
        let floors = [0.0, 0.0, 0.05];
        let case = Case::new(&["q"], &["a", "b", "x"], &arms, &[moment], &strengths)
            .with_min_activities(&floors);
        let s = solved(&case, &options(Criterion::Polynomial { p }));
        let f_x = floors[2] * strengths[2];
        let want = single_joint_optimum(&arms[..2], &strengths[..2], moment - arms[2] * f_x, p);
        assert_rel(s.forces_n[0], want[0], 1e-9, "a");
        assert_rel(s.forces_n[1], want[1], 1e-9, "b");
        assert_rel(s.forces_n[2], f_x, 1e-12, "x");
        // Muscle b's floor above its optimum: it stays at the floor, a takes
        // the rest.
        let floors = [0.0, 0.9, 0.05];
        let case = Case::new(&["q"], &["a", "b", "x"], &arms, &[moment], &strengths)
            .with_min_activities(&floors);
        let s = solved(&case, &options(Criterion::Polynomial { p }));
        let f_b = 0.9 * 500.0;
        assert_rel(s.forces_n[1], f_b, 1e-12, "b at floor");
        assert_rel(
            s.forces_n[0],
            (moment - arms[1] * f_b - arms[2] * f_x) / arms[0],
            1e-9,
            "a",
        );
    }
}

/// Every criterion (p = 2, 3, 1.5, min/max with and without the tie-break),
/// with the upper bound off and on, keeps every activity at or above its
/// floor on the arm and on random problems, balances the load, and (p
/// criteria) reaches the KKT-checked optimum; a reused recruiter (warm dual
/// Newton start) gives the fresh solver's forces.
#[test]
fn floors_hold_under_every_criterion_and_formulation() {
    let criteria = [
        Criterion::Polynomial { p: 2.0 },
        Criterion::Polynomial { p: 3.0 },
        Criterion::Polynomial { p: 1.5 },
        Criterion::MinMax,
    ];
    let mut rng = Lcg(7);
    let mut cases = vec![arm_case().with_min_activities(&[0.01; 6])];
    for seed in 0..6 {
        let case = synthetic_case(3, 12, seed);
        let floors: Vec<f64> = (0..12).map(|_| 0.05 * rng.next_f64()).collect();
        cases.push(case.with_min_activities(&floors));
    }
    for criterion in criteria {
        for upper_bound in [false, true] {
            for tie_break in [true, false] {
                if tie_break && criterion != Criterion::MinMax {
                    continue;
                }
                let opts = RecruitmentOptions {
                    criterion,
                    upper_bound,
                    minmax_tie_break: tie_break,
                    ..RecruitmentOptions::default()
                };
                for (c, case) in cases.iter().enumerate() {
                    let what =
                        format!("{criterion:?} bound {upper_bound} tie {tie_break} case {c}");
                    let s = solved(case, &opts);
                    for (i, (&a, &floor)) in
                        s.activities.iter().zip(&case.min_activities).enumerate()
                    {
                        assert!(
                            a >= floor - 1e-12,
                            "{what}: muscle {i} at {a} below {floor}"
                        );
                        if upper_bound {
                            assert!(a <= 1.0 + 1e-12, "{what}: muscle {i} at {a}");
                        }
                    }
                    if let Criterion::Polynomial { .. } = criterion {
                        assert!(s.refined, "{what}: not refined");
                    }
                    // The same problem solved again by a reused recruiter,
                    // from the warm state, gives the same forces (min/max:
                    // the same largest activity within the widest tie-break
                    // band, 1e-3: the warm tie-break keeps the 1e-7 band
                    // where a fresh solve may settle on a wider one,
                    // `TIE_BREAK_MARGINS`).
                    let mut recruiter = Recruiter::new(opts.clone()).expect("options");
                    recruiter.solve(&case.problem()).expect("first");
                    let again = recruiter.solve(&case.problem()).expect("again");
                    let scale = s.forces_n.iter().fold(1.0_f64, |m, f| m.max(f.abs()));
                    let differs = (0..s.forces_n.len())
                        .map(|i| (again.forces_n[i] - s.forces_n[i]).abs() / scale)
                        .fold(0.0, f64::max);
                    if criterion == Criterion::MinMax {
                        eprintln!("{what}: reused solver's forces differ by {differs:e}");
                        assert_rel(again.objective, s.objective, 1e-3, &what);
                    } else {
                        assert!(
                            differs <= 1e-7,
                            "{what}: reused solver differs by {differs:e}"
                        );
                    }
                }
            }
        }
    }
}

/// A simulation-like sequence: the arm's load and strengths change every
/// step; the reused recruiter takes the warm Newton path and agrees with a
/// fresh solve at every step, floors held.
#[test]
fn warm_started_steps_keep_the_floors() {
    let base = arm_case().with_min_activities(&[0.02; 6]);
    let opts = options(Criterion::Polynomial { p: 3.0 });
    let mut recruiter = Recruiter::new(opts.clone()).expect("options");
    let mut warm = 0;
    for step in 0..50 {
        let mut case = base.clone();
        let t = step as f64 * 0.02;
        case.required_n_m = vec![
            ARM_REQUIRED_N_M * (1.0 + t),
            ARM_REQUIRED_N_M * (1.0 + 0.5 * t),
        ];
        for (i, n) in case.strengths_n.iter_mut().enumerate() {
            *n *= 1.0 - 0.5 * t * (i as f64 + 1.0) / 6.0;
        }
        let reused = recruiter.solve(&case.problem()).expect("step");
        warm += usize::from(reused.warm_started);
        let fresh = solved(&case, &opts);
        for i in 0..6 {
            assert!(
                reused.activities[i] >= 0.02 - 1e-12,
                "step {step} muscle {i}"
            );
            assert!(
                (reused.forces_n[i] - fresh.forces_n[i]).abs() <= 1e-8 * fresh.forces_n[i].max(1.0),
                "step {step} muscle {i}: {} vs {}",
                reused.forces_n[i],
                fresh.forces_n[i]
            );
        }
    }
    assert!(warm > 40, "only {warm} warm-started steps");
}

/// A floor that makes a feasible problem infeasible is diagnosed as such:
/// an unloaded coordinate spanned only by flexors holds with zero forces,
/// but not with the flexors at a minimum activation; the error names the
/// coordinate and the minimum activation. With only one-sided loads too.
#[test]
fn infeasibility_from_floors_is_named() {
    // Coordinate q1 is loaded and balanced by a and b; q2 is unloaded and
    // spanned by b (positive) alone.
    let case = Case::new(
        &["q1", "q2"],
        &["a", "b"],
        &[0.03, 0.02, 0.0, 0.01],
        &[5.0, 0.0],
        &[500.0, 500.0],
    );
    let opts = options(Criterion::Polynomial { p: 2.0 });
    let s = solved(&case, &opts);
    assert_eq!(s.forces_n[1], 0.0);
    let floored = case.with_min_activities(&[0.0, 0.05]);
    match solve(&floored.problem(), &opts) {
        Err(RecruitmentError::Unbalanceable {
            coordinate, detail, ..
        }) => {
            assert_eq!(coordinate, "q2");
            assert!(detail.contains("minimum activation"), "{detail}");
        }
        other => panic!("expected an unbalanceable q2, got {other:?}"),
    }
    // An out-of-range floor is refused, naming the muscle.
    let bad = arm_case().with_min_activities(&[0.0, 1.0, 0.0, 0.0, 0.0, 0.0]);
    let e = solve(&bad.problem(), &opts).unwrap_err().to_string();
    assert!(e.contains("BRA") && e.contains("minimum activation"), "{e}");
}

/// Our model file reads and writes `min_activation`; a value outside
/// [0, 1) is refused with the file, line and muscle named.
#[test]
fn model_file_reads_writes_and_validates_min_activation() {
    let text = include_str!("fixtures/arm2dof.toml");
    let with = text.replacen(
        "name = \"BRA\"\n",
        "name = \"BRA\"\nmin_activation = 0.03\n",
        1,
    );
    let model = parse_model(&with, "arm2dof.toml").expect("parse");
    let bra = model.muscles.iter().find(|m| m.name == "BRA").expect("BRA");
    assert_eq!(bra.min_activation, 0.03);
    assert!(model
        .muscles
        .iter()
        .filter(|m| m.name != "BRA")
        .all(|m| m.min_activation == 0.0));
    let written = model_to_toml(&model, &WriteOptions::default());
    assert!(written.contains("min_activation = 0.03"), "{written}");
    let back = parse_model(&written, "written.toml").expect("reparse");
    assert_eq!(back.muscles, model.muscles);
    for bad in ["1.0", "-0.1", "1.5", "nan"] {
        let text = text.replacen(
            "name = \"BRA\"\n",
            &format!("name = \"BRA\"\nmin_activation = {bad}\n"),
            1,
        );
        let e = parse_model(&text, "bad_arm.toml").unwrap_err().to_string();
        assert!(
            e.contains("bad_arm.toml") && e.contains("BRA") && e.contains("min_activation"),
            "{bad}: {e}"
        );
    }
}

/// A fatigue run of the arm with every muscle at a minimum activation of
/// 0.01 runs past exhaustion (its load above what the fatigued muscles can
/// hold) to the end; every step keeps every activity at or above 0.01, whose
/// floor force falls with the strength F_cem.
#[test]
fn fatigue_run_with_floors_completes_past_exhaustion() {
    let text =
        include_str!("fixtures/arm2dof.toml").replace("f0_n =", "min_activation = 0.01\nf0_n =");
    let model = parse_model(&text, "arm2dof.toml").expect("parse");
    assert!(model.muscles.iter().all(|m| m.min_activation == 0.01));
    let mut config = SimConfig::elbow_isometric(90.0, 300.0);
    config.model = "tests/fixtures/arm2dof.toml".into();
    config.protocol.coordinate = "elbow_flex".into();
    config.protocol.node = "hand".into();
    config.dt_s = 0.5;
    let mut sim = Simulation::with_model(config, &model).expect("set-up");
    sim.run_to_end().expect("run");
    let history = sim.history();
    let last = history.last().expect("steps");
    let overloaded = last.fatigued.activity.iter().any(|&a| a > 1.0);
    assert!(
        overloaded,
        "not past exhaustion: {:?}",
        last.fatigued.activity
    );
    for record in history.range(f64::NEG_INFINITY, f64::INFINITY) {
        for (i, &a) in record.fatigued.activity.iter().enumerate() {
            assert!(a >= 0.01 - 1e-9, "t {} muscle {i}: {a}", record.t_s);
        }
    }
}

/// `simulate` and `solve` take `--min-activation on|off` and refuse other
/// values, naming the flag.
#[test]
fn cli_takes_the_min_activation_switch() {
    let bin = env!("CARGO_BIN_EXE_myofatigue");
    let run = |args: &[&str]| {
        std::process::Command::new(bin)
            .args(args)
            .output()
            .expect("runs")
    };
    for switch in ["on", "off"] {
        let o = run(&[
            "simulate",
            "--model",
            "arm",
            "--duration",
            "1",
            "--dt",
            "0.5",
            "--min-activation",
            switch,
            "--json",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let o = run(&["solve", "--min-activation", "maybe"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--min-activation"));
    let help = String::from_utf8_lossy(&run(&["solve", "--help"]).stdout).to_string();
    assert!(help.contains("--min-activation <on|off>"), "{help}");
}

/// The MJCF importer takes a limited `ctrlrange`'s lower end as the minimum
/// activation (the actuator's own, else its class default's); `0 1` (as in
/// MyoSuite) and an unlimited control give 0; a lower end of 1 or more is
/// refused, naming the actuator.
#[test]
fn mjcf_ctrlrange_lower_end_is_the_minimum_activation() {
    let base = include_str!("fixtures/mjcf_acc0.xml");
    let dir = std::env::temp_dir().join(format!("mf_minact_{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp folder");
    let import = |name: &str, text: &str| {
        let path = dir.join(name);
        std::fs::write(&path, text).expect("write");
        resolve_model(path.to_str().expect("path"))
    };
    let plain = import("plain.xml", base).expect("import");
    assert!(plain.muscles.iter().all(|m| m.min_activation == 0.0));
    let floored = base
        .replace(
            r#"<muscle ctrllimited="true" ctrlrange="0 1"/>"#,
            r#"<muscle ctrllimited="true" ctrlrange="0.02 1"/>"#,
        )
        .replace(
            r#"<general name="biarticular""#,
            r#"<general name="biarticular" ctrlrange="0.05 1""#,
        );
    let model = import("floored.xml", &floored).expect("import");
    let floor = |name: &str| {
        model
            .muscles
            .iter()
            .find(|m| m.name == name)
            .map(|m| m.min_activation)
    };
    assert_eq!(floor("flexor"), Some(0.02));
    assert_eq!(floor("biarticular"), Some(0.05));
    let unlimited = floored.replace(r#"ctrllimited="true""#, r#"ctrllimited="false""#);
    let model = import("unlimited.xml", &unlimited).expect("import");
    let flexor = model
        .muscles
        .iter()
        .find(|m| m.name == "flexor")
        .expect("flexor");
    assert_eq!(flexor.min_activation, 0.0);
    let bad = base.replace(
        r#"<general name="biarticular""#,
        r#"<general name="biarticular" ctrlrange="1 2""#,
    );
    let e = import("bad.xml", &bad).unwrap_err().to_string();
    assert!(e.contains("biarticular") && e.contains("ctrlrange"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The OpenSim arm hanging straight with its hand load along the arm needs
/// (almost) no moment: with minimum activations the antagonists pull
/// against each other at their floors and their moments cancel to
/// round-off. That is a solution, not an equilibrium error (the residual is
/// relative to the larger of the load and the muscle moments), so `solve`
/// and `render` succeed at the model's default pose.
#[test]
fn a_hanging_arm_with_minimum_activations_recruits_at_its_floors() {
    if opensim(MILLARD).is_none() {
        return;
    }
    let bin = env!("CARGO_BIN_EXE_myofatigue");
    let o = std::process::Command::new(bin)
        .args(["solve", "--model", MILLARD, "--json"])
        .output()
        .expect("runs");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{}{stdout}",
        String::from_utf8_lossy(&o.stderr)
    );
    let json: serde_json::Value = serde_json::from_str(&stdout).expect("json");
    let residual = json["residual"].as_f64().expect("residual");
    assert!(residual < 1e-8, "relative residual {residual}");
    let dir = std::env::temp_dir().join(format!("mf_hanging_{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp folder");
    let png = dir.join("arm.png");
    let o = std::process::Command::new(bin)
        .args(["render", "--model", MILLARD, "--size", "160x120", "--out"])
        .arg(&png)
        .output()
        .expect("runs");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(!stderr.contains("warning"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}
