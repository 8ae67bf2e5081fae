//! Forward and inverse kinematics of the planar 2-link arm, joint limits and normalisation.
//!
//! Conventions (see `docs/conventions.md`): base at the origin, both links 1.0 long,
//! `elbow = (cos θ1, sin θ1)`, `tip = elbow + (cos(θ1+θ2), sin(θ1+θ2))`.
//! Angles are degrees at every public boundary.

use glam::DVec2;

/// A configuration `(θ1, θ2)` in degrees.
pub type Joints = DVec2;

/// Length of each link.
pub const LINK_LENGTH: f64 = 1.0;
/// Lower limit of θ1 in degrees.
pub const THETA1_MIN: f64 = -90.0;
/// Upper limit of θ1 in degrees.
pub const THETA1_MAX: f64 = 90.0;
/// Lower limit of θ2 in degrees.
pub const THETA2_MIN: f64 = 5.0;
/// Upper limit of θ2 in degrees.
pub const THETA2_MAX: f64 = 150.0;

/// The joint limits as `(min, max)` corners in degrees.
pub const LIMITS: (Joints, Joints) = (
    DVec2::new(THETA1_MIN, THETA2_MIN),
    DVec2::new(THETA1_MAX, THETA2_MAX),
);

/// The two points that, with the base, define the arm's links.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmPose {
    /// End of link 1 (the elbow joint).
    pub elbow: DVec2,
    /// End of link 2 (the tip).
    pub tip: DVec2,
}

impl ArmPose {
    /// The base of the arm (always the origin).
    pub const BASE: DVec2 = DVec2::ZERO;

    /// The two links as `(start, end)` segments: base→elbow and elbow→tip.
    pub fn links(&self) -> [(DVec2, DVec2); 2] {
        [(Self::BASE, self.elbow), (self.elbow, self.tip)]
    }
}

/// Forward kinematics of a configuration in degrees.
///
/// # Example
/// ```
/// use latentplan_core::kinematics::{forward, Joints};
/// let pose = forward(Joints::new(0.0, 90.0));
/// assert!((pose.elbow - glam::DVec2::new(1.0, 0.0)).length() < 1e-12);
/// assert!((pose.tip - glam::DVec2::new(1.0, 1.0)).length() < 1e-12);
/// ```
pub fn forward(q: Joints) -> ArmPose {
    forward_rad(q.x.to_radians(), q.y.to_radians())
}

/// Forward kinematics with angles in radians (the hot path of the C-space).
#[inline]
pub fn forward_rad(t1: f64, t2: f64) -> ArmPose {
    let (s1, c1) = t1.sin_cos();
    let (s12, c12) = (t1 + t2).sin_cos();
    let elbow = DVec2::new(c1, s1) * LINK_LENGTH;
    ArmPose {
        elbow,
        tip: elbow + DVec2::new(c12, s12) * LINK_LENGTH,
    }
}

/// Whether a configuration lies inside the (closed) joint limits.
pub fn within_limits(q: Joints) -> bool {
    (THETA1_MIN..=THETA1_MAX).contains(&q.x) && (THETA2_MIN..=THETA2_MAX).contains(&q.y)
}

/// Clamps a configuration into the joint limits.
pub fn clamp_to_limits(q: Joints) -> Joints {
    q.clamp(LIMITS.0, LIMITS.1)
}

/// Maps degrees to the normalised joint space `[0, 1]²` the generator works in.
///
/// `n1 = (θ1 + 90) / 180`, `n2 = (θ2 − 5) / 145`.
pub fn normalize(q: Joints) -> DVec2 {
    (q - LIMITS.0) / (LIMITS.1 - LIMITS.0)
}

/// Inverse of [`normalize`].
pub fn denormalize(n: DVec2) -> Joints {
    LIMITS.0 + n * (LIMITS.1 - LIMITS.0)
}

/// Inverse kinematics of a tip target: every configuration inside the joint limits whose tip
/// is within `1e-9` of `target`.
///
/// Returns zero, one or two solutions (elbow-up and elbow-down; for these limits θ2 > 0, so at
/// most one branch is admissible except at the limits). Targets out of reach give none.
///
/// # Example
/// ```
/// use latentplan_core::kinematics::{forward, inverse, Joints};
/// let q = Joints::new(30.0, 60.0);
/// let sols = inverse(forward(q).tip);
/// assert!(sols.iter().any(|s| (*s - q).length() < 1e-9));
/// ```
pub fn inverse(target: DVec2) -> Vec<Joints> {
    let r2 = target.length_squared();
    let l = LINK_LENGTH;
    let cos_t2 = (r2 - 2.0 * l * l) / (2.0 * l * l);
    if !cos_t2.is_finite() || !(-1.0 - 1e-12..=1.0 + 1e-12).contains(&cos_t2) {
        return Vec::new();
    }
    let cos_t2 = cos_t2.clamp(-1.0, 1.0);
    let mut out: Vec<Joints> = Vec::with_capacity(2);
    for t2 in [cos_t2.acos(), -cos_t2.acos()] {
        let k1 = l + l * t2.cos();
        let k2 = l * t2.sin();
        let t1 = target.y.atan2(target.x) - k2.atan2(k1);
        let q = Joints::new(wrap_deg(t1.to_degrees()), t2.to_degrees());
        if within_limits(q)
            && (forward(q).tip - target).length() < 1e-9
            && !out.iter().any(|s| (*s - q).length() < 1e-9)
        {
            out.push(q);
        }
    }
    out
}

/// The configuration inside the limits whose tip is nearest to `target`, for dragging the tip
/// to a point that may be out of reach. Exact when [`inverse`] has a solution.
pub fn inverse_nearest(target: DVec2) -> Joints {
    if let Some(q) = inverse(target).first() {
        return *q;
    }
    // Out of reach or outside the limits: search the 1° grid, then refine locally.
    let mut best = Joints::new(0.0, 90.0);
    let mut best_d = f64::INFINITY;
    for i in 0..=180 {
        for j in 0..=145 {
            let q = Joints::new(THETA1_MIN + f64::from(i), THETA2_MIN + f64::from(j));
            let d = (forward(q).tip - target).length_squared();
            if d < best_d {
                best_d = d;
                best = q;
            }
        }
    }
    let mut step = 0.5;
    while step > 1e-6 {
        let mut improved = false;
        for d in [
            DVec2::new(step, 0.0),
            DVec2::new(-step, 0.0),
            DVec2::new(0.0, step),
            DVec2::new(0.0, -step),
        ] {
            let q = clamp_to_limits(best + d);
            let dist = (forward(q).tip - target).length_squared();
            if dist < best_d {
                best_d = dist;
                best = q;
                improved = true;
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    best
}

/// Wraps an angle in degrees into `(-180, 180]`.
fn wrap_deg(a: f64) -> f64 {
    let mut a = a % 360.0;
    if a <= -180.0 {
        a += 360.0;
    } else if a > 180.0 {
        a -= 360.0;
    }
    a
}

/// For each link, an upper bound of how far any of its points moves along the straight
/// joint-space segment from `a` to `b` (workspace units; the second is also the whole arm's).
///
/// A point on link 1 at radius `r ≤ 1` travels `r·|Δθ1|`; a point on link 2 at distance
/// `s ≤ 1` from the elbow travels at most `|Δθ1| + s·|Δθ1 + Δθ2|` (arc lengths bound chords).
pub fn link_displacements(a: Joints, b: Joints) -> [f64; 2] {
    let d = (b - a) * (std::f64::consts::PI / 180.0);
    [
        LINK_LENGTH * d.x.abs(),
        LINK_LENGTH * (d.x.abs() + (d.x + d.y).abs()),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn normalisation_matches_conventions() {
        assert_eq!(normalize(Joints::new(-90.0, 5.0)), DVec2::ZERO);
        assert_eq!(normalize(Joints::new(90.0, 150.0)), DVec2::ONE);
        let n = normalize(Joints::new(0.0, 77.5));
        assert!((n - DVec2::splat(0.5)).length() < 1e-12);
    }

    #[test]
    fn out_of_reach_has_no_solution() {
        assert!(inverse(DVec2::new(2.5, 0.0)).is_empty());
        assert!(inverse(DVec2::new(0.0, 0.0)).is_empty());
        // Reachable by a 2-link arm but only with θ1 outside the limits.
        assert!(inverse(DVec2::new(-1.5, 0.0)).is_empty());
    }

    #[test]
    fn nearest_reaches_for_unreachable_targets() {
        let q = inverse_nearest(DVec2::new(3.0, 0.0));
        assert!(within_limits(q));
        // The best an arm limited to θ2 ≥ 5° can do is point almost straight along x.
        assert!((q.y - THETA2_MIN).abs() < 1e-3, "{q}");
    }

    proptest! {
        /// No point of either link moves farther along a joint segment than its bound.
        #[test]
        fn link_displacements_bound_every_point(
            a1 in THETA1_MIN..=THETA1_MAX, a2 in THETA2_MIN..=THETA2_MAX,
            b1 in THETA1_MIN..=THETA1_MAX, b2 in THETA2_MIN..=THETA2_MAX,
        ) {
            let (a, b) = (Joints::new(a1, a2), Joints::new(b1, b2));
            let bound = link_displacements(a, b);
            let start = forward(a);
            for k in 1..=50 {
                let p = forward(a.lerp(b, f64::from(k) / 50.0));
                for (link, ((s0, s1), (p0, p1))) in start.links().into_iter().zip(p.links()).enumerate() {
                    for u in [0.0, 0.25, 0.5, 0.75, 1.0] {
                        let moved = (s0.lerp(s1, u) - p0.lerp(p1, u)).length();
                        prop_assert!(moved <= bound[link] + 1e-9, "link {link} at {u}: {moved} > {}", bound[link]);
                    }
                }
            }
        }

        #[test]
        fn fk_ik_round_trip(t1 in THETA1_MIN..=THETA1_MAX, t2 in THETA2_MIN..=THETA2_MAX) {
            let q = Joints::new(t1, t2);
            let tip = forward(q).tip;
            let sols = inverse(tip);
            prop_assert!(sols.iter().any(|s| (*s - q).length() < 1e-6), "{q} → {tip} → {sols:?}");
            for s in sols {
                prop_assert!(within_limits(s));
                prop_assert!((forward(s).tip - tip).length() < 1e-9);
            }
        }

        #[test]
        fn ik_fk_round_trip(x in -1.0f64..2.0, y in -2.0f64..2.0) {
            let target = DVec2::new(x, y);
            for s in inverse(target) {
                prop_assert!((forward(s).tip - target).length() < 1e-9);
            }
        }

        #[test]
        fn normalize_round_trip(t1 in THETA1_MIN..=THETA1_MAX, t2 in THETA2_MIN..=THETA2_MAX) {
            let q = Joints::new(t1, t2);
            prop_assert!((denormalize(normalize(q)) - q).length() < 1e-9);
        }

        #[test]
        fn displacement_bounds_motion(
            a1 in THETA1_MIN..=THETA1_MAX, a2 in THETA2_MIN..=THETA2_MAX,
            b1 in THETA1_MIN..=THETA1_MAX, b2 in THETA2_MIN..=THETA2_MAX, t in 0.0f64..=1.0,
        ) {
            let (a, b) = (Joints::new(a1, a2), Joints::new(b1, b2));
            let bound = link_displacements(a, b)[1];
            let (pa, pm) = (forward(a), forward(a.lerp(b, t)));
            prop_assert!((pm.elbow - pa.elbow).length() <= bound + 1e-9);
            prop_assert!((pm.tip - pa.tip).length() <= bound + 1e-9);
        }
    }
}
