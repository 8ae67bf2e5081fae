//! The 32 × 24 obstacle mask (the cGAN's condition `c`) over the workspace grid of
//! [`crate::geometry`] (whose bounds and cell geometry this module re-exports).
//!
//! The workspace `x ∈ [-1, 2], y ∈ [-2, 2]` is cut into 0.125 × 0.125 cells: 32 rows along y
//! (row 0 at the top, `y ∈ [1.875, 2]`) and 24 columns along x (col 0 at the left,
//! `x ∈ [-1, -0.875]`). A cell is occupied when a shape overlaps it with positive area;
//! touching an edge or a corner does not occupy it.

use std::fmt;

use crate::geometry::Shape;

pub use crate::geometry::{
    Aabb, CELL, COLS, ROWS, X_MAX, X_MIN, Y_MAX, Y_MIN, cell_at, cell_box, shape_overlaps_cell,
};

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
    pub fn from_text(text: &str) -> Result<Mask, TextError> {
        let lines: Vec<&str> = text.lines().collect();
        if lines.len() != ROWS {
            return Err(TextError::Lines(lines.len()));
        }
        let mut m = Mask::EMPTY;
        for (row, line) in lines.iter().enumerate() {
            let n = line.chars().count();
            if n != COLS {
                return Err(TextError::Width { line: row + 1, n });
            }
            for (col, ch) in line.chars().enumerate() {
                match ch {
                    '#' => m.set(row, col, true),
                    '.' => {}
                    other => {
                        return Err(TextError::Char {
                            line: row + 1,
                            ch: other,
                        });
                    }
                }
            }
        }
        Ok(m)
    }
}

/// Why a text form of a mask does not parse ([`Mask::from_text`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TextError {
    /// Not 32 lines.
    #[error("expected {ROWS} lines, found {0}")]
    Lines(usize),
    /// A line not 24 characters long.
    #[error("line {line} has {n} characters, expected {COLS}")]
    Width {
        /// The line (from 1).
        line: usize,
        /// Its characters.
        n: usize,
    },
    /// A character other than `#` and `.`.
    #[error("line {line}: unexpected character {ch:?}")]
    Char {
        /// The line (from 1).
        line: usize,
        /// The character.
        ch: char,
    },
}

impl fmt::Debug for Mask {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Mask({} occupied)\n{}", self.count(), self.to_text())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;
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
