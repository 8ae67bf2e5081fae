//! Baseline: A* on a regular joint grid of the true C-space (1° by default), with collision
//! checks.
//!
//! Every grid point is labelled exactly ([`CSpace`]); A* runs on the free points, 8-connected,
//! with joint-space distance and the Euclidean heuristic. Edges are checked lazily: the found
//! path's segments are checked continuously, colliding edges are removed, and the search runs
//! again until a path is free (edges between free neighbours rarely collide at 1°).

use std::borrow::Cow;
use std::collections::HashSet;

use pathfinding::directed::astar::astar;

use super::cost;
use super::{Candidate, PlanContext, PlanError, Planner, Request, Result, Trace, TracePoint};
use crate::cspace::{CSpace, JointGrid};
use crate::kinematics::Joints;

/// A* on the joint grid of the true C-space.
///
/// # Example
/// ```
/// use latentplan_core::{latent::IdentityMap, planner::{self, GridAStar, PlanContext, Repair}, Joints, Scene};
/// let scene = Scene::from_json(r#"{"version": 1, "obstacles": [{"circle": {"center": [1.4, 0.0], "radius": 0.2}}]}"#)
///     .expect("a valid scene");
/// let ctx = PlanContext::new(&scene.mask(), &IdentityMap);
/// let (a, b) = (Joints::new(-60.0, 30.0), Joints::new(60.0, 30.0));
/// let plan = planner::plan(&GridAStar::default(), &ctx, a, b, &Repair::none()).expect("connected");
/// assert!(plan.is_valid());
/// // The straight joint segment collides, so the path must go around.
/// assert!(plan.length_joint_deg() > (b - a).length() + 1.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct GridAStar {
    /// The joint grid (default: the 1° evaluation grid, whose C-space the context caches).
    pub grid: JointGrid,
    /// Most searches (each after removing the colliding edges of the last path).
    pub max_rounds: usize,
}

impl Default for GridAStar {
    fn default() -> Self {
        GridAStar {
            grid: JointGrid::EVALUATION,
            max_rounds: 200,
        }
    }
}

impl GridAStar {
    /// The free grid point nearest to `q` whose straight segment to `q` is free, among the
    /// grid points within two steps.
    fn attach(
        &self,
        ctx: &PlanContext<'_>,
        cs: &CSpace,
        q: Joints,
        to_grid: bool,
        trace: &mut Trace,
    ) -> Option<usize> {
        let g = self.grid;
        let c = g.nearest_index(q);
        let (ci, cj) = ((c / g.n2) as isize, (c % g.n2) as isize);
        let mut near: Vec<(f64, usize)> = Vec::new();
        for i in ci - 2..=ci + 2 {
            for j in cj - 2..=cj + 2 {
                if i < 0 || j < 0 || i >= g.n1 as isize || j >= g.n2 as isize {
                    continue;
                }
                let k = i as usize * g.n2 + j as usize;
                if !cs.collides[k] {
                    near.push(((g.point(k) - q).length(), k));
                }
            }
        }
        near.sort_by(|a, b| a.0.total_cmp(&b.0));
        near.into_iter().map(|(_, k)| k).find(|&k| {
            let (a, b) = if to_grid {
                (q, g.point(k))
            } else {
                (g.point(k), q)
            };
            trace.checks(1);
            ctx.checker().first_collision_on_segment(a, b).is_none()
        })
    }
}

impl Planner for GridAStar {
    fn name(&self) -> &str {
        "grid-astar"
    }

    /// Records each expansion and each free neighbour reached, the endpoints' attachment and
    /// the lazy checks of each found path's edges (colliding ones as rejected); the grid's
    /// labelling counts as prepared checks.
    fn search_traced(
        &self,
        ctx: &PlanContext<'_>,
        request: &Request,
        trace: &mut Trace,
    ) -> Result<Candidate> {
        let no_path = || PlanError::NoPath("grid-astar".to_owned());
        let cs: Cow<'_, CSpace> = if self.grid == JointGrid::EVALUATION {
            Cow::Borrowed(ctx.cspace())
        } else {
            Cow::Owned(CSpace::compute_with(ctx.checker(), self.grid))
        };
        trace.prepared(self.grid.len());
        trace.checks(1);
        if ctx
            .checker()
            .first_collision_on_segment(request.start, request.goal)
            .is_none()
            && (request.goal - request.start).length() <= self.grid.step
        {
            return Ok(Candidate {
                joint_path: vec![request.start, request.goal],
                ..Candidate::default()
            });
        }
        let s = self
            .attach(ctx, &cs, request.start, true, trace)
            .ok_or_else(no_path)?;
        let g = self
            .attach(ctx, &cs, request.goal, false, trace)
            .ok_or_else(no_path)?;
        let grid = self.grid;
        let (n1, n2) = (grid.n1 as isize, grid.n2 as isize);
        let goal = grid.point(g);
        let mut blocked: HashSet<(usize, usize)> = HashSet::new();
        let point = |k: usize| {
            move || TracePoint {
                theta: grid.point(k),
                z: None,
            }
        };
        for _ in 0..self.max_rounds {
            let successors = |&k: &usize| {
                trace.expand(k as u64, point(k));
                let (i, j) = ((k / grid.n2) as isize, (k % grid.n2) as isize);
                let mut out = Vec::with_capacity(8);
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
                    let (a, b) = (i + di, j + dj);
                    if a < 0 || b < 0 || a >= n1 || b >= n2 {
                        continue;
                    }
                    let m = (a * n2 + b) as usize;
                    if cs.collides[m] || blocked.contains(&(k.min(m), k.max(m))) {
                        continue;
                    }
                    let d = if di != 0 && dj != 0 {
                        std::f64::consts::SQRT_2
                    } else {
                        1.0
                    };
                    out.push((m, cost::to_units(d * grid.step).unwrap_or(u64::MAX / 4)));
                    trace.reach((k as u64, point(k)), (m as u64, point(m)));
                }
                out
            };
            let heuristic = |&k: &usize| cost::heuristic_units((grid.point(k) - goal).length());
            let (nodes, _) = astar(&s, successors, heuristic, |&k| k == g).ok_or_else(no_path)?;
            let mut bad: Vec<(usize, usize)> = Vec::new();
            for w in nodes.windows(2) {
                let (a, b) = (grid.point(w[0]), grid.point(w[1]));
                if ctx.checker().first_collision_on_segment(a, b).is_some() {
                    trace.reject(a, b);
                    bad.push((w[0].min(w[1]), w[0].max(w[1])));
                } else {
                    trace.checks(1);
                }
            }
            if bad.is_empty() {
                let mut joint_path = vec![request.start];
                joint_path.extend(nodes.iter().map(|&k| grid.point(k)));
                joint_path.push(request.goal);
                joint_path.dedup();
                return Ok(Candidate {
                    joint_path,
                    ..Candidate::default()
                });
            }
            blocked.extend(bad);
        }
        Err(no_path())
    }
}
