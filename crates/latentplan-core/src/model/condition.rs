//! The condition `c`: a scene's 32 × 24 obstacle mask as a tensor, and the convolutional
//! feature extractors that turn it into an embedding (one for G with batch norm, one for D
//! with spectral norm).
//!
//! The input has three channels: occupancy, and the x and y coordinates of each cell's centre
//! scaled to about `[-1, 1]` (collision depends on where a cell is relative to the base, which
//! plain convolutions cannot see). The flattened raw mask is also fed to the dense layer, so
//! that the exact cell positions reach the embedding.

use burn::module::Module;
use burn::nn::{BatchNorm, BatchNormConfig, Linear};
use burn::tensor::activation::leaky_relu;
use burn::tensor::{Device, Tensor, TensorData};
use rand::Rng;

use super::layers::{self, Conv};
use super::spectral::{SnConv2d, SnLinear};
use crate::mask::{self, COLS, Mask, ROWS};

/// Input channels of the encoders.
pub const CHANNELS: usize = 3;
/// Spatial size after the two stride-2 convolutions.
const DOWN: usize = (ROWS / 4) * (COLS / 4);

/// Masks as a batch `[b, 3, 32, 24]` (occupancy, x, y).
pub fn mask_batch(masks: &[&Mask], device: &Device) -> Tensor<4> {
    let mut values = Vec::with_capacity(masks.len() * CHANNELS * ROWS * COLS);
    for m in masks {
        values.extend_from_slice(&m.to_f32());
        for _ in 0..ROWS {
            for c in 0..COLS {
                let x = mask::X_MIN + mask::CELL * (c as f64 + 0.5);
                values.push(((x - 0.5) / 1.5) as f32);
            }
        }
        for r in 0..ROWS {
            let y = mask::Y_MAX - mask::CELL * (r as f64 + 0.5);
            values.extend(std::iter::repeat_n((y / 2.0) as f32, COLS));
        }
    }
    Tensor::from_data(
        TensorData::new(values, [masks.len(), CHANNELS, ROWS, COLS]),
        device,
    )
}

/// The flattened occupancy channel `[b, 768]` of a [`mask_batch`].
fn occupancy(x: &Tensor<4>) -> Tensor<2> {
    let [b, _, _, _] = x.dims();
    x.clone().narrow(1, 0, 1).reshape([b, ROWS * COLS])
}

/// G's mask encoder: three convolutions with batch norm, then a dense layer with batch norm.
#[derive(Module, Debug)]
pub struct MaskEncoder {
    conv1: Conv,
    bn1: BatchNorm,
    conv2: Conv,
    bn2: BatchNorm,
    conv3: Conv,
    bn3: BatchNorm,
    fc: Linear,
    bn_fc: BatchNorm,
    slope: f64,
}

impl MaskEncoder {
    /// An encoder with conv widths `channels` and an embedding of `dim` values.
    pub fn new(
        channels: [usize; 3],
        dim: usize,
        slope: f64,
        rng: &mut impl Rng,
        device: &Device,
    ) -> Self {
        let [c1, c2, c3] = channels;
        MaskEncoder {
            conv1: Conv::new(CHANNELS, c1, 3, 1, 1, rng, device),
            bn1: BatchNormConfig::new(c1).init(device),
            conv2: Conv::new(c1, c2, 4, 2, 1, rng, device),
            bn2: BatchNormConfig::new(c2).init(device),
            conv3: Conv::new(c2, c3, 4, 2, 1, rng, device),
            bn3: BatchNormConfig::new(c3).init(device),
            fc: layers::linear(c3 * DOWN + ROWS * COLS, dim, 1.0, rng, device),
            bn_fc: BatchNormConfig::new(dim).init(device),
            slope,
        }
    }

    /// `[b, 3, 32, 24]` → `[b, dim]`.
    pub fn forward(&self, x: Tensor<4>) -> Tensor<2> {
        let raw = occupancy(&x);
        let act = |t: Tensor<4>| leaky_relu(t, self.slope);
        let h = act(self.bn1.forward(self.conv1.forward(x))); // [b, c1, 32, 24]
        let h = act(self.bn2.forward(self.conv2.forward(h))); // [b, c2, 16, 12]
        let h = act(self.bn3.forward(self.conv3.forward(h))); // [b, c3, 8, 6]
        let [b, c, hh, ww] = h.dims();
        let flat = Tensor::cat(vec![h.reshape([b, c * hh * ww]), raw], 1);
        leaky_relu(self.bn_fc.forward(self.fc.forward(flat)), self.slope) // [b, dim]
    }
}

/// D's mask encoder: the same shape with spectrally normalised layers and no batch norm.
#[derive(Module, Debug)]
pub struct SnMaskEncoder {
    conv1: SnConv2d,
    conv2: SnConv2d,
    conv3: SnConv2d,
    fc: SnLinear,
    slope: f64,
}

impl SnMaskEncoder {
    /// An encoder with conv widths `channels` and an embedding of `dim` values.
    pub fn new(
        channels: [usize; 3],
        dim: usize,
        slope: f64,
        rng: &mut impl Rng,
        device: &Device,
    ) -> Self {
        let [c1, c2, c3] = channels;
        SnMaskEncoder {
            conv1: SnConv2d::new(CHANNELS, c1, 3, 1, 1, rng, device),
            conv2: SnConv2d::new(c1, c2, 4, 2, 1, rng, device),
            conv3: SnConv2d::new(c2, c3, 4, 2, 1, rng, device),
            fc: SnLinear::new(c3 * DOWN + ROWS * COLS, dim, rng, device),
            slope,
        }
    }

    /// `[b, 3, 32, 24]` → `[b, dim]`.
    pub fn forward(&self, x: Tensor<4>) -> Tensor<2> {
        let raw = occupancy(&x);
        let act = |t: Tensor<4>| leaky_relu(t, self.slope);
        let h = act(self.conv1.forward(x));
        let h = act(self.conv2.forward(h));
        let h = act(self.conv3.forward(h));
        let [b, c, hh, ww] = h.dims();
        let flat = Tensor::cat(vec![h.reshape([b, c * hh * ww]), raw], 1);
        leaky_relu(self.fc.forward(flat), self.slope)
    }
}
