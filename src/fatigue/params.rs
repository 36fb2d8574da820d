//! Shared pieces of the models' parameter handling: the `KEY=VALUE,...` list
//! of the command line, number parsing and range checks.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::FatigueError;

/// Which strength the activity of the state of fatigue (E14) is relative to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SofReference {
    /// `Act = force / F_cem(t)`, the recruitment's activity (E8); the study's choice.
    #[default]
    CurrentStrength,
    /// `force / F_max`, the relative load of the endurance-time literature.
    MaxStrength,
}

impl fmt::Display for SofReference {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            SofReference::CurrentStrength => "current",
            SofReference::MaxStrength => "max",
        })
    }
}

impl FromStr for SofReference {
    type Err = FatigueError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim() {
            "current" | "current_strength" | "current-strength" => {
                Ok(SofReference::CurrentStrength)
            }
            "max" | "max_strength" | "max-strength" => Ok(SofReference::MaxStrength),
            _ => Err(FatigueError::UnknownSofReference(s.to_string())),
        }
    }
}

/// Splits `"F=0.00912, R=0.00094,r=15"` into trimmed `(key, value)` pairs.
/// An empty string gives no pairs; an item without `=` or with an empty key
/// is an error naming the item.
pub fn parse_param_list(text: &str) -> Result<Vec<(String, String)>, FatigueError> {
    text.split(',')
        .map(str::trim)
        .filter(|item| !item.is_empty())
        .map(|item| match item.split_once('=') {
            Some((key, value)) if !key.trim().is_empty() => {
                Ok((key.trim().to_string(), value.trim().to_string()))
            }
            _ => Err(FatigueError::MalformedParam(item.to_string())),
        })
        .collect()
}

/// Parses a parameter value as a number.
pub(crate) fn parse_number(
    model: &'static str,
    key: &str,
    value: &str,
) -> Result<f64, FatigueError> {
    value
        .trim()
        .parse::<f64>()
        .map_err(|_| FatigueError::ParamNotANumber {
            model,
            key: key.to_string(),
            value: value.to_string(),
        })
}

/// Checks `value` is finite and `>= 0`.
pub(crate) fn check_non_negative(
    model: &'static str,
    key: &'static str,
    value: f64,
) -> Result<(), FatigueError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(FatigueError::ParamOutOfRange {
            model,
            key,
            value,
            requirement: "finite and >= 0",
        })
    }
}

/// Checks `value` is finite and `> 0`.
pub(crate) fn check_positive(
    model: &'static str,
    key: &'static str,
    value: f64,
) -> Result<(), FatigueError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(FatigueError::ParamOutOfRange {
            model,
            key,
            value,
            requirement: "finite and > 0",
        })
    }
}

/// Checks `value` lies in `[0, 1]`.
pub(crate) fn check_unit_interval(
    model: &'static str,
    key: &'static str,
    value: f64,
) -> Result<(), FatigueError> {
    if (0.0..=1.0).contains(&value) {
        Ok(())
    } else {
        Err(FatigueError::ParamOutOfRange {
            model,
            key,
            value,
            requirement: "in [0, 1]",
        })
    }
}

/// Sets one parameter of a parameter set on a copy, checks the whole set
/// and keeps the copy only if it passes: a refused value changes nothing.
/// The `set_param` of every fatigue model's parameters.
pub(crate) fn set_checked<T: Clone>(
    params: &mut T,
    assign: impl FnOnce(&mut T) -> Result<(), FatigueError>,
    validate: impl FnOnce(&T) -> Result<(), FatigueError>,
) -> Result<(), FatigueError> {
    let mut next = params.clone();
    assign(&mut next)?;
    validate(&next)?;
    *params = next;
    Ok(())
}
