//! A study's recordings analysed together: the batch table, the parallel
//! analysis, the slopes CSV and the statistics per load.

use std::path::{Path, PathBuf};

use myofatigue::emg::batch::{
    analyze_table, group_statistics, load_groups, parse_table, read_table, slopes_csv, Analysed,
    BatchOptions, Measure, Row, RowId, Slopes, SLOPES_CSV_HEADER,
};
use myofatigue::emg::io::{read_recording, ReadOptions};
use myofatigue::emg::stats::{one_way_anova, tukey_hsd, Group};
use myofatigue::emg::{
    analyze, AnalysisInput, AnalysisParams, LinearFit, LoadedPart, LuttmannClass, PartRule, Span,
};

const DATA: &str = "../shared/data";

/// The shared recordings' folder as an absolute path, or `None` (with a
/// notice) when it is absent.
fn emg_data() -> Option<PathBuf> {
    let root = Path::new(DATA);
    if !root.is_dir() {
        println!("notice: {DATA} is absent; skipping a test on real recordings");
        return None;
    }
    Some(root.join("emg").canonicalize().unwrap())
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("myofatigue-batch-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn table(text: &str) -> myofatigue::emg::batch::Table {
    parse_table(Path::new("study/table.csv"), text.as_bytes()).unwrap()
}

/// Columns in any order and case, quoted cells, semicolons, comments and
/// blank lines; files relative to the table's folder; optional rate and
/// range; other columns ignored and named.
#[test]
fn batch_tables_are_read_with_their_lines() {
    let t = table(
        "# study A\n\nChannel,FILE,subject,Trial,load,notes,rate,from,to\n\
         EMG,s1/t1.txt,S1,1,30,\"fine, really\",1000,,\n\
         \n\
         # a comment between\n\
         2,/abs/t2.txt,S1,2,40 %,,,5,25\n",
    );
    assert_eq!(t.ignored_columns, vec!["notes".to_string()]);
    assert_eq!(t.entries.len(), 2);
    let a = t.entries[0].as_ref().unwrap();
    assert_eq!(a.id.line, 4);
    assert_eq!(
        (
            a.id.subject.as_str(),
            a.id.trial.as_str(),
            a.id.load.as_str()
        ),
        ("S1", "1", "30")
    );
    assert_eq!(a.id.channel, "EMG");
    assert_eq!(a.path, Path::new("study/s1/t1.txt"));
    assert_eq!(a.rate_hz, Some(1000.0));
    assert_eq!(a.range, None);
    let b = t.entries[1].as_ref().unwrap();
    assert_eq!(b.id.line, 7);
    assert_eq!(b.path, Path::new("/abs/t2.txt"));
    assert_eq!(b.rate_hz, None);
    assert_eq!(
        b.range,
        Some(Span {
            start_s: 5.0,
            end_s: 25.0
        })
    );

    let t = table("subject;trial;load;file;channel\nS1;1;30;a.txt;1\n");
    assert_eq!(t.entries[0].as_ref().unwrap().id.file, "a.txt");
}

/// A bad line fails alone, named by the table, its line, the file and the
/// channel; a table without a required column or without rows is refused.
#[test]
fn bad_batch_lines_fail_alone_and_say_where() {
    let t = table(
        "subject,trial,load,file,channel,rate,from,to\n\
         S1,1,30,a.txt,1,fast,,\n\
         S1,2,30,a.txt,,1000,,\n\
         S1,3,30,b.txt,2,1000,5,\n\
         S1,4\n\
         S1,5,30,c.txt,EMG,-5,,\n\
         S1,6,30,c.txt,EMG,1000,0,10\n",
    );
    let errors: Vec<String> = t
        .entries
        .iter()
        .filter_map(|e| e.as_ref().err().map(|e| e.to_string()))
        .collect();
    assert_eq!(errors.len(), 5, "{errors:?}");
    let expect = [
        ("line 2 (a.txt, channel 1)", "rate 'fast' is not a number"),
        ("line 3 (a.txt)", "the channel is empty"),
        ("line 4 (b.txt, channel 2)", "from and to go together"),
        ("line 5", "the load is missing"),
        (
            "line 6 (c.txt, channel EMG)",
            "not a positive sampling rate",
        ),
    ];
    for (e, (place, what)) in errors.iter().zip(expect) {
        assert!(e.starts_with("study/table.csv, "), "{e}");
        assert!(e.contains(place) && e.contains(what), "{e}");
    }
    assert!(t.entries[5].is_ok());

    let err = parse_table(
        Path::new("t.csv"),
        b"# notes\nsubject,trial,file,chanel\nS1,1,a.txt,1\n",
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("t.csv, line 2") && err.contains("load, channel"),
        "{err}"
    );
    let err = parse_table(Path::new("t.csv"), b"subject,trial,load,file,channel\n\n")
        .unwrap_err()
        .to_string();
    assert!(err.contains("no recordings"), "{err}");
    let err = parse_table(Path::new("t.csv"), b"")
        .unwrap_err()
        .to_string();
    assert!(err.contains("no header"), "{err}");
    let err = read_table(Path::new("no/such/table.csv"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("no/such/table.csv"), "{err}");
}

fn range(params: &AnalysisParams, start_s: f64, end_s: f64) -> AnalysisParams {
    AnalysisParams {
        loaded_part: LoadedPart::Range(Span { start_s, end_s }),
        ..params.clone()
    }
}

/// On the shared recordings: every good line is analysed with the
/// pipeline of `analyze` (the same slopes to the bit), a bad line and a
/// missing channel fail alone with their line, file and channel, and the
/// outcomes keep the table's order.
#[test]
fn batch_analyses_real_recordings_and_reports_failures() {
    let Some(emg) = emg_data() else {
        return;
    };
    let dir = scratch("real");
    let path = dir.join("study.csv");
    let carl_2 = emg.join("Carl_2.txt");
    let carl_1 = emg.join("Carl_1.txt");
    let fdi = emg.join("FDI-1.txt");
    let text = format!(
        "subject,trial,load,file,channel,rate,from,to\n\
         Carl,1,20,{c2},1,1000,6,35\n\
         Carl,2,20,{c2},1,1000,35,65\n\
         Carl,3,10,{c1},1,1000,1,24\n\
         Carl,4,10,{fdi},1,1000,,\n\
         Carl,5,30,{c2},1,abc,,\n\
         Carl,6,30,{c2},biceps,1000,,\n",
        c2 = carl_2.display(),
        c1 = carl_1.display(),
        fdi = fdi.display()
    );
    std::fs::write(&path, text).unwrap();
    let table = read_table(&path).unwrap();
    let outcomes = analyze_table(table, &BatchOptions::default());
    assert_eq!(outcomes.len(), 6);
    let lines: Vec<usize> = outcomes
        .iter()
        .map(|o| match o {
            Ok(a) => a.row.id.line,
            Err(e) => e.id.line,
        })
        .collect();
    assert_eq!(lines, vec![2, 3, 4, 5, 6, 7]);

    let params = AnalysisParams::default();
    let read = ReadOptions {
        rate_hz: Some(1000.0),
        ..ReadOptions::default()
    };
    let expected = [
        (&carl_2, range(&params, 6.0, 35.0)),
        (&carl_2, range(&params, 35.0, 65.0)),
        (&carl_1, range(&params, 1.0, 24.0)),
        (&fdi, params.clone()),
    ];
    for (outcome, (file, p)) in outcomes.iter().zip(&expected) {
        let a = outcome.as_ref().unwrap();
        let rec = read_recording(file, &read).unwrap();
        let want = analyze(&AnalysisInput::emg(&rec.channels[0]), p).unwrap();
        assert_eq!(a.slopes.rms, want.rms_fit);
        assert_eq!(a.slopes.mpf, want.mpf_fit);
        assert_eq!(
            a.slopes.rms_relative_pct_per_s.to_bits(),
            want.rms_slope_relative_pct_per_s.to_bits()
        );
        assert_eq!(a.slopes.class, want.classification.class);
        assert_eq!(a.slopes.windows, want.series.len());
        assert_eq!(a.slopes.span, want.span);
    }
    let bad = outcomes[4].as_ref().unwrap_err().to_string();
    assert!(
        bad.contains("study.csv, line 6")
            && bad.contains("Carl_2.txt, channel 1")
            && bad.contains("rate 'abc' is not a number"),
        "{bad}"
    );
    let missing = outcomes[5].as_ref().unwrap_err().to_string();
    assert!(
        missing.contains("study.csv, line 7")
            && missing.contains("Carl_2.txt, channel biceps")
            && missing.contains("'biceps' not found")
            && missing.contains("available: 1 'column 1'"),
        "{missing}"
    );

    let analysed: Vec<&Analysed> = outcomes.iter().filter_map(|o| o.as_ref().ok()).collect();
    let stats = group_statistics(&analysed, 0.05);
    let rms = &stats[0];
    assert_eq!(rms.measure, Measure::RmsSlope);
    let labels: Vec<&str> = rms.groups.iter().map(|g| g.label.as_str()).collect();
    assert_eq!(labels, vec!["10", "20"]);
    assert_eq!(rms.summaries[0].n, 2);
    assert!(rms.anova.is_ok() && rms.tukey.is_ok());

    let csv = String::from_utf8(slopes_csv(&outcomes).unwrap()).unwrap();
    let mut reader = csv::Reader::from_reader(csv.as_bytes());
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(header, SLOPES_CSV_HEADER.to_vec());
    let records: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(records.len(), 6);
    let first = &records[0];
    let want = outcomes[0].as_ref().unwrap();
    assert_eq!(&first[0], "2");
    assert_eq!(
        first[11].parse::<f64>().unwrap().to_bits(),
        want.slopes.rms.slope.to_bits()
    );
    assert_eq!(&first[21], "");
    let last = &records[5];
    assert_eq!((&last[0], &last[5]), ("7", "biceps"));
    assert_eq!(&last[11], "");
    assert!(last[21].contains("not found"), "{:?}", last);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A file named by several lines is read once for them all; a file that
/// cannot be read fails each of its lines, named; files are found from the
/// table's folder.
#[test]
fn batch_files_are_found_from_the_table_and_fail_per_line() {
    let dir = scratch("relative");
    std::fs::create_dir_all(dir.join("s1")).unwrap();
    let mut body = String::from("time\tEMG1\tEMG2\n");
    let mut s: u64 = 99;
    for i in 0..20_000 {
        let mut cells = Vec::new();
        for c in 0..2 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let noise = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            let t = i as f64 / 1000.0;
            let gain = 1.0 + t / (10.0 + 10.0 * c as f64);
            cells.push(format!("{:.6}", gain * noise));
        }
        body.push_str(&format!("{:.3}\t{}\n", i as f64 / 1000.0, cells.join("\t")));
    }
    std::fs::write(dir.join("s1/trial.txt"), body).unwrap();
    std::fs::write(
        dir.join("table.csv"),
        "subject,trial,load,file,channel,from,to\n\
         S1,1,30,s1/trial.txt,EMG1,0,20\n\
         S1,1,30,s1/trial.txt,EMG2,0,20\n\
         S1,2,40,s1/absent.txt,EMG1,0,20\n\
         S1,3,40,s1/absent.txt,2,0,20\n",
    )
    .unwrap();
    let table = read_table(&dir.join("table.csv")).unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let outcomes = pool.install(|| analyze_table(table, &BatchOptions::default()));
    let a = outcomes[0].as_ref().unwrap();
    let b = outcomes[1].as_ref().unwrap();
    assert_eq!(
        (a.slopes.channel.as_str(), b.slopes.channel.as_str()),
        ("EMG1", "EMG2")
    );
    assert!(
        (a.slopes.rate_hz - 1000.0).abs() < 1e-6,
        "{}",
        a.slopes.rate_hz
    );
    assert!(a.slopes.rms.slope > 0.0 && b.slopes.rms.slope > 0.0);
    assert!(a.slopes.rms.slope > b.slopes.rms.slope);
    for (o, (line, channel)) in outcomes[2..].iter().zip([(4, "EMG1"), (5, "2")]) {
        let e = o.as_ref().unwrap_err().to_string();
        assert!(
            e.contains(&format!("line {line} (s1/absent.txt, channel {channel})"))
                && e.contains("cannot read")
                && e.contains("absent.txt"),
            "{e}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

fn fit(slope: f64) -> LinearFit {
    LinearFit {
        slope,
        intercept: 1.0,
        r_squared: 0.5,
        slope_std_error: 0.1,
        intercept_std_error: 0.1,
        slope_p_value: 0.01,
        n: 10,
    }
}

fn analysed(line: usize, load: &str, rms: f64, mpf: f64) -> Analysed {
    Analysed {
        row: Row {
            id: RowId {
                line,
                subject: format!("S{line}"),
                trial: "1".into(),
                load: load.into(),
                file: "f.txt".into(),
                channel: "1".into(),
            },
            path: PathBuf::from("f.txt"),
            rate_hz: None,
            range: None,
        },
        slopes: Slopes {
            channel: "EMG".into(),
            rate_hz: 1000.0,
            span: Span {
                start_s: 0.0,
                end_s: 1.0,
            },
            part_rule: PartRule::Whole,
            windows: 10,
            rms: fit(rms),
            rms_relative_pct_per_s: 100.0 * rms,
            mpf: fit(mpf),
            class: LuttmannClass::Fatigue,
        },
    }
}

/// Numeric loads group by value (`30`, `30.0` and `30 %` are one load) in
/// order of value; other loads by their text in order of appearance; the
/// statistics are those of `stats` on the same groups.
#[test]
fn loads_group_by_value_and_statistics_follow_stats() {
    let rows = [
        analysed(2, "50", 0.5, -0.30),
        analysed(3, "30", 0.1, -0.10),
        analysed(4, "30.0", 0.2, -0.12),
        analysed(5, "50", 0.6, -0.35),
        analysed(6, "30 %", 0.15, -0.11),
        analysed(7, "40", 0.3, -0.2),
        analysed(8, "40", 0.35, -0.22),
    ];
    let refs: Vec<&Analysed> = rows.iter().collect();
    let groups = load_groups(&refs, Measure::RmsSlope);
    assert_eq!(
        groups,
        vec![
            Group::new("30", vec![0.1, 0.2, 0.15]),
            Group::new("40", vec![0.3, 0.35]),
            Group::new("50", vec![0.5, 0.6]),
        ]
    );
    let stats = group_statistics(&refs, 0.05);
    assert_eq!(stats.len(), 3);
    for m in &stats {
        let groups = load_groups(&refs, m.measure);
        assert_eq!(m.anova.as_ref().unwrap(), &one_way_anova(&groups).unwrap());
        assert_eq!(
            m.tukey.as_ref().unwrap(),
            &tukey_hsd(&groups, 0.05).unwrap()
        );
        assert_eq!(m.summaries.len(), 3);
    }
    assert!((stats[0].summaries[0].mean - 0.15).abs() < 1e-15);

    let text_loads = [
        analysed(2, "heavy", 0.5, -0.3),
        analysed(3, "light", 0.1, -0.1),
        analysed(4, "heavy", 0.6, -0.4),
    ];
    let refs: Vec<&Analysed> = text_loads.iter().collect();
    let stats = group_statistics(&refs, 0.05);
    let labels: Vec<&str> = stats[2].groups.iter().map(|g| g.label.as_str()).collect();
    assert_eq!(labels, vec!["heavy", "light"]);
    // A group of one has a mean but no SD; the ANOVA still has 1 degree of freedom.
    assert_eq!(stats[2].summaries[1].n, 1);
    assert!(stats[2].summaries[1].sd.is_nan());
    assert_eq!(stats[2].anova.as_ref().unwrap().df_within, 1);

    let one_load = [analysed(2, "30", 0.1, -0.1), analysed(3, "30", 0.2, -0.2)];
    let refs: Vec<&Analysed> = one_load.iter().collect();
    let stats = group_statistics(&refs, 0.05);
    assert!(stats[0].anova.is_err() && stats[0].tukey.is_err());
    assert_eq!(stats[0].summaries[0].n, 2);
}
