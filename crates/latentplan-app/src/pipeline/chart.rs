//! The exact chart as the scene's map ([`latentplan_core::chart`]): built when the mask or the
//! target piece changes — at once while nothing is dragged, during a drag only where its last
//! cost fits what the frame's budget left (the generator's map is shown meanwhile, and said so).

use std::sync::Arc;

use latentplan_core::chart::{Chart, ChartStats};
use latentplan_core::cspace::TargetPiece;
use latentplan_core::kinematics::{self, Joints};
use serde::{Deserialize, Serialize};

use super::{Inputs, Pipeline, shipped_map};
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

/// How far the chart got.
#[derive(Debug, Clone, PartialEq)]
pub enum ChartState {
    /// The generator's map is chosen.
    Off,
    /// The chart is built once the edit ends; the generator's map is shown meanwhile.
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
        if self.chart_key == Some(key) {
            return false;
        }
        if interacting && self.chart_ms.is_none_or(|ms| ms > left_ms) {
            self.chart = ChartState::Waiting;
            return false;
        }
        let t = now_ms();
        let piece = TargetPiece {
            points: self.pieces[index].clone(),
            holds_query: self.same_piece(inputs.start, inputs.goal) == Some(true),
        };
        self.chart_key = Some(key);
        match Chart::new(self.ctx.checker(), &piece) {
            Ok(chart) => {
                self.chart_ms = Some(now_ms() - t);
                self.timings.chart = now_ms() - t;
                self.chart = ChartState::Shown(*chart.stats());
                let (lo, hi) = kinematics::LIMITS;
                let at_limit = |q: Joints| {
                    q.x <= lo.x + 1e-9
                        || q.x >= hi.x - 1e-9
                        || q.y <= lo.y + 1e-9
                        || q.y >= hi.y - 1e-9
                };
                self.chart_border = chart.boundary().map(|(z, q)| (z, !at_limit(q))).collect();
                crate::console::emit(
                    "LP_CHART",
                    serde_json::json!({
                        "at": now_ms(),
                        "ms": self.timings.chart,
                        "points": piece.points.len(),
                    }),
                );
                self.show_map(Arc::new(chart), false);
                true
            }
            Err(e) => {
                self.chart = ChartState::Failed(e.to_string());
                false
            }
        }
    }

    /// Whether the map shown is the exact chart.
    pub fn chart_shown(&self) -> bool {
        matches!(self.chart, ChartState::Shown(_))
    }
}
