//! `latentplan bench adapt`: the shipped generator against the generator adapted to each scene
//! (`latentplan_core::refine`), on the wild scene family and on fold 0's test scenes.
//!
//! Per scene and map: the paper's precision and IoU, coverage of the target piece, edge
//! precision, and latent A* without repair over seeded start/goal pairs of the target piece
//! (share valid, median joint length over grid A*'s); and the adaptation's time, measured on
//! one thread.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use latentplan_core::metrics::{MapMetrics, PlanningPairs, PlanningValue, SceneTruth};
use latentplan_core::model::Generator;
use latentplan_core::planner::PlanContext;
use latentplan_core::refine::{self, Choice, RefineConfig, Refiner, Target};
use latentplan_core::scene::Scene;

use serde::Serialize;

use crate::csv_out::{self, fixed};
use crate::{UserError, plot};

/// The options of `bench adapt`.
#[derive(clap::Args, Debug, Clone)]
pub struct AdaptArgs {
    /// Wild scenes (`latentplan_core::wild`, seed `--seed`).
    #[arg(long, default_value_t = 30, value_parser = clap::value_parser!(u32).range(0..=1000))]
    pub wild: u32,
    /// Fold 0's test scenes (the first N of 200; the data set of seed 2020, built in memory).
    #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u32).range(0..=200))]
    pub fold0: u32,
    /// Refinement steps per scene.
    #[arg(long, default_value_t = refine::DEFAULT_STEPS as u32, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub steps: u32,
    /// Start/goal pairs per scene for the planning figures.
    #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u32).range(1..=10_000))]
    pub pairs: u32,
    /// Seed of the wild scenes and the pairs.
    #[arg(long, default_value_t = 2020)]
    pub seed: u64,
    /// Folder for adapt.csv and the plots.
    #[arg(long, default_value = ".")]
    pub out: PathBuf,
    /// Refinement settings (JSON, `latentplan_core::refine::RefineConfig`; missing keys keep
    /// their defaults) instead of the defaults.
    #[arg(long)]
    pub config: Option<PathBuf>,
}

/// One map's figures on one scene.
#[derive(Debug, Clone, Copy)]
pub struct MapRow {
    pub metrics: MapMetrics,
    pub planning: PlanningValue,
}

/// One scene's result.
#[derive(Debug, Clone)]
pub struct AdaptRow {
    pub set: &'static str,
    pub name: String,
    pub pieces: usize,
    pub shipped: MapRow,
    pub adapted: MapRow,
    /// What adaptation hands over: the adapted map, or the shipped one where it is kept
    /// (`refine::Choice`).
    pub chosen: MapRow,
    pub kept_adapted: bool,
    pub steps: usize,
    pub seconds: f64,
    pub started_from: refine::Start,
}

fn map_row(truth: &SceneTruth, ctx: &PlanContext<'_>, pairs: &PlanningPairs) -> MapRow {
    MapRow {
        metrics: truth.evaluate(ctx.map()),
        planning: pairs.score(ctx),
    }
}

/// Scores `scene` under the shipped `g` and under `g` adapted for `steps`.
#[allow(clippy::too_many_arguments)]
pub fn compare(
    g: &Generator,
    set: &'static str,
    name: String,
    scene: &Scene,
    steps: usize,
    pairs: usize,
    seed: u64,
    config: &RefineConfig,
) -> Option<AdaptRow> {
    let mask = scene.mask();
    let truth = SceneTruth::new(&mask, None);
    let piece = truth.piece.as_ref()?;
    let shipped = g.scene(&mask);
    let ctx = PlanContext::new(&mask, &shipped);
    let pairs = PlanningPairs::draw(&ctx, piece, pairs, seed);
    let before = map_row(&truth, &ctx, &pairs);

    let t0 = Instant::now();
    let target = Target::new(&truth.cspace, None).ok()?;
    let config = RefineConfig {
        steps,
        ..config.clone()
    };
    let mut r = Refiner::new(&shipped, target, config);
    r.run(steps, None);
    let adapted = r.map();
    let kept_adapted =
        Choice::between(&shipped, &adapted, &truth.checker, r.target()).keeps_adapted();
    let seconds = t0.elapsed().as_secs_f64();
    let ctx = PlanContext::new(&mask, &adapted);
    let after = map_row(&truth, &ctx, &pairs);
    Some(AdaptRow {
        set,
        name,
        pieces: truth.cspace.free_components().len(),
        shipped: before,
        adapted: after,
        chosen: if kept_adapted { after } else { before },
        kept_adapted,
        steps: r.steps(),
        seconds,
        started_from: r.started_from(),
    })
}

impl AdaptArgs {
    /// Runs the benchmark on one thread and writes `adapt.csv`, `adapt-wild.png`,
    /// `adapt-fold0.png`.
    pub fn run(&self, g: &Generator, generator: &str) -> Result<(), UserError> {
        let config = match &self.config {
            None => RefineConfig::default(),
            Some(p) => {
                let text = std::fs::read_to_string(p)
                    .map_err(|e| UserError(format!("{}: {e}", p.display())))?;
                serde_json::from_str(&text)
                    .map_err(|e| UserError(format!("{}: {e}", p.display())))?
            }
        };
        let rows = super::on_one_thread(|| self.rows(g, &config))?;
        crate::emit(&table(&rows, generator, self))?;
        write(&rows, &self.out)
    }

    fn rows(&self, g: &Generator, config: &RefineConfig) -> Vec<AdaptRow> {
        let scenes = super::wild_and_fold0(self.seed, self.wild as usize, self.fold0 as usize);
        let bar = crate::progress::bar(scenes.len(), "adapt", "");
        let rows = scenes
            .iter()
            .filter_map(|(set, name, s)| {
                bar.inc(1);
                compare(
                    g,
                    set,
                    name.clone(),
                    s,
                    self.steps as usize,
                    self.pairs as usize,
                    self.seed,
                    config,
                )
            })
            .collect();
        bar.finish_and_clear();
        rows
    }
}

fn mean(rows: &[&AdaptRow], f: impl Fn(&AdaptRow) -> f64) -> f64 {
    let v: Vec<f64> = rows
        .iter()
        .map(|r| f(r))
        .filter(|x| x.is_finite())
        .collect();
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

fn min(rows: &[&AdaptRow], f: impl Fn(&AdaptRow) -> f64) -> f64 {
    rows.iter()
        .map(|r| f(r))
        .filter(|x| x.is_finite())
        .fold(f64::INFINITY, f64::min)
}

/// The figures compared, `(name, of a map row)`.
/// A figure of a map row.
type Figure = fn(&MapRow) -> f64;

const FIGURES: [(&str, Figure); 6] = [
    ("precision", |m| m.metrics.paper.precision),
    ("edge precision", |m| m.metrics.edge_precision),
    ("coverage", |m| m.metrics.coverage),
    ("IoU", |m| m.metrics.paper.iou),
    ("A* valid, no repair", |m| m.planning.valid_without_repair),
    ("A* length / grid A*", |m| m.planning.median_length_ratio),
];

/// The summary per set (mean and minimum, or maximum for the length ratio) and the rows.
pub fn table(rows: &[AdaptRow], generator: &str, args: &AdaptArgs) -> String {
    let mut s = format!(
        "bench adapt: {generator}, adapted for {} steps per scene on one thread; {} pairs per scene, seed {}\n",
        args.steps, args.pairs, args.seed
    );
    for set in ["wild", "fold0"] {
        let picked: Vec<&AdaptRow> = rows.iter().filter(|r| r.set == set).collect();
        if picked.is_empty() {
            continue;
        }
        let _ = writeln!(s, "\n{set}: {} scenes", picked.len());
        let _ = writeln!(
            s,
            "  {:<22} {:>15} {:>15} {:>15}",
            "figure (mean / worst)", "shipped", "adapted", "chosen"
        );
        for (name, f) in FIGURES {
            let worst = |g: &dyn Fn(&AdaptRow) -> f64| {
                if name.starts_with("A* length") {
                    -min(&picked, |r| -g(r))
                } else {
                    min(&picked, g)
                }
            };
            let a = |r: &AdaptRow| f(&r.shipped);
            let b = |r: &AdaptRow| f(&r.adapted);
            let c = |r: &AdaptRow| f(&r.chosen);
            let _ = writeln!(
                s,
                "  {name:<22} {:>7.3} / {:<5.3} {:>7.3} / {:<5.3} {:>7.3} / {:<5.3}",
                mean(&picked, a),
                worst(&a),
                mean(&picked, b),
                worst(&b),
                mean(&picked, c),
                worst(&c)
            );
        }
        let mut times: Vec<f64> = picked.iter().map(|r| r.seconds).collect();
        times.sort_by(f64::total_cmp);
        let identity = picked
            .iter()
            .filter(|r| r.started_from == refine::Start::Identity)
            .count();
        let kept = picked.iter().filter(|r| r.kept_adapted).count();
        let _ = writeln!(
            s,
            "  adaptation time        median {:.2} s, max {:.2} s (with the choice); started from the identity on {identity} of {n}; adapted map kept on {kept} of {n}",
            times[times.len() / 2],
            times.last().copied().unwrap_or(0.0),
            n = picked.len()
        );
    }
    let _ = writeln!(
        s,
        "\n{:<6} {:<16} {:>3}  {:>5} {:>5} {:>5} {:>5} {:>5}  →  {:>5} {:>5} {:>5} {:>5} {:>5}  {:>5}",
        "set",
        "scene",
        "pcs",
        "prec",
        "edge",
        "cov",
        "valid",
        "len",
        "prec",
        "edge",
        "cov",
        "valid",
        "len",
        "s"
    );
    for r in rows {
        let m = |x: &MapRow| {
            format!(
                "{:>5.3} {:>5.3} {:>5.3} {:>5.2} {:>5.2}",
                x.metrics.paper.precision,
                x.metrics.edge_precision,
                x.metrics.coverage,
                x.planning.valid_without_repair,
                x.planning.median_length_ratio
            )
        };
        let _ = writeln!(
            s,
            "{:<6} {:<16} {:>3}  {}  →  {}  {:>5.2} {}",
            r.set,
            r.name,
            r.pieces,
            m(&r.shipped),
            m(&r.adapted),
            r.seconds,
            if r.started_from == refine::Start::Identity {
                "id"
            } else {
                "G"
            }
        );
    }
    s
}

/// A line of adapt.csv: one map's figures on one scene.
#[derive(Default, Serialize)]
struct CsvLine<'a> {
    set: &'a str,
    scene: &'a str,
    pieces: usize,
    #[serde(serialize_with = "fixed::<5, _>")]
    target_share: f64,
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
    pairs: usize,
    #[serde(serialize_with = "fixed::<4, _>")]
    astar_valid_no_repair: f64,
    #[serde(serialize_with = "fixed::<4, _>")]
    astar_length_ratio: f64,
    steps: usize,
    #[serde(serialize_with = "fixed::<3, _>")]
    seconds: f64,
    /// What adaptation started from; empty for the shipped map.
    started_from: Option<&'a str>,
    /// Whether the adapted map was kept; empty for the shipped map.
    kept_adapted: Option<bool>,
}

/// adapt.csv: per scene, a line for the shipped, the adapted and the chosen map.
fn csv(rows: &[AdaptRow]) -> String {
    csv_out::text_or_header(rows.iter().flat_map(|r| {
        [
            ("shipped", &r.shipped, 0, 0.0),
            ("adapted", &r.adapted, r.steps, r.seconds),
            ("chosen", &r.chosen, r.steps, r.seconds),
        ]
        .map(|(map, m, steps, seconds)| {
            let x = &m.metrics;
            let shipped = map == "shipped";
            CsvLine {
                set: r.set,
                scene: &r.name,
                pieces: r.pieces,
                target_share: x.target_share,
                map,
                iou: x.paper.iou,
                precision: x.paper.precision,
                sample_precision: x.paper.sample_precision,
                coverage: x.coverage,
                edge_precision: x.edge_precision,
                pairs: m.planning.pairs,
                astar_valid_no_repair: m.planning.valid_without_repair,
                astar_length_ratio: m.planning.median_length_ratio,
                steps,
                seconds,
                started_from: (!shipped).then_some(match r.started_from {
                    refine::Start::Identity => "identity",
                    _ => "shipped",
                }),
                kept_adapted: (!shipped).then_some(r.kept_adapted),
            }
        })
    }))
}

fn write(rows: &[AdaptRow], out: &Path) -> Result<(), UserError> {
    std::fs::create_dir_all(out).map_err(|e| UserError(format!("{}: {e}", out.display())))?;
    let path = out.join("adapt.csv");
    std::fs::write(&path, csv(rows)).map_err(|e| UserError(format!("{}: {e}", path.display())))?;
    for set in ["wild", "fold0"] {
        let picked: Vec<&AdaptRow> = rows.iter().filter(|r| r.set == set).collect();
        if picked.is_empty() {
            continue;
        }
        let mut series = Vec::new();
        for (name, f) in FIGURES.iter().take(3).chain(FIGURES.iter().skip(4).take(1)) {
            for (which, pick) in [
                (
                    "shipped",
                    (|r: &AdaptRow| r.shipped) as fn(&AdaptRow) -> MapRow,
                ),
                ("adapted", |r: &AdaptRow| r.adapted),
            ] {
                let mut v: Vec<f64> = picked.iter().map(|r| f(&pick(r))).collect();
                v.sort_by(f64::total_cmp);
                series.push((
                    format!("{name}, {which}"),
                    v.iter()
                        .enumerate()
                        .map(|(i, y)| (i as f64 / (v.len().max(2) - 1) as f64, *y))
                        .collect(),
                ));
            }
        }
        let png = out.join(format!("adapt-{set}.png"));
        plot::line_chart(
            &png,
            &format!("Shipped vs adapted map on the {set} scenes (each figure sorted)"),
            "share of scenes",
            "figure",
            &series,
            false,
        )
        .map_err(|e| UserError(format!("{}: {e}", png.display())))?;
    }
    eprintln!("wrote {} and the plots", path.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::tiny_generator;
    use latentplan_core::wild;

    /// A map row's figures as text (NaN equals NaN there).
    fn figures(m: &MapRow) -> String {
        format!("{:?} {:?}", m.metrics, m.planning)
    }

    #[test]
    fn a_tiny_comparison_scores_both_maps() {
        let g = tiny_generator();
        let scene = wild::scene(1, 0);
        let config = RefineConfig::default();
        let row = compare(&g, "wild", "x".into(), &scene, 3, 4, 1, &config).expect("free space");
        assert_eq!(row.steps, 3);
        assert_eq!(row.shipped.planning.pairs, row.adapted.planning.pairs);

        // The same scores, computed here independently: the shipped map, the map adapted for
        // three steps (refinement is seeded), and the choice between them.
        let mask = scene.mask();
        let truth = SceneTruth::new(&mask, None);
        let shipped = g.scene(&mask);
        let ctx = PlanContext::new(&mask, &shipped);
        let pairs = PlanningPairs::draw(&ctx, truth.piece.as_ref().expect("free space"), 4, 1);
        assert_eq!(
            figures(&row.shipped),
            figures(&map_row(&truth, &ctx, &pairs))
        );
        let target = Target::new(&truth.cspace, None).expect("free space");
        let mut r = Refiner::new(&shipped, target, RefineConfig { steps: 3, ..config });
        r.run(3, None);
        let adapted = r.map();
        let ctx = PlanContext::new(&mask, &adapted);
        assert_eq!(
            figures(&row.adapted),
            figures(&map_row(&truth, &ctx, &pairs))
        );
        assert_eq!(row.started_from, r.started_from());
        let kept = Choice::between(&shipped, &adapted, &truth.checker, r.target()).keeps_adapted();
        assert_eq!(row.kept_adapted, kept);
        let chosen = if kept { &row.adapted } else { &row.shipped };
        assert_eq!(figures(&row.chosen), figures(chosen));
        assert_eq!(row.pieces, truth.cspace.free_components().len());

        let args = AdaptArgs {
            wild: 1,
            fold0: 0,
            steps: 3,
            pairs: 4,
            seed: 1,
            out: PathBuf::from("."),
            config: None,
        };
        let text = table(std::slice::from_ref(&row), "test", &args);
        assert!(text.contains("wild: 1 scenes"), "{text}");
        assert_eq!(csv(&[row]).lines().count(), 4);
    }

    /// A row whose maps score `shipped` and `adapted` on every figure.
    fn synthetic(name: &str, shipped: f64, adapted: f64, kept_adapted: bool) -> AdaptRow {
        let map = |x: f64| {
            let paper = latentplan_core::metrics::Metrics {
                iou: x,
                precision: x,
                sample_precision: x,
                tp: 1,
                fp: 0,
                fn_: 0,
            };
            MapRow {
                metrics: MapMetrics {
                    paper,
                    coverage: x,
                    edge_precision: x,
                    folded: 0.0,
                    target_share: 1.0,
                },
                planning: PlanningValue {
                    pairs: 4,
                    valid_without_repair: x,
                    median_length_ratio: 1.0 + x,
                },
            }
        };
        AdaptRow {
            set: "wild",
            name: name.into(),
            pieces: 1,
            shipped: map(shipped),
            adapted: map(adapted),
            chosen: map(if kept_adapted { adapted } else { shipped }),
            kept_adapted,
            steps: 3,
            seconds: 1.0,
            started_from: refine::Start::Shipped,
        }
    }

    #[test]
    fn the_table_and_csv_report_the_chosen_map_and_how_often_it_is_kept() {
        // Scene a keeps the adapted map (0.9 over 0.5), scene b keeps the shipped one (0.7
        // over 0.3): the chosen column's mean is (0.9 + 0.7) / 2 = 0.800, its worst 0.700.
        let rows = [
            synthetic("a", 0.5, 0.9, true),
            synthetic("b", 0.7, 0.3, false),
        ];
        let args = AdaptArgs {
            wild: 2,
            fold0: 0,
            steps: 3,
            pairs: 4,
            seed: 1,
            out: PathBuf::from("."),
            config: None,
        };
        let text = table(&rows, "test", &args);
        assert!(text.contains("wild: 2 scenes"), "{text}");
        let precision = text
            .lines()
            .find(|l| l.trim_start().starts_with("precision"))
            .expect("a precision line");
        let numbers: Vec<&str> = precision
            .split_whitespace()
            .filter(|w| w.parse::<f64>().is_ok())
            .collect();
        // shipped mean / worst, adapted mean / worst, chosen mean / worst.
        assert_eq!(
            numbers,
            ["0.600", "0.500", "0.600", "0.300", "0.800", "0.700"],
            "{precision}"
        );
        assert!(text.contains("adapted map kept on 1 of 2"), "{text}");

        let csv = csv(&rows);
        let chosen: Vec<&str> = csv.lines().filter(|l| l.contains(",chosen,")).collect();
        assert_eq!(chosen.len(), 2, "{csv}");
        assert!(
            chosen[0].starts_with("wild,a,") && chosen[0].contains(",0.90000,"),
            "{csv}"
        );
        assert!(chosen[0].contains(",true"), "{csv}");
        assert!(
            chosen[1].starts_with("wild,b,") && chosen[1].contains(",0.70000,"),
            "{csv}"
        );
        assert!(chosen[1].contains(",false"), "{csv}");
        assert_eq!(csv.lines().count(), 1 + 3 * rows.len());
    }
}
