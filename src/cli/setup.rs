//! The set-up flags of a simulation (model, subject, protocol, fatigue,
//! recruitment, time step), shared by `simulate` and the other commands that
//! run one.

use super::args::{
    heading, parse_criterion, FatigueArg, LoadedPhaseArg, OnOffArg, PadArg, ProtocolArg, ResistArg,
    SexArg, TrialArg,
};
use anyhow::{bail, Context, Result};
use clap::Args as ClapArgs;
use myofatigue::fatigue::FatigueModelKind;
use myofatigue::model::{Subject, SubjectLengths};
use myofatigue::protocol::{MeasuredBoundary, Protocol, ProtocolKind};
use myofatigue::recruitment::Criterion;
use myofatigue::sim::{calibrate_strength_factor, MaxTorque, SimConfig};
use std::path::PathBuf;

/// Id of the group of every set-up flag: `--session` conflicts with it, so
/// that a set-up flag given beside a session (which holds its own set-up)
/// is refused, not ignored, whatever its value.
pub const SETUP_GROUP: &str = "setup";

#[derive(ClapArgs, Debug, Clone)]
#[group(id = SETUP_GROUP)]
pub struct SetupArgs {
    /// Body model: built-in name (arm, trunk) or file.
    ///
    /// Files: our .toml, MJCF .xml or folder of fragments, .mjcf.toml
    /// manifest, OpenSim .osim.
    #[arg(long, default_value = "arm", help_heading = heading::MODEL)]
    pub model: String,
    /// Subject sex.
    #[arg(long, value_enum, ignore_case = true, default_value = "male", help_heading = heading::SUBJECT)]
    pub sex: SexArg,
    /// Subject height (m).
    #[arg(long, default_value_t = 1.77, help_heading = heading::SUBJECT)]
    pub height: f64,
    /// Subject mass (kg).
    #[arg(long, default_value_t = 75.0, help_heading = heading::SUBJECT)]
    pub mass: f64,
    /// Kinetic strength factor multiplying every muscle strength.
    #[arg(long, default_value_t = 1.0, help_heading = heading::SUBJECT)]
    pub strength_factor: f64,
    /// Measured maximum force at the load node (N); sets the strength factor.
    ///
    /// The strength factor is chosen so that the model's maximum force at the
    /// load node equals it (at the protocol's angle). Replaces
    /// --strength-factor; works with --trial.
    #[arg(long, conflicts_with = "strength_factor", help_heading = heading::SUBJECT)]
    pub mvc_force: Option<f64>,
    /// Measured upper-arm length (m).
    #[arg(long, help_heading = heading::SUBJECT)]
    pub upper_arm: Option<f64>,
    /// Measured forearm length (m).
    #[arg(long, help_heading = heading::SUBJECT)]
    pub forearm: Option<f64>,
    /// Measured thorax length (m).
    #[arg(long, help_heading = heading::SUBJECT)]
    pub thorax: Option<f64>,
    /// One of the study's trials (model, subject and protocol as `validate` runs it).
    ///
    /// --duration, --dt, --fatigue, --params, --criterion, --upper-bound and
    /// --mvc-force still apply; the other model, subject and protocol flags
    /// are refused beside it.
    #[arg(
        long,
        value_enum,
        help_heading = heading::PROTOCOL,
        conflicts_with_all = [
            "model", "protocol", "load", "loads", "phase", "angle", "range", "velocity",
            "loaded_phase", "unloaded_torque", "bc", "resist", "coordinate", "node",
            "supported", "mvc_torque", "sex", "height", "mass", "strength_factor",
            "upper_arm", "forearm", "thorax",
        ]
    )]
    pub trial: Option<TrialArg>,
    /// Where the trunk rig's pad presses, with a trunk --trial.
    ///
    /// thorax: the study's, over T4; scapulae: shared by both scapulae.
    #[arg(long, value_enum, ignore_case = true, requires = "trial", help_heading = heading::PROTOCOL)]
    pub pad: Option<PadArg>,
    /// Protocol.
    #[arg(long, value_enum, ignore_case = true, default_value = "isometric", help_heading = heading::PROTOCOL)]
    pub protocol: ProtocolArg,
    /// Load in percent of the maximum torque at the pose (isometric, dynamic).
    #[arg(long, default_value_t = 50.0, help_heading = heading::PROTOCOL)]
    pub load: f64,
    /// Loads of the alternating protocol (percent), each held for --phase seconds.
    #[arg(long, default_value = "60,30,50,40", value_delimiter = ',', help_heading = heading::PROTOCOL)]
    pub loads: Vec<f64>,
    /// Phase length of the alternating protocol (s).
    #[arg(long, default_value_t = 20.0, help_heading = heading::PROTOCOL)]
    pub phase: f64,
    /// Joint angle of static protocols (degrees).
    #[arg(long, default_value_t = 90.0, help_heading = heading::PROTOCOL)]
    pub angle: f64,
    /// Range of the dynamic protocol, FROM,TO (degrees).
    #[arg(long, default_value = "35,145", value_delimiter = ',', help_heading = heading::PROTOCOL)]
    pub range: Vec<f64>,
    /// Angular velocity of the dynamic protocol (deg/s).
    #[arg(long, default_value_t = 60.0, help_heading = heading::PROTOCOL)]
    pub velocity: f64,
    /// When the dynamic protocol carries its load.
    #[arg(long, value_enum, ignore_case = true, default_value = "flexion", help_heading = heading::PROTOCOL)]
    pub loaded_phase: LoadedPhaseArg,
    /// Resistance in the unloaded phase of a dynamic protocol (N m).
    #[arg(long, default_value_t = 0.0, help_heading = heading::PROTOCOL)]
    pub unloaded_torque: f64,
    /// Measured boundary conditions for --protocol measured.
    ///
    /// CSV with the columns time_s, <coordinate>_deg..., force_n.
    #[arg(long, help_heading = heading::PROTOCOL)]
    pub bc: Option<PathBuf>,
    /// Which muscles hold the load.
    #[arg(long, value_enum, ignore_case = true, default_value = "flexion", help_heading = heading::PROTOCOL)]
    pub resist: ResistArg,
    /// Driven coordinate.
    #[arg(long, default_value = "elbow_flexion", help_heading = heading::PROTOCOL)]
    pub coordinate: String,
    /// Node where the load acts; several joined by `+` share it.
    ///
    /// E.g. scapula_pad_r+scapula_pad_l on the trunk: each carries an equal
    /// share of the load.
    #[arg(long, default_value = "hand_load", help_heading = heading::PROTOCOL)]
    pub node: String,
    /// Coordinates the rig supports (their moments are not balanced by muscles).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "shoulder_flexion,shoulder_abduction,shoulder_rotation",
        help_heading = heading::PROTOCOL
    )]
    pub supported: Vec<String>,
    /// Measured maximum torque (N m) [default: computed from the model].
    #[arg(long, help_heading = heading::PROTOCOL)]
    pub mvc_torque: Option<f64>,
    /// Duration (s) [default: 92, a --trial's own; measured: the file's length].
    #[arg(long, help_heading = heading::PROTOCOL)]
    pub duration: Option<f64>,
    /// Time step (s).
    #[arg(long, default_value_t = 0.01, help_heading = heading::PROTOCOL)]
    pub dt: f64,
    /// Fatigue model.
    #[arg(long, value_enum, ignore_case = true, default_value = "study", help_heading = heading::FATIGUE)]
    pub fatigue: FatigueArg,
    /// Fatigue parameters KEY=VALUE,... (see `myofatigue fatigue --help`).
    #[arg(long, help_heading = heading::FATIGUE)]
    pub params: Option<String>,
    /// Recruitment criterion: poly:P (P > 1) or minmax.
    #[arg(long, default_value = "poly:3", value_parser = parse_criterion, help_heading = heading::RECRUITMENT)]
    pub criterion: Criterion,
    /// Enforce f <= N (activity at most 1).
    #[arg(long, help_heading = heading::RECRUITMENT)]
    pub upper_bound: bool,
    /// The model's minimum activations as lower bounds.
    ///
    /// On keeps each muscle's activity at or above its minimum activation
    /// (OpenSim minimum_activation, a MuJoCo ctrlrange lower end): force >=
    /// a_min x current strength. Off ignores them.
    #[arg(long, value_enum, ignore_case = true, default_value = "on", value_name = "on|off", hide_possible_values = true, help_heading = heading::RECRUITMENT)]
    pub min_activation: OnOffArg,
}

/// Duration without --duration or --trial (s).
const DEFAULT_DURATION_S: f64 = 92.0;

impl SetupArgs {
    /// --fatigue with its --params.
    fn fatigue_model(&self) -> Result<FatigueModelKind> {
        let mut fatigue = self.fatigue.kind();
        if let Some(p) = &self.params {
            fatigue
                .apply_params(p)
                .with_context(|| format!("--params {p}"))?;
        }
        Ok(fatigue)
    }

    pub fn to_config(&self) -> Result<SimConfig> {
        let mut config = self.config_before_calibration()?;
        if let Some(force_n) = self.mvc_force {
            config.subject.strength_factor = calibrate_strength_factor(&config, force_n)
                .with_context(|| format!("--mvc-force {force_n}"))?;
            eprintln!(
                "strength factor {:.4}: the model's maximum force at {} is {force_n} N",
                config.subject.strength_factor, config.protocol.node
            );
        }
        Ok(config)
    }

    fn config_before_calibration(&self) -> Result<SimConfig> {
        if let Some(TrialArg(trial)) = self.trial {
            let name = trial.name();
            let mut config = trial.config(self.dt);
            if let Some(d) = self.duration {
                config.protocol.duration_s = d;
            }
            config.fatigue = self.fatigue_model()?;
            config.criterion = self.criterion;
            config.upper_bound = self.upper_bound;
            config.min_activation = self.min_activation.on();
            if let Some(PadArg(pad)) = self.pad {
                if config.model != "trunk" {
                    bail!(
                        "--pad {}: the pad is the trunk rig's; --trial {name} has none",
                        pad.name()
                    );
                }
                config.protocol.node = pad.node().to_string();
            }
            return Ok(config);
        }
        let resist = self.resist.into();
        let mut duration = self.duration.unwrap_or(DEFAULT_DURATION_S);
        let kind = match self.protocol {
            ProtocolArg::Isometric => ProtocolKind::Isometric {
                angle_deg: self.angle,
                load_percent: self.load,
            },
            ProtocolArg::Alternating => ProtocolKind::Alternating {
                angle_deg: self.angle,
                loads_percent: self.loads.clone(),
                phase_s: self.phase,
            },
            ProtocolArg::Dynamic => {
                let [from, to] = self.range[..] else {
                    bail!("--range needs FROM,TO in degrees")
                };
                let loaded_phase = self.loaded_phase.into();
                ProtocolKind::Dynamic {
                    from_deg: from,
                    to_deg: to,
                    velocity_deg_s: self.velocity,
                    load_percent: self.load,
                    loaded_phase,
                    unloaded_torque_n_m: self.unloaded_torque,
                }
            }
            ProtocolArg::Measured => {
                let path = self
                    .bc
                    .as_ref()
                    .context("--protocol measured needs --bc FILE")?;
                let m = MeasuredBoundary::read(path)?;
                // The file's own length unless --duration asks for less; more
                // than the file holds is refused (it used to be cut without a
                // word, and a file longer than 92 s was cut to 92 s).
                duration = match self.duration {
                    None => m.duration_s(),
                    Some(d) if d > m.duration_s() + 1e-9 => bail!(
                        "--duration {d} s is longer than the boundary conditions in {} ({} s): give at most {} s, or leave --duration out to run the whole file",
                        path.display(),
                        m.duration_s(),
                        m.duration_s()
                    ),
                    Some(d) => d,
                };
                ProtocolKind::Measured(m)
            }
        };
        let protocol = Protocol {
            kind,
            duration_s: duration,
            coordinate: self.coordinate.clone(),
            node: self.node.clone(),
            resist,
            fixed_deg: vec![],
            // `--supported ""` (nothing supported) arrives as one empty name.
            supported: self
                .supported
                .iter()
                .map(|s| s.trim())
                .filter(|s| !s.is_empty())
                .map(str::to_string)
                .collect(),
        };
        let fatigue = self.fatigue_model()?;
        let sex = self.sex.into();
        let subject = Subject {
            sex,
            height_m: self.height,
            mass_kg: self.mass,
            lengths: SubjectLengths {
                upper_arm_m: self.upper_arm,
                forearm_m: self.forearm,
                thorax_m: self.thorax,
                ..Default::default()
            },
            strength_factor: self.strength_factor,
            fat_fraction: None,
        };
        Ok(SimConfig {
            model: self.model.clone(),
            subject,
            protocol,
            fatigue,
            criterion: self.criterion,
            upper_bound: self.upper_bound,
            min_activation: self.min_activation.on(),
            dt_s: self.dt,
            max_torque: match self.mvc_torque {
                Some(t) => MaxTorque::Given { torque_n_m: t },
                None => MaxTorque::Computed,
            },
        })
    }
}
