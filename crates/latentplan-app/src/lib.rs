//! The latentplan app: an egui front end to latent-space planning (Ando et al., CoRL 2020).
//!
//! Three linked views — the xy [workspace](views::workspace), the [joint space](views::joint)
//! and the [latent square](views::latent) — over one [document](doc::Doc) whose derived state
//! (C-space, the generator's mapping, the path and its validation) lives in the
//! [pipeline](pipeline::Pipeline). [`app::LatentPlanApp`] is the eframe host; `main.rs` starts
//! it natively or in the browser.
#![warn(missing_docs)]

pub mod app;
pub mod background;
pub mod console;
pub mod doc;
pub mod fonts;
pub mod link;
pub mod pipeline;
pub mod plan;
pub mod platform;
pub mod views;

pub use app::LatentPlanApp;
use latentplan_core::model::MapSource;

/// The shipped generator, or — when its weights fail to decode — the identity map and a
/// message saying so (the app stays usable either way).
pub fn mapping_source() -> (MapSource, Option<String>) {
    source_from(latentplan_core::model::shipped())
}

/// The source for a decoded (or failed) generator.
pub fn source_from(
    generator: Result<latentplan_core::model::Generator, latentplan_core::model::ModelError>,
) -> (MapSource, Option<String>) {
    match generator {
        Ok(g) => (MapSource::generator(g, "the shipped cGAN generator"), None),
        Err(e) => (
            MapSource::Identity,
            Some(format!(
                "The generator's weights could not be loaded ({e}). Showing the identity map θ = z instead: \
                 everything works, but the mapping ignores the obstacles, so latent paths may collide."
            )),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn undecodable_weights_give_the_identity_and_say_so() {
        let (source, message) = source_from(latentplan_core::model::Generator::from_bytes(
            b"not a burnpack file",
        ));
        assert!(matches!(source, MapSource::Identity));
        let message = message.expect("a message");
        assert!(
            message.contains("could not be loaded") && message.contains("identity map"),
            "{message}"
        );
    }
}
