//! Replaying a planner's search, driven through the widgets' labels as a user would: record it,
//! step through it node by node, read the counts, play it to the end; and a snapshot of each
//! planner's replay half-way (latent A*'s open and closed latents in all three views, grid
//! A*'s joint grid, RRT-Connect's two trees).

use egui_kittest::kittest::{NodeT as _, Queryable as _};
use latentplan_app::LatentPlanApp;
use latentplan_app::plan::PlannerKind;
use latentplan_harness::*;

type H = egui_kittest::Harness<'static, LatentPlanApp>;

fn click(h: &mut H, label: &str) {
    h.get_by_label(label).click();
    h.step();
    h.step();
}

/// The text of the replay's counts line.
fn counts_line(h: &H) -> String {
    h.query_by_label_contains("Step ")
        .and_then(|n| {
            // A label's text is its accesskit value.
            let node = n.accesskit_node();
            node.value().or_else(|| node.label())
        })
        .unwrap_or_else(|| panic!("no counts line"))
}

/// Opens the replay of `planner` on the one-obstacle scene, paused at its first step.
fn replay_of(planner: PlannerKind) -> H {
    let mut h = open(&scene("one-obstacle"), planner);
    click(&mut h, "▶ Replay the search");
    // The search is recorded off the UI thread: it opens on the frame after it arrives.
    for _ in 0..600 {
        if h.state().doc.replay.is_some() {
            break;
        }
        h.state_mut().doc.wait_for_recording(100.0);
        h.step();
    }
    assert!(h.state().doc.replay.is_some(), "the replay opened");
    click(&mut h, "⏸ Pause search");
    click(&mut h, "|◀ Restart");
    h
}

#[test]
fn a_latent_search_steps_node_by_node_without_a_collision_check() {
    let mut h = replay_of(PlannerKind::LatentAstar);
    assert!(h.state().doc.path_hidden(), "the path waits for the search");
    click(&mut h, "Step");
    let line = counts_line(&h);
    assert!(line.contains(": 1 nodes expanded"), "{line}");
    assert!(line.ends_with(" 0 collision checks"), "{line}");
    click(&mut h, "+10");
    assert!(counts_line(&h).contains(": 11 nodes expanded"));
    h.get_by_label_contains("No collision check during a latent search");
    // Played to the end, the counts are the whole search's, and the path is drawn again.
    click(&mut h, "▶ Play search");
    for _ in 0..(60.0 * latentplan_app::doc::REPLAY_SECONDS * 1.2) as usize {
        h.step();
    }
    let r = h.state().doc.replay.as_ref().expect("open");
    assert!(r.at_end() && !r.playing);
    assert_eq!(r.counts(), r.trace.counts());
    assert!(!h.state().doc.path_hidden());
    click(&mut h, "Close");
    assert!(h.state().doc.replay.is_none());
}

#[test]
fn a_joint_space_search_counts_its_checks() {
    let mut h = replay_of(PlannerKind::GridAstar);
    click(&mut h, "End");
    let line = counts_line(&h);
    let checks: usize = line
        .rsplit(", ")
        .next()
        .and_then(|s| s.strip_suffix(" collision checks"))
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{line}"));
    assert!(checks > 0, "{line}");
    h.get_by_label_contains("grid points labelled beforehand");
}

#[test]
fn each_planners_replay_matches_its_snapshot() {
    let mut failed = Vec::new();
    for (planner, name, nodes) in [
        (PlannerKind::LatentAstar, "replay_astar", 10),
        (PlannerKind::GridAstar, "replay_grid_astar", 10),
        (PlannerKind::RrtConnect, "replay_rrt", 3),
    ] {
        let mut h = replay_of(planner);
        // Half-way, in whole nodes: the same frame on every run.
        let total = h.state().doc.replay.as_ref().map_or(0, |r| {
            r.trace.steps().iter().filter(|s| s.is_node()).count()
        });
        let half = total / 2;
        for _ in 0..half / nodes {
            click(&mut h, if nodes == 10 { "+10" } else { "Step" });
            if nodes == 3 {
                click(&mut h, "Step");
                click(&mut h, "Step");
            }
        }
        assert!(h.state().doc.path_hidden());
        failed.extend(snapshot_views(&mut h, name));
    }
    assert!(failed.is_empty(), "{failed:#?}");
}
