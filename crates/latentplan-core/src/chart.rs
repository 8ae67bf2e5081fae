//! The exact chart of a free piece: a map from the latent square onto one piece of the scene's
//! free joint space whose border runs along the piece's own boundary, so that no latent lies
//! over an obstacle — what the cGAN's map cannot be while its output squash keeps the square's
//! border on the joint box's border (a map whose border runs once around the box covers every
//! point inside it, every C-space obstacle included).
//!
//! A chart exists for every piece of this arm: each C-space obstacle reaches the joint box's
//! border (the poses where link 2 touches a point form a curve whose ends lie at θ2 = 0° or
//! 180°, outside the limits, and link 1's contacts are whole θ2 columns), so no piece has a
//! hole and every piece is a disk. It is built in five steps:
//!
//! 1. *mesh*: the piece's 1° grid points as pixels, four triangles each; a disk with one
//!    boundary loop (where the 1° grid sees an obstacle as an island, a chain of pixels from it
//!    to the boundary is cut away, and counted). The rim's points that an obstacle nearly
//!    touches (link 2's clearance below [`TRIM`], on a joint limit too, then a ridge's points
//!    below [`RIDGE`]; link 1's C-space obstacles are straight bands of θ1 and need no trim)
//!    are left out first, by the strongest trim that does not cut the piece apart:
//!    an obstacle's tip or thin ridge between them would otherwise lie under latents.
//! 2. *margin*: the boundary loop pulled into the exact free space (clearance
//!    [`CLEARANCE`], every loop segment free by the continuous check), then smoothed (its
//!    staircases, where it runs askew to the grid, become lines).
//! 3. *harmonic*: the loop laid along the square's perimeter between four canonical corners
//!    (the loop points nearest the joint box's corners) by arc length, weighted down where the
//!    piece is thin (a finger one point wide takes 1/17 of its length; a thin finger laid by
//!    plain arc length takes a wedge of the square whose cells' images turn over), the
//!    interior harmonic — a Tutte embedding, which folds nothing.
//! 4. *equalise*: a density-equalising flow of the latent square, so that each latent cell
//!    holds about the same joint area (fingers of the piece get their share of latents). Each
//!    round's flow is kept as a one-to-one map of the square onto itself (a *warp*, bilinear on
//!    a 32 × 32 raster).
//! 5. *locate*: any latent is taken back through the warps onto the harmonic embedding and
//!    mapped through the triangle holding it there (barycentric weights). The chart is the
//!    composition of one-to-one maps, so it folds nothing, however thin a triangle.
//!
//! A latent cell's image can bend around an obstacle's tip, so the straight joint segment
//! between two neighbouring nodes' images can cut the tip where the chart's own image of the
//! latent edge does not; the chart asks latent grid planners to follow its image
//! ([`LatentMap::follow_step_deg`], [`FOLLOW_STEP_DEG`]).
//!
//! On the empty scene the chart is the identity stretched by half a degree at each border
//! (the pixels of the border points reach 0.5° past the limits and are clamped back).

mod equalise;
mod harmonic;
mod locate;
mod margin;
mod mesh;
mod trim;
mod warp;

use glam::DVec2;
use web_time::Instant;

use crate::collision::CollisionChecker;
use crate::cspace::{CSpace, JointGrid, TargetPiece};
use crate::kinematics::{self, Joints};
use crate::latent::LatentMap;
use crate::mask::Mask;

pub use margin::CLEARANCE;
pub use trim::{RIDGE, TRIM};

/// The grid points of `piece` that its chart is laid over: the piece less the rim an obstacle
/// nearly touches ([`TRIM`], [`RIDGE`]; the step [`Chart::new`] takes first), in ascending
/// order. Regressing a generator toward the chart keeps its penalties' margin inside these
/// (`refine::Target::toward_chart`).
pub fn kept_points(checker: &CollisionChecker, piece: &TargetPiece) -> Vec<usize> {
    trim::trim(&piece.points, checker).0
}

/// The most rounds of density equalisation (the cartogram flow of step 4; fewer where the
/// density is even already, or where no share of a round's flow makes a one-to-one map).
pub const EQUALISE_ROUNDS: usize = 6;

/// The most degrees between the samples of the chart's image of a latent segment that a
/// latent grid planner's joint path follows ([`LatentMap::follow_step_deg`]).
pub const FOLLOW_STEP_DEG: f64 = 0.5;

/// Why no chart could be made.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ChartError {
    /// The scene leaves no free grid point.
    #[error("the scene leaves no collision-free configuration to chart")]
    NoFreeSpace,
    /// The piece kept holes after cutting (not seen for this arm; a bug if it happens).
    #[error("the free piece has holes that could not be cut open")]
    Holes,
    /// The sparse solve failed (not seen; the system is positive definite).
    #[error("the harmonic embedding failed: {0}")]
    Solve(String),
    /// [`Chart::from_parts`] was given parts that do not make a chart.
    #[error("not a chart: {0}")]
    Parts(&'static str),
}

/// A chart taken apart into plain arrays ([`Chart::into_parts`]), to move it where a [`Chart`]
/// cannot go (a Web Worker's message) and make it again there ([`Chart::from_parts`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ChartParts {
    /// Each mesh vertex's latent in the harmonic embedding (before equalisation).
    pub harmonic: Vec<DVec2>,
    /// Each mesh vertex's configuration.
    pub joints: Vec<Joints>,
    /// The mesh's triangles (vertex indices).
    pub triangles: Vec<[u32; 3]>,
    /// The boundary loop (vertex indices), counter-clockwise.
    pub boundary: Vec<u32>,
    /// Each equalisation round's moved raster nodes, first round first (33 × 33 each, node
    /// `(i, j)` at `i · 33 + j`).
    pub warps: Vec<Vec<DVec2>>,
    /// What building the chart did and took.
    pub stats: ChartStats,
}

/// What building a chart did and took.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ChartStats {
    /// Grid points of the target piece.
    pub piece_points: usize,
    /// Grid points the chart's mesh holds (fewer where a hole was cut open).
    pub mesh_points: usize,
    /// Mesh vertices and triangles.
    pub vertices: usize,
    /// Mesh triangles.
    pub triangles: usize,
    /// Vertices on the boundary loop.
    pub boundary_vertices: usize,
    /// Holes cut open (islands of the 1° grid).
    pub holes_cut: usize,
    /// Boundary vertices pulled deeper than the first step to keep clear of obstacles.
    pub pulled_deeper: usize,
    /// Boundary segments still colliding after pulling (0 for a boundary that is free).
    pub colliding_boundary_segments: usize,
    /// Interior corners that collided and were moved.
    pub interior_moved: usize,
    /// Piece points left out of the mesh because an obstacle nearly touches them ([`TRIM`]).
    pub trimmed: usize,
    /// How many times the trim was weakened so as to leave any of the piece (0: the full trim;
    /// [`ChartStats::trim_undone`]: none kept, the piece whole). Before the trim joined the
    /// parts it cuts off back, it was weakened so as not to cut part of the piece off.
    pub trim_level: usize,
    /// Density-equalisation rounds taken.
    pub equalise_rounds: usize,
    /// The product of the shares of each round's motion taken (1: every round whole).
    pub equalise_share: f64,
    /// The largest raster cell's density after equalisation, over the mean (1 is uniform).
    pub density_peak: f64,
    /// Milliseconds: mesh and margin, harmonic solve, equalisation, point location.
    pub millis: [f64; 4],
}

impl ChartStats {
    /// Whether the trim was undone because every level of it would have left nothing of the
    /// piece.
    pub fn trim_undone(&self) -> bool {
        self.trim_level == trim::UNDONE
    }

    /// Total milliseconds to build.
    pub fn total_millis(&self) -> f64 {
        self.millis.iter().sum()
    }
}

/// The exact chart of one free piece: a [`LatentMap`] onto the piece.
///
/// # Example
/// ```
/// use latentplan_core::{chart::Chart, latent::LatentMap, Scene, collision::CollisionChecker};
/// let scene = Scene::from_json(
///     r#"{"version": 1, "obstacles": [{"circle": {"center": [1.4, 0.3], "radius": 0.3}}]}"#,
/// ).unwrap();
/// let mask = scene.mask();
/// let chart = Chart::of_mask(&mask, None).expect("free space");
/// let checker = CollisionChecker::new(&mask);
/// let z = latentplan_core::latent::cell_centres(20, 20);
/// // Every latent maps to a collision-free pose.
/// assert!(chart.map(&z).iter().all(|&q| !checker.collides(q)));
/// ```
#[derive(Debug, Clone)]
pub struct Chart {
    /// Each vertex's latent in the chart (the harmonic embedding carried through the warps).
    latent: Vec<DVec2>,
    /// Each vertex's latent in the harmonic embedding, where the point location looks.
    harmonic: Vec<DVec2>,
    warps: Vec<warp::Warp>,
    joints: Vec<Joints>,
    triangles: Vec<[u32; 3]>,
    boundary: Vec<u32>,
    /// The triangles bucketed by their harmonic latents (where a latent's triangle is).
    locator: locate::Locator,
    /// The triangles bucketed by their chart latents (where to look first: the harmonic
    /// embedding crowds a squeezed finger's triangles into few buckets).
    near: locate::Locator,
    /// The triangles bucketed by their normalised poses, for [`LatentMap::preimage`]: built
    /// the first time a pose is inverted.
    poses: std::sync::OnceLock<(Vec<DVec2>, locate::Locator)>,
    stats: ChartStats,
}

impl Chart {
    /// The chart of the scene's target piece (the piece holding both `query` endpoints, else
    /// the largest; see [`CSpace::target_piece`]).
    ///
    /// # Errors
    /// [`ChartError::NoFreeSpace`] when every configuration collides.
    pub fn of_mask(mask: &Mask, query: Option<(Joints, Joints)>) -> Result<Chart, ChartError> {
        let checker = CollisionChecker::new(mask);
        let cspace = CSpace::compute_with(&checker, JointGrid::EVALUATION);
        let piece = cspace.target_piece(query).ok_or(ChartError::NoFreeSpace)?;
        Chart::new(&checker, &piece)
    }

    /// The chart of `piece` (points of the 1° evaluation grid) on the scene of `checker`.
    ///
    /// # Errors
    /// [`ChartError::NoFreeSpace`] for an empty piece.
    pub fn new(checker: &CollisionChecker, piece: &TargetPiece) -> Result<Chart, ChartError> {
        let clock = Instant::now();
        let (points, trimmed) = trim::trim(&piece.points, checker);
        let mut mesh = mesh::PieceMesh::new(&points).map_err(|e| match e {
            mesh::MeshError::Empty => ChartError::NoFreeSpace,
            mesh::MeshError::Holes => ChartError::Holes,
        })?;
        let pulled = margin::pull_inside(&mut mesh, checker);
        let t_mesh = clock.elapsed().as_secs_f64() * 1e3;

        let clock = Instant::now();
        let corners = harmonic::corners(&mesh);
        let boundary_z = harmonic::boundary_latents(&mesh, corners);
        let harmonic = harmonic::embed(&mesh, &boundary_z).map_err(|e| ChartError::Solve(e.0))?;
        let t_solve = clock.elapsed().as_secs_f64() * 1e3;

        let clock = Instant::now();
        let normalized: Vec<DVec2> = mesh
            .joints
            .iter()
            .map(|&q| kinematics::normalize(q))
            .collect();
        let weight: Vec<f64> = mesh
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| normalized[v as usize]);
                ((b - a).perp_dot(c - a) / 2.0).max(0.0)
            })
            .collect();
        let mut latent = harmonic.clone();
        let equalised = equalise::equalise(&mut latent, &mesh.triangles, &weight, EQUALISE_ROUNDS);
        let t_equalise = clock.elapsed().as_secs_f64() * 1e3;

        let clock = Instant::now();
        let locator = locate::Locator::new(&harmonic, &mesh.triangles);
        let near = locate::Locator::new(&latent, &mesh.triangles);
        let t_locate = clock.elapsed().as_secs_f64() * 1e3;

        let stats = ChartStats {
            piece_points: piece.points.len(),
            mesh_points: mesh.points.len(),
            vertices: mesh.len(),
            triangles: mesh.triangles.len(),
            boundary_vertices: mesh.boundary.len(),
            holes_cut: mesh.holes_cut,
            pulled_deeper: pulled.deeper,
            colliding_boundary_segments: pulled.colliding_segments,
            interior_moved: pulled.interior_moved,
            trimmed: trimmed.dropped,
            trim_level: trimmed.level,
            equalise_rounds: equalised.warps.len(),
            equalise_share: equalised.shares.iter().product(),
            density_peak: equalised.peak,
            millis: [t_mesh, t_solve, t_equalise, t_locate],
        };
        let joints = mesh
            .joints
            .iter()
            .map(|&q| kinematics::clamp_to_limits(q))
            .collect();
        Ok(Chart {
            latent,
            harmonic,
            warps: equalised.warps,
            joints,
            triangles: mesh.triangles,
            boundary: mesh.boundary,
            locator,
            near,
            poses: std::sync::OnceLock::new(),
            stats,
        })
    }

    /// The chart as plain arrays; [`Chart::from_parts`] makes the same chart again.
    pub fn into_parts(self) -> ChartParts {
        ChartParts {
            harmonic: self.harmonic,
            joints: self.joints,
            triangles: self.triangles,
            boundary: self.boundary,
            warps: self.warps.into_iter().map(|w| w.nodes().to_vec()).collect(),
            stats: self.stats,
        }
    }

    /// [`Chart::into_parts`] of a copy.
    pub fn to_parts(&self) -> ChartParts {
        ChartParts {
            harmonic: self.harmonic.clone(),
            joints: self.joints.clone(),
            triangles: self.triangles.clone(),
            boundary: self.boundary.clone(),
            warps: self.warps.iter().map(|w| w.nodes().to_vec()).collect(),
            stats: self.stats,
        }
    }

    /// The chart of [`Chart::into_parts`]'s arrays (the point location is built again).
    ///
    /// # Errors
    /// [`ChartError::Parts`] where the arrays do not make a mesh: latents and configurations
    /// of different counts or not finite, latents outside the square, a triangle or boundary
    /// index past the vertices, no triangle or no boundary, or a warp that is not a one-to-one
    /// map of the square.
    pub fn from_parts(parts: ChartParts) -> Result<Chart, ChartError> {
        let ChartParts {
            harmonic,
            joints,
            triangles,
            boundary,
            warps,
            stats,
        } = parts;
        let n = harmonic.len();
        if joints.len() != n {
            return Err(ChartError::Parts(
                "latents and configurations differ in count",
            ));
        }
        if triangles.is_empty() || boundary.is_empty() {
            return Err(ChartError::Parts("no triangle or no boundary"));
        }
        if !harmonic.iter().all(|&z| crate::latent::in_square(z))
            || !joints.iter().all(|q| q.is_finite())
        {
            return Err(ChartError::Parts(
                "a latent outside the square or a value not finite",
            ));
        }
        let indexed = |v: &u32| (*v as usize) < n;
        if !triangles.iter().flatten().all(indexed) || !boundary.iter().all(indexed) {
            return Err(ChartError::Parts("an index past the vertices"));
        }
        let warps = warps
            .into_iter()
            .map(|nodes| warp::Warp::new(equalise::RASTER, nodes))
            .collect::<Option<Vec<_>>>()
            .ok_or(ChartError::Parts("a warp that is not one to one"))?;
        let latent: Vec<DVec2> = harmonic
            .iter()
            .map(|&z| warps.iter().fold(z, |z, w| w.forward(z)))
            .collect();
        let locator = locate::Locator::new(&harmonic, &triangles);
        let near = locate::Locator::new(&latent, &triangles);
        Ok(Chart {
            latent,
            harmonic,
            warps,
            joints,
            triangles,
            boundary,
            locator,
            near,
            poses: std::sync::OnceLock::new(),
            stats,
        })
    }

    /// What building the chart did and took.
    pub fn stats(&self) -> &ChartStats {
        &self.stats
    }

    /// The boundary loop: each vertex's latent (on the square's border) and configuration (on
    /// the piece's boundary), counter-clockwise.
    pub fn boundary(&self) -> impl Iterator<Item = (DVec2, Joints)> + '_ {
        self.boundary
            .iter()
            .map(|&v| (self.latent[v as usize], self.joints[v as usize]))
    }

    /// The chart at `z`; `hints` holds each warp's cell of the last latent mapped.
    fn map_point(&self, z: DVec2, hints: &mut [usize]) -> Joints {
        let h = self
            .warps
            .iter()
            .zip(hints.iter_mut())
            .rev()
            .fold(z, |z, (w, hint)| w.inverse_near(z, hint));
        let found = self
            .near
            .find(z, &self.harmonic, &self.triangles, h)
            .or_else(|| self.locator.locate(&self.harmonic, &self.triangles, h));
        match found {
            Some((t, w)) => {
                let [a, b, c] = self.triangles[t as usize].map(|v| self.joints[v as usize]);
                // The weights sum to 1 only up to rounding: keep the pose within the limits.
                kinematics::clamp_to_limits(a * w[0] + b * w[1] + c * w[2])
            }
            // Only for a latent whose bucket holds no triangle (never, for a mesh that tiles
            // the square): the nearest boundary vertex.
            None => {
                let z = z.clamp(DVec2::ZERO, DVec2::ONE);
                self.boundary()
                    .min_by(|a, b| a.0.distance(z).total_cmp(&b.0.distance(z)))
                    .map_or(Joints::NAN, |(_, q)| q)
            }
        }
    }
}

impl LatentMap for Chart {
    fn map(&self, z: &[DVec2]) -> Vec<Joints> {
        let mut hints = vec![0; self.warps.len()];
        z.iter().map(|&z| self.map_point(z, &mut hints)).collect()
    }

    /// [`FOLLOW_STEP_DEG`]: the chart's image of a latent segment is a curve through its mesh's
    /// triangles, which stay clear of the obstacles where the chord between its ends' images
    /// can cut an obstacle's tip that a latent cell's image bends around.
    fn follow_step_deg(&self) -> Option<f64> {
        Some(FOLLOW_STEP_DEG)
    }

    /// Through the mesh triangle holding `q` in joint space: its barycentric weights in the
    /// harmonic embedding, carried through the warps (the chart's map run backwards); `None`
    /// where no triangle holds `q` (the rim the trim left out, or outside the piece).
    fn preimage(&self, q: Joints) -> Option<DVec2> {
        let (poses, locator) = self.poses.get_or_init(|| {
            let poses: Vec<DVec2> = self
                .joints
                .iter()
                .map(|&q| kinematics::normalize(q))
                .collect();
            let locator = locate::Locator::new(&poses, &self.triangles);
            (poses, locator)
        });
        let p = kinematics::normalize(q);
        if !p.is_finite() {
            return None;
        }
        let (t, w) = locator.find(p, poses, &self.triangles, p)?;
        let [a, b, c] = self.triangles[t as usize].map(|v| self.harmonic[v as usize]);
        let h = a * w[0] + b * w[1] + c * w[2];
        let z = self.warps.iter().fold(h, |z, warp| warp.forward(z));
        Some(z.clamp(DVec2::ZERO, DVec2::ONE))
    }
}

#[cfg(test)]
mod tests;
