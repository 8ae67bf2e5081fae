//! Generator budget: the 16,384 latents of one scene (the paper's 128 × 128 planning grid)
//! must map in ≤ 25 ms natively on one core (aim ≤ 10 ms), condition included.
//!
//! Run on one core: `cargo bench -p latentplan-core --bench generator` (the core's default
//! features have no rayon, so flex runs single-threaded).
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use latentplan_core::dataset;
use latentplan_core::latent::{self, LatentMap};
use latentplan_core::model::{self, GeneratorConfig, SceneGenerator};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let g = model::shipped().unwrap_or_else(|e| {
        eprintln!("shipped weights unavailable ({e}); benchmarking a fresh generator");
        GeneratorConfig::default().init(0, &model::device())
    });
    let mask = dataset::random_scene(7).mask();
    let z = latent::cell_centres(128, 128);
    println!(
        "budget: generator_scene_and_map_16384 <= 25 ms, aim 10 ms (scripts/bench.sh checks it)"
    );
    c.bench_function("generator_condition_fold", |b| {
        b.iter(|| SceneGenerator::new(black_box(&g), black_box(&mask)))
    });
    let sg = SceneGenerator::new(&g, &mask);
    c.bench_function("generator_map_16384", |b| b.iter(|| sg.map(black_box(&z))));
    c.bench_function("generator_map_16384_burn_graph", |b| {
        b.iter(|| sg.map_normalized_burn(black_box(&z)))
    });
    c.bench_function("generator_scene_and_map_16384", |b| {
        b.iter(|| SceneGenerator::new(black_box(&g), black_box(&mask)).map(black_box(&z)))
    });
    let z26 = latent::cell_centres(181, 146);
    c.bench_function("generator_map_26426_eval_grid", |b| {
        b.iter(|| sg.map(black_box(&z26)))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
