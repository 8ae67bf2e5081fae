//! The document every view edits and reads: the scene, start and goal, planner choice, the
//! derived [`Pipeline`], the hover shared between views, the animation and the messages.

use glam::DVec2;
use latentplan_core::Scene;
use latentplan_core::kinematics::{self, Joints};
use latentplan_core::scene::Shape;

use crate::pipeline::{Inputs, Pipeline};
use crate::plan::{Criterion, PlannerKind};
use crate::share::Shared;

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

/// How serious a message is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    /// Something done (an export).
    Info,
    /// Something replaced by a default.
    Warning,
    /// Something failed.
    Error,
}

/// A message in the bottom strip.
#[derive(Debug, Clone)]
pub struct Message {
    /// Its level.
    pub level: Level,
    /// The text.
    pub text: String,
    /// When it was posted (`egui` time, seconds), for fading out info messages.
    pub time: f64,
    /// Text the message offers to copy (a share link that could not be read, say), so that
    /// nothing the visitor was sent is lost.
    pub copy: Option<String>,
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

/// Playback of the arm along the path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Animation {
    /// Position along the path, `[0, 1]` of its joint-space length.
    pub t: f64,
    /// Whether it advances.
    pub playing: bool,
    /// Speed factor (1 = the whole path in 4 s).
    pub speed: f64,
}

impl Default for Animation {
    fn default() -> Self {
        Animation {
            t: 0.0,
            playing: false,
            speed: 1.0,
        }
    }
}

/// The document.
pub struct Doc {
    /// Obstacles and painted cells (start and goal live in the fields below).
    pub scene: Scene,
    /// Start configuration.
    pub start: Joints,
    /// Goal configuration.
    pub goal: Joints,
    /// The planner.
    pub planner: PlannerKind,
    /// Its criterion.
    pub criterion: Criterion,
    /// Derived state.
    pub pipe: Pipeline,
    /// Hover of the previous frame, which every view draws.
    pub hover: Option<Hover>,
    /// Hover being collected this frame.
    pub hover_next: Option<Hover>,
    /// Playback.
    pub anim: Animation,
    /// Whether anything is being dragged this frame.
    pub interacting: bool,
    /// Adapt the map to the scene (the *Adapt to this scene* toggle).
    pub adapt: bool,
    /// Where the latent path collides, replan in the latent square around it.
    pub replan: bool,
    /// Messages to show.
    pub messages: Vec<Message>,
    /// Bumped on every edit of what a share link carries.
    pub revision: u64,
    undo: Vec<(Scene, Joints, Joints)>,
    redo: Vec<(Scene, Joints, Joints)>,
    /// Current `egui` time, for message stamps.
    pub time: f64,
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
            interacting: false,
            adapt: true,
            replan: false,
            messages: Vec::new(),
            revision: 0,
            undo: Vec::new(),
            redo: Vec::new(),
            time: 0.0,
        };
        doc.set_scene(default_scene());
        doc
    }

    /// Replaces the scene; its start and goal, where given, replace the current ones.
    pub fn set_scene(&mut self, mut scene: Scene) {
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
        }
    }

    /// Loads what a share link carried.
    pub fn load_shared(&mut self, shared: Shared) {
        self.planner = shared.planner;
        self.criterion = shared.criterion;
        self.set_scene(shared.scene);
    }

    /// Sets the start or the goal.
    pub fn set_end(&mut self, end: End, q: Joints) {
        let q = kinematics::clamp_to_limits(q);
        match end {
            End::Start => self.start = q,
            End::Goal => self.goal = q,
        }
        self.touch();
    }

    /// The configuration at one end.
    pub fn end(&self, end: End) -> Joints {
        match end {
            End::Start => self.start,
            End::Goal => self.goal,
        }
    }

    /// Marks an edit.
    pub fn touch(&mut self) {
        self.revision += 1;
    }

    /// Records the current state for undo; call before an edit.
    pub fn checkpoint(&mut self) {
        self.undo.push((self.scene.clone(), self.start, self.goal));
        if self.undo.len() > 200 {
            self.undo.remove(0);
        }
        self.redo.clear();
    }

    /// Undoes the last edit.
    pub fn undo(&mut self) {
        if let Some((scene, s, g)) = self.undo.pop() {
            self.redo.push((
                std::mem::replace(&mut self.scene, scene),
                self.start,
                self.goal,
            ));
            (self.start, self.goal) = (s, g);
            self.touch();
        }
    }

    /// Redoes the last undone edit.
    pub fn redo(&mut self) {
        if let Some((scene, s, g)) = self.redo.pop() {
            self.undo.push((
                std::mem::replace(&mut self.scene, scene),
                self.start,
                self.goal,
            ));
            (self.start, self.goal) = (s, g);
            self.touch();
        }
    }

    /// Whether undo / redo have anything.
    pub fn can_undo(&self) -> (bool, bool) {
        (!self.undo.is_empty(), !self.redo.is_empty())
    }

    /// The pipeline's inputs.
    pub fn inputs(&self) -> Inputs {
        Inputs {
            mask: self.scene.mask(),
            start: self.start,
            goal: self.goal,
            planner: self.planner,
            criterion: self.criterion,
            adapt: self.adapt,
            replan: self.replan,
        }
    }

    /// Posts a message.
    pub fn notify(&mut self, level: Level, text: impl Into<String>) {
        self.notify_with_copy(level, text, None);
    }

    /// Posts a message with text to offer for copying.
    pub fn notify_with_copy(
        &mut self,
        level: Level,
        text: impl Into<String>,
        copy: Option<String>,
    ) {
        let text = text.into();
        match level {
            Level::Info => log::info!("{text}"),
            Level::Warning => log::warn!("{text}"),
            Level::Error => log::error!("{text}"),
        }
        self.messages.push(Message {
            level,
            text,
            time: self.time,
            copy,
        });
    }

    /// Offers a hover for the next frame.
    pub fn set_hover(&mut self, hover: Hover) {
        self.hover_next = Some(hover);
    }

    /// The animated configuration and latent at `anim.t`, if a path exists.
    pub fn animated(&self) -> Option<(Joints, DVec2)> {
        let path = self.pipe.path.as_ref().ok()?;
        path_point(&path.joints, &path.latent, self.anim.t)
    }
}

/// The point at fraction `t` of a joint path's length, with the matching latent.
pub fn path_point(joints: &[Joints], latent: &[DVec2], t: f64) -> Option<(Joints, DVec2)> {
    let (first, zfirst) = (*joints.first()?, *latent.first()?);
    let total: f64 = joints.windows(2).map(|w| (w[1] - w[0]).length()).sum();
    if total <= 0.0 || joints.len() != latent.len() {
        return Some((first, zfirst));
    }
    let mut left = t.clamp(0.0, 1.0) * total;
    for (k, w) in joints.windows(2).enumerate() {
        let len = (w[1] - w[0]).length();
        if left <= len && len > 0.0 {
            let f = left / len;
            return Some((w[0].lerp(w[1], f), latent[k].lerp(latent[k + 1], f)));
        }
        left -= len;
    }
    Some((*joints.last()?, *latent.last()?))
}

/// Fraction of the path length at which `segment` + `fraction` lies (for the collision marker on
/// the scrub bar).
pub fn path_fraction(joints: &[Joints], segment: usize, fraction: f64) -> f64 {
    let lens: Vec<f64> = joints.windows(2).map(|w| (w[1] - w[0]).length()).collect();
    let total: f64 = lens.iter().sum();
    if total <= 0.0 {
        return 0.0;
    }
    let before: f64 = lens.iter().take(segment).sum();
    (before + lens.get(segment).copied().unwrap_or(0.0) * fraction) / total
}
