//! Layer `app`: the interactive workbench (egui), its headless twin and the
//! window.
//!
//! - [`Workbench`] holds a [`crate::sim::Simulation`] with its control run,
//!   what is shown (scrubbed instant, colours, runs, selected and plotted
//!   muscles) and the panels. [`Workbench::ui`] draws one frame and steps
//!   the simulation by that frame's share; the numbers all come from the
//!   `sim`, `fatigue` and `emg` layers.
//! - Each panel (`toolbar`, `setup`, `inspect_panel`, `viewport`, `plots`,
//!   `compare`, `emg_view`) is a struct with its own state implementing
//!   [`Panel`]: it draws from a read-only [`FrameCtx`] and returns
//!   [`Action`]s, which [`Workbench::apply`] carries out in one place.
//!   Panels use `widgets` (shared widgets), `frame`, and the plain data of
//!   `view`, `playback` and `picking`; never another panel.
//! - The 3D viewport is drawn by the renderer into textures that egui shows
//!   (`gpu::FramePainter`), the same way in a window ([`run`]) and
//!   offscreen ([`HeadlessUi`], used by `myofatigue snapshot` and the UI
//!   tests).
//! - Picking (`picking`) projects muscle polylines with the camera, pure
//!   geometry testable without a GPU.
//!
//! The surface (the modules themselves are private):
//!
//! - The workbench and its hosts: [`Workbench`]; a window, [`run`] or
//!   [`run_workbench`] with [`WindowOptions`] and [`SmokeTest`]
//!   ([`WindowError`]; [`display_available`] says whether one can open);
//!   offscreen, [`HeadlessUi`] and the [`Widget`]s it finds.
//! - Sessions on disk: [`Session`], [`SessionError`], [`SESSION_FORMAT`],
//!   [`SESSION_VERSION`].
//! - What is shown: [`ViewSettings`] with [`ColorChoice`], [`RunsShown`],
//!   [`Tab`], [`CameraState`]; [`Playback`] and its [`Speed`].
//! - One frame's exchange with the panels: [`Panel`], [`FrameCtx`],
//!   [`Action`], [`Notice`] ([`NoticeKind`]), [`ScreenshotRequest`]
//!   ([`ScreenshotKind`]), [`CloseRequest`].
//! - The panel state the workbench lends out: [`ViewportPanel`] (with its
//!   [`PaneRequest`]s), [`ComparePanel`] ([`CompareRun`]), [`EmgPanel`]
//!   ([`EmgChoices`], [`PartChoice`], [`TrialRow`]).

mod cohort_view;
mod compare;
mod emg_view;
mod frame;
mod gpu;
mod headless;
mod inspect_panel;
mod layout;
mod picking;
mod playback;
mod plots;
mod session;
mod setup;
mod style;
mod toolbar;
mod view;
mod viewport;
mod widgets;
mod window;
mod workbench;

pub use cohort_view::{CohortPanel, OpenCohort};
pub use compare::{ComparePanel, CompareRun};
pub use emg_view::{EmgChoices, EmgPanel, PartChoice, TrialRow};
pub use frame::{
    Action, CloseRequest, FrameCtx, Notice, NoticeKind, Panel, ScreenshotKind, ScreenshotRequest,
};
pub use headless::{HeadlessUi, Widget};
pub use playback::{Playback, Speed};
pub use session::{Session, SessionError, SESSION_FORMAT, SESSION_VERSION};
pub use view::{CameraState, ColorChoice, RunsShown, Tab, ViewSettings};
pub use viewport::{PaneRequest, ViewportPanel};
pub use window::{display_available, run, run_workbench, SmokeTest, WindowError, WindowOptions};
pub use workbench::Workbench;

#[cfg(test)]
mod imports {
    //! The shape of `app`: panels see the frame context, the actions and the
    //! shared widgets (and plain data), never each other, and no module of
    //! `app` reaches itself through others.

    use std::collections::{BTreeMap, BTreeSet};
    use std::path::Path;

    /// Modules that draw a part of the window from a `FrameCtx`.
    const PANELS: [&str; 8] = [
        "toolbar",
        "cohort_view",
        "setup",
        "inspect_panel",
        "viewport",
        "plots",
        "compare",
        "emg_view",
    ];

    /// What a panel may use besides lower layers.
    const PANEL_MAY_USE: [&str; 5] = ["frame", "widgets", "view", "playback", "picking"];

    /// Where a source file sits, which decides what its `super::` names.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    enum Place {
        /// A file of `app`, or a folder's `mod.rs`: `super::` is `app`.
        InApp,
        /// Any other file inside a folder module: `super::` is the folder.
        InFolder,
    }

    /// Names of `app` modules a piece of code uses (`super::x`, and
    /// `crate::app::x`); `super::` inside a folder module is the folder's own.
    fn used_modules(code: &str, place: Place) -> BTreeSet<String> {
        let mut out = BTreeSet::new();
        for line in code.lines() {
            let line = line.split("//").next().unwrap_or("");
            let prefixes: &[&str] = match place {
                Place::InFolder => &["crate::app::", "super::super::"],
                Place::InApp => &["crate::app::", "super::"],
            };
            for prefix in prefixes {
                for (at, _) in line.match_indices(prefix) {
                    let name: String = line[at + prefix.len()..]
                        .chars()
                        .take_while(|c| c.is_ascii_lowercase() || *c == '_')
                        .collect();
                    if !name.is_empty() {
                        out.insert(name);
                    }
                }
            }
        }
        out
    }

    /// Module name -> the `app` modules it uses, from the files under
    /// `src/app`.
    fn import_graph() -> BTreeMap<String, BTreeSet<String>> {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/app");
        let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        let mut visit = |module: String, path: &Path, place: Place| {
            let text = std::fs::read_to_string(path).expect("readable source");
            graph
                .entry(module)
                .or_default()
                .extend(used_modules(&text, place));
        };
        for entry in std::fs::read_dir(&dir).expect("src/app").flatten() {
            let path = entry.path();
            let name = path
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or_default()
                .to_string();
            if path.is_dir() {
                for sub in std::fs::read_dir(&path).expect("folder").flatten() {
                    let sub = sub.path();
                    let is_mod = sub.file_name().is_some_and(|n| n == "mod.rs");
                    let place = if is_mod {
                        Place::InApp
                    } else {
                        Place::InFolder
                    };
                    visit(name.clone(), &sub, place);
                }
            } else if path.extension().is_some_and(|e| e == "rs") {
                visit(name, &path, Place::InApp);
            }
        }
        let modules: BTreeSet<String> = graph.keys().cloned().collect();
        for (module, deps) in graph.iter_mut() {
            deps.retain(|d| d != module && modules.contains(d));
        }
        graph
    }

    /// A panel uses only the frame context, the actions, the shared widgets
    /// and plain data; no other panel, not the workbench.
    #[test]
    fn panels_do_not_import_each_other() {
        let graph = import_graph();
        let mut wrong = Vec::new();
        for panel in PANELS {
            let deps = graph
                .get(panel)
                .unwrap_or_else(|| panic!("no panel module {panel}"));
            for dep in deps {
                if !PANEL_MAY_USE.contains(&dep.as_str()) {
                    wrong.push(format!("{panel} uses {dep}"));
                }
            }
        }
        assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    }

    /// The test above sees a panel that uses another: a line of code naming
    /// `super::viewport` counts, a comment does not.
    #[test]
    fn the_import_scan_sees_uses_and_skips_comments() {
        let code =
            "use super::viewport::ViewportPanel;\n// super::plots\nx(crate::app::widgets::row)";
        let found: Vec<String> = used_modules(code, Place::InApp).into_iter().collect();
        assert_eq!(found, ["viewport", "widgets"]);
        assert!(used_modules("use super::fatigue::x;", Place::InFolder).is_empty());
    }

    /// No module of `app` uses itself through others.
    #[test]
    fn app_modules_import_without_circles() {
        let graph = import_graph();
        fn visit<'a>(
            m: &'a str,
            graph: &'a BTreeMap<String, BTreeSet<String>>,
            path: &mut Vec<&'a str>,
            done: &mut BTreeSet<&'a str>,
        ) -> Option<String> {
            if let Some(k) = path.iter().position(|p| *p == m) {
                return Some(format!("{} -> {m}", path[k..].join(" -> ")));
            }
            if done.contains(m) {
                return None;
            }
            path.push(m);
            for d in graph.get(m).into_iter().flatten() {
                if let Some(c) = visit(d, graph, path, done) {
                    return Some(c);
                }
            }
            path.pop();
            done.insert(m);
            None
        }
        let mut done = BTreeSet::new();
        for m in graph.keys() {
            if let Some(circle) = visit(m, &graph, &mut Vec::new(), &mut done) {
                panic!("import circle: {circle}");
            }
        }
    }
}
