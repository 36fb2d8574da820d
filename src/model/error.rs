use std::path::PathBuf;

/// Errors from reading, validating or scaling a model. Each names the file,
/// the line (where the item came from a file) and the offending item.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    // The io::Error is the source, not part of the message: a chain printed
    // cause by cause (anyhow's `{:#}`) then says it once.
    #[error("{}: cannot read model file", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}:{line}: {message}")]
    Syntax {
        file: String,
        line: usize,
        message: String,
    },
    #[error("{file}:{line}: {item}: {message}")]
    Invalid {
        file: String,
        line: usize,
        item: String,
        message: String,
    },
    #[error("unknown built-in model '{name}' (built-in models: {available})")]
    UnknownBuiltin { name: String, available: String },
    #[error("unknown {kind} '{name}' in model '{model}'")]
    UnknownName {
        kind: &'static str,
        name: String,
        model: String,
    },
    #[error("subject: {field}: {message}")]
    InvalidSubject {
        field: &'static str,
        message: String,
    },
    #[error("coordinate '{coordinate}' of model '{model}' follows '{driver}' (coupled): set '{driver}' instead")]
    CoupledCoordinate {
        coordinate: String,
        driver: String,
        model: String,
    },
    #[error("coordinate vector has {got} values, model '{model}' has {expected} coordinates")]
    CoordinateCount {
        model: String,
        expected: usize,
        got: usize,
    },
    #[error("coordinate '{coordinate}' of model '{model}': {message}")]
    PoseValue {
        coordinate: String,
        model: String,
        message: String,
    },
}
