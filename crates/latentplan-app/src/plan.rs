//! Planner choice and the planners the app runs.
//!
//! The latent planners work on the generator's image of a regular latent grid (the paper's
//! 128 × 128 A* graph); the result is always a latent polyline and its joint path.

use glam::DVec2;
use latentplan_core::kinematics::{self, Joints};
use latentplan_core::latent::LatentMap;
use serde::{Deserialize, Serialize};

/// Which planner runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum PlannerKind {
    /// A straight segment from start to goal in the latent square.
    Straight,
    /// A* over the latent grid (the paper's planner), with a chosen edge cost.
    #[default]
    LatentAstar,
}

impl PlannerKind {
    /// Every planner, in menu order.
    pub const ALL: [PlannerKind; 2] = [PlannerKind::Straight, PlannerKind::LatentAstar];

    /// The id used in share links.
    pub fn id(self) -> &'static str {
        match self {
            PlannerKind::Straight => "straight",
            PlannerKind::LatentAstar => "astar",
        }
    }

    /// Parses [`PlannerKind::id`].
    pub fn from_id(id: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.id() == id)
    }

    /// The menu label.
    pub fn label(self) -> &'static str {
        match self {
            PlannerKind::Straight => "Straight line (latent)",
            PlannerKind::LatentAstar => "A* on the latent grid",
        }
    }

    /// A one-line explanation for tooltips.
    pub fn describe(self) -> &'static str {
        match self {
            PlannerKind::Straight => {
                "Connect start and goal by a straight segment in the latent square. Every latent point is meant to be collision-free, so even this simplest plan should avoid the obstacles."
            }
            PlannerKind::LatentAstar => {
                "The paper's planner: A* over a grid of latent nodes, 8-connected; an edge costs the chosen criterion between the configurations the generator makes of its two ends."
            }
        }
    }

    /// Whether the planner uses a cost criterion.
    pub fn uses_criterion(self) -> bool {
        matches!(self, PlannerKind::LatentAstar)
    }
}

/// The edge cost of the latent A*.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Criterion {
    /// Joint-space distance (the paper's choice: the shortest motion of the joints).
    #[default]
    Joint,
    /// Distance travelled by the tip in the workspace.
    Tip,
    /// Latent distance (a straight line, bent only by the grid).
    Latent,
    /// Joint distance, with nodes the generator maps into collision made impassable.
    Safe,
}

impl Criterion {
    /// Every criterion, in menu order.
    pub const ALL: [Criterion; 4] = [
        Criterion::Joint,
        Criterion::Tip,
        Criterion::Latent,
        Criterion::Safe,
    ];

    /// The id used in share links.
    pub fn id(self) -> &'static str {
        match self {
            Criterion::Joint => "joint",
            Criterion::Tip => "tip",
            Criterion::Latent => "latent",
            Criterion::Safe => "safe",
        }
    }

    /// Parses [`Criterion::id`].
    pub fn from_id(id: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.id() == id)
    }

    /// The menu label.
    pub fn label(self) -> &'static str {
        match self {
            Criterion::Joint => "Shortest joint motion",
            Criterion::Tip => "Shortest tip travel",
            Criterion::Latent => "Shortest latent path",
            Criterion::Safe => "Joint motion, avoid bad latents",
        }
    }

    /// A one-line explanation for tooltips.
    pub fn describe(self) -> &'static str {
        match self {
            Criterion::Joint => {
                "Edge cost = distance between the two configurations in joint space (degrees). The paper's criterion."
            }
            Criterion::Tip => "Edge cost = distance the arm's tip moves in the workspace.",
            Criterion::Latent => {
                "Edge cost = distance in the latent square: ignores the mapping entirely."
            }
            Criterion::Safe => {
                "Joint distance, but latent nodes that the generator maps into a collision are skipped: a guard against the model's mistakes (not in the paper)."
            }
        }
    }
}

/// The generator's image of a regular `n × n` latent grid at cell centres, z1 outer.
#[derive(Debug, Clone, Default)]
pub struct LatentGrid {
    /// Nodes per side.
    pub n: usize,
    /// The latents.
    pub z: Vec<DVec2>,
    /// Their configurations.
    pub theta: Vec<Joints>,
    /// Whether each configuration collides (exact check).
    pub collides: Vec<bool>,
}

impl LatentGrid {
    /// The latent of node `(i, j)`.
    pub fn node(n: usize, i: usize, j: usize) -> DVec2 {
        DVec2::new((i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64)
    }

    /// The node nearest to a latent.
    pub fn nearest_node(&self, z: DVec2) -> usize {
        let n = self.n as f64;
        let i = (z.x * n - 0.5).round().clamp(0.0, n - 1.0) as usize;
        let j = (z.y * n - 0.5).round().clamp(0.0, n - 1.0) as usize;
        i * self.n + j
    }

    /// The latent whose configuration is nearest to `q` (normalised joint distance): the
    /// inversion `z ≈ G⁻¹(q)`, refined off the grid by a short pattern search on `map`.
    pub fn invert(&self, q: Joints, map: &dyn LatentMap) -> DVec2 {
        let Some(k) = self.nearest_theta(q) else {
            return kinematics::normalize(q).clamp(DVec2::ZERO, DVec2::ONE);
        };
        let target = kinematics::normalize(q);
        let cost = |z: DVec2| (kinematics::normalize(map.map_one(z)) - target).length_squared();
        let (mut z, mut best) = (self.z[k], cost(self.z[k]));
        let mut step = 0.5 / self.n as f64;
        for _ in 0..12 {
            let cands: Vec<DVec2> = [DVec2::X, -DVec2::X, DVec2::Y, -DVec2::Y]
                .iter()
                .map(|d| (z + *d * step).clamp(DVec2::ZERO, DVec2::ONE))
                .collect();
            let thetas = map.map(&cands);
            let mut improved = false;
            for (c, t) in cands.iter().zip(thetas) {
                let d = (kinematics::normalize(t) - target).length_squared();
                if d < best {
                    (best, z, improved) = (d, *c, true);
                }
            }
            if !improved {
                step *= 0.5;
            }
        }
        z
    }

    /// The grid node whose configuration is nearest to `q` (no refinement).
    pub fn nearest_theta(&self, q: Joints) -> Option<usize> {
        let target = kinematics::normalize(q);
        self.theta
            .iter()
            .enumerate()
            .map(|(k, t)| (k, (kinematics::normalize(*t) - target).length_squared()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(k, _)| k)
    }
}

/// A planned path: the latent polyline and the joint path the generator makes of it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PlannedPath {
    /// Latent vertices.
    pub latent: Vec<DVec2>,
    /// Joint vertices (same length as `latent`).
    pub joints: Vec<Joints>,
}

/// Why no path came out.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// The graph has no route from start to goal (only with the "safe" criterion).
    #[error("no path: every route crosses latents that the generator maps into collision")]
    NoPath,
    /// No latent grid to plan on yet.
    #[error("the latent grid is not ready")]
    NotReady,
}

/// Plans from `z_start` to `z_goal`.
pub fn plan(
    kind: PlannerKind,
    criterion: Criterion,
    grid: &LatentGrid,
    map: &dyn LatentMap,
    z_start: DVec2,
    z_goal: DVec2,
) -> Result<PlannedPath, PlanError> {
    match kind {
        PlannerKind::Straight => {
            let steps = 128;
            let latent: Vec<DVec2> = (0..=steps)
                .map(|i| z_start.lerp(z_goal, i as f64 / steps as f64))
                .collect();
            let joints = map.map(&latent);
            Ok(PlannedPath { latent, joints })
        }
        PlannerKind::LatentAstar => astar(criterion, grid, map, z_start, z_goal),
    }
}

fn astar(
    criterion: Criterion,
    grid: &LatentGrid,
    map: &dyn LatentMap,
    z_start: DVec2,
    z_goal: DVec2,
) -> Result<PlannedPath, PlanError> {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    let n = grid.n;
    if n == 0 || grid.theta.len() != n * n {
        return Err(PlanError::NotReady);
    }
    let (s, g) = (grid.nearest_node(z_start), grid.nearest_node(z_goal));
    let tips: Vec<DVec2> = if criterion == Criterion::Tip {
        grid.theta
            .iter()
            .map(|q| kinematics::forward(*q).tip)
            .collect()
    } else {
        Vec::new()
    };
    let cost = |a: usize, b: usize| -> f64 {
        match criterion {
            Criterion::Joint | Criterion::Safe => (grid.theta[a] - grid.theta[b]).length(),
            Criterion::Tip => (tips[a] - tips[b]).length(),
            Criterion::Latent => (grid.z[a] - grid.z[b]).length(),
        }
    };
    let heuristic = |a: usize| -> f64 {
        match criterion {
            Criterion::Joint | Criterion::Safe => (grid.theta[a] - grid.theta[g]).length(),
            Criterion::Tip => (tips[a] - tips[g]).length(),
            Criterion::Latent => (grid.z[a] - grid.z[g]).length(),
        }
    };
    let blocked = |k: usize| criterion == Criterion::Safe && grid.collides[k] && k != s && k != g;
    // Costs as scaled integers so the heap has a total order.
    let scale = 1e6;
    let mut dist = vec![f64::INFINITY; n * n];
    let mut prev = vec![usize::MAX; n * n];
    let mut heap = BinaryHeap::new();
    dist[s] = 0.0;
    heap.push(Reverse(((heuristic(s) * scale) as u64, s)));
    let mut done = vec![false; n * n];
    while let Some(Reverse((_, a))) = heap.pop() {
        if a == g {
            break;
        }
        if std::mem::replace(&mut done[a], true) {
            continue;
        }
        let (ai, aj) = ((a / n) as i64, (a % n) as i64);
        for (di, dj) in [
            (-1, -1),
            (-1, 0),
            (-1, 1),
            (0, -1),
            (0, 1),
            (1, -1),
            (1, 0),
            (1, 1),
        ] {
            let (bi, bj) = (ai + di, aj + dj);
            if bi < 0 || bj < 0 || bi >= n as i64 || bj >= n as i64 {
                continue;
            }
            let b = (bi as usize) * n + bj as usize;
            if done[b] || blocked(b) {
                continue;
            }
            let d = dist[a] + cost(a, b);
            if d < dist[b] {
                dist[b] = d;
                prev[b] = a;
                heap.push(Reverse((((d + heuristic(b)) * scale) as u64, b)));
            }
        }
    }
    if !dist[g].is_finite() {
        return Err(PlanError::NoPath);
    }
    let mut nodes = vec![g];
    while let Some(&last) = nodes.last() {
        if last == s {
            break;
        }
        nodes.push(prev[last]);
    }
    nodes.reverse();
    let mut latent = vec![z_start];
    latent.extend(nodes.iter().map(|&k| grid.z[k]));
    latent.push(z_goal);
    latent.dedup();
    let joints = map.map(&latent);
    Ok(PlannedPath { latent, joints })
}

#[cfg(test)]
mod tests {
    use super::*;
    use latentplan_core::collision::CollisionChecker;
    use latentplan_core::latent::IdentityMap;
    use latentplan_core::mask::Mask;

    fn grid(n: usize) -> LatentGrid {
        let z: Vec<DVec2> = (0..n)
            .flat_map(|i| (0..n).map(move |j| LatentGrid::node(n, i, j)))
            .collect();
        let theta = IdentityMap.map(&z);
        let checker = CollisionChecker::new(&Mask::EMPTY);
        let collides = theta.iter().map(|q| checker.collides(*q)).collect();
        LatentGrid {
            n,
            z,
            theta,
            collides,
        }
    }

    #[test]
    fn ids_round_trip() {
        for k in PlannerKind::ALL {
            assert_eq!(PlannerKind::from_id(k.id()), Some(k));
        }
        for c in Criterion::ALL {
            assert_eq!(Criterion::from_id(c.id()), Some(c));
        }
    }

    #[test]
    fn astar_on_identity_is_nearly_straight() {
        let g = grid(32);
        let (a, b) = (DVec2::new(0.1, 0.2), DVec2::new(0.9, 0.7));
        let p = plan(
            PlannerKind::LatentAstar,
            Criterion::Latent,
            &g,
            &IdentityMap,
            a,
            b,
        )
        .expect("path");
        assert_eq!(p.latent.first(), Some(&a));
        assert_eq!(p.latent.last(), Some(&b));
        let len: f64 = p.latent.windows(2).map(|w| (w[1] - w[0]).length()).sum();
        assert!(len < (b - a).length() * 1.1, "{len}");
    }

    #[test]
    fn inversion_of_identity_is_exact_enough() {
        let g = grid(16);
        let q = Joints::new(12.3, 45.6);
        let z = g.invert(q, &IdentityMap);
        assert!((IdentityMap.map_one(z) - q).length() < 0.05, "{z}");
    }
}
