//! Maximum endurance time (E13) and state of fatigue (E14).

use super::JointClass;

/// Maximum endurance time in seconds of a contraction at `relative_load`
/// (a fraction of the maximum, the activity `Act` of E8) for a muscle of the
/// given joint class (E13). `elbow_c` is the elbow model's subject factor c.
///
/// Returns `+inf` for a load `<= 0` (a relaxed muscle never tires) and NaN for
/// a NaN load. Loads above 1 (overload) give times below the coefficient.
pub fn max_endurance_time_s(joint: JointClass, relative_load: f64, elbow_c: f64) -> f64 {
    if relative_load <= 0.0 {
        return f64::INFINITY;
    }
    let model = joint.endurance_power_model(elbow_c);
    model.coefficient_s * relative_load.powf(-model.exponent)
}

/// The increase of the state of fatigue, in percent, over one step of `dt_s`
/// at a constant `activity` (E14): `100 * dt / MET(activity)`.
///
/// Zero for an activity `<= 0`. E14 is a plain sum of these increments; it is
/// not a stop criterion and may exceed 100 %.
pub fn state_of_fatigue_increment_percent(
    joint: JointClass,
    activity: f64,
    dt_s: f64,
    elbow_c: f64,
) -> f64 {
    increment_percent(activity, dt_s, || {
        max_endurance_time_s(joint, activity, elbow_c)
    })
}

/// `100 * dt / MET` for a positive `activity`, zero otherwise, with the
/// endurance time MET from `endurance_s` (asked only for a positive
/// activity): E14's increment, shared by the public function above and
/// the models' steps, which keep their last MET.
pub(crate) fn increment_percent(
    activity: f64,
    dt_s: f64,
    endurance_s: impl FnOnce() -> f64,
) -> f64 {
    if activity <= 0.0 {
        return 0.0;
    }
    100.0 * dt_s / endurance_s()
}
