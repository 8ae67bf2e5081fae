use glam::DVec2;
use proptest::prelude::*;

use super::*;
use crate::collision::{CONTACT_TOLERANCE, CollisionChecker};
use crate::cspace::JointGrid;
use crate::dataset::random_scene;
use crate::kinematics::{self, Joints};
use crate::latent::IdentityMap;
use crate::latent::LatentMap;
use crate::scene::Scene;

/// A deliberately leaky generator: a smooth warp of the identity that knows nothing of the
/// obstacles, so its paths collide in most scenes.
struct Leaky;

impl LatentMap for Leaky {
    fn map(&self, z: &[DVec2]) -> Vec<Joints> {
        z.iter()
            .map(|z| {
                let w = DVec2::new(
                    z.x + 0.08 * (6.0 * z.y).sin() * z.x * (1.0 - z.x),
                    z.y + 0.05 * (5.0 * z.x).cos() * z.y * (1.0 - z.y),
                );
                kinematics::denormalize(w.clamp(DVec2::ZERO, DVec2::ONE))
            })
            .collect()
    }
}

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

fn disk_scene() -> Scene {
    Scene::from_json(
        r#"{"version": 1, "obstacles": [{"circle": {"center": [1.4, 0.0], "radius": 0.2}}]}"#,
    )
    .expect("the test scene should parse")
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

#[test]
fn criteria_win_on_their_own_measure() {
    let ctx = PlanContext::new(&Scene::empty().mask(), &Leaky);
    // Folding the elbow at θ1 = 0 sweeps the tip along an arc; the tip-shortest path does not.
    let (a, b) = (Joints::new(0.0, 5.0), Joints::new(0.0, 150.0));
    let run = |c: Criterion| {
        plan(
            PlannerId::LatentAStar(c).build(0).as_ref(),
            &ctx,
            a,
            b,
            &Repair::none(),
        )
        .expect("free")
    };
    let (joint, tip, smooth) = (
        run(Criterion::Joint),
        run(Criterion::Tip),
        run(Criterion::Smooth),
    );
    assert!(joint.is_valid() && tip.is_valid() && smooth.is_valid());
    assert!(joint.length_joint_deg() <= tip.length_joint_deg() + 1e-6);
    assert!(
        tip.length_tip() < joint.length_tip() - 1e-2,
        "tip {} {} joint {} {}",
        tip.length_tip(),
        tip.length_joint_deg(),
        joint.length_tip(),
        joint.length_joint_deg()
    );
    let accel = |p: &Plan| -> f64 {
        let q = &p.joint_path()[1..p.joint_path().len() - 1];
        q.windows(3)
            .map(|w| (w[2] - 2.0 * w[1] + w[0]).length_squared())
            .sum()
    };
    assert!(
        accel(&smooth) < accel(&joint),
        "{} vs {}",
        accel(&smooth),
        accel(&joint)
    );

    let ctx = PlanContext::new(&disk_scene().mask(), &IdentityMap);
    let (a, b) = (Joints::new(-60.0, 30.0), Joints::new(60.0, 30.0));
    let min_clear = |p: &Plan| {
        p.joint_path()
            .iter()
            .map(|q| ctx.checker().clearance(*q))
            .fold(f64::INFINITY, f64::min)
    };
    // The shortest joint path, repaired, hugs the disk; the clearance criterion keeps away.
    let joint = plan(
        &LatentAStar::new(Cost::joint()),
        &ctx,
        a,
        b,
        &Repair::default(),
    )
    .expect("free");
    let clear = plan(
        &LatentAStar::new(Cost::clearance(1.0)),
        &ctx,
        a,
        b,
        &Repair::none(),
    )
    .expect("free");
    assert!(joint.is_valid() && clear.is_valid());
    assert!(
        min_clear(&clear) > min_clear(&joint),
        "{} vs {}",
        min_clear(&clear),
        min_clear(&joint)
    );
}

#[test]
fn inversion_of_a_warped_map() {
    let grid = LatentGrid::generate(&Leaky, 128);
    for q in [
        Joints::new(-30.0, 40.0),
        Joints::new(85.0, 10.0),
        Joints::new(0.0, 77.5),
    ] {
        let inv = invert(&Leaky, &grid, q, |_| true).expect("nodes are allowed");
        assert!(inv.residual_deg < 1e-5, "{q}: {}", inv.residual_deg);
        assert!((Leaky.map_one(inv.z) - q).length() < 1e-5);
    }
    // A map that never reaches θ2 > 100: the residual says how far it stays.
    struct Squashed;
    impl LatentMap for Squashed {
        fn map(&self, z: &[DVec2]) -> Vec<Joints> {
            z.iter()
                .map(|z| Joints::new(-90.0 + 180.0 * z.x, 5.0 + 95.0 * z.y))
                .collect()
        }
    }
    let grid = LatentGrid::generate(&Squashed, 128);
    let inv =
        invert(&Squashed, &grid, Joints::new(0.0, 130.0), |_| true).expect("nodes are allowed");
    assert!(
        (inv.residual_deg - 30.0).abs() < 1e-6,
        "{}",
        inv.residual_deg
    );
}

#[test]
fn removed_edges_are_undirected() {
    let mut r = Removed::default();
    assert!(r.remove_edge(NodeId::Grid(5), NodeId::Start));
    assert!(r.has_edge(NodeId::Start, NodeId::Grid(5)));
    assert!(!r.remove_edge(NodeId::Start, NodeId::Grid(5)));
    assert!(!r.has_edge(NodeId::Grid(5), NodeId::Goal));
}

#[test]
fn lengths_measure_arcs() {
    // θ1 sweeping 90° with the arm straight: the tip travels a quarter circle of radius ≈ 2.
    let path = [Joints::new(0.0, 5.0), Joints::new(90.0, 5.0)];
    assert!((joint_length(&path) - 90.0).abs() < 1e-12);
    let r = kinematics::forward(path[0]).tip.length();
    assert!((tip_length(&path) - r * std::f64::consts::FRAC_PI_2).abs() < 1e-4);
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

/// A recorded trace changes nothing of the search, replays to the counts it reports, and shows
/// the paper's point: the latent planners check nothing during their search, the joint-space
/// baselines check every edge they try.
#[test]
fn traces_replay_to_their_counts_and_only_baselines_check_collisions() {
    let scene = disk_scene();
    let ctx = PlanContext::new(&scene.mask(), &IdentityMap).with_grid_size(48);
    let request = Request::new(Joints::new(-60.0, 30.0), Joints::new(60.0, 30.0));
    let planners: [Box<dyn Planner>; 3] = [
        Box::new(LatentAStar::new(Cost::joint())),
        Box::new(GridAStar::default()),
        Box::new(RrtConnect {
            seed: 3,
            ..RrtConnect::default()
        }),
    ];
    for p in &planners {
        let plain = p.search(&ctx, &request).expect("connected");
        let mut counting = Trace::counting();
        let counted = p
            .search_traced(&ctx, &request, &mut counting)
            .expect("connected");
        let mut trace = Trace::recording();
        let traced = p
            .search_traced(&ctx, &request, &mut trace)
            .expect("connected");
        assert_eq!(plain, traced, "{}: recording changed the search", p.name());
        assert_eq!(plain, counted);
        assert!(counting.steps().is_empty());
        let c = trace.counts();
        assert_eq!(c, counting.counts(), "{}", p.name());
        assert_eq!(trace.counts_after(trace.steps().len()), c, "{}", p.name());
        let planned = plan(
            p.as_ref(),
            &ctx,
            request.start,
            request.goal,
            &Repair::none(),
        )
        .expect("free ends");
        assert_eq!(planned.search_counts(), c, "{}", p.name());
        let states = trace.states_after(trace.steps().len());
        match p.name() {
            "astar" => {
                assert_eq!((c.checks, c.prepared_checks), (0, 0));
                assert!(c.expanded > 10 && c.reached >= c.expanded, "{c:?}");
                assert!(trace.points().iter().all(|q| q.z.is_some()));
                // Every vertex of the path but the goal's node was expanded.
                let nodes = traced.nodes.expect("a grid path");
                let grid = ctx.latent_grid();
                for n in &nodes[1..nodes.len() - 2] {
                    let NodeId::Grid(k) = n else {
                        panic!("inner vertices are grid nodes")
                    };
                    let i = trace
                        .points()
                        .iter()
                        .position(|q| q.z == Some(grid.z(*k)))
                        .expect("a path node was reached");
                    assert_eq!(states[i], PointState::Closed);
                }
            }
            "grid-astar" => {
                assert_eq!(c.prepared_checks, JointGrid::EVALUATION.len());
                assert!(c.expanded > 10 && c.checks > 2, "{c:?}");
            }
            _ => {
                assert!(c.grown > 0 && c.checks > c.grown, "{c:?}");
                assert_eq!(c.expanded, 0);
                assert!(states.contains(&PointState::Tree(0)));
                assert!(states.contains(&PointState::Tree(1)));
            }
        }
    }
}
