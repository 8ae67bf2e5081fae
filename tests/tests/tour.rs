//! A lesson link as a teacher would send it (controls hidden, a fixed seed, the tour open),
//! and the tour driven through its labels as a learner would: the highlighted view, the
//! *predict first* sketch with the C-space hidden until it is revealed, Back and Next.

use egui::{Event, PointerButton, Pos2, pos2};
use egui_kittest::kittest::{NodeT as _, Queryable as _};
use latentplan_app::LatentPlanApp;
use latentplan_app::app::{AppState, Theme};
use latentplan_app::doc::Options;
use latentplan_app::link::{self, lesson::Lesson, share::Shared};
use latentplan_app::plan::{Criterion, PlannerKind};
use latentplan_app::views::Palette;
use latentplan_core::cspace::{CSpace, JointGrid};
use latentplan_harness::*;

type H = egui_kittest::Harness<'static, LatentPlanApp>;

const fn rgb(c: egui::Color32) -> [u8; 3] {
    [c.r(), c.g(), c.b()]
}

fn lesson_link(keys: &str) -> String {
    let shared = Shared {
        scene: scene("one-obstacle"),
        planner: PlannerKind::LatentAstar,
        criterion: Criterion::Joint,
        replay: false,
    };
    format!("{}&{keys}", link::encode(&shared, &Lesson::default()))
}

fn open_link(fragment: &str) -> H {
    let state = AppState {
        theme: Theme::Light,
        options: Options {
            adapt: false,
            ..Options::default()
        },
        ..AppState::default()
    };
    open_fragment(state, fragment)
}

fn click(h: &mut H, label: &str) {
    h.get_by_label(label).click();
    h.step();
    h.step();
}

/// The text of the label containing `part`.
fn text_of(h: &H, part: &str) -> String {
    h.query_by_label_contains(part)
        .and_then(|n| {
            let node = n.accesskit_node();
            node.value().or_else(|| node.label())
        })
        .unwrap_or_else(|| panic!("no label containing {part:?}"))
}

/// Pixels of the joint view within 12 of the C-space gray.
fn gray_pixels(h: &mut H) -> usize {
    let image = views(h).remove(1).1;
    image
        .pixels()
        .filter(|p| close(**p, rgb(Palette::LIGHT.obstacle), 12))
        .count()
}

fn drag(h: &mut H, from: Pos2, to: Pos2) {
    let button = |pos, pressed| Event::PointerButton {
        pos,
        button: PointerButton::Primary,
        pressed,
        modifiers: egui::Modifiers::NONE,
    };
    h.event(Event::PointerMoved(from));
    h.step();
    h.event(button(from, true));
    h.step();
    for k in 1..=8 {
        h.event(Event::PointerMoved(from + (to - from) * (k as f32 / 8.0)));
        h.step();
    }
    h.event(button(to, false));
    h.step();
}

#[test]
fn a_lesson_link_hides_what_it_names_and_fixes_the_seed() {
    let h = open_link(&lesson_link(
        "hide=tools,gallery,metrics&seed=7&show=mesh,obstacles",
    ));
    let app = h.state();
    assert_eq!(app.doc.seed(), 7);
    assert!(
        app.doc.pipe.manifold.is_some(),
        "show=mesh turns the mesh on"
    );
    assert!(
        app.doc.colour_by_obstacle(),
        "show=obstacles colours by obstacle"
    );
    assert!(app.doc.messages().is_empty(), "{:?}", app.doc.messages());
    assert!(
        h.query_by_label("Random scene").is_none(),
        "the tools are hidden"
    );
    assert!(h.query_by_label("Planning").is_some());
    assert!(h.query_by_label_contains("Gallery").is_none());
    assert!(h.query_by_label("Metrics").is_none());
    assert!(app.tour.is_none());
}

#[test]
fn a_bad_lesson_link_says_why_and_keeps_the_scene() {
    let h = open_link(&lesson_link("hide=toolbar&tour=99"));
    let app = h.state();
    assert_eq!(app.doc.scene().obstacles, scene("one-obstacle").obstacles);
    let texts: Vec<&str> = app.doc.messages().iter().map(|m| m.text.as_str()).collect();
    assert!(
        texts.iter().any(|t| t.contains("no panel \"toolbar\"")),
        "{texts:?}"
    );
    assert!(
        texts
            .iter()
            .any(|t| t.contains("tour step 99 is out of range"))
    );
    // The default for a bad step: the tour from its start.
    text_of(&h, "Tour 1 of 9");
}

#[test]
fn the_tour_steps_through_a_prediction_and_back() {
    let mut h = open_link(&lesson_link("tour=workspace"));
    text_of(&h, "Tour 1 of 9: The arm and its world");
    // The workspace view is outlined.
    let image = frame(&mut h);
    let ws = view_rect(&h, WORKSPACE);
    let goal = rgb(Palette::LIGHT.goal);
    assert!(color_near(
        &image,
        pos2(ws.min.x - 4.5, ws.center().y),
        1,
        goal,
        30
    ));
    let before = gray_pixels(&mut h);
    assert!(before > 1000, "the C-space shows: {before} gray pixels");

    click(&mut h, "Next ▶");
    text_of(&h, "Tour 2 of 9: Predict first");
    let hidden = gray_pixels(&mut h);
    assert!(
        hidden < before / 10,
        "the C-space is hidden while the learner predicts: {hidden} gray pixels of {before}"
    );
    // Sketch along the obstacle's band: poses that sweep a link across the disk.
    let cs = CSpace::compute(&scene("one-obstacle").mask(), JointGrid::EVALUATION);
    let hit = cs
        .collides
        .iter()
        .position(|c| *c)
        .map(|k| cs.grid.point(k + 20 * cs.grid.n2))
        .expect("the obstacle collides somewhere");
    let map = ViewMap::of(&h, JOINT);
    drag(
        &mut h,
        map.pos(hit.x, hit.y),
        map.pos(hit.x + 12.0, hit.y + 4.0),
    );
    click(&mut h, "Reveal");
    let score = text_of(&h, "You marked");
    assert!(score.contains("% of them collide"), "{score}");
    assert!(!score.starts_with("You marked 0 "), "{score}");
    assert!(gray_pixels(&mut h) > before / 2, "revealed");
    failed_if_any(snapshot_views(&mut h, "tour_predict"));

    click(&mut h, "Next ▶");
    text_of(&h, "Tour 3 of 9: Its C-space");
    click(&mut h, "◀ Back");
    text_of(&h, "Tour 2 of 9");
    click(&mut h, "End tour");
    assert!(h.state().tour.is_none());
    assert!(h.query_by_label_contains("Tour 2 of 9").is_none());
}

#[test]
fn the_plan_step_replays_the_search_and_the_failure_step_loads_a_failing_scene() {
    let mut h = open_link(&lesson_link("tour=plan"));
    settle(&mut h);
    h.step();
    let replay = h
        .state()
        .doc
        .replay
        .as_ref()
        .expect("the plan step opens the replay");
    assert!(replay.planner.is_latent());
    click(&mut h, "Next ▶");
    settle(&mut h);
    text_of(&h, "Tour 7 of 9: Where the learned map fails");
    let doc = &h.state().doc;
    assert!(doc.replay.is_none() && !doc.options().adapt);
    let metrics = doc.pipe.metrics.expect("scored");
    assert!(
        metrics.precision < 0.6,
        "the shipped map fails here: {metrics:?}"
    );
    click(&mut h, "Next ▶");
    assert!(
        h.state().doc.options().adapt,
        "the adapt step adapts the map"
    );
    click(&mut h, "Next ▶");
    settle(&mut h);
    // The last step: the exact chart of the free piece, with no latent in an obstacle.
    text_of(&h, "Tour 9 of 9: ");
    let pipe = &h.state().doc.pipe;
    assert!(pipe.chart_shown(), "{:?}", pipe.chart);
    let metrics = pipe.metrics.expect("scored");
    assert_eq!(metrics.precision, 1.0, "{metrics:?}");
    click(&mut h, "Finish");
    assert!(h.state().tour.is_none());
}
