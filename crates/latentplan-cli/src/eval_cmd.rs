//! `latentplan eval`: the paper's metrics (CONVENTIONS.md) of a generator on one scene, or on a
//! fold's training and test environments (mean / std / min / max like the paper's Table 1, and
//! IoU histograms like its Fig. 7).

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use indicatif::{ProgressBar, ProgressStyle};
use latentplan_core::dataset::Dataset;
use latentplan_core::metrics::{self, FpDepths, Metrics, Summary};
use latentplan_core::model::Generator;
use serde_json::json;

use crate::{UserError, load_scene, plot, weights};

/// `latentplan eval` on the command line: exactly one of `--scene` and `--fold`.
#[derive(clap::Args, Debug, Clone)]
pub struct EvalCli {
    /// Score one scene file: iou, precision, sample_precision, tp, fp, fn.
    #[arg(long, conflicts_with = "fold", required_unless_present = "fold")]
    pub scene: Option<PathBuf>,
    /// Score a fold's 801 training and 200 test environments (Table 1 statistics).
    #[arg(long)]
    pub fold: Option<usize>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Generator weights (burnpack) instead of the shipped ones.
    #[arg(long)]
    pub weights: Option<PathBuf>,
    /// The data set, for --fold.
    #[arg(long, default_value = "data")]
    pub data: PathBuf,
    /// Folder for the IoU histogram PNGs, for --fold.
    #[arg(long, default_value = ".")]
    pub plots: PathBuf,
}

impl EvalCli {
    /// Runs the command.
    pub fn run(&self) -> Result<(), UserError> {
        match (&self.scene, self.fold) {
            (Some(scene), _) => run_scene(scene, self.weights.as_deref(), self.json),
            (None, Some(k)) => run_fold(
                k,
                &self.data,
                self.weights.as_deref(),
                &self.plots,
                self.json,
            ),
            (None, None) => Err(UserError("eval: give --scene FILE or --fold K".into())),
        }
    }
}

/// A fold's per-environment metrics.
#[derive(Debug, Clone)]
pub struct FoldEval {
    pub fold: usize,
    pub train: Vec<Metrics>,
    pub test: Vec<Metrics>,
    /// How deep the false positives of all training environments lie in the obstacles.
    pub train_fp: FpDepths,
    /// The same over the test environments.
    pub test_fp: FpDepths,
}

fn summary_json(m: &[Metrics]) -> serde_json::Value {
    let of = |f: fn(&Metrics) -> f64| Summary::of(&m.iter().map(f).collect::<Vec<_>>());
    json!({
        "count": m.len(),
        "iou": of(|x| x.iou),
        "precision": of(|x| x.precision),
        "sample_precision": of(|x| x.sample_precision),
    })
}

impl FoldEval {
    /// The Table 1 statistics as JSON.
    pub fn to_json(&self) -> serde_json::Value {
        json!({
            "fold": self.fold,
            "train": summary_json(&self.train),
            "test": summary_json(&self.test),
            "false_positive_depths": {
                "bins_deg": metrics::FP_DEPTH_BINS,
                "train": self.train_fp.0,
                "test": self.test_fp.0,
            },
        })
    }

    /// The Table 1 statistics as text.
    pub fn to_text(&self) -> String {
        let mut s = format!(
            "fold {}: {} train / {} test environments\n",
            self.fold,
            self.train.len(),
            self.test.len()
        );
        for (name, f) in [
            ("IoU", (|x: &Metrics| x.iou) as fn(&Metrics) -> f64),
            ("Precision", |x: &Metrics| x.precision),
            ("Sample precision", |x: &Metrics| x.sample_precision),
        ] {
            s.push_str(&format!("{name:<18}  mean    std     min     max\n"));
            for (set, m) in [("Train", &self.train), ("Test", &self.test)] {
                let v = Summary::of(&m.iter().map(f).collect::<Vec<_>>());
                s.push_str(&format!(
                    "  {set:<16}{:.3}   {:.3}   {:.3}   {:.3}\n",
                    v.mean, v.std, v.min, v.max
                ));
            }
        }
        s.push_str(
            "False positives by depth into the obstacles (share of all, distance to free space)\n",
        );
        s.push_str("                  ≤1°     ≤2°     ≤4°     ≤8°     >8°\n");
        for (set, d) in [("Train", &self.train_fp), ("Test", &self.test_fp)] {
            let v = d.shares();
            s.push_str(&format!(
                "  {set:<16}{:.3}   {:.3}   {:.3}   {:.3}   {:.3}\n",
                v[0], v[1], v[2], v[3], v[4]
            ));
        }
        s
    }
}

/// Scores `g` on the environments `envs` of `data`, on all cores.
pub fn evaluate_envs(
    g: &Generator,
    data: &Dataset,
    envs: &[usize],
    bar: &ProgressBar,
) -> (Vec<Metrics>, FpDepths) {
    let next = AtomicUsize::new(0);
    let results = Mutex::new(vec![None; envs.len()]);
    let workers = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(envs.len().max(1));
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&e) = envs.get(i) else { break };
                    let mask = &data.environments[e].mask;
                    let m = metrics::evaluate_with_depths(&g.scene(mask), mask);
                    results.lock().expect("no worker should panic")[i] = Some(m);
                    bar.inc(1);
                }
            });
        }
    });
    let scored: Vec<(Metrics, FpDepths)> = results
        .into_inner()
        .expect("no worker should panic")
        .into_iter()
        .map(|m| m.expect("every environment should be scored"))
        .collect();
    let depths = scored.iter().fold(FpDepths::default(), |a, (_, d)| a + *d);
    (scored.into_iter().map(|(m, _)| m).collect(), depths)
}

/// A progress bar for scoring `n` environments.
pub fn bar(n: usize, what: &str) -> ProgressBar {
    let bar = ProgressBar::new(n as u64);
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} environments ({elapsed})")
            .expect("the progress template should be valid")
            .progress_chars("=> "),
    );
    bar.set_message(what.to_string());
    bar
}

/// Scores `g` on fold `k`'s training and test environments.
pub fn evaluate_fold(g: &Generator, data: &Dataset, k: usize) -> Result<FoldEval, UserError> {
    let fold = Dataset::fold(k).ok_or_else(|| {
        UserError(format!(
            "--fold {k}: folds are 0..{}",
            latentplan_core::dataset::FOLDS
        ))
    })?;
    if data.environments.len() <= fold.test.iter().copied().max().unwrap_or(0) {
        return Err(UserError(format!(
            "the data set has only {} environments",
            data.environments.len()
        )));
    }
    let b = bar(fold.train.len() + fold.test.len(), "scoring");
    let (train, train_fp) = evaluate_envs(g, data, &fold.train, &b);
    let (test, test_fp) = evaluate_envs(g, data, &fold.test, &b);
    b.finish_and_clear();
    Ok(FoldEval {
        fold: k,
        train,
        test,
        train_fp,
        test_fp,
    })
}

/// Writes the IoU histograms (train and test) into `dir`; returns their paths.
pub fn write_histograms(e: &FoldEval, dir: &Path) -> Result<Vec<PathBuf>, UserError> {
    std::fs::create_dir_all(dir).map_err(|err| UserError(format!("{}: {err}", dir.display())))?;
    let mut paths = Vec::new();
    for (set, m) in [("train", &e.train), ("test", &e.test)] {
        let p = dir.join(format!("iou_histogram_fold{}_{set}.png", e.fold));
        let values: Vec<f64> = m.iter().map(|x| x.iou).collect();
        let title = format!(
            "IoU per environment, fold {} {set} ({} environments)",
            e.fold,
            m.len()
        );
        plot::histogram(&p, &title, "IoU", &values, 40, (0.0, 1.0)).map_err(UserError)?;
        paths.push(p);
    }
    Ok(paths)
}

/// Reads a data set given as a file or as the folder `latentplan dataset` wrote.
pub fn read_dataset(path: &Path) -> Result<Dataset, UserError> {
    let file = if path.is_dir() {
        path.join("dataset.lpds")
    } else {
        path.to_path_buf()
    };
    Dataset::read(&file).map_err(|e| UserError(format!("{}: {e}", file.display())))
}

/// `latentplan eval --scene FILE`.
pub fn run_scene(
    scene: &Path,
    weights_path: Option<&Path>,
    as_json: bool,
) -> Result<(), UserError> {
    let scene = load_scene(scene)?;
    let g = weights::load(weights_path)?;
    let mask = scene.mask();
    let m = metrics::evaluate(&g.scene(&mask), &mask);
    if as_json {
        crate::emit(&(serde_json::to_string(&m).expect("metrics should serialise") + "\n"))?;
    } else {
        crate::emit(&format!(
            "iou {:.4}\nprecision {:.4}\nsample_precision {:.4}\ntp {}\nfp {}\nfn {}\n",
            m.iou, m.precision, m.sample_precision, m.tp, m.fp, m.fn_
        ))?;
    }
    Ok(())
}

/// `latentplan eval --fold K`.
pub fn run_fold(
    k: usize,
    data: &Path,
    weights_path: Option<&Path>,
    plots: &Path,
    as_json: bool,
) -> Result<(), UserError> {
    let g = weights::load(weights_path)?;
    let data = read_dataset(data)?;
    let e = evaluate_fold(&g, &data, k)?;
    let pngs = write_histograms(&e, plots)?;
    if as_json {
        crate::emit(
            &(serde_json::to_string_pretty(&e.to_json()).expect("the table should serialise")
                + "\n"),
        )?;
    } else {
        crate::emit(&e.to_text())?;
    }
    for p in pngs {
        eprintln!("wrote {}", p.display());
    }
    Ok(())
}
