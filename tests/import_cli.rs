//! `myofatigue model info` and `model convert` on imported models, and
//! `solve` taking any model kind through `--model`.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_myofatigue"))
}

fn present(p: &str) -> bool {
    if std::path::Path::new(p).exists() {
        true
    } else {
        eprintln!("{p} not found: skipping");
        false
    }
}

/// `model info --json` on MyoTorso lists 216 muscles, each with name,
/// strength, region, length and moment arms keyed by the three independent
/// coordinates, the coupled coordinates with their drivers, and what was
/// not supported.
#[test]
fn model_info_json_lists_muscles_with_moment_arms_about_independent_coordinates() {
    if !present("../shared/data/mjcf/torso") {
        return;
    }
    let out = bin()
        .args([
            "model",
            "info",
            "../shared/data/mjcf/torso",
            "--json",
            "--pose",
            "flex_extension=-20",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let muscles = v["muscles"].as_array().unwrap();
    assert_eq!(muscles.len(), 216);
    for m in muscles {
        assert!(m["name"].is_string() && m["strength_n"].as_f64().unwrap() > 0.0);
        assert!(m["region"].is_string() && m["length_m"].as_f64().unwrap() > 0.0);
        let arms = m["moment_arms_m"].as_object().unwrap();
        assert_eq!(
            arms.keys().collect::<Vec<_>>(),
            ["axial_rotation", "flex_extension", "lat_bending"]
        );
    }
    let coords = v["coordinates"].as_array().unwrap();
    let l45 = coords.iter().find(|c| c["name"] == "L4_L5_FE").unwrap();
    assert_eq!(l45["role"], "coupled");
    assert_eq!(l45["driver"], "flex_extension");
    assert_eq!(v["independent_coordinates"].as_array().unwrap().len(), 3);
    assert!(v["unsupported"]
        .as_array()
        .unwrap()
        .iter()
        .any(|u| u.as_str().unwrap().contains("myohead")));
}

/// The text form names segments, coordinates (independent, coupled,
/// locked), regions and muscles; an unknown or a coupled pose coordinate is
/// an error.
#[test]
fn model_info_text_and_bad_pose() {
    let out = bin()
        .args([
            "model",
            "info",
            "tests/fixtures/osim_features.osim",
            "--pose",
            "knee_angle=-60",
        ])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success());
    for needle in [
        "segments:",
        "coordinates:",
        "knee_translation1",
        "coupled (constraint)",
        "regions:",
        "vasti",
        "not supported",
        "PathActuator",
    ] {
        assert!(text.contains(needle), "'{needle}' missing in:\n{text}");
    }
    let out = bin()
        .args([
            "model",
            "info",
            "tests/fixtures/osim_features.osim",
            "--pose",
            "hip=10",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown coordinate 'hip'"));
    let out = bin()
        .args([
            "model",
            "info",
            "tests/fixtures/osim_features.osim",
            "--pose",
            "mtp_angle=10",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("follows 'ankle_angle'"));
}

/// `model convert` writes a TOML that `model info` and `solve` read, and
/// `solve` takes the OpenSim file itself, giving OpenSim's static
/// optimisation at p = 2 with the file's hand load: BIClong 81.893 N with the
/// file's minimum activation 0.01 (OpenSim converged), 78.256 N with
/// `--min-activation off` (OpenSim on the `_minact0` file); the converted
/// TOML keeps the minimum activation.
#[test]
fn convert_writes_a_model_solve_reads_and_solve_takes_osim_directly() {
    if !present("../shared/data/opensim/arm2dof_Millard.osim") {
        return;
    }
    let dir = std::env::temp_dir().join(format!("mf_cli_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out_file = dir.join("arm2dof.toml");
    let out = bin()
        .args([
            "model",
            "convert",
            "../shared/data/opensim/arm2dof_Millard.osim",
            "--out",
        ])
        .arg(&out_file)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let models = [
        out_file.to_str().unwrap(),
        "../shared/data/opensim/arm2dof_Millard.osim",
    ];
    for (model, (switch, want)) in models
        .into_iter()
        .flat_map(|m| [(m, ("on", 81.893)), (m, ("off", 78.256))])
    {
        let out = bin()
            .args([
                "solve",
                "--model",
                model,
                "--pose",
                "shoulder_flex=0,elbow_flex=90",
                "--criterion",
                "poly:2",
                "--min-activation",
                switch,
                "--json",
            ])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let bic = v["muscles"]
            .as_array()
            .unwrap()
            .iter()
            .find(|m| m["name"] == "BIClong")
            .unwrap();
        let f = bic["force_n"].as_f64().unwrap();
        assert!((f - want).abs() < 1e-3 * want, "{model} {switch}: {f}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
