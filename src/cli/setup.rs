//! The set-up flags of a simulation (model, subject, protocol, fatigue,
//! recruitment, time step), shared by `simulate` and the other commands that
//! run one.

use super::args::parse_criterion;
use anyhow::{bail, Context, Result};
use clap::Args as ClapArgs;
use myofatigue::fatigue::FatigueModelKind;
use myofatigue::model::{Sex, Subject, SubjectLengths};
use myofatigue::protocol::{
    LoadedPhase, MeasuredBoundary, Protocol, ProtocolKind, ResistDirection, TrunkPad,
};
use myofatigue::sim::trials::StudyTrial;
use myofatigue::sim::{calibrate_strength_factor, MaxTorque, SimConfig};
use std::path::PathBuf;

#[derive(ClapArgs, Debug, Clone)]
pub struct SetupArgs {
    /// One of the study's trials, set up as `myofatigue validate` runs it
    /// (model, subject, protocol): elbow-isometric, elbow-dynamic,
    /// trunk-isometric or trunk-dynamic. --duration, --dt, --fatigue,
    /// --params, --criterion and --upper-bound still apply.
    #[arg(
        long,
        conflicts_with_all = [
            "model", "protocol", "load", "loads", "phase", "angle", "range", "velocity",
            "loaded_phase", "unloaded_torque", "bc", "resist", "coordinate", "node",
            "supported", "mvc_torque", "sex", "height", "mass", "strength_factor",
            "upper_arm", "forearm", "thorax",
        ]
    )]
    pub trial: Option<String>,
    /// Where the trunk rig's pad presses, with a trunk --trial: thorax (the
    /// study's, over T4) or scapulae (shared by both scapulae).
    #[arg(long, requires = "trial")]
    pub pad: Option<String>,
    /// Built-in model name (arm, trunk) or model file (.toml, MJCF .xml or folder, .mjcf.toml, .osim).
    #[arg(long, default_value = "arm")]
    pub model: String,
    /// Protocol: isometric, alternating, dynamic or measured (with --bc FILE).
    #[arg(long, default_value = "isometric")]
    pub protocol: String,
    /// Load in percent of the maximum torque at the pose (isometric, dynamic).
    #[arg(long, default_value_t = 50.0)]
    pub load: f64,
    /// Loads of the alternating protocol, percent, each held for --phase seconds.
    #[arg(long, default_value = "60,30,50,40", value_delimiter = ',')]
    pub loads: Vec<f64>,
    /// Phase length of the alternating protocol (s).
    #[arg(long, default_value_t = 20.0)]
    pub phase: f64,
    /// Joint angle of static protocols (degrees).
    #[arg(long, default_value_t = 90.0)]
    pub angle: f64,
    /// Range of the dynamic protocol, FROM,TO in degrees.
    #[arg(long, default_value = "35,145", value_delimiter = ',')]
    pub range: Vec<f64>,
    /// Angular velocity of the dynamic protocol (deg/s).
    #[arg(long, default_value_t = 60.0)]
    pub velocity: f64,
    /// When the dynamic protocol is loaded: both, flexion or extension.
    #[arg(long, default_value = "flexion")]
    pub loaded_phase: String,
    /// Resistance (N m) in the unloaded phase of a dynamic protocol.
    #[arg(long, default_value_t = 0.0)]
    pub unloaded_torque: f64,
    /// Measured boundary conditions: CSV of time_s, <coordinate>_deg..., force_n.
    #[arg(long)]
    pub bc: Option<PathBuf>,
    /// Which muscles hold the load: flexion (a weight in the hand) or extension.
    #[arg(long, default_value = "flexion")]
    pub resist: String,
    /// Driven coordinate (default: elbow_flexion).
    #[arg(long, default_value = "elbow_flexion")]
    pub coordinate: String,
    /// Node where the load acts (default: hand_load); several joined by `+`
    /// share it equally (e.g. scapula_pad_r+scapula_pad_l on the trunk).
    #[arg(long, default_value = "hand_load")]
    pub node: String,
    /// Coordinates the rig supports (their moments are not balanced by muscles).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "shoulder_flexion,shoulder_abduction,shoulder_rotation"
    )]
    pub supported: Vec<String>,
    /// Measured maximum torque (N m); default: computed from the model.
    #[arg(long)]
    pub mvc_torque: Option<f64>,
    /// Duration (s) [default: 92, a --trial's own; measured protocols: the file's length].
    #[arg(long)]
    pub duration: Option<f64>,
    /// Fatigue model: study, ma2009, 3cc-r or none.
    #[arg(long, default_value = "study")]
    pub fatigue: String,
    /// Fatigue parameters KEY=VALUE,... (see `myofatigue fatigue --help`).
    #[arg(long)]
    pub params: Option<String>,
    /// Recruitment criterion: poly:P or minmax.
    #[arg(long, default_value = "poly:3")]
    pub criterion: String,
    /// Enforce f <= N (activity at most 1).
    #[arg(long)]
    pub upper_bound: bool,
    /// Time step (s).
    #[arg(long, default_value_t = 0.01)]
    pub dt: f64,
    /// Subject sex (male or female).
    #[arg(long, default_value = "male")]
    pub sex: String,
    /// Subject height (m).
    #[arg(long, default_value_t = 1.77)]
    pub height: f64,
    /// Subject mass (kg).
    #[arg(long, default_value_t = 75.0)]
    pub mass: f64,
    /// Kinetic strength factor multiplying every muscle strength.
    #[arg(long, default_value_t = 1.0)]
    pub strength_factor: f64,
    /// The subject's measured maximum force at the load node (N): sets the
    /// strength factor so that the model's maximum force there equals it
    /// (at the protocol's angle). Replaces --strength-factor; works with --trial.
    #[arg(long, conflicts_with = "strength_factor")]
    pub mvc_force: Option<f64>,
    /// Measured upper-arm length (m).
    #[arg(long)]
    pub upper_arm: Option<f64>,
    /// Measured forearm length (m).
    #[arg(long)]
    pub forearm: Option<f64>,
    /// Measured thorax length (m).
    #[arg(long)]
    pub thorax: Option<f64>,
}

/// Duration without --duration or --trial (s).
const DEFAULT_DURATION_S: f64 = 92.0;

impl SetupArgs {
    /// --fatigue with its --params.
    fn fatigue_model(&self) -> Result<FatigueModelKind> {
        let mut fatigue: FatigueModelKind = self.fatigue.parse()?;
        if let Some(p) = &self.params {
            fatigue.apply_params(p)?;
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
        if let Some(name) = &self.trial {
            let trial = StudyTrial::from_name(name)
                .with_context(|| format!("unknown --trial '{name}' ({})", StudyTrial::names()))?;
            let mut config = trial.config(self.dt);
            if let Some(d) = self.duration {
                config.protocol.duration_s = d;
            }
            config.fatigue = self.fatigue_model()?;
            config.criterion = parse_criterion(&self.criterion)?;
            config.upper_bound = self.upper_bound;
            if let Some(pad) = &self.pad {
                if config.model != "trunk" {
                    bail!("--pad {pad}: the pad is the trunk rig's; --trial {name} has none");
                }
                let pad: TrunkPad = pad.parse().map_err(anyhow::Error::msg)?;
                config.protocol.node = pad.node().to_string();
            }
            return Ok(config);
        }
        let resist = match self.resist.as_str() {
            "flexion" => ResistDirection::Flexion,
            "extension" => ResistDirection::Extension,
            other => bail!("unknown --resist '{other}' (flexion or extension)"),
        };
        let mut duration = self.duration.unwrap_or(DEFAULT_DURATION_S);
        let kind = match self.protocol.as_str() {
            "isometric" => ProtocolKind::Isometric {
                angle_deg: self.angle,
                load_percent: self.load,
            },
            "alternating" => ProtocolKind::Alternating {
                angle_deg: self.angle,
                loads_percent: self.loads.clone(),
                phase_s: self.phase,
            },
            "dynamic" => {
                let [from, to] = self.range[..] else {
                    bail!("--range needs FROM,TO in degrees")
                };
                let loaded_phase = match self.loaded_phase.as_str() {
                    "both" => LoadedPhase::Both,
                    "flexion" => LoadedPhase::Flexion,
                    "extension" => LoadedPhase::Extension,
                    other => bail!("unknown --loaded-phase '{other}' (both, flexion or extension)"),
                };
                ProtocolKind::Dynamic {
                    from_deg: from,
                    to_deg: to,
                    velocity_deg_s: self.velocity,
                    load_percent: self.load,
                    loaded_phase,
                    unloaded_torque_n_m: self.unloaded_torque,
                }
            }
            "measured" => {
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
            other => {
                bail!("unknown --protocol '{other}' (isometric, alternating, dynamic or measured)")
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
        let sex: Sex = self.sex.parse().map_err(anyhow::Error::msg)?;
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
            criterion: parse_criterion(&self.criterion)?,
            upper_bound: self.upper_bound,
            dt_s: self.dt,
            max_torque: match self.mvc_torque {
                Some(t) => MaxTorque::Given { torque_n_m: t },
                None => MaxTorque::Computed,
            },
        })
    }
}
