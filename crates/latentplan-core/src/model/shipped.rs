//! The shipped generator: `trained/generator.bpk`, embedded in every binary that uses the core.

use super::{Generator, ModelError};

/// The embedded burnpack bytes of `trained/generator.bpk`.
pub static SHIPPED_WEIGHTS: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../trained/generator.bpk"
));

/// Decodes the shipped generator (inference mode, CPU). A file that is empty or does not fit
/// the current architecture is an error, not a panic.
pub fn shipped() -> Result<Generator, ModelError> {
    if SHIPPED_WEIGHTS.is_empty() {
        return Err(ModelError::Decode(
            "the shipped weights file trained/generator.bpk is empty".into(),
        ));
    }
    Generator::from_bytes(SHIPPED_WEIGHTS)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics;
    use crate::model::{GeneratorConfig, ModelCard};

    const MODEL_CARD: &str = include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../trained/model.json"
    ));
    const REFERENCE_SCENE: &str = include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/two-obstacles.scene.json"
    ));

    /// The shipped file decodes into the current architecture, is the architecture its model
    /// card records, and reproduces the card's metrics on the card's reference scene.
    #[test]
    fn the_shipped_weights_reproduce_the_recorded_metrics() {
        let g =
            shipped().expect("trained/generator.bpk should decode into the current architecture");
        let card = ModelCard::from_json(MODEL_CARD).expect("trained/model.json is a model card");
        assert_eq!(
            card.architecture,
            GeneratorConfig::default(),
            "the default architecture must be the shipped one"
        );
        assert_eq!(
            card.reference_scene.file,
            "examples/two-obstacles.scene.json"
        );
        let want = card.reference_scene.metrics;
        let mask = crate::Scene::from_json(REFERENCE_SCENE)
            .expect("the reference scene should parse")
            .mask();
        let got = metrics::evaluate(&g.scene(&mask), &mask);
        // The same arithmetic gives the same counts; allow a few grid points for another CPU's
        // floating point (a latent that rounds to the neighbouring degree).
        let close = |a: usize, b: usize| a.abs_diff(b) <= 3;
        assert!(
            close(got.tp, want.tp) && close(got.fp, want.fp) && close(got.fn_, want.fn_),
            "got {got:?}, recorded {want:?}"
        );
        assert!((got.iou - want.iou).abs() < 1e-3 && (got.precision - want.precision).abs() < 1e-3);
    }

    /// The shipped file is the f16 one (`latentplan half`): half the bytes of f32, which the
    /// page downloads.
    #[test]
    fn the_shipped_file_fits_the_size_budget() {
        assert!(
            SHIPPED_WEIGHTS.len() <= 1024 * 1024,
            "{} bytes",
            SHIPPED_WEIGHTS.len()
        );
    }
}
