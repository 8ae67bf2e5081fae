//! The manifold view (after GAN Lab): the bent latent grid ([`Manifold`]) drawn into a view,
//! each cell shaded by how much the map stretches it, outlined where it folds over or lands in
//! collision, and the hovered cell outlined.

use egui::{Color32, Pos2, Shape, Stroke};
use glam::DVec2;
use latentplan_core::kinematics::Joints;

use super::{Canvas, Palette};
use crate::pipeline::manifold::{Cell, Manifold};

impl Manifold {
    /// Draws the grid into a canvas (`to_world` maps a pose to the canvas's world coordinates:
    /// the identity for the joint view, the tip for the workspace); with `cells`, the stretch
    /// shading and the fold and collision outlines too (judged in joint space, so the joint
    /// view draws them and the workspace only the lines).
    pub fn paint(
        &self,
        c: &Canvas,
        pal: &Palette,
        to_world: impl Fn(Joints) -> DVec2,
        cells: bool,
    ) {
        let p = &c.painter;
        let quad = |cell: &Cell| -> Vec<Pos2> {
            cell.corners.iter().map(|q| c.pos(to_world(*q))).collect()
        };
        // Stretched cells, lightly: darker with the log of the stretch.
        for cell in self.cells.iter().filter(|c| cells && !c.folded) {
            let ratio = cell.area / self.mean_area.max(1e-9);
            if ratio > 1.5 {
                let fill = Color32::from_black_alpha((18.0 * ratio.log2().min(3.0)) as u8);
                p.add(Shape::convex_polygon(quad(cell), fill, Stroke::NONE));
            }
        }
        let stroke = Stroke::new(1.0, pal.text.gamma_multiply(0.75));
        for line in &self.lines {
            let pts: Vec<Pos2> = line.iter().map(|q| c.pos(to_world(*q))).collect();
            p.add(Shape::line(pts, stroke));
        }
        // Outlined, not filled, so that the C-space and the colours stay readable.
        for cell in self.cells.iter().filter(|_| cells) {
            let colour = if cell.folded {
                pal.collision
            } else if cell.collides {
                pal.collision.gamma_multiply(0.5)
            } else {
                continue;
            };
            let mut pts = quad(cell);
            pts.push(pts[0]);
            p.add(Shape::line(pts, Stroke::new(1.2, colour)));
        }
    }

    /// Outlines cell `i`'s image (the hovered cell) in `colour`.
    pub fn paint_cell(
        &self,
        c: &Canvas,
        i: usize,
        colour: Color32,
        to_world: impl Fn(Joints) -> DVec2,
    ) {
        let Some(cell) = self.cells.get(i) else {
            return;
        };
        let mut pts: Vec<Pos2> = cell.corners.iter().map(|q| c.pos(to_world(*q))).collect();
        c.painter.add(Shape::convex_polygon(
            pts.clone(),
            colour.gamma_multiply(0.3),
            Stroke::NONE,
        ));
        pts.push(pts[0]);
        c.painter.add(Shape::line(pts, Stroke::new(2.5, colour)));
    }
}
