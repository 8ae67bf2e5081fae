//! The latent square `[0, 1]²` and maps from it to joint space.
//!
//! A [`LatentMap`] is the generator with its condition fixed: the cGAN for one scene, or the
//! [`IdentityMap`] that planners and tests use when no model is involved.

use glam::DVec2;

use crate::kinematics::{self, Joints};

/// A map from latents in `[0, 1]²` to configurations in degrees, for one fixed scene.
pub trait LatentMap {
    /// Maps a batch of latents; the output has the same length and order.
    fn map(&self, z: &[DVec2]) -> Vec<Joints>;

    /// Maps a single latent.
    fn map_one(&self, z: DVec2) -> Joints {
        self.map(&[z])[0]
    }
}

/// The identity map `θ = denormalize(z)`: what the identity loss pulls the generator toward,
/// and exactly the generator's ideal on the empty scene.
#[derive(Debug, Clone, Copy, Default)]
pub struct IdentityMap;

impl LatentMap for IdentityMap {
    fn map(&self, z: &[DVec2]) -> Vec<Joints> {
        z.iter()
            .map(|&z| kinematics::denormalize(z.clamp(DVec2::ZERO, DVec2::ONE)))
            .collect()
    }
}

impl<T: LatentMap + ?Sized> LatentMap for &T {
    fn map(&self, z: &[DVec2]) -> Vec<Joints> {
        (**self).map(z)
    }
}

/// Whether `z` lies in the closed latent square `[0, 1]²` (not for a NaN or infinite value).
///
/// # Example
/// ```
/// use glam::DVec2;
/// use latentplan_core::latent::in_square;
/// assert!(in_square(DVec2::ZERO) && in_square(DVec2::new(1.0, 0.3)));
/// assert!(!in_square(DVec2::new(1.0 + 1e-12, 0.3)) && !in_square(DVec2::new(f64::NAN, 0.5)));
/// ```
pub fn in_square(z: DVec2) -> bool {
    z.cmpge(DVec2::ZERO).all() && z.cmple(DVec2::ONE).all()
}

/// One latent per cell of an `n1 × n2` grid over `[0, 1]²`, at the cell centres
/// `((i + 0.5) / n1, (j + 0.5) / n2)`, `i` (z1) in the outer loop.
///
/// # Example
/// ```
/// let z = latentplan_core::latent::cell_centres(181, 146);
/// assert_eq!(z.len(), 26_426);
/// assert_eq!(z[0], glam::DVec2::new(0.5 / 181.0, 0.5 / 146.0));
/// ```
pub fn cell_centres(n1: usize, n2: usize) -> Vec<DVec2> {
    (0..n1)
        .flat_map(|i| {
            (0..n2).map(move |j| {
                DVec2::new((i as f64 + 0.5) / n1 as f64, (j as f64 + 0.5) / n2 as f64)
            })
        })
        .collect()
}
