//! The planner arena in the app, opened by a lesson link (`arena=N&seed=S`): it runs to the end
//! (planned off the UI thread, by the arena's own background), and its table is the one
//! `latentplan_core::arena` gives — and so
//! `latentplan bench success --scene FILE --seed S` prints (`crates/latentplan-cli/tests/`) —
//! on the same scene, seed and map.

use egui_kittest::kittest::Queryable as _;
use latentplan_app::app::{AppState, Theme};
use latentplan_app::doc::Options;
use latentplan_app::link::{self, lesson::Lesson, share::Shared};
use latentplan_app::pipeline::MapChoice;
use latentplan_app::plan::{Criterion, PlannerKind};
use latentplan_core::arena::Arena;
use latentplan_core::planner::PlanContext;
use latentplan_harness::*;

#[test]
fn the_arena_of_a_lesson_link_runs_to_the_cores_table() {
    let scene = scene("one-obstacle");
    let shared = Shared {
        scene: scene.clone(),
        planner: PlannerKind::LatentAstar,
        criterion: Criterion::Joint,
        replay: false,
    };
    let fragment = format!(
        "{}&arena=8&seed=5",
        link::encode(&shared, &Lesson::default())
    );
    // On the generator's map (the page's default is the exact chart, which the arena runs
    // beside the shipped map as its own row).
    let state = AppState {
        theme: Theme::Light,
        options: Options {
            adapt: false,
            map: MapChoice::Generator,
            ..Options::default()
        },
        ..AppState::default()
    };
    let mut h = open_fragment(state, &fragment);
    let mut frames = 0;
    while h
        .state()
        .sections
        .arena
        .summary()
        .is_none_or(|s| s.done < s.queries)
    {
        h.step();
        frames += 1;
        assert!(frames < 2000, "the arena did not finish");
    }
    h.step();
    h.get_by_label("Arena: compare the planners");
    h.get_by_label("Copy table");
    let got = h
        .state()
        .sections
        .arena
        .summary()
        .expect("ran")
        .table(false);

    let mask = scene.mask();
    let map = latentplan_core::model::shipped()
        .expect("the shipped weights decode")
        .scene(&mask);
    let ctx = PlanContext::new(&mask, &map);
    let mut arena = Arena::new(&ctx, 8, 5, vec!["shipped".into()]).expect("runs");
    arena.finish(&[&ctx]);
    assert_eq!(got, arena.summary().table(false));
}
