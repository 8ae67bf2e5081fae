//! The toolbar, the keyboard shortcuts and the message strip.

use egui::{Key, Modifiers, RichText, Ui};
use latentplan_core::dataset;

use crate::doc::Level;
use crate::link::lesson::{Panel, TourStep};
use crate::plan::PlannerKind;
use crate::views::planning::toggle_play;
use crate::views::workspace::Tool;

use super::{LatentPlanApp, Theme};

impl LatentPlanApp {
    pub(super) fn random_scene(&mut self) {
        let scene = dataset::random_scene(self.state.seed);
        self.state.seed = self.state.seed.wrapping_add(1);
        self.workspace.selected = None;
        self.doc.load(scene);
    }

    pub(super) fn shortcuts(&mut self, ctx: &egui::Context) {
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
                self.doc.set_planner(p);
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

    /// The toolbar; on a narrow screen (`narrow`) the tools share one menu, the labels are
    /// short and Delete shows only with a shape selected, so that it takes two rows on a phone.
    pub(super) fn toolbar(&mut self, ui: &mut Ui, narrow: bool) {
        ui.horizontal_wrapped(|ui| {
            let title = "Collision-free path planning in the latent space of a cGAN (Ando et al., CoRL 2020)";
            let tools = !self.lesson.hides(Panel::Tools);
            if narrow {
                ui.strong("latentplan").on_hover_text(title);
                if tools {
                    self.narrow_tools(ui);
                }
                self.view_buttons(ui, "?");
            } else {
                ui.heading("latentplan").on_hover_text(title);
                ui.separator();
                if tools {
                    for tool in Tool::ALL {
                        ui.selectable_value(&mut self.workspace.tool, tool, tool.label()).on_hover_text(tool.hint());
                    }
                    self.delete_button(ui);
                    ui.separator();
                    self.scene_buttons(ui, "Random scene");
                    self.history_buttons(ui);
                    ui.separator();
                }
                self.view_buttons(ui, "? How it works");
            }
        });
    }

    /// The editing tools of a narrow toolbar: one menu, Delete only with a shape selected.
    fn narrow_tools(&mut self, ui: &mut Ui) {
        let tool = self.workspace.tool;
        egui::ComboBox::from_id_salt("tool")
            .selected_text(tool.label())
            .show_ui(ui, |ui| {
                for t in Tool::ALL {
                    ui.selectable_value(&mut self.workspace.tool, t, t.label())
                        .on_hover_text(t.hint());
                }
            })
            .response
            .on_hover_text(tool.hint());
        self.history_buttons(ui);
        if self.workspace.selected.is_some() {
            self.delete_button(ui);
        }
        self.scene_buttons(ui, "Random");
    }

    fn delete_button(&mut self, ui: &mut Ui) {
        let can_delete = self.workspace.selected.is_some();
        if ui
            .add_enabled(can_delete, egui::Button::new("Delete"))
            .on_hover_text("Remove the selected shape (Delete)")
            .clicked()
        {
            self.workspace.delete_selected(&mut self.doc);
        }
    }

    fn scene_buttons(&mut self, ui: &mut Ui, random: &str) {
        if ui.button(random).on_hover_text("1–4 circles and rectangles drawn from the paper's distribution, outside the red keep-out zone (N)").clicked() {
            self.random_scene();
        }
        if ui
            .button("Clear")
            .on_hover_text("Remove every obstacle and painted cell")
            .clicked()
        {
            self.doc.clear();
            self.workspace.selected = None;
        }
    }

    fn history_buttons(&mut self, ui: &mut Ui) {
        let (can_undo, can_redo) = self.doc.can_undo();
        if ui
            .add_enabled(can_undo, egui::Button::new("⟲"))
            .on_hover_text("Undo (Ctrl+Z)")
            .clicked()
        {
            self.doc.undo();
        }
        if ui
            .add_enabled(can_redo, egui::Button::new("⟳"))
            .on_hover_text("Redo (Ctrl+Y)")
            .clicked()
        {
            self.doc.redo();
        }
    }

    fn view_buttons(&mut self, ui: &mut Ui, help: &str) {
        let dark = ui.visuals().dark_mode;
        if ui
            .button(if dark { "Light" } else { "Dark" })
            .on_hover_text("Switch theme (L)")
            .clicked()
        {
            self.state.theme = if dark { Theme::Light } else { Theme::Dark };
            self.apply_theme(ui.ctx());
        }
        if !self.lesson.hides(Panel::Teach) {
            ui.toggle_value(&mut self.state.teach_open, help)
                .on_hover_text("The method in plain words, and the keyboard shortcuts (F1)");
        }
        let touring = self.tour.is_some();
        if ui
            .selectable_label(touring, "Tour")
            .on_hover_text("A guided tour in eight steps: the workspace, its C-space, the latent square, the mapping, a plan, a failure and the adaptation that fixes it")
            .clicked()
        {
            if touring {
                self.end_tour();
            } else {
                self.enter_step(TourStep::Workspace);
            }
        }
    }

    pub(super) fn messages(&mut self, ui: &mut Ui) {
        self.doc.expire_info(6.0);
        let mut dismiss = None;
        for (i, m) in self.doc.messages().iter().enumerate() {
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
            self.doc.dismiss(i);
        }
    }
}
