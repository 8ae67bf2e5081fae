//! The harmonic (Tutte) embedding of the piece's mesh in the latent square: the boundary loop
//! laid along the square's perimeter by arc length between four canonical corners, every
//! interior vertex a weighted mean of its neighbours (one sparse Cholesky solve, faer).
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
use faer::sparse::{SparseColMat, SparseColMatRef, Triplet};
use faer::{Conj, Par, Side};
use glam::DVec2;

use super::mesh::PieceMesh;
use crate::kinematics;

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
    // Degenerate pieces (a thin sliver): quarters of the loop's length from the first corner.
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

/// Cumulative arc length (normalised joint units) along the loop from loop index `start`:
/// `m + 1` values, the last the whole loop's length.
fn arc_lengths(mesh: &PieceMesh, start: usize) -> Vec<f64> {
    let m = mesh.boundary.len();
    let at = |k: usize| kinematics::normalize(mesh.joints[mesh.boundary[(start + k) % m] as usize]);
    let mut out = Vec::with_capacity(m + 1);
    let mut s = 0.0;
    out.push(0.0);
    for k in 0..m {
        s += at(k).distance(at(k + 1));
        out.push(s);
    }
    out
}

/// Latent positions of the boundary loop: each stretch between two corners along one side of
/// the square, by arc length.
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

/// Solves `a x = rhs` in place for the symmetric positive definite `a` given by its lower
/// triangle: a sparse Cholesky factorisation in fill-reducing (AMD) order.
fn cholesky_solve(
    a: SparseColMatRef<'_, usize, f64>,
    rhs: MatMut<'_, f64>,
) -> Result<(), SolveError> {
    let fail = |e: &dyn std::fmt::Debug| SolveError(format!("{e:?}"));
    // The supernodal factorisation, always: on the landing scene's piece (20,567 points) it
    // runs in a third of the instructions of the simplicial one (callgrind: 97 M against
    // 304 M), which faer's flop-ratio heuristic picks for meshes this flat.
    let params = CholeskySymbolicParams {
        supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
        ..Default::default()
    };
    let symbolic =
        factorize_symbolic_cholesky(a.symbolic(), Side::Lower, SymmetricOrdering::Amd, params)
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
            Side::Lower,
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
    let mut count = 0usize;
    for p in &mesh.pixels {
        for &v in &p.corners {
            let v = v as usize;
            if !mesh.on_boundary[v] && unknown[v] == u32::MAX {
                unknown[v] = count as u32;
                count += 1;
            }
        }
    }
    if count > 0 {
        let mut triplets = Vec::with_capacity(mesh.pixels.len() * 16);
        let mut rhs = Mat::<f64>::zeros(count, 2);
        for p in &mesh.pixels {
            for a in 0..4 {
                for b in (a + 1)..4 {
                    let side = b == a + 1 || (a == 0 && b == 3);
                    let w = 0.25 + if side { SIDE_WEIGHT } else { 0.0 };
                    let (u, v) = (p.corners[a] as usize, p.corners[b] as usize);
                    for (x, y) in [(u, v), (v, u)] {
                        let ix = unknown[x];
                        if ix == u32::MAX {
                            continue;
                        }
                        let ix = ix as usize;
                        triplets.push(Triplet::new(ix, ix, w));
                        let iy = unknown[y];
                        if iy == u32::MAX {
                            rhs[(ix, 0)] += w * z[y].x;
                            rhs[(ix, 1)] += w * z[y].y;
                        } else if (iy as usize) < ix {
                            triplets.push(Triplet::new(ix, iy as usize, -w));
                        }
                    }
                }
            }
        }
        let matrix = SparseColMat::<usize, f64>::try_new_from_triplets(count, count, &triplets)
            .map_err(|e| SolveError(format!("{e:?}")))?;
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
