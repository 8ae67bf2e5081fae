//! The map adapts to the scene in front of the user (`latentplan_core::refine`), live: on a
//! wild scene where the shipped generator's map collapses, the app adapts it by itself, plans
//! on the adapted map, and the *Adapt to this scene* toggle brings the shipped map back.

use egui_kittest::kittest::Queryable as _;
use latentplan_app::app::{AppState, Theme};
use latentplan_app::doc::Options;
use latentplan_app::pipeline::{Adaptation, MapChoice};
use latentplan_app::plan::PlannerKind;
use latentplan_core::cspace::{CSpace, JointGrid};
use latentplan_core::refine;
use latentplan_harness::*;

/// Pixels of the latent view that differ by more than this (any channel) count as changed.
const CHANNEL_DIFFERENCE: u8 = 24;

#[test]
fn the_map_adapts_to_a_wild_scene_and_the_toggle_shows_the_shipped_one() {
    // Obstacles at the keep-out zone's edge: the shipped map sends every latent into them.
    let mut s = scene("wild/02-near-base");
    let cs = CSpace::compute(&s.mask(), JointGrid::EVALUATION);
    let piece = cs.target_piece(None).expect("the scene has free space");
    s.start = Some(cs.grid.point(piece.points[piece.points.len() / 4]));
    s.goal = Some(cs.grid.point(piece.points[3 * piece.points.len() / 4]));
    let state = AppState {
        scene_json: s.to_json(),
        planner: PlannerKind::LatentAstar,
        theme: Theme::Light,
        teach_open: false,
        // Adaptation fine-tunes the generator's map (the page's default is the exact chart).
        options: Options {
            map: MapChoice::Generator,
            adapt: true,
            ..Options::default()
        },
        ..AppState::default()
    };
    let mut h = open_state(state, WINDOW);
    let pipe = &h.state().doc.pipe;
    match pipe.adaptation {
        Adaptation::Done { steps, choice, .. } => {
            assert_eq!(steps, refine::DEFAULT_STEPS);
            assert!(choice.keeps_adapted(), "{choice:?}");
        }
        other => panic!("adaptation did not finish: {other:?}"),
    }
    assert!(pipe.adapted_shown());
    let adapted = pipe.metrics.expect("metrics once settled");
    assert!(pipe.path.is_ok(), "{:?}", pipe.path.as_ref().err());
    let adapted_latent = views(&mut h).remove(2).1;

    h.get_by_label("Adapt to this scene").click();
    settle(&mut h);
    let pipe = &h.state().doc.pipe;
    assert!(!pipe.adapted_shown());
    assert_eq!(pipe.adaptation, Adaptation::Off);
    let shipped = pipe.metrics.expect("metrics once settled");
    assert!(
        adapted.precision > shipped.precision + 0.3,
        "adapted {adapted:?}, shipped {shipped:?}"
    );
    assert!(adapted.iou > shipped.iou + 0.3);
    let shipped_latent = views(&mut h).remove(2).1;
    let changed = adapted_latent
        .pixels()
        .zip(shipped_latent.pixels())
        .filter(|(a, b)| {
            a.0.iter()
                .zip(b.0)
                .any(|(x, y)| x.abs_diff(y) > CHANNEL_DIFFERENCE)
        })
        .count();
    assert!(
        changed as f64 > 0.2 * adapted_latent.pixels().len() as f64,
        "the latent view should look different: {changed} pixels changed"
    );
}
