//! The command line's shared behaviour, run as a binary: the logger, progress
//! bars only on terminals, one vocabulary of flags across the subcommands,
//! image formats from `--out`'s extension, and an unreadable model said once.

use std::collections::BTreeMap;
use std::process::{Command, Output};

fn bin() -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_myofatigue"));
    cmd.env_remove("RUST_LOG");
    cmd
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A short `fatigue` run: a second of work would be too much for a check
/// of the logger.
const QUICK: [&str; 5] = ["fatigue", "--duration", "1", "--dt", "0.1"];

/// `RUST_LOG=debug` shows our debug lines on stderr, in env_logger's
/// format; without `RUST_LOG` neither stream carries a log line.
#[test]
fn logger_follows_rust_log_and_is_quiet_by_default() {
    let with = bin()
        .args(QUICK)
        .env("RUST_LOG", "debug")
        .output()
        .expect("runs");
    assert!(with.status.success(), "{}", stderr(&with));
    let err = stderr(&with);
    assert!(
        err.lines()
            .any(|l| l.starts_with("[DEBUG myofatigue") && l.contains("fatigue")),
        "no debug line on stderr:\n{err}"
    );
    assert!(
        !stdout(&with).contains("DEBUG"),
        "log lines belong on stderr"
    );

    let without = run(&QUICK);
    assert!(without.status.success());
    for (name, text) in [("stdout", stdout(&without)), ("stderr", stderr(&without))] {
        for level in ["[DEBUG", "[INFO", "[TRACE"] {
            assert!(!text.contains(level), "{name} has {level} lines:\n{text}");
        }
    }
    // The same table either way: the logger adds nothing to stdout.
    assert_eq!(stdout(&with), stdout(&without));
}

/// Bytes a progress bar writes: carriage returns, escape sequences, the bar's
/// glyphs.
fn has_progress_characters(text: &str) -> bool {
    text.contains('\r')
        || text.contains('\u{1b}')
        || text.contains('█')
        || text.contains('░')
        || text.contains(" eta ")
}

/// A simulation long enough for a bar (more than 2000 steps), its stderr a
/// pipe: stderr holds no progress characters.
#[test]
fn no_progress_bar_in_a_pipe() {
    let o = run(&["simulate", "--duration", "25", "--dt", "0.01"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        !has_progress_characters(&err),
        "progress in a pipe: {err:?}"
    );
    assert!(stdout(&o).contains("muscle"), "the summary is printed");
}

/// The same run on a terminal (a pseudo-terminal from `script`) does draw a
/// bar, so the check above is not passing for want of a bar.
#[test]
fn progress_bar_on_a_terminal() {
    let has_script = Command::new("script")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !has_script {
        eprintln!("`script` (util-linux) is not installed: no pseudo-terminal, check skipped");
        return;
    }
    let line = format!(
        "{} simulate --duration 25 --dt 0.01",
        env!("CARGO_BIN_EXE_myofatigue")
    );
    let o = Command::new("script")
        .args(["-q", "-e", "-c", &line, "/dev/null"])
        .env("TERM", "xterm")
        .env_remove("RUST_LOG")
        .output()
        .expect("script runs");
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.contains("steps") && has_progress_characters(&text),
        "no bar on a terminal:\n{text}"
    );
}

/// The flags of `cmd -h` under their headings: `--flag` -> heading.
fn flags_by_heading(cmd: &[&str]) -> BTreeMap<String, String> {
    let mut args = cmd.to_vec();
    args.push("-h");
    let o = run(&args);
    assert!(o.status.success(), "{cmd:?}: {}", stderr(&o));
    let mut heading = String::new();
    let mut flags = BTreeMap::new();
    for line in stdout(&o).lines() {
        if !line.starts_with(' ') && line.ends_with(':') {
            heading = line.trim_end_matches(':').to_string();
            continue;
        }
        // "  -h, --help  ..." or "      --model <MODEL>  ...".
        let item = line.trim_start();
        let item = match item.split_once(", ") {
            Some((short, rest)) if short.len() == 2 && short.starts_with('-') => rest,
            _ => item,
        };
        if !item.starts_with("--") {
            continue;
        }
        let flag: String = item.chars().take_while(|c| !c.is_whitespace()).collect();
        flags.insert(flag, heading.clone());
    }
    flags
}

const COMMANDS: [&[&str]; 9] = [
    &["fatigue"],
    &["solve"],
    &["simulate"],
    &["validate"],
    &["render"],
    &["model", "info"],
    &["model", "convert"],
    &["gui"],
    &["snapshot"],
];

/// A flag sits under the same heading in every subcommand that has it, and
/// the set-up flags are grouped (Model, Subject, Protocol, Fatigue,
/// Recruitment); the summary `-h` keeps to short lines.
#[test]
fn one_flag_one_heading_everywhere() {
    let mut seen: BTreeMap<String, (String, String)> = BTreeMap::new();
    for cmd in COMMANDS {
        let flags = flags_by_heading(cmd);
        assert!(!flags.is_empty(), "{cmd:?}: no flags found");
        for (flag, heading) in flags {
            // Ungrouped flags ("Options") are a command's own: simulate's
            // --out, --json and --history-mb, the global --max-input-mb.
            if heading == "Options" {
                continue;
            }
            let name = cmd.join(" ");
            match seen.get(&flag) {
                Some((h, first)) => assert_eq!(
                    h, &heading,
                    "{flag}: under '{h}' in {first}, under '{heading}' in {name}"
                ),
                None => {
                    seen.insert(flag, (heading, name));
                }
            }
        }
    }
    for (flag, heading) in [
        ("--model", "Model"),
        ("--sex", "Subject"),
        ("--protocol", "Protocol"),
        ("--load", "Protocol"),
        ("--force", "Protocol"),
        ("--fatigue", "Fatigue"),
        ("--criterion", "Recruitment"),
        ("--color", "View"),
        ("--run", "View"),
        ("--highlight", "View"),
        ("--out", "Output"),
    ] {
        assert_eq!(
            seen.get(flag).map(|(h, _)| h.as_str()),
            Some(heading),
            "{flag}"
        );
    }
    for cmd in [&["render"][..], &["snapshot"], &["simulate"]] {
        let mut args = cmd.to_vec();
        args.push("-h");
        let text = stdout(&run(&args));
        for line in text.lines() {
            assert!(line.chars().count() <= 100, "{cmd:?}: long line: {line}");
        }
    }
}

/// The old spellings still work but are not offered in the help.
#[test]
fn old_spellings_are_hidden_aliases() {
    let help = stdout(&run(&["render", "--help"]));
    assert!(!help.contains("--control"), "{help}");
    let help = stdout(&run(&["snapshot", "--help"]));
    for old in ["--strength ", "--select", "--runs"] {
        assert!(!help.contains(old), "{old} in snapshot help");
    }
    let help = stdout(&run(&["fatigue", "-h"]));
    assert!(
        help.contains("--fatigue") && !help.contains("--model"),
        "{help}"
    );

    // fatigue --model X is fatigue --fatigue X.
    let new = run(&["fatigue", "--fatigue", "ma2009", "--duration", "5"]);
    let old = run(&["fatigue", "--model", "ma2009", "--duration", "5"]);
    let default = run(&["fatigue", "--duration", "5"]);
    assert!(new.status.success() && old.status.success());
    assert_eq!(stdout(&new), stdout(&old));
    assert_ne!(stdout(&new), stdout(&default), "the flag has an effect");

    // solve --load NODE=F is solve --force NODE=F.
    let fixture = ["solve", "--model", "tests/fixtures/arm2dof.toml", "--json"];
    let with = |flag: &str| {
        let mut args = fixture.to_vec();
        args.extend([flag, "hand=0,-35,0"]);
        let o = run(&args);
        assert!(o.status.success(), "{flag}: {}", stderr(&o));
        stdout(&o)
    };
    let force = with("--force");
    assert_eq!(force, with("--load"));
    assert_ne!(force, stdout(&run(&fixture)), "the force has an effect");

    // Both spellings of a flag together are one flag given twice.
    let o = run(&[
        "snapshot", "--run", "control", "--runs", "control", "--out", "x.png",
    ]);
    assert!(!o.status.success());
}

/// Named values are checked by the parser before any work, which lists the
/// possible ones; case and the old short forms of `--sex` still parse.
#[test]
fn named_values_are_checked_by_the_parser() {
    let cases: [(&[&str], &str, &str); 9] = [
        (&["simulate", "--protocol", "swim"], "--protocol", "dynamic"),
        (&["simulate", "--resist", "up"], "--resist", "extension"),
        (&["simulate", "--sex", "x"], "--sex", "female"),
        (&["simulate", "--fatigue", "xia"], "--fatigue", "3cc-r"),
        (&["simulate", "--trial", "arm"], "--trial", "elbow-dynamic"),
        (
            &["simulate", "--loaded-phase", "up"],
            "--loaded-phase",
            "both",
        ),
        (&["fatigue", "--joint", "wrist"], "--joint", "shoulder"),
        (
            &["render", "--color", "red", "--out", "x.png"],
            "--color",
            "strength",
        ),
        (
            &["snapshot", "--camera", "under", "--out", "x.png"],
            "--camera",
            "front",
        ),
    ];
    for (args, flag, possible) in cases {
        let o = run(args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: a parser error\n{err}");
        let first = err.lines().next().unwrap_or_default();
        assert!(
            first.contains("invalid value") && first.contains(flag),
            "{args:?}: {err}"
        );
        assert!(
            err.contains("possible values") && err.contains(possible),
            "{args:?}: {err}"
        );
    }
    let o = run(&[
        "simulate",
        "--sex",
        "f",
        "--resist",
        "Flexion",
        "--protocol",
        "ISOMETRIC",
        "--duration",
        "0.2",
        "--dt",
        "0.1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// `--out x.jpg` (or a name without an extension) is refused before any
/// work, naming the extensions that are written; nothing is created.
#[test]
fn image_out_needs_a_known_extension() {
    let dir = tempfile::tempdir().expect("temp dir");
    for cmd in ["render", "snapshot"] {
        for name in ["view.jpg", "view.JPEG", "view"] {
            let path = dir.path().join(name);
            let o = run(&[cmd, "--out", path.to_str().expect("utf-8 path")]);
            let err = stderr(&o);
            assert!(!o.status.success(), "{cmd} {name}: accepted");
            assert!(
                err.contains("known extensions: png") && err.contains(name),
                "{cmd} {name}: {err}"
            );
            assert_eq!(err.trim().lines().count(), 1, "{cmd} {name}: {err}");
            assert!(
                !err.contains("adapter"),
                "{cmd} {name}: refused only after the work: {err}"
            );
            assert!(!path.exists(), "{cmd} {name}: a file was written");
        }
    }
}

/// A model file that does not exist is said in one line that names the file
/// once and the system's reason once (it used to come twice: once in the
/// error's message, once as its source).
#[test]
fn missing_model_is_said_once() {
    let dir = tempfile::tempdir().expect("temp dir");
    let missing = dir.path().join("nosuch.toml");
    let missing = missing.to_str().expect("utf-8 path");
    let out = dir.path().join("x.png");
    let out = out.to_str().expect("utf-8 path");
    for args in [
        vec!["simulate", "--model", missing],
        vec!["solve", "--model", missing],
        vec!["render", "--model", missing, "--out", out],
        vec!["model", "info", missing],
        vec!["model", "convert", missing, "--out", out],
    ] {
        let o = run(&args);
        let err = stderr(&o);
        assert!(!o.status.success(), "{args:?}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert_eq!(err.matches("nosuch.toml").count(), 1, "{args:?}: {err}");
        assert_eq!(err.matches("(os error 2)").count(), 1, "{args:?}: {err}");
        assert!(err.contains("cannot read model file"), "{args:?}: {err}");
    }
}

/// The library's errors about a file keep the system's reason as their
/// source and out of their message, so a chain printed cause by cause
/// (anyhow's `{:#}`) says it once: the model, boundary-condition and
/// output-file errors.
#[test]
fn file_errors_say_the_reason_once_in_a_chain() {
    let dir = tempfile::tempdir().expect("temp dir");
    let errors: Vec<(String, Box<dyn std::error::Error + Send + Sync>)> = vec![
        (
            "nosuch.toml".into(),
            Box::new(
                myofatigue::model::load_model_file(&dir.path().join("nosuch.toml"))
                    .expect_err("no such model file"),
            ),
        ),
        (
            "nosuch.csv".into(),
            Box::new(
                myofatigue::protocol::MeasuredBoundary::read(&dir.path().join("nosuch.csv"))
                    .expect_err("no such boundary file"),
            ),
        ),
        (
            "run.csv".into(),
            Box::new(
                myofatigue::sim::write_atomically(&dir.path().join("no/such/run.csv"), |w| {
                    w.write_all(b"t_s\n")
                })
                .expect_err("no such folder"),
            ),
        ),
    ];
    for (file, err) in errors {
        let message = err.to_string();
        let reason = err
            .source()
            .unwrap_or_else(|| panic!("{message}: the io error is the source"))
            .to_string();
        assert!(message.contains(&file), "{message}");
        assert!(
            !message.contains(&reason),
            "'{message}' repeats its source '{reason}'"
        );
        let chain = format!("{:#}", anyhow::Error::from_boxed(err));
        assert_eq!(chain.matches(&reason).count(), 1, "{chain}");
    }
}
