//! Cohorts: plans, subject draws and tables, sharded runs merged to the
//! unsharded tables byte for byte, resumed runs, the report's statistics.

use myofatigue::cohort::plan::{GroupName, SubjectSource};
use myofatigue::cohort::plan::{Normal, DEFAULT_TRUNCATION_SD};
use myofatigue::cohort::report::{self, Measure, ReportRun};
use myofatigue::cohort::subjects::{draw_subjects, draw_truncated, parse_table};
use myofatigue::cohort::{self, Cohort, CohortPlan, RunOptions, Shard};
use rand::SeedableRng;
use std::path::{Path, PathBuf};

/// A small elbow cohort: 3 drawn subjects x 4 runs of a few seconds, with
/// an MVC-calibrated group, a given strength factor, an endurance-time
/// trial and a dynamic trial.
pub const SMALL_PLAN: &str = r#"
name = "small"
seed = 7
dt_s = 0.05

[subjects.draw]
count = 3
sex = "male"
height_m = { mean = 1.814, sd = 0.066 }
mass_kg = { mean = 80.1, sd = 12.0 }
upper_arm_m = { mean = 0.339, sd = 0.019 }
strength_factor = { mean = 1.53, sd = 0.42 }
mvc_force_n = [{ group = "biceps", mean = 430.75, sd = 102.32 }]
endurance_min = [{ group = "biceps", load_percent = 30, mean = 0.1, sd = 0.02 }]

[[trials]]
kind = "elbow"
contraction = "isometric"
group = "biceps"
loads = [30]
duration = "endurance"

[[trials]]
kind = "elbow"
contraction = "isometric"
group = "triceps"
loads = [40, 60]
duration = 3.0

[[trials]]
kind = "elbow"
contraction = "dynamic"
group = "biceps"
loads = [30]
duration = 8.0
"#;

fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("myofatigue-cohort-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn small_cohort(dir: &Path) -> Cohort {
    let plan = dir.join("small.toml");
    std::fs::write(&plan, SMALL_PLAN).unwrap();
    Cohort::load(&plan).unwrap()
}

fn run(
    cohort: &Cohort,
    dir: &Path,
    shard: Shard,
    threads: usize,
    resume: bool,
) -> cohort::RunSummaryReport {
    cohort
        .run(
            dir,
            &RunOptions {
                shard,
                threads: Some(threads),
                resume,
            },
            &|_| {},
        )
        .unwrap()
}

const TABLES: [&str; 3] = [
    "cohort.parquet",
    "cohort.muscles.parquet",
    "cohort.regions.parquet",
];

fn bytes(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Three shards, each on one thread, merged: the same bytes as one
/// unsharded run on two threads (all three tables), and every run is there.
#[test]
fn cohort_shards_merge_to_the_unsharded_tables_byte_for_byte() {
    let dir = folder("shards");
    let cohort = small_cohort(&dir);
    assert_eq!(cohort.runs.len(), 12, "3 subjects x 4 runs");
    let single = dir.join("single");
    let outcome = run(&cohort, &single, Shard::ALL, 2, false);
    assert_eq!((outcome.finished, outcome.failed.len()), (12, 0));
    let mut shard_dirs = Vec::new();
    for k in 1..=3 {
        let d = dir.join(format!("shard-{k}"));
        let o = run(&cohort, &d, Shard { k, n: 3 }, 1, false);
        assert_eq!(o.shard_runs, 4);
        shard_dirs.push(d);
    }
    let merged = dir.join("merged").join("all.parquet");
    std::fs::create_dir_all(merged.parent().unwrap()).unwrap();
    let files = cohort::merge(&shard_dirs, &merged).unwrap();
    assert_eq!(files.len(), 3);
    for (table, file) in TABLES.iter().zip(&files) {
        assert_eq!(
            bytes(&single.join(table)),
            bytes(file),
            "{table}: merged shards differ from the unsharded run"
        );
    }
    // The runs table has every run once, in order, with their subjects.
    let runs = report::read_runs(&single.join("cohort.parquet")).unwrap();
    assert_eq!(runs.len(), 12);
    assert!(runs.iter().enumerate().all(|(i, r)| r.run == i as i64));
    assert_eq!(runs[0].subject, "S01");
    assert_eq!(runs[0].trial, "elbow-isometric-biceps-30");
    assert_eq!(runs[4].subject, "S02");
    // The endurance trial was held for the subject's drawn time, within
    // the plan's bounds (0.1 +- 2 x 0.02 min).
    for r in runs
        .iter()
        .filter(|r| r.trial == "elbow-isometric-biceps-30")
    {
        assert!((3.6..=8.4).contains(&r.duration_s), "{}", r.duration_s);
    }
    // Fatigue happened: the measured muscle lost strength in every run.
    assert!(
        runs.iter().all(|r| r.muscle_capacity_loss > 0.0),
        "{runs:?}"
    );
    // The muscles table: one row per run x muscle of the arm.
    let muscles = myofatigue::import::resolve_model("arm")
        .unwrap()
        .muscles
        .len();
    let reader = parquet::file::reader::SerializedFileReader::new(
        std::fs::File::open(single.join("cohort.muscles.parquet")).unwrap(),
    )
    .unwrap();
    use parquet::file::reader::FileReader;
    assert_eq!(
        reader.metadata().file_metadata().num_rows() as usize,
        12 * muscles
    );
    // Merging one shard alone says which runs are missing.
    let err = cohort::merge(&shard_dirs[..2], &dir.join("part.parquet")).unwrap_err();
    assert!(
        err.to_string().contains("4 of the cohort's 12 runs"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A folder with some runs finished (others lost to an interruption, a
/// temporary file left behind) refuses to start over without --resume,
/// and resumed gives the same tables as an uninterrupted run.
#[test]
fn an_interrupted_cohort_resumes_to_the_same_tables() {
    let dir = folder("resume");
    let cohort = small_cohort(&dir);
    let whole = dir.join("whole");
    run(&cohort, &whole, Shard::ALL, 2, false);
    let cut = dir.join("cut");
    run(&cohort, &cut, Shard::ALL, 2, false);
    for table in TABLES {
        std::fs::remove_file(cut.join(table)).unwrap();
    }
    for i in [1, 4, 5, 11] {
        std::fs::remove_file(cut.join("runs").join(format!("run-{i:06}.json"))).unwrap();
    }
    std::fs::write(cut.join("runs").join(".tmpXk3f9"), b"{\"run\": 4, \"subj").unwrap();
    let err = cohort
        .run(
            &cut,
            &RunOptions {
                shard: Shard::ALL,
                threads: Some(1),
                resume: false,
            },
            &|_| {},
        )
        .unwrap_err();
    assert!(err.to_string().contains("--resume"), "{err}");
    let outcome = run(&cohort, &cut, Shard::ALL, 1, true);
    assert_eq!((outcome.resumed, outcome.finished), (8, 4));
    for table in TABLES {
        assert_eq!(
            bytes(&whole.join(table)),
            bytes(&cut.join(table)),
            "{table}"
        );
    }
    // Another plan's folder is refused, naming both.
    let other = dir.join("other.toml");
    std::fs::write(&other, SMALL_PLAN.replace("seed = 7", "seed = 8")).unwrap();
    let other = Cohort::load(&other).unwrap();
    let err = other
        .run(
            &cut,
            &RunOptions {
                shard: Shard::ALL,
                threads: Some(1),
                resume: true,
            },
            &|_| {},
        )
        .unwrap_err();
    assert!(err.to_string().contains("another plan"), "{err}");
    // A shard's folder is not another shard's.
    let err = cohort
        .run(
            &cut,
            &RunOptions {
                shard: Shard { k: 1, n: 2 },
                threads: Some(1),
                resume: true,
            },
            &|_| {},
        )
        .unwrap_err();
    assert!(err.to_string().contains("shard 1/1"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Truncated normal draws: inside the bounds, mean and SD as the analytic
/// truncated normal (truncation at +-2 SD keeps the mean; the SD is
/// sigma sqrt(1 - 2 a phi(a) / (2 Phi(a) - 1)) = 0.87963 sigma at a = 2), to
/// 4 standard errors of 4000 draws; one-sided bounds shift the mean.
#[test]
fn truncated_normal_draws_match_the_analytic_moments() {
    let n = Normal {
        mean: 10.0,
        sd: 2.0,
        min: None,
        max: None,
    };
    assert_eq!(
        n.bounds(),
        (
            10.0 - DEFAULT_TRUNCATION_SD * 2.0,
            10.0 + DEFAULT_TRUNCATION_SD * 2.0
        )
    );
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let draws: Vec<f64> = (0..4000).map(|_| draw_truncated(&n, &mut rng)).collect();
    assert!(draws.iter().all(|v| (6.0..=14.0).contains(v)));
    let mean = draws.iter().sum::<f64>() / draws.len() as f64;
    let sd =
        (draws.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (draws.len() - 1) as f64).sqrt();
    let expected_sd = 2.0 * 0.87963;
    let se = expected_sd / (draws.len() as f64).sqrt();
    assert!((mean - 10.0).abs() < 4.0 * se, "mean {mean}");
    assert!((sd - expected_sd).abs() < 0.05 * expected_sd, "sd {sd}");
    // Truncated to [mu, mu + 2 sigma]: mean mu + sigma (phi(0) - phi(2)) /
    // (Phi(2) - Phi(0)) = mu + 0.72279 sigma; its SD is about 0.5 sigma, so
    // 4 standard errors of 4000 draws are 0.063.
    let half = Normal {
        min: Some(10.0),
        max: Some(14.0),
        ..n
    };
    let draws: Vec<f64> = (0..4000).map(|_| draw_truncated(&half, &mut rng)).collect();
    let mean = draws.iter().sum::<f64>() / draws.len() as f64;
    assert!(
        (mean - (10.0 + 0.72279 * 2.0)).abs() < 0.063,
        "half mean {mean}"
    );
}

/// Subject k is the same whatever the count (its own stream), ids are
/// padded, and the plan's seed changes the subjects.
#[test]
fn drawn_subjects_depend_on_seed_and_number_only() {
    let dir = folder("draws");
    let cohort = small_cohort(&dir);
    let SubjectSource::Draw(spec) = &cohort.plan.subjects else {
        panic!("drawn")
    };
    let mut big = (**spec).clone();
    big.count = 120;
    let many = draw_subjects(&big, 7);
    let few = draw_subjects(spec, 7);
    assert_eq!(many[0].id, "S001");
    assert_eq!(few[0].id, "S01");
    for (a, b) in few.iter().zip(&many) {
        assert_eq!(a.subject, b.subject);
        assert_eq!(a.mvc_force_n, b.mvc_force_n);
        assert_eq!(a.endurance_min, b.endurance_min);
    }
    assert!(many
        .iter()
        .all(|s| (1.682..=1.946).contains(&s.subject.height_m)));
    assert!(many
        .iter()
        .all(|s| s.mvc_force_n[&GroupName::Biceps] > 226.0));
    let other = draw_subjects(spec, 8);
    assert_ne!(other[0].subject.height_m, few[0].subject.height_m);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Plan mistakes are errors naming the file, the field or the line.
#[test]
fn plan_errors_name_the_file_the_field_and_the_line() {
    let path = Path::new("plans/bad.toml");
    let err = |text: &str| CohortPlan::parse(text, path).unwrap_err().to_string();
    let e = err(&SMALL_PLAN.replace("dt_s = 0.05", "dt_s = 0.05\nthreads = 4"));
    assert!(
        e.contains("plans/bad.toml") && e.contains("line") && e.contains("threads"),
        "{e}"
    );
    let e = err(&SMALL_PLAN.replace("dt_s = 0.05", "dt_s = 0"));
    assert!(e.contains("plans/bad.toml") && e.contains("dt_s"), "{e}");
    let e = err(&SMALL_PLAN.replace("mean = 0.1, sd = 0.02", "mean = 0.1, sd = 0.2"));
    assert!(
        e.contains("subjects.draw.endurance_min[0]") && e.contains("give `min`"),
        "{e}"
    );
    let e = err(&SMALL_PLAN.replace(
        "loads = [30]\nduration = \"endurance\"",
        "loads = [40]\nduration = \"endurance\"",
    ));
    assert!(
        e.contains("trials[0]") && e.contains("biceps at 40 %"),
        "{e}"
    );
    let e = err(&SMALL_PLAN.replace("loads = [40, 60]", "loads = [40, 160]"));
    assert!(e.contains("trials[1]") && e.contains("160"), "{e}");
    let e = err(&SMALL_PLAN.replace("contraction = \"dynamic\"", "contraction = \"eccentric\""));
    assert!(e.contains("eccentric") && e.contains("line"), "{e}");
    for (text, why) in [
        ("3", "K/N"),
        ("0/3", "between"),
        ("4/3", "between"),
        ("a/3", "whole"),
    ] {
        let e = Shard::parse(text).unwrap_err().to_string();
        assert!(e.contains(text) && e.contains(why), "{e}");
    }
    assert_eq!(Shard::parse(" 2/5").unwrap(), Shard { k: 2, n: 5 });
}

/// A subjects table: columns by name, empty cells unknown, endurance and
/// boundary columns; mistakes name the line and the column.
#[test]
fn subjects_tables_read_by_column_and_refuse_with_the_line() {
    let path = Path::new("/data/cohort/subjects.csv");
    let good = "id,sex,height_m,mass_kg,forearm_m,strength_factor,mvc_biceps_n,endurance_biceps_30_min,bc_elbow-isometric-biceps-30\n\
                # a comment line\n\
                P1,male,1.80,80,0.27,2.1,,2.5,p1_iso30.sto\n\
                P2,F,1.65,60,,1.4,300,,\n";
    let subjects = parse_table(good, path).unwrap();
    assert_eq!(subjects.len(), 2);
    let p1 = &subjects[0];
    assert_eq!(p1.subject.lengths.forearm_m, Some(0.27));
    assert!(p1.has_strength_factor);
    assert_eq!(p1.endurance(GroupName::Biceps, 30.0), Some(2.5));
    assert_eq!(
        p1.boundary["elbow-isometric-biceps-30"],
        PathBuf::from("/data/cohort/p1_iso30.sto")
    );
    let p2 = &subjects[1];
    assert_eq!(p2.subject.sex, myofatigue::model::Sex::Female);
    assert_eq!(p2.subject.lengths.forearm_m, None);
    assert_eq!(p2.mvc_force_n[&GroupName::Biceps], 300.0);
    let err = |text: &str| parse_table(text, path).unwrap_err().to_string();
    let e = err("id,sex,height_m,mass_kg,wingspan_m\nP1,male,1.8,80,1.9\n");
    assert!(
        e.contains("subjects.csv: line 1") && e.contains("wingspan_m"),
        "{e}"
    );
    let e = err("id,sex,height_m,mass_kg\nP1,male,1.8,80\nP2,male,tall,80\n");
    assert!(
        e.contains("line 3") && e.contains("height_m") && e.contains("tall"),
        "{e}"
    );
    let e = err("id,sex,height_m,mass_kg\nP1,male,1.8,80\nP1,male,1.7,70\n");
    assert!(e.contains("line 3") && e.contains("twice"), "{e}");
    let e = err("id,sex,height_m,mass_kg\nP1,robot,1.8,80\n");
    assert!(e.contains("line 2") && e.contains("robot"), "{e}");
    let e = err("id,sex,height_m\nP1,male,1.8\n");
    assert!(e.contains("mass_kg"), "{e}");
    let e = err("id,sex,height_m,mass_kg\nP1,male,1.8,-80\n");
    assert!(e.contains("line 2") && e.contains("positive"), "{e}");
}

fn report_run(family: &str, load: f64, capacity: f64) -> ReportRun {
    ReportRun {
        run: 0,
        subject: format!("S{capacity}"),
        trial: format!("{family}-{load}"),
        family: family.into(),
        contraction: "isometric".into(),
        group: "biceps".into(),
        load_percent: load,
        duration_s: 60.0,
        strength_factor: 1.0,
        activity_change: 0.1,
        capacity_loss: 0.1,
        state_of_fatigue_percent: 100.0,
        muscle_activity_change: 0.12,
        muscle_capacity_loss: capacity / 100.0,
        upper_back_shift: f64::NAN,
    }
}

/// The report's per-load statistics against hand-computed ones: loads
/// 30 % (1, 2, 3) and 40 % (2, 3, 4): means 2 and 3, SD 1; between-load
/// sum of squares 1.5 on 1 df, within 4 on 4 df, F = 1.5, and
/// p = P(F(1, 4) > 1.5) = 0.2879 (1e-3); the published ranges beside.
#[test]
fn report_statistics_match_hand_computed_values() {
    let fam = "elbow-isometric-biceps";
    let runs: Vec<ReportRun> = [
        (30.0, 1.0),
        (30.0, 2.0),
        (30.0, 3.0),
        (40.0, 2.0),
        (40.0, 3.0),
        (40.0, 4.0),
    ]
    .into_iter()
    .map(|(l, c)| report_run(fam, l, c))
    .collect();
    let r = report::build(&runs).unwrap();
    assert_eq!(r.families.len(), 1);
    let f = &r.families[0];
    let k = f
        .measures
        .iter()
        .position(|m| *m == Measure::MuscleCapacity)
        .unwrap();
    assert_eq!(f.loads[0].summaries[k].n, 3);
    assert!((f.loads[0].summaries[k].mean - 2.0).abs() < 1e-12);
    assert!((f.loads[0].summaries[k].sd - 1.0).abs() < 1e-12);
    assert!((f.loads[1].summaries[k].mean - 3.0).abs() < 1e-12);
    let t = f
        .tests
        .iter()
        .find(|t| t.measure == Measure::MuscleCapacity)
        .unwrap();
    assert!((t.anova.f - 1.5).abs() < 1e-12);
    assert_eq!((t.anova.df_between, t.anova.df_within), (1, 4));
    assert!(
        (t.anova.p_value - 0.2879).abs() < 1e-3,
        "{}",
        t.anova.p_value
    );
    assert!(!t.tukey.comparisons[0].significant);
    // Constant figures (the same for every run) are not tested.
    assert!(f.tests.iter().all(|t| t.measure != Measure::StateOfFatigue));
    let md = report::markdown(&r);
    assert!(
        md.contains(
            "| 30 % | capacity loss of the measured muscle (%) | 2.00 +- 1.00 | about 10 |"
        ),
        "{md}"
    );
    assert!(md.contains("2.44 +- 1.56 (endurance time)"), "{md}");
    assert!(md.contains("F(1, 4) = 1.50, p = 0.288"), "{md}");
    assert!(
        md.contains("Mean state of fatigue over all loads: ours 100.0 %, published 100.7"),
        "{md}"
    );
}

/// The report's picture: one panel per family, dots and bars drawn (not a
/// blank frame), the same image every time.
#[test]
fn cohort_chart_draws_every_family() {
    let mut runs = Vec::new();
    for (l, c) in [(30.0, 8.0), (30.0, 11.0), (40.0, 9.0), (40.0, 12.0)] {
        runs.push(report_run("elbow-isometric-biceps", l, c));
        runs.push(report_run("elbow-isometric-triceps", l, c + 2.0));
    }
    let r = report::build(&runs).unwrap();
    let img = myofatigue::render::cohort_chart::cohort_chart(&r);
    assert_eq!((img.width(), img.height()), (1120, 360));
    let blue = img
        .pixels()
        .filter(|p| p.0[2] > 150 && p.0[0] < 120)
        .count();
    let red = img
        .pixels()
        .filter(|p| p.0[0] > 170 && p.0[1] < 100)
        .count();
    assert!(blue > 100 && red > 50, "dots {blue}, bars {red}");
    assert_eq!(img, myofatigue::render::cohort_chart::cohort_chart(&r));
    if std::env::var_os("MYOFATIGUE_KEEP_PICTURES").is_some() {
        img.save(std::env::temp_dir().join("cohort_chart.png"))
            .unwrap();
    }
}

/// A region without control force has an infinite normalised force: its
/// run file keeps it (and NaN) and reads back to the same values.
#[test]
fn run_files_keep_infinite_and_nan_values() {
    let row = cohort::RegionRow {
        region: "psoas".into(),
        kind: "region".into(),
        first_fatigued: 0.0,
        first_control: 0.0,
        first_normalised: 1.0,
        last_fatigued: 0.601,
        last_control: 0.0,
        last_normalised: f64::INFINITY,
    };
    let mut nan = row.clone();
    nan.last_normalised = f64::NAN;
    nan.first_normalised = f64::NEG_INFINITY;
    let text = serde_json::to_string(&vec![row.clone(), nan]).unwrap();
    assert!(
        text.contains("\"inf\"") && text.contains("\"NaN\"") && text.contains("\"-inf\""),
        "{text}"
    );
    let back: Vec<cohort::RegionRow> = serde_json::from_str(&text).unwrap();
    assert_eq!(back[0], row);
    assert!(back[1].last_normalised.is_nan());
    assert_eq!(back[1].first_normalised, f64::NEG_INFINITY);
    assert_eq!(back[1].last_fatigued.to_bits(), 0.601f64.to_bits());
}
