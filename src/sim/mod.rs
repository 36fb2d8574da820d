//! Layer `sim`: the stepping loop. Each step runs kinematics, inverse
//! dynamics, recruitment with the current strengths and the fatigue update,
//! for the fatigued run and, in lockstep, the control run (no fatigue, same
//! boundary conditions). Every step is recorded in a [`History`].

mod calibration;
mod config;
mod error;
pub mod export;
mod history;
mod loads;
mod max_torque;
mod regions;
mod simulation;
mod summary;

pub use calibration::{calibrate_strength_factor, mvc_force_n};
pub use config::{MaxTorque, SimConfig};
pub use error::{SimError, SolveFor};
pub use export::{
    write_atomically, write_csv, write_json, ExportError, ExportFormat, ExportPlan, Layout,
};
pub use history::{
    History, Quantity, RecordBudget, RunKind, RunRecord, StepRecord, DEFAULT_HISTORY_BUDGET_BYTES,
};
pub use loads::LoadGeometry;
pub use max_torque::max_external_torque_n_m;
pub use regions::{
    GroupActivation, RegionAnalysis, RegionAnalysisSpec, RegionForces, RegionRatio, WindowValues,
};
pub use simulation::{MaxTorqueTables, Simulation, MAX_STEPS};
pub use summary::{MuscleSummary, RunSummary};
pub mod trials;
pub mod validation;
pub mod validation_trunk;
