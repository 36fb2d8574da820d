//! Ordinary least-squares line y = intercept + slope * x (SCIENCE.md 4, step 7).
//!
//! Standard error of the slope: sqrt(SS_res / (n - 2) / S_xx); its two-sided
//! p-value from Student's t with n - 2 degrees of freedom. R^2 = 1 -
//! SS_res / SS_tot (centred; 1 when y is constant and fitted exactly).

use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};

use crate::emg::EmgError;

/// A fitted line with its uncertainty.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LinearFit {
    /// Slope (units of y per unit of x).
    pub slope: f64,
    /// Value at x = 0.
    pub intercept: f64,
    /// Coefficient of determination.
    pub r_squared: f64,
    /// Standard error of the slope.
    pub slope_std_error: f64,
    /// Standard error of the intercept.
    pub intercept_std_error: f64,
    /// Two-sided p-value of the slope against zero.
    pub slope_p_value: f64,
    /// Number of points.
    pub n: usize,
}

/// Fits a line through `(x, y)`; `what` names the data in errors. Needs at
/// least three finite points and x not all equal.
pub fn linear_regression(x: &[f64], y: &[f64], what: &str) -> Result<LinearFit, EmgError> {
    if x.len() != y.len() {
        return Err(EmgError::InvalidParameter {
            name: what.into(),
            message: format!("{} x values but {} y values", x.len(), y.len()),
        });
    }
    let n = x.len();
    if n < 3 {
        return Err(EmgError::TooFewPoints {
            what: format!("regression of {what}"),
            needed: 3,
            got: n,
        });
    }
    if let Some(i) = x
        .iter()
        .zip(y)
        .position(|(a, b)| !(a.is_finite() && b.is_finite()))
    {
        return Err(EmgError::Signal {
            channel: what.into(),
            message: format!(
                "point {} is not finite (x = {}, y = {}): a flat or empty window gives no frequency",
                i + 1,
                x.get(i).copied().unwrap_or(f64::NAN),
                y.get(i).copied().unwrap_or(f64::NAN)
            ),
        });
    }
    let nf = n as f64;
    let mx = x.iter().sum::<f64>() / nf;
    let my = y.iter().sum::<f64>() / nf;
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for (&a, &b) in x.iter().zip(y) {
        let (dx, dy) = (a - mx, b - my);
        sxx += dx * dx;
        sxy += dx * dy;
        syy += dy * dy;
    }
    if sxx.is_nan() || sxx <= 0.0 {
        return Err(EmgError::Signal {
            channel: what.into(),
            message: "all x values are equal; no slope can be fitted".into(),
        });
    }
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let ss_res = (syy - slope * sxy).max(0.0);
    let r_squared = if syy > 0.0 { 1.0 - ss_res / syy } else { 1.0 };
    let s2 = ss_res / (nf - 2.0);
    let slope_std_error = (s2 / sxx).sqrt();
    let intercept_std_error = (s2 * (1.0 / nf + mx * mx / sxx)).sqrt();
    if !(slope.is_finite()
        && intercept.is_finite()
        && r_squared.is_finite()
        && slope_std_error.is_finite()
        && intercept_std_error.is_finite())
    {
        return Err(EmgError::Signal {
            channel: what.into(),
            message: "the values are too large for the fit's sums (they overflow): scale them"
                .into(),
        });
    }
    let slope_p_value = p_value(slope, slope_std_error, nf - 2.0);
    Ok(LinearFit {
        slope,
        intercept,
        r_squared,
        slope_std_error,
        intercept_std_error,
        slope_p_value,
        n,
    })
}

/// Two-sided p-value of `estimate / std_error` under Student's t.
pub fn p_value(estimate: f64, std_error: f64, freedom: f64) -> f64 {
    if std_error == 0.0 {
        return if estimate == 0.0 { 1.0 } else { 0.0 };
    }
    let t = (estimate / std_error).abs();
    if t.is_infinite() {
        return 0.0;
    }
    if t.is_nan() {
        return f64::NAN;
    }
    match StudentsT::new(0.0, 1.0, freedom) {
        Ok(dist) => (2.0 * (1.0 - dist.cdf(t))).clamp(0.0, 1.0),
        Err(_) => f64::NAN,
    }
}
