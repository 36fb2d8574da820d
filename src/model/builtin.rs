//! Built-in models shipped in `assets/models/`, embedded at compile time so
//! the binary works from any directory.

use super::error::ModelError;
use super::file::{load_model_file, parse_model};
use super::types::Model;
use std::path::Path;

const BUILTIN: &[(&str, &str)] = &[
    ("arm", include_str!("../../assets/models/arm.toml")),
    ("trunk", include_str!("../../assets/models/trunk.toml")),
];

/// Names of the built-in models.
pub fn builtin_names() -> Vec<&'static str> {
    BUILTIN.iter().map(|(n, _)| *n).collect()
}

/// Load a built-in model by name.
pub fn load_builtin(name: &str) -> Result<Model, ModelError> {
    let (_, text) =
        BUILTIN
            .iter()
            .find(|(n, _)| *n == name)
            .ok_or_else(|| ModelError::UnknownBuiltin {
                name: name.to_string(),
                available: builtin_names().join(", "),
            })?;
    parse_model(text, &format!("assets/models/{name}.toml"))
}

/// Whether `spec` names a built-in model.
pub fn is_builtin(spec: &str) -> bool {
    BUILTIN.iter().any(|(n, _)| *n == spec)
}

/// A model file in our format. A path without an extension that does not
/// exist is taken for a misspelt built-in name, and the error lists the
/// built-ins.
pub(crate) fn load_native_file(path: &Path) -> Result<Model, ModelError> {
    if path.extension().is_none() && !path.exists() {
        return Err(ModelError::UnknownBuiltin {
            name: path.display().to_string(),
            available: builtin_names().join(", "),
        });
    }
    load_model_file(path)
}
