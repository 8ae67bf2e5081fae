//! The xy workspace: the arm, obstacles and their mask cells, the keep-out zone; drawing and
//! editing obstacles, painting cells, dragging the tip of the start or goal arm.

use egui::{Color32, Pos2, Stroke, Ui, Vec2};
use glam::DVec2;
use latentplan_core::dataset::KEEP_OUT_RADIUS;
use latentplan_core::kinematics::{self, Joints};
use latentplan_core::mask::{self, CELL, X_MAX, X_MIN, Y_MAX, Y_MIN};
use latentplan_core::scene::{MAX_OBSTACLES, Shape};
use serde::{Deserialize, Serialize};

use super::{Canvas, HANDLE_HIT, Palette, canvas, cross, handle};
use crate::doc::{Doc, End, Hover, Level, ViewId};

/// What a press on empty workspace does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Tool {
    /// Select, move and resize shapes.
    #[default]
    Select,
    /// Drag out a circle.
    Circle,
    /// Drag out a rectangle.
    Rect,
    /// Paint mask cells.
    Paint,
    /// Erase painted cells.
    Erase,
}

impl Tool {
    /// Every tool, in toolbar order.
    pub const ALL: [Tool; 5] = [
        Tool::Select,
        Tool::Circle,
        Tool::Rect,
        Tool::Paint,
        Tool::Erase,
    ];

    /// Toolbar label.
    pub fn label(self) -> &'static str {
        match self {
            Tool::Select => "Select",
            Tool::Circle => "○ Circle",
            Tool::Rect => "◻ Rect",
            Tool::Paint => "✏ Paint",
            Tool::Erase => "🗑 Erase",
        }
    }

    /// Keyboard shortcut.
    pub fn key(self) -> egui::Key {
        match self {
            Tool::Select => egui::Key::V,
            Tool::Circle => egui::Key::C,
            Tool::Rect => egui::Key::R,
            Tool::Paint => egui::Key::P,
            Tool::Erase => egui::Key::E,
        }
    }

    /// Tooltip.
    pub fn hint(self) -> &'static str {
        match self {
            Tool::Select => {
                "Click a shape to select it, drag it to move, drag its white handles to resize. Delete removes it. (V)"
            }
            Tool::Circle => {
                "Drag from the centre outwards to draw a circle; a tap places a small one. (C)"
            }
            Tool::Rect => {
                "Drag from corner to corner to draw a rectangle; a tap places a small one. (R)"
            }
            Tool::Paint => "Click or drag to occupy mask cells directly. (P)",
            Tool::Erase => {
                "Click or drag to clear painted cells (cells under a shape stay occupied). (E)"
            }
        }
    }
}

#[derive(Debug, Clone, Copy)]
enum Drag {
    Tip(End),
    Move { index: usize, last: DVec2 },
    NewCircle { index: usize, center: DVec2 },
    NewRect { index: usize, anchor: DVec2 },
    ResizeCircle { index: usize },
    ResizeRect { index: usize, fixed: DVec2 },
    Paint(bool),
}

/// The workspace view.
#[derive(Debug, Default)]
pub struct WorkspaceView {
    /// The active tool.
    pub tool: Tool,
    /// The selected shape.
    pub selected: Option<usize>,
    /// Where the canvas was last drawn (screen points).
    pub last_rect: Option<egui::Rect>,
    drag: Option<Drag>,
}

/// The canvas's x range (workspace units).
pub const WORLD_X: (f64, f64) = (X_MIN, X_MAX);
/// The canvas's y range (top edge at the upper end).
pub const WORLD_Y: (f64, f64) = (Y_MIN, Y_MAX);
const MIN_SIZE: f64 = 0.04;

impl WorkspaceView {
    /// Whether a drag is in progress.
    pub fn dragging(&self) -> bool {
        self.drag.is_some()
    }

    /// Deletes the selected shape.
    pub fn delete_selected(&mut self, doc: &mut Doc) {
        if let Some(i) = self.selected.take()
            && i < doc.scene.obstacles.len()
        {
            doc.checkpoint();
            doc.scene.obstacles.remove(i);
            doc.touch();
        }
    }

    /// Shows the view in a box of at most `max`.
    pub fn ui(&mut self, ui: &mut Ui, doc: &mut Doc, max: Vec2) {
        let pal = Palette::of(ui);
        let c = canvas(ui, "Workspace view", WORLD_X, WORLD_Y, max);
        self.last_rect = Some(c.response.rect);
        if self
            .selected
            .is_some_and(|i| i >= doc.scene.obstacles.len())
        {
            self.selected = None;
        }
        self.interact(&c, doc);
        if let Some(p) = c.hover_world()
            && self.drag.is_none()
            && let Some(q) = ik_near(p, doc.start)
        {
            doc.set_hover(Hover {
                theta: q,
                z: doc.pipe.latent_of_fast(q),
                view: ViewId::Workspace,
            });
        }
        if ui.is_rect_visible(c.response.rect) {
            self.paint(&c, doc, &pal);
        }
    }

    fn interact(&mut self, c: &Canvas, doc: &mut Doc) {
        let r = &c.response;
        let hit = f64::from(HANDLE_HIT / c.scale());
        if r.drag_started() {
            let press = r
                .ctx
                .input(|i| i.pointer.press_origin())
                .or(r.interact_pointer_pos());
            if let Some(press) = press {
                doc.checkpoint();
                self.drag = self.start_drag(c.world(press), hit, doc);
            }
        }
        if let (Some(drag), Some(pos)) = (self.drag, r.interact_pointer_pos())
            && r.dragged()
        {
            self.continue_drag(drag, c.world(pos), doc);
        }
        if r.drag_stopped() {
            if let Some(Drag::NewCircle { index, .. } | Drag::NewRect { index, .. }) = self.drag
                && let Some(s) = doc.scene.obstacles.get(index)
            {
                let b = s.bounds();
                if (b.max - b.min).min_element() < MIN_SIZE {
                    doc.scene.obstacles.remove(index);
                    self.selected = None;
                    doc.touch();
                }
            }
            self.drag = None;
        }
        if r.clicked()
            && let Some(pos) = r.interact_pointer_pos()
        {
            self.click(c.world(pos), hit, doc);
        }
    }

    fn start_drag(&mut self, p: DVec2, hit: f64, doc: &mut Doc) -> Option<Drag> {
        // Arm tips first: they are small and must stay grabbable over obstacles.
        for end in [End::Start, End::Goal] {
            if (kinematics::forward(doc.end(end)).tip - p).length() < hit {
                return Some(Drag::Tip(end));
            }
        }
        match self.tool {
            Tool::Select => {
                if let Some(i) = self.selected
                    && let Some(shape) = doc.scene.obstacles.get(i)
                {
                    match *shape {
                        Shape::Circle { center, radius } => {
                            if (circle_handle(center, radius) - p).length() < hit {
                                return Some(Drag::ResizeCircle { index: i });
                            }
                        }
                        Shape::Rect { min, max } => {
                            for (k, corner) in rect_corners(min, max).into_iter().enumerate() {
                                if (corner - p).length() < hit {
                                    let fixed = rect_corners(min, max)[(k + 2) % 4];
                                    return Some(Drag::ResizeRect { index: i, fixed });
                                }
                            }
                        }
                    }
                }
                self.selected = shape_at(&doc.scene.obstacles, p);
                self.selected.map(|index| Drag::Move { index, last: p })
            }
            Tool::Circle | Tool::Rect if !room_for_a_shape(doc) => None,
            Tool::Circle => {
                doc.scene.obstacles.push(Shape::Circle {
                    center: p,
                    radius: MIN_SIZE / 2.0,
                });
                let index = doc.scene.obstacles.len() - 1;
                self.selected = Some(index);
                Some(Drag::NewCircle { index, center: p })
            }
            Tool::Rect => {
                doc.scene.obstacles.push(Shape::Rect {
                    min: p,
                    max: p + DVec2::splat(MIN_SIZE / 2.0),
                });
                let index = doc.scene.obstacles.len() - 1;
                self.selected = Some(index);
                Some(Drag::NewRect { index, anchor: p })
            }
            Tool::Paint | Tool::Erase => {
                let value = self.tool == Tool::Paint;
                paint_cell(doc, p, value);
                Some(Drag::Paint(value))
            }
        }
    }

    fn continue_drag(&mut self, drag: Drag, p: DVec2, doc: &mut Doc) {
        let clamp = |p: DVec2| p.clamp(DVec2::new(X_MIN, Y_MIN), DVec2::new(X_MAX, Y_MAX));
        match drag {
            Drag::Tip(end) => {
                let q = ik_near(p, doc.end(end)).unwrap_or_else(|| kinematics::inverse_nearest(p));
                doc.set_end(end, q);
            }
            Drag::Move { index, last } => {
                let p = clamp(p);
                if let Some(s) = doc.scene.obstacles.get_mut(index) {
                    *s = s.translated(p - last);
                    self.drag = Some(Drag::Move { index, last: p });
                    doc.touch();
                }
            }
            Drag::NewCircle { index, center } => {
                let radius = (p - center).length().max(MIN_SIZE / 2.0);
                if let Some(s) = doc.scene.obstacles.get_mut(index) {
                    *s = Shape::Circle { center, radius };
                    doc.touch();
                }
            }
            Drag::ResizeCircle { index } => {
                if let Some(Shape::Circle { center, radius }) = doc.scene.obstacles.get_mut(index) {
                    *radius = (p - *center).length().max(MIN_SIZE / 2.0);
                    doc.touch();
                }
            }
            Drag::NewRect {
                index,
                anchor: fixed,
            }
            | Drag::ResizeRect { index, fixed } => {
                let p = clamp(p);
                let (min, max) = (
                    fixed.min(p),
                    fixed.max(p).max(fixed.min(p) + DVec2::splat(1e-3)),
                );
                if let Some(s) = doc.scene.obstacles.get_mut(index) {
                    *s = Shape::Rect { min, max };
                    doc.touch();
                }
            }
            Drag::Paint(value) => paint_cell(doc, p, value),
        }
    }

    fn click(&mut self, p: DVec2, hit: f64, doc: &mut Doc) {
        for end in [End::Start, End::Goal] {
            if (kinematics::forward(doc.end(end)).tip - p).length() < hit {
                return;
            }
        }
        match self.tool {
            Tool::Select => self.selected = shape_at(&doc.scene.obstacles, p),
            Tool::Circle | Tool::Rect if !room_for_a_shape(doc) => {}
            Tool::Circle => {
                doc.checkpoint();
                doc.scene.obstacles.push(Shape::Circle {
                    center: p,
                    radius: 0.2,
                });
                self.selected = Some(doc.scene.obstacles.len() - 1);
                doc.touch();
            }
            Tool::Rect => {
                doc.checkpoint();
                let half = DVec2::splat(0.2);
                doc.scene.obstacles.push(Shape::Rect {
                    min: p - half,
                    max: p + half,
                });
                self.selected = Some(doc.scene.obstacles.len() - 1);
                doc.touch();
            }
            Tool::Paint | Tool::Erase => {
                doc.checkpoint();
                paint_cell(doc, p, self.tool == Tool::Paint);
            }
        }
    }

    fn paint(&self, c: &Canvas, doc: &Doc, pal: &Palette) {
        let p = &c.painter;
        p.rect_filled(c.response.rect, 0.0, pal.bg);
        // Cells and grid.
        let mask = doc.scene.mask();
        for (r, col) in mask.occupied() {
            let b = mask::cell_box(r, col);
            p.rect_filled(c.rect(b.min, b.max), 0.0, pal.obstacle);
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
        for (i, s) in doc.scene.obstacles.iter().enumerate() {
            let selected = self.selected == Some(i);
            let stroke = Stroke::new(if selected { 2.5 } else { 1.5 }, pal.outline);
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

    fn paint_arms(&self, c: &Canvas, doc: &Doc, pal: &Palette) {
        let p = &c.painter;
        // The path traced by the tip.
        if let Ok(path) = &doc.pipe.path {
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
        if let Some(col) = doc.pipe.collision {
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
            .hover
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
fn arm(p: &egui::Painter, c: &Canvas, q: Joints, stroke: Stroke) {
    let pose = kinematics::forward(q);
    let pts = [c.pos(DVec2::ZERO), c.pos(pose.elbow), c.pos(pose.tip)];
    p.line_segment([pts[0], pts[1]], stroke);
    p.line_segment([pts[1], pts[2]], stroke);
    p.circle_filled(pts[1], stroke.width * 0.9, stroke.color);
}

/// The inverse-kinematics solution for a tip target nearest to `near`, if reachable.
fn ik_near(p: DVec2, near: Joints) -> Option<Joints> {
    kinematics::inverse(p)
        .into_iter()
        .min_by(|a, b| (*a - near).length().total_cmp(&(*b - near).length()))
}

fn circle_handle(center: DVec2, radius: f64) -> DVec2 {
    center + DVec2::new(1.0, 1.0).normalize() * radius
}

fn rect_corners(min: DVec2, max: DVec2) -> [DVec2; 4] {
    [min, DVec2::new(max.x, min.y), max, DVec2::new(min.x, max.y)]
}

/// The topmost shape containing `p` (the last drawn wins).
fn shape_at(shapes: &[Shape], p: DVec2) -> Option<usize> {
    shapes.iter().rposition(|s| match *s {
        Shape::Circle { center, radius } => (p - center).length() <= radius.max(0.05),
        Shape::Rect { min, max } => p.cmpge(min - 0.02).all() && p.cmple(max + 0.02).all(),
    })
}

/// Whether the scene can take one more shape; says why not when it is full.
fn room_for_a_shape(doc: &mut Doc) -> bool {
    let room = doc.scene.obstacles.len() < MAX_OBSTACLES;
    if !room {
        doc.notify(
            Level::Warning,
            format!("A scene holds at most {MAX_OBSTACLES} shapes: delete one to add another."),
        );
    }
    room
}

fn paint_cell(doc: &mut Doc, p: DVec2, value: bool) {
    let Some(cell) = mask::cell_at(p) else { return };
    let has = doc.scene.cells.contains(&cell);
    if value && !has {
        doc.scene.cells.push(cell);
        doc.touch();
    } else if !value && has {
        doc.scene.cells.retain(|c| *c != cell);
        doc.touch();
    }
}
