//! Heap allocations of a reused `Recruiter` per simulation step, counted by a
//! global allocator wrapper (this test binary only).

#[path = "recruitment_fixtures/mod.rs"]
mod fixtures;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use fixtures::*;
use myofatigue::recruitment::{Criterion, Recruiter, RecruitmentOptions, RecruitmentSolution};

/// Counts allocations made by the current test thread's code (the counter
/// is global; the test runs its measured section single-threaded).
struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations over `steps` fatigue steps after a first (set-up) call.
/// Allocations per step (mean and most in one step), and the share of
/// steps that took the warm path,
/// over `steps` steps in which every muscle loses strength in proportion to
/// its activity (as fatigue does in a simulation: the problem changes a
/// little and unevenly from step to step).
fn allocations_per_step(options: RecruitmentOptions, steps: usize) -> (f64, usize, f64) {
    let mut recruiter = Recruiter::new(options).expect("options");
    let mut case = synthetic_case(5, 40, 3);
    let mut solution = RecruitmentSolution::default();
    recruiter
        .solve_into(&case.problem(), &mut solution)
        .expect("first step");
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let mut warm = 0;
    let mut most = 0;
    for _ in 0..steps {
        for (n, a) in case.strengths_n.iter_mut().zip(&solution.activities) {
            *n *= 1.0 - 1e-3 * a;
        }
        let start = ALLOCATIONS.load(Ordering::Relaxed);
        recruiter
            .solve_into(&case.problem(), &mut solution)
            .expect("step");
        most = most.max(ALLOCATIONS.load(Ordering::Relaxed) - start);
        warm += usize::from(solution.warm_started);
    }
    (
        (ALLOCATIONS.load(Ordering::Relaxed) - before) as f64 / steps as f64,
        most,
        warm as f64 / steps as f64,
    )
}

/// Warm-started steps (polynomial criterion, the simulation's usual path)
/// allocate nothing; interior-point steps on the reused solver allocate only
/// a couple of times per step inside clarabel (printed; at most 2 per
/// interior-point stage).
#[test]
fn reused_recruiter_steps_do_not_allocate_on_the_warm_path() {
    let (warm, _, share) = allocations_per_step(RecruitmentOptions::default(), 50);
    assert_eq!(share, 1.0, "only {share} of the steps were warm-started");
    assert_eq!(
        warm, 0.0,
        "warm-started steps allocated {warm} times per step"
    );
    for criterion in [Criterion::Polynomial { p: 3.0 }, Criterion::MinMax] {
        let (cold, most, _) = allocations_per_step(
            RecruitmentOptions {
                criterion,
                warm_start: false,
                ..RecruitmentOptions::default()
            },
            20,
        );
        eprintln!("{criterion:?} without warm start: {cold} allocations per step, at most {most}");
        // Two per interior-point stage: the polynomial criterion has one
        // (two with the tight retry), min/max its LP and the tie-break (one
        // more where the tie-break needs its wider margin).
        let stages = if criterion == Criterion::MinMax { 3 } else { 2 };
        assert!(
            most <= 2 * stages,
            "{criterion:?}: {most} allocations in one step"
        );
    }
}
