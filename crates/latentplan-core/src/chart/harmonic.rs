//! The harmonic (Tutte) embedding of the piece's mesh in the latent square: the boundary loop
//! laid along the square's perimeter between four canonical corners by arc length, weighted
//! down where the piece is thin ([`WIDTH_REACH`]), every
//! interior vertex a weighted mean of its neighbours (one sparse Cholesky solve, faer, in a
//! nested-dissection order of the pixels' corner lattice).
//!
//! With positive weights and a convex boundary no triangle folds (Tutte 1963, Floater 2003).
//! The weights are those of the pixels' four-triangle fans with each centre eliminated: every
//! pair of a pixel's corners is joined with weight ¼, its sides with a little more.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::prelude::*;
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, SymmetricOrdering, factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMat, SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, Par, Side};
use glam::DVec2;

use super::mesh::PieceMesh;
use crate::cspace::JointGrid;
use crate::kinematics;

/// How far (grid steps) [`width_weights`] looks for the piece's depth: a boundary step where the
/// piece is `2r + 1` or more points wide counts its whole length along the square's perimeter,
/// a finger one point wide `1 / (2r + 1)` of it. A thin finger laid by plain arc length takes a
/// share of the perimeter far above its share of the area; the harmonic map then makes it a
/// wedge of long slivers whose staircase sides zig-zag by more than a latent cell's joint width
/// (cells turned over), or, where both its sides lie on one side of the square, a sliver of no
/// area at all. Chosen on the wild scenes of seed 7, with [`super::margin`]'s loop smoothing:
/// folded cells 0.0010 with a one-point finger's steps weighted 0.1 and the rest 1, 0.0008 at
/// r = 5, 0.0007 at 8, 0.0006 at 12 (0.0007 at 8 with the code as it is, the joint limits no
/// outside and the smoothing's end checks strict), against 0.0041 by plain arc length without
/// smoothing; latent A* valid without repair 99.87 % at 8, as before.
const WIDTH_REACH: usize = 8;

/// Extra weight of a pixel's sides over its diagonals, so that the fan's corner–corner edges
/// keep a positive weight (the cotangent weights of the fan give them none).
const SIDE_WEIGHT: f64 = 0.05;

/// Why the embedding failed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct SolveError(pub String);

/// The latent corners: the loop indices of the vertices sent to (0, 0), (1, 0), (1, 1) and
/// (0, 1), in loop order.
pub(crate) fn corners(mesh: &PieceMesh) -> [usize; 4] {
    let n: Vec<DVec2> = mesh
        .boundary
        .iter()
        .map(|&v| kinematics::normalize(mesh.joints[v as usize]))
        .collect();
    let best = |score: &dyn Fn(DVec2) -> f64| {
        (0..n.len())
            .max_by(|&a, &b| score(n[a]).total_cmp(&score(n[b])).then(b.cmp(&a)))
            .unwrap_or(0)
    };
    // Nearest to each corner of the joint box, in the box's own proportions.
    let found = [
        best(&|p| -(p.x + p.y)),
        best(&|p| p.x - p.y),
        best(&|p| p.x + p.y),
        best(&|p| p.y - p.x),
    ];
    let m = n.len();
    let offset = |k: usize| (found[k] + m - found[0]) % m;
    if m >= 4 && offset(1) > 0 && offset(1) < offset(2) && offset(2) < offset(3) {
        return found;
    }
    // Degenerate pieces (a thin sliver): quarters of the loop's weighted length from the first
    // corner.
    let length = arc_lengths(mesh, found[0]);
    let total = *length.last().unwrap_or(&0.0);
    let mut out = [found[0]; 4];
    for (q, slot) in out.iter_mut().enumerate().skip(1) {
        let want = total * q as f64 / 4.0;
        let k = length
            .partition_point(|&s| s < want)
            .clamp(q, m.saturating_sub(4 - q));
        *slot = (found[0] + k) % m;
    }
    out
}

/// Cumulative arc length (normalised joint units) along the loop from loop index `start`,
/// each step weighted by the piece's local width at its ends ([`width_weights`]): `m + 1`
/// values, the last the whole loop's weighted length.
fn arc_lengths(mesh: &PieceMesh, start: usize) -> Vec<f64> {
    let m = mesh.boundary.len();
    let vertex = |k: usize| mesh.boundary[(start + k) % m] as usize;
    let at = |k: usize| kinematics::normalize(mesh.joints[vertex(k)]);
    let width = width_weights(mesh, WIDTH_REACH);
    let mut out = Vec::with_capacity(m + 1);
    let mut s = 0.0;
    out.push(0.0);
    for k in 0..m {
        let w = 0.5 * (width[vertex(k)] + width[vertex(k + 1)]);
        s += w * at(k).distance(at(k + 1));
        out.push(s);
    }
    out
}

/// Per vertex, the piece's local width around it as a share of `2r + 1` grid steps (at most 1):
/// `2·depth − 1` for the deepest point within `r` steps of the vertex's pixel (4-connected,
/// inside the piece), where a point next to a grid point outside the piece has depth 1 and
/// each step inward adds one (a joint limit is not an outside: a piece without an outside
/// point, the empty scene's, is wide everywhere). A vertex takes the widest of its pixels;
/// only the boundary's are read.
pub(crate) fn width_weights(mesh: &PieceMesh, r: usize) -> Vec<f64> {
    let grid = JointGrid::EVALUATION;
    let inside = super::trim::membership(&mesh.points);
    let neighbours = |k: usize| grid.neighbours4(k).into_iter().flatten();
    let mut depth = vec![0u32; grid.len()];
    let mut frontier = Vec::new();
    for &k in &mesh.points {
        // A joint limit is no outside here (the grid has no neighbour past it): the box's
        // corners keep their share (on the empty scene the chart stays the identity).
        if neighbours(k).any(|l| !inside[l]) {
            depth[k] = 1;
            frontier.push(k);
        }
    }
    let mut d = 1;
    while !frontier.is_empty() {
        d += 1;
        let mut next = Vec::new();
        for &k in &frontier {
            for l in neighbours(k) {
                if inside[l] && depth[l] == 0 {
                    depth[l] = d;
                    next.push(l);
                }
            }
        }
        frontier = next;
    }
    let mut reach = depth.clone();
    for _ in 0..r {
        let before = reach.clone();
        for &k in &mesh.points {
            let best = neighbours(k)
                .filter(|&l| inside[l])
                .map(|l| before[l])
                .max()
                .unwrap_or(0);
            reach[k] = reach[k].max(best);
        }
    }
    let full = (2 * r + 1) as f64;
    let mut w = vec![0.0f64; mesh.len()];
    for p in &mesh.pixels {
        let width = match reach[p.point] {
            0 => 1.0, // no outside within the piece at all
            d => (2.0 * f64::from(d) - 1.0) / full,
        };
        for &c in &p.corners {
            w[c as usize] = w[c as usize].max(width.min(1.0));
        }
    }
    w
}

/// Latent positions of the boundary loop: each stretch between two corners along one side of
/// the square, by weighted arc length ([`arc_lengths`]).
pub(crate) fn boundary_latents(mesh: &PieceMesh, corners: [usize; 4]) -> Vec<DVec2> {
    let m = mesh.boundary.len();
    let square = [
        DVec2::new(0.0, 0.0),
        DVec2::new(1.0, 0.0),
        DVec2::new(1.0, 1.0),
        DVec2::new(0.0, 1.0),
    ];
    let length = arc_lengths(mesh, corners[0]);
    let mut z = vec![DVec2::ZERO; m];
    for side in 0..4 {
        let from = (corners[side] + m - corners[0]) % m;
        let to = if side == 3 {
            m
        } else {
            (corners[side + 1] + m - corners[0]) % m
        };
        let (s0, s1) = (length[from], length[to]);
        for k in from..to {
            let f = if s1 > s0 {
                (length[k] - s0) / (s1 - s0)
            } else {
                (k - from) as f64 / (to - from) as f64
            };
            z[(corners[0] + k) % m] = square[side].lerp(square[(side + 1) % 4], f);
        }
    }
    z
}

/// The entries of a column of the upper triangle: one slot per lattice step from the column's
/// corner to the row's, `(di + 1) · 3 + (dj + 1)`, the diagonal in the middle one. A corner's
/// neighbour one step away is one vertex (two pixels meeting across that step share an edge),
/// so no slot is asked for by two rows.
const COLUMN_ENTRIES: usize = 9;

/// The slot of the diagonal.
const DIAGONAL: usize = 4;

/// A slot that no row has taken.
const FREE_SLOT: u32 = u32::MAX;

/// The upper triangle of the embedding's matrix, column by column, summed as it is built in
/// slots by lattice step. faer's triplet constructor sorts every entry instead, which took
/// 12–18 ms of a fold-0 scene's solve; looking each entry up among the column's took 3–4 ms.
struct UpperColumns {
    rows: Vec<[u32; COLUMN_ENTRIES]>,
    values: Vec<[f64; COLUMN_ENTRIES]>,
}

impl UpperColumns {
    fn new(n: usize) -> UpperColumns {
        UpperColumns {
            rows: vec![[FREE_SLOT; COLUMN_ENTRIES]; n],
            values: vec![[0.0; COLUMN_ENTRIES]; n],
        }
    }

    /// Adds `w` at (`row`, `col`), `row ≤ col`, in `slot` (see [`COLUMN_ENTRIES`]).
    fn add(&mut self, row: usize, col: usize, slot: usize, w: f64) -> Result<(), SolveError> {
        let taken = &mut self.rows[col][slot];
        if *taken == FREE_SLOT {
            *taken = row as u32;
        } else if *taken as usize != row {
            return Err(SolveError(format!(
                "column {col} has two rows one lattice step apart in the same direction"
            )));
        }
        self.values[col][slot] += w;
        Ok(())
    }

    /// The matrix, its rows sorted in each column.
    fn into_matrix(self) -> SparseColMat<usize, f64> {
        let n = self.rows.len();
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::with_capacity(n * 5);
        let mut values = Vec::with_capacity(n * 5);
        col_ptr.push(0);
        for (rows, vals) in self.rows.iter().zip(&self.values) {
            let mut entries: [(u32, f64); COLUMN_ENTRIES] = [(FREE_SLOT, 0.0); COLUMN_ENTRIES];
            let mut len = 0;
            for (&r, &v) in rows.iter().zip(vals) {
                if r != FREE_SLOT {
                    entries[len] = (r, v);
                    len += 1;
                }
            }
            entries[..len].sort_unstable_by_key(|e| e.0);
            for &(r, v) in &entries[..len] {
                row_idx.push(r as usize);
                values.push(v);
            }
            col_ptr.push(row_idx.len());
        }
        let symbolic = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        SparseColMat::new(symbolic, values)
    }
}

/// The slot of the step from corner `a` of a pixel to its corner `b` (bottom-left,
/// bottom-right, top-right, top-left; see [`COLUMN_ENTRIES`]).
const fn step_slot(a: usize, b: usize) -> usize {
    let (p, q) = (CORNER_AT[a], CORNER_AT[b]);
    ((q[0] - p[0] + 1) * 3 + (q[1] - p[1] + 1)) as usize
}

/// A pixel's corners (bottom-left, bottom-right, top-right, top-left, the order of the mesh's
/// pixel corners) as steps from its bottom-left one on the corner lattice.
const CORNER_AT: [[i32; 2]; 4] = [[0, 0], [1, 0], [1, 1], [0, 1]];

/// Unknowns per part below which [`dissection_order`] stops splitting.
const DISSECTION_LEAF: usize = 12;

/// A nested-dissection order of unknowns by their places on the pixels' corner lattice: split
/// the set across its longer side along one lattice line, order each half the same way, then
/// the line. The pixels join only corners at most one lattice step apart, so the line separates
/// the halves. On fold 0's first 12 test scenes the factorisation took two thirds of its time
/// in AMD's order (`bench chart`). Returns, for each position of the order, the unknown placed
/// there.
fn dissection_order(place: &[[i32; 2]]) -> Vec<usize> {
    fn dissect(items: &mut [usize], place: &[[i32; 2]], out: &mut Vec<usize>) {
        if items.len() <= DISSECTION_LEAF {
            out.extend_from_slice(items);
            return;
        }
        let (mut lo, mut hi) = ([i32::MAX; 2], [i32::MIN; 2]);
        for &v in items.iter() {
            for d in 0..2 {
                lo[d] = lo[d].min(place[v][d]);
                hi[d] = hi[d].max(place[v][d]);
            }
        }
        let axis = usize::from(hi[1] - lo[1] > hi[0] - lo[0]);
        if hi[axis] == lo[axis] {
            out.extend_from_slice(items);
            return;
        }
        let middle = items.len() / 2;
        items.select_nth_unstable_by_key(middle, |&v| place[v][axis]);
        let line = place[items[middle]][axis];
        // Below the line, on it, above it (a three-way partition in place).
        let (mut lt, mut i, mut gt) = (0, 0, items.len());
        while i < gt {
            match place[items[i]][axis].cmp(&line) {
                std::cmp::Ordering::Less => {
                    items.swap(lt, i);
                    lt += 1;
                    i += 1;
                }
                std::cmp::Ordering::Greater => {
                    gt -= 1;
                    items.swap(i, gt);
                }
                std::cmp::Ordering::Equal => i += 1,
            }
        }
        let (below, rest) = items.split_at_mut(lt);
        let (on, above) = rest.split_at_mut(gt - lt);
        dissect(below, place, out);
        dissect(above, place, out);
        out.extend_from_slice(on);
    }
    let mut items: Vec<usize> = (0..place.len()).collect();
    let mut out = Vec::with_capacity(place.len());
    dissect(&mut items, place, &mut out);
    out
}

/// Solves `a x = rhs` in place for the symmetric positive definite `a` given by its upper
/// triangle, its unknowns already numbered in a fill-reducing order ([`dissection_order`]): a
/// sparse Cholesky factorisation in that order, so faer permutes neither the matrix nor the
/// right-hand sides (its supernodal factorisation still copies the matrix once, into the lower
/// triangle it works on). With `SymmetricOrdering::Identity` faer reads the upper triangle
/// whatever side it is told, so the matrix must be the upper one.
fn cholesky_solve(
    a: SparseColMatRef<'_, usize, f64>,
    rhs: MatMut<'_, f64>,
) -> Result<(), SolveError> {
    let fail = |e: &dyn std::fmt::Debug| SolveError(format!("{e:?}"));
    // The supernodal factorisation, always: on the landing scene's piece (20,567 points, AMD
    // order) it ran in a third of the instructions of the simplicial one (callgrind: 97 M
    // against 304 M), which faer's flop-ratio heuristic picks for meshes this flat; in the
    // dissection order the simplicial one still takes 1.6–1.9 times as long (fold 0's first 30
    // test scenes, `bench chart`).
    let params = CholeskySymbolicParams {
        supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
        ..Default::default()
    };
    let symbolic = factorize_symbolic_cholesky(
        a.symbolic(),
        Side::Upper,
        SymmetricOrdering::Identity,
        params,
    )
    .map_err(|e| fail(&e))?;
    let par = Par::Seq;
    let mut buffer = MemBuffer::try_new(StackReq::any_of(&[
        symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()),
        symbolic.solve_in_place_scratch::<f64>(rhs.ncols(), par),
    ]))
    .map_err(|e| fail(&e))?;
    let stack = MemStack::new(&mut buffer);
    let mut values = vec![0.0; symbolic.len_val()];
    let llt = symbolic
        .factorize_numeric_llt(
            &mut values,
            a,
            Side::Upper,
            Default::default(),
            par,
            stack,
            Default::default(),
        )
        .map_err(|e| fail(&e))?;
    llt.solve_in_place_with_conj(Conj::No, rhs, par, stack);
    Ok(())
}

/// The latent position of every vertex: the boundary as given, the interior harmonic.
pub(crate) fn embed(mesh: &PieceMesh, boundary_z: &[DVec2]) -> Result<Vec<DVec2>, SolveError> {
    let n = mesh.len();
    let mut z = vec![DVec2::ZERO; n];
    for (k, &v) in mesh.boundary.iter().enumerate() {
        z[v as usize] = boundary_z[k];
    }
    // Unknowns: the corners off the boundary (the centres are eliminated).
    let mut unknown = vec![u32::MAX; n];
    let mut place = Vec::new();
    let n2 = crate::cspace::JointGrid::EVALUATION.n2;
    for p in &mesh.pixels {
        let (i, j) = ((p.point / n2) as i32, (p.point % n2) as i32);
        let corners = CORNER_AT.map(|[di, dj]| [i + di, j + dj]);
        for (&v, at) in p.corners.iter().zip(corners) {
            let v = v as usize;
            if !mesh.on_boundary[v] && unknown[v] == u32::MAX {
                unknown[v] = place.len() as u32;
                place.push(at);
            }
        }
    }
    let count = place.len();
    // Number the unknowns in the dissection order from here on.
    let mut position = vec![0u32; count];
    for (k, u) in dissection_order(&place).into_iter().enumerate() {
        position[u] = k as u32;
    }
    for u in unknown.iter_mut().filter(|u| **u != u32::MAX) {
        *u = position[*u as usize];
    }
    if count > 0 {
        let mut columns = UpperColumns::new(count);
        let mut rhs = Mat::<f64>::zeros(count, 2);
        for p in &mesh.pixels {
            for a in 0..4 {
                for b in (a + 1)..4 {
                    let side = b == a + 1 || (a == 0 && b == 3);
                    let w = 0.25 + if side { SIDE_WEIGHT } else { 0.0 };
                    let (u, v) = (p.corners[a] as usize, p.corners[b] as usize);
                    for (x, y, slot) in [(u, v, step_slot(a, b)), (v, u, step_slot(b, a))] {
                        let ix = unknown[x];
                        if ix == u32::MAX {
                            continue;
                        }
                        let ix = ix as usize;
                        columns.add(ix, ix, DIAGONAL, w)?;
                        let iy = unknown[y];
                        if iy == u32::MAX {
                            rhs[(ix, 0)] += w * z[y].x;
                            rhs[(ix, 1)] += w * z[y].y;
                        } else if (iy as usize) < ix {
                            // The upper triangle: row iy of column ix.
                            columns.add(iy as usize, ix, slot, -w)?;
                        }
                    }
                }
            }
        }
        let matrix = columns.into_matrix();
        cholesky_solve(matrix.as_ref(), rhs.as_mut())?;
        for v in 0..n {
            if unknown[v] != u32::MAX {
                let k = unknown[v] as usize;
                z[v] = DVec2::new(rhs[(k, 0)], rhs[(k, 1)]);
            }
        }
    }
    for p in &mesh.pixels {
        z[p.centre as usize] = p.corners.iter().map(|&v| z[v as usize]).sum::<DVec2>() / 4.0;
    }
    Ok(z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_steps_between_a_pixels_corners_take_every_slot_but_the_diagonals() {
        let mut seen = std::collections::BTreeSet::new();
        for a in 0..4 {
            for b in (0..4).filter(|&b| b != a) {
                let slot = step_slot(a, b);
                // The step back is the mirrored one.
                assert_eq!(step_slot(b, a), COLUMN_ENTRIES - 1 - slot);
                seen.insert(slot);
            }
        }
        let all_but_diagonal: std::collections::BTreeSet<usize> =
            (0..COLUMN_ENTRIES).filter(|&s| s != DIAGONAL).collect();
        assert_eq!(seen, all_but_diagonal);
    }

    #[test]
    fn a_slot_takes_one_row_and_sums_what_it_is_given() {
        let mut columns = UpperColumns::new(3);
        columns.add(2, 2, DIAGONAL, 1.0).expect("free slot");
        columns.add(1, 2, 0, -0.25).expect("free slot");
        columns.add(1, 2, 0, -0.25).expect("the same row");
        assert!(
            columns.add(0, 2, 0, -0.25).is_err(),
            "another row in a taken slot"
        );
        columns.add(0, 2, 1, -0.3).expect("free slot");
        // Rows come out sorted, whatever their slots.
        let m = columns.into_matrix();
        let col = m.as_ref().col_range(2);
        assert_eq!(m.as_ref().symbolic().row_idx()[col.clone()], [0, 1, 2]);
        assert_eq!(m.as_ref().val()[col], [-0.3, -0.5, 1.0]);
    }

    #[test]
    fn a_finger_one_point_wide_lays_a_share_of_its_length_along_the_square() {
        // A block of 30 × 30 points and a finger one point wide and 40 long leaving its side.
        let grid = JointGrid::EVALUATION;
        let mut points: Vec<usize> = (50..80)
            .flat_map(|i| (20..50).map(move |j| i * grid.n2 + j))
            .collect();
        points.extend((80..120).map(|i| i * grid.n2 + 35));
        let mesh = PieceMesh::new(&points).expect("one piece");
        let width = width_weights(&mesh, WIDTH_REACH);
        let full = (2 * WIDTH_REACH + 1) as f64;
        // θ1 = i − 90, θ2 = j + 5: the finger more than 8 steps from the block, the middle of
        // the block's far side (more than 8 steps from its corners).
        let finger = |q: DVec2| q.x > 0.0;
        let side = |q: DVec2| q.x < -40.0 && (33.0..47.0).contains(&q.y);
        let (mut on_finger, mut on_side) = (0, 0);
        for &v in &mesh.boundary {
            let q = mesh.joints[v as usize];
            if finger(q) {
                assert!((width[v as usize] - 1.0 / full).abs() < 1e-12, "{q}");
                on_finger += 1;
            } else if side(q) {
                assert_eq!(width[v as usize], 1.0, "{q}");
                on_side += 1;
            }
        }
        assert!(on_finger > 50 && on_side > 10, "{on_finger} {on_side}");
        // The loop's weighted length: the finger's steps count 1/17 of theirs.
        let length = arc_lengths(&mesh, 0);
        let m = mesh.boundary.len();
        let (mut weighted, mut plain) = (0.0, 0.0);
        for k in 0..m {
            let (a, b) = (
                mesh.boundary[k] as usize,
                mesh.boundary[(k + 1) % m] as usize,
            );
            if finger(mesh.joints[a]) && finger(mesh.joints[b]) {
                weighted += length[k + 1] - length[k];
                let (na, nb) = (
                    kinematics::normalize(mesh.joints[a]),
                    kinematics::normalize(mesh.joints[b]),
                );
                plain += na.distance(nb);
            }
        }
        assert!(
            (weighted - plain / full).abs() < 1e-12,
            "{weighted} {plain}"
        );
        // A finger three points wide rates 3/17.
        let mut points: Vec<usize> = (50..80)
            .flat_map(|i| (20..50).map(move |j| i * grid.n2 + j))
            .collect();
        points.extend((80..120).flat_map(|i| (34..37).map(move |j| i * grid.n2 + j)));
        let wide = PieceMesh::new(&points).expect("one piece");
        let width = width_weights(&wide, WIDTH_REACH);
        let on_finger: Vec<u32> = wide
            .boundary
            .iter()
            .copied()
            .filter(|&v| finger(wide.joints[v as usize]))
            .collect();
        assert!(on_finger.len() > 50);
        for v in on_finger {
            assert!((width[v as usize] - 3.0 / full).abs() < 1e-12);
        }
        // The empty scene's box has no outside: every vertex counts in full.
        let all: Vec<usize> = (0..grid.len()).collect();
        let box_mesh = PieceMesh::new(&all).expect("one piece");
        let w = width_weights(&box_mesh, WIDTH_REACH);
        assert!(box_mesh.boundary.iter().all(|&v| w[v as usize] == 1.0));
    }

    #[test]
    fn the_dissection_order_is_a_permutation_that_puts_a_separating_line_last() {
        // A 40 × 30 block of the corner lattice.
        let place: Vec<[i32; 2]> = (0..40).flat_map(|i| (0..30).map(move |j| [i, j])).collect();
        let order = dissection_order(&place);
        let mut sorted = order.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..place.len()).collect::<Vec<_>>());
        // The first split runs across the longer side (θ1): the last 30 unknowns are one
        // lattice line, and every unknown before them lies on one side of it or the other,
        // the two sides one after the other.
        let line = place[order[order.len() - 1]][0];
        let tail = &order[order.len() - 30..];
        assert!(tail.iter().all(|&v| place[v][0] == line));
        let sides: Vec<bool> = order[..order.len() - 30]
            .iter()
            .map(|&v| place[v][0] < line)
            .collect();
        let switches = sides.windows(2).filter(|w| w[0] != w[1]).count();
        assert_eq!(switches, 1, "one side, then the other");
    }
}
