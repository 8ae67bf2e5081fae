//! `latentplan bench chart`: the shipped generator against the exact chart of each scene's
//! target piece (`latentplan_core::chart`), on the wild scene family and on fold 0's test
//! scenes.
//!
//! Per scene and map: the paper's precision and sample precision, coverage of the target
//! piece, edge precision on the conventions' grid of cell centres and on the planner's own
//! graph (all 128 × 128 nodes, the square's border included), folded cells, latent A* without
//! repair over seeded start/goal pairs of the target piece (share valid, median joint length
//! over grid A*'s), and the chart's build time on one thread.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use latentplan_core::chart::{Chart, ChartStats};
use latentplan_core::latent::LatentMap;
use latentplan_core::metrics::map::EdgeTally;
use latentplan_core::metrics::{MapMetrics, PlanningPairs, PlanningValue, SceneTruth, median};
use latentplan_core::model::Generator;
use latentplan_core::planner::{LatentGrid, PlanContext};
use latentplan_core::scene::Scene;
use serde::Serialize;

use crate::UserError;
use crate::csv_out::{self, fixed};

/// The options of `bench chart`.
#[derive(clap::Args, Debug, Clone)]
pub struct ChartArgs {
    /// Wild scenes (`latentplan_core::wild`, seed `--seed`).
    #[arg(long, default_value_t = 30, value_parser = clap::value_parser!(u32).range(0..=1000))]
    pub wild: u32,
    /// Fold 0's test scenes (the first N of 200; the data set of seed 2020, built in memory).
    #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u32).range(0..=200))]
    pub fold0: u32,
    /// Start/goal pairs per scene for the planning figures.
    #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u32).range(1..=10_000))]
    pub pairs: u32,
    /// Seed of the wild scenes and the pairs (2020 is the benchmark; tune on another).
    #[arg(long, default_value_t = 2020)]
    pub seed: u64,
    /// Folder for chart.csv.
    #[arg(long, default_value = ".")]
    pub out: PathBuf,
    /// Also the generator regressed toward each scene's chart (`--map chart-adapted`) for
    /// N steps (0: not; the app's budget is `refine::CHART_STEPS`, 1,200).
    #[arg(long, default_value_t = 0, value_parser = clap::value_parser!(u32).range(0..=100_000))]
    pub adapt: u32,
}

/// One map's figures on one scene.
#[derive(Debug, Clone, Copy)]
pub struct MapRow {
    /// The paper's figures, coverage, edge precision (cell centres) and folded cells.
    pub metrics: MapMetrics,
    /// Edge precision on the planner's graph (the 128 × 128 nodes at `i / 127`).
    pub graph_edge_precision: f64,
    /// Latent A* without repair.
    pub planning: PlanningValue,
}

/// One scene's result.
#[derive(Debug, Clone)]
pub struct ChartRow {
    /// `wild` or `fold0`.
    pub set: &'static str,
    /// The scene's name.
    pub name: String,
    /// Free pieces of the scene.
    pub pieces: usize,
    /// The shipped generator's figures.
    pub shipped: MapRow,
    /// The chart's figures.
    pub chart: MapRow,
    /// Milliseconds to build the chart (one thread).
    pub chart_ms: f64,
    /// The generator regressed toward the chart (`--adapt`), and the milliseconds that took
    /// (the chart's build included).
    pub adapted: Option<(MapRow, f64)>,
    /// Whether that run diverged and handed over its best checkpoint (`Refiner::result`).
    pub from_checkpoint: bool,
    /// What building the chart did: holes cut, boundary segments left colliding, rim points
    /// trimmed, the milliseconds of each step.
    pub stats: ChartStats,
}

fn map_row(truth: &SceneTruth, ctx: &PlanContext<'_>, pairs: &PlanningPairs) -> MapRow {
    let graph = LatentGrid::generate(ctx.map(), LatentGrid::PAPER_SIZE);
    let mut tally = EdgeTally::new(graph.thetas().to_vec(), &truth.checker);
    tally.advance(&truth.checker, LatentGrid::PAPER_SIZE);
    MapRow {
        metrics: truth.evaluate(ctx.map()),
        graph_edge_precision: tally.precision().unwrap_or(f64::NAN),
        planning: pairs.score(ctx),
    }
}

/// Scores `scene` under the shipped `g` and under the exact chart of its target piece.
pub fn compare(
    g: &Generator,
    set: &'static str,
    name: String,
    scene: &Scene,
    pairs: usize,
    seed: u64,
    adapt: usize,
) -> Option<ChartRow> {
    let mask = scene.mask();
    let truth = SceneTruth::new(&mask, None);
    let piece = truth.piece.as_ref()?;
    let shipped = g.scene(&mask);
    let ctx = PlanContext::new(&mask, &shipped);
    let pairs = PlanningPairs::draw(&ctx, piece, pairs, seed);
    let before = map_row(&truth, &ctx, &pairs);
    let t0 = Instant::now();
    let chart = Chart::new(&truth.checker, piece).ok()?;
    let chart_ms = t0.elapsed().as_secs_f64() * 1e3;
    let stats = *chart.stats();
    let ctx = PlanContext::new(&mask, &chart as &dyn LatentMap);
    let after = map_row(&truth, &ctx, &pairs);
    let mut from_checkpoint = false;
    let adapted = (adapt > 0).then(|| {
        let (map, info) =
            crate::adapt::toward_chart(g, &truth.checker, piece.clone(), &chart, adapt);
        from_checkpoint = info.from_checkpoint;
        let ctx = PlanContext::new(&mask, &map as &dyn LatentMap);
        (map_row(&truth, &ctx, &pairs), chart_ms + info.seconds * 1e3)
    });
    Some(ChartRow {
        adapted,
        from_checkpoint,
        set,
        name,
        pieces: truth.cspace.free_components().len(),
        shipped: before,
        chart: after,
        chart_ms,
        stats,
    })
}

impl ChartArgs {
    /// Runs the benchmark on one thread and writes `chart.csv`.
    pub fn run(&self, g: &Generator, generator: &str) -> Result<(), UserError> {
        let rows = super::on_one_thread(|| self.rows(g))?;
        crate::emit(&table(&rows, generator, self))?;
        std::fs::create_dir_all(&self.out)
            .map_err(|e| UserError(format!("{}: {e}", self.out.display())))?;
        let path = self.out.join("chart.csv");
        std::fs::write(&path, csv(&rows))
            .map_err(|e| UserError(format!("{}: {e}", path.display())))?;
        eprintln!("wrote {}", path.display());
        Ok(())
    }

    fn rows(&self, g: &Generator) -> Vec<ChartRow> {
        let scenes = super::wild_and_fold0(self.seed, self.wild as usize, self.fold0 as usize);
        let bar = crate::progress::bar(scenes.len(), "chart", "");
        let rows = scenes
            .iter()
            .filter_map(|(set, name, s)| {
                bar.inc(1);
                compare(
                    g,
                    set,
                    name.clone(),
                    s,
                    self.pairs as usize,
                    self.seed,
                    self.adapt as usize,
                )
            })
            .collect();
        bar.finish_and_clear();
        rows
    }
}

/// A figure of a map row, and whether its worst is its largest.
type Figure = (&'static str, fn(&MapRow) -> f64, bool);

const FIGURES: [Figure; 8] = [
    ("precision", |m| m.metrics.paper.precision, false),
    (
        "sample precision",
        |m| m.metrics.paper.sample_precision,
        false,
    ),
    ("coverage", |m| m.metrics.coverage, false),
    ("edge precision", |m| m.metrics.edge_precision, false),
    ("edge precision, graph", |m| m.graph_edge_precision, false),
    ("folded cells", |m| m.metrics.folded, true),
    (
        "A* valid, no repair",
        |m| m.planning.valid_without_repair,
        false,
    ),
    (
        "A* length / grid A*",
        |m| m.planning.median_length_ratio,
        true,
    ),
];

fn finite(v: impl Iterator<Item = f64>) -> Vec<f64> {
    v.filter(|x| x.is_finite()).collect()
}

/// The summary's line on building the charts of one set: times and what the steps did.
fn build_line(picked: &[&ChartRow]) -> String {
    let times = finite(picked.iter().map(|r| r.chart_ms));
    let sum = |f: fn(&ChartStats) -> usize| picked.iter().map(|r| f(&r.stats)).sum::<usize>();
    let stage = |k: usize| median(picked.iter().map(|r| r.stats.millis[k]).collect());
    format!(
        "  chart build time         median {:.1} ms, max {:.1} ms; holes cut {}, boundary segments colliding {}, rim points trimmed {}\n  \
         build steps (median ms)  mesh {:.1}, solve {:.1}, equalise {:.1}, locate {:.1}\n",
        median(times.clone()),
        times.iter().copied().fold(0.0, f64::max),
        sum(|r| r.holes_cut),
        sum(|r| r.colliding_boundary_segments),
        sum(|r| r.trimmed),
        stage(0),
        stage(1),
        stage(2),
        stage(3),
    )
}

/// The summary per set (mean and worst per figure, the pooled share of valid pairs, the
/// median length ratio over scenes, build times) and one line per scene; with `--adapt`, a
/// third column of both for the generator regressed toward the chart.
pub fn table(rows: &[ChartRow], generator: &str, args: &ChartArgs) -> String {
    let mut s = format!(
        "bench chart: {generator} against the exact chart of each scene's target piece; {} pairs per scene, seed {}; one thread\n",
        args.pairs, args.seed
    );
    for set in ["wild", "fold0"] {
        let picked: Vec<&ChartRow> = rows.iter().filter(|r| r.set == set).collect();
        if picked.is_empty() {
            continue;
        }
        let _ = writeln!(s, "\n{set}: {} scenes", picked.len());
        let adapted: Vec<&MapRow> = picked
            .iter()
            .filter_map(|r| r.adapted.as_ref().map(|a| &a.0))
            .collect();
        // The third column, where every scene of the set has one.
        let with_adapted = adapted.len() == picked.len();
        let third = |cell: String| {
            if with_adapted {
                format!(" {cell:>17}")
            } else {
                String::new()
            }
        };
        let _ = writeln!(
            s,
            "  {:<24} {:>17} {:>17}{}",
            "figure (mean / worst)",
            "shipped",
            "chart",
            third("chart-adapted".to_owned())
        );
        for (name, f, worst_is_max) in FIGURES {
            let summary = |v: Vec<f64>| {
                let mean = v.iter().sum::<f64>() / v.len().max(1) as f64;
                let worst = if worst_is_max {
                    v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                } else {
                    v.iter().copied().fold(f64::INFINITY, f64::min)
                };
                format!("{mean:>8.4} / {worst:<6.4}")
            };
            let cell =
                |pick: fn(&ChartRow) -> &MapRow| summary(finite(picked.iter().map(|r| f(pick(r)))));
            let _ = writeln!(
                s,
                "  {name:<24} {:>17} {:>17}{}",
                cell(|r| &r.shipped),
                cell(|r| &r.chart),
                third(summary(finite(adapted.iter().map(|m| f(m)))))
            );
        }
        let pooled_of = |rows: &mut dyn Iterator<Item = &MapRow>| {
            let (valid, total) = rows.fold((0.0, 0usize), |(v, t), m| {
                let p = m.planning;
                (v + p.valid_without_repair * p.pairs as f64, t + p.pairs)
            });
            valid / total.max(1) as f64
        };
        let pooled =
            |pick: fn(&ChartRow) -> &MapRow| pooled_of(&mut picked.iter().map(|r| pick(r)));
        let _ = writeln!(
            s,
            "  {:<24} {:>17.4} {:>17.4}{}",
            "A* valid, pooled pairs",
            pooled(|r| &r.shipped),
            pooled(|r| &r.chart),
            third(format!("{:.4}", pooled_of(&mut adapted.iter().copied())))
        );
        s.push_str(&build_line(&picked));
        if with_adapted {
            let times = finite(picked.iter().filter_map(|r| r.adapted.map(|a| a.1)));
            let _ = writeln!(
                s,
                "  chart-adapted ({} steps)  median {:.2} s, max {:.2} s (the chart's build included); diverged, best checkpoint handed over: {}",
                args.adapt,
                median(times.clone()) / 1e3,
                times.iter().copied().fold(0.0, f64::max) / 1e3,
                picked.iter().filter(|r| r.from_checkpoint).count()
            );
        }
    }
    s.push_str(&scene_lines(rows));
    s
}

/// One line per scene: the shipped map's figures, the chart's, and (with `--adapt`) those of
/// the generator regressed toward it.
fn scene_lines(rows: &[ChartRow]) -> String {
    let mut s = String::new();
    let adapted = rows.iter().any(|r| r.adapted.is_some());
    let _ = writeln!(
        s,
        "\n{:<6} {:<16} {:>3}  {:>5} {:>6} {:>5} {:>5} {:>5}  →  {:>5} {:>6} {:>6} {:>5} {:>5} {:>6}{}",
        "set",
        "scene",
        "pcs",
        "prec",
        "edge",
        "fold",
        "valid",
        "len",
        "cov",
        "edge",
        "graph",
        "valid",
        "len",
        "ms",
        if adapted {
            format!(
                "  →  {:>6} {:>5} {:>5} {:>5} {:>5}",
                "prec", "fold", "valid", "len", "s"
            )
        } else {
            String::new()
        }
    );
    for r in rows {
        let (a, b) = (&r.shipped, &r.chart);
        let third = r.adapted.as_ref().map_or(String::new(), |(c, ms)| {
            format!(
                "  →  {:>6.4} {:>5.3} {:>5.2} {:>5.2} {:>5.2}",
                c.metrics.paper.precision,
                c.metrics.folded,
                c.planning.valid_without_repair,
                c.planning.median_length_ratio,
                ms / 1e3
            )
        });
        let _ = writeln!(
            s,
            "{:<6} {:<16} {:>3}  {:>5.3} {:>6.4} {:>5.3} {:>5.2} {:>5.2}  →  {:>5.3} {:>6.4} {:>6.4} {:>5.2} {:>5.2} {:>6.1}{third}",
            r.set,
            r.name,
            r.pieces,
            a.metrics.paper.precision,
            a.metrics.edge_precision,
            a.metrics.folded,
            a.planning.valid_without_repair,
            a.planning.median_length_ratio,
            b.metrics.coverage,
            b.metrics.edge_precision,
            b.graph_edge_precision,
            b.planning.valid_without_repair,
            b.planning.median_length_ratio,
            r.chart_ms
        );
    }
    s
}

/// A line of chart.csv: one map's figures on one scene.
#[derive(Default, Serialize)]
struct CsvLine<'a> {
    set: &'a str,
    scene: &'a str,
    pieces: usize,
    map: &'a str,
    #[serde(serialize_with = "fixed::<5, _>")]
    iou: f64,
    #[serde(serialize_with = "fixed::<5, _>")]
    precision: f64,
    #[serde(serialize_with = "fixed::<5, _>")]
    sample_precision: f64,
    #[serde(serialize_with = "fixed::<5, _>")]
    coverage: f64,
    #[serde(serialize_with = "fixed::<5, _>")]
    edge_precision: f64,
    #[serde(serialize_with = "fixed::<5, _>")]
    graph_edge_precision: f64,
    #[serde(serialize_with = "fixed::<5, _>")]
    folded: f64,
    pairs: usize,
    #[serde(serialize_with = "fixed::<4, _>")]
    astar_valid_no_repair: f64,
    #[serde(serialize_with = "fixed::<4, _>")]
    astar_length_ratio: f64,
    #[serde(serialize_with = "fixed::<2, _>")]
    build_ms: f64,
}

/// chart.csv: per scene, a line for the shipped map, one for the chart, and one for the
/// generator regressed toward it (`--adapt`).
fn csv(rows: &[ChartRow]) -> String {
    csv_out::text_or_header(rows.iter().flat_map(|r| {
        [
            Some(("shipped", &r.shipped, f64::NAN)),
            Some(("chart", &r.chart, r.chart_ms)),
            r.adapted.as_ref().map(|(m, ms)| ("chart-adapted", m, *ms)),
        ]
        .into_iter()
        .flatten()
        .map(|(map, m, build_ms)| CsvLine {
            set: r.set,
            scene: &r.name,
            pieces: r.pieces,
            map,
            iou: m.metrics.paper.iou,
            precision: m.metrics.paper.precision,
            sample_precision: m.metrics.paper.sample_precision,
            coverage: m.metrics.coverage,
            edge_precision: m.metrics.edge_precision,
            graph_edge_precision: m.graph_edge_precision,
            folded: m.metrics.folded,
            pairs: m.planning.pairs,
            astar_valid_no_repair: m.planning.valid_without_repair,
            astar_length_ratio: m.planning.median_length_ratio,
            build_ms,
        })
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use latentplan_core::wild;

    #[test]
    fn the_chart_beats_a_tiny_generator_where_it_must() {
        let g = crate::testing::tiny_generator();
        let scene = wild::scene(1, 0);
        let row = compare(&g, "wild", "x".into(), &scene, 6, 1, 3).expect("free space");
        // The chart sends no latent into an obstacle; no triangle of it turns over, though the
        // latent cells that cross a squeezed stretch of it count as folded (7 % here).
        assert_eq!(row.chart.metrics.paper.sample_precision, 1.0);
        assert!(
            row.chart.metrics.folded < 0.1,
            "{}",
            row.chart.metrics.folded
        );
        assert_eq!(row.shipped.planning.pairs, row.chart.planning.pairs);
        let args = ChartArgs {
            wild: 1,
            fold0: 0,
            pairs: 6,
            seed: 1,
            out: PathBuf::from("."),
            adapt: 3,
        };
        let adapted = row.adapted.expect("regressed toward the chart").0;
        assert_eq!(adapted.planning.pairs, row.chart.planning.pairs);
        let text = table(std::slice::from_ref(&row), "test", &args);
        assert!(text.contains("wild: 1 scenes"), "{text}");
        assert!(text.contains("chart-adapted (3 steps)"), "{text}");
        let csv = csv(&[row]);
        assert_eq!(csv.lines().count(), 4);
        assert!(
            csv.lines()
                .last()
                .is_some_and(|l| l.contains(",chart-adapted,")),
            "{csv}"
        );
    }
}
