//! The exact check that turns a planner's [`Candidate`] into a [`Plan`], and what a plan says.

use std::time::Duration;

use glam::DVec2;

use super::{Candidate, Counts, NodeId, PlanContext, PlanError, Request, Result};
use crate::collision::CollisionChecker;
use crate::kinematics::{self, Joints};

/// Why a joint path is not valid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Violation {
    /// The path touches an obstacle; the first configuration along it that does.
    Collision(Joints),
    /// A vertex lies outside the joint limits.
    OutOfLimits(Joints),
    /// A vertex is not a finite number.
    NotFinite,
    /// The path is empty or does not run from the requested start to the requested goal.
    WrongEndpoints,
}

/// A validated plan.
///
/// Its validity comes only from [`validate`]'s exact check of the joint path; it has no public
/// constructor.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    planner: String,
    pub(super) joint_path: Vec<Joints>,
    latent_path: Option<Vec<DVec2>>,
    pub(super) nodes: Option<Vec<NodeId>>,
    violation: Option<Violation>,
    pub(super) fallback_used: Option<Repaired>,
    pub(super) valid_without_repair: bool,
    inversion_residual_deg: Option<[f64; 2]>,
    pub(super) repair_rounds: usize,
    pub(super) time: Duration,
    pub(super) timings: PlanTimings,
    pub(super) search_counts: Counts,
}

impl Plan {
    /// The planner that was asked (not the fallback; see [`Plan::fallback_used`]).
    pub fn planner(&self) -> &str {
        &self.planner
    }

    /// Whether the exact check found the whole joint path free and within the limits.
    pub fn is_valid(&self) -> bool {
        self.violation.is_none()
    }

    /// Why the path is invalid, if it is.
    pub fn violation(&self) -> Option<Violation> {
        self.violation
    }

    /// The first configuration along the path that touches an obstacle, if any.
    pub fn first_collision(&self) -> Option<Joints> {
        match self.violation {
            Some(Violation::Collision(q)) => Some(q),
            _ => None,
        }
    }

    /// The joint path in degrees, from the requested start to the requested goal.
    pub fn joint_path(&self) -> &[Joints] {
        &self.joint_path
    }

    /// The latent path (one latent per joint vertex) when a latent planner produced the path.
    pub fn latent_path(&self) -> Option<&[DVec2]> {
        self.latent_path.as_deref()
    }

    /// `None` when the asked planner's own path is returned; otherwise what produced it
    /// (displayed as `<replanner>-replan` for repair step (a), the joint-space planner's name
    /// for step (b)).
    pub fn fallback_used(&self) -> Option<&Repaired> {
        self.fallback_used.as_ref()
    }

    /// Whether the asked planner's own first path was valid (no repair needed).
    pub fn valid_without_repair(&self) -> bool {
        self.valid_without_repair
    }

    /// Whether the joint path follows the map's image of its latent edges (samples between the
    /// grid nodes, [`NodeId::Along`]), not only straight segments between the nodes' images.
    pub fn follows_image(&self) -> bool {
        self.nodes
            .as_ref()
            .is_some_and(|n| n.contains(&NodeId::Along))
    }

    /// Residuals of the start and goal inversions in degrees (latent planners).
    pub fn inversion_residual_deg(&self) -> Option<[f64; 2]> {
        self.inversion_residual_deg
    }

    /// Replanning rounds spent in repair step (a).
    pub fn repair_rounds(&self) -> usize {
        self.repair_rounds
    }

    /// Wall time of [`plan`](super::plan()), including the scene's grids when this call computed them.
    pub fn time(&self) -> Duration {
        self.time
    }

    /// Where [`Plan::time`] went: search, exact validation, repair.
    pub fn timings(&self) -> PlanTimings {
        self.timings
    }

    /// The work of the planner's own first search ([`Counts`]): expansions, tree edges and
    /// collision checks (zero for the latent planners). Repair's searches are not counted.
    pub fn search_counts(&self) -> Counts {
        self.search_counts
    }

    /// Length of the joint path in degrees (sum of the segments' Euclidean lengths).
    pub fn length_joint_deg(&self) -> f64 {
        joint_length(&self.joint_path)
    }

    /// Length of the tip's path in workspace units.
    pub fn length_tip(&self) -> f64 {
        tip_length(&self.joint_path)
    }
}

/// What produced a plan's path when the asked planner's own path was not valid.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Repaired {
    /// Repair step (a): the latent grid planner named `by` replanned around what collided.
    Replan {
        /// The replanner's name.
        by: String,
    },
    /// Repair step (b): the joint-space planner of this name.
    Fallback(String),
}

impl std::fmt::Display for Repaired {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Repaired::Replan { by } => f.pad(&format!("{by}-replan")),
            Repaired::Fallback(name) => f.pad(name),
        }
    }
}

/// Where a plan's time went.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlanTimings {
    /// The asked planner's search (after the endpoint checks).
    pub search: Duration,
    /// The exact validation of its path.
    pub validate: Duration,
    /// Repair: replanning, the fallback, and their validations.
    pub repair: Duration,
}

/// Length of a joint path in degrees.
pub fn joint_length(path: &[Joints]) -> f64 {
    path.windows(2).map(|w| (w[1] - w[0]).length()).sum()
}

/// Length of the tip's path in workspace units along a joint path (straight joint segments,
/// each subdivided at 0.25° so that the arcs are measured, not their chords).
pub fn tip_length(path: &[Joints]) -> f64 {
    let mut total = 0.0;
    for w in path.windows(2) {
        let n = ((w[1] - w[0]).abs().max_element() / 0.25).ceil().max(1.0) as usize;
        let mut prev = kinematics::forward(w[0]).tip;
        for i in 1..=n {
            let tip = kinematics::forward(w[0].lerp(w[1], i as f64 / n as f64)).tip;
            total += (tip - prev).length();
            prev = tip;
        }
    }
    total
}

/// Checks the endpoints as every planner needs them: inside the limits and free.
pub fn check_endpoints(checker: &CollisionChecker, start: Joints, goal: Joints) -> Result<()> {
    if !kinematics::within_limits(start) {
        return Err(PlanError::StartOutOfLimits(start));
    }
    if !kinematics::within_limits(goal) {
        return Err(PlanError::GoalOutOfLimits(goal));
    }
    if checker.collides(start) {
        return Err(PlanError::StartInCollision(start));
    }
    if checker.collides(goal) {
        return Err(PlanError::GoalInCollision(goal));
    }
    Ok(())
}

/// Checks a candidate exactly and makes it a [`Plan`]: valid only if its vertices are finite and
/// within the limits, it runs from `request.start` to `request.goal`, and
/// [`CollisionChecker::first_collision_on_path`] finds no collision.
pub fn validate(
    planner: &str,
    ctx: &PlanContext<'_>,
    request: &Request,
    candidate: Candidate,
) -> Plan {
    let path = &candidate.joint_path;
    let violation = if path.iter().any(|q| !q.is_finite()) {
        Some(Violation::NotFinite)
    } else if let Some(q) = path.iter().find(|q| !kinematics::within_limits(**q)) {
        Some(Violation::OutOfLimits(*q))
    } else if path.first() != Some(&request.start) || path.last() != Some(&request.goal) {
        Some(Violation::WrongEndpoints)
    } else {
        ctx.checker()
            .first_collision_on_path(path)
            .map(Violation::Collision)
    };
    Plan {
        planner: planner.to_owned(),
        valid_without_repair: violation.is_none(),
        joint_path: candidate.joint_path,
        latent_path: candidate.latent_path,
        nodes: candidate.nodes,
        violation,
        fallback_used: None,
        inversion_residual_deg: candidate.inversion_residual_deg,
        repair_rounds: 0,
        time: Duration::ZERO,
        timings: PlanTimings::default(),
        search_counts: Counts::default(),
    }
}
