//! The scene's target ([`Target`]): the free piece of its 1° C-space the map should cover
//! ([`CSpace::target_piece`]), with the piece's signed distance field.

use glam::DVec2;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::cspace::{CSpace, JointGrid, TargetPiece};
use crate::field::JointField;
use crate::kinematics::{self, Joints};

/// Where the signed distance stops growing (degrees).
const FIELD_CAP_DEG: f32 = 30.0;

/// Why a scene cannot be refined for.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RefineError {
    /// No configuration of the scene is free: there is nothing to map onto.
    #[error("the scene has no collision-free configuration to map onto")]
    NoFreeSpace,
}

/// The scene's target: its piece, the piece's signed distance field.
#[derive(Debug, Clone)]
pub struct Target {
    /// The free piece the map should cover.
    pub piece: TargetPiece,
    pub(super) field: JointField,
}

impl Target {
    /// The target of a map on the scene whose 1° C-space is `truth`, for `query` (start and
    /// goal) if given.
    ///
    /// # Errors
    /// [`RefineError::NoFreeSpace`] when `truth` has no free point.
    pub fn new(truth: &CSpace, query: Option<(Joints, Joints)>) -> Result<Target, RefineError> {
        let piece = truth.target_piece(query).ok_or(RefineError::NoFreeSpace)?;
        Ok(Target::from_piece(piece))
    }

    /// The target of an already chosen piece of the 1° evaluation grid
    /// ([`CSpace::target_piece`]).
    pub fn from_piece(piece: TargetPiece) -> Target {
        let field =
            JointField::signed_distance(&piece.as_cspace(JointGrid::EVALUATION), FIELD_CAP_DEG);
        Target { piece, field }
    }

    /// A uniform sample of the piece (normalised joints): a grid point of it, jittered within
    /// its 1° cell.
    pub(super) fn sample(&self, rng: &mut ChaCha8Rng) -> DVec2 {
        let k = self.piece.points[rng.random_range(0..self.piece.points.len())];
        let q = JointGrid::EVALUATION.point(k)
            + DVec2::new(rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5));
        kinematics::normalize(kinematics::clamp_to_limits(q))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::CollisionChecker;
    use crate::mask::Mask;

    #[test]
    fn a_scene_without_free_space_is_an_error() {
        let mut full = Mask::EMPTY;
        for row in 0..32 {
            for col in 0..24 {
                full.set(row, col, true);
            }
        }
        let checker = CollisionChecker::new(&full);
        let truth = crate::cspace::CSpace::compute_with(&checker, JointGrid::EVALUATION);
        assert_eq!(
            Target::new(&truth, None).map(|_| ()),
            Err(RefineError::NoFreeSpace)
        );
    }
}
