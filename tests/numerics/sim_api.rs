//! The simulation object: stepping, reset, history queries and export, on
//! the 6-muscle fixture.

use myofatigue::import::{resolve_source, ModelSource};
use myofatigue::model::{parse_model, Model};
use myofatigue::protocol::Protocol;
use myofatigue::sim::{
    write_csv, write_json, History, MaxTorque, Quantity, RunKind, SimConfig, Simulation,
};

fn fixture() -> Model {
    parse_model(include_str!("../fixtures/arm2dof.toml"), "arm2dof.toml").unwrap()
}

fn config(load: f64, duration_s: f64) -> SimConfig {
    let mut c = SimConfig::elbow_isometric(load, duration_s);
    c.model = "tests/fixtures/arm2dof.toml".into();
    c.protocol = Protocol {
        coordinate: "elbow_flex".into(),
        node: "hand".into(),
        ..Protocol::elbow_isometric(load, duration_s)
    };
    c.dt_s = 0.1;
    c
}

/// step, step_n and run_to_end record one step each, from t = 0 to the
/// duration inclusive, and reset returns to fresh muscles and t = 0.
#[test]
fn stepping_records_every_step_and_reset_starts_over() {
    let mut sim = Simulation::with_model(config(40.0, 2.0), &fixture()).unwrap();
    assert_eq!(sim.time_s(), 0.0);
    let rec = sim.step().unwrap();
    assert_eq!(rec.t_s, 0.0);
    assert_eq!(sim.step_n(4).unwrap(), 4);
    assert!((sim.time_s() - 0.5).abs() < 1e-12);
    let ran = sim.run_to_end().unwrap();
    assert_eq!(ran, 16);
    assert_eq!(sim.history().len(), 21);
    assert!(sim.is_finished());
    assert_eq!(sim.step_n(3).unwrap(), 0);
    assert!((sim.history().last().unwrap().t_s - 2.0).abs() < 1e-9);
    let fatigued_end = sim.history().last().unwrap().fatigued.f_cem_n.clone();
    sim.reset();
    assert!(sim.history().is_empty() && sim.time_s() == 0.0);
    sim.run_to_end().unwrap();
    assert_eq!(
        sim.history().last().unwrap().fatigued.f_cem_n,
        fatigued_end,
        "a reset run repeats exactly"
    );
}

/// The load percentage refers to the maximum torque: at 100 % the most
/// active muscle under min/max recruitment is exactly at activity 1, and the
/// external torque at 50 % is half that at 100 % (1e-6).
#[test]
fn load_percent_is_relative_to_the_computed_maximum_torque() {
    let model = fixture();
    let mut full = config(100.0, 0.1);
    full.criterion = myofatigue::recruitment::Criterion::MinMax;
    let mut sim = Simulation::with_model(full, &model).unwrap();
    let rec = sim.step().unwrap().clone();
    let max_act = rec.control.activity.iter().cloned().fold(0.0, f64::max);
    assert!((max_act - 1.0).abs() < 1e-5, "{max_act}");
    let mut half = Simulation::with_model(config(50.0, 0.1), &model).unwrap();
    let r50 = half.step().unwrap().clone();
    assert!((r50.external_torque_n_m / rec.external_torque_n_m - 0.5).abs() < 1e-6);
    assert!(
        r50.external_torque_n_m < 0.0,
        "a flexion-resisted load pushes the elbow into extension"
    );
}

/// A given maximum torque (a measured MVC) is used as it is.
#[test]
fn given_maximum_torque_is_used_as_given() {
    let mut c = config(25.0, 0.1);
    c.max_torque = MaxTorque::Given { torque_n_m: 40.0 };
    let mut sim = Simulation::with_model(c, &fixture()).unwrap();
    let rec = sim.step().unwrap();
    assert!(
        (rec.external_torque_n_m + 10.0).abs() < 1e-9,
        "{}",
        rec.external_torque_n_m
    );
}

/// Queries by muscle, region and time range return what was recorded;
/// unknown names give None.
#[test]
fn history_queries_by_muscle_region_and_time() {
    let mut sim = Simulation::with_model(config(40.0, 2.0), &fixture()).unwrap();
    sim.run_to_end().unwrap();
    let h: &History = sim.history();
    let bra = h
        .muscle_series("BRA", RunKind::Fatigued, Quantity::StrengthFraction)
        .unwrap();
    assert_eq!(bra.len(), h.len());
    assert_eq!(bra[0].1, 1.0);
    assert!(bra.last().unwrap().1 < 1.0);
    let ctl = h
        .muscle_series("BRA", RunKind::Control, Quantity::StrengthFraction)
        .unwrap();
    assert!(ctl.iter().all(|(_, v)| *v == 1.0));
    let flexors = h.region_series("arm_flexor", RunKind::Fatigued).unwrap();
    let k = h.muscle_index("BRA").unwrap();
    let b = h.muscle_index("BIClong").unwrap();
    let rec = &h.records[3];
    assert!((flexors[3].1 - rec.fatigued.force_n[k] - rec.fatigued.force_n[b]).abs() < 1e-9);
    assert_eq!(h.range(0.45, 1.05).len(), 6);
    assert!(h
        .muscle_series("nope", RunKind::Fatigued, Quantity::Force)
        .is_none());
    assert!(h.region_series("nope", RunKind::Fatigued).is_none());
    assert!((h.at_time(0.74).unwrap().t_s - 0.7).abs() < 1e-9);
}

/// CSV has a header and one row per step; JSON round-trips to the same
/// history; both are written atomically (no temporary file left behind, an
/// unwritable target leaves no file).
#[test]
fn exports_write_csv_rows_and_json_that_round_trips() {
    let mut sim = Simulation::with_model(config(40.0, 1.0), &fixture()).unwrap();
    sim.run_to_end().unwrap();
    let dir = std::env::temp_dir().join(format!("myofatigue-export-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("run.csv");
    write_csv(sim.history(), &csv).unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), sim.history().len() + 1);
    assert!(lines[0].starts_with("t_s,shoulder_flex_deg,elbow_flex_deg,"));
    assert!(lines[0].contains("BRA.f_cem_n"));
    let cols = lines[0].split(',').count();
    assert!(lines[1..].iter().all(|l| l.split(',').count() == cols));
    let json = dir.join("run.json");
    write_json(sim.history(), &json).unwrap();
    let back: History = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(&back, sim.history());
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty());
    let bad = dir.join("no-such-dir").join("run.csv");
    assert!(write_csv(sim.history(), &bad).is_err());
    assert!(!bad.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A protocol naming a coordinate or node the model lacks is refused with the name.
#[test]
fn protocol_names_missing_from_the_model_are_refused() {
    let mut c = config(40.0, 1.0);
    c.protocol.coordinate = "knee_flexion".into();
    let e = Simulation::with_model(c, &fixture())
        .unwrap_err()
        .to_string();
    assert!(e.contains("knee_flexion"), "{e}");
    let mut c = config(40.0, 1.0);
    c.protocol.node = "foot".into();
    let e = Simulation::with_model(c, &fixture())
        .unwrap_err()
        .to_string();
    assert!(e.contains("foot"), "{e}");
    let mut c = config(40.0, 1.0);
    c.dt_s = 0.0;
    assert!(Simulation::with_model(c, &fixture()).is_err());
}

/// A history with a memory budget keeps, once its records reach it, every
/// second step, then every fourth, ...: the kept records stay within the
/// budget, evenly spaced at the doubled interval, the first step and the
/// latest step are always there, every step is still counted, and the
/// values of a kept step equal those of an unbounded run at that step.
#[test]
fn a_history_budget_thins_the_records_evenly_and_keeps_the_latest() {
    let full = {
        let mut sim = Simulation::with_model(config(40.0, 30.0), &fixture()).unwrap();
        sim.run_to_end().unwrap();
        sim.history().clone()
    };
    let per_record = full.records[0].bytes();
    let mut sim = Simulation::with_model(config(40.0, 30.0), &fixture()).unwrap();
    sim.set_history_budget_bytes(40 * per_record);
    let dt = sim.dt_s();
    let mut largest = 0;
    while !sim.is_finished() {
        let t = sim.step().unwrap().t_s;
        let h = sim.history();
        largest = largest.max(h.records.len());
        // The latest step is always the last record.
        assert_eq!(h.records.last().unwrap().t_s, t);
    }
    let h = sim.history();
    assert!(largest <= 40, "{largest} records kept");
    assert_eq!(h.steps_recorded() as usize, full.records.len());
    let every = h.record_every as usize;
    assert!(every >= 8, "every {every}");
    assert!(h.records.len() >= 20, "{} records", h.records.len());
    for (k, r) in h.records.iter().enumerate() {
        let step = if k + 1 == h.records.len() {
            full.records.len() - 1
        } else {
            k * every
        };
        assert!(
            (r.t_s - step as f64 * dt).abs() < 1e-9,
            "record {k} at {} s",
            r.t_s
        );
        assert_eq!(r, &full.records[step], "record {k}");
    }
    // Reset starts over with every step kept.
    sim.reset();
    sim.step().unwrap();
    assert_eq!(sim.history().record_every, 1);
    assert_eq!(sim.history().steps_recorded(), 1);
}

/// A run reserves room for all its records at its first step, so the
/// record list never grows by copies: its capacity after the first step
/// holds every step of the run and stays; under a budget only what the
/// budget keeps is reserved.
#[test]
fn a_run_reserves_its_records_at_the_first_step() {
    let mut sim = Simulation::with_model(config(40.0, 30.0), &fixture()).unwrap();
    let total = sim.total_steps();
    sim.step().unwrap();
    let capacity = sim.history().records.capacity();
    assert!(capacity >= total, "{capacity} for {total} steps");
    sim.run_to_end().unwrap();
    assert_eq!(sim.history().records.len(), total);
    assert_eq!(sim.history().records.capacity(), capacity);
    let mut bounded = Simulation::with_model(config(40.0, 30.0), &fixture()).unwrap();
    let per_record = sim.history().records[0].bytes();
    bounded.set_history_budget_bytes(40 * per_record);
    bounded.step().unwrap();
    let capacity = bounded.history().records.capacity();
    assert!((41..total).contains(&capacity), "{capacity}");
}

/// A model source reads as a built-in where the text is a built-in's name
/// and as a path otherwise, and writes back (as text and as JSON) as the
/// text it was read from.
#[test]
fn model_sources_keep_the_text_they_were_read_from() {
    for (text, source) in [
        ("arm", ModelSource::Builtin("arm".into())),
        ("trunk", ModelSource::Builtin("trunk".into())),
        (
            "tests/fixtures/arm2dof.toml",
            ModelSource::File("tests/fixtures/arm2dof.toml".into()),
        ),
        ("Arm", ModelSource::File("Arm".into())),
        ("armm", ModelSource::File("armm".into())),
    ] {
        assert_eq!(ModelSource::from(text), source);
        assert_eq!(text.parse::<ModelSource>(), Ok(source.clone()));
        assert_eq!(source.to_string(), text);
        let json = serde_json::to_string(&source).expect("JSON");
        assert_eq!(json, serde_json::to_string(text).expect("JSON"));
        let back: ModelSource = serde_json::from_str(&json).expect("reads");
        assert_eq!(back, source);
    }
    // A misspelt built-in is still named as one.
    let e = resolve_source(&"armm".into()).unwrap_err().to_string();
    assert_eq!(
        e,
        "unknown built-in model 'armm' (built-in models: arm, trunk)"
    );
}

/// Simulations that share a maximum-torque table cache get the table a
/// fresh set-up computes: the same maximum torque at every angle of a
/// dynamic range and the same history, byte for byte. Loads share one
/// table; a stronger subject, another angle or range gets its own.
#[test]
fn shared_maximum_torque_tables_equal_fresh_ones() {
    use myofatigue::protocol::ProtocolKind;
    use myofatigue::sim::MaxTorqueTables;
    let model = fixture();
    let dynamic = |load: f64| {
        let mut c = config(load, 2.0);
        c.protocol.kind = ProtocolKind::Dynamic {
            from_deg: 40.0,
            to_deg: 120.0,
            velocity_deg_s: 40.0,
            load_percent: load,
            loaded_phase: Default::default(),
            unloaded_torque_n_m: 0.0,
        };
        c
    };
    let tables = MaxTorqueTables::default();
    for load in [30.0, 40.0, 50.0] {
        let mut fresh = Simulation::with_model(dynamic(load), &model).unwrap();
        let mut shared = Simulation::with_model_and_tables(dynamic(load), &model, &tables).unwrap();
        for deg in [40.0_f64, 62.5, 80.0, 120.0] {
            let a = deg.to_radians();
            assert_eq!(fresh.max_torque_at(a), shared.max_torque_at(a), "{deg} deg");
        }
        fresh.run_to_end().unwrap();
        shared.run_to_end().unwrap();
        assert_eq!(
            serde_json::to_string(fresh.history()).unwrap(),
            serde_json::to_string(shared.history()).unwrap()
        );
    }
    assert_eq!(tables.len(), 1, "the three loads share one table");
    let mut stronger = dynamic(30.0);
    stronger.subject.strength_factor = 1.5;
    let strong = Simulation::with_model_and_tables(stronger.clone(), &model, &tables).unwrap();
    let fresh_strong = Simulation::with_model(stronger, &model).unwrap();
    let a = 90.0_f64.to_radians();
    assert_eq!(strong.max_torque_at(a), fresh_strong.max_torque_at(a));
    let weak = Simulation::with_model(dynamic(30.0), &model).unwrap();
    assert!(strong.max_torque_at(a) > weak.max_torque_at(a) * 1.2);
    Simulation::with_model_and_tables(config(30.0, 1.0), &model, &tables).unwrap();
    assert_eq!(
        tables.len(),
        3,
        "another subject and an isometric pose add theirs"
    );
}
