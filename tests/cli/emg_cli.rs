//! The `myofatigue emg` subcommands, run as a user would.

use std::path::Path;
use std::process::{Command, Output};

const DATA: &str = "../shared/data";

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_myofatigue"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn have_data() -> bool {
    let ok = Path::new(DATA).is_dir();
    if !ok {
        println!("notice: {DATA} is absent; skipping a test on real recordings");
    }
    ok
}

/// `emg info` on a text file without --rate fails with a message asking for --rate.
#[test]
fn info_without_rate_asks_for_one() {
    if !have_data() {
        return;
    }
    let o = run(&["emg", "info", "../shared/data/emg/Carl_2.txt"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--rate"), "{}", stderr(&o));
}

/// `emg info --rate 1000` lists Carl_2's three channels with the missing
/// goniometer cells, and hints at reading the short column as a slower channel.
#[test]
fn info_lists_channels_and_missing_values() {
    if !have_data() {
        return;
    }
    let o = run(&[
        "emg",
        "info",
        "../shared/data/emg/Carl_2.txt",
        "--rate",
        "1000",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("80997"), "{out}");
    assert!(out.contains("--stretch-short-columns"), "{out}");
}

/// `emg info --json` on the C3D reports 26 markers over 644 frames and 44
/// analog channels at 2000 Hz.
#[test]
fn info_json_describes_the_c3d() {
    if !have_data() {
        return;
    }
    let o = run(&[
        "emg",
        "info",
        "../shared/data/c3d/gait_emg_2000hz.c3d",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["markers"]["points"], 26);
    assert_eq!(v["markers"]["frames"], 644);
    let channels = v["channels"].as_array().unwrap();
    assert_eq!(channels.len(), 44);
    assert!(channels
        .iter()
        .all(|c| c["rate_hz"] == 2000.0 && c["samples"] == 12880));
}

/// `emg analyze` on Carl_2 (6-65 s, 60 Hz notch) prints slopes and the
/// class, and --csv writes one row per window (590) with a header.
#[test]
fn analyze_prints_slopes_and_writes_the_window_series() {
    if !have_data() {
        return;
    }
    let dir = std::env::temp_dir().join(format!("myofatigue-emg-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("series.csv");
    let o = run(&[
        "emg",
        "analyze",
        "../shared/data/emg/Carl_2.txt",
        "--rate",
        "1000",
        "--channel",
        "1",
        "--from",
        "6",
        "--to",
        "65",
        "--notch",
        "60",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(
        out.contains("MPF vs time") && out.contains("R^2") && out.contains("Luttmann class"),
        "{out}"
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("time_s,rms,median_frequency_hz,mean_frequency_hz")
    );
    assert_eq!(lines.count(), 590);
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
        .collect();
    assert!(leftovers.is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `emg analyze --json` with the steady-angle rule on Carl_2 classifies the hold as fatigue.
#[test]
fn analyze_json_classifies_the_steady_hold() {
    if !have_data() {
        return;
    }
    let o = run(&[
        "emg",
        "analyze",
        "../shared/data/emg/Carl_2.txt",
        "--rate",
        "1000",
        "--channel",
        "1",
        "--stretch-short-columns",
        "--angle-channel",
        "2",
        "--steady-angle",
        "--notch",
        "60",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["classification"]["class"], "Fatigue");
    assert_eq!(v["part_rule"], "SteadyAngle");
}

/// A band above Nyquist is refused with an error, not a panic.
#[test]
fn analyze_refuses_a_band_above_nyquist() {
    if !have_data() {
        return;
    }
    let o = run(&[
        "emg",
        "analyze",
        "../shared/data/emg/Carl_2.txt",
        "--rate",
        "800",
        "--channel",
        "1",
        "--from",
        "6",
        "--to",
        "65",
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("Nyquist"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"));
}

/// `emg fit-rate --pair` recovers a = 0.003182 from exact pairs.
#[test]
fn fit_rate_fits_pairs_through_the_origin() {
    let o = run(&[
        "emg",
        "fit-rate",
        "--pair",
        "30,0.09546",
        "--pair",
        "40,0.12728",
        "--pair",
        "50,0.1591",
        "--pair",
        "60,0.19092",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let a = v["fit"]["a"].as_f64().unwrap();
    assert!((a - 0.003182).abs() < 1e-9, "{a}");
    assert!((v["fit"]["r_squared"].as_f64().unwrap() - 1.0).abs() < 1e-9);
}

/// A file that does not exist is a clean error naming it.
#[test]
fn a_missing_file_is_a_clean_error() {
    let o = run(&["emg", "info", "no-such-recording.txt", "--rate", "1000"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("no-such-recording.txt"));
    assert!(!stderr(&o).contains("panicked"));
}

/// `emg fit-rate --trials FILE,LOAD` analyses each file (default pipeline)
/// and fits a through its (load, relative RMS slope) pairs.
#[test]
fn fit_rate_analyses_trial_files() {
    if !have_data() {
        return;
    }
    let o = run(&[
        "emg",
        "fit-rate",
        "--rate",
        "1000",
        "--trials",
        "../shared/data/emg/Carl_2.txt,30",
        "--trials",
        "../shared/data/emg/FDI-1.txt,40",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["fit"]["n"], 2);
    assert_eq!(v["points"][1]["load_pct"], 40.0);
    assert!(v["fit"]["a"].as_f64().unwrap().is_finite());
}

/// `emg analyze` on Carl_2 without a range: the hold rule picks the steady
/// part (within 2 s of 17-65 s), the text names the hold rule, the median
/// definition and the significance test; `--part threshold` keeps the old
/// rule, `--median first-bin` and `--sign-only` switch their choices, and
/// the JSON carries the same names.
#[test]
fn analyze_default_names_its_rules() {
    if !have_data() {
        return;
    }
    let base = [
        "emg",
        "analyze",
        "../shared/data/emg/Carl_2.txt",
        "--rate",
        "1000",
        "--channel",
        "1",
    ];
    let o = run(&base);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    println!("{out}");
    assert!(out.contains("(Hold rule)"), "{out}");
    assert!(out.contains("median frequency rule: interpolated"), "{out}");
    assert!(out.contains("p < alpha = 0.05"), "{out}");

    let mut args = base.to_vec();
    args.extend(["--json", "--median", "first-bin", "--sign-only"]);
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["part_rule"], "Hold");
    let (start, end) = (
        v["span"]["start_s"].as_f64().unwrap(),
        v["span"]["end_s"].as_f64().unwrap(),
    );
    assert!(
        (start - 17.0).abs() <= 2.0 && (end - 65.0).abs() <= 2.0,
        "{start}-{end}"
    );
    assert_eq!(v["series"]["median_rule"], "FirstBin");
    assert_eq!(v["classification"]["slope_test"], "SignOnly");

    let mut args = base.to_vec();
    args.extend(["--json", "--part", "threshold"]);
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["part_rule"], "Envelope");
    assert_eq!(v["series"]["median_rule"], "Interpolated");
    assert_eq!(v["classification"]["slope_test"]["TTest"]["alpha"], 0.05);

    let mut args = base.to_vec();
    args.extend(["--median", "middle"]);
    let o = run(&args);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("first-bin"), "{}", stderr(&o));
}

/// `emg info` on a text file without a header whose first column is time
/// says where the rate came from, and reads the file once (the C3D table
/// shows each channel's scale and offset).
#[test]
fn info_reports_the_rate_source_and_c3d_scaling() {
    let dir = std::env::temp_dir().join(format!("myofatigue-emg-info-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("timed.csv");
    let body: String = (0..20)
        .map(|i| format!("{:.3},{}\n", i as f64 / 1000.0, i % 5))
        .collect();
    std::fs::write(&path, body).unwrap();
    let o = run(&["emg", "info", path.to_str().unwrap()]);
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("recognised as time"), "{out}");
    assert!(out.contains("1000"), "{out}");
    if !have_data() {
        return;
    }
    let o = run(&["emg", "info", "../shared/data/c3d/gait_emg_2000hz.c3d"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(
        out.contains("offset") && out.contains("ANALOG:GEN_SCALE"),
        "{out}"
    );
    let o = run(&[
        "emg",
        "info",
        "../shared/data/c3d/gait_emg_2000hz.c3d",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["rate_source"], "C3d");
    assert!(v["channels"][0]["scaling"]["scale"].is_number());
}

/// `emg batch` on the shared recordings, with a bad line and a missing
/// channel: the good lines are analysed and their statistics per load
/// printed, each failure is named on stderr by the table's line, the file
/// and the channel, the slopes CSV (written atomically) has one line per
/// table line, and the command fails at the end.
#[test]
fn batch_analyses_a_table_and_fails_at_the_end_on_bad_lines() {
    if !have_data() {
        return;
    }
    let emg = Path::new(DATA).join("emg").canonicalize().unwrap();
    let dir = std::env::temp_dir().join(format!("myofatigue-emg-batch-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let table = dir.join("study.csv");
    let c2 = emg.join("Carl_2.txt");
    let c1 = emg.join("Carl_1.txt");
    let fdi = emg.join("FDI-1.txt");
    let good = format!(
        "subject,trial,load,file,channel,rate,from,to\n\
         Carl,1,20,{c2},1,1000,6,35\n\
         Carl,2,20,{c2},1,1000,35,65\n\
         Carl,3,10,{c1},1,1000,1,24\n\
         Carl,4,10,{fdi},1,1000,,\n",
        c2 = c2.display(),
        c1 = c1.display(),
        fdi = fdi.display()
    );
    let bad = format!(
        "{good}Carl,5,30,{c2},1,\n\
         Carl,6,30,{c2},biceps,1000,,\n\
         Carl,7,30,{c2},1,1000,oops,\n",
        c2 = c2.display()
    );
    std::fs::write(&table, &bad).unwrap();
    let out = dir.join("slopes.csv");
    let o = run(&[
        "emg",
        "batch",
        table.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--jobs",
        "2",
    ]);
    let (so, se) = (stdout(&o), stderr(&o));
    assert!(!o.status.success(), "{so}");
    assert!(!se.contains("panicked"), "{se}");
    assert!(so.contains("4 recordings analysed, 3 failed"), "{so}");
    for part in [
        "RMS slope (/s) by load:",
        "relative RMS slope (%/s) by load:",
        "MPF slope (Hz/s) by load:",
        "load 10",
        "load 20",
        "one-way ANOVA: F(1, 2)",
        "Tukey HSD",
        "20 vs 10",
    ] {
        assert!(so.contains(part), "{part}: {so}");
    }
    let table_name = table.display().to_string();
    assert!(
        se.contains(&format!(
            "{table_name}, line 6 ({}, channel 1)",
            c2.display()
        )) && se.contains("sampling rate is unknown"),
        "{se}"
    );
    assert!(
        se.contains(&format!(
            "{table_name}, line 7 ({}, channel biceps)",
            c2.display()
        )) && se.contains("'biceps' not found"),
        "{se}"
    );
    assert!(
        se.contains(&format!("{table_name}, line 8")) && se.contains("from 'oops' is not a number"),
        "{se}"
    );
    assert!(se.contains("3 of 7 recordings failed"), "{se}");
    let csv = std::fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 8, "{csv}");
    assert!(lines[0].starts_with("line,subject,trial,load,file,channel,rate_hz"));
    assert!(lines[0].ends_with("luttmann_class,error"));
    assert!(lines[1].starts_with("2,Carl,1,20,"), "{}", lines[1]);
    assert!(lines[7].starts_with("8,Carl,7,30,"), "{}", lines[7]);
    assert!(lines[7].contains("oops"), "{}", lines[7]);
    let leftovers = myofatigue::atomic::leftover_temporaries(&dir).unwrap();
    assert!(leftovers.is_empty(), "{leftovers:?}");

    // The good lines alone succeed; without --out the slopes are printed.
    std::fs::write(&table, &good).unwrap();
    let o = run(&["emg", "batch", table.to_str().unwrap(), "--notch", "60"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let so = stdout(&o);
    assert!(so.contains("4 recordings analysed, 0 failed"), "{so}");
    assert!(so.contains("subject") && so.contains("class"), "{so}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A batch table without a required column, or one that does not exist,
/// is a clean error naming it.
#[test]
fn batch_refuses_a_table_it_cannot_read() {
    let dir = std::env::temp_dir().join(format!("myofatigue-emg-batch-bad-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let table = dir.join("t.csv");
    std::fs::write(&table, "subject,trial,file,channel\nS1,1,a.txt,1\n").unwrap();
    let o = run(&["emg", "batch", table.to_str().unwrap()]);
    assert!(!o.status.success());
    let se = stderr(&o);
    assert!(
        se.contains("t.csv, line 1") && se.contains("lacks the column load"),
        "{se}"
    );
    let o = run(&["emg", "batch", "no-such-table.csv"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("no-such-table.csv"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"));
    std::fs::remove_dir_all(&dir).unwrap();
}
