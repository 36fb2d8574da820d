//! Command line of the myofatigue workbench.
//!
//! Every subcommand lives in its own file under `src/cli/`; this file only
//! dispatches. The numerics live in the library.

mod cli;

/// mimalloc instead of the system allocator: a simulation records a dozen
/// per-muscle vectors a step and frees them all with its history, a pattern
/// glibc's allocator serves slowly (its bins for chunks of a few hundred
/// bytes consolidate on every free; on a cohort of the elbow plan malloc
/// and free were ~16 % of the time).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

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
    /// Largest input file read, in MiB [default: 1024, or MYOFATIGUE_MAX_INPUT_MB].
    #[arg(long, global = true, value_parser = clap::value_parser!(u64).range(1..))]
    max_input_mb: Option<u64>,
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
    /// Cohorts: run a plan's subjects x trials in parallel (sharded over a job array), merge, report.
    Cohort(cli::cohort::Args),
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

/// Crates of the graphics stack that log much at info and debug: kept at
/// warnings and errors unless `RUST_LOG` names them (`RUST_LOG=debug`
/// shows our own debug lines, `RUST_LOG=debug,wgpu_core=debug` theirs too).
const NOISY_CRATES: [&str; 4] = ["wgpu", "wgpu_core", "wgpu_hal", "naga"];

/// Installs the logger on stderr: `log::warn!`/`error!` (wgpu's uncaptured
/// errors among them) are shown by default, `RUST_LOG` sets the levels as
/// env_logger reads it (e.g. `RUST_LOG=info`, `RUST_LOG=myofatigue=debug`).
fn install_logger() {
    let mut builder = env_logger::Builder::new();
    builder
        .target(env_logger::Target::Stderr)
        .filter_level(log::LevelFilter::Warn);
    for name in NOISY_CRATES {
        builder.filter_module(name, log::LevelFilter::Warn);
    }
    if let Ok(spec) = std::env::var("RUST_LOG") {
        // Later directives replace earlier ones of the same name, so
        // `RUST_LOG=wgpu_core=info` still reaches the graphics crates.
        builder.parse_filters(&spec);
    }
    // Fails only if a logger is already installed, which nothing here does.
    let _ = builder.try_init();
}

/// Parses the command line; every command takes negative numbers as flag
/// values (`--angle -10`, `--rate -1` reaches the range check instead of
/// being taken for an unknown flag).
fn parse_cli() -> Cli {
    use clap::{CommandFactory, FromArgMatches};
    fn allow_negative(cmd: clap::Command) -> clap::Command {
        cmd.allow_negative_numbers(true)
            .mut_subcommands(allow_negative)
    }
    let matches = allow_negative(Cli::command()).get_matches();
    Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit())
}

fn main() -> std::process::ExitCode {
    restore_default_sigpipe();
    install_logger();
    myofatigue::atomic::install_signal_cleanup();
    let cli = parse_cli();
    log::debug!(
        "myofatigue {}: {:?}",
        env!("CARGO_PKG_VERSION"),
        std::env::args().collect::<Vec<_>>()
    );
    if let Some(mb) = cli.max_input_mb {
        myofatigue::input::set_max_input_bytes(mb.saturating_mul(1 << 20));
    }
    let result: anyhow::Result<()> = match cli.command {
        None => cli::gui::run(
            cli::gui::Args {
                setup: cli::gui::default_setup(),
                session: None,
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
        Some(Command::Cohort(args)) => cli::cohort::run(args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {}", cli::error_message(&err));
            if let Some(hint) = cli::hints::recruitment_hint(&err) {
                eprintln!("hint: {hint}");
            }
            std::process::ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    /// clap's own checks of the definition: ids named in conflicts and
    /// requirements exist, no flag is defined twice, defaults parse.
    #[test]
    fn command_line_definition_is_consistent() {
        use clap::CommandFactory;
        super::Cli::command().debug_assert();
    }
}
