//! The `.mjcf.toml` manifest: which MJCF fragments make one model, and
//! where they attach. MyoSuite composes its models in Python (mjspec
//! `attach`); a manifest states the same composition as data:
//!
//! ```toml
//! name = "MyoArm"
//! files = ["../mjcf/arm"]                 # fragment files or folders, in order
//! angle = "radian"                        # optional: unit of fragments without <compiler>
//! [base]                                  # optional: a body the fragments hang from
//! file = "../mjcf/torso/myotorso_chain.xml"
//! body = "chest_r"                        # imported with its sites, geoms and joint-less
//!                                         # child bodies, fixed to the world at its pose in
//!                                         # that file at zero joint angles
//! defaults = ["../mjcf/torso/myotorso_assets.xml"]  # files whose <default> classes it uses
//! attach_site = "arm_attach_r"            # the fragments' top-level bodies attach here
//! ```
//!
//! Paths are relative to the manifest.

use crate::model::ModelError;
use serde::Deserialize;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawManifest {
    #[serde(default)]
    name: Option<String>,
    files: Vec<String>,
    #[serde(default)]
    angle: Option<String>,
    #[serde(default)]
    base: Option<RawBase>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBase {
    file: String,
    body: String,
    #[serde(default)]
    defaults: Vec<String>,
    #[serde(default)]
    attach_site: Option<String>,
}

/// A base body the fragments hang from.
#[derive(Debug, Clone, PartialEq)]
pub struct Base {
    pub file: PathBuf,
    pub body: String,
    pub defaults: Vec<PathBuf>,
    pub attach_site: Option<String>,
}

/// A parsed manifest, paths resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct Manifest {
    pub path: PathBuf,
    pub name: Option<String>,
    /// Fragment files, folders expanded (their `*.xml` in name order).
    pub files: Vec<PathBuf>,
    pub angle: Option<crate::import::AngleUnit>,
    pub base: Option<Base>,
}

/// The `*.xml` files of a folder, sorted by name.
pub fn folder_files(dir: &Path) -> Result<Vec<PathBuf>, ModelError> {
    let io = |source| ModelError::Io {
        path: dir.to_path_buf(),
        source,
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(io)?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.is_file() && p.extension().is_some_and(|e| e.eq_ignore_ascii_case("xml")))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(ModelError::Invalid {
            file: dir.display().to_string(),
            line: 0,
            item: "folder".into(),
            message: "holds no MJCF (.xml) files".into(),
        });
    }
    Ok(files)
}

pub fn read_manifest(path: &Path) -> Result<Manifest, ModelError> {
    let text = crate::input::read_text(path).map_err(|source| ModelError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    parse_manifest(&text, path, &dir)
}

/// A manifest given as text: `path` names it in messages, the paths it
/// lists are relative to `dir`.
pub fn parse_manifest(text: &str, path: &Path, dir: &Path) -> Result<Manifest, ModelError> {
    let file = path.display().to_string();
    let raw: RawManifest = toml::from_str(text).map_err(|e| ModelError::Syntax {
        file: file.clone(),
        line: e
            .span()
            .map(|s| crate::model::line_at(text, s.start))
            .unwrap_or(1),
        message: e.message().trim().to_string(),
    })?;
    let mut files = Vec::new();
    for f in &raw.files {
        let p = dir.join(f);
        if p.is_dir() {
            files.extend(folder_files(&p)?);
        } else {
            files.push(p);
        }
    }
    if files.is_empty() {
        return Err(ModelError::Invalid {
            file,
            line: 1,
            item: "files".into(),
            message: "the manifest names no fragment files".into(),
        });
    }
    let angle = match raw.angle.as_deref() {
        None => None,
        Some("radian") => Some(crate::import::AngleUnit::Radian),
        Some("degree") => Some(crate::import::AngleUnit::Degree),
        Some(other) => {
            return Err(ModelError::Invalid {
                file,
                line: 1,
                item: "angle".into(),
                message: format!("unknown angle unit '{other}' (radian or degree)"),
            })
        }
    };
    Ok(Manifest {
        path: path.to_path_buf(),
        name: raw.name,
        files,
        angle,
        base: raw.base.map(|b| Base {
            file: dir.join(b.file),
            body: b.body,
            defaults: b.defaults.iter().map(|d| dir.join(d)).collect(),
            attach_site: b.attach_site,
        }),
    })
}
