//! A finger drag, with the events eframe's web runner sends for one: `pointerdown` and
//! `touchstart` each press, `touchmove` moves, `pointerup` and `touchend` each release.

use egui::{Event, PointerButton, Pos2, TouchDeviceId, TouchId, TouchPhase};
use egui_kittest::Harness;
use latentplan_app::LatentPlanApp;
use latentplan_app::app::Theme;
use latentplan_app::doc::End;
use latentplan_app::plan::PlannerKind;
use latentplan_harness::{ViewMap, WORKSPACE, open, open_with, scene, settle};

fn button(at: Pos2, pressed: bool) -> Event {
    Event::PointerButton {
        pos: at,
        button: PointerButton::Primary,
        pressed,
        modifiers: egui::Modifiers::NONE,
    }
}

fn touch(at: Pos2, phase: TouchPhase) -> Event {
    Event::Touch {
        device_id: TouchDeviceId(0),
        id: TouchId(1),
        phase,
        pos: at,
        force: None,
    }
}

/// `touchstart` at `from` (a press and a touch), then `steps` frames of `touchmove` to `to`.
fn finger(h: &mut Harness<'_, LatentPlanApp>, from: Pos2, to: Pos2, steps: usize) {
    h.event(button(from, true));
    h.event(touch(from, TouchPhase::Start));
    h.step();
    for k in 1..=steps {
        let p = from + (to - from) * (k as f32 / steps as f32);
        h.event(Event::PointerMoved(p));
        h.event(touch(p, TouchPhase::Move));
        h.step();
    }
}

/// `touchend` at `to` (a release, the pointer gone, the touch ended), and the app settled.
fn release(h: &mut Harness<'_, LatentPlanApp>, to: Pos2) {
    h.event(button(to, false));
    h.event(Event::PointerGone);
    h.event(touch(to, TouchPhase::End));
    settle(h);
}

#[test]
fn a_finger_drags_the_start_tip() {
    let mut h = open(&scene("empty"), PlannerKind::LatentAstar);
    let ws = ViewMap::of(&h, WORKSPACE);
    let q0 = h.state().doc.end(End::Start);
    let tip = latentplan_core::kinematics::forward(q0).tip;
    let (from, to) = (ws.pos(tip.x, tip.y), ws.pos(tip.x - 0.3, tip.y - 0.3));
    // eframe runs a frame inside `pointerdown`, before `touchstart` presses again.
    h.event(button(from, true));
    h.step();
    finger(&mut h, from, to, 10);
    // … and a frame inside `pointerup`, before `touchend` releases again.
    h.event(button(to, false));
    h.step();
    release(&mut h, to);
    let q1 = h.state().doc.end(End::Start);
    assert_ne!(q0, q1, "the start did not move");
}

/// On a phone (390 × 844): the tip is small on screen, so the finger moves a point per frame
/// and, with the harness's quarter-second frames, rests for over a second before it has moved
/// the 6 points that tell a drag from a click. egui would make that a long-press click and
/// cancel the drag; the app turns long presses off, so the drag goes through. The events are
/// the touch events a browser sends when no pointer events reach the page.
#[test]
fn a_finger_drags_the_start_tip_on_a_phone() {
    let mut h = open_with(
        &latentplan_app::doc::default_scene(),
        PlannerKind::LatentAstar,
        Theme::Light,
        [390.0, 844.0],
    );
    let ws = ViewMap::of(&h, WORKSPACE);
    let q0 = h.state().doc.end(End::Start);
    let tip = latentplan_core::kinematics::forward(q0).tip;
    let (from, to) = (ws.pos(tip.x, tip.y), ws.pos(tip.x - 0.3, tip.y - 0.3));
    finger(&mut h, from, to, 20);
    release(&mut h, to);
    let q1 = h.state().doc.end(End::Start);
    assert_ne!(q0, q1, "the start did not move");
}
