//! Plain layers with seeded initialisation and the Fourier features of a point in `[0, 1]²`.
//!
//! Parameters are drawn from a caller's `ChaCha8Rng` rather than burn's global generator, so
//! that a model is a pure function of its seed (training is deterministic for a seed, and
//! parallel tests cannot disturb each other's initialisation).

use burn::module::{Module, Param};
use burn::nn::Linear;
use burn::tensor::module::conv2d;
use burn::tensor::ops::ConvOptions;
use burn::tensor::{Device, Int, Shape, Tensor, TensorData};
use rand::Rng;

/// The He-uniform bound `√(6 / fan_in)` (leaky ReLU with a small slope).
pub fn fan_in_bound(fan_in: usize) -> f64 {
    (6.0 / fan_in.max(1) as f64).sqrt()
}

/// A parameter with entries uniform in `[-bound, bound]`.
pub fn uniform<const D: usize>(
    shape: [usize; D],
    bound: f64,
    rng: &mut impl Rng,
    device: &Device,
) -> Param<Tensor<D>> {
    let n = shape.iter().product();
    let values: Vec<f32> = (0..n)
        .map(|_| rng.random_range(-bound..=bound) as f32)
        .collect();
    Param::from_data(TensorData::new(values, Shape::new(shape)), device)
}

/// A parameter of zeros.
pub fn zeros<const D: usize>(shape: [usize; D], device: &Device) -> Param<Tensor<D>> {
    Param::from_tensor(Tensor::zeros(shape, device))
}

/// A random unit vector (the power-iteration start).
pub fn unit_vector(n: usize, rng: &mut impl Rng, device: &Device) -> Tensor<1> {
    let mut v: Vec<f32> = (0..n).map(|_| rng.random_range(-1.0f32..=1.0)).collect();
    let norm = v.iter().map(|x| x * x).sum::<f32>().sqrt().max(1e-6);
    v.iter_mut().for_each(|x| *x /= norm);
    Tensor::from_data(TensorData::new(v, [n]), device)
}

/// A fully connected layer `[d_in, d_out]` with He-uniform weights and zero bias, scaled by `gain`.
pub fn linear(d_in: usize, d_out: usize, gain: f64, rng: &mut impl Rng, device: &Device) -> Linear {
    Linear {
        weight: uniform([d_in, d_out], gain * fan_in_bound(d_in), rng, device),
        bias: Some(zeros([d_out], device)),
    }
}

/// A plain 2-D convolution, `k × k`, with a stride and symmetric zero padding.
#[derive(Module, Debug)]
pub struct Conv {
    /// Kernel `[c_out, c_in, k, k]`.
    pub weight: Param<Tensor<4>>,
    /// Bias `[c_out]`.
    pub bias: Param<Tensor<1>>,
    /// Stride.
    pub stride: usize,
    /// Zero padding on every side.
    pub padding: usize,
}

impl Conv {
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
        Conv {
            weight: uniform([c_out, c_in, k, k], fan_in_bound(c_in * k * k), rng, device),
            bias: zeros([c_out], device),
            stride,
            padding,
        }
    }

    /// `[batch, c_in, h, w]` → `[batch, c_out, h', w']`.
    pub fn forward(&self, x: Tensor<4>) -> Tensor<4> {
        let options = ConvOptions::new([self.stride; 2], [self.padding; 2], [1, 1], 1);
        conv2d(x, self.weight.val(), Some(self.bias.val()), options)
    }
}

/// `leaky_relu(x, slope)` for `0 ≤ slope ≤ 1`, its values bit for bit but for the sign of a
/// zero, its gradient to rounding (`s·g + (g − s·g)` for `x > 0`, an ulp off `g` at times; at
/// exactly 0, `slope` here, 1 in burn's), as `r + (x − r) · slope` with
/// `r = relu(x)`: elementwise ops whose backward passes are as plain, where burn's own leaky ReLU
/// is a `mask_where` whose backward on the flex backend took a sixth of a refinement's time
/// (`perf`, 300 steps toward the chart on the landing scene).
pub fn leaky_relu_exact<const D: usize>(x: Tensor<D>, slope: f64) -> Tensor<D> {
    let r = burn::tensor::activation::relu(x.clone());
    r.clone().add(x.sub(r).mul_scalar(slope))
}

/// Fourier features of points `[n, 2]` in `[0, 1]²`: `[p, sin(π k p), cos(π k p)]` for
/// `k = 1..=bands`, shape `[n, 2 + 4·bands]`. They let a small MLP draw sharp boundaries.
pub fn fourier(p: Tensor<2>, bands: usize) -> Tensor<2> {
    if bands == 0 {
        return p;
    }
    let [n, _] = p.dims();
    let device = p.device();
    let freqs: Vec<f32> = (1..=bands)
        .map(|k| std::f32::consts::PI * k as f32)
        .collect();
    let freqs =
        Tensor::<1>::from_data(TensorData::new(freqs, [bands]), &device).reshape([1, 1, bands]);
    let angles = p.clone().unsqueeze_dim::<3>(2).mul(freqs); // [n, 2, bands]
    let sin = angles.clone().sin().reshape([n, 2 * bands]);
    let cos = angles.cos().reshape([n, 2 * bands]);
    Tensor::cat(vec![p, sin, cos], 1)
}

/// Number of Fourier features for `bands` bands.
pub fn fourier_dim(bands: usize) -> usize {
    2 + 4 * bands
}

/// Nodes of the condition feature grids along the square's two axes: 37 × 30, the 5° training
/// grid.
pub const GRID: [usize; 2] = [37, 30];

/// The dense head that turns a condition embedding (`cond_dim`) into a feature grid of
/// `channels` per [`GRID`] node; none when `channels` is 0.
pub fn grid_head(
    cond_dim: usize,
    channels: usize,
    rng: &mut impl Rng,
    device: &Device,
) -> Option<Linear> {
    (channels > 0).then(|| linear(cond_dim, GRID[0] * GRID[1] * channels, 0.5, rng, device))
}

/// The feature grids of a batch of embeddings `e` `[b, cond_dim]` through `head`, as
/// [`bilinear`] reads them: `[b·37·30, channels]`.
pub fn grid_rows(head: Option<&Linear>, e: Tensor<2>, channels: usize) -> Option<Tensor<2>> {
    let [b, _] = e.dims();
    head.map(|h| h.forward(e).reshape([b * GRID[0] * GRID[1], channels]))
}

/// The input of a conditioned MLP at points `p` `[n, 2]` of the scenes `slot`: Fourier features
/// of `p` and, when there are feature grids, their bilinear samples at `p`.
pub fn point_inputs(
    p: Tensor<2>,
    bands: usize,
    grid: Option<Tensor<2>>,
    slot: Tensor<1, Int>,
) -> Tensor<2> {
    let f = fourier(p.clone(), bands);
    match grid {
        Some(g) => Tensor::cat(vec![f, bilinear(g, GRID, p, slot)], 1),
        None => f,
    }
}

/// Bilinear samples of per-scene feature grids.
///
/// `grid` `[b·h·w, k]` holds scene `s`'s node `(i, j)` in row `s·h·w + i·w + j`; node `(i, j)`
/// sits at `p = (i / (h − 1), j / (w − 1))`. `p` `[n, 2]` are points in `[0, 1]²` and `slot`
/// `[n]` the scene of each point. Returns `[n, k]`, differentiable in `grid` and in `p`.
pub fn bilinear(
    grid: Tensor<2>,
    [h, w]: [usize; 2],
    p: Tensor<2>,
    slot: Tensor<1, Int>,
) -> Tensor<2> {
    let [n, _] = p.dims();
    let u = p
        .clone()
        .narrow(1, 0, 1)
        .clamp(0.0, 1.0)
        .mul_scalar((h - 1) as f64); // [n, 1]
    let v = p.narrow(1, 1, 1).clamp(0.0, 1.0).mul_scalar((w - 1) as f64);
    let i0 = u.clone().detach().floor().clamp(0.0, (h - 2) as f64);
    let j0 = v.clone().detach().floor().clamp(0.0, (w - 2) as f64);
    let fu = u.sub(i0.clone()); // [n, 1] in [0, 1]
    let fv = v.sub(j0.clone());
    let base = slot
        .reshape([n, 1])
        .mul_scalar((h * w) as i64)
        .add(i0.int().mul_scalar(w as i64))
        .add(j0.int());
    let row = |offset: usize| base.clone().add_scalar(offset as i64).reshape([n]);
    let g00 = grid.clone().select(0, row(0));
    let g01 = grid.clone().select(0, row(1));
    let g10 = grid.clone().select(0, row(w));
    let g11 = grid.select(0, row(w + 1));
    let gv = fv.clone().neg().add_scalar(1.0);
    let top = g00.mul(gv.clone()).add(g01.mul(fv.clone()));
    let bottom = g10.mul(gv).add(g11.mul(fv));
    top.mul(fu.clone().neg().add_scalar(1.0))
        .add(bottom.mul(fu))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(feature = "refine")]
    #[test]
    fn the_exact_leaky_relu_has_burns_values_to_the_bit_and_its_gradient_to_rounding() {
        let device = crate::model::device();
        let values: Vec<f32> = vec![-3.5, -1e-30, -0.0, 0.0, 1e-30, 0.7, 123.456, -7.25e3];
        let n = values.len();
        let pass = |exact: bool| {
            let x = Tensor::<1>::from_data(TensorData::new(values.clone(), [n]), &device)
                .autodiff()
                .require_grad();
            let y = if exact {
                leaky_relu_exact(x.clone(), 0.2)
            } else {
                burn::tensor::activation::leaky_relu(x.clone(), 0.2)
            };
            // Upstream gradients that do not round exactly.
            let weights = Tensor::<1>::from_data(
                TensorData::new(
                    (1..=n).map(|k| 0.1 + k as f32 / 3.0).collect::<Vec<_>>(),
                    [n],
                ),
                &device,
            );
            let grads = y.clone().mul(weights).sum().backward();
            let grad = x.grad(&grads).expect("a gradient");
            (
                y.into_data().try_to_vec::<f32>().expect("f32"),
                grad.into_data().try_to_vec::<f32>().expect("f32"),
            )
        };
        let (exact, burn) = (pass(true), pass(false));
        // Equal as numbers, bit for bit but for the sign of a zero (−0 gives +0 here), which
        // no later layer can tell apart.
        for (k, (a, b)) in exact.0.iter().zip(&burn.0).enumerate() {
            assert!(
                a == b && (*a != 0.0 || values[k] == 0.0),
                "at {}",
                values[k]
            );
            if *a != 0.0 {
                assert_eq!(a.to_bits(), b.to_bits(), "at {}", values[k]);
            }
        }
        // At exactly zero the two may pick either side's slope; elsewhere they agree to an ulp.
        for (k, (a, b)) in exact.1.iter().zip(&burn.1).enumerate() {
            if values[k] != 0.0 {
                assert!(
                    (a - b).abs() <= b.abs() * f32::EPSILON,
                    "at {}: {a} {b}",
                    values[k]
                );
            }
        }
    }

    #[test]
    fn bilinear_interpolates_each_scene_s_grid() {
        let device = Device::flex();
        // Two scenes, 2 × 3 grids, one channel: scene 0 holds i + 10 j, scene 1 holds 100.
        let mut values = Vec::new();
        for i in 0..2 {
            for j in 0..3 {
                values.push((i + 10 * j) as f32);
            }
        }
        values.extend([100.0f32; 6]);
        let grid = Tensor::<2>::from_data(TensorData::new(values, [12, 1]), &device);
        let p = Tensor::<2>::from_data(
            TensorData::new(vec![0.5f32, 0.25, 1.0, 1.0, 0.3, 0.9], [3, 2]),
            &device,
        );
        let slot = Tensor::<1, Int>::from_data(TensorData::new(vec![0i64, 0, 1], [3]), &device);
        let out = bilinear(grid, [2, 3], p, slot).into_data();
        let out = out.as_slice::<f32>().expect("f32");
        // (0.5, 0.25) → i = 0.5, j = 0.5 → 0.5 + 5; (1, 1) → i = 1, j = 2 → 21.
        assert!((out[0] - 5.5).abs() < 1e-5, "{out:?}");
        assert!((out[1] - 21.0).abs() < 1e-5, "{out:?}");
        assert!((out[2] - 100.0).abs() < 1e-4, "{out:?}");
    }
}
