//! `latentplan eval`: the paper's metrics (CONVENTIONS.md) of a generator on one scene, or on a
//! fold's training and test environments (mean / std / min / max like the paper's Table 1, and
//! IoU histograms like its Fig. 7).

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use indicatif::{ProgressBar, ProgressStyle};
use latentplan_core::dataset::Dataset;
use latentplan_core::metrics::{self, FpDepths, MapMetrics, Metrics, SceneTruth, Summary};
use latentplan_core::model::Generator;
use serde_json::json;

use crate::{UserError, load_scene, plot, weights};

/// `latentplan eval` on the command line: exactly one of `--scene` and `--fold`.
#[derive(clap::Args, Debug, Clone)]
pub struct EvalCli {
    /// Score one scene file: iou, precision, sample_precision, tp, fp, fn, and the map's
    /// coverage of the target piece and edge precision (CONVENTIONS.md).
    #[arg(long, conflicts_with_all = ["fold", "scenes"], required_unless_present_any = ["fold", "scenes"])]
    pub scene: Option<PathBuf>,
    /// Score every scene file (`*.json`) in a folder: one row per scene.
    #[arg(long, conflicts_with = "fold")]
    pub scenes: Option<PathBuf>,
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
    /// Also write each environment's figures to this CSV file, for --fold: which set it is in,
    /// its index in the data set, the share of its free space in the largest piece, its free
    /// and generated point counts, IoU, precision and sample precision.
    #[arg(long, requires = "fold")]
    pub csv: Option<PathBuf>,
    /// Adapting the map to each scene first (`--scene`, `--scenes`).
    #[command(flatten)]
    pub refine: crate::adapt::RefineArgs,
}

impl EvalCli {
    /// Runs the command.
    pub fn run(&self) -> Result<(), UserError> {
        if self.fold.is_some() && self.refine.steps().is_some() {
            return Err(UserError(
                "--refine applies to --scene and --scenes, not to --fold".into(),
            ));
        }
        match (&self.scene, &self.scenes, self.fold) {
            (Some(scene), _, _) => run_scene(scene, self),
            (None, Some(dir), _) => run_scenes(dir, self),
            (None, None, Some(k)) => run_fold(self, k),
            (None, None, None) => Err(UserError(
                "eval: give --scene FILE, --scenes DIR or --fold K".into(),
            )),
        }
    }
}

/// A fold's per-environment metrics.
#[derive(Debug, Clone)]
pub struct FoldEval {
    pub fold: usize,
    /// The data set's indices of the training environments, in the order of `train`.
    pub train_envs: Vec<usize>,
    /// The same for `test`.
    pub test_envs: Vec<usize>,
    pub train: Vec<Metrics>,
    pub test: Vec<Metrics>,
    /// How deep the false positives of all training environments lie in the obstacles.
    pub train_fp: FpDepths,
    /// The same over the test environments.
    pub test_fp: FpDepths,
    /// Each training environment's share of free space in its largest free component.
    pub train_largest: Vec<f64>,
    /// The same for each test environment.
    pub test_largest: Vec<f64>,
}

/// Count, mean IoU and mean precision of the environments whose free space is in one piece
/// (`one_piece`) or split.
fn by_pieces(m: &[Metrics], largest: &[f64], one_piece: bool) -> (usize, f64, f64) {
    let picked: Vec<&Metrics> = m
        .iter()
        .zip(largest)
        .filter(|(_, l)| (**l >= metrics::ONE_PIECE_SHARE) == one_piece)
        .map(|(x, _)| x)
        .collect();
    let n = picked.len();
    let mean = |f: fn(&Metrics) -> f64| {
        if n == 0 {
            f64::NAN
        } else {
            picked.iter().map(|x| f(x)).sum::<f64>() / n as f64
        }
    };
    (n, mean(|x| x.iou), mean(|x| x.precision))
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
            "by_free_space": self.pieces_json(),
        })
    }

    fn sets(&self) -> [(&'static str, &[Metrics], &[f64]); 2] {
        [
            ("train", &self.train, &self.train_largest),
            ("test", &self.test, &self.test_largest),
        ]
    }

    fn pieces_json(&self) -> serde_json::Value {
        let mut out = json!({ "one_piece_share": metrics::ONE_PIECE_SHARE });
        for (set, m, l) in self.sets() {
            let group = |one| {
                let (n, iou, precision) = by_pieces(m, l, one);
                json!({"count": n, "iou_mean": iou, "precision_mean": precision})
            };
            out[set] = json!({"one_piece": group(true), "split": group(false)});
        }
        out
    }

    /// One CSV row per environment, training environments first.
    pub fn to_csv(&self) -> String {
        let mut s = String::from(
            "set,environment,largest_share,one_piece,free,generated,iou,precision,sample_precision,tp,fp,fn\n",
        );
        for (set, envs, m, l) in [
            ("train", &self.train_envs, &self.train, &self.train_largest),
            ("test", &self.test_envs, &self.test, &self.test_largest),
        ] {
            debug_assert!(envs.len() == m.len() && m.len() == l.len());
            for ((e, x), share) in envs.iter().zip(m).zip(l) {
                s.push_str(&format!(
                    "{set},{e},{share:.6},{},{},{},{:.5},{:.5},{:.5},{},{},{}\n",
                    *share >= metrics::ONE_PIECE_SHARE,
                    x.tp + x.fn_,
                    x.tp + x.fp,
                    x.iou,
                    x.precision,
                    x.sample_precision,
                    x.tp,
                    x.fp,
                    x.fn_
                ));
            }
        }
        s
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
        s.push_str(&format!(
            "By free space (in one piece: its largest component holds ≥ {:.0} % of it)\n",
            100.0 * metrics::ONE_PIECE_SHARE
        ));
        s.push_str("                  scenes  IoU     precision\n");
        for (set, m, l) in self.sets() {
            for (label, one) in [("one piece", true), ("split", false)] {
                let (n, iou, p) = by_pieces(m, l, one);
                let name = format!("{set} {label}");
                s.push_str(&format!("  {name:<16}{n:<8}{iou:.3}   {p:.3}\n"));
            }
        }
        s
    }
}

/// Scores `g` on the environments `envs` of `data`, on all cores: per environment its metrics and
/// the share of its free space in the largest component, and the false positives' depths over all.
pub fn evaluate_envs(
    g: &Generator,
    data: &Dataset,
    envs: &[usize],
    bar: &ProgressBar,
) -> (Vec<Metrics>, FpDepths, Vec<f64>) {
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
                    let m = metrics::evaluate_in_detail(&g.scene(mask), mask);
                    results.lock().expect("no worker should panic")[i] = Some(m);
                    bar.inc(1);
                }
            });
        }
    });
    let scored: Vec<metrics::Detail> = results
        .into_inner()
        .expect("no worker should panic")
        .into_iter()
        .map(|m| m.expect("every environment should be scored"))
        .collect();
    let depths = scored
        .iter()
        .fold(FpDepths::default(), |a, d| a + d.fp_depths);
    (
        scored.iter().map(|d| d.metrics).collect(),
        depths,
        scored.iter().map(|d| d.largest_component_share).collect(),
    )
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
    if data.environments.len() <= fold.last_index() {
        return Err(UserError(format!(
            "the data set has only {} environments",
            data.environments.len()
        )));
    }
    let b = bar(fold.train.len() + fold.test.len(), "scoring");
    let (train, train_fp, train_largest) = evaluate_envs(g, data, &fold.train, &b);
    let (test, test_fp, test_largest) = evaluate_envs(g, data, &fold.test, &b);
    b.finish_and_clear();
    Ok(FoldEval {
        fold: k,
        train_envs: fold.train,
        test_envs: fold.test,
        train,
        test,
        train_fp,
        test_fp,
        train_largest,
        test_largest,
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

/// Creates (or empties) the file `path` and its folder.
fn create_file(path: &Path) -> Result<std::fs::File, UserError> {
    let err = |e: std::io::Error| UserError(format!("{}: {e}", path.display()));
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(err)?;
    }
    std::fs::File::create(path).map_err(err)
}

/// Writes each environment's figures ([`FoldEval::to_csv`]) to `path`, creating its folder.
pub fn write_csv(e: &FoldEval, path: &Path) -> Result<(), UserError> {
    use std::io::Write;
    create_file(path)?
        .write_all(e.to_csv().as_bytes())
        .map_err(|err| UserError(format!("{}: {err}", path.display())))
}

/// The per-environment CSV's name in a training run's folder.
pub fn csv_name(fold: usize) -> String {
    format!("environments_fold{fold}.csv")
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

/// One scene's figures under a (possibly adapted) map.
fn score_scene(
    g: &Generator,
    scene: &latentplan_core::Scene,
    cli: &EvalCli,
) -> Result<MapMetrics, UserError> {
    let mask = scene.mask();
    let query = scene.start.zip(scene.goal);
    let (map, _) = crate::adapt::scene_map(g, &mask, query, cli.refine.steps())?;
    Ok(SceneTruth::new(&mask, query).evaluate(&map))
}

/// `latentplan eval --scene FILE`.
pub fn run_scene(path: &Path, cli: &EvalCli) -> Result<(), UserError> {
    let scene = load_scene(path)?;
    let g = weights::load(cli.weights.as_deref())?;
    let m = score_scene(&g, &scene, cli)
        .map_err(|e| UserError(format!("{}: {}", path.display(), e.0)))?;
    if cli.json {
        crate::emit(&(serde_json::to_string(&m).expect("metrics should serialise") + "\n"))?;
    } else {
        let p = &m.paper;
        crate::emit(&format!(
            "iou {:.4}\nprecision {:.4}\nsample_precision {:.4}\ntp {}\nfp {}\nfn {}\ncoverage {:.4}\nedge_precision {:.4}\n",
            p.iou, p.precision, p.sample_precision, p.tp, p.fp, p.fn_, m.coverage, m.edge_precision
        ))?;
    }
    Ok(())
}

/// `latentplan eval --scenes DIR`: every `*.json` file of the folder, by name.
fn run_scenes(dir: &Path, cli: &EvalCli) -> Result<(), UserError> {
    let err = |e: std::io::Error| UserError(format!("{}: {e}", dir.display()));
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(err)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(UserError(format!(
            "{}: no scene files (*.json)",
            dir.display()
        )));
    }
    let g = weights::load(cli.weights.as_deref())?;
    let mut rows = Vec::with_capacity(files.len());
    for f in &files {
        let scene = load_scene(f)?;
        let m = score_scene(&g, &scene, cli)
            .map_err(|e| UserError(format!("{}: {}", f.display(), e.0)))?;
        let name = f
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        rows.push((name, m));
    }
    if cli.json {
        let list: Vec<serde_json::Value> = rows
            .iter()
            .map(|(name, m)| {
                let mut v = serde_json::to_value(m).expect("metrics should serialise");
                v["scene"] = json!(name);
                v
            })
            .collect();
        crate::emit(&(serde_json::to_string_pretty(&list).expect("rows should serialise") + "\n"))
    } else {
        let mut s = format!(
            "{:<32} {:>6} {:>9} {:>7} {:>8} {:>6}\n",
            "scene", "iou", "precision", "samples", "coverage", "edges"
        );
        for (name, m) in &rows {
            s.push_str(&format!(
                "{name:<32} {:>6.4} {:>9.4} {:>7.4} {:>8.4} {:>6.4}\n",
                m.paper.iou,
                m.paper.precision,
                m.paper.sample_precision,
                m.coverage,
                m.edge_precision
            ));
        }
        crate::emit(&s)
    }
}

/// `latentplan eval --fold K`.
fn run_fold(cli: &EvalCli, k: usize) -> Result<(), UserError> {
    let g = weights::load(cli.weights.as_deref())?;
    let data = read_dataset(&cli.data)?;
    // Scoring a fold takes minutes: find out first whether the CSV can be written at all.
    if let Some(csv) = &cli.csv {
        drop(create_file(csv)?);
    }
    let e = evaluate_fold(&g, &data, k)?;
    let pngs = write_histograms(&e, &cli.plots)?;
    if let Some(csv) = &cli.csv {
        write_csv(&e, csv)?;
        eprintln!("wrote {}", csv.display());
    }
    if cli.json {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn m(iou: f64, precision: f64) -> Metrics {
        Metrics {
            iou,
            precision,
            sample_precision: precision,
            tp: 7,
            fp: 4,
            fn_: 5,
        }
    }

    /// Scenes are grouped by the share of their largest free component, at the threshold.
    #[test]
    fn scenes_group_by_whether_their_free_space_is_in_one_piece() {
        let scores = [m(0.8, 1.0), m(0.6, 0.9), m(0.4, 0.5), m(0.9, 0.98)];
        let largest = [1.0, 0.7, 0.5, metrics::ONE_PIECE_SHARE];
        let (n, iou, p) = by_pieces(&scores, &largest, true);
        assert_eq!(n, 2);
        assert!((iou - 0.85).abs() < 1e-12 && (p - 0.99).abs() < 1e-12);
        let (n, iou, p) = by_pieces(&scores, &largest, false);
        assert_eq!(n, 2);
        assert!((iou - 0.5).abs() < 1e-12 && (p - 0.7).abs() < 1e-12);
        let (n, iou, _) = by_pieces(&scores[..1], &largest[..1], false);
        assert_eq!(n, 0);
        assert!(iou.is_nan());
        let e = FoldEval {
            fold: 3,
            train_envs: vec![0, 1, 2, 5],
            test_envs: vec![3, 4],
            train: scores.to_vec(),
            test: scores[..2].to_vec(),
            train_fp: FpDepths::default(),
            test_fp: FpDepths::default(),
            train_largest: largest.to_vec(),
            test_largest: largest[..2].to_vec(),
        };
        assert_eq!(e.to_json()["by_free_space"]["test"]["split"]["count"], 1);
        assert!(e.to_text().contains("test split"));
        let csv = e.to_csv();
        let rows: Vec<&str> = csv.lines().collect();
        assert_eq!(rows.len(), 1 + 4 + 2);
        assert!(rows[0].starts_with("set,environment,largest_share,"));
        assert_eq!(
            rows[4],
            "train,5,0.980000,true,12,11,0.90000,0.98000,0.98000,7,4,5"
        );
        assert_eq!(
            rows[6],
            "test,4,0.700000,false,12,11,0.60000,0.90000,0.90000,7,4,5"
        );
    }
}
