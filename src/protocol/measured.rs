//! Measured boundary conditions: a CSV file of time, joint angles and the
//! external force, low-pass filtered at 10 Hz (zero phase) and interpolated
//! piecewise linearly.
//!
//! Format: a header row `time_s,<coordinate>_deg[,<coordinate>_deg...],force_n`
//! (comma, semicolon or tab separated), then one row per sample with
//! strictly increasing times. Angle columns name model coordinates.

use super::error::ProtocolError;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Cut-off of the low-pass filter applied to measured signals (SCIENCE.md 5).
pub const MEASURED_LOW_PASS_HZ: f64 = 10.0;

/// Measured angles (radians, after filtering) and force per sample time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeasuredBoundary {
    pub source: PathBuf,
    pub coordinates: Vec<String>,
    pub times_s: Vec<f64>,
    /// `angles_rad[k][i]`: coordinate k at sample i.
    pub angles_rad: Vec<Vec<f64>>,
    pub force_n: Vec<f64>,
}

/// Interpolated values at one time: (name, q, q') per coordinate and the force.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredSample {
    pub angles: Vec<(String, f64, f64)>,
    pub force_n: f64,
}

impl MeasuredBoundary {
    /// Read, validate and filter a boundary-condition file.
    pub fn read(path: &Path) -> Result<MeasuredBoundary, ProtocolError> {
        let text = crate::input::read_text(path).map_err(|source| ProtocolError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parse boundary-condition text; `path` names it in messages.
    pub fn parse(text: &str, path: &Path) -> Result<MeasuredBoundary, ProtocolError> {
        let err = |line: usize, message: String| ProtocolError::Parse {
            path: path.to_path_buf(),
            line,
            message,
        };
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
        let (header_line, header) = lines
            .next()
            .ok_or_else(|| err(1, "empty file: expected a header row".into()))?;
        let split = |l: &str| -> Vec<String> {
            let delim = if l.contains('\t') {
                '\t'
            } else if l.contains(';') {
                ';'
            } else {
                ','
            };
            l.split(delim).map(|c| c.trim().to_string()).collect()
        };
        let cols = split(header);
        if cols.len() < 3
            || cols[0] != "time_s"
            || cols.last().map(String::as_str) != Some("force_n")
        {
            return Err(err(
                header_line + 1,
                format!(
                    "header must be time_s,<coordinate>_deg...,force_n; got '{}'",
                    header.trim()
                ),
            ));
        }
        let mut coordinates = Vec::new();
        for c in &cols[1..cols.len() - 1] {
            let name = c.strip_suffix("_deg").ok_or_else(|| {
                err(
                    header_line + 1,
                    format!("angle column '{c}' must end in _deg"),
                )
            })?;
            if name.is_empty() {
                return Err(err(
                    header_line + 1,
                    "empty coordinate name in header".into(),
                ));
            }
            coordinates.push(name.to_string());
        }
        let n_angles = coordinates.len();
        let mut times_s = Vec::new();
        let mut angles_deg: Vec<Vec<f64>> = vec![Vec::new(); n_angles];
        let mut force_n = Vec::new();
        for (i, line) in lines {
            let cells = split(line);
            if cells.len() != cols.len() {
                return Err(err(
                    i + 1,
                    format!("expected {} values, found {}", cols.len(), cells.len()),
                ));
            }
            let mut values = Vec::with_capacity(cells.len());
            for (c, cell) in cells.iter().enumerate() {
                let v: f64 = cell.parse().map_err(|_| {
                    err(
                        i + 1,
                        format!("column '{}': '{}' is not a number", cols[c], cell),
                    )
                })?;
                if !v.is_finite() {
                    return Err(err(
                        i + 1,
                        format!("column '{}': value must be finite", cols[c]),
                    ));
                }
                values.push(v);
            }
            if let Some(&last) = times_s.last() {
                if values[0] <= last {
                    return Err(err(
                        i + 1,
                        format!("time {} s does not increase (previous {last} s)", values[0]),
                    ));
                }
            }
            times_s.push(values[0]);
            for k in 0..n_angles {
                angles_deg[k].push(values[1 + k]);
            }
            force_n.push(values[cols.len() - 1]);
        }
        if times_s.len() < 2 {
            return Err(err(1, "need at least two samples".into()));
        }
        let rate_hz = (times_s.len() - 1) as f64 / (times_s[times_s.len() - 1] - times_s[0]);
        if !rate_hz.is_finite() {
            return Err(err(
                1,
                format!(
                    "the samples span {} s: too short to give a sampling rate",
                    times_s[times_s.len() - 1] - times_s[0]
                ),
            ));
        }
        let filter = |x: &[f64], what: &str| -> Result<Vec<f64>, ProtocolError> {
            low_pass(x, rate_hz).map_err(|m| err(1, format!("{what}: {m}")))
        };
        let mut angles_rad = Vec::with_capacity(n_angles);
        for (k, a) in angles_deg.iter().enumerate() {
            let f = filter(a, &coordinates[k])?;
            angles_rad.push(f.iter().map(|d| d.to_radians()).collect());
        }
        let force_n = filter(&force_n, "force_n")?;
        Ok(MeasuredBoundary {
            source: path.to_path_buf(),
            coordinates,
            times_s,
            angles_rad,
            force_n,
        })
    }

    /// Checks the shape a file read by [`parse`](Self::parse) always has,
    /// for boundaries that arrive another way (a saved session): at least
    /// two finite, increasing times, one angle series per coordinate and a
    /// force series, each as long as the times, all finite. The message
    /// names the series.
    pub fn check_shape(&self) -> Result<(), String> {
        let n = self.times_s.len();
        if n < 2 {
            return Err("needs at least two samples".into());
        }
        if !self.times_s.iter().all(|t| t.is_finite())
            || self.times_s.windows(2).any(|w| w[1] <= w[0])
        {
            return Err("times must be finite and increase".into());
        }
        if self.angles_rad.len() != self.coordinates.len() {
            return Err(format!(
                "{} angle series for {} coordinates",
                self.angles_rad.len(),
                self.coordinates.len()
            ));
        }
        let series = self
            .coordinates
            .iter()
            .map(String::as_str)
            .zip(self.angles_rad.iter().map(Vec::as_slice))
            .chain([("force_n", self.force_n.as_slice())]);
        for (name, v) in series {
            if v.len() != n {
                return Err(format!("'{name}' has {} samples for {n} times", v.len()));
            }
            if !v.iter().all(|x| x.is_finite()) {
                return Err(format!("'{name}' has a value that is not finite"));
            }
        }
        Ok(())
    }

    pub fn duration_s(&self) -> f64 {
        match (self.times_s.first(), self.times_s.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }

    /// Piecewise-linear interpolation at `t_s` (relative to the first
    /// sample); angular velocity from the same linear piece.
    pub fn at(&self, t_s: f64) -> MeasuredSample {
        let t0 = self.times_s.first().copied().unwrap_or(0.0);
        let t = t0 + t_s;
        let n = self.times_s.len();
        let k = match self.times_s.binary_search_by(|x| x.total_cmp(&t)) {
            Ok(i) => i.min(n.saturating_sub(2)),
            Err(i) => i.saturating_sub(1).min(n.saturating_sub(2)),
        };
        let (ta, tb) = (self.times_s[k], self.times_s[k + 1]);
        let w = ((t - ta) / (tb - ta)).clamp(0.0, 1.0);
        let lerp = |v: &[f64]| v[k] + (v[k + 1] - v[k]) * w;
        let slope = |v: &[f64]| (v[k + 1] - v[k]) / (tb - ta);
        MeasuredSample {
            angles: self
                .coordinates
                .iter()
                .zip(&self.angles_rad)
                .map(|(name, v)| (name.clone(), lerp(v), slope(v)))
                .collect(),
            force_n: lerp(&self.force_n),
        }
    }
}

/// Zero-phase second-order Butterworth low-pass at [`MEASURED_LOW_PASS_HZ`]
/// (the emg layer's filter design and forward-backward filtering). Signals
/// sampled too slowly to hold anything above the cut-off, or too short for
/// the filter's edge padding, are used as they are.
fn low_pass(x: &[f64], rate_hz: f64) -> Result<Vec<f64>, String> {
    use crate::emg::filter::{design_low_pass, filtfilt, min_len_for};
    if rate_hz <= 2.0 * MEASURED_LOW_PASS_HZ * 1.05 {
        return Ok(x.to_vec());
    }
    let sections = design_low_pass(MEASURED_LOW_PASS_HZ, 2, rate_hz).map_err(|e| e.to_string())?;
    if x.len() < min_len_for(&sections) {
        return Ok(x.to_vec());
    }
    filtfilt(x, &sections, "boundary condition").map_err(|e| e.to_string())
}
