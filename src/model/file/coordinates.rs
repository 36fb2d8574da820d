//! Validation of the coordinates of a model file: units, ranges and
//! couplings, once the joints have said which segment uses each.

use super::context::{At, Ctx};
use super::raw::{RawCoordinate, RawCoupling, RawModel};
use super::values::function_from;
use crate::model::error::ModelError;
use crate::model::types::*;
use std::collections::HashMap;

/// `coord_segment`: the segment whose joint uses each coordinate (file
/// order), from the segments' validation.
pub(super) fn validate_coordinates(
    raw: &RawModel,
    ctx: &Ctx,
    coord_segment: &[Option<usize>],
) -> Result<Vec<Coordinate>, ModelError> {
    let ids: HashMap<&str, usize> = raw
        .coordinates
        .iter()
        .enumerate()
        .map(|(i, c)| (c.get_ref().name.as_str(), i))
        .collect();
    let mut coordinates = Vec::with_capacity(raw.coordinates.len());
    for (i, c) in raw.coordinates.iter().enumerate() {
        let at = ctx.at(c.span(), format!("coordinate '{}'", c.get_ref().name));
        let c = c.get_ref();
        let segment = coord_segment[i].ok_or_else(|| at.err("not used by any joint"))?;
        let (default_rad, range_rad) = default_and_range(c, &at)?;
        let coupling = match &c.coupling {
            None => None,
            Some(k) => Some(coupling_of(raw, &ids, i, k, &at)?),
        };
        coordinates.push(Coordinate {
            name: c.name.clone(),
            kind: c.kind,
            default_rad,
            range_rad,
            locked: c.locked,
            coupling,
            segment,
        });
    }
    Ok(coordinates)
}

/// Default and range in SI units (radians or metres) from the keys of the
/// coordinate's kind (degrees or metres in the file).
fn default_and_range(c: &RawCoordinate, at: &At) -> Result<(f64, Option<(f64, f64)>), ModelError> {
    let (default, range, unit) = match c.kind {
        CoordinateKind::Rotational => {
            if c.default_m.is_some() || c.range_m.is_some() {
                return Err(at.err(
                    "default_m and range_m are for translational coordinates; use default_deg and range_deg",
                ));
            }
            (c.default_deg.unwrap_or(0.0), c.range_deg, "deg")
        }
        CoordinateKind::Translational => {
            if c.default_deg.is_some() || c.range_deg.is_some() {
                return Err(
                    at.err("a translational coordinate takes default_m and range_m (metres)")
                );
            }
            (c.default_m.unwrap_or(0.0), c.range_m, "m")
        }
    };
    if !default.is_finite() {
        return Err(at.err(format!("default_{unit} must be finite")));
    }
    let to_si = |v: f64| match c.kind {
        CoordinateKind::Rotational => v.to_radians(),
        CoordinateKind::Translational => v,
    };
    let range_si = match range {
        None => None,
        Some([lo, hi]) => {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(at.err(format!(
                    "range_{unit} must be two finite values, lower first"
                )));
            }
            if default < lo || default > hi {
                return Err(at.err(format!(
                    "default_{unit} {default} lies outside range_{unit} [{lo}, {hi}]"
                )));
            }
            Some((to_si(lo), to_si(hi)))
        }
    };
    Ok((to_si(default), range_si))
}

/// The coupling of coordinate `i` to its driver: a known, uncoupled other
/// coordinate, through one function.
fn coupling_of(
    raw: &RawModel,
    ids: &HashMap<&str, usize>,
    i: usize,
    k: &RawCoupling,
    at: &At,
) -> Result<Coupling, ModelError> {
    let driver = *ids
        .get(k.driver.as_str())
        .ok_or_else(|| at.err(format!("unknown coupling driver '{}'", k.driver)))?;
    if driver == i {
        return Err(at.err("a coordinate cannot drive itself"));
    }
    if raw.coordinates[driver].get_ref().coupling.is_some() {
        return Err(at.err(format!("coupling driver '{}' is itself coupled", k.driver)));
    }
    let function = function_from(&k.polynomial, &k.spline, &k.piecewise_linear)
        .map_err(|m| at.err(format!("coupling: {m}")))?;
    Ok(Coupling {
        driver,
        function,
        mode: k.mode.unwrap_or(raw.coupling_mode),
    })
}
