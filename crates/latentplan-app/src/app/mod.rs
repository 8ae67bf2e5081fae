//! The app: persisted settings, the layout of the views and panels, shortcuts, the share link
//! in the URL fragment, and the per-frame pipeline update.

mod fragment;
mod layout;
mod screenshot;
mod state;
mod telemetry;
mod toolbar;
mod tour;

use std::sync::{Arc, Mutex};

use egui::{Rect, Ui};
use latentplan_core::Scene;

use crate::doc::{Doc, Level};
use crate::link;
use crate::link::lesson::{self, Lesson, LessonWarning, TourStep};
use crate::pipeline::{MapChoice, Pipeline};
use crate::platform::{self, now_ms};
use crate::views::export::ExportAction;
use crate::views::joint::JointView;
use crate::views::latent::LatentView;
use crate::views::section::Sections;
use crate::views::workspace::WorkspaceView;

use fragment::full_link;
pub use state::{AppState, Theme};
use telemetry::Telemetry;

/// The key under which [`AppState`] is stored.
pub const APP_KEY: &str = "latentplan";

/// Width below which views stack and the side panel moves under them.
const NARROW: f32 = 760.0;

/// The latentplan app.
pub struct LatentPlanApp {
    state: AppState,
    /// The document (public for tests that drive the app).
    pub doc: Doc,
    workspace: WorkspaceView,
    joint: JointView,
    latent: LatentView,
    /// The side panel's sections (public for tests that drive the app, the arena's run).
    pub sections: Sections,
    fragment_written: String,
    fragment_rev: u64,
    views_rect: Rect,
    /// The arrangement the views got this frame, and the room it was chosen for.
    view_layout: (layout::Layout, egui::Vec2),
    screenshot: Arc<Mutex<Option<Arc<egui::ColorImage>>>>,
    /// Frame counts and times, and what the console lines have said.
    telemetry: Telemetry,
    /// What a lesson link asked for (hidden panels, seed, tour); its keys stay in the address
    /// bar after the scene's.
    pub lesson: Lesson,
    /// The tour's current step, while it is open.
    pub tour: Option<TourStep>,
}

impl LatentPlanApp {
    /// Called once before the first frame.
    pub fn new(cc: &eframe::CreationContext<'_>) -> Self {
        crate::fonts::install(&cc.egui_ctx);
        let mut state: AppState = cc
            .storage
            .and_then(|s| eframe::get_value(s, APP_KEY))
            .unwrap_or_default();
        // `?map=generator` opens on the generator's map, adapting (`?map=chart`: the chart).
        for kv in platform::query().split('&') {
            match kv {
                "map=generator" => {
                    state.options.map = MapChoice::Generator;
                    state.options.adapt = true;
                }
                "map=chart" => state.options.map = MapChoice::Chart,
                _ => {}
            }
        }
        let mut app = Self::with_state(state, &platform::fragment());
        // The background worker starts loading now, while the first frames are drawn; what it
        // sends asks for a frame (no frames are drawn only to poll it).
        let ctx = cc.egui_ctx.clone();
        let waker: crate::background::Waker = std::sync::Arc::new(move || ctx.request_repaint());
        app.doc.pipe.set_background_waker(waker.clone());
        app.sections.arena.set_waker(waker.clone());
        app.doc.set_recorder_waker(waker);
        app.doc.pipe.warm_up_background();
        app
    }

    /// The app from stored settings and a URL fragment (the fragment wins).
    pub fn with_state(state: AppState, fragment: &str) -> Self {
        let (source, source_error) = crate::mapping_source();
        let mut doc = Doc::new(Pipeline::new(source));
        if let Some(e) = source_error {
            doc.notify(Level::Error, e);
        }
        doc.set_planner(state.planner);
        doc.set_criterion(state.criterion);
        doc.anim.speed = state.speed;
        if !state.scene_json.is_empty() {
            match Scene::from_json(&state.scene_json) {
                Ok(scene) => doc.open(scene),
                Err(e) => doc.notify(
                    Level::Warning,
                    format!("the saved scene could not be read ({e}); showing the default"),
                ),
            }
        }
        let mut kept_link = false;
        let opened = link::decode(fragment);
        match opened.shared {
            Ok(Some(shared)) => doc.open_shared(shared),
            Ok(None) => {}
            Err(e) => {
                doc.open(crate::doc::default_scene());
                doc.notify_with_copy(
                    Level::Error,
                    format!(
                        "{e} — showing the default scene instead. The link stays in the address \
                         bar until you edit the scene."
                    ),
                    Some(full_link(fragment)),
                );
                kept_link = true;
            }
        }
        *doc.options_mut() = state.options;
        let doc_revision = doc.revision();
        let mut workspace = WorkspaceView::default();
        workspace.tool = state.tool;
        let mut joint = JointView::new();
        joint.show_generated = state.show_generated;
        let mut latent = LatentView::new();
        latent.show_failures = state.show_failures;
        latent.show_grid = state.show_grid;
        let mut app = LatentPlanApp {
            state,
            doc,
            workspace,
            joint,
            latent,
            sections: Sections::default(),
            fragment_written: fragment.trim_start_matches('#').to_owned(),
            // A link that could not be read stays in the address bar until the first edit.
            fragment_rev: if kept_link { doc_revision } else { u64::MAX },
            views_rect: Rect::NOTHING,
            view_layout: (layout::Layout::Stacked, egui::Vec2::ZERO),
            screenshot: Arc::default(),
            telemetry: Telemetry::default(),
            tour: None,
            lesson: Lesson::default(),
        };
        let (lesson, warnings) = (opened.lesson, opened.warnings);
        if !lesson.is_empty() {
            // For the browser test: what the page understood of a lesson link.
            crate::console::emit("LP_LESSON", lesson.describe(warnings.len()));
        }
        if let Some(step) = app.apply_lesson(lesson, warnings) {
            app.enter_step(step);
        }
        app
    }

    /// Takes what a lesson link asks for (its warnings as messages): its keys for the address
    /// bar, the seed, a requested arena, the hidden panels and the view options; returns the
    /// tour step it opens at, for the caller to enter once the scene is loaded.
    fn apply_lesson(&mut self, lesson: Lesson, warnings: Vec<LessonWarning>) -> Option<TourStep> {
        use crate::link::lesson::Show;
        for w in warnings {
            self.doc.notify(Level::Warning, w.to_string());
        }
        if let Some(seed) = lesson.seed {
            self.state.seed = seed;
            self.doc.set_seed(seed);
        }
        if let Some(n) = lesson.arena {
            self.sections.arena.n = n;
            self.sections.arena.requested = true;
        }
        if lesson.show.contains(&Show::Mesh) {
            self.joint.show_manifold = true;
        }
        if lesson.show.contains(&Show::Obstacles) {
            self.doc.set_colour_by_obstacle(true);
        }
        let tour = lesson.tour;
        self.lesson = lesson;
        tour
    }

    fn sync_state(&mut self) {
        self.state.scene_json = self.doc.full_scene().to_json();
        self.state.planner = self.doc.planner();
        self.state.criterion = self.doc.criterion();
        self.state.tool = self.workspace.tool;
        self.state.speed = self.doc.anim.speed;
        self.state.show_generated = self.joint.show_generated;
        self.state.show_failures = self.latent.show_failures;
        self.state.show_grid = self.latent.show_grid;
        self.state.options = self.doc.options();
    }

    fn apply_theme(&self, ctx: &egui::Context) {
        ctx.set_theme(match self.state.theme {
            Theme::System => egui::ThemePreference::System,
            Theme::Light => egui::ThemePreference::Light,
            Theme::Dark => egui::ThemePreference::Dark,
        });
    }

    fn animate(&mut self, ctx: &egui::Context) {
        let dt = f64::from(ctx.input(|i| i.stable_dt)).min(0.1);
        if self.doc.follow_replay() {
            ctx.request_repaint();
        }
        let budget = if cfg!(target_arch = "wasm32") {
            25.0
        } else {
            12.0
        };
        if self.sections.arena.advance(&mut self.doc) {
            ctx.request_repaint();
        }
        if self.doc.update_obstacle_colours(budget) {
            ctx.request_repaint();
        }
        if let Some(r) = &mut self.doc.replay {
            r.advance(dt);
            r.sync();
            if r.playing {
                ctx.request_repaint();
            }
        }
        if !self.doc.anim.playing {
            return;
        }
        self.doc.anim.t += dt * self.doc.anim.speed / 4.0;
        if self.doc.anim.t >= 1.0 {
            self.doc.anim.t = 1.0;
            self.doc.anim.playing = false;
        }
        ctx.request_repaint();
    }
}

impl eframe::App for LatentPlanApp {
    fn ui(&mut self, ui: &mut Ui, _frame: &mut eframe::Frame) {
        self.show(ui);
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        self.sync_state();
        eframe::set_value(storage, APP_KEY, &self.state);
    }

    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        visuals.panel_fill.to_normalized_gamma_f32()
    }
}

impl LatentPlanApp {
    /// One frame of the whole app in `ui` (the eframe host calls this; so does the offscreen
    /// harness in `tests/`, which needs no window).
    pub fn show(&mut self, ui: &mut Ui) {
        let t0 = now_ms();
        let ctx = ui.ctx().clone();
        if self.telemetry.frames == 0 {
            self.apply_theme(&ctx);
            // egui turns a touch held for `max_click_duration` (0.8 s) without moving
            // `max_click_dist` (6 points) into a long-press click, which cancels the drag: a
            // finger that rests on a tip or a handle before it moves would drag nothing. The
            // app has no long-press menus, so a press stays a click or a drag until it moves.
            ctx.options_mut(|o| o.input_options.max_click_duration = f64::INFINITY);
        }
        self.doc.begin_frame(ctx.input(|i| i.time));
        self.shortcuts(&ctx);
        self.sections.export.take_files(&ctx, &mut self.doc);
        if cfg!(target_arch = "wasm32") && !self.doc.interacting() {
            self.follow_fragment();
        }
        if self.telemetry.frames == 0 {
            // Paint the first frame before the first (slowest) pipeline run, so the page shows
            // the app at once; the views fill in on the next frames.
            ctx.request_repaint();
        } else {
            self.update_pipeline(&ctx);
        }
        self.animate(&ctx);
        self.save_screenshot(&ctx);

        let narrow = ctx.content_rect().width() < NARROW;
        egui::Panel::top("toolbar").show(ui, |ui| self.toolbar(ui, narrow));
        if !self.doc.messages().is_empty() {
            egui::Panel::bottom("messages").show(ui, |ui| self.messages(ui));
        }
        if self.tour.is_some() {
            egui::Panel::bottom("tour").show(ui, |ui| self.tour_bar(ui));
        }
        let mut action = None;
        if !narrow && !self.lesson.hides(lesson::Panel::Panel) {
            egui::Panel::right("controls")
                .resizable(true)
                .default_size(330.0)
                .show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| action = self.controls(ui));
                });
        }
        egui::CentralPanel::default().show(ui, |ui| {
            egui::ScrollArea::vertical()
                .auto_shrink([false, false])
                .show(ui, |ui| {
                    self.views(ui, narrow);
                    if narrow {
                        ui.add_space(8.0);
                        action = self.controls(ui);
                    }
                });
        });
        self.highlight_tour_view(&ctx);
        if action == Some(ExportAction::Png) {
            self.take_screenshot(&ctx);
        }

        let dragging = self.workspace.dragging() || self.joint.dragging() || self.latent.dragging();
        let was_dragging = self.doc.interacting();
        self.doc.set_interacting(dragging);
        if self.doc.hovering() {
            ctx.request_repaint();
        }
        if self.doc.revision() != self.fragment_rev {
            ctx.request_repaint();
        }
        self.write_fragment();
        self.telemetry.frames += 1;
        self.telemetry.frame_ms = now_ms() - t0;
        self.telemetry.track_drag(t0, was_dragging, dragging);
        self.log_frame();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_malformed_link_shows_the_default_and_keeps_the_link() {
        let sent = "v=1&o=cNaN,0,1&zz";
        let app = LatentPlanApp::with_state(AppState::default(), sent);
        assert_eq!(app.doc.full_scene(), crate::doc::default_scene());
        let m = app.doc.messages().last().expect("a message");
        assert_eq!(m.level, Level::Error);
        assert!(
            m.text.contains("share link") && m.text.contains("default scene"),
            "{}",
            m.text
        );
        assert_eq!(m.copy.as_deref(), Some(format!("#{sent}").as_str()));
        // Nothing is written over the address bar until the scene is edited.
        assert_eq!(app.fragment_written, sent);
        assert_eq!(app.fragment_rev, app.doc.revision());
    }

    #[test]
    fn a_good_link_loads_and_posts_nothing() {
        let mut doc_scene = crate::doc::default_scene();
        doc_scene.obstacles.truncate(1);
        let shared = crate::link::share::Shared {
            scene: doc_scene.clone(),
            planner: Default::default(),
            criterion: Default::default(),
            replay: false,
        };
        let app = LatentPlanApp::with_state(
            AppState::default(),
            &link::encode(&shared, &Lesson::default()),
        );
        assert_eq!(app.doc.scene().obstacles, doc_scene.obstacles);
        assert!(app.doc.messages().is_empty());
    }
}
