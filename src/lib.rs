//! myofatigue: a workbench for muscle fatigue in musculoskeletal models.
//!
//! The layers follow `DESIGN.md`; data flows one way:
//! model -> dynamics -> recruitment -> fatigue -> sim, with `emg` beside them.
//! Nothing in these numeric layers knows about GPU or UI types.

pub mod app;
pub mod atomic;
pub mod dynamics;
pub mod emg;
pub mod fatigue;
pub mod import;
pub mod input;
pub mod model;
pub mod protocol;
pub mod recruitment;
pub mod render;
pub mod scene;
pub mod sim;
