//! The `solve`, `simulate` and `validate` commands as users call them.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_myofatigue"))
}

fn run(args: &[&str]) -> (bool, String, String) {
    let out = bin().args(args).output().expect("binary runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `solve` on the fixture prints OpenSim's p = 3 forces in its table.
#[test]
fn solve_prints_a_table_of_forces() {
    let (ok, out, _) = run(&[
        "solve",
        "--model",
        "tests/fixtures/arm2dof.toml",
        "--criterion",
        "poly:3",
    ]);
    assert!(ok);
    let line = out
        .lines()
        .find(|l| l.starts_with("BIClong"))
        .expect("BIClong row");
    assert!(line.contains("74.60"), "{line}");
    assert!(out.contains("status: solved"));
}

/// `solve --json` gives status, residual and a muscles list of name,
/// force_n and activity; `--force` overrides the default loads.
#[test]
fn solve_json_has_status_residual_and_muscles() {
    let (ok, out, err) = run(&[
        "solve",
        "--model",
        "tests/fixtures/arm2dof.toml",
        "--pose",
        "shoulder_flex=0,elbow_flex=90",
        "--force",
        "hand=0,-20,0",
        "--criterion",
        "poly:2",
        "--json",
    ]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("json");
    assert_eq!(v["status"], "solved");
    assert!(v["residual"].as_f64().unwrap() < 1e-8);
    let muscles = v["muscles"].as_array().unwrap();
    assert_eq!(muscles.len(), 6);
    let bra = muscles.iter().find(|m| m["name"] == "BRA").unwrap();
    assert!((bra["force_n"].as_f64().unwrap() - 96.744).abs() < 0.1);
    assert!(bra["activity"].as_f64().is_some());
}

/// Bad flags, bad values and bad files fail with one clear line and a
/// non-zero exit; values the parser checks (criterion, named values) fail
/// in the parser, whose message names the flag and the value on its first
/// line (and lists the possible values of a named one).
#[test]
fn bad_input_fails_with_one_clear_line() {
    let cases: [(&[&str], &str); 4] = [
        (&["solve", "--pose", "knee=10"], "knee"),
        (&["solve", "--force", "foot=0,0,1"], "no node 'foot'"),
        (&["solve", "--load", "foot=0,0,1"], "no node 'foot'"),
        (
            &["solve", "--model", "no/such/file.toml"],
            "no/such/file.toml",
        ),
    ];
    for (args, needle) in cases {
        let (ok, _, err) = run(args);
        assert!(!ok, "{args:?} succeeded");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert_eq!(
            err.trim().lines().count(),
            1,
            "{args:?}: more than one line: {err}"
        );
    }
    let parser_cases: [(&[&str], &str); 3] = [
        (
            &["solve", "--criterion", "poly:0.5"],
            "invalid value 'poly:0.5' for '--criterion",
        ),
        (
            &["solve", "--criterion", "l2"],
            "invalid value 'l2' for '--criterion",
        ),
        (
            &["simulate", "--protocol", "swim"],
            "invalid value 'swim' for '--protocol",
        ),
    ];
    for (args, needle) in parser_cases {
        let (ok, _, err) = run(args);
        assert!(!ok, "{args:?} succeeded");
        let first = err.lines().next().unwrap_or_default();
        assert!(first.contains(needle), "{args:?}: {err}");
    }
    let (_, _, err) = run(&["solve", "--criterion", "poly:0.5"]);
    assert!(err.contains("exponent must be > 1"), "{err}");
    let (_, _, err) = run(&["solve", "--criterion", "l2"]);
    assert!(err.contains("unknown criterion"), "{err}");
    let (_, _, err) = run(&["simulate", "--protocol", "swim"]);
    assert!(
        err.contains("possible values") && err.contains("isometric"),
        "{err}"
    );
    let (ok, _, err) = run(&["solve", "--frobnicate"]);
    assert!(!ok && err.contains("--frobnicate"));
}

/// `--help` documents every flag of `solve`.
#[test]
fn solve_help_documents_every_flag() {
    let (ok, out, _) = run(&["solve", "--help"]);
    assert!(ok);
    for flag in [
        "--model",
        "--pose",
        "--force",
        "--criterion",
        "--upper-bound",
        "--min-activation",
        "--json",
    ] {
        assert!(out.contains(flag), "{flag} missing from help");
    }
}

/// `simulate --json` summarises duration, steps and per muscle the start
/// and end activity and F_cem/F_max of both runs; `--out` with `--layout
/// wide` writes a CSV with one row per step.
#[test]
fn simulate_json_summary_and_csv_output() {
    let dir = std::env::temp_dir().join(format!("myofatigue-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("run.csv");
    let (ok, out, err) = run(&[
        "simulate",
        "--model",
        "arm",
        "--protocol",
        "isometric",
        "--load",
        "50",
        "--angle",
        "90",
        "--duration",
        "10",
        "--fatigue",
        "study",
        "--dt",
        "0.05",
        "--json",
        "--layout",
        "wide",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("json");
    assert_eq!(v["steps"], 201);
    assert!((v["duration_s"].as_f64().unwrap() - 10.0).abs() < 1e-9);
    let bra = v["muscles"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["name"] == "BRA")
        .unwrap();
    let end = bra["fatigued"]["end_strength_fraction"].as_f64().unwrap();
    assert!(end < 1.0 && end > 0.9, "{end}");
    assert_eq!(
        bra["control"]["end_strength_fraction"].as_f64().unwrap(),
        1.0
    );
    assert!(
        bra["fatigued"]["end_activity"].as_f64().unwrap()
            > bra["fatigued"]["start_activity"].as_f64().unwrap()
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 202);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `validate` prints the study's published figures beside ours (elbow and trunk).
#[test]
fn validate_prints_published_and_simulated_figures() {
    let (ok, out, err) = run(&["validate", "--dt", "0.05"]);
    assert!(ok, "{err}");
    assert!(out.contains("## Elbow study"));
    assert!(out.contains("| 30 % | 2.44 min |") && out.contains("| 60 % | 1.10 min |"));
    assert!(out.contains("published 100.7 %") && out.contains("published 89.3 %"));
    assert!(out.contains("## Trunk study") && out.contains("Abdominal co-activation"));
    assert!(out.matches("**Differences").count() == 3);
}

/// A measured boundary-condition file drives the simulation: the elbow
/// follows the file's angle and the force at the node its force column.
#[test]
fn simulate_runs_measured_boundary_conditions() {
    let dir = std::env::temp_dir().join(format!("myofatigue-bc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bc = dir.join("bc.csv");
    let mut text = String::from("time_s,elbow_flexion_deg,force_n\n");
    for i in 0..=500 {
        let t = i as f64 / 100.0;
        text.push_str(&format!("{t},{},{}\n", 80.0 + 4.0 * t, 50.0 + 10.0 * t));
    }
    std::fs::write(&bc, text).unwrap();
    let csv = dir.join("run.csv");
    let (ok, _, err) = run(&[
        "simulate",
        "--protocol",
        "measured",
        "--bc",
        bc.to_str().unwrap(),
        "--dt",
        "0.1",
        "--layout",
        "wide",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let rows: Vec<Vec<String>> = std::fs::read_to_string(&csv)
        .unwrap()
        .lines()
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    let col = |name: &str| rows[0].iter().position(|c| c == name).unwrap();
    let (elbow, fy) = (col("elbow_flexion_deg"), col("load_fy_n"));
    let last = rows.last().unwrap();
    assert_eq!(rows.len(), 52);
    assert!(
        (last[elbow].parse::<f64>().unwrap() - 100.0).abs() < 0.5,
        "{}",
        last[elbow]
    );
    let fy_end: f64 = last[fy].parse().unwrap();
    assert!(fy_end < -90.0 && fy_end > -101.0, "{fy_end}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `simulate --mvc-force N` sets the strength factor so that the model's
/// maximum force at the load node is N: the printed maximum torque is N
/// times the lever (0.15 m distal of the elbow, scaled with the subject's
/// forearm: 64-67 N m for 430.75 N), also with `--trial`; it cannot be
/// combined with --strength-factor, and an impossible force is an error
/// naming the flag.
#[test]
fn simulate_calibrates_the_strength_factor_to_a_measured_force() {
    for extra in [&[][..], &["--trial", "elbow-isometric"][..]] {
        let mut args = vec!["simulate", "--mvc-force", "430.75", "--duration", "0.1"];
        args.extend_from_slice(extra);
        let (ok, out, err) = run(&args);
        assert!(ok, "{err}");
        assert!(err.contains("is 430.75 N"), "{err}");
        let torque: f64 = out
            .lines()
            .find_map(|l| {
                l.strip_prefix("maximum external torque about elbow_flexion at 90.0 deg: ")
            })
            .and_then(|t| t.trim_end_matches(" N m").parse().ok())
            .expect("maximum torque line");
        assert!((64.0..67.0).contains(&torque), "{torque} N m");
    }
    let (ok, _, err) = run(&["simulate", "--mvc-force", "400", "--strength-factor", "2"]);
    assert!(!ok && err.contains("--strength-factor"), "{err}");
    let (ok, _, err) = run(&["simulate", "--mvc-force=0", "--duration", "0.1"]);
    assert!(!ok && err.contains("--mvc-force 0"), "{err}");
}
