//! The generator's image of a regular grid over the latent square ([`LatentGrid`]).

use glam::DVec2;

use crate::collision::CollisionChecker;
use crate::kinematics::Joints;
use crate::latent::LatentMap;

/// The generator's configurations on a regular grid over the latent square, computed once per
/// scene with one batched [`LatentMap::map`] call.
///
/// Node `k = i·n + j` has the latent `(i / (n − 1), j / (n − 1))`: the grid includes the
/// square's edges. The paper uses `n = 128` ([`LatentGrid::PAPER_SIZE`]).
#[derive(Debug, Clone, PartialEq)]
pub struct LatentGrid {
    n: usize,
    theta: Vec<Joints>,
}

impl LatentGrid {
    /// The paper's grid size: 128 × 128 = 16,384 nodes.
    pub const PAPER_SIZE: usize = 128;

    /// Applies `map` to the `n × n` grid (`n ≥ 2`).
    ///
    /// # Example
    /// ```
    /// use latentplan_core::{latent::IdentityMap, planner::LatentGrid, Joints};
    /// let g = LatentGrid::generate(&IdentityMap, 128);
    /// assert_eq!(g.len(), 16_384);
    /// assert_eq!(g.theta(0), Joints::new(-90.0, 5.0));
    /// assert_eq!(g.theta(g.len() - 1), Joints::new(90.0, 150.0));
    /// ```
    pub fn generate(map: &dyn LatentMap, n: usize) -> LatentGrid {
        let n = n.max(2);
        let z = Self::latents(n);
        let theta = map.map(&z);
        assert_eq!(
            theta.len(),
            z.len(),
            "a LatentMap should return one configuration per latent"
        );
        LatentGrid { n, theta }
    }

    /// The grid whose node `k` maps to `theta[k]`, as [`LatentGrid::generate`] would make it
    /// from a map (for images computed elsewhere, e.g. in a Web Worker); `None` unless there
    /// are `n × n` of them, `n ≥ 2`.
    pub fn from_thetas(n: usize, theta: Vec<Joints>) -> Option<LatentGrid> {
        (n >= 2 && theta.len() == n * n).then_some(LatentGrid { n, theta })
    }

    /// The latents of an `n × n` grid, `i` (z1) outer.
    pub fn latents(n: usize) -> Vec<DVec2> {
        let s = 1.0 / (n - 1) as f64;
        (0..n)
            .flat_map(|i| (0..n).map(move |j| DVec2::new(i as f64 * s, j as f64 * s)))
            .collect()
    }

    /// Nodes along each axis.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.theta.len()
    }

    /// Whether the grid has no nodes (never).
    pub fn is_empty(&self) -> bool {
        self.theta.is_empty()
    }

    /// The latent of node `k`.
    pub fn z(&self, k: usize) -> DVec2 {
        let s = 1.0 / (self.n - 1) as f64;
        DVec2::new((k / self.n) as f64 * s, (k % self.n) as f64 * s)
    }

    /// The generated configuration of node `k`.
    pub fn theta(&self, k: usize) -> Joints {
        self.theta[k]
    }

    /// All generated configurations, node order.
    pub fn thetas(&self) -> &[Joints] {
        &self.theta
    }

    /// Whether each node's configuration collides or is not a number, by `checker`'s exact
    /// check.
    pub fn collisions(&self, checker: &CollisionChecker) -> Vec<bool> {
        self.theta
            .iter()
            .map(|q| !q.is_finite() || checker.collides(*q))
            .collect()
    }

    /// The up to 8 neighbours of node `k`.
    pub fn neighbours(&self, k: usize) -> impl Iterator<Item = usize> + '_ {
        let n = self.n as isize;
        let (i, j) = ((k / self.n) as isize, (k % self.n) as isize);
        [
            (-1, -1),
            (-1, 0),
            (-1, 1),
            (0, -1),
            (0, 1),
            (1, -1),
            (1, 0),
            (1, 1),
        ]
        .into_iter()
        .filter_map(move |(di, dj)| {
            let (a, b) = (i + di, j + dj);
            (a >= 0 && a < n && b >= 0 && b < n).then(|| (a * n + b) as usize)
        })
    }

    /// The node whose generated configuration is nearest to `q` among those `allowed`.
    pub fn nearest(&self, q: Joints, allowed: impl Fn(usize) -> bool) -> Option<usize> {
        let mut best = None;
        let mut best_d = f64::INFINITY;
        for (k, t) in self.theta.iter().enumerate() {
            let d = (*t - q).length_squared();
            if d < best_d && allowed(k) {
                best_d = d;
                best = Some(k);
            }
        }
        best
    }

    /// The node nearest to latent `z` among those `allowed` (its rounded node where that is
    /// allowed); `None` when none is.
    pub fn nearest_to_latent(&self, z: DVec2, allowed: impl Fn(usize) -> bool) -> Option<usize> {
        let m = (self.n - 1) as f64;
        let index = |x: f64| ((x.clamp(0.0, 1.0) * m).round() as usize).min(self.n - 1);
        let k = index(z.x) * self.n + index(z.y);
        if allowed(k) {
            return Some(k);
        }
        (0..self.len()).filter(|&k| allowed(k)).min_by(|&a, &b| {
            self.z(a)
                .distance_squared(z)
                .total_cmp(&self.z(b).distance_squared(z))
        })
    }

    /// The latent of the node whose configuration is nearest to `q` (no refinement; cheap, for
    /// hovering and for showing where a joint-space path lies in the latent square).
    pub fn nearest_latent(&self, q: Joints) -> DVec2 {
        match self.nearest(q, |_| true) {
            Some(k) => self.z(k),
            None => crate::kinematics::normalize(q),
        }
    }
}
