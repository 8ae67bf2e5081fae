//! Training batches drawn from a fold's environments.
//!
//! Per step: `B` scenes uniformly from the training environments (and their mirrored copies,
//! with `TrainConfig::mirror`); per scene `S` free and `S`
//! colliding configurations and `S` latents `z ~ U[0, 1]²`. Configurations start from the
//! environment's 5° labels and are jittered uniformly within ±`jitter` degrees (a 5° grid
//! point's cell, for the default 2.5°), then relabelled exactly with [`CollisionChecker`]: a
//! draw that changes class is redrawn (up to [`RETRIES`] times, then the grid point itself is
//! used, whose label is exact). The jitter lets D see the boundaries at full resolution
//! instead of on the 5° grid.
//!
//! The sampler can aim G at less than the whole free space ([`SceneSampler::with_target`]): with
//! a safety margin a configuration within the margin of a collision counts as colliding (the
//! 1° C-space grown by the margin, [`CSpace::dilated`]), and with `largest_component` only the
//! largest connected free component counts as free ([`CSpace::largest_component`]; with a piece
//! ratio below 1, also the components close to it in size, [`CSpace::main_components`]). The target
//! relabels the grid points and the jittered draws, so D sees everything outside it as fake
//! and the identity loss asks for it nowhere. G then trades coverage (IoU) for precision: a
//! continuous map of the latent square onto several separate components must cross the
//! obstacles between them, onto one it need not.

use glam::DVec2;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::collision::CollisionChecker;
use crate::cspace::{CSpace, JointGrid};
use crate::dataset::Environment;
use crate::field::JointField;
use crate::kinematics::{self, Joints};
use crate::mask::Mask;

/// Redraws of a jittered configuration that changed class.
pub const RETRIES: usize = 4;

/// The clearance loss's penetration stops growing this deep inside an obstacle (degrees).
pub const MAX_PENETRATION_DEG: f32 = 30.0;

/// One environment prepared for sampling.
#[derive(Debug, Clone)]
pub struct SceneSampler {
    /// The obstacle mask.
    pub mask: Mask,
    checker: CollisionChecker,
    /// The 1° C-space whose free points are G's target (`None`: the exact free space).
    target: Option<CSpace>,
    /// The penetration field of the clearance loss on the 1° grid (`None`: not used).
    penetration: Option<JointField>,
    free: Vec<Joints>,
    colliding: Vec<Joints>,
}

impl SceneSampler {
    /// Prepares an environment: its checker and its free and colliding 5° grid points.
    pub fn new(env: &Environment) -> Self {
        Self::with_margin(env, 0.0)
    }

    /// Like [`SceneSampler::new`], but configurations within `margin_deg` of a collision (on
    /// the 1° grid, see [`CSpace::dilated`]) count as colliding. A margin of 0 is exact.
    pub fn with_margin(env: &Environment, margin_deg: f64) -> Self {
        Self::with_target(env, margin_deg, None)
    }

    /// Like [`SceneSampler::with_margin`], and with `Some(ratio)` only the main components of
    /// the free space left by the margin count as free ([`CSpace::main_components`]: the
    /// largest and those with more than `ratio` times its points; `Some(1.0)`: the largest
    /// alone).
    pub fn with_target(env: &Environment, margin_deg: f64, pieces: Option<f64>) -> Self {
        let checker = CollisionChecker::new(&env.mask);
        let target = (margin_deg > 0.0 || pieces.is_some()).then(|| {
            let grown = CSpace::compute_with(&checker, JointGrid::EVALUATION).dilated(margin_deg);
            match pieces {
                Some(ratio) => grown.main_components(ratio),
                None => grown,
            }
        });
        let mut s = SceneSampler {
            mask: env.mask,
            checker,
            target,
            penetration: None,
            free: Vec::new(),
            colliding: Vec::new(),
        };
        let grid = env.labels.grid;
        for (k, c) in env.labels.collides.iter().enumerate() {
            let q = grid.point(k);
            if *c || s.off_target(q) {
                s.colliding.push(q)
            } else {
                s.free.push(q)
            }
        }
        s
    }

    /// Prepares the clearance loss: on the 1° grid, how far each point is from having
    /// `clearance_deg` of free space around it — `clearance − distance to the nearest
    /// collision` for free points (0 beyond the clearance), `clearance + distance to the
    /// nearest free point` inside C-space obstacles (degrees). With a target
    /// ([`SceneSampler::with_target`]) "free" means on target.
    pub fn with_clearance(mut self, clearance_deg: f64) -> Self {
        let cs = match &self.target {
            Some(t) => t.clone(),
            None => CSpace::compute_with(&self.checker, JointGrid::EVALUATION),
        };
        let c = clearance_deg as f32;
        let field = cs
            .distances()
            .iter()
            .zip(&cs.collides)
            .map(|(d, col)| {
                let d = d.min(MAX_PENETRATION_DEG);
                if *col { c + d } else { (c - d).max(0.0) }
            })
            .collect();
        self.penetration = Some(JointField::new(field));
        self
    }

    /// The penetration at `q` (normalised joints) and its gradient with respect to `q`
    /// (bilinear between the 1° grid points), or zeros without a clearance field.
    pub fn penetration(&self, q: DVec2) -> (f64, DVec2) {
        match &self.penetration {
            Some(field) => field.sample(q),
            None => (0.0, DVec2::ZERO),
        }
    }

    /// Whether `q` (degrees) lies off the target: within the safety margin of a collision or
    /// outside the largest free component (on the 1° grid).
    fn off_target(&self, q: Joints) -> bool {
        self.target
            .as_ref()
            .is_some_and(|t| t.collides[t.grid.nearest_index(q)])
    }

    /// The training label of `q` (degrees): colliding, or off the target.
    pub fn label(&self, q: Joints) -> bool {
        self.off_target(q) || self.checker.collides(q)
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
            if self.label(q) == colliding {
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
    /// The sampler (index into `samplers`) of each slot.
    pub scenes: Vec<usize>,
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
        let k = pool[rng.random_range(0..pool.len())];
        let s = &samplers[k];
        if !s.has_free() {
            continue;
        }
        let slot = b.masks.len();
        b.masks.push(s.mask);
        b.scenes.push(k);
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
