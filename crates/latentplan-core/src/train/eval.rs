//! Scoring the generator on held-out scenes during training: each test-fold scene with its
//! exact 1° C-space ([`EvalScene`]), scored the paper's way, and their means.

use super::{TrainConfig, TrainError};
use crate::collision::CollisionChecker;
use crate::cspace::{CSpace, JointGrid};
use crate::dataset::{Dataset, Environment};

use crate::metrics::{self, Metrics};
use crate::model::{Generator, SceneGenerator};

/// A held-out scene with its exact 1° C-space, scored the paper's way.
#[derive(Debug, Clone)]
pub struct EvalScene {
    /// The environment's index in the data set.
    pub env: usize,
    mask: crate::mask::Mask,
    checker: CollisionChecker,
    truth: CSpace,
}

impl EvalScene {
    /// Prepares environment `env`.
    pub fn new(env: usize, e: &Environment) -> EvalScene {
        let checker = CollisionChecker::new(&e.mask);
        let truth = CSpace::compute_with(&checker, JointGrid::EVALUATION);
        EvalScene {
            env,
            mask: e.mask,
            checker,
            truth,
        }
    }

    /// The paper's metrics of `g` on this scene.
    pub fn score(&self, g: &Generator) -> Metrics {
        let map = SceneGenerator::new(g, &self.mask);
        metrics::score(&self.truth, &self.checker, &metrics::samples(&map))
    }
}

/// The hold-out scenes of `config`'s fold: `eval_scenes` of its test environments, evenly
/// spaced.
pub(super) fn holdout_scenes(
    config: &TrainConfig,
    dataset: &Dataset,
) -> Result<Vec<EvalScene>, TrainError> {
    let fold = Dataset::fold(config.fold)
        .ok_or_else(|| TrainError::Invalid(format!("fold {} is not in 0..5", config.fold)))?;
    let n = config.eval_scenes.min(fold.test.len());
    let stride = fold.test.len() / n.max(1);
    Ok((0..n)
        .map(|i| fold.test[i * stride])
        .map(|e| EvalScene::new(e, &dataset.environments[e]))
        .collect())
}

/// The mean IoU, precision and sample precision of `g` over `scenes`.
pub(super) fn mean_metrics(scenes: &[EvalScene], g: &Generator) -> (f64, f64, f64) {
    let m: Vec<Metrics> = scenes.iter().map(|s| s.score(g)).collect();
    let k = m.len().max(1) as f64;
    (
        m.iter().map(|x| x.iou).sum::<f64>() / k,
        m.iter().map(|x| x.precision).sum::<f64>() / k,
        m.iter().map(|x| x.sample_precision).sum::<f64>() / k,
    )
}
