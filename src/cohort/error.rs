//! What can go wrong planning, running, merging and reporting a cohort.

use crate::sim::SimError;
use std::path::PathBuf;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum CohortError {
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: {message}", path.display())]
    PlanSyntax { path: PathBuf, message: String },
    #[error("{field}: {why}")]
    Plan { field: String, why: String },
    #[error("{}: {source}", path.display())]
    InFile {
        path: PathBuf,
        source: Box<CohortError>,
    },
    #[error("{}: line {line}: {why}", path.display())]
    Table {
        path: PathBuf,
        line: u64,
        why: String,
    },
    #[error("run {run} ({subject}, {trial}): {source}")]
    Run {
        run: usize,
        subject: String,
        trial: String,
        source: Box<SimError>,
    },
    #[error("run {run} ({subject}, {trial}): {why}")]
    RunSetup {
        run: usize,
        subject: String,
        trial: String,
        why: String,
    },
    #[error("{}: cannot write: {source}", path.display())]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: {why}", path.display())]
    Results { path: PathBuf, why: String },
    #[error("--shard {text}: {why}")]
    Shard { text: String, why: String },
    #[error("{0}")]
    Report(String),
}

impl CohortError {
    /// The error as found in `path` (a plan's field errors name the file).
    pub fn in_file(self, path: &std::path::Path) -> CohortError {
        match self {
            CohortError::Plan { .. } => CohortError::InFile {
                path: path.to_path_buf(),
                source: Box::new(self),
            },
            other => other,
        }
    }
}
