//! Metrics for a map on one scene, beyond the paper's (`docs/conventions.md`): coverage of the
//! target piece, edge precision, and the planning value of latent A* without repair.

use glam::DVec2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::{Metrics, median, score};
use crate::collision::CollisionChecker;
use crate::cspace::{CSpace, JointGrid, TargetPiece};
use crate::kinematics::Joints;
use crate::latent::{self, LatentMap};
use crate::mask::Mask;
use crate::planner::{self, Cost, GridAStar, LatentAStar, PlanContext, Repair};

/// Nodes per side of the latent grid of [`edge_precision`]: 128, at cell centres.
pub const EDGE_GRID: usize = 128;

/// Undirected 8-neighbour edges of the [`EDGE_GRID`]: 2·128·127 + 2·127·127 = 64,770.
pub const EDGE_COUNT: usize =
    2 * EDGE_GRID * (EDGE_GRID - 1) + 2 * (EDGE_GRID - 1) * (EDGE_GRID - 1);

/// The share of `generated` grid points (the 181 × 146 samples, as for [`score`]) that hit the
/// target piece: `|Gen ∩ piece| / |piece|`.
pub fn coverage(piece: &TargetPiece, generated: &[Joints]) -> f64 {
    let grid = JointGrid::EVALUATION;
    let mut hit = vec![false; grid.len()];
    for &q in generated {
        if q.is_finite() {
            hit[grid.nearest_index(q)] = true;
        }
    }
    let covered = piece.points.iter().filter(|&&k| hit[k]).count();
    if piece.points.is_empty() {
        0.0
    } else {
        covered as f64 / piece.points.len() as f64
    }
}

/// Edge precision of configurations generated on the 128 × 128 cell-centre latent grid
/// (`thetas[i · 128 + j]` for the latent `((i + 0.5) / 128, (j + 0.5) / 128)`): the share of its
/// undirected 8-neighbour edges whose straight joint segment the exact continuous check finds
/// free.
///
/// # Panics
/// When `thetas` does not hold 128 × 128 configurations (a bug in the caller).
pub fn edge_precision_of(thetas: &[Joints], checker: &CollisionChecker) -> f64 {
    let mut tally = EdgeTally::new(thetas.to_vec(), checker);
    tally.advance(checker, EDGE_GRID);
    tally
        .precision()
        .expect("every row of the grid was checked")
}

/// The nodes that node `(i, j)` of an `n × n` grid (node `i · n + j`) shares an 8-neighbour edge
/// with, each undirected edge once over the grid: `(i + 1, j)`, `(i, j + 1)`, `(i + 1, j + 1)`
/// and `(i + 1, j − 1)`, those inside the grid.
pub(crate) fn edges_leaving(n: usize, i: usize, j: usize) -> impl Iterator<Item = usize> {
    [
        (i + 1 < n).then(|| (i + 1) * n + j),
        (j + 1 < n).then(|| i * n + j + 1),
        (i + 1 < n && j + 1 < n).then(|| (i + 1) * n + j + 1),
        (i + 1 < n && j > 0).then(|| (i + 1) * n + j - 1),
    ]
    .into_iter()
    .flatten()
}

/// [`edge_precision_of`], a few latent rows at a time: an interactive caller spreads the
/// 64,770 exact segment checks over frames ([`EdgeTally::advance`]) and reads the same figure.
#[derive(Debug, Clone)]
pub struct EdgeTally {
    thetas: Vec<Joints>,
    free_pose: Vec<bool>,
    /// The next latent row whose outgoing edges are checked.
    row: usize,
    free: usize,
    total: usize,
}

impl EdgeTally {
    /// A tally of the 128 × 128 configurations `thetas` on the scene of `checker`, no edge
    /// checked yet.
    ///
    /// # Panics
    /// When `thetas` does not hold 128 × 128 configurations (a bug in the caller).
    pub fn new(thetas: Vec<Joints>, checker: &CollisionChecker) -> EdgeTally {
        let n = EDGE_GRID;
        assert_eq!(
            thetas.len(),
            n * n,
            "edge precision needs the 128 × 128 grid"
        );
        let free_pose = thetas
            .iter()
            .map(|q| q.is_finite() && !checker.collides(*q))
            .collect();
        EdgeTally {
            thetas,
            free_pose,
            row: 0,
            free: 0,
            total: 0,
        }
    }

    /// The tally of `map` on the scene of `checker`.
    pub fn of_map(map: &dyn LatentMap, checker: &CollisionChecker) -> EdgeTally {
        EdgeTally::new(map.map(&edge_latents()), checker)
    }

    /// Checks the edges leaving the next `rows` latent rows (right, down and the two
    /// diagonals, so each undirected edge once). Returns whether every row is done.
    pub fn advance(&mut self, checker: &CollisionChecker, rows: usize) -> bool {
        let n = EDGE_GRID;
        let end = (self.row + rows).min(n);
        for i in self.row..end {
            for j in 0..n {
                let a = i * n + j;
                for b in edges_leaving(n, i, j) {
                    self.total += 1;
                    if self.free_pose[a]
                        && self.free_pose[b]
                        && checker
                            .first_collision_on_segment(self.thetas[a], self.thetas[b])
                            .is_none()
                    {
                        self.free += 1;
                    }
                }
            }
        }
        self.row = end;
        self.is_done()
    }

    /// Whether every row's edges are checked.
    pub fn is_done(&self) -> bool {
        self.row >= EDGE_GRID
    }

    /// The edges that are not free, once every row is done.
    pub fn colliding(&self) -> Option<usize> {
        self.is_done().then(|| self.total - self.free)
    }

    /// The share of free edges, once every row is done.
    pub fn precision(&self) -> Option<f64> {
        self.is_done().then(|| {
            debug_assert_eq!(self.total, EDGE_COUNT);
            self.free as f64 / self.total as f64
        })
    }
}

/// Edge precision of `map` on the scene `checker` was made for ([`edge_precision_of`]).
pub fn edge_precision(map: &dyn LatentMap, checker: &CollisionChecker) -> f64 {
    edge_precision_of(&map.map(&edge_latents()), checker)
}

/// The share of folded cells of configurations generated on the 128 × 128 cell-centre latent
/// grid (as for [`edge_precision_of`]): the cells `(i, j)`–`(i + 1, j + 1)` whose generated
/// quadrilateral has a negative signed area (θ1 right, θ2 up; z1 right, z2 up), over the
/// 127 × 127 cells. A map that preserves orientation everywhere (a chart) has none.
///
/// # Panics
/// When `thetas` does not hold 128 × 128 configurations (a bug in the caller).
///
/// # Example
/// ```
/// use latentplan_core::{latent::{IdentityMap, LatentMap}, metrics::map::{edge_latents, folded_share_of}};
/// let thetas = IdentityMap.map(&edge_latents());
/// assert_eq!(folded_share_of(&thetas), 0.0);
/// // Mirroring θ1 folds every cell.
/// let mirrored: Vec<_> = thetas.iter().map(|q| glam::DVec2::new(-q.x, q.y)).collect();
/// assert_eq!(folded_share_of(&mirrored), 1.0);
/// ```
pub fn folded_share_of(thetas: &[Joints]) -> f64 {
    let n = EDGE_GRID;
    assert_eq!(thetas.len(), n * n, "folded cells need the 128 × 128 grid");
    let mut folded = 0usize;
    for i in 0..n - 1 {
        for j in 0..n - 1 {
            // Counter-clockwise in the latent square: (i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1).
            let quad = [
                thetas[i * n + j],
                thetas[(i + 1) * n + j],
                thetas[(i + 1) * n + j + 1],
                thetas[i * n + j + 1],
            ];
            let area: f64 = (0..4).map(|k| quad[k].perp_dot(quad[(k + 1) % 4])).sum();
            if area < 0.0 {
                folded += 1;
            }
        }
    }
    folded as f64 / ((n - 1) * (n - 1)) as f64
}

/// The share of folded cells of `map` ([`folded_share_of`]).
pub fn folded_share(map: &dyn LatentMap) -> f64 {
    folded_share_of(&map.map(&edge_latents()))
}

/// Seeded start/goal pairs in one free piece, each with grid A*'s path length on the 1°
/// C-space: the reference of [`PlanningPairs::score`].
#[derive(Debug, Clone, PartialEq)]
pub struct PlanningPairs {
    /// `(start, goal, grid A*'s joint length in degrees)`.
    pub pairs: Vec<(Joints, Joints, f64)>,
}

impl PlanningPairs {
    /// Up to `count` distinct pairs of the piece's 5° grid points (θ1 ≡ 0, θ2 ≡ 0 mod 5),
    /// drawn with `seed`, that grid A* connects (tries at most `20·count` draws).
    pub fn draw(
        ctx: &PlanContext<'_>,
        piece: &TargetPiece,
        count: usize,
        seed: u64,
    ) -> PlanningPairs {
        let grid = JointGrid::EVALUATION;
        let coarse: Vec<usize> = piece
            .points
            .iter()
            .copied()
            .filter(|&k| (k / grid.n2).is_multiple_of(5) && (k % grid.n2).is_multiple_of(5))
            .collect();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut pairs = Vec::with_capacity(count);
        let grid_astar = GridAStar::default();
        for _ in 0..count.saturating_mul(20) {
            if pairs.len() >= count || coarse.len() < 2 {
                break;
            }
            let a = coarse[rng.random_range(0..coarse.len())];
            let b = coarse[rng.random_range(0..coarse.len())];
            if a == b {
                continue;
            }
            let (s, g) = (grid.point(a), grid.point(b));
            if let Ok(p) = planner::plan(&grid_astar, ctx, s, g, &Repair::none())
                && p.is_valid()
            {
                pairs.push((s, g, p.length_joint_deg()));
            }
        }
        PlanningPairs { pairs }
    }

    /// Latent A* (joint cost, the paper's) without repair on every pair: the share of valid
    /// paths and the median of their joint length over grid A*'s.
    pub fn score(&self, ctx: &PlanContext<'_>) -> PlanningValue {
        let astar = LatentAStar::new(Cost::joint());
        let mut valid = 0usize;
        let mut ratios = Vec::new();
        for &(s, g, reference) in &self.pairs {
            if let Ok(p) = planner::plan(&astar, ctx, s, g, &Repair::none())
                && p.is_valid()
            {
                valid += 1;
                if reference > 0.0 {
                    ratios.push(p.length_joint_deg() / reference);
                }
            }
        }
        PlanningValue {
            pairs: self.pairs.len(),
            valid_without_repair: if self.pairs.is_empty() {
                f64::NAN
            } else {
                valid as f64 / self.pairs.len() as f64
            },
            median_length_ratio: median(ratios),
        }
    }
}

/// Latent A* without repair over seeded pairs of one piece ([`PlanningPairs`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlanningValue {
    /// Pairs scored.
    pub pairs: usize,
    /// Share of pairs for which latent A* without repair returned a valid path (NaN: none).
    pub valid_without_repair: f64,
    /// Median of latent A*'s joint length over grid A*'s, over its valid paths (NaN: none).
    pub median_length_ratio: f64,
}

/// A map's figures on one scene: the paper's and ours.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MapMetrics {
    /// IoU, precision, sample precision and the counts.
    #[serde(flatten)]
    pub paper: Metrics,
    /// Coverage of the target piece.
    pub coverage: f64,
    /// Edge precision on the 128 × 128 latent grid.
    pub edge_precision: f64,
    /// Share of folded cells on the 128 × 128 latent grid ([`folded_share_of`]).
    #[serde(default)]
    pub folded: f64,
    /// The target piece's share of the free grid points.
    pub target_share: f64,
}

/// One scene prepared for scoring maps: its checker, 1° C-space and target piece.
#[derive(Debug, Clone)]
pub struct SceneTruth {
    /// The exact checker.
    pub checker: CollisionChecker,
    /// The 1° C-space.
    pub cspace: CSpace,
    /// The target piece (`None`: no free space).
    pub piece: Option<TargetPiece>,
}

impl SceneTruth {
    /// The truth of `mask`, its target piece chosen for `query` if given.
    pub fn new(mask: &Mask, query: Option<(Joints, Joints)>) -> SceneTruth {
        let checker = CollisionChecker::new(mask);
        let cspace = CSpace::compute_with(&checker, JointGrid::EVALUATION);
        let piece = cspace.target_piece(query);
        SceneTruth {
            checker,
            cspace,
            piece,
        }
    }

    /// The paper's metrics, coverage and edge precision of `map`.
    pub fn evaluate(&self, map: &dyn LatentMap) -> MapMetrics {
        let samples = super::samples(map);
        let free = self.cspace.free_count();
        let edge_thetas = map.map(&edge_latents());
        MapMetrics {
            paper: score(&self.cspace, &self.checker, &samples),
            coverage: self.piece.as_ref().map_or(0.0, |p| coverage(p, &samples)),
            edge_precision: edge_precision_of(&edge_thetas, &self.checker),
            folded: folded_share_of(&edge_thetas),
            target_share: match (&self.piece, free) {
                (Some(p), f) if f > 0 => p.points.len() as f64 / f as f64,
                _ => 0.0,
            },
        }
    }
}

/// Latents at the cell centres of the 128 × 128 edge grid (z1 outer).
pub fn edge_latents() -> Vec<DVec2> {
    latent::cell_centres(EDGE_GRID, EDGE_GRID)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scene;
    use crate::latent::IdentityMap;

    #[test]
    fn a_tally_in_chunks_gives_the_figure_of_one_pass() {
        let scene = Scene::from_json(
            r#"{"version": 1, "obstacles": [{"circle": {"center": [1.2, 0.5], "radius": 0.35}}]}"#,
        )
        .expect("valid scene");
        let checker = CollisionChecker::new(&scene.mask());
        let whole = edge_precision(&IdentityMap, &checker);
        assert!(whole > 0.0 && whole < 1.0, "{whole}");
        let mut tally = EdgeTally::of_map(&IdentityMap, &checker);
        let mut calls = 0;
        while !tally.advance(&checker, 7) {
            assert_eq!(tally.precision(), None, "no figure before the last row");
            calls += 1;
        }
        assert_eq!(calls, EDGE_GRID.div_ceil(7) - 1);
        assert_eq!(tally.precision(), Some(whole));
    }

    #[test]
    fn the_identity_on_the_empty_scene_covers_everything_with_free_edges() {
        let truth = SceneTruth::new(&Mask::EMPTY, None);
        let m = truth.evaluate(&IdentityMap);
        assert_eq!(
            (m.coverage, m.edge_precision, m.target_share),
            (1.0, 1.0, 1.0)
        );
    }

    #[test]
    fn a_wall_across_the_identity_cuts_edges_and_coverage_counts_one_piece() {
        // A wall of cells at y ∈ [0, 0.125], x ∈ [0.5, 2]: link 1 cannot pass θ1 ∈ [0°, ~14°].
        let mut mask = Mask::EMPTY;
        for col in 12..24 {
            mask.set(15, col, true);
        }
        let truth = SceneTruth::new(&mask, None);
        let m = truth.evaluate(&IdentityMap);
        let pieces = truth.cspace.free_components();
        assert!(pieces.len() >= 2, "the wall should split the free space");
        assert!(m.edge_precision < 1.0 && m.edge_precision > 0.5, "{m:?}");
        // The identity hits every grid point: coverage of any piece is 1.
        assert_eq!(m.coverage, 1.0);
        let share = pieces[0].len() as f64 / truth.cspace.free_count() as f64;
        assert!((m.target_share - share).abs() < 1e-12);
        // Counting by hand on a coarse map: a map sending every latent to one free pose has
        // all edges free and covers one point of the piece.
        let q = truth.cspace.grid.point(pieces[0][0]);
        let constant = vec![q; EDGE_GRID * EDGE_GRID];
        assert_eq!(edge_precision_of(&constant, &truth.checker), 1.0);
        let piece = truth.piece.as_ref().expect("free space");
        assert!((coverage(piece, &[q]) - 1.0 / piece.points.len() as f64).abs() < 1e-15);
    }

    #[test]
    fn planning_pairs_are_connected_and_latent_astar_on_the_identity_fails_around_an_obstacle() {
        let scene = Scene::from_json(
            r#"{"version": 1, "obstacles": [{"circle": {"center": [1.4, 0.0], "radius": 0.3}}]}"#,
        )
        .expect("valid scene");
        let mask = scene.mask();
        let truth = SceneTruth::new(&mask, None);
        let ctx = PlanContext::new(&mask, &IdentityMap);
        let piece = truth.piece.as_ref().expect("free space");
        let pairs = PlanningPairs::draw(&ctx, piece, 30, 7);
        assert_eq!(pairs.pairs.len(), 30);
        assert_eq!(pairs, PlanningPairs::draw(&ctx, piece, 30, 7), "seeded");
        let v = pairs.score(&ctx);
        assert_eq!(v.pairs, 30);
        // The identity ignores the obstacle: some straight-ish paths cross it, and the valid
        // ones are never shorter than grid A*'s by more than the 1° grid's discretisation.
        assert!(v.valid_without_repair < 1.0, "{v:?}");
        assert!(v.median_length_ratio > 0.9, "{v:?}");
        let empty = PlanContext::new(&Mask::EMPTY, &IdentityMap);
        let all = SceneTruth::new(&Mask::EMPTY, None);
        let free = PlanningPairs::draw(&empty, all.piece.as_ref().expect("free"), 20, 1);
        assert_eq!(free.score(&empty).valid_without_repair, 1.0);
    }
}
