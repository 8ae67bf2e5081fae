//! Everything derived from the scene, recomputed incrementally and progressively.
//!
//! mask → collision checker and exact C-space (1° grid) → the generator's image of the latent
//! grid → start/goal latents (inversion) → path → exact validation; and, once nothing is being
//! dragged, the paper's 181 × 146 samples and metrics. Each step reruns only when its inputs
//! change. While a drag is in progress, the latent grid is first mapped coarsely (64 × 64) when
//! the full 128 × 128 grid would not fit the frame budget, and refined on later frames.
//!
//! With the exact chart chosen ([`MapChoice::Chart`], the default), the map is the chart of the
//! free piece holding start and goal ([`latentplan_core::chart`]), built when an edit ends (or
//! during a drag where it fits the frame): every latent maps to a free pose.
//!
//! With the generator chosen, once an edit ends, the generator adapts to the scene ([`latentplan_core::refine`]): a few
//! refinement steps a frame, each frame's result mapped, planned and validated, until the
//! default budget is spent. A new edit restarts it from the shipped generator.
//!
//! Two overlays derived from the scene are computed on request, for the views to draw: the
//! latent grid bent through the map ([`manifold`]) and the causes of the C-space obstacles
//! ([`causes`]).

use std::sync::Arc;

use glam::DVec2;
use latentplan_core::collision::CollisionChecker;
use latentplan_core::cspace::{CSpace, JointGrid};
use latentplan_core::kinematics::Joints;
use latentplan_core::latent::LatentMap;
use latentplan_core::mask::Mask;
use latentplan_core::metrics::{self, Metrics};
use latentplan_core::model::{MapSource, SceneGenerator};
use latentplan_core::planner::{LatentGrid, PlanContext, PlanError};
use latentplan_core::refine::{self};

use crate::background::{self, Background, SceneMap};
use crate::plan::{Criterion, PlannedPath, PlannerKind};
use crate::platform::now_ms;

mod adapt;
pub mod causes;
mod chart;
pub mod manifold;
mod path;
mod timings;

use adapt::Adapting;
pub use adapt::{Adaptation, toward};
pub use chart::{ChartState, MapChoice};
pub use path::Collision;
pub use timings::Timings;

/// Nodes per side of the paper's A* grid.
pub const FULL: usize = 128;
/// Nodes per side while refining.
pub const COARSE: usize = 64;

/// The map to show for the shipped generator folded on a scene, or the identity without one.
fn shipped_map(shipped: Option<&SceneGenerator>) -> SceneMap {
    match shipped {
        Some(g) => SceneMap::Generator(Arc::new(g.clone())),
        None => SceneMap::Identity,
    }
}

/// What the pipeline is asked to compute.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inputs {
    /// The obstacle mask.
    pub mask: Mask,
    /// Start configuration.
    pub start: Joints,
    /// Goal configuration.
    pub goal: Joints,
    /// The planner.
    pub planner: PlannerKind,
    /// Its criterion.
    pub criterion: Criterion,
    /// Which map: the exact chart or the generator.
    pub map: MapChoice,
    /// Adapt the generator's map to the scene.
    pub adapt: bool,
    /// Where the latent path collides, replan in the latent square around what collided.
    pub replan: bool,
    /// The seed of RRT-Connect.
    pub seed: u64,
}

/// The derived state of one scene.
pub struct Pipeline {
    source: MapSource,
    map: SceneMap,
    /// The shipped generator folded on the current scene (none without a model).
    shipped: Option<SceneGenerator>,
    adapting: Option<Adapting>,
    /// Whether the map shown is the adapted one.
    adapted_shown: bool,
    /// Refinement steps of a full adaptation.
    pub adapt_budget: usize,
    /// How far adaptation got.
    pub adaptation: Adaptation,
    /// How far the exact chart got.
    pub chart: ChartState,
    /// The chart's border while it is shown: latents around the square, each with whether its
    /// pose lies against an obstacle (else against a joint limit).
    pub chart_border: Vec<(DVec2, bool)>,
    /// The mask and target piece (its first grid point) of the chart built last.
    chart_key: Option<(Mask, usize)>,
    /// The chart being built off the UI thread.
    chart_job: Option<chart::ChartJob>,
    /// Work off the UI thread: the chart.
    background: Background,
    /// What building the chart cost last (ms), for scheduling it during a drag.
    chart_ms: Option<f64>,
    mask: Option<Mask>,
    /// The scene's planning context: its exact checker and C-space, and the current map's
    /// latent grid once mapped (the core planners plan on it).
    ctx: PlanContext<'static>,
    /// Sizes (grid points) of the free space's connected pieces, largest first
    /// ([`CSpace::free_components`]).
    pub free_pieces: Vec<usize>,
    /// Their grid points.
    pieces: Vec<Vec<usize>>,
    /// The piece of each 1° grid point (its index in `free_pieces`; `u32::MAX`: occupied).
    piece_of: Vec<u32>,
    /// The 181 × 146 metric samples' configurations, once computed.
    pub samples: Option<Vec<Joints>>,
    /// The paper's metrics, once computed.
    pub metrics: Option<Metrics>,
    /// Latent of the start.
    pub z_start: DVec2,
    /// Latent of the goal.
    pub z_goal: DVec2,
    /// The planned path or why there is none.
    pub path: Result<PlannedPath, PlanError>,
    /// The first collision along the joint path, if any.
    pub collision: Option<Collision>,
    /// Whether planning waits for the exact chart being built (the edit has ended); the views
    /// hide the path meanwhile.
    pub path_held: bool,
    plan_key: Option<(Inputs, u64)>,
    /// Bumped whenever the latent grid's mapping changes.
    pub map_rev: u64,
    /// The metric samples' images under the map shown, where the background mapped them
    /// (the chart's job does), for the metrics to use.
    mapped_samples: Option<Vec<Joints>>,
    /// Bumped whenever the metric samples change.
    pub samples_rev: u64,
    /// Bumped whenever the C-space changes.
    pub cspace_rev: u64,
    /// Bumped whenever the path changes.
    pub path_rev: u64,
    /// Stage costs.
    pub timings: Timings,
    /// Measured cost of mapping a latent and checking its configuration (ms), for scheduling.
    per_latent_ms: Option<f64>,
    /// The latent square's grid bent through the map, while the mesh is shown.
    pub manifold: Option<manifold::Manifold>,
    /// The C-space obstacles' causes, while colouring by obstacle.
    pub obstacle_colours: Option<causes::ObstacleColours>,
}

impl Pipeline {
    /// A pipeline drawing configurations from `source`.
    pub fn new(source: MapSource) -> Self {
        let shipped = source.scene(&Mask::EMPTY);
        let map = shipped_map(shipped.as_ref());
        // The empty scene's C-space is all free: no collision checks at start-up.
        let grid = JointGrid::EVALUATION;
        let ctx = PlanContext::new(&Mask::EMPTY, map.latent()).with_cspace(CSpace {
            grid,
            collides: vec![false; grid.len()],
        });
        let free_pieces = vec![grid.len()];
        let piece_of = vec![0; grid.len()];
        Pipeline {
            pieces: vec![(0..grid.len()).collect()],
            chart: ChartState::Off,
            chart_border: Vec::new(),
            chart_key: None,
            chart_job: None,
            background: Background::new(),
            chart_ms: None,
            piece_of,
            map,
            shipped,
            adapting: None,
            adapted_shown: false,
            adapt_budget: refine::CHART_STEPS,
            adaptation: Adaptation::Off,
            source,
            mask: None,
            ctx,
            free_pieces,
            samples: None,
            mapped_samples: None,
            metrics: None,
            z_start: DVec2::splat(0.5),
            z_goal: DVec2::splat(0.5),
            path: Err(PlanError::NoPath(
                "the latent grid is not mapped yet".into(),
            )),
            collision: None,
            path_held: false,
            plan_key: None,
            map_rev: 0,
            samples_rev: 0,
            cspace_rev: 0,
            path_rev: 0,
            timings: Timings::default(),
            per_latent_ms: None,
            manifold: None,
            obstacle_colours: None,
        }
    }

    /// The source's name.
    pub fn source_name(&self) -> &str {
        self.source.name()
    }

    /// Whether `a` and `b` lie in one piece of the free space (by their nearest 1° grid
    /// points); `None` where either grid point is occupied (a pose at an obstacle's edge).
    pub fn same_piece(&self, a: Joints, b: Joints) -> Option<bool> {
        let grid = self.ctx.cspace().grid;
        let piece = |q: Joints| {
            let p = *self.piece_of.get(grid.nearest_index(q))?;
            (p != u32::MAX).then_some(p)
        };
        Some(piece(a)? == piece(b)?)
    }

    /// The exact collision checker of the scene.
    pub fn checker(&self) -> &CollisionChecker {
        self.ctx.checker()
    }

    /// The exact C-space on the 1° grid.
    pub fn cspace(&self) -> &CSpace {
        self.ctx.cspace()
    }

    /// The generator's image of the latent grid, once mapped.
    pub fn grid(&self) -> Option<&LatentGrid> {
        self.ctx.latent_grid_if_mapped()
    }

    /// Whether each node of [`Pipeline::grid`] collides (exact check), once mapped.
    pub fn grid_collides(&self) -> Option<&[bool]> {
        self.grid().map(|_| self.ctx.node_collides())
    }

    /// Whether the map shown (and planned on) is the one adapted to this scene.
    pub fn adapted_shown(&self) -> bool {
        self.adapted_shown
    }

    /// The current scene's latent map.
    pub fn map(&self) -> &dyn LatentMap {
        self.map.as_latent()
    }

    /// The current scene's latent map by its kind (for a job of its own: the arena's).
    pub fn scene_map(&self) -> &SceneMap {
        &self.map
    }

    /// Configuration of a latent under the current scene.
    pub fn theta_of(&self, z: DVec2) -> Joints {
        self.map().map_one(z.clamp(DVec2::ZERO, DVec2::ONE))
    }

    /// Latent of a configuration (nearest grid image, no refinement): cheap, for hovering.
    pub fn latent_of_fast(&self, q: Joints) -> DVec2 {
        match self.grid() {
            Some(g) => g.nearest_latent(q),
            None => latentplan_core::kinematics::normalize(q),
        }
    }

    /// Nodes per side of the mapped grid (0 before the first mapping).
    pub fn grid_n(&self) -> usize {
        self.grid().map_or(0, LatentGrid::n)
    }

    /// The configuration of a latent dragged in the latent view: the caller makes it the new
    /// start or goal, and the planner inverts it back to (almost exactly) `z`.
    pub fn pin_latent(&mut self, goal: bool, z: DVec2) -> Joints {
        let z = z.clamp(DVec2::ZERO, DVec2::ONE);
        if goal {
            self.z_goal = z;
        } else {
            self.z_start = z;
        }
        self.theta_of(z)
    }

    /// The shipped generator folded on the current scene (none without a model).
    pub fn shipped_scene(&self) -> Option<&SceneGenerator> {
        self.shipped.as_ref()
    }

    /// Whether the first mapping, plan and metrics are done on the map asked for: the chart
    /// where chosen, once built (adaptation may still run).
    pub fn shipped_ready(&self) -> bool {
        self.grid_n() == FULL
            && (self.samples.is_some() || self.adapted_shown)
            && self.chart != ChartState::Waiting
            && self.chart_job.is_none()
    }

    /// Whether later frames still have refinement work.
    pub fn pending(&self) -> bool {
        self.grid_n() < FULL
            || self.samples.is_none()
            || matches!(
                self.adaptation,
                Adaptation::Running { .. } | Adaptation::Choosing { .. } | Adaptation::Waiting
            )
            || self.chart == ChartState::Waiting
            || self.chart_job.is_some()
    }

    /// Brings everything up to date with `inputs`, spending about `budget_ms` on optional
    /// refinement; `interacting` holds back the metrics. Returns whether any work was done.
    pub fn update(&mut self, inputs: &Inputs, interacting: bool, budget_ms: f64) -> bool {
        let t0 = now_ms();
        let mut worked = false;
        for f in self.background.take() {
            worked |= self.receive(f, inputs);
        }
        let mask_changed = self.mask != Some(inputs.mask);
        if mask_changed {
            self.set_mask(inputs.mask);
            worked = true;
        }
        worked |= self.update_chart(inputs, interacting, budget_ms - (now_ms() - t0));
        if self.grid().is_none() {
            // The full grid only where it fits what the new mask's C-space left of the budget.
            let left = budget_ms - (now_ms() - t0);
            let fits = |n: usize| {
                self.per_latent_ms
                    .is_some_and(|c| c * (n * n) as f64 <= left)
            };
            let n = if fits(FULL) { FULL } else { COARSE };
            self.map_grid(n);
        }
        // Replanning around collisions costs up to 32 searches: only for a settled map and scene.
        let settled = !interacting
            && !matches!(
                self.adaptation,
                Adaptation::Running { .. } | Adaptation::Choosing { .. }
            );
        let inputs = &Inputs {
            replan: inputs.replan && settled,
            adapt: inputs.adapt && inputs.map == MapChoice::Generator,
            ..*inputs
        };
        // Once an edit ends, the path waits for the chart being built: a path on the
        // generator's map meanwhile would be shown as the answer (and may collide).
        self.path_held = inputs.map == MapChoice::Chart
            && !interacting
            && self.chart == ChartState::Waiting
            && self.chart_job.is_some();
        worked |= self.update_path(inputs);
        // Adaptation starts once the shipped map is shown with its metrics, so that a viewer
        // sees where it starts from.
        if self.grid_n() == FULL
            && (self.samples.is_some() || self.adapting.is_some() || !inputs.adapt)
        {
            worked |= self.adapt(inputs, interacting);
        }
        // Refinement, each stage only if its predicted cost fits what is left of the budget;
        // the metrics wait for the adaptation's end (its maps come a few times a second).
        let adapting = self
            .adapting
            .as_ref()
            .is_some_and(adapt::Adapting::under_way);
        // Once an edit ends with a chart being built off the UI thread, the generator's map is
        // only a stand-in: neither its full grid nor its metrics are worth this thread's time
        // (at load that time goes to the worker's start, and the chart replaces it soon).
        let stand_in = !interacting && self.path_held && self.background.off_thread();
        loop {
            if stand_in {
                break;
            }
            let left = budget_ms - (now_ms() - t0);
            let cost = |n: usize| self.per_latent_ms.unwrap_or(f64::INFINITY) * n as f64;
            if self.grid_n() < FULL && (cost(FULL * FULL) <= left || !worked) {
                self.map_grid(FULL);
                self.update_path(inputs);
                worked = true;
            } else if self.samples.is_none()
                && !interacting
                && !adapting
                && (cost(26_426) <= left || !worked)
            {
                self.compute_metrics();
                worked = true;
            } else {
                break;
            }
        }
        if worked {
            self.timings.last_update = now_ms() - t0;
            if mask_changed {
                self.timings.mask_update = self.timings.last_update;
            }
        }
        worked
    }

    /// Whether the chart and adaptation run off the UI thread (a worker or thread runs).
    pub fn background_off_thread(&self) -> bool {
        self.background.off_thread()
    }

    /// Calls `waker` whenever the background sends something (see [`Background::set_waker`]).
    pub fn set_background_waker(&mut self, waker: background::Waker) {
        self.background.set_waker(waker);
    }

    /// Whether a job runs off the UI thread: an update that did nothing has nothing to do
    /// until it sends something.
    pub fn waiting_on_background(&self) -> bool {
        self.background.busy_off_thread()
    }

    /// Starts the background's worker ahead of its first job (in the browser it takes a
    /// while to load).
    pub fn warm_up_background(&mut self) {
        self.background.warm_up();
    }

    /// Stops all the background's work: the chart being built and the adaptation under way
    /// are forgotten, and asked for again on the next update where still wanted.
    fn cancel_background(&mut self) {
        self.background.cancel();
        self.chart_job = None;
        if self
            .adapting
            .as_ref()
            .is_some_and(adapt::Adapting::under_way)
        {
            self.adapting = None;
        }
    }

    /// Takes what the background sent: a chart or an adaptation's map. Returns whether the
    /// map changed.
    fn receive(&mut self, f: background::Finished, inputs: &Inputs) -> bool {
        if self.chart_job.is_some_and(|j| j.ticket == f.ticket) {
            self.receive_chart(f, inputs)
        } else {
            self.receive_adapt(f)
        }
    }

    /// Updates with an unbounded budget and nothing dragged, waiting for the background
    /// between updates, until nothing is pending or `max_updates` ran; returns whether it
    /// settled. For tests, benches and the command line, which want the finished state.
    pub fn settle(&mut self, inputs: &Inputs, max_updates: usize) -> bool {
        for _ in 0..max_updates {
            self.update(inputs, false, 1e9);
            if !self.pending() {
                return true;
            }
            self.wait_for_background(1e3);
        }
        !self.pending()
    }

    fn set_mask(&mut self, mask: Mask) {
        let t = now_ms();
        self.shipped = self.source.scene(&mask);
        self.timings.condition = now_ms() - t;
        self.map = shipped_map(self.shipped.as_ref());
        self.ctx = PlanContext::new(&mask, self.map.latent());
        self.ctx.cspace();
        let t_pieces = now_ms();
        let pieces = self.ctx.cspace().free_components();
        self.free_pieces = pieces.iter().map(Vec::len).collect();
        self.pieces = pieces;
        self.piece_of = vec![u32::MAX; self.ctx.cspace().grid.len()];
        for (i, piece) in self.pieces.iter().enumerate() {
            for &k in piece {
                self.piece_of[k] = u32::try_from(i).unwrap_or(u32::MAX);
            }
        }
        self.timings.pieces = now_ms() - t_pieces;
        self.timings.cspace = now_ms() - t;
        self.drop_adapting();
        self.adapted_shown = false;
        self.chart_key = None;
        self.chart_border.clear();
        if self.chart_shown() {
            self.chart = ChartState::Waiting;
        }
        self.adaptation = if self.shipped.is_some() {
            Adaptation::Waiting
        } else {
            Adaptation::Off
        };
        self.mask = Some(mask);
        self.samples = None;
        self.mapped_samples = None;
        self.metrics = None;
        self.cspace_rev += 1;
    }

    fn map_grid(&mut self, n: usize) {
        self.map_grid_from(n, None);
    }

    /// Maps the `n × n` grid through the map and checks its nodes, or takes its images and
    /// their checks `mapped` where they were done already (by the background).
    fn map_grid_from(&mut self, n: usize, mapped: Option<(LatentGrid, Vec<bool>)>) {
        let t = now_ms();
        let mapped = mapped.filter(|(g, _)| g.n() == n);
        self.timings.inference_in_background = mapped.is_some();
        let (grid, collides) = match mapped {
            Some((grid, collides)) => (grid, Some(collides)),
            None => (LatentGrid::generate(self.map(), n), None),
        };
        let count = grid.len();
        self.timings.inference = now_ms() - t;
        self.timings.inference_count = count;
        self.ctx.set_map(self.map.latent(), Some(grid));
        // Every node's collision, for the views and for replanning.
        let t_nodes = now_ms();
        if let Some(collides) = collides {
            self.ctx.set_node_collides(collides);
        }
        self.ctx.node_collides();
        self.timings.node_checks = now_ms() - t_nodes;
        // What a grid costs a latent: the map and the node's exact check.
        self.per_latent_ms = Some((now_ms() - t) / count as f64);
        self.map_rev += 1;
    }

    fn compute_metrics(&mut self) {
        let t = now_ms();
        let samples = match self.mapped_samples.take() {
            Some(s) if s.len() == JointGrid::EVALUATION.len() => s,
            _ => metrics::samples(self.map()),
        };
        self.metrics = Some(metrics::score(
            self.ctx.cspace(),
            self.ctx.checker(),
            &samples,
        ));
        self.samples = Some(samples);
        self.timings.metrics = now_ms() - t;
        self.samples_rev += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use latentplan_core::Scene;

    /// Inputs on `mask` from (-60°, 30°) to (60°, 30°) by joint motion, without replanning.
    fn inputs(mask: Mask, planner: PlannerKind, map: MapChoice, adapt: bool) -> Inputs {
        Inputs {
            mask,
            start: Joints::new(-60.0, 30.0),
            goal: Joints::new(60.0, 30.0),
            planner,
            criterion: Criterion::Joint,
            map,
            adapt,
            replan: false,
            seed: 0,
        }
    }

    #[test]
    fn identity_pipeline_finishes_in_one_update_and_finds_a_collision() {
        let scene = Scene::from_json(
            r#"{"version": 1, "obstacles": [{"circle": {"center": [1.4, 0.0], "radius": 0.2}}]}"#,
        )
        .expect("valid scene");
        let mut p = Pipeline::new(MapSource::Identity);
        let inputs = inputs(
            scene.mask(),
            PlannerKind::Straight,
            MapChoice::Generator,
            true,
        );
        assert!(p.update(&inputs, false, 1e9));
        assert!(!p.pending());
        assert!(p.metrics.is_some());
        let path = p.path.as_ref().expect("a straight path always exists");
        assert_eq!(path.joints.first(), Some(&inputs.start));
        assert_eq!(path.joints.last(), Some(&inputs.goal));
        // The identity map ignores the obstacle, so the straight sweep hits it.
        assert!(p.collision.is_some());
        // Nothing changed: nothing to do.
        assert!(!p.update(&inputs, false, 1e9));
        // The paper's A* goes around it? Not with the identity map either, but grid A* does.
        let around = Inputs {
            planner: PlannerKind::GridAstar,
            ..inputs
        };
        assert!(p.update(&around, false, 1e9));
        assert!(p.collision.is_none(), "{:?}", p.path);
    }

    #[test]
    fn a_drag_over_budget_maps_the_coarse_grid_then_the_full_one() {
        let scene = |x: f64| {
            Scene::from_json(&format!(
                r#"{{"version": 1, "obstacles": [{{"circle": {{"center": [{x}, 0.0], "radius": 0.2}}}}]}}"#
            ))
            .expect("valid scene")
            .mask()
        };
        let mut p = Pipeline::new(MapSource::Identity);
        let inputs = inputs(
            scene(1.4),
            PlannerKind::LatentAstar,
            MapChoice::Generator,
            false,
        );
        p.update(&inputs, false, 1e9);
        assert_eq!(p.grid_n(), FULL);
        // A dragging frame with no time left: the coarse grid, planned on, and more to come.
        let moved = Inputs {
            mask: scene(1.0),
            ..inputs
        };
        assert_ne!(moved.mask, inputs.mask);
        assert!(p.update(&moved, true, 0.0));
        assert_eq!(p.grid_n(), COARSE);
        assert_eq!(p.timings.plan_grid, COARSE);
        assert!(p.pending());
        // The next frame, with time: the full grid, replanned on it.
        assert!(p.update(&moved, true, 1e9));
        assert_eq!(p.grid_n(), FULL);
        assert_eq!(p.timings.plan_grid, FULL);
    }

    #[test]
    fn the_chart_is_built_off_the_ui_thread_and_shown_once_it_is_in() {
        let scene = Scene::from_json(
            r#"{"version": 1, "obstacles": [{"circle": {"center": [1.4, 0.0], "radius": 0.2}}]}"#,
        )
        .expect("valid scene");
        let mut p = Pipeline::new(MapSource::Identity);
        let inputs = inputs(
            scene.mask(),
            PlannerKind::LatentAstar,
            MapChoice::Chart,
            false,
        );
        // The first update asks for the chart and maps the map it has meanwhile, coarsely:
        // that map is only a stand-in, neither refined nor scored; the path waits for the
        // chart (nothing is dragged).
        p.update(&inputs, false, 1e9);
        assert_eq!(p.chart, ChartState::Waiting);
        assert!(p.pending() && !p.shipped_ready());
        assert_eq!(p.grid_n(), COARSE);
        assert!(p.samples.is_none());
        assert!(p.waiting_on_background());
        assert!(
            !p.update(&inputs, false, 1e9),
            "a frame with nothing to do but wait"
        );
        assert!(p.path_held && p.path.is_err(), "{:?}", p.path);
        assert!(p.settle(&inputs, 100), "{:?}", p.chart);
        assert!(p.chart_shown(), "{:?}", p.chart);
        assert!(p.shipped_ready());
        assert_eq!(p.grid_n(), FULL);
        // The metric samples came mapped with the chart: the same as mapping them here.
        assert_eq!(p.samples.as_deref(), Some(&metrics::samples(p.map())[..]));
        assert!(!p.path_held && p.path.is_ok(), "{:?}", p.path);
        assert!(p.collision.is_none(), "a path on the chart collides");
        let collides = p.grid_collides().expect("mapped");
        assert!(collides.iter().all(|c| !c), "a chart's node collides");
        // An edit drops the chart; a chart of the old scene never comes back as the new one's.
        let moved = Inputs {
            mask: Scene::from_json(
                r#"{"version": 1, "obstacles": [{"circle": {"center": [1.0, 0.5], "radius": 0.3}}]}"#,
            )
            .expect("valid scene")
            .mask(),
            ..inputs
        };
        // While dragging, the path follows the map shown at once.
        p.update(&moved, true, 1e9);
        assert_eq!(p.chart, ChartState::Waiting);
        assert!(!p.path_held);
        assert!(p.settle(&moved, 100));
        assert!(p.chart_shown());
        assert!(p.grid_collides().expect("mapped").iter().all(|c| !c));
    }

    #[test]
    fn ends_in_different_free_pieces_are_told_apart() {
        // The wild family's "pieces" scene of the gallery: obstacles on the elbow's circle.
        let scene = latentplan_core::wild::scene(2020, 24);
        assert_eq!(
            latentplan_core::wild::WildKind::of(24),
            latentplan_core::wild::WildKind::Pieces
        );
        let mut p = Pipeline::new(MapSource::Identity);
        let inputs = inputs(
            scene.mask(),
            PlannerKind::GridAstar,
            MapChoice::Generator,
            false,
        );
        p.update(&inputs, false, 1e9);
        assert!(p.free_pieces.len() > 1, "{:?}", p.free_pieces);
        let cs = p.cspace();
        let pieces = cs.free_components();
        let (a, b) = (cs.grid.point(pieces[0][0]), cs.grid.point(pieces[1][0]));
        assert_eq!(p.same_piece(a, b), Some(false));
        assert_eq!(p.same_piece(a, cs.grid.point(pieces[0][1])), Some(true));
        let occupied = cs.collides.iter().position(|c| *c).expect("the wall");
        assert_eq!(p.same_piece(a, cs.grid.point(occupied)), None);
    }

    /// A pipeline settled on the chart of the wild family's "pieces" scene (the free space
    /// falls apart), and its inputs.
    fn settled_on_pieces() -> (Pipeline, Inputs) {
        let mask = latentplan_core::wild::scene(2020, 24).mask();
        let mut p = Pipeline::new(MapSource::Identity);
        let first = inputs(mask, PlannerKind::LatentAstar, MapChoice::Chart, false);
        assert!(p.settle(&first, 100));
        assert!(p.chart_shown(), "{:?}", p.chart);
        (p, first)
    }

    #[test]
    fn moving_an_end_to_another_piece_and_back_settles_on_the_first_piece_s_chart() {
        let (mut p, first) = settled_on_pieces();
        let cs = p.cspace();
        let other = cs.free_components()[1][0];
        let there = Inputs {
            start: cs.grid.point(other),
            goal: cs.grid.point(other),
            ..first
        };
        assert_ne!(
            p.target_piece_index(there.start, there.goal),
            p.target_piece_index(first.start, first.goal)
        );
        // Asked for the other piece's chart, then back before it is in.
        p.update(&there, false, 1e9);
        assert_eq!(p.chart, ChartState::Waiting);
        assert!(p.settle(&first, 100), "{:?}", p.chart);
        assert!(p.chart_shown(), "{:?}", p.chart);
    }

    #[test]
    fn the_chart_says_whether_its_piece_holds_start_and_goal_as_the_goal_moves() {
        let (mut p, probe) = settled_on_pieces();
        let cs = p.cspace();
        let pieces = cs.free_components();
        let (largest, other) = (&pieces[0], pieces[1][0]);
        let inside = Inputs {
            start: cs.grid.point(largest[0]),
            goal: cs.grid.point(largest[largest.len() / 2]),
            ..probe
        };
        let other = cs.grid.point(other);
        assert!(p.settle(&inside, 100));
        assert!(p.chart_shown(), "{:?}", p.chart);
        assert_eq!(
            p.chart_piece(inside.start, inside.goal),
            "the free piece holding start and goal"
        );
        // The goal leaves for another piece: the chart stays the largest piece's.
        let apart = Inputs {
            goal: other,
            ..inside
        };
        assert!(p.settle(&apart, 100));
        assert!(p.chart_shown(), "{:?}", p.chart);
        assert!(
            p.chart_piece(apart.start, apart.goal)
                .starts_with("the largest free piece")
        );
        assert!(p.settle(&inside, 100));
        assert_eq!(
            p.chart_piece(inside.start, inside.goal),
            "the free piece holding start and goal"
        );
    }

    #[test]
    fn a_colliding_start_is_a_plan_error() {
        let scene = Scene::from_json(
            r#"{"version": 1, "obstacles": [{"rect": {"min": [0.6, -0.2], "max": [0.9, 0.2]}}]}"#,
        )
        .expect("valid scene");
        let mut p = Pipeline::new(MapSource::Identity);
        let inputs = Inputs {
            start: Joints::new(0.0, 90.0),
            ..inputs(
                scene.mask(),
                PlannerKind::LatentAstar,
                MapChoice::Generator,
                true,
            )
        };
        p.update(&inputs, false, 1e9);
        assert!(
            matches!(p.path, Err(PlanError::StartInCollision(_))),
            "{:?}",
            p.path
        );
    }
}
