//! The generator `G(z, c)`: a latent `z ∈ [0, 1]²` and a scene's mask to a configuration in the
//! normalised joint space `[0, 1]²`.
//!
//! # Architecture
//! - The condition: [`MaskEncoder`] (three convolutions and a dense layer, batch norm) gives an
//!   embedding `e(c)`; one dense layer turns it into FiLM scales and shifts `(γ_l, β_l)` for
//!   every hidden layer.
//! - The latent path: Fourier features of `z`, then `depth` dense layers of `width` units,
//!   each `h ← leaky_relu((1 + γ_l) ⊙ (W_l h + b_l) + β_l)`, then a dense layer to an
//!   offset `Δ ∈ ℝ²`.
//! - The output: `G = sigmoid(logit(z) + Δ)`, squashed into `[0, 1]` and exactly the identity
//!   when `Δ = 0` (the output layer starts at zero), which is what the identity loss asks for on
//!   free configurations. With the gate (default) the last layer gives `[a, v]` and
//!   `Δ = relu(a) · v`: where the gate is closed G is exactly the identity, which keeps the
//!   1° grid covered without gaps (a stretch of only 0.6 % leaves grid points unhit).
//!
//! # Speed
//! The condition depends on the scene only, so [`SceneGenerator`] computes it once and folds
//! `(1 + γ_l)` into the columns of `W_l` and everything else into one bias per layer; a batch of
//! latents then costs only the plain MLP (a matmul, a bias add and a leaky ReLU per layer).
//!
//! [`SceneGenerator`] and its network [`SceneNet`] are in `scene`; the weights' burnpack
//! encoding ([`Generator::from_bytes`], [`Generator::to_bytes_f16`], …) in `bytes`.

mod bytes;
mod folded;
mod scene;

use burn::config::Config;
use burn::module::Module;
use burn::nn::Linear;
use burn::tensor::activation::{leaky_relu, sigmoid};
use burn::tensor::{Device, Int, Tensor, TensorData};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

pub use scene::{SceneGenerator, SceneNet};

use super::condition::MaskEncoder;
use super::layers;
use crate::mask::Mask;

/// Latents are clamped this far inside `(0, 1)` before the logit.
const Z_EPS: f64 = 1e-4;

/// The generator's architecture.
#[derive(Config, Debug, PartialEq)]
pub struct GeneratorConfig {
    /// Units per hidden layer of the latent MLP.
    #[config(default = 64)]
    pub width: usize,
    /// Hidden layers of the latent MLP.
    #[config(default = 3)]
    pub depth: usize,
    /// Fourier bands of the latent features (`2 + 4·bands` inputs).
    #[config(default = 4)]
    pub bands: usize,
    /// Size of the condition embedding.
    #[config(default = 96)]
    pub cond_dim: usize,
    /// Channels of the three mask convolutions.
    #[config(default = "[16, 32, 16]")]
    pub channels: [usize; 3],
    /// Negative slope of the leaky ReLUs.
    #[config(default = 0.2)]
    pub slope: f64,
    /// Gate the offset, `Δ = relu(a) · v`, so that G is exactly the identity wherever the
    /// learned gate `a` is negative (most of the free space).
    #[config(default = true)]
    pub gate: bool,
    /// Channels of the condition's feature grid over the latent square (0: none). The grid
    /// has [`GRID`] nodes (5° apart in joint units) and is sampled bilinearly at `z`.
    #[config(default = 2)]
    pub grid_channels: usize,
}

pub use super::layers::GRID;

impl Default for GeneratorConfig {
    fn default() -> Self {
        GeneratorConfig::new()
    }
}

impl GeneratorConfig {
    /// A freshly initialised generator, a pure function of `seed`.
    pub fn init(&self, seed: u64, device: &Device) -> Generator {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let encoder = MaskEncoder::new(self.channels, self.cond_dim, self.slope, &mut rng, device);
        let film = layers::linear(
            self.cond_dim,
            2 * self.depth * self.width,
            0.1,
            &mut rng,
            device,
        );
        let grid = layers::grid_head(self.cond_dim, self.grid_channels, &mut rng, device);
        let mut layer_list = Vec::with_capacity(self.depth);
        let mut d_in = layers::fourier_dim(self.bands) + self.grid_channels;
        for _ in 0..self.depth {
            layer_list.push(layers::linear(d_in, self.width, 1.0, &mut rng, device));
            d_in = self.width;
        }
        // Δ = 0 at the start: G begins as the identity (an open gate with v = 0 when gated).
        let outputs = if self.gate { 3 } else { 2 };
        let bias = if self.gate {
            vec![1.0f32, 0.0, 0.0]
        } else {
            vec![0.0f32; 2]
        };
        let out = Linear {
            weight: layers::zeros([self.width, outputs], device),
            bias: Some(burn::module::Param::from_data(
                TensorData::new(bias, [outputs]),
                device,
            )),
        };
        Generator {
            encoder,
            film,
            grid,
            layers: layer_list,
            out,
            width: self.width,
            bands: self.bands,
            slope: self.slope,
            gate: self.gate,
            grid_channels: self.grid_channels,
        }
    }
}

/// `G(z, c)`; see the module docs for the architecture.
#[derive(Module, Debug)]
pub struct Generator {
    encoder: MaskEncoder,
    film: Linear,
    grid: Option<Linear>,
    layers: Vec<Linear>,
    out: Linear,
    width: usize,
    bands: usize,
    slope: f64,
    gate: bool,
    grid_channels: usize,
}

/// A batch of conditions as G uses them, one row per scene.
#[derive(Debug, Clone)]
pub struct GeneratorCondition {
    /// FiLM scales and shifts `[b, 2·depth·width]`.
    pub film: Tensor<2>,
    /// Feature grids `[b·37·30, grid_channels]` (see [`layers::bilinear`]), when configured.
    pub grid: Option<Tensor<2>>,
}

impl Generator {
    /// A batch of conditions `[b, 3, 32, 24]` (see [`condition::mask_batch`](super::condition::mask_batch)).
    pub fn condition(&self, masks: Tensor<4>) -> GeneratorCondition {
        let e = self.encoder.forward(masks); // [b, cond_dim]
        let grid = layers::grid_rows(self.grid.as_ref(), e.clone(), self.grid_channels);
        GeneratorCondition {
            film: self.film.forward(e),
            grid,
        }
    }

    /// `G(z, c)` for latents `z` `[n, 2]` of the scenes `slot` `[n]` (rows of `cond`) →
    /// `[n, 2]` in `[0, 1]`.
    pub fn forward(
        &self,
        z: Tensor<2>,
        cond: &GeneratorCondition,
        slot: Tensor<1, Int>,
    ) -> Tensor<2> {
        let w = self.width;
        let film = cond.film.clone().select(0, slot.clone());
        let mut h = layers::point_inputs(z.clone(), self.bands, cond.grid.clone(), slot);
        for (l, layer) in self.layers.iter().enumerate() {
            let gamma = film.clone().narrow(1, 2 * l * w, w).add_scalar(1.0);
            let beta = film.clone().narrow(1, 2 * l * w + w, w);
            h = leaky_relu(layer.forward(h).mul(gamma).add(beta), self.slope); // [n, width]
        }
        squash(z, offset(self.out.forward(h), self.gate))
    }

    /// The generator with one scene's condition folded in.
    pub fn scene(&self, mask: &Mask) -> SceneGenerator {
        SceneGenerator::new(self, mask)
    }
}

/// The offset `Δ` from the output layer's values: `relu(a) · v` for `[a, v1, v2]` when gated.
fn offset(out: Tensor<2>, gate: bool) -> Tensor<2> {
    if !gate {
        return out;
    }
    let a = burn::tensor::activation::relu(out.clone().narrow(1, 0, 1)); // [n, 1]
    out.narrow(1, 1, 2).mul(a)
}

/// `sigmoid(logit(z) + Δ)`.
fn squash(z: Tensor<2>, delta: Tensor<2>) -> Tensor<2> {
    let z = z.clamp(Z_EPS, 1.0 - Z_EPS);
    let logit = z.clone().log().sub(z.neg().add_scalar(1.0).log());
    sigmoid(logit.add(delta))
}

#[cfg(test)]
impl Generator {
    /// Randomises the output layer (a fresh generator is exactly the identity), for tests.
    pub(crate) fn perturb_output(mut self, seed: u64, scale: f64) -> Generator {
        use rand::Rng;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let device = self.out.weight.val().device();
        let outputs = self.out.weight.dims()[1];
        let mut bias: Vec<f32> = (0..outputs)
            .map(|_| rng.random_range(-scale..=scale) as f32)
            .collect();
        if self.gate {
            bias[0] += 2.0; // keep the gate open so that the perturbation shows
        }
        self.out = Linear {
            weight: layers::uniform([self.width, outputs], scale, &mut rng, &device),
            bias: Some(burn::module::Param::from_data(
                TensorData::new(bias, [outputs]),
                &device,
            )),
        };
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset;
    use crate::latent::{IdentityMap, LatentMap, cell_centres};
    use crate::metrics;

    pub(super) fn small() -> GeneratorConfig {
        GeneratorConfig::new()
            .with_width(16)
            .with_depth(2)
            .with_cond_dim(16)
            .with_channels([4, 4, 4])
    }

    #[test]
    fn a_fresh_generator_is_the_identity() {
        let g = small().init(3, &super::super::device());
        let mask = dataset::random_scene(1).mask();
        let z = cell_centres(37, 30);
        let got = g.scene(&mask).map(&z);
        let want = IdentityMap.map(&z);
        for (a, b) in got.iter().zip(&want) {
            assert!((*a - *b).abs().max_element() < 1e-3, "{a} vs {b}");
        }
        // And so it scores perfectly on the empty scene.
        let m = metrics::evaluate(&g.scene(&Mask::EMPTY), &Mask::EMPTY);
        assert_eq!((m.fp, m.fn_), (0, 0));
    }
}
