//! Planner and criterion, the path's validity, start and goal as numbers, and playback.

use egui::{RichText, Ui};

use super::Palette;
use super::section::{Header, Open, Section};
use crate::doc::{Doc, End, path_fraction};
use crate::link::lesson::{Lesson, Panel};
use crate::plan::{Criterion, CriterionText, PlannedPath, PlannerKind};
use latentplan_core::planner::Violation;

/// The planning panel.
#[derive(Debug, Default)]
pub struct PlanningView;

impl PlanningView {
    /// Shows the panel.
    fn panel_ui(&mut self, ui: &mut Ui, doc: &mut Doc) {
        let pal = Palette::of(ui);
        egui::Grid::new("planner-grid")
            .num_columns(2)
            .show(ui, |ui| {
                let label = ui.label("Planner");
                let mut planner = doc.planner();
                egui::ComboBox::from_id_salt("planner")
                    .selected_text(planner.label())
                    .show_ui(ui, |ui| {
                        for k in PlannerKind::ALL {
                            ui.selectable_value(&mut planner, k, k.label())
                                .on_hover_text(k.describe());
                        }
                    })
                    .response
                    .labelled_by(label.id)
                    .on_hover_text(planner.describe());
                doc.set_planner(planner);
                ui.end_row();
                let label = ui.label("Criterion");
                let mut criterion = doc.criterion();
                ui.add_enabled_ui(doc.planner().uses_criterion(), |ui| {
                    egui::ComboBox::from_id_salt("criterion")
                        .selected_text(criterion.label())
                        .show_ui(ui, |ui| {
                            for c in Criterion::ALL {
                                ui.selectable_value(&mut criterion, c, c.label())
                                    .on_hover_text(c.describe());
                            }
                        })
                        .response
                        .labelled_by(label.id)
                        .on_hover_text(criterion.describe());
                });
                doc.set_criterion(criterion);
                ui.end_row();
                for end in [End::Start, End::Goal] {
                    ui.label(
                        RichText::new(if end == End::Start {
                            "Start θ"
                        } else {
                            "Goal θ"
                        })
                        .color(pal.end(end)),
                    );
                    let mut q = doc.end(end);
                    let changed = ui
                        .horizontal(|ui| {
                            let a = ui.add(
                                egui::DragValue::new(&mut q.x)
                                    .range(-90.0..=90.0)
                                    .speed(0.5)
                                    .suffix("°")
                                    .max_decimals(1),
                            );
                            let b = ui.add(
                                egui::DragValue::new(&mut q.y)
                                    .range(5.0..=150.0)
                                    .speed(0.5)
                                    .suffix("°")
                                    .max_decimals(1),
                            );
                            (
                                a.changed() || b.changed(),
                                a.drag_started()
                                    || b.drag_started()
                                    || a.gained_focus()
                                    || b.gained_focus(),
                                a.drag_stopped()
                                    || b.drag_stopped()
                                    || a.lost_focus()
                                    || b.lost_focus(),
                            )
                        })
                        .inner;
                    if changed.1 {
                        doc.begin_gesture();
                    }
                    if changed.0 {
                        doc.set_end(end, q);
                    }
                    if changed.2 {
                        doc.end_gesture();
                    }
                    ui.end_row();
                }
            });
        if doc.planner() == PlannerKind::LatentAstar {
            replan_ui(ui, doc);
        }
        ui.add_space(4.0);
        self.status_ui(ui, doc, &pal);
        ui.add_space(4.0);
        self.playback_ui(ui, doc);
    }

    fn status_ui(&self, ui: &mut Ui, doc: &Doc, pal: &Palette) {
        if doc.pipe.grid().is_none() {
            ui.weak("Computing the mapping…");
            return;
        }
        if doc.pipe.same_piece(doc.end(End::Start), doc.end(End::Goal)) == Some(false) {
            ui.label(
                RichText::new(
                    "⚠ Start and goal lie in different pieces of the free space: no \
                     collision-free path joins them, so any path drawn here must collide.",
                )
                .color(pal.goal),
            )
            .on_hover_text(
                "The free poses fall apart into pieces (Metrics: Free space). Move the start or \
                 goal into the same piece.",
            );
        }
        if doc.pipe.path_held {
            ui.weak("The path follows once the exact chart is built.");
            return;
        }
        let path = match &doc.pipe.path {
            Err(e) => {
                ui.label(RichText::new(format!("✖ No plan: {e}")).color(pal.collision))
                    .on_hover_text(
                        "Move the start or goal out of the obstacles, or pick another planner.",
                    );
                return;
            }
            Ok(path) => path,
        };
        match (path.violation, doc.pipe.collision) {
            (None, _) if path.replans > 0 => {
                ui.label(
                    RichText::new(format!(
                        "✔ Valid after {} replan{} in the latent square",
                        path.replans,
                        if path.replans == 1 { "" } else { "s" }
                    ))
                    .color(pal.start),
                )
                .on_hover_text("The first latent path crossed an obstacle between neighbouring latents; the latents and edges the exact check found colliding were removed and the latent square searched again.");
            }
            (None, _) => {
                ui.label(RichText::new("✔ Valid: the exact check finds no collision along the path").color(pal.start))
                    .on_hover_text("Every segment of the joint path is checked continuously against the occupied cells, not only its vertices.");
            }
            (Some(Violation::Collision(_)), Some(c)) => {
                ui.label(
                    RichText::new(format!(
                        "✖ Invalid: first collision at θ = ({:.1}°, {:.1}°), {:.0}% along (marked ×)",
                        c.theta.x,
                        c.theta.y,
                        100.0 * path_fraction(&path.joints, c.segment, c.fraction)
                    ))
                    .color(pal.collision),
                )
                .on_hover_text(
                    "The generator is learned, so it is not perfect: some latents map into collisions (darkened in the latent view). Try another criterion, move the start or goal, or compare with a baseline planner.",
                );
            }
            (Some(v), _) => {
                let why = match v {
                    Violation::OutOfLimits(q) => format!(
                        "a vertex ({:.1}°, {:.1}°) lies outside the joint limits",
                        q.x, q.y
                    ),
                    Violation::NotFinite => {
                        "the generator produced a non-finite configuration".to_owned()
                    }
                    Violation::WrongEndpoints => {
                        "the path does not run from the start to the goal".to_owned()
                    }
                    Violation::Collision(q) => format!("collision at ({:.1}°, {:.1}°)", q.x, q.y),
                };
                ui.label(RichText::new(format!("✖ Invalid: {why}")).color(pal.collision));
            }
        }
        path_summary_ui(ui, doc, path);
    }

    fn playback_ui(&self, ui: &mut Ui, doc: &mut Doc) {
        ui.horizontal(|ui| {
            let label = if doc.anim.playing {
                "⏸ Pause"
            } else {
                "▶ Play"
            };
            if ui
                .button(label)
                .on_hover_text("Animate the arm along the path (Space)")
                .clicked()
            {
                toggle_play(doc);
            }
            if ui
                .button("|◀")
                .on_hover_text("Back to the start (Home)")
                .clicked()
            {
                doc.anim.t = 0.0;
            }
            let label = ui.label("Speed");
            ui.add(
                egui::Slider::new(&mut doc.anim.speed, 0.1..=4.0)
                    .logarithmic(true)
                    .suffix("×")
                    .max_decimals(1),
            )
            .labelled_by(label.id);
        });
        let r = ui
            .add(
                egui::Slider::new(&mut doc.anim.t, 0.0..=1.0)
                    .show_value(false)
                    .text("position"),
            )
            .on_hover_text("Scrub along the path (⬅ ➡)");
        if r.dragged() {
            doc.anim.playing = false;
        }
    }
}

/// Play, or pause; playing from the end restarts.
pub fn toggle_play(doc: &mut Doc) {
    doc.anim.playing = !doc.anim.playing;
    if doc.anim.playing && doc.anim.t >= 1.0 {
        doc.anim.t = 0.0;
    }
}

/// The *Replan around collisions* toggle (latent A* only).
fn replan_ui(ui: &mut Ui, doc: &mut Doc) {
    ui.checkbox(&mut doc.options_mut().replan, "Replan around collisions")
        .on_hover_text(
            "Where the latent path crosses an obstacle, search the latent square again \
             without the latents and grid edges the exact check found colliding (up to \
             32 rounds). Still a latent path: it never falls back to joint space. Off: \
             the planner's own first path, leaks and all.",
        );
}

impl Section for PlanningView {
    fn name(&self) -> &'static str {
        "planning"
    }

    fn panel(&self) -> Panel {
        Panel::Planning
    }

    fn header(&self, _: &Lesson) -> Header {
        Header::new("Planning", Open::Initially(true))
    }

    fn ui(&mut self, ui: &mut Ui, doc: &mut Doc) {
        self.panel_ui(ui, doc);
    }

    fn space_after(&self) -> f32 {
        4.0
    }
}

/// The path's vertices, joint length and grid, and how near the ends the latent square reaches.
fn path_summary_ui(ui: &mut Ui, doc: &Doc, path: &PlannedPath) {
    let len: f64 = path.joints.windows(2).map(|w| (w[1] - w[0]).length()).sum();
    let grid = if doc.planner().is_latent() {
        format!(", latent grid {n}×{n}", n = doc.pipe.timings.plan_grid)
    } else {
        String::new()
    };
    let followed = if path.followed_deg.is_some() {
        " (the map's image followed)"
    } else {
        ""
    };
    let label = ui.weak(format!(
        "{} vertices{followed}, joint length {:.0}°{grid}",
        path.joints.len(),
        len
    ));
    if let Some(step) = path.followed_deg {
        label.on_hover_text(format!(
                "The path follows the map's own image of each latent edge, sampled at most {step}° apart, rather than the straight joint segment between the nodes' poses, which can cut the tip of an obstacle that a latent cell's image bends around."
            ));
    }
    if let Some([s, g]) = path.inversion_residual_deg {
        ui.weak(format!("start/goal reached from the latent square within {s:.2}° / {g:.2}°"))
                .on_hover_text("The planner inverts the generator: it looks for the latent whose configuration is nearest to the start (goal). A large residual means the generator never produces that pose.");
    }
}
