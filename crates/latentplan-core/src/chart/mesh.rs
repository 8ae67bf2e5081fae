//! The triangle mesh of one free piece: each 1° grid point of the piece is a pixel (the
//! 1° × 1° square around it), cut into four triangles around its centre; pixels meet along
//! shared edges only, so a corner where two pixels touch diagonally is two vertices, and the
//! mesh of a piece with no holes is a disk with one boundary loop.

use glam::DVec2;

use crate::cspace::JointGrid;
use crate::kinematics::{THETA1_MIN, THETA2_MIN};

const NONE: u32 = u32::MAX;

/// Quadrants around a pixel corner, counter-clockwise: the pixels south-west, south-east,
/// north-east and north-west of it. Consecutive quadrants share an edge leaving the corner.
const QUADRANTS: [(isize, isize); 4] = [(-1, -1), (0, -1), (0, 0), (-1, 0)];

/// A disk-shaped triangle mesh of a piece, in joint degrees.
#[derive(Debug, Clone)]
pub(crate) struct PieceMesh {
    /// Vertex positions (degrees; corners of the border pixels lie up to 0.5° outside the
    /// joint limits until they are clamped).
    pub joints: Vec<DVec2>,
    /// Whether a vertex lies on the boundary loop.
    pub on_boundary: Vec<bool>,
    /// The boundary loop, counter-clockwise (θ1 right, θ2 up), as vertex indices.
    pub boundary: Vec<u32>,
    /// Triangles, counter-clockwise; four per pixel, the pixel's centre first.
    pub triangles: Vec<[u32; 3]>,
    /// Per pixel of the mesh: its centre vertex and corners (bottom-left, bottom-right,
    /// top-right, top-left).
    pub pixels: Vec<Pixel>,
    /// The piece's grid points that the mesh holds (fewer than the piece's where a hole was
    /// cut open).
    pub points: Vec<usize>,
    /// Holes cut open to the boundary (a C-space obstacle that the 1° grid sees as an island;
    /// in the continuum every obstacle of this arm reaches the joint box's border).
    pub holes_cut: usize,
}

/// One pixel of the mesh.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Pixel {
    /// The grid index of its point.
    pub point: usize,
    /// Its centre vertex.
    pub centre: u32,
    /// Its corner vertices: bottom-left, bottom-right, top-right, top-left.
    pub corners: [u32; 4],
}

/// Why no mesh could be made.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum MeshError {
    /// The piece has no points.
    Empty,
    /// Holes remained after cutting open as many as the piece could take.
    Holes,
}

impl PieceMesh {
    /// The mesh of `points` (grid indices of the 1° evaluation grid, one 4-connected piece).
    pub fn new(points: &[usize]) -> Result<PieceMesh, MeshError> {
        let grid = JointGrid::EVALUATION;
        let mut inside = vec![false; grid.len()];
        for &k in points {
            inside[k] = true;
        }
        keep_largest_piece(&mut inside);
        // Each cut joins one hole to the outside; a piece of n points has fewer than n holes.
        for holes_cut in 0..=points.len() {
            let draft = Draft::new(&inside);
            if draft.loops.is_empty() {
                return Err(MeshError::Empty);
            }
            // Pieces are 4-connected, so every loop after the outer one is a hole (negative area).
            if draft.loops.len() == 1 {
                return Ok(draft.finish(holes_cut));
            }
            if !draft.cut_one_hole(&mut inside) {
                return Err(MeshError::Holes);
            }
            keep_largest_piece(&mut inside);
        }
        Err(MeshError::Holes)
    }

    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.joints.len()
    }
}

/// The mesh's vertices and boundary before its loops are known to be one.
struct Draft {
    joints: Vec<DVec2>,
    /// Per vertex, one pixel (grid index) that holds it.
    pixel_of: Vec<usize>,
    next: Vec<u32>,
    pixels: Vec<Pixel>,
    /// Boundary loops, the counter-clockwise outer loop first.
    loops: Vec<Vec<u32>>,
}

impl Draft {
    fn new(inside: &[bool]) -> Draft {
        let grid = JointGrid::EVALUATION;
        let (n1, n2) = (grid.n1, grid.n2);
        let present = |i: isize, j: isize| {
            i >= 0
                && j >= 0
                && (i as usize) < n1
                && (j as usize) < n2
                && inside[i as usize * n2 + j as usize]
        };
        // Vertex ids per (corner, quadrant): one vertex per run of present quadrants.
        let corner_index = |a: usize, b: usize| a * (n2 + 1) + b;
        let mut corner_vertex = vec![[NONE; 4]; (n1 + 1) * (n2 + 1)];
        let mut joints = Vec::new();
        let mut pixel_of = Vec::new();
        for a in 0..=n1 {
            for b in 0..=n2 {
                let here: [bool; 4] =
                    QUADRANTS.map(|(di, dj)| present(a as isize + di, b as isize + dj));
                let count = here.iter().filter(|p| **p).count();
                if count == 0 {
                    continue;
                }
                let position = DVec2::new(THETA1_MIN - 0.5 + a as f64, THETA2_MIN - 0.5 + b as f64);
                let slot = &mut corner_vertex[corner_index(a, b)];
                // Start each run just after an absent quadrant (any start when all are present).
                let start = (0..4).find(|&q| !here[(q + 3) % 4] && here[q]).unwrap_or(0);
                let mut current = NONE;
                for s in 0..4 {
                    let q = (start + s) % 4;
                    if !here[q] {
                        current = NONE;
                        continue;
                    }
                    if current == NONE {
                        current = joints.len() as u32;
                        joints.push(position);
                        let (di, dj) = QUADRANTS[q];
                        pixel_of.push((a as isize + di) as usize * n2 + (b as isize + dj) as usize);
                    }
                    slot[q] = current;
                }
            }
        }
        let mut pixels = Vec::new();
        let mut next = vec![NONE; joints.len()];
        for i in 0..n1 {
            for j in 0..n2 {
                if !inside[i * n2 + j] {
                    continue;
                }
                // The pixel is the NE quadrant of its bottom-left corner, NW of its bottom-right,
                // SW of its top-right and SE of its top-left.
                let corners = [
                    corner_vertex[corner_index(i, j)][2],
                    corner_vertex[corner_index(i + 1, j)][3],
                    corner_vertex[corner_index(i + 1, j + 1)][0],
                    corner_vertex[corner_index(i, j + 1)][1],
                ];
                let (ii, jj) = (i as isize, j as isize);
                // Edges bottom, right, top, left, each with the pixel on its left.
                let outside = [
                    !present(ii, jj - 1),
                    !present(ii + 1, jj),
                    !present(ii, jj + 1),
                    !present(ii - 1, jj),
                ];
                for e in 0..4 {
                    if outside[e] {
                        next[corners[e] as usize] = corners[(e + 1) % 4];
                    }
                }
                pixels.push(Pixel {
                    point: i * n2 + j,
                    centre: NONE,
                    corners,
                });
            }
        }
        let loops = trace_loops(&next, &joints);
        Draft {
            joints,
            pixel_of,
            next,
            pixels,
            loops,
        }
    }

    /// Removes the pixels along a shortest 4-connected chain from the pixels on the first hole's
    /// loop to the pixels on the outer loop. Returns whether a chain was found.
    fn cut_one_hole(&self, inside: &mut [bool]) -> bool {
        let grid = JointGrid::EVALUATION;
        let mut on_outer = vec![false; grid.len()];
        for &v in &self.loops[0] {
            on_outer[self.pixel_of[v as usize]] = true;
        }
        let sources: Vec<usize> = self.loops[1]
            .iter()
            .map(|&v| self.pixel_of[v as usize])
            .collect();
        let mut parent = vec![usize::MAX; grid.len()];
        let mut queue = std::collections::VecDeque::new();
        for &s in &sources {
            if parent[s] == usize::MAX {
                parent[s] = s;
                queue.push_back(s);
            }
        }
        while let Some(k) = queue.pop_front() {
            if on_outer[k] {
                let mut m = k;
                loop {
                    inside[m] = false;
                    if parent[m] == m {
                        return true;
                    }
                    m = parent[m];
                }
            }
            for m in grid.neighbours4(k).into_iter().flatten() {
                if inside[m] && parent[m] == usize::MAX {
                    parent[m] = k;
                    queue.push_back(m);
                }
            }
        }
        false
    }

    fn finish(mut self, holes_cut: usize) -> PieceMesh {
        let mut on_boundary = vec![false; self.joints.len()];
        let boundary = self.loops.swap_remove(0);
        for &v in &boundary {
            on_boundary[v as usize] = true;
        }
        let mut triangles = Vec::with_capacity(4 * self.pixels.len());
        let grid = JointGrid::EVALUATION;
        for p in &mut self.pixels {
            p.centre = self.joints.len() as u32;
            self.joints.push(grid.point(p.point));
            on_boundary.push(false);
            for e in 0..4 {
                triangles.push([p.centre, p.corners[e], p.corners[(e + 1) % 4]]);
            }
        }
        debug_assert!(self.next.len() <= self.joints.len());
        let points = self.pixels.iter().map(|p| p.point).collect();
        PieceMesh {
            joints: self.joints,
            on_boundary,
            boundary,
            triangles,
            pixels: self.pixels,
            points,
            holes_cut,
        }
    }
}

/// The cycles of the boundary successor map, the one of largest (positive) area first.
fn trace_loops(next: &[u32], joints: &[DVec2]) -> Vec<Vec<u32>> {
    let mut seen = vec![false; next.len()];
    let mut loops: Vec<(f64, Vec<u32>)> = Vec::new();
    for start in 0..next.len() {
        if next[start] == NONE || seen[start] {
            continue;
        }
        let mut cycle = Vec::new();
        let mut v = start;
        while !seen[v] && next[v] != NONE {
            seen[v] = true;
            cycle.push(v as u32);
            v = next[v] as usize;
        }
        let area = signed_area(cycle.iter().map(|&v| joints[v as usize]));
        loops.push((area, cycle));
    }
    loops.sort_by(|a, b| b.0.total_cmp(&a.0));
    loops.into_iter().map(|(_, c)| c).collect()
}

/// The signed area of a closed polygon (positive counter-clockwise).
pub(crate) fn signed_area(points: impl Iterator<Item = DVec2>) -> f64 {
    let points: Vec<DVec2> = points.collect();
    let n = points.len();
    (0..n)
        .map(|k| points[k].perp_dot(points[(k + 1) % n]))
        .sum::<f64>()
        / 2.0
}

/// Twice the signed area of triangle `t` at positions `pos` (positive counter-clockwise).
pub(crate) fn doubled_area(pos: &[DVec2], t: &[u32; 3]) -> f64 {
    let [a, b, c] = t.map(|v| pos[v as usize]);
    (b - a).perp_dot(c - a)
}

/// Marks every inside point outside the largest 4-connected piece as outside.
fn keep_largest_piece(inside: &mut [bool]) {
    let grid = JointGrid::EVALUATION;
    let cspace = crate::cspace::CSpace {
        grid,
        collides: inside.iter().map(|x| !x).collect(),
    };
    let largest = cspace.largest_component();
    for (k, c) in largest.collides.iter().enumerate() {
        inside[k] = !c;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn index(i: usize, j: usize) -> usize {
        i * JointGrid::EVALUATION.n2 + j
    }

    #[test]
    fn the_whole_box_is_one_loop_around_its_border() {
        let all: Vec<usize> = (0..JointGrid::EVALUATION.len()).collect();
        let m = PieceMesh::new(&all).expect("a disk");
        assert_eq!(m.holes_cut, 0);
        assert_eq!(m.pixels.len(), 26_426);
        assert_eq!(m.triangles.len(), 4 * 26_426);
        // 182 × 147 corners and one centre per pixel; the loop has 2·(181 + 146) edges.
        assert_eq!(m.len(), 182 * 147 + 26_426);
        assert_eq!(m.boundary.len(), 2 * (181 + 146));
        let area = signed_area(m.boundary.iter().map(|&v| m.joints[v as usize]));
        assert!((area - 181.0 * 146.0).abs() < 1e-9, "{area}");
    }

    #[test]
    fn a_diagonal_contact_is_two_vertices_and_every_triangle_turns_left() {
        // Pixels (10, 10) and (11, 11) touch at a corner only, and a path around (10, 11)
        // joins them: the pixel it encloses touches the outside at that corner, so no hole.
        let mut pts: Vec<usize> = [
            (10, 10),
            (11, 11),
            (11, 12),
            (10, 12),
            (9, 12),
            (9, 11),
            (9, 10),
        ]
        .map(|(i, j)| index(i, j))
        .to_vec();
        pts.sort_unstable();
        let m = PieceMesh::new(&pts).expect("a mesh");
        assert_eq!((m.holes_cut, m.points.len()), (0, 7));
        assert_eq!(
            m.boundary.len(),
            7 * 4 - 2 * 6,
            "28 sides, 6 of them shared"
        );
        for t in &m.triangles {
            let [a, b, c] = t.map(|v| m.joints[v as usize]);
            assert!((b - a).perp_dot(c - a) > 0.0, "{t:?}");
        }
        // The shared corner (of pixels (10, 10) and (11, 11)) is two vertices.
        let corner = DVec2::new(THETA1_MIN - 0.5 + 11.0, THETA2_MIN - 0.5 + 11.0);
        assert_eq!(m.joints.iter().filter(|p| **p == corner).count(), 2);
    }

    #[test]
    fn a_hole_is_cut_open_to_the_boundary() {
        // A 9 × 9 block with its middle point missing.
        let pts: Vec<usize> = (0..9)
            .flat_map(|i| (0..9).map(move |j| (i, j)))
            .filter(|&(i, j)| (i, j) != (4, 4))
            .map(|(i, j)| index(i + 50, j + 50))
            .collect();
        let m = PieceMesh::new(&pts).expect("a mesh");
        assert_eq!(m.holes_cut, 1);
        // The cut took the chain from the hole to the border: 4 pixels.
        assert_eq!(m.points.len(), 80 - 4);
        let area = signed_area(m.boundary.iter().map(|&v| m.joints[v as usize]));
        assert!((area - 76.0).abs() < 1e-9, "{area}");
    }
}
