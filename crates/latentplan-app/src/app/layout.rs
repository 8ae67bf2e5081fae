//! The arrangement of the three views and the side panel: the layout solver, columns and
//! view titles.

use egui::{Rect, RichText, Ui, Vec2, vec2};

use crate::views::export::ExportAction;

use super::LatentPlanApp;

impl LatentPlanApp {
    /// The three views: in a row, or the workspace beside the other two stacked, whichever
    /// shows them larger; all stacked on a narrow screen.
    pub(super) fn views(&mut self, ui: &mut Ui, narrow: bool) {
        let avail = ui.available_size();
        let top = ui.cursor().min;
        match view_layout(avail, narrow) {
            Layout::Row(h) => {
                ui.horizontal_top(|ui| {
                    ui.spacing_mut().item_spacing.x = GAP;
                    column(ui, ASPECTS[0] * h, |ui, w| {
                        self.workspace_box(ui, vec2(w, h))
                    });
                    column(ui, ASPECTS[1] * h, |ui, w| {
                        self.joint_box(ui, vec2(w, h), narrow)
                    });
                    column(ui, ASPECTS[2] * h, |ui, w| self.latent_box(ui, vec2(w, h)));
                });
            }
            Layout::Columns(a, w_right) => {
                ui.horizontal_top(|ui| {
                    ui.spacing_mut().item_spacing.x = GAP;
                    column(ui, ASPECTS[0] * a, |ui, w| {
                        self.workspace_box(ui, vec2(w, a))
                    });
                    column(ui, w_right, |ui, w| {
                        self.joint_box(ui, vec2(w, w / ASPECTS[1]), narrow);
                        ui.add_space(GAP);
                        self.latent_box(ui, vec2(w, w));
                    });
                });
            }
            Layout::Stacked => {
                // A free gutter on the right, so that a finger can scroll past the canvases.
                let max = vec2(
                    avail.x - 36.0,
                    (ui.ctx().content_rect().height() * 0.7).max(240.0),
                );
                self.workspace_box(ui, max);
                ui.add_space(GAP);
                self.joint_box(ui, max, narrow);
                ui.add_space(GAP);
                self.latent_box(ui, max);
            }
        }
        self.views_rect = Rect::from_min_max(top, ui.min_rect().max);
    }

    pub(super) fn workspace_box(&mut self, ui: &mut Ui, max: Vec2) {
        title_row(
            ui,
            "Workspace (xy)",
            "The arm, the obstacles and the mask cells they occupy; the red disk is the keep-out zone. Draw and drag obstacles with the tools; drag a tip to move the start or goal.",
            |_| {},
        );
        self.workspace.ui(ui, &mut self.doc, max);
    }

    pub(super) fn joint_box(&mut self, ui: &mut Ui, max: Vec2, narrow: bool) {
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
                if !narrow {
                    ui.checkbox(&mut joint.show_manifold, "mesh")
                        .on_hover_text(format!(
                            "The latent square's {n} × {n} grid drawn through the map: where its lines \
                             crowd, the map squeezes latents together; shaded cells are stretched \
                             (a short latent step, a long joint move); cells outlined red fold over \
                             (their image turned the other way round), faint red ones land in \
                             collision.",
                            n = crate::views::manifold::CELLS
                        ));
                }
                ui.checkbox(&mut joint.show_generated, "generated")
                    .on_hover_text("Colour the configurations the generator makes by their latent");
            },
        );
        self.joint.ui(ui, &mut self.doc, max);
    }

    pub(super) fn latent_box(&mut self, ui: &mut Ui, max: Vec2) {
        let latent = &mut self.latent;
        title_row(
            ui,
            "Latent space (z1 × z2)",
            "The generator's input square under a 2-D colour map. A path drawn here becomes the joint path. Darkened: latents the generator maps into a collision (its mistakes). Drag the start or goal.",
            |ui| {
                ui.checkbox(&mut latent.show_grid, "grid")
                    .on_hover_text("Show the A* grid over the latent square");
                ui.checkbox(&mut latent.show_failures, "failures")
                    .on_hover_text("Darken latents whose configuration collides");
            },
        );
        self.latent.ui(ui, &mut self.doc, max);
    }

    pub(super) fn controls(&mut self, ui: &mut Ui) -> Option<ExportAction> {
        let mut action = None;
        egui::CollapsingHeader::new(RichText::new("Planning").strong())
            .default_open(true)
            .show(ui, |ui| {
                self.planning.ui(ui, &mut self.doc);
            });
        egui::CollapsingHeader::new(RichText::new("Metrics").strong())
            .default_open(true)
            .show(ui, |ui| {
                self.metrics.adapt_ui(ui, &mut self.doc);
                self.metrics.ui(ui, &self.doc, self.frame_ms);
            });
        egui::CollapsingHeader::new(RichText::new("Gallery: where the map fails").strong())
            .default_open(false)
            .show(ui, |ui| self.gallery.ui(ui, &mut self.doc));
        egui::CollapsingHeader::new(RichText::new("Share & export").strong())
            .default_open(true)
            .show(ui, |ui| {
                action = self.export.ui(ui, &mut self.doc);
            });
        let teach = egui::CollapsingHeader::new(RichText::new("How it works").strong())
            .open(Some(self.state.teach_open))
            .show(ui, |ui| self.teach.ui(ui));
        if teach.header_response.clicked() {
            self.state.teach_open = !self.state.teach_open;
        }
        action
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
    /// One above the other.
    Stacked,
}

pub(super) fn view_layout(avail: Vec2, narrow: bool) -> Layout {
    if narrow {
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
