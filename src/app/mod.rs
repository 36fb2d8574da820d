//! Layer `app`: the interactive workbench (egui), its headless twin and the
//! window.
//!
//! - [`Workbench`] holds a [`crate::sim::Simulation`] with its control run,
//!   the edited set-up, what is shown (scrubbed instant, colours, runs,
//!   selected and plotted muscles) and the tools around it (model
//!   comparison, EMG view, sessions). [`Workbench::ui`] draws one frame and
//!   steps the simulation by that frame's share; the numbers all come from
//!   the `sim`, `fatigue` and `emg` layers.
//! - The 3D viewport is drawn by the renderer into textures that egui shows
//!   ([`gpu::FramePainter`]), the same way in a window ([`window`]) and
//!   offscreen ([`headless::HeadlessUi`], used by `myofatigue snapshot` and
//!   the UI tests).
//! - Picking ([`picking`]) projects muscle polylines with the camera, pure
//!   geometry testable without a GPU.

pub mod compare;
pub mod emg_view;
pub mod gpu;
pub mod headless;
mod inspect_panel;
mod layout;
pub mod picking;
pub mod playback;
pub mod plots;
pub mod session;
mod setup_fatigue;
pub mod setup_panel;
pub mod style;
pub mod view;
pub mod viewport;
pub mod window;
mod workbench;

pub use headless::HeadlessUi;
pub use session::{Session, SessionError};
pub use view::{ColorChoice, RunsShown, Tab, ViewSettings};
pub use workbench::{
    CloseRequest, Notice, NoticeKind, ScreenshotKind, ScreenshotRequest, Workbench,
};
