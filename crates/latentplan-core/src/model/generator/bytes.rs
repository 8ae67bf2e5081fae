//! The generator's weights as burnpack bytes: decoding into an architecture, encoding in f32
//! and in half precision (f16, batch norm's statistics kept f32).

use burn::module::{Module, Param};
use burn::tensor::Tensor;

use super::{Generator, GeneratorConfig};
use crate::model::ModelError;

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

impl Generator {
    /// Decodes burnpack bytes (as written by [`Generator::to_bytes`]) into the default
    /// architecture, [`GeneratorConfig::default`], or into it with a free-border head
    /// ([`GeneratorConfig::free_border`]) where the bytes hold one, on the CPU.
    pub fn from_bytes(bytes: &[u8]) -> Result<Generator, ModelError> {
        let plain = GeneratorConfig::default();
        Generator::from_bytes_with(&plain, bytes).or_else(|e| {
            Generator::from_bytes_with(&plain.with_free_border(true), bytes).map_err(|_| e)
        })
    }

    /// Decodes burnpack bytes into the architecture `config`, on the CPU.
    pub fn from_bytes_with(
        config: &GeneratorConfig,
        bytes: &[u8],
    ) -> Result<Generator, ModelError> {
        config
            .init(0, &crate::model::device())
            .try_load_record(Generator::record_of(bytes)?)
            .map_err(|e| ModelError::Architecture(e.to_string()))
    }

    /// The record of burnpack bytes, its tensors in the module's precision: half-precision files
    /// (see [`Generator::to_bytes_f16`]) widen to f32 on load.
    pub(crate) fn record_of(bytes: &[u8]) -> Result<burn::store::ModuleRecord, ModelError> {
        Ok(
            burn::store::ModuleRecord::from_bytes(burn::tensor::Bytes::from_bytes_vec(
                bytes.to_vec(),
            ))
            .map_err(|e| ModelError::Decode(e.to_string()))?
            .cast_to_module_dtype(),
        )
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
}

#[cfg(test)]
mod tests {
    use super::super::tests::small;
    use super::*;
    use crate::dataset;
    use crate::latent::{LatentMap, cell_centres};

    #[test]
    fn weights_round_trip_through_burnpack() {
        let g = small()
            .init(6, &crate::model::device())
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
            .init(6, &crate::model::device())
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

    /// The default architecture's bytes decode with or without a free-border head, each into
    /// its own.
    #[test]
    fn default_weights_decode_with_their_own_border_head() {
        let device = crate::model::device();
        let mask = crate::dataset::random_scene(3).mask();
        let z = crate::latent::cell_centres(9, 7);
        for free in [false, true] {
            let g = GeneratorConfig::default()
                .with_free_border(free)
                .init(6, &device)
                .perturb_output(2, 0.3);
            let back = Generator::from_bytes(&g.to_bytes().expect("encodes")).expect("decodes");
            assert_eq!(back.has_free_border(), free);
            assert_eq!(back.scene(&mask).map(&z), g.scene(&mask).map(&z));
        }
    }

    #[test]
    fn bad_weights_are_typed_errors() {
        assert!(matches!(
            Generator::from_bytes(b"not a burnpack file"),
            Err(ModelError::Decode(_))
        ));
        let bytes = small()
            .init(8, &crate::model::device())
            .to_bytes()
            .expect("encode");
        let other = small().with_width(24);
        assert!(matches!(
            Generator::from_bytes_with(&other, &bytes),
            Err(ModelError::Architecture(_))
        ));
    }
}
