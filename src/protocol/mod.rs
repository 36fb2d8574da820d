//! Layer `protocol`: exercise protocols as time functions of pose and load
//! (SCIENCE.md section 5). A protocol says where the driven coordinate is and
//! how hard the subject must push at time t; turning a percentage of the
//! maximum torque into a force needs the model's strength and is done by
//! `sim`.

mod error;
mod measured;
mod spec;
mod storage;

pub use error::ProtocolError;
pub use measured::{MeasuredBoundary, MeasuredSample, COORDINATE_ALIASES};
pub use spec::{
    DrivenCoordinate, LoadDemand, LoadedPhase, Protocol, ProtocolKind, ProtocolSample,
    ResistDirection, TrunkPad, ELBOW_RIG_SUPPORTS, MAX_ABS_ANGLE_DEG,
};
pub use storage::{is_storage_path, write_header as write_storage_header, StorageTable};
