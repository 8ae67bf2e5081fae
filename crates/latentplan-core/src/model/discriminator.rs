//! The discriminator `D(θ, c)`: is a normalised configuration a collision-free sample of the
//! scene `c` (real) or generated or colliding (fake)? Used by training only.
//!
//! # Architecture
//! - The condition: [`SnMaskEncoder`] (spectrally normalised convolutions and dense layer) gives
//!   an embedding `e(c)`; a dense layer turns it into FiLM scales and shifts for every hidden
//!   layer, another into a projection vector `p(c)`.
//! - The configuration path: Fourier features of `θ`, then `depth` spectrally normalised dense
//!   layers of `width` units with FiLM and leaky ReLU, giving features `f(θ, c)` (what the
//!   generator's feature-matching loss compares).
//! - The output logit `ψ(f) + ⟨p(c), f⟩`: a projection discriminator (Miyato & Koyama, 2018).
//!   Whether a configuration collides is an OR over occupied cells, which a sum over the
//!   condition's cells times features of `θ` expresses directly.

use burn::config::Config;
use burn::module::Module;
use burn::nn::Linear;
use burn::tensor::activation::leaky_relu;
use burn::tensor::{Device, Int, Tensor};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::condition::SnMaskEncoder;
use super::layers;
use super::spectral::SnLinear;

/// The discriminator's architecture.
#[derive(Config, Debug, PartialEq)]
pub struct DiscriminatorConfig {
    /// Units per hidden layer.
    #[config(default = 128)]
    pub width: usize,
    /// Hidden layers.
    #[config(default = 3)]
    pub depth: usize,
    /// Fourier bands of the configuration features.
    #[config(default = 8)]
    pub bands: usize,
    /// Size of the condition embedding.
    #[config(default = 128)]
    pub cond_dim: usize,
    /// Channels of the three mask convolutions.
    #[config(default = "[8, 16, 16]")]
    pub channels: [usize; 3],
    /// Negative slope of the leaky ReLUs.
    #[config(default = 0.2)]
    pub slope: f64,
    /// Channels of the condition's feature grid over joint space (0: none), sampled
    /// bilinearly at `θ` like G's.
    #[config(default = 4)]
    pub grid_channels: usize,
}

impl Default for DiscriminatorConfig {
    fn default() -> Self {
        DiscriminatorConfig::new()
    }
}

impl DiscriminatorConfig {
    /// A freshly initialised discriminator, a pure function of `seed`.
    pub fn init(&self, seed: u64, device: &Device) -> Discriminator {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let encoder =
            SnMaskEncoder::new(self.channels, self.cond_dim, self.slope, &mut rng, device);
        let film = layers::linear(
            self.cond_dim,
            2 * self.depth * self.width,
            0.1,
            &mut rng,
            device,
        );
        let proj = layers::linear(self.cond_dim, self.width, 0.5, &mut rng, device);
        let grid = layers::grid_head(self.cond_dim, self.grid_channels, &mut rng, device);
        let mut hidden = Vec::with_capacity(self.depth);
        let mut d_in = layers::fourier_dim(self.bands) + self.grid_channels;
        for _ in 0..self.depth {
            hidden.push(SnLinear::new(d_in, self.width, &mut rng, device));
            d_in = self.width;
        }
        let out = SnLinear::new(self.width, 1, &mut rng, device);
        Discriminator {
            encoder,
            film,
            proj,
            grid,
            layers: hidden,
            out,
            width: self.width,
            bands: self.bands,
            slope: self.slope,
            grid_channels: self.grid_channels,
        }
    }
}

/// One batch of conditions, embedded, one row per scene.
#[derive(Debug, Clone)]
pub struct DiscriminatorCondition {
    /// FiLM scales and shifts `[b, 2·depth·width]`.
    pub film: Tensor<2>,
    /// Projection vectors `[b, width]`.
    pub proj: Tensor<2>,
    /// Feature grids `[b·37·30, grid_channels]`, when configured.
    pub grid: Option<Tensor<2>>,
}

/// `D(θ, c)`; see the module docs.
#[derive(Module, Debug)]
pub struct Discriminator {
    encoder: SnMaskEncoder,
    film: Linear,
    proj: Linear,
    grid: Option<Linear>,
    layers: Vec<SnLinear>,
    out: SnLinear,
    width: usize,
    bands: usize,
    slope: f64,
    grid_channels: usize,
}

impl Discriminator {
    /// Embeds a batch of conditions `[b, 3, 32, 24]`.
    pub fn condition(&self, masks: Tensor<4>) -> DiscriminatorCondition {
        let e = self.encoder.forward(masks);
        let grid = layers::grid_rows(self.grid.as_ref(), e.clone(), self.grid_channels);
        DiscriminatorCondition {
            film: self.film.forward(e.clone()),
            proj: self.proj.forward(e),
            grid,
        }
    }

    /// Logits `[n]` and features `[n, width]` of configurations `theta` `[n, 2]` of the scenes
    /// `slot` `[n]` (rows of `cond`).
    pub fn forward(
        &self,
        theta: Tensor<2>,
        cond: &DiscriminatorCondition,
        slot: Tensor<1, Int>,
    ) -> (Tensor<1>, Tensor<2>) {
        let w = self.width;
        let film = cond.film.clone().select(0, slot.clone());
        let proj = cond.proj.clone().select(0, slot.clone());
        let mut h = layers::point_inputs(theta, self.bands, cond.grid.clone(), slot);
        for (l, layer) in self.layers.iter().enumerate() {
            let gamma = film.clone().narrow(1, 2 * l * w, w).add_scalar(1.0);
            let beta = film.clone().narrow(1, 2 * l * w + w, w);
            h = leaky_relu(layer.forward(h).mul(gamma).add(beta), self.slope); // [n, width]
        }
        let logit = self
            .out
            .forward(h.clone())
            .add(h.clone().mul(proj).sum_dim(1)); // [n, 1]
        (logit.squeeze_dim(1), h)
    }
}
