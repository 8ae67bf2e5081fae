//! The path stage: the chosen planner on the scene's context, the exact validation of what it
//! found, where the path first collides, and a recorded search for the replay.

use latentplan_core::kinematics::Joints;
use latentplan_core::planner::{self, PlanError, Violation};

use super::{Inputs, Pipeline};
use crate::plan;
use crate::platform::now_ms;

/// Where a path first collides (or otherwise fails the exact check).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Collision {
    /// The colliding configuration.
    pub theta: Joints,
    /// Index of the joint-path segment it lies on.
    pub segment: usize,
    /// Position along that segment, in `[0, 1]`.
    pub fraction: f64,
}

impl Pipeline {
    /// The job that records the search `inputs`' planner makes on the current scene and map
    /// (its first search, no replanning) off the UI thread, for a replay: the scene, the map shown and its
    /// planner grid as mapped and checked here, the endpoints and the planner. The endpoints
    /// are checked here first, so that an unplannable query gets its message at once.
    ///
    /// # Errors
    /// The endpoints' errors ([`PlanError`]: out of limits, in collision).
    pub fn record_job(&self, inputs: &Inputs) -> Result<crate::background::Job, PlanError> {
        planner::check_endpoints(self.ctx.checker(), inputs.start, inputs.goal)?;
        let grid = self
            .grid()
            .filter(|g| g.n() == super::FULL)
            .map(|g| crate::background::MappedGrid::of(g, self.ctx.node_collides()));
        Ok(crate::background::Job::Record {
            mask: inputs.mask,
            map: self.map.clone(),
            grid,
            start: inputs.start,
            goal: inputs.goal,
            planner: inputs.planner.planner(inputs.criterion),
            seed: inputs.seed,
        })
    }

    /// Replans and validates if anything changed; places the start and goal in the latent
    /// square (the latent planner's own inversion, else the nearest grid latent).
    pub(super) fn update_path(&mut self, inputs: &Inputs) -> bool {
        let key = (*inputs, self.map_rev);
        if self.plan_key == Some(key) || self.path_held {
            return false;
        }
        let Some(grid) = self.ctx.latent_grid_if_mapped() else {
            return false;
        };
        let t = now_ms();
        let path = plan::plan(
            (inputs.planner, inputs.criterion, inputs.replan, inputs.seed),
            &self.ctx,
            inputs.start,
            inputs.goal,
        );
        self.timings.plan = now_ms() - t;
        self.timings.plan_grid = grid.n();
        if let Ok(p) = &path {
            self.timings.search = p.search_ms;
            self.timings.validate = p.validate_ms;
        }
        match &path {
            Ok(p) if p.latent_is_plan => {
                self.z_start = p.latent.first().copied().unwrap_or(self.z_start);
                self.z_goal = p.latent.last().copied().unwrap_or(self.z_goal);
            }
            _ => {
                self.z_start = grid.nearest_latent(inputs.start);
                self.z_goal = grid.nearest_latent(inputs.goal);
            }
        }
        self.collision = path.as_ref().ok().and_then(|p| match p.violation {
            Some(Violation::Collision(q) | Violation::OutOfLimits(q)) => {
                let (segment, fraction) = plan::locate(&p.joints, q);
                Some(Collision {
                    theta: q,
                    segment,
                    fraction,
                })
            }
            _ => None,
        });
        self.path = path;
        self.plan_key = Some(key);
        self.path_rev += 1;
        true
    }
}
