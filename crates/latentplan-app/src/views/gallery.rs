//! The failure gallery: built-in scenes of the wild family where the shipped generator fails,
//! one click each; the metrics then show the shipped map scored and adapted to the scene. Its
//! first entry is the failure no training of the paper's map removes: that map covers every
//! obstacle, shown beside the generator adapted with its border freed and the exact chart,
//! which do not.

use egui::{RichText, Ui};
use latentplan_core::Scene;
use latentplan_core::wild::{self, WildKind};

use super::section::{Header, Open, Section};
use crate::doc::{Doc, Level};
use crate::link::lesson::{Lesson, Panel};
use crate::pipeline::{Adaptation, MapChoice};

/// The seed of the wild scenes the gallery shows (the one `examples/wild/` was written with).
const SEED: u64 = 2020;

/// Wild scenes of seed 2020 on which `latentplan bench adapt` measured the shipped map at its
/// worst (coverage of the free piece or free latent edges near zero), one per kind.
const ENTRIES: [usize; 5] = [2, 25, 24, 28, 16];

/// The first entry's title.
const COVER_TITLE: &str = "Why the map covers every obstacle";

/// The first entry's caption.
const COVER_CAPTION: &str = "The generator's output squash keeps the latent square's border on \
    the joint box's border, so its map runs once around the box and covers every point inside \
    it, each C-space obstacle included: tick \"mesh\" in the joint view and the mesh spans \
    the obstacles. Training can thin that cover into a membrane; it cannot remove it. Yet \
    every C-space obstacle of this arm reaches the box's border, so each free piece is a disk \
    with no hole, and a chart of it exists: the square's border laid along the piece's own \
    boundary. Switch to it and compare. Then switch back to the generator's map and tick \
    \"Adapt to this scene\" (this entry turns it off): the page frees the generator's border \
    from the box's and regresses a copy of it toward the chart.";

/// An entry of the gallery.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Entry {
    /// The landing scene: the shipped generator, beside the exact chart and the generator
    /// adapted toward it.
    Cover,
    /// A wild scene of seed [`SEED`] (its index).
    Wild(usize),
}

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
    loaded: Option<(Entry, Scene)>,
    /// On the first entry's scene: the share of the latent samples over an obstacle last
    /// measured under each map once it settled.
    over: Over,
}

/// The share of the latent samples over an obstacle under each map of the first entry, as
/// last measured ([`GalleryView::note_cover`]).
#[derive(Debug, Default, Clone, Copy, PartialEq)]
struct Over {
    /// The shipped generator's map.
    shipped: Option<f64>,
    /// The generator adapted to the scene, and whether toward the chart.
    adapted: Option<(f64, bool)>,
    /// The exact chart.
    chart: Option<f64>,
}

impl GalleryView {
    /// Shows the panel; a click loads an entry's scene, with a start and goal that need
    /// planning, and turns adaptation on (off for the first entry).
    fn panel_ui(&mut self, ui: &mut Ui, doc: &mut Doc) {
        ui.weak(
            "The first entry is the failure no training of the paper's map removes. The others \
             are scenes unlike the training set, where the shipped map fails. Load one and \
             watch the latent view and the metrics: the shipped map is scored first, then \
             adapted to the scene (on the first entry, once you ask). Untick \"Adapt to this \
             scene\" to see the shipped map again.",
        );
        let shown = self
            .loaded
            .as_ref()
            .filter(|(_, scene)| *scene == doc.full_scene())
            .map(|(e, _)| *e);
        if ui
            .selectable_label(shown == Some(Entry::Cover), RichText::new(COVER_TITLE))
            .on_hover_text(COVER_CAPTION)
            .clicked()
        {
            self.load(Entry::Cover, doc);
        }
        if shown == Some(Entry::Cover) {
            self.cover_ui(ui, doc);
        }
        for index in ENTRIES {
            let kind = WildKind::of(index);
            ui.horizontal_wrapped(|ui| {
                let label = RichText::new(title(kind));
                let clicked = ui
                    .selectable_label(shown == Some(Entry::Wild(index)), label)
                    .on_hover_text(format!(
                        "{} (wild scene {} of seed {SEED}: examples/wild/{})",
                        caption(kind),
                        index,
                        wild::file_name(index)
                    ))
                    .clicked();
                if clicked {
                    self.load(Entry::Wild(index), doc);
                }
            });
            if shown == Some(Entry::Wild(index)) {
                ui.label(caption(kind));
                if let Adaptation::Done {
                    choice,
                    toward_chart,
                    ..
                } = doc.pipe.adaptation
                {
                    let (s, a) = (choice.shipped, choice.adapted);
                    ui.weak(format!(
                        "Free latent edges {:.0} % → {:.0} %, coverage of the free piece {:.0} % → {:.0} % (shipped → adapted {}); {} kept.",
                        100.0 * s.edge_precision,
                        100.0 * a.edge_precision,
                        100.0 * s.coverage,
                        100.0 * a.coverage,
                        crate::pipeline::toward(toward_chart),
                        if choice.keeps_adapted() { "the adapted map" } else { "the shipped map" }
                    ));
                }
            }
        }
    }

    /// The first entry, shown: its caption, the two maps to switch between, and the share of
    /// latents each leaves over an obstacle, as measured here.
    fn cover_ui(&mut self, ui: &mut Ui, doc: &mut Doc) {
        ui.label(COVER_CAPTION);
        self.note_cover(doc);
        ui.horizontal_wrapped(|ui| {
            let map = doc.options().map;
            for (choice, label) in [
                (MapChoice::Generator, "The generator's map"),
                (MapChoice::Chart, "The exact chart"),
            ] {
                if ui.selectable_label(map == choice, label).clicked() && map != choice {
                    doc.options_mut().map = choice;
                }
            }
        });
        let measured = |share: f64, map: &str| format!("{:.2} % under {map}", 100.0 * share);
        let mut said: Vec<String> = [
            self.over
                .shipped
                .map(|share| measured(share, "the shipped generator's map")),
            self.over.adapted.map(|(share, toward_chart)| {
                let map = format!(
                    "the generator adapted {}",
                    crate::pipeline::toward(toward_chart)
                );
                measured(share, &map)
            }),
            self.over
                .chart
                .map(|share| measured(share, "the exact chart")),
        ]
        .into_iter()
        .flatten()
        .collect();
        match doc.pipe.adaptation {
            Adaptation::Running { .. } | Adaptation::Choosing { .. } => {
                said.push("the generator's map is adapting".to_owned());
            }
            Adaptation::Done { choice, .. } if !choice.keeps_adapted() => {
                said.push("adapting kept the shipped map".to_owned());
            }
            _ => {}
        }
        if said.is_empty() {
            said.push("not measured yet".to_owned());
        }
        let said = said.join("; ");
        ui.weak(format!(
            "Latent samples over an obstacle (of 26,426, exact check): {said}."
        ));
    }

    /// Keeps the share of latent samples over an obstacle under the map shown, once its
    /// metrics are in: the generator's adapted map only once adaptation is done.
    fn note_cover(&mut self, doc: &Doc) {
        let pipe = &doc.pipe;
        let Some(m) = &pipe.metrics else {
            return;
        };
        let share = Some(1.0 - m.sample_precision);
        if pipe.chart_shown() {
            self.over.chart = share;
        } else if doc.options().map == MapChoice::Generator {
            if !pipe.adapted_shown() {
                self.over.shipped = share;
            } else if let Adaptation::Done { toward_chart, .. } = pipe.adaptation {
                self.over.adapted = share.map(|s| (s, toward_chart));
            }
        }
    }

    fn load(&mut self, entry: Entry, doc: &mut Doc) {
        let (scene, name) = match entry {
            Entry::Cover => (Some(crate::doc::default_scene()), COVER_TITLE),
            Entry::Wild(index) => (
                wild::with_query(wild::scene(SEED, index), SEED),
                title(WildKind::of(index)),
            ),
        };
        let Some(scene) = scene else {
            doc.notify(
                Level::Error,
                format!("gallery scene \"{name}\" has no connected start and goal"),
            );
            return;
        };
        doc.load(scene);
        // The gallery shows where the generator's map fails, and what adapting does; the first
        // entry shows the paper's map first, adapted only when asked.
        *doc.options_mut() = crate::doc::Options {
            map: MapChoice::Generator,
            adapt: entry != Entry::Cover,
            ..doc.options()
        };
        self.loaded = Some((entry, doc.full_scene()));
        self.over = Over::default();
        doc.notify(Level::Info, format!("loaded the gallery scene \"{name}\""));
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
            gallery.load(Entry::Wild(index), &mut doc);
            let scene = doc.full_scene();
            assert_eq!(scene.obstacles, wild::scene(SEED, index).obstacles);
            assert!(scene.start.is_some() && scene.goal.is_some());
            assert!(doc.options().adapt, "loading turns adaptation on");
            assert_eq!(
                gallery.loaded.as_ref().map(|(e, _)| *e),
                Some(Entry::Wild(index))
            );
        }
        gallery.load(Entry::Cover, &mut doc);
        assert_eq!(doc.full_scene(), crate::doc::default_scene());
        assert_eq!(doc.options().map, MapChoice::Generator);
        assert!(doc.messages().iter().all(|m| m.level == Level::Info));
    }

    #[test]
    fn the_cover_entry_measures_latents_over_obstacles_under_each_map() {
        let (source, failed) = crate::mapping_source();
        assert!(failed.is_none(), "the shipped weights load");
        let mut doc = Doc::new(crate::pipeline::Pipeline::new(source));
        let mut gallery = GalleryView::default();
        gallery.load(Entry::Cover, &mut doc);
        // The paper's map first, unadapted (adapting is the harness's business, and slow here).
        assert!(
            !doc.options().adapt,
            "the first entry opens on the shipped map"
        );
        let inputs = doc.inputs();
        assert!(doc.pipe.settle(&inputs, 100));
        gallery.note_cover(&doc);
        let share = gallery.over.shipped.expect("the shipped map measured");
        // Its border is the joint box's: some latents must lie over the obstacles.
        assert!(share > 0.0, "{share}");
        assert_eq!((gallery.over.adapted, gallery.over.chart), (None, None));
        doc.options_mut().map = MapChoice::Chart;
        let inputs = doc.inputs();
        assert!(doc.pipe.settle(&inputs, 100));
        assert!(doc.pipe.chart_shown());
        gallery.note_cover(&doc);
        assert_eq!(
            gallery.over.chart,
            Some(0.0),
            "no latent of the chart over an obstacle"
        );
        assert_eq!(gallery.over.shipped, Some(share), "the generator's kept");
    }
}
