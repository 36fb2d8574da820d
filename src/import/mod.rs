//! Importing published models into our [`Model`]: MuJoCo MJCF (the subset
//! musculoskeletal models such as MyoSuite use, from an entry file, a folder
//! of `mujocoinclude` fragments or a small manifest) and OpenSim 4.x `.osim`
//! files. Whatever a file holds that the import does not carry over is
//! reported by name in an [`ImportReport`], never dropped silently.
//!
//! [`resolve`] is the single dispatch every `--model` goes through: a
//! built-in name, our `.toml`, an MJCF `.xml`, a fragment folder, an
//! `.mjcf.toml` manifest or an `.osim` file.

mod acc0;
mod common;
pub mod frame;
mod license;
pub mod mesh_placement;
mod mjcf;
mod osim;
pub mod recipe;
pub mod regions;
mod source;
mod xml;

use crate::model::{CouplingMode, Model, ModelError};
use glam::DVec3;
use std::path::Path;

pub use acc0::{mass_matrix, muscle_acc0};
pub use frame::AngleUnit;
pub use regions::{endurance_joint_of, glob_match, RegionMap, RegionRule, OTHER_REGION};
pub use source::ModelSource;

/// What an import could not carry over (`unsupported`, by element and name)
/// and what it approximated or chose (`notes`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ImportReport {
    pub unsupported: Vec<String>,
    pub notes: Vec<String>,
}

impl ImportReport {
    pub fn unsupported(&mut self, text: impl Into<String>) {
        let t = text.into();
        if !self.unsupported.contains(&t) {
            self.unsupported.push(t);
        }
    }
    pub fn note(&mut self, text: impl Into<String>) {
        let t = text.into();
        if !self.notes.contains(&t) {
            self.notes.push(t);
        }
    }
}

/// A named point to add as a node (e.g. the hand point of a load).
#[derive(Debug, Clone, PartialEq)]
pub struct NodeSpec {
    pub name: String,
    /// Body (MJCF) or body/segment name the point is fixed to.
    pub body: String,
    /// Position in that body's frame (as written in the source file).
    pub position_m: DVec3,
}

/// Options of an import.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportOptions {
    /// Muscle name patterns -> regions.
    pub regions: RegionMap,
    /// Extra nodes to add.
    pub nodes: Vec<NodeSpec>,
    /// Angle unit of MJCF fragments that carry no `<compiler angle=..>`
    /// (MyoSuite's main files set radians; MuJoCo's own default, used for
    /// complete `<mujoco>` files, is degrees).
    pub fragment_angle: AngleUnit,
    /// Mode given to imported couplings (equality constraints and joint
    /// functions carry load: `Constraint`).
    pub coupling_mode: CouplingMode,
}

impl Default for ImportOptions {
    fn default() -> Self {
        ImportOptions {
            regions: RegionMap::default(),
            nodes: Vec::new(),
            fragment_angle: AngleUnit::Radian,
            coupling_mode: CouplingMode::Constraint,
        }
    }
}

/// An imported model with its report and the source's licence and
/// attribution text (for the header of a converted file).
#[derive(Debug, Clone)]
pub struct Imported {
    pub model: Model,
    pub report: ImportReport,
    pub attribution: Vec<String>,
}

/// What kind of model a `--model` value names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SourceKind {
    Builtin,
    Toml,
    Mjcf,
    MjcfManifest,
    MjcfFolder,
    OpenSim,
}

/// Classify a model spec by name (and, for folders, existence).
pub fn source_kind(spec: &str) -> SourceKind {
    if crate::model::is_builtin(spec) {
        return SourceKind::Builtin;
    }
    file_kind(Path::new(spec))
}

/// Classify a model file by its name (and, for folders, existence).
fn file_kind(path: &Path) -> SourceKind {
    let lower = path.to_string_lossy().to_ascii_lowercase();
    if lower.ends_with(".mjcf.toml") {
        SourceKind::MjcfManifest
    } else if lower.ends_with(".toml") {
        SourceKind::Toml
    } else if lower.ends_with(".osim") {
        SourceKind::OpenSim
    } else if lower.ends_with(".xml") || lower.ends_with(".mjcf") {
        SourceKind::Mjcf
    } else if path.is_dir() {
        SourceKind::MjcfFolder
    } else {
        SourceKind::Toml
    }
}

/// Load any supported model with default import options.
pub fn resolve(spec: &str) -> Result<Imported, ModelError> {
    resolve_with(spec, &ImportOptions::default())
}

/// A built-in name or a path to a model: our TOML format, a MuJoCo MJCF
/// entry file (`.xml`), a folder of MJCF fragments, an MJCF manifest
/// (`.mjcf.toml`) or an OpenSim model (`.osim`). The import report (what
/// was approximated or not supported) is dropped; use [`resolve`] to keep
/// it. (Loading by name or path lives here, above `model`, because it
/// reaches the importers.)
pub fn resolve_model(spec: &str) -> Result<Model, ModelError> {
    resolve(spec).map(|imported| imported.model)
}

/// Load any supported model: built-in name, `.toml`, MJCF `.xml`, fragment
/// folder, `.mjcf.toml` manifest or `.osim`.
pub fn resolve_with(spec: &str, options: &ImportOptions) -> Result<Imported, ModelError> {
    resolve_source_with(&ModelSource::from(spec), options)
}

/// The model a set-up's source names, with default import options and the
/// import report dropped (see [`resolve_model`]).
pub fn resolve_source(source: &ModelSource) -> Result<Model, ModelError> {
    resolve_source_with(source, &ImportOptions::default()).map(|imported| imported.model)
}

/// Load the model a source names: a built-in, or a file of any supported
/// kind (see [`resolve_with`]).
pub fn resolve_source_with(
    source: &ModelSource,
    options: &ImportOptions,
) -> Result<Imported, ModelError> {
    let native = |model: Model| {
        let attribution = model
            .license
            .as_deref()
            .map(|l| l.lines().map(str::to_string).collect())
            .unwrap_or_default();
        Imported {
            model,
            report: ImportReport::default(),
            attribution,
        }
    };
    let path = match source {
        ModelSource::Builtin(name) => return crate::model::load_builtin(name).map(native),
        ModelSource::File(path) => path.as_path(),
    };
    match file_kind(path) {
        SourceKind::Builtin | SourceKind::Toml => crate::model::load_native_file(path).map(native),
        SourceKind::Mjcf | SourceKind::MjcfManifest | SourceKind::MjcfFolder => {
            mjcf::import_mjcf(path, options)
        }
        SourceKind::OpenSim => osim::import_osim(path, options),
    }
}

/// Import a MuJoCo model: an entry `.xml`, a folder of fragments or an
/// `.mjcf.toml` manifest.
pub fn import_mjcf(path: &Path, options: &ImportOptions) -> Result<Imported, ModelError> {
    mjcf::import_mjcf(path, options)
}

/// Import the MJCF model a `.mjcf.toml` manifest given as text describes;
/// `name` names it in messages, the paths it lists are relative to `dir`.
pub fn import_mjcf_manifest_text(
    text: &str,
    name: &Path,
    dir: &Path,
    options: &ImportOptions,
) -> Result<Imported, ModelError> {
    mjcf::import_mjcf_manifest_text(text, name, dir, options)
}

/// Import an OpenSim 4.x model (`.osim`).
pub fn import_osim(path: &Path, options: &ImportOptions) -> Result<Imported, ModelError> {
    osim::import_osim(path, options)
}

/// Import MJCF text (a complete `<mujoco>` file or one fragment); `name`
/// names it in messages, includes resolve relative to its folder.
pub fn import_mjcf_text(
    text: &str,
    name: &Path,
    options: &ImportOptions,
) -> Result<Imported, ModelError> {
    mjcf::import_mjcf_text(text, name, options)
}

/// Import OpenSim text; `name` names it in messages and locates meshes.
pub fn import_osim_text(
    text: &str,
    name: &Path,
    options: &ImportOptions,
) -> Result<Imported, ModelError> {
    osim::import_osim_text(text, name, options)
}
