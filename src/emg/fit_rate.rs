//! Fatigue rate `a` of E9, m(L) = a * L, fitted through the origin from
//! (load in percent, RMS slope in percent per second) pairs (SCIENCE.md 4,
//! step 10).
//!
//! a = sum(L m) / sum(L^2). R^2 follows the convention for a model without
//! intercept (as R's `lm(m ~ 0 + L)` and spreadsheet trend lines through the
//! origin report it): uncentred, 1 - SS_res / sum(m^2). The centred value
//! 1 - SS_res / sum((m - mean m)^2) is given too; it can be negative when a
//! line through the origin fits worse than the mean.
//!
//! The slope m of E9/E10 is a relative growth rate: Act(t + dt) = Act(t) (1 +
//! m/100 dt), so from a recording m = 100 * (RMS slope) / (RMS at the start
//! of the loaded part), i.e. the regression slope over its intercept at the
//! start, in percent per second ([`relative_slope_pct_per_s`]).

use serde::Serialize;

use crate::emg::regression::{p_value, LinearFit};
use crate::emg::EmgError;

/// One trial: its load and its RMS slope.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RatePoint {
    /// Load in percent of maximum.
    pub load_pct: f64,
    /// Relative RMS slope in percent per second.
    pub slope_pct_per_s: f64,
}

/// The fitted rate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RateFit {
    /// a in (percent per second) per percent load.
    pub a: f64,
    /// Uncentred R^2 (the through-origin convention).
    pub r_squared: f64,
    /// Centred R^2 (may be negative).
    pub r_squared_centred: f64,
    /// Standard error of a: sqrt(SS_res / (n - 1) / sum(L^2)).
    pub a_std_error: f64,
    /// Two-sided p-value of a against zero (t with n - 1 degrees of freedom).
    pub a_p_value: f64,
    /// Number of pairs.
    pub n: usize,
}

/// Fits a through the origin; needs two pairs with finite values and a non-zero load.
pub fn fit_rate(points: &[RatePoint]) -> Result<RateFit, EmgError> {
    let n = points.len();
    if n < 2 {
        return Err(EmgError::TooFewPoints {
            what: "fit of the fatigue rate a".into(),
            needed: 2,
            got: n,
        });
    }
    if let Some(p) = points
        .iter()
        .find(|p| !(p.load_pct.is_finite() && p.slope_pct_per_s.is_finite()))
    {
        return Err(EmgError::InvalidParameter {
            name: "load/slope pair".into(),
            message: format!("({}, {}) is not finite", p.load_pct, p.slope_pct_per_s),
        });
    }
    if let Some(p) = points.iter().find(|p| p.load_pct < 0.0) {
        return Err(EmgError::InvalidParameter {
            name: "load".into(),
            message: format!("{} % is negative: loads are percentages of MVC", p.load_pct),
        });
    }
    let sll: f64 = points.iter().map(|p| p.load_pct * p.load_pct).sum();
    if sll <= 0.0 {
        return Err(EmgError::InvalidParameter {
            name: "load".into(),
            message: "every load is zero; a line through the origin is undefined".into(),
        });
    }
    let slm: f64 = points.iter().map(|p| p.load_pct * p.slope_pct_per_s).sum();
    let a = slm / sll;
    let ss_res: f64 = points
        .iter()
        .map(|p| (p.slope_pct_per_s - a * p.load_pct).powi(2))
        .sum();
    let smm: f64 = points.iter().map(|p| p.slope_pct_per_s.powi(2)).sum();
    let mean_m = points.iter().map(|p| p.slope_pct_per_s).sum::<f64>() / n as f64;
    let ss_tot: f64 = points
        .iter()
        .map(|p| (p.slope_pct_per_s - mean_m).powi(2))
        .sum();
    let r_squared = if smm > 0.0 { 1.0 - ss_res / smm } else { 1.0 };
    let r_squared_centred = if ss_tot > 0.0 {
        1.0 - ss_res / ss_tot
    } else {
        f64::NAN
    };
    let freedom = (n - 1) as f64;
    let a_std_error = (ss_res / freedom / sll).sqrt();
    if !(a.is_finite() && a_std_error.is_finite() && r_squared.is_finite()) {
        return Err(EmgError::InvalidParameter {
            name: "load/slope pair".into(),
            message: "the values are too large for the fit's sums (they overflow): scale them"
                .into(),
        });
    }
    Ok(RateFit {
        a,
        r_squared,
        r_squared_centred,
        a_std_error,
        a_p_value: p_value(a, a_std_error, freedom),
        n,
    })
}

/// Relative slope of a regression against time, in percent per second of
/// the fitted value at `t0_s` (the start of the analysed part).
pub fn relative_slope_pct_per_s(fit: &LinearFit, t0_s: f64) -> Result<f64, EmgError> {
    let start = fit.intercept + fit.slope * t0_s;
    if start.is_nan() || start <= 0.0 {
        return Err(EmgError::Signal {
            channel: "RMS regression".into(),
            message: format!("the fitted RMS at the start ({start}) is not positive"),
        });
    }
    Ok(100.0 * fit.slope / start)
}
