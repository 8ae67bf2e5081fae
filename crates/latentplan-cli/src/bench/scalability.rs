//! `latentplan bench scalability`: the time of collision checks, the generator and end-to-end
//! planning against the obstacle count (the paper's Fig. 10).

use std::fmt::Write as _;
use std::path::Path;

use glam::DVec2;
use latentplan_core::JointGrid;
use latentplan_core::collision::{self, CollisionChecker};
use latentplan_core::cspace::CSpace;
use latentplan_core::dataset;
use latentplan_core::kinematics::{self, Joints};
use latentplan_core::mask::{self, Mask};
use latentplan_core::metrics::median;
use latentplan_core::model::MapSource;
use latentplan_core::planner::{self, LatentGrid, PlanContext, Planner, PlannerId, Repair};
use latentplan_core::scene::{Scene, Shape};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::{cell, connected_pair, fastest, naive};
use crate::{UserError, csv_out, plot};

/// Of 20 connected pairs, the one farthest apart in joint space (so that planning has work).
fn far_pair(cs: &CSpace, labels: &[usize], rng: &mut impl Rng) -> Option<(Joints, Joints)> {
    (0..20)
        .filter_map(|_| connected_pair(cs, labels, rng))
        .max_by(|p, q| (p.1 - p.0).length().total_cmp(&(q.1 - q.0).length()))
}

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

/// One obstacle count's medians, and a line of scalability.csv (its numbers as `{}` writes
/// them; `planned` is the `pairs` column).
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct ScalabilityRow {
    /// Obstacles per scene.
    pub obstacles: usize,
    /// Median share of the 768 cells occupied.
    #[serde(serialize_with = "csv_out::display")]
    pub covered: f64,
    /// 16,384 checks with the bit-mask checker (ms).
    #[serde(serialize_with = "csv_out::display")]
    pub checks_mask_ms: f64,
    /// 16,384 checks obstacle by obstacle (ms).
    #[serde(serialize_with = "csv_out::display")]
    pub checks_per_obstacle_ms: f64,
    /// Conditioning the generator on the scene and mapping 16,384 latents (ms).
    #[serde(serialize_with = "csv_out::display")]
    pub generator_ms: f64,
    /// End-to-end latent A* (generator grid, inversion, search, validation; no repair) (ms).
    #[serde(serialize_with = "csv_out::display")]
    pub latent_astar_ms: f64,
    /// Share of latent A* paths that were valid.
    #[serde(serialize_with = "csv_out::display")]
    pub latent_astar_valid: f64,
    /// End-to-end grid A* (1° C-space, search, edge checks, validation) (ms).
    #[serde(serialize_with = "csv_out::display")]
    pub grid_astar_ms: f64,
    /// End-to-end RRT-Connect (ms).
    #[serde(serialize_with = "csv_out::display")]
    pub rrt_connect_ms: f64,
    /// Scenes with a connected start/goal pair (the planning medians are over these).
    #[serde(rename = "pairs")]
    pub planned: usize,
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
    let bar = crate::progress::bar(counts.len() * scenes, "scalability", "");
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
            let naive = naive::PerObstacle::new(&scene.obstacles);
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
            if let Some((a, b)) = far_pair(&cs, &cs.path_components(&checker), &mut rng) {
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

/// Writes scalability.csv, scalability.png and scalability-area.png into `out`.
pub(super) fn write_scalability(rows: &[ScalabilityRow], out: &Path) -> Result<(), UserError> {
    std::fs::create_dir_all(out).map_err(|e| UserError(format!("{}: {e}", out.display())))?;
    let path = out.join("scalability.csv");
    std::fs::write(&path, csv_out::text_or_header(rows.iter().cloned()))
        .map_err(|e| UserError(format!("{}: {e}", path.display())))?;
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
}
