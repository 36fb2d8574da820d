//! Cohort throughput on this machine: the shipped elbow plan (20 subjects,
//! 360 runs) on one thread and on every core, the ratio between them, and
//! the shipped trunk plan's first subjects on every core, extrapolated to
//! its 34 subjects (running all 204 trunk runs takes longer than a bench
//! should). Goals (issue "Cohorts"): the elbow plan under 30 s, the trunk
//! plan under 5 minutes, on 2 cores.
//!
//! Run: `cargo bench --bench cohort`

use myofatigue::cohort::{Cohort, RunOptions, Shard};

/// The allocator the `myofatigue` binary runs with (see `src/main.rs`), so
/// the figures are the command's.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;
use std::path::{Path, PathBuf};
use std::time::Instant;

const ELBOW_GOAL_S: f64 = 30.0;
const TRUNK_GOAL_S: f64 = 300.0;
/// Trunk subjects run by the bench (each 6 runs of 120 s).
const TRUNK_SUBJECTS: usize = 2;

fn plan(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/cohorts")
        .join(name)
}

/// Runs `cohort`'s runs whose index is below `limit` on `threads` threads
/// into a fresh folder; returns the wall time (s).
fn time_runs(cohort: &Cohort, threads: usize, limit: usize) -> f64 {
    let dir = std::env::temp_dir().join(format!(
        "myofatigue-bench-cohort-{}-{threads}-{}",
        cohort.plan.name,
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    let mut cohort = cohort.clone();
    cohort.runs.truncate(limit);
    let start = Instant::now();
    let outcome = cohort
        .run(
            &dir,
            &RunOptions {
                shard: Shard::ALL,
                threads: Some(threads),
                resume: false,
            },
            &|_| {},
        )
        .expect("cohort runs");
    let elapsed = start.elapsed().as_secs_f64();
    assert!(outcome.failed.is_empty(), "{:?}", outcome.failed);
    let _ = std::fs::remove_dir_all(&dir);
    elapsed
}

fn main() {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let elbow = Cohort::load(&plan("elbow.toml")).expect("elbow plan");
    let n = elbow.runs.len();
    let one = time_runs(&elbow, 1, n);
    let all = time_runs(&elbow, cores, n);
    println!(
        "\ncohort, shipped elbow plan: {} subjects, {n} runs (fatigued + control each)",
        elbow.subjects.len()
    );
    println!("  1 thread:   {one:.2} s  ({:.1} runs/s)", n as f64 / one);
    println!(
        "  {cores} threads:  {all:.2} s  ({:.1} runs/s)  {:.2}x one thread; goal {ELBOW_GOAL_S} s: {:.2}x the goal",
        n as f64 / all,
        one / all,
        all / ELBOW_GOAL_S
    );
    let trunk = Cohort::load(&plan("trunk.toml")).expect("trunk plan");
    let per_subject = trunk.runs.len() / trunk.subjects.len();
    let k = TRUNK_SUBJECTS * per_subject;
    let t = time_runs(&trunk, cores, k);
    let whole = t / k as f64 * trunk.runs.len() as f64;
    println!(
        "cohort, shipped trunk plan: {} subjects x {per_subject} trials of 120 s at dt = {} s",
        trunk.subjects.len(),
        trunk.plan.dt_s
    );
    println!(
        "  {k} runs on {cores} threads: {t:.2} s ({:.3} runs/s); the whole plan ({} runs) extrapolated: {whole:.0} s; goal {TRUNK_GOAL_S} s: {:.2}x the goal",
        k as f64 / t,
        trunk.runs.len(),
        whole / TRUNK_GOAL_S
    );
}
