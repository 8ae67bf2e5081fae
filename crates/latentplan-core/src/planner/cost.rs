//! Edge costs for latent A*: the paper's joint-space distance, the criteria it motivates
//! (shortest tip path, smoothness, clearance), and any closure a library user passes.
//!
//! A [`Cost`] prices one step of the latent grid from the generated configurations (and,
//! for criteria that need it, the step before). The search never calls the generator and
//! never checks collisions; only [`Cost::clearance`] asks the scene for distances.
//! Costs are `f64` here and become scaled integers ([`to_units`]) for the `Ord` that
//! `pathfinding` needs; a negative or non-finite cost makes the step impassable.

use glam::DVec2;

use super::PlanContext;
use crate::kinematics::{self, Joints};

/// Cost units per unit of [`Cost`] (`1e6`: micro-degrees for joint distance).
pub const SCALE: f64 = 1e6;
/// Default weight of the joint-acceleration penalty of [`Cost::smooth`] (per degree).
pub const SMOOTH_WEIGHT: f64 = 0.5;
/// Default weight of [`Cost::clearance`] (workspace units).
pub const CLEARANCE_WEIGHT: f64 = 0.1;
/// Clearances below this count as this (workspace units) in [`Cost::clearance`].
pub const MIN_CLEARANCE: f64 = 1e-3;

/// A node of the latent grid as a cost sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Node {
    /// Index in the [`super::LatentGrid`].
    pub index: usize,
    /// Its latent.
    pub z: DVec2,
    /// Its generated configuration (degrees).
    pub theta: Joints,
}

/// One step of a latent path: `from → to`, with the node before `from` when there is one.
#[derive(Debug, Clone, Copy)]
pub struct Edge<'a> {
    /// The node before `from` (`None` on the first step or for costs without
    /// [`Cost::with_previous`]).
    pub prev: Option<Node>,
    /// Where the step starts.
    pub from: Node,
    /// Where the step ends.
    pub to: Node,
    ctx: &'a PlanContext<'a>,
}

impl<'a> Edge<'a> {
    /// A step on the grid of `ctx`.
    pub fn new(ctx: &'a PlanContext<'a>, prev: Option<Node>, from: Node, to: Node) -> Self {
        Edge {
            prev,
            from,
            to,
            ctx,
        }
    }

    /// The joint-space displacement of the step (degrees).
    pub fn delta(&self) -> Joints {
        self.to.theta - self.from.theta
    }

    /// Clearance of a node's generated configuration (workspace units, ∞ on an empty scene).
    pub fn clearance(&self, node: &Node) -> f64 {
        self.ctx.node_clearance(node.index)
    }

    /// The scene.
    pub fn context(&self) -> &'a PlanContext<'a> {
        self.ctx
    }
}

type EdgeFn = dyn Fn(&Edge<'_>) -> f64 + Send + Sync;
type HeuristicFn = dyn Fn(Joints, Joints) -> f64 + Send + Sync;

/// A criterion for latent A*: an edge cost, an admissible heuristic, and whether the cost
/// reads the previous step.
pub struct Cost {
    name: String,
    edge: Box<EdgeFn>,
    heuristic: Box<HeuristicFn>,
    uses_previous: bool,
}

impl std::fmt::Debug for Cost {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Cost")
            .field("name", &self.name)
            .field("uses_previous", &self.uses_previous)
            .finish()
    }
}

fn joint_distance(a: Joints, b: Joints) -> f64 {
    (b - a).length()
}

impl Cost {
    /// The paper's: joint-space distance of the generated configurations, Euclidean heuristic.
    pub fn joint() -> Cost {
        Cost::custom("joint", |e| e.delta().length()).with_heuristic(joint_distance)
    }

    /// Shortest tip (xy) path: the tip's chord per step, straight-line tip heuristic.
    pub fn tip() -> Cost {
        let tip = |q: Joints| kinematics::forward(q).tip;
        Cost::custom("tip", move |e| {
            (tip(e.to.theta) - tip(e.from.theta)).length()
        })
        .with_heuristic(move |a, b| (tip(b) - tip(a)).length())
    }

    /// Smoothness (minimum joint acceleration): joint distance plus
    /// `weight · |Δθ_step − Δθ_previous|²` (degrees² × weight per degree). Searches over
    /// (node, previous node), so about 8× the states of [`Cost::joint`].
    pub fn smooth(weight: f64) -> Cost {
        Cost::custom("smooth", move |e| {
            let d = e.delta();
            let accel = e
                .prev
                .map_or(0.0, |p| (d - (e.from.theta - p.theta)).length_squared());
            d.length() + weight * accel
        })
        .with_heuristic(joint_distance)
        .with_previous()
    }

    /// Largest clearance: joint distance times `1 + weight / clearance`, the clearance being the
    /// smaller of the two configurations' (at least [`MIN_CLEARANCE`]).
    pub fn clearance(weight: f64) -> Cost {
        Cost::custom("clearance", move |e| {
            let c = e
                .clearance(&e.from)
                .min(e.clearance(&e.to))
                .max(MIN_CLEARANCE);
            e.delta().length() * (1.0 + weight / c)
        })
        .with_heuristic(joint_distance)
    }

    /// A user's cost: any closure of an [`Edge`], with a zero heuristic (Dijkstra) until
    /// [`Cost::with_heuristic`] gives an admissible one.
    ///
    /// # Example
    /// ```
    /// use latentplan_core::{latent::IdentityMap, planner::{self, Cost, LatentAStar, PlanContext, Repair}, Joints, Scene};
    /// // Penalise moving the shoulder three times as much as the elbow.
    /// let cost = Cost::custom("shoulder-averse", |e| {
    ///     let d = e.delta();
    ///     (9.0 * d.x * d.x + d.y * d.y).sqrt()
    /// });
    /// let ctx = PlanContext::new(&Scene::empty().mask(), &IdentityMap);
    /// let astar = LatentAStar::new(cost);
    /// let (a, b) = (Joints::new(-60.0, 30.0), Joints::new(60.0, 120.0));
    /// let plan = planner::plan(&astar, &ctx, a, b, &Repair::none()).expect("free endpoints");
    /// assert!(plan.is_valid());
    /// assert_eq!(plan.planner(), "astar-shoulder-averse");
    /// ```
    pub fn custom(
        name: impl Into<String>,
        edge: impl Fn(&Edge<'_>) -> f64 + Send + Sync + 'static,
    ) -> Cost {
        Cost {
            name: name.into(),
            edge: Box::new(edge),
            heuristic: Box::new(|_, _| 0.0),
            uses_previous: false,
        }
    }

    /// Sets the heuristic `h(θ_node, θ_goal)`; it must never exceed the true remaining cost.
    pub fn with_heuristic(
        mut self,
        h: impl Fn(Joints, Joints) -> f64 + Send + Sync + 'static,
    ) -> Cost {
        self.heuristic = Box::new(h);
        self
    }

    /// Makes the search track the previous node so that [`Edge::prev`] is filled in.
    pub fn with_previous(mut self) -> Cost {
        self.uses_previous = true;
        self
    }

    /// The criterion's name (`joint`, `tip`, `smooth`, `clearance`, or the user's).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Whether the cost reads [`Edge::prev`].
    pub fn uses_previous(&self) -> bool {
        self.uses_previous
    }

    /// The cost of one step.
    pub fn edge(&self, e: &Edge<'_>) -> f64 {
        (self.edge)(e)
    }

    /// The heuristic from `theta` to `goal`.
    pub fn heuristic(&self, theta: Joints, goal: Joints) -> f64 {
        (self.heuristic)(theta, goal)
    }
}

/// A cost in integer units for `pathfinding`, rounded up (`None`: negative or not finite,
/// impassable). Rounding edges up and heuristics down keeps A* exact.
///
/// # Example
/// ```
/// use latentplan_core::planner::cost::to_units;
/// assert_eq!(to_units(1.5), Some(1_500_000));
/// assert_eq!(to_units(-1.0), None);
/// assert_eq!(to_units(f64::NAN), None);
/// ```
pub fn to_units(c: f64) -> Option<u64> {
    (c.is_finite() && c >= 0.0).then(|| (c * SCALE).ceil().min(u64::MAX as f64 / 4.0) as u64)
}

/// A heuristic in integer units, rounded down so that it stays admissible.
pub fn heuristic_units(h: f64) -> u64 {
    if h.is_finite() && h > 0.0 {
        (h * SCALE).floor().min(u64::MAX as f64 / 4.0) as u64
    } else {
        0
    }
}
