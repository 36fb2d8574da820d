//! Kept moment arms: a muscle's moment arms taken from the cache where none
//! of the coordinates its path reads has moved are the ones computed afresh,
//! to the bit, on the built-in arm and trunk and on an OpenSim model with
//! conditional and moving path points; and the cache does keep what it can
//! (the arm's shoulder muscles do not read the elbow).

use myofatigue::import::resolve_model;
use myofatigue::model::{
    load_builtin, projected_moment_arm_matrix, projected_moment_arm_matrix_kept, Model,
    MomentArmCache, Pose,
};

/// A walk through poses: each step moves a pseudo-random subset of the
/// coordinates (none, one, a few or all) within their ranges.
fn walk(model: &Model, steps: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut s = seed;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut q = model.default_coordinates();
    let mut out = Vec::new();
    for step in 0..steps {
        let moved = match step % 4 {
            0 => 0,
            1 => 1,
            2 => 3,
            _ => q.len(),
        };
        for _ in 0..moved {
            let j = ((next() * q.len() as f64) as usize).min(q.len() - 1);
            let c = &model.coordinates[j];
            let (lo, hi) = c
                .range_rad
                .unwrap_or((c.default_rad - 0.5, c.default_rad + 0.5));
            q[j] = lo + next() * (hi - lo);
        }
        out.push(q.clone());
    }
    out
}

fn check(model: &Model, steps: usize) {
    let rows: Vec<usize> = (0..model.coordinates.len()).collect();
    let mut kept = MomentArmCache::new(model);
    for (k, q) in walk(model, steps, 0x2545_f491_4f6c_dd1d).iter().enumerate() {
        let Ok(pose) = Pose::new(model, q) else {
            continue;
        };
        let fresh = projected_moment_arm_matrix(model, &pose, &rows);
        let cached = projected_moment_arm_matrix_kept(model, &pose, &rows, &mut kept);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&cached), bits(&fresh), "{}: step {k}", model.name);
    }
}

#[test]
fn kept_moment_arms_are_the_fresh_ones_on_the_arm() {
    let model = load_builtin("arm").unwrap();
    check(&model, 60);
    // The shoulder's muscles do not cross the elbow: an elbow curl keeps them.
    let elbow = model
        .coordinates
        .iter()
        .position(|c| c.name == "elbow_flexion")
        .unwrap();
    let kept = MomentArmCache::new(&model);
    let shoulder_only = (0..model.muscles.len())
        .filter(|&i| model.muscles[i].region == "shoulder")
        .filter(|&i| !kept.reads(i).contains(&elbow))
        .count();
    assert!(
        shoulder_only >= 10,
        "{shoulder_only} shoulder muscles keep their arms"
    );
    let crossing = model.muscle_index("BIClong").unwrap();
    assert!(kept.reads(crossing).contains(&elbow));
}

#[test]
fn kept_moment_arms_are_the_fresh_ones_on_the_trunk() {
    let model = load_builtin("trunk").unwrap();
    check(&model, 24);
}

#[test]
fn kept_moment_arms_follow_conditional_and_moving_points() {
    let model = resolve_model("tests/fixtures/osim_features.osim").unwrap();
    let vasti = model
        .muscles
        .iter()
        .position(|m| m.path.iter().any(|p| p.moving.is_some()))
        .expect("a muscle with a moving point");
    let kept = MomentArmCache::new(&model);
    let followed: Vec<usize> = model.muscles[vasti]
        .path
        .iter()
        .flat_map(|p| {
            p.moving
                .iter()
                .flat_map(|mv| mv.components.iter().flatten().map(|(c, _)| *c))
                .chain(p.active.iter().map(|r| r.coordinate))
        })
        .collect();
    assert!(!followed.is_empty());
    for c in followed {
        assert!(
            kept.reads(vasti).contains(&c),
            "coordinate {c} followed but not read"
        );
    }
    check(&model, 80);
}
