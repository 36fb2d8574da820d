//! Number and function checks shared by the validation stages.

use super::raw::RawKnots;
use crate::model::types::{CubicSpline, ScalarFunction, SplineEnds};
use glam::DVec3;

pub(super) fn finite3(v: [f64; 3]) -> Option<DVec3> {
    v.iter()
        .all(|x| x.is_finite())
        .then(|| DVec3::from_array(v))
}

/// `v` scaled to unit length; a vector already of unit length (as written
/// by [`crate::model::model_to_toml`]) is kept bit for bit so files round-trip.
pub(super) fn unit(v: DVec3) -> DVec3 {
    if (v.length() - 1.0).abs() < 1e-14 {
        v
    } else {
        v.normalize()
    }
}

/// A function from the mutually exclusive `polynomial`, `spline` and
/// `piecewise_linear` keys.
pub(super) fn function_from(
    polynomial: &Option<Vec<f64>>,
    spline: &Option<RawKnots>,
    piecewise: &Option<RawKnots>,
) -> Result<ScalarFunction, String> {
    match (polynomial, spline, piecewise) {
        (Some(c), None, None) => {
            let f = ScalarFunction::Polynomial(c.clone());
            if f.is_valid() {
                Ok(f)
            } else {
                Err("polynomial needs at least one finite coefficient".into())
            }
        }
        (None, Some(k), None) => {
            let ends = match k.ends.as_deref() {
                None | Some("natural") => SplineEnds::Natural,
                Some("fmm") => SplineEnds::Fmm,
                Some(other) => {
                    return Err(format!("unknown spline ends '{other}' (natural or fmm)"))
                }
            };
            CubicSpline::new(k.x.clone(), k.y.clone(), ends)
                .map(ScalarFunction::Spline)
                .map_err(|e| format!("spline: {e}"))
        }
        (None, None, Some(k)) => {
            if k.ends.is_some() {
                return Err("piecewise_linear takes no `ends`".into());
            }
            let f = ScalarFunction::PiecewiseLinear {
                x: k.x.clone(),
                y: k.y.clone(),
            };
            if f.is_valid() {
                Ok(f)
            } else {
                Err("piecewise_linear needs at least two finite knots, x increasing".into())
            }
        }
        (None, None, None) => Err("give one of polynomial, spline or piecewise_linear".into()),
        _ => Err("give only one of polynomial, spline or piecewise_linear".into()),
    }
}
