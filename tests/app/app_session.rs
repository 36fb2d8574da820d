//! Workbench sessions: saving and loading round-trips exactly, a bad file
//! changes nothing, and a restored session re-simulates to the same history.

use std::path::{Path, PathBuf};

use myofatigue::app::{ColorChoice, NoticeKind, RunsShown, Session, SessionError, Workbench};
use myofatigue::import::ModelSource;
use myofatigue::sim::SimConfig;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("myofatigue-app-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// A workbench on a 2 s isometric trial, stepped to 0.5 s, with a
/// selection and non-default view settings.
fn stepped_workbench() -> Workbench {
    let mut wb = Workbench::new(SimConfig::elbow_isometric(45.0, 2.0)).expect("set-up");
    wb.step_now(50).expect("steps");
    assert!(wb.select_muscle_by_name("BIClong"));
    let v = wb.view_mut();
    v.color = ColorChoice::Strength;
    v.runs = RunsShown::SideBySide;
    v.plotted_muscles = vec!["BRA".into(), "BIClong".into()];
    v.scrub_time_s = Some(0.25);
    wb
}

/// Save then load gives back a session equal in every field (every f64 of
/// the history bit for bit), and saving the loaded session writes the same
/// bytes again.
#[test]
fn a_saved_session_loads_back_exactly() {
    let dir = temp_dir("roundtrip");
    let path = dir.join("s.json");
    let mut wb = stepped_workbench();
    let before = wb.session();
    wb.save_session(&path).expect("save");
    let (loaded, sim) = Session::load(&path).expect("load");
    assert!(loaded == before, "the loaded session differs");
    assert_eq!(loaded.history.len(), 51);
    assert_eq!(sim.config(), &before.config);
    let again = dir.join("again.json");
    loaded.save(&again).expect("save again");
    assert_eq!(
        std::fs::read(&path).expect("read"),
        std::fs::read(&again).expect("read")
    );
    let restored = Workbench::from_session(loaded, sim);
    assert!(
        restored.session() == before,
        "the restored workbench differs"
    );
    assert_eq!(
        restored.selected_muscle(),
        restored.history().muscle_index("BIClong")
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A restored session shows the saved history, re-simulates up to its end
/// on demand and then shows an identical history of its own.
#[test]
fn a_restored_session_re_simulates_to_the_same_history() {
    let dir = temp_dir("catchup");
    let path = dir.join("s.json");
    let mut wb = stepped_workbench();
    wb.save_session(&path).expect("save");
    let saved = wb.history().clone();
    let (session, sim) = Session::load(&path).expect("load");
    let mut restored = Workbench::from_session(session, sim);
    assert_eq!(
        restored.simulation().history().len(),
        0,
        "not yet re-simulated"
    );
    assert_eq!(
        restored.history(),
        &saved,
        "the saved history is shown meanwhile"
    );
    restored.catch_up_now().expect("catch up");
    assert!(
        restored.simulation().history() == &saved,
        "re-simulated history differs"
    );
    assert!(
        restored
            .notice()
            .is_none_or(|n| n.kind != NoticeKind::Error),
        "{:?}",
        restored.notice()
    );
    let n = restored.step_now(3).expect("step on");
    assert_eq!((n, restored.history().len()), (3, 54));
    let _ = std::fs::remove_dir_all(&dir);
}

fn write(path: &Path, text: &str) {
    std::fs::write(path, text).expect("write fixture");
}

/// Truncated JSON, a JSON file of another kind, a history of another model
/// and a missing file are each refused with an error that names the file
/// (and the line for malformed JSON), as are a measured protocol whose
/// series are shorter than its times and a camera behind its target; the
/// workbench keeps its session and shows the error.
#[test]
fn a_bad_session_file_changes_nothing_and_says_why() {
    let dir = temp_dir("bad");
    let mut wb = stepped_workbench();
    let good = dir.join("good.json");
    wb.save_session(&good).expect("save");
    let text = std::fs::read_to_string(&good).expect("read");

    let truncated = dir.join("truncated.json");
    write(&truncated, &text[..text.len() / 2]);
    let other_kind = dir.join("history.json");
    wb.export_history(&other_kind).expect("export");
    let renamed = dir.join("renamed.json");
    let mut v: serde_json::Value = serde_json::from_str(&text).expect("json");
    v["history"]["muscle_names"][0] = "NOT_A_MUSCLE".into();
    write(&renamed, &v.to_string());
    let short_record = dir.join("short.json");
    let mut v: serde_json::Value = serde_json::from_str(&text).expect("json");
    v["history"]["records"][3]["fatigued"]["activity"]
        .as_array_mut()
        .expect("activity array")
        .pop();
    write(&short_record, &v.to_string());
    // A measured protocol whose angle series is shorter than its times:
    // the first step would have sampled past its end.
    let short_boundary = dir.join("short_boundary.json");
    let mut v: serde_json::Value = serde_json::from_str(&text).expect("json");
    v["config"]["protocol"]["kind"] = serde_json::json!({
        "type": "measured",
        "source": "bc.csv",
        "coordinates": ["elbow_flexion"],
        "times_s": [0.0, 1.0],
        "angles_rad": [[1.5]],
        "force_n": [10.0, 10.0],
    });
    v["history"]["records"] = serde_json::json!([]);
    write(&short_boundary, &v.to_string());
    let bad_camera = dir.join("bad_camera.json");
    let mut v: serde_json::Value = serde_json::from_str(&text).expect("json");
    v["view"]["camera"] = serde_json::json!({
        "target": [0.0, 0.0, 0.0],
        "distance_m": -2.0,
        "yaw_rad": 0.0,
        "pitch_rad": 0.0,
    });
    write(&bad_camera, &v.to_string());
    let missing = dir.join("missing.json");

    let before = wb.session();
    let cases: [(&Path, &str); 7] = [
        (&truncated, "line 1, column"),
        (&other_kind, "not a myofatigue session"),
        (&renamed, "muscles differ"),
        (&short_record, "record 3 (fatigued run)"),
        (&short_boundary, "1 samples for 2 times"),
        (&bad_camera, "view.camera"),
        (&missing, "cannot read"),
    ];
    for (path, expected) in cases {
        let Err(err) = wb.load_session(path) else {
            panic!("{} must be refused", path.display());
        };
        let text = err.to_string();
        let name = path.file_name().and_then(|n| n.to_str()).expect("name");
        assert!(text.contains(name), "{text}");
        assert!(text.contains(expected), "{name}: {text}");
        assert!(wb.session() == before, "{name}: the session changed");
        let notice = wb.notice().expect("a notice");
        assert_eq!(notice.kind, NoticeKind::Error);
        assert!(notice.text.contains(name), "{}", notice.text);
    }
    assert!(matches!(
        Session::load(&truncated),
        Err(SessionError::Json { line: 1, .. })
    ));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Changing the set-up drops a comparison of the old one (its runs would
/// go on showing another task), and "Export" picks JSON for `.JSON` too.
#[test]
fn a_new_set_up_drops_the_old_comparison_and_export_reads_the_extension_in_any_case() {
    let dir = temp_dir("compare");
    let mut wb = stepped_workbench();
    wb.compare_now(20).expect("compare");
    assert!(!wb.compare_state().runs.is_empty());
    wb.apply_config(SimConfig::elbow_isometric(55.0, 2.0))
        .expect("new set-up");
    assert!(wb.compare_state().runs.is_empty());
    assert!(wb.compare_state().error.is_none());

    let upper = dir.join("history.JSON");
    wb.export_history(&upper).expect("export");
    let text = std::fs::read_to_string(&upper).expect("read");
    assert!(
        serde_json::from_str::<serde_json::Value>(&text).is_ok(),
        "not JSON: {}",
        &text[..text.len().min(80)]
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `snapshot --session` of a session whose saved history differs from its
/// re-simulation (here one force edited in the file) still writes the
/// picture, which shows the message, and exits 1 saying so (it used to exit
/// 0).
#[test]
fn a_snapshot_of_a_session_that_re_simulates_differently_fails() {
    let dir = temp_dir("differs");
    let path = dir.join("s.json");
    let mut wb = Workbench::new(SimConfig::elbow_isometric(45.0, 2.0)).expect("set-up");
    wb.step_now(20).expect("steps");
    wb.save_session(&path).expect("save");
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let force = &mut json["history"]["records"][5]["fatigued"]["force_n"][25];
    *force = serde_json::json!(force.as_f64().unwrap() + 1.0);
    std::fs::write(&path, serde_json::to_string(&json).unwrap()).unwrap();
    let png = dir.join("frame.png");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_myofatigue"))
        .args(["snapshot", "--size", "320x240", "--session"])
        .arg(&path)
        .arg("--out")
        .arg(&png)
        .output()
        .expect("runs");
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.contains("differs from the saved one"), "{e}");
    assert!(png.is_file(), "the picture is written");
}

fn myofatigue(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_myofatigue"))
        .args(args)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("runs")
}

/// Sessions from the command line: `simulate --save-session` writes one
/// that loads (set-up and every step), `simulate --session` runs that
/// set-up again to the same summary, `snapshot --session` renders it, and
/// `gui --session` reads it before it looks for a display. Set-up flags
/// beside `--session` are refused, not ignored; a missing file is named.
#[test]
fn sessions_are_saved_rerun_and_opened_from_the_command_line() {
    let dir = temp_dir("cli-sessions");
    let path = dir.join("run.session.json");
    let p = path.to_str().unwrap();
    let first = myofatigue(&[
        "simulate",
        "--load",
        "40",
        "--duration",
        "2",
        "--dt",
        "0.05",
        "--json",
        "--save-session",
        p,
    ]);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let (session, _) = Session::load(&path).expect("the saved session loads");
    assert_eq!(session.history.len(), 41, "every step of the 2 s run");
    assert!(session.config.protocol.duration_s == 2.0 && session.config.dt_s == 0.05);

    let again = myofatigue(&["simulate", "--session", p, "--json"]);
    assert!(
        again.status.success(),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    let summary = |o: &std::process::Output| -> serde_json::Value {
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON summary");
        v["muscles"].clone()
    };
    assert_eq!(summary(&first), summary(&again), "the re-run's summary");

    let png = dir.join("frame.png");
    let o = myofatigue(&[
        "snapshot",
        "--size",
        "320x240",
        "--session",
        p,
        "--out",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(png.is_file());

    let o = myofatigue(&["gui", "--session", p]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.contains("no display"), "the session was read first: {e}");

    // Refused whatever the value: `--model arm` is the default, and would
    // be ignored just as silently as `--model trunk`.
    let other = dir.join("other.png");
    for cmd in ["simulate", "gui", "snapshot"] {
        for flag in [["--model", "trunk"], ["--model", "arm"], ["--dt", "0.01"]] {
            let mut args = vec![cmd, "--session", p, flag[0], flag[1]];
            if cmd == "snapshot" {
                args.extend(["--out", other.to_str().unwrap()]);
            }
            let o = myofatigue(&args);
            let e = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{cmd} {flag:?}: {e}");
            assert!(
                e.contains("'--session <SESSION>' cannot be used with") && e.contains(flag[0]),
                "{cmd} {flag:?}: {e}"
            );
        }
    }
    // --save-session onto a file of --out is refused before the run.
    let out = dir.join("run.csv");
    let o = myofatigue(&[
        "simulate",
        "--duration",
        "1",
        "--out",
        out.to_str().unwrap(),
        "--save-session",
        dir.join("run.steps.csv").to_str().unwrap(),
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.contains("is also a file of --out"), "{e}");
    assert!(!out.exists());
    let missing = dir.join("missing.json");
    let o = myofatigue(&["gui", "--session", missing.to_str().unwrap()]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.contains("missing.json"), "{e}");
}

/// Session files saved while the set-up held its model as plain text (a
/// built-in name or a file path) load unchanged, and saving them again
/// writes the same bytes.
#[test]
fn sessions_saved_with_the_model_as_text_still_load() {
    let dir = temp_dir("text-model");
    for (file, model) in [
        (
            "tests/fixtures/sessions/arm.session.json",
            ModelSource::Builtin("arm".into()),
        ),
        (
            "tests/fixtures/sessions/arm2dof.session.json",
            ModelSource::File("tests/fixtures/arm2dof.toml".into()),
        ),
    ] {
        let (session, _) = Session::load(Path::new(file)).expect(file);
        assert_eq!(session.config.model, model, "{file}");
        let again = dir.join("again.json");
        session.save(&again).expect("save");
        assert!(
            std::fs::read(file).expect("read") == std::fs::read(&again).expect("read"),
            "{file} saved again differs"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
