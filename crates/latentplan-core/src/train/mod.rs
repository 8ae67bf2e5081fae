//! Training the cGAN (feature `train`): the paper's three losses on a fold of the data set.
//!
//! Per step (one batch from [`data::draw_batch`]):
//! 1. `G` maps the latents `z` and, for the identity loss, the free configurations `θ` (one
//!    forward pass over both, so batch norm sees one batch).
//! 2. `D` step, ascending eq. 2 + eq. 3: `log D(θ_free, c) + log(1 − D(G(z, c), c)) +
//!    λ_col · log(1 − D(θ_col, c))`, written as softplus losses on the logits.
//! 3. `G` step against the updated `D`: the non-saturating `−log D(G(z, c), c)` (eq. 2),
//!    feature matching (the mean of D's last hidden features over each scene's samples, real
//!    against generated), and eq. 4 `‖G(θ, c) − θ‖²` on free `θ` only.
//!
//! Both use Adam. Everything is a function of the seed: model initialisation, the batch
//! sampler and the order of operations; a run resumed from a checkpoint continues exactly.

pub mod data;
mod run;

use burn::config::Config;
use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::activation::{sigmoid, softplus};
use burn::tensor::{Device, Int, Tensor, TensorData};
use glam::DVec2;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

pub use run::{CHECKPOINT_DIR, EvalScene, LOG_FILE, RunEvent, TrainError, run};

use crate::model::condition::mask_batch;
use crate::model::{Discriminator, DiscriminatorConfig, Generator, GeneratorConfig};
use data::{Batch, SceneSampler};

/// The largest offset of [`TrainConfig::shifts`], workspace units per axis (two mask cells).
pub const SHIFT_MAX: f64 = 0.25;

/// Everything a training run depends on; saved beside the weights as `config.json`.
#[derive(Config, Debug, PartialEq)]
pub struct TrainConfig {
    /// Cross-validation fold (0..5).
    pub fold: usize,
    /// Seed of the initialisation and the sampler.
    #[config(default = 2020)]
    pub seed: u64,
    /// Optimisation steps.
    #[config(default = 20_000)]
    pub steps: usize,
    /// Scenes per batch (`B`).
    #[config(default = 32)]
    pub scenes_per_batch: usize,
    /// Latents, free and colliding configurations per scene (`S` each).
    #[config(default = 64)]
    pub samples_per_scene: usize,
    /// Jitter of the sampled configurations around their 5° grid points, degrees.
    #[config(default = 2.5)]
    pub jitter_deg: f64,
    /// Safety margin, degrees: configurations this close to a collision (on the 1° grid) count
    /// as colliding for D and are left out of the identity loss (0: the exact C-space).
    #[config(default = 0.0)]
    pub margin_deg: f64,
    /// Aim G at the largest connected component of the free space only (after the margin):
    /// free points in the other components count as colliding for D and are left out of the
    /// identity loss. Off: the whole free space, as in the paper.
    #[config(default = false)]
    pub largest_component: bool,
    /// With `largest_component`, also keep in G's target every other piece with more than
    /// this fraction of the largest's points ([`CSpace::main_components`]): where two pieces
    /// are close in size, which is the largest is hard to tell from the mask, and G is asked
    /// to cover both instead. 1: the largest piece alone. Below 1 it needs `largest_component`
    /// (training refuses it otherwise).
    ///
    /// [`CSpace::main_components`]: crate::cspace::CSpace::main_components
    #[config(default = 1.0)]
    pub piece_ratio: f64,
    /// Also train on every training environment mirrored about y = 0
    /// ([`crate::dataset::Environment::mirrored`]): twice the layouts from the same distribution, labelled
    /// exactly; the test environments stay unseen. Off: the paper's training set.
    #[config(default = false)]
    pub mirror: bool,
    /// Also train on up to this many copies of every training environment with obstacles (and,
    /// with `mirror`, of its mirror) with all obstacles shifted together by a random offset of up to
    /// [`SHIFT_MAX`] in x and y ([`crate::dataset::Environment::shifted`]; offsets that break
    /// the data set's rules are redrawn; a copy is left out if 32 draws all fail). Seeded by
    /// `seed`; the test environments stay unseen.
    /// 0: no shifted copies.
    #[config(default = 0)]
    pub shifts: usize,
    /// Weight of G's clearance loss: the mean penetration of its generated configurations
    /// into what is off G's target — the C-space obstacles, and with `margin_deg` or
    /// `largest_component` the margin and the other pieces too — grown by `clearance_deg`
    /// (degrees; 1° grid, see [`SceneSampler::with_clearance`]). 0: the paper's losses only.
    #[config(default = 0.0)]
    pub lambda_clearance: f64,
    /// The clearance the clearance loss asks of generated configurations, degrees.
    #[config(default = 1.0)]
    pub clearance_deg: f64,
    /// Adam learning rate of G.
    #[config(default = 1e-3)]
    pub lr_g: f64,
    /// Adam learning rate of D.
    #[config(default = 1e-3)]
    pub lr_d: f64,
    /// Adam β1.
    #[config(default = 0.5)]
    pub beta1: f32,
    /// Adam β2.
    #[config(default = 0.999)]
    pub beta2: f32,
    /// Fraction of the steps after which both learning rates decay linearly to zero.
    #[config(default = 0.7)]
    pub decay_from: f64,
    /// Weight of G's adversarial loss (eq. 2).
    #[config(default = 1.0)]
    pub lambda_gan: f64,
    /// Weight of the collision loss in D's objective (eq. 3).
    #[config(default = 1.0)]
    pub lambda_collision: f64,
    /// Weight of the identity loss (eq. 4).
    #[config(default = 10.0)]
    pub lambda_identity: f64,
    /// Weight of G's feature-matching loss.
    #[config(default = 1.0)]
    pub lambda_fm: f64,
    /// Steps between hold-out evaluations (and log rows with IoU).
    #[config(default = 500)]
    pub eval_every: usize,
    /// Held-out test-fold scenes evaluated during training.
    #[config(default = 8)]
    pub eval_scenes: usize,
    /// Steps between checkpoints.
    #[config(default = 1000)]
    pub checkpoint_every: usize,
    /// The generator's architecture.
    #[config(default = "GeneratorConfig::new()")]
    pub generator: GeneratorConfig,
    /// The discriminator's architecture.
    #[config(default = "DiscriminatorConfig::new()")]
    pub discriminator: DiscriminatorConfig,
}

impl TrainConfig {
    /// Reads a configuration written by [`Config::save`], filling options the file lacks
    /// (a file from before they existed) with their defaults. An option the configuration does
    /// not have is an error that names it, so a misspelt option is not silently dropped; so is
    /// a missing `fold`, which has no default. (The configuration holds numbers, arrays and
    /// nested structs only; a future enum or map field would need its own rule here.)
    pub fn read(path: &std::path::Path) -> Result<TrainConfig, String> {
        let text = std::fs::read_to_string(path).map_err(|e| e.to_string())?;
        let mut value: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| e.to_string())?;
        let fold = value
            .get("fold")
            .and_then(serde_json::Value::as_u64)
            .ok_or("the configuration has no `fold`")? as usize;
        let defaults = serde_json::to_value(TrainConfig::new(fold)).map_err(|e| e.to_string())?;
        fill_defaults(&mut value, &defaults, "")?;
        serde_json::from_value(value).map_err(|e| e.to_string())
    }
}

/// Adds to the object `value` every key of `defaults` it lacks (recursively); a key of `value`
/// that `defaults` lacks is an error.
fn fill_defaults(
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
}

/// The two networks, their optimisers and the sampler state.
pub struct Trainer {
    /// The configuration.
    pub config: TrainConfig,
    /// The generator (on the training device).
    pub generator: Generator,
    /// The discriminator (on the training device).
    pub discriminator: Discriminator,
    opt_g: ModuleOptimizer,
    opt_d: ModuleOptimizer,
    /// Steps done.
    pub step: usize,
    rng: ChaCha8Rng,
    samplers: Vec<SceneSampler>,
    pool: Vec<usize>,
    device: Device,
    /// Seconds spent in sampling, G forward, D update and G update (for profiling).
    pub phase_s: [f64; 4],
}

fn adam(c: &TrainConfig) -> ModuleOptimizer {
    AdamConfig::new()
        .with_beta_1(c.beta1)
        .with_beta_2(c.beta2)
        .with_epsilon(1e-8)
        .init()
}

fn points(p: &[DVec2], device: &Device) -> Tensor<2> {
    let flat: Vec<f32> = p.iter().flat_map(|v| [v.x as f32, v.y as f32]).collect();
    Tensor::from_data(TensorData::new(flat, [p.len(), 2]), device)
}

fn index(i: &[usize], device: &Device) -> Tensor<1, Int> {
    let v: Vec<i64> = i.iter().map(|&x| x as i64).collect();
    Tensor::from_data(TensorData::new(v, [i.len()]), device)
}

fn scalar(t: Tensor<1>) -> f64 {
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
        self.phase_s[0] += t0.elapsed().as_secs_f64();
        let stats = self.update(&batch);
        self.step += 1;
        StepStats {
            step: self.step,
            ..stats
        }
    }

    fn update(&mut self, b: &Batch) -> StepStats {
        let c = self.config.clone();
        let dev = self.device.clone();
        let (nb, s) = (b.masks.len(), c.samples_per_scene);
        let n = nb * s;
        let masks = mask_batch(&b.masks.iter().collect::<Vec<_>>(), &dev);
        let slots: Vec<usize> = (0..nb).flat_map(|i| std::iter::repeat_n(i, s)).collect();
        let slot_idx = index(&slots, &dev);
        let z = points(&b.z, &dev);
        let free = points(&b.free, &dev);

        // 1. G on latents and free configurations in one pass.
        let t = std::time::Instant::now();
        let cond_g = self.generator.condition(masks.clone());
        let both_idx = Tensor::cat(vec![slot_idx.clone(), slot_idx.clone()], 0);
        let out = self.generator.forward(
            Tensor::cat(vec![z, free.clone()], 0),
            &cond_g,
            both_idx.clone(),
        );
        let fake = out.clone().narrow(0, 0, n);
        let ident = out.narrow(0, n, n);
        let clearance = (c.lambda_clearance > 0.0).then(|| self.clearance_gradient(b, &fake));

        self.phase_s[1] += t.elapsed().as_secs_f64();

        // 2. D step.
        let t = std::time::Instant::now();
        let nc = b.colliding.len();
        let mut thetas = vec![free.clone(), fake.clone().detach()];
        let mut idx = vec![slot_idx.clone(), slot_idx.clone()];
        if nc > 0 {
            thetas.push(points(&b.colliding, &dev));
            idx.push(index(&b.colliding_scene, &dev));
        }
        let cond_d = self.discriminator.condition(masks.clone());
        let (logits, _) =
            self.discriminator
                .forward(Tensor::cat(thetas, 0), &cond_d, Tensor::cat(idx, 0));
        let l_free = logits.clone().narrow(0, 0, n);
        let l_fake = logits.clone().narrow(0, n, n);
        let loss_free = softplus(l_free.clone().neg(), 1.0).mean();
        let loss_fake = softplus(l_fake.clone(), 1.0).mean();
        let mut loss_d = loss_free.add(loss_fake);
        let mut stats = StepStats {
            d_free: scalar(sigmoid(l_free).mean().detach()),
            d_fake: scalar(sigmoid(l_fake).mean().detach()),
            ..StepStats::default()
        };
        if nc > 0 {
            let l_col = logits.narrow(0, 2 * n, nc);
            let loss_col = softplus(l_col.clone(), 1.0).mean();
            stats.loss_collision = scalar(loss_col.clone().detach());
            stats.d_colliding = scalar(sigmoid(l_col).mean().detach());
            loss_d = loss_d.add(loss_col.mul_scalar(c.lambda_collision));
        }
        stats.loss_d = scalar(loss_d.clone().detach());
        let grads = GradientsParams::from_grads(loss_d.backward(), &self.discriminator);
        let lr = self.lr_factor();
        self.discriminator = self
            .opt_d
            .step(c.lr_d * lr, self.discriminator.clone(), grads);

        self.phase_s[2] += t.elapsed().as_secs_f64();

        // 3. G step against the updated D (its parameters frozen for this pass).
        let t = std::time::Instant::now();
        let d = self.discriminator.clone().no_grad();
        let cond_d = d.condition(masks);
        let (logits, feats) = d.forward(
            Tensor::cat(vec![fake.clone(), free.clone()], 0),
            &cond_d,
            both_idx,
        );
        let loss_gan = softplus(logits.narrow(0, 0, n).neg(), 1.0).mean();
        let width = feats.dims()[1];
        let f_fake = feats
            .clone()
            .narrow(0, 0, n)
            .reshape([nb, s, width])
            .mean_dim(1);
        let f_real = feats
            .narrow(0, n, n)
            .detach()
            .reshape([nb, s, width])
            .mean_dim(1);
        let loss_fm = f_fake.sub(f_real).square().sum_dim(2).mean();
        let loss_id = ident.sub(free).square().sum_dim(1).mean();
        stats.loss_gan = scalar(loss_gan.clone().detach());
        stats.loss_fm = scalar(loss_fm.clone().detach());
        stats.loss_identity = scalar(loss_id.clone().detach());
        let mut loss_g = loss_gan
            .mul_scalar(c.lambda_gan)
            .add(loss_fm.mul_scalar(c.lambda_fm))
            .add(loss_id.mul_scalar(c.lambda_identity));
        if let Some((value, gradient)) = clearance {
            // d(mean penetration)/d(fake) is `gradient`, known from the field: the product's
            // gradient with respect to G's parameters is the clearance loss's.
            stats.loss_clearance = value;
            let surrogate = fake.mul(gradient).sum().div_scalar(n as f32);
            loss_g = loss_g.add(surrogate.mul_scalar(c.lambda_clearance));
        }
        let grads = GradientsParams::from_grads(loss_g.backward(), &self.generator);
        self.generator = self.opt_g.step(c.lr_g * lr, self.generator.clone(), grads);
        self.phase_s[3] += t.elapsed().as_secs_f64();
        stats
    }

    /// The clearance loss at G's generated configurations `fake` (normalised, `S` per slot of
    /// `b`): its value (mean penetration, degrees) and its gradient with respect to `fake`,
    /// read from each scene's penetration field.
    fn clearance_gradient(&self, b: &Batch, fake: &Tensor<2>) -> (f64, Tensor<2>) {
        let s = self.config.samples_per_scene;
        let values: Vec<f32> = fake
            .clone()
            .detach()
            .into_data()
            .try_to_vec::<f32>()
            .unwrap_or_default();
        let n = values.len() / 2;
        let mut total = 0.0;
        let mut grad = Vec::with_capacity(2 * n);
        for (i, q) in values.chunks_exact(2).enumerate() {
            let sampler = &self.samplers[b.scenes[i / s]];
            let (v, g) = sampler.penetration(DVec2::new(f64::from(q[0]), f64::from(q[1])));
            total += v;
            grad.extend([g.x as f32, g.y as f32]);
        }
        let gradient = Tensor::from_data(TensorData::new(grad, [n, 2]), &self.device);
        (total / n.max(1) as f64, gradient)
    }

    /// The generator in inference mode (no autodiff, batch norm on running statistics).
    pub fn inference_generator(&self) -> Generator {
        self.generator.valid()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::{Dataset, Environment, random_obstacles};
    use crate::latent::cell_centres;
    use crate::model::{SceneGenerator, device};

    fn tiny() -> TrainConfig {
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

    /// A configuration file from before an option existed loads with that option's default;
    /// an unknown option is an error naming it.
    #[test]
    fn config_files_fill_missing_options_and_reject_unknown_ones() {
        let dir = std::env::temp_dir().join(format!("lp-config-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("a temporary folder");
        let c = TrainConfig::new(2)
            .with_steps(123)
            .with_largest_component(true);
        let mut v = serde_json::to_value(&c).expect("a config serialises");
        let p = dir.join("full.json");
        std::fs::write(&p, v.to_string()).expect("a written file");
        assert_eq!(TrainConfig::read(&p).expect("the file loads"), c);
        let o = v.as_object_mut().expect("an object");
        o.remove("largest_component");
        o.remove("margin_deg");
        o["generator"]
            .as_object_mut()
            .expect("an object")
            .remove("gate");
        let p = dir.join("old.json");
        std::fs::write(&p, v.to_string()).expect("a written file");
        let old = TrainConfig::read(&p).expect("the file loads");
        assert_eq!(old, c.clone().with_largest_component(false));
        v["generator"]["gatee"] = serde_json::json!(true);
        let p = dir.join("typo.json");
        std::fs::write(&p, v.to_string()).expect("a written file");
        let e = TrainConfig::read(&p).expect_err("a typo is an error");
        assert!(e.contains("generator.gatee"), "{e}");
        v.as_object_mut().expect("an object").remove("fold");
        std::fs::write(&p, v.to_string()).expect("a written file");
        let e = TrainConfig::read(&p).expect_err("no fold is an error");
        assert!(e.contains("fold"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }

    /// `trained/config.json` loads (the README's reproduction command trains from it) and is
    /// the configuration the shipped model card records.
    #[test]
    fn the_shipped_configuration_loads_and_matches_its_model_card() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../trained");
        let config = TrainConfig::read(&root.join("config.json")).expect("trained/config.json");
        let card: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(root.join("model.json")).expect("trained/model.json"),
        )
        .expect("the model card is JSON");
        let p = std::env::temp_dir().join(format!("lp-card-config-{}.json", std::process::id()));
        std::fs::write(&p, card["training"].to_string()).expect("a written file");
        let recorded = TrainConfig::read(&p).expect("the card's configuration loads");
        std::fs::remove_file(&p).ok();
        assert_eq!(config, recorded);
        assert_eq!(config.steps, card["steps"]);
    }

    fn envs(n: usize) -> Vec<Environment> {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        std::iter::once(Environment::new(Vec::new()))
            .chain((0..n).map(|_| Environment::new(random_obstacles(&mut rng))))
            .collect()
    }

    fn mean_offset(g: &Generator, mask: &crate::mask::Mask) -> f64 {
        let z = cell_centres(24, 24);
        let out = SceneGenerator::new(g, mask).map_normalized(&z);
        out.iter()
            .zip(&z)
            .map(|(a, b)| (*a - *b).length())
            .sum::<f64>()
            / z.len() as f64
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

    /// With only the clearance loss, G moves its configurations out of the obstacles.
    #[test]
    fn the_clearance_loss_pulls_generated_points_out_of_obstacles() {
        let e = envs(4);
        let samplers = e
            .iter()
            .map(|x| SceneSampler::new(x).with_clearance(1.0))
            .collect();
        let config = tiny()
            .with_lambda_gan(0.0)
            .with_lambda_fm(0.0)
            .with_lambda_identity(0.0)
            .with_lambda_clearance(1.0)
            .with_steps(60)
            .with_lr_g(3e-3);
        let mut t = Trainer::new(config, samplers, (1..5).collect(), device().autodiff());
        let first: f64 = (0..5).map(|_| t.step().loss_clearance).sum::<f64>() / 5.0;
        for _ in 5..55 {
            t.step();
        }
        let last: f64 = (0..5).map(|_| t.step().loss_clearance).sum::<f64>() / 5.0;
        assert!(
            first > 0.1,
            "the scenes should start with penetration ({first:.3}°)"
        );
        assert!(
            last < 0.5 * first,
            "mean penetration {first:.3}° → {last:.3}°"
        );
    }

    /// With only the identity loss on the empty scene, a generator knocked off the identity
    /// is pulled back to it.
    #[test]
    fn the_identity_loss_pulls_g_to_the_identity_on_the_empty_scene() {
        let e = envs(0);
        let samplers = e.iter().map(SceneSampler::new).collect();
        let config = tiny()
            .with_lambda_gan(0.0)
            .with_lambda_fm(0.0)
            .with_steps(60)
            .with_lr_g(3e-3);
        let mut t = Trainer::new(config, samplers, vec![0], device().autodiff());
        t.generator = t.generator.clone().perturb_output(1, 0.8);
        let empty = crate::mask::Mask::EMPTY;
        let before = mean_offset(&t.inference_generator(), &empty);
        let first = t.step().loss_identity;
        let mut last = first;
        for _ in 1..60 {
            last = t.step().loss_identity;
        }
        let after = mean_offset(&t.inference_generator(), &empty);
        assert!(
            before > 0.05,
            "the perturbation should move G off the identity ({before})"
        );
        assert!(
            after < 0.25 * before,
            "mean |G(z) − z| {before:.4} → {after:.4}"
        );
        assert!(last < 0.1 * first, "identity loss {first:.5} → {last:.5}");
    }

    /// The full objective on a few scenes: D learns to tell colliding from free configurations
    /// (its loss and its output on colliding ones fall), and the identity loss stays small.
    #[test]
    fn the_losses_fall_in_a_smoke_run() {
        let e = envs(6);
        let samplers = e.iter().map(SceneSampler::new).collect();
        let steps = 80;
        let mut t = Trainer::new(
            tiny().with_steps(steps),
            samplers,
            (0..7).collect(),
            device().autodiff(),
        );
        let stats: Vec<StepStats> = (0..steps).map(|_| t.step()).collect();
        let mean = |r: std::ops::Range<usize>, f: fn(&StepStats) -> f64| {
            r.clone().map(|i| f(&stats[i])).sum::<f64>() / r.len() as f64
        };
        let (d0, d1) = (
            mean(0..10, |s| s.loss_d),
            mean(steps - 10..steps, |s| s.loss_d),
        );
        let (c0, c1) = (
            mean(0..10, |s| s.d_colliding),
            mean(steps - 10..steps, |s| s.d_colliding),
        );
        assert!(d1 < d0, "D loss {d0:.4} → {d1:.4}");
        assert!(c1 < c0, "D on colliding {c0:.4} → {c1:.4}");
        assert!(stats.iter().all(|s| s.loss_d.is_finite()
            && s.loss_gan.is_finite()
            && s.loss_identity.is_finite()));
        assert!(mean(steps - 10..steps, |s| s.loss_identity) < 0.05);
    }

    fn temp_dir(name: &str) -> std::path::PathBuf {
        let d =
            std::env::temp_dir().join(format!("latentplan-train-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    /// A run stopped at a checkpoint and resumed ends with the same weights as one that ran
    /// straight through (and two straight runs agree: training is deterministic for a seed).
    #[test]
    fn a_resumed_run_equals_a_straight_one() {
        let data = Dataset {
            seed: 0,
            environments: envs(1000),
        };
        let config = tiny()
            .with_steps(6)
            .with_checkpoint_every(3)
            .with_eval_every(3)
            .with_decay_from(1.0);
        let straight = temp_dir("straight");
        run(
            config.clone(),
            &data,
            &straight,
            false,
            device().autodiff(),
            |_| {},
        )
        .expect("straight run");
        let split = temp_dir("split");
        run(
            config.clone().with_steps(3),
            &data,
            &split,
            false,
            device().autodiff(),
            |_| {},
        )
        .expect("first half");
        // Pretend the first half was the full run's first half: same config, then resume.
        config.save(split.join("config.json")).expect("config");
        let s = run(
            config.clone(),
            &data,
            &split,
            true,
            device().autodiff(),
            |_| {},
        )
        .expect("resume");
        assert_eq!(s.steps, 6);
        let again = temp_dir("again");
        run(
            config.clone(),
            &data,
            &again,
            false,
            device().autodiff(),
            |_| {},
        )
        .expect("second straight run");
        let outputs = |dir: &std::path::Path| {
            let bytes = std::fs::read(dir.join("generator.bpk")).expect("weights");
            let g = Generator::from_bytes_with(&config.generator, &bytes).expect("decode");
            SceneGenerator::new(&g, &data.environments[3].mask)
                .map_normalized(&cell_centres(16, 16))
        };
        let (a, b, c) = (outputs(&straight), outputs(&again), outputs(&split));
        assert_eq!(a, b, "two straight runs differ");
        assert_eq!(a, c, "the resumed run differs from the straight one");
        let log = std::fs::read_to_string(split.join(LOG_FILE)).expect("log");
        assert!(log.lines().count() >= 3, "{log}");
        for d in [straight, again, split] {
            let _ = std::fs::remove_dir_all(d);
        }
    }
}
