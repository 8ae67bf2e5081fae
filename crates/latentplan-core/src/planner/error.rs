//! Why no plan could be made.

use crate::kinematics::Joints;

/// Why no plan could be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// The start lies outside the joint limits (or is not a number).
    #[error("start ({}°, {}°) is outside the joint limits θ1 ∈ [-90, 90], θ2 ∈ [5, 150]", .0.x, .0.y)]
    StartOutOfLimits(Joints),
    /// The goal lies outside the joint limits (or is not a number).
    #[error("goal ({}°, {}°) is outside the joint limits θ1 ∈ [-90, 90], θ2 ∈ [5, 150]", .0.x, .0.y)]
    GoalOutOfLimits(Joints),
    /// The start configuration touches an obstacle.
    #[error("start ({:.1}°, {:.1}°) is in collision", .0.x, .0.y)]
    StartInCollision(Joints),
    /// The goal configuration touches an obstacle.
    #[error("goal ({:.1}°, {:.1}°) is in collision", .0.x, .0.y)]
    GoalInCollision(Joints),
    /// The planner found no path (a joint-space search exhausted, or every grid node removed).
    #[error("{0}: no path found")]
    NoPath(String),
}

/// Results of the planners.
pub type Result<T> = std::result::Result<T, PlanError>;
