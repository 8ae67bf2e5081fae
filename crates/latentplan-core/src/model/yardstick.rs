//! G's map of a batch of latents against its own matrix products, timed in one run: the
//! figure the inference-speed work is judged by. `benches/ratio.rs` prints it natively (with
//! a second reference GEMM); the browser app logs it in wasm when its page is opened with
//! `?bench=ratio` (`scripts/browser-check.mjs`).
//!
//! Like is compared with like: the reference runs the products the map runs, as it runs them
//! ([`SceneGenerator::MAP_CHUNK`] latents at a time through every layer, both heads fused into
//! one product, [`SceneGenerator::map_shapes`]). The products as a plain GEMM would do them
//! (each layer over the whole batch in one call, the heads as two thin products,
//! [`SceneGenerator::layer_shapes`]) are timed beside, as `products_whole`. The contestants run
//! in rounds, one call each a round, so that each round's ratio compares times taken moments
//! apart; every figure is the median over the rounds with its 10th and 90th percentiles.

use std::hint::black_box;

use glam::DVec2;
use serde::Serialize;
use web_time::Instant;

use super::SceneGenerator;
use super::gemm;

/// The median of a set of figures and its 10th and 90th percentiles (the values at
/// `⌊n/10⌋` and `⌊9n/10⌋` of the sorted figures).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Spread {
    /// The median (the value at `⌊n/2⌋`).
    pub median: f64,
    /// The 10th percentile.
    pub p10: f64,
    /// The 90th percentile.
    pub p90: f64,
}

impl Spread {
    /// The spread of `v`; all NaN when `v` is empty.
    pub fn of(mut v: Vec<f64>) -> Spread {
        if v.is_empty() {
            return Spread {
                median: f64::NAN,
                p10: f64::NAN,
                p90: f64::NAN,
            };
        }
        v.sort_by(f64::total_cmp);
        let at = |q: usize| v[(v.len() * q / 10).min(v.len() - 1)];
        Spread {
            median: at(5),
            p10: at(1),
            p90: at(9),
        }
    }
}

impl std::fmt::Display for Spread {
    /// `median (p10–p90)`, two decimals.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:.2} ({:.2}–{:.2})", self.median, self.p10, self.p90)
    }
}

/// Times (ms) and ratios of one batch, over rounds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Yardstick {
    /// Latents per batch.
    pub latents: usize,
    /// Timed rounds.
    pub rounds: usize,
    /// Latents per chunk of the map, and of `products`.
    pub chunk: usize,
    /// The map's own matrix products as it runs them: chunks of `chunk` latents, each through
    /// every layer, the heads as one product (one thread).
    pub products: Spread,
    /// The same layers' products over the whole batch at once, a call a layer, the two heads
    /// as two products.
    pub products_whole: Spread,
    /// [`SceneGenerator::map_normalized`], the fast path.
    pub map: Spread,
    /// [`SceneGenerator::map_normalized_burn`], burn's graph.
    pub burn: Spread,
    /// The map's time over `products`' in the same round: like with like.
    pub ratio: Spread,
    /// The map's time over `products_whole`' in the same round.
    pub ratio_whole: Spread,
    /// Burn's graph's time over `products`' in the same round.
    pub burn_ratio: Spread,
}

impl Yardstick {
    /// The lines a benchmark prints, each figure as `median (p10–p90)`.
    pub fn lines(&self) -> String {
        format!(
            "{} latents, {} rounds, medians (p10–p90) in ms:\n\
             \x20 products as the map runs them ({}-latent chunks, heads fused): {}\n\
             \x20 products over the whole batch (a call a layer, heads apart):   {}\n\
             \x20 G's map (map_normalized):                                     {}\n\
             \x20 G's map through burn's graph:                                 {}\n\
             \x20 ratio map / chunked products: {}x; map / whole products: {}x; burn / chunked: {}x",
            self.latents,
            self.rounds,
            self.chunk,
            self.products,
            self.products_whole,
            self.map,
            self.burn,
            self.ratio,
            self.ratio_whole,
            self.burn_ratio,
        )
    }
}

/// A row-major product `c = a · b` (`a` `[m, k]`, `b` `[k, n]`, `c` `[m, n]`): the reference
/// GEMM a yardstick times.
pub type Gemm = fn(m: usize, k: usize, n: usize, a: &[f32], b: &[f32], c: &mut [f32]);

/// Stand-in matrices of a network's product shapes: what a reference GEMM multiplies to time
/// the products alone, `rows` latents at a time.
#[derive(Debug, Clone)]
pub struct Operands {
    /// `[inputs, outputs]` of each product, in order.
    pub shapes: Vec<[usize; 2]>,
    /// Latents per chunk.
    pub rows: usize,
    /// A `[rows, widest]` input, row-major (the first product reads its first `inputs`
    /// columns' worth).
    pub input: Vec<f32>,
    /// Each product's `[inputs, outputs]` weights, row-major.
    pub weights: Vec<Vec<f32>>,
    /// Two `[rows, widest]` activation buffers, written in turn.
    buffers: [Vec<f32>; 2],
}

impl Operands {
    /// Operands for `shapes`, `rows` latents at a time.
    pub fn new(shapes: Vec<[usize; 2]>, rows: usize) -> Operands {
        let widest = shapes.iter().flatten().copied().max().unwrap_or(1);
        let rows = rows.max(1);
        Operands {
            input: (0..rows * widest).map(|i| (i % 97) as f32 / 97.0).collect(),
            weights: shapes
                .iter()
                .map(|[k, m]| (0..k * m).map(|i| (i % 13) as f32 / 13.0 - 0.5).collect())
                .collect(),
            buffers: [vec![0.0; rows * widest], vec![0.0; rows * widest]],
            shapes,
            rows,
        }
    }

    /// Every product for `n` latents by `gemm`, as a map runs them: a chunk of up to `rows`
    /// latents at a time through every product. A product reads the previous one's output
    /// where its inputs are that many, else what the previous one read (a second head beside
    /// the first); the first reads the input. Returns the last product's output.
    pub fn run(&mut self, n: usize, gemm: Gemm) -> &[f32] {
        let mut out = 0;
        let mut done = 0;
        while done < n {
            let r = self.rows.min(n - done);
            // The previous product's source (`None`: the input), buffer written, and outputs.
            let mut prev: Option<(Option<usize>, usize, usize)> = None;
            for ([k, m], w) in self.shapes.iter().zip(&self.weights) {
                let from = match prev {
                    None => None,
                    Some((_, to, outputs)) if outputs == *k => Some(to),
                    Some((from, ..)) => from,
                };
                let to = from.map_or(0, |b| 1 - b);
                let [b0, b1] = &mut self.buffers;
                let (dst, other) = if to == 0 { (b0, &*b1) } else { (b1, &*b0) };
                let a: &[f32] = if from.is_some() { other } else { &self.input };
                gemm(r, *k, *m, a, w, dst);
                prev = Some((from, to, *m));
                out = to;
            }
            done += r;
        }
        &self.buffers[out]
    }

    /// What [`Operands::run`] leaves for the input's first row (every chunk's first row),
    /// by plain loops: the oracle a reference GEMM is checked against.
    pub fn first_row(&self) -> Vec<f32> {
        let mut read: Vec<f32> = Vec::new();
        let mut last: Vec<f32> = Vec::new();
        for (i, ([k, m], w)) in self.shapes.iter().zip(&self.weights).enumerate() {
            if i == 0 {
                read = self.input[..*k].to_vec();
            } else if last.len() == *k {
                read = std::mem::take(&mut last);
            }
            last = (0..*m)
                .map(|j| (0..*k).map(|l| read[l] * w[l * m + j]).sum())
                .collect();
        }
        last
    }
}

/// Milliseconds `f` takes, once.
fn time(f: impl FnOnce()) -> f64 {
    let start = Instant::now();
    f();
    start.elapsed().as_secs_f64() * 1e3
}

/// Times `sg`'s map of `z` against the same products by the gemm crate's kernels (the ones
/// the map runs), `rounds` rounds.
pub fn measure(sg: &SceneGenerator, z: &[DVec2], rounds: usize) -> Yardstick {
    measure_with(sg, z, rounds, gemm::product)
}

/// Times `sg`'s map of `z` against the same products by `reference`: `rounds` rounds (after
/// `rounds / 5 + 1` untimed ones), each timing the chunked products, the whole-batch products,
/// the map and burn's graph once, in that order.
pub fn measure_with(sg: &SceneGenerator, z: &[DVec2], rounds: usize, reference: Gemm) -> Yardstick {
    let n = z.len();
    let chunk = SceneGenerator::MAP_CHUNK;
    let mut like = Operands::new(sg.map_shapes(), chunk.min(n));
    let mut whole = Operands::new(sg.layer_shapes(), n);
    let rounds = rounds.max(1);
    let mut t: [Vec<f64>; 4] = Default::default();
    for round in 0..rounds + rounds / 5 + 1 {
        let times = [
            time(|| {
                black_box(like.run(n, reference));
            }),
            time(|| {
                black_box(whole.run(n, reference));
            }),
            time(|| {
                black_box(sg.map_normalized(black_box(z)));
            }),
            time(|| {
                black_box(sg.map_normalized_burn(black_box(z)));
            }),
        ];
        if round > rounds / 5 {
            for (v, x) in t.iter_mut().zip(times) {
                v.push(x);
            }
        }
    }
    let [products, products_whole, map, burn] = &t;
    let over = |a: &[f64], b: &[f64]| Spread::of(a.iter().zip(b).map(|(a, b)| a / b).collect());
    Yardstick {
        latents: n,
        rounds,
        chunk,
        products: Spread::of(products.clone()),
        products_whole: Spread::of(products_whole.clone()),
        map: Spread::of(map.clone()),
        burn: Spread::of(burn.clone()),
        ratio: over(map, products),
        ratio_whole: over(map, products_whole),
        burn_ratio: over(burn, products),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::latent::cell_centres;
    use crate::model::GeneratorConfig;

    /// A plain triple loop, the product every GEMM must agree with.
    fn naive(m: usize, k: usize, n: usize, a: &[f32], b: &[f32], c: &mut [f32]) {
        for i in 0..m {
            for j in 0..n {
                c[i * n + j] = (0..k).map(|l| a[i * k + l] * b[l * n + j]).sum();
            }
        }
    }

    #[test]
    fn it_times_the_maps_own_products_and_the_whole_batchs_and_says_so() {
        let g = GeneratorConfig::new().init(0, &crate::model::device());
        let sg = g.scene(&crate::dataset::random_scene(1).mask());
        // 300 latents: one full chunk of 256 and a part chunk.
        let y = measure(&sg, &cell_centres(20, 15), 3);
        assert_eq!((y.latents, y.rounds, y.chunk), (300, 3, 256));
        for s in [y.products, y.products_whole, y.map, y.burn] {
            assert!(
                s.p10 > 0.0 && s.p10 <= s.median && s.median <= s.p90,
                "{y:?}"
            );
        }
        assert!(y.ratio.median > 0.0 && y.ratio.median.is_finite(), "{y:?}");
        assert!(y.lines().contains("heads fused"), "{}", y.lines());
        // The map fuses the two heads: one product fewer than the network has layers.
        let (fast, layers) = (sg.map_shapes(), sg.layer_shapes());
        assert_eq!(fast.len() + 1, layers.len());
        let (heads, a, b) = (
            fast[fast.len() - 1],
            layers[layers.len() - 2],
            layers[layers.len() - 1],
        );
        assert_eq!(heads, [a[0], a[1] + b[1]]);
        assert_eq!(fast[..fast.len() - 1], layers[..layers.len() - 2]);
        // The JSON the browser logs keeps the field names.
        let json = serde_json::to_value(y).expect("serialises");
        for key in [
            "latents",
            "products",
            "products_whole",
            "map",
            "burn",
            "ratio",
            "burn_ratio",
        ] {
            assert!(json.get(key).is_some(), "{key} missing from {json}");
        }
        assert_eq!(json["ratio"]["median"], serde_json::json!(y.ratio.median));
    }

    #[test]
    fn operands_run_chunk_by_chunk_through_every_layer_as_one_pass_would() {
        // Chained products, then two heads beside each other (both read the [4, 2]'s output),
        // over 5 rows in chunks of 2 (2 + 2 + 1) and all at once.
        let shapes = vec![[3, 4], [4, 2], [2, 5], [2, 1]];
        for rows in [2, 5] {
            let mut o = Operands::new(shapes.clone(), rows);
            let want = o.first_row();
            assert_eq!(want.len(), 1);
            // The second head by hand: the chain of the first row through [3, 4] and [4, 2].
            let row = &o.input[..3];
            let h1: Vec<f32> = (0..4)
                .map(|j| (0..3).map(|l| row[l] * o.weights[0][l * 4 + j]).sum())
                .collect();
            let h2: Vec<f32> = (0..2)
                .map(|j| (0..4).map(|l| h1[l] * o.weights[1][l * 2 + j]).sum())
                .collect();
            let head: f32 = (0..2).map(|l| h2[l] * o.weights[3][l]).sum();
            assert!(
                (want[0] - head).abs() <= 1e-6 * head.abs().max(1.0),
                "{want:?} vs {head}"
            );
            for gemm in [naive as Gemm, gemm::product] {
                let got = o.run(5, gemm)[0];
                assert!(
                    (got - head).abs() <= 1e-4 * head.abs().max(1.0),
                    "{got} vs {head}"
                );
            }
        }
    }

    #[test]
    fn spread_takes_the_median_and_the_tenth_and_ninetieth_percentiles() {
        let s = Spread::of((1..=20).rev().map(f64::from).collect());
        assert_eq!((s.median, s.p10, s.p90), (11.0, 3.0, 19.0));
        assert!(Spread::of(vec![]).median.is_nan());
        assert_eq!(s.to_string(), "11.00 (3.00–19.00)");
    }
}
