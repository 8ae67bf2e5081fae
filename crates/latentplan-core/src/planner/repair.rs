//! Planning a query end to end ([`plan`]) and repairing an invalid latent path ([`Repair`]).

use web_time::Instant;

use super::validate::PlanTimings;
use super::{
    GridAStar, NodeId, Plan, PlanContext, Planner, Removed, Repaired, Request, Result, Trace,
    check_endpoints, validate,
};
use crate::kinematics::Joints;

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
/// [`PlanError::StartOutOfLimits`](super::PlanError::StartOutOfLimits), [`PlanError::GoalOutOfLimits`](super::PlanError::GoalOutOfLimits),
/// [`PlanError::StartInCollision`](super::PlanError::StartInCollision), [`PlanError::GoalInCollision`](super::PlanError::GoalInCollision), or the planner's own error
/// (a joint-space planner's [`PlanError::NoPath`](super::PlanError::NoPath)).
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
    let t1 = Instant::now();
    let mut trace = Trace::counting();
    let candidate = planner.search_traced(ctx, &request, &mut trace)?;
    let t2 = Instant::now();
    let mut plan = validate(planner.name(), ctx, &request, candidate);
    let t3 = Instant::now();
    if !plan.is_valid() && plan.latent_path().is_some() {
        plan = self::repair(planner, ctx, &request, plan, repair);
    }
    plan.time = t0.elapsed();
    plan.search_counts = trace.counts();
    plan.timings = PlanTimings {
        search: t2 - t1,
        validate: t3 - t2,
        repair: t3.elapsed(),
    };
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
                p.fallback_used = Some(Repaired::Replan {
                    by: replanner.name().to_owned(),
                });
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
            p.fallback_used = Some(Repaired::Fallback(fallback.name().to_owned()));
            p.valid_without_repair = false;
            p.repair_rounds = rounds;
            return p;
        }
    }
    let mut original = original;
    original.repair_rounds = rounds;
    original
}

/// Removes the grid edges (or endpoint connections) of `plan` whose joint path collides (a
/// straight segment, or any piece of a followed segment: the samples between two vertices);
/// returns whether anything new was removed.
fn remove_colliding_edges(ctx: &PlanContext<'_>, plan: &Plan, removed: &mut Removed) -> bool {
    let Some(nodes) = &plan.nodes else {
        return false;
    };
    let mut changed = false;
    let mut from = 0;
    for (i, w) in plan.joint_path.windows(2).enumerate() {
        if nodes[i] != NodeId::Along {
            from = i;
        }
        if ctx
            .checker()
            .first_collision_on_segment(w[0], w[1])
            .is_some()
        {
            let to = (i + 1..nodes.len())
                .find(|&j| nodes[j] != NodeId::Along)
                .unwrap_or(nodes.len() - 1);
            let ids = [nodes[from], nodes[to]];
            changed |= removed.remove_edge(ids[0], ids[1]);
            for id in ids {
                if let NodeId::Grid(k) = id
                    && ctx.checker().collides(ctx.latent_grid().theta(k))
                {
                    changed |= removed.remove_node(k);
                }
            }
        }
    }
    changed
}
