//! OpenSim Storage files (`.sto`, `.mot`), read and written.
//!
//! The format (OpenSim's `Storage` class and `STOFileAdapter`): a header of
//! lines closed by a line `endheader`. The first header line is the table's
//! name (e.g. `Coordinates`, `Static Optimization`); lines `key=value` are
//! metadata, version 1 files carry `version=1`, `nRows=`, `nColumns=` (the
//! time column included) and `inDegrees=yes|no`; other lines are free text.
//! After `endheader` comes one row of column labels, `time` first, then one
//! row of numbers per sample, tab separated (files written by hand or by
//! older tools may use spaces: a label row without a tab is split on
//! whitespace, and so are its data rows).
//!
//! Hand-written: no maintained Rust crate reads or writes this format, and
//! it is small; the checks follow what OpenSim itself enforces (the counts
//! in the header must match the table) plus ours (finite numbers, one value
//! per column), each error naming the file and line.

use super::error::ProtocolError;
use std::io::Write;
use std::path::{Path, PathBuf};

/// An OpenSim Storage table: header, column labels and values.
#[derive(Debug, Clone, PartialEq)]
pub struct StorageTable {
    /// The first header line (OpenSim's table name).
    pub name: String,
    /// `key=value` header lines other than the four below, in file order.
    pub metadata: Vec<(String, String)>,
    /// `version=` (absent in files older than version 1).
    pub version: Option<u32>,
    /// `inDegrees=`: whether angles are in degrees (absent: not said).
    pub in_degrees: Option<bool>,
    /// Labels of the columns after `time`.
    pub columns: Vec<String>,
    pub times_s: Vec<f64>,
    /// `values[k][i]`: column k at row i.
    pub values: Vec<Vec<f64>>,
    /// 1-based line of the label row (for messages about columns).
    pub label_line: usize,
}

/// Whether `path` names an OpenSim Storage file by its extension
/// (`.sto` or `.mot`, any case).
pub fn is_storage_path(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("sto") || e.eq_ignore_ascii_case("mot"))
}

fn split_row(line: &str, tabs: bool) -> Vec<&str> {
    if tabs {
        line.split('\t').map(str::trim).collect()
    } else {
        line.split_whitespace().collect()
    }
}

impl StorageTable {
    /// Reads a Storage file (through [`crate::input`]).
    pub fn read(path: &Path) -> Result<StorageTable, ProtocolError> {
        let text = crate::input::read_text(path).map_err(|source| ProtocolError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parses Storage text; `path` names it in messages.
    pub fn parse(text: &str, path: &Path) -> Result<StorageTable, ProtocolError> {
        let path_buf: PathBuf = path.to_path_buf();
        let err = |line: usize, message: String| ProtocolError::Parse {
            path: path_buf.clone(),
            line,
            message,
        };
        let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
        let mut name: Option<String> = None;
        let mut metadata = Vec::new();
        let (mut version, mut in_degrees, mut n_rows, mut n_columns) = (None, None, None, None);
        let mut closed = false;
        for (no, raw) in lines.by_ref() {
            let line = raw.trim();
            if line == "endheader" {
                closed = true;
                break;
            }
            if let Some((key, value)) = line.split_once('=') {
                let (key, value) = (key.trim(), value.trim());
                let count = |what: &str| -> Result<usize, ProtocolError> {
                    value
                        .parse::<usize>()
                        .map_err(|_| err(no, format!("{what}='{value}' is not a whole number")))
                };
                match key {
                    "version" => {
                        version = Some(value.parse::<u32>().map_err(|_| {
                            err(no, format!("version='{value}' is not a whole number"))
                        })?)
                    }
                    "nRows" => n_rows = Some(count("nRows")?),
                    "nColumns" => n_columns = Some(count("nColumns")?),
                    "inDegrees" => {
                        in_degrees = Some(match value.to_ascii_lowercase().as_str() {
                            "yes" | "true" => true,
                            "no" | "false" => false,
                            _ => {
                                return Err(err(
                                    no,
                                    format!("inDegrees='{value}': expected yes or no"),
                                ))
                            }
                        })
                    }
                    _ => metadata.push((key.to_string(), value.to_string())),
                }
            } else if name.is_none() && !line.is_empty() {
                name = Some(line.to_string());
            }
        }
        if !closed {
            return Err(err(
                text.lines().count().max(1),
                "no 'endheader' line: not an OpenSim Storage (.sto/.mot) file".into(),
            ));
        }
        let (label_line, labels_raw) = lines
            .by_ref()
            .find(|(_, l)| !l.trim().is_empty())
            .ok_or_else(|| {
                err(
                    text.lines().count(),
                    "no column labels after 'endheader'".into(),
                )
            })?;
        let tabs = labels_raw.contains('\t');
        let labels = split_row(labels_raw.trim(), tabs);
        if labels.first().map(|l| l.eq_ignore_ascii_case("time")) != Some(true) {
            return Err(err(
                label_line,
                format!(
                    "the first column must be 'time', found '{}'",
                    labels.first().copied().unwrap_or("")
                ),
            ));
        }
        if let Some(empty) = labels.iter().position(|l| l.is_empty()) {
            return Err(err(
                label_line,
                format!("column {} has no label", empty + 1),
            ));
        }
        for (k, l) in labels.iter().enumerate() {
            if labels[..k].contains(l) {
                return Err(err(label_line, format!("column '{l}' appears twice")));
            }
        }
        if let Some(n) = n_columns {
            if n != labels.len() {
                return Err(err(
                    label_line,
                    format!(
                        "the header says nColumns={n} but the label row has {} columns",
                        labels.len()
                    ),
                ));
            }
        }
        let columns: Vec<String> = labels[1..].iter().map(|s| s.to_string()).collect();
        let mut times_s = Vec::new();
        let mut values: Vec<Vec<f64>> = vec![Vec::new(); columns.len()];
        for (no, raw) in lines {
            let line = raw.trim();
            if line.is_empty() {
                continue;
            }
            let cells = split_row(line, tabs);
            if cells.len() != labels.len() {
                return Err(err(
                    no,
                    format!(
                        "expected {} values (one per column), found {}",
                        labels.len(),
                        cells.len()
                    ),
                ));
            }
            for (c, cell) in cells.iter().enumerate() {
                let v: f64 = cell.parse().map_err(|_| {
                    err(
                        no,
                        format!("column '{}': '{cell}' is not a number", labels[c]),
                    )
                })?;
                if !v.is_finite() {
                    return Err(err(
                        no,
                        format!("column '{}': value must be finite", labels[c]),
                    ));
                }
                if c == 0 {
                    if let Some(&last) = times_s.last() {
                        if v <= last {
                            return Err(err(
                                no,
                                format!("time {v} s does not increase (previous {last} s)"),
                            ));
                        }
                    }
                    times_s.push(v);
                } else {
                    values[c - 1].push(v);
                }
            }
        }
        if let Some(n) = n_rows {
            if n != times_s.len() {
                return Err(err(
                    label_line,
                    format!(
                        "the header says nRows={n} but the file has {} rows",
                        times_s.len()
                    ),
                ));
            }
        }
        Ok(StorageTable {
            name: name.unwrap_or_default(),
            metadata,
            version,
            in_degrees,
            columns,
            times_s,
            values,
            label_line,
        })
    }

    /// The values of column `label`, if there is one.
    pub fn column(&self, label: &str) -> Option<&[f64]> {
        let k = self.columns.iter().position(|c| c == label)?;
        Some(&self.values[k])
    }

    /// Writes the table as version 1 Storage text (see [`write_header`]),
    /// then its rows, tab separated.
    pub fn write(&self, w: &mut dyn Write) -> std::io::Result<()> {
        write_header(
            w,
            &self.name,
            self.times_s.len(),
            &self.columns,
            self.in_degrees == Some(true),
            &self.metadata,
        )?;
        for (i, t) in self.times_s.iter().enumerate() {
            write!(w, "{t}")?;
            for column in &self.values {
                write!(w, "\t{}", column[i])?;
            }
            writeln!(w)?;
        }
        Ok(())
    }
}

/// Writes a version 1 Storage header and the label row: `name`,
/// `version=1`, `nRows`, `nColumns` (time included), `inDegrees`, the
/// `metadata` as `key=value` lines, `endheader`, then `time` and `columns`
/// tab separated. Rows follow as `time<TAB>value...`; numbers written with
/// Rust's `{}` (the shortest form that reads back to the same value).
pub fn write_header(
    w: &mut dyn Write,
    name: &str,
    n_rows: usize,
    columns: &[String],
    in_degrees: bool,
    metadata: &[(String, String)],
) -> std::io::Result<()> {
    let one_line = |x: &str| x.replace(['\n', '\r'], " ");
    writeln!(w, "{}", one_line(name))?;
    writeln!(w, "version=1")?;
    writeln!(w, "nRows={n_rows}")?;
    writeln!(w, "nColumns={}", columns.len() + 1)?;
    writeln!(w, "inDegrees={}", if in_degrees { "yes" } else { "no" })?;
    for (k, v) in metadata {
        writeln!(w, "{}={}", one_line(k).replace('=', " "), one_line(v))?;
    }
    writeln!(w, "endheader")?;
    write!(w, "time")?;
    for c in columns {
        write!(w, "\t{c}")?;
    }
    writeln!(w)
}
