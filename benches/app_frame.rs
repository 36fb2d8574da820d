//! Frames of the workbench on the headless path (egui, the viewport pane
//! and egui-wgpu painting, as the window pays them) and a whole snapshot
//! (three frames and the readback) at 1600x1000 on the built-in arm, 30 s
//! into the 50 % isometric trial. Goal: a steady frame in under 100 ms on
//! the software rasteriser (10 frames per second keeps the window usable
//! on a machine without a GPU; a GPU is far faster).
//!
//! Run: `cargo bench --bench app_frame`

use std::hint::black_box;
use std::time::Instant;

use criterion::{criterion_group, criterion_main, Criterion};
use myofatigue::app::{HeadlessUi, Workbench};
use myofatigue::sim::SimConfig;

const GOAL_FRAME_S: f64 = 0.1;
const SIZE: [u32; 2] = [1600, 1000];

fn workbench() -> Workbench {
    let mut wb = Workbench::new(SimConfig::elbow_isometric(50.0, 92.0)).expect("set-up");
    wb.step_now(3000).expect("steps");
    wb
}

fn bench(c: &mut Criterion) {
    let t = Instant::now();
    let mut wb = workbench();
    let mut ui = HeadlessUi::new(SIZE, 1.0).expect("headless UI");
    ui.attach(&mut wb);
    let img = ui.render(&mut wb, 3).expect("snapshot");
    black_box(img.width());
    let snapshot_s = t.elapsed().as_secs_f64();

    // Steady frames: the viewport scene is unchanged between them, so the
    // pane is not redrawn; a step per frame makes every frame redraw it.
    let mut steady = Vec::new();
    for _ in 0..10 {
        let t = Instant::now();
        ui.run_frame(&mut wb).expect("frame");
        steady.push(t.elapsed().as_secs_f64());
    }
    let mut stepping = Vec::new();
    for _ in 0..10 {
        wb.step_now(1).expect("step");
        let t = Instant::now();
        ui.run_frame(&mut wb).expect("frame");
        stepping.push(t.elapsed().as_secs_f64());
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (steady_s, stepping_s) = (median(&mut steady), median(&mut stepping));
    c.bench_function("workbench frame 1600x1000, viewport redrawn", |b| {
        b.iter(|| {
            wb.step_now(1).expect("step");
            ui.run_frame(&mut wb).expect("frame");
        })
    });
    println!(
        "\nworkbench on {} at {}x{}",
        ui.gpu.summary, SIZE[0], SIZE[1]
    );
    println!("snapshot (set-up, 3000 steps, device, 3 frames, readback): {snapshot_s:.2} s");
    println!(
        "steady frame {:.1} ms, frame with a new step {:.1} ms (goal {:.0} ms: {:.2}x the goal)",
        steady_s * 1e3,
        stepping_s * 1e3,
        GOAL_FRAME_S * 1e3,
        stepping_s / GOAL_FRAME_S
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(std::time::Duration::from_secs(5)).warm_up_time(std::time::Duration::from_millis(500));
    targets = bench
}
criterion_main!(benches);
