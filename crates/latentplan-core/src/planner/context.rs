//! One scene prepared for planning: [`PlanContext`].

use std::cell::{Cell, OnceCell};
use std::sync::Arc;

use super::LatentGrid;
use crate::collision::CollisionChecker;
use crate::cspace::{CSpace, JointGrid};
use crate::latent::LatentMap;
use crate::mask::Mask;

/// The latent map of a context: borrowed for one query, or shared by a context that outlives
/// its caller's borrows (the app keeps one per scene).
#[derive(Clone)]
pub enum MapHandle<'m> {
    /// Borrowed from the caller.
    Borrowed(&'m dyn LatentMap),
    /// Owned with others.
    Shared(Arc<dyn LatentMap + 'm>),
}

impl<'m> MapHandle<'m> {
    fn get(&self) -> &dyn LatentMap {
        match self {
            MapHandle::Borrowed(m) => *m,
            MapHandle::Shared(m) => &**m,
        }
    }
}

impl<'m> From<&'m dyn LatentMap> for MapHandle<'m> {
    fn from(m: &'m dyn LatentMap) -> Self {
        MapHandle::Borrowed(m)
    }
}

impl<'m, M: LatentMap + 'm> From<&'m M> for MapHandle<'m> {
    fn from(m: &'m M) -> Self {
        MapHandle::Borrowed(m)
    }
}

impl<'m> From<Arc<dyn LatentMap + 'm>> for MapHandle<'m> {
    fn from(m: Arc<dyn LatentMap + 'm>) -> Self {
        MapHandle::Shared(m)
    }
}

/// One scene prepared for planning: the exact checker, the latent map, and grids computed on
/// first use (the generated latent grid, per-node clearance and collision, the 1° C-space), or
/// handed in already computed.
///
/// # Example
/// ```
/// use std::sync::Arc;
/// use latentplan_core::{latent::{IdentityMap, LatentMap}, planner::{LatentGrid, PlanContext}, Scene};
/// let mask = Scene::empty().mask();
/// let map: Arc<dyn LatentMap> = Arc::new(IdentityMap);
/// // A context that owns its map, with a grid mapped beforehand (no generator call here).
/// let grid = LatentGrid::generate(&*map, 32);
/// let mut ctx = PlanContext::new(&mask, map.clone());
/// ctx.set_map(map, Some(grid.clone()));
/// assert_eq!(ctx.latent_grid(), &grid);
/// assert!(ctx.node_collides().iter().all(|c| !c));
/// ```
pub struct PlanContext<'m> {
    checker: CollisionChecker,
    map: MapHandle<'m>,
    grid_size: usize,
    latent: OnceCell<LatentGrid>,
    clearance: OnceCell<Vec<Cell<f64>>>,
    node_collides: OnceCell<Vec<bool>>,
    cspace: OnceCell<CSpace>,
}

impl std::fmt::Debug for PlanContext<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PlanContext")
            .field("mask", &self.checker.mask().count())
            .field("grid_size", &self.grid_size)
            .field("latent_ready", &self.latent.get().is_some())
            .field("cspace_ready", &self.cspace.get().is_some())
            .finish_non_exhaustive()
    }
}

impl<'m> PlanContext<'m> {
    /// A scene given by its mask and the generator conditioned on it (or any [`LatentMap`]),
    /// borrowed (`&dyn LatentMap`) or shared (`Arc<dyn LatentMap>`).
    pub fn new(mask: &Mask, map: impl Into<MapHandle<'m>>) -> Self {
        PlanContext {
            checker: CollisionChecker::new(mask),
            map: map.into(),
            grid_size: LatentGrid::PAPER_SIZE,
            latent: OnceCell::new(),
            clearance: OnceCell::new(),
            node_collides: OnceCell::new(),
            cspace: OnceCell::new(),
        }
    }

    /// Uses an `n × n` latent grid instead of the paper's 128 × 128 (`n ≥ 2`).
    pub fn with_grid_size(mut self, n: usize) -> Self {
        self.grid_size = n.max(2);
        self.forget_map();
        self
    }

    /// Uses `cspace`, already computed for this scene, as the 1° C-space.
    ///
    /// # Panics
    /// If `cspace` is not on [`JointGrid::EVALUATION`].
    pub fn with_cspace(self, cspace: CSpace) -> Self {
        assert_eq!(
            cspace.grid,
            JointGrid::EVALUATION,
            "a context's C-space is on the 1° evaluation grid"
        );
        let _ = self.cspace.set(cspace);
        self
    }

    /// Replaces the latent map (the scene stays): what depended on the map is forgotten, and
    /// `grid`, when given, is the new map's latent grid already mapped (its size becomes the
    /// context's grid size).
    pub fn set_map(&mut self, map: impl Into<MapHandle<'m>>, grid: Option<LatentGrid>) {
        self.map = map.into();
        self.forget_map();
        if let Some(grid) = grid {
            self.grid_size = grid.n();
            let _ = self.latent.set(grid);
        }
    }

    /// Takes `collides`, each latent grid node's exact collision as [`PlanContext::node_collides`]
    /// would find it, worked out elsewhere (another thread with this scene's checker); refused
    /// (returns false) unless the grid is mapped, not yet checked, and of that many nodes.
    pub fn set_node_collides(&mut self, collides: Vec<bool>) -> bool {
        let fits = self.latent.get().is_some_and(|g| g.len() == collides.len());
        fits && self.node_collides.set(collides).is_ok()
    }

    fn forget_map(&mut self) {
        self.latent = OnceCell::new();
        self.clearance = OnceCell::new();
        self.node_collides = OnceCell::new();
    }

    /// The exact collision checker of the scene.
    pub fn checker(&self) -> &CollisionChecker {
        &self.checker
    }

    /// The latent map (the generator conditioned on this scene).
    pub fn map(&self) -> &dyn LatentMap {
        self.map.get()
    }

    /// The generated latent grid (one batched generator call on first use).
    pub fn latent_grid(&self) -> &LatentGrid {
        self.latent
            .get_or_init(|| LatentGrid::generate(self.map.get(), self.grid_size))
    }

    /// The latent grid if it has been mapped (no generator call).
    pub fn latent_grid_if_mapped(&self) -> Option<&LatentGrid> {
        self.latent.get()
    }

    /// Clearance of node `k`'s generated configuration (computed per node on first use).
    pub fn node_clearance(&self, k: usize) -> f64 {
        let cells = self
            .clearance
            .get_or_init(|| vec![Cell::new(f64::NAN); self.latent_grid().len()]);
        let c = cells[k].get();
        if !c.is_nan() {
            return c;
        }
        let c = self.checker.clearance(self.latent_grid().theta(k));
        cells[k].set(c);
        c
    }

    /// Whether each node's generated configuration collides or is not a number (all nodes
    /// checked on first use).
    pub fn node_collides(&self) -> &[bool] {
        self.node_collides
            .get_or_init(|| self.latent_grid().collisions(&self.checker))
    }

    /// The true C-space on the 1° evaluation grid (computed on first use).
    pub fn cspace(&self) -> &CSpace {
        self.cspace
            .get_or_init(|| CSpace::compute_with(&self.checker, JointGrid::EVALUATION))
    }
}
