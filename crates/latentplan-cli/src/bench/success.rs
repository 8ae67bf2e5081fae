//! `latentplan bench success`: the valid-path shares of every planner with and without repair,
//! path lengths and times, on fold 0's test environments.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use std::time::Duration;

use latentplan_core::Scene;
use latentplan_core::arena::{self, Arena};
use latentplan_core::dataset::Dataset;
use latentplan_core::latent::LatentMap;
use latentplan_core::metrics::median;
use latentplan_core::model::{Generator, MapSource};
use latentplan_core::planner::{self, PlanContext, Planner, PlannerId, Repair, Repaired};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::{cell, connected_pair, ms};
use crate::{UserError, csv_out};

/// One planner's figures in the success benchmark, and a line of success.csv (its numbers as
/// `{}` writes them).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SuccessRow {
    /// Planner name.
    #[serde(serialize_with = "csv_out::display")]
    pub planner: PlannerId,
    /// Queries answered (errors such as a baseline's "no path" count as failures).
    pub queries: usize,
    /// Valid without repair.
    pub valid_raw: usize,
    /// Valid without repair among the pairs whose straight joint segment collides.
    pub valid_raw_hard: usize,
    /// Valid with repair.
    pub valid_repaired: usize,
    /// Of the repaired ones, how many by replanning (a) and by the joint-space fallback (b).
    pub by_replan: usize,
    /// See `by_replan`.
    pub by_fallback: usize,
    /// Mean joint length (degrees) over the pairs every planner solved.
    #[serde(serialize_with = "csv_out::display")]
    pub mean_joint_deg: f64,
    /// Mean tip length over the pairs every planner solved.
    #[serde(serialize_with = "csv_out::display")]
    pub mean_tip: f64,
    /// Median wall time per query (ms), scene grids precomputed.
    #[serde(serialize_with = "csv_out::display")]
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
    let bar = crate::progress::bar(pairs, "success", "");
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
        let labels = ctx.cspace().path_components(ctx.checker());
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

/// success.csv: one line per planner.
fn success_csv(r: &SuccessResult) -> String {
    csv_out::text(&r.rows)
}

/// Writes success.csv into `out`.
pub(super) fn write_success(r: &SuccessResult, out: &Path) -> Result<(), UserError> {
    let path = out.join("success.csv");
    std::fs::create_dir_all(out).map_err(|e| UserError(format!("{}: {e}", out.display())))?;
    std::fs::write(&path, success_csv(r))
        .map_err(|e| UserError(format!("{}: {e}", path.display())))?;
    eprintln!("wrote {}", path.display());
    Ok(())
}

/// The app's arena on `scene` (`latentplan_core::arena`): `pairs` seeded connected queries,
/// every planner of the app's menu on the shipped map and, as `args` ask, on the map adapted
/// to the scene (kept only where it beats the shipped one, as in the app) or on the exact
/// chart of the scene's target piece.
pub fn arena_on_scene(
    g: &Generator,
    scene: &Scene,
    pairs: usize,
    seed: u64,
    args: &crate::adapt::RefineArgs,
) -> Result<Arena, UserError> {
    let mask = scene.mask();
    let query = scene.start.zip(scene.goal);
    let mut maps: Vec<(String, Box<dyn LatentMap>)> =
        vec![("shipped".to_owned(), Box::new(g.scene(&mask)))];
    match args.kind()? {
        crate::adapt::MapKind::Shipped => {}
        crate::adapt::MapKind::Adapted | crate::adapt::MapKind::ChartAdapted
            if args.steps() == Some(0) => {}
        kind => {
            let chosen = crate::adapt::chosen_map(g, &mask, query, args)?;
            maps.push((kind.name(), chosen.map));
        }
    }
    let contexts: Vec<PlanContext<'_>> = maps
        .iter()
        .map(|(_, m)| PlanContext::new(&mask, m.as_ref()))
        .collect();
    let names = maps.iter().map(|(n, _)| n.clone()).collect();
    let mut arena = Arena::new(&contexts[0], pairs.min(arena::MAX_QUERIES), seed, names)
        .map_err(|e| UserError(format!("arena: {e}")))?;
    let refs: Vec<&PlanContext<'_>> = contexts.iter().collect();
    let bar = crate::progress::bar(arena.queries.len(), "arena", "");
    while !arena.advance(&refs, Duration::from_millis(200)) {
        bar.set_position(arena.queries_done() as u64);
    }
    bar.finish_and_clear();
    Ok(arena)
}

/// The arena's table as printed: what the app's arena shows, with the times.
pub fn arena_table(arena: &Arena, generator: &str) -> String {
    format!(
        "latent maps of {generator} on one scene: {}\n{}",
        arena.maps.join(", "),
        arena.summary().table(true)
    )
}

/// Writes arena.csv (one line per query, planner and map) into `out`.
pub(super) fn write_arena(arena: &Arena, out: &Path) -> Result<(), UserError> {
    let path = out.join("arena.csv");
    std::fs::create_dir_all(out).map_err(|e| UserError(format!("{}: {e}", out.display())))?;
    std::fs::write(&path, arena.csv())
        .map_err(|e| UserError(format!("{}: {e}", path.display())))?;
    eprintln!("wrote {}", path.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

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
        assert_eq!(success_csv(&r).lines().count(), 1 + PlannerId::ALL.len());
    }
}
