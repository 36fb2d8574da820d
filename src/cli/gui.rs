//! `myofatigue gui` (and `myofatigue` with no subcommand): the workbench
//! window. Without a display it says so and points to the offscreen
//! commands.

use super::args::heading;
use super::setup::SetupArgs;
use anyhow::{bail, Context, Result};
use clap::Parser;
use myofatigue::app::{self, Session, SmokeTest, WindowError, WindowOptions, Workbench};
use std::path::PathBuf;

/// Open the interactive workbench.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Model, subject, protocol, fatigue and recruitment to start with (as for `simulate`).
    #[command(flatten)]
    pub setup: SetupArgs,
    /// Open this saved session: its set-up, view and history (the set-up
    /// flags are then left out). `simulate --save-session` and the
    /// workbench's Save write one.
    #[arg(long, help_heading = heading::MODEL, conflicts_with = super::setup::SETUP_GROUP)]
    pub session: Option<PathBuf>,
}

/// Only the set-up flags, to get their defaults.
#[derive(Parser)]
struct SetupOnly {
    #[command(flatten)]
    setup: SetupArgs,
}

/// The set-up flags at their defaults.
pub fn default_setup() -> SetupArgs {
    SetupOnly::parse_from(["myofatigue"]).setup
}

/// Opens the window; `smoke` runs the smoke test (steps, screenshot, exit).
pub fn run(args: Args, smoke: Option<(usize, PathBuf)>) -> Result<()> {
    let options = WindowOptions {
        smoke_test: smoke.map(|(steps, out)| SmokeTest { steps, out }),
    };
    let opened = match &args.session {
        Some(path) => {
            let (session, sim) = Session::load(path)?;
            app::run_workbench(Workbench::from_session(session, sim), options)
        }
        None => app::run(args.setup.to_config()?, options),
    };
    match opened {
        Ok(()) => Ok(()),
        Err(WindowError::NoDisplay) => bail!(
            "no display (DISPLAY and WAYLAND_DISPLAY are unset): `myofatigue snapshot --out ui.png` \
             renders the workbench offscreen, `myofatigue render --out view.png` the 3D view"
        ),
        Err(WindowError::Window(e)) => bail!(
            "cannot open a window ({e}): `myofatigue snapshot --out ui.png` renders the workbench \
             offscreen, `myofatigue render --out view.png` the 3D view"
        ),
        Err(e) => Err(e).context("running the workbench window"),
    }
}
