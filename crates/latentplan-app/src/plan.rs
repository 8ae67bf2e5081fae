//! Planner choice, and the adapter that runs `latentplan_core::planner` for the app.
//!
//! The app keeps the generated latent grid of the current scene ([`MappedGrid`]) and hands it to
//! the core planners through [`GridMap`], so that re-planning after a start or goal drag costs
//! no generator call on the grid.

use glam::DVec2;
use latentplan_core::kinematics::Joints;
use latentplan_core::latent::LatentMap;
use latentplan_core::mask::Mask;
use latentplan_core::planner::{self, LatentGrid, PlanContext, PlanError, Request, Violation};
use serde::{Deserialize, Serialize};

/// Which planner runs.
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

    /// The id used in share links (the core catalogue's name, without a criterion).
    pub fn id(self) -> &'static str {
        match self {
            PlannerKind::Straight => "straight",
            PlannerKind::LatentAstar => "astar",
            PlannerKind::GridAstar => "grid-astar",
            PlannerKind::RrtConnect => "rrt-connect",
        }
    }

    /// Parses [`PlannerKind::id`].
    pub fn from_id(id: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.id() == id)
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
        matches!(self, PlannerKind::Straight | PlannerKind::LatentAstar)
    }

    /// Whether the planner uses a cost criterion.
    pub fn uses_criterion(self) -> bool {
        matches!(self, PlannerKind::LatentAstar)
    }

    /// The core catalogue's name of this planner with `criterion`.
    pub fn catalogue_name(self, criterion: Criterion) -> &'static str {
        match (self, criterion) {
            (PlannerKind::LatentAstar, Criterion::Joint) => "astar",
            (PlannerKind::LatentAstar, Criterion::Tip) => "astar-tip",
            (PlannerKind::LatentAstar, Criterion::Smooth) => "astar-smooth",
            (PlannerKind::LatentAstar, Criterion::Clearance) => "astar-clearance",
            (other, _) => other.id(),
        }
    }
}

/// The edge cost of the latent A*.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Criterion {
    /// Joint-space distance (the paper's choice: the shortest motion of the joints).
    #[default]
    Joint,
    /// Distance travelled by the tip in the workspace.
    Tip,
    /// Joint distance plus a penalty on joint acceleration.
    Smooth,
    /// Joint distance weighted against low clearance.
    Clearance,
}

impl Criterion {
    /// Every criterion, in menu order.
    pub const ALL: [Criterion; 4] = [
        Criterion::Joint,
        Criterion::Tip,
        Criterion::Smooth,
        Criterion::Clearance,
    ];

    /// The id used in share links.
    pub fn id(self) -> &'static str {
        match self {
            Criterion::Joint => "joint",
            Criterion::Tip => "tip",
            Criterion::Smooth => "smooth",
            Criterion::Clearance => "clearance",
        }
    }

    /// Parses [`Criterion::id`].
    pub fn from_id(id: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.id() == id)
    }

    /// The menu label.
    pub fn label(self) -> &'static str {
        match self {
            Criterion::Joint => "Shortest joint motion",
            Criterion::Tip => "Shortest tip travel",
            Criterion::Smooth => "Smoothest motion",
            Criterion::Clearance => "Keep away from obstacles",
        }
    }

    /// A one-line explanation for tooltips.
    pub fn describe(self) -> &'static str {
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

/// The generator's image of the latent grid, and which of its configurations collide.
#[derive(Debug, Clone)]
pub struct MappedGrid {
    /// The core planners' grid (latents `(i, j) / (n − 1)`, z1 outer).
    pub grid: LatentGrid,
    /// Whether each node's configuration collides (exact check).
    pub collides: Vec<bool>,
}

impl MappedGrid {
    /// Nodes per side.
    pub fn n(&self) -> usize {
        self.grid.n()
    }

    /// The latent whose configuration is nearest to `q` among the grid nodes (no refinement):
    /// cheap, for hovering and for showing where a joint-space path lies in the latent square.
    pub fn nearest_latent(&self, q: Joints) -> DVec2 {
        match self.grid.nearest(q, |_| true) {
            Some(k) => self.grid.z(k),
            None => latentplan_core::kinematics::normalize(q),
        }
    }
}

/// A latent map that answers the grid's own latents from the cache and everything else from
/// the generator.
pub struct GridMap<'a> {
    /// The scene's latent map.
    pub map: &'a dyn LatentMap,
    /// Its grid, already mapped.
    pub grid: &'a LatentGrid,
}

impl LatentMap for GridMap<'_> {
    fn map(&self, z: &[DVec2]) -> Vec<Joints> {
        let g = self.grid;
        let n = g.n();
        let is_grid = z.len() == g.len()
            && n >= 2
            && z[0] == g.z(0)
            && z[1] == g.z(1)
            && z[n] == g.z(n)
            && z[z.len() - 1] == g.z(g.len() - 1);
        if is_grid {
            g.thetas().to_vec()
        } else {
            self.map.map(z)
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
    /// Milliseconds spent on the exact validation.
    pub validate_ms: f64,
    /// Rounds of replanning in the latent square that made the path valid (0: the planner's
    /// own first path).
    pub replans: usize,
}

/// Plans on `grid` with the core planner `kind`/`criterion`, and validates exactly (`replan`:
/// see below).
///
/// Runs the steps of `planner::plan` one by one (endpoint check, search, validation), timing
/// each, and without its joint-space fallback: the app shows the planner's own path, so that
/// where the learned map leaks is visible (invalid, first collision marked). With `replan`, an
/// invalid latent path is searched again in the latent square without the latents and edges
/// the exact check found colliding (the core's repair step (a), up to 32 rounds, never in
/// joint space).
pub fn plan(
    (kind, criterion, replan): (PlannerKind, Criterion, bool),
    mask: &Mask,
    map: &dyn LatentMap,
    grid: &MappedGrid,
    start: Joints,
    goal: Joints,
) -> Result<PlannedPath, PlanError> {
    let cached = GridMap {
        map,
        grid: &grid.grid,
    };
    let ctx = PlanContext::new(mask, &cached).with_grid_size(grid.n());
    planner::check_endpoints(ctx.checker(), start, goal)?;
    let name = kind.catalogue_name(criterion);
    let planner = planner::by_name(name)
        .ok_or_else(|| PlanError::NoPath(format!("{name}: not in the catalogue")))?;
    let request = Request::new(start, goal);
    let t0 = crate::platform::now_ms();
    let candidate = planner.search(&ctx, &request)?;
    let t1 = crate::platform::now_ms();
    let mut plan = planner::validate(name, &ctx, &request, candidate);
    let mut replans = 0;
    if replan && !plan.is_valid() && plan.latent_path().is_some() {
        let latent_only = planner::Repair {
            replan: true,
            max_rounds: 32,
            fallback: None,
        };
        // Unrepaired, `repair` gives the plan back as it was.
        plan = planner::repair(&*planner, &ctx, &request, plan, &latent_only);
        if plan.is_valid() {
            replans = plan.repair_rounds();
        }
    }
    let t2 = crate::platform::now_ms();
    let joints = plan.joint_path().to_vec();
    let (latent, latent_is_plan) = match plan.latent_path() {
        Some(z) if z.len() == joints.len() => (z.to_vec(), true),
        _ => (
            joints.iter().map(|q| grid.nearest_latent(*q)).collect(),
            false,
        ),
    };
    Ok(PlannedPath {
        latent,
        latent_is_plan,
        joints,
        violation: plan.violation(),
        inversion_residual_deg: plan.inversion_residual_deg(),
        search_ms: t1 - t0,
        validate_ms: t2 - t1,
        replans,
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
    use latentplan_core::collision::CollisionChecker;
    use latentplan_core::latent::IdentityMap;

    fn mapped(mask: &Mask, n: usize) -> MappedGrid {
        let grid = LatentGrid::generate(&IdentityMap, n);
        let checker = CollisionChecker::new(mask);
        let collides = grid.thetas().iter().map(|q| checker.collides(*q)).collect();
        MappedGrid { grid, collides }
    }

    #[test]
    fn ids_round_trip() {
        for k in PlannerKind::ALL {
            assert_eq!(PlannerKind::from_id(k.id()), Some(k));
            for c in Criterion::ALL {
                assert!(
                    planner::by_name(k.catalogue_name(c)).is_some(),
                    "{k:?} {c:?}"
                );
            }
        }
        for c in Criterion::ALL {
            assert_eq!(Criterion::from_id(c.id()), Some(c));
        }
    }

    #[test]
    fn grid_map_answers_the_grid_from_the_cache() {
        struct Panics;
        impl LatentMap for Panics {
            fn map(&self, _z: &[DVec2]) -> Vec<Joints> {
                panic!("the grid should come from the cache")
            }
        }
        let g = mapped(&Mask::EMPTY, 16);
        let cached = GridMap {
            map: &Panics,
            grid: &g.grid,
        };
        assert_eq!(cached.map(&LatentGrid::latents(16)), g.grid.thetas());
    }

    #[test]
    fn every_planner_plans_an_empty_scene_validly() {
        let g = mapped(&Mask::EMPTY, 32);
        for k in PlannerKind::ALL {
            let (a, b) = (Joints::new(-40.0, 30.0), Joints::new(50.0, 120.0));
            let p = plan(
                (k, Criterion::Joint, false),
                &Mask::EMPTY,
                &IdentityMap,
                &g,
                a,
                b,
            )
            .expect("plannable");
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
            (PlannerKind::Straight, Criterion::Joint, false),
            &mask,
            &IdentityMap,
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
                (PlannerKind::LatentAstar, Criterion::Joint, replan),
                &mask,
                &IdentityMap,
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
