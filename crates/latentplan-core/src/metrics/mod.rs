//! The paper's metrics (eq. 4–5) under the protocol of `docs/conventions.md`.
//!
//! Latents at the centres of a 181 × 146 grid are mapped to θ; each θ is rounded to the nearest
//! point of the 1° grid. `Gen` = grid points hit at least once, `Free` = collision-free grid
//! points; `TP = |Gen ∩ Free|`, `FP = |Gen \ Free|`, `FN = |Free \ Gen|`,
//! `IoU = TP / (TP + FP + FN)`, `precision = TP / (TP + FP)`. Sample precision is the share of
//! samples whose (unrounded) θ is collision-free by the exact check.

use serde::{Deserialize, Serialize};

pub mod map;

pub use map::{MapMetrics, PlanningPairs, PlanningValue, SceneTruth};

use crate::collision::CollisionChecker;
use crate::cspace::{CSpace, JointGrid};
use crate::kinematics::Joints;
use crate::latent::{self, LatentMap};
use crate::mask::Mask;

/// One scene's figures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Intersection over union of generated and free grid points.
    pub iou: f64,
    /// Share of generated grid points that are free.
    pub precision: f64,
    /// Share of samples whose θ is free.
    pub sample_precision: f64,
    /// Generated and free.
    pub tp: usize,
    /// Generated but colliding.
    pub fp: usize,
    /// Free but never generated.
    #[serde(rename = "fn")]
    pub fn_: usize,
}

/// Scores generated configurations against the truth on the 1° grid.
///
/// `truth` must be the [`JointGrid::EVALUATION`] C-space of the scene `checker` was made for.
/// An empty union scores IoU 1; no generated point scores precision 0.
pub fn score(truth: &CSpace, checker: &CollisionChecker, generated: &[Joints]) -> Metrics {
    let grid = truth.grid;
    let mut hit = vec![false; grid.len()];
    let mut free_samples = 0usize;
    for &q in generated {
        hit[grid.nearest_index(q)] = true;
        if !checker.collides(q) {
            free_samples += 1;
        }
    }
    let (mut tp, mut fp, mut fn_) = (0, 0, 0);
    for (h, c) in hit.iter().zip(&truth.collides) {
        match (*h, *c) {
            (true, false) => tp += 1,
            (true, true) => fp += 1,
            (false, false) => fn_ += 1,
            (false, true) => {}
        }
    }
    let ratio = |a: usize, b: usize, empty: f64| if b == 0 { empty } else { a as f64 / b as f64 };
    Metrics {
        iou: ratio(tp, tp + fp + fn_, 1.0),
        precision: ratio(tp, tp + fp, 0.0),
        sample_precision: ratio(free_samples, generated.len(), 0.0),
        tp,
        fp,
        fn_,
    }
}

/// The paper's evaluation of a latent map on one scene: 181 × 146 latents at cell centres.
pub fn evaluate(map: &dyn LatentMap, mask: &Mask) -> Metrics {
    let (checker, truth, thetas) = sample(map, mask);
    score(&truth, &checker, &thetas)
}

/// The map's configurations at the paper's 181 × 146 latent samples (the cell centres of the
/// evaluation grid's shape), which [`score`] judges.
pub fn samples(map: &dyn LatentMap) -> Vec<Joints> {
    let grid = JointGrid::EVALUATION;
    map.map(&latent::cell_centres(grid.n1, grid.n2))
}

/// The scene's checker and 1° C-space, and the map's configurations at the 181 × 146 latent
/// cell centres.
fn sample(map: &dyn LatentMap, mask: &Mask) -> (CollisionChecker, CSpace, Vec<Joints>) {
    let checker = CollisionChecker::new(mask);
    let truth = CSpace::compute_with(&checker, JointGrid::EVALUATION);
    (checker, truth, samples(map))
}

/// Upper edges (degrees) of the depth bins of [`FpDepths`]; the last bin is everything deeper.
pub const FP_DEPTH_BINS: [f32; 4] = [1.0, 2.0, 4.0, 8.0];

/// How deep the false positives lie inside the C-space obstacles: counts of generated-but-
/// colliding grid points by their distance to the nearest free grid point (chamfer, degrees),
/// in the bins `≤ 1°, ≤ 2°, ≤ 4°, ≤ 8°, > 8°`. Shallow ones are boundary errors a safety
/// margin would remove; deep ones are latents the map sends across obstacles.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct FpDepths(pub [usize; 5]);

impl FpDepths {
    /// The depths of `generated`'s false positives on `truth` (the 1° C-space).
    pub fn of(truth: &CSpace, generated: &[Joints]) -> FpDepths {
        let grid = truth.grid;
        let mut hit = vec![false; grid.len()];
        for &q in generated {
            hit[grid.nearest_index(q)] = true;
        }
        let depth = truth.distances();
        let mut bins = [0usize; 5];
        for k in (0..grid.len()).filter(|&k| hit[k] && truth.collides[k]) {
            let b = FP_DEPTH_BINS
                .iter()
                .position(|edge| depth[k] <= *edge)
                .unwrap_or(FP_DEPTH_BINS.len());
            bins[b] += 1;
        }
        FpDepths(bins)
    }

    /// The share of false positives in each bin (zeros without false positives).
    pub fn shares(&self) -> [f64; 5] {
        let n: usize = self.0.iter().sum();
        self.0
            .map(|c| if n == 0 { 0.0 } else { c as f64 / n as f64 })
    }
}

impl std::ops::Add for FpDepths {
    type Output = FpDepths;

    /// The sum of two tallies.
    fn add(self, other: FpDepths) -> FpDepths {
        let mut b = self.0;
        b.iter_mut().zip(other.0).for_each(|(a, x)| *a += x);
        FpDepths(b)
    }
}

/// One scene's evaluation in detail: the metrics, where the false positives lie, and how the
/// free space falls apart.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Detail {
    /// The paper's metrics.
    pub metrics: Metrics,
    /// The depths of the false positives.
    pub fp_depths: FpDepths,
    /// The share of the free grid points in the largest connected free component (4-connected,
    /// [`CSpace::free_components`]; 1 for a scene without free space). Below 1 the free space
    /// is split, and a continuous map covering all of it must cross obstacles.
    pub largest_component_share: f64,
}

/// Free space whose largest component holds at least this share of the free grid points is
/// "in one piece" for [`Detail`]-based summaries; below it, "split".
pub const ONE_PIECE_SHARE: f64 = 0.98;

/// The paper's evaluation of a latent map on one scene, in detail.
pub fn evaluate_in_detail(map: &dyn LatentMap, mask: &Mask) -> Detail {
    let (checker, truth, thetas) = sample(map, mask);
    let sizes: Vec<usize> = truth.free_components().iter().map(Vec::len).collect();
    Detail {
        metrics: score(&truth, &checker, &thetas),
        fp_depths: FpDepths::of(&truth, &thetas),
        largest_component_share: crate::cspace::largest_share(&sizes),
    }
}

/// The median of the finite values of `v` (the mean of the middle two for an even count); NaN
/// when there are none.
///
/// # Example
/// ```
/// use latentplan_core::metrics::median;
/// assert_eq!(median(vec![3.0, f64::NAN, 1.0, 2.0, 10.0]), 2.5);
/// assert!(median(vec![]).is_nan());
/// ```
pub fn median(mut v: Vec<f64>) -> f64 {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Mean, standard deviation (population), minimum and maximum of a set of values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Arithmetic mean.
    pub mean: f64,
    /// Population standard deviation.
    pub std: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
}

impl Summary {
    /// Summarises `values`; all fields are NaN for an empty slice.
    pub fn of(values: &[f64]) -> Summary {
        if values.is_empty() {
            return Summary {
                mean: f64::NAN,
                std: f64::NAN,
                min: f64::NAN,
                max: f64::NAN,
            };
        }
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
        Summary {
            mean,
            std: var.sqrt(),
            min: values.iter().copied().fold(f64::INFINITY, f64::min),
            max: values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::latent::IdentityMap;

    /// A 3-point hand-made case on the real grid: two free points, one colliding.
    #[test]
    fn hand_computed_counts() {
        let mut m = Mask::EMPTY;
        // Cell (0, 7) is x ∈ [-0.125, 0], y ∈ [1.875, 2]: the arm at θ = (90, 5) ends at (-0.087, 1.996).
        m.set(0, 7, true);
        let checker = CollisionChecker::new(&m);
        let truth = CSpace::compute_with(&checker, JointGrid::EVALUATION);
        let colliding = Joints::new(90.0, 5.0);
        assert!(checker.collides(colliding));
        let free_a = Joints::new(0.0, 90.0);
        let generated = [
            free_a,
            Joints::new(0.2, 90.3),
            colliding,
            Joints::new(10.0, 20.0),
        ];
        let s = score(&truth, &checker, &generated);
        let free_total = truth.free_count();
        // Gen = {(0,90), (90,5), (10,20)}: TP 2, FP 1, FN = free − 2.
        assert_eq!((s.tp, s.fp, s.fn_), (2, 1, free_total - 2));
        assert!((s.precision - 2.0 / 3.0).abs() < 1e-12);
        assert!((s.iou - 2.0 / (free_total + 1) as f64).abs() < 1e-12);
        assert!((s.sample_precision - 0.75).abs() < 1e-12);
    }

    #[test]
    fn identity_on_the_empty_scene_is_perfect() {
        let s = evaluate(&IdentityMap, &Mask::EMPTY);
        assert_eq!((s.tp, s.fp, s.fn_), (26_426, 0, 0));
        assert_eq!(s.iou, 1.0);
        assert_eq!(s.precision, 1.0);
    }

    /// A 21 × 21 block of colliding grid points; generated points on its edge, 3° and 10° in.
    #[test]
    fn false_positive_depths_by_hand() {
        let grid = JointGrid::EVALUATION;
        let mut truth = CSpace {
            grid,
            collides: vec![false; grid.len()],
        };
        for i in 80..=100 {
            for j in 40..=60 {
                truth.collides[i * grid.n2 + j] = true;
            }
        }
        let at = |i: usize, j: usize| grid.point(i * grid.n2 + j);
        let generated = [at(80, 50), at(83, 50), at(90, 50), at(90, 50), at(10, 10)];
        // Depths: 1° (edge), 4° (three in), 11° (the centre, counted once), and a free point.
        let d = FpDepths::of(&truth, &generated);
        assert_eq!(d, FpDepths([1, 0, 1, 0, 1]));
        assert_eq!((d + d).0, [2, 0, 2, 0, 2]);
        assert_eq!(FpDepths::default().shares(), [0.0; 5]);
        assert!((d.shares()[4] - 1.0 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn summary_statistics() {
        let s = Summary::of(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!((s.mean, s.min, s.max), (2.5, 1.0, 4.0));
        assert!((s.std - 1.25f64.sqrt()).abs() < 1e-12);
        assert!(Summary::of(&[]).mean.is_nan());
    }
}
