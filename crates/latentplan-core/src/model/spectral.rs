//! Spectral normalisation (Miyato et al., 2018) by power iteration, which burn-nn lacks.
//!
//! A layer keeps its raw weight `W` as the trainable parameter and a running estimate `u` of
//! the leading left singular vector as a buffer. Every forward pass does one power-iteration
//! step with `W` detached, then divides `W` by `σ = vᵀ W u`, with the gradient flowing through
//! `W` only (as in the reference implementation).

use burn::module::{Module, Param, RunningState};
use burn::tensor::module::{conv2d, linear};
use burn::tensor::ops::ConvOptions;
use burn::tensor::{Device, Tensor};
use rand::Rng;

use super::layers as init;

/// Normalises `w` (`[rows, cols]`) by its estimated spectral norm, advancing `u` (`[cols]`).
fn normalise(w: Tensor<2>, u: &RunningState<Tensor<1>>) -> Tensor<2> {
    let device = w.device();
    let wd = w.clone().detach();
    let u0 = u.value_sync().to_device(&device).detach();
    // v = normalise(W u), u = normalise(Wᵀ v)
    let v = unit(wd.clone().matmul(u0.unsqueeze_dim(1)).squeeze_dim::<1>(1));
    let u1 = unit(
        wd.transpose()
            .matmul(v.clone().unsqueeze_dim(1))
            .squeeze_dim::<1>(1),
    );
    u.update(u1.clone().detach());
    let sigma = v
        .unsqueeze_dim::<2>(0)
        .matmul(w.clone())
        .matmul(u1.unsqueeze_dim(1)); // [1, 1]
    w.div(sigma.clamp_min(1e-8))
}

fn unit(x: Tensor<1>) -> Tensor<1> {
    let norm = x.clone().square().sum().sqrt().add_scalar(1e-12);
    x.div(norm)
}

/// A fully connected layer `y = x W / σ(W) + b` with `W` of shape `[d_in, d_out]`.
#[derive(Module, Debug)]
pub struct SnLinear {
    /// Raw weight `[d_in, d_out]`.
    pub weight: Param<Tensor<2>>,
    /// Bias `[d_out]`.
    pub bias: Param<Tensor<1>>,
    /// Power-iteration vector `[d_out]`.
    pub u: RunningState<Tensor<1>>,
}

impl SnLinear {
    /// A layer with uniform He-style initialisation drawn from `rng`.
    pub fn new(d_in: usize, d_out: usize, rng: &mut impl Rng, device: &Device) -> Self {
        SnLinear {
            weight: init::uniform([d_in, d_out], init::fan_in_bound(d_in), rng, device),
            bias: init::zeros([d_out], device),
            u: RunningState::new(init::unit_vector(d_out, rng, device)),
        }
    }

    /// `[.., d_in]` → `[.., d_out]`.
    pub fn forward<const D: usize>(&self, x: Tensor<D>) -> Tensor<D> {
        let w = normalise(self.weight.val(), &self.u);
        linear(x, w, Some(self.bias.val()))
    }
}

/// A 2-D convolution whose kernel, viewed as a `[c_out, c_in·k·k]` matrix, is spectrally
/// normalised.
#[derive(Module, Debug)]
pub struct SnConv2d {
    /// Raw kernel `[c_out, c_in, k, k]`.
    pub weight: Param<Tensor<4>>,
    /// Bias `[c_out]`.
    pub bias: Param<Tensor<1>>,
    /// Power-iteration vector `[c_in·k·k]`.
    pub u: RunningState<Tensor<1>>,
    /// Stride.
    pub stride: usize,
    /// Zero padding on every side.
    pub padding: usize,
}

impl SnConv2d {
    /// A `k × k` convolution from `c_in` to `c_out` channels.
    pub fn new(
        c_in: usize,
        c_out: usize,
        k: usize,
        stride: usize,
        padding: usize,
        rng: &mut impl Rng,
        device: &Device,
    ) -> Self {
        let fan_in = c_in * k * k;
        SnConv2d {
            weight: init::uniform([c_out, c_in, k, k], init::fan_in_bound(fan_in), rng, device),
            bias: init::zeros([c_out], device),
            u: RunningState::new(init::unit_vector(fan_in, rng, device)),
            stride,
            padding,
        }
    }

    /// `[batch, c_in, h, w]` → `[batch, c_out, h', w']`.
    pub fn forward(&self, x: Tensor<4>) -> Tensor<4> {
        let w = self.weight.val();
        let dims = w.dims();
        let w = normalise(w.reshape([dims[0], dims[1] * dims[2] * dims[3]]), &self.u).reshape(dims);
        let options = ConvOptions::new([self.stride; 2], [self.padding; 2], [1, 1], 1);
        conv2d(x, w, Some(self.bias.val()), options)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::tensor::TensorData;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// After enough power-iteration steps the normalised weight has spectral norm 1.
    #[test]
    fn power_iteration_finds_the_spectral_norm() {
        let device = Device::flex();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        // diag(3, 2) padded to 2 × 3: σ = 3.
        let layer = SnLinear {
            weight: Param::from_data(
                TensorData::new(vec![3.0f32, 0.0, 0.0, 0.0, 2.0, 0.0], [2, 3]),
                &device,
            ),
            bias: init::zeros([3], &device),
            u: RunningState::new(init::unit_vector(3, &mut rng, &device)),
        };
        for _ in 0..30 {
            layer.forward(Tensor::<2>::zeros([1, 2], &device));
        }
        let x = Tensor::<2>::from_data(TensorData::new(vec![1.0f32, 0.0], [1, 2]), &device);
        let y = layer.forward(x).into_data();
        let y = y.as_slice::<f32>().expect("f32 output");
        assert!((y[0] - 1.0).abs() < 1e-4, "{y:?}");
        assert!(y[1].abs() < 1e-6 && y[2].abs() < 1e-6, "{y:?}");
    }
}
