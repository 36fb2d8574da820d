//! Measured boundary conditions: time, joint angles and the external force,
//! low-pass filtered at 10 Hz (zero phase) and interpolated piecewise
//! linearly. Two file formats, told apart by the extension:
//!
//! - **CSV** (any extension but `.sto`/`.mot`): a header row
//!   `time_s,<coordinate>_deg[,<coordinate>_deg...],force_n` (comma,
//!   semicolon or tab separated), then one row per sample with strictly
//!   increasing times. Angle columns name model coordinates.
//! - **OpenSim Storage** (`.sto`, `.mot`; [`super::storage`]), e.g. the
//!   coordinates an OpenSim inverse-kinematics run writes: `time`, then one
//!   column per coordinate, in degrees or radians as the header's
//!   `inDegrees=` says (a file without it is refused: the unit cannot be
//!   guessed). OpenSim 4 state labels `/jointset/<joint>/<coordinate>/value`
//!   name `<coordinate>`; their `/speed` columns and any other label with a
//!   `/` (activations, fibre lengths) are skipped, since velocities come
//!   from the angles. A column `force_n` is the external force (N); OpenSim
//!   keeps external loads in separate files, so a file without one is an
//!   unloaded movement: force 0 N at every sample (`simulate` says so).
//!
//! Every other column names a coordinate. Whether the model has it is
//! checked when the simulation is set up ([`MeasuredBoundary::map_to_model`]):
//! a name the model lacks is mapped through [`COORDINATE_ALIASES`] (OpenSim's
//! arm26 names to the built-in arm's) when the model has the alias, and
//! refused otherwise, naming the file, the column and the model's
//! coordinates.

use super::error::ProtocolError;
use super::storage::{is_storage_path, StorageTable};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Coordinate names of other models and the built-in models' names for the
/// same joint motion, used when a boundary file names a coordinate the
/// model lacks: OpenSim's arm26 (`r_shoulder_elev`: rotation of the humerus
/// about the thorax's lateral axis, positive raising the arm forward, i.e.
/// flexion; `r_elbow_flex`: elbow flexion, positive flexing) to the built-in
/// arm's `shoulder_flexion` and `elbow_flexion`, same sign and zero.
pub const COORDINATE_ALIASES: &[(&str, &str)] = &[
    ("r_shoulder_elev", "shoulder_flexion"),
    ("r_elbow_flex", "elbow_flexion"),
];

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
    /// The file gave its values in degrees (OpenSim's `inDegrees=yes`),
    /// converted to radians when read. OpenSim's degrees cover only the
    /// rotational coordinates, so the series of a translational coordinate
    /// is converted back to metres once the model says which coordinates
    /// translate ([`Self::map_to_model`]), which then clears this.
    #[serde(default)]
    pub translations_in_radians: bool,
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

    /// Parse boundary-condition text; `path` names it in messages and its
    /// extension picks the format (`.sto`/`.mot`: OpenSim Storage, else CSV).
    pub fn parse(text: &str, path: &Path) -> Result<MeasuredBoundary, ProtocolError> {
        if is_storage_path(path) {
            Self::from_storage(&StorageTable::parse(text, path)?, path)
        } else {
            Self::parse_csv(text, path)
        }
    }

    /// Boundary conditions from an OpenSim Storage table (see the module
    /// notes for which columns count); `path` names it in messages.
    pub fn from_storage(
        table: &StorageTable,
        path: &Path,
    ) -> Result<MeasuredBoundary, ProtocolError> {
        let err = |line: usize, message: String| ProtocolError::Parse {
            path: path.to_path_buf(),
            line,
            message,
        };
        let mut coordinates = Vec::new();
        let mut angles = Vec::new();
        let mut force: Option<&[f64]> = None;
        for (label, values) in table.columns.iter().zip(&table.values) {
            let name = if label == "force_n" {
                force = Some(values.as_slice());
                continue;
            } else if let Some(path_label) = label.strip_prefix('/') {
                // OpenSim 4 state labels: only coordinate values drive.
                let parts: Vec<&str> = path_label.split('/').collect();
                match parts.as_slice() {
                    ["jointset", _, coordinate, "value"] => coordinate.to_string(),
                    _ => continue,
                }
            } else if label.contains('/') {
                continue;
            } else {
                label.clone()
            };
            if coordinates.contains(&name) {
                return Err(err(
                    table.label_line,
                    format!("coordinate '{name}' has two columns"),
                ));
            }
            coordinates.push(name);
            angles.push(values.as_slice());
        }
        if coordinates.is_empty() {
            return Err(err(
                table.label_line,
                format!(
                    "no coordinate column: the columns are {}",
                    if table.columns.is_empty() {
                        "time only".to_string()
                    } else {
                        table.columns.join(", ")
                    }
                ),
            ));
        }
        let in_degrees = table.in_degrees.ok_or_else(|| {
            err(
                table.label_line,
                "the header has no inDegrees= line: cannot tell degrees from radians (add inDegrees=yes or inDegrees=no before endheader)".into(),
            )
        })?;
        let angles_rad = angles
            .iter()
            .map(|a| {
                if in_degrees {
                    a.iter().map(|d| d.to_radians()).collect()
                } else {
                    a.to_vec()
                }
            })
            .collect();
        let force_n = match force {
            Some(f) => f.to_vec(),
            None => vec![0.0; table.times_s.len()],
        };
        let mut boundary = Self::from_samples(
            path,
            coordinates,
            table.times_s.clone(),
            angles_rad,
            force_n,
        )?;
        boundary.translations_in_radians = in_degrees;
        Ok(boundary)
    }

    /// Whether the force series is zero throughout (a coordinates file
    /// without a `force_n` column, or a measured zero force).
    pub fn is_unloaded(&self) -> bool {
        self.force_n.iter().all(|f| *f == 0.0)
    }

    /// Parse the CSV format (see the module notes).
    pub fn parse_csv(text: &str, path: &Path) -> Result<MeasuredBoundary, ProtocolError> {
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
        let angles_rad = angles_deg
            .iter()
            .map(|a| a.iter().map(|d| d.to_radians()).collect())
            .collect();
        Self::from_samples(path, coordinates, times_s, angles_rad, force_n)
    }

    /// Filters the samples read from `path` (angles in radians) at
    /// [`MEASURED_LOW_PASS_HZ`]: at least two samples, a finite rate.
    fn from_samples(
        path: &Path,
        coordinates: Vec<String>,
        times_s: Vec<f64>,
        angles_rad: Vec<Vec<f64>>,
        force_n: Vec<f64>,
    ) -> Result<MeasuredBoundary, ProtocolError> {
        let err = |line: usize, message: String| ProtocolError::Parse {
            path: path.to_path_buf(),
            line,
            message,
        };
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
        let mut filtered = Vec::with_capacity(angles_rad.len());
        for (k, a) in angles_rad.iter().enumerate() {
            filtered.push(filter(a, &coordinates[k])?);
        }
        let force_n = filter(&force_n, "force_n")?;
        Ok(MeasuredBoundary {
            source: path.to_path_buf(),
            coordinates,
            times_s,
            angles_rad: filtered,
            force_n,
            translations_in_radians: false,
        })
    }

    /// Maps the coordinate names to `model`'s: a name the model has is
    /// kept; one it lacks becomes its [`COORDINATE_ALIASES`] entry when the
    /// model has that; any other is refused, naming the file, the column
    /// and the model's coordinates. The series of the coordinates in
    /// `translational` (model names) read from a file in degrees go back
    /// to the metres the file gave. Returns the (file name, model name)
    /// pairs that were mapped.
    pub fn map_to_model(
        &mut self,
        model_name: &str,
        model_coordinates: &[&str],
        translational: &[&str],
    ) -> Result<Vec<(String, String)>, ProtocolError> {
        let csv = !is_storage_path(&self.source);
        let mut mapped = Vec::new();
        let mut names = Vec::with_capacity(self.coordinates.len());
        for name in &self.coordinates {
            if model_coordinates.contains(&name.as_str()) {
                names.push(name.clone());
                continue;
            }
            let alias = COORDINATE_ALIASES
                .iter()
                .find(|(from, to)| *from == name.as_str() && model_coordinates.contains(to));
            match alias {
                Some((_, to)) => {
                    mapped.push((name.clone(), to.to_string()));
                    names.push(to.to_string());
                }
                None => {
                    let column = if csv {
                        format!("{name}_deg")
                    } else {
                        name.clone()
                    };
                    let aliases: Vec<String> = COORDINATE_ALIASES
                        .iter()
                        .map(|(a, b)| format!("{a} -> {b}"))
                        .collect();
                    return Err(ProtocolError::Parse {
                        path: self.source.clone(),
                        line: 1,
                        message: format!(
                            "column '{column}' names no coordinate of model '{model_name}' (its coordinates: {}; names mapped when the model has them: {})",
                            model_coordinates.join(", "),
                            aliases.join(", ")
                        ),
                    });
                }
            }
        }
        for (k, n) in names.iter().enumerate() {
            if names[..k].contains(n) {
                return Err(ProtocolError::Parse {
                    path: self.source.clone(),
                    line: 1,
                    message: format!("two columns drive coordinate '{n}' of model '{model_name}'"),
                });
            }
        }
        if self.translations_in_radians {
            for (name, series) in names.iter().zip(self.angles_rad.iter_mut()) {
                if translational.contains(&name.as_str()) {
                    // The filter is linear: undoing the conversion after it
                    // gives the filtered metres.
                    series.iter_mut().for_each(|v| *v = v.to_degrees());
                }
            }
            self.translations_in_radians = false;
        }
        self.coordinates = names;
        Ok(mapped)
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
