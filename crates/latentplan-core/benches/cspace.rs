//! C-space budget: the 26,426 configurations of the 1° grid on a scene with 40 obstacles must
//! label in ≤ 5 ms on one core. Also compares the grid-walking segment test with parry2d.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use latentplan_core::{CSpace, CollisionChecker, JointGrid, Scene, dataset, mask};
use rand::SeedableRng;
use std::hint::black_box;

fn forty_obstacles() -> Scene {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(40);
    Scene {
        obstacles: (0..40)
            .map(|_| dataset::random_obstacle(&mut rng))
            .collect(),
        ..Scene::default()
    }
}

fn bench(c: &mut Criterion) {
    let scene = forty_obstacles();
    let m = scene.mask();
    eprintln!("40-obstacle scene: {} occupied cells", m.count());
    println!("budget: cspace_1deg_40_obstacles <= 5 ms (scripts/bench.sh checks it)");
    c.bench_function("cspace_1deg_40_obstacles", |b| {
        b.iter(|| CSpace::compute(black_box(&m), JointGrid::EVALUATION))
    });
    let checker = CollisionChecker::new(&m);
    c.bench_function("cspace_1deg_40_obstacles_prepared", |b| {
        b.iter(|| CSpace::compute_with(black_box(&checker), JointGrid::EVALUATION))
    });
    // Its free pieces, as the app finds them after every edit.
    let cspace = CSpace::compute(&m, JointGrid::EVALUATION);
    eprintln!("its free pieces: {}", cspace.free_components().len());
    c.bench_function("cspace_free_components_40_obstacles", |b| {
        b.iter(|| black_box(&cspace).free_components())
    });
    let empty = CSpace::compute(&mask::Mask::EMPTY, JointGrid::EVALUATION);
    c.bench_function("cspace_free_components_empty", |b| {
        b.iter(|| black_box(&empty).free_components())
    });

    // The same labels by parry2d: each link segment against each occupied cell's cuboid.
    use parry2d::math::{Pose, Vector};
    use parry2d::query;
    use parry2d::shape::{Cuboid, Segment};
    let half = Cuboid::new(Vector::new(
        mask::CELL as f32 / 2.0,
        mask::CELL as f32 / 2.0,
    ));
    let cells: Vec<Pose> = m
        .occupied()
        .map(|(r, c)| {
            let b = mask::cell_box(r, c);
            let ctr = (b.min + b.max) / 2.0;
            Pose::from_translation(Vector::new(ctr.x as f32, ctr.y as f32))
        })
        .collect();
    // Each segment against every occupied cell (no broad phase): slow, so few samples.
    let mut slow = c.benchmark_group("parry2d");
    slow.sample_size(10);
    slow.bench_function("cspace_1deg_40_obstacles_parry2d", |b| {
        b.iter(|| {
            let grid = JointGrid::EVALUATION;
            (0..grid.len())
                .filter(|&k| {
                    let pose = latentplan_core::kinematics::forward(grid.point(k));
                    pose.links().iter().any(|&(a, e)| {
                        let seg = Segment::new(
                            Vector::new(a.x as f32, a.y as f32),
                            Vector::new(e.x as f32, e.y as f32),
                        );
                        cells.iter().any(|p| {
                            query::intersection_test(&Pose::IDENTITY, &seg, p, &half)
                                .map_or(true, |i| i.intersecting)
                        })
                    })
                })
                .count()
        })
    });
    slow.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
