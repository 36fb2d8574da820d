//! The import tests, one binary (each module was a test binary of its own).

#[path = "../common/mod.rs"]
mod common;

mod builtin_recipe;
mod import_convert;
mod import_coupling_modes;
mod import_mjcf;
mod import_mujoco_reference;
mod import_osim;
mod import_regions;
mod imported_models;
