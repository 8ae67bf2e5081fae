//! The planners' tests, by topic: what a plan may claim ([`claims`]) and what the searches
//! find and cost ([`search`]); here the fixtures both use.

use glam::DVec2;

use crate::kinematics::{self, Joints};
use crate::latent::LatentMap;
use crate::scene::Scene;

mod claims;
mod search;

/// A deliberately leaky generator: a smooth warp of the identity that knows nothing of the
/// obstacles, so its paths collide in most scenes.
struct Leaky;

impl LatentMap for Leaky {
    fn map(&self, z: &[DVec2]) -> Vec<Joints> {
        z.iter()
            .map(|z| {
                let w = DVec2::new(
                    z.x + 0.08 * (6.0 * z.y).sin() * z.x * (1.0 - z.x),
                    z.y + 0.05 * (5.0 * z.x).cos() * z.y * (1.0 - z.y),
                );
                kinematics::denormalize(w.clamp(DVec2::ZERO, DVec2::ONE))
            })
            .collect()
    }
}

fn disk_scene() -> Scene {
    Scene::from_json(
        r#"{"version": 1, "obstacles": [{"circle": {"center": [1.4, 0.0], "radius": 0.2}}]}"#,
    )
    .expect("the test scene should parse")
}
