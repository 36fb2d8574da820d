//! Frames of a simulated trial: the built-in arm at rest and after 60 s of
//! a 50 % isometric elbow trial, in both colour modes, against snapshots
//! (thresholds in `tests/common/snapshot.rs`; refresh with
//! `UPDATE_SNAPSHOTS=1`), with checks that catch a black or empty frame.

use crate::common;

use common::snapshot::assert_snapshot;
use common::{count_near, render, renderer, to_u8};
use image::RgbaImage;
use myofatigue::render::{CameraPreset, RenderStyle};
use myofatigue::scene::demo::BONE_COLOR;
use myofatigue::scene::{build_from_record, BuildOptions, ColorMode};
use myofatigue::sim::{RunKind, SimConfig, Simulation};

const SIZE: (u32, u32) = (320, 240);

/// Renders the trial at `t_s` (0 = rest) in `mode` from the side.
fn frames(mode: ColorMode) -> (RgbaImage, RgbaImage) {
    let mut config = SimConfig::elbow_isometric(50.0, 60.0);
    config.dt_s = 0.05;
    let mut sim = Simulation::new(config).expect("set-up");
    sim.run_to_end().expect("run");
    let h = sim.history();
    let mut r = renderer();
    let mut frame = |t: f64| {
        let rec = h.at_time(t).expect("record");
        let scene = build_from_record(
            sim.model(),
            h,
            rec,
            sim.load_nodes(),
            RunKind::Fatigued,
            mode,
            &BuildOptions::default(),
        )
        .expect("scene");
        render(
            &mut r,
            &scene,
            CameraPreset::Side,
            SIZE,
            &RenderStyle::default(),
        )
    };
    (frame(0.0), frame(60.0))
}

/// Pixels in the frame of any of the colours `mode` gives values in `lo..hi`.
fn count_mode_colours(img: &RgbaImage, mode: ColorMode, lo: f32, hi: f32) -> usize {
    let colours: Vec<[u8; 3]> = (0..=20)
        .map(|k| to_u8(mode.color(lo + (hi - lo) * k as f32 / 20.0)))
        .collect();
    img.pixels()
        .filter(|p| {
            colours
                .iter()
                .any(|c| (0..3).all(|k| p.0[k].abs_diff(c[k]) <= 24))
        })
        .count()
}

/// In strength mode the 60 s frame differs from the rest frame where the
/// muscles tired (the loaded flexors turn from yellow to orange and red),
/// outside the legend; both show the skeleton; both match their snapshots.
#[test]
fn strength_frames_show_the_muscles_tiring() {
    let (rest, tired) = frames(ColorMode::Strength);
    assert_snapshot("arm_trial_strength_rest_side", &rest);
    assert_snapshot("arm_trial_strength_60s_side", &tired);
    let bone = to_u8(BONE_COLOR);
    for img in [&rest, &tired] {
        assert!(count_near(img, bone, 40) > 500, "skeleton missing");
    }
    // Pixels that changed strongly, left of the legend (top-right quarter).
    let changed = rest
        .enumerate_pixels()
        .filter(|(x, y, p)| {
            let in_legend = *x > SIZE.0 * 2 / 3 && *y < SIZE.1 / 2;
            !in_legend && (0..3).any(|k| p.0[k].abs_diff(tired.get_pixel(*x, *y).0[k]) > 60)
        })
        .count();
    let tired_60 = count_mode_colours(&tired, ColorMode::Strength, 0.70, 0.93);
    println!("changed pixels {changed}, tired-colour pixels at 60 s {tired_60}");
    assert!(changed > 200, "only {changed} pixels changed");
    assert!(tired_60 > 150);
}

/// In activity mode both frames show the loaded flexors in colours of
/// activity 0.3..1, and activity rises as they tire: more pixels of the
/// upper half of the map at 60 s; both match their snapshots.
#[test]
fn activity_frames_show_the_loaded_muscles() {
    let (rest, tired) = frames(ColorMode::Activity);
    assert_snapshot("arm_trial_activity_rest_side", &rest);
    assert_snapshot("arm_trial_activity_60s_side", &tired);
    let loaded_rest = count_mode_colours(&rest, ColorMode::Activity, 0.3, 1.0);
    let loaded_60 = count_mode_colours(&tired, ColorMode::Activity, 0.3, 1.0);
    let high_rest = count_mode_colours(&rest, ColorMode::Activity, 0.62, 1.0);
    let high_60 = count_mode_colours(&tired, ColorMode::Activity, 0.62, 1.0);
    println!("loaded pixels: rest {loaded_rest}, 60 s {loaded_60}; high: rest {high_rest}, 60 s {high_60}");
    assert!(loaded_rest > 150 && loaded_60 > 150);
    assert!(
        high_60 > high_rest,
        "activity should rise as the muscles tire"
    );
}
