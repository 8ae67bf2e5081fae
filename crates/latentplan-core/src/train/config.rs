//! The configuration of a training run ([`TrainConfig`]): every option with its default, the
//! reader of `config.json` that fills options an older file lacks, and the range checks a run
//! makes before it starts.

use burn::config::Config;

use super::TrainError;
use crate::model::{DiscriminatorConfig, GeneratorConfig, fill_defaults};

/// The largest safety margin or clearance a run accepts, degrees (beyond it little free space
/// is left).
pub const MAX_MARGIN_DEG: f64 = 20.0;

/// Everything a training run depends on; saved beside the weights as `config.json`.
#[derive(Config, Debug, PartialEq)]
pub struct TrainConfig {
    /// Cross-validation fold (0..5).
    pub fold: usize,
    /// Seed of the initialisation and the sampler.
    #[config(default = 2020)]
    pub seed: u64,
    /// Optimisation steps.
    #[config(default = 20_000)]
    pub steps: usize,
    /// Scenes per batch (`B`).
    #[config(default = 32)]
    pub scenes_per_batch: usize,
    /// Latents, free and colliding configurations per scene (`S` each).
    #[config(default = 64)]
    pub samples_per_scene: usize,
    /// Jitter of the sampled configurations around their 5° grid points, degrees.
    #[config(default = 2.5)]
    pub jitter_deg: f64,
    /// Safety margin, degrees: configurations this close to a collision (on the 1° grid) count
    /// as colliding for D and are left out of the identity loss (0: the exact C-space).
    #[config(default = 0.0)]
    pub margin_deg: f64,
    /// Aim G at the largest connected component of the free space only (after the margin):
    /// free points in the other components count as colliding for D and are left out of the
    /// identity loss. Off: the whole free space, as in the paper.
    #[config(default = false)]
    pub largest_component: bool,
    /// With `largest_component`, also keep in G's target every other piece with more than
    /// this fraction of the largest's points ([`CSpace::main_components`]): where two pieces
    /// are close in size, which is the largest is hard to tell from the mask, and G is asked
    /// to cover both instead. 1: the largest piece alone. Below 1 it needs `largest_component`
    /// (training refuses it otherwise).
    ///
    /// [`CSpace::main_components`]: crate::cspace::CSpace::main_components
    #[config(default = 1.0)]
    pub piece_ratio: f64,
    /// Also train on every training environment mirrored about y = 0
    /// ([`crate::dataset::Environment::mirrored`]): twice the layouts from the same distribution, labelled
    /// exactly; the test environments stay unseen. Off: the paper's training set.
    #[config(default = false)]
    pub mirror: bool,
    /// Also train on up to this many copies of every training environment with obstacles (and,
    /// with `mirror`, of its mirror) with all obstacles shifted together by a random offset of up to
    /// [`SHIFT_MAX`](super::SHIFT_MAX) in x and y ([`crate::dataset::Environment::shifted`]; offsets that break
    /// the data set's rules are redrawn; a copy is left out if 32 draws all fail). Seeded by
    /// `seed`; the test environments stay unseen.
    /// 0: no shifted copies.
    #[config(default = 0)]
    pub shifts: usize,
    /// Weight of G's clearance loss: the mean penetration of its generated configurations
    /// into what is off G's target — the C-space obstacles, and with `margin_deg` or
    /// `largest_component` the margin and the other pieces too — grown by `clearance_deg`
    /// (degrees; 1° grid, see
    /// [`SceneSampler::with_clearance`](super::data::SceneSampler::with_clearance)). 0: the paper's losses only.
    #[config(default = 0.0)]
    pub lambda_clearance: f64,
    /// The clearance the clearance loss asks of generated configurations, degrees.
    #[config(default = 1.0)]
    pub clearance_deg: f64,
    /// Weight of G's chart-teacher loss: `|G(z, c) − C_c(z)|²` (normalised joints) on the
    /// batch's latents, where `C_c` is the exact chart of the scene's largest free piece
    /// ([`crate::chart`], sampled on a raster by [`crate::refine::Teacher`]). A chart's border
    /// runs along the piece's boundary, which the paper's squash cannot reach: train it with
    /// `generator.free_border`. Scenes without a chart have no teacher term. 0: the paper's
    /// losses only.
    #[config(default = 0.0)]
    pub lambda_teacher: f64,
    /// Weights (a `generator.bpk`) G starts from instead of its initialisation, e.g. the
    /// shipped generator to fine-tune; their architecture must be `generator`'s, but for a
    /// free-border head, which starts at zero where the weights have none. D starts fresh.
    /// Empty: G's own initialisation.
    #[config(default = "String::new()")]
    pub init: String,
    /// Adam learning rate of G.
    #[config(default = 1e-3)]
    pub lr_g: f64,
    /// Adam learning rate of D.
    #[config(default = 1e-3)]
    pub lr_d: f64,
    /// Adam β1.
    #[config(default = 0.5)]
    pub beta1: f32,
    /// Adam β2.
    #[config(default = 0.999)]
    pub beta2: f32,
    /// Fraction of the steps after which both learning rates decay linearly to zero.
    #[config(default = 0.7)]
    pub decay_from: f64,
    /// Weight of G's adversarial loss (eq. 2).
    #[config(default = 1.0)]
    pub lambda_gan: f64,
    /// Weight of the collision loss in D's objective (eq. 3).
    #[config(default = 1.0)]
    pub lambda_collision: f64,
    /// Weight of the identity loss (eq. 4).
    #[config(default = 10.0)]
    pub lambda_identity: f64,
    /// Weight of G's feature-matching loss.
    #[config(default = 1.0)]
    pub lambda_fm: f64,
    /// Steps between hold-out evaluations (and log rows with IoU).
    #[config(default = 500)]
    pub eval_every: usize,
    /// Held-out test-fold scenes evaluated during training.
    #[config(default = 8)]
    pub eval_scenes: usize,
    /// Steps between checkpoints.
    #[config(default = 1000)]
    pub checkpoint_every: usize,
    /// The generator's architecture.
    #[config(default = "GeneratorConfig::new()")]
    pub generator: GeneratorConfig,
    /// The discriminator's architecture.
    #[config(default = "DiscriminatorConfig::new()")]
    pub discriminator: DiscriminatorConfig,
}

impl TrainConfig {
    /// Reads a configuration written by [`Config::save`], filling options the file lacks
    /// (a file from before they existed) with their defaults. An option the configuration does
    /// not have is an error that names it, so a misspelt option is not silently dropped; so is
    /// a missing `fold`, which has no default. (The configuration holds numbers, strings, arrays and
    /// nested structs only; a future enum or map field would need its own rule here.)
    pub fn read(path: &std::path::Path) -> Result<TrainConfig, String> {
        let text = std::fs::read_to_string(path).map_err(|e| e.to_string())?;
        let mut value: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| e.to_string())?;
        let fold = value
            .get("fold")
            .and_then(serde_json::Value::as_u64)
            .ok_or("the configuration has no `fold`")? as usize;
        let defaults = serde_json::to_value(TrainConfig::new(fold)).map_err(|e| e.to_string())?;
        fill_defaults(&mut value, &defaults, "")?;
        serde_json::from_value(value).map_err(|e| e.to_string())
    }

    /// Refuses options out of range, naming the option (the margins, `piece_ratio` and
    /// `lambda_clearance`).
    pub(super) fn check(&self) -> Result<(), TrainError> {
        if !(0.0..=MAX_MARGIN_DEG).contains(&self.margin_deg) {
            return Err(TrainError::Invalid(format!(
                "margin_deg must be in 0..={MAX_MARGIN_DEG} degrees, found {}",
                self.margin_deg
            )));
        }
        if !(0.0..=MAX_MARGIN_DEG).contains(&self.clearance_deg) {
            return Err(TrainError::Invalid(format!(
                "clearance_deg must be in 0..={MAX_MARGIN_DEG} degrees, found {}",
                self.clearance_deg
            )));
        }
        if !(self.piece_ratio > 0.0 && self.piece_ratio <= 1.0) {
            return Err(TrainError::Invalid(format!(
                "piece_ratio must be in (0, 1], found {}",
                self.piece_ratio
            )));
        }
        if self.piece_ratio < 1.0 && !self.largest_component {
            return Err(TrainError::Invalid(format!(
                "piece_ratio {} has no effect without largest_component",
                self.piece_ratio
            )));
        }
        if !(self.lambda_clearance >= 0.0 && self.lambda_clearance.is_finite()) {
            return Err(TrainError::Invalid(format!(
                "lambda_clearance must be a number ≥ 0, found {}",
                self.lambda_clearance
            )));
        }
        if !(self.lambda_teacher >= 0.0 && self.lambda_teacher.is_finite()) {
            return Err(TrainError::Invalid(format!(
                "lambda_teacher must be a number ≥ 0, found {}",
                self.lambda_teacher
            )));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A configuration file from before an option existed loads with that option's default;
    /// an unknown option is an error naming it.
    #[test]
    fn config_files_fill_missing_options_and_reject_unknown_ones() {
        let dir = std::env::temp_dir().join(format!("lp-config-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("a temporary folder");
        let c = TrainConfig::new(2)
            .with_steps(123)
            .with_largest_component(true);
        let mut v = serde_json::to_value(&c).expect("a config serialises");
        let p = dir.join("full.json");
        std::fs::write(&p, v.to_string()).expect("a written file");
        assert_eq!(TrainConfig::read(&p).expect("the file loads"), c);
        let o = v.as_object_mut().expect("an object");
        o.remove("largest_component");
        o.remove("margin_deg");
        o["generator"]
            .as_object_mut()
            .expect("an object")
            .remove("gate");
        let p = dir.join("old.json");
        std::fs::write(&p, v.to_string()).expect("a written file");
        let old = TrainConfig::read(&p).expect("the file loads");
        assert_eq!(old, c.clone().with_largest_component(false));
        v["generator"]["gatee"] = serde_json::json!(true);
        let p = dir.join("typo.json");
        std::fs::write(&p, v.to_string()).expect("a written file");
        let e = TrainConfig::read(&p).expect_err("a typo is an error");
        assert!(e.contains("generator.gatee"), "{e}");
        v.as_object_mut().expect("an object").remove("fold");
        std::fs::write(&p, v.to_string()).expect("a written file");
        let e = TrainConfig::read(&p).expect_err("no fold is an error");
        assert!(e.contains("fold"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }

    /// `trained/config.json` loads (the README's reproduction command trains from it) and is
    /// the configuration the shipped model card records.
    #[test]
    fn the_shipped_configuration_loads_and_matches_its_model_card() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../trained");
        let config = TrainConfig::read(&root.join("config.json")).expect("trained/config.json");
        let card = crate::model::ModelCard::from_json(
            &std::fs::read_to_string(root.join("model.json")).expect("trained/model.json"),
        )
        .expect("the model card reads");
        let p = std::env::temp_dir().join(format!("lp-card-config-{}.json", std::process::id()));
        std::fs::write(&p, card.training.to_string()).expect("a written file");
        let recorded = TrainConfig::read(&p).expect("the card's configuration loads");
        std::fs::remove_file(&p).ok();
        assert_eq!(config, recorded);
        assert_eq!(config.steps, card.steps);
    }
}
