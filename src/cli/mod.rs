//! Subcommands of the `myofatigue` binary, one file each.

pub mod args;
pub mod cohort;
pub mod emg;
pub mod fatigue;
pub mod gui;
pub mod hints;
pub mod model;
pub mod progress;
pub mod render;
pub mod setup;
pub mod simulate;
pub mod snapshot;
pub mod solve;
pub mod validate;

/// An error and its causes on one line, `context: cause: cause`, leaving out
/// a cause whose text the line already holds (library errors name their
/// source in their own message, so `{:#}` printed it twice, e.g.
/// "(os error 2): No such file or directory (os error 2)").
pub fn error_message(err: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in err.chain() {
        let text = cause.to_string();
        if line.contains(&text) {
            continue;
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(&text);
    }
    line
}

#[cfg(test)]
mod tests {
    use super::error_message;

    /// A cause already in the message is not repeated; other causes follow
    /// in order.
    #[test]
    fn each_cause_is_said_once() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "No such file (os error 2)");
        let wrapped = anyhow::Error::new(io)
            .context("run.csv: cannot write: No such file (os error 2)")
            .context("writing the history");
        assert_eq!(
            error_message(&wrapped),
            "writing the history: run.csv: cannot write: No such file (os error 2)"
        );
        let plain = anyhow::anyhow!("inner").context("outer");
        assert_eq!(error_message(&plain), "outer: inner");
    }
}
