//! `latentplan eval`: the paper's metrics (docs/conventions.md) of a generator on one scene, or on a
//! fold's training and test environments (mean / std / min / max like the paper's Table 1, and
//! IoU histograms like its Fig. 7).

use std::path::{Path, PathBuf};

use latentplan_core::dataset::Dataset;
use latentplan_core::metrics::{MapMetrics, SceneTruth};
use latentplan_core::model::Generator;
use serde_json::json;

use crate::{UserError, load_scene, weights};

mod fold;
pub use fold::{FoldEval, csv_name, evaluate_fold, write_csv, write_histograms};

/// `latentplan eval` on the command line: exactly one of `--scene` and `--fold`.
#[derive(clap::Args, Debug, Clone)]
pub struct EvalCli {
    /// Score one scene file: iou, precision, sample_precision, tp, fp, fn, and the map's
    /// coverage of the target piece and edge precision (docs/conventions.md).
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
        if self.fold.is_some() && (self.refine.steps().is_some() || self.refine.map.is_some()) {
            return Err(UserError(
                "--refine and --map apply to --scene and --scenes, not to --fold".into(),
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

/// Creates (or empties) the file `path` and its folder.
pub(crate) fn create_file(path: &Path) -> Result<std::fs::File, UserError> {
    let err = |e: std::io::Error| UserError(format!("{}: {e}", path.display()));
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(err)?;
    }
    std::fs::File::create(path).map_err(err)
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
    let chosen = crate::adapt::chosen_map(g, &mask, query, &cli.refine)?;
    Ok(SceneTruth::new(&mask, query).evaluate(chosen.map.as_ref()))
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
            "iou {:.4}\nprecision {:.4}\nsample_precision {:.4}\ntp {}\nfp {}\nfn {}\ncoverage {:.4}\nedge_precision {:.4}\nfolded {:.4}\n",
            p.iou,
            p.precision,
            p.sample_precision,
            p.tp,
            p.fp,
            p.fn_,
            m.coverage,
            m.edge_precision,
            m.folded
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
            "{:<32} {:>6} {:>9} {:>7} {:>8} {:>6} {:>6}\n",
            "scene", "iou", "precision", "samples", "coverage", "edges", "folded"
        );
        for (name, m) in &rows {
            s.push_str(&format!(
                "{name:<32} {:>6.4} {:>9.4} {:>7.4} {:>8.4} {:>6.4} {:>6.4}\n",
                m.paper.iou,
                m.paper.precision,
                m.paper.sample_precision,
                m.coverage,
                m.edge_precision,
                m.folded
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
