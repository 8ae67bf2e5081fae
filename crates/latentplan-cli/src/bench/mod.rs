//! `latentplan bench`: `scalability` (the paper's Fig. 10), `success` (valid-path shares of
//! every planner on fold 0's test environments) and `adapt` (the shipped map against the map
//! adapted to each scene), a module each.
//!
//! `scalability` and `success` take their latent map from [`crate::plan_cmd::map_source`], the
//! one place where the generator is chosen, and print which map they used.

use std::path::PathBuf;
use std::time::Instant;

use latentplan_core::dataset;

use crate::UserError;
use crate::plan_cmd::map_source;

pub mod adapt;
pub mod chart;
mod naive;
pub mod scalability;
pub mod success;

/// `latentplan bench` on the command line.
#[derive(clap::Args, Debug, Clone)]
pub struct BenchCli {
    #[command(subcommand)]
    pub which: Bench,
    /// Generator weights for the latent planners (a `.bpk`; default: the shipped ones).
    #[arg(long, global = true)]
    pub weights: Option<PathBuf>,
}

/// The benchmarks.
#[derive(clap::Subcommand, Debug, Clone)]
pub enum Bench {
    /// Time of collision checks, the generator and end-to-end planning against obstacle count.
    Scalability {
        /// Obstacle counts.
        #[arg(long, value_delimiter = ',', default_value = "1,2,5,10,20,50,100,200",
              value_parser = obstacle_count)]
        counts: Vec<usize>,
        /// Random scenes per count (the medians are reported).
        #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u16).range(1..=1000))]
        scenes: u16,
        /// Timed repetitions per scene (the fastest counts, to keep other load out).
        #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u16).range(1..=100))]
        repeats: u16,
        /// Seed of the scenes and the start/goal pairs.
        #[arg(long, default_value_t = 2020)]
        seed: u64,
        /// Folder for scalability.csv, scalability.png and scalability-area.png.
        #[arg(long, default_value = ".")]
        out: PathBuf,
    },
    /// Valid-path shares with and without repair, path lengths and times, per planner; with
    /// `--scene`, the app's arena on that one scene (`latentplan_core::arena`).
    Success {
        /// Start/goal pairs, spread evenly over fold 0's 200 test environments (with
        /// `--scene`: queries on that scene, at most 10,000; the app's arena runs 100).
        #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u32).range(1..=100_000))]
        pairs: u32,
        /// One scene file instead of fold 0: the arena the app runs (every planner of its menu
        /// on the shipped map, and with `--refine` on the map adapted to the scene too).
        #[arg(long, value_name = "FILE")]
        scene: Option<PathBuf>,
        /// With `--scene`: adapt the map to the scene as the app does (`--refine`, `--map
        /// adapted`), or add the exact chart of its target piece (`--map chart`).
        #[command(flatten)]
        refine: crate::adapt::RefineArgs,
        /// Test environments of fold 0 to use (the first N).
        #[arg(long, default_value_t = 200)]
        envs: usize,
        /// Seed of the start/goal pairs.
        #[arg(long, default_value_t = 2020)]
        seed: u64,
        /// Folder for success.csv.
        #[arg(long, default_value = ".")]
        out: PathBuf,
    },
    /// The shipped map against the map adapted to each scene (wild scenes and fold 0's test
    /// scenes): precision, coverage, edge precision, latent A* without repair, time.
    Adapt(adapt::AdaptArgs),
    /// The shipped map against the exact chart of each scene's target piece (wild scenes and
    /// fold 0's test scenes): precision, coverage, edge precision, folded cells, latent A*
    /// without repair, build time.
    Chart(chart::ChartArgs),
}

impl BenchCli {
    /// Runs the benchmark.
    pub fn run(&self) -> Result<(), UserError> {
        let source = || map_source(self.weights.as_deref());
        match &self.which {
            Bench::Scalability {
                counts,
                scenes,
                repeats,
                seed,
                out,
            } => {
                let source = source()?;
                let rows = scalability::scalability(
                    &source,
                    counts,
                    (*scenes).into(),
                    (*repeats).into(),
                    *seed,
                );
                crate::emit(&scalability::scalability_table(&rows, source.name()))?;
                scalability::write_scalability(&rows, out)
            }
            Bench::Success {
                pairs,
                scene: Some(scene),
                refine,
                seed,
                out,
                ..
            } => {
                let g = crate::weights::load(self.weights.as_deref())?;
                let scene = crate::load_scene(scene)?;
                let arena = success::arena_on_scene(&g, &scene, *pairs as usize, *seed, refine)?;
                crate::emit(&success::arena_table(
                    &arena,
                    &crate::weights::name(self.weights.as_deref()),
                ))?;
                success::write_arena(&arena, out)
            }
            Bench::Success {
                pairs,
                envs,
                seed,
                out,
                refine,
                ..
            } => {
                if refine.map.is_some() || refine.steps().is_some() {
                    return Err(UserError(
                        "--map and --refine apply to `bench success --scene FILE`".into(),
                    ));
                }
                let source = source()?;
                let result = success::success(
                    &source,
                    *pairs as usize,
                    (*envs).clamp(1, dataset::TEST_PER_FOLD),
                    *seed,
                )?;
                crate::emit(&success::success_table(&result, source.name()))?;
                success::write_success(&result, out)
            }
            Bench::Adapt(args) => {
                let g = crate::weights::load(self.weights.as_deref())?;
                args.run(&g, &crate::weights::name(self.weights.as_deref()))
            }
            Bench::Chart(args) => {
                let g = crate::weights::load(self.weights.as_deref())?;
                args.run(&g, &crate::weights::name(self.weights.as_deref()))
            }
        }
    }
}

/// An obstacle count of `bench scalability`: 0 to the most a scene may hold.
fn obstacle_count(s: &str) -> Result<usize, String> {
    let n: usize = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not an obstacle count"))?;
    if n > latentplan_core::scene::MAX_OBSTACLES {
        return Err(format!(
            "{n} obstacles is more than a scene may hold ({})",
            latentplan_core::scene::MAX_OBSTACLES
        ));
    }
    Ok(n)
}

/// The scenes of `bench adapt` and `bench chart`: the first `wild` scenes of the wild family of
/// `seed` (named by their files, `NN-kind`), then the first `fold0` test scenes of fold 0 of
/// the data set of seed 2020, built in memory (`envK`).
pub fn wild_and_fold0(
    seed: u64,
    wild: usize,
    fold0: usize,
) -> Vec<(&'static str, String, latentplan_core::Scene)> {
    let mut scenes: Vec<(&'static str, String, latentplan_core::Scene)> =
        latentplan_core::wild::scenes(seed, wild)
            .into_iter()
            .enumerate()
            .map(|(i, s)| {
                let name = latentplan_core::wild::file_name(i).replace(".scene.json", "");
                ("wild", name, s)
            })
            .collect();
    if fold0 > 0 {
        let data = dataset::Dataset::generate(2020, |_, _| {});
        let fold = dataset::Dataset::fold(0).expect("fold 0 exists");
        for &e in fold.test.iter().take(fold0) {
            scenes.push(("fold0", format!("env{e}"), data.environments[e].scene()));
        }
    }
    scenes
}

/// Runs `f` on a rayon pool of one thread (the benches time one core, as the browser has).
pub fn on_one_thread<T: Send>(f: impl FnOnce() -> T + Send) -> Result<T, UserError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .map_err(|e| UserError(format!("thread pool: {e}")))?;
    Ok(pool.install(f))
}

/// Milliseconds since `t`.
fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// The fastest of `repeats` runs of `f` (ms) and its last result.
fn fastest<T>(repeats: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..repeats.max(1) {
        let t = Instant::now();
        let r = f();
        best = best.min(ms(t));
        out = Some(r);
    }
    (best, out.expect("at least one run"))
}

pub use latentplan_core::arena::connected_pair;

/// A table cell: `x` with `digits` decimals, or `–` where it is not a number.
fn cell(x: f64, digits: usize) -> String {
    if x.is_finite() {
        format!("{x:.digits$}")
    } else {
        "–".to_owned()
    }
}

#[cfg(test)]
mod tests {
    use latentplan_core::JointGrid;
    use latentplan_core::collision::CollisionChecker;
    use latentplan_core::cspace::CSpace;
    use latentplan_core::mask::{self, Mask};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    use super::*;

    #[test]
    fn connected_pairs_share_a_component() {
        // A full-height wall at x ∈ [1.0, 1.125] in the upper half cuts the sweep of link 2.
        let mut m = Mask::EMPTY;
        for row in 0..mask::ROWS {
            m.set(row, 16, true);
        }
        let cs = CSpace::compute(&m, JointGrid::new(5.0).expect("valid"));
        let labels = cs.path_components(&CollisionChecker::new(&m));
        assert!(labels.iter().filter(|l| **l != usize::MAX).count() > 0);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (a, b) = connected_pair(&cs, &labels, &mut rng).expect("free points exist");
        assert_eq!(
            labels[cs.grid.nearest_index(a)],
            labels[cs.grid.nearest_index(b)]
        );
    }
}
