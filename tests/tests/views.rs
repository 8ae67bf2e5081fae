//! The app's three views rendered offscreen (wgpu on lavapipe): committed snapshots of fixed
//! scenes, the drawn C-space against the core's, the path in every view, and an interaction
//! driven through the widgets' labels.

use egui::{Event, PointerButton, Pos2};
use egui_kittest::kittest::Queryable as _;
use latentplan_app::plan::PlannerKind;
use latentplan_app::views::Palette;
use latentplan_core::cspace::{CSpace, JointGrid};
use latentplan_core::kinematics;
use latentplan_harness::*;

/// The light theme's colours the views draw with.
const BACKGROUND: [u8; 3] = rgb(Palette::LIGHT.bg);
const OBSTACLE: [u8; 3] = rgb(Palette::LIGHT.obstacle);
const PATH: [u8; 3] = rgb(Palette::LIGHT.path);
const COLLISION: [u8; 3] = rgb(Palette::LIGHT.collision);
/// The latent path (white over the latent colours).
const WHITE: [u8; 3] = [255, 255, 255];

const fn rgb(c: egui::Color32) -> [u8; 3] {
    [c.r(), c.g(), c.b()]
}

/// The share of gray among the joint view's raster pixels (gray or background; the axis labels,
/// path and handles excluded) may differ by this much from the share of those pixels that lie in
/// a 1° cell the core labels colliding (the difference: cells cut where pixel and cell edges
/// fall differently).
const CSPACE_SHARE_TOLERANCE: f64 = 0.005;
/// Of the 1° cells whose centre pixel is not under an overlay, the share that must show the
/// core's label (the rest: cells cut by the canvas edge rounding).
const CSPACE_CELL_AGREEMENT: f64 = 0.995;
/// Points along the path (its middle 80 %) that must find the path's colour within 2 pixels.
const PATH_HITS: f64 = 0.9;

fn press(harness: &egui_kittest::Harness<'_, latentplan_app::LatentPlanApp>, at: Pos2, down: bool) {
    harness.event(Event::PointerButton {
        pos: at,
        button: PointerButton::Primary,
        pressed: down,
        modifiers: egui::Modifiers::NONE,
    });
}

/// A mouse drag from `from` to `to` in `steps` moves, one frame each.
fn drag(
    harness: &mut egui_kittest::Harness<'_, latentplan_app::LatentPlanApp>,
    from: Pos2,
    to: Pos2,
    steps: usize,
) {
    harness.event(Event::PointerMoved(from));
    harness.step();
    press(harness, from, true);
    harness.step();
    for k in 1..=steps {
        let p = from + (to - from) * (k as f32 / steps as f32);
        harness.event(Event::PointerMoved(p));
        harness.step();
    }
    press(harness, to, false);
    harness.step();
    harness.event(Event::PointerGone);
    settle(harness);
}

#[test]
fn every_view_matches_its_snapshot() {
    let mut failures = Vec::new();
    for (name, scene_name, planner) in [
        ("empty", "empty", PlannerKind::LatentAstar),
        ("one_obstacle", "one-obstacle", PlannerKind::LatentAstar),
        ("clutter", "clutter", PlannerKind::LatentAstar),
        ("invalid_latent_path", "clutter-leak", PlannerKind::Straight),
    ] {
        let mut h = open(&scene(scene_name), planner);
        let doc = &h.state().doc;
        assert!(
            doc.pipe.grid().is_some(),
            "{name}: the mapping was not computed"
        );
        assert!(
            doc.pipe.path.is_ok(),
            "{name}: no path ({:?})",
            doc.pipe.path.as_ref().err()
        );
        if name == "invalid_latent_path" {
            assert!(
                doc.pipe.collision.is_some(),
                "{name}: the straight latent path should collide on this scene (with the shipped weights)"
            );
        } else {
            assert!(
                doc.pipe.collision.is_none(),
                "{name}: the path collides: {:?}",
                doc.pipe.collision
            );
        }
        failures.extend(snapshot_views(&mut h, name));
    }
    assert!(
        failures.is_empty(),
        "snapshots differ:\n{}",
        failures.join("\n")
    );
}

/// The dark theme in a window narrower than the side-by-side layout: the workspace and the
/// latent square side by side over the joint space, all three on the screen.
#[test]
fn the_dark_theme_and_the_narrow_layout_match_their_snapshots() {
    let mut h = open_with(
        &scene("clutter"),
        PlannerKind::LatentAstar,
        latentplan_app::app::Theme::Dark,
        [620.0, 1500.0],
    );
    let [w, j, l] = [WORKSPACE, JOINT, LATENT].map(|label| view_rect(&h, label));
    assert!(
        w.right() <= l.left() && w.bottom() <= j.top() && l.bottom() <= j.top(),
        "the workspace and the latent square should sit side by side over the joint space: \
         {w:?} {j:?} {l:?}"
    );
    assert!(
        j.bottom() <= 1500.0,
        "all three views should be on the screen: {j:?}"
    );
    assert_eq!(
        h.ctx.theme(),
        egui::Theme::Dark,
        "the dark theme should be on"
    );
    let failures = snapshot_views(&mut h, "dark_narrow");
    assert!(
        failures.is_empty(),
        "snapshots differ:\n{}",
        failures.join("\n")
    );
}

/// A phone, 390 × 844 points: the toolbar in two rows and all three views on the screen,
/// compared as one image from the top of the window to the bottom of the joint space (the side
/// panel below shows timings, which vary from run to run).
#[test]
fn a_phone_s_toolbar_and_views_match_their_snapshot() {
    let mut h = open_with(
        &latentplan_app::doc::default_scene(),
        PlannerKind::LatentAstar,
        latentplan_app::app::Theme::Light,
        [390.0, 844.0],
    );
    let [w, j, l] = [WORKSPACE, JOINT, LATENT].map(|label| view_rect(&h, label));
    for r in [w, j, l] {
        assert!(
            r.min.x >= 0.0 && r.max.x <= 390.0 && r.min.y >= 0.0 && r.max.y <= 844.0,
            "every view should be on the phone's screen: {w:?} {j:?} {l:?}"
        );
    }
    let image = frame(&mut h);
    let top = crop(
        &image,
        egui::Rect::from_min_max(Pos2::ZERO, egui::pos2(390.0, j.max.y + 4.0)),
    );
    let result = egui_kittest::try_image_snapshot_options(
        &top,
        "phone_top",
        &egui_kittest::SnapshotOptions::default(),
    );
    assert!(result.is_ok(), "phone_top: {:?}", result.err());
}

#[test]
fn an_invalid_path_is_marked_where_it_collides() {
    let mut h = open(&scene("clutter-leak"), PlannerKind::Straight);
    let hit = h
        .state()
        .doc
        .pipe
        .collision
        .expect("the straight latent path collides")
        .theta;
    let joint = ViewMap::of(&h, JOINT);
    let image = frame(&mut h);
    assert!(
        color_near(&image, joint.pos(hit.x, hit.y), 4, COLLISION, 40),
        "no collision mark at {hit} in the joint view"
    );
}

#[test]
fn the_drawn_cspace_matches_the_core() {
    let s = scene("clutter");
    let mut h = open(&s, PlannerKind::LatentAstar);
    h.get_by_label("generated").click();
    settle(&mut h);
    let exact = CSpace::compute(&s.mask(), JointGrid::EVALUATION);
    let joint = ViewMap::of(&h, JOINT);
    let image = frame(&mut h);
    let view = crop(&image, joint.rect);
    // Pixel by pixel, where no overlay (axis labels, the path, the handles) covers the raster:
    // the share drawn gray against the share of those pixels whose 1° cell the core labels
    // colliding.
    let (mut visible, mut gray, mut expected) = (0usize, 0usize, 0usize);
    for (x, y, p) in view.enumerate_pixels() {
        let is_gray = close(*p, OBSTACLE, 6);
        if !is_gray && !close(*p, BACKGROUND, 6) {
            continue;
        }
        let centre = joint.rect.min.round() + egui::vec2(x as f32 + 0.5, y as f32 + 0.5);
        let (t1, t2) = joint.world(centre);
        let cell = exact.grid.nearest_index(glam::DVec2::new(t1, t2));
        visible += 1;
        gray += usize::from(is_gray);
        expected += usize::from(exact.collides[cell]);
    }
    let n = view.width() as f64 * view.height() as f64;
    assert!(
        visible as f64 > 0.9 * n,
        "overlays cover {:.3} of the joint view",
        1.0 - visible as f64 / n
    );
    let (drawn, core) = (
        gray as f64 / visible as f64,
        expected as f64 / visible as f64,
    );
    assert!(
        (drawn - core).abs() <= CSPACE_SHARE_TOLERANCE,
        "gray on {drawn:.4} of the joint view's raster pixels, the core's C-space collides on {core:.4} of them"
    );
    // Cell by cell: the pixel at each 1° cell's centre, where it is not under an overlay.
    let (mut agree, mut seen) = (0usize, 0usize);
    for k in 0..exact.grid.len() {
        let q = exact.grid.point(k);
        let at = joint.pos(q.x, q.y);
        let p = *image.get_pixel(at.x as u32, at.y as u32);
        let (is_gray, is_blank) = (close(p, OBSTACLE, 6), close(p, BACKGROUND, 6));
        if is_gray || is_blank {
            seen += 1;
            agree += usize::from(is_gray == exact.collides[k]);
        }
    }
    let visible = seen as f64 / exact.grid.len() as f64;
    let share = agree as f64 / seen.max(1) as f64;
    assert!(visible > 0.9, "only {visible:.3} of the cells are visible");
    assert!(
        share >= CSPACE_CELL_AGREEMENT,
        "{share:.4} of the visible 1° cells show the core's label"
    );
}

#[test]
fn the_path_appears_in_all_three_views() {
    let mut h = open(&scene("clutter"), PlannerKind::LatentAstar);
    h.get_by_label("generated").click();
    settle(&mut h);
    let path = h.state().doc.pipe.path.clone().expect("a path");
    assert!(path.latent_is_plan, "latent A* plans in the latent square");
    let image = frame(&mut h);
    let middle = |n: usize| (n / 10)..(n - n / 10);
    let check = |label: &str, points: Vec<(f64, f64)>, color: [u8; 3]| {
        let map = ViewMap::of(&h, label);
        let range = middle(points.len());
        let hits = points[range.clone()]
            .iter()
            .filter(|(x, y)| color_near(&image, map.pos(*x, *y), 2, color, 40))
            .count();
        let share = hits as f64 / range.len() as f64;
        assert!(
            share >= PATH_HITS,
            "{label}: the path's colour found at {share:.2} of its points"
        );
    };
    let dense = |pts: &[glam::DVec2]| -> Vec<(f64, f64)> {
        pts.windows(2)
            .flat_map(|w| (0..8).map(move |k| w[0] + (w[1] - w[0]) * (k as f64 / 8.0)))
            .map(|p| (p.x, p.y))
            .collect()
    };
    check(JOINT, dense(&path.joints), PATH);
    let tips: Vec<glam::DVec2> = path
        .joints
        .iter()
        .map(|q| kinematics::forward(*q).tip)
        .collect();
    check(WORKSPACE, dense(&tips), PATH);
    check(LATENT, dense(&path.latent), WHITE);
}

/// Asserts that the view labelled `label` changed by more than `at_least` pixels between two
/// [`views`] of the app.
fn assert_view_changed(
    before: &[(&str, image::RgbaImage)],
    after: &[(&str, image::RgbaImage)],
    label: &str,
    at_least: usize,
    what: &str,
) {
    let pick = |v: &[(&str, image::RgbaImage)]| {
        v.iter()
            .position(|(l, _)| *l == label)
            .unwrap_or_else(|| panic!("no {label} in the views"))
    };
    let n = changed_pixels(&before[pick(before)].1, &after[pick(after)].1);
    assert!(n > at_least, "{what} changed {n} pixels of the {label}");
}

#[test]
fn drawing_dragging_and_planning_change_the_state_and_the_pixels() {
    let mut h = open(&scene("one-obstacle"), PlannerKind::LatentAstar);
    let before = views(&mut h);
    let obstacles = h.state().doc.scene().obstacles.len();

    // Draw a circle with the Circle tool, found by its label.
    h.get_by_label("○ Circle").click();
    h.step();
    let ws = ViewMap::of(&h, WORKSPACE);
    drag(&mut h, ws.pos(-0.5, -1.5), ws.pos(-0.3, -1.5), 6);
    let doc = &h.state().doc;
    assert_eq!(
        doc.scene().obstacles.len(),
        obstacles + 1,
        "the drag drew no obstacle"
    );
    let drawn = views(&mut h);
    for label in [WORKSPACE, JOINT] {
        assert_view_changed(&before, &drawn, label, 100, "a new obstacle");
    }

    // Drag the start handle in the joint view.
    let start = h.state().doc.end(latentplan_app::doc::End::Start);
    let joint = ViewMap::of(&h, JOINT);
    drag(
        &mut h,
        joint.pos(start.x, start.y),
        joint.pos(start.x + 20.0, start.y - 25.0),
        6,
    );
    let moved = h.state().doc.end(latentplan_app::doc::End::Start);
    assert!(
        (moved - start).length() > 20.0,
        "the start moved from {start} to {moved} only"
    );
    let dragged = views(&mut h);
    assert_view_changed(&drawn, &dragged, JOINT, 50, "moving the start");

    // Plan with another planner, chosen from the planner menu.
    let path_before = h.state().doc.pipe.path.clone().expect("a path").joints;
    h.get_by_role_and_label(egui::accesskit::Role::ComboBox, "Planner")
        .click();
    h.run_steps(2);
    h.get_by_label(PlannerKind::GridAstar.label()).click();
    settle(&mut h);
    let doc = &h.state().doc;
    assert_eq!(doc.planner(), PlannerKind::GridAstar);
    let path_after = doc.pipe.path.clone().expect("a path").joints;
    assert_ne!(
        path_before, path_after,
        "the new planner gave the same path"
    );
    let planned = views(&mut h);
    assert_view_changed(&dragged, &planned, JOINT, 50, "re-planning");

    // Play the path: the arm ends at the goal.
    h.get_by_label("▶ Play").click();
    settle(&mut h);
    assert_eq!(
        h.state().doc.anim.t,
        1.0,
        "the animation did not reach the goal"
    );
    let played = views(&mut h);
    assert_view_changed(&planned, &played, WORKSPACE, 50, "playing");
}
