//! What survives a reload: [`AppState`] (local storage in the browser, a file natively).

use serde::{Deserialize, Serialize};

use crate::plan::{Criterion, PlannerKind};
use crate::views::workspace::Tool;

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
    /// Which map: the exact chart of the free piece, or the generator.
    pub map: crate::pipeline::MapChoice,
    /// Adapt the generator's map to the scene in front of the user.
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
            map: crate::pipeline::MapChoice::default(),
            adapt: true,
            replan: false,
        }
    }
}
