//! Latent inversion: the latent `z` whose generated configuration `G(z, c)` is nearest to a
//! given start or goal θ.
//!
//! The generator is not invertible in closed form, so [`invert`] takes the nearest node of the
//! generated latent grid and then refines it by a compass search (8 directions per step, one
//! batched generator call per step, the step halved when no direction improves). The residual
//! `|G(z) − θ|` in degrees says how well the latent square reaches θ: near zero where the
//! generator covers θ, large where θ lies in a region the generator never produces.

use glam::DVec2;

use super::LatentGrid;
use crate::kinematics::Joints;
use crate::latent::LatentMap;

/// Refinement stops when the step falls below this (latent units).
pub const MIN_STEP: f64 = 1e-10;
/// Refinement stops when the residual falls below this (degrees).
pub const TOLERANCE_DEG: f64 = 1e-9;
/// Most refinement steps (generator calls).
pub const MAX_STEPS: usize = 200;

/// The result of inverting one configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inversion {
    /// The latent found.
    pub z: DVec2,
    /// Its generated configuration `G(z)` (degrees).
    pub theta: Joints,
    /// `|G(z) − θ|` in degrees.
    pub residual_deg: f64,
    /// The grid node the refinement started from.
    pub node: usize,
}

/// Inverts `target` on `grid` among the nodes `allowed`: the map's own preimage where it has
/// one ([`LatentMap::preimage`], with the node nearest to it in latent), else the nearest grid
/// node by configuration, then refinement. `None` when no node is allowed.
///
/// # Example
/// ```
/// use latentplan_core::{latent::IdentityMap, planner::{invert, LatentGrid}, Joints};
/// let grid = LatentGrid::generate(&IdentityMap, 128);
/// let inv = invert(&IdentityMap, &grid, Joints::new(-30.0, 40.0), |_| true).expect("nodes are allowed");
/// assert!(inv.residual_deg < 1e-6, "the identity map reaches every θ: {}", inv.residual_deg);
/// assert!((inv.z - glam::DVec2::new(60.0 / 180.0, 35.0 / 145.0)).length() < 1e-8);
/// ```
pub fn invert(
    map: &dyn LatentMap,
    grid: &LatentGrid,
    target: Joints,
    allowed: impl Fn(usize) -> bool,
) -> Option<Inversion> {
    if let Some(z) = map.preimage(target).filter(|z| z.is_finite()) {
        // The map's own inverse: the node nearest in the latent square, whose latent segment
        // to `z` a followed path runs along.
        let node = grid
            .nearest_to_latent(z, &allowed)
            .or_else(|| grid.nearest(target, &allowed))?;
        let theta = map.map_one(z);
        return Some(Inversion {
            z,
            theta,
            residual_deg: (theta - target).length(),
            node,
        });
    }
    let node = grid.nearest(target, allowed)?;
    let step = 1.0 / (grid.n() - 1) as f64;
    let (z, theta) = refine(map, grid.z(node), grid.theta(node), target, step);
    Some(Inversion {
        z,
        theta,
        residual_deg: (theta - target).length(),
        node,
    })
}

/// Compass search from `z0` (with `G(z0) = theta0`) toward `G(z) = target`, in `[0, 1]²`.
pub fn refine(
    map: &dyn LatentMap,
    z0: DVec2,
    theta0: Joints,
    target: Joints,
    step: f64,
) -> (DVec2, Joints) {
    const H: f64 = std::f64::consts::FRAC_1_SQRT_2;
    const DIRS: [DVec2; 8] = [
        DVec2::new(1.0, 0.0),
        DVec2::new(-1.0, 0.0),
        DVec2::new(0.0, 1.0),
        DVec2::new(0.0, -1.0),
        DVec2::new(H, H),
        DVec2::new(-H, H),
        DVec2::new(H, -H),
        DVec2::new(-H, -H),
    ];
    let (mut z, mut theta) = (z0, theta0);
    let mut best = (theta - target).length();
    let mut step = step;
    for _ in 0..MAX_STEPS {
        if step < MIN_STEP || best < TOLERANCE_DEG || !best.is_finite() {
            break;
        }
        let trial: Vec<DVec2> = DIRS
            .iter()
            .map(|d| (z + *d * step).clamp(DVec2::ZERO, DVec2::ONE))
            .collect();
        let out = map.map(&trial);
        let found = out
            .iter()
            .enumerate()
            .map(|(i, t)| (i, (*t - target).length()))
            .filter(|(_, d)| d.is_finite())
            .min_by(|a, b| a.1.total_cmp(&b.1));
        match found {
            Some((i, d)) if d < best => {
                (z, theta, best) = (trial[i], out[i], d);
            }
            _ => step *= 0.5,
        }
    }
    (z, theta)
}
