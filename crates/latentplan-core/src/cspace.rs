//! Collision labels on a regular joint grid (the C-space): the 5° training grid, the 1°
//! evaluation grid, or any other step.

use crate::collision::CollisionChecker;
use crate::kinematics::{
    ArmPose, Joints, LINK_LENGTH, THETA1_MAX, THETA1_MIN, THETA2_MAX, THETA2_MIN,
};
use crate::mask::Mask;
use glam::DVec2;

mod causes;
mod components;
pub use causes::{Causes, Region};
pub use components::{TargetPiece, largest_share};

/// A regular grid over the joint limits: θ1 from -90 upwards and θ2 from 5 upwards in steps of
/// `step` degrees, up to and including the upper limits where the step divides the range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointGrid {
    /// Grid spacing in degrees.
    pub step: f64,
    /// Number of θ1 values.
    pub n1: usize,
    /// Number of θ2 values.
    pub n2: usize,
}

/// A grid step outside `[JointGrid::MIN_STEP, 145]` degrees (or not a number).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("step must be a number in [{min}, 145] degrees, found {0}", min = JointGrid::MIN_STEP)]
pub struct StepError(pub f64);

impl JointGrid {
    /// The paper's training grid: 5°, 37 × 30 = 1,110 points.
    pub const TRAINING: JointGrid = JointGrid {
        step: 5.0,
        n1: 37,
        n2: 30,
    };
    /// The paper's evaluation grid: 1°, 181 × 146 = 26,426 points.
    pub const EVALUATION: JointGrid = JointGrid {
        step: 1.0,
        n1: 181,
        n2: 146,
    };

    /// The finest step [`JointGrid::new`] accepts: 1,801 × 1,451 = 2.6 million points, a
    /// hundred times the evaluation grid (a finer grid only costs memory and time).
    pub const MIN_STEP: f64 = 0.1;

    /// The grid of spacing `step` degrees, or an error for a step outside
    /// `[MIN_STEP, 145]`.
    pub fn new(step: f64) -> Result<JointGrid, StepError> {
        if !(Self::MIN_STEP..=THETA2_MAX - THETA2_MIN).contains(&step) {
            return Err(StepError(step));
        }
        let count = |range: f64| ((range + 1e-9) / step).floor() as usize + 1;
        Ok(JointGrid {
            step,
            n1: count(THETA1_MAX - THETA1_MIN),
            n2: count(THETA2_MAX - THETA2_MIN),
        })
    }

    /// Number of grid points.
    pub fn len(&self) -> usize {
        self.n1 * self.n2
    }

    /// Whether the grid has no points (never, for a grid made by [`JointGrid::new`]).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The θ1 value of column `i`.
    pub fn theta1(&self, i: usize) -> f64 {
        THETA1_MIN + i as f64 * self.step
    }

    /// The θ2 value of row `j`.
    pub fn theta2(&self, j: usize) -> f64 {
        THETA2_MIN + j as f64 * self.step
    }

    /// The configuration at flat index `k` (θ1 outer, θ2 inner).
    pub fn point(&self, k: usize) -> Joints {
        Joints::new(self.theta1(k / self.n2), self.theta2(k % self.n2))
    }

    /// The grid points next to point `k` along one joint (its 4-neighbours), where they exist.
    pub fn neighbours4(&self, k: usize) -> [Option<usize>; 4] {
        let (i, j) = (k / self.n2, k % self.n2);
        [
            (i > 0).then(|| k - self.n2),
            (i + 1 < self.n1).then(|| k + self.n2),
            (j > 0).then(|| k - 1),
            (j + 1 < self.n2).then(|| k + 1),
        ]
    }

    /// The flat index of the grid point nearest to `q` (clamped into the grid).
    pub fn nearest_index(&self, q: Joints) -> usize {
        let i = ((q.x - THETA1_MIN) / self.step)
            .round()
            .clamp(0.0, (self.n1 - 1) as f64) as usize;
        let j = ((q.y - THETA2_MIN) / self.step)
            .round()
            .clamp(0.0, (self.n2 - 1) as f64) as usize;
        i * self.n2 + j
    }
}

/// Collision labels on a [`JointGrid`], θ1 in the outer loop and θ2 inner, both ascending.
#[derive(Debug, Clone, PartialEq)]
pub struct CSpace {
    /// The grid the labels are on.
    pub grid: JointGrid,
    /// `collides[i * n2 + j]` for θ1 index `i` and θ2 index `j`.
    pub collides: Vec<bool>,
}

impl CSpace {
    /// Labels every point of `grid` against `mask`.
    ///
    /// # Example
    /// ```
    /// use latentplan_core::{cspace::{CSpace, JointGrid}, mask::Mask};
    /// let c = CSpace::compute(&Mask::EMPTY, JointGrid::EVALUATION);
    /// assert_eq!(c.collides.len(), 26_426);
    /// assert_eq!(c.free_count(), 26_426);
    /// ```
    pub fn compute(mask: &Mask, grid: JointGrid) -> CSpace {
        CSpace::compute_with(&CollisionChecker::new(mask), grid)
    }

    /// Labels every point of `grid` with a prepared checker.
    pub fn compute_with(checker: &CollisionChecker, grid: JointGrid) -> CSpace {
        let rad = |deg: f64| deg.to_radians().sin_cos();
        let t1: Vec<(f64, f64)> = (0..grid.n1).map(|i| rad(grid.theta1(i))).collect();
        let t2: Vec<(f64, f64)> = (0..grid.n2).map(|j| rad(grid.theta2(j))).collect();
        let mut collides = Vec::with_capacity(grid.len());
        for &(s1, c1) in &t1 {
            let elbow = DVec2::new(c1, s1) * LINK_LENGTH;
            if checker.segment_hits(ArmPose::BASE, elbow) {
                collides.extend(std::iter::repeat_n(true, grid.n2));
                continue;
            }
            for &(s2, c2) in &t2 {
                // cos/sin of θ1 + θ2 by the addition formulas.
                let dir = DVec2::new(c1 * c2 - s1 * s2, s1 * c2 + c1 * s2);
                collides.push(checker.segment_hits(elbow, elbow + dir * LINK_LENGTH));
            }
        }
        CSpace { grid, collides }
    }

    /// Number of collision-free grid points.
    pub fn free_count(&self) -> usize {
        self.collides.iter().filter(|c| !**c).count()
    }

    /// Whether the grid point `(i, j)` collides.
    pub fn at(&self, i: usize, j: usize) -> bool {
        self.collides[i * self.grid.n2 + j]
    }

    /// Chamfer distances (degrees, 1 and √2 steps between neighbouring grid points) from every
    /// grid point to the nearest point of the other class: for a free point, to the nearest
    /// collision; for a colliding one, to the nearest free point. Where the other class is
    /// absent the distance is `f32::INFINITY`.
    pub fn distances(&self) -> Vec<f32> {
        let (n1, n2) = (self.grid.n1, self.grid.n2);
        let step = self.grid.step as f32;
        let diag = step * std::f32::consts::SQRT_2;
        let mut out = vec![0.0f32; self.collides.len()];
        for target in [true, false] {
            // Distance to the nearest point whose label is `target`, for the others.
            let mut d: Vec<f32> = self
                .collides
                .iter()
                .map(|c| if *c == target { 0.0 } else { f32::INFINITY })
                .collect();
            let at = |i: usize, j: usize| i * n2 + j;
            for i in 0..n1 {
                for j in 0..n2 {
                    let mut v = d[at(i, j)];
                    if i > 0 {
                        v = v.min(d[at(i - 1, j)] + step);
                        if j > 0 {
                            v = v.min(d[at(i - 1, j - 1)] + diag);
                        }
                        if j + 1 < n2 {
                            v = v.min(d[at(i - 1, j + 1)] + diag);
                        }
                    }
                    if j > 0 {
                        v = v.min(d[at(i, j - 1)] + step);
                    }
                    d[at(i, j)] = v;
                }
            }
            for i in (0..n1).rev() {
                for j in (0..n2).rev() {
                    let mut v = d[at(i, j)];
                    if i + 1 < n1 {
                        v = v.min(d[at(i + 1, j)] + step);
                        if j > 0 {
                            v = v.min(d[at(i + 1, j - 1)] + diag);
                        }
                        if j + 1 < n2 {
                            v = v.min(d[at(i + 1, j + 1)] + diag);
                        }
                    }
                    if j + 1 < n2 {
                        v = v.min(d[at(i, j + 1)] + step);
                    }
                    d[at(i, j)] = v;
                }
            }
            for (k, c) in self.collides.iter().enumerate() {
                if *c != target {
                    out[k] = d[k];
                }
            }
        }
        out
    }

    /// The C-space grown by a safety margin: a grid point is marked when some colliding grid
    /// point lies within `margin_deg` of it (Euclidean, in degrees over both joints). A margin
    /// of zero (or less) returns the labels unchanged.
    ///
    /// # Example
    /// ```
    /// use latentplan_core::{cspace::{CSpace, JointGrid}, mask::Mask};
    /// let mut c = CSpace::compute(&Mask::EMPTY, JointGrid::EVALUATION);
    /// c.collides[90 * 146 + 70] = true; // one colliding point at θ = (0°, 75°)
    /// let grown = c.dilated(2.0);
    /// assert_eq!(grown.collides.iter().filter(|x| **x).count(), 13); // a disc of radius 2
    /// ```
    pub fn dilated(&self, margin_deg: f64) -> CSpace {
        let r = margin_deg / self.grid.step;
        if r.is_nan() || r <= 0.0 {
            return self.clone();
        }
        let reach = r.floor() as isize;
        let offsets: Vec<(isize, isize)> = (-reach..=reach)
            .flat_map(|di| (-reach..=reach).map(move |dj| (di, dj)))
            .filter(|&(di, dj)| ((di * di + dj * dj) as f64) <= r * r + 1e-9)
            .collect();
        let (n1, n2) = (self.grid.n1 as isize, self.grid.n2 as isize);
        let mut collides = self.collides.clone();
        for (k, _) in self.collides.iter().enumerate().filter(|(_, c)| **c) {
            let (i, j) = ((k / self.grid.n2) as isize, (k % self.grid.n2) as isize);
            for &(di, dj) in &offsets {
                let (a, b) = (i + di, j + dj);
                if (0..n1).contains(&a) && (0..n2).contains(&b) {
                    collides[(a * n2 + b) as usize] = true;
                }
            }
        }
        CSpace {
            grid: self.grid,
            collides,
        }
    }

    /// The labels as CSV: header `theta1,theta2,collides`, one row per grid point.
    pub fn to_csv(&self) -> String {
        let mut s = String::with_capacity(self.grid.len() * 12 + 32);
        s.push_str("theta1,theta2,collides\n");
        for (k, c) in self.collides.iter().enumerate() {
            let q = self.grid.point(k);
            s.push_str(&format!(
                "{},{},{}\n",
                fmt_deg(q.x),
                fmt_deg(q.y),
                u8::from(*c)
            ));
        }
        s
    }
}

/// Formats an angle without a trailing `.0` for whole degrees (`-90`, `2.5`).
pub fn fmt_deg(x: f64) -> String {
    let r = (x * 1e9).round() / 1e9;
    if r == r.trunc() {
        format!("{}", r as i64)
    } else {
        format!("{r}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids_have_the_papers_sizes() {
        assert_eq!(JointGrid::new(5.0), Ok(JointGrid::TRAINING));
        assert_eq!(JointGrid::new(1.0), Ok(JointGrid::EVALUATION));
        assert_eq!(JointGrid::TRAINING.len(), 1_110);
        assert_eq!(JointGrid::EVALUATION.len(), 26_426);
        assert!(JointGrid::new(0.0).is_err());
        assert!(JointGrid::new(f64::NAN).is_err());
        assert!(JointGrid::new(1e-9).is_err());
        assert_eq!(
            JointGrid::new(JointGrid::MIN_STEP).map(|g| g.len()),
            Ok(1_801 * 1_451)
        );
        let g = JointGrid::new(7.0).expect("valid");
        assert!(g.theta1(g.n1 - 1) <= 90.0 && g.theta1(g.n1 - 1) + 7.0 > 90.0);
    }

    #[test]
    fn distances_reach_the_other_class() {
        let mut c = CSpace::compute(&Mask::EMPTY, JointGrid::EVALUATION);
        assert!(c.distances().iter().all(|d| d.is_infinite()));
        c.collides[90 * 146 + 70] = true;
        let d = c.distances();
        assert_eq!(
            d[90 * 146 + 70],
            1.0,
            "a lone collision is 1° from free space"
        );
        assert_eq!(d[93 * 146 + 70], 3.0);
        assert!((d[92 * 146 + 72] - 2.0 * std::f32::consts::SQRT_2).abs() < 1e-5);
        assert_eq!(d[90 * 146 + 60], 10.0);
    }

    #[test]
    fn dilation_grows_by_the_margin_and_keeps_the_grid() {
        let mut m = Mask::EMPTY;
        m.set(4, 12, true);
        let c = CSpace::compute(&m, JointGrid::EVALUATION);
        assert_eq!(c.dilated(0.0), c);
        let g = c.dilated(3.0);
        assert_eq!(g.grid, c.grid);
        for k in 0..c.grid.len() {
            assert!(
                !c.collides[k] || g.collides[k],
                "dilation keeps every collision"
            );
            if g.collides[k] && !c.collides[k] {
                let q = c.grid.point(k);
                let near = (0..c.grid.len())
                    .filter(|&l| c.collides[l])
                    .any(|l| (c.grid.point(l) - q).length() <= 3.0 + 1e-9);
                assert!(near, "{q} was marked with no collision within 3°");
            }
        }
        assert!(g.free_count() < c.free_count());
    }

    #[test]
    fn free_components_split_at_walls() {
        let mut c = CSpace::compute(&Mask::EMPTY, JointGrid::EVALUATION);
        assert_eq!(c.free_components().len(), 1);
        // Walls at θ1 indices 20 and 100 (all θ2): components of 20, 79 and 80 columns.
        for i in [20, 100] {
            for j in 0..146 {
                c.collides[i * 146 + j] = true;
            }
        }
        let sizes: Vec<usize> = c.free_components().iter().map(Vec::len).collect();
        assert_eq!(sizes, vec![80 * 146, 79 * 146, 20 * 146]);
        // A diagonal contact does not connect (4-connectivity).
        let mut d = CSpace::compute(&Mask::EMPTY, JointGrid::EVALUATION);
        d.collides.iter_mut().for_each(|x| *x = true);
        d.collides[0] = false;
        d.collides[146 + 1] = false;
        assert_eq!(d.free_components().len(), 2);
        assert_eq!(d.largest_component().free_count(), 1);
        let all = CSpace {
            grid: c.grid,
            collides: vec![true; c.collides.len()],
        };
        assert!(all.free_components().is_empty());
        assert_eq!(all.largest_component().free_count(), 0);
        assert_eq!(all.main_components(0.5).free_count(), 0);
    }

    #[test]
    fn main_components_keep_the_pieces_close_to_the_largest() {
        let mut c = CSpace::compute(&Mask::EMPTY, JointGrid::EVALUATION);
        // Components of 80, 79 and 20 columns, as above.
        for i in [20, 100] {
            for j in 0..146 {
                c.collides[i * 146 + j] = true;
            }
        }
        let kept = |r: f64| c.main_components(r).free_count() / 146;
        assert_eq!(kept(1.0), 80);
        assert_eq!(kept(0.99), 80); // 79 < 0.99 · 80
        assert_eq!(kept(0.98), 80 + 79);
        assert_eq!(kept(0.5), 80 + 79);
        assert_eq!(kept(0.25), 80 + 79);
        // Strictly more than the ratio: 20 columns are exactly a quarter of 80.
        assert_eq!(kept(0.2499), 80 + 79 + 20);
        // Ratio 1 keeps exactly the largest component's points.
        let largest = &c.free_components()[0];
        let one = c.main_components(1.0);
        assert!((0..c.collides.len()).all(|k| one.collides[k] != largest.contains(&k)));
        // The 79-column piece is kept as it is: its points, and no others.
        let m = c.main_components(0.5);
        assert!(!m.at(50, 7) && !m.at(150, 7) && m.at(10, 7) && m.at(20, 7));
        // Two equal largest pieces (a wall at index 90: 90 columns each): ratio 1 keeps the
        // first (θ1 below the wall), any ratio below 1 both.
        let mut t = CSpace::compute(&Mask::EMPTY, JointGrid::EVALUATION);
        for j in 0..146 {
            t.collides[90 * 146 + j] = true;
        }
        let first = t.main_components(1.0);
        assert_eq!(first.free_count(), 90 * 146);
        assert!(!first.at(0, 7) && first.at(91, 7));
        assert_eq!(t.main_components(0.99).free_count(), 180 * 146);
    }

    #[test]
    fn components_split_a_wall() {
        // A full-height wall at x ∈ [1.0, 1.125] in the upper half cuts the sweep of link 2.
        let mut m = Mask::EMPTY;
        for row in 0..crate::mask::ROWS {
            m.set(row, 16, true);
        }
        let cs = CSpace::compute(&m, JointGrid::new(5.0).expect("valid"));
        let labels = cs.path_components(&CollisionChecker::new(&m));
        assert!(labels.iter().filter(|l| **l != usize::MAX).count() > 0);
        for (k, l) in labels.iter().enumerate() {
            assert_eq!(
                *l == usize::MAX,
                cs.collides[k],
                "every free point has a label"
            );
        }
    }

    #[test]
    fn matches_the_checker_point_by_point() {
        let mut m = Mask::EMPTY;
        for (r, c) in [(10, 15), (20, 18), (15, 9), (3, 12)] {
            m.set(r, c, true);
        }
        let ch = CollisionChecker::new(&m);
        let cs = CSpace::compute_with(&ch, JointGrid::new(2.5).expect("valid"));
        for k in 0..cs.grid.len() {
            assert_eq!(
                cs.collides[k],
                ch.collides(cs.grid.point(k)),
                "at {}",
                cs.grid.point(k)
            );
        }
        assert!(cs.free_count() < cs.grid.len());
    }

    #[test]
    fn csv_has_the_contract_layout() {
        let cs = CSpace::compute(&Mask::EMPTY, JointGrid::TRAINING);
        let csv = cs.to_csv();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], "theta1,theta2,collides");
        assert_eq!(lines[1], "-90,5,0");
        assert_eq!(lines[2], "-90,10,0");
        assert_eq!(lines[31], "-85,5,0");
        assert_eq!(lines.last(), Some(&"90,150,0"));
        assert_eq!(lines.len(), 1 + 1_110);
        assert_eq!(fmt_deg(2.5), "2.5");
    }
}
