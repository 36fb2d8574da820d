//! The numerics tests, one binary (each module was a test binary of its own).

#[path = "../common/mod.rs"]
mod common;
#[path = "../recruitment_fixtures/mod.rs"]
mod fixtures;

mod arm_model;
mod cohort;
mod dynamics_inverse;
mod export_formats;
mod fatigue_endurance;
mod fatigue_models;
mod fatigue_params;
mod fatigue_study;
mod model_file;
mod model_kinematics;
mod model_scaling;
mod moment_arm_cache;
mod protocol;
mod recruitment_arm;
mod recruitment_core;
mod recruitment_min_activation;
mod recruitment_models;
mod recruitment_robustness;
mod sim_api;
mod sim_elbow;
mod trunk_model;
mod trunk_regions;
mod trunk_trials;
mod wrap_format;
mod wrap_geometry;
