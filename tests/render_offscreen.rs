//! Offscreen rendering: frames that are not black or empty, every muscle
//! colour visible, depth testing, the legend, readback of widths that need
//! row padding, PNG writing and size errors.

mod common;

use common::{count_near, mean_luma, render, renderer, to_u8};
use glam::{Mat4, Vec3};
use myofatigue::render::{CameraPreset, Lighting, OrbitCamera, RenderError, RenderStyle};
use myofatigue::scene::colormap::OVERLOAD_COLOR;
use myofatigue::scene::{demo, shapes, Bounds, ColorMode, MeshInstance, Scene};

const SIZE: (u32, u32) = (320, 240);

fn unlit_without_legend() -> RenderStyle {
    RenderStyle {
        lighting: Lighting::Unlit,
        show_legend: false,
        ..RenderStyle::default()
    }
}

/// The lit test scene is a real picture: mean brightness between 30 % and
/// 98 % (not black, not blank), and more than 3 % of its pixels differ by
/// over 30/255 from the same view without any geometry (the background).
#[test]
fn test_scene_frame_is_neither_black_nor_empty() {
    let mut r = renderer();
    let scene = demo::arm_scene(ColorMode::Activity);
    let style = RenderStyle::default();
    let img = render(&mut r, &scene, CameraPreset::Side, SIZE, &style);
    let luma = mean_luma(&img);
    assert!(luma > 0.3 && luma < 0.98, "mean luma {luma}");

    let empty = Scene {
        bounds: scene.bounds,
        ..Scene::default()
    };
    let background = render(&mut r, &empty, CameraPreset::Side, SIZE, &style);
    let differing = img
        .pixels()
        .zip(background.pixels())
        .filter(|(a, b)| (0..3).any(|k| a.0[k].abs_diff(b.0[k]) > 30))
        .count();
    let fraction = differing as f64 / f64::from(SIZE.0 * SIZE.1);
    assert!(
        fraction > 0.03,
        "only {:.2} % of pixels show geometry",
        fraction * 100.0
    );
    // The background itself is a light gradient, not black.
    assert!(mean_luma(&background) > 0.6);
}

/// Seen from the side, each muscle of the test scene (activity 0, 0.5, 1,
/// 1.3 and 0.25) and the force arrow cover at least 20 pixels of exactly
/// their colour (within 10/255 per channel) in an unlit 320x240 frame.
#[test]
fn every_muscle_colour_is_visible() {
    let mut r = renderer();
    let scene = demo::arm_scene(ColorMode::Activity);
    let img = render(
        &mut r,
        &scene,
        CameraPreset::Side,
        SIZE,
        &unlit_without_legend(),
    );
    for m in &scene.muscles {
        let n = count_near(&img, to_u8(m.color), 10);
        assert!(
            n >= 20,
            "muscle {} (value {}) covers only {n} pixels",
            m.name,
            m.value
        );
    }
    let arrow = count_near(&img, to_u8(scene.arrows[0].color), 10);
    assert!(arrow >= 20, "arrow covers only {arrow} pixels");
    assert_eq!(
        scene
            .muscles
            .iter()
            .filter(|m| m.color == OVERLOAD_COLOR)
            .count(),
        1,
        "the scene has one overloaded muscle"
    );
}

fn two_boxes(near_first: bool) -> Scene {
    let mut scene = Scene::default();
    let cube = scene.add_mesh(shapes::box_mesh(Vec3::splat(0.5)));
    let near = MeshInstance {
        mesh: cube,
        world_from_mesh: Mat4::from_translation(Vec3::new(0.6, 0.0, 0.0))
            * Mat4::from_scale(Vec3::splat(0.3)),
        color: [1.0, 0.0, 0.0, 1.0],
    };
    let far = MeshInstance {
        mesh: cube,
        world_from_mesh: Mat4::from_translation(Vec3::new(-0.6, 0.0, 0.0)),
        color: [0.0, 0.0, 1.0, 1.0],
    };
    scene.instances = if near_first {
        vec![near, far]
    } else {
        vec![far, near]
    };
    scene.update_bounds();
    scene
}

/// A small box in front of a large one hides it at the image centre
/// whichever is drawn first, while the large box shows around it.
#[test]
fn near_object_occludes_far_object_in_both_draw_orders() {
    let mut r = renderer();
    for near_first in [true, false] {
        let scene = two_boxes(near_first);
        let img = render(
            &mut r,
            &scene,
            CameraPreset::Front,
            SIZE,
            &unlit_without_legend(),
        );
        let c = img.get_pixel(SIZE.0 / 2, SIZE.1 / 2).0;
        assert!(
            c[0] > 240 && c[1] < 15 && c[2] < 15,
            "near_first={near_first}: centre pixel {c:?} is not the near (red) box"
        );
        let blue = count_near(&img, [0, 0, 255], 10);
        assert!(
            blue > 1000,
            "near_first={near_first}: far box shows {blue} pixels"
        );
    }
}

/// The legend is drawn in the top-right corner: the overload swatch colour
/// appears there and nowhere in the left half of an unlit frame without
/// overloaded muscles.
#[test]
fn legend_is_drawn_in_the_top_right_corner() {
    let mut r = renderer();
    let mut scene = demo::arm_scene(ColorMode::Activity);
    scene.muscles.retain(|m| m.value <= 1.0);
    let style = RenderStyle {
        lighting: Lighting::Unlit,
        ..RenderStyle::default()
    };
    let img = render(&mut r, &scene, CameraPreset::Side, SIZE, &style);
    let over = to_u8(OVERLOAD_COLOR);
    let (w, h) = SIZE;
    let mut top_right = 0;
    let mut left = 0;
    for (x, y, p) in img.enumerate_pixels() {
        if (0..3).all(|k| p.0[k].abs_diff(over[k]) <= 10) {
            if x > w * 2 / 3 && y < h / 3 {
                top_right += 1;
            }
            if x < w / 2 {
                left += 1;
            }
        }
    }
    assert!(top_right >= 10, "overload swatch shows {top_right} pixels");
    assert_eq!(left, 0);
}

/// A 203-pixel-wide frame (812 bytes per row, not a multiple of the 256-byte
/// copy alignment) reads back without shear: the left edge of a box that
/// is vertical on screen lies in the same column (+-1) on every row.
#[test]
fn odd_width_frame_reads_back_without_shear() {
    let mut r = renderer();
    let mut scene = Scene::default();
    let cube = scene.add_mesh(shapes::box_mesh(Vec3::splat(0.5)));
    scene.instances.push(MeshInstance {
        mesh: cube,
        world_from_mesh: Mat4::IDENTITY,
        color: [0.0, 0.0, 0.0, 1.0],
    });
    scene.update_bounds();
    let cam = OrbitCamera {
        target: Vec3::ZERO,
        distance_m: 4.0,
        yaw_rad: 0.0,
        pitch_rad: 0.0,
        fov_y_rad: 30f32.to_radians(),
        ..OrbitCamera::default()
    };
    let (w, h) = (203, 97);
    let img = r
        .render_image(&scene, &cam, w, h, &unlit_without_legend())
        .expect("render");
    let mut edges = Vec::new();
    for y in 0..h {
        if let Some(x) = (0..w).find(|&x| img.get_pixel(x, y).0[0] < 60) {
            edges.push(x);
        }
    }
    assert!(edges.len() > 20, "box covers {} rows", edges.len());
    let (lo, hi) = (edges.iter().min(), edges.iter().max());
    assert!(
        matches!((lo, hi), (Some(a), Some(b)) if b - a <= 1),
        "left edge wanders between columns {lo:?} and {hi:?}"
    );
    let mid = (lo.copied().unwrap_or(0) + w / 2) / 2;
    assert!(img.get_pixel(mid, h / 2).0[0] < 60, "box not at the centre");
}

/// render_png writes a PNG that decodes to exactly the frame in memory and
/// leaves no temporary file behind.
#[test]
fn png_file_matches_the_frame_and_no_temp_file_remains() {
    let mut r = renderer();
    let scene = demo::arm_scene(ColorMode::Strength);
    let style = RenderStyle::default();
    let aspect = r.renderer.scene_aspect(&scene, &style, SIZE.0, SIZE.1);
    let cam = OrbitCamera::from_preset(CameraPreset::Front, &scene.bounds, aspect);
    let dir = std::env::temp_dir().join(format!("myofatigue-png-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("frame.png");
    r.render_png(&scene, &cam, SIZE.0, SIZE.1, &style, &path)
        .expect("png");
    let direct = r
        .render_image(&scene, &cam, SIZE.0, SIZE.1, &style)
        .expect("image");
    let decoded = image::open(&path).expect("decode").to_rgba8();
    assert!(decoded == direct, "PNG differs from the frame in memory");
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .expect("list")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name())
        .filter(|n| n != "frame.png")
        .collect();
    assert!(leftovers.is_empty(), "left behind: {leftovers:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Zero-sized and oversized frames are errors that name the size, and a
/// PNG into a missing folder is an I/O error naming the path.
#[test]
fn bad_sizes_and_paths_are_errors() {
    let mut r = renderer();
    let scene = demo::arm_scene(ColorMode::Activity);
    let cam = OrbitCamera::from_preset(CameraPreset::Front, &scene.bounds, 1.0);
    let style = RenderStyle::default();
    for (w, h) in [(0, 10), (10, 0), (1 << 20, 10)] {
        match r.render_image(&scene, &cam, w, h, &style) {
            Err(e @ RenderError::Size { .. }) => {
                assert!(e.to_string().contains(&format!("{w}x{h}")))
            }
            other => panic!("{w}x{h}: expected a size error, got {other:?}"),
        }
    }
    let path = std::path::Path::new("/nonexistent-dir-for-test/frame.png");
    match r.render_png(&scene, &cam, 32, 32, &style, path) {
        Err(e @ RenderError::Io { .. }) => {
            assert!(e.to_string().contains("nonexistent-dir-for-test"))
        }
        other => panic!("expected an I/O error, got {other:?}"),
    }
}

/// A scene with a broken mesh is an error naming the mesh, not a crash.
#[test]
fn broken_mesh_is_an_error() {
    let mut r = renderer();
    let mut scene = demo::arm_scene(ColorMode::Activity);
    scene.meshes[1].indices.push(1_000_000);
    let cam = OrbitCamera::from_preset(CameraPreset::Front, &Bounds::EMPTY, 1.0);
    match r.render_image(&scene, &cam, 64, 48, &RenderStyle::default()) {
        Err(e @ RenderError::Mesh { index: 1, .. }) => assert!(e.to_string().contains("mesh 1")),
        other => panic!("expected a mesh error, got {other:?}"),
    }
}
