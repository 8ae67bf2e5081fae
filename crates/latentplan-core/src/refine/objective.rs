//! The objective of one refinement step (see the [module docs](super)): the draws of a step
//! ([`Draw`]), and the cover, pose, edge and stretch terms with their gradient with respect to
//! the generated configurations ([`objective`]), computed in plain Rust.

use burn::tensor::{Device, Tensor, TensorData};
use glam::DVec2;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::teacher::Teacher;
use super::{RefineConfig, Target};
use crate::field::DEG_PER_UNIT;
use crate::latent::in_square;

/// One step's objective, each term as weighted into the total.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct RefineStats {
    /// Steps done after this one.
    pub step: usize,
    /// The weighted sum.
    pub total: f64,
    /// Sliced Wasserstein distance to the target (degrees², unweighted).
    pub cover: f64,
    /// Mean squared pose penetration (degrees², unweighted).
    pub pose: f64,
    /// Mean squared edge penetration (degrees², unweighted).
    pub edge: f64,
    /// Mean squared excess stretch (unweighted).
    pub stretch: f64,
    /// Mean squared distance to the teacher (degrees², unweighted; 0 without one).
    #[serde(default)]
    pub teacher: f64,
    /// Mean squared difference of the edges' joint steps from the teacher's, over their length
    /// (unweighted; 0 without a teacher).
    #[serde(default)]
    pub shape: f64,
}

/// One step's draws: latents, their neighbours, target samples, projection directions.
pub(super) struct Draw {
    pub(super) z: Vec<DVec2>,
    pub(super) z_next: Vec<DVec2>,
    /// Where along each edge the edge term looks: one point in each third, drawn anew each
    /// step, so that over the steps every point of an edge is checked (fixed points would let
    /// an edge jump a thin obstacle between them).
    pub(super) along: Vec<[f64; 3]>,
    pub(super) target: Vec<DVec2>,
    pub(super) directions: Vec<DVec2>,
    /// The teacher's map of the latents then their neighbours (empty without a teacher).
    pub(super) teach: Vec<DVec2>,
}

impl Draw {
    /// Draws `c.batch` latents with a neighbour each (a share of them on the square's border,
    /// [`RefineConfig::border_share`]), as many samples of the target's grid points `cover`
    /// ([`Target::cover_points`]) and `c.projections` directions; with the target's teacher,
    /// its map of the latents.
    pub(super) fn new(
        c: &RefineConfig,
        cover: &[usize],
        teacher: Option<&Teacher>,
        rng: &mut ChaCha8Rng,
    ) -> Draw {
        let (batch, projections, border_share) = (c.batch, c.projections, c.border_share);
        let on_border = ((batch as f64 * border_share.clamp(0.0, 1.0)) as usize).min(batch);
        let inside = batch - on_border;
        let m = (inside as f64).sqrt().ceil() as usize;
        let h = 1.0 / crate::planner::LatentGrid::PAPER_SIZE as f64;
        let mut z = Vec::with_capacity(batch);
        let mut z_next = Vec::with_capacity(batch);
        for s in 0..batch {
            let p = if s < inside {
                // The m × m strata, spread evenly where fewer latents than strata are drawn
                // inside (every stratum when `inside` is a square, as the default batch is).
                let cell = s * m * m / inside;
                let (i, j) = (cell / m, cell % m);
                DVec2::new(
                    (i as f64 + rng.random::<f64>()) / m as f64,
                    (j as f64 + rng.random::<f64>()) / m as f64,
                )
            } else {
                // Strata along the perimeter, counter-clockwise from the origin.
                let k = s - inside;
                let t = 4.0 * (k as f64 + rng.random::<f64>()) / on_border as f64;
                let (side, u) = ((t as usize).min(3), t.fract());
                [
                    DVec2::new(u, 0.0),
                    DVec2::new(1.0, u),
                    DVec2::new(1.0 - u, 1.0),
                    DVec2::new(0.0, 1.0 - u),
                ][side]
            };
            let d = NEIGHBOURS[rng.random_range(0..NEIGHBOURS.len())] * h;
            let mut q = p + d;
            if !in_square(q) {
                q = p - d;
            }
            // At a corner both can leave the square: a latent drawn on the border takes a
            // neighbour along it instead (one drawn inside keeps the step it has).
            if s >= inside && !in_square(q) {
                q = (p + d).clamp(DVec2::ZERO, DVec2::ONE);
            }
            z.push(p);
            z_next.push(q);
        }
        let along = (0..batch)
            .map(|_| std::array::from_fn(|k| (k as f64 + rng.random::<f64>()) / 3.0))
            .collect();
        let target = (0..batch)
            .map(|_| super::target::sample(cover, rng))
            .collect();
        let directions = (0..projections)
            .map(|_| DVec2::from_angle(rng.random_range(0.0..std::f64::consts::TAU)))
            .collect();
        let teach = match teacher {
            Some(t) => z.iter().chain(&z_next).map(|&q| t.at(q)).collect(),
            None => Vec::new(),
        };
        Draw {
            z,
            z_next,
            along,
            target,
            directions,
            teach,
        }
    }

    /// The latents then their neighbours: the rows of [`Draw::input`].
    pub(super) fn latents(&self) -> impl Iterator<Item = DVec2> + '_ {
        self.z.iter().chain(&self.z_next).copied()
    }

    /// The latents then their neighbours, `[2 · batch, 2]`.
    pub(super) fn input(&self, device: &Device) -> Tensor<2> {
        let flat: Vec<f32> = self
            .latents()
            .flat_map(|p| [p.x as f32, p.y as f32])
            .collect();
        Tensor::from_data(TensorData::new(flat, [2 * self.z.len(), 2]), device)
    }
}

/// The 8-neighbour steps of the latent grid.
const NEIGHBOURS: [DVec2; 8] = [
    DVec2::new(1.0, 0.0),
    DVec2::new(-1.0, 0.0),
    DVec2::new(0.0, 1.0),
    DVec2::new(0.0, -1.0),
    DVec2::new(1.0, 1.0),
    DVec2::new(-1.0, -1.0),
    DVec2::new(1.0, -1.0),
    DVec2::new(-1.0, 1.0),
];

/// The objective at generated configurations `out` (normalised; `G(z)` then `G(z')`), and its
/// gradient with respect to each of them.
pub(super) fn objective(
    c: &RefineConfig,
    target: &Target,
    draw: &Draw,
    out: &[DVec2],
) -> (RefineStats, Vec<DVec2>) {
    let n = draw.z.len();
    let (p, p_next) = out.split_at(n);
    let mut grad = vec![DVec2::ZERO; 2 * n];
    let deg = |q: DVec2| q * DEG_PER_UNIT;

    // Cover: sliced Wasserstein between G(z) and the target samples, in degrees.
    let mut cover = 0.0;
    let mut order: Vec<usize> = (0..n).collect();
    let mut b: Vec<f64> = Vec::with_capacity(n);
    let directions: &[DVec2] = if c.lambda_cover == 0.0 {
        &[]
    } else {
        &draw.directions
    };
    for &d in directions {
        let a: Vec<f64> = p.iter().map(|q| deg(*q).dot(d)).collect();
        b.clear();
        b.extend(draw.target.iter().map(|q| deg(*q).dot(d)));
        b.sort_by(f64::total_cmp);
        order.sort_by(|&x, &y| a[x].total_cmp(&a[y]));
        for (rank, &i) in order.iter().enumerate() {
            let r = a[i] - b[rank];
            cover += r * r;
            grad[i] += c.lambda_cover * 2.0 * r * d * DEG_PER_UNIT / (n * directions.len()) as f64;
        }
    }
    cover /= (n * directions.len().max(1)) as f64;

    // Pose and edge: penetration past the margin, read from the signed distance.
    let m = c.margin_deg;
    let penetration = |q: DVec2| {
        let (s, g) = target.field.sample(q);
        let pen = (m - s).max(0.0);
        (pen * pen, -2.0 * pen * g)
    };
    let mut pose = 0.0;
    for (k, q) in out.iter().enumerate() {
        let (v, g) = penetration(*q);
        pose += v;
        grad[k] += c.lambda_pose * g / (2 * n) as f64;
    }
    pose /= (2 * n) as f64;
    let mut edge = 0.0;
    let mut stretch = 0.0;
    let h_deg = |i: usize| deg(draw.z_next[i] - draw.z[i]).length();
    for i in 0..n {
        for t in draw.along[i] {
            let (v, g) = penetration(p[i].lerp(p_next[i], t));
            edge += v;
            grad[i] += c.lambda_edge * (1.0 - t) * g / (3 * n) as f64;
            grad[n + i] += c.lambda_edge * t * g / (3 * n) as f64;
        }
        let e = deg(p_next[i] - p[i]);
        let len = e.length();
        let r = len / h_deg(i);
        if r > c.max_stretch && len > 0.0 {
            let x = r - c.max_stretch;
            stretch += x * x;
            // d(x²)/d p_next = 2x · e / (len · h), back to normalised units.
            let g = 2.0 * x * e / (len * h_deg(i)) * DEG_PER_UNIT * c.lambda_stretch / n as f64;
            grad[n + i] += g;
            grad[i] -= g;
        }
    }
    edge /= (3 * n) as f64;
    stretch /= n as f64;

    // Teacher and shape: the distance to the teacher's map, and each edge's step against the
    // teacher's step along it.
    let (mut teacher, mut shape) = (0.0, 0.0);
    let lambda_shape = shape_weight(c, target);
    if draw.teach.len() == 2 * n && (c.lambda_teacher > 0.0 || c.lambda_shape > 0.0) {
        for (k, (q, t)) in out.iter().zip(&draw.teach).enumerate() {
            let r = deg(*q - *t);
            teacher += r.length_squared();
            grad[k] += c.lambda_teacher * 2.0 * r * DEG_PER_UNIT / (2 * n) as f64;
        }
        teacher /= (2 * n) as f64;
        let (t, t_next) = draw.teach.split_at(n);
        for i in 0..n {
            let h = h_deg(i);
            let d = deg((p_next[i] - p[i]) - (t_next[i] - t[i])) / h;
            shape += d.length_squared();
            let g = lambda_shape * 2.0 * d * DEG_PER_UNIT / (h * n as f64);
            grad[n + i] += g;
            grad[i] -= g;
        }
        shape /= n as f64;
    }
    let stats = RefineStats {
        step: 0,
        total: c.lambda_cover * cover
            + c.lambda_pose * pose
            + c.lambda_edge * edge
            + c.lambda_stretch * stretch
            + c.lambda_teacher * teacher
            + lambda_shape * shape,
        cover,
        pose,
        edge,
        stretch,
        teacher,
        shape,
    };
    (stats, grad)
}

/// The shape term's weight on `target` ([`RefineConfig::shape_per_share`]).
fn shape_weight(c: &RefineConfig, target: &Target) -> f64 {
    if c.shape_per_share {
        c.lambda_shape / target.area_share().max(super::config::SHAPE_SHARE_FLOOR)
    } else {
        c.lambda_shape
    }
}

/// The rows of an `[n, 2]` tensor as points.
pub(super) fn to_points(t: Tensor<2>) -> Vec<DVec2> {
    let values = t.into_data().try_to_vec::<f32>().unwrap_or_default();
    values
        .chunks_exact(2)
        .map(|v| DVec2::new(f64::from(v[0]), f64::from(v[1])))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::testing::identity_taught_target;
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn the_draw_covers_the_square_and_puts_its_share_on_the_border() {
        let c = RefineConfig {
            border_share: 0.1,
            ..RefineConfig::default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let draw = Draw::new(&c, &[0], None, &mut rng);
        let inside = c.batch - (c.batch as f64 * 0.1) as usize;
        let on_border = |z: &DVec2| z.x == 0.0 || z.x == 1.0 || z.y == 0.0 || z.y == 1.0;
        assert!(draw.z[inside..].iter().all(on_border));
        // Every side gets its quarter, and the strata inside reach every side of the square.
        for side in [|z: &DVec2| z.y == 0.0, |z: &DVec2| z.x == 1.0] {
            let n = draw.z[inside..].iter().filter(|z| side(z)).count();
            assert!((20..=30).contains(&n), "{n}");
        }
        let (lo, hi) = draw.z[..inside]
            .iter()
            .fold((DVec2::ONE, DVec2::ZERO), |(lo, hi), z| {
                (lo.min(*z), hi.max(*z))
            });
        assert!(
            lo.max_element() < 0.04 && hi.min_element() > 0.96,
            "{lo} {hi}"
        );
        // Each neighbour lies one grid step away; those of the border's latents in the square.
        let h = 1.0 / crate::planner::LatentGrid::PAPER_SIZE as f64;
        for (k, (p, q)) in draw.z.iter().zip(&draw.z_next).enumerate() {
            if k >= inside {
                assert!(in_square(*q), "{q}");
            }
            let d = (*q - *p).abs();
            assert!(
                d.max_element() <= h + 1e-12 && d.max_element() > 0.0,
                "{p} {q}"
            );
        }
        assert!(draw.teach.is_empty());
    }

    #[test]
    fn the_objective_gradient_matches_finite_differences() {
        let target = identity_taught_target();
        let c = RefineConfig {
            batch: 16,
            projections: 4,
            lambda_stretch: 1.0,
            max_stretch: 0.5,
            lambda_teacher: 0.5,
            lambda_shape: 2.0,
            shape_per_share: true,
            border_share: 0.1,
            ..RefineConfig::default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let draw = Draw::new(
            &c,
            &target.cover_points(0.0),
            target.teacher.as_deref(),
            &mut rng,
        );
        // Points around the obstacle's C-space image, spread so that every term is active.
        let out: Vec<DVec2> = (0..2 * c.batch)
            .map(|k| DVec2::new(0.3 + 0.02 * k as f64, 0.2 + 0.011 * k as f64))
            .collect();
        let (stats, grad) = objective(&c, &target, &draw, &out);
        // The shape term weighs in over the piece's share of the box.
        let share = target.area_share();
        let flat = RefineConfig {
            shape_per_share: false,
            ..c.clone()
        };
        let plain = objective(&flat, &target, &draw, &out).0;
        let extra = (c.lambda_shape / share - c.lambda_shape) * stats.shape;
        assert!(share < 1.0 && (stats.total - plain.total - extra).abs() < 1e-9 * stats.total);
        assert!(
            stats.pose > 0.0
                && stats.edge > 0.0
                && stats.stretch > 0.0
                && stats.teacher > 0.0
                && stats.shape > 0.0,
            "{stats:?}"
        );
        let eps = 1e-6;
        for k in [0, 5, 16, 21, 31] {
            for axis in [DVec2::X, DVec2::Y] {
                let mut plus = out.clone();
                plus[k] += axis * eps;
                let mut minus = out.clone();
                minus[k] -= axis * eps;
                let numeric = (objective(&c, &target, &draw, &plus).0.total
                    - objective(&c, &target, &draw, &minus).0.total)
                    / (2.0 * eps);
                let analytic = grad[k].dot(axis);
                assert!(
                    (numeric - analytic).abs() <= 1e-3 * numeric.abs().max(1.0),
                    "point {k}: numeric {numeric}, analytic {analytic}"
                );
            }
        }
    }
}
