//! Adapting the map to the scene off the UI thread ([`crate::background`]): once an edit ends,
//! the background refines the shipped generator toward the target piece, sends its map every
//! few hundred milliseconds (shown, planned on and validated here as it comes), then scores the
//! shipped and the adapted map exactly, and the better one is shown. A new edit drops the
//! adaptation under way; once it ends, another starts from the shipped generator.

use std::sync::Arc;

use super::{Inputs, Pipeline, shipped_map};
use crate::background::{Finished, Job, MappedGrid, Outcome, SceneMap};
use crate::platform::now_ms;
use latentplan_core::cspace::TargetPiece;
use latentplan_core::refine::Choice;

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
    /// The steps are done; the shipped and the adapted map are being scored exactly.
    Choosing {
        /// Steps done.
        steps: usize,
    },
    /// Finished after `steps`, in `ms` of refinement time; `choice` says which map is shown.
    Done {
        /// Steps done.
        steps: usize,
        /// Refinement time (ms), the chart's build included.
        ms: f64,
        /// Whether the map was regressed toward the piece's exact chart (else by the cover
        /// objective, where the piece has no chart).
        toward_chart: bool,
        /// The shipped and the adapted map by the exact check; the shipped one is kept where
        /// it already holds ([`Choice::keeps_adapted`]).
        choice: Choice,
    },
    /// The scene cannot be adapted to (no free space), or the adaptation failed.
    Failed(&'static str),
}

/// Toward what a map was adapted, in a user's words: the exact chart, or (`toward_chart`
/// false) the free piece by the cover objective, where the piece has no chart.
pub fn toward(toward_chart: bool) -> &'static str {
    if toward_chart {
        "toward the exact chart"
    } else {
        "toward the free piece (it has no chart)"
    }
}

/// The scene's adaptation, under way in the background or done: its ticket, the start's and
/// goal's nearest 1° grid points its target piece was last checked for, and that piece.
pub(super) struct Adapting {
    ticket: u64,
    query: (usize, usize),
    /// The target piece's first grid point and size.
    piece: (usize, usize),
    /// Whether its first map arrived (logged as `LP_ADAPT_FIRST`).
    first_seen: bool,
    /// Whether its end arrived.
    ended: bool,
}

impl Adapting {
    /// Whether the background is still working on it.
    pub(super) fn under_way(&self) -> bool {
        !self.ended
    }
}

impl Pipeline {
    /// Asks the background to adapt the shipped map to the target piece once nothing is being
    /// dragged and `inputs.adapt` asks for it, or shows the shipped map again where it does
    /// not. Returns whether the map changed.
    pub(super) fn adapt(&mut self, inputs: &Inputs, interacting: bool) -> bool {
        if self.shipped.is_none() {
            return false;
        }
        if !inputs.adapt {
            self.drop_adapting();
            self.adaptation = Adaptation::Off;
            if self.adapted_shown {
                let map = shipped_map(self.shipped.as_ref());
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
        if self.adapting.as_ref().is_some_and(|a| a.query == query) {
            return false;
        }
        let Some(piece) = self
            .ctx
            .cspace()
            .target_piece(Some((inputs.start, inputs.goal)))
        else {
            self.drop_adapting();
            self.adaptation = Adaptation::Failed("no collision-free configuration");
            return false;
        };
        let id = (piece.points[0], piece.points.len());
        match self.adapting.as_mut() {
            Some(a) if a.piece == id => {
                a.query = query;
                false
            }
            _ => {
                self.begin_adapting(inputs, piece, query);
                true
            }
        }
    }

    /// Drops the adaptation, stopping the background's work on it.
    pub(super) fn drop_adapting(&mut self) {
        if self.adapting.take().is_some_and(|a| a.under_way()) {
            self.cancel_background();
        }
    }

    /// Starts adapting the shipped map toward `piece` in the background, for start and goal at
    /// grid points `query`.
    fn begin_adapting(&mut self, inputs: &Inputs, piece: TargetPiece, query: (usize, usize)) {
        self.drop_adapting();
        let Some(shipped) = &self.shipped else {
            return;
        };
        let id = (piece.points[0], piece.points.len());
        let ticket = self.background.submit(Job::Adapt {
            shipped: Box::new(shipped.clone()),
            mask: inputs.mask,
            points: piece.points,
            holds_query: piece.holds_query,
            steps: self.adapt_budget,
        });
        self.adapting = Some(Adapting {
            ticket,
            query,
            piece: id,
            first_seen: false,
            ended: false,
        });
        crate::console::emit(
            "LP_ADAPT_START",
            serde_json::json!({"at": now_ms(), "off_thread": self.background.off_thread()}),
        );
        self.adaptation = Adaptation::Running {
            steps: 0,
            of: self.adapt_budget,
        };
        self.timings.adapt = 0.0;
        self.timings.adapt_steps = 0;
        // Where no worker runs, the whole adaptation ran just now: show where it got.
        if !self.background.off_thread() {
            for f in self.background.take() {
                self.receive_adapt(f);
            }
        }
    }

    /// Takes what the background sent for the adaptation under way: its map so far (shown)
    /// or its end (the better map shown). Returns whether the map changed.
    pub(super) fn receive_adapt(&mut self, f: Finished) -> bool {
        let Some(a) = self.adapting.as_mut().filter(|a| a.ticket == f.ticket) else {
            return false;
        };
        let Some(shipped) = &self.shipped else {
            return false;
        };
        a.ended |= f.last;
        let of = self.adapt_budget;
        match f.outcome {
            Outcome::AdaptProgress { steps, map, grid } => {
                if !a.first_seen {
                    a.first_seen = true;
                    crate::console::emit(
                        "LP_ADAPT_FIRST",
                        serde_json::json!({"at": now_ms(), "steps": steps, "ms": f.ms}),
                    );
                }
                let map = match map.into_map(shipped) {
                    Ok(map) => map,
                    Err(why) => {
                        log::error!("an adapted map could not be read: {why}");
                        return false;
                    }
                };
                self.timings.adapt = f.ms;
                self.timings.adapt_steps = steps;
                self.adaptation = if steps >= of {
                    Adaptation::Choosing { steps }
                } else {
                    Adaptation::Running { steps, of }
                };
                self.show_map_with(SceneMap::Generator(Arc::new(map)), true, Some(grid));
                true
            }
            Outcome::Adapted(Ok(end)) => {
                self.timings.adapt = end.refine_ms;
                self.timings.adapt_steps = end.steps;
                self.timings.choose = end.choose_ms;
                self.adaptation = Adaptation::Done {
                    steps: end.steps,
                    ms: end.refine_ms,
                    toward_chart: end.toward_chart,
                    choice: end.choice,
                };
                let adapted = end.choice.keeps_adapted();
                // The samples are the kept map's: shown with it, for the metrics to score.
                match adapted.then(|| end.map.into_map(shipped)) {
                    Some(Ok(map)) => {
                        self.show_map_with(
                            SceneMap::Generator(Arc::new(map)),
                            true,
                            Some(end.grid),
                        );
                        self.mapped_samples = Some(end.samples);
                    }
                    Some(Err(why)) => {
                        log::error!("the adapted map could not be read: {why}");
                        self.show_map(shipped_map(Some(shipped)), false);
                    }
                    None => {
                        self.show_map(shipped_map(Some(shipped)), false);
                        self.mapped_samples = Some(end.samples);
                    }
                }
                true
            }
            Outcome::Adapted(Err(why)) => {
                log::error!("adapting the map failed: {why}");
                self.adaptation = Adaptation::Failed("the adaptation failed (see the log)");
                if self.adapted_shown {
                    let map = shipped_map(Some(shipped));
                    self.show_map(map, false);
                    return true;
                }
                false
            }
            Outcome::Chart(_) | Outcome::Arena(_) | Outcome::Recorded(_) => false,
        }
    }

    /// Makes `map` the scene's map (`adapted`: the adapted one): the grid is mapped again, the
    /// path replanned, the metrics recomputed on later frames.
    pub(super) fn show_map(&mut self, map: SceneMap, adapted: bool) {
        self.show_map_with(map, adapted, None);
    }

    /// [`Pipeline::show_map`] with the grid's images `grid` where the background mapped them.
    pub(super) fn show_map_with(&mut self, map: SceneMap, adapted: bool, grid: Option<MappedGrid>) {
        self.map = map;
        self.adapted_shown = adapted;
        self.samples = None;
        self.mapped_samples = None;
        self.metrics = None;
        self.map_grid_from(super::FULL, grid.and_then(MappedGrid::into_grid));
    }
}
