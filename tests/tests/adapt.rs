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
            assert_eq!(steps, refine::CHART_STEPS);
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

#[test]
fn the_gallerys_first_entry_shows_the_shipped_maps_membrane_beside_the_chart_and_the_adapted_map() {
    let mut h = open_state(AppState::default(), WINDOW);
    h.get_by_label_contains("Gallery").click();
    settle(&mut h);
    h.get_by_label("Why the map covers every obstacle")
        .scroll_to_me();
    h.run();
    h.get_by_label("Why the map covers every obstacle").click();
    settle(&mut h);
    let pipe = &h.state().doc.pipe;
    assert_eq!(pipe.adaptation, Adaptation::Off, "the paper's map first");
    let shipped = pipe.metrics.expect("metrics once settled");
    // The shipped map's border is the joint box's: latents lie over the obstacles.
    assert!(shipped.sample_precision < 1.0, "{shipped:?}");
    let over = |m: &latentplan_core::metrics::Metrics| 100.0 * (1.0 - m.sample_precision);
    let said_shipped = format!("{:.2} % under the shipped generator's map", over(&shipped));
    assert!(
        h.query_by_label_contains(&said_shipped).is_some(),
        "{said_shipped}"
    );

    // Adapted: its border freed and regressed toward the chart, the membrane thins or goes.
    h.get_by_label("Adapt to this scene").scroll_to_me();
    h.run();
    h.get_by_label("Adapt to this scene").click();
    for _ in 0..3 {
        settle(&mut h);
    }
    let pipe = &h.state().doc.pipe;
    assert!(
        matches!(
            pipe.adaptation,
            Adaptation::Done {
                toward_chart: true,
                ..
            }
        ),
        "{:?}",
        pipe.adaptation
    );
    assert!(pipe.adapted_shown());
    let adapted = pipe.metrics.expect("metrics once settled");
    assert!(
        adapted.sample_precision > shipped.sample_precision,
        "adapted {adapted:?}, shipped {shipped:?}"
    );
    let said_adapted = format!(
        "{:.2} % under the generator adapted toward the exact chart",
        over(&adapted)
    );
    assert!(
        h.query_by_label_contains(&said_adapted).is_some(),
        "{said_adapted}"
    );
    h.get_by_label_contains("Latent samples over an obstacle")
        .scroll_to_me();
    h.run();
    dump(&frame(&mut h), "gallery-cover-generator");

    h.get_by_label("The exact chart").scroll_to_me();
    h.run();
    h.get_by_label("The exact chart").click();
    settle(&mut h);
    assert!(h.state().doc.pipe.chart_shown());
    assert!(
        h.query_by_label_contains("0.00 % under the exact chart")
            .is_some()
    );
    for said in [&said_shipped, &said_adapted] {
        assert!(
            h.query_by_label_contains(said).is_some(),
            "the generator's figures are kept: {said}"
        );
    }
    h.get_by_label_contains("Latent samples over an obstacle")
        .scroll_to_me();
    h.run();
    dump(&frame(&mut h), "gallery-cover-chart");
}
