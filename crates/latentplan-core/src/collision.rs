//! Exact collision of the arm against the occupied cells of a [`Mask`].
//!
//! A configuration collides when either closed link segment meets a closed occupied cell
//! (touching counts; a link wholly inside a cell collides). The segment test walks the grid
//! columns the segment spans and, per column, the exact range of rows its closed y-extent
//! touches — O(cells crossed) bit tests instead of one box test per occupied cell. The
//! `collision_reference` tests and the `cspace` benchmark compare it with parry2d.
//!
//! [`CollisionChecker::first_collision_on_segment`] checks a straight joint-space segment
//! continuously by conservative advancement: from a free configuration with clearance `d` no
//! point of the arm can reach an obstacle before it has moved `d`, so steps never skip a cell.

use glam::DVec2;

use crate::kinematics::{self, ArmPose, Joints};
use crate::mask::{self, Aabb, CELL, COLS, Mask, ROWS, X_MIN, Y_MAX};

/// Below this clearance (workspace units) a configuration counts as touching an obstacle;
/// the conventions let such ties fall either way.
pub const CONTACT_TOLERANCE: f64 = 1e-6;

/// How far a run's lower bound must exceed the nearest distance found before
/// [`CollisionChecker::link_clearances`] skips the run: a relative share, and an absolute one
/// for clearances near contact, where the exact distance's rounding (about 1e-16 at the
/// workspace's scale) is larger than any relative share.
const BOUND_SLACK: (f64, f64) = (1e-9, 1e-12);

/// Slack added to computed segment extents so that rounding never turns a touch into a miss.
const EXTENT_SLACK: f64 = 1e-12;

/// A mask prepared for fast collision and clearance queries.
#[derive(Debug, Clone)]
pub struct CollisionChecker {
    mask: Mask,
    /// `columns[c]` has bit `r` set when cell `(r, c)` is occupied.
    columns: [u32; COLS],
    /// Horizontal runs of occupied cells, for clearance queries.
    runs: Vec<Aabb>,
}

impl CollisionChecker {
    /// Prepares `mask` for queries.
    pub fn new(mask: &Mask) -> Self {
        let mut columns = [0u32; COLS];
        let mut runs = Vec::new();
        for row in 0..ROWS {
            let mut col = 0;
            while col < COLS {
                if mask.get(row, col) {
                    let start = col;
                    while col < COLS && mask.get(row, col) {
                        columns[col] |= 1 << row;
                        col += 1;
                    }
                    let (a, b) = (mask::cell_box(row, start), mask::cell_box(row, col - 1));
                    runs.push(Aabb {
                        min: a.min,
                        max: b.max,
                    });
                } else {
                    col += 1;
                }
            }
        }
        CollisionChecker {
            mask: *mask,
            columns,
            runs,
        }
    }

    /// The mask this checker tests against.
    pub fn mask(&self) -> &Mask {
        &self.mask
    }

    /// Whether the closed segment `a`–`b` meets a closed occupied cell.
    pub fn segment_hits(&self, a: DVec2, b: DVec2) -> bool {
        let (xmin, xmax) = (a.x.min(b.x) - EXTENT_SLACK, a.x.max(b.x) + EXTENT_SLACK);
        let c_lo = ((xmin - X_MIN) / CELL - 1.0).ceil().max(0.0);
        let c_hi = ((xmax - X_MIN) / CELL).floor().min((COLS - 1) as f64);
        if c_lo > c_hi {
            return false;
        }
        let vertical = a.x == b.x;
        let slope = if vertical {
            0.0
        } else {
            (b.y - a.y) / (b.x - a.x)
        };
        for c in c_lo as usize..=c_hi as usize {
            let bits = self.columns[c];
            if bits == 0 {
                continue;
            }
            let (ylo, yhi) = if vertical {
                (a.y.min(b.y), a.y.max(b.y))
            } else {
                let sx0 = X_MIN + c as f64 * CELL;
                let (lo, hi) = (sx0.max(a.x.min(b.x)), (sx0 + CELL).min(a.x.max(b.x)));
                let (lo, hi) = if lo <= hi { (lo, hi) } else { (hi, lo) };
                // Clamped to the segment's own y-extent: for a near-vertical segment reached only
                // through the slack, extrapolating with a huge slope would overshoot wildly.
                let (sy0, sy1) = (a.y.min(b.y), a.y.max(b.y));
                let y0 = (a.y + (lo - a.x) * slope).clamp(sy0, sy1);
                let y1 = (a.y + (hi - a.x) * slope).clamp(sy0, sy1);
                (y0.min(y1), y0.max(y1))
            };
            let (ylo, yhi) = (ylo - EXTENT_SLACK, yhi + EXTENT_SLACK);
            let r_lo = ((Y_MAX - yhi) / CELL - 1.0).ceil().max(0.0);
            let r_hi = ((Y_MAX - ylo) / CELL).floor().min((ROWS - 1) as f64);
            if r_lo > r_hi {
                continue;
            }
            let (r_lo, r_hi) = (r_lo as u32, r_hi as u32);
            let range = (u32::MAX >> (31 - r_hi)) & (u32::MAX << r_lo);
            if bits & range != 0 {
                return true;
            }
        }
        false
    }

    /// Whether an arm pose collides.
    #[inline]
    pub fn pose_collides(&self, pose: &ArmPose) -> bool {
        pose.links().iter().any(|&(a, b)| self.segment_hits(a, b))
    }

    /// Whether a configuration (degrees) collides.
    pub fn collides(&self, q: Joints) -> bool {
        self.pose_collides(&kinematics::forward(q))
    }

    /// Distance from the arm to the nearest occupied cell (0 when colliding, ∞ on an empty mask).
    pub fn clearance(&self, q: Joints) -> f64 {
        let [d1, d2] = self.link_clearances(q);
        d1.min(d2)
    }

    /// Distance from each link to the nearest occupied cell (both 0 when the arm collides, ∞ on
    /// an empty mask).
    pub fn link_clearances(&self, q: Joints) -> [f64; 2] {
        let pose = kinematics::forward(q);
        if self.pose_collides(&pose) {
            return [0.0; 2];
        }
        pose.links().map(|(a, b)| {
            // The nearest run, skipping those whose box lies farther from the link's bounding
            // box than the nearest found so far (a lower bound of their distance, with slack
            // so that rounding never skips the nearest, [`BOUND_SLACK`]): the same minimum,
            // in a fraction of the exact distances.
            let (lo, hi) = (a.min(b), a.max(b));
            let mut nearest = f64::INFINITY;
            for run in &self.runs {
                let gap = (run.min - hi).max(lo - run.max).max(DVec2::ZERO);
                let bound = nearest * (1.0 + BOUND_SLACK.0) + BOUND_SLACK.1;
                if gap.length_squared() > bound * bound {
                    continue;
                }
                nearest = nearest.min(segment_box_distance(a, b, run));
            }
            nearest
        })
    }

    /// Checks the straight joint-space segment from `a` to `b` continuously and returns the
    /// first configuration along it that touches an obstacle, or `None` if the whole segment is
    /// free.
    ///
    /// # Example
    /// ```
    /// use latentplan_core::{collision::CollisionChecker, kinematics::Joints, scene::Scene};
    /// let scene = Scene::from_json(r#"{"version": 1, "obstacles": [{"circle": {"center": [1.4, 0.0], "radius": 0.2}}]}"#).unwrap();
    /// let checker = CollisionChecker::new(&scene.mask());
    /// let (a, b) = (Joints::new(-60.0, 30.0), Joints::new(60.0, 30.0));
    /// assert!(!checker.collides(a) && !checker.collides(b));
    /// // Both ends are free, but sweeping θ1 through 0 drags link 2 across the disk.
    /// let hit = checker.first_collision_on_segment(a, b).expect("the sweep should collide");
    /// assert!(hit.x > -60.0 && hit.x < 60.0);
    /// ```
    pub fn first_collision_on_segment(&self, a: Joints, b: Joints) -> Option<Joints> {
        // Conservative advancement, link by link: along the whole segment no point of link i
        // moves farther than `motion[i]`, so a step of `d_i / motion[i]` (a share of the
        // segment) cannot carry link i into an obstacle at distance `d_i`. Bounding each link
        // on its own matters when the nearer link hardly moves (link 1 beside an obstacle at
        // the base while the elbow swings): one bound for the whole arm would crawl there.
        let motion = kinematics::link_displacements(a, b);
        let mut t = 0.0;
        loop {
            let q = a.lerp(b, t);
            let d = self.link_clearances(q);
            if d[0].min(d[1]) < CONTACT_TOLERANCE {
                return Some(q);
            }
            let step = (0..2)
                .filter(|&i| motion[i] > 0.0)
                .map(|i| d[i] / motion[i])
                .fold(f64::INFINITY, f64::min);
            if t >= 1.0 || step == f64::INFINITY {
                return None;
            }
            t = (t + step).min(1.0);
        }
    }

    /// The first collision along a polyline in joint space, checked continuously.
    pub fn first_collision_on_path(&self, path: &[Joints]) -> Option<Joints> {
        if let [only] = path {
            return self.collides(*only).then_some(*only);
        }
        path.windows(2)
            .find_map(|w| self.first_collision_on_segment(w[0], w[1]))
    }
}

/// Distance between the closed segment `a`–`b` and the closed box (0 when they meet).
pub fn segment_box_distance(a: DVec2, b: DVec2, bx: &Aabb) -> f64 {
    if segment_meets_box(a, b, bx) {
        return 0.0;
    }
    // Disjoint convex sets in the plane: a closest pair involves a vertex of one of them.
    let corners = [
        bx.min,
        DVec2::new(bx.max.x, bx.min.y),
        bx.max,
        DVec2::new(bx.min.x, bx.max.y),
    ];
    let mut d = bx.distance_to_point(a).min(bx.distance_to_point(b));
    for c in corners {
        d = d.min(point_segment_distance(c, a, b));
    }
    d
}

/// Whether the closed segment `a`–`b` meets the closed box (Liang–Barsky clipping).
pub fn segment_meets_box(a: DVec2, b: DVec2, bx: &Aabb) -> bool {
    let d = b - a;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-d.x, a.x - bx.min.x),
        (d.x, bx.max.x - a.x),
        (-d.y, a.y - bx.min.y),
        (d.y, bx.max.y - a.y),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return false;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

/// Distance from point `p` to the closed segment `a`–`b`.
pub fn point_segment_distance(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let d = b - a;
    let len2 = d.length_squared();
    let t = if len2 == 0.0 {
        0.0
    } else {
        ((p - a).dot(d) / len2).clamp(0.0, 1.0)
    };
    (p - (a + d * t)).length()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Shape;

    fn checker_with_cell(row: usize, col: usize) -> CollisionChecker {
        let mut m = Mask::EMPTY;
        m.set(row, col, true);
        CollisionChecker::new(&m)
    }

    #[test]
    fn link_one_beside_a_base_obstacle_while_the_elbow_swings() {
        // A cell just below link 1 at θ1 = 0; the elbow swings θ2 from 10° to 150°. Link 1
        // stays put, so the segment is free however close it runs to the cell.
        let (row, col) = crate::geometry::cell_at(DVec2::new(0.45, -1.5 * crate::geometry::CELL))
            .expect("in the workspace");
        let top = crate::mask::cell_box(row, col).max.y;
        assert!(
            top < 0.0 && top > -0.3,
            "the cell lies just below the x axis: {top}"
        );
        let ch = checker_with_cell(row, col);
        let (a, b) = (Joints::new(0.0, 10.0), Joints::new(0.0, 150.0));
        assert!(
            (ch.clearance(a) + top).abs() < 1e-12,
            "link 1 runs {} above it",
            -top
        );
        assert_eq!(ch.first_collision_on_segment(a, b), None);
        // Swinging link 1 down into it collides.
        let hit = ch
            .first_collision_on_segment(a, Joints::new(-20.0, 10.0))
            .expect("link 1 sweeps the cell");
        assert!(ch.clearance(hit) < CONTACT_TOLERANCE);
    }

    #[test]
    fn clearance_is_the_nearest_run_of_all_though_far_runs_are_skipped() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for _ in 0..20 {
            let mut m = Mask::EMPTY;
            for _ in 0..rng.random_range(1..40) {
                m.set(rng.random_range(0..ROWS), rng.random_range(0..COLS), true);
            }
            let ch = CollisionChecker::new(&m);
            for _ in 0..200 {
                let q = Joints::new(rng.random_range(-90.0..90.0), rng.random_range(5.0..150.0));
                let pose = kinematics::forward(q);
                let brute = if ch.pose_collides(&pose) {
                    [0.0; 2]
                } else {
                    pose.links().map(|(a, b)| {
                        ch.runs
                            .iter()
                            .map(|run| segment_box_distance(a, b, run))
                            .fold(f64::INFINITY, f64::min)
                    })
                };
                assert_eq!(ch.link_clearances(q), brute, "{q}");
            }
        }
    }

    #[test]
    fn touching_a_cell_collides() {
        // Cell (16, 8) is x ∈ [0, 0.125], y ∈ [-0.125, 0].
        let ch = checker_with_cell(16, 8);
        assert!(!ch.segment_hits(DVec2::new(-1.0, 0.0), DVec2::new(-0.5, 0.0)));
        assert!(ch.segment_hits(DVec2::new(-1.0, 0.0), DVec2::new(0.0, 0.0)));
        assert!(ch.segment_hits(DVec2::new(0.125, 0.5), DVec2::new(0.125, 0.0)));
        assert!(ch.segment_hits(DVec2::new(0.25, 0.0), DVec2::new(0.125, -0.125)));
        assert!(!ch.segment_hits(DVec2::new(0.25, 0.0), DVec2::new(0.126, -0.125)));
    }

    #[test]
    fn near_vertical_link_on_a_grid_line_stays_in_its_rows() {
        // θ = (60°, 30°): link 2 is vertical up to rounding at x ≈ 0.5 (a grid line), above
        // occupied cells that end at y = 0.625. Found by the brute-force reference test.
        let m = Mask::of_shape(&Shape::Rect {
            min: DVec2::new(0.497, 0.0),
            max: DVec2::new(0.547, 0.597),
        });
        let ch = CollisionChecker::new(&m);
        assert!(!ch.collides(Joints::new(60.0, 30.0)));
        assert!(!ch.segment_hits(
            DVec2::new(0.5 + 1e-16, 0.866),
            DVec2::new(0.5 + 2e-16, 1.866)
        ));
    }

    #[test]
    fn a_link_inside_a_cell_collides() {
        let ch = checker_with_cell(0, 0);
        assert!(ch.segment_hits(DVec2::new(-0.95, 1.95), DVec2::new(-0.9, 1.9)));
    }

    #[test]
    fn empty_mask_never_collides() {
        let ch = CollisionChecker::new(&Mask::EMPTY);
        assert!(!ch.collides(Joints::new(0.0, 90.0)));
        assert_eq!(ch.clearance(Joints::new(0.0, 90.0)), f64::INFINITY);
        assert_eq!(
            ch.first_collision_on_segment(Joints::new(-90.0, 5.0), Joints::new(90.0, 150.0)),
            None
        );
    }

    #[test]
    fn clearance_is_the_distance_to_the_nearest_cell() {
        // Arm straight along +x at θ = (0, 5): far from a cell at the top-left corner.
        let ch = checker_with_cell(0, 0);
        let d = ch.clearance(Joints::new(-90.0, 5.0));
        // Link 1 runs down the y-axis from the origin; nearest point of the cell is (-0.875, 1.875).
        let expect = DVec2::new(-0.875, 1.875).length();
        assert!((d - expect).abs() < 1e-9, "{d} vs {expect}");
    }

    #[test]
    fn continuous_check_finds_a_thin_obstacle_between_free_samples() {
        // One cell in the sweep of the tip: vertices far apart in θ1 are free, the sweep is not.
        let m = Mask::of_shape(&Shape::Rect {
            min: DVec2::new(1.9, -0.05),
            max: DVec2::new(1.95, 0.05),
        });
        let ch = CollisionChecker::new(&m);
        let (a, b) = (Joints::new(-40.0, 5.0), Joints::new(40.0, 5.0));
        assert!(!ch.collides(a) && !ch.collides(b));
        let hit = ch.first_collision_on_segment(a, b).expect("should collide");
        assert!(ch.clearance(hit) < CONTACT_TOLERANCE);
        assert!(hit.x < 0.0, "the first contact comes before θ1 = 0: {hit}");
        assert_eq!(
            ch.first_collision_on_path(&[a, Joints::new(-40.0, 150.0), Joints::new(40.0, 150.0)]),
            None
        );
    }
}
