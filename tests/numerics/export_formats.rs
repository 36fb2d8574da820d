//! Exports of a simulation history in every format, read back: long CSV
//! (three tables with `# key: value` metadata), Parquet (read with the
//! parquet crate's reader), long JSON, OpenSim Storage (read with our
//! Storage reader); unknown extensions refused before the run; and OpenSim
//! coordinate files as measured boundary conditions, tested on a file
//! OpenSim wrote (arm26 inverse kinematics).

use myofatigue::protocol::{MeasuredBoundary, Protocol, ProtocolKind, StorageTable};
use myofatigue::sim::{
    write_csv, ExportFormat, ExportPlan, History, Layout, RunRecord, SimConfig, Simulation,
    StepRecord,
};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

const ARM26_MOT: &str = "tests/fixtures/opensim/arm26_InverseKinematics.mot";

fn folder(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("myofatigue-exports-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The default elbow trial (built-in arm, 20 %) for 2 s at dt = 0.1 s.
fn short_run() -> Simulation {
    let mut config = SimConfig::elbow_isometric(20.0, 2.0);
    config.dt_s = 0.1;
    let mut sim = Simulation::new(config).unwrap();
    sim.run_to_end().unwrap();
    sim
}

fn run_record(rec: &StepRecord, run: &str) -> RunRecord {
    match run {
        "fatigued" => rec.fatigued.clone(),
        "control" => rec.control.clone(),
        other => panic!("unknown run '{other}'"),
    }
}

/// Parses a long CSV: (metadata, header, rows).
fn read_long_csv(path: &Path) -> (BTreeMap<String, String>, Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut meta = BTreeMap::new();
    let mut lines = text.lines();
    let header = loop {
        let line = lines.next().expect("a header row");
        match line.strip_prefix("# ") {
            Some(kv) => {
                let (k, v) = kv.split_once(": ").expect("key: value");
                meta.insert(k.to_string(), v.to_string());
            }
            None => break line.split(',').map(String::from).collect::<Vec<_>>(),
        }
    };
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (meta, header, rows)
}

const MUSCLE_COLUMNS: [&str; 11] = [
    "t_s",
    "step",
    "run",
    "muscle",
    "region",
    "force_n",
    "activity",
    "f_cem_n",
    "f_max_n",
    "strength_fraction",
    "state_of_fatigue_percent",
];

fn check_metadata(get: impl Fn(&str) -> Option<String>, sim: &Simulation) {
    assert_eq!(
        get("program_version").as_deref(),
        Some(env!("CARGO_PKG_VERSION"))
    );
    assert_eq!(get("model.name").as_deref(), Some("arm"));
    let hash = get("model.sha256").expect("model.sha256");
    assert!(
        hash.len() == 64 && hash.chars().all(|c| c.is_ascii_hexdigit()),
        "{hash}"
    );
    assert_eq!(get("dt_s").as_deref(), Some("0.1"));
    assert_eq!(get("fatigue.model").as_deref(), Some("study"));
    assert_eq!(get("criterion.type").as_deref(), Some("polynomial"));
    assert_eq!(get("criterion.p").as_deref(), Some("3.0"));
    assert_eq!(get("subject.sex").as_deref(), Some("male"));
    assert_eq!(
        get("subject.mass_kg").map(|v| v.parse::<f64>().unwrap()),
        Some(sim.config().subject.mass_kg)
    );
    assert_eq!(get("protocol.duration_s").as_deref(), Some("2.0"));
    assert_eq!(get("protocol.kind.load_percent").as_deref(), Some("20.0"));
    assert_eq!(get("protocol.kind.type").as_deref(), Some("isometric"));
    assert_eq!(get("history.record_every").as_deref(), Some("1"));
    assert_eq!(get("history.steps").as_deref(), Some("21"));
    for key in [
        "protocol.coordinate",
        "protocol.kind.angle_deg",
        "subject.height_m",
        "fatigue.model",
        "history.thinned",
        "units.angle",
    ] {
        assert!(get(key).is_some(), "metadata lacks {key}");
    }
}

/// `--out run.csv` (long): run.csv has one row per step x run x muscle with
/// the History's force, activity, F_cem and F_max; run.regions.csv one per
/// step x run x region; run.steps.csv one per step x run with the angles
/// in degrees; each file starts with the metadata as `# key: value`.
#[test]
fn long_csv_tables_hold_the_history_values_and_metadata() {
    let sim = short_run();
    let h = sim.history();
    let dir = folder("csv");
    let out = dir.join("run.csv");
    let plan = ExportPlan::new(&out, Layout::Long).unwrap();
    let files = plan.write(&sim).unwrap();
    assert_eq!(
        files,
        vec![
            out.clone(),
            dir.join("run.regions.csv"),
            dir.join("run.steps.csv")
        ]
    );
    let (meta, header, rows) = read_long_csv(&out);
    check_metadata(|k| meta.get(k).cloned(), &sim);
    assert_eq!(header, MUSCLE_COLUMNS);
    let n = h.muscle_names.len();
    assert_eq!(h.records.len(), 21);
    assert_eq!(rows.len(), 21 * 2 * n);
    let col = |name: &str| header.iter().position(|c| c == name).unwrap();
    for row in [
        &rows[0],
        &rows[n + 3],
        &rows[rows.len() / 2 + 1],
        &rows[rows.len() - 1],
    ] {
        let t: f64 = row[col("t_s")].parse().unwrap();
        let rec = h
            .records
            .iter()
            .find(|r| r.t_s == t)
            .expect("a record at t");
        let m = h.muscle_index(&row[col("muscle")]).expect("a muscle");
        let run = run_record(rec, &row[col("run")]);
        let num = |c: &str| row[col(c)].parse::<f64>().unwrap();
        assert_eq!(num("force_n"), run.force_n[m]);
        assert_eq!(num("activity"), run.activity[m]);
        assert_eq!(num("f_cem_n"), run.f_cem_n[m]);
        assert_eq!(num("f_max_n"), h.f_max_n[m]);
        assert_eq!(
            num("state_of_fatigue_percent"),
            run.state_of_fatigue_percent[m]
        );
        assert_eq!(row[col("region")], h.muscle_regions[m]);
        assert_eq!(row[col("step")].parse::<f64>().unwrap(), (t / 0.1).round());
    }
    // The last row: the last step's control run, last muscle.
    let last = &rows[rows.len() - 1];
    assert_eq!(last[col("run")], "control");
    assert_eq!(last[col("muscle")], h.muscle_names[n - 1]);
    assert_eq!(last[col("step")], "20");

    let (meta, header, rows) = read_long_csv(&dir.join("run.regions.csv"));
    assert_eq!(meta.get("table").map(String::as_str), Some("regions"));
    assert_eq!(&header[..5], ["t_s", "step", "run", "region", "force_n"]);
    assert_eq!(rows.len(), 21 * 2 * h.regions.len());
    let row = &rows[rows.len() - 1];
    let k = h.region_index(&row[3]).unwrap();
    assert_eq!(
        row[4].parse::<f64>().unwrap(),
        h.records[20].control.region_force_n[k]
    );

    let (_, header, rows) = read_long_csv(&dir.join("run.steps.csv"));
    assert_eq!(rows.len(), 21 * 2);
    let elbow = header
        .iter()
        .position(|c| c == "elbow_flexion_deg")
        .unwrap();
    let q = h
        .coordinate_names
        .iter()
        .position(|c| c == "elbow_flexion")
        .unwrap();
    assert_eq!(
        rows[4][elbow].parse::<f64>().unwrap(),
        h.records[2].q_rad[q].to_degrees()
    );
    assert!(header.contains(&"load_fy_n".to_string()) && header.contains(&"fallback".to_string()));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Parquet: three files readable by the parquet crate's reader, with typed
/// columns (DOUBLE, INT64, UTF8 strings), the History's values and the
/// metadata as key-value metadata.
#[test]
fn parquet_tables_read_back_with_the_parquet_reader() {
    use parquet::basic::{LogicalType, Type as PhysicalType};
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::RowAccessor;

    let sim = short_run();
    let h = sim.history();
    let dir = folder("parquet");
    let out = dir.join("run.parquet");
    let files = ExportPlan::new(&out, Layout::Long)
        .unwrap()
        .write(&sim)
        .unwrap();
    assert_eq!(files[1], dir.join("run.regions.parquet"));
    assert_eq!(files[2], dir.join("run.steps.parquet"));
    let reader = SerializedFileReader::new(std::fs::File::open(&out).unwrap()).unwrap();
    let meta = reader.metadata().file_metadata();
    let kv: BTreeMap<String, String> = meta
        .key_value_metadata()
        .unwrap()
        .iter()
        .map(|kv| (kv.key.clone(), kv.value.clone().unwrap_or_default()))
        .collect();
    check_metadata(|k| kv.get(k).cloned(), &sim);
    let json: serde_json::Value = serde_json::from_str(&kv["metadata_json"]).unwrap();
    assert_eq!(json["program_version"], env!("CARGO_PKG_VERSION"));
    let n = h.muscle_names.len();
    assert_eq!(meta.num_rows() as usize, 21 * 2 * n);
    let fields = meta.schema_descr();
    let names: Vec<String> = (0..fields.num_columns())
        .map(|i| fields.column(i).name().to_string())
        .collect();
    assert_eq!(names, MUSCLE_COLUMNS);
    assert_eq!(fields.column(0).physical_type(), PhysicalType::DOUBLE);
    assert_eq!(fields.column(1).physical_type(), PhysicalType::INT64);
    assert_eq!(fields.column(3).physical_type(), PhysicalType::BYTE_ARRAY);
    assert_eq!(
        fields.column(3).logical_type_ref(),
        Some(&LogicalType::String)
    );
    let rows: Vec<_> = reader
        .get_row_iter(None)
        .unwrap()
        .map(|r| r.unwrap())
        .collect();
    assert_eq!(rows.len(), 21 * 2 * n);
    for i in [0, 2 * n + 5, rows.len() - 1] {
        let row = &rows[i];
        let t = row.get_double(0).unwrap();
        let rec = h.records.iter().find(|r| r.t_s == t).unwrap();
        let run = run_record(rec, row.get_string(2).unwrap());
        let m = h.muscle_index(row.get_string(3).unwrap()).unwrap();
        assert_eq!(row.get_long(1).unwrap(), (t / 0.1).round() as i64);
        assert_eq!(row.get_double(5).unwrap(), run.force_n[m]);
        assert_eq!(row.get_double(6).unwrap(), run.activity[m]);
        assert_eq!(row.get_double(7).unwrap(), run.f_cem_n[m]);
        assert_eq!(row.get_double(8).unwrap(), h.f_max_n[m]);
    }
    let regions = SerializedFileReader::new(std::fs::File::open(&files[1]).unwrap()).unwrap();
    assert_eq!(
        regions.metadata().file_metadata().num_rows() as usize,
        21 * 2 * h.regions.len()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Long JSON: one object with metadata and the three tables as records.
#[test]
fn long_json_is_one_object_of_records() {
    let sim = short_run();
    let h = sim.history();
    let dir = folder("json");
    let out = dir.join("run.json");
    ExportPlan::new(&out, Layout::Long)
        .unwrap()
        .write(&sim)
        .unwrap();
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["metadata"]["program_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(v["metadata"]["units"]["angle"], "deg");
    let muscles = v["muscles"].as_array().unwrap();
    let n = h.muscle_names.len();
    assert_eq!(muscles.len(), 21 * 2 * n);
    let r = &muscles[n + 1];
    assert_eq!(r["run"], "control");
    assert_eq!(r["muscle"], h.muscle_names[1].as_str());
    assert_eq!(
        r["force_n"].as_f64().unwrap(),
        h.records[0].control.force_n[1]
    );
    assert_eq!(
        r["f_cem_n"].as_f64().unwrap(),
        h.records[0].control.f_cem_n[1]
    );
    assert_eq!(
        v["regions"].as_array().unwrap().len(),
        21 * 2 * h.regions.len()
    );
    let steps = v["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 42);
    let q = h
        .coordinate_names
        .iter()
        .position(|c| c == "elbow_flexion")
        .unwrap();
    assert_eq!(
        steps[0]["elbow_flexion_deg"].as_f64().unwrap(),
        h.records[0].q_rad[q].to_degrees()
    );
    assert!(steps[0].get("q_rad").is_none());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `.sto`: six OpenSim Storage files (force, activation, F_cem; fatigued
/// and control) named as static optimisation names its results, read back
/// with the same reader `--bc` uses: version 1 header, muscle columns, the
/// History's numbers and the metadata lines.
#[test]
fn sto_files_read_back_with_the_storage_reader() {
    let sim = short_run();
    let h = sim.history();
    let dir = folder("sto");
    let out = dir.join("run.sto");
    let files = ExportPlan::new(&out, Layout::Long)
        .unwrap()
        .write(&sim)
        .unwrap();
    let names: Vec<String> = files
        .iter()
        .map(|f| f.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "run_StaticOptimization_force.sto",
            "run_StaticOptimization_activation.sto",
            "run_F_cem.sto",
            "run_control_StaticOptimization_force.sto",
            "run_control_StaticOptimization_activation.sto",
            "run_control_F_cem.sto",
        ]
    );
    assert!(!out.exists());
    type Pick = fn(&StepRecord) -> &Vec<f64>;
    let picks: [Pick; 6] = [
        |r| &r.fatigued.force_n,
        |r| &r.fatigued.activity,
        |r| &r.fatigued.f_cem_n,
        |r| &r.control.force_n,
        |r| &r.control.activity,
        |r| &r.control.f_cem_n,
    ];
    for (file, pick) in files.iter().zip(picks) {
        let text = std::fs::read_to_string(file).unwrap();
        assert!(text.contains("\nversion=1\n") && text.contains("\ninDegrees=no\n"));
        assert!(text.contains(&format!("\nnRows={}\n", h.records.len())));
        assert!(text.contains(&format!("\nnColumns={}\n", h.muscle_names.len() + 1)));
        let t = StorageTable::read(file).unwrap();
        assert_eq!(t.version, Some(1));
        assert_eq!(t.in_degrees, Some(false));
        assert_eq!(t.columns, h.muscle_names);
        let times: Vec<f64> = h.records.iter().map(|r| r.t_s).collect();
        assert_eq!(t.times_s, times);
        for (m, column) in t.values.iter().enumerate() {
            let expected: Vec<f64> = h.records.iter().map(|r| pick(r)[m]).collect();
            assert_eq!(column, &expected, "{} {}", file.display(), t.columns[m]);
        }
        let meta: BTreeMap<_, _> = t.metadata.iter().cloned().collect();
        assert_eq!(
            meta.get("program_version").map(String::as_str),
            Some(env!("CARGO_PKG_VERSION"))
        );
        assert!(meta.contains_key("model.sha256"));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// An unknown or missing extension is refused, listing the known ones; the
/// wide layout only exists for .csv and .json; `simulate` refuses both
/// before the run starts (a 1500 s run would take minutes).
#[test]
fn unknown_extensions_are_refused_with_the_known_list_before_the_run() {
    for (path, found) in [("x.xlsx", "'.xlsx'"), ("history", "no extension")] {
        let e = ExportPlan::new(Path::new(path), Layout::Long)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(".csv, .parquet, .json, .sto") && e.contains(found) && e.contains(path),
            "{e}"
        );
    }
    assert_eq!(
        ExportFormat::from_path(Path::new("A.PARQUET")).unwrap(),
        ExportFormat::Parquet
    );
    let e = ExportPlan::new(Path::new("x.parquet"), Layout::Wide)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("wide layout") && e.contains(".csv or .json"),
        "{e}"
    );
    let dir = folder("refused");
    for (out, layout, needle) in [
        (
            "x.xlsx",
            "long",
            "the known extensions are .csv, .parquet, .json, .sto",
        ),
        ("x.parquet", "wide", "wide layout"),
    ] {
        let start = std::time::Instant::now();
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_myofatigue"))
            .args([
                "simulate",
                "--duration",
                "1500",
                "--layout",
                layout,
                "--out",
            ])
            .arg(dir.join(out))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(needle), "{err}");
        assert!(start.elapsed().as_secs() < 20, "refused only after the run");
        assert!(!dir.join(out).exists());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--layout wide` keeps the earlier CSV (one row per step) byte for byte.
#[test]
fn wide_layout_is_the_earlier_csv() {
    let sim = short_run();
    let dir = folder("wide");
    let (a, b) = (dir.join("a.csv"), dir.join("b.csv"));
    let files = ExportPlan::new(&a, Layout::Wide)
        .unwrap()
        .write(&sim)
        .unwrap();
    assert_eq!(files, vec![a.clone()]);
    write_csv(sim.history(), &b).unwrap();
    let text = std::fs::read_to_string(&a).unwrap();
    assert_eq!(text, std::fs::read_to_string(&b).unwrap());
    assert_eq!(text.lines().count(), sim.history().len() + 1);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The files of one export are written together: when the last cannot be
/// written (its name is a folder) none is replaced and no temporary stays.
#[test]
fn a_failed_export_replaces_none_of_its_files() {
    let sim = short_run();
    let dir = folder("group");
    let out = dir.join("run.csv");
    std::fs::write(&out, "old").unwrap();
    std::fs::create_dir(dir.join("run.steps.csv")).unwrap();
    let e = ExportPlan::new(&out, Layout::Long)
        .unwrap()
        .write(&sim)
        .unwrap_err();
    let e = myofatigue::error_chain(&e);
    assert!(e.contains("run.steps.csv") && e.contains("folder"), "{e}");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "old");
    assert!(!dir.join("run.regions.csv").exists());
    let left = myofatigue::atomic::leftover_temporaries(&dir).unwrap();
    assert!(left.is_empty(), "{left:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The fixture's own numbers, parsed here independently of the reader:
/// (time, r_shoulder_elev, r_elbow_flex) in degrees.
fn arm26_rows() -> Vec<[f64; 3]> {
    let text = std::fs::read_to_string(ARM26_MOT).unwrap();
    let body = text.split("endheader\n").nth(1).unwrap();
    body.lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|c| c.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect()
}

/// OpenSim's own arm26 inverse-kinematics output reads as Storage (header
/// values and the numbers exactly) and as measured boundary conditions:
/// the two coordinates in radians from `inDegrees=yes`, the times of the
/// file, the elbow angle following the file (low-pass filtered at 10 Hz:
/// within 0.5 deg of the raw samples away from the ends) and no force.
#[test]
fn an_opensim_coordinates_file_reads_as_boundary_conditions() {
    let rows = arm26_rows();
    assert_eq!(rows.len(), 121);
    let t = StorageTable::read(Path::new(ARM26_MOT)).unwrap();
    assert_eq!(t.name, "Coordinates");
    assert_eq!((t.version, t.in_degrees), (Some(1), Some(true)));
    assert_eq!(t.columns, ["r_shoulder_elev", "r_elbow_flex"]);
    let elbow: Vec<f64> = rows.iter().map(|r| r[2]).collect();
    assert_eq!(t.column("r_elbow_flex").unwrap(), elbow.as_slice());

    let m = MeasuredBoundary::read(Path::new(ARM26_MOT)).unwrap();
    assert_eq!(m.coordinates, ["r_shoulder_elev", "r_elbow_flex"]);
    let times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(m.times_s, times);
    assert!(m.is_unloaded());
    assert!((m.duration_s() - 1.0).abs() < 1e-12);
    for r in &rows[6..rows.len() - 6] {
        let s = m.at(r[0]);
        let (name, q, _) = &s.angles[1];
        assert_eq!(name, "r_elbow_flex");
        assert!(
            (q.to_degrees() - r[2]).abs() < 0.5,
            "t = {}: {} deg read, {} deg in the file",
            r[0],
            q.to_degrees(),
            r[2]
        );
    }
}

/// A simulation runs on the built-in arm with the arm26 file: its names
/// (r_shoulder_elev, r_elbow_flex) are mapped to the arm's
/// (shoulder_flexion, elbow_flexion), and the recorded elbow angle follows
/// the file.
#[test]
fn a_simulation_runs_on_the_arm_with_opensim_coordinates() {
    let m = MeasuredBoundary::read(Path::new(ARM26_MOT)).unwrap();
    let mut config = SimConfig::elbow_isometric(0.0, 1.0);
    config.dt_s = 0.05;
    config.protocol = Protocol {
        duration_s: m.duration_s(),
        kind: ProtocolKind::Measured(m),
        ..Protocol::elbow_isometric(0.0, 1.0)
    };
    let mut sim = Simulation::new(config).unwrap();
    let ProtocolKind::Measured(mapped) = &sim.config().protocol.kind else {
        panic!("not measured")
    };
    assert_eq!(mapped.coordinates, ["shoulder_flexion", "elbow_flexion"]);
    sim.run_to_end().unwrap();
    let h: &History = sim.history();
    assert_eq!(h.records.len(), 21);
    let q = h
        .coordinate_names
        .iter()
        .position(|c| c == "elbow_flexion")
        .unwrap();
    let rows = arm26_rows();
    for rec in &h.records[2..19] {
        // The file's sample nearest in time (its rate is 120 Hz).
        let r = rows
            .iter()
            .min_by(|a, b| (a[0] - rec.t_s).abs().total_cmp(&(b[0] - rec.t_s).abs()))
            .unwrap();
        assert!(
            (rec.q_rad[q].to_degrees() - r[2]).abs() < 1.0,
            "t = {}: {} deg simulated, {} deg in the file",
            rec.t_s,
            rec.q_rad[q].to_degrees(),
            r[2]
        );
    }
}

/// `simulate --protocol measured --bc FILE.mot` runs the arm26 file and
/// says that it carries no force.
#[test]
fn simulate_takes_an_opensim_mot_as_bc() {
    let dir = folder("cli-mot");
    let out = dir.join("run.csv");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_myofatigue"))
        .args(["simulate", "--protocol", "measured", "--bc", ARM26_MOT])
        .args(["--dt", "0.05", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("no external force"), "{err}");
    let (meta, _, rows) = read_long_csv(&out);
    assert!(meta["protocol.kind.source"].ends_with("arm26_InverseKinematics.mot"));
    assert!(!rows.is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Malformed Storage files are refused naming file and line: a row with a
/// missing value, counts that disagree with the header, no inDegrees, a
/// label row without `time`; a coordinate no model name matches is refused
/// when the simulation is set up, naming the column and the model's
/// coordinates.
#[test]
fn malformed_storage_files_are_refused_naming_file_and_line() {
    let good = std::fs::read_to_string(ARM26_MOT).unwrap();
    let p = Path::new("bad.mot");
    let cases: Vec<(String, &str)> = vec![
        (
            good.replacen("\t     -0.03657365", "", 1),
            "bad.mot:13: expected 3 values (one per column), found 2",
        ),
        (
            good.replace("nRows=121", "nRows=120"),
            "bad.mot:11: the header says nRows=120",
        ),
        (
            good.replace("nColumns=3", "nColumns=4"),
            "bad.mot:11: the header says nColumns=4",
        ),
        (
            good.replace("inDegrees=yes\n", ""),
            "bad.mot:10: the header has no inDegrees=",
        ),
        (
            good.replace("time\t", "t\t"),
            "bad.mot:11: the first column must be 'time'",
        ),
        (good.replace("endheader\n", ""), "no 'endheader' line"),
        (
            good.replacen("0.01666667", "0.00000000", 1),
            "bad.mot:14: time 0 s does not increase",
        ),
        (
            good.replacen("0.08815700", "abc", 1),
            "bad.mot:14: column 'r_elbow_flex': 'abc' is not a number",
        ),
    ];
    for (text, needle) in cases {
        let e = MeasuredBoundary::parse(&text, p).unwrap_err().to_string();
        assert!(e.contains(needle), "{e}\nexpected: {needle}");
    }
    let renamed = good.replace("r_elbow_flex", "r_wrist_dev");
    let m = MeasuredBoundary::parse(&renamed, p).unwrap();
    let mut config = SimConfig::elbow_isometric(0.0, 1.0);
    config.protocol = Protocol {
        duration_s: 1.0,
        kind: ProtocolKind::Measured(m),
        ..Protocol::elbow_isometric(0.0, 1.0)
    };
    let e = Simulation::new(config).unwrap_err().to_string();
    assert!(
        e.contains("bad.mot")
            && e.contains("column 'r_wrist_dev' names no coordinate of model 'arm'")
            && e.contains("its coordinates: shoulder_flexion,")
            && e.contains("r_elbow_flex -> elbow_flexion"),
        "{e}"
    );
}

/// Our Storage writer and reader agree: a table written (degrees, metadata
/// lines) reads back with the same header values, columns and numbers.
#[test]
fn storage_tables_round_trip() {
    let table = StorageTable {
        name: "Coordinates".into(),
        metadata: vec![("source".into(), "a test".into())],
        version: Some(1),
        in_degrees: Some(true),
        columns: vec!["elbow_flexion".into(), "force_n".into()],
        times_s: vec![0.0, 0.1, 0.2],
        values: vec![vec![80.0, 80.5, 1.0 / 3.0], vec![10.0, -2.5e-7, 1e300]],
        label_line: 8,
    };
    let mut bytes = Vec::new();
    table.write(&mut bytes).unwrap();
    let text = String::from_utf8(bytes).unwrap();
    assert!(text.starts_with("Coordinates\nversion=1\nnRows=3\nnColumns=3\ninDegrees=yes\n"));
    let back = StorageTable::parse(&text, Path::new("t.sto")).unwrap();
    assert_eq!(back, table);
    let m = MeasuredBoundary::parse(&text, Path::new("t.sto")).unwrap();
    assert_eq!(m.coordinates, ["elbow_flexion"]);
    assert_eq!(m.force_n, [10.0, -2.5e-7, 1e300]);
    assert!((m.angles_rad[0][1] - 80.5_f64.to_radians()).abs() < 1e-15);
}

/// OpenSim's `inDegrees=yes` covers rotations only: a translational
/// coordinate's column stays in metres once the model says it translates,
/// while a rotational one is read as radians.
#[test]
fn degrees_in_a_storage_file_leave_translations_in_metres() {
    let dir = folder("translations");
    let mot = dir.join("ik.mot");
    let mut text = String::from(
        "Coordinates\nversion=1\nnRows=21\nnColumns=3\ninDegrees=yes\nendheader\ntime\tpelvis_ty\tknee_angle\n",
    );
    for i in 0..=20 {
        text.push_str(&format!("{}\t0.95\t30\n", i as f64 * 0.05));
    }
    std::fs::write(&mot, text).unwrap();
    let mut m = MeasuredBoundary::read(&mot).unwrap();
    assert!(m.translations_in_radians);
    m.map_to_model("leg", &["pelvis_ty", "knee_angle"], &["pelvis_ty"])
        .unwrap();
    assert!(!m.translations_in_radians);
    for v in &m.angles_rad[0] {
        assert!((v - 0.95).abs() < 1e-9, "pelvis_ty {v} m");
    }
    for v in &m.angles_rad[1] {
        assert!((v - 30f64.to_radians()).abs() < 1e-9, "knee_angle {v} rad");
    }
    // Mapping again (a session's boundary) changes nothing.
    let again = m.clone();
    m.map_to_model("leg", &["pelvis_ty", "knee_angle"], &["pelvis_ty"])
        .unwrap();
    assert_eq!(m, again);
    std::fs::remove_dir_all(&dir).unwrap();
}
