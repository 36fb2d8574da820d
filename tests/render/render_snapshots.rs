//! Snapshot tests: the test scene and the built-in arm model at rest, in
//! both colour modes, at 320x240, against `tests/snapshots/` (thresholds in
//! `tests/common/snapshot.rs`; refresh with `UPDATE_SNAPSHOTS=1`).

use crate::common;

use common::snapshot::{assert_snapshot, compare};
use common::{render, renderer};
use image::{Rgba, RgbaImage};
use myofatigue::model::load_builtin;
use myofatigue::render::{CameraPreset, RenderStyle};
use myofatigue::scene::{build, demo, BuildOptions, ColorMode};

const SIZE: (u32, u32) = (320, 240);

/// The test scene in colour mode `mode` from `camera`, against snapshot `name`.
fn assert_demo_snapshot(name: &str, mode: ColorMode, camera: CameraPreset) {
    let mut r = renderer();
    let scene = demo::arm_scene(mode);
    let img = render(&mut r, &scene, camera, SIZE, &RenderStyle::default());
    assert_snapshot(name, &img);
}

/// The test scene (muscles at activity 0, 0.25, 0.5, 1 and 1.3, a force
/// arrow, grid and legend) from the side matches its snapshot.
#[test]
fn test_scene_activity_matches_snapshot() {
    assert_demo_snapshot(
        "test_scene_activity_side",
        ColorMode::Activity,
        CameraPreset::Side,
    );
}

/// The test scene in strength mode from the front matches its snapshot.
#[test]
fn test_scene_strength_matches_snapshot() {
    assert_demo_snapshot(
        "test_scene_strength_front",
        ColorMode::Strength,
        CameraPreset::Front,
    );
}

/// Values spread over a colour mode's range, one per muscle.
fn spread(n: usize, lo: f32, hi: f32) -> Vec<f32> {
    (0..n)
        .map(|i| lo + (hi - lo) * i as f32 / (n.max(2) - 1) as f32)
        .collect()
}

/// The built-in arm model at its default pose, muscles coloured with
/// values spread over `lo..hi`, from `camera`, against snapshot `name`.
fn assert_arm_snapshot(name: &str, mode: ColorMode, lo: f32, hi: f32, camera: CameraPreset) {
    let mut r = renderer();
    let model = load_builtin("arm").expect("built-in arm");
    let q = model.default_coordinates();
    let values = spread(model.muscles.len(), lo, hi);
    let scene = build(&model, &q, &values, mode, &BuildOptions::default()).expect("scene");
    let img = render(&mut r, &scene, camera, SIZE, &RenderStyle::default());
    assert_snapshot(name, &img);
}

/// The built-in arm model at its default pose, muscles coloured by
/// activity 0..1.2 (the last one overloaded), from the side.
#[test]
fn arm_model_activity_at_rest_matches_snapshot() {
    assert_arm_snapshot(
        "arm_model_activity_side",
        ColorMode::Activity,
        0.0,
        1.2,
        CameraPreset::Side,
    );
}

/// The built-in arm model at its default pose, muscles coloured by
/// strength F_cem/F_max 0.7..1, from the front.
#[test]
fn arm_model_strength_at_rest_matches_snapshot() {
    assert_arm_snapshot(
        "arm_model_strength_front",
        ColorMode::Strength,
        0.7,
        1.0,
        CameraPreset::Front,
    );
}

/// The comparison catches what it must: a black frame and a frame shifted
/// by 8 pixels fail, a frame with small noise everywhere passes.
#[test]
fn snapshot_comparison_rejects_black_and_shifted_frames() {
    let mut r = renderer();
    let scene = demo::arm_scene(ColorMode::Activity);
    let img = render(
        &mut r,
        &scene,
        CameraPreset::Side,
        SIZE,
        &RenderStyle::default(),
    );
    let black = RgbaImage::from_pixel(SIZE.0, SIZE.1, Rgba([0, 0, 0, 255]));
    let cmp = compare(&img, &black).expect("same size");
    assert!(!cmp.passes(), "black frame passed");
    let shifted = RgbaImage::from_fn(SIZE.0, SIZE.1, |x, y| {
        *img.get_pixel(x.saturating_sub(8), y)
    });
    let cmp = compare(&img, &shifted).expect("same size");
    assert!(
        !cmp.passes(),
        "shifted frame passed with {} failed pixels",
        cmp.failed_pixels
    );
    let noisy = RgbaImage::from_fn(SIZE.0, SIZE.1, |x, y| {
        let mut p = *img.get_pixel(x, y);
        let d = ((x * 7 + y * 13) % 21) as u8;
        for k in 0..3 {
            p.0[k] = p.0[k].saturating_add(d);
        }
        p
    });
    assert!(compare(&img, &noisy).expect("same size").passes());
    assert!(compare(&img, &RgbaImage::new(10, 10)).is_none());
}
