//! The objective's weights and the optimiser's settings ([`RefineConfig`]), and where
//! refinement starts ([`Start`]).

use serde::{Deserialize, Serialize};

/// Refinement steps of the default budget (the app's, and the CLI's `--refine`).
pub const DEFAULT_STEPS: usize = 300;

/// Where refinement starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Start {
    /// `G`'s own map of the scene.
    Shipped,
    /// The identity map with `G`'s hidden features.
    Identity,
    /// Whichever of the two scores lower on the objective at step 0.
    #[default]
    Auto,
}

/// The objective's weights and the optimiser's settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RefineConfig {
    /// Latents per step.
    pub batch: usize,
    /// Adam learning rate.
    pub lr: f64,
    /// The planned budget in steps: the learning rate falls linearly over its second half to
    /// `lr_floor` times `lr` and stays there, so that the map settles instead of jittering.
    pub steps: usize,
    /// The learning rate's share left at the end of the budget.
    pub lr_floor: f64,
    /// Margin of the pose and edge penalties (degrees inside the target).
    pub margin_deg: f64,
    /// Random directions of the sliced Wasserstein distance.
    pub projections: usize,
    /// Weight of the cover term.
    pub lambda_cover: f64,
    /// Weight of the pose term.
    pub lambda_pose: f64,
    /// Weight of the edge term.
    pub lambda_edge: f64,
    /// Weight of the stretch term.
    pub lambda_stretch: f64,
    /// Stretch beyond which the stretch term starts (1: the identity map's).
    pub max_stretch: f64,
    /// Where to start.
    pub start: Start,
    /// Seed of every draw.
    pub seed: u64,
}

impl Default for RefineConfig {
    fn default() -> Self {
        RefineConfig {
            batch: 1024,
            lr: 1e-2,
            steps: DEFAULT_STEPS,
            lr_floor: 0.1,
            margin_deg: 1.0,
            projections: 32,
            lambda_cover: 1.0,
            lambda_pose: 1.0,
            lambda_edge: 1.0,
            lambda_stretch: 0.1,
            max_stretch: 3.0,
            start: Start::Auto,
            seed: 0,
        }
    }
}

impl RefineConfig {
    /// The learning rate's factor at step `step` (see [`RefineConfig::steps`]).
    ///
    /// # Example
    /// ```
    /// use latentplan_core::refine::RefineConfig;
    /// let c = RefineConfig { steps: 100, lr_floor: 0.1, ..RefineConfig::default() };
    /// assert_eq!(c.lr_factor(0), 1.0);
    /// assert_eq!(c.lr_factor(50), 1.0);
    /// assert!((c.lr_factor(75) - 0.55).abs() < 1e-12);
    /// assert!((c.lr_factor(100) - 0.1).abs() < 1e-12);
    /// assert_eq!(c.lr_factor(100), c.lr_factor(1000));
    /// ```
    pub fn lr_factor(&self, step: usize) -> f64 {
        let t = step as f64 / self.steps.max(1) as f64;
        if t <= 0.5 {
            1.0
        } else {
            1.0 - (1.0 - self.lr_floor) * ((t - 0.5) / 0.5).min(1.0)
        }
    }
}
