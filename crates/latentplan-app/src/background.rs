//! Work off the UI thread: in the browser a Web Worker running this same wasm module (a second
//! instance, started from the module the page already compiled), natively a thread, behind one
//! interface. The UI thread [submits](Background::submit) a [`Job`] and [takes](Background::take)
//! what finished on a later frame; it keeps drawing and planning on the map it has meanwhile.
//!
//! Where no worker can run (a browser without module workers, a worker that failed to start or
//! died), the jobs run on the UI thread instead, as they did before there was a worker: slower
//! frames, the same results.

use std::sync::Arc;

use latentplan_core::arena::{self, Arena};
use latentplan_core::chart::Chart;
use latentplan_core::collision::CollisionChecker;
use latentplan_core::cspace::TargetPiece;
use latentplan_core::kinematics::Joints;
use latentplan_core::latent::IdentityMap;
use latentplan_core::latent::LatentMap;
use latentplan_core::mask::Mask;
use latentplan_core::model::SceneGenerator;
use latentplan_core::planner::{
    self, LatentGrid, PlanContext, PlanError, PlannerId, Request, Trace,
};
use latentplan_core::refine::{Choice, RefineConfig, Refiner, Target};

use crate::platform::now_ms;

#[cfg(not(target_arch = "wasm32"))]
mod native;
#[cfg(target_arch = "wasm32")]
mod web;

#[cfg(not(target_arch = "wasm32"))]
use native as imp;
#[cfg(target_arch = "wasm32")]
use web as imp;

#[cfg(target_arch = "wasm32")]
pub use web::{prestart, worker_main};

/// Called, from any thread, when the background has sent something for [`Background::take`]:
/// the app asks for a frame then, so it need not draw frames to poll while a job runs.
pub type Waker = std::sync::Arc<dyn Fn() + Send + Sync>;

/// A scene's latent map as the app holds it: by its kind, so that a job can be sent its parts.
#[derive(Clone)]
pub enum SceneMap {
    /// The identity (no model).
    Identity,
    /// The generator folded on the scene: the shipped one or an adapted one.
    Generator(Arc<SceneGenerator>),
    /// The exact chart of a free piece.
    Chart(Arc<Chart>),
}

impl SceneMap {
    /// The map.
    pub fn latent(&self) -> Arc<dyn LatentMap> {
        match self {
            SceneMap::Identity => Arc::new(IdentityMap),
            SceneMap::Generator(g) => g.clone(),
            SceneMap::Chart(c) => c.clone(),
        }
    }

    /// The map, borrowed.
    pub fn as_latent(&self) -> &dyn LatentMap {
        match self {
            SceneMap::Identity => &IdentityMap,
            SceneMap::Generator(g) => &**g,
            SceneMap::Chart(c) => &**c,
        }
    }
}

impl std::fmt::Debug for SceneMap {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            SceneMap::Identity => "SceneMap::Identity",
            SceneMap::Generator(_) => "SceneMap::Generator",
            SceneMap::Chart(_) => "SceneMap::Chart",
        })
    }
}

/// A piece of work for the background.
#[derive(Debug, Clone)]
pub enum Job {
    /// The exact chart of a free piece of the scene of `mask` ([`Chart::new`]).
    Chart {
        /// The scene's obstacle mask.
        mask: Mask,
        /// The piece's points of the 1° evaluation grid.
        points: Vec<usize>,
        /// Whether the piece holds both start and goal.
        holds_query: bool,
    },
    /// The generator's map adapted to a free piece ([`Refiner`]) for `steps` steps, its
    /// progress sent every [`PROGRESS_MS`], then scored against the shipped map ([`Choice`]).
    Adapt {
        /// The shipped generator folded on the scene.
        shipped: Box<SceneGenerator>,
        /// The scene's obstacle mask.
        mask: Mask,
        /// The piece's points of the 1° evaluation grid.
        points: Vec<usize>,
        /// Whether the piece holds both start and goal.
        holds_query: bool,
        /// Refinement steps.
        steps: usize,
    },
    /// A planner arena ([`Arena`]) on the scene of `mask`: its queries drawn, then every
    /// planner on every map, the outcomes sent every [`PROGRESS_MS`].
    Arena {
        /// The scene's obstacle mask.
        mask: Mask,
        /// The maps, by name.
        maps: Vec<(String, SceneMap)>,
        /// Queries to draw.
        queries: usize,
        /// The seed of the queries and of RRT-Connect.
        seed: u64,
    },
    /// A planner's first search from `start` to `goal` recorded for a replay
    /// ([`Trace::recording`]).
    Record {
        /// The scene's obstacle mask.
        mask: Mask,
        /// The map shown.
        map: SceneMap,
        /// Its planner grid, mapped and checked already (else mapped here).
        grid: Option<MappedGrid>,
        /// Start.
        start: Joints,
        /// Goal.
        goal: Joints,
        /// The planner.
        planner: PlannerId,
        /// RRT-Connect's seed.
        seed: u64,
    },
}

/// How often an adaptation sends its map so far (ms of refinement; the first comes sooner).
pub const PROGRESS_MS: f64 = 300.0;

/// An adapted map as it arrives: the map itself natively, its weights from a Web Worker (read
/// with the shipped map as the template, [`AdaptedMap::into_map`]).
#[derive(Debug, Clone)]
pub enum AdaptedMap {
    /// The map.
    Map(Box<SceneGenerator>),
    /// Its weights ([`SceneGenerator::to_bytes`]).
    Bytes(Vec<u8>),
}

impl AdaptedMap {
    /// The map, its weights read into `template`'s architecture where they came as bytes.
    ///
    /// # Errors
    /// Where the bytes do not fit the template (a bug).
    pub fn into_map(self, template: &SceneGenerator) -> Result<SceneGenerator, String> {
        match self {
            AdaptedMap::Map(g) => Ok(*g),
            AdaptedMap::Bytes(b) => template.with_bytes(&b).map_err(|e| e.to_string()),
        }
    }
}

/// Which kind a job is: what its outcome is when it could not run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JobKind {
    /// [`Job::Chart`].
    Chart,
    /// [`Job::Adapt`].
    Adapt,
    /// [`Job::Arena`].
    Arena,
    /// [`Job::Record`].
    Record,
}

impl Job {
    /// Its kind.
    pub fn kind(&self) -> JobKind {
        match self {
            Job::Chart { .. } => JobKind::Chart,
            Job::Adapt { .. } => JobKind::Adapt,
            Job::Arena { .. } => JobKind::Arena,
            Job::Record { .. } => JobKind::Record,
        }
    }
}

impl JobKind {
    /// The outcome of a job of this kind that did not finish, and why.
    fn failed(self, why: String) -> Outcome {
        match self {
            JobKind::Chart => Outcome::Chart(Err(why)),
            JobKind::Adapt => Outcome::Adapted(Err(why)),
            JobKind::Arena => Outcome::Arena(Err(why)),
            JobKind::Record => Outcome::Recorded(Err(why)),
        }
    }
}

/// What a job came to.
#[derive(Debug, Clone)]
pub enum Outcome {
    /// The chart with its images of the planner's grid, or why there is none.
    Chart(Result<ChartMapped, String>),
    /// An adaptation's map so far (not its last message).
    AdaptProgress {
        /// Steps done.
        steps: usize,
        /// The map after them.
        map: AdaptedMap,
        /// Its images of the planner's 128 × 128 latent grid and their checks, done here so
        /// that the UI thread need not.
        grid: MappedGrid,
    },
    /// An adaptation's end, or why it failed.
    Adapted(Result<Adaptation, String>),
    /// A part of an arena (its progress, or with [`Finished::last`] its end), or why it
    /// could not run.
    Arena(Result<ArenaPart, String>),
    /// A recorded search, or why there is none (the planner's error).
    Recorded(Result<Trace, String>),
}

/// What an arena sends: its queries with its first message, then the outcomes planned since
/// the last (in the arena's order, for [`Arena::extend`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ArenaPart {
    /// The queries drawn (the first message only; empty after).
    pub queries: Vec<(Joints, Joints)>,
    /// Outcomes planned since the last message.
    pub outcomes: Vec<arena::Outcome>,
}

/// A chart built in the background.
#[derive(Debug, Clone)]
pub struct ChartMapped {
    /// The chart.
    pub chart: Box<Chart>,
    /// Its images of the planner's 128 × 128 latent grid and their checks, done here so that
    /// the UI thread need not (the inverse through the chart's warps takes 10–13 ms natively).
    pub grid: MappedGrid,
    /// Its images of the 181 × 146 metric samples (the cell centres of the evaluation grid),
    /// mapped here for the same reason.
    pub samples: Vec<Joints>,
}

/// A finished adaptation.
#[derive(Debug, Clone)]
pub struct Adaptation {
    /// Steps done.
    pub steps: usize,
    /// Refinement time (ms), the chart's build included.
    pub refine_ms: f64,
    /// Time scoring both maps (ms).
    pub choose_ms: f64,
    /// The shipped and the adapted map by the exact check.
    pub choice: Choice,
    /// Whether the map was regressed toward the piece's exact chart (else by the cover
    /// objective, where the piece has no chart).
    pub toward_chart: bool,
    /// The adapted map.
    pub map: AdaptedMap,
    /// Its images of the planner's 128 × 128 latent grid and their checks.
    pub grid: MappedGrid,
    /// The 181 × 146 metric samples' images under the map the choice keeps (the adapted one
    /// or the shipped one), mapped here so that the UI thread only scores them.
    pub samples: Vec<Joints>,
}

/// The planner's full latent grid under a map, mapped and checked off the UI thread.
#[derive(Debug, Clone, PartialEq)]
pub struct MappedGrid {
    /// Each node's configuration ([`LatentGrid::generate`]).
    pub thetas: Vec<Joints>,
    /// Whether each collides or is not a number ([`PlanContext::node_collides`]).
    pub collides: Vec<bool>,
}

impl MappedGrid {
    /// `grid`'s images with their checks `collides`.
    pub fn of(grid: &LatentGrid, collides: &[bool]) -> MappedGrid {
        MappedGrid {
            thetas: grid.thetas().to_vec(),
            collides: collides.to_vec(),
        }
    }

    /// The planner's full grid and its checks again; `None` where the images are not a full
    /// grid's.
    pub fn into_grid(self) -> Option<(LatentGrid, Vec<bool>)> {
        LatentGrid::from_thetas(crate::pipeline::FULL, self.thetas).map(|g| (g, self.collides))
    }
}

/// The images of the planner's full latent grid under `map`, with their exact check.
fn grid_images(map: &dyn LatentMap, checker: &CollisionChecker) -> MappedGrid {
    let grid = LatentGrid::generate(map, crate::pipeline::FULL);
    MappedGrid {
        collides: grid.collisions(checker),
        thetas: grid.thetas().to_vec(),
    }
}

/// A finished job.
#[derive(Debug, Clone)]
pub struct Finished {
    /// The ticket [`Background::submit`] gave the job.
    pub ticket: u64,
    /// What it came to.
    pub outcome: Outcome,
    /// How long the job itself ran (ms), where it ran.
    pub ms: f64,
    /// Whether it ran off the UI thread.
    pub off_thread: bool,
    /// Whether this is the job's last message (an adaptation sends its progress first).
    pub last: bool,
}

/// Does `job`, timed, handing what it sends before its end to `progress`.
fn run(ticket: u64, job: Job, off_thread: bool, progress: &mut dyn FnMut(Finished)) -> Finished {
    let t = now_ms();
    let outcome = match job {
        Job::Adapt {
            shipped,
            mask,
            points,
            holds_query,
            steps,
        } => {
            let checker = CollisionChecker::new(&mask);
            let mut sent = |steps: usize, map: SceneGenerator| {
                progress(Finished {
                    ticket,
                    outcome: Outcome::AdaptProgress {
                        steps,
                        grid: grid_images(&map, &checker),
                        map: AdaptedMap::Map(Box::new(map)),
                    },
                    ms: now_ms() - t,
                    off_thread,
                    last: false,
                });
            };
            Outcome::Adapted(Ok(adapt(
                &shipped,
                &checker,
                points,
                holds_query,
                steps,
                &mut sent,
            )))
        }
        Job::Arena {
            mask,
            maps,
            queries,
            seed,
        } => {
            let mut sent = |part: ArenaPart| {
                progress(Finished {
                    ticket,
                    outcome: Outcome::Arena(Ok(part)),
                    ms: now_ms() - t,
                    off_thread,
                    last: false,
                });
            };
            Outcome::Arena(run_arena(&mask, &maps, queries, seed, &mut sent))
        }
        Job::Record {
            mask,
            map,
            grid,
            start,
            goal,
            planner,
            seed,
        } => {
            let mut ctx = PlanContext::new(&mask, map.latent());
            if let Some((mapped, collides)) = grid.and_then(MappedGrid::into_grid) {
                ctx.set_map(map.latent(), Some(mapped));
                ctx.set_node_collides(collides);
            }
            Outcome::Recorded(
                record_search(&ctx, start, goal, planner, seed).map_err(|e| e.to_string()),
            )
        }
        Job::Chart {
            mask,
            points,
            holds_query,
        } => {
            let piece = TargetPiece {
                points,
                holds_query,
            };
            let checker = CollisionChecker::new(&mask);
            Outcome::Chart(
                Chart::new(&checker, &piece)
                    .map(|chart| ChartMapped {
                        grid: grid_images(&chart, &checker),
                        samples: latentplan_core::metrics::samples(&chart),
                        chart: Box::new(chart),
                    })
                    .map_err(|e| e.to_string()),
            )
        }
    };
    Finished {
        ticket,
        outcome,
        ms: now_ms() - t,
        off_thread,
        last: true,
    }
}

/// Adapts `shipped` to the piece `points` of the scene of `mask` for `steps` steps, handing
/// the map so far to `progress` about every [`PROGRESS_MS`] (the first after a third of that)
/// and once the steps are done, then scores both maps.
///
/// The map is regressed toward the piece's exact chart ([`RefineConfig::toward_chart`], with a
/// free-border head, as `latentplan … --map chart-adapted`, which keeps the adapted map
/// without a choice), built here first; where the piece has no chart, toward the piece itself
/// by the cover objective ([`RefineConfig::default`], as `--map adapted`).
fn adapt(
    shipped: &SceneGenerator,
    checker: &CollisionChecker,
    points: Vec<usize>,
    holds_query: bool,
    steps: usize,
    progress: &mut dyn FnMut(usize, SceneGenerator),
) -> Adaptation {
    let piece = TargetPiece {
        points,
        holds_query,
    };
    let t = now_ms();
    let chart = Chart::new(checker, &piece);
    let chart_ms = now_ms() - t;
    if let Err(why) = &chart {
        log::warn!("adapting by the cover objective: the piece has no chart ({why})");
    }
    let toward_chart = chart.is_ok();
    let (start, target, config) = match &chart {
        Ok(chart) => (
            shipped.with_free_border(),
            Target::toward_chart(piece, chart, checker),
            RefineConfig::toward_chart(),
        ),
        Err(_) => (
            shipped.clone(),
            Target::from_piece(piece),
            RefineConfig::default(),
        ),
    };
    let config = RefineConfig { steps, ..config };
    let mut refiner = Refiner::new(&start, target, config);
    let mut slice = PROGRESS_MS / 3.0;
    while refiner.steps() < steps {
        let budget = std::time::Duration::from_secs_f64(slice / 1e3);
        refiner.run(steps - refiner.steps(), Some(budget));
        if refiner.steps() < steps {
            progress(refiner.steps(), refiner.map());
        }
        slice = PROGRESS_MS;
    }
    let refine_ms = chart_ms + refiner.elapsed().as_secs_f64() * 1e3;
    let t = now_ms();
    // The last steps' map, or the best checkpoint's where the run diverged.
    let (map, from_checkpoint) = refiner.result();
    if from_checkpoint {
        log::info!("adaptation diverged: its best checkpoint is handed over");
    }
    // The adapted map, shown while both maps are scored.
    progress(refiner.steps(), map.clone());
    let choice = Choice::between(shipped, &map, checker, refiner.target());
    let choose_ms = now_ms() - t;
    let kept: &dyn LatentMap = if choice.keeps_adapted() {
        &map
    } else {
        shipped
    };
    Adaptation {
        steps: refiner.steps(),
        refine_ms,
        choose_ms,
        toward_chart,
        samples: latentplan_core::metrics::samples(kept),
        choice,
        grid: grid_images(&map, checker),
        map: AdaptedMap::Map(Box::new(map)),
    }
}

/// Records `planner`'s first search from `start` to `goal` on `ctx` (no replanning), for a
/// replay.
///
/// # Errors
/// The endpoints' errors ([`PlanError`]: out of limits, in collision), or the planner's own.
fn record_search(
    ctx: &PlanContext<'_>,
    start: Joints,
    goal: Joints,
    planner: PlannerId,
    seed: u64,
) -> Result<Trace, PlanError> {
    planner::check_endpoints(ctx.checker(), start, goal)?;
    let mut trace = Trace::recording();
    planner
        .build(seed)
        .search_traced(ctx, &Request::new(start, goal), &mut trace)?;
    Ok(trace)
}

/// Draws `n` queries on the scene of `mask` and plans them on `maps`, handing the queries and
/// then the outcomes to `progress` about every [`PROGRESS_MS`]; returns the outcomes left.
fn run_arena(
    mask: &Mask,
    maps: &[(String, SceneMap)],
    n: usize,
    seed: u64,
    progress: &mut dyn FnMut(ArenaPart),
) -> Result<ArenaPart, String> {
    // One C-space for all (the first context computes it).
    let mut contexts: Vec<PlanContext<'_>> = Vec::new();
    for (_, m) in maps {
        let ctx = PlanContext::new(mask, m.latent());
        contexts.push(match contexts.first() {
            Some(first) => ctx.with_cspace(first.cspace().clone()),
            None => ctx,
        });
    }
    let Some(first) = contexts.first() else {
        return Err(arena::ArenaError::NoMap.to_string());
    };
    let names = maps.iter().map(|(name, _)| name.clone()).collect();
    let mut arena = Arena::new(first, n, seed, names).map_err(|e| e.to_string())?;
    let refs: Vec<&PlanContext<'_>> = contexts.iter().collect();
    let mut queries = arena.queries.clone();
    let mut sent = 0;
    let slice = std::time::Duration::from_secs_f64(PROGRESS_MS / 1e3);
    while !arena.advance(&refs, slice) {
        progress(ArenaPart {
            queries: std::mem::take(&mut queries),
            outcomes: arena.outcomes[sent..].to_vec(),
        });
        sent = arena.outcomes.len();
    }
    Ok(ArenaPart {
        queries,
        outcomes: arena.outcomes[sent..].to_vec(),
    })
}

/// The UI thread's handle on the background: jobs submitted, in order, one at a time.
pub struct Background {
    worker: imp::Worker,
    next_ticket: u64,
    /// Submitted and not yet taken.
    in_flight: usize,
}

impl Default for Background {
    fn default() -> Self {
        Self::new()
    }
}

impl Background {
    /// A background whose worker starts with the first job.
    pub fn new() -> Self {
        Background {
            worker: imp::Worker::new(),
            next_ticket: 1,
            in_flight: 0,
        }
    }

    /// Calls `waker` whenever the background sends something (set it before the worker
    /// starts: a worker already running keeps the waker it started with).
    pub fn set_waker(&mut self, waker: Waker) {
        self.worker.set_waker(waker);
    }

    /// Whether a job is in flight off the UI thread: until it sends something (and the
    /// [waker](Background::set_waker) says so) a frame has nothing to take.
    pub fn busy_off_thread(&self) -> bool {
        self.in_flight > 0 && self.off_thread()
    }

    /// Starts the worker now rather than with the first job.
    pub fn warm_up(&mut self) {
        self.worker.warm_up();
    }

    /// Hands `job` to the background; returns its ticket.
    pub fn submit(&mut self, job: Job) -> u64 {
        let ticket = self.next_ticket;
        self.next_ticket += 1;
        self.in_flight += 1;
        self.worker.submit(ticket, job);
        ticket
    }

    /// What the jobs sent since the last call (progress and ends), in order.
    pub fn take(&mut self) -> Vec<Finished> {
        let done = self.worker.take();
        let ended = done.iter().filter(|f| f.last).count();
        self.in_flight = self.in_flight.saturating_sub(ended);
        done
    }

    /// Jobs submitted and not yet taken.
    pub fn in_flight(&self) -> usize {
        self.in_flight
    }

    /// Drops every job submitted so far, of every kind: their results never arrive. In the browser the
    /// worker is stopped mid-job and a fresh one starts with the next job; natively the
    /// thread finishes what it is doing and its result is dropped.
    pub fn cancel(&mut self) {
        if self.in_flight > 0 {
            self.worker.cancel();
            self.in_flight = 0;
        }
    }

    /// Waits up to `timeout_ms` for a job in flight to finish (natively; in the browser the
    /// worker's messages arrive only between frames, so this returns at once). For tests and
    /// the command line.
    pub fn wait(&mut self, timeout_ms: f64) {
        if self.in_flight > 0 {
            self.worker.wait(timeout_ms);
        }
    }

    /// Whether jobs run off the UI thread (false once the worker could not start).
    pub fn off_thread(&self) -> bool {
        self.worker.off_thread()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use latentplan_core::Scene;
    use latentplan_core::cspace::{CSpace, JointGrid};
    use latentplan_core::latent::cell_centres;

    fn chart_job() -> (Mask, Job) {
        let mask = Scene::from_json(
            r#"{"version": 1, "obstacles": [{"circle": {"center": [1.4, 0.3], "radius": 0.3}}]}"#,
        )
        .expect("valid scene")
        .mask();
        let checker = CollisionChecker::new(&mask);
        let piece = CSpace::compute_with(&checker, JointGrid::EVALUATION)
            .target_piece(None)
            .expect("free space");
        let job = Job::Chart {
            mask,
            points: piece.points,
            holds_query: false,
        };
        (mask, job)
    }

    fn wait_for_one(bg: &mut Background) -> Finished {
        for _ in 0..600 {
            bg.wait(100.0);
            if let Some(f) = bg.take().into_iter().find(|f| f.last) {
                return f;
            }
        }
        panic!("no job finished within a minute");
    }

    #[test]
    fn a_chart_made_in_the_background_is_the_chart_made_here() {
        let (mask, job) = chart_job();
        let Job::Chart { points, .. } = job.clone() else {
            unreachable!("a chart job")
        };
        let here = Chart::new(
            &CollisionChecker::new(&mask),
            &TargetPiece {
                points,
                holds_query: false,
            },
        )
        .expect("a chart");
        let mut bg = Background::new();
        let ticket = bg.submit(job);
        assert_eq!(bg.in_flight(), 1);
        let done = wait_for_one(&mut bg);
        assert!(done.last);
        assert_eq!(done.ticket, ticket);
        assert!(done.off_thread);
        assert_eq!(bg.in_flight(), 0);
        let Outcome::Chart(Ok(there)) = done.outcome else {
            panic!("no chart: {:?}", done.outcome);
        };
        let z = cell_centres(40, 30);
        assert_eq!(there.chart.map(&z), here.map(&z));
        let ctx = PlanContext::new(&mask, &here);
        assert_eq!(there.grid.thetas, ctx.latent_grid().thetas());
        assert_eq!(there.grid.collides, ctx.node_collides());
    }

    #[test]
    fn cancelled_jobs_never_arrive_and_later_ones_do() {
        let (_, job) = chart_job();
        let mut bg = Background::new();
        let first = bg.submit(job.clone());
        bg.cancel();
        assert_eq!(bg.in_flight(), 0);
        let second = bg.submit(job);
        let done = wait_for_one(&mut bg);
        assert_eq!(done.ticket, second);
        assert_ne!(done.ticket, first);
        // Nothing else comes.
        bg.wait(50.0);
        assert!(bg.take().is_empty());
    }

    #[test]
    fn a_chart_of_no_free_space_is_an_error_not_a_panic() {
        let mut bg = Background::new();
        bg.submit(Job::Chart {
            mask: Mask::EMPTY,
            points: Vec::new(),
            holds_query: false,
        });
        let done = wait_for_one(&mut bg);
        assert!(
            matches!(done.outcome, Outcome::Chart(Err(_))),
            "{:?}",
            done.outcome
        );
    }

    #[test]
    fn an_arena_in_the_background_is_the_arena_planned_here() {
        let (mask, job) = chart_job();
        let Job::Chart { points, .. } = job else {
            unreachable!("a chart job")
        };
        let checker = CollisionChecker::new(&mask);
        let piece = TargetPiece {
            points,
            holds_query: false,
        };
        let chart = Arc::new(Chart::new(&checker, &piece).expect("a chart"));
        let maps = vec![
            ("identity".to_owned(), SceneMap::Identity),
            ("chart".to_owned(), SceneMap::Chart(chart.clone())),
        ];
        let names: Vec<String> = maps.iter().map(|(n, _)| n.clone()).collect();
        let mut bg = Background::new();
        let ticket = bg.submit(Job::Arena {
            mask,
            maps,
            queries: 3,
            seed: 7,
        });
        let mut copy: Option<Arena> = None;
        let mut ended = false;
        for _ in 0..600 {
            bg.wait(100.0);
            for f in bg.take() {
                assert_eq!(f.ticket, ticket);
                let Outcome::Arena(Ok(part)) = f.outcome else {
                    panic!("not an arena's part: {:?}", f.outcome);
                };
                let mut a = match copy.take() {
                    Some(a) => {
                        assert!(part.queries.is_empty(), "queries come once");
                        a
                    }
                    None => Arena::with_queries(part.queries, 7, names.clone()).expect("queries"),
                };
                a.extend(&part.outcomes).expect("in order");
                copy = Some(a);
                ended |= f.last;
            }
            if ended {
                break;
            }
        }
        let copy = copy.expect("the arena's parts");
        assert!(ended && copy.is_done());
        let identity = PlanContext::new(&mask, &IdentityMap);
        let on_chart = PlanContext::new(&mask, &*chart);
        let mut here = Arena::new(&identity, 3, 7, names).expect("queries");
        here.finish(&[&identity, &on_chart]);
        assert_eq!(copy.queries, here.queries);
        assert_eq!(copy.summary().table(false), here.summary().table(false));
    }

    #[test]
    fn an_arena_of_no_free_space_says_so() {
        use latentplan_core::mask::{COLS, ROWS};
        let full = Mask::from_rows([(1 << COLS) - 1; ROWS]);
        let mut bg = Background::new();
        bg.submit(Job::Arena {
            mask: full,
            maps: vec![("identity".into(), SceneMap::Identity)],
            queries: 3,
            seed: 1,
        });
        let done = wait_for_one(&mut bg);
        assert!(
            matches!(&done.outcome, Outcome::Arena(Err(why)) if why.contains("no two connected")),
            "{:?}",
            done.outcome
        );
    }

    #[test]
    fn an_adaptation_in_the_background_sends_its_progress_then_its_choice() {
        let (mask, job) = chart_job();
        let Job::Chart { points, .. } = job else {
            unreachable!("a chart job")
        };
        let (source, problem) = crate::mapping_source();
        assert!(problem.is_none(), "{problem:?}");
        let shipped = source.scene(&mask).expect("the shipped generator");
        let mut bg = Background::new();
        let ticket = bg.submit(Job::Adapt {
            shipped: Box::new(shipped.clone()),
            mask,
            points,
            holds_query: false,
            steps: 4,
        });
        let mut got = Vec::new();
        for _ in 0..600 {
            bg.wait(100.0);
            got.extend(bg.take());
            if got.last().is_some_and(|f| f.last) {
                break;
            }
        }
        assert!(got.iter().all(|f| f.ticket == ticket));
        let last = got.pop().expect("an end");
        assert_eq!(bg.in_flight(), 0);
        for f in &got {
            assert!(
                !f.last && matches!(f.outcome, Outcome::AdaptProgress { steps, .. } if steps <= 4)
            );
        }
        // The last progress is the steps' end, sent before both maps are scored.
        assert!(matches!(
            got.last().map(|f| &f.outcome),
            Some(Outcome::AdaptProgress { steps: 4, .. })
        ));
        let Outcome::Adapted(Ok(end)) = last.outcome else {
            panic!("no adaptation: {:?}", last.outcome);
        };
        assert_eq!(end.steps, 4);
        // The metric samples of the map the choice keeps come with it.
        let kept = if end.choice.keeps_adapted() {
            end.map.clone().into_map(&shipped).expect("a map")
        } else {
            shipped.clone()
        };
        assert_eq!(end.samples, latentplan_core::metrics::samples(&kept));
        let adapted = end.map.into_map(&shipped).expect("a map");
        let z = cell_centres(20, 20);
        assert_ne!(adapted.map(&z), shipped.map(&z), "four steps moved nothing");
    }
}
