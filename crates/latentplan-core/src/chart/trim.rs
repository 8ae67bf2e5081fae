//! Leaving out of the mesh the piece's points that an obstacle almost touches: a C-space
//! obstacle's tip can reach up to half a degree past the last free grid points, and a thin
//! ridge of one can pass between two of them, where the pixels around those points would
//! carry latents and latent edges into it. A point next to the piece's outside (or on a joint
//! limit, where the piece's boundary runs along the limit) whose link 2 has an exact
//! workspace clearance below [`TRIM`] is dropped, then points closer than [`RIDGE`] are
//! peeled from the new rim inward (a ridge thinner than the grid).
//!
//! Link 1's clearance is not read, except where link 1 touches an obstacle: its C-space
//! obstacles are whole bands of θ1, the boundary of each a straight line θ1 = const, with no
//! tip and no ridge (an occupied cell within link 1's reach spans several degrees of θ1), and
//! the margin's pull keeps the loop on the free side of the line. Trimming by both links' clearance
//! dropped the whole column of points beside each such band: on the wild scenes of seed 7,
//! coverage 0.845, against 0.884 reading link 2 only, at the same valid share of latent A*'s
//! paths (99.87 %) and no loop segment colliding. Where that cuts the piece
//! apart, each part cut off is joined back to the largest by a shortest chain of the dropped
//! points (a neck and the pocket behind it stay in the chart, so a start or goal there can be
//! inverted exactly).

use crate::collision::CollisionChecker;
use crate::cspace::{CSpace, JointGrid};

/// Link 2's workspace clearance below which a point next to the piece's outside (or on a joint
/// limit) is left out (one degree of the elbow moves the tip 0.017; the figures below were
/// taken with both links' clearance read). Chosen on the wild scenes of seed 7:
/// the planner graph's colliding edges there fell from 1,707 (no trim) to 826 (0.012) and 713
/// (0.02), and the landing scene's first path turned valid; with the limits trimmed too, latent
/// A* found valid paths without repair for 98.1 % of the pairs at 0.02, 98.9 % at 0.03 and
/// 0.04 (worst scene 72 %, 90 %, 90 %), at the same coverage.
pub const TRIM: f64 = 0.03;

/// Workspace clearance below which a point is peeled from the rim inward, ring by ring, after
/// the first trim: a ridge of an obstacle thinner than the grid passes that close to it, where
/// the grid sees no obstacle point (`examples/clutter-wild.scene.json`: a ridge ran on from the
/// rim past free points 0.001 and 0.003 clear, and one latent node of the chart landed on it).
/// On seed 7's wild scenes peeling at 0.01 took latent A*'s valid pairs without repair from
/// 98.9 % to 99.1 % and left no boundary segment colliding (3 before), at 2.3 points of
/// coverage (0.867 to 0.844); at 0.005 it kept the coverage (0.861) but not the ridge.
pub const RIDGE: f64 = 0.01;

/// Link 1's clearance below which a point counts as touched by link 1 and is trimmed like one
/// that link 2 nearly touches. Link 1 lying along an occupied cell's edge (θ1 = −90° beside
/// a cell under the base, on seed 7's wild 15-clutter) has clearance 0 while the grid counts
/// the point free, and every loop segment along that limit collided (148) until such points
/// were trimmed.
const LINK1_TOUCH: f64 = 0.002;

/// The most rings peeled for [`RIDGE`].
const RIDGE_ROUNDS: usize = 3;

/// What trimming did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Trimmed {
    /// Points dropped (nearly touched, and not put back to join a part cut off).
    pub dropped: usize,
    /// The level of [`LEVELS`] kept; [`UNDONE`] where each would have left nothing and the
    /// piece is kept whole.
    pub level: usize,
}

/// Which points of the 1° evaluation grid are among `points`.
pub(super) fn membership(points: &[usize]) -> Vec<bool> {
    let mut inside = vec![false; JointGrid::EVALUATION.len()];
    for &k in points {
        inside[k] = true;
    }
    inside
}

/// Whether grid point `k` has an 8-neighbour (inside the grid) that is not `inside`.
pub(super) fn next_to_outside(inside: &[bool], k: usize) -> bool {
    let grid = JointGrid::EVALUATION;
    let (i, j) = ((k / grid.n2) as isize, (k % grid.n2) as isize);
    (-1..=1).any(|di| {
        (-1..=1).any(|dj| {
            let (a, b) = (i + di, j + dj);
            (0..grid.n1 as isize).contains(&a)
                && (0..grid.n2 as isize).contains(&b)
                && !inside[(a * grid.n2 as isize + b) as usize]
        })
    })
}

/// Whether grid point `k` lies on a joint limit (the grid's border): the piece's boundary runs
/// along the limit there, and an obstacle that nearly touches link 1 at the limit would lie
/// between the border's points.
fn on_limit(k: usize) -> bool {
    let grid = JointGrid::EVALUATION;
    let (i, j) = (k / grid.n2, k % grid.n2);
    i == 0 || j == 0 || i + 1 == grid.n1 || j + 1 == grid.n2
}

/// The trims tried in turn, each `(rim clearance, ridge clearance)`: where one would leave
/// nothing of the piece (a piece that is all rim), the next, weaker one.
const LEVELS: [(f64, f64); 4] = [(TRIM, RIDGE), (TRIM, 0.0), (0.02, 0.0), (0.012, 0.0)];

/// The trim level that says every trim was undone (the piece kept whole).
pub(crate) const UNDONE: usize = LEVELS.len();

/// The piece's `points` (sorted grid indices) less those an obstacle nearly touches: the
/// strongest of [`LEVELS`] that leaves any of the piece, or the piece whole where none does.
pub(crate) fn trim(points: &[usize], checker: &CollisionChecker) -> (Vec<usize>, Trimmed) {
    let inside = membership(points);
    for (level, &(rim, ridge)) in LEVELS.iter().enumerate() {
        if let Some((part, dropped)) = trim_at(points, &inside, checker, rim, ridge) {
            return (part, Trimmed { dropped, level });
        }
    }
    (
        points.to_vec(),
        Trimmed {
            dropped: 0,
            level: UNDONE,
        },
    )
}

/// One trim: the rim's points closer than `rim` to an obstacle, then points closer than `ridge`
/// peeled from the new rim inward; what is left, its parts joined ([`reconnect`]), and how many
/// points were left out, or `None` where nothing is left (a piece that is all rim).
fn trim_at(
    points: &[usize],
    inside: &[bool],
    checker: &CollisionChecker,
    rim: f64,
    ridge: f64,
) -> Option<(Vec<usize>, usize)> {
    let grid = JointGrid::EVALUATION;
    let clearance = |k: usize| {
        let [link1, link2] = checker.link_clearances(grid.point(k));
        if link1 < LINK1_TOUCH { link1 } else { link2 }
    };
    let mut kept = inside.to_vec();
    let mut dropped: Vec<usize> = points
        .iter()
        .copied()
        .filter(|&k| (next_to_outside(inside, k) || on_limit(k)) && clearance(k) < rim)
        .collect();
    for &k in &dropped {
        kept[k] = false;
    }
    // A ridge of an obstacle thinner than the grid runs on past the rim between free points
    // that it nearly touches: peel those ring by ring from the new rim.
    for _ in 0..RIDGE_ROUNDS {
        if ridge <= 0.0 {
            break;
        }
        // The new rim's points that the ridge nearly touches.
        let peel: Vec<usize> = points
            .iter()
            .copied()
            .filter(|&k| kept[k] && next_to_outside(&kept, k) && clearance(k) < ridge)
            .collect();
        if peel.is_empty() {
            break;
        }
        for &k in &peel {
            kept[k] = false;
        }
        dropped.extend(peel);
    }
    if dropped.is_empty() {
        return Some((points.to_vec(), 0));
    }
    // The largest 4-connected part of what is left (the free pieces of a C-space whose
    // colliding points are the ones not kept).
    let left = CSpace {
        grid,
        collides: kept.iter().map(|&k| !k).collect(),
    };
    let part = reconnect(left.free_components(), inside, &mut kept);
    // The piece is one 4-connected part, so the joining reaches every part: only the points
    // dropped and not put back are lost.
    let lost = points.len() - part.len();
    (!part.is_empty()).then_some((part, lost))
}

/// The largest of the trimmed piece's `parts` (largest first), joined to each other part by a
/// shortest chain of the dropped points between them, put back (a neck the trim would cut,
/// and the pocket behind it: a start or goal there would otherwise lie outside the chart);
/// the points sorted. `inside` holds the untrimmed piece and `kept` what the trim kept (the
/// chains are added to it).
fn reconnect(parts: Vec<Vec<usize>>, inside: &[bool], kept: &mut [bool]) -> Vec<usize> {
    let grid = JointGrid::EVALUATION;
    let mut parts = parts.into_iter();
    let Some(mut joined) = parts.next() else {
        return Vec::new();
    };
    let others: Vec<Vec<usize>> = parts.collect();
    if others.is_empty() {
        return joined;
    }
    let mut label = vec![usize::MAX; grid.len()];
    for (c, part) in others.iter().enumerate() {
        for &k in part {
            label[k] = c;
        }
    }
    let mut done = vec![false; others.len()];
    let mut from = vec![usize::MAX; grid.len()];
    for _ in 0..others.len() {
        // A breadth-first search from the joined points through the dropped ones, to the
        // nearest point of a part not yet joined.
        from.fill(usize::MAX);
        let mut queue: std::collections::VecDeque<usize> = joined.iter().copied().collect();
        for &k in &joined {
            from[k] = k;
        }
        let mut reached = None;
        'search: while let Some(k) = queue.pop_front() {
            for next in grid.neighbours4(k).into_iter().flatten() {
                if !inside[next] || from[next] != usize::MAX {
                    continue;
                }
                from[next] = k;
                if kept[next] {
                    if label[next] != usize::MAX && !done[label[next]] {
                        reached = Some(next);
                        break 'search;
                    }
                } else {
                    queue.push_back(next);
                }
            }
        }
        let Some(end) = reached else {
            break;
        };
        let mut k = from[end];
        while from[k] != k {
            kept[k] = true;
            joined.push(k);
            k = from[k];
        }
        let c = label[end];
        done[c] = true;
        joined.extend_from_slice(&others[c]);
    }
    joined.sort_unstable();
    joined
}
