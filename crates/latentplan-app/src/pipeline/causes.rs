//! The causes of the C-space obstacles for *colour by obstacle*: each obstacle's (shape's, or
//! group of painted cells') region of joint space ([`latentplan_core::cspace::Causes`]),
//! computed a few obstacles a frame, and the region of each shape and mask cell, for the hover
//! linking an obstacle in the workspace to its region in joint space and back. The views colour
//! them ([`crate::views::causes`]).

use latentplan_core::cspace::{Causes, JointGrid, Region};
use latentplan_core::mask::{COLS, ROWS};
use latentplan_core::scene::Scene;

use crate::platform::now_ms;

/// The causes of the current scene's C-space, recomputed when the scene changes.
#[derive(Debug, Clone)]
pub struct ObstacleColours {
    /// The scene's C-space revision they are for.
    pub key: u64,
    /// The causes so far.
    pub causes: Causes,
    /// The region of each mask cell (row-major; `None`: free): a cell under several shapes
    /// belongs to the first.
    cells: Vec<Option<usize>>,
}

impl ObstacleColours {
    /// Starts over for `scene` (revision `key`) where it changed, then computes regions for
    /// about `budget_ms` (one at least); returns whether more frames have work.
    pub fn update(
        this: &mut Option<ObstacleColours>,
        scene: &Scene,
        key: u64,
        budget_ms: f64,
    ) -> bool {
        if this.as_ref().is_none_or(|c| c.key != key) {
            let causes = Causes::new(scene, JointGrid::EVALUATION);
            let mut cells = vec![None; ROWS * COLS];
            for (r, region) in causes.regions.iter().enumerate() {
                for (row, col) in region.mask(scene).occupied() {
                    cells[row * COLS + col].get_or_insert(r);
                }
            }
            *this = Some(ObstacleColours { key, causes, cells });
        }
        let Some(c) = this else {
            return false;
        };
        let t = now_ms();
        while !c.causes.advance() {
            if now_ms() - t >= budget_ms {
                return true;
            }
        }
        false
    }

    /// The region of shape `i` (the shapes are the first regions, in order: `Region::of`).
    pub fn region_of_shape(&self, i: usize) -> Option<usize> {
        matches!(self.causes.regions.get(i), Some(Region::Shape(j)) if *j == i).then_some(i)
    }

    /// The region of mask cell `(row, col)` (a shape's, or a group of painted cells').
    pub fn region_of_cell(&self, (row, col): (usize, usize)) -> Option<usize> {
        (row < ROWS && col < COLS)
            .then(|| self.cells[row * COLS + col])
            .flatten()
    }

    /// A short name of region `r` for the hover text.
    pub fn name(&self, r: usize) -> String {
        match self.causes.regions.get(r) {
            Some(Region::Shape(i)) => format!("shape {}", i + 1),
            Some(Region::Cells(c)) => format!(
                "{} painted cell{}",
                c.len(),
                if c.len() == 1 { "" } else { "s" }
            ),
            None => "an obstacle".to_owned(),
        }
    }
}
