//! `latentplan bench success --scene FILE --seed N`: the app's arena on one scene, whose table
//! (without its times) is the one `latentplan_core::arena` gives in-process on the same scene,
//! seed and map — what the app's arena panel shows.

use std::process::Command;

use latentplan_core::Scene;
use latentplan_core::arena::Arena;
use latentplan_core::planner::PlanContext;

const SCENE: &str = r#"{"version": 1, "obstacles": [{"circle": {"center": [1.6, 1.2], "radius": 0.3}}],
  "start": [-60, 60], "goal": [60, 60]}"#;

#[test]
fn the_cli_arena_table_is_the_cores_on_the_same_scene_and_seed() {
    let dir = std::env::temp_dir().join(format!("latentplan-arena-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("the temp dir should be writable");
    let path = dir.join("scene.json");
    std::fs::write(&path, SCENE).expect("the scene should be writable");
    let out = Command::new(env!("CARGO_BIN_EXE_latentplan"))
        .args(["bench", "success", "--scene"])
        .arg(&path)
        .args(["--seed", "5", "--pairs", "8", "--out"])
        .arg(&dir)
        .output()
        .expect("the binary should run");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    let csv = std::fs::read_to_string(dir.join("arena.csv")).expect("arena.csv written");
    assert_eq!(
        csv.lines().count(),
        1 + 8 * 4,
        "one line per query and planner"
    );

    // The same arena in-process, on the shipped generator's map of the scene.
    let scene = Scene::from_json(SCENE).expect("valid");
    let mask = scene.mask();
    let map = latentplan_core::model::shipped()
        .expect("the shipped weights decode")
        .scene(&mask);
    let ctx = PlanContext::new(&mask, &map);
    let mut arena = Arena::new(&ctx, 8, 5, vec!["shipped".into()]).expect("runs");
    arena.finish(&[&ctx]);
    let want = arena.summary().table(false);
    // The CLI's table is the core's with an 11-character time column after the shared ones.
    let got: Vec<String> = stdout
        .lines()
        .skip_while(|l| !l.contains("connected queries"))
        .take(want.lines().count())
        .enumerate()
        .map(|(i, l)| {
            let keep = if i == 0 {
                usize::MAX
            } else {
                l.chars().count().saturating_sub(11)
            };
            l.chars().take(keep).collect::<String>()
        })
        .collect();
    assert_eq!(got.join("\n") + "\n", want, "CLI:\n{stdout}");
}
