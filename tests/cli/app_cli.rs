//! The workbench's commands end to end: `snapshot` writes the whole UI as
//! a PNG, refuses bad input clearly, and the window says what to do
//! without a display.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_myofatigue"))
}

fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir =
        std::env::temp_dir().join(format!("myofatigue-app-cli-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// Standard deviation of the luma of an image, 0..255: a blank or
/// single-colour frame is near 0, a UI with text and plots far above.
fn luma_spread(img: &image::RgbaImage) -> f64 {
    let l: Vec<f64> = img
        .pixels()
        .map(|p| {
            0.2126 * f64::from(p.0[0]) + 0.7152 * f64::from(p.0[1]) + 0.0722 * f64::from(p.0[2])
        })
        .collect();
    let mean = l.iter().sum::<f64>() / l.len() as f64;
    (l.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / l.len() as f64).sqrt()
}

/// `snapshot` with set-up flags writes a PNG of the requested size showing
/// the workbench (not a blank frame), and names the adapter and timings.
#[test]
fn snapshot_writes_the_workbench_as_a_png() {
    let dir = temp_dir("png");
    let out = dir.join("ui.png");
    let result = bin()
        .args(["snapshot", "--load", "40", "--duration", "4", "--time", "2"])
        .args(["--size", "900x560", "--select", "BIClong", "--out"])
        .arg(&out)
        .output()
        .expect("run binary");
    let stderr = String::from_utf8_lossy(&result.stderr);
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert!(result.status.success(), "failed: {stderr}");
    assert!(stderr.contains("adapter:"), "{stderr}");
    assert!(stdout.contains("t = 2.00 s"), "{stdout}");
    let img = image::open(&out).expect("decode PNG").to_rgba8();
    assert_eq!(img.dimensions(), (900, 560));
    let spread = luma_spread(&img);
    assert!(
        spread > 20.0,
        "the frame looks blank (luma spread {spread:.1})"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `snapshot --session` restores a saved session; a broken session file,
/// an unknown muscle to select or plot, an EMG file that cannot be read, a
/// size beyond 16384 pixels and a missing output folder are errors that say
/// what is wrong, with a failing exit status and no PNG written.
#[test]
fn snapshot_refuses_bad_input_clearly() {
    let dir = temp_dir("bad");
    let bad = dir.join("bad-session.json");
    std::fs::write(&bad, "{ not json").expect("write");
    let out = dir.join("never.png");
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["--session".into(), bad.display().to_string()],
            "bad-session.json: line 1",
        ),
        (vec!["--select".into(), "NOPE".into()], "no muscle 'NOPE'"),
        (vec!["--size".into(), "12x9".into()], "--size 12x9"),
        (
            vec!["--size".into(), "1280x72000000".into()],
            "--size 1280x72000000",
        ),
        (
            vec!["--plot".into(), "BIClong,NOPE".into()],
            "no muscle 'NOPE'",
        ),
        (
            vec![
                "--emg".into(),
                dir.join("missing.c3d").display().to_string(),
            ],
            "missing.c3d",
        ),
    ];
    for (args, expected) in cases {
        // A session holds its own set-up: --duration beside it is refused.
        let setup: &[&str] = if args[0] == "--session" {
            &[]
        } else {
            &["--duration", "1"]
        };
        let result = bin()
            .arg("snapshot")
            .args(setup)
            .args(["--time", "0.1"])
            .args(&args)
            .arg("--out")
            .arg(&out)
            .output()
            .expect("run binary");
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert!(!result.status.success(), "{args:?} succeeded");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
        assert!(!out.exists(), "{args:?} wrote a PNG");
    }
    let result = bin()
        .args(["snapshot", "--out", "/no/such/folder/ui.png"])
        .output()
        .expect("run binary");
    assert!(!result.status.success());
    assert!(String::from_utf8_lossy(&result.stderr).contains("does not exist"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Without DISPLAY and WAYLAND_DISPLAY, `myofatigue` (the window) exits
/// with a failure and one line that points to `snapshot` and `render`.
#[test]
fn without_a_display_the_workbench_points_to_the_offscreen_commands() {
    let result = bin()
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("run binary");
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(!result.status.success());
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{stderr}");
    for needle in ["no display", "myofatigue snapshot", "myofatigue render"] {
        assert!(lines[0].contains(needle), "{stderr}");
    }
}

/// The trunk trial as flags, with `--supported ""` (the trunk rig supports
/// nothing): the snapshot reaches the requested time instead of the UI
/// finding a different set-up and starting again from t = 0.
#[test]
fn snapshot_of_the_trunk_trial_reaches_its_time() {
    let dir = temp_dir("trunk");
    let out = dir.join("ui.png");
    let result = bin()
        .args(["snapshot", "--model", "trunk", "--protocol", "isometric"])
        .args(["--coordinate", "trunk_flexion", "--node", "force_pad"])
        .args(["--resist", "extension", "--angle", "12.5", "--load", "50"])
        .args(["--duration", "4", "--supported", "", "--dt", "0.05"])
        .args(["--time", "2", "--size", "800x500", "--out"])
        .arg(&out)
        .output()
        .expect("run binary");
    let stderr = String::from_utf8_lossy(&result.stderr);
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert!(result.status.success(), "failed: {stderr}");
    assert!(stdout.contains("t = 2.00 s"), "{stdout}");
    let _ = std::fs::remove_dir_all(&dir);
}
