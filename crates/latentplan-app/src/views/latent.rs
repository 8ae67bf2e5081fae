//! The latent square `[0, 1]²` under its 2-D colour map: latents the generator maps into a
//! collision shaded, the A* grid, the latent path, start and goal (draggable).

use egui::{Color32, ColorImage, Pos2, Stroke, TextureHandle, Ui, Vec2, pos2};
use glam::DVec2;

use super::section::CanvasView;
use super::{Canvas, HANDLE_HIT, Palette, canvas, cross, handle, latent_color};
use crate::doc::{Doc, End, Hover, ViewId};
use crate::plan::PlannerKind;

/// The canvas's accessibility label.
pub const LABEL: &str = "Latent space view";

/// The latent view.
#[derive(Default)]
pub struct LatentView {
    /// Shade latents whose configuration collides.
    pub show_failures: bool,
    /// Draw the A* grid.
    pub show_grid: bool,
    /// Where the canvas was last drawn (screen points).
    pub last_rect: Option<egui::Rect>,
    texture: Option<TextureHandle>,
    texture_key: Option<(u64, bool)>,
    drag: Option<End>,
}

impl LatentView {
    /// A view with failures and the grid shown.
    pub fn new() -> Self {
        LatentView {
            show_failures: true,
            show_grid: true,
            ..Default::default()
        }
    }

    /// Whether a drag is in progress.
    pub fn dragging(&self) -> bool {
        self.drag.is_some()
    }

    /// Shows the view in a box of at most `max`.
    fn canvas_ui(&mut self, ui: &mut Ui, doc: &mut Doc, max: Vec2) {
        let pal = Palette::of(ui);
        let c = canvas(ui, LABEL, (0.0, 1.0), (0.0, 1.0), max);
        self.last_rect = Some(c.response.rect);
        self.interact(&c, doc);
        if let Some(z) = c.hover_world()
            && self.drag.is_none()
        {
            let z = z.clamp(DVec2::ZERO, DVec2::ONE);
            doc.set_hover(Hover {
                theta: doc.pipe.theta_of(z),
                z,
                view: ViewId::Latent,
            });
            if doc.pipe.manifold.is_some() {
                doc.set_manifold_hover(Some(crate::pipeline::manifold::Manifold::cell_of_latent(
                    z,
                )));
            }
        }
        if ui.is_rect_visible(c.response.rect) {
            self.update_texture(ui, doc);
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
            let z_of = |e: End| {
                if e == End::Start {
                    doc.pipe.z_start
                } else {
                    doc.pipe.z_goal
                }
            };
            self.drag = press.and_then(|press| {
                [End::Start, End::Goal]
                    .into_iter()
                    .map(|e| (e, c.pos(z_of(e)).distance(press)))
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
            let q = doc.pipe.pin_latent(end == End::Goal, c.world(pos));
            doc.set_end(end, q);
        }
        if r.drag_stopped() && self.drag.take().is_some() {
            doc.end_gesture();
        }
    }

    fn update_texture(&mut self, ui: &Ui, doc: &Doc) {
        let key = (doc.pipe.map_rev, self.show_failures);
        if self.texture_key == Some(key) && self.texture.is_some() {
            return;
        }
        // One pixel per grid node; node (i, j) sits at latent (i, j) / (n − 1).
        let n = doc.pipe.grid_n().max(1);
        let mut pixels = vec![Color32::BLACK; n * n];
        for i in 0..n {
            for j in 0..n {
                let k = i * n + j;
                let s = 1.0 / (n.max(2) - 1) as f64;
                let mut col = latent_color(DVec2::new(i as f64 * s, j as f64 * s));
                let collides = doc
                    .pipe
                    .grid_collides()
                    .is_some_and(|c| c.get(k).copied().unwrap_or(false));
                if self.show_failures && collides {
                    col = super::mix(col, Color32::BLACK, 0.7);
                }
                pixels[(n - 1 - j) * n + i] = col;
            }
        }
        super::upload(
            ui,
            &mut self.texture,
            "latent-space",
            ColorImage::new([n, n], pixels),
        );
        self.texture_key = Some(key);
    }

    /// A replayed latent search's nodes; a note where the search was in joint space.
    fn paint_replay(c: &Canvas, doc: &Doc, pal: &Palette) {
        let (p, rect, n) = (&c.painter, c.response.rect, doc.pipe.grid_n());
        let Some(r) = doc.replay_shown() else {
            return;
        };
        if r.planner.is_latent() {
            // Nodes sit 1 / (n − 1) apart: squares of that side tile the square (a little
            // more, so that no hairline shows between them).
            let half = (rect.width() / n.saturating_sub(1).max(1) as f32 / 2.0 + 0.3).max(1.0);
            super::replay::paint(c, pal, r, |_, q| q.z, half);
        } else if !r.is_empty() {
            super::plate_text(
                p,
                rect.center(),
                egui::Align2::CENTER_CENTER,
                &format!(
                    "{} searches joint space:\nno latent to show here",
                    r.planner.label().trim_start_matches("Baseline: ")
                ),
                12.0,
            );
        }
    }

    /// The chart's border, where it is shown: the stretches that run along an obstacle in the
    /// obstacle colour, thick; those along a joint limit thin. And a badge where the map shown
    /// is not the full one the user asked for.
    fn paint_chart_border(c: &Canvas, doc: &Doc, pal: &Palette) {
        let p = &c.painter;
        let border = &doc.pipe.chart_border;
        for k in 0..border.len() {
            let ((a, along_obstacle), (b, next)) = (border[k], border[(k + 1) % border.len()]);
            let stroke = if along_obstacle && next {
                Stroke::new(3.0, pal.collision)
            } else {
                Stroke::new(1.0, pal.outline)
            };
            p.line_segment([c.pos(a), c.pos(b)], stroke);
        }
        super::paint_map_badge(p, c.response.rect, doc);
    }

    fn paint(&self, c: &Canvas, doc: &Doc, pal: &Palette) {
        let p = &c.painter;
        let rect = c.response.rect;
        super::paint_texture(p, self.texture.as_ref(), rect);
        let n = doc.pipe.grid_n();
        if self.show_grid && doc.planner() == PlannerKind::LatentAstar && n > 0 {
            // Every node where nodes are at least 6 points apart, else every k-th line.
            let spacing = rect.width() / n as f32;
            let every = (1..=n)
                .find(|k| spacing * *k as f32 >= 6.0 && n.is_multiple_of(*k))
                .unwrap_or(n);
            let s = Stroke::new(0.5, Color32::from_white_alpha(50));
            for k in (0..=n).step_by(every) {
                let f = k as f64 / n as f64;
                p.line_segment([c.pos(DVec2::new(f, 0.0)), c.pos(DVec2::new(f, 1.0))], s);
                p.line_segment([c.pos(DVec2::new(0.0, f)), c.pos(DVec2::new(1.0, f))], s);
            }
        }
        Self::paint_chart_border(c, doc, pal);
        Self::paint_replay(c, doc, pal);
        if let (Some(_), Some(i)) = (&doc.pipe.manifold, doc.manifold_hover()) {
            let (lo, hi) = crate::pipeline::manifold::Manifold::latent_box(i);
            p.rect_stroke(
                c.rect(lo, hi),
                0.0,
                Stroke::new(2.5, pal.goal),
                egui::StrokeKind::Middle,
            );
        }
        super::plate_text(
            p,
            rect.left_bottom() + egui::vec2(4.0, -4.0),
            egui::Align2::LEFT_BOTTOM,
            "z1 ➡, z2 ⬆",
            11.0,
        );
        if let Some(path) = doc.pipe.path.as_ref().ok().filter(|_| !doc.path_hidden()) {
            let pts: Vec<Pos2> = path.latent.iter().map(|z| c.pos(*z)).collect();
            if path.latent_is_plan {
                p.add(egui::Shape::line(
                    pts.clone(),
                    Stroke::new(4.0, Color32::from_black_alpha(120)),
                ));
                p.add(egui::Shape::line(pts, Stroke::new(2.0, Color32::WHITE)));
            } else {
                // A joint-space planner's path has no latent path: show the nearest latents of
                // its vertices, dashed, as an approximation.
                p.extend(egui::Shape::dashed_line(
                    &pts,
                    Stroke::new(2.0, Color32::WHITE),
                    6.0,
                    4.0,
                ));
            }
            if let Some(col) = doc.pipe.collision
                && let (Some(a), Some(b)) = (
                    path.latent.get(col.segment),
                    path.latent.get(col.segment + 1),
                )
            {
                cross(
                    p,
                    c.pos(a.lerp(*b, col.fraction)),
                    6.0,
                    Stroke::new(2.5, pal.collision),
                );
            }
        }
        // Where start and goal lie in the square is known once the path is planned.
        let ends = [(End::Start, doc.pipe.z_start), (End::Goal, doc.pipe.z_goal)];
        for (end, z) in ends.into_iter().filter(|_| !doc.pipe.path_held) {
            let at = c.pos(z);
            let hot = self.drag == Some(end)
                || c.response
                    .hover_pos()
                    .is_some_and(|h| h.distance(at) < HANDLE_HIT);
            handle(
                p,
                at,
                pal.end(end),
                hot,
                if end == End::Start { "start" } else { "goal" },
            );
        }
        if let Some((_, z)) = doc.animated() {
            p.circle_filled(c.pos(z), 5.0, Color32::WHITE);
            p.circle_stroke(c.pos(z), 5.0, Stroke::new(1.5, Color32::BLACK));
        }
        if let Some(h) = doc.hover() {
            let at = c.pos(h.z);
            if h.view == ViewId::Latent {
                let s = Stroke::new(1.0, Color32::from_white_alpha(120));
                p.line_segment([pos2(rect.left(), at.y), pos2(rect.right(), at.y)], s);
                p.line_segment([pos2(at.x, rect.top()), pos2(at.x, rect.bottom())], s);
                super::plate_text(
                    p,
                    at + egui::vec2(8.0, 8.0),
                    egui::Align2::LEFT_TOP,
                    &format!("z = ({:.2}, {:.2})", h.z.x, h.z.y),
                    12.0,
                );
            } else {
                p.circle_stroke(at, 6.0, Stroke::new(2.0, Color32::WHITE));
            }
        }
    }
}

impl CanvasView for LatentView {
    fn name(&self) -> &'static str {
        "latent"
    }

    fn label(&self) -> &'static str {
        LABEL
    }

    fn ui(&mut self, ui: &mut Ui, doc: &mut Doc, max: Vec2) {
        self.canvas_ui(ui, doc, max);
    }
}
