//! The render tests, one binary (each module was a test binary of its own).

#[path = "../common/mod.rs"]
mod common;

mod render_bones;
mod render_mesh;
mod render_offscreen;
mod render_shaders;
mod render_snapshots;
mod render_trial;
