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
//! - With `free_border` (off for the paper's model and the shipped one) a further ungated head
//!   `w` is added after the squash, `θ = clamp(sigmoid(logit(z) + Δ) + w, 0, 1)`: the squash
//!   keeps the latent square's border on the joint box's border, so a map without `w` must
//!   cover every C-space obstacle, while with it the border can follow the free piece's own
//!   boundary, as a chart's does (`crate::chart`). Training toward charts uses it
//!   (`TrainConfig::lambda_teacher`); it starts at zero, so the map is unchanged until trained.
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
    /// A free-border head `w` added after the squash (see the module docs), so that the
    /// square's border can leave the joint box's.
    #[config(default = false)]
    pub free_border: bool,
}

pub use super::layers::GRID;

impl Default for GeneratorConfig {
    fn default() -> Self {
        GeneratorConfig::new()
    }
}

impl GeneratorConfig {
    /// Reads an architecture as written in a model card or a training configuration, filling
    /// options it lacks (a file from before they existed, such as `free_border`) with their
    /// defaults; an option the architecture does not have is an error naming it.
    ///
    /// # Errors
    /// The option that is unknown or does not read.
    pub fn from_json(value: &serde_json::Value) -> Result<GeneratorConfig, String> {
        let mut filled = value.clone();
        let defaults = serde_json::to_value(GeneratorConfig::new()).map_err(|e| e.to_string())?;
        super::fill_defaults(&mut filled, &defaults, "")?;
        serde_json::from_value(filled).map_err(|e| e.to_string())
    }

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
        let border = self.free_border.then(|| zero_head(self.width, device));
        Generator {
            encoder,
            film,
            grid,
            layers: layer_list,
            out,
            border,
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
    /// The free-border head `w` ([`GeneratorConfig::free_border`]), added after the squash.
    border: Option<Linear>,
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
        let theta = squash(z, offset(self.out.forward(h.clone()), self.gate));
        match &self.border {
            Some(w) => theta.add(w.forward(h)).clamp(0.0, 1.0),
            None => theta,
        }
    }

    /// Whether G has a free-border head ([`GeneratorConfig::free_border`]).
    pub fn has_free_border(&self) -> bool {
        self.border.is_some()
    }

    /// The same generator with a free-border head (zero, so the same map until it is trained),
    /// to train a generator without one toward charts.
    pub fn with_free_border(self) -> Generator {
        if self.border.is_some() {
            return self;
        }
        let device = self.out.weight.device();
        Generator {
            border: Some(zero_head(self.width, &device)),
            ..self
        }
    }

    /// The generator with one scene's condition folded in.
    pub fn scene(&self, mask: &Mask) -> SceneGenerator {
        SceneGenerator::new(self, mask)
    }
}

/// A dense layer `width → 2` of zeros.
pub(super) fn zero_head(width: usize, device: &Device) -> Linear {
    Linear {
        weight: layers::zeros([width, 2], device),
        bias: Some(layers::zeros([2], device)),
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
    fn an_architecture_from_before_the_free_border_reads_without_it() {
        let mut v = serde_json::to_value(small().with_free_border(true)).expect("serialises");
        assert_eq!(
            GeneratorConfig::from_json(&v),
            Ok(small().with_free_border(true))
        );
        v.as_object_mut().expect("an object").remove("free_border");
        assert_eq!(GeneratorConfig::from_json(&v), Ok(small()));
        v["fre_border"] = serde_json::json!(true);
        let e = GeneratorConfig::from_json(&v).expect_err("a typo");
        assert!(e.contains("fre_border"), "{e}");
        // A free-border generator starts as the same map as one without the head.
        let device = super::super::device();
        let plain = small().init(3, &device).perturb_output(4, 0.5);
        let free = plain.clone().with_free_border();
        assert!(free.has_free_border() && !plain.has_free_border());
        let mask = dataset::random_scene(5).mask();
        let z = cell_centres(12, 9);
        assert_eq!(free.scene(&mask).map(&z), plain.scene(&mask).map(&z));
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
