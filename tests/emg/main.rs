//! The emg tests, one binary (each module was a test binary of its own).

mod emg_batch;
mod emg_defaults;
mod emg_io;
mod emg_onsets;
mod emg_pipeline;
mod emg_processing;
mod emg_stats;
mod emg_synth;
