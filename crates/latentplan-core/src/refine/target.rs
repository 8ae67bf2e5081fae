//! The scene's target ([`Target`]): the free piece of its 1° C-space the map should cover
//! ([`CSpace::target_piece`]), with the signed distance field of the piece (or, toward a
//! chart, of the points the chart keeps) that the pose and edge penalties read.

use glam::DVec2;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::teacher::Teacher;
use crate::chart::{self, Chart};
use crate::collision::CollisionChecker;
use crate::cspace::{CSpace, JointGrid, TargetPiece};
use crate::field::JointField;
use crate::kinematics::{self, Joints};
use crate::latent::LatentMap;

/// Where the signed distance stops growing (degrees).
const FIELD_CAP_DEG: f32 = 30.0;

/// Why a scene cannot be refined for.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RefineError {
    /// No configuration of the scene is free: there is nothing to map onto.
    #[error("the scene has no collision-free configuration to map onto")]
    NoFreeSpace,
}

/// The scene's target: its piece, the piece's signed distance field, and a teacher map when
/// the generator is regressed toward one ([`Target::with_teacher`]).
#[derive(Debug, Clone)]
pub struct Target {
    /// The free piece the map should cover.
    pub piece: TargetPiece,
    pub(super) field: JointField,
    pub(super) teacher: Option<std::sync::Arc<Teacher>>,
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
        Target {
            piece,
            field,
            teacher: None,
        }
    }

    /// The same target with `map` (a chart of the same piece, say) as the teacher that the
    /// teacher and shape terms regress the generator toward ([`RefineConfig::lambda_teacher`]).
    ///
    /// [`RefineConfig::lambda_teacher`]: super::RefineConfig::lambda_teacher
    pub fn with_teacher(self, map: &dyn LatentMap) -> Target {
        Target {
            teacher: Some(std::sync::Arc::new(Teacher::of_map(map))),
            ..self
        }
    }

    /// The target for regressing the generator toward `chart`, the exact chart of `piece` on
    /// the scene of `checker`: the chart as the teacher ([`Target::with_teacher`]), and the
    /// penalties' signed distance taken on the points the chart is laid over
    /// ([`chart::kept_points`]) rather than on the whole piece. The 1° grid does not see an
    /// obstacle's tip that reaches between its points, and the field of the whole piece puts
    /// such a tip well inside the margin; the chart's trim has read the exact clearance there.
    /// On seed 7's wild scenes (the tuning set; `latentplan bench chart --seed 7 --fold0 0
    /// --adapt 1200`) this took latent A* valid without repair from 98.47 % to 99.20 % and
    /// folded cells from 0.87 % to 0.78 %, with the margin at 0.75° (`RefineConfig::toward_chart`).
    pub fn toward_chart(piece: TargetPiece, chart: &Chart, checker: &CollisionChecker) -> Target {
        let kept = TargetPiece {
            points: chart::kept_points(checker, &piece),
            holds_query: piece.holds_query,
        };
        let field =
            JointField::signed_distance(&kept.as_cspace(JointGrid::EVALUATION), FIELD_CAP_DEG);
        Target {
            piece,
            field,
            teacher: Some(std::sync::Arc::new(Teacher::of_map(chart))),
        }
    }

    /// The piece's bounding box, `pad_deg` degrees wider on every side and clipped to the joint
    /// box, as a frame `(lo, span)` of normalised configurations
    /// ([`SceneGenerator::with_frame`](crate::model::SceneGenerator::with_frame)).
    pub fn frame(&self, pad_deg: f64) -> (DVec2, DVec2) {
        let Some((lo, hi)) = bounds(&self.piece.points) else {
            return (DVec2::ZERO, DVec2::ONE);
        };
        let pad = DVec2::splat(pad_deg);
        let lo = kinematics::normalize(lo - pad).clamp(DVec2::ZERO, DVec2::ONE);
        let hi = kinematics::normalize(hi + pad).clamp(DVec2::ZERO, DVec2::ONE);
        (lo, (hi - lo).max(DVec2::splat(1e-3)))
    }

    /// The piece's share of the joint box: its grid points over the 1° grid's.
    pub(super) fn area_share(&self) -> f64 {
        self.piece.points.len() as f64 / JointGrid::EVALUATION.len() as f64
    }

    /// The piece's grid points at least `depth` degrees inside it (by its signed distance),
    /// the samples the cover term pulls the map toward; all of them where none is that deep.
    pub(super) fn cover_points(&self, depth: f64) -> Vec<usize> {
        let inner: Vec<usize> = self
            .piece
            .points
            .iter()
            .copied()
            .filter(|&k| f64::from(self.field.at(k)) >= depth)
            .collect();
        if inner.is_empty() {
            self.piece.points.clone()
        } else {
            inner
        }
    }
}

/// A uniform sample of grid points `points` (normalised joints): one of them, jittered within
/// its 1° cell.
pub(super) fn sample(points: &[usize], rng: &mut ChaCha8Rng) -> DVec2 {
    let k = points[rng.random_range(0..points.len())];
    let q = JointGrid::EVALUATION.point(k)
        + DVec2::new(rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5));
    kinematics::normalize(kinematics::clamp_to_limits(q))
}

/// The bounding box `(lo, hi)` of `points` of the 1° evaluation grid (`None` for no points).
fn bounds(points: &[usize]) -> Option<(Joints, Joints)> {
    let grid = JointGrid::EVALUATION;
    let mut q = points.iter().map(|&k| grid.point(k));
    let first = q.next()?;
    Some(q.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p))))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::CollisionChecker;
    use crate::mask::Mask;

    #[test]
    fn cover_points_lie_deep_inside_the_piece_or_are_the_whole_piece() {
        let truth = super::super::testing::obstacle_cspace();
        let target = Target::new(&truth, None).expect("free space");
        let all = &target.piece.points;
        assert_eq!(&target.cover_points(0.0), all);
        let deep = target.cover_points(2.0);
        assert!(!deep.is_empty() && deep.len() < all.len());
        let piece: std::collections::HashSet<usize> = all.iter().copied().collect();
        assert!(
            deep.iter()
                .all(|&k| target.field.at(k) >= 2.0 && piece.contains(&k))
        );
        // Deeper than any point: the whole piece, not nothing to sample.
        assert_eq!(&target.cover_points(1e9), all);
    }

    #[test]
    fn the_frame_is_the_pieces_bounding_box_padded_and_clipped_to_the_box() {
        let truth = super::super::testing::obstacle_cspace();
        let mut target = Target::new(&truth, None).expect("free space");
        // Keep the piece's points in a window of the box, so that the padding shows.
        let grid = JointGrid::EVALUATION;
        target.piece.points.retain(|&k| {
            let q = grid.point(k);
            (-40.0..=30.0).contains(&q.x) && (40.0..=90.0).contains(&q.y)
        });
        assert!(!target.piece.points.is_empty());
        let (lo, span) = target.frame(3.0);
        let (lo, hi) = (
            kinematics::denormalize(lo),
            kinematics::denormalize(lo + span),
        );
        let (plo, phi) = bounds(&target.piece.points).expect("points");
        assert!((lo - (plo - 3.0)).abs().max_element() < 1e-9, "{lo} {plo}");
        assert!((hi - (phi + 3.0)).abs().max_element() < 1e-9, "{hi} {phi}");
        // The whole piece reaches the box's edges: its frame is clipped to them.
        let whole = Target::new(&truth, None).expect("free space");
        let (lo, span) = whole.frame(3.0);
        let (plo, phi) = bounds(&whole.piece.points).expect("points");
        let clipped = |q: DVec2| kinematics::normalize(q).clamp(DVec2::ZERO, DVec2::ONE);
        assert_eq!(lo, clipped(plo - 3.0));
        assert!((lo + span - clipped(phi + 3.0)).abs().max_element() < 1e-12);
        assert!(lo.min_element() == 0.0, "{lo}: the piece reaches a limit");
        // No points: the whole box.
        target.piece.points.clear();
        assert_eq!(target.frame(3.0), (DVec2::ZERO, DVec2::ONE));
    }

    #[test]
    fn toward_a_chart_the_margin_is_read_inside_the_points_the_chart_keeps() {
        // Seed 7's wild scene 0 (clutter): the chart's trim leaves out rim points that
        // obstacles nearly touch; the penalties' field counts them as outside.
        let mask = crate::wild::scene(7, 0).mask();
        let truth = crate::metrics::map::SceneTruth::new(&mask, None);
        let piece = truth.piece.clone().expect("free space");
        let chart = Chart::new(&truth.checker, &piece).expect("a chart");
        let whole = Target::from_piece(piece.clone());
        let toward = Target::toward_chart(piece.clone(), &chart, &truth.checker);
        assert_eq!(toward.piece, piece, "the piece itself stays the target");
        assert!(toward.teacher.is_some());
        let kept = chart::kept_points(&truth.checker, &piece);
        assert!(kept.len() < piece.points.len(), "the trim left nothing out");
        for &k in &piece.points {
            let (w, t) = (whole.field.at(k), toward.field.at(k));
            assert!(t <= w, "{k}: {t} > {w}");
            // A point the chart leaves out lies outside its field; one it keeps inside.
            assert_eq!(t > 0.0, kept.binary_search(&k).is_ok(), "{k}: {t}");
        }
    }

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
