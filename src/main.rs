//! Command line of the myofatigue workbench.
//!
//! Every subcommand lives in its own file under `src/cli/`; this file only
//! dispatches. The numerics live in the library.

mod cli;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "myofatigue",
    version,
    about = "Workbench for muscle fatigue in musculoskeletal models"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// Smoke test of the window: step, write a screenshot of the window to
    /// this PNG and exit.
    #[arg(long, hide = true, global = false)]
    smoke_test: Option<std::path::PathBuf>,
    /// Steps the smoke test takes before its screenshot.
    #[arg(long, hide = true, default_value_t = 300)]
    smoke_steps: usize,
}

#[derive(Subcommand)]
enum Command {
    /// Hold one muscle at a constant target under a fatigue model and print its state over time.
    Fatigue(cli::fatigue::Args),
    /// Solve the muscle recruitment at one static pose and load, and print the muscle forces.
    Solve(cli::solve::Args),
    /// Run a fatigue simulation with its control run and report per-muscle changes.
    Simulate(Box<cli::simulate::Args>),
    /// Run the study's trials and print our figures beside the published ones.
    Validate(cli::validate::Args),
    /// EMG recordings: info, analysis, fatigue-rate fit, onsets.
    Emg(cli::emg::Args),
    /// Draw a model at a pose, muscles coloured by activity or strength, into a PNG.
    Render(Box<cli::render::Args>),
    /// Models: info (segments, coordinates, muscles, moment arms) and convert (to our TOML format).
    Model(cli::model::Args),
    /// Open the interactive workbench (the default without a subcommand).
    Gui(Box<cli::gui::Args>),
    /// Render the whole workbench (viewport, panels, plots) offscreen into a PNG.
    Snapshot(Box<cli::snapshot::Args>),
}

/// Piping output into `head` must end the program quietly, as other
/// command-line tools do, instead of panicking on a closed stdout.
fn restore_default_sigpipe() {
    #[cfg(unix)]
    // SAFETY: resetting a signal disposition to its default at start-up,
    // before any thread exists, has no memory-safety preconditions.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() -> std::process::ExitCode {
    restore_default_sigpipe();
    let cli = Cli::parse();
    let result: anyhow::Result<()> = match cli.command {
        None => cli::gui::run(
            cli::gui::Args {
                setup: cli::gui::default_setup(),
            },
            cli.smoke_test.map(|out| (cli.smoke_steps, out)),
        ),
        Some(Command::Gui(args)) => {
            cli::gui::run(*args, cli.smoke_test.map(|out| (cli.smoke_steps, out)))
        }
        Some(Command::Snapshot(args)) => cli::snapshot::run(*args),
        Some(Command::Solve(args)) => cli::solve::run(args),
        Some(Command::Simulate(args)) => cli::simulate::run(*args),
        Some(Command::Validate(args)) => cli::validate::run(args),
        Some(Command::Fatigue(args)) => cli::fatigue::run(args),
        Some(Command::Emg(args)) => cli::emg::run(args),
        Some(Command::Render(args)) => cli::render::run(*args),
        Some(Command::Model(args)) => cli::model::run(args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
