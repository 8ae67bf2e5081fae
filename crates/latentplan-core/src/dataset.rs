//! The paper's data sets: 1,000 random environments plus the empty one, labelled on the 5°
//! training grid, split into 5 folds of 800 training / 200 test environments.
//!
//! # Random environments
//! Each random environment holds 1 to [`MAX_OBSTACLES`] obstacles, each a circle (radius
//! 0.075–0.35, so at least 0.15 × 0.15) or an axis-aligned rectangle (sides 0.15–0.7), with its
//! centre uniform over the workspace. An obstacle is redrawn when it occupies no cell of the
//! workspace or when one of its cells enters the keep-out zone.
//!
//! # The keep-out zone (the paper's "red area")
//! The open disk of radius [`KEEP_OUT_RADIUS`] = 0.5 around the base: no occupied cell may come
//! closer than 0.5 to the base. This keeps the first half of link 1 always free, so that no
//! single obstacle can pin the arm at its base.
//!
//! # File format (`dataset.lpds`, little-endian, format version 1)
//! `"LPDS"`, `u32` version, `u64` seed, `u32` environment count, `u16 n1`, `u16 n2` (the label
//! grid, 37 × 30), then per environment: `u16` obstacle count; per obstacle a `u8` kind
//! (0 circle, 1 rect) and four `f64` (cx, cy, r, 0 or min x, min y, max x, max y); the mask as
//! 32 `u32` rows (bit c = column c); the labels as `ceil(n1·n2 / 8)` bytes, bit k = grid point
//! k collides. Environment 0 is the empty one. The same seed gives the same bytes.

use glam::DVec2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::cspace::{CSpace, JointGrid};
use crate::mask::{self, Mask, ROWS};
use crate::scene::{Scene, Shape};

/// Number of random environments.
pub const RANDOM_ENVIRONMENTS: usize = 1_000;
/// Number of cross-validation folds.
pub const FOLDS: usize = 5;
/// Test environments per fold.
pub const TEST_PER_FOLD: usize = RANDOM_ENVIRONMENTS / FOLDS;
/// Most obstacles in one random environment.
pub const MAX_OBSTACLES: usize = 4;
/// Radius of the keep-out disk around the base.
pub const KEEP_OUT_RADIUS: f64 = 0.5;
/// Smallest obstacle extent along each axis.
pub const MIN_SIZE: f64 = 0.15;
/// File magic.
pub const MAGIC: &[u8; 4] = b"LPDS";
/// File format version.
pub const FORMAT_VERSION: u32 = 1;

/// One labelled environment.
#[derive(Debug, Clone, PartialEq)]
pub struct Environment {
    /// The obstacle shapes.
    pub obstacles: Vec<Shape>,
    /// Their mask.
    pub mask: Mask,
    /// Collision labels on the 5° training grid.
    pub labels: CSpace,
}

impl Environment {
    /// An environment from its obstacles, labelled on the training grid.
    pub fn new(obstacles: Vec<Shape>) -> Self {
        let scene = Scene {
            obstacles,
            ..Scene::default()
        };
        let mask = scene.mask();
        let labels = CSpace::compute(&mask, JointGrid::TRAINING);
        Environment {
            obstacles: scene.obstacles,
            mask,
            labels,
        }
    }

    /// The environment mirrored about the x axis (y → −y), labelled afresh. The workspace and
    /// the obstacle distribution are symmetric about y = 0 (the mask's rows flip, row r to
    /// 31 − r), so the mirror is another environment of the same distribution; the joint
    /// limits are not symmetric (θ2 ≥ 5°), so its C-space is not the original's mirrored and
    /// its labels are computed exactly.
    pub fn mirrored(&self) -> Environment {
        let flip = |p: DVec2| DVec2::new(p.x, -p.y);
        let obstacles = self
            .obstacles
            .iter()
            .map(|s| match *s {
                Shape::Circle { center, radius } => Shape::Circle {
                    center: flip(center),
                    radius,
                },
                Shape::Rect { min, max } => Shape::Rect {
                    min: DVec2::new(min.x, -max.y),
                    max: DVec2::new(max.x, -min.y),
                },
            })
            .collect();
        Environment::new(obstacles)
    }

    /// The environment with every obstacle moved by `delta`, labelled afresh; `None` when an
    /// obstacle would leave the workspace (occupy no cell) or enter the keep-out zone, the
    /// two rules every random obstacle obeys. Obstacle centres are uniform over the
    /// workspace, so a small shift gives another layout of nearly the same distribution (near
    /// the workspace's edges a shifted centre may lie just outside it, which the data set's
    /// generator never draws; the obstacle then keeps only the cells that remain inside).
    pub fn shifted(&self, delta: DVec2) -> Option<Environment> {
        let obstacles: Vec<Shape> = self.obstacles.iter().map(|s| s.translated(delta)).collect();
        obstacles
            .iter()
            .all(obeys_the_rules)
            .then(|| Environment::new(obstacles))
    }

    /// The environment as a scene (no start or goal).
    pub fn scene(&self) -> Scene {
        Scene {
            obstacles: self.obstacles.clone(),
            ..Scene::default()
        }
    }
}

/// Whether a mask stays out of the keep-out zone.
pub fn respects_keep_out(m: &Mask) -> bool {
    m.occupied()
        .all(|(r, c)| mask::cell_box(r, c).distance_to_point(DVec2::ZERO) >= KEEP_OUT_RADIUS)
}

/// Whether an obstacle obeys the data set's rules: it occupies a cell of the workspace and none
/// of the keep-out zone.
fn obeys_the_rules(shape: &Shape) -> bool {
    let m = Mask::of_shape(shape);
    !m.is_empty() && respects_keep_out(&m)
}

/// Draws one obstacle from the paper's distribution (outside the keep-out zone).
pub fn random_obstacle(rng: &mut impl Rng) -> Shape {
    loop {
        let center = DVec2::new(
            rng.random_range(mask::X_MIN..mask::X_MAX),
            rng.random_range(mask::Y_MIN..mask::Y_MAX),
        );
        let shape = if rng.random_bool(0.5) {
            Shape::Circle {
                center,
                radius: rng.random_range(MIN_SIZE / 2.0..0.35),
            }
        } else {
            let half = DVec2::new(
                rng.random_range(MIN_SIZE..0.7),
                rng.random_range(MIN_SIZE..0.7),
            ) / 2.0;
            Shape::Rect {
                min: center - half,
                max: center + half,
            }
        };
        if obeys_the_rules(&shape) {
            return shape;
        }
    }
}

/// Draws the obstacles of one random environment.
pub fn random_obstacles(rng: &mut impl Rng) -> Vec<Shape> {
    let n = rng.random_range(1..=MAX_OBSTACLES);
    (0..n).map(|_| random_obstacle(rng)).collect()
}

/// A random scene from the paper's distribution, for a given seed.
pub fn random_scene(seed: u64) -> Scene {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    Scene {
        obstacles: random_obstacles(&mut rng),
        ..Scene::default()
    }
}

/// Which environments a fold trains and tests on.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Fold {
    /// Environment indices for training: the empty one and 800 random ones.
    pub train: Vec<usize>,
    /// Environment indices for testing: 200 random ones.
    pub test: Vec<usize>,
}

impl Fold {
    /// The largest environment index the fold uses: a data set needs more environments than it.
    pub fn last_index(&self) -> usize {
        self.train
            .iter()
            .chain(&self.test)
            .copied()
            .max()
            .unwrap_or(0)
    }
}

/// The data set: environment 0 is empty, 1..=1000 are random.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// The seed it was generated from.
    pub seed: u64,
    /// The environments.
    pub environments: Vec<Environment>,
}

/// Why a data-set file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    /// The file could not be read or written.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// The bytes are not a data set of this format.
    #[error("not a latentplan data set: {0}")]
    Format(String),
}

impl Dataset {
    /// Generates the data set for `seed`, calling `progress(done, total)` after each environment.
    pub fn generate(seed: u64, mut progress: impl FnMut(usize, usize)) -> Dataset {
        let total = RANDOM_ENVIRONMENTS + 1;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut environments = Vec::with_capacity(total);
        environments.push(Environment::new(Vec::new()));
        progress(1, total);
        for i in 0..RANDOM_ENVIRONMENTS {
            environments.push(Environment::new(random_obstacles(&mut rng)));
            progress(i + 2, total);
        }
        Dataset { seed, environments }
    }

    /// Fold `k` (0-based) of the 5-fold split: the test set is random environments
    /// `200k + 1 ..= 200k + 200`; the rest and the empty environment train.
    pub fn fold(k: usize) -> Option<Fold> {
        if k >= FOLDS {
            return None;
        }
        let test: Vec<usize> = (1 + k * TEST_PER_FOLD..1 + (k + 1) * TEST_PER_FOLD).collect();
        let train = (0..=RANDOM_ENVIRONMENTS)
            .filter(|i| !test.contains(i))
            .collect();
        Some(Fold { train, test })
    }

    /// The binary encoding described in the module docs.
    pub fn to_bytes(&self) -> Vec<u8> {
        let grid = JointGrid::TRAINING;
        let mut out = Vec::with_capacity(self.environments.len() * 400 + 32);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&self.seed.to_le_bytes());
        out.extend_from_slice(&(self.environments.len() as u32).to_le_bytes());
        out.extend_from_slice(&(grid.n1 as u16).to_le_bytes());
        out.extend_from_slice(&(grid.n2 as u16).to_le_bytes());
        for env in &self.environments {
            out.extend_from_slice(&(env.obstacles.len() as u16).to_le_bytes());
            for s in &env.obstacles {
                let (kind, v) = match *s {
                    Shape::Circle { center, radius } => (0u8, [center.x, center.y, radius, 0.0]),
                    Shape::Rect { min, max } => (1u8, [min.x, min.y, max.x, max.y]),
                };
                out.push(kind);
                for x in v {
                    out.extend_from_slice(&x.to_le_bytes());
                }
            }
            for r in env.mask.rows() {
                out.extend_from_slice(&r.to_le_bytes());
            }
            let mut bits = vec![0u8; env.labels.collides.len().div_ceil(8)];
            for (k, c) in env.labels.collides.iter().enumerate() {
                if *c {
                    bits[k / 8] |= 1 << (k % 8);
                }
            }
            out.extend_from_slice(&bits);
        }
        out
    }

    /// Decodes [`Dataset::to_bytes`], checking every field.
    pub fn from_bytes(bytes: &[u8]) -> Result<Dataset, DatasetError> {
        let mut r = Reader { bytes, pos: 0 };
        if r.take(4)? != MAGIC {
            return Err(DatasetError::Format("bad magic (expected \"LPDS\")".into()));
        }
        let version = r.u32()?;
        if version != FORMAT_VERSION {
            return Err(DatasetError::Format(format!(
                "format version {version}, expected {FORMAT_VERSION}"
            )));
        }
        let seed = r.u64()?;
        let n = r.u32()? as usize;
        let (n1, n2) = (r.u16()? as usize, r.u16()? as usize);
        let grid = JointGrid::TRAINING;
        if (n1, n2) != (grid.n1, grid.n2) {
            return Err(DatasetError::Format(format!(
                "label grid {n1}×{n2}, expected {}×{}",
                grid.n1, grid.n2
            )));
        }
        if n > bytes.len() {
            return Err(DatasetError::Format(format!(
                "claims {n} environments in {} bytes",
                bytes.len()
            )));
        }
        let mut environments = Vec::with_capacity(n);
        for e in 0..n {
            let count = r.u16()? as usize;
            let mut obstacles = Vec::with_capacity(count);
            for _ in 0..count {
                let kind = r.take(1)?[0];
                let v = [r.f64()?, r.f64()?, r.f64()?, r.f64()?];
                obstacles.push(match kind {
                    0 => Shape::Circle {
                        center: DVec2::new(v[0], v[1]),
                        radius: v[2],
                    },
                    1 => Shape::Rect {
                        min: DVec2::new(v[0], v[1]),
                        max: DVec2::new(v[2], v[3]),
                    },
                    k => {
                        return Err(DatasetError::Format(format!(
                            "environment {e}: unknown obstacle kind {k}"
                        )));
                    }
                });
            }
            let mut rows = [0u32; ROWS];
            for row in &mut rows {
                *row = r.u32()?;
            }
            let bits = r.take(grid.len().div_ceil(8))?;
            let collides = (0..grid.len())
                .map(|k| bits[k / 8] >> (k % 8) & 1 == 1)
                .collect();
            environments.push(Environment {
                obstacles,
                mask: Mask::from_rows(rows),
                labels: CSpace { grid, collides },
            });
        }
        if r.pos != bytes.len() {
            return Err(DatasetError::Format(format!(
                "{} trailing bytes",
                bytes.len() - r.pos
            )));
        }
        Ok(Dataset { seed, environments })
    }

    /// Reads a data set file.
    pub fn read(path: &std::path::Path) -> Result<Dataset, DatasetError> {
        Dataset::from_bytes(&std::fs::read(path)?)
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], DatasetError> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.bytes.len());
        let end =
            end.ok_or_else(|| DatasetError::Format(format!("truncated at byte {}", self.pos)))?;
        let s = &self.bytes[self.pos..end];
        self.pos = end;
        Ok(s)
    }
    fn array<const N: usize>(&mut self) -> Result<[u8; N], DatasetError> {
        Ok(self
            .take(N)?
            .try_into()
            .expect("take should return exactly N bytes"))
    }
    fn u16(&mut self) -> Result<u16, DatasetError> {
        Ok(u16::from_le_bytes(self.array()?))
    }
    fn u32(&mut self) -> Result<u32, DatasetError> {
        Ok(u32::from_le_bytes(self.array()?))
    }
    fn u64(&mut self) -> Result<u64, DatasetError> {
        Ok(u64::from_le_bytes(self.array()?))
    }
    fn f64(&mut self) -> Result<f64, DatasetError> {
        Ok(f64::from_le_bytes(self.array()?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A shift by whole cells moves the mask by as many rows and columns; shifts that break
    /// the data set's rules are refused.
    #[test]
    fn shifting_moves_the_mask_and_keeps_the_rules() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut kept = 0;
        for _ in 0..40 {
            let e = Environment::new(random_obstacles(&mut rng));
            // A shift by whole cells moves every occupied cell by as many rows and columns.
            if let Some(m) = e.shifted(DVec2::new(2.0 * mask::CELL, -mask::CELL)) {
                kept += 1;
                assert!(respects_keep_out(&m.mask));
                assert_eq!(m.labels, CSpace::compute(&m.mask, JointGrid::TRAINING));
                // (Row 0 and columns 0 and 1 may gain cells from parts of the obstacles that
                // reached outside the workspace before the shift.)
                for r in 1..mask::ROWS {
                    for c in 2..mask::COLS {
                        assert_eq!(m.mask.get(r, c), e.mask.get(r - 1, c - 2), "{r} {c}");
                    }
                }
            }
        }
        assert!(kept > 20, "most small shifts should be valid, kept {kept}");
        // A shift that drags an obstacle into the base's keep-out zone is refused.
        let e = Environment::new(vec![Shape::Circle {
            center: DVec2::new(1.0, 0.0),
            radius: 0.2,
        }]);
        assert!(e.shifted(DVec2::new(-0.5, 0.0)).is_none());
        assert!(e.shifted(DVec2::new(5.0, 0.0)).is_none());
        assert_eq!(e.shifted(DVec2::ZERO).map(|m| m.mask), Some(e.mask));
    }

    /// Mirroring flips the mask's rows, keeps the keep-out zone, and undoes itself.
    #[test]
    fn mirroring_flips_the_rows() {
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        for _ in 0..50 {
            let e = Environment::new(random_obstacles(&mut rng));
            let m = e.mirrored();
            for r in 0..mask::ROWS {
                for c in 0..mask::COLS {
                    assert_eq!(m.mask.get(r, c), e.mask.get(mask::ROWS - 1 - r, c));
                }
            }
            assert!(respects_keep_out(&m.mask));
            assert_eq!(m.mirrored(), e);
            // Labelled afresh, not flipped: the joint limits are not symmetric.
            assert_eq!(m.labels, CSpace::compute(&m.mask, JointGrid::TRAINING));
        }
    }

    #[test]
    fn same_seed_same_bytes_and_round_trip() {
        let a = Dataset::generate(7, |_, _| {});
        let b = Dataset::generate(7, |_, _| {});
        let (ba, bb) = (a.to_bytes(), b.to_bytes());
        assert_eq!(ba, bb);
        assert_ne!(ba, Dataset::generate(8, |_, _| {}).to_bytes());
        assert_eq!(Dataset::from_bytes(&ba).expect("should decode"), a);
        assert_eq!(a.environments.len(), 1_001);
        assert!(a.environments[0].mask.is_empty());
    }

    #[test]
    fn random_environments_follow_the_protocol() {
        let d = Dataset::generate(1, |_, _| {});
        for env in &d.environments[1..] {
            assert!((1..=MAX_OBSTACLES).contains(&env.obstacles.len()));
            assert!(respects_keep_out(&env.mask));
            for s in &env.obstacles {
                let b = s.bounds();
                assert!(b.max.x - b.min.x >= MIN_SIZE && b.max.y - b.min.y >= MIN_SIZE);
            }
            assert_eq!(env.labels.collides.len(), 1_110);
            assert_eq!(env.labels, CSpace::compute(&env.mask, JointGrid::TRAINING));
        }
    }

    #[test]
    fn folds_partition_the_random_environments() {
        let mut tested = vec![0; RANDOM_ENVIRONMENTS + 1];
        for k in 0..FOLDS {
            let f = Dataset::fold(k).expect("fold exists");
            assert_eq!(f.test.len(), 200);
            assert_eq!(f.train.len(), 801);
            assert!(f.train.contains(&0));
            assert!(f.test.iter().all(|t| !f.train.contains(t)));
            // Fold 4 tests the last environment, the others train on it.
            assert_eq!(f.last_index(), RANDOM_ENVIRONMENTS);
            for t in f.test {
                tested[t] += 1;
            }
        }
        assert_eq!(tested[0], 0);
        assert!(tested[1..].iter().all(|&c| c == 1));
        assert!(Dataset::fold(5).is_none());
    }

    #[test]
    fn corrupt_files_are_errors() {
        let bytes = Dataset::generate(3, |_, _| {}).to_bytes();
        assert!(Dataset::from_bytes(&bytes[..bytes.len() - 1]).is_err());
        assert!(Dataset::from_bytes(b"LPDX").is_err());
        assert!(Dataset::from_bytes(&[]).is_err());
        let mut extra = bytes.clone();
        extra.push(0);
        assert!(Dataset::from_bytes(&extra).is_err());
    }
}
