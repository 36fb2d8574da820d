//! Which model a set-up uses: a built-in name or a model file, told apart
//! once when the text is read rather than on every load.
//!
//! It lives in `import` because loading it reaches the importers (MJCF and
//! OpenSim files, [`super::resolve_source`]); `sim`'s set-up sits above and
//! holds one.

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::convert::Infallible;
use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;

/// A model by built-in name or by file path.
///
/// Text reads as a built-in when it is exactly a built-in's name
/// ([`crate::model::is_builtin`]), else as a path; it is written back (and
/// saved in sessions) as that same text.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum ModelSource {
    /// A model shipped with the program (`arm`, `trunk`).
    Builtin(String),
    /// A model file: our `.toml`, MJCF `.xml` or fragment folder,
    /// `.mjcf.toml` manifest, OpenSim `.osim`.
    File(PathBuf),
}

impl ModelSource {
    /// The built-in's name, `None` for a file.
    pub fn builtin_name(&self) -> Option<&str> {
        match self {
            ModelSource::Builtin(name) => Some(name),
            ModelSource::File(_) => None,
        }
    }
}

impl FromStr for ModelSource {
    type Err = Infallible;

    fn from_str(spec: &str) -> Result<Self, Infallible> {
        Ok(ModelSource::from(spec))
    }
}

impl From<&str> for ModelSource {
    fn from(spec: &str) -> Self {
        if crate::model::is_builtin(spec) {
            ModelSource::Builtin(spec.to_string())
        } else {
            ModelSource::File(PathBuf::from(spec))
        }
    }
}

impl From<String> for ModelSource {
    fn from(spec: String) -> Self {
        ModelSource::from(spec.as_str())
    }
}

impl fmt::Display for ModelSource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModelSource::Builtin(name) => f.write_str(name),
            ModelSource::File(path) => write!(f, "{}", path.display()),
        }
    }
}

/// The same string the set-up held before it had a type, so sessions
/// saved then read unchanged.
impl Serialize for ModelSource {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for ModelSource {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        String::deserialize(deserializer).map(ModelSource::from)
    }
}
