//! Baseline: RRT-Connect (Kuffner & LaValle 2000) in joint space, seeded, every edge checked
//! continuously, followed by seeded random shortcutting.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{Candidate, PlanContext, PlanError, Planner, Request, Result, Trace};
use crate::kinematics::{Joints, LIMITS};

/// RRT-Connect with a fixed seed (same seed, same path).
///
/// # Example
/// ```
/// use latentplan_core::{latent::IdentityMap, planner::{self, PlanContext, Repair, RrtConnect}, Joints, Scene};
/// let scene = Scene::from_json(r#"{"version": 1, "obstacles": [{"circle": {"center": [1.4, 0.0], "radius": 0.2}}]}"#)
///     .expect("a valid scene");
/// let ctx = PlanContext::new(&scene.mask(), &IdentityMap);
/// let (a, b) = (Joints::new(-60.0, 30.0), Joints::new(60.0, 30.0));
/// let rrt = RrtConnect { seed: 7, ..RrtConnect::default() };
/// let p1 = planner::plan(&rrt, &ctx, a, b, &Repair::none()).expect("connected");
/// let p2 = planner::plan(&rrt, &ctx, a, b, &Repair::none()).expect("connected");
/// assert!(p1.is_valid());
/// assert_eq!(p1.joint_path(), p2.joint_path());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct RrtConnect {
    /// Seed of the sampler and the shortcutting.
    pub seed: u64,
    /// Extension step in degrees.
    pub step_deg: f64,
    /// Most random samples before giving up.
    pub max_samples: usize,
    /// Shortcut attempts after a path is found (0: none).
    pub shortcut_attempts: usize,
}

impl Default for RrtConnect {
    fn default() -> Self {
        RrtConnect {
            seed: 0,
            step_deg: 5.0,
            max_samples: 20_000,
            shortcut_attempts: 200,
        }
    }
}

/// A tree of configurations, each with its parent's index and its point in the trace.
struct Tree {
    q: Vec<Joints>,
    parent: Vec<usize>,
    point: Vec<u32>,
    /// 0: rooted at the start, 1: at the goal.
    id: u8,
}

enum Extend {
    Trapped,
    Advanced(usize),
    Reached(usize),
}

impl Tree {
    fn new(root: Joints, id: u8, trace: &mut Trace) -> Self {
        Tree {
            q: vec![root],
            parent: vec![usize::MAX],
            point: vec![trace.root(id, root)],
            id,
        }
    }

    fn nearest(&self, q: Joints) -> usize {
        let mut best = (f64::INFINITY, 0);
        for (i, p) in self.q.iter().enumerate() {
            let d = (*p - q).length_squared();
            if d < best.0 {
                best = (d, i);
            }
        }
        best.1
    }

    fn path_to_root(&self, mut i: usize) -> Vec<Joints> {
        let mut out = Vec::new();
        while i != usize::MAX {
            out.push(self.q[i]);
            i = self.parent[i];
        }
        out
    }
}

impl RrtConnect {
    fn free(ctx: &PlanContext<'_>, a: Joints, b: Joints, trace: &mut Trace) -> bool {
        trace.checks(1);
        ctx.checker().first_collision_on_segment(a, b).is_none()
    }

    fn extend(
        &self,
        ctx: &PlanContext<'_>,
        tree: &mut Tree,
        q: Joints,
        trace: &mut Trace,
    ) -> Extend {
        let n = tree.nearest(q);
        let from = tree.q[n];
        let d = q - from;
        let len = d.length();
        let (to, reached) = if len <= self.step_deg {
            (q, true)
        } else {
            (from + d * (self.step_deg / len), false)
        };
        if ctx.checker().first_collision_on_segment(from, to).is_some() {
            trace.reject(from, to);
            return Extend::Trapped;
        }
        let point = trace.grow(tree.id, tree.point[n], to);
        tree.q.push(to);
        tree.parent.push(n);
        tree.point.push(point);
        let i = tree.q.len() - 1;
        if reached {
            Extend::Reached(i)
        } else {
            Extend::Advanced(i)
        }
    }

    fn connect(
        &self,
        ctx: &PlanContext<'_>,
        tree: &mut Tree,
        q: Joints,
        trace: &mut Trace,
    ) -> Option<usize> {
        loop {
            match self.extend(ctx, tree, q, trace) {
                Extend::Trapped => return None,
                Extend::Reached(i) => return Some(i),
                Extend::Advanced(_) => {}
            }
        }
    }

    fn shortcut(
        &self,
        ctx: &PlanContext<'_>,
        path: &mut Vec<Joints>,
        rng: &mut ChaCha8Rng,
        trace: &mut Trace,
    ) {
        for _ in 0..self.shortcut_attempts {
            if path.len() < 3 {
                return;
            }
            let i = rng.random_range(0..path.len() - 2);
            let j = rng.random_range(i + 2..path.len());
            if Self::free(ctx, path[i], path[j], trace) {
                path.drain(i + 1..j);
            }
        }
    }
}

impl Planner for RrtConnect {
    fn name(&self) -> &str {
        "rrt-connect"
    }

    /// Records each tree edge grown (tree 0 from the start, 1 from the goal), each trapped
    /// extension, and the checks of the straight segment and of shortcutting.
    fn search_traced(
        &self,
        ctx: &PlanContext<'_>,
        request: &Request,
        trace: &mut Trace,
    ) -> Result<Candidate> {
        let (start, goal) = (request.start, request.goal);
        if Self::free(ctx, start, goal, trace) {
            return Ok(Candidate {
                joint_path: vec![start, goal],
                ..Candidate::default()
            });
        }
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let mut a = Tree::new(start, 0, trace);
        let mut b = Tree::new(goal, 1, trace);
        let mut a_is_start = true;
        for _ in 0..self.max_samples {
            let q = Joints::new(
                rng.random_range(LIMITS.0.x..=LIMITS.1.x),
                rng.random_range(LIMITS.0.y..=LIMITS.1.y),
            );
            let new = match self.extend(ctx, &mut a, q, trace) {
                Extend::Trapped => None,
                Extend::Advanced(i) | Extend::Reached(i) => Some(i),
            };
            if let Some(i) = new
                && let Some(j) = self.connect(ctx, &mut b, a.q[i], trace)
            {
                let (mut from_a, from_b) = (a.path_to_root(i), b.path_to_root(j));
                from_a.reverse();
                // a's branch ends where b's begins (the connecting configuration): drop the copy.
                from_a.extend(from_b.into_iter().skip(1));
                if !a_is_start {
                    from_a.reverse();
                }
                self.shortcut(ctx, &mut from_a, &mut rng, trace);
                return Ok(Candidate {
                    joint_path: from_a,
                    ..Candidate::default()
                });
            }
            std::mem::swap(&mut a, &mut b);
            a_is_start = !a_is_start;
        }
        Err(PlanError::NoPath("rrt-connect".to_owned()))
    }
}
