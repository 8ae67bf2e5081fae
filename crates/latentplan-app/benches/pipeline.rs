//! The app's update while an obstacle is dragged, natively: each step moves the default
//! scene's circle by one mask cell (so the mask changes) and runs `Pipeline::update` as a
//! dragging frame does (interacting, the native frame budget of 12 ms): the C-space, G's map of
//! the planning grid (coarse or full, as the budget allows), the node checks and the plan.
//! Budget: ≤ 16 ms (one 60 Hz frame). `cargo bench -p latentplan-app --bench pipeline`.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use glam::DVec2;
use latentplan_app::doc::{Doc, default_scene};
use latentplan_app::pipeline::Pipeline;
use latentplan_core::mask::CELL;
use latentplan_core::model::MapSource;

/// The native frame budget of a dragging frame (`app/telemetry.rs`).
const BUDGET_MS: f64 = 12.0;

fn bench(c: &mut Criterion) {
    let (source, problem) = latentplan_app::mapping_source();
    if let Some(problem) = problem {
        eprintln!("{problem}");
    }
    // The default document's inputs (start, goal, planner); its own pipeline is not used.
    let inputs = Doc::new(Pipeline::new(MapSource::Identity)).inputs();
    // Two positions of the circle one cell apart, whose masks differ.
    let scene = default_scene();
    let moved = |dx: f64| {
        let mut s = scene.clone();
        s.obstacles[0] = s.obstacles[0].translated(DVec2::new(dx, 0.0));
        s.mask()
    };
    let masks = [moved(0.0), moved(CELL)];
    assert_ne!(masks[0], masks[1], "the drag must change the mask");
    let mut pipe = Pipeline::new(source);
    // Settle on the scene first (the full grid, metrics, adaptation), as after the page opens.
    for _ in 0..10_000 {
        if !(pipe.update(&inputs, false, 1e9) && pipe.pending()) {
            break;
        }
    }
    println!("budget: pipeline_drag_update <= 16 ms (one 60 Hz frame)");
    let mut step = 0usize;
    c.bench_function("pipeline_drag_update", |b| {
        b.iter(|| {
            step += 1;
            let frame = latentplan_app::pipeline::Inputs {
                mask: masks[step % 2],
                ..inputs
            };
            pipe.update(&frame, true, BUDGET_MS)
        })
    });
    println!(
        "last drag update: {:.2} ms, of which C-space {:.2} ms and G {:.2} ms for {} latents",
        pipe.timings.mask_update,
        pipe.timings.cspace,
        pipe.timings.inference,
        pipe.timings.inference_count
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
