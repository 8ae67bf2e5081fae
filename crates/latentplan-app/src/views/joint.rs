//! The joint space θ1 × θ2: the exact C-space obstacles in gray (1° grid), the configurations
//! the generator makes coloured by their latent (the paper's Fig. 4), the joint path, start and
//! goal (draggable).

use egui::{Color32, ColorImage, Pos2, Stroke, TextureHandle, Ui, Vec2, pos2};
use glam::DVec2;
use latentplan_core::cspace::JointGrid;
use latentplan_core::kinematics::{THETA1_MAX, THETA1_MIN, THETA2_MAX, THETA2_MIN};
use latentplan_core::latent;

use super::predict::Prediction;
use super::section::CanvasView;
use super::{Canvas, HANDLE_HIT, Palette, canvas, cross, handle, handle_rects, latent_color};
use crate::doc::{Doc, End, Hover, ViewId};

/// The canvas's accessibility label.
pub const LABEL: &str = "Joint space view";

/// What the raster depends on: the C-space, map and samples revisions, the *generated* toggle,
/// the theme, the prediction sketch's revision and whether it is revealed, and how many
/// obstacles' causes are coloured in.
type TextureKey = (
    u64,
    u64,
    u64,
    bool,
    bool,
    Option<(u64, bool)>,
    Option<usize>,
);

/// The joint-space view.
#[derive(Default)]
pub struct JointView {
    /// Colour the generated configurations (off: C-space only).
    pub show_generated: bool,
    /// Draw the latent square's grid bent through the map ([`Manifold`](crate::pipeline::manifold::Manifold)).
    pub show_manifold: bool,
    /// *Predict first*: the learner's sketch, the C-space hidden until it is revealed.
    pub predict: Option<Prediction>,
    /// Where the canvas was last drawn (screen points).
    pub last_rect: Option<egui::Rect>,
    texture: Option<TextureHandle>,
    texture_key: Option<TextureKey>,
    drag: Option<End>,
}

/// The canvas's θ1 range, degrees (half a 1° cell beyond the limits).
pub const WORLD_X: (f64, f64) = (THETA1_MIN - 0.5, THETA1_MAX + 0.5);
/// The canvas's θ2 range, degrees (top edge at the upper end).
pub const WORLD_Y: (f64, f64) = (THETA2_MIN - 0.5, THETA2_MAX + 0.5);

impl JointView {
    /// A view showing the generated configurations.
    pub fn new() -> Self {
        JointView {
            show_generated: true,
            ..Default::default()
        }
    }

    /// Whether a drag is in progress.
    pub fn dragging(&self) -> bool {
        self.drag.is_some()
    }

    /// Whether the learner is sketching a prediction (the C-space hidden).
    pub fn predicting(&self) -> bool {
        self.predict.as_ref().is_some_and(|p| !p.revealed)
    }

    /// Shows the view in a box of at most `max`.
    fn canvas_ui(&mut self, ui: &mut Ui, doc: &mut Doc, max: Vec2) {
        let pal = Palette::of(ui);
        let c = canvas(ui, LABEL, WORLD_X, WORLD_Y, max);
        self.last_rect = Some(c.response.rect);
        self.interact(&c, doc);
        if let Some(p) = c.hover_world()
            && self.drag.is_none()
        {
            let q = p.clamp(
                DVec2::new(THETA1_MIN, THETA2_MIN),
                DVec2::new(THETA1_MAX, THETA2_MAX),
            );
            doc.set_hover(Hover {
                theta: q,
                z: doc.pipe.latent_of_fast(q),
                view: ViewId::Joint,
            });
            if let Some(c) = &doc.pipe.obstacle_colours {
                let region = c.causes.cause(JointGrid::EVALUATION.nearest_index(q));
                doc.set_region_hover(region);
            }
        }
        if ui.is_rect_visible(c.response.rect) {
            self.update_texture(ui, doc, &pal);
            if self.show_manifold && !self.predicting() {
                doc.pipe.update_manifold();
                if let (Some(m), Some(p)) = (&doc.pipe.manifold, c.hover_world()) {
                    let cell = m.cell_at(p, |q| q);
                    doc.set_manifold_hover(cell);
                }
            } else {
                doc.pipe.manifold = None;
            }
            self.paint(&c, doc, &pal);
        }
    }

    fn interact(&mut self, c: &Canvas, doc: &mut Doc) {
        let r = &c.response;
        if r.drag_started() {
            let press = r
                .ctx
                .input(|i| i.pointer.press_origin())
                .or(r.interact_pointer_pos());
            self.drag = press.and_then(|press| {
                [End::Start, End::Goal]
                    .into_iter()
                    .map(|e| (e, c.pos(doc.end(e)).distance(press)))
                    .filter(|(_, d)| *d < HANDLE_HIT)
                    .min_by(|a, b| a.1.total_cmp(&b.1))
                    .map(|(e, _)| e)
            });
            if self.drag.is_some() {
                doc.begin_gesture();
            }
        }
        if let (Some(end), Some(pos)) = (self.drag, r.interact_pointer_pos())
            && r.dragged()
        {
            doc.set_end(end, c.world(pos));
        }
        if let (Some(p), None) = (self.predict.as_mut().filter(|p| !p.revealed), self.drag)
            && (r.dragged() || r.clicked())
            && let Some(pos) = r.interact_pointer_pos()
        {
            p.mark(c.world(pos));
        }
        if r.drag_stopped() && self.drag.take().is_some() {
            doc.end_gesture();
        }
    }

    fn update_texture(&mut self, ui: &Ui, doc: &Doc, pal: &Palette) {
        let key = (
            doc.pipe.cspace_rev,
            doc.pipe.map_rev,
            doc.pipe.samples_rev,
            self.show_generated,
            ui.visuals().dark_mode,
            self.predict.as_ref().map(|p| (p.rev, p.revealed)),
            doc.pipe.obstacle_colours.as_ref().map(|c| c.causes.done()),
        );
        if self.texture_key == Some(key) && self.texture.is_some() {
            return;
        }
        let hidden = self.predicting();
        let grid = JointGrid::EVALUATION;
        let (w, h) = (grid.n1, grid.n2);
        let mut pixels = vec![pal.bg; w * h];
        let at = |i: usize, j: usize| (h - 1 - j) * w + i;
        let causes = doc.pipe.obstacle_colours.as_ref().map(|c| &c.causes);
        for i in 0..w {
            for j in 0..h {
                if doc.pipe.cspace().at(i, j) && !hidden {
                    pixels[at(i, j)] = match causes.and_then(|c| c.cause(i * h + j)) {
                        Some(r) => super::mix(pal.obstacle, super::causes::colour(r), 0.6),
                        None => pal.obstacle,
                    };
                }
            }
        }
        if self.show_generated && !hidden {
            // A generated point that collides is drawn dimmed over the gray, so the C-space
            // obstacles stay visible and the model's false positives show.
            let cspace = doc.pipe.cspace();
            let put = |pixels: &mut Vec<Color32>, z: DVec2, q: DVec2| {
                let k = grid.nearest_index(q);
                let c = latent_color(z);
                pixels[at(k / h, k % h)] = if cspace.collides[k] {
                    super::mix(c, pal.obstacle, 0.7)
                } else {
                    c
                };
            };
            if let Some(samples) = &doc.pipe.samples {
                let zs = latent::cell_centres(grid.n1, grid.n2);
                for (z, q) in zs.iter().zip(samples) {
                    put(&mut pixels, *z, *q);
                }
            } else if let Some(g) = doc.pipe.grid() {
                for (k, q) in g.thetas().iter().enumerate() {
                    put(&mut pixels, g.z(k), *q);
                }
            }
        }
        if let Some(p) = &self.predict {
            for (k, _) in p.marked.iter().enumerate().filter(|(_, m)| **m) {
                let px = &mut pixels[at(k / h, k % h)];
                *px = super::mix(*px, pal.goal, if hidden { 0.8 } else { 0.6 });
            }
        }
        super::upload(
            ui,
            &mut self.texture,
            "joint-space",
            ColorImage::new([w, h], pixels),
        );
        self.texture_key = Some(key);
    }

    fn paint(&self, c: &Canvas, doc: &Doc, pal: &Palette) {
        let p = &c.painter;
        let rect = c.response.rect;
        super::paint_texture(p, self.texture.as_ref(), rect);
        if !self.predicting() {
            super::paint_map_badge(p, rect, doc);
        }
        if let Some(m) = doc.pipe.manifold.as_ref().filter(|_| !self.predicting()) {
            m.paint(c, pal, |q| q, true);
            if let Some(i) = doc.manifold_hover() {
                m.paint_cell(c, i, pal.goal, |q| q);
            }
        }
        if let (Some(colours), Some(r)) = (&doc.pipe.obstacle_colours, doc.region_hover()) {
            colours.paint_region(c, r);
            super::plate_text(
                p,
                rect.center_top() + egui::vec2(0.0, 6.0),
                egui::Align2::CENTER_TOP,
                &format!("collides with {}", colours.name(r)),
                12.0,
            );
        }
        if self.predicting() {
            super::plate_text(
                p,
                rect.center_bottom() - egui::vec2(0.0, 28.0),
                egui::Align2::CENTER_BOTTOM,
                "Predict: drag where you think the arm collides",
                12.0,
            );
        }
        if let Some(r) = doc.replay_shown() {
            super::replay::paint(
                c,
                pal,
                r,
                |_, q| Some(q.theta),
                (c.scale() * 0.5 + 0.3).max(1.2),
            );
        }
        let ends = [End::Start, End::Goal].map(|end| {
            let at = c.pos(doc.end(end));
            let hot = self.drag == Some(end)
                || c.response
                    .hover_pos()
                    .is_some_and(|h| h.distance(at) < HANDLE_HIT);
            (end, at, hot)
        });
        // An axis label gives way to a start or goal handle and its label (a phone's small
        // view puts them on top of each other).
        let taken: Vec<egui::Rect> = ends
            .iter()
            .flat_map(|&(end, at, hot)| handle_rects(p, at, hot, end_label(end)))
            .collect();
        paint_ticks(c, pal, &taken);
        super::plate_text(
            p,
            rect.right_top() + egui::vec2(-4.0, 4.0),
            egui::Align2::RIGHT_TOP,
            "θ1 ➡, θ2 ⬆",
            11.0,
        );
        if let Some(path) = doc.pipe.path.as_ref().ok().filter(|_| !doc.path_hidden()) {
            let pts: Vec<Pos2> = path.joints.iter().map(|q| c.pos(*q)).collect();
            p.add(egui::Shape::line(pts, Stroke::new(2.5, pal.path)));
        }
        if let Some(col) = doc.pipe.collision.filter(|_| !doc.path_hidden()) {
            cross(p, c.pos(col.theta), 6.0, Stroke::new(2.5, pal.collision));
        }
        for (end, at, hot) in ends {
            handle(p, at, pal.end(end), hot, end_label(end));
        }
        if let Some((q, _)) = doc.animated() {
            p.circle_filled(c.pos(q), 5.0, pal.arm);
        }
        if let Some(h) = doc.hover() {
            let at = c.pos(h.theta);
            if h.view == ViewId::Joint {
                let s = Stroke::new(1.0, pal.ghost);
                p.line_segment([pos2(rect.left(), at.y), pos2(rect.right(), at.y)], s);
                p.line_segment([pos2(at.x, rect.top()), pos2(at.x, rect.bottom())], s);
                super::plate_text(
                    p,
                    at + egui::vec2(8.0, 8.0),
                    egui::Align2::LEFT_TOP,
                    &format!("θ = ({:.0}°, {:.0}°)", h.theta.x, h.theta.y),
                    12.0,
                );
            } else {
                p.circle_stroke(at, 6.0, Stroke::new(2.0, pal.ghost));
            }
        }
    }
}

/// The label of a start or goal handle.
fn end_label(end: End) -> &'static str {
    if end == End::Start { "start" } else { "goal" }
}

/// A tick's label, unless it would overlap one of the `taken` areas.
fn tick_label(p: &egui::Painter, at: Pos2, align: egui::Align2, text: &str, taken: &[egui::Rect]) {
    let plate = super::plate_rect(p, at, align, text, 11.0);
    if !taken.iter().any(|t| t.intersects(plate)) {
        super::plate_text(p, at, align, text, 11.0);
    }
}

/// The θ1 and θ2 ticks along the bottom and left edges; a label that would overlap a `taken`
/// area is left out (the tick stays).
fn paint_ticks(c: &Canvas, pal: &Palette, taken: &[egui::Rect]) {
    let p = &c.painter;
    for t1 in [-90.0, -45.0, 0.0, 45.0, 90.0] {
        let at = c.pos(DVec2::new(t1, WORLD_Y.0));
        p.line_segment([at, at - egui::vec2(0.0, 5.0)], Stroke::new(1.0, pal.text));
        let align = if t1 < -80.0 {
            egui::Align2::LEFT_BOTTOM
        } else if t1 > 80.0 {
            egui::Align2::RIGHT_BOTTOM
        } else {
            egui::Align2::CENTER_BOTTOM
        };
        tick_label(
            p,
            at - egui::vec2(0.0, 6.0),
            align,
            &format!("{t1:.0}°"),
            taken,
        );
    }
    for t2 in [5.0, 50.0, 100.0, 150.0] {
        let at = c.pos(DVec2::new(WORLD_X.0, t2));
        p.line_segment([at, at + egui::vec2(5.0, 0.0)], Stroke::new(1.0, pal.text));
        // At the bottom edge, above the θ1 labels.
        let (align, dy) = if t2 > 140.0 {
            (egui::Align2::LEFT_TOP, 0.0)
        } else if t2 < 10.0 {
            (egui::Align2::LEFT_BOTTOM, -20.0)
        } else {
            (egui::Align2::LEFT_CENTER, 0.0)
        };
        tick_label(
            p,
            at + egui::vec2(7.0, dy),
            align,
            &format!("{t2:.0}°"),
            taken,
        );
    }
}

impl CanvasView for JointView {
    fn name(&self) -> &'static str {
        "joint"
    }

    fn label(&self) -> &'static str {
        LABEL
    }

    fn ui(&mut self, ui: &mut Ui, doc: &mut Doc, max: Vec2) {
        self.canvas_ui(ui, doc, max);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// How many shapes `paint` adds to a 200 × 200 view (the fonts take effect on the second
    /// pass, so the second pass counts).
    fn painted(paint: impl Fn(&egui::Painter)) -> usize {
        let ctx = egui::Context::default();
        crate::fonts::install(&ctx);
        let view = egui::Rect::from_min_size(Pos2::ZERO, egui::vec2(200.0, 200.0));
        let count = |paint: &dyn Fn(&egui::Painter)| {
            let out = ctx.run_ui(egui::RawInput::default(), |ui| {
                paint(
                    &ui.ctx()
                        .layer_painter(egui::LayerId::background())
                        .with_clip_rect(view),
                );
            });
            let n = out.shapes.len();
            out.drop_without_applying_deltas();
            n
        };
        count(&|_| {});
        count(&paint) - count(&|_| {})
    }

    #[test]
    fn an_axis_label_gives_way_to_a_handle_and_its_label() {
        let (at, align) = (pos2(8.0, 100.0), egui::Align2::LEFT_CENTER);
        assert_eq!(
            painted(|p| tick_label(p, at, align, "50°", &[])),
            2,
            "plate and text"
        );
        // A start handle well clear of the label: the label stays.
        let clear = painted(|p| {
            let taken = handle_rects(p, pos2(120.0, 100.0), false, "start");
            tick_label(p, at, align, "50°", &taken);
        });
        assert_eq!(clear, 2);
        // The start's label right on top of it (the handle just below and left of its plate):
        // the axis label is left out.
        let over = painted(|p| {
            let taken = handle_rects(p, pos2(12.0, 112.0), false, "start");
            tick_label(p, at, align, "50°", &taken);
        });
        assert_eq!(over, 0);
    }
}
