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

#[cfg(test)]
mod tests {
    use super::super::testing::envs;
    use super::*;
    use crate::dataset::random_obstacles;
    use rand::SeedableRng;

    /// With `largest_component`, free draws come only from the largest free component, and
    /// the free points of the other components are drawn as colliding.
    #[test]
    fn the_largest_component_target_leaves_the_other_components_out() {
        use crate::collision::CollisionChecker;
        use crate::cspace::{CSpace, JointGrid};
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        // The first random environment whose free space splits into two sizeable components.
        let (env, exact) = std::iter::repeat_with(|| Environment::new(random_obstacles(&mut rng)))
            .take(500)
            .map(|e| {
                let c = CSpace::compute(&e.mask, JointGrid::EVALUATION);
                (e, c)
            })
            .find(|(_, c)| c.free_components().get(1).is_some_and(|s| s.len() >= 1_000))
            .expect("some random environment should split its free space");
        let largest = exact.largest_component();
        assert!(largest.free_count() < exact.free_count());
        let checker = CollisionChecker::new(&env.mask);
        let s = SceneSampler::with_target(&env, 0.0, Some(1.0));
        let on_target = |q: DVec2| !largest.collides[largest.grid.nearest_index(q)];
        let mut free_but_off_target = 0;
        for _ in 0..2_000 {
            let q = crate::kinematics::denormalize(s.sample(false, 2.5, &mut rng).expect("free"));
            assert!(
                !checker.collides(q) && on_target(q),
                "{q} is off the target"
            );
            let c = crate::kinematics::denormalize(s.sample(true, 2.5, &mut rng).expect("some"));
            assert!(checker.collides(c) || !on_target(c), "{c} is on the target");
            if !checker.collides(c) {
                free_but_off_target += 1;
            }
        }
        assert!(
            free_but_off_target > 0,
            "no draw came from the other components"
        );
        // Without the option the same scene's free draws reach the other components too.
        let all = SceneSampler::with_target(&env, 0.0, None);
        let reached = (0..2_000)
            .map(|_| {
                crate::kinematics::denormalize(all.sample(false, 2.5, &mut rng).expect("free"))
            })
            .any(|q| !on_target(q));
        assert!(reached);
    }

    /// With a safety margin, every free draw keeps that margin from the exact C-space (up to
    /// the 1° grid's rounding) and every draw labelled colliding is within it.
    #[test]
    fn a_margin_keeps_free_draws_away_from_collisions() {
        use crate::collision::CollisionChecker;
        use crate::cspace::{CSpace, JointGrid};
        let e = envs(4);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for env in &e[1..] {
            let exact = CSpace::compute(&env.mask, JointGrid::EVALUATION);
            let blocked: Vec<DVec2> = (0..exact.grid.len())
                .filter(|&k| exact.collides[k])
                .map(|k| exact.grid.point(k))
                .collect();
            let checker = CollisionChecker::new(&env.mask);
            let s = SceneSampler::with_margin(env, 3.0);
            let clearance = |q: DVec2| {
                blocked
                    .iter()
                    .map(|b| (*b - q).length())
                    .fold(f64::INFINITY, f64::min)
            };
            for _ in 0..200 {
                let q =
                    crate::kinematics::denormalize(s.sample(false, 2.5, &mut rng).expect("free"));
                assert!(!checker.collides(q), "a free draw collides at {q}");
                assert!(
                    clearance(q) > 3.0 - 0.75,
                    "{q} is only {:.2}° from a collision",
                    clearance(q)
                );
                if let Some(c) = s.sample(true, 2.5, &mut rng) {
                    let c = crate::kinematics::denormalize(c);
                    assert!(
                        checker.collides(c) || clearance(c) <= 3.0 + 0.75,
                        "{c} is far from any collision"
                    );
                }
            }
        }
    }

    /// The penetration field is zero with the clearance around it, positive inside C-space
    /// obstacles, and its gradient points into them (the loss descends out of them).
    #[test]
    fn the_penetration_field_grows_into_obstacles() {
        let e = envs(3);
        let checker = crate::collision::CollisionChecker::new(&e[1].mask);
        let s = SceneSampler::new(&e[1]).with_clearance(1.0);
        let grid = crate::cspace::JointGrid::EVALUATION;
        let mut inside = 0;
        for k in (0..grid.len()).step_by(7) {
            let q = grid.point(k);
            let (v, g) = s.penetration(crate::kinematics::normalize(q));
            if checker.collides(q) {
                assert!(v >= 1.0, "penetration {v} inside an obstacle at {q}");
                inside += 1;
                // One small step against the gradient lowers the penetration.
                let next = crate::kinematics::normalize(q) - g.normalize_or_zero() * 1e-3;
                if g.length() > 0.0 {
                    assert!(s.penetration(next).0 <= v + 1e-9, "descent at {q}");
                }
            }
        }
        assert!(inside > 0, "the scene should have C-space obstacles");
        // With a target, what is off it counts as obstacle: a 2° margin is penetrated by
        // 1° + the distance to the target's free points.
        let t = SceneSampler::with_target(&e[1], 2.0, None).with_clearance(1.0);
        let exact = crate::cspace::CSpace::compute(&e[1].mask, grid);
        let (i, j) = (1..grid.n1 - 1)
            .flat_map(|i| (1..grid.n2 - 1).map(move |j| (i, j)))
            .find(|&(i, j)| !exact.at(i, j) && exact.at(i + 1, j))
            .expect("a free point next to an obstacle");
        let near = crate::kinematics::normalize(grid.point(i * grid.n2 + j));
        // Without a target it is 1° from the obstacle: clear of the 1° clearance.
        assert_eq!(s.penetration(near).0, 0.0);
        assert!(t.penetration(near).0 >= 2.0, "{}", t.penetration(near).0);
        assert_eq!(
            SceneSampler::new(&e[0])
                .with_clearance(1.0)
                .penetration(DVec2::splat(0.5)),
            (0.0, DVec2::ZERO)
        );
    }
}
