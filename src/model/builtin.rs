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

/// A built-in name, or a path to a model file in our format.
pub(crate) fn resolve_native(spec: &str) -> Result<Model, ModelError> {
    if is_builtin(spec) {
        return load_builtin(spec);
    }
    let path = Path::new(spec);
    if path.extension().is_none() && !path.exists() {
        return Err(ModelError::UnknownBuiltin {
            name: spec.to_string(),
            available: builtin_names().join(", "),
        });
    }
    load_model_file(path)
}
