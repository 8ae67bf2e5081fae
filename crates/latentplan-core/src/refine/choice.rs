//! Which map to use after adaptation ([`Choice`]): both maps scored by the exact check, edge
//! precision on the latent grid and coverage of the target piece, in one pass
//! ([`Choice::between`]) or spread over time budgets ([`Choosing`]).

use std::time::Duration;

use serde::{Deserialize, Serialize};
use web_time::Instant;

use super::Target;
use crate::collision::CollisionChecker;
use crate::cspace::JointGrid;
use crate::latent::{self, LatentMap};
use crate::metrics;
use crate::metrics::map::EdgeTally;

/// A map's exact figures on its target ([`Choice::between`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MapScore {
    /// Edge precision on the 128 × 128 latent grid.
    pub edge_precision: f64,
    /// Coverage of the target piece.
    pub coverage: f64,
}

/// The shipped map's coverage from which it is good enough to keep when its edges are more
/// often free than the adapted map's (the coverage goal of issue 15's "must").
pub const KEEP_SHIPPED_COVERAGE: f64 = 0.7;

/// Which map to use after adaptation, by the exact check: the shipped map is kept when it
/// already covers [`KEEP_SHIPPED_COVERAGE`] of the target piece and more of its latent edges
/// are free than the adapted map's. Adaptation pulls the map over the whole piece, up to its
/// boundary; where the shipped map already holds (the paper's scenes), that costs validity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Choice {
    /// The shipped map's figures.
    pub shipped: MapScore,
    /// The adapted map's figures.
    pub adapted: MapScore,
}

impl Choice {
    /// Scores both maps of the scene of `checker` against `target`.
    pub fn between(
        shipped: &dyn LatentMap,
        adapted: &dyn LatentMap,
        checker: &CollisionChecker,
        target: &Target,
    ) -> Choice {
        Choosing::new(shipped, adapted, checker, target)
            .advance(checker, Duration::MAX)
            .expect("an unbounded budget scores both maps")
    }

    /// Whether the adapted map is the one to use.
    pub fn keeps_adapted(&self) -> bool {
        !(self.shipped.coverage >= KEEP_SHIPPED_COVERAGE
            && self.shipped.edge_precision > self.adapted.edge_precision)
    }
}

/// The scoring behind [`Choice::between`], spread over calls of a time budget each, so that
/// an interactive caller never stalls a frame on the 2 × 64,770 exact segment checks; the same
/// choice in the end.
#[derive(Debug, Clone)]
pub struct Choosing {
    shipped: (EdgeTally, f64),
    adapted: (EdgeTally, f64),
}

impl Choosing {
    /// Starts scoring both maps (maps their latents, checks no edge yet).
    pub fn new(
        shipped: &dyn LatentMap,
        adapted: &dyn LatentMap,
        checker: &CollisionChecker,
        target: &Target,
    ) -> Choosing {
        let grid = JointGrid::EVALUATION;
        let z = latent::cell_centres(grid.n1, grid.n2);
        let start = |map: &dyn LatentMap| {
            (
                EdgeTally::of_map(map, checker),
                metrics::map::coverage(&target.piece, &map.map(&z)),
            )
        };
        Choosing {
            shipped: start(shipped),
            adapted: start(adapted),
        }
    }

    /// Checks edges, a latent row at a time, until `budget` is spent (at least one row);
    /// returns the choice once both maps are scored.
    pub fn advance(&mut self, checker: &CollisionChecker, budget: Duration) -> Option<Choice> {
        let t0 = Instant::now();
        loop {
            let tally = if self.shipped.0.is_done() {
                &mut self.adapted.0
            } else {
                &mut self.shipped.0
            };
            let done = tally.advance(checker, 1) && self.adapted.0.is_done();
            if done {
                break;
            }
            if t0.elapsed() >= budget {
                return None;
            }
        }
        let score = |(tally, coverage): &(EdgeTally, f64)| MapScore {
            edge_precision: tally.precision().unwrap_or(0.0),
            coverage: *coverage,
        };
        Some(Choice {
            shipped: score(&self.shipped),
            adapted: score(&self.adapted),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::{obstacle_scene, quick, small_generator};
    use super::super::{RefineConfig, Refiner, Start};
    use super::*;
    use crate::metrics::SceneTruth;

    #[test]
    fn the_choice_keeps_a_shipped_map_that_already_holds_and_not_a_collapsed_one() {
        let mask = obstacle_scene();
        let truth = SceneTruth::new(&mask, None);
        let target = Target::new(&truth.cspace, None).expect("free space");
        let identity = small_generator(&mask).identity_like();
        let collapsed = small_generator(&mask).with_constant_offset([-8.0, -8.0]);
        // The identity leaks into the obstacle; the collapsed map's edges are all free but it
        // covers a single point.
        let c = Choice::between(&collapsed, &identity, &truth.checker, &target);
        assert!(c.shipped.coverage < KEEP_SHIPPED_COVERAGE);
        assert!(c.shipped.edge_precision > c.adapted.edge_precision, "{c:?}");
        assert!(c.keeps_adapted());
        let refined = {
            let mut r = Refiner::new(
                &identity,
                target.clone(),
                RefineConfig {
                    start: Start::Identity,
                    ..quick()
                },
            );
            r.run(60, None);
            r.map()
        };
        let c = Choice::between(&refined, &identity, &truth.checker, &target);
        assert!(c.shipped.coverage >= KEEP_SHIPPED_COVERAGE, "{c:?}");
        assert!(
            !c.keeps_adapted(),
            "the refined map holds, the identity leaks: {c:?}"
        );
    }

    #[test]
    fn choosing_in_small_budgets_makes_the_choice_of_one_pass() {
        let mask = obstacle_scene();
        let truth = SceneTruth::new(&mask, None);
        let target = Target::new(&truth.cspace, None).expect("free space");
        let identity = small_generator(&mask).identity_like();
        let collapsed = small_generator(&mask).with_constant_offset([-8.0, -8.0]);
        let whole = Choice::between(&collapsed, &identity, &truth.checker, &target);
        let mut choosing = Choosing::new(&collapsed, &identity, &truth.checker, &target);
        let mut calls = 1;
        let chunked = loop {
            if let Some(c) = choosing.advance(&truth.checker, std::time::Duration::ZERO) {
                break c;
            }
            calls += 1;
        };
        // A zero budget checks one latent row a call: 128 rows of each map.
        assert_eq!(calls, 2 * crate::metrics::map::EDGE_GRID);
        assert_eq!(chunked, whole);
    }
}
