//! Keeping the mesh inside the exact free space: the boundary loop's vertices sit on pixel
//! corners, up to 0.5° past the piece's last free grid points, where an obstacle may already
//! begin; each is pulled toward the centres of its pixels until the exact check finds it free
//! with a margin, and until every segment of the loop is free; then the pulls are spread over
//! the rings of vertices behind the loop.

use glam::DVec2;

use super::equalise::VertexTriangles;
use super::mesh::{PieceMesh, doubled_area};
use crate::collision::CollisionChecker;
use crate::kinematics;

/// Shares of the way from a boundary corner to the mean of its pixels' centres, tried in turn.
const PULLS: [f64; 6] = [0.3, 0.5, 0.65, 0.8, 0.9, 1.0];

/// The workspace clearance a pulled vertex keeps from every occupied cell where it can (0.4 of
/// a cell: at the arm's full reach about 1.4° of joint motion; chosen on the wild scenes of
/// seed 7, not on the benchmark's).
pub const CLEARANCE: f64 = 0.05;

/// Rings of the mesh's vertices (triangle edges away from a pulled vertex) that share a pull
/// ([`spread`]; chosen on the wild scenes of seed 7: 1, 2 and 3 rings left 0.0018, 0.0012 and
/// 0.0012 of the latent cells folded, against 0.0052 with none).
const SPREAD_RINGS: u32 = 2;

/// Rounds of [`smooth_loop`] (chosen on the wild scenes of seed 7, with a one-point finger's
/// steps of the loop weighted 0.1 along the square's perimeter: 6 rounds left 0.0010 of the
/// latent cells folded against 0.0017 with none, at the same valid share of latent A*'s paths;
/// 12 rounds 0.0009, with 0.07 % fewer valid).
const SMOOTH_ROUNDS: usize = 6;

/// Rounds of pulling both ends of a boundary segment that the exact check finds colliding.
const SEGMENT_ROUNDS: usize = 4;

/// What pulling did.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Pulled {
    /// Boundary vertices moved past the first pull.
    pub deeper: usize,
    /// Boundary segments still colliding after every round (0 for a chart whose boundary is
    /// free).
    pub colliding_segments: usize,
    /// Interior corners that collided and were moved toward a pixel centre.
    pub interior_moved: usize,
}

/// Moves the mesh's boundary (and any colliding interior corner) into the free space of
/// `checker`, and spreads the moves inward ([`spread`]); positions stay unclamped (the chart
/// clamps them into the joint limits).
pub(crate) fn pull_inside(mesh: &mut PieceMesh, checker: &CollisionChecker) -> Pulled {
    let corner: Vec<DVec2> = mesh.joints.clone();
    let mut pulled = pull_loop_and_corners(mesh, checker, &corner);
    pulled.colliding_segments = smooth_loop(mesh, checker, pulled.colliding_segments);
    spread(mesh, &corner, checker);
    pulled
}

/// The pulls of [`pull_inside`] before the smoothing and the spread: the loop's vertices toward
/// their pixels' centres, then the ends of colliding loop segments deeper, then the colliding
/// interior corners. `corner` holds the positions before any pull.
fn pull_loop_and_corners(
    mesh: &mut PieceMesh,
    checker: &CollisionChecker,
    corner: &[DVec2],
) -> Pulled {
    let n = mesh.len();
    // The mean of the centres of the pixels around each corner.
    let mut sum = vec![DVec2::ZERO; n];
    let mut count = vec![0u32; n];
    let mut centres: Vec<Vec<DVec2>> = vec![Vec::new(); n];
    for p in &mesh.pixels {
        let c = mesh.joints[p.centre as usize];
        for &v in &p.corners {
            sum[v as usize] += c;
            count[v as usize] += 1;
            if mesh.on_boundary[v as usize] {
                centres[v as usize].push(c);
            }
        }
    }
    let target = |v: usize| sum[v] / f64::from(count[v].max(1));
    let at = |v: usize, rung: usize| corner[v].lerp(target(v), PULLS[rung]);
    let free = |q: DVec2| checker.clearance(kinematics::clamp_to_limits(q)) >= CLEARANCE;
    let mut rung = vec![0usize; n];
    let mut pulled = Pulled::default();
    for &v in &mesh.boundary {
        let v = v as usize;
        while rung[v] + 1 < PULLS.len() && !free(at(v, rung[v])) {
            rung[v] += 1;
        }
        if rung[v] > 0 {
            pulled.deeper += 1;
        }
        mesh.joints[v] = at(v, rung[v]);
        if !free(mesh.joints[v]) {
            // An obstacle's tip between the pixels' centres: onto the freest centre itself (a
            // free grid point of the piece).
            // Each centre's clearance once (a comparison of two would compute both again).
            let clearance = |q: DVec2| checker.clearance(kinematics::clamp_to_limits(q));
            if let Some((_, c)) = centres[v]
                .iter()
                .map(|&c| (clearance(c), c))
                .max_by(|a, b| a.0.total_cmp(&b.0))
            {
                mesh.joints[v] = c;
                rung[v] = PULLS.len() - 1;
            }
        }
    }
    let loop_len = mesh.boundary.len();
    for round in 0..=SEGMENT_ROUNDS {
        let mut colliding = 0;
        for k in 0..loop_len {
            let (a, b) = (
                mesh.boundary[k] as usize,
                mesh.boundary[(k + 1) % loop_len] as usize,
            );
            if !segment_collides(checker, mesh.joints[a], mesh.joints[b]) {
                continue;
            }
            colliding += 1;
            if round < SEGMENT_ROUNDS {
                for v in [a, b] {
                    if rung[v] + 1 < PULLS.len() {
                        if rung[v] == 0 {
                            pulled.deeper += 1;
                        }
                        rung[v] += 1;
                        mesh.joints[v] = at(v, rung[v]);
                    }
                }
            }
        }
        pulled.colliding_segments = colliding;
        if colliding == 0 {
            break;
        }
    }
    pulled.interior_moved = free_interior_corners(mesh, corner, &free, checker);
    pulled
}

/// Whether the loop segment from `a` to `b` (unclamped positions) touches an obstacle.
fn segment_collides(checker: &CollisionChecker, a: DVec2, b: DVec2) -> bool {
    checker
        .first_collision_on_segment(
            kinematics::clamp_to_limits(a),
            kinematics::clamp_to_limits(b),
        )
        .is_some()
}

/// Smooths the boundary loop in joint space: the pixels' corners make a staircase wherever the
/// piece's boundary runs askew to the grid, while the latent border runs straight along it, so
/// where the chart squeezes a band along the boundary, a latent cell's image there zig-zags by
/// more than the cell's own joint width (its quadrilateral turns over). Each of
/// [`SMOOTH_ROUNDS`] rounds moves every loop vertex in turn to `(p₋ + 2p + p₊) / 4` of itself
/// and its two loop neighbours (a staircase becomes a line; tips and corners round a little),
/// unless the move brings it closer to an obstacle than [`CLEARANCE`] (or than it was, where it
/// was closer) or takes a triangle's area away; a vertex on or past a joint limit stays (the
/// loop runs straight along the limit, and the box's corners stay). In the end, until none is
/// left, the moved ends of a loop segment that now collides but did not, and the moved corners
/// of a triangle that had area and has none, go back. A triangle of no area (a corner pulled
/// onto its pixel's centre) may come out of it with less than none; [`spread`] then moves the
/// centres behind the loop with it (wild 10-clutter of seed 2020 keeps 2 triangles turned over
/// in the end, where the pulls alone left 13). Returns the loop segments colliding after it,
/// given those colliding before (`colliding`).
fn smooth_loop(mesh: &mut PieceMesh, checker: &CollisionChecker, colliding: usize) -> usize {
    let m = mesh.boundary.len();
    let incident = VertexTriangles::new(mesh.len(), &mesh.triangles);
    let clear = |q: DVec2| checker.clearance(kinematics::clamp_to_limits(q));
    let keep: Vec<f64> = mesh
        .boundary
        .iter()
        .map(|&v| clear(mesh.joints[v as usize]).min(CLEARANCE))
        .collect();
    let start = mesh.joints.clone();
    let on_or_past_limit = |q: DVec2| {
        q.x <= kinematics::THETA1_MIN
            || q.x >= kinematics::THETA1_MAX
            || q.y <= kinematics::THETA2_MIN
            || q.y >= kinematics::THETA2_MAX
    };
    let mut before = Vec::new();
    for _ in 0..SMOOTH_ROUNDS {
        for (k, &keep) in keep.iter().enumerate() {
            let v = mesh.boundary[k] as usize;
            let old = mesh.joints[v];
            if on_or_past_limit(old) {
                continue;
            }
            let prev = mesh.joints[mesh.boundary[(k + m - 1) % m] as usize];
            let next = mesh.joints[mesh.boundary[(k + 1) % m] as usize];
            let target = (prev + 2.0 * old + next) / 4.0;
            if target.distance_squared(old) < 1e-12 {
                continue;
            }
            before.clear();
            before.extend(
                incident
                    .at(v)
                    .iter()
                    .map(|&t| doubled_area(&mesh.joints, &mesh.triangles[t as usize])),
            );
            mesh.joints[v] = target;
            // A triangle with area may not lose it; one of none may pass through none on the
            // way (its other corners' moves may turn it back), the end's check is strict.
            let turns = incident.at(v).iter().zip(&before).any(|(&t, &area)| {
                area > 0.0 && doubled_area(&mesh.joints, &mesh.triangles[t as usize]) <= 0.0
            });
            if turns || clear(target) < keep {
                mesh.joints[v] = old;
            }
        }
    }
    undo_harm(mesh, checker, &start, &incident, colliding)
}

/// The end of [`smooth_loop`]: until none is left, the moved ends of a loop segment that now
/// collides but did not at `start`, and the moved corners of a triangle that had area there
/// and has none, go back to `start`. Returns the loop segments colliding after it, given those
/// colliding at `start` (`colliding`).
fn undo_harm(
    mesh: &mut PieceMesh,
    checker: &CollisionChecker,
    start: &[DVec2],
    incident: &VertexTriangles,
    colliding: usize,
) -> usize {
    let m = mesh.boundary.len();
    let collides = |a: DVec2, b: DVec2| segment_collides(checker, a, b);
    let ends = |k: usize| {
        (
            mesh.boundary[k] as usize,
            mesh.boundary[(k + 1) % m] as usize,
        )
    };
    // Whether each loop segment collided before the smoothing (asked only of moved ones).
    let mut collided: Vec<Option<bool>> = vec![None; m];
    loop {
        let mut undone = false;
        for (k, collided) in collided.iter_mut().enumerate() {
            let (a, b) = ends(k);
            if mesh.joints[a] == start[a] && mesh.joints[b] == start[b] {
                continue;
            }
            let was = *collided.get_or_insert_with(|| collides(start[a], start[b]));
            if !was && collides(mesh.joints[a], mesh.joints[b]) {
                mesh.joints[a] = start[a];
                mesh.joints[b] = start[b];
                undone = true;
            }
        }
        for &v in &mesh.boundary {
            for &t in incident.at(v as usize) {
                let tri = mesh.triangles[t as usize];
                if doubled_area(start, &tri) > 0.0 && doubled_area(&mesh.joints, &tri) <= 0.0 {
                    for w in tri {
                        undone |= mesh.joints[w as usize] != start[w as usize];
                        mesh.joints[w as usize] = start[w as usize];
                    }
                }
            }
        }
        if !undone {
            break;
        }
    }
    // The segments that moved and no longer collide (none that moved collides anew).
    let freed = (0..m)
        .filter(|&k| {
            let (a, b) = ends(k);
            collided[k] == Some(true)
                && (mesh.joints[a] != start[a] || mesh.joints[b] != start[b])
                && !collides(mesh.joints[a], mesh.joints[b])
        })
        .count();
    colliding.saturating_sub(freed)
}

/// Spreads the pulls into the mesh: each vertex within [`SPREAD_RINGS`] triangle edges of a
/// pulled one (and not pulled itself) moves by the harmonic extension of the pulls, zero past
/// the last ring, so that a pull narrows a few rings of pixels instead of flattening the
/// boundary's own. (A boundary pixel whose corners are pulled onto its centre has triangles of
/// no area; the latents over them map onto a line, and four latent samples there make a
/// quadrilateral of either sign.) A move that would make its vertex collide, or turn a
/// triangle over in joint space, is not made. `before` holds the positions before any pull.
fn spread(mesh: &mut PieceMesh, before: &[DVec2], checker: &CollisionChecker) {
    let n = mesh.len();
    let neighbours = Neighbours::new(n, &mesh.triangles);
    // Rings of triangle edges from the pulled vertices (ring 0).
    let mut ring = vec![u32::MAX; n];
    let mut frontier: Vec<usize> = (0..n).filter(|&v| mesh.joints[v] != before[v]).collect();
    for &v in &frontier {
        ring[v] = 0;
    }
    let mut band = Vec::new();
    for r in 1..=SPREAD_RINGS {
        let mut next = Vec::new();
        for &v in &frontier {
            for &w in neighbours.of(v) {
                let w = w as usize;
                if ring[w] == u32::MAX {
                    ring[w] = r;
                    next.push(w);
                }
            }
        }
        band.extend_from_slice(&next);
        frontier = next;
    }
    // Gauss–Seidel sweeps of the mean of the neighbours' moves (zero outside the band).
    let mut d: Vec<DVec2> = (0..n).map(|v| mesh.joints[v] - before[v]).collect();
    for _ in 0..4 * SPREAD_RINGS {
        for &v in &band {
            let around = neighbours.of(v);
            let sum: DVec2 = around.iter().map(|&w| d[w as usize]).sum();
            d[v] = sum / around.len() as f64;
        }
    }
    let old = mesh.joints.clone();
    for &v in &band {
        let moved = before[v] + d[v];
        if !checker.collides(kinematics::clamp_to_limits(moved)) {
            mesh.joints[v] = moved;
        }
    }
    let in_band = |v: u32| (1..=SPREAD_RINGS).contains(&ring[v as usize]);
    let touched: Vec<[u32; 3]> = mesh
        .triangles
        .iter()
        .filter(|t| t.iter().any(|&v| in_band(v)))
        .copied()
        .collect();
    // Undo the band's moves around a triangle they turn over, until none does.
    loop {
        let mut undone = false;
        for t in &touched {
            if doubled_area(&mesh.joints, t) <= 0.0 && doubled_area(&old, t) > 0.0 {
                for &v in t.iter().filter(|&&v| in_band(v)) {
                    undone |= mesh.joints[v as usize] != old[v as usize];
                    mesh.joints[v as usize] = old[v as usize];
                }
            }
        }
        if !undone {
            break;
        }
    }
}

/// Each vertex's neighbours along the triangles' edges (a vertex inside the mesh appears twice
/// per edge, once per triangle on either side; the mean weighs them alike).
struct Neighbours {
    start: Vec<u32>,
    list: Vec<u32>,
}

impl Neighbours {
    fn new(n: usize, triangles: &[[u32; 3]]) -> Neighbours {
        let (start, list) = super::locate::group_by(n, |sorting| {
            for t in triangles {
                for k in 0..3 {
                    sorting.push(t[k] as usize, t[(k + 1) % 3]);
                    sorting.push(t[k] as usize, t[(k + 2) % 3]);
                }
            }
        });
        Neighbours { start, list }
    }

    fn of(&self, v: usize) -> &[u32] {
        &self.list[self.start[v] as usize..self.start[v + 1] as usize]
    }
}

/// Moves each interior corner that collides (an obstacle's tip can reach between four free grid
/// points, next to a point outside the piece) toward a pixel centre until it is free; returns
/// how many moved. `corner` holds the corners' positions before any pull.
fn free_interior_corners(
    mesh: &mut PieceMesh,
    corner: &[DVec2],
    free: &dyn Fn(DVec2) -> bool,
    checker: &CollisionChecker,
) -> usize {
    let mut moved = 0;
    let inside = super::trim::membership(&mesh.points);
    let near = |k: usize| super::trim::next_to_outside(&inside, k);
    for p in mesh.pixels.iter().filter(|p| near(p.point)) {
        for &v in &p.corners {
            let v = v as usize;
            if mesh.on_boundary[v] || !checker.collides(kinematics::clamp_to_limits(corner[v])) {
                continue;
            }
            if mesh.joints[v] != corner[v] {
                continue; // already moved from another pixel
            }
            let centre = mesh.joints[p.centre as usize];
            if let Some(q) = PULLS
                .iter()
                .map(|&t| corner[v].lerp(centre, t))
                .find(|&q| free(q))
            {
                mesh.joints[v] = q;
                moved += 1;
            }
        }
    }
    moved
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cspace::JointGrid;
    use crate::mask::Mask;

    #[test]
    fn the_smoothing_on_a_cluttered_scene_takes_no_area_away_and_makes_no_segment_collide() {
        // Wild scene 10 of seed 2020: a finger one point wide whose corners the pulls leave on
        // its centre line (triangles of no area), staircases along obstacles, a piece on the
        // joint limits.
        let mask = crate::wild::scene(2020, 10).mask();
        let checker = CollisionChecker::new(&mask);
        let cspace = crate::cspace::CSpace::compute_with(&checker, JointGrid::EVALUATION);
        let piece = cspace.target_piece(None).expect("free space");
        let (points, _) = super::super::trim::trim(&piece.points, &checker);
        let mut mesh = PieceMesh::new(&points).expect("a mesh");
        let corner = mesh.joints.clone();
        let pulled = pull_loop_and_corners(&mut mesh, &checker, &corner);
        let start = mesh.joints.clone();
        let flat = mesh
            .triangles
            .iter()
            .filter(|t| doubled_area(&start, t) == 0.0)
            .count();
        assert!(flat > 0, "the scene should have triangles of no area");
        let colliding = smooth_loop(&mut mesh, &checker, pulled.colliding_segments);
        let moved = mesh
            .boundary
            .iter()
            .filter(|&&v| mesh.joints[v as usize] != start[v as usize])
            .count();
        assert!(moved > 100, "{moved} of {}", mesh.boundary.len());
        for t in &mesh.triangles {
            let (a, b) = (doubled_area(&start, t), doubled_area(&mesh.joints, t));
            assert!(a <= 0.0 || b > 0.0, "{t:?}: {a} → {b}");
        }
        let m = mesh.boundary.len();
        let collides = |at: &[DVec2], k: usize| {
            let (a, b) = (
                mesh.boundary[k] as usize,
                mesh.boundary[(k + 1) % m] as usize,
            );
            checker
                .first_collision_on_segment(
                    kinematics::clamp_to_limits(at[a]),
                    kinematics::clamp_to_limits(at[b]),
                )
                .is_some()
        };
        assert!((0..m).all(|k| !collides(&mesh.joints, k) || collides(&start, k)));
        assert_eq!(
            colliding,
            (0..m).filter(|&k| collides(&mesh.joints, k)).count()
        );
        // Nothing on or past a joint limit moved.
        for &v in &mesh.boundary {
            let q = start[v as usize];
            if !kinematics::within_limits(q) || q.x.abs() == 90.0 || q.y == 5.0 || q.y == 150.0 {
                assert_eq!(mesh.joints[v as usize], q);
            }
        }
    }

    #[test]
    fn the_loop_smoothing_flattens_a_staircase_and_turns_no_triangle() {
        // A block of grid points cut along a diagonal (i + j < 150, with θ1 = i − 90 and
        // θ2 = j + 5) on the empty scene: along the cut the loop's pixel corners alternate
        // between two lines θ1 + θ2 = c and c + 1.
        let grid = JointGrid::EVALUATION;
        let points: Vec<usize> = (20..100)
            .flat_map(|i| {
                (10..100)
                    .filter(move |&j| i + j < 150)
                    .map(move |j| i * grid.n2 + j)
            })
            .collect();
        let mut mesh = PieceMesh::new(&points).expect("one piece");
        let spread = |mesh: &PieceMesh| {
            let s: Vec<f64> = mesh
                .boundary
                .iter()
                .map(|&v| mesh.joints[v as usize])
                .filter(|q| (-30.0..0.0).contains(&q.x) && q.y > 40.0)
                .map(|q| q.x + q.y)
                .collect();
            assert!(s.len() > 50, "{}", s.len());
            let mean = s.iter().sum::<f64>() / s.len() as f64;
            s.iter().map(|x| (x - mean).abs()).fold(0.0, f64::max)
        };
        assert!((spread(&mesh) - 0.5).abs() < 1e-9);
        smooth_loop(&mut mesh, &CollisionChecker::new(&Mask::EMPTY), 0);
        assert!(spread(&mesh) < 0.05, "{}", spread(&mesh));
        assert!(
            mesh.triangles
                .iter()
                .all(|t| doubled_area(&mesh.joints, t) > 0.0)
        );
    }
}
