//! The objective's weights and the optimiser's settings ([`RefineConfig`]), and where
//! refinement starts ([`Start`]).

use serde::{Deserialize, Serialize};

/// Refinement steps of the default budget (the CLI's `--refine`).
pub const DEFAULT_STEPS: usize = 300;

/// Refinement steps of the default budget toward a chart (the app's, and the CLI's `--map
/// chart-adapted`), each at a quarter of the batch of [`DEFAULT_STEPS`]'
/// ([`RefineConfig::toward_chart`]): more, smaller steps fold fewer latent cells (on the wild
/// scenes of seed 7, in about the same time: 512 × 500 folded 1.24 % of the cells, 256 × 800
/// 0.99 %). 1,200 steps, half as long again, folded 0.87 % against 1.08 % at 800 on the charts
/// of 2026-12-25, with latent A* valid without repair on 98.47 % of the pairs against 97.60 %.
pub const CHART_STEPS: usize = 1200;

/// The least share of the joint box that [`RefineConfig::shape_per_share`] divides by.
pub const SHAPE_SHARE_FLOOR: f64 = 0.002;

/// Degrees the frame of [`RefineConfig::frame_to_piece`] reaches past the piece's bounding
/// box on every side.
pub const FRAME_PAD_DEG: f64 = 3.0;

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
    /// How deep inside the target piece (degrees, by its signed distance) the cover term's
    /// samples lie: 0 samples the whole piece; a depth near the margin keeps the cover term
    /// from pulling the map across the boundary the pose term pushes it back from.
    pub cover_depth_deg: f64,
    /// Random directions of the sliced Wasserstein distance.
    pub projections: usize,
    /// Weight of the cover term.
    pub lambda_cover: f64,
    /// Weight of the pose term.
    pub lambda_pose: f64,
    /// Weight of the edge term.
    pub lambda_edge: f64,
    /// Where in the budget (shares of it, from and to) the pose and edge weights rise linearly
    /// from 1 (the cover's weight) to `lambda_pose` and `lambda_edge` (`[0, 0]`: at full
    /// weight from the start). Hard penalties from the first step fold a leaking map onto a
    /// corner of the target; the ramp lets the cover term spread it first.
    pub penalty_ramp: [f64; 2],
    /// The most the objective's gradient at a generated coordinate `p` is scaled up by, to
    /// undo the output squash's `p(1 − p)` ([`RefineConfig::border_gain_at`]; 1: not at all).
    /// Without it the latents along the square's border barely move off the joint-limit box's
    /// edge, even where that edge is in collision.
    pub border_gain: f64,
    /// Weight of the stretch term.
    pub lambda_stretch: f64,
    /// Stretch beyond which the stretch term starts (1: the identity map's).
    pub max_stretch: f64,
    /// Weight of the teacher term (0: none), where the target has a teacher
    /// ([`Target::with_teacher`](super::Target::with_teacher)): the squared distance in degrees
    /// from `G(z)` to the teacher's map at `z`.
    pub lambda_teacher: f64,
    /// Weight of the shape term (0: none), with a teacher: the squared difference between a
    /// latent edge's joint step under `G` and under the teacher, over the edge's length (a guard
    /// against folds: a map whose every edge turns as the unfolded teacher's does folds nothing).
    pub lambda_shape: f64,
    /// Whether the shape term's weight is divided by the target piece's share of the joint box
    /// (at least [`SHAPE_SHARE_FLOOR`]): an area-equalised chart of a small piece takes steps
    /// of about the square root of that share of the identity's, so its latent cells are that
    /// much smaller, and an error in a step that would not fold a large piece's cell folds a
    /// small one's.
    pub shape_per_share: bool,
    /// The share of each step's latents drawn on the square's border (0: none; the strata
    /// cover the inside only). The planner's graph has its border nodes at `z = 0` and `1`,
    /// which a map with a free-border head must place inside the piece too.
    pub border_share: f64,
    /// Whether the map is placed in the frame of the target piece's bounding box (padded by
    /// [`FRAME_PAD_DEG`]) before it is refined, given a free-border head where it has none
    /// ([`SceneGenerator::with_frame`](crate::model::SceneGenerator::with_frame)): the network's
    /// errors then scale with the piece, which a small piece's chart needs. Either start
    /// ([`Start`]) is then placed in the frame: `G`'s map or the identity squeezed into it.
    pub frame_to_piece: bool,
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
            margin_deg: 1.5,
            cover_depth_deg: 2.0,
            projections: 32,
            lambda_cover: 1.0,
            lambda_pose: 8.0,
            lambda_edge: 8.0,
            penalty_ramp: [0.0, 0.5],
            border_gain: 40.0,
            lambda_stretch: 0.1,
            max_stretch: 3.0,
            lambda_teacher: 0.0,
            lambda_shape: 0.0,
            shape_per_share: false,
            border_share: 0.0,
            frame_to_piece: false,
            start: Start::Auto,
            seed: 0,
        }
    }
}

impl RefineConfig {
    /// The settings for regressing the generator toward a teacher, a chart of the target piece
    /// ([`Target::toward_chart`](super::Target::toward_chart)): the teacher and shape terms in
    /// place of the cover term, the pose and edge penalties kept (a generator's smooth map only
    /// comes near the chart, and the chart's border runs close to the obstacles) with a margin
    /// of 0.75° inside the points the chart keeps (swept on seed 7's wild scenes: 0, 0.5, 0.75,
    /// 1 and 1.5° gave latent A* valid without repair 97.93, 98.87, 99.20, 99.00 and 98.93 %),
    /// no border gain (the free-border head's gradient is not squashed).
    /// The map is placed in the piece's frame first ([`RefineConfig::frame_to_piece`]), and
    /// the shape term weighs in per the piece's share of the box
    /// ([`RefineConfig::shape_per_share`]); the budget is [`CHART_STEPS`] steps of 256 latents.
    pub fn toward_chart() -> RefineConfig {
        RefineConfig {
            batch: 256,
            steps: CHART_STEPS,
            lambda_cover: 0.0,
            lambda_teacher: 1.0,
            lambda_shape: 150.0,
            shape_per_share: true,
            border_share: 0.1,
            border_gain: 1.0,
            frame_to_piece: true,
            margin_deg: 0.75,
            ..RefineConfig::default()
        }
    }

    /// The settings in force at step `step`: the pose and edge weights on their ramp
    /// ([`RefineConfig::penalty_ramp`]).
    ///
    /// # Example
    /// ```
    /// use latentplan_core::refine::RefineConfig;
    /// let c = RefineConfig { steps: 100, penalty_ramp: [0.2, 0.6], lambda_pose: 9.0, ..RefineConfig::default() };
    /// assert_eq!(c.at_step(0).lambda_pose, 1.0);
    /// assert_eq!(c.at_step(20).lambda_pose, 1.0);
    /// assert_eq!(c.at_step(40).lambda_pose, 5.0);
    /// assert_eq!(c.at_step(60).lambda_pose, 9.0);
    /// assert_eq!(c.at_step(500).lambda_pose, 9.0);
    /// let sharp = RefineConfig { penalty_ramp: [0.0, 0.0], ..c };
    /// assert_eq!(sharp.at_step(0).lambda_pose, 9.0);
    /// ```
    pub fn at_step(&self, step: usize) -> RefineConfig {
        let [from, to] = self.penalty_ramp.map(|share| share * self.steps as f64);
        let t = step as f64;
        let r = if t >= to {
            1.0
        } else if t <= from {
            0.0
        } else {
            (t - from) / (to - from)
        };
        let rise = |lambda: f64| lambda.min(1.0) + (lambda - lambda.min(1.0)) * r;
        RefineConfig {
            lambda_pose: rise(self.lambda_pose),
            lambda_edge: rise(self.lambda_edge),
            ..self.clone()
        }
    }

    /// The gradient's scale at a generated coordinate `p` (normalised, in `[0, 1]`): the
    /// squash's slope at the centre over its slope at `p`, `0.25 / (p(1 − p))`, at most
    /// [`RefineConfig::border_gain`].
    ///
    /// # Example
    /// ```
    /// use latentplan_core::refine::RefineConfig;
    /// let c = RefineConfig { border_gain: 10.0, ..RefineConfig::default() };
    /// assert_eq!(c.border_gain_at(0.5), 1.0);
    /// assert!((c.border_gain_at(0.1) - 0.25 / 0.09).abs() < 1e-12);
    /// assert_eq!(c.border_gain_at(0.001), 10.0);
    /// assert_eq!(c.border_gain_at(1.0), 10.0);
    /// let off = RefineConfig { border_gain: 1.0, ..c };
    /// assert_eq!(off.border_gain_at(0.01), 1.0);
    /// ```
    pub fn border_gain_at(&self, p: f64) -> f64 {
        let slope = p * (1.0 - p);
        if slope <= 0.0 {
            return self.border_gain.max(1.0);
        }
        (0.25 / slope).clamp(1.0, self.border_gain.max(1.0))
    }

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
