//! The latent square's grid bent through the map into joint space (after GAN Lab's manifold
//! view): each cell with the area of its image (the Jacobian's determinant on the cell), and
//! flagged where it folds over (its image turned the other way round from most cells) or lands
//! in collision. The views draw it ([`crate::views::manifold`]).

use glam::DVec2;
use latentplan_core::collision::CollisionChecker;
use latentplan_core::kinematics::Joints;
use latentplan_core::latent::LatentMap;

/// Grid lines per side (cells per side).
pub const CELLS: usize = 24;
/// Points per grid line, so that bends show.
const SAMPLES: usize = 4 * CELLS;

/// A cell of the bent grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    /// Its corners' images, counter-clockwise in the latent square.
    pub corners: [Joints; 4],
    /// Signed area of its image (deg²), positive when the map keeps the orientation most
    /// cells have.
    pub area: f64,
    /// Its image turned over relative to most cells.
    pub folded: bool,
    /// Its centre's image collides.
    pub collides: bool,
}

/// The bent grid of one map.
#[derive(Debug, Clone, Default)]
pub struct Manifold {
    /// The map revision it was made for.
    key: Option<(u64, u64)>,
    /// The images of the grid lines: `CELLS + 1` of constant z1, then `CELLS + 1` of constant z2.
    pub lines: Vec<Vec<Joints>>,
    /// The cells, row by row of z2.
    pub cells: Vec<Cell>,
    /// Mean absolute cell area (deg²).
    pub mean_area: f64,
}

impl super::Pipeline {
    /// The mesh of the map shown, remade when the map or the C-space changed since it was made
    /// (while the mesh is shown).
    pub fn update_manifold(&mut self) {
        let mut manifold = self.manifold.take().unwrap_or_default();
        manifold.update(self.map(), self.checker(), (self.map_rev, self.cspace_rev));
        self.manifold = Some(manifold);
    }
}

impl Manifold {
    /// The bent grid of `map` on the scene of `checker`.
    pub fn of(map: &dyn LatentMap, checker: &CollisionChecker) -> Manifold {
        let n = CELLS;
        let at = |i: usize, k: usize| i as f64 / k as f64;
        let mut z = Vec::with_capacity(2 * (n + 1) * (SAMPLES + 1));
        for i in 0..=n {
            z.extend((0..=SAMPLES).map(|s| DVec2::new(at(i, n), at(s, SAMPLES))));
        }
        for j in 0..=n {
            z.extend((0..=SAMPLES).map(|s| DVec2::new(at(s, SAMPLES), at(j, n))));
        }
        let nodes: Vec<DVec2> = (0..=n)
            .flat_map(|j| (0..=n).map(move |i| DVec2::new(at(i, n), at(j, n))))
            .collect();
        let centres: Vec<DVec2> = (0..n)
            .flat_map(|j| {
                (0..n).map(move |i| {
                    DVec2::new((i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64)
                })
            })
            .collect();
        let all: Vec<DVec2> = z.iter().chain(&nodes).chain(&centres).copied().collect();
        let q = map.map(&all);
        let (lines_q, rest) = q.split_at(z.len());
        let (node_q, centre_q) = rest.split_at(nodes.len());
        let lines = lines_q
            .chunks(SAMPLES + 1)
            .map(<[Joints]>::to_vec)
            .collect();
        let node = |i: usize, j: usize| node_q[j * (n + 1) + i];
        let mut cells: Vec<Cell> = (0..n)
            .flat_map(|j| (0..n).map(move |i| (i, j)))
            .map(|(i, j)| {
                let corners = [
                    node(i, j),
                    node(i + 1, j),
                    node(i + 1, j + 1),
                    node(i, j + 1),
                ];
                Cell {
                    corners,
                    area: signed_area(&corners),
                    folded: false,
                    collides: !centre_q[j * n + i].is_finite()
                        || checker.collides(centre_q[j * n + i]),
                }
            })
            .collect();
        // Orientation of most of the area: a map may mirror the square as a whole.
        let sign = cells.iter().map(|c| c.area).sum::<f64>().signum();
        let sign = if sign == 0.0 { 1.0 } else { sign };
        for c in &mut cells {
            c.area *= sign;
            c.folded = c.area < 0.0;
        }
        let mean_area = cells.iter().map(|c| c.area.abs()).sum::<f64>() / cells.len() as f64;
        Manifold {
            key: None,
            lines,
            cells,
            mean_area,
        }
    }

    /// Recomputes for the current map when it changed (`map_rev`, `cspace_rev`).
    pub fn update(&mut self, map: &dyn LatentMap, checker: &CollisionChecker, key: (u64, u64)) {
        if self.key != Some(key) {
            *self = Manifold::of(map, checker);
            self.key = Some(key);
        }
    }

    /// The cell whose image contains `p` (in the canvas's world coordinates, `to_world` as in
    /// [`Manifold::paint`]); where images overlap (a fold), the first.
    pub fn cell_at(&self, p: DVec2, to_world: impl Fn(Joints) -> DVec2) -> Option<usize> {
        self.cells.iter().position(|cell| {
            let q: Vec<DVec2> = cell.corners.iter().map(|c| to_world(*c)).collect();
            // Crossing number: a ray to +x crosses the quad's edges an odd number of times.
            let mut inside = false;
            for k in 0..4 {
                let (a, b) = (q[k], q[(k + 1) % 4]);
                if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x)
                {
                    inside = !inside;
                }
            }
            inside
        })
    }

    /// The cell of latent `z` (cells row by row of z2).
    pub fn cell_of_latent(z: DVec2) -> usize {
        let at = |x: f64| ((x.clamp(0.0, 1.0) * CELLS as f64) as usize).min(CELLS - 1);
        at(z.y) * CELLS + at(z.x)
    }

    /// The latent square of cell `i`: its lower and upper corners.
    pub fn latent_box(i: usize) -> (DVec2, DVec2) {
        let (col, row) = (i % CELLS, i / CELLS);
        let s = 1.0 / CELLS as f64;
        (
            DVec2::new(col as f64 * s, row as f64 * s),
            DVec2::new((col + 1) as f64 * s, (row + 1) as f64 * s),
        )
    }

    /// Cells that fold over.
    pub fn folded(&self) -> usize {
        self.cells.iter().filter(|c| c.folded).count()
    }
}

/// Shoelace area of a quadrilateral.
fn signed_area(q: &[Joints; 4]) -> f64 {
    (0..4)
        .map(|k| {
            let (a, b) = (q[k], q[(k + 1) % 4]);
            a.x * b.y - b.x * a.y
        })
        .sum::<f64>()
        / 2.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use latentplan_core::kinematics;
    use latentplan_core::latent::IdentityMap;
    use latentplan_core::mask::Mask;

    /// θ = z with the upper half of z2 mirrored back: the grid folds along z2 = 0.5.
    struct Folding;
    impl LatentMap for Folding {
        fn map(&self, z: &[DVec2]) -> Vec<Joints> {
            let fold = |z: DVec2| DVec2::new(z.x, if z.y > 0.5 { 1.0 - z.y } else { z.y });
            IdentityMap.map(&z.iter().map(|p| fold(*p)).collect::<Vec<_>>())
        }
    }

    #[test]
    fn the_identity_bends_nothing_and_a_fold_is_flagged() {
        let checker = CollisionChecker::new(&Mask::EMPTY);
        let m = Manifold::of(&IdentityMap, &checker);
        assert_eq!(m.lines.len(), 2 * (CELLS + 1));
        assert_eq!(m.cells.len(), CELLS * CELLS);
        assert_eq!(m.folded(), 0);
        assert!(m.cells.iter().all(|c| !c.collides));
        // Every cell of the identity has the same area: 180° × 145° over 24².
        let want = 180.0 * 145.0 / (CELLS * CELLS) as f64;
        assert!(
            m.cells.iter().all(|c| (c.area - want).abs() < 1e-6),
            "{}",
            m.cells[0].area
        );
        // The cell under a point, in joint space and from a latent, agree for the identity.
        let z = DVec2::new(0.3, 0.7);
        let i = Manifold::cell_of_latent(z);
        assert_eq!(m.cell_at(kinematics::denormalize(z), |q| q), Some(i));
        let (lo, hi) = Manifold::latent_box(i);
        assert!(z.cmpge(lo).all() && z.cmple(hi).all());
        assert_eq!(m.cell_at(DVec2::new(500.0, 0.0), |q| q), None);
        let f = Manifold::of(&Folding, &checker);
        assert_eq!(
            f.folded(),
            CELLS * CELLS / 2,
            "the mirrored half folds over"
        );
    }
}
