//! Progress bars for the commands that run for seconds or minutes.
//!
//! Drawn on stderr, and only when stderr is a terminal: a pipe, a file or a
//! CI log gets no bar at all (no carriage returns, no bar glyphs), so what a
//! command writes there stays its messages and warnings. indicatif hides its
//! bars on non-terminals too; the explicit check makes that a promise of
//! this module rather than a default of the crate.

use indicatif::{ProgressBar, ProgressFinish, ProgressStyle};
use std::io::IsTerminal;
use std::time::Duration;

/// Simulation steps above which a bar is shown: about a second of work for
/// the arm model on one core.
pub const MIN_STEPS: usize = 2000;

/// Steps a run advances between updates of its bar.
pub const CHUNK_STEPS: usize = 200;

/// Whether bars are drawn: stderr is a terminal.
pub fn enabled() -> bool {
    std::io::stderr().is_terminal()
}

/// A bar over `len` items counted in `unit` (e.g. "steps"), or `None`
/// when stderr is not a terminal.
pub fn bar(len: u64, unit: &str) -> Option<ProgressBar> {
    enabled().then(|| new_bar(len, unit))
}

/// A spinner with `message` that shows the elapsed time while a single long
/// call runs, or `None` when stderr is not a terminal.
pub fn spinner(message: impl Into<String>) -> Option<ProgressBar> {
    enabled().then(|| new_spinner(message.into()))
}

fn new_bar(len: u64, unit: &str) -> ProgressBar {
    // Cleared when dropped too: an error leaves no half-drawn bar above it.
    let bar = ProgressBar::new(len).with_finish(ProgressFinish::AndClear);
    // `unit` is plain text in the template: braces would be placeholders.
    let unit = unit.replace(['{', '}'], "");
    bar.set_style(
        ProgressStyle::with_template(&format!(
            "{{bar:40}} {{pos}}/{{len}} {unit} {{elapsed_precise}} eta {{eta}} {{msg}}"
        ))
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

fn new_spinner(message: String) -> ProgressBar {
    let bar = ProgressBar::new_spinner().with_finish(ProgressFinish::AndClear);
    bar.set_style(
        ProgressStyle::with_template("{spinner} {msg} {elapsed_precise}")
            .unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    bar.set_message(message);
    bar.enable_steady_tick(Duration::from_millis(120));
    bar
}

/// Runs `total` steps through `step` (which takes a count and returns how
/// many it took) in chunks of [`CHUNK_STEPS`], with a bar when the run is
/// longer than [`MIN_STEPS`]. Stops early when `step` takes none (the run
/// has ended) and returns the steps taken.
pub fn run_steps<E>(
    total: usize,
    mut step: impl FnMut(usize) -> Result<usize, E>,
) -> Result<usize, E> {
    let shown = if total > MIN_STEPS {
        bar(total as u64, "steps")
    } else {
        None
    };
    let mut done = 0;
    let result = loop {
        if done >= total {
            break Ok(done);
        }
        match step(CHUNK_STEPS.min(total - done)) {
            Ok(0) => break Ok(done),
            Ok(n) => {
                done += n;
                if let Some(b) = &shown {
                    b.inc(n as u64);
                }
            }
            Err(e) => break Err(e),
        }
    };
    if let Some(b) = shown {
        b.finish_and_clear();
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The chunks add up to the total, none is larger than a chunk, and a
    /// step that takes nothing ends the loop.
    #[test]
    fn run_steps_takes_the_total_in_chunks() {
        let mut calls = Vec::new();
        let taken = run_steps::<()>(450, |n| {
            calls.push(n);
            Ok(n)
        });
        assert_eq!(taken, Ok(450));
        assert_eq!(calls, vec![200, 200, 50]);

        let mut left = 230;
        let taken = run_steps::<()>(1000, |n| {
            let k = n.min(left);
            left -= k;
            Ok(k)
        });
        assert_eq!(taken, Ok(230), "ends when the run has no steps left");

        let mut calls = 0;
        let err = run_steps(1000, |n| {
            calls += 1;
            if calls == 2 {
                Err("no solution")
            } else {
                Ok(n)
            }
        });
        assert_eq!(err, Err("no solution"));
        assert_eq!(calls, 2, "stops at the first error");
    }

    /// Under `cargo test` stderr is captured or piped, not a terminal: no
    /// bar is made at all.
    #[test]
    fn no_bar_without_a_terminal() {
        if enabled() {
            eprintln!("stderr is a terminal here; the check needs a pipe");
            return;
        }
        assert!(bar(10, "steps").is_none());
        assert!(spinner("work").is_none());
    }
}
