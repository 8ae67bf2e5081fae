//! The free space of a C-space in pieces: its 4-connected free components, the largest ones,
//! the target piece of a map, and the components joined by free joint segments.

use super::{CSpace, JointGrid};
use crate::collision::CollisionChecker;
use crate::kinematics::Joints;

impl CSpace {
    /// The free grid points grouped into 4-connected components (a step along one joint at a
    /// time, so a component's points are joined through free points only), largest first;
    /// each component lists its grid indices ascending.
    pub fn free_components(&self) -> Vec<Vec<usize>> {
        // A flood fill labels the points, then one pass in index order lists each piece
        // ascending. (pathfinding's `bfs_reach` keeps its visited nodes in a hash set: that,
        // and sorting each piece, took 2.5 ms on the empty scene, a tenth of a drag update in
        // the browser.)
        const NONE: u32 = u32::MAX;
        let mut label = vec![NONE; self.collides.len()];
        let mut sizes: Vec<usize> = Vec::new();
        let mut stack = Vec::new();
        for start in 0..label.len() {
            if label[start] != NONE || self.collides[start] {
                continue;
            }
            let id = u32::try_from(sizes.len()).unwrap_or(NONE - 1);
            let mut size = 0;
            label[start] = id;
            stack.push(start);
            while let Some(k) = stack.pop() {
                size += 1;
                for m in self.grid.neighbours4(k).into_iter().flatten() {
                    if label[m] == NONE && !self.collides[m] {
                        label[m] = id;
                        stack.push(m);
                    }
                }
            }
            sizes.push(size);
        }
        let mut components: Vec<Vec<usize>> =
            sizes.iter().map(|&n| Vec::with_capacity(n)).collect();
        for (k, &id) in label.iter().enumerate() {
            if id != NONE {
                components[id as usize].push(k);
            }
        }
        // Stable: equal sizes keep the order of their first grid point.
        components.sort_by_key(|c| std::cmp::Reverse(c.len()));
        components
    }

    /// The C-space with only its largest free component left free (see
    /// [`CSpace::free_components`]): every other free point is marked. A continuous map of the
    /// connected latent square onto free space that is split into several components must
    /// cross obstacles between them; onto one component it need not.
    ///
    /// # Example
    /// ```
    /// use latentplan_core::{cspace::{CSpace, JointGrid}, mask::Mask};
    /// let mut c = CSpace::compute(&Mask::EMPTY, JointGrid::EVALUATION);
    /// for j in 0..146 {
    ///     c.collides[10 * 146 + j] = true; // a wall at θ1 = -80° cuts off θ1 < -80°
    /// }
    /// let one = c.largest_component();
    /// assert_eq!(one.free_count(), 170 * 146);
    /// assert!(one.at(5, 0) && !one.at(11, 0));
    /// ```
    pub fn largest_component(&self) -> CSpace {
        self.main_components(1.0)
    }

    /// The C-space with its largest free component left free, and every other component with
    /// more than `ratio` times the largest's points (see [`CSpace::free_components`]); every
    /// other free point is marked. `ratio` 1 keeps the largest alone, like
    /// [`CSpace::largest_component`] (of equal largest components, the first).
    ///
    /// Where two components are close in size, which one is the largest can flip with a small
    /// change of the scene; keeping both there makes the kept set change only by adding or
    /// removing a component of at most `ratio` times the largest's points.
    ///
    /// # Example
    /// ```
    /// use latentplan_core::{cspace::{CSpace, JointGrid}, mask::Mask};
    /// let mut c = CSpace::compute(&Mask::EMPTY, JointGrid::EVALUATION);
    /// for j in 0..146 {
    ///     c.collides[80 * 146 + j] = true; // a wall at θ1 = -10°: 80 and 100 columns
    /// }
    /// assert_eq!(c.main_components(0.5).free_count(), 180 * 146);
    /// assert_eq!(c.main_components(0.9).free_count(), 100 * 146);
    /// ```
    pub fn main_components(&self, ratio: f64) -> CSpace {
        let mut collides = vec![true; self.collides.len()];
        let components = self.free_components();
        if let Some(largest) = components.first() {
            let floor = ratio * largest.len() as f64;
            let others = components[1..].iter().filter(|c| c.len() as f64 > floor);
            for &k in std::iter::once(largest).chain(others).flatten() {
                collides[k] = false;
            }
        }
        CSpace {
            grid: self.grid,
            collides,
        }
    }

    /// The target piece of a map on this scene (`docs/conventions.md`, "Metrics for a map on one
    /// scene"): the free piece ([`CSpace::free_components`]) holding both `query` endpoints
    /// (each at its nearest grid point) when they lie in one, else the largest piece; `None`
    /// without free space.
    ///
    /// # Example
    /// ```
    /// use latentplan_core::{cspace::{CSpace, JointGrid}, mask::Mask, Joints};
    /// let mut c = CSpace::compute(&Mask::EMPTY, JointGrid::EVALUATION);
    /// for j in 0..146 {
    ///     c.collides[10 * 146 + j] = true; // a wall at θ1 = -80° cuts off θ1 < -80°
    /// }
    /// let largest = c.target_piece(None).expect("free space");
    /// assert_eq!((largest.points.len(), largest.holds_query), (170 * 146, false));
    /// let q = (Joints::new(-88.0, 20.0), Joints::new(-85.0, 140.0));
    /// let small = c.target_piece(Some(q)).expect("free space");
    /// assert_eq!((small.points.len(), small.holds_query), (10 * 146, true));
    /// ```
    pub fn target_piece(&self, query: Option<(Joints, Joints)>) -> Option<TargetPiece> {
        let mut components = self.free_components();
        if let Some((a, b)) = query {
            let (ka, kb) = (self.grid.nearest_index(a), self.grid.nearest_index(b));
            let holding = components
                .iter()
                .position(|c| c.binary_search(&ka).is_ok() && c.binary_search(&kb).is_ok());
            if let Some(p) = holding {
                return Some(TargetPiece {
                    points: components.swap_remove(p),
                    holds_query: true,
                });
            }
        }
        (!components.is_empty()).then(|| TargetPiece {
            points: components.swap_remove(0),
            holds_query: false,
        })
    }

    /// Connected components of the free points of a C-space grid, 4-connected through grid
    /// moves that `checker` finds free along the whole segment (so two points with one label
    /// are joined by a valid path); `usize::MAX` for colliding points.
    ///
    /// Stricter than [`CSpace::free_components`], whose neighbours need only be free at the
    /// grid points: here the straight joint segment between them must be free too.
    pub fn path_components(&self, checker: &CollisionChecker) -> Vec<usize> {
        let (n1, n2) = (self.grid.n1, self.grid.n2);
        let mut label = vec![usize::MAX; self.grid.len()];
        let mut next = 0;
        let mut stack = Vec::new();
        for k0 in 0..label.len() {
            if self.collides[k0] || label[k0] != usize::MAX {
                continue;
            }
            label[k0] = next;
            stack.push(k0);
            while let Some(k) = stack.pop() {
                let (i, j) = (k / n2, k % n2);
                let p = self.grid.point(k);
                let mut visit = |m: usize| {
                    if !self.collides[m]
                        && label[m] == usize::MAX
                        && checker
                            .first_collision_on_segment(p, self.grid.point(m))
                            .is_none()
                    {
                        label[m] = next;
                        stack.push(m);
                    }
                };
                if i > 0 {
                    visit(k - n2);
                }
                if i + 1 < n1 {
                    visit(k + n2);
                }
                if j > 0 {
                    visit(k - 1);
                }
                if j + 1 < n2 {
                    visit(k + 1);
                }
            }
            next += 1;
        }
        label
    }
}

/// One free piece of a C-space, the target of a map ([`CSpace::target_piece`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TargetPiece {
    /// Grid indices of the piece, ascending.
    pub points: Vec<usize>,
    /// Whether it is the piece holding the query's start and goal (else the largest).
    pub holds_query: bool,
}

impl TargetPiece {
    /// Whether grid index `k` belongs to the piece.
    pub fn contains(&self, k: usize) -> bool {
        self.points.binary_search(&k).is_ok()
    }

    /// The C-space on `grid` with only this piece left free.
    pub fn as_cspace(&self, grid: JointGrid) -> CSpace {
        let mut collides = vec![true; grid.len()];
        for &k in &self.points {
            collides[k] = false;
        }
        CSpace { grid, collides }
    }
}

/// The share of the largest piece among pieces of `sizes` (largest first, as
/// [`CSpace::free_components`] gives them); 1 for no pieces at all.
pub fn largest_share(sizes: &[usize]) -> f64 {
    let total: usize = sizes.iter().sum();
    match sizes.first() {
        Some(&largest) if total > 0 => largest as f64 / total as f64,
        _ => 1.0,
    }
}
