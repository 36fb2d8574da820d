//! Delimited text recordings: one column per channel, one row per sample.
//!
//! Rules (each chosen so a user can predict what is read):
//! - Line ends LF or CR LF; lines starting with `#` are comments.
//! - Delimiter tab, semicolon, comma or runs of whitespace; detected from the
//!   first data lines in that order of preference unless given.
//! - Decimal comma (`1,25`) is accepted when the delimiter is not a comma.
//! - A first line with a non-numeric, non-empty cell is a header of labels;
//!   a label may carry its unit as `EMG [mV]` or `Torque (N m)`.
//! - An empty cell, `NaN`, `NA` or `-` is a missing value (NaN, counted).
//!   A row with fewer cells than columns is missing its last cells; a row
//!   with more cells than the header is an error.
//! - Rows at the end of the file whose cells are all empty are dropped (a
//!   trailing blank line or a row of bare delimiters is not a sample).
//! - The rate comes from the caller or from a time column (uniform steps
//!   within 1 %); a time column is not returned as a channel.

use std::path::Path;

use crate::emg::io::{Channel, ReadOptions, Recording};
use crate::emg::EmgError;

/// Column delimiter of a text recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Delimiter {
    /// `\t`
    Tab,
    /// `,`
    Comma,
    /// `;`
    Semicolon,
    /// One or more spaces or tabs.
    Whitespace,
}

/// Reading of a column whose values stop before the other columns do (all
/// its remaining cells empty), as some acquisition systems store a slower
/// signal (e.g. a 50 Hz goniometer beside 1000 Hz EMG, in `Carl_2.txt`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShortColumns {
    /// Keep the column at the file's rate; the empty cells stay missing (NaN).
    Keep,
    /// Take the column as a slower channel covering the same duration:
    /// `rate = file rate / k` with `k = rows / values` rounded to a whole
    /// number when within one sample of it (acquisition systems sub-sample
    /// by integer factors), else the exact ratio.
    Stretch,
}

/// Parses a whole text file (already in memory).
pub fn parse_text(path: &Path, bytes: &[u8], options: &ReadOptions) -> Result<Recording, EmgError> {
    let fail = |line: usize, message: String| EmgError::TextFormat {
        path: path.to_path_buf(),
        line,
        message,
    };
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let line = bytes
            .get(..e.valid_up_to())
            .map_or(0, |b| b.iter().filter(|&&c| c == b'\n').count())
            + 1;
        fail(line, "not UTF-8 text (is this a binary file?)".into())
    })?;

    // (1-based line number, content without line end) of non-comment lines.
    let lines: Vec<(usize, &str)> = text
        .split('\n')
        .enumerate()
        .map(|(i, l)| (i + 1, l.strip_suffix('\r').unwrap_or(l)))
        .filter(|(_, l)| !l.trim_start().starts_with('#'))
        .collect();
    let Some(first_nonblank) = lines.iter().position(|(_, l)| !l.trim().is_empty()) else {
        return Err(fail(1, "the file holds no data".into()));
    };
    let lines = lines.get(first_nonblank..).unwrap_or_default();

    let delimiter = match options.delimiter {
        Some(d) => d,
        None => detect_delimiter(lines.iter().take(20).map(|(_, l)| *l)),
    };
    let decimal_comma = options
        .decimal_comma
        .unwrap_or(delimiter != Delimiter::Comma);
    if decimal_comma && delimiter == Delimiter::Comma {
        return Err(EmgError::InvalidParameter {
            name: "decimal_comma".into(),
            message: "a decimal comma cannot be read with a comma delimiter".into(),
        });
    }

    let (first_line_no, first_line) = lines.first().copied().unwrap_or((1, ""));
    let first_cells = split(first_line, delimiter);
    let is_header = match options.header {
        Some(h) => h,
        None => first_cells
            .iter()
            .any(|c| !c.trim().is_empty() && parse_cell(c, decimal_comma).is_err()),
    };
    let (labels, data_lines) = if is_header {
        let labels: Vec<String> = first_cells.iter().map(|c| c.trim().to_string()).collect();
        (Some(labels), lines.get(1..).unwrap_or_default())
    } else {
        (None, lines)
    };
    let columns = labels.as_ref().map_or(first_cells.len(), Vec::len);
    if columns == 0 {
        return Err(fail(first_line_no, "no columns found".into()));
    }

    let mut data: Vec<Vec<f64>> = vec![Vec::new(); columns];
    let mut blank_tail = 0usize; // all-empty rows seen since the last non-empty row
    for &(line_no, line) in data_lines {
        let cells = split(line, delimiter);
        if cells.len() > columns {
            return Err(fail(
                line_no,
                format!("{} cells, but the file has {columns} columns", cells.len()),
            ));
        }
        let mut row_empty = true;
        for (col, column) in data.iter_mut().enumerate() {
            let value = match cells.get(col) {
                Some(cell) => parse_cell(cell, decimal_comma).map_err(|()| {
                    fail(
                        line_no,
                        format!("column {}: '{}' is not a number", col + 1, cell.trim()),
                    )
                })?,
                None => f64::NAN,
            };
            if !value.is_nan() || cells.get(col).is_some_and(|c| !is_empty_marker(c)) {
                row_empty = false;
            }
            column.push(value);
        }
        blank_tail = if row_empty { blank_tail + 1 } else { 0 };
    }
    for column in &mut data {
        column.truncate(column.len().saturating_sub(blank_tail));
    }
    let rows = data.first().map_or(0, Vec::len);
    if rows == 0 {
        return Err(fail(
            first_line_no,
            "the file holds a header but no samples".into(),
        ));
    }

    let time_column = options.time_column.or_else(|| {
        labels
            .as_ref()
            .and_then(|ls| ls.iter().position(|l| is_time_label(l)))
    });
    if let Some(tc) = time_column {
        if tc >= columns {
            return Err(EmgError::InvalidParameter {
                name: "time_column".into(),
                message: format!("column {} does not exist ({columns} columns)", tc + 1),
            });
        }
    }
    let rate_from_time = match time_column.and_then(|tc| data.get(tc)) {
        Some(times) => Some(rate_from_times(times).map_err(|(row, m)| {
            // The row's own line (rows follow the data lines one to one).
            let line = data_lines.get(row).map_or(first_line_no, |(n, _)| *n);
            fail(line, m)
        })?),
        None => None,
    };
    let rate_hz = match (options.rate_hz, rate_from_time) {
        (Some(given), Some(found)) if ((given - found) / found).abs() > 0.01 => {
            return Err(EmgError::InvalidParameter {
                name: "rate_hz".into(),
                message: format!(
                    "{given} Hz was given but the time column of {} gives {found:.3} Hz",
                    path.display()
                ),
            })
        }
        (Some(given), _) => given,
        (None, Some(found)) => found,
        (None, None) => {
            return Err(EmgError::RateUnknown {
                path: path.to_path_buf(),
            })
        }
    };
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(EmgError::InvalidParameter {
            name: "rate_hz".into(),
            message: format!("{rate_hz} is not a positive sampling rate"),
        });
    }

    let mut channels = Vec::with_capacity(columns);
    for (col, samples) in data.into_iter().enumerate() {
        if Some(col) == time_column {
            continue;
        }
        let (label, unit) = match labels.as_ref().and_then(|ls| ls.get(col)) {
            Some(l) if !l.is_empty() => split_unit(l),
            _ => (format!("column {}", col + 1), None),
        };
        let mut channel = match options.short_columns {
            ShortColumns::Keep => Channel::new(label, rate_hz, samples),
            ShortColumns::Stretch => stretch_short(label, rate_hz, samples),
        };
        channel.unit = unit;
        channels.push(channel);
    }
    Ok(Recording {
        source: path.to_path_buf(),
        channels,
    })
}

/// Length of a short column's leading values when every cell after them is
/// missing and at least one is; `None` when the column is not short.
pub fn short_column_len(samples: &[f64]) -> Option<usize> {
    let values = samples.iter().rposition(|x| !x.is_nan())? + 1;
    let leading_complete = samples.iter().take(values).all(|x| !x.is_nan());
    (values < samples.len() && leading_complete).then_some(values)
}

fn stretch_short(label: String, rate_hz: f64, mut samples: Vec<f64>) -> Channel {
    let Some(values) = short_column_len(&samples) else {
        return Channel::new(label, rate_hz, samples);
    };
    let rows = samples.len() as f64;
    let ratio = rows / values as f64;
    let whole = ratio.round();
    // Within one sample of an integer factor: the acquisition sub-sampled by it.
    let factor = if whole >= 1.0 && (rows - whole * values as f64).abs() < whole {
        whole
    } else {
        ratio
    };
    samples.truncate(values);
    Channel::new(label, rate_hz / factor, samples)
}

fn detect_delimiter<'a>(lines: impl Iterator<Item = &'a str>) -> Delimiter {
    let sample: Vec<&str> = lines.filter(|l| !l.trim().is_empty()).collect();
    let all_have = |c: char| !sample.is_empty() && sample.iter().all(|l| l.contains(c));
    if all_have('\t') {
        Delimiter::Tab
    } else if all_have(';') {
        Delimiter::Semicolon
    } else if all_have(',') && !sample.iter().all(|l| l.trim().contains(' ')) {
        Delimiter::Comma
    } else {
        Delimiter::Whitespace
    }
}

fn split(line: &str, delimiter: Delimiter) -> Vec<&str> {
    match delimiter {
        Delimiter::Tab => line.split('\t').collect(),
        Delimiter::Comma => line.split(',').collect(),
        Delimiter::Semicolon => line.split(';').collect(),
        Delimiter::Whitespace => line.split_whitespace().collect(),
    }
}

fn is_empty_marker(cell: &str) -> bool {
    let c = cell.trim();
    c.is_empty()
}

/// A cell's value: NaN for a missing marker, `Err` for anything unreadable.
fn parse_cell(cell: &str, decimal_comma: bool) -> Result<f64, ()> {
    let c = cell.trim().trim_matches('"');
    if c.is_empty() || c == "-" || c.eq_ignore_ascii_case("nan") || c.eq_ignore_ascii_case("na") {
        return Ok(f64::NAN);
    }
    let parsed = if decimal_comma && c.contains(',') {
        c.replacen(',', ".", 1).parse::<f64>()
    } else {
        c.parse::<f64>()
    };
    match parsed {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(()),
    }
}

fn is_time_label(label: &str) -> bool {
    let l = label.trim().to_ascii_lowercase();
    [
        "time", "t", "time_s", "time [s]", "time (s)", "seconds", "time/s",
    ]
    .contains(&l.as_str())
}

/// `"EMG [mV]"` -> (`"EMG"`, `Some("mV")`); `"Torque (N m)"` likewise.
fn split_unit(label: &str) -> (String, Option<String>) {
    for (open, close) in [('[', ']'), ('(', ')')] {
        if let Some(stripped) = label.strip_suffix(close) {
            if let Some(pos) = stripped.rfind(open) {
                let name = stripped.get(..pos).unwrap_or_default().trim();
                let unit = stripped.get(pos + 1..).unwrap_or_default().trim();
                if !name.is_empty() && !unit.is_empty() {
                    return (name.to_string(), Some(unit.to_string()));
                }
            }
        }
    }
    (label.to_string(), None)
}

/// Rate from a time column: 1 / median step, requiring every step within 1 %
/// of it so that a non-uniform or garbled time column is not taken silently.
/// An error names the data row (0-based) where the column goes wrong.
fn rate_from_times(times: &[f64]) -> Result<f64, (usize, String)> {
    if let Some(row) = times.iter().position(|t| t.is_nan()) {
        return Err((row, "the time column has a missing value".into()));
    }
    let raw: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    if raw.is_empty() {
        return Err((0, "the time column needs at least two rows".into()));
    }
    let mut steps = raw.clone();
    steps.sort_by(f64::total_cmp);
    let median = steps.get(steps.len() / 2).copied().unwrap_or(0.0);
    if median <= 0.0 {
        let row = raw.iter().position(|&s| s <= 0.0).map_or(1, |i| i + 1);
        return Err((row, "the time column does not increase".into()));
    }
    if let Some((i, s)) = raw
        .iter()
        .enumerate()
        .find(|(_, s)| ((*s - median) / median).abs() > 0.01)
    {
        return Err((
            i + 1,
            format!(
                "the time column is not uniformly sampled (the step to this row, {s} s, differs from the median {median} s by {:.1} %)",
                ((s - median) / median).abs() * 100.0
            ),
        ));
    }
    Ok(1.0 / median)
}
