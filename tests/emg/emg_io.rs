//! Reading recordings: delimited text, C3D, resampling, bad files.

use std::path::{Path, PathBuf};

use myofatigue::emg::io::parse_c3d;
use myofatigue::emg::io::parse_text;
use myofatigue::emg::io::{
    align, read_recording, resample_to_rate, Channel, Delimiter, ReadOptions, ShortColumns,
};
use myofatigue::emg::EmgError;

const DATA: &str = "../shared/data";

fn data(rel: &str) -> Option<PathBuf> {
    let root = Path::new(DATA);
    if !root.is_dir() {
        println!("notice: {DATA} is absent; skipping a test on real recordings");
        return None;
    }
    Some(root.join(rel))
}

fn at_1000_hz() -> ReadOptions {
    ReadOptions {
        rate_hz: Some(1000.0),
        ..ReadOptions::default()
    }
}

fn text(content: &str, options: &ReadOptions) -> Result<myofatigue::emg::io::Recording, EmgError> {
    parse_text(Path::new("mem.txt"), content.as_bytes(), options)
}

/// Carl_2.txt holds 85260 samples of three columns at 1000 Hz; the
/// goniometer column has 4263 values and is empty after them, which the
/// reader reports as 80997 missing cells (the last, all-empty row dropped).
#[test]
fn carl_2_reports_its_missing_goniometer_cells() {
    let Some(path) = data("emg/Carl_2.txt") else {
        return;
    };
    let rec = read_recording(&path, &at_1000_hz()).unwrap();
    assert_eq!(rec.channels.len(), 3);
    let emg = rec.find_channel("1").unwrap();
    let gonio = rec.find_channel("2").unwrap();
    assert_eq!(emg.samples.len(), 85260);
    assert_eq!(emg.missing, 0);
    assert_eq!(gonio.samples.len(), 85260);
    assert_eq!(gonio.missing, 85260 - 4263);
    assert!(gonio.samples[4262].is_finite() && gonio.samples[4263].is_nan());
    println!(
        "Carl_2: EMG {} samples, goniometer {} missing cells",
        emg.samples.len(),
        gonio.missing
    );
}

/// With `ShortColumns::Stretch` the goniometer of Carl_2 becomes a complete
/// 50 Hz channel (85260 / 4263 = 20 exactly) spanning the same 85.26 s.
#[test]
fn short_columns_can_be_read_as_slower_channels() {
    let Some(path) = data("emg/Carl_2.txt") else {
        return;
    };
    let options = ReadOptions {
        short_columns: ShortColumns::Stretch,
        ..at_1000_hz()
    };
    let rec = read_recording(&path, &options).unwrap();
    let gonio = rec.channel_by_index(1).unwrap();
    assert_eq!(gonio.samples.len(), 4263);
    assert_eq!(gonio.missing, 0);
    assert!((gonio.rate_hz - 50.0).abs() < 1e-12);
    let emg = rec.channel_by_index(0).unwrap();
    assert!((gonio.duration_s() - emg.duration_s()).abs() < 1e-9);
}

/// A text file with no rate and no time column is refused with a message
/// that asks for --rate.
#[test]
fn text_without_rate_or_time_column_asks_for_a_rate() {
    let err = text("1\t2\n3\t4\n", &ReadOptions::default()).unwrap_err();
    assert!(matches!(err, EmgError::RateUnknown { .. }));
    assert!(err.to_string().contains("--rate"), "{err}");
}

/// A comma-separated file with a header and a time column: the rate comes
/// from the time steps (0.001 s -> 1000 Hz), the time column is not a
/// channel, and units in brackets are split from labels.
#[test]
fn comma_file_with_header_takes_its_rate_from_the_time_column() {
    let content = "time,EMG [mV],Torque (N m)\r\n0.000,1.5,10\r\n0.001,-2.5,11\r\n0.002,0.5,12\r\n";
    let rec = text(content, &ReadOptions::default()).unwrap();
    assert_eq!(rec.channels.len(), 2);
    let emg = rec.channel_by_label("EMG").unwrap();
    assert!((emg.rate_hz - 1000.0).abs() < 1e-6);
    assert_eq!(emg.unit.as_deref(), Some("mV"));
    assert_eq!(emg.samples, vec![1.5, -2.5, 0.5]);
    assert_eq!(
        rec.channel_by_label("torque").unwrap().unit.as_deref(),
        Some("N m")
    );
}

/// Semicolons with decimal commas, whitespace-separated columns and a
/// missing cell (NaN, counted) are all read.
#[test]
fn semicolon_decimal_comma_and_whitespace_files_are_read() {
    let rec = text("a;b\n1,25;2\n-0,5;\n3;4,75\n", &at_1000_hz()).unwrap();
    let a = rec.channel_by_label("a").unwrap();
    let b = rec.channel_by_label("b").unwrap();
    assert_eq!(a.samples, vec![1.25, -0.5, 3.0]);
    assert_eq!(b.missing, 1);
    assert!(b.samples[1].is_nan() && b.samples[2] == 4.75);

    let rec = text("  1   2.5\n 3  -4e-1\n", &at_1000_hz()).unwrap();
    assert_eq!(rec.channels[1].samples, vec![2.5, -0.4]);
    assert_eq!(rec.channels[0].label, "column 1");
    let forced = ReadOptions {
        delimiter: Some(Delimiter::Whitespace),
        ..at_1000_hz()
    };
    assert_eq!(text("1 2\n3 4\n", &forced).unwrap().channels.len(), 2);
}

/// A cell that is not a number is an error naming the file, line and column.
#[test]
fn a_bad_cell_names_its_line_and_column() {
    let err = text("1\t2\n3\t4\n5\tx7\n", &at_1000_hz()).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, EmgError::TextFormat { line: 3, .. }), "{msg}");
    assert!(msg.contains("mem.txt") && msg.contains("column 2"), "{msg}");
    let err = text("1\t2\n3\t4\t5\n", &at_1000_hz()).unwrap_err();
    assert!(matches!(err, EmgError::TextFormat { line: 2, .. }), "{err}");
}

/// A non-uniform time column is refused rather than turned into a rate.
#[test]
fn a_non_uniform_time_column_is_refused() {
    let err = text(
        "t,x\n0,1\n0.001,2\n0.003,3\n0.004,4\n",
        &ReadOptions::default(),
    )
    .unwrap_err();
    assert!(err.to_string().contains("uniformly"), "{err}");
}

/// Missing samples are filled by linear interpolation on request, ends held.
#[test]
fn missing_samples_fill_by_linear_interpolation() {
    let nan = f64::NAN;
    let mut c = Channel::new("x", 10.0, vec![nan, 1.0, nan, nan, 4.0, nan]);
    assert_eq!(c.missing, 4);
    assert!(c.complete_samples().is_err());
    c.fill_missing_linear().unwrap();
    assert_eq!(c.samples, vec![1.0, 1.0, 2.0, 3.0, 4.0, 4.0]);
    assert_eq!(c.missing, 0);
}

/// Channels are found by 1-based number or label; an unknown one is an
/// error listing what exists.
#[test]
fn channels_are_found_by_number_or_label() {
    let rec = text("emg\tangle\n1\t2\n", &at_1000_hz()).unwrap();
    assert_eq!(rec.find_channel("2").unwrap().label, "angle");
    assert_eq!(rec.find_channel("EMG").unwrap().label, "emg");
    let err = rec.find_channel("torque").unwrap_err();
    assert!(err.to_string().contains("1 'emg'"), "{err}");
    assert!(rec.find_channel("0").is_err() && rec.find_channel("3").is_err());
}

/// Linear resampling reproduces a ramp exactly, and signals at 1111, 300
/// and 50 Hz are put on one time base ending with the shortest.
#[test]
fn signals_at_different_rates_align_on_one_time_base() {
    let ramp = |rate: f64, n: usize| {
        Channel::new(
            "r",
            rate,
            (0..n).map(|i| 2.0 * i as f64 / rate + 1.0).collect(),
        )
    };
    let emg = ramp(1111.0, 11110); // 10 s
    let torque = ramp(300.0, 2701); // 9 s
    let angle = ramp(50.0, 476); // 9.5 s
    let up = resample_to_rate(&torque, 1111.0).unwrap();
    assert_eq!(up.samples.len(), (9.0f64 * 1111.0).floor() as usize + 1);
    for (k, v) in up.samples.iter().enumerate() {
        assert!((v - (2.0 * k as f64 / 1111.0 + 1.0)).abs() < 1e-9);
    }
    let aligned = align(&[&emg, &torque, &angle], 1111.0).unwrap();
    let n = aligned[0].samples.len();
    assert!(aligned.iter().all(|c| c.samples.len() == n));
    assert_eq!(n, 9 * 1111 + 1);
    for c in &aligned {
        assert!((c.samples[n - 1] - 19.0).abs() < 1e-9);
    }
}

fn be16(b: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([b[at], b[at + 1]])
}

/// The gait C3D: 44 analog channels at 2000 Hz with 644 * 20 samples each,
/// checked against the file's own header words (frames, samples per
/// frame), 16 labelled EMG channels of named muscles, and every value equal
/// to what the independent `c3dio` reader yields (scale applied).
#[test]
fn gait_c3d_reads_all_analog_channels_with_their_scales() {
    let Some(path) = data("c3d/gait_emg_2000hz.c3d") else {
        return;
    };
    let bytes = std::fs::read(&path).unwrap();
    let c3d = parse_c3d(&path, &bytes).unwrap();
    let header_frames = (be16(&bytes, 8) - be16(&bytes, 6) + 1) as usize;
    let header_per_channel = be16(&bytes, 18) as usize;
    let header_analog_total = be16(&bytes, 4) as usize;
    assert_eq!((header_frames, header_per_channel), (644, 20));
    assert_eq!(c3d.frames, header_frames);
    assert_eq!(c3d.point_count, 26);
    assert_eq!(c3d.point_rate_hz, 100.0);
    assert_eq!(c3d.analog.len(), 44);
    assert_eq!(c3d.analog.len() * header_per_channel, header_analog_total);
    assert_eq!(c3d.analog_rate_hz, 2000.0);
    for ch in &c3d.analog {
        assert_eq!(ch.samples.len(), 644 * 20, "{}", ch.label);
        assert_eq!(ch.rate_hz, 2000.0);
        assert_eq!(ch.missing, 0);
    }
    let named_emg: Vec<&str> = c3d
        .analog
        .iter()
        .map(|c| c.label.as_str())
        .filter(|l| l.starts_with("EMG_") && !l.starts_with("EMG_B"))
        .collect();
    assert_eq!(named_emg.len(), 16, "{named_emg:?}");
    assert!(named_emg.contains(&"EMG_R_Tibialis Anterior"));
    assert_eq!(c3d.analog[0].label, "FP1_Fx");
    assert_eq!(c3d.analog[0].unit.as_deref(), Some("V"));

    let other = c3dio::C3d::load_path(path.clone()).unwrap();
    assert_eq!(other.analog.labels.len(), 44);
    let mut worst = 0.0f64;
    for (j, ch) in c3d.analog.iter().enumerate() {
        assert_eq!(ch.label, other.analog.labels[j]);
        for (i, v) in ch.samples.iter().enumerate() {
            worst = worst.max((v - other.analog[(i, j)]).abs());
        }
    }
    assert!(worst < 1e-9, "largest difference from c3dio: {worst}");
    // The force-plate channels carry scale -1: a scale that was not applied would flip them.
    assert!(c3d.analog[0].samples[0] == other.analog[(0, 0)]);
}

/// A truncated C3D is an error naming the data section, not a short read.
#[test]
fn a_truncated_c3d_is_an_error_naming_the_data_section() {
    let Some(path) = data("c3d/gait_emg_2000hz.c3d") else {
        return;
    };
    let bytes = std::fs::read(&path).unwrap();
    let err = parse_c3d(&path, &bytes[..bytes.len() - 1000]).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("data section") && msg.contains("truncated"),
        "{msg}"
    );
    assert!(msg.contains("gait_emg_2000hz.c3d"), "{msg}");
    let err = parse_c3d(&path, &bytes[..300]).unwrap_err();
    assert!(matches!(err, EmgError::C3dFormat { .. }), "{err}");
}

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
}

/// Truncated, byte-flipped and random C3D files give an `Ok` or an error,
/// never a panic (600 mutations of the real file plus random bytes).
#[test]
fn mangled_c3d_files_never_panic() {
    let Some(path) = data("c3d/gait_emg_2000hz.c3d") else {
        return;
    };
    let original = std::fs::read(&path).unwrap();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    // Keep the first 40 frames so every mutation parses quickly.
    let head = &original[..11 * 512 + 40 * 3936];
    for cut in (0..6000).step_by(7) {
        let _ = parse_c3d(&path, &head[..cut]);
    }
    for _ in 0..600 {
        let mut b = head.to_vec();
        for _ in 0..1 + rng.next() % 8 {
            let i = (rng.next() % 6000) as usize;
            b[i] = rng.next() as u8;
        }
        let _ = parse_c3d(&path, &b);
    }
    for len in [0usize, 1, 2, 511, 512, 513, 2048, 9000] {
        let b: Vec<u8> = (0..len).map(|_| rng.next() as u8).collect();
        let _ = parse_c3d(&path, &b);
        let mut c = b.clone();
        if c.len() > 1 {
            c[1] = 0x50;
        }
        let _ = parse_c3d(&path, &c);
    }
}

/// Truncated and garbled text files give an `Ok` or an error, never a panic.
#[test]
fn mangled_text_files_never_panic() {
    let content =
        "time;EMG [mV];angle\r\n0,000;1,5;-2\r\n0,001;-2,5;\r\n0,002;0,5;-3\r\n0,003;1;-4\r\n";
    let bytes = content.as_bytes();
    let mut rng = Rng(42);
    for cut in 0..bytes.len() {
        let _ = parse_text(Path::new("cut.txt"), &bytes[..cut], &ReadOptions::default());
        let _ = parse_text(Path::new("cut.txt"), &bytes[..cut], &at_1000_hz());
    }
    for _ in 0..2000 {
        let mut b = bytes.to_vec();
        for _ in 0..1 + rng.next() % 4 {
            let i = (rng.next() as usize) % b.len();
            b[i] = rng.next() as u8;
        }
        let _ = parse_text(Path::new("flip.txt"), &b, &ReadOptions::default());
    }
    let garbage: Vec<u8> = (0..4096).map(|_| rng.next() as u8).collect();
    let err = parse_text(Path::new("g.txt"), &garbage, &at_1000_hz()).unwrap_err();
    assert!(matches!(err, EmgError::TextFormat { .. }), "{err}");
}

/// A file that does not exist is an I/O error naming it.
#[test]
fn a_missing_file_is_an_error_naming_it() {
    let err = read_recording(Path::new("no/such/file.txt"), &at_1000_hz()).unwrap_err();
    assert!(err.to_string().contains("no/such/file.txt"), "{err}");
}

/// Labels and sample bits of channels (NaN equals NaN here).
fn bits(channels: &[Channel]) -> Vec<(String, Vec<u64>)> {
    channels
        .iter()
        .map(|c| {
            (
                c.label.clone(),
                c.samples.iter().map(|x| x.to_bits()).collect(),
            )
        })
        .collect()
}

/// The same samples with LF, CR LF, CR alone (old Mac files) and a mix of
/// the three as line ends read alike, and a bad cell is placed on its line
/// whichever line end counts it.
#[test]
fn lf_crlf_and_lone_cr_line_ends_read_alike() {
    let rows = [
        "time\tEMG\tangle",
        "0.000\t1.5\t-2",
        "0.001\t-2.5\t",
        "0.002\t0.5\t-3",
    ];
    let mut reads = Vec::new();
    for end in ["\n", "\r\n", "\r"] {
        let content = rows.join(end) + end;
        let rec = text(&content, &ReadOptions::default()).unwrap();
        assert_eq!(rec.channels.len(), 2, "{end:?}");
        assert_eq!(rec.channels[0].samples, vec![1.5, -2.5, 0.5], "{end:?}");
        assert_eq!(rec.channels[1].missing, 1, "{end:?}");
        assert!((rec.channels[0].rate_hz - 1000.0).abs() < 1e-6, "{end:?}");
        reads.push(bits(&rec.channels));
    }
    let mixed = format!("{}\r{}\n{}\r\n{}\r", rows[0], rows[1], rows[2], rows[3]);
    reads.push(bits(
        &text(&mixed, &ReadOptions::default()).unwrap().channels,
    ));
    assert!(reads.iter().all(|r| r == &reads[0]), "{reads:?}");

    for end in ["\n", "\r\n", "\r"] {
        let content = ["1\t2", "3\t4", "5\tx"].join(end);
        let err = text(&content, &at_1000_hz()).unwrap_err().to_string();
        assert!(
            err.contains("line 3") && err.contains("column 2"),
            "{end:?}: {err}"
        );
    }
    // A CR CR LF is a lone CR and then a CR LF: an empty row between.
    let rec = text("1\r\r\n2\n", &at_1000_hz()).unwrap();
    assert_eq!(rec.channels[0].samples.len(), 3);
    assert_eq!(rec.channels[0].missing, 1);
    // A non-UTF-8 byte is placed on its line with CR line ends too.
    let err = parse_text(Path::new("cr.txt"), b"1\r2\r\xff\r", &at_1000_hz()).unwrap_err();
    assert!(err.to_string().contains("line 3"), "{err}");
}

/// A line of more cells than any recording has channels is refused on its
/// line, not read as that many one-sample channels.
#[test]
fn a_line_wider_than_any_recording_is_refused() {
    use myofatigue::emg::io::MAX_COLUMNS;
    let line = vec!["0.5"; MAX_COLUMNS + 1].join("\t");
    let err = text(&format!("# comment\n{line}\n"), &at_1000_hz())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("line 2") && err.contains("cells on one line"),
        "{err}"
    );
    let rec = text(&vec!["0.5"; 300].join("\t"), &at_1000_hz()).unwrap();
    assert_eq!(rec.channels.len(), 300);
}

/// The reader's own number parsing gives the very `f64` that `str::parse`
/// gives, for short and long decimals, signs, exponents and decimal commas.
#[test]
fn numbers_read_exactly_as_the_standard_parser_reads_them() {
    let mut rng = Rng(7);
    let mut cells: Vec<String> = [
        "0",
        "-0",
        "+1.5",
        "1.",
        ".5",
        "-.25",
        "1e-5",
        "2.5E3",
        "9007199254740993",
        "12345678901234567890",
        "0.1234567890123456789012",
        "123456789.123456789",
        "-999999.999999",
        "0.30000000000000004",
        "1.7976931348623157e308",
        "4.9e-324",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for i in 0..5000 {
        let x = (rng.next() >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        let scale = 10f64.powi((rng.next() % 12) as i32 - 4);
        cells.push(match i % 4 {
            0 => format!("{}", x * scale),
            1 => format!("{:.6}", x * scale),
            2 => format!("{:.3}", x * 4096.0),
            _ => format!("{}", (rng.next() % 100_000) as i64 - 50_000),
        });
    }
    let rec = text(&cells.join("\n"), &at_1000_hz()).unwrap();
    let samples = &rec.channels[0].samples;
    assert_eq!(samples.len(), cells.len());
    for (cell, &v) in cells.iter().zip(samples) {
        let want = cell.parse::<f64>().unwrap();
        assert_eq!(v.to_bits(), want.to_bits(), "{cell}");
    }
    let comma: Vec<String> = cells
        .iter()
        .take(400)
        .map(|c| c.replace('.', ","))
        .collect();
    let rec = text(&comma.join("\n"), &at_1000_hz()).unwrap();
    for (cell, &v) in cells.iter().zip(&rec.channels[0].samples) {
        assert_eq!(
            v.to_bits(),
            cell.parse::<f64>().unwrap().to_bits(),
            "{cell}"
        );
    }
}

/// Samples land in columns of about their own size (8 bytes a cell), not
/// in a list of lines or cells: each column's capacity is within 1/8 of
/// its length.
#[test]
fn text_columns_are_compact() {
    let mut content = String::new();
    for i in 0..20_000 {
        content.push_str(&format!("{}\t{:.4}\t{}\r\n", i, (i as f64).sin(), i % 7));
    }
    // Shorter lines later than the first: the reserved room is given back.
    for i in 0..20_000 {
        content.push_str(&format!("{}\t0\t1\n", i % 10));
    }
    let rec = text(&content, &at_1000_hz()).unwrap();
    for c in &rec.channels {
        assert_eq!(c.samples.len(), 40_000);
        assert!(
            c.samples.capacity() <= 40_000 + 40_000 / 8 + 16,
            "{}",
            c.samples.capacity()
        );
    }
}

/// Control characters in a header label and in a bad cell are written
/// escaped, so no message or table sends them to a terminal.
#[test]
fn control_characters_from_text_files_are_escaped() {
    let rec = text("EMG\u{1b}[2J\tb\n1\t2\n", &at_1000_hz()).unwrap();
    assert_eq!(rec.channels[0].label, "EMG\\x1b[2J");
    let err = text("1\t2\n3\tx\u{7}y\n", &at_1000_hz())
        .unwrap_err()
        .to_string();
    assert!(err.contains("'x\\x07y'") && !err.contains('\u{7}'), "{err}");
}

/// Each record of a C3D parameter section: (its byte offset, the offset of
/// its pointer to the next, its id, its name).
fn c3d_records(b: &[u8]) -> Vec<(usize, usize, i8, Vec<u8>)> {
    let mut out = Vec::new();
    let mut at = (b[0] as usize - 1) * 512 + 4;
    loop {
        let n = (b[at] as i8).unsigned_abs() as usize;
        if n == 0 {
            break;
        }
        let ptr = at + 2 + n;
        out.push((at, ptr, b[at + 1] as i8, b[at + 2..ptr].to_vec()));
        let next = i16::from_le_bytes([b[ptr], b[ptr + 1]]);
        if next == 0 {
            break;
        }
        at = ptr + next as usize;
    }
    out
}

fn set_pointer(b: &mut [u8], ptr: usize, target: i64) {
    let next = (target - ptr as i64) as i16;
    b[ptr..ptr + 2].copy_from_slice(&next.to_le_bytes());
}

/// Writes `bytes` as a C3D file in a fresh folder and reads it as a user would.
fn read_c3d_copy(
    bytes: &[u8],
) -> (
    Result<myofatigue::emg::io::Recording, EmgError>,
    tempfile::TempDir,
) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mangled.c3d");
    std::fs::write(&path, bytes).unwrap();
    (read_recording(&path, &ReadOptions::default()), dir)
}

/// A parameter record pointing back to an earlier record (the chain loops)
/// is an error naming the file and the record's byte offset; before, the
/// reader stopped there and lost every analog channel after it.
#[test]
fn a_c3d_parameter_chain_that_loops_is_an_error_naming_the_byte() {
    let Some(path) = data("c3d/gait_emg_2000hz.c3d") else {
        return;
    };
    let original = std::fs::read(&path).unwrap();
    let records = c3d_records(&original);
    let analog = records
        .iter()
        .position(|r| r.2 < 0 && r.3 == b"ANALOG")
        .expect("an ANALOG group");
    assert!(analog >= 3);
    let (at, ptr, _, _) = records[analog - 1];
    let mut b = original.clone();
    set_pointer(&mut b, ptr, records[1].0 as i64);
    let (got, _dir) = read_c3d_copy(&b);
    let msg = got.unwrap_err().to_string();
    assert!(msg.contains("mangled.c3d"), "{msg}");
    assert!(msg.contains(&format!("record at byte {at}")), "{msg}");
    assert!(
        msg.contains(&format!("points to byte {}", records[1].0)),
        "{msg}"
    );
    assert!(msg.contains("loop"), "{msg}");

    // A record pointing to itself or to a place before it, not a record.
    let mut b = original.clone();
    set_pointer(&mut b, ptr, at as i64);
    let msg = read_c3d_copy(&b).0.unwrap_err().to_string();
    assert!(msg.contains(&format!("record at byte {at}")), "{msg}");
    let mut b = original.clone();
    set_pointer(&mut b, ptr, at as i64 - 3);
    let msg = read_c3d_copy(&b).0.unwrap_err().to_string();
    assert!(msg.contains("at or before itself"), "{msg}");
}

/// A pointer past the parameter section's end, and a section cut short by
/// the file's end, are errors naming the byte, not a silent stop.
#[test]
fn c3d_pointers_out_of_range_and_cut_sections_are_errors() {
    let Some(path) = data("c3d/gait_emg_2000hz.c3d") else {
        return;
    };
    let original = std::fs::read(&path).unwrap();
    let records = c3d_records(&original);
    let start = (original[0] as usize - 1) * 512;
    let section_end = start + original[start + 2] as usize * 512;
    let (at, ptr, _, _) = records[4];
    let mut b = original.clone();
    set_pointer(&mut b, ptr, section_end as i64 + 100);
    let msg = read_c3d_copy(&b).0.unwrap_err().to_string();
    assert!(msg.contains(&format!("record at byte {at}")), "{msg}");
    assert!(msg.contains("past the section's end"), "{msg}");

    // Cut inside the parameter section: every cut is an error, none an
    // empty recording.
    for cut in (520..section_end).step_by(97) {
        let err = parse_c3d(&path, &original[..cut]).unwrap_err();
        assert!(matches!(err, EmgError::C3dFormat { .. }), "{cut}: {err}");
    }
}

/// Control bytes and bytes that are not UTF-8 in a C3D parameter's name
/// appear escaped in the error naming it, and in a channel label (which
/// `emg info` prints) likewise.
#[test]
fn control_bytes_in_c3d_names_and_labels_are_escaped() {
    let Some(path) = data("c3d/gait_emg_2000hz.c3d") else {
        return;
    };
    let original = std::fs::read(&path).unwrap();
    let records = c3d_records(&original);
    let (at, ptr, _, name) = records.iter().find(|r| r.2 > 0).cloned().unwrap();
    assert!(name.len() >= 3);
    let mut b = original.clone();
    b[at + 2] = 0x1b;
    b[at + 3] = 0xff;
    b[ptr + 2] = 7; // no such data type
    let msg = read_c3d_copy(&b).0.unwrap_err().to_string();
    assert!(
        msg.contains("\\x1b\\xff") && msg.contains("unknown data type 7"),
        "{msg}"
    );
    assert!(
        !msg.contains('\u{1b}') && !msg.contains('\u{fffd}'),
        "{msg}"
    );

    let mut b = original.clone();
    let label_at = b.windows(6).position(|w| w == b"FP1_Fx").unwrap();
    b[label_at + 1] = 0x07;
    let c3d = parse_c3d(&path, &b).unwrap();
    assert_eq!(c3d.analog[0].label, "F\\x071_Fx");
}

/// Resampling that would multiply the samples by more than 1000 (a time
/// column with a step of 1e6 s makes a rate of 1e-6 Hz; the fuzzing
/// campaign found the 250 Hz resampling of such a file taking 12 s and
/// 2 GB) is an error naming the channel; an ordinary upsampling works.
#[test]
fn resampling_that_would_only_fill_memory_is_refused() {
    let wild = Channel::new("EMG1", 1e-6, vec![1.0, 2.0]);
    let e = resample_to_rate(&wild, 250.0).unwrap_err().to_string();
    assert!(
        e.contains("EMG1") && e.contains("more than 1000 times"),
        "{e}"
    );
    let fine = Channel::new("EMG1", 1000.0, vec![0.0; 2000]);
    assert_eq!(resample_to_rate(&fine, 2000.0).unwrap().samples.len(), 3999);
}

/// Both readings of one text agree to the bit: the same channels (labels,
/// units, rates, missing counts, every sample's bits, NaN included) and the
/// same rate source, or the same error message.
fn assert_same_reading(bytes: &[u8], options: &ReadOptions, what: &str) {
    use myofatigue::emg::io::parse_text_cell_by_cell;
    let path = Path::new("same.txt");
    let new = parse_text(path, bytes, options);
    let old = parse_text_cell_by_cell(path, bytes, options);
    match (new, old) {
        (Ok(n), Ok(o)) => {
            assert_eq!(bits(&n.channels), bits(&o.channels), "{what}");
            let meta = |r: &myofatigue::emg::io::Recording| {
                r.channels
                    .iter()
                    .map(|c| (c.unit.clone(), c.rate_hz.to_bits(), c.missing))
                    .collect::<Vec<_>>()
            };
            assert_eq!(meta(&n), meta(&o), "{what}");
            assert_eq!(n.rate_source, o.rate_source, "{what}");
        }
        (Err(n), Err(o)) => assert_eq!(n.to_string(), o.to_string(), "{what}"),
        (n, o) => panic!(
            "{what}: one reading failed: {:?} / {:?}",
            n.map(|_| ()),
            o.map(|_| ())
        ),
    }
}

/// The one-pass reading of plain lines gives what the cell-by-cell reading
/// gives, to the bit, on the shared recordings (CR LF, empty goniometer
/// cells, short columns kept and stretched).
#[test]
fn plain_lines_read_as_cell_by_cell_on_the_shared_recordings() {
    for name in ["emg/Carl_1.txt", "emg/Carl_2.txt", "emg/FDI-1.txt"] {
        let Some(path) = data(name) else {
            return;
        };
        let bytes = std::fs::read(&path).unwrap();
        for short_columns in [ShortColumns::Keep, ShortColumns::Stretch] {
            let options = ReadOptions {
                short_columns,
                ..at_1000_hz()
            };
            assert_same_reading(&bytes, &options, name);
        }
        assert_same_reading(&bytes, &ReadOptions::default(), name);
    }
}

/// The one-pass reading of plain lines gives what the cell-by-cell reading
/// gives, to the bit or to the error message, on texts made of edge cases:
/// exponents, signs, `nan`/`NA`/`-`, blanks, quoted and padded cells,
/// decimal commas, long mantissas, overflow, CR LF, LF and lone CR, tabs,
/// semicolons, commas and whitespace, short and long rows, comments.
#[test]
fn plain_lines_read_as_cell_by_cell_on_edge_cases() {
    let cells = [
        "0",
        "-0",
        "+1.5",
        "1.",
        ".5",
        "-.25",
        "+.5",
        "1e-5",
        "2.5E3",
        "2.5e+3",
        "-1.5E-3",
        "1e400",
        "-1e400",
        "1e-400",
        "4.9e-324",
        "1.7976931348623157e308",
        "9007199254740993",
        "12345678901234567890",
        "0.1234567890123456789012",
        "123456789.123456789",
        "0.30000000000000004",
        "nan",
        "NaN",
        "-nan",
        "NA",
        "-",
        "inf",
        "-inf",
        "infinity",
        "",
        " ",
        " 1.5",
        "2.5 ",
        "\"3.5\"",
        "1,25",
        "-0,5",
        "1e",
        "1e+",
        "e5",
        ".",
        "-",
        "+",
        "1.5.3",
        "0x10",
        "1_000",
        "12abc",
        "\u{a0}7",
        "1\u{a0}",
        "\u{b}2",
    ];
    let mut rng = Rng(2024);
    let delimiters = [
        ("\t", Some(Delimiter::Tab)),
        (";", Some(Delimiter::Semicolon)),
        (",", Some(Delimiter::Comma)),
        (" ", Some(Delimiter::Whitespace)),
        ("  \t ", Some(Delimiter::Whitespace)),
        ("\t", None),
        (";", None),
        (",", None),
        (" ", None),
    ];
    for (d, (sep, delimiter)) in delimiters.iter().enumerate() {
        for end in ["\n", "\r\n", "\r"] {
            for case in 0..60 {
                let columns = 1 + (rng.next() % 4) as usize;
                let mut text = String::new();
                if case % 3 == 0 {
                    text.push_str("# a comment line");
                    text.push_str(end);
                }
                if case % 4 == 1 {
                    let labels: Vec<String> =
                        (0..columns).map(|c| format!("EMG{c} [mV]")).collect();
                    text.push_str(&labels.join(sep));
                    text.push_str(end);
                }
                for row in 0..40 {
                    // Mostly plain numbers; every few rows an edge case.
                    let n = if rng.next().is_multiple_of(8) {
                        1 + (rng.next() as usize) % (columns + 1)
                    } else {
                        columns
                    };
                    let line: Vec<String> = (0..n)
                        .map(|_| {
                            if rng.next().is_multiple_of(6) {
                                cells[(rng.next() as usize) % cells.len()].to_string()
                            } else {
                                let x = (rng.next() >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                                match rng.next() % 3 {
                                    0 => format!("{:.6}", x),
                                    1 => format!("{}", x * 1e4),
                                    _ => format!("{:e}", x),
                                }
                            }
                        })
                        .collect();
                    text.push_str(&line.join(sep));
                    if row % 13 == 5 {
                        text.push_str(end);
                        text.push_str("  # an indented comment");
                    }
                    text.push_str(end);
                }
                if case % 5 == 2 {
                    text.push_str(end);
                    text.push_str(&sep.repeat(columns - 1));
                    text.push_str(end);
                }
                for options in [
                    ReadOptions {
                        delimiter: *delimiter,
                        ..at_1000_hz()
                    },
                    ReadOptions {
                        delimiter: *delimiter,
                        decimal_comma: Some(false),
                        short_columns: ShortColumns::Stretch,
                        ..at_1000_hz()
                    },
                ] {
                    let what = format!("delimiter {d}, end {end:?}, case {case}:\n{text}");
                    assert_same_reading(text.as_bytes(), &options, &what);
                }
            }
        }
    }
}
