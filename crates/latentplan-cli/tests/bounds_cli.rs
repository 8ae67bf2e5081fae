//! Sizes a user can ask for are bounded: a clear one-line message and exit status 2, never an
//! allocation failure or hours of work.

use std::process::{Command, Output};

fn latentplan(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_latentplan"))
        .args(args)
        .output()
        .expect("the binary should run")
}

fn scene() -> std::path::PathBuf {
    let path = std::env::temp_dir().join(format!("latentplan-bounds-{}.json", std::process::id()));
    std::fs::write(&path, r#"{"version": 1}"#).expect("the temp dir should be writable");
    path
}

/// Runs `args`, expects exit 2 and a message on stderr containing `want`.
fn refused(args: &[&str], want: &str) {
    let out = latentplan(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(err.contains(want), "{args:?}: expected {want:?} in {err}");
    assert!(
        !err.contains("panicked") && !err.contains("backtrace"),
        "{err}"
    );
    assert!(out.stdout.is_empty(), "{args:?} printed output");
}

#[test]
fn grid_sizes_are_bounded() {
    let scene = scene();
    let scene = scene.to_str().expect("a UTF-8 temp path");
    refused(
        &["cspace", "--scene", scene, "--step", "1e-9"],
        "--step: step must be a number in [0.1, 145]",
    );
    refused(&["cspace", "--scene", scene, "--step", "nan"], "--step");
    refused(
        &["generate", "--scene", scene, "--grid", "100000x100000"],
        "more than 2048 a side",
    );
    refused(
        &["bench", "scalability", "--counts", "1,1000000000"],
        "more than a scene may hold (256)",
    );
    refused(
        &["bench", "scalability", "--scenes", "100000000"],
        "--scenes",
    );
    refused(&["bench", "success", "--pairs", "4000000000"], "--pairs");
}

#[test]
fn scenes_beyond_the_limits_are_refused() {
    let circles = vec![r#"{"circle": {"center": [1, 0], "radius": 0.1}}"#; 257].join(",");
    let path =
        std::env::temp_dir().join(format!("latentplan-bounds-big-{}.json", std::process::id()));
    std::fs::write(
        &path,
        format!(r#"{{"version": 1, "obstacles": [{circles}]}}"#),
    )
    .expect("the temp dir should be writable");
    refused(
        &["cspace", "--scene", path.to_str().expect("UTF-8")],
        "more than the 256 a scene may hold",
    );
}
