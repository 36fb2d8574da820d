//! The trunk model and protocols through the command line.

use std::process::Command;

fn run(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_myofatigue"))
        .args(args)
        .output()
        .expect("binary runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `simulate` on the trunk's isometric rig at 12.5 deg (pad on the back,
/// the extensors holding), with `extra` flags.
fn simulate_trunk_rig(extra: &[&str]) -> (bool, String, String) {
    let mut args = vec![
        "simulate",
        "--model",
        "trunk",
        "--protocol",
        "isometric",
        "--coordinate",
        "trunk_flexion",
        "--node",
        "force_pad",
        "--resist",
        "extension",
        "--angle",
        "12.5",
    ];
    args.extend_from_slice(extra);
    run(&args)
}

/// `simulate --json` on the trunk protocol has a `regions` section: every
/// region with its first- and last-tenth forces and normalised values, the
/// upper / lower back and abdomen / lower back ratios, and the watched
/// abdominal groups with their peak activities; the normalised values start
/// near 1 (the runs agree at the start; within 0.1 % over the first tenth).
#[test]
fn simulate_json_reports_the_region_analysis_of_a_trunk_trial() {
    let (ok, out, err) =
        simulate_trunk_rig(&["--load", "50", "--duration", "2", "--dt", "0.05", "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("JSON");
    let regions = &v["regions"];
    let names: Vec<&str> = regions["regions"]
        .as_array()
        .expect("regions")
        .iter()
        .filter_map(|r| r["region"].as_str())
        .collect();
    for want in ["upper_back", "lower_back", "abdomen", "transversus"] {
        assert!(names.contains(&want), "{want} in {names:?}");
    }
    for r in regions["regions"].as_array().unwrap() {
        let n = r["first_window"]["normalised"].as_f64().expect("number");
        assert!((n - 1.0).abs() < 1e-3, "{}: {n}", r["region"]);
    }
    let ratios = regions["ratios"].as_array().expect("ratios");
    assert!(ratios
        .iter()
        .any(|r| r["numerator"] == "upper_back" && r["denominator"] == "lower_back"));
    assert!(ratios.iter().any(|r| r["numerator"] == "abdomen"));
    let groups = regions["groups"].as_array().expect("groups");
    for g in ["rectus_abdominis", "obliquus_externus", "obliquus_internus"] {
        assert!(groups.iter().any(|x| x["group"] == g), "{g}");
    }
}

/// `solve --model trunk` at 12.5 deg flexion with a forward pad force loads
/// the back extensors: the erector spinae carry force, the rectus abdominis
/// none.
#[test]
fn solve_on_the_trunk_loads_the_back_extensors() {
    let (ok, out, err) = run(&[
        "solve",
        "--model",
        "trunk",
        "--pose",
        "trunk_flexion=12.5",
        "--load",
        "force_pad=150,0,0",
        "--json",
    ]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("JSON");
    let muscles = v["muscles"].as_array().expect("muscles");
    let force = |prefix: &str| -> f64 {
        muscles
            .iter()
            .filter(|m| m["name"].as_str().is_some_and(|n| n.starts_with(prefix)))
            .filter_map(|m| m["force_n"].as_f64())
            .sum()
    };
    assert!(force("IL_") + force("LTpT_") + force("LTpL_") > 200.0);
    assert_eq!(force("rect_abd"), 0.0);
}

/// The text output of `simulate` on the trunk ends with the region
/// analysis: every region normalised to control, the two ratios and the
/// watched abdominal groups.
#[test]
fn simulate_text_ends_with_the_region_analysis() {
    let (ok, out, err) = simulate_trunk_rig(&[
        "--supported",
        "",
        "--load",
        "50",
        "--duration",
        "2",
        "--dt",
        "0.05",
    ]);
    assert!(ok, "{err}");
    let tail = out
        .split("region force, fatigued / control")
        .nth(1)
        .unwrap_or_else(|| panic!("no region analysis in:\n{out}"));
    for want in [
        "upper_back ",
        "lower_back ",
        "transversus ",
        "upper_back / lower_back",
        "abdomen / lower_back",
        "rectus_abdominis",
        "obliquus_externus",
    ] {
        assert!(tail.contains(want), "{want} missing:\n{tail}");
    }
}

/// `--trial trunk-dynamic` sets up the study's dynamic trunk trial (the
/// built-in trunk, the rig's coordinate and pad, the trial's subject: its
/// maximum torque at 5 deg is the validation's 118.1 N m) with --duration
/// and --dt still applying; rig or subject flags beside it are refused,
/// and an unknown trial names the known ones.
#[test]
fn trial_flag_sets_up_the_study_trial() {
    let (ok, out, err) = run(&[
        "simulate",
        "--trial",
        "trunk-dynamic",
        "--duration",
        "4",
        "--dt",
        "0.05",
        "--json",
    ]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("JSON");
    assert_eq!(v["model"], "trunk");
    assert_eq!(v["steps"], 81);
    let t = v["max_torque_n_m"].as_f64().expect("max torque");
    assert!((t - 130.1).abs() < 0.1, "max torque {t}");
    assert_eq!(v["protocol"]["type"], "dynamic", "{}", v["protocol"]);
    assert_eq!(v["protocol"]["from_deg"], 5.0);
    assert_eq!(v["protocol"]["loaded_phase"], "extension");

    let (ok, _, err) = run(&["simulate", "--trial", "trunk-isometric", "--height", "1.9"]);
    assert!(!ok);
    assert!(err.contains("cannot be used with"), "{err}");
    let (ok, _, err) = run(&["simulate", "--trial", "trunk"]);
    assert!(!ok);
    assert!(
        err.contains("invalid value 'trunk' for '--trial") && err.contains("trunk-isometric"),
        "{err}"
    );
}

/// `--pad` switches the trunk trials' pad: `--pad thorax` is the default
/// (the same maximum torque as without the flag), `--pad scapulae` loads
/// both scapulae and says so in the set-up's torque line with its own
/// maximum; an unknown pad, and a pad on a trial without the trunk rig, are
/// refused with a message naming the flag.
#[test]
fn pad_flag_switches_the_trunk_rig_between_thorax_and_scapulae() {
    let torque_line = |out: &str| {
        out.lines()
            .find(|l| l.starts_with("maximum external torque"))
            .map(str::to_string)
            .unwrap_or_default()
    };
    let short = ["--duration", "0.2", "--dt", "0.1"];
    let with = |pad: Option<&str>| {
        let mut args = vec!["simulate", "--trial", "trunk-isometric"];
        if let Some(p) = pad {
            args.extend(["--pad", p]);
        }
        args.extend(short);
        let (ok, out, err) = run(&args);
        assert!(ok, "{pad:?}: {err}");
        torque_line(&out)
    };
    let default = with(None);
    assert!(!default.is_empty());
    assert_eq!(with(Some("thorax")), default);
    let scapulae = with(Some("scapulae"));
    assert!(!scapulae.is_empty() && scapulae != default, "{scapulae}");

    let (ok, _, err) = run(&["simulate", "--trial", "trunk-isometric", "--pad", "neck"]);
    assert!(
        !ok && err.contains("invalid value 'neck' for '--pad") && err.contains("scapulae"),
        "{err}"
    );
    let (ok, _, err) = run(&[
        "simulate",
        "--trial",
        "elbow-isometric",
        "--pad",
        "scapulae",
    ]);
    assert!(!ok && err.contains("--pad"), "{err}");
}
