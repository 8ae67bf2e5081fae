//! The side panel's sections, in the spirit of egui_demo_lib's `Demo`: each view of the side
//! panel says what its header is called, whether a lesson link leaves it out, and draws itself
//! over the document; the panel is a loop over [`Sections`], the single-view snapshot tests a
//! loop over the same list.

use std::any::Any;

use egui::{Ui, Vec2};

use super::arena::ArenaView;
use super::export::ExportView;
use super::gallery::GalleryView;
use super::joint::JointView;
use super::latent::LatentView;
use super::metrics::{AdaptView, MetricsView};
use super::planning::PlanningView;
use super::replay::ReplayView;
use super::teach::TeachView;
use super::workspace::WorkspaceView;
use crate::doc::Doc;
use crate::link::lesson::{Lesson, Panel};

/// A section of the side panel.
pub trait Section: Any {
    /// A short name, unique among the sections (`alone_NAME.png` is its snapshot).
    fn name(&self) -> &'static str;

    /// The lesson-link panel that hides it.
    fn panel(&self) -> Panel;

    /// Its header. Neighbours in [`Sections::all`] with the same title share one header.
    fn header(&self, lesson: &Lesson) -> Header;

    /// Draws it over the document.
    fn ui(&mut self, ui: &mut Ui, doc: &mut Doc);

    /// The room the side panel leaves below it.
    fn space_after(&self) -> f32 {
        0.0
    }
}

/// A section's header in the side panel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Header {
    /// The collapsing header's title.
    pub title: &'static str,
    /// Whether it is open.
    pub open: Open,
    /// Whether the section brings the header along on its own: `false` for a toggle shown
    /// bare when the sections that share its header are all hidden.
    pub leads: bool,
}

impl Header {
    /// A header of this title, open as `open` says, that the section brings along.
    pub const fn new(title: &'static str, open: Open) -> Self {
        Header {
            title,
            open,
            leads: true,
        }
    }
}

/// Whether a header is open.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Open {
    /// Open (or closed) until the user clicks it (egui remembers the click).
    Initially(bool),
    /// Open as the app's settings say (the *How it works* text, which the toolbar's help
    /// button opens and closes too).
    Setting,
}

/// One of the three canvases (workspace, joint space, latent square), drawn in a box of
/// `max` under the title row the app gives it.
pub trait CanvasView: Any {
    /// A short name, unique among the canvases (`alone_NAME.png` is its snapshot).
    fn name(&self) -> &'static str;

    /// Its accessibility label (how tests and screen readers find it).
    fn label(&self) -> &'static str;

    /// Draws it over the document, as large as fits `max`.
    fn ui(&mut self, ui: &mut Ui, doc: &mut Doc, max: Vec2);
}

/// The canvases as the app opens them, in the layout's order.
pub fn canvases() -> [Box<dyn CanvasView>; 3] {
    [
        Box::new(WorkspaceView::default()),
        Box::new(JointView::new()),
        Box::new(LatentView::new()),
    ]
}

/// The side panel's sections, one of each, in the order the panel shows them.
#[derive(Default)]
pub struct Sections {
    /// Planner, criterion, start and goal, playback.
    pub planning: PlanningView,
    /// The search replay.
    pub replay: ReplayView,
    /// The *Adapt to this scene* toggle.
    pub adapt: AdaptView,
    /// The metrics.
    pub metrics: MetricsView,
    /// The planner arena.
    pub arena: ArenaView,
    /// The failure gallery.
    pub gallery: GalleryView,
    /// Share and export.
    pub export: ExportView,
    /// How it works.
    pub teach: TeachView,
}

impl Sections {
    /// Every section, in the panel's order.
    pub fn all(&mut self) -> [&mut dyn Section; 8] {
        [
            &mut self.planning,
            &mut self.replay,
            &mut self.adapt,
            &mut self.metrics,
            &mut self.arena,
            &mut self.gallery,
            &mut self.export,
            &mut self.teach,
        ]
    }
}
