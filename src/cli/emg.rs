//! `myofatigue emg`: reading, analysing and fitting EMG recordings.

pub mod analyze;
pub mod batch;
pub mod fit_rate;
pub mod info;
pub mod onsets;

use std::path::Path;

use anyhow::Context;
use clap::Subcommand;
use myofatigue::emg::io::{read_recording, ReadOptions, Recording, ShortColumns};

/// Arguments of `myofatigue emg`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    command: EmgCommand,
}

#[derive(Subcommand, Debug)]
enum EmgCommand {
    /// List the channels of a recording: rates, durations, missing values.
    Info(info::Args),
    /// Run the fatigue analysis (filter, windows, RMS/MPF slopes, Luttmann class) on one channel.
    Analyze(analyze::Args),
    /// Analyse a study's recordings listed in a table, several at once:
    /// slopes per recording, mean and SD, ANOVA and Tukey HSD per load.
    Batch(batch::Args),
    /// Fit the fatigue rate a of m = a * L through the origin.
    FitRate(fit_rate::Args),
    /// Detect muscle onsets.
    Onsets(onsets::Args),
}

/// Runs the `emg` subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    match args.command {
        EmgCommand::Info(a) => info::run(a),
        EmgCommand::Analyze(a) => analyze::run(a),
        EmgCommand::Batch(a) => batch::run(a),
        EmgCommand::FitRate(a) => fit_rate::run(a),
        EmgCommand::Onsets(a) => onsets::run(a),
    }
}

/// Options shared by the subcommands that read text recordings.
#[derive(clap::Args, Debug, Clone)]
pub struct ReadArgs {
    /// Sampling rate in Hz of a text file without a time column (a time
    /// column, labelled or, in a file without a header, a first column of
    /// evenly increasing seconds, gives it; a different --rate is an error).
    #[arg(long, help_heading = "Input")]
    pub rate: Option<f64>,
    /// Read a column whose values stop early (the rest of its cells empty) as
    /// a slower channel spanning the whole recording, instead of keeping the
    /// empty cells as missing values.
    #[arg(long, help_heading = "Input")]
    pub stretch_short_columns: bool,
}

impl ReadArgs {
    /// Library options from the command line.
    pub fn options(&self) -> ReadOptions {
        ReadOptions {
            rate_hz: self.rate,
            short_columns: if self.stretch_short_columns {
                ShortColumns::Stretch
            } else {
                ShortColumns::Keep
            },
            ..ReadOptions::default()
        }
    }
}

/// Reads a recording with context for the error message.
pub fn read(path: &Path, args: &ReadArgs) -> anyhow::Result<Recording> {
    read_recording(path, &args.options()).with_context(|| "reading a recording".to_string())
}

/// Writes `contents` to `path` atomically ([`myofatigue::atomic`]).
pub fn write_atomically(path: &Path, contents: &[u8]) -> anyhow::Result<()> {
    myofatigue::atomic::write_bytes_atomically(path, contents)
        .with_context(|| format!("writing {}", path.display()))
}
