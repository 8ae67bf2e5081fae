//! `latentplan dataset`: writes `dataset.lpds` and its manifest `dataset.json`.

use std::path::Path;

use latentplan_core::dataset::{self, Dataset};

use crate::UserError;

/// The scene families `latentplan dataset` writes.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    /// The paper's data set.
    Paper,
    /// The wild family (`latentplan_core::wild`).
    Wild,
}

/// Writes the first `count` wild scenes of `seed` into `out`, one file each.
pub fn run_wild(seed: u64, count: usize, out: &Path) -> Result<(), UserError> {
    std::fs::create_dir_all(out).map_err(|e| UserError(format!("{}: {e}", out.display())))?;
    for (i, scene) in latentplan_core::wild::scenes(seed, count)
        .iter()
        .enumerate()
    {
        let path = out.join(latentplan_core::wild::file_name(i));
        std::fs::write(&path, scene.to_json() + "\n")
            .map_err(|e| UserError(format!("{}: {e}", path.display())))?;
    }
    eprintln!(
        "wrote {count} wild scenes (seed {seed}) to {}",
        out.display()
    );
    Ok(())
}

pub fn run(seed: u64, out: &Path) -> Result<(), UserError> {
    std::fs::create_dir_all(out).map_err(|e| UserError(format!("{}: {e}", out.display())))?;
    let bar = crate::progress::bar(
        dataset::RANDOM_ENVIRONMENTS + 1,
        "labelling",
        " environments",
    );
    let data = Dataset::generate(seed, |done, _| bar.set_position(done as u64));
    bar.finish_with_message("labelled");
    let bytes = data.to_bytes();
    let bin = out.join("dataset.lpds");
    std::fs::write(&bin, &bytes).map_err(|e| UserError(format!("{}: {e}", bin.display())))?;
    let folds: Vec<_> = (0..dataset::FOLDS)
        .map(|k| {
            let f = Dataset::fold(k).expect("folds below FOLDS should exist");
            serde_json::json!({"fold": k, "test": [f.test[0], f.test[f.test.len() - 1]], "train_count": f.train.len()})
        })
        .collect();
    let free: usize = data
        .environments
        .iter()
        .map(|e| e.labels.free_count())
        .sum();
    let manifest = serde_json::json!({
        "format": "latentplan dataset",
        "format_version": dataset::FORMAT_VERSION,
        "file": "dataset.lpds",
        "bytes": bytes.len(),
        "seed": seed,
        "environments": data.environments.len(),
        "empty_environment": 0,
        "label_grid": {"step_deg": 5, "theta1": [-90, 90], "theta2": [5, 150], "points": 1110},
        "keep_out": {"shape": "disk", "center": [0.0, 0.0], "radius": dataset::KEEP_OUT_RADIUS},
        "obstacles_per_environment": [1, dataset::MAX_OBSTACLES],
        "free_share": free as f64 / (data.environments.len() * 1110) as f64,
        "folds": folds,
        "fold_rule": "fold k tests random environments 200k+1..=200k+200 and trains on the other 800 and the empty one",
    });
    let json = out.join("dataset.json");
    let text = serde_json::to_string_pretty(&manifest).expect("the manifest should serialise");
    std::fs::write(&json, text + "\n")
        .map_err(|e| UserError(format!("{}: {e}", json.display())))?;
    eprintln!(
        "wrote {} ({} bytes) and {}",
        bin.display(),
        bytes.len(),
        json.display()
    );
    Ok(())
}
