//! How close G's map comes to the machine's limit: the 16,384 latents of one scene (the 128 ×
//! 128 planning grid) against the same shapes' matrix products, like with like: the products
//! as the map runs them (256-latent chunks through every layer, both heads fused into one
//! product), by two reference GEMMs on one thread (matrixmultiply's `sgemm` and the gemm
//! crate's kernels, which the map itself calls), and beside them the products over the whole
//! batch at once (a call a layer, the heads apart), as the figure was taken before. Goal ≤ 1.5×
//! against the faster reference, aim ≤ 1.2×.
//!
//! `cargo bench --workspace --bench ratio` prints each figure as the median of 50 timed rounds
//! (after 11 untimed ones) with its 10th and 90th percentiles, and the ratio the goal is
//! judged by; it runs single-threaded (the core's default features have no rayon, so flex
//! runs on one thread). `bash scripts/bench.sh` keeps its output in `bench/ratio.txt`.
#![allow(missing_docs)]

use latentplan_core::latent::{self, LatentMap};
use latentplan_core::model::yardstick::{self, Operands};
use latentplan_core::model::{self, GeneratorConfig, SceneGenerator};
use latentplan_core::{dataset, kinematics};

const RUNS: usize = 50;
const GOAL: f64 = 1.5;

/// `c = a · b` for row-major `a` `[m, k]`, `b` `[k, n]`, `c` `[m, n]`.
// The reference GEMM's API is raw pointers and strides (BLAS style); the one unsafe call of
// the workspace, in a benchmark, with its bounds checked first.
#[allow(unsafe_code)]
fn sgemm(m: usize, k: usize, n: usize, a: &[f32], b: &[f32], c: &mut [f32]) {
    assert!(a.len() >= m * k && b.len() >= k * n && c.len() >= m * n);
    // SAFETY: the slices hold the m × k, k × n and m × n row-major matrices the strides
    // describe (checked above), and `c` does not alias `a` or `b`.
    unsafe {
        matrixmultiply::sgemm(
            m,
            k,
            n,
            1.0,
            a.as_ptr(),
            k as isize,
            1,
            b.as_ptr(),
            n as isize,
            1,
            0.0,
            c.as_mut_ptr(),
            n as isize,
            1,
        );
    }
}

/// The quick run's checks that the timed computations compute what the figures say: the
/// reference GEMM multiplies the products' row-major shapes as the timed rounds call it, chunk
/// by chunk, and G's fast map agrees with burn's graph.
fn smoke(sg: &SceneGenerator, z: &[glam::DVec2]) {
    for (shapes, rows) in [
        (sg.map_shapes(), SceneGenerator::MAP_CHUNK),
        (sg.layer_shapes(), z.len()),
    ] {
        let mut o = Operands::new(shapes.clone(), rows);
        let want = o.first_row();
        let got = o.run(z.len(), sgemm).to_vec();
        for (j, (g, want)) in got.iter().zip(&want).enumerate() {
            assert!(
                (g - want).abs() <= 1e-3 * want.abs().max(1.0),
                "shapes {shapes:?}, chunks of {rows}, column {j}: {g} != {want}"
            );
        }
    }
    let fast = sg.map_normalized(z);
    let burn = sg.map_normalized_burn(z);
    assert_eq!((fast.len(), burn.len()), (z.len(), z.len()));
    for (a, b) in fast.iter().zip(&burn) {
        assert!(
            a.is_finite() && (*a - *b).abs().max_element() < 1e-5,
            "{a} vs burn's {b}"
        );
    }
    assert!(sg.map(z).iter().all(|q| kinematics::within_limits(*q)));
}

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` runs this once with no flag.
    let quick = !std::env::args().any(|a| a == "--bench");
    let g = model::shipped().unwrap_or_else(|e| {
        eprintln!("shipped weights unavailable ({e}); benchmarking a fresh generator");
        GeneratorConfig::default().init(0, &model::device())
    });
    let mask = dataset::random_scene(7).mask();
    let sg = SceneGenerator::new(&g, &mask);
    if quick {
        // 300 latents: a full chunk and a part one.
        smoke(&sg, &latent::cell_centres(20, 15));
        println!("ratio: smoke run passed (use `cargo bench` for figures)");
        return;
    }
    let z = latent::cell_centres(128, 128);
    let n = z.len();
    let flops: usize = sg.map_shapes().iter().map(|[k, m]| 2 * n * k * m).sum();
    println!(
        "G's map of {n} latents; its products {:?} (input x output) on {}-latent chunks; the whole batch's {:?}; one thread",
        sg.map_shapes(),
        SceneGenerator::MAP_CHUNK,
        sg.layer_shapes()
    );
    let mm = yardstick::measure_with(&sg, &z, RUNS, sgemm);
    let gc = yardstick::measure(&sg, &z, RUNS);
    for (name, y) in [
        ("matrixmultiply sgemm", &mm),
        (
            "the gemm crate (the map's own kernels, as in the browser)",
            &gc,
        ),
    ] {
        println!("\nreference: {name}");
        println!("{}", y.lines());
        println!(
            "  chunked products at {:.1} GFLOP/s",
            flops as f64 / y.products.median / 1e6
        );
    }
    // Judged against the faster reference (the larger ratio).
    let ratio = mm.ratio.median.max(gc.ratio.median);
    println!(
        "\nratio {ratio:.2}x (goal <= {GOAL}x): {}, map / the faster reference's chunked products (medians over rounds)",
        if ratio <= GOAL { "met" } else { "MISSED" }
    );
}
