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
mod function;
pub mod kinematics;
pub mod path;
mod pose;
pub mod scaling;
mod types;
pub mod wrap;
mod write;

pub(crate) use builtin::load_native_file;
pub use builtin::{builtin_names, is_builtin, load_builtin};
pub use error::ModelError;
pub use file::{anterior_for, load_model_file, parse_model, up_from_gravity, FORMAT_VERSION};
pub(crate) use file::{ground_segment, line_at};
pub use kinematics::{
    moment_arm_matrix, moment_arms, muscle_length, muscle_path_world, projected_moment_arm_matrix,
    projected_moment_arm_matrix_kept, total_moment_arms, MomentArmCache,
};
pub use pose::Pose;
pub use scaling::{ReferenceBody, Sex, Subject, SubjectLengths};
pub use types::*;
pub use write::{model_to_toml, write_model_file, WriteOptions};
