//! Scenes of a simulation: a recorded step's pose, load and muscle values.

use super::build::{build, BuildOptions, SceneError};
use super::{ColorMode, Scene};
use crate::model::{LoadFrame, Model, NodeLoad};
use crate::sim::{History, RunKind, StepRecord};
use glam::DVec3;

/// Per-muscle values of a recorded step in a colour mode: activity, or
/// F_cem / F_max.
pub fn record_values(
    history: &History,
    record: &StepRecord,
    run: RunKind,
    mode: ColorMode,
) -> Vec<f32> {
    let r = match run {
        RunKind::Fatigued => &record.fatigued,
        RunKind::Control => &record.control,
    };
    match mode {
        ColorMode::Activity => r.activity.iter().map(|&a| a as f32).collect(),
        ColorMode::Strength => r
            .f_cem_n
            .iter()
            .zip(&history.f_max_n)
            .map(|(f, m)| (f / m) as f32)
            .collect(),
    }
}

/// The scene of one recorded step: its pose, its external force at the
/// protocol's load nodes (`load_nodes`, an equal share at each; none to draw
/// no load), and the muscles coloured by `mode`.
pub fn build_from_record(
    model: &Model,
    history: &History,
    record: &StepRecord,
    load_nodes: &[usize],
    run: RunKind,
    mode: ColorMode,
    options: &BuildOptions,
) -> Result<Scene, SceneError> {
    let values = record_values(history, record, run, mode);
    let mut options = options.clone();
    options.loads = Some(recorded_loads(record, load_nodes));
    build(model, &record.q_rad, &values, mode, &options)
}

/// The recorded step's external force as node loads: the record holds the
/// whole force, and each of the protocol's load nodes takes an equal share.
pub fn recorded_loads(record: &StepRecord, load_nodes: &[usize]) -> Vec<NodeLoad> {
    let share = DVec3::from_array(record.external_force_n) / load_nodes.len().max(1) as f64;
    load_nodes
        .iter()
        .map(|&node| NodeLoad {
            node,
            force_n: share,
            torque_n_m: DVec3::ZERO,
            frame: LoadFrame::Global,
        })
        .collect()
}
