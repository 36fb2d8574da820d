//! Reading EMG recordings: delimited text and C3D analog channels, one
//! in-memory form for both, and resampling onto a common time base.
//!
//! # Missing values
//! A missing sample (an empty text cell, `NaN`/`NA`, or a C3D value that is
//! not finite) is stored as `f64::NAN` in [`Channel::samples`] and counted in
//! [`Channel::missing`]; nothing is filled silently. Processing steps refuse
//! channels with missing samples; [`Channel::fill_missing_linear`] fills them
//! by linear interpolation when a caller asks for it.
//!
//! # Time
//! Sample `i` of a channel lies at `t = i / rate_hz` seconds: every channel of
//! a recording starts at `t = 0`, whatever its rate.

mod c3d;
mod resample;
mod text;

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::emg::EmgError;

pub use c3d::{parse_c3d, AnalogScaling, C3dData, Processor};
pub use resample::MAX_SAMPLES;
pub use resample::{align, resample_linear, resample_to_rate, sample_at};
#[doc(hidden)]
pub use text::parse_text_cell_by_cell;
pub use text::{parse_text, short_column_len, Delimiter, ShortColumns, MAX_COLUMNS};

/// Text from a file made safe to print: control characters (escape
/// sequences, bells, line ends inside a name) are written as `\xNN` (or
/// `\u{NNNN}` beyond U+00FF), everything else as it is.
pub fn escape_str(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        push_escaped(&mut out, c);
    }
    out
}

/// Bytes from a file as printable text: valid UTF-8 as [`escape_str`]
/// writes it, each byte that is not UTF-8 as `\xNN`.
pub fn escape_bytes(bytes: &[u8]) -> String {
    let mut out = String::with_capacity(bytes.len());
    for chunk in bytes.utf8_chunks() {
        for c in chunk.valid().chars() {
            push_escaped(&mut out, c);
        }
        for b in chunk.invalid() {
            out.push_str(&format!("\\x{b:02x}"));
        }
    }
    out
}

fn push_escaped(out: &mut String, c: char) {
    if !c.is_control() {
        out.push(c);
    } else if (c as u32) < 0x100 {
        out.push_str(&format!("\\x{:02x}", c as u32));
    } else {
        out.push_str(&format!("\\u{{{:04x}}}", c as u32));
    }
}

/// One signal of a recording at its own sampling rate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Channel {
    /// Name from the file (header label, C3D label) or `column N`.
    pub label: String,
    /// Sampling rate in Hz.
    pub rate_hz: f64,
    /// Samples; a missing value is `f64::NAN` (see the module notes).
    pub samples: Vec<f64>,
    /// Number of missing (NaN) samples.
    pub missing: usize,
    /// Unit when the file names one (C3D `ANALOG:UNITS`, or `label [unit]` in a text header).
    pub unit: Option<String>,
}

impl Channel {
    /// Builds a channel and counts its missing samples.
    pub fn new(label: impl Into<String>, rate_hz: f64, samples: Vec<f64>) -> Self {
        let missing = samples.iter().filter(|x| x.is_nan()).count();
        Self {
            label: label.into(),
            rate_hz,
            samples,
            missing,
            unit: None,
        }
    }

    /// Duration in seconds from the first to one past the last sample (`len / rate`).
    pub fn duration_s(&self) -> f64 {
        if self.rate_hz > 0.0 {
            self.samples.len() as f64 / self.rate_hz
        } else {
            0.0
        }
    }

    /// Time of the last sample in seconds (`(len - 1) / rate`), 0 when empty.
    pub fn last_time_s(&self) -> f64 {
        if self.rate_hz > 0.0 && !self.samples.is_empty() {
            (self.samples.len() - 1) as f64 / self.rate_hz
        } else {
            0.0
        }
    }

    /// Fills missing samples by linear interpolation between the nearest valid
    /// neighbours; a gap at either end takes the nearest valid value (the
    /// signal is held, not extrapolated). Fails when no sample is valid.
    pub fn fill_missing_linear(&mut self) -> Result<(), EmgError> {
        if self.missing == 0 {
            return Ok(());
        }
        let valid: Vec<usize> = (0..self.samples.len())
            .filter(|&i| self.samples.get(i).is_some_and(|x| !x.is_nan()))
            .collect();
        let (Some(&first), Some(&last)) = (valid.first(), valid.last()) else {
            return Err(EmgError::Signal {
                channel: self.label.clone(),
                message: "every sample is missing; nothing to interpolate from".into(),
            });
        };
        let first_value = self.samples.get(first).copied().unwrap_or(0.0);
        let last_value = self.samples.get(last).copied().unwrap_or(0.0);
        for x in self.samples.iter_mut().take(first) {
            *x = first_value;
        }
        for x in self.samples.iter_mut().skip(last + 1) {
            *x = last_value;
        }
        for pair in valid.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            if b > a + 1 {
                let (ya, yb) = (self.samples[a], self.samples[b]);
                let span = (b - a) as f64;
                for (k, x) in self.samples[a + 1..b].iter_mut().enumerate() {
                    let f = (k + 1) as f64 / span;
                    *x = ya + (yb - ya) * f;
                }
            }
        }
        self.missing = 0;
        Ok(())
    }

    /// The samples as a slice, failing when any is missing.
    pub fn complete_samples(&self) -> Result<&[f64], EmgError> {
        if self.missing > 0 {
            return Err(EmgError::Signal {
                channel: self.label.clone(),
                message: format!(
                    "{} missing samples; fill them (linear interpolation) or choose another channel",
                    self.missing
                ),
            });
        }
        Ok(&self.samples)
    }
}

/// Where a recording's sampling rate came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum RateSource {
    /// The caller gave it ([`ReadOptions::rate_hz`]); the file has no time column.
    Given,
    /// A time column of a text file (1-based `column`): named by its header
    /// label or by [`ReadOptions::time_column`] (`detected` false), or
    /// recognised in a file without a header by its values (`detected` true).
    TimeColumn {
        /// 1-based column number in the file.
        column: usize,
        /// Recognised by its values (no header label).
        detected: bool,
    },
    /// The rates stored in a C3D file.
    C3d,
}

impl RateSource {
    /// Words for reports.
    pub fn describe(&self) -> String {
        match self {
            Self::Given => "given (--rate)".into(),
            Self::TimeColumn {
                column,
                detected: false,
            } => format!("from the time column (column {column})"),
            Self::TimeColumn {
                column,
                detected: true,
            } => format!(
                "from column {column}, recognised as time in seconds (no header; evenly increasing values)"
            ),
            Self::C3d => "from the C3D parameters".into(),
        }
    }
}

/// A recording: the channels read from one file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Recording {
    /// File the channels came from.
    pub source: PathBuf,
    /// Channels in file order.
    pub channels: Vec<Channel>,
    /// Where the sampling rate came from.
    pub rate_source: RateSource,
}

impl Recording {
    /// Channel by 0-based position.
    pub fn channel_by_index(&self, index: usize) -> Result<&Channel, EmgError> {
        self.channels
            .get(index)
            .ok_or_else(|| self.not_found(format!("#{}", index + 1)))
    }

    /// Channel by exact label, or case-insensitively when no exact match exists.
    pub fn channel_by_label(&self, label: &str) -> Result<&Channel, EmgError> {
        self.channels
            .iter()
            .find(|c| c.label == label)
            .or_else(|| {
                self.channels
                    .iter()
                    .find(|c| c.label.eq_ignore_ascii_case(label))
            })
            .ok_or_else(|| self.not_found(format!("'{label}'")))
    }

    /// Channel from a user's text: a whole number is a 1-based column or
    /// channel number (as people count columns), anything else a label.
    pub fn find_channel(&self, spec: &str) -> Result<&Channel, EmgError> {
        let spec = spec.trim();
        match spec.parse::<usize>() {
            Ok(0) => Err(self.not_found("0 (numbers start at 1)".into())),
            Ok(n) => self.channel_by_index(n - 1),
            Err(_) => self.channel_by_label(spec),
        }
    }

    fn not_found(&self, wanted: String) -> EmgError {
        let available = self
            .channels
            .iter()
            .enumerate()
            .map(|(i, c)| format!("{} '{}'", i + 1, c.label))
            .collect::<Vec<_>>()
            .join(", ");
        EmgError::ChannelNotFound { wanted, available }
    }
}

/// Options for [`read_recording`].
#[derive(Debug, Clone, PartialEq)]
pub struct ReadOptions {
    /// Sampling rate in Hz for text files; `None` = read it from a time
    /// column, failing with [`EmgError::RateUnknown`] when there is none.
    /// Ignored for C3D files, which carry their rates.
    pub rate_hz: Option<f64>,
    /// Text delimiter; `None` = detect (tab, then semicolon, then comma, then whitespace).
    pub delimiter: Option<Delimiter>,
    /// Decimal comma (`1,5`); `None` = allowed whenever the delimiter is not a comma.
    pub decimal_comma: Option<bool>,
    /// Whether the first non-comment line holds labels; `None` = detect (a
    /// line with a non-numeric, non-empty cell is a header).
    pub header: Option<bool>,
    /// 0-based text column holding time in seconds; `None` = the column whose
    /// header label is `time`, `t`, `time_s`, `time [s]`, `time (s)` or
    /// `seconds`, if any; in a file without a header, the first column when
    /// it reads as time in seconds (at least two columns and three rows,
    /// every value present, steps uniform within 1 % and shorter than 1 s).
    pub time_column: Option<usize>,
    /// How to read a column whose values stop early (see [`ShortColumns`]).
    pub short_columns: ShortColumns,
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self {
            rate_hz: None,
            delimiter: None,
            decimal_comma: None,
            header: None,
            time_column: None,
            short_columns: ShortColumns::Keep,
        }
    }
}

/// Kind of file, from its extension or, failing that, its first bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileKind {
    /// Delimited text.
    Text,
    /// C3D motion-capture file.
    C3d,
}

/// Decides the kind of a file: `.c3d` (any case) or a C3D signature
/// (second byte 0x50) is C3D, anything else text.
pub fn file_kind(path: &Path, first_bytes: &[u8]) -> FileKind {
    let ext_c3d = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("c3d"));
    let known_text_ext = path.extension().and_then(|e| e.to_str()).is_some_and(|e| {
        ["txt", "csv", "tsv", "dat", "emg"]
            .iter()
            .any(|t| e.eq_ignore_ascii_case(t))
    });
    if ext_c3d || (!known_text_ext && first_bytes.get(1) == Some(&0x50)) {
        FileKind::C3d
    } else {
        FileKind::Text
    }
}

/// Reads a recording, choosing the reader by extension or content.
pub fn read_recording(path: &Path, options: &ReadOptions) -> Result<Recording, EmgError> {
    let bytes = crate::input::read_bytes(path).map_err(|source| EmgError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    match file_kind(path, &bytes) {
        FileKind::C3d => Ok(c3d::parse_c3d(path, &bytes)?.into_recording()),
        FileKind::Text => text::parse_text(path, &bytes, options),
    }
}
