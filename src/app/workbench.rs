//! The workbench's state and the actions the UI (and tests) perform on it.
//! The numerics are the `sim` layer's; this file only decides when to call
//! it and what to keep.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::compare::CompareState;
use super::emg_view::EmgState;
use super::playback::Playback;
use super::session::{Session, SessionError};
use super::setup_panel::SetupFields;
use super::view::ViewSettings;
use super::viewport::ViewportState;
use crate::sim::{write_csv, write_json, History, SimConfig, SimError, Simulation, StepRecord};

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

/// File names in the File menu.
#[derive(Debug, Clone, PartialEq)]
pub struct FilePaths {
    /// Session file for save and load.
    pub session: String,
    /// CSV export.
    pub csv: String,
    /// JSON export.
    pub json: String,
    /// Screenshot PNG.
    pub screenshot: String,
}

impl Default for FilePaths {
    fn default() -> Self {
        Self {
            session: "session.json".into(),
            csv: "history.csv".into(),
            json: "history.json".into(),
            screenshot: "workbench.png".into(),
        }
    }
}

/// The interactive workbench: a simulation with its control run, what is
/// shown of it and the tools around it.
pub struct Workbench {
    /// The set-up the simulation was built from.
    pub(crate) config: SimConfig,
    /// The set-up being edited; differs from `config` until it is applied.
    pub(crate) draft: SimConfig,
    /// Why the draft could not be applied, if it could not.
    pub(crate) setup_error: Option<String>,
    /// The draft that failed, so it is not retried every frame.
    pub(crate) failed_draft: Option<SimConfig>,
    /// Wall-clock time of the last rebuild [s].
    pub(crate) last_rebuild_s: f64,
    pub(crate) setup_fields: SetupFields,
    pub(crate) sim: Simulation,
    /// A restored session's history, shown until the simulation has been
    /// stepped up to its end again.
    pub(crate) replay: Option<History>,
    pub(crate) playback: Playback,
    pub(crate) view: ViewSettings,
    /// Index of the selected muscle.
    pub(crate) selected: Option<usize>,
    pub(crate) viewport: ViewportState,
    pub(crate) compare: CompareState,
    pub(crate) emg: EmgState,
    pub(crate) files: FilePaths,
    pub(crate) muscle_filter: String,
    /// List the most active muscles first.
    pub(crate) sort_by_activity: bool,
    pub(crate) notice: Option<Notice>,
    pub(crate) screenshot: Option<ScreenshotRequest>,
    /// Name of the graphics adapter, for the status line.
    pub(crate) adapter: String,
    /// Wall-clock time of the previous frame, for running at a speed.
    pub(crate) last_frame: Option<Instant>,
    /// Bumped whenever the simulation is rebuilt, so caches start over.
    pub(crate) generation: u64,
    /// (generation, history length) when the session was last saved or
    /// loaded: later steps or a new set-up are unsaved work.
    pub(crate) saved_at: Option<(u64, usize)>,
    /// Closing the window waits for the user's answer (unsaved work).
    pub(crate) close: CloseRequest,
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

impl Workbench {
    /// A workbench with a fresh simulation of `config`, its instant t = 0
    /// recorded.
    pub fn new(config: SimConfig) -> Result<Self, SimError> {
        let mut sim = Simulation::new(config.clone())?;
        sim.step()?;
        Ok(Self::with_simulation(sim, ViewSettings::default()))
    }

    fn with_simulation(sim: Simulation, view: ViewSettings) -> Self {
        let config = sim.config().clone();
        let selected = view
            .selected_muscle
            .as_deref()
            .and_then(|n| sim.history().muscle_index(n));
        let mut playback = Playback::default();
        playback.speed = view.speed;
        let viewport = ViewportState::new(view.camera.map(|c| c.camera()));
        // What the set-up should say that is not an error (angles beyond a
        // coordinate's range) greets the user.
        let notice = (!sim.notes().is_empty()).then(|| Notice {
            kind: NoticeKind::Info,
            text: sim.notes().join("; "),
        });
        Self {
            draft: config.clone(),
            config,
            setup_error: None,
            failed_draft: None,
            last_rebuild_s: 0.0,
            setup_fields: SetupFields::default(),
            sim,
            replay: None,
            playback,
            view,
            selected,
            viewport,
            compare: CompareState::default(),
            emg: EmgState::default(),
            files: FilePaths::default(),
            muscle_filter: String::new(),
            sort_by_activity: true,
            notice,
            screenshot: None,
            adapter: String::new(),
            last_frame: None,
            generation: 0,
            saved_at: None,
            close: CloseRequest::None,
        }
    }

    /// A workbench restored from a checked session (see [`Session::load`]).
    pub fn from_session(session: Session, sim: Simulation) -> Self {
        let mut wb = Self::with_simulation(sim, session.view);
        wb.restore_history(session.history);
        wb
    }

    fn restore_history(&mut self, history: History) {
        if history.is_empty() {
            self.replay = None;
            if let Err(e) = self.sim.step() {
                self.error(format!("step failed: {}", crate::error_chain(&e)));
            }
        } else {
            self.playback.pending_steps = history.len();
            self.replay = Some(history);
        }
    }

    /// The set-up of the current simulation.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// The simulation (at the newest step it has taken).
    pub fn simulation(&self) -> &Simulation {
        &self.sim
    }

    /// The history shown: a restored session's until the simulation has
    /// caught up with it, else the simulation's.
    pub fn history(&self) -> &History {
        self.replay.as_ref().unwrap_or_else(|| self.sim.history())
    }

    /// View settings (colours, runs, selection, scrubber...).
    pub fn view(&self) -> &ViewSettings {
        &self.view
    }

    /// Mutable view settings.
    pub fn view_mut(&mut self) -> &mut ViewSettings {
        &mut self.view
    }

    /// The newest message for the user.
    pub fn notice(&self) -> Option<&Notice> {
        self.notice.as_ref()
    }

    /// Why the edited set-up was not applied, if it was not.
    pub fn setup_error(&self) -> Option<&str> {
        self.setup_error.as_deref()
    }

    /// Index of the selected muscle.
    pub fn selected_muscle(&self) -> Option<usize> {
        self.selected
    }

    /// Name of the graphics adapter shown in the status line.
    pub fn set_adapter_name(&mut self, name: impl Into<String>) {
        self.adapter = name.into();
    }

    pub(crate) fn info(&mut self, text: impl Into<String>) {
        self.notice = Some(Notice {
            kind: NoticeKind::Info,
            text: text.into(),
        });
    }

    pub(crate) fn error(&mut self, text: impl Into<String>) {
        self.notice = Some(Notice {
            kind: NoticeKind::Error,
            text: text.into(),
        });
    }

    /// The record the viewport and the plots' cursor show: the scrubber's
    /// instant, else the newest.
    pub fn shown_record(&self) -> Option<&StepRecord> {
        let h = self.history();
        match self.view.scrub_time_s {
            Some(t) => h.at_time(t),
            None => h.last(),
        }
    }

    /// Time of [`Workbench::shown_record`].
    pub fn shown_time_s(&self) -> Option<f64> {
        self.shown_record().map(|r| r.t_s)
    }

    /// Selects a muscle by index (or none); the viewport highlights it and
    /// the plots draw it bold.
    pub fn select_muscle(&mut self, muscle: Option<usize>) {
        let names = &self.history().muscle_names;
        let muscle = muscle.filter(|&i| i < names.len());
        self.view.selected_muscle = muscle.and_then(|i| names.get(i).cloned());
        self.selected = muscle;
    }

    /// Selects a muscle by name; false when the model has none of that name.
    pub fn select_muscle_by_name(&mut self, name: &str) -> bool {
        match self.history().muscle_index(name) {
            Some(i) => {
                self.select_muscle(Some(i));
                true
            }
            None => false,
        }
    }

    /// Takes `n` steps now (up to the protocol's end), first catching up a
    /// restored session. Returns the steps taken by the new request.
    pub fn step_now(&mut self, n: usize) -> Result<usize, SimError> {
        self.catch_up_now()?;
        self.view.scrub_time_s = None;
        self.sim.step_n(n)
    }

    /// Steps a restored session's simulation up to the saved history's end,
    /// then shows the simulation's own history.
    pub fn catch_up_now(&mut self) -> Result<(), SimError> {
        if let Some(target) = self.replay.as_ref().map(History::len) {
            let missing = target.saturating_sub(self.sim.history().len());
            self.sim.step_n(missing)?;
            self.playback.pending_steps = 0;
            self.finish_catch_up();
        }
        Ok(())
    }

    /// Drops the restored history once the simulation has re-recorded it;
    /// says so if the two differ (a model file changed since saving).
    pub(crate) fn finish_catch_up(&mut self) {
        let Some(replay) = &self.replay else {
            return;
        };
        if self.sim.history().len() < replay.len() {
            return;
        }
        let same = replay.records == self.sim.history().records;
        self.replay = None;
        if !same {
            self.error(
                "the re-simulated history differs from the saved one (did a model file change?); \
                 showing the re-simulated one",
            );
        }
    }

    /// Back to t = 0 with fresh muscles (same set-up), t = 0 recorded.
    pub fn reset(&mut self) {
        self.sim.reset();
        if let Err(e) = self.sim.step() {
            self.error(format!("step failed: {}", crate::error_chain(&e)));
        }
        self.replay = None;
        self.playback.running = false;
        self.playback.pending_steps = 0;
        self.view.scrub_time_s = None;
    }

    /// Run or pause.
    pub fn set_running(&mut self, running: bool) {
        self.playback.running = running && !self.sim.is_finished();
        if running {
            self.view.scrub_time_s = None;
        }
    }

    /// Whether the simulation is running.
    pub fn is_running(&self) -> bool {
        self.playback.running
    }

    /// Builds a new simulation from `config` and makes it current (reset);
    /// on failure keeps the current one and returns the reason.
    pub fn apply_config(&mut self, config: SimConfig) -> Result<(), SimError> {
        let started = Instant::now();
        let mut sim = Simulation::new(config.clone())?;
        sim.step()?;
        self.last_rebuild_s = started.elapsed().as_secs_f64();
        if !sim.notes().is_empty() {
            self.info(sim.notes().join("; "));
        }
        self.sim = sim;
        self.config = config.clone();
        self.draft = config;
        self.setup_error = None;
        self.failed_draft = None;
        self.replay = None;
        self.playback.running = false;
        self.playback.pending_steps = 0;
        self.view.scrub_time_s = None;
        self.generation += 1;
        // A comparison of the old set-up would go on showing (and stepping)
        // runs of a task that is no longer the one on screen.
        if !self.compare.runs.is_empty() {
            self.compare = CompareState {
                muscle: self.compare.muscle.take(),
                ..CompareState::default()
            };
        }
        let names = &self.sim.history().muscle_names;
        self.selected = self
            .view
            .selected_muscle
            .as_deref()
            .and_then(|n| names.iter().position(|m| m == n));
        self.view
            .plotted_muscles
            .retain(|m| names.iter().any(|n| n == m));
        if self.config.model != self.viewport.model_name {
            self.viewport.refit(&self.config.model);
        }
        Ok(())
    }

    /// Applies the edited set-up if it differs from the current one.
    pub(crate) fn apply_draft(&mut self) {
        if self.draft == self.config {
            self.setup_error = None;
            self.failed_draft = None;
            return;
        }
        if self.failed_draft.as_ref() == Some(&self.draft) {
            return;
        }
        let draft = self.draft.clone();
        if let Err(e) = self.apply_config(draft.clone()) {
            self.setup_error = Some(crate::error_chain(&e));
            self.failed_draft = Some(draft);
        }
    }

    /// The session as it is now (settings and the shown history).
    pub fn session(&self) -> Session {
        let mut view = self.view.clone();
        view.camera = Some((&self.viewport.camera).into());
        view.speed = self.playback.speed;
        Session::new(self.config.clone(), view, self.history().clone())
    }

    /// Whether steps or a set-up exist that no saved or loaded session
    /// holds: more than the first instant recorded since the last save.
    pub fn has_unsaved_work(&self) -> bool {
        match self.saved_at {
            Some((generation, len)) => generation != self.generation || len != self.history().len(),
            None => self.history().len() > 1,
        }
    }

    /// The window asks to close: true when it may close now; with unsaved
    /// work the workbench asks first, and [`close_confirmed`](Self::close_confirmed)
    /// turns true once the user has chosen to quit.
    pub fn request_close(&mut self) -> bool {
        if self.close == CloseRequest::Confirmed || !self.has_unsaved_work() {
            self.close = CloseRequest::Confirmed;
            return true;
        }
        self.close = CloseRequest::Asking;
        false
    }

    /// Whether the user chose to quit.
    pub fn close_confirmed(&self) -> bool {
        self.close == CloseRequest::Confirmed
    }

    /// Where a request to close the window stands.
    pub fn close_request(&self) -> CloseRequest {
        self.close
    }

    /// Saves the session to `path` (atomically).
    pub fn save_session(&mut self, path: &Path) -> Result<(), SessionError> {
        let result = self.session().save(path);
        match &result {
            Ok(()) => {
                self.saved_at = Some((self.generation, self.history().len()));
                self.info(format!("saved session to {}", path.display()));
            }
            Err(e) => self.error(crate::error_chain(&e)),
        }
        result
    }

    /// Replaces the session with the one in `path`; on any problem the
    /// current session stays as it is and the error is shown.
    pub fn load_session(&mut self, path: &Path) -> Result<(), SessionError> {
        match Session::load(path) {
            Ok((session, sim)) => {
                let adapter = std::mem::take(&mut self.adapter);
                let files = std::mem::take(&mut self.files);
                let generation = self.generation + 1;
                let textures = self.viewport.textures;
                // The EMG view is not part of a session: keep what is open.
                let emg = std::mem::take(&mut self.emg);
                *self = Workbench::from_session(session, sim);
                self.emg = emg;
                self.adapter = adapter;
                self.files = files;
                self.generation = generation;
                self.viewport.textures = textures;
                self.saved_at = Some((self.generation, self.history().len()));
                self.info(format!("loaded session {}", path.display()));
                Ok(())
            }
            Err(e) => {
                self.error(crate::error_chain(&e));
                Err(e)
            }
        }
    }

    /// Writes the shown history as CSV (`.csv`) or JSON (`.json`).
    pub fn export_history(&mut self, path: &Path) -> Result<(), SimError> {
        let result = if path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"))
        {
            write_json(self.history(), path)
        } else {
            write_csv(self.history(), path)
        };
        match &result {
            Ok(()) => self.info(format!(
                "wrote {} steps to {}",
                self.history().len(),
                path.display()
            )),
            Err(e) => self.error(crate::error_chain(&e)),
        }
        result
    }

    /// Turns the camera to a preset and fits the model on the next frame.
    pub fn set_camera_preset(&mut self, preset: crate::render::CameraPreset) {
        self.viewport.preset = preset;
        self.viewport.needs_fit = true;
    }

    /// Compares the fatigue models on the current set-up for `steps` steps
    /// each, now (the comparison tab shows the result).
    pub fn compare_now(&mut self, steps: usize) -> Result<(), SimError> {
        self.compare.start(&self.config)?;
        self.compare.run_steps(steps)
    }

    /// Opens an EMG recording in the EMG tab (`rate_hz` for text files
    /// without a time column); a failure is shown in the tab.
    pub fn open_emg(&mut self, path: &Path, rate_hz: f64) {
        self.emg.path = path.display().to_string();
        self.emg.rate_hz = rate_hz;
        self.emg.open(path);
    }

    /// The set-up being edited; a changed draft is applied on the next
    /// frame (a new simulation, reset), as the set-up panel does.
    pub fn draft_mut(&mut self) -> &mut SimConfig {
        &mut self.draft
    }

    /// The session file named in the File menu.
    pub fn set_session_path(&mut self, path: impl Into<String>) {
        self.files.session = path.into();
    }

    /// The EMG view's state.
    pub fn emg_state(&mut self) -> &mut EmgState {
        &mut self.emg
    }

    /// The model comparison's state.
    pub fn compare_state(&self) -> &CompareState {
        &self.compare
    }

    /// The viewport's state (camera, hovered muscle, scenes).
    pub fn viewport(&self) -> &ViewportState {
        &self.viewport
    }

    /// Asks the host for a screenshot after this frame.
    pub fn request_screenshot(&mut self, kind: ScreenshotKind, path: PathBuf) {
        self.screenshot = Some(ScreenshotRequest { kind, path });
    }

    /// The pending screenshot, taken by the host.
    pub fn take_screenshot_request(&mut self) -> Option<ScreenshotRequest> {
        self.screenshot.take()
    }

    /// One frame of stepping: catch-up of a restored session, single steps
    /// and a running simulation's share, within the frame budget.
    pub(crate) fn advance_frame(&mut self) {
        let now = Instant::now();
        let wall_dt = self
            .last_frame
            .map_or(0.0, |t| now.duration_since(t).as_secs_f64());
        self.last_frame = Some(now);
        if self.playback.running || self.playback.pending_steps > 0 {
            match self.playback.advance(&mut self.sim, wall_dt) {
                Ok(adv) => {
                    if adv.finished && self.replay.is_none() {
                        self.info(format!(
                            "end of the protocol at t = {:.2} s",
                            self.sim.history().last().map_or(0.0, |r| r.t_s)
                        ));
                    }
                }
                Err(e) => {
                    self.playback.running = false;
                    self.playback.pending_steps = 0;
                    self.error(format!("step failed: {}", crate::error_chain(&e)));
                }
            }
            self.finish_catch_up();
        }
        self.compare.advance(self.playback.frame_budget);
    }
}
