//! Training the cGAN (feature `train`): the paper's three losses on a fold of the data set.
//!
//! Per step (one batch from [`data::draw_batch`]):
//! 1. `G` maps the latents `z` and, for the identity loss, the free configurations `θ` (one
//!    forward pass over both, so batch norm sees one batch).
//! 2. `D` step, ascending eq. 2 + eq. 3: `log D(θ_free, c) + log(1 − D(G(z, c), c)) +
//!    λ_col · log(1 − D(θ_col, c))`, written as softplus losses on the logits.
//! 3. `G` step against the updated `D`: the non-saturating `−log D(G(z, c), c)` (eq. 2),
//!    feature matching (the mean of D's last hidden features over each scene's samples, real
//!    against generated), and eq. 4 `‖G(θ, c) − θ‖²` on free `θ` only; with
//!    `lambda_teacher`, also the chart teacher `‖G(z, c) − C_c(z)‖²` toward the exact chart of
//!    the scene's largest free piece (`teachers`).
//!
//! Both use Adam. Everything is a function of the seed: model initialisation, the batch
//! sampler and the order of operations; a run resumed from a checkpoint continues exactly.

//!
//! The pieces: [`TrainConfig`] (`config`), the [`Trainer`] and its step's losses (`trainer`,
//! `losses`), the batches ([`data`]), the mirrored and shifted training environments
//! (`augment`), checkpoints (`checkpoint`), the CSV log ([`LogRow`], `log`), the hold-out
//! evaluation ([`EvalScene`], `eval`) and a whole run on disk ([`run()`], `run`).

mod augment;
mod checkpoint;
mod config;
pub mod data;
mod error;
mod eval;
mod log;
mod losses;
mod run;
mod teachers;
mod trainer;

pub use augment::SHIFT_MAX;
pub use checkpoint::CHECKPOINT_DIR;
pub use config::{MAX_MARGIN_DEG, TrainConfig};
pub use error::TrainError;
pub use eval::EvalScene;
pub use log::{LOG_EVERY, LOG_FILE, LogRow};
pub use run::{RunEvent, RunSummary, run};
pub use teachers::TEACHER_RASTER;
pub use trainer::{StepStats, Trainer};

#[cfg(test)]
mod testing;
