//! Adapting the generator to the scene in front of the user: fine-tune a copy of `G`, with its
//! condition folded in ([`SceneGenerator`]), against that scene's exact C-space.
//!
//! The shipped `G` was trained on the paper's scene distribution. On other scenes (many small
//! obstacles, walls, shapes next to the base) its map leaks into obstacles or collapses onto a
//! strip of the free space. One scene offers what training could not: its exact 1° C-space,
//! computed in milliseconds. [`Refiner`] uses it directly, without a discriminator.
//!
//! # The objective
//! Every step draws `batch` latents `z` (jittered strata over `[0, 1]²`), one 8-neighbour `z'`
//! of each at the A* grid's spacing (1/128), and as many exact samples of the *target piece*
//! ([`CSpace::target_piece`]); `G` maps `z` and `z'` in one pass. In degrees:
//! - **cover** — sliced Wasserstein distance between `G(z)` and the target samples
//!   (`projections` random directions; sorting does the matching): the map spreads over the
//!   whole target piece, uniformly, instead of a strip of it;
//! - **pose** — `relu(m − s(θ))²` for `θ = G(z), G(z')`, where `s` is the signed distance to
//!   the target's boundary ([`JointField::signed_distance`]) and `m` the margin: generated
//!   poses stay `m` degrees inside the target (so off obstacles and off the other pieces);
//! - **edge** — the same penalty at the points ¼, ½, ¾ along the joint segment from `G(z)` to
//!   `G(z')`: a latent path is only as valid as its edges, and a segment between two free poses
//!   can still cross a thin C-space obstacle;
//! - **stretch** — `relu(r − k)²` for the stretch `r = |G(z') − G(z)| / |z' − z|` (degrees per
//!   degree of the identity map) beyond `k`: long latent edges are where paths jump.
//!
//! The losses are computed here in plain Rust; their gradient with respect to the generated
//! configurations goes back through burn's autodiff as `Σ θ · ∂L/∂θ`, the same device the
//! training's clearance loss uses.
//!
//! # Start
//! [`Start::Shipped`] starts from `G`'s own map, [`Start::Identity`] from `θ = z` with `G`'s
//! hidden features ([`SceneGenerator::identity_like`]), and [`Start::Auto`] from whichever of
//! the two scores lower on the objective at step 0 (a collapsed map is a worse start than the
//! identity).
//!
//! Everything is a pure function of the seed; the work can be done in chunks of any size
//! ([`Refiner::run`]), so that the app can spend a few milliseconds a frame on it.

use std::time::Duration;

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::{Device, Tensor, TensorData};
use glam::DVec2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use web_time::Instant;

use crate::collision::CollisionChecker;
use crate::cspace::{CSpace, JointGrid, TargetPiece};
use crate::field::{DEG_PER_UNIT, JointField};
use crate::kinematics::{self, Joints};
use crate::latent::{self, LatentMap};
use crate::metrics;
use crate::metrics::map::EdgeTally;
use crate::model::{self, SceneGenerator, SceneNet};

/// Refinement steps of the default budget (the app's, and the CLI's `--refine`).
pub const DEFAULT_STEPS: usize = 300;

/// Where the signed distance stops growing (degrees).
const FIELD_CAP_DEG: f32 = 30.0;

/// Where refinement starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Start {
    /// `G`'s own map of the scene.
    Shipped,
    /// The identity map with `G`'s hidden features.
    Identity,
    /// Whichever of the two scores lower on the objective at step 0.
    #[default]
    Auto,
}

/// The objective's weights and the optimiser's settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RefineConfig {
    /// Latents per step.
    pub batch: usize,
    /// Adam learning rate.
    pub lr: f64,
    /// The planned budget in steps: the learning rate falls linearly over its second half to
    /// `lr_floor` times `lr` and stays there, so that the map settles instead of jittering.
    pub steps: usize,
    /// The learning rate's share left at the end of the budget.
    pub lr_floor: f64,
    /// Margin of the pose and edge penalties (degrees inside the target).
    pub margin_deg: f64,
    /// Random directions of the sliced Wasserstein distance.
    pub projections: usize,
    /// Weight of the cover term.
    pub lambda_cover: f64,
    /// Weight of the pose term.
    pub lambda_pose: f64,
    /// Weight of the edge term.
    pub lambda_edge: f64,
    /// Weight of the stretch term.
    pub lambda_stretch: f64,
    /// Stretch beyond which the stretch term starts (1: the identity map's).
    pub max_stretch: f64,
    /// Where to start.
    pub start: Start,
    /// Seed of every draw.
    pub seed: u64,
}

impl Default for RefineConfig {
    fn default() -> Self {
        RefineConfig {
            batch: 1024,
            lr: 1e-2,
            steps: DEFAULT_STEPS,
            lr_floor: 0.1,
            margin_deg: 1.0,
            projections: 32,
            lambda_cover: 1.0,
            lambda_pose: 1.0,
            lambda_edge: 1.0,
            lambda_stretch: 0.1,
            max_stretch: 3.0,
            start: Start::Auto,
            seed: 0,
        }
    }
}

impl RefineConfig {
    /// The learning rate's factor at step `step` (see [`RefineConfig::steps`]).
    ///
    /// # Example
    /// ```
    /// use latentplan_core::refine::RefineConfig;
    /// let c = RefineConfig { steps: 100, lr_floor: 0.1, ..RefineConfig::default() };
    /// assert_eq!(c.lr_factor(0), 1.0);
    /// assert_eq!(c.lr_factor(50), 1.0);
    /// assert!((c.lr_factor(75) - 0.55).abs() < 1e-12);
    /// assert!((c.lr_factor(100) - 0.1).abs() < 1e-12);
    /// assert_eq!(c.lr_factor(100), c.lr_factor(1000));
    /// ```
    pub fn lr_factor(&self, step: usize) -> f64 {
        let t = step as f64 / self.steps.max(1) as f64;
        if t <= 0.5 {
            1.0
        } else {
            1.0 - (1.0 - self.lr_floor) * ((t - 0.5) / 0.5).min(1.0)
        }
    }
}

/// Why a scene cannot be refined for.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RefineError {
    /// No configuration of the scene is free: there is nothing to map onto.
    #[error("the scene has no collision-free configuration to map onto")]
    NoFreeSpace,
}

/// The scene's target: its piece, the piece's signed distance field.
#[derive(Debug, Clone)]
pub struct Target {
    /// The free piece the map should cover.
    pub piece: TargetPiece,
    field: JointField,
}

impl Target {
    /// The target of a map on the scene whose 1° C-space is `truth`, for `query` (start and
    /// goal) if given.
    ///
    /// # Errors
    /// [`RefineError::NoFreeSpace`] when `truth` has no free point.
    pub fn new(truth: &CSpace, query: Option<(Joints, Joints)>) -> Result<Target, RefineError> {
        let piece = truth.target_piece(query).ok_or(RefineError::NoFreeSpace)?;
        Ok(Target::from_piece(piece))
    }

    /// The target of an already chosen piece of the 1° evaluation grid
    /// ([`CSpace::target_piece`]).
    pub fn from_piece(piece: TargetPiece) -> Target {
        let field =
            JointField::signed_distance(&piece.as_cspace(JointGrid::EVALUATION), FIELD_CAP_DEG);
        Target { piece, field }
    }

    /// A uniform sample of the piece (normalised joints): a grid point of it, jittered within
    /// its 1° cell.
    fn sample(&self, rng: &mut ChaCha8Rng) -> DVec2 {
        let k = self.piece.points[rng.random_range(0..self.piece.points.len())];
        let q = JointGrid::EVALUATION.point(k)
            + DVec2::new(rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5));
        kinematics::normalize(kinematics::clamp_to_limits(q))
    }
}

/// One step's objective, each term as weighted into the total.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct RefineStats {
    /// Steps done after this one.
    pub step: usize,
    /// The weighted sum.
    pub total: f64,
    /// Sliced Wasserstein distance to the target (degrees², unweighted).
    pub cover: f64,
    /// Mean squared pose penetration (degrees², unweighted).
    pub pose: f64,
    /// Mean squared edge penetration (degrees², unweighted).
    pub edge: f64,
    /// Mean squared excess stretch (unweighted).
    pub stretch: f64,
}

/// One step's draws: latents, their neighbours, target samples, projection directions.
struct Draw {
    z: Vec<DVec2>,
    z_next: Vec<DVec2>,
    target: Vec<DVec2>,
    directions: Vec<DVec2>,
}

impl Draw {
    fn new(batch: usize, projections: usize, target: &Target, rng: &mut ChaCha8Rng) -> Draw {
        let m = (batch as f64).sqrt().ceil() as usize;
        let h = 1.0 / crate::planner::LatentGrid::PAPER_SIZE as f64;
        let mut z = Vec::with_capacity(batch);
        let mut z_next = Vec::with_capacity(batch);
        for s in 0..batch {
            let (i, j) = ((s / m) % m, s % m);
            let p = DVec2::new(
                (i as f64 + rng.random::<f64>()) / m as f64,
                (j as f64 + rng.random::<f64>()) / m as f64,
            );
            let d = NEIGHBOURS[rng.random_range(0..NEIGHBOURS.len())] * h;
            let mut q = p + d;
            if !(0.0..=1.0).contains(&q.x) || !(0.0..=1.0).contains(&q.y) {
                q = p - d;
            }
            z.push(p);
            z_next.push(q);
        }
        let target = (0..batch).map(|_| target.sample(rng)).collect();
        let directions = (0..projections)
            .map(|_| DVec2::from_angle(rng.random_range(0.0..std::f64::consts::TAU)))
            .collect();
        Draw {
            z,
            z_next,
            target,
            directions,
        }
    }

    fn input(&self, device: &Device) -> Tensor<2> {
        let flat: Vec<f32> = self
            .z
            .iter()
            .chain(&self.z_next)
            .flat_map(|p| [p.x as f32, p.y as f32])
            .collect();
        Tensor::from_data(TensorData::new(flat, [2 * self.z.len(), 2]), device)
    }
}

const NEIGHBOURS: [DVec2; 8] = [
    DVec2::new(1.0, 0.0),
    DVec2::new(-1.0, 0.0),
    DVec2::new(0.0, 1.0),
    DVec2::new(0.0, -1.0),
    DVec2::new(1.0, 1.0),
    DVec2::new(-1.0, -1.0),
    DVec2::new(1.0, -1.0),
    DVec2::new(-1.0, 1.0),
];

/// The objective at generated configurations `out` (normalised; `G(z)` then `G(z')`), and its
/// gradient with respect to each of them.
fn objective(
    c: &RefineConfig,
    target: &Target,
    draw: &Draw,
    out: &[DVec2],
) -> (RefineStats, Vec<DVec2>) {
    let n = draw.z.len();
    let (p, p_next) = out.split_at(n);
    let mut grad = vec![DVec2::ZERO; 2 * n];
    let deg = |q: DVec2| q * DEG_PER_UNIT;

    // Cover: sliced Wasserstein between G(z) and the target samples, in degrees.
    let mut cover = 0.0;
    let mut order: Vec<usize> = (0..n).collect();
    let mut b: Vec<f64> = Vec::with_capacity(n);
    for &d in &draw.directions {
        let a: Vec<f64> = p.iter().map(|q| deg(*q).dot(d)).collect();
        b.clear();
        b.extend(draw.target.iter().map(|q| deg(*q).dot(d)));
        b.sort_by(f64::total_cmp);
        order.sort_by(|&x, &y| a[x].total_cmp(&a[y]));
        for (rank, &i) in order.iter().enumerate() {
            let r = a[i] - b[rank];
            cover += r * r;
            grad[i] +=
                c.lambda_cover * 2.0 * r * d * DEG_PER_UNIT / (n * draw.directions.len()) as f64;
        }
    }
    cover /= (n * draw.directions.len().max(1)) as f64;

    // Pose and edge: penetration past the margin, read from the signed distance.
    let m = c.margin_deg;
    let penetration = |q: DVec2| {
        let (s, g) = target.field.sample(q);
        let pen = (m - s).max(0.0);
        (pen * pen, -2.0 * pen * g)
    };
    let mut pose = 0.0;
    for (k, q) in out.iter().enumerate() {
        let (v, g) = penetration(*q);
        pose += v;
        grad[k] += c.lambda_pose * g / (2 * n) as f64;
    }
    pose /= (2 * n) as f64;
    let mut edge = 0.0;
    let mut stretch = 0.0;
    let h_deg = |i: usize| deg(draw.z_next[i] - draw.z[i]).length();
    for i in 0..n {
        for t in [0.25, 0.5, 0.75] {
            let (v, g) = penetration(p[i].lerp(p_next[i], t));
            edge += v;
            grad[i] += c.lambda_edge * (1.0 - t) * g / (3 * n) as f64;
            grad[n + i] += c.lambda_edge * t * g / (3 * n) as f64;
        }
        let e = deg(p_next[i] - p[i]);
        let len = e.length();
        let r = len / h_deg(i);
        if r > c.max_stretch && len > 0.0 {
            let x = r - c.max_stretch;
            stretch += x * x;
            // d(x²)/d p_next = 2x · e / (len · h), back to normalised units.
            let g = 2.0 * x * e / (len * h_deg(i)) * DEG_PER_UNIT * c.lambda_stretch / n as f64;
            grad[n + i] += g;
            grad[i] -= g;
        }
    }
    edge /= (3 * n) as f64;
    stretch /= n as f64;
    let stats = RefineStats {
        step: 0,
        total: c.lambda_cover * cover
            + c.lambda_pose * pose
            + c.lambda_edge * edge
            + c.lambda_stretch * stretch,
        cover,
        pose,
        edge,
        stretch,
    };
    (stats, grad)
}

fn to_points(t: Tensor<2>) -> Vec<DVec2> {
    let values = t.into_data().try_to_vec::<f32>().unwrap_or_default();
    values
        .chunks_exact(2)
        .map(|v| DVec2::new(f64::from(v[0]), f64::from(v[1])))
        .collect()
}

/// Fine-tunes one scene's generator; see the module docs.
pub struct Refiner {
    net: SceneNet,
    optim: ModuleOptimizer,
    config: RefineConfig,
    target: Target,
    rng: ChaCha8Rng,
    device: Device,
    steps: usize,
    started_from: Start,
    last: Option<RefineStats>,
    elapsed: Duration,
}

impl std::fmt::Debug for Refiner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Refiner")
            .field("steps", &self.steps)
            .field("started_from", &self.started_from)
            .field("last", &self.last)
            .finish_non_exhaustive()
    }
}

impl Refiner {
    /// Prepares the refinement of `map` (a generator folded on the scene whose 1° C-space is
    /// `truth`) toward `target`.
    pub fn new(map: &SceneGenerator, target: Target, config: RefineConfig) -> Refiner {
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
        let (start, started_from) = match config.start {
            Start::Shipped => (map.clone(), Start::Shipped),
            Start::Identity => (map.identity_like(), Start::Identity),
            Start::Auto => {
                let draw = Draw::new(config.batch, config.projections, &target, &mut rng);
                let identity = map.identity_like();
                let score = |g: &SceneGenerator| {
                    let out = to_points(g.forward(draw.input(&model::device())));
                    objective(&config, &target, &draw, &out).0.total
                };
                if score(&identity) < score(map) {
                    (identity, Start::Identity)
                } else {
                    (map.clone(), Start::Shipped)
                }
            }
        };
        let device = model::device().autodiff();
        Refiner {
            net: start.net().clone().fork(&device).train(),
            optim: AdamConfig::new().with_epsilon(1e-8).init(),
            target,
            rng,
            device,
            steps: 0,
            started_from,
            last: None,
            elapsed: Duration::ZERO,
            config,
        }
    }

    /// Steps done so far.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Where the refinement started ([`Start::Shipped`] or [`Start::Identity`]).
    pub fn started_from(&self) -> Start {
        self.started_from
    }

    /// The last step's objective.
    pub fn last(&self) -> Option<RefineStats> {
        self.last
    }

    /// The target it refines toward.
    pub fn target(&self) -> &Target {
        &self.target
    }

    /// Time spent in steps so far.
    pub fn elapsed(&self) -> Duration {
        self.elapsed
    }

    /// One optimiser step.
    pub fn step(&mut self) -> RefineStats {
        let t0 = Instant::now();
        let c = &self.config;
        let draw = Draw::new(c.batch, c.projections, &self.target, &mut self.rng);
        let out = self.net.forward(draw.input(&self.device)); // [2n, 2]
        let values = to_points(out.clone().detach());
        let (mut stats, grad) = objective(c, &self.target, &draw, &values);
        let flat: Vec<f32> = grad.iter().flat_map(|g| [g.x as f32, g.y as f32]).collect();
        let grad = Tensor::<2>::from_data(TensorData::new(flat, [grad.len(), 2]), &self.device);
        let surrogate = out.mul(grad).sum();
        let grads = GradientsParams::from_grads(surrogate.backward(), &self.net);
        self.net = self
            .optim
            .step(c.lr * c.lr_factor(self.steps), self.net.clone(), grads);
        self.steps += 1;
        stats.step = self.steps;
        self.last = Some(stats);
        self.elapsed += t0.elapsed();
        stats
    }

    /// Up to `steps` more steps, stopping early once `budget` has passed (`None`: no time
    /// limit); returns how many were done.
    pub fn run(&mut self, steps: usize, budget: Option<Duration>) -> usize {
        let t0 = Instant::now();
        let mut done = 0;
        while done < steps && budget.is_none_or(|b| t0.elapsed() < b) {
            self.step();
            done += 1;
        }
        done
    }

    /// The refined map so far, for inference.
    pub fn map(&self) -> SceneGenerator {
        SceneGenerator::from_net(&self.net)
    }
}

/// A map's exact figures on its target ([`Choice::between`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MapScore {
    /// Edge precision on the 128 × 128 latent grid.
    pub edge_precision: f64,
    /// Coverage of the target piece.
    pub coverage: f64,
}

/// The shipped map's coverage from which it is good enough to keep when its edges are more
/// often free than the adapted map's (the coverage goal of issue 15's "must").
pub const KEEP_SHIPPED_COVERAGE: f64 = 0.7;

/// Which map to use after adaptation, by the exact check: the shipped map is kept when it
/// already covers [`KEEP_SHIPPED_COVERAGE`] of the target piece and more of its latent edges
/// are free than the adapted map's. Adaptation pulls the map over the whole piece, up to its
/// boundary; where the shipped map already holds (the paper's scenes), that costs validity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Choice {
    /// The shipped map's figures.
    pub shipped: MapScore,
    /// The adapted map's figures.
    pub adapted: MapScore,
}

impl Choice {
    /// Scores both maps of the scene of `checker` against `target`.
    pub fn between(
        shipped: &dyn LatentMap,
        adapted: &dyn LatentMap,
        checker: &CollisionChecker,
        target: &Target,
    ) -> Choice {
        Choosing::new(shipped, adapted, checker, target)
            .advance(checker, Duration::MAX)
            .expect("an unbounded budget scores both maps")
    }

    /// Whether the adapted map is the one to use.
    pub fn keeps_adapted(&self) -> bool {
        !(self.shipped.coverage >= KEEP_SHIPPED_COVERAGE
            && self.shipped.edge_precision > self.adapted.edge_precision)
    }
}

/// The scoring behind [`Choice::between`], spread over calls of a time budget each, so that
/// an interactive caller never stalls a frame on the 2 × 64,770 exact segment checks; the same
/// choice in the end.
#[derive(Debug, Clone)]
pub struct Choosing {
    shipped: (EdgeTally, f64),
    adapted: (EdgeTally, f64),
}

impl Choosing {
    /// Starts scoring both maps (maps their latents, checks no edge yet).
    pub fn new(
        shipped: &dyn LatentMap,
        adapted: &dyn LatentMap,
        checker: &CollisionChecker,
        target: &Target,
    ) -> Choosing {
        let grid = JointGrid::EVALUATION;
        let z = latent::cell_centres(grid.n1, grid.n2);
        let start = |map: &dyn LatentMap| {
            (
                EdgeTally::of_map(map, checker),
                metrics::map::coverage(&target.piece, &map.map(&z)),
            )
        };
        Choosing {
            shipped: start(shipped),
            adapted: start(adapted),
        }
    }

    /// Checks edges, a latent row at a time, until `budget` is spent (at least one row);
    /// returns the choice once both maps are scored.
    pub fn advance(&mut self, checker: &CollisionChecker, budget: Duration) -> Option<Choice> {
        let t0 = Instant::now();
        loop {
            let tally = if self.shipped.0.is_done() {
                &mut self.adapted.0
            } else {
                &mut self.shipped.0
            };
            let done = tally.advance(checker, 1) && self.adapted.0.is_done();
            if done {
                break;
            }
            if t0.elapsed() >= budget {
                return None;
            }
        }
        let score = |(tally, coverage): &(EdgeTally, f64)| MapScore {
            edge_precision: tally.precision().unwrap_or(0.0),
            coverage: *coverage,
        };
        Some(Choice {
            shipped: score(&self.shipped),
            adapted: score(&self.adapted),
        })
    }
}

#[cfg(test)]
mod tests;
