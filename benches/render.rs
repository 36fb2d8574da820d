//! Milliseconds per offscreen 1280x720 frame of the largest scene at hand:
//! a synthetic scene of 200 muscles (20 bones in a ring, 10 muscles of 5
//! path points between neighbours, 20 arrows, grid, legend) until a large
//! model exists; plus the built-in arm model with its bone meshes and with
//! procedural bones (`arm_model_procedural`; the ratio of the two is printed). Frames are drawn and waited
//! for without readback (what a window pays), and once with PNG-style
//! readback. The baseline is the 60 fps frame budget, 16.67 ms: the ratio
//! printed is frame time over budget (below 1 = fits).
//!
//! Run: `cargo bench --bench render` (the adapter is printed; set
//! `WGPU_BACKEND=vulkan` or `gl` to choose one).

use std::path::PathBuf;

use criterion::Criterion;
use myofatigue::model::load_builtin;
use myofatigue::render::{CameraPreset, OffscreenRenderer, OrbitCamera, RenderStyle};
use myofatigue::scene::{build, demo, BoneStyle, BuildOptions, ColorMode, Scene};

const GROUP: &str = "render_1280x720";
const SIZE: (u32, u32) = (1280, 720);
const BUDGET_60_FPS_MS: f64 = 1000.0 / 60.0;

fn camera(r: &OffscreenRenderer, scene: &Scene, style: &RenderStyle) -> OrbitCamera {
    let aspect = r.renderer.scene_aspect(scene, style, SIZE.0, SIZE.1);
    OrbitCamera::from_preset(CameraPreset::Front, &scene.bounds, aspect)
}

fn mean_ns(id: &str) -> Option<f64> {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("target"));
    let path = target
        .join("criterion")
        .join(GROUP)
        .join(id)
        .join("new")
        .join("estimates.json");
    let text = std::fs::read_to_string(path).ok()?;
    let value: serde_json::Value = serde_json::from_str(&text).ok()?;
    value.get("mean")?.get("point_estimate")?.as_f64()
}

fn main() {
    let mut r = match OffscreenRenderer::new() {
        Ok(r) => r,
        Err(e) => {
            eprintln!("render benchmark skipped: {e}");
            return;
        }
    };
    println!(
        "adapter: {} ({}x multisampling)",
        r.adapter(),
        r.renderer.sample_count()
    );
    let style = RenderStyle::default();
    let synthetic = demo::many_muscles(20, 10);
    let arm = |bones| {
        load_builtin("arm").ok().and_then(|m| {
            let values: Vec<f32> = (0..m.muscles.len()).map(|i| 0.2 * i as f32).collect();
            build(
                &m,
                &m.default_coordinates(),
                &values,
                ColorMode::Activity,
                &BuildOptions {
                    bones,
                    ..BuildOptions::default()
                },
            )
            .ok()
        })
    };
    let mut scenes = vec![("synthetic_200_muscles", synthetic.clone())];
    if let Some(arm) = arm(BoneStyle::Meshes) {
        scenes.push(("arm_model", arm));
    }
    if let Some(arm) = arm(BoneStyle::Procedural) {
        scenes.push(("arm_model_procedural", arm));
    }

    let mut c = Criterion::default()
        .sample_size(20)
        .measurement_time(std::time::Duration::from_secs(8))
        .configure_from_args();
    {
        let mut group = c.benchmark_group(GROUP);
        for (name, scene) in &scenes {
            let cam = camera(&r, scene, &style);
            if let Err(e) = r.render_frame(scene, &cam, SIZE.0, SIZE.1, &style) {
                eprintln!("{name}: {e}");
                continue;
            }
            group.bench_function(*name, |b| {
                b.iter(|| r.render_frame(scene, &cam, SIZE.0, SIZE.1, &style))
            });
        }
        let cam = camera(&r, &synthetic, &style);
        group.bench_function("synthetic_200_muscles_with_readback", |b| {
            b.iter(|| r.render_image(&synthetic, &cam, SIZE.0, SIZE.1, &style))
        });
        group.finish();
    }
    c.final_summary();
    for id in [
        "synthetic_200_muscles",
        "arm_model",
        "arm_model_procedural",
        "synthetic_200_muscles_with_readback",
    ] {
        if let Some(ns) = mean_ns(id) {
            let ms = ns / 1e6;
            println!(
                "{id}: {ms:.2} ms per 1280x720 frame; ratio to the 60 fps budget {:.2}; \
                 {:.2} ms of the {BUDGET_60_FPS_MS:.2} ms budget left",
                ms / BUDGET_60_FPS_MS,
                BUDGET_60_FPS_MS - ms
            );
        }
    }
    if let (Some(meshes), Some(procedural)) =
        (mean_ns("arm_model"), mean_ns("arm_model_procedural"))
    {
        println!(
            "arm with bone meshes {:.2} ms, procedural {:.2} ms: ratio {:.2}",
            meshes / 1e6,
            procedural / 1e6,
            meshes / procedural
        );
    }
}
