//! G's map of a batch of latents against its own matrix products, timed in one run: the
//! figure the inference-speed work is judged by. `benches/ratio.rs` prints it natively (with
//! a second reference GEMM); the browser app logs it in wasm when its page is opened with
//! `?bench=ratio` (`scripts/browser-check.mjs`).

use std::hint::black_box;

use glam::DVec2;
use web_time::Instant;

use super::SceneGenerator;
use super::gemm;

/// Median times of one batch, in milliseconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Yardstick {
    /// Latents per batch.
    pub latents: usize,
    /// The batch's matrix products alone (every dense layer's `[n, k] · [k, m]`, gemm on one
    /// thread).
    pub products_ms: f64,
    /// [`SceneGenerator::map_normalized`], the fast path.
    pub map_ms: f64,
    /// [`SceneGenerator::map_normalized_burn`], burn's graph.
    pub burn_ms: f64,
}

impl Yardstick {
    /// The fast map's time over its products' time.
    pub fn ratio(&self) -> f64 {
        self.map_ms / self.products_ms
    }

    /// The one line a log or a benchmark prints.
    pub fn line(&self) -> String {
        format!(
            "latents={} products={:.2}ms map={:.2}ms burn={:.2}ms ratio={:.2}x burn_ratio={:.2}x",
            self.latents,
            self.products_ms,
            self.map_ms,
            self.burn_ms,
            self.ratio(),
            self.burn_ms / self.products_ms
        )
    }
}

/// The median of `runs` timings of `f` (after `runs / 5 + 1` untimed warm-up calls).
pub fn median_ms(runs: usize, mut f: impl FnMut()) -> f64 {
    for _ in 0..=runs / 5 {
        f();
    }
    let mut t: Vec<f64> = (0..runs.max(1))
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

/// Stand-in matrices of the shapes of `sg`'s dense layers for a batch of `n` latents: what a
/// reference GEMM multiplies to time the products alone.
#[derive(Debug, Clone)]
pub struct Operands {
    /// `[inputs, outputs]` of each layer ([`SceneGenerator::layer_shapes`]).
    pub shapes: Vec<[usize; 2]>,
    /// An `[n, widest]` input, row-major (each layer reads its first `inputs` columns' worth).
    pub input: Vec<f32>,
    /// Each layer's `[inputs, outputs]` weights, row-major.
    pub weights: Vec<Vec<f32>>,
    /// An `[n, widest]` output buffer.
    pub out: Vec<f32>,
}

impl Operands {
    /// Operands for `n` latents through `sg`'s layers.
    pub fn new(sg: &SceneGenerator, n: usize) -> Operands {
        let shapes = sg.layer_shapes();
        let widest = shapes.iter().flatten().copied().max().unwrap_or(1);
        Operands {
            input: (0..n * widest).map(|i| (i % 97) as f32 / 97.0).collect(),
            weights: shapes
                .iter()
                .map(|[k, m]| (0..k * m).map(|i| (i % 13) as f32 / 13.0 - 0.5).collect())
                .collect(),
            out: vec![0.0; n * widest],
            shapes,
        }
    }
}

/// Times `sg`'s map of `z` and the same shapes' products, `runs` times each.
pub fn measure(sg: &SceneGenerator, z: &[DVec2], runs: usize) -> Yardstick {
    let n = z.len();
    let Operands {
        shapes,
        input,
        weights,
        mut out,
    } = Operands::new(sg, n);
    let products_ms = median_ms(runs, || {
        for ([k, m], w) in shapes.iter().zip(&weights) {
            gemm::product(n, *k, *m, &input, w, &mut out);
        }
        black_box(&out);
    });
    let map_ms = median_ms(runs, || {
        black_box(sg.map_normalized(black_box(z)));
    });
    let burn_ms = median_ms(runs, || {
        black_box(sg.map_normalized_burn(black_box(z)));
    });
    Yardstick {
        latents: n,
        products_ms,
        map_ms,
        burn_ms,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::latent::cell_centres;
    use crate::model::GeneratorConfig;

    #[test]
    fn it_times_all_three_and_says_so() {
        let g = GeneratorConfig::new().init(0, &crate::model::device());
        let sg = g.scene(&crate::dataset::random_scene(1).mask());
        let y = measure(&sg, &cell_centres(16, 16), 3);
        assert_eq!(y.latents, 256);
        assert!(
            y.products_ms > 0.0 && y.map_ms > 0.0 && y.burn_ms > 0.0,
            "{y:?}"
        );
        assert!(y.line().contains("ratio="), "{}", y.line());
        // The line says exactly these three times and their ratios.
        let expected = format!(
            "latents=256 products={:.2}ms map={:.2}ms burn={:.2}ms ratio={:.2}x burn_ratio={:.2}x",
            y.products_ms,
            y.map_ms,
            y.burn_ms,
            y.map_ms / y.products_ms,
            y.burn_ms / y.products_ms
        );
        assert_eq!(y.line(), expected);
        assert_eq!(y.ratio(), y.map_ms / y.products_ms);
    }

    #[test]
    fn median_ms_warms_up_then_takes_the_median_of_the_timed_runs() {
        // 5 timed runs after 5 / 5 + 1 = 2 warm-up calls; timed call k sleeps k ms.
        let mut calls = 0u64;
        let median = median_ms(5, || {
            calls += 1;
            if calls > 2 {
                std::thread::sleep(std::time::Duration::from_millis(calls - 2));
            }
        });
        assert_eq!(calls, 7);
        // At most two of the five timed runs (1 and 2 ms) can be shorter than 3 ms.
        assert!(median >= 3.0, "{median}");
    }
}
