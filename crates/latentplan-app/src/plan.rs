//! Planner choice in the app's terms (a menu of four planners, the latent A*'s criterion
//! beside it), and what the app shows of a plan ([`PlannedPath`]).
//!
//! Planning itself is the core's [`planner::plan`] on the pipeline's [`PlanContext`], which
//! holds the scene's checker, C-space and generated latent grid, so re-planning after a start
//! or goal drag costs no generator call on the grid.

use std::fmt;
use std::str::FromStr;

use glam::DVec2;
use latentplan_core::kinematics::Joints;
use latentplan_core::planner::{self, PlanContext, PlanError, PlannerId, Repair, Violation};
use serde::{Deserialize, Serialize};

pub use latentplan_core::planner::Criterion;

/// Which planner runs (the menu; the latent A*'s criterion is chosen beside it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum PlannerKind {
    /// A straight segment between the inverted start and goal in the latent square.
    Straight,
    /// A* over the 128 × 128 latent grid (the paper's planner), with a chosen criterion.
    #[default]
    LatentAstar,
    /// Baseline: A* on the 1° joint grid of the exact C-space.
    GridAstar,
    /// Baseline: RRT-Connect in joint space (seeded).
    RrtConnect,
}

impl PlannerKind {
    /// Every planner, in menu order.
    pub const ALL: [PlannerKind; 4] = [
        PlannerKind::Straight,
        PlannerKind::LatentAstar,
        PlannerKind::GridAstar,
        PlannerKind::RrtConnect,
    ];

    /// The core planner this menu entry runs with `criterion`.
    pub fn planner(self, criterion: Criterion) -> PlannerId {
        match self {
            PlannerKind::Straight => PlannerId::Straight,
            PlannerKind::LatentAstar => PlannerId::LatentAStar(criterion),
            PlannerKind::GridAstar => PlannerId::GridAStar,
            PlannerKind::RrtConnect => PlannerId::RrtConnect,
        }
    }

    /// The menu entry of a core planner.
    pub fn of(id: PlannerId) -> Self {
        match id {
            PlannerId::Straight => PlannerKind::Straight,
            PlannerId::LatentAStar(_) => PlannerKind::LatentAstar,
            PlannerId::GridAStar => PlannerKind::GridAstar,
            PlannerId::RrtConnect => PlannerKind::RrtConnect,
        }
    }

    /// The id used in share links: the core planner's name, without a criterion.
    fn id(self) -> PlannerId {
        self.planner(Criterion::Joint)
    }

    /// The menu label.
    pub fn label(self) -> &'static str {
        match self {
            PlannerKind::Straight => "Straight line (latent)",
            PlannerKind::LatentAstar => "A* on the latent grid",
            PlannerKind::GridAstar => "Baseline: A* in joint space",
            PlannerKind::RrtConnect => "Baseline: RRT-Connect",
        }
    }

    /// A one-line explanation for tooltips.
    pub fn describe(self) -> &'static str {
        match self {
            PlannerKind::Straight => {
                "Connect start and goal by a straight segment in the latent square. Every latent is meant to be collision-free, so even this simplest plan should avoid the obstacles."
            }
            PlannerKind::LatentAstar => {
                "The paper's planner: A* over a 128 × 128 grid of latents, 8-connected; an edge costs the chosen criterion between the configurations the generator makes of its two ends. No collision checks during the search."
            }
            PlannerKind::GridAstar => {
                "For comparison, without the cGAN: A* on the 1° grid of the exact C-space, every edge checked for collision."
            }
            PlannerKind::RrtConnect => {
                "For comparison, without the cGAN: RRT-Connect in joint space with collision checks, then shortcutting (seeded, so the same scene gives the same path)."
            }
        }
    }

    /// Whether the planner searches the latent square (and so uses the generator).
    pub fn is_latent(self) -> bool {
        self.id().is_latent()
    }

    /// Whether the planner uses a cost criterion.
    pub fn uses_criterion(self) -> bool {
        self.id().criterion().is_some()
    }
}

impl fmt::Display for PlannerKind {
    /// The share-link id (`straight`, `astar`, `grid-astar`, `rrt-connect`).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(&self.id(), f)
    }
}

impl FromStr for PlannerKind {
    type Err = String;

    /// Parses the share-link id (a criterion-less core planner name).
    fn from_str(s: &str) -> Result<Self, String> {
        let unknown = || format!("unknown planner {s:?}");
        let id: PlannerId = s.parse().map_err(|_| unknown())?;
        let kind = PlannerKind::of(id);
        (kind.id() == id).then_some(kind).ok_or_else(unknown)
    }
}

/// The menu text of a [`Criterion`].
pub trait CriterionText {
    /// The menu label.
    fn label(self) -> &'static str;
    /// A one-line explanation for tooltips.
    fn describe(self) -> &'static str;
}

impl CriterionText for Criterion {
    fn label(self) -> &'static str {
        match self {
            Criterion::Joint => "Shortest joint motion",
            Criterion::Tip => "Shortest tip travel",
            Criterion::Smooth => "Smoothest motion",
            Criterion::Clearance => "Keep away from obstacles",
        }
    }

    fn describe(self) -> &'static str {
        match self {
            Criterion::Joint => {
                "Edge cost = distance between the two configurations in joint space (degrees). The paper's criterion."
            }
            Criterion::Tip => "Edge cost = distance the arm's tip moves in the workspace.",
            Criterion::Smooth => {
                "Joint distance plus a penalty on changes of direction (joint acceleration)."
            }
            Criterion::Clearance => {
                "Joint distance, made more expensive near obstacles: the cost grows as the clearance of the generated configuration shrinks."
            }
        }
    }
}

/// A planned path: the joint path, the latent path, and what the exact check found.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PlannedPath {
    /// Latent vertices (one per joint vertex). For joint-space planners, the nearest grid
    /// latent of each vertex (for display).
    pub latent: Vec<DVec2>,
    /// Whether `latent` is the planner's own path (not a display approximation).
    pub latent_is_plan: bool,
    /// Joint vertices in degrees, from the requested start to the requested goal.
    pub joints: Vec<Joints>,
    /// Why the path is not valid, if it is not.
    pub violation: Option<Violation>,
    /// Residuals of the start and goal inversions in degrees (latent planners).
    pub inversion_residual_deg: Option<[f64; 2]>,
    /// Milliseconds spent searching.
    pub search_ms: f64,
    /// Milliseconds spent on the exact validation (and replanning, when asked).
    pub validate_ms: f64,
    /// Rounds of replanning in the latent square that made the path valid (0: the planner's
    /// own first path).
    pub replans: usize,
    /// Where latent A*'s path follows the map's image of each latent edge (the chart asks
    /// for it): the most degrees between its samples.
    pub followed_deg: Option<f64>,
}

/// Plans with the core planner `kind`/`criterion` (RRT-Connect seeded with `seed`) on `ctx` and
/// validates exactly (`replan`: see below).
///
/// The core's [`planner::plan`] without its joint-space fallback: the app shows the planner's
/// own path, so that where the learned map leaks is visible (invalid, first collision marked).
/// With `replan`, an invalid latent path is searched again in the latent square without the
/// latents and edges the exact check found colliding (the core's repair step (a), up to 32
/// rounds, never in joint space).
pub fn plan(
    (kind, criterion, replan, seed): (PlannerKind, Criterion, bool, u64),
    ctx: &PlanContext<'_>,
    start: Joints,
    goal: Joints,
) -> Result<PlannedPath, PlanError> {
    let planner = kind.planner(criterion).build(seed);
    let repair = if replan {
        Repair {
            replan: true,
            max_rounds: 32,
            fallback: None,
        }
    } else {
        Repair::none()
    };
    let plan = planner::plan(&*planner, ctx, start, goal, &repair)?;
    let replans = if plan.is_valid() {
        plan.repair_rounds()
    } else {
        0
    };
    let joints = plan.joint_path().to_vec();
    let (latent, latent_is_plan) = match plan.latent_path() {
        Some(z) if z.len() == joints.len() => (z.to_vec(), true),
        _ => {
            let grid = ctx.latent_grid();
            (
                joints.iter().map(|q| grid.nearest_latent(*q)).collect(),
                false,
            )
        }
    };
    let t = plan.timings();
    Ok(PlannedPath {
        latent,
        latent_is_plan,
        joints,
        violation: plan.violation(),
        inversion_residual_deg: plan.inversion_residual_deg(),
        search_ms: t.search.as_secs_f64() * 1e3,
        validate_ms: (t.validate + t.repair).as_secs_f64() * 1e3,
        replans,
        followed_deg: ctx.map().follow_step_deg().filter(|_| plan.follows_image()),
    })
}

/// The segment of `path` on which `q` lies, and the fraction along it.
pub fn locate(path: &[Joints], q: Joints) -> (usize, f64) {
    let mut best = (0, 0.0, f64::INFINITY);
    for (k, w) in path.windows(2).enumerate() {
        let d = w[1] - w[0];
        let t = if d.length_squared() > 0.0 {
            ((q - w[0]).dot(d) / d.length_squared()).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let dist = (w[0] + d * t - q).length();
        if dist < best.2 - 1e-12 {
            best = (k, t, dist);
        }
    }
    (best.0, best.1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use latentplan_core::Scene;
    use latentplan_core::latent::{IdentityMap, LatentMap};
    use latentplan_core::mask::Mask;
    use latentplan_core::planner::LatentGrid;
    use std::sync::Arc;
    use std::sync::atomic::{AtomicUsize, Ordering};

    fn mapped(mask: &Mask, n: usize) -> PlanContext<'static> {
        PlanContext::new(mask, &IdentityMap).with_grid_size(n)
    }

    #[test]
    fn ids_round_trip() {
        for k in PlannerKind::ALL {
            assert_eq!(k.to_string().parse::<PlannerKind>(), Ok(k));
            for c in Criterion::ALL {
                assert_eq!(PlannerKind::of(k.planner(c)), k, "{k:?} {c:?}");
            }
        }
        assert_eq!(PlannerKind::LatentAstar.to_string(), "astar");
        assert!("astar-tip".parse::<PlannerKind>().is_err());
        for c in Criterion::ALL {
            assert_eq!(c.to_string().parse::<Criterion>(), Ok(c));
        }
    }

    #[test]
    fn a_grid_handed_to_the_context_is_not_mapped_again() {
        struct Counting(AtomicUsize);
        impl LatentMap for Counting {
            fn map(&self, z: &[DVec2]) -> Vec<Joints> {
                self.0.fetch_add(z.len(), Ordering::Relaxed);
                IdentityMap.map(z)
            }
        }
        let map = Arc::new(Counting(AtomicUsize::new(0)));
        let grid = LatentGrid::generate(&IdentityMap, 32);
        let mut ctx = PlanContext::new(&Mask::EMPTY, &IdentityMap);
        ctx.set_map(map.clone() as Arc<dyn LatentMap>, Some(grid));
        let (a, b) = (Joints::new(-40.0, 30.0), Joints::new(50.0, 120.0));
        let p = plan(
            (PlannerKind::LatentAstar, Criterion::Joint, false, 0),
            &ctx,
            a,
            b,
        )
        .expect("plannable");
        assert!(p.violation.is_none());
        // Only the start's and goal's inversions call the map, never the 32 × 32 grid.
        let mapped = map.0.load(Ordering::Relaxed);
        assert!(mapped < 32 * 32, "{mapped} latents mapped");
    }

    #[test]
    fn every_planner_plans_an_empty_scene_validly() {
        let g = mapped(&Mask::EMPTY, 32);
        for k in PlannerKind::ALL {
            let (a, b) = (Joints::new(-40.0, 30.0), Joints::new(50.0, 120.0));
            let p = plan((k, Criterion::Joint, false, 0), &g, a, b).expect("plannable");
            assert_eq!(p.joints.first(), Some(&a), "{k:?}");
            assert_eq!(p.joints.last(), Some(&b), "{k:?}");
            assert_eq!(p.latent.len(), p.joints.len());
            assert_eq!(p.latent_is_plan, k.is_latent());
            assert!(p.violation.is_none(), "{k:?}");
        }
    }

    #[test]
    fn identity_straight_line_collides_and_the_collision_is_located() {
        let scene = Scene::from_json(
            r#"{"version": 1, "obstacles": [{"circle": {"center": [1.4, 0.0], "radius": 0.2}}]}"#,
        )
        .expect("valid scene");
        let mask = scene.mask();
        let g = mapped(&mask, 32);
        let (a, b) = (Joints::new(-60.0, 30.0), Joints::new(60.0, 30.0));
        let p = plan(
            (PlannerKind::Straight, Criterion::Joint, false, 0),
            &g,
            a,
            b,
        )
        .expect("free ends");
        let Some(Violation::Collision(q)) = p.violation else {
            panic!("the identity map ignores obstacles")
        };
        let (seg, t) = locate(&p.joints, q);
        let on = p.joints[seg].lerp(p.joints[seg + 1], t);
        assert!((on - q).length() < 1e-6);
    }

    /// Where latent A*'s path crosses the obstacle between two free latents of a coarse grid,
    /// replanning in the latent square finds a valid path; without it the path stays invalid.
    #[test]
    fn replanning_in_the_latent_square_repairs_a_leaking_path() {
        let scene = Scene::from_json(
            r#"{"version": 1, "obstacles": [{"rect": {"min": [1.3, -0.4], "max": [1.45, 0.4]}}]}"#,
        )
        .expect("valid scene");
        let mask = scene.mask();
        let g = mapped(&mask, 12);
        let (a, b) = (Joints::new(-60.0, 30.0), Joints::new(60.0, 30.0));
        let run = |replan| {
            plan(
                (PlannerKind::LatentAstar, Criterion::Joint, replan, 0),
                &g,
                a,
                b,
            )
            .expect("free ends")
        };
        let plain = run(false);
        assert!(
            plain.violation.is_some(),
            "the coarse grid's path should leak"
        );
        assert_eq!(plain.replans, 0);
        let fixed = run(true);
        assert_eq!(fixed.violation, None);
        assert!(fixed.replans >= 1);
        assert!(
            fixed.latent_is_plan,
            "the repaired path is still a latent path"
        );
    }
}
