//! *Colour by obstacle*: each C-space obstacle coloured by the shape (or painted cells) that
//! causes it, and hovering one obstacle in either view lights up the other.

use egui::{Event, Pos2};
use egui_kittest::kittest::Queryable as _;
use latentplan_app::LatentPlanApp;
use latentplan_app::plan::PlannerKind;
use latentplan_app::views::Palette;
use latentplan_app::views::causes::colour;
use latentplan_core::Scene;
use latentplan_core::cspace::{Causes, JointGrid};
use latentplan_harness::*;

type H = egui_kittest::Harness<'static, LatentPlanApp>;

const fn rgb(c: egui::Color32) -> [u8; 3] {
    [c.r(), c.g(), c.b()]
}

fn two_shapes() -> Scene {
    Scene::from_json(
        r#"{"version": 1, "obstacles": [
            {"circle": {"center": [1.5, 0.6], "radius": 0.25}},
            {"rect": {"min": [0.4, -1.5], "max": [0.8, -1.1]}}],
            "cells": [[4, 14], [4, 15]],
            "start": [-60, 60], "goal": [60, 60]}"#,
    )
    .expect("valid")
}

/// Pixels of `image` within 6 of `c` in every channel.
fn count(image: &image::RgbaImage, c: [u8; 3]) -> usize {
    image.pixels().filter(|p| close(**p, c, 6)).count()
}

fn hover(h: &mut H, at: Pos2) {
    h.event(Event::PointerMoved(at));
    h.step();
    h.step();
}

#[test]
fn each_obstacle_colours_its_c_space_and_hover_links_the_views() {
    let scene = two_shapes();
    let mut h = open(&scene, PlannerKind::LatentAstar);
    h.get_by_label("by obstacle").click();
    for _ in 0..50 {
        h.step();
        if h.state()
            .doc
            .pipe
            .obstacle_colours
            .as_ref()
            .is_some_and(|c| c.causes.is_done())
        {
            break;
        }
    }
    assert!(h.state().doc.colour_by_obstacle(), "the toggle is on");
    let colours = h
        .state()
        .doc
        .pipe
        .obstacle_colours
        .clone()
        .expect("computed");
    assert_eq!(
        colours.causes.regions.len(),
        3,
        "two shapes and one group of cells"
    );
    let joint = views(&mut h).remove(1).1;
    let pal = Palette::LIGHT;
    let tinted = |r: usize| rgb(latentplan_app::views::mix(pal.obstacle, colour(r), 0.6));
    for r in 0..3 {
        assert!(
            count(&joint, tinted(r)) > 30,
            "region {r} is coloured in the joint view"
        );
    }
    assert!(
        count(&joint, rgb(pal.obstacle)) < 30,
        "no C-space point left gray"
    );

    // Hovering the rectangle in the workspace lights its region in joint space.
    let ws = ViewMap::of(&h, WORKSPACE);
    hover(&mut h, ws.pos(0.6, -1.3));
    assert_eq!(h.state().doc.region_hover(), Some(1));
    let lit = views(&mut h).remove(1).1;
    assert!(
        count(&lit, rgb(colour(1))) > 100,
        "the rectangle's region is lit"
    );
    failed_if_any(snapshot_views(&mut h, "by_obstacle"));

    // Hovering a point of the circle's region in joint space names it.
    let causes = {
        let mut c = Causes::new(&scene, JointGrid::EVALUATION);
        while !c.advance() {}
        c
    };
    // A point well inside the region: its neighbours within 2° are the circle's too.
    let n2 = JointGrid::EVALUATION.n2;
    let inside = |k: usize| {
        (-2..=2).all(|di: isize| {
            (-2..=2).all(|dj: isize| {
                let m = k as isize + di * n2 as isize + dj;
                m >= 0 && causes.cause(m as usize) == Some(0)
            })
        })
    };
    let k = (0..JointGrid::EVALUATION.len())
        .find(|k| inside(*k))
        .expect("the circle's region has an inside");
    let q = JointGrid::EVALUATION.point(k);
    let jv = ViewMap::of(&h, JOINT);
    hover(&mut h, jv.pos(q.x, q.y));
    assert_eq!(h.state().doc.region_hover(), Some(0));
}
