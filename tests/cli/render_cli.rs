//! The `myofatigue render` subcommand end to end.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_myofatigue"))
}

/// Rendering the built-in arm with a pose, values and a camera writes a PNG
/// of the requested size and names the adapter on stderr.
#[test]
fn render_writes_a_png_of_the_requested_size() {
    let dir = std::env::temp_dir().join(format!("myofatigue-render-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let out = dir.join("arm.png");
    let result = bin()
        .args(["render", "--model", "arm", "--pose", "elbow_flexion=45"])
        .args(["--value", "BIClong=0.9,TRIlong=1.4", "--color", "activity"])
        .args(["--camera", "front", "--size", "200x150", "--out"])
        .arg(&out)
        .output()
        .expect("run binary");
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(result.status.success(), "failed: {stderr}");
    assert!(stderr.contains("adapter:"), "no adapter line in: {stderr}");
    let img = image::open(&out).expect("decode PNG").to_rgba8();
    assert_eq!(img.dimensions(), (200, 150));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Unknown coordinates and muscles and a missing output folder are clear
/// errors with a failing exit status, before any rendering.
#[test]
fn render_rejects_bad_arguments_with_clear_errors() {
    let cases: [(&[&str], &str); 3] = [
        (
            &["--pose", "wrist=10", "--out", "x.png"],
            "unknown coordinate 'wrist'",
        ),
        (
            &["--value", "nosuch=1", "--out", "x.png"],
            "no muscle 'nosuch'",
        ),
        (
            &["--out", "/nonexistent-folder-xyz/x.png"],
            "does not exist",
        ),
    ];
    for (args, expected) in cases {
        let result = bin().arg("render").args(args).output().expect("run binary");
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert!(!result.status.success(), "{args:?} succeeded");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
    }
}
