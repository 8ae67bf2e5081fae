//! A training run on disk: `config.json`, the CSV log, checkpoints, resumption and the final
//! `generator.bpk`.
//!
//! Layout of the output folder:
//! - `config.json`: the [`TrainConfig`] (weights, optimiser settings, architectures, seed);
//! - `log.csv`: one row every [`LOG_EVERY`] steps (losses averaged over those steps), with the
//!   hold-out IoU and precision filled in on evaluation steps;
//! - `checkpoint/`: `generator.bpk`, `discriminator.bpk`, `optim_g.bpk`, `optim_d.bpk`,
//!   `state.json` (step, sampler position, wall time so far), replaced every
//!   `checkpoint_every` steps;
//! - `generator.bpk`: the final generator.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use burn::config::Config;
use burn::module::Module;
use burn::store::ModuleRecord;
use burn::tensor::{Bytes, Device};

use glam::DVec2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::data::SceneSampler;
use super::{SHIFT_MAX, StepStats, TrainConfig, Trainer};
use crate::collision::CollisionChecker;
use crate::cspace::{CSpace, JointGrid};
use crate::dataset::{Dataset, Environment};
use crate::latent::{self, LatentMap};
use crate::metrics::{self, Metrics};
use crate::model::{Generator, SceneGenerator};

/// The CSV log's file name.
pub const LOG_FILE: &str = "log.csv";
/// The checkpoint folder's name.
pub const CHECKPOINT_DIR: &str = "checkpoint";
/// Steps per log row.
pub const LOG_EVERY: usize = 50;
const LOG_HEADER: &str = "step,elapsed_s,lr_factor,loss_d,loss_gan,loss_fm,loss_identity,loss_collision,d_free,d_fake,d_colliding,holdout_iou,holdout_precision,holdout_sample_precision,loss_clearance";

/// The largest safety margin or clearance a run accepts, degrees (beyond it little free space
/// is left).
pub const MAX_MARGIN_DEG: f64 = 20.0;

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    /// Reading or writing the output folder failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// A checkpoint or configuration could not be decoded.
    #[error("{path}: {message}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The request does not make sense (fold out of range, an existing run, …).
    #[error("{0}")]
    Invalid(String),
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> TrainError + '_ {
    move |source| TrainError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn format_err(path: &Path, message: impl ToString) -> TrainError {
    TrainError::Format {
        path: path.to_path_buf(),
        message: message.to_string(),
    }
}

/// A held-out scene with its exact 1° C-space, scored the paper's way.
#[derive(Debug, Clone)]
pub struct EvalScene {
    /// The environment's index in the data set.
    pub env: usize,
    mask: crate::mask::Mask,
    checker: CollisionChecker,
    truth: CSpace,
}

impl EvalScene {
    /// Prepares environment `env`.
    pub fn new(env: usize, e: &Environment) -> EvalScene {
        let checker = CollisionChecker::new(&e.mask);
        let truth = CSpace::compute_with(&checker, JointGrid::EVALUATION);
        EvalScene {
            env,
            mask: e.mask,
            checker,
            truth,
        }
    }

    /// The paper's metrics of `g` on this scene.
    pub fn score(&self, g: &Generator) -> Metrics {
        let map = SceneGenerator::new(g, &self.mask);
        let grid = JointGrid::EVALUATION;
        let thetas = map.map(&latent::cell_centres(grid.n1, grid.n2));
        metrics::score(&self.truth, &self.checker, &thetas)
    }
}

/// What a run reports as it goes.
#[derive(Debug, Clone, Copy)]
pub enum RunEvent {
    /// Training starts (or resumes) at `step` of `total`.
    Started {
        /// Steps already done.
        step: usize,
        /// Steps in all.
        total: usize,
    },
    /// A step finished.
    Step(StepStats),
    /// The hold-out scenes were evaluated: mean IoU, precision and sample precision.
    Eval {
        /// After this step.
        step: usize,
        /// Mean IoU.
        iou: f64,
        /// Mean precision.
        precision: f64,
        /// Mean sample precision.
        sample_precision: f64,
    },
    /// A checkpoint was written after `step`.
    Checkpoint {
        /// The step.
        step: usize,
    },
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunSummary {
    /// Steps done in all.
    pub steps: usize,
    /// Wall time of all sessions of the run, seconds.
    pub wall_s: f64,
    /// The last hold-out evaluation: mean IoU and precision.
    pub holdout: Option<(f64, f64)>,
}

#[derive(serde::Serialize, serde::Deserialize)]
struct State {
    step: usize,
    /// The sampler's ChaCha word position (a u128 as a decimal string).
    rng_word_pos: String,
    elapsed_s: f64,
}

fn holdout_scenes(config: &TrainConfig, dataset: &Dataset) -> Result<Vec<EvalScene>, TrainError> {
    let fold = Dataset::fold(config.fold)
        .ok_or_else(|| TrainError::Invalid(format!("fold {} is not in 0..5", config.fold)))?;
    let n = config.eval_scenes.min(fold.test.len());
    let stride = fold.test.len() / n.max(1);
    Ok((0..n)
        .map(|i| fold.test[i * stride])
        .map(|e| EvalScene::new(e, &dataset.environments[e]))
        .collect())
}

fn mean_metrics(scenes: &[EvalScene], g: &Generator) -> (f64, f64, f64) {
    let m: Vec<Metrics> = scenes.iter().map(|s| s.score(g)).collect();
    let k = m.len().max(1) as f64;
    (
        m.iter().map(|x| x.iou).sum::<f64>() / k,
        m.iter().map(|x| x.precision).sum::<f64>() / k,
        m.iter().map(|x| x.sample_precision).sum::<f64>() / k,
    )
}

fn read_bytes(path: &Path) -> Result<Bytes, TrainError> {
    Ok(Bytes::from_bytes_vec(fs::read(path).map_err(io(path))?))
}

fn write(path: &Path, bytes: &[u8]) -> Result<(), TrainError> {
    let tmp = path.with_extension("tmp");
    fs::write(&tmp, bytes).map_err(io(&tmp))?;
    fs::rename(&tmp, path).map_err(io(path))
}

fn record_bytes<M: Module>(m: &M, path: &Path) -> Result<Vec<u8>, TrainError> {
    Ok(m.valid()
        .into_record()
        .into_bytes()
        .map_err(|e| format_err(path, e))?
        .to_vec())
}

impl Trainer {
    fn save_checkpoint(&self, dir: &Path, elapsed_s: f64) -> Result<(), TrainError> {
        let ck = dir.join(CHECKPOINT_DIR);
        fs::create_dir_all(&ck).map_err(io(&ck))?;
        let p = ck.join("generator.bpk");
        write(&p, &record_bytes(&self.generator, &p)?)?;
        let p = ck.join("discriminator.bpk");
        write(&p, &record_bytes(&self.discriminator, &p)?)?;
        let p = ck.join("optim_g.bpk");
        write(&p, &self.opt_g.into_bytes().map_err(|e| format_err(&p, e))?)?;
        let p = ck.join("optim_d.bpk");
        write(&p, &self.opt_d.into_bytes().map_err(|e| format_err(&p, e))?)?;
        let state = State {
            step: self.step,
            rng_word_pos: self.rng.get_word_pos().to_string(),
            elapsed_s,
        };
        let p = ck.join("state.json");
        write(
            &p,
            serde_json::to_string_pretty(&state)
                .expect("the state should serialise")
                .as_bytes(),
        )
    }

    fn load_checkpoint(&mut self, dir: &Path) -> Result<f64, TrainError> {
        let ck = dir.join(CHECKPOINT_DIR);
        let p = ck.join("state.json");
        let text = fs::read_to_string(&p).map_err(io(&p))?;
        let state: State = serde_json::from_str(&text).map_err(|e| format_err(&p, e))?;
        let pos: u128 = state.rng_word_pos.parse().map_err(|e| format_err(&p, e))?;
        let load = |name: &str| -> Result<ModuleRecord, TrainError> {
            let p = ck.join(name);
            ModuleRecord::from_bytes(read_bytes(&p)?).map_err(|e| format_err(&p, e))
        };
        let p = ck.join("generator.bpk");
        self.generator = self
            .generator
            .clone()
            .try_load_record(load("generator.bpk")?)
            .map_err(|e| format_err(&p, e))?;
        let p = ck.join("discriminator.bpk");
        self.discriminator = self
            .discriminator
            .clone()
            .try_load_record(load("discriminator.bpk")?)
            .map_err(|e| format_err(&p, e))?;
        let p = ck.join("optim_g.bpk");
        self.opt_g = self
            .opt_g
            .clone()
            .from_bytes(read_bytes(&p)?)
            .map_err(|e| format_err(&p, e))?;
        let p = ck.join("optim_d.bpk");
        self.opt_d = self
            .opt_d
            .clone()
            .from_bytes(read_bytes(&p)?)
            .map_err(|e| format_err(&p, e))?;
        self.rng.set_word_pos(pos);
        self.step = state.step;
        Ok(state.elapsed_s)
    }
}

/// Keeps the log's header and rows up to `step`, creating the file if needed.
fn prepare_log(path: &Path, step: usize) -> Result<fs::File, TrainError> {
    let mut kept = String::from(LOG_HEADER);
    kept.push('\n');
    if let Ok(text) = fs::read_to_string(path) {
        for line in text.lines().skip(1) {
            let row_step = line.split(',').next().and_then(|s| s.parse::<usize>().ok());
            if row_step.is_some_and(|s| s <= step) {
                kept.push_str(line);
                kept.push('\n');
            }
        }
    }
    fs::write(path, kept).map_err(io(path))?;
    fs::OpenOptions::new()
        .append(true)
        .open(path)
        .map_err(io(path))
}

/// Checks that `dataset` covers `config`'s fold and that `out` fits the request (with `resume`,
/// a run of the same configuration; without, no checkpoint), then saves `config.json`.
fn prepare_out(
    config: &TrainConfig,
    dataset: &Dataset,
    out: &Path,
    resume: bool,
) -> Result<(crate::dataset::Fold, bool), TrainError> {
    let fold = Dataset::fold(config.fold)
        .ok_or_else(|| TrainError::Invalid(format!("fold {} is not in 0..5", config.fold)))?;
    if !(0.0..=MAX_MARGIN_DEG).contains(&config.margin_deg) {
        return Err(TrainError::Invalid(format!(
            "margin_deg must be in 0..={MAX_MARGIN_DEG} degrees, found {}",
            config.margin_deg
        )));
    }
    if !(0.0..=MAX_MARGIN_DEG).contains(&config.clearance_deg) {
        return Err(TrainError::Invalid(format!(
            "clearance_deg must be in 0..={MAX_MARGIN_DEG} degrees, found {}",
            config.clearance_deg
        )));
    }
    if !(config.piece_ratio > 0.0 && config.piece_ratio <= 1.0) {
        return Err(TrainError::Invalid(format!(
            "piece_ratio must be in (0, 1], found {}",
            config.piece_ratio
        )));
    }
    if config.piece_ratio < 1.0 && !config.largest_component {
        return Err(TrainError::Invalid(format!(
            "piece_ratio {} has no effect without largest_component",
            config.piece_ratio
        )));
    }
    if !(config.lambda_clearance >= 0.0 && config.lambda_clearance.is_finite()) {
        return Err(TrainError::Invalid(format!(
            "lambda_clearance must be a number ≥ 0, found {}",
            config.lambda_clearance
        )));
    }
    if dataset.environments.len() <= fold.last_index() {
        return Err(TrainError::Invalid(format!(
            "the data set has {} environments, too few for fold {}",
            dataset.environments.len(),
            config.fold
        )));
    }
    fs::create_dir_all(out).map_err(io(out))?;
    let config_path = out.join("config.json");
    let has_checkpoint = out.join(CHECKPOINT_DIR).join("state.json").exists();
    if resume {
        let saved = TrainConfig::read(&config_path).map_err(|e| format_err(&config_path, e))?;
        if &saved != config {
            return Err(TrainError::Invalid(format!(
                "{} holds a run with another configuration",
                out.display()
            )));
        }
    } else if has_checkpoint {
        return Err(TrainError::Invalid(format!(
            "{} already holds a run; resume it or choose another folder",
            out.display()
        )));
    }
    config.save(&config_path).map_err(io(&config_path))?;
    Ok((fold, has_checkpoint))
}

/// A sampler for every environment of the data set, and the training pool: `train`, then with
/// `config.mirror` the mirrored training environments and with `config.shifts` their shifted
/// copies, appended after the data set's.
fn samplers(
    config: &TrainConfig,
    dataset: &Dataset,
    train: &[usize],
) -> (Vec<SceneSampler>, Vec<usize>) {
    let sampler = |e: &Environment| {
        let pieces = config.largest_component.then_some(config.piece_ratio);
        let s = SceneSampler::with_target(e, config.margin_deg, pieces);
        if config.lambda_clearance > 0.0 {
            s.with_clearance(config.clearance_deg)
        } else {
            s
        }
    };
    let mut samplers: Vec<SceneSampler> = dataset.environments.iter().map(sampler).collect();
    let mut pool = train.to_vec();
    let mut extra = |e: &Environment, samplers: &mut Vec<SceneSampler>| {
        pool.push(samplers.len());
        samplers.push(sampler(e));
    };
    // The training environments with obstacles, then (with `mirror`) their mirrors, in the
    // fold's order.
    let mut bases: Vec<Environment> = train
        .iter()
        .map(|&k| &dataset.environments[k])
        .filter(|e| !e.obstacles.is_empty())
        .cloned()
        .collect();
    if config.mirror {
        let mirrors: Vec<Environment> = bases.iter().map(Environment::mirrored).collect();
        for e in &mirrors {
            extra(e, &mut samplers);
        }
        bases.extend(mirrors);
    }
    if config.shifts > 0 {
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed ^ SHIFT_STREAM);
        for e in &bases {
            for _ in 0..config.shifts {
                if let Some(s) = random_shift(e, &mut rng) {
                    extra(&s, &mut samplers);
                }
            }
        }
    }
    (samplers, pool)
}

/// Mixed into the seed for the shifts' random stream, so that it differs from training's.
const SHIFT_STREAM: u64 = 0x5348_4946_5453;

/// `e` shifted by a random offset of up to [`SHIFT_MAX`] per axis, redrawn until the shifted
/// environment obeys the data set's rules (at most 32 draws; `None` if none did).
fn random_shift(e: &Environment, rng: &mut ChaCha8Rng) -> Option<Environment> {
    (0..32).find_map(|_| {
        let d = DVec2::new(
            rng.random_range(-SHIFT_MAX..=SHIFT_MAX),
            rng.random_range(-SHIFT_MAX..=SHIFT_MAX),
        );
        e.shifted(d)
    })
}

/// Trains into `out`. With `resume`, continues the run whose `config.json` and checkpoint are in
/// `out` (and `config` must equal the saved one); without, `out` must not hold a checkpoint.
/// `device` is the training device (autodiff enabled). Calls `on_event` as it goes.
pub fn run(
    config: TrainConfig,
    dataset: &Dataset,
    out: &Path,
    resume: bool,
    device: Device,
    mut on_event: impl FnMut(RunEvent),
) -> Result<RunSummary, TrainError> {
    let (fold, has_checkpoint) = prepare_out(&config, dataset, out, resume)?;
    let (samplers, pool) = samplers(&config, dataset, &fold.train);
    let holdout = holdout_scenes(&config, dataset)?;
    let mut trainer = Trainer::new(config.clone(), samplers, pool, device);
    let mut elapsed_before = 0.0;
    if resume && has_checkpoint {
        elapsed_before = trainer.load_checkpoint(out)?;
    }
    let log_path = out.join(LOG_FILE);
    let mut log = prepare_log(&log_path, trainer.step)?;
    on_event(RunEvent::Started {
        step: trainer.step,
        total: config.steps,
    });

    let start = Instant::now();
    let mut acc = [0.0f64; 9];
    let mut acc_n = 0usize;
    let mut last_eval = None;
    while trainer.step < config.steps {
        let lr = trainer.lr_factor();
        let s = trainer.step();
        on_event(RunEvent::Step(s));
        let v = [
            s.loss_d,
            s.loss_gan,
            s.loss_fm,
            s.loss_identity,
            s.loss_collision,
            s.d_free,
            s.d_fake,
            s.d_colliding,
            s.loss_clearance,
        ];
        acc.iter_mut().zip(v).for_each(|(a, x)| *a += x);
        acc_n += 1;
        let eval_now = s.step.is_multiple_of(config.eval_every.max(1)) || s.step == config.steps;
        let mut eval_cols = String::from(",,,");
        if eval_now {
            let (iou, precision, sp) = mean_metrics(&holdout, &trainer.inference_generator());
            on_event(RunEvent::Eval {
                step: s.step,
                iou,
                precision,
                sample_precision: sp,
            });
            last_eval = Some((iou, precision));
            eval_cols = format!("{iou:.5},{precision:.5},{sp:.5},");
        }
        if s.step.is_multiple_of(LOG_EVERY) || eval_now {
            let elapsed = elapsed_before + start.elapsed().as_secs_f64();
            let means: Vec<String> = acc
                .iter()
                .map(|a| format!("{:.6}", a / acc_n as f64))
                .collect();
            // The clearance loss (added later) is the last column, after the hold-out ones.
            writeln!(
                log,
                "{},{elapsed:.1},{lr:.4},{},{eval_cols}{}",
                s.step,
                means[..8].join(","),
                means[8]
            )
            .map_err(io(&log_path))?;
            acc = [0.0; 9];
            acc_n = 0;
            if std::env::var_os("LATENTPLAN_PROFILE").is_some() {
                let p = trainer.phase_s;
                eprintln!(
                    "step {}: sample {:.1} s, G forward {:.1} s, D update {:.1} s, G update {:.1} s",
                    s.step, p[0], p[1], p[2], p[3]
                );
            }
        }
        if s.step.is_multiple_of(config.checkpoint_every.max(1)) || s.step == config.steps {
            trainer.save_checkpoint(out, elapsed_before + start.elapsed().as_secs_f64())?;
            on_event(RunEvent::Checkpoint { step: s.step });
        }
    }
    let p = out.join("generator.bpk");
    write(&p, &record_bytes(&trainer.generator, &p)?)?;
    Ok(RunSummary {
        steps: trainer.step,
        wall_s: elapsed_before + start.elapsed().as_secs_f64(),
        holdout: last_eval,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::random_obstacles;
    use rand::SeedableRng;

    /// With `mirror`, the pool gains one mirrored copy of each training environment that has
    /// obstacles; the test environments are never mirrored into it.
    #[test]
    fn mirroring_adds_the_training_environments_mirrored() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let dataset = Dataset {
            seed: 0,
            environments: std::iter::once(Environment::new(Vec::new()))
                .chain((0..4).map(|_| Environment::new(random_obstacles(&mut rng))))
                .collect(),
        };
        let train = [0, 1, 3];
        let plain = TrainConfig::new(0);
        let (s, pool) = samplers(&plain, &dataset, &train);
        assert_eq!((s.len(), pool), (5, train.to_vec()));
        let (s, pool) = samplers(&plain.clone().with_mirror(true), &dataset, &train);
        assert_eq!((s.len(), pool), (7, vec![0, 1, 3, 5, 6]));
        assert_eq!(s[5].mask, dataset.environments[1].mirrored().mask);
        assert_eq!(s[6].mask, dataset.environments[3].mirrored().mask);
        // Shifted copies follow: up to two per training environment with obstacles and per
        // mirror, each a valid layout (see the next test for the offsets).
        let shifted = plain.clone().with_mirror(true).with_shifts(2);
        let (s, pool) = samplers(&shifted, &dataset, &train);
        assert!(s.len() > 7 && s.len() <= 7 + 8, "{}", s.len());
        assert_eq!(
            pool,
            (0..s.len())
                .filter(|&i| i != 2 && i != 4)
                .collect::<Vec<_>>()
        );
        for x in &s[7..] {
            assert!(crate::dataset::respects_keep_out(&x.mask));
            assert!(!x.mask.is_empty());
        }
        let (again, again_pool) = samplers(&shifted, &dataset, &train);
        assert_eq!((again.len(), &again_pool), (s.len(), &pool), "seeded");
        assert!(
            s.iter().zip(&again).all(|(a, b)| a.mask == b.mask),
            "seeded"
        );
        let (other, _) = samplers(&shifted.with_seed(7), &dataset, &train);
        assert!(
            s[7..]
                .iter()
                .zip(&other[7..])
                .any(|(a, b)| a.mask != b.mask)
        );
    }

    /// Options out of range are refused by name before the output folder is touched.
    #[test]
    fn out_of_range_options_are_refused_by_name() {
        let dataset = Dataset {
            seed: 0,
            environments: vec![Environment::new(Vec::new())],
        };
        let out = std::env::temp_dir().join(format!("lp-refused-{}", std::process::id()));
        let refused = |c: TrainConfig, name: &str| match prepare_out(&c, &dataset, &out, false) {
            Err(TrainError::Invalid(m)) => assert!(m.starts_with(name), "{m}"),
            other => panic!("{name}: expected a refusal, got {other:?}"),
        };
        let c = TrainConfig::new(0);
        for r in [0.0, -0.5, 1.5, f64::NAN] {
            refused(c.clone().with_piece_ratio(r), "piece_ratio");
        }
        refused(
            c.clone().with_piece_ratio(0.5),
            "piece_ratio 0.5 has no effect",
        );
        refused(c.clone().with_margin_deg(25.0), "margin_deg");
        refused(
            c.clone().with_lambda_clearance(f64::INFINITY),
            "lambda_clearance",
        );
        // Valid options pass these checks; the one-environment data set is then too short.
        let valid = c.with_largest_component(true).with_piece_ratio(0.5);
        match prepare_out(&valid, &dataset, &out, false) {
            Err(TrainError::Invalid(m)) => assert!(!m.starts_with("piece_ratio"), "{m}"),
            other => panic!("expected the data set to be too short, got {other:?}"),
        }
        assert!(!out.exists(), "nothing was written");
    }

    /// `piece_ratio` reaches the samplers: with 0.5, a scene split into two pieces of similar
    /// size draws free configurations from both; with 1, from the largest only.
    #[test]
    fn the_piece_ratio_keeps_a_second_piece_of_similar_size() {
        use crate::cspace::{CSpace, JointGrid};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        // The first random environment whose second piece has 60–95 % of the largest's points
        // (also after the default 0° margin), both sizeable.
        let (env, grid, mut pieces) =
            std::iter::repeat_with(|| Environment::new(random_obstacles(&mut rng)))
                .take(2_000)
                .map(|e| {
                    let c = CSpace::compute(&e.mask, JointGrid::EVALUATION);
                    (e, c.grid, c.free_components())
                })
                .find(|(_, _, p)| {
                    p.len() >= 2 && p[1].len() >= 1_000 && {
                        let r = p[1].len() as f64 / p[0].len() as f64;
                        (0.6..0.95).contains(&r)
                    }
                })
                .expect("some random environment should split into two similar pieces");
        let second = pieces.swap_remove(1);
        let in_second = |q: glam::DVec2| second.binary_search(&grid.nearest_index(q)).is_ok();
        let dataset = Dataset {
            seed: 0,
            environments: vec![env],
        };
        let reaches_second = |ratio: f64| {
            let config = TrainConfig::new(0)
                .with_largest_component(true)
                .with_piece_ratio(ratio);
            let (s, _) = samplers(&config, &dataset, &[0]);
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
            (0..2_000).any(|_| {
                let q = s[0].sample(false, 2.5, &mut rng).expect("free");
                in_second(crate::kinematics::denormalize(q))
            })
        };
        assert!(reaches_second(0.5));
        assert!(!reaches_second(1.0));
    }

    /// A random shift moves every obstacle by one offset of at most `SHIFT_MAX` per axis.
    #[test]
    fn a_random_shift_moves_all_obstacles_by_one_small_offset() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        let mut shifts = ChaCha8Rng::seed_from_u64(1);
        let mut moved = 0;
        for _ in 0..20 {
            let e = Environment::new(random_obstacles(&mut rng));
            let Some(x) = random_shift(&e, &mut shifts) else {
                continue;
            };
            moved += 1;
            assert_eq!(x.obstacles.len(), e.obstacles.len());
            let d = x.obstacles[0].bounds().min - e.obstacles[0].bounds().min;
            assert!(d.abs().max_element() <= SHIFT_MAX + 1e-12, "{d}");
            for (a, b) in e.obstacles.iter().zip(&x.obstacles) {
                assert!((b.bounds().min - a.bounds().min - d).length() < 1e-9);
                assert!((b.bounds().max - a.bounds().max - d).length() < 1e-9);
            }
            assert_eq!(x, Environment::new(x.obstacles.clone()), "labelled afresh");
        }
        assert!(moved >= 15, "most environments have a valid shift, {moved}");
    }
}
