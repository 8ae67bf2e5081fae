//! The landing page as a first visitor sees it: the default scene and settings, which plan on
//! the exact chart of the free piece holding start and goal (`latentplan_core::chart`): the
//! first path shown is valid without any repair, on the full 128 × 128 latent grid.

use egui_kittest::kittest::Queryable as _;
use latentplan_app::app::AppState;
use latentplan_app::pipeline::{ChartState, FULL, MapChoice};
use latentplan_app::plan::PlannerKind;
use latentplan_harness::*;

#[test]
fn the_landing_pages_first_path_is_valid_without_repair() {
    let defaults = AppState::default();
    assert_eq!(defaults.options.map, MapChoice::Chart);
    assert_eq!(defaults.planner, PlannerKind::LatentAstar);
    let state = AppState {
        teach_open: false,
        ..defaults
    };
    let mut h = open_state(state, WINDOW);
    let pipe = &h.state().doc.pipe;
    assert!(
        matches!(pipe.chart, ChartState::Shown(_)),
        "{:?}",
        pipe.chart
    );
    assert_eq!(
        pipe.grid_n(),
        FULL,
        "the full latent grid, not the coarse one"
    );
    let path = pipe
        .path
        .as_ref()
        .expect("the default start and goal are connected");
    assert!(path.latent_is_plan);
    assert_eq!(path.replans, 0, "no replanning");
    assert!(path.violation.is_none(), "{:?}", path.violation);
    assert!(pipe.collision.is_none());
    // Every node of the latent grid maps to a free pose.
    let nodes = pipe.grid_collides().expect("mapped");
    assert!(nodes.iter().all(|c| !c));
    failed_if_any(snapshot_views(&mut h, "landing_chart"));
}

#[test]
fn the_chart_of_a_cluttered_scene_keeps_every_latent_free() {
    // A dozen small obstacles, one beside the base: a scene unlike the training set.
    let state = AppState {
        scene_json: scene("clutter-wild").to_json(),
        teach_open: false,
        ..AppState::default()
    };
    let mut h = open_state(state, WINDOW);
    let pipe = &h.state().doc.pipe;
    assert!(pipe.chart_shown(), "{:?}", pipe.chart);
    let nodes = pipe.grid_collides().expect("mapped");
    let colliding = nodes.iter().filter(|c| **c).count();
    assert_eq!(
        colliding,
        0,
        "{colliding} of {} latent nodes collide",
        nodes.len()
    );
    failed_if_any(snapshot_views(&mut h, "clutter_chart"));
}

#[test]
fn the_map_choice_switches_between_the_chart_and_the_generator() {
    let state = AppState {
        teach_open: false,
        ..AppState::default()
    };
    let mut h = open_state(state, WINDOW);
    assert!(h.query_by_label("Adapt to this scene").is_none());
    h.get_by_label("generator").click();
    settle(&mut h);
    assert_eq!(h.state().doc.options().map, MapChoice::Generator);
    assert!(!h.state().doc.pipe.chart_shown());
    // The adapt toggle belongs to the generator's map and shows with it.
    h.get_by_label("Adapt to this scene").click();
    settle(&mut h);
    assert!(
        !h.state().doc.options().adapt,
        "the default was on; the click turned it off"
    );
    h.get_by_label("exact chart").click();
    settle(&mut h);
    assert_eq!(h.state().doc.options().map, MapChoice::Chart);
    assert!(h.query_by_label("Adapt to this scene").is_none());
}
