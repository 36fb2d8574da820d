//! A study's recordings analysed together: a table names each recording
//! (subject, trial, load, file, channel), every recording goes through the
//! pipeline of [`crate::emg::analyze`] (SCIENCE.md 4, steps 1-10), several
//! at once, and the slopes are compared across loads (step 13: mean and SD,
//! one-way ANOVA, Tukey HSD, [`crate::emg::stats`]).
//!
//! # The table
//! CSV with a header line naming its columns, in any order and any case:
//! - `subject`, `trial`, `load`, `file`, `channel`: required, none empty;
//! - `rate` (Hz, for a text file without a time column), `from` and `to`
//!   (the analysed part in seconds, both or neither): optional, a cell may
//!   be empty (then the batch's own choice holds).
//!
//! Other columns are ignored ([`Table::ignored_columns`] names them).
//! Cells are separated by commas, or by semicolons when the header line has
//! semicolons and no comma (as spreadsheets write CSV where the comma is the
//! decimal mark); a cell may be quoted (`"a, b"`), within its line. Blank
//! lines and lines starting with `#` are skipped. A file is relative to the table's folder
//! unless absolute; a channel is a 1-based number or a label, as in
//! [`crate::emg::io::Recording::find_channel`].
//!
//! A load names the group a recording belongs to. When every load reads as
//! a number (a trailing `%` allowed), the groups are in order of value and
//! loads of equal value (`30`, `30.0`, `30 %`) are one group; otherwise they
//! are in order of first appearance and equal texts are one group.
//!
//! # Failures
//! A line that cannot be read (a missing cell, a bad number) fails alone,
//! like a recording that cannot be read or analysed: the others are still
//! analysed. Each failure ([`RowError`]) names the table, its line, the file
//! and the channel. Only a table that cannot be read as a whole (no header,
//! a required column missing) is an error of [`read_table`].

use std::path::{Path, PathBuf};
use std::sync::Arc;

use rayon::prelude::*;

use crate::emg::analysis::{analyze, AnalysisInput, AnalysisParams, PartRule};
use crate::emg::classify::LuttmannClass;
use crate::emg::io::{escape_str, read_recording, ReadOptions};
use crate::emg::loaded::{LoadedPart, Span};
use crate::emg::regression::LinearFit;
use crate::emg::stats::{self, Anova, Group, Summary, TukeyHsd};
use crate::emg::EmgError;

/// The required columns of a batch table, in the order they are reported.
pub const REQUIRED_COLUMNS: [&str; 5] = ["subject", "trial", "load", "file", "channel"];
/// The optional columns of a batch table.
pub const OPTIONAL_COLUMNS: [&str; 3] = ["rate", "from", "to"];

/// What names one line of the table: its number and its cells as written
/// (empty where the line has none).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RowId {
    /// 1-based line of the table.
    pub line: usize,
    /// Subject.
    pub subject: String,
    /// Trial.
    pub trial: String,
    /// Load (the group).
    pub load: String,
    /// File as written in the table.
    pub file: String,
    /// Channel as written in the table.
    pub channel: String,
}

/// One recording to analyse.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The line and its cells.
    pub id: RowId,
    /// The file, resolved against the table's folder.
    pub path: PathBuf,
    /// Sampling rate for a text file without a time column.
    pub rate_hz: Option<f64>,
    /// The analysed part, when the table gives one.
    pub range: Option<Span>,
}

/// A failure of one line: the line could not be read, or its recording
/// could not be read or analysed.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{}", self.describe())]
pub struct RowError {
    /// The table.
    pub table: PathBuf,
    /// The line and its cells.
    pub id: Box<RowId>,
    /// What went wrong (shared by the lines of one file that cannot be read).
    #[source]
    pub source: Arc<EmgError>,
}

impl RowError {
    fn new(table: &Path, id: RowId, source: EmgError) -> Self {
        Self {
            table: table.to_path_buf(),
            id: Box::new(id),
            source: Arc::new(source),
        }
    }

    fn describe(&self) -> String {
        let mut place = format!("{}, line {}", self.table.display(), self.id.line);
        match (self.id.file.is_empty(), self.id.channel.is_empty()) {
            (false, false) => place.push_str(&format!(
                " ({}, channel {})",
                escape_str(&self.id.file),
                escape_str(&self.id.channel)
            )),
            (false, true) => place.push_str(&format!(" ({})", escape_str(&self.id.file))),
            (true, false) => {
                place.push_str(&format!(" (channel {})", escape_str(&self.id.channel)))
            }
            (true, true) => {}
        }
        format!("{place}: {}", self.source)
    }
}

/// A batch table, read.
#[derive(Debug, Clone)]
pub struct Table {
    /// The table's file.
    pub path: PathBuf,
    /// One entry per data line, in order: the row, or why the line cannot be read.
    pub entries: Vec<Result<Row, RowError>>,
    /// Header labels of the columns that are neither required nor optional.
    pub ignored_columns: Vec<String>,
}

/// Reads a batch table from its file (module notes).
pub fn read_table(path: &Path) -> Result<Table, EmgError> {
    let bytes = crate::input::read_bytes(path).map_err(|source| EmgError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_table(path, &bytes)
}

/// Column positions of the header.
struct Columns {
    required: [usize; 5],
    rate: Option<usize>,
    from: Option<usize>,
    to: Option<usize>,
}

/// Reads a batch table already in memory; `path` names it in messages and
/// is where relative files are found from.
pub fn parse_table(path: &Path, bytes: &[u8]) -> Result<Table, EmgError> {
    let fail = |line: usize, message: String| EmgError::TextFormat {
        path: path.to_path_buf(),
        line,
        message,
    };
    let bytes = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
    let delimiter = table_delimiter(bytes);
    // Lines numbered from 1, blank and comment lines left out, each split
    // into cells by the CSV reader.
    let mut records = table_lines(bytes)
        .filter(|(_, l)| {
            let t = l.trim_ascii();
            !t.is_empty() && !t.starts_with(b"#")
        })
        .map(|(line, l)| {
            split_cells(l, delimiter)
                .map(|r| (line, r))
                .map_err(|e| (line, e))
        });
    let csv_error = |line: usize, e: csv::Error| fail(line, format!("not readable as CSV: {e}"));

    let (header_line, header) = match records.next() {
        None => return Err(fail(1, "the table holds no header line".into())),
        Some(Err((line, e))) => return Err(csv_error(line, e)),
        Some(Ok(r)) => r,
    };
    let labels: Vec<String> = header
        .iter()
        .map(|c| String::from_utf8_lossy(c).trim().to_string())
        .collect();
    let find = |name: &str| labels.iter().position(|l| l.eq_ignore_ascii_case(name));
    let mut required = [0usize; 5];
    let mut missing = Vec::new();
    for (slot, name) in required.iter_mut().zip(REQUIRED_COLUMNS) {
        match find(name) {
            Some(i) => *slot = i,
            None => missing.push(name),
        }
    }
    if !missing.is_empty() {
        return Err(fail(
            header_line,
            format!(
                "the header lacks the column{} {} (a batch table has the columns {}, and optionally {})",
                if missing.len() == 1 { "" } else { "s" },
                missing.join(", "),
                REQUIRED_COLUMNS.join(", "),
                OPTIONAL_COLUMNS.join(", ")
            ),
        ));
    }
    for (i, label) in labels.iter().enumerate() {
        if let Some(first) = labels.iter().position(|l| l.eq_ignore_ascii_case(label)) {
            let known = REQUIRED_COLUMNS
                .iter()
                .chain(&OPTIONAL_COLUMNS)
                .any(|k| k.eq_ignore_ascii_case(label));
            if first != i && known {
                return Err(fail(
                    header_line,
                    format!("the column {} is named twice", escape_str(label)),
                ));
            }
        }
    }
    let columns = Columns {
        required,
        rate: find("rate"),
        from: find("from"),
        to: find("to"),
    };
    let ignored_columns = labels
        .iter()
        .filter(|l| {
            !REQUIRED_COLUMNS
                .iter()
                .chain(&OPTIONAL_COLUMNS)
                .any(|k| k.eq_ignore_ascii_case(l))
        })
        .map(|l| escape_str(l))
        .collect();

    let folder = path.parent().unwrap_or(Path::new(""));
    let mut entries = Vec::new();
    for record in records {
        let (line, record) = record.map_err(|(line, e)| csv_error(line, e))?;
        entries.push(parse_row(path, folder, &columns, &record, line));
    }
    if entries.is_empty() {
        return Err(fail(
            header_line,
            "the table holds a header but no recordings".into(),
        ));
    }
    Ok(Table {
        path: path.to_path_buf(),
        entries,
        ignored_columns,
    })
}

/// The lines of a table numbered from 1, without their line ends (`\n`,
/// `\r\n` or a lone `\r`).
fn table_lines(bytes: &[u8]) -> impl Iterator<Item = (usize, &[u8])> {
    let mut rest = Some(bytes);
    let mut number = 0usize;
    std::iter::from_fn(move || {
        let text = rest?;
        number += 1;
        match memchr::memchr2(b'\n', b'\r', text) {
            Some(i) => {
                let crlf = text.get(i) == Some(&b'\r') && text.get(i + 1) == Some(&b'\n');
                rest = text.get(i + if crlf { 2 } else { 1 }..);
                Some((number, text.get(..i).unwrap_or_default()))
            }
            None => {
                rest = None;
                Some((number, text))
            }
        }
    })
}

/// The cells of one line (quoted cells as CSV has them).
fn split_cells(line: &[u8], delimiter: u8) -> Result<csv::ByteRecord, csv::Error> {
    let mut reader = csv::ReaderBuilder::new()
        .delimiter(delimiter)
        .has_headers(false)
        .flexible(true)
        .from_reader(line);
    let mut record = csv::ByteRecord::new();
    reader.read_byte_record(&mut record).map(|_| record)
}

/// Comma, or semicolon when the first line that is not a comment has
/// semicolons and no comma.
fn table_delimiter(bytes: &[u8]) -> u8 {
    let first = bytes
        .split(|&b| b == b'\n' || b == b'\r')
        .find(|l| {
            let t = l.trim_ascii_start();
            !t.is_empty() && !t.starts_with(b"#")
        })
        .unwrap_or_default();
    if first.contains(&b';') && !first.contains(&b',') {
        b';'
    } else {
        b','
    }
}

fn parse_row(
    table: &Path,
    folder: &Path,
    columns: &Columns,
    record: &csv::ByteRecord,
    line: usize,
) -> Result<Row, RowError> {
    let cell = |i: usize| {
        record
            .get(i)
            .map(|c| String::from_utf8_lossy(c).trim().to_string())
            .unwrap_or_default()
    };
    let [subject, trial, load, file, channel] = columns.required.map(cell);
    let id = RowId {
        line,
        subject,
        trial,
        load,
        file,
        channel,
    };
    let bad = |id: &RowId, message: String| {
        RowError::new(
            table,
            id.clone(),
            EmgError::TextFormat {
                path: table.to_path_buf(),
                line,
                message,
            },
        )
    };
    let values = [&id.subject, &id.trial, &id.load, &id.file, &id.channel];
    if let Some((name, _)) = REQUIRED_COLUMNS
        .iter()
        .zip(values)
        .find(|(_, v)| v.is_empty())
    {
        let message = if record.len() < columns.required.iter().max().map_or(0, |m| m + 1) {
            format!(
                "{} cells, too few for the header: the {name} is missing",
                record.len()
            )
        } else {
            format!("the {name} is empty")
        };
        return Err(bad(&id, message));
    }
    let number = |column: Option<usize>, name: &str| -> Result<Option<f64>, String> {
        let Some(text) = column.map(cell).filter(|t| !t.is_empty()) else {
            return Ok(None);
        };
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(Some(v)),
            _ => Err(format!("{name} '{}' is not a number", escape_str(&text))),
        }
    };
    let rate_hz = number(columns.rate, "rate").map_err(|m| bad(&id, m))?;
    if let Some(r) = rate_hz {
        if r <= 0.0 {
            return Err(bad(
                &id,
                format!("rate {r} is not a positive sampling rate"),
            ));
        }
    }
    let from = number(columns.from, "from").map_err(|m| bad(&id, m))?;
    let to = number(columns.to, "to").map_err(|m| bad(&id, m))?;
    let range = match (from, to) {
        (None, None) => None,
        (Some(start_s), Some(end_s)) => Some(Span { start_s, end_s }),
        _ => {
            return Err(bad(
                &id,
                "from and to go together: give both or neither".into(),
            ))
        }
    };
    let path = folder.join(&id.file);
    Ok(Row {
        id,
        path,
        rate_hz,
        range,
    })
}

/// What the batch does with every recording.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BatchOptions {
    /// How files are read; a row's `rate` replaces `read.rate_hz`.
    pub read: ReadOptions,
    /// The pipeline; a row's `from`/`to` replaces `params.loaded_part`.
    pub params: AnalysisParams,
}

/// The slopes of one recording, from its [`crate::emg::Analysis`].
#[derive(Debug, Clone, PartialEq)]
pub struct Slopes {
    /// EMG channel label in the file.
    pub channel: String,
    /// EMG rate in Hz.
    pub rate_hz: f64,
    /// Analysed part.
    pub span: Span,
    /// How it was chosen.
    pub part_rule: PartRule,
    /// Number of windows.
    pub windows: usize,
    /// Regression of the RMS against time (units of the recording per s).
    pub rms: LinearFit,
    /// RMS slope relative to the fitted RMS at the start, % per s (NaN
    /// where the fitted start is not positive).
    pub rms_relative_pct_per_s: f64,
    /// Regression of the median power frequency against time, Hz per s.
    pub mpf: LinearFit,
    /// Luttmann class.
    pub class: LuttmannClass,
}

/// A recording analysed.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysed {
    /// Its row of the table.
    pub row: Row,
    /// Its slopes.
    pub slopes: Slopes,
}

/// Analyses every row of `table`, several at once (rayon's pool: the
/// caller's `ThreadPool::install` sets how many), each file read once
/// however many rows name it. The outcomes are in table order, one per
/// entry; a line that could not be read stays the failure it was.
pub fn analyze_table(table: Table, options: &BatchOptions) -> Vec<Result<Analysed, RowError>> {
    let count = table.entries.len();
    let mut outcomes: Vec<Option<Result<Analysed, RowError>>> = (0..count).map(|_| None).collect();
    // Rows of one file read with one rate share the reading.
    let mut files: Vec<FileRows> = Vec::new();
    for (index, entry) in table.entries.into_iter().enumerate() {
        match entry {
            Err(e) => {
                if let Some(slot) = outcomes.get_mut(index) {
                    *slot = Some(Err(e));
                }
            }
            Ok(row) => {
                let rate = row.rate_hz.map(f64::to_bits);
                match files
                    .iter_mut()
                    .find(|f| f.path == row.path && f.rate_bits == rate)
                {
                    Some(f) => f.rows.push((index, row)),
                    None => files.push(FileRows {
                        path: row.path.clone(),
                        rate_bits: rate,
                        rows: vec![(index, row)],
                    }),
                }
            }
        }
    }
    let table_path = table.path.as_path();
    let done: Vec<(usize, Result<Analysed, RowError>)> = files
        .into_par_iter()
        .flat_map(|FileRows { path, rows, .. }| {
            let mut read = options.read.clone();
            if let Some(r) = rows.first().and_then(|(_, row)| row.rate_hz) {
                read.rate_hz = Some(r);
            }
            let recording = read_recording(&path, &read).map_err(Arc::new);
            rows.into_par_iter()
                .map(|(index, row)| {
                    let outcome = match &recording {
                        Ok(rec) => analyze_row(rec, &row, &options.params),
                        Err(e) => Err(Arc::clone(e)),
                    };
                    let outcome = outcome.map_err(|source| RowError {
                        table: table_path.to_path_buf(),
                        id: Box::new(row.id.clone()),
                        source,
                    });
                    (index, outcome.map(|slopes| Analysed { row, slopes }))
                })
                .collect::<Vec<_>>()
        })
        .collect();
    for (index, outcome) in done {
        if let Some(slot) = outcomes.get_mut(index) {
            *slot = Some(outcome);
        }
    }
    outcomes.into_iter().flatten().collect()
}

/// The rows that read one file with one rate, with their places in the table.
struct FileRows {
    path: PathBuf,
    rate_bits: Option<u64>,
    rows: Vec<(usize, Row)>,
}

/// The pipeline on one row's channel of a recording read.
fn analyze_row(
    recording: &crate::emg::io::Recording,
    row: &Row,
    params: &AnalysisParams,
) -> Result<Slopes, Arc<EmgError>> {
    let emg = recording.find_channel(&row.id.channel)?;
    let analysis = match row.range {
        Some(range) => {
            let mut own = params.clone();
            own.loaded_part = LoadedPart::Range(range);
            analyze(&AnalysisInput::emg(emg), &own)
        }
        None => analyze(&AnalysisInput::emg(emg), params),
    }?;
    Ok(Slopes {
        channel: analysis.channel,
        rate_hz: analysis.rate_hz,
        span: analysis.span,
        part_rule: analysis.part_rule,
        windows: analysis.series.len(),
        rms: analysis.rms_fit,
        rms_relative_pct_per_s: analysis.rms_slope_relative_pct_per_s,
        mpf: analysis.mpf_fit,
        class: analysis.classification.class,
    })
}

/// A short name of a Luttmann class for tables.
pub fn class_name(class: LuttmannClass) -> &'static str {
    match class {
        LuttmannClass::Fatigue => "fatigue",
        LuttmannClass::ForceIncrease => "force increase",
        LuttmannClass::Recovery => "recovery",
        LuttmannClass::ForceDecrease => "force decrease",
        LuttmannClass::NoSignificantTrend => "no significant trend",
    }
}

/// A slope compared across loads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Measure {
    /// Slope of the RMS against time (units of the recordings per s).
    RmsSlope,
    /// RMS slope relative to the fitted RMS at the start (% per s).
    RelativeRmsSlope,
    /// Slope of the median power frequency against time (Hz per s).
    MpfSlope,
}

impl Measure {
    /// The measures of [`group_statistics`], in its order.
    pub const ALL: [Measure; 3] = [Self::RmsSlope, Self::RelativeRmsSlope, Self::MpfSlope];

    /// Name for reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::RmsSlope => "RMS slope",
            Self::RelativeRmsSlope => "relative RMS slope",
            Self::MpfSlope => "MPF slope",
        }
    }

    /// Unit for reports.
    pub fn unit(self) -> &'static str {
        match self {
            Self::RmsSlope => "/s",
            Self::RelativeRmsSlope => "%/s",
            Self::MpfSlope => "Hz/s",
        }
    }

    /// The measure of one recording.
    pub fn of(self, slopes: &Slopes) -> f64 {
        match self {
            Self::RmsSlope => slopes.rms.slope,
            Self::RelativeRmsSlope => slopes.rms_relative_pct_per_s,
            Self::MpfSlope => slopes.mpf.slope,
        }
    }
}

/// One measure compared across the loads.
#[derive(Debug)]
pub struct MeasureStatistics {
    /// The measure.
    pub measure: Measure,
    /// Its values, one group per load (non-finite values left out).
    pub groups: Vec<Group>,
    /// Mean and SD per group; the SD is NaN for a group of one.
    pub summaries: Vec<Summary>,
    /// One-way ANOVA across the groups, or why there is none.
    pub anova: Result<Anova, EmgError>,
    /// Tukey HSD of all pairs of groups, or why there is none.
    pub tukey: Result<TukeyHsd, EmgError>,
}

/// The loads of `analysed` as groups: numeric loads by value, else by
/// first appearance (module notes), each labelled with its load as first
/// written; each group's values in table order, non-finite values left out.
pub fn load_groups(analysed: &[&Analysed], measure: Measure) -> Vec<Group> {
    let numeric: Option<Vec<f64>> = analysed
        .iter()
        .map(|a| load_value(&a.row.id.load))
        .collect();
    let mut groups: Vec<(Option<f64>, Group)> = Vec::new();
    for (i, a) in analysed.iter().enumerate() {
        let key = numeric.as_ref().and_then(|n| n.get(i).copied());
        let value = measure.of(&a.slopes);
        let at = groups.iter().position(|(k, g)| match (k, key) {
            (Some(k), Some(key)) => *k == key,
            _ => g.label == a.row.id.load,
        });
        let at = match at {
            Some(at) => at,
            None => {
                groups.push((key, Group::new(a.row.id.load.clone(), Vec::new())));
                groups.len() - 1
            }
        };
        if let Some((_, group)) = groups.get_mut(at).filter(|_| value.is_finite()) {
            group.values.push(value);
        }
    }
    if numeric.is_some() {
        groups.sort_by(|(a, _), (b, _)| a.unwrap_or(0.0).total_cmp(&b.unwrap_or(0.0)));
    }
    groups.into_iter().map(|(_, g)| g).collect()
}

/// A load as a number: `30`, `30.5`, `30 %`.
fn load_value(load: &str) -> Option<f64> {
    let t = load.trim();
    let t = t.strip_suffix('%').unwrap_or(t).trim_end();
    t.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// Mean and SD per load, one-way ANOVA and Tukey HSD at family-wise level
/// `alpha`, for each [`Measure`].
pub fn group_statistics(analysed: &[&Analysed], alpha: f64) -> Vec<MeasureStatistics> {
    Measure::ALL
        .iter()
        .map(|&measure| {
            let groups = load_groups(analysed, measure);
            let summaries = groups
                .iter()
                .map(|g| {
                    stats::summary(g).unwrap_or_else(|_| Summary {
                        label: g.label.clone(),
                        n: g.values.len(),
                        mean: if g.values.is_empty() {
                            f64::NAN
                        } else {
                            g.values.iter().sum::<f64>() / g.values.len() as f64
                        },
                        sd: f64::NAN,
                    })
                })
                .collect();
            let anova = stats::one_way_anova(&groups);
            let tukey = stats::tukey_hsd(&groups, alpha);
            MeasureStatistics {
                measure,
                groups,
                summaries,
                anova,
                tukey,
            }
        })
        .collect()
}

/// The header of [`slopes_csv`].
pub const SLOPES_CSV_HEADER: [&str; 22] = [
    "line",
    "subject",
    "trial",
    "load",
    "file",
    "channel",
    "rate_hz",
    "start_s",
    "end_s",
    "part_rule",
    "windows",
    "rms_slope_per_s",
    "rms_slope_se",
    "rms_slope_p",
    "rms_r_squared",
    "rms_relative_slope_pct_per_s",
    "mpf_slope_hz_per_s",
    "mpf_slope_se",
    "mpf_slope_p",
    "mpf_r_squared",
    "luttmann_class",
    "error",
];

/// The slopes of every recording as CSV, one line per table line in table
/// order; a failed line has its cells, no numbers and its error.
pub fn slopes_csv(outcomes: &[Result<Analysed, RowError>]) -> Result<Vec<u8>, EmgError> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    let io = |e: csv::Error| EmgError::InvalidParameter {
        name: "slopes CSV".into(),
        message: e.to_string(),
    };
    writer.write_record(SLOPES_CSV_HEADER).map_err(io)?;
    for outcome in outcomes {
        let (id, cells, error) = match outcome {
            Ok(a) => {
                let s = &a.slopes;
                let cells = vec![
                    s.rate_hz.to_string(),
                    s.span.start_s.to_string(),
                    s.span.end_s.to_string(),
                    format!("{:?}", s.part_rule),
                    s.windows.to_string(),
                    s.rms.slope.to_string(),
                    s.rms.slope_std_error.to_string(),
                    s.rms.slope_p_value.to_string(),
                    s.rms.r_squared.to_string(),
                    s.rms_relative_pct_per_s.to_string(),
                    s.mpf.slope.to_string(),
                    s.mpf.slope_std_error.to_string(),
                    s.mpf.slope_p_value.to_string(),
                    s.mpf.r_squared.to_string(),
                    class_name(s.class).to_string(),
                ];
                (&a.row.id, cells, String::new())
            }
            Err(e) => (&*e.id, vec![String::new(); 15], e.source.to_string()),
        };
        let mut record = vec![
            id.line.to_string(),
            id.subject.clone(),
            id.trial.clone(),
            id.load.clone(),
            id.file.clone(),
            id.channel.clone(),
        ];
        record.extend(cells);
        record.push(error);
        writer.write_record(&record).map_err(io)?;
    }
    writer.into_inner().map_err(|e| EmgError::InvalidParameter {
        name: "slopes CSV".into(),
        message: e.to_string(),
    })
}
