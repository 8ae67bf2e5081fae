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

use burn::config::Config;
use burn::module::{Module, Param};
use burn::nn::Linear;
use burn::tensor::activation::{leaky_relu, sigmoid};
use burn::tensor::{Device, Int, Tensor, TensorData};
use glam::DVec2;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::condition::{self, MaskEncoder};
use super::{ModelError, layers};
use crate::kinematics::{self, Joints};
use crate::latent::LatentMap;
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

/// Casts a module's float parameters to f16, except inside batch norm.
#[derive(Default)]
struct HalfWeights {
    /// How many batch-norm modules enclose the current parameter.
    in_batch_norm: usize,
}

impl burn::module::ModuleMapper for HalfWeights {
    fn enter_module(&mut self, _name: &str, container_type: &str) {
        if container_type == "Struct:BatchNorm" {
            self.in_batch_norm += 1;
        }
    }

    fn exit_module(&mut self, _name: &str, container_type: &str) {
        if container_type == "Struct:BatchNorm" {
            self.in_batch_norm -= 1;
        }
    }

    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        if self.in_batch_norm > 0 {
            param
        } else {
            param.map(|t| t.cast(burn::tensor::FloatDType::F16))
        }
    }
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
    /// Decodes burnpack bytes (as written by [`Generator::to_bytes`]) into the default
    /// architecture, [`GeneratorConfig::default`], on the CPU.
    pub fn from_bytes(bytes: &[u8]) -> Result<Generator, ModelError> {
        Generator::from_bytes_with(&GeneratorConfig::default(), bytes)
    }

    /// Decodes burnpack bytes into the architecture `config`, on the CPU.
    pub fn from_bytes_with(
        config: &GeneratorConfig,
        bytes: &[u8],
    ) -> Result<Generator, ModelError> {
        let record = burn::store::ModuleRecord::from_bytes(burn::tensor::Bytes::from_bytes_vec(
            bytes.to_vec(),
        ))
        .map_err(|e| ModelError::Decode(e.to_string()))?
        // Half-precision files (see `to_bytes_f16`) widen to the module's f32 on load.
        .cast_to_module_dtype();
        config
            .init(0, &super::device())
            .try_load_record(record)
            .map_err(|e| ModelError::Architecture(e.to_string()))
    }

    /// The weights as burnpack bytes (inference mode first, so that batch-norm statistics are
    /// current).
    pub fn to_bytes(&self) -> Result<Vec<u8>, ModelError> {
        let bytes = self
            .valid()
            .into_record()
            .into_bytes()
            .map_err(|e| ModelError::Decode(e.to_string()))?;
        Ok(bytes.to_vec())
    }

    /// The weights as burnpack bytes with every weight and bias in half precision (f16), half
    /// the size of [`Generator::to_bytes`]; batch norm's statistics stay f32 (a running
    /// variance can underflow f16). [`Generator::from_bytes`] reads either.
    pub fn to_bytes_f16(&self) -> Result<Vec<u8>, ModelError> {
        let bytes = self
            .valid()
            .map(&mut HalfWeights::default())
            .into_record()
            .into_bytes()
            .map_err(|e| ModelError::Decode(e.to_string()))?;
        Ok(bytes.to_vec())
    }

    /// A batch of conditions `[b, 3, 32, 24]` (see [`condition::mask_batch`]).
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

/// The generator for one fixed scene: its condition computed once and folded into per-layer
/// weights and biases, so mapping a batch of latents costs only the latent MLP.
///
/// Its network ([`SceneNet`]) is a burn module, so that it can be fine-tuned on its scene
/// (`crate::refine`). Beside G's (gated) output layer it has an ungated offset head `u`,
/// zero when folded from G: `Δ = relu(a) · v + u`. Where G's gate is closed, G is the identity
/// and passes no gradient; the offset head lets refinement move those latents too.
#[derive(Debug, Clone)]
pub struct SceneGenerator {
    net: SceneNet,
}

/// The network of a [`SceneGenerator`], a burn module (fine-tuned by `crate::refine`).
#[derive(Module, Debug)]
pub struct SceneNet {
    layers: Vec<Linear>,
    out: Linear,
    residual: Linear,
    grid: Option<Param<Tensor<2>>>,
    bands: usize,
    slope: f64,
    gate: bool,
}

impl SceneGenerator {
    /// Folds `mask`'s condition into `g` (run in inference mode).
    pub fn new(g: &Generator, mask: &Mask) -> SceneGenerator {
        let g = if g.devices().iter().any(Device::is_autodiff) {
            g.valid()
        } else {
            g.clone()
        };
        let device = g.devices().first().cloned().unwrap_or_else(super::device);
        let cond = g.condition(condition::mask_batch(&[mask], &device));
        let film = cond.film; // [1, P]
        let w = g.width;
        let layers = g
            .layers
            .iter()
            .enumerate()
            .map(|(l, layer)| {
                let scale = film.clone().narrow(1, 2 * l * w, w).add_scalar(1.0); // [1, w]
                let shift = film.clone().narrow(1, 2 * l * w + w, w);
                let weight = layer.weight.val().mul(scale.clone()); // [d_in, w]
                let bias = match &layer.bias {
                    Some(b) => b.val().unsqueeze_dim::<2>(0).mul(scale).add(shift),
                    None => shift,
                };
                Linear {
                    weight: Param::from_tensor(weight),
                    bias: Some(Param::from_tensor(bias.reshape([w]))),
                }
            })
            .collect();
        let net = SceneNet {
            layers,
            out: g.out.clone(),
            residual: Linear {
                weight: layers::zeros([w, 2], &device),
                bias: Some(layers::zeros([2], &device)),
            },
            grid: cond.grid.map(Param::from_tensor),
            bands: g.bands,
            slope: g.slope,
            gate: g.gate,
        };
        SceneGenerator { net }
    }

    /// The `[inputs, outputs]` of each dense layer a batch of latents passes through, in
    /// order (the hidden layers, then the output and offset heads): the matrix products of a
    /// map, for comparing it with a plain GEMM of the same shapes (`benches/ratio.rs`).
    pub fn layer_shapes(&self) -> Vec<[usize; 2]> {
        let net = &self.net;
        net.layers
            .iter()
            .chain([&net.out, &net.residual])
            .map(|l| l.weight.dims())
            .collect()
    }

    /// The network, for fine-tuning.
    pub fn net(&self) -> &SceneNet {
        &self.net
    }

    /// A scene generator from a (fine-tuned) network, run in inference mode.
    pub fn from_net(net: &SceneNet) -> SceneGenerator {
        SceneGenerator { net: net.valid() }
    }

    /// The same hidden features with the output silenced: exactly the identity map
    /// `θ = denormalize(z)`, a start for refinement where G's own map is collapsed.
    pub fn identity_like(&self) -> SceneGenerator {
        let silence = |l: &Linear, keep_first: bool| {
            let [d_in, d_out] = l.weight.dims();
            let device = l.weight.device();
            let mut bias = vec![0.0f32; d_out];
            if keep_first {
                bias[0] = 1.0; // an open gate over v = 0
            }
            Linear {
                weight: layers::zeros([d_in, d_out], &device),
                bias: Some(Param::from_data(TensorData::new(bias, [d_out]), &device)),
            }
        };
        let net = &self.net;
        SceneGenerator {
            net: SceneNet {
                out: silence(&net.out, net.gate),
                residual: silence(&net.residual, false),
                ..net.clone()
            },
        }
    }

    /// `[n, 2]` latents → `[n, 2]` normalised configurations.
    pub fn forward(&self, z: Tensor<2>) -> Tensor<2> {
        self.net.forward(z)
    }

    /// Maps latents to normalised configurations in one batch.
    pub fn map_normalized(&self, z: &[DVec2]) -> Vec<DVec2> {
        if z.is_empty() {
            return Vec::new();
        }
        let device = self.net.out.weight.device();
        let flat: Vec<f32> = z.iter().flat_map(|p| [p.x as f32, p.y as f32]).collect();
        let input = Tensor::<2>::from_data(TensorData::new(flat, [z.len(), 2]), &device);
        let out = self.forward(input).into_data();
        let values = out
            .as_slice::<f32>()
            .expect("the generator should output f32");
        values
            .chunks_exact(2)
            .map(|v| DVec2::new(f64::from(v[0]), f64::from(v[1])))
            .collect()
    }
}

impl SceneNet {
    /// `[n, 2]` latents → `[n, 2]` normalised configurations.
    pub fn forward(&self, z: Tensor<2>) -> Tensor<2> {
        let [n, _] = z.dims();
        let device = z.device();
        let slot = Tensor::<1, Int>::zeros([n], &device);
        let grid = self.grid.as_ref().map(Param::val);
        let mut h = layers::point_inputs(z.clone(), self.bands, grid, slot);
        for layer in &self.layers {
            h = leaky_relu(layer.forward(h), self.slope);
        }
        let delta = offset(self.out.forward(h.clone()), self.gate).add(self.residual.forward(h));
        squash(z, delta)
    }
}

impl LatentMap for SceneGenerator {
    fn map(&self, z: &[DVec2]) -> Vec<Joints> {
        self.map_normalized(z)
            .into_iter()
            .map(kinematics::denormalize)
            .collect()
    }
}

#[cfg(all(test, feature = "refine"))]
impl SceneGenerator {
    /// Adds a constant to the offset head's bias, for tests (`[-8, -8]` collapses the map onto
    /// the lower corner of joint space).
    pub(crate) fn with_constant_offset(mut self, offset: [f32; 2]) -> SceneGenerator {
        let device = self.net.residual.weight.device();
        self.net.residual.bias = Some(Param::from_data(
            TensorData::new(offset.to_vec(), [2]),
            &device,
        ));
        self
    }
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
    use crate::latent::{IdentityMap, cell_centres};
    use crate::metrics;

    fn small() -> GeneratorConfig {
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

    #[test]
    fn the_folded_scene_generator_equals_the_forward_pass() {
        let device = super::super::device();
        let g = small().init(4, &device).perturb_output(5, 0.5);
        let mask = dataset::random_scene(2).mask();
        let z = cell_centres(20, 15);
        let folded = g.scene(&mask).map_normalized(&z);
        let input = Tensor::<2>::from_data(
            TensorData::new(
                z.iter()
                    .flat_map(|p| [p.x as f32, p.y as f32])
                    .collect::<Vec<_>>(),
                [z.len(), 2],
            ),
            &device,
        );
        let cond = g.condition(condition::mask_batch(&[&mask], &device));
        let plain = g
            .forward(input, &cond, Tensor::<1, Int>::zeros([z.len()], &device))
            .into_data();
        let plain = plain.as_slice::<f32>().expect("f32 output");
        let mut moved = 0.0f64;
        for (k, p) in folded.iter().enumerate() {
            assert!(
                (p.x - f64::from(plain[2 * k])).abs() < 1e-5
                    && (p.y - f64::from(plain[2 * k + 1])).abs() < 1e-5
            );
            moved += (*p - z[k]).length();
        }
        assert!(
            moved / z.len() as f64 > 1e-3,
            "the perturbed generator should not be the identity"
        );
    }

    #[test]
    fn weights_round_trip_through_burnpack() {
        let g = small()
            .init(6, &super::super::device())
            .perturb_output(7, 0.5);
        let bytes = g.to_bytes().expect("encode");
        let back = Generator::from_bytes_with(&small(), &bytes).expect("decode");
        let mask = dataset::random_scene(3).mask();
        let z = cell_centres(9, 9);
        assert_eq!(g.scene(&mask).map(&z), back.scene(&mask).map(&z));
    }

    #[test]
    fn half_precision_weights_are_half_the_size_and_map_within_a_tenth_of_a_degree() {
        let g = small()
            .init(6, &super::super::device())
            .perturb_output(7, 0.5);
        let full = g.to_bytes().expect("encode");
        let half = g.to_bytes_f16().expect("encode f16");
        assert!(
            (half.len() as f64) < 0.6 * full.len() as f64,
            "{} of {} bytes",
            half.len(),
            full.len()
        );
        let back = Generator::from_bytes_with(&small(), &half).expect("decode f16");
        let mask = dataset::random_scene(3).mask();
        let z = cell_centres(16, 16);
        let (a, b) = (g.scene(&mask).map(&z), back.scene(&mask).map(&z));
        let worst = a
            .iter()
            .zip(&b)
            .map(|(p, q)| (*p - *q).abs().max_element())
            .fold(0.0, f64::max);
        assert!(worst > 0.0, "f16 should round something");
        assert!(worst < 0.1, "{worst}° apart");
        // Rounding again changes nothing: the decoded model's f16 file maps the same.
        let again = back.to_bytes_f16().expect("encode again");
        assert_eq!(again.len(), half.len());
        let twice = Generator::from_bytes_with(&small(), &again).expect("decode again");
        assert!(
            twice.scene(&mask).map(&z) == b,
            "f16 rounding should be idempotent"
        );
    }

    #[test]
    fn bad_weights_are_typed_errors() {
        assert!(matches!(
            Generator::from_bytes(b"not a burnpack file"),
            Err(ModelError::Decode(_))
        ));
        let bytes = small()
            .init(8, &super::super::device())
            .to_bytes()
            .expect("encode");
        let other = small().with_width(24);
        assert!(matches!(
            Generator::from_bytes_with(&other, &bytes),
            Err(ModelError::Architecture(_))
        ));
    }
}
