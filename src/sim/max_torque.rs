//! The subject's maximum torque at a pose: the largest external torque the
//! unfatigued model holds with every activity <= 1.
//!
//! Under the min/max criterion the largest activity s(T) is a convex,
//! piecewise-linear function of the external torque T (the value of a
//! parametric LP). The search brackets s(T) = 1 and shrinks the bracket with
//! the two lines convexity gives (`largest_within`): each lands on the right
//! side of the root, and both are exact once their points lie on the last
//! linear piece, so a pose takes about ten LPs where bisection took ~27.
//! It is called once per pose at set-up.

use super::error::{SimError, SolveFor};
use super::loads::LoadGeometry;
use crate::dynamics::{equilibrium_kept, MotionState, RowNames};
use crate::model::{Model, MomentArmCache};
use crate::recruitment::{Criterion, Recruiter, RecruitmentOptions};

/// Relative precision of the bisection.
const REL_TOL: f64 = 1e-6;

/// Largest external torque (N m, positive) the model can hold at `q` against
/// a load of `geometry`, with strengths `strengths_n`.
pub fn max_external_torque_n_m(
    model: &Model,
    q: &[f64],
    geometry: &LoadGeometry,
    strengths_n: &[f64],
    rows: &[usize],
) -> Result<f64, SimError> {
    // Only the largest activity matters here, which the min/max stage
    // gives exactly; its tie-break (least squares among the optima, allowed
    // a small margin above the maximum) would only redistribute the forces
    // below it, and on a model with a shoulder girdle it costs over 100x the
    // LP itself.
    let options = RecruitmentOptions {
        criterion: Criterion::MinMax,
        upper_bound: false,
        minmax_tie_break: false,
        ..RecruitmentOptions::default()
    };
    let mut recruiter = Recruiter::new(options).map_err(|source| SimError::Recruitment {
        t_s: 0.0,
        run: SolveFor::MaximumTorque,
        source,
    })?;
    let state = MotionState::at_rest(q.to_vec());
    let names = RowNames::new(model, rows);
    // One pose for every load tried: each muscle's moment arms once.
    let mut moment_arms = MomentArmCache::new(model);
    let mut activity_at = |torque: f64| -> Result<Option<f64>, SimError> {
        let load = geometry.load_for_torque(torque);
        let eq = equilibrium_kept(model, &state, &load, rows, &names, &mut moment_arms)?;
        // The subject's maximum is the model's strength: no floors.
        let problem = eq.problem(strengths_n, &[]);
        match recruiter.solve(&problem) {
            Ok(sol) => Ok(Some(sol.activities.iter().cloned().fold(0.0, f64::max))),
            Err(crate::recruitment::RecruitmentError::Unbalanceable { .. }) => Ok(None),
            Err(source) => Err(SimError::Recruitment {
                t_s: 0.0,
                run: SolveFor::MaximumTorque,
                source,
            }),
        }
    };
    let held = activity_at(0.0)?;
    let Some(s0) = held.filter(|&a| a <= 1.0) else {
        return Err(SimError::CannotHoldOwnWeight {
            model: model.name.clone(),
        });
    };
    match largest_within(s0, activity_at)? {
        None => Err(SimError::UnboundedMaxTorque),
        Some(t) if t < MIN_TORQUE_N_M => Err(SimError::NoTorqueHeld {
            model: model.name.clone(),
            min_n_m: MIN_TORQUE_N_M,
        }),
        Some(t) => Ok(t),
    }
}

/// Torques above this (N m) count as no maximum at all.
const MAX_TORQUE_N_M: f64 = 1e7;

/// Below this (N m) the bracket's precision is absolute: a maximum of zero
/// (a model that holds its own weight but no load) ends the search there
/// instead of halving the bracket towards 0 for ever.
const MIN_TORQUE_N_M: f64 = 1e-6;

/// After this many evaluations that did not halve the bracket, one bisects.
const STALLED_TRIES: usize = 3;

/// The largest `t >= 0` with `s(t) <= 1`, for a convex `s` with
/// `s(0) = s0 <= 1` (`None` from `s`: no solution there, counted as above
/// 1), to `REL_TOL`: the largest point found at or below 1, within `REL_TOL`
/// of the smallest found above it (or below `MIN_TORQUE_N_M` when that is
/// smaller). `None` when the largest held point is `MAX_TORQUE_N_M` or more.
///
/// The bracket `[lo, hi]` shrinks by two lines that convexity puts on the
/// right side of the root: the chord from `lo` to `hi` lies above `s`, so
/// where it crosses 1 `s` is at most 1 (a new `lo`); the line through the
/// last two points below lies under `s` beyond them, so where it crosses 1
/// `s` is at least 1 (a new `hi`, also what finds the first `hi`). On a
/// piecewise-linear `s` both are exact once their points share the last
/// piece. Every point is classified by its value, not by the line that
/// proposed it, so a value that breaks convexity by rounding costs steps,
/// never the bracket; a proposal too close to an end is moved inside, and
/// after `STALLED_TRIES` evaluations without halving the bracket one is a
/// bisection, so the search is never slower than bisection by more than a
/// constant factor.
fn largest_within<E>(
    s0: f64,
    mut s: impl FnMut(f64) -> Result<Option<f64>, E>,
) -> Result<Option<f64>, E> {
    // The last two points at or below 1 (`below.0` the lower t), the
    // smallest above (its value, when finite).
    let mut below: (Option<(f64, f64)>, (f64, f64)) = (None, (0.0, s0));
    let mut above: Option<(f64, Option<f64>)> = None;
    let mut t = 10.0;
    let (mut mark, mut tries) = (f64::INFINITY, 0);
    loop {
        let last_below = match s(t)? {
            Some(v) if v <= 1.0 => {
                below = (Some(below.1), (t, v));
                true
            }
            v => {
                above = Some((t, v));
                false
            }
        };
        let (lo, s_lo) = below.1;
        // Where the line through the last two points below crosses 1.
        let extrapolated = below.0.and_then(|first| crossing(first, below.1));
        let Some((hi, s_hi)) = above else {
            if lo >= MAX_TORQUE_N_M {
                return Ok(None);
            }
            // A line through a point at exactly 1 crosses there: step just
            // past it.
            t = match extrapolated {
                Some(x) => x.max(lo * (1.0 + 0.5 * REL_TOL)),
                None => 2.0 * lo.max(5.0),
            }
            .min(2.0 * MAX_TORQUE_N_M);
            continue;
        };
        let width = hi - lo;
        if width <= REL_TOL * hi || hi <= MIN_TORQUE_N_M {
            // (found, but beyond the largest maximum taken as one)
            return Ok((lo < MAX_TORQUE_N_M).then_some(lo));
        }
        if width <= 0.5 * mark {
            (mark, tries) = (width, 0);
        } else {
            tries += 1;
        }
        let chord = s_hi.and_then(|s_hi| crossing((lo, s_lo), (hi, s_hi)));
        let proposal = if last_below {
            extrapolated.or(chord)
        } else {
            chord.or(extrapolated)
        };
        let margin = 0.5 * REL_TOL * hi;
        t = match proposal {
            Some(x) if tries < STALLED_TRIES && x.is_finite() => x.clamp(lo + margin, hi - margin),
            _ => {
                tries = 0;
                0.5 * (lo + hi)
            }
        };
    }
}

/// Where the line through `a` and `b` (`a.0 != b.0`) takes the value 1,
/// when it rises.
fn crossing(a: (f64, f64), b: (f64, f64)) -> Option<f64> {
    let slope = (b.1 - a.1) / (b.0 - a.0);
    (slope > 0.0 && slope.is_finite()).then(|| b.0 + (1.0 - b.1) / slope)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::convert::Infallible;

    /// The search on `s`, with the number of evaluations.
    fn search(s: impl Fn(f64) -> Option<f64>) -> (Option<f64>, usize) {
        let s0 = s(0.0).expect("feasible at 0");
        let mut count = 0;
        let found = largest_within::<Infallible>(s0, |t| {
            count += 1;
            Ok(s(t))
        })
        .expect("infallible");
        (found, count)
    }

    /// Bisection as the search did before, for the evaluation counts.
    fn bisection_count(s: impl Fn(f64) -> Option<f64>) -> usize {
        let over = |t: f64| s(t).is_none_or(|v| v > 1.0);
        let (mut lo, mut hi, mut count) = (0.0, 10.0, 1);
        while !over(hi) {
            lo = hi;
            hi *= 2.0;
            count += 1;
        }
        while hi - lo > REL_TOL * hi {
            let mid = 0.5 * (lo + hi);
            count += 1;
            if over(mid) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        count
    }

    /// The largest of affine pieces `a + b t`.
    fn pieces(p: &[(f64, f64)]) -> impl Fn(f64) -> Option<f64> + '_ {
        move |t| Some(p.iter().map(|(a, b)| a + b * t).fold(f64::MIN, f64::max))
    }

    /// Convex piecewise-linear cases with their roots (solved by hand):
    /// the result is at or below the root, within REL_TOL of it, found in
    /// fewer evaluations than bisection.
    #[test]
    fn finds_the_root_of_convex_piecewise_linear_functions() {
        let cases: [(&[(f64, f64)], f64); 4] = [
            // One piece: s = 0.2 + t / 50, root 40.
            (&[(0.2, 0.02)], 40.0),
            // Falling then rising (gravity helps first): root where
            // -0.4 + t / 100 = 1, t = 140.
            (&[(0.5, -0.01), (-0.4, 0.01)], 140.0),
            // Three rising pieces, the last steep: 0.1 + t/200 up to 60,
            // then -0.5 + t/60; root 90.
            (&[(0.1, 0.005), (-0.5, 1.0 / 60.0), (-10.0, 0.1)], 90.0),
            // A large torque: root 2.5e4.
            (&[(0.3, 0.7 / 2.5e4)], 2.5e4),
        ];
        for (p, root) in cases {
            let (found, count) = search(pieces(p));
            let found = found.expect("a maximum");
            assert!(found <= root * (1.0 + 1e-12), "{found} above {root}");
            assert!((root - found) / root <= REL_TOL, "{found} vs {root}");
            let bisection = bisection_count(pieces(p));
            assert!(
                count <= 12 && count < bisection / 2,
                "{count} evaluations (bisection {bisection}) for root {root}"
            );
        }
    }

    /// Where the problem has no solution (`None`) the search still brackets
    /// the last feasible point.
    #[test]
    fn infeasible_torques_count_as_above() {
        // s = 0.1 + t / 1000, but no solution above t = 75.
        let s = |t: f64| (t <= 75.0).then_some(0.1 + t / 1000.0);
        let (found, _) = search(s);
        let found = found.expect("a maximum");
        assert!(found <= 75.0 && (75.0 - found) / 75.0 <= REL_TOL, "{found}");
    }

    /// A value that breaks convexity (rounding, a non-convex criterion)
    /// costs steps but never the bracket: the answer is a point held, within
    /// REL_TOL of one not held.
    #[test]
    fn a_wavy_function_keeps_the_bracket() {
        let s = |t: f64| Some(t / 100.0 + 0.05 * (t / 3.0).sin());
        let (found, count) = search(s);
        let found = found.expect("a maximum");
        assert!(s(found).unwrap() <= 1.0);
        let above = found * (1.0 + 2.0 * REL_TOL);
        assert!(
            s(above).unwrap() > 1.0,
            "{found}: {} at {above}",
            s(above).unwrap()
        );
        assert!(count < 200, "{count}");
    }

    /// A maximum of zero (held at 0, nothing held beyond) ends the search
    /// at the absolute floor, and a maximum beyond MAX_TORQUE_N_M counts as
    /// none.
    #[test]
    fn a_zero_or_huge_maximum_ends_the_search() {
        let (found, count) = search(|t| (t == 0.0).then_some(0.5));
        assert!(found.is_some_and(|t| t < MIN_TORQUE_N_M), "{found:?}");
        assert!(count < 60, "{count}");
        let (found, count) = search(|t| Some(t / 1.5e7));
        assert_eq!(found, None);
        assert!(count < 60, "{count}");
    }

    /// A function that never exceeds 1 has no maximum.
    #[test]
    fn a_function_held_everywhere_has_no_maximum() {
        let (found, count) = search(|t| Some(0.5 + 1e-9 * t.min(1e7) / 1e7));
        assert_eq!(found, None);
        assert!(count < 40, "{count}");
        let (found, _) = search(|_| Some(0.5));
        assert_eq!(found, None);
    }
}
