//! The options the scene is planned and shown with, outside what a share link carries: the map,
//! adaptation, replanning, the seed and colouring by obstacle. The pipeline reads them through
//! [`Doc::inputs`]; settings and lesson links set them here.

use super::Doc;
use crate::pipeline::MapChoice;

impl Doc {
    /// Which map the scene is planned on: the exact chart or the generator.
    pub fn map(&self) -> MapChoice {
        self.map
    }

    /// Chooses the map.
    pub fn set_map(&mut self, map: MapChoice) {
        self.map = map;
    }

    /// Whether the generator's map adapts to the scene (the *Adapt to this scene* toggle).
    pub fn adapt(&self) -> bool {
        self.adapt
    }

    /// Turns adaptation on or off.
    pub fn set_adapt(&mut self, adapt: bool) {
        self.adapt = adapt;
    }

    /// Whether latent A* replans around what its path collides with.
    pub fn replan(&self) -> bool {
        self.replan
    }

    /// Turns replanning around collisions on or off.
    pub fn set_replan(&mut self, replan: bool) {
        self.replan = replan;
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
