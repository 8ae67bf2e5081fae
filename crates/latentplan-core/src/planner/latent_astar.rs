//! A* on the generated latent grid (the paper's planner): 128 × 128 nodes, 8-connected, any
//! [`Cost`], no collision checks and no generator calls during the search.

use pathfinding::directed::astar::astar;

use super::cost::{self, Cost, Edge, Node};
use super::{
    Candidate, Inversion, NodeId, PlanContext, PlanError, Planner, Request, Result, Trace,
    TracePoint, invert,
};

const NONE: u32 = u32::MAX;

/// A search state: a node, and the node before it when the cost reads it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct State {
    node: u32,
    prev: u32,
}

/// Latent A* with one criterion.
///
/// The start and goal are attached to their nearest grid nodes (by generated configuration)
/// and inverted for the latent path; the joint path is `[start, G(nodes)…, goal]`, with the
/// map's image of each latent segment sampled in where the map asks for it
/// ([`LatentMap::follow_step_deg`](crate::latent::LatentMap::follow_step_deg): the chart).
///
/// # Example
/// ```
/// use latentplan_core::{latent::IdentityMap, planner::{self, Cost, LatentAStar, PlanContext, Repair}, Joints, Scene};
/// let ctx = PlanContext::new(&Scene::empty().mask(), &IdentityMap);
/// let (a, b) = (Joints::new(-80.0, 10.0), Joints::new(80.0, 140.0));
/// let joint = planner::plan(&LatentAStar::new(Cost::joint()), &ctx, a, b, &Repair::none()).expect("free");
/// let tip = planner::plan(&LatentAStar::new(Cost::tip()), &ctx, a, b, &Repair::none()).expect("free");
/// // Each criterion wins on its own measure (up to the grid's discretisation).
/// assert!(joint.length_joint_deg() <= tip.length_joint_deg() + 1e-6);
/// assert!(tip.length_tip() <= joint.length_tip() + 0.05);
/// assert_eq!(joint.latent_path().map(|z| z.len()), Some(joint.joint_path().len()));
/// ```
#[derive(Debug)]
pub struct LatentAStar {
    cost: Cost,
    name: String,
}

impl LatentAStar {
    /// A* with `cost`; named `astar` for [`Cost::joint`], `astar-<criterion>` otherwise.
    pub fn new(cost: Cost) -> Self {
        let name = if cost.name() == "joint" {
            "astar".to_owned()
        } else {
            format!("astar-{}", cost.name())
        };
        LatentAStar { cost, name }
    }

    /// The criterion.
    pub fn cost(&self) -> &Cost {
        &self.cost
    }
}

impl Planner for LatentAStar {
    fn name(&self) -> &str {
        &self.name
    }

    /// Records each expansion and each neighbour reached, with the node's latent; no
    /// collision checks.
    fn search_traced(
        &self,
        ctx: &PlanContext<'_>,
        request: &Request,
        trace: &mut Trace,
    ) -> Result<Candidate> {
        let grid = ctx.latent_grid();
        let removed = &request.removed;
        let no_path = || PlanError::NoPath(self.name.clone());
        let inv_s = invert(ctx.map(), grid, request.start, |k| {
            !removed.has_node(k) && !removed.has_edge(NodeId::Start, NodeId::Grid(k))
        })
        .ok_or_else(no_path)?;
        let inv_g = invert(ctx.map(), grid, request.goal, |k| {
            !removed.has_node(k) && !removed.has_edge(NodeId::Grid(k), NodeId::Goal)
        })
        .ok_or_else(no_path)?;
        let (s, g) = (inv_s.node, inv_g.node);
        let node = |k: u32| {
            let k = k as usize;
            Node {
                index: k,
                z: grid.z(k),
                theta: grid.theta(k),
            }
        };
        let goal_theta = grid.theta(g);
        let uses_prev = self.cost.uses_previous();
        let point = |k: usize| {
            move || TracePoint {
                theta: grid.theta(k),
                z: Some(grid.z(k)),
            }
        };
        let successors = |st: &State| {
            let from = node(st.node);
            let prev = (st.prev != NONE).then(|| node(st.prev));
            trace.expand(from.index as u64, point(from.index));
            let next: Vec<(State, u64)> = grid
                .neighbours(from.index)
                .filter(|&k| {
                    !removed.has_node(k)
                        && !removed.has_edge(NodeId::Grid(from.index), NodeId::Grid(k))
                })
                .filter_map(|k| {
                    let to = node(k as u32);
                    let c = cost::to_units(self.cost.edge(&Edge::new(ctx, prev, from, to)))?;
                    let next = State {
                        node: k as u32,
                        prev: if uses_prev { st.node } else { NONE },
                    };
                    Some((next, c))
                })
                .collect();
            for (st, _) in &next {
                let k = st.node as usize;
                trace.reach((from.index as u64, point(from.index)), (k as u64, point(k)));
            }
            next
        };
        let heuristic = |st: &State| {
            cost::heuristic_units(
                self.cost
                    .heuristic(grid.theta(st.node as usize), goal_theta),
            )
        };
        let start = State {
            node: s as u32,
            prev: NONE,
        };
        let (states, _) =
            astar(&start, successors, heuristic, |st| st.node as usize == g).ok_or_else(no_path)?;

        Ok(path_candidate(
            ctx,
            request,
            [inv_s, inv_g],
            states.iter().map(|st| st.node as usize),
        ))
    }

    fn replanner(&self) -> Option<&dyn Planner> {
        Some(self)
    }
}

/// The candidate of a latent grid path: the requested start, the path's nodes (the start's
/// inversion's node first, the goal's last), the requested goal; its latents with the
/// endpoints inverted.
fn path_candidate(
    ctx: &PlanContext<'_>,
    request: &Request,
    [inv_s, inv_g]: [Inversion; 2],
    path: impl Iterator<Item = usize>,
) -> Candidate {
    let grid = ctx.latent_grid();
    let mut nodes = vec![NodeId::Start];
    let mut joints = vec![request.start];
    let mut latents = vec![inv_s.z];
    for k in path {
        nodes.push(NodeId::Grid(k));
        joints.push(grid.theta(k));
        latents.push(grid.z(k));
    }
    nodes.push(NodeId::Goal);
    joints.push(request.goal);
    latents.push(inv_g.z);
    if let Some(step) = ctx.map().follow_step_deg() {
        let from;
        (latents, joints, from) = crate::latent::follow(ctx.map(), step, &latents, &joints);
        nodes = from
            .iter()
            .map(|k| k.map_or(NodeId::Along, |k| nodes[k]))
            .collect();
    }
    Candidate {
        joint_path: joints,
        latent_path: Some(latents),
        nodes: Some(nodes),
        inversion_residual_deg: Some([inv_s.residual_deg, inv_g.residual_deg]),
    }
}
