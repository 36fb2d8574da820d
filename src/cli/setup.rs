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
use myofatigue::model::{DefaultProtocol, ResistSide, Subject, SubjectLengths};
use myofatigue::protocol::{MeasuredBoundary, Protocol, ProtocolKind, ResistDirection};
use myofatigue::recruitment::Criterion;
use myofatigue::sim::trials::StudyTrial;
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
    /// Subject sex [default: male].
    #[arg(long, value_enum, ignore_case = true, help_heading = heading::SUBJECT)]
    pub sex: Option<SexArg>,
    /// Subject height (m) [default: 1.77].
    #[arg(long, help_heading = heading::SUBJECT)]
    pub height: Option<f64>,
    /// Subject mass (kg) [default: 75].
    #[arg(long, help_heading = heading::SUBJECT)]
    pub mass: Option<f64>,
    /// Kinetic strength factor multiplying every muscle strength [default: 1].
    #[arg(long, help_heading = heading::SUBJECT)]
    pub strength_factor: Option<f64>,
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
    /// Protocol [default: isometric].
    #[arg(long, value_enum, ignore_case = true, help_heading = heading::PROTOCOL)]
    pub protocol: Option<ProtocolArg>,
    /// Load in percent of the maximum torque at the pose (isometric, dynamic)
    /// [default: the model's default protocol's, else 50].
    #[arg(long, help_heading = heading::PROTOCOL)]
    pub load: Option<f64>,
    /// Loads of the alternating protocol (percent), each held for --phase seconds.
    #[arg(long, default_value = "60,30,50,40", value_delimiter = ',', help_heading = heading::PROTOCOL)]
    pub loads: Vec<f64>,
    /// Phase length of the alternating protocol (s).
    #[arg(long, default_value_t = 20.0, help_heading = heading::PROTOCOL)]
    pub phase: f64,
    /// Joint angle of static protocols (degrees) [default: the model's
    /// default protocol's, else 90].
    #[arg(long, help_heading = heading::PROTOCOL)]
    pub angle: Option<f64>,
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
    /// Which muscles hold the load [default: the model's default
    /// protocol's, else flexion].
    #[arg(long, value_enum, ignore_case = true, help_heading = heading::PROTOCOL)]
    pub resist: Option<ResistArg>,
    /// Driven coordinate [default: the model's default protocol's].
    ///
    /// Required for a model whose file declares no `[default_protocol]`
    /// (imported MJCF and OpenSim models); `myofatigue model info MODEL`
    /// lists the coordinates.
    #[arg(long, help_heading = heading::PROTOCOL)]
    pub coordinate: Option<String>,
    /// Node where the load acts; several joined by `+` share it [default:
    /// the model's default protocol's].
    ///
    /// E.g. scapula_pad_r+scapula_pad_l on the trunk: each carries an equal
    /// share of the load. MuJoCo sites and OpenSim markers are nodes of
    /// their own name. Required for a model without a default protocol.
    #[arg(long, help_heading = heading::PROTOCOL)]
    pub node: Option<String>,
    /// Coordinates the rig supports (their moments are not balanced by
    /// muscles) [default: the model's default protocol's, else the elbow
    /// rig's shoulder_flexion,shoulder_abduction,shoulder_rotation].
    #[arg(long, value_delimiter = ',', help_heading = heading::PROTOCOL)]
    pub supported: Option<Vec<String>>,
    /// Measured maximum torque (N m) [default: computed from the model].
    #[arg(long, help_heading = heading::PROTOCOL)]
    pub mvc_torque: Option<f64>,
    /// Duration (s) [default: the model's default protocol's, a --trial's
    /// own; measured: the file's length; else 92].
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

/// Duration without --duration, --trial or a model's default protocol (s).
const DEFAULT_DURATION_S: f64 = 92.0;
/// Subject height without --height (m).
const DEFAULT_HEIGHT_M: f64 = 1.77;
/// Subject mass without --mass (kg).
const DEFAULT_MASS_KG: f64 = 75.0;

/// The default protocol of the model `spec` names (built-in or file).
fn default_protocol_of(spec: &str) -> Result<Option<DefaultProtocol>> {
    let model = myofatigue::import::resolve_model(spec).context("loading the model")?;
    Ok(model.default_protocol)
}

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

    /// `to_config`, with what the protocol flags leave open taken from the
    /// model's default protocol; a model without one needs --coordinate
    /// and --node.
    fn config_before_calibration(&self) -> Result<SimConfig> {
        self.config_with(Purpose::Simulate)
    }

    /// The set-up for drawing the model only (`render` without --time): a
    /// model without a default protocol gets the old elbow defaults instead
    /// of an error, since nothing is simulated.
    pub fn to_config_for_drawing(&self) -> Result<SimConfig> {
        let mut config = self.config_with(Purpose::DrawOnly)?;
        if let Some(force_n) = self.mvc_force {
            config.subject.strength_factor = calibrate_strength_factor(&config, force_n)
                .with_context(|| format!("--mvc-force {force_n}"))?;
        }
        Ok(config)
    }

    /// Whether any subject or protocol flag that `--trial` refuses is given
    /// (a model's default trial applies only without them).
    fn any_subject_or_protocol_flag(&self) -> bool {
        self.sex.is_some()
            || self.height.is_some()
            || self.mass.is_some()
            || self.strength_factor.is_some()
            || self.upper_arm.is_some()
            || self.forearm.is_some()
            || self.thorax.is_some()
            || self.protocol.is_some()
            || self.load.is_some()
            || self.angle.is_some()
            || self.resist.is_some()
            || self.coordinate.is_some()
            || self.node.is_some()
            || self.supported.is_some()
            || self.bc.is_some()
            || self.mvc_torque.is_some()
    }

    /// The set-up from the flags, for a run (`Purpose::Simulate`: a model
    /// without a default protocol needs --coordinate and --node) or for a
    /// drawing (`Purpose::DrawOnly`: the old elbow defaults fill them).
    fn config_with(&self, purpose: Purpose) -> Result<SimConfig> {
        // The model's own protocol fills the protocol flags not given.
        let model_default = if self.trial.is_none() {
            default_protocol_of(&self.model)?
        } else {
            None
        };
        if let Some((trial, model)) = self.chosen_trial(model_default.as_ref())? {
            return self.trial_config(trial, model);
        }
        let d = model_default.as_ref();
        let (coordinate, node) = self.driven_coordinate_and_node(d, purpose)?;
        let resist = match (self.resist, d) {
            (Some(r), _) => r.into(),
            (None, Some(p)) => match p.resist {
                ResistSide::Flexion => ResistDirection::Flexion,
                ResistSide::Extension => ResistDirection::Extension,
            },
            (None, None) => ResistDirection::Flexion,
        };
        let supported: Vec<String> = match (&self.supported, d) {
            (Some(s), _) => s.clone(),
            (None, Some(p)) => p.supported.clone(),
            (None, None) => myofatigue::protocol::ELBOW_RIG_SUPPORTS
                .map(String::from)
                .to_vec(),
        };
        let (kind, duration) = self.protocol_kind(d)?;
        let protocol = Protocol {
            kind,
            duration_s: duration,
            coordinate,
            node,
            resist,
            fixed_deg: vec![],
            // `--supported ""` (nothing supported) arrives as one empty name.
            supported: supported
                .iter()
                .map(|s| s.trim())
                .filter(|s| !s.is_empty())
                .map(str::to_string)
                .collect(),
        };
        Ok(SimConfig {
            model: self.model.as_str().into(),
            subject: self.subject(),
            protocol,
            fatigue: self.fatigue_model()?,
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

    /// The study trial to run: `--trial`, or the model's default protocol's
    /// trial when no subject or protocol flag is given (with the model it
    /// came from, which the trial's own set-up then uses).
    fn chosen_trial(
        &self,
        model_default: Option<&DefaultProtocol>,
    ) -> Result<Option<(StudyTrial, Option<String>)>> {
        if let Some(TrialArg(trial)) = self.trial {
            return Ok(Some((trial, None)));
        }
        let Some(p) = model_default else {
            return Ok(None);
        };
        if self.any_subject_or_protocol_flag() {
            return Ok(None);
        }
        let Some(name) = &p.trial else {
            return Ok(None);
        };
        let t = StudyTrial::from_name(name).with_context(|| {
            format!(
                "model '{}': default_protocol.trial '{name}' is not one of the study's trials ({})",
                self.model,
                StudyTrial::names()
            )
        })?;
        Ok(Some((t, Some(self.model.clone()))))
    }

    /// A study trial's set-up with the flags a trial accepts applied.
    fn trial_config(&self, trial: StudyTrial, model: Option<String>) -> Result<SimConfig> {
        let name = trial.name();
        let mut config = trial.config(self.dt);
        if let Some(m) = model {
            config.model = m.into();
        }
        if let Some(d) = self.duration {
            config.protocol.duration_s = d;
        }
        config.fatigue = self.fatigue_model()?;
        config.criterion = self.criterion;
        config.upper_bound = self.upper_bound;
        config.min_activation = self.min_activation.on();
        if let Some(PadArg(pad)) = self.pad {
            if config.model.builtin_name() != Some("trunk") {
                bail!(
                    "--pad {}: the pad is the trunk rig's; --trial {name} has none",
                    pad.name()
                );
            }
            config.protocol.node = pad.node().to_string();
        }
        Ok(config)
    }

    /// --coordinate and --node, the model's default protocol filling what
    /// is not given; without one, a drawing takes the elbow's and a run
    /// stops with what to give.
    fn driven_coordinate_and_node(
        &self,
        d: Option<&DefaultProtocol>,
        purpose: Purpose,
    ) -> Result<(String, String)> {
        Ok(match (&self.coordinate, &self.node, d) {
            (Some(c), Some(n), _) => (c.clone(), n.clone()),
            (c, n, Some(p)) => (
                c.clone().unwrap_or_else(|| p.coordinate.clone()),
                n.clone().unwrap_or_else(|| p.node.clone()),
            ),
            (c, n, None) if purpose == Purpose::DrawOnly => (
                c.clone().unwrap_or_else(|| "elbow_flexion".into()),
                n.clone().unwrap_or_else(|| "hand_load".into()),
            ),
            (c, n, None) => bail!(
                "model '{}' declares no default protocol: give {} (the driven coordinate and the node the load acts on; `myofatigue model info {}` lists its coordinates and nodes, MuJoCo sites and OpenSim markers are nodes), or use a --trial",
                self.model,
                [
                    c.is_none().then_some("--coordinate NAME"),
                    n.is_none().then_some("--node NAME"),
                ]
                .into_iter()
                .flatten()
                .collect::<Vec<_>>()
                .join(" and "),
                self.model
            ),
        })
    }

    /// The protocol's kind from --protocol and its flags, and its duration
    /// (a measured file's own length unless --duration asks for less).
    fn protocol_kind(&self, d: Option<&DefaultProtocol>) -> Result<(ProtocolKind, f64)> {
        let angle = self.angle.or(d.map(|p| p.angle_deg)).unwrap_or(90.0);
        let load = self.load.or(d.map(|p| p.load_percent)).unwrap_or(50.0);
        let duration = self
            .duration
            .or(d.map(|p| p.duration_s))
            .unwrap_or(DEFAULT_DURATION_S);
        Ok(match self.protocol.unwrap_or(ProtocolArg::Isometric) {
            ProtocolArg::Isometric => (
                ProtocolKind::Isometric {
                    angle_deg: angle,
                    load_percent: load,
                },
                duration,
            ),
            ProtocolArg::Alternating => (
                ProtocolKind::Alternating {
                    angle_deg: angle,
                    loads_percent: self.loads.clone(),
                    phase_s: self.phase,
                },
                duration,
            ),
            ProtocolArg::Dynamic => {
                let [from, to] = self.range[..] else {
                    bail!("--range needs FROM,TO in degrees")
                };
                let loaded_phase = self.loaded_phase.into();
                (
                    ProtocolKind::Dynamic {
                        from_deg: from,
                        to_deg: to,
                        velocity_deg_s: self.velocity,
                        load_percent: load,
                        loaded_phase,
                        unloaded_torque_n_m: self.unloaded_torque,
                    },
                    duration,
                )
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
                let duration = match self.duration {
                    None => m.duration_s(),
                    Some(d) if d > m.duration_s() + 1e-9 => bail!(
                        "--duration {d} s is longer than the boundary conditions in {} ({} s): give at most {} s, or leave --duration out to run the whole file",
                        path.display(),
                        m.duration_s(),
                        m.duration_s()
                    ),
                    Some(d) => d,
                };
                (ProtocolKind::Measured(m), duration)
            }
        })
    }

    /// The subject from --sex, --height, --mass, the segment lengths and
    /// --strength-factor, with the documented defaults.
    fn subject(&self) -> Subject {
        Subject {
            sex: self.sex.unwrap_or(SexArg::Male).into(),
            height_m: self.height.unwrap_or(DEFAULT_HEIGHT_M),
            mass_kg: self.mass.unwrap_or(DEFAULT_MASS_KG),
            lengths: SubjectLengths {
                upper_arm_m: self.upper_arm,
                forearm_m: self.forearm,
                thorax_m: self.thorax,
                ..Default::default()
            },
            strength_factor: self.strength_factor.unwrap_or(1.0),
            fat_fraction: None,
        }
    }
}

/// What a set-up is for: a run needs a protocol (from the flags or the
/// model's default), a drawing does not.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Purpose {
    Simulate,
    DrawOnly,
}
