//! A replayed search drawn into a view ([`paint`]): the points it touched coloured by their
//! state (A*'s open and closed nodes, RRT-Connect's two trees, rejected segments), the step
//! being shown ringed, over the view dimmed so that the search reads.

use egui::{Color32, Mesh, Rect, Stroke, vec2};
use glam::DVec2;
use latentplan_core::planner::{PointState, Step, TracePoint};

use super::section::{Header, Open, Section};
use super::{Canvas, Palette};
use crate::doc::Doc;
use crate::doc::Replay;
use crate::link::lesson::{Lesson, Panel};

/// The colour of A*'s open list (nodes reached, not yet expanded).
pub const OPEN: Color32 = Color32::from_rgb(190, 120, 255);

/// The colour of a point in state `s` (none for untouched points).
pub fn colour(pal: &Palette, s: PointState) -> Option<Color32> {
    Some(match s {
        PointState::Unseen => return None,
        PointState::Open => OPEN,
        PointState::Closed => pal.path,
        PointState::Tree(0) => pal.start,
        PointState::Tree(_) => pal.goal,
        PointState::Rejected => pal.collision,
    })
}

/// Draws `replay` into `c`: each point where `to_world` places it (from its index and itself;
/// `None`: not in this view), as a square of half-size `half` points; RRT edges and rejected
/// segments as lines.
pub fn paint(
    c: &Canvas,
    pal: &Palette,
    replay: &Replay,
    to_world: impl Fn(usize, &TracePoint) -> Option<DVec2>,
    half: f32,
) {
    let p = &c.painter;
    p.rect_filled(c.response.rect, 0.0, pal.bg.gamma_multiply(0.6));
    let points = replay.trace.points();
    let at = |i: u32| {
        points
            .get(i as usize)
            .and_then(|q| to_world(i as usize, q))
            .map(|w| c.pos(w))
    };
    // Edges first, under the nodes.
    for s in replay.segments_shown() {
        let (from, to, colour, width) = match s {
            Step::Grow { tree, from, to } => (
                from,
                to,
                colour(pal, PointState::Tree(tree)).unwrap_or(pal.path),
                1.5,
            ),
            Step::Reject { from, to } => (from, to, pal.collision.gamma_multiply(0.6), 1.0),
            _ => continue,
        };
        if let (Some(a), Some(b)) = (at(from), at(to)) {
            p.line_segment([a, b], Stroke::new(width, colour));
        }
    }
    let mut mesh = Mesh::default();
    for (i, (q, s)) in points.iter().zip(replay.states()).enumerate() {
        if let Some(col) = colour(pal, *s)
            && let Some(w) = to_world(i, q)
        {
            mesh.add_colored_rect(
                Rect::from_center_size(c.pos(w), vec2(2.0 * half, 2.0 * half)),
                col,
            );
        }
    }
    p.add(mesh);
    if let Some(at) = replay.current().and_then(|s| s.point()).and_then(at) {
        p.circle_stroke(at, 4.0 + half, Stroke::new(2.0, pal.arm));
    }
}

/// The replay controls (in the planning panel): a button that records the search, then play,
/// step by one node or ten, to the end, speed, scrub, the counts so far and a legend.
#[derive(Debug, Default)]
pub struct ReplayView;

fn controls(ui: &mut egui::Ui, doc: &mut crate::doc::Doc) {
    let pal = Palette::of(ui);
    let Some(r) = doc.replay.as_mut() else {
        if ui
            .button("▶ Replay the search")
            .on_hover_text(
                "Record what the planner does on this scene and play it back in all three \
                 views: the nodes it opens and closes (A*) or the trees it grows (RRT-Connect), \
                 with the collision checks counted.",
            )
            .clicked()
        {
            doc.start_replay();
        }
        return;
    };
    if buttons(ui, r) {
        doc.replay = None;
        return;
    }
    ui.horizontal(|ui| {
        let label = ui.label("Speed");
        ui.add(
            egui::Slider::new(&mut r.speed, 0.05..=8.0)
                .logarithmic(true)
                .suffix("×")
                .max_decimals(2),
        )
        .on_hover_text(format!(
            "1×: the whole search in {:.0} s",
            crate::doc::REPLAY_SECONDS
        ))
        .labelled_by(label.id);
    });
    let len = r.len() as f64;
    let scrub = ui
        .add(
            egui::Slider::new(&mut r.pos, 0.0..=len.max(1.0))
                .step_by(1.0)
                .text("step")
                .max_decimals(0),
        )
        .on_hover_text("Scrub through the search");
    if scrub.dragged() {
        r.playing = false;
    }
    r.sync();
    summary(ui, r, &pal);
}

/// The row of replay buttons; returns whether *Close* was clicked.
fn buttons(ui: &mut egui::Ui, r: &mut Replay) -> bool {
    let mut close = false;
    ui.horizontal_wrapped(|ui| {
        let label = if r.playing {
            "⏸ Pause search"
        } else {
            "▶ Play search"
        };
        if ui.button(label).on_hover_text("Play the search").clicked() {
            r.toggle();
        }
        if ui
            .button("Step")
            .on_hover_text("Show the next node and what it reached")
            .clicked()
        {
            r.step_nodes(1);
        }
        if ui.button("+10").on_hover_text("Ten nodes on").clicked() {
            r.step_nodes(10);
        }
        if ui.button("End").on_hover_text("The whole search").clicked() {
            r.pos = r.len() as f64;
            r.playing = false;
        }
        if ui
            .button("|◀ Restart")
            .on_hover_text("Back to the first step")
            .clicked()
        {
            r.pos = 0.0;
        }
        if ui
            .button("Close")
            .on_hover_text("Close the replay")
            .clicked()
        {
            close = true;
        }
    });
    close
}

/// The counts so far and the colours' legend.
fn summary(ui: &mut egui::Ui, r: &Replay, pal: &Palette) {
    let c = r.counts();
    let text = if r.is_empty() {
        "The straight line searches nothing: it maps the segment between the inverted start and \
         goal through the generator."
            .to_owned()
    } else if r.planner == crate::plan::PlannerKind::RrtConnect {
        format!(
            "Step {} of {}: {} tree edges grown, {} collision checks",
            r.shown(),
            r.len(),
            c.grown,
            c.checks
        )
    } else {
        format!(
            "Step {} of {}: {} nodes expanded, {} reached, {} collision checks",
            r.shown(),
            r.len(),
            c.expanded,
            c.reached,
            c.checks
        )
    };
    ui.label(text);
    if c.prepared_checks > 0 {
        ui.weak(format!(
            "and {} grid points labelled beforehand (the exact C-space)",
            c.prepared_checks
        ));
    } else if r.planner.is_latent() && !r.is_empty() {
        ui.weak(
            "No collision check during a latent search: the generator's map is meant to be free.",
        );
    }
    ui.horizontal_wrapped(|ui| {
        ui.spacing_mut().item_spacing.x = 8.0;
        if r.planner == crate::plan::PlannerKind::RrtConnect {
            ui.colored_label(pal.start, "start's tree");
            ui.colored_label(pal.goal, "goal's tree");
        } else {
            ui.colored_label(pal.path, "closed (expanded)");
            ui.colored_label(OPEN, "open (reached)");
        }
        ui.colored_label(pal.collision, "collides");
    });
}

impl Section for ReplayView {
    fn name(&self) -> &'static str {
        "replay"
    }

    fn panel(&self) -> Panel {
        Panel::Replay
    }

    fn header(&self, _: &Lesson) -> Header {
        Header::new("Planning", Open::Initially(true))
    }

    fn ui(&mut self, ui: &mut egui::Ui, doc: &mut Doc) {
        controls(ui, doc);
    }
}
