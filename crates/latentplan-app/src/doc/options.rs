//! The options the scene is planned and shown with, outside what a share link carries: the map,
//! adaptation and replanning ([`Options`], stored with the app's settings), the seed and
//! colouring by obstacle. The pipeline reads them through [`Doc::inputs`]; the panels, settings
//! and lesson links set them here.

use serde::{Deserialize, Serialize};

use super::Doc;
use crate::pipeline::MapChoice;

/// How the scene is planned: plain settings with no invariant between them, kept with the app's
/// stored settings ([`crate::app::AppState`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default)]
pub struct Options {
    /// Which map the scene is planned on: the exact chart or the generator.
    pub map: MapChoice,
    /// Adapt the generator's map to the scene (the *Adapt to this scene* toggle).
    pub adapt: bool,
    /// Where the latent path collides, replan in the latent square around it.
    pub replan: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            map: MapChoice::default(),
            adapt: true,
            replan: false,
        }
    }
}

impl Doc {
    /// The map, adaptation and replanning choices.
    pub fn options(&self) -> Options {
        self.options
    }

    /// The map, adaptation and replanning choices, to change (the pipeline sees the change on
    /// its next update).
    pub fn options_mut(&mut self) -> &mut Options {
        &mut self.options
    }

    /// The seed of RRT-Connect, of the arena's queries and of random scenes.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Sets the seed (a lesson link's `seed`).
    pub fn set_seed(&mut self, seed: u64) {
        self.seed = seed;
    }

    /// Whether the C-space obstacles are coloured by the obstacle that causes them.
    pub fn colour_by_obstacle(&self) -> bool {
        self.colour_by_obstacle
    }

    /// Turns colouring by obstacle on or off (its colours are computed, or dropped, by
    /// [`Doc::update_obstacle_colours`]).
    pub fn set_colour_by_obstacle(&mut self, on: bool) {
        self.colour_by_obstacle = on;
    }
}
