//! The app's update while an obstacle is dragged, natively: each step moves the default
//! scene's circle by one mask cell (so the mask changes) and runs `Pipeline::update` as a
//! dragging frame does. Three benchmarks, each reporting which grid its updates mapped:
//!
//! - `pipeline_drag_update_full`: the full update of the 128 × 128 grid (the mask's C-space,
//!   the condition folded into G, G's map of the 16,384 latents, every node's exact check, the
//!   plan), the budget unbounded so that nothing is deferred; the generator's map, which a drag
//!   shows while the chart waits. Budget: ≤ 16 ms (one 60 Hz frame), checked by
//!   `scripts/bench.sh`.
//! - `pipeline_drag_update_coarse`: the same on the 64 × 64 coarse grid (4,096 latents), as a
//!   frame whose budget is spent maps it.
//! - `pipeline_drag_update`: what the app's dragging frame does with its native budget of 12 ms
//!   and its default settings (the exact chart chosen): the coarse or the full grid, as the
//!   budget allows (`app/telemetry.rs`).
//!
//! `cargo bench --workspace --bench pipeline`; `bash scripts/bench.sh` keeps its output in
//! `bench/pipeline.txt`.
#![allow(missing_docs)]

use std::collections::BTreeMap;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::DVec2;
use latentplan_app::doc::{Doc, default_scene};
use latentplan_app::pipeline::{COARSE, FULL, Inputs, MapChoice, Pipeline};
use latentplan_core::mask::{CELL, Mask};
use latentplan_core::model::MapSource;

/// The native frame budget of a dragging frame (`app/telemetry.rs`).
const BUDGET_MS: f64 = 12.0;

/// The default scene's masks with its circle at two positions one cell apart.
fn masks() -> [Mask; 2] {
    let scene = default_scene();
    let moved = |dx: f64| {
        let mut s = scene.clone();
        s.obstacles[0] = s.obstacles[0].translated(DVec2::new(dx, 0.0));
        s.mask()
    };
    let masks = [moved(0.0), moved(CELL)];
    assert_ne!(masks[0], masks[1], "the drag must change the mask");
    masks
}

/// A pipeline settled on `inputs` (the full grid, metrics, the chart where chosen), as after
/// the page opens.
fn settled(inputs: &Inputs) -> Pipeline {
    let (source, problem) = latentplan_app::mapping_source();
    if let Some(problem) = problem {
        eprintln!("{problem}");
    }
    let mut pipe = Pipeline::new(source);
    assert!(pipe.settle(inputs, 10_000), "the pipeline did not settle");
    pipe
}

/// Benchmarks `name`: a dragging frame's update with `budget_ms` on `inputs`, the mask
/// changing every step; prints how many updates mapped each grid and the last one's parts.
fn drag(c: &mut Criterion, name: &str, inputs: Inputs, budget_ms: f64, grid: Option<usize>) {
    let masks = masks();
    let mut pipe = settled(&inputs);
    let mut step = 0usize;
    let mut grids = BTreeMap::<usize, usize>::new();
    c.bench_function(name, |b| {
        b.iter(|| {
            step += 1;
            let frame = Inputs {
                mask: masks[step % 2],
                ..inputs
            };
            let worked = pipe.update(&frame, true, budget_ms);
            *grids.entry(pipe.grid_n()).or_default() += 1;
            worked
        });
    });
    let t = pipe.timings;
    let split: Vec<String> = grids
        .iter()
        .map(|(n, k)| format!("{k} on {n} x {n}"))
        .collect();
    println!("{name}: updates by grid mapped: {}", split.join(", "));
    println!(
        "{name}: last update {:.2} ms: C-space {:.2} ms (condition {:.2}, pieces {:.2}), G {:.2} ms for {} latents, nodes {:.2} ms, plan {:.2} ms",
        t.mask_update,
        t.cspace,
        t.condition,
        t.pieces,
        t.inference,
        t.inference_count,
        t.node_checks,
        t.plan
    );
    if let Some(n) = grid {
        assert_eq!(
            grids.keys().copied().collect::<Vec<_>>(),
            [n],
            "{name} must map the {n} x {n} grid on every update"
        );
    }
}

fn bench(c: &mut Criterion) {
    // The default document's inputs (start, goal, planner); its own pipeline is not used.
    let app = Doc::new(Pipeline::new(MapSource::Identity)).inputs();
    // The generator's map without adaptation (a drag never adapts): what a drag shows.
    let generator = Inputs {
        map: MapChoice::Generator,
        adapt: false,
        ..app
    };
    println!("budget: pipeline_drag_update_full <= 16 ms (one 60 Hz frame)");
    drag(
        c,
        "pipeline_drag_update_full",
        generator,
        f64::INFINITY,
        Some(FULL),
    );
    drag(
        c,
        "pipeline_drag_update_coarse",
        generator,
        0.0,
        Some(COARSE),
    );
    drag(c, "pipeline_drag_update", app, BUDGET_MS, None);
}

criterion_group!(benches, bench);
criterion_main!(benches);
