//! Density equalisation in the latent square: the flow-based cartogram of Gastner, Seguy and
//! More (PNAS 2018), after the diffusion cartogram of Gastner and Newman (2004).
//!
//! The harmonic embedding squeezes long fingers of the piece into slivers (harmonic measure
//! decays exponentially along a finger), so few latents reach them. Here each triangle's joint
//! area is its "population" on the latent square; the density `ρ₀` (joint area per latent
//! area, mean 1) is rasterised, and the latent square flows by `v = ∇Φ / ρ_t` with `∇²Φ = ρ₀ − 1`
//! (Neumann border) and `ρ_t = (1 − t) ρ₀ + t`, which carries the density to uniform at `t = 1`
//! (the continuity equation holds exactly). The normal velocity is zero on the border, so the
//! border slides along itself and the corners stay; the flow of a smooth field folds nothing.
//! The flow moves the `(R + 1)²` raster nodes; each round's moved raster is a [`Warp`] of the
//! square (bilinear in each cell, one to one), the mesh's vertices follow it, and a few rounds
//! refine what one raster could not resolve. The chart keeps the warps and maps a latent back
//! through them onto the harmonic embedding, so no round can fold it.
//!
//! Equalising in full is not what planning wants, though: where the harmonic map gives an
//! obstacle's tip a wide share of the square, the flow takes it back, and latent neighbours
//! then straddle the tip (their straight joint segment cuts it). Each round is held back where
//! it bends the mesh hardest (`held_warp`).

use faer::Mat;
use glam::DVec2;

use super::locate::group;
use super::mesh::doubled_area;
use super::warp::{Warp, cell_of, grid_node, on_border};

/// Raster cells per side.
pub(crate) const RASTER: usize = 32;

/// The density floor (a share of the mean), so that the flow's speed stays bounded.
const FLOOR: f64 = 0.15;

/// The most a raster node may move in one step, in raster cells.
const STEP_CELLS: f64 = 0.5;

/// The most steps of one round's flow.
const MAX_STEPS: usize = 400;

/// The fields of one round: the density and the potential's gradient on a staggered grid.
struct Flow {
    r: usize,
    /// Density per cell, `rho[i * r + j]` for cell `(i, j)` (z1 index outer).
    rho: Vec<f64>,
    /// `∂Φ/∂z1` on the `(r + 1) × r` faces normal to z1 (zero on the border).
    gx: Vec<f64>,
    /// `∂Φ/∂z2` on the `r × (r + 1)` faces normal to z2 (zero on the border).
    gy: Vec<f64>,
}

/// The orthonormal DCT-II matrix of size `r`: `c[k][n] = a_k cos(π (n + ½) k / r)`.
fn dct_matrix(r: usize) -> Mat<f64> {
    Mat::from_fn(r, r, |k, n| {
        let a = if k == 0 {
            (1.0 / r as f64).sqrt()
        } else {
            (2.0 / r as f64).sqrt()
        };
        a * (std::f64::consts::PI * (n as f64 + 0.5) * k as f64 / r as f64).cos()
    })
}

impl Flow {
    /// The flow for a density raster (`r × r`, mean 1).
    fn new(r: usize, rho: Vec<f64>) -> Flow {
        let h = 1.0 / r as f64;
        let c = dct_matrix(r);
        let f = Mat::from_fn(r, r, |i, j| rho[i * r + j] - 1.0);
        let fh = &c * &f * c.transpose();
        // The 5-point Laplacian's eigenvalues on a cell-centred grid with reflecting borders.
        let lambda = |k: usize| 2.0 - 2.0 * (std::f64::consts::PI * k as f64 / r as f64).cos();
        let ph = Mat::from_fn(r, r, |k, l| {
            if k == 0 && l == 0 {
                0.0
            } else {
                -fh[(k, l)] * h * h / (lambda(k) + lambda(l))
            }
        });
        let phi = c.transpose() * &ph * &c;
        let mut gx = vec![0.0; (r + 1) * r];
        for i in 1..r {
            for j in 0..r {
                gx[i * r + j] = (phi[(i, j)] - phi[(i - 1, j)]) / h;
            }
        }
        let mut gy = vec![0.0; r * (r + 1)];
        for i in 0..r {
            for j in 1..r {
                gy[i * (r + 1) + j] = (phi[(i, j)] - phi[(i, j - 1)]) / h;
            }
        }
        Flow { r, rho, gx, gy }
    }

    /// Bilinear interpolation of a field sampled at `(i + ox, j + oy) / r` on an `nx × ny` grid
    /// (`nx, ny ≥ 2`: the raster's fields have `r` and `r + 1` samples a side).
    fn sample(values: &[f64], nx: usize, ny: usize, u: f64, v: f64) -> f64 {
        let u = u.clamp(0.0, (nx - 1) as f64);
        let v = v.clamp(0.0, (ny - 1) as f64);
        let (i, j) = (
            (u as usize).min(nx.saturating_sub(2)),
            (v as usize).min(ny.saturating_sub(2)),
        );
        let (fu, fv) = (u - i as f64, v - j as f64);
        // `i + 1 < nx` and `j + 1 < ny` (grids of at least 2 × 2): no clamp needed.
        let row = &values[i * ny..(i + 2) * ny];
        let (a, b) = (&row[j..j + 2], &row[ny + j..ny + j + 2]);
        a[0] * (1.0 - fu) * (1.0 - fv)
            + b[0] * fu * (1.0 - fv)
            + a[1] * (1.0 - fu) * fv
            + b[1] * fu * fv
    }

    /// The velocity at latent `z` and flow time `t`.
    fn velocity(&self, z: DVec2, t: f64) -> DVec2 {
        let r = self.r;
        let (u, v) = (z.x * r as f64, z.y * r as f64);
        let gx = Self::sample(&self.gx, r + 1, r, u, v - 0.5);
        let gy = Self::sample(&self.gy, r, r + 1, u - 0.5, v);
        let rho = Self::sample(&self.rho, r, r, u - 0.5, v - 0.5);
        DVec2::new(gx, gy) / ((1.0 - t) * rho + t)
    }

    /// The fastest speed over the raster at time `t` (an upper bound for the step size).
    fn max_speed(&self, t: f64) -> f64 {
        let r = self.r;
        let mut top = 0.0f64;
        for i in 0..r {
            for j in 0..r {
                let gx = self.gx[i * r + j].abs().max(self.gx[(i + 1) * r + j].abs());
                let gy = self.gy[i * (r + 1) + j]
                    .abs()
                    .max(self.gy[i * (r + 1) + j + 1].abs());
                let rho = (1.0 - t) * self.rho[i * r + j] + t;
                top = top.max(gx.hypot(gy) / rho);
            }
        }
        top
    }
}

/// `x.floor()` for `|x| < 2⁶³`, without the call to libm's `floor` that x86-64's baseline
/// instruction set makes of it (wasm has an instruction).
fn floor(x: f64) -> f64 {
    let t = x as i64 as f64;
    if t > x { t - 1.0 } else { t }
}

/// The density raster of triangles with latent positions `z`: each triangle's weight (its
/// joint area) split over the four cells nearest its latent centroid (cloud in cell), then
/// smoothed once, scaled to mean 1 and floored.
fn density(z: &[DVec2], triangles: &[[u32; 3]], weight: &[f64], r: usize) -> Vec<f64> {
    let mut mass = vec![0.0; r * r];
    let last = r as isize - 1;
    for (t, &w) in triangles.iter().zip(weight) {
        let c = (z[t[0] as usize] + z[t[1] as usize] + z[t[2] as usize]) / 3.0;
        let (u, v) = (c.x * r as f64 - 0.5, c.y * r as f64 - 0.5);
        let (i0, j0) = (floor(u), floor(v));
        let (fu, fv) = (u - i0, v - j0);
        // The four cells around the centroid, reflected at the border like the Neumann solve.
        let (i0, j0) = (i0 as isize, j0 as isize);
        let rows = [
            i0.clamp(0, last) as usize * r,
            (i0 + 1).clamp(0, last) as usize * r,
        ];
        let cols = [j0.clamp(0, last) as usize, (j0 + 1).clamp(0, last) as usize];
        for (row, wi) in rows.into_iter().zip([1.0 - fu, fu]) {
            for (col, wj) in cols.into_iter().zip([1.0 - fv, fv]) {
                mass[row + col] += w * wi * wj;
            }
        }
    }
    // One pass of a [1 2 1]/4 blur along each axis (reflecting borders).
    let blur = |m: &[f64], along_i: bool| {
        let mut out = vec![0.0; r * r];
        for i in 0..r {
            for j in 0..r {
                let at = |d: isize| {
                    let (a, b) = if along_i {
                        ((i as isize + d).clamp(0, r as isize - 1) as usize, j)
                    } else {
                        (i, (j as isize + d).clamp(0, r as isize - 1) as usize)
                    };
                    m[a * r + b]
                };
                out[i * r + j] = (at(-1) + 2.0 * at(0) + at(1)) / 4.0;
            }
        }
        out
    };
    let mass = blur(&blur(&mass, true), false);
    let mean = mass.iter().sum::<f64>() / (r * r) as f64;
    if mean <= 0.0 {
        return vec![1.0; r * r];
    }
    let floored: Vec<f64> = mass.iter().map(|m| (m / mean).max(FLOOR)).collect();
    let mean = floored.iter().sum::<f64>() / (r * r) as f64;
    floored.into_iter().map(|x| x / mean).collect()
}

/// Moves the raster's `(r + 1)²` nodes along the flow from `t = 0` to 1 (midpoint steps);
/// returns their end positions, node `(i, j)` at `i * (r + 1) + j`.
fn flow_nodes(flow: &Flow) -> Vec<DVec2> {
    let r = flow.r;
    let mut nodes: Vec<DVec2> = (0..=r)
        .flat_map(|i| (0..=r).map(move |j| grid_node(r, i, j)))
        .collect();
    let mut t = 0.0;
    let cell = 1.0 / r as f64;
    for _ in 0..MAX_STEPS {
        if t >= 1.0 {
            break;
        }
        let speed = flow.max_speed(t).max(1e-12);
        let dt = (STEP_CELLS * cell / speed).min(1.0 - t);
        for p in &mut nodes {
            let mid = *p + flow.velocity(*p, t) * (dt / 2.0);
            let next = *p + flow.velocity(mid, t + dt / 2.0) * dt;
            *p = next.clamp(DVec2::ZERO, DVec2::ONE);
        }
        t += dt;
    }
    nodes
}

/// The density's spread (root mean square of its deviation from the mean, 1) below which the
/// latent square counts as equalised and no further round is taken: on the first ten of fold 0's
/// test scenes the rounds after that moved no raster node by more than a fifth of a cell.
const SETTLED: f64 = 0.02;

/// The root mean square of `rho`'s deviation from 1 (its mean).
fn spread(rho: &[f64]) -> f64 {
    (rho.iter().map(|x| (x - 1.0).powi(2)).sum::<f64>() / rho.len() as f64).sqrt()
}

/// Shares of a round's motion tried in turn, until the moved raster makes a [`Warp`].
const SHARES: [f64; 5] = [1.0, 0.5, 0.25, 0.125, 0.0625];

/// Rounds of holding a round's motion back around the triangles it would turn over.
const HOLD_ROUNDS: usize = 10;

/// Latent areas below this count as zero.
const AREA_TOLERANCE: f64 = 1e-14;

/// The raster's nodes moved toward `nodes` by `share` times each node's own share, the border
/// kept exactly.
fn blend(r: usize, nodes: &[DVec2], share: f64, own: &[f64]) -> Vec<DVec2> {
    nodes
        .iter()
        .zip(own)
        .enumerate()
        .map(|(k, (&p, a))| {
            let from = grid_node(r, k / (r + 1), k % (r + 1));
            on_border(from, from.lerp(p, share * a))
        })
        .collect()
}

/// The triangles at each vertex (a counting-sorted list), the same for every round.
pub(super) struct VertexTriangles {
    /// `start[v]..start[v + 1]` indexes `triangles` for vertex `v`.
    start: Vec<u32>,
    triangles: Vec<u32>,
}

impl VertexTriangles {
    pub(super) fn new(vertices: usize, triangles: &[[u32; 3]]) -> VertexTriangles {
        let (start, triangles) = group(
            vertices,
            triangles
                .iter()
                .enumerate()
                .flat_map(|(t, tri)| tri.iter().map(move |&v| (v as usize, t as u32))),
        );
        VertexTriangles { start, triangles }
    }

    pub(super) fn at(&self, v: usize) -> &[u32] {
        &self.triangles[self.start[v] as usize..self.start[v + 1] as usize]
    }
}

/// The mesh as [`held_warp`] walks it in one round: each vertex's raster cell and the vertices
/// of each cell (a counting-sorted list).
struct Incidence {
    /// The raster cell (`i * r + j`) holding each vertex's latent.
    cell: Vec<u32>,
    /// `cell_start[c]..cell_start[c + 1]` indexes `cell_vertices` for cell `c`.
    cell_start: Vec<u32>,
    cell_vertices: Vec<u32>,
}

impl Incidence {
    fn new(r: usize, z: &[DVec2]) -> Incidence {
        let cell: Vec<u32> = z
            .iter()
            .map(|&p| {
                let (i, j) = cell_of(r, p);
                (i * r + j) as u32
            })
            .collect();
        let (cell_start, cell_vertices) = group(
            r * r,
            cell.iter()
                .enumerate()
                .map(|(v, &c)| (c as usize, v as u32)),
        );
        Incidence {
            cell,
            cell_start,
            cell_vertices,
        }
    }

    fn in_cell(&self, c: usize) -> &[u32] {
        &self.cell_vertices[self.cell_start[c] as usize..self.cell_start[c + 1] as usize]
    }
}

/// The mesh as one round finds it, for [`held_warp`]'s tries.
struct RoundMesh<'a> {
    /// The vertices' latents before the round.
    z: &'a [DVec2],
    triangles: &'a [[u32; 3]],
    /// Which triangles are not turned over already.
    upright: &'a [bool],
    /// The round's raster cells, built on its first hold.
    incidence: std::cell::OnceCell<Incidence>,
    /// The triangles at each vertex, built on the first hold of any round.
    at_vertex: &'a std::cell::OnceCell<VertexTriangles>,
}

/// One round's warp toward the flow's `nodes`, held back where it bends the mesh hardest: a
/// triangle of `mesh` that the warp would turn over (a thin one, where the warp is far from
/// affine across it) stops the nodes of the raster cells holding its corners, and halves the
/// motion of the ring around them, until no triangle turns. That is where latent neighbours
/// would otherwise straddle an obstacle's tip. Measured on the wild scenes of seed 7 (the
/// planner graph's edges whose joint segment collides, summed, and the mean coverage): every
/// round whole 1,940 edges at 0.872, held back 84 at 0.853, no equalisation 93 at 0.827.
/// `mesh.upright` says which triangles are not turned over already. Returns the warp and
/// the latents moved by it; `None` where holding takes more than [`HOLD_ROUNDS`].
///
/// After the first try only what the held nodes touch is redone: a vertex's image depends on
/// the four nodes of its cell alone, so the vertices of the cells around a changed node move,
/// and the triangles at those vertices are checked again.
fn held_warp(
    r: usize,
    nodes: &[DVec2],
    share: f64,
    mesh: &RoundMesh<'_>,
) -> Option<(Warp, Vec<DVec2>)> {
    let RoundMesh {
        z,
        triangles,
        upright,
        incidence,
        at_vertex,
    } = mesh;
    // Built on the first hold: a try that turns nothing over never needs them.
    let incidence = || incidence.get_or_init(|| Incidence::new(r, z));
    let at_vertex = || at_vertex.get_or_init(|| VertexTriangles::new(z.len(), triangles));
    let turns = |moved: &[DVec2], t: usize| {
        upright[t] && doubled_area(moved, &triangles[t]) < -AREA_TOLERANCE
    };
    let mut own = vec![1.0f64; nodes.len()];
    let mut moved: Vec<DVec2> = Vec::new();
    let mut turned: Vec<bool> = Vec::new();
    // The triangles turned over, each once (some no longer, after a recheck).
    let mut turned_list: Vec<u32> = Vec::new();
    // The nodes whose share changed since the last try (`None`: the first try).
    let mut changed: Option<Vec<usize>> = None;
    let mut cell_seen = vec![false; r * r];
    let mut triangle_seen = vec![false; triangles.len()];
    for _ in 0..HOLD_ROUNDS {
        let warp = Warp::unindexed(r, blend(r, nodes, share, &own))?;
        match &changed {
            None => {
                moved = z.iter().map(|&p| warp.forward(p)).collect();
                turned = (0..triangles.len()).map(|t| turns(&moved, t)).collect();
                turned_list = (0..triangles.len() as u32)
                    .filter(|&t| turned[t as usize])
                    .collect();
            }
            Some(changed) => {
                let mut cells = Vec::new();
                for &k in changed {
                    let (i, j) = (k / (r + 1), k % (r + 1));
                    // The cells with node (i, j) as a corner (wrapping below 0 is out of range).
                    let (i1, j1) = (i.wrapping_sub(1), j.wrapping_sub(1));
                    for (a, b) in [(i, j), (i1, j), (i, j1), (i1, j1)] {
                        if a < r && b < r && !cell_seen[a * r + b] {
                            cell_seen[a * r + b] = true;
                            cells.push(a * r + b);
                        }
                    }
                }
                let mut recheck = Vec::new();
                for &c in &cells {
                    cell_seen[c] = false;
                    for &v in incidence().in_cell(c) {
                        let v = v as usize;
                        moved[v] = warp.forward(z[v]);
                        for &t in at_vertex().at(v) {
                            let t = t as usize;
                            if !triangle_seen[t] {
                                triangle_seen[t] = true;
                                recheck.push(t);
                            }
                        }
                    }
                }
                for t in recheck {
                    triangle_seen[t] = false;
                    let now = turns(&moved, t);
                    if now && !turned[t] {
                        turned_list.push(t as u32);
                    }
                    turned[t] = now;
                }
                turned_list.retain(|&t| turned[t as usize]);
            }
        }
        if turned_list.is_empty() {
            return Some((warp.indexed(), moved));
        }
        let mut stopped = vec![false; nodes.len()];
        for &t in &turned_list {
            for &v in &triangles[t as usize] {
                let c = incidence().cell[v as usize] as usize;
                let (i, j) = (c / r, c % r);
                for (a, b) in [(i, j), (i + 1, j), (i, j + 1), (i + 1, j + 1)] {
                    stopped[a * (r + 1) + b] = true;
                }
            }
        }
        changed = Some(hold_back(r, &mut own, &stopped));
    }
    None
}

/// Stops the raster nodes `stopped` (their share in `own` to 0) and halves the motion of the
/// ring around them; returns the nodes whose share changed.
fn hold_back(r: usize, own: &mut [f64], stopped: &[bool]) -> Vec<usize> {
    let before = own.to_vec();
    for (k, &s) in stopped.iter().enumerate() {
        if !s {
            continue;
        }
        let (i, j) = ((k / (r + 1)) as isize, (k % (r + 1)) as isize);
        for di in -1..=1 {
            for dj in -1..=1 {
                let (a, b) = (i + di, j + dj);
                if (0..=r as isize).contains(&a) && (0..=r as isize).contains(&b) {
                    let m = a as usize * (r + 1) + b as usize;
                    own[m] = own[m].min(0.5);
                }
            }
        }
    }
    for (k, &s) in stopped.iter().enumerate() {
        if s {
            own[k] = 0.0;
        }
    }
    (0..own.len()).filter(|&k| own[k] != before[k]).collect()
}

/// What equalisation did.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Equalised {
    /// Each round's map of the square, first to last: a latent of the chart goes back through
    /// them, last to first, to the harmonic embedding.
    pub warps: Vec<Warp>,
    /// The share of each round's motion that was taken.
    pub shares: Vec<f64>,
    /// The density's peak over the raster after the last round (the largest cell's over the
    /// mean; 1 is uniform).
    pub peak: f64,
}

/// Flows the latent square so that each triangle's latent area tends to its share of the total
/// `weight`, starting from the latent positions `z` (moved in place through every round's
/// warp). A round whose raster would not make a one-to-one map is taken in part, or not at all;
/// its shares are tried from twice the last round's down, and where none of those makes one,
/// equalisation ends. Rounds stop early once the density's spread is under [`SETTLED`].
pub(crate) fn equalise(
    z: &mut [DVec2],
    triangles: &[[u32; 3]],
    weight: &[f64],
    rounds: usize,
) -> Equalised {
    let r = RASTER;
    let mut out = Equalised::default();
    let at_vertex = std::cell::OnceCell::new();
    let mut rho = density(z, triangles, weight, r);
    let mut last_share = 1.0f64;
    let mut upright = vec![false; triangles.len()];
    for _ in 0..rounds {
        if spread(&rho) < SETTLED {
            break;
        }
        let flow = Flow::new(r, rho);
        let nodes = flow_nodes(&flow);
        // A triangle upright before a round stays upright through it (the hold sees to that):
        // only the others are looked at again.
        for (t, up) in upright.iter_mut().enumerate() {
            if !*up {
                *up = doubled_area(z, &triangles[t]) >= -AREA_TOLERANCE;
            }
        }
        let mesh = RoundMesh {
            z,
            triangles,
            upright: &upright,
            incidence: std::cell::OnceCell::new(),
            at_vertex: &at_vertex,
        };
        // From twice the last round's share: a round rarely takes more than that, and each
        // share that fails costs about as much as the one that holds.
        let found = SHARES
            .iter()
            .filter(|&&a| a <= 2.0 * last_share)
            .find_map(|&a| held_warp(r, &nodes, a, &mesh).map(|w| (a, w)));
        drop(mesh);
        let Some((share, (warp, moved))) = found else {
            // Nothing moved: the peak is this round's density.
            rho = flow.rho;
            break;
        };
        z.copy_from_slice(&moved);
        out.shares.push(share);
        last_share = share;
        out.warps.push(warp);
        rho = density(z, triangles, weight, r);
    }
    out.peak = rho.into_iter().fold(0.0, f64::max);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_flow_keeps_the_border_and_evens_out_a_bump() {
        let r = 32;
        // Twice the mean density in the left half.
        let rho: Vec<f64> = (0..r * r)
            .map(|k| if k / r < r / 2 { 4.0 / 3.0 } else { 2.0 / 3.0 })
            .collect();
        let flow = Flow::new(r, rho);
        let nodes = flow_nodes(&flow);
        // Border nodes stay on their side, corners stay put.
        for (k, p) in nodes.iter().enumerate() {
            let (i, j) = (k / (r + 1), k % (r + 1));
            if i == 0 {
                assert!(p.x.abs() < 1e-12, "{p}");
            }
            if j == r {
                assert!((p.y - 1.0).abs() < 1e-12, "{p}");
            }
        }
        assert!(nodes[0].length() < 1e-12);
        // The dense left half (2/3 of the mass) should spread to about 2/3 of the width.
        let mid = nodes[(r / 2) * (r + 1) + r / 2];
        assert!((mid.x - 2.0 / 3.0).abs() < 0.03, "{mid}");
    }
}
