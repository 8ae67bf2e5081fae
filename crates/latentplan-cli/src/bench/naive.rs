//! The naive collision check of `bench scalability`: obstacle by obstacle, cell by cell.

use latentplan_core::collision;
use latentplan_core::kinematics::{self, Joints};
use latentplan_core::mask::{self, Aabb, Mask};
use latentplan_core::scene::Shape;

/// The naive check a planner without our bit mask would run: each link against each
/// obstacle's own cells (cost grows with the obstacle count, like the paper's).
pub(super) struct PerObstacle {
    boxes: Vec<Vec<Aabb>>,
}

impl PerObstacle {
    pub(super) fn new(obstacles: &[Shape]) -> Self {
        let boxes = obstacles
            .iter()
            .map(|s| {
                Mask::of_shape(s)
                    .occupied()
                    .map(|(r, c)| mask::cell_box(r, c))
                    .collect()
            })
            .collect();
        PerObstacle { boxes }
    }

    pub(super) fn distance(&self, q: Joints) -> f64 {
        let pose = kinematics::forward(q);
        let d = |b: &Aabb| {
            pose.links()
                .iter()
                .map(|&(p, r)| collision::segment_box_distance(p, r, b))
                .fold(f64::INFINITY, f64::min)
        };
        self.boxes
            .iter()
            .flatten()
            .map(d)
            .fold(f64::INFINITY, f64::min)
    }

    pub(super) fn collides(&self, q: Joints) -> bool {
        let pose = kinematics::forward(q);
        self.boxes.iter().any(|obstacle| {
            obstacle.iter().any(|b| {
                pose.links()
                    .iter()
                    .any(|&(p, r)| collision::segment_meets_box(p, r, b))
            })
        })
    }
}
