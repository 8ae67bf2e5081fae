//! A short explanation of the method in plain words, and the keyboard shortcuts.

use super::section::{Header, Open, Section};
use crate::doc::Doc;
use crate::link::lesson::{Lesson, Panel};
use egui::Ui;

/// The teaching panel.
#[derive(Debug, Default)]
pub struct TeachView;

const STEPS: [(&str, &str); 5] = [
    (
        "The problem",
        "A two-link arm must move from a start pose to a goal pose without touching the gray obstacles. Each pose is a pair of joint angles (θ1, θ2), so every pose is a point in the joint-space view, and the poses that collide form the gray region there.",
    ),
    (
        "The trick",
        "A neural network (the generator of a conditional GAN) takes a point z of the unit square — the latent space — and the obstacle picture, and returns a pose. It was trained so that every z gives a pose that does not collide. Colours show which z went where: the same colour in the latent square and in joint space.",
    ),
    (
        "Why it helps",
        "The latent square has no obstacles at all. Any line drawn in it — a straight line, or the shortest route found by A* over a 128 × 128 grid of latents — turns into a collision-free motion of the arm. Planning becomes drawing in an empty square.",
    ),
    (
        "Honest limits",
        "The network is learned, so it makes mistakes: darkened latents map into a collision, and it never reaches all of the free space (the IoU). Where the obstacles cut the free space into separate pieces, it is trained to cover only the largest one: reaching the others would mean crossing obstacles. Every path here is therefore checked exactly, and an invalid one is marked with a red ×.",
    ),
    (
        "Try it",
        "Drag the obstacles and watch the mapping bend around them. Drag the start or goal in any view. Press Play to see the arm move. Hover a view to see the same point in the other two.",
    ),
];

const KEYS: [(&str, &str); 11] = [
    (
        "V C R P E",
        "tools: select, circle, rectangle, paint, erase",
    ),
    ("Delete", "remove the selected shape"),
    ("N", "random scene from the paper's distribution"),
    ("Space", "play / pause"),
    ("Home, ⬅ ➡", "rewind, scrub"),
    (
        "1 2 3 4",
        "planner: straight, latent A*, joint A*, RRT-Connect",
    ),
    ("Ctrl+Z, Ctrl+Y", "undo, redo"),
    ("L", "light / dark theme"),
    ("F1 or ?", "this help"),
    ("Drag a file", "import a scene (.json)"),
    ("Touch", "tap and drag work as with a mouse"),
];

impl TeachView {
    /// Shows the panel.
    fn panel_ui(&mut self, ui: &mut Ui) {
        for (head, body) in STEPS {
            ui.strong(head);
            ui.label(body);
            ui.add_space(4.0);
        }
        ui.weak("Paper: T. Ando et al., \"Collision-free path planning in the latent space through cGANs\", CoRL 2020.");
        ui.add_space(6.0);
        ui.strong("Keyboard");
        egui::Grid::new("keys").num_columns(2).show(ui, |ui| {
            for (k, what) in KEYS {
                ui.monospace(k);
                ui.label(what);
                ui.end_row();
            }
        });
    }
}

impl Section for TeachView {
    fn name(&self) -> &'static str {
        "teach"
    }

    fn panel(&self) -> Panel {
        Panel::Teach
    }

    fn header(&self, _: &Lesson) -> Header {
        Header::new("How it works", Open::Setting)
    }

    fn ui(&mut self, ui: &mut Ui, _: &mut Doc) {
        self.panel_ui(ui);
    }
}
