//! How close G's map comes to the machine's limit: the 16,384 latents of one scene (the 128 ×
//! 128 planning grid) against the same shapes' matrix products done by a reference GEMM
//! (matrixmultiply's `sgemm`, one thread), in one run. Goal ≤ 1.5×, aim ≤ 1.2×.
//!
//! `cargo bench -p latentplan-core --bench ratio` prints the medians of 50 timed runs (after
//! 11 warm-up runs) and the ratio; both run single-threaded (the core's default features have
//! no rayon, so flex runs on one thread).
#![allow(missing_docs)]

use std::hint::black_box;

use latentplan_core::latent::{self, LatentMap};
use latentplan_core::model::yardstick::{self, median_ms};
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
/// reference GEMM multiplies the layers' row-major shapes as the timed loop calls it, and G's
/// fast map agrees with burn's graph.
fn smoke(
    sg: &SceneGenerator,
    z: &[glam::DVec2],
    n: usize,
    operands: (&[[usize; 2]], &[f32], &[Vec<f32>]),
) {
    let (shapes, input, weights) = operands;
    for ([k, m], w) in shapes.iter().zip(weights) {
        let (k, m) = (*k, *m);
        let mut c = vec![0.0; n * m];
        sgemm(n, k, m, input, w, &mut c);
        for i in [0, n / 2, n - 1] {
            for j in 0..m {
                let want: f32 = (0..k).map(|l| input[i * k + l] * w[l * m + j]).sum();
                let got = c[i * m + j];
                assert!(
                    (got - want).abs() <= 1e-3 * want.abs().max(1.0),
                    "layer [{k}, {m}], row {i} col {j}: {got} != {want}"
                );
            }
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
    let z = latent::cell_centres(128, 128);
    let n = z.len();
    let yardstick::Operands {
        shapes,
        input,
        weights,
        mut out,
    } = yardstick::Operands::new(&sg, n);
    let mut products = || {
        for ([k, m], w) in shapes.iter().zip(&weights) {
            sgemm(n, *k, *m, &input, w, &mut out);
        }
        black_box(&out);
    };
    if quick {
        products();
        smoke(&sg, &z[..64], n, (&shapes, &input, &weights));
        println!("ratio: smoke run passed (use `cargo bench` for figures)");
        return;
    }
    let gemm_ms = median_ms(RUNS, &mut products);
    let map_ms = median_ms(RUNS, || {
        black_box(sg.map(black_box(&z)));
    });
    let burn_ms = median_ms(RUNS, || {
        black_box(sg.map_normalized_burn(black_box(&z)));
    });
    let flops: usize = shapes.iter().map(|[k, m]| 2 * n * k * m).sum();
    let ratio = map_ms / gemm_ms;
    println!("G's map of {n} latents through layers {shapes:?} (input x output), one thread:");
    println!(
        "  reference GEMM (matrixmultiply sgemm), the same products: {gemm_ms:8.2} ms ({:.1} GFLOP/s)",
        flops as f64 / gemm_ms / 1e6
    );
    println!(
        "  G's map through burn's graph (map_normalized_burn):     {burn_ms:8.2} ms ({:.2}x)",
        burn_ms / gemm_ms
    );
    println!("  G's map (SceneGenerator::map, the folded fast path):    {map_ms:8.2} ms");
    println!(
        "  ratio {ratio:.2}x (goal <= {GOAL}x): {}",
        if ratio <= GOAL { "met" } else { "MISSED" }
    );
    // The same yardstick the browser app logs in wasm (products by the gemm crate).
    println!(
        "  yardstick (gemm crate as reference, as in the browser): {}",
        yardstick::measure(&sg, &z, RUNS).line()
    );
}
