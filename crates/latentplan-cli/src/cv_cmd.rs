//! `latentplan cv`: trains and scores all five folds (long; never run in CI), several folds
//! side by side, and writes the cross-validation table like the paper's Table 1.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use indicatif::MultiProgress;
use latentplan_core::dataset::{Dataset, FOLDS};
use latentplan_core::metrics::{Metrics, Summary};
use latentplan_core::model::Generator;
use latentplan_core::train::TrainConfig;

use crate::train_cmd::{self, RunOptions, TrainCli};
use crate::{UserError, eval};

/// `latentplan cv` on the command line.
#[derive(clap::Args, Debug, Clone)]
pub struct CvCli {
    /// Output folder: fold0..fold4 (each a `latentplan train` folder), cv.md, cv.json.
    #[arg(long)]
    pub out: PathBuf,
    /// Folds trained side by side, each on `--threads` threads (default: the cores divided by
    /// `--threads`, at least one).
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..))]
    pub jobs: Option<u16>,
    /// Data set, seed, steps per fold, the configuration every fold starts from, note.
    #[command(flatten)]
    pub options: RunOptions,
}

impl CvCli {
    /// Runs the command.
    pub fn run(&self) -> Result<(), UserError> {
        let base = TrainCli {
            fold: 0,
            out: self.out.clone(),
            options: self.options.clone(),
            resume: false,
            device: crate::train_cmd::TrainDevice::Cpu,
            skip_eval: true,
        };
        let jobs = self.jobs.map_or_else(
            || {
                let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
                (cores / usize::from(self.options.threads)).max(1)
            },
            usize::from,
        );
        run(&self.out, &self.options.data, &base, jobs)
    }
}

/// One fold's training folder.
fn fold_dir(out: &Path, k: usize) -> PathBuf {
    out.join(format!("fold{k}"))
}

/// Whether fold `k` is already trained (weights and `model.json`).
fn is_trained(out: &Path, k: usize) -> bool {
    let dir = fold_dir(out, k);
    dir.join("generator.bpk").exists() && dir.join("model.json").exists()
}

/// `latentplan train` arguments for fold `k` (resuming a checkpoint that is there).
fn fold_args(base: &TrainCli, out: &Path, k: usize) -> TrainCli {
    let dir = fold_dir(out, k);
    TrainCli {
        fold: k,
        resume: dir.join("checkpoint").join("state.json").exists(),
        out: dir,
        ..base.clone()
    }
}

/// Trains the folds that lack `model.json` into `out/fold{k}`, `jobs` at a time (resuming a
/// fold that has a checkpoint), scores and plots the training curves of every fold that
/// trained, and when all five did writes
/// `out/cv.md` and `out/cv.json`; else returns the lowest-numbered fold's failure (a rerun
/// resumes the failed folds and only scores the others). Each fold's result is the same
/// whatever `jobs` is.
pub fn run(out: &Path, data_path: &Path, base: &TrainCli, jobs: usize) -> Result<(), UserError> {
    let data = eval::read_dataset(data_path)?;
    let todo: Vec<usize> = (0..FOLDS).filter(|&k| !is_trained(out, k)).collect();
    for k in (0..FOLDS).filter(|k| !todo.contains(k)) {
        eprintln!(
            "fold {k}: already trained in {}",
            fold_dir(out, k).display()
        );
    }
    let mut trained = train_folds(out, base, &data, &todo, jobs);
    let mut evals = Vec::new();
    let mut failure = None;
    for k in 0..FOLDS {
        let dir = fold_dir(out, k);
        let (config, wall_s) = match trained.iter().position(|(j, _)| *j == k) {
            Some(i) => match trained.swap_remove(i).1 {
                Ok(done) => done,
                Err(e) => {
                    failure.get_or_insert(e);
                    continue;
                }
            },
            None => (
                train_cmd::resolve_config(&TrainCli {
                    resume: true,
                    ..fold_args(base, out, k)
                })?,
                f64::NAN,
            ),
        };
        let w = dir.join("generator.bpk");
        let bytes = std::fs::read(&w).map_err(|e| UserError(format!("{}: {e}", w.display())))?;
        let g = Generator::from_bytes_with(&config.generator, &bytes)
            .map_err(|e| UserError(format!("{}: {e}", w.display())))?;
        let e = eval::evaluate_fold(&g, &data, k)?;
        eval::write_histograms(&e, &dir)?;
        eval::write_csv(&e, &dir.join(eval::csv_name(k)))?;
        if let Err(UserError(why)) = train_cmd::plot_log(&dir) {
            eprintln!("fold {k}: no training curves: {why}");
        }
        if wall_s.is_finite() {
            train_cmd::write_model_json(
                &dir,
                &config,
                &g,
                &data,
                Some(&e),
                wall_s,
                base.options.note.as_deref(),
            )?;
        }
        eprint!("{}", e.to_text());
        evals.push(e);
    }
    if let Some(e) = failure {
        return Err(e);
    }
    let (md, json) = table(&evals);
    write(&out.join("cv.md"), &md)?;
    write(
        &out.join("cv.json"),
        &(serde_json::to_string_pretty(&json).expect("the table should serialise") + "\n"),
    )?;
    crate::emit(&md)
}

/// A fold's training: its configuration and wall time, or its failure.
type FoldRun = Result<(TrainConfig, f64), UserError>;

/// Trains the folds `todo`, `jobs` side by side, one progress bar each; returns each fold's
/// configuration and wall time, or its failure, in fold order. A fold that fails does not stop
/// the others.
fn train_folds(
    out: &Path,
    base: &TrainCli,
    data: &Dataset,
    todo: &[usize],
    jobs: usize,
) -> Vec<(usize, FoldRun)> {
    let bars = MultiProgress::new();
    // Printed above the bars on a terminal, and to stderr as usual when it is a log file
    // (where the bars are hidden and `MultiProgress::println` prints nothing).
    let say = |line: String| bars.suspend(|| eprintln!("{line}"));
    let next = AtomicUsize::new(0);
    let results = Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for _ in 0..jobs.clamp(1, todo.len().max(1)) {
            scope.spawn(|| {
                while let Some(&k) = todo.get(next.fetch_add(1, Ordering::Relaxed)) {
                    let a = fold_args(base, out, k);
                    say(format!("fold {k}: training into {}", a.out.display()));
                    let r = train_cmd::train_with(&a, data, |steps| {
                        bars.add(train_cmd::progress_bar(steps).with_prefix(format!("fold {k} ")))
                    })
                    .map_err(|UserError(e)| UserError(format!("fold {k}: {e}")));
                    if let Err(UserError(e)) = &r {
                        say(format!("latentplan: {e}"));
                    }
                    results.lock().expect("no fold should panic").push((k, r));
                }
            });
        }
    });
    let mut results = results.into_inner().expect("no fold should panic");
    results.sort_by_key(|(k, _)| *k);
    results
}

fn write(p: &PathBuf, s: &str) -> Result<(), UserError> {
    std::fs::write(p, s).map_err(|e| UserError(format!("{}: {e}", p.display())))
}

/// The paper's Table 1: per fold and over the five folds, mean / std / min / max of IoU and
/// precision on the training and test environments (statistics over all environments of all
/// folds pooled, and the mean of the per-fold means).
pub fn table(evals: &[eval::FoldEval]) -> (String, serde_json::Value) {
    let mut md = String::from(
        "| fold | set | IoU mean | std | min | max | precision mean | std | min | max |\n|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let row = |md: &mut String, fold: &str, set: &str, m: &[Metrics]| {
        let iou = Summary::of(&m.iter().map(|x| x.iou).collect::<Vec<_>>());
        let p = Summary::of(&m.iter().map(|x| x.precision).collect::<Vec<_>>());
        writeln!(
            md,
            "| {fold} | {set} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} |",
            iou.mean, iou.std, iou.min, iou.max, p.mean, p.std, p.min, p.max
        )
        .expect("writing to a String should not fail");
    };
    let (mut all_train, mut all_test) = (Vec::new(), Vec::new());
    for e in evals {
        row(&mut md, &e.fold.to_string(), "train", &e.train);
        row(&mut md, &e.fold.to_string(), "test", &e.test);
        all_train.extend_from_slice(&e.train);
        all_test.extend_from_slice(&e.test);
    }
    row(&mut md, "all (pooled)", "train", &all_train);
    row(&mut md, "all (pooled)", "test", &all_test);
    let mean_of_means = |f: fn(&eval::FoldEval) -> &Vec<Metrics>, g: fn(&Metrics) -> f64| {
        let v: Vec<f64> = evals
            .iter()
            .map(|e| Summary::of(&f(e).iter().map(g).collect::<Vec<_>>()).mean)
            .collect();
        Summary::of(&v)
    };
    let json = serde_json::json!({
        "folds": evals.iter().map(eval::FoldEval::to_json).collect::<Vec<_>>(),
        "mean_over_folds": {
            "train_iou": mean_of_means(|e| &e.train, |m| m.iou),
            "test_iou": mean_of_means(|e| &e.test, |m| m.iou),
            "train_precision": mean_of_means(|e| &e.train, |m| m.precision),
            "test_precision": mean_of_means(|e| &e.test, |m| m.precision),
        },
        "paper": {"train_iou": 0.493, "test_iou": 0.491, "train_precision": 0.990, "test_precision": 0.986},
    });
    (md, json)
}

#[cfg(test)]
mod tests {
    use latentplan_core::dataset::{Environment, random_obstacles};
    use latentplan_core::latent::cell_centres;
    use latentplan_core::model::{DiscriminatorConfig, GeneratorConfig, SceneGenerator};
    use rand::SeedableRng;

    use super::*;

    /// A data set the folds can train on in seconds: mostly empty environments, every tenth
    /// with random obstacles.
    fn quick_dataset() -> Dataset {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        Dataset {
            seed: 0,
            environments: (0..=1000)
                .map(|i| {
                    Environment::new(if i % 10 == 3 {
                        random_obstacles(&mut rng)
                    } else {
                        Vec::new()
                    })
                })
                .collect(),
        }
    }

    /// Two folds trained side by side (`--jobs 2`) end with the same generators as the same
    /// folds trained one after the other, each in its own folder.
    #[test]
    fn folds_side_by_side_train_as_they_do_one_by_one() {
        let data = quick_dataset();
        let root = std::env::temp_dir().join(format!("latentplan-cv-jobs-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        std::fs::create_dir_all(&root).expect("a temporary folder");
        let config = TrainConfig::new(0)
            .with_steps(20)
            .with_scenes_per_batch(4)
            .with_samples_per_scene(16)
            .with_eval_every(100)
            .with_eval_scenes(1)
            .with_generator(GeneratorConfig::new().with_width(16).with_cond_dim(16))
            .with_discriminator(DiscriminatorConfig::new().with_width(16).with_cond_dim(16));
        let config_file = root.join("config.json");
        std::fs::write(
            &config_file,
            serde_json::to_string(&config).expect("the configuration should serialise"),
        )
        .expect("the configuration file");
        let base = TrainCli {
            fold: 0,
            out: root.clone(),
            options: RunOptions {
                data: root.clone(),
                seed: None,
                steps: None,
                config: Some(config_file),
                note: None,
                threads: 1,
            },
            resume: false,
            device: crate::train_cmd::TrainDevice::Cpu,
            skip_eval: true,
        };
        let maps = |jobs: usize| {
            let out = root.join(format!("jobs{jobs}"));
            let trained = train_folds(&out, &base, &data, &[1, 3], jobs);
            assert_eq!(trained.iter().map(|t| t.0).collect::<Vec<_>>(), [1, 3]);
            trained
                .into_iter()
                .map(|(k, r)| (k, r.expect("training").0))
                .map(|(k, c)| {
                    let w = std::fs::read(fold_dir(&out, k).join("generator.bpk"))
                        .expect("weights in the fold's folder");
                    let g = Generator::from_bytes_with(&c.generator, &w).expect("weights decode");
                    SceneGenerator::new(&g, &data.environments[3].mask)
                        .map_normalized(&cell_centres(16, 16))
                })
                .collect::<Vec<_>>()
        };
        let (side_by_side, one_by_one) = (maps(2), maps(1));
        assert!(side_by_side == one_by_one, "--jobs changed a fold's result");
        assert!(
            side_by_side[0] != side_by_side[1],
            "folds 1 and 3 trained alike"
        );
        let _ = std::fs::remove_dir_all(&root);
    }
}
