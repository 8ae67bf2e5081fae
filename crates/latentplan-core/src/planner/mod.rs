//! Path planners: in the latent square (the paper's method) and in joint space (baselines),
//! behind one small object-safe [`Planner`] trait, with exact validation and repair.
//!
//! # How a plan is made
//! [`plan`] checks the endpoints (limits, collision: a typed [`PlanError`]), asks the planner
//! for a candidate path ([`Planner::search`]), and then checks the whole joint path exactly
//! with [`CollisionChecker::first_collision_on_path`] (every straight joint segment,
//! continuously). Only that check sets a [`Plan`]'s validity, so no planner can claim a path
//! valid that collides.
//!
//! # Latent planners
//! The generator `G(z, c)` is applied once per scene to a 128 × 128 grid over `[0, 1]²`
//! ([`LatentGrid`], one batched [`LatentMap::map`] call). Latent A* searches that grid with any
//! edge cost and no collision checks; start and goal are inverted into the latent square
//! ([`invert`]). The joint path is the requested start, the generated configurations along the
//! latent path, and the requested goal, joined by straight joint segments.
//!
//! # Repair
//! When a latent path collides, [`Repair`] (a) replans on the grid with the generated
//! configurations that collide removed, and the colliding edges of each failed path removed,
//! up to [`Repair::max_rounds`] times; then (b) runs a joint-space planner. The [`Plan`] names
//! what produced the path in [`Plan::fallback_used`].
//!
//! # Example
//! ```
//! use latentplan_core::{latent::IdentityMap, planner::{self, PlanContext, Repair}, Joints, Scene};
//! let scene = Scene::empty();
//! let ctx = PlanContext::new(&scene.mask(), &IdentityMap);
//! let astar = planner::by_name("astar").expect("astar should be in the catalogue");
//! let plan = planner::plan(astar.as_ref(), &ctx, Joints::new(-30.0, 40.0), Joints::new(60.0, 120.0), &Repair::none())
//!     .expect("an empty scene should be plannable");
//! assert!(plan.is_valid());
//! assert_eq!(plan.joint_path().first(), Some(&Joints::new(-30.0, 40.0)));
//! assert_eq!(plan.joint_path().last(), Some(&Joints::new(60.0, 120.0)));
//! ```

use std::cell::{Cell, OnceCell};
use std::collections::HashSet;
use std::time::Duration;

use glam::DVec2;
use web_time::Instant;

use crate::collision::CollisionChecker;
use crate::cspace::{CSpace, JointGrid};
use crate::kinematics::{self, Joints};
use crate::latent::LatentMap;
use crate::mask::Mask;

pub mod cost;
pub mod grid_astar;
pub mod invert;
pub mod latent_astar;
pub mod rrt_connect;
pub mod straight;

pub use cost::{Cost, Edge, Node};
pub use grid_astar::GridAStar;
pub use invert::{Inversion, invert};
pub use latent_astar::LatentAStar;
pub use rrt_connect::RrtConnect;
pub use straight::Straight;

/// Why no plan could be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// The start lies outside the joint limits (or is not a number).
    #[error("start ({}°, {}°) is outside the joint limits θ1 ∈ [-90, 90], θ2 ∈ [5, 150]", .0.x, .0.y)]
    StartOutOfLimits(Joints),
    /// The goal lies outside the joint limits (or is not a number).
    #[error("goal ({}°, {}°) is outside the joint limits θ1 ∈ [-90, 90], θ2 ∈ [5, 150]", .0.x, .0.y)]
    GoalOutOfLimits(Joints),
    /// The start configuration touches an obstacle.
    #[error("start ({:.1}°, {:.1}°) is in collision", .0.x, .0.y)]
    StartInCollision(Joints),
    /// The goal configuration touches an obstacle.
    #[error("goal ({:.1}°, {:.1}°) is in collision", .0.x, .0.y)]
    GoalInCollision(Joints),
    /// The planner found no path (a joint-space search exhausted, or every grid node removed).
    #[error("{0}: no path found")]
    NoPath(String),
}

/// Results of this module.
pub type Result<T> = std::result::Result<T, PlanError>;

/// A vertex of a grid planner's path: a latent grid node or one of the two requested endpoints.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum NodeId {
    /// The requested start configuration.
    Start,
    /// The requested goal configuration.
    Goal,
    /// Node `k` of the [`LatentGrid`].
    Grid(usize),
}

/// Latent grid nodes and edges a replanning round must avoid.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Removed {
    nodes: HashSet<usize>,
    edges: HashSet<(NodeId, NodeId)>,
}

impl Removed {
    /// Removes grid node `k`.
    pub fn remove_node(&mut self, k: usize) -> bool {
        self.nodes.insert(k)
    }

    /// Removes the edge between `a` and `b` (both directions).
    pub fn remove_edge(&mut self, a: NodeId, b: NodeId) -> bool {
        self.edges.insert(Self::key(a, b))
    }

    /// Whether grid node `k` is removed.
    pub fn has_node(&self, k: usize) -> bool {
        self.nodes.contains(&k)
    }

    /// Whether the edge between `a` and `b` is removed.
    pub fn has_edge(&self, a: NodeId, b: NodeId) -> bool {
        !self.edges.is_empty() && self.edges.contains(&Self::key(a, b))
    }

    /// Whether nothing is removed.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty() && self.edges.is_empty()
    }

    fn key(a: NodeId, b: NodeId) -> (NodeId, NodeId) {
        let rank = |n: NodeId| match n {
            NodeId::Start => (0, 0),
            NodeId::Grid(k) => (1, k),
            NodeId::Goal => (2, 0),
        };
        if rank(a) <= rank(b) { (a, b) } else { (b, a) }
    }
}

/// What a planner is asked: endpoints in degrees, and what it must avoid when replanning.
#[derive(Debug, Clone, PartialEq)]
pub struct Request {
    /// Start configuration (degrees).
    pub start: Joints,
    /// Goal configuration (degrees).
    pub goal: Joints,
    /// Latent grid nodes and edges to avoid (empty on the first try).
    pub removed: Removed,
}

impl Request {
    /// A first request, nothing removed.
    pub fn new(start: Joints, goal: Joints) -> Self {
        Request {
            start,
            goal,
            removed: Removed::default(),
        }
    }
}

/// A planner's path before validation.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Candidate {
    /// The joint path from the requested start to the requested goal (degrees).
    pub joint_path: Vec<Joints>,
    /// The latent path, one latent per joint vertex (latent planners only).
    pub latent_path: Option<Vec<DVec2>>,
    /// The grid node of each joint vertex (latent grid planners only), for repair.
    pub nodes: Option<Vec<NodeId>>,
    /// Residuals of the start and goal inversions in degrees (latent planners only).
    pub inversion_residual_deg: Option<[f64; 2]>,
}

/// A planner: turns a [`Request`] on a scene into a candidate path.
///
/// Object-safe so that the CLI and the app can switch planners by name ([`by_name`]). Planners
/// never judge their own output: [`plan`] validates it.
pub trait Planner {
    /// The name used on the command line and in results (`astar`, `grid-astar`, …).
    fn name(&self) -> &str;

    /// Searches for a path. Endpoints have already been checked (within limits, free).
    fn search(&self, ctx: &PlanContext<'_>, request: &Request) -> Result<Candidate>;

    /// The latent grid planner that replans with removed nodes in repair step (a); `None` for
    /// joint-space planners.
    fn replanner(&self) -> Option<&dyn Planner> {
        None
    }
}

/// Why a joint path is not valid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Violation {
    /// The path touches an obstacle; the first configuration along it that does.
    Collision(Joints),
    /// A vertex lies outside the joint limits.
    OutOfLimits(Joints),
    /// A vertex is not a finite number.
    NotFinite,
    /// The path is empty or does not run from the requested start to the requested goal.
    WrongEndpoints,
}

/// A validated plan.
///
/// Its validity comes only from [`validate`]'s exact check of the joint path; it has no public
/// constructor.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    planner: String,
    joint_path: Vec<Joints>,
    latent_path: Option<Vec<DVec2>>,
    nodes: Option<Vec<NodeId>>,
    violation: Option<Violation>,
    fallback_used: Option<String>,
    valid_without_repair: bool,
    inversion_residual_deg: Option<[f64; 2]>,
    repair_rounds: usize,
    time: Duration,
}

impl Plan {
    /// The planner that was asked (not the fallback; see [`Plan::fallback_used`]).
    pub fn planner(&self) -> &str {
        &self.planner
    }

    /// Whether the exact check found the whole joint path free and within the limits.
    pub fn is_valid(&self) -> bool {
        self.violation.is_none()
    }

    /// Why the path is invalid, if it is.
    pub fn violation(&self) -> Option<Violation> {
        self.violation
    }

    /// The first configuration along the path that touches an obstacle, if any.
    pub fn first_collision(&self) -> Option<Joints> {
        match self.violation {
            Some(Violation::Collision(q)) => Some(q),
            _ => None,
        }
    }

    /// The joint path in degrees, from the requested start to the requested goal.
    pub fn joint_path(&self) -> &[Joints] {
        &self.joint_path
    }

    /// The latent path (one latent per joint vertex) when a latent planner produced the path.
    pub fn latent_path(&self) -> Option<&[DVec2]> {
        self.latent_path.as_deref()
    }

    /// `None` when the asked planner's own path is returned; otherwise what produced it:
    /// `"<replanner>-replan"` for repair step (a), the joint-space planner's name for step (b).
    pub fn fallback_used(&self) -> Option<&str> {
        self.fallback_used.as_deref()
    }

    /// Whether the asked planner's own first path was valid (no repair needed).
    pub fn valid_without_repair(&self) -> bool {
        self.valid_without_repair
    }

    /// Residuals of the start and goal inversions in degrees (latent planners).
    pub fn inversion_residual_deg(&self) -> Option<[f64; 2]> {
        self.inversion_residual_deg
    }

    /// Replanning rounds spent in repair step (a).
    pub fn repair_rounds(&self) -> usize {
        self.repair_rounds
    }

    /// Wall time of [`plan`], including the scene's grids when this call computed them.
    pub fn time(&self) -> Duration {
        self.time
    }

    /// Length of the joint path in degrees (sum of the segments' Euclidean lengths).
    pub fn length_joint_deg(&self) -> f64 {
        joint_length(&self.joint_path)
    }

    /// Length of the tip's path in workspace units.
    pub fn length_tip(&self) -> f64 {
        tip_length(&self.joint_path)
    }
}

/// Length of a joint path in degrees.
pub fn joint_length(path: &[Joints]) -> f64 {
    path.windows(2).map(|w| (w[1] - w[0]).length()).sum()
}

/// Length of the tip's path in workspace units along a joint path (straight joint segments,
/// each subdivided at 0.25° so that the arcs are measured, not their chords).
pub fn tip_length(path: &[Joints]) -> f64 {
    let mut total = 0.0;
    for w in path.windows(2) {
        let n = ((w[1] - w[0]).abs().max_element() / 0.25).ceil().max(1.0) as usize;
        let mut prev = kinematics::forward(w[0]).tip;
        for i in 1..=n {
            let tip = kinematics::forward(w[0].lerp(w[1], i as f64 / n as f64)).tip;
            total += (tip - prev).length();
            prev = tip;
        }
    }
    total
}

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
}

/// One scene prepared for planning: the exact checker, the latent map, and grids computed on
/// first use (the generated latent grid, per-node clearance and collision, the 1° C-space).
pub struct PlanContext<'m> {
    checker: CollisionChecker,
    map: &'m dyn LatentMap,
    grid_size: usize,
    latent: OnceCell<LatentGrid>,
    clearance: OnceCell<Vec<Cell<f64>>>,
    node_collides: OnceCell<Vec<bool>>,
    cspace: OnceCell<CSpace>,
}

impl std::fmt::Debug for PlanContext<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PlanContext")
            .field("mask", &self.checker.mask().count())
            .field("grid_size", &self.grid_size)
            .field("latent_ready", &self.latent.get().is_some())
            .field("cspace_ready", &self.cspace.get().is_some())
            .finish_non_exhaustive()
    }
}

impl<'m> PlanContext<'m> {
    /// A scene given by its mask and the generator conditioned on it (or any [`LatentMap`]).
    pub fn new(mask: &Mask, map: &'m dyn LatentMap) -> Self {
        PlanContext {
            checker: CollisionChecker::new(mask),
            map,
            grid_size: LatentGrid::PAPER_SIZE,
            latent: OnceCell::new(),
            clearance: OnceCell::new(),
            node_collides: OnceCell::new(),
            cspace: OnceCell::new(),
        }
    }

    /// Uses an `n × n` latent grid instead of the paper's 128 × 128 (`n ≥ 2`).
    pub fn with_grid_size(mut self, n: usize) -> Self {
        self.grid_size = n.max(2);
        self.latent = OnceCell::new();
        self.clearance = OnceCell::new();
        self.node_collides = OnceCell::new();
        self
    }

    /// The exact collision checker of the scene.
    pub fn checker(&self) -> &CollisionChecker {
        &self.checker
    }

    /// The latent map (the generator conditioned on this scene).
    pub fn map(&self) -> &'m dyn LatentMap {
        self.map
    }

    /// The generated latent grid (one batched generator call on first use).
    pub fn latent_grid(&self) -> &LatentGrid {
        self.latent
            .get_or_init(|| LatentGrid::generate(self.map, self.grid_size))
    }

    /// Clearance of node `k`'s generated configuration (computed per node on first use).
    pub fn node_clearance(&self, k: usize) -> f64 {
        let cells = self
            .clearance
            .get_or_init(|| vec![Cell::new(f64::NAN); self.latent_grid().len()]);
        let c = cells[k].get();
        if !c.is_nan() {
            return c;
        }
        let c = self.checker.clearance(self.latent_grid().theta(k));
        cells[k].set(c);
        c
    }

    /// Whether each node's generated configuration collides (all nodes checked on first use;
    /// only repair needs this).
    pub fn node_collides(&self) -> &[bool] {
        self.node_collides.get_or_init(|| {
            self.latent_grid()
                .thetas()
                .iter()
                .map(|q| !q.is_finite() || self.checker.collides(*q))
                .collect()
        })
    }

    /// The true C-space on the 1° evaluation grid (computed on first use).
    pub fn cspace(&self) -> &CSpace {
        self.cspace
            .get_or_init(|| CSpace::compute_with(&self.checker, JointGrid::EVALUATION))
    }
}

/// Checks the endpoints as every planner needs them: inside the limits and free.
pub fn check_endpoints(checker: &CollisionChecker, start: Joints, goal: Joints) -> Result<()> {
    if !kinematics::within_limits(start) {
        return Err(PlanError::StartOutOfLimits(start));
    }
    if !kinematics::within_limits(goal) {
        return Err(PlanError::GoalOutOfLimits(goal));
    }
    if checker.collides(start) {
        return Err(PlanError::StartInCollision(start));
    }
    if checker.collides(goal) {
        return Err(PlanError::GoalInCollision(goal));
    }
    Ok(())
}

/// Checks a candidate exactly and makes it a [`Plan`]: valid only if its vertices are finite and
/// within the limits, it runs from `request.start` to `request.goal`, and
/// [`CollisionChecker::first_collision_on_path`] finds no collision.
pub fn validate(
    planner: &str,
    ctx: &PlanContext<'_>,
    request: &Request,
    candidate: Candidate,
) -> Plan {
    let path = &candidate.joint_path;
    let violation = if path.iter().any(|q| !q.is_finite()) {
        Some(Violation::NotFinite)
    } else if let Some(q) = path.iter().find(|q| !kinematics::within_limits(**q)) {
        Some(Violation::OutOfLimits(*q))
    } else if path.first() != Some(&request.start) || path.last() != Some(&request.goal) {
        Some(Violation::WrongEndpoints)
    } else {
        ctx.checker()
            .first_collision_on_path(path)
            .map(Violation::Collision)
    };
    Plan {
        planner: planner.to_owned(),
        valid_without_repair: violation.is_none(),
        joint_path: candidate.joint_path,
        latent_path: candidate.latent_path,
        nodes: candidate.nodes,
        violation,
        fallback_used: None,
        inversion_residual_deg: candidate.inversion_residual_deg,
        repair_rounds: 0,
        time: Duration::ZERO,
    }
}

/// How to repair an invalid latent path.
pub struct Repair {
    /// Step (a): replan on the latent grid with colliding nodes and edges removed.
    pub replan: bool,
    /// Most replanning rounds in step (a).
    pub max_rounds: usize,
    /// Step (b): the joint-space planner to run when step (a) fails; `None` to skip it.
    pub fallback: Option<Box<dyn Planner>>,
}

impl std::fmt::Debug for Repair {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Repair")
            .field("replan", &self.replan)
            .field("max_rounds", &self.max_rounds)
            .field(
                "fallback",
                &self.fallback.as_ref().map(|p| p.name().to_owned()),
            )
            .finish()
    }
}

impl Default for Repair {
    /// Replanning (up to 32 rounds), then [`GridAStar`].
    fn default() -> Self {
        Repair {
            replan: true,
            max_rounds: 32,
            fallback: Some(Box::new(GridAStar::default())),
        }
    }
}

impl Repair {
    /// No repair: an invalid path is returned as it is.
    pub fn none() -> Self {
        Repair {
            replan: false,
            max_rounds: 0,
            fallback: None,
        }
    }
}

/// Plans from `start` to `goal`: checks the endpoints, searches, validates exactly, and repairs
/// an invalid latent path as `repair` says.
///
/// # Errors
/// [`PlanError::StartOutOfLimits`], [`PlanError::GoalOutOfLimits`],
/// [`PlanError::StartInCollision`], [`PlanError::GoalInCollision`], or the planner's own error
/// (a joint-space planner's [`PlanError::NoPath`]).
pub fn plan(
    planner: &dyn Planner,
    ctx: &PlanContext<'_>,
    start: Joints,
    goal: Joints,
    repair: &Repair,
) -> Result<Plan> {
    let t0 = Instant::now();
    check_endpoints(ctx.checker(), start, goal)?;
    let request = Request::new(start, goal);
    let candidate = planner.search(ctx, &request)?;
    let mut plan = validate(planner.name(), ctx, &request, candidate);
    if !plan.is_valid() && plan.latent_path.is_some() {
        plan = self::repair(planner, ctx, &request, plan, repair);
    }
    plan.time = t0.elapsed();
    Ok(plan)
}

/// Repair steps (a) and (b) for `original`, the invalid plan of `planner` for `request` (as
/// [`plan`] runs them after its own search and validation); returns `original` when neither
/// finds a valid path.
pub fn repair(
    planner: &dyn Planner,
    ctx: &PlanContext<'_>,
    request: &Request,
    original: Plan,
    repair: &Repair,
) -> Plan {
    let mut rounds = 0;
    if let (true, Some(replanner)) = (repair.replan, planner.replanner()) {
        let mut req = request.clone();
        for (k, _) in ctx.node_collides().iter().enumerate().filter(|(_, c)| **c) {
            req.removed.remove_node(k);
        }
        remove_colliding_edges(ctx, &original, &mut req.removed);
        while rounds < repair.max_rounds {
            rounds += 1;
            let Ok(candidate) = replanner.search(ctx, &req) else {
                break;
            };
            let mut p = validate(planner.name(), ctx, request, candidate);
            if p.is_valid() {
                p.fallback_used = Some(format!("{}-replan", replanner.name()));
                p.valid_without_repair = false;
                p.repair_rounds = rounds;
                return p;
            }
            if !remove_colliding_edges(ctx, &p, &mut req.removed) {
                break;
            }
        }
    }
    if let Some(fallback) = &repair.fallback
        && let Ok(candidate) = fallback.search(ctx, request)
    {
        let mut p = validate(planner.name(), ctx, request, candidate);
        if p.is_valid() {
            p.fallback_used = Some(fallback.name().to_owned());
            p.valid_without_repair = false;
            p.repair_rounds = rounds;
            return p;
        }
    }
    Plan {
        repair_rounds: rounds,
        ..original
    }
}

/// Removes the grid edges (or endpoint connections) of `plan` whose joint segment collides;
/// returns whether anything new was removed.
fn remove_colliding_edges(ctx: &PlanContext<'_>, plan: &Plan, removed: &mut Removed) -> bool {
    let Some(nodes) = &plan.nodes else {
        return false;
    };
    let mut changed = false;
    for (w, ids) in plan.joint_path.windows(2).zip(nodes.windows(2)) {
        if ctx
            .checker()
            .first_collision_on_segment(w[0], w[1])
            .is_some()
        {
            changed |= removed.remove_edge(ids[0], ids[1]);
            for id in ids {
                if let NodeId::Grid(k) = *id
                    && ctx.checker().collides(ctx.latent_grid().theta(k))
                {
                    changed |= removed.remove_node(k);
                }
            }
        }
    }
    changed
}

/// The planners of the catalogue: `(name, what it does)`.
pub const CATALOGUE: &[(&str, &str)] = &[
    (
        "straight",
        "straight line in the latent square between the inverted start and goal",
    ),
    (
        "astar",
        "A* on the 128×128 latent grid, joint-space distance (the paper's)",
    ),
    ("astar-tip", "A* on the latent grid, shortest tip (xy) path"),
    (
        "astar-smooth",
        "A* on the latent grid, joint distance plus a joint-acceleration penalty",
    ),
    (
        "astar-clearance",
        "A* on the latent grid, joint distance weighted against low clearance",
    ),
    (
        "grid-astar",
        "baseline: A* on the 1° joint grid of the true C-space, edges checked",
    ),
    (
        "rrt-connect",
        "baseline: RRT-Connect in joint space (seeded), edges checked, shortcut",
    ),
];

/// A planner of the catalogue by name, with default settings (RRT-Connect seeded with 0).
pub fn by_name(name: &str) -> Option<Box<dyn Planner>> {
    Some(match name {
        "straight" => Box::new(Straight::default()),
        "astar" => Box::new(LatentAStar::new(Cost::joint())),
        "astar-tip" => Box::new(LatentAStar::new(Cost::tip())),
        "astar-smooth" => Box::new(LatentAStar::new(Cost::smooth(cost::SMOOTH_WEIGHT))),
        "astar-clearance" => Box::new(LatentAStar::new(Cost::clearance(cost::CLEARANCE_WEIGHT))),
        "grid-astar" => Box::new(GridAStar::default()),
        "rrt-connect" => Box::new(RrtConnect::default()),
        _ => return None,
    })
}

/// The catalogue's names.
pub fn names() -> impl Iterator<Item = &'static str> {
    CATALOGUE.iter().map(|(n, _)| *n)
}

#[cfg(test)]
mod tests;
