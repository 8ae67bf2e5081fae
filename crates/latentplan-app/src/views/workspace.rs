//! The xy workspace: the arm, obstacles and their mask cells, the keep-out zone; drawing and
//! editing obstacles, painting cells, dragging the tip of the start or goal arm.

use egui::{Ui, Vec2};
use glam::DVec2;
use latentplan_core::kinematics::{self, Joints};
use latentplan_core::mask::{self, X_MAX, X_MIN, Y_MAX, Y_MIN};
use latentplan_core::scene::Shape;
use serde::{Deserialize, Serialize};

use super::section::CanvasView;
use super::{Canvas, HANDLE_HIT, Palette, canvas, cross, handle};
use crate::doc::{Doc, End, Hover, ViewId};

/// The canvas's accessibility label.
pub const LABEL: &str = "Workspace view";

mod paint;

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
        if let Some(i) = self.selected.take() {
            doc.remove_shape(i);
        }
    }

    /// Shows the view in a box of at most `max`.
    fn canvas_ui(&mut self, ui: &mut Ui, doc: &mut Doc, max: Vec2) {
        let pal = Palette::of(ui);
        let c = canvas(ui, LABEL, WORLD_X, WORLD_Y, max);
        self.last_rect = Some(c.response.rect);
        if self
            .selected
            .is_some_and(|i| i >= doc.scene().obstacles.len())
        {
            self.selected = None;
        }
        self.interact(&c, doc);
        if let (Some(p), Some(m)) = (c.hover_world(), &doc.pipe.manifold) {
            let cell = m.cell_at(p, |q| kinematics::forward(q).tip);
            doc.set_manifold_hover(cell);
        }
        if let (Some(p), Some(colours)) = (c.hover_world(), &doc.pipe.obstacle_colours) {
            let region = shape_at(&doc.scene().obstacles, p)
                .and_then(|i| colours.region_of_shape(i))
                .or_else(|| mask::cell_at(p).and_then(|cell| colours.region_of_cell(cell)));
            doc.set_region_hover(region);
        }
        if let Some(p) = c.hover_world()
            && self.drag.is_none()
            && let Some(q) = ik_near(p, doc.end(End::Start))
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
                doc.begin_gesture();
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
                && let Some(s) = doc.scene().obstacles.get(index)
            {
                let b = s.bounds();
                if (b.max - b.min).min_element() < MIN_SIZE {
                    doc.remove_shape(index);
                    self.selected = None;
                }
            }
            self.drag = None;
            doc.end_gesture();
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
                    && let Some(shape) = doc.scene().obstacles.get(i)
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
                self.selected = shape_at(&doc.scene().obstacles, p);
                self.selected.map(|index| Drag::Move { index, last: p })
            }
            Tool::Circle => {
                let index = doc.add_shape(Shape::Circle {
                    center: p,
                    radius: MIN_SIZE / 2.0,
                })?;
                self.selected = Some(index);
                Some(Drag::NewCircle { index, center: p })
            }
            Tool::Rect => {
                let index = doc.add_shape(Shape::Rect {
                    min: p,
                    max: p + DVec2::splat(MIN_SIZE / 2.0),
                })?;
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
                if let Some(s) = doc.scene().obstacles.get(index) {
                    doc.replace_shape(index, s.translated(p - last));
                    self.drag = Some(Drag::Move { index, last: p });
                }
            }
            Drag::NewCircle { index, center } => {
                let radius = (p - center).length().max(MIN_SIZE / 2.0);
                doc.replace_shape(index, Shape::Circle { center, radius });
            }
            Drag::ResizeCircle { index } => {
                if let Some(Shape::Circle { center, .. }) = doc.scene().obstacles.get(index) {
                    let center = *center;
                    let radius = (p - center).length().max(MIN_SIZE / 2.0);
                    doc.replace_shape(index, Shape::Circle { center, radius });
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
                doc.replace_shape(index, Shape::Rect { min, max });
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
            Tool::Select => self.selected = shape_at(&doc.scene().obstacles, p),
            Tool::Circle => {
                if let Some(index) = doc.add_shape(Shape::Circle {
                    center: p,
                    radius: 0.2,
                }) {
                    self.selected = Some(index);
                }
            }
            Tool::Rect => {
                let half = DVec2::splat(0.2);
                if let Some(index) = doc.add_shape(Shape::Rect {
                    min: p - half,
                    max: p + half,
                }) {
                    self.selected = Some(index);
                }
            }
            Tool::Paint | Tool::Erase => paint_cell(doc, p, self.tool == Tool::Paint),
        }
    }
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

fn paint_cell(doc: &mut Doc, p: DVec2, value: bool) {
    if let Some(cell) = mask::cell_at(p) {
        doc.set_cell(cell, value);
    }
}

impl CanvasView for WorkspaceView {
    fn name(&self) -> &'static str {
        "workspace"
    }

    fn label(&self) -> &'static str {
        LABEL
    }

    fn ui(&mut self, ui: &mut Ui, doc: &mut Doc, max: Vec2) {
        self.canvas_ui(ui, doc, max);
    }
}
