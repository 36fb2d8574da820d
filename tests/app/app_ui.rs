//! The workbench driven without a window: egui on raw input, painted
//! offscreen on the headless device. Pointer and key events stand in for
//! the user; widgets are found by their accessibility labels.

use crate::common;

use common::snapshot::assert_snapshot;
use image::RgbaImage;
use myofatigue::app::{ColorChoice, HeadlessUi, NoticeKind, RunsShown, Tab, Workbench};
use myofatigue::import::ModelSource;
use myofatigue::sim::SimConfig;

/// Size of the UI snapshots [px]: small, so they stay light in git.
const SMALL: [u32; 2] = [800, 500];

/// A 20 s isometric trial at 50 % on the built-in arm.
fn workbench() -> Workbench {
    Workbench::new(SimConfig::elbow_isometric(50.0, 20.0)).expect("set-up")
}

/// A headless UI with the workbench attached; the status line names a
/// fixed adapter so snapshots do not depend on the machine.
fn headless(wb: &mut Workbench, size: [u32; 2]) -> HeadlessUi {
    let ui = HeadlessUi::new(size, 1.0).unwrap_or_else(|e| panic!("no headless UI: {e}"));
    eprintln!("adapter: {}", ui.gpu.summary);
    ui.attach(wb);
    wb.set_adapter_name("headless test");
    ui
}

/// Pixels whose largest channel difference exceeds 40 within the rows
/// `from_row..to_row`.
fn changed_pixels(a: &RgbaImage, b: &RgbaImage, from_row: u32, to_row: u32) -> usize {
    let mut n = 0;
    for y in from_row..to_row.min(a.height()) {
        for x in 0..a.width() {
            let (p, q) = (a.get_pixel(x, y), b.get_pixel(x, y));
            if (0..3).any(|k| p.0[k].abs_diff(q.0[k]) > 40) {
                n += 1;
            }
        }
    }
    n
}

/// Clicking "Step ×100" takes 100 steps and the plots redraw: the curves
/// grow to the right, so pixels in the plot panel change.
#[test]
fn stepping_changes_the_plotted_curves() {
    let mut wb = workbench();
    let mut ui = headless(&mut wb, SMALL);
    let before = ui.render(&mut wb, 3).expect("frame");
    assert_eq!(wb.history().len(), 1);
    assert!(
        ui.click_widget(&mut wb, "Step ×100").expect("frame"),
        "no Step ×100 button"
    );
    let after = ui.render(&mut wb, 2).expect("frame");
    assert_eq!(wb.history().len(), 101);
    assert!(ui.shows_text("t =    1.00 s"), "{:?}", ui.texts());
    // The lower panel holds the plots (below the viewport, above the status line).
    let changed = changed_pixels(&before, &after, SMALL[1] / 2, SMALL[1] - 30);
    assert!(changed > 500, "only {changed} plot pixels changed");
}

/// Space runs and pauses, the right arrow takes one step and R resets to
/// t = 0, as the toolbar buttons do.
#[test]
fn keyboard_shortcuts_step_run_and_reset() {
    let mut wb = workbench();
    let mut ui = headless(&mut wb, SMALL);
    ui.run_frame(&mut wb).expect("frame");
    ui.key(&mut wb, egui::Key::ArrowRight).expect("frame");
    assert_eq!(wb.history().len(), 2);
    ui.key(&mut wb, egui::Key::Space).expect("frame");
    assert!(wb.is_running());
    for _ in 0..3 {
        std::thread::sleep(std::time::Duration::from_millis(20));
        ui.run_frame(&mut wb).expect("frame");
    }
    assert!(wb.history().len() > 2, "running did not step");
    ui.key(&mut wb, egui::Key::Space).expect("frame");
    assert!(!wb.is_running());
    let n = wb.history().len();
    ui.run_frame(&mut wb).expect("frame");
    assert_eq!(wb.history().len(), n, "paused but still stepping");
    ui.key(&mut wb, egui::Key::R).expect("frame");
    assert_eq!(wb.history().len(), 1);
}

/// Hovering a muscle in the 3D view shows its name, region and values;
/// clicking selects it, the viewport draws it highlighted and the plots
/// add it (bold) to their muscles.
#[test]
fn hovering_and_clicking_a_muscle_inspects_and_highlights_it() {
    let mut wb = workbench();
    wb.step_now(200).expect("steps");
    let mut ui = headless(&mut wb, [1280, 720]);
    ui.render(&mut wb, 2).expect("frame");
    let bra = wb.history().muscle_index("BRA").expect("BRA");
    let pos = wb.viewport().muscle_screen_pos(bra).expect("BRA on screen");
    let plain = ui.viewport_image().expect("viewport");
    ui.move_pointer(pos);
    ui.run_frame(&mut wb).expect("frame");
    assert_eq!(wb.viewport().hovered, Some(bra));
    for text in ["BRA", "arm_flexor", "F_cem/F_max", "activity"] {
        assert!(
            ui.shows_text(text),
            "tooltip lacks {text}: {:?}",
            ui.texts()
        );
    }
    ui.click(&mut wb, pos).expect("click");
    assert_eq!(wb.selected_muscle(), Some(bra));
    assert_eq!(wb.view().selected_muscle.as_deref(), Some("BRA"));
    // Move away so the hover highlight is not what is seen.
    ui.move_pointer(egui::pos2(5.0, 700.0));
    ui.render(&mut wb, 2).expect("frame");
    let highlighted: Vec<&str> = wb
        .viewport()
        .scenes()
        .flat_map(|(_, s)| {
            s.muscles
                .iter()
                .filter(|m| m.highlighted)
                .map(|m| m.name.as_str())
        })
        .collect();
    assert_eq!(highlighted, ["BRA"]);
    let lit = ui.viewport_image().expect("viewport");
    assert!(
        changed_pixels(&plain, &lit, 0, lit.height()) > 30,
        "the highlight changed no pixels"
    );
    // Clicking empty background clears the selection.
    let rect = wb.viewport().pane_rect().expect("pane");
    ui.click(&mut wb, rect.left_bottom() + egui::vec2(20.0, -40.0))
        .expect("click");
    assert_eq!(wb.selected_muscle(), None);
}

/// Loading a broken session file from the File menu shows an error that
/// names the file, and the running session is unchanged.
#[test]
fn loading_a_broken_session_shows_an_error() {
    let dir = std::env::temp_dir().join(format!("myofatigue-app-ui-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let bad = dir.join("broken-session.json");
    std::fs::write(
        &bad,
        "{\"format\": \"myofatigue-session\", \"version\": 1, \"config\": ",
    )
    .expect("write");
    let mut wb = workbench();
    wb.step_now(10).expect("steps");
    let mut ui = headless(&mut wb, SMALL);
    ui.run_frame(&mut wb).expect("frame");
    let before = wb.session();
    wb.set_session_path(bad.display().to_string());
    assert!(
        ui.click_widget(&mut wb, "File").expect("frame"),
        "no File menu"
    );
    assert!(
        ui.click_widget(&mut wb, "Load session").expect("frame"),
        "no Load session button"
    );
    ui.run_frame(&mut wb).expect("frame");
    assert_eq!(wb.notice().map(|n| n.kind), Some(NoticeKind::Error));
    assert!(
        ui.texts()
            .iter()
            .any(|t| t.starts_with("Error:") && t.contains("broken-session.json")),
        "no error shown: {:?}",
        ui.texts()
    );
    assert!(wb.session() == before, "the session changed");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Editing the subject rebuilds the simulation from t = 0 and the
/// skeleton in the viewport is the new subject's: a taller subject's arm
/// reaches further.
#[test]
fn changing_the_subject_rebuilds_and_rescales_the_model() {
    let mut wb = workbench();
    wb.step_now(30).expect("steps");
    let mut ui = headless(&mut wb, SMALL);
    ui.render(&mut wb, 2).expect("frame");
    let span = |wb: &Workbench| {
        let (_, s) = wb.viewport().scenes().next().expect("scene");
        let b = s.compute_bounds();
        b.max.x - b.min.x
    };
    let short = span(&wb);
    wb.draft_mut().subject.height_m = 1.95;
    ui.render(&mut wb, 2).expect("frame");
    assert_eq!(wb.config().subject.height_m, 1.95);
    assert_eq!(wb.history().len(), 1, "a new set-up starts at t = 0");
    let tall = span(&wb);
    assert!(tall > short * 1.05, "span {short} -> {tall}");
    // An impossible set-up is refused and the old one keeps running.
    wb.draft_mut().dt_s = 5.0;
    ui.render(&mut wb, 2).expect("frame");
    assert_eq!(wb.config().dt_s, 0.01);
    assert!(
        wb.setup_error().is_some_and(|e| e.contains("time step")),
        "{:?}",
        wb.setup_error()
    );
    assert!(ui.shows_text("Not applied"), "{:?}", ui.texts());
}

/// The whole workbench at 5 s into the default trial.
#[test]
fn snapshot_of_the_workbench_mid_exercise() {
    let mut wb = workbench();
    wb.step_now(500).expect("steps");
    let mut ui = headless(&mut wb, SMALL);
    let img = ui.render(&mut wb, 3).expect("frame");
    assert_snapshot("app_workbench_800x500", &img);
}

/// Fatigued and control runs side by side, coloured by strength, with a
/// selected muscle, at 15 s.
#[test]
fn snapshot_of_fatigued_and_control_side_by_side() {
    let mut wb = workbench();
    wb.step_now(1500).expect("steps");
    assert!(wb.select_muscle_by_name("BIClong"));
    wb.view_mut().runs = RunsShown::SideBySide;
    wb.view_mut().color = ColorChoice::Strength;
    let mut ui = headless(&mut wb, SMALL);
    let img = ui.render(&mut wb, 3).expect("frame");
    assert_snapshot("app_side_by_side_strength_800x500", &img);
}

/// The fatigue-model comparison on the same task, curves and table.
#[test]
fn snapshot_of_the_fatigue_model_comparison() {
    let mut wb = Workbench::new(SimConfig::elbow_isometric(50.0, 10.0)).expect("set-up");
    wb.compare_now(usize::MAX).expect("compare");
    assert!(wb.compare_state().is_done());
    assert!(wb.select_muscle_by_name("BIClong"));
    wb.view_mut().tab = Tab::Compare;
    let mut ui = headless(&mut wb, SMALL);
    let img = ui.render(&mut wb, 3).expect("frame");
    for model in ["study (EMG-based)", "Ma 2009", "3CC-r"] {
        assert!(ui.texts().iter().any(|t| t.contains(model)), "no {model}");
    }
    assert_snapshot("app_compare_800x500", &img);
}

/// The EMG view on a real biceps recording: raw signal, RMS and MPF with
/// regression lines and the Luttmann class.
#[test]
fn snapshot_of_the_emg_view() {
    let path = std::path::Path::new("../shared/data/emg/Carl_2.txt");
    if !path.exists() {
        eprintln!("skipped: {} is absent", path.display());
        return;
    }
    let mut wb = workbench();
    wb.open_emg(path, 1000.0);
    wb.view_mut().tab = Tab::Emg;
    let mut ui = headless(&mut wb, SMALL);
    let img = ui.render(&mut wb, 3).expect("frame");
    let analysis = wb.emg_state().current().cloned().expect("analysis");
    assert!(analysis.series.len() > 100);
    assert!(ui.shows_text("MPF slope"), "{:?}", ui.texts());
    assert_snapshot("app_emg_800x500", &img);
}

/// Dragging the replay slider to its start shows an earlier instant in
/// the viewport (the pose's muscle values of that record) and the plots'
/// cursor; "Live" follows the newest step again.
#[test]
fn the_scrubber_replays_a_recorded_instant() {
    let mut wb = workbench();
    wb.step_now(1000).expect("steps");
    wb.view_mut().color = ColorChoice::Strength;
    let mut ui = headless(&mut wb, SMALL);
    ui.render(&mut wb, 2).expect("frame");
    let latest: Vec<f32> = wb
        .viewport()
        .scenes()
        .next()
        .expect("scene")
        .1
        .muscles
        .iter()
        .map(|m| m.value)
        .collect();
    // The slider's handle sits at its right end, just left of its label;
    // drag it to the far left.
    let label = ui.find_widget("replay").expect("replay slider label");
    let handle = label.rect.left_center() - egui::vec2(12.0, 0.0);
    ui.drag(&mut wb, handle, egui::pos2(0.0, handle.y), 6)
        .expect("drag");
    let t = wb.shown_time_s().expect("time");
    assert!(t < 1.0, "scrubbed to {t}");
    ui.render(&mut wb, 1).expect("frame");
    let rec = wb.shown_record().expect("record").clone();
    let shown: Vec<f32> = wb
        .viewport()
        .scenes()
        .next()
        .expect("scene")
        .1
        .muscles
        .iter()
        .map(|m| m.value)
        .collect();
    let expected = myofatigue::scene::record_values(
        wb.history(),
        &rec,
        myofatigue::sim::RunKind::Fatigued,
        myofatigue::scene::ColorMode::Strength,
    );
    assert_eq!(shown, expected);
    assert_ne!(shown, latest, "an earlier instant shows other strengths");
    assert!(ui.click_widget(&mut wb, "Live").expect("frame"));
    assert_eq!(wb.shown_time_s(), Some(10.0));
}

/// Screenshots requested from the File menu are written by the host after
/// the frame: the whole UI at the frame size, the viewport at its pane size.
#[test]
fn screenshots_of_the_ui_and_of_the_viewport_are_written() {
    let dir = std::env::temp_dir().join(format!("myofatigue-app-shot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let mut wb = workbench();
    let mut ui = headless(&mut wb, SMALL);
    ui.run_frame(&mut wb).expect("frame");
    let whole = dir.join("whole.png");
    wb.request_screenshot(myofatigue::app::ScreenshotKind::WholeUi, whole.clone());
    ui.run_frame(&mut wb).expect("frame");
    let view = dir.join("view.png");
    wb.request_screenshot(myofatigue::app::ScreenshotKind::Viewport, view.clone());
    ui.run_frame(&mut wb).expect("frame");
    let img = image::open(&whole).expect("whole UI PNG").to_rgba8();
    assert_eq!(img.dimensions(), (SMALL[0], SMALL[1]));
    let pane = wb.viewport().pane_rect().expect("pane");
    let img = image::open(&view).expect("viewport PNG").to_rgba8();
    assert_eq!(
        img.dimensions(),
        (pane.width().round() as u32, pane.height().round() as u32)
    );
    assert_eq!(wb.notice().map(|n| n.kind), Some(NoticeKind::Info));
    let _ = std::fs::remove_dir_all(&dir);
}

/// At 2 pixels per point (a high-DPI screen) the frame has twice the
/// pixels and the viewport is rendered at its physical size, not scaled up.
#[test]
fn high_dpi_frames_render_the_viewport_at_physical_resolution() {
    let mut wb = workbench();
    let mut ui =
        HeadlessUi::new([1200, 800], 2.0).unwrap_or_else(|e| panic!("no headless UI: {e}"));
    ui.attach(&mut wb);
    let img = ui.render(&mut wb, 2).expect("frame");
    assert_eq!(img.dimensions(), (1200, 800));
    assert_eq!(ui.size_points(), egui::vec2(600.0, 400.0));
    let pane = wb.viewport().pane_rect().expect("pane");
    let view = ui.viewport_image().expect("viewport");
    assert_eq!(
        view.dimensions(),
        (
            (pane.width() * 2.0).round() as u32,
            (pane.height() * 2.0).round() as u32
        )
    );
}

/// Two typed trials at 40 % with an RMS slope of 0.13 %/s fit a =
/// 0.13 / 40 = 0.00325 (through the origin, exact to 1e-12); "Use a in the
/// simulation" makes it the study model's rate for every muscle and resets.
#[test]
fn a_fitted_rate_is_applied_to_the_simulation() {
    let mut wb = workbench();
    wb.step_now(10).expect("steps");
    wb.view_mut().tab = Tab::Emg;
    let mut ui = headless(&mut wb, [1280, 720]);
    ui.run_frame(&mut wb).expect("frame");
    assert!(ui.click_widget(&mut wb, "Add row").expect("frame"));
    assert!(ui.click_widget(&mut wb, "Add row").expect("frame"));
    assert!(ui.click_widget(&mut wb, "Fit a").expect("frame"));
    let a = match &wb.emg_state().fit {
        Some(Ok(f)) => f.a,
        other => panic!("no fit: {other:?}"),
    };
    assert!((a - 0.00325).abs() < 1e-12, "a = {a}");
    assert!(ui
        .click_widget(&mut wb, "Use a in the simulation")
        .expect("frame"));
    match &wb.config().fatigue {
        myofatigue::fatigue::FatigueModelKind::Study(p) => assert_eq!(p.rate_override, Some(a)),
        other => panic!("fatigue model {other:?}"),
    }
    assert_eq!(wb.history().len(), 1);
}

/// Picking the trunk trial in the set-up panel's "study trial" list loads
/// the built-in trunk with the study's rig (trunk_flexion, pad node,
/// extensors resisting) and subject; stepping it fills the region plot with
/// the back and abdominal regions and the two ratios.
#[test]
fn the_trunk_study_trial_is_one_click_away() {
    use myofatigue::sim::trials::StudyTrial;
    let mut wb = workbench();
    let mut ui = headless(&mut wb, [1600, 1000]);
    ui.render(&mut wb, 2).expect("frame");
    assert!(
        ui.click_widget(&mut wb, "custom").expect("frame"),
        "no study-trial list: {:?}",
        ui.texts()
    );
    ui.render(&mut wb, 1).expect("frame");
    assert!(
        ui.click_widget(&mut wb, StudyTrial::TrunkIsometric.label())
            .expect("frame"),
        "no trunk trial in the list: {:?}",
        ui.texts()
    );
    ui.render(&mut wb, 2).expect("frame");
    assert_eq!(wb.setup_error(), None);
    assert_eq!(wb.config().model, ModelSource::Builtin("trunk".into()));
    assert_eq!(wb.config().protocol.coordinate, "trunk_flexion");
    assert_eq!(wb.config().protocol.node, "force_pad");
    assert_eq!(wb.config().subject.strength_factor, 1.22);
    assert_eq!(
        StudyTrial::of(wb.config()),
        Some(StudyTrial::TrunkIsometric)
    );
    assert!(ui.shows_text(StudyTrial::TrunkIsometric.label()));
    wb.step_now(50).expect("steps");
    ui.render(&mut wb, 2).expect("frame");
    // The upper back (trapezius only, the study's region) carries no force
    // with the girdle welded to the thorax, so the region plot leaves it out
    // (it shows regions with a noticeable share of the load); its ratio to
    // the lower back is still drawn.
    for want in ["lower_back", "abdomen", "transversus", "upper/lower back"] {
        assert!(
            ui.texts().iter().any(|t| t.contains(want)),
            "{want} not shown: {:?}",
            ui.texts()
        );
    }
}

/// Switching the built-in model from the arm to the trunk swaps in the
/// trunk's own protocol (the elbow's coordinate and node do not exist on
/// it) and keeps the subject, so the new set-up applies at once.
#[test]
fn switching_to_the_trunk_model_brings_its_protocol() {
    let mut wb = workbench();
    let mut ui = headless(&mut wb, [1600, 1000]);
    wb.draft_mut().subject.height_m = 1.85;
    ui.render(&mut wb, 2).expect("frame");
    assert!(
        ui.click_widget(&mut wb, "arm").expect("frame"),
        "no model list"
    );
    ui.render(&mut wb, 1).expect("frame");
    let trunk = ui
        .find_widgets("trunk")
        .into_iter()
        .next()
        .expect("trunk in the model list");
    ui.click(&mut wb, trunk.rect.center()).expect("frame");
    ui.render(&mut wb, 2).expect("frame");
    assert_eq!(wb.setup_error(), None);
    assert_eq!(wb.config().model, ModelSource::Builtin("trunk".into()));
    assert_eq!(wb.config().protocol.coordinate, "trunk_flexion");
    assert_eq!(wb.config().subject.height_m, 1.85);
}

/// Closing the window: with nothing simulated it closes at once; with
/// unsaved steps it asks. Cancel keeps it open; "Save and quit" writes the
/// session file it names and quits; after a save, closing no longer asks;
/// "Quit without saving" quits.
#[test]
fn closing_with_unsaved_steps_asks_first() {
    use myofatigue::app::CloseRequest;
    let mut fresh = workbench();
    assert!(fresh.request_close(), "nothing simulated: closes at once");

    let dir = std::env::temp_dir().join(format!("myofatigue-close-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let mut wb = workbench();
    let mut ui = headless(&mut wb, [1000, 700]);
    wb.step_now(50).expect("steps");
    assert!(wb.has_unsaved_work());
    assert!(!wb.request_close());
    ui.render(&mut wb, 2).expect("frame");
    assert!(ui.shows_text("Quit the workbench?"), "{:?}", ui.texts());
    assert!(ui.click_widget(&mut wb, "Cancel").expect("frame"));
    ui.render(&mut wb, 1).expect("frame");
    assert_eq!(wb.close_request(), CloseRequest::None);
    assert!(!ui.shows_text("Quit the workbench?"));

    let path = dir.join("on-close.json");
    wb.set_session_path(path.display().to_string());
    assert!(!wb.request_close());
    ui.render(&mut wb, 2).expect("frame");
    assert!(ui.click_widget(&mut wb, "Save and quit").expect("frame"));
    assert!(wb.close_confirmed());
    assert!(path.exists(), "the session was not written");
    assert!(!wb.has_unsaved_work());

    let mut other = workbench();
    let mut ui = headless(&mut other, [1000, 700]);
    other.step_now(5).expect("steps");
    assert!(!other.request_close());
    ui.render(&mut other, 2).expect("frame");
    assert!(ui
        .click_widget(&mut other, "Quit without saving")
        .expect("frame"));
    assert!(other.close_confirmed());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The Subject section fits the strength factor to a measured maximum
/// force: "Fit" with the default 400 N sets the factor with which the
/// model's maximum force at the load node is 400 N (1e-4 relative), and
/// the simulation is rebuilt with it.
#[test]
fn fit_sets_the_strength_factor_from_a_measured_force() {
    let mut wb = workbench();
    let mut ui = headless(&mut wb, [1000, 900]);
    ui.render(&mut wb, 2).expect("frame");
    let before = wb.simulation().config().subject.strength_factor;
    assert!(
        ui.click_widget(&mut wb, "Fit").expect("frame"),
        "no Fit button"
    );
    ui.render(&mut wb, 2).expect("frame");
    let config = wb.simulation().config().clone();
    assert_ne!(config.subject.strength_factor, before);
    let force = myofatigue::sim::mvc_force_n(&config).expect("force");
    assert!((force - 400.0).abs() < 1e-4 * 400.0, "{force} N");
}
