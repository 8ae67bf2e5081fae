//! [`SceneGenerator`]: the generator with one scene's condition folded into its layers, a
//! [`LatentMap`]; its network [`SceneNet`] is a burn module that refinement fine-tunes.

use burn::module::{Module, Param};
use burn::nn::Linear;
use burn::tensor::{Device, Int, Tensor, TensorData};
use glam::DVec2;

use super::folded::FoldedMlp;
use super::{Generator, offset, squash, zero_head};
use crate::kinematics::{self, Joints};
use crate::latent::LatentMap;
use crate::mask::Mask;
use crate::model::{ModelError, condition, layers};

/// The generator for one fixed scene: its condition computed once and folded into per-layer
/// weights and biases, so mapping a batch of latents costs only the latent MLP.
///
/// Its network ([`SceneNet`]) is a burn module, so that it can be fine-tuned on its scene
/// (`crate::refine`). Beside G's (gated) output layer it has an ungated offset head `u`,
/// zero when folded from G: `Δ = relu(a) · v + u`. Where G's gate is closed, G is the identity
/// and passes no gradient; the offset head lets refinement move those latents too.
///
/// [`SceneGenerator::with_free_border`] adds a third head `w`, added *after* the squash:
/// `θ = sigmoid(logit(z) + Δ) + w`, clamped into the joint box (and placed in a frame of it,
/// `lo + span · θ` before the clamp, by [`SceneGenerator::with_frame`]). The squash keeps the
/// square's border on the joint box's border, so a map with it must cover every C-space
/// obstacle; with `w` the border can follow the free piece's own boundary, as a chart's does
/// ([`crate::chart`]), and refinement toward a chart can reach it.
#[derive(Debug, Clone)]
pub struct SceneGenerator {
    net: SceneNet,
    /// The same network as plain matrices, for [`SceneGenerator::map_normalized`].
    folded: FoldedMlp,
}

/// The network of a [`SceneGenerator`], a burn module (fine-tuned by `crate::refine`).
#[derive(Module, Debug)]
pub struct SceneNet {
    pub(super) layers: Vec<Linear>,
    pub(super) out: Linear,
    pub(super) residual: Linear,
    /// The free-border head `w` ([`SceneGenerator::with_free_border`]), added after the squash.
    pub(super) border: Option<Linear>,
    /// With a free-border head, the frame `[lo1, lo2, span1, span2]` (normalised) that the
    /// output is placed in, `θ = lo + span · (sigmoid(logit(z) + Δ) + w)`
    /// ([`SceneGenerator::with_frame`]); fixed, not trained.
    pub(super) frame: Option<Param<Tensor<1>>>,
    pub(super) grid: Option<Param<Tensor<2>>>,
    pub(super) bands: usize,
    pub(super) slope: f64,
    pub(super) gate: bool,
}

impl SceneGenerator {
    /// Folds `mask`'s condition into `g` (run in inference mode).
    pub fn new(g: &Generator, mask: &Mask) -> SceneGenerator {
        let g = if g.devices().iter().any(Device::is_autodiff) {
            g.valid()
        } else {
            g.clone()
        };
        let device = g
            .devices()
            .first()
            .cloned()
            .unwrap_or_else(crate::model::device);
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
            residual: zero_head(w, &device),
            border: g.border.clone(),
            frame: g.border.as_ref().map(|_| identity_frame(&device)),
            grid: cond.grid.map(Param::from_tensor),
            bands: g.bands,
            slope: g.slope,
            gate: g.gate,
        };
        SceneGenerator::wrap(net)
    }

    /// A scene generator over `net` (in inference mode).
    fn wrap(net: SceneNet) -> SceneGenerator {
        SceneGenerator {
            folded: FoldedMlp::new(&net),
            net,
        }
    }

    /// Latents per chunk of [`SceneGenerator::map_normalized`]: each chunk goes through the
    /// whole network before the next (`model::yardstick` times products chunked the same way).
    pub const MAP_CHUNK: usize = super::folded::CHUNK;

    /// The `[inputs, outputs]` of each matrix product [`SceneGenerator::map_normalized`] runs on
    /// a chunk of [`SceneGenerator::MAP_CHUNK`] latents: the hidden layers, then the output and
    /// offset heads fused into one product.
    pub fn map_shapes(&self) -> Vec<[usize; 2]> {
        self.folded.shapes()
    }

    /// The `[inputs, outputs]` of each dense layer a batch of latents passes through, in
    /// order (the hidden layers, then the output and offset heads as two layers, and a
    /// free-border head as a third): the network's
    /// layers, as burn's graph multiplies them; [`SceneGenerator::map_shapes`] are the fast
    /// path's products.
    pub fn layer_shapes(&self) -> Vec<[usize; 2]> {
        let net = &self.net;
        net.layers
            .iter()
            .chain([&net.out, &net.residual])
            .chain(net.border.iter())
            .map(|l| l.weight.dims())
            .collect()
    }

    /// The same map with a free-border head `w` (zero, so the same map until it is trained):
    /// `θ = sigmoid(logit(z) + Δ) + w`, clamped into the joint box, whose border can leave the
    /// joint box's border (see the type's docs). Refinement toward a chart starts here.
    pub fn with_free_border(&self) -> SceneGenerator {
        if self.net.border.is_some() {
            return self.clone();
        }
        let device = self.net.out.weight.device();
        let w = self.net.out.weight.dims()[0];
        SceneGenerator::wrap(SceneNet {
            border: Some(zero_head(w, &device)),
            frame: Some(identity_frame(&device)),
            ..self.net.clone()
        })
    }

    /// The map placed in the frame `lo + span · θ` of the joint box (normalised, each in
    /// `[0, 1]`), replacing any frame it had: the network's errors then scale with the frame,
    /// as a small piece's chart needs (an error of a fraction of a degree folds its latent
    /// cells). A map without a free-border head is given one first.
    pub fn with_frame(&self, lo: DVec2, span: DVec2) -> SceneGenerator {
        let net = self.with_free_border().net;
        let device = net.out.weight.device();
        let frame = [lo.x, lo.y, span.x, span.y].map(|v| v as f32).to_vec();
        SceneGenerator::wrap(SceneNet {
            frame: Some(Param::from_data(TensorData::new(frame, [4]), &device)),
            ..net
        })
    }

    /// The frame `(lo, span)` the map is placed in ([`SceneGenerator::with_frame`]); the whole
    /// box, `(0, 1)`, where none was set.
    pub fn frame(&self) -> (DVec2, DVec2) {
        self.folded.frame()
    }

    /// Whether the map has a free-border head ([`SceneGenerator::with_free_border`]).
    pub fn has_free_border(&self) -> bool {
        self.net.border.is_some()
    }

    /// The network, for fine-tuning.
    pub fn net(&self) -> &SceneNet {
        &self.net
    }

    /// A scene generator from a (fine-tuned) network, run in inference mode.
    pub fn from_net(net: &SceneNet) -> SceneGenerator {
        SceneGenerator::wrap(net.valid())
    }

    /// The network's weights as burnpack bytes, to move the map where it cannot go itself (a
    /// Web Worker's message); [`SceneGenerator::with_bytes`] reads them back.
    ///
    /// # Errors
    /// [`ModelError::Decode`] where burn cannot encode the record.
    pub fn to_bytes(&self) -> Result<Vec<u8>, ModelError> {
        let bytes = self
            .net
            .clone()
            .into_record()
            .into_bytes()
            .map_err(|e| ModelError::Decode(e.to_string()))?;
        Ok(bytes.to_vec())
    }

    /// This network with the weights of `bytes` ([`SceneGenerator::to_bytes`] of a network of
    /// the same architecture, e.g. this one refined), or of this network with a free-border
    /// head ([`SceneGenerator::with_free_border`]) where the bytes hold one and this network
    /// has none (this one refined toward a chart).
    ///
    /// # Errors
    /// [`ModelError::Decode`] for bytes that are not a burnpack record,
    /// [`ModelError::Architecture`] for a record of another architecture.
    pub fn with_bytes(&self, bytes: &[u8]) -> Result<SceneGenerator, ModelError> {
        let load = |net: SceneNet| {
            let record = burn::store::ModuleRecord::from_bytes(
                burn::tensor::Bytes::from_bytes_vec(bytes.to_vec()),
            )
            .map_err(|e| ModelError::Decode(e.to_string()))?;
            net.try_load_record(record)
                .map_err(|e| ModelError::Architecture(e.to_string()))
        };
        let net = load(self.net.clone()).or_else(|e| match e {
            ModelError::Architecture(_) if self.net.border.is_none() => {
                load(self.with_free_border().net).map_err(|_| e)
            }
            e => Err(e),
        })?;
        Ok(SceneGenerator::wrap(net))
    }

    /// The same hidden features with the output silenced: exactly the identity map
    /// `θ = denormalize(z)` (placed in the map's frame where it has one,
    /// [`SceneGenerator::with_frame`]), a start for refinement where G's own map is collapsed.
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
        SceneGenerator::wrap(SceneNet {
            out: silence(&net.out, net.gate),
            residual: silence(&net.residual, false),
            border: net.border.as_ref().map(|b| silence(b, false)),
            ..net.clone()
        })
    }

    /// `[n, 2]` latents → `[n, 2]` normalised configurations.
    pub fn forward(&self, z: Tensor<2>) -> Tensor<2> {
        self.net.forward(z)
    }

    /// Maps latents to normalised configurations: the network's forward pass on plain
    /// matrices, chunk by chunk (the same values as [`SceneGenerator::map_normalized_burn`] to
    /// 1e-5, and as [`SceneGenerator::forward`] but for a free-border head's clamp into the box;
    /// about four times as fast natively, `benches/ratio.rs`; `folded.rs`).
    pub fn map_normalized(&self, z: &[DVec2]) -> Vec<DVec2> {
        self.folded.map(z)
    }

    /// [`SceneGenerator::map_normalized`] through burn's graph ([`SceneGenerator::forward`]),
    /// the reference the fast path is tested and benchmarked against.
    pub fn map_normalized_burn(&self, z: &[DVec2]) -> Vec<DVec2> {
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
        let free = self.has_free_border();
        values
            .chunks_exact(2)
            .map(|v| {
                let q = DVec2::new(f64::from(v[0]), f64::from(v[1]));
                if free {
                    q.clamp(DVec2::ZERO, DVec2::ONE)
                } else {
                    q
                }
            })
            .collect()
    }
}

impl SceneNet {
    /// `[n, 2]` latents → `[n, 2]` normalised configurations (with a free-border head, not yet
    /// clamped into the joint box: refinement needs the gradient outside it too).
    pub fn forward(&self, z: Tensor<2>) -> Tensor<2> {
        let [n, _] = z.dims();
        let device = z.device();
        let slot = Tensor::<1, Int>::zeros([n], &device);
        let grid = self.grid.as_ref().map(Param::val);
        let mut h = layers::point_inputs(z.clone(), self.bands, grid, slot);
        for layer in &self.layers {
            h = layers::leaky_relu_exact(layer.forward(h), self.slope);
        }
        let delta =
            offset(self.out.forward(h.clone()), self.gate).add(self.residual.forward(h.clone()));
        let theta = squash(z, delta);
        let theta = match &self.border {
            Some(w) => theta.add(w.forward(h)),
            None => theta,
        };
        match &self.frame {
            Some(f) => {
                let f = f.val().detach();
                let lo = f.clone().narrow(0, 0, 2).unsqueeze_dim::<2>(0);
                let span = f.narrow(0, 2, 2).unsqueeze_dim::<2>(0);
                theta.mul(span).add(lo)
            }
            None => theta,
        }
    }
}

/// The frame of the whole box, `lo = 0`, `span = 1`.
fn identity_frame(device: &Device) -> Param<Tensor<1>> {
    Param::from_data(TensorData::new(vec![0.0f32, 0.0, 1.0, 1.0], [4]), device)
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
        SceneGenerator::wrap(self.net)
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::small;
    use super::*;
    use crate::dataset;
    use crate::latent::cell_centres;

    #[test]
    fn a_scene_generator_through_its_bytes_maps_the_same_and_bad_bytes_are_errors() {
        let device = crate::model::device();
        let g = small().init(4, &device).perturb_output(5, 0.5);
        let mask = dataset::random_scene(2).mask();
        let z = cell_centres(20, 15);
        let shipped = g.scene(&mask);
        let other = small().init(9, &device).perturb_output(3, 0.5).scene(&mask);
        let bytes = other.to_bytes().expect("encodes");
        let again = shipped.with_bytes(&bytes).expect("same architecture");
        assert_eq!(again.map_normalized(&z), other.map_normalized(&z));
        assert_ne!(again.map_normalized(&z), shipped.map_normalized(&z));
        assert!(matches!(
            shipped.with_bytes(b"not a burnpack record"),
            Err(ModelError::Decode(_))
        ));
    }

    #[test]
    fn a_map_refined_with_a_free_border_reads_back_into_the_shipped_maps_template() {
        let device = crate::model::device();
        let mask = dataset::random_scene(2).mask();
        let shipped = small().init(4, &device).perturb_output(5, 0.5).scene(&mask);
        // A free-border head that moves every pose, as refinement toward a chart leaves it.
        let freed = shipped.with_free_border();
        let [w, d] = freed.net.border.as_ref().expect("a head").weight.dims();
        let weight: Vec<f32> = (0..w * d).map(|k| 0.01 * (k % 7) as f32 - 0.03).collect();
        let mut net = freed.net.clone();
        net.border = Some(Linear {
            weight: Param::from_data(TensorData::new(weight, [w, d]), &device),
            bias: Some(Param::from_data(
                TensorData::new(vec![0.05f32, -0.02], [d]),
                &device,
            )),
        });
        let refined = SceneGenerator::wrap(net);
        let z = cell_centres(20, 15);
        assert_ne!(refined.map_normalized(&z), shipped.map_normalized(&z));
        let back = shipped
            .with_bytes(&refined.to_bytes().expect("encodes"))
            .expect("the head is read too");
        assert!(back.has_free_border());
        assert_eq!(back.map_normalized(&z), refined.map_normalized(&z));
    }

    #[test]
    fn a_framed_map_is_the_free_border_map_placed_in_its_frame_and_keeps_it_through_bytes() {
        let device = crate::model::device();
        let mask = dataset::random_scene(2).mask();
        let shipped = small().init(4, &device).perturb_output(5, 0.5).scene(&mask);
        assert_eq!(shipped.frame(), (DVec2::ZERO, DVec2::ONE));
        let (lo, span) = (DVec2::new(0.2, 0.1), DVec2::new(0.5, 0.25));
        let framed = shipped.with_frame(lo, span);
        assert!(framed.has_free_border());
        let (flo, fspan) = framed.frame();
        assert!((flo - lo).abs().max_element() < 1e-7 && (fspan - span).abs().max_element() < 1e-7);
        let z = cell_centres(20, 15);
        let free = shipped.with_free_border().map_normalized(&z);
        let placed = framed.map_normalized(&z);
        let burn = framed.map_normalized_burn(&z);
        for ((p, q), b) in free.iter().zip(&placed).zip(&burn) {
            assert!((lo + span * *p - *q).abs().max_element() < 1e-6, "{p} {q}");
            assert!((*q - *b).abs().max_element() < 1e-5, "{q} {b}");
        }
        let back = shipped
            .with_bytes(&framed.to_bytes().expect("encodes"))
            .expect("the frame is read too");
        assert_eq!(back.map_normalized(&z), placed);
        // A framed map framed again takes the new frame, not the product of the two.
        let again = framed
            .with_frame(DVec2::ZERO, DVec2::ONE)
            .map_normalized(&z);
        assert_eq!(again, free);
    }

    #[test]
    fn the_folded_scene_generator_equals_the_forward_pass() {
        let device = crate::model::device();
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
}
