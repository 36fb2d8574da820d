//! The kinetic strength factor from a measured maximum force: the factor
//! that multiplies every F0 so that the model's maximum force at the load
//! node (its MVC, [`Simulation::max_force_at`]) equals the force a subject
//! produced. This is how a strength factor is obtained for a subject; a
//! factor fitted on another model (such as the study's 2.34 for biceps
//! subjects) carries over only if that model's muscles were as strong.

use super::config::{MaxTorque, SimConfig};
use super::error::SimError;
use super::simulation::Simulation;
use crate::protocol::ProtocolKind;

/// Relative accuracy of the calibration: ten times that of the maximum
/// torque's bisection (1e-6), which bounds how well a force is known.
const REL_TOL: f64 = 1e-5;
/// Fixed-point iterations allowed (each builds one simulation).
const MAX_ITERATIONS: usize = 30;

/// The model's maximum force at the load node (N) at the protocol's angle
/// (isometric and alternating protocols; the start of a dynamic range),
/// with the configuration's subject.
pub fn mvc_force_n(config: &SimConfig) -> Result<f64, SimError> {
    let angle_deg = match &config.protocol.kind {
        ProtocolKind::Isometric { angle_deg, .. } | ProtocolKind::Alternating { angle_deg, .. } => {
            *angle_deg
        }
        ProtocolKind::Dynamic { from_deg, .. } => *from_deg,
        ProtocolKind::Measured(_) => return Err(SimError::MeasuredProtocolHasNoAngle),
    };
    let mut c = config.clone();
    c.max_torque = MaxTorque::Computed;
    // Only the maximum at that one angle is needed: an isometric set-up of
    // one step there (a dynamic one would tabulate its whole range).
    c.protocol.kind = ProtocolKind::Isometric {
        angle_deg,
        load_percent: 0.0,
    };
    c.protocol.duration_s = c.dt_s;
    Simulation::new(c)?.max_force_at(angle_deg.to_radians())
}

/// The strength factor with which the model's maximum force at the load
/// node equals `measured_force_n`, everything else as in `config`.
///
/// The maximum force grows with the factor as `a k - b` (muscle strength
/// against the limb's own weight), so the update `k <- k F / F(k)` is a
/// contraction that converges in a few iterations to 1e-5 relative.
pub fn calibrate_strength_factor(
    config: &SimConfig,
    measured_force_n: f64,
) -> Result<f64, SimError> {
    if !(measured_force_n.is_finite() && measured_force_n > 0.0) {
        return Err(SimError::MeasuredForceNotPositive {
            force_n: measured_force_n,
        });
    }
    let mut c = config.clone();
    for _ in 0..MAX_ITERATIONS {
        let force = mvc_force_n(&c)?;
        if (force - measured_force_n).abs() <= REL_TOL * measured_force_n {
            return Ok(c.subject.strength_factor);
        }
        if !(force.is_finite() && force > 0.0) {
            return Err(SimError::NoForceAtLoadNode {
                strength_factor: c.subject.strength_factor,
            });
        }
        c.subject.strength_factor *= measured_force_n / force;
    }
    Err(SimError::StrengthFactorUnsettled {
        force_n: measured_force_n,
        iterations: MAX_ITERATIONS,
    })
}
