//! What survives a reload: [`AppState`] (local storage in the browser, a file natively).

use serde::{Deserialize, Serialize};

use crate::doc::Options;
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
    /// The map, adaptation and replanning choices (the document's [`Options`]).
    pub options: Options,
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
            options: Options::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipeline::MapChoice;

    #[test]
    fn the_options_survive_a_reload_and_missing_ones_take_their_defaults() {
        let state = AppState {
            options: Options {
                map: MapChoice::Generator,
                adapt: false,
                replan: true,
            },
            ..AppState::default()
        };
        let text = serde_json::to_string(&state).expect("serialisable");
        let back: AppState = serde_json::from_str(&text).expect("readable");
        assert_eq!(back.options, state.options);
        // Settings stored before a field existed keep the rest and default the new one.
        let old: AppState =
            serde_json::from_str(r#"{"seed": 9, "options": {"replan": true}}"#).expect("readable");
        assert_eq!(old.seed, 9);
        assert_eq!(
            old.options,
            Options {
                replan: true,
                ..Options::default()
            }
        );
    }
}
