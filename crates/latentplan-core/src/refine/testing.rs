//! Helpers of the refinement tests: a small generator, a scene with one obstacle (its C-space,
//! and its target with the identity map as teacher) and a quick configuration.

use super::{RefineConfig, Target};
use crate::Scene;
use crate::collision::CollisionChecker;
use crate::cspace::{CSpace, JointGrid};
use crate::mask::Mask;
use crate::model::{self, GeneratorConfig, SceneGenerator};

/// A small fresh generator folded on `mask`.
pub(super) fn small_generator(mask: &Mask) -> SceneGenerator {
    GeneratorConfig::new()
        .with_width(16)
        .with_depth(2)
        .with_cond_dim(16)
        .with_channels([4, 4, 4])
        .init(1, &model::device())
        .scene(mask)
}

/// A scene with one circle beside the arm.
pub(super) fn obstacle_scene() -> Mask {
    Scene::from_json(
        r#"{"version": 1, "obstacles": [{"circle": {"center": [1.3, 0.3], "radius": 0.35}}]}"#,
    )
    .expect("valid scene")
    .mask()
}

/// A configuration that refines quickly, with mild penalties: the default weights are tuned
/// for the shipped generator over a 300-step budget, and on this small fresh network they fold
/// the map onto a corner for the first hundred steps before it spreads again.
pub(super) fn quick() -> RefineConfig {
    RefineConfig {
        batch: 256,
        lr: 5e-3,
        margin_deg: 1.0,
        cover_depth_deg: 0.0,
        lambda_pose: 1.0,
        lambda_edge: 1.0,
        ..RefineConfig::default()
    }
}

/// The 1° C-space of [`obstacle_scene`].
pub(super) fn obstacle_cspace() -> CSpace {
    CSpace::compute_with(
        &CollisionChecker::new(&obstacle_scene()),
        JointGrid::EVALUATION,
    )
}

/// The target of [`obstacle_scene`] with the identity map as its teacher.
pub(super) fn identity_taught_target() -> Target {
    Target::new(&obstacle_cspace(), None)
        .expect("free space")
        .with_teacher(&crate::latent::IdentityMap)
}
