//! Which obstacle makes each C-space obstacle point collide ([`Causes`]): a scene's obstacles
//! split into [`Region`]s (each shape, and each 4-connected group of painted cells that no
//! shape covers), each region's own C-space, and for every grid point the first region it
//! collides with.
//!
//! The regions' masks together are the scene's mask, and the collision check is against
//! occupied cells, so every point that collides in the scene collides with at least one region:
//! every C-space obstacle point gets a cause.
//!
//! # Example
//! ```
//! use latentplan_core::cspace::{CSpace, Causes, JointGrid};
//! use latentplan_core::Scene;
//! let scene = Scene::from_json(r#"{"version": 1, "obstacles": [
//!     {"circle": {"center": [1.5, 0.5], "radius": 0.2}},
//!     {"rect": {"min": [0.3, -1.6], "max": [0.6, -1.2]}}]}"#).expect("a valid scene");
//! let grid = JointGrid::new(5.0).expect("a valid step");
//! let mut causes = Causes::new(&scene, grid);
//! while !causes.advance() {}
//! let all = CSpace::compute(&scene.mask(), grid);
//! for (k, collides) in all.collides.iter().enumerate() {
//!     assert_eq!(*collides, causes.cause(k).is_some());
//! }
//! ```

use super::{CSpace, JointGrid};
use crate::mask::{COLS, Mask, ROWS};
use crate::scene::Scene;

/// An obstacle of a scene as the C-space colouring sees it.
#[derive(Debug, Clone, PartialEq)]
pub enum Region {
    /// Shape `i` of the scene's obstacles.
    Shape(usize),
    /// Painted cells (row, column) no shape covers, 4-connected.
    Cells(Vec<(usize, usize)>),
}

impl Region {
    /// The scene's regions: its shapes in order, then its painted cells' groups.
    pub fn of(scene: &Scene) -> Vec<Region> {
        let mut regions: Vec<Region> = (0..scene.obstacles.len()).map(Region::Shape).collect();
        let mut shapes = Mask::EMPTY;
        for s in &scene.obstacles {
            shapes.paint_shape(s);
        }
        let mut painted = Mask::EMPTY;
        for &(r, c) in &scene.cells {
            if r < ROWS && c < COLS && !shapes.get(r, c) {
                painted.set(r, c, true);
            }
        }
        let mut seen = Mask::EMPTY;
        for (r, c) in painted.occupied() {
            if seen.get(r, c) {
                continue;
            }
            let mut group = Vec::new();
            let mut stack = vec![(r, c)];
            seen.set(r, c, true);
            while let Some((r, c)) = stack.pop() {
                group.push((r, c));
                let next = [
                    (r.wrapping_sub(1), c),
                    (r + 1, c),
                    (r, c.wrapping_sub(1)),
                    (r, c + 1),
                ];
                for (a, b) in next {
                    if a < ROWS && b < COLS && painted.get(a, b) && !seen.get(a, b) {
                        seen.set(a, b, true);
                        stack.push((a, b));
                    }
                }
            }
            group.sort_unstable();
            regions.push(Region::Cells(group));
        }
        regions
    }

    /// The region's own mask.
    pub fn mask(&self, scene: &Scene) -> Mask {
        match self {
            Region::Shape(i) => scene.obstacles.get(*i).map_or(Mask::EMPTY, Mask::of_shape),
            Region::Cells(cells) => {
                let mut m = Mask::EMPTY;
                for &(r, c) in cells {
                    m.set(r, c, true);
                }
                m
            }
        }
    }
}

/// For each point of a joint grid, the first region it collides with; computed a region at a
/// time ([`Causes::advance`]).
#[derive(Debug, Clone)]
pub struct Causes {
    scene: Scene,
    /// The regions, in the order they are tried.
    pub regions: Vec<Region>,
    /// The grid.
    pub grid: JointGrid,
    cause: Vec<u16>,
    next: usize,
}

/// No cause: the point is free (or its region is not computed yet).
const NONE: u16 = u16::MAX;

impl Causes {
    /// The causes of `scene`'s C-space on `grid`, none computed yet.
    pub fn new(scene: &Scene, grid: JointGrid) -> Causes {
        Causes {
            regions: Region::of(scene),
            scene: scene.clone(),
            grid,
            cause: vec![NONE; grid.len()],
            next: 0,
        }
    }

    /// Computes the next region's C-space; returns whether every region is done.
    pub fn advance(&mut self) -> bool {
        if let Some(region) = self.regions.get(self.next) {
            let cs = CSpace::compute(&region.mask(&self.scene), self.grid);
            let id = u16::try_from(self.next).unwrap_or(NONE - 1);
            for (c, hit) in self.cause.iter_mut().zip(&cs.collides) {
                if *hit && *c == NONE {
                    *c = id;
                }
            }
            self.next += 1;
        }
        self.is_done()
    }

    /// Whether every region is computed.
    pub fn is_done(&self) -> bool {
        self.next >= self.regions.len()
    }

    /// Regions computed so far.
    pub fn done(&self) -> usize {
        self.next
    }

    /// The region grid point `k` first collides with, if any (among those computed).
    pub fn cause(&self, k: usize) -> Option<usize> {
        self.cause
            .get(k)
            .filter(|c| **c != NONE)
            .map(|c| usize::from(*c))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn painted_cells_group_by_touch_and_shapes_come_first() {
        let scene = Scene::from_json(
            r#"{"version": 1, "obstacles": [{"circle": {"center": [1.5, 0.5], "radius": 0.2}}],
                "cells": [[2, 3], [2, 4], [3, 4], [10, 10], [30, 20]]}"#,
        )
        .expect("valid");
        let regions = Region::of(&scene);
        assert_eq!(regions[0], Region::Shape(0));
        assert_eq!(regions.len(), 4, "{regions:?}");
        assert_eq!(regions[1], Region::Cells(vec![(2, 3), (2, 4), (3, 4)]));
        let union = regions
            .iter()
            .fold(Mask::EMPTY, |m, r| m.union(&r.mask(&scene)));
        assert_eq!(union, scene.mask(), "the regions make up the mask");
    }

    #[test]
    fn every_colliding_point_has_a_cause_and_each_region_some() {
        let scene = Scene::from_json(
            r#"{"version": 1, "obstacles": [
                {"circle": {"center": [1.5, 0.5], "radius": 0.2}},
                {"rect": {"min": [0.3, -1.6], "max": [0.6, -1.2]}}],
                "cells": [[5, 16]]}"#,
        )
        .expect("valid");
        let grid = JointGrid::new(2.0).expect("valid");
        let mut c = Causes::new(&scene, grid);
        assert!(!c.is_done() && c.cause(0).is_none());
        let mut calls = 0;
        while !c.advance() {
            calls += 1;
        }
        assert_eq!(calls + 1, c.regions.len());
        let all = CSpace::compute(&scene.mask(), grid);
        let mut per_region = vec![0; c.regions.len()];
        for (k, hit) in all.collides.iter().enumerate() {
            assert_eq!(*hit, c.cause(k).is_some(), "point {k}");
            if let Some(r) = c.cause(k) {
                per_region[r] += 1;
            }
        }
        assert!(per_region.iter().all(|n| *n > 0), "{per_region:?}");
    }
}
