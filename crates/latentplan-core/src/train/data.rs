//! Training batches drawn from a fold's environments.
//!
//! Per step: `B` scenes uniformly from the training environments; per scene `S` free and `S`
//! colliding configurations and `S` latents `z ~ U[0, 1]²`. Configurations start from the
//! environment's 5° labels and are jittered uniformly within ±`jitter` degrees (a 5° grid
//! point's cell, for the default 2.5°), then relabelled exactly with [`CollisionChecker`]: a
//! draw that changes class is redrawn (up to [`RETRIES`] times, then the grid point itself is
//! used, whose label is exact). The jitter lets D see the boundaries at full resolution
//! instead of on the 5° grid.

use glam::DVec2;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::collision::CollisionChecker;
use crate::dataset::Environment;
use crate::kinematics::{self, Joints};
use crate::mask::Mask;

/// Redraws of a jittered configuration that changed class.
pub const RETRIES: usize = 4;

/// One environment prepared for sampling.
#[derive(Debug, Clone)]
pub struct SceneSampler {
    /// The obstacle mask.
    pub mask: Mask,
    checker: CollisionChecker,
    free: Vec<Joints>,
    colliding: Vec<Joints>,
}

impl SceneSampler {
    /// Prepares an environment: its checker and its free and colliding 5° grid points.
    pub fn new(env: &Environment) -> Self {
        let grid = env.labels.grid;
        let (mut free, mut colliding) = (Vec::new(), Vec::new());
        for (k, c) in env.labels.collides.iter().enumerate() {
            if *c {
                colliding.push(grid.point(k))
            } else {
                free.push(grid.point(k))
            }
        }
        SceneSampler {
            mask: env.mask,
            checker: CollisionChecker::new(&env.mask),
            free,
            colliding,
        }
    }

    /// Whether the scene has any free grid point (a scene without one cannot train G).
    pub fn has_free(&self) -> bool {
        !self.free.is_empty()
    }

    /// Whether the scene has any colliding grid point.
    pub fn has_colliding(&self) -> bool {
        !self.colliding.is_empty()
    }

    /// A normalised configuration of the wanted class (`colliding`), or `None` when the scene
    /// has no grid point of that class.
    pub fn sample(&self, colliding: bool, jitter: f64, rng: &mut ChaCha8Rng) -> Option<DVec2> {
        let pool = if colliding {
            &self.colliding
        } else {
            &self.free
        };
        if pool.is_empty() {
            return None;
        }
        let base = pool[rng.random_range(0..pool.len())];
        for _ in 0..RETRIES {
            let q = if jitter > 0.0 {
                let d = DVec2::new(
                    rng.random_range(-jitter..=jitter),
                    rng.random_range(-jitter..=jitter),
                );
                kinematics::clamp_to_limits(base + d)
            } else {
                base
            };
            if self.checker.collides(q) == colliding {
                return Some(kinematics::normalize(q));
            }
        }
        Some(kinematics::normalize(base))
    }
}

/// One step's samples, flattened; `*_scene[i]` is the batch slot (0..B) of sample `i`.
#[derive(Debug, Clone, Default)]
pub struct Batch {
    /// The batch's masks, one per slot.
    pub masks: Vec<Mask>,
    /// Latents, `S` per slot, slot-major.
    pub z: Vec<DVec2>,
    /// Free configurations (normalised), `S` per slot, slot-major.
    pub free: Vec<DVec2>,
    /// Colliding configurations (normalised), up to `S` per slot.
    pub colliding: Vec<DVec2>,
    /// Slot of each colliding configuration.
    pub colliding_scene: Vec<usize>,
}

/// Draws one batch of `scenes` slots with `per_scene` samples of each kind from `pool`
/// (indices into `samplers`; scenes without free points are skipped).
pub fn draw_batch(
    samplers: &[SceneSampler],
    pool: &[usize],
    scenes: usize,
    per_scene: usize,
    jitter: f64,
    rng: &mut ChaCha8Rng,
) -> Batch {
    let mut b = Batch::default();
    while b.masks.len() < scenes {
        let s = &samplers[pool[rng.random_range(0..pool.len())]];
        if !s.has_free() {
            continue;
        }
        let slot = b.masks.len();
        b.masks.push(s.mask);
        for _ in 0..per_scene {
            b.z.push(DVec2::new(rng.random::<f64>(), rng.random::<f64>()));
            b.free.push(
                s.sample(false, jitter, rng)
                    .expect("the scene should have free points"),
            );
            if let Some(c) = s.sample(true, jitter, rng) {
                b.colliding.push(c);
                b.colliding_scene.push(slot);
            }
        }
    }
    b
}
