//! `myofatigue render`: a model at a pose, muscles coloured by activity or
//! strength, drawn offscreen into a PNG.

use std::path::PathBuf;

use super::args::{check_image_extension, heading, CameraArg, ColorArg};
use super::setup::SetupArgs;
use anyhow::{bail, Context, Result};
use myofatigue::dynamics::{equilibrium_over, MotionState};
use myofatigue::import::resolve_model;
use myofatigue::model::scaling::scale_model;
use myofatigue::model::Model;
use myofatigue::recruitment::{solve, RecruitmentError, RecruitmentProblem};
use myofatigue::render::{OffscreenRenderer, OrbitCamera, RenderStyle};
use myofatigue::scene::{build, BoneStyle, BuildOptions, ColorMode};
use myofatigue::scene::{record_values, recorded_loads};
use myofatigue::sim::{RunKind, SimConfig, Simulation};

/// `--run` of `render`: which run's instant is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RunArg {
    /// The fatigued run.
    Fatigued,
    /// The control run (no fatigue).
    Control,
}

/// `--bones` of `render`: how bones are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BonesArg {
    /// Bone meshes where the model has them (the built-in models ship
    /// MyoSuite's), procedural shapes elsewhere.
    Meshes,
    /// Procedural capsules and rings everywhere (faster frames).
    Procedural,
}

/// Options of `myofatigue render`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Model, subject, protocol, fatigue and recruitment (as for `simulate`).
    #[command(flatten)]
    pub setup: SetupArgs,
    /// Simulate to this time (s) and draw that instant.
    ///
    /// The instant's pose, load and muscle values are drawn. Without it the
    /// model stands at its default pose (or --pose), coloured by the
    /// recruitment of its default loads.
    #[arg(long, help_heading = heading::VIEW)]
    pub time: Option<f64>,
    /// Run drawn with --time.
    #[arg(long, value_enum, ignore_case = true, default_value = "fatigued", help_heading = heading::VIEW)]
    pub run: RunArg,
    /// Old spelling of `--run control`.
    #[arg(long, hide = true, conflicts_with = "run")]
    pub control: bool,
    /// Coordinate values NAME=DEG,... (without --time); others keep their defaults.
    #[arg(long, value_delimiter = ',', help_heading = heading::PROTOCOL)]
    pub pose: Vec<String>,
    /// What the muscle colours show.
    #[arg(long, value_enum, ignore_case = true, default_value = "activity", help_heading = heading::VIEW)]
    pub color: ColorArg,
    /// Muscle values NAME=VALUE,... overriding the computed ones.
    ///
    /// Activities, or F_cem/F_max with --color strength.
    #[arg(long = "value", value_delimiter = ',', help_heading = heading::VIEW)]
    pub values: Vec<String>,
    /// Viewpoint.
    #[arg(long, value_enum, ignore_case = true, default_value = "side", help_heading = heading::VIEW)]
    pub camera: CameraArg,
    /// Frame size WIDTHxHEIGHT in pixels.
    #[arg(long, default_value = "1280x720", help_heading = heading::VIEW)]
    pub size: String,
    /// Muscle to highlight.
    #[arg(long, help_heading = heading::VIEW)]
    pub highlight: Option<String>,
    /// Bone meshes, or the procedural shapes.
    #[arg(long, value_enum, ignore_case = true, default_value = "meshes", help_heading = heading::VIEW)]
    pub bones: BonesArg,
    /// Output image (.png).
    #[arg(long, help_heading = heading::OUTPUT)]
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

/// Activities of a recruitment, or its error with the coordinates no muscle
/// can hold on its own.
type Recruited = std::result::Result<Vec<f32>, (RecruitmentError, Vec<String>)>;

/// Activities of the recruitment of the model's default loads at `q`, over
/// the balanced coordinates less `supported` (the names --supported gives).
/// Where the muscles cannot balance them the model is drawn all the same,
/// with zero activity, after one warning that names the coordinates: a
/// picture never depends on a recruitment succeeding.
fn default_load_activities(
    model: &Model,
    q: &[f64],
    config: &SimConfig,
    supported: &[String],
) -> Result<Vec<f32>> {
    let mut rows = Vec::new();
    for i in model.balanced_coordinates() {
        if !supported
            .iter()
            .any(|s| s.trim() == model.coordinates[i].name)
        {
            rows.push(i);
        }
    }
    for name in supported.iter().map(|s| s.trim()).filter(|s| !s.is_empty()) {
        if model.coordinate_index(name).is_none() {
            bail!(
                "--supported {name}: model '{}' has no coordinate '{name}'",
                model.name
            );
        }
    }
    let state = MotionState::at_rest(q.to_vec());
    let strengths: Vec<f64> = model.muscles.iter().map(|m| m.strength_n).collect();
    let floors = model.min_activations();
    let recruit = |rows: &[usize]| -> Result<Recruited> {
        let eq = equilibrium_over(model, &state, &model.default_loads, rows)?;
        let problem = RecruitmentProblem {
            coordinate_names: &eq.coordinate_names,
            muscle_names: &eq.muscle_names,
            moment_arms_m: &eq.moment_arms_m,
            required_n_m: &eq.required_n_m,
            strengths_n: &strengths,
            min_activities: &floors,
        };
        Ok(match solve(&problem, &config.recruitment_options()) {
            Ok(sol) => Ok(sol.activities.iter().map(|&a| a as f32).collect()),
            Err(e) => {
                let alone = eq.rows_no_muscle_can_hold();
                Err((e, alone))
            }
        })
    };
    let (first_error, mut unbalanced) = match recruit(&rows)? {
        Ok(activities) => return Ok(activities),
        Err(failed) => failed,
    };
    // Which coordinates a rig would have to hold for the rest to balance:
    // each failed recruitment names one (plus those no muscle can hold on
    // its own), taken out until the others balance (at most one round per
    // coordinate), so the hint's --supported list is one that works.
    let mut error = first_error.clone();
    let mut verified = false;
    for _ in 0..rows.len() {
        if let RecruitmentError::Unbalanceable { coordinate, .. } = &error {
            if !unbalanced.contains(coordinate) {
                unbalanced.push(coordinate.clone());
            }
        } else if unbalanced.is_empty() {
            break;
        }
        let left: Vec<usize> = rows
            .iter()
            .copied()
            .filter(|&i| !unbalanced.contains(&model.coordinates[i].name))
            .collect();
        match recruit(&left)? {
            Ok(_) => {
                verified = true;
                break;
            }
            Err((e, alone)) => {
                let before = unbalanced.len();
                for name in alone {
                    if !unbalanced.contains(&name) {
                        unbalanced.push(name);
                    }
                }
                let named_new = matches!(&e, RecruitmentError::Unbalanceable { coordinate, .. } if !unbalanced.contains(coordinate));
                if unbalanced.len() == before && !named_new {
                    break;
                }
                error = e;
            }
        }
    }
    let hint = if verified {
        super::hints::supported_hint(&unbalanced, supported)
    } else {
        format!("The recruitment failed: {first_error}.")
    };
    eprintln!(
        "warning: the muscles of model '{}' cannot balance its default loads at the pose; drawn with zero activity. {hint}",
        model.name,
    );
    Ok(vec![0.0; model.muscles.len()])
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    let [width, height] = super::args::parse_size(&args.size, [1, 1], "1280x720")?;
    check_image_extension(&args.out)?;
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
    let mut config = match args.time {
        Some(_) => args.setup.to_config()?,
        None => args.setup.to_config_for_drawing()?,
    };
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
            for note in sim.notes() {
                eprintln!("note: {note}");
            }
            let steps = (t / sim.dt_s()).round() as usize + 1;
            super::progress::run_steps(steps, |n| sim.step_n(n))?;
            let history = sim.history();
            let record = history
                .at_time(t)
                .context("the simulation recorded no step")?;
            let run = match (args.control, args.run) {
                (true, _) | (_, RunArg::Control) => RunKind::Control,
                (false, RunArg::Fatigued) => RunKind::Fatigued,
            };
            let values = record_values(history, record, run, mode);
            let loads = recorded_loads(record, sim.load_nodes());
            (sim.model().clone(), record.q_rad.clone(), values, loads)
        }
        None => {
            // The library's error names the file (or the unknown built-in name).
            let model = resolve_model(&config.model).context("loading the model")?;
            let model =
                scale_model(&model, &config.subject).context("scaling the model to the subject")?;
            let pose: Vec<(String, f64)> = args
                .pose
                .iter()
                .map(|p| parse_pair("--pose", p))
                .collect::<Result<_>>()?;
            let q = model.pose_from_degrees(&pose).context("--pose")?;
            for note in model.range_notes(&q) {
                eprintln!("note: {note}");
            }
            let values = match mode {
                ColorMode::Strength => vec![1.0; model.muscles.len()],
                ColorMode::Activity => {
                    let supported = args.setup.supported.as_deref().unwrap_or(&[]);
                    default_load_activities(&model, &q, &config, supported)?
                }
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
        bones: match args.bones {
            BonesArg::Meshes => BoneStyle::Meshes,
            BonesArg::Procedural => BoneStyle::Procedural,
        },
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
    let camera = OrbitCamera::from_preset_in(args.camera.0, &scene.bounds, aspect, scene.frame);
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
