//! Saving and restoring a workbench session: the set-up, the view settings
//! and the recorded history, as one JSON file.
//!
//! Files are written atomically (temporary file, then rename). Reading
//! checks everything before anything is replaced: the JSON, the format tag
//! and version, the set-up (it must build a simulation) and the history
//! (same muscles and regions as that simulation, consistent vector lengths,
//! increasing times within the protocol). A bad file leaves the current
//! session untouched and says what is wrong and where.
//!
//! JSON numbers round-trip exactly: `serde_json` writes the shortest
//! representation that reads back to the same `f64`, and the crate enables
//! its `float_roundtrip` feature so reading is exact as well. Non-finite
//! numbers cannot be written as JSON; the history never holds any.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::view::ViewSettings;
use crate::sim::{write_atomically, History, SimConfig, SimError, Simulation};

/// Value of [`Session::format`].
pub const SESSION_FORMAT: &str = "myofatigue-session";
/// Version this build writes and reads.
pub const SESSION_VERSION: u32 = 1;

/// Everything a session file holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Session {
    /// Always [`SESSION_FORMAT`]: tells a session from other JSON files.
    pub format: String,
    /// File format version ([`SESSION_VERSION`]).
    pub version: u32,
    /// The set-up of the simulation.
    pub config: SimConfig,
    /// What the workbench shows.
    pub view: ViewSettings,
    /// The recorded steps.
    pub history: History,
}

/// Why a session file could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum SessionError {
    /// The file could not be read.
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// What the file system said.
        source: std::io::Error,
    },
    /// The JSON is malformed or does not describe a session.
    #[error("{}: line {line}, column {column}: {message}", path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// Line of the error (1-based).
        line: usize,
        /// Column of the error (1-based).
        column: usize,
        /// What the parser said.
        message: String,
    },
    /// A JSON file of another kind or version.
    #[error("{}: {message}", path.display())]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The set-up in the file does not build a simulation.
    #[error("{}: the set-up does not build a simulation: {source}", path.display())]
    Setup {
        /// The file.
        path: PathBuf,
        /// Why (boxed: simulation errors are large).
        source: Box<SimError>,
    },
    /// The history does not belong to the set-up.
    #[error("{}: history: {message}", path.display())]
    History {
        /// The file.
        path: PathBuf,
        /// What is inconsistent.
        message: String,
    },
    /// Writing failed.
    #[error(transparent)]
    Write(Box<SimError>),
}

impl Session {
    /// A session of the given parts with the current format tag and version.
    pub fn new(config: SimConfig, view: ViewSettings, history: History) -> Self {
        Self {
            format: SESSION_FORMAT.into(),
            version: SESSION_VERSION,
            config,
            view,
            history,
        }
    }

    /// Writes the session as JSON, atomically.
    pub fn save(&self, path: &Path) -> Result<(), SessionError> {
        write_atomically(path, |w| {
            serde_json::to_writer(w, self).map_err(std::io::Error::other)
        })
        .map_err(|e| SessionError::Write(Box::new(e)))
    }

    /// Reads and checks a session file; returns it with the simulation its
    /// set-up builds (at t = 0, to be stepped up to the history's end).
    pub fn load(path: &Path) -> Result<(Session, Simulation), SessionError> {
        let text = crate::input::read_text(path).map_err(|source| SessionError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// As [`Session::load`] from text; `path` names the source in errors.
    pub fn parse(text: &str, path: &Path) -> Result<(Session, Simulation), SessionError> {
        let json_err = |e: serde_json::Error| SessionError::Json {
            path: path.to_path_buf(),
            line: e.line(),
            column: e.column(),
            message: e.to_string(),
        };
        // Check the tag first, so a JSON file of another kind gets a clear
        // message rather than a list of missing fields.
        let value: serde_json::Value = serde_json::from_str(text).map_err(json_err)?;
        let format = value.get("format").and_then(|f| f.as_str());
        if format != Some(SESSION_FORMAT) {
            return Err(SessionError::Format {
                path: path.to_path_buf(),
                message: format!(
                    "not a myofatigue session (expected \"format\": \"{SESSION_FORMAT}\", found {})",
                    format.map_or("none".to_string(), |f| format!("\"{f}\""))
                ),
            });
        }
        let version = value.get("version").and_then(|v| v.as_u64());
        if version != Some(u64::from(SESSION_VERSION)) {
            return Err(SessionError::Format {
                path: path.to_path_buf(),
                message: format!(
                    "session version {} is not supported (this build reads version {SESSION_VERSION})",
                    version.map_or("none".to_string(), |v| v.to_string())
                ),
            });
        }
        // Parse from the text, not the Value: serde_json's Value holds
        // numbers exactly too, but the text path reports line and column.
        let session: Session = serde_json::from_str(text).map_err(json_err)?;
        if let Some(c) = &session.view.camera {
            let finite = c.target.iter().all(|v| v.is_finite())
                && c.yaw_rad.is_finite()
                && c.pitch_rad.is_finite();
            if !(finite && c.distance_m.is_finite() && c.distance_m > 0.0) {
                return Err(SessionError::Format {
                    path: path.to_path_buf(),
                    message: format!(
                        "view.camera: the target and angles must be finite and the distance positive (distance {} m)",
                        c.distance_m
                    ),
                });
            }
        }
        let sim =
            Simulation::new(session.config.clone()).map_err(|source| SessionError::Setup {
                path: path.to_path_buf(),
                source: Box::new(source),
            })?;
        check_history(&session.history, &sim).map_err(|message| SessionError::History {
            path: path.to_path_buf(),
            message,
        })?;
        Ok((session, sim))
    }
}

/// The history must describe the simulation the set-up builds.
fn check_history(h: &History, sim: &Simulation) -> Result<(), String> {
    let fresh = sim.history();
    if h.muscle_names != fresh.muscle_names {
        return Err(format!(
            "its {} muscles differ from the {} of model '{}'",
            h.muscle_names.len(),
            fresh.muscle_names.len(),
            sim.model().name
        ));
    }
    if h.muscle_regions != fresh.muscle_regions || h.regions != fresh.regions {
        return Err(format!(
            "its regions differ from those of model '{}'",
            sim.model().name
        ));
    }
    if h.coordinate_names != fresh.coordinate_names {
        return Err(format!(
            "its coordinates differ from those of model '{}'",
            sim.model().name
        ));
    }
    if h.f_max_n.len() != fresh.f_max_n.len() {
        return Err("f_max_n has the wrong length".into());
    }
    if h.records.len() as u64 > (sim.total_steps() as u64).div_ceil(h.record_every.max(1)) + 1 {
        return Err(format!(
            "{} records, more than the protocol's {} steps",
            h.records.len(),
            sim.total_steps()
        ));
    }
    let (nm, nr, nq) = (
        h.muscle_names.len(),
        h.regions.len(),
        h.coordinate_names.len(),
    );
    let mut previous_t = f64::NEG_INFINITY;
    // Kept records lie every `record_every` steps; the last is the latest
    // step, which may lie between them.
    let every = h.record_every.max(1) as f64;
    let last = h.records.len().saturating_sub(1);
    for (k, r) in h.records.iter().enumerate() {
        let expected_t = if k == last && k > 0 {
            (r.t_s / sim.dt_s()).round() * sim.dt_s()
        } else {
            k as f64 * every * sim.dt_s()
        };
        if !(r.t_s > previous_t && (r.t_s - expected_t).abs() <= 1e-6 * (1.0 + expected_t)) {
            return Err(format!(
                "record {k}: time {} s, expected {expected_t} s (step {} s)",
                r.t_s,
                sim.dt_s()
            ));
        }
        previous_t = r.t_s;
        if r.q_rad.len() != nq {
            return Err(format!(
                "record {k}: {} coordinates, expected {nq}",
                r.q_rad.len()
            ));
        }
        for (run, rec) in [("fatigued", &r.fatigued), ("control", &r.control)] {
            let lengths = [
                rec.force_n.len(),
                rec.activity.len(),
                rec.f_cem_n.len(),
                rec.state_of_fatigue_percent.len(),
            ];
            if lengths.iter().any(|&n| n != nm) || rec.region_force_n.len() != nr {
                return Err(format!(
                    "record {k} ({run} run): per-muscle values for {lengths:?} muscles and {} regions, expected {nm} and {nr}",
                    rec.region_force_n.len()
                ));
            }
        }
    }
    Ok(())
}
