use super::error::ProtocolError;
use super::measured::MeasuredBoundary;
use serde::{Deserialize, Serialize};

/// Largest angle (deg, either sign) a protocol may prescribe: more than a
/// full turn is a typing error, and a huge range would make the maximum-torque
/// table (one pose every few degrees) endless.
pub const MAX_ABS_ANGLE_DEG: f64 = 360.0;

/// Which muscle group holds the load: the external load pushes the joint
/// the other way.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ResistDirection {
    /// Flexors hold (e.g. a weight in the hand, biceps trials).
    #[default]
    Flexion,
    /// Extensors hold (e.g. pushing down on a pad, triceps and back trials).
    Extension,
}

/// In which movement phase a dynamic protocol applies its load.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LoadedPhase {
    /// Load throughout (a dumbbell).
    #[default]
    Both,
    /// Only while the coordinate increases.
    Flexion,
    /// Only while the coordinate decreases.
    Extension,
}

/// The kinds of protocol of SCIENCE.md section 5.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "lowercase")]
pub enum ProtocolKind {
    /// Hold `load_percent` of the maximum torque at `angle_deg`.
    Isometric { angle_deg: f64, load_percent: f64 },
    /// Cycle through `loads_percent`, each held for `phase_s`, at `angle_deg`.
    Alternating {
        angle_deg: f64,
        loads_percent: Vec<f64>,
        phase_s: f64,
    },
    /// Move between `from_deg` and `to_deg` at constant `velocity_deg_s`,
    /// starting at `from_deg`; `load_percent` during the loaded phase and
    /// `unloaded_torque_n_m` (an absolute resistance) during the other.
    Dynamic {
        from_deg: f64,
        to_deg: f64,
        velocity_deg_s: f64,
        load_percent: f64,
        loaded_phase: LoadedPhase,
        unloaded_torque_n_m: f64,
    },
    /// Measured angles and force from a file.
    Measured(MeasuredBoundary),
}

/// A protocol: what is driven, how it is loaded, for how long.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Protocol {
    pub kind: ProtocolKind,
    pub duration_s: f64,
    /// Coordinate the protocol drives (e.g. `elbow_flexion`).
    pub coordinate: String,
    /// Node where the external force acts (e.g. `hand_load`), or several
    /// joined by `+` that share it equally (e.g. the trunk rig's pad on both
    /// scapulae, `scapula_pad_r+scapula_pad_l`; see [`TrunkPad`]).
    pub node: String,
    pub resist: ResistDirection,
    /// Fixed values (degrees) of other coordinates during the protocol.
    pub fixed_deg: Vec<(String, f64)>,
    /// Coordinates the test rig supports (e.g. the upper arm resting on a
    /// pad): their moments are reactions of the rig, not balanced by muscles.
    #[serde(default)]
    pub supported: Vec<String>,
}

/// Where the trunk rig's pad presses: the study shows the input force on
/// the thorax (the default, `force_pad` over the T4 spinous process); on the
/// scapulae it is shared equally by `scapula_pad_r` and `scapula_pad_l`, the
/// middle of each scapula's posterior surface, so the muscles that hold the
/// scapulae back on the thorax (trapezius, rhomboids) carry it directly.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TrunkPad {
    #[default]
    Thorax,
    Scapulae,
}

impl TrunkPad {
    /// Every pad, for menus.
    pub const ALL: [TrunkPad; 2] = [TrunkPad::Thorax, TrunkPad::Scapulae];

    /// The protocol's `node` for this pad on the built-in trunk.
    pub fn node(self) -> &'static str {
        match self {
            TrunkPad::Thorax => "force_pad",
            TrunkPad::Scapulae => "scapula_pad_r+scapula_pad_l",
        }
    }

    /// The pad a protocol's `node` names, if it is one of them.
    pub fn of_node(node: &str) -> Option<TrunkPad> {
        Self::ALL.into_iter().find(|p| p.node() == node)
    }

    /// Its name on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            TrunkPad::Thorax => "thorax",
            TrunkPad::Scapulae => "scapulae",
        }
    }
}

impl std::str::FromStr for TrunkPad {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| format!("unknown pad '{s}' (thorax or scapulae)"))
    }
}

/// One driven coordinate at time t (radians and derivatives).
#[derive(Debug, Clone, PartialEq)]
pub struct DrivenCoordinate {
    pub name: String,
    pub q_rad: f64,
    pub qd_rad_s: f64,
    pub qdd_rad_s2: f64,
}

/// How hard the load is at time t.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LoadDemand {
    /// Percentage of the subject's maximum torque at the current pose.
    PercentOfMax(f64),
    /// An absolute external torque about the driven coordinate (N m).
    Torque(f64),
    /// A measured force magnitude at the node (N).
    Force(f64),
}

/// What the protocol prescribes at time t.
#[derive(Debug, Clone, PartialEq)]
pub struct ProtocolSample {
    pub t_s: f64,
    pub driven: Vec<DrivenCoordinate>,
    pub load: LoadDemand,
}

/// The coordinates the elbow rig supports (the upper arm rests on it): the
/// elbow protocols name them, and a model without a shoulder simply has
/// nothing there to support. Any other supported coordinate must exist.
pub const ELBOW_RIG_SUPPORTS: [&str; 3] = [
    "shoulder_flexion",
    "shoulder_abduction",
    "shoulder_rotation",
];

impl Protocol {
    /// The extent of every coordinate this protocol prescribes, as
    /// `(coordinate, lowest, highest)` in the model's units (radians, or
    /// metres for a translational coordinate of a measured file): the
    /// driven coordinate (its angle, or the dynamic range), the fixed
    /// coordinates, and every column of a measured boundary. A model
    /// compares these with its coordinates' ranges
    /// ([`crate::model::Model::extent_notes`]).
    pub fn coordinate_extents(&self) -> Vec<(String, f64, f64)> {
        let mut out = Vec::new();
        match &self.kind {
            ProtocolKind::Isometric { angle_deg, .. }
            | ProtocolKind::Alternating { angle_deg, .. } => {
                let a = angle_deg.to_radians();
                out.push((self.coordinate.clone(), a, a));
            }
            ProtocolKind::Dynamic {
                from_deg, to_deg, ..
            } => out.push((
                self.coordinate.clone(),
                from_deg.min(*to_deg).to_radians(),
                from_deg.max(*to_deg).to_radians(),
            )),
            ProtocolKind::Measured(m) => {
                for (name, series) in m.coordinates.iter().zip(&m.angles_rad) {
                    let lo = series.iter().copied().fold(f64::INFINITY, f64::min);
                    let hi = series.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    if lo.is_finite() && hi.is_finite() {
                        out.push((name.clone(), lo, hi));
                    }
                }
            }
        }
        out.extend(self.fixed_deg.iter().map(|(name, deg)| {
            let a = deg.to_radians();
            (name.clone(), a, a)
        }));
        out
    }

    /// Angular velocity of the dynamic trunk protocol (deg/s). The study gives
    /// none; 10 deg/s takes 2 s for each 20 deg phase (a 4 s cycle), the slow,
    /// paced rhythm of a trunk endurance exercise, and keeps the inertial part of
    /// the load below 1 % of the gravitational one.
    pub const TRUNK_DYNAMIC_VELOCITY_DEG_S: f64 = 10.0;

    /// Duration of the trunk trials the validation runs (s). The study gives
    /// none; 120 s is about the trunk endurance time of E13 at these loads
    /// (22.69 f^-2.27: 139, 109 and 88 s at 45, 50 and 55 %) and 30 cycles of
    /// the dynamic protocol.
    pub const TRUNK_TRIAL_DURATION_S: f64 = 120.0;

    /// The study's elbow protocols: 90 deg flexion, force at `hand_load`,
    /// the upper arm hanging and supported by the rig (the shoulder's
    /// moments are taken by the support, as on an arm-curl bench or a
    /// dynamometer), so the load tires the elbow muscles, not the shoulder.
    pub fn elbow_isometric(load_percent: f64, duration_s: f64) -> Protocol {
        Protocol {
            kind: ProtocolKind::Isometric {
                angle_deg: 90.0,
                load_percent,
            },
            duration_s,
            coordinate: "elbow_flexion".into(),
            node: "hand_load".into(),
            resist: ResistDirection::Flexion,
            fixed_deg: vec![],
            supported: ELBOW_RIG_SUPPORTS.map(String::from).to_vec(),
        }
    }

    /// 60, 30, 50, 40 % for 20 s each, repeated.
    pub fn elbow_alternating(duration_s: f64) -> Protocol {
        Protocol {
            kind: ProtocolKind::Alternating {
                angle_deg: 90.0,
                loads_percent: vec![60.0, 30.0, 50.0, 40.0],
                phase_s: 20.0,
            },
            ..Protocol::elbow_isometric(0.0, duration_s)
        }
    }

    /// Flexion-extension between 35 and 145 deg at 60 deg/s, loaded during
    /// the flexion (the biceps' concentric lift); the return is unloaded.
    /// For triceps trials set `loaded_phase` to `Extension`.
    pub fn elbow_dynamic(load_percent: f64, duration_s: f64) -> Protocol {
        Protocol {
            kind: ProtocolKind::Dynamic {
                from_deg: 35.0,
                to_deg: 145.0,
                velocity_deg_s: 60.0,
                load_percent,
                loaded_phase: LoadedPhase::Flexion,
                unloaded_torque_n_m: 0.0,
            },
            ..Protocol::elbow_isometric(0.0, duration_s)
        }
    }

    /// The study's trunk isometric protocol on the built-in trunk model: hold
    /// `load_percent` (the study: 45, 50, 55 %) of the maximum extension
    /// torque at 12.5 deg trunk flexion. The rig fixes pelvis and legs and
    /// rotates about L4/L5 (the axis of `trunk_flexion` in the trunk model);
    /// its pad pushes the back forward at `force_pad` (T4, at the level of the
    /// scapulae), so the back extensors hold the load. The study gives no
    /// duration; [`Protocol::TRUNK_TRIAL_DURATION_S`] is the one the validation uses.
    pub fn trunk_isometric(load_percent: f64, duration_s: f64) -> Protocol {
        Protocol {
            kind: ProtocolKind::Isometric {
                angle_deg: 12.5,
                load_percent,
            },
            duration_s,
            coordinate: "trunk_flexion".into(),
            node: "force_pad".into(),
            resist: ResistDirection::Extension,
            fixed_deg: vec![],
            supported: vec![],
        }
    }

    /// The study's trunk dynamic protocol: flexion-extension between 5 and
    /// 25 deg at [`Protocol::TRUNK_DYNAMIC_VELOCITY_DEG_S`], starting flexed by 5 deg;
    /// `load_percent` (the study: 30, 35, 40 %) of the maximum extension
    /// torque resists the extension (the back extensors' concentric phase),
    /// the pad follows the flexion with 1 N m.
    pub fn trunk_dynamic(load_percent: f64, duration_s: f64) -> Protocol {
        Protocol {
            kind: ProtocolKind::Dynamic {
                from_deg: 5.0,
                to_deg: 25.0,
                velocity_deg_s: Protocol::TRUNK_DYNAMIC_VELOCITY_DEG_S,
                load_percent,
                loaded_phase: LoadedPhase::Extension,
                unloaded_torque_n_m: 1.0,
            },
            ..Protocol::trunk_isometric(0.0, duration_s)
        }
    }

    /// Checks every parameter; a protocol that passes cannot produce NaN.
    /// The nodes `node` names (several are joined by `+`).
    pub fn load_node_names(&self) -> impl Iterator<Item = &str> {
        self.node.split('+').map(str::trim)
    }

    pub fn validate(&self) -> Result<(), ProtocolError> {
        let bad =
            |name: &'static str, message: String| Err(ProtocolError::Parameter { name, message });
        let names: Vec<&str> = self.load_node_names().collect();
        if names.iter().any(|n| n.is_empty()) {
            return bad(
                "node",
                format!(
                    "'{}' names an empty node (several nodes are joined by '+')",
                    self.node
                ),
            );
        }
        if let Some(twice) = names
            .iter()
            .enumerate()
            .find_map(|(k, n)| names[..k].contains(n).then_some(n))
        {
            return bad(
                "node",
                format!("'{}' names node '{twice}' twice", self.node),
            );
        }
        if !(self.duration_s.is_finite() && self.duration_s > 0.0) {
            return bad(
                "duration",
                format!("must be positive, got {} s", self.duration_s),
            );
        }
        let percent_ok = |p: f64| p.is_finite() && (0.0..=200.0).contains(&p);
        let angle_ok = |a: f64| a.is_finite() && a.abs() <= MAX_ABS_ANGLE_DEG;
        match &self.kind {
            ProtocolKind::Isometric {
                angle_deg,
                load_percent,
            } => {
                if !angle_ok(*angle_deg) {
                    return bad(
                        "angle",
                        format!("must lie within +-{MAX_ABS_ANGLE_DEG} deg, got {angle_deg}"),
                    );
                }
                if !percent_ok(*load_percent) {
                    return bad("load", format!("must lie in 0..200 %, got {load_percent}"));
                }
            }
            ProtocolKind::Alternating {
                angle_deg,
                loads_percent,
                phase_s,
            } => {
                if !angle_ok(*angle_deg) {
                    return bad(
                        "angle",
                        format!("must lie within +-{MAX_ABS_ANGLE_DEG} deg, got {angle_deg}"),
                    );
                }
                if loads_percent.is_empty() || !loads_percent.iter().all(|&p| percent_ok(p)) {
                    return bad("loads", "need at least one load, each in 0..200 %".into());
                }
                if !(phase_s.is_finite() && *phase_s > 0.0) {
                    return bad("phase", format!("must be positive, got {phase_s} s"));
                }
            }
            ProtocolKind::Dynamic {
                from_deg,
                to_deg,
                velocity_deg_s,
                load_percent,
                unloaded_torque_n_m,
                ..
            } => {
                if !(angle_ok(*from_deg) && angle_ok(*to_deg) && (to_deg - from_deg).abs() > 1e-6) {
                    return bad(
                        "range",
                        format!(
                            "needs two different angles within +-{MAX_ABS_ANGLE_DEG} deg, got {from_deg}..{to_deg}"
                        ),
                    );
                }
                if !(velocity_deg_s.is_finite() && *velocity_deg_s > 0.0) {
                    return bad(
                        "velocity",
                        format!("must be positive, got {velocity_deg_s} deg/s"),
                    );
                }
                if !percent_ok(*load_percent) {
                    return bad("load", format!("must lie in 0..200 %, got {load_percent}"));
                }
                if !unloaded_torque_n_m.is_finite() {
                    return bad("unloaded torque", "must be finite".into());
                }
            }
            ProtocolKind::Measured(m) => {
                if let Err(message) = m.check_shape() {
                    return bad("measured", message);
                }
            }
        }
        Ok(())
    }

    /// The prescription at time `t_s` (clamped to [0, duration]).
    pub fn sample(&self, t_s: f64) -> ProtocolSample {
        let t = t_s.clamp(0.0, self.duration_s);
        let still = |angle_deg: f64| DrivenCoordinate {
            name: self.coordinate.clone(),
            q_rad: angle_deg.to_radians(),
            qd_rad_s: 0.0,
            qdd_rad_s2: 0.0,
        };
        match &self.kind {
            ProtocolKind::Isometric {
                angle_deg,
                load_percent,
            } => ProtocolSample {
                t_s: t,
                driven: vec![still(*angle_deg)],
                load: LoadDemand::PercentOfMax(*load_percent),
            },
            ProtocolKind::Alternating {
                angle_deg,
                loads_percent,
                phase_s,
            } => {
                let k = ((t / phase_s).floor() as usize) % loads_percent.len().max(1);
                let load = loads_percent.get(k).copied().unwrap_or(0.0);
                ProtocolSample {
                    t_s: t,
                    driven: vec![still(*angle_deg)],
                    load: LoadDemand::PercentOfMax(load),
                }
            }
            ProtocolKind::Dynamic {
                from_deg,
                to_deg,
                velocity_deg_s,
                load_percent,
                loaded_phase,
                unloaded_torque_n_m,
            } => {
                // A triangle wave at constant speed; the reversals are taken as
                // instantaneous (their inertial impulse is left out).
                let span = to_deg - from_deg;
                let half_period = span.abs() / velocity_deg_s;
                let phase = (t / half_period).floor();
                let frac = t / half_period - phase;
                let rising = (phase as i64) % 2 == 0;
                let s = if rising { frac } else { 1.0 - frac };
                let angle = from_deg + span * s;
                let direction = if rising { 1.0 } else { -1.0 } * span.signum();
                let moving_up = direction > 0.0;
                let loaded = match loaded_phase {
                    LoadedPhase::Both => true,
                    LoadedPhase::Flexion => moving_up,
                    LoadedPhase::Extension => !moving_up,
                };
                let load = if loaded {
                    LoadDemand::PercentOfMax(*load_percent)
                } else {
                    LoadDemand::Torque(*unloaded_torque_n_m)
                };
                ProtocolSample {
                    t_s: t,
                    driven: vec![DrivenCoordinate {
                        name: self.coordinate.clone(),
                        q_rad: angle.to_radians(),
                        qd_rad_s: (direction * velocity_deg_s).to_radians(),
                        qdd_rad_s2: 0.0,
                    }],
                    load,
                }
            }
            ProtocolKind::Measured(m) => {
                let s = m.at(t);
                ProtocolSample {
                    t_s: t,
                    driven: s
                        .angles
                        .iter()
                        .map(|(name, q, qd)| DrivenCoordinate {
                            name: name.clone(),
                            q_rad: *q,
                            qd_rad_s: *qd,
                            qdd_rad_s2: 0.0,
                        })
                        .collect(),
                    load: LoadDemand::Force(s.force_n),
                }
            }
        }
    }

    /// Whether the load at time t is part of an exercise phase (for region
    /// summaries that skip unloaded parts).
    pub fn is_dynamic(&self) -> bool {
        matches!(self.kind, ProtocolKind::Dynamic { .. })
    }

    /// A dynamic protocol's cycle (s): there and back across its range at
    /// its velocity; `None` for the other kinds.
    pub fn cycle_s(&self) -> Option<f64> {
        match &self.kind {
            ProtocolKind::Dynamic {
                from_deg,
                to_deg,
                velocity_deg_s,
                ..
            } => Some(2.0 * (to_deg - from_deg).abs() / velocity_deg_s),
            _ => None,
        }
    }
}
