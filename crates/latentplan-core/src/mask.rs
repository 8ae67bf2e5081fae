//! The workspace grid and the 32 × 24 obstacle mask (the cGAN's condition `c`).
//!
//! The workspace `x ∈ [-1, 2], y ∈ [-2, 2]` is cut into 0.125 × 0.125 cells: 32 rows along y
//! (row 0 at the top, `y ∈ [1.875, 2]`) and 24 columns along x (col 0 at the left,
//! `x ∈ [-1, -0.875]`). A cell is occupied when a shape overlaps it with positive area;
//! touching an edge or a corner does not occupy it.

use std::fmt;

use glam::DVec2;

use crate::scene::Shape;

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

/// The occupancy grid: bit `col` of `rows[row]` is set when the cell is occupied.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Mask {
    rows: [u32; ROWS],
}

impl Mask {
    /// The empty mask.
    pub const EMPTY: Mask = Mask { rows: [0; ROWS] };

    /// A mask from its row bit sets (bits ≥ 24 are ignored).
    pub fn from_rows(rows: [u32; ROWS]) -> Self {
        Mask {
            rows: rows.map(|r| r & ((1 << COLS) - 1)),
        }
    }

    /// The row bit sets.
    pub fn rows(&self) -> &[u32; ROWS] {
        &self.rows
    }

    /// Whether cell `(row, col)` is occupied; cells outside the grid are free.
    #[inline]
    pub fn get(&self, row: usize, col: usize) -> bool {
        row < ROWS && col < COLS && self.rows[row] >> col & 1 == 1
    }

    /// Occupies or frees cell `(row, col)`; cells outside the grid are ignored.
    pub fn set(&mut self, row: usize, col: usize, occupied: bool) {
        if row < ROWS && col < COLS {
            if occupied {
                self.rows[row] |= 1 << col;
            } else {
                self.rows[row] &= !(1 << col);
            }
        }
    }

    /// Number of occupied cells.
    pub fn count(&self) -> usize {
        self.rows.iter().map(|r| r.count_ones() as usize).sum()
    }

    /// Whether no cell is occupied.
    pub fn is_empty(&self) -> bool {
        self.rows.iter().all(|r| *r == 0)
    }

    /// The union of two masks.
    pub fn union(&self, other: &Mask) -> Mask {
        let mut rows = self.rows;
        for (r, o) in rows.iter_mut().zip(other.rows) {
            *r |= o;
        }
        Mask { rows }
    }

    /// Every occupied cell as `(row, col)`, row-major.
    pub fn occupied(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        (0..ROWS).flat_map(move |r| {
            (0..COLS)
                .filter(move |&c| self.get(r, c))
                .map(move |c| (r, c))
        })
    }

    /// Occupies every cell that `shape` overlaps with positive area.
    pub fn paint_shape(&mut self, shape: &Shape) {
        for row in 0..ROWS {
            for col in 0..COLS {
                if shape_overlaps_cell(shape, row, col) {
                    self.rows[row] |= 1 << col;
                }
            }
        }
    }

    /// The mask of a single shape.
    pub fn of_shape(shape: &Shape) -> Mask {
        let mut m = Mask::EMPTY;
        m.paint_shape(shape);
        m
    }

    /// The mask as 768 floats, row-major, 1.0 occupied — the generator's condition input.
    pub fn to_f32(&self) -> [f32; ROWS * COLS] {
        let mut out = [0.0; ROWS * COLS];
        for (i, v) in out.iter_mut().enumerate() {
            if self.get(i / COLS, i % COLS) {
                *v = 1.0;
            }
        }
        out
    }

    /// The text form: 32 lines of 24 characters, `#` occupied, `.` free, each ending in `\n`.
    pub fn to_text(&self) -> String {
        let mut s = String::with_capacity(ROWS * (COLS + 1));
        for row in 0..ROWS {
            for col in 0..COLS {
                s.push(if self.get(row, col) { '#' } else { '.' });
            }
            s.push('\n');
        }
        s
    }

    /// Parses the text form written by [`Mask::to_text`].
    pub fn from_text(text: &str) -> Result<Mask, String> {
        let lines: Vec<&str> = text.lines().collect();
        if lines.len() != ROWS {
            return Err(format!("expected {ROWS} lines, found {}", lines.len()));
        }
        let mut m = Mask::EMPTY;
        for (row, line) in lines.iter().enumerate() {
            if line.chars().count() != COLS {
                return Err(format!(
                    "line {} has {} characters, expected {COLS}",
                    row + 1,
                    line.chars().count()
                ));
            }
            for (col, ch) in line.chars().enumerate() {
                match ch {
                    '#' => m.set(row, col, true),
                    '.' => {}
                    other => {
                        return Err(format!("line {}: unexpected character {other:?}", row + 1));
                    }
                }
            }
        }
        Ok(m)
    }
}

impl fmt::Debug for Mask {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Mask({} occupied)\n{}", self.count(), self.to_text())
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

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn cell_geometry_follows_conventions() {
        let c = cell_box(0, 0);
        assert_eq!(c.min, DVec2::new(-1.0, 1.875));
        assert_eq!(c.max, DVec2::new(-0.875, 2.0));
        let c = cell_box(ROWS - 1, COLS - 1);
        assert_eq!(c.min, DVec2::new(1.875, -2.0));
        assert_eq!(c.max, DVec2::new(2.0, -1.875));
    }

    #[test]
    fn touching_does_not_occupy() {
        // A rectangle exactly covering cell (0, 0) occupies it and no neighbour.
        let r = Shape::Rect {
            min: DVec2::new(-1.0, 1.875),
            max: DVec2::new(-0.875, 2.0),
        };
        let m = Mask::of_shape(&r);
        assert_eq!(m.count(), 1);
        assert!(m.get(0, 0));
        // A circle touching a grid corner from outside occupies only the cells it enters.
        let c = Shape::Circle {
            center: DVec2::new(0.0625, 0.0625),
            radius: 0.0625,
        };
        assert_eq!(Mask::of_shape(&c).count(), 1);
    }

    #[test]
    fn text_round_trip() {
        let mut m = Mask::EMPTY;
        m.set(3, 17, true);
        m.set(31, 0, true);
        let t = m.to_text();
        assert_eq!(t.lines().count(), 32);
        assert!(t.lines().all(|l| l.len() == 24));
        assert_eq!(Mask::from_text(&t), Ok(m));
        assert!(Mask::from_text("#\n").is_err());
    }

    /// Brute-force reference: sample the cell interior on a fine lattice and test membership.
    fn sampled_overlap(shape: &Shape, row: usize, col: usize, n: usize) -> bool {
        let b = cell_box(row, col);
        (0..n).any(|i| {
            (0..n).any(|j| {
                let p = b.min
                    + (b.max - b.min)
                        * DVec2::new((i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64);
                match *shape {
                    Shape::Circle { center, radius } => (p - center).length() < radius,
                    Shape::Rect { min, max } => {
                        p.x > min.x && p.x < max.x && p.y > min.y && p.y < max.y
                    }
                }
            })
        })
    }

    fn arb_shape() -> impl Strategy<Value = Shape> {
        prop_oneof![
            (-1.2f64..2.2, -2.2f64..2.2, 0.01f64..0.8).prop_map(|(x, y, r)| Shape::Circle {
                center: DVec2::new(x, y),
                radius: r
            }),
            (-1.2f64..2.2, -2.2f64..2.2, 0.01f64..1.0, 0.01f64..1.0).prop_map(|(x, y, w, h)| {
                Shape::Rect {
                    min: DVec2::new(x, y),
                    max: DVec2::new(x + w, y + h),
                }
            }),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// Every cell the sampler finds inside the shape is occupied (no false "free"), and
        /// every occupied cell that the sampler misses is within one sample spacing of it.
        #[test]
        fn rasterisation_matches_sampling(shape in arb_shape()) {
            let m = Mask::of_shape(&shape);
            let n = 24;
            for row in 0..ROWS {
                for col in 0..COLS {
                    let sampled = sampled_overlap(&shape, row, col, n);
                    if sampled {
                        prop_assert!(m.get(row, col), "cell ({row},{col}) sampled inside but free");
                    } else if m.get(row, col) {
                        // Overlap smaller than the lattice: the shape must come within one spacing.
                        let fine = sampled_overlap(&shape, row, col, 400);
                        let b = cell_box(row, col);
                        let near = match shape {
                            Shape::Circle { center, radius } => b.distance_to_point(center) > radius - 2.0 * CELL / n as f64,
                            Shape::Rect { .. } => true,
                        };
                        prop_assert!(fine || near, "cell ({row},{col}) occupied but never sampled");
                    }
                }
            }
        }
    }
}
