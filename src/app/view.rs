//! What the workbench shows, as plain data that a session file keeps.

use serde::{Deserialize, Serialize};

use super::playback::Speed;
use crate::render::OrbitCamera;
use crate::scene::ColorMode;

/// What the muscle colours show.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ColorChoice {
    /// Activity f/N.
    #[default]
    Activity,
    /// F_cem / F_max.
    Strength,
}

impl ColorChoice {
    /// The scene's colour mode.
    pub fn mode(self) -> ColorMode {
        match self {
            ColorChoice::Activity => ColorMode::Activity,
            ColorChoice::Strength => ColorMode::Strength,
        }
    }
}

/// Which runs the viewport shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunsShown {
    /// The fatigued run.
    #[default]
    Fatigued,
    /// The control run (no fatigue).
    Control,
    /// Both, side by side with one camera.
    SideBySide,
}

/// Tabs of the lower panel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Tab {
    /// Time series of the simulation.
    #[default]
    Plots,
    /// Fatigue models compared on the same task.
    Compare,
    /// EMG recordings.
    Emg,
    /// A cohort's results: distributions per load, runs to open.
    Cohort,
}

/// The orbit camera as plain numbers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CameraState {
    /// Point looked at \[m\].
    pub target: [f32; 3],
    /// Eye distance \[m\].
    pub distance_m: f32,
    /// Yaw \[rad\].
    pub yaw_rad: f32,
    /// Pitch \[rad\].
    pub pitch_rad: f32,
}

impl From<&OrbitCamera> for CameraState {
    fn from(c: &OrbitCamera) -> Self {
        Self {
            target: c.target.to_array(),
            distance_m: c.distance_m,
            yaw_rad: c.yaw_rad,
            pitch_rad: c.pitch_rad,
        }
    }
}

impl CameraState {
    /// The camera these numbers describe (default field of view).
    pub fn camera(&self) -> OrbitCamera {
        OrbitCamera {
            target: glam::Vec3::from_array(self.target),
            distance_m: self.distance_m,
            yaw_rad: self.yaw_rad,
            pitch_rad: self.pitch_rad,
            ..OrbitCamera::default()
        }
    }
}

/// The view settings a session keeps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ViewSettings {
    /// Muscle colours.
    pub color: ColorChoice,
    /// Runs in the viewport.
    pub runs: RunsShown,
    /// Selected muscle (highlighted in the viewport and the plots).
    pub selected_muscle: Option<String>,
    /// Muscles drawn in the plots; empty = the most active ones.
    pub plotted_muscles: Vec<String>,
    /// Time shown by the scrubber; `None` follows the newest step.
    pub scrub_time_s: Option<f64>,
    /// Speed of a running simulation.
    pub speed: Speed,
    /// Lower panel tab.
    pub tab: Tab,
    /// Camera; `None` fits the model from the side.
    pub camera: Option<CameraState>,
    /// Draw the external force arrow.
    pub show_load: bool,
    /// Show the set-up panel.
    pub show_setup: bool,
    /// Show the inspection panel; `None`: when the window is wide enough.
    pub show_inspect: Option<bool>,
}

/// Window width \[points\] from which the inspection panel shows by default.
pub const INSPECT_AUTO_WIDTH: f32 = 1200.0;

impl ViewSettings {
    /// Whether the inspection panel shows in a window `width` points wide:
    /// as the user chose, else when the window is wide enough.
    pub fn inspect_shown(&self, width: f32) -> bool {
        self.show_inspect.unwrap_or(width >= INSPECT_AUTO_WIDTH)
    }
}

impl Default for ViewSettings {
    fn default() -> Self {
        Self {
            color: ColorChoice::Activity,
            runs: RunsShown::Fatigued,
            selected_muscle: None,
            plotted_muscles: Vec::new(),
            scrub_time_s: None,
            speed: Speed::default(),
            tab: Tab::Plots,
            camera: None,
            show_load: true,
            show_setup: true,
            show_inspect: None,
        }
    }
}
