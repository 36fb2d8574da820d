//! What a panel sees and what it may ask for.
//!
//! Each frame the workbench hands every panel the same read-only
//! [`FrameCtx`] (the history, the model, the set-up, the shown record, the
//! selection and the view settings). A panel changes its own state freely;
//! everything else it wants done it returns as [`Action`]s, which the
//! workbench applies in one place ([`super::Workbench::apply`]) after the
//! panels are drawn. Panels therefore never see each other.

use std::path::PathBuf;

use super::playback::{Playback, Speed};
use super::view::{ColorChoice, RunsShown, Tab, ViewSettings};
use crate::model::Model;
use crate::sim::{History, SimConfig, StepRecord};

/// How a message in the status line looks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoticeKind {
    /// Something done.
    Info,
    /// Something refused or failed; the current session is unchanged.
    Error,
}

/// A message for the user.
#[derive(Debug, Clone, PartialEq)]
pub struct Notice {
    /// Info or error.
    pub kind: NoticeKind,
    /// One line of text.
    pub text: String,
}

/// What a screenshot shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScreenshotKind {
    /// The whole window.
    WholeUi,
    /// The 3D viewport only.
    Viewport,
}

/// A screenshot the host (window or headless) should take after the frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ScreenshotRequest {
    /// What to capture.
    pub kind: ScreenshotKind,
    /// PNG file to write.
    pub path: PathBuf,
}

/// Where a request to close the window stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CloseRequest {
    /// Nobody asked to close.
    #[default]
    None,
    /// The window was asked to close while work was unsaved: the workbench
    /// asks whether to save, quit or stay.
    Asking,
    /// The user chose to quit (after saving, or without).
    Confirmed,
}

/// What every panel reads in a frame; nothing in it can be changed from a
/// panel.
pub struct FrameCtx<'a> {
    /// The history shown (a restored session's while it is re-simulated).
    pub history: &'a History,
    /// The model of the current simulation.
    pub model: &'a Model,
    /// The set-up of the current simulation.
    pub config: &'a SimConfig,
    /// Nodes the external load acts at.
    pub load_nodes: &'a [usize],
    /// The record shown: the scrubbed instant, else the newest.
    pub shown: Option<&'a StepRecord>,
    /// Index of the selected muscle.
    pub selected: Option<usize>,
    /// What is shown and how (colours, runs, tab, plotted muscles...).
    pub view: &'a ViewSettings,
    /// Stepping state (running, speed).
    pub playback: &'a Playback,
    /// Bumped whenever the simulation is rebuilt, so caches start over.
    pub generation: u64,
    /// Wall-clock time of the last rebuild [s].
    pub last_rebuild_s: f64,
    /// The newest message for the user.
    pub notice: Option<&'a Notice>,
    /// A restored session is being re-simulated.
    pub restoring: bool,
    /// Name of the graphics adapter.
    pub adapter: &'a str,
}

impl FrameCtx<'_> {
    /// Time of the shown record.
    pub fn shown_time_s(&self) -> Option<f64> {
        self.shown.map(|r| r.t_s)
    }

    /// Name of the selected muscle.
    pub fn selected_name(&self) -> Option<&str> {
        self.selected
            .and_then(|i| self.history.muscle_names.get(i))
            .map(String::as_str)
    }
}

/// Something a panel asks the workbench to do.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// Take this many more steps (and follow the newest one).
    Step(usize),
    /// Run or pause.
    SetRunning(bool),
    /// Speed of a running simulation.
    SetSpeed(Speed),
    /// Back to t = 0 with fresh muscles.
    Reset,
    /// Show a recorded instant (and pause), or `None`: follow the newest.
    Scrub(Option<f64>),
    /// Select a muscle by index, or none.
    Select(Option<usize>),
    /// Plot a muscle (by name) or stop plotting it.
    SetPlotted {
        /// The muscle.
        muscle: String,
        /// Plot it.
        plotted: bool,
    },
    /// What the muscle colours show.
    SetColor(ColorChoice),
    /// Which runs the viewport shows.
    SetRuns(RunsShown),
    /// Draw the external force arrow.
    SetShowLoad(bool),
    /// The lower panel's tab.
    SetTab(Tab),
    /// Show the set-up panel.
    ShowSetup(bool),
    /// Show the inspection panel.
    ShowInspect(bool),
    /// Build a simulation of this set-up and make it current.
    ApplySetup(Box<SimConfig>),
    /// Use a fitted fatigue rate a for every muscle (the study model).
    UseFittedRate(f64),
    /// Save the session to a file.
    SaveSession(PathBuf),
    /// Replace the session with the one in a file.
    LoadSession(PathBuf),
    /// Write the shown history (CSV, or JSON for `.json`).
    ExportHistory(PathBuf),
    /// Take a screenshot after this frame.
    Screenshot(ScreenshotKind, PathBuf),
    /// Tell the user something went wrong.
    Error(String),
    /// Clear the status line's message.
    DismissNotice,
    /// Save the session to a file and quit once that worked.
    SaveAndQuit(PathBuf),
    /// Where closing the window stands.
    SetClose(CloseRequest),
}

/// A part of the workbench's window with its own state.
pub trait Panel {
    /// Draws the panel into `ui` from `ctx` and returns what it wants done.
    fn ui(&mut self, ctx: &FrameCtx<'_>, ui: &mut egui::Ui) -> Vec<Action>;
}
