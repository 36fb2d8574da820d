//! Layer `model`: segments, joints, coordinates, muscles, nodes, regions and
//! wrapping surfaces; loading, validating and writing model files; subject
//! scaling (E1-E4); kinematics, muscle paths (wrapping included), lengths and
//! moment arms.
//!
//! A [`Model`] is an immutable description. Values that change over time
//! (coordinates, strengths) live outside it and are passed in.

mod builtin;
mod error;
mod file;
pub(crate) use file::line_at;
mod file_muscles;
mod file_protocol;
mod file_segments;
mod function;
pub mod kinematics;
pub mod path;
mod pose;
pub mod scaling;
mod types;
pub mod wrap;
mod write;

pub(crate) use builtin::resolve_native;
pub use builtin::{builtin_names, is_builtin, load_builtin};
pub use error::ModelError;
pub use file::{load_model_file, parse_model, FORMAT_VERSION};
pub use kinematics::{
    moment_arm_matrix, moment_arms, muscle_length, muscle_path_world, projected_moment_arm_matrix,
    total_moment_arms,
};
pub use pose::Pose;
pub use scaling::{ReferenceBody, Sex, Subject, SubjectLengths};
pub use types::*;
pub use write::{model_to_toml, write_model_file, WriteOptions};

pub use file_protocol::{anterior_for, up_from_gravity};
pub(crate) use file_segments::ground_segment;
