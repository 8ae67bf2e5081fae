//! The guided tour ([`TourStep`]): a bar under the views with the step's text and Back/Next,
//! the view it is about outlined, and what each step sets up (the prediction sketch, the mesh,
//! the replay, the failure scene, adaptation, the chart). The steps' names and numbers in a
//! lesson link are the link's ([`crate::link::lesson`]); what each step says and shows is here.

use egui::{RichText, Stroke, Ui};

use super::LatentPlanApp;
use crate::doc::ViewId;
use crate::link::lesson::TourStep;
use crate::plan::PlannerKind;
use crate::views::Palette;
use crate::views::predict::Prediction;

impl TourStep {
    /// Its title.
    pub fn title(self) -> &'static str {
        match self {
            TourStep::Workspace => "The arm and its world",
            TourStep::Predict => "Predict first",
            TourStep::CSpace => "Its C-space",
            TourStep::Latent => "The latent square",
            TourStep::Mapping => "The mapping",
            TourStep::Plan => "A plan, without collision checks",
            TourStep::Failure => "Where the learned map fails",
            TourStep::Adapt => "Adapting the map to the scene",
            TourStep::Chart => "A chart of the free piece",
        }
    }

    /// What the step says.
    pub fn text(self) -> &'static str {
        match self {
            TourStep::Workspace => {
                "A two-link arm turns about its base (the black square). Its obstacles are \
                 circles, rectangles and painted cells, read as a 32 × 24 mask; the red disk is \
                 a zone the paper's scenes keep free. Drag a tip to move the start or goal arm."
            }
            TourStep::Predict => {
                "Every pose of the arm is one point (θ1, θ2) of the joint-space view. Before it \
                 is shown: sketch with the pointer where you think the poses that hit the \
                 obstacles lie, then press Reveal."
            }
            TourStep::CSpace => {
                "Gray: the poses that collide, the C-space obstacles, checked exactly on a 1° \
                 grid. One disk in the workspace becomes a long curved band here, because \
                 every pose that sweeps a link across it collides."
            }
            TourStep::Latent => {
                "The generator's input is this square, coloured so that each latent can be \
                 followed. Darkened latents are the generator's mistakes: it maps them into a \
                 collision. Everything else should be a free pose."
            }
            TourStep::Mapping => {
                "The colours in the joint view show where each latent lands: the generator \
                 wraps the square around the C-space obstacles. The mesh is the square's grid \
                 bent through the map: crowded lines squeeze latents together, shaded cells \
                 stretch them."
            }
            TourStep::Plan => {
                "A* searches the 128 × 128 latent grid with joint distance as its cost and not \
                 one collision check: the map is meant to be free. Watch the replay in all \
                 three views; the counts say what it cost."
            }
            TourStep::Failure => {
                "Shapes right next to the base, which the training scenes never had: the \
                 shipped map collapses onto poses that collide (the latent view darkens), and \
                 a latent path leaks through the obstacles (the red ×)."
            }
            TourStep::Adapt => {
                "The page fine-tunes a copy of the generator on this scene in the background: \
                 its border freed from the joint box's, regressed toward the scene's exact \
                 chart. Watch the darkened latents give way and the metrics climb. Untick \
                 \"Adapt to this scene\" to compare with the shipped map."
            }
            TourStep::Chart => {
                "Why some latents always land in obstacles: the generator's output squash keeps \
                 the square's border on the joint box's border, so its map wraps the whole box, \
                 obstacles included; training can only thin that cover. Yet each C-space \
                 obstacle of this arm reaches the box's border, so every free piece is a disk, \
                 and a chart of it exists: the square's border laid along the piece's own \
                 boundary. This is that chart (Map: exact chart): no latent darkens, and every \
                 latent path is a free motion."
            }
        }
    }

    /// The view the step is about (drawn highlighted).
    pub fn view(self) -> Option<ViewId> {
        match self {
            TourStep::Workspace => Some(ViewId::Workspace),
            TourStep::Predict | TourStep::CSpace | TourStep::Mapping => Some(ViewId::Joint),
            TourStep::Latent | TourStep::Plan | TourStep::Failure | TourStep::Chart => {
                Some(ViewId::Latent)
            }
            TourStep::Adapt => None,
        }
    }
}

impl LatentPlanApp {
    /// Opens the tour at `step` and sets the app up for it.
    pub fn enter_step(&mut self, step: TourStep) {
        self.tour = Some(step);
        let doc = &mut self.doc;
        match step {
            TourStep::Workspace => {}
            // The tour shows the generator's map first, and the chart at its end.
            TourStep::Latent => doc.options_mut().map = crate::pipeline::MapChoice::Generator,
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
                doc.request_replay(true);
            }
            TourStep::Failure => {
                doc.request_replay(false);
                if let Some(scene) = crate::views::gallery::failure_scene() {
                    doc.load(scene);
                }
                let options = doc.options_mut();
                options.map = crate::pipeline::MapChoice::Generator;
                options.adapt = false;
            }
            TourStep::Adapt => {
                let options = doc.options_mut();
                options.map = crate::pipeline::MapChoice::Generator;
                options.adapt = true;
            }
            TourStep::Chart => doc.options_mut().map = crate::pipeline::MapChoice::Chart,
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
