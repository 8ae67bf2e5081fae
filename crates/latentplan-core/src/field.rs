//! Scalar fields on the 1° evaluation grid of joint space, read bilinearly with their gradient.
//!
//! Training's clearance loss and the per-scene refinement ([`crate::refine`]) both push
//! generated configurations along such a field: a penetration depth that is zero where a
//! configuration is well inside its target and grows into the obstacles.

use glam::DVec2;

use crate::cspace::{CSpace, JointGrid};
use crate::kinematics::{self, THETA1_MAX, THETA1_MIN, THETA2_MAX, THETA2_MIN};

/// Degrees per unit of the normalised joints `(n1, n2)`: 180 and 145.
pub const DEG_PER_UNIT: DVec2 = DVec2::new(THETA1_MAX - THETA1_MIN, THETA2_MAX - THETA2_MIN);

/// Values on the 1° evaluation grid ([`JointGrid::EVALUATION`]), θ1 outer, in any unit.
#[derive(Debug, Clone, PartialEq)]
pub struct JointField {
    values: Vec<f32>,
}

impl JointField {
    /// A field from one value per evaluation grid point (θ1 outer, θ2 inner).
    ///
    /// # Panics
    /// When `values` does not hold exactly 26,426 values (a bug in the caller).
    pub fn new(values: Vec<f32>) -> JointField {
        assert_eq!(
            values.len(),
            JointGrid::EVALUATION.len(),
            "a joint field should hold one value per 1° grid point"
        );
        JointField { values }
    }

    /// The signed distance (degrees) to the boundary of `target`'s free points, positive on
    /// them, negative off them, clamped to `±cap`. A free grid point next to a marked one lies
    /// at +0.5° (the boundary runs halfway between grid points); see [`CSpace::distances`].
    ///
    /// # Example
    /// ```
    /// use latentplan_core::{cspace::{CSpace, JointGrid}, field::JointField, mask::Mask};
    /// let mut c = CSpace::compute(&Mask::EMPTY, JointGrid::EVALUATION);
    /// for j in 0..146 {
    ///     c.collides[10 * 146 + j] = true; // a wall at θ1 = -80°
    /// }
    /// let f = JointField::signed_distance(&c, 30.0);
    /// assert_eq!(f.at(10 * 146 + 3), -0.5);
    /// assert_eq!(f.at(12 * 146 + 3), 1.5);
    /// assert_eq!(f.at(180 * 146), 30.0);
    /// ```
    pub fn signed_distance(target: &CSpace, cap: f32) -> JointField {
        debug_assert_eq!(target.grid, JointGrid::EVALUATION);
        let values = target
            .distances()
            .iter()
            .zip(&target.collides)
            .map(|(d, off)| {
                let d = (d - 0.5).min(cap);
                if *off { -d } else { d }
            })
            .collect();
        JointField::new(values)
    }

    /// The value at grid index `k`.
    pub fn at(&self, k: usize) -> f32 {
        self.values[k]
    }

    /// The values, θ1 outer.
    pub fn values(&self) -> &[f32] {
        &self.values
    }

    /// The field at `q` (normalised joints, clamped into `[0, 1]²`), bilinear between grid
    /// points, and its gradient with respect to `q` (field units per normalised unit).
    pub fn sample(&self, q: DVec2) -> (f64, DVec2) {
        let grid = JointGrid::EVALUATION;
        let deg = kinematics::denormalize(q.clamp(DVec2::ZERO, DVec2::ONE));
        let u = (deg.x - THETA1_MIN).clamp(0.0, (grid.n1 - 1) as f64);
        let v = (deg.y - THETA2_MIN).clamp(0.0, (grid.n2 - 1) as f64);
        let (i, j) = (
            (u.floor() as usize).min(grid.n1 - 2),
            (v.floor() as usize).min(grid.n2 - 2),
        );
        let (fx, fy) = (u - i as f64, v - j as f64);
        let p = |a: usize, b: usize| f64::from(self.values[(i + a) * grid.n2 + j + b]);
        let (p00, p10, p01, p11) = (p(0, 0), p(1, 0), p(0, 1), p(1, 1));
        let value = p00 * (1.0 - fx) * (1.0 - fy)
            + p10 * fx * (1.0 - fy)
            + p01 * (1.0 - fx) * fy
            + p11 * fx * fy;
        let du = (1.0 - fy) * (p10 - p00) + fy * (p11 - p01);
        let dv = (1.0 - fx) * (p01 - p00) + fx * (p11 - p10);
        (value, DVec2::new(du, dv) * DEG_PER_UNIT)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mask::Mask;

    #[test]
    fn bilinear_value_and_gradient_of_a_plane() {
        // f = θ1 + 2 θ2 (degrees): gradient (180, 290) per normalised unit.
        let grid = JointGrid::EVALUATION;
        let values = (0..grid.len())
            .map(|k| {
                let q = grid.point(k);
                (q.x + 2.0 * q.y) as f32
            })
            .collect();
        let f = JointField::new(values);
        let q = kinematics::normalize(glam::DVec2::new(10.25, 70.5));
        let (v, g) = f.sample(q);
        assert!((v - (10.25 + 141.0)).abs() < 1e-3, "{v}");
        assert!((g - DVec2::new(180.0, 290.0)).length() < 1e-3, "{g}");
    }

    #[test]
    fn signed_distance_of_a_free_scene_is_the_cap() {
        let c = CSpace::compute(&Mask::EMPTY, JointGrid::EVALUATION);
        let f = JointField::signed_distance(&c, 7.0);
        assert!(f.values().iter().all(|v| *v == 7.0));
    }
}
