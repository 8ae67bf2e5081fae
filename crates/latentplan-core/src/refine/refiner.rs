//! The refinement loop ([`Refiner`]): a trainable copy of the scene's network, Adam, and the
//! objective's gradient pushed back through burn's autodiff, in steps of any chunk size.

use std::time::Duration;

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::{Device, Tensor, TensorData};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use web_time::Instant;

use super::objective::{Draw, objective, to_points};
use super::{RefineConfig, RefineStats, Start, Target};
use crate::model::{self, SceneGenerator, SceneNet};

/// Fine-tunes one scene's generator; see the module docs.
pub struct Refiner {
    net: SceneNet,
    optim: ModuleOptimizer,
    config: RefineConfig,
    target: Target,
    /// The target's grid points the cover term samples ([`RefineConfig::cover_depth_deg`]).
    cover: Vec<usize>,
    rng: ChaCha8Rng,
    device: Device,
    steps: usize,
    started_from: Start,
    last: Option<RefineStats>,
    elapsed: Duration,
    /// The guard against a run that diverges ([`DIVERGED`]).
    guard: Guard,
}

/// A run toward a teacher that ends with the teacher term's level (the median of its last
/// five steps', each step's latents drawn afresh) more than this many times the lowest
/// level of its checkpoints is taken to have diverged, and hands over that checkpoint's map
/// instead ([`Refiner::result`]). Adam's steps can blow up a map that was converging: wild
/// 10-clutter toward its chart had the teacher term at 1.6–2.7°² over steps 140–158, then 4.3,
/// 10.9, 13.2 and 135°², and ended 76 times its best level, with a fifth of its samples over
/// obstacles. Spikes alone do not tell: on the 60 wild scenes of seeds 7 and 8 the level rose
/// up to 90-fold over its running mean and came back by itself, and every run ended within
/// 1.15 times its best checkpoint.
pub const DIVERGED: f64 = 4.0;

/// Steps whose teacher terms make the level.
const WINDOW: usize = 5;

/// Steps between checkpoints.
const CHECKPOINT_EVERY: usize = 10;

/// Steps before the first checkpoint (the objective falls fastest at the start).
const CHECKPOINT_AFTER: usize = 20;

/// The divergence guard's state: the last steps' teacher terms and the checkpoint of the lowest
/// level (the network as it stood, and that level).
#[derive(Default)]
struct Guard {
    window: std::collections::VecDeque<f64>,
    best: Option<(SceneNet, f64)>,
}

impl Guard {
    /// The level of the last [`WINDOW`] steps (`None` before there are that many).
    fn level(&self) -> Option<f64> {
        if self.window.len() < WINDOW {
            return None;
        }
        let mut sorted: Vec<f64> = self.window.iter().copied().collect();
        sorted.sort_by(f64::total_cmp);
        Some(sorted[WINDOW / 2])
    }
}

impl std::fmt::Debug for Refiner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Refiner")
            .field("steps", &self.steps)
            .field("started_from", &self.started_from)
            .field("last", &self.last)
            .finish_non_exhaustive()
    }
}

impl Refiner {
    /// Prepares the refinement of `map` (a generator folded on the scene whose 1° C-space is
    /// `truth`) toward `target`; with [`RefineConfig::frame_to_piece`], `map` placed in the
    /// frame of the target piece first.
    pub fn new(map: &SceneGenerator, target: Target, config: RefineConfig) -> Refiner {
        debug_assert!(
            target.teacher.is_some()
                || (config.lambda_teacher == 0.0 && config.lambda_shape == 0.0),
            "teacher and shape weights need a target with a teacher (Target::with_teacher)"
        );
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
        let cover = target.cover_points(config.cover_depth_deg);
        let framed;
        let map = if config.frame_to_piece {
            let (lo, span) = target.frame(super::config::FRAME_PAD_DEG);
            framed = map.with_frame(lo, span);
            &framed
        } else {
            map
        };
        let (start, started_from) = match config.start {
            Start::Shipped => (map.clone(), Start::Shipped),
            Start::Identity => (map.identity_like(), Start::Identity),
            Start::Auto => {
                let draw = Draw::new(&config, &cover, target.teacher.as_deref(), &mut rng);
                let identity = map.identity_like();
                // The fast inference path (burn's forward pass within 1e-5, a few times faster).
                let z: Vec<_> = draw.latents().collect();
                let score = |g: &SceneGenerator| {
                    let out = g.map_normalized(&z);
                    objective(&config.at_step(0), &target, &draw, &out).0.total
                };
                if score(&identity) < score(map) {
                    (identity, Start::Identity)
                } else {
                    (map.clone(), Start::Shipped)
                }
            }
        };
        let device = model::device().autodiff();
        Refiner {
            net: start.net().clone().fork(&device).train(),
            optim: AdamConfig::new().with_epsilon(1e-8).init(),
            target,
            cover,
            rng,
            device,
            steps: 0,
            started_from,
            last: None,
            elapsed: Duration::ZERO,
            guard: Guard::default(),
            config,
        }
    }

    /// Steps done so far.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Where the refinement started ([`Start::Shipped`] or [`Start::Identity`]).
    pub fn started_from(&self) -> Start {
        self.started_from
    }

    /// The last step's objective.
    pub fn last(&self) -> Option<RefineStats> {
        self.last
    }

    /// The target it refines toward.
    pub fn target(&self) -> &Target {
        &self.target
    }

    /// Time spent in steps so far.
    pub fn elapsed(&self) -> Duration {
        self.elapsed
    }

    /// One optimiser step.
    pub fn step(&mut self) -> RefineStats {
        let t0 = Instant::now();
        let c = &self.config.at_step(self.steps);
        let draw = Draw::new(
            c,
            &self.cover,
            self.target.teacher.as_deref(),
            &mut self.rng,
        );
        let out = self.net.forward(draw.input(&self.device)); // [2n, 2]
        let values = to_points(out.clone().detach());
        let (mut stats, grad) = objective(c, &self.target, &draw, &values);
        if self.target.teacher.is_some() {
            self.watch(stats.teacher);
        }
        // Undo the squash's p(1 − p) where it would pin the latents along the border.
        let flat: Vec<f32> = grad
            .iter()
            .zip(&values)
            .flat_map(|(g, p)| {
                [
                    (g.x * c.border_gain_at(p.x)) as f32,
                    (g.y * c.border_gain_at(p.y)) as f32,
                ]
            })
            .collect();
        let grad = Tensor::<2>::from_data(TensorData::new(flat, [grad.len(), 2]), &self.device);
        let surrogate = out.mul(grad).sum();
        let grads = GradientsParams::from_grads(surrogate.backward(), &self.net);
        self.net = self
            .optim
            .step(c.lr * c.lr_factor(self.steps), self.net.clone(), grads);
        self.steps += 1;
        stats.step = self.steps;
        self.last = Some(stats);
        self.elapsed += t0.elapsed();
        stats
    }

    /// Takes the step about to be taken's teacher term `teacher` (of the map as it stands) into
    /// the guard's level, and every [`CHECKPOINT_EVERY`] steps from [`CHECKPOINT_AFTER`] keeps
    /// the map as a checkpoint where the level is the lowest of the checkpoints yet.
    fn watch(&mut self, teacher: f64) {
        let g = &mut self.guard;
        g.window.push_back(teacher);
        if g.window.len() > WINDOW {
            g.window.pop_front();
        }
        let Some(level) = g.level() else { return };
        let lowest = g.best.as_ref().is_none_or(|(_, best)| level < *best);
        if self.steps >= CHECKPOINT_AFTER && self.steps.is_multiple_of(CHECKPOINT_EVERY) && lowest {
            g.best = Some((self.net.clone(), level));
        }
    }

    /// The map to hand over once the steps are done: the map so far ([`Refiner::map`]), or,
    /// toward a teacher, the checkpoint with the lowest teacher level where the run ended more
    /// than [`DIVERGED`] times that level (it diverged); and whether it was the checkpoint.
    pub fn result(&self) -> (SceneGenerator, bool) {
        let g = &self.guard;
        match (&g.best, g.level()) {
            // A level gone to NaN has diverged too.
            (Some((net, best)), Some(level)) if level.is_nan() || level > DIVERGED * best => {
                (SceneGenerator::from_net(net), true)
            }
            _ => (self.map(), false),
        }
    }

    /// Up to `steps` more steps, stopping early once `budget` has passed (`None`: no time
    /// limit); returns how many were done.
    pub fn run(&mut self, steps: usize, budget: Option<Duration>) -> usize {
        let t0 = Instant::now();
        let mut done = 0;
        while done < steps && budget.is_none_or(|b| t0.elapsed() < b) {
            self.step();
            done += 1;
        }
        done
    }

    /// The refined map so far, for inference.
    pub fn map(&self) -> SceneGenerator {
        SceneGenerator::from_net(&self.net)
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::{identity_taught_target, obstacle_scene, quick, small_generator};
    use super::*;
    use crate::kinematics;
    use crate::latent::LatentMap;
    use crate::metrics::SceneTruth;
    use glam::DVec2;

    #[test]
    fn the_identity_start_is_the_identity_and_shipped_is_unchanged() {
        let mask = obstacle_scene();
        let truth = SceneTruth::new(&mask, None);
        let target = || Target::new(&truth.cspace, None).expect("free space");
        // A fresh generator starts near the identity; an offset makes "shipped" a map of its
        // own, so that the two starts are told apart.
        let shipped = small_generator(&mask).with_constant_offset([1.0, -1.0]);
        let z = crate::latent::cell_centres(9, 7);
        let shipped_before = shipped.map(&z);
        let identity = |g: &SceneGenerator| {
            for (q, z) in g.map(&z).iter().zip(&z) {
                assert!((*q - kinematics::denormalize(*z)).length() < 1e-3, "{q}");
            }
        };
        // The shipped map is not the identity, so the two starts differ.
        assert!(
            shipped_before
                .iter()
                .zip(&z)
                .any(|(q, z)| (*q - kinematics::denormalize(*z)).length() > 1.0),
            "the shipped map should not be the identity"
        );
        identity(&shipped.identity_like());

        // Start::Identity: before any step the refiner's map is the identity.
        let config = |start| RefineConfig { start, ..quick() };
        let r = Refiner::new(&shipped, target(), config(Start::Identity));
        assert_eq!(r.started_from(), Start::Identity);
        identity(&r.map());

        // Start::Shipped: before any step the refiner's map is the shipped one.
        let mut r = Refiner::new(&shipped, target(), config(Start::Shipped));
        assert_eq!(r.started_from(), Start::Shipped);
        assert_eq!(r.map().map(&z), shipped_before);
        // Steps change the refiner's copy, never the generator it was given.
        assert_eq!(r.run(5, None), 5);
        assert_ne!(r.map().map(&z), shipped_before, "the steps moved the copy");
        assert_eq!(shipped.map(&z), shipped_before);
    }

    #[test]
    fn refinement_lifts_precision_edges_and_is_deterministic_in_chunks() {
        let mask = obstacle_scene();
        let truth = SceneTruth::new(&mask, None);
        let start = small_generator(&mask).identity_like();
        let before = truth.evaluate(&start);
        let config = RefineConfig {
            start: Start::Identity,
            ..quick()
        };
        let target = || Target::new(&truth.cspace, None).expect("free space");
        let mut r = Refiner::new(&start, target(), config.clone());
        assert_eq!(r.run(60, None), 60);
        let after = truth.evaluate(&r.map());
        // The identity leaks into the obstacle's image; refinement moves the map off it.
        assert!(
            after.paper.precision > before.paper.precision + 0.03,
            "{before:?} → {after:?}"
        );
        assert!(after.edge_precision > before.edge_precision + 0.03);
        assert!(after.coverage > 0.5, "{after:?}");

        let mut chunked = Refiner::new(&start, target(), config);
        chunked.run(25, None);
        chunked.run(35, Some(Duration::from_secs(3600)));
        assert_eq!(chunked.steps(), 60);
        let z = crate::latent::cell_centres(13, 11);
        assert_eq!(r.map().map(&z), chunked.map().map(&z));
    }

    #[test]
    fn refinement_toward_a_chart_moves_the_border_off_the_joint_box() {
        let mask = obstacle_scene();
        let truth = SceneTruth::new(&mask, None);
        let piece = truth.piece.clone().expect("free space");
        let chart = crate::chart::Chart::new(&truth.checker, &piece).expect("a chart");
        let start = small_generator(&mask).identity_like().with_free_border();
        assert!(start.has_free_border());
        let z = crate::latent::cell_centres(16, 16);
        // The square's perimeter, 20 latents a side.
        let border: Vec<DVec2> = (0..20)
            .flat_map(|k| {
                let t = k as f64 / 20.0;
                [
                    DVec2::new(t, 0.0),
                    DVec2::new(1.0, t),
                    DVec2::new(1.0 - t, 1.0),
                    DVec2::new(0.0, 1.0 - t),
                ]
            })
            .collect();
        // The distance to the chart (degrees, mean), on latents inside and on the border.
        let off = |g: &SceneGenerator, z: &[DVec2]| {
            let (a, b) = (g.map(z), chart.map(z));
            a.iter()
                .zip(&b)
                .map(|(p, q)| (*p - *q).length())
                .sum::<f64>()
                / z.len() as f64
        };
        // A free-border head starts at zero: the same map.
        let plain = small_generator(&mask).identity_like();
        assert_eq!(start.map(&z), plain.map(&z));
        let config = RefineConfig {
            start: Start::Identity,
            lambda_cover: 0.0,
            lambda_teacher: 1.0,
            lambda_shape: 4.0,
            border_gain: 1.0,
            ..quick()
        };
        let target = Target::from_piece(piece).with_teacher(&chart);
        let mut r = Refiner::new(&start, target, config);
        r.run(80, None);
        let last = r.last().expect("steps ran");
        assert!(last.teacher > 0.0 && last.shape > 0.0, "{last:?}");
        let (inside, edge) = (off(&r.map(), &z), off(&r.map(), &border));
        assert!(inside < 0.6 * off(&start, &z), "inside: {inside}");
        assert!(edge < 0.6 * off(&start, &border), "border: {edge}");
        // And it plans on the map: the refined map keeps the box and its folded form agrees.
        let q = r.map().map(&border);
        assert!(q.iter().all(|q| kinematics::within_limits(*q)), "{q:?}");
        let burn = r.map().map_normalized_burn(&border);
        for (a, b) in r.map().map_normalized(&border).iter().zip(&burn) {
            assert!((*a - *b).length() < 1e-5, "{a} vs {b}");
        }
        assert_eq!(r.map().frame(), (DVec2::ZERO, DVec2::ONE));
    }

    #[test]
    fn toward_a_small_pieces_chart_the_map_is_placed_in_the_pieces_frame_and_keeps_it() {
        // Seed 7's wild scene 12 (an obstacle next to the base): its target piece is about
        // 3 % of the joint box, a strip a tenth of θ1's range wide.
        let mask = crate::wild::scene(7, 12).mask();
        let truth = SceneTruth::new(&mask, None);
        let piece = truth.piece.clone().expect("free space");
        let chart = crate::chart::Chart::new(&truth.checker, &piece).expect("a chart");
        let target = Target::toward_chart(piece, &chart, &truth.checker);
        let (lo, span) = target.frame(super::super::config::FRAME_PAD_DEG);
        assert!(span.x < 0.2, "{span}");
        let start = small_generator(&mask).identity_like();
        let config = RefineConfig {
            start: Start::Identity,
            ..RefineConfig::toward_chart()
        };
        assert!(config.frame_to_piece);
        let mut r = Refiner::new(
            &start,
            target,
            RefineConfig {
                batch: 256,
                ..config
            },
        );
        let (flo, fspan) = r.map().frame();
        let close = |a: DVec2, b: DVec2| (a - b).abs().max_element() < 1e-6;
        assert!(close(flo, lo) && close(fspan, span), "{flo} {fspan}");
        let z = crate::latent::cell_centres(16, 16);
        let off = |g: &SceneGenerator| {
            let (a, b) = (g.map(&z), chart.map(&z));
            a.iter()
                .zip(&b)
                .map(|(p, q)| (*p - *q).length())
                .sum::<f64>()
                / z.len() as f64
        };
        let before = off(&r.map());
        // The identity start is the frame's: the square's corners go to the frame's corners.
        let at = r.map().map_normalized(&[DVec2::ZERO, DVec2::ONE]);
        assert!((at[0] - flo).length() < 1e-3 && (at[1] - (flo + fspan)).length() < 1e-3);
        r.run(60, None);
        let map = r.map();
        assert_eq!(map.frame(), (flo, fspan));
        assert!(off(&map) < 0.6 * before, "{} → {}", before, off(&map));
    }

    #[test]
    fn auto_start_picks_the_identity_over_a_collapsed_map() {
        let mask = obstacle_scene();
        let truth = SceneTruth::new(&mask, None);
        // A map that sends everything to one corner: a collapsed start.
        let collapsed = small_generator(&mask).with_constant_offset([-8.0, -8.0]);
        let q = collapsed.map_one(DVec2::splat(0.5));
        assert!(q.x < -89.0 && q.y < 6.0, "collapsed onto a corner: {q}");
        let target = Target::new(&truth.cspace, None).expect("free space");
        let r = Refiner::new(&collapsed, target, quick());
        assert_eq!(r.started_from(), Start::Identity);
    }

    #[test]
    fn a_run_that_ends_far_above_its_best_checkpoint_hands_that_checkpoint_over() {
        let target = identity_taught_target();
        let mut r = Refiner::new(&small_generator(&obstacle_scene()), target, quick());
        let z = crate::latent::cell_centres(5, 5);
        let before = r.map().map(&z);
        // A run whose teacher term falls toward 1 (one bad draw at step 29, in the window of
        // step 30's checkpoint, aside)...
        for step in 0..40 {
            r.steps = step;
            r.watch(if step == 29 {
                100.0
            } else {
                1.0 + 30.0 / (1.0 + step as f64)
            });
        }
        assert!(
            !r.result().1,
            "ending at its best level keeps the map so far"
        );
        // ... whose map then moves on, and whose term ends 3 times the best level: the map so
        // far; 10 times: the best checkpoint's (the first map, which the steps left).
        r.net = small_generator(&obstacle_scene())
            .with_constant_offset([2.0, 2.0])
            .net()
            .clone()
            .fork(&r.device)
            .train();
        let moved = r.map().map(&z);
        let end = |r: &mut Refiner, value: f64| {
            for step in 41..46 {
                r.steps = step;
                r.watch(value);
            }
            let (map, checkpoint) = r.result();
            (map.map(&z), checkpoint)
        };
        let best = r.guard.best.as_ref().map(|b| b.1).expect("a checkpoint");
        assert_eq!(end(&mut r, 3.0 * best), (moved.clone(), false));
        for value in [10.0 * best, f64::NAN] {
            let (map, checkpoint) = end(&mut r, value);
            assert!(checkpoint, "{value}");
            for (a, b) in map.iter().zip(&before) {
                assert!((*a - *b).length() < 1e-9, "{a} vs {b}");
            }
        }
    }
}
