//! The guided tour ([`TourStep`]): a bar under the views with the step's text and Back/Next,
//! the view it is about outlined, and what each step sets up (the prediction sketch, the mesh,
//! the replay, the failure scene, adaptation, the chart).

use egui::{RichText, Stroke, Ui};

use super::LatentPlanApp;
use crate::doc::ViewId;
use crate::lesson::TourStep;
use crate::plan::PlannerKind;
use crate::views::Palette;
use crate::views::predict::Prediction;

impl LatentPlanApp {
    /// Opens the tour at `step` and sets the app up for it.
    pub fn enter_step(&mut self, step: TourStep) {
        self.tour = Some(step);
        let doc = &mut self.doc;
        match step {
            TourStep::Workspace => {}
            // The tour shows the generator's map first, and the chart at its end.
            TourStep::Latent => doc.map = crate::pipeline::MapChoice::Generator,
            TourStep::Predict => {
                let p = self.joint.predict.get_or_insert_with(Prediction::default);
                p.revealed = false;
                p.rev += 1;
            }
            TourStep::CSpace => {
                if let Some(p) = &mut self.joint.predict {
                    p.revealed = true;
                    p.rev += 1;
                }
            }
            TourStep::Mapping => self.joint.show_manifold = true,
            TourStep::Plan => {
                self.joint.show_manifold = false;
                doc.set_planner(PlannerKind::LatentAstar);
                doc.replay = None;
                doc.replay_requested = true;
            }
            TourStep::Failure => {
                doc.replay = None;
                doc.replay_requested = false;
                if let Some(scene) = crate::views::gallery::failure_scene() {
                    doc.load(scene);
                }
                doc.map = crate::pipeline::MapChoice::Generator;
                doc.adapt = false;
            }
            TourStep::Adapt => {
                doc.map = crate::pipeline::MapChoice::Generator;
                doc.adapt = true;
            }
            TourStep::Chart => doc.map = crate::pipeline::MapChoice::Chart,
        }
    }

    /// Closes the tour (the sketch goes with it).
    pub fn end_tour(&mut self) {
        self.tour = None;
        self.joint.predict = None;
    }

    /// The tour's bar: the step's title and text, its own controls, Back and Next.
    pub(super) fn tour_bar(&mut self, ui: &mut Ui) {
        let Some(step) = self.tour else {
            return;
        };
        let n = TourStep::ALL.len();
        ui.add_space(4.0);
        ui.horizontal_wrapped(|ui| {
            ui.label(
                RichText::new(format!(
                    "Tour {} of {n}: {}",
                    step.index() + 1,
                    step.title()
                ))
                .strong(),
            );
        });
        ui.label(step.text());
        if step == TourStep::Predict || step == TourStep::CSpace {
            self.prediction_ui(ui);
        }
        ui.horizontal(|ui| {
            let back = ui.add_enabled(step.index() > 0, egui::Button::new("◀ Back"));
            if back.clicked()
                && let Some(prev) = step.index().checked_sub(1).and_then(TourStep::at)
            {
                self.enter_step(prev);
            }
            match TourStep::at(step.index() + 1) {
                Some(next) => {
                    if ui.button("Next ▶").clicked() {
                        self.enter_step(next);
                    }
                }
                None => {
                    if ui.button("Finish").clicked() {
                        self.end_tour();
                    }
                }
            }
            if ui.button("End tour").clicked() {
                self.end_tour();
            }
        });
        ui.add_space(4.0);
    }

    fn prediction_ui(&mut self, ui: &mut Ui) {
        let Some(p) = &mut self.joint.predict else {
            return;
        };
        ui.horizontal_wrapped(|ui| {
            if !p.revealed {
                if ui
                    .button("Reveal")
                    .on_hover_text("Show the exact C-space under your sketch")
                    .clicked()
                {
                    p.revealed = true;
                    p.rev += 1;
                }
                if ui.button("Clear sketch").clicked() {
                    p.clear();
                }
            }
            if p.revealed {
                ui.label(p.score(self.doc.pipe.cspace()).sentence());
            }
        });
    }

    /// Outlines the view the current tour step is about.
    pub(super) fn highlight_tour_view(&self, ctx: &egui::Context) {
        let Some(view) = self.tour.and_then(TourStep::view) else {
            return;
        };
        let rect = match view {
            ViewId::Workspace => self.workspace.last_rect,
            ViewId::Joint => self.joint.last_rect,
            ViewId::Latent => self.latent.last_rect,
        };
        let Some(rect) = rect else {
            return;
        };
        let pal = if ctx.global_style().visuals.dark_mode {
            Palette::DARK
        } else {
            Palette::LIGHT
        };
        let painter = ctx.layer_painter(egui::LayerId::new(
            egui::Order::Foreground,
            egui::Id::unique("tour-highlight"),
        ));
        painter.rect_stroke(
            rect.expand(3.0),
            4.0,
            Stroke::new(3.0, pal.goal),
            egui::StrokeKind::Outside,
        );
    }
}
