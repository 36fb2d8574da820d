//! The cli tests, one binary (each module was a test binary of its own).

mod app_cli;
mod bad_input;
mod cli_flags;
mod cli_solve_simulate;
mod cohort_cli;
mod emg_cli;
mod fatigue_cli;
mod import_cli;
mod render_cli;
mod trunk_cli;
