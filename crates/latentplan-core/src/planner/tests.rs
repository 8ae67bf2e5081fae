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

#[test]
fn node_checks_done_elsewhere_are_taken_only_where_they_fit() {
    use crate::planner::PlanContext;
    let mask = disk_scene().mask();
    let here = PlanContext::new(&mask, &Leaky).with_grid_size(16);
    let checks = here.node_collides().to_vec();
    assert!(
        checks.iter().any(|&c| c),
        "the disk is in the way of some nodes"
    );
    let mut ctx = PlanContext::new(&mask, &Leaky).with_grid_size(16);
    assert!(
        !ctx.set_node_collides(checks.clone()),
        "refused before the grid is mapped"
    );
    let grid = here.latent_grid().clone();
    ctx.set_map(&Leaky, Some(grid.clone()));
    assert!(
        !ctx.set_node_collides(vec![false; 3]),
        "refused: wrong count"
    );
    assert!(ctx.set_node_collides(checks.clone()));
    assert_eq!(ctx.node_collides(), &checks[..]);
    assert!(
        !ctx.set_node_collides(vec![false; checks.len()]),
        "refused once checked"
    );
    assert_eq!(ctx.node_collides(), &checks[..]);
}
