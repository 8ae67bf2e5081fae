//! latentplan: collision-free path planning in the latent space of a conditional GAN
//! (Ando et al., CoRL 2020) for a planar 2-link arm.
//!
//! The geometry follows `docs/conventions.md`: [`kinematics`] (the arm), [`scene`] (the JSON scene
//! format), [`mask`] (the 32 × 24 obstacle mask), [`collision`] (exact and continuous checks),
//! [`cspace`] (labels on joint grids) and [`dataset`] (the paper's random environments).
#![warn(missing_docs)]

pub mod arena;
pub mod chart;
pub mod collision;
pub mod cspace;
pub mod dataset;
pub mod field;
pub mod geometry;
pub mod kinematics;
pub mod latent;
pub mod mask;
pub mod metrics;
pub mod model;
pub mod planner;
#[cfg(feature = "refine")]
pub mod refine;
pub mod scene;
#[cfg(feature = "train")]
pub mod train;
pub mod wild;

pub use collision::CollisionChecker;
pub use cspace::{CSpace, JointGrid};
pub use kinematics::Joints;
pub use mask::Mask;
pub use scene::{Scene, SceneError, Shape};
