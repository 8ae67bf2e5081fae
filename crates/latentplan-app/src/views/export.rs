//! Share and export: the share link, the path (CSV, JSON), the scene (JSON; also imported by
//! file or drag-and-drop) and a PNG of the views.

use egui::Ui;
use latentplan_core::Scene;
use latentplan_core::kinematics;

use super::section::{Header, Open, Section};
use crate::doc::{Doc, End, Level};
use crate::link;
use crate::link::lesson::{Lesson, Panel};
use crate::platform;

/// What the export panel asks the app to do after the frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExportAction {
    /// Take a screenshot and save the views as PNG.
    Png,
}

/// The share and export panel.
#[derive(Default)]
pub struct ExportView {
    /// Files opened through the picker.
    pub inbox: platform::Inbox,
    /// Native: a path to import from.
    path: String,
    /// The lesson link being put together.
    lesson: Lesson,
    /// The last lesson link written.
    lesson_link: String,
    /// What the panel asked for this frame, until the app takes it.
    pub action: Option<ExportAction>,
}

/// A checkbox for each of `items`, ticked where `set` holds it.
fn toggles<T: Ord + Copy, const N: usize>(
    ui: &mut Ui,
    set: &mut std::collections::BTreeSet<T>,
    items: [(T, &str); N],
) {
    ui.horizontal_wrapped(|ui| {
        for (item, label) in items {
            let mut on = set.contains(&item);
            if ui.checkbox(&mut on, label).changed() {
                if on {
                    set.insert(item);
                } else {
                    set.remove(&item);
                }
            }
        }
    });
}

impl ExportView {
    /// The lesson-link builder: what to hide, where the tour starts, the seed; then the link.
    fn lesson_ui(&mut self, ui: &mut Ui, doc: &mut Doc) {
        use crate::link::lesson::{Panel, Show, TourStep};
        ui.weak(
            "A share link for a class: the scene as it is now, with the controls you tick \
             hidden, the tour open at a step, and a fixed seed.",
        );
        ui.label("Hide:");
        toggles(
            ui,
            &mut self.lesson.hide,
            Panel::ALL.map(|p| (p, p.label())),
        );
        ui.label("Show:");
        toggles(ui, &mut self.lesson.show, Show::ALL.map(|s| (s, s.label())));
        ui.horizontal(|ui| {
            let label = ui.label("Tour:");
            let text = self.lesson.tour.map_or("no tour", TourStep::title);
            egui::ComboBox::from_id_salt("lesson-tour")
                .selected_text(text)
                .show_ui(ui, |ui| {
                    ui.selectable_value(&mut self.lesson.tour, None, "no tour");
                    for step in TourStep::ALL {
                        ui.selectable_value(&mut self.lesson.tour, Some(step), step.title());
                    }
                })
                .response
                .labelled_by(label.id);
        });
        ui.horizontal(|ui| {
            let mut fixed = self.lesson.seed.is_some();
            ui.checkbox(&mut fixed, "Fix the seed")
                .on_hover_text("RRT-Connect's seed and the next random scene's");
            let mut seed = self.lesson.seed.unwrap_or(doc.seed());
            if fixed {
                ui.add(egui::DragValue::new(&mut seed));
            }
            self.lesson.seed = fixed.then_some(seed);
        });
        if ui
            .button("Copy lesson link")
            .on_hover_text("Copy the link; it opens the page as set here")
            .clicked()
        {
            let fragment = link::encode(&doc.shared(), &self.lesson);
            self.lesson_link = format!("{}#{fragment}", platform::base_url());
            ui.ctx().copy_text(self.lesson_link.clone());
            doc.notify(Level::Info, "lesson link copied to the clipboard");
        }
        if !self.lesson_link.is_empty() {
            let mut text = self.lesson_link.as_str();
            ui.add(
                egui::TextEdit::singleline(&mut text)
                    .desired_width(f32::INFINITY)
                    .id_salt("lesson-link"),
            )
            .on_hover_text("The lesson link");
        }
    }

    /// Shows the panel; what it asks the app to do goes to [`ExportView::action`].
    fn panel_ui(&mut self, ui: &mut Ui, doc: &mut Doc) {
        let mut action = None;
        ui.horizontal_wrapped(|ui| {
            if ui.button("Copy share link").on_hover_text("The link holds the scene, start, goal and planner; opening it restores them exactly.").clicked() {
                let link = format!("{}#{}", platform::base_url(), link::encode(&doc.shared(), &Lesson::default()));
                ui.ctx().copy_text(link);
                doc.notify(Level::Info, "share link copied to the clipboard");
            }
        });
        egui::CollapsingHeader::new("Link for a lesson")
            .default_open(false)
            .show(ui, |ui| self.lesson_ui(ui, doc));
        ui.horizontal_wrapped(|ui| {
            ui.label("Path:");
            let has_path = doc.pipe.path.is_ok();
            if ui
                .add_enabled(has_path, egui::Button::new("CSV"))
                .on_hover_text("index, latent z1 z2, θ1 θ2 (degrees), tip x y")
                .clicked()
            {
                save(
                    doc,
                    "latentplan-path.csv",
                    "text/csv",
                    path_csv(doc).into_bytes(),
                );
            }
            if ui
                .add_enabled(has_path, egui::Button::new("JSON"))
                .on_hover_text("Planner, validity, latent and joint paths")
                .clicked()
            {
                save(
                    doc,
                    "latentplan-path.json",
                    "application/json",
                    path_json(doc).into_bytes(),
                );
            }
            ui.label("Views:");
            if ui
                .button("PNG")
                .on_hover_text("A picture of the three views")
                .clicked()
            {
                action = Some(ExportAction::Png);
            }
        });
        ui.horizontal_wrapped(|ui| {
            ui.label("Scene:");
            if ui
                .button("Export JSON")
                .on_hover_text("The scene in the project's JSON format, with start and goal")
                .clicked()
            {
                save(
                    doc,
                    "latentplan.scene.json",
                    "application/json",
                    doc.full_scene().to_json().into_bytes(),
                );
            }
            if cfg!(target_arch = "wasm32") {
                if ui
                    .button("Import…")
                    .on_hover_text("Open a scene JSON file (or drop one onto the page)")
                    .clicked()
                {
                    platform::pick_file(&self.inbox, ui.ctx());
                }
            } else {
                let r = ui.add(
                    egui::TextEdit::singleline(&mut self.path)
                        .hint_text("path/to/scene.json")
                        .desired_width(140.0),
                );
                let go = ui
                    .button("Import")
                    .on_hover_text("Read a scene JSON file (or drop one onto the window)")
                    .clicked();
                if go || (r.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter))) {
                    let text = std::fs::read_to_string(&self.path).map_err(|e| e.to_string());
                    self.inbox.borrow_mut().push((self.path.clone(), text));
                }
            }
        });
        ui.weak("Drop a scene .json anywhere to import it.");
        if action.is_some() {
            self.action = action;
        }
    }

    /// Imports files from the picker and from drag-and-drop.
    pub fn take_files(&mut self, ctx: &egui::Context, doc: &mut Doc) {
        let dropped = ctx.input(|i| i.raw.dropped_files.clone());
        for f in dropped {
            platform::read_dropped(f, &self.inbox, ctx);
        }
        let files: Vec<_> = self.inbox.borrow_mut().drain(..).collect();
        for (name, text) in files {
            match text.and_then(|t| Scene::from_json(&t).map_err(|e| e.to_string())) {
                Ok(scene) => {
                    doc.load(scene);
                    doc.notify(Level::Info, format!("imported {name}"));
                }
                Err(e) => doc.notify(
                    Level::Error,
                    format!("could not import {name}: {e} — the scene is unchanged"),
                ),
            }
        }
    }
}

fn save(doc: &mut Doc, name: &str, mime: &str, bytes: Vec<u8>) {
    match platform::save_file(name, mime, &bytes) {
        Ok(msg) => doc.notify(Level::Info, msg),
        Err(e) => doc.notify(Level::Error, e),
    }
}

/// The path as CSV: one row per vertex.
pub fn path_csv(doc: &Doc) -> String {
    let mut out = String::from("index,z1,z2,theta1_deg,theta2_deg,tip_x,tip_y\n");
    if let Ok(p) = &doc.pipe.path {
        for (i, (z, q)) in p.latent.iter().zip(&p.joints).enumerate() {
            let tip = kinematics::forward(*q).tip;
            out.push_str(&format!(
                "{i},{},{},{},{},{},{}\n",
                z.x, z.y, q.x, q.y, tip.x, tip.y
            ));
        }
    }
    out
}

/// The path as JSON.
pub fn path_json(doc: &Doc) -> String {
    let (latent, joints) = match &doc.pipe.path {
        Ok(p) => (
            p.latent.iter().map(|z| [z.x, z.y]).collect::<Vec<_>>(),
            p.joints.iter().map(|q| [q.x, q.y]).collect::<Vec<_>>(),
        ),
        Err(_) => (Vec::new(), Vec::new()),
    };
    let v = serde_json::json!({
        "planner": doc.planner().to_string(),
        "criterion": doc.criterion().to_string(),
        "mapping": doc.pipe.source_name(),
        "start": [doc.end(End::Start).x, doc.end(End::Start).y],
        "goal": [doc.end(End::Goal).x, doc.end(End::Goal).y],
        "valid": doc.pipe.path.is_ok() && doc.pipe.collision.is_none(),
        "first_collision": doc.pipe.collision.map(|c| [c.theta.x, c.theta.y]),
        "latent": latent,
        "joints_deg": joints,
        "scene": doc.full_scene().to_value(),
    });
    serde_json::to_string_pretty(&v).unwrap_or_default()
}

impl Section for ExportView {
    fn name(&self) -> &'static str {
        "export"
    }

    fn panel(&self) -> Panel {
        Panel::Share
    }

    fn header(&self, _: &Lesson) -> Header {
        Header::new("Share & export", Open::Initially(true))
    }

    fn ui(&mut self, ui: &mut Ui, doc: &mut Doc) {
        self.panel_ui(ui, doc);
    }
}
