//! The latentplan app: an egui front end to latent-space planning (Ando et al., CoRL 2020).
//!
//! Three linked views — the xy [workspace](views::workspace), the [joint space](views::joint)
//! and the [latent square](views::latent) — over one [document](doc::Doc) whose derived state
//! (C-space, the generator's mapping, the path and its validation) lives in the
//! [pipeline](pipeline::Pipeline). [`app::LatentPlanApp`] is the eframe host; `main.rs` starts
//! it natively or in the browser.
#![warn(missing_docs)]

pub mod app;
pub mod doc;
pub mod pipeline;
pub mod plan;
pub mod platform;
pub mod share;
pub mod views;

pub use app::LatentPlanApp;

/// Where configurations come from, and a message when the preferred source failed.
pub fn mapping_source() -> (pipeline::Source, Option<String>) {
    (pipeline::Source::Identity, None)
}
