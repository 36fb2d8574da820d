//! Subcommands of the `myofatigue` binary, one file each.

pub mod args;
pub mod emg;
pub mod fatigue;
pub mod gui;
pub mod model;
pub mod render;
pub mod setup;
pub mod simulate;
pub mod snapshot;
pub mod solve;
pub mod validate;
