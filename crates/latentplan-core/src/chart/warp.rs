//! One round of density equalisation as a map of the latent square onto itself: the raster's
//! `(r + 1)²` nodes where the flow took them, bilinear in each moved cell.
//!
//! Where every moved cell is a strictly convex quadrilateral, counter-clockwise like the cell it
//! came from, the map is one to one (a bilinear map's Jacobian determinant is affine in each
//! cell coordinate, so positive at the four corners means positive throughout) and onto the
//! square (the border nodes stay on their sides, the corners stay put). The chart maps a latent
//! back through the warps ([`Warp::inverse`]) onto the harmonic embedding, which folds nothing:
//! so the chart folds nothing either, however thin the mesh's triangles (a thin triangle's
//! corners carried *forward* through a bilinear map can turn over; the map itself cannot).

use glam::DVec2;

use super::locate::clamped_index;

/// Buckets per side of the inverse's cell lookup.
const BUCKETS: usize = 128;

/// The most cells [`Warp::inverse_near`] walks before it looks `q` up in the buckets.
const WALK: usize = 64;

/// How far outside a moved cell's side a point may lie and still count as inside it, for the
/// walk (the bilinear inverse then decides).
const WALK_SLACK: f64 = 1e-13;

/// Newton steps polishing the bilinear inverse's closed form.
const NEWTON: usize = 1;

/// A one-to-one map of the latent square onto itself, bilinear on each cell of an `r × r`
/// raster.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Warp {
    r: usize,
    /// Node `(i, j)`'s image at `i * (r + 1) + j`.
    nodes: Vec<DVec2>,
    /// `start[b]..start[b + 1]` indexes `cells` for bucket `b`.
    start: Vec<u32>,
    cells: Vec<u32>,
}

/// The identity's node `(i, j)` of an `r × r` raster.
pub(crate) fn grid_node(r: usize, i: usize, j: usize) -> DVec2 {
    DVec2::new(i as f64, j as f64) / r as f64
}

/// The cell `(i, j)` of an `r × r` raster that holds `z` (the square's far sides in the last).
/// (`as` truncates toward zero and saturates: the floor for a coordinate in the square, 0
/// below it.)
pub(crate) fn cell_of(r: usize, z: DVec2) -> (usize, usize) {
    let c = |x: f64| clamped_index(x * r as f64, r);
    (c(z.x), c(z.y))
}

fn bucket(x: f64) -> usize {
    clamped_index(x * BUCKETS as f64, BUCKETS)
}

impl Warp {
    /// The warp of the moved `nodes` of an `r × r` raster, or `None` where they do not make a
    /// one-to-one map of the square: a count other than `(r + 1)²`, a node outside the square
    /// or not finite, a border node off its side, or a moved cell not strictly convex and
    /// counter-clockwise.
    pub fn new(r: usize, nodes: Vec<DVec2>) -> Option<Warp> {
        Warp::unindexed(r, nodes).map(Warp::indexed)
    }

    /// [`Warp::new`] without the inverse's cell lookup: [`Warp::forward`] works, the
    /// inverses need [`Warp::indexed`] first. (The equalisation tries many warps and keeps one.)
    pub(crate) fn unindexed(r: usize, nodes: Vec<DVec2>) -> Option<Warp> {
        if r == 0 || nodes.len() != (r + 1) * (r + 1) {
            return None;
        }
        let at = |i: usize, j: usize| nodes[i * (r + 1) + j];
        for i in 0..=r {
            for j in 0..=r {
                let p = at(i, j);
                let inside = crate::latent::in_square(p);
                let sides = (i != 0 || p.x == 0.0)
                    && (i != r || p.x == 1.0)
                    && (j != 0 || p.y == 0.0)
                    && (j != r || p.y == 1.0);
                if !inside || !sides {
                    return None;
                }
            }
        }
        for i in 0..r {
            for j in 0..r {
                let quad = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
                let convex = (0..4).all(|k| {
                    let (a, b, c) = (quad[k], quad[(k + 1) % 4], quad[(k + 2) % 4]);
                    (b - a).perp_dot(c - b) > 0.0
                });
                if !convex {
                    return None;
                }
            }
        }
        Some(Warp {
            r,
            nodes,
            start: Vec::new(),
            cells: Vec::new(),
        })
    }

    /// The warp with the inverse's cell lookup built: each moved cell listed in the buckets
    /// its bounding box meets.
    pub(crate) fn indexed(self) -> Warp {
        let r = self.r;
        let mut boxes = Vec::with_capacity(r * r);
        for i in 0..r {
            for j in 0..r {
                let [p00, p10, p01, p11] = self.corners(i, j);
                let (lo, hi) = (
                    p00.min(p10).min(p01).min(p11),
                    p00.max(p10).max(p01).max(p11),
                );
                boxes.push(((bucket(lo.x), bucket(hi.x)), (bucket(lo.y), bucket(hi.y))));
            }
        }
        let (start, cells) = super::locate::bucket_lists(&boxes, BUCKETS);
        Warp {
            start,
            cells,
            ..self
        }
    }

    /// The moved nodes, node `(i, j)` at `i * (r + 1) + j`.
    pub fn nodes(&self) -> &[DVec2] {
        &self.nodes
    }

    fn corners(&self, i: usize, j: usize) -> [DVec2; 4] {
        // The cell's two rows of nodes as one slice: one bounds check, not four.
        let row = self.r + 1;
        let at = &self.nodes[i * row + j..i * row + j + row + 2];
        [at[0], at[row], at[1], at[row + 1]]
    }

    /// Where the warp takes `z`: bilinear between the moved nodes of the cell holding it.
    pub fn forward(&self, z: DVec2) -> DVec2 {
        let r = self.r as f64;
        let (i, j) = cell_of(self.r, z);
        let p = bilinear(self.corners(i, j), z.x * r - i as f64, z.y * r - j as f64);
        on_border(z, p.clamp(DVec2::ZERO, DVec2::ONE))
    }

    /// The latent in cell `(i, j)` that the warp takes nearest `q`, and how far outside the
    /// cell (in cell units, 0 inside) the exact inverse of `q` lies.
    fn solve_in(&self, i: usize, j: usize, q: DVec2) -> (f64, DVec2) {
        let (u, v) = invert_bilinear(self.corners(i, j), q);
        let outside = (-u).max(u - 1.0).max(-v).max(v - 1.0).max(0.0);
        let r = self.r as f64;
        let z = DVec2::new(
            (i as f64 + u.clamp(0.0, 1.0)) / r,
            (j as f64 + v.clamp(0.0, 1.0)) / r,
        );
        (outside, z)
    }

    /// [`Warp::inverse`], looking first by walking the moved cells from `hint` (the cell
    /// where the last latent was found, updated): for latents that come in order, as the
    /// planner's grid does, the cell is found in a step or two.
    pub fn inverse_near(&self, q: DVec2, hint: &mut usize) -> DVec2 {
        let q = q.clamp(DVec2::ZERO, DVec2::ONE);
        let r = self.r;
        let mut c = (*hint).min(r * r - 1);
        for _ in 0..WALK {
            let (i, j) = (c / r, c % r);
            let [p00, p10, p01, p11] = self.corners(i, j);
            // Step across the first side that has `q` outside it, where there is a cell.
            let step = if (p10 - p00).perp_dot(q - p00) < -WALK_SLACK && j > 0 {
                Some(c - 1)
            } else if (p11 - p10).perp_dot(q - p10) < -WALK_SLACK && i + 1 < r {
                Some(c + r)
            } else if (p01 - p11).perp_dot(q - p11) < -WALK_SLACK && j + 1 < r {
                Some(c + 1)
            } else if (p00 - p01).perp_dot(q - p01) < -WALK_SLACK && i > 0 {
                Some(c - r)
            } else {
                None
            };
            match step {
                Some(next) => c = next,
                None => {
                    let (outside, z) = self.solve_in(i, j, q);
                    if outside > 1e-9 {
                        break;
                    }
                    *hint = c;
                    return on_border(q, z);
                }
            }
        }
        self.inverse(q)
    }

    /// The latent that the warp takes to `q` (`q` clamped into the square).
    pub fn inverse(&self, q: DVec2) -> DVec2 {
        let q = q.clamp(DVec2::ZERO, DVec2::ONE);
        let b = bucket(q.x) * BUCKETS + bucket(q.y);
        let r = self.r;
        let mut best: Option<(f64, DVec2)> = None;
        for &c in &self.cells[self.start[b] as usize..self.start[b + 1] as usize] {
            let (i, j) = (c as usize / r, c as usize % r);
            // A moved cell is the convex quadrilateral of its corners (a bilinear map keeps
            // the cell's sides straight): four cross products rule most candidates out.
            let [p00, p10, p01, p11] = self.corners(i, j);
            let slack = -1e-12;
            let inside = (p10 - p00).perp_dot(q - p00) >= slack
                && (p11 - p10).perp_dot(q - p10) >= slack
                && (p01 - p11).perp_dot(q - p11) >= slack
                && (p00 - p01).perp_dot(q - p01) >= slack;
            if !inside && best.is_some() {
                continue;
            }
            let (outside, z) = self.solve_in(i, j, q);
            if outside <= 1e-12 {
                return on_border(q, z);
            }
            if best.is_none_or(|(o, _)| outside < o) {
                best = Some((outside, z));
            }
        }
        // Every point of the square lies in some moved cell; rounding can leave it a hair
        // outside all of its bucket's, and then the nearest one's clamped inverse is it.
        on_border(q, best.map_or(q, |(_, z)| z))
    }
}

/// `z`'s coordinates that lie on the square's border put back on it exactly in `moved` (the
/// warps keep the border; interpolation rounds 1 to 1 − 1e-16).
pub(crate) fn on_border(from: DVec2, moved: DVec2) -> DVec2 {
    let keep = |a: f64, b: f64| if a == 0.0 || a == 1.0 { a } else { b };
    DVec2::new(keep(from.x, moved.x), keep(from.y, moved.y))
}

/// The bilinear blend of corners `[p00, p10, p01, p11]` at `(u, v)`.
fn bilinear([p00, p10, p01, p11]: [DVec2; 4], u: f64, v: f64) -> DVec2 {
    p00 * ((1.0 - u) * (1.0 - v)) + p10 * (u * (1.0 - v)) + p01 * ((1.0 - u) * v) + p11 * (u * v)
}

/// The `(u, v)` whose bilinear blend of `corners` is `q`: the root of the quadratic in `v`
/// nearest `[0, 1]`, then two Newton steps to polish it (possibly outside `[0, 1]²` where `q`
/// lies outside the cell).
fn invert_bilinear(corners: [DVec2; 4], q: DVec2) -> (f64, f64) {
    let [p00, p10, p01, p11] = corners;
    let (b, c, d) = (p10 - p00, p01 - p00, p11 - p10 - p01 + p00);
    let e = q - p00;
    // (e − c v) × (b + d v) = 0: A v² + B v + C = 0.
    let (qa, qb, qc) = (-c.perp_dot(d), e.perp_dot(d) - c.perp_dot(b), e.perp_dot(b));
    let roots: [f64; 2] = if qa.abs() <= 1e-14 * (qb.abs() + qc.abs()).max(1e-300) {
        [-qc / qb, f64::NAN]
    } else {
        let disc = qb * qb - 4.0 * qa * qc;
        let s = disc.max(0.0).sqrt();
        // The stable pair of roots.
        let t = -0.5 * (qb + qb.signum() * s);
        [t / qa, if t == 0.0 { 0.0 } else { qc / t }]
    };
    let outside = |x: f64| {
        if x.is_finite() {
            (-x).max(x - 1.0).max(0.0)
        } else {
            f64::INFINITY
        }
    };
    let v = if outside(roots[1]) < outside(roots[0]) {
        roots[1]
    } else if roots[0].is_finite() {
        roots[0]
    } else {
        0.5
    };
    let along = b + d * v;
    let mut u = (e - c * v).dot(along) / along.length_squared().max(1e-300);
    let mut v = v;
    for _ in 0..NEWTON {
        let f = bilinear(corners, u, v) - q;
        let du = (p10 - p00) * (1.0 - v) + (p11 - p01) * v;
        let dv = (p01 - p00) * (1.0 - u) + (p11 - p10) * u;
        let det = du.perp_dot(dv);
        if det.abs() < 1e-300 {
            break;
        }
        u -= f.perp_dot(dv) / det;
        v -= du.perp_dot(f) / det;
    }
    (u, v)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn identity(r: usize) -> Vec<DVec2> {
        (0..=r)
            .flat_map(|i| (0..=r).map(move |j| grid_node(r, i, j)))
            .collect()
    }

    #[test]
    fn a_smooth_warp_is_undone_by_its_inverse_and_keeps_the_border() {
        let r = 8;
        let bend = |p: DVec2| {
            let s = (std::f64::consts::PI * p.x).sin() * (std::f64::consts::PI * p.y).sin();
            on_border(p, p + DVec2::new(0.08, -0.05) * s)
        };
        let warp = Warp::new(r, identity(r).into_iter().map(bend).collect()).expect("convex");
        for k in 0..=40 {
            for l in 0..=40 {
                let z = DVec2::new(k as f64, l as f64) / 40.0;
                let back = warp.inverse(warp.forward(z));
                assert!(back.distance(z) < 1e-9, "{z} → {back}");
            }
        }
        let mut hint = 0;
        for k in 0..=40 {
            for l in 0..=40 {
                let z = DVec2::new(k as f64, l as f64) / 40.0;
                let q = warp.forward(z);
                assert!(warp.inverse_near(q, &mut hint).distance(warp.inverse(q)) < 1e-12);
            }
        }
        assert_eq!(warp.forward(DVec2::new(0.0, 0.3)).x, 0.0);
        assert_eq!(warp.inverse(DVec2::new(0.7, 1.0)).y, 1.0);
    }

    #[test]
    fn nodes_that_turn_a_cell_over_or_leave_the_border_make_no_warp() {
        let r = 4;
        let mut nodes = identity(r);
        nodes[2 * (r + 1) + 2] = DVec2::new(0.9, 0.9); // past its neighbours
        assert!(Warp::new(r, nodes).is_none());
        let mut nodes = identity(r);
        nodes[2] = DVec2::new(0.01, 0.5); // a node of the left side moved off it
        assert!(Warp::new(r, nodes).is_none());
        assert!(Warp::new(r, identity(3)).is_none(), "wrong count");
        assert!(Warp::new(r, identity(r)).is_some());
    }
}
