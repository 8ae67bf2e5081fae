//! `latentplan plan` as a user runs it: arguments, exit statuses and the JSON contract.

use std::path::PathBuf;
use std::process::{Command, Output};

fn scene_file(name: &str, json: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("latentplan-plan-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("the temp dir should be writable");
    let path = dir.join(name);
    std::fs::write(&path, json).expect("the scene should be writable");
    path
}

fn disk(test: &str) -> PathBuf {
    // One file per test: tests run in parallel and must not read a file another one is writing.
    scene_file(
        &format!("{test}.json"),
        r#"{"version": 1, "obstacles": [{"circle": {"center": [1.4, 0.0], "radius": 0.2}}]}"#,
    )
}

fn latentplan(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_latentplan"))
        .args(args)
        .output()
        .expect("the binary should run")
}

#[test]
fn json_result_has_the_contract_keys() {
    let scene = disk("json");
    let scene = scene.to_str().expect("a UTF-8 temp path");
    for planner in ["astar", "grid-astar"] {
        let out = latentplan(&[
            "plan",
            "--scene",
            scene,
            "--start",
            "-60,30",
            "--goal",
            "60,30",
            "--planner",
            planner,
            "--json",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value =
            serde_json::from_slice(&out.stdout).expect("stdout should be one JSON object");
        let mut keys: Vec<&str> = v
            .as_object()
            .expect("an object")
            .keys()
            .map(String::as_str)
            .collect();
        keys.sort_unstable();
        assert_eq!(
            keys,
            [
                "fallback_used",
                "first_collision",
                "joint_path",
                "latent_path",
                "length_joint_deg",
                "length_tip",
                "planner",
                "time_ms",
                "valid"
            ]
        );
        assert_eq!(v["planner"], planner);
        assert_eq!(v["joint_path"][0], serde_json::json!([-60.0, 30.0]));
        assert_eq!(v["valid"], true);
        assert!(v["first_collision"].is_null());
    }
}

#[test]
fn an_unrepaired_colliding_path_is_reported_invalid() {
    let scene = disk("unrepaired");
    let out = latentplan(&[
        "plan",
        "--scene",
        scene.to_str().expect("UTF-8"),
        "--start",
        "-60,30",
        "--goal",
        "60,30",
        "--planner",
        "straight",
        "--json",
        "--no-repair",
    ]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(v["valid"], false);
    assert!(v["first_collision"]["theta"].is_array());
    assert!(v["fallback_used"].is_null());
}

#[test]
fn bad_endpoints_exit_2_with_one_line() {
    let scene = disk("endpoints");
    let scene = scene.to_str().expect("UTF-8");
    for (start, needle) in [
        ("0,5", "in collision"),
        ("-100,5", "outside the joint limits"),
    ] {
        let out = latentplan(&[
            "plan",
            "--scene",
            scene,
            "--start",
            start,
            "--goal",
            "60,30",
            "--planner",
            "astar",
        ]);
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{err}");
    }
    let out = latentplan(&[
        "plan",
        "--scene",
        scene,
        "--goal",
        "60,30",
        "--planner",
        "astar",
    ]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "a missing start is a user error"
    );
}

#[test]
fn list_names_every_planner() {
    let out = latentplan(&["plan", "--list"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    let names: Vec<&str> = text
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    assert_eq!(
        names,
        [
            "straight",
            "astar",
            "astar-tip",
            "astar-smooth",
            "astar-clearance",
            "grid-astar",
            "rrt-connect"
        ]
    );
}
