//! Path planners: in the latent square (the paper's method) and in joint space (baselines),
//! behind one small object-safe [`Planner`] trait, with exact validation and repair.
//!
//! # How a plan is made
//! [`plan`] checks the endpoints (limits, collision: a typed [`PlanError`]), asks the planner
//! for a candidate path ([`Planner::search`]), and then checks the whole joint path exactly
//! with [`CollisionChecker::first_collision_on_path`](crate::collision::CollisionChecker::first_collision_on_path) (every straight joint segment,
//! continuously). Only that check sets a [`Plan`]'s validity, so no planner can claim a path
//! valid that collides.
//!
//! # Latent planners
//! The generator `G(z, c)` is applied once per scene to a 128 × 128 grid over `[0, 1]²`
//! ([`LatentGrid`], one batched [`LatentMap::map`](crate::latent::LatentMap::map) call). Latent A* searches that grid with any
//! edge cost and no collision checks; start and goal are inverted into the latent square
//! ([`invert`](fn@invert)). The joint path is the requested start, the generated configurations along the
//! latent path, and the requested goal, joined by straight joint segments; where the map asks
//! for it ([`LatentMap::follow_step_deg`](crate::latent::LatentMap::follow_step_deg), the
//! chart), latent A*'s path follows the map's image of each latent segment instead, sampled
//! finely (the samples are [`NodeId::Along`]).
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
//! let astar = planner::PlannerId::LatentAStar(planner::Criterion::Joint).build(0);
//! let plan = planner::plan(astar.as_ref(), &ctx, Joints::new(-30.0, 40.0), Joints::new(60.0, 120.0), &Repair::none())
//!     .expect("an empty scene should be plannable");
//! assert!(plan.is_valid());
//! assert_eq!(plan.joint_path().first(), Some(&Joints::new(-30.0, 40.0)));
//! assert_eq!(plan.joint_path().last(), Some(&Joints::new(60.0, 120.0)));
//! ```

pub mod context;
pub mod cost;
pub mod error;
pub mod grid;
pub mod grid_astar;
pub mod id;
pub mod invert;
pub mod latent_astar;
pub mod repair;
pub mod request;
pub mod rrt_connect;
pub mod straight;
pub mod trace;
pub mod validate;

pub use context::{MapHandle, PlanContext};
pub use cost::{Cost, Edge, Node};
pub use error::{PlanError, Result};
pub use grid::LatentGrid;
pub use grid_astar::GridAStar;
pub use id::{Criterion, PlannerId, UnknownName};
pub use invert::{Inversion, invert};
pub use latent_astar::LatentAStar;
pub use repair::{Repair, plan, repair};
pub use request::{Candidate, NodeId, Removed, Request};
pub use rrt_connect::RrtConnect;
pub use straight::Straight;
pub use trace::{Counts, PointState, Step, Trace, TracePoint};
pub use validate::{
    Plan, PlanTimings, Repaired, Violation, check_endpoints, joint_length, tip_length, validate,
};

/// A planner: turns a [`Request`] on a scene into a candidate path.
///
/// Object-safe so that the CLI and the app can switch planners at run time
/// ([`PlannerId::build`]). Planners never judge their own output: [`plan`] validates it.
pub trait Planner {
    /// The name used on the command line and in results (`astar`, `grid-astar`, …).
    fn name(&self) -> &str;

    /// Searches for a path. Endpoints have already been checked (within limits, free).
    fn search(&self, ctx: &PlanContext<'_>, request: &Request) -> Result<Candidate> {
        self.search_traced(ctx, request, &mut Trace::counting())
    }

    /// Searches as [`Planner::search`] does, counting its work into `trace` and, when the
    /// trace records, every step it takes (for a replay). A planner that does no search of its
    /// own (the straight line) leaves `trace` empty.
    fn search_traced(
        &self,
        ctx: &PlanContext<'_>,
        request: &Request,
        trace: &mut Trace,
    ) -> Result<Candidate>;

    /// The latent grid planner that replans with removed nodes in repair step (a); `None` for
    /// joint-space planners.
    fn replanner(&self) -> Option<&dyn Planner> {
        None
    }
}

#[cfg(test)]
mod tests;
