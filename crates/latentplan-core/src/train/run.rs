//! A training run on disk: `config.json`, the CSV log, checkpoints, resumption and the final
//! `generator.bpk`.
//!
//! Layout of the output folder:
//! - `config.json`: the [`TrainConfig`] (weights, optimiser settings, architectures, seed);
//! - `log.csv`: one [`LogRow`] every [`LOG_EVERY`] steps (losses averaged over those steps),
//!   with the hold-out IoU and precision filled in on evaluation steps;
//! - `checkpoint/` ([`super::checkpoint`]): `generator.bpk`, `discriminator.bpk`,
//!   `optim_g.bpk`, `optim_d.bpk`, `state.json` (step, sampler position, wall time so far),
//!   replaced every `checkpoint_every` steps;
//! - `generator.bpk`: the final generator.

use std::fs;
use std::path::Path;
use std::time::Instant;

use burn::config::Config;
use burn::tensor::Device;

use super::augment::samplers;
use super::checkpoint::{CHECKPOINT_DIR, record_bytes, write};
use super::error::{format_err, io};
use super::eval::{holdout_scenes, mean_metrics};
use super::log::{LOG_EVERY, LOG_FILE, LogRow, Means, append, prepare_log};
use super::{StepStats, TrainConfig, TrainError, Trainer};
use crate::dataset::Dataset;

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
    config.check()?;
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
    } else if !config.init.is_empty() {
        trainer.start_from(Path::new(&config.init))?;
    }
    let log_path = out.join(LOG_FILE);
    let mut log = prepare_log(&log_path, trainer.step)?;
    on_event(RunEvent::Started {
        step: trainer.step,
        total: config.steps,
    });

    let start = Instant::now();
    let mut means = Means::default();
    let mut last_eval = None;
    while trainer.step < config.steps {
        let lr = trainer.lr_factor();
        let s = trainer.step();
        on_event(RunEvent::Step(s));
        means.add(&s);
        let eval_now = s.step.is_multiple_of(config.eval_every.max(1)) || s.step == config.steps;
        let mut holdout_means = None;
        if eval_now {
            let (iou, precision, sp) = mean_metrics(&holdout, &trainer.inference_generator());
            on_event(RunEvent::Eval {
                step: s.step,
                iou,
                precision,
                sample_precision: sp,
            });
            last_eval = Some((iou, precision));
            holdout_means = Some((iou, precision, sp));
        }
        if s.step.is_multiple_of(LOG_EVERY) || eval_now {
            let elapsed = elapsed_before + start.elapsed().as_secs_f64();
            let row = LogRow::new(s.step, elapsed, lr, &means.take(), holdout_means);
            append(&mut log, &log_path, &row)?;
            if std::env::var_os("LATENTPLAN_PROFILE").is_some() {
                profile(&s, &trainer);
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

/// Prints the time spent in each phase of the steps so far (with `LATENTPLAN_PROFILE` set).
fn profile(s: &StepStats, trainer: &Trainer) {
    let p = trainer.phase_s;
    eprintln!(
        "step {}: sample {:.1} s, G forward {:.1} s, D update {:.1} s, G update {:.1} s",
        s.step, p[0], p[1], p[2], p[3]
    );
}
#[cfg(test)]
mod tests {
    use super::super::testing::{envs, tiny};
    use super::*;
    use crate::dataset::Environment;
    use crate::latent::cell_centres;
    use crate::model::{Generator, SceneGenerator, device};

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

    /// A run with `init` starts from those weights: with no steps to take its generator is
    /// theirs (the free-border head added at zero leaves the map unchanged), and weights of
    /// another architecture are refused by file name.
    #[test]
    fn a_run_starts_from_its_init_weights() {
        let data = Dataset {
            seed: 0,
            environments: envs(1000),
        };
        let base = tiny();
        let g = base.generator.init(7, &device()).perturb_output(2, 0.5);
        let dir = temp_dir("init");
        std::fs::create_dir_all(&dir).expect("a folder");
        let weights = dir.join("start.bpk");
        std::fs::write(&weights, g.to_bytes().expect("encodes")).expect("written");
        let mut config = base
            .clone()
            .with_steps(0)
            .with_init(weights.display().to_string());
        config.generator = config.generator.with_free_border(true);
        let out = dir.join("run");
        run(
            config.clone(),
            &data,
            &out,
            false,
            device().autodiff(),
            |_| {},
        )
        .expect("run");
        let bytes = std::fs::read(out.join("generator.bpk")).expect("weights");
        let trained = Generator::from_bytes_with(&config.generator, &bytes).expect("decode");
        assert!(trained.has_free_border());
        let mask = &data.environments[3].mask;
        let z = cell_centres(16, 16);
        let (a, b) = (
            SceneGenerator::new(&trained, mask).map_normalized(&z),
            SceneGenerator::new(&g, mask).map_normalized(&z),
        );
        assert!(a.iter().zip(&b).all(|(p, q)| (*p - *q).length() < 1e-6));
        let mut wide = base.with_steps(0).with_init(weights.display().to_string());
        wide.generator = wide.generator.with_width(24);
        let e = run(
            wide,
            &data,
            &dir.join("wide"),
            false,
            device().autodiff(),
            |_| {},
        )
        .expect_err("another architecture");
        assert!(e.to_string().contains("start.bpk"), "{e}");
        let _ = std::fs::remove_dir_all(dir);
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
