//! Playback of the arm along the path: [`Animation`] and the point at a fraction of the path.

use super::Doc;
use glam::DVec2;
use latentplan_core::kinematics::Joints;

/// Playback of the arm along the path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Animation {
    /// Position along the path, `[0, 1]` of its joint-space length.
    pub t: f64,
    /// Whether it advances.
    pub playing: bool,
    /// Speed factor (1 = the whole path in 4 s).
    pub speed: f64,
}

impl Default for Animation {
    fn default() -> Self {
        Animation {
            t: 0.0,
            playing: false,
            speed: 1.0,
        }
    }
}

impl Doc {
    /// The animated configuration and latent at `anim.t`, if a path exists.
    pub fn animated(&self) -> Option<(Joints, DVec2)> {
        let path = self.pipe.path.as_ref().ok()?;
        path_point(&path.joints, &path.latent, self.anim.t)
    }
}

/// The point at fraction `t` of a joint path's length, with the matching latent.
pub fn path_point(joints: &[Joints], latent: &[DVec2], t: f64) -> Option<(Joints, DVec2)> {
    let (first, zfirst) = (*joints.first()?, *latent.first()?);
    let total: f64 = joints.windows(2).map(|w| (w[1] - w[0]).length()).sum();
    if total <= 0.0 || joints.len() != latent.len() {
        return Some((first, zfirst));
    }
    let mut left = t.clamp(0.0, 1.0) * total;
    for (k, w) in joints.windows(2).enumerate() {
        let len = (w[1] - w[0]).length();
        if left <= len && len > 0.0 {
            let f = left / len;
            return Some((w[0].lerp(w[1], f), latent[k].lerp(latent[k + 1], f)));
        }
        left -= len;
    }
    Some((*joints.last()?, *latent.last()?))
}

/// Fraction of the path length at which `segment` + `fraction` lies (for the collision marker on
/// the scrub bar).
pub fn path_fraction(joints: &[Joints], segment: usize, fraction: f64) -> f64 {
    let lens: Vec<f64> = joints.windows(2).map(|w| (w[1] - w[0]).length()).collect();
    let total: f64 = lens.iter().sum();
    if total <= 0.0 {
        return 0.0;
    }
    let before: f64 = lens.iter().take(segment).sum();
    (before + lens.get(segment).copied().unwrap_or(0.0) * fraction) / total
}
