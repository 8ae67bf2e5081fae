//! Helpers of the command line's unit tests.

use latentplan_core::model::{Generator, GeneratorConfig};

/// A tiny fresh generator (near the identity), quick to build and to adapt.
pub fn tiny_generator() -> Generator {
    GeneratorConfig::new()
        .with_width(8)
        .with_depth(1)
        .with_cond_dim(8)
        .with_channels([2, 2, 2])
        .init(0, &latentplan_core::model::device())
}
