//! The subject's maximum torque at a pose: the largest external torque the
//! unfatigued model holds with every activity <= 1.
//!
//! Under the min/max criterion the largest activity s(T) is a convex,
//! piecewise-linear function of the external torque T (the value of a
//! parametric LP), so bisection on s(T) = 1 finds the maximum reliably; it is
//! called once per pose at set-up, so ~40 solves are cheap.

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
    let over = |a: Option<f64>| a.is_none_or(|a| a > 1.0);
    if over(activity_at(0.0)?) {
        return Err(SimError::CannotHoldOwnWeight {
            model: model.name.clone(),
        });
    }
    let mut lo = 0.0;
    let mut hi = 10.0;
    while !over(activity_at(hi)?) {
        lo = hi;
        hi *= 2.0;
        if hi > 1e7 {
            return Err(SimError::UnboundedMaxTorque);
        }
    }
    while hi - lo > REL_TOL * hi {
        let mid = 0.5 * (lo + hi);
        if over(activity_at(mid)?) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(lo)
}
