//! The *wild* scene family: seeded scenes of the kinds people draw and the paper's training
//! distribution lacks (1–4 obstacles, none near the base). A map that holds only on the
//! training distribution fails here; [`crate::refine`] is judged on them.
//!
//! Scene `i` of seed `s` is of kind `i mod 5` ([`WildKind`]), drawn from its own seeded
//! generator, and always leaves some free space:
//! - **clutter**: 8–40 small circles and squares anywhere, some at the keep-out zone's edge;
//! - **walls**: 1–3 painted walls of cells and a handful of single painted cells;
//! - **near the base**: 3–8 obstacles within 0.15–0.5 of the base, where only a bent arm fits;
//! - **passage**: a long wall with a narrow gap (1–2 cells) that only part of the arm passes;
//! - **pieces**: obstacles on the elbow's circle, which cut the free space into many pieces.

use glam::DVec2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::collision::CollisionChecker;
use crate::cspace::{CSpace, JointGrid};
use crate::latent::IdentityMap;
use crate::mask::{self, COLS, ROWS};
use crate::metrics::map::{PlanningPairs, SceneTruth};
use crate::planner::PlanContext;
use crate::scene::{Scene, Shape};

/// The kinds of wild scenes, in the order scene indices cycle through them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WildKind {
    /// Many small obstacles.
    Clutter,
    /// Painted walls and single cells.
    Walls,
    /// Obstacles at the keep-out zone's edge.
    NearBase,
    /// A wall with a narrow gap.
    Passage,
    /// Obstacles on the elbow's circle: free space in many pieces.
    Pieces,
}

impl WildKind {
    /// All kinds, in cycle order.
    pub const ALL: [WildKind; 5] = [
        WildKind::Clutter,
        WildKind::Walls,
        WildKind::NearBase,
        WildKind::Passage,
        WildKind::Pieces,
    ];

    /// A short lowercase name (file names, tables).
    pub fn name(self) -> &'static str {
        match self {
            WildKind::Clutter => "clutter",
            WildKind::Walls => "walls",
            WildKind::NearBase => "near-base",
            WildKind::Passage => "passage",
            WildKind::Pieces => "pieces",
        }
    }

    /// The kind of scene `index`.
    pub fn of(index: usize) -> WildKind {
        WildKind::ALL[index % WildKind::ALL.len()]
    }
}

/// Scenes of the family whose free space is below this share of the 1° grid are redrawn.
pub const MIN_FREE_SHARE: f64 = 0.05;

/// Wild scene `index` of `seed`.
///
/// # Example
/// ```
/// use latentplan_core::wild;
/// let a = wild::scene(2020, 3);
/// assert_eq!(a, wild::scene(2020, 3));
/// assert_eq!(wild::WildKind::of(3), wild::WildKind::Passage);
/// assert!(!a.mask().is_empty());
/// ```
pub fn scene(seed: u64, index: usize) -> Scene {
    let mut rng =
        ChaCha8Rng::seed_from_u64(seed ^ (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    loop {
        let s = draw(WildKind::of(index), &mut rng);
        let cs = CSpace::compute_with(&CollisionChecker::new(&s.mask()), JointGrid::EVALUATION);
        if cs.free_count() as f64 >= MIN_FREE_SHARE * cs.collides.len() as f64 {
            return s;
        }
    }
}

/// The first `count` wild scenes of `seed`.
pub fn scenes(seed: u64, count: usize) -> Vec<Scene> {
    (0..count).map(|i| scene(seed, i)).collect()
}

/// `scene` with a start and a goal that need planning: of 12 seeded start/goal pairs that grid
/// A* connects in its largest free piece ([`PlanningPairs::draw`]), the one with the longest
/// grid A* path. `None` when the scene has no free space or no connected pair was found.
///
/// # Example
/// ```
/// use latentplan_core::wild;
/// let s = wild::with_query(wild::scene(2020, 2), 2020).expect("free space");
/// let (start, goal) = (s.start.expect("a start"), s.goal.expect("a goal"));
/// assert_ne!(start, goal);
/// ```
pub fn with_query(mut scene: Scene, seed: u64) -> Option<Scene> {
    let mask = scene.mask();
    let truth = SceneTruth::new(&mask, None);
    let ctx = PlanContext::new(&mask, &IdentityMap);
    let pairs = PlanningPairs::draw(&ctx, truth.piece.as_ref()?, 12, seed);
    let &(start, goal, _) = pairs.pairs.iter().max_by(|a, b| a.2.total_cmp(&b.2))?;
    scene.start = Some(start);
    scene.goal = Some(goal);
    Some(scene)
}

/// A file name for wild scene `index`: `NN-kind.scene.json`.
pub fn file_name(index: usize) -> String {
    format!("{index:02}-{}.scene.json", WildKind::of(index).name())
}

/// Obstacles must leave the base itself free (an arm whose first link always collides has no
/// free configuration at all).
const BASE_CLEARANCE: f64 = 0.15;

fn anywhere(rng: &mut ChaCha8Rng) -> DVec2 {
    DVec2::new(
        rng.random_range(mask::X_MIN..mask::X_MAX),
        rng.random_range(mask::Y_MIN..mask::Y_MAX),
    )
}

fn small(center: DVec2, size: f64, rng: &mut ChaCha8Rng) -> Shape {
    if rng.random_bool(0.5) {
        Shape::Circle {
            center,
            radius: size / 2.0,
        }
    } else {
        let half = DVec2::splat(size / 2.0);
        Shape::Rect {
            min: center - half,
            max: center + half,
        }
    }
}

fn clear_of_base(s: &Shape) -> bool {
    s.bounds().distance_to_point(DVec2::ZERO) >= BASE_CLEARANCE
}

/// A point at distance `r` from the base, at an angle the arm can reach (x ≥ -0.3).
fn around_base(r: f64, rng: &mut ChaCha8Rng) -> DVec2 {
    DVec2::from_angle(rng.random_range(-1.9..1.9)) * r
}

fn draw(kind: WildKind, rng: &mut ChaCha8Rng) -> Scene {
    let mut obstacles = Vec::new();
    let mut cells = Vec::new();
    let push = |s: Shape, obstacles: &mut Vec<Shape>| {
        if clear_of_base(&s) {
            obstacles.push(s);
        }
    };
    match kind {
        WildKind::Clutter => {
            for _ in 0..rng.random_range(8..=40) {
                let size = rng.random_range(0.1..0.3);
                let s = small(anywhere(rng), size, rng);
                push(s, &mut obstacles);
            }
        }
        WildKind::Walls => {
            for _ in 0..rng.random_range(1..=3) {
                let len = rng.random_range(4..=14);
                let horizontal = rng.random_bool(0.5);
                let (r0, c0) = (rng.random_range(0..ROWS), rng.random_range(0..COLS));
                for t in 0..len {
                    let (r, c) = if horizontal {
                        (r0, c0 + t)
                    } else {
                        (r0 + t, c0)
                    };
                    if r < ROWS && c < COLS {
                        cells.push((r, c));
                    }
                }
            }
            for _ in 0..rng.random_range(3..=10) {
                cells.push((rng.random_range(0..ROWS), rng.random_range(0..COLS)));
            }
        }
        WildKind::NearBase => {
            for _ in 0..rng.random_range(3..=8) {
                let size = rng.random_range(0.1..0.25);
                let r = rng.random_range(0.15..0.5) + size / 2.0;
                let s = small(around_base(r, rng), size, rng);
                push(s, &mut obstacles);
            }
            for _ in 0..rng.random_range(0..=4) {
                let s = small(anywhere(rng), rng.random_range(0.15..0.4), rng);
                push(s, &mut obstacles);
            }
        }
        WildKind::Passage => {
            // A horizontal or vertical wall across the reachable workspace, one gap in it.
            let gap = rng.random_range(1..=2);
            if rng.random_bool(0.5) {
                let row = rng.random_range(4..ROWS - 4);
                let at = rng.random_range(8..COLS - 3);
                for c in 4..COLS {
                    if !(at..at + gap).contains(&c) {
                        cells.push((row, c));
                    }
                }
            } else {
                let col = rng.random_range(12..COLS - 2);
                let at = rng.random_range(6..ROWS - 8);
                for r in 2..ROWS - 2 {
                    if !(at..at + gap).contains(&r) {
                        cells.push((r, col));
                    }
                }
            }
            for _ in 0..rng.random_range(0..=3) {
                let s = small(anywhere(rng), rng.random_range(0.15..0.35), rng);
                push(s, &mut obstacles);
            }
        }
        WildKind::Pieces => {
            for _ in 0..rng.random_range(4..=8) {
                let r = rng.random_range(0.9..1.5);
                let s = small(around_base(r, rng), rng.random_range(0.12..0.3), rng);
                push(s, &mut obstacles);
            }
        }
    }
    cells.sort_unstable();
    cells.dedup();
    // Painted cells must leave the base's cell corner free too.
    cells.retain(|&(r, c)| mask::cell_box(r, c).distance_to_point(DVec2::ZERO) >= BASE_CLEARANCE);
    Scene {
        obstacles,
        cells,
        ..Scene::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn queries_are_free_seeded_and_in_one_piece() {
        for i in [2, 16, 24] {
            let s = with_query(scene(2020, i), 2020).expect("free space");
            assert_eq!(
                Some(&s),
                with_query(scene(2020, i), 2020).as_ref(),
                "seeded"
            );
            let (a, b) = (s.start.expect("start"), s.goal.expect("goal"));
            let checker = CollisionChecker::new(&s.mask());
            assert!(!checker.collides(a) && !checker.collides(b), "scene {i}");
            let cs = CSpace::compute_with(&checker, JointGrid::EVALUATION);
            let piece = cs.target_piece(Some((a, b))).expect("free space");
            assert!(
                piece.holds_query,
                "scene {i}: start and goal in different pieces"
            );
        }
    }

    #[test]
    fn every_kind_leaves_free_space_and_most_break_the_training_rules() {
        let scenes = scenes(7, 10);
        let mut outside_training = 0;
        for (i, s) in scenes.iter().enumerate() {
            let m = s.mask();
            let cs = CSpace::compute(&m, JointGrid::EVALUATION);
            assert!(cs.free_count() as f64 >= MIN_FREE_SHARE * cs.collides.len() as f64);
            // Scene JSON round trip, to the last bit (serde_json's float_roundtrip).
            let back = Scene::from_json(&s.to_json()).expect("valid");
            assert_eq!(&back, s, "scene {i}");
            let many = s.obstacles.len() > crate::dataset::MAX_OBSTACLES || !s.cells.is_empty();
            if many || !crate::dataset::respects_keep_out(&m) {
                outside_training += 1;
            }
        }
        assert!(outside_training >= 8, "{outside_training} of 10");
        assert_eq!(file_name(4), "04-pieces.scene.json");
    }

    /// `examples/wild/` holds exactly `wild::scenes(2020, 30)`, as
    /// `latentplan dataset --family wild --seed 2020` writes them.
    #[test]
    fn the_example_files_are_the_wild_scenes_of_seed_2020() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/wild");
        let mut names: Vec<String> = std::fs::read_dir(&dir)
            .expect("examples/wild exists")
            .map(|e| {
                e.expect("a directory entry")
                    .file_name()
                    .to_string_lossy()
                    .into_owned()
            })
            .collect();
        names.sort();
        let expected: Vec<String> = (0..30).map(file_name).collect();
        assert_eq!(names, expected);
        for (i, s) in scenes(2020, 30).iter().enumerate() {
            let text = std::fs::read_to_string(dir.join(file_name(i))).expect("readable");
            assert_eq!(Scene::from_json(&text).as_ref(), Ok(s), "{}", file_name(i));
            assert_eq!(
                text,
                s.to_json() + "\n",
                "{} as the CLI writes it",
                file_name(i)
            );
        }
    }
}
