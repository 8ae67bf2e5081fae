//! `latentplan cv`: trains and scores all five folds (long: about an hour per fold on two
//! cores; never run in CI) and writes the cross-validation table like the paper's Table 1.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use latentplan_core::dataset::FOLDS;
use latentplan_core::metrics::{Metrics, Summary};
use latentplan_core::model::Generator;

use crate::train_cmd::{self, RunOptions, TrainCli};
use crate::{UserError, eval_cmd};

/// `latentplan cv` on the command line.
#[derive(clap::Args, Debug, Clone)]
pub struct CvCli {
    /// Output folder: fold0..fold4 (each a `latentplan train` folder), cv.md, cv.json.
    #[arg(long)]
    pub out: PathBuf,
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
            device: "cpu".into(),
            skip_eval: true,
        };
        run(&self.out, &self.options.data, &base)
    }
}

/// Trains fold after fold into `out/fold{k}` (resuming a fold that has a checkpoint, skipping
/// one that already has `model.json`), then writes `out/cv.md` and `out/cv.json`.
pub fn run(out: &Path, data_path: &Path, base: &TrainCli) -> Result<(), UserError> {
    let data = eval_cmd::read_dataset(data_path)?;
    let mut evals = Vec::new();
    for k in 0..FOLDS {
        let dir = out.join(format!("fold{k}"));
        let a = TrainCli {
            fold: k,
            out: dir.clone(),
            resume: dir.join("checkpoint").join("state.json").exists(),
            ..base.clone()
        };
        let (config, wall_s) =
            if dir.join("generator.bpk").exists() && dir.join("model.json").exists() {
                eprintln!("fold {k}: already trained in {}", dir.display());
                (
                    train_cmd::resolve_config(&TrainCli {
                        resume: true,
                        ..a.clone()
                    })?,
                    f64::NAN,
                )
            } else {
                eprintln!("fold {k}: training into {}", dir.display());
                train_cmd::train(&a, &data)?
            };
        let w = dir.join("generator.bpk");
        let bytes = std::fs::read(&w).map_err(|e| UserError(format!("{}: {e}", w.display())))?;
        let g = Generator::from_bytes_with(&config.generator, &bytes)
            .map_err(|e| UserError(format!("{}: {e}", w.display())))?;
        let e = eval_cmd::evaluate_fold(&g, &data, k)?;
        eval_cmd::write_histograms(&e, &dir)?;
        eval_cmd::write_csv(&e, &dir.join(eval_cmd::csv_name(k)))?;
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
    let (md, json) = table(&evals);
    write(&out.join("cv.md"), &md)?;
    write(
        &out.join("cv.json"),
        &(serde_json::to_string_pretty(&json).expect("the table should serialise") + "\n"),
    )?;
    crate::emit(&md)
}

fn write(p: &PathBuf, s: &str) -> Result<(), UserError> {
    std::fs::write(p, s).map_err(|e| UserError(format!("{}: {e}", p.display())))
}

/// The paper's Table 1: per fold and over the five folds, mean / std / min / max of IoU and
/// precision on the training and test environments (statistics over all environments of all
/// folds pooled, and the mean of the per-fold means).
pub fn table(evals: &[eval_cmd::FoldEval]) -> (String, serde_json::Value) {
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
    let mean_of_means = |f: fn(&eval_cmd::FoldEval) -> &Vec<Metrics>, g: fn(&Metrics) -> f64| {
        let v: Vec<f64> = evals
            .iter()
            .map(|e| Summary::of(&f(e).iter().map(g).collect::<Vec<_>>()).mean)
            .collect();
        Summary::of(&v)
    };
    let json = serde_json::json!({
        "folds": evals.iter().map(eval_cmd::FoldEval::to_json).collect::<Vec<_>>(),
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
