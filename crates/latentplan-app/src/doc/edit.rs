//! The document's edit commands: each records its undo step (once per gesture) and marks
//! the edit itself; undo and redo.

use super::{Doc, End, Level};
use crate::plan::{Criterion, PlannerKind};
use latentplan_core::Scene;
use latentplan_core::kinematics::{self, Joints};
use latentplan_core::scene::{MAX_OBSTACLES, Shape};

impl Doc {
    /// Chooses the planner (not an undo step).
    pub fn set_planner(&mut self, planner: PlannerKind) {
        if self.planner != planner {
            self.planner = planner;
            self.touch();
        }
    }

    /// Chooses the latent A*'s criterion (not an undo step).
    pub fn set_criterion(&mut self, criterion: Criterion) {
        if self.criterion != criterion {
            self.criterion = criterion;
            self.touch();
        }
    }

    /// Sets the start or the goal (clamped to the joint limits).
    pub fn set_end(&mut self, end: End, q: Joints) {
        let q = kinematics::clamp_to_limits(q);
        if self.end(end) == q {
            return;
        }
        self.checkpoint();
        match end {
            End::Start => self.start = q,
            End::Goal => self.goal = q,
        }
        self.touch();
    }

    /// Whether the scene can take one more shape; posts why not when it is full.
    fn room_for_a_shape(&mut self) -> bool {
        let room = self.scene.obstacles.len() < MAX_OBSTACLES;
        if !room {
            self.notify(
                Level::Warning,
                format!("A scene holds at most {MAX_OBSTACLES} shapes: delete one to add another."),
            );
        }
        room
    }

    /// Adds a shape; its index, or `None` (and a message) when the scene is full.
    pub fn add_shape(&mut self, shape: Shape) -> Option<usize> {
        if !self.room_for_a_shape() {
            return None;
        }
        self.checkpoint();
        self.scene.obstacles.push(shape);
        self.touch();
        Some(self.scene.obstacles.len() - 1)
    }

    /// Removes shape `index`, if there is one.
    pub fn remove_shape(&mut self, index: usize) -> Option<Shape> {
        if index >= self.scene.obstacles.len() {
            return None;
        }
        self.checkpoint();
        let shape = self.scene.obstacles.remove(index);
        self.touch();
        Some(shape)
    }

    /// Replaces shape `index`; whether there was one.
    pub fn replace_shape(&mut self, index: usize, shape: Shape) -> bool {
        match self.scene.obstacles.get(index) {
            None => false,
            Some(old) if *old == shape => true,
            Some(_) => {
                self.checkpoint();
                self.scene.obstacles[index] = shape;
                self.touch();
                true
            }
        }
    }

    /// Paints (`true`) or erases a cell of the mask; whether that changed it.
    pub fn set_cell(&mut self, cell: (usize, usize), value: bool) -> bool {
        let has = self.scene.cells.contains(&cell);
        if value == has {
            return false;
        }
        self.checkpoint();
        if value {
            self.scene.cells.push(cell);
        } else {
            self.scene.cells.retain(|c| *c != cell);
        }
        self.touch();
        true
    }

    /// Removes every shape and cell (start and goal stay).
    pub fn clear(&mut self) {
        if self.scene.obstacles.is_empty() && self.scene.cells.is_empty() {
            return;
        }
        self.checkpoint();
        self.scene.obstacles.clear();
        self.scene.cells.clear();
        self.touch();
    }

    /// Starts a gesture (a drag): until [`Doc::end_gesture`], every command together is one undo
    /// step.
    pub fn begin_gesture(&mut self) {
        self.gesture = Some(false);
    }

    /// Ends the gesture.
    pub fn end_gesture(&mut self) {
        self.gesture = None;
    }

    /// The configuration at one end.
    pub fn end(&self, end: End) -> Joints {
        match end {
            End::Start => self.start,
            End::Goal => self.goal,
        }
    }

    /// Marks an edit.
    pub(super) fn touch(&mut self) {
        self.revision += 1;
    }

    /// Records the current state for undo before an edit (once per gesture).
    pub(super) fn checkpoint(&mut self) {
        match self.gesture {
            Some(true) => return,
            Some(false) => self.gesture = Some(true),
            None => {}
        }
        self.undo.push((self.scene.clone(), self.start, self.goal));
        if self.undo.len() > 200 {
            self.undo.remove(0);
        }
        self.redo.clear();
    }

    /// Undoes the last edit.
    pub fn undo(&mut self) {
        if let Some(state) = self.undo.pop() {
            let current = self.restore(state);
            self.redo.push(current);
        }
    }

    /// Redoes the last undone edit.
    pub fn redo(&mut self) {
        if let Some(state) = self.redo.pop() {
            let current = self.restore(state);
            self.undo.push(current);
        }
    }

    /// Puts back a recorded scene, start and goal, and returns the ones it replaced.
    fn restore(
        &mut self,
        (scene, start, goal): (Scene, Joints, Joints),
    ) -> (Scene, Joints, Joints) {
        let current = (
            std::mem::replace(&mut self.scene, scene),
            self.start,
            self.goal,
        );
        (self.start, self.goal) = (start, goal);
        self.touch();
        current
    }

    /// Whether undo / redo have anything.
    pub fn can_undo(&self) -> (bool, bool) {
        (!self.undo.is_empty(), !self.redo.is_empty())
    }
}
