//! Painting the workspace: the grid and mask cells, the keep-out zone, the obstacles with their
//! handles, and the start, goal, animated and hovered arms.

use super::{Canvas, HANDLE_HIT, Palette, cross, handle};
use super::{Drag, WorkspaceView, circle_handle, rect_corners};
use crate::doc::{Doc, End, ViewId};
use egui::{Color32, Pos2, Stroke};
use glam::DVec2;
use latentplan_core::dataset::KEEP_OUT_RADIUS;
use latentplan_core::kinematics::{self, Joints};
use latentplan_core::mask::{self, CELL, X_MAX, X_MIN, Y_MAX, Y_MIN};
use latentplan_core::scene::Shape;

impl WorkspaceView {
    pub(super) fn paint(&self, c: &Canvas, doc: &Doc, pal: &Palette) {
        let p = &c.painter;
        p.rect_filled(c.response.rect, 0.0, pal.bg);
        // Cells and grid.
        let mask = doc.scene().mask();
        let colours = doc.pipe.obstacle_colours.as_ref();
        for (r, col) in mask.occupied() {
            let b = mask::cell_box(r, col);
            let fill = match colours.and_then(|c| c.region_of_cell((r, col))) {
                Some(region) => {
                    super::super::mix(pal.obstacle, super::super::causes::colour(region), 0.6)
                }
                None => pal.obstacle,
            };
            p.rect_filled(c.rect(b.min, b.max), 0.0, fill);
        }
        let grid = Stroke::new(1.0, pal.grid);
        for k in 0..=mask::COLS {
            let x = X_MIN + k as f64 * CELL;
            p.line_segment(
                [c.pos(DVec2::new(x, Y_MIN)), c.pos(DVec2::new(x, Y_MAX))],
                grid,
            );
        }
        for k in 0..=mask::ROWS {
            let y = Y_MIN + k as f64 * CELL;
            p.line_segment(
                [c.pos(DVec2::new(X_MIN, y)), c.pos(DVec2::new(X_MAX, y))],
                grid,
            );
        }
        // Axes through the base.
        let axis = Stroke::new(1.0, pal.grid.gamma_multiply(2.0));
        p.line_segment(
            [c.pos(DVec2::new(X_MIN, 0.0)), c.pos(DVec2::new(X_MAX, 0.0))],
            axis,
        );
        p.line_segment(
            [c.pos(DVec2::new(0.0, Y_MIN)), c.pos(DVec2::new(0.0, Y_MAX))],
            axis,
        );
        // Keep-out zone.
        let base = c.pos(DVec2::ZERO);
        p.circle_filled(base, KEEP_OUT_RADIUS as f32 * c.scale(), pal.keep_out);
        p.circle_stroke(
            base,
            KEEP_OUT_RADIUS as f32 * c.scale(),
            Stroke::new(1.0, pal.collision.gamma_multiply(0.6)),
        );
        // Shapes.
        for (i, s) in doc.scene().obstacles.iter().enumerate() {
            let selected = self.selected == Some(i);
            let region = colours.and_then(|c| c.region_of_shape(i));
            let colour = region.map_or(pal.outline, super::super::causes::colour);
            let hot = region.is_some() && region == doc.region_hover();
            let stroke = Stroke::new(if selected || hot { 2.5 } else { 1.5 }, colour);
            if hot {
                let fill = colour.gamma_multiply(0.35);
                match *s {
                    Shape::Circle { center, radius } => {
                        p.circle_filled(c.pos(center), radius as f32 * c.scale(), fill);
                    }
                    Shape::Rect { min, max } => {
                        p.rect_filled(c.rect(min, max), 0.0, fill);
                    }
                }
            }
            match *s {
                Shape::Circle { center, radius } => {
                    p.circle_stroke(c.pos(center), radius as f32 * c.scale(), stroke);
                    if selected {
                        handle(
                            p,
                            c.pos(circle_handle(center, radius)),
                            Color32::GRAY,
                            false,
                            "",
                        );
                    }
                }
                Shape::Rect { min, max } => {
                    p.rect_stroke(c.rect(min, max), 0.0, stroke, egui::StrokeKind::Middle);
                    if selected {
                        for corner in rect_corners(min, max) {
                            handle(p, c.pos(corner), Color32::GRAY, false, "");
                        }
                    }
                }
            }
        }
        self.paint_arms(c, doc, pal);
    }

    pub(super) fn paint_arms(&self, c: &Canvas, doc: &Doc, pal: &Palette) {
        let p = &c.painter;
        if let Some(m) = &doc.pipe.manifold {
            let tip = |q: Joints| kinematics::forward(q).tip;
            m.paint(c, pal, tip, false);
            if let Some(i) = doc.manifold_hover() {
                m.paint_cell(c, i, pal.goal, tip);
            }
        }
        if let Some(r) = doc.replay_shown() {
            super::super::replay::paint(c, pal, r, |i, _| Some(r.tip(i)), 1.5);
        }
        // The path traced by the tip.
        if let Some(path) = doc.pipe.path.as_ref().ok().filter(|_| !doc.path_hidden()) {
            let tips: Vec<Pos2> = path
                .joints
                .iter()
                .map(|q| c.pos(kinematics::forward(*q).tip))
                .collect();
            p.add(egui::Shape::line(tips, Stroke::new(2.0, pal.path)));
        }
        // Arms.
        let pointer_tip = |end: End| {
            c.response.hover_pos().is_some_and(|h| {
                h.distance(c.pos(kinematics::forward(doc.end(end)).tip)) < HANDLE_HIT
            })
        };
        for end in [End::Start, End::Goal] {
            let col = pal.end(end);
            arm(
                p,
                c,
                doc.end(end),
                Stroke::new(4.0, col.gamma_multiply(0.55)),
            );
            let hot = pointer_tip(end) || matches!(self.drag, Some(Drag::Tip(e)) if e == end);
            let label = if end == End::Start { "start" } else { "goal" };
            handle(
                p,
                c.pos(kinematics::forward(doc.end(end)).tip),
                col,
                hot,
                label,
            );
        }
        if let Some(col) = doc.pipe.collision.filter(|_| !doc.path_hidden()) {
            arm(p, c, col.theta, Stroke::new(3.0, pal.collision));
            cross(
                p,
                c.pos(kinematics::forward(col.theta).tip),
                6.0,
                Stroke::new(2.5, pal.collision),
            );
        }
        if let Some((q, _)) = doc.animated() {
            arm(p, c, q, Stroke::new(5.0, pal.arm));
        }
        if let Some(h) = doc
            .hover()
            .filter(|h| h.view != ViewId::Workspace || self.drag.is_none())
        {
            arm(p, c, h.theta, Stroke::new(5.0, pal.ghost));
        }
        p.rect_filled(
            egui::Rect::from_center_size(c.pos(DVec2::ZERO), egui::vec2(10.0, 10.0)),
            2.0,
            pal.outline,
        );
    }
}

/// Draws an arm as two links with joints.
pub(super) fn arm(p: &egui::Painter, c: &Canvas, q: Joints, stroke: Stroke) {
    let pose = kinematics::forward(q);
    let pts = [c.pos(DVec2::ZERO), c.pos(pose.elbow), c.pos(pose.tip)];
    p.line_segment([pts[0], pts[1]], stroke);
    p.line_segment([pts[1], pts[2]], stroke);
    p.circle_filled(pts[1], stroke.width * 0.9, stroke.color);
}
