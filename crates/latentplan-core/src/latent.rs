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

    /// How a latent grid planner's joint path runs between the images of its path's latents.
    ///
    /// `None` (the default, and the paper's): straight joint segments between the images of the
    /// path's vertices. `Some(step)`: the map's own image of each latent segment, sampled
    /// ([`follow`]) until consecutive samples' images lie at most `step` degrees apart (the
    /// samples joined by straight segments). A map whose image
    /// of a latent segment stays in the free space where the chord between its ends' images need
    /// not (the [chart](crate::chart::Chart), around an obstacle's tip) asks for it.
    fn follow_step_deg(&self) -> Option<f64> {
        None
    }

    /// A latent that this map sends onto `q`, where the map can tell exactly (the
    /// [chart](crate::chart::Chart), through the mesh triangle holding `q`). `None` by default
    /// and where `q` lies outside what the map can invert: the planners then search for the
    /// latent whose image is nearest ([`crate::planner::invert()`]).
    fn preimage(&self, q: Joints) -> Option<DVec2> {
        let _ = q;
        None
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

    fn follow_step_deg(&self) -> Option<f64> {
        (**self).follow_step_deg()
    }

    fn preimage(&self, q: Joints) -> Option<DVec2> {
        (**self).preimage(q)
    }
}

/// The most halvings of a piece of a followed path ([`follow`]).
const FOLLOW_HALVINGS: usize = 12;

/// A latent path and its joint path with the map's image of each latent segment sampled in,
/// so that consecutive configurations lie at most `step` degrees apart: each segment is cut
/// into evenly spaced pieces by the distance between its ends' configurations, and each piece
/// whose configurations still lie farther apart is halved in latent, up to 12 times (an end
/// the map does not reach, a requested start the inversion missed, stays a longer piece).
///
/// `theta` is the joint path of `z` (usually `map(z)`, but its ends may be the requested
/// configurations); every input vertex is kept. Returns the latents, their configurations, and
/// for each the index of the input vertex it is (`None` for a sample between two). One batched
/// map call per round of halving.
///
/// # Example
/// ```
/// use glam::DVec2;
/// use latentplan_core::latent::{self, IdentityMap, LatentMap};
/// let z = [DVec2::new(0.1, 0.1), DVec2::new(0.9, 0.2)];
/// let theta = IdentityMap.map(&z);
/// let (zs, qs, from) = latent::follow(&IdentityMap, 2.0, &z, &theta);
/// assert_eq!((zs.len(), qs.len(), from.first(), from.last()), (qs.len(), zs.len(), Some(&Some(0)), Some(&Some(1))));
/// assert!(qs.windows(2).all(|w| w[0].distance(w[1]) <= 2.0 + 1e-9));
/// ```
pub fn follow(
    map: &dyn LatentMap,
    step: f64,
    z: &[DVec2],
    theta: &[Joints],
) -> (Vec<DVec2>, Vec<Joints>, Vec<Option<usize>>) {
    let n = z.len().min(theta.len());
    let pieces = |a: Joints, b: Joints| {
        let k = (a.distance(b) / step).ceil();
        if k.is_finite() {
            (k as usize).clamp(1, 256)
        } else {
            1
        }
    };
    let counts: Vec<usize> = (1..n).map(|k| pieces(theta[k - 1], theta[k])).collect();
    let inner: Vec<DVec2> = (1..n)
        .zip(&counts)
        .flat_map(|(k, &m)| (1..m).map(move |i| z[k - 1].lerp(z[k], i as f64 / m as f64)))
        .collect();
    let mut images = map.map(&inner).into_iter();
    let mut inner = inner.into_iter();
    let mut out: Vec<(DVec2, Joints, Option<usize>)> = Vec::new();
    for k in 0..n {
        if k > 0 {
            for _ in 1..counts[k - 1] {
                let (zi, qi) = (inner.next(), images.next());
                out.push((zi.unwrap_or(DVec2::NAN), qi.unwrap_or(Joints::NAN), None));
            }
        }
        out.push((z[k], theta[k], Some(k)));
    }
    for _ in 0..FOLLOW_HALVINGS {
        let long: Vec<usize> = (1..out.len())
            .filter(|&i| out[i - 1].1.distance(out[i].1) > step)
            .collect();
        if long.is_empty() {
            break;
        }
        let mids: Vec<DVec2> = long
            .iter()
            .map(|&i| out[i - 1].0.lerp(out[i].0, 0.5))
            .collect();
        let images = map.map(&mids);
        let mut next = Vec::with_capacity(out.len() + long.len());
        let mut at = long.iter().zip(mids.iter().zip(images)).peekable();
        for (i, v) in out.into_iter().enumerate() {
            if let Some((_, (m, q))) = at.next_if(|(l, _)| **l == i) {
                next.push((*m, q, None));
            }
            next.push(v);
        }
        out = next;
    }
    let mut zs = Vec::with_capacity(out.len());
    let mut qs = Vec::with_capacity(out.len());
    let mut from = Vec::with_capacity(out.len());
    for (z, q, k) in out {
        zs.push(z);
        qs.push(q);
        from.push(k);
    }
    (zs, qs, from)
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
