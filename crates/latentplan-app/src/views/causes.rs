//! *Colour by obstacle*: the colour of each obstacle's region of joint space
//! ([`ObstacleColours`]), and the hovered region drawn over the joint view.

use egui::{Color32, Mesh, Rect, vec2};

use super::Canvas;
use crate::pipeline::causes::ObstacleColours;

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

impl ObstacleColours {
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
