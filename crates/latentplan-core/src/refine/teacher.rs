//! A teacher for refinement ([`Teacher`]): another map of the scene, such as its exact chart
//! ([`crate::chart`]), that the generator is regressed toward.

use glam::DVec2;

use crate::kinematics;
use crate::latent::LatentMap;

/// Raster intervals per side of the teacher's samples (257 × 257 latents, four per cell of
/// the planner's 128 × 128 grid).
const RASTER: usize = 256;

/// A map sampled on a fine raster of the latent square and read back bilinearly: a step of
/// refinement asks it for thousands of latents, and the raster makes that a few lookups each
/// (a chart maps one latent through its warps and a point location).
#[derive(Debug, Clone)]
pub struct Teacher {
    /// Raster intervals per side.
    raster: usize,
    /// Normalised configurations at `(i / raster, j / raster)`, `i · (raster + 1) + j`.
    values: Vec<DVec2>,
}

impl Teacher {
    /// Samples `map` on the raster.
    pub fn of_map(map: &dyn LatentMap) -> Teacher {
        Teacher::of_map_with(map, RASTER)
    }

    /// Samples `map` on a raster of `raster` intervals per side (at least 1); training keeps
    /// a coarser one for each of its thousands of scenes.
    pub fn of_map_with(map: &dyn LatentMap, raster: usize) -> Teacher {
        let raster = raster.max(1);
        let n = raster + 1;
        let z: Vec<DVec2> = (0..n * n)
            .map(|k| DVec2::new((k / n) as f64, (k % n) as f64) / raster as f64)
            .collect();
        let values = map
            .map(&z)
            .into_iter()
            .map(|q| kinematics::normalize(kinematics::clamp_to_limits(q)))
            .collect();
        Teacher { raster, values }
    }

    /// The teacher's normalised configuration at latent `z` (clamped into the square).
    pub fn at(&self, z: DVec2) -> DVec2 {
        let raster = self.raster;
        let n = raster + 1;
        let u = z.clamp(DVec2::ZERO, DVec2::ONE) * raster as f64;
        let (i, j) = (
            (u.x as usize).min(raster - 1),
            (u.y as usize).min(raster - 1),
        );
        let (fu, fv) = (u.x - i as f64, u.y - j as f64);
        let at = |a: usize, b: usize| self.values[(i + a) * n + j + b];
        at(0, 0) * ((1.0 - fu) * (1.0 - fv))
            + at(1, 0) * (fu * (1.0 - fv))
            + at(0, 1) * ((1.0 - fu) * fv)
            + at(1, 1) * (fu * fv)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::latent::IdentityMap;

    #[test]
    fn the_teacher_of_the_identity_is_the_identity() {
        let t = Teacher::of_map(&IdentityMap);
        for z in [
            DVec2::ZERO,
            DVec2::ONE,
            DVec2::new(0.3, 0.71),
            DVec2::new(1.0, 0.2),
        ] {
            assert!((t.at(z) - z).length() < 1e-9, "{z}: {}", t.at(z));
        }
        // Outside the square: its nearest point.
        assert!((t.at(DVec2::new(-1.0, 2.0)) - DVec2::new(0.0, 1.0)).length() < 1e-9);
    }
}
