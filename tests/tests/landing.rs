//! The landing page as a first visitor sees it: the default scene and settings, which plan on
//! the exact chart of the free piece holding start and goal (`latentplan_core::chart`): the
//! first path shown is valid without any repair, on the full 128 × 128 latent grid.

use latentplan_app::app::AppState;
use latentplan_app::pipeline::{ChartState, FULL, MapChoice};
use latentplan_app::plan::PlannerKind;
use latentplan_harness::*;

#[test]
fn the_landing_pages_first_path_is_valid_without_repair() {
    let defaults = AppState::default();
    assert_eq!(defaults.map, MapChoice::Chart);
    assert_eq!(defaults.planner, PlannerKind::LatentAstar);
    let state = AppState {
        teach_open: false,
        ..defaults
    };
    let h = open_state(state, WINDOW);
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
}
