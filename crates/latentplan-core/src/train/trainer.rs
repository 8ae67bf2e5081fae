//! The two networks, their optimisers and the sampler state ([`Trainer`]), and one step's
//! figures ([`StepStats`]). The losses of a step are in [`super::losses`].

use burn::module::Module;
use burn::optim::{AdamConfig, ModuleOptimizer};
use burn::tensor::{Device, Int, Tensor, TensorData};
use glam::DVec2;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::TrainConfig;
use super::data::{self, SceneSampler};
use super::teachers::Teachers;
use crate::model::{Discriminator, Generator};

/// One step's losses and D's mean outputs (probabilities).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StepStats {
    /// The step just done (1-based).
    pub step: usize,
    /// D's loss.
    pub loss_d: f64,
    /// G's adversarial loss.
    pub loss_gan: f64,
    /// G's feature-matching loss.
    pub loss_fm: f64,
    /// G's identity loss (mean squared error in the normalised space).
    pub loss_identity: f64,
    /// D's collision term (its loss on colliding configurations).
    pub loss_collision: f64,
    /// Mean `D` on free configurations.
    pub d_free: f64,
    /// Mean `D` on generated configurations.
    pub d_fake: f64,
    /// Mean `D` on colliding configurations.
    pub d_colliding: f64,
    /// G's clearance loss (mean penetration of generated configurations, degrees).
    #[serde(default)]
    pub loss_clearance: f64,
    /// G's chart-teacher loss (mean squared distance to the teacher, normalised joints).
    #[serde(default)]
    pub loss_teacher: f64,
}

/// The two networks, their optimisers and the sampler state.
pub struct Trainer {
    /// The configuration.
    pub config: TrainConfig,
    /// The generator (on the training device).
    pub generator: Generator,
    /// The discriminator (on the training device).
    pub discriminator: Discriminator,
    pub(super) opt_g: ModuleOptimizer,
    pub(super) opt_d: ModuleOptimizer,
    /// Steps done.
    pub step: usize,
    pub(super) rng: ChaCha8Rng,
    pub(super) samplers: Vec<SceneSampler>,
    pub(super) pool: Vec<usize>,
    /// The scenes' chart teachers, built as batches draw them (with `lambda_teacher`).
    pub(super) teachers: Teachers,
    pub(super) device: Device,
    /// Seconds spent in sampling, G forward, D update and G update (for profiling).
    pub phase_s: [f64; 4],
}

pub(super) fn adam(c: &TrainConfig) -> ModuleOptimizer {
    AdamConfig::new()
        .with_beta_1(c.beta1)
        .with_beta_2(c.beta2)
        .with_epsilon(1e-8)
        .init()
}

pub(super) fn points(p: &[DVec2], device: &Device) -> Tensor<2> {
    let flat: Vec<f32> = p.iter().flat_map(|v| [v.x as f32, v.y as f32]).collect();
    Tensor::from_data(TensorData::new(flat, [p.len(), 2]), device)
}

pub(super) fn index(i: &[usize], device: &Device) -> Tensor<1, Int> {
    let v: Vec<i64> = i.iter().map(|&x| x as i64).collect();
    Tensor::from_data(TensorData::new(v, [i.len()]), device)
}

pub(super) fn scalar(t: Tensor<1>) -> f64 {
    f64::from(t.into_scalar::<f32>())
}

impl Trainer {
    /// A fresh run on `samplers` (one per data-set environment, then any mirrored and shifted
    /// training environments), training on the sampler indices in `pool`.
    pub fn new(
        config: TrainConfig,
        samplers: Vec<SceneSampler>,
        pool: Vec<usize>,
        device: Device,
    ) -> Trainer {
        let generator = config.generator.init(config.seed, &device);
        let discriminator = config
            .discriminator
            .init(config.seed.wrapping_add(1), &device);
        let rng = ChaCha8Rng::seed_from_u64(config.seed.wrapping_add(2));
        Trainer {
            opt_g: adam(&config),
            opt_d: adam(&config),
            config,
            generator,
            discriminator,
            step: 0,
            rng,
            teachers: Teachers::new(samplers.len()),
            samplers,
            pool,
            device,
            phase_s: [0.0; 4],
        }
    }

    /// The learning-rate factor at the current step (1, then a linear decay to 0).
    pub fn lr_factor(&self) -> f64 {
        let t = self.step as f64 / self.config.steps.max(1) as f64;
        let d = self.config.decay_from.clamp(0.0, 1.0);
        if t <= d || d >= 1.0 {
            1.0
        } else {
            ((1.0 - t) / (1.0 - d)).max(0.0)
        }
    }

    /// Draws a batch and does one D and one G update.
    pub fn step(&mut self) -> StepStats {
        let c = &self.config;
        let t0 = std::time::Instant::now();
        let batch = data::draw_batch(
            &self.samplers,
            &self.pool,
            c.scenes_per_batch,
            c.samples_per_scene,
            c.jitter_deg,
            &mut self.rng,
        );
        if c.lambda_teacher > 0.0 {
            self.teachers.prepare(&self.samplers, &batch.scenes);
        }
        self.phase_s[0] += t0.elapsed().as_secs_f64();
        let stats = self.update(&batch);
        self.step += 1;
        StepStats {
            step: self.step,
            ..stats
        }
    }

    /// Scenes whose chart teacher was built so far, and of them those with a chart.
    pub fn teachers_built(&self) -> (usize, usize) {
        self.teachers.built()
    }

    /// The generator in inference mode (no autodiff, batch norm on running statistics).
    pub fn inference_generator(&self) -> Generator {
        self.generator.valid()
    }
}
