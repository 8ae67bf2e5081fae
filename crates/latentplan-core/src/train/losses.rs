//! The losses of one training step (see the [module docs](super)): `G` on the latents and the
//! free configurations in one pass, then the `D` step (eq. 2 + eq. 3) and the `G` step against
//! the updated `D` (adversarial, feature matching, identity and the optional clearance loss).

use burn::module::Module;
use burn::optim::GradientsParams;
use burn::tensor::activation::{sigmoid, softplus};
use burn::tensor::{Tensor, TensorData};
use glam::DVec2;

use super::data::Batch;
use super::trainer::{index, points, scalar};
use super::{StepStats, Trainer};
use crate::model::condition::mask_batch;

impl Trainer {
    /// One D and one G update on the batch `b`; the figures of the step (its `step` is 0).
    pub(super) fn update(&mut self, b: &Batch) -> StepStats {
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
            let surrogate = fake.clone().mul(gradient).sum().div_scalar(n as f32);
            loss_g = loss_g.add(surrogate.mul_scalar(c.lambda_clearance));
        }
        if c.lambda_teacher > 0.0 {
            let loss_t = self.teacher_loss(b, fake);
            stats.loss_teacher = scalar(loss_t.clone().detach());
            loss_g = loss_g.add(loss_t.mul_scalar(c.lambda_teacher));
        }
        let grads = GradientsParams::from_grads(loss_g.backward(), &self.generator);
        self.generator = self.opt_g.step(c.lr_g * lr, self.generator.clone(), grads);
        self.phase_s[3] += t.elapsed().as_secs_f64();
        stats
    }

    /// The chart-teacher loss of G's generated configurations `fake` (normalised, `S` per slot
    /// of `b`): the mean squared distance to the scenes' teachers at the batch's latents, over
    /// the rows whose scene has a chart.
    fn teacher_loss(&self, b: &Batch, fake: Tensor<2>) -> Tensor<1> {
        let s = self.config.samples_per_scene;
        let mut target = Vec::with_capacity(2 * b.z.len());
        let mut weight = Vec::with_capacity(b.z.len());
        for (i, &z) in b.z.iter().enumerate() {
            match self.teachers.at(b.scenes[i / s], z) {
                Some(q) => {
                    target.extend([q.x as f32, q.y as f32]);
                    weight.push(1.0f32);
                }
                None => {
                    target.extend([z.x as f32, z.y as f32]);
                    weight.push(0.0);
                }
            }
        }
        let n = weight.len();
        let count = weight.iter().filter(|&&w| w > 0.0).count();
        let target = Tensor::<2>::from_data(TensorData::new(target, [n, 2]), &self.device);
        let weight = Tensor::<2>::from_data(TensorData::new(weight, [n, 1]), &self.device);
        fake.sub(target)
            .square()
            .sum_dim(1)
            .mul(weight)
            .sum()
            .div_scalar(count.max(1) as f32)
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
}

#[cfg(test)]
mod tests {
    use super::super::data::SceneSampler;
    use super::super::testing::{envs, tiny};
    use super::*;
    use crate::latent::cell_centres;
    use crate::model::{Generator, SceneGenerator, device};

    fn mean_offset(g: &Generator, mask: &crate::mask::Mask) -> f64 {
        let z = cell_centres(24, 24);
        let out = SceneGenerator::new(g, mask).map_normalized(&z);
        out.iter()
            .zip(&z)
            .map(|(a, b)| (*a - *b).length())
            .sum::<f64>()
            / z.len() as f64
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

    /// With only the chart-teacher loss, a free-border G moves toward the scenes' charts: the
    /// latent square's border leaves the joint box's where the chart's runs along obstacles,
    /// and the mean distance to the teacher falls.
    #[test]
    fn the_chart_teacher_pulls_a_free_border_g_toward_the_charts() {
        let e = envs(3);
        let samplers: Vec<SceneSampler> = e.iter().map(SceneSampler::new).collect();
        let mut config = tiny()
            .with_lambda_gan(0.0)
            .with_lambda_fm(0.0)
            .with_lambda_identity(0.0)
            .with_lambda_teacher(1.0)
            .with_steps(120)
            .with_decay_from(1.0)
            .with_lr_g(3e-3);
        config.generator = config.generator.with_free_border(true);
        let mut t = Trainer::new(config, samplers, (1..4).collect(), device().autodiff());
        let first: f64 = (0..5).map(|_| t.step().loss_teacher).sum::<f64>() / 5.0;
        for _ in 5..115 {
            t.step();
        }
        let last: f64 = (0..5).map(|_| t.step().loss_teacher).sum::<f64>() / 5.0;
        assert_eq!(t.teachers_built(), (3, 3), "each scene's chart, once");
        assert!(
            first > 1e-3,
            "G starts as the identity, off the charts ({first:.5})"
        );
        assert!(last < 0.5 * first, "teacher loss {first:.5} → {last:.5}");
        // The free-border head moved the square's border: some border latent now maps inside
        // the joint box, which the squash alone keeps on its border.
        let g = t.inference_generator();
        let border: Vec<DVec2> = (0..=20)
            .map(|k| DVec2::new(k as f64 / 20.0, 1e-4))
            .collect();
        let inside = e[1..]
            .iter()
            .flat_map(|env| SceneGenerator::new(&g, &env.mask).map_normalized(&border))
            .filter(|q| q.y > 0.01)
            .count();
        assert!(inside > 0, "the border stayed on the joint box's border");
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
}
