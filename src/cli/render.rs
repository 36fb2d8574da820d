//! `myofatigue render`: a model at a pose, muscles coloured by activity or
//! strength, drawn offscreen into a PNG.

use std::path::PathBuf;

use super::setup::SetupArgs;
use anyhow::{bail, Context, Result};
use myofatigue::dynamics::{equilibrium, MotionState};
use myofatigue::import::resolve_model;
use myofatigue::model::scaling::scale_model;
use myofatigue::model::Model;
use myofatigue::recruitment::{solve, RecruitmentProblem};
use myofatigue::render::{CameraPreset, OffscreenRenderer, OrbitCamera, RenderStyle};
use myofatigue::scene::{build, BuildOptions, ColorMode};
use myofatigue::scene::{record_values, recorded_loads};
use myofatigue::sim::{RunKind, SimConfig, Simulation};

/// Colour mode on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ColorArg {
    /// Activity f/N: 0..1 on viridis, above 1 (overload) in magenta.
    Activity,
    /// Remaining strength F_cem/F_max: 0.7..1 on plasma.
    Strength,
}

/// Options of `myofatigue render`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Model, subject, protocol, fatigue and recruitment (as for `simulate`).
    #[command(flatten)]
    pub setup: SetupArgs,
    /// Run the simulation to this time (s) and draw that instant: its pose,
    /// load and muscle values. Without it the model stands at its default
    /// pose (or --pose), coloured by the recruitment of its default loads.
    #[arg(long)]
    pub time: Option<f64>,
    /// Draw the control run (no fatigue) instead of the fatigued run.
    #[arg(long)]
    pub control: bool,
    /// Coordinate values in degrees, NAME=DEG,...; others keep their defaults
    /// (without --time only).
    #[arg(long, value_delimiter = ',')]
    pub pose: Vec<String>,
    /// What the muscle colours show.
    #[arg(long, value_enum, default_value = "activity")]
    pub color: ColorArg,
    /// Muscle values NAME=VALUE,... (activity, or F_cem/F_max in strength
    /// mode) overriding the computed ones.
    #[arg(long = "value", value_delimiter = ',')]
    pub values: Vec<String>,
    /// Viewpoint: front, side, back or top.
    #[arg(long, default_value = "side")]
    pub camera: CameraPreset,
    /// Frame size WIDTHxHEIGHT in pixels.
    #[arg(long, default_value = "1280x720")]
    pub size: String,
    /// Muscle to highlight.
    #[arg(long)]
    pub highlight: Option<String>,
    /// Output PNG file.
    #[arg(long)]
    pub out: PathBuf,
}

/// Parses `NAME=NUMBER`.
fn parse_pair(option: &str, text: &str) -> Result<(String, f64)> {
    let (name, value) = text
        .split_once('=')
        .with_context(|| format!("{option} {text}: expected NAME=NUMBER"))?;
    let value: f64 = value
        .trim()
        .parse()
        .with_context(|| format!("{option} {text}: '{value}' is not a number"))?;
    if !value.is_finite() {
        bail!("{option} {text}: value must be finite");
    }
    Ok((name.trim().to_string(), value))
}

/// Activities of the recruitment of the model's default loads at `q`.
fn default_load_activities(model: &Model, q: &[f64], config: &SimConfig) -> Result<Vec<f32>> {
    let eq = equilibrium(
        model,
        &MotionState::at_rest(q.to_vec()),
        &model.default_loads,
    )?;
    let strengths: Vec<f64> = model.muscles.iter().map(|m| m.strength_n).collect();
    let problem = RecruitmentProblem {
        coordinate_names: &eq.coordinate_names,
        muscle_names: &eq.muscle_names,
        moment_arms_m: &eq.moment_arms_m,
        required_n_m: &eq.required_n_m,
        strengths_n: &strengths,
    };
    let sol = solve(&problem, &config.recruitment_options())
        .with_context(|| format!("recruitment of the default loads of model '{}'", model.name))?;
    Ok(sol.activities.iter().map(|&a| a as f32).collect())
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    let [width, height] = super::args::parse_size(&args.size, [1, 1], "1280x720")?;
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        if !dir.is_dir() {
            bail!(
                "--out {}: folder {} does not exist",
                args.out.display(),
                dir.display()
            );
        }
    }
    let mode = match args.color {
        ColorArg::Activity => ColorMode::Activity,
        ColorArg::Strength => ColorMode::Strength,
    };
    let mut config = args.setup.to_config()?;
    let (model, q, mut values, loads) = match args.time {
        Some(t) => {
            if !(t.is_finite() && t >= 0.0) {
                bail!("--time {t}: must be a non-negative number of seconds");
            }
            if !args.pose.is_empty() {
                bail!("--pose and --time exclude each other: the protocol sets the pose");
            }
            config.protocol.duration_s = config.protocol.duration_s.max(t);
            let mut sim = Simulation::new(config).context("setting up the simulation")?;
            let steps = (t / sim.dt_s()).round() as usize + 1;
            sim.step_n(steps)?;
            let history = sim.history();
            let record = history
                .at_time(t)
                .context("the simulation recorded no step")?;
            let run = if args.control {
                RunKind::Control
            } else {
                RunKind::Fatigued
            };
            let values = record_values(history, record, run, mode);
            let loads = recorded_loads(record, sim.load_nodes());
            (sim.model().clone(), record.q_rad.clone(), values, loads)
        }
        None => {
            let model = resolve_model(&config.model)
                .with_context(|| format!("--model {}", config.model))?;
            let model =
                scale_model(&model, &config.subject).context("scaling the model to the subject")?;
            let pose: Vec<(String, f64)> = args
                .pose
                .iter()
                .map(|p| parse_pair("--pose", p))
                .collect::<Result<_>>()?;
            let q = model.pose_from_degrees(&pose).context("--pose")?;
            let values = match mode {
                ColorMode::Strength => vec![1.0; model.muscles.len()],
                ColorMode::Activity => default_load_activities(&model, &q, &config)?,
            };
            let loads = model.default_loads.clone();
            (model, q, values, loads)
        }
    };
    for text in &args.values {
        let (name, v) = parse_pair("--value", text)?;
        let i = model.muscle_index(&name).with_context(|| {
            format!(
                "--value {text}: model '{}' has no muscle '{name}'",
                model.name
            )
        })?;
        values[i] = v as f32;
    }
    let highlighted_muscle = match &args.highlight {
        Some(name) => Some(model.muscle_index(name).with_context(|| {
            format!("--highlight: model '{}' has no muscle '{name}'", model.name)
        })?),
        None => None,
    };
    let options = BuildOptions {
        highlighted_muscle,
        loads: Some(loads),
        ..BuildOptions::default()
    };
    let scene = build(&model, &q, &values, mode, &options)
        .with_context(|| format!("building the scene of model '{}'", model.name))?;

    let mut renderer = OffscreenRenderer::new().context("setting up headless rendering")?;
    super::args::warn_if_slow([width, height], renderer.adapter());
    eprintln!(
        "adapter: {} ({}x multisampling)",
        renderer.adapter(),
        renderer.renderer.sample_count()
    );
    let style = RenderStyle::default();
    let aspect = renderer
        .renderer
        .scene_aspect(&scene, &style, width, height);
    let camera = OrbitCamera::from_preset(args.camera, &scene.bounds, aspect);
    renderer
        .render_png(&scene, &camera, width, height, &style, &args.out)
        .with_context(|| format!("rendering {}", args.out.display()))?;
    println!("wrote {} ({width}x{height})", args.out.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sizes parse as WIDTHxHEIGHT; zero, oversized or malformed sizes are errors.
    #[test]
    fn sizes_parse_and_bad_sizes_are_errors() {
        let parse = |t: &str| super::super::args::parse_size(t, [1, 1], "1280x720");
        assert_eq!(parse("1280x720").ok(), Some([1280, 720]));
        assert_eq!(parse("320X240").ok(), Some([320, 240]));
        for bad in ["1280", "0x10", "ax3", "10x-2", "1280x72000000", "16385x10"] {
            assert!(parse(bad).is_err(), "{bad}");
        }
    }

    /// NAME=NUMBER pairs parse; a missing '=' or a non-number is an error
    /// that quotes the option.
    #[test]
    fn pairs_parse_and_errors_name_the_option() {
        assert_eq!(
            parse_pair("--pose", "elbow_flex=90").ok(),
            Some(("elbow_flex".into(), 90.0))
        );
        let err = parse_pair("--pose", "elbow_flex").expect_err("no =");
        assert!(err.to_string().contains("--pose"));
        assert!(parse_pair("--value", "BIC=high").is_err());
        assert!(parse_pair("--value", "BIC=inf").is_err());
    }
}
