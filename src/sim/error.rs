use crate::fatigue::FatigueError;
use crate::model::ModelError;
use crate::protocol::ProtocolError;
use crate::recruitment::RecruitmentError;
use std::path::PathBuf;

/// Errors of setting up or stepping a simulation.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error(transparent)]
    Protocol(#[from] ProtocolError),
    #[error(transparent)]
    Fatigue(#[from] FatigueError),
    #[error("muscle '{muscle}': {source}")]
    MuscleFatigue {
        muscle: String,
        #[source]
        source: FatigueError,
    },
    #[error("recruitment at t = {t_s:.3} s ({run} run): {source}")]
    Recruitment {
        t_s: f64,
        run: &'static str,
        #[source]
        source: RecruitmentError,
    },
    #[error("{0}")]
    Setup(String),
    // The io::Error is the source, not part of the message (said once in a chain).
    #[error("{}: cannot write", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}
