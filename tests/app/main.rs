//! The app tests, one binary (each module was a test binary of its own).

#[path = "../common/mod.rs"]
mod common;

mod app_cohort;
mod app_session;
mod app_ui;
