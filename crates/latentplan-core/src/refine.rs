//! Adapting the generator to the scene in front of the user: fine-tune a copy of `G`, with its
//! condition folded in ([`SceneGenerator`]), against that scene's exact C-space.
//!
//! The shipped `G` was trained on the paper's scene distribution. On other scenes (many small
//! obstacles, walls, shapes next to the base) its map leaks into obstacles or collapses onto a
//! strip of the free space. One scene offers what training could not: its exact 1° C-space,
//! computed in milliseconds. [`Refiner`] uses it directly, without a discriminator.
//!
//! # The objective
//! Every step draws `batch` latents `z` (jittered strata over `[0, 1]²`), one 8-neighbour `z'`
//! of each at the A* grid's spacing (1/128), and as many exact samples of the *target piece*
//! ([`CSpace::target_piece`]) at least `cover_depth_deg` inside it; `G` maps `z` and `z'` in
//! one pass. In degrees:
//! - **cover** — sliced Wasserstein distance between `G(z)` and the target samples
//!   (`projections` random directions; sorting does the matching): the map spreads over the
//!   whole target piece, uniformly, instead of a strip of it. The samples lie deeper than the
//!   margin, so that this term never pulls the map across the line the pose term holds;
//! - **pose** — `relu(m − s(θ))²` for `θ = G(z), G(z')`, where `s` is the signed distance to
//!   the target's boundary ([`JointField::signed_distance`]) and `m` the margin: generated
//!   poses stay `m` degrees inside the target (so off obstacles and off the other pieces);
//! - **edge** — the same penalty at three points along the joint segment from `G(z)` to
//!   `G(z')`, one drawn in each third anew each step: a latent path is only as valid as its
//!   edges, and a segment between two free poses can still cross a thin C-space obstacle;
//! - **stretch** — `relu(r − k)²` for the stretch `r = |G(z') − G(z)| / |z' − z|` (degrees per
//!   degree of the identity map) beyond `k`: long latent edges are where paths jump.
//!
//! The losses are computed here in plain Rust; their gradient with respect to the generated
//! configurations goes back through burn's autodiff as `Σ θ · ∂L/∂θ`, the same device the
//! training's clearance loss uses.
//!
//! # Why these weights
//! Latent A* hugs obstacles, so its paths run along the edge of the map's image; measured with
//! the CLI's `bench adapt` (and a breakdown of every failing path), nearly all its invalid
//! paths ran *through a generated node* in collision, most of them more than 3° deep: a thin
//! membrane of latents left over a C-space island (a piece with a hole) or a thin wall, which
//! A* crosses because it is short in joint space. The defaults push that membrane out: pose and
//! edge weights of 8 against the cover's 1 (rising from 1 over the first half of the budget), a
//! margin of 1.5°, cover samples 2° deep, and the edge's points drawn anew each step. On four
//! of the worst wild scenes and three of fold 0's, that took latent A* without repair from 64 %
//! to 86 % valid, at a coverage of 0.79 instead of 0.87 (`docs/planning.md`, "Tuning the
//! objective").
//!
//! One more thing the objective's gradient needs: `G`'s output is squashed,
//! `sigmoid(logit(z) + Δ)`, so the gradient reaching a generated coordinate `p` is scaled by
//! `p(1 − p)`, about 0.003 at the latent grid's outer cells. Those latents hardly moved off
//! the joint-limit box's edge, and where that edge is in collision they stayed in it (black
//! rows along the latent view's border). The step scales the gradient back up by
//! `0.25 / (p(1 − p))`, at most [`RefineConfig::border_gain`] (40). Over four seeds on the same
//! seven scenes, precision rose from 0.986 to 0.993 and edge precision from 0.991 to 0.994, at
//! a coverage of 0.775 instead of 0.787; latent A*'s valid share did not change (293 against
//! 295 of 350, where seeds alone spread it over 282–303).
//!
//! # Toward a chart
//! The squash above keeps the latent square's border on the joint box's border, so a map of
//! that form covers every C-space obstacle, however it is trained. A scene's exact chart
//! ([`crate::chart`]) has its border on the piece's own boundary instead. To regress `G`
//! toward it ([`RefineConfig::toward_chart`], the CLI's `--map chart-adapted`), the map gets a
//! free-border head `w` added after the squash ([`SceneGenerator::with_free_border`]) and the
//! target a [`Teacher`] (the chart sampled on a 257 × 257 raster, read bilinearly;
//! [`Target::with_teacher`]). Two terms replace the cover term:
//! - **teacher** — `|G(z) − C(z)|²` in degrees, for `z` and `z'`;
//! - **shape** — `|(G(z') − G(z)) − (C(z') − C(z))|² / |z' − z|²` (the edge's length in degrees
//!   of the identity map): each latent edge steps as the chart's does, which keeps `G` from
//!   folding where the chart does not and its latent neighbours as close as the chart's.
//!
//! The pose and edge penalties stay (the chart's border runs close to the obstacles and `G`
//! only comes near it), the border gain is off (the free-border head's gradient is not
//! squashed), and a tenth of each step's latents lie on the square's border
//! ([`RefineConfig::border_share`]), where the planner's graph has a row of nodes that the
//! strata inside would never draw.
//!
//! A small piece needs two more things. Its area-equalised chart has latent cells a fraction
//! of a degree across (0.2° and 0.14° on seed 7's wild scenes 12 and 10), and `G`, whose errors
//! toward the chart were 0.2–0.4° there, folded a fifth of their latent cells. So the map is
//! first placed in the frame of the piece's bounding box, 3° wider
//! ([`RefineConfig::frame_to_piece`], [`SceneGenerator::with_frame`]):
//! `θ = lo + span · (sigmoid(logit(z) + Δ) + w)`, where the network's errors are a share of the
//! frame instead of the joint box. And the shape term's weight is divided by the piece's share
//! of the box ([`RefineConfig::shape_per_share`]). The budget toward a chart is
//! [`CHART_STEPS`] (1,200) steps of 256 latents rather than 300 of 1024: more, smaller steps fold
//! fewer cells. Toward a chart the pose and edge penalties read their signed distance on the
//! points the chart is laid over (the piece less the rim an obstacle nearly touches,
//! [`Target::toward_chart`]), 0.75° inside them: the 1° grid does not see a tip that reaches
//! between its points, and the chart's trim has read the exact clearance there.
//! `docs/planning.md` gives what it reaches.
//!
//! Toward a teacher the loop also keeps a checkpoint of the map every ten steps from step 20
//! where the teacher term's level (its median over the last five steps) is the lowest of the
//! checkpoints yet; a run that ends more than [`DIVERGED`] times that level has diverged and
//! hands the checkpoint's map over instead ([`Refiner::result`]).
//!
//! # Start
//! [`Start::Shipped`] starts from `G`'s own map, [`Start::Identity`] from `θ = z` with `G`'s
//! hidden features ([`SceneGenerator::identity_like`]), and [`Start::Auto`] from whichever of
//! the two scores lower on the objective at step 0 (a collapsed map is a worse start than the
//! identity).
//!
//! Everything is a pure function of the seed; the work can be done in chunks of any size
//! ([`Refiner::run`]), so that the app can spend a few milliseconds a frame on it.
//!
//! The pieces: [`RefineConfig`] and [`Start`] (`config`), the [`Target`] (`target`), the
//! objective (`objective`), the loop ([`Refiner`], `refiner`) and the choice between the
//! shipped and the adapted map ([`Choice`], [`Choosing`], `choice`).
//!
//! [`SceneGenerator`]: crate::model::SceneGenerator
//! [`SceneGenerator::with_frame`]: crate::model::SceneGenerator::with_frame
//! [`SceneGenerator::identity_like`]: crate::model::SceneGenerator::identity_like
//! [`SceneGenerator::with_free_border`]: crate::model::SceneGenerator::with_free_border
//! [`CSpace::target_piece`]: crate::cspace::CSpace::target_piece
//! [`JointField::signed_distance`]: crate::field::JointField::signed_distance

mod choice;
mod config;
mod objective;
mod refiner;
mod target;
mod teacher;

pub use choice::{Choice, Choosing, KEEP_SHIPPED_COVERAGE, MapScore};
pub use config::{
    CHART_STEPS, DEFAULT_STEPS, FRAME_PAD_DEG, RefineConfig, SHAPE_SHARE_FLOOR, Start,
};
pub use objective::RefineStats;
pub use refiner::{DIVERGED, Refiner};
pub use target::{RefineError, Target};
pub use teacher::Teacher;

#[cfg(test)]
mod testing;
