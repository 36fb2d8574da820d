//! The `myofatigue fatigue` subcommand, run as a binary.

use std::process::{Command, Output};

fn fatigue(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_myofatigue"))
        .arg("fatigue")
        .args(args)
        .output()
        .expect("the binary runs")
}

/// The number on the `endurance time: X s` line, if any.
fn endurance_time_s(text: &str) -> Option<f64> {
    let line = text
        .lines()
        .find(|line| line.starts_with("endurance time: "))?;
    line.trim_start_matches("endurance time: ")
        .trim_end_matches(" s")
        .parse()
        .ok()
}

/// Each model prints a table and its endurance time for a 50 % elbow hold,
/// matching its closed form: study `(1 - 0.5) / (a 0.5)` = 314.3 s (1 %), Ma 2009
/// `60 ln 2 / 0.5` = 83.2 s (1 %), 3CC-r `-ln(1 - R / F) / R` = 115.7 s
/// (3 %); `none` says the target was never lost.
#[test]
fn fatigue_command_prints_endurance_time_for_each_model() {
    let cases = [
        ("study", Some((1.0 - 0.5) / (0.003182 * 0.5)), 0.01),
        ("ma2009", Some(60.0 * 2.0_f64.ln() / 0.5), 0.01),
        (
            "3cc-r",
            Some(-(1.0 - 0.00094_f64 / 0.00912).ln() / 0.00094),
            0.03,
        ),
        ("none", None, 0.0),
    ];
    for (model, expected, tolerance) in cases {
        let output = fatigue(&[
            "--fatigue",
            model,
            "--joint",
            "elbow",
            "--target",
            "0.5",
            "--duration",
            "400",
        ]);
        let stdout = String::from_utf8_lossy(&output.stdout);
        assert!(
            output.status.success(),
            "{model}: {}",
            String::from_utf8_lossy(&output.stderr)
        );
        assert!(
            stdout.contains("capacity") && stdout.contains("sof_%"),
            "{model}: table header missing\n{stdout}"
        );
        match expected {
            Some(expected) => {
                let got = endurance_time_s(&stdout)
                    .unwrap_or_else(|| panic!("{model}: no endurance time\n{stdout}"));
                assert!(
                    (got - expected).abs() <= tolerance * expected,
                    "{model}: {got} vs {expected}"
                );
            }
            None => assert!(
                stdout.contains("endurance time: not reached within 400 s"),
                "{model}\n{stdout}"
            ),
        }
        let rows = stdout
            .lines()
            .filter(|line| line.trim_start().starts_with(|c: char| c.is_ascii_digit()))
            .count();
        assert!(
            (20..=22).contains(&rows),
            "{model}: {rows} table rows, about 20 expected"
        );
    }
}

/// `--params` reaches the model: a doubled k halves Ma 2009's endurance time.
#[test]
fn fatigue_command_applies_params() {
    let output = fatigue(&[
        "--fatigue",
        "ma2009",
        "--params",
        "k=2",
        "--target",
        "0.5",
        "--duration",
        "100",
    ]);
    assert!(output.status.success());
    let got =
        endurance_time_s(&String::from_utf8_lossy(&output.stdout)).expect("an endurance time");
    let expected = 60.0 * 2.0_f64.ln() / (2.0 * 0.5);
    assert!(
        (got - expected).abs() <= 0.01 * expected,
        "{got} vs {expected}"
    );
}

/// An unknown parameter key fails with a non-zero exit and a one-line
/// message that names the key, without a panic.
#[test]
fn fatigue_command_rejects_unknown_param_key_in_one_line() {
    for model in ["study", "ma2009", "3cc-r", "none"] {
        let output = fatigue(&["--fatigue", model, "--params", "bogus=1"]);
        assert!(!output.status.success(), "{model}: must fail");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(
            stderr.trim_end().lines().count(),
            1,
            "{model}: one line expected:\n{stderr}"
        );
        assert!(stderr.contains("`bogus`"), "{model}: {stderr}");
        assert!(!stderr.contains("panicked"), "{model}: {stderr}");
    }
}

/// `--csv --every N` prints a header and every N-th step plus the last one;
/// the endurance time goes to stderr so stdout stays CSV.
#[test]
fn fatigue_command_csv_prints_every_nth_step() {
    let output = fatigue(&[
        "--fatigue",
        "3cc-r",
        "--target",
        "0.5",
        "--duration",
        "10",
        "--dt",
        "0.01",
        "--csv",
        "--every",
        "100",
    ]);
    assert!(output.status.success());
    let stdout = String::from_utf8_lossy(&output.stdout);
    let mut lines = stdout.lines();
    assert_eq!(
        lines.next(),
        Some("t_s,force_n,f_cem_n,capacity_fraction,activity,sof_percent,ma,mr,mf")
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 11, "steps 0, 100, ..., 1000");
    for row in &rows {
        assert_eq!(row.split(',').count(), 9, "{row}");
    }
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("endurance time: not reached within 10 s"),
        "{stderr}"
    );
}

/// Bad numbers on the command line (unknown joint, zero step) fail with a
/// non-zero exit and no panic.
#[test]
fn fatigue_command_rejects_bad_options() {
    for args in [
        vec!["--joint", "wrist"],
        vec!["--dt", "0"],
        vec!["--fatigue", "xia"],
        vec!["--every", "0"],
    ] {
        let output = fatigue(&args);
        assert!(!output.status.success(), "{args:?}");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}
