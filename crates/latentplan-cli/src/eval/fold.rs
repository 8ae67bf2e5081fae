//! A fold's scores (`latentplan eval --fold`, `train`, `cv`): per environment, the paper's
//! metrics and the share of its free space in the largest piece; the Table 1 statistics as
//! text and JSON, the per-environment CSV and the IoU histograms.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use indicatif::ProgressBar;
use latentplan_core::dataset::Dataset;
use latentplan_core::metrics::{self, FpDepths, Metrics, Summary};
use latentplan_core::model::Generator;
use serde::Serialize;
use serde_json::json;

use super::create_file;
use crate::csv_out::{self, fixed};
use crate::{UserError, plot};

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
        let sets = [
            ("train", &self.train_envs, &self.train, &self.train_largest),
            ("test", &self.test_envs, &self.test, &self.test_largest),
        ];
        csv_out::text_or_header(sets.into_iter().flat_map(|(set, envs, m, l)| {
            debug_assert!(envs.len() == m.len() && m.len() == l.len());
            envs.iter()
                .zip(m)
                .zip(l)
                .map(move |((&environment, x), &share)| EnvLine {
                    set,
                    environment,
                    largest_share: share,
                    one_piece: share >= metrics::ONE_PIECE_SHARE,
                    free: x.tp + x.fn_,
                    generated: x.tp + x.fp,
                    iou: x.iou,
                    precision: x.precision,
                    sample_precision: x.sample_precision,
                    tp: x.tp,
                    fp: x.fp,
                    fn_: x.fn_,
                })
        }))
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

/// A line of the per-environment CSV ([`FoldEval::to_csv`]).
#[derive(Default, Serialize)]
struct EnvLine {
    set: &'static str,
    environment: usize,
    #[serde(serialize_with = "fixed::<6, _>")]
    largest_share: f64,
    one_piece: bool,
    free: usize,
    generated: usize,
    #[serde(serialize_with = "fixed::<5, _>")]
    iou: f64,
    #[serde(serialize_with = "fixed::<5, _>")]
    precision: f64,
    #[serde(serialize_with = "fixed::<5, _>")]
    sample_precision: f64,
    tp: usize,
    fp: usize,
    #[serde(rename = "fn")]
    fn_: usize,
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
    let b = crate::progress::bar(
        fold.train.len() + fold.test.len(),
        "scoring",
        " environments",
    );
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
