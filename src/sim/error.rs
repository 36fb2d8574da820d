use super::history::RunKind;
use crate::fatigue::FatigueError;
use crate::model::ModelError;
use crate::protocol::ProtocolError;
use crate::recruitment::RecruitmentError;
use std::path::PathBuf;

/// Errors of setting up or stepping a simulation.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error(transparent)]
    Protocol(#[from] ProtocolError),
    #[error(transparent)]
    Fatigue(#[from] FatigueError),
    #[error("muscle '{muscle}': {source}")]
    MuscleFatigue {
        muscle: String,
        #[source]
        source: FatigueError,
    },
    #[error("recruitment at t = {t_s:.3} s ({run} run): {source}")]
    Recruitment {
        t_s: f64,
        run: SolveFor,
        #[source]
        source: RecruitmentError,
    },
    #[error("time step must lie in (0, 1] s, got {dt_s}")]
    TimeStep { dt_s: f64 },
    #[error("protocol drives coordinate '{coordinate}', which model '{model}' does not have")]
    DrivenCoordinateMissing { coordinate: String, model: String },
    #[error("protocol loads node '{node}', which model '{model}' does not have")]
    LoadNodeMissing { node: String, model: String },
    #[error("protocol fixes coordinate '{coordinate}', which model '{model}' does not have")]
    FixedCoordinateMissing { coordinate: String, model: String },
    #[error("the rig supports coordinate '{coordinate}', which model '{model}' does not have (its coordinates: {available})")]
    SupportedCoordinateMissing {
        coordinate: String,
        model: String,
        available: String,
    },
    #[error("the driven coordinate '{coordinate}' cannot also be supported by the rig")]
    DrivenCoordinateSupported { coordinate: String },
    #[error("{duration_s} s in steps of {dt_s} s is {steps:.0} steps, more than the {max} a run may hold: use a larger time step or a shorter duration")]
    TooManySteps {
        duration_s: f64,
        dt_s: f64,
        steps: f64,
        max: usize,
    },
    #[error("maximum torque must be positive, got {torque_n_m} N m")]
    MaxTorqueNotPositive { torque_n_m: f64 },
    #[error("the load node has no lever arm about the driven coordinate")]
    NoLeverArm,
    #[error("the protocol names no load node")]
    NoLoadNode,
    #[error("node '{node}' lies on the axis of coordinate '{coordinate}': a force there makes no torque")]
    NodeOnAxis { node: String, coordinate: String },
    #[error("model '{model}' cannot hold its own weight at this pose with activities <= 1")]
    CannotHoldOwnWeight { model: String },
    #[error("maximum torque is unbounded: check muscle strengths")]
    UnboundedMaxTorque,
    #[error("model '{model}' holds no external torque against this load at this pose with activities <= 1 (its maximum is below {min_n_m} N m)")]
    NoTorqueHeld { model: String, min_n_m: f64 },
    #[error("a measured protocol has no angle to take the maximum force at")]
    MeasuredProtocolHasNoAngle,
    #[error("a measured maximum force must be positive, got {force_n} N")]
    MeasuredForceNotPositive { force_n: f64 },
    #[error("the model holds no force at the load node with strength factor {strength_factor}")]
    NoForceAtLoadNode { strength_factor: f64 },
    #[error("the strength factor for {force_n} N did not settle in {iterations} iterations")]
    StrengthFactorUnsettled { force_n: f64, iterations: usize },
    #[error("no muscle of region {region} carries the load")]
    NoRegionCarriesLoad { region: String },
    #[error("no muscle named {prefix}* carries the load")]
    NoMuscleCarriesLoad { prefix: String },
    /// A step left nothing to read: a broken invariant, not bad input.
    #[error("no step recorded")]
    NoStepRecorded,
    /// A step found no equilibrium to analyse: a broken invariant.
    #[error("no equilibrium for the step")]
    NoEquilibrium,
    // The io::Error is the source, not part of the message (said once in a chain).
    #[error("{}: cannot write", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

/// Which solve a recruitment error comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolveFor {
    /// A step of the fatigued or the control run.
    Run(RunKind),
    /// Building a run's recruiter before the first step.
    SetUp,
    /// The search for the maximum external torque.
    MaximumTorque,
}

impl std::fmt::Display for SolveFor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            SolveFor::Run(RunKind::Fatigued) => "fatigued",
            SolveFor::Run(RunKind::Control) => "control",
            SolveFor::SetUp => "set-up",
            SolveFor::MaximumTorque => "maximum-torque",
        })
    }
}
