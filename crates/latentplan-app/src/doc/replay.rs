//! Replaying a planner's search ([`Replay`]): the recorded [`Trace`], how far it has played,
//! and the points' states at that step, updated incrementally as it plays.

use latentplan_core::planner::{Counts, PointState, Step, Trace};

use super::Doc;
use crate::plan::PlannerKind;

/// Seconds a replay at speed 1× takes from the first step to the last.
pub const REPLAY_SECONDS: f64 = 8.0;

/// A search being replayed.
#[derive(Debug, Clone)]
pub struct Replay {
    /// The recorded search.
    pub trace: Trace,
    /// The planner that searched.
    pub planner: PlannerKind,
    /// Steps shown (fractional while playing).
    pub pos: f64,
    /// Whether it advances.
    pub playing: bool,
    /// Speed factor (1: the whole search in [`REPLAY_SECONDS`]).
    pub speed: f64,
    /// The pipeline's path revision it was recorded for.
    pub for_path: u64,
    /// The pipeline's C-space revision (the scene) it was recorded for.
    pub for_scene: u64,
    /// States of the points after `states.0` steps.
    states: (usize, Vec<PointState>),
    /// The indices of the steps that draw a segment (tree edges, rejected segments).
    segments: Vec<usize>,
    /// Each point's tip position in the workspace.
    tips: Vec<glam::DVec2>,
}

impl Replay {
    /// A replay of `trace` from its first step, paused.
    pub fn new(trace: Trace, planner: PlannerKind, (for_path, for_scene): (u64, u64)) -> Self {
        let states = vec![PointState::Unseen; trace.points().len()];
        let segments = trace
            .steps()
            .iter()
            .enumerate()
            .filter(|(_, s)| matches!(s, Step::Grow { .. } | Step::Reject { .. }))
            .map(|(i, _)| i)
            .collect();
        let tips = trace
            .points()
            .iter()
            .map(|p| latentplan_core::kinematics::forward(p.theta).tip)
            .collect();
        Replay {
            segments,
            tips,
            trace,
            planner,
            pos: 0.0,
            playing: false,
            speed: 1.0,
            for_path,
            for_scene,
            states: (0, states),
        }
    }

    /// Number of steps.
    pub fn len(&self) -> usize {
        self.trace.steps().len()
    }

    /// Whether the search took no step (the straight line searches nothing).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Steps shown.
    pub fn shown(&self) -> usize {
        (self.pos.max(0.0).floor() as usize).min(self.len())
    }

    /// Whether every step is shown.
    pub fn at_end(&self) -> bool {
        self.shown() >= self.len()
    }

    /// The last step shown.
    pub fn current(&self) -> Option<Step> {
        self.shown()
            .checked_sub(1)
            .and_then(|k| self.trace.steps().get(k).copied())
    }

    /// The work done by the steps shown.
    pub fn counts(&self) -> Counts {
        self.trace.counts_after(self.shown())
    }

    /// Brings the points' states up to the steps shown (moving forward applies only the new
    /// steps); the app calls it once a frame before the views draw.
    pub fn sync(&mut self) {
        let k = self.shown();
        if k < self.states.0 {
            self.states = (0, vec![PointState::Unseen; self.trace.points().len()]);
        }
        let from = self.states.0;
        self.trace.apply(&mut self.states.1, from..k);
        self.states.0 = k;
    }

    /// The segment steps shown (tree edges and rejected segments), in order.
    pub fn segments_shown(&self) -> impl Iterator<Item = Step> + '_ {
        let k = self.shown();
        self.segments
            .iter()
            .take_while(move |i| **i < k)
            .map(|i| self.trace.steps()[*i])
    }

    /// Point `i`'s tip in the workspace.
    pub fn tip(&self, i: usize) -> glam::DVec2 {
        self.tips[i]
    }

    /// Each point's state as of the last [`Replay::sync`].
    pub fn states(&self) -> &[PointState] {
        &self.states.1
    }

    /// Moves to the end of the next node (`count` times): past its expansion or tree edge and
    /// the neighbours it reached, up to the next node's step.
    pub fn step_nodes(&mut self, count: usize) {
        let steps = self.trace.steps();
        let mut k = self.shown();
        for _ in 0..count {
            while k < steps.len() && !steps[k].is_node() {
                k += 1;
            }
            if k < steps.len() {
                k += 1;
            }
            while k < steps.len() && !steps[k].is_node() {
                k += 1;
            }
        }
        self.pos = k as f64;
        self.playing = false;
    }

    /// Advances by `dt` seconds of play; stops at the end.
    pub fn advance(&mut self, dt: f64) {
        if !self.playing {
            return;
        }
        let per_second = (self.len() as f64 / REPLAY_SECONDS).max(4.0) * self.speed;
        self.pos += dt * per_second;
        if self.pos >= self.len() as f64 {
            self.pos = self.len() as f64;
            self.playing = false;
        }
    }

    /// Play, or pause; playing from the end starts over.
    pub fn toggle(&mut self) {
        self.playing = !self.playing;
        if self.playing && self.at_end() {
            self.pos = 0.0;
        }
    }

    /// Takes over a new recording of the same replay (the scene or the ends changed): the
    /// same share of the search stays shown, playing or not.
    pub fn rerecorded(&self, trace: Trace, planner: PlannerKind, revs: (u64, u64)) -> Self {
        let share = if self.is_empty() {
            1.0
        } else {
            self.pos / self.len() as f64
        };
        let mut r = Replay::new(trace, planner, revs);
        r.pos = share.clamp(0.0, 1.0) * r.len() as f64;
        r.playing = self.playing;
        r.speed = self.speed;
        r
    }
}

/// A search being recorded off the UI thread for the replay.
#[derive(Debug, Clone, Copy)]
pub(super) struct Recording {
    /// The recorder's ticket.
    ticket: u64,
    /// The path's and the scene's revisions it records.
    revs: (u64, u64),
    /// Whether it opens a replay (else it records the open one again).
    opens: bool,
}

impl Doc {
    /// Records the current planner's search on the current scene (its first search, without
    /// replanning) off the UI thread, and opens it for replay from the start once it arrives
    /// ([`Doc::follow_replay`]); a plain message where the endpoints cannot be planned.
    pub fn start_replay(&mut self) {
        self.record(true);
    }

    /// Sends the current search to the recorder (`opens`: a new replay, else the open one's
    /// new recording), or says why it cannot be planned.
    fn record(&mut self, opens: bool) {
        self.drop_recording();
        match self.pipe.record_job(&self.inputs()) {
            Ok(job) => {
                let ticket = self.recorder.submit(job);
                self.recording = Some(Recording {
                    ticket,
                    revs: self.revs(),
                    opens,
                });
            }
            Err(e) => self.no_replay(&e.to_string(), opens),
        }
    }

    /// Forgets the recording in flight: its search never arrives.
    fn drop_recording(&mut self) {
        self.recorder.cancel();
        self.recording = None;
    }

    fn no_replay(&mut self, why: &str, say: bool) {
        self.replay = None;
        if say {
            self.notify(super::Level::Warning, format!("nothing to replay: {why}"));
        }
    }

    /// Closes any open replay and asks for (or withdraws the request for) the replay of the
    /// search, opened once the map has settled ([`Doc::follow_replay`]).
    pub fn request_replay(&mut self, requested: bool) {
        self.drop_recording();
        self.replay = None;
        self.replay_requested = requested;
    }

    /// Calls `waker` whenever the recorder sends a search (set before the first replay).
    pub fn set_recorder_waker(&mut self, waker: crate::background::Waker) {
        self.recorder.set_waker(waker);
    }

    /// Whether a search is being recorded for the replay.
    pub fn recording_replay(&self) -> bool {
        self.recording.is_some()
    }

    /// Waits up to `timeout_ms` for the search being recorded (natively; at once in the
    /// browser): for tests, which run frames back to back.
    pub fn wait_for_recording(&mut self, timeout_ms: f64) {
        self.recorder.wait(timeout_ms);
    }

    /// The path's and the scene's revisions.
    fn revs(&self) -> (u64, u64) {
        (self.pipe.path_rev, self.pipe.cspace_rev)
    }

    /// Takes a recorded search: opens its replay, or becomes the open one's new recording (the
    /// same share of it shown). Returns whether anything changed.
    fn take_recording(&mut self) -> bool {
        let mut changed = false;
        for f in self.recorder.take() {
            let Some(rec) = self.recording.filter(|r| r.ticket == f.ticket && f.last) else {
                continue;
            };
            self.recording = None;
            changed = true;
            let crate::background::Outcome::Recorded(trace) = f.outcome else {
                continue;
            };
            match trace {
                Ok(trace) if rec.opens => {
                    let mut r = Replay::new(trace, self.planner(), rec.revs);
                    r.playing = true;
                    self.replay = Some(r);
                }
                Ok(trace) => {
                    if let Some(r) = &self.replay {
                        let next = r.rerecorded(trace, self.planner(), rec.revs);
                        self.replay = Some(next);
                    }
                }
                Err(why) => self.no_replay(&why, rec.opens),
            }
        }
        changed
    }

    /// Opens the replay a link asked for once the map has settled (adapted, where it adapts),
    /// and keeps an open replay on the path shown: once the map has settled and nothing is
    /// dragged, a path that changed is recorded again (the same share of it shown), off the
    /// UI thread. Returns whether the next frame has work: a replay opened or recorded again,
    /// or a recording whose result comes on the UI thread.
    pub fn follow_replay(&mut self) -> bool {
        let mut changed = self.take_recording();
        let settled = !self.pipe.pending() && !self.interacting;
        if self.replay_requested && settled {
            self.replay_requested = false;
            self.start_replay();
            changed = true;
        } else if let Some(r) = &self.replay
            && r.for_path != self.pipe.path_rev
            && settled
            && self.recording.is_none_or(|rec| rec.revs != self.revs())
        {
            self.record(false);
            changed = true;
        }
        // Where the recorder runs on this thread, its result is there for the next frame.
        changed || (self.recording.is_some() && !self.recorder.busy_off_thread())
    }

    /// A replay that is open and was recorded on the scene shown: what the views draw (while
    /// the map adapts, the search recorded before it, until it is recorded again).
    pub fn replay_shown(&self) -> Option<&Replay> {
        self.replay
            .as_ref()
            .filter(|r| r.for_scene == self.pipe.cspace_rev)
    }

    /// Whether the views hide the path: a replay that has not reached its end yet (the path
    /// appears when the search gets there), or planning waits for the exact chart.
    pub fn path_hidden(&self) -> bool {
        self.pipe.path_held
            || self
                .replay_shown()
                .is_some_and(|r| !r.at_end() && !r.is_empty())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use latentplan_core::Scene;
    use latentplan_core::model::MapSource;

    use crate::pipeline::Pipeline;

    /// Runs the doc's replay frames until the search being recorded has arrived.
    fn recorded(d: &mut Doc) {
        for _ in 0..600 {
            if !d.recording_replay() {
                return;
            }
            d.wait_for_recording(100.0);
            d.follow_replay();
        }
        panic!("no recording within a minute");
    }

    fn doc_with(planner: PlannerKind) -> Doc {
        let mut d = Doc::new(Pipeline::new(MapSource::Identity));
        d.open(
            Scene::from_json(
                r#"{"version": 1, "obstacles": [{"circle": {"center": [1.4, 0.0], "radius": 0.2}}],
                    "start": [-60, 30], "goal": [60, 30]}"#,
            )
            .expect("valid"),
        );
        d.set_planner(planner);
        let inputs = d.inputs();
        assert!(d.pipe.settle(&inputs, 100));
        d
    }

    #[test]
    fn a_replay_steps_node_by_node_and_plays_to_the_end() {
        let mut d = doc_with(PlannerKind::LatentAstar);
        d.start_replay();
        assert!(d.replay.is_none(), "recorded off the UI thread");
        recorded(&mut d);
        let r = d.replay.as_mut().expect("a replay");
        assert!(r.playing && r.shown() == 0 && !r.is_empty());
        r.step_nodes(1);
        assert!(!r.playing);
        let one = r.shown();
        assert_eq!(
            r.trace.steps()[..one]
                .iter()
                .filter(|s| s.is_node())
                .count(),
            1
        );
        assert_eq!(r.counts().expanded, 1);
        r.sync();
        assert!(r.states().contains(&PointState::Closed));
        r.step_nodes(10);
        assert_eq!(r.counts().expanded, 11);
        // Scrubbing back recomputes the states.
        r.pos = 0.0;
        r.sync();
        assert!(r.states().iter().all(|s| *s == PointState::Unseen));
        r.toggle();
        for _ in 0..1000 {
            r.advance(0.05);
        }
        assert!(r.at_end() && !r.playing);
        assert_eq!(r.counts(), r.trace.counts());
        assert_eq!(r.counts().checks, 0, "latent A* checks nothing");
        assert!(!d.path_hidden());
    }

    #[test]
    fn a_replay_follows_a_changed_path_once_the_drag_ends() {
        let mut d = doc_with(PlannerKind::GridAstar);
        d.start_replay();
        recorded(&mut d);
        d.replay.as_mut().expect("a replay").pos = 5.0;
        assert!(d.path_hidden());
        let before = d.replay.as_ref().map(|r| r.trace.counts());
        d.set_end(
            super::super::End::Goal,
            latentplan_core::Joints::new(50.0, 40.0),
        );
        let inputs = d.inputs();
        d.interacting = true;
        d.pipe.update(&inputs, true, 1e9);
        assert!(!d.follow_replay(), "not while dragging");
        assert!(
            d.replay_shown().is_some(),
            "the same scene: the last recording stays"
        );
        d.interacting = false;
        assert!(d.follow_replay());
        assert!(d.recording_replay());
        recorded(&mut d);
        let r = d.replay_shown().expect("recorded again");
        assert_ne!(Some(r.trace.counts()), before, "a new search");
        assert!(r.counts().prepared_checks > 0);
        // A new obstacle: the old recording is not drawn until it is recorded again.
        d.add_shape(latentplan_core::scene::Shape::Circle {
            center: glam::DVec2::new(-0.5, 1.2),
            radius: 0.2,
        });
        let inputs = d.inputs();
        assert!(d.pipe.settle(&inputs, 100));
        assert!(d.replay_shown().is_none());
        assert!(d.follow_replay());
        recorded(&mut d);
        assert!(d.replay_shown().is_some());
    }

    #[test]
    fn a_link_that_asks_for_the_replay_opens_it_once_the_map_is_ready() {
        let mut d = Doc::new(Pipeline::new(MapSource::Identity));
        let mut shared = doc_with(PlannerKind::LatentAstar).shared();
        assert!(!shared.replay);
        shared.replay = true;
        d.open_shared(shared);
        assert!(d.shared().replay, "the link is kept while waiting");
        assert!(!d.follow_replay(), "the map is not ready yet");
        let inputs = d.inputs();
        assert!(d.pipe.settle(&inputs, 100));
        assert!(d.follow_replay());
        recorded(&mut d);
        assert!(d.replay.as_ref().is_some_and(|r| r.playing));
        assert!(d.shared().replay);
    }

    #[test]
    fn an_unplannable_query_gives_a_message_not_a_replay() {
        let mut d = doc_with(PlannerKind::RrtConnect);
        d.set_end(
            super::super::End::Start,
            latentplan_core::Joints::new(0.0, 5.0),
        );
        let inputs = d.inputs();
        assert!(d.pipe.settle(&inputs, 100));
        d.start_replay();
        recorded(&mut d);
        assert!(d.replay.is_none());
        let m = d.messages.last().expect("a message");
        assert!(m.text.starts_with("nothing to replay"), "{}", m.text);
    }
}
