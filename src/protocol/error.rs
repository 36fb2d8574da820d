use std::path::PathBuf;

/// Errors from building a protocol or reading measured boundary conditions.
#[derive(Debug, thiserror::Error)]
pub enum ProtocolError {
    // The io::Error is the source, not part of the message (said once in a chain).
    #[error("{}: cannot read boundary-condition file", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}:{line}: {message}", path.display())]
    Parse {
        path: PathBuf,
        line: usize,
        message: String,
    },
    #[error("protocol parameter {name}: {message}")]
    Parameter { name: &'static str, message: String },
}
