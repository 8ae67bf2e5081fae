//! Helpers of the training tests: a tiny configuration and a few random environments.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::TrainConfig;
use crate::dataset::{Environment, random_obstacles};
use crate::model::{DiscriminatorConfig, GeneratorConfig};

/// A configuration small enough for a test: tiny networks, small batches, one hold-out scene.
pub(super) fn tiny() -> TrainConfig {
    TrainConfig::new(0)
        .with_scenes_per_batch(4)
        .with_samples_per_scene(32)
        .with_eval_scenes(1)
        .with_generator(
            GeneratorConfig::new()
                .with_width(16)
                .with_depth(2)
                .with_cond_dim(16)
                .with_channels([4, 4, 4]),
        )
        .with_discriminator(
            DiscriminatorConfig::new()
                .with_width(32)
                .with_depth(2)
                .with_cond_dim(16)
                .with_channels([4, 4, 4]),
        )
}

/// The empty environment, then `n` random ones (seeded).
pub(super) fn envs(n: usize) -> Vec<Environment> {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    std::iter::once(Environment::new(Vec::new()))
        .chain((0..n).map(|_| Environment::new(random_obstacles(&mut rng))))
        .collect()
}
