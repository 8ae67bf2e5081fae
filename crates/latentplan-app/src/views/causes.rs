//! *Colour by obstacle*: the C-space obstacles coloured by the obstacle (shape, or group of
//! painted cells) that causes them ([`latentplan_core::cspace::Causes`]), computed a few
//! obstacles a frame, and the hover linking an obstacle in the workspace to its region in joint
//! space and back.

use egui::{Color32, Mesh, Rect, vec2};
use latentplan_core::cspace::{Causes, JointGrid, Region};
use latentplan_core::mask::{COLS, ROWS};
use latentplan_core::scene::Scene;

use super::Canvas;
use crate::platform::now_ms;

/// Colours of the regions, in turn (Tableau's ten, without its gray).
const COLOURS: [Color32; 9] = [
    Color32::from_rgb(78, 121, 167),
    Color32::from_rgb(242, 142, 43),
    Color32::from_rgb(225, 87, 89),
    Color32::from_rgb(118, 183, 178),
    Color32::from_rgb(89, 161, 79),
    Color32::from_rgb(237, 201, 72),
    Color32::from_rgb(176, 122, 161),
    Color32::from_rgb(255, 157, 167),
    Color32::from_rgb(156, 117, 95),
];

/// The colour of region `r`.
pub fn colour(r: usize) -> Color32 {
    COLOURS[r % COLOURS.len()]
}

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

    /// Draws region `r`'s joint-space points over the joint view (the hover's highlight).
    pub fn paint_region(&self, c: &Canvas, r: usize) {
        let grid = self.causes.grid;
        let half = (c.scale() * 0.5 + 0.3).max(1.0);
        let mut mesh = Mesh::default();
        for k in 0..grid.len() {
            if self.causes.cause(k) == Some(r) {
                let at = c.pos(grid.point(k));
                mesh.add_colored_rect(
                    Rect::from_center_size(at, vec2(2.0 * half, 2.0 * half)),
                    colour(r),
                );
            }
        }
        c.painter.add(mesh);
    }
}
