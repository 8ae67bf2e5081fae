//! The app: persisted settings, the layout of the views and panels, shortcuts, the share link
//! in the URL fragment, and the per-frame pipeline update.

use std::sync::{Arc, Mutex};

use egui::{Color32, Key, Modifiers, Rect, RichText, Ui, Vec2, vec2};
use latentplan_core::{Scene, dataset};
use serde::{Deserialize, Serialize};

use crate::doc::{Doc, Level};
use crate::pipeline::{Adaptation, Pipeline};
use crate::plan::{Criterion, PlannerKind};
use crate::platform::{self, now_ms};
use crate::share;
use crate::views::export::{ExportAction, ExportView};
use crate::views::gallery::GalleryView;
use crate::views::joint::JointView;
use crate::views::latent::LatentView;
use crate::views::metrics::MetricsView;
use crate::views::planning::{PlanningView, toggle_play};
use crate::views::teach::TeachView;
use crate::views::workspace::{Tool, WorkspaceView};

/// The key under which [`AppState`] is stored.
pub const APP_KEY: &str = "latentplan";

/// Width below which views stack and the side panel moves under them.
const NARROW: f32 = 760.0;

/// The light/dark choice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Theme {
    /// Follow the system.
    #[default]
    System,
    /// Light.
    Light,
    /// Dark.
    Dark,
}

/// What survives a reload (local storage in the browser, a file natively).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default)]
pub struct AppState {
    /// The scene with start and goal, in the conventions' JSON.
    pub scene_json: String,
    /// Planner.
    pub planner: PlannerKind,
    /// Criterion.
    pub criterion: Criterion,
    /// Workspace tool.
    pub tool: Tool,
    /// Playback speed.
    pub speed: f64,
    /// Joint view: colour the generated configurations.
    pub show_generated: bool,
    /// Latent view: shade latents mapping into collision.
    pub show_failures: bool,
    /// Latent view: draw the A* grid.
    pub show_grid: bool,
    /// Show the teaching panel open.
    pub teach_open: bool,
    /// Theme.
    pub theme: Theme,
    /// Seed of the next random scene.
    pub seed: u64,
    /// Adapt the map to the scene in front of the user.
    pub adapt: bool,
    /// Replan in the latent square where the latent path collides.
    pub replan: bool,
}

impl Default for AppState {
    fn default() -> Self {
        AppState {
            scene_json: String::new(),
            planner: PlannerKind::default(),
            criterion: Criterion::default(),
            tool: Tool::default(),
            speed: 1.0,
            show_generated: true,
            show_failures: true,
            show_grid: true,
            teach_open: true,
            theme: Theme::System,
            seed: 1,
            adapt: true,
            replan: false,
        }
    }
}

/// The latentplan app.
pub struct LatentPlanApp {
    state: AppState,
    /// The document (public for tests that drive the app).
    pub doc: Doc,
    workspace: WorkspaceView,
    joint: JointView,
    latent: LatentView,
    planning: PlanningView,
    metrics: MetricsView,
    teach: TeachView,
    export: ExportView,
    gallery: GalleryView,
    frame_ms: f64,
    fragment_written: String,
    fragment_rev: u64,
    views_rect: Rect,
    screenshot: Arc<Mutex<Option<Arc<egui::ColorImage>>>>,
    frames: u64,
    drag_updates: Vec<f64>,
    timing_log: Option<String>,
    ready: bool,
    /// Whether the current adaptation's end was logged.
    adapted_logged: bool,
    /// The app's frame times while adaptation runs (logged when it ends).
    adapt_frames: Vec<f64>,
    layout_log: String,
}

impl LatentPlanApp {
    /// Called once before the first frame.
    pub fn new(cc: &eframe::CreationContext<'_>) -> Self {
        crate::fonts::install(&cc.egui_ctx);
        let state: AppState = cc
            .storage
            .and_then(|s| eframe::get_value(s, APP_KEY))
            .unwrap_or_default();
        Self::with_state(state, &platform::fragment())
    }

    /// The app from stored settings and a URL fragment (the fragment wins).
    pub fn with_state(state: AppState, fragment: &str) -> Self {
        let (source, source_error) = crate::mapping_source();
        let mut doc = Doc::new(Pipeline::new(source));
        if let Some(e) = source_error {
            doc.notify(Level::Error, e);
        }
        doc.planner = state.planner;
        doc.criterion = state.criterion;
        doc.anim.speed = state.speed;
        if !state.scene_json.is_empty() {
            match Scene::from_json(&state.scene_json) {
                Ok(scene) => doc.set_scene(scene),
                Err(e) => doc.notify(
                    Level::Warning,
                    format!("the saved scene could not be read ({e}); showing the default"),
                ),
            }
        }
        let mut kept_link = false;
        match share::decode(fragment) {
            Ok(Some(shared)) => doc.load_shared(shared),
            Ok(None) => {}
            Err(e) => {
                doc.set_scene(crate::doc::default_scene());
                doc.notify_with_copy(
                    Level::Error,
                    format!(
                        "{e} — showing the default scene instead. The link stays in the address \
                         bar until you edit the scene."
                    ),
                    Some(link(fragment)),
                );
                kept_link = true;
            }
        }
        doc.adapt = state.adapt;
        doc.replan = state.replan;
        let doc_revision = doc.revision;
        let mut workspace = WorkspaceView::default();
        workspace.tool = state.tool;
        let mut joint = JointView::new();
        joint.show_generated = state.show_generated;
        let mut latent = LatentView::new();
        latent.show_failures = state.show_failures;
        latent.show_grid = state.show_grid;
        LatentPlanApp {
            state,
            doc,
            workspace,
            joint,
            latent,
            planning: PlanningView,
            metrics: MetricsView,
            teach: TeachView,
            export: ExportView::default(),
            gallery: GalleryView::default(),
            frame_ms: 0.0,
            fragment_written: fragment.trim_start_matches('#').to_owned(),
            // A link that could not be read stays in the address bar until the first edit.
            fragment_rev: if kept_link { doc_revision } else { u64::MAX },
            views_rect: Rect::NOTHING,
            screenshot: Arc::default(),
            frames: 0,
            drag_updates: Vec::new(),
            timing_log: None,
            ready: false,
            adapted_logged: false,
            adapt_frames: Vec::new(),
            layout_log: String::new(),
        }
    }

    fn sync_state(&mut self) {
        self.state.scene_json = self.doc.full_scene().to_json();
        self.state.planner = self.doc.planner;
        self.state.criterion = self.doc.criterion;
        self.state.tool = self.workspace.tool;
        self.state.speed = self.doc.anim.speed;
        self.state.show_generated = self.joint.show_generated;
        self.state.show_failures = self.latent.show_failures;
        self.state.show_grid = self.latent.show_grid;
        self.state.adapt = self.doc.adapt;
        self.state.replan = self.doc.replan;
    }

    fn apply_theme(&self, ctx: &egui::Context) {
        ctx.set_theme(match self.state.theme {
            Theme::System => egui::ThemePreference::System,
            Theme::Light => egui::ThemePreference::Light,
            Theme::Dark => egui::ThemePreference::Dark,
        });
    }

    fn random_scene(&mut self) {
        self.doc.checkpoint();
        let scene = dataset::random_scene(self.state.seed);
        self.state.seed = self.state.seed.wrapping_add(1);
        self.workspace.selected = None;
        self.doc.set_scene(scene);
    }

    fn shortcuts(&mut self, ctx: &egui::Context) {
        if ctx.egui_wants_keyboard_input() {
            return;
        }
        let pressed = |k: Key| ctx.input_mut(|i| i.consume_key(Modifiers::NONE, k));
        for tool in Tool::ALL {
            if pressed(tool.key()) {
                self.workspace.tool = tool;
            }
        }
        if pressed(Key::Delete) || pressed(Key::Backspace) {
            self.workspace.delete_selected(&mut self.doc);
        }
        if pressed(Key::N) {
            self.random_scene();
        }
        if pressed(Key::Space) {
            toggle_play(&mut self.doc);
        }
        if pressed(Key::Home) {
            self.doc.anim.t = 0.0;
        }
        if pressed(Key::ArrowLeft) {
            self.doc.anim.t = (self.doc.anim.t - 0.02).max(0.0);
        }
        if pressed(Key::ArrowRight) {
            self.doc.anim.t = (self.doc.anim.t + 0.02).min(1.0);
        }
        for (k, p) in [
            (Key::Num1, PlannerKind::Straight),
            (Key::Num2, PlannerKind::LatentAstar),
            (Key::Num3, PlannerKind::GridAstar),
            (Key::Num4, PlannerKind::RrtConnect),
        ] {
            if pressed(k) {
                self.doc.planner = p;
                self.doc.touch();
            }
        }
        if pressed(Key::L) {
            self.state.theme = if ctx.theme() == egui::Theme::Dark {
                Theme::Light
            } else {
                Theme::Dark
            };
            self.apply_theme(ctx);
        }
        if pressed(Key::F1) || pressed(Key::Questionmark) {
            self.state.teach_open = !self.state.teach_open;
        }
        if ctx.input_mut(|i| i.consume_key(Modifiers::COMMAND, Key::Z)) {
            self.doc.undo();
        }
        if ctx.input_mut(|i| {
            i.consume_key(Modifiers::COMMAND, Key::Y)
                || i.consume_key(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z)
        }) {
            self.doc.redo();
        }
    }

    fn toolbar(&mut self, ui: &mut Ui) {
        ui.horizontal_wrapped(|ui| {
            ui.heading("latentplan").on_hover_text("Collision-free path planning in the latent space of a cGAN (Ando et al., CoRL 2020)");
            ui.separator();
            for tool in Tool::ALL {
                ui.selectable_value(&mut self.workspace.tool, tool, tool.label()).on_hover_text(tool.hint());
            }
            let can_delete = self.workspace.selected.is_some();
            if ui.add_enabled(can_delete, egui::Button::new("Delete")).on_hover_text("Remove the selected shape (Delete)").clicked() {
                self.workspace.delete_selected(&mut self.doc);
            }
            ui.separator();
            if ui.button("Random scene").on_hover_text("1–4 circles and rectangles drawn from the paper's distribution, outside the red keep-out zone (N)").clicked() {
                self.random_scene();
            }
            if ui.button("Clear").on_hover_text("Remove every obstacle and painted cell").clicked() {
                self.doc.checkpoint();
                self.doc.scene = Scene::default();
                self.workspace.selected = None;
                self.doc.touch();
            }
            let (can_undo, can_redo) = self.doc.can_undo();
            if ui.add_enabled(can_undo, egui::Button::new("⟲")).on_hover_text("Undo (Ctrl+Z)").clicked() {
                self.doc.undo();
            }
            if ui.add_enabled(can_redo, egui::Button::new("⟳")).on_hover_text("Redo (Ctrl+Y)").clicked() {
                self.doc.redo();
            }
            ui.separator();
            let dark = ui.visuals().dark_mode;
            if ui.button(if dark { "Light" } else { "Dark" }).on_hover_text("Switch theme (L)").clicked() {
                self.state.theme = if dark { Theme::Light } else { Theme::Dark };
                self.apply_theme(ui.ctx());
            }
            ui.toggle_value(&mut self.state.teach_open, "? How it works").on_hover_text("The method in plain words, and the keyboard shortcuts (F1)");
        });
    }

    fn messages(&mut self, ui: &mut Ui) {
        let now = self.doc.time;
        self.doc
            .messages
            .retain(|m| m.level != Level::Info || now - m.time < 6.0);
        let mut dismiss = None;
        for (i, m) in self.doc.messages.iter().enumerate() {
            let (icon, color) = match m.level {
                Level::Info => ("ℹ", ui.visuals().text_color()),
                Level::Warning => ("⚠", ui.visuals().warn_fg_color),
                Level::Error => ("✖", ui.visuals().error_fg_color),
            };
            ui.horizontal_wrapped(|ui| {
                if ui.small_button("🗙").on_hover_text("Dismiss").clicked() {
                    dismiss = Some(i);
                }
                ui.label(RichText::new(format!("{icon} {}", m.text)).color(color));
                if let Some(text) = &m.copy
                    && ui
                        .small_button("Copy the link")
                        .on_hover_text(text.as_str())
                        .clicked()
                {
                    ui.ctx().copy_text(text.clone());
                }
            });
        }
        if let Some(i) = dismiss {
            self.doc.messages.remove(i);
        }
    }

    /// The three views: in a row, or the workspace beside the other two stacked, whichever
    /// shows them larger; all stacked on a narrow screen.
    fn views(&mut self, ui: &mut Ui, narrow: bool) {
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

    fn workspace_box(&mut self, ui: &mut Ui, max: Vec2) {
        title_row(
            ui,
            "Workspace (xy)",
            "The arm, the obstacles and the mask cells they occupy; the red disk is the keep-out zone. Draw and drag obstacles with the tools; drag a tip to move the start or goal.",
            |_| {},
        );
        self.workspace.ui(ui, &mut self.doc, max);
    }

    fn joint_box(&mut self, ui: &mut Ui, max: Vec2, narrow: bool) {
        let joint = &mut self.joint;
        title_row(
            ui,
            "Joint space (θ1 × θ2)",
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

    fn latent_box(&mut self, ui: &mut Ui, max: Vec2) {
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

    fn controls(&mut self, ui: &mut Ui) -> Option<ExportAction> {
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

    fn take_screenshot(&mut self, ctx: &egui::Context) {
        let slot = self.screenshot.clone();
        let repaint = ctx.clone();
        ctx.request_screenshot(move |image| {
            if let Ok(mut s) = slot.lock() {
                *s = Some(image);
            }
            repaint.request_repaint();
        });
    }

    fn save_screenshot(&mut self, ctx: &egui::Context) {
        let Some(image) = self.screenshot.lock().ok().and_then(|mut s| s.take()) else {
            return;
        };
        let region = image.region(&self.views_rect, Some(ctx.pixels_per_point()));
        match encode_png(&region) {
            Ok(bytes) => match platform::save_file("latentplan-views.png", "image/png", &bytes) {
                Ok(msg) => self.doc.notify(Level::Info, msg),
                Err(e) => self.doc.notify(Level::Error, e),
            },
            Err(e) => self
                .doc
                .notify(Level::Error, format!("could not encode the PNG: {e}")),
        }
    }

    /// Loads a share link typed into the address bar after start-up.
    fn follow_fragment(&mut self) {
        let fragment = platform::fragment();
        if fragment == self.fragment_written {
            return;
        }
        self.fragment_written = fragment.clone();
        match share::decode(&fragment) {
            Ok(Some(shared)) => {
                self.doc.checkpoint();
                self.doc.load_shared(shared);
                self.fragment_rev = self.doc.revision;
            }
            Ok(None) => {}
            Err(e) => self.doc.notify_with_copy(
                Level::Error,
                format!("{e} — the scene is unchanged"),
                Some(link(&fragment)),
            ),
        }
    }

    fn write_fragment(&mut self) {
        if self.doc.revision == self.fragment_rev || self.doc.interacting {
            return;
        }
        self.fragment_rev = self.doc.revision;
        let fragment = share::encode(&self.doc.shared());
        if fragment != self.fragment_written {
            platform::set_fragment(&fragment);
            self.fragment_written = fragment;
        }
    }

    fn animate(&mut self, ctx: &egui::Context) {
        if !self.doc.anim.playing {
            return;
        }
        let dt = f64::from(ctx.input(|i| i.stable_dt)).min(0.1);
        self.doc.anim.t += dt * self.doc.anim.speed / 4.0;
        if self.doc.anim.t >= 1.0 {
            self.doc.anim.t = 1.0;
            self.doc.anim.playing = false;
        }
        ctx.request_repaint();
    }

    /// Runs the pipeline for this frame and logs the timing of obstacle edits.
    fn update_pipeline(&mut self, ctx: &egui::Context) {
        let budget = if cfg!(target_arch = "wasm32") {
            40.0
        } else {
            12.0
        };
        let inputs = self.doc.inputs();
        let before = self.doc.pipe.cspace_rev;
        let worked = self.doc.pipe.update(&inputs, self.doc.interacting, budget);
        if worked && self.doc.pipe.cspace_rev != before {
            let t = self.doc.pipe.timings;
            if self.doc.interacting {
                self.drag_updates.push(t.mask_update);
            }
            self.timing_log = Some(format!(
                "LP_TIMING mask_update={:.2}ms cspace={:.2}ms inference={:.2}ms/{} plan={:.2}ms validate={:.2}ms dragging={}",
                t.mask_update,
                t.cspace,
                t.inference,
                t.inference_count,
                t.plan,
                t.validate,
                self.doc.interacting
            ));
        }
        if !self.doc.interacting {
            log_times("LP_DRAG updates", &mut self.drag_updates);
        }
        if self.doc.pipe.pending() {
            ctx.request_repaint();
        }
    }
}

/// The full link of a fragment, as the visitor was sent it.
fn link(fragment: &str) -> String {
    format!(
        "{}#{}",
        platform::base_url(),
        fragment.trim_start_matches('#')
    )
}

/// Logs `"{what}=N median=…ms max=…ms"` for the times collected in `times` and empties it;
/// nothing when it is empty.
fn log_times(what: &str, times: &mut Vec<f64>) {
    if times.is_empty() {
        return;
    }
    let mut v = std::mem::take(times);
    v.sort_by(f64::total_cmp);
    log::info!(
        "{what}={} median={:.2}ms max={:.2}ms",
        v.len(),
        v[v.len() / 2],
        v[v.len() - 1]
    );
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
        if self.frames == 0 {
            self.apply_theme(&ctx);
        }
        self.doc.time = ctx.input(|i| i.time);
        self.doc.hover = self.doc.hover_next.take();
        self.shortcuts(&ctx);
        self.export.take_files(&ctx, &mut self.doc);
        if cfg!(target_arch = "wasm32") && !self.doc.interacting {
            self.follow_fragment();
        }
        if self.frames == 0 {
            // Paint the first frame before the first (slowest) pipeline run, so the page shows
            // the app at once; the views fill in on the next frames.
            ctx.request_repaint();
        } else {
            self.update_pipeline(&ctx);
        }
        self.animate(&ctx);
        self.save_screenshot(&ctx);

        let narrow = ctx.content_rect().width() < NARROW;
        egui::Panel::top("toolbar").show(ui, |ui| self.toolbar(ui));
        if !self.doc.messages.is_empty() {
            egui::Panel::bottom("messages").show(ui, |ui| self.messages(ui));
        }
        let mut action = None;
        if !narrow {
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
        if action == Some(ExportAction::Png) {
            self.take_screenshot(&ctx);
        }

        let dragging = self.workspace.dragging() || self.joint.dragging() || self.latent.dragging();
        self.doc.interacting = dragging;
        if self.doc.hover_next.is_some() || self.doc.hover.is_some() {
            ctx.request_repaint();
        }
        if self.doc.revision != self.fragment_rev {
            ctx.request_repaint();
        }
        self.write_fragment();
        self.frames += 1;
        self.frame_ms = now_ms() - t0;
        self.log_frame();
    }

    /// Console lines a browser test reads: first frame, readiness, obstacle-edit timings and
    /// where the views are (CSS pixels), so a script can drag things.
    fn log_frame(&mut self) {
        if self.frames == 1 {
            log::info!(
                "LP_FIRST_FRAME at={:.1}ms frame={:.1}ms",
                now_ms(),
                self.frame_ms
            );
        }
        if !self.ready && self.doc.pipe.shipped_ready() {
            self.ready = true;
            log::info!(
                "LP_READY at={:.1}ms frame={:.1}ms obstacles={} cells={}",
                now_ms(),
                self.frame_ms,
                self.doc.scene.obstacles.len(),
                self.doc.scene.cells.len()
            );
        }
        let done = match self.doc.pipe.adaptation {
            Adaptation::Done { steps, ms, choice } => Some((steps, ms, choice.keeps_adapted())),
            _ => None,
        };
        if let (Some((steps, ms, kept)), false) = (done, self.adapted_logged) {
            log::info!(
                "LP_ADAPTED at={:.1}ms steps={steps} refine={ms:.1}ms choose={:.1}ms kept_adapted={kept} frame={:.1}ms",
                now_ms(),
                self.doc.pipe.timings.choose,
                self.frame_ms
            );
        }
        self.adapted_logged = done.is_some();
        if matches!(
            self.doc.pipe.adaptation,
            Adaptation::Running { .. } | Adaptation::Choosing { .. }
        ) {
            self.adapt_frames.push(self.frame_ms);
        } else {
            log_times("LP_ADAPT_FRAMES frames", &mut self.adapt_frames);
        }
        if let Some(line) = self.timing_log.take() {
            log::info!("{line} frame={:.2}ms", self.frame_ms);
        }
        let r = |r: Option<Rect>| {
            let r = r.unwrap_or(Rect::NOTHING);
            format!(
                "{:.1},{:.1},{:.1},{:.1}",
                r.min.x, r.min.y, r.max.x, r.max.y
            )
        };
        let layout = format!(
            "LP_LAYOUT workspace={} joint={} latent={}",
            r(self.workspace.last_rect),
            r(self.joint.last_rect),
            r(self.latent.last_rect)
        );
        if layout != self.layout_log {
            log::info!("{layout}");
            self.layout_log = layout;
        }
    }
}

const GAP: f32 = 10.0;
/// Height of a view's title row.
const TITLE_H: f32 = 26.0;
/// Canvas width per unit height: workspace 3:4, joint space 181:146, latent square 1:1.
const ASPECTS: [f32; 3] = [0.75, 181.0 / 146.0, 1.0];

/// How the three views are arranged.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Layout {
    /// Side by side, canvases of this height.
    Row(f32),
    /// Workspace of this height on the left; joint and latent stacked on the right, this wide.
    Columns(f32, f32),
    /// One above the other.
    Stacked,
}

fn view_layout(avail: Vec2, narrow: bool) -> Layout {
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
fn column(ui: &mut Ui, width: f32, add: impl FnOnce(&mut Ui, f32)) {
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
fn title_row(ui: &mut Ui, title: &str, hint: &str, controls: impl FnOnce(&mut Ui)) {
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

/// RGBA image → PNG bytes.
fn encode_png(image: &egui::ColorImage) -> Result<Vec<u8>, png::EncodingError> {
    let [w, h] = image.size;
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w as u32, h as u32);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header()?;
        let rgba: Vec<u8> = image
            .pixels
            .iter()
            .flat_map(|c: &Color32| c.to_srgba_unmultiplied())
            .collect();
        writer.write_image_data(&rgba)?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_malformed_link_shows_the_default_and_keeps_the_link() {
        let sent = "v=1&o=cNaN,0,1&zz";
        let app = LatentPlanApp::with_state(AppState::default(), sent);
        assert_eq!(app.doc.full_scene(), crate::doc::default_scene());
        let m = app.doc.messages.last().expect("a message");
        assert_eq!(m.level, Level::Error);
        assert!(
            m.text.contains("share link") && m.text.contains("default scene"),
            "{}",
            m.text
        );
        assert_eq!(m.copy.as_deref(), Some(format!("#{sent}").as_str()));
        // Nothing is written over the address bar until the scene is edited.
        assert_eq!(app.fragment_written, sent);
        assert_eq!(app.fragment_rev, app.doc.revision);
    }

    #[test]
    fn a_good_link_loads_and_posts_nothing() {
        let mut doc_scene = crate::doc::default_scene();
        doc_scene.obstacles.truncate(1);
        let shared = share::Shared {
            scene: doc_scene.clone(),
            planner: Default::default(),
            criterion: Default::default(),
        };
        let app = LatentPlanApp::with_state(AppState::default(), &share::encode(&shared));
        assert_eq!(app.doc.scene.obstacles, doc_scene.obstacles);
        assert!(app.doc.messages.is_empty());
    }
}
