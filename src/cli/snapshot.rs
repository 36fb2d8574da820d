//! `myofatigue snapshot`: the whole workbench (viewport, panels, plots)
//! rendered offscreen into a PNG, from a session file or a set-up.

use std::path::PathBuf;
use std::time::Instant;

use super::args::{check_image_extension, heading, CameraArg, ColorArg};
use super::setup::SetupArgs;
use anyhow::{bail, Context, Result};
use myofatigue::app::{HeadlessUi, RunsShown, Session, Tab, Workbench};
use myofatigue::render::write_png_atomic;

/// Tabs of the lower panel on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TabArg {
    /// Time series of the simulation.
    Plots,
    /// Fatigue models compared on the same task (run to --time).
    Compare,
    /// The EMG view (with --emg FILE).
    Emg,
}

/// `--run` of `snapshot`: the runs shown in the viewport.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RunArg {
    /// The fatigued run.
    Fatigued,
    /// The control run.
    Control,
    /// Both side by side.
    SideBySide,
}

/// Options of `myofatigue snapshot`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Restore this session file (the set-up flags are then left out).
    #[arg(long, help_heading = heading::MODEL, conflicts_with = super::setup::SETUP_GROUP)]
    pub session: Option<PathBuf>,
    /// Model, subject, protocol, fatigue and recruitment (as for `simulate`).
    #[command(flatten)]
    pub setup: SetupArgs,
    /// Simulated time to show (s); the simulation is stepped up to it.
    #[arg(long, default_value_t = 30.0, help_heading = heading::VIEW)]
    pub time: f64,
    /// Runs in the viewport.
    #[arg(long, alias = "runs", value_enum, ignore_case = true, default_value = "fatigued", help_heading = heading::VIEW)]
    pub run: RunArg,
    /// What the muscle colours show.
    #[arg(long, value_enum, ignore_case = true, default_value = "activity", help_heading = heading::VIEW)]
    pub color: ColorArg,
    /// Old spelling of `--color strength`.
    #[arg(long, hide = true, conflicts_with = "color")]
    pub strength: bool,
    /// Muscle to highlight in the viewport and plots.
    #[arg(long, alias = "select", help_heading = heading::VIEW)]
    pub highlight: Option<String>,
    /// Muscles to plot, NAME,NAME,... [default: the most active].
    #[arg(long, value_delimiter = ',', help_heading = heading::VIEW)]
    pub plot: Vec<String>,
    /// Lower panel tab.
    #[arg(long, value_enum, ignore_case = true, default_value = "plots", help_heading = heading::VIEW)]
    pub tab: TabArg,
    /// Viewpoint.
    #[arg(long, value_enum, ignore_case = true, default_value = "side", help_heading = heading::VIEW)]
    pub camera: CameraArg,
    /// Frame size WIDTHxHEIGHT in pixels.
    #[arg(long, default_value = "1600x1000", help_heading = heading::VIEW)]
    pub size: String,
    /// Pixels per point (UI scale, as a high-DPI screen would set it).
    #[arg(long, default_value_t = 1.0, help_heading = heading::VIEW)]
    pub scale: f32,
    /// EMG recording to open in the EMG tab.
    #[arg(long, help_heading = heading::EMG)]
    pub emg: Option<PathBuf>,
    /// Sampling rate of a text EMG recording without a time column (Hz).
    #[arg(long, default_value_t = 1000.0, help_heading = heading::EMG)]
    pub emg_rate: f64,
    /// Output image (.png).
    #[arg(long, help_heading = heading::OUTPUT)]
    pub out: PathBuf,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    let started = Instant::now();
    // The workbench needs at least 200x150 pixels to lay out its panels.
    let size = super::args::parse_size(&args.size, [200, 150], "1600x1000")?;
    check_image_extension(&args.out)?;
    if !(args.time.is_finite() && args.time >= 0.0) {
        bail!(
            "--time {}: must be a non-negative number of seconds",
            args.time
        );
    }
    if !(args.scale.is_finite() && (0.5..=4.0).contains(&args.scale)) {
        bail!("--scale {}: must lie in 0.5..4", args.scale);
    }
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        if !dir.is_dir() {
            bail!(
                "--out {}: folder {} does not exist",
                args.out.display(),
                dir.display()
            );
        }
    }
    let mut wb = match &args.session {
        Some(path) => {
            let (session, sim) = Session::load(path)?;
            let mut wb = Workbench::from_session(session, sim);
            let spinner = super::progress::spinner("re-simulating the session");
            let caught_up = wb.catch_up_now();
            if let Some(s) = spinner {
                s.finish_and_clear();
            }
            caught_up.context("re-simulating the session")?;
            wb
        }
        None => {
            let config = args.setup.to_config()?;
            Workbench::new(config).context("setting up the simulation")?
        }
    };
    // Records sit at k * dt; show the one at --time (or the protocol's end).
    let dt = wb.simulation().dt_s();
    // Records beyond the protocol's end are never made (at most MAX_STEPS).
    let last_record = wb.simulation().total_steps().saturating_sub(1);
    let wanted = (args.time / dt).round().min(last_record as f64) as usize + 1;
    let have = wb.history().len();
    if wanted > have {
        super::progress::run_steps(wanted - have, |n| wb.step_now(n))
            .context("stepping the simulation")?;
    } else {
        wb.view_mut().scrub_time_s = Some(args.time);
    }
    let stepped = started.elapsed().as_secs_f64();
    if let Some(name) = &args.highlight {
        if !wb.select_muscle_by_name(name) {
            bail!("--highlight: the model has no muscle '{name}'");
        }
    }
    if let Some(name) = args
        .plot
        .iter()
        .find(|n| wb.history().muscle_index(n).is_none())
    {
        bail!("--plot: the model has no muscle '{name}'");
    }
    {
        let view = wb.view_mut();
        if !args.plot.is_empty() {
            view.plotted_muscles = args.plot.clone();
        }
        view.tab = match args.tab {
            TabArg::Plots => Tab::Plots,
            TabArg::Compare => Tab::Compare,
            TabArg::Emg => Tab::Emg,
        };
        view.runs = match args.run {
            RunArg::Fatigued => RunsShown::Fatigued,
            RunArg::Control => RunsShown::Control,
            RunArg::SideBySide => RunsShown::SideBySide,
        };
        if args.strength || args.color == ColorArg::Strength {
            view.color = myofatigue::app::ColorChoice::Strength;
        }
    }
    wb.set_camera_preset(args.camera.0);
    if args.tab == TabArg::Compare {
        let steps = wb.history().len();
        wb.compare_now(steps)
            .context("comparing the fatigue models")?;
    }
    if let Some(path) = &args.emg {
        wb.open_emg(path, args.emg_rate);
        if let Some(e) = wb.emg_state().error.clone() {
            bail!("--emg {}: {e}", path.display());
        }
    }
    let mut ui = HeadlessUi::new(size, args.scale).context("setting up headless rendering")?;
    super::args::warn_if_slow(size, &ui.gpu.summary);
    ui.attach(&mut wb);
    let t_ui = Instant::now();
    // Three frames: egui sizes some panels and plots from the previous one.
    let img = ui.render(&mut wb, 3).context("rendering the workbench")?;
    let rendered = t_ui.elapsed().as_secs_f64();
    write_png_atomic(&img, &args.out).with_context(|| format!("writing {}", args.out.display()))?;
    eprintln!(
        "adapter: {}; simulation {:.2} s, 3 UI frames {:.2} s, total {:.2} s",
        ui.gpu.summary,
        stepped,
        rendered,
        started.elapsed().as_secs_f64()
    );
    println!(
        "wrote {} ({}x{}) at t = {:.2} s",
        args.out.display(),
        size[0],
        size[1],
        wb.shown_time_s().unwrap_or(0.0)
    );
    // The picture shows the error; the exit status says so too (a session
    // whose re-simulation differs from its saved history used to exit 0).
    if let Some(n) = wb
        .notice()
        .filter(|n| n.kind == myofatigue::app::NoticeKind::Error)
    {
        bail!(
            "the workbench shows an error (drawn into {}): {}",
            args.out.display(),
            n.text
        );
    }
    Ok(())
}
