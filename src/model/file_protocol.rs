//! The model file's view keys (`up`, `anterior`) and its
//! `[default_protocol]` table: reading, validating, and the rules that give
//! imported models an up and a front direction.

use super::error::ModelError;
use super::file::{finite3, Ctx, RawModel};
use super::types::{Coordinate, DefaultProtocol, Node, ResistSide};
use glam::DVec3;
use serde::Deserialize;

/// `[default_protocol]` as written in the file.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawDefaultProtocol {
    pub coordinate: String,
    pub node: String,
    pub resist: ResistSide,
    pub angle_deg: f64,
    #[serde(default = "default_load_percent")]
    pub load_percent: f64,
    #[serde(default)]
    pub supported: Vec<String>,
    pub duration_s: f64,
    #[serde(default)]
    pub trial: Option<String>,
}

/// Load of a default protocol that names none (percent): the study's.
fn default_load_percent() -> f64 {
    50.0
}

/// Up (against gravity) of a model whose gravity is `gravity`; `fallback`
/// where gravity is zero or not finite.
pub fn up_from_gravity(gravity: DVec3, fallback: DVec3) -> DVec3 {
    (-gravity).try_normalize().unwrap_or(fallback)
}

/// A front direction at right angles to `up`: `hint` with its component
/// along `up` taken out, else the first world axis (X, then Y) that is not
/// along `up`.
pub fn anterior_for(up: DVec3, hint: Option<DVec3>) -> DVec3 {
    let flat = |v: DVec3| (v - v.dot(up) * up).try_normalize();
    hint.and_then(flat)
        .filter(|v| v.is_finite())
        .or_else(|| [DVec3::X, DVec3::Y, DVec3::Z].into_iter().find_map(flat))
        .unwrap_or(DVec3::X)
}

/// A unit vector from a file's `key`, refused where not finite or zero.
fn unit_key(value: &toml::Spanned<[f64; 3]>, ctx: &Ctx, key: &str) -> Result<DVec3, ModelError> {
    finite3(*value.get_ref())
        .and_then(DVec3::try_normalize)
        .ok_or_else(|| {
            ctx.err(
                &value.span(),
                key.into(),
                "needs three finite numbers, not all zero",
            )
        })
}

/// `up` (default +Y) and `anterior` (default +X), both unit vectors at
/// right angles to each other.
pub(super) fn validate_up(raw: &RawModel, ctx: &Ctx) -> Result<(DVec3, DVec3), ModelError> {
    let up = match &raw.up {
        Some(v) => super::file::unit(unit_key(v, ctx, "up")?),
        None => DVec3::Y,
    };
    let anterior = match &raw.anterior {
        Some(v) => {
            let a = unit_key(v, ctx, "anterior")?;
            if a.dot(up).abs() > 1e-6 {
                return Err(ctx.err(
                    &v.span(),
                    "anterior".into(),
                    format!(
                        "must be at right angles to up {:?} (their dot product is {:.6})",
                        up.to_array(),
                        a.dot(up)
                    ),
                ));
            }
            super::file::unit(a)
        }
        None => anterior_for(up, None),
    };
    Ok((up, anterior))
}

/// `[default_protocol]`: every name must be the model's, numbers in range.
pub(super) fn validate_default_protocol(
    raw: &RawModel,
    ctx: &Ctx,
    coordinates: &[Coordinate],
    nodes: &[Node],
) -> Result<Option<DefaultProtocol>, ModelError> {
    let Some(spanned) = &raw.default_protocol else {
        return Ok(None);
    };
    let span = spanned.span();
    let p = spanned.get_ref();
    let err =
        |field: &str, message: String| ctx.err(&span, format!("default_protocol.{field}"), message);
    let coordinate_names = || {
        coordinates
            .iter()
            .map(|c| c.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    if !coordinates.iter().any(|c| c.name == p.coordinate) {
        return Err(err(
            "coordinate",
            format!(
                "the model has no coordinate '{}' (its coordinates: {})",
                p.coordinate,
                coordinate_names()
            ),
        ));
    }
    for name in p.node.split('+').map(str::trim) {
        if !nodes.iter().any(|n| n.name == name) {
            return Err(err(
                "node",
                format!("the model has no node '{name}' (several are joined by '+')"),
            ));
        }
    }
    for name in &p.supported {
        if !coordinates.iter().any(|c| c.name == *name) {
            return Err(err(
                "supported",
                format!(
                    "the model has no coordinate '{name}' (its coordinates: {})",
                    coordinate_names()
                ),
            ));
        }
        if *name == p.coordinate {
            return Err(err(
                "supported",
                format!("the driven coordinate '{name}' cannot also be supported"),
            ));
        }
    }
    if !p.angle_deg.is_finite() {
        return Err(err("angle_deg", "must be a finite number".into()));
    }
    if !(p.load_percent.is_finite() && p.load_percent > 0.0 && p.load_percent <= 100.0) {
        return Err(err(
            "load_percent",
            format!("{} must lie in (0, 100]", p.load_percent),
        ));
    }
    if !(p.duration_s.is_finite() && p.duration_s > 0.0) {
        return Err(err(
            "duration_s",
            format!("{} must be a positive number of seconds", p.duration_s),
        ));
    }
    if p.trial.as_deref().is_some_and(|t| t.trim().is_empty()) {
        return Err(err("trial", "empty name".into()));
    }
    Ok(Some(DefaultProtocol {
        coordinate: p.coordinate.clone(),
        node: p.node.clone(),
        resist: p.resist,
        angle_deg: p.angle_deg,
        load_percent: p.load_percent,
        supported: p.supported.clone(),
        duration_s: p.duration_s,
        trial: p.trial.clone(),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Up points against gravity; anterior is made perpendicular to it.
    #[test]
    fn up_and_anterior_from_gravity_and_hints() {
        let up = up_from_gravity(DVec3::new(0.0, 0.0, -9.81), DVec3::Y);
        assert_eq!(up, DVec3::Z);
        assert_eq!(up_from_gravity(DVec3::ZERO, DVec3::Y), DVec3::Y);
        assert_eq!(anterior_for(DVec3::Y, None), DVec3::X);
        assert_eq!(anterior_for(DVec3::X, None), DVec3::Y);
        let a = anterior_for(DVec3::Z, Some(DVec3::new(0.1, -1.0, 0.3)));
        assert!(a.dot(DVec3::Z).abs() < 1e-12 && (a.length() - 1.0).abs() < 1e-12);
        assert!(a.y < -0.99);
    }
}
