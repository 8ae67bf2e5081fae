//! The exact collision checker against two independent references on random scenes:
//! dense point sampling of the links (a "collides" there must never be "free" here) and
//! parry2d's segment–cuboid intersection test (disagreements only at touching distance).
#![allow(missing_docs)]

use glam::DVec2;
use latentplan_core::collision::segment_box_distance;
use latentplan_core::kinematics::{self, Joints};
use latentplan_core::mask::{self, Mask};
use latentplan_core::{CSpace, CollisionChecker, JointGrid, Scene, Shape};
use parry2d::math::{Pose, Vector};
use parry2d::query;
use parry2d::shape::{Cuboid, Segment};
use proptest::prelude::*;

/// Whether a point lies in a closed occupied cell (brute force over all cells).
fn point_in_occupied(m: &Mask, p: DVec2) -> bool {
    m.occupied().any(|(r, c)| {
        let b = mask::cell_box(r, c);
        p.x >= b.min.x && p.x <= b.max.x && p.y >= b.min.y && p.y <= b.max.y
    })
}

fn sampled_collides(m: &Mask, q: Joints, n: usize) -> bool {
    kinematics::forward(q)
        .links()
        .iter()
        .any(|&(a, b)| (0..=n).any(|i| point_in_occupied(m, a.lerp(b, i as f64 / n as f64))))
}

fn parry_collides(m: &Mask, q: Joints) -> bool {
    let half = Cuboid::new(Vector::new(
        mask::CELL as f32 / 2.0,
        mask::CELL as f32 / 2.0,
    ));
    kinematics::forward(q).links().iter().any(|&(a, b)| {
        let seg = Segment::new(
            Vector::new(a.x as f32, a.y as f32),
            Vector::new(b.x as f32, b.y as f32),
        );
        m.occupied().any(|(r, c)| {
            let bx = mask::cell_box(r, c);
            let ctr = (bx.min + bx.max) / 2.0;
            let pose = Pose::from_translation(Vector::new(ctr.x as f32, ctr.y as f32));
            query::intersection_test(&Pose::IDENTITY, &seg, &pose, &half)
                .expect("segment–cuboid is supported")
                .intersecting
        })
    })
}

/// Distance from the arm at `q` to the nearest occupied cell, by brute force over all cells.
fn brute_distance(m: &Mask, q: Joints) -> f64 {
    let pose = kinematics::forward(q);
    m.occupied()
        .flat_map(|(r, c)| {
            pose.links()
                .map(|(a, b)| segment_box_distance(a, b, &mask::cell_box(r, c)))
        })
        .fold(f64::INFINITY, f64::min)
}

fn arb_scene() -> impl Strategy<Value = Scene> {
    let shape = prop_oneof![
        (-1.0f64..2.0, -2.0f64..2.0, 0.05f64..0.4).prop_map(|(x, y, r)| Shape::Circle {
            center: DVec2::new(x, y),
            radius: r
        }),
        (-1.0f64..2.0, -2.0f64..2.0, 0.05f64..0.6, 0.05f64..0.6).prop_map(|(x, y, w, h)| {
            Shape::Rect {
                min: DVec2::new(x, y),
                max: DVec2::new(x + w, y + h),
            }
        }),
    ];
    (
        prop::collection::vec(shape, 1..8),
        prop::collection::vec((0usize..32, 0usize..24), 0..6),
    )
        .prop_map(|(obstacles, cells)| Scene {
            obstacles,
            cells,
            ..Scene::default()
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn never_a_false_free(scene in arb_scene(), qs in prop::collection::vec((-90.0f64..=90.0, 5.0f64..=150.0), 40)) {
        let m = scene.mask();
        let checker = CollisionChecker::new(&m);
        for (t1, t2) in qs {
            let q = Joints::new(t1, t2);
            let ours = checker.collides(q);
            if sampled_collides(&m, q, 400) {
                prop_assert!(ours, "sampling finds a collision at {q} that the checker misses");
            }
            if ours != parry_collides(&m, q) {
                // parry2d works in f32 with a GJK tolerance, and reports contact up to ~1e-4 away
                // (cases at 1.5e-5 and 1.04e-4, confirmed by independent sampling, are kept in
                // the regressions file): only configurations within 1e-3 of contact may disagree.
                prop_assert!(brute_distance(&m, q) < 1e-3, "parry2d disagrees at {q} away from contact");
            }
            if ours {
                prop_assert_eq!(checker.clearance(q), 0.0);
            } else {
                let d = brute_distance(&m, q);
                prop_assert!(d > 0.0);
                prop_assert!((checker.clearance(q) - d).abs() < 1e-12);
            }
        }
    }

    /// The C-space labels equal the brute-force geometric truth at every 5° grid point.
    #[test]
    fn cspace_matches_brute_force(scene in arb_scene()) {
        let m = scene.mask();
        let cs = CSpace::compute(&m, JointGrid::TRAINING);
        for k in 0..cs.grid.len() {
            let q = cs.grid.point(k);
            let truth = brute_distance(&m, q) == 0.0;
            if truth != cs.collides[k] {
                prop_assert!(brute_distance(&m, q) < 1e-9, "label differs at {q}");
            }
        }
    }

    /// A continuous check never passes a segment on which some sampled configuration collides.
    #[test]
    fn continuous_check_never_skips(scene in arb_scene(),
        a in (-90.0f64..=90.0, 5.0f64..=150.0), b in (-90.0f64..=90.0, 5.0f64..=150.0)) {
        let m = scene.mask();
        let checker = CollisionChecker::new(&m);
        let (a, b) = (Joints::new(a.0, a.1), Joints::new(b.0, b.1));
        let first = checker.first_collision_on_segment(a, b);
        let sampled = (0..=500).map(|i| a.lerp(b, i as f64 / 500.0)).find(|q| checker.collides(*q));
        match (first, sampled) {
            (None, Some(q)) => prop_assert!(false, "segment passed but {q} collides"),
            (Some(hit), Some(q)) => {
                // The reported hit comes no later than the first sampled collision.
                let t = |p: Joints| (p - a).length() / (b - a).length().max(1e-12);
                prop_assert!(t(hit) <= t(q) + 1e-9);
            }
            (Some(hit), None) => prop_assert!(checker.clearance(hit) < 1e-6),
            (None, None) => {}
        }
    }
}
