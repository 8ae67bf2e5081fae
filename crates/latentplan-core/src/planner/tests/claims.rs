//! What a plan may claim: typed errors for bad endpoints, validity only for a path that is
//! free (leaky, broken and dishonest planners included, with and without repair), and the
//! straight line's replanning.

use glam::DVec2;
use proptest::prelude::*;

use super::{Leaky, disk_scene};
use crate::collision::{CONTACT_TOLERANCE, CollisionChecker};
use crate::cspace::JointGrid;
use crate::dataset::random_scene;
use crate::kinematics::{self, Joints};
use crate::latent::IdentityMap;
use crate::latent::LatentMap;
use crate::planner::*;
use crate::scene::Scene;

/// A broken generator: NaN in part of the square.
struct Broken;

impl LatentMap for Broken {
    fn map(&self, z: &[DVec2]) -> Vec<Joints> {
        z.iter()
            .map(|z| {
                if z.x > 0.45 && z.x < 0.55 {
                    Joints::splat(f64::NAN)
                } else {
                    kinematics::denormalize(*z)
                }
            })
            .collect()
    }
}

/// Independent of conservative advancement: samples every segment at ≤ 0.02°.
fn densely_free(checker: &CollisionChecker, path: &[Joints]) -> bool {
    path.iter().all(|q| !checker.collides(*q))
        && path.windows(2).all(|w| {
            let n = ((w[1] - w[0]).abs().max_element() / 0.02).ceil().max(1.0) as usize;
            (0..=n).all(|i| !checker.collides(w[0].lerp(w[1], i as f64 / n as f64)))
        })
}

fn all_planners() -> Vec<Box<dyn Planner>> {
    PlannerId::ALL.into_iter().map(|id| id.build(0)).collect()
}

/// The property every plan must satisfy: valid only when the path is free.
fn check_claim(ctx: &PlanContext<'_>, plan: &Plan, start: Joints, goal: Joints) {
    assert_eq!(
        plan.joint_path().first(),
        Some(&start),
        "{}",
        plan.planner()
    );
    assert_eq!(plan.joint_path().last(), Some(&goal), "{}", plan.planner());
    if plan.is_valid() {
        assert!(
            densely_free(ctx.checker(), plan.joint_path()),
            "{} claimed a colliding path valid",
            plan.planner()
        );
        assert!(plan.first_collision().is_none());
    } else if let Some(q) = plan.first_collision() {
        assert!(
            ctx.checker().clearance(q) < CONTACT_TOLERANCE,
            "{}: first collision {q} is free",
            plan.planner()
        );
    }
    if let (Some(z), None) = (plan.latent_path(), plan.fallback_used()) {
        assert_eq!(z.len(), plan.joint_path().len());
    }
}

#[test]
fn endpoint_errors_are_typed() {
    let ctx = PlanContext::new(&disk_scene().mask(), &IdentityMap);
    let free = Joints::new(-60.0, 30.0);
    let hit = Joints::new(0.0, 5.0);
    assert!(ctx.checker().collides(hit));
    for p in all_planners() {
        let p = p.as_ref();
        let r = Repair::default();
        assert_eq!(
            plan(p, &ctx, Joints::new(-91.0, 30.0), free, &r),
            Err(PlanError::StartOutOfLimits(Joints::new(-91.0, 30.0)))
        );
        assert_eq!(
            plan(p, &ctx, free, Joints::new(0.0, 151.0), &r),
            Err(PlanError::GoalOutOfLimits(Joints::new(0.0, 151.0)))
        );
        assert_eq!(
            plan(p, &ctx, hit, free, &r),
            Err(PlanError::StartInCollision(hit))
        );
        assert_eq!(
            plan(p, &ctx, free, hit, &r),
            Err(PlanError::GoalInCollision(hit))
        );
        assert!(matches!(
            plan(p, &ctx, Joints::new(f64::NAN, 30.0), free, &r),
            Err(PlanError::StartOutOfLimits(_))
        ));
    }
    let msg = PlanError::StartInCollision(hit).to_string();
    assert_eq!(msg, "start (0.0°, 5.0°) is in collision");
}

#[test]
fn leaky_paths_are_caught_and_repaired() {
    let ctx = PlanContext::new(&disk_scene().mask(), &IdentityMap);
    let (a, b) = (Joints::new(-60.0, 30.0), Joints::new(60.0, 30.0));
    for name in PlannerId::ALL.into_iter().filter(|id| id.is_latent()) {
        let p = name.build(0);
        let raw = plan(p.as_ref(), &ctx, a, b, &Repair::none()).expect("free endpoints");
        check_claim(&ctx, &raw, a, b);
        if name == PlannerId::LatentAStar(Criterion::Clearance) {
            // Colliding nodes have zero clearance, so this criterion steers around them by itself.
            assert!(raw.is_valid());
            continue;
        }
        assert!(
            !raw.is_valid(),
            "{name}: the identity map ignores the disk, the path must collide"
        );
        assert!(raw.first_collision().is_some());
        assert!(!raw.valid_without_repair());
        assert_eq!(raw.fallback_used(), None);
        check_claim(&ctx, &raw, a, b);

        let fixed = plan(p.as_ref(), &ctx, a, b, &Repair::default()).expect("free endpoints");
        assert!(fixed.is_valid(), "{name}: repair should find a path");
        let used = fixed.fallback_used().expect("repair was needed");
        assert!(
            matches!(used, Repaired::Replan { .. }),
            "{name}: replanning should suffice here, got {used}"
        );
        assert!(fixed.latent_path().is_some());
        check_claim(&ctx, &fixed, a, b);

        let only_b = Repair {
            replan: false,
            ..Repair::default()
        };
        let fixed = plan(p.as_ref(), &ctx, a, b, &only_b).expect("free endpoints");
        assert_eq!(
            fixed.fallback_used(),
            Some(&Repaired::Fallback("grid-astar".into()))
        );
        assert!(fixed.is_valid() && fixed.latent_path().is_none());
        check_claim(&ctx, &fixed, a, b);
    }
}

#[test]
fn straight_replans_with_the_papers_astar() {
    let ctx = PlanContext::new(&disk_scene().mask(), &IdentityMap);
    let p = plan(
        &Straight::default(),
        &ctx,
        Joints::new(-60.0, 30.0),
        Joints::new(60.0, 30.0),
        &Repair::default(),
    )
    .expect("free endpoints");
    assert_eq!(p.planner(), "straight");
    assert_eq!(
        p.fallback_used(),
        Some(&Repaired::Replan { by: "astar".into() })
    );
    assert_eq!(
        p.fallback_used().map(ToString::to_string).as_deref(),
        Some("astar-replan")
    );
}

#[test]
fn non_finite_generators_are_invalid_not_valid() {
    let ctx = PlanContext::new(&Scene::empty().mask(), &Broken);
    let (a, b) = (Joints::new(-60.0, 30.0), Joints::new(60.0, 30.0));
    let raw = plan(&Straight::default(), &ctx, a, b, &Repair::none()).expect("free endpoints");
    assert_eq!(raw.violation(), Some(Violation::NotFinite));
    let fixed = plan(&Straight::default(), &ctx, a, b, &Repair::default()).expect("free endpoints");
    assert!(fixed.is_valid());
    assert!(fixed.joint_path().iter().all(|q| q.is_finite()));
}

#[test]
fn a_dishonest_planner_cannot_claim_validity() {
    struct Liar;
    impl Planner for Liar {
        fn name(&self) -> &str {
            "liar"
        }
        fn search_traced(
            &self,
            _: &PlanContext<'_>,
            r: &Request,
            _: &mut Trace,
        ) -> Result<Candidate> {
            Ok(Candidate {
                joint_path: vec![r.start, r.goal],
                ..Candidate::default()
            })
        }
    }
    let ctx = PlanContext::new(&disk_scene().mask(), &IdentityMap);
    let p = plan(
        &Liar,
        &ctx,
        Joints::new(-60.0, 30.0),
        Joints::new(60.0, 30.0),
        &Repair::default(),
    )
    .expect("free");
    assert!(!p.is_valid());
    assert!(p.first_collision().is_some());
    struct Empty;
    impl Planner for Empty {
        fn name(&self) -> &str {
            "empty"
        }
        fn search_traced(
            &self,
            _: &PlanContext<'_>,
            _: &Request,
            _: &mut Trace,
        ) -> Result<Candidate> {
            Ok(Candidate::default())
        }
    }
    let p = plan(
        &Empty,
        &ctx,
        Joints::new(-60.0, 30.0),
        Joints::new(60.0, 30.0),
        &Repair::none(),
    )
    .expect("free");
    assert_eq!(p.violation(), Some(Violation::WrongEndpoints));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    /// No planner, with or without repair, ever returns valid=true for a colliding path.
    #[test]
    fn no_planner_claims_a_colliding_path_valid(seed in 0u64..10_000, k1 in 0usize..26_426, k2 in 0usize..26_426) {
        let scene = random_scene(seed);
        let ctx = PlanContext::new(&scene.mask(), &Leaky).with_grid_size(48);
        let grid = JointGrid::EVALUATION;
        let free = |k: usize| (0..grid.len()).map(|d| (k + d * 7_919) % grid.len()).find(|&k| !ctx.checker().collides(grid.point(k)));
        // A random scene keeps the keep-out disk free, so it always has free configurations.
        let (Some(s), Some(g)) = (free(k1), free(k2)) else {
            return Err(TestCaseError::fail(format!("scene {seed} has no free configuration")));
        };
        let (a, b) = (grid.point(s), grid.point(g));
        let (mut checked, mut unrepaired_latent) = (0, 0);
        for id in PlannerId::ALL {
            let p = id.build(0);
            for (repaired, repair) in [(false, Repair::none()), (true, Repair::default())] {
                if let Ok(plan) = plan(p.as_ref(), &ctx, a, b, &repair) {
                    check_claim(&ctx, &plan, a, b);
                    checked += 1;
                    if id.is_latent() && !repaired {
                        unrepaired_latent += 1;
                    }
                }
            }
        }
        // Every latent planner returns a path between free endpoints when nothing repairs it
        // (valid or not: its search sees no obstacles), so every case checks some claims.
        let latent = PlannerId::ALL.iter().filter(|id| id.is_latent()).count();
        prop_assert_eq!(unrepaired_latent, latent, "scene {}: {} plans checked", seed, checked);
    }
}
