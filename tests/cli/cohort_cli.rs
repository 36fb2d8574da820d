//! `myofatigue cohort` through the command line: a run killed part-way
//! resumes to the unsharded result, shards merge to it, the report and its
//! picture, the shipped plans, errors naming the file.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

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

fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "myofatigue-cohort-cli-{name}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// 4 subjects x 6 isometric elbow runs of 40 s at dt 0.01 (4000 steps
/// each): long enough on one thread for a kill to land part-way.
const PLAN: &str = r#"
name = "cli"
seed = 3
dt_s = 0.01

[subjects.draw]
count = 4
sex = "male"
height_m = { mean = 1.814, sd = 0.066 }
mass_kg = { mean = 80.1, sd = 12.0 }
strength_factor = { mean = 2.34, sd = 0.53 }

[[trials]]
kind = "elbow"
contraction = "isometric"
group = "biceps"
loads = [30, 40, 50]
duration = 40.0

[[trials]]
kind = "elbow"
contraction = "isometric"
group = "triceps"
loads = [30, 40, 50]
duration = 40.0
"#;

const TABLES: [&str; 3] = [
    "cohort.parquet",
    "cohort.muscles.parquet",
    "cohort.regions.parquet",
];

fn run_files(dir: &Path) -> usize {
    std::fs::read_dir(dir.join("runs"))
        .map(|d| {
            d.filter_map(Result::ok)
                .filter(|e| {
                    let n = e.file_name();
                    let n = n.to_string_lossy();
                    n.starts_with("run-") && n.ends_with(".json")
                })
                .count()
        })
        .unwrap_or(0)
}

/// The run is killed (SIGKILL: no clean-up at all) once a few runs are on
/// disk; `--resume` finishes it, and its tables are the bytes of an
/// unsharded uninterrupted run and of two shards merged.
#[test]
fn cohort_run_killed_part_way_resumes_to_the_unsharded_result() {
    let dir = folder("kill");
    let plan = dir.join("plan.toml");
    std::fs::write(&plan, PLAN).unwrap();
    let plan = plan.to_str().unwrap();
    let whole = dir.join("whole");
    let (ok, _, err) = run(&["cohort", "run", plan, "--out", whole.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(err.contains("24 runs"), "{err}");

    let cut = dir.join("cut");
    let mut child = bin()
        .args([
            "cohort",
            "run",
            plan,
            "--out",
            cut.to_str().unwrap(),
            "--threads",
            "1",
        ])
        .spawn()
        .unwrap();
    let start = Instant::now();
    while run_files(&cut) < 3 {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no runs written"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "finished before it was killed"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let kept = run_files(&cut);
    assert!(
        (3..24).contains(&kept),
        "killed part-way: {kept} of 24 runs on disk"
    );
    assert!(!cut.join("cohort.parquet").exists());
    // Every file left is a whole run.
    for e in std::fs::read_dir(cut.join("runs")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "json") {
            let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&p).unwrap())
                .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            assert!(v["muscles"].is_array());
        }
    }
    let (ok, _, err) = run(&["cohort", "run", plan, "--out", cut.to_str().unwrap()]);
    assert!(!ok && err.contains("--resume"), "{err}");
    let (ok, _, err) = run(&[
        "cohort",
        "run",
        plan,
        "--out",
        cut.to_str().unwrap(),
        "--resume",
    ]);
    assert!(ok, "{err}");
    assert!(err.contains(&format!("{kept} found finished")), "{err}");
    for t in TABLES {
        assert_eq!(
            std::fs::read(whole.join(t)).unwrap(),
            std::fs::read(cut.join(t)).unwrap(),
            "{t}"
        );
    }

    let mut shards = Vec::new();
    for k in 1..=2 {
        let d = dir.join(format!("shard-{k}"));
        let (ok, _, err) = run(&[
            "cohort",
            "run",
            plan,
            "--out",
            d.to_str().unwrap(),
            "--shard",
            &format!("{k}/2"),
        ]);
        assert!(ok, "{err}");
        shards.push(d.to_str().unwrap().to_string());
    }
    let merged = dir.join("merged.parquet");
    let mut args = vec!["cohort", "merge"];
    args.extend(shards.iter().map(String::as_str));
    args.extend(["--out", merged.to_str().unwrap()]);
    let (ok, out, err) = run(&args);
    assert!(ok, "{err}");
    assert!(out.contains("merged.muscles.parquet"), "{out}");
    assert_eq!(
        std::fs::read(whole.join("cohort.parquet")).unwrap(),
        std::fs::read(&merged).unwrap()
    );
    assert_eq!(
        std::fs::read(whole.join("cohort.regions.parquet")).unwrap(),
        std::fs::read(dir.join("merged.regions.parquet")).unwrap()
    );

    // The report: per family and load, the published figures beside, a
    // picture of the distributions.
    let png = dir.join("report.png");
    let md = dir.join("report.md");
    let (ok, out, err) = run(&[
        "cohort",
        "report",
        merged.to_str().unwrap(),
        "--png",
        png.to_str().unwrap(),
        "--out",
        md.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(
        out.contains("### elbow-isometric-biceps (4 subjects)"),
        "{out}"
    );
    assert!(
        out.contains("| 30 % | capacity loss of the measured muscle (%) |"),
        "{out}"
    );
    assert!(out.contains("ANOVA across loads"), "{out}");
    assert_eq!(std::fs::read_to_string(&md).unwrap(), out);
    let img = image::open(&png).unwrap().to_rgba8();
    let distinct: std::collections::BTreeSet<[u8; 4]> = img.pixels().map(|p| p.0).collect();
    assert!(
        distinct.len() > 20,
        "the picture has {} colours",
        distinct.len()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The shipped plans read, and `cohort plan` lists their subjects and runs.
#[test]
fn shipped_plans_list_their_subjects_and_runs() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/cohorts");
    let (ok, out, err) = run(&["cohort", "plan", root.join("elbow.toml").to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(
        out.contains("cohort elbow-study: 20 subjects, 360 runs"),
        "{out}"
    );
    assert!(out.contains("from MVC"), "{out}");
    let (ok, out, err) = run(&["cohort", "plan", root.join("trunk.toml").to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(
        out.contains("cohort trunk-study: 34 subjects, 204 runs"),
        "{out}"
    );
    assert!(out.contains("simulated time: 24480 s"), "{out}");
}

/// A broken plan is an error naming the file and the line; a shard that
/// cannot be is said; a merge of a folder that is not a cohort's says so.
#[test]
fn cohort_errors_name_the_file() {
    let dir = folder("errors");
    let plan = dir.join("broken.toml");
    std::fs::write(&plan, PLAN.replace("dt_s = 0.01", "dt_s = \"fast\"")).unwrap();
    let (ok, _, err) = run(&[
        "cohort",
        "run",
        plan.to_str().unwrap(),
        "--out",
        dir.join("o").to_str().unwrap(),
    ]);
    assert!(
        !ok && err.contains("broken.toml") && err.contains("line"),
        "{err}"
    );
    std::fs::write(&plan, PLAN).unwrap();
    let (ok, _, err) = run(&[
        "cohort",
        "run",
        plan.to_str().unwrap(),
        "--out",
        dir.join("o").to_str().unwrap(),
        "--shard",
        "3/2",
    ]);
    assert!(!ok && err.contains("--shard 3/2"), "{err}");
    let (ok, _, err) = run(&[
        "cohort",
        "merge",
        dir.to_str().unwrap(),
        "--out",
        dir.join("m.parquet").to_str().unwrap(),
    ]);
    assert!(!ok && err.contains("not a cohort results folder"), "{err}");
    let (ok, _, err) = run(&["cohort", "report", plan.to_str().unwrap()]);
    assert!(
        !ok && err.contains("broken.toml") && err.contains("cohort table"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
