//! Helpers shared by the render and built-in model tests.
#![allow(dead_code)]

pub mod model;
pub mod snapshot;

use image::RgbaImage;
use myofatigue::render::{CameraPreset, OffscreenRenderer, OrbitCamera, RenderStyle};
use myofatigue::scene::Scene;

/// A headless renderer; fails the test with the reason when no adapter
/// exists (install `mesa-vulkan-drivers`, as `.ci/run` does).
pub fn renderer() -> OffscreenRenderer {
    let r = OffscreenRenderer::new().unwrap_or_else(|e| panic!("no renderer: {e}"));
    eprintln!(
        "adapter: {}, {}x MSAA",
        r.adapter(),
        r.renderer.sample_count()
    );
    r
}

/// Renders `scene` from `preset`, the camera fitted to the scene.
pub fn render(
    r: &mut OffscreenRenderer,
    scene: &Scene,
    preset: CameraPreset,
    (w, h): (u32, u32),
    style: &RenderStyle,
) -> RgbaImage {
    let aspect = r.renderer.scene_aspect(scene, style, w, h);
    let cam = OrbitCamera::from_preset_in(preset, &scene.bounds, aspect, scene.frame);
    r.render_image(scene, &cam, w, h, style)
        .unwrap_or_else(|e| panic!("render failed: {e}"))
}

/// sRGB colour (0..1) as 8-bit.
pub fn to_u8(c: [f32; 4]) -> [u8; 3] {
    [
        (c[0] * 255.0).round() as u8,
        (c[1] * 255.0).round() as u8,
        (c[2] * 255.0).round() as u8,
    ]
}

/// Number of pixels within `tol` (per channel, of 255) of `rgb`.
pub fn count_near(img: &RgbaImage, rgb: [u8; 3], tol: u8) -> usize {
    img.pixels()
        .filter(|p| (0..3).all(|k| p.0[k].abs_diff(rgb[k]) <= tol))
        .count()
}

/// Mean Rec. 709 luma of the frame, 0..1.
pub fn mean_luma(img: &RgbaImage) -> f64 {
    let sum: f64 = img
        .pixels()
        .map(|p| {
            0.2126 * f64::from(p.0[0]) + 0.7152 * f64::from(p.0[1]) + 0.0722 * f64::from(p.0[2])
        })
        .sum();
    sum / (255.0 * f64::from(img.width() * img.height()))
}
