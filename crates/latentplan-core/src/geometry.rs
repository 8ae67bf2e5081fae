//! Workspace geometry, below the mask and the scenes: the workspace bounds and its grid of
//! 0.125 × 0.125 cells, axis-aligned boxes, and the obstacle shapes.
//!
//! The workspace `x ∈ [-1, 2], y ∈ [-2, 2]` is cut into 32 rows along y (row 0 at the top,
//! `y ∈ [1.875, 2]`) and 24 columns along x (col 0 at the left, `x ∈ [-1, -0.875]`). A shape
//! occupies a cell when it overlaps it with positive area; touching an edge or a corner does not.

use glam::DVec2;

/// Number of mask rows (along y).
pub const ROWS: usize = 32;
/// Number of mask columns (along x).
pub const COLS: usize = 24;
/// Side of one cell in workspace units (a power of two, so grid lines are exact in floating point).
pub const CELL: f64 = 0.125;
/// Left edge of the workspace.
pub const X_MIN: f64 = -1.0;
/// Right edge of the workspace.
pub const X_MAX: f64 = 2.0;
/// Bottom edge of the workspace.
pub const Y_MIN: f64 = -2.0;
/// Top edge of the workspace.
pub const Y_MAX: f64 = 2.0;

/// An axis-aligned box `[min, max]` in workspace units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// Lower-left corner.
    pub min: DVec2,
    /// Upper-right corner.
    pub max: DVec2,
}

impl Aabb {
    /// Euclidean distance from a point to the closed box (0 inside).
    pub fn distance_to_point(&self, p: DVec2) -> f64 {
        (p - p.clamp(self.min, self.max)).length()
    }
}

/// The closed box of cell `(row, col)`.
pub fn cell_box(row: usize, col: usize) -> Aabb {
    let x0 = X_MIN + col as f64 * CELL;
    let y1 = Y_MAX - row as f64 * CELL;
    Aabb {
        min: DVec2::new(x0, y1 - CELL),
        max: DVec2::new(x0 + CELL, y1),
    }
}

/// An obstacle shape in workspace units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// A disk.
    Circle {
        /// Centre of the disk.
        center: DVec2,
        /// Radius, > 0.
        radius: f64,
    },
    /// An axis-aligned rectangle.
    Rect {
        /// Lower-left corner.
        min: DVec2,
        /// Upper-right corner, strictly above and right of `min`.
        max: DVec2,
    },
}

impl Shape {
    /// The shape's bounding box.
    pub fn bounds(&self) -> Aabb {
        match *self {
            Shape::Circle { center, radius } => Aabb {
                min: center - DVec2::splat(radius),
                max: center + DVec2::splat(radius),
            },
            Shape::Rect { min, max } => Aabb { min, max },
        }
    }

    /// The shape moved by `delta`.
    pub fn translated(&self, delta: DVec2) -> Shape {
        match *self {
            Shape::Circle { center, radius } => Shape::Circle {
                center: center + delta,
                radius,
            },
            Shape::Rect { min, max } => Shape::Rect {
                min: min + delta,
                max: max + delta,
            },
        }
    }
}

/// Whether `shape` overlaps cell `(row, col)` with positive area.
///
/// A disk overlaps a closed box with positive area exactly when the centre's distance to the
/// box is below the radius; two boxes when their open intervals overlap on both axes.
pub fn shape_overlaps_cell(shape: &Shape, row: usize, col: usize) -> bool {
    let cell = cell_box(row, col);
    match *shape {
        Shape::Circle { center, radius } => cell.distance_to_point(center) < radius,
        Shape::Rect { min, max } => {
            min.x < cell.max.x && max.x > cell.min.x && min.y < cell.max.y && max.y > cell.min.y
        }
    }
}

/// The cell `(row, col)` containing a workspace point, or `None` outside the workspace.
/// Points on a grid line go to the cell above/right of it (bottom and right edges excepted).
pub fn cell_at(p: DVec2) -> Option<(usize, usize)> {
    if !(X_MIN..=X_MAX).contains(&p.x) || !(Y_MIN..=Y_MAX).contains(&p.y) {
        return None;
    }
    let col = (((p.x - X_MIN) / CELL).floor() as usize).min(COLS - 1);
    let row = (((Y_MAX - p.y) / CELL).floor() as usize).min(ROWS - 1);
    Some((row, col))
}
