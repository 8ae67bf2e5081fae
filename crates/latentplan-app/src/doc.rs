//! The document every view edits and reads: the scene, start and goal, planner choice, the
//! derived [`Pipeline`], the hover shared between views, the animation and the messages.

use glam::DVec2;
use latentplan_core::Scene;
use latentplan_core::kinematics::{self, Joints};
use latentplan_core::scene::Shape;

use crate::link::share::Shared;
use crate::pipeline::{Inputs, Pipeline};
use crate::plan::{Criterion, PlannerKind};

mod edit;
mod message;
mod options;
mod playback;
mod pointer;
mod replay;

pub use message::{Level, Message};
pub use options::Options;
pub use playback::{Animation, path_fraction, path_point};
pub use replay::{REPLAY_SECONDS, Replay};

/// Default start: arm folded down to the right.
pub const DEFAULT_START: Joints = DVec2::new(-60.0, 60.0);
/// Default goal: arm reaching up.
pub const DEFAULT_GOAL: Joints = DVec2::new(60.0, 60.0);

/// The scene shown on a first visit: the two obstacles of the conventions' example and a
/// start/goal pair the straight line between collides on, so planning has something to do.
pub fn default_scene() -> Scene {
    Scene {
        obstacles: vec![
            Shape::Circle {
                center: DVec2::new(1.5, 0.2),
                radius: 0.3,
            },
            Shape::Rect {
                min: DVec2::new(0.5, -1.5),
                max: DVec2::new(0.9, -1.0),
            },
        ],
        cells: Vec::new(),
        start: Some(DEFAULT_START),
        goal: Some(DEFAULT_GOAL),
    }
}

/// Which end of the path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum End {
    /// The start.
    Start,
    /// The goal.
    Goal,
}

/// The point under the pointer, in all three spaces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hover {
    /// Configuration.
    pub theta: Joints,
    /// Latent.
    pub z: DVec2,
    /// Which view the pointer is in (that view draws its own cursor).
    pub view: ViewId,
}

/// The three views.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ViewId {
    /// Workspace (xy).
    Workspace,
    /// Joint space.
    Joint,
    /// Latent square.
    Latent,
}

/// The document: what a share link carries (the scene, start and goal, the planner), edited
/// only through its commands, which record undo steps and mark the edit themselves; the
/// options the scene is planned and shown with, the pointer and the messages, set through
/// theirs; and the state the views share (the derived [`Pipeline`], playback, the replay and
/// the overlays derived for the views, which the pipeline owns).
///
/// A command outside a gesture is one undo step. Between [`Doc::begin_gesture`] and
/// [`Doc::end_gesture`] (a drag), every command together is one undo step, recorded at the
/// first change, so a drag that changes nothing leaves no step.
pub struct Doc {
    /// Obstacles and painted cells (start and goal live in the fields below).
    scene: Scene,
    start: Joints,
    goal: Joints,
    planner: PlannerKind,
    criterion: Criterion,
    /// Derived state.
    pub pipe: Pipeline,
    /// Hover of the previous frame, which every view draws.
    hover: Option<Hover>,
    /// Hover being collected this frame.
    hover_next: Option<Hover>,
    /// Playback.
    pub anim: Animation,
    /// A search being replayed ([`Doc::start_replay`]).
    pub replay: Option<Replay>,
    /// A link asked for the replay: it opens once the map is ready.
    replay_requested: bool,
    /// Where searches are recorded for the replay (started with the first).
    recorder: crate::background::Background,
    /// The recording in flight.
    recording: Option<replay::Recording>,
    /// The mesh cell under the pointer in the previous frame (any view).
    manifold_hover: Option<usize>,
    /// The mesh cell under the pointer this frame.
    manifold_hover_next: Option<usize>,
    /// Colour the C-space obstacles by the obstacle that causes them.
    colour_by_obstacle: bool,
    /// The obstacle region under the pointer in the previous frame (workspace or joint view).
    region_hover: Option<usize>,
    /// The region under the pointer this frame.
    region_hover_next: Option<usize>,
    /// Whether anything is being dragged this frame.
    interacting: bool,
    /// The map, adaptation and replanning choices.
    options: Options,
    /// The seed of RRT-Connect (a lesson link's `seed`).
    seed: u64,
    /// Messages to show.
    messages: Vec<Message>,
    /// Bumped on every edit of what a share link carries.
    revision: u64,
    undo: Vec<(Scene, Joints, Joints)>,
    redo: Vec<(Scene, Joints, Joints)>,
    /// In a gesture: whether its undo step has been recorded.
    gesture: Option<bool>,
    /// Current `egui` time, for message stamps.
    time: f64,
}

impl Doc {
    /// A document over `pipe`, showing the default scene.
    pub fn new(pipe: Pipeline) -> Self {
        let mut doc = Doc {
            scene: Scene::default(),
            start: DEFAULT_START,
            goal: DEFAULT_GOAL,
            planner: PlannerKind::default(),
            criterion: Criterion::default(),
            pipe,
            hover: None,
            hover_next: None,
            anim: Animation::default(),
            replay: None,
            replay_requested: false,
            recorder: crate::background::Background::new(),
            recording: None,
            manifold_hover: None,
            manifold_hover_next: None,
            colour_by_obstacle: false,
            region_hover: None,
            region_hover_next: None,
            interacting: false,
            options: Options::default(),
            seed: 0,
            messages: Vec::new(),
            revision: 0,
            undo: Vec::new(),
            redo: Vec::new(),
            gesture: None,
            time: 0.0,
        };
        doc.open(default_scene());
        doc
    }

    /// The obstacles and painted cells (start and goal: [`Doc::end`]).
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The planner.
    pub fn planner(&self) -> PlannerKind {
        self.planner
    }

    /// The latent A*'s criterion.
    pub fn criterion(&self) -> Criterion {
        self.criterion
    }

    /// Bumped on every edit of what a share link carries.
    pub fn revision(&self) -> u64 {
        self.revision
    }

    /// Opens `scene` without an undo step (what the page starts with); its start and goal,
    /// where given, replace the current ones.
    pub fn open(&mut self, mut scene: Scene) {
        if let Some(q) = scene.start.take() {
            self.start = kinematics::clamp_to_limits(q);
        }
        if let Some(q) = scene.goal.take() {
            self.goal = kinematics::clamp_to_limits(q);
        }
        self.scene = scene;
        self.anim.t = 0.0;
        self.touch();
    }

    /// The scene with start and goal, as exported and shared.
    pub fn full_scene(&self) -> Scene {
        Scene {
            start: Some(self.start),
            goal: Some(self.goal),
            ..self.scene.clone()
        }
    }

    /// What a share link carries.
    pub fn shared(&self) -> Shared {
        Shared {
            scene: self.full_scene(),
            planner: self.planner,
            criterion: self.criterion,
            replay: self.replay.is_some() || self.replay_requested,
        }
    }

    /// Replaces the scene as one undoable edit (a gallery entry, an imported file, a random
    /// scene).
    pub fn load(&mut self, scene: Scene) {
        self.checkpoint();
        self.open(scene);
    }

    /// Opens what a share link carried, without an undo step.
    pub fn open_shared(&mut self, shared: Shared) {
        self.planner = shared.planner;
        self.criterion = shared.criterion;
        self.replay = None;
        self.replay_requested = shared.replay;
        self.open(shared.scene);
    }

    /// Loads what a share link carried as one undoable edit.
    pub fn load_shared(&mut self, shared: Shared) {
        self.checkpoint();
        self.open_shared(shared);
    }

    /// The pipeline's inputs.
    pub fn inputs(&self) -> Inputs {
        Inputs {
            mask: self.scene.mask(),
            start: self.start,
            goal: self.goal,
            planner: self.planner,
            criterion: self.criterion,
            map: self.options.map,
            adapt: self.options.adapt,
            replan: self.options.replan,
            seed: self.seed,
        }
    }

    /// Keeps the obstacle colours on the scene while colouring by obstacle (a few obstacles
    /// within about `budget_ms`), and drops them when it is off; returns whether later frames
    /// have work.
    pub fn update_obstacle_colours(&mut self, budget_ms: f64) -> bool {
        if !self.colour_by_obstacle {
            self.pipe.obstacle_colours = None;
            return false;
        }
        crate::pipeline::causes::ObstacleColours::update(
            &mut self.pipe.obstacle_colours,
            &self.scene,
            self.pipe.cspace_rev,
            budget_ms,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use latentplan_core::model::MapSource;
    use latentplan_core::scene::MAX_OBSTACLES;

    fn doc() -> Doc {
        Doc::new(Pipeline::new(MapSource::Identity))
    }

    fn disk(x: f64) -> Shape {
        Shape::Circle {
            center: DVec2::new(x, 0.5),
            radius: 0.2,
        }
    }

    #[test]
    fn each_command_is_one_undo_step_and_marks_the_edit() {
        let mut d = doc();
        assert_eq!(d.can_undo(), (false, false), "opening is not an edit");
        let n = d.scene().obstacles.len();
        let rev = d.revision();
        let i = d.add_shape(disk(1.0)).expect("room");
        assert_eq!(i, n);
        assert!(d.revision() > rev);
        assert!(d.set_cell((3, 4), true));
        assert!(
            !d.set_cell((3, 4), true),
            "painting a painted cell changes nothing"
        );
        d.set_end(End::Goal, Joints::new(10.0, 20.0));
        d.undo();
        assert_eq!(d.end(End::Goal), DEFAULT_GOAL);
        d.undo();
        assert!(d.scene().cells.is_empty());
        d.undo();
        assert_eq!(d.scene().obstacles.len(), n);
        assert_eq!(d.can_undo(), (false, true));
        d.redo();
        assert_eq!(d.scene().obstacles.len(), n + 1);
    }

    #[test]
    fn a_gesture_is_one_undo_step_and_a_gesture_without_change_none() {
        let mut d = doc();
        d.begin_gesture();
        d.end_gesture();
        assert_eq!(d.can_undo(), (false, false));
        d.begin_gesture();
        let i = d.add_shape(disk(1.0)).expect("room");
        for k in 1..10 {
            assert!(d.replace_shape(i, disk(1.0 + 0.01 * f64::from(k))));
        }
        d.set_end(End::Start, Joints::new(0.0, 90.0));
        d.end_gesture();
        d.undo();
        assert_eq!(d.scene(), &default_scene_without_ends());
        assert_eq!(d.end(End::Start), DEFAULT_START);
        assert_eq!(d.can_undo(), (false, true));
    }

    fn default_scene_without_ends() -> Scene {
        Scene {
            start: None,
            goal: None,
            ..default_scene()
        }
    }

    #[test]
    fn a_full_scene_refuses_a_shape_and_says_why() {
        let mut d = doc();
        d.open(Scene {
            obstacles: (0..MAX_OBSTACLES).map(|k| disk(k as f64 * 1e-3)).collect(),
            ..Scene::default()
        });
        assert_eq!(d.add_shape(disk(1.0)), None);
        assert_eq!(d.scene().obstacles.len(), MAX_OBSTACLES);
        let m = d.messages.last().expect("a message");
        assert_eq!(m.level, Level::Warning);
        assert!(m.text.contains("at most 256 shapes"), "{}", m.text);
        assert_eq!(d.can_undo(), (false, false));
    }

    #[test]
    fn clear_and_load_are_undoable_and_planner_choices_are_not() {
        let mut d = doc();
        d.clear();
        assert!(d.scene().obstacles.is_empty());
        d.set_planner(PlannerKind::GridAstar);
        d.set_criterion(Criterion::Tip);
        d.undo();
        assert_eq!(d.scene(), &default_scene_without_ends());
        assert_eq!(d.planner(), PlannerKind::GridAstar);
        assert_eq!(d.criterion(), Criterion::Tip);
        d.load(Scene::default());
        assert!(d.scene().obstacles.is_empty());
        d.undo();
        assert_eq!(d.scene(), &default_scene_without_ends());
    }
}
