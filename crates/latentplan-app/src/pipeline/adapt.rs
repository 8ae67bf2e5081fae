//! Adapting the map to the scene while the page stays responsive: a few refinement steps a
//! frame once an edit ends, then the shipped and the adapted map scored exactly a part a frame
//! ([`Choosing`]), and the better one shown.

use super::{FULL, Inputs, Pipeline, shipped_map};
use crate::platform::now_ms;
use latentplan_core::collision::CollisionChecker;
use latentplan_core::cspace::TargetPiece;
use latentplan_core::latent::LatentMap;
use latentplan_core::model::SceneGenerator;
use latentplan_core::refine::{Choice, Choosing, RefineConfig, Refiner, Target};
use std::sync::Arc;

/// How far the map's adaptation to the scene got.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Adaptation {
    /// Off (the toggle), or nothing to adapt (no model loaded).
    Off,
    /// Waiting for the edit to end.
    Waiting,
    /// Running: steps done of the budget.
    Running {
        /// Steps done.
        steps: usize,
        /// The budget.
        of: usize,
    },
    /// The steps are done; the shipped and the adapted map are being scored exactly, a part
    /// each frame ([`Choosing`]).
    Choosing {
        /// Steps done.
        steps: usize,
    },
    /// Finished after `steps`, in `ms` of refinement time; `choice` says which map is shown.
    Done {
        /// Steps done.
        steps: usize,
        /// Refinement time (ms).
        ms: f64,
        /// The shipped and the adapted map by the exact check; the shipped one is kept where
        /// it already holds ([`Choice::keeps_adapted`]).
        choice: Choice,
    },
    /// The scene cannot be adapted to (no free space).
    Failed(&'static str),
}

/// The scene's refinement, the start's and goal's nearest 1° grid points its target piece was
/// last checked for, and once it is done, which map it chose and whether that was shown.
pub(super) struct Adapting {
    refiner: Refiner,
    query: (usize, usize),
    /// Scoring both maps at the end, spread over frames.
    choosing: Option<Choosing>,
    choice: Option<Choice>,
    final_shown: bool,
}

impl Adapting {
    /// The choice between `shipped` and the adapted map by the exact check, scored a part per
    /// call within `budget_ms` (adding the time to `spent_ms`); `None` until both are scored.
    pub(super) fn choose(
        &mut self,
        shipped: &SceneGenerator,
        checker: &CollisionChecker,
        budget_ms: f64,
        spent_ms: &mut f64,
    ) -> Option<Choice> {
        if self.choice.is_some() {
            return self.choice;
        }
        let t = now_ms();
        if self.choosing.is_none() {
            *spent_ms = 0.0;
        }
        let refiner = &self.refiner;
        let choosing = self.choosing.get_or_insert_with(|| {
            Choosing::new(shipped, &refiner.map(), checker, refiner.target())
        });
        let budget = std::time::Duration::from_secs_f64(budget_ms.max(0.0) / 1e3);
        self.choice = choosing.advance(checker, budget);
        *spent_ms += now_ms() - t;
        self.choice
    }
}

impl Pipeline {
    /// Shows the shipped or the adapted map as `inputs.adapt` asks, and spends about
    /// `budget_ms` on adaptation steps once nothing is being dragged (mapping and planning the
    /// result come on top). Returns whether the map changed.
    pub(super) fn adapt(&mut self, inputs: &Inputs, interacting: bool, budget_ms: f64) -> bool {
        let Some(shipped) = &self.shipped else {
            return false;
        };
        if !inputs.adapt {
            self.adaptation = Adaptation::Off;
            if self.adapted_shown {
                let map = shipped_map(Some(shipped));
                self.show_map(map, false);
                return true;
            }
            return false;
        }
        if interacting {
            return false;
        }
        // The target piece follows start and goal (at their nearest 1° grid points); a new
        // piece starts over from the shipped G.
        let grid = self.ctx.cspace().grid;
        let query = (
            grid.nearest_index(inputs.start),
            grid.nearest_index(inputs.goal),
        );
        if self.adapting.as_ref().is_none_or(|a| a.query != query) {
            let Some(piece) = self
                .ctx
                .cspace()
                .target_piece(Some((inputs.start, inputs.goal)))
            else {
                self.adaptation = Adaptation::Failed("no collision-free configuration");
                return false;
            };
            match self.adapting.as_mut() {
                Some(a) if a.refiner.target().piece == piece => a.query = query,
                _ => {
                    // The set-up (the target's field, the start's scoring) has a frame of its
                    // own; the steps begin on the next.
                    self.begin_adapting(piece, query);
                    return true;
                }
            }
        }
        let Some(a) = self.adapting.as_mut() else {
            return false;
        };
        let done = a.refiner.steps();
        if done < self.adapt_budget {
            // At least one step a frame, so that adaptation always progresses.
            let t = now_ms();
            let budget = std::time::Duration::from_secs_f64(budget_ms.max(0.0) / 1e3);
            let mut steps = a.refiner.run(self.adapt_budget - done, Some(budget));
            if steps == 0 {
                a.refiner.step();
                steps = 1;
            }
            self.timings.adapt_steps = steps;
            self.timings.adapt = now_ms() - t;
            if done == 0 {
                crate::console::emit(
                    "LP_ADAPT_FIRST",
                    serde_json::json!({"at": now_ms(), "steps": steps, "ms": self.timings.adapt}),
                );
            }
        }
        let steps = a.refiner.steps();
        if steps < self.adapt_budget {
            self.adaptation = Adaptation::Running {
                steps,
                of: self.adapt_budget,
            };
            let map = Arc::new(a.refiner.map());
            self.show_map(map, true);
            return true;
        }
        // Done: keep the better of the two maps by the exact check, scored a part a frame.
        let Some(choice) = a.choose(
            shipped,
            self.ctx.checker(),
            budget_ms,
            &mut self.timings.choose,
        ) else {
            self.adaptation = Adaptation::Choosing { steps };
            return false;
        };
        self.adaptation = Adaptation::Done {
            steps,
            ms: a.refiner.elapsed().as_secs_f64() * 1e3,
            choice,
        };
        let adapted = choice.keeps_adapted();
        if a.final_shown && self.adapted_shown == adapted {
            return false;
        }
        a.final_shown = true;
        let map: Arc<dyn LatentMap> = if adapted {
            Arc::new(a.refiner.map())
        } else {
            shipped_map(Some(shipped))
        };
        self.show_map(map, adapted);
        true
    }

    /// Starts adapting the shipped map toward `piece`, for start and goal at grid points
    /// `query`: a refiner from the shipped G, no step done yet.
    fn begin_adapting(&mut self, piece: TargetPiece, query: (usize, usize)) {
        let Some(shipped) = &self.shipped else {
            return;
        };
        let t = now_ms();
        let config = RefineConfig {
            steps: self.adapt_budget,
            ..RefineConfig::default()
        };
        self.adapting = Some(Adapting {
            refiner: Refiner::new(shipped, Target::from_piece(piece), config),
            query,
            choosing: None,
            choice: None,
            final_shown: false,
        });
        let now = now_ms();
        crate::console::emit(
            "LP_ADAPT_START",
            serde_json::json!({"at": now, "setup": now - t}),
        );
        self.adaptation = Adaptation::Running {
            steps: 0,
            of: self.adapt_budget,
        };
    }

    /// Makes `map` the scene's map (`adapted`: the adapted one): the grid is mapped again, the
    /// path replanned, the metrics recomputed on later frames.
    pub(super) fn show_map(&mut self, map: Arc<dyn LatentMap>, adapted: bool) {
        self.map = map;
        self.adapted_shown = adapted;
        self.samples = None;
        self.metrics = None;
        self.map_grid(FULL);
    }
}
