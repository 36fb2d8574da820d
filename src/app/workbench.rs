//! The workbench's state and the actions the UI (and tests) perform on it.
//! The numerics are the `sim` layer's; this file only decides when to call
//! it and what to keep. Panels ask for changes with [`Action`]s;
//! [`Workbench::apply`] is the one place they are carried out.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::cohort_view::CohortPanel;
use super::compare::ComparePanel;
use super::emg_view::EmgPanel;
use super::frame::{
    Action, CloseRequest, FrameCtx, Notice, NoticeKind, ScreenshotKind, ScreenshotRequest,
};
use super::inspect_panel::InspectPanel;
use super::playback::Playback;
use super::plots::PlotsPanel;
use super::session::{Session, SessionError};
use super::setup::SetupPanel;
use super::toolbar::ToolbarPanel;
use super::view::ViewSettings;
use super::viewport::ViewportPanel;
use crate::fatigue::{FatigueModelKind, StudyParams};
use crate::sim::{write_csv, write_json, History, SimConfig, SimError, Simulation, StepRecord};

/// What the frame context is made of: the simulation, what is shown of it
/// and the messages for the user.
pub(crate) struct Core {
    /// The set-up the simulation was built from.
    pub(crate) config: SimConfig,
    /// Wall-clock time of the last rebuild [s].
    pub(crate) last_rebuild_s: f64,
    pub(crate) sim: Simulation,
    /// A restored session's history, shown until the simulation has been
    /// stepped up to its end again.
    pub(crate) replay: Option<History>,
    pub(crate) playback: Playback,
    pub(crate) view: ViewSettings,
    /// Index of the selected muscle.
    pub(crate) selected: Option<usize>,
    pub(crate) notice: Option<Notice>,
    /// Bumped whenever the simulation is rebuilt, so caches start over.
    pub(crate) generation: u64,
    /// Name of the graphics adapter, for the status line.
    pub(crate) adapter: String,
}

impl Core {
    fn history(&self) -> &History {
        self.replay.as_ref().unwrap_or_else(|| self.sim.history())
    }

    fn shown_record(&self) -> Option<&StepRecord> {
        let h = self.history();
        match self.view.scrub_time_s {
            Some(t) => h.at_time(t),
            None => h.last(),
        }
    }

    /// The read-only view of this frame that every panel gets.
    pub(crate) fn frame(&self) -> FrameCtx<'_> {
        FrameCtx {
            history: self.history(),
            model: self.sim.model(),
            config: &self.config,
            load_nodes: self.sim.load_nodes(),
            shown: self.shown_record(),
            selected: self.selected,
            view: &self.view,
            playback: &self.playback,
            generation: self.generation,
            last_rebuild_s: self.last_rebuild_s,
            notice: self.notice.as_ref(),
            restoring: self.replay.is_some(),
            adapter: &self.adapter,
        }
    }
}

/// The interactive workbench: a simulation with its control run, what is
/// shown of it, the panels around it and the host's requests.
pub struct Workbench {
    pub(crate) core: Core,
    pub(crate) toolbar: ToolbarPanel,
    pub(crate) setup: SetupPanel,
    pub(crate) inspect: InspectPanel,
    pub(crate) viewport: ViewportPanel,
    pub(crate) plots: PlotsPanel,
    pub(crate) compare: ComparePanel,
    pub(crate) emg: EmgPanel,
    pub(crate) cohort: CohortPanel,
    screenshot: Option<ScreenshotRequest>,
    /// Wall-clock time of the previous frame, for running at a speed.
    last_frame: Option<Instant>,
    /// (generation, history length) when the session was last saved or
    /// loaded: later steps or a new set-up are unsaved work.
    saved_at: Option<(u64, usize)>,
    /// Closing the window waits for the user's answer (unsaved work).
    close: CloseRequest,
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
        let viewport = ViewportPanel::new(view.camera.map(|c| c.camera()));
        // What the set-up should say that is not an error (angles beyond a
        // coordinate's range) greets the user.
        let notice = (!sim.notes().is_empty()).then(|| Notice {
            kind: NoticeKind::Info,
            text: sim.notes().join("; "),
        });
        Self {
            setup: SetupPanel::new(config.clone()),
            core: Core {
                config,
                last_rebuild_s: 0.0,
                sim,
                replay: None,
                playback,
                view,
                selected,
                notice,
                generation: 0,
                adapter: String::new(),
            },
            toolbar: ToolbarPanel::default(),
            inspect: InspectPanel::default(),
            viewport,
            plots: PlotsPanel,
            compare: ComparePanel::default(),
            emg: EmgPanel::default(),
            cohort: CohortPanel::default(),
            screenshot: None,
            last_frame: None,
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
            self.core.replay = None;
            if let Err(e) = self.core.sim.step() {
                self.error(format!("step failed: {}", crate::error_chain(&e)));
            }
        } else {
            self.core.playback.pending_steps = history.len();
            self.core.replay = Some(history);
        }
    }

    /// Carries out what a panel (or a shortcut) asked for.
    pub fn apply(&mut self, action: Action) {
        match action {
            Action::Step(n) => {
                self.core.playback.pending_steps += n;
                self.core.view.scrub_time_s = None;
            }
            Action::SetRunning(running) => self.set_running(running),
            Action::SetSpeed(speed) => self.core.playback.speed = speed,
            Action::Reset => self.reset(),
            Action::Scrub(t) => {
                self.core.view.scrub_time_s = t;
                if t.is_some() {
                    self.core.playback.running = false;
                }
            }
            Action::Select(muscle) => self.select_muscle(muscle),
            Action::SetPlotted { muscle, plotted } => {
                let list = &mut self.core.view.plotted_muscles;
                if !plotted {
                    list.retain(|m| *m != muscle);
                } else if !list.contains(&muscle) {
                    list.push(muscle);
                }
            }
            Action::SetColor(color) => self.core.view.color = color,
            Action::SetRuns(runs) => self.core.view.runs = runs,
            Action::SetShowLoad(show) => self.core.view.show_load = show,
            Action::SetTab(tab) => self.core.view.tab = tab,
            Action::ShowSetup(show) => self.core.view.show_setup = show,
            Action::ShowInspect(show) => self.core.view.show_inspect = Some(show),
            Action::ApplySetup(config) => {
                if let Err(e) = self.apply_config((*config).clone()) {
                    self.setup.refused(*config, crate::error_chain(&e));
                }
            }
            Action::UseFittedRate(a) => self.use_fitted_rate(a),
            Action::SaveSession(path) => {
                let _ = self.save_session(&path);
            }
            Action::LoadSession(path) => {
                let _ = self.load_session(&path);
            }
            Action::ExportHistory(path) => {
                let _ = self.export_history(&path);
            }
            Action::Screenshot(kind, path) => self.request_screenshot(kind, path),
            Action::Error(text) => self.error(text),
            Action::DismissNotice => self.core.notice = None,
            Action::SaveAndQuit(path) => {
                if self.save_session(&path).is_ok() {
                    self.close = CloseRequest::Confirmed;
                }
            }
            Action::SetClose(close) => self.close = close,
        }
    }

    /// The study model with the fitted rate a for every muscle (another
    /// model is replaced by the study model), applied at once (reset).
    fn use_fitted_rate(&mut self, a: f64) {
        let mut config = self.core.config.clone();
        match &mut config.fatigue {
            FatigueModelKind::Study(p) => p.rate_override = Some(a),
            other => {
                *other = FatigueModelKind::Study(StudyParams {
                    rate_override: Some(a),
                    ..StudyParams::default()
                })
            }
        }
        match self.apply_config(config) {
            Ok(()) => self.info(format!(
                "the study model now uses a = {a:.6} for every muscle (reset)"
            )),
            Err(e) => self.error(format!("cannot apply a = {a}: {}", crate::error_chain(&e))),
        }
    }

    /// The set-up of the current simulation.
    pub fn config(&self) -> &SimConfig {
        &self.core.config
    }

    /// The simulation (at the newest step it has taken).
    pub fn simulation(&self) -> &Simulation {
        &self.core.sim
    }

    /// The history shown: a restored session's until the simulation has
    /// caught up with it, else the simulation's.
    pub fn history(&self) -> &History {
        self.core.history()
    }

    /// View settings (colours, runs, selection, scrubber...).
    pub fn view(&self) -> &ViewSettings {
        &self.core.view
    }

    /// Mutable view settings.
    pub fn view_mut(&mut self) -> &mut ViewSettings {
        &mut self.core.view
    }

    /// The newest message for the user.
    pub fn notice(&self) -> Option<&Notice> {
        self.core.notice.as_ref()
    }

    /// Why the edited set-up was not applied, if it was not.
    pub fn setup_error(&self) -> Option<&str> {
        self.setup.error.as_deref()
    }

    /// Index of the selected muscle.
    pub fn selected_muscle(&self) -> Option<usize> {
        self.core.selected
    }

    /// Name of the graphics adapter shown in the status line.
    pub fn set_adapter_name(&mut self, name: impl Into<String>) {
        self.core.adapter = name.into();
    }

    pub(crate) fn info(&mut self, text: impl Into<String>) {
        self.core.notice = Some(Notice {
            kind: NoticeKind::Info,
            text: text.into(),
        });
    }

    pub(crate) fn error(&mut self, text: impl Into<String>) {
        self.core.notice = Some(Notice {
            kind: NoticeKind::Error,
            text: text.into(),
        });
    }

    /// The record the viewport and the plots' cursor show: the scrubber's
    /// instant, else the newest.
    pub fn shown_record(&self) -> Option<&StepRecord> {
        self.core.shown_record()
    }

    /// Time of [`Workbench::shown_record`].
    pub fn shown_time_s(&self) -> Option<f64> {
        self.shown_record().map(|r| r.t_s)
    }

    /// Selects a muscle by index (or none); the viewport highlights it and
    /// the plots draw it bold.
    pub fn select_muscle(&mut self, muscle: Option<usize>) {
        let names = &self.core.history().muscle_names;
        let muscle = muscle.filter(|&i| i < names.len());
        let name = muscle.and_then(|i| names.get(i).cloned());
        self.core.view.selected_muscle = name;
        self.core.selected = muscle;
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
        self.core.view.scrub_time_s = None;
        self.core.sim.step_n(n)
    }

    /// Steps a restored session's simulation up to the saved history's end,
    /// then shows the simulation's own history.
    pub fn catch_up_now(&mut self) -> Result<(), SimError> {
        if let Some(target) = self.core.replay.as_ref().map(History::len) {
            let missing = target.saturating_sub(self.core.sim.history().len());
            self.core.sim.step_n(missing)?;
            self.core.playback.pending_steps = 0;
            self.finish_catch_up();
        }
        Ok(())
    }

    /// Drops the restored history once the simulation has re-recorded it;
    /// says so if the two differ (a model file changed since saving).
    fn finish_catch_up(&mut self) {
        let Some(replay) = &self.core.replay else {
            return;
        };
        if self.core.sim.history().len() < replay.len() {
            return;
        }
        let same = replay.records == self.core.sim.history().records;
        self.core.replay = None;
        if !same {
            self.error(
                "the re-simulated history differs from the saved one (did a model file change?); \
                 showing the re-simulated one",
            );
        }
    }

    /// Back to t = 0 with fresh muscles (same set-up), t = 0 recorded.
    pub fn reset(&mut self) {
        self.core.sim.reset();
        if let Err(e) = self.core.sim.step() {
            self.error(format!("step failed: {}", crate::error_chain(&e)));
        }
        self.core.replay = None;
        self.core.playback.running = false;
        self.core.playback.pending_steps = 0;
        self.core.view.scrub_time_s = None;
    }

    /// Run or pause.
    pub fn set_running(&mut self, running: bool) {
        self.core.playback.running = running && !self.core.sim.is_finished();
        if running {
            self.core.view.scrub_time_s = None;
        }
    }

    /// Whether the simulation is running.
    pub fn is_running(&self) -> bool {
        self.core.playback.running
    }

    /// Steps asked for (Step, a restored session) and not yet taken.
    pub fn pending_steps(&self) -> usize {
        self.core.playback.pending_steps
    }

    /// Builds a new simulation from `config` and makes it current (reset);
    /// on failure keeps the current one and returns the reason.
    pub fn apply_config(&mut self, config: SimConfig) -> Result<(), SimError> {
        let started = Instant::now();
        let mut sim = Simulation::new(config.clone())?;
        sim.step()?;
        self.core.last_rebuild_s = started.elapsed().as_secs_f64();
        if !sim.notes().is_empty() {
            self.info(sim.notes().join("; "));
        }
        self.core.sim = sim;
        self.setup.applied(&config);
        self.core.config = config;
        self.core.replay = None;
        self.core.playback.running = false;
        self.core.playback.pending_steps = 0;
        self.core.view.scrub_time_s = None;
        self.core.generation += 1;
        // A comparison of the old set-up would go on showing (and stepping)
        // runs of a task that is no longer the one on screen.
        if !self.compare.runs.is_empty() {
            self.compare = ComparePanel {
                muscle: self.compare.muscle.take(),
                ..ComparePanel::default()
            };
        }
        let core = &mut self.core;
        let names = &core.sim.history().muscle_names;
        core.selected = core
            .view
            .selected_muscle
            .as_deref()
            .and_then(|n| names.iter().position(|m| m == n));
        core.view
            .plotted_muscles
            .retain(|m| names.iter().any(|n| n == m));
        if self.viewport.fitted_model() != Some(&core.config.model) {
            self.viewport.refit(&core.config.model);
        }
        Ok(())
    }

    /// The session as it is now (settings and the shown history).
    pub fn session(&self) -> Session {
        let mut view = self.core.view.clone();
        view.camera = Some((&self.viewport.camera).into());
        view.speed = self.core.playback.speed;
        Session::new(self.core.config.clone(), view, self.history().clone())
    }

    /// Whether steps or a set-up exist that no saved or loaded session
    /// holds: more than the first instant recorded since the last save.
    pub fn has_unsaved_work(&self) -> bool {
        match self.saved_at {
            Some((generation, len)) => {
                generation != self.core.generation || len != self.history().len()
            }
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
                self.saved_at = Some((self.core.generation, self.history().len()));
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
                let adapter = std::mem::take(&mut self.core.adapter);
                let toolbar = std::mem::take(&mut self.toolbar);
                let generation = self.core.generation + 1;
                let textures = self.viewport.textures;
                // The EMG view is not part of a session: keep what is open.
                let emg = std::mem::take(&mut self.emg);
                *self = Workbench::from_session(session, sim);
                self.emg = emg;
                self.core.adapter = adapter;
                self.toolbar = toolbar;
                self.core.generation = generation;
                self.viewport.textures = textures;
                self.saved_at = Some((self.core.generation, self.history().len()));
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
        self.viewport.set_preset(preset);
    }

    /// Compares the fatigue models on the current set-up for `steps` steps
    /// each, now (the comparison tab shows the result).
    pub fn compare_now(&mut self, steps: usize) -> Result<(), SimError> {
        self.compare.start(&self.core.config)?;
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
        &mut self.setup.draft
    }

    /// The session file named in the File menu.
    pub fn set_session_path(&mut self, path: impl Into<String>) {
        self.toolbar.files.session = path.into();
    }

    /// The Cohort tab's state.
    pub fn cohort_state(&mut self) -> &mut CohortPanel {
        &mut self.cohort
    }

    /// The EMG view's state.
    pub fn emg_state(&mut self) -> &mut EmgPanel {
        &mut self.emg
    }

    /// The model comparison's state.
    pub fn compare_state(&self) -> &ComparePanel {
        &self.compare
    }

    /// The viewport's state (camera, hovered muscle, scenes).
    pub fn viewport(&self) -> &ViewportPanel {
        &self.viewport
    }

    /// The viewport's state, for the host (textures, frames to render).
    pub(crate) fn viewport_mut(&mut self) -> &mut ViewportPanel {
        &mut self.viewport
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
        let core = &mut self.core;
        if core.playback.running || core.playback.pending_steps > 0 {
            match core.playback.advance(&mut core.sim, wall_dt) {
                Ok(adv) => {
                    if adv.finished && core.replay.is_none() {
                        let t = core.sim.history().last().map_or(0.0, |r| r.t_s);
                        self.info(format!("end of the protocol at t = {t:.2} s"));
                    }
                }
                Err(e) => {
                    core.playback.running = false;
                    core.playback.pending_steps = 0;
                    self.error(format!("step failed: {}", crate::error_chain(&e)));
                }
            }
            self.finish_catch_up();
        }
        self.compare.advance(self.core.playback.frame_budget);
    }

    /// Whether frames should follow each other without waiting for input.
    pub(crate) fn is_busy(&self) -> bool {
        let p = &self.core.playback;
        p.running || p.pending_steps > 0 || self.compare.is_working()
    }
}
