//! [`FoldedMlp`]: a [`SceneNet`]'s weights as plain `f32` matrices, and its map of a batch of
//! latents in chunks that stay in cache.
//!
//! The burn graph of [`SceneNet::forward`] materialises every intermediate `[n, 64]` tensor
//! (the Fourier features, the grid samples, each layer's product, bias and activation) and
//! walks memory once per operation; for the 16,384 latents of a planning grid that is several
//! megabytes per step, beyond the caches. Here each chunk of [`CHUNK`] latents goes through
//! the whole network at once: its inputs, three products (gemm, the kernels burn's flex backend
//! uses), each followed by one pass that adds the bias and applies the leaky ReLU, one product
//! for both output heads, and the squash. It is the same function (tested against the burn
//! forward pass to 1e-5), and only inference: refinement trains the burn module.

use burn::module::Param;
use burn::nn::Linear;
use burn::tensor::Tensor;
use glam::DVec2;

use super::SceneNet;
use crate::model::gemm;
use crate::model::layers::GRID;

/// Latents per chunk: small enough that a chunk's activations (`CHUNK × 64` floats, twice)
/// stay in the L1/L2 cache, large enough that gemm's packing is amortised.
pub(super) const CHUNK: usize = 256;

/// A dense layer as a row-major `[d_in, d_out]` matrix and its bias.
#[derive(Clone)]
struct Dense {
    weight: Vec<f32>,
    bias: Vec<f32>,
    d_in: usize,
    d_out: usize,
}

impl Dense {
    fn from_linear(l: &Linear) -> Dense {
        let [d_in, d_out] = l.weight.dims();
        let bias = match &l.bias {
            Some(b) => values(b),
            None => vec![0.0; d_out],
        };
        Dense {
            weight: values(&l.weight),
            bias,
            d_in,
            d_out,
        }
    }

    /// Two layers side by side: `[d_in, a + b]`, the outputs of `self` first.
    fn beside(&self, other: &Dense) -> Dense {
        let d_out = self.d_out + other.d_out;
        let mut weight = Vec::with_capacity(self.d_in * d_out);
        for r in 0..self.d_in {
            weight.extend_from_slice(&self.weight[r * self.d_out..(r + 1) * self.d_out]);
            weight.extend_from_slice(&other.weight[r * other.d_out..(r + 1) * other.d_out]);
        }
        Dense {
            weight,
            bias: [self.bias.as_slice(), other.bias.as_slice()].concat(),
            d_in: self.d_in,
            d_out,
        }
    }

    /// `y = x · W + b` for the `rows` rows of `x` `[rows, d_in]` into `y` `[rows, d_out]`,
    /// through a leaky ReLU of that negative slope when there is one (bias and activation in
    /// one pass over the product).
    fn apply(&self, x: &[f32], rows: usize, y: &mut [f32], leaky: Option<f32>) {
        let y = &mut y[..rows * self.d_out];
        gemm::product(rows, self.d_in, self.d_out, x, &self.weight, y);
        // Two plain loops (no test inside), which the compiler turns into SIMD selects.
        let rows = y.chunks_exact_mut(self.d_out);
        match leaky {
            Some(slope) => {
                for row in rows {
                    for (v, b) in row.iter_mut().zip(&self.bias) {
                        let x = *v + b;
                        *v = if x < 0.0 { x * slope } else { x };
                    }
                }
            }
            None => {
                for row in rows {
                    for (v, b) in row.iter_mut().zip(&self.bias) {
                        *v += b;
                    }
                }
            }
        }
    }
}

/// A tensor's values as `f32`, whatever its stored precision.
fn values<const D: usize>(p: &Param<Tensor<D>>) -> Vec<f32> {
    p.val().into_data().iter::<f32>().collect()
}

/// A [`SceneNet`] as plain matrices; [`FoldedMlp::map`] is its forward pass.
#[derive(Clone)]
pub(super) struct FoldedMlp {
    hidden: Vec<Dense>,
    /// G's output layer and the offset head side by side: `[a, v1, v2, u1, u2]` when gated,
    /// `[v1, v2, u1, u2]` when not; then `[w1, w2]` with a free-border head.
    heads: Dense,
    /// Whether the last two heads' columns are a free-border head `w`.
    border: bool,
    /// The frame `(lo, span)` the output is placed in (`(0, 1)`: none).
    frame: (DVec2, DVec2),
    /// The feature grid `[37·30, channels]`, when the generator has one.
    grid: Option<Vec<f32>>,
    grid_channels: usize,
    bands: usize,
    slope: f32,
    gate: bool,
}

impl std::fmt::Debug for FoldedMlp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FoldedMlp")
            .field("layers", &self.shapes())
            .field("grid_channels", &self.grid_channels)
            .field("bands", &self.bands)
            .finish_non_exhaustive()
    }
}

impl FoldedMlp {
    /// The matrices of `net` (a copy: later changes to `net` do not reach it).
    pub(super) fn new(net: &SceneNet) -> FoldedMlp {
        let grid = net.grid.as_ref().map(values);
        let grid_channels = net.grid.as_ref().map_or(0, |g| g.dims()[1]);
        FoldedMlp {
            hidden: net.layers.iter().map(Dense::from_linear).collect(),
            heads: {
                let heads = Dense::from_linear(&net.out).beside(&Dense::from_linear(&net.residual));
                match &net.border {
                    Some(w) => heads.beside(&Dense::from_linear(w)),
                    None => heads,
                }
            },
            border: net.border.is_some(),
            frame: net.frame.as_ref().map_or((DVec2::ZERO, DVec2::ONE), |f| {
                let v: Vec<f64> = values(f).into_iter().map(f64::from).collect();
                (DVec2::new(v[0], v[1]), DVec2::new(v[2], v[3]))
            }),
            grid,
            grid_channels,
            bands: net.bands,
            slope: net.slope as f32,
            gate: net.gate,
        }
    }

    /// The frame `(lo, span)` the output is placed in.
    pub(super) fn frame(&self) -> (DVec2, DVec2) {
        self.frame
    }

    /// The `[inputs, outputs]` of each product [`FoldedMlp::map`] runs on a chunk: the hidden
    /// layers, then both heads as one.
    pub(super) fn shapes(&self) -> Vec<[usize; 2]> {
        self.hidden
            .iter()
            .chain([&self.heads])
            .map(|d| [d.d_in, d.d_out])
            .collect()
    }

    /// Inputs per latent: the Fourier features and the grid samples.
    fn input_dim(&self) -> usize {
        crate::model::layers::fourier_dim(self.bands) + self.grid_channels
    }

    /// `[n]` latents → `[n]` normalised configurations: [`SceneNet::forward`].
    pub(super) fn map(&self, z: &[DVec2]) -> Vec<DVec2> {
        let width = self.hidden.iter().map(|d| d.d_out).max().unwrap_or(0);
        let d0 = self.input_dim();
        let mut x = vec![0.0f32; CHUNK * d0];
        let mut a = vec![0.0f32; CHUNK * width.max(self.heads.d_out)];
        let mut b = vec![0.0f32; CHUNK * width.max(self.heads.d_out)];
        let mut out = Vec::with_capacity(z.len());
        let (lo, span) = self.frame;
        for chunk in z.chunks(CHUNK) {
            let rows = chunk.len();
            let p: Vec<[f32; 2]> = chunk.iter().map(|q| [q.x as f32, q.y as f32]).collect();
            for (r, q) in p.iter().enumerate() {
                self.inputs(*q, &mut x[r * d0..(r + 1) * d0]);
            }
            // Hidden layers: each reads `x` (the first) or `a` and writes `b`, then the two
            // buffers swap, so that `a` holds the latest activations.
            let mut first = true;
            for layer in &self.hidden {
                layer.apply(if first { &x } else { &a }, rows, &mut b, Some(self.slope));
                std::mem::swap(&mut a, &mut b);
                first = false;
            }
            self.heads
                .apply(if first { &x } else { &a }, rows, &mut b, None);
            let k = self.heads.d_out;
            out.extend(p.iter().enumerate().map(|(r, q)| {
                let h = &b[r * k..(r + 1) * k];
                let (v, u) = if self.gate {
                    let open = h[0].max(0.0);
                    ([open * h[1], open * h[2]], [h[3], h[4]])
                } else {
                    ([h[0], h[1]], [h[2], h[3]])
                };
                let theta = DVec2::new(
                    f64::from(squash(q[0], v[0] + u[0])),
                    f64::from(squash(q[1], v[1] + u[1])),
                );
                if self.border {
                    let w = DVec2::new(f64::from(h[k - 2]), f64::from(h[k - 1]));
                    (lo + span * (theta + w)).clamp(DVec2::ZERO, DVec2::ONE)
                } else {
                    lo + span * theta
                }
            }));
        }
        out
    }

    /// The input row of latent `p`: `[p, sin(π k p), cos(π k p)]` (as [`layers::fourier`]
    /// orders them: for each coordinate, `k = 1..=bands`), then the grid's bilinear sample.
    ///
    /// [`layers::fourier`]: crate::model::layers::fourier
    fn inputs(&self, p: [f32; 2], row: &mut [f32]) {
        let bands = self.bands;
        row[..2].copy_from_slice(&p);
        if bands > 0 {
            let (sin, rest) = row[2..].split_at_mut(2 * bands);
            let cos = &mut rest[..2 * bands];
            for c in 0..2 {
                // sin and cos of π p once, the higher bands by the angle-addition formulas
                // (in f64, so that band 4 stays within 1e-7 of a direct evaluation).
                let (s1, c1) = (std::f64::consts::PI * f64::from(p[c])).sin_cos();
                let (mut s, mut co) = (s1, c1);
                for k in 0..bands {
                    sin[c * bands + k] = s as f32;
                    cos[c * bands + k] = co as f32;
                    (s, co) = (s * c1 + co * s1, co * c1 - s * s1);
                }
            }
        }
        if let Some(grid) = &self.grid {
            let at = crate::model::layers::fourier_dim(bands);
            bilinear(
                grid,
                self.grid_channels,
                p,
                &mut row[at..at + self.grid_channels],
            );
        }
    }
}

/// `sigmoid(logit(z) + Δ)` with `z` clamped as [`super::squash`] does, in the form with one
/// exponential: `z / (z + (1 − z) e^(−Δ))`.
fn squash(z: f32, delta: f32) -> f32 {
    let z = z.clamp(super::Z_EPS as f32, 1.0 - super::Z_EPS as f32);
    z / (z + (1.0 - z) * (-delta).exp())
}

/// The bilinear sample of the `[37·30, k]` grid at `p`, as [`layers::bilinear`] computes it.
///
/// [`layers::bilinear`]: crate::model::layers::bilinear
fn bilinear(grid: &[f32], k: usize, p: [f32; 2], out: &mut [f32]) {
    let [h, w] = GRID;
    let u = p[0].clamp(0.0, 1.0) * (h - 1) as f32;
    let v = p[1].clamp(0.0, 1.0) * (w - 1) as f32;
    let i0 = u.floor().clamp(0.0, (h - 2) as f32);
    let j0 = v.floor().clamp(0.0, (w - 2) as f32);
    let (fu, fv) = (u - i0, v - j0);
    let base = i0 as usize * w + j0 as usize;
    let node = |offset: usize, c: usize| grid[(base + offset) * k + c];
    for (c, o) in out.iter_mut().enumerate() {
        let top = node(0, c) * (1.0 - fv) + node(1, c) * fv;
        let bottom = node(w, c) * (1.0 - fv) + node(w + 1, c) * fv;
        *o = top * (1.0 - fu) + bottom * fu;
    }
}

#[cfg(test)]
mod tests {
    use glam::DVec2;

    use crate::latent::cell_centres;
    use crate::model::{self, GeneratorConfig, SceneGenerator};
    use crate::{dataset, wild};

    /// The largest coordinate difference between the fast map and burn's forward pass.
    fn worst_difference(sg: &SceneGenerator, z: &[DVec2]) -> f64 {
        let fast = sg.map_normalized(z);
        let burn = sg.map_normalized_burn(z);
        assert_eq!(fast.len(), burn.len());
        fast.iter()
            .zip(&burn)
            .map(|(a, b)| (*a - *b).abs().max_element())
            .fold(0.0, f64::max)
    }

    /// A grid of latents with the square's corners and points outside it (clamped by both).
    fn latents() -> Vec<DVec2> {
        let mut z = cell_centres(61, 47);
        z.extend([
            DVec2::ZERO,
            DVec2::ONE,
            DVec2::new(1.0, 0.0),
            DVec2::new(-0.2, 0.5),
            DVec2::new(0.5, 1.3),
        ]);
        z
    }

    #[test]
    fn the_shipped_generator_maps_as_burn_does() {
        let g = model::shipped().expect("the shipped weights decode");
        let z = latents();
        let mut scenes: Vec<_> = (0..3).map(dataset::random_scene).collect();
        scenes.extend(wild::scenes(3, 4));
        for (k, scene) in scenes.iter().enumerate() {
            let sg = g.scene(&scene.mask());
            let d = worst_difference(&sg, &z);
            assert!(d < 1e-5, "scene {k}: the fast map is off by {d}");
            let d = worst_difference(&sg.identity_like(), &z);
            assert!(d < 1e-5, "scene {k}, identity start: off by {d}");
        }
    }

    #[test]
    fn other_architectures_map_as_burn_does() {
        let device = model::device();
        let small = GeneratorConfig::new()
            .with_width(12)
            .with_cond_dim(16)
            .with_channels([4, 4, 4]);
        let configs = [
            small.clone(),
            small.clone().with_gate(false),
            small.clone().with_grid_channels(0),
            small.with_bands(0).with_depth(1),
        ];
        let mask = dataset::random_scene(5).mask();
        for (k, config) in configs.iter().enumerate() {
            let g = config.init(k as u64, &device).perturb_output(9, 0.8);
            let d = worst_difference(&g.scene(&mask), &latents());
            assert!(d < 1e-5, "config {k} ({config:?}): off by {d}");
        }
    }

    #[test]
    fn an_empty_batch_maps_to_nothing() {
        let g = GeneratorConfig::new().init(1, &model::device());
        assert!(
            g.scene(&dataset::random_scene(1).mask())
                .map_normalized(&[])
                .is_empty()
        );
    }
}
