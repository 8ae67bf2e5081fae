//! The model card written beside a trained generator (`model.json`): what was trained, on
//! what, how long, on which machine, and what it scores.
//!
//! Written with its keys in alphabetical order at every level (as `serde_json` sorts an
//! object's keys), two-space indented, with a final newline.

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::{DiscriminatorConfig, GeneratorConfig};
use crate::metrics::Metrics;

/// Reads a card's architecture through [`GeneratorConfig::from_json`].
fn read_architecture<'de, D: serde::Deserializer<'de>>(d: D) -> Result<GeneratorConfig, D::Error> {
    let value = Value::deserialize(d)?;
    GeneratorConfig::from_json(&value).map_err(serde::de::Error::custom)
}

/// Writes a card's architecture, leaving out `free_border` where it is off (as every card
/// from before the option has it).
fn write_architecture<S: serde::Serializer>(c: &GeneratorConfig, s: S) -> Result<S::Ok, S::Error> {
    let mut value = serde_json::to_value(c).map_err(serde::ser::Error::custom)?;
    if let (false, Some(object)) = (c.free_border, value.as_object_mut()) {
        object.remove("free_border");
    }
    value.serialize(s)
}

/// A trained generator's model card.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelCard {
    /// The generator's architecture (what its weights decode into); a card from before an
    /// option existed reads with its default ([`GeneratorConfig::from_json`]), and
    /// `free_border` is written only where it is on, so such a card writes back as it was.
    #[serde(
        deserialize_with = "read_architecture",
        serialize_with = "write_architecture"
    )]
    pub architecture: GeneratorConfig,
    /// Seed of the data set the fold was drawn from.
    pub dataset_seed: u64,
    /// The discriminator it was trained against.
    pub discriminator: DiscriminatorCard,
    /// The map's figures on the empty scene.
    pub empty_scene: SceneFigures,
    /// The latent of the first metric sample (the cell centre convention).
    pub first_latent: [f64; 2],
    /// The fold trained on.
    pub fold: usize,
    /// `latentplan generator`.
    pub format: String,
    /// The latent grid the metrics sample (181 × 146).
    pub latent_grid_for_metrics: [usize; 2],
    /// The latent MLP's shape.
    pub latent_mlp: LatentMlp,
    /// The machine it was trained on.
    pub machine: Machine,
    /// The fold's evaluation (test and train environments), when it was evaluated.
    pub metrics: Option<Value>,
    /// The same evaluation of the f32 weights, when the shipped file was converted to f16.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub metrics_f32: Option<Value>,
    /// A note on the run (machine load, …).
    pub note: Option<String>,
    /// The generator's parameters.
    pub parameters: usize,
    /// The map's figures on the reference scene, which the shipped-weights test reproduces.
    pub reference_scene: ReferenceScene,
    /// The training seed.
    pub seed: u64,
    /// Training steps.
    pub steps: usize,
    /// The whole training configuration.
    pub training: Value,
    /// Wall time of the training run, seconds.
    pub wall_time_s: f64,
    /// The weights' file name.
    pub weights: String,
    /// Its size in bytes.
    pub weights_bytes: u64,
    /// What a conversion of the weights changed (`latentplan half`), if there was one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weights_precision: Option<String>,
}

/// The discriminator of a model card.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DiscriminatorCard {
    /// Its architecture.
    pub architecture: DiscriminatorConfig,
    /// Its parameters.
    pub parameters: usize,
}

/// A scene's map figures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SceneFigures {
    /// The figures.
    pub metrics: Metrics,
}

/// The reference scene and the map's figures on it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReferenceScene {
    /// The scene file, relative to the repository.
    pub file: String,
    /// The figures.
    pub metrics: Metrics,
}

/// The latent MLP's shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct LatentMlp {
    /// Hidden layers.
    pub depth: usize,
    /// Fourier feature bands of the latent.
    pub fourier_bands: usize,
    /// Hidden width.
    pub width: usize,
}

/// The machine a model was trained on.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Machine {
    /// `target_arch`.
    pub arch: String,
    /// Cores available to the process.
    pub cores: usize,
    /// The CPU's model name.
    pub cpu: String,
    /// `target_os`.
    pub os: String,
}

impl Machine {
    /// This machine.
    pub fn this() -> Machine {
        let cpu = std::fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(|t| {
                t.lines()
                    .find(|l| l.starts_with("model name"))
                    .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
            })
            .unwrap_or_else(|| "unknown".into());
        Machine {
            arch: std::env::consts::ARCH.into(),
            cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
            cpu,
            os: std::env::consts::OS.into(),
        }
    }
}

impl ModelCard {
    /// Reads a card.
    ///
    /// # Errors
    /// When `text` is not JSON or lacks a field of the card.
    pub fn from_json(text: &str) -> Result<ModelCard, serde_json::Error> {
        serde_json::from_str(text)
    }

    /// The card's text: keys sorted at every level, two-space indented, a final newline.
    pub fn to_json(&self) -> String {
        // Through a `Value`, whose objects keep their keys sorted.
        let v = serde_json::to_value(self).expect("a model card serializes");
        serde_json::to_string_pretty(&v).expect("a JSON value prints") + "\n"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every card in `trained/` reads, and writes back to exactly its text.
    #[test]
    fn every_committed_card_round_trips_byte_for_byte() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../trained");
        let mut stack = vec![root];
        let mut seen = 0;
        while let Some(dir) = stack.pop() {
            for entry in std::fs::read_dir(&dir).expect("trained/ is readable") {
                let path = entry.expect("a directory entry").path();
                if path.is_dir() {
                    stack.push(path);
                } else if path.file_name().is_some_and(|n| n == "model.json") {
                    let text = std::fs::read_to_string(&path).expect("readable");
                    let card = ModelCard::from_json(&text)
                        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                    assert_eq!(card.to_json(), text, "{}", path.display());
                    seen += 1;
                }
            }
        }
        assert!(seen >= 2, "found {seen} model cards");
    }
}
