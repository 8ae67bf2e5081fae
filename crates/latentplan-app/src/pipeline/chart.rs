//! The exact chart as the scene's map ([`latentplan_core::chart`]): built off the UI thread
//! ([`crate::background`]) when the mask or the target piece changes, the generator's map shown
//! meanwhile (and said so). During a drag the chart of the scene as it is is asked for whenever
//! none is being built, so a pause in the drag shows it; when the edit ends, a stale chart still
//! being built is dropped and the final scene's asked for.

use std::sync::Arc;

use latentplan_core::chart::ChartStats;
use latentplan_core::kinematics::{self, Joints};
use latentplan_core::mask::Mask;
use serde::{Deserialize, Serialize};

use super::{Inputs, Pipeline, shipped_map};
use crate::background::{ChartMapped, Finished, Job, Outcome, SceneMap};
use crate::platform::now_ms;

/// Which map the scene is planned on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum MapChoice {
    /// The exact chart of the free piece holding start and goal: no latent over an obstacle.
    #[default]
    Chart,
    /// The generator (the paper's cGAN), adapted to the scene where *Adapt* is on.
    Generator,
}

/// A chart being built off the UI thread.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct ChartJob {
    /// The background's ticket.
    pub(super) ticket: u64,
    /// The mask and target piece (its first grid point) it charts.
    pub(super) key: (Mask, usize),
    /// The piece's grid points.
    points: usize,
    /// When it was submitted (ms).
    submitted: f64,
}

/// How far the chart got.
#[derive(Debug, Clone, PartialEq)]
pub enum ChartState {
    /// The generator's map is chosen.
    Off,
    /// The chart is being built (off the UI thread where a worker runs); the generator's map is
    /// shown meanwhile.
    Waiting,
    /// The chart is shown.
    Shown(ChartStats),
    /// No chart on this scene, and why.
    Failed(String),
}

impl Pipeline {
    /// The index (in [`Pipeline::free_pieces`]) of the target piece for `start` and `goal`:
    /// the piece holding both, else the largest; `None` without free space.
    pub fn target_piece_index(&self, start: Joints, goal: Joints) -> Option<usize> {
        let grid = self.ctx.cspace().grid;
        let piece = |q: Joints| {
            self.piece_of
                .get(grid.nearest_index(q))
                .copied()
                .filter(|&p| p != u32::MAX)
        };
        match (piece(start), piece(goal)) {
            (Some(a), Some(b)) if a == b => Some(a as usize),
            _ => (!self.pieces.is_empty()).then_some(0),
        }
    }

    /// Shows the chart of the target piece when `inputs` choose it and it is not shown yet;
    /// returns whether the map changed.
    pub(super) fn update_chart(
        &mut self,
        inputs: &Inputs,
        interacting: bool,
        left_ms: f64,
    ) -> bool {
        if inputs.map != MapChoice::Chart {
            let was_shown = matches!(self.chart, ChartState::Shown(_));
            if self.chart_job.is_some() {
                self.cancel_background();
            }
            self.chart = ChartState::Off;
            self.chart_border.clear();
            self.chart_key = None;
            if was_shown {
                let map = shipped_map(self.shipped.as_ref());
                self.show_map(map, false);
            }
            return was_shown;
        }
        let Some(index) = self.target_piece_index(inputs.start, inputs.goal) else {
            self.chart = ChartState::Failed("no collision-free configuration".into());
            return false;
        };
        let key = (inputs.mask, self.pieces[index][0]);
        let changed = false;
        if self.chart_key == Some(key) {
            return changed;
        }
        // The chart shown (if any) is another piece's: coming back to that piece asks again.
        self.chart_key = None;
        self.chart = ChartState::Waiting;
        if let Some(job) = self.chart_job {
            if job.key == key || interacting {
                // Its own chart is coming, or a stale one is and the drag goes on: the chart of
                // the scene as it is then is asked for once that one is in.
                return changed;
            }
            // The edit ended while a stale chart was being built: it is dropped mid-build.
            self.cancel_background();
        }
        // Without a worker the chart is built here, on the UI thread: during a drag only where
        // its last cost fits what the frame's budget left.
        if !self.background.off_thread()
            && interacting
            && self.chart_ms.is_none_or(|ms| ms > left_ms)
        {
            return changed;
        }
        let piece = &self.pieces[index];
        let ticket = self.background.submit(Job::Chart {
            mask: inputs.mask,
            points: piece.clone(),
            holds_query: self.same_piece(inputs.start, inputs.goal) == Some(true),
        });
        self.chart_job = Some(ChartJob {
            ticket,
            key,
            points: piece.len(),
            submitted: now_ms(),
        });
        // Where the job ran at once (no worker), its chart is shown on this frame.
        let mut changed = changed;
        if !self.background.off_thread() {
            for f in self.background.take() {
                changed |= self.receive(f, inputs);
            }
        }
        changed
    }

    /// The target piece's key for `inputs`: the mask and the piece's first grid point.
    fn chart_key_for(&self, inputs: &Inputs) -> Option<(Mask, usize)> {
        let index = self.target_piece_index(inputs.start, inputs.goal)?;
        Some((inputs.mask, self.pieces[index][0]))
    }

    /// Takes the chart the background built for the job in flight: shown where it charts
    /// the scene as it is now, dropped where the scene was edited since. Returns whether the
    /// map changed.
    pub(super) fn receive_chart(&mut self, f: Finished, inputs: &Inputs) -> bool {
        let Some(job) = self.chart_job.filter(|job| job.ticket == f.ticket) else {
            return false;
        };
        self.chart_job = None;
        let Outcome::Chart(chart) = f.outcome else {
            return false;
        };
        if self.mask != Some(inputs.mask) || self.chart_key_for(inputs) != Some(job.key) {
            return false;
        }
        self.show_chart(job, chart, f.ms, f.off_thread)
    }

    /// Shows the chart `job` asked for (or says why there is none): it took `ms` to build,
    /// off the UI thread or not. Returns whether the map changed.
    fn show_chart(
        &mut self,
        job: ChartJob,
        chart: Result<ChartMapped, String>,
        ms: f64,
        off_thread: bool,
    ) -> bool {
        self.chart_key = Some(job.key);
        let ChartMapped {
            chart,
            grid,
            samples,
        } = match chart {
            Ok(done) => done,
            Err(why) => {
                self.chart = ChartState::Failed(why);
                return false;
            }
        };
        self.chart_ms = Some(ms);
        self.timings.chart = ms;
        self.chart = ChartState::Shown(*chart.stats());
        let (lo, hi) = kinematics::LIMITS;
        let at_limit = |q: Joints| {
            q.x <= lo.x + 1e-9 || q.x >= hi.x - 1e-9 || q.y <= lo.y + 1e-9 || q.y >= hi.y - 1e-9
        };
        self.chart_border = chart.boundary().map(|(z, q)| (z, !at_limit(q))).collect();
        let now = now_ms();
        crate::console::emit(
            "LP_CHART",
            serde_json::json!({
                "at": now,
                "ms": ms,
                "wall": now - job.submitted,
                "off_thread": off_thread,
                "points": job.points,
                "steps": chart.stats().millis,
            }),
        );
        self.show_map_with(SceneMap::Chart(Arc::from(chart)), false, Some(grid));
        self.mapped_samples = Some(samples);
        true
    }

    /// Waits up to `timeout_ms` for a chart being built off the UI thread (natively; at once in
    /// the browser): for tests and benches, which run frames back to back.
    pub fn wait_for_background(&mut self, timeout_ms: f64) {
        self.background.wait(timeout_ms);
    }

    /// Whether the map shown is the exact chart.
    pub fn chart_shown(&self) -> bool {
        matches!(self.chart, ChartState::Shown(_))
    }

    /// Which piece the chart shown charts, for start and goal at `start` and `goal`, in a
    /// user's words: the chart is of the target piece, theirs where they lie free in one.
    pub fn chart_piece(&self, start: Joints, goal: Joints) -> &'static str {
        if self.same_piece(start, goal) == Some(true) {
            "the free piece holding start and goal"
        } else {
            "the largest free piece (start and goal do not lie free in one piece)"
        }
    }
}
