//! The arrangement of the three views and the side panel: the layout solver, columns and
//! view titles.

use egui::{Rect, RichText, Ui, Vec2, vec2};

use crate::link::lesson::Panel;
use crate::views::export::ExportAction;
use crate::views::section::{CanvasView as _, Open, Section};

use super::LatentPlanApp;

impl LatentPlanApp {
    /// The three views: in a row, or the workspace beside the other two stacked, whichever
    /// shows them larger; on a narrow screen the workspace and the latent square side by side
    /// over the joint space, sized so that all three fit the screen (stacked, to scroll
    /// through, only where even that is too small).
    pub(super) fn views(&mut self, ui: &mut Ui, narrow: bool) {
        let top = ui.cursor().min;
        // Inside the central scroll area the available height is unbounded: what is visible
        // is the clip rectangle below the cursor.
        let avail = vec2(ui.available_width(), ui.clip_rect().max.y - top.y);
        let chosen = view_layout(avail, narrow);
        self.view_layout = (chosen, avail);
        match chosen {
            Layout::Row(h) => {
                ui.horizontal_top(|ui| {
                    ui.spacing_mut().item_spacing.x = GAP;
                    column(ui, ASPECTS[0] * h, |ui, w| {
                        self.workspace_box(ui, vec2(w, h), narrow)
                    });
                    column(ui, ASPECTS[1] * h, |ui, w| {
                        self.joint_box(ui, vec2(w, h), narrow)
                    });
                    column(ui, ASPECTS[2] * h, |ui, w| {
                        self.latent_box(ui, vec2(w, h), narrow)
                    });
                });
            }
            Layout::Columns(a, w_right) => {
                ui.horizontal_top(|ui| {
                    ui.spacing_mut().item_spacing.x = GAP;
                    column(ui, ASPECTS[0] * a, |ui, w| {
                        self.workspace_box(ui, vec2(w, a), narrow)
                    });
                    column(ui, w_right, |ui, w| {
                        self.joint_box(ui, vec2(w, w / ASPECTS[1]), narrow);
                        ui.add_space(GAP);
                        self.latent_box(ui, vec2(w, w), narrow);
                    });
                });
            }
            Layout::Narrow { row, joint } => {
                ui.horizontal_top(|ui| {
                    ui.spacing_mut().item_spacing.x = GAP;
                    column(ui, ASPECTS[0] * row, |ui, w| {
                        self.workspace_box(ui, vec2(w, row), narrow)
                    });
                    column(ui, ASPECTS[2] * row, |ui, w| {
                        self.latent_box(ui, vec2(w, row), narrow)
                    });
                });
                ui.add_space(GAP);
                column(ui, joint, |ui, w| {
                    self.joint_box(ui, vec2(w, w / ASPECTS[1]), narrow)
                });
            }
            Layout::Stacked => {
                let max = vec2(
                    avail.x - GUTTER,
                    (ui.ctx().content_rect().height() * 0.7).max(240.0),
                );
                self.workspace_box(ui, max, narrow);
                ui.add_space(GAP);
                self.joint_box(ui, max, narrow);
                ui.add_space(GAP);
                self.latent_box(ui, max, narrow);
            }
        }
        self.views_rect = Rect::from_min_max(top, ui.min_rect().max);
    }

    pub(super) fn workspace_box(&mut self, ui: &mut Ui, max: Vec2, narrow: bool) {
        title_row(
            ui,
            if narrow {
                "Workspace"
            } else {
                "Workspace (xy)"
            },
            "The arm, the obstacles and the mask cells they occupy; the red disk is the keep-out zone. Draw and drag obstacles with the tools; drag a tip to move the start or goal.",
            |_| {},
        );
        self.workspace.ui(ui, &mut self.doc, max);
    }

    pub(super) fn joint_box(&mut self, ui: &mut Ui, max: Vec2, narrow: bool) {
        let hide_mesh = self.lesson.hides(Panel::Mesh);
        let joint = &mut self.joint;
        title_row(
            ui,
            if narrow {
                "Joint space"
            } else {
                "Joint space (θ1 × θ2)"
            },
            "Every arm pose is a point here. Gray: poses that collide (exact, 1° grid). Colours: the poses the generator makes, coloured by their latent as in the latent square (the paper's Fig. 4); dimmed where they collide. Drag the start or goal.",
            |ui| {
                // On a phone the title would lose its words to a third control.
                if !narrow && !hide_mesh {
                    ui.checkbox(&mut joint.show_manifold, "mesh")
                        .on_hover_text(format!(
                            "The latent square's {n} × {n} grid drawn through the map: where its lines \
                             crowd, the map squeezes latents together; shaded cells are stretched \
                             (a short latent step, a long joint move); cells outlined red fold over \
                             (their image turned the other way round), faint red ones land in \
                             collision.",
                            n = crate::pipeline::manifold::CELLS
                        ));
                }
                if !narrow {
                    let mut on = self.doc.colour_by_obstacle();
                    ui.checkbox(&mut on, "by obstacle").on_hover_text(
                        "Colour each C-space obstacle by the obstacle that causes it (each shape, \
                             and each group of painted cells, computed alone); hover one in either \
                             view to light up the other",
                    );
                    self.doc.set_colour_by_obstacle(on);
                }
                ui.checkbox(&mut joint.show_generated, "generated")
                    .on_hover_text("Colour the configurations the generator makes by their latent");
            },
        );
        self.joint.ui(ui, &mut self.doc, max);
    }

    pub(super) fn latent_box(&mut self, ui: &mut Ui, max: Vec2, narrow: bool) {
        let latent = &mut self.latent;
        title_row(
            ui,
            if narrow {
                "Latent space"
            } else {
                "Latent space (z1 × z2)"
            },
            "The generator's input square under a 2-D colour map. A path drawn here becomes the joint path. Darkened: latents the generator maps into a collision (its mistakes). Drag the start or goal.",
            |ui| {
                // On a phone the square is narrow: the grid stays as it was set.
                if !narrow {
                    ui.checkbox(&mut latent.show_grid, "grid")
                        .on_hover_text("Show the A* grid over the latent square");
                }
                ui.checkbox(&mut latent.show_failures, "failures")
                    .on_hover_text("Darken latents whose configuration collides");
            },
        );
        self.latent.ui(ui, &mut self.doc, max);
    }

    pub(super) fn controls(&mut self, ui: &mut Ui) -> Option<ExportAction> {
        if ui.ctx().content_rect().width() < super::NARROW {
            // The view options the narrow views' title rows leave out.
            ui.horizontal_wrapped(|ui| {
                ui.label("Views:");
                if !self.lesson.hides(Panel::Mesh) {
                    ui.checkbox(&mut self.joint.show_manifold, "mesh");
                }
                let mut on = self.doc.colour_by_obstacle();
                ui.checkbox(&mut on, "by obstacle");
                self.doc.set_colour_by_obstacle(on);
                ui.checkbox(&mut self.latent.show_grid, "grid");
            });
        }
        self.sections.metrics.frame_ms = self.telemetry.frame_ms;
        let Self {
            doc,
            lesson,
            state,
            sections,
            ..
        } = self;
        let mut all = sections.all();
        let mut rest = &mut all[..];
        while let Some(first) = rest.first() {
            // Neighbours under the same title share one header.
            let title = first.header(lesson).title;
            let n = rest
                .iter()
                .take_while(|s| s.header(lesson).title == title)
                .count();
            let (group, tail) = std::mem::take(&mut rest).split_at_mut(n);
            rest = tail;
            let mut shown: Vec<&mut dyn Section> = group
                .iter_mut()
                .filter(|s| !lesson.hides(s.panel()))
                .map(|s| &mut **s)
                .collect();
            let Some(open) = shown
                .iter()
                .map(|s| s.header(lesson))
                .find(|h| h.leads)
                .map(|h| h.open)
            else {
                // Nothing that brings the header along: the rest shown bare.
                for s in shown {
                    s.ui(ui, doc);
                    gap(ui, s.space_after());
                }
                continue;
            };
            let header = egui::CollapsingHeader::new(RichText::new(title).strong());
            let header = match open {
                Open::Initially(open) => header.default_open(open),
                Open::Setting => header.open(Some(state.teach_open)),
            };
            let response = header.show(ui, |ui| {
                for s in &mut shown {
                    s.ui(ui, doc);
                    gap(ui, s.space_after());
                }
            });
            if open == Open::Setting && response.header_response.clicked() {
                state.teach_open = !state.teach_open;
            }
        }
        self.sections.export.action.take()
    }
}

pub(super) const GAP: f32 = 10.0;
/// Height of a view's title row.
pub(super) const TITLE_H: f32 = 26.0;
/// Canvas width per unit height: workspace 3:4, joint space 181:146, latent square 1:1.
pub(super) const ASPECTS: [f32; 3] = [0.75, 181.0 / 146.0, 1.0];

/// How the three views are arranged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Layout {
    /// Side by side, canvases of this height.
    Row(f32),
    /// Workspace of this height on the left; joint and latent stacked on the right, this wide.
    Columns(f32, f32),
    /// A narrow screen: the workspace and the latent square side by side, canvases `row`
    /// high, over the joint space `joint` wide.
    Narrow {
        /// Canvas height of the first row.
        row: f32,
        /// Canvas width of the joint space.
        joint: f32,
    },
    /// One above the other (a narrow screen too short for [`Layout::Narrow`]).
    Stacked,
}

/// The narrowest canvas [`Layout::Narrow`] draws before it gives way to [`Layout::Stacked`].
const NARROW_MIN: f32 = 140.0;
/// A free gutter on the right of the narrow layouts, so that a finger can scroll past the
/// canvases.
pub(super) const GUTTER: f32 = 24.0;

/// The arrangement for `avail`, the width of the central area and the height visible below
/// the cursor.
pub(super) fn view_layout(avail: Vec2, narrow: bool) -> Layout {
    if narrow {
        let width = avail.x - GUTTER;
        // The first row as wide as the screen allows; the joint space gets the height left
        // (two title rows and a gap go to text), no wider than the screen.
        let row = (width - GAP) / (ASPECTS[0] + ASPECTS[2]);
        let below = avail.y - row - 2.0 * TITLE_H - GAP;
        let joint = width.min(below * ASPECTS[1]);
        if row >= NARROW_MIN && joint >= NARROW_MIN * ASPECTS[1] {
            return Layout::Narrow { row, joint };
        }
        return Layout::Stacked;
    }
    let sum: f32 = ASPECTS.iter().sum();
    let row = ((avail.x - 2.0 * GAP) / sum).min(avail.y - TITLE_H);
    let k = 1.0 / ASPECTS[1] + 1.0;
    let a = (avail.y - TITLE_H).min((avail.x - GAP + (TITLE_H + GAP) / k) / (ASPECTS[0] + 1.0 / k));
    let right = (a - TITLE_H - GAP) / k;
    let area_row = row * row * sum;
    let area_cols = a * a * ASPECTS[0] + right * right * k;
    if row < 200.0 && a < 260.0 {
        Layout::Stacked
    } else if area_cols > area_row {
        Layout::Columns(a, right)
    } else {
        Layout::Row(row)
    }
}

/// Room below a section, where it asks for some.
fn gap(ui: &mut Ui, space: f32) {
    if space > 0.0 {
        ui.add_space(space);
    }
}

/// A fixed-width column.
pub(super) fn column(ui: &mut Ui, width: f32, add: impl FnOnce(&mut Ui, f32)) {
    ui.allocate_ui_with_layout(
        vec2(width, ui.available_height()),
        egui::Layout::top_down(egui::Align::Min),
        |ui| {
            ui.set_width(width);
            add(ui, width);
        },
    );
}

/// A view's title (truncated to fit, its explanation on hover) with controls on the right.
pub(super) fn title_row(ui: &mut Ui, title: &str, hint: &str, controls: impl FnOnce(&mut Ui)) {
    ui.allocate_ui_with_layout(
        vec2(ui.available_width(), TITLE_H - 6.0),
        egui::Layout::right_to_left(egui::Align::Center),
        |ui| {
            controls(ui);
            ui.with_layout(egui::Layout::left_to_right(egui::Align::Center), |ui| {
                ui.add(egui::Label::new(RichText::new(title).strong()).truncate())
                    .on_hover_text(hint);
            });
        },
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The height the narrow layout's three views take: two rows of canvases and titles.
    fn narrow_height(row: f32, joint: f32) -> f32 {
        row + joint / ASPECTS[1] + 2.0 * TITLE_H + GAP
    }

    #[test]
    fn a_phone_shows_all_three_views_without_scrolling() {
        // A 390 × 844 phone below a three-row toolbar.
        let avail = vec2(374.0, 700.0);
        let Layout::Narrow { row, joint } = view_layout(avail, true) else {
            panic!(
                "a phone should get the narrow layout: {:?}",
                view_layout(avail, true)
            );
        };
        let width = avail.x - GUTTER;
        assert!((ASPECTS[0] + ASPECTS[2]) * row + GAP <= width + 1e-3);
        assert!(joint <= width + 1e-3);
        assert!(narrow_height(row, joint) <= avail.y, "{row} {joint}");
        assert!(
            row > 180.0 && joint > 300.0,
            "canvases as large as the width allows: {row} {joint}"
        );
    }

    #[test]
    fn a_short_narrow_screen_fits_the_joint_space_to_the_height_or_stacks() {
        let avail = vec2(374.0, 480.0);
        let Layout::Narrow { row, joint } = view_layout(avail, true) else {
            panic!("still narrow: {:?}", view_layout(avail, true));
        };
        assert!(narrow_height(row, joint) <= avail.y + 1e-3);
        assert!(
            joint < avail.x - GUTTER,
            "the joint space gives way to the height"
        );
        assert_eq!(view_layout(vec2(374.0, 300.0), true), Layout::Stacked);
        assert_eq!(view_layout(vec2(200.0, 900.0), true), Layout::Stacked);
    }

    #[test]
    fn a_wide_window_puts_the_views_side_by_side() {
        assert!(matches!(
            view_layout(vec2(1100.0, 700.0), false),
            Layout::Row(_) | Layout::Columns(..)
        ));
    }
}
