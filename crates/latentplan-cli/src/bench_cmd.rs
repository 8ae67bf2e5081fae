//! `latentplan bench scalability` (the paper's Fig. 10) and `latentplan bench success`
//! (valid-path shares of every planner on fold 0's test environments).
//!
//! Both take their latent map from [`crate::plan_cmd::map_source`], the one place where the
//! generator is chosen, and print which map they used.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use glam::DVec2;
use indicatif::{ProgressBar, ProgressStyle};
use latentplan_core::JointGrid;
use latentplan_core::collision::{self, CollisionChecker};
use latentplan_core::cspace::CSpace;
use latentplan_core::dataset::{self, Dataset};
use latentplan_core::kinematics::{self, Joints};
use latentplan_core::mask::{self, Aabb, Mask};
use latentplan_core::metrics::median;
use latentplan_core::model::MapSource;
use latentplan_core::planner::{self, LatentGrid, PlanContext, Planner, PlannerId, Repair, Repaired};
use latentplan_core::scene::{Scene, Shape};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::plan_cmd::map_source;
use crate::{UserError, plot};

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
    /// Valid-path shares with and without repair, path lengths and times, per planner.
    Success {
        /// Start/goal pairs, spread evenly over fold 0's 200 test environments.
        #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u32).range(1..=100_000))]
        pairs: u32,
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
    Adapt(crate::bench_adapt::AdaptArgs),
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
                let rows = scalability(&source, counts, (*scenes).into(), (*repeats).into(), *seed);
                crate::emit(&scalability_table(&rows, source.name()))?;
                write_scalability(&rows, out)
            }
            Bench::Success {
                pairs,
                envs,
                seed,
                out,
            } => {
                let source = source()?;
                let result = success(
                    &source,
                    *pairs as usize,
                    (*envs).clamp(1, dataset::TEST_PER_FOLD),
                    *seed,
                )?;
                crate::emit(&success_table(&result, source.name()))?;
                let path = out.join("success.csv");
                std::fs::create_dir_all(out)
                    .map_err(|e| UserError(format!("{}: {e}", out.display())))?;
                std::fs::write(&path, success_csv(&result))
                    .map_err(|e| UserError(format!("{}: {e}", path.display())))?;
                eprintln!("wrote {}", path.display());
                Ok(())
            }
            Bench::Adapt(args) => {
                let g = crate::weights::load(self.weights.as_deref())?;
                args.run(&g, &crate::weights::name(self.weights.as_deref()))
            }
        }
    }
}

pub(crate) fn progress(len: usize, what: &str) -> ProgressBar {
    let bar = ProgressBar::new(len as u64);
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} ({elapsed})")
            .expect("the progress template should be valid")
            .progress_chars("=> "),
    );
    bar.set_message(what.to_owned());
    bar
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

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// Connected components of the free points of a C-space grid, 4-connected through grid moves
/// that `checker` finds free along the whole segment (so two points with one label are joined
/// by a valid path); `usize::MAX` for colliding points.
pub fn components(cs: &CSpace, checker: &CollisionChecker) -> Vec<usize> {
    let (n1, n2) = (cs.grid.n1, cs.grid.n2);
    let mut label = vec![usize::MAX; cs.grid.len()];
    let mut next = 0;
    let mut stack = Vec::new();
    for k0 in 0..label.len() {
        if cs.collides[k0] || label[k0] != usize::MAX {
            continue;
        }
        label[k0] = next;
        stack.push(k0);
        while let Some(k) = stack.pop() {
            let (i, j) = (k / n2, k % n2);
            let p = cs.grid.point(k);
            let mut visit = |m: usize| {
                if !cs.collides[m]
                    && label[m] == usize::MAX
                    && checker
                        .first_collision_on_segment(p, cs.grid.point(m))
                        .is_none()
                {
                    label[m] = next;
                    stack.push(m);
                }
            };
            if i > 0 {
                visit(k - n2);
            }
            if i + 1 < n1 {
                visit(k + n2);
            }
            if j > 0 {
                visit(k - 1);
            }
            if j + 1 < n2 {
                visit(k + 1);
            }
        }
        next += 1;
    }
    label
}

/// A random pair of distinct free 1° grid points in one connected component, if the scene has
/// one within a few hundred tries.
pub fn connected_pair(
    cs: &CSpace,
    labels: &[usize],
    rng: &mut impl Rng,
) -> Option<(Joints, Joints)> {
    let free: Vec<usize> = (0..labels.len())
        .filter(|&k| labels[k] != usize::MAX)
        .collect();
    if free.len() < 2 {
        return None;
    }
    for _ in 0..500 {
        let a = free[rng.random_range(0..free.len())];
        let b = free[rng.random_range(0..free.len())];
        if a != b && labels[a] == labels[b] {
            return Some((cs.grid.point(a), cs.grid.point(b)));
        }
    }
    None
}

/// Of 20 connected pairs, the one farthest apart in joint space (so that planning has work).
fn far_pair(cs: &CSpace, labels: &[usize], rng: &mut impl Rng) -> Option<(Joints, Joints)> {
    (0..20)
        .filter_map(|_| connected_pair(cs, labels, rng))
        .max_by(|p, q| (p.1 - p.0).length().total_cmp(&(q.1 - q.0).length()))
}

// ---------------------------------------------------------------------------------------------
// Scalability

/// One obstacle of the paper's smallest size (a disk of diameter 0.15 or a 0.15 square),
/// outside the keep-out zone, so that up to 200 of them still leave free configurations.
fn small_obstacle(rng: &mut impl Rng) -> Shape {
    loop {
        let center = DVec2::new(
            rng.random_range(mask::X_MIN..mask::X_MAX),
            rng.random_range(mask::Y_MIN..mask::Y_MAX),
        );
        let half = dataset::MIN_SIZE / 2.0;
        let shape = if rng.random_bool(0.5) {
            Shape::Circle {
                center,
                radius: half,
            }
        } else {
            Shape::Rect {
                min: center - DVec2::splat(half),
                max: center + DVec2::splat(half),
            }
        };
        let m = Mask::of_shape(&shape);
        if !m.is_empty() && dataset::respects_keep_out(&m) {
            return shape;
        }
    }
}

/// The naive check a planner without our bit mask would run: each link against each
/// obstacle's own cells (cost grows with the obstacle count, like the paper's).
struct PerObstacle {
    boxes: Vec<Vec<Aabb>>,
}

impl PerObstacle {
    fn new(obstacles: &[Shape]) -> Self {
        let boxes = obstacles
            .iter()
            .map(|s| {
                Mask::of_shape(s)
                    .occupied()
                    .map(|(r, c)| mask::cell_box(r, c))
                    .collect()
            })
            .collect();
        PerObstacle { boxes }
    }

    fn distance(&self, q: Joints) -> f64 {
        let pose = kinematics::forward(q);
        let d = |b: &Aabb| {
            pose.links()
                .iter()
                .map(|&(p, r)| collision::segment_box_distance(p, r, b))
                .fold(f64::INFINITY, f64::min)
        };
        self.boxes
            .iter()
            .flatten()
            .map(d)
            .fold(f64::INFINITY, f64::min)
    }

    fn collides(&self, q: Joints) -> bool {
        let pose = kinematics::forward(q);
        self.boxes.iter().any(|obstacle| {
            obstacle.iter().any(|b| {
                pose.links()
                    .iter()
                    .any(|&(p, r)| collision::segment_meets_box(p, r, b))
            })
        })
    }
}

/// One obstacle count's medians.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalabilityRow {
    /// Obstacles per scene.
    pub obstacles: usize,
    /// Median share of the 768 cells occupied.
    pub covered: f64,
    /// 16,384 checks with the bit-mask checker (ms).
    pub checks_mask_ms: f64,
    /// 16,384 checks obstacle by obstacle (ms).
    pub checks_per_obstacle_ms: f64,
    /// Conditioning the generator on the scene and mapping 16,384 latents (ms).
    pub generator_ms: f64,
    /// End-to-end latent A* (generator grid, inversion, search, validation; no repair) (ms).
    pub latent_astar_ms: f64,
    /// Share of latent A* paths that were valid.
    pub latent_astar_valid: f64,
    /// End-to-end grid A* (1° C-space, search, edge checks, validation) (ms).
    pub grid_astar_ms: f64,
    /// End-to-end RRT-Connect (ms).
    pub rrt_connect_ms: f64,
    /// Scenes with a connected start/goal pair (the planning medians are over these).
    pub planned: usize,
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

/// End to end: conditioning the map on the scene, a fresh context, planning and validation.
fn time_plan(
    source: &MapSource,
    mask: &Mask,
    p: &dyn Planner,
    a: Joints,
    b: Joints,
    repeats: usize,
) -> (f64, bool) {
    fastest(repeats, || {
        let map = source.for_scene(mask);
        let ctx = PlanContext::new(mask, map.as_ref());
        planner::plan(p, &ctx, a, b, &Repair::none())
            .map(|p| p.is_valid())
            .unwrap_or(false)
    })
}

/// Runs the scalability benchmark.
pub fn scalability(
    source: &MapSource,
    counts: &[usize],
    scenes: usize,
    repeats: usize,
    seed: u64,
) -> Vec<ScalabilityRow> {
    let bar = progress(counts.len() * scenes, "scalability");
    let configs: Vec<Joints> = LatentGrid::latents(LatentGrid::PAPER_SIZE)
        .into_iter()
        .map(kinematics::denormalize)
        .collect();
    let latents = LatentGrid::latents(LatentGrid::PAPER_SIZE);
    let astar = PlannerId::LatentAStar(planner::Criterion::Joint).build(0);
    let grid = PlannerId::GridAStar.build(0);
    let rrt = PlannerId::RrtConnect.build(seed);
    let mut rows = Vec::new();
    for &n in counts {
        let mut rng =
            ChaCha8Rng::seed_from_u64(seed ^ (n as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        let mut cols: [Vec<f64>; 7] = Default::default();
        let mut valid = Vec::new();
        for _ in 0..scenes {
            let obstacles: Vec<Shape> = (0..n).map(|_| small_obstacle(&mut rng)).collect();
            let scene = Scene {
                obstacles,
                ..Scene::default()
            };
            let mask = scene.mask();
            cols[0].push(mask.count() as f64 / (mask::ROWS * mask::COLS) as f64);

            let checker = CollisionChecker::new(&mask);
            let (t, hits) = fastest(repeats, || {
                configs.iter().filter(|q| checker.collides(**q)).count()
            });
            cols[1].push(t);
            let naive = PerObstacle::new(&scene.obstacles);
            let (t, naive_hits) = fastest(repeats, || {
                configs.iter().filter(|q| naive.collides(**q)).count()
            });
            cols[2].push(t);
            if hits != naive_hits {
                // Only ties may differ: links within CONTACT_TOLERANCE of merely touching a cell.
                for q in &configs {
                    if checker.collides(*q) != naive.collides(*q) {
                        assert!(
                            naive.distance(*q) < collision::CONTACT_TOLERANCE,
                            "the two checks disagree at {q}"
                        );
                    }
                }
            }
            let (t, out) = fastest(repeats, || source.for_scene(&mask).map(&latents));
            cols[3].push(t);
            assert_eq!(out.len(), latents.len());

            let cs = CSpace::compute_with(&checker, JointGrid::EVALUATION);
            if let Some((a, b)) = far_pair(&cs, &components(&cs, &checker), &mut rng) {
                let (t, ok) = time_plan(source, &mask, astar.as_ref(), a, b, repeats);
                cols[4].push(t);
                valid.push(f64::from(u8::from(ok)));
                cols[5].push(time_plan(source, &mask, grid.as_ref(), a, b, repeats).0);
                cols[6].push(time_plan(source, &mask, rrt.as_ref(), a, b, repeats).0);
            }
            bar.inc(1);
        }
        let planned = valid.len();
        let [
            covered,
            checks,
            per_obstacle,
            generator,
            latent,
            grid_t,
            rrt_t,
        ] = cols.map(median);
        rows.push(ScalabilityRow {
            obstacles: n,
            covered,
            checks_mask_ms: checks,
            checks_per_obstacle_ms: per_obstacle,
            generator_ms: generator,
            latent_astar_ms: latent,
            latent_astar_valid: if planned == 0 {
                f64::NAN
            } else {
                valid.iter().sum::<f64>() / planned as f64
            },
            grid_astar_ms: grid_t,
            rrt_connect_ms: rrt_t,
            planned,
        });
    }
    bar.finish_and_clear();
    rows
}

fn cell(x: f64, digits: usize) -> String {
    if x.is_finite() {
        format!("{x:.digits$}")
    } else {
        "–".to_owned()
    }
}

/// The scalability table as printed.
pub fn scalability_table(rows: &[ScalabilityRow], generator: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "latent map: {generator}; fastest of the repeats, median over scenes; times in ms; 16,384 configurations / latents"
    );
    let _ = writeln!(
        s,
        "{:>9} {:>8} {:>12} {:>14} {:>10} {:>10} {:>7} {:>10} {:>11} {:>7}",
        "obstacles",
        "covered",
        "checks(mask)",
        "checks(per-ob)",
        "generator",
        "latent-A*",
        "valid",
        "grid-A*",
        "rrt-connect",
        "pairs"
    );
    for r in rows {
        let _ = writeln!(
            s,
            "{:>9} {:>7}% {:>12} {:>14} {:>10} {:>10} {:>7} {:>10} {:>11} {:>7}",
            r.obstacles,
            cell(100.0 * r.covered, 1),
            cell(r.checks_mask_ms, 2),
            cell(r.checks_per_obstacle_ms, 2),
            cell(r.generator_ms, 2),
            cell(r.latent_astar_ms, 1),
            cell(r.latent_astar_valid, 2),
            cell(r.grid_astar_ms, 1),
            cell(r.rrt_connect_ms, 1),
            r.planned,
        );
    }
    s
}

fn write_scalability(rows: &[ScalabilityRow], out: &Path) -> Result<(), UserError> {
    std::fs::create_dir_all(out).map_err(|e| UserError(format!("{}: {e}", out.display())))?;
    let mut csv = String::from(
        "obstacles,covered,checks_mask_ms,checks_per_obstacle_ms,generator_ms,latent_astar_ms,latent_astar_valid,grid_astar_ms,rrt_connect_ms,pairs\n",
    );
    for r in rows {
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{},{}",
            r.obstacles,
            r.covered,
            r.checks_mask_ms,
            r.checks_per_obstacle_ms,
            r.generator_ms,
            r.latent_astar_ms,
            r.latent_astar_valid,
            r.grid_astar_ms,
            r.rrt_connect_ms,
            r.planned
        );
    }
    let path = out.join("scalability.csv");
    std::fs::write(&path, csv).map_err(|e| UserError(format!("{}: {e}", path.display())))?;
    let series = |x: &dyn Fn(&ScalabilityRow) -> f64| -> Vec<plot::Series> {
        let s = |name: &str, y: &dyn Fn(&ScalabilityRow) -> f64| {
            (name.to_owned(), rows.iter().map(|r| (x(r), y(r))).collect())
        };
        vec![
            s("16,384 checks (bit mask)", &|r| r.checks_mask_ms),
            s("16,384 checks (per obstacle)", &|r| {
                r.checks_per_obstacle_ms
            }),
            s("generator, 16,384 latents", &|r| r.generator_ms),
            s("latent A* (end to end)", &|r| r.latent_astar_ms),
            s("grid A* (end to end)", &|r| r.grid_astar_ms),
            s("RRT-Connect (end to end)", &|r| r.rrt_connect_ms),
        ]
    };
    let png = out.join("scalability.png");
    plot::line_chart(
        &png,
        "Time against obstacle count",
        "obstacles",
        "time (ms)",
        &series(&|r| r.obstacles as f64),
        true,
    )
    .map_err(|e| UserError(format!("{}: {e}", png.display())))?;
    let png_area = out.join("scalability-area.png");
    plot::line_chart(
        &png_area,
        "Time against covered area",
        "covered cells (%)",
        "time (ms)",
        &series(&|r| 100.0 * r.covered),
        true,
    )
    .map_err(|e| UserError(format!("{}: {e}", png_area.display())))?;
    eprintln!(
        "wrote {}, {} and {}",
        path.display(),
        png.display(),
        png_area.display()
    );
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Success

/// One planner's figures in the success benchmark.
#[derive(Debug, Clone, PartialEq)]
pub struct SuccessRow {
    /// Planner name.
    pub planner: PlannerId,
    /// Queries answered (errors such as a baseline's "no path" count as failures).
    pub queries: usize,
    /// Valid without repair.
    pub valid_raw: usize,
    /// Valid with repair.
    pub valid_repaired: usize,
    /// Of the repaired ones, how many by replanning (a) and by the joint-space fallback (b).
    pub by_replan: usize,
    /// Valid without repair among the pairs whose straight joint segment collides.
    pub valid_raw_hard: usize,
    /// See `by_replan`.
    pub by_fallback: usize,
    /// Mean joint length (degrees) over the pairs every planner solved.
    pub mean_joint_deg: f64,
    /// Mean tip length over the pairs every planner solved.
    pub mean_tip: f64,
    /// Median wall time per query (ms), scene grids precomputed.
    pub median_ms: f64,
}

/// The success benchmark's result.
#[derive(Debug, Clone, PartialEq)]
pub struct SuccessResult {
    /// Per planner.
    pub rows: Vec<SuccessRow>,
    /// Pairs drawn.
    pub pairs: usize,
    /// Pairs every planner solved (with repair), over which lengths are averaged.
    pub common: usize,
    /// Pairs whose straight joint segment is already free.
    pub direct: usize,
    /// Environments used.
    pub envs: usize,
    /// Median per-scene time of the generator grid (16,384 latents) (ms).
    pub generator_ms: f64,
    /// Median per-scene time of the 1° C-space (26,426 checks) (ms).
    pub cspace_ms: f64,
}

/// Runs the success benchmark on fold 0's test environments of the project's data set.
pub fn success(
    source: &MapSource,
    pairs: usize,
    envs: usize,
    seed: u64,
) -> Result<SuccessResult, UserError> {
    eprintln!("generating the data set (seed 2020)…");
    let data = Dataset::generate(2020, |_, _| {});
    let fold = Dataset::fold(0).expect("fold 0 should exist");
    let envs = &fold.test[..envs.min(fold.test.len())];
    let planners: Vec<Box<dyn Planner>> = PlannerId::ALL.iter().map(|id| id.build(seed)).collect();
    let repair = Repair::default();
    // Per planner, per pair: (valid raw, valid repaired, fallback, joint length, tip length, ms).
    type Outcome = (bool, bool, Option<Repaired>, f64, f64, f64);
    let mut outcomes: Vec<Vec<Outcome>> = vec![Vec::new(); planners.len()];
    let (mut gen_ms, mut cs_ms) = (Vec::new(), Vec::new());
    let bar = progress(pairs, "success");
    let mut drawn = 0;
    let mut direct = Vec::new();
    for (e, &env) in envs.iter().enumerate() {
        let quota = pairs * (e + 1) / envs.len() - pairs * e / envs.len();
        let mask = data.environments[env].mask;
        let map = source.for_scene(&mask);
        let ctx = PlanContext::new(&mask, map.as_ref());
        let t = Instant::now();
        ctx.latent_grid();
        gen_ms.push(ms(t));
        let t = Instant::now();
        ctx.cspace();
        cs_ms.push(ms(t));
        let labels = components(ctx.cspace(), ctx.checker());
        ctx.node_collides();
        let mut rng = ChaCha8Rng::seed_from_u64(seed.wrapping_add(env as u64));
        for _ in 0..quota {
            let Some((a, b)) = connected_pair(ctx.cspace(), &labels, &mut rng) else {
                break;
            };
            drawn += 1;
            direct.push(ctx.checker().first_collision_on_segment(a, b).is_none());
            for (p, out) in planners.iter().zip(&mut outcomes) {
                let t = Instant::now();
                let o = match planner::plan(p.as_ref(), &ctx, a, b, &repair) {
                    Ok(plan) => (
                        plan.valid_without_repair(),
                        plan.is_valid(),
                        plan.fallback_used().cloned(),
                        plan.length_joint_deg(),
                        plan.length_tip(),
                        ms(t),
                    ),
                    Err(_) => (false, false, None, f64::NAN, f64::NAN, ms(t)),
                };
                out.push(o);
            }
            bar.inc(1);
        }
    }
    bar.finish_and_clear();
    let common: Vec<usize> = (0..drawn)
        .filter(|&i| outcomes.iter().all(|o| o[i].1))
        .collect();
    let rows = PlannerId::ALL
        .iter()
        .zip(&outcomes)
        .map(|(id, o)| {
            let mean = |f: &dyn Fn(&Outcome) -> f64| {
                if common.is_empty() {
                    f64::NAN
                } else {
                    common.iter().map(|&i| f(&o[i])).sum::<f64>() / common.len() as f64
                }
            };
            SuccessRow {
                planner: *id,
                queries: o.len(),
                valid_raw: o.iter().filter(|x| x.0).count(),
                valid_raw_hard: o.iter().zip(&direct).filter(|(x, d)| x.0 && !**d).count(),
                valid_repaired: o.iter().filter(|x| x.1).count(),
                by_replan: o
                    .iter()
                    .filter(|x| x.1 && matches!(x.2, Some(Repaired::Replan { .. })))
                    .count(),
                by_fallback: o
                    .iter()
                    .filter(|x| x.1 && matches!(x.2, Some(Repaired::Fallback(_))))
                    .count(),
                mean_joint_deg: mean(&|x| x.3),
                mean_tip: mean(&|x| x.4),
                median_ms: median(o.iter().map(|x| x.5).collect()),
            }
        })
        .collect();
    Ok(SuccessResult {
        rows,
        pairs: drawn,
        common: common.len(),
        direct: direct.iter().filter(|d| **d).count(),
        envs: envs.len(),
        generator_ms: median(gen_ms),
        cspace_ms: median(cs_ms),
    })
}

/// The success table as printed.
pub fn success_table(r: &SuccessResult, generator: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "latent map: {generator}; {} pairs over {} test environments of fold 0 (data-set seed 2020)",
        r.pairs, r.envs
    );
    let _ = writeln!(
        s,
        "per scene (median): generator grid {:.2} ms, 1° C-space {:.2} ms; lengths over the {} pairs every planner solved",
        r.generator_ms, r.cspace_ms, r.common
    );
    let _ = writeln!(
        s,
        "{} of the pairs are joined by a free straight joint segment (\"hard\": the other {}); median times exclude the per-scene grids",
        r.direct,
        r.pairs - r.direct
    );
    let _ = writeln!(
        s,
        "{:<16} {:>9} {:>10} {:>9} {:>7} {:>9} {:>10} {:>9} {:>10}",
        "planner",
        "valid raw",
        "raw (hard)",
        "repaired",
        "replan",
        "fallback",
        "joint deg",
        "tip",
        "median ms"
    );
    let n_hard = r.pairs - r.direct;
    for row in &r.rows {
        let hard = |k: usize| {
            if n_hard == 0 {
                "–".to_owned()
            } else {
                format!("{:.1}%", 100.0 * k as f64 / n_hard as f64)
            }
        };
        let share = |k: usize| {
            if row.queries == 0 {
                "–".to_owned()
            } else {
                format!("{:.1}%", 100.0 * k as f64 / row.queries as f64)
            }
        };
        let _ = writeln!(
            s,
            "{:<16} {:>9} {:>10} {:>9} {:>7} {:>9} {:>10} {:>9} {:>10}",
            row.planner,
            share(row.valid_raw),
            hard(row.valid_raw_hard),
            share(row.valid_repaired),
            row.by_replan,
            row.by_fallback,
            cell(row.mean_joint_deg, 1),
            cell(row.mean_tip, 3),
            cell(row.median_ms, 2),
        );
    }
    s
}

fn success_csv(r: &SuccessResult) -> String {
    let mut s = String::from(
        "planner,queries,valid_raw,valid_raw_hard,valid_repaired,by_replan,by_fallback,mean_joint_deg,mean_tip,median_ms\n",
    );
    for row in &r.rows {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{}",
            row.planner,
            row.queries,
            row.valid_raw,
            row.valid_raw_hard,
            row.valid_repaired,
            row.by_replan,
            row.by_fallback,
            row.mean_joint_deg,
            row.mean_tip,
            row.median_ms
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalability_smoke() {
        let rows = scalability(&MapSource::Identity, &[1, 20], 1, 1, 1);
        assert_eq!(rows.len(), 2);
        assert!(rows[1].covered > rows[0].covered);
        assert!(
            rows.iter()
                .all(|r| r.checks_mask_ms.is_finite() && r.generator_ms.is_finite())
        );
        let table = scalability_table(&rows, "identity");
        assert_eq!(table.lines().count(), 4);
    }

    #[test]
    fn success_smoke() {
        let r = success(&MapSource::Identity, 3, 2, 1).expect("the smoke run should work");
        assert_eq!(r.pairs, 3);
        assert_eq!(r.rows.len(), PlannerId::ALL.len());
        let grid = r
            .rows
            .iter()
            .find(|row| row.planner == PlannerId::GridAStar)
            .expect("grid-astar runs");
        assert_eq!(
            grid.valid_repaired, 3,
            "pairs are connected, so the 1° grid planner solves them"
        );
        for row in &r.rows {
            assert!(row.valid_raw <= row.valid_repaired);
            assert_eq!(
                row.valid_repaired - row.valid_raw,
                row.by_replan + row.by_fallback
            );
        }
        assert_eq!(
            success_csv(&r).lines().count(),
            1 + PlannerId::ALL.len()
        );
    }

    #[test]
    fn components_split_a_wall() {
        // A full-height wall at x ∈ [1.0, 1.125] in the upper half cuts the sweep of link 2.
        let mut m = Mask::EMPTY;
        for row in 0..mask::ROWS {
            m.set(row, 16, true);
        }
        let cs = CSpace::compute(&m, JointGrid::new(5.0).expect("valid"));
        let labels = components(&cs, &CollisionChecker::new(&m));
        assert!(labels.iter().filter(|l| **l != usize::MAX).count() > 0);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (a, b) = connected_pair(&cs, &labels, &mut rng).expect("free points exist");
        assert_eq!(
            labels[cs.grid.nearest_index(a)],
            labels[cs.grid.nearest_index(b)]
        );
    }
}
