//! A planner arena on one scene (after Planner Arena, but run in the caller's process, a part
//! at a time): seeded random connected queries, each planned by every planner of the app's
//! menu on every latent map given (the shipped one, the adapted one), with the share valid
//! without repair, the joint length relative to grid A*'s on the same query, and the time.
//!
//! The app runs it off its UI thread a slice at a time ([`Arena::advance`], the outcomes sent
//! to a copy of the arena by [`Arena::extend`]) and the CLI in one go
//! (`latentplan bench success --scene FILE --seed N`); both print [`Summary::table`], which is
//! the same on the same scene, seed and maps except for the times.
//!
//! # Example
//! ```
//! use latentplan_core::{arena::Arena, latent::IdentityMap, planner::PlanContext, Scene};
//! let scene = Scene::from_json(r#"{"version": 1, "obstacles": [{"circle": {"center": [1.4, 0.0], "radius": 0.2}}]}"#)
//!     .expect("a valid scene");
//! let ctx = PlanContext::new(&scene.mask(), &IdentityMap).with_grid_size(32);
//! let mut arena = Arena::new(&ctx, 5, 1, vec!["identity".into()]).expect("connected queries");
//! assert!(!arena.advance(&[&ctx], std::time::Duration::ZERO), "one job a call at the least");
//! arena.finish(&[&ctx]);
//! let summary = arena.summary();
//! let grid = summary.rows.iter().find(|r| r.planner == "grid-astar").expect("a row");
//! assert_eq!(grid.valid, 5, "the joint grid planner solves every connected query");
//! assert_eq!(grid.median_ratio, 1.0);
//! ```

use std::fmt::Write as _;
use std::time::Duration;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use web_time::Instant;

use crate::cspace::CSpace;
use crate::kinematics::Joints;
use crate::metrics::median;
use crate::planner::{self, Criterion, PlanContext, PlannerId, Repair};

/// The planners of an arena: the app's menu, latent A* with the paper's joint criterion.
pub const PLANNERS: [PlannerId; 4] = [
    PlannerId::Straight,
    PlannerId::LatentAStar(Criterion::Joint),
    PlannerId::GridAStar,
    PlannerId::RrtConnect,
];

/// Queries of an arena unless chosen otherwise: the page's arena panel and a lesson link's
/// `arena=` where it cannot be read.
pub const DEFAULT_QUERIES: usize = 100;

/// The most queries the page's arena runs: the panel's range and a lesson link's `arena=`.
pub const PAGE_MAX_QUERIES: usize = 1_000;

/// The most queries an arena runs.
pub const MAX_QUERIES: usize = 10_000;

/// Why an arena cannot run.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ArenaError {
    /// N out of range.
    #[error("the arena runs 1 to {MAX_QUERIES} queries, not {0}")]
    Queries(usize),
    /// No two free points joined by free space.
    #[error("the scene has no two connected free poses to plan between")]
    NoQueries,
    /// No map given.
    #[error("the arena needs at least one latent map")]
    NoMap,
    /// An outcome handed to [`Arena::extend`] is not the next job's.
    #[error("outcome {0} of the arena came out of order")]
    OutOfOrder(usize),
}

/// A start and goal drawn uniformly among the free 1° grid points with the same path
/// component (`labels`: [`CSpace::path_components`]), or `None` after 500 tries.
pub fn connected_pair(
    cs: &CSpace,
    labels: &[usize],
    rng: &mut impl Rng,
) -> Option<(Joints, Joints)> {
    let free: Vec<usize> = (0..labels.len())
        .filter(|&k| labels[k] != usize::MAX)
        .collect();
    if free.len() < 2 {
        return None;
    }
    for _ in 0..500 {
        let a = free[rng.random_range(0..free.len())];
        let b = free[rng.random_range(0..free.len())];
        if a != b && labels[a] == labels[b] {
            return Some((cs.grid.point(a), cs.grid.point(b)));
        }
    }
    None
}

/// One query planned by one planner on one map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// The query's index.
    pub query: usize,
    /// The map's index (joint-space planners, which use no map, run once: on map 0).
    pub map: usize,
    /// The planner.
    pub planner: PlannerId,
    /// Valid without repair.
    pub valid: bool,
    /// Joint length (degrees; NaN without a path).
    pub joint_deg: f64,
    /// Wall time (ms).
    pub ms: f64,
}

/// A row of the arena's summary: one planner on one map.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The map's name (`–` for the joint-space planners, which use none).
    pub map: String,
    /// The planner's name.
    pub planner: String,
    /// Queries planned.
    pub queries: usize,
    /// Valid without repair.
    pub valid: usize,
    /// Joint length over grid A*'s on the same query, for each query both solved validly.
    pub ratios: Vec<f64>,
    /// Their median.
    pub median_ratio: f64,
    /// Median wall time (ms).
    pub median_ms: f64,
}

/// The arena's figures so far.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Queries drawn.
    pub queries: usize,
    /// Queries done (every planner on every map).
    pub done: usize,
    /// The seed they were drawn with.
    pub seed: u64,
    /// One row per planner and map.
    pub rows: Vec<Row>,
}

impl Summary {
    /// The table, as the CLI prints it and the app copies it; without `times`, the columns
    /// that can match between two runs only (what the app's and the CLI's tables share).
    pub fn table(&self, times: bool) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{} of {} connected queries (seed {}); joint length relative to grid A* on the same query (median, valid paths)",
            self.done, self.queries, self.seed
        );
        let _ = write!(
            s,
            "{:<10} {:<12} {:>7} {:>12} {:>12}",
            "map", "planner", "queries", "valid raw", "length ×"
        );
        if times {
            let _ = write!(s, " {:>10}", "median ms");
        }
        s.push('\n');
        for r in &self.rows {
            let share = if r.queries == 0 {
                "–".to_owned()
            } else {
                format!(
                    "{} ({:.1}%)",
                    r.valid,
                    100.0 * r.valid as f64 / r.queries as f64
                )
            };
            let ratio = if r.median_ratio.is_finite() {
                format!("{:.3}", r.median_ratio)
            } else {
                "–".to_owned()
            };
            let _ = write!(
                s,
                "{:<10} {:<12} {:>7} {:>12} {:>12}",
                r.map, r.planner, r.queries, share, ratio
            );
            if times {
                let _ = write!(s, " {:>10.2}", r.median_ms);
            }
            s.push('\n');
        }
        s
    }
}

/// The arena: its queries, the maps' names, and the outcomes so far.
#[derive(Debug, Clone)]
pub struct Arena {
    /// Start and goal of each query.
    pub queries: Vec<(Joints, Joints)>,
    /// The maps' names, one per context handed to [`Arena::advance`].
    pub maps: Vec<String>,
    /// Outcomes in the order they were planned.
    pub outcomes: Vec<Outcome>,
    /// The seed.
    pub seed: u64,
    /// The jobs of one query, in order: every latent planner on every map, then each
    /// joint-space planner once (on map 0). Outcome `q · jobs.len() + j` is job `j` of query `q`.
    jobs: Vec<(usize, PlannerId)>,
    /// Jobs done.
    next: usize,
}

impl Arena {
    /// `n` seeded connected queries on the scene of `ctx` (its 1° C-space and path components),
    /// for the maps named `maps`.
    ///
    /// # Errors
    /// `n` out of 1 to [`MAX_QUERIES`], no map, or no connected free poses.
    pub fn new(
        ctx: &PlanContext<'_>,
        n: usize,
        seed: u64,
        maps: Vec<String>,
    ) -> Result<Arena, ArenaError> {
        if !(1..=MAX_QUERIES).contains(&n) {
            return Err(ArenaError::Queries(n));
        }
        if maps.is_empty() {
            return Err(ArenaError::NoMap);
        }
        let cs = ctx.cspace();
        let labels = cs.path_components(ctx.checker());
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let queries: Vec<_> = (0..n)
            .map_while(|_| connected_pair(cs, &labels, &mut rng))
            .collect();
        Arena::with_queries(queries, seed, maps)
    }

    /// An arena of the queries `queries` (drawn elsewhere: another [`Arena::new`]'s, for a copy
    /// that is sent the outcomes with [`Arena::extend`]), for the maps named `maps`.
    ///
    /// # Errors
    /// More than [`MAX_QUERIES`] queries, none, or no map.
    pub fn with_queries(
        queries: Vec<(Joints, Joints)>,
        seed: u64,
        maps: Vec<String>,
    ) -> Result<Arena, ArenaError> {
        if queries.len() > MAX_QUERIES {
            return Err(ArenaError::Queries(queries.len()));
        }
        if maps.is_empty() {
            return Err(ArenaError::NoMap);
        }
        if queries.is_empty() {
            return Err(ArenaError::NoQueries);
        }
        let mut jobs = Vec::new();
        for m in 0..maps.len() {
            jobs.extend(PLANNERS.iter().filter(|p| p.is_latent()).map(|p| (m, *p)));
        }
        jobs.extend(PLANNERS.iter().filter(|p| !p.is_latent()).map(|p| (0, *p)));
        Ok(Arena {
            queries,
            maps,
            outcomes: Vec::new(),
            seed,
            jobs,
            next: 0,
        })
    }

    /// Whether every query is done.
    pub fn is_done(&self) -> bool {
        self.next >= self.queries.len() * self.jobs.len()
    }

    /// Queries fully done.
    pub fn queries_done(&self) -> usize {
        self.next / self.jobs.len()
    }

    /// Plans jobs until `budget` is spent (at least one), on `contexts` (one per map, of the
    /// same scene); returns whether the arena is done. RRT-Connect is seeded with the arena's
    /// seed.
    ///
    /// # Panics
    /// When `contexts` has fewer entries than the arena has maps.
    pub fn advance(&mut self, contexts: &[&PlanContext<'_>], budget: Duration) -> bool {
        assert!(
            contexts.len() >= self.maps.len(),
            "one context per map of the arena"
        );
        let t0 = Instant::now();
        while !self.is_done() {
            let n = self.jobs.len();
            let (query, (map, id)) = (self.next / n, self.jobs[self.next % n]);
            let (a, b) = self.queries[query];
            let planner = id.build(self.seed);
            let t = Instant::now();
            let plan = planner::plan(planner.as_ref(), contexts[map], a, b, &Repair::none());
            let ms = t.elapsed().as_secs_f64() * 1e3;
            let (valid, joint_deg) = match plan {
                Ok(p) => (p.is_valid(), p.length_joint_deg()),
                Err(_) => (false, f64::NAN),
            };
            self.outcomes.push(Outcome {
                query,
                map,
                planner: id,
                valid,
                joint_deg,
                ms,
            });
            self.next += 1;
            if t0.elapsed() >= budget {
                break;
            }
        }
        self.is_done()
    }

    /// Takes outcomes planned elsewhere (by an arena of the same queries and maps, in its
    /// order), as if this arena had planned them.
    ///
    /// # Errors
    /// An outcome that is not this arena's next job (the arena keeps those before it).
    pub fn extend(&mut self, outcomes: &[Outcome]) -> Result<(), ArenaError> {
        for o in outcomes {
            let n = self.jobs.len();
            let next = (!self.is_done()).then(|| (self.next / n, self.jobs[self.next % n]));
            if next != Some((o.query, (o.map, o.planner))) {
                return Err(ArenaError::OutOfOrder(self.next));
            }
            self.outcomes.push(*o);
            self.next += 1;
        }
        Ok(())
    }

    /// Plans every job left on `contexts` (as [`Arena::advance`] without a budget).
    pub fn finish(&mut self, contexts: &[&PlanContext<'_>]) {
        while !self.advance(contexts, Duration::MAX) {}
    }

    /// Grid A*'s valid joint length on `query`, if it solved it (its outcome found by its
    /// place in the run, not by a search).
    fn grid_length(&self, query: usize) -> Option<f64> {
        let j = self
            .jobs
            .iter()
            .position(|(_, id)| *id == PlannerId::GridAStar)?;
        self.outcomes
            .get(query * self.jobs.len() + j)
            .filter(|o| o.valid)
            .map(|o| o.joint_deg)
    }

    /// An outcome's joint length over grid A*'s on its query (NaN where either is invalid).
    pub fn ratio(&self, o: &Outcome) -> f64 {
        match (o.valid, self.grid_length(o.query)) {
            (true, Some(g)) if g > 0.0 => o.joint_deg / g,
            (true, Some(_)) => 1.0,
            _ => f64::NAN,
        }
    }

    /// One line per outcome: `map,planner,query,start1,start2,goal1,goal2,valid,joint_deg,ratio,ms`.
    pub fn csv(&self) -> String {
        let mut s = String::from(
            "map,planner,query,start_theta1,start_theta2,goal_theta1,goal_theta2,valid_raw,joint_deg,length_ratio,ms\n",
        );
        for o in &self.outcomes {
            let (a, b) = self.queries[o.query];
            let map = if o.planner.is_latent() {
                self.maps[o.map].as_str()
            } else {
                "-"
            };
            let _ = writeln!(
                s,
                "{map},{},{},{},{},{},{},{},{},{},{}",
                o.planner,
                o.query,
                a.x,
                a.y,
                b.x,
                b.y,
                o.valid,
                o.joint_deg,
                self.ratio(o),
                o.ms
            );
        }
        s
    }

    /// The figures of the queries fully done.
    pub fn summary(&self) -> Summary {
        let done = self.queries_done();
        let mut rows = Vec::new();
        for (m, map) in self.maps.iter().enumerate() {
            for id in PLANNERS.iter().filter(|p| p.is_latent()) {
                rows.push(self.row(map, *id, |o| o.map == m, done));
            }
        }
        for id in PLANNERS.iter().filter(|p| !p.is_latent()) {
            rows.push(self.row("–", *id, |_| true, done));
        }
        Summary {
            queries: self.queries.len(),
            done,
            seed: self.seed,
            rows,
        }
    }

    fn row(&self, map: &str, id: PlannerId, on: impl Fn(&Outcome) -> bool, done: usize) -> Row {
        let mine: Vec<&Outcome> = self
            .outcomes
            .iter()
            .filter(|o| o.planner == id && o.query < done && on(o))
            .collect();
        let ratios: Vec<f64> = mine
            .iter()
            .map(|o| self.ratio(o))
            .filter(|r| r.is_finite())
            .collect();
        Row {
            map: map.to_owned(),
            planner: id.to_string(),
            queries: mine.len(),
            valid: mine.iter().filter(|o| o.valid).count(),
            median_ratio: median(ratios.clone()),
            ratios,
            median_ms: median(mine.iter().map(|o| o.ms).collect()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::latent::IdentityMap;
    use crate::mask::Mask;
    use crate::scene::Scene;

    fn disk() -> Scene {
        Scene::from_json(
            r#"{"version": 1, "obstacles": [{"circle": {"center": [1.4, 0.0], "radius": 0.2}}]}"#,
        )
        .expect("valid")
    }

    #[test]
    fn an_arena_in_parts_equals_one_in_one_go_and_counts_every_job() {
        let mask = disk().mask();
        let ctx = PlanContext::new(&mask, &IdentityMap).with_grid_size(32);
        let maps = vec!["a".to_owned(), "b".to_owned()];
        let mut whole = Arena::new(&ctx, 6, 9, maps.clone()).expect("runs");
        whole.finish(&[&ctx, &ctx]);
        assert!(whole.is_done());
        let mut parts = Arena::new(&ctx, 6, 9, maps).expect("runs");
        let mut calls = 0;
        while !parts.advance(&[&ctx, &ctx], Duration::ZERO) {
            calls += 1;
        }
        assert!(calls > 6, "a zero budget plans one job a call");
        assert_eq!(
            whole.queries, parts.queries,
            "the same seed draws the same queries"
        );
        // 2 latent planners × 2 maps + 2 joint-space planners, per query.
        assert_eq!(whole.outcomes.len(), 6 * 6);
        let (a, b) = (whole.summary(), parts.summary());
        assert_eq!(a.table(false), b.table(false));
        assert_eq!(a.rows.len(), 6);
        assert_eq!(a.done, 6);
        let csv = whole.csv();
        assert_eq!(csv.lines().count(), 1 + 36);
        // A different seed draws other queries.
        let other = Arena::new(&ctx, 6, 10, vec!["a".into()]).expect("runs");
        assert_ne!(other.queries, whole.queries);
    }

    #[test]
    fn a_copy_extended_with_the_outcomes_is_the_arena() {
        let mask = disk().mask();
        let ctx = PlanContext::new(&mask, &IdentityMap).with_grid_size(32);
        let mut planned = Arena::new(&ctx, 4, 3, vec!["a".into()]).expect("runs");
        planned.finish(&[&ctx]);
        let mut copy =
            Arena::with_queries(planned.queries.clone(), 3, vec!["a".into()]).expect("a copy");
        let (first, rest) = planned.outcomes.split_at(5);
        copy.extend(first).expect("in order");
        assert!(!copy.is_done());
        assert_eq!(copy.queries_done(), 1, "one query has 4 jobs");
        copy.extend(rest).expect("in order");
        assert!(copy.is_done());
        assert_eq!(copy.summary(), planned.summary());
        assert_eq!(copy.csv(), planned.csv());
        // An outcome out of order, or past the end, is refused.
        let mut other =
            Arena::with_queries(planned.queries.clone(), 3, vec!["a".into()]).expect("a copy");
        assert_eq!(
            other.extend(&planned.outcomes[1..2]),
            Err(ArenaError::OutOfOrder(0))
        );
        assert_eq!(
            copy.extend(&planned.outcomes[..1]),
            Err(ArenaError::OutOfOrder(16))
        );
        assert_eq!(
            Arena::with_queries(Vec::new(), 3, vec!["a".into()]).err(),
            Some(ArenaError::NoQueries)
        );
    }

    #[test]
    fn bad_arenas_say_why() {
        let ctx = PlanContext::new(&Mask::EMPTY, &IdentityMap).with_grid_size(8);
        assert_eq!(
            Arena::new(&ctx, 0, 1, vec!["m".into()]).err(),
            Some(ArenaError::Queries(0))
        );
        assert_eq!(
            Arena::new(&ctx, MAX_QUERIES + 1, 1, vec!["m".into()]).err(),
            Some(ArenaError::Queries(MAX_QUERIES + 1))
        );
        assert_eq!(
            Arena::new(&ctx, 3, 1, vec![]).err(),
            Some(ArenaError::NoMap)
        );
        let mut full = Mask::EMPTY;
        for r in 0..crate::mask::ROWS {
            for c in 0..crate::mask::COLS {
                full.set(r, c, true);
            }
        }
        let ctx = PlanContext::new(&full, &IdentityMap).with_grid_size(8);
        assert_eq!(
            Arena::new(&ctx, 3, 1, vec!["m".into()]).err(),
            Some(ArenaError::NoQueries)
        );
    }
}
