//! The planner's chords: latent A* joins the images of neighbouring nodes of its 128 × 128
//! grid (the square's border included) by straight joint segments, and a chart folds nothing
//! only as a continuous map: where a latent cell's image bends around an obstacle's tip (a
//! cell stretched along the boundary, or across a narrow neck), the straight segment between
//! two of its corners cuts the tip although the chart's own image of the latent edge does not.
//!
//! The chart checks those chords once it is built ([`colliding`]) and, where any collides,
//! gives the triangles around it a larger share of the latent square ([`focus`]) and equalises
//! again: a smaller cell bends less, and its chord sags less (the sag falls with the square of
//! the cell's length). The check is exact (the continuous segment check), and cheap where both
//! ends keep a clearance that no point of the arm can cross along the segment.

use glam::DVec2;

use crate::collision::{CONTACT_TOLERANCE, CollisionChecker, point_segment_distance};
use crate::kinematics::{self, Joints};
use crate::metrics::map::edges_leaving;
use crate::planner::LatentGrid;

/// Nodes per side of the grid whose chords are checked: the planner's
/// ([`LatentGrid::PAPER_SIZE`]).
pub(crate) const GRID: usize = LatentGrid::PAPER_SIZE;

/// Rounds of focusing the equalisation on colliding chords.
pub(crate) const ROUNDS: usize = 3;

/// The factor on the equalisation's weight of a triangle near a colliding chord, per round.
const GAIN: f64 = 4.0;

/// How near a colliding chord (joint degrees, from the triangle's centroid) a triangle's
/// weight is raised.
const RADIUS: f64 = 4.0;

/// The chords of the `GRID × GRID` node images `theta` (node `i · GRID + j` at latent
/// `(i, j) / (GRID − 1)`, [`LatentGrid::latents`]) that touch an obstacle, as joint segments.
pub(crate) fn colliding(theta: &[Joints], checker: &CollisionChecker) -> Vec<(Joints, Joints)> {
    let n = GRID;
    debug_assert_eq!(theta.len(), n * n);
    let clear: Vec<[f64; 2]> = theta.iter().map(|&q| checker.link_clearances(q)).collect();
    let mut out = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let a = i * n + j;
            for b in edges_leaving(n, i, j) {
                let (qa, qb) = (theta[a], theta[b]);
                // Free outright where neither link can travel its clearance (less the contact
                // tolerance) from one end: the continuous check's own bound, from the node
                // images' clearances computed once.
                let motion = kinematics::link_displacements(qa, qb);
                let holds = |c: [f64; 2]| (0..2).all(|k| c[k] >= motion[k] + CONTACT_TOLERANCE);
                if holds(clear[a]) || holds(clear[b]) {
                    continue;
                }
                if checker.first_collision_on_segment(qa, qb).is_some() {
                    out.push((qa, qb));
                }
            }
        }
    }
    out
}

/// `weight` with each triangle whose joint centroid lies within [`RADIUS`] of a chord of
/// `chords` raised by [`GAIN`].
pub(crate) fn focus(
    weight: &[f64],
    joints: &[Joints],
    triangles: &[[u32; 3]],
    chords: &[(Joints, Joints)],
) -> Vec<f64> {
    // The chords' bounding boxes grown by the radius, to skip most triangles at once.
    let boxes: Vec<(DVec2, DVec2)> = chords
        .iter()
        .map(|&(a, b)| (a.min(b) - RADIUS, a.max(b) + RADIUS))
        .collect();
    triangles
        .iter()
        .zip(weight)
        .map(|(t, &w)| {
            let c = t.iter().map(|&v| joints[v as usize]).sum::<DVec2>() / 3.0;
            let near = chords.iter().zip(&boxes).any(|(&(a, b), &(lo, hi))| {
                c.cmpge(lo).all() && c.cmple(hi).all() && point_segment_distance(c, a, b) <= RADIUS
            });
            if near { w * GAIN } else { w }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::latent::{IdentityMap, LatentMap};
    use crate::metrics::map::EdgeTally;
    use crate::scene::Scene;

    #[test]
    fn the_identity_on_a_scene_with_a_disk_has_exactly_the_chords_the_full_check_finds() {
        let mask = Scene::from_json(
            r#"{"version": 1, "obstacles": [{"circle": {"center": [1.2, 0.5], "radius": 0.25}}]}"#,
        )
        .expect("a valid scene")
        .mask();
        let checker = CollisionChecker::new(&mask);
        let theta = IdentityMap.map(&LatentGrid::latents(GRID));
        // Every edge checked in full, without the clearance shortcut.
        let mut tally = EdgeTally::new(theta.clone(), &checker);
        tally.advance(&checker, GRID);
        let full = tally.colliding().expect("every row checked");
        assert!(
            full > 100,
            "the disk should cut many of the identity's chords"
        );
        assert_eq!(colliding(&theta, &checker).len(), full);
    }

    #[test]
    fn focus_raises_only_the_triangles_near_a_chord() {
        let joints = vec![
            Joints::new(0.0, 50.0),
            Joints::new(1.0, 50.0),
            Joints::new(0.0, 51.0),
            Joints::new(40.0, 50.0),
            Joints::new(41.0, 50.0),
            Joints::new(40.0, 51.0),
        ];
        let triangles = [[0, 1, 2], [3, 4, 5]];
        let chord = (Joints::new(-2.0, 50.0), Joints::new(2.0, 52.0));
        let w = focus(&[1.0, 2.0], &joints, &triangles, &[chord]);
        assert_eq!(w, vec![GAIN, 2.0]);
    }
}
