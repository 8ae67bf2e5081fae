//! The cGAN of Ando et al. (2020): the generator `G(z, c)` and the discriminator `D(θ, c)`,
//! defined once here and used by training and inference alike.
//!
//! - [`Generator`] / [`GeneratorConfig`]: `G`, see [`generator`] for the architecture.
//! - [`SceneGenerator`]: `G` with one scene's condition folded in; a [`LatentMap`](crate::latent::LatentMap).
//! - [`Discriminator`] / [`DiscriminatorConfig`]: `D`, used only by training.
//! - [`shipped`]: the trained weights embedded in the binary.
//!
//! Everything runs on burn's `flex` CPU backend ([`device`]), natively and in wasm.

pub mod card;
pub mod condition;
pub mod discriminator;
pub(crate) mod gemm;
pub mod generator;
pub mod layers;
mod shipped;
pub mod source;
pub mod spectral;
pub mod yardstick;

pub use card::ModelCard;
pub use discriminator::{Discriminator, DiscriminatorConfig};
pub use generator::{Generator, GeneratorCondition, GeneratorConfig, SceneGenerator, SceneNet};
pub use shipped::{SHIPPED_WEIGHTS, shipped};
pub use source::MapSource;

/// Why a generator could not be loaded.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ModelError {
    /// The bytes are not a burnpack record.
    #[error("cannot decode the weights: {0}")]
    Decode(String),
    /// The record does not fit the architecture (a missing tensor or a shape mismatch).
    #[error("the weights do not fit the generator architecture: {0}")]
    Architecture(String),
}

/// Adds to the object `value` every key of `defaults` it lacks (recursively); a key of `value`
/// that `defaults` lacks is an error naming it (`path` prefixes the names). Configuration files
/// from before an option existed read with that option's default this way
/// ([`GeneratorConfig::from_json`], `TrainConfig::read`).
pub(crate) fn fill_defaults(
    value: &mut serde_json::Value,
    defaults: &serde_json::Value,
    path: &str,
) -> Result<(), String> {
    let (Some(v), Some(d)) = (value.as_object_mut(), defaults.as_object()) else {
        return Ok(());
    };
    if let Some(unknown) = v.keys().find(|k| !d.contains_key(*k)) {
        return Err(format!("unknown option `{path}{unknown}`"));
    }
    for (k, dv) in d {
        match v.get_mut(k) {
            Some(vv) => fill_defaults(vv, dv, &format!("{path}{k}."))?,
            None => {
                v.insert(k.clone(), dv.clone());
            }
        }
    }
    Ok(())
}

/// The inference device: burn's flex CPU backend.
pub fn device() -> burn::tensor::Device {
    burn::tensor::Device::flex()
}
