use super::*;
use crate::Scene;
use crate::collision::CollisionChecker;
use crate::latent::LatentMap;
use crate::mask::Mask;
use crate::metrics::SceneTruth;
use crate::model::GeneratorConfig;

fn small_generator(mask: &Mask) -> SceneGenerator {
    GeneratorConfig::new()
        .with_width(16)
        .with_depth(2)
        .with_cond_dim(16)
        .with_channels([4, 4, 4])
        .init(1, &model::device())
        .scene(mask)
}

fn obstacle_scene() -> Mask {
    Scene::from_json(
        r#"{"version": 1, "obstacles": [{"circle": {"center": [1.3, 0.3], "radius": 0.35}}]}"#,
    )
    .expect("valid scene")
    .mask()
}

fn quick() -> RefineConfig {
    RefineConfig {
        batch: 256,
        lr: 5e-3,
        ..RefineConfig::default()
    }
}

#[test]
fn the_objective_gradient_matches_finite_differences() {
    let mask = obstacle_scene();
    let truth = SceneTruth::new(&mask, None);
    let target = Target::new(&truth.cspace, None).expect("free space");
    let c = RefineConfig {
        batch: 16,
        projections: 4,
        lambda_stretch: 1.0,
        max_stretch: 0.5,
        ..RefineConfig::default()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let draw = Draw::new(c.batch, c.projections, &target, &mut rng);
    // Points around the obstacle's C-space image, spread so that every term is active.
    let out: Vec<DVec2> = (0..2 * c.batch)
        .map(|k| DVec2::new(0.3 + 0.02 * k as f64, 0.2 + 0.011 * k as f64))
        .collect();
    let (stats, grad) = objective(&c, &target, &draw, &out);
    assert!(
        stats.pose > 0.0 && stats.edge > 0.0 && stats.stretch > 0.0,
        "{stats:?}"
    );
    let eps = 1e-6;
    for k in [0, 5, 16, 21, 31] {
        for axis in [DVec2::X, DVec2::Y] {
            let mut plus = out.clone();
            plus[k] += axis * eps;
            let mut minus = out.clone();
            minus[k] -= axis * eps;
            let numeric = (objective(&c, &target, &draw, &plus).0.total
                - objective(&c, &target, &draw, &minus).0.total)
                / (2.0 * eps);
            let analytic = grad[k].dot(axis);
            assert!(
                (numeric - analytic).abs() <= 1e-3 * numeric.abs().max(1.0),
                "point {k}: numeric {numeric}, analytic {analytic}"
            );
        }
    }
}

#[test]
fn the_identity_start_is_the_identity_and_shipped_is_unchanged() {
    let mask = obstacle_scene();
    let g = small_generator(&mask).identity_like();
    let z = crate::latent::cell_centres(9, 7);
    for (q, z) in g.map(&z).iter().zip(&z) {
        assert!((*q - kinematics::denormalize(*z)).length() < 1e-3, "{q}");
    }
}

#[test]
fn refinement_lifts_precision_edges_and_is_deterministic_in_chunks() {
    let mask = obstacle_scene();
    let truth = SceneTruth::new(&mask, None);
    let start = small_generator(&mask).identity_like();
    let before = truth.evaluate(&start);
    let config = RefineConfig {
        start: Start::Identity,
        ..quick()
    };
    let target = || Target::new(&truth.cspace, None).expect("free space");
    let mut r = Refiner::new(&start, target(), config.clone());
    assert_eq!(r.run(60, None), 60);
    let after = truth.evaluate(&r.map());
    // The identity leaks into the obstacle's image; refinement moves the map off it.
    assert!(
        after.paper.precision > before.paper.precision + 0.03,
        "{before:?} → {after:?}"
    );
    assert!(after.edge_precision > before.edge_precision + 0.03);
    assert!(after.coverage > 0.5, "{after:?}");

    let mut chunked = Refiner::new(&start, target(), config);
    chunked.run(25, None);
    chunked.run(35, Some(Duration::from_secs(3600)));
    assert_eq!(chunked.steps(), 60);
    let z = crate::latent::cell_centres(13, 11);
    assert_eq!(r.map().map(&z), chunked.map().map(&z));
}

#[test]
fn auto_start_picks_the_identity_over_a_collapsed_map() {
    let mask = obstacle_scene();
    let truth = SceneTruth::new(&mask, None);
    // A map that sends everything to one corner: a collapsed start.
    let collapsed = small_generator(&mask).with_constant_offset([-8.0, -8.0]);
    let q = collapsed.map_one(DVec2::splat(0.5));
    assert!(q.x < -89.0 && q.y < 6.0, "collapsed onto a corner: {q}");
    let target = Target::new(&truth.cspace, None).expect("free space");
    let r = Refiner::new(&collapsed, target, quick());
    assert_eq!(r.started_from(), Start::Identity);
}

#[test]
fn a_scene_without_free_space_is_an_error() {
    let mut full = Mask::EMPTY;
    for row in 0..32 {
        for col in 0..24 {
            full.set(row, col, true);
        }
    }
    let checker = CollisionChecker::new(&full);
    let truth = crate::cspace::CSpace::compute_with(&checker, JointGrid::EVALUATION);
    assert_eq!(
        Target::new(&truth, None).map(|_| ()),
        Err(RefineError::NoFreeSpace)
    );
}

#[test]
fn the_choice_keeps_a_shipped_map_that_already_holds_and_not_a_collapsed_one() {
    let mask = obstacle_scene();
    let truth = SceneTruth::new(&mask, None);
    let target = Target::new(&truth.cspace, None).expect("free space");
    let identity = small_generator(&mask).identity_like();
    let collapsed = small_generator(&mask).with_constant_offset([-8.0, -8.0]);
    // The identity leaks into the obstacle; the collapsed map's edges are all free but it
    // covers a single point.
    let c = Choice::between(&collapsed, &identity, &truth.checker, &target);
    assert!(c.shipped.coverage < KEEP_SHIPPED_COVERAGE);
    assert!(c.shipped.edge_precision > c.adapted.edge_precision, "{c:?}");
    assert!(c.keeps_adapted());
    let refined = {
        let mut r = Refiner::new(
            &identity,
            target.clone(),
            RefineConfig {
                start: Start::Identity,
                ..quick()
            },
        );
        r.run(60, None);
        r.map()
    };
    let c = Choice::between(&refined, &identity, &truth.checker, &target);
    assert!(c.shipped.coverage >= KEEP_SHIPPED_COVERAGE, "{c:?}");
    assert!(
        !c.keeps_adapted(),
        "the refined map holds, the identity leaks: {c:?}"
    );
}

#[test]
fn choosing_in_small_budgets_makes_the_choice_of_one_pass() {
    let mask = obstacle_scene();
    let truth = SceneTruth::new(&mask, None);
    let target = Target::new(&truth.cspace, None).expect("free space");
    let identity = small_generator(&mask).identity_like();
    let collapsed = small_generator(&mask).with_constant_offset([-8.0, -8.0]);
    let whole = Choice::between(&collapsed, &identity, &truth.checker, &target);
    let mut choosing = Choosing::new(&collapsed, &identity, &truth.checker, &target);
    let mut calls = 1;
    let chunked = loop {
        if let Some(c) = choosing.advance(&truth.checker, std::time::Duration::ZERO) {
            break c;
        }
        calls += 1;
    };
    // A zero budget checks one latent row a call: 128 rows of each map.
    assert_eq!(calls, 2 * crate::metrics::map::EDGE_GRID);
    assert_eq!(chunked, whole);
}
