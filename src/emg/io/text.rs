//! Delimited text recordings: one column per channel, one row per sample.
//!
//! Rules (each chosen so a user can predict what is read):
//! - Line ends LF, CR LF or CR alone (old Mac files), mixed as they come;
//!   lines starting with `#` are comments.
//! - At most [`MAX_COLUMNS`] columns.
//! - Delimiter tab, semicolon, comma or runs of whitespace; detected from the
//!   first data lines in that order of preference unless given.
//! - Decimal comma (`1,25`) is accepted when the delimiter is not a comma.
//! - A first line with a non-numeric, non-empty cell is a header of labels;
//!   a label may carry its unit as `EMG [mV]` or `Torque (N m)`; control
//!   characters in labels and in messages are written escaped (`\x1b`).
//! - An empty cell, `NaN`, `NA` or `-` is a missing value (NaN, counted).
//!   A row with fewer cells than columns is missing its last cells; a row
//!   with more cells than the header is an error.
//! - Rows at the end of the file whose cells are all empty are dropped (a
//!   trailing blank line or a row of bare delimiters is not a sample).
//! - The rate comes from the caller or from a time column (uniform steps
//!   within 1 %); a time column is not returned as a channel. A time column
//!   is the one the caller names, the one whose header label says time, or,
//!   in a file without a header, the first column when it reads as time in
//!   seconds: at least two columns and three rows, every value present,
//!   steps uniform within 1 % and shorter than 1 s (a sample counter 0, 1,
//!   2, ... is not time). The
//!   recording says where its rate came from ([`RateSource`]); a given rate
//!   that differs from the column's by more than 1 % is an error.

use std::path::Path;

use crate::emg::io::{escape_str, Channel, RateSource, ReadOptions, Recording};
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

/// Most columns a text recording may have. A line of more cells is far
/// beyond any acquisition system's channel count; it is one signal written
/// across a line (or a file whose line ends were lost), and reading it as
/// that many one-sample channels would cost hundreds of bytes per cell.
pub const MAX_COLUMNS: usize = 65_536;

/// Lines of a text, each without its line end (`\n`, `\r\n` or a lone
/// `\r`), numbered from 1, comment lines (`#` after leading blanks) skipped.
/// A copy restarts at the same place, which is how the reader looks ahead
/// (delimiter, header) without keeping a list of lines.
#[derive(Clone)]
struct Lines<'a> {
    rest: &'a str,
    /// Number of the last line returned (or skipped).
    line_no: usize,
    done: bool,
}

impl<'a> Lines<'a> {
    fn new(text: &'a str) -> Self {
        Self {
            rest: text,
            line_no: 0,
            done: false,
        }
    }

    /// Next line, comments included.
    fn next_raw(&mut self) -> Option<(usize, &'a str)> {
        if self.done {
            return None;
        }
        self.line_no += 1;
        let bytes = self.rest.as_bytes();
        match memchr::memchr2(b'\n', b'\r', bytes) {
            Some(i) => {
                let crlf = bytes.get(i) == Some(&b'\r') && bytes.get(i + 1) == Some(&b'\n');
                let line = self.rest.get(..i).unwrap_or_default();
                // Line ends are ASCII, so both cuts fall on character boundaries.
                self.rest = self
                    .rest
                    .get(i + if crlf { 2 } else { 1 }..)
                    .unwrap_or_default();
                Some((self.line_no, line))
            }
            None => {
                self.done = true;
                Some((self.line_no, self.rest))
            }
        }
    }
}

impl<'a> Iterator for Lines<'a> {
    type Item = (usize, &'a str);

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            let (no, line) = self.next_raw()?;
            if !line.trim_start().starts_with('#') {
                return Some((no, line));
            }
        }
    }
}

/// 1-based line of byte `at`, counting `\n`, `\r\n` and lone `\r` as line ends.
fn line_of(bytes: &[u8], at: usize) -> usize {
    let head = bytes.get(..at).unwrap_or(bytes);
    let lone_cr = head
        .windows(2)
        .filter(|w| w.first() == Some(&b'\r') && w.get(1) != Some(&b'\n'))
        .count()
        + usize::from(head.last() == Some(&b'\r') && bytes.get(at) != Some(&b'\n'));
    head.iter().filter(|&&c| c == b'\n').count() + lone_cr + 1
}

/// Parses a whole text file (already in memory) in one pass, straight into
/// one `Vec<f64>` per column: about 8 bytes per cell beside the file itself.
pub fn parse_text(path: &Path, bytes: &[u8], options: &ReadOptions) -> Result<Recording, EmgError> {
    parse_text_with(path, bytes, options, true)
}

/// [`parse_text`] reading every line cell by cell, without its one-pass
/// reading of plain lines: what tests compare the two with.
#[doc(hidden)]
pub fn parse_text_cell_by_cell(
    path: &Path,
    bytes: &[u8],
    options: &ReadOptions,
) -> Result<Recording, EmgError> {
    parse_text_with(path, bytes, options, false)
}

fn parse_text_with(
    path: &Path,
    bytes: &[u8],
    options: &ReadOptions,
    plain_lines: bool,
) -> Result<Recording, EmgError> {
    let fail = |line: usize, message: String| EmgError::TextFormat {
        path: path.to_path_buf(),
        line,
        message,
    };
    let text = std::str::from_utf8(bytes).map_err(|e| {
        fail(
            line_of(bytes, e.valid_up_to()),
            "not UTF-8 text (is this a binary file?)".into(),
        )
    })?;
    let layout = Layout::find(text, options, &fail)?;
    let data = read_columns(&layout, plain_lines, &fail)?;
    let (time_column, detected_time, rate_hz) =
        time_and_rate(path, options, &layout, &data, &fail)?;
    let columns = layout.columns;
    let labels = layout.labels;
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
    let rate_source = match time_column {
        Some(c) => RateSource::TimeColumn {
            column: c + 1,
            detected: detected_time.is_some(),
        },
        None => RateSource::Given,
    };
    Ok(Recording {
        source: path.to_path_buf(),
        channels,
        rate_source,
    })
}

/// Where the data starts and how it is laid out: delimiter, decimal mark,
/// header labels, the number of columns.
struct Layout<'a> {
    delimiter: Delimiter,
    decimal_comma: bool,
    labels: Option<Vec<String>>,
    /// The lines after the header (or from the first data line).
    data_lines: Lines<'a>,
    columns: usize,
    first_line_no: usize,
}

impl<'a> Layout<'a> {
    fn find(
        text: &'a str,
        options: &ReadOptions,
        fail: &dyn Fn(usize, String) -> EmgError,
    ) -> Result<Self, EmgError> {
        // Position the lines at the first non-blank, non-comment line.
        let mut probe = Lines::new(text);
        let lines = loop {
            let here = probe.clone();
            match probe.next() {
                None => return Err(fail(1, "the file holds no data".into())),
                Some((_, l)) if l.trim().is_empty() => {}
                Some(_) => break here,
            }
        };

        let delimiter = match options.delimiter {
            Some(d) => d,
            None => detect_delimiter(lines.clone().take(20).map(|(_, l)| l)),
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

        let mut after_first = lines.clone();
        let (first_line_no, first_line) = after_first.next().unwrap_or((1, ""));
        let first_cells = cells(first_line, delimiter).count();
        if first_cells > MAX_COLUMNS {
            return Err(fail(
                first_line_no,
                format!(
                    "{first_cells} cells on one line, more than the {MAX_COLUMNS} columns a recording \
                     may have (is one signal written across the line, or were the line ends lost?)"
                ),
            ));
        }
        let is_header = match options.header {
            Some(h) => h,
            None => cells(first_line, delimiter)
                .any(|c| !c.trim().is_empty() && parse_cell(c, decimal_comma).is_err()),
        };
        let (labels, data_lines) = if is_header {
            let labels: Vec<String> = cells(first_line, delimiter)
                .map(|c| escape_str(c.trim()))
                .collect();
            (Some(labels), after_first)
        } else {
            (None, lines)
        };
        let columns = labels.as_ref().map_or(first_cells, Vec::len);
        if columns == 0 {
            return Err(fail(first_line_no, "no columns found".into()));
        }
        Ok(Layout {
            delimiter,
            decimal_comma,
            labels,
            data_lines,
            columns,
            first_line_no,
        })
    }
}

/// Every data line's cells into columns; a missing cell is NaN, and all-empty
/// rows at the end are dropped.
fn read_columns(
    layout: &Layout,
    plain_lines: bool,
    fail: &dyn Fn(usize, String) -> EmgError,
) -> Result<Vec<Vec<f64>>, EmgError> {
    let Layout {
        delimiter,
        decimal_comma,
        ref data_lines,
        columns,
        first_line_no,
        ..
    } = *layout;
    // Room for the rows the file seems to hold, from the first lines' length
    // (pages reserved but never written cost no memory).
    let sampled: Vec<usize> = data_lines
        .clone()
        .take(64)
        .map(|(_, l)| l.len() + 1)
        .collect();
    let mean_len = sampled.iter().sum::<usize>() / sampled.len().max(1);
    let expected_rows = data_lines.rest.len() / mean_len.max(1) + sampled.len() + 1;
    // At most about one cell a byte in all (a header wider than its rows
    // must not reserve columns times the file).
    let reserve = expected_rows.min(data_lines.rest.len() / columns + 64);
    let mut data: Vec<Vec<f64>> = (0..columns).map(|_| Vec::with_capacity(reserve)).collect();
    let too_many = |line_no: usize, line: &str| {
        fail(
            line_no,
            format!(
                "{} cells, but the file has {columns} columns",
                cells(line, delimiter).count()
            ),
        )
    };
    let mut blank_tail = 0usize; // all-empty rows seen since the last non-empty row
    let mut row = vec![f64::NAN; columns];
    for (line_no, line) in data_lines.clone() {
        // Most lines are plain numbers: read in one pass over the line; any
        // other line is read cell by cell below, as it always was.
        let plain = plain_lines
            .then(|| plain_row(line.as_bytes(), delimiter, &mut row))
            .flatten();
        if let Some((filled, row_empty)) = plain {
            for (column, &value) in data.iter_mut().zip(&row) {
                column.push(value);
            }
            for value in row.iter_mut().take(filled) {
                *value = f64::NAN;
            }
            blank_tail = if row_empty { blank_tail + 1 } else { 0 };
            continue;
        }
        let mut row_empty = true;
        let mut filled = 0usize;
        for cell in cells(line, delimiter) {
            let Some(column) = data.get_mut(filled) else {
                return Err(too_many(line_no, line));
            };
            let Ok(value) = parse_cell(cell, decimal_comma) else {
                if cells(line, delimiter).count() > columns {
                    return Err(too_many(line_no, line));
                }
                return Err(fail(
                    line_no,
                    format!(
                        "column {}: '{}' is not a number",
                        filled + 1,
                        escape_str(cell.trim())
                    ),
                ));
            };
            if row_empty {
                row_empty = is_empty_marker(cell);
            }
            column.push(value);
            filled += 1;
        }
        for column in data.iter_mut().skip(filled) {
            column.push(f64::NAN);
        }
        blank_tail = if row_empty { blank_tail + 1 } else { 0 };
    }
    for column in &mut data {
        column.truncate(column.len().saturating_sub(blank_tail));
        if column.capacity() > column.len() + column.len() / 8 + 16 {
            column.shrink_to_fit();
        }
    }
    let rows = data.first().map_or(0, Vec::len);
    if rows == 0 {
        return Err(fail(
            first_line_no,
            "the file holds a header but no samples".into(),
        ));
    }
    Ok(data)
}

/// The time column (named in the options, labelled, or detected in a file
/// without header) and the sampling rate: given, from the time column, or
/// both when they agree to 1 %.
fn time_and_rate(
    path: &Path,
    options: &ReadOptions,
    layout: &Layout,
    data: &[Vec<f64>],
    fail: &dyn Fn(usize, String) -> EmgError,
) -> Result<(Option<usize>, Option<usize>, f64), EmgError> {
    let Layout {
        ref labels,
        ref data_lines,
        columns,
        first_line_no,
        ..
    } = *layout;
    let labelled_time = options.time_column.or_else(|| {
        labels
            .as_ref()
            .and_then(|ls| ls.iter().position(|l| is_time_label(l)))
    });
    let detected_time = (labelled_time.is_none() && labels.is_none() && columns >= 2)
        .then(|| data.first().filter(|t| reads_as_time(t)).map(|_| 0))
        .flatten();
    let time_column = labelled_time.or(detected_time);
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
            let line = data_lines
                .clone()
                .nth(row)
                .map_or(first_line_no, |(n, _)| n);
            fail(line, m)
        })?),
        None => None,
    };
    let rate_hz = match (options.rate_hz, rate_from_time) {
        (Some(given), Some(found)) if ((given - found) / found).abs() > 0.01 => {
            let which = match (time_column, detected_time.is_some()) {
                (Some(c), true) => format!(
                    "column {} (no header; its values increase evenly, so it is read as time in seconds)",
                    c + 1
                ),
                (Some(c), false) => format!("column {}", c + 1),
                (None, _) => "column ?".into(),
            };
            return Err(EmgError::InvalidParameter {
                name: "rate_hz".into(),
                message: format!(
                    "{given} Hz was given but the time column of {}, {which}, gives {found:.3} Hz",
                    path.display()
                ),
            });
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
    Ok((time_column, detected_time, rate_hz))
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

/// The cells of a line, without collecting them.
#[derive(Clone)]
enum Cells<'a> {
    Byte(ByteSplit<'a>),
    Whitespace(std::str::SplitWhitespace<'a>),
}

impl<'a> Iterator for Cells<'a> {
    type Item = &'a str;

    fn next(&mut self) -> Option<&'a str> {
        match self {
            Cells::Byte(s) => s.next(),
            Cells::Whitespace(s) => s.next(),
        }
    }
}

/// `str::split` at one ASCII byte, by a plain scan: cells are a few bytes
/// long, where a search set up for long texts costs more than it saves.
#[derive(Clone)]
struct ByteSplit<'a> {
    rest: Option<&'a str>,
    delimiter: u8,
}

impl<'a> Iterator for ByteSplit<'a> {
    type Item = &'a str;

    fn next(&mut self) -> Option<&'a str> {
        let rest = self.rest?;
        match rest.bytes().position(|b| b == self.delimiter) {
            Some(i) => {
                // An ASCII delimiter: both cuts fall on character boundaries.
                self.rest = rest.get(i + 1..);
                rest.get(..i)
            }
            None => {
                self.rest = None;
                Some(rest)
            }
        }
    }
}

fn cells(line: &str, delimiter: Delimiter) -> Cells<'_> {
    let byte = |delimiter| {
        Cells::Byte(ByteSplit {
            rest: Some(line),
            delimiter,
        })
    };
    match delimiter {
        Delimiter::Tab => byte(b'\t'),
        Delimiter::Comma => byte(b','),
        Delimiter::Semicolon => byte(b';'),
        Delimiter::Whitespace => Cells::Whitespace(line.split_whitespace()),
    }
}

/// A line of plain cells read in one pass: `Some((cells, all empty))` with
/// the values in `row[..cells]` when every cell is empty or a number that
/// `str::parse` reads the same way (below), the line ends after at most
/// `row.len()` cells, and, between cells, only the delimiter (for
/// [`Delimiter::Whitespace`], runs of ASCII spaces and tabs). `None` for
/// any other line, which is then read by [`cells`] and [`parse_cell`], the
/// rules of the module notes (`row` left all NaN). The cells found are
/// exactly those of [`cells`]: `str::split` at a byte delimiter (an empty
/// line is one empty cell), `split_whitespace` otherwise.
///
/// Numbers are read where they stand ([`plain_number`]: correctly
/// rounded, as `str::parse` is, so the value is the same to the bit), the
/// reading saying where each ends: no separate search for the delimiter.
fn plain_row(line: &[u8], delimiter: Delimiter, row: &mut [f64]) -> Option<(usize, bool)> {
    let read = match delimiter {
        Delimiter::Tab => plain_delimited(line, b'\t', row),
        Delimiter::Comma => plain_delimited(line, b',', row),
        Delimiter::Semicolon => plain_delimited(line, b';', row),
        Delimiter::Whitespace => plain_whitespace(line, row),
    };
    match read {
        Ok(found) => Some(found),
        Err(written) => {
            for value in row.iter_mut().take(written) {
                *value = f64::NAN;
            }
            None
        }
    }
}

/// [`plain_row`] at one byte; `Err(cells written)` when the line is not plain.
fn plain_delimited(line: &[u8], delimiter: u8, row: &mut [f64]) -> Result<(usize, bool), usize> {
    let mut at = 0usize;
    let mut filled = 0usize;
    let mut all_empty = true;
    loop {
        let Some(slot) = row.get_mut(filled) else {
            return Err(filled);
        };
        let rest = line.get(at..).unwrap_or_default();
        match rest.first() {
            // An empty last cell (an empty line, or a delimiter at the end).
            None => {
                *slot = f64::NAN;
                return Ok((filled + 1, all_empty));
            }
            Some(&b) if b == delimiter => {
                *slot = f64::NAN;
                filled += 1;
                at += 1;
            }
            Some(_) => {
                let Some((value, used)) = plain_number(rest) else {
                    return Err(filled);
                };
                *slot = value;
                filled += 1;
                all_empty = false;
                at += used;
                match line.get(at) {
                    None => return Ok((filled, all_empty)),
                    Some(&b) if b == delimiter => at += 1,
                    Some(_) => return Err(filled),
                }
            }
        }
    }
}

/// [`plain_row`] for cells between runs of spaces and tabs.
fn plain_whitespace(line: &[u8], row: &mut [f64]) -> Result<(usize, bool), usize> {
    let blank = |b: &u8| *b == b' ' || *b == b'\t';
    let mut at = 0usize;
    let mut filled = 0usize;
    loop {
        at += line
            .get(at..)
            .unwrap_or_default()
            .iter()
            .take_while(|b| blank(b))
            .count();
        let rest = line.get(at..).unwrap_or_default();
        if rest.is_empty() {
            return Ok((filled, filled == 0));
        }
        let Some(slot) = row.get_mut(filled) else {
            return Err(filled);
        };
        let Some((value, used)) = plain_number(rest) else {
            return Err(filled);
        };
        *slot = value;
        filled += 1;
        at += used;
        if !line.get(at).is_none_or(blank) {
            return Err(filled);
        }
    }
}

/// The number at the start of `s` and its length, when it is plain:
/// `[+-]`, then a digit or a point (so no `inf` or `nan`, which the module
/// notes treat on their own), and finite. Where it ends is checked by the
/// caller (a delimiter or the line's end must follow).
fn plain_number(s: &[u8]) -> Option<(f64, usize)> {
    let negative = s.first() == Some(&b'-');
    let digits_at = usize::from(negative || s.first() == Some(&b'+'));
    if let Some((magnitude, used)) = short_decimal(s, digits_at) {
        // The sign as a bit, not a branch: signs alternate at random in EMG.
        let bits = magnitude.to_bits() | (u64::from(negative) << 63);
        return Some((f64::from_bits(bits), used));
    }
    if !matches!(s.get(digits_at), Some(b'0'..=b'9' | b'.')) {
        return None;
    }
    let (value, used) = fast_float2::parse_partial::<f64, _>(s).ok()?;
    value.is_finite().then_some((value, used))
}

/// The magnitude of `digits[.digits]` starting at `s[at]` and the length
/// up to its end, when it has at most 19 digits, reads as an integer of at
/// most 2^53 and no exponent follows: the integer and the power of ten are
/// exact in an `f64`, so one division rounds correctly and gives what
/// `str::parse` gives (Clinger's fast path). `None` for anything else,
/// which `fast_float2` reads.
///
/// Written here, not left to `fast_float2`, for speed on the cells EMG
/// files hold (a sign, a few digits, a point, a few decimals): on the
/// bench's recording `fast_float2::parse_partial` reads about 270 MB/s
/// where this reads about 500 MB/s (one pass, no exponent or long-mantissa
/// cases, no sign branch).
fn short_decimal(s: &[u8], at: usize) -> Option<(f64, usize)> {
    let digit = |i: usize| s.get(i).map(|b| b.wrapping_sub(b'0')).filter(|d| *d <= 9);
    let mut i = at;
    let mut mantissa: u64 = 0;
    while let Some(d) = digit(i) {
        mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(d));
        i += 1;
    }
    let integer_digits = i - at;
    let mut decimals = 0usize;
    if s.get(i) == Some(&b'.') {
        i += 1;
        let first = i;
        while let Some(d) = digit(i) {
            mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(d));
            i += 1;
        }
        decimals = i - first;
    }
    let digits = integer_digits + decimals;
    // 19 digits cannot wrap a u64; 2^53 and 10^19 are exact in an f64.
    if digits == 0 || digits > 19 || mantissa > 1 << 53 || matches!(s.get(i), Some(b'e' | b'E')) {
        return None;
    }
    let value = mantissa as f64 / EXACT_POW10.get(decimals).copied()?;
    Some((value, i))
}

fn is_empty_marker(cell: &str) -> bool {
    let c = cell.trim();
    c.is_empty()
}

/// Powers of ten that an `f64` holds exactly.
const EXACT_POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// The common case, `[+-]digits[.digits]` with at most 2^53 as the digits
/// read as an integer and at most 22 decimals: the integer and the power of
/// ten are exact, so one division rounds correctly and gives what
/// `str::parse` gives (Clinger's fast path). `None` for anything else.
fn fast_decimal(s: &[u8], decimal_comma: bool) -> Option<f64> {
    let (negative, digits) = match s.split_first() {
        Some((b'-', rest)) => (true, rest),
        Some((b'+', rest)) => (false, rest),
        _ => (false, s),
    };
    let mut mantissa: u64 = 0;
    let mut count = 0usize;
    let mut decimals = 0usize;
    let mut point = false;
    for &b in digits {
        match b {
            b'0'..=b'9' => {
                if count >= 19 {
                    return None;
                }
                mantissa = mantissa * 10 + u64::from(b - b'0');
                count += 1;
                decimals += usize::from(point);
            }
            b'.' if !point => point = true,
            b',' if decimal_comma && !point => point = true,
            _ => return None,
        }
    }
    if count == 0 || mantissa > 1 << 53 {
        return None;
    }
    let value = mantissa as f64 / EXACT_POW10.get(decimals).copied()?;
    Some(if negative { -value } else { value })
}

/// A cell's value: NaN for a missing marker, `Err` for anything unreadable.
fn parse_cell(cell: &str, decimal_comma: bool) -> Result<f64, ()> {
    // Most cells are bare numbers: no trimming for them.
    if let Some(v) = fast_decimal(cell.as_bytes(), decimal_comma) {
        return Ok(v);
    }
    let c = cell.trim().trim_matches('"');
    if let Some(v) = fast_decimal(c.as_bytes(), decimal_comma) {
        return Ok(v);
    }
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

/// Whether a column without a label reads as time in seconds (module notes):
/// three rows or more, all present, uniform steps within 1 % shorter than
/// 1 s.
fn reads_as_time(values: &[f64]) -> bool {
    if values.len() < 3 || values.iter().any(|v| !v.is_finite()) {
        return false;
    }
    rate_from_times(values).is_ok_and(|rate| 1.0 / rate < 1.0)
}

/// Rate from a time column: 1 / median step, requiring every step within 1 %
/// of it so that a non-uniform or garbled time column is not taken silently.
/// An error names the data row (0-based) where the column goes wrong.
fn rate_from_times(times: &[f64]) -> Result<f64, (usize, String)> {
    if let Some(row) = times.iter().position(|t| t.is_nan()) {
        return Err((row, "the time column has a missing value".into()));
    }
    let step = |w: &[f64]| w.get(1).copied().unwrap_or(0.0) - w.first().copied().unwrap_or(0.0);
    let mut steps: Vec<f64> = times.windows(2).map(step).collect();
    if steps.is_empty() {
        return Err((0, "the time column needs at least two rows".into()));
    }
    let middle = steps.len() / 2;
    let median = *steps.select_nth_unstable_by(middle, f64::total_cmp).1;
    drop(steps);
    if median <= 0.0 {
        let row = times
            .windows(2)
            .position(|w| step(w) <= 0.0)
            .map_or(1, |i| i + 1);
        return Err((row, "the time column does not increase".into()));
    }
    if let Some((i, s)) = times
        .windows(2)
        .map(step)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Every cell the one-pass reading takes as a whole number is one that
    /// `str::parse` and the cell-by-cell reading ([`parse_cell`]) read to
    /// the same bits; `nan`, infinities, overflow, padding, quotes and
    /// broken numbers are left to the cell-by-cell reading.
    #[test]
    fn plain_numbers_read_as_str_parse_reads_them() {
        let plain = [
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
            "1.e5",
            "1e-400",
            "4.9e-324",
            "2.2250738585072011e-308",
            "1.7976931348623157e308",
            "9007199254740993",
            "12345678901234567890",
            "0.1234567890123456789012",
            "123456789.123456789",
            "0.30000000000000004",
            "000123.4500",
        ];
        for cell in plain {
            let (value, used) = plain_number(cell.as_bytes()).unwrap_or((f64::NAN, 0));
            assert_eq!(used, cell.len(), "{cell}");
            let want = cell.parse::<f64>().map(f64::to_bits);
            assert_eq!(Ok(value.to_bits()), want, "{cell}");
            assert_eq!(
                parse_cell(cell, false).map(f64::to_bits),
                Ok(value.to_bits())
            );
        }
        let not_plain = [
            "", "nan", "NaN", "-nan", "inf", "-inf", "infinity", "1e400", "-1e400", " 1", "\"1\"",
            "e5", ".", "-", "+", "-e5", "\u{a0}1",
        ];
        for cell in not_plain {
            assert!(plain_number(cell.as_bytes()).is_none(), "{cell}");
        }
        // Read up to where the number ends; the caller refuses what follows.
        for (cell, number) in [
            ("1e", 1),
            ("1e+", 1),
            ("1.5.3", 3),
            ("0x10", 1),
            ("1,25", 1),
        ] {
            assert_eq!(
                plain_number(cell.as_bytes()).map(|(_, used)| used),
                Some(number),
                "{cell}"
            );
        }
    }

    /// A line is plain only when every cell is: a padded, quoted, `NA` or
    /// decimal-comma cell, a cell too many, or a byte other than the
    /// delimiter after a number sends the line to the cell-by-cell reading
    /// with the row left all NaN.
    #[test]
    fn plain_rows_stop_at_anything_else() {
        let mut row = vec![f64::NAN; 3];
        assert_eq!(
            plain_row(b"1\t\t-2.5", Delimiter::Tab, &mut row),
            Some((3, false))
        );
        assert_eq!(row[0], 1.0);
        assert!(row[1].is_nan());
        assert_eq!(row[2], -2.5);
        row.fill(f64::NAN);
        assert_eq!(plain_row(b"", Delimiter::Tab, &mut row), Some((1, true)));
        assert_eq!(
            plain_row(b";;", Delimiter::Semicolon, &mut row),
            Some((3, true))
        );
        assert_eq!(
            plain_row(b"  ", Delimiter::Whitespace, &mut row),
            Some((0, true))
        );
        assert_eq!(
            plain_row(b" 1 \t 2  ", Delimiter::Whitespace, &mut row),
            Some((2, false))
        );
        row.fill(f64::NAN);
        for line in [
            &b"1\t2\t3\t4"[..],
            b"1\t2\t3\t",
            b"1\t 2",
            b"1\t\"2\"",
            b"1\tNA",
            b"1\t1,5",
            b"1\t2x",
            b"1;2",
        ] {
            assert_eq!(plain_row(line, Delimiter::Tab, &mut row), None, "{line:?}");
            assert!(row.iter().all(|v| v.is_nan()), "{line:?}");
        }
        assert_eq!(plain_row(b"1 2 3 4", Delimiter::Whitespace, &mut row), None);
        assert_eq!(plain_row(b"1\x0b2", Delimiter::Whitespace, &mut row), None);
        assert!(row.iter().all(|v| v.is_nan()));
    }
}
