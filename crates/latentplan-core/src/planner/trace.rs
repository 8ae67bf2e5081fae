//! What a search did, in order ([`Trace`]): the nodes an A* opened and closed, the edges an
//! RRT grew, the segments found colliding, and how many collision checks it all took — so that
//! a search can be replayed step by step and its work counted.
//!
//! A trace either only counts ([`Trace::counting`], what [`Planner::search`](super::Planner::search)
//! uses, nearly free) or also records every step ([`Trace::recording`], for a replay). Points
//! are stored once each and steps refer to them by index.
//!
//! The counts are the paper's point made visible: the latent planners make **no** collision
//! check during their search (the exact validation afterwards is not the search), while the
//! joint-space baselines check every edge they try, and grid A* also labels its whole joint
//! grid beforehand ([`Counts::prepared_checks`]).
//!
//! # Example
//! ```
//! use latentplan_core::{latent::IdentityMap, planner::{LatentAStar, PlanContext, Planner, Request, Trace}, Joints, Scene};
//! let ctx = PlanContext::new(&Scene::empty().mask(), &IdentityMap).with_grid_size(32);
//! let request = Request::new(Joints::new(-60.0, 30.0), Joints::new(60.0, 120.0));
//! let mut trace = Trace::recording();
//! LatentAStar::new(latentplan_core::planner::Cost::joint())
//!     .search_traced(&ctx, &request, &mut trace)
//!     .expect("an empty scene is plannable");
//! let counts = trace.counts();
//! assert!(counts.expanded > 0);
//! assert_eq!(counts.checks, 0, "no collision check in a latent search");
//! // Replaying every step gives the same counts.
//! assert_eq!(trace.counts_after(trace.steps().len()), counts);
//! ```

use std::collections::HashMap;

use glam::DVec2;

use crate::kinematics::Joints;

/// A point a search touched: its configuration, and its latent for a latent search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TracePoint {
    /// Configuration (degrees).
    pub theta: Joints,
    /// Latent, for the latent planners' grid nodes.
    pub z: Option<DVec2>,
}

/// One step of a search. Points are indices into [`Trace::points`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Step {
    /// A* took the point off its open list and expanded it (it is closed).
    Expand(u32),
    /// Expanding `from` reached `to` (it joins the open list, or is reached again).
    Reach {
        /// The point being expanded.
        from: u32,
        /// Its neighbour.
        to: u32,
    },
    /// RRT-Connect grew tree `tree` (0: rooted at the start, 1: at the goal) by the edge
    /// `from` → `to`, checked free (one collision check).
    Grow {
        /// 0: the start's tree, 1: the goal's.
        tree: u8,
        /// The tree node it grew from.
        from: u32,
        /// The new node.
        to: u32,
    },
    /// A segment checked and found colliding (one collision check): an RRT extension that was
    /// trapped, or a grid A* path edge removed before searching again.
    Reject {
        /// Where the segment starts.
        from: u32,
        /// Where it ends.
        to: u32,
    },
    /// More collision checks whose outcome draws nothing (attaching the endpoints to the grid,
    /// checking a found path's edges, shortcutting).
    Check(u32),
}

impl Step {
    /// Whether the step adds a node to the search (an expansion, a tree edge, a rejected
    /// segment) rather than detail around one (neighbours reached, checks): what a replay's
    /// *step* moves by.
    pub fn is_node(&self) -> bool {
        matches!(
            self,
            Step::Expand(_) | Step::Grow { .. } | Step::Reject { .. }
        )
    }

    /// The point the step is about: the expanded node, the neighbour reached, the new tree
    /// node, the far end of a rejected segment.
    pub fn point(&self) -> Option<u32> {
        match *self {
            Step::Expand(p) => Some(p),
            Step::Reach { to, .. } | Step::Grow { to, .. } | Step::Reject { to, .. } => Some(to),
            Step::Check(_) => None,
        }
    }
}

/// The work of a search (or of its steps so far).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counts {
    /// A* expansions (nodes closed).
    pub expanded: usize,
    /// A* neighbours reached from an expansion.
    pub reached: usize,
    /// RRT tree edges added.
    pub grown: usize,
    /// Collision checks made during the search: points or segments, each counted once.
    pub checks: usize,
    /// Collision checks made before the search and shared by every search on the scene (grid
    /// A*'s labelling of its joint grid; 0 for the others).
    pub prepared_checks: usize,
}

impl Counts {
    fn add(&mut self, step: &Step) {
        match *step {
            Step::Expand(_) => self.expanded += 1,
            Step::Reach { .. } => self.reached += 1,
            Step::Grow { .. } => {
                self.grown += 1;
                self.checks += 1;
            }
            Step::Reject { .. } => self.checks += 1,
            Step::Check(n) => self.checks += n as usize,
        }
    }
}

/// What a point is at some step of a replay.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PointState {
    /// Not touched yet.
    #[default]
    Unseen,
    /// Reached, not yet expanded (A*'s open list).
    Open,
    /// Expanded (A*'s closed set).
    Closed,
    /// A node of RRT tree 0 (start) or 1 (goal).
    Tree(u8),
    /// The far end of a segment found colliding.
    Rejected,
}

/// What a search did: its counts, and, when recording, its points and steps in order.
#[derive(Debug, Clone, Default)]
pub struct Trace {
    recording: bool,
    points: Vec<TracePoint>,
    keys: HashMap<u64, u32>,
    steps: Vec<Step>,
    counts: Counts,
}

impl Trace {
    /// Counts only: no points or steps are kept.
    pub fn counting() -> Self {
        Trace::default()
    }

    /// Counts and records every step.
    pub fn recording() -> Self {
        Trace {
            recording: true,
            ..Trace::default()
        }
    }

    /// A recorded trace of these points, steps and counts (another [`Trace`]'s, sent from
    /// elsewhere); `None` where a step names a point past `points`.
    pub fn from_parts(points: Vec<TracePoint>, steps: Vec<Step>, counts: Counts) -> Option<Trace> {
        let n = points.len();
        let fits = |p: u32| (p as usize) < n;
        let ok = steps.iter().all(|s| match *s {
            Step::Expand(p) => fits(p),
            Step::Reach { from, to } | Step::Grow { from, to, .. } | Step::Reject { from, to } => {
                fits(from) && fits(to)
            }
            Step::Check(_) => true,
        });
        ok.then(|| Trace {
            recording: true,
            points,
            keys: HashMap::new(),
            steps,
            counts,
        })
    }

    /// Whether steps are recorded.
    pub fn is_recording(&self) -> bool {
        self.recording
    }

    /// The points the steps refer to.
    pub fn points(&self) -> &[TracePoint] {
        &self.points
    }

    /// The steps, in order.
    pub fn steps(&self) -> &[Step] {
        &self.steps
    }

    /// The whole search's counts (recorded or not).
    pub fn counts(&self) -> Counts {
        self.counts
    }

    /// The counts after the first `k` recorded steps (with the prepared checks).
    pub fn counts_after(&self, k: usize) -> Counts {
        let mut c = Counts {
            prepared_checks: self.counts.prepared_checks,
            ..Counts::default()
        };
        for s in &self.steps[..k.min(self.steps.len())] {
            c.add(s);
        }
        c
    }

    /// Each point's state after the first `k` steps.
    pub fn states_after(&self, k: usize) -> Vec<PointState> {
        let mut state = vec![PointState::Unseen; self.points.len()];
        self.apply(&mut state, 0..k);
        state
    }

    /// Applies steps `range` to `state` (one entry per point, as [`Trace::states_after`] makes
    /// them): a replay moving forward updates its states without starting over.
    pub fn apply(&self, state: &mut [PointState], range: std::ops::Range<usize>) {
        let end = range.end.min(self.steps.len());
        let mut set = |p: u32, to: PointState, only_unseen: bool| {
            if let Some(s) = state.get_mut(p as usize)
                && (!only_unseen || *s == PointState::Unseen)
            {
                *s = to;
            }
        };
        for s in &self.steps[range.start.min(end)..end] {
            match *s {
                Step::Expand(p) => set(p, PointState::Closed, false),
                Step::Reach { to, .. } => set(to, PointState::Open, true),
                Step::Grow { tree, from, to } => {
                    set(from, PointState::Tree(tree), true);
                    set(to, PointState::Tree(tree), false);
                }
                Step::Reject { to, .. } => set(to, PointState::Rejected, true),
                Step::Check(_) => {}
            }
        }
    }

    /// The index of the point with `key` (a grid node's index), added by `at` the first time.
    fn node(&mut self, key: u64, at: impl FnOnce() -> TracePoint) -> u32 {
        if let Some(&i) = self.keys.get(&key) {
            return i;
        }
        let i = self.point(at());
        self.keys.insert(key, i);
        i
    }

    /// Adds a point that no other step shares (an RRT node, a sample).
    fn point(&mut self, p: TracePoint) -> u32 {
        self.points.push(p);
        u32::try_from(self.points.len() - 1).unwrap_or(u32::MAX)
    }

    fn push(&mut self, step: Step) {
        self.counts.add(&step);
        if !self.recording {
            return;
        }
        if let (Step::Check(n), Some(Step::Check(m))) = (step, self.steps.last_mut()) {
            *m = m.saturating_add(n);
            return;
        }
        self.steps.push(step);
    }

    /// A* expanded grid node `key` (at `at`).
    pub(crate) fn expand(&mut self, key: u64, at: impl FnOnce() -> TracePoint) {
        let p = if self.recording {
            self.node(key, at)
        } else {
            0
        };
        self.push(Step::Expand(p));
    }

    /// Expanding node `from` reached node `to`.
    pub(crate) fn reach(
        &mut self,
        from: (u64, impl FnOnce() -> TracePoint),
        to: (u64, impl FnOnce() -> TracePoint),
    ) {
        let (a, b) = if self.recording {
            (self.node(from.0, from.1), self.node(to.0, to.1))
        } else {
            (0, 0)
        };
        self.push(Step::Reach { from: a, to: b });
    }

    /// The point of RRT tree `tree`'s root at `at` (0 when not recording).
    pub(crate) fn root(&mut self, tree: u8, at: Joints) -> u32 {
        if !self.recording {
            return 0;
        }
        self.node(u64::MAX - u64::from(tree), || TracePoint {
            theta: at,
            z: None,
        })
    }

    /// RRT tree `tree` grew from its node at point `from` (the root's from [`Trace::root`], or
    /// an earlier growth's) to a new node at `to`; returns the new node's point (0 when not
    /// recording).
    pub(crate) fn grow(&mut self, tree: u8, from: u32, to: Joints) -> u32 {
        let b = if self.recording {
            self.point(TracePoint { theta: to, z: None })
        } else {
            0
        };
        self.push(Step::Grow { tree, from, to: b });
        b
    }

    /// A segment from `from` to `to` was checked and collides.
    pub(crate) fn reject(&mut self, from: Joints, to: Joints) {
        let (a, b) = if self.recording {
            (
                self.point(TracePoint {
                    theta: from,
                    z: None,
                }),
                self.point(TracePoint { theta: to, z: None }),
            )
        } else {
            (0, 0)
        };
        self.push(Step::Reject { from: a, to: b });
    }

    /// `n` collision checks that draw nothing.
    pub(crate) fn checks(&mut self, n: usize) {
        if n > 0 {
            self.push(Step::Check(u32::try_from(n).unwrap_or(u32::MAX)));
        }
    }

    /// Collision checks made before the search (grid A*'s labelled grid).
    pub(crate) fn prepared(&mut self, n: usize) {
        self.counts.prepared_checks = n;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_trace_made_of_its_parts_replays_the_same_and_bad_parts_are_refused() {
        let point = TracePoint {
            theta: DVec2::new(1.0, 2.0),
            z: None,
        };
        let steps = vec![
            Step::Expand(0),
            Step::Reach { from: 0, to: 1 },
            Step::Check(3),
        ];
        let t = Trace::from_parts(vec![point; 2], steps.clone(), Counts::default()).expect("fits");
        assert!(t.is_recording());
        assert_eq!(t.steps(), &steps[..]);
        assert_eq!(t.counts_after(3).checks, 3);
        assert_eq!(
            t.states_after(2),
            vec![PointState::Closed, PointState::Open]
        );
        assert!(Trace::from_parts(vec![point], steps, Counts::default()).is_none());
    }

    fn at(x: f64) -> impl FnOnce() -> TracePoint {
        move || TracePoint {
            theta: Joints::new(x, 10.0),
            z: None,
        }
    }

    #[test]
    fn counting_keeps_no_steps_and_counts_the_same() {
        let run = |t: &mut Trace| {
            t.expand(1, at(1.0));
            t.reach((1, at(1.0)), (2, at(2.0)));
            t.reach((1, at(1.0)), (3, at(3.0)));
            t.expand(2, at(2.0));
            t.checks(2);
            t.checks(3);
            t.reject(Joints::ZERO, Joints::ONE);
        };
        let (mut a, mut b) = (Trace::counting(), Trace::recording());
        run(&mut a);
        run(&mut b);
        assert!(a.steps().is_empty() && a.points().is_empty());
        assert_eq!(a.counts(), b.counts());
        assert_eq!(
            b.counts(),
            Counts {
                expanded: 2,
                reached: 2,
                grown: 0,
                checks: 6,
                prepared_checks: 0
            }
        );
        // Consecutive checks merge into one step; a node is stored once.
        assert_eq!(b.steps().len(), 6);
        assert_eq!(b.points().len(), 5);
        assert_eq!(b.counts_after(b.steps().len()), b.counts());
        assert_eq!(b.counts_after(1).expanded, 1);
    }

    #[test]
    fn states_follow_the_steps() {
        let mut t = Trace::recording();
        t.expand(1, at(1.0));
        t.reach((1, at(1.0)), (2, at(2.0)));
        t.expand(2, at(2.0));
        t.reach((2, at(2.0)), (1, at(1.0)));
        let root = t.root(1, Joints::new(5.0, 5.0));
        let n = t.grow(1, root, Joints::new(6.0, 6.0));
        t.grow(1, n, Joints::new(7.0, 7.0));
        use PointState::*;
        assert_eq!(t.states_after(0), vec![Unseen; t.points().len()]);
        assert_eq!(t.states_after(2)[..2], [Closed, Open]);
        // Reaching a closed node leaves it closed.
        assert_eq!(t.states_after(4)[..2], [Closed, Closed]);
        assert_eq!(t.states_after(99)[2..], [Tree(1), Tree(1), Tree(1)]);
        // Applying the steps in two parts gives the same states.
        let mut s = t.states_after(3);
        t.apply(&mut s, 3..99);
        assert_eq!(s, t.states_after(99));
        assert_eq!(t.counts().grown, 2);
        assert_eq!(t.counts().checks, 2);
    }
}
