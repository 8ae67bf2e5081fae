//! The failure gallery: built-in scenes of the wild family where the shipped generator fails,
//! one click each; the metrics then show the shipped map scored and adapted to the scene.

use egui::{RichText, Ui};
use latentplan_core::Scene;
use latentplan_core::wild::{self, WildKind};

use super::section::{Header, Open, Section};
use crate::doc::{Doc, Level};
use crate::link::lesson::{Lesson, Panel};
use crate::pipeline::Adaptation;

/// The seed of the wild scenes the gallery shows (the one `examples/wild/` was written with).
const SEED: u64 = 2020;

/// Wild scenes of seed 2020 on which `latentplan bench adapt` measured the shipped map at its
/// worst (coverage of the free piece or free latent edges near zero), one per kind.
const ENTRIES: [usize; 5] = [2, 25, 24, 28, 16];

/// What goes wrong on a scene of `kind`, in a learner's words.
fn caption(kind: WildKind) -> &'static str {
    match kind {
        WildKind::NearBase => {
            "Shapes right next to the base. The paper's scenes keep a disk around the base free, \
             so the generator has never seen one here: its map collapses onto poses that collide."
        }
        WildKind::Clutter => {
            "Many small obstacles, where the paper's scenes have at most four: the map leaks \
             into the obstacles between them."
        }
        WildKind::Pieces => {
            "Obstacles on the elbow's circle cut the free space into pieces: the map covers \
             little of the piece that holds start and goal."
        }
        WildKind::Passage => {
            "A long wall with a narrow gap: the free space is joined only through a thin \
             passage, which the map must thread."
        }
        WildKind::Walls => {
            "Walls painted cell by cell instead of drawn as shapes: neighbouring latents jump \
             across the thin obstacles they make."
        }
    }
}

/// A short title for `kind`.
fn title(kind: WildKind) -> &'static str {
    match kind {
        WildKind::NearBase => "Next to the base",
        WildKind::Clutter => "Clutter",
        WildKind::Pieces => "Free space in pieces",
        WildKind::Passage => "A narrow passage",
        WildKind::Walls => "Painted walls",
    }
}

/// The tour's failure scene: the first entry (shapes next to the base), with its start and
/// goal.
pub fn failure_scene() -> Option<Scene> {
    wild::with_query(wild::scene(SEED, ENTRIES[0]), SEED)
}

/// The gallery panel.
#[derive(Debug, Default)]
pub struct GalleryView {
    /// The entry last loaded and the scene it loaded (to tell whether it is still shown).
    loaded: Option<(usize, Scene)>,
}

impl GalleryView {
    /// Shows the panel; a click loads an entry's scene, with a start and goal that need
    /// planning, and turns adaptation on.
    fn panel_ui(&mut self, ui: &mut Ui, doc: &mut Doc) {
        ui.weak(
            "Scenes unlike the training set, where the shipped map fails. Load one and watch \
             the latent view and the metrics: the shipped map is scored first, then adapted to \
             the scene. Untick \"Adapt to this scene\" to see the shipped map again.",
        );
        let shown = self
            .loaded
            .as_ref()
            .filter(|(_, scene)| *scene == doc.full_scene())
            .map(|(i, _)| *i);
        for index in ENTRIES {
            let kind = WildKind::of(index);
            ui.horizontal_wrapped(|ui| {
                let label = RichText::new(title(kind));
                let clicked = ui
                    .selectable_label(shown == Some(index), label)
                    .on_hover_text(format!(
                        "{} (wild scene {} of seed {SEED}: examples/wild/{})",
                        caption(kind),
                        index,
                        wild::file_name(index)
                    ))
                    .clicked();
                if clicked {
                    self.load(index, doc);
                }
            });
            if shown == Some(index) {
                ui.label(caption(kind));
                if let Adaptation::Done { choice, .. } = doc.pipe.adaptation {
                    let (s, a) = (choice.shipped, choice.adapted);
                    ui.weak(format!(
                        "Free latent edges {:.0} % → {:.0} %, coverage of the free piece {:.0} % → {:.0} % (shipped → adapted); {} kept.",
                        100.0 * s.edge_precision,
                        100.0 * a.edge_precision,
                        100.0 * s.coverage,
                        100.0 * a.coverage,
                        if choice.keeps_adapted() { "the adapted map" } else { "the shipped map" }
                    ));
                }
            }
        }
    }

    fn load(&mut self, index: usize, doc: &mut Doc) {
        match wild::with_query(wild::scene(SEED, index), SEED) {
            Some(scene) => {
                doc.load(scene);
                // The gallery shows where the generator's map fails, and what adapting does.
                *doc.options_mut() = crate::doc::Options {
                    map: crate::pipeline::MapChoice::Generator,
                    adapt: true,
                    ..doc.options()
                };
                self.loaded = Some((index, doc.full_scene()));
                doc.notify(
                    Level::Info,
                    format!(
                        "loaded the gallery scene \"{}\"",
                        title(WildKind::of(index))
                    ),
                );
            }
            None => doc.notify(
                Level::Error,
                format!("gallery scene {index} has no connected start and goal"),
            ),
        }
    }
}

impl Section for GalleryView {
    fn name(&self) -> &'static str {
        "gallery"
    }

    fn panel(&self) -> Panel {
        Panel::Gallery
    }

    fn header(&self, _: &Lesson) -> Header {
        Header::new("Gallery: where the map fails", Open::Initially(false))
    }

    fn ui(&mut self, ui: &mut Ui, doc: &mut Doc) {
        self.panel_ui(ui, doc);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_entry_loads_with_a_start_and_goal_and_is_recognised_as_shown() {
        let mut doc = Doc::new(crate::pipeline::Pipeline::new(
            latentplan_core::model::MapSource::Identity,
        ));
        doc.options_mut().adapt = false;
        let mut gallery = GalleryView::default();
        for index in ENTRIES {
            gallery.load(index, &mut doc);
            let scene = doc.full_scene();
            assert_eq!(scene.obstacles, wild::scene(SEED, index).obstacles);
            assert!(scene.start.is_some() && scene.goal.is_some());
            assert!(doc.options().adapt, "loading turns adaptation on");
            assert_eq!(gallery.loaded.as_ref().map(|(i, _)| *i), Some(index));
        }
        assert!(doc.messages().iter().all(|m| m.level == Level::Info));
    }
}
