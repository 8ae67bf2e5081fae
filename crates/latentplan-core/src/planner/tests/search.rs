//! What the searches find and what they cost: each criterion wins on its own measure, the
//! inversion of a warped map, the removed-edge set, path lengths, and recorded traces that
//! replay to their counts.

use glam::DVec2;

use super::{Leaky, disk_scene};
use crate::cspace::JointGrid;
use crate::kinematics::{self, Joints};
use crate::latent::IdentityMap;
use crate::latent::LatentMap;
use crate::planner::*;
use crate::scene::Scene;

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

/// A map that asks latent grid planners to follow its image of each latent segment.
struct Followed<M>(M);

impl<M: LatentMap> LatentMap for Followed<M> {
    fn map(&self, z: &[DVec2]) -> Vec<Joints> {
        self.0.map(z)
    }

    fn follow_step_deg(&self) -> Option<f64> {
        Some(0.5)
    }
}

#[test]
fn followed_paths_sample_the_maps_image_between_the_same_nodes() {
    let mask = Scene::empty().mask();
    let (a, b) = (Joints::new(-70.0, 20.0), Joints::new(60.0, 130.0));
    let astar = LatentAStar::new(Cost::joint());
    let plain = PlanContext::new(&mask, &Leaky);
    let followed = PlanContext::new(&mask, &Followed(Leaky));
    let p = plan(&astar, &plain, a, b, &Repair::none()).expect("free");
    let f = plan(&astar, &followed, a, b, &Repair::none()).expect("free");
    assert!(p.is_valid() && f.is_valid());
    let (pn, fn_) = (
        p.nodes.as_ref().expect("grid"),
        f.nodes.as_ref().expect("grid"),
    );
    let kept: Vec<NodeId> = fn_
        .iter()
        .copied()
        .filter(|n| *n != NodeId::Along)
        .collect();
    assert_eq!(&kept, pn, "the search is the same; only samples are added");
    assert!(
        fn_.len() > 2 * pn.len(),
        "Leaky's nodes lie over a degree apart"
    );
    let (q, z) = (f.joint_path(), f.latent_path().expect("latent"));
    assert_eq!(q.len(), z.len());
    for (i, n) in fn_.iter().enumerate() {
        if *n == NodeId::Along {
            assert!(
                q[i].distance(Leaky.map_one(z[i])) < 1e-9,
                "sample {i} is the map's image"
            );
        }
    }
    // Within 0.5° everywhere but where a requested end meets its inverted latent's image.
    let last = q.len() - 2;
    for (i, w) in q
        .windows(2)
        .enumerate()
        .filter(|(i, _)| *i != 0 && *i != last)
    {
        assert!(w[0].distance(w[1]) <= 0.5 + 1e-9, "piece {i}: {w:?}");
    }
    // The image is curved, so following it is longer than the chords, but not by much.
    assert!(f.length_joint_deg() >= p.length_joint_deg() - 1e-9);
    assert!(f.length_joint_deg() < 1.05 * p.length_joint_deg());
}

#[test]
fn repair_of_a_followed_path_removes_the_grid_edges_around_its_colliding_samples() {
    let ctx = PlanContext::new(&disk_scene().mask(), &Followed(Leaky));
    let (a, b) = (Joints::new(-60.0, 30.0), Joints::new(60.0, 30.0));
    let astar = LatentAStar::new(Cost::joint());
    let raw = plan(&astar, &ctx, a, b, &Repair::none()).expect("free endpoints");
    assert!(!raw.is_valid(), "Leaky ignores the disk");
    let replan = Repair {
        replan: true,
        max_rounds: 64,
        fallback: None,
    };
    let fixed = plan(&astar, &ctx, a, b, &replan).expect("free endpoints");
    assert!(
        fixed.is_valid(),
        "replanning alone should get around the disk"
    );
    assert!(matches!(
        fixed.fallback_used(),
        Some(Repaired::Replan { .. })
    ));
    assert!(fixed.nodes.as_ref().expect("grid").contains(&NodeId::Along));
}
